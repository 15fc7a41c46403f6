//! OpenCL: device choice, contexts, the kernel library of `opencl/`, and the GL⇄CL bridge.
//!
//! Every compute operation of the program has an OpenCL implementation and a plain Rust one
//! (the reference in tests, and the fallback). With no OpenCL platform at all the program runs,
//! says so once (see [`open`]) and uses the Rust implementations.
//!
//! GL sharing (`cl_khr_gl_sharing`) is decided from the device's extension string only
//! ([`has_gl_sharing`]); when absent — as on llvmpipe + PoCL — data go through host memory,
//! which stays authoritative ([`bridge`]).

pub mod bridge;
mod context;
pub mod device;
pub mod filter;
pub mod selftest;

pub use bridge::InteropPath;
pub use context::{ComputeContext, ComputeError};
pub use device::{choose, inventory, ClDevice, ClDeviceInfo, ClInventory, ClPlatformInfo};

use crate::assets::Assets;
use std::sync::Once;

/// Whether an OpenCL extension string lists `cl_khr_gl_sharing` (the only test: the loader
/// returns non-null sharing entry points whether or not the driver supports them).
pub fn has_gl_sharing(extensions: &str) -> bool {
    extensions
        .split_whitespace()
        .any(|e| e == "cl_khr_gl_sharing")
}

/// Which implementation runs a compute operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// OpenCL kernels from `opencl/`.
    Opencl,
    /// The plain Rust (rayon) implementation.
    Rust,
}

static NO_CL_ONCE: Once = Once::new();

/// Opens the chosen device (see [`device::choose`]). With no OpenCL device it logs one warning
/// per process and returns `Ok(None)`, so callers fall back to Rust. A `--cl-device` that
/// matches nothing is an error.
pub fn open(
    selector: Option<&str>,
    assets: &Assets,
) -> Result<Option<ComputeContext>, ComputeError> {
    let dev = choose(selector).map_err(|e| ComputeError::Device(e.to_string()))?;
    match dev {
        Some(d) => ComputeContext::new(d, assets.clone()).map(Some),
        None => {
            NO_CL_ONCE.call_once(|| {
                tracing::warn!("no OpenCL device found; using the Rust implementations (install pocl-opencl-icd for OpenCL)");
            });
            Ok(None)
        }
    }
}
