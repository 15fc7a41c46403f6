//! The GL layer: contexts (OSMesa, headless EGL, a winit window), owned GL objects, shader
//! programs. This is the only module where `unsafe` is allowed: every raw GL call goes through
//! the wrappers here, and so do the few OpenCL calls ocl marks `unsafe` ([`cl`]).
//!
//! * [`GpuContext`] holds an `Rc<Gl>`; every object ([`objects`]) holds a clone, so the context
//!   outlives the last texture or program and their `Drop` always deletes on a live context.
//!   The `Rc` also makes all of them `!Send`: the compiler keeps GL work on the GL thread.
//! * [`GlBackend`] picks how the context is made. `auto` means: a window when one is wanted and
//!   a display exists, else EGL, else OSMesa.
//! * GL errors are checked with [`crate::gl_check!`] after each wrapper call in debug builds.
#![allow(unsafe_code)]

pub mod cl;
mod egl;
mod error;
pub mod info;
pub mod objects;
mod osmesa;
pub mod program;
pub mod window;

pub use error::{gl_error_name, GpuError};
pub use info::GlInfo;
pub use objects::{Buffer, Framebuffer, TexFormat, Texture2d, Texture3d, VertexArray};
pub use program::{Program, ProgramCache};

use glow::HasContext;
use std::rc::Rc;

/// How to create the GL context.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GlBackend {
    /// OSMesa software GL, loaded at run time (`libOSMesa.so.8`).
    Osmesa,
    /// Headless EGL on an EGL device (Mesa's software device, or a GPU).
    Egl,
    /// A winit window (GLX on X11, EGL fallback).
    Window,
    /// Window if one is wanted and a display exists, else EGL, else OSMesa.
    Auto,
}

impl GlBackend {
    /// Lower-case name as used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            GlBackend::Osmesa => "osmesa",
            GlBackend::Egl => "egl",
            GlBackend::Window => "window",
            GlBackend::Auto => "auto",
        }
    }

    /// The headless backends, in the order `auto` tries them.
    pub const HEADLESS: [GlBackend; 2] = [GlBackend::Egl, GlBackend::Osmesa];

    /// What `auto` resolves to: `Window` if `want_window` and `$DISPLAY` is set, else `Egl` (its
    /// availability is only known by trying, see [`GpuContext::headless`]).
    pub fn resolve(self, want_window: bool) -> GlBackend {
        match self {
            GlBackend::Auto if want_window && std::env::var_os("DISPLAY").is_some() => {
                GlBackend::Window
            }
            GlBackend::Auto => GlBackend::Egl,
            other => other,
        }
    }
}

/// What keeps a context alive besides the glow function table.
pub(crate) enum ContextOwner {
    // Held for its Drop, which destroys the context.
    #[allow(dead_code)]
    OsMesa(osmesa::OsMesaContext),
    Egl(Box<egl::EglHeadless>),
    Window(Box<window::WindowOwner>),
}

/// A glow context together with whatever created it. Deref to `glow::Context`.
pub struct Gl {
    glow: glow::Context,
    // Declared after `glow`, so it is dropped after it: the context is destroyed last.
    owner: ContextOwner,
}

impl std::ops::Deref for Gl {
    type Target = glow::Context;
    fn deref(&self) -> &glow::Context {
        &self.glow
    }
}

/// Raw handles a CL context needs to share objects with this GL context
/// (`CL_GL_CONTEXT_KHR` plus `CL_EGL_DISPLAY_KHR` or `CL_GLX_DISPLAY_KHR`).
#[derive(Clone, Copy, Debug)]
pub struct GlShareHandles {
    /// The EGL or GLX context.
    pub gl_context: *mut std::ffi::c_void,
    /// `EGLDisplay`, when the context is an EGL one.
    pub egl_display: Option<*mut std::ffi::c_void>,
    /// X `Display*`, when the context is a GLX one.
    pub glx_display: Option<*mut std::ffi::c_void>,
}

/// A current GL context with its description.
pub struct GpuContext {
    gl: Rc<Gl>,
    /// What the driver reports.
    pub info: GlInfo,
    backend: GlBackend,
}

