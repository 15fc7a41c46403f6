//! The formats: which one a file is (magic bytes first, then the extension), how each is
//! opened as a [`Dataset`], and which extensions can be written. A new format is one variant
//! of [`Format`] and a row in each function here, plus its reader and writer module.

use super::{channel_name, nrrd, tiff, Dataset, Fault, IoError, IoSettings};
use crate::volume::{ChannelInfo, DatasetInfo, SampleType};
use std::path::Path;

/// The formats recognised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// TIFF of any flavour.
    Tiff,
    /// NRRD (attached or detached).
    Nrrd,
}

/// The format of `path`, from its first bytes, else its extension.
pub fn detect(path: &Path) -> Result<Format, IoError> {
    let mut magic = [0u8; 8];
    let n = {
        use std::io::Read;
        let mut f = std::fs::File::open(path).map_err(|e| Fault::Io(e).at(path))?;
        let mut n = 0;
        while n < 8 {
            match f.read(&mut magic[n..]) {
                Ok(0) => break,
                Ok(k) => n += k,
                Err(e) => return Err(Fault::Io(e).at(path)),
            }
        }
        n
    };
    let m = &magic[..n];
    if m.starts_with(b"II*\0")
        || m.starts_with(b"MM\0*")
        || m.starts_with(b"II+\0")
        || m.starts_with(b"MM\0+")
    {
        return Ok(Format::Tiff);
    }
    if m.starts_with(b"NRRD") {
        return Ok(Format::Nrrd);
    }
    match ext(path).as_str() {
        "tif" | "tiff" => {
            Err(Fault::Invalid("not a TIFF file (wrong magic bytes)".into()).at(path))
        }
        "nrrd" | "nhdr" | "msk" | "lbl" => {
            Err(Fault::Invalid("not a NRRD file (no NRRD000x magic line)".into()).at(path))
        }
        _ => Err(IoError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}

pub(super) fn ext(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Opens `path` (headers only) as `format`: the dataset's channels and time points, named
/// as FluoRender names them ([`channel_name`]).
pub(super) fn open_as(
    format: Format,
    path: &Path,
    settings: IoSettings,
) -> Result<Dataset, IoError> {
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    match format {
        Format::Tiff => {
            let r = tiff::TiffReader::open(path).map_err(|f| f.at(path))?;
            let h = &r.header;
            let header_max = match h.sample_type {
                SampleType::U8 => Some(255.0),
                SampleType::U16 => h.max.filter(|m| *m > 0.0),
                SampleType::F32 => None,
            };
            let channels = (0..h.channels)
                .map(|i| ChannelInfo {
                    index: i,
                    name: channel_name(&file_name, i, h.channels),
                    label: h.channel_names.get(i).cloned().flatten(),
                    source: path.to_path_buf(),
                    dims: h.dims,
                    spacing: h.spacing,
                    unit: h.unit.clone(),
                    sample_type: h.sample_type,
                    max_value: header_max,
                })
                .collect();
            let info = DatasetInfo {
                path: path.to_path_buf(),
                format: h.format.to_string(),
                channels,
                time_points: h.frames.max(1),
                sequence: Vec::new(),
            };
            Ok(Dataset::new(info, header_max, Box::new(r), settings))
        }
        Format::Nrrd => {
            let r = nrrd::NrrdReader::open(path).map_err(|f| f.at(path))?;
            let h = &r.header;
            let st = h.scalar.sample_type();
            let header_max = (st == SampleType::U8).then_some(255.0);
            let nc = h.channels();
            let channels = (0..nc)
                .map(|i| ChannelInfo {
                    index: i,
                    name: channel_name(&file_name, i, nc),
                    label: None,
                    source: path.to_path_buf(),
                    dims: h.dims(),
                    spacing: h.spacing,
                    unit: h.unit.clone(),
                    sample_type: st,
                    max_value: header_max,
                })
                .collect();
            let info = DatasetInfo {
                path: path.to_path_buf(),
                format: "nrrd".into(),
                channels,
                time_points: 1,
                sequence: Vec::new(),
            };
            Ok(Dataset::new(info, header_max, Box::new(r), settings))
        }
    }
}

/// The writer of `path`'s extension: `"tiff"` or `"nrrd"` (`.msk`/`.lbl` are NRRD).
pub(super) fn writable(path: &Path) -> Result<&'static str, IoError> {
    match ext(path).as_str() {
        "tif" | "tiff" => Ok("tiff"),
        "nrrd" | "nhdr" | "msk" | "lbl" => Ok("nrrd"),
        _ => Err(IoError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
