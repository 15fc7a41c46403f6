//! Accuracy against speed of the brush, on synthetic volumes with ground truth, and the speed
//! benchmark of one stroke. [`run`] returns JSON (for `fluorender bench --suite brush`) and
//! writes an SVG chart.
//!
//! Scenes: two spheres one behind the other along the view axis (the stroke over the front one
//! must not select the back one), and a bent tube (a stroke along it). Accuracy = Dice of
//! `mask > 0` against the front object's voxels, over iterations × threshold.

use super::paint::{BrushUnits, Stroke, StrokePoint};
use super::{BrushParams, SegmentError, SelectMode, Selector, ViewSpec};
use crate::compute::ComputeContext;
use crate::scene::{Camera, ChannelSettings};
use crate::volume::{Mask, Volume, Voxels};
use glam::DVec4;
use serde_json::{json, Value};
use std::path::Path;
use std::sync::Arc;

/// A synthetic scene: volume, ground truth, the object that must stay unselected, a view and
/// a stroke over the target.
pub struct Synthetic {
    /// Name.
    pub name: &'static str,
    /// The channel.
    pub volume: Volume,
    /// Voxels of the target object.
    pub truth: Mask,
    /// Voxels of the object that must not be selected (empty if none).
    pub other: Mask,
    /// The view.
    pub view: ViewSpec,
    /// A stroke over the target.
    pub stroke: Stroke,
}

fn hash_noise(i: usize) -> f64 {
    let mut x = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

/// Builds a 16-bit volume (12-bit range) from a distance field: `d(p) ≤ 0` inside objects.
/// Intensity = 3000·sigmoid(−d/0.8) + background 150 ± 100 noise.
fn volume_from(
    name: &str,
    dims: [u32; 3],
    objects: &dyn Fn([f64; 3]) -> (f64, f64),
) -> (Volume, Mask, Mask) {
    let n = dims.iter().map(|&d| d as usize).product::<usize>();
    let mut v = Vec::with_capacity(n);
    let mut truth = Mask::empty(dims);
    let mut other = Mask::empty(dims);
    let mut i = 0;
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let p = [x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5];
                let (d_target, d_other) = objects(p);
                let d = d_target.min(d_other);
                let s = 1.0 / (1.0 + (d / 0.8).exp());
                let val = 3000.0 * s + 150.0 + 100.0 * (hash_noise(i) - 0.5);
                v.push(val.round().clamp(0.0, 4095.0) as u16);
                if d_target <= 0.0 {
                    truth.data[i] = 255;
                }
                if d_other <= 0.0 {
                    other.data[i] = 255;
                }
                i += 1;
            }
        }
    }
    let vol = Volume {
        name: name.to_string(),
        dims,
        spacing: [1.0; 3],
        unit: String::new(),
        voxels: Voxels::U16(v),
        max_value: 4095.0,
    };
    (vol, truth, other)
}

/// Pixel position of voxel point `p` in `view`.
pub fn pixel_of(view: &ViewSpec, vol: &Volume, p: [f64; 3]) -> [f64; 2] {
    let m = view
        .camera
        .pixel_from_voxel(vol.dims, vol.spacing, [1.0; 3], view.width, view.height);
    let v = m * DVec4::new(p[0], p[1], p[2], 1.0);
    [v.x / v.w, v.y / v.w]
}

fn px_per_voxel(view: &ViewSpec, vol: &Volume) -> f64 {
    view.px_per_world() * vol.spacing[0]
}

/// Two spheres of radius `r` on the view axis, the front one (larger z, nearer the default
/// eye) the target; view `size`² pixels, default camera.
pub fn two_spheres(dims: [u32; 3], r: f64, size: u32) -> Synthetic {
    let c = [dims[0] as f64 / 2.0, dims[1] as f64 / 2.0];
    let zf = dims[2] as f64 * 0.72;
    let zb = dims[2] as f64 * 0.28;
    let f = move |p: [f64; 3]| {
        let d = |z: f64| {
            ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - z).powi(2)).sqrt() - r
        };
        (d(zf), d(zb))
    };
    let (volume, truth, other) = volume_from("two_spheres", dims, &f);
    let view = ViewSpec {
        camera: Camera::fit(dims, volume.spacing),
        width: size,
        height: size,
    };
    let centre = pixel_of(&view, &volume, [c[0], c[1], zf]);
    let k = px_per_voxel(&view, &volume);
    let stroke = Stroke {
        mode: SelectMode::Select,
        r1: 0.4 * r * k,
        r2: 1.6 * r * k,
        units: BrushUnits::Screen,
        points: vec![StrokePoint {
            x: centre[0],
            y: centre[1],
            pressure: 1.0,
        }],
        iterations: 10,
    };
    Synthetic {
        name: "two_spheres",
        volume,
        truth,
        other,
        view,
        stroke,
    }
}

