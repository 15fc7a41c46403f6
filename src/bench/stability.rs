//! "Where the method fails": edge cases run on purpose, each with its observed outcome, for the
//! stability table of the report. None may crash; `ok` says whether the behaviour is the
//! documented one.

use crate::assets::Assets;
use crate::gpu::GpuContext;
use crate::render::volume_renderer::{RendererSettings, VolumeRenderer};
use crate::scene::{ChannelSettings, Scene, SceneChannel};
use crate::volume::{Volume, Voxels};
use serde::Serialize;
use std::sync::Arc;

/// One case.
#[derive(Clone, Debug, Serialize)]
pub struct StabilityRow {
    /// Which part: `render`, `filters`, `brush`, ...
    pub suite: String,
    /// What was tried.
    pub case: String,
    /// What happened.
    pub outcome: String,
    /// Whether that is the documented behaviour.
    pub ok: bool,
}

fn scene_of(vol: Volume) -> Scene {
    Scene::new(vec![SceneChannel {
        name: vol.name.clone(),
        source: Arc::new(vol),
        settings: ChannelSettings::default(),
    }])
}

fn ball(n: u32) -> Volume {
    let c = n as f64 / 2.0;
    let v = (0..n * n * n)
        .map(|i| {
            let (x, y, z) = ((i % n) as f64, ((i / n) % n) as f64, (i / n / n) as f64);
            let d = ((x + 0.5 - c).powi(2) + (y + 0.5 - c).powi(2) + (z + 0.5 - c).powi(2)).sqrt();
            if d < c * 0.6 {
                200u8
            } else {
                0
            }
        })
        .collect();
    Volume::new("ball", [n, n, n], Voxels::U8(v)).unwrap_or_else(|_| unreachable_volume())
}

fn unreachable_volume() -> Volume {
    // `ball` always passes matching dims; keep a valid fallback rather than a panic.
    Volume {
        name: "empty".into(),
        dims: [1, 1, 1],
        spacing: [1.0; 3],
        unit: String::new(),
        voxels: Voxels::U8(vec![0]),
        max_value: 255.0,
    }
}

/// Renders `scene` at 48² and describes the result.
fn attempt(
    gpu: &GpuContext,
    assets: &Assets,
    scene: &Scene,
    settings: RendererSettings,
) -> Result<(f32, bool), String> {
    let mut r = VolumeRenderer::new(gpu, assets, 48, 48, settings).map_err(|e| e.to_string())?;
    let st = r.render(gpu, scene).map_err(|e| e.to_string())?;
    let px = r.base().read_rgba_f32();
    let max = px
        .chunks_exact(4)
        .map(|p| p[0].max(p[1]).max(p[2]))
        .fold(0.0f32, f32::max);
    let finite = px.iter().all(|v| v.is_finite());
    Ok((if finite { max } else { f32::NAN }, st.done))
}

