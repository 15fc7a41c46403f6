//! The Rust (rayon) implementations of the built-in filters.
//!
//! They work on the same numbers as the OpenCL kernels of `opencl/filters/`: the stored sample
//! values `a` (integers for 8/16-bit channels, `(value / max_value) · max_value` in f32 for
//! float channels, which is what a kernel gets back from its CL_FLOAT image times `VSCL`), the
//! same f32 operations in the same order, clamp-to-edge at the volume border, and the result
//! stored as `DWL` by truncation after clamping to `[0, VSCL]`. Where the operation is
//! separable (box, min, max, gauss, sobel, laplacian, sharpen) it runs as one pass per axis —
//! for integer samples every partial sum is an exact integer in f32, so the result equals the
//! kernel's single 27-tap loop bit for bit (gauss: the kernel sums x, then y, then z in the same
//! order, see `gauss.cl`).

use super::builtin::{BuiltinFilter, GAUSS_WEIGHTS};
use super::FilterError;
use crate::volume::{Volume, Voxels};
use rayon::prelude::*;

/// Dims as usize.
fn udims(dims: [u32; 3]) -> [usize; 3] {
    dims.map(|d| d as usize)
}

/// The sample values a kernel computes with, and `VSCL` (255, 65535 or `max_value`).
pub(crate) fn samples_as_f32(v: &Volume) -> (Vec<f32>, f32) {
    match &v.voxels {
        Voxels::U8(d) => (d.par_iter().map(|&x| x as f32).collect(), 255.0),
        Voxels::U16(d) => (d.par_iter().map(|&x| x as f32).collect(), 65535.0),
        Voxels::F32(d) => {
            let m = float_vscl(v);
            (d.par_iter().map(|&x| (x / m) * m).collect(), m)
        }
    }
}

/// `VSCL` of a float channel: its `max_value` (1 when that is not a positive finite number).
pub(crate) fn float_vscl(v: &Volume) -> f32 {
    let m = v.max_value as f32;
    if m.is_finite() && m > 0.0 {
        m
    } else {
        1.0
    }
}

/// Stores f32 results as the channel's type: clamp to `[0, vscl]`, then truncate (as OpenCL's
/// implicit float → integer conversion does).
pub(crate) fn store_like(src: &Voxels, r: Vec<f32>, vscl: f32) -> Voxels {
    match src {
        Voxels::U8(_) => Voxels::U8(r.par_iter().map(|&x| x.clamp(0.0, vscl) as u8).collect()),
        Voxels::U16(_) => Voxels::U16(r.par_iter().map(|&x| x.clamp(0.0, vscl) as u16).collect()),
        Voxels::F32(_) => Voxels::F32(r.into_par_iter().map(|x| x.clamp(0.0, vscl)).collect()),
    }
}

fn clampi(p: isize, n: usize) -> usize {
    p.clamp(0, n as isize - 1) as usize
}

/// One pass along `axis`: `out = Σ w · in[clamp(pos + off)]`, summed in tap order from 0.
fn sep_sum(a: &[f32], dims: [u32; 3], axis: usize, taps: &[(isize, f32)]) -> Vec<f32> {
    let [nx, ny, nz] = udims(dims);
    let slice = nx * ny;
    let mut out = vec![0.0f32; a.len()];
    out.par_chunks_mut(slice)
        .enumerate()
        .for_each(|(z, o)| match axis {
            0 => {
                for y in 0..ny {
                    let row = &a[z * slice + y * nx..z * slice + (y + 1) * nx];
                    for x in 0..nx {
                        let mut acc = 0.0f32;
                        for &(off, w) in taps {
                            acc += w * row[clampi(x as isize + off, nx)];
                        }
                        o[y * nx + x] = acc;
                    }
                }
            }
            1 => {
                let s = &a[z * slice..(z + 1) * slice];
                for y in 0..ny {
                    for x in 0..nx {
                        let mut acc = 0.0f32;
                        for &(off, w) in taps {
                            acc += w * s[clampi(y as isize + off, ny) * nx + x];
                        }
                        o[y * nx + x] = acc;
                    }
                }
            }
            _ => {
                for (i, ov) in o.iter_mut().enumerate() {
                    let mut acc = 0.0f32;
                    for &(off, w) in taps {
                        acc += w * a[clampi(z as isize + off, nz) * slice + i];
                    }
                    *ov = acc;
                }
            }
        });
    out
}

