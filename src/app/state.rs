//! The application state and how each command changes it.
//!
//! [`AppState::apply`] and [`AppState::prepare`] only route: [`AppCommand::info`] names the
//! area of a command, and one file per area handles it (`files`, `channel`, `layers`, `view`,
//! `brush`, `output`, `tools`; analysis in [`super::analysis`]). Commands of the desktop
//! window fail here with a message saying so.

use super::{AppCommand, Area};
use crate::gpu::GpuContext;
use crate::render::volume_renderer::{RendererSettings, VolumeRenderer};
use crate::scene::{ChannelMask, Scene};
use crate::segment::Selector;
use crate::volume::VoxelBox;
use anyhow::{bail, Context as _};
use std::collections::HashMap;
use std::sync::Arc;

mod brush;
mod channel;
mod files;
mod layers;
mod output;
mod tools;
mod view;

pub use brush::BrushTool;
pub use files::OpenedProject;
pub use output::{check_movie, movie_camera, movie_frame_path};
pub use tools::KernelReport;

/// What one command did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CommandOutcome {
    /// One line for the log.
    pub description: String,
    /// Voxels changed in the current channel's mask (brush commands).
    pub dirty: Option<VoxelBox>,
    /// Voxels selected in the current channel's mask afterwards (brush commands).
    pub selected_voxels: Option<usize>,
}

impl CommandOutcome {
    /// An outcome that is only a log line.
    pub fn text(s: impl Into<String>) -> Self {
        Self {
            description: s.into(),
            dirty: None,
            selected_voxels: None,
        }
    }
}

/// Scene, current channel, brush selectors, view size.
pub struct AppState {
    /// What is shown.
    pub scene: Scene,
    /// The current channel.
    pub selected: usize,
    /// View size in pixels.
    pub size: [u32; 2],
    /// Renderer settings for screenshots.
    pub settings: RendererSettings,
    /// The brush panel's tool: mode, radii, iterations and parameters.
    pub brush: BrushTool,
    /// Something changed since the last load or save (closing asks first).
    pub modified: bool,
    /// Shaders and kernels (filters run the built-ins from here).
    pub assets: crate::assets::Assets,
    /// OpenCL device selector for filters (`--cl-device`).
    pub cl_device: Option<String>,
    /// The last kernel or filter run: what it made, or its build errors at their lines.
    pub kernel_report: Option<KernelReport>,
    /// The project the scene was opened from or last saved as (a save keeps its unknown keys).
    pub project: Option<OpenedProject>,
    /// The last components result (the analysis panel's table; its labels are in the view).
    pub analysis: Option<super::analysis::AnalysisResult>,
    /// The last channel statistics.
    pub channel_stats: Option<super::analysis::ChannelStatistics>,
    /// Rulers placed on the view.
    pub rulers: super::analysis::RulerState,
    pub(super) analysis_serial: u64,
    selectors: HashMap<usize, Selector>,
    /// The files channel sources were read from (by source), for project saves.
    data_files: Vec<(Arc<dyn crate::scene::VoxelSource>, crate::project::DataFile)>,
}

impl AppState {
    /// A state over `scene` with a `size` view.
    pub fn new(scene: Scene, size: [u32; 2]) -> Self {
        Self {
            scene,
            selected: 0,
            size,
            settings: RendererSettings {
                brick_size: 64,
                ..RendererSettings::default()
            },
            brush: BrushTool::default(),
            modified: false,
            assets: crate::assets::Assets::embedded(),
            cl_device: None,
            kernel_report: None,
            project: None,
            analysis: None,
            channel_stats: None,
            rulers: Default::default(),
            analysis_serial: 0,
            selectors: HashMap::new(),
            data_files: Vec::new(),
        }
    }

    /// Voxels selected in channel `c`'s mask (0 without one).
    pub fn selected_voxels(&self, c: usize) -> usize {
        self.scene
            .masks
            .get(&c)
            .map(|m| m.mask.selected())
            .unwrap_or(0)
    }

    /// Replaces the scene (after a load): selection, brush selectors and undo history go.
    pub fn replace_scene(&mut self, scene: Scene) {
        self.scene = scene;
        self.selected = 0;
        self.selectors.clear();
        self.modified = false;
        self.project = None;
        self.data_files.clear();
        self.analysis = None;
        self.channel_stats = None;
        self.rulers.clear();
    }

