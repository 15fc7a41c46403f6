//! The tool commands of the state: kernels and built-in filters (off the UI thread), project
//! saves, and rotation movies.

use super::{AppState, CommandOutcome};
use crate::app::jobs::{Apply, JobCtx, Work};
use crate::app::{AppCommand, MovieAxis};
use crate::compute::filter::user::{build_messages, BuildMessage};
use crate::compute::filter::{
    filter_volume, resolve_backend, BuiltinFilter, FilterError, FilterKernel, FilterOptions,
};
use crate::compute::Backend;
use crate::gpu::GpuContext;
use crate::render::volume_renderer::VolumeRenderer;
use crate::scene::{Camera, SceneChannel};
use anyhow::bail;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What the last kernel or filter run did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct KernelReport {
    /// The kernel file name or `builtin NAME`.
    pub name: String,
    /// It ran and made (or replaced) a channel.
    pub ok: bool,
    /// One line: what was made, or why it failed.
    pub summary: String,
    /// Compiler messages at lines of the kernel source (build failures; warnings too).
    pub messages: Vec<BuildMessage>,
    /// The source the messages' lines refer to (user kernels; empty for built-ins).
    #[serde(skip)]
    pub source: String,
}

/// The project the scene was opened from (or last saved as) and which channel shows each of
/// its volumes.
#[derive(Clone, Debug)]
pub struct OpenedProject {
    /// The project, unknown keys included.
    pub project: crate::project::Project,
    /// For each project volume, its channel (`None`: its data was missing).
    pub channel_of_volume: Vec<Option<usize>>,
}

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

impl AppState {
    /// Remembers the project the scene was just loaded from.
    pub(super) fn remember_project(
        &mut self,
        project: crate::project::Project,
        channel_of_volume: Vec<Option<usize>>,
    ) {
        self.data_files.clear();
        for (v, c) in project.volumes.iter().zip(&channel_of_volume) {
            if let (Some(c), Some(path)) = (c, &v.resolved) {
                if let Some(ch) = self.scene.channels.get(*c) {
                    self.data_files.push((
                        ch.source.clone(),
                        crate::project::DataFile {
                            path: path.clone(),
                            channel: v.cur_chan,
                            time: v.cur_time,
                        },
                    ));
                }
            }
        }
        self.project = Some(OpenedProject {
            project,
            channel_of_volume,
        });
    }

    /// The file each channel's voxels were read from, if any (filtered, extracted and demo
    /// channels have none).
    pub fn data_files(&self) -> Vec<Option<crate::project::DataFile>> {
        self.scene
            .channels
            .iter()
            .map(|ch| {
                self.data_files
                    .iter()
                    .find(|(src, _)| Arc::ptr_eq(src, &ch.source))
                    .map(|(_, d)| d.clone())
            })
            .collect()
    }

    /// The job part of the tool commands, `None` for other commands.
    pub(super) fn prepare_tool(&self, cmd: &AppCommand) -> Option<anyhow::Result<Work>> {
        match cmd {
            AppCommand::RunKernel {
                source,
                name,
                channel,
            } => Some(self.prepare_filter(
                FilterKernel::User {
                    file: name.clone(),
                    source: source.clone(),
                },
                *channel,
            )),
            AppCommand::RunFilter { builtin, channel } => {
                Some(match BuiltinFilter::from_name(builtin) {
                    Some(b) => self.prepare_filter(FilterKernel::Builtin(b), *channel),
                    None => Err(anyhow::anyhow!(
                        "run-filter: unknown built-in {builtin:?}; one of {}",
                        BuiltinFilter::ALL.map(|b| b.name()).join(", ")
                    )),
                })
            }
            AppCommand::SaveProject { path } => Some(Ok(self.prepare_save(path.clone()))),
            _ => None,
        }
    }

    fn prepare_filter(&self, kernel: FilterKernel, channel: Option<usize>) -> anyhow::Result<Work> {
        let c = self.channel(channel)?;
        let ch: SceneChannel = self.scene.channels[c].clone();
        let assets = self.assets.clone();
        let device = self.cl_device.clone();
        let opts = FilterOptions::default();
        // A user kernel needs OpenCL; a built-in only when its measured default is OpenCL.
        let wants_cl = resolve_backend(&kernel, &opts, true)? == Backend::Opencl;
        let source = match &kernel {
            FilterKernel::User { source, .. } => source.clone(),
            FilterKernel::Builtin(_) => String::new(),
        };
        Ok(Box::new(move |ctx: &JobCtx| {
            let label = kernel.label();
            let vol = ctx.read_channel(&ch)?;
            ctx.progress(0.2, "opening the OpenCL device");
            // OpenCL contexts and queues are made on this (the job's) thread.
            let cl = if wants_cl {
                match crate::compute::open(device.as_deref(), &assets) {
                    Ok(cl) => cl,
                    Err(e) => return Ok(failed(label, source, Vec::new(), e.into())),
                }
            } else {
                None
            };
            ctx.check()?;
            ctx.progress(0.3, format!("running {label} on {}", ch.name));
            let run = filter_volume(cl.as_ref(), &assets, &vol, &kernel, &opts);
            ctx.check()?;
            let source_name = ch.name.clone();
            Ok(match run {
                Ok(out) => Box::new(move |s: &mut AppState| {
                    s.still_channel(c, &source_name, &format!("{label} ran"), "added")?;
                    let n = add_result(s, c, out.volume);
                    let summary = format!(
                        "{label} on channel {c} ({source_name}) -> channel {n} ({}), {} in {:.0} ms",
                        s.scene.channels[n].name,
                        match out.backend {
                            Backend::Opencl => "OpenCL",
                            Backend::Rust => "Rust",
                        },
                        out.elapsed_ms
                    );
                    s.kernel_report = Some(KernelReport {
                        name: label,
                        ok: true,
                        summary: summary.clone(),
                        messages: Vec::new(),
                        source,
                    });
                    Ok(CommandOutcome::text(summary))
                }) as Apply,
                Err(e) => {
                    let messages = match &e {
                        FilterError::Build { log, file, .. } => build_messages(log, file),
                        _ => Vec::new(),
                    };
                    let err = anyhow::Error::new(e);
                    let summary = match messages.iter().find(|m| m.is_error()) {
                        Some(m) => format!(
                            "{label} did not build: line {}: {}{}",
                            m.line,
                            m.text,
                            match messages.iter().filter(|m| m.is_error()).count() {
                                1 => String::new(),
                                n => format!(" (and {} more)", n - 1),
                            }
                        ),
                        None => format!("{err:#}"),
                    };
                    failed_with(label, source, messages, err, summary)
                }
            })
        }))
    }

