//! The slice renderer on llvmpipe against the CPU reference (f64), streaming, bricks, pool.
//!
//! Tolerances are set on Mesa 22.3.6 llvmpipe (CI's device): its LINEAR filter on R8 textures
//! uses 8-bit weights, and the GL path runs in f32, so single pixels at brick and polygon edges
//! differ by a few percent while the mean stays tiny.

use crate::support::{disk_assets, headless_gpu};
use fluorender::gpu::{GlBackend, GpuContext};
use fluorender::render::reference;
use fluorender::render::volume_renderer::{RendererSettings, VolumeRenderer};
use fluorender::scene::{
    ChannelSettings, ColorMode, Group, MixMode, RenderMode, Scene, SceneChannel, ToneMap,
};
use fluorender::volume::{Volume, Voxels};
use std::sync::Arc;
use std::time::Duration;

const W: u32 = 64;
const H: u32 = 64;

/// A 32×28×20 u8 volume: a bright ball at `c` plus a dim x-ramp (so colormaps and thresholds see
/// a range of values).
fn blob_volume(c: [f64; 3], r: f64) -> Volume {
    blob_volume_ramp(c, r, true)
}

fn blob_volume_ramp(c: [f64; 3], r: f64, with_ramp: bool) -> Volume {
    let dims = [32u32, 28, 20];
    let mut v = Vec::with_capacity(32 * 28 * 20);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let d = ((x as f64 + 0.5 - c[0]).powi(2)
                    + (y as f64 + 0.5 - c[1]).powi(2)
                    + (z as f64 + 0.5 - c[2]).powi(2))
                .sqrt();
                let ball = 255.0 * (-(d / r).powi(2)).exp();
                let ramp = if with_ramp && (6..26).contains(&y) && (4..16).contains(&z) {
                    40.0 * x as f64 / 31.0
                } else {
                    0.0
                };
                v.push((ball + ramp).round().min(255.0) as u8);
            }
        }
    }
    Volume::new("blob", dims, Voxels::U8(v)).unwrap()
}

fn channel(name: &str, vol: Volume, color: [f64; 3]) -> SceneChannel {
    SceneChannel {
        name: name.into(),
        source: Arc::new(vol),
        settings: ChannelSettings::with_color(color),
    }
}

fn two_channel_scene() -> Scene {
    Scene::new(vec![
        channel("a", blob_volume([12.0, 12.0, 9.0], 6.0), [1.0, 0.2, 0.1]),
        channel("b", blob_volume([20.0, 16.0, 11.0], 5.0), [0.1, 0.9, 0.3]),
    ])
}

fn settings(brick: u32) -> RendererSettings {
    RendererSettings {
        brick_size: brick,
        ..RendererSettings::default()
    }
}

fn gl_render(gpu: &GpuContext, scene: &Scene, s: RendererSettings) -> Vec<f32> {
    let mut r = VolumeRenderer::new(gpu, &disk_assets(), W, H, s).unwrap();
    let st = r.render(gpu, scene).unwrap();
    assert!(st.done);
    r.base().read_rgba_f32()
}

/// (max, mean) absolute difference over RGB.
fn diff(gl: &[f32], cpu: &reference::ImageF64) -> (f64, f64) {
    let mut max = 0.0f64;
    let mut sum = 0.0;
    for (i, p) in cpu.px.iter().enumerate() {
        for c in 0..3 {
            let d = (gl[i * 4 + c] as f64 - p[c]).abs();
            max = max.max(d);
            sum += d;
        }
    }
    (max, sum / (cpu.px.len() * 3) as f64)
}

fn lit(px: &[f32]) -> usize {
    px.chunks_exact(4)
        .filter(|p| p[0] + p[1] + p[2] > 0.05)
        .count()
}

/// Renders on OSMesa and with the CPU reference; asserts they agree within the bounds.
fn check(name: &str, scene: &Scene, brick: u32, max_tol: f64, mean_tol: f64) {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let gl = gl_render(&gpu, scene, settings(brick));
    let cpu = reference::render(scene, &settings(brick), W, H);
    let (max, mean) = diff(&gl, &cpu);
    eprintln!("{name}: max {max:.4}, mean {mean:.5}, lit {}", lit(&gl));
    assert!(lit(&gl) > 100, "{name}: image nearly empty");
    assert!(
        max <= max_tol && mean <= mean_tol,
        "{name}: GL vs reference max {max:.4} mean {mean:.5}"
    );
}

#[test]
fn dvr_composite_matches_reference() {
    check("dvr composite", &two_channel_scene(), 256, 0.01, 3e-4);
}

#[test]
fn mip_matches_reference() {
    let mut s = two_channel_scene();
    for c in &mut s.channels {
        c.settings.render_mode = RenderMode::Mip;
    }
    check("mip", &s, 256, 0.025, 3e-4);
}

#[test]
fn colormapped_mip_matches_reference() {
    let mut s = two_channel_scene();
    for c in &mut s.channels {
        c.settings.render_mode = RenderMode::Mip;
    }
    s.channels[0].settings.main_mode = ColorMode::Colormap;
    s.channels[0].settings.colormap = 0;
    check("mip rainbow", &s, 256, 0.03, 3e-4);
}

#[test]
fn layered_and_depth_mixing_match_reference() {
    let mut s = two_channel_scene();
    s.mix = MixMode::Layered;
    check("layered", &s, 256, 0.015, 3e-4);
    s.mix = MixMode::Depth;
    check("depth", &s, 256, 0.015, 3e-4);
}

#[test]
fn groups_match_reference() {
    let mut s = Scene::new(vec![
        channel("a", blob_volume([12.0, 12.0, 9.0], 6.0), [1.0, 0.2, 0.1]),
        channel("b", blob_volume([20.0, 16.0, 11.0], 5.0), [0.1, 0.9, 0.3]),
        channel("c", blob_volume([16.0, 8.0, 6.0], 4.0), [0.2, 0.3, 1.0]),
    ]);
    s.groups = vec![
        Group {
            name: "depth pair".into(),
            channels: vec![0, 1],
            mix: MixMode::Depth,
            tone: ToneMap::identity(),
            visible: true,
        },
        Group {
            name: "single".into(),
            channels: vec![2],
            mix: MixMode::Composite,
            tone: ToneMap::identity(),
            visible: true,
        },
    ];
    check("groups", &s, 256, 0.015, 3e-4);
}

#[test]
fn colormap_inversion_thresholds_match_reference() {
    let mut s = two_channel_scene();
    let c = &mut s.channels[0].settings;
    c.main_mode = ColorMode::Colormap;
    c.colormap = 2; // hot
    c.colormap_range = [0.1, 0.9];
    check("colormap hot", &s, 256, 0.015, 3e-4);
    let mut s2 = two_channel_scene();
    s2.channels[1].settings.lo_thresh = 0.3;
    s2.channels[1].settings.hi_thresh = 0.8;
    s2.channels[1].settings.soft_thresh = 0.05;
    s2.channels[0].settings.clip = [0.2, 0.8, 0.0, 1.0, 0.1, 1.0];
    check("thresholds + clip", &s2, 256, 0.03, 3e-4);
    let mut s3 = two_channel_scene();
    s3.channels.truncate(1);
    s3.groups[0].channels = vec![0];
    s3.channels[0].settings.invert = true;
    s3.channels[0].settings.alpha = 0.2;
    check("inversion", &s3, 256, 0.03, 1e-3);
}

