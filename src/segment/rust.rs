//! The plain Rust (rayon) backend — the reference the OpenCL kernels are tested against.
//!
//! Works on the stroke's work box plus a one-voxel read margin ("region"), in a local copy of
//! the mask; diffusion ping-pongs between two such copies.

use super::field::Field;
use crate::volume::{Mask, VoxelBox};
use rayon::prelude::*;
use std::time::Instant;

/// Milliseconds per stage.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StageTimes {
    /// Init pass (seeds, occlusion test) and the stop function.
    pub seed_ms: f64,
    /// Diffusion passes.
    pub diffuse_ms: f64,
    /// Uploads and read-backs (OpenCL only).
    pub transfer_ms: f64,
}

/// The work box grown by one voxel, clamped to the volume.
pub fn region_of(work: &VoxelBox, dims: [u32; 3]) -> VoxelBox {
    let mut off = [0; 3];
    let mut size = [0; 3];
    for a in 0..3 {
        let lo = work.offset[a].saturating_sub(1);
        let hi = (work.offset[a] + work.size[a] + 1).min(dims[a]);
        off[a] = lo;
        size[a] = hi - lo;
    }
    VoxelBox::new(off, size)
}

/// Copies box `b` of the mask out (x fastest).
pub fn read_box(mask: &Mask, b: &VoxelBox) -> Vec<u8> {
    let mut out = Vec::with_capacity(b.voxel_count());
    let [nx, ny, _] = mask.dims.map(|d| d as usize);
    for z in b.offset[2] as usize..(b.offset[2] + b.size[2]) as usize {
        for y in b.offset[1] as usize..(b.offset[1] + b.size[1]) as usize {
            let s = (z * ny + y) * nx + b.offset[0] as usize;
            out.extend_from_slice(&mask.data[s..s + b.size[0] as usize]);
        }
    }
    out
}

/// Writes `src` (box `b`, x fastest) into the mask.
pub fn write_box(mask: &mut Mask, b: &VoxelBox, src: &[u8]) {
    let [nx, ny, _] = mask.dims.map(|d| d as usize);
    let row = b.size[0] as usize;
    let mut o = 0;
    for z in b.offset[2] as usize..(b.offset[2] + b.size[2]) as usize {
        for y in b.offset[1] as usize..(b.offset[1] + b.size[1]) as usize {
            let s = (z * ny + y) * nx + b.offset[0] as usize;
            mask.data[s..s + row].copy_from_slice(&src[o..o + row]);
            o += row;
        }
    }
}

/// Runs the init pass and `iterations` diffusion passes of `field` on `mask`, inside
/// `field.work`. `diffuse` says whether the mode has diffusion passes.
pub fn run(field: &Field, mask: &mut Mask, iterations: u32, diffuse: bool) -> StageTimes {
    let mut t = StageTimes::default();
    let work = field.work;
    if work.is_empty() {
        return t;
    }
    let dims = mask.dims;
    let region = region_of(&work, dims);
    let (rx, ry) = (region.size[0] as usize, region.size[1] as usize);
    let slice = rx * ry;
    let t0 = Instant::now();
    let mut a = read_box(mask, &region);
    // Init pass: each voxel reads only its own old value, so in place is exact.
    a.par_chunks_mut(slice).enumerate().for_each(|(rz, s)| {
        let z = region.offset[2] + rz as u32;
        if z < work.offset[2] || z >= work.offset[2] + work.size[2] {
            return;
        }
        for y in work.offset[1]..work.offset[1] + work.size[1] {
            for x in work.offset[0]..work.offset[0] + work.size[0] {
                let li = (y - region.offset[1]) as usize * rx + (x - region.offset[0]) as usize;
                s[li] = field.init_voxel(x, y, z, s[li]);
            }
        }
    });
    let iterations = if diffuse { iterations } else { 0 };
    let (wx, wy) = (work.size[0] as usize, work.size[1] as usize);
    let stop: Vec<f64> = if iterations > 0 {
        (0..work.voxel_count())
            .into_par_iter()
            .map(|i| {
                let x = work.offset[0] + (i % wx) as u32;
                let y = work.offset[1] + ((i / wx) % wy) as u32;
                let z = work.offset[2] + (i / (wx * wy)) as u32;
                field.stop_voxel(x, y, z)
            })
            .collect()
    } else {
        Vec::new()
    };
    t.seed_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    if iterations > 0 {
        let mut b = a.clone();
        for _ in 0..iterations {
            let src = &a;
            b.par_chunks_mut(slice).enumerate().for_each(|(rz, s)| {
                let z = region.offset[2] + rz as u32;
                if z < work.offset[2] || z >= work.offset[2] + work.size[2] {
                    return;
                }
                let wz = (z - work.offset[2]) as usize;
                let read = |x: u32, y: u32, z: u32| {
                    src[((z - region.offset[2]) as usize * ry + (y - region.offset[1]) as usize)
                        * rx
                        + (x - region.offset[0]) as usize]
                };
                for y in work.offset[1]..work.offset[1] + work.size[1] {
                    let wrow = (wz * wy + (y - work.offset[1]) as usize) * wx;
                    for x in work.offset[0]..work.offset[0] + work.size[0] {
                        let g = stop[wrow + (x - work.offset[0]) as usize];
                        let li =
                            (y - region.offset[1]) as usize * rx + (x - region.offset[0]) as usize;
                        s[li] = field.diffuse_voxel(x, y, z, g, read);
                    }
                }
            });
            std::mem::swap(&mut a, &mut b);
        }
    }
    write_box(mask, &region, &a);
    t.diffuse_ms = t1.elapsed().as_secs_f64() * 1e3;
    t
}

/// `bins`-bin histogram over `[0, 1]` of `texture value · scale` (scale = `scalar_scale` for
/// normalized intensities, 1 for texture values) over the whole channel, optionally only where
/// `mask > 0` (the paper-era masked histogram).
pub fn histogram(
    vol: &crate::volume::Volume,
    bins: usize,
    scale: f64,
    mask: Option<&Mask>,
) -> Vec<u64> {
    let n = vol.voxel_count();
    let chunk = 1 << 16;
    (0..n.div_ceil(chunk))
        .into_par_iter()
        .map(|c| {
            let mut h = vec![0u64; bins];
            for i in c * chunk..((c + 1) * chunk).min(n) {
                if let Some(m) = mask {
                    if m.data[i] == 0 {
                        continue;
                    }
                }
                h[bin_of(vol.texture_value(i) * scale, bins)] += 1;
            }
            h
        })
        .reduce(
            || vec![0u64; bins],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
                a
            },
        )
}

/// The bin of a normalized value: `floor(v·bins)` clamped to `[0, bins−1]` (NaN → 0).
#[inline]
pub fn bin_of(v: f64, bins: usize) -> usize {
    let b = (v * bins as f64).floor();
    if b.is_nan() || b < 0.0 {
        0
    } else {
        (b as usize).min(bins - 1)
    }
}
