//! The filter benchmark, for `fluorender bench --suite filters` (and
//! `cargo run --release --example bench_filters` until that command exists).
//!
//! Every built-in on a procedural `dims` volume, 8- and 16-bit, in the same run: OpenCL on the
//! chosen device, the Rust implementation, and `scipy.ndimage` when a Python with scipy is
//! found (`FLUORENDER_PYTHON`, else `python3`). Milliseconds are wall-clock for one call
//! (OpenCL: uploads, kernels and read-back with the program already built; the best of
//! `reps` runs), and accuracy is the maximum absolute difference, in LSB, from the Rust
//! implementation (the reference, checked against plain definitions in the tests). Writes
//! `filters.json` and `filters.svg` into `out_dir`. No timing is asserted anywhere.

use super::{filter_volume, BuiltinFilter, FilterError, FilterKernel, FilterOptions};
use crate::assets::Assets;
use crate::compute::{Backend, ComputeContext};
use crate::volume::{Volume, Voxels};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What to measure.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Volume size (the chart in the README is 256³).
    pub dims: [u32; 3],
    /// Filters to run.
    pub filters: Vec<BuiltinFilter>,
    /// Runs per measurement; the best is kept.
    pub reps: u32,
    /// Python with numpy + scipy; `None` = `FLUORENDER_PYTHON` or `python3`.
    pub python: Option<PathBuf>,
    /// Where `filters.json`, `filters.svg` and scratch files go.
    pub out_dir: PathBuf,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            dims: [256; 3],
            filters: BuiltinFilter::ALL.to_vec(),
            reps: 2,
            python: None,
            out_dir: PathBuf::from("target/bench-filters"),
        }
    }
}