#[test]
fn tone_mapping_matches_reference() {
    let mut s = two_channel_scene();
    s.channels[0].settings.tone = ToneMap {
        gamma: [0.6, 1.0, 1.4],
        brightness: [1.5, 1.2, 0.8],
        hdr: [0.4, 0.2, 0.0],
    };
    s.tone = ToneMap {
        gamma: [1.2, 1.2, 1.2],
        brightness: [1.3, 1.3, 1.3],
        hdr: [0.1, 0.1, 0.1],
    };
    s.background = [0.1, 0.1, 0.2];
    check("tone mapping", &s, 256, 0.08, 2.5e-3);
}

#[test]
fn rotated_and_perspective_views_match_reference() {
    let mut s = two_channel_scene();
    s.camera.obj_rot = [30.0, -40.0, 10.0];
    check("rotated", &s, 256, 0.01, 2e-4);
    s.camera.perspective = true;
    s.camera.aov = 30.0;
    check("perspective", &s, 256, 0.01, 2e-4);
}

#[test]
fn many_bricks_give_the_one_brick_image() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let mut s = two_channel_scene();
    s.camera.obj_rot = [20.0, 35.0, 0.0];
    let one = gl_render(&gpu, &s, settings(256));
    let many = gl_render(&gpu, &s, settings(8));
    let worst = one
        .iter()
        .zip(&many)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    let mean = one
        .iter()
        .zip(&many)
        .map(|(a, b)| (a - b).abs() as f64)
        .sum::<f64>()
        / one.len() as f64;
    eprintln!("bricks 8 vs 1: max {worst:.4} mean {mean:.6}");
    // Slices are anchored across bricks, so only edge-tie pixels differ.
    assert!(
        worst < 0.005 && mean < 1e-5,
        "seams: max {worst} mean {mean}"
    );
    // And the CPU reference agrees with the bricked GL image.
    let cpu = reference::render(&s, &settings(8), W, H);
    let (max, mean) = diff(&many, &cpu);
    assert!(
        max < 0.01 && mean < 3e-4,
        "bricked vs reference: {max} {mean}"
    );
}

#[test]
fn streaming_ends_with_the_unbudgeted_image() {
    let Some(gpu) = headless_gpu(GlBackend::Egl) else {
        return;
    };
    let s = two_channel_scene();
    let full = gl_render(&gpu, &s, settings(8));
    let mut r = VolumeRenderer::new(&gpu, &disk_assets(), W, H, settings(8)).unwrap();
    let mut frames = 0;
    loop {
        // A budget far below one brick: every frame draws exactly one brick.
        let st = r
            .render_progressive(&gpu, &s, Some(Duration::from_nanos(1)))
            .unwrap();
        frames += 1;
        assert!(
            st.bricks_drawn <= 1,
            "one brick per frame, drew {}",
            st.bricks_drawn
        );
        if st.done {
            break;
        }
        assert!(frames < 10_000, "never finished");
    }
    assert!(
        frames > 2,
        "the budget should have split the frame ({frames})"
    );
    let streamed = r.base().read_rgba_f32();
    let worst = full
        .iter()
        .zip(&streamed)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    // The output buffer is restored from its snapshot each frame: the final image is the same
    // up to the float rounding of one extra copy pass (exactly zero on llvmpipe).
    assert!(worst <= 1e-6, "streamed image differs by {worst}");
}

#[test]
fn hidden_channels_hold_no_gpu_memory_and_the_pool_stays_in_budget() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let mut s = two_channel_scene();
    let mut r = VolumeRenderer::new(&gpu, &disk_assets(), W, H, settings(8)).unwrap();
    r.render(&gpu, &s).unwrap();
    assert!(r.pool.holds_channel(1));
    s.channels[1].settings.visible = false;
    r.render(&gpu, &s).unwrap();
    assert!(!r.pool.holds_channel(1), "hidden channel still resident");
    // A 16 KiB budget is smaller than the bricks of both channels: eviction keeps it there and
    // the image is unchanged.
    s.channels[1].settings.visible = true;
    let big = gl_render(&gpu, &s, settings(16));
    let tight = RendererSettings {
        gpu_memory_mb: 16.0 / 1024.0,
        ..settings(16)
    };
    let mut r2 = VolumeRenderer::new(&gpu, &disk_assets(), W, H, tight).unwrap();
    r2.render(&gpu, &s).unwrap();
    assert!(r2.pool.stats.evictions > 0, "{:?}", r2.pool.stats);
    assert!(
        r2.pool.used_bytes() <= 16 * 1024,
        "{} bytes resident",
        r2.pool.used_bytes()
    );
    let small = r2.base().read_rgba_f32();
    assert_eq!(big, small, "eviction changed the image");
}

#[test]
fn empty_bricks_are_skipped_unless_zero_is_visible() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    // A small ball without the ramp: most 8-voxel bricks hold only zeros.
    let mut s = Scene::new(vec![channel(
        "ball",
        blob_volume_ramp([10.0, 10.0, 8.0], 3.0, false),
        [1.0; 3],
    )]);
    let mut r = VolumeRenderer::new(&gpu, &disk_assets(), W, H, settings(8)).unwrap();
    let st = r.render(&gpu, &s).unwrap();
    assert!(st.bricks_empty > 0, "{st:?}");
    s.channels[0].settings.invert = true;
    let st = r.render(&gpu, &s).unwrap();
    assert_eq!(
        st.bricks_empty, 0,
        "inverted: zero voxels are bright, nothing may be skipped"
    );
}

fn ball_mask(dims: [u32; 3], c: [f64; 3], r: f64) -> fluorender::volume::Mask {
    let mut m = fluorender::volume::Mask::empty(dims);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let d = ((x as f64 + 0.5 - c[0]).powi(2)
                    + (y as f64 + 0.5 - c[1]).powi(2)
                    + (z as f64 + 0.5 - c[2]).powi(2))
                .sqrt();
                if d < r {
                    m.data[((z * dims[1] + y) * dims[0] + x) as usize] = 255;
                }
            }
        }
    }
    m
}

#[test]
fn masks_show_in_the_mask_colour_and_update_by_dirty_box() {
    use fluorender::scene::ChannelMask;
    use fluorender::volume::VoxelBox;
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let mut s = two_channel_scene();
    s.channels[0].settings.mask_color = Some([0.0, 0.3, 1.0]);
    s.masks.insert(
        0,
        ChannelMask::new(ball_mask([32, 28, 20], [12.0, 12.0, 9.0], 4.0)),
    );
    // Against the reference (masks sampled nearest in both).
    let gl = gl_render(&gpu, &s, settings(8));
    let cpu = reference::render(&s, &settings(8), W, H);
    let (max, mean) = diff(&gl, &cpu);
    assert!(max < 0.05 && mean < 5e-4, "masked: max {max} mean {mean}");
    // The selection is visibly blue where the red channel was.
    let unmasked = {
        let mut s2 = s.clone();
        s2.masks.clear();
        gl_render(&gpu, &s2, settings(8))
    };
    let blue_gain: f32 = gl
        .chunks_exact(4)
        .zip(unmasked.chunks_exact(4))
        .map(|(a, b)| a[2] - b[2])
        .sum();
    assert!(blue_gain > 1.0, "mask colour not shown ({blue_gain})");

    // An edit in a small box: the renderer pushes only that box and ends with the same image as
    // a renderer that uploads the new mask from scratch.
    let mut r = VolumeRenderer::new(&gpu, &disk_assets(), W, H, settings(8)).unwrap();
    r.render(&gpu, &s).unwrap();
    let before = r.pool.stats.uploaded_bytes;
    let mut m2 = (*s.masks[&0].mask).clone();
    let edit = VoxelBox::new([18, 14, 8], [6, 5, 4]);
    for z in 8..12 {
        for y in 14..19 {
            for x in 18..24 {
                m2.data[(z * 28 + y) * 32 + x] = 255;
            }
        }
    }
    s.masks.get_mut(&0).unwrap().update(Arc::new(m2), edit);
    r.render(&gpu, &s).unwrap();
    let pushed = r.pool.stats.uploaded_bytes - before;
    assert!(
        pushed > 0 && pushed < 2 * edit.voxel_count() as u64 + 8 * 8 * 8 * 8,
        "pushed {pushed} bytes for a {}-voxel edit",
        edit.voxel_count()
    );
    let fresh = gl_render(&gpu, &s, settings(8));
    assert_eq!(
        r.base().read_rgba_f32(),
        fresh,
        "dirty-box update differs from a fresh upload"
    );
}

