//! Every output of a view shows the base buffer as it is (reference §2.15): the base buffer is
//! cleared to (background, 1) and the output buffer is blended onto it with SRC_ALPHA /
//! ONE_MINUS_SRC_ALPHA, so its RGB already is the image over the background. One scene, on a
//! black and on a white background; the PNG of `render`, its `--float` TIFF, a `--movie`
//! frame, a script's screenshot and movie frame, the `--gl window` image and the desktop
//! window all agree with the CPU reference's base buffer. Adding `background · (1 − alpha)` a
//! second time (what the 8-bit outputs once did) is off by tens of levels at the ball's rim on
//! white, which each test checks its bound would catch.
//!
//! Bounds set on Mesa 22.3.6 llvmpipe (CI's device): its LINEAR filter on R8 textures uses
//! 8-bit weights and the GL path runs in f32, so single pixels differ by a few levels.

use crate::support::{read_png, run, scratch, text};
use crate::window::Xvfb;
use fluorender::render::reference::{self, ImageF64};
use fluorender::render::volume_renderer::RendererSettings;
use fluorender::scene::{ChannelSettings, Scene, SceneChannel};
use fluorender::volume::{Volume, Voxels};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const SIZE: u32 = 64;
/// Largest difference of one 8-bit channel from the reference (llvmpipe).
const MAX_LEVELS: i32 = 4;
/// Largest mean difference over RGB, levels.
const MEAN_LEVELS: f64 = 0.35;

const BACKGROUNDS: [[f64; 3]; 2] = [[0.0; 3], [1.0; 3]];

/// A Gaussian ball (σ ≈ 4 voxels) in 32×28×20 voxels: a wide rim of partial alpha.
fn ball() -> Volume {
    let mut v = Vec::with_capacity(32 * 28 * 20);
    for z in 0..20 {
        for y in 0..28 {
            for x in 0..32 {
                let d2 = (x as f64 + 0.5 - 16.0).powi(2)
                    + (y as f64 + 0.5 - 14.0).powi(2)
                    + (z as f64 + 0.5 - 10.0).powi(2);
                v.push((255.0 * (-d2 / 36.0).exp()).round() as u8);
            }
        }
    }
    Volume::new("ball", [32, 28, 20], Voxels::U8(v)).unwrap()
}

/// Writes the one-channel project of the ball on `bg` into `dir`.
fn project(dir: &Path, bg: [f64; 3]) -> PathBuf {
    let mut scene = Scene::new(vec![SceneChannel {
        name: "ball".into(),
        source: Arc::new(ball()),
        settings: ChannelSettings::with_color([1.0, 0.55, 0.2]),
    }]);
    scene.background = bg;
    let file = dir.join("ball.vrp");
    fluorender::project::save_scene(&scene, &[], &[], None, &file, &|_, _| {}).unwrap();
    file
}

/// The reference's (output, base) of the project as `render` (capture quality) or the
/// application (scripts, desktop) draws it.
fn reference_of(file: &Path, capture: bool) -> (ImageF64, ImageF64) {
    let mut p = fluorender::project::open(file).unwrap();
    let scene = p.load_scene().scene;
    let settings = RendererSettings {
        brick_size: 64,
        capture,
        ..RendererSettings::default()
    };
    reference::render_with_output(&scene, &settings, SIZE, SIZE)
}

/// The reference's base RGB pixel at (x, y from the top).
fn base_at(base: &ImageF64, x: u32, y: u32) -> [f64; 4] {
    base.px[((base.h - 1 - y) * base.w + x) as usize]
}

/// (max, mean) difference in levels of a top-row-first RGBA8 image (at `origin` in an image
/// `stride` pixels wide) from the reference base's RGB.
fn levels(img: &[u8], stride: u32, origin: (u32, u32), base: &ImageF64) -> (i32, f64) {
    let (mut max, mut sum) = (0i32, 0.0);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let i = (((origin.1 + y) * stride + origin.0 + x) * 4) as usize;
            let want = base_at(base, x, y);
            for c in 0..3 {
                let w = (want[c].clamp(0.0, 1.0) * 255.0).round() as i32;
                let d = (img[i + c] as i32 - w).abs();
                max = max.max(d);
                sum += d as f64;
            }
        }
    }
    (max, sum / (SIZE * SIZE * 3) as f64)
}

/// The largest error, in levels, compositing the background a second time would add:
/// `255 · bg · (1 − base.a)`; base.a = a'² + 1 − a' for coverage a'.
fn double_composite_error(base: &ImageF64, bg: [f64; 3]) -> f64 {
    base.px
        .iter()
        .map(|p| 255.0 * bg[0] * (1.0 - p[3].clamp(0.0, 1.0)))
        .fold(0.0, f64::max)
}

fn check_png(what: &str, path: &Path, base: &ImageF64) {
    let (w, h, px) = read_png(path);
    assert_eq!((w, h), (SIZE, SIZE), "{what}: size");
    let (max, mean) = levels(&px, SIZE, (0, 0), base);
    eprintln!("{what}: max {max} levels, mean {mean:.3}");
    assert!(
        max <= MAX_LEVELS && mean <= MEAN_LEVELS,
        "{what}: differs from the reference's base buffer by up to {max} levels (mean {mean:.3})"
    );
}

