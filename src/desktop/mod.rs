//! The desktop application: a winit window, imgui panels over the renderer, painting in the
//! view, long work off the UI thread. It sits above [`crate::app`] and [`crate::ui`] and is the
//! only part that knows both the window and the panels.
//!
//! ## One UI frame
//!
//! ```text
//! synthetic input (script drag/key), one event ─► imgui                              input.rs
//! panels_ui / view_ui read AppState ─► AppCommands ─┐
//! next script line (once the last one's frame and job are done) ─┤
//!                                                   ▼ dispatch
//!      window commands here · export-movie ─► MovieRecorder (a frame per UI frame)    movie.rs
//!      jobs ─► Job (one at a time) ─► poll ─► Apply     ·    the rest ─► AppState::apply
//! draw_volume: render_progressive within up_time ─► display texture ─► imgui over it
//! FrameTimes (the `ui-frames:` summary of automated runs)                        frame_times.rs
//! ```
//!
//! The loop keeps redrawing while a frame, a job, a movie or a script is unfinished and waits
//! for input otherwise.
//!
//! ## Deliberate differences from FluoRender
//!
//! * One job at a time: a second long command while one runs is refused with a log line
//!   (FluoRender blocks the UI instead).
//! * A movie is recorded one capture-quality frame per UI frame, so the window stays
//!   responsive and Cancel works; headless scripts render it at once.
//!
//! ## Where it fails (each case has a test in `tests/it/desktop.rs` or `tests/it/tools.rs`)
//!
//! * A missing file on the command line is a usage error (exit 2) before any window opens; a
//!   file that does not load fails its script action, the run exits 1 naming the file, and
//!   `quit` closes at once only when nothing changed (`the_window_opens_files_and_reports_bad_ones`).
//! * A drag with an unknown button or an unknown key name fails that action (`input::tests`).
//! * Without a window manager (Xvfb) `minimize-window` may be ignored; the test only checks
//!   the window survives it (`the_window_paints_shows_what_it_renders_and_survives_resizing`).

mod frame_times;
mod input;
mod movie;

use crate::app::jobs::{Job, JobEnd};
use crate::app::{AppCommand, AppState, Script};
use crate::assets::Assets;
use crate::gpu::objects::{Framebuffer, VertexArray};
use crate::gpu::program::Program;
use crate::gpu::window::{self, FrameControl, WindowApp};
use crate::gpu::{Gl, GpuContext};
use crate::render::image_out;
use crate::render::volume_renderer::{RendererSettings, VolumeRenderer};
use crate::scene::Scene;
use crate::ui::{self, DesktopAction, Layout, UiState};
use anyhow::Context as _;
use imgui_winit_support::{HiDpiMode, WinitPlatform};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::rc::Rc;
use std::time::{Duration, Instant};

/// How the window starts.
#[derive(Clone, Debug, Default)]
pub struct DesktopOptions {
    /// Volume files or one project to open (none: the demo atlas).
    pub files: Vec<PathBuf>,
    /// A script of UI actions to run in the window, one per frame once the previous one's
    /// frame is complete.
    pub script: Option<PathBuf>,
    /// Close after this many frames (once the script, if any, has finished).
    pub exit_after_frames: Option<u64>,
    /// Window size (default 1400×900, or what the script's view size needs).
    pub size: Option<[u32; 2]>,
    /// Brick edge (default 256, FluoRender's streaming default).
    pub brick_size: u32,
    /// Frame time budget, ms (FluoRender `up_time`, default 100).
    pub up_time_ms: f64,
    /// OpenCL device for filters (`--cl-device`).
    pub cl_device: Option<String>,
}

/// GL objects of the window, dropped before the context (they hold it alive).
struct Gfx {
    ui_renderer: imgui_glow_renderer::Renderer,
    texture_map: imgui_glow_renderer::SimpleTextureMap,
    volume: Option<VolumeRenderer>,
    display: Framebuffer,
    present: Program,
    quad: VertexArray,
    gl: Rc<Gl>,
}

