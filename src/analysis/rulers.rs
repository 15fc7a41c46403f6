//! Rulers and intensity profiles (FluoRender's `Distance/Ruler` and `RulerHandler::Profile`,
//! reference §5.3).
//!
//! * Length = Σ segment lengths in physical units (voxel offsets × spacing).
//! * Angle: a line is the elevation from the XZ plane, `atan2(−v.y, √(v.x² + v.z²))` in
//!   degrees with negative values moved up by 180 so it lies in [0, 180]; a protractor
//!   (3 points) is the angle at the middle point, `acos(dot(p0−p1, p2−p1) / |…||…|)`.
//!   Both are computed on physical vectors. Polylines and locators have no angle.
//! * Profile: along the ruler in voxel space with a 1-voxel step (plus the end point),
//!   trilinear samples with voxel centres at integer coordinates and clamp-to-edge; `dist` is
//!   the physical arc length to the sample, the intensity is in the channel's own units.
//!
//! The rulers file is JSON (see README "Rulers file"):
//!
//! ```json
//! { "units": "voxel",
//!   "rulers": [ { "name": "r1", "kind": "line", "points": [[10, 20, 3], [40, 25, 9]] },
//!               { "name": "a", "kind": "protractor", "points": [[0,0,0], [5,0,0], [5,5,0]] } ] }
//! ```

use super::AnalysisError;
use crate::volume::Volume;
use std::path::Path;

/// What a ruler is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RulerKind {
    /// Two points.
    Line,
    /// Two or more points.
    Polyline,
    /// Three points; measures the angle at the middle one.
    Protractor,
    /// One point.
    Locator,
}

/// Units of the points in a rulers file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PointUnits {
    /// Voxel coordinates (voxel centres at integers); the default.
    #[default]
    Voxel,
    /// Physical coordinates (voxel coordinates × spacing).
    Physical,
}

/// One ruler as given.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ruler {
    /// Name (copied to the outputs).
    #[serde(default)]
    pub name: String,
    /// Kind.
    pub kind: RulerKind,
    /// Points (x, y, z).
    pub points: Vec<[f64; 3]>,
}

/// A rulers file.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RulerSet {
    /// Units of every point.
    #[serde(default)]
    pub units: PointUnits,
    /// The rulers.
    pub rulers: Vec<Ruler>,
}

