//! `fluorender bench`: benchmarks with their units, machine description and charts.
//!
//! Each suite returns JSON and writes SVG charts into the output folder; `run` adds the machine
//! description and writes `results.json` and `index.html` (the report a reader opens).

pub mod render;

use crate::assets::Assets;
use serde_json::{json, Value};
use std::path::Path;

/// Which suites to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Suite {
    /// The slice renderer: frame time vs channels, error vs sample rate, llvmpipe ceiling.
    Render,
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

/// Runs the suites and writes `out/results.json`, the charts and `out/index.html`.
pub fn run(
    suite: Suite,
    quick: bool,
    out: &Path,
    gl: crate::gpu::GlBackend,
    assets: &Assets,
) -> anyhow::Result<Value> {
    std::fs::create_dir_all(out).map_err(|e| {
        anyhow::anyhow!(
            "cannot create {}: {e}; check the path is writable",
            out.display()
        )
    })?;
    let mut suites = serde_json::Map::new();
    let mut report = Vec::new();
    if matches!(suite, Suite::Render | Suite::All) {
        let (v, html) = render::run(quick, out, gl, assets)?;
        suites.insert("render".into(), v);
        report.push(html);
    }
    let results = json!({
        "schema": 1,
        "date": now_iso8601(),
        "quick": quick,
        "machine": machine(),
        "suites": suites,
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
