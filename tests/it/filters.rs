//! Filters: user kernels in FluoRender's form and the built-ins, OpenCL (PoCL on CI) against
//! the Rust implementations and plain references, on small volumes.

use crate::support::{disk_assets, repo, skip_or_fail};
use fluorender::assets::Assets;
use fluorender::compute::filter::{
    self, filter_volume, BuiltinFilter, FilterError, FilterKernel, FilterOptions,
};
use fluorender::compute::{self, Backend, ComputeContext};
use fluorender::volume::{Volume, Voxels};

const DIMS: [u32; 3] = [40, 33, 21];

/// PoCL 3.1 can crash (strlen in clGetDeviceInfo) when several threads enumerate devices at
/// once on first use, so these tests open their contexts one at a time.
static OPEN: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// `compute::open`, one thread at a time (see [`OPEN`]).
pub fn open_serialized(assets: &Assets) -> Option<ComputeContext> {
    let _one_at_a_time = OPEN.lock().unwrap_or_else(|e| e.into_inner());
    compute::open(None, assets).unwrap()
}

fn cl() -> Option<(ComputeContext, Assets)> {
    let assets = disk_assets();
    match open_serialized(&assets) {
        Some(cl) => Some((cl, assets)),
        None => {
            skip_or_fail("no OpenCL device");
            None
        }
    }
}

/// A deterministic test pattern: smooth blobs plus hash noise, full range of the type.
fn pattern(i: usize, dims: [u32; 3]) -> f64 {
    let nx = dims[0] as usize;
    let ny = dims[1] as usize;
    let (x, y, z) = (i % nx, (i / nx) % ny, i / (nx * ny));
    let smooth =
        ((x as f64 * 0.31).sin() * (y as f64 * 0.23).cos() * (z as f64 * 0.4).sin() + 1.0) * 0.4;
    let h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
    let noise = (h % 1000) as f64 / 1000.0 * 0.2;
    (smooth + noise).min(1.0)
}

fn volume_u8(name: &str) -> Volume {
    let n = DIMS.iter().map(|&d| d as usize).product();
    let v = (0..n).map(|i| (pattern(i, DIMS) * 255.0) as u8).collect();
    Volume::new(name, DIMS, Voxels::U8(v)).unwrap()
}

fn volume_u16(name: &str, max: f64) -> Volume {
    let n = DIMS.iter().map(|&d| d as usize).product();
    let v = (0..n).map(|i| (pattern(i, DIMS) * max) as u16).collect();
    Volume::new(name, DIMS, Voxels::U16(v)).unwrap()
}

fn volume_f32(name: &str) -> Volume {
    let n = DIMS.iter().map(|&d| d as usize).product();
    let v = (0..n).map(|i| (pattern(i, DIMS) * 10.0) as f32).collect();
    Volume::new(name, DIMS, Voxels::F32(v)).unwrap()
}

fn user(name: &str) -> FilterKernel {
    FilterKernel::from_file(&repo().join("tests/kernels").join(name)).unwrap()
}

fn opts(brick_size: u32) -> FilterOptions {
    FilterOptions {
        backend: Some(Backend::Opencl),
        brick_size,
        ..FilterOptions::default()
    }
}

fn samples(v: &Volume) -> Vec<f64> {
    (0..v.voxel_count()).map(|i| v.raw(i)).collect()
}

