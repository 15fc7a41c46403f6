//! Every file of `opencl/` builds on the OpenCL device (PoCL on CI).

use crate::support::{disk_assets, skip_or_fail};
use fluorender::assets::AssetKind;
use fluorender::compute;

#[test]
fn every_opencl_file_builds() {
    let assets = disk_assets();
    let Some(cl) = compute::open(None, &assets).unwrap() else {
        skip_or_fail("no OpenCL device");
        return;
    };
    let files = assets.list(AssetKind::OpenCl).unwrap();
    assert!(!files.is_empty());
    for f in &files {
        assert!(f.ends_with(".cl"), "opencl/{f}: only .cl files belong here");
        cl.program(f, "").unwrap_or_else(|e| panic!("{e}"));
    }
    // Building again hits the cache (keyed by source hash and device).
    let before = cl.cached_programs();
    for f in &files {
        cl.program(f, "").unwrap();
    }
    assert_eq!(cl.cached_programs(), before);
    eprintln!("{} kernels built on {}", files.len(), cl.device_name());
}

#[test]
fn a_build_error_carries_the_compiler_log() {
    let assets = disk_assets();
    let Some(cl) = compute::open(None, &assets).unwrap() else {
        skip_or_fail("no OpenCL device");
        return;
    };
    let err = cl
        .program_from_source(
            "user/broken.cl",
            "__kernel void k(__global int* a) { a[0] = nope; }",
            "",
        )
        .expect_err("must fail");
    let msg = err.to_string();
    assert!(msg.contains("user/broken.cl"), "{msg}");
    assert!(msg.contains("nope"), "compiler log missing: {msg}");
}
