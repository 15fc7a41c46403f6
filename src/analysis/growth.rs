//! FluoRender's growth-based component generator (reference §5.1, `CompGenerator::ShuffleID`
//! and `Grow`, kernels `str_cl_shuffle_id_3d` / `str_cl_brainbow_3d`), in plain Rust.
//!
//! Unlike [`components`](super::components) this is not an exact labelling: every voxel
//! with texture value ≥ 1e−4 (inside the mask, off the x/y border) gets a unique id — the
//! bit-reversed Morton interleave of (x, y) with z in the high bits, + 1 — and then, for
//! `iterations` rounds, takes the largest id among its 26 neighbours when a stochastic test
//! against the stop function passes. Voxels below the threshold keep their seed id and end
//! as 1-voxel components that the size filter removes.
//!
//! Deterministic here: voxels are visited in raster order and the random number is
//! FluoRender's `(rcnt % seed) / seed + 1e−4` with `rcnt` counting the voxels visited so far
//! (on the GPU it is an atomic counter, so the order there varies from run to run). Updates
//! are in place, as on the GPU, so a label may travel further than one voxel per round.
//!
//! [`generate_opencl`] runs the same two kernels as FluoRender (`opencl/analysis/growth.cl`,
//! on buffers); there the visiting order and `rcnt` are the device's, so results match the
//! Rust version exactly only where the stop function is 0 or 1 everywhere and the growth
//! converges (what the tests check).

use super::components::{renumber_raster, Labeling};
use super::{voxel_count, AnalysisError};
use crate::compute::ComputeContext;
use crate::volume::{Mask, Volume};

/// Parameters of [`generate`]; defaults are FluoRender's XML defaults.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct GrowthParams {
    /// Growth rounds (`iter`, 30; FluoRender's −1 = max(nx, ny, nz) is `None`).
    pub iterations: Option<u32>,
    /// Normalized intensity threshold (`thresh` 0.5) × `tfactor` (1).
    pub threshold: f64,
    /// Use the soft falloffs (`diff`); off by default.
    pub diffusion: bool,
    /// Falloff of both Gaussians when `diffusion` is on (`falloff` 0.01).
    pub falloff: f64,
    /// Drop components with fewer voxels (`use_min`/`min_num`: on, 100).
    pub min_size: Option<u64>,
    /// Drop components with more voxels (`use_max`/`max_num`: off).
    pub max_size: Option<u64>,
}

impl Default for GrowthParams {
    fn default() -> Self {
        Self {
            iterations: Some(30),
            threshold: 0.5,
            diffusion: false,
            falloff: 0.01,
            min_size: Some(100),
            max_size: None,
        }
    }
}

/// FluoRender's `reverse_bit(val, len)`: the lowest `len` bits of `val` reversed.
pub fn reverse_bits(val: u32, len: u32) -> u32 {
    if len == 0 {
        return 0;
    }
    val.reverse_bits() >> (32 - len)
}

/// Bits needed for indices below `n` (FluoRender's `lenx`/`lenz`).
fn bit_len(n: u32) -> u32 {
    32 - n.saturating_sub(1).max(1).leading_zeros()
}

/// The seed id of voxel (i, j, k): reversed-bit Morton interleave of (i, j), k above, + 1.
pub fn shuffled_id(i: u32, j: u32, k: u32, lenx: u32, lenz: u32) -> u32 {
    let x = reverse_bits(i, lenx);
    let y = reverse_bits(j, lenx);
    let z = reverse_bits(k, lenz);
    let mut res = 0u32;
    for ii in 0..lenx {
        res |= ((1 << ii) & x) << ii;
        res |= ((1 << ii) & y) << (ii + 1);
    }
    res |= z << (lenx * 2);
    res + 1
}

/// The stop function of `str_cl_brainbow_3d` (same form as the brush's, §4.6).
pub fn stop_function(value: f64, grad: f64, value_t: f64, value_f: f64, grad_f: f64) -> f64 {
    let g = if grad_f > 0.0 {
        if grad > grad_f.sqrt() * 2.12 {
            0.0
        } else {
            (-grad * grad / grad_f).exp()
        }
    } else {
        1.0
    };
    let v = if value > value_t {
        1.0
    } else if value_f > 0.0 {
        if value < value_t - value_f.sqrt() * 2.12 {
            0.0
        } else {
            (-(value - value_t) * (value - value_t) / value_f).exp()
        }
    } else {
        0.0
    };
    g * v
}

