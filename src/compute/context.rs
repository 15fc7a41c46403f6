//! An OpenCL context and queue on one device, with programs cached by source hash and device.

use super::device::ClDevice;
use crate::assets::{AssetKind, Assets};
use crate::gpu::GlShareHandles;
use std::cell::RefCell;
use std::collections::hash_map::DefaultHasher;
use std::collections::HashMap;
use std::hash::{Hash, Hasher};

/// Errors of the OpenCL layer.
#[derive(Debug, thiserror::Error)]
pub enum ComputeError {
    /// No device, or the requested one does not exist.
    #[error("{0}")]
    Device(String),
    /// A program failed to build; `log` is the compiler's output.
    #[error("OpenCL program {file} did not build on {device}:\n{log}")]
    Build {
        /// The `opencl/` file (or user file) that failed.
        file: String,
        /// Device name.
        device: String,
        /// Compiler log.
        log: String,
    },
    /// An OpenCL call failed.
    #[error("OpenCL {what} failed on {device}: {message}")]
    Call {
        /// What was being done.
        what: String,
        /// Device name.
        device: String,
        /// The driver's message.
        message: String,
    },
    /// Reading a kernel source failed.
    #[error(transparent)]
    Asset(#[from] crate::assets::AssetError),
}

/// A context, an in-order queue and a program cache on one device.
pub struct ComputeContext {
    /// The device.
    pub device: ClDevice,
    /// The ocl context.
    pub context: ocl::Context,
    /// An in-order queue on the device.
    pub queue: ocl::Queue,
    /// Whether the context was created with GL sharing properties.
    pub shared_with_gl: bool,
    assets: Assets,
    programs: RefCell<HashMap<u64, ocl::Program>>,
}

impl ComputeContext {
    /// A plain (non-shared) context on `device`.
    pub fn new(device: ClDevice, assets: Assets) -> Result<Self, ComputeError> {
        let mut props = ocl::builders::ContextProperties::new();
        props.set_platform(device.platform);
        Self::with_properties(device, assets, props, false)
    }

    /// A context that shares objects with the GL context of `handles`. Only meaningful when the
    /// device lists `cl_khr_gl_sharing`; otherwise this refuses (use [`ComputeContext::new`]).
    pub fn new_shared(
        device: ClDevice,
        handles: &GlShareHandles,
        assets: Assets,
    ) -> Result<Self, ComputeError> {
        if !device.info.gl_sharing {
            return Err(ComputeError::Device(format!(
                "{} does not list cl_khr_gl_sharing; use the host-copy path",
                device.info.name
            )));
        }
        let mut props = ocl::builders::ContextProperties::new();
        props.set_platform(device.platform);
        props.set_gl_context(handles.gl_context);
        if let Some(d) = handles.egl_display {
            props.set_egl_display(d);
        }
        if let Some(d) = handles.glx_display {
            props.set_glx_display(d);
        }
        Self::with_properties(device, assets, props, true)
    }

    fn with_properties(
        device: ClDevice,
        assets: Assets,
        props: ocl::builders::ContextProperties,
        shared: bool,
    ) -> Result<Self, ComputeError> {
        let name = device.info.name.clone();
        let call = |what: &str, e: ocl::Error| ComputeError::Call {
            what: what.to_string(),
            device: name.clone(),
            message: e.to_string(),
        };
        let context = ocl::Context::builder()
            .properties(props)
            .devices(device.device)
            .build()
            .map_err(|e| call("context creation", e))?;
        let queue = ocl::Queue::new(&context, device.device, None)
            .map_err(|e| call("queue creation", e))?;
        Ok(Self {
            device,
            context,
            queue,
            shared_with_gl: shared,
            assets,
            programs: RefCell::new(HashMap::new()),
        })
    }

    /// Device name, for messages.
    pub fn device_name(&self) -> &str {
        &self.device.info.name
    }

    /// Builds (or returns the cached) program of `src` with `options`; `file` names it in errors.
    /// The cache key hashes the source, the options and the device, as FluoRender's
    /// `KernelFactory` keys its programs.
    pub fn program_from_source(
        &self,
        file: &str,
        src: &str,
        options: &str,
    ) -> Result<ocl::Program, ComputeError> {
        let mut h = DefaultHasher::new();
        src.hash(&mut h);
        options.hash(&mut h);
        self.device.info.name.hash(&mut h);
        self.device.info.driver_version.hash(&mut h);
        let key = h.finish();
        if let Some(p) = self.programs.borrow().get(&key) {
            return Ok(p.clone());
        }
        let program = ocl::Program::builder()
            .src(src)
            .devices(self.device.device)
            .cmplr_opt(options)
            .build(&self.context)
            .map_err(|e| ComputeError::Build {
                file: file.to_string(),
                device: self.device.info.name.clone(),
                log: e.to_string(),
            })?;
        self.programs.borrow_mut().insert(key, program.clone());
        Ok(program)
    }

    /// Builds `opencl/<file>` (embedded, or from `--asset-dir`).
    pub fn program(&self, file: &str, options: &str) -> Result<ocl::Program, ComputeError> {
        let src = self.assets.preprocessed(AssetKind::OpenCl, file, &[])?;
        self.program_from_source(&format!("opencl/{file}"), &src, options)
    }

    /// Number of programs built so far.
    pub fn cached_programs(&self) -> usize {
        self.programs.borrow().len()
    }

    /// Wraps an ocl error with this device and `what`.
    pub fn call_error(&self, what: &str, e: impl std::fmt::Display) -> ComputeError {
        ComputeError::Call {
            what: what.to_string(),
            device: self.device.info.name.clone(),
            message: e.to_string(),
        }
    }
}
