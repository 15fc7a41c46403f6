//! `fluorender render`.

use super::UsageError;
use crate::assets::Assets;
use crate::cli::{Cli, RenderArgs};
use crate::gpu::{window, GlBackend, GpuContext};
use crate::render::image_out;
use crate::render::preview::{MipPreview, PreviewChannel, PreviewStats};
use crate::volume::demo::{DemoAtlas, DemoChannel};
use anyhow::Context as _;
use std::time::Instant;

/// What `render --demo` did, as printed.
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
    /// Demo volume size.
    pub volume_dims: [u32; 3],
    /// Channels drawn.
    pub channels: usize,
    /// Milliseconds generating the procedural channels.
    pub generate_ms: f64,
    /// Milliseconds uploading and drawing (GL finished).
    pub draw_ms: f64,
    /// Bytes of voxels generated (cropped boxes).
    pub generated_bytes: usize,
    /// Bytes the channels would take at full volume size.
    pub full_size_bytes: usize,
    /// Drawing cost.
    pub stats: PreviewStats,
}

fn draw_demo(
    gpu: &GpuContext,
    assets: &Assets,
    args: &RenderArgs,
    atlas: &DemoAtlas,
) -> anyhow::Result<(MipPreview, f64, f64, usize)> {
    let (w, h) = args.size;
    let mut preview = MipPreview::new(gpu, assets, w, h, atlas.dims)?;
    let bar = indicatif::ProgressBar::new(atlas.channels as u64).with_message("drawing channels");
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} [{elapsed}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let (mut gen_s, mut draw_s, mut bytes) = (0.0, 0.0, 0usize);
    for i in 0..atlas.channels {
        let t0 = Instant::now();
        let ch: DemoChannel = atlas.channel(i);
        let t1 = Instant::now();
        preview.draw_channel(
            gpu,
            &PreviewChannel {
                bbox: ch.bbox,
                voxels: &ch.voxels,
                color: ch.color,
            },
        )?;
        // Each channel's voxels are dropped here: host memory holds one channel at a time.
        bytes += ch.voxels.len();
        gen_s += (t1 - t0).as_secs_f64();
        draw_s += t1.elapsed().as_secs_f64();
        bar.inc(1);
    }
    let t = Instant::now();
    gpu.finish();
    draw_s += t.elapsed().as_secs_f64();
    bar.finish_and_clear();
    Ok((preview, gen_s * 1e3, draw_s * 1e3, bytes))
}

struct WindowRender<'a> {
    args: &'a RenderArgs,
    assets: &'a Assets,
    atlas: DemoAtlas,
    result: Option<(Vec<u8>, RenderSummary)>,
    preview: Option<(MipPreview, f64, f64, usize)>,
}

impl window::WindowApp for WindowRender<'_> {
    fn init(&mut self, gpu: &GpuContext) -> anyhow::Result<()> {
        self.preview = Some(draw_demo(gpu, self.assets, self.args, &self.atlas)?);
        Ok(())
    }
    fn frame(&mut self, gpu: &GpuContext, w: u32, h: u32) -> anyhow::Result<window::FrameControl> {
        let Some((preview, gen_ms, draw_ms, bytes)) = self.preview.as_ref() else {
            return Ok(window::FrameControl::Exit);
        };
        let (iw, ih) = self.args.size;
        if (w, h) != (iw, ih) {
            // The window manager gave another size; wait for ours, else draw what we have.
            tracing::debug!("window is {w}×{h}, image {iw}×{ih}");
        }
        gpu.bind_default_framebuffer(w, h);
        gpu.clear_color([0.0, 0.0, 0.0, 1.0]);
        preview.target().blit_to_default(iw.min(w), ih.min(h));
        gpu.bind_default_framebuffer(w, h);
        gpu.finish();
        let mut rgba = gpu.read_pixels_rgba8(iw.min(w), ih.min(h));
        for px in rgba.chunks_exact_mut(4) {
            px[3] = 255;
        }
        let top_first = image_out::flip_rows_rgba8(&rgba, iw.min(w), ih.min(h));
        let summary = summary(
            gpu,
            self.args,
            &self.atlas,
            preview,
            *gen_ms,
            *draw_ms,
            *bytes,
        );
        self.result = Some((top_first, summary));
        Ok(window::FrameControl::Exit)
    }
}

fn summary(
    gpu: &GpuContext,
    args: &RenderArgs,
    atlas: &DemoAtlas,
    preview: &MipPreview,
    generate_ms: f64,
    draw_ms: f64,
    generated_bytes: usize,
) -> RenderSummary {
    RenderSummary {
        output: args.output.display().to_string(),
        size: [args.size.0, args.size.1],
        gl_backend: gpu.backend(),
        gl_renderer: gpu.info.renderer.clone(),
        gl_version: gpu.info.version.clone(),
        volume_dims: atlas.dims,
        channels: atlas.channels,
        generate_ms,
        draw_ms,
        generated_bytes,
        full_size_bytes: atlas.channels * atlas.dims.iter().map(|&d| d as usize).product::<usize>(),
        stats: preview.stats,
    }
}

pub(super) fn run(cli: &Cli, args: &RenderArgs, assets: &Assets) -> anyhow::Result<()> {
    if !(1..=1024).contains(&args.channels) {
        return Err(UsageError(format!("--channels {} is outside 1..=1024", args.channels)).into());
    }
    let atlas = DemoAtlas::with_channels(args.channels);
    let (w, h) = args.size;
    let backend = cli.gl.resolve(true);
    let (rgba, summary) = if backend == GlBackend::Window {
        let mut app = WindowRender {
            args,
            assets,
            atlas,
            result: None,
            preview: None,
        };
        window::run("FluoRender", w, h, &mut app)?;
        app.result
            .context("the window closed before the image was drawn")?
    } else {
        let gpu = GpuContext::headless(if cli.gl == GlBackend::Auto {
            GlBackend::Auto
        } else {
            backend
        })?;
        let (preview, gen_ms, draw_ms, bytes) = draw_demo(&gpu, assets, args, &atlas)?;
        let px = preview.target().read_rgba_f32();
        let rgba = image_out::premultiplied_to_rgba8(&px, w, h, [0.0, 0.0, 0.0]);
        let s = summary(&gpu, args, &atlas, &preview, gen_ms, draw_ms, bytes);
        (rgba, s)
    };
    let (ow, oh) = (rgba.len() / 4 / summary.size[1] as usize, summary.size[1]);
    image_out::write_png(&args.output, &rgba, ow as u32, oh)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_summary(&summary);
    }
    Ok(())
}

fn print_summary(s: &RenderSummary) {
    let [nx, ny, nz] = s.volume_dims;
    println!(
        "fluorender render --demo: {} procedural channels of {nx}×{ny}×{nz} (demo atlas)",
        s.channels
    );
    println!(
        "  GL: {} — {} ({})",
        s.gl_backend.name(),
        s.gl_renderer,
        s.gl_version
    );
    println!(
        "  generated in {:.0} ms: {:.1} MB in cropped boxes instead of {:.1} MB at full size",
        s.generate_ms,
        s.generated_bytes as f64 / 1e6,
        s.full_size_bytes as f64 / 1e6
    );
    println!(
        "  drew {} slices, {:.1} M fragments in {:.0} ms (maximum intensity into RGBA32F, one channel texture at a time, peak {:.1} MB)",
        s.stats.slices,
        s.stats.fragments as f64 / 1e6,
        s.draw_ms,
        s.stats.peak_texture_bytes as f64 / 1e6
    );
    println!("  wrote {} ({}×{})", s.output, s.size[0], s.size[1]);
}