/// Runs the generator on `vol` (inside `mask` when given) and returns the components,
/// renumbered 1.. in raster order of first voxel after the size filter.
pub fn generate(
    vol: &Volume,
    mask: Option<&Mask>,
    params: &GrowthParams,
) -> Result<Labeling, AnalysisError> {
    let dims = vol.dims;
    if let Some(m) = mask {
        super::check_mask(vol, m)?;
    }
    let (nx, ny, nz) = (dims[0] as usize, dims[1] as usize, dims[2] as usize);
    let n = voxel_count(dims);
    let lenx = bit_len(dims[0].max(dims[1]));
    let lenz = bit_len(dims[2]);
    if 2 * lenx + lenz > 31 {
        return Err(AnalysisError::TooLarge(format!(
            "growth ids for dims {dims:?} need {} bits (31 available)",
            2 * lenx + lenz
        )));
    }
    let in_mask = |i: usize| mask.is_none_or(|m| m.data[i] > 0);
    // ShuffleID.
    let mut label = vec![0u32; n];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let idx = (k * ny + j) * nx + i;
                if !in_mask(idx) || vol.texture_value(idx) < 1e-4 {
                    continue;
                }
                if i < 1 || i + 2 > nx || j < 1 || j + 2 > ny {
                    continue;
                }
                label[idx] = shuffled_id(i as u32, j as u32, k as u32, lenx, lenz);
            }
        }
    }
    // Grow.
    let iterations = params
        .iterations
        .unwrap_or_else(|| dims.iter().copied().max().unwrap_or(1));
    let seed = iterations.max(11) as u64;
    let sscale = vol.scalar_scale();
    let value_t = params.threshold;
    let (value_f, grad_f) = if params.diffusion {
        (params.falloff, params.falloff)
    } else {
        (0.0, 0.0)
    };
    let tex = |x: i64, y: i64, z: i64| -> f64 {
        // CLK_ADDRESS_CLAMP_TO_EDGE
        let x = x.clamp(0, nx as i64 - 1) as usize;
        let y = y.clamp(0, ny as i64 - 1) as usize;
        let z = z.clamp(0, nz as i64 - 1) as usize;
        vol.texture_value((z * ny + y) * nx + x)
    };
    let mut rcnt: u64 = 0;
    for _ in 0..iterations {
        for k in 0..nz as i64 {
            for j in 0..ny as i64 {
                for i in 0..nx as i64 {
                    let idx = ((k as usize * ny) + j as usize) * nx + i as usize;
                    if !in_mask(idx) {
                        continue;
                    }
                    let mut label_v = label[idx];
                    if label_v == 0 || label_v & 0x8000_0000 != 0 {
                        continue;
                    }
                    rcnt += 1;
                    let value = tex(i, j, k) * sscale;
                    let g = [
                        tex(i + 1, j, k) - tex(i - 1, j, k),
                        tex(i, j + 1, k) - tex(i, j - 1, k),
                        tex(i, j, k + 1) - tex(i, j, k - 1),
                    ];
                    let grad = (g.iter().map(|v| (v * sscale) * (v * sscale)).sum::<f64>()).sqrt();
                    let stop = stop_function(value, grad, value_t, value_f, grad_f);
                    let random = (rcnt % seed) as f64 / seed as f64 + 1e-4;
                    if stop < random {
                        continue;
                    }
                    for dz in -1..=1i64 {
                        for dy in -1..=1i64 {
                            for dx in -1..=1i64 {
                                let (x, y, z) = (i + dx, j + dy, k + dz);
                                if x < 0
                                    || y < 0
                                    || z < 0
                                    || x >= nx as i64
                                    || y >= ny as i64
                                    || z >= nz as i64
                                {
                                    continue;
                                }
                                let ni = ((z as usize * ny) + y as usize) * nx + x as usize;
                                if !in_mask(ni) {
                                    continue;
                                }
                                let m = label[ni];
                                if m <= label_v || m & 0x8000_0000 != 0 {
                                    continue;
                                }
                                label_v = m;
                            }
                        }
                    }
                    label[idx] = label_v;
                }
            }
        }
    }
    let l = renumber_raster(dims, &label);
    let mut l = super::components::filter_sizes(l, params.min_size, params.max_size);
    l.labels.spacing = vol.spacing;
    Ok(l)
}