#[test]
fn interactive_frames_draw_a_quota_nearest_the_screen_centre() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let s = Scene::new(vec![channel(
        "a",
        blob_volume([16.0, 14.0, 10.0], 8.0),
        [1.0; 3],
    )]);
    let interactive = RendererSettings {
        interactive: true,
        up_time_ms: 1e-3,
        ..settings(8)
    };
    let mut r = VolumeRenderer::new(&gpu, &disk_assets(), W, H, interactive).unwrap();
    let first = r.render(&gpu, &s).unwrap();
    // FluoRender: the first interactive frame draws every brick.
    assert!(first.bricks_drawn + first.bricks_empty > 10, "{first:?}");
    // That frame blew a 1 µs budget: the quota collapses to one brick, the one at the centre.
    let second = r.render(&gpu, &s).unwrap();
    assert!(second.done);
    assert_eq!(second.bricks_drawn + second.bricks_empty, 1, "{second:?}");
    let img = r.base().read_rgba_f32();
    let centre = ((H / 2 * W + W / 2) * 4) as usize;
    let corner_lit = img
        .chunks_exact(4)
        .take(W as usize * 4)
        .filter(|p| p[0] > 0.01)
        .count();
    assert!(img[centre] > 0.01, "the centre brick was not drawn");
    assert_eq!(corner_lit, 0, "bricks far from the centre were drawn");
}

#[test]
fn shading_fog_and_boundary_match_reference() {
    let mut s = two_channel_scene();
    s.camera.obj_rot = [15.0, 25.0, 0.0];
    s.channels[0].settings.shading = true;
    s.channels[1].settings.boundary = [0.05, 0.3, 0.5];
    // Gradients difference llvmpipe's 8-bit-weight trilinear samples: single pixels at the
    // ball's rim differ more than without them (measured max 0.033), the mean stays tiny.
    check("shading + boundary", &s, 256, 0.06, 3e-4);
    s.fog.enabled = true;
    s.fog.intensity = 0.8;
    check("fog", &s, 256, 0.06, 3e-4);
    // The sample project's ch0 material (2.24): ambient 1.72, diffuse 1, specular 1, shininess 10.
    s.fog.enabled = false;
    s.channels[0].settings.legacy_shading = Some([1.72, 1.0, 1.0, 10.0]);
    check("2.24 shading", &s, 256, 0.06, 3e-4);
}

#[test]
fn component_colours_match_reference() {
    use fluorender::volume::LabelVolume;
    let mut s = two_channel_scene();
    // Label the x halves 1 and 2, z slab 3.
    let (nx, ny, nz) = (32u32, 28u32, 20u32);
    let labels = (0..nz)
        .flat_map(|z| {
            (0..ny).flat_map(move |_| {
                (0..nx).map(move |x| {
                    if z < 4 {
                        3
                    } else if x < 16 {
                        1
                    } else {
                        2
                    }
                })
            })
        })
        .collect();
    s.labels.insert(
        0,
        Arc::new(LabelVolume {
            dims: [nx, ny, nz],
            spacing: [1.0; 3],
            labels,
        }),
    );
    s.channels[0].settings.main_mode = ColorMode::Component;
    check("components", &s, 8, 0.03, 3e-4);
    assert_ne!(
        fluorender::render::transfer::label_color(1, 0),
        fluorender::render::transfer::label_color(2, 0)
    );
}

#[test]
fn shadows_darken_behind_nearer_structures_only() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    // A bright ball in front of a wide dim slab: the slab around the ball's outline gets darker.
    let dims = [32u32, 28, 20];
    let mut v = vec![0u8; 32 * 28 * 20];
    for z in 0..20u32 {
        for y in 0..28u32 {
            for x in 0..32u32 {
                let i = ((z * 28 + y) * 32 + x) as usize;
                if z < 6 {
                    v[i] = 90; // slab at the back (the view looks down −Z: small z is far)
                }
                let d = ((x as f64 - 16.0).powi(2)
                    + (y as f64 - 14.0).powi(2)
                    + (z as f64 - 14.0).powi(2))
                .sqrt();
                if d < 5.0 {
                    v[i] = 250;
                }
            }
        }
    }
    let vol = Volume::new("slab", dims, Voxels::U8(v)).unwrap();
    let mut s = Scene::new(vec![channel("slab", vol, [1.0; 3])]);
    let plain = gl_render(&gpu, &s, settings(256));
    s.channels[0].settings.shadow = true;
    s.channels[0].settings.shadow_intensity = 1.0;
    let shadowed = gl_render(&gpu, &s, settings(256));
    let mut darker = 0;
    for (a, b) in plain.chunks_exact(4).zip(shadowed.chunks_exact(4)) {
        assert!(
            b[0] <= a[0] + 1e-6,
            "a shadow brightened a pixel: {} -> {}",
            a[0],
            b[0]
        );
        if b[0] < a[0] * 0.97 {
            darker += 1;
        }
    }
    assert!(darker > 20, "only {darker} pixels darkened");
    // Empty pixels stay empty; the ball's centre (nothing in front of it) keeps most light.
    assert_eq!(shadowed[0..4], plain[0..4]);
    let c = ((H / 2 * W + W / 2) * 4) as usize;
    assert!(
        shadowed[c] > 0.5 * plain[c],
        "ball centre {} vs {}",
        shadowed[c],
        plain[c]
    );
}

#[test]
fn every_colormap_projection_matches_reference() {
    // 2/3/4 coordinates, 5 time, 6 radial, 7 linear, 8 gradient magnitude, 9 normal.
    for proj in [2u32, 3, 4, 5, 6, 7, 8, 9] {
        let mut s = two_channel_scene();
        let c = &mut s.channels[0].settings;
        c.main_mode = ColorMode::Colormap;
        c.colormap = 0;
        c.colormap_proj = proj;
        c.colormap_radial = [16.0, 14.0, 10.0, 12.0];
        c.colormap_planes = [[1.0, 0.0, 0.0, -4.0], [1.0, 0.0, 0.0, -28.0]];
        c.time_position = [2.0, 5.0];
        check(&format!("colormap projection {proj}"), &s, 256, 0.03, 5e-4);
    }
}