impl Drop for Gfx {
    fn drop(&mut self) {
        self.ui_renderer.destroy(&self.gl);
    }
}

struct Desktop<'a> {
    core: Core<'a>,
    platform: WinitPlatform,
    imgui: imgui::Context,
}

/// Everything of the desktop but imgui (so the UI's draw data can be held while the core
/// changes).
struct Core<'a> {
    assets: &'a Assets,
    opts: DesktopOptions,
    state: AppState,
    ui_state: UiState,
    pending: VecDeque<AppCommand>,
    script: VecDeque<AppCommand>,
    script_started: bool,
    job: Option<Job>,
    frames: u64,
    frame_done: bool,
    was_interacting: bool,
    last: Instant,
    times: frame_times::FrameTimes,
    error: Option<anyhow::Error>,
    shot: Option<(PathBuf, u8)>,
    movie: Option<movie::MovieRecorder>,
    /// Bricks, drawing ms and UI frames of the volume frame in progress (or last completed).
    frame_sum: (usize, f64, usize),
    /// Synthetic input from `drag` / `key` script actions, one event per frame.
    synthetic: VecDeque<input::Synthetic>,
    /// The layout of the last frame (where the view is in the window).
    layout: Option<Layout>,
    gfx: Option<Gfx>,
}

/// Opens the window and runs until it is closed (or the script and `exit_after_frames` end).
pub fn run(opts: DesktopOptions, assets: &Assets) -> anyhow::Result<()> {
    let mut script = VecDeque::new();
    let mut view_size = None;
    if let Some(p) = &opts.script {
        let text = std::fs::read_to_string(p)
            .with_context(|| format!("cannot read the script {}", p.display()))?;
        let s: Script = serde_json::from_str(&text).map_err(|e| {
            crate::cli::UsageError(format!("{}: {e} (see README \"script\")", p.display()))
        })?;
        view_size = Some(s.size);
        script.extend(s.actions);
    }
    let mut imgui = imgui::Context::create();
    imgui.set_ini_filename(None);
    imgui.set_log_filename(None);
    let platform = WinitPlatform::new(&mut imgui);
    let size = opts.size.unwrap_or_else(|| match view_size {
        Some(v) => Layout::window_for_view(v, ui::MENU_H),
        None => [1400, 900],
    });
    let mut pending = VecDeque::new();
    // What to open first (a script usually loads its own data).
    if opts.script.is_none() || !opts.files.is_empty() {
        pending.push_back(initial_command(&opts.files));
    }
    let core = Core {
        assets,
        state: AppState::new(Scene::new(Vec::new()), view_size.unwrap_or([512, 512])),
        ui_state: UiState::default(),
        pending,
        script,
        script_started: false,
        job: None,
        frames: 0,
        frame_done: true,
        was_interacting: false,
        last: Instant::now(),
        times: frame_times::FrameTimes {
            budget_ms: opts.up_time_ms,
            ..Default::default()
        },
        error: None,
        shot: None,
        movie: None,
        frame_sum: (0, 0.0, 0),
        synthetic: VecDeque::new(),
        layout: None,
        gfx: None,
        opts,
    };
    let mut app = Desktop {
        core,
        platform,
        imgui,
    };
    app.core.state.settings = RendererSettings {
        brick_size: app.core.opts.brick_size,
        up_time_ms: app.core.opts.up_time_ms,
        ..RendererSettings::default()
    };
    app.core.state.assets = assets.clone();
    app.core.state.cl_device = app.core.opts.cl_device.clone();
    window::run("FluoRender", size[0], size[1], &mut app)?;
    let summary = app.core.times.summary();
    if app.core.opts.exit_after_frames.is_some() || app.core.opts.script.is_some() {
        eprintln!("ui-frames: {summary}");
    }
    match app.core.error.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The command that opens `files` (a project if it is one `.vrp`), or the demo atlas.
pub fn initial_command(files: &[PathBuf]) -> AppCommand {
    match files {
        [] => AppCommand::LoadDemo {
            channels: crate::volume::demo::DEFAULT_CHANNELS,
        },
        [one] if crate::project::is_project_file(one) => {
            AppCommand::OpenProject { path: one.clone() }
        }
        _ => AppCommand::Load {
            paths: files.to_vec(),
        },
    }
}

impl Core<'_> {
    fn automated(&self) -> bool {
        self.opts.script.is_some() || self.opts.exit_after_frames.is_some()
    }

    fn scene_changed(&mut self) {
        if let Some(r) = self.gfx.as_mut().and_then(|g| g.volume.as_mut()) {
            r.restart();
        }
        self.frame_done = false;
    }

    fn fail(&mut self, what: &str, e: anyhow::Error) {
        let line = format!("{what}: {e:#}");
        tracing::error!("{line}");
        self.ui_state.log(line);
        if self.opts.script.is_some() && self.error.is_none() {
            self.error = Some(e.context(what.to_string()));
        }
    }

    /// Applies one command: window commands here, a movie one frame per UI frame, long ones
    /// as a job, the rest on the state now.
    fn dispatch(&mut self, gpu: &GpuContext, cmd: AppCommand) {
        if cmd.needs_window() {
            self.window_command(gpu, &cmd);
            return;
        }
        if let AppCommand::ExportMovie {
            dir,
            frames,
            degrees,
            axis,
        } = &cmd
        {
            self.start_movie(dir.clone(), *frames, *degrees, *axis);
            return;
        }
        match self.state.prepare(&cmd) {
            Some(work) => {
                if let Some(j) = &self.job {
                    self.ui_state.log(format!(
                        "busy with \"{}\"; wait for it or cancel it first",
                        j.name
                    ));
                    return;
                }
                if self.movie.is_some() {
                    self.ui_state
                        .log("busy recording a movie; wait for it or cancel it first");
                    return;
                }
                match work {
                    Ok(w) => {
                        let name = cmd.name();
                        self.ui_state.log(format!("started: {name}"));
                        self.job = Some(Job::spawn(name, w));
                    }
                    Err(e) => self.fail("cannot start", e),
                }
            }
            None => {
                let gfx = self.gfx.as_mut();
                let renderer = match gfx {
                    Some(g) => &mut g.volume,
                    None => return,
                };
                match self.state.apply(&cmd, Some(gpu), self.assets, renderer) {
                    Ok(o) => {
                        if !matches!(
                            cmd,
                            AppCommand::Orbit { .. }
                                | AppCommand::Pan { .. }
                                | AppCommand::Zoom { .. }
                        ) {
                            self.ui_state.log(o.description);
                        }
                    }
                    Err(e) => self.fail(cmd.name(), e),
                }
                if !cmd.keeps_scene() {
                    self.scene_changed();
                }
            }
        }
    }

    /// The commands of [`crate::app::Area::Window`].
    fn window_command(&mut self, gpu: &GpuContext, cmd: &AppCommand) {
        match cmd {
            AppCommand::WindowScreenshot { path } => self
                .ui_state
                .desktop
                .push(DesktopAction::WindowScreenshot(path.clone())),
            AppCommand::Quit => self.ui_state.desktop.push(DesktopAction::Quit),
            AppCommand::Drag {
                from,
                to,
                button,
                steps,
            } => {
                let origin = self.layout.map(|l| l.view.0).unwrap_or([0.0, 0.0]);
                match input::drag(origin, *from, *to, button, *steps) {
                    Ok(events) => self.synthetic.extend(events),
                    Err(e) => self.fail("drag", e),
                }
            }
            AppCommand::Key { key, ctrl, shift } => match input::key(key, *ctrl, *shift) {
                Ok(events) => self.synthetic.extend(events),
                Err(e) => self.fail("key", e),
            },
            AppCommand::ShowPanel { panel } => {
                self.ui_state.show_panel = Some(panel.to_ascii_lowercase());
            }
            AppCommand::ResizeWindow { width, height } => {
                if let Some(w) = gpu.window() {
                    let _ = w.request_inner_size(winit::dpi::PhysicalSize::new(
                        (*width).clamp(1, 16384),
                        (*height).clamp(1, 16384),
                    ));
                    self.ui_state
                        .log(format!("asked for a {width}×{height} window"));
                }
            }
            AppCommand::MinimizeWindow { minimized } => {
                if let Some(w) = gpu.window() {
                    w.set_minimized(*minimized);
                }
            }
            other => self.fail(
                other.name(),
                anyhow::anyhow!("not a window command; this is a bug"),
            ),
        }
    }

    fn poll_job(&mut self) {
        let Some(job) = &self.job else {
            self.ui_state.job = None;
            return;
        };
        if std::mem::take(&mut self.ui_state.cancel_job) {
            job.cancel();
        }
        let (f, msg) = job.status();
        self.ui_state.job = Some((job.name.clone(), f, msg));
        let Some(end) = job.poll() else { return };
        let name = job.name.clone();
        self.job = None;
        self.ui_state.job = None;
        match end {
            JobEnd::Done(apply) => match apply(&mut self.state) {
                Ok(o) => {
                    self.ui_state.log(o.description);
                    self.scene_changed();
                }
                Err(e) => self.fail(&name, e),
            },
            JobEnd::Failed(e) => self.fail(&name, e),
            JobEnd::Cancelled => self
                .ui_state
                .log(format!("{name}: cancelled; nothing was changed")),
        }
    }

    /// Draws what the budget allows of the volume frame and shows it in the display texture.
    fn draw_volume(&mut self, gpu: &GpuContext) -> anyhow::Result<()> {
        let Some(g) = self.gfx.as_mut() else {
            return Ok(());
        };
        let [w, h] = self.state.size;
        let r = match g.volume.as_mut() {
            Some(r) => r,
            None => g.volume.insert(VolumeRenderer::new(
                gpu,
                self.assets,
                w,
                h,
                self.state.settings,
            )?),
        };
        if r.size() != [w, h] {
            r.resize(gpu, w, h)?;
            self.frame_done = false;
        }
        if g.display.size() != [w, h] {
            g.display = Framebuffer::new_rgba32f(&g.gl, w, h, "display buffer")?;
            self.frame_done = false;
        }
        let interacting = self.ui_state.interacting;
        if self.was_interacting && !interacting {
            // The camera stopped: draw again at full quality.
            r.restart();
            self.frame_done = false;
        }
        self.was_interacting = interacting;
        r.settings.interactive = interacting;
        if !self.frame_done {
            let budget = Duration::from_secs_f64(self.state.settings.up_time_ms.max(1.0) / 1e3);
            if !r.in_progress() {
                self.frame_sum = (0, 0.0, 0);
            }
            let st = r.render_progressive(gpu, &self.state.scene, Some(budget))?;
            self.frame_sum.0 += st.bricks_drawn;
            self.frame_sum.1 += st.ms;
            self.frame_sum.2 += 1;
            self.frame_done = st.done;
            if st.bricks_drawn > 0 {
                self.times
                    .render
                    .push((st.ms, st.bricks_drawn, st.max_brick_ms));
            }
            self.ui_state.frame_fraction = if st.done { 1.0 } else { 0.5 };
            let (bricks, ms, calls) = self.frame_sum;
            self.ui_state.frame_text = format!(
                "{}{bricks} bricks of {} units in {calls} frame(s), {:.1} s; last frame {} bricks in {:.0} ms",
                if interacting { "interactive: " } else if st.done { "complete: " } else { "drawing: " },
                st.units,
                ms / 1e3,
                st.bricks_drawn,
                st.ms,
            );
        }
        g.display.bind();
        gpu.set_blend(None);
        g.present.use_program();
        g.present.set_i32("tex0", 0);
        r.base().color.bind(0);
        g.quad.draw(glow::TRIANGLES, 0, 3);
        crate::gl_check!(gpu.gl())?;
        Ok(())
    }
}

