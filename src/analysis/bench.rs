//! The components benchmark (`fluorender bench --suite components` calls [`run`]):
//! 26-connected labelling of a generated blob mask with the Rust labeller (all threads and one
//! thread), optionally the OpenCL one, and — when a Python with `cc3d` / `scipy` is found —
//! `cc3d.connected_components` and `scipy.ndimage.label` on the same bytes in the same run,
//! with a checksum of each labelling so agreement is checked, not assumed. (cc3d returns the
//! smallest label type that fits, often uint16; ours is always the u32 of a `.lbl`.)
//!
//! Python is looked up as `FLUORENDER_BENCH_PYTHON`, else `python3`; its absence is reported
//! in the JSON, not an error.

use super::components::{label_opencl, label_rust, Connectivity};
use crate::compute::ComputeContext;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

/// What to run.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Mask size (default 512×512×256).
    pub dims: [u32; 3],
    /// Repetitions of each timing; the best is reported.
    pub reps: usize,
    /// Seed of the blob generator.
    pub seed: u64,
    /// Python interpreter for cc3d/scipy (`None`: `FLUORENDER_BENCH_PYTHON` or `python3`).
    pub python: Option<PathBuf>,
    /// Skip the Python peers.
    pub skip_python: bool,
    /// Also time the OpenCL labeller (slow on PoCL).
    pub opencl: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            dims: [512, 512, 256],
            reps: 3,
            seed: 1,
            python: None,
            skip_python: false,
            opencl: false,
        }
    }
}

fn xorshift(state: &mut u64) -> u64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    *state
}

/// A deterministic blob mask: overlapping balls of radius 2–10 voxels (one per 6000 voxels),
/// 1 inside, 0 outside.
pub fn blob_mask(dims: [u32; 3], seed: u64) -> Vec<u8> {
    let [nx, ny, nz] = dims.map(|d| d as i64);
    let n = (nx * ny * nz).max(0) as usize;
    let mut m = vec![0u8; n];
    if n == 0 {
        return m;
    }
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let balls = (n / 6000).max(1);
    for _ in 0..balls {
        let cx = (xorshift(&mut s) % nx as u64) as i64;
        let cy = (xorshift(&mut s) % ny as u64) as i64;
        let cz = (xorshift(&mut s) % nz as u64) as i64;
        let r = 2 + (xorshift(&mut s) % 9) as i64;
        for z in (cz - r).max(0)..=(cz + r).min(nz - 1) {
            for y in (cy - r).max(0)..=(cy + r).min(ny - 1) {
                for x in (cx - r).max(0)..=(cx + r).min(nx - 1) {
                    let d = (x - cx).pow(2) + (y - cy).pow(2) + (z - cz).pow(2);
                    if d <= r * r {
                        m[((z * ny + y) * nx + x) as usize] = 1;
                    }
                }
            }
        }
    }
    m
}

/// Order-sensitive checksum of a labelling: Σ label\[i\] · ((i · 2654435761) mod 2³²) mod 2⁶⁴
/// (the Python side computes the same).
pub fn checksum(labels: &[u32]) -> u64 {
    labels.iter().enumerate().fold(0u64, |acc, (i, &l)| {
        acc.wrapping_add(
            (l as u64).wrapping_mul((i as u64).wrapping_mul(2_654_435_761) % (1u64 << 32)),
        )
    })
}

const PYTHON_PEERS: &str = r#"
import sys, time, json
import numpy as np
path, nx, ny, nz, reps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
a = np.fromfile(path, dtype=np.uint8).reshape(nz, ny, nx)
out = {"numpy": np.__version__}
def checksum(l):
    flat = l.reshape(-1)
    total = 0
    step = 1 << 22
    for s in range(0, flat.size, step):
        idx = np.arange(s, min(s + step, flat.size), dtype=np.uint64)
        w = (idx * np.uint64(2654435761)) % np.uint64(1 << 32)
        total = (total + int(np.sum(flat[s:s + step].astype(np.uint64) * w, dtype=np.uint64))) % (1 << 64)
    return total
def timed(f):
    times, res = [], None
    for _ in range(reps):
        t = time.perf_counter()
        res = f()
        times.append((time.perf_counter() - t) * 1e3)
    return res, times
try:
    import cc3d
    l, times = timed(lambda: cc3d.connected_components(a, connectivity=26))
    try:
        import importlib.metadata as md
        version = md.version("connected-components-3d")
    except Exception:
        version = getattr(cc3d, "__version__", "?")
    out["cc3d"] = {"version": version, "ms_best": min(times), "ms_all": times, "dtype": str(l.dtype),
                   "count": int(l.max()), "checksum": checksum(l)}
    del l
except Exception as e:
    out["cc3d"] = {"error": repr(e)}
try:
    import scipy, scipy.ndimage as ndi
    st = np.ones((3, 3, 3), dtype=bool)
    (l, count), times = timed(lambda: ndi.label(a, structure=st))
    out["scipy"] = {"version": scipy.__version__, "ms_best": min(times), "ms_all": times, "dtype": str(l.dtype),
                    "count": int(count), "checksum": checksum(l)}
    del l
except Exception as e:
    out["scipy"] = {"error": repr(e)}
print(json.dumps(out))
"#;

