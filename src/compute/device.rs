//! OpenCL platforms and devices: enumeration, description and choice.

use serde::Serialize;

/// One OpenCL device as `doctor` reports it.
#[derive(Clone, Debug, Serialize)]
pub struct ClDeviceInfo {
    /// Index of the platform in `clGetPlatformIDs` order.
    pub platform_index: usize,
    /// Index of the device within its platform.
    pub device_index: usize,
    /// `CL_DEVICE_NAME`.
    pub name: String,
    /// `CL_DEVICE_VENDOR`.
    pub vendor: String,
    /// `GPU`, `CPU`, `ACCELERATOR` or `OTHER`.
    pub device_type: String,
    /// `CL_DEVICE_VERSION`.
    pub version: String,
    /// `CL_DRIVER_VERSION`.
    pub driver_version: String,
    /// `CL_DEVICE_OPENCL_C_VERSION`.
    pub opencl_c_version: String,
    /// `CL_DEVICE_MAX_COMPUTE_UNITS`.
    pub compute_units: u32,
    /// `CL_DEVICE_GLOBAL_MEM_SIZE` in MiB.
    pub global_mem_mib: u64,
    /// `CL_DEVICE_IMAGE_SUPPORT`.
    pub image_support: bool,
    /// Largest 3-D image (width, height, depth).
    pub image3d_max: [usize; 3],
    /// Kernels may write 3-D images (`cl_khr_3d_image_writes`).
    pub image3d_write: bool,
    /// `cl_khr_gl_sharing` is in the extension string (the only test we make, see design).
    pub gl_sharing: bool,
    /// Every extension, as the device lists them.
    pub extensions: Vec<String>,
}

impl ClDeviceInfo {
    /// `P:D name`, the form `--cl-device` accepts.
    pub fn label(&self) -> String {
        format!(
            "{}:{} {}",
            self.platform_index, self.device_index, self.name
        )
    }
}

/// One platform with its devices.
#[derive(Clone, Debug, Serialize)]
pub struct ClPlatformInfo {
    /// Index in `clGetPlatformIDs` order.
    pub index: usize,
    /// `CL_PLATFORM_NAME`.
    pub name: String,
    /// `CL_PLATFORM_VENDOR`.
    pub vendor: String,
    /// `CL_PLATFORM_VERSION`.
    pub version: String,
    /// Its devices.
    pub devices: Vec<ClDeviceInfo>,
    /// Why devices could not be listed, if so.
    pub error: Option<String>,
}

/// A device handle with its description.
#[derive(Clone, Debug)]
pub struct ClDevice {
    /// The ocl platform.
    pub platform: ocl::Platform,
    /// The ocl device.
    pub device: ocl::Device,
    /// Its description.
    pub info: ClDeviceInfo,
}

/// The result of looking for OpenCL: platforms found, or why none.
#[derive(Clone, Debug, Serialize)]
pub struct ClInventory {
    /// Platforms in order.
    pub platforms: Vec<ClPlatformInfo>,
    /// Set when `clGetPlatformIDs` failed (e.g. no ICD installed).
    pub error: Option<String>,
}

/// Fixes the text of `CL_DEVICE_TYPE` flags.
fn type_name(t: ocl::flags::DeviceType) -> String {
    use ocl::flags::DeviceType as T;
    if t.contains(T::GPU) {
        "GPU".into()
    } else if t.contains(T::CPU) {
        "CPU".into()
    } else if t.contains(T::ACCELERATOR) {
        "ACCELERATOR".into()
    } else {
        "OTHER".into()
    }
}

fn describe(platform_index: usize, device_index: usize, d: &ocl::Device) -> ClDeviceInfo {
    use ocl::enums::{DeviceInfo as I, DeviceInfoResult as R};
    let s = |k: I| {
        d.info(k)
            .map(|r| r.to_string().trim().to_string())
            .unwrap_or_default()
    };
    let device_type = match d.info(I::Type) {
        Ok(R::Type(t)) => type_name(t),
        _ => "OTHER".into(),
    };
    let image_support = matches!(d.info(I::ImageSupport), Ok(R::ImageSupport(true)));
    let dim = |k: I| match d.info(k) {
        Ok(R::Image3dMaxWidth(v)) | Ok(R::Image3dMaxHeight(v)) | Ok(R::Image3dMaxDepth(v)) => v,
        _ => 0,
    };
    let compute_units = match d.info(I::MaxComputeUnits) {
        Ok(R::MaxComputeUnits(n)) => n,
        _ => 0,
    };
    let global_mem_mib = match d.info(I::GlobalMemSize) {
        Ok(R::GlobalMemSize(n)) => n / (1024 * 1024),
        _ => 0,
    };
    let ext_string = s(I::Extensions);
    let extensions: Vec<String> = ext_string.split_whitespace().map(str::to_string).collect();
    ClDeviceInfo {
        platform_index,
        device_index,
        name: d.name().unwrap_or_default().trim().to_string(),
        vendor: d.vendor().unwrap_or_default().trim().to_string(),
        device_type,
        version: s(I::Version),
        driver_version: s(I::DriverVersion),
        opencl_c_version: s(I::OpenclCVersion),
        compute_units,
        global_mem_mib,
        image_support,
        image3d_max: [
            dim(I::Image3dMaxWidth),
            dim(I::Image3dMaxHeight),
            dim(I::Image3dMaxDepth),
        ],
        image3d_write: extensions.iter().any(|e| e == "cl_khr_3d_image_writes"),
        gl_sharing: super::has_gl_sharing(&ext_string),
        extensions,
    }
}

