//! `fluorender components | measure | calc | colocalize`: read with `io`, compute with
//! `analysis`, write with `io`.

use super::UsageError;
use crate::analysis::calc::{self, CalcOp};
use crate::analysis::colocalize::{colocalize, ColocMethod, ColocOptions};
use crate::analysis::components::{components, ComponentOptions, Connectivity, Threshold};
use crate::analysis::growth::{self, GrowthParams};
use crate::analysis::rulers::{self, RulerSet};
use crate::analysis::stats::{self, StatsOptions};
use crate::assets::Assets;
use crate::cli::{
    CalcArgs, CalcOpArg, Cli, ColocalizeArgs, ComponentMethod, ComponentsArgs, MeasureArgs,
};
use crate::compute::{self, Backend};
use crate::io;
use crate::volume::Mask;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub(super) fn components_run(cli: &Cli, a: &ComponentsArgs, assets: &Assets) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let vol = a.volume.read()?;
    let mask = a.mask.as_deref().map(io::read_mask).transpose()?;
    if let Some(m) = &mask {
        if m.dims != vol.dims {
            return Err(UsageError(format!(
                "{}: mask dims {:?} differ from {}'s {:?}",
                a.mask.as_deref().unwrap_or(Path::new("")).display(),
                m.dims,
                a.volume.input.display(),
                vol.dims
            ))
            .into());
        }
    }
    let read_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    let (labeling, backend) = match a.method {
        ComponentMethod::Exact => {
            let t = a.threshold.unwrap_or(0.0);
            let opts = ComponentOptions {
                threshold: if a.normalized {
                    Threshold::Normalized(t)
                } else {
                    Threshold::Raw(t)
                },
                connectivity: Connectivity::from_neighbours(a.connectivity)
                    .map_err(|e| UsageError(e.to_string()))?,
                min_size: a.min_size,
                max_size: a.max_size,
            };
            let cl = if a.backend == Backend::Opencl {
                let cl = compute::open(cli.cl_device.as_deref(), assets)?;
                if cl.is_none() {
                    return Err(UsageError(
                        "--backend opencl: no OpenCL device (install pocl-opencl-icd, or use --backend rust)".into(),
                    )
                    .into());
                }
                cl
            } else {
                None
            };
            (
                components(&vol, mask.as_ref(), &opts, a.backend, cl.as_ref())?,
                json!(a.backend),
            )
        }
        ComponentMethod::Fluorender => {
            // FluoRender's threshold is normalized; a raw one is converted.
            let threshold = match (a.threshold, a.normalized) {
                (None, _) => 0.5,
                (Some(t), true) => t,
                (Some(t), false) => t / crate::analysis::components::raw_per_normalized(&vol),
            };
            let params = GrowthParams {
                iterations: (a.iterations > 0).then_some(a.iterations),
                threshold,
                min_size: a.min_size,
                max_size: a.max_size,
                ..Default::default()
            };
            if a.backend == Backend::Opencl {
                let Some(cl) = compute::open(cli.cl_device.as_deref(), assets)? else {
                    return Err(UsageError(
                        "--backend opencl: no OpenCL device (install pocl-opencl-icd, or use --backend rust)".into(),
                    )
                    .into());
                };
                (
                    growth::generate_opencl(&cl, &vol, mask.as_ref(), &params)?,
                    json!("opencl"),
                )
            } else {
                (
                    growth::generate(&vol, mask.as_ref(), &params)?,
                    json!("rust"),
                )
            }
        }
    };
    let label_ms = t1.elapsed().as_secs_f64() * 1e3;
    let rows = stats::analyze(
        &vol,
        &labeling.labels,
        labeling.count(),
        &StatsOptions { probe: a.probe },
    )?;
    stats::write_table(&a.csv, &rows)?;
    if let Some(p) = &a.labels {
        io::write_labels(p, &labeling.labels)?;
    }
    let total_ms = t0.elapsed().as_secs_f64() * 1e3;
    if a.json {
        let summary = json!({
            "input": a.volume.input.display().to_string(),
            "channel": a.volume.channel_or_first(),
            "time": a.volume.time,
            "dims": vol.dims,
            "method": format!("{:?}", a.method).to_lowercase(),
            "backend": backend,
            "connectivity": a.connectivity,
            "components": labeling.count(),
            "voxels": labeling.sizes.iter().sum::<u64>(),
            "csv": a.csv.display().to_string(),
            "labels": a.labels.as_ref().map(|p| p.display().to_string()),
            "read_ms": read_ms,
            "label_ms": label_ms,
            "total_ms": total_ms,
        });
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        eprintln!(
            "fluorender components: {} ({}×{}×{}): {} components, {} voxels, labelled in {:.1} ms; wrote {}{}",
            a.volume.input.display(),
            vol.dims[0],
            vol.dims[1],
            vol.dims[2],
            labeling.count(),
            labeling.sizes.iter().sum::<u64>(),
            label_ms,
            a.csv.display(),
            a.labels
                .as_ref()
                .map(|p| format!(" and {}", p.display()))
                .unwrap_or_default()
        );
    }
    Ok(())
}