impl RulerSet {
    /// Parses and validates a rulers file's text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, AnalysisError> {
        let set: RulerSet = serde_json::from_str(text).map_err(|e| AnalysisError::Rulers {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        for (i, r) in set.rulers.iter().enumerate() {
            let n = r.points.len();
            let ok = match r.kind {
                RulerKind::Line => n == 2,
                RulerKind::Polyline => n >= 2,
                RulerKind::Protractor => n == 3,
                RulerKind::Locator => n == 1,
            };
            if !ok {
                return Err(AnalysisError::Rulers {
                    path: path.to_path_buf(),
                    message: format!(
                        "ruler {i} ({:?}) is a {:?} with {n} points (line 2, polyline ≥ 2, protractor 3, locator 1)",
                        r.name, r.kind
                    ),
                });
            }
            if r.points.iter().flatten().any(|v| !v.is_finite()) {
                return Err(AnalysisError::Rulers {
                    path: path.to_path_buf(),
                    message: format!("ruler {i} ({:?}) has a non-finite coordinate", r.name),
                });
            }
        }
        Ok(set)
    }

    /// Reads a rulers file.
    pub fn read(path: &Path) -> Result<Self, AnalysisError> {
        let text = std::fs::read_to_string(path).map_err(|e| AnalysisError::io(path, e))?;
        Self::parse(&text, path)
    }

    /// The points of ruler `r` in voxel coordinates for `spacing`.
    pub fn voxel_points(&self, r: &Ruler, spacing: [f64; 3]) -> Vec<[f64; 3]> {
        match self.units {
            PointUnits::Voxel => r.points.clone(),
            PointUnits::Physical => r
                .points
                .iter()
                .map(|p| [0, 1, 2].map(|a| p[a] / nonzero(spacing[a])))
                .collect(),
        }
    }
}

fn nonzero(s: f64) -> f64 {
    if s > 0.0 {
        s
    } else {
        1.0
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn physical(v: [f64; 3], s: [f64; 3]) -> [f64; 3] {
    [v[0] * s[0], v[1] * s[1], v[2] * s[2]]
}

/// What one ruler measures.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RulerMeasurement {
    /// Ruler name.
    pub name: String,
    /// Kind.
    pub kind: RulerKind,
    /// Points in voxel coordinates.
    pub points_voxel: Vec<[f64; 3]>,
    /// Points in physical coordinates.
    pub points_physical: Vec<[f64; 3]>,
    /// Length in physical units (0 for a locator).
    pub length: f64,
    /// Angle in degrees (line: elevation from XZ, protractor: angle at the middle point).
    pub angle_deg: Option<f64>,
    /// Physical unit of `length` (the channel's `unit`).
    pub unit: String,
    /// Trilinear intensity at each point (channel units).
    pub point_intensity: Vec<f64>,
}

impl RulerMeasurement {
    /// The voxel points as `x y z; x y z; …` (the rulers tables' points column).
    pub fn points_text(&self) -> String {
        self.points_voxel
            .iter()
            .map(|p| format!("{} {} {}", p[0], p[1], p[2]))
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// Length in physical units of the polyline through `points` (voxel coordinates).
pub fn length(points: &[[f64; 3]], spacing: [f64; 3]) -> f64 {
    points
        .windows(2)
        .map(|w| norm(physical(sub(w[1], w[0]), spacing)))
        .sum()
}

/// FluoRender's line angle: elevation of `v` (physical) from the XZ plane in [0, 180].
pub fn elevation_deg(v: [f64; 3]) -> f64 {
    let a = (-v[1])
        .atan2((v[0] * v[0] + v[2] * v[2]).sqrt())
        .to_degrees();
    if a < 0.0 {
        a + 180.0
    } else {
        a
    }
}

/// The protractor angle at `p1` in degrees (physical vectors).
pub fn protractor_deg(p0: [f64; 3], p1: [f64; 3], p2: [f64; 3]) -> f64 {
    let (a, b) = (sub(p0, p1), sub(p2, p1));
    let (na, nb) = (norm(a), norm(b));
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    let c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb);
    c.clamp(-1.0, 1.0).acos().to_degrees()
}

/// Trilinear sample of `vol` at voxel coordinates `p` (centres at integers, clamp to edge),
/// in the channel's units (normalized × `max_value`).
pub fn sample_trilinear(vol: &Volume, p: [f64; 3]) -> f64 {
    let d = vol.dims;
    if vol.voxel_count() == 0 || vol.voxels.len() != vol.voxel_count() {
        return 0.0;
    }
    let mut i0 = [0usize; 3];
    let mut i1 = [0usize; 3];
    let mut f = [0.0f64; 3];
    for a in 0..3 {
        let hi = d[a].saturating_sub(1) as f64;
        let c = p[a].clamp(0.0, hi);
        let fl = c.floor();
        i0[a] = fl as usize;
        i1[a] = (fl as usize + 1).min(d[a].saturating_sub(1) as usize);
        f[a] = c - fl;
    }
    let at = |x: usize, y: usize, z: usize| vol.normalized(vol.index(x as u32, y as u32, z as u32));
    let mut v = 0.0;
    for (dz, wz) in [(i0[2], 1.0 - f[2]), (i1[2], f[2])] {
        for (dy, wy) in [(i0[1], 1.0 - f[1]), (i1[1], f[1])] {
            for (dx, wx) in [(i0[0], 1.0 - f[0]), (i1[0], f[0])] {
                let w = wx * wy * wz;
                if w != 0.0 {
                    v += w * at(dx, dy, dz);
                }
            }
        }
    }
    v * vol.max_value
}

/// Measures ruler `r` (points in voxel coordinates) on `vol`.
pub fn measure(vol: &Volume, r: &Ruler, points_voxel: Vec<[f64; 3]>) -> RulerMeasurement {
    let s = vol.spacing;
    let phys: Vec<[f64; 3]> = points_voxel.iter().map(|&p| physical(p, s)).collect();
    let angle_deg = match r.kind {
        RulerKind::Line => Some(elevation_deg(sub(phys[1], phys[0]))),
        RulerKind::Protractor => Some(protractor_deg(phys[0], phys[1], phys[2])),
        RulerKind::Polyline | RulerKind::Locator => None,
    };
    RulerMeasurement {
        name: r.name.clone(),
        kind: r.kind,
        length: length(&points_voxel, s),
        angle_deg,
        unit: vol.unit.clone(),
        point_intensity: points_voxel
            .iter()
            .map(|&p| sample_trilinear(vol, p))
            .collect(),
        points_voxel,
        points_physical: phys,
    }
}

/// One sample of a profile.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ProfileSample {
    /// Sample number along the ruler.
    pub index: usize,
    /// Physical arc length from the first point.
    pub dist: f64,
    /// Position in voxel coordinates.
    pub pos: [f64; 3],
    /// Trilinear intensity in the channel's units.
    pub intensity: f64,
}

/// The intensity profile along the polyline through `points` (voxel coordinates): samples at
/// every whole voxel of arc length (measured in voxel space) and at the end point.
pub fn profile(vol: &Volume, points: &[[f64; 3]]) -> Vec<ProfileSample> {
    let s = vol.spacing;
    let mut out = Vec::new();
    if points.is_empty() {
        return out;
    }
    if points.len() == 1 {
        out.push(ProfileSample {
            index: 0,
            dist: 0.0,
            pos: points[0],
            intensity: sample_trilinear(vol, points[0]),
        });
        return out;
    }
    let seg_len: Vec<f64> = points.windows(2).map(|w| norm(sub(w[1], w[0]))).collect();
    let total: f64 = seg_len.iter().sum();
    let steps = total.floor() as usize;
    let mut arcs: Vec<f64> = (0..=steps).map(|k| k as f64).collect();
    if total - steps as f64 > 1e-9 {
        arcs.push(total);
    }
    let (mut seg, mut seg_start, mut phys_before) = (0usize, 0.0f64, 0.0f64);
    for (index, &t) in arcs.iter().enumerate() {
        while seg + 1 < seg_len.len() && t > seg_start + seg_len[seg] {
            phys_before += norm(physical(sub(points[seg + 1], points[seg]), s));
            seg_start += seg_len[seg];
            seg += 1;
        }
        let (a, b) = (points[seg], points[seg + 1]);
        let u = if seg_len[seg] > 0.0 {
            ((t - seg_start) / seg_len[seg]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let pos = [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * u);
        let dist = phys_before + norm(physical(sub(pos, a), s));
        out.push(ProfileSample {
            index,
            dist,
            pos,
            intensity: sample_trilinear(vol, pos),
        });
    }
    out
}

/// Writes profiles as CSV: `ruler,index,dist,x,y,z,intensity`.
pub fn write_profile_csv(
    path: &Path,
    profiles: &[(String, Vec<ProfileSample>)],
) -> Result<(), AnalysisError> {
    let mut text = String::from("ruler,index,dist,x,y,z,intensity\n");
    for (name, samples) in profiles {
        let name = csv_field(name);
        for p in samples {
            text.push_str(&format!(
                "{name},{},{},{},{},{},{}\n",
                p.index, p.dist, p.pos[0], p.pos[1], p.pos[2], p.intensity
            ));
        }
    }
    std::fs::write(path, text).map_err(|e| AnalysisError::io(path, e))
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Draws the profiles (intensity against physical distance, one line per ruler) as an SVG
/// chart at `path`.
pub fn write_profile_svg(
    path: &Path,
    title: &str,
    unit: &str,
    profiles: &[(String, Vec<ProfileSample>)],
) -> Result<(), AnalysisError> {
    use crate::chart::{Axis, Figure, Layer, Mark, Panel, Scale};
    let max_d = profiles
        .iter()
        .flat_map(|(_, s)| s.iter().map(|p| p.dist))
        .fold(0.0f64, f64::max)
        .max(1e-9);
    let max_i = profiles
        .iter()
        .flat_map(|(_, s)| s.iter().map(|p| p.intensity))
        .fold(0.0f64, f64::max)
        .max(1e-9);
    let x_desc = if unit.is_empty() {
        "distance".to_string()
    } else {
        format!("distance ({unit})")
    };
    let layers = profiles
        .iter()
        .enumerate()
        .map(|(k, (name, samples))| {
            Layer::new(
                name.clone(),
                samples.iter().map(|p| (p.dist, p.intensity)).collect(),
                Mark::Line(2),
                crate::chart::palette99(k),
            )
        })
        .collect();
    let panel = Panel::new(
        title,
        Axis::new(x_desc, Scale::Linear).range(0.0, max_d * 1.02),
        Axis::new("intensity", Scale::Linear).range(0.0, max_i * 1.05),
        layers,
    );
    crate::chart::write_svg(path, &Figure::single((800, 480), panel)).map_err(|message| {
        AnalysisError::Chart {
            path: path.to_path_buf(),
            message,
        }
    })
}
