//! Load-throughput benchmark: writes one synthetic 16-bit volume as uncompressed, LZW and
//! Deflate TIFF (with predictor) and gzip NRRD, then times loading each (best of `repeats`,
//! warm page cache) and — where a Python with tifffile (and pynrrd) is found — the same files
//! with tifffile / pynrrd in the same run. `fluorender bench --suite io` and
//! `cargo bench --bench io` call [`io_benchmark`].

use super::tiff::write::Compression;
use super::{IoError, WriteOptions};
use crate::volume::{Volume, Voxels};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What to run.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Folder for the generated files (created; files are left there).
    pub dir: PathBuf,
    /// Width, height, slices of the 16-bit volume (default 1024 × 1024 × 32 = 64 MiB).
    pub dims: [u32; 3],
    /// Loads per case; the best is reported.
    pub repeats: usize,
    /// Python to compare with (`None`: `python3` if it imports tifffile; `Some("")`: none).
    pub python: Option<String>,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            dir: std::env::temp_dir().join("fluorender-io-bench"),
            dims: [1024, 1024, 32],
            repeats: 3,
            python: None,
        }
    }
}

/// Peak resident memory of this process so far (`VmHWM`), in bytes.
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

/// A synthetic microscopy-like 16-bit volume: smooth blobs over a dim background with noise,
/// so that compressors find structure (about 2–4× as on real data) but not runs of zeros.
pub fn synthetic(dims: [u32; 3]) -> Volume {
    let [w, h, d] = dims;
    let n = w as usize * h as usize * d as usize;
    let mut v = vec![0u16; n];
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let blobs: Vec<[f32; 4]> = (0..24)
        .map(|_| {
            let mut r = || {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                (seed >> 11) as f32 / (1u64 << 53) as f32
            };
            [
                r() * w as f32,
                r() * h as f32,
                r() * d as f32,
                20.0 + r() * 80.0,
            ]
        })
        .collect();
    use rayon::prelude::*;
    v.par_chunks_mut(w as usize)
        .enumerate()
        .for_each(|(row, out)| {
            let y = (row % h as usize) as f32;
            let z = (row / h as usize) as f32;
            let mut s = (row as u64).wrapping_mul(0x2545_F491_4F6C_DD1D) | 1;
            for (x, o) in out.iter_mut().enumerate() {
                let mut val = 100.0f32;
                for b in &blobs {
                    let dx = x as f32 - b[0];
                    let dy = y - b[1];
                    let dz = (z - b[2]) * 4.0;
                    let r2 = (dx * dx + dy * dy + dz * dz) / (b[3] * b[3]);
                    if r2 < 4.0 {
                        val += 3000.0 * (-r2).exp();
                    }
                }
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                *o = (val + (s % 16) as f32) as u16;
            }
        });
    let voxels = Voxels::U16(v);
    let max_value = crate::volume::default_max_value(&voxels);
    Volume {
        name: "bench".into(),
        dims,
        spacing: [0.5, 0.5, 2.0],
        unit: "µm".into(),
        voxels,
        max_value,
    }
}

fn time_load(path: &Path, repeats: usize) -> Result<f64, IoError> {
    let mut best = f64::INFINITY;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let v = super::read_volume(path, None, None)?;
        best = best.min(t.elapsed().as_secs_f64());
        drop(v);
    }
    Ok(best)
}

const PY: &str = r#"
import sys, time, json
out = {}
try:
    import tifffile
    out['tifffile'] = tifffile.__version__
except Exception as e:
    print(json.dumps({'error': str(e)})); sys.exit(0)
try:
    import nrrd
    out['pynrrd'] = getattr(nrrd, '__version__', '?')
except Exception:
    nrrd = None
n = int(sys.argv[1])
res = {}
for f in sys.argv[2:]:
    best = float('inf')
    for _ in range(n):
        t = time.perf_counter()
        if f.endswith('.nrrd'):
            if nrrd is None:
                break
            a, _ = nrrd.read(f)
        else:
            a = tifffile.imread(f)
        best = min(best, time.perf_counter() - t)
    res[f] = best if best != float('inf') else None
out['times'] = res
print(json.dumps(out))
"#;

fn python_times(python: &str, files: &[PathBuf], repeats: usize) -> Option<Value> {
    let mut cmd = std::process::Command::new(python);
    cmd.arg("-c").arg(PY).arg(repeats.to_string());
    for f in files {
        cmd.arg(f);
    }
    let o = cmd.output().ok()?;
    let v: Value = serde_json::from_slice(&o.stdout).ok()?;
    if v.get("error").is_some() {
        return None;
    }
    Some(v)
}

/// Runs the benchmark; JSON with one entry per case (MB/s = decoded MB per second, 10⁶ bytes).
pub fn io_benchmark(opts: &BenchOptions) -> Result<Value, IoError> {
    std::fs::create_dir_all(&opts.dir).map_err(|e| IoError::Os {
        path: opts.dir.clone(),
        source: e,
    })?;
    let vol = synthetic(opts.dims);
    let bytes = vol.voxel_count() as f64 * 2.0;
    let cases: [(&str, &str, WriteOptions); 4] = [
        ("tiff-none", "bench_none.tif", WriteOptions::default()),
        (
            "tiff-lzw",
            "bench_lzw.tif",
            WriteOptions {
                tiff_compression: Compression::Lzw,
                ..Default::default()
            },
        ),
        (
            "tiff-deflate",
            "bench_deflate.tif",
            WriteOptions {
                tiff_compression: Compression::Deflate,
                ..Default::default()
            },
        ),
        (
            "nrrd-gzip",
            "bench_gzip.nrrd",
            WriteOptions {
                gzip: true,
                ..Default::default()
            },
        ),
    ];
    let mut files = Vec::new();
    for (_, name, o) in &cases {
        let p = opts.dir.join(name);
        super::write_channels(&p, &[&vol], *o)?;
        files.push(p);
    }
    drop(vol);
    let python = match &opts.python {
        Some(p) if p.is_empty() => None,
        Some(p) => python_times(p, &files, opts.repeats),
        None => python_times("python3", &files, opts.repeats),
    };
    let mut out = Vec::new();
    for ((name, _, _), p) in cases.iter().zip(&files) {
        let secs = time_load(p, opts.repeats)?;
        let ours = bytes / secs / 1e6;
        let file_bytes = std::fs::metadata(p).map(|m| m.len()).unwrap_or(0);
        let py = python
            .as_ref()
            .and_then(|v| v["times"][p.display().to_string()].as_f64())
            .map(|s| {
                let tool = if p.extension().is_some_and(|e| e == "nrrd") {
                    "pynrrd"
                } else {
                    "tifffile"
                };
                json!({ "tool": tool, "ms": s * 1e3, "mb_s": bytes / s / 1e6 })
            });
        let ratio = py
            .as_ref()
            .and_then(|p| p["mb_s"].as_f64())
            .map(|m| ours / m);
        out.push(json!({
            "case": name,
            "file": p.display().to_string(),
            "file_bytes": file_bytes,
            "fluorender": { "ms": secs * 1e3, "mb_s": ours },
            "python": py,
            "speedup": ratio,
        }));
    }
    Ok(json!({
        "schema": 1,
        "suite": "io",
        "volume": { "dims": opts.dims, "sample_type": "u16", "bytes": bytes },
        "threads": rayon::current_num_threads(),
        "repeats": opts.repeats,
        "python": python.as_ref().map(|v| json!({ "tifffile": v["tifffile"], "pynrrd": v["pynrrd"] })),
        "cases": out,
        "peak_rss_bytes": peak_rss_bytes(),
    }))
}