pub(super) fn measure_run(a: &MeasureArgs) -> anyhow::Result<()> {
    let vol = a.volume.read()?;
    let set = RulerSet::read(&a.rulers)?;
    let measured: Vec<_> = set
        .rulers
        .iter()
        .map(|r| rulers::measure(&vol, r, set.voxel_points(r, vol.spacing)))
        .collect();
    let chart = a
        .chart
        .clone()
        .or_else(|| a.profile.as_ref().map(|p| p.with_extension("svg")));
    if a.profile.is_some() || a.chart.is_some() {
        let profiles: Vec<(String, Vec<rulers::ProfileSample>)> = measured
            .iter()
            .enumerate()
            .filter(|(_, m)| m.points_voxel.len() >= 2)
            .map(|(i, m)| {
                let name = if m.name.is_empty() {
                    format!("ruler{}", i + 1)
                } else {
                    m.name.clone()
                };
                (name, rulers::profile(&vol, &m.points_voxel))
            })
            .collect();
        if let Some(p) = &a.profile {
            rulers::write_profile_csv(p, &profiles)?;
        }
        if let Some(c) = &chart {
            rulers::write_profile_svg(c, &format!("{} profiles", vol.name), &vol.unit, &profiles)?;
        }
    }
    if a.json {
        let v = json!({
            "input": a.volume.input.display().to_string(),
            "spacing": vol.spacing,
            "unit": vol.unit,
            "rulers": measured,
            "profile": a.profile.as_ref().map(|p| p.display().to_string()),
            "chart": chart.as_ref().filter(|_| a.profile.is_some() || a.chart.is_some()).map(|p| p.display().to_string()),
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("name\tkind\tlength\tunit\tangle_deg\tpoints");
        for m in &measured {
            println!(
                "{}\t{:?}\t{}\t{}\t{}\t{}",
                m.name,
                m.kind,
                m.length,
                m.unit,
                m.angle_deg.map(|v| v.to_string()).unwrap_or_default(),
                m.points_text()
            );
        }
    }
    Ok(())
}

fn read_mask_operand(path: &Path, channel: usize) -> anyhow::Result<Mask> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if ext == "msk" {
        Ok(io::read_mask(path)?)
    } else {
        Ok(calc::mask_from_volume(&io::read_volume(
            path,
            Some(channel),
            None,
        )?))
    }
}

fn output_path(out: &Path, name: &str) -> PathBuf {
    if out.is_dir() {
        out.join(format!("{name}.tif"))
    } else {
        out.to_path_buf()
    }
}

pub(super) fn calc_run(a: &CalcArgs) -> anyhow::Result<()> {
    let va = io::read_volume(&a.a, Some(a.channel_a), None)?;
    let need_b = || {
        a.b.as_deref()
            .ok_or_else(|| UsageError(format!("calc {:?} needs a second operand B", a.op)))
    };
    let result = match a.op {
        CalcOpArg::Add | CalcOpArg::Sub | CalcOpArg::Div | CalcOpArg::And => {
            let op = match a.op {
                CalcOpArg::Add => CalcOp::Add,
                CalcOpArg::Sub => CalcOp::Sub,
                CalcOpArg::Div => CalcOp::Div,
                _ => CalcOp::And,
            };
            let vb = io::read_volume(need_b()?, Some(a.channel_b), None)?;
            calc::calculate(op, &va, &vb, None)?
        }
        CalcOpArg::Mask | CalcOpArg::Delete => {
            let m = read_mask_operand(need_b()?, a.channel_b)?;
            if m.dims != va.dims {
                return Err(UsageError(format!(
                    "calc {:?}: mask dims {:?} differ from {}'s {:?}",
                    a.op,
                    m.dims,
                    a.a.display(),
                    va.dims
                ))
                .into());
            }
            if a.op == CalcOpArg::Mask {
                calc::apply_mask(&va, &m)?
            } else {
                calc::apply_inverted_mask(&va, &m)?
            }
        }
        CalcOpArg::Fill => {
            if a.b.is_some() {
                return Err(UsageError("calc fill takes one operand".into()).into());
            }
            calc::fill_holes(&va, a.threshold)
        }
    };
    let out = output_path(&a.output, &result.name);
    io::write_volume(&out, &result)?;
    eprintln!(
        "fluorender calc {:?}: {} ({}×{}×{}, {:?}) → {}",
        a.op,
        result.name,
        result.dims[0],
        result.dims[1],
        result.dims[2],
        result.voxels.sample_type(),
        out.display()
    );
    Ok(())
}

pub(super) fn colocalize_run(a: &ColocalizeArgs) -> anyhow::Result<()> {
    let mut vols = Vec::new();
    for s in &a.inputs {
        // FILE:C, unless the whole string is an existing file.
        let (path, channel) = match s.rsplit_once(':') {
            Some((p, c)) if !Path::new(s).exists() => (
                PathBuf::from(p),
                c.parse::<usize>().map_err(|_| {
                    UsageError(format!("{s:?}: channel after ':' must be a number"))
                })?,
            ),
            _ => (PathBuf::from(s), 0),
        };
        vols.push(io::read_volume(&path, Some(channel), None)?);
    }
    let method = ColocMethod::from_id(a.method).map_err(|e| UsageError(e.to_string()))?;
    let mut thresholds = Vec::new();
    for r in &a.range {
        let v: Vec<f64> = r
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| UsageError(format!("--range {r:?}: use LOW,HIGH")))?;
        match v.as_slice() {
            [lo, hi] => thresholds.push((*lo, *hi)),
            _ => return Err(UsageError(format!("--range {r:?}: use LOW,HIGH")).into()),
        }
    }
    let refs: Vec<&crate::volume::Volume> = vols.iter().collect();
    let opts = ColocOptions {
        method,
        int_weighted: !a.count,
        thresholds,
        ratio: a.ratio,
        physical: false,
    };
    let masks = a
        .mask
        .iter()
        .map(|p| io::read_mask(p))
        .collect::<Result<Vec<Mask>, _>>()?;
    if !masks.is_empty() && masks.len() != vols.len() {
        return Err(UsageError(format!(
            "--mask given {} times for {} channels: give one per channel or none",
            masks.len(),
            vols.len()
        ))
        .into());
    }
    let mask_refs: Vec<&Mask> = masks.iter().collect();
    let m = colocalize(
        &refs,
        (!mask_refs.is_empty()).then_some(mask_refs.as_slice()),
        &opts,
    )?;
    if a.json {
        let names: Vec<&str> = vols.iter().map(|v| v.name.as_str()).collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "method": a.method, "weighted": !a.count,
                "ratio": a.ratio, "channels": names, "matrix": m }))?
        );
    } else {
        let titles: Vec<String> = vols
            .iter()
            .enumerate()
            .map(|(i, v)| format!("{}: {}", i + 1, v.name))
            .collect();
        println!("{}", titles.join("\t"));
        for row in &m {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.6}")).collect();
            println!("{}", cells.join("\t"));
        }
    }
    Ok(())
}
