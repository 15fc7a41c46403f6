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

/// The app's Extract and Delete (the brush panel's buttons, `extract` actions) use the same
/// implementation as `calc mask|delete`: 8-bit when the source's max ≤ 255 even for 16-bit
/// samples, 16-bit otherwise, `_EXTRACTED` / `_DELETED`, and deleting from a `_DELETED`
/// channel replaces it in place (FluoRender's `VolumeCalculator` types 5/6/7).
#[test]
fn the_apps_extract_and_delete_type_and_name_results_as_calc_does() {
    use fluorender::analysis::calc;
    use fluorender::volume::{Volume, Voxels};
    let dir = scratch("script-extract");
    let [nx, ny, nz] = [32u32, 32, 12];
    let v: Vec<u16> = (0..nx * ny * nz)
        .map(|i| ((i * 37) % 251) as u16 * ((i % 3 != 0) as u16))
        .collect();
    let low = Volume::new("low.tif", [nx, ny, nz], Voxels::U16(v.clone())).unwrap();
    let high = Volume::new(
        "high.tif",
        [nx, ny, nz],
        Voxels::U16(v.iter().map(|&x| x * 10).collect()),
    )
    .unwrap();
    assert!(low.max_value <= 255.0 && high.max_value > 255.0);
    let (lp, hp) = (dir.join("low.tif"), dir.join("high.tif"));
    fluorender::io::write_volume(&lp, &low).unwrap();
    fluorender::io::write_volume(&hp, &high).unwrap();
    let m = |k: usize| dir.join(format!("m{k}.msk"));
    let project = dir.join("p.vrp");
    let paint = serde_json::json!({ "action": "paint", "mode": "solid", "r1": 12, "r2": 12,
        "points": [[8, 32], [56, 32]] });
    let script = serde_json::json!({
        "size": [64, 64],
        "actions": [
            { "action": "load", "paths": [lp, hp] },
            { "action": "select-channel", "index": 0 },
            paint,
            { "action": "save-mask", "path": m(0) },
            { "action": "extract" },
            { "action": "select-channel", "index": 0 },
            { "action": "extract", "delete": true },
            { "action": "select-channel", "index": 1 },
            paint,
            { "action": "save-mask", "path": m(1) },
            { "action": "extract" },
            { "action": "select-channel", "index": 3 },
            paint,
            { "action": "save-mask", "path": m(3) },
            { "action": "extract", "delete": true },
            { "action": "save-project", "path": project }
        ]
    });
    let file = dir.join("script.json");
    std::fs::write(&file, serde_json::to_string(&script).unwrap()).unwrap();
    let o = run(&["script", file.to_str().unwrap(), "--json"], &[]);
    assert!(o.status.success(), "{}", text(&o));
    let log: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let said = |i: usize| log[i]["description"].as_str().unwrap().to_string();
    assert!(
        said(4).ends_with("into channel 2 (low.tif_EXTRACTED)"),
        "{}",
        said(4)
    );
    assert!(
        said(6).ends_with("into channel 3 (low.tif_DELETED)"),
        "{}",
        said(6)
    );
    assert!(
        said(10).ends_with("into channel 4 (high.tif_EXTRACTED)"),
        "{}",
        said(10)
    );
    assert!(
        said(14).ends_with("into channel 3 (low.tif_DELETED)"),
        "in place: {}",
        said(14)
    );
    // The channels the app made, as the project wrote them, against `calc`.
    let saved = |c: usize| {
        let folder = dir.join("p_data");
        let f = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with(&format!("{c:03}_"))
            })
            .unwrap_or_else(|| panic!("channel {c} not written to {}", folder.display()));
        fluorender::io::read_volume(&f, None, None).unwrap()
    };
    let mask = |k: usize| fluorender::io::read_mask(&m(k)).unwrap();
    let (m0, m1, m3) = (mask(0), mask(1), mask(3));
    assert!(m0.selected() > 100 && m3.selected() > 100);
    let deleted = calc::apply_inverted_mask(&low, &m0).unwrap();
    let twice = calc::apply_inverted_mask(&deleted, &m3).unwrap();
    for (c, want, sixteen) in [
        (2, calc::apply_mask(&low, &m0).unwrap(), false),
        (3, twice, false),
        (4, calc::apply_mask(&high, &m1).unwrap(), true),
    ] {
        let got = saved(c);
        assert_eq!(
            matches!(got.voxels, Voxels::U16(_)),
            sixteen,
            "channel {c}: {:?}",
            got.voxels.sample_type()
        );
        assert_eq!(got.voxels, want.voxels, "channel {c}");
    }
    assert!(
        std::fs::read_dir(dir.join("p_data")).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with("005_")),
        "the second delete made no new channel"
    );
}
