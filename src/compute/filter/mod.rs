//! Filters: user-written OpenCL kernels in FluoRender's `kernel_main` form, and the built-in
//! filters (FluoRender's shipped `CL_code/*.cl` operations) in OpenCL and in Rust.
//!
//! # The kernel contract (FluoRender's `KernelExecutor`)
//!
//! A user kernel is an OpenCL C source defining
//!
//! ```c
//! __kernel void kernel_main(read_only image3d_t data, __global DWL* result,
//!                           unsigned int x, unsigned int y, unsigned int z)
//! ```
//!
//! * `data` is the channel as a `CL_R` image: `UNORM_INT8` for 8-bit channels, `UNORM_INT16`
//!   for 16-bit ones, so `read_imagef(...).x` is the raw value / 255 or / 65535 (FluoRender's
//!   `scalar_scale` is **not** applied).
//! * For 16-bit channels the lines starting `#define DWL `, `#define VSCL `,
//!   `#define MAX_INT ` become `unsigned short`, `65535`, `<max_value>f` (the old value stays
//!   on the line as a comment, so line numbers do not move); 8-bit sources keep their own.
//! * **Float channels** (FluoRender converts them to 16-bit; we keep them float): `data` is a
//!   `CL_R`/`CL_FLOAT` image holding `value / max_value`, so kernels see `[0, 1]` as for
//!   integer channels; `DWL` becomes `float`, `VSCL` and `MAX_INT` become `<max_value>f`, so
//!   the usual `result[i] = clamp(v, 0, 1) * VSCL` stores the channel's own units; and the
//!   program is built with `-D FLUORENDER_FLOAT=1`.
//! * The global size is the brick's size, one work-item per voxel; `get_global_id` is the
//!   voxel's coordinate in the brick image and `x, y, z` are that image's dims; write
//!   `result[x*y*k + x*j + i]` (use `x, y, z`, not `get_global_size`). Bricks and halos: below.
//! * The result becomes a new channel `<name>_CL`; with `in_place`, or when the source's name
//!   already contains `_CL` (FluoRender's rule), it replaces the source (the result buffer then
//!   starts as the source's data rather than zeros). `repeat` n runs n − 1 further in-place
//!   passes on the result.
//!
//! # Bricks
//!
//! Bricks are laid out as FluoRender's (one-voxel overlap, `brick_size` per side at most).
//! Each brick's image is the brick plus a halo (`reach` of a built-in; `halo`, default
//! [`DEFAULT_USER_HALO`], for user kernels), clipped at the volume border, and the kernel runs
//! with a global work offset: a kernel that reads no further than the halo gives exactly the
//! single-brick result, without seams. Each run writes into its own result buffer with checked
//! guard bands, so a kernel writing out of range is reported and changes no channel.
//!
//! # Backends
//!
//! Every built-in has an OpenCL kernel (`opencl/filters/`) and a Rust one ([`rust`]); which
//! runs by default was measured ([`BuiltinFilter::default_backend`], [`bench`](mod@bench)). User kernels
//! run only on OpenCL.

pub mod bench;
pub mod builtin;
mod opencl;
pub mod rust;
pub mod user;

pub use builtin::BuiltinFilter;
pub use opencl::brick_boxes;

use crate::assets::{AssetKind, Assets};
use crate::compute::{Backend, ComputeContext, ComputeError};
use crate::volume::{default_max_value, SampleType, Volume, VoxelBox, Voxels};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Default brick size (voxels per side), FluoRender's `force_brick_size` default.
pub const DEFAULT_BRICK_SIZE: u32 = 256;
/// Default halo of user kernels: the reach (voxels per axis) a kernel may read from the voxel
/// it writes and still give seamless bricks. FluoRender's 7×7×7 Gaussian needs 3, its 11×11
/// slow 2-D Gaussian 5; raise it (`--halo`) for wider kernels.
pub const DEFAULT_USER_HALO: u32 = 8;

