//! `fluorender bench`: benchmarks with their units, machine description and charts.
//!
//! Each suite returns JSON and writes SVG charts into the output folder; `run` adds the machine
//! description and writes `results.json` and `index.html` (the report a reader opens).

pub mod peers;
pub mod render;
pub mod stability;

use crate::assets::Assets;
use serde_json::{json, Value};
use std::path::Path;

/// Which suites to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Suite {
    /// The slice renderer: frame time vs channels, error vs sample rate, llvmpipe ceiling.
    Render,
    /// Volume file loading (MB/s) against tifffile / pynrrd.
    Io,
    /// Built-in filters on OpenCL and Rust (and scipy.ndimage), ms and error.
    Filters,
    /// The brush: Dice against ms over iterations and thresholds, stroke speed per backend.
    Brush,
    /// 26-connected labelling against connected-components-3d and scipy.ndimage.label.
    Components,
    /// Every suite.
    All,
}

/// What this machine is, for the report.
pub fn machine() -> Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|v| v.trim().to_string())
        })
        .unwrap_or_default();
    let os = std::fs::read_to_string("/etc/os-release")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("PRETTY_NAME=")).map(|l| {
                l.trim_start_matches("PRETTY_NAME=")
                    .trim_matches('"')
                    .to_string()
            })
        })
        .unwrap_or_default();
    json!({
        "cpu": cpu,
        "logical_cpus": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "os": os,
        "program_version": env!("CARGO_PKG_VERSION"),
    })
}

/// Seconds since the epoch, as an ISO-8601 UTC date.
pub fn now_iso8601() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let days = secs / 86_400;
    let (h, m, s) = ((secs % 86_400) / 3600, (secs % 3600) / 60, secs % 60);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let mo = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if mo <= 2 { y + 1 } else { y };
    format!("{y:04}-{mo:02}-{d:02}T{h:02}:{m:02}:{s:02}Z")
}

/// The Python that has the peer tools: `explicit`, else `benches/peers/.venv/bin/python` when it
/// exists, else `python3`.
pub fn peer_python(explicit: Option<&Path>) -> std::path::PathBuf {
    if let Some(p) = explicit {
        return p.to_path_buf();
    }
    let venv = Path::new("benches/peers/.venv/bin/python");
    if venv.exists() {
        return venv.to_path_buf();
    }
    "python3".into()
}