/// [`generate`] on the OpenCL device: FluoRender's `ShuffleID` and `Grow` kernels
/// (`opencl/analysis/growth.cl`), then the same renumbering and size filter.
pub fn generate_opencl(
    cl: &ComputeContext,
    vol: &Volume,
    mask: Option<&Mask>,
    params: &GrowthParams,
) -> Result<Labeling, AnalysisError> {
    let dims = vol.dims;
    if let Some(m) = mask {
        super::check_mask(vol, m)?;
    }
    let n = voxel_count(dims);
    if n == 0 {
        return generate(vol, mask, params);
    }
    let lenx = bit_len(dims[0].max(dims[1]));
    let lenz = bit_len(dims[2]);
    if 2 * lenx + lenz > 31 {
        return Err(AnalysisError::TooLarge(format!(
            "growth ids for dims {dims:?} need {} bits (31 available)",
            2 * lenx + lenz
        )));
    }
    let iterations = params
        .iterations
        .unwrap_or_else(|| dims.iter().copied().max().unwrap_or(1));
    let seed = iterations.max(11);
    let (value_f, grad_f) = if params.diffusion {
        (params.falloff, params.falloff)
    } else {
        (0.0, 0.0)
    };
    let values: Vec<f32> = (0..n).map(|i| vol.texture_value(i) as f32).collect();
    let mask_bytes: Vec<u8> = match mask {
        Some(m) => m.data.clone(),
        None => vec![255; n],
    };
    let program = cl.program("analysis/growth.cl", "")?;
    let e = |what: &'static str| move |err: ocl::Error| cl.call_error(what, err);
    let value_buf = ocl::Buffer::<f32>::builder()
        .queue(cl.queue.clone())
        .len(n)
        .copy_host_slice(&values)
        .flags(ocl::flags::MEM_READ_ONLY)
        .build()
        .map_err(e("value buffer"))?;
    let mask_buf = ocl::Buffer::<u8>::builder()
        .queue(cl.queue.clone())
        .len(n)
        .copy_host_slice(&mask_bytes)
        .flags(ocl::flags::MEM_READ_ONLY)
        .build()
        .map_err(e("mask buffer"))?;
    let label_buf = ocl::Buffer::<u32>::builder()
        .queue(cl.queue.clone())
        .len(n)
        .build()
        .map_err(e("label buffer"))?;
    let rcnt = ocl::Buffer::<u32>::builder()
        .queue(cl.queue.clone())
        .len(1)
        .fill_val(0u32)
        .build()
        .map_err(e("counter buffer"))?;
    let gws = [dims[0] as usize, dims[1] as usize, dims[2] as usize];
    let seed_k = ocl::Kernel::builder()
        .program(&program)
        .name("growth_seed")
        .queue(cl.queue.clone())
        .global_work_size(gws)
        .arg(&value_buf)
        .arg(&mask_buf)
        .arg(&label_buf)
        .arg(dims[0])
        .arg(dims[1])
        .arg(dims[2])
        .arg(lenx)
        .arg(lenz)
        .build()
        .map_err(e("kernel growth_seed"))?;
    let step = ocl::Kernel::builder()
        .program(&program)
        .name("growth_step")
        .queue(cl.queue.clone())
        .global_work_size(gws)
        .arg(&value_buf)
        .arg(&mask_buf)
        .arg(&label_buf)
        .arg(dims[0])
        .arg(dims[1])
        .arg(dims[2])
        .arg(&rcnt)
        .arg(seed)
        .arg(params.threshold as f32)
        .arg(value_f as f32)
        .arg(grad_f as f32)
        .arg(vol.scalar_scale() as f32)
        .build()
        .map_err(e("kernel growth_step"))?;
    crate::gpu::cl::enqueue_kernel(&seed_k).map_err(e("growth_seed launch"))?;
    for _ in 0..iterations {
        crate::gpu::cl::enqueue_kernel(&step).map_err(e("growth_step launch"))?;
    }
    let mut ids = vec![0u32; n];
    label_buf.read(&mut ids).enq().map_err(e("label read"))?;
    let l = renumber_raster(dims, &ids);
    let mut l = super::components::filter_sizes(l, params.min_size, params.max_size);
    l.labels.spacing = vol.spacing;
    Ok(l)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn reverse_bits_matches_fluorender() {
        // reverse_bit(1, 3) = 0b100, reverse_bit(6, 3) = 0b011.
        assert_eq!(reverse_bits(1, 3), 4);
        assert_eq!(reverse_bits(6, 3), 3);
        assert_eq!(reverse_bits(0, 5), 0);
        assert_eq!(bit_len(8), 3);
        assert_eq!(bit_len(9), 4);
        assert_eq!(bit_len(1), 1);
    }

    #[test]
    fn ids_are_unique() {
        let (lenx, lenz) = (bit_len(10), bit_len(5));
        let mut seen = std::collections::HashSet::new();
        for k in 0..5 {
            for j in 0..10 {
                for i in 0..10 {
                    assert!(seen.insert(shuffled_id(i, j, k, lenx, lenz)));
                }
            }
        }
    }
}
