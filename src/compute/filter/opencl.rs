//! Running kernels per brick on an OpenCL device.
//!
//! Bricks follow FluoRender's layout (§2.1: per axis `min(pow2(size), brick_size)` voxels,
//! neighbours overlapping by one voxel). Each brick's CL image is the brick grown by a halo
//! (clipped at the volume border), and the kernel runs with a global work offset so that
//! `get_global_id` is the voxel's coordinate in that image and the global size is the brick's:
//! a kernel reading up to `halo` voxels away sees exactly the neighbours it would see on the
//! whole volume, so bricked results equal single-brick results. `x, y, z` are the image's dims
//! and `result` is laid out like the image (`x*y*k + x*j + i`).
//!
//! `result` is a sub-buffer of an allocation with guard bands before and after it (at least
//! 4 KiB and one image slice each), filled with a pattern and checked after the brick: a
//! kernel writing outside its result is reported and its output discarded. Channels never
//! live in CL memory (host memory is authoritative), so a stray write cannot reach another
//! channel's data through CL; on a CPU device (PoCL) a write past the guards lands in process
//! memory, which no OpenCL runtime can prevent.

use super::user::{signature_problem, SIGNATURE};
use super::FilterError;
use crate::compute::bridge::cl_image_from_host;
use crate::compute::ComputeContext;
use crate::volume::{SampleType, VoxelBox};

/// A sample type that can be a kernel's `DWL`.
pub(crate) trait Sample: ocl::OclPrm + PartialEq + Send + Sync {
    /// The pattern guard bands are filled with.
    fn guard() -> Self;
    /// Appends the native-endian bytes (for image uploads).
    fn push_bytes(self, out: &mut Vec<u8>);
}

impl Sample for u8 {
    fn guard() -> Self {
        0xA5
    }
    fn push_bytes(self, out: &mut Vec<u8>) {
        out.push(self);
    }
}

impl Sample for u16 {
    fn guard() -> Self {
        0xA5A5
    }
    fn push_bytes(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_ne_bytes());
    }
}

impl Sample for f32 {
    fn guard() -> Self {
        f32::from_bits(0xA5A5_A5A5)
    }
    fn push_bytes(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_ne_bytes());
    }
}

/// FluoRender's brick boxes for a volume of `dims` (see the module doc). `brick_size ≥ 2`.
pub fn brick_boxes(dims: [u32; 3], brick_size: u32) -> Vec<VoxelBox> {
    let brick_size = brick_size.max(2);
    let axis = |size: u32| -> Vec<(u32, u32)> {
        let b = size.max(1).next_power_of_two().min(brick_size);
        if size <= b {
            return vec![(0, size)];
        }
        let n = (size - 1).div_ceil(b - 1);
        (0..n)
            .map(|i| {
                let start = i * (b - 1);
                (start, b.min(size - start))
            })
            .collect()
    };
    let (ax, ay, az) = (axis(dims[0]), axis(dims[1]), axis(dims[2]));
    let mut out = Vec::with_capacity(ax.len() * ay.len() * az.len());
    for &(oz, sz) in &az {
        for &(oy, sy) in &ay {
            for &(ox, sx) in &ax {
                out.push(VoxelBox::new([ox, oy, oz], [sx, sy, sz]));
            }
        }
    }
    out
}

/// The brick grown by `halo`, clipped to the volume.
fn padded(b: &VoxelBox, halo: [u32; 3], dims: [u32; 3]) -> VoxelBox {
    let mut offset = [0; 3];
    let mut size = [0; 3];
    for a in 0..3 {
        let lo = b.offset[a].saturating_sub(halo[a]);
        let hi = (b.offset[a] + b.size[a] + halo[a]).min(dims[a]);
        offset[a] = lo;
        size[a] = hi - lo;
    }
    VoxelBox::new(offset, size)
}

fn gather<T: Copy>(src: &[T], dims: [u32; 3], b: &VoxelBox, out: &mut Vec<T>) {
    let row = b.size[0] as usize;
    for z in b.offset[2]..b.offset[2] + b.size[2] {
        for y in b.offset[1]..b.offset[1] + b.size[1] {
            let s = VoxelBox::new([b.offset[0], y, z], [1; 3]).linear_start(dims);
            out.extend_from_slice(&src[s..s + row]);
        }
    }
}

