//! The application state and how each command changes it.

use super::AppCommand;
use crate::gpu::GpuContext;
use crate::render::image_out;
use crate::render::volume_renderer::{RendererSettings, VolumeRenderer};
use crate::scene::{ChannelMask, Scene};
use crate::segment::paint::{BrushUnits, Stroke, StrokePoint};
use crate::segment::selector::ViewSpec;
use crate::segment::{BrushParams, Selector};
use crate::volume::VoxelBox;
use anyhow::{bail, Context as _};
use std::collections::HashMap;
use std::sync::Arc;

mod tools;
pub use tools::{check_movie, movie_camera, movie_frame_path, KernelReport, OpenedProject};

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

/// The brush tool as the brush panel sets it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct BrushTool {
    /// Mode of the next stroke.
    pub mode: crate::segment::SelectMode,
    /// Seed radius, pixels (FluoRender `brush_size1`, default 10).
    pub r1: f64,
    /// Grow radius, pixels (`brush_size2`, default 30).
    pub r2: f64,
    /// Diffusion iterations (`brush_iter`, default 10; FluoRender's "weak/normal/strong" are
    /// 10/30/60).
    pub iterations: u32,
    /// Parameters (threshold, edge detect, occlusion test…).
    pub params: BrushParams,
}

impl Default for BrushTool {
    fn default() -> Self {
        Self {
            mode: crate::segment::SelectMode::Select,
            r1: 10.0,
            r2: 30.0,
            iterations: 10,
            params: BrushParams::default(),
        }
    }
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
    /// for a command that is applied at once. The returned work reads only what it captured;
    /// the state changes when its result is applied.
    pub fn prepare(&self, cmd: &AppCommand) -> Option<anyhow::Result<super::jobs::Work>> {
        use super::jobs::{Apply, JobCtx, Work};
        Some(Ok(match cmd {
            &AppCommand::LoadDemo { channels } => {
                if !(1..=1024).contains(&channels) {
                    return Some(Err(anyhow::anyhow!(
                        "load-demo: {channels} channels is outside 1..=1024"
                    )));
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
            AppCommand::Load { paths } => {
                let paths = paths.clone();
                Box::new(move |ctx: &JobCtx| {
                    let mut channels = Vec::new();
                    let mut files = Vec::new();
                    for (i, p) in paths.iter().enumerate() {
                        ctx.check()?;
                        ctx.progress(
                            i as f64 / paths.len().max(1) as f64,
                            format!("reading {}", p.display()),
                        );
                        let one = crate::batch::render_cmd::file_scene(std::slice::from_ref(p), 0)?;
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
            AppCommand::OpenProject { path } => {
                let path = path.clone();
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
                        let placed = super::analysis::place_project_rulers(s, rulers);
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
            &AppCommand::Extract { delete } => {
                let c = match self.channel(None) {
                    Ok(c) => c,
                    Err(e) => return Some(Err(e)),
                };
                let Some(mask) = self.scene.masks.get(&c).map(|m| m.mask.clone()) else {
                    return Some(Err(anyhow::anyhow!(
                        "channel {c} has no selection to {}: paint one with the brush first",
                        if delete { "delete" } else { "extract" }
                    )));
                };
                let ch = self.scene.channels[c].clone();
                Box::new(move |ctx: &JobCtx| {
                    let vol = ctx.read_channel(&ch)?;
                    ctx.progress(0.5, if delete { "deleting" } else { "extracting" });
                    Ok(Box::new(move |s: &mut AppState| {
                        s.still_channel(c, &ch.name, "extracting", "added")?;
                        let n = crate::segment::extract::add_to_scene(
                            &mut s.scene,
                            c,
                            &vol,
                            &mask,
                            delete,
                        )?;
                        s.modified = true;
                        Ok(CommandOutcome::text(format!(
                            "{} channel {c} into channel {n} ({})",
                            if delete {
                                "deleted the selection of"
                            } else {
                                "extracted"
                            },
                            s.scene.channels[n].name
                        )))
                    }) as Apply)
                })
            }
            AppCommand::Components { .. } | AppCommand::ChannelStats => {
                match super::analysis::prepare(self, cmd) {
                    Ok(w) => w,
                    Err(e) => return Some(Err(e)),
                }
            }
            _ => return self.prepare_tool(cmd),
        }))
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

    /// Applies one command. Long ones ([`Self::prepare`]) run to their end on this thread;
    /// screenshots need `gpu` (and create the renderer on first use).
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
        let outcome = self.apply_now(cmd, gpu, assets, renderer)?;
        if !cmd.keeps_project() {
            self.modified = true;
        }
        Ok(outcome)
    }

    /// Applies a command that [`Self::prepare`] does not take.
    fn apply_now(
        &mut self,
        cmd: &AppCommand,
        gpu: Option<&GpuContext>,
        assets: &crate::assets::Assets,
        renderer: &mut Option<VolumeRenderer>,
    ) -> anyhow::Result<CommandOutcome> {
        Ok(match cmd {
            AppCommand::SelectChannel { index } => {
                self.selected = self.channel(Some(*index))?;
                CommandOutcome::text(format!(
                    "current channel {index} ({})",
                    self.scene.channels[*index].name
                ))
            }
            AppCommand::SetVisible { channel, visible } => {
                let c = self.channel(Some(*channel))?;
                self.scene.channels[c].settings.visible = *visible;
                CommandOutcome::text(format!(
                    "channel {c} {}",
                    if *visible { "shown" } else { "hidden" }
                ))
            }
            AppCommand::SetProperty {
                channel,
                property,
                value,
            } => {
                let c = self.channel(*channel)?;
                set_property(&mut self.scene.channels[c].settings, property, value)?;
                CommandOutcome::text(format!("channel {c}: {property} = {value}"))
            }
            AppCommand::Orbit { dx, dy } => {
                self.scene.camera.orbit(*dx, *dy);
                CommandOutcome::text(format!("orbit {dx}°, {dy}°"))
            }
            AppCommand::Pan { dx, dy } => {
                self.scene.camera.pan(*dx, *dy, self.size[1]);
                CommandOutcome::text(format!("pan {dx}, {dy} px"))
            }
            AppCommand::Zoom { factor } => {
                self.scene.camera.zoom(*factor);
                CommandOutcome::text(format!("zoom ×{factor}"))
            }
            AppCommand::Paint {
                mode,
                r1,
                r2,
                points,
                iterations,
                threshold,
                params,
            } => {
                let view = ViewSpec {
                    camera: self.scene.camera.clone(),
                    width: self.size[0],
                    height: self.size[1],
                };
                let stroke = Stroke {
                    mode: *mode,
                    r1: *r1,
                    r2: *r2,
                    units: BrushUnits::Screen,
                    points: points
                        .iter()
                        .filter(|p| p.len() >= 2)
                        .map(|p| StrokePoint {
                            x: p[0],
                            y: p[1],
                            pressure: p.get(2).copied().unwrap_or(1.0),
                        })
                        .collect(),
                    iterations: *iterations,
                };
                let c = self.channel(None)?;
                let settings = self.scene.channels[c].settings.clone();
                let sel = self.selector()?;
                // The brush applies the transfer function the view shows now.
                sel.settings = settings;
                sel.params = match params {
                    Some(p) => *p,
                    None => BrushParams {
                        threshold: *threshold,
                        ..sel.params
                    },
                };
                let r = sel.apply(&view, &stroke)?;
                let n = self.push_mask(r.dirty_box)?;
                CommandOutcome {
                    description: format!("paint {mode:?}: {} voxels selected", n),
                    dirty: Some(r.dirty_box),
                    selected_voxels: Some(n),
                }
            }
            AppCommand::Undo | AppCommand::Redo => {
                let redo = matches!(cmd, AppCommand::Redo);
                let sel = self.selector()?;
                let dirty = if redo { sel.redo() } else { sel.undo() };
                match dirty {
                    Some(d) => {
                        let n = self.push_mask(d)?;
                        CommandOutcome {
                            description: format!(
                                "{}: {n} voxels selected",
                                if redo { "redo" } else { "undo" }
                            ),
                            dirty: Some(d),
                            selected_voxels: Some(n),
                        }
                    }
                    None => CommandOutcome::text(format!(
                        "nothing to {}",
                        if redo { "redo" } else { "undo" }
                    )),
                }
            }
            AppCommand::SaveMask { path } => {
                let c = self.channel(None)?;
                let spacing = self.scene.channels[c].source.spacing();
                let mask = self.selector()?.mask.clone();
                crate::io::write_mask(path, &mask, spacing)?;
                CommandOutcome::text(format!(
                    "saved the mask of channel {c} to {}",
                    path.display()
                ))
            }
            AppCommand::Screenshot { path } => {
                let gpu = gpu.context("screenshot needs a GL context")?;
                let [w, h] = self.size;
                if renderer.as_ref().is_none_or(|r| r.size() != [w, h]) {
                    *renderer = Some(VolumeRenderer::new(gpu, assets, w, h, self.settings)?);
                }
                let r = renderer.as_mut().context("no renderer")?;
                let st = r.render(gpu, &self.scene)?;
                let px = r.base().read_rgba_f32();
                image_out::write_png(path, &image_out::base_to_rgba8(&px, w, h), w, h)?;
                CommandOutcome::text(format!(
                    "screenshot {} ({} bricks, {:.0} ms)",
                    path.display(),
                    st.bricks_drawn,
                    st.ms
                ))
            }
            AppCommand::SetChannelSettings { channel, settings } => {
                let c = self.channel(Some(*channel))?;
                self.scene.channels[c].settings = (**settings).clone();
                CommandOutcome::text(format!("channel {c}: settings changed"))
            }
            AppCommand::SetGroup {
                group,
                mix,
                tone,
                visible,
                name,
            } => {
                let n = self.scene.groups.len();
                let Some(g) = self.scene.groups.get_mut(*group) else {
                    bail!("there is no group {group} (the scene has {n})");
                };
                if let Some(m) = mix {
                    g.mix = *m;
                }
                if let Some(v) = visible {
                    g.visible = *v;
                }
                if let Some(s) = name {
                    g.name = s.clone();
                }
                if let Some(t) = tone {
                    self.scene.set_group_tone(*group, *t);
                }
                CommandOutcome::text(format!("group {group} changed"))
            }
            AppCommand::AddGroup => {
                let n = self.scene.groups.len() + 1;
                self.scene.groups.push(crate::scene::Group {
                    name: format!("Group {n}"),
                    channels: Vec::new(),
                    mix: crate::scene::MixMode::Composite,
                    tone: crate::scene::ToneMap::identity(),
                    visible: true,
                });
                CommandOutcome::text(format!("added group {}", n - 1))
            }
            AppCommand::MoveChannel {
                channel,
                group,
                position,
            } => {
                let c = self.channel(Some(*channel))?;
                if *group >= self.scene.groups.len() {
                    bail!(
                        "there is no group {group} (the scene has {})",
                        self.scene.groups.len()
                    );
                }
                // Where it was, so a move within one group lands where it was dropped.
                let from =
                    self.scene.groups.iter().enumerate().find_map(|(gi, g)| {
                        g.channels.iter().position(|&x| x == c).map(|p| (gi, p))
                    });
                for g in &mut self.scene.groups {
                    g.channels.retain(|&x| x != c);
                }
                let list = &mut self.scene.groups[*group].channels;
                let mut at = *position;
                if let Some((gi, p)) = from {
                    if gi == *group && p < at {
                        at -= 1;
                    }
                }
                let at = at.min(list.len());
                list.insert(at, c);
                CommandOutcome::text(format!("channel {c} moved to group {group}, position {at}"))
            }
            AppCommand::SetView {
                mix,
                background,
                tone,
                fog,
                perspective,
                aov,
            } => {
                let sc = &mut self.scene;
                if let Some(m) = mix {
                    sc.mix = *m;
                }
                if let Some(b) = background {
                    sc.background = b.map(|v| v.clamp(0.0, 1.0));
                }
                if let Some(t) = tone {
                    sc.tone = *t;
                }
                if let Some(f) = fog {
                    sc.fog = *f;
                }
                if let Some(p) = perspective {
                    sc.camera.perspective = *p;
                }
                if let Some(a) = aov {
                    if !(1.0..=120.0).contains(a) {
                        bail!("aov {a}° is outside 1..=120");
                    }
                    sc.camera.aov = *a;
                }
                CommandOutcome::text("view settings changed")
            }
            AppCommand::ResetView => {
                let keep = (self.scene.camera.perspective, self.scene.camera.aov);
                self.scene.camera = match self.scene.channels.first() {
                    Some(c) => crate::scene::Camera::fit(c.source.dims(), c.source.spacing()),
                    None => crate::scene::Camera::fit([1, 1, 1], [1.0; 3]),
                };
                (self.scene.camera.perspective, self.scene.camera.aov) = keep;
                CommandOutcome::text("view reset")
            }
            AppCommand::SetBrush { brush } => {
                if !(brush.r1 > 0.0
                    && brush.r2 > 0.0
                    && brush.r1.is_finite()
                    && brush.r2.is_finite())
                {
                    bail!("brush radii {} and {} must be positive", brush.r1, brush.r2);
                }
                self.brush = *brush;
                CommandOutcome::text(format!(
                    "brush {:?}, radii {:.0}/{:.0} px",
                    brush.mode, brush.r1, brush.r2
                ))
            }
            AppCommand::AutoThreshold => {
                let t = self.selector()?.head_threshold()?;
                self.brush.params.threshold = t;
                CommandOutcome::text(format!("auto threshold {t:.4}"))
            }
            AppCommand::ExportMovie {
                dir,
                frames,
                degrees,
                axis,
            } => self.export_movie(dir, *frames, *degrees, *axis, gpu, assets, renderer)?,
            AppCommand::ClearComponents
            | AppCommand::ExportComponents { .. }
            | AppCommand::AddRulerPoint { .. }
            | AppCommand::FinishRuler
            | AppCommand::DeleteRuler { .. }
            | AppCommand::ExportRulers { .. } => super::analysis::apply(self, cmd)?,
            AppCommand::WindowScreenshot { .. }
            | AppCommand::ShowPanel { .. }
            | AppCommand::ResizeWindow { .. }
            | AppCommand::MinimizeWindow { .. }
            | AppCommand::Quit
            | AppCommand::Drag { .. }
            | AppCommand::Key { .. } => {
                bail!(
                    "{} needs the desktop window (`fluorender --script FILE`)",
                    super::desktop::command_name(cmd)
                )
            }
            AppCommand::LoadDemo { .. }
            | AppCommand::Load { .. }
            | AppCommand::OpenProject { .. }
            | AppCommand::Extract { .. }
            | AppCommand::RunKernel { .. }
            | AppCommand::RunFilter { .. }
            | AppCommand::SaveProject { .. }
            | AppCommand::Components { .. }
            | AppCommand::ChannelStats => {
                bail!("{cmd:?} runs as a job (AppState::prepare); this is a bug")
            }
        })
    }
}

fn num(property: &str, v: &serde_json::Value) -> anyhow::Result<f64> {
    v.as_f64()
        .filter(|x| x.is_finite())
        .with_context(|| format!("{property}: {v} is not a number"))
}

fn flag(property: &str, v: &serde_json::Value) -> anyhow::Result<bool> {
    v.as_bool()
        .with_context(|| format!("{property}: {v} is not true or false"))
}

/// Sets one render property by name (the properties panel's fields).
pub fn set_property(
    s: &mut crate::scene::ChannelSettings,
    property: &str,
    v: &serde_json::Value,
) -> anyhow::Result<()> {
    match property {
        "gamma" => s.gamma3d = num(property, v)?.max(1e-6),
        "alpha" => s.alpha = num(property, v)?.clamp(0.0, 1.0),
        "luminance" => s.luminance = num(property, v)?.max(0.0),
        "lo_thresh" => s.lo_thresh = num(property, v)?,
        "hi_thresh" => s.hi_thresh = num(property, v)?,
        "sample_rate" => s.sample_rate = num(property, v)?.max(1e-3),
        "shading" => s.shading = flag(property, v)?,
        "shadow" => s.shadow = flag(property, v)?,
        "invert" => s.invert = flag(property, v)?,
        "mode" => {
            s.render_mode = match v.as_str() {
                Some("dvr") => crate::scene::RenderMode::Dvr,
                Some("mip") => crate::scene::RenderMode::Mip,
                _ => bail!("mode: {v} is not \"dvr\" or \"mip\""),
            }
        }
        "colormap" => {
            let id = num(property, v)? as u32;
            if id > 8 {
                bail!("colormap: {id} is outside 0..=8");
            }
            s.main_mode = crate::scene::ColorMode::Colormap;
            s.colormap = id;
        }
        "colormap_proj" => {
            let id = num(property, v)? as u32;
            if id > 11 {
                bail!("colormap_proj: {id} is outside 0..=11 (§2.6: 1 intensity … 10 change since t-1, 11 speed)");
            }
            s.colormap_proj = id;
        }
        "color" => {
            let c: Vec<f64> = v
                .as_array()
                .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default();
            if c.len() != 3 {
                bail!("color: {v} is not [r, g, b]");
            }
            s.color = [c[0], c[1], c[2]];
        }
        other => bail!(
            "unknown property {other:?}: gamma, alpha, luminance, lo_thresh, hi_thresh, sample_rate, mode, colormap, colormap_proj, shading, shadow, invert, color"
        ),
    }
    Ok(())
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
