//! `fluorender segment`: a stroke script on a view of a channel → mask (+ extract/delete).

use super::UsageError;
use crate::assets::Assets;
use crate::cli::{Cli, RenderArgs, SegmentArgs};
use crate::compute::Backend;
use crate::scene::Scene;
use crate::segment::script::{self, Step};
use crate::segment::{Selector, ViewSpec};
use crate::volume::Volume;
use anyhow::Context as _;
use serde_json::{json, Value};
use std::sync::Arc;
use std::time::Instant;

/// The scene exactly as `render` builds it from the same inputs and view flags (lazy channel
/// sources, FluoRender's default colours), and the full voxels of the channel to segment.
fn load(args: &SegmentArgs) -> anyhow::Result<(Scene, Volume)> {
    if args.inputs.is_empty() && args.demo.is_none() {
        return Err(UsageError("nothing to segment: give INPUT files or --demo".into()).into());
    }
    let mut r = view_flags(args)?;
    r.inputs = args.inputs.clone();
    r.demo = args.demo;
    r.time = args.time;
    let scene = super::render_cmd::build_scene(&r)?;
    let Some(ch) = scene.channels.get(args.channel) else {
        return Err(UsageError(format!(
            "--channel {}: the scene has {} channel(s)",
            args.channel,
            scene.channels.len()
        ))
        .into());
    };
    let vol = ch.to_volume();
    Ok((scene, vol))
}

/// `render`'s arguments with every default and the segment view flags, for
/// [`super::render_cmd::build_scene`].
fn view_flags(args: &SegmentArgs) -> anyhow::Result<RenderArgs> {
    use clap::{Args as _, FromArgMatches as _};
    let cmd = RenderArgs::augment_args(clap::Command::new("segment-view"));
    let m = cmd.try_get_matches_from(["segment-view"])?;
    let mut r = RenderArgs::from_arg_matches(&m)?;
    r.size = args.size;
    r.rotate = args.rotate;
    r.zoom = args.zoom;
    r.persp = args.persp;
    r.gamma = args.gamma;
    Ok(r)
}

pub(super) fn run(cli: &Cli, args: &SegmentArgs, assets: &Assets) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let text = std::fs::read_to_string(&args.strokes)
        .with_context(|| format!("cannot read the stroke script {}", args.strokes.display()))?;
    let steps = script::parse(&args.strokes.display().to_string(), &text)?;
    let (scene, vol) = load(args)?;
    let load_ms = t0.elapsed().as_secs_f64() * 1e3;
    let settings = scene.channels[args.channel].settings.clone();
    let vol = Arc::new(vol);
    let mut sel = Selector::new(vol.clone(), settings);
    let backend = args.backend.unwrap_or(Backend::Rust);
    let mut device = Value::Null;
    if backend == Backend::Opencl {
        let cl = crate::compute::open(cli.cl_device.as_deref(), assets)?
            .context("--backend opencl: no OpenCL device found (install pocl-opencl-icd, or use --backend rust)")?;
        device = json!(cl.device.info.label());
        sel.use_opencl(cl)?;
    }
    if let Some(m) = &args.mask {
        let mask = crate::io::read_mask(m)?;
        sel.set_mask(mask)?;
    }
    let view = ViewSpec {
        camera: scene.camera.clone(),
        width: args.size.0,
        height: args.size.1,
    };
    let t1 = Instant::now();
    let mut reports = Vec::new();
    for step in &steps {
        match step {
            Step::Undo => {
                let b = sel.undo();
                reports.push(json!({ "op": "undo", "dirty_box": b }));
            }
            Step::Redo => {
                let b = sel.redo();
                reports.push(json!({ "op": "redo", "dirty_box": b }));
            }
            Step::Stroke {
                stroke,
                params,
                auto,
            } => {
                sel.params = *params;
                let auto_value = match auto {
                    Some(rule) => Some(sel.auto_threshold(*rule, &view, stroke)?),
                    None => None,
                };
                let r = sel.apply(&view, stroke)?;
                let mut v = serde_json::to_value(&r)?;
                v["op"] = json!("stroke");
                v["threshold"] = json!(r.params.scl_translate);
                v["auto_threshold"] =
                    json!(auto.map(|a| json!({ "rule": a, "value": auto_value })));
                reports.push(v);
            }
        }
    }
    let strokes_ms = t1.elapsed().as_secs_f64() * 1e3;
    let t2 = Instant::now();
    crate::io::write_mask(&args.output, &sel.mask, vol.spacing)?;
    if let Some(p) = &args.extract {
        crate::io::write_volume(p, &crate::segment::extract_selection(&vol, &sel.mask)?)?;
    }
    if let Some(p) = &args.delete {
        crate::io::write_volume(p, &crate::segment::delete_selection(&vol, &sel.mask)?)?;
    }
    let write_ms = t2.elapsed().as_secs_f64() * 1e3;
    let last_threshold = reports
        .iter()
        .rev()
        .find_map(|r| r.get("threshold").cloned())
        .unwrap_or(Value::Null);
    let summary = json!({
        "channel": { "index": args.channel, "name": vol.name, "dims": vol.dims,
                     "sample_type": vol.voxels.sample_type(), "max_value": vol.max_value },
        "backend": sel.backend(),
        "cl_device": device,
        "view": { "size": [args.size.0, args.size.1], "rotate": args.rotate, "zoom": args.zoom,
                  "persp": args.persp },
        "steps": reports,
        "selected_voxels": sel.mask.selected(),
        "threshold_used": last_threshold,
        "undo_steps": sel.history.undo_len(),
        "ms": { "load": load_ms, "strokes": strokes_ms, "write": write_ms,
                "total": t0.elapsed().as_secs_f64() * 1e3 },
        "output": args.output.display().to_string(),
        "extract": args.extract.as_ref().map(|p| p.display().to_string()),
        "delete": args.delete.as_ref().map(|p| p.display().to_string()),
    });
    println!("{}", serde_json::to_string_pretty(&summary)?);
    Ok(())
}