#[test]
fn display_scaling_renders_like_the_spacing_it_multiplies() {
    // Channel a with scaling (1,1,2) against the same data with spacing z doubled, seen from a
    // rotated view so z shows on screen. Both scenes share one camera (the fit depends on the
    // spacing, not on the display scaling).
    let mut scaled = two_channel_scene();
    scaled.channels.truncate(1);
    scaled.groups[0].channels = vec![0];
    scaled.channels[0].settings.scaling = [1.0, 1.0, 2.0];
    scaled.camera.obj_rot = [0.0, 70.0, 0.0];
    scaled.camera.obj_center = [16.0, 14.0, 20.0];
    let mut doubled = scaled.clone();
    let mut vol = blob_volume([12.0, 12.0, 9.0], 6.0);
    vol.spacing = [1.0, 1.0, 2.0];
    doubled.channels[0].source = Arc::new(vol);
    doubled.channels[0].settings.scaling = [1.0; 3];
    let mut unscaled = scaled.clone();
    unscaled.channels[0].settings.scaling = [1.0; 3];
    check("scaling (1,1,2)", &scaled, 256, 0.01, 3e-4);
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let a = gl_render(&gpu, &scaled, settings(256));
    let b = gl_render(&gpu, &doubled, settings(256));
    let c = gl_render(&gpu, &unscaled, settings(256));
    let d = |x: &[f32], y: &[f32]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs() as f64)
            .fold(0.0, f64::max)
    };
    eprintln!(
        "scaled vs doubled spacing: max {:.2e}; scaled vs unscaled: max {:.3}",
        d(&a, &b),
        d(&a, &c)
    );
    assert!(d(&a, &b) < 1e-5, "scaling differs from doubled spacing");
    assert!(d(&a, &c) > 0.1, "scaling had no effect");
}

/// Channel `a` of the two-channel scene with a previous time point: the ball moved by `shift`
/// voxels (in x) between t − 1 and t.
fn moving_channel_scene(proj: u32, shift: f64) -> Scene {
    let mut s = two_channel_scene();
    let prev = blob_volume([12.0 - shift, 12.0, 9.0], 6.0);
    let cur = s.channels[0].source.clone();
    s.channels[0].source = Arc::new(fluorender::scene::TimeStep {
        current: cur,
        previous: Some(Arc::new(prev)),
    });
    let c = &mut s.channels[0].settings;
    c.main_mode = ColorMode::Colormap;
    c.colormap = 0;
    c.colormap_proj = proj;
    c.colormap_range = [0.0, 1.0];
    s
}

#[test]
fn intensity_delta_and_speed_projections_match_reference() {
    // 10: sign·|Δ|^max(range/10, .01) → (x+1)/2; 11: normal-flow speed^max(range, .01).
    // The speed divides by the squared spatial gradient, so llvmpipe's 8-bit LINEAR weights
    // move single pixels where the gradient is small by up to ~0.08 (the mean stays ~3e-4).
    for (proj, range, max_tol) in [
        (10u32, [0.0, 1.0], 0.03),
        (10, [0.3, 0.7], 0.03),
        (11, [0.0, 0.5], 0.1),
        (11, [0.0, 1.0], 0.1),
    ] {
        let mut s = moving_channel_scene(proj, 3.0);
        s.channels[0].settings.colormap_range = range;
        check(
            &format!("colormap projection {proj} range {range:?}"),
            &s,
            256,
            max_tol,
            5e-4,
        );
        // Several bricks: each brick's t − 1 texture comes from the same box.
        check(
            &format!("colormap projection {proj}, bricks of 8"),
            &s,
            8,
            max_tol,
            6e-4,
        );
    }
    // MIP with the delta colormap goes through the encode/decode pass. The colour is the
    // delta of the brightest sample on the ray; where two samples of nearly equal intensity
    // but different delta compete, f32 vs f64 picks differently (single pixels up to ~0.095).
    let mut s = moving_channel_scene(10, 3.0);
    s.channels[0].settings.render_mode = RenderMode::Mip;
    check("MIP, colormap projection 10", &s, 256, 0.12, 6e-4);
}

#[test]
fn without_a_previous_time_point_delta_is_zero_and_speed_is_zero() {
    // FluoRender clamps t − 1 to 0 (CacheQueue::get_offset): at t = 0 or with one time point
    // the delta is 0 (cm = (0+1)/2) and the speed 0, exactly as a previous time point equal to
    // the current one.
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    for proj in [10u32, 11] {
        let mut none = moving_channel_scene(proj, 0.0);
        none.channels[0].source = Arc::new(blob_volume([12.0, 12.0, 9.0], 6.0));
        let same = moving_channel_scene(proj, 0.0);
        let moved = moving_channel_scene(proj, 3.0);
        let a = gl_render(&gpu, &none, settings(256));
        let b = gl_render(&gpu, &same, settings(256));
        let c = gl_render(&gpu, &moved, settings(256));
        let d = |x: &[f32], y: &[f32]| {
            x.iter()
                .zip(y)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0f32, f32::max)
        };
        assert_eq!(d(&a, &b), 0.0, "projection {proj}: no t − 1 ≠ t − 1 = t");
        assert!(d(&a, &c) > 0.05, "projection {proj}: motion had no effect");
        // The reference agrees on the no-t − 1 case.
        let cpu = reference::render(&none, &settings(256), W, H);
        let (max, mean) = diff(&a, &cpu);
        assert!(max < 0.03 && mean < 5e-4, "{proj}: {max} {mean}");
    }
    // Delta 0 is the colormap at cm = 0.5 (rainbow: green); speed 0 is cm = 0 (rainbow: blue).
    let mut u = moving_channel_scene(10, 0.0);
    u.channels[0].source = Arc::new(blob_volume([12.0, 12.0, 9.0], 6.0));
    u.channels.truncate(1);
    u.groups[0].channels = vec![0];
    let px = gl_render(&gpu, &u, settings(256));
    let mid = ((H / 2) * W + W / 2) as usize * 4;
    let (r, g, b) = (px[mid], px[mid + 1], px[mid + 2]);
    assert!(
        g > 0.1 && g > 2.0 * r && g > 2.0 * b,
        "delta 0 not green: {r} {g} {b}"
    );
    u.channels[0].settings.colormap_proj = 11;
    let px = gl_render(&gpu, &u, settings(256));
    let (r, g, b) = (px[mid], px[mid + 1], px[mid + 2]);
    assert!(
        b > 0.1 && b > 2.0 * r && b > 2.0 * g,
        "speed 0 not blue: {r} {g} {b}"
    );
}

