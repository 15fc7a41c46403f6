//! `fluorender render`.

use super::UsageError;
use crate::assets::Assets;
use crate::cli::{Cli, RenderArgs};
use crate::gpu::{window, GlBackend, GpuContext};
use crate::render::image_out;
use crate::render::volume_renderer::{FrameStats, RendererSettings, VolumeRenderer};
use crate::scene::{range, ColorMode, Scene};
use crate::volume::demo::DemoAtlas;
use anyhow::Context as _;
use std::collections::HashSet;
use std::time::{Duration, Instant};

/// What `render` did, as printed with `--json`.
#[derive(Debug, serde::Serialize)]
pub struct RenderSummary {
    /// Output file.
    pub output: String,
    /// Image size.
    pub size: [u32; 2],
    /// GL backend used.
    pub gl_backend: GlBackend,
    /// `GL_RENDERER`.
    pub gl_renderer: String,
    /// `GL_VERSION`.
    pub gl_version: String,
    /// Channels in the scene.
    pub channels: usize,
    /// Channels drawn.
    pub visible_channels: usize,
    /// Milliseconds building the scene (demo generation or reading files).
    pub scene_ms: f64,
    /// Milliseconds of the first frame (equals the whole frame without `--budget-ms`).
    pub first_frame_ms: f64,
    /// Milliseconds until the frame was complete.
    pub total_ms: f64,
    /// Frames drawn until complete.
    pub frames: usize,
    /// Bricks drawn, bricks skipped as empty, slices drawn (summed over frames).
    pub bricks_drawn: usize,
    /// Bricks skipped as empty.
    pub bricks_empty: usize,
    /// Slice polygons drawn.
    pub slices: usize,
    /// Fragments shaded (the slice polygons' areas in pixels).
    pub fragments: u64,
    /// Bricks drawn cut to their occupied box (empty-space clipping).
    pub bricks_clipped: usize,
    /// Texture pool counters.
    pub pool: crate::render::pool::PoolStats,
    /// Per channel: name and the 4×4 pixel-from-voxel matrix (column-major).
    pub pixel_from_voxel: Vec<ChannelMatrix>,
}

/// A channel's voxel → pixel matrix.
#[derive(Debug, serde::Serialize)]
pub struct ChannelMatrix {
    /// Channel name.
    pub name: String,
    /// Column-major 4×4.
    pub matrix: [f64; 16],
}

/// The scene of `inputs` at `--time` ([`Scene::from_files`]); a file with fewer time points
/// is a usage error.
fn file_scene(inputs: &[std::path::PathBuf], time: usize) -> anyhow::Result<Scene> {
    Scene::from_files(inputs, time).map_err(|e| match e {
        crate::io::IoError::OutOfRange {
            path,
            what: "time point",
            index,
            count,
        } => UsageError(format!(
            "--time {index}: {} has {count} time point(s)",
            path.display()
        ))
        .into(),
        e => e.into(),
    })
}

pub(crate) fn build_scene(args: &RenderArgs) -> anyhow::Result<Scene> {
    let mut scene = match (args.demo, args.inputs.is_empty()) {
        (Some(_), false) => {
            return Err(UsageError("give either --demo or input files, not both".into()).into());
        }
        (Some(n), true) => {
            if !(1..=1024).contains(&n) {
                return Err(UsageError(format!("--demo {n} is outside 1..=1024 channels")).into());
            }
            Scene::demo(&DemoAtlas::with_channels(n))
        }
        (None, false) => file_scene(&args.inputs, args.time)?,
        (None, true) => {
            return Err(UsageError(
                "nothing to render: give input files, --demo or --project P.vrp".into(),
            )
            .into())
        }
    };
    apply_view_flags(&mut scene, args)?;
    Ok(scene)
}

pub(crate) fn apply_view_flags(scene: &mut Scene, args: &RenderArgs) -> anyhow::Result<()> {
    apply_flags(scene, args, None)
}

/// The `render` flags given on the command line (as opposed to clap defaults), found by parsing
/// the process arguments again; empty when `run` was called without them.
fn explicit_flags() -> HashSet<String> {
    use clap::parser::ValueSource;
    use clap::CommandFactory;
    let Ok(m) = Cli::command().try_get_matches_from(std::env::args_os()) else {
        return HashSet::new();
    };
    let Some(("render", rm)) = m.subcommand() else {
        return HashSet::new();
    };
    rm.ids()
        .filter(|id| rm.value_source(id.as_str()) == Some(ValueSource::CommandLine))
        .map(|id| id.as_str().to_string())
        .collect()
}

