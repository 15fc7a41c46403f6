//! Rulers placed on the view: each point picked along the view ray through the clicked pixel
//! ([`crate::analysis::pick`]), measured on the channel's voxels as `fluorender measure` does;
//! a project's rulers placed when it opens and written back when it is saved.

use super::super::{AppCommand, AppState, CommandOutcome};
use crate::analysis::pick::{pick_along_ray, RayPick};
use crate::analysis::rulers::{self, ProfileSample, Ruler, RulerKind, RulerMeasurement, RulerSet};
use crate::project::rulers::mode;
use crate::project::ProjectRuler;
use crate::volume::Volume;
use anyhow::{bail, Context as _};
use std::sync::Arc;

/// A ruler placed on the view, measured on the channel it was picked in.
#[derive(Clone, Debug)]
pub struct PlacedRuler {
    /// The channel its points were picked in.
    pub channel: usize,
    /// Name, kind and points (voxel coordinates, centres at integers).
    pub ruler: Ruler,
    /// Length (physical), angle, point intensities.
    pub measurement: RulerMeasurement,
    /// Intensity profile at 1-voxel steps (empty for a locator).
    pub profile: Vec<ProfileSample>,
    /// The channel's voxel spacing when it was placed (world point = voxel point × spacing).
    pub spacing: [f64; 3],
    /// The ruler as a project gave it (its FluoRender fields, branches and time points are
    /// written back as they were); `None` for one placed here.
    pub project: Option<ProjectRuler>,
}

/// A ruler being placed.
#[derive(Clone, Debug, PartialEq)]
pub struct PendingRuler {
    /// The channel of its points.
    pub channel: usize,
    /// What it will be.
    pub kind: RulerKind,
    /// Points so far (voxel coordinates).
    pub points: Vec<[f64; 3]>,
}

/// The rulers of the view.
#[derive(Clone, Debug, Default)]
pub struct RulerState {
    /// Finished rulers.
    pub list: Vec<PlacedRuler>,
    /// The one being placed.
    pub pending: Option<PendingRuler>,
    /// Rulers of the opened project that could not be placed (no channel, no points): written
    /// back on save as they were.
    pub kept: Vec<ProjectRuler>,
    /// The channel whose voxels the last pick read (index, name, volume).
    cache: Option<(usize, String, Arc<Volume>)>,
    made: usize,
}

impl RulerState {
    /// Forgets the rulers and the cached voxels (a new scene).
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}

/// Points a ruler of `kind` needs; `None` = any number ≥ 2, ended by [`AppCommand::FinishRuler`].
pub fn points_needed(kind: RulerKind) -> Option<usize> {
    match kind {
        RulerKind::Line => Some(2),
        RulerKind::Protractor => Some(3),
        RulerKind::Locator => Some(1),
        RulerKind::Polyline => None,
    }
}

/// The voxels of channel `c`, read once per channel and kept for the next pick.
fn channel_volume(s: &mut AppState, c: usize) -> Arc<Volume> {
    let ch = &s.scene.channels[c];
    if let Some((cc, name, v)) = &s.rulers.cache {
        if *cc == c && *name == ch.name {
            return v.clone();
        }
    }
    let v = Arc::new(ch.to_volume());
    s.rulers.cache = Some((c, ch.name.clone(), v.clone()));
    v
}

fn finish_ruler(s: &mut AppState) -> anyhow::Result<CommandOutcome> {
    let p = s
        .rulers
        .pending
        .take()
        .context("no ruler is being placed")?;
    if p.points.len() < points_needed(p.kind).unwrap_or(2) {
        bail!(
            "a {:?} ruler needs {} points; it has {} (dropped)",
            p.kind,
            points_needed(p.kind).unwrap_or(2),
            p.points.len()
        );
    }
    if p.channel >= s.scene.channels.len() {
        bail!("the ruler's channel {} is gone", p.channel);
    }
    let vol = channel_volume(s, p.channel);
    s.rulers.made += 1;
    let ruler = Ruler {
        name: format!("ruler{}", s.rulers.made),
        kind: p.kind,
        points: p.points,
    };
    let placed = place(p.channel, &vol, ruler, None);
    let (ruler, measurement) = (&placed.ruler, &placed.measurement);
    let text = format!(
        "{} ({:?}): length {:.4}{}",
        ruler.name,
        ruler.kind,
        measurement.length,
        measurement
            .angle_deg
            .map(|a| format!(", angle {a:.2}°"))
            .unwrap_or_default()
    );
    s.rulers.list.push(placed);
    Ok(CommandOutcome::text(text))
}

