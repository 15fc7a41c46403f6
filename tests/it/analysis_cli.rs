//! `fluorender components | measure | calc | colocalize` end to end through files.

use crate::support::{run, scratch, text};
use fluorender::analysis::components::{components, ComponentOptions, Connectivity};
use fluorender::compute::Backend;
use fluorender::io;
use fluorender::volume::{Mask, Volume, Voxels};
use serde_json::Value;
use std::path::Path;

/// Two 3×3×3 cubes (values 100 and 200) and a single voxel (50) in a 12×8×6 u8 volume.
fn blobs() -> Volume {
    let (nx, ny) = (12usize, 8usize);
    let mut v = vec![0u8; 12 * 8 * 6];
    for z in 1..4 {
        for y in 1..4 {
            for x in 1..4 {
                v[(z * ny + y) * nx + x] = 100;
                v[(z * ny + y) * nx + x + 6] = 200;
            }
        }
    }
    v[(5 * ny + 7) * nx + 11] = 50;
    let mut vol = Volume::new("blobs.tif", [12, 8, 6], Voxels::U8(v)).unwrap();
    vol.spacing = [0.5, 0.5, 2.0];
    vol.unit = "µm".into();
    vol
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn json_of(o: &std::process::Output) -> Value {
    assert!(o.status.success(), "{}", text(o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {}", text(o)))
}

#[test]
fn components_writes_the_table_and_the_labels() {
    let d = scratch("analysis_cli_components");
    let input = d.join("blobs.tif");
    let vol = blobs();
    io::write_volume(&input, &vol).unwrap();
    let (csv, lbl) = (d.join("c.csv"), d.join("c.lbl"));
    let o = run(
        &[
            "components",
            s(&input),
            "--csv",
            s(&csv),
            "--labels",
            s(&lbl),
            "--json",
        ],
        &[],
    );
    let j = json_of(&o);
    assert_eq!(j["components"], 3);
    assert_eq!(j["voxels"], 55);
    let table = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert!(lines[0].starts_with("ID,PosX,PosY,PosZ,SumN,SumI,PhysN,PhysI,SurfN,SurfI,Mean"));
    assert_eq!(lines.len(), 4);
    // Cube 1: centroid (2,2,2) voxels × spacing, 27 voxels, mean 100.
    assert!(lines[1].starts_with("1,1,1,4,27,"), "{}", lines[1]);
    let labels = io::read_labels(&lbl).unwrap();
    let want = components(
        &vol,
        None,
        &ComponentOptions::default(),
        Backend::Rust,
        None,
    )
    .unwrap();
    assert_eq!(labels.labels, want.labels.labels);
    // Above 40 all three remain; the size filter drops the single voxel.
    let tif = d.join("c.tif");
    let o = run(
        &[
            "components",
            s(&input),
            "--threshold",
            "40",
            "--min-size",
            "2",
            "--connectivity",
            "6",
            "--csv",
            s(&d.join("c.tsv")),
            "--labels",
            s(&tif),
            "--json",
        ],
        &[],
    );
    assert_eq!(json_of(&o)["components"], 2);
    let o = run(
        &[
            "components",
            s(&input),
            "--threshold",
            "0.5",
            "--normalized",
            "--csv",
            s(&d.join("n.tsv")),
            "--json",
        ],
        &[],
    );
    assert_eq!(json_of(&o)["components"], 1);
    let tsv = std::fs::read_to_string(d.join("n.tsv")).unwrap();
    assert!(tsv.starts_with("ID\tPosX\t"));
    assert_eq!(io::read_labels(&tif).unwrap().dims, [12, 8, 6]);
}

#[test]
fn components_with_a_mask_the_opencl_backend_and_the_fluorender_method() {
    let d = scratch("analysis_cli_components_mask");
    let input = d.join("blobs.nrrd");
    io::write_volume(&input, &blobs()).unwrap();
    // Mask: only the left half (x < 6) selected.
    let mut m = Mask::empty([12, 8, 6]);
    for (i, v) in m.data.iter_mut().enumerate() {
        *v = if i % 12 < 6 { 255 } else { 0 };
    }
    let msk = d.join("blobs.msk");
    io::write_mask(&msk, &m, [0.5, 0.5, 2.0]).unwrap();
    let csv = d.join("m.csv");
    let o = run(
        &[
            "components",
            s(&input),
            "--mask",
            s(&msk),
            "--csv",
            s(&csv),
            "--json",
        ],
        &[],
    );
    assert_eq!(json_of(&o)["components"], 1);
    let o = run(
        &[
            "components",
            s(&input),
            "--backend",
            "opencl",
            "--csv",
            s(&csv),
            "--json",
        ],
        &[],
    );
    if o.status.success() {
        assert_eq!(json_of(&o)["components"], 3);
    } else {
        assert!(text(&o).contains("OpenCL"), "{}", text(&o));
    }
    let o = run(
        &[
            "components",
            s(&input),
            "--method",
            "fluorender",
            "--threshold",
            "0.3",
            "--normalized",
            "--min-size",
            "5",
            "--csv",
            s(&csv),
            "--json",
        ],
        &[],
    );
    assert_eq!(json_of(&o)["components"], 2);
    let o = run(
        &[
            "components",
            s(&input),
            "--method",
            "fluorender",
            "--backend",
            "opencl",
            "--min-size",
            "5",
            "--csv",
            s(&csv),
            "--json",
        ],
        &[],
    );
    if o.status.success() {
        assert_eq!(json_of(&o)["components"], 1); // only the 200 cube is above 0.5
    } else {
        assert!(text(&o).contains("OpenCL"), "{}", text(&o));
    }
}

#[test]
fn components_on_the_real_spots_file() {
    let p = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/real/neubias/xyz_8bit_binary__spots.tif"
    ));
    if !p.exists() {
        eprintln!("SKIP: {} not present", p.display());
        return;
    }
    let d = scratch("analysis_cli_spots");
    for c in ["6", "18", "26"] {
        let o = run(
            &[
                "components",
                s(p),
                "--connectivity",
                c,
                "--csv",
                s(&d.join(format!("spots{c}.csv"))),
                "--json",
            ],
            &[],
        );
        assert_eq!(json_of(&o)["components"], 18, "at {c}");
    }
    let _ = Connectivity::Six;
}

#[test]
fn measure_rulers_and_profiles() {
    let d = scratch("analysis_cli_measure");
    let input = d.join("blobs.tif");
    io::write_volume(&input, &blobs()).unwrap();
    let rulers = d.join("r.json");
    std::fs::write(
        &rulers,
        r#"{ "rulers": [
            { "name": "across", "kind": "line", "points": [[0, 2, 2], [10, 2, 2]] },
            { "name": "corner", "kind": "protractor", "points": [[2, 0, 0], [0, 0, 0], [0, 2, 0]] },
            { "name": "pin", "kind": "locator", "points": [[2, 2, 2]] } ] }"#,
    )
    .unwrap();
    let csv = d.join("p.csv");
    let o = run(
        &[
            "measure",
            s(&input),
            "--rulers",
            s(&rulers),
            "--profile",
            s(&csv),
            "--json",
        ],
        &[],
    );
    let j = json_of(&o);
    let r = j["rulers"].as_array().unwrap();
    assert_eq!(r[0]["length"], 5.0);
    assert!((r[1]["angle_deg"].as_f64().unwrap() - 90.0).abs() < 1e-9);
    assert!((r[2]["point_intensity"][0].as_f64().unwrap() - 100.0).abs() < 1e-9);
    let p = std::fs::read_to_string(&csv).unwrap();
    assert!(p.starts_with("ruler,index,dist,x,y,z,intensity\n"));
    assert_eq!(p.lines().filter(|l| l.starts_with("across,")).count(), 11);
    let svg = std::fs::read_to_string(d.join("p.svg")).unwrap();
    assert!(svg.contains("<svg"));
    // Plain output is a table; a bad rulers file is an error naming it.
    let o = run(&["measure", s(&input), "--rulers", s(&rulers)], &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("name\tkind\tlength"));
    std::fs::write(
        &rulers,
        "{\"rulers\": [{\"kind\": \"circle\", \"points\": []}]}",
    )
    .unwrap();
    let o = run(&["measure", s(&input), "--rulers", s(&rulers)], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("r.json"), "{}", text(&o));
}