#[test]
fn every_headless_output_shows_the_base_buffer() {
    let size = format!("{SIZE}x{SIZE}");
    for bg in BACKGROUNDS {
        let dir = scratch(&format!("output-paths-{}", bg[0]));
        let file = project(&dir, bg);
        let (output, base) = reference_of(&file, true);
        let corner = base_at(&base, 0, 0);
        assert_eq!(&corner[0..3], &bg, "the corner is background");
        if bg == [1.0; 3] {
            let e = double_composite_error(&base, bg);
            assert!(
                e > 40.0,
                "the rim must show a double composite ({e:.1} levels)"
            );
        }

        // `render`: the PNG, a movie frame (frame 0 is the unturned view), the float image.
        let png = dir.join("render.png");
        let tif = dir.join("render.tif");
        let movie = dir.join("movie");
        let o = run(
            &[
                "--gl",
                "osmesa",
                "render",
                "--project",
                file.to_str().unwrap(),
                "--size",
                &size,
                "--brick-size",
                "64",
                "-o",
                png.to_str().unwrap(),
                "--float",
                tif.to_str().unwrap(),
                "--movie",
                movie.to_str().unwrap(),
                "--frames",
                "2",
                "--degrees",
                "90",
            ],
            &[],
        );
        assert!(o.status.success(), "{}", text(&o));
        check_png(&format!("render PNG on {bg:?}"), &png, &base);
        check_png(
            &format!("render --movie frame 0 on {bg:?}"),
            &movie.join("frame_0000.png"),
            &base,
        );
        // The float TIFF: R, G, B the base buffer, A the output buffer's coverage.
        let planes: Vec<Vec<f32>> = (0..4)
            .map(|c| {
                let v = fluorender::io::read_volume(&tif, Some(c), None).unwrap();
                assert_eq!(v.dims, [SIZE, SIZE, 1]);
                match v.voxels {
                    Voxels::F32(p) => p,
                    _ => panic!("float expected"),
                }
            })
            .collect();
        let mut worst = [0.0f64; 4];
        for y in 0..SIZE {
            for x in 0..SIZE {
                let i = (y * SIZE + x) as usize;
                let b = base_at(&base, x, y);
                let a = base_at(&output, x, y)[3];
                for c in 0..3 {
                    worst[c] = worst[c].max((planes[c][i] as f64 - b[c]).abs());
                }
                worst[3] = worst[3].max((planes[3][i] as f64 - a).abs());
            }
        }
        eprintln!("render --float on {bg:?}: worst {worst:?}");
        assert!(
            worst.iter().all(|&d| d <= MAX_LEVELS as f64 / 255.0),
            "--float differs from the reference's base RGB / output alpha by {worst:?}"
        );

        // A script: the project, a screenshot and a one-frame movie (application settings).
        let (_, app_base) = reference_of(&file, false);
        let shot = dir.join("shot.png");
        let script = serde_json::json!({
            "size": [SIZE, SIZE],
            "actions": [
                { "action": "open-project", "path": file },
                { "action": "screenshot", "path": shot },
                { "action": "export-movie", "dir": dir.join("script-movie"), "frames": 1 }
            ]
        });
        let sf = dir.join("script.json");
        std::fs::write(&sf, serde_json::to_string(&script).unwrap()).unwrap();
        let o = run(&["--gl", "osmesa", "script", sf.to_str().unwrap()], &[]);
        assert!(o.status.success(), "{}", text(&o));
        check_png(&format!("script screenshot on {bg:?}"), &shot, &app_base);
        check_png(
            &format!("script movie frame on {bg:?}"),
            &dir.join("script-movie").join("frame_0000.png"),
            &app_base,
        );
    }
}

#[test]
fn window_outputs_show_the_base_buffer() {
    let Some(x) = Xvfb::start() else { return };
    let env = [("DISPLAY", x.display.as_str())];
    let size = format!("{SIZE}x{SIZE}");
    for bg in BACKGROUNDS {
        let dir = scratch(&format!("output-paths-window-{}", bg[0]));
        let file = project(&dir, bg);
        // `render --gl window`: the base buffer blitted into the window and read back (GL
        // rounds that conversion itself: one more level).
        let (_, base) = reference_of(&file, true);
        let png = dir.join("window-render.png");
        let o = run(
            &[
                "--gl",
                "window",
                "render",
                "--project",
                file.to_str().unwrap(),
                "--size",
                &size,
                "--brick-size",
                "64",
                "-o",
                png.to_str().unwrap(),
            ],
            &env,
        );
        assert!(o.status.success(), "{}", text(&o));
        let (_, _, px) = read_png(&png);
        let (max, mean) = levels(&px, SIZE, (0, 0), &base);
        eprintln!("render --gl window on {bg:?}: max {max}, mean {mean:.3}");
        assert!(
            max <= MAX_LEVELS + 1 && mean <= MEAN_LEVELS,
            "--gl window: {max} levels"
        );

        // The desktop: the view inside the window (present.frag, then imgui's sRGB encode).
        let (_, app_base) = reference_of(&file, false);
        let shot = dir.join("desktop-window.png");
        let script = serde_json::json!({
            "size": [SIZE, SIZE],
            "actions": [
                { "action": "open-project", "path": file },
                { "action": "window-screenshot", "path": shot }
            ]
        });
        let sf = dir.join("desktop.json");
        std::fs::write(&sf, serde_json::to_string(&script).unwrap()).unwrap();
        let o = run(
            &["--script", sf.to_str().unwrap(), "--brick-size", "64"],
            &env,
        );
        assert!(o.status.success(), "{}", text(&o));
        let (ww, _, win) = read_png(&shot);
        let origin = (fluorender::ui::LEFT_W as u32, fluorender::ui::MENU_H as u32);
        let (max, mean) = levels(&win, ww, origin, &app_base);
        eprintln!("desktop window on {bg:?}: max {max}, mean {mean:.3}");
        // The sRGB round trip through the 8-bit back buffer: one more level.
        assert!(
            max <= MAX_LEVELS + 1 && mean <= MEAN_LEVELS,
            "desktop window: {max} levels"
        );
    }
}
