//! FluoRender time sequences: files `name_T<digits>.<ext>` in one folder, one time point each
//! (FluoRender's time id, default `_T`), ordered by the number.

use super::{open_single, ChannelReader, Dataset, Fault, IoError, IoSettings, Limits, Progress};
use crate::volume::Voxels;
use std::path::{Path, PathBuf};

/// The time id FluoRender uses by default (`project/time_id`).
pub const TIME_ID: &str = "_T";

/// Splits a file name into (prefix, number, extension) around the last `_T<digits>` before the
/// extension, e.g. `zf_T0012.tif` → (`zf`, 12, `tif`).
pub fn split_time(name: &str) -> Option<(String, u64, String)> {
    let (stem, ext) = name.rsplit_once('.')?;
    let i = stem.rfind(TIME_ID)?;
    let digits = &stem[i + TIME_ID.len()..];
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) || digits.len() > 18 {
        return None;
    }
    Some((stem[..i].to_string(), digits.parse().ok()?, ext.to_string()))
}

/// The files of the sequence `path` belongs to, in time order (None when its name has no
/// time id).
pub fn detect(path: &Path) -> Option<Vec<PathBuf>> {
    let name = path.file_name()?.to_str()?;
    let (prefix, _, ext) = split_time(name)?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut files: Vec<(u64, PathBuf)> = std::fs::read_dir(&dir)
        .ok()?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let n = e.file_name().to_str()?.to_string();
            let (p, t, x) = split_time(&n)?;
            (p == prefix && x.eq_ignore_ascii_case(&ext)).then(|| (t, path.with_file_name(&n)))
        })
        .collect();
    files.sort();
    Some(files.into_iter().map(|(_, p)| p).collect())
}

/// Reads time point `t` from file `t` of the sequence.
struct SequenceReader {
    files: Vec<PathBuf>,
    settings: IoSettings,
    dims: [u32; 3],
}

impl ChannelReader for SequenceReader {
    fn read(
        &self,
        c: usize,
        t: usize,
        limits: &Limits,
        progress: &Progress,
    ) -> Result<Voxels, Fault> {
        let f = self
            .files
            .get(t)
            .ok_or(Fault::Invalid(format!("no file for time point {t}")))?;
        let ds = open_single(f, self.settings).map_err(|e| Fault::Invalid(e.to_string()))?;
        let ch = ds
            .info
            .channels
            .get(c)
            .ok_or(Fault::NoChannel(c, ds.info.channels.len()))?;
        if ch.dims != self.dims {
            return Err(Fault::Invalid(format!(
                "time point {t} is {:?} voxels, the first file {:?}",
                ch.dims, self.dims
            )));
        }
        ds.reader.read(c, 0, limits, progress)
    }
}

/// Opens a sequence: the first file's headers stand for every time point.
pub fn open(path: &Path, files: Vec<PathBuf>, settings: IoSettings) -> Result<Dataset, IoError> {
    let first = files.first().cloned().unwrap_or_else(|| path.to_path_buf());
    let ds = open_single(&first, settings)?;
    let mut info = ds.info.clone();
    info.path = path.to_path_buf();
    info.format = format!("{}-sequence", info.format);
    info.time_points = files.len();
    info.sequence = files.clone();
    let dims = info.channels.first().map(|c| c.dims).unwrap_or([0; 3]);
    Ok(Dataset::new(
        info,
        ds.header_max,
        Box::new(SequenceReader {
            files,
            settings,
            dims,
        }),
        settings,
    ))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn time_ids() {
        assert_eq!(
            split_time("zf_T0012.tif"),
            Some(("zf".into(), 12, "tif".into()))
        );
        assert_eq!(
            split_time("a_T1_T3.nrrd"),
            Some(("a_T1".into(), 3, "nrrd".into()))
        );
        assert_eq!(split_time("zf_T.tif"), None);
        assert_eq!(split_time("zf.tif"), None);
    }
}