/// The scene of `--project P.vrp` and the project's memory settings; data files that cannot be
/// loaded are reported on stderr (with where they were searched) and left out.
fn project_scene(
    path: &std::path::Path,
    args: &RenderArgs,
) -> anyhow::Result<(Scene, crate::project::ProjectSettings)> {
    let mut p = crate::project::open(path)?;
    for w in &p.warnings {
        eprintln!("warning: {w}");
    }
    let loaded = p.load_scene();
    for m in &loaded.missing {
        eprintln!("warning: {}: {m}", path.display());
    }
    if loaded.scene.channels.is_empty() && !p.volumes.is_empty() {
        anyhow::bail!(
            "{}: none of its {} volume(s) could be loaded (see the warnings above); put the data files next to the project or fix their paths",
            path.display(),
            p.volumes.len()
        );
    }
    let mut scene = loaded.scene;
    apply_flags(&mut scene, args, Some(&explicit_flags()))?;
    Ok((scene, p.settings))
}

/// Applies the view flags; with `explicit` (a project's scene) only those given on the command
/// line replace the project's values.
fn apply_flags(
    scene: &mut Scene,
    args: &RenderArgs,
    explicit: Option<&HashSet<String>>,
) -> anyhow::Result<()> {
    let given = |id: &str| explicit.is_none_or(|e| e.contains(id));
    if !(args.zoom.is_finite() && args.zoom > 0.0) {
        return Err(UsageError(format!("--zoom {} must be a positive number", args.zoom)).into());
    }
    if given("rotate") {
        scene.camera.obj_rot = args.rotate;
    }
    if given("zoom") {
        scene.camera.scale = args.zoom;
    }
    if given("persp") {
        scene.camera.perspective = args.persp;
    }
    if given("mix") {
        scene.mix = args.mix;
    }
    if let Some(crate::cli::IndexList(list)) = &args.channels {
        if let Some(&bad) = list.iter().find(|&&c| c >= scene.channels.len()) {
            return Err(UsageError(format!(
                "--channels: there is no channel {bad} (the scene has {})",
                scene.channels.len()
            ))
            .into());
        }
    }
    for (i, ch) in scene.channels.iter_mut().enumerate() {
        let s = &mut ch.settings;
        if let Some(crate::cli::IndexList(list)) = &args.channels {
            s.visible = list.contains(&i);
        }
        if let Some(m) = args.mode {
            s.render_mode = m;
        }
        if let Some(g) = args.gamma {
            s.gamma3d = checked("--gamma", &range::GAMMA, g)?;
        }
        if let Some(a) = args.alpha {
            s.alpha = checked("--alpha", &range::ALPHA, a)?;
        }
        if let Some(i) = args.shadow {
            s.shadow = true;
            s.shadow_intensity = checked("--shadow", &range::SHADOW_INTENSITY, i)?;
        }
        if args.shading {
            s.shading = true;
        }
        if args.noise_reduction {
            s.noise_reduction = true;
        }
        if let Some(c) = args.colormap {
            s.main_mode = ColorMode::Colormap;
            s.colormap = c;
        }
        if let Some(r) = args.sample_rate {
            s.sample_rate = checked("--sample-rate", &range::SAMPLE_RATE, r)?;
        }
    }
    Ok(())
}

/// `v` as the model's `range` takes it; a refused value is a usage error of `flag`.
fn checked(flag: &str, range: &range::Range, v: f64) -> Result<f64, UsageError> {
    range
        .check(v)
        .map_err(|e| UsageError(format!("{flag} {v} {}", e.rule)))
}

/// Draws the scene to completion; returns (first frame stats, frames, total ms, summed stats).
fn draw(
    gpu: &GpuContext,
    r: &mut VolumeRenderer,
    scene: &Scene,
    budget: Option<Duration>,
) -> anyhow::Result<(FrameStats, usize, f64, FrameStats)> {
    let t0 = Instant::now();
    r.restart();
    let bar = indicatif::ProgressBar::new_spinner().with_message("rendering");
    let mut first = None;
    let mut sum = FrameStats::default();
    let mut frames = 0;
    loop {
        let s = r.render_progressive(gpu, scene, budget)?;
        frames += 1;
        sum.bricks_drawn += s.bricks_drawn;
        sum.bricks_empty += s.bricks_empty;
        sum.slices += s.slices;
        sum.fragments += s.fragments;
        sum.bricks_clipped += s.bricks_clipped;
        sum.pool = s.pool;
        sum.units = s.units;
        if first.is_none() {
            first = Some(s);
        }
        bar.set_message(format!("rendering: frame {frames}"));
        bar.tick();
        if s.done {
            break;
        }
    }
    bar.finish_and_clear();
    let first = first.context("no frame drawn")?;
    Ok((first, frames, t0.elapsed().as_secs_f64() * 1e3, sum))
}