#[test]
fn a_file_channel_brings_its_previous_time_point() {
    use fluorender::io::scene_source::LazyChannel;
    use fluorender::scene::VoxelSource;
    let d = crate::support::scratch("render_time_sequence");
    let v0 = blob_volume([9.0, 12.0, 9.0], 6.0);
    let v1 = blob_volume([12.0, 12.0, 9.0], 6.0);
    fluorender::io::write_volume(&d.join("mov_T0000.tif"), &v0).unwrap();
    fluorender::io::write_volume(&d.join("mov_T0001.tif"), &v1).unwrap();
    let ds = Arc::new(fluorender::io::open(&d.join("mov_T0000.tif")).unwrap());
    assert_eq!(ds.info.time_points, 2);
    let t0 = LazyChannel::new(ds.clone(), 0, 0);
    assert!(t0.previous_time().is_none(), "t = 0 has no t − 1");
    let t1 = LazyChannel::new(ds.clone(), 0, 1);
    let p = t1.previous_time().expect("t = 1 has t − 1");
    assert!(
        Arc::ptr_eq(&p, &t1.previous_time().unwrap()),
        "the same source every call"
    );
    let b = fluorender::volume::VoxelBox::whole(v0.dims);
    let mut bytes = vec![0u8; b.voxel_count()];
    p.read_box(&b, &mut bytes);
    match &v0.voxels {
        Voxels::U8(want) => assert_eq!(&bytes, want, "t − 1 holds the t = 0 file"),
        _ => unreachable!(),
    }
    // The file's t = 1 renders as the in-memory pair does.
    let mut file = moving_channel_scene(10, 3.0);
    file.channels[0].source = Arc::new(t1);
    let mut mem = moving_channel_scene(10, 3.0);
    mem.channels[0].source = Arc::new(fluorender::scene::TimeStep {
        current: Arc::new(v1),
        previous: Some(Arc::new(v0)),
    });
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    assert_eq!(
        gl_render(&gpu, &file, settings(16)),
        gl_render(&gpu, &mem, settings(16))
    );
}

#[test]
fn previous_time_bricks_share_the_memory_budget() {
    // Projection 10 needs each brick twice (t and t − 1). Under a budget of 16 KiB (two 16³ u8
    // bricks) the pool evicts, never more than one brick pair is resident, and the image is the
    // one drawn with room for everything.
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let s = moving_channel_scene(10, 3.0);
    let mut r = VolumeRenderer::new(&gpu, &disk_assets(), W, H, settings(16)).unwrap();
    r.render(&gpu, &s).unwrap();
    assert!(r.pool.previous_len() > 0, "no t − 1 bricks uploaded");
    let big = r.base().read_rgba_f32();
    let tight = RendererSettings {
        gpu_memory_mb: 8.0 / 1024.0,
        ..settings(16)
    };
    let mut r2 = VolumeRenderer::new(&gpu, &disk_assets(), W, H, tight).unwrap();
    r2.render(&gpu, &s).unwrap();
    assert!(r2.pool.stats.evictions > 0, "{:?}", r2.pool.stats);
    assert!(
        r2.pool.stats.peak_bytes <= 2 * 16 * 16 * 16,
        "peak {} bytes: the pair of the brick being drawn at most",
        r2.pool.stats.peak_bytes
    );
    assert_eq!(big, r2.base().read_rgba_f32(), "eviction changed the image");
    // Without a delta colormap no t − 1 brick is loaded.
    let mut plain = s.clone();
    plain.channels[0].settings.colormap_proj = 1;
    let mut r3 = VolumeRenderer::new(&gpu, &disk_assets(), W, H, settings(16)).unwrap();
    r3.render(&gpu, &plain).unwrap();
    assert_eq!(r3.pool.previous_len(), 0);
}

#[test]
fn the_noise_reduction_filter_matches_its_rust_mirror() {
    use fluorender::gpu::{Framebuffer, TexFormat, Texture2d};
    use fluorender::render::denoise::{lanczos_bicubic, NoiseFilter};
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    // A 21×13 blend buffer (a bright blob, a hard edge, a value above 1, a negative lobe
    // source) resampled to 40×26, at filter zooms from Lanczos-only to bicubic-only.
    let (sw, sh) = (21u32, 13u32);
    let mut src = reference::ImageF64::new(sw, sh);
    for y in 0..sh {
        for x in 0..sw {
            let d = ((x as f64 - 7.0).powi(2) + (y as f64 - 6.0).powi(2)).sqrt();
            let blob = (-(d / 2.5).powi(2)).exp();
            let edge = if x > 14 { 0.6 } else { 0.0 };
            let spike = if (x, y) == (17, 3) { 1.8 } else { 0.0 };
            src.px[(y * sw + x) as usize] = [
                blob + spike,
                0.5 * blob + edge,
                edge * (y as f64 / sh as f64),
                (blob + edge).min(1.0),
            ];
        }
    }
    let bytes: Vec<u8> = src
        .px
        .iter()
        .flat_map(|p| p.iter().flat_map(|&v| (v as f32).to_ne_bytes()))
        .collect();
    let tex = Texture2d::new(gpu.gl(), sw, sh, TexFormat::Rgba32F, Some(&bytes)).unwrap();
    let (w, h) = (40u32, 26u32);
    let dst = Framebuffer::new_rgba32f(gpu.gl(), w, h, "filter test").unwrap();
    let filter = NoiseFilter::new(&gpu, &disk_assets()).unwrap();
    for zoom in [0.2, 0.55, 1.0, 1.1, 1.9, 3.0] {
        filter.apply(&gpu, &tex, &dst, zoom);
        let gl = dst.read_rgba_f32();
        let cpu = lanczos_bicubic(&src, w, h, zoom);
        let mut max = 0.0f64;
        let mut sum = 0.0;
        for (i, p) in cpu.px.iter().enumerate() {
            for c in 0..4 {
                let d = (gl[i * 4 + c] as f64 - p[c]).abs();
                max = max.max(d);
                sum += d;
            }
        }
        let mean = sum / (cpu.px.len() * 4) as f64;
        eprintln!("lanczos/bicubic zoom {zoom}: max {max:.2e}, mean {mean:.2e}");
        // llvmpipe filters RGBA32F textures in full float: GL and f64 agree to ~2e-6.
        assert!(
            max < 1e-4 && mean < 1e-5,
            "zoom {zoom}: max {max} mean {mean}"
        );
        let lit = cpu.px.iter().filter(|p| p[0] > 0.05).count();
        assert!(lit > 20, "zoom {zoom}: filtered image nearly empty");
    }
}

#[test]
fn noise_reduction_matches_reference_at_every_buffer_scale() {
    // zoom_data = pixels per voxel = 64·scale / (2·radius) ≈ 1.5·scale here: scale 0.4 draws
    // the blend buffer at 1.66× (pure Lanczos), 0.8 at 0.83× (a mix), 1 at 0.67× (mostly
    // bicubic), 3 at the 0.5 floor (pure bicubic).
    for (scale, rot, persp) in [
        (0.4, [0.0; 3], false),
        (0.8, [0.0; 3], false),
        (1.0, [0.0; 3], false),
        (3.0, [0.0; 3], false),
        (1.0, [30.0, 40.0, 0.0], true),
    ] {
        let mut s = two_channel_scene();
        for c in &mut s.channels {
            c.settings.noise_reduction = true;
        }
        s.camera.scale = scale;
        s.camera.obj_rot = rot;
        s.camera.perspective = persp;
        check(
            &format!("noise reduction, zoom {scale}, persp {persp}"),
            &s,
            256,
            0.01,
            4e-4,
        );
        // The filtered image is not the unfiltered one: the reference without noise reduction
        // is farther from GL than the bound above.
        if let Some(gpu) = headless_gpu(GlBackend::Osmesa) {
            let gl = gl_render(&gpu, &s, settings(256));
            let mut off = s.clone();
            for c in &mut off.channels {
                c.settings.noise_reduction = false;
            }
            let (max, _) = diff(&gl, &reference::render(&off, &settings(256), W, H));
            eprintln!("  vs no noise reduction: max {max:.4}");
            assert!(max > 0.01, "zoom {scale}: filtering invisible (max {max})");
        }
    }
}

