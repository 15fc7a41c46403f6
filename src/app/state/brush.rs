//! The brush on the current channel: the tool the panel sets, strokes painted at view pixels,
//! undo and redo, FluoRender's automatic threshold, saving the mask, and extracting (or
//! deleting) the selection into a new channel (a job).

use super::{AppState, CommandOutcome};
use crate::app::jobs::{Apply, JobCtx, Work};
use crate::app::AppCommand;
use crate::segment::paint::{BrushUnits, Stroke, StrokePoint};
use crate::segment::selector::ViewSpec;
use crate::segment::BrushParams;
use anyhow::bail;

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
    /// The commands of [`crate::app::Area::Brush`] applied at once.
    pub(super) fn apply_brush(&mut self, cmd: &AppCommand) -> anyhow::Result<CommandOutcome> {
        Ok(match cmd {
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
            _ => return Err(super::misrouted(cmd)),
        })
    }

    /// The job of [`crate::app::Area::Brush`]: extracting (or deleting) the selection.
    pub(super) fn prepare_brush(&self, cmd: &AppCommand) -> anyhow::Result<Work> {
        let &AppCommand::Extract { delete } = cmd else {
            return Err(super::misrouted(cmd));
        };
        let c = self.channel(None)?;
        let Some(mask) = self.scene.masks.get(&c).map(|m| m.mask.clone()) else {
            bail!(
                "channel {c} has no selection to {}: paint one with the brush first",
                if delete { "delete" } else { "extract" }
            );
        };
        let ch = self.scene.channels[c].clone();
        Ok(Box::new(move |ctx: &JobCtx| {
            let vol = ctx.read_channel(&ch)?;
            ctx.progress(0.5, if delete { "deleting" } else { "extracting" });
            Ok(Box::new(move |s: &mut AppState| {
                s.still_channel(c, &ch.name, "extracting", "added")?;
                let n =
                    crate::segment::extract::add_to_scene(&mut s.scene, c, &vol, &mask, delete)?;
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
        }))
    }
}