/// What a brick launch gets: the image, the result sub-buffer, the image's dims and where the
/// brick lies in it.
pub(crate) struct BrickLaunch<'a, T: Sample> {
    /// The brick's image (brick + halo).
    pub image: &'a ocl::Image<u8>,
    /// Its result buffer, laid out like the image.
    pub result: &'a ocl::Buffer<T>,
    /// Image dims.
    pub image_dims: [u32; 3],
    /// The brick's offset inside the image (the global work offset).
    pub offset: [u32; 3],
    /// The brick's size (the global work size).
    pub size: [u32; 3],
}

/// Runs `launch` on every brick: `image_src` is what the images hold (stored samples, or
/// value / max_value for float channels), `init` what the result starts as (zeros for a new
/// channel, the data for in-place). Returns the assembled result.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_bricks<T: Sample>(
    cl: &ComputeContext,
    file: &str,
    dims: [u32; 3],
    sample: SampleType,
    brick_size: u32,
    halo: [u32; 3],
    image_src: &[T],
    init: &[T],
    mut launch: impl FnMut(&BrickLaunch<'_, T>) -> Result<(), FilterError>,
) -> Result<Vec<T>, FilterError> {
    let mut out = init.to_vec();
    let align_bytes = cl
        .device
        .device
        .mem_base_addr_align()
        .map(|bits| (bits as usize / 8).max(1))
        .unwrap_or(128);
    let elem = std::mem::size_of::<T>();
    for b in brick_boxes(dims, brick_size) {
        let p = padded(&b, halo, dims);
        let max = cl.device.info.image3d_max;
        if (0..3).any(|a| max[a] > 0 && p.size[a] as usize > max[a]) {
            return Err(FilterError::OutOfResources {
                file: file.to_string(),
                device: cl.device_name().to_string(),
                what: format!(
                    "a {:?} brick image (the device's 3-D image limit is {max:?})",
                    p.size
                ),
                brick: b,
                message: "CL_INVALID_IMAGE_SIZE".into(),
            });
        }
        let n = p.voxel_count();
        let mut staging = Vec::with_capacity(n);
        gather(image_src, dims, &p, &mut staging);
        let mut bytes = Vec::with_capacity(n * elem);
        for v in staging {
            v.push_bytes(&mut bytes);
        }
        let image = cl_image_from_host(cl, &bytes, p.size, sample)
            .map_err(|e| FilterError::from_compute(file, &p, e))?;
        // Guard bands: ≥ 4 KiB and ≥ one image slice, a multiple of the sub-buffer alignment.
        let slice_bytes = (p.size[0] * p.size[1]) as usize * elem;
        let unit = align_bytes.max(4096);
        let guard_bytes = slice_bytes.max(4096).div_ceil(unit) * unit;
        let g = guard_bytes / elem;
        let mut full = vec![T::guard(); g];
        gather(init, dims, &p, &mut full);
        full.resize(full.len() + g, T::guard());
        let call = |what: &str, e: ocl::Error| FilterError::call(cl, file, &p, what, e);
        let buffer = ocl::Buffer::<T>::builder()
            .queue(cl.queue.clone())
            .len(full.len())
            .copy_host_slice(&full)
            .build()
            .map_err(|e| call("result buffer creation", e))?;
        let sub = buffer
            .create_sub_buffer(Some(ocl::flags::MEM_READ_WRITE), g, n)
            .map_err(|e| call("result sub-buffer", e))?;
        launch(&BrickLaunch {
            image: &image,
            result: &sub,
            image_dims: p.size,
            offset: [0, 1, 2].map(|a| b.offset[a] - p.offset[a]),
            size: b.size,
        })?;
        cl.queue.finish().map_err(|e| call("clFinish", e))?;
        buffer
            .read(&mut full)
            .enq()
            .map_err(|e| call("result read", e))?;
        let changed_before = full[..g].iter().filter(|v| **v != T::guard()).count();
        let changed_after = full[g + n..].iter().filter(|v| **v != T::guard()).count();
        if changed_before + changed_after > 0 {
            return Err(FilterError::OutOfRange {
                file: file.to_string(),
                brick: b,
                image_dims: p.size,
                before: changed_before,
                after: changed_after,
            });
        }
        // Copy the brick's own voxels (not the halo) into place.
        let body = &full[g..g + n];
        let (px, py) = (p.size[0] as usize, p.size[1] as usize);
        for z in 0..b.size[2] {
            for y in 0..b.size[1] {
                let (iz, iy, ix) = (
                    (b.offset[2] - p.offset[2] + z) as usize,
                    (b.offset[1] - p.offset[1] + y) as usize,
                    (b.offset[0] - p.offset[0]) as usize,
                );
                let src = (iz * py + iy) * px + ix;
                let dst = VoxelBox::new([b.offset[0], b.offset[1] + y, b.offset[2] + z], [1; 3])
                    .linear_start(dims);
                let row = b.size[0] as usize;
                out[dst..dst + row].copy_from_slice(&body[src..src + row]);
            }
        }
    }
    Ok(out)
}

