//! Loading and saving: the demo atlas, volume files and projects (all jobs), and which file
//! each channel's voxels came from (what a project save refers to).

use super::{AppState, CommandOutcome};
use crate::app::jobs::{Apply, JobCtx, Work};
use crate::app::AppCommand;
use crate::scene::Scene;
use std::path::PathBuf;
use std::sync::Arc;

/// The project the scene was opened from (or last saved as) and which channel shows each of
/// its volumes.
#[derive(Clone, Debug)]
pub struct OpenedProject {
    /// The project, unknown keys included.
    pub project: crate::project::Project,
    /// For each project volume, its channel (`None`: its data was missing).
    pub channel_of_volume: Vec<Option<usize>>,
}

impl AppState {
    /// The jobs of [`crate::app::Area::Files`].
    pub(super) fn prepare_files(&self, cmd: &AppCommand) -> anyhow::Result<Work> {
        Ok(match cmd {
            &AppCommand::LoadDemo { channels } => {
                if !(1..=1024).contains(&channels) {
                    anyhow::bail!("load-demo: {channels} channels is outside 1..=1024");
                }
                Box::new(move |ctx: &JobCtx| {
                    ctx.progress(
                        0.0,
                        format!("generating the demo atlas ({channels} channels)"),
                    );
                    let scene =
                        Scene::demo(&crate::volume::demo::DemoAtlas::with_channels(channels));
                    ctx.check()?;
                    Ok(Box::new(move |s: &mut AppState| {
                        s.replace_scene(scene);
                        Ok(CommandOutcome::text(format!(
                            "loaded the demo atlas ({channels} channels)"
                        )))
                    }) as Apply)
                }) as Work
            }
            AppCommand::Load { paths } => prepare_load(paths.clone()),
            AppCommand::OpenProject { path } => prepare_open(path.clone()),
            AppCommand::SaveProject { path } => self.prepare_save(path.clone()),
            _ => return Err(super::misrouted(cmd)),
        })
    }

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

    fn prepare_save(&self, path: PathBuf) -> Work {
        let scene = self.scene.clone();
        let data = self.data_files();
        let rulers = crate::app::analysis::project_rulers(self);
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
}

/// Reads each file's headers (channels in file order; each file's channels coloured among
/// themselves, as FluoRender colours a file's channels when it is opened).
fn prepare_load(paths: Vec<PathBuf>) -> Work {
    Box::new(move |ctx: &JobCtx| {
        let mut channels = Vec::new();
        let mut files = Vec::new();
        for (i, p) in paths.iter().enumerate() {
            ctx.check()?;
            ctx.progress(
                i as f64 / paths.len().max(1) as f64,
                format!("reading {}", p.display()),
            );
            let one = Scene::from_files(std::slice::from_ref(p), 0)?;
            for (k, c) in one.channels.iter().enumerate() {
                files.push((
                    c.source.clone(),
                    crate::project::DataFile {
                        path: std::path::absolute(p).unwrap_or_else(|_| p.clone()),
                        channel: k,
                        time: 0,
                    },
                ));
            }
            channels.extend(one.channels);
        }
        ctx.check()?;
        let scene = Scene::new(channels);
        Ok(Box::new(move |s: &mut AppState| {
            s.replace_scene(scene);
            s.data_files = files;
            Ok(CommandOutcome::text(format!(
                "loaded {} channel(s)",
                s.scene.channels.len()
            )))
        }) as Apply)
    })
}

fn prepare_open(path: PathBuf) -> Work {
    Box::new(move |ctx: &JobCtx| {
        ctx.progress(0.0, format!("opening {}", path.display()));
        let mut p = crate::project::open(&path)?;
        ctx.check()?;
        let loaded = p.load_scene();
        ctx.check()?;
        Ok(Box::new(move |s: &mut AppState| {
            for m in &loaded.missing {
                tracing::warn!("{}: {m}", path.display());
            }
            let missing = loaded.missing.len();
            s.replace_scene(loaded.scene);
            let rulers = std::mem::take(&mut p.view.rulers);
            let placed = crate::app::analysis::place_project_rulers(s, rulers);
            s.remember_project(p, loaded.channel_of_volume);
            Ok(CommandOutcome::text(format!(
                "opened {} ({} channels{}{})",
                path.display(),
                s.scene.channels.len(),
                if placed > 0 {
                    format!(", {placed} ruler(s)")
                } else {
                    String::new()
                },
                if missing > 0 {
                    format!(", {missing} volume(s) not found: see the log")
                } else {
                    String::new()
                }
            )))
        }) as Apply)
    })
}