#[test]
fn calc_names_and_writes_results() {
    let d = scratch("analysis_cli_calc");
    let a = d.join("first.tif");
    let b = d.join("second.tif");
    let va = blobs();
    let mut vb = blobs();
    if let Voxels::U8(v) = &mut vb.voxels {
        v.iter_mut().for_each(|x| *x /= 2);
    }
    io::write_volume(&a, &va).unwrap();
    io::write_volume(&b, &vb).unwrap();
    let o = run(&["calc", "sub", s(&a), s(&b), "-o", s(&d)], &[]);
    assert!(o.status.success(), "{}", text(&o));
    let out = d.join("first.tif_SUB_second.tif.tif");
    let r = io::read_volume(&out, None, None).unwrap();
    let (Voxels::U8(rv), Voxels::U8(av)) = (&r.voxels, &va.voxels) else {
        panic!("not 8-bit")
    };
    for (x, y) in rv.iter().zip(av) {
        assert_eq!(*x, y - y / 2);
    }
    for op in ["add", "div", "and"] {
        let o = run(
            &[
                "calc",
                op,
                s(&a),
                s(&b),
                "-o",
                s(&d.join(format!("{op}.nrrd"))),
            ],
            &[],
        );
        assert!(o.status.success(), "{op}: {}", text(&o));
    }
    // Mask from a .msk and from a channel; fill holes.
    let mut m = Mask::empty([12, 8, 6]);
    m.data.iter_mut().step_by(2).for_each(|v| *v = 255);
    let msk = d.join("m.msk");
    io::write_mask(&msk, &m, [0.5, 0.5, 2.0]).unwrap();
    let o = run(
        &["calc", "mask", s(&a), s(&msk), "-o", s(&d.join("e.tif"))],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let e = io::read_volume(&d.join("e.tif"), None, None).unwrap();
    let Voxels::U8(ev) = &e.voxels else { panic!() };
    assert!(ev.iter().skip(1).step_by(2).all(|&v| v == 0));
    let o = run(
        &["calc", "delete", s(&a), s(&b), "-o", s(&d.join("x.tif"))],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let o = run(&["calc", "fill", s(&a), "-o", s(&d.join("f.tif"))], &[]);
    assert!(o.status.success(), "{}", text(&o));
    // Usage errors exit 2.
    let o = run(&["calc", "sub", s(&a), "-o", s(&d.join("y.tif"))], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = run(
        &[
            "components",
            s(&a),
            "--connectivity",
            "8",
            "--csv",
            s(&d.join("z.csv")),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    // A missing input names the file and exits 1.
    let missing = d.join("missing.tif");
    let o = run(
        &["components", s(&missing), "--csv", s(&d.join("z.csv"))],
        &[],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("missing.tif"), "{}", text(&o));
}

#[test]
fn colocalize_prints_the_matrix() {
    let d = scratch("analysis_cli_coloc");
    let a = d.join("a.tif");
    io::write_volume(&a, &blobs()).unwrap();
    let o = run(&["colocalize", s(&a), s(&a), "--count", "--json"], &[]);
    let j = json_of(&o);
    assert_eq!(j["matrix"][0][1], 55.0);
    // Masks: only slices z = 0..3 (the cubes' z = 1, 2: 2 × 2 × 9 voxels).
    let mut m = Mask::empty([12, 8, 6]);
    m.data[..288].iter_mut().for_each(|v| *v = 255);
    let msk = d.join("half.msk");
    io::write_mask(&msk, &m, [0.5, 0.5, 2.0]).unwrap();
    let o = run(
        &[
            "colocalize",
            s(&a),
            s(&a),
            "--count",
            "--mask",
            s(&msk),
            "--mask",
            s(&msk),
            "--json",
        ],
        &[],
    );
    assert_eq!(json_of(&o)["matrix"][0][1], 36.0);
    let o = run(&["colocalize", s(&a), s(&a), "--mask", s(&msk)], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = run(&["colocalize", s(&a), s(&a), "--method", "1"], &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("1: a.tif\t2: a.tif\n"));
}

/// `calc mask|delete` give what the brush's Extract/Delete give (one implementation,
/// FluoRender's `VolumeCalculator::CreateVolumeResult1`): 16-bit if the source's max > 255,
/// else 8-bit; `_EXTRACTED` / `_DELETED`; a `_DELETED` source keeps its name.
#[test]
fn calc_mask_and_delete_are_8_or_16_bit_by_max_and_match_the_brush() {
    let d = scratch("calc-mask-type");
    let mut m = Mask::empty([12, 8, 6]);
    m.data.iter_mut().step_by(3).for_each(|v| *v = 255);
    m.data.iter_mut().skip(1).step_by(3).for_each(|v| *v = 100);
    let msk = d.join("m.msk");
    io::write_mask(&msk, &m, [0.5, 0.5, 2.0]).unwrap();
    let Voxels::U8(b) = blobs().voxels else {
        panic!()
    };
    let low = Volume::new(
        "low.tif",
        [12, 8, 6],
        Voxels::U16(b.iter().map(|&x| x as u16).collect()),
    )
    .unwrap();
    let high = Volume::new(
        "high.tif",
        [12, 8, 6],
        Voxels::U16(b.iter().map(|&x| x as u16 * 16).collect()),
    )
    .unwrap();
    assert_eq!((low.max_value, high.max_value), (200.0, 3200.0));
    for (v, want16) in [(&low, false), (&high, true)] {
        let input = d.join(&v.name);
        io::write_volume(&input, v).unwrap();
        for (op, name) in [("mask", "_EXTRACTED"), ("delete", "_DELETED")] {
            let o = run(&["calc", op, s(&input), s(&msk), "-o", s(&d)], &[]);
            assert!(o.status.success(), "{}", text(&o));
            let out = d.join(format!("{}{name}.tif", v.name));
            let r = io::read_volume(&out, None, None).unwrap();
            let brush = if op == "mask" {
                fluorender::segment::extract_selection(v, &m).unwrap()
            } else {
                fluorender::segment::delete_selection(v, &m).unwrap()
            };
            assert_eq!(
                matches!(r.voxels, Voxels::U16(_)),
                want16,
                "{op} of {}: {:?}",
                v.name,
                r.voxels.sample_type()
            );
            assert_eq!(r.voxels, brush.voxels, "{op} of {}", v.name);
        }
    }
    // Deleting from a `_DELETED` channel keeps its name (FluoRender's type 7).
    let del = d.join("low.tif_DELETED.tif");
    let o = run(&["calc", "delete", s(&del), s(&msk), "-o", s(&d)], &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains(": low.tif_DELETED.tif ("),
        "{}",
        text(&o)
    );
    assert!(d.join("low.tif_DELETED.tif.tif").exists());
    assert!(!d.join("low.tif_DELETED.tif_DELETED.tif").exists());
}