#[test]
fn noise_reduction_changes_only_what_it_filters() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let plain = two_channel_scene();
    let mut nr = plain.clone();
    nr.channels[0].settings.noise_reduction = true;
    let want = gl_render(&gpu, &plain, settings(256));
    // One renderer: a noise-reduced frame, then the plain scene again — the blend buffer
    // leaves no trace, the plain image is bit-identical.
    let mut r = VolumeRenderer::new(&gpu, &disk_assets(), W, H, settings(256)).unwrap();
    r.render(&gpu, &nr).unwrap();
    let filtered = r.base().read_rgba_f32();
    r.render(&gpu, &plain).unwrap();
    assert_eq!(
        r.base().read_rgba_f32(),
        want,
        "noise reduction off changed the image"
    );
    let d = filtered
        .iter()
        .zip(&want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(d > 1e-3, "noise reduction had no effect (max diff {d})");
    // Streaming ends with the unbudgeted noise-reduced image.
    let mut rs = VolumeRenderer::new(&gpu, &disk_assets(), W, H, settings(8)).unwrap();
    rs.restart();
    let mut frames = 0;
    loop {
        let st = rs
            .render_progressive(&gpu, &nr, Some(Duration::from_nanos(1)))
            .unwrap();
        frames += 1;
        if st.done {
            break;
        }
    }
    assert!(frames > 1);
    assert_eq!(
        rs.base().read_rgba_f32(),
        gl_render(&gpu, &nr, settings(8)),
        "streamed noise reduction"
    );
}

/// A 64³ u8 volume holding one small ball near a corner (zero elsewhere): one 64-voxel brick
/// that is almost all empty space.
fn sparse_corner_volume() -> Volume {
    sparse_ball_volume([12.0, 14.0, 11.0])
}

fn sparse_ball_volume(c: [f64; 3]) -> Volume {
    let dims = [64u32, 64, 64];
    let r = 4.0;
    let mut v = Vec::with_capacity(64 * 64 * 64);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let d2 = (x as f64 + 0.5 - c[0]).powi(2)
                    + (y as f64 + 0.5 - c[1]).powi(2)
                    + (z as f64 + 0.5 - c[2]).powi(2);
                // A solid core of radius r and a Gaussian rim that rounds to 0 by d ≈ 2r.
                let rim = (d2.sqrt() - r).max(0.0);
                v.push((255.0 * (-(rim * rim) / 2.0).exp()).round() as u8);
            }
        }
    }
    Volume::new("sparse", dims, Voxels::U8(v)).unwrap()
}

fn render_stats(
    gpu: &GpuContext,
    scene: &Scene,
    s: RendererSettings,
) -> (Vec<f32>, fluorender::render::volume_renderer::FrameStats) {
    let mut r = VolumeRenderer::new(gpu, &disk_assets(), W, H, s).unwrap();
    let st = r.render(gpu, scene).unwrap();
    assert!(st.done);
    (r.base().read_rgba_f32(), st)
}

fn max_mean(a: &[f32], b: &[f32]) -> (f64, f64) {
    let mut max = 0.0f64;
    let mut sum = 0.0;
    let mut n = 0;
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for c in 0..3 {
            let d = (pa[c] - pb[c]).abs() as f64;
            max = max.max(d);
            sum += d;
            n += 1;
        }
    }
    (max, sum / n as f64)
}

#[test]
fn empty_space_clipping_keeps_the_image_and_shades_far_fewer_fragments() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let mut base = Scene::new(vec![channel(
        "ball",
        sparse_corner_volume(),
        [1.0, 0.8, 0.3],
    )]);
    base.channels[0].settings.sample_rate = 2.0;
    let mut rotated = base.clone();
    rotated.camera.obj_rot = [25.0, -35.0, 10.0];
    let mut mip = base.clone();
    mip.channels[0].settings.render_mode = RenderMode::Mip;
    let mut shaded = rotated.clone();
    shaded.channels[0].settings.shading = true;
    shaded.channels[0].settings.boundary[0] = 0.2;
    let mut persp = rotated.clone();
    persp.camera.perspective = true;
    persp.camera.aov = 30.0;
    let mut depth = Scene::new(vec![
        channel("ball", sparse_corner_volume(), [1.0, 0.8, 0.3]),
        channel(
            "far ball",
            sparse_ball_volume([48.0, 40.0, 44.0]),
            [0.2, 0.5, 1.0],
        ),
    ]);
    depth.mix = MixMode::Depth;
    depth.camera.obj_rot = [25.0, -35.0, 10.0];
    for (name, scene, brick) in [
        ("front, one brick", &base, 64),
        ("rotated, one brick", &rotated, 64),
        ("rotated, 16-voxel bricks", &rotated, 16),
        ("MIP", &mip, 64),
        ("shaded with boundary", &shaded, 64),
        ("perspective", &persp, 64),
        ("depth mode, two channels, 16-voxel bricks", &depth, 16),
    ] {
        let on = settings(brick);
        assert!(on.empty_space_clip, "on by default");
        let off = RendererSettings {
            empty_space_clip: false,
            ..on
        };
        let (img_on, st_on) = render_stats(&gpu, scene, on);
        let (img_off, st_off) = render_stats(&gpu, scene, off);
        let (max, mean) = max_mean(&img_on, &img_off);
        let ratio = st_off.fragments as f64 / st_on.fragments.max(1) as f64;
        eprintln!(
            "{name}: clip vs full max {max:.5} mean {mean:.6}, fragments {} → {} (÷{ratio:.1}), \
             clipped bricks {}, lit {}",
            st_off.fragments,
            st_on.fragments,
            st_on.bricks_clipped,
            lit(&img_on)
        );
        assert!(lit(&img_on) > 20, "{name}: image nearly empty");
        assert!(
            max <= 0.01 && mean <= 3e-4,
            "{name}: clipped vs full max {max} mean {mean}"
        );
        // Against the CPU reference with the bounds of `dvr_composite_matches_reference`.
        let cpu = reference::render(scene, &on, W, H);
        let (rmax, rmean) = diff(&img_on, &cpu);
        assert!(
            rmax <= 0.01 && rmean <= 3e-4,
            "{name}: clipped vs reference max {rmax} mean {rmean}"
        );
        assert!(st_on.bricks_clipped > 0 && st_off.bricks_clipped == 0);
        assert_eq!(st_on.bricks_empty, st_off.bricks_empty);
        if brick == 64 {
            assert!(ratio > 10.0, "{name}: fragments only ÷{ratio:.1}");
        } else {
            assert!(ratio > 2.0, "{name}: fragments only ÷{ratio:.1}");
        }
    }
}

#[test]
fn empty_space_clipping_is_off_where_zero_is_visible() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let plain = Scene::new(vec![channel(
        "ball",
        sparse_corner_volume(),
        [1.0, 0.8, 0.3],
    )]);
    let mut inverted = plain.clone();
    inverted.channels[0].settings.invert = true;
    let mut offset = plain.clone();
    offset.channels[0].settings.offsets[0] = -0.2;
    let mut cmap_mip = plain.clone();
    cmap_mip.channels[0].settings.render_mode = RenderMode::Mip;
    cmap_mip.channels[0].settings.main_mode = ColorMode::Colormap;
    cmap_mip.channels[0].settings.colormap_proj = 2;
    for (name, scene) in [
        ("inverted", &inverted),
        ("low offset below zero", &offset),
        ("colormapped MIP", &cmap_mip),
    ] {
        let on = settings(64);
        let off = RendererSettings {
            empty_space_clip: false,
            ..on
        };
        let (img_on, st_on) = render_stats(&gpu, scene, on);
        let (img_off, st_off) = render_stats(&gpu, scene, off);
        assert_eq!(st_on.bricks_clipped, 0, "{name}: clipped");
        assert_eq!(st_on.fragments, st_off.fragments, "{name}");
        assert_eq!(img_on, img_off, "{name}: images differ");
    }
    // Sanity: the plain channel is clipped, and the inverted one is lit over the whole volume.
    let (_, st) = render_stats(&gpu, &plain, settings(64));
    assert_eq!(st.bricks_clipped, 1);
    let (img, _) = render_stats(&gpu, &inverted, settings(64));
    assert!(lit(&img) > (W * H / 2) as usize, "inverted zero is visible");
}