    /// The part of a long command (load, extract) that may run off the UI thread, or `None`
    /// for a command that is applied at once ([`AppCommand::is_job`]). The returned work
    /// reads only what it captured; the state changes when its result is applied.
    pub fn prepare(&self, cmd: &AppCommand) -> Option<anyhow::Result<super::jobs::Work>> {
        if !cmd.is_job() {
            return None;
        }
        Some(match cmd.info().area {
            Area::Files => self.prepare_files(cmd),
            Area::Brush => self.prepare_brush(cmd),
            Area::Tools => self.prepare_tool(cmd),
            Area::Analysis => super::analysis::prepare(self, cmd),
            _ => Err(misrouted(cmd)),
        })
    }

    /// Applies one command. Long ones ([`Self::prepare`]) run to their end on this thread;
    /// the others go to the file of their area. Screenshots need `gpu` (and create the
    /// renderer on first use).
    pub fn apply(
        &mut self,
        cmd: &AppCommand,
        gpu: Option<&GpuContext>,
        assets: &crate::assets::Assets,
        renderer: &mut Option<VolumeRenderer>,
    ) -> anyhow::Result<CommandOutcome> {
        if let Some(work) = self.prepare(cmd) {
            let apply = work?(&super::jobs::JobCtx::default())?;
            return apply(self);
        }
        let mut drawing = output::Drawing {
            gpu,
            assets,
            renderer,
        };
        let outcome = match cmd.info().area {
            Area::Channel => self.apply_channel(cmd),
            Area::Layers => self.apply_layers(cmd),
            Area::View => self.apply_view(cmd),
            Area::Brush => self.apply_brush(cmd),
            Area::Output => self.apply_output(cmd, &mut drawing),
            Area::Analysis => super::analysis::apply(self, cmd),
            Area::Window => bail!(
                "{} needs the desktop window (`fluorender --script FILE`)",
                cmd.name()
            ),
            Area::Files | Area::Tools => Err(misrouted(cmd)),
        }?;
        if !cmd.keeps_project() {
            self.modified = true;
        }
        Ok(outcome)
    }

    /// Fails unless channel `c` is still the channel `name` that a job started from: the
    /// scene may have been replaced or changed while the job ran (`while`), and then its
    /// result is not `nothing_was` (added, shown).
    pub(super) fn still_channel(
        &self,
        c: usize,
        name: &str,
        while_: &str,
        nothing_was: &str,
    ) -> anyhow::Result<()> {
        if self.scene.channels.get(c).map(|x| x.name.as_str()) != Some(name) {
            bail!("the scene changed while {while_}; nothing was {nothing_was}");
        }
        Ok(())
    }

    pub(super) fn channel(&self, c: Option<usize>) -> anyhow::Result<usize> {
        let c = c.unwrap_or(self.selected);
        if c >= self.scene.channels.len() {
            bail!(
                "there is no channel {c} (the scene has {})",
                self.scene.channels.len()
            );
        }
        Ok(c)
    }

    fn selector(&mut self) -> anyhow::Result<&mut Selector> {
        let c = self.channel(None)?;
        if !self.selectors.contains_key(&c) {
            let sel = Selector::for_channel(&self.scene.channels[c]);
            self.selectors.insert(c, sel);
        }
        self.selectors.get_mut(&c).context("selector vanished")
    }

    /// Shows the current channel's mask after a brush operation that changed `dirty`.
    fn push_mask(&mut self, dirty: VoxelBox) -> anyhow::Result<usize> {
        let c = self.channel(None)?;
        let mask = self.selector()?.mask.clone();
        let n = mask.selected();
        match self.scene.masks.get_mut(&c) {
            Some(m) => m.update(Arc::new(mask), dirty),
            None => {
                self.scene.masks.insert(c, ChannelMask::new(mask));
            }
        }
        Ok(n)
    }
}

