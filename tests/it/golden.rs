//! Golden images of canonical scenes, tolerance-compared; `UPDATE_GOLDEN=1` rewrites them.
//! On failure the actual image and a difference image are written next to the scratch folder.
//!
//! Bounds set on Mesa 22.3.6 llvmpipe (CI's device), where OSMesa and EGL are bit-identical:
//! any pixel may differ by at most 2 levels per channel, and at most 0.5 % of pixels by more
//! than 1 — room for another Mesa point release, not for a changed transfer function.

use crate::support::{disk_assets, headless_gpu, read_png, repo, scratch};
use fluorender::gpu::GlBackend;
use fluorender::render::image_out;
use fluorender::render::volume_renderer::{RendererSettings, VolumeRenderer};
use fluorender::scene::{MixMode, RenderMode, Scene};
use fluorender::volume::demo::DemoAtlas;

const SIZE: u32 = 96;

fn canonical(name: &str) -> Scene {
    let mut s = Scene::demo(&DemoAtlas::with_channels(12));
    for c in &mut s.channels {
        c.settings.sample_rate = 1.0;
    }
    match name {
        "demo_dvr" => {}
        "demo_mip" => {
            for c in &mut s.channels {
                c.settings.render_mode = RenderMode::Mip;
            }
        }
        "demo_depth_rotated" => {
            s.mix = MixMode::Depth;
            s.camera.obj_rot = [25.0, -35.0, 0.0];
            s.camera.scale = 1.4;
        }
        other => panic!("no canonical scene {other}"),
    }
    s
}

fn check(name: &str) {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let scene = canonical(name);
    let settings = RendererSettings {
        brick_size: 64,
        ..RendererSettings::default()
    };
    let mut r = VolumeRenderer::new(&gpu, &disk_assets(), SIZE, SIZE, settings).unwrap();
    r.render(&gpu, &scene).unwrap();
    let actual = image_out::base_to_rgba8(&r.base().read_rgba_f32(), SIZE, SIZE);
    let golden = repo().join("tests/golden").join(format!("{name}.png"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        image_out::write_png(&golden, &actual, SIZE, SIZE).unwrap();
        eprintln!("wrote {}", golden.display());
        return;
    }
    let (w, h, want) = read_png(&golden);
    assert_eq!((w, h), (SIZE, SIZE), "{name}: golden size");
    let mut worst = 0u8;
    let mut over1 = 0usize;
    let mut diff = vec![0u8; actual.len()];
    for (i, (a, b)) in actual.chunks_exact(4).zip(want.chunks_exact(4)).enumerate() {
        let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
        worst = worst.max(d);
        if d > 1 {
            over1 += 1;
        }
        let v = d.saturating_mul(16);
        diff[i * 4..i * 4 + 4].copy_from_slice(&[v, v, v, 255]);
    }
    let ok = worst <= 2 && over1 * 200 <= (SIZE * SIZE) as usize;
    if !ok {
        let dir = scratch(&format!("golden_{name}"));
        image_out::write_png(&dir.join(format!("{name}-actual.png")), &actual, SIZE, SIZE).unwrap();
        image_out::write_png(
            &dir.join(format!("{name}-difference.png")),
            &diff,
            SIZE,
            SIZE,
        )
        .unwrap();
        panic!(
            "{name}: differs from tests/golden (max {worst}, {over1} pixels > 1); actual and difference in {}",
            dir.display()
        );
    }
}

#[test]
fn golden_demo_dvr() {
    check("demo_dvr");
}

#[test]
fn golden_demo_mip() {
    check("demo_mip");
}

#[test]
fn golden_demo_depth_rotated() {
    check("demo_depth_rotated");
}
