//! `fluorender info FILE... [--json] [--header-only]`.

use crate::cli::InfoArgs;
use crate::io;
use crate::volume::histogram::value_range;
use serde_json::{json, Value};
use std::path::Path;

/// The JSON layout version of `info --json` (bumped only when a field changes meaning or goes).
pub const SCHEMA: u32 = 1;

/// One file's description (see README for the layout).
pub fn describe(path: &Path, header_only: bool) -> Result<Value, io::IoError> {
    let ds = io::open(path)?;
    let info = &ds.info;
    let first = info.channels.first();
    let mut channels = Vec::new();
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for ch in &info.channels {
        let mut range = Value::Null;
        let mut max_value = ch.max_value;
        if !header_only {
            let (mut clo, mut chi) = (f64::INFINITY, f64::NEG_INFINITY);
            for t in 0..info.time_points {
                let v = ds.read(ch.index, t)?;
                let (a, b) = value_range(&v.voxels);
                clo = clo.min(a);
                chi = chi.max(b);
                if t == 0 {
                    max_value = Some(v.max_value);
                }
            }
            lo = lo.min(clo);
            hi = hi.max(chi);
            range = json!([clo, chi]);
        }
        channels.push(json!({
            "index": ch.index,
            "name": ch.name,
            "label": ch.label,
            "max_value": max_value,
            "scalar_scale": max_value.map(|m| ch.scalar_scale(m)),
            "value_range": range,
        }));
    }
    Ok(json!({
        "path": path.display().to_string(),
        "ok": true,
        "error": null,
        "format": info.format,
        "dims": first.map(|c| c.dims),
        "channels": info.channels.len(),
        "time_points": info.time_points,
        "sample_type": first.map(|c| c.sample_type),
        "spacing": first.map(|c| c.spacing),
        "unit": first.map(|c| c.unit.clone()),
        "bytes_per_channel": first.map(|c| c.bytes()),
        "value_range": if header_only || !lo.is_finite() { Value::Null } else { json!([lo, hi]) },
        "channel_info": channels,
        "sequence": info.sequence.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    }))
}

fn text(d: &Value) -> String {
    let num = |v: &Value| v.as_f64().map_or("?".to_string(), |x| format!("{x}"));
    let dims = d["dims"]
        .as_array()
        .map(|a| a.iter().map(num).collect::<Vec<_>>().join("×"))
        .unwrap_or_default();
    let sp = d["spacing"]
        .as_array()
        .map(|a| a.iter().map(num).collect::<Vec<_>>().join(" × "))
        .unwrap_or_default();
    let range = |v: &Value| match v.as_array() {
        Some(a) if a.len() == 2 => format!("{}..{}", num(&a[0]), num(&a[1])),
        _ => "not read".into(),
    };
    let mut s = format!(
        "{}: {}, {}, {} channel(s), {} time point(s), {}, spacing {} {}, range {}\n",
        d["path"].as_str().unwrap_or(""),
        d["format"].as_str().unwrap_or(""),
        dims,
        d["channels"],
        d["time_points"],
        d["sample_type"].as_str().unwrap_or(""),
        sp,
        d["unit"].as_str().unwrap_or(""),
        range(&d["value_range"]),
    );
    for c in d["channel_info"].as_array().into_iter().flatten() {
        s += &format!(
            "  channel {} {:?}{} max_value {} range {}\n",
            c["index"],
            c["name"].as_str().unwrap_or(""),
            c["label"]
                .as_str()
                .map(|l| format!(" ({l})"))
                .unwrap_or_default(),
            num(&c["max_value"]),
            range(&c["value_range"]),
        );
    }
    s
}

pub(super) fn run(args: &InfoArgs) -> anyhow::Result<()> {
    let mut files = Vec::new();
    let mut failed = Vec::new();
    for p in &args.files {
        match describe(p, args.header_only) {
            Ok(d) => {
                if !args.json {
                    print!("{}", text(&d));
                }
                files.push(d);
            }
            Err(e) => {
                // With one file the final error line says it all.
                if !args.json && args.files.len() > 1 {
                    eprintln!("error: {e}");
                }
                files.push(
                    json!({ "path": p.display().to_string(), "ok": false, "error": e.to_string() }),
                );
                failed.push(e.to_string());
            }
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "schema": SCHEMA, "files": files }))?
        );
    }
    match failed.len() {
        0 => Ok(()),
        1 => anyhow::bail!("{}", failed[0]),
        n => anyhow::bail!(
            "{n} of {} files could not be read; first: {}",
            args.files.len(),
            failed[0]
        ),
    }
}
