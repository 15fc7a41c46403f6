//! The analysis and rulers actions of the app (`components`, `add-ruler-point`, …) driven by
//! `fluorender script`, checked against the `components` and `measure` commands.

use crate::support::{read_png, run, scratch, skip_or_fail, text};
use fluorender::io;
use fluorender::scene::Camera;
use fluorender::volume::{Volume, Voxels};
use glam::DVec4;
use serde_json::{json, Value};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs a script (`size`, actions) and returns its JSON log.
fn script(dir: &Path, size: [u32; 2], actions: Value) -> Value {
    let file = dir.join("script.json");
    let body = json!({ "size": size, "actions": actions });
    std::fs::write(&file, serde_json::to_string(&body).unwrap()).unwrap();
    let o = run(&["script", s(&file), "--json"], &[]);
    assert!(o.status.success(), "script failed: {}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Asserts two component tables (CSV text) are the same, character for character:
/// `stats::analyze` sums integer samples as integers, so its table does not depend on the
/// order its threads add them in.
fn same_table(a: &str, b: &str, what: &str) {
    let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    assert_eq!(la.len(), lb.len(), "{what}: row counts differ");
    for (ra, rb) in la.iter().zip(&lb) {
        assert_eq!(ra, rb, "{what}");
    }
}

/// Blobs of different brightness and size plus sparse noise in a 48×40×24 u8 volume.
fn blobs() -> Volume {
    let [nx, ny, nz] = [48usize, 40, 24];
    let mut v = vec![0u8; nx * ny * nz];
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as u32
    };
    for x in v.iter_mut() {
        if rnd() % 50 == 0 {
            *x = (rnd() % 120) as u8;
        }
    }
    for b in 0..14u32 {
        let c = [
            4 + rnd() as usize % (nx - 8),
            4 + rnd() as usize % (ny - 8),
            3 + rnd() as usize % (nz - 6),
        ];
        let r = 1 + (b % 4) as usize;
        let val = 90 + (rnd() % 160) as u8;
        for z in c[2] - r.min(c[2])..=(c[2] + r).min(nz - 1) {
            for y in c[1] - r..=c[1] + r {
                for x in c[0] - r..=c[0] + r {
                    let d2 = (x as i64 - c[0] as i64).pow(2)
                        + (y as i64 - c[1] as i64).pow(2)
                        + (z as i64 - c[2] as i64).pow(2);
                    if d2 <= (r * r) as i64 {
                        v[(z * ny + y) * nx + x] = val;
                    }
                }
            }
        }
    }
    let mut vol = Volume::new("blobs.tif", [48, 40, 24], Voxels::U8(v)).unwrap();
    vol.spacing = [0.5, 0.5, 1.5];
    vol
}

#[test]
fn components_from_a_script_match_the_components_command() {
    let d = scratch("app_analysis_components");
    let input = d.join("blobs.tif");
    io::write_volume(&input, &blobs()).unwrap();
    for (conn, min_size) in [(6u32, None), (26, Some(3u64))] {
        let ui_csv = d.join(format!("ui{conn}.csv"));
        let cli_csv = d.join(format!("cli{conn}.csv"));
        let log = script(
            &d,
            [64, 64],
            json!([
                { "action": "load", "paths": [input] },
                { "action": "components", "threshold": 0.2, "connectivity": conn,
                  "min_size": min_size },
                { "action": "export-components", "path": ui_csv },
                { "action": "clear-components" }
            ]),
        );
        let mut args = vec![
            "components".to_string(),
            s(&input).into(),
            "--normalized".into(),
            "--threshold".into(),
            "0.2".into(),
            "--connectivity".into(),
            conn.to_string(),
            "--csv".into(),
            s(&cli_csv).into(),
        ];
        if let Some(m) = min_size {
            args.extend(["--min-size".into(), m.to_string()]);
        }
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&argv, &[]);
        assert!(o.status.success(), "{}", text(&o));
        let ui = std::fs::read_to_string(&ui_csv).unwrap();
        let cli = std::fs::read_to_string(&cli_csv).unwrap();
        let rows = ui.lines().count() - 1;
        assert!(rows >= 5, "{conn}: only {rows} components:\n{ui}");
        same_table(&ui, &cli, &format!("{conn}-connected"));
        let said = log[1]["description"].as_str().unwrap();
        assert!(said.contains(&format!(": {rows} components")), "{said}");
        assert_eq!(log[3]["description"], "component labels cleared");
    }
}

