//! Movies in the window: `export-movie` records one capture-quality frame per UI frame (the
//! scene's camera turned for it, then put back), so the window stays responsive and Cancel in
//! the status bar stops it; headless, [`crate::app::AppState`] renders every frame at once.

use super::Core;
use crate::app::{AppCommand, MovieAxis};
use crate::gpu::GpuContext;
use std::path::PathBuf;

/// A movie being recorded: one capture-quality frame per UI frame.
pub(super) struct MovieRecorder {
    dir: PathBuf,
    frames: u32,
    degrees: f64,
    axis: MovieAxis,
    next: u32,
    start: crate::scene::Camera,
}

impl Core<'_> {
    /// Starts recording a movie (refused while a job or another movie runs).
    pub(super) fn start_movie(&mut self, dir: PathBuf, frames: u32, degrees: f64, axis: MovieAxis) {
        if self.movie.is_some() || self.job.is_some() {
            self.ui_state
                .log("busy: wait for the running job or movie, or cancel it first");
            return;
        }
        let checked = crate::app::check_movie(frames, degrees).and_then(|()| {
            std::fs::create_dir_all(&dir)
                .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))
        });
        if let Err(e) = checked {
            self.fail("export-movie", e);
            return;
        }
        self.ui_state.log(format!(
            "started: movie of {frames} frames into {}",
            dir.display()
        ));
        self.movie = Some(MovieRecorder {
            dir,
            frames,
            degrees,
            axis,
            next: 0,
            start: self.state.scene.camera.clone(),
        });
    }

    /// Renders the movie's next frame at capture quality (the scene's camera turned for it),
    /// writes it, and puts the camera back after the last frame or on Cancel.
    pub(super) fn movie_step(&mut self, gpu: &GpuContext) {
        let Some(m) = self.movie.as_mut() else { return };
        let cancel = std::mem::take(&mut self.ui_state.cancel_job);
        let mut end: Option<anyhow::Result<String>> = None;
        if cancel {
            end = Some(Ok(format!(
                "movie cancelled after {} of {} frames",
                m.next, m.frames
            )));
        } else {
            let i = m.next;
            let path = crate::app::movie_frame_path(&m.dir, i);
            self.state.scene.camera =
                crate::app::movie_camera(&m.start, m.axis, m.degrees, m.frames, i);
            let shot = AppCommand::Screenshot { path };
            let r = match self.gfx.as_mut() {
                Some(g) => {
                    if let Some(v) = g.volume.as_mut() {
                        // Full quality even if the view is being dragged meanwhile.
                        v.settings.interactive = false;
                    }
                    self.state
                        .apply(&shot, Some(gpu), self.assets, &mut g.volume)
                        .map(|_| ())
                }
                None => Err(anyhow::anyhow!("no GL objects")),
            };
            m.next += 1;
            match r {
                Err(e) => end = Some(Err(e)),
                Ok(()) if m.next >= m.frames => {
                    end = Some(Ok(format!(
                        "movie: {} frames over {}° about {:?} in {}",
                        m.frames,
                        m.degrees,
                        m.axis,
                        m.dir.display()
                    )))
                }
                Ok(()) => {}
            }
            self.ui_state.job = Some((
                "export-movie".into(),
                m.next as f32 / m.frames as f32,
                format!("frame {} of {}", m.next, m.frames),
            ));
        }
        if let Some(end) = end {
            if let Some(m) = self.movie.take() {
                self.state.scene.camera = m.start;
            }
            self.ui_state.job = None;
            match end {
                Ok(line) => self.ui_state.log(line),
                Err(e) => self.fail("export-movie", e),
            }
        }
        // The view shows the frame's camera now, and the start camera again at the end.
        self.scene_changed();
    }
}