/// Serialises platform and device queries: PoCL 3.1 can crash in `clGetDeviceInfo` when several
/// threads list devices at once (seen in the filter tests).
static CL_QUERY_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn query_lock() -> std::sync::MutexGuard<'static, ()> {
    CL_QUERY_LOCK
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Platform ids, without ocl's ten-second retry when there is no platform at all.
fn platform_ids() -> Result<Vec<ocl::core::PlatformId>, String> {
    match crate::gpu::cl::platform_count() {
        Ok(0) => Err("the ICD loader lists no platform".into()),
        // -1001 = CL_PLATFORM_NOT_FOUND_KHR: no vendor ICD is installed.
        Err(-1001) => Err("CL_PLATFORM_NOT_FOUND_KHR".into()),
        Err(code) => Err(format!("clGetPlatformIDs returned {code}")),
        Ok(_) => ocl::core::get_platform_ids().map_err(|e| e.to_string()),
    }
}

/// Lists every platform and device. Never fails: with no OpenCL at all the inventory is empty
/// and `error` says why.
pub fn inventory() -> ClInventory {
    let _guard = query_lock();
    let ids = match platform_ids() {
        Ok(ids) => ids,
        Err(e) => {
            return ClInventory {
                platforms: vec![],
                error: Some(format!(
                    "no OpenCL platform ({}); install an ICD such as pocl-opencl-icd",
                    e.to_string()
                        .lines()
                        .next()
                        .unwrap_or("clGetPlatformIDs failed")
                )),
            }
        }
    };
    let platforms = ids
        .into_iter()
        .enumerate()
        .map(|(pi, id)| {
            let p = ocl::Platform::new(id);
            let (devices, error) = match ocl::Device::list_all(p) {
                Ok(ds) => (
                    ds.iter()
                        .enumerate()
                        .map(|(di, d)| describe(pi, di, d))
                        .collect(),
                    None,
                ),
                Err(e) => (vec![], Some(e.to_string())),
            };
            ClPlatformInfo {
                index: pi,
                name: p.name().unwrap_or_default(),
                vendor: p.vendor().unwrap_or_default(),
                version: p.version().unwrap_or_default(),
                devices,
                error,
            }
        })
        .collect();
    ClInventory {
        platforms,
        error: None,
    }
}

/// Errors choosing a device.
#[derive(Debug, thiserror::Error)]
pub enum DeviceChoiceError {
    /// `--cl-device` matched nothing.
    #[error("--cl-device {selector:?} matches no OpenCL device; available: {available}. Run `fluorender doctor` to list them")]
    NoMatch {
        /// What the user asked for.
        selector: String,
        /// Labels of the devices that exist.
        available: String,
    },
}

/// Chooses a device: `selector` is `P:D` (platform and device index) or a case-insensitive
/// substring of the device name; without one, the first GPU, else the first CPU, else any.
/// `Ok(None)` means there is no OpenCL device at all.
pub fn choose(selector: Option<&str>) -> Result<Option<ClDevice>, DeviceChoiceError> {
    let _guard = query_lock();
    let Ok(ids) = platform_ids() else {
        if let Some(sel) = selector {
            return Err(DeviceChoiceError::NoMatch {
                selector: sel.to_string(),
                available: "none (no OpenCL platform)".into(),
            });
        }
        return Ok(None);
    };
    let mut all = Vec::new();
    for (pi, id) in ids.into_iter().enumerate() {
        let p = ocl::Platform::new(id);
        if let Ok(ds) = ocl::Device::list_all(p) {
            for (di, d) in ds.into_iter().enumerate() {
                let info = describe(pi, di, &d);
                all.push(ClDevice {
                    platform: p,
                    device: d,
                    info,
                });
            }
        }
    }
    if let Some(sel) = selector {
        let sel_l = sel.to_lowercase();
        let by_index = sel
            .split_once(':')
            .and_then(|(a, b)| Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)));
        let found = all.iter().position(|d| match by_index {
            Some((p, i)) => d.info.platform_index == p && d.info.device_index == i,
            None => d.info.name.to_lowercase().contains(&sel_l),
        });
        return match found {
            Some(i) => Ok(Some(all.swap_remove(i))),
            None => Err(DeviceChoiceError::NoMatch {
                selector: sel.to_string(),
                available: if all.is_empty() {
                    "none".into()
                } else {
                    all.iter()
                        .map(|d| d.info.label())
                        .collect::<Vec<_>>()
                        .join(", ")
                },
            }),
        };
    }
    let pick = all
        .iter()
        .position(|d| d.info.device_type == "GPU")
        .or_else(|| all.iter().position(|d| d.info.device_type == "CPU"))
        .or(if all.is_empty() { None } else { Some(0) });
    Ok(pick.map(|i| all.swap_remove(i)))
}
