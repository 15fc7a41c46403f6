//! The stroke script of `fluorender segment --strokes FILE.json` (documented in README):
//!
//! ```json
//! { "strokes": [
//!     { "mode": "select", "r1": 10, "r2": 30, "points": [[120, 96, 1.0], [140, 100]],
//!       "iterations": 10, "threshold": 0.2 },
//!     { "mode": "erase", "r2": 8, "points": [[130, 98]] },
//!     { "op": "undo" }
//! ] }
//! ```
//! A bare list of entries is accepted too. Points are pixels of a view of `--size` (origin
//! top-left, y down; the camera of `render` with the same view flags), with optional pressure.

use super::paint::{BrushUnits, Stroke, StrokePoint};
use super::threshold::AutoThreshold;
use super::{BrushParams, SegmentError, SelectMode};
use serde::Deserialize;

/// A threshold: a number (normalized intensity) or `"auto"` / `"auto-head"` / `"auto-paper"`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum ThresholdSpec {
    /// A fixed value (value / max_value).
    Value(f64),
    /// A rule name.
    Rule(String),
}

/// One entry as written.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEntry {
    /// `stroke` (default), `undo` or `redo`.
    pub op: Option<String>,
    /// Brush mode (default `select`).
    pub mode: Option<SelectMode>,
    /// Seed radius.
    pub r1: Option<f64>,
    /// Grow radius.
    pub r2: Option<f64>,
    /// `screen` (default) or `data`.
    pub units: Option<BrushUnits>,
    /// `[x, y]` or `[x, y, pressure]`.
    #[serde(default)]
    pub points: Vec<Vec<f64>>,
    /// Grow rate (default per mode: 10, erase 1, diffuse 30, solid 0, grow 3).
    pub iterations: Option<u32>,
    /// Threshold (default: the previous stroke's, initially 0).
    pub threshold: Option<ThresholdSpec>,
    /// Explicit ini_thresh.
    pub ini_thresh: Option<f64>,
    /// Explicit scl_falloff.
    pub scl_falloff: Option<f64>,
    /// Edge detect on/off.
    pub edge_detect: Option<bool>,
    /// gm_falloff for edge detect.
    pub gm_falloff: Option<f64>,
    /// Grow disc on/off.
    pub use_size2: Option<bool>,
    /// Occlusion test on/off.
    pub hidden_removal: Option<bool>,
    /// Stamp spacing.
    pub spacing: Option<f64>,
    /// Use the points' pressure.
    pub use_pressure: Option<bool>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawScript {
    Object { strokes: Vec<RawEntry> },
    List(Vec<RawEntry>),
}

/// One resolved step of a script.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// Apply a stroke with these parameters; `auto` = pick the threshold by this rule first.
    Stroke {
        /// The stroke.
        stroke: Stroke,
        /// Parameters (threshold already set unless `auto`).
        params: BrushParams,
        /// Automatic threshold rule, if asked for.
        auto: Option<AutoThreshold>,
    },
    /// Undo one operation.
    Undo,
    /// Redo one operation.
    Redo,
}

/// Parses a script. Parameters carry over from one stroke to the next, as in the GUI.
pub fn parse(path: &str, text: &str) -> Result<Vec<Step>, SegmentError> {
    let bad = |message: String| SegmentError::Script {
        path: path.to_string(),
        message,
    };
    let raw: RawScript = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    let entries = match raw {
        RawScript::Object { strokes } => strokes,
        RawScript::List(l) => l,
    };
    let mut params = BrushParams::default();
    let mut steps = Vec::with_capacity(entries.len());
    for (n, e) in entries.into_iter().enumerate() {
        match e.op.as_deref().unwrap_or("stroke") {
            "undo" => {
                steps.push(Step::Undo);
                continue;
            }
            "redo" => {
                steps.push(Step::Redo);
                continue;
            }
            "stroke" => {}
            other => {
                return Err(bad(format!(
                    "entry {n}: op {other:?} is not stroke, undo or redo"
                )))
            }
        }
        let mode = e.mode.unwrap_or(SelectMode::Select);
        let (d1, d2) = mode.default_radii();
        let mut points = Vec::with_capacity(e.points.len());
        for p in &e.points {
            match p.as_slice() {
                [x, y] => points.push(StrokePoint {
                    x: *x,
                    y: *y,
                    pressure: 1.0,
                }),
                [x, y, pr] => points.push(StrokePoint {
                    x: *x,
                    y: *y,
                    pressure: *pr,
                }),
                _ => {
                    return Err(bad(format!(
                        "entry {n}: a point is [x, y] or [x, y, pressure]"
                    )))
                }
            }
        }
        let mut auto = None;
        match &e.threshold {
            None => {}
            Some(ThresholdSpec::Value(v)) => params.threshold = *v,
            Some(ThresholdSpec::Rule(r)) => {
                auto = Some(match r.as_str() {
                    "auto" | "auto-head" => AutoThreshold::Head,
                    "auto-paper" => AutoThreshold::Paper,
                    _ => {
                        return Err(bad(format!(
                            "entry {n}: threshold {r:?} is not a number, \"auto\", \"auto-head\" or \"auto-paper\""
                        )))
                    }
                })
            }
        }
        if let Some(v) = e.ini_thresh {
            params.ini_thresh = v;
        }
        if let Some(v) = e.scl_falloff {
            params.scl_falloff = v;
        }
        if let Some(v) = e.edge_detect {
            params.edge_detect = v;
        }
        if let Some(v) = e.gm_falloff {
            params.gm_falloff = v;
        }
        if let Some(v) = e.use_size2 {
            params.use_size2 = v;
        }
        if let Some(v) = e.hidden_removal {
            params.hidden_removal = v;
        }
        if let Some(v) = e.spacing {
            params.spacing = v;
        }
        if let Some(v) = e.use_pressure {
            params.use_pressure = v;
        }
        steps.push(Step::Stroke {
            stroke: Stroke {
                mode,
                r1: e.r1.unwrap_or(d1),
                r2: e.r2.unwrap_or(d2),
                units: e.units.unwrap_or_default(),
                points,
                iterations: e.iterations.unwrap_or(mode.default_iterations()),
            },
            params,
            auto,
        });
    }
    Ok(steps)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn parses_both_shapes_and_carries_parameters() {
        let s = parse(
            "t.json",
            r#"{"strokes":[{"mode":"select","r1":3,"r2":9,"points":[[1,2],[3,4,0.5]],"threshold":0.25},
                {"mode":"erase","points":[[5,5]]},{"op":"undo"}]}"#,
        )
        .unwrap();
        assert_eq!(s.len(), 3);
        match &s[1] {
            Step::Stroke { stroke, params, .. } => {
                assert_eq!(stroke.mode, SelectMode::Erase);
                assert_eq!(stroke.iterations, 1);
                assert_eq!(params.threshold, 0.25);
            }
            _ => panic!(),
        }
        assert_eq!(s[2], Step::Undo);
        let l = parse("t.json", r#"[{"mode":"clear"}]"#).unwrap();
        assert_eq!(l.len(), 1);
        assert!(parse("t.json", r#"[{"mode":"paint"}]"#).is_err());
        assert!(parse("t.json", r#"[{"points":[[1]]}]"#).is_err());
        assert!(parse("t.json", r#"[{"threshold":"otsu"}]"#).is_err());
    }
}