fn python_peers(opts: &BenchOptions, mask: &[u8]) -> Value {
    let python = opts
        .python
        .clone()
        .or_else(|| std::env::var_os("FLUORENDER_BENCH_PYTHON").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("python3"));
    let dir = std::env::temp_dir().join(format!("fluorender-bench-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        return json!({ "error": format!("{}: {e}", dir.display()) });
    }
    let raw = dir.join("mask.u8");
    let script = dir.join("peers.py");
    let result = (|| -> Result<Value, String> {
        std::fs::write(&raw, mask).map_err(|e| format!("{}: {e}", raw.display()))?;
        std::fs::write(&script, PYTHON_PEERS).map_err(|e| format!("{}: {e}", script.display()))?;
        let out = std::process::Command::new(&python)
            .arg(&script)
            .arg(&raw)
            .args(opts.dims.map(|d| d.to_string()))
            .arg(opts.reps.max(1).to_string())
            .output()
            .map_err(|e| format!("{}: {e} (set FLUORENDER_BENCH_PYTHON)", python.display()))?;
        if !out.status.success() {
            return Err(format!(
                "{} failed: {}",
                python.display(),
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        serde_json::from_slice(&out.stdout).map_err(|e| format!("peer output is not JSON: {e}"))
    })();
    let _ = std::fs::remove_dir_all(&dir);
    match result {
        Ok(mut v) => {
            v["python"] = json!(python.display().to_string());
            v
        }
        Err(e) => json!({ "python": python.display().to_string(), "error": e }),
    }
}

/// Times (ms of each repetition), component count, checksum — or why it failed.
type Timing = Result<(Vec<f64>, usize, u64), String>;

fn time_rust(mask: &[u8], dims: [u32; 3], reps: usize) -> Timing {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        let l = label_rust(mask, dims, Connectivity::TwentySix).map_err(|e| e.to_string())?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        last = Some(l);
    }
    let l = last.ok_or("no repetition ran")?;
    Ok((times, l.count(), checksum(&l.labels.labels)))
}

fn best(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Runs the benchmark and returns its report.
pub fn run(opts: &BenchOptions, cl: Option<&ComputeContext>) -> Value {
    let t = Instant::now();
    let mask = blob_mask(opts.dims, opts.seed);
    let gen_ms = t.elapsed().as_secs_f64() * 1e3;
    let fg = mask.iter().filter(|&&v| v != 0).count() as f64 / mask.len().max(1) as f64;
    let threads = rayon::current_num_threads();
    // Rust is timed before and after the Python peers (best of both halves), so that on a
    // shared machine both sides see the same spells of load.
    let pool1 = rayon::ThreadPoolBuilder::new().num_threads(1).build();
    let time_both = |runs: &mut Vec<Timing>| {
        runs.push(time_rust(&mask, opts.dims, opts.reps));
        runs.push(match &pool1 {
            Ok(pool) => pool.install(|| time_rust(&mask, opts.dims, opts.reps)),
            Err(e) => Err(e.to_string()),
        });
    };
    let mut runs = Vec::new();
    time_both(&mut runs);
    let opencl = match (opts.opencl, cl) {
        (false, _) => Value::Null,
        (true, None) => json!({ "error": "no OpenCL device" }),
        (true, Some(cl)) => {
            let t = Instant::now();
            match label_opencl(cl, &mask, opts.dims, Connectivity::TwentySix) {
                Ok(l) => json!({ "device": cl.device_name(),
                    "ms": t.elapsed().as_secs_f64() * 1e3, "count": l.count(),
                    "checksum": checksum(&l.labels.labels) }),
                Err(e) => json!({ "error": e.to_string() }),
            }
        }
    };
    let python = if opts.skip_python {
        Value::Null
    } else {
        let p = python_peers(opts, &mask);
        time_both(&mut runs);
        p
    };
    let summarize = |threads: usize, parts: Vec<&Timing>| {
        let mut times = Vec::new();
        let mut last = None;
        for p in parts {
            match p {
                Ok((t, count, sum)) => {
                    times.extend_from_slice(t);
                    last = Some((*count, *sum));
                }
                Err(e) => return json!({ "error": e }),
            }
        }
        match last {
            Some((count, sum)) => json!({ "threads": threads, "ms_best": best(&times),
                "ms_all": times, "count": count, "checksum": sum }),
            None => json!({ "error": "no repetition ran" }),
        }
    };
    let rust = summarize(threads, runs.iter().step_by(2).collect());
    let rust_1 = summarize(1, runs.iter().skip(1).step_by(2).collect());
    let rust_sum = rust["checksum"].as_u64();
    let agree = |peer: &Value| -> Value {
        match (rust_sum, peer["checksum"].as_u64()) {
            (Some(a), Some(b)) => json!(a == b),
            _ => Value::Null,
        }
    };
    let ratio = |peer: &Value| -> Value {
        match (rust["ms_best"].as_f64(), peer["ms_best"].as_f64()) {
            (Some(a), Some(b)) if a > 0.0 => json!(b / a),
            _ => Value::Null,
        }
    };
    // Shared machines make wall times move; record how busy this one was.
    let load_average: Option<Vec<f64>> = std::fs::read_to_string("/proc/loadavg").ok().map(|t| {
        t.split_whitespace()
            .take(3)
            .filter_map(|v| v.parse().ok())
            .collect()
    });
    json!({
        "suite": "components",
        "schema": 1,
        "cpus": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "load_average": load_average,
        "dims": opts.dims,
        "connectivity": 26,
        "mask": { "kind": "balls r 2..10", "seed": opts.seed, "foreground_fraction": fg,
                  "generate_ms": gen_ms },
        "rust": rust,
        "rust_1_thread": rust_1,
        "opencl": opencl,
        "peers": python,
        "agreement": {
            "cc3d_same_labels": agree(&python["cc3d"]),
            "scipy_same_labels": agree(&python["scipy"]),
            "opencl_same_labels": agree(&opencl),
        },
        "speedup": {
            "cc3d_ms_over_rust_ms": ratio(&python["cc3d"]),
            "scipy_ms_over_rust_ms": ratio(&python["scipy"]),
        },
    })
}