/// One pass along `axis` of min or max over offsets −1..=1.
fn sep_reduce(a: &[f32], dims: [u32; 3], axis: usize, take_max: bool) -> Vec<f32> {
    let [nx, ny, nz] = udims(dims);
    let slice = nx * ny;
    let f = |p: f32, q: f32| if take_max { p.max(q) } else { p.min(q) };
    let mut out = vec![0.0f32; a.len()];
    out.par_chunks_mut(slice).enumerate().for_each(|(z, o)| {
        for y in 0..ny {
            for x in 0..nx {
                let i = z * slice + y * nx + x;
                let (lo, hi) = match axis {
                    0 => (
                        z * slice + y * nx + clampi(x as isize - 1, nx),
                        z * slice + y * nx + clampi(x as isize + 1, nx),
                    ),
                    1 => (
                        z * slice + clampi(y as isize - 1, ny) * nx + x,
                        z * slice + clampi(y as isize + 1, ny) * nx + x,
                    ),
                    _ => (
                        clampi(z as isize - 1, nz) * slice + y * nx + x,
                        clampi(z as isize + 1, nz) * slice + y * nx + x,
                    ),
                };
                o[y * nx + x] = f(f(a[lo], a[i]), a[hi]);
            }
        }
    });
    out
}

fn sep3(a: &[f32], dims: [u32; 3], taps: [&[(isize, f32)]; 3]) -> Vec<f32> {
    let t = sep_sum(a, dims, 0, taps[0]);
    let t = sep_sum(&t, dims, 1, taps[1]);
    sep_sum(&t, dims, 2, taps[2])
}

const ONES: [(isize, f32); 3] = [(-1, 1.0), (0, 1.0), (1, 1.0)];
const SMOOTH: [(isize, f32); 3] = [(-1, 1.0), (0, 2.0), (1, 1.0)];
const DIFF: [(isize, f32); 2] = [(-1, 1.0), (1, -1.0)];

/// Sum over the 3×3×3 neighbourhood (exact for integer samples).
fn sum27(a: &[f32], dims: [u32; 3]) -> Vec<f32> {
    sep3(a, dims, [&ONES, &ONES, &ONES])
}

fn minmax27(a: &[f32], dims: [u32; 3], take_max: bool) -> Vec<f32> {
    let t = sep_reduce(a, dims, 0, take_max);
    let t = sep_reduce(&t, dims, 1, take_max);
    sep_reduce(&t, dims, 2, take_max)
}

fn median27(a: &[f32], dims: [u32; 3]) -> Vec<f32> {
    let [nx, ny, nz] = udims(dims);
    let slice = nx * ny;
    let mut out = vec![0.0f32; a.len()];
    out.par_chunks_mut(slice).enumerate().for_each(|(z, o)| {
        let mut w = [0.0f32; 27];
        for y in 0..ny {
            for x in 0..nx {
                let mut n = 0;
                for k in -1..=1isize {
                    let zz = clampi(z as isize + k, nz);
                    for j in -1..=1isize {
                        let yy = clampi(y as isize + j, ny);
                        for i in -1..=1isize {
                            w[n] = a[zz * slice + yy * nx + clampi(x as isize + i, nx)];
                            n += 1;
                        }
                    }
                }
                let (_, m, _) = w.select_nth_unstable_by(13, f32::total_cmp);
                o[y * nx + x] = *m;
            }
        }
    });
    out
}

/// Window sums of `a` along `axis` over offsets `lo..=hi` with clamped indices, by running sums
/// (exact in u64).
fn window_sum_u64(a: &[u64], dims: [u32; 3], axis: usize, lo: isize, hi: isize) -> Vec<u64> {
    let [nx, ny, nz] = udims(dims);
    let slice = nx * ny;
    let mut out = vec![0u64; a.len()];
    if axis == 2 {
        out.par_chunks_mut(slice).enumerate().for_each(|(z, o)| {
            for k in lo..=hi {
                let s = &a[clampi(z as isize + k, nz) * slice..][..slice];
                for (ov, &v) in o.iter_mut().zip(s) {
                    *ov += v;
                }
            }
        });
        return out;
    }
    out.par_chunks_mut(slice).enumerate().for_each(|(z, o)| {
        let s = &a[z * slice..(z + 1) * slice];
        // A line is (start, stride, length) inside the slice.
        let (lines, stride, len) = if axis == 0 { (ny, 1, nx) } else { (nx, nx, ny) };
        for l in 0..lines {
            let start = if axis == 0 { l * nx } else { l };
            let at = |p: isize| s[start + clampi(p, len) * stride];
            let mut acc: u64 = (lo..=hi).map(at).sum();
            for p in 0..len {
                o[start + p * stride] = acc;
                acc = acc + at(p as isize + hi + 1) - at(p as isize + lo);
            }
        }
    });
    out
}