#[test]
fn the_labels_show_in_the_view_until_cleared() {
    let d = scratch("app_analysis_view");
    let input = d.join("blobs.tif");
    io::write_volume(&input, &blobs()).unwrap();
    let [before, shown, cleared] =
        ["before", "shown", "cleared"].map(|n| d.join(format!("{n}.png")));
    let file = d.join("script.json");
    let body = json!({ "size": [96, 96], "actions": [
        { "action": "load", "paths": [input] },
        { "action": "set-property", "property": "sample_rate", "value": 1.0 },
        { "action": "screenshot", "path": before },
        { "action": "components", "threshold": 0.2, "connectivity": 26 },
        { "action": "screenshot", "path": shown },
        { "action": "clear-components" },
        { "action": "screenshot", "path": cleared } ] });
    std::fs::write(&file, serde_json::to_string(&body).unwrap()).unwrap();
    let o = run(&["script", s(&file)], &[]);
    if !o.status.success() {
        skip_or_fail(&format!("script with screenshots failed: {}", text(&o)));
        return;
    }
    let (b, l, c) = (
        read_png(&before).2,
        read_png(&shown).2,
        read_png(&cleared).2,
    );
    let changed = b
        .chunks_exact(4)
        .zip(l.chunks_exact(4))
        .filter(|(x, y)| x != y)
        .count();
    assert!(changed > 50, "the label colours changed {changed} pixels");
    assert_eq!(c, b, "clearing brings back the channel's own colours");
}

