//! FluoRender's side files: selection masks (`.msk`, 8-bit) and component labels (`.lbl`,
//! 32-bit), as NRRD or TIFF.

use super::format::writable;
use super::{detect, nrrd, tiff, ChannelReader, Fault, Format, IoError, Limits, Progress};
use crate::volume::{LabelVolume, Mask, SampleType, Voxels};
use std::path::Path;

/// Reads a mask: `.msk`/`.nrrd` (3-D uint8 NRRD) or `.tif` (8-bit TIFF).
pub fn read_mask(path: &Path) -> Result<Mask, IoError> {
    match detect(path)? {
        Format::Nrrd => {
            let r = nrrd::NrrdReader::open(path).map_err(|f| f.at(path))?;
            let data = r.read_mask().map_err(|f| f.at(path))?;
            Ok(Mask {
                dims: r.header.dims(),
                data,
            })
        }
        Format::Tiff => {
            let r = tiff::TiffReader::open(path).map_err(|f| f.at(path))?;
            if r.header.sample_type != SampleType::U8 || r.header.channels != 1 {
                return Err(IoError::Invalid {
                    path: path.to_path_buf(),
                    reason: "a mask TIFF must be one 8-bit channel".into(),
                });
            }
            match r
                .read(0, 0, &Limits::default(), &Progress::none())
                .map_err(|f| f.at(path))?
            {
                Voxels::U8(data) => Ok(Mask {
                    dims: r.header.dims,
                    data,
                }),
                _ => Err(Fault::Invalid("mask data".into()).at(path)),
            }
        }
    }
}

/// Writes a mask: `.msk`/`.nrrd` as 3-D uint8 NRRD with spacing (FluoRender's `MSKWriter`),
/// `.tif` as 8-bit TIFF.
pub fn write_mask(path: &Path, m: &Mask, spacing: [f64; 3]) -> Result<(), IoError> {
    let want = m.dims.iter().map(|&d| d as usize).product::<usize>();
    if m.data.len() != want {
        return Err(IoError::Unwritable {
            path: path.to_path_buf(),
            reason: format!("mask has {} voxels for dims {:?}", m.data.len(), m.dims),
        });
    }
    let r = match writable(path)? {
        "tiff" => {
            let plan = tiff::write::Plan {
                dims: m.dims,
                bits: 8,
                sample_format: 1,
                channels: 1,
                frames: 1,
                spacing,
                unit: String::new(),
                compression: tiff::write::Compression::None,
                bigtiff: None,
            };
            tiff::write::write(path, &plan, |_, _, w| {
                w.write_all(&m.data).map_err(Fault::Io)?;
                Ok(None)
            })
        }
        _ => {
            let plan = nrrd::NrrdPlan {
                scalar: nrrd::Scalar::U8,
                dims: m.dims,
                channels: 1,
                spacing,
                unit: String::new(),
                encoding: nrrd::Encoding::Raw,
            };
            nrrd::write(path, &plan, |_, w| w.write_all(&m.data).map_err(Fault::Io))
        }
    };
    r.map_err(|f| f.at(path))
}

/// Reads a label volume: `.lbl`/`.nrrd` (3-D uint32/int32 NRRD) or `.tif` (32-bit unsigned TIFF).
pub fn read_labels(path: &Path) -> Result<LabelVolume, IoError> {
    match detect(path)? {
        Format::Nrrd => {
            let r = nrrd::NrrdReader::open(path).map_err(|f| f.at(path))?;
            let labels = r.read_labels().map_err(|f| f.at(path))?;
            Ok(LabelVolume {
                dims: r.header.dims(),
                spacing: r.header.spacing,
                labels,
            })
        }
        Format::Tiff => {
            let r = tiff::TiffReader::open(path).map_err(|f| f.at(path))?;
            let labels = r.read_u32().map_err(|f| f.at(path))?;
            Ok(LabelVolume {
                dims: r.header.dims,
                spacing: r.header.spacing,
                labels,
            })
        }
    }
}

/// Writes a label volume: `.lbl`/`.nrrd` as 3-D uint32 NRRD, `.tif` as 32-bit unsigned TIFF.
pub fn write_labels(path: &Path, l: &LabelVolume) -> Result<(), IoError> {
    let want = l.dims.iter().map(|&d| d as usize).product::<usize>();
    if l.labels.len() != want {
        return Err(IoError::Unwritable {
            path: path.to_path_buf(),
            reason: format!(
                "label volume has {} voxels for dims {:?}",
                l.labels.len(),
                l.dims
            ),
        });
    }
    let r = match writable(path)? {
        "tiff" => {
            let plan = tiff::write::Plan {
                dims: l.dims,
                bits: 32,
                sample_format: 1,
                channels: 1,
                frames: 1,
                spacing: l.spacing,
                unit: String::new(),
                compression: tiff::write::Compression::None,
                bigtiff: None,
            };
            tiff::write::write(path, &plan, |_, _, w| {
                tiff::write::put_le(w, &l.labels, |x| x.swap_bytes()).map_err(Fault::Io)?;
                Ok(None)
            })
        }
        _ => {
            let plan = nrrd::NrrdPlan {
                scalar: nrrd::Scalar::U32,
                dims: l.dims,
                channels: 1,
                spacing: l.spacing,
                unit: String::new(),
                encoding: nrrd::Encoding::Raw,
            };
            nrrd::write(path, &plan, |_, w| {
                tiff::write::put_le(w, &l.labels, |x| x.swap_bytes()).map_err(Fault::Io)
            })
        }
    };
    r.map_err(|f| f.at(path))
}
