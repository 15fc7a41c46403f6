//! `fluorender info` and `fluorender convert` through the binary: the documented JSON fields,
//! conversions that keep every voxel, and errors with exit status 1 (2 for usage).

use crate::support::{run, scratch, text};
use fluorender::io;
use std::path::PathBuf;

fn fixture(name: &str) -> String {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/tiff"))
        .join(name)
        .display()
        .to_string()
}

#[test]
fn info_json_has_the_documented_fields() {
    let o = run(
        &[
            "info",
            "--json",
            &fixture("imagej_tzc.tif"),
            &fixture("ome_tczyx.ome.tif"),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["schema"], 1);
    let f = &v["files"][0];
    assert_eq!(f["ok"], true);
    assert_eq!(f["format"], "imagej-tiff");
    assert_eq!(f["dims"], serde_json::json!([21, 19, 3]));
    assert_eq!(f["channels"], 2);
    assert_eq!(f["time_points"], 2);
    assert_eq!(f["sample_type"], "u16");
    assert_eq!(f["spacing"], serde_json::json!([0.25, 0.25, 1.5]));
    assert_eq!(f["unit"], "um");
    assert_eq!(f["bytes_per_channel"], 21 * 19 * 3 * 2);
    assert!(f["value_range"][1].as_f64().unwrap() > 0.0);
    let c = &f["channel_info"][1];
    assert_eq!(c["name"], "imagej_tzc.tif_Ch2");
    assert_eq!(c["max_value"], 3000.0);
    assert!(c["scalar_scale"].as_f64().is_some() && c["value_range"].is_array());
    let g = &v["files"][1];
    assert_eq!(g["format"], "ome-tiff");
    assert_eq!(g["channel_info"][2]["label"], "rfp");
    // Header only: no ranges.
    let o = run(
        &["info", "--json", "--header-only", &fixture("u8_lzw.tif")],
        &[],
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["files"][0]["value_range"].is_null());
    // Text output names the format.
    let o = run(&["info", &fixture("u8_tiles.tif")], &[]);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("37×40×4"),
        "{}",
        text(&o)
    );
}

#[test]
fn convert_keeps_every_voxel() {
    let d = scratch("io_cli_convert");
    let src = fixture("imagej_tzc.tif");
    let orig = io::open(std::path::Path::new(&src)).unwrap();
    // Whole hyperstack to TIFF (LZW) and back.
    let tif = d.join("all.tif");
    let o = run(
        &[
            "convert",
            &src,
            "-o",
            &tif.display().to_string(),
            "--compress",
            "lzw",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let back = io::open(&tif).unwrap();
    assert_eq!((back.info.channels.len(), back.info.time_points), (2, 2));
    assert_eq!(back.info.channels[0].spacing, [0.25, 0.25, 1.5]);
    for c in 0..2 {
        for t in 0..2 {
            assert_eq!(
                back.read(c, t).unwrap().voxels,
                orig.read(c, t).unwrap().voxels,
                "c{c} t{t}"
            );
        }
    }
    // One time point of every channel to NRRD (gzip), one channel to a detached header.
    let nrrd = d.join("t1.nrrd");
    let o = run(
        &[
            "convert",
            &src,
            "-o",
            &nrrd.display().to_string(),
            "--time",
            "1",
            "--compress",
            "deflate",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let n = io::open(&nrrd).unwrap();
    assert_eq!(n.info.channels.len(), 2);
    assert_eq!(
        n.read(1, 0).unwrap().voxels,
        orig.read(1, 1).unwrap().voxels
    );
    let nhdr = d.join("c1.nhdr");
    let o = run(
        &[
            "convert",
            &nrrd.display().to_string(),
            "-o",
            &nhdr.display().to_string(),
            "--channel",
            "1",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(d.join("c1.raw").exists());
    assert_eq!(
        io::read_volume(&nhdr, None, None).unwrap().voxels,
        orig.read(1, 1).unwrap().voxels
    );
}

#[test]
fn convert_errors() {
    let d = scratch("io_cli_errors");
    let src = fixture("imagej_tzc.tif");
    let out = d.join("x.nrrd").display().to_string();
    let o = run(&["convert", &src, "-o", &out], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--time"),
        "{}",
        text(&o)
    );
    let o = run(
        &["convert", &src, "-o", &out, "--channel", "9", "--time", "0"],
        &[],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("channel 9 does not exist"),
        "{}",
        text(&o)
    );
    let o = run(
        &[
            "convert",
            &src,
            "-o",
            &out,
            "--time",
            "0",
            "--compress",
            "lzw",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = run(
        &[
            "convert",
            &src,
            "-o",
            &d.join("x.png").display().to_string(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("unknown format"),
        "{}",
        text(&o)
    );
    let o = run(&["info", &d.join("missing.tif").display().to_string()], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("missing.tif"),
        "{}",
        text(&o)
    );
}
