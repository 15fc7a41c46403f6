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
    fn text(s: impl Into<String>) -> Self {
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
    selectors: HashMap<usize, Selector>,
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
            selectors: HashMap::new(),
        }
    }

    fn replace_scene(&mut self, scene: Scene) {
        self.scene = scene;
        self.selected = 0;
        self.selectors.clear();
    }

    fn channel(&self, c: Option<usize>) -> anyhow::Result<usize> {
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

    /// Applies one command. Screenshots need `gpu` (and create the renderer on first use).
    pub fn apply(
        &mut self,
        cmd: &AppCommand,
        gpu: Option<&GpuContext>,
        assets: &crate::assets::Assets,
        renderer: &mut Option<VolumeRenderer>,
    ) -> anyhow::Result<CommandOutcome> {
        Ok(match cmd {
            AppCommand::LoadDemo { channels } => {
                if !(1..=1024).contains(channels) {
                    bail!("load-demo: {channels} channels is outside 1..=1024");
                }
                self.replace_scene(Scene::demo(&crate::volume::demo::DemoAtlas::with_channels(
                    *channels,
                )));
                CommandOutcome::text(format!("loaded the demo atlas ({channels} channels)"))
            }
            AppCommand::Load { paths } => {
                self.replace_scene(crate::batch::render_cmd::file_scene(paths, 0)?);
                CommandOutcome::text(format!("loaded {} channel(s)", self.scene.channels.len()))
            }
            AppCommand::OpenProject { path } => {
                let mut p = crate::project::open(path)?;
                let loaded = p.load_scene();
                for m in &loaded.missing {
                    tracing::warn!("{}: {m}", path.display());
                }
                self.replace_scene(loaded.scene);
                CommandOutcome::text(format!(
                    "opened {} ({} channels)",
                    path.display(),
                    self.scene.channels.len()
                ))
            }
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
                let sel = self.selector()?;
                sel.params = BrushParams {
                    threshold: *threshold,
                    ..sel.params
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
                let bg = self.scene.background.map(|v| v as f32);
                image_out::write_png(
                    path,
                    &image_out::premultiplied_to_rgba8(&px, w, h, bg),
                    w,
                    h,
                )?;
                CommandOutcome::text(format!(
                    "screenshot {} ({} bricks, {:.0} ms)",
                    path.display(),
                    st.bricks_drawn,
                    st.ms
                ))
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
            "unknown property {other:?}: gamma, alpha, luminance, lo_thresh, hi_thresh, sample_rate, mode, colormap, shading, shadow, invert, color"
        ),
    }
    Ok(())
}