/// Background removal (`remove_backg_3d`) exactly as `background.cl`: on integer samples with
/// exact u64 window sums; on float channels with f32 sums in the kernel's order.
fn background(v: &Volume) -> Voxels {
    let (raw, vscl): (Vec<u64>, f32) = match &v.voxels {
        Voxels::U8(d) => (d.iter().map(|&x| x as u64).collect(), 255.0),
        Voxels::U16(d) => (d.iter().map(|&x| x as u64).collect(), 65535.0),
        Voxels::F32(_) => return background_float(v),
    };
    let dims = v.dims;
    let [(xl, xh), (yl, yh), (zl, zh)] = super::builtin::BACKGROUND_WINDOW;
    let sq: Vec<u64> = raw.par_iter().map(|&x| x * x).collect();
    let mut s1 = window_sum_u64(&raw, dims, 0, xl, xh);
    let mut s2 = window_sum_u64(&sq, dims, 0, xl, xh);
    s1 = window_sum_u64(&s1, dims, 1, yl, yh);
    s2 = window_sum_u64(&s2, dims, 1, yl, yh);
    s1 = window_sum_u64(&s1, dims, 2, zl, zh);
    s2 = window_sum_u64(&s2, dims, 2, zl, zh);
    let n = super::builtin::BACKGROUND_N;
    let r: Vec<f32> = (0..raw.len())
        .into_par_iter()
        .map(|i| {
            let (a1, a2) = (s1[i], s2[i]);
            let mean = a1 as f32 / n as f32;
            // n² · variance, exact in integers.
            let sd = ((n * a2 - a1 * a1) as f32).sqrt() / n as f32;
            background_voxel(raw[i] as f32, mean, sd, vscl)
        })
        .collect();
    store_like(&v.voxels, r, vscl)
}

/// Float channels: the window sums in f32, each pass summed in offset order from 0, as the
/// kernels do, so both backends round identically.
fn background_float(v: &Volume) -> Voxels {
    let dims = v.dims;
    let (a, vscl) = samples_as_f32(v);
    let [(xl, xh), (yl, yh), (zl, zh)] = super::builtin::BACKGROUND_WINDOW;
    let ones =
        |lo: isize, hi: isize| -> Vec<(isize, f32)> { (lo..=hi).map(|o| (o, 1.0)).collect() };
    let (tx, ty, tz) = (ones(xl, xh), ones(yl, yh), ones(zl, zh));
    let sq: Vec<f32> = a.par_iter().map(|&x| x * x).collect();
    let s1 = sep_sum(
        &sep_sum(&sep_sum(&a, dims, 0, &tx), dims, 1, &ty),
        dims,
        2,
        &tz,
    );
    let s2 = sep_sum(
        &sep_sum(&sep_sum(&sq, dims, 0, &tx), dims, 1, &ty),
        dims,
        2,
        &tz,
    );
    let n = super::builtin::BACKGROUND_N as f32;
    let r: Vec<f32> = (0..a.len())
        .into_par_iter()
        .map(|i| {
            let mean = s1[i] / n;
            let sd = (s2[i] / n - mean * mean).max(0.0).sqrt();
            background_voxel(a[i], mean, sd, vscl)
        })
        .collect();
    store_like(&v.voxels, r, vscl)
}

/// The per-voxel rule of `remove_backg_3d`, from the window's mean and σ.
pub(crate) fn background_voxel(c: f32, mean: f32, sd: f32, vscl: f32) -> f32 {
    use super::builtin::{BACKGROUND_GTH, BACKGROUND_GTH2, BACKGROUND_VTH};
    let mut r = if sd < BACKGROUND_VTH * vscl || c - mean < BACKGROUND_GTH * sd {
        0.0
    } else {
        c
    };
    if r - mean > BACKGROUND_GTH2 * sd {
        r -= mean;
    }
    r
}