/// Runs the suites and writes `out/results.json`, the charts and `out/index.html`.
pub fn run(
    suite: Suite,
    quick: bool,
    out: &Path,
    gl: crate::gpu::GlBackend,
    assets: &Assets,
    python: Option<&Path>,
) -> anyhow::Result<Value> {
    let python = peer_python(python);
    std::fs::create_dir_all(out).map_err(|e| {
        anyhow::anyhow!(
            "cannot create {}: {e}; check the path is writable",
            out.display()
        )
    })?;
    let mut suites = serde_json::Map::new();
    let mut report = Vec::new();
    if matches!(suite, Suite::Render | Suite::All) {
        let (v, html) = render::run(quick, out, gl, assets, &python)?;
        suites.insert("render".into(), v);
        report.push(html);
    }
    if matches!(suite, Suite::Io | Suite::All) {
        let (v, html) = io_suite(quick, out, &python)?;
        suites.insert("io".into(), v);
        report.push(html);
    }
    if matches!(suite, Suite::Filters | Suite::All) {
        let (v, html) = filters_suite(quick, out, assets, &python)?;
        suites.insert("filters".into(), v);
        report.push(html);
    }
    if matches!(suite, Suite::Components | Suite::All) {
        let (v, html) = components_suite(quick, out, assets, &python)?;
        suites.insert("components".into(), v);
        report.push(html);
    }
    if matches!(suite, Suite::Brush | Suite::All) {
        let a = assets.clone();
        let open_cl = move || crate::compute::open(None, &a).ok().flatten();
        let v = crate::segment::bench::run(out, quick, &open_cl)?;
        suites.insert("brush".into(), v);
        report.push(
            "<h2>Brush</h2><p>Dice against the ground truth over iterations and thresholds, against ms per stroke \
             (two spheres on the view axis, a tube).</p><p><img src=brush_accuracy.svg></p>"
                .into(),
        );
    }
    // The stability table: every "where the method fails" case with its outcome.
    let mut stability = Vec::new();
    if matches!(suite, Suite::Render | Suite::All) {
        let gpu = crate::gpu::GpuContext::headless(gl)?;
        stability.extend(stability::render_cases(&gpu, assets));
    }
    if matches!(suite, Suite::Brush | Suite::All) {
        stability.extend(stability::brush_cases());
    }
    if matches!(suite, Suite::Filters | Suite::All) {
        stability.extend(stability::filter_cases(assets));
    }
    let stab_rows: Vec<Vec<String>> = stability
        .iter()
        .map(|r| {
            vec![
                r.suite.clone(),
                r.case.clone(),
                r.outcome.clone(),
                if r.ok { "ok".into() } else { "FAILS".into() },
            ]
        })
        .collect();
    report.push(format!(
        "<h2>Where the methods fail</h2>{}",
        html_table(&["suite", "case", "outcome", "as documented"], &stab_rows)
    ));
    let gl_renderer = crate::gpu::GpuContext::headless(gl)
        .map(|g| {
            format!(
                "{} ({}, {})",
                g.info.renderer,
                g.backend().name(),
                g.info.version
            )
        })
        .unwrap_or_else(|e| format!("none: {e}"));
    let cl_device = crate::compute::choose(None)
        .ok()
        .flatten()
        .map(|d| format!("{} ({})", d.info.name, d.info.version))
        .unwrap_or_else(|| "none".into());
    let results = json!({
        "schema": 1,
        "gl_renderer": gl_renderer,
        "cl_device": cl_device,
        "date": now_iso8601(),
        "quick": quick,
        "machine": machine(),
        "peer_python": python.display().to_string(),
        "suites": suites,
        "stability": stability,
    });
    let path = out.join("results.json");
    std::fs::write(&path, serde_json::to_string_pretty(&results)?)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    let html = format!(
        "<!doctype html><meta charset=utf-8><title>fluorender bench</title>\
         <style>body{{font-family:sans-serif;max-width:60em;margin:auto}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}</style>\
         <h1>fluorender bench</h1><p>{} — {} ({} logical CPUs), {}{}</p>{}",
        results["date"].as_str().unwrap_or(""),
        results["machine"]["cpu"].as_str().unwrap_or(""),
        results["machine"]["logical_cpus"],
        results["machine"]["os"].as_str().unwrap_or(""),
        if quick { ", quick run" } else { "" },
        report.join("\n")
    );
    let ip = out.join("index.html");
    std::fs::write(&ip, html).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", ip.display()))?;
    Ok(results)
}