    fn prepare_save(&self, path: PathBuf) -> Work {
        let scene = self.scene.clone();
        let data = self.data_files();
        let rulers = super::super::analysis::project_rulers(self);
        let base = self.project.clone();
        Box::new(move |ctx: &JobCtx| {
            ctx.progress(0.0, format!("saving {}", path.display()));
            let saved = crate::project::save_scene(
                &scene,
                &data,
                &rulers,
                base.as_ref()
                    .map(|b| (&b.project, b.channel_of_volume.as_slice())),
                &path,
                &|f, m| ctx.progress(f, m),
            )?;
            Ok(Box::new(move |s: &mut AppState| {
                let n = saved.written.len();
                for (c, d) in &saved.written {
                    if let Some(ch) = s.scene.channels.get(*c) {
                        if Arc::ptr_eq(&ch.source, &scene.channels[*c].source) {
                            s.data_files.push((ch.source.clone(), d.clone()));
                        }
                    }
                }
                s.project = Some(OpenedProject {
                    project: saved.project,
                    channel_of_volume: saved.channel_of_volume,
                });
                s.modified = false;
                Ok(CommandOutcome::text(format!(
                    "saved the project {} ({} channels{})",
                    path.display(),
                    scene.channels.len(),
                    if n > 0 {
                        format!(", {n} written as NRRD")
                    } else {
                        String::new()
                    }
                )))
            }) as Apply)
        })
    }

    /// Renders every frame of a movie (headless scripts; the desktop renders one per UI
    /// frame) and puts the camera back.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn export_movie(
        &mut self,
        dir: &Path,
        frames: u32,
        degrees: f64,
        axis: MovieAxis,
        gpu: Option<&GpuContext>,
        assets: &crate::assets::Assets,
        renderer: &mut Option<VolumeRenderer>,
    ) -> anyhow::Result<CommandOutcome> {
        check_movie(frames, degrees)?;
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
        let start = self.scene.camera.clone();
        let mut result = Ok(());
        for i in 0..frames {
            self.scene.camera = movie_camera(&start, axis, degrees, frames, i);
            let shot = AppCommand::Screenshot {
                path: movie_frame_path(dir, i),
            };
            if let Err(e) = self.apply_now(&shot, gpu, assets, renderer) {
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

/// A failed run: the report reaches the state, the scene stays as it was.
fn failed(label: String, source: String, messages: Vec<BuildMessage>, err: anyhow::Error) -> Apply {
    let summary = format!("{err:#}");
    failed_with(label, source, messages, err, summary)
}

fn failed_with(
    label: String,
    source: String,
    messages: Vec<BuildMessage>,
    err: anyhow::Error,
    summary: String,
) -> Apply {
    Box::new(move |s: &mut AppState| {
        s.kernel_report = Some(KernelReport {
            name: label,
            ok: false,
            summary,
            messages,
            source,
        });
        Err(err)
    })
}

/// Adds a filter's result to the scene as FluoRender does: a `_CL` channel next to the source
/// (its groups, its settings), the source hidden; a result with the source's name replaces
/// the source's voxels. Returns the result's channel, which becomes the current one.
fn add_result(s: &mut AppState, c: usize, vol: crate::volume::Volume) -> usize {
    let in_place = vol.name == s.scene.channels[c].name;
    let n = if in_place {
        s.scene.channels[c].source = Arc::new(vol);
        // The brush's selector read the old voxels.
        s.selectors.remove(&c);
        c
    } else {
        let settings = s.scene.channels[c].settings.clone();
        s.scene.channels.push(SceneChannel {
            name: vol.name.clone(),
            source: Arc::new(vol),
            settings,
        });
        let n = s.scene.channels.len() - 1;
        for g in &mut s.scene.groups {
            if g.channels.contains(&c) {
                g.channels.push(n);
            }
        }
        s.scene.channels[c].settings.visible = false;
        n
    };
    s.selected = n;
    s.modified = true;
    n
}