/// The renderer's edge cases.
pub fn render_cases(gpu: &GpuContext, assets: &Assets) -> Vec<StabilityRow> {
    let mut rows = Vec::new();
    let mut push = |case: &str,
                    result: Result<(f32, bool), String>,
                    expect: &dyn Fn(f32) -> bool,
                    what: &str| {
        let (outcome, ok) = match result {
            Ok((max, done)) => (
                format!("completed={done}, brightest pixel {max:.3}"),
                done && !max.is_nan() && expect(max),
            ),
            Err(e) => (format!("error: {e}"), false),
        };
        rows.push(StabilityRow {
            suite: "render".into(),
            case: case.into(),
            outcome: format!("{outcome} (expected: {what})"),
            ok,
        });
    };
    let d = RendererSettings::default();
    let small = RendererSettings { brick_size: 8, ..d };
    push(
        "ball, defaults",
        attempt(gpu, assets, &scene_of(ball(24)), d),
        &|m| m > 0.1,
        "visible",
    );
    let mut hidden = scene_of(ball(24));
    hidden.channels[0].settings.visible = false;
    push(
        "every channel hidden",
        attempt(gpu, assets, &hidden, d),
        &|m| m == 0.0,
        "background only",
    );
    let empty = Volume::new("zeros", [16, 16, 16], Voxels::U8(vec![0; 4096]))
        .unwrap_or_else(|_| unreachable_volume());
    push(
        "all-zero volume",
        attempt(gpu, assets, &scene_of(empty), small),
        &|m| m == 0.0,
        "background only, every brick skipped",
    );
    let one = Volume::new("one voxel", [1, 1, 1], Voxels::U8(vec![255]))
        .unwrap_or_else(|_| unreachable_volume());
    push(
        "1×1×1 volume",
        attempt(gpu, assets, &scene_of(one), d),
        &|m| m > 0.0,
        "one bright blob",
    );
    let mut low = scene_of(ball(24));
    low.channels[0].settings.sample_rate = 0.01;
    push(
        "sample rate 0.01",
        attempt(gpu, assets, &low, d),
        &|m| m >= 0.0,
        "few slices, completes",
    );
    let mut far = scene_of(ball(24));
    far.camera.scale = 1e-3;
    push(
        "zoom 0.001 (volume sub-pixel)",
        attempt(gpu, assets, &far, d),
        &|m| m >= 0.0,
        "completes",
    );
    let mut near = scene_of(ball(24));
    near.camera.scale = 1e3;
    push(
        "zoom 1000 (one voxel fills the view)",
        attempt(gpu, assets, &near, d),
        &|m| m >= 0.0,
        "completes",
    );
    let mut inside = scene_of(ball(24));
    inside.camera.perspective = true;
    inside.camera.scale = 50.0;
    push(
        "perspective camera inside the volume",
        attempt(gpu, assets, &inside, d),
        &|m| m >= 0.0,
        "completes, near-clipped",
    );
    let nan = Volume::new(
        "float with NaN and Inf",
        [8, 8, 8],
        Voxels::F32(
            (0..512)
                .map(|i| match i % 7 {
                    0 => f32::NAN,
                    1 => f32::INFINITY,
                    _ => i as f32,
                })
                .collect(),
        ),
    )
    .unwrap_or_else(|_| unreachable_volume());
    push(
        "float channel with NaN/Inf samples",
        attempt(gpu, assets, &scene_of(nan), d),
        &|m| m.is_finite(),
        "finite image",
    );
    let tight = RendererSettings {
        brick_size: 8,
        gpu_memory_mb: 1e-3,
        ..d
    };
    push(
        "GPU budget below one brick",
        attempt(gpu, assets, &scene_of(ball(24)), tight),
        &|m| m > 0.1,
        "draws, evicting every brick",
    );
    let mut zero_gamma = scene_of(ball(24));
    zero_gamma.channels[0].settings.gamma3d = 1e-6;
    push(
        "3-D gamma 1e-6",
        attempt(gpu, assets, &zero_gamma, d),
        &|m| m.is_finite(),
        "finite image",
    );
    let mut thr = scene_of(ball(24));
    thr.channels[0].settings.lo_thresh = 1.0;
    thr.channels[0].settings.hi_thresh = 0.0;
    push(
        "thresholds crossed (low 1 > high 0)",
        attempt(gpu, assets, &thr, d),
        &|m| m == 0.0,
        "nothing passes",
    );
    rows
}

