//! Reading and writing volume files: TIFF (plain, ImageJ hyperstack, OME-TIFF, tifffile shaped,
//! FluoRender `_T` time sequences), NRRD (`.nrrd`, `.nhdr`), and FluoRender's `.msk` / `.lbl`
//! side files. No GL, no CL.
//!
//! ## Pipeline
//!
//! ```text
//! path ─► sequence::detect (name_T0001.tif…) ─► open_single ─► detect (magic, then extension)  format.rs
//!         │ format::open_as: headers only ─► Dataset { DatasetInfo, Box<dyn ChannelReader> }   dataset.rs
//!         │     tiff::TiffReader (IFDs, ImageJ / OME / shaped metadata)                         tiff/
//!         │     nrrd::NrrdReader (header, then the data stream)                                 nrrd/
//!         ▼ Dataset::load(c, t): Limits checked, read, max_value, cached under the budget       limits.rs
//! Volume ─► write_volume / write_channels / write_streamed (TIFF or NRRD by extension)        write.rs
//! Mask, LabelVolume ◄─► read_mask / write_mask / read_labels / write_labels                    side.rs
//! Scene::from_files: the channels of files as lazily read scene sources                  scene_source.rs
//! errors: Fault (found by a parser) ─ Fault::at(path) ─► IoError (names the file, what to do)  error.rs
//! ```
//!
//! A format is a variant of [`Format`] with a row in each function of `format.rs`
//! (detection, open, writability) plus its reader and writer module.
//!
//! ## Lazy and bounded
//!
//! [`open`] reads headers only and gives a [`Dataset`]: channels × time points with dims,
//! spacing, unit and sample type ([`DatasetInfo`](crate::volume::DatasetInfo)). [`Dataset::load`] reads one channel at one
//! time point into a [`Volume`](crate::volume::Volume) when it is needed; loaded volumes are kept in a cache bounded by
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
//!
//! ## Deliberate differences from FluoRender
//!
//! * Float and 32/64-bit integer data stay float instead of being converted to 16-bit.
//! * Own parsers with limits: a header claiming more bytes than the file holds or than
//!   `FLUORENDER_MAX_ALLOC_MB` allows is refused before anything is allocated.
//! * Writing: TIFF (ImageJ hyperstack, optionally LZW/Deflate, BigTIFF past 4 GiB) and NRRD
//!   only.
//!
//! ## Where it fails (each case has a test)
//!
//! * Every file of the bad-input corpus `tests/bad/` is an error naming the file, never a
//!   panic or a giant allocation (`tests/it/io_bad.rs`); `info` exits 1 with one line each.
//! * Overflowing dims are refused (`limits::tests::limits_refuse_overflowing_dims`).
//! * A side file whose size differs from its channel is an error, not a mask
//!   (`tests/it/io_nrrd.rs` `side_files_follow_fluorender_naming_and_load_with_their_data`).
//! * NRRD `byte skip` below −1 is refused (`tests/it/io_nrrd.rs` `pynrrd_byte_skip_rules`).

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
