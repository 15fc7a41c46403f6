//! `fluorender script`: the application driven without a person.

use crate::support::{read_png, run, scratch, skip_or_fail, text};
use fluorender::scene::Scene;
use fluorender::volume::demo::DemoAtlas;
use glam::DVec4;

#[test]
fn a_script_loads_selects_paints_undoes_and_screenshots() {
    let dir = scratch("script");
    // Aim at the brightest voxel of demo channel 2 through the same camera the app uses.
    let atlas = DemoAtlas::with_channels(4);
    let ch = atlas.channel(2);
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
        .pixel_from_voxel(atlas.dims, [1.0; 3], [1.0; 3], 128, 128);
    let p = m * DVec4::new(v[0], v[1], v[2], 1.0);
    let (px, py) = (p.x / p.w, p.y / p.w);
    let before = dir.join("before.png");
    let after = dir.join("after.png");
    let undone = dir.join("undone.png");
    let mask = dir.join("m.msk");
    let script = serde_json::json!({
        "size": [128, 128],
        "actions": [
            { "action": "load-demo", "channels": 4 },
            { "action": "select-channel", "index": 2 },
            { "action": "set-property", "property": "sample_rate", "value": 1.0 },
            { "action": "screenshot", "path": before },
            { "action": "paint", "r1": 4, "r2": 10, "points": [[px, py], [px + 1.0, py]], "threshold": 0.1 },
            { "action": "save-mask", "path": mask },
            { "action": "screenshot", "path": after },
            { "action": "undo" },
            { "action": "screenshot", "path": undone }
        ]
    });
    let file = dir.join("script.json");
    std::fs::write(&file, serde_json::to_string(&script).unwrap()).unwrap();
    let o = run(&["script", file.to_str().unwrap(), "--json"], &[]);
    if !o.status.success() {
        skip_or_fail(&format!("script failed: {}", text(&o)));
        return;
    }
    let log: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let selected = log[4]["selected_voxels"].as_u64().unwrap();
    assert!(
        selected > 20,
        "the stroke selected {selected} voxels: {}",
        log[4]
    );
    assert_eq!(log[7]["selected_voxels"], 0, "undo clears it");
    let m = fluorender::io::read_mask(&mask).unwrap();
    assert_eq!(m.selected() as u64, selected);
    // The selection shows in the mask colour where it was painted, and undo brings back the
    // image from before.
    let (_, _, b) = read_png(&before);
    let (_, _, a) = read_png(&after);
    let (_, _, u) = read_png(&undone);
    let changed = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(x, y)| x != y)
        .count();
    assert!(changed > 5, "painting changed {changed} pixels");
    assert_eq!(u, b, "undo restores the image");
    // A bad script is a usage error naming the file.
    std::fs::write(&file, r#"{ "actions": [ { "action": "fly" } ] }"#).unwrap();
    let o = run(&["script", file.to_str().unwrap()], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("script.json"));
}
