//! The binary: doctor's JSON, render, exit codes, running without OpenCL.

use crate::support::{in_ci, read_png, run, scratch, skip_or_fail, text};
use serde_json::Value;

fn doctor_json(env: &[(&str, &str)]) -> Value {
    let o = run(&["doctor", "--json", "--self-test"], env);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {}", text(&o)))
}

#[test]
fn doctor_json_has_the_documented_fields() {
    let d = doctor_json(&[]);
    assert_eq!(d["schema"], 1);
    assert_eq!(d["program"]["name"], "fluorender");
    let gl = d["gl"].as_array().unwrap();
    for backend in ["osmesa", "egl"] {
        let p = gl
            .iter()
            .find(|p| p["backend"] == backend)
            .unwrap_or_else(|| panic!("no {backend} probe"));
        if p["ok"] != true {
            skip_or_fail(&format!("{backend}: {}", p["error"]));
            continue;
        }
        let i = &p["info"];
        for key in ["vendor", "renderer", "version", "glsl_version"] {
            assert!(
                i[key].as_str().is_some_and(|s| !s.is_empty()),
                "{backend}.{key}"
            );
        }
        assert!(i["max_3d_texture_size"].as_i64().unwrap() >= 256);
        assert_eq!(i["rgba32f_render"], true);
        assert!(i["key_extensions"]
            .as_object()
            .unwrap()
            .contains_key("GL_KHR_debug"));
        assert!(i["version_number"][0].as_u64().unwrap() >= 3);
    }
    let platforms = d["opencl"]["platforms"].as_array().unwrap();
    if platforms.is_empty() {
        skip_or_fail("no OpenCL platform");
    } else {
        let dev = &platforms[0]["devices"][0];
        for key in [
            "name",
            "vendor",
            "version",
            "driver_version",
            "opencl_c_version",
            "device_type",
        ] {
            assert!(dev[key].as_str().is_some(), "device.{key}");
        }
        assert!(dev["image3d_max"].as_array().unwrap().len() == 3);
        assert!(dev["gl_sharing"].is_boolean() && dev["image3d_write"].is_boolean());
        assert!(d["paths"]["cl_device"].as_str().is_some());
        assert_eq!(d["paths"]["compute"], "opencl");
        // Sharing is decided from the extension string alone.
        let listed = dev["extensions"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e == "cl_khr_gl_sharing");
        assert_eq!(dev["gl_sharing"], listed);
        if !listed {
            assert_eq!(d["paths"]["gl_cl_interop"], "host-copy");
        }
    }
    let st = &d["self_test"]["report"];
    assert_eq!(st["ok"], true, "{}", d["self_test"]);
    assert_eq!(st["mismatches"], 0);
}

#[test]
fn without_any_opencl_platform_the_program_runs_on_rust() {
    // ocl-icd reads its vendor list from this folder: an empty one means no platform at all.
    let empty = scratch("no_icd");
    let d = doctor_json(&[("OCL_ICD_VENDORS", empty.to_str().unwrap())]);
    assert!(d["opencl"]["platforms"].as_array().unwrap().is_empty());
    assert!(d["opencl"]["error"]
        .as_str()
        .unwrap()
        .contains("no OpenCL platform"));
    assert_eq!(d["paths"]["compute"], "rust");
    assert!(d["paths"]["cl_device"].is_null());
    assert_eq!(d["self_test"]["report"]["compute"], "rust");
    assert_eq!(d["self_test"]["report"]["ok"], true);
    // It says so once.
    let o = run(
        &["doctor", "--self-test"],
        &[("OCL_ICD_VENDORS", empty.to_str().unwrap())],
    );
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("no OpenCL device found").count(), 1, "{err}");
}

