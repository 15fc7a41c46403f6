//! `fluorender project-info P.vrp [--json]`, `fluorender project-save IN.vrp -o OUT.vrp`, and
//! `.vrp` inputs of `fluorender info`.

use crate::cli::{InfoArgs, ProjectInfoArgs, ProjectSaveArgs};
use crate::project::{self, Layer, Project};
use serde_json::{json, Value};
use std::path::Path;

/// The JSON layout version of `project-info --json`.
pub const SCHEMA: u32 = 1;

/// A project's description as JSON: version, settings, volumes (settings, paths as written and
/// resolved, where they were searched, dims from the file header), layers, view, warnings.
pub fn describe(p: &Project) -> Value {
    let volumes: Vec<Value> = p
        .volumes
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let dims = v.resolved.as_deref().and_then(|r| {
                crate::io::open(r)
                    .ok()
                    .and_then(|ds| ds.info.channels.get(v.cur_chan).map(|c| c.dims))
            });
            json!({
                "index": i,
                "name": v.name,
                "path": v.path,
                "resolved": v.resolved.as_ref().map(|r| r.display().to_string()),
                "found": v.resolved.is_some(),
                "searched": v.searched,
                "cur_chan": v.cur_chan,
                "cur_time": v.cur_time,
                "dims": dims,
                "spacing": v.spacing,
                "settings": v.scene_settings(),
            })
        })
        .collect();
    let layers: Vec<Value> = p
        .view
        .layers
        .iter()
        .map(|l| match l {
            Layer::Volume(n) => json!({ "type": "volume", "name": n }),
            Layer::Group(g) => json!({
                "type": "group", "name": g.name, "visible": g.visible, "mix": g.mix,
                "volumes": g.volumes, "tone": g.tone,
            }),
        })
        .collect();
    let rulers: Vec<Value> = p
        .view
        .rulers
        .iter()
        .map(|r| {
            json!({
                "name": r.name, "type": r.mode, "points": r.points(),
                "branches": r.branches.len(), "length": project::rulers::length(r),
            })
        })
        .collect();
    json!({
        "path": p.file.display().to_string(),
        "ok": true,
        "format": "fluorender-project",
        "container": p.container,
        "version": p.version,
        "settings": p.settings,
        "volumes": volumes,
        "layers": layers,
        "rulers": rulers,
        "view": {
            "mix": p.view.mix,
            "background": p.view.background,
            "tone": p.view.tone,
            "fog": p.view.fog,
            "camera": p.view.camera,
            "rotation": p.view.rotation,
            "overlays": p.view.overlays,
        },
        "unknown_keys": p.unknown.len(),
        "warnings": p.warnings,
    })
}

fn text(d: &Value) -> String {
    let mut s = format!(
        "{}: FluoRender project ({}, version {}.{}), {} volume(s), {} layer(s), view mix {}\n",
        d["path"].as_str().unwrap_or(""),
        d["container"].as_str().unwrap_or(""),
        d["version"]["major"],
        d["version"]["minor"]
            .as_f64()
            .map_or("?".into(), |m| format!("{m}")),
        d["volumes"].as_array().map_or(0, Vec::len),
        d["layers"].as_array().map_or(0, Vec::len),
        d["view"]["mix"].as_str().unwrap_or(""),
    );
    for v in d["volumes"].as_array().into_iter().flatten() {
        s += &format!(
            "  volume {} {:?}: {} -> {}\n",
            v["index"],
            v["name"].as_str().unwrap_or(""),
            v["path"].as_str().unwrap_or(""),
            v["resolved"].as_str().unwrap_or("NOT FOUND"),
        );
    }
    for r in d["rulers"].as_array().into_iter().flatten() {
        s += &format!(
            "  ruler {:?} (type {}): {} point(s), length {} (world units)\n",
            r["name"].as_str().unwrap_or(""),
            r["type"],
            r["points"].as_array().map_or(0, Vec::len),
            r["length"],
        );
    }
    for w in d["warnings"].as_array().into_iter().flatten() {
        s += &format!("  warning: {}\n", w.as_str().unwrap_or(""));
    }
    s
}

fn describe_file(path: &Path) -> Result<Value, project::ProjectError> {
    project::open(path).map(|p| describe(&p))
}

fn print_all(
    files: &[std::path::PathBuf],
    json: bool,
    header_only: bool,
    schema: u32,
) -> anyhow::Result<()> {
    let mut out = Vec::new();
    let mut failed = Vec::new();
    for f in files {
        let r: Result<Value, String> = if crate::project::is_project_file(f) {
            describe_file(f).map_err(|e| e.to_string())
        } else {
            super::info_cmd::describe(f, header_only).map_err(|e| e.to_string())
        };
        match r {
            Ok(d) => {
                if !json {
                    if d["format"] == "fluorender-project" {
                        print!("{}", text(&d));
                    } else {
                        println!("{}", serde_json::to_string_pretty(&d)?);
                    }
                }
                out.push(d);
            }
            Err(e) => {
                if !json {
                    eprintln!("error: {e}");
                }
                out.push(json!({ "path": f.display().to_string(), "ok": false, "error": e }));
                failed.push(e);
            }
        }
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "schema": schema, "files": out }))?
        );
    }
    match failed.len() {
        0 => Ok(()),
        n => anyhow::bail!(
            "{n} of {} files could not be read; first: {}",
            files.len(),
            failed[0]
        ),
    }
}

pub(super) fn info(a: &ProjectInfoArgs) -> anyhow::Result<()> {
    print_all(&a.files, a.json, false, SCHEMA)
}

/// `info` with at least one `.vrp`: projects described here, volume files by `info`'s code.
pub(super) fn info_mixed(a: &InfoArgs) -> anyhow::Result<()> {
    print_all(&a.files, a.json, a.header_only, super::info_cmd::SCHEMA)
}

pub(super) fn save(a: &ProjectSaveArgs) -> anyhow::Result<()> {
    let p = project::open(&a.input)?;
    for w in &p.warnings {
        eprintln!("warning: {w}");
    }
    for v in p.volumes.iter().filter(|v| v.resolved.is_none()) {
        eprintln!(
            "warning: volume {:?}: data file {:?} not found (searched: {}); its path is written as it was",
            v.name,
            v.path,
            v.searched.join(", ")
        );
    }
    p.save(&a.output)?;
    println!(
        "wrote {} (FluoRender 2.34 XML, {} volume(s))",
        a.output.display(),
        p.volumes.len()
    );
    Ok(())
}