fn summary(
    gpu: &GpuContext,
    args: &RenderArgs,
    scene: &Scene,
    scene_ms: f64,
    drawn: &(FrameStats, usize, f64, FrameStats),
) -> RenderSummary {
    let (w, h) = args.size;
    let (first, frames, total_ms, sum) = drawn;
    RenderSummary {
        output: args.output.display().to_string(),
        size: [w, h],
        gl_backend: gpu.backend(),
        gl_renderer: gpu.info.renderer.clone(),
        gl_version: gpu.info.version.clone(),
        channels: scene.channels.len(),
        visible_channels: scene.channels.iter().filter(|c| c.settings.visible).count(),
        scene_ms,
        first_frame_ms: first.ms,
        total_ms: *total_ms,
        frames: *frames,
        bricks_drawn: sum.bricks_drawn,
        bricks_empty: sum.bricks_empty,
        slices: sum.slices,
        fragments: sum.fragments,
        bricks_clipped: sum.bricks_clipped,
        pool: sum.pool,
        pixel_from_voxel: scene
            .channels
            .iter()
            .map(|c| ChannelMatrix {
                name: c.name.clone(),
                matrix: scene
                    .camera
                    .pixel_from_voxel(
                        c.source.dims(),
                        c.source.spacing(),
                        c.settings.scaling,
                        w,
                        h,
                    )
                    .to_cols_array(),
            })
            .collect(),
    }
}

struct WindowRender<'a> {
    args: &'a RenderArgs,
    assets: &'a Assets,
    scene: &'a Scene,
    scene_ms: f64,
    settings: RendererSettings,
    renderer: Option<VolumeRenderer>,
    result: Option<(Vec<u8>, RenderSummary)>,
}

impl window::WindowApp for WindowRender<'_> {
    fn init(&mut self, gpu: &GpuContext) -> anyhow::Result<()> {
        let (w, h) = self.args.size;
        self.renderer = Some(VolumeRenderer::new(gpu, self.assets, w, h, self.settings)?);
        Ok(())
    }
    fn frame(&mut self, gpu: &GpuContext, w: u32, h: u32) -> anyhow::Result<window::FrameControl> {
        let Some(r) = self.renderer.as_mut() else {
            return Ok(window::FrameControl::Exit);
        };
        let budget = self
            .args
            .budget_ms
            .map(|ms| Duration::from_secs_f64(ms / 1e3));
        let drawn = draw(gpu, r, self.scene, budget)?;
        let (iw, ih) = self.args.size;
        let (cw, ch) = (iw.min(w), ih.min(h));
        gpu.bind_default_framebuffer(w, h);
        gpu.clear_color([0.0, 0.0, 0.0, 1.0]);
        r.base().blit_to_default(cw, ch);
        gpu.bind_default_framebuffer(w, h);
        gpu.finish();
        let mut rgba = gpu.read_pixels_rgba8(cw, ch);
        for px in rgba.chunks_exact_mut(4) {
            px[3] = 255;
        }
        let s = summary(gpu, self.args, self.scene, self.scene_ms, &drawn);
        self.result = Some((image_out::flip_rows_rgba8(&rgba, cw, ch), s));
        Ok(window::FrameControl::Exit)
    }
}

pub(super) fn run(cli: &Cli, args: &RenderArgs, assets: &Assets) -> anyhow::Result<()> {
    if args.brick_size < 8 || args.brick_size > 2048 {
        return Err(UsageError(format!(
            "--brick-size {} is outside 8..=2048",
            args.brick_size
        ))
        .into());
    }
    if let Some(b) = args.budget_ms {
        if b.is_nan() || b <= 0.0 {
            return Err(UsageError(format!("--budget-ms {b} must be positive")).into());
        }
    }
    let t = Instant::now();
    let mut settings = RendererSettings {
        brick_size: args.brick_size,
        capture: true,
        empty_space_clip: !args.no_empty_space_clip,
        ..RendererSettings::default()
    };
    let scene = match &args.project {
        Some(p) => {
            let (scene, ps) = project_scene(p, args)?;
            if !explicit_flags().contains("brick_size") {
                settings.brick_size = ps.brick_size();
            }
            if let Some(mb) = ps.gpu_memory_mb() {
                settings.gpu_memory_mb = mb;
            }
            scene
        }
        None => build_scene(args)?,
    };
    let scene_ms = t.elapsed().as_secs_f64() * 1e3;
    let (w, h) = args.size;
    let backend = cli.gl.resolve(false);
    if args.movie.is_some() {
        if backend == GlBackend::Window {
            return Err(UsageError(
                "--movie renders off-screen: use --gl auto, egl or osmesa".into(),
            )
            .into());
        }
        crate::app::check_movie(args.frames, args.degrees)
            .map_err(|e| UsageError(e.to_string()))?;
    }
    let (rgba, summary) = if backend == GlBackend::Window {
        let mut app = WindowRender {
            args,
            assets,
            scene: &scene,
            scene_ms,
            settings,
            renderer: None,
            result: None,
        };
        window::run("FluoRender", w, h, &mut app)?;
        app.result
            .context("the window closed before the image was drawn")?
    } else {
        let gpu = GpuContext::headless(backend)?;
        let mut r = VolumeRenderer::new(&gpu, assets, w, h, settings)?;
        let budget = args.budget_ms.map(|ms| Duration::from_secs_f64(ms / 1e3));
        let drawn = draw(&gpu, &mut r, &scene, budget)?;
        let px = r.base().read_rgba_f32();
        let rgba = image_out::base_to_rgba8(&px, w, h);
        if let Some(path) = &args.float {
            write_float(path, &float_image(&px, &r.output().read_rgba_f32()), w, h)?;
        }
        if let Some(dir) = &args.movie {
            write_movie(&gpu, &mut r, &scene, budget, dir, args)?;
        }
        (rgba, summary(&gpu, args, &scene, scene_ms, &drawn))
    };
    let oh = summary.size[1].min((rgba.len() / 4) as u32 / summary.size[0].max(1));
    image_out::write_png(&args.output, &rgba, (rgba.len() / 4) as u32 / oh.max(1), oh)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_summary(&summary);
    }
    Ok(())
}