/// A ruler on channel `c` (voxels `vol`), measured.
fn place(c: usize, vol: &Volume, ruler: Ruler, project: Option<ProjectRuler>) -> PlacedRuler {
    let measurement = rulers::measure(vol, &ruler, ruler.points.clone());
    let profile = if ruler.points.len() >= 2 {
        rulers::profile(vol, &ruler.points)
    } else {
        Vec::new()
    };
    PlacedRuler {
        channel: c,
        ruler,
        measurement,
        profile,
        spacing: vol.spacing,
        project,
    }
}

/// The ruler kind that shows a FluoRender ruler of `mode` with `n` points (probes are lines,
/// ellipses polylines through their 4 points; a count that does not fit the mode picks by count).
fn kind_of(mode: i64, n: usize) -> Option<RulerKind> {
    let k = match mode {
        mode::LINE | mode::PROBE if n == 2 => RulerKind::Line,
        mode::LOCATOR if n == 1 => RulerKind::Locator,
        mode::PROTRACTOR if n == 3 => RulerKind::Protractor,
        _ => match n {
            0 => return None,
            1 => RulerKind::Locator,
            2 if mode != mode::POLYLINE => RulerKind::Line,
            _ => RulerKind::Polyline,
        },
    };
    Some(k)
}

/// FluoRender's `RulerMode` id for a ruler placed here.
fn mode_of(kind: RulerKind) -> i64 {
    match kind {
        RulerKind::Line => mode::LINE,
        RulerKind::Polyline => mode::POLYLINE,
        RulerKind::Locator => mode::LOCATOR,
        RulerKind::Protractor => mode::PROTRACTOR,
    }
}

fn nonzero(s: f64) -> f64 {
    if s > 0.0 && s.is_finite() {
        s
    } else {
        1.0
    }
}

/// Places the rulers of an opened project on channel 0 (FluoRender's rulers belong to the
/// view; their world points are voxel points × the channel's spacing). Rulers without points,
/// or a scene without channels, keep them for the next save. Returns how many were placed.
pub(in crate::app) fn place_project_rulers(s: &mut AppState, list: Vec<ProjectRuler>) -> usize {
    let mut n = 0;
    for pr in list {
        let pts = pr.points();
        let kind = kind_of(pr.mode, pts.len());
        let (Some(kind), false) = (kind, s.scene.channels.is_empty()) else {
            s.rulers.kept.push(pr);
            continue;
        };
        let vol = channel_volume(s, 0);
        let sp = vol.spacing;
        let points = pts
            .iter()
            .map(|p| [0, 1, 2].map(|a| p[a] / nonzero(sp[a])))
            .collect();
        s.rulers.made += 1;
        let ruler = Ruler {
            name: if pr.name.is_empty() {
                format!("ruler{}", s.rulers.made)
            } else {
                pr.name.clone()
            },
            kind,
            points,
        };
        let placed = place(0, &vol, ruler, Some(pr));
        s.rulers.list.push(placed);
        n += 1;
    }
    n
}

/// The rulers to save in a project: those placed (world points = voxel points × spacing),
/// then those kept from the opened project.
pub fn project_rulers(s: &AppState) -> Vec<ProjectRuler> {
    s.rulers
        .list
        .iter()
        .map(|r| match &r.project {
            Some(p) => p.clone(),
            None => {
                let pts: Vec<[f64; 3]> = r
                    .ruler
                    .points
                    .iter()
                    .map(|p| [0, 1, 2].map(|a| p[a] * r.spacing[a]))
                    .collect();
                ProjectRuler::new(r.ruler.name.clone(), mode_of(r.ruler.kind), &pts)
            }
        })
        .chain(s.rulers.kept.iter().cloned())
        .collect()
}