/// Errors of the filters, naming the kernel file and what to do.
#[derive(Debug, thiserror::Error)]
pub enum FilterError {
    /// The kernel file could not be read.
    #[error("cannot read kernel {path}: {source}")]
    ReadKernel {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The kernel did not compile; `log` is the compiler's, with the user's line numbers.
    #[error(
        "kernel {file} did not build on {device}; compiler messages (lines of {file}):\n{log}"
    )]
    Build {
        /// The kernel file.
        file: String,
        /// The device.
        device: String,
        /// The compiler log, locations pointing at `file`.
        log: String,
    },
    /// The program has no `kernel_main`.
    #[error("kernel {file} defines no `__kernel void kernel_main(...)`{}; FluoRender runs the kernel named kernel_main", found_list(.found))]
    NoKernelMain {
        /// The kernel file.
        file: String,
        /// The kernels it does define.
        found: Vec<String>,
    },
    /// `kernel_main` does not take FluoRender's arguments.
    #[error("kernel_main in {file} has the wrong signature: {problem}; declare it as {expected}")]
    Signature {
        /// The kernel file.
        file: String,
        /// What is wrong.
        problem: String,
        /// The signature expected for this channel.
        expected: String,
    },
    /// The device ran out of memory or resources.
    #[error("kernel {file} ran out of resources on {device} ({what}, brick at {:?} of {:?} voxels): {message}; try a smaller --brick-size", .brick.offset, .brick.size)]
    OutOfResources {
        /// The kernel file.
        file: String,
        /// The device.
        device: String,
        /// The call that failed.
        what: String,
        /// The brick (or brick image) being run.
        brick: VoxelBox,
        /// The driver's message.
        message: String,
    },
    /// Another OpenCL call failed.
    #[error("OpenCL {what} failed for kernel {file} on {device}: {message}")]
    Call {
        /// The kernel file.
        file: String,
        /// The device.
        device: String,
        /// The call.
        what: String,
        /// The driver's message.
        message: String,
    },
    /// The kernel wrote outside its result buffer (into the guard bands).
    #[error("kernel {file} wrote outside its result buffer on the brick at {:?} ({before} element(s) before it and {after} after it changed); the result was discarded and no channel was changed. Write result[x*y*k + x*j + i] with (i, j, k) = get_global_id, below x*y*z = {}", .brick.offset, image_dims.iter().map(|&d| d as u64).product::<u64>())]
    OutOfRange {
        /// The kernel file.
        file: String,
        /// The brick.
        brick: VoxelBox,
        /// Dims of the brick's image (`x, y, z`).
        image_dims: [u32; 3],
        /// Guard elements changed before the buffer.
        before: usize,
        /// Guard elements changed after it.
        after: usize,
    },
    /// `--backend rust` with a user kernel.
    #[error("{file}: --backend rust runs only the built-in filters (--builtin NAME); a user kernel runs on OpenCL (--backend opencl)")]
    RustNeedsBuiltin {
        /// The kernel file.
        file: String,
    },
    /// OpenCL was needed but there is no device.
    #[error("no OpenCL device to run {what}; install an OpenCL driver (e.g. pocl-opencl-icd, see `fluorender doctor`) or run a built-in filter with --backend rust")]
    NoDevice {
        /// What needed it.
        what: String,
    },
    /// A parameter is out of range.
    #[error("{0}")]
    BadOption(String),
    /// Another OpenCL-layer error.
    #[error(transparent)]
    Compute(ComputeError),
}

fn found_list(found: &[String]) -> String {
    if found.is_empty() {
        String::new()
    } else {
        format!(" (it defines: {})", found.join(", "))
    }
}

impl FilterError {
    /// Whether the user asked for something impossible (exit status 2) rather than a run failing.
    pub fn is_usage(&self) -> bool {
        matches!(
            self,
            FilterError::RustNeedsBuiltin { .. } | FilterError::BadOption(_)
        )
    }

    fn call(cl: &ComputeContext, file: &str, brick: &VoxelBox, what: &str, e: ocl::Error) -> Self {
        use ocl::core::Status as S;
        let message = e.to_string().trim().to_string();
        let oor = matches!(
            e.api_status(),
            Some(S::CL_OUT_OF_RESOURCES)
                | Some(S::CL_MEM_OBJECT_ALLOCATION_FAILURE)
                | Some(S::CL_OUT_OF_HOST_MEMORY)
                | Some(S::CL_INVALID_IMAGE_SIZE)
                | Some(S::CL_INVALID_BUFFER_SIZE)
        ) || is_resource_message(&message);
        let (file, device, what) = (file.to_string(), cl.device_name().to_string(), what.into());
        if oor {
            FilterError::OutOfResources {
                file,
                device,
                what,
                brick: *brick,
                message,
            }
        } else {
            FilterError::Call {
                file,
                device,
                what,
                message,
            }
        }
    }

    fn from_compute(file: &str, brick: &VoxelBox, e: ComputeError) -> Self {
        match e {
            ComputeError::Call {
                what,
                device,
                message,
            } if is_resource_message(&message) => FilterError::OutOfResources {
                file: file.to_string(),
                device,
                what,
                brick: *brick,
                message,
            },
            e => FilterError::Compute(e),
        }
    }
}

