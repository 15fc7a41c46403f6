//! `fluorender filter`: the binary against the library, exit codes and messages.

use crate::support::{repo, run, scratch, skip_or_fail, text};
use fluorender::assets::Assets;
use fluorender::compute::filter::{filter_volume, BuiltinFilter, FilterKernel, FilterOptions};
use fluorender::compute::Backend;
use fluorender::io;
use fluorender::volume::{Volume, Voxels};

fn input(dir: &std::path::Path, sixteen: bool) -> (std::path::PathBuf, Volume) {
    let dims = [24, 19, 11];
    let n = 24 * 19 * 11;
    let voxels = if sixteen {
        Voxels::U16((0..n).map(|i| ((i * 7919) % 60000) as u16).collect())
    } else {
        Voxels::U8((0..n).map(|i| ((i * 31 + i / 24) % 251) as u8).collect())
    };
    let v = Volume::new("in.tif", dims, voxels).unwrap();
    let path = dir.join(if sixteen { "in16.tif" } else { "in8.tif" });
    io::write_volume(&path, &v).unwrap();
    (path.clone(), io::read_volume(&path, None, None).unwrap())
}

#[test]
fn a_builtin_on_rust_writes_what_the_library_computes() {
    let dir = scratch("filter_cli_builtin");
    let (inp, vol) = input(&dir, false);
    let out = dir.join("out.tif");
    let o = run(
        &[
            "filter",
            "--builtin",
            "median",
            inp.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--backend",
            "rust",
            "--repeat",
            "2",
            "--json",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["backend"], "rust");
    assert_eq!(summary["passes"], 2);
    assert_eq!(summary["channel"], format!("{}_CL", vol.name));
    let got = io::read_volume(&out, None, None).unwrap();
    let want = filter_volume(
        None,
        &Assets::embedded(),
        &vol,
        &FilterKernel::Builtin(BuiltinFilter::Median),
        &FilterOptions {
            backend: Some(Backend::Rust),
            repeat: 2,
            ..FilterOptions::default()
        },
    )
    .unwrap();
    assert_eq!(got.voxels, want.volume.voxels);
    assert_eq!(got.dims, vol.dims);
}

#[test]
fn a_user_kernel_runs_on_opencl_from_the_command_line() {
    let assets = Assets::embedded();
    let Some(cl) = crate::filters::open_serialized(&assets) else {
        skip_or_fail("no OpenCL device");
        return;
    };
    let dir = scratch("filter_cli_kernel");
    let (inp, vol) = input(&dir, true);
    let out = dir.join("out.nrrd");
    let kernel = repo().join("tests/kernels/gradient_z.cl");
    let o = run(
        &[
            "filter",
            "--kernel",
            kernel.to_str().unwrap(),
            inp.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--brick-size",
            "8",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("OpenCL"),
        "{}",
        text(&o)
    );
    let got = io::read_volume(&out, None, None).unwrap();
    let want = filter_volume(
        Some(&cl),
        &assets,
        &vol,
        &FilterKernel::from_file(&kernel).unwrap(),
        &FilterOptions::default(),
    )
    .unwrap();
    assert_eq!(got.voxels, want.volume.voxels);
}

#[test]
fn usage_and_kernel_errors_are_reported() {
    let dir = scratch("filter_cli_errors");
    let (inp, _) = input(&dir, false);
    let out = dir.join("out.tif");
    let (i, o_) = (inp.to_str().unwrap(), out.to_str().unwrap());
    let k = repo().join("tests/kernels/identity.cl");
    // A user kernel has no Rust version: usage error, exit 2.
    let o = run(
        &[
            "filter",
            "--kernel",
            k.to_str().unwrap(),
            i,
            "-o",
            o_,
            "--backend",
            "rust",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--builtin"),
        "{}",
        text(&o)
    );
    // Neither or both of --kernel / --builtin, an unknown built-in: clap usage errors.
    assert_eq!(run(&["filter", i, "-o", o_], &[]).status.code(), Some(2));
    assert_eq!(
        run(&["filter", "--builtin", "blur", i, "-o", o_], &[])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        run(
            &[
                "filter",
                "--builtin",
                "box",
                "--kernel",
                k.to_str().unwrap(),
                i,
                "-o",
                o_
            ],
            &[]
        )
        .status
        .code(),
        Some(2)
    );
    // A kernel that does not build: exit 1, the compiler's message at the line of the file.
    if crate::filters::open_serialized(&Assets::embedded()).is_none() {
        skip_or_fail("no OpenCL device");
        return;
    }
    let broken = repo().join("tests/kernels/broken.cl");
    let o = run(
        &["filter", "--kernel", broken.to_str().unwrap(), i, "-o", o_],
        &[],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("broken.cl:10:"), "{}", text(&o));
    assert!(err.contains("undeclared_thing"), "{}", text(&o));
    assert!(!out.exists(), "nothing written on failure");
}
