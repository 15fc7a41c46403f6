//! Rendered output: a screenshot of the view (the renderer is made on first use) and, headless,
//! a whole rotation movie (the desktop records one frame per UI frame instead).

use super::{AppState, CommandOutcome};
use crate::app::{AppCommand, MovieAxis};
use crate::gpu::GpuContext;
use crate::render::image_out;
use crate::render::volume_renderer::VolumeRenderer;
use crate::scene::Camera;
use anyhow::{bail, Context as _};
use std::path::{Path, PathBuf};

/// The camera of frame `i` of a movie of `frames` frames turning `degrees` about `axis` from
/// `start` (frame 0 is `start`; the last frame stops one step short of `degrees`, so a 360°
/// movie loops).
pub fn movie_camera(start: &Camera, axis: MovieAxis, degrees: f64, frames: u32, i: u32) -> Camera {
    let a = degrees * i as f64 / frames.max(1) as f64;
    let mut c = start.clone();
    match axis {
        MovieAxis::Y => c.orbit(a, 0.0),
        MovieAxis::X => c.orbit(0.0, a),
        MovieAxis::Z => c.roll(a),
    }
    c
}

/// The file of frame `i` of a movie in `dir`.
pub fn movie_frame_path(dir: &Path, i: u32) -> PathBuf {
    dir.join(format!("frame_{i:04}.png"))
}

/// Checks a movie's parameters.
pub fn check_movie(frames: u32, degrees: f64) -> anyhow::Result<()> {
    if !(1..=100_000).contains(&frames) {
        bail!("export-movie: {frames} frames is outside 1..=100000");
    }
    if !degrees.is_finite() {
        bail!("export-movie: {degrees}° is not a number");
    }
    Ok(())
}

/// What the output commands draw with: the GL context (headless scripts make one only when a
/// command needs it), the shaders, and the renderer, made on first use and kept.
pub(super) struct Drawing<'a, 'r> {
    pub(super) gpu: Option<&'a GpuContext>,
    pub(super) assets: &'a crate::assets::Assets,
    pub(super) renderer: &'r mut Option<VolumeRenderer>,
}

impl AppState {
    /// The commands of [`crate::app::Area::Output`].
    pub(super) fn apply_output(
        &mut self,
        cmd: &AppCommand,
        d: &mut Drawing,
    ) -> anyhow::Result<CommandOutcome> {
        match cmd {
            AppCommand::Screenshot { path } => self.screenshot(path, d),
            AppCommand::ExportMovie {
                dir,
                frames,
                degrees,
                axis,
            } => self.export_movie(dir, *frames, *degrees, *axis, d),
            _ => Err(super::misrouted(cmd)),
        }
    }

    fn screenshot(&mut self, path: &Path, d: &mut Drawing) -> anyhow::Result<CommandOutcome> {
        let gpu = d.gpu.context("screenshot needs a GL context")?;
        let [w, h] = self.size;
        if d.renderer.as_ref().is_none_or(|r| r.size() != [w, h]) {
            *d.renderer = Some(VolumeRenderer::new(gpu, d.assets, w, h, self.settings)?);
        }
        let r = d.renderer.as_mut().context("no renderer")?;
        let st = r.render(gpu, &self.scene)?;
        let px = r.base().read_rgba_f32();
        image_out::write_png(path, &image_out::base_to_rgba8(&px, w, h), w, h)?;
        Ok(CommandOutcome::text(format!(
            "screenshot {} ({} bricks, {:.0} ms)",
            path.display(),
            st.bricks_drawn,
            st.ms
        )))
    }

    /// Renders every frame of a movie (headless scripts; the desktop renders one per UI
    /// frame) and puts the camera back.
    fn export_movie(
        &mut self,
        dir: &Path,
        frames: u32,
        degrees: f64,
        axis: MovieAxis,
        d: &mut Drawing,
    ) -> anyhow::Result<CommandOutcome> {
        check_movie(frames, degrees)?;
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
        let start = self.scene.camera.clone();
        let mut result = Ok(());
        for i in 0..frames {
            self.scene.camera = movie_camera(&start, axis, degrees, frames, i);
            if let Err(e) = self.screenshot(&movie_frame_path(dir, i), d) {
                result = Err(e);
                break;
            }
        }
        self.scene.camera = start;
        result?;
        Ok(CommandOutcome::text(format!(
            "movie: {frames} frames over {degrees}° about {axis:?} in {}",
            dir.display()
        )))
    }
}