#[test]
fn components_in_the_selection_match_the_command_with_that_mask() {
    let d = scratch("app_analysis_selection");
    let input = d.join("blobs.tif");
    io::write_volume(&input, &blobs()).unwrap();
    let (mask, ui_csv, all_csv, cli_csv) = (
        d.join("m.msk"),
        d.join("ui.csv"),
        d.join("all.csv"),
        d.join("cli.csv"),
    );
    // A solid stroke across the middle of the view selects a band of the volume.
    let log = script(
        &d,
        [96, 96],
        json!([
            { "action": "load", "paths": [input] },
            { "action": "paint", "mode": "solid", "r1": 18, "r2": 18,
              "points": [[10, 48], [86, 48]] },
            { "action": "save-mask", "path": mask },
            { "action": "components", "threshold": 0.2, "connectivity": 18, "selection": true },
            { "action": "export-components", "path": ui_csv },
            { "action": "components", "threshold": 0.2, "connectivity": 18 },
            { "action": "export-components", "path": all_csv }
        ]),
    );
    assert!(
        log[1]["selected_voxels"].as_u64().unwrap() > 1000,
        "{}",
        log[1]
    );
    let o = run(
        &[
            "components",
            s(&input),
            "--normalized",
            "--threshold",
            "0.2",
            "--connectivity",
            "18",
            "--mask",
            s(&mask),
            "--csv",
            s(&cli_csv),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let ui = std::fs::read_to_string(&ui_csv).unwrap();
    let all = std::fs::read_to_string(&all_csv).unwrap();
    same_table(
        &ui,
        &std::fs::read_to_string(&cli_csv).unwrap(),
        "components",
    );
    let (n_sel, n_all) = (ui.lines().count() - 1, all.lines().count() - 1);
    assert!(
        0 < n_sel && n_sel < n_all,
        "{n_sel} components in the selection, {n_all} in all"
    );
    // Without a selection, asking for one is an error naming what to do.
    let file = d.join("bad.json");
    std::fs::write(
        &file,
        serde_json::to_string(&json!({ "actions": [
            { "action": "load", "paths": [input] },
            { "action": "components", "selection": true } ] }))
        .unwrap(),
    )
    .unwrap();
    let o = run(&["script", s(&file)], &[]);
    assert!(!o.status.success());
    assert!(text(&o).contains("no selection"), "{}", text(&o));
}

/// A rod of 200 along x from x = 10 to 50 at y = 20, z = 15, in dim noise (≤ 40), 64×48×32,
/// spacing 0.5 × 0.5 × 2.
fn rod() -> Volume {
    let [nx, ny, nz] = [64usize, 48, 32];
    let mut v = vec![0u8; nx * ny * nz];
    let mut seed = 7u64;
    for x in v.iter_mut() {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        *x = ((seed >> 33) % 41) as u8;
    }
    for x in 10..=50 {
        v[(15 * ny + 20) * nx + x] = 200;
    }
    let mut vol = Volume::new("rod.tif", [64, 48, 32], Voxels::U8(v)).unwrap();
    vol.spacing = [0.5, 0.5, 2.0];
    vol
}

#[test]
fn a_ruler_clicked_on_a_rod_measures_its_length() {
    let d = scratch("app_analysis_ruler");
    let input = d.join("rod.tif");
    let vol = rod();
    io::write_volume(&input, &vol).unwrap();
    let size = [220u32, 180];
    // The app's camera after loading (fit to the first channel) and the script's orbit.
    let mut cam = Camera::fit(vol.dims, vol.spacing);
    cam.orbit(25.0, 15.0);
    let m = cam.pixel_from_voxel(vol.dims, vol.spacing, [1.0; 3], size[0], size[1]);
    let px = |x: f64| {
        let p = m * DVec4::new(x + 0.5, 20.5, 15.5, 1.0);
        json!([p.x / p.w, p.y / p.w])
    };
    let click = |x: f64, kind: &str| json!({ "action": "add-ruler-point", "x": px(x)[0], "y": px(x)[1], "kind": kind });
    let (tsv, rulers) = (d.join("r.tsv"), d.join("r.json"));
    let log = script(
        &d,
        size,
        json!([
            { "action": "load", "paths": [input] },
            { "action": "orbit", "dx": 25, "dy": 15 },
            click(10.0, "line"),
            click(50.0, "line"),
            click(10.0, "polyline"),
            click(30.0, "polyline"),
            click(50.0, "polyline"),
            { "action": "finish-ruler" },
            click(30.0, "locator"),
            { "action": "delete-ruler", "index": 2 },
            { "action": "export-rulers", "path": tsv },
            { "action": "export-rulers", "path": rulers }
        ]),
    );
    assert!(
        log[3]["description"]
            .as_str()
            .unwrap()
            .starts_with("ruler1 (Line): length"),
        "{}",
        log[3]
    );
    let table = std::fs::read_to_string(&tsv).unwrap();
    let lines: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split('\t').collect())
        .collect();
    assert_eq!(lines.len(), 2, "the locator was deleted:\n{table}");
    // 40 voxels of 0.5 = 20, within one voxel (0.5) at each end.
    for l in &lines {
        let len: f64 = l[3].parse().unwrap();
        assert!((len - 20.0).abs() <= 1.0, "{}: length {len}\n{table}", l[0]);
    }
    assert_eq!(lines[0][1], "line");
    assert_eq!(lines[1][1], "polyline");
    let line_points: Vec<&str> = lines[0][6].split("; ").collect();
    for p in &line_points {
        // Both points are on the rod.
        assert!(p.ends_with(" 20 15"), "{p} is off the rod\n{table}");
    }
    // `measure` on the exported rulers file gives the same lengths.
    let o = run(
        &["measure", s(&input), "--rulers", s(&rulers), "--json"],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    for (i, l) in lines.iter().enumerate() {
        let want: f64 = l[3].parse().unwrap();
        let got = j["rulers"][i]["length"].as_f64().unwrap();
        assert!((got - want).abs() < 1e-9, "ruler {i}: {got} vs {want}");
    }
}

/// The rows of an exported rulers table: (name, kind, length, points as numbers).
fn ruler_rows(path: &Path) -> Vec<(String, String, f64, Vec<f64>)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            let pts = c[6]
                .split(|ch: char| ch == ';' || ch.is_whitespace())
                .filter(|x| !x.is_empty())
                .map(|x| x.parse().unwrap())
                .collect();
            (c[0].into(), c[1].into(), c[3].parse().unwrap(), pts)
        })
        .collect()
}