/// Renders the frames of `--movie` (the scene's camera turned per frame) into `dir`.
fn write_movie(
    gpu: &GpuContext,
    r: &mut VolumeRenderer,
    scene: &Scene,
    budget: Option<Duration>,
    dir: &std::path::Path,
    args: &RenderArgs,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let (w, h) = args.size;
    let mut s = scene.clone();
    for i in 0..args.frames {
        s.camera = crate::app::movie_camera(&scene.camera, args.axis, args.degrees, args.frames, i);
        draw(gpu, r, &s, budget)?;
        let px = r.base().read_rgba_f32();
        let rgba = image_out::base_to_rgba8(&px, w, h);
        image_out::write_png(&crate::app::movie_frame_path(dir, i), &rgba, w, h)?;
    }
    if !args.json {
        eprintln!(
            "fluorender render: movie of {} frames over {}° about {:?} in {}",
            args.frames,
            args.degrees,
            args.axis,
            dir.display()
        );
    }
    Ok(())
}

/// The pixels of `--float`: the base buffer's RGB — the finished image over the background,
/// what FluoRender's 32-bit capture reads from its final buffer — and, as A, the output
/// buffer's alpha (how much the data covers the pixel, before the view's adjustment).
fn float_image(base: &[f32], output: &[f32]) -> Vec<f32> {
    let mut px = base.to_vec();
    for (p, o) in px.chunks_exact_mut(4).zip(output.chunks_exact(4)) {
        p[3] = o[3];
    }
    px
}

/// Writes RGBA f32 pixels (bottom row first, as GL reads) as a 4-channel float TIFF, top row
/// first, channels R, G, B, A.
fn write_float(path: &std::path::Path, px: &[f32], w: u32, h: u32) -> anyhow::Result<()> {
    let plane = |c: usize| -> anyhow::Result<crate::volume::Volume> {
        let mut v = Vec::with_capacity((w * h) as usize);
        for y in (0..h as usize).rev() {
            for x in 0..w as usize {
                v.push(px[(y * w as usize + x) * 4 + c]);
            }
        }
        Ok(crate::volume::Volume::new(
            ["R", "G", "B", "A"][c],
            [w, h, 1],
            crate::volume::Voxels::F32(v),
        )?)
    };
    let planes = [plane(0)?, plane(1)?, plane(2)?, plane(3)?];
    let refs: Vec<&crate::volume::Volume> = planes.iter().collect();
    crate::io::write_channels(path, &refs, crate::io::WriteOptions::default())?;
    Ok(())
}

fn print_summary(s: &RenderSummary) {
    println!(
        "fluorender render: {} of {} channels, {}×{} image",
        s.visible_channels, s.channels, s.size[0], s.size[1]
    );
    println!(
        "  GL: {} — {} ({})",
        s.gl_backend.name(),
        s.gl_renderer,
        s.gl_version
    );
    println!("  scene built in {:.0} ms", s.scene_ms);
    println!(
        "  drew {} bricks ({} empty skipped), {} slices in {} frame(s): first {:.0} ms, complete {:.0} ms",
        s.bricks_drawn, s.bricks_empty, s.slices, s.frames, s.first_frame_ms, s.total_ms
    );
    println!(
        "  textures: {} bricks uploaded, {:.1} MB, peak resident {:.1} MB",
        s.pool.uploads,
        s.pool.uploaded_bytes as f64 / 1e6,
        s.pool.peak_bytes as f64 / 1e6
    );
    println!("  wrote {}", s.output);
}
