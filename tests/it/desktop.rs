//! The desktop window driven by `fluorender --script` under Xvfb: load, change a setting,
//! paint, screenshot, undo, resize and minimise.

use crate::support::{read_png, run, scratch, skip_or_fail, text};
use crate::window::Xvfb;
use fluorender::scene::Scene;
use fluorender::volume::demo::DemoAtlas;
use glam::DVec4;

/// The window pixel where the view's top-left pixel is (left column width, menu bar height).
const VIEW_ORIGIN: (usize, usize) = (
    fluorender::ui::LEFT_W as usize,
    fluorender::ui::MENU_H as usize,
);

/// Pixel of the brightest voxel of demo channel `c` (of `n`) in a `size`² view.
fn brightest_pixel(n: usize, c: usize, size: u32) -> (f64, f64) {
    let atlas = DemoAtlas::with_channels(n);
    let ch = atlas.channel(c);
    let (i, _) = ch
        .voxels
        .iter()
        .enumerate()
        .max_by_key(|(_, v)| **v)
        .unwrap();
    let [bx, by, _] = ch.bbox.size;
    let v = [
        (i as u32 % bx + ch.bbox.offset[0]) as f64 + 0.5,
        ((i as u32 / bx) % by + ch.bbox.offset[1]) as f64 + 0.5,
        (i as u32 / bx / by + ch.bbox.offset[2]) as f64 + 0.5,
    ];
    let scene = Scene::demo(&atlas);
    let m = scene
        .camera
        .pixel_from_voxel(atlas.dims, [1.0; 3], [1.0; 3], size, size);
    let p = m * DVec4::new(v[0], v[1], v[2], 1.0);
    (p.x / p.w, p.y / p.w)
}

fn differing(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(x, y)| x != y)
        .count()
}

#[test]
fn the_window_paints_shows_what_it_renders_and_survives_resizing() {
    let Some(x) = Xvfb::start() else { return };
    let dir = scratch("desktop");
    let size = 128u32;
    let (px, py) = brightest_pixel(4, 2, size);
    let p = |name: &str| dir.join(name);
    let script = serde_json::json!({
        "size": [size, size],
        "actions": [
            { "action": "load-demo", "channels": 4 },
            { "action": "select-channel", "index": 2 },
            { "action": "set-property", "property": "sample_rate", "value": 1.0 },
            { "action": "set-property", "channel": 0, "property": "gamma", "value": 1.5 },
            { "action": "screenshot", "path": p("before.png") },
            { "action": "paint", "r1": 4, "r2": 10, "points": [[px, py], [px + 1.0, py]], "threshold": 0.1 },
            { "action": "screenshot", "path": p("after.png") },
            { "action": "show-panel", "panel": "brush" },
            { "action": "window-screenshot", "path": p("window.png") },
            { "action": "undo" },
            { "action": "screenshot", "path": p("undone.png") },
            { "action": "resize-window", "width": 300, "height": 120 },
            { "action": "orbit", "dx": 20, "dy": 10 },
            { "action": "minimize-window" },
            { "action": "minimize-window", "minimized": false },
            { "action": "resize-window", "width": 900, "height": 500 },
            { "action": "window-screenshot", "path": p("resized.png") }
        ]
    });
    let file = dir.join("script.json");
    std::fs::write(&file, serde_json::to_string(&script).unwrap()).unwrap();
    let env = [("DISPLAY", x.display.as_str())];
    let o = run(
        &[
            "--script",
            file.to_str().unwrap(),
            "--brick-size",
            "64",
            "--log",
            "info",
        ],
        &env,
    );
    if !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("no GL config") {
        skip_or_fail(&format!("no GL window: {}", text(&o)));
        return;
    }
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("ui-frames:"), "{err}");
    assert!(
        err.contains("paint Select:"),
        "the stroke was applied: {err}"
    );

    let (_, _, before) = read_png(&p("before.png"));
    let (_, _, after) = read_png(&p("after.png"));
    let (_, _, undone) = read_png(&p("undone.png"));
    assert!(differing(&before, &after) > 5, "painting shows in the view");
    assert_eq!(undone, before, "undo restores the image");

    // The view inside the window shows the same pixels as the screenshot of the view (the
    // window's path: float base buffer → linear → imgui's sRGB encode → 8-bit back buffer).
    let (ww, wh, win) = read_png(&p("window.png"));
    let want = fluorender::ui::Layout::window_for_view([size, size], fluorender::ui::MENU_H);
    assert_eq!(
        (ww, wh),
        (want[0], want[1]),
        "the window fits the script's view"
    );
    let (ox, oy) = VIEW_ORIGIN;
    let mut worst = 0;
    for y in 0..size as usize {
        for x in 0..size as usize {
            let w = ((oy + y) * ww as usize + ox + x) * 4;
            let s = (y * size as usize + x) * 4;
            for k in 0..3 {
                worst = worst.max((win[w + k] as i32 - after[s + k] as i32).abs());
            }
        }
    }
    assert!(
        worst <= 2,
        "the window's view differs from the screenshot by {worst}"
    );

    // After the resizes the window is still drawn, at its new size, with the panels.
    let (rw, rh, resized) = read_png(&p("resized.png"));
    assert_eq!((rw, rh), (900, 500));
    let lit = resized
        .chunks_exact(4)
        .filter(|q| q[0].max(q[1]).max(q[2]) > 60)
        .count();
    assert!(lit > 1000, "the resized window is drawn ({lit} lit pixels)");
}