impl Desktop<'_> {
    fn frame_inner(&mut self, gpu: &GpuContext, w: u32, h: u32) -> anyhow::Result<FrameControl> {
        let t0 = Instant::now();
        let window = gpu.window().context("the desktop needs a window")?;
        let now = Instant::now();
        self.imgui.io_mut().update_delta_time(now - self.core.last);
        self.core.last = now;
        self.platform
            .prepare_frame(self.imgui.io_mut(), window)
            .map_err(|e| anyhow::anyhow!("imgui frame: {e}"))?;
        if let Some(ev) = self.core.synthetic.pop_front() {
            input::feed(self.imgui.io_mut(), ev);
        }
        let tex = self
            .core
            .gfx
            .as_ref()
            .map(|g| imgui::TextureId::new(g.display.color.raw() as usize));
        let ui = self.imgui.new_frame();
        let layout = Layout::of(ui.io().display_size, ui::MENU_H);
        self.core.layout = Some(layout);
        let mut out = Vec::new();
        let view_size = ui::render_view::view_ui(
            ui,
            &layout,
            &self.core.state,
            &mut self.core.ui_state,
            &mut out,
            tex,
        );
        ui::panels_ui(
            ui,
            &layout,
            &self.core.state,
            &mut self.core.ui_state,
            &mut out,
        );
        self.platform.prepare_render(ui, window);
        let draw_data = self.imgui.render();

        // Script lines, one per frame, each after the previous one's frame and job are done
        // and what the panels emitted this frame (e.g. the stroke of a synthetic drag).
        if self.core.job.is_none()
            && self.core.frame_done
            && self.core.pending.is_empty()
            && out.is_empty()
            && self.core.shot.is_none()
            && self.core.movie.is_none()
            && self.core.synthetic.is_empty()
            && !self.core.ui_state.interacting
        {
            if let Some(cmd) = self.core.script.pop_front() {
                self.core.script_started = true;
                self.core.ui_state.log(format!("script: {}", cmd.name()));
                self.core.pending.push_back(cmd);
            }
        }
        self.core.pending.extend(out);
        if self.core.state.size != view_size {
            self.core.state.size = view_size;
            self.core.frame_done = false;
        }
        while let Some(cmd) = self.core.pending.pop_front() {
            self.core.dispatch(gpu, cmd);
        }
        self.core.poll_job();
        self.core.movie_step(gpu);
        let mut window_shot = None;
        // A window screenshot waits two frames, so panel changes asked for just before it
        // (a tab brought to the front) are drawn.
        if let Some((p, n)) = self.core.shot.take() {
            if n == 0 {
                window_shot = Some(p);
            } else {
                self.core.shot = Some((p, n - 1));
            }
        }
        let mut quit = false;
        for a in std::mem::take(&mut self.core.ui_state.desktop) {
            match a {
                DesktopAction::WindowScreenshot(p) => self.core.shot = Some((p, 2)),
                DesktopAction::Quit => quit = true,
            }
        }
        if let Err(e) = self.core.draw_volume(gpu) {
            self.core.fail("rendering", e);
        }

        let Some(g) = self.core.gfx.as_mut() else {
            return Ok(FrameControl::Exit);
        };
        gpu.bind_default_framebuffer(w, h);
        gpu.clear_color([0.1, 0.1, 0.12, 1.0]);
        g.ui_renderer
            .render(&g.gl, &g.texture_map, draw_data)
            .map_err(|e| anyhow::anyhow!("imgui draw: {e}"))?;
        if let Some(p) = window_shot {
            gpu.finish();
            let rgba = gpu.read_pixels_rgba8(w, h);
            let top_down = image_out::flip_rows_rgba8(&rgba, w, h);
            let mut opaque = top_down;
            for px in opaque.chunks_exact_mut(4) {
                px[3] = 255;
            }
            match image_out::write_png(&p, &opaque, w, h) {
                Ok(()) => self
                    .core
                    .ui_state
                    .log(format!("window screenshot {} ({w}×{h})", p.display())),
                Err(e) => self.core.fail("window screenshot", e),
            }
        }
        self.core.frames += 1;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        self.core.times.ms.push(ms);
        if self.core.ui_state.interacting {
            self.core.times.interactive.push(ms);
        }
        if self.core.error.is_some() && self.core.opts.script.is_some() {
            return Ok(FrameControl::Exit);
        }
        let script_done = self.core.script.is_empty()
            && self.core.pending.is_empty()
            && self.core.job.is_none()
            && self.core.shot.is_none()
            && self.core.movie.is_none()
            && self.core.synthetic.is_empty();
        if let Some(n) = self.core.opts.exit_after_frames {
            if self.core.frames >= n && script_done && self.core.frame_done {
                return Ok(FrameControl::Exit);
            }
        } else if self.core.opts.script.is_some() && script_done && self.core.frame_done {
            return Ok(FrameControl::Exit);
        }
        if quit && !self.core.state.modified {
            return Ok(FrameControl::Exit);
        }
        if quit {
            self.core.ui_state.confirm_close = true;
        }
        if std::mem::take(&mut self.core.ui_state.close_now) {
            return Ok(FrameControl::Exit);
        }
        let busy = !self.core.frame_done
            || self.core.job.is_some()
            || !self.core.script.is_empty()
            || !self.core.pending.is_empty()
            || self.core.ui_state.interacting
            || self.core.shot.is_some()
            || !self.core.synthetic.is_empty()
            || self.core.movie.is_some()
            || self.core.opts.exit_after_frames.is_some();
        Ok(if busy {
            FrameControl::Continue
        } else {
            FrameControl::Wait
        })
    }
}