/// Runs `filter` once on `v` with rayon; returns the new samples (same type as `v`).
pub fn run_builtin(filter: BuiltinFilter, v: &Volume) -> Result<Voxels, FilterError> {
    let dims = v.dims;
    let (a, vscl) = samples_as_f32(v);
    let r: Vec<f32> = match filter {
        BuiltinFilter::Box => sum27(&a, dims).into_par_iter().map(|s| s / 27.0).collect(),
        BuiltinFilter::Gauss => {
            let taps: Vec<(isize, f32)> = GAUSS_WEIGHTS
                .iter()
                .enumerate()
                .map(|(i, &w)| (i as isize - 3, w))
                .collect();
            sep3(&a, dims, [&taps, &taps, &taps])
        }
        BuiltinFilter::Median => median27(&a, dims),
        BuiltinFilter::Min => minmax27(&a, dims, false),
        BuiltinFilter::Max => minmax27(&a, dims, true),
        BuiltinFilter::MorphGradient => minmax27(&a, dims, true)
            .into_par_iter()
            .zip(a.par_iter())
            .map(|(m, &c)| m - c)
            .collect(),
        BuiltinFilter::Sobel => {
            let gx = sep3(&a, dims, [&DIFF, &SMOOTH, &SMOOTH]);
            let gy = sep3(&a, dims, [&SMOOTH, &DIFF, &SMOOTH]);
            let gz = sep3(&a, dims, [&SMOOTH, &SMOOTH, &DIFF]);
            (0..a.len())
                .into_par_iter()
                .map(|i| (gx[i] * gx[i] + gy[i] * gy[i] + gz[i] * gz[i]).sqrt())
                .collect()
        }
        BuiltinFilter::Laplacian => sum27(&a, dims)
            .into_par_iter()
            .zip(a.par_iter())
            .map(|(s, &c)| s - 27.0 * c)
            .collect(),
        BuiltinFilter::Sharpen => sum27(&a, dims)
            .into_par_iter()
            .zip(a.par_iter())
            .map(|(s, &c)| 2.0 * c - (s - c) / 26.0)
            .collect(),
        BuiltinFilter::Binarize => {
            use super::builtin::BINARIZE_THRESHOLD;
            a.par_iter()
                .map(|&c| {
                    if c / vscl >= BINARIZE_THRESHOLD {
                        vscl
                    } else {
                        0.0
                    }
                })
                .collect()
        }
        BuiltinFilter::Background => return Ok(background(v)),
    };
    Ok(store_like(&v.voxels, r, vscl))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// The slow, obvious window sum the running-sum version must equal.
    #[test]
    fn running_window_sums_equal_direct_sums() {
        let dims = [7, 5, 4];
        let a: Vec<u64> = (0..140).map(|i| (i * 31 % 17) as u64).collect();
        for axis in 0..3 {
            let got = window_sum_u64(&a, dims, axis, -3, 2);
            for z in 0..4isize {
                for y in 0..5isize {
                    for x in 0..7isize {
                        let mut s = 0;
                        for o in -3..=2isize {
                            let (mut p, mut q, mut r) = (x, y, z);
                            match axis {
                                0 => p = (x + o).clamp(0, 6),
                                1 => q = (y + o).clamp(0, 4),
                                _ => r = (z + o).clamp(0, 3),
                            }
                            s += a[(r * 35 + q * 7 + p) as usize];
                        }
                        assert_eq!(got[(z * 35 + y * 7 + x) as usize], s);
                    }
                }
            }
        }
    }

    #[test]
    fn separable_box_equals_the_27_tap_mean() {
        let dims = [6, 5, 4];
        let v = Volume::new(
            "t",
            dims,
            Voxels::U8((0..120).map(|i| (i * 53 % 251) as u8).collect()),
        )
        .unwrap();
        let Voxels::U8(got) = run_builtin(BuiltinFilter::Box, &v).unwrap() else {
            panic!()
        };
        for z in 0..4i32 {
            for y in 0..5i32 {
                for x in 0..6i32 {
                    let mut s = 0u32;
                    for k in -1..=1 {
                        for j in -1..=1 {
                            for i in -1..=1 {
                                let (p, q, r) = (
                                    (x + i).clamp(0, 5),
                                    (y + j).clamp(0, 4),
                                    (z + k).clamp(0, 3),
                                );
                                s += v.raw(v.index(p as u32, q as u32, r as u32)) as u32;
                            }
                        }
                    }
                    let want = (s as f32 / 27.0) as u8;
                    assert_eq!(got[v.index(x as u32, y as u32, z as u32)], want);
                }
            }
        }
    }
}