/// The error of a handler given a command of another area (or a job applied at once): a bug
/// in the routing of [`AppCommand::info`].
pub(super) fn misrouted(cmd: &AppCommand) -> anyhow::Error {
    let info = cmd.info();
    if info.job {
        anyhow::anyhow!("{cmd:?} runs as a job (AppState::prepare); this is a bug")
    } else {
        anyhow::anyhow!("{cmd:?} is not a {:?} command; this is a bug", info.area)
    }
}
#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::app::AppCommand;

    fn state(n: usize) -> AppState {
        AppState::new(
            Scene::demo(&crate::volume::demo::DemoAtlas::with_channels(n)),
            [32, 32],
        )
    }

    fn apply(s: &mut AppState, cmd: AppCommand) -> anyhow::Result<CommandOutcome> {
        s.apply(&cmd, None, &crate::assets::Assets::embedded(), &mut None)
    }

    #[test]
    fn moving_a_channel_reorders_within_and_across_groups() {
        let mut s = state(4);
        assert_eq!(s.scene.groups[0].channels, vec![0, 1, 2, 3]);
        // Dropped on the place of channel 3 (position 3): lands before it.
        apply(
            &mut s,
            AppCommand::MoveChannel {
                channel: 0,
                group: 0,
                position: 3,
            },
        )
        .unwrap();
        assert_eq!(s.scene.groups[0].channels, vec![1, 2, 0, 3]);
        apply(
            &mut s,
            AppCommand::MoveChannel {
                channel: 3,
                group: 0,
                position: 0,
            },
        )
        .unwrap();
        assert_eq!(s.scene.groups[0].channels, vec![3, 1, 2, 0]);
        apply(&mut s, AppCommand::AddGroup).unwrap();
        apply(
            &mut s,
            AppCommand::MoveChannel {
                channel: 2,
                group: 1,
                position: 99,
            },
        )
        .unwrap();
        assert_eq!(s.scene.groups[0].channels, vec![3, 1, 0]);
        assert_eq!(s.scene.groups[1].channels, vec![2]);
        assert!(s.modified);
        assert!(apply(
            &mut s,
            AppCommand::MoveChannel {
                channel: 9,
                group: 0,
                position: 0
            }
        )
        .is_err());
        assert!(apply(
            &mut s,
            AppCommand::MoveChannel {
                channel: 1,
                group: 5,
                position: 0
            }
        )
        .is_err());
        // Every channel is still in exactly one group.
        let mut all: Vec<usize> = s
            .scene
            .groups
            .iter()
            .flat_map(|g| g.channels.clone())
            .collect();
        all.sort();
        assert_eq!(all, vec![0, 1, 2, 3]);
    }

    fn one_channel(name: &str) -> crate::scene::SceneChannel {
        let vol =
            crate::volume::Volume::new(name, [8, 8, 8], crate::volume::Voxels::U8(vec![100; 512]))
                .unwrap();
        crate::scene::SceneChannel {
            name: name.into(),
            source: Arc::new(vol),
            settings: crate::scene::ChannelSettings::with_color([1.0; 3]),
        }
    }

    #[test]
    fn window_commands_are_refused_headless_and_change_nothing() {
        let mut s = state(2);
        for cmd in [
            AppCommand::Quit,
            AppCommand::Key {
                key: "b".into(),
                ctrl: false,
                shift: false,
            },
        ] {
            let e = apply(&mut s, cmd).unwrap_err().to_string();
            assert!(e.contains("needs the desktop window"), "{e}");
        }
        assert!(!s.modified);
    }

    #[test]
    fn a_job_whose_channel_went_meanwhile_changes_nothing() {
        let mut s = AppState::new(Scene::new(vec![one_channel("v")]), [32, 32]);
        let cmd = AppCommand::Components {
            threshold: 0.0,
            connectivity: 26,
            min_size: None,
            max_size: None,
            selection: false,
        };
        assert!(s.prepare(&AppCommand::Undo).is_none(), "not a job");
        let work = s.prepare(&cmd).unwrap().unwrap();
        let done = work(&crate::app::jobs::JobCtx::default()).unwrap();
        s.replace_scene(Scene::new(vec![one_channel("w")]));
        let e = done(&mut s).unwrap_err().to_string();
        assert!(e.contains("the scene changed while labelling"), "{e}");
        assert!(s.analysis.is_none() && s.scene.labels.is_empty());
    }

    #[test]
    fn properties_take_the_models_ranges() {
        let mut s = state(1);
        let set = |s: &mut AppState, property: &str, value: serde_json::Value| {
            apply(
                s,
                AppCommand::SetProperty {
                    channel: None,
                    property: property.into(),
                    value,
                },
            )
        };
        let e = set(&mut s, "gamma", 0.0.into()).unwrap_err().to_string();
        assert_eq!(e, "gamma: 0 must be positive");
        assert!(set(&mut s, "sample_rate", (-1.0).into()).is_err());
        set(&mut s, "alpha", 2.0.into()).unwrap();
        assert_eq!(s.scene.channels[0].settings.alpha, 1.0);
        let e = set(&mut s, "colormap", 9.into()).unwrap_err().to_string();
        assert_eq!(e, "colormap: 9 is outside 0..=8");
        // The panel's whole settings go through the same check.
        let mut bad = s.scene.channels[0].settings.clone();
        bad.gamma3d = -1.0;
        assert!(apply(
            &mut s,
            AppCommand::SetChannelSettings {
                channel: 0,
                settings: Box::new(bad)
            }
        )
        .is_err());
        assert!(s.scene.channels[0].settings.gamma3d > 0.0);
    }

    #[test]
    fn a_failed_load_keeps_the_scene() {
        let mut s = state(3);
        let before = s.scene.channels.len();
        let e = apply(
            &mut s,
            AppCommand::Load {
                paths: vec!["/no/such/file.tif".into()],
            },
        );
        assert!(e.is_err());
        assert_eq!(s.scene.channels.len(), before);
        assert!(!s.modified);
    }

    #[test]
    fn view_and_group_settings_apply() {
        let mut s = state(2);
        let t = crate::scene::ToneMap {
            gamma: [2.0; 3],
            ..crate::scene::ToneMap::identity()
        };
        apply(
            &mut s,
            AppCommand::SetGroup {
                group: 0,
                mix: Some(crate::scene::MixMode::Depth),
                tone: Some(t),
                visible: None,
                name: None,
            },
        )
        .unwrap();
        assert_eq!(s.scene.groups[0].mix, crate::scene::MixMode::Depth);
        assert!(
            s.scene.channels.iter().all(|c| c.settings.tone == t),
            "the group's tone is set on its channels"
        );
        apply(
            &mut s,
            AppCommand::SetView {
                mix: None,
                background: Some([2.0, 0.5, -1.0]),
                tone: None,
                fog: None,
                perspective: Some(true),
                aov: Some(30.0),
            },
        )
        .unwrap();
        assert_eq!(s.scene.background, [1.0, 0.5, 0.0]);
        assert!(s.scene.camera.perspective);
        assert!(apply(
            &mut s,
            AppCommand::SetView {
                mix: None,
                background: None,
                tone: None,
                fog: None,
                perspective: None,
                aov: Some(500.0)
            },
        )
        .is_err());
    }

    #[test]
    fn ruler_edits_are_unsaved_changes_but_need_no_redraw() {
        use crate::analysis::rulers::RulerKind;
        let vol =
            crate::volume::Volume::new("v", [8, 8, 8], crate::volume::Voxels::U8(vec![100; 512]))
                .unwrap();
        let ch = crate::scene::SceneChannel {
            name: "v".into(),
            source: Arc::new(vol),
            settings: crate::scene::ChannelSettings::with_color([1.0; 3]),
        };
        let mut s = AppState::new(Scene::new(vec![ch]), [32, 32]);
        let add = AppCommand::AddRulerPoint {
            x: 16.0,
            y: 16.0,
            kind: RulerKind::Locator,
            pick: Default::default(),
        };
        assert!(add.keeps_scene() && !add.keeps_project());
        assert!(AppCommand::FinishRuler.keeps_scene());
        assert!(!AppCommand::FinishRuler.keeps_project());
        assert!(AppCommand::ExportRulers {
            path: "r.tsv".into()
        }
        .keeps_project());
        assert!(!s.modified);
        apply(&mut s, add).unwrap();
        assert_eq!(s.rulers.list.len(), 1);
        assert!(s.modified);
        s.modified = false;
        apply(&mut s, AppCommand::DeleteRuler { index: 0 }).unwrap();
        assert!(s.modified);
    }
}
