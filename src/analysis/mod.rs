//! Analysis: connected components, their statistics table, rulers and intensity profiles,
//! channel arithmetic and colocalisation (FluoRender's `Component/`, `Distance/`,
//! `Calculate/`; reference §5).
//!
//! Everything here takes [`Volume`](crate::volume::Volume) /
//! [`Mask`](crate::volume::Mask) / [`LabelVolume`](crate::volume::LabelVolume) and returns
//! plain data, so the command line (`fluorender components | measure | calc`) is a thin layer.
//! Compute paths with an OpenCL implementation ([`components::label_opencl`]) have a plain Rust
//! reference that the tests compare them with; this module never touches GL.
//!
//! | file | what |
//! |---|---|
//! | [`components`] | exact 6/18/26-connected labelling: run-based union-find (Rust, parallel by slabs) and label-equivalence kernels (OpenCL); size filter |
//! | [`growth`] | FluoRender's own generator: shuffled Morton ids, stochastic max-label growth with the stop function |
//! | [`stats`] | the per-component table `ID PosX PosY PosZ SumN SumI PhysN PhysI SurfN SurfI Mean Sigma Min Max Dist PcaL` + bounding box |
//! | [`pick`] | the voxel along the view ray through a pixel (brightest, or first above a threshold): where a clicked ruler point goes |
//! | [`rulers`] | line, polyline, protractor and locator rulers; lengths, angles, trilinear intensity profiles and their chart |
//! | [`calc`] | add, subtract, divide, intersect, apply mask, fill holes, with FluoRender's result naming |
//! | [`colocalize`] | colocalisation matrix, methods 0 (dot product), 1 (min value), 2 (threshold) |
//! | [`bench`](mod@bench) | the components benchmark behind `fluorender bench --suite components` |

pub mod bench;
pub mod calc;
pub mod colocalize;
pub mod components;
pub mod growth;
pub mod pick;
pub mod rulers;
pub mod stats;

use std::path::PathBuf;

/// Errors of the analysis functions.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// Two inputs that must have the same size do not.
    #[error("{what}: dims {a:?} and {b:?} differ; use inputs of the same size")]
    DimsMismatch {
        /// What was being combined.
        what: String,
        /// First dims.
        a: [u32; 3],
        /// Second dims.
        b: [u32; 3],
    },
    /// A parameter is out of range.
    #[error("{0}")]
    Invalid(String),
    /// The volume is too large for 32-bit label ids.
    #[error("{0}: too many voxels or runs for 32-bit labels; crop the volume")]
    TooLarge(String),
    /// An OpenCL step failed.
    #[error(transparent)]
    Compute(#[from] crate::compute::ComputeError),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A rulers file is not valid JSON of the documented form.
    #[error("{}: {message}; see README \"Rulers file\" for the format", path.display())]
    Rulers {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Drawing a chart failed.
    #[error("{}: chart drawing failed: {message}", path.display())]
    Chart {
        /// The file.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
}

impl AnalysisError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        AnalysisError::Io {
            path: path.into(),
            source,
        }
    }
}

/// Number of voxels of `dims`.
pub(crate) fn voxel_count(dims: [u32; 3]) -> usize {
    dims.iter().map(|&d| d as usize).product()
}

/// Fails unless `mask` has `vol`'s size (dims and data length): every operation that reads a
/// channel through a selection mask checks it first.
pub(crate) fn check_mask(
    vol: &crate::volume::Volume,
    mask: &crate::volume::Mask,
) -> Result<(), AnalysisError> {
    if vol.dims != mask.dims || mask.data.len() != vol.voxel_count() {
        return Err(AnalysisError::DimsMismatch {
            what: format!("mask of {:?}", vol.name),
            a: vol.dims,
            b: mask.dims,
        });
    }
    Ok(())
}
