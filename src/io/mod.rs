//! Reading and writing volume files: TIFF (plain, ImageJ hyperstack, OME-TIFF, tifffile shaped,
//! FluoRender `_T` time sequences), NRRD (`.nrrd`, `.nhdr`), and FluoRender's `.msk` / `.lbl`
//! side files. No GL, no CL.
//!
//! ## Lazy and bounded
//!
//! [`open`] reads headers only and gives a [`Dataset`]: channels × time points with dims,
//! spacing, unit and sample type ([`DatasetInfo`]). [`Dataset::load`] reads one channel at one
//! time point into a [`Volume`] when it is needed; loaded volumes are kept in a cache bounded by
//! a host-memory budget ([`IoSettings::memory_budget`]) and dropped least-recently-used first.
//! Before any allocation the size a header claims is checked against the file length and
//! against [`Limits::max_bytes`], so a lying header is refused, never allocated.
//!
//! ## Sample types
//!
//! Volumes keep u8 / u16 / f32 (float stays float). Other stored types map as follows (TIFF and
//! NRRD alike): int8 → u8 `+128`; int16 → u16 `+32768` (FluoRender's signed short rule);
//! int32 / uint32 / int64 / uint64 / double → f32 (values kept, exact below 2²⁴). Masks are
//! uint8 and labels uint32 exactly.
//!
//! ## Use
//!
//! ```no_run
//! use fluorender::io;
//! use std::path::Path;
//! # fn main() -> Result<(), io::IoError> {
//! // One channel, FluoRender's name / spacing / unit / max_value set:
//! let vol = io::read_volume(Path::new("zf_ch01.tif"), None, None)?;
//! io::write_volume(Path::new("zf_ch01.nrrd"), &vol)?;
//! // Headers only, then channels on demand under the memory budget:
//! let ds = io::open(Path::new("hyperstack.tif"))?;
//! for c in 0..ds.info.channels.len() {
//!     let v = ds.load(c, 0)?; // Arc<Volume>, cached
//!     let _mask = ds.load_mask(c, 0)?; // <base>[_T<t>][_C<c>].msk beside the data, if any
//!     println!("{} max {}", v.name, v.max_value);
//! }
//! # Ok(())
//! # }
//! ```
//!
//! ## Names
//!
//! A channel's name is FluoRender's: the file name, plus `_Ch<n>` (1-based) when the file has
//! several channels. Mask and label side files are `<data path without extension>[_T<t>][_C<c>]
//! .msk|.lbl` (`_T` only with several time points, `_C` only with several channels;
//! `TIFReader::GetCurMaskName`), see [`side_file`].

pub mod bench;
mod dataset;
mod error;
mod format;
mod limits;
pub mod nrrd;
pub mod scene_source;
pub mod sequence;
mod side;
pub mod source;
pub mod tiff;
mod write;

pub use dataset::{
    channel_name, open, open_single, open_with, read_volume, side_file, ChannelReader, Dataset,
};
pub use error::{Fault, IoError};
pub use format::{detect, Format};
pub use limits::{physical_memory, IoSettings, Limits, Progress};
pub use side::{read_labels, read_mask, write_labels, write_mask};
pub use write::{write_channels, write_streamed, write_volume, WriteOptions};