/// The rulers as text: tab-separated, or comma-separated for `.csv`.
pub fn rulers_table(list: &[PlacedRuler], delimiter: char) -> String {
    let d = delimiter.to_string();
    let mut out = [
        "name",
        "kind",
        "channel",
        "length",
        "unit",
        "angle_deg",
        "points",
    ]
    .join(&d);
    out.push('\n');
    for r in list {
        let m = &r.measurement;
        let cells = [
            r.ruler.name.clone(),
            format!("{:?}", r.ruler.kind).to_lowercase(),
            r.channel.to_string(),
            m.length.to_string(),
            m.unit.clone(),
            m.angle_deg
                .map(|v| (v + 0.0).to_string())
                .unwrap_or_default(),
            m.points_text(),
        ];
        out.push_str(&cells.join(&d));
        out.push('\n');
    }
    out
}

/// The ruler commands: add a point, finish, delete, export.
pub(super) fn apply(s: &mut AppState, cmd: &AppCommand) -> anyhow::Result<CommandOutcome> {
    Ok(match cmd {
        AppCommand::AddRulerPoint { x, y, kind, pick } => {
            let c = s.channel(None)?;
            if let Some(p) = &s.rulers.pending {
                if p.kind != *kind || p.channel != c {
                    // Another tool or channel: the unfinished ruler goes.
                    s.rulers.pending = None;
                }
            }
            let vol = channel_volume(s, c);
            let ch = &s.scene.channels[c];
            let [w, h] = s.size;
            let m = s.scene.camera.pixel_from_voxel(
                vol.dims,
                ch.source.spacing(),
                ch.settings.scaling,
                w,
                h,
            );
            let threshold = ch.settings.lo_thresh.max(0.0);
            let Some(v) = pick_along_ray(&vol, m, *x, *y, *pick, threshold) else {
                bail!(
                    "no voxel of channel {c} along the view ray at pixel ({x:.0}, {y:.0}){}",
                    if *pick == RayPick::FirstAbove {
                        format!(" above {threshold}")
                    } else {
                        String::new()
                    }
                );
            };
            let point = v.map(f64::from);
            let p = s.rulers.pending.get_or_insert(PendingRuler {
                channel: c,
                kind: *kind,
                points: Vec::new(),
            });
            p.points.push(point);
            let n = p.points.len();
            if points_needed(*kind) == Some(n) {
                finish_ruler(s)?
            } else {
                CommandOutcome::text(format!(
                    "ruler point {n} at voxel ({}, {}, {})",
                    v[0], v[1], v[2]
                ))
            }
        }
        AppCommand::FinishRuler => finish_ruler(s)?,
        AppCommand::DeleteRuler { index } => {
            if *index >= s.rulers.list.len() {
                bail!(
                    "there is no ruler {index} (there are {})",
                    s.rulers.list.len()
                );
            }
            let r = s.rulers.list.remove(*index);
            CommandOutcome::text(format!("deleted {}", r.ruler.name))
        }
        AppCommand::ExportRulers { path } => {
            let ext = path
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .unwrap_or_default();
            let text = if ext == "json" {
                // The rulers file `fluorender measure --rulers` reads.
                let set = RulerSet {
                    units: rulers::PointUnits::Voxel,
                    rulers: s.rulers.list.iter().map(|r| r.ruler.clone()).collect(),
                };
                serde_json::to_string_pretty(&set)?
            } else {
                rulers_table(&s.rulers.list, if ext == "csv" { ',' } else { '\t' })
            };
            std::fs::write(path, text)
                .with_context(|| format!("cannot write {}", path.display()))?;
            CommandOutcome::text(format!(
                "wrote {} rulers to {}",
                s.rulers.list.len(),
                path.display()
            ))
        }
        _ => return Err(crate::app::state::misrouted(cmd)),
    })
}
