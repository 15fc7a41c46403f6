//! A winit window with a GL 3.3 core context, through glutin-winit (GLX on X11, EGL fallback).
//!
//! [`run`] owns the event loop. The caller's [`WindowApp`] gets the [`GpuContext`] once the
//! window exists, then one call per frame; returning [`FrameControl::Exit`] closes the window.

use super::{ContextOwner, GlBackend, GpuContext, GpuError};
use glutin::config::ConfigTemplateBuilder;
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, Version};
use glutin::display::GetGlDisplay;
use glutin::prelude::*;
use glutin::surface::{Surface, SwapInterval, WindowSurface};
use glutin_winit::{DisplayBuilder, GlWindow};
use raw_window_handle::HasWindowHandle;
use std::ffi::CStr;
use std::num::NonZeroU32;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowAttributes, WindowId};

/// What the window owns besides glow: dropped after every GL object.
pub struct WindowOwner {
    /// Window surface (swap chain).
    pub surface: Surface<WindowSurface>,
    /// The current context.
    pub context: glutin::context::PossiblyCurrentContext,
    /// The window itself (dropped last).
    pub window: Window,
}

/// What a frame callback asks of the loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameControl {
    /// Keep going; redraw as soon as possible.
    Continue,
    /// Keep going; redraw only on the next event.
    Wait,
    /// Close the window and return from [`run`].
    Exit,
}

/// A program that draws into the window.
pub trait WindowApp {
    /// Called once the context exists.
    fn init(&mut self, gpu: &GpuContext) -> anyhow::Result<()>;
    /// Draw one frame into the default framebuffer of size `width`×`height`; the loop swaps after.
    fn frame(&mut self, gpu: &GpuContext, width: u32, height: u32) -> anyhow::Result<FrameControl>;
    /// A window event (input for the UI); the default ignores it. Every event but a redraw
    /// request is followed by a redraw.
    fn event(&mut self, _gpu: &GpuContext, _event: &WindowEvent) {}
    /// The user asked to close the window: `true` closes it now; `false` keeps it open (e.g.
    /// to ask about unsaved changes first). The default closes.
    fn close_requested(&mut self) -> bool {
        true
    }
}

struct Handler<'a, A: WindowApp> {
    app: &'a mut A,
    attrs: WindowAttributes,
    gpu: Option<GpuContext>,
    result: anyhow::Result<()>,
}

fn err(reason: impl Into<String>) -> GpuError {
    GpuError::Backend {
        backend: "window",
        reason: reason.into(),
    }
}

fn create(event_loop: &ActiveEventLoop, attrs: WindowAttributes) -> Result<GpuContext, GpuError> {
    let template = ConfigTemplateBuilder::new().with_alpha_size(8);
    let (window, config) = DisplayBuilder::new()
        .with_window_attributes(Some(attrs))
        .build(event_loop, template, |configs| {
            configs
                .reduce(|a, b| {
                    if b.num_samples() < a.num_samples() {
                        b
                    } else {
                        a
                    }
                })
                .expect("glutin offers at least one config")
        })
        .map_err(|e| err(format!("no GL config for a window: {e}")))?;
    let window = window.ok_or_else(|| err("the window could not be created"))?;
    let raw = window
        .window_handle()
        .map_err(|e| err(format!("window handle: {e}")))?
        .as_raw();
    let display = config.display();
    let attrs = ContextAttributesBuilder::new()
        .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
        .with_profile(GlProfile::Core)
        .build(Some(raw));
    // SAFETY: the config and window handle are valid for this display.
    let not_current = unsafe { display.create_context(&config, &attrs) }
        .map_err(|e| err(format!("3.3 core context: {e}")))?;
    let surface_attrs = window
        .build_surface_attributes(Default::default())
        .map_err(|e| err(format!("surface attributes: {e}")))?;
    // SAFETY: as above.
    let surface = unsafe { display.create_window_surface(&config, &surface_attrs) }
        .map_err(|e| err(format!("window surface: {e}")))?;
    let context = not_current
        .make_current(&surface)
        .map_err(|e| err(format!("make current: {e}")))?;
    if let Err(e) = surface.set_swap_interval(&context, SwapInterval::DontWait) {
        tracing::debug!("swap interval not set: {e}");
    }
    // SAFETY: the context is current on this thread.
    let glow = unsafe {
        glow::Context::from_loader_function_cstr(|name: &CStr| display.get_proc_address(name))
    };
    GpuContext::from_parts(
        glow,
        ContextOwner::Window(Box::new(WindowOwner {
            surface,
            context,
            window,
        })),
        GlBackend::Window,
    )
}