#[test]
fn rulers_are_saved_in_the_project_and_opened_again() {
    let d = scratch("app_analysis_ruler_project");
    let input = d.join("rod.tif");
    let vol = rod();
    io::write_volume(&input, &vol).unwrap();
    let size = [220u32, 180];
    let mut cam = Camera::fit(vol.dims, vol.spacing);
    cam.orbit(25.0, 15.0);
    let m = cam.pixel_from_voxel(vol.dims, vol.spacing, [1.0; 3], size[0], size[1]);
    let click = |x: f64, kind: &str| {
        let p = m * DVec4::new(x + 0.5, 20.5, 15.5, 1.0);
        json!({ "action": "add-ruler-point", "x": p.x / p.w, "y": p.y / p.w, "kind": kind })
    };
    let (project, before, after) = (d.join("p.vrp"), d.join("a.tsv"), d.join("b.tsv"));
    script(
        &d,
        size,
        json!([
            { "action": "load", "paths": [input] },
            { "action": "orbit", "dx": 25, "dy": 15 },
            click(10.0, "line"),
            click(50.0, "line"),
            click(10.0, "polyline"),
            click(30.0, "polyline"),
            click(50.0, "polyline"),
            { "action": "finish-ruler" },
            { "action": "export-rulers", "path": before },
            { "action": "save-project", "path": project }
        ]),
    );
    let xml = std::fs::read_to_string(&project).unwrap();
    assert!(
        xml.contains("<rulers>") && xml.contains("<branches0>"),
        "{xml}"
    );
    let log = script(
        &d,
        size,
        json!([
            { "action": "open-project", "path": project },
            { "action": "export-rulers", "path": after }
        ]),
    );
    assert!(
        log[0]["description"]
            .as_str()
            .unwrap()
            .contains("2 ruler(s)"),
        "{}",
        log[0]
    );
    let (a, b) = (ruler_rows(&before), ruler_rows(&after));
    assert_eq!(a.len(), 2);
    assert_eq!(a.len(), b.len());
    for (ra, rb) in a.iter().zip(&b) {
        assert_eq!((&ra.0, &ra.1), (&rb.0, &rb.1));
        assert!((ra.2 - rb.2).abs() < 1e-9, "{ra:?} vs {rb:?}");
        assert_eq!(ra.3.len(), rb.3.len());
        for (x, y) in ra.3.iter().zip(&rb.3) {
            assert!((x - y).abs() < 1e-9, "{ra:?} vs {rb:?}");
        }
    }

    // A project as FluoRender 2.34 writes it (`Project::SaveRulerList`): world coordinates
    // (voxel × spacing 0.5 × 0.5 × 2), a line from x = 10 to 50 voxels on the rod.
    let start = xml.find("<rulers>").unwrap();
    let end = xml.find("</rulers>").unwrap() + "</rulers>".len();
    let fluo = format!(
        "{}{}{}",
        &xml[..start],
        "<rulers><num>1</num><_0><name>Ruler 1</name><group>0</group><type>1</type>\
<display>1</display><transient>1</transient><time>0</time><info_names></info_names>\
<info_values></info_values><use_color>0</use_color><color>[1;1;1]</color><interp>0</interp>\
<num>1</num><branches><num>1</num></branches><branches0><num>2</num><time_point>1</time_point>\
<point0><num>1</num><locked>0</locked><id>1</id><tp0_time>0</tp0_time><tp0_pos>[5;10;30]</tp0_pos></point0>\
<point1><num>1</num><locked>0</locked><id>2</id><tp0_time>0</tp0_time><tp0_pos>[25;10;30]</tp0_pos></point1>\
</branches0></_0></rulers>",
        &xml[end..]
    );
    let (fluo_vrp, fluo_tsv) = (d.join("fluo.vrp"), d.join("fluo.tsv"));
    std::fs::write(&fluo_vrp, fluo).unwrap();
    script(
        &d,
        size,
        json!([
            { "action": "open-project", "path": fluo_vrp },
            { "action": "export-rulers", "path": fluo_tsv }
        ]),
    );
    let r = ruler_rows(&fluo_tsv);
    assert_eq!(r.len(), 1);
    assert_eq!((r[0].0.as_str(), r[0].1.as_str()), ("Ruler 1", "line"));
    assert!((r[0].2 - 20.0).abs() < 1e-9, "{r:?}");
    assert_eq!(r[0].3, vec![10.0, 20.0, 15.0, 50.0, 20.0, 15.0]);
    let o = run(&["project-info", s(&fluo_vrp)], &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("ruler \"Ruler 1\" (type 1): 2 point(s), length 20"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_click_beside_the_volume_is_an_error_and_finish_needs_points() {
    let d = scratch("app_analysis_ruler_errors");
    let input = d.join("rod.tif");
    io::write_volume(&input, &rod()).unwrap();
    for (actions, want) in [
        (
            json!([{ "action": "load", "paths": [input] },
                   { "action": "add-ruler-point", "x": -50, "y": 3 }]),
            "no voxel of channel 0 along the view ray",
        ),
        (
            json!([{ "action": "load", "paths": [input] }, { "action": "finish-ruler" }]),
            "no ruler is being placed",
        ),
        (
            json!([{ "action": "load", "paths": [input] },
                   { "action": "delete-ruler", "index": 0 }]),
            "there is no ruler 0",
        ),
    ] {
        let file = d.join("s.json");
        std::fs::write(
            &file,
            serde_json::to_string(&json!({ "size": [64, 64], "actions": actions })).unwrap(),
        )
        .unwrap();
        let o = run(&["script", s(&file)], &[]);
        assert!(!o.status.success(), "{want}: {}", text(&o));
        assert!(text(&o).contains(want), "want {want:?}: {}", text(&o));
    }
}

#[test]
fn the_desktop_runs_components_as_a_job_and_exports_the_same_table() {
    let Some(x) = crate::window::Xvfb::start() else {
        return;
    };
    let d = scratch("app_analysis_desktop");
    let input = d.join("blobs.tif");
    io::write_volume(&input, &blobs()).unwrap();
    let (ui_csv, cli_csv, shot) = (d.join("ui.csv"), d.join("cli.csv"), d.join("window.png"));
    let file = d.join("script.json");
    let body = json!({ "size": [96, 96], "actions": [
        { "action": "load", "paths": [input] },
        { "action": "show-panel", "panel": "analysis" },
        { "action": "components", "threshold": 0.2, "connectivity": 18 },
        { "action": "export-components", "path": ui_csv },
        { "action": "channel-stats" },
        { "action": "window-screenshot", "path": shot } ] });
    std::fs::write(&file, serde_json::to_string(&body).unwrap()).unwrap();
    let env = [("DISPLAY", x.display.as_str())];
    let o = run(&["--script", s(&file)], &env);
    if !o.status.success() {
        skip_or_fail(&format!("the desktop script failed: {}", text(&o)));
        return;
    }
    let o = run(
        &[
            "components",
            s(&input),
            "--normalized",
            "--threshold",
            "0.2",
            "--connectivity",
            "18",
            "--csv",
            s(&cli_csv),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let ui = std::fs::read_to_string(&ui_csv).unwrap();
    assert!(ui.lines().count() > 5, "{ui}");
    same_table(
        &ui,
        &std::fs::read_to_string(&cli_csv).unwrap(),
        "components",
    );
    let (w, h, _) = read_png(&shot);
    assert!(w > 96 && h > 96, "window screenshot {w}×{h}");
}