#[test]
fn exit_codes() {
    // Usage errors: 2.
    assert_eq!(
        run(&["render"], &[]).status.code(),
        Some(2),
        "nothing to render"
    );
    assert_eq!(
        run(&["render", "--demo", "--size", "0x9"], &[])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        run(&["--gl", "vulkan", "doctor"], &[]).status.code(),
        Some(2)
    );
    assert_eq!(run(&["render", "--demo", "0"], &[]).status.code(), Some(2));
    assert_eq!(
        run(&["render", "--demo", "4", "--channels", "9"], &[])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        run(&["render", "--demo", "--rotate", "1,2"], &[])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(run(&["no-such-command"], &[]).status.code(), Some(2));
    // Help and version: 0.
    let h = run(&["--help"], &[]);
    assert_eq!(h.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&h.stdout).contains("doctor"));
    assert_eq!(run(&["--version"], &[]).status.code(), Some(0));
    // Runtime errors: 1, one line naming the file and what to do.
    let o = run(
        &[
            "render",
            "--demo",
            "1",
            "--size",
            "16x16",
            "-o",
            "/nonexistent-dir/x.png",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        line.contains("/nonexistent-dir/x.png") && line.contains("writable"),
        "{line}"
    );
    // An OpenCL device that does not exist: 1, naming what exists.
    let o = run(&["--cl-device", "no-such-gpu", "doctor"], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no-such-gpu"));
}

#[test]
fn render_demo_is_identical_on_osmesa_and_egl() {
    let dir = scratch("render_demo");
    let mut images = Vec::new();
    for gl in ["osmesa", "egl"] {
        let out = dir.join(format!("{gl}.png"));
        let o = run(
            &[
                "--gl",
                gl,
                "render",
                "--demo",
                "12",
                "--size",
                "96x72",
                "--brick-size",
                "64",
                "--sample-rate",
                "0.5",
                "-o",
                out.to_str().unwrap(),
                "--json",
            ],
            &[],
        );
        if !o.status.success() {
            skip_or_fail(&format!("render on {gl} failed: {}", text(&o)));
            return;
        }
        let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(summary["gl_backend"], gl);
        assert_eq!(summary["channels"], 12);
        assert!(summary["bricks_drawn"].as_u64().unwrap() >= 12);
        // Empty bricks of the sparse demo are skipped, never uploaded.
        assert!(
            summary["bricks_empty"].as_u64().unwrap() > summary["bricks_drawn"].as_u64().unwrap()
        );
        assert_eq!(summary["pool"]["uploads"], summary["bricks_drawn"]);
        // The voxel → pixel matrix puts the volume centre at the image centre.
        let m: Vec<f64> = summary["pixel_from_voxel"][0]["matrix"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let (x, y, z) = (128.0, 128.0, 64.0);
        let px =
            (m[0] * x + m[4] * y + m[8] * z + m[12]) / (m[3] * x + m[7] * y + m[11] * z + m[15]);
        let py =
            (m[1] * x + m[5] * y + m[9] * z + m[13]) / (m[3] * x + m[7] * y + m[11] * z + m[15]);
        assert!(
            (px - 48.0).abs() < 1e-6 && (py - 36.0).abs() < 1e-6,
            "centre at ({px}, {py})"
        );
        images.push(read_png(&out));
    }
    let (w, h, a) = &images[0];
    assert_eq!((*w, *h), (96, 72));
    assert_eq!(a, &images[1].2, "OSMesa and EGL images differ");
    let lit = a
        .chunks_exact(4)
        .filter(|p| p[0] as u32 + p[1] as u32 + p[2] as u32 > 30)
        .count();
    assert!(lit > 150, "only {lit} lit pixels");
    assert_eq!(&a[0..4], &[0, 0, 0, 255], "corner should be background");
    let hues: std::collections::BTreeSet<_> = a
        .chunks_exact(4)
        .filter(|p| p[0].max(p[1]).max(p[2]) > 60)
        .map(|p| (p[0] / 64, p[1] / 64, p[2] / 64))
        .collect();
    assert!(
        hues.len() >= 4,
        "channels should have distinct colours: {hues:?}"
    );
    let _ = in_ci();
}

#[test]
fn render_real_file_and_float_output() {
    let data =
        crate::support::repo().join("../shared/data/real/neubias/xyzc_16bit__dna_conf_wf.tif");
    if !data.exists() {
        eprintln!("SKIP: {} absent (shared test data)", data.display());
        return;
    }
    let dir = scratch("render_file");
    let png = dir.join("nuc.png");
    let tif = dir.join("nuc_float.tif");
    let o = run(
        &[
            "render",
            data.to_str().unwrap(),
            "--size",
            "64x64",
            "--sample-rate",
            "1",
            "-o",
            png.to_str().unwrap(),
            "--float",
            tif.to_str().unwrap(),
            "--json",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["channels"], 2, "two channels of the hyperstack");
    // The float output is a readable 4-channel 64×64 TIFF whose alpha is where the nucleus is.
    let alpha = fluorender::io::read_volume(&tif, Some(3), None).unwrap();
    assert_eq!(alpha.dims, [64, 64, 1]);
    let fluorender::volume::Voxels::F32(a) = &alpha.voxels else {
        panic!("float expected")
    };
    let centre = a[32 * 64 + 32];
    let corner = a[0];
    assert!(
        centre > 0.05 && corner == 0.0,
        "alpha centre {centre}, corner {corner}"
    );
    // Both inputs and --demo is a usage error; a missing file a runtime error naming it.
    assert_eq!(
        run(&["render", "--demo", data.to_str().unwrap()], &[])
            .status
            .code(),
        Some(2)
    );
    let o = run(&["render", "/nonexistent/x.tif"], &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/x.tif"));
}

#[test]
fn render_noise_reduction_flag() {
    let dir = scratch("render_noise_reduction");
    let mut images = Vec::new();
    for flag in [None, Some("--noise-reduction")] {
        let out = dir.join(format!("nr-{}.png", flag.is_some()));
        let mut args = vec![
            "--gl",
            "osmesa",
            "render",
            "--demo",
            "3",
            "--size",
            "64x48",
            "--sample-rate",
            "0.5",
            "--zoom",
            "2",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend(flag);
        let o = run(&args, &[]);
        if !o.status.success() {
            skip_or_fail(&format!("render failed: {}", text(&o)));
            return;
        }
        images.push(read_png(&out).2);
    }
    let differ = images[0]
        .iter()
        .zip(&images[1])
        .filter(|(a, b)| a.abs_diff(**b) > 2)
        .count();
    assert!(differ > 20, "--noise-reduction changed {differ} bytes only");
}