/// Errors of the benchmark.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A filter failed.
    #[error(transparent)]
    Filter(#[from] FilterError),
    /// Writing or reading a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Drawing the chart failed.
    #[error("chart {path}: {message}")]
    Chart {
        /// The chart file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> BenchError + '_ {
    move |source| BenchError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The benchmark volume: smooth blobs, a bright sparse structure and noise over the type's
/// full range (so thresholds, medians and background removal all have work to do).
pub fn bench_volume(dims: [u32; 3], sixteen_bit: bool) -> Volume {
    let [nx, ny, nz] = dims.map(|d| d as usize);
    let n = nx * ny * nz;
    let f = |i: usize| -> f64 {
        let (x, y, z) = (i % nx, (i / nx) % ny, i / (nx * ny));
        let s = ((x as f64 * 0.05).sin() * (y as f64 * 0.07).cos() * (z as f64 * 0.06).sin() + 1.0)
            * 0.3;
        let h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
        let spot = if h % 97 == 0 { 0.35 } else { 0.0 };
        (s + spot + (h % 1000) as f64 / 1000.0 * 0.15).min(1.0)
    };
    let voxels = if sixteen_bit {
        Voxels::U16((0..n).map(|i| (f(i) * 65535.0) as u16).collect())
    } else {
        Voxels::U8((0..n).map(|i| (f(i) * 255.0) as u8).collect())
    };
    let name = if sixteen_bit { "bench16" } else { "bench8" };
    // Dims and length agree by construction.
    Volume {
        name: name.into(),
        dims,
        spacing: [1.0; 3],
        unit: String::new(),
        max_value: crate::volume::default_max_value(&voxels),
        voxels,
    }
}

fn samples(v: &Voxels) -> Vec<f64> {
    match v {
        Voxels::U8(d) => d.iter().map(|&x| x as f64).collect(),
        Voxels::U16(d) => d.iter().map(|&x| x as f64).collect(),
        Voxels::F32(d) => d.iter().map(|&x| x as f64).collect(),
    }
}

fn max_error(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

fn timed<T>(
    reps: u32,
    mut f: impl FnMut() -> Result<T, FilterError>,
) -> Result<(T, f64), FilterError> {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        let out = f()?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        best = best.min(ms);
        last = Some(out);
        // A run over 5 s is measured once: the CPU is shared and the noise is small by then.
        if ms > 5000.0 {
            break;
        }
    }
    match last {
        Some(out) => Ok((out, best)),
        None => Err(FilterError::BadOption("no benchmark run".into())),
    }
}

/// The scipy.ndimage equivalents, run by Python on the raw volume; prints JSON of ms per
/// filter and writes each result as raw samples of the input type.
const SCIPY_SCRIPT: &str = r#"
import json, sys, time
import numpy as np
import scipy.ndimage as ndi
raw, dtype, nx, ny, nz, outdir, names = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), sys.argv[6], sys.argv[7].split(',')
dt = np.uint8 if dtype == 'u8' else np.uint16
S = 255.0 if dtype == 'u8' else 65535.0
src = np.fromfile(raw, dtype=dt).reshape(nz, ny, nx)
a = src.astype(np.float64)
W = np.array([0.0030, 0.0133, 0.0219, 0.9236, 0.0219, 0.0133, 0.0030])
def sep(x, w):
    for ax in range(3):
        x = ndi.correlate1d(x, w, axis=ax, mode='nearest')
    return x
def sum27(x):
    return sep(x, np.ones(3))
def sobel(x):
    g = [ndi.sobel(x, axis=ax, mode='nearest') for ax in range(3)]
    return np.sqrt(g[0] ** 2 + g[1] ** 2 + g[2] ** 2)
def background(x):
    s1 = ndi.uniform_filter(x, size=(10, 40, 40), mode='nearest')
    s2 = ndi.uniform_filter(x * x, size=(10, 40, 40), mode='nearest')
    sd = np.sqrt(np.maximum(s2 - s1 * s1, 0.0))
    r = np.where((sd < 1e-4 * S) | (x - s1 < 2.0 * sd), 0.0, x)
    return np.where(r - s1 > 4.0 * sd, r - s1, r)
ops = {
    'box': lambda: sum27(a) / 27.0,
    'gauss': lambda: sep(a, W),
    'median': lambda: ndi.median_filter(src, size=3, mode='nearest'),
    'min': lambda: ndi.minimum_filter(src, size=3, mode='nearest'),
    'max': lambda: ndi.maximum_filter(src, size=3, mode='nearest'),
    'sobel': lambda: sobel(a),
    'laplacian': lambda: sum27(a) - 27.0 * a,
    'morph-gradient': lambda: ndi.maximum_filter(src, size=3, mode='nearest').astype(np.float64) - a,
    'binarize': lambda: np.where(a / S >= 0.3, S, 0.0),
    'sharpen': lambda: 2.0 * a - (sum27(a) - a) / 26.0,
    'background': lambda: background(a),
}
out = {}
for n in names:
    t = time.perf_counter()
    r = ops[n]()
    r = np.clip(r, 0, S).astype(dt) if r.dtype != dt else r
    out[n] = (time.perf_counter() - t) * 1e3
    r.tofile(f"{outdir}/scipy_{dtype}_{n}.raw")
print(json.dumps(out))
"#;

/// Runs the scipy script; `Err` holds why scipy could not be used (then those columns are
/// null).
fn run_scipy(
    python: &Path,
    vol: &Volume,
    filters: &[BuiltinFilter],
    dir: &Path,
) -> Result<(Value, String), String> {
    let (tag, bytes) = match &vol.voxels {
        Voxels::U8(d) => ("u8", d.clone()),
        Voxels::U16(d) => ("u16", d.iter().flat_map(|x| x.to_le_bytes()).collect()),
        Voxels::F32(_) => return Err("float volumes are not benchmarked".into()),
    };
    let raw = dir.join(format!("input_{tag}.raw"));
    std::fs::write(&raw, &bytes).map_err(|e| format!("{}: {e}", raw.display()))?;
    let script = dir.join("scipy_filters.py");
    std::fs::write(&script, SCIPY_SCRIPT).map_err(|e| format!("{}: {e}", script.display()))?;
    let names: Vec<&str> = filters.iter().map(|f| f.name()).collect();
    let [nx, ny, nz] = vol.dims;
    let out = std::process::Command::new(python)
        .arg(&script)
        .arg(&raw)
        .arg(tag)
        .args([nx, ny, nz].map(|v| v.to_string()))
        .arg(dir)
        .arg(names.join(","))
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !out.status.success() {
        return Err(format!(
            "{} failed: {}",
            python.display(),
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .last()
                .unwrap_or("")
        ));
    }
    let v: Value = serde_json::from_slice(&out.stdout).map_err(|e| format!("scipy output: {e}"))?;
    Ok((v, tag.to_string()))
}

fn read_scipy_result(dir: &Path, tag: &str, f: BuiltinFilter) -> Option<Vec<f64>> {
    let bytes = std::fs::read(dir.join(format!("scipy_{tag}_{}.raw", f.name()))).ok()?;
    Some(if tag == "u8" {
        bytes.iter().map(|&b| b as f64).collect()
    } else {
        bytes
            .chunks_exact(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]) as f64)
            .collect()
    })
}