impl WindowApp for Desktop<'_> {
    fn init(&mut self, gpu: &GpuContext) -> anyhow::Result<()> {
        let window = gpu.window().context("the desktop needs a window")?;
        self.platform
            .attach_window(self.imgui.io_mut(), window, HiDpiMode::Locked(1.0));
        let gl = gpu.gl().clone();
        let mut texture_map = imgui_glow_renderer::SimpleTextureMap::default();
        let ui_renderer =
            imgui_glow_renderer::Renderer::new(&gl, &mut self.imgui, &mut texture_map, true)
                .map_err(|e| anyhow::anyhow!("imgui renderer: {e}"))?;
        let [w, h] = self.core.state.size;
        self.core.gfx = Some(Gfx {
            ui_renderer,
            texture_map,
            volume: None,
            display: Framebuffer::new_rgba32f(&gl, w.max(1), h.max(1), "display buffer")?,
            present: Program::from_assets(
                &gl,
                self.core.assets,
                "util/fullscreen.vert",
                "util/present.frag",
                &[],
            )?,
            quad: VertexArray::empty(&gl)?,
            gl,
        });
        tracing::info!(
            "desktop: {} ({}), brick size {}, frame budget {} ms",
            gpu.info.renderer,
            gpu.info.version,
            self.core.state.settings.brick_size,
            self.core.state.settings.up_time_ms
        );
        Ok(())
    }

    fn frame(&mut self, gpu: &GpuContext, w: u32, h: u32) -> anyhow::Result<FrameControl> {
        match self.frame_inner(gpu, w, h) {
            Ok(c) => Ok(c),
            Err(e) => {
                // Keep the window (and what is loaded) on a failed frame; scripts stop.
                self.core.fail("frame", e);
                Ok(if self.core.opts.script.is_some() {
                    FrameControl::Exit
                } else {
                    FrameControl::Wait
                })
            }
        }
    }

    fn event(&mut self, gpu: &GpuContext, event: &winit::event::WindowEvent) {
        if let Some(window) = gpu.window() {
            let e: winit::event::Event<()> = winit::event::Event::WindowEvent {
                window_id: window.id(),
                event: event.clone(),
            };
            self.platform.handle_event(self.imgui.io_mut(), window, &e);
        }
    }

    fn close_requested(&mut self) -> bool {
        if !self.core.state.modified || self.core.automated() || self.core.ui_state.close_now {
            return true;
        }
        self.core.ui_state.confirm_close = true;
        false
    }
}
