//! Writing volumes: one or several channels to TIFF (ImageJ hyperstack) or NRRD, by extension,
//! or streamed one channel at a time ([`write_streamed`], what `convert` uses).

use super::format::{ext, writable};
use super::{nrrd, tiff, Fault, IoError};
use crate::volume::{SampleType, Volume, Voxels};
use std::path::Path;

/// Writes one volume, by extension: `.tif/.tiff` (ImageJ TIFF with spacing and unit),
/// `.nrrd` (NRRD, attached raw data), `.nhdr` (detached header + `<stem>.raw`).
pub fn write_volume(path: &Path, vol: &Volume) -> Result<(), IoError> {
    write_channels(path, &[vol], WriteOptions::default())
}

/// Options for [`write_channels`].
#[derive(Clone, Copy, Debug, Default)]
pub struct WriteOptions {
    /// gzip-compress NRRD data.
    pub gzip: bool,
    /// TIFF strip compression.
    pub tiff_compression: tiff::write::Compression,
    /// Force BigTIFF on or off (`None`: only past 4 GiB).
    pub bigtiff: Option<bool>,
}

/// Writes volumes of the same dims and sample type as the channels of one file (TIFF:
/// ImageJ hyperstack; NRRD: a 4th axis).
pub fn write_channels(path: &Path, vols: &[&Volume], opts: WriteOptions) -> Result<(), IoError> {
    let first = vols.first().ok_or_else(|| IoError::Unwritable {
        path: path.to_path_buf(),
        reason: "no channel to write".into(),
    })?;
    for v in vols {
        if v.dims != first.dims || v.voxels.sample_type() != first.voxels.sample_type() {
            return Err(IoError::Unwritable {
                path: path.to_path_buf(),
                reason: format!(
                    "channels differ in dims or type ({:?} {:?} vs {:?} {:?})",
                    v.dims,
                    v.voxels.sample_type(),
                    first.dims,
                    first.voxels.sample_type()
                ),
            });
        }
    }
    let st = first.voxels.sample_type();
    let n = vols.len();
    let get = |c: usize| -> Result<std::borrow::Cow<'_, Volume>, Fault> {
        Ok(std::borrow::Cow::Borrowed(vols[c]))
    };
    write_streamed(
        path,
        first.dims,
        st,
        first.spacing,
        &first.unit,
        n,
        1,
        &mut |c, _t| get(c),
        opts,
    )
}

/// Writes `channels × frames` volumes fetched one at a time by `get(c, t)` (so a converter
/// holds one channel in memory). NRRD holds one time point.
#[allow(clippy::too_many_arguments)]
pub fn write_streamed<'a>(
    path: &Path,
    dims: [u32; 3],
    st: SampleType,
    spacing: [f64; 3],
    unit: &str,
    channels: usize,
    frames: usize,
    get: &mut dyn FnMut(usize, usize) -> Result<std::borrow::Cow<'a, Volume>, Fault>,
    opts: WriteOptions,
) -> Result<(), IoError> {
    let check = |v: &Volume| -> Result<(), Fault> {
        if v.dims != dims || v.voxels.sample_type() != st {
            return Err(Fault::Invalid(format!(
                "channel {} is {:?} {:?}, expected {dims:?} {st:?}",
                v.name,
                v.dims,
                v.voxels.sample_type()
            )));
        }
        Ok(())
    };
    let kind = writable(path)?;
    if matches!(ext(path).as_str(), "msk" | "lbl") {
        return Err(IoError::Unwritable {
            path: path.to_path_buf(),
            reason: "a .msk/.lbl holds a mask or labels: write it with write_mask / write_labels, \
                     or give a volume a .nrrd or .tif name"
                .into(),
        });
    }
    let result = if kind == "tiff" {
        let (bits, fmt) = match st {
            SampleType::U8 => (8, 1),
            SampleType::U16 => (16, 1),
            SampleType::F32 => (32, 3),
        };
        let plan = tiff::write::Plan {
            dims,
            bits,
            sample_format: fmt,
            channels,
            frames,
            spacing,
            unit: unit.to_string(),
            compression: opts.tiff_compression,
            bigtiff: opts.bigtiff,
        };
        tiff::write::write(path, &plan, |c, t, w| {
            let v = get(c, t)?;
            check(&v)?;
            write_voxels(w, &v.voxels)?;
            Ok(Some(match st {
                SampleType::U16 => (0.0, v.max_value),
                _ => crate::volume::histogram::value_range(&v.voxels),
            }))
        })
    } else {
        if frames > 1 {
            return Err(IoError::Unwritable {
                path: path.to_path_buf(),
                reason: format!(
                    "NRRD holds one time point, the data has {frames}: pick one with --time"
                ),
            });
        }
        let scalar = match st {
            SampleType::U8 => nrrd::Scalar::U8,
            SampleType::U16 => nrrd::Scalar::U16,
            SampleType::F32 => nrrd::Scalar::F32,
        };
        let plan = nrrd::NrrdPlan {
            scalar,
            dims,
            channels,
            spacing,
            unit: unit.to_string(),
            encoding: if opts.gzip {
                nrrd::Encoding::Gzip
            } else {
                nrrd::Encoding::Raw
            },
        };
        nrrd::write(path, &plan, |c, w| {
            let v = get(c, 0)?;
            check(&v)?;
            write_voxels(w, &v.voxels)
        })
    };
    result.map_err(|f| f.at(path))
}

fn write_voxels(w: &mut dyn std::io::Write, v: &Voxels) -> Result<(), Fault> {
    match v {
        Voxels::U8(d) => w.write_all(d),
        Voxels::U16(d) => tiff::write::put_le(w, d, |x| x.swap_bytes()),
        Voxels::F32(d) => tiff::write::put_le(w, d, |x| f32::from_bits(x.to_bits().swap_bytes())),
    }
    .map_err(Fault::Io)
}