fn io_suite(quick: bool, out: &Path, python: &Path) -> anyhow::Result<(Value, String)> {
    let opts = crate::io::bench::BenchOptions {
        dir: out.join("io-scratch"),
        dims: if quick {
            [256, 256, 16]
        } else {
            [1024, 1024, 32]
        },
        repeats: if quick { 1 } else { 3 },
        python: Some(python.display().to_string()),
    };
    let v = crate::io::bench::io_benchmark(&opts)?;
    let _ = std::fs::remove_dir_all(&opts.dir);
    let cases = v["cases"].as_array().cloned().unwrap_or_default();
    let ours: Vec<(f64, f64)> = cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            (
                (i + 1) as f64,
                c["fluorender"]["mb_s"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect();
    let peer: Vec<(f64, f64)> = cases
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c["python"]["mb_s"].as_f64().map(|m| ((i + 1) as f64, m)))
        .collect();
    let mut series = vec![crate::chart::Series {
        name: "fluorender".into(),
        points: ours,
    }];
    if !peer.is_empty() {
        series.push(crate::chart::Series {
            name: "tifffile / pynrrd".into(),
            points: peer,
        });
    }
    crate::chart::line_chart(
        &out.join("io_load.svg"),
        "Load throughput per case (1 tiff-none, 2 tiff-lzw, 3 tiff-deflate, 4 nrrd-gzip)",
        ("case", crate::chart::Scale::Linear),
        ("MB/s", crate::chart::Scale::Log),
        &series,
    )?;
    let rows: Vec<Vec<String>> = cases
        .iter()
        .map(|c| {
            vec![
                c["case"].as_str().unwrap_or("").to_string(),
                format!("{:.0}", c["fluorender"]["mb_s"].as_f64().unwrap_or(0.0)),
                c["python"]["mb_s"]
                    .as_f64()
                    .map(|m| format!("{m:.0}"))
                    .unwrap_or_else(|| "missing".into()),
                c["speedup"]
                    .as_f64()
                    .map(|r| format!("{r:.2}×"))
                    .unwrap_or_else(|| "–".into()),
            ]
        })
        .collect();
    let html = format!(
        "<h2>Loading</h2><p>{:?} u16 synthetic volume.</p>{}<p><img src=io_load.svg></p>",
        opts.dims,
        html_table(&["case", "fluorender MB/s", "peer MB/s", "ratio"], &rows)
    );
    Ok((v, html))
}

fn filters_suite(
    quick: bool,
    out: &Path,
    assets: &Assets,
    python: &Path,
) -> anyhow::Result<(Value, String)> {
    let cl = crate::compute::open(None, assets)?;
    let opts = crate::compute::filter::bench::BenchOptions {
        dims: if quick { [48; 3] } else { [256; 3] },
        reps: if quick { 1 } else { 2 },
        out_dir: out.to_path_buf(),
        python: Some(python.to_path_buf()),
        ..Default::default()
    };
    let mut v = crate::compute::filter::bench::run(cl.as_ref(), assets, &opts)?;
    // Peers on the same u8 volume: pyclesperanto on the OpenCL device, scikit-image thresholds
    // against FluoRender's auto-threshold rule.
    let scratch = out.join("peer-scratch");
    std::fs::create_dir_all(&scratch)?;
    let vol = crate::compute::filter::bench::bench_volume(opts.dims, false);
    let bytes = vol.voxels.as_bytes();
    let raw = peers::write_raw(&scratch, "filters_u8.raw", &bytes)?;
    let d = opts.dims.map(|x| x.to_string());
    let args = |extra: &[&str]| -> Vec<String> {
        let mut a = vec![raw.clone(), d[0].clone(), d[1].clone(), d[2].clone()];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let cle = peers::run(python, &scratch, "clesperanto", &args(&["u8"]));
    let thr = peers::run(python, &scratch, "skimage-threshold", &args(&["u8"]));
    let t = std::time::Instant::now();
    let mut sel = crate::segment::Selector::new(
        std::sync::Arc::new(vol.clone()),
        crate::scene::ChannelSettings::default(),
    );
    let ours = sel.head_threshold()?;
    let ours_ms = t.elapsed().as_secs_f64() * 1e3;
    if let Some(o) = v.as_object_mut() {
        // Ratios: pyclesperanto ms / our Rust ms on the u8 volume, per filter.
        let mut ratios = serde_json::Map::new();
        if let (Some(rows), Some(peer)) = (
            o.get("results").and_then(|r| r.as_array()),
            cle["ms"].as_object(),
        ) {
            for row in rows {
                let name = row["filter"].as_str().unwrap_or("");
                let is_u8 = row["type"].as_str() == Some("u8");
                let ours = row["ms"]["rust"].as_f64();
                if let (true, Some(ours), Some(theirs)) =
                    (is_u8, ours, peer.get(name).and_then(|v| v.as_f64()))
                {
                    ratios.insert(name.to_string(), json!(theirs / ours));
                }
            }
        }
        o.insert(
            "pyclesperanto_ms_over_rust_ms".into(),
            Value::Object(ratios),
        );
        o.insert("peer_pyclesperanto".into(), cle.clone());
        o.insert(
            "thresholds".into(),
            json!({ "fluorender_head_rule": ours, "fluorender_ms": ours_ms, "skimage": thr }),
        );
    }
    let _ = std::fs::remove_dir_all(&scratch);
    let cle_row = match cle["ms"].as_object() {
        Some(m) => m
            .iter()
            .map(|(k, v)| {
                format!(
                    "{k} {}",
                    v.as_f64()
                        .map(|x| format!("{x:.0} ms"))
                        .unwrap_or_else(|| v.to_string())
                )
            })
            .collect::<Vec<_>>()
            .join(", "),
        None => format!(
            "missing ({})",
            cle.get("missing")
                .or(cle.get("error"))
                .cloned()
                .unwrap_or_default()
        ),
    };
    let html = format!(
        "<h2>Filters</h2><p>{:?} u8 and u16, OpenCL on {}, Rust, scipy.ndimage where available.</p>\
         <p><img src=filters.svg></p><p>pyclesperanto (same u8 volume as float, same device): {}.</p>\
         <p>Auto-threshold (normalized): FluoRender 2.34 rule {:.4}; scikit-image Otsu {}, mean {}.</p>",
        opts.dims,
        cl.as_ref().map(|c| c.device_name().to_string()).unwrap_or_else(|| "no OpenCL device".into()),
        cle_row,
        ours,
        v["thresholds"]["skimage"]["otsu"],
        v["thresholds"]["skimage"]["mean"],
    );
    Ok((v, html))
}

fn components_suite(
    quick: bool,
    out: &Path,
    assets: &Assets,
    python: &Path,
) -> anyhow::Result<(Value, String)> {
    let cl = crate::compute::open(None, assets)?;
    let opts = crate::analysis::bench::BenchOptions {
        dims: if quick {
            [128, 128, 64]
        } else {
            [512, 512, 256]
        },
        reps: if quick { 1 } else { 3 },
        python: Some(python.to_path_buf()),
        opencl: cl.is_some(),
        ..Default::default()
    };
    let mut v = crate::analysis::bench::run(&opts, cl.as_ref());
    let scratch = out.join("peer-scratch");
    std::fs::create_dir_all(&scratch)?;
    let mask = crate::analysis::bench::blob_mask(opts.dims, opts.seed);
    let raw = peers::write_raw(&scratch, "blobs.u8", &mask)?;
    let d = opts.dims.map(|x| x.to_string());
    let sk = peers::run(
        python,
        &scratch,
        "skimage-label",
        &[raw, d[0].clone(), d[1].clone(), d[2].clone()],
    );
    let _ = std::fs::remove_dir_all(&scratch);
    if let Some(p) = v.get_mut("peers").and_then(|p| p.as_object_mut()) {
        p.insert("skimage".into(), sk);
    }
    let ms = |x: &Value| x["ms_best"].as_f64().or_else(|| x["ms"].as_f64());
    let mut rows = Vec::new();
    let mut pts = Vec::new();
    let entries = [
        ("fluorender (Rust)", &v["rust"]),
        ("fluorender (Rust, 1 thread)", &v["rust_1_thread"]),
        ("fluorender (OpenCL)", &v["opencl"]),
        ("cc3d", &v["peers"]["cc3d"]),
        ("scipy.ndimage.label", &v["peers"]["scipy"]),
        ("skimage.measure.label", &v["peers"]["skimage"]),
    ];
    for (i, (name, e)) in entries.iter().enumerate() {
        let t = ms(e);
        if let Some(t) = t {
            pts.push(((i + 1) as f64, t));
        }
        rows.push(vec![
            name.to_string(),
            t.map(|t| format!("{t:.0}"))
                .unwrap_or_else(|| "missing".into()),
            e["count"].to_string(),
        ]);
    }
    crate::chart::line_chart(
        &out.join("components.svg"),
        "26-connected labelling ms (1 Rust, 2 Rust 1 thread, 3 OpenCL, 4 cc3d, 5 scipy, 6 skimage)",
        ("tool", crate::chart::Scale::Linear),
        ("ms", crate::chart::Scale::Log),
        &[crate::chart::Series {
            name: format!("{:?} blob mask", opts.dims),
            points: pts,
        }],
    )?;
    let html = format!(
        "<h2>Connected components</h2><p>{:?} mask of random balls, 26-connected; labels compared by \
         checksum (same labels: cc3d {}, scipy {}, OpenCL {}).</p>{}<p><img src=components.svg></p>",
        opts.dims,
        v["agreement"]["cc3d_same_labels"],
        v["agreement"]["scipy_same_labels"],
        v["agreement"]["opencl_same_labels"],
        html_table(&["tool", "ms", "components"], &rows)
    );
    Ok((v, html))
}

/// Renders a table as HTML.
pub fn html_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = String::from("<table><tr>");
    for h in header {
        s.push_str(&format!("<th>{h}</th>"));
    }
    s.push_str("</tr>");
    for r in rows {
        s.push_str("<tr>");
        for c in r {
            s.push_str(&format!("<td>{c}</td>"));
        }
        s.push_str("</tr>");
    }
    s.push_str("</table>");
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn iso_date() {
        let d = super::now_iso8601();
        assert_eq!(d.len(), 20);
        assert!(d.starts_with("20"));
    }
}
