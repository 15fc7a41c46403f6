//! Render suite: frame time against channel count (full frame and first progressive frame),
//! image error against sample rate and ms per frame, and the renderer's samples per second
//! against a trivial shader's (the GL device's fill ceiling), and empty-space clipping on and off
//! (1, 8, 32 channels), all in one run.

use super::html_table;
use crate::assets::Assets;
use crate::chart::{line_chart, Scale, Series};
use crate::gpu::{Blend, Framebuffer, GlBackend, GpuContext, Program, VertexArray};
use crate::render::volume_renderer::{FrameStats, RendererSettings, VolumeRenderer};
use crate::scene::Scene;
use crate::volume::demo::DemoAtlas;
use serde_json::{json, Value};
use std::path::Path;
use std::time::{Duration, Instant};

fn frame(gpu: &GpuContext, r: &mut VolumeRenderer, scene: &Scene) -> anyhow::Result<FrameStats> {
    Ok(r.render(gpu, scene)?)
}

/// Fragments per second of a constant-colour shader with additive blending into RGBA32F.
fn fill_ceiling(gpu: &GpuContext, assets: &Assets, size: u32) -> anyhow::Result<f64> {
    let p = Program::from_assets(
        gpu.gl(),
        assets,
        "util/fullscreen.vert",
        "util/fill.frag",
        &[],
    )?;
    let fb = Framebuffer::new_rgba32f(gpu.gl(), size, size, "fill ceiling")?;
    let vao = VertexArray::empty(gpu.gl())?;
    fb.bind();
    gpu.set_blend(Some(Blend::ADD));
    p.use_program();
    p.set_vec4("u_value", [0.001, 0.001, 0.001, 0.001]);
    p.set_vec2("u_ramp", [0.0, 0.0]);
    p.set_vec2("u_size", [size as f32, size as f32]);
    vao.draw(glow::TRIANGLES, 0, 3);
    gpu.finish();
    let passes = 64;
    let t = Instant::now();
    for _ in 0..passes {
        vao.draw(glow::TRIANGLES, 0, 3);
    }
    gpu.finish();
    Ok(passes as f64 * (size as f64).powi(2) / t.elapsed().as_secs_f64())
}

fn rms_and_max(a: &[f32], b: &[f32]) -> (f64, f64) {
    let mut s = 0.0;
    let mut m = 0.0f64;
    let mut n = 0usize;
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for c in 0..3 {
            let d = (pa[c] - pb[c]) as f64;
            s += d * d;
            m = m.max(d.abs());
            n += 1;
        }
    }
    ((s / n.max(1) as f64).sqrt(), m)
}