/// Launches `kernel_main` of `program` on one brick, diagnosing a missing or mis-declared
/// entry point.
pub(crate) fn launch_kernel_main<T: Sample>(
    cl: &ComputeContext,
    program: &ocl::Program,
    file: &str,
    dwl: &str,
    l: &BrickLaunch<'_, T>,
) -> Result<(), FilterError> {
    let brick = VoxelBox::new(l.offset, l.size);
    let kernel = ocl::Kernel::builder()
        .program(program)
        .name("kernel_main")
        .queue(cl.queue.clone())
        .global_work_offset(l.offset.map(|v| v as usize))
        .global_work_size(l.size.map(|v| v as usize))
        .arg(l.image)
        .arg(l.result)
        .arg(l.image_dims[0])
        .arg(l.image_dims[1])
        .arg(l.image_dims[2])
        .build()
        .map_err(|e| diagnose(cl, program, file, dwl, e))?;
    crate::gpu::cl::enqueue_kernel(&kernel)
        .map_err(|e| FilterError::call(cl, file, &brick, "kernel_main launch", e))
}

/// Why `kernel_main` could not be set up: missing, wrong arguments, or another failure.
pub(crate) fn diagnose(
    cl: &ComputeContext,
    program: &ocl::Program,
    file: &str,
    dwl: &str,
    e: ocl::Error,
) -> FilterError {
    let names = match program.info(ocl::enums::ProgramInfo::KernelNames) {
        Ok(ocl::enums::ProgramInfoResult::KernelNames(s)) => s
            .split(';')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>(),
        _ => vec![],
    };
    if !names.is_empty() && !names.iter().any(|n| n == "kernel_main") {
        return FilterError::NoKernelMain {
            file: file.to_string(),
            found: names,
        };
    }
    let core = match ocl::core::create_kernel(program.as_core(), "kernel_main") {
        Ok(k) => k,
        Err(_) => {
            return FilterError::NoKernelMain {
                file: file.to_string(),
                found: names,
            }
        }
    };
    let n = match ocl::core::get_kernel_info(&core, ocl::enums::KernelInfo::NumArgs) {
        Ok(ocl::enums::KernelInfoResult::NumArgs(n)) => n,
        _ => 5,
    };
    let version = cl.device.device.version().ok();
    let versions = version.map(|v| vec![v]);
    let type_names: Vec<Option<String>> = (0..n)
        .map(|i| {
            match ocl::core::get_kernel_arg_info(
                &core,
                i,
                ocl::enums::KernelArgInfo::TypeName,
                versions.as_deref(),
            ) {
                Ok(ocl::enums::KernelArgInfoResult::TypeName(t)) => Some(t),
                _ => None,
            }
        })
        .collect();
    let problem = signature_problem(&type_names, dwl).unwrap_or_else(|| {
        format!(
            "its arguments do not accept what FluoRender passes ({})",
            first_line(&e.to_string())
        )
    });
    FilterError::Signature {
        file: file.to_string(),
        problem,
        expected: SIGNATURE.replace("DWL", dwl),
    }
}

/// Launches background removal's three kernels (`opencl/filters/background.cl`) on one brick:
/// window sums in u32/u64 for integer channels, in f32 for float channels (`float_sums`).
pub(crate) fn launch_background<T: Sample>(
    cl: &ComputeContext,
    program: &ocl::Program,
    file: &str,
    float_sums: bool,
    l: &BrickLaunch<'_, T>,
) -> Result<(), FilterError> {
    if float_sums {
        background_with::<T, f32, f32>(cl, program, file, l)
    } else {
        background_with::<T, u32, u64>(cl, program, file, l)
    }
}