#[test]
fn the_window_opens_files_and_reports_bad_ones() {
    let Some(x) = Xvfb::start() else { return };
    let dir = scratch("desktop-files");
    // A small volume with a bright cube in the middle.
    let dims = [24u32, 20, 16];
    let mut v = vec![0u8; 24 * 20 * 16];
    for z in 5..11 {
        for y in 6..14 {
            for x in 8..16 {
                v[(z * 20 + y) * 24 + x] = 200;
            }
        }
    }
    let vol =
        fluorender::volume::Volume::new("cube", dims, fluorender::volume::Voxels::U8(v)).unwrap();
    let nrrd = dir.join("cube.nrrd");
    fluorender::io::write_volume(&nrrd, &vol).unwrap();
    let shot = dir.join("view.png");
    let script = serde_json::json!({
        "size": [96, 96],
        "actions": [
            { "action": "load", "paths": [nrrd] },
            { "action": "screenshot", "path": shot }
        ]
    });
    let file = dir.join("script.json");
    std::fs::write(&file, serde_json::to_string(&script).unwrap()).unwrap();
    let env = [("DISPLAY", x.display.as_str())];
    let o = run(&["--script", file.to_str().unwrap()], &env);
    assert!(o.status.success(), "{}", text(&o));
    let (_, _, px) = read_png(&shot);
    let centre = ((48 * 96 + 48) * 4) as usize;
    assert!(
        px[centre] > 40,
        "the cube shows at the centre: {:?}",
        &px[centre..centre + 4]
    );
    assert_eq!(&px[0..3], &[0, 0, 0], "the corner is background");

    // A file that fails to load is reported, and the script fails with its name.
    let bad = dir.join("bad.nrrd");
    std::fs::write(
        &bad,
        b"NRRD0004\ntype: float\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\n",
    )
    .unwrap();
    let script = serde_json::json!({ "size": [64, 64], "actions": [ { "action": "load", "paths": [bad] } ] });
    std::fs::write(&file, serde_json::to_string(&script).unwrap()).unwrap();
    let o = run(&["--script", file.to_str().unwrap()], &env);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("bad.nrrd"),
        "{}",
        text(&o)
    );

    // Quit closes at once when nothing changed, and asks first when something did (the
    // script goes on, so the screenshot after it is written).
    for (changed, name) in [
        (false, "after-quit-clean.png"),
        (true, "after-quit-changed.png"),
    ] {
        let after = dir.join(name);
        let mut actions = vec![serde_json::json!({ "action": "load", "paths": [nrrd] })];
        if changed {
            actions.push(
                serde_json::json!({ "action": "set-property", "property": "gamma", "value": 2.0 }),
            );
        }
        actions.push(serde_json::json!({ "action": "quit" }));
        actions.push(serde_json::json!({ "action": "screenshot", "path": after }));
        let script = serde_json::json!({ "size": [64, 64], "actions": actions });
        std::fs::write(&file, serde_json::to_string(&script).unwrap()).unwrap();
        let o = run(&["--script", file.to_str().unwrap()], &env);
        assert!(o.status.success(), "{}", text(&o));
        assert_eq!(after.exists(), changed, "quit with changed = {changed}");
    }

    // A file that does not exist is a usage error before any window opens.
    let o = run(&[dir.join("missing.tif").to_str().unwrap()], &env);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

#[test]
fn mouse_drags_and_keys_in_the_window_rotate_pan_paint_and_undo() {
    let Some(x) = Xvfb::start() else { return };
    let dir = scratch("desktop-input");
    let size = 128u32;
    let (px, py) = brightest_pixel(4, 2, size);
    let p = |name: &str| dir.join(name);
    let script = serde_json::json!({
        "size": [size, size],
        "actions": [
            { "action": "load-demo", "channels": 4 },
            { "action": "select-channel", "index": 2 },
            { "action": "screenshot", "path": p("start.png") },
            // Left drag rotates (drawn at interactive quality while moving, then in full).
            { "action": "drag", "from": [30, 64], "to": [80, 70], "steps": 8 },
            { "action": "screenshot", "path": p("rotated.png") },
            { "action": "reset-view" },
            { "action": "screenshot", "path": p("reset.png") },
            // Right drag pans.
            { "action": "drag", "from": [64, 64], "to": [84, 64], "button": "right", "steps": 4 },
            { "action": "screenshot", "path": p("panned.png") },
            { "action": "reset-view" },
            // B turns the brush on; a left drag over the structure paints; Ctrl+Z undoes.
            { "action": "key", "key": "b" },
            { "action": "drag", "from": [px, py], "to": [px + 2.0, py + 1.0], "steps": 3 },
            { "action": "screenshot", "path": p("painted.png") },
            { "action": "key", "key": "z", "ctrl": true },
            { "action": "screenshot", "path": p("undone.png") }
        ]
    });
    let file = dir.join("script.json");
    std::fs::write(&file, serde_json::to_string(&script).unwrap()).unwrap();
    let env = [("DISPLAY", x.display.as_str())];
    let o = run(
        &[
            "--script",
            file.to_str().unwrap(),
            "--brick-size",
            "64",
            "--log",
            "info",
        ],
        &env,
    );
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("paint Select:"), "the drag painted: {err}");
    assert!(err.contains("undo:"), "Ctrl+Z undid: {err}");
    let img = |n: &str| read_png(&p(n)).2;
    let start = img("start.png");
    assert!(
        differing(&start, &img("rotated.png")) > 50,
        "the drag rotated the view"
    );
    assert_eq!(
        img("reset.png"),
        start,
        "reset-view brings the start view back"
    );
    assert!(
        differing(&start, &img("panned.png")) > 50,
        "the right drag panned"
    );
    assert!(
        differing(&start, &img("painted.png")) > 5,
        "the selection shows"
    );
    assert_eq!(img("undone.png"), start, "undo restores the image");
}