fn max_diff(a: &Volume, b: &Volume) -> f64 {
    assert_eq!(a.voxels.sample_type(), b.voxels.sample_type());
    samples(a)
        .iter()
        .zip(samples(b))
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

fn clamp_index(p: i64, n: u32) -> u32 {
    p.clamp(0, n as i64 - 1) as u32
}

#[test]
fn a_user_kernel_runs_on_8_and_16_bit_channels_like_its_rust_reference() {
    let Some((cl, assets)) = cl() else { return };
    let k = user("mean_x3.cl");
    for (vol, scale) in [
        (volume_u8("a"), 255.0f32),
        (volume_u16("b", 65535.0), 65535.0),
    ] {
        let out = filter_volume(Some(&cl), &assets, &vol, &k, &opts(16)).unwrap();
        assert_eq!(out.volume.name, format!("{}_CL", vol.name));
        assert_eq!(out.bricks, 3 * 3 * 2);
        // Reference: FluoRender's float arithmetic in f32, clamp-to-edge along x.
        let mut worst = 0.0f64;
        for z in 0..DIMS[2] {
            for y in 0..DIMS[1] {
                for x in 0..DIMS[0] {
                    let mut s = 0.0f32;
                    for i in -1..=1i64 {
                        let xx = clamp_index(x as i64 + i, DIMS[0]);
                        s += vol.raw(vol.index(xx, y, z)) as f32 / scale;
                    }
                    let want = ((s / 3.0).clamp(0.0, 1.0) * scale).trunc() as f64;
                    let got = out.volume.raw(out.volume.index(x, y, z));
                    worst = worst.max((got - want).abs());
                }
            }
        }
        // ±1 LSB: the kernel sums normalized floats; PoCL's UNORM → float conversion may
        // differ from raw / 255 by an ulp (OpenCL allows 1.5 ulp), and truncating to an
        // integer turns a sum that lands just below an integer into one LSB less.
        assert!(
            worst <= 1.0,
            "{:?}: max difference {worst}",
            vol.voxels.sample_type()
        );
    }
}

#[test]
fn max_int_and_vscl_follow_a_16_bit_channel() {
    let Some((cl, assets)) = cl() else { return };
    // 12-bit data: max_value 4095; the kernel stretches MAX_INT to VSCL (65535).
    let vol = volume_u16("twelve", 4095.0);
    assert!(vol.max_value <= 4095.0);
    let out = filter_volume(
        Some(&cl),
        &assets,
        &vol,
        &user("stretch_max_int.cl"),
        &opts(256),
    )
    .unwrap();
    let Voxels::U16(got) = &out.volume.voxels else {
        panic!("16-bit in, 16-bit out")
    };
    let Voxels::U16(src) = &vol.voxels else {
        unreachable!()
    };
    let m = vol.max_value as f32;
    for (g, s) in got.iter().zip(src) {
        let want = ((*s as f32 / m).clamp(0.0, 1.0) * 65535.0) as u16;
        assert_eq!(*g, want);
    }
}

#[test]
fn bricked_results_equal_the_single_brick_result() {
    let Some((cl, assets)) = cl() else { return };
    let vol = volume_u16("c", 65535.0);
    // Reads two voxels away in z: a halo of 8 (default) hides every brick border.
    let k = user("gradient_z.cl");
    let single = filter_volume(Some(&cl), &assets, &vol, &k, &opts(64)).unwrap();
    assert_eq!(single.bricks, 1);
    for brick in [8, 16] {
        let multi = filter_volume(Some(&cl), &assets, &vol, &k, &opts(brick)).unwrap();
        assert!(multi.bricks > 1);
        assert_eq!(multi.volume, single.volume, "brick size {brick}");
    }
    // ... and it equals the plain reference.
    for z in 0..DIMS[2] {
        for y in 0..DIMS[1] {
            for x in 0..DIMS[0] {
                let a = vol.raw(vol.index(x, y, clamp_index(z as i64 + 2, DIMS[2])));
                let b = vol.raw(vol.index(x, y, clamp_index(z as i64 - 2, DIMS[2])));
                assert_eq!(single.volume.raw(vol.index(x, y, z)), (a - b).abs());
            }
        }
    }
    // With the halo too small, seams appear: the halo is what makes bricks seamless.
    let seamy = filter_volume(
        Some(&cl),
        &assets,
        &vol,
        &k,
        &FilterOptions {
            halo: Some(1),
            ..opts(8)
        },
    )
    .unwrap();
    assert_ne!(seamy.volume, single.volume);
}

#[test]
fn every_builtin_on_opencl_matches_rust() {
    let Some((cl, assets)) = cl() else { return };
    let vols = [
        volume_u8("u8"),
        volume_u16("u16", 65535.0),
        volume_u16("u12", 4095.0),
        volume_f32("f32"),
    ];
    for f in BuiltinFilter::ALL {
        for vol in &vols {
            let is_float = matches!(vol.voxels, Voxels::F32(_));
            let k = FilterKernel::Builtin(f);
            let rust = filter_volume(
                None,
                &assets,
                vol,
                &k,
                &FilterOptions {
                    backend: Some(Backend::Rust),
                    ..FilterOptions::default()
                },
            );
            let rust = rust.unwrap();
            assert_eq!(rust.backend, Backend::Rust);
            // Several bricks, so halos are exercised too.
            let ocl = filter_volume(Some(&cl), &assets, vol, &k, &opts(16)).unwrap();
            assert_eq!(ocl.backend, Backend::Opencl);
            let d = max_diff(&ocl.volume, &rust.volume);
            let summed_27_taps = matches!(
                f,
                BuiltinFilter::Box
                    | BuiltinFilter::Sobel
                    | BuiltinFilter::Laplacian
                    | BuiltinFilter::Sharpen
            );
            if is_float && summed_27_taps {
                // Float channels: these kernels add 27 inexact float terms in one loop, Rust in
                // three separable passes — another order of roundings; a few ulp of max_value
                // (measured ≤ 6.1e-5 with max_value 10).
                assert!(d <= 1e-5 * vol.max_value, "{f} f32: max difference {d}");
            } else {
                // Both do the same IEEE float operations in the same order (FP_CONTRACT off,
                // correctly rounded divide/sqrt; integer sums are exact): bit for bit. Gauss and
                // background sum x, then y, then z in both, so float channels are exact too.
                assert_eq!(
                    d,
                    0.0,
                    "{f} {:?}: OpenCL and Rust differ",
                    vol.voxels.sample_type()
                );
            }
        }
    }
}

#[test]
fn builtins_match_plain_references() {
    // The Rust implementations against obvious per-voxel definitions (u8).
    let vol = volume_u8("ref");
    let assets = Assets::embedded();
    let run = |f| {
        filter_volume(
            None,
            &assets,
            &vol,
            &FilterKernel::Builtin(f),
            &FilterOptions {
                backend: Some(Backend::Rust),
                ..FilterOptions::default()
            },
        )
        .unwrap()
        .volume
    };
    let nb = |x: u32, y: u32, z: u32| -> Vec<f64> {
        let mut w = Vec::new();
        for k in -1..=1i64 {
            for j in -1..=1i64 {
                for i in -1..=1i64 {
                    w.push(vol.raw(vol.index(
                        clamp_index(x as i64 + i, DIMS[0]),
                        clamp_index(y as i64 + j, DIMS[1]),
                        clamp_index(z as i64 + k, DIMS[2]),
                    )));
                }
            }
        }
        w
    };
    let (median, min, max, grad, lap, bin) = (
        run(BuiltinFilter::Median),
        run(BuiltinFilter::Min),
        run(BuiltinFilter::Max),
        run(BuiltinFilter::MorphGradient),
        run(BuiltinFilter::Laplacian),
        run(BuiltinFilter::Binarize),
    );
    for z in 0..DIMS[2] {
        for y in 0..DIMS[1] {
            for x in 0..DIMS[0] {
                let i = vol.index(x, y, z);
                let mut w = nb(x, y, z);
                let c = vol.raw(i);
                let s: f64 = w.iter().sum();
                w.sort_by(f64::total_cmp);
                assert_eq!(median.raw(i), w[13]);
                assert_eq!(min.raw(i), w[0]);
                assert_eq!(max.raw(i), w[26]);
                assert_eq!(grad.raw(i), w[26] - c);
                assert_eq!(lap.raw(i), (s - 27.0 * c).clamp(0.0, 255.0));
                assert_eq!(bin.raw(i), if c / 255.0 >= 0.3 { 255.0 } else { 0.0 });
            }
        }
    }
}

#[test]
fn a_build_error_shows_the_line_of_the_users_file() {
    let Some((cl, assets)) = cl() else { return };
    let k = user("broken.cl");
    // 16-bit: the defines are rewritten, and the error must still be on line 10.
    let err = filter_volume(
        Some(&cl),
        &assets,
        &volume_u16("d", 65535.0),
        &k,
        &opts(256),
    )
    .expect_err("must not build");
    let msg = err.to_string();
    assert!(matches!(err, FilterError::Build { .. }), "{msg}");
    assert!(
        msg.contains("broken.cl:10:"),
        "line 10 of the user's file: {msg}"
    );
    assert!(!msg.contains("<source>"), "{msg}");
}

#[test]
fn a_missing_kernel_main_or_a_wrong_signature_is_named() {
    let Some((cl, assets)) = cl() else { return };
    let vol = volume_u8("e");
    let err = filter_volume(Some(&cl), &assets, &vol, &user("no_main.cl"), &opts(256))
        .expect_err("no kernel_main");
    assert!(matches!(err, FilterError::NoKernelMain { .. }), "{err}");
    assert!(err.to_string().contains("kernel_mian"), "{err}");
    let err = filter_volume(
        Some(&cl),
        &assets,
        &vol,
        &user("wrong_signature.cl"),
        &opts(256),
    )
    .expect_err("wrong signature");
    assert!(matches!(err, FilterError::Signature { .. }), "{err}");
    assert!(err.to_string().contains("2 argument"), "{err}");
    // A kernel hard-coding `unsigned char*` on a 16-bit channel: argument 1 is named.
    let src = std::fs::read_to_string(repo().join("tests/kernels/identity.cl"))
        .unwrap()
        .replace("__global DWL* result", "__global unsigned char* result");
    let k = FilterKernel::User {
        file: "uchar_only.cl".into(),
        source: src,
    };
    let err = filter_volume(
        Some(&cl),
        &assets,
        &volume_u16("f", 65535.0),
        &k,
        &opts(256),
    )
    .expect_err("uchar result on a 16-bit channel");
    assert!(err.to_string().contains("argument 1"), "{err}");
}

#[test]
fn a_kernel_writing_out_of_range_changes_no_channel() {
    let Some((cl, assets)) = cl() else { return };
    let target = volume_u8("target");
    let other = volume_u16("other", 65535.0);
    let (target_before, other_before) = (target.clone(), other.clone());
    for brick in [256, 16] {
        let err = filter_volume(
            Some(&cl),
            &assets,
            &target,
            &user("out_of_range.cl"),
            &opts(brick),
        )
        .expect_err("guard bands must catch it");
        match &err {
            FilterError::OutOfRange { before, after, .. } => {
                assert_eq!((*before, *after), (1, 1), "{err}");
            }
            e => panic!("wrong error: {e}"),
        }
        assert!(err.to_string().contains("no channel was changed"));
    }
    assert_eq!(target, target_before);
    assert_eq!(other, other_before);
    // The same kernel minus the stray writes runs fine.
    let ok = filter_volume(Some(&cl), &assets, &target, &user("identity.cl"), &opts(16)).unwrap();
    assert_eq!(ok.volume.voxels, target.voxels);
}

#[test]
fn naming_in_place_and_repeat_follow_fluorender() {
    let Some((cl, assets)) = cl() else { return };
    let vol = volume_u8("ch1");
    let half = user("copy_half.cl");
    // A new channel starts from zeros; in place from the data.
    let new = filter_volume(Some(&cl), &assets, &vol, &half, &opts(256)).unwrap();
    assert_eq!(new.volume.name, "ch1_CL");
    let inplace = filter_volume(
        Some(&cl),
        &assets,
        &vol,
        &half,
        &FilterOptions {
            in_place: true,
            ..opts(256)
        },
    )
    .unwrap();
    assert_eq!(inplace.volume.name, "ch1");
    let i_right = vol.index(DIMS[0] - 1, 3, 4);
    let i_left = vol.index(0, 3, 4);
    assert_eq!(new.volume.raw(i_right), 0.0);
    assert_eq!(inplace.volume.raw(i_right), vol.raw(i_right));
    assert_eq!(new.volume.raw(i_left), 7.0);
    // A source already named *_CL runs in place.
    let mut cl_named = vol.clone();
    cl_named.name = "ch1_CL".into();
    let again = filter_volume(Some(&cl), &assets, &cl_named, &half, &opts(256)).unwrap();
    assert_eq!(again.volume.name, "ch1_CL");
    assert_eq!(again.volume.raw(i_right), vol.raw(i_right));
    // repeat 3 = three passes.
    let k = FilterKernel::Builtin(BuiltinFilter::Box);
    let rust = |v: &Volume, repeat| {
        filter_volume(
            None,
            &assets,
            v,
            &k,
            &FilterOptions {
                backend: Some(Backend::Rust),
                repeat,
                ..FilterOptions::default()
            },
        )
        .unwrap()
    };
    let three = rust(&vol, 3);
    assert_eq!(three.passes, 3);
    let once = rust(&rust(&rust(&vol, 1).volume, 1).volume, 1);
    assert_eq!(three.volume.voxels, once.volume.voxels);
    let ocl3 = filter_volume(
        Some(&cl),
        &assets,
        &vol,
        &k,
        &FilterOptions {
            repeat: 3,
            ..opts(16)
        },
    )
    .unwrap();
    assert_eq!(ocl3.volume.voxels, three.volume.voxels);
}

#[test]
fn float_channels_pass_value_over_max_and_store_their_own_units() {
    let Some((cl, assets)) = cl() else { return };
    let vol = volume_f32("float");
    assert!(vol.max_value > 1.0);
    let out = filter_volume(Some(&cl), &assets, &vol, &user("identity.cl"), &opts(16)).unwrap();
    let (Voxels::F32(got), Voxels::F32(src)) = (&out.volume.voxels, &vol.voxels) else {
        panic!("float in, float out")
    };
    for (g, s) in got.iter().zip(src) {
        // (s / max) · max in f32: within an ulp of s.
        assert!((g - s).abs() <= 2.0 * f32::EPSILON * s.abs(), "{g} vs {s}");
    }
    assert_eq!(out.volume.max_value, vol.max_value);
}

#[test]
fn the_rust_backend_refuses_user_kernels_and_programs_are_cached() {
    let k = user("identity.cl");
    let err = filter_volume(
        None,
        &Assets::embedded(),
        &volume_u8("g"),
        &k,
        &FilterOptions {
            backend: Some(Backend::Rust),
            ..FilterOptions::default()
        },
    )
    .expect_err("no Rust version of a user kernel");
    assert!(err.is_usage(), "{err}");
    assert!(err.to_string().contains("--builtin"), "{err}");
    let Some((cl, assets)) = cl() else { return };
    let vol = volume_u8("h");
    filter_volume(Some(&cl), &assets, &vol, &k, &opts(16)).unwrap();
    let n = cl.cached_programs();
    filter_volume(Some(&cl), &assets, &vol, &k, &opts(8)).unwrap();
    assert_eq!(cl.cached_programs(), n, "same source + device: no rebuild");
    filter_volume(Some(&cl), &assets, &volume_u16("i", 65535.0), &k, &opts(16)).unwrap();
    assert_eq!(
        cl.cached_programs(),
        n + 1,
        "16-bit rewriting is another program"
    );
    assert_eq!(filter::output_name("x_CL_2", false), "x_CL_2");
}

#[test]
fn the_benchmark_writes_json_and_a_chart() {
    use fluorender::compute::filter::bench::{self, BenchOptions};
    let dir = crate::support::scratch("bench_filters");
    let assets = Assets::embedded();
    let cl = open_serialized(&assets);
    let opts = BenchOptions {
        dims: [12, 10, 8],
        filters: vec![BuiltinFilter::Box, BuiltinFilter::Background],
        reps: 1,
        // No scipy here: its columns must be null, not a failure.
        python: Some(dir.join("no-such-python")),
        out_dir: dir.clone(),
    };
    let r = bench::run(cl.as_ref(), &assets, &opts).unwrap();
    let rows = r["results"].as_array().unwrap();
    assert_eq!(rows.len(), 4, "2 filters × u8, u16");
    for row in rows {
        assert!(row["ms"]["rust"].as_f64().unwrap() >= 0.0);
        assert!(row["ms"]["scipy"].is_null());
        if cl.is_some() {
            assert_eq!(row["max_error_lsb"]["opencl"], 0.0, "{row}");
        }
    }
    assert!(r["scipy_unavailable"].is_string());
    let svg = std::fs::read_to_string(dir.join("filters.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("background"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("filters.json")).unwrap()).unwrap();
    assert_eq!(json["suite"], "filters");
}

#[test]
fn a_brick_beyond_the_devices_image_limit_is_an_out_of_resources_error() {
    let Some((cl, assets)) = cl() else { return };
    // One row one voxel longer than the largest 3-D image, as a single brick.
    let w = cl.device.info.image3d_max[0] as u32 + 1;
    let vol = Volume::new("long", [w, 1, 1], Voxels::U8(vec![1; w as usize])).unwrap();
    let err = filter_volume(
        Some(&cl),
        &assets,
        &vol,
        &user("identity.cl"),
        &opts(w.next_power_of_two()),
    )
    .expect_err("too large for one image");
    assert!(matches!(err, FilterError::OutOfResources { .. }), "{err}");
    assert!(err.to_string().contains("smaller --brick-size"), "{err}");
    // Smaller bricks run.
    let ok = filter_volume(Some(&cl), &assets, &vol, &user("identity.cl"), &opts(256)).unwrap();
    assert_eq!(ok.volume.voxels, vol.voxels);
}