fn is_resource_message(m: &str) -> bool {
    [
        "CL_OUT_OF_RESOURCES",
        "CL_MEM_OBJECT_ALLOCATION_FAILURE",
        "CL_OUT_OF_HOST_MEMORY",
        "CL_INVALID_IMAGE_SIZE",
        "CL_INVALID_BUFFER_SIZE",
    ]
    .iter()
    .any(|s| m.contains(s))
}

/// What to run.
#[derive(Clone, Debug)]
pub enum FilterKernel {
    /// A user kernel in FluoRender's form.
    User {
        /// Its file name, for messages.
        file: String,
        /// Its source.
        source: String,
    },
    /// A built-in filter.
    Builtin(BuiltinFilter),
}

impl FilterKernel {
    /// Reads a user kernel file.
    pub fn from_file(path: &Path) -> Result<Self, FilterError> {
        let source = std::fs::read_to_string(path).map_err(|source| FilterError::ReadKernel {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(FilterKernel::User {
            file: path.display().to_string(),
            source,
        })
    }

    /// The file (user) or `builtin NAME`, for messages.
    pub fn label(&self) -> String {
        match self {
            FilterKernel::User { file, .. } => file.clone(),
            FilterKernel::Builtin(b) => format!("builtin {b}"),
        }
    }
}

/// How to run a filter.
#[derive(Clone, Debug, PartialEq)]
pub struct FilterOptions {
    /// Backend; `None` = the measured default of a built-in (OpenCL for user kernels).
    pub backend: Option<Backend>,
    /// Passes (≥ 1): the second and later run in place on the result.
    pub repeat: u32,
    /// Replace the source instead of making `<name>_CL`.
    pub in_place: bool,
    /// Brick size, voxels per side (≥ 2).
    pub brick_size: u32,
    /// Halo for user kernels (voxels per axis); `None` = [`DEFAULT_USER_HALO`]. Built-ins use
    /// their own reach.
    pub halo: Option<u32>,
}

impl Default for FilterOptions {
    fn default() -> Self {
        Self {
            backend: None,
            repeat: 1,
            in_place: false,
            brick_size: DEFAULT_BRICK_SIZE,
            halo: None,
        }
    }
}

/// The result of [`filter_volume`].
#[derive(Clone, Debug)]
pub struct FilterOutput {
    /// The new channel (or the replacement of the source, with the source's name).
    pub volume: Volume,
    /// Which backend ran.
    pub backend: Backend,
    /// Bricks per pass (1 for the Rust backend, which runs on the whole volume).
    pub bricks: usize,
    /// Passes run.
    pub passes: u32,
    /// Milliseconds for all passes (including uploads, builds and read-backs).
    pub elapsed_ms: f64,
}

/// FluoRender's naming: `<name>_CL`, or the source's own name in place (also when it already
/// contains `_CL`).
pub fn output_name(source: &str, in_place: bool) -> String {
    if in_place || source.contains("_CL") {
        source.to_string()
    } else {
        format!("{source}_CL")
    }
}

/// Which backend runs `kernel` with `opts` when `cl` is (or is not) available.
pub fn resolve_backend(
    kernel: &FilterKernel,
    opts: &FilterOptions,
    cl_available: bool,
) -> Result<Backend, FilterError> {
    let backend = match (kernel, opts.backend) {
        (FilterKernel::User { file, .. }, Some(Backend::Rust)) => {
            return Err(FilterError::RustNeedsBuiltin { file: file.clone() })
        }
        (FilterKernel::User { .. }, _) => Backend::Opencl,
        (FilterKernel::Builtin(_), Some(b)) => b,
        (FilterKernel::Builtin(b), None) => {
            // The measured default, or Rust where there is no device.
            if cl_available {
                b.default_backend()
            } else {
                Backend::Rust
            }
        }
    };
    if backend == Backend::Opencl && !cl_available {
        return Err(FilterError::NoDevice {
            what: kernel.label(),
        });
    }
    Ok(backend)
}

/// Runs a filter on one channel and returns the result channel; `volume` is not changed.
/// `cl` is the OpenCL context (None when there is no device); `assets` supplies the built-in
/// kernels.
pub fn filter_volume(
    cl: Option<&ComputeContext>,
    assets: &Assets,
    volume: &Volume,
    kernel: &FilterKernel,
    opts: &FilterOptions,
) -> Result<FilterOutput, FilterError> {
    if opts.repeat == 0 {
        return Err(FilterError::BadOption(
            "--repeat 0: a filter runs at least once".into(),
        ));
    }
    if opts.brick_size < 2 {
        return Err(FilterError::BadOption(format!(
            "--brick-size {} is too small: bricks need at least 2 voxels per side",
            opts.brick_size
        )));
    }
    let backend = resolve_backend(kernel, opts, cl.is_some())?;
    let t0 = Instant::now();
    let in_place = opts.in_place || volume.name.contains("_CL");
    let mut current = volume.clone();
    let mut bricks = 1;
    for pass in 0..opts.repeat {
        let voxels = match (backend, kernel, cl) {
            (Backend::Rust, FilterKernel::Builtin(b), _) => rust::run_builtin(*b, &current)?,
            (Backend::Rust, FilterKernel::User { file, .. }, _) => {
                return Err(FilterError::RustNeedsBuiltin { file: file.clone() })
            }
            (Backend::Opencl, _, Some(cl)) => {
                // The first pass into a new channel starts from zeros; in place (and every
                // repeat) from the current data.
                let start_from_data = in_place || pass > 0;
                bricks = brick_boxes(current.dims, opts.brick_size).len();
                opencl_pass(cl, assets, &current, kernel, opts, start_from_data)?
            }
            (Backend::Opencl, _, None) => {
                return Err(FilterError::NoDevice {
                    what: kernel.label(),
                })
            }
        };
        current = with_voxels(&current, voxels);
    }
    current.name = output_name(&volume.name, opts.in_place);
    Ok(FilterOutput {
        volume: current,
        backend,
        bricks,
        passes: opts.repeat,
        elapsed_ms: t0.elapsed().as_secs_f64() * 1e3,
    })
}

/// The channel with new samples: same geometry; `max_value` kept (raised if 16-bit results
/// exceed it), so display settings carry over as FluoRender copies them.
fn with_voxels(src: &Volume, voxels: Voxels) -> Volume {
    let max_value = match &voxels {
        Voxels::U8(_) => 255.0,
        Voxels::U16(_) => src.max_value.max(default_max_value(&voxels)),
        Voxels::F32(_) => src.max_value,
    };
    Volume {
        name: src.name.clone(),
        dims: src.dims,
        spacing: src.spacing,
        unit: src.unit.clone(),
        voxels,
        max_value,
    }
}

/// Build options of a kernel for a channel.
fn build_options(cl: &ComputeContext, sample: SampleType, builtin: bool) -> String {
    let mut o = vec!["-cl-kernel-arg-info"];
    if sample == SampleType::F32 {
        o.push("-D FLUORENDER_FLOAT=1");
    }
    // Built-ins match their Rust versions bit for bit only with IEEE division and sqrt.
    if builtin && correctly_rounded_divide_sqrt(cl) {
        o.push("-cl-fp32-correctly-rounded-divide-sqrt");
    }
    o.join(" ")
}

fn correctly_rounded_divide_sqrt(cl: &ComputeContext) -> bool {
    use ocl::enums::{DeviceInfo, DeviceInfoResult};
    matches!(
        cl.device.device.info(DeviceInfo::SingleFpConfig),
        Ok(DeviceInfoResult::SingleFpConfig(f)) if f.contains(ocl::flags::FP_CORRECTLY_ROUNDED_DIVIDE_SQRT)
    )
}

/// Builds the program a kernel gets for `volume`'s sample type.
fn build(
    cl: &ComputeContext,
    assets: &Assets,
    volume: &Volume,
    kernel: &FilterKernel,
) -> Result<(ocl::Program, String, user::KernelDefines), FilterError> {
    let sample = volume.voxels.sample_type();
    let defines = user::KernelDefines::for_channel(sample, rust::float_vscl(volume));
    let (file, source, builtin) = match kernel {
        FilterKernel::User { file, source } => (file.clone(), source.clone(), false),
        FilterKernel::Builtin(b) => (
            format!("opencl/{}", b.file()),
            assets
                .source(AssetKind::OpenCl, b.file())
                .map_err(|e| FilterError::Compute(ComputeError::Asset(e)))?,
            true,
        ),
    };
    if defines.rewrite && !user::has_dwl_define(&source) {
        tracing::warn!(
            "{file}: no `#define DWL ` line, so the result type cannot follow this {sample:?} channel; kernel_main must take `__global {}* result`",
            defines.dwl
        );
    }
    // `#line 1` first: whatever a driver or ocl puts before the source, compiler messages
    // count the user's lines (the rewriting itself moves none).
    let src = format!(
        "#line 1 \"{}\"\n{}",
        file.replace(['"', '\\'], "_"),
        user::rewrite_source(&source, &defines)
    );
    let options = build_options(cl, sample, builtin);
    let program = cl
        .program_from_source(&file, &src, &options)
        .map_err(|e| match e {
            ComputeError::Build { device, log, .. } => FilterError::Build {
                log: user::map_build_log(&log, &file),
                file: file.clone(),
                device,
            },
            e => FilterError::Compute(e),
        })?;
    Ok((program, file, defines))
}

/// One OpenCL pass over every brick.
fn opencl_pass(
    cl: &ComputeContext,
    assets: &Assets,
    volume: &Volume,
    kernel: &FilterKernel,
    opts: &FilterOptions,
    start_from_data: bool,
) -> Result<Voxels, FilterError> {
    let (program, file, defines) = build(cl, assets, volume, kernel)?;
    let (halo, background) = match kernel {
        FilterKernel::Builtin(b) => (b.reach(), !b.is_kernel_main()),
        FilterKernel::User { .. } => ([opts.halo.unwrap_or(DEFAULT_USER_HALO); 3], false),
    };
    let dims = volume.dims;
    let sample = volume.voxels.sample_type();
    let dwl = defines.dwl;
    macro_rules! run {
        ($data:expr, $image_src:expr, $wrap:path) => {{
            let init = if start_from_data {
                $data.clone()
            } else {
                vec![Default::default(); $data.len()]
            };
            let out = opencl::run_bricks(
                cl,
                &file,
                dims,
                sample,
                opts.brick_size,
                halo,
                $image_src,
                &init,
                |l| {
                    if background {
                        opencl::launch_background(cl, &program, &file, sample == SampleType::F32, l)
                    } else {
                        opencl::launch_kernel_main(cl, &program, &file, dwl, l)
                    }
                },
            )?;
            $wrap(out)
        }};
    }
    Ok(match &volume.voxels {
        Voxels::U8(d) => run!(d, d, Voxels::U8),
        Voxels::U16(d) => run!(d, d, Voxels::U16),
        Voxels::F32(d) => {
            let m = rust::float_vscl(volume);
            let normalized: Vec<f32> = d.iter().map(|&x| x / m).collect();
            run!(d, &normalized, Voxels::F32)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_failures_are_recognised_and_named() {
        assert!(is_resource_message(
            "clEnqueueNDRangeKernel: CL_OUT_OF_RESOURCES"
        ));
        assert!(is_resource_message("CL_MEM_OBJECT_ALLOCATION_FAILURE"));
        assert!(!is_resource_message("CL_INVALID_KERNEL_ARGS"));
        let e = FilterError::from_compute(
            "k.cl",
            &VoxelBox::new([0; 3], [4; 3]),
            ComputeError::Call {
                what: "3-D image creation".into(),
                device: "dev".into(),
                message: "CL_MEM_OBJECT_ALLOCATION_FAILURE".into(),
            },
        );
        assert!(matches!(e, FilterError::OutOfResources { .. }));
        assert!(e.to_string().contains("smaller --brick-size"), "{e}");
    }

    #[test]
    fn names_and_backends_follow_the_rules() {
        assert_eq!(output_name("a.tif", false), "a.tif_CL");
        assert_eq!(output_name("a.tif", true), "a.tif");
        assert_eq!(output_name("a_CL", false), "a_CL");
        let user = FilterKernel::User {
            file: "k.cl".into(),
            source: String::new(),
        };
        let o = FilterOptions::default();
        assert_eq!(resolve_backend(&user, &o, true).ok(), Some(Backend::Opencl));
        assert!(matches!(
            resolve_backend(&user, &o, false),
            Err(FilterError::NoDevice { .. })
        ));
        let b = FilterKernel::Builtin(BuiltinFilter::Box);
        // No device: built-ins fall back to Rust unless OpenCL is asked for.
        assert_eq!(resolve_backend(&b, &o, false).ok(), Some(Backend::Rust));
        let ocl = FilterOptions {
            backend: Some(Backend::Opencl),
            ..o
        };
        assert!(resolve_backend(&b, &ocl, false).is_err());
        for f in BuiltinFilter::ALL {
            assert_eq!(BuiltinFilter::from_name(f.name()), Some(f));
        }
        assert_eq!(
            BuiltinFilter::from_name("morph_gradient"),
            Some(BuiltinFilter::MorphGradient)
        );
    }
}