impl GpuContext {
    /// A headless context from `backend` (`Osmesa`, `Egl`, or `Auto` = EGL then OSMesa).
    pub fn headless(backend: GlBackend) -> Result<Self, GpuError> {
        match backend {
            GlBackend::Osmesa => Self::osmesa(),
            GlBackend::Egl => Self::egl(),
            GlBackend::Window => Err(GpuError::Backend {
                backend: "window",
                reason: "a window context is made by gpu::window::run, not headless()".into(),
            }),
            GlBackend::Auto => match Self::egl() {
                Ok(c) => Ok(c),
                Err(egl_err) => {
                    tracing::info!("EGL unavailable ({egl_err}); trying OSMesa");
                    Self::osmesa().map_err(|os_err| GpuError::Backend {
                        backend: "osmesa",
                        reason: format!("no headless GL: EGL: {egl_err}; OSMesa: {os_err}"),
                    })
                }
            },
        }
    }

    /// An OSMesa context (current on this thread).
    pub fn osmesa() -> Result<Self, GpuError> {
        let os = osmesa::OsMesaContext::new()?;
        let glow = os.glow();
        Self::from_parts(glow, ContextOwner::OsMesa(os), GlBackend::Osmesa)
    }

    /// A surfaceless EGL context (current on this thread).
    pub fn egl() -> Result<Self, GpuError> {
        let e = egl::EglHeadless::new()?;
        let glow = e.glow();
        Self::from_parts(glow, ContextOwner::Egl(Box::new(e)), GlBackend::Egl)
    }

    pub(crate) fn from_parts(
        glow: glow::Context,
        owner: ContextOwner,
        backend: GlBackend,
    ) -> Result<Self, GpuError> {
        let mut glow = glow;
        if cfg!(debug_assertions) && glow.supported_extensions().contains("GL_KHR_debug") {
            // SAFETY: the context is current; the callback only logs.
            unsafe {
                glow.enable(glow::DEBUG_OUTPUT);
                glow.debug_message_callback(|_source, kind, id, severity, message| {
                    if severity == glow::DEBUG_SEVERITY_HIGH || kind == glow::DEBUG_TYPE_ERROR {
                        tracing::warn!(target: "gl", "GL debug {id}: {message}");
                    } else {
                        tracing::trace!(target: "gl", "GL debug {id}: {message}");
                    }
                });
            }
        }
        let gl = Rc::new(Gl { glow, owner });
        let info = GlInfo::query(&gl, backend);
        let ctx = Self { gl, info, backend };
        if info_too_old(&ctx.info) {
            return Err(GpuError::Backend {
                backend: backend.name(),
                reason: format!(
                    "OpenGL {} is older than the 3.3 core this program needs",
                    ctx.info.version
                ),
            });
        }
        Ok(ctx)
    }

    /// The shared glow handle (clone it into objects).
    pub fn gl(&self) -> &Rc<Gl> {
        &self.gl
    }

    /// Which backend made this context.
    pub fn backend(&self) -> GlBackend {
        self.backend
    }

    /// The window, when this is a window context.
    pub fn window(&self) -> Option<&winit::window::Window> {
        match &self.gl.owner {
            ContextOwner::Window(w) => Some(&w.window),
            _ => None,
        }
    }

    /// Presents the back buffer (window contexts; a no-op headless).
    pub fn swap_buffers(&self) -> Result<(), GpuError> {
        use glutin::prelude::GlSurface;
        match &self.gl.owner {
            ContextOwner::Window(w) => {
                w.surface
                    .swap_buffers(&w.context)
                    .map_err(|e| GpuError::Backend {
                        backend: "window",
                        reason: format!("swap buffers: {e}"),
                    })
            }
            _ => Ok(()),
        }
    }

    /// Resizes the window surface (window contexts; a no-op headless).
    pub fn resize_surface(&self, width: u32, height: u32) {
        if let ContextOwner::Window(w) = &self.gl.owner {
            w.resize(width, height);
        }
    }

    /// Handles for CL/GL sharing; `None` for OSMesa, which has no sharable context.
    pub fn share_handles(&self) -> Option<GlShareHandles> {
        use glutin::context::{AsRawContext, RawContext};
        use glutin::display::{AsRawDisplay, RawDisplay};
        let (ctx, disp) = match &self.gl.owner {
            ContextOwner::OsMesa(_) => return None,
            ContextOwner::Egl(e) => (e.context.raw_context(), e.display.raw_display()),
            ContextOwner::Window(w) => {
                use glutin::display::GetGlDisplay;
                (w.context.raw_context(), w.context.display().raw_display())
            }
        };
        let gl_context = match ctx {
            RawContext::Egl(p) => p as *mut _,
            #[allow(unreachable_patterns)]
            RawContext::Glx(p) => p as *mut _,
            #[allow(unreachable_patterns)]
            _ => return None,
        };
        let (egl_display, glx_display) = match disp {
            RawDisplay::Egl(p) => (Some(p as *mut _), None),
            #[allow(unreachable_patterns)]
            RawDisplay::Glx(p) => (None, Some(p as *mut _)),
            #[allow(unreachable_patterns)]
            _ => return None,
        };
        Some(GlShareHandles {
            gl_context,
            egl_display,
            glx_display,
        })
    }

