//! Headless EGL through glutin: an EGL device display (Mesa's software device on CI) and a
//! surfaceless 3.3 core context.

use super::GpuError;
use glutin::api::egl::{context::PossiblyCurrentContext, device::Device, display::Display};
use glutin::config::{ConfigSurfaceTypes, ConfigTemplateBuilder};
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, Version};
use glutin::prelude::*;
use std::ffi::CStr;

/// A current surfaceless EGL context and its display.
pub struct EglHeadless {
    /// The current context (dropped before the display).
    pub context: PossiblyCurrentContext,
    /// The EGL display the context lives on.
    pub display: Display,
}

fn err(reason: impl Into<String>) -> GpuError {
    GpuError::Backend {
        backend: "egl",
        reason: reason.into(),
    }
}

impl EglHeadless {
    /// Creates a surfaceless 3.3 core context on the first EGL device that gives one.
    pub fn new() -> Result<Self, GpuError> {
        let devices: Vec<Device> = Device::query_devices()
            .map_err(|e| {
                err(format!(
                    "no EGL devices ({e}); install libegl1 and libegl-mesa0 (ci/setup does)"
                ))
            })?
            .collect();
        if devices.is_empty() {
            return Err(err("EGL reports no devices; install libegl-mesa0"));
        }
        let mut reasons = Vec::new();
        for device in &devices {
            match Self::on_device(device) {
                Ok(ctx) => return Ok(ctx),
                Err(e) => reasons.push(e.to_string()),
            }
        }
        Err(err(format!(
            "no EGL device gave a 3.3 core context: {}",
            reasons.join("; ")
        )))
    }

    fn on_device(device: &Device) -> Result<Self, GpuError> {
        // SAFETY: no raw display handle is passed.
        let display =
            unsafe { Display::with_device(device, None) }.map_err(|e| err(e.to_string()))?;
        let template = ConfigTemplateBuilder::default()
            .with_alpha_size(8)
            .with_surface_type(ConfigSurfaceTypes::empty())
            .build();
        // SAFETY: the display is valid for the call.
        let config = unsafe { display.find_configs(template) }
            .map_err(|e| err(e.to_string()))?
            .next()
            .ok_or_else(|| err("no surfaceless EGL config"))?;
        let attrs = ContextAttributesBuilder::new()
            .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
            .with_profile(GlProfile::Core)
            .build(None);
        // SAFETY: config came from this display.
        let not_current =
            unsafe { display.create_context(&config, &attrs) }.map_err(|e| err(e.to_string()))?;
        let context = not_current
            .make_current_surfaceless()
            .map_err(|e| err(format!("surfaceless context refused: {e}")))?;
        Ok(Self { context, display })
    }

    /// A glow context over the current EGL context.
    pub fn glow(&self) -> glow::Context {
        // SAFETY: the context is current on this thread.
        unsafe {
            glow::Context::from_loader_function_cstr(|name: &CStr| {
                self.display.get_proc_address(name)
            })
        }
    }
}