impl<A: WindowApp> ApplicationHandler for Handler<'_, A> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_some() {
            return;
        }
        match create(event_loop, self.attrs.clone()) {
            Ok(gpu) => {
                if let Err(e) = self.app.init(&gpu) {
                    self.result = Err(e);
                    event_loop.exit();
                    return;
                }
                if let Some(w) = gpu.window() {
                    w.request_redraw();
                }
                self.gpu = Some(gpu);
            }
            Err(e) => {
                self.result = Err(e.into());
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gpu) = self.gpu.as_ref() else { return };
        self.app.event(gpu, &event);
        if !matches!(event, WindowEvent::RedrawRequested) {
            if let Some(w) = gpu.window() {
                w.request_redraw();
            }
        }
        match event {
            WindowEvent::CloseRequested if self.app.close_requested() => event_loop.exit(),
            WindowEvent::Resized(size) => {
                gpu.resize_surface(size.width, size.height);
                if let Some(w) = gpu.window() {
                    w.request_redraw();
                }
            }
            WindowEvent::RedrawRequested => {
                let (w, h) = gpu
                    .window()
                    .map(|w| w.inner_size().into())
                    .unwrap_or((1, 1));
                if w == 0 || h == 0 {
                    // Minimised: nothing to draw until the next resize.
                    return;
                }
                match self.app.frame(gpu, w, h) {
                    Ok(control) => {
                        if let Err(e) = gpu.swap_buffers() {
                            self.result = Err(e.into());
                            event_loop.exit();
                            return;
                        }
                        match control {
                            FrameControl::Exit => event_loop.exit(),
                            FrameControl::Continue => {
                                if let Some(win) = gpu.window() {
                                    win.request_redraw();
                                }
                            }
                            FrameControl::Wait => {}
                        }
                    }
                    Err(e) => {
                        self.result = Err(e);
                        event_loop.exit();
                    }
                }
            }
            _ => {}
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        // GL objects of the app hold the context alive; drop our handle before the loop ends.
        self.gpu = None;
    }
}

/// Opens a window of `width`×`height` titled `title` and runs `app` until it exits or the
/// window is closed.
pub fn run(title: &str, width: u32, height: u32, app: &mut impl WindowApp) -> anyhow::Result<()> {
    if std::env::var_os("DISPLAY").is_none() {
        return Err(err(
            "no X display (DISPLAY is unset); use --gl egl or --gl osmesa, or run under Xvfb",
        )
        .into());
    }
    let event_loop = EventLoop::new().map_err(|e| err(format!("event loop: {e}")))?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let attrs = Window::default_attributes()
        .with_title(title)
        .with_inner_size(winit::dpi::PhysicalSize::new(width.max(1), height.max(1)));
    let mut handler = Handler {
        app,
        attrs,
        gpu: None,
        result: Ok(()),
    };
    event_loop
        .run_app(&mut handler)
        .map_err(|e| err(format!("event loop: {e}")))?;
    handler.result
}

impl WindowOwner {
    /// Resizes the surface after the window was resized.
    pub fn resize(&self, width: u32, height: u32) {
        if let (Some(w), Some(h)) = (NonZeroU32::new(width), NonZeroU32::new(height)) {
            self.surface.resize(&self.context, w, h);
        }
    }
}