    /// Reads `width`×`height` RGBA8 pixels of the bound read framebuffer (bottom row first).
    pub fn read_pixels_rgba8(&self, width: u32, height: u32) -> Vec<u8> {
        let mut bytes = vec![0u8; width as usize * height as usize * 4];
        // SAFETY: the buffer holds exactly width*height RGBA8 pixels.
        unsafe {
            self.gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            self.gl.read_pixels(
                0,
                0,
                width as i32,
                height as i32,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                glow::PixelPackData::Slice(&mut bytes),
            );
        }
        bytes
    }

    /// Binds the default framebuffer (the window's back buffer) for drawing and reading.
    pub fn bind_default_framebuffer(&self, width: u32, height: u32) {
        // SAFETY: plain state calls.
        unsafe {
            self.gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            self.gl.viewport(0, 0, width as i32, height as i32);
        }
    }

    /// Sets the blend state for the next draws. `None` disables blending.
    pub fn set_blend(&self, blend: Option<Blend>) {
        // SAFETY: plain state calls.
        unsafe {
            match blend {
                None => self.gl.disable(glow::BLEND),
                Some(b) => {
                    self.gl.enable(glow::BLEND);
                    self.gl.blend_equation(b.equation);
                    self.gl.blend_func(b.src, b.dst);
                }
            }
        }
    }

    /// Clears the bound framebuffer's colour to `rgba`.
    pub fn clear_color(&self, rgba: [f32; 4]) {
        // SAFETY: plain state calls.
        unsafe {
            self.gl.clear_color(rgba[0], rgba[1], rgba[2], rgba[3]);
            self.gl.clear(glow::COLOR_BUFFER_BIT);
        }
    }

    /// Waits for the GL to finish (used before timing or reading back).
    pub fn finish(&self) {
        // SAFETY: plain call.
        unsafe { self.gl.finish() }
    }

    /// Checks `glGetError` and turns the first error into a [`GpuError::Gl`].
    pub fn check_error(&self, location: &str) -> Result<(), GpuError> {
        check_error(&self.gl, location)
    }
}

fn info_too_old(info: &GlInfo) -> bool {
    let (major, minor) = info.version_number;
    (major, minor) < (3, 3)
}

/// Checks `glGetError` on `gl`; an error becomes [`GpuError::Gl`] naming `location`.
pub fn check_error(gl: &Gl, location: &str) -> Result<(), GpuError> {
    // SAFETY: plain call.
    let code = unsafe { gl.get_error() };
    if code == glow::NO_ERROR {
        return Ok(());
    }
    // Drain the rest so the next check starts clean.
    for _ in 0..16 {
        // SAFETY: plain call.
        if unsafe { gl.get_error() } == glow::NO_ERROR {
            break;
        }
    }
    Err(GpuError::Gl {
        code,
        name: gl_error_name(code),
        location: location.to_string(),
    })
}

/// In debug builds, `gl_check!(gl)?` turns a pending GL error into a [`GpuError::Gl`] naming
/// this file and line; in release builds it costs nothing.
#[macro_export]
macro_rules! gl_check {
    ($gl:expr) => {{
        if cfg!(debug_assertions) {
            $crate::gpu::check_error(&$gl, concat!(file!(), ":", line!()))
        } else {
            Ok::<(), $crate::gpu::GpuError>(())
        }
    }};
}

/// A blend state: equation and factors (RGB and alpha identical, as in FluoRender).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Blend {
    /// `glow::FUNC_ADD`, `glow::MAX`, ...
    pub equation: u32,
    /// Source factor.
    pub src: u32,
    /// Destination factor.
    pub dst: u32,
}

impl Blend {
    /// Premultiplied "over", back to front: ADD, ONE / ONE_MINUS_SRC_ALPHA.
    pub const OVER: Blend = Blend {
        equation: glow::FUNC_ADD,
        src: glow::ONE,
        dst: glow::ONE_MINUS_SRC_ALPHA,
    };
    /// Maximum intensity: MAX, ONE / ONE.
    pub const MAX: Blend = Blend {
        equation: glow::MAX,
        src: glow::ONE,
        dst: glow::ONE,
    };
    /// Additive: ADD, ONE / ONE.
    pub const ADD: Blend = Blend {
        equation: glow::FUNC_ADD,
        src: glow::ONE,
        dst: glow::ONE,
    };
}
