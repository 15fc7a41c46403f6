//! The plain Rust (rayon) backend — the reference the OpenCL kernels are tested against.
//!
//! Works on the stroke's work box plus a one-voxel read margin ("region"), in a local copy of
//! the mask; diffusion ping-pongs between two such copies.

use super::field::{quantize, Field, KEEP, ZERO};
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
    let iterations = if diffuse { iterations } else { 0 };
    let want_stop = iterations > 0;
    let (wx, wy) = (work.size[0] as usize, work.size[1] as usize);
    let wslice = wx * wy;
    let mut stop = vec![0.0f64; if want_stop { work.voxel_count() } else { 0 }];
    // Init pass (and the stop function): each voxel reads only its own old value, so in place
    // is exact. One region z-slice per task, its work rows and stop values alongside.
    let z0 = (work.offset[2] - region.offset[2]) as usize;
    let region_slices = a.chunks_mut(slice).skip(z0).take(work.size[2] as usize);
    let stop_slices: Vec<&mut [f64]> = if want_stop {
        stop.chunks_mut(wslice).collect()
    } else {
        (0..work.size[2]).map(|_| &mut [][..]).collect()
    };
    region_slices
        .zip(stop_slices)
        .enumerate()
        .collect::<Vec<_>>()
        .into_par_iter()
        .for_each(|(wz, (s, st))| {
            let z = work.offset[2] + wz as u32;
            for y in work.offset[1]..work.offset[1] + work.size[1] {
                for x in work.offset[0]..work.offset[0] + work.size[0] {
                    let li = (y - region.offset[1]) as usize * rx + (x - region.offset[0]) as usize;
                    let (v, g) = field.init_and_stop(x, y, z, s[li], want_stop);
                    s[li] = v;
                    if want_stop {
                        st[(y - work.offset[1]) as usize * wx + (x - work.offset[0]) as usize] = g;
                    }
                }
            }
        });
    t.seed_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    if iterations > 0 {
        let mut b = a.clone();
        // Neighbour offsets in the order of the shader's loops (x outer, then y, then z), in
        // the region copy and in the volume; without Grow's direction constraint.
        let fast = field.grow_dir.is_none().then(|| {
            let (nx, ny) = (dims[0] as isize, dims[1] as isize);
            let mut region_off = Vec::with_capacity(27);
            let mut volume_off = Vec::with_capacity(27);
            for i in -1isize..=1 {
                for j in -1isize..=1 {
                    for k in -1isize..=1 {
                        region_off.push(i + j * rx as isize + k * (rx * ry) as isize);
                        volume_off.push(i + j * nx + k * nx * ny);
                    }
                }
            }
            (region_off, volume_off)
        });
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
                let rz = (z - region.offset[2]) as usize;
                for y in work.offset[1]..work.offset[1] + work.size[1] {
                    let wrow = (wz * wy + (y - work.offset[1]) as usize) * wx;
                    for x in work.offset[0]..work.offset[0] + work.size[0] {
                        let g = stop[wrow + (x - work.offset[0]) as usize];
                        let li =
                            (y - region.offset[1]) as usize * rx + (x - region.offset[0]) as usize;
                        let ri = rz * slice + li;
                        s[li] = if g == KEEP {
                            src[ri]
                        } else if g == ZERO {
                            0
                        } else if fast.is_some()
                            && x > 0
                            && y > 0
                            && z > 0
                            && x + 1 < dims[0]
                            && y + 1 < dims[1]
                            && z + 1 < dims[2]
                        {
                            diffuse_interior(field, fast.as_ref(), src, ri, (x, y, z), g)
                        } else {
                            field.diffuse_voxel(x, y, z, g, read)
                        };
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

/// [`Field::diffuse_voxel`] for a voxel away from the volume border (no clamping), reading
/// the region copy directly; the same comparisons and arithmetic, so the same result.
#[inline]
fn diffuse_interior(
    field: &Field,
    fast: Option<&(Vec<isize>, Vec<isize>)>,
    src: &[u8],
    ri: usize,
    (x, y, z): (u32, u32, u32),
    stop: f64,
) -> u8 {
    let Some((region_off, volume_off)) = fast else {
        return src[ri];
    };
    let old = src[ri];
    let mut best = old;
    let mut best_n = 13; // the centre (0, 0, 0)
    for (n, &o) in region_off.iter().enumerate() {
        let m = src[(ri as isize + o) as usize];
        // u8 order = order of m/255, so comparing bytes is comparing the shader's floats.
        if m > best {
            best = m;
            best_n = n;
        }
    }
    let cc = old as f64 / 255.0;
    let best = best as f64 / 255.0;
    let gmf = field.p.gm_falloff;
    if gmf > 0.0 {
        let me = field.vol.index(x, y, z);
        let m = field.tv((me as isize + volume_off[best_n]) as usize) + gmf;
        let mx = field.tv(me);
        if m < mx || m - mx > 2.0 * gmf {
            return old;
        }
    }
    quantize((1.0 - stop) * cc + best * stop)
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
