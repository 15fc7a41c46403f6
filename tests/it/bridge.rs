//! host → CL image → kernel → host → GL 3-D texture → read-back, checking values.

use crate::support::{disk_assets, headless_gpu, skip_or_fail};
use fluorender::compute::{self, bridge, selftest, Backend, InteropPath};
use fluorender::gpu::{GlBackend, TexFormat, Texture3d};
use fluorender::volume::{SampleType, VoxelBox};

#[test]
fn round_trip_through_opencl_and_gl_keeps_values() {
    for backend in GlBackend::HEADLESS {
        std::thread::spawn(move || {
            let Some(gpu) = headless_gpu(backend) else {
                return;
            };
            let Some(cl) = compute::open(None, &disk_assets()).unwrap() else {
                skip_or_fail("no OpenCL device");
                return;
            };
            // Odd sizes catch pitch and stride mistakes.
            let report = selftest::run(&gpu, Some(&cl), [37, 23, 11]).unwrap();
            assert_eq!(report.compute, Backend::Opencl);
            assert_eq!(
                report.interop,
                InteropPath::HostCopy,
                "no GL sharing on llvmpipe + PoCL"
            );
            assert_eq!(report.mismatches, 0, "{report:?} on {}", backend.name());
        })
        .join()
        .unwrap();
    }
}

#[test]
fn opencl_kernel_matches_rust_reference() {
    let Some(cl) = compute::open(None, &disk_assets()).unwrap() else {
        skip_or_fail("no OpenCL device");
        return;
    };
    let dims = [64, 17, 9];
    let src = selftest::pattern(dims);
    assert_eq!(
        selftest::invert_u8_opencl(&cl, &src, dims).unwrap(),
        selftest::invert_u8_reference(&src)
    );
}

#[test]
fn cl_image_box_write_updates_only_the_box() {
    let Some(cl) = compute::open(None, &disk_assets()).unwrap() else {
        skip_or_fail("no OpenCL device");
        return;
    };
    let dims = [10u32, 9, 8];
    let n = (dims[0] * dims[1] * dims[2]) as usize;
    let before = vec![10u8; n];
    let image = bridge::cl_image_from_host(&cl, &before, dims, SampleType::U8).unwrap();
    let after = vec![200u8; n];
    let b = VoxelBox::new([3, 2, 1], [4, 5, 3]);
    bridge::cl_image_write_box(&cl, &image, &after, dims, SampleType::U8, &b).unwrap();
    let back = {
        // Read the image straight back.
        let mut out = vec![0u8; n];
        image.read(&mut out).enq().unwrap();
        out
    };
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let inside = (3..7).contains(&x) && (2..7).contains(&y) && (1..4).contains(&z);
                let v = back[((z * dims[1] + y) * dims[0] + x) as usize];
                assert_eq!(v, if inside { 200 } else { 10 }, "voxel ({x},{y},{z})");
            }
        }
    }
    // A box that leaves the volume is refused.
    let outside = VoxelBox::new([8, 0, 0], [3, 1, 1]);
    assert!(
        bridge::cl_image_write_box(&cl, &image, &after, dims, SampleType::U8, &outside).is_err()
    );
}

#[test]
fn without_opencl_the_rust_path_completes_the_trip() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let report = selftest::run(&gpu, None, [33, 20, 7]).unwrap();
    assert_eq!(report.compute, Backend::Rust);
    assert_eq!(report.mismatches, 0);
}

#[test]
fn gl_texture_box_write_from_host() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let dims = [12u32, 6, 5];
    let mut host = vec![1u8; 12 * 6 * 5];
    let tex = Texture3d::new(gpu.gl(), dims, TexFormat::R8, Some(&host)).unwrap();
    let b = VoxelBox::new([2, 1, 1], [3, 2, 2]);
    for z in 1..3 {
        for y in 1..3 {
            for x in 2..5 {
                host[(z * 6 + y) * 12 + x] = 99;
            }
        }
    }
    bridge::gl_texture_write_box(&tex, &host, dims, &b).unwrap();
    assert_eq!(tex.read_all().unwrap(), host);
}
