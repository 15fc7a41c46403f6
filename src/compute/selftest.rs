//! The GL⇄CL round trip as a self-test: host → CL image → kernel → host → GL 3-D texture →
//! read-back, on whatever paths this machine offers. `doctor --self-test` runs it; the tests
//! run it on OSMesa and EGL with PoCL.

use super::{bridge, ComputeContext, ComputeError, InteropPath};
use crate::gpu::{GpuContext, TexFormat, Texture3d};
use crate::volume::{SampleType, VoxelBox};
use std::time::Instant;

/// Outcome of one round trip.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SelfTestReport {
    /// Volume size used.
    pub dims: [u32; 3],
    /// `opencl` when the kernel ran on a CL device, `rust` when the Rust reference ran instead.
    pub compute: super::Backend,
    /// How data crossed.
    pub interop: InteropPath,
    /// Voxels that differ from the expected result after the whole trip (0 = pass).
    pub mismatches: usize,
    /// Milliseconds for the whole trip, including a dirty-box update.
    pub total_ms: f64,
    /// Whether it passed.
    pub ok: bool,
}

/// The test volume: a deterministic pattern with every byte value present.
pub fn pattern(dims: [u32; 3]) -> Vec<u8> {
    let n = dims.iter().map(|&d| d as usize).product::<usize>();
    (0..n).map(|i| ((i * 37 + i / 7) % 256) as u8).collect()
}

/// The Rust reference of `opencl/util/invert.cl`.
pub fn invert_u8_reference(src: &[u8]) -> Vec<u8> {
    src.iter().map(|&v| 255 - v).collect()
}

/// Runs `opencl/util/invert.cl` on a CL image of `host`.
pub fn invert_u8_opencl(
    cl: &ComputeContext,
    host: &[u8],
    dims: [u32; 3],
) -> Result<Vec<u8>, ComputeError> {
    let image = bridge::cl_image_from_host(cl, host, dims, SampleType::U8)?;
    invert_image(cl, &image, dims)
}

fn invert_image(
    cl: &ComputeContext,
    image: &ocl::Image<u8>,
    dims: [u32; 3],
) -> Result<Vec<u8>, ComputeError> {
    let n = dims.iter().map(|&d| d as usize).product::<usize>();
    let program = cl.program("util/invert.cl", "")?;
    let out = ocl::Buffer::<u8>::builder()
        .queue(cl.queue.clone())
        .len(n)
        .build()
        .map_err(|e| cl.call_error("buffer creation", e))?;
    let kernel = ocl::Kernel::builder()
        .program(&program)
        .name("invert_u8")
        .queue(cl.queue.clone())
        .global_work_size([dims[0] as usize, dims[1] as usize, dims[2] as usize])
        .arg(image)
        .arg(&out)
        .arg(dims[0])
        .arg(dims[1])
        .arg(dims[2])
        .build()
        .map_err(|e| cl.call_error("kernel invert_u8", e))?;
    kernel_enq(cl, &kernel)?;
    let mut host = vec![0u8; n];
    out.read(&mut host)
        .enq()
        .map_err(|e| cl.call_error("buffer read", e))?;
    Ok(host)
}

fn kernel_enq(cl: &ComputeContext, kernel: &ocl::Kernel) -> Result<(), ComputeError> {
    crate::gpu::cl::enqueue_kernel(kernel).map_err(|e| cl.call_error("kernel launch", e))?;
    cl.queue.finish().map_err(|e| cl.call_error("clFinish", e))
}

/// Runs the round trip on `dims` voxels: the full volume first, then a dirty box changed on the
/// host and pushed through both caches, as edits are.
pub fn run(
    gpu: &GpuContext,
    cl: Option<&ComputeContext>,
    dims: [u32; 3],
) -> anyhow::Result<SelfTestReport> {
    let t0 = Instant::now();
    let original = pattern(dims);
    // A dirty box in the middle, changed on the host after the first upload.
    let dirty = VoxelBox::new(dims.map(|d| d / 4), dims.map(|d| (d / 2).max(1)));
    let mut host = original.clone();
    for z in dirty.offset[2]..dirty.offset[2] + dirty.size[2] {
        for y in dirty.offset[1]..dirty.offset[1] + dirty.size[1] {
            let s = VoxelBox::new([dirty.offset[0], y, z], [1; 3]).linear_start(dims);
            for v in &mut host[s..s + dirty.size[0] as usize] {
                *v = v.wrapping_add(101);
            }
        }
    }
    let (inverted, compute) = match cl {
        Some(cl) => {
            let image = bridge::cl_image_from_host(cl, &original, dims, SampleType::U8)?;
            bridge::cl_image_write_box(cl, &image, &host, dims, SampleType::U8, &dirty)?;
            (invert_image(cl, &image, dims)?, super::Backend::Opencl)
        }
        None => (invert_u8_reference(&host), super::Backend::Rust),
    };
    // Host → GL: whole volume, then the dirty box again (as a display update would).
    let tex = Texture3d::new(gpu.gl(), dims, TexFormat::R8, None)?;
    bridge::gl_texture_write_box(&tex, &inverted, dims, &VoxelBox::whole(dims))?;
    bridge::gl_texture_write_box(&tex, &inverted, dims, &dirty)?;
    let back = tex.read_all()?;
    let expected = invert_u8_reference(&host);
    let mismatches = back.iter().zip(&expected).filter(|(a, b)| a != b).count();
    Ok(SelfTestReport {
        dims,
        compute,
        interop: InteropPath::decide(cl, Some(gpu)),
        mismatches,
        total_ms: t0.elapsed().as_secs_f64() * 1e3,
        ok: mismatches == 0,
    })
}

/// The sharing path of the round trip: a GL 3-D texture wrapped as a CL image
/// (`clCreateFromGLTexture`), acquired, read by the kernel, released; the result compared with
/// the Rust reference. Only for a context made with [`ComputeContext::new_shared`], i.e. when
/// the device lists `cl_khr_gl_sharing` (never on llvmpipe + PoCL).
pub fn run_shared(
    gpu: &GpuContext,
    cl: &ComputeContext,
    dims: [u32; 3],
) -> anyhow::Result<SelfTestReport> {
    let t0 = Instant::now();
    let host = pattern(dims);
    let tex = Texture3d::new(gpu.gl(), dims, TexFormat::R8, Some(&host))?;
    tex.set_nearest(true);
    gpu.finish();
    let shared = bridge::SharedTexture::new(cl, &tex, false)?;
    let image = shared.acquire(cl)?;
    let out = invert_image(cl, image, dims);
    shared.release(cl)?;
    let out = out?;
    let expected = invert_u8_reference(&host);
    let mismatches = out.iter().zip(&expected).filter(|(a, b)| a != b).count();
    Ok(SelfTestReport {
        dims,
        compute: super::Backend::Opencl,
        interop: InteropPath::Shared,
        mismatches,
        total_ms: t0.elapsed().as_secs_f64() * 1e3,
        ok: mismatches == 0,
    })
}