#[test]
fn empty_space_clipping_keeps_masks_on_zero_voxels_invisible_and_the_rest_unchanged() {
    use fluorender::scene::ChannelMask;
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    // A selection over the ball and over empty space far from it: the shader only takes the
    // mask colour from the mask, the sample's value still decides what shows, so masked zero
    // voxels draw nothing and clipping keeps the image.
    let mut s = Scene::new(vec![channel(
        "ball",
        sparse_corner_volume(),
        [1.0, 0.8, 0.3],
    )]);
    s.channels[0].settings.mask_color = Some([0.0, 0.3, 1.0]);
    let mut m = ball_mask([64, 64, 64], [12.0, 14.0, 11.0], 3.0);
    let far = ball_mask([64, 64, 64], [44.0, 40.0, 40.0], 10.0);
    for (a, b) in m.data.iter_mut().zip(far.data.iter()) {
        *a = (*a).max(*b);
    }
    s.masks.insert(0, ChannelMask::new(m));
    let on = settings(16);
    let off = RendererSettings {
        empty_space_clip: false,
        ..on
    };
    let (img_on, st_on) = render_stats(&gpu, &s, on);
    let (img_off, st_off) = render_stats(&gpu, &s, off);
    let (max, mean) = max_mean(&img_on, &img_off);
    assert!(st_on.bricks_clipped > 0 && st_on.fragments < st_off.fragments);
    assert!(
        max <= 0.01 && mean <= 3e-4,
        "masked: clipped vs full max {max} mean {mean}"
    );
    let blue: f32 = img_on.chunks_exact(4).map(|p| p[2]).sum();
    assert!(blue > 1.0, "the mask colour shows on the ball");
}

#[test]
fn a_channel_whose_voxels_are_replaced_is_drawn_anew() {
    let Some(gpu) = headless_gpu(GlBackend::Egl) else {
        return;
    };
    // One renderer through a scene change that keeps the channel indices (a new file loaded,
    // a channel filtered or its selection deleted in place): it must not draw the old bricks,
    // empty flags or occupied boxes.
    let a = two_channel_scene();
    let mut b = a.clone();
    b.channels[0].source = Arc::new(blob_volume([6.0, 20.0, 5.0], 4.0));
    b.channels[1].source = Arc::new(blob_volume_ramp([26.0, 6.0, 15.0], 3.0, false));
    let fresh = gl_render(&gpu, &b, settings(8));
    let mut r = VolumeRenderer::new(&gpu, &disk_assets(), W, H, settings(8)).unwrap();
    r.render(&gpu, &a).unwrap();
    let before = r.base().read_rgba_f32();
    r.render(&gpu, &b).unwrap();
    let after = r.base().read_rgba_f32();
    assert_ne!(before, fresh, "the two scenes look different");
    assert_eq!(after, fresh, "the reused renderer draws the new voxels");
    // Fewer channels than before: nothing of the dropped one is drawn.
    let mut c = b.clone();
    c.channels.truncate(1);
    c.groups[0].channels = vec![0];
    let fresh_c = gl_render(&gpu, &c, settings(8));
    r.render(&gpu, &c).unwrap();
    assert_eq!(r.base().read_rgba_f32(), fresh_c);
}

#[test]
fn interactive_frames_draw_into_a_smaller_blend_buffer() {
    let Some(gpu) = headless_gpu(GlBackend::Egl) else {
        return;
    };
    let scene = two_channel_scene();
    let zd = fluorender::render::denoise::zoom_data(&scene, &scene.channels[0], H);
    let sf = fluorender::render::denoise::interactive_scale(zd);
    assert!(
        sf < 0.9,
        "this view is zoomed in (zoom_data {zd}), so the buffer is smaller"
    );
    let run = |interactive: bool| {
        let mut r = VolumeRenderer::new(
            &gpu,
            &disk_assets(),
            W,
            H,
            RendererSettings {
                interactive,
                ..settings(8)
            },
        )
        .unwrap();
        let st = r.render(&gpu, &scene).unwrap();
        (st.fragments, r.base().read_rgba_f32())
    };
    let (f_full, full) = run(false);
    let (f_int, int) = run(true);
    // Half the sample rate and sf² of the pixels.
    let want = f_full as f64 * 0.5 * sf * sf;
    assert!(
        (f_int as f64) < want * 1.35 && (f_int as f64) > want * 0.65,
        "interactive fragments {f_int}, full {f_full}, expected about {want:.0} (sf {sf:.2})"
    );
    // The same picture, coarser: every lit pixel of the full frame is lit, the mean change small.
    let (lit_full, lit_int) = (lit(&full), lit(&int));
    assert!(
        (lit_int as f64) > 0.8 * lit_full as f64,
        "{lit_int} vs {lit_full} lit pixels"
    );
    let mean = full
        .iter()
        .zip(&int)
        .map(|(a, b)| (a - b).abs() as f64)
        .sum::<f64>()
        / full.len() as f64;
    assert!(mean < 0.03, "mean change {mean}");
    assert_ne!(full, int, "the interactive frame is not the full one");
}

/// A 52×16×16 x-ramp: texture value i/51 in voxel column i, so trilinear lookups give the
/// exact linear value; every sample along a ray of the default view has the same value.
fn ramp_scene(settings: ChannelSettings) -> Scene {
    let dims = [52u32, 16, 16];
    let v: Vec<u8> = (0..16 * 16)
        .flat_map(|_| (0..52u8).map(|x| 5 * x))
        .collect();
    let vol = Volume::new("ramp", dims, Voxels::U8(v)).unwrap();
    let mut s = Scene::new(vec![SceneChannel {
        name: "ramp".into(),
        source: Arc::new(vol),
        settings,
    }]);
    s.tone = ToneMap::identity();
    s
}

/// The ramp's texture value seen at pixel (x, y from the top), for pixels well inside the box.
fn ramp_value(s: &Scene, x: u32, y: u32) -> Option<f64> {
    let m = s
        .camera
        .pixel_from_voxel([52, 16, 16], [1.0; 3], [1.0; 3], W, H)
        .inverse();
    let p = m * glam::DVec4::new(x as f64 + 0.5, y as f64 + 0.5, 0.5, 1.0);
    let (vx, vy) = (p.x / p.w, p.y / p.w);
    ((1.5..50.5).contains(&vx) && (1.5..14.5).contains(&vy)).then(|| (vx - 0.5) / 51.0)
}