/// The brush's edge cases (segment issue, "where the method fails").
pub fn brush_cases() -> Vec<StabilityRow> {
    use crate::segment::bench::{dice, leaked, one_stroke, two_spheres};
    use crate::segment::paint::StrokePoint;
    use crate::segment::{BrushParams, Selector};
    let s = two_spheres([48, 48, 40], 7.0, 128);
    let params = |t: f64| BrushParams {
        threshold: t,
        ..BrushParams::default()
    };
    let mut rows = Vec::new();
    let mut push = |case: &str, outcome: String, ok: bool| {
        rows.push(StabilityRow {
            suite: "brush".into(),
            case: case.into(),
            outcome,
            ok,
        })
    };
    let selector = || {
        let mut sel = Selector::new(Arc::new(s.volume.clone()), ChannelSettings::default());
        sel.params = params(0.3);
        sel
    };
    match one_stroke(&s, params(0.3), 10, None) {
        Ok((m, ms, _)) => push(
            "stroke over the front of two spheres on the view axis",
            format!(
                "Dice {:.3}, {} voxels of the hidden sphere, {ms:.0} ms",
                dice(&m, &s.truth),
                leaked(&m, &s.other)
            ),
            leaked(&m, &s.other) == 0,
        ),
        Err(e) => push(
            "stroke over the front of two spheres",
            format!("error: {e}"),
            false,
        ),
    }
    let mut empty = s.stroke.clone();
    empty.points = vec![StrokePoint {
        x: 5.0,
        y: 5.0,
        pressure: 1.0,
    }];
    match selector().apply(&s.view, &empty) {
        Ok(r) => push(
            "stroke over empty space",
            format!("{} voxels selected", r.selected),
            r.selected == 0,
        ),
        Err(e) => push("stroke over empty space", format!("error: {e}"), false),
    }
    match one_stroke(&s, params(1.0), 10, None) {
        Ok((m, _, _)) => push(
            "threshold 1",
            format!("{} voxels selected", m.selected()),
            m.selected() == 0,
        ),
        Err(e) => push("threshold 1", format!("error: {e}"), false),
    }
    match one_stroke(&s, params(0.0), 40, None) {
        Ok((m, _, _)) => push(
            "threshold 0 (g ≈ 1 everywhere: leak)",
            format!(
                "{} voxels selected for a {}-voxel target: leaks through the background, bounded by the outer disc",
                m.selected(),
                s.truth.selected()
            ),
            m.selected() > s.truth.selected(),
        ),
        Err(e) => push("threshold 0", format!("error: {e}"), false),
    }
    let mut out = s.stroke.clone();
    out.points = vec![StrokePoint {
        x: -500.0,
        y: 1e6,
        pressure: 1.0,
    }];
    match selector().apply(&s.view, &out) {
        Ok(r) => push(
            "stroke outside the view and the volume",
            format!(
                "{} voxels selected, empty dirty box: {}",
                r.selected,
                r.dirty_box.is_empty()
            ),
            r.selected == 0 && r.dirty_box.is_empty(),
        ),
        Err(e) => push("stroke outside the view", format!("error: {e}"), false),
    }
    let mut huge = s.stroke.clone();
    huge.r1 = 2000.0;
    huge.r2 = 4000.0;
    let mut sel = selector();
    match sel.apply(&s.view, &huge) {
        Ok(_) => push(
            "brush larger than the view",
            format!(
                "front sphere Dice {:.3}; {} hidden voxels leak in through the silhouette rim (as in FluoRender)",
                dice(&sel.mask, &s.truth),
                leaked(&sel.mask, &s.other)
            ),
            true,
        ),
        Err(e) => push("brush larger than the view", format!("error: {e}"), false),
    }
    let mut bad = s.stroke.clone();
    bad.r1 = f64::NAN;
    match selector().apply(&s.view, &bad) {
        Ok(_) => push("NaN radius", "accepted".into(), false),
        Err(e) => push("NaN radius", format!("refused: {e}"), true),
    }
    rows
}

/// The filters' edge cases (filter issue): a user kernel with a syntax error, one that writes
/// out of range, the Rust backend asked for a user kernel.
pub fn filter_cases(assets: &Assets) -> Vec<StabilityRow> {
    use crate::compute::filter::{self, FilterKernel, FilterOptions};
    let mut rows = Vec::new();
    let Ok(Some(cl)) = crate::compute::open(None, assets) else {
        rows.push(StabilityRow {
            suite: "filters".into(),
            case: "user kernels".into(),
            outcome: "no OpenCL device: user kernels need one (built-ins fall back to Rust)".into(),
            ok: true,
        });
        return rows;
    };
    let vol = Volume::new(
        "v",
        [12, 10, 8],
        Voxels::U8((0..960).map(|i| (i % 251) as u8).collect()),
    )
    .unwrap_or_else(|_| unreachable_volume());
    let mut run = |case: &str, src: &str, expect_err: bool| {
        let k = FilterKernel::User {
            file: "stability.cl".into(),
            source: src.into(),
        };
        let r = filter::filter_volume(Some(&cl), assets, &vol, &k, &FilterOptions::default());
        let (outcome, ok) = match r {
            Ok(_) => ("ran".to_string(), !expect_err),
            Err(e) => (
                format!("refused: {}", e.to_string().lines().next().unwrap_or("")),
                expect_err,
            ),
        };
        rows.push(StabilityRow {
            suite: "filters".into(),
            case: case.into(),
            outcome,
            ok,
        });
    };
    run(
        "user kernel with a syntax error",
        "#define DWL unsigned char\n#define VSCL 255\n__kernel void kernel_main(read_only image3d_t data, __global DWL* result, unsigned int x, unsigned int y, unsigned int z) { result[0] = oops; }\n",
        true,
    );
    run(
        "user kernel without kernel_main",
        "__kernel void other(__global uchar* r) { r[0] = 1; }\n",
        true,
    );
    run(
        "user kernel writing past its brick",
        "#define DWL unsigned char\n#define VSCL 255\n__kernel void kernel_main(read_only image3d_t data, __global DWL* result, unsigned int x, unsigned int y, unsigned int z) { int i = get_global_id(0); if (i == 0) result[x*y*z + 6] = 1; }\n",
        true,
    );
    rows
}

#[cfg(test)]
mod tests {
    #[test]
    fn ball_has_signal() {
        let b = super::ball(10);
        assert!(matches!(&b.voxels, crate::volume::Voxels::U8(v) if v.iter().any(|&x| x > 0)));
    }
}