fn background_with<T: Sample, A1: ocl::OclPrm, A2: ocl::OclPrm>(
    cl: &ComputeContext,
    program: &ocl::Program,
    file: &str,
    l: &BrickLaunch<'_, T>,
) -> Result<(), FilterError> {
    let brick = VoxelBox::new(l.offset, l.size);
    let call = |what: &str, e: ocl::Error| FilterError::call(cl, file, &brick, what, e);
    let n = l.image_dims.iter().map(|&d| d as usize).product::<usize>();
    let whole = l.image_dims.map(|v| v as usize);
    let b1 = || {
        ocl::Buffer::<A1>::builder()
            .queue(cl.queue.clone())
            .len(n)
            .build()
            .map_err(|e| call("buffer creation", e))
    };
    let b2 = || {
        ocl::Buffer::<A2>::builder()
            .queue(cl.queue.clone())
            .len(n)
            .build()
            .map_err(|e| call("buffer creation", e))
    };
    let (s1, s2, t1, t2) = (b1()?, b2()?, b1()?, b2()?);
    let [nx, ny, nz] = l.image_dims;
    let k1 = ocl::Kernel::builder()
        .program(program)
        .name("background_sum_x")
        .queue(cl.queue.clone())
        .global_work_size(whole)
        .arg(l.image)
        .arg(&s1)
        .arg(&s2)
        .arg(nx)
        .arg(ny)
        .arg(nz)
        .build()
        .map_err(|e| call("kernel background_sum_x", e))?;
    let k2 = ocl::Kernel::builder()
        .program(program)
        .name("background_sum_y")
        .queue(cl.queue.clone())
        .global_work_size(whole)
        .arg(&s1)
        .arg(&s2)
        .arg(&t1)
        .arg(&t2)
        .arg(nx)
        .arg(ny)
        .arg(nz)
        .build()
        .map_err(|e| call("kernel background_sum_y", e))?;
    let k3 = ocl::Kernel::builder()
        .program(program)
        .name("background_final")
        .queue(cl.queue.clone())
        .global_work_offset(l.offset.map(|v| v as usize))
        .global_work_size(l.size.map(|v| v as usize))
        .arg(l.image)
        .arg(&t1)
        .arg(&t2)
        .arg(l.result)
        .arg(nx)
        .arg(ny)
        .arg(nz)
        .build()
        .map_err(|e| call("kernel background_final", e))?;
    for (name, k) in [
        ("background_sum_x", &k1),
        ("background_sum_y", &k2),
        ("background_final", &k3),
    ] {
        crate::gpu::cl::enqueue_kernel(k).map_err(|e| call(name, e))?;
    }
    Ok(())
}

fn first_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("")
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bricks_cover_the_volume_and_overlap_by_one() {
        let b = brick_boxes([40, 33, 21], 16);
        // Per axis ceil((size-1)/(16-1)): 3 × 3 × 2.
        assert_eq!(b.len(), 3 * 3 * 2);
        let mut hits = vec![0u8; 40 * 33 * 21];
        for bx in &b {
            assert!(bx.fits_in([40, 33, 21]));
            for z in bx.offset[2]..bx.offset[2] + bx.size[2] {
                for y in bx.offset[1]..bx.offset[1] + bx.size[1] {
                    for x in bx.offset[0]..bx.offset[0] + bx.size[0] {
                        hits[((z * 33 + y) * 40 + x) as usize] += 1;
                    }
                }
            }
        }
        assert!(hits.iter().all(|&h| h >= 1));
        assert_eq!(b[1].offset[0], 15);
        assert_eq!(brick_boxes([40, 33, 21], 64).len(), 1);
        assert_eq!(brick_boxes([1, 1, 1], 2).len(), 1);
    }

    #[test]
    fn halos_are_clipped_at_the_border() {
        let p = padded(
            &VoxelBox::new([0, 15, 30], [16, 16, 10]),
            [2; 3],
            [40, 33, 40],
        );
        assert_eq!(p.offset, [0, 13, 28]);
        assert_eq!(p.size, [18, 20, 12]);
    }
}