/// A tube of radius `r` along x, bending in y (a quarter sine), at mid depth; the stroke
/// follows its centre line.
pub fn tube(dims: [u32; 3], r: f64, size: u32) -> Synthetic {
    let (nx, ny, nz) = (dims[0] as f64, dims[1] as f64, dims[2] as f64);
    let centre_y = move |x: f64| ny / 2.0 + ny * 0.2 * (std::f64::consts::PI * x / nx).sin();
    let f = move |p: [f64; 3]| {
        // Distance to the centre line, approximated by the vertical offset (gentle bend).
        let dy = p[1] - centre_y(p[0]);
        let dz = p[2] - nz / 2.0;
        let inside_x = p[0] > 4.0 && p[0] < nx - 4.0;
        let d = (dy * dy + dz * dz).sqrt() - r;
        (if inside_x { d } else { d.max(1.0) }, f64::INFINITY)
    };
    let (volume, truth, other) = volume_from("tube", dims, &f);
    let view = ViewSpec {
        camera: Camera::fit(dims, volume.spacing),
        width: size,
        height: size,
    };
    let k = px_per_voxel(&view, &volume);
    let points = (0..=16)
        .map(|i| {
            let x = 6.0 + (nx - 12.0) * i as f64 / 16.0;
            let p = pixel_of(&view, &volume, [x, centre_y(x), nz / 2.0]);
            StrokePoint {
                x: p[0],
                y: p[1],
                pressure: 1.0,
            }
        })
        .collect();
    let stroke = Stroke {
        mode: SelectMode::Select,
        r1: 0.5 * r * k,
        r2: 2.0 * r * k,
        units: BrushUnits::Screen,
        points,
        iterations: 10,
    };
    Synthetic {
        name: "tube",
        volume,
        truth,
        other,
        view,
        stroke,
    }
}

/// Dice of `mask > 0` against `truth > 0` (1 when both are empty).
pub fn dice(mask: &Mask, truth: &Mask) -> f64 {
    let (mut both, mut a, mut b) = (0usize, 0usize, 0usize);
    for (m, t) in mask.data.iter().zip(&truth.data) {
        let (m, t) = (*m > 0, *t > 0);
        both += (m && t) as usize;
        a += m as usize;
        b += t as usize;
    }
    if a + b == 0 {
        1.0
    } else {
        2.0 * both as f64 / (a + b) as f64
    }
}

/// Voxels selected inside `other`.
pub fn leaked(mask: &Mask, other: &Mask) -> usize {
    mask.data
        .iter()
        .zip(&other.data)
        .filter(|(m, o)| **m > 0 && **o > 0)
        .count()
}

/// One stroke on a fresh selector; (mask, ms).
pub fn one_stroke(
    s: &Synthetic,
    params: BrushParams,
    iterations: u32,
    cl: Option<ComputeContext>,
) -> Result<(Mask, f64, super::StrokeReport), SegmentError> {
    let mut sel = Selector::new(Arc::new(s.volume.clone()), ChannelSettings::default());
    if let Some(cl) = cl {
        sel.use_opencl(cl)?;
    }
    sel.params = params;
    let mut st = s.stroke.clone();
    st.iterations = iterations;
    let r = sel.apply(&s.view, &st)?;
    Ok((sel.mask, r.total_ms, r))
}

/// The accuracy sweep (iterations × threshold) on both scenes, and the speed benchmark;
/// writes `brush_accuracy.svg` and `brush.json` into `out_dir`. `open_cl` makes a fresh
/// OpenCL context (or `None`). `quick`: a 3 × 3 sweep instead of 7 × 7 (for CI smoke runs).
pub fn run(
    out_dir: &Path,
    quick: bool,
    open_cl: &dyn Fn() -> Option<ComputeContext>,
) -> Result<Value, SegmentError> {
    let (iters, thresholds): (&[u32], &[f64]) = if quick {
        (&[0, 2, 10], &[0.1, 0.3, 0.45])
    } else {
        (
            &[0, 1, 2, 5, 10, 20, 40],
            &[0.05, 0.1, 0.2, 0.3, 0.35, 0.4, 0.45],
        )
    };
    let scenes = [
        two_spheres([96, 96, 64], 10.0, 256),
        tube([128, 96, 32], 4.0, 256),
    ];
    let mut sweep = Vec::new();
    for s in &scenes {
        for &t in thresholds {
            for &it in iters {
                let params = BrushParams {
                    threshold: t,
                    ..BrushParams::default()
                };
                let (m, ms, r) = one_stroke(s, params, it, None)?;
                sweep.push(json!({
                    "scene": s.name, "threshold": t, "iterations": it, "iterations_run": r.iterations,
                    "dice": dice(&m, &s.truth), "leaked_into_other": leaked(&m, &s.other),
                    "ms": ms, "selected": m.selected(),
                }));
            }
        }
    }
    let speed = speed_benchmark(if quick { 2 } else { 6 }, open_cl)?;
    let chart = out_dir.join("brush_accuracy.svg");
    if let Err(e) = chart_svg(&chart, &sweep, thresholds) {
        tracing::warn!("chart {}: {e}", chart.display());
    }
    let v = json!({
        "suite": "brush",
        "quick": quick,
        "sweep": sweep,
        "speed": speed,
        "chart": chart.display().to_string(),
    });
    let path = out_dir.join("brush.json");
    if let Ok(text) = serde_json::to_string_pretty(&v) {
        if let Err(e) = std::fs::write(&path, text) {
            tracing::warn!("cannot write {}: {e}", path.display());
        }
    }
    Ok(v)
}