/// FluoRender 2.34's colormapped MIP of one constant-along-the-ray value `tv` (texture value),
/// written out from §2.5 and §2.10 for the settings these tests vary (rainbow, no soft threshold,
/// boundary or offsets; identity 2-D adjustments; black background): the base buffer's RGB.
fn mip_formula(tv: f64, s: &ChannelSettings) -> [f64; 3] {
    let tf = tv.powf(1.0 / s.gamma3d);
    let inside = tv >= s.lo_thresh && (s.hi_thresh >= 1.0 || tv <= s.hi_thresh);
    // The colour stage: where alpha > 0 it leaves luminance·pa·(alpha_power > 1.1 ? 1 : tf)
    // with pa = alpha (MIP: opacity exponent 1); a voxel outside the thresholds keeps the
    // recomputed tf.
    let alpha = if inside { tf.powf(s.alpha_power) } else { 0.0 };
    let t = if alpha > 0.0 {
        s.luminance * alpha * if s.alpha_power > 1.1 { 1.0 } else { tf }
    } else {
        tf
    };
    let [lo, hi] = s.colormap_range;
    // Encoded cm from tf, decoded and put through the range a second time.
    let cm = ((tf - lo) / (hi - lo) - lo) / (hi - lo);
    let cm = cm.clamp(0.0, 1.0);
    let rb = [
        (4.0 * cm - 2.0).clamp(0.0, 1.0),
        (if cm < 0.5 { 4.0 * cm } else { 4.0 - 4.0 * cm }).clamp(0.0, 1.0),
        (2.0 - 4.0 * cm).clamp(0.0, 1.0),
    ];
    let ap = s.alpha.powf(s.alpha_power);
    let k = s.luminance * ap * if t < 0.5 { 2.0 * t } else { 1.0 };
    let a = t * ap;
    // Onto the black background: SRC_ALPHA with a' = 2a − a².
    let a2 = (2.0 * a - a * a).clamp(0.0, 1.0);
    rb.map(|c| c * k * a2)
}

#[test]
fn colormapped_mip_encodes_what_the_colour_stage_leaves() {
    let base = ChannelSettings {
        render_mode: RenderMode::Mip,
        main_mode: ColorMode::Colormap,
        colormap: 0,
        tone: ToneMap::identity(),
        ..ChannelSettings::with_color([1.0; 3])
    };
    let cases = [
        ("defaults", base.clone()),
        (
            "colormap range 0.2–0.8 (applied twice)",
            ChannelSettings {
                colormap_range: [0.2, 0.8],
                ..base.clone()
            },
        ),
        (
            "low threshold 0.45 (voxels below it still encoded)",
            ChannelSettings {
                lo_thresh: 0.45,
                ..base.clone()
            },
        ),
        (
            "transparent, luminance 0.8, alpha 0.5, gamma 1.3",
            ChannelSettings {
                alpha_power: 2.0,
                luminance: 0.8,
                alpha: 0.5,
                gamma3d: 1.3,
                ..base.clone()
            },
        ),
    ];
    let gpu = headless_gpu(GlBackend::Osmesa);
    for (name, cs) in cases {
        let s = ramp_scene(cs.clone());
        let cpu = reference::render(&s, &settings(256), W, H);
        let gl = gpu.as_ref().map(|g| gl_render(g, &s, settings(256)));
        let (mut worst_cpu, mut worst_gl, mut n, mut lit) = (0.0f64, 0.0f64, 0, 0);
        for y in 0..H {
            for x in 0..W {
                let Some(tv) = ramp_value(&s, x, y) else {
                    continue;
                };
                if (tv - cs.lo_thresh).abs() < 0.01 {
                    continue; // the threshold's step: a pixel may fall either side
                }
                let want = mip_formula(tv, &cs);
                let i = ((H - 1 - y) * W + x) as usize;
                for c in 0..3 {
                    worst_cpu = worst_cpu.max((cpu.px[i][c] - want[c]).abs());
                    if let Some(gl) = &gl {
                        worst_gl = worst_gl.max((gl[i * 4 + c] as f64 - want[c]).abs());
                    }
                }
                n += 1;
                lit += usize::from(want.iter().any(|&c| c > 0.05));
            }
        }
        eprintln!("{name}: {n} pixels ({lit} lit), CPU {worst_cpu:.2e}, GL {worst_gl:.2e}");
        assert!(n > 500 && lit > 100, "{name}: too few pixels checked");
        assert!(
            worst_cpu < 1e-6,
            "{name}: the CPU mirror is off by {worst_cpu}"
        );
        // llvmpipe: f32 and 8-bit filter weights.
        assert!(worst_gl < 0.01, "{name}: the shader is off by {worst_gl}");
    }
}

#[test]
fn colormapped_mip_by_main_or_mask_mode() {
    use fluorender::scene::ChannelMask;
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let mask = ball_mask([32, 28, 20], [12.0, 12.0, 9.0], 5.0);
    let pixel_of_centre = |s: &Scene| {
        let m = s
            .camera
            .pixel_from_voxel([32, 28, 20], [1.0; 3], [1.0; 3], W, H);
        let p = m * glam::DVec4::new(12.0, 12.0, 9.0, 1.0);
        let (x, y) = ((p.x / p.w) as u32, (p.y / p.w) as u32);
        ((H - 1 - y) * W + x) as usize
    };
    // Main single colour, mask colormap: the colormapped path (single colour is turned into
    // colormap there), unlike a plain MIP of the same channel.
    let mut s = Scene::new(vec![channel(
        "a",
        blob_volume([12.0, 12.0, 9.0], 6.0),
        [1.0, 0.2, 0.1],
    )]);
    s.channels[0].settings.render_mode = RenderMode::Mip;
    s.channels[0].settings.mask_mode = ColorMode::Colormap;
    s.masks.insert(0, ChannelMask::new(mask.clone()));
    // Against the reference, on this test's one context (`check` makes its own).
    let against_reference = |name: &str, s: &Scene| {
        let gl = gl_render(&gpu, s, settings(256));
        let (max, mean) = diff(&gl, &reference::render(s, &settings(256), W, H));
        eprintln!("{name}: max {max:.4}, mean {mean:.5}");
        assert!(max <= 0.03 && mean <= 3e-4, "{name}: max {max} mean {mean}");
        gl
    };
    let gl = against_reference("mip, mask mode colormap", &s);
    let plain = {
        let mut p = s.clone();
        p.channels[0].settings.mask_mode = ColorMode::SingleColor;
        gl_render(&gpu, &p, settings(256))
    };
    let c = pixel_of_centre(&s);
    assert!(
        (gl[c * 4 + 1] - plain[c * 4 + 1]).abs() > 0.05,
        "mask colormap: the colormapped path is taken ({:?} vs {:?})",
        &gl[c * 4..c * 4 + 3],
        &plain[c * 4..c * 4 + 3]
    );
    // Main colormap, mask single colour: masked voxels encode cm = 0, so the bright masked
    // ball decodes to the rainbow's low end (blue) where the colormap of its intensity is red.
    s.channels[0].settings.main_mode = ColorMode::Colormap;
    s.channels[0].settings.mask_mode = ColorMode::SingleColor;
    let masked = against_reference("mip colormap, mask single colour", &s);
    let unmasked = {
        let mut u = s.clone();
        u.masks.clear();
        gl_render(&gpu, &u, settings(256))
    };
    let (m, u) = (&masked[c * 4..c * 4 + 3], &unmasked[c * 4..c * 4 + 3]);
    assert!(m[2] > 0.2 && m[0] < 0.05, "masked centre is blue: {m:?}");
    assert!(u[0] > 0.2 && u[2] < 0.05, "unmasked centre is red: {u:?}");
}