/// Runs the suite; returns its JSON and an HTML section.
pub fn run(
    quick: bool,
    out: &Path,
    gl: GlBackend,
    assets: &Assets,
    python: &Path,
) -> anyhow::Result<(Value, String)> {
    let gpu = GpuContext::headless(gl)?;
    let size: u32 = if quick { 128 } else { 512 };
    let counts: Vec<usize> = if quick {
        vec![1, 8]
    } else {
        vec![1, 8, 32, 96, 128]
    };
    let rates: Vec<f64> = if quick {
        vec![0.5, 1.0, 2.0]
    } else {
        vec![0.25, 0.5, 1.0, 2.0, 4.0]
    };
    let ref_rate = if quick { 4.0 } else { 8.0 };
    let settings = RendererSettings {
        brick_size: 64,
        ..RendererSettings::default()
    };
    let budget = Duration::from_millis(100);

    // 1. Frame time against channel count.
    let mut rows = Vec::new();
    let mut full_pts = Vec::new();
    let mut first_pts = Vec::new();
    let mut sample_rates = Vec::new();
    let mut vtk_pts = Vec::new();
    let scratch = out.join("peer-scratch");
    std::fs::create_dir_all(&scratch)?;
    for &n in &counts {
        // VTK on the same channels (their occupied boxes), same image size, same GL device.
        let vtk = if n <= 32 {
            let manifest = super::peers::write_demo_manifest(&scratch, n)?;
            super::peers::run(
                python,
                &scratch,
                "vtk-render",
                &[manifest, size.to_string()],
            )
        } else {
            json!({ "missing": "not run above 32 channels (input files)" })
        };
        if let Some(ms) = vtk["ms"].as_f64() {
            vtk_pts.push((n as f64, ms));
        }
        let atlas = DemoAtlas {
            channels: n,
            ..DemoAtlas::default()
        };
        let scene = Scene::demo(&atlas);
        let mut r = VolumeRenderer::new(&gpu, assets, size, size, settings)?;
        let cold = frame(&gpu, &mut r, &scene)?;
        let warm = frame(&gpu, &mut r, &scene)?;
        r.restart();
        let first = r.render_progressive(&gpu, &scene, Some(budget))?;
        let samples_per_s = warm.fragments as f64 / (warm.ms / 1e3);
        sample_rates.push(samples_per_s);
        full_pts.push((n as f64, warm.ms));
        first_pts.push((n as f64, first.ms));
        rows.push(json!({
            "channels": n,
            "cold_ms": cold.ms,
            "full_ms": warm.ms,
            "first_progressive_ms": first.ms,
            "first_progressive_done": first.done,
            "bricks_drawn": warm.bricks_drawn,
            "bricks_empty": warm.bricks_empty,
            "slices": warm.slices,
            "fragments": warm.fragments,
            "samples_per_s": samples_per_s,
            "texture_mb": warm.pool.peak_bytes as f64 / 1e6,
            "vtk_ms_over_ours": vtk["ms"].as_f64().map(|m| m / warm.ms),
            "peer_vtk": vtk,
        }));
    }
    let _ = std::fs::remove_dir_all(&scratch);
    line_chart(
        &out.join("render_channels.svg"),
        &format!("Frame time vs channels ({size}², demo atlas 256×256×128)"),
        ("channels", Scale::Log),
        ("ms", Scale::Log),
        &[
            Series {
                name: "full frame".into(),
                points: full_pts,
            },
            Series {
                name: format!("first progressive frame ({} ms budget)", budget.as_millis()),
                points: first_pts,
            },
            Series {
                name: "VTK vtkSmartVolumeMapper (same channels, same device)".into(),
                points: vtk_pts,
            },
        ],
    )?;

    // 2. Error against sample rate, against ms.
    let scene8 = Scene::demo(&DemoAtlas {
        channels: 8,
        ..DemoAtlas::default()
    });
    let with_rate = |rate: f64| {
        let mut s = scene8.clone();
        for c in &mut s.channels {
            c.settings.sample_rate = rate;
        }
        s
    };
    let mut r = VolumeRenderer::new(&gpu, assets, size, size, settings)?;
    frame(&gpu, &mut r, &with_rate(ref_rate))?;
    let reference = r.base().read_rgba_f32();
    let mut err_rows = Vec::new();
    let mut err_pts = Vec::new();
    for &rate in &rates {
        let s = with_rate(rate);
        frame(&gpu, &mut r, &s)?; // warm
        let st = frame(&gpu, &mut r, &s)?;
        let (rms, max) = rms_and_max(&r.base().read_rgba_f32(), &reference);
        err_pts.push((st.ms, rms));
        err_rows.push(json!({"sample_rate": rate, "ms": st.ms, "rms_error": rms, "max_error": max, "slices": st.slices}));
    }
    line_chart(
        &out.join("render_error_vs_ms.svg"),
        &format!(
            "Image error vs frame time across sample rates (8 channels, reference rate {ref_rate})"
        ),
        ("ms per frame", Scale::Log),
        ("RMS error vs reference", Scale::Log),
        &[Series {
            name: "sample rate ".to_string()
                + &rates
                    .iter()
                    .map(|r| r.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
            points: err_pts,
        }],
    )?;

    // 3. What the optional stages cost on the same 8 channels (one warm frame each): noise
    // reduction (blend buffer at the denoise size + Lanczos/bicubic pass), display scaling
    // z × 2 (more slices through a deeper box), colormap projection 10 (a second texture
    // lookup; the demo has one time point, so t − 1 is t and no extra brick is uploaded).
    type Variant = (&'static str, fn(&mut crate::scene::ChannelSettings));
    let variants: [Variant; 4] = [
        ("plain", |_| {}),
        ("noise reduction", |c| c.noise_reduction = true),
        ("scaling z ×2", |c| c.scaling = [1.0, 1.0, 2.0]),
        ("colormap projection 10", |c| {
            c.main_mode = crate::scene::ColorMode::Colormap;
            c.colormap_proj = 10;
        }),
    ];
    let mut feature_rows = Vec::new();
    let mut plain_ms = f64::NAN;
    for (name, f) in variants {
        let mut s = scene8.clone();
        for c in &mut s.channels {
            f(&mut c.settings);
        }
        let mut r = VolumeRenderer::new(&gpu, assets, size, size, settings)?;
        frame(&gpu, &mut r, &s)?;
        let st = frame(&gpu, &mut r, &s)?;
        if name == "plain" {
            plain_ms = st.ms;
        }
        feature_rows.push(json!({
            "feature": name,
            "ms": st.ms,
            "ms_over_plain": st.ms / plain_ms,
            "slices": st.slices,
            "fragments": st.fragments,
        }));
    }

    // 4. Empty-space clipping on and off, side by side on the same channels (warm frames).
    let mut clip_rows = Vec::new();
    let (mut on_pts, mut off_pts) = (Vec::new(), Vec::new());
    for n in [1usize, 8, 32] {
        let scene = Scene::demo(&DemoAtlas {
            channels: n,
            ..DemoAtlas::default()
        });
        let measure = |clip: bool| -> anyhow::Result<FrameStats> {
            let s = RendererSettings {
                empty_space_clip: clip,
                ..settings
            };
            let mut r = VolumeRenderer::new(&gpu, assets, size, size, s)?;
            frame(&gpu, &mut r, &scene)?;
            frame(&gpu, &mut r, &scene)
        };
        let off = measure(false)?;
        let on = measure(true)?;
        off_pts.push((n as f64, off.ms));
        on_pts.push((n as f64, on.ms));
        clip_rows.push(json!({
            "channels": n,
            "ms_clipped": on.ms,
            "ms_full": off.ms,
            "ms_full_over_clipped": off.ms / on.ms.max(1e-9),
            "fragments_clipped": on.fragments,
            "fragments_full": off.fragments,
            "fragments_full_over_clipped": off.fragments as f64 / on.fragments.max(1) as f64,
            "bricks_drawn": on.bricks_drawn,
            "bricks_clipped": on.bricks_clipped,
            "bricks_empty": on.bricks_empty,
        }));
    }
    line_chart(
        &out.join("render_empty_space.svg"),
        &format!(
            "Empty-space clipping: frame time vs channels ({size}², bricks of {})",
            settings.brick_size
        ),
        ("channels", Scale::Log),
        ("ms", Scale::Log),
        &[
            Series {
                name: "slices cut to occupied boxes (default)".into(),
                points: on_pts,
            },
            Series {
                name: "whole bricks".into(),
                points: off_pts,
            },
        ],
    )?;

    // 5. Samples per second against the fill ceiling.
    let ceiling = fill_ceiling(&gpu, assets, size)?;
    let best = sample_rates.iter().copied().fold(0.0, f64::max);
    let v = json!({
        "gl_renderer": gpu.info.renderer,
        "gl_version": gpu.info.version,
        "gl_backend": gl.name(),
        "image_size": size,
        "brick_size": settings.brick_size,
        "channels": rows,
        "sample_rate_error": err_rows,
        "features": feature_rows,
        "empty_space_clip": clip_rows,
        "reference_sample_rate": ref_rate,
        "fill_ceiling_fragments_per_s": ceiling,
        "best_samples_per_s": best,
        "fraction_of_ceiling": best / ceiling,
        "units": {"ms": "milliseconds", "samples_per_s": "slice fragments shaded per second", "error": "RGB in [0,1]"},
    });
    let table_rows: Vec<Vec<String>> = v["channels"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|r| {
                    vec![
                        r["channels"].to_string(),
                        format!("{:.0}", r["full_ms"].as_f64().unwrap_or(0.0)),
                        format!("{:.0}", r["first_progressive_ms"].as_f64().unwrap_or(0.0)),
                        r["bricks_drawn"].to_string(),
                        r["bricks_empty"].to_string(),
                        format!("{:.1}", r["samples_per_s"].as_f64().unwrap_or(0.0) / 1e6),
                    ]
                })
                .collect()
        })
        .unwrap_or_default();
    let table = html_table(
        &[
            "channels",
            "full frame ms",
            "first progressive ms",
            "bricks",
            "empty skipped",
            "M samples/s",
        ],
        &table_rows,
    );
    let feature_cells: Vec<Vec<String>> = v["features"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|r| {
                    vec![
                        r["feature"].as_str().unwrap_or("").to_string(),
                        format!("{:.0}", r["ms"].as_f64().unwrap_or(0.0)),
                        format!("{:.2}", r["ms_over_plain"].as_f64().unwrap_or(0.0)),
                        r["slices"].to_string(),
                    ]
                })
                .collect()
        })
        .unwrap_or_default();
    let feature_table = html_table(
        &["8 channels with", "ms", "× plain", "slices"],
        &feature_cells,
    );
    let clip_cells: Vec<Vec<String>> = v["empty_space_clip"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|r| {
                    let f = |k: &str, d: usize| format!("{:.*}", d, r[k].as_f64().unwrap_or(0.0));
                    vec![
                        r["channels"].to_string(),
                        f("ms_full", 0),
                        f("ms_clipped", 0),
                        f("ms_full_over_clipped", 2),
                        f("fragments_full_over_clipped", 2),
                    ]
                })
                .collect()
        })
        .unwrap_or_default();
    let clip_table = html_table(
        &[
            "channels",
            "whole bricks ms",
            "clipped ms",
            "× faster",
            "× fewer fragments",
        ],
        &clip_cells,
    );
    let html = format!(
        "<h2>Renderer</h2><p>{} ({}), {size}² image, bricks of {}. Fill ceiling (constant shader, additive \
         RGBA32F): {:.0} M fragments/s; the renderer reaches {:.0} M samples/s ({:.0} %).</p>{table}\
         <p><img src=render_channels.svg></p><p><img src=render_error_vs_ms.svg></p>\
         <h3>Optional stages</h3>{feature_table}\
         <h3>Empty-space clipping</h3>{clip_table}<p><img src=render_empty_space.svg></p>",
        gpu.info.renderer,
        gl.name(),
        settings.brick_size,
        ceiling / 1e6,
        best / 1e6,
        100.0 * best / ceiling
    );
    Ok((v, html))
}