/// The speed target: one select stroke, r2 = 30 px, 10 iterations, on a 256×256×60 16-bit
/// channel in a 512×512 view; `strokes` strokes per backend, the first a warm-up (kernel JIT),
/// the median of the rest reported.
pub fn speed_benchmark(
    strokes: usize,
    open_cl: &dyn Fn() -> Option<ComputeContext>,
) -> Result<Value, SegmentError> {
    let dims = [256, 256, 60];
    let mut s = two_spheres(dims, 10.0, 512);
    let p = s.stroke.points[0];
    // A short drag over the front sphere.
    s.stroke.points = vec![
        StrokePoint { x: p.x - 2.0, ..p },
        StrokePoint { x: p.x + 2.0, ..p },
    ];
    s.stroke.r1 = 10.0;
    s.stroke.r2 = 30.0;
    let params = BrushParams {
        threshold: 0.3,
        ..BrushParams::default()
    };
    let mut out = Vec::new();
    let mut backends: Vec<(&str, Option<ComputeContext>)> = vec![("rust", None)];
    if let Some(cl) = open_cl() {
        backends.push(("opencl", Some(cl)));
    }
    for (name, cl) in backends {
        let mut sel = Selector::new(Arc::new(s.volume.clone()), ChannelSettings::default());
        let device = cl.as_ref().map(|c| c.device.info.label());
        if let Some(cl) = cl {
            sel.use_opencl(cl)?;
        }
        sel.params = params;
        let mut runs = Vec::new();
        let mut last = None;
        // One warm-up (kernel JIT, caches), then 5 timed strokes.
        for i in 0..strokes.max(2) {
            sel.mask = Mask::empty(dims);
            let r = sel.apply(&s.view, &s.stroke)?;
            if i > 0 {
                runs.push(r.total_ms);
            }
            last = Some(r);
        }
        runs.sort_by(f64::total_cmp);
        let r = last.ok_or(SegmentError::Parameter {
            name: "runs",
            value: 0.0,
            why: "no run",
        })?;
        out.push(json!({
            "backend": name, "device": device, "median_ms": runs[runs.len() / 2],
            "runs_ms": runs, "stages_ms": r.stages, "paint_ms": r.paint_ms,
            "work_box": r.work_box, "iterations": r.iterations, "selected": r.selected,
            "dice_front_sphere": dice(&sel.mask, &s.truth), "leaked_into_back": leaked(&sel.mask, &s.other),
        }));
    }
    Ok(
        json!({ "dims": dims, "sample_type": "u16", "view": [512, 512], "r1_px": 10, "r2_px": 30,
               "iterations": 10, "threshold": 0.3, "results": out }),
    )
}

fn chart_svg(path: &Path, sweep: &[Value], thresholds: &[f64]) -> Result<(), String> {
    use crate::chart::{Axis, Figure, Layer, Mark, Panel, Scale};
    use crate::chart::{RGBColor, BLACK, BLUE, CYAN, GREEN, MAGENTA, RED};
    let colors = [
        RED,
        BLUE,
        GREEN,
        MAGENTA,
        CYAN,
        BLACK,
        RGBColor(230, 130, 0),
    ];
    let get = |v: &Value, k: &str| v[k].as_f64().unwrap_or(0.0);
    let panel = |caption: &str, x: Axis, layers| Panel {
        caption_size: 18,
        margin: 10,
        label_areas: (35, 45),
        ..Panel::new(
            caption,
            x,
            Axis::new("Dice", Scale::Linear).range(0.0, 1.0),
            layers,
        )
    };
    let by_threshold = thresholds
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let pts = sweep
                .iter()
                .filter(|v| v["scene"] == "two_spheres" && get(v, "threshold") == t)
                .map(|v| (get(v, "iterations"), get(v, "dice")))
                .collect();
            Layer::new(
                format!("threshold {t}"),
                pts,
                Mark::Line(1),
                colors[k % colors.len()],
            )
        })
        .collect();
    let max_ms = sweep.iter().map(|v| get(v, "ms")).fold(1.0f64, f64::max);
    let by_scene = [("two_spheres", RED), ("tube", BLUE)]
        .into_iter()
        .map(|(name, col)| {
            let pts = sweep
                .iter()
                .filter(|v| v["scene"] == name)
                .map(|v| (get(v, "ms"), get(v, "dice")))
                .collect();
            Layer::new(name, pts, Mark::Points(3), col)
        })
        .collect();
    let figure = Figure {
        size: (1100, 450),
        title: None,
        grid: (1, 2),
        panels: vec![
            panel(
                "two spheres: Dice vs iterations",
                Axis::new("iterations", Scale::Linear).range(0.0, 40.0),
                by_threshold,
            ),
            panel(
                "Dice vs ms per stroke (both scenes)",
                Axis::new("ms per stroke (rust)", Scale::Linear).range(0.0, max_ms * 1.05),
                by_scene,
            ),
        ],
    };
    crate::chart::write_svg(path, &figure)
}