fn python_path(opts: &BenchOptions) -> PathBuf {
    opts.python
        .clone()
        .or_else(|| std::env::var_os("FLUORENDER_PYTHON").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("python3"))
}

/// Runs the benchmark; returns the JSON also written to `out_dir/filters.json`, and draws
/// `out_dir/filters.svg`.
pub fn run(
    cl: Option<&ComputeContext>,
    assets: &Assets,
    opts: &BenchOptions,
) -> Result<Value, BenchError> {
    std::fs::create_dir_all(&opts.out_dir).map_err(io_err(&opts.out_dir))?;
    let python = python_path(opts);
    let mut rows = Vec::new();
    let mut scipy_note = Value::Null;
    for sixteen in [false, true] {
        let vol = bench_volume(opts.dims, sixteen);
        let ty = if sixteen { "u16" } else { "u8" };
        let scipy = run_scipy(&python, &vol, &opts.filters, &opts.out_dir);
        if let Err(e) = &scipy {
            tracing::warn!("scipy columns left empty: {e}");
            scipy_note = json!(e);
        }
        for &f in &opts.filters {
            let run_with = |backend| {
                let o = FilterOptions {
                    backend: Some(backend),
                    ..FilterOptions::default()
                };
                move |v: &Volume| filter_volume(cl, assets, v, &FilterKernel::Builtin(f), &o)
            };
            let rust_run = run_with(Backend::Rust);
            let (reference, rust_ms) = timed(opts.reps, || rust_run(&vol))?;
            let reference = samples(&reference.volume.voxels);
            let (opencl_ms, opencl_err) = match cl {
                Some(_) => {
                    let cl_run = run_with(Backend::Opencl);
                    // Build (and cache) the program on a small volume first.
                    cl_run(&bench_volume([8, 8, 8], sixteen))?;
                    let (out, ms) = timed(opts.reps, || cl_run(&vol))?;
                    (
                        json!(ms),
                        json!(max_error(&samples(&out.volume.voxels), &reference)),
                    )
                }
                None => (Value::Null, Value::Null),
            };
            let (scipy_ms, scipy_err) = match &scipy {
                Ok((times, tag)) => (
                    times[f.name()].clone(),
                    read_scipy_result(&opts.out_dir, tag, f)
                        .map(|s| json!(max_error(&s, &reference)))
                        .unwrap_or(Value::Null),
                ),
                Err(_) => (Value::Null, Value::Null),
            };
            let fastest = match opencl_ms.as_f64() {
                Some(c) if c < rust_ms => "opencl",
                _ => "rust",
            };
            tracing::info!(
                "{f} {ty}: rust {rust_ms:.0} ms, opencl {opencl_ms} ms, scipy {scipy_ms} ms"
            );
            rows.push(json!({
                "filter": f.name(), "type": ty,
                "ms": { "opencl": opencl_ms, "rust": rust_ms, "scipy": scipy_ms },
                "max_error_lsb": { "opencl": opencl_err, "rust": 0.0, "scipy": scipy_err },
                "faster_of_ours": fastest,
                "default_backend": match f.default_backend() { Backend::Opencl => "opencl", Backend::Rust => "rust" },
            }));
        }
    }
    let result = json!({
        "suite": "filters",
        "dims": opts.dims,
        "reps": opts.reps,
        "opencl_device": cl.map(|c| c.device_name().to_string()),
        "cpu_threads": rayon::current_num_threads(),
        "python": python.display().to_string(),
        "scipy_unavailable": scipy_note,
        "reference": "rust",
        "ms_means": "wall-clock of one call, best of reps; OpenCL includes uploads and read-back, not the (cached) build",
        "results": rows,
    });
    let json_path = opts.out_dir.join("filters.json");
    let text = serde_json::to_string_pretty(&result).unwrap_or_default();
    std::fs::write(&json_path, text).map_err(io_err(&json_path))?;
    let svg = opts.out_dir.join("filters.svg");
    chart(&result, &svg).map_err(|message| BenchError::Chart {
        path: svg.clone(),
        message,
    })?;
    // The raw scratch files are large; keep only the JSON and the chart.
    if let Ok(entries) = std::fs::read_dir(&opts.out_dir) {
        for e in entries.flatten() {
            if e.path().extension().is_some_and(|x| x == "raw") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    Ok(result)
}

const BACKENDS: [(&str, crate::chart::RGBColor); 3] = [
    ("opencl", crate::chart::RGBColor(0x1f, 0x77, 0xb4)),
    ("rust", crate::chart::RGBColor(0xd6, 0x27, 0x28)),
    ("scipy", crate::chart::RGBColor(0x2c, 0xa0, 0x2c)),
];

/// Draws ms (log scale, top) and max error in LSB (bottom) per filter, u8 left, u16 right.
pub fn chart(result: &Value, path: &Path) -> Result<(), String> {
    use crate::chart::{Axis, Figure, Layer, Legend, Mark, Panel, Scale};
    let rows = result["results"].as_array().cloned().unwrap_or_default();
    let filters: Vec<String> = {
        let mut f: Vec<String> = Vec::new();
        for r in &rows {
            let n = r["filter"].as_str().unwrap_or("").to_string();
            if !f.contains(&n) {
                f.push(n);
            }
        }
        f
    };
    let dims = &result["dims"];
    let title = format!(
        "built-in filters on {}×{}×{} — {} vs Rust ({} threads) vs scipy.ndimage",
        dims[0],
        dims[1],
        dims[2],
        result["opencl_device"].as_str().unwrap_or("no OpenCL"),
        result["cpu_threads"]
    );
    let n = filters.len().max(1) as f64;
    let panels = (0..4)
        .map(|pi| {
            let ty = if pi % 2 == 0 { "u8" } else { "u16" };
            let errors = pi >= 2;
            let value = |r: &Value, b: &str| -> Option<f64> {
                if errors {
                    r["max_error_lsb"][b].as_f64()
                } else {
                    r["ms"][b].as_f64()
                }
            };
            let sel: Vec<&Value> = rows.iter().filter(|r| r["type"] == ty).collect();
            let max_v = sel
                .iter()
                .flat_map(|r| BACKENDS.iter().filter_map(|(b, _)| value(r, b)))
                .fold(0.0f64, f64::max);
            // Errors: linear from 0, zero errors still a sliver. Times: log from 1 ms, head
            // room above the bars for the legend.
            let (top, base, floor) = if errors {
                let top = (max_v * 1.2).max(2.0);
                (top, 0.0, top * 0.005)
            } else {
                ((max_v * 12.0).max(10.0), 1.0, 1.0)
            };
            let layers = BACKENDS
                .iter()
                .enumerate()
                .map(|(k, (bk, c))| {
                    let bars = sel
                        .iter()
                        .enumerate()
                        .filter_map(|(i, r)| {
                            value(r, bk).map(|v| (i as f64 - 0.4 + k as f64 * 0.27, v.max(floor)))
                        })
                        .collect();
                    let name = if errors { "" } else { bk };
                    Layer::new(name, bars, Mark::Bars { width: 0.25, base }, *c)
                })
                .collect();
            let (caption, y) = if errors {
                (
                    format!("{ty}: max |error| vs Rust reference (LSB)"),
                    Axis::new("LSB", Scale::Linear),
                )
            } else {
                (
                    format!("{ty}: ms per call (log)"),
                    Axis::new("ms", Scale::Log),
                )
            };
            Panel {
                caption_size: 18,
                margin: 10,
                label_areas: (60, 60),
                legend: Legend::UpperRight,
                ..Panel::new(
                    caption,
                    Axis::new("", Scale::Linear)
                        .range(-0.5, n - 0.5)
                        .categories(filters.clone()),
                    y.range(base, top),
                    layers,
                )
            }
        })
        .collect();
    let figure = Figure {
        size: (1800, 1000),
        title: Some((title, 22)),
        grid: (2, 2),
        panels,
    };
    crate::chart::write_svg(path, &figure)
}
