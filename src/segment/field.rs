//! Everything one stroke's passes need, and the per-voxel formulas of the init pass (§4.5)
//! and the diffusion passes (§4.6) in f64. The Rust backend calls these directly; the OpenCL
//! kernels (`opencl/segment/brush.cl`) port them line for line and receive [`Field::cl_params`].

use super::paint::PaintBuffer;
use super::{DerivedParams, SelectMode};
use crate::render::transfer::VolumeUniforms;
use crate::scene::{Camera, ChannelSettings};
use crate::volume::{Volume, VoxelBox, Voxels};
use glam::{DMat4, DVec4};

/// Diffusion marker: leave the voxel as it is (FluoRender's `discard`).
pub const KEEP: f64 = -1.0;
/// Diffusion marker: set the voxel to 0 (Erase inside the outer disc).
pub const ZERO: f64 = -2.0;
/// Steps of the occlusion ray (§4.5).
pub const RAY_STEPS: u32 = 256;

/// One stroke's setup: data, transfer function, camera, paint buffer, parameters, boxes.
pub struct Field<'a> {
    /// The channel.
    pub vol: &'a Volume,
    /// The display's uniforms (the brush applies the same transfer function).
    pub u: VolumeUniforms,
    /// Whether the transfer function depends on the gradient (boundary term active).
    pub tf_gradient: bool,
    /// Whether a gradient is needed at all (TF boundary, or `gm_falloff < 1`).
    pub need_gradient: bool,
    /// Voxel (x, y, z, 1) → homogeneous view pixel.
    pub pixel_from_voxel: DMat4,
    /// The same, column-major.
    pub pixel_cols: [f64; 16],
    /// The paint buffer.
    pub paint: &'a PaintBuffer,
    /// The mode.
    pub mode: SelectMode,
    /// §4.3 parameters.
    pub p: DerivedParams,
    /// Occlusion test on.
    pub hidden_removal: bool,
    /// Perspective camera.
    pub perspective: bool,
    /// Ortho: the ray step in unit coordinates (towards the eye, ≈ one voxel).
    pub ray_step: [f64; 3],
    /// Perspective: the eye in unit coordinates.
    pub eye_unit: [f64; 3],
    /// Grow: the last stroke point (pixels) and the seed radius around it.
    pub grow_point: Option<([f64; 2], f64)>,
    /// Grow: the mouse direction in unit coordinates (neighbour constraint).
    pub grow_dir: Option<[f64; 3]>,
    /// Voxels the passes may change.
    pub work: VoxelBox,
}

fn dims_f(v: &Volume) -> [f64; 3] {
    v.dims.map(|d| d as f64)
}

impl<'a> Field<'a> {
    /// Sets up a stroke. `work` is the box the passes may change (see [`work_box`]).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        vol: &'a Volume,
        settings: &ChannelSettings,
        camera: &Camera,
        paint: &'a PaintBuffer,
        mode: SelectMode,
        p: DerivedParams,
        hidden_removal: bool,
        work: VoxelBox,
    ) -> Self {
        let u = VolumeUniforms::new(settings, vol.scalar_scale(), settings.sample_rate);
        let [gl, gh, gm] = u.loc17;
        let tf_gradient = !(gl <= 0.0 && gm == gh);
        let need_gradient = tf_gradient || p.gm_falloff < 1.0;
        let (w, h) = (paint.width, paint.height);
        let pixel_from_voxel =
            camera.pixel_from_voxel(vol.dims, vol.spacing, settings.scaling, w, h);
        let mv = camera.view() * camera.model(vol.dims, vol.spacing, settings.scaling);
        let inv = mv.inverse();
        let d = inv * DVec4::new(0.0, 0.0, 1.0, 0.0);
        let dir = d.truncate().normalize_or_zero();
        let inv_n = dims_f(vol).map(|n| 1.0 / n);
        let len = (dir * glam::DVec3::from(inv_n)).length();
        let ray_step = (dir * len).to_array();
        let e = inv * DVec4::new(0.0, 0.0, 0.0, 1.0);
        let eye_unit = (e.truncate() / e.w).to_array();
        Self {
            vol,
            u,
            tf_gradient,
            need_gradient,
            pixel_from_voxel,
            pixel_cols: pixel_from_voxel.to_cols_array(),
            paint,
            mode,
            p,
            hidden_removal,
            perspective: camera.perspective,
            ray_step,
            eye_unit,
            grow_point: None,
            grow_dir: None,
            work,
        }
    }

    /// Texture value at linear index `i` (what GL/CL sample: raw/255, raw/65535, float).
    #[inline]
    pub fn tv(&self, i: usize) -> f64 {
        match &self.vol.voxels {
            Voxels::U8(v) => v[i] as f64 / 255.0,
            Voxels::U16(v) => v[i] as f64 / 65535.0,
            Voxels::F32(v) => v[i] as f64,
        }
    }

    #[inline]
    fn idx(&self, x: i64, y: i64, z: i64) -> usize {
        let [nx, ny, nz] = self.vol.dims.map(|d| d as i64);
        let (x, y, z) = (x.clamp(0, nx - 1), y.clamp(0, ny - 1), z.clamp(0, nz - 1));
        ((z * ny + y) * nx + x) as usize
    }

    /// The paint value a voxel centre projects into, with its pixel position; `None` when it
    /// projects outside the view (FluoRender discards those).
    pub fn project(&self, x: u32, y: u32, z: u32) -> Option<(f32, [f64; 2])> {
        // Spelled out (not glam's product) so that the kernel's arithmetic order is the same.
        let m = &self.pixel_cols;
        let (vx, vy, vz) = (x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5);
        let row = |r: usize| m[r] * vx + m[4 + r] * vy + m[8 + r] * vz + m[12 + r];
        let w = row(3);
        if w <= 0.0 {
            return None;
        }
        let (px, py) = (row(0) / w, row(1) / w);
        let (w, h) = (self.paint.width as f64, self.paint.height as f64);
        if !(px >= 0.0 && px <= w && py >= 0.0 && py <= h) {
            return None;
        }
        let ix = (px.floor() as i64).min(self.paint.width as i64 - 1);
        let iy = (py.floor() as i64).min(self.paint.height as i64 - 1);
        Some((self.paint.get(ix, iy), [px, py]))
    }

    /// Whether unit position `p` is cut away by the channel's clip box.
    #[inline]
    pub fn clipped(&self, p: [f64; 3]) -> bool {
        self.u
            .clip
            .iter()
            .any(|c| p[0] * c[0] + p[1] * c[1] + p[2] * c[2] + c[3] < 0.0)
    }

    fn unit_centre(&self, x: u32, y: u32, z: u32) -> [f64; 3] {
        let n = dims_f(self.vol);
        [
            (x as f64 + 0.5) / n[0],
            (y as f64 + 0.5) / n[1],
            (z as f64 + 0.5) / n[2],
        ]
    }

    /// §2.7 at a voxel: central differences of clamped neighbours / spacing, then
    /// `0.5·(s<0 ? 1+g·s : g·s)`.
    pub fn gradient_voxel(&self, x: u32, y: u32, z: u32) -> f64 {
        let (x, y, z) = (x as i64, y as i64, z as i64);
        let sp = self.vol.spacing;
        let gx = 0.5 * (self.tv(self.idx(x + 1, y, z)) - self.tv(self.idx(x - 1, y, z))) / sp[0];
        let gy = 0.5 * (self.tv(self.idx(x, y + 1, z)) - self.tv(self.idx(x, y - 1, z))) / sp[1];
        let gz = 0.5 * (self.tv(self.idx(x, y, z + 1)) - self.tv(self.idx(x, y, z - 1))) / sp[2];
        self.scale_gradient((gx * gx + gy * gy + gz * gz).sqrt())
    }

    #[inline]
    fn scale_gradient(&self, g: f64) -> f64 {
        let s = self.u.loc2[0];
        0.5 * if s < 0.0 { 1.0 + g * s } else { g * s }
    }

    /// Nearest sample (clamp to edge) at unit position `p`: `texture(tex0, p)` on the brick
    /// FluoRender binds `GL_NEAREST` in `draw_mask` — the texel whose cell holds `p`.
    pub fn sample(&self, p: [f64; 3]) -> f64 {
        let n = dims_f(self.vol);
        let i = |a: usize| (p[a] * n[a]).floor() as i64;
        self.tv(self.idx(i(0), i(1), i(2)))
    }

    /// §2.7 at a unit position (`vol_grad_func` with nearest samples one texel apart).
    pub fn gradient_at(&self, p: [f64; 3]) -> f64 {
        let n = dims_f(self.vol);
        let sp = self.vol.spacing;
        let mut g2 = 0.0;
        for a in 0..3 {
            let mut hi = p;
            let mut lo = p;
            hi[a] = (p[a] + 1.0 / n[a]).clamp(0.0, 1.0);
            lo[a] = (p[a] - 1.0 / n[a]).clamp(0.0, 1.0);
            let d = 0.5 * (self.sample(hi) - self.sample(lo)) / sp[a];
            g2 += d * d;
        }
        self.scale_gradient(g2.sqrt())
    }

    /// (tf, gradient magnitude) at a voxel centre.
    pub fn tf_voxel(&self, x: u32, y: u32, z: u32) -> (f64, f64) {
        let g = if self.need_gradient {
            self.gradient_voxel(x, y, z)
        } else {
            0.0
        };
        let i = self.vol.index(x, y, z);
        (tf(self.tv(i), g, &self.u), g)
    }

    /// The occlusion test of §4.5: `true` when a structure brighter than `max(ini, 0.01)`
    /// lies between the seed and the eye, after a darker gap.
    pub fn occluded(&self, x: u32, y: u32, z: u32) -> bool {
        let mut ray = self.unit_centre(x, y, z);
        let step = if self.perspective {
            let inv_n = dims_f(self.vol).map(|n| 1.0 / n);
            let d = [
                self.eye_unit[0] - ray[0],
                self.eye_unit[1] - ray[1],
                self.eye_unit[2] - ray[2],
            ];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if l <= 0.0 {
                return false;
            }
            let d = d.map(|c| c / l);
            let s = [d[0] * inv_n[0], d[1] * inv_n[1], d[2] * inv_n[2]];
            let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
            d.map(|c| c * len)
        } else {
            self.ray_step
        };
        let th = self.p.ini_thresh.max(0.01);
        let mut flag = false;
        for _ in 0..RAY_STEPS {
            ray = [ray[0] + step[0], ray[1] + step[1], ray[2] + step[2]];
            if ray.iter().any(|&c| !(0.0..=1.0).contains(&c)) || self.clipped(ray) {
                break;
            }
            let v = self.sample(ray);
            let g = if self.tf_gradient {
                self.gradient_at(ray)
            } else {
                0.0
            };
            let c = tf(v, g, &self.u);
            if c > th && flag {
                return true;
            }
            if c <= th {
                flag = true;
            }
        }
        false
    }

    fn seed_value(&self, x: u32, y: u32, z: u32, old: u8, c: &mut VoxelCache) -> u8 {
        let (t, _) = c.tf(self, x, y, z);
        if !self.hidden_removal {
            return if t > 0.0 && t > self.p.ini_thresh {
                255
            } else {
                0
            };
        }
        if t <= self.p.ini_thresh {
            return old;
        }
        if self.occluded(x, y, z) {
            // 2.34 discards the fragment in ortho and perspective alike (SegShaderCode.h
            // `SEG_BODY_INIT_BLEND_HR_ORTHO` / `_PERSP`): the mask keeps its old value
            // (≤ 2.33's perspective variant wrote 0).
            return old;
        }
        255
    }

    /// The init pass (§4.5) at one voxel of `work`, given its old mask value.
    pub fn init_voxel(&self, x: u32, y: u32, z: u32, old: u8) -> u8 {
        self.init_cached(x, y, z, old, &mut VoxelCache::default())
    }

    /// The init pass and the diffusion's stop value at one voxel, sharing the projection and
    /// the transfer function (what the backends call).
    pub fn init_and_stop(&self, x: u32, y: u32, z: u32, old: u8, want_stop: bool) -> (u8, f64) {
        let mut c = VoxelCache::default();
        let v = self.init_cached(x, y, z, old, &mut c);
        let s = if want_stop {
            self.stop_cached(x, y, z, &mut c)
        } else {
            KEEP
        };
        (v, s)
    }

    fn init_cached(&self, x: u32, y: u32, z: u32, old: u8, c: &mut VoxelCache) -> u8 {
        if self.mode != SelectMode::Clear && c.clipped(self, x, y, z) {
            return old;
        }
        match self.mode {
            SelectMode::Clear => 0,
            SelectMode::All => 255,
            SelectMode::Invert => 255 - old,
            SelectMode::Flood => {
                let (t, _) = c.tf(self, x, y, z);
                if t > 0.0 && t > self.p.ini_thresh {
                    255
                } else {
                    0
                }
            }
            SelectMode::Diffuse => old,
            SelectMode::Erase => match c.project(self, x, y, z) {
                Some((pv, _)) if pv >= 0.45 => 0,
                _ => old,
            },
            SelectMode::Solid => match c.project(self, x, y, z) {
                Some((pv, _)) if pv >= 0.95 => 255,
                _ => old,
            },
            SelectMode::Isolate | SelectMode::Select => match c.project(self, x, y, z) {
                Some((pv, _)) if pv >= 0.95 => self.seed_value(x, y, z, old, c),
                _ => old,
            },
            SelectMode::Grow => match (c.project(self, x, y, z), self.grow_point) {
                (Some((_, px)), Some((g, r)))
                    if ((px[0] - g[0]) * (px[0] - g[0]) + (px[1] - g[1]) * (px[1] - g[1]))
                        .sqrt()
                        <= r =>
                {
                    self.seed_value(x, y, z, old, c)
                }
                _ => old,
            },
        }
    }

    /// The stop value `g` of the diffusion (§4.6) at one voxel: [`KEEP`], [`ZERO`], or g in (0, 1].
    /// Constant over the iterations (the data does not change), so it is computed once.
    pub fn stop_voxel(&self, x: u32, y: u32, z: u32) -> f64 {
        self.stop_cached(x, y, z, &mut VoxelCache::default())
    }

    fn stop_cached(&self, x: u32, y: u32, z: u32, c: &mut VoxelCache) -> f64 {
        if c.clipped(self, x, y, z) {
            return KEEP;
        }
        if !matches!(self.mode, SelectMode::Flood | SelectMode::Grow) {
            match c.project(self, x, y, z) {
                Some((pv, _)) if pv >= 0.45 => {}
                _ => return KEEP,
            }
        }
        if self.mode == SelectMode::Erase {
            return ZERO;
        }
        let (t, g) = c.tf(self, x, y, z);
        if t == 0.0 {
            return KEEP;
        }
        let vx = t.min(1.0);
        let vy = g;
        let DerivedParams {
            gm_falloff: gmf,
            scl_falloff: sf,
            scl_translate: st,
            ..
        } = self.p;
        let g_grad = if gmf >= 1.0 {
            1.0
        } else if vy > gmf.sqrt() * 2.12 {
            0.0
        } else {
            (-vy * vy / gmf).exp()
        };
        let g_scal = if vx > st {
            1.0
        } else if sf > 0.0 {
            if vx < st - sf.sqrt() * 2.12 {
                0.0
            } else {
                (-(vx - st) * (vx - st) / sf).exp()
            }
        } else {
            0.0
        };
        let stop = g_grad * g_scal;
        if stop == 0.0 {
            KEEP
        } else {
            stop
        }
    }

    /// One diffusion step at one voxel: `(1−g)·u + g·max₂₆(u)` with the neighbour-intensity
    /// check; `mask(x, y, z)` reads the previous iteration (coordinates already clamped).
    pub fn diffuse_voxel(
        &self,
        x: u32,
        y: u32,
        z: u32,
        stop: f64,
        mask: impl Fn(u32, u32, u32) -> u8,
    ) -> u8 {
        let old = mask(x, y, z);
        if stop == KEEP {
            return old;
        }
        if stop == ZERO {
            return 0;
        }
        let [nx, ny, nz] = self.vol.dims;
        let cc = old as f64 / 255.0;
        let mut best = cc;
        let mut best_at = (x, y, z);
        for i in -1i64..=1 {
            for j in -1i64..=1 {
                for k in -1i64..=1 {
                    if let Some(d) = self.grow_dir {
                        let l = ((i * i + j * j + k * k) as f64).sqrt();
                        let ang =
                            (i as f64 / l) * d[0] + (j as f64 / l) * d[1] + (k as f64 / l) * d[2];
                        // NaN for the centre (0/0): `ang < 0.5` is false, as in GLSL.
                        if ang < 0.5 {
                            continue;
                        }
                    }
                    let bx = (x as i64 + i).clamp(0, nx as i64 - 1) as u32;
                    let by = (y as i64 + j).clamp(0, ny as i64 - 1) as u32;
                    let bz = (z as i64 + k).clamp(0, nz as i64 - 1) as u32;
                    let m = mask(bx, by, bz) as f64 / 255.0;
                    if m > best {
                        best = m;
                        best_at = (bx, by, bz);
                    }
                }
            }
        }
        let gmf = self.p.gm_falloff;
        if gmf > 0.0 {
            let m = self.tv(self.vol.index(best_at.0, best_at.1, best_at.2)) + gmf;
            let mx = self.tv(self.vol.index(x, y, z));
            if m < mx || m - mx > 2.0 * gmf {
                return old;
            }
        }
        quantize((1.0 - stop) * cc + best * stop)
    }

    /// The parameter block the kernels read (layout documented in `brush.cl`).
    pub fn cl_params(&self) -> Vec<f64> {
        let mut p = vec![0.0; PARAMS_LEN];
        p[0..16].copy_from_slice(&self.pixel_from_voxel.to_cols_array());
        p[16] = self.paint.width as f64;
        p[17] = self.paint.height as f64;
        p[18] = self.u.loc2[0];
        p[19] = self.u.loc2[2];
        p[20] = self.u.loc2[3];
        p[21] = self.u.loc3[3];
        p[22] = self.u.loc3[0];
        p[23] = self.u.loc3[1];
        p[24] = self.u.loc3[2];
        p[25..28].copy_from_slice(&self.u.loc17);
        p[28] = self.u.loc18[1];
        p[29] = self.p.ini_thresh;
        p[30] = self.p.gm_falloff;
        p[31] = self.p.scl_falloff;
        p[32] = self.p.scl_translate;
        p[33] = self.mode.id() as f64;
        p[34] = self.hidden_removal as u8 as f64;
        p[35] = self.perspective as u8 as f64;
        p[36] = self.tf_gradient as u8 as f64;
        p[37] = self.need_gradient as u8 as f64;
        p[38..41].copy_from_slice(&self.ray_step);
        p[41..44].copy_from_slice(&self.eye_unit);
        p[44..47].copy_from_slice(&self.vol.spacing);
        p[47..50].copy_from_slice(&dims_f(self.vol));
        if let Some((g, r)) = self.grow_point {
            p[50] = g[0];
            p[51] = g[1];
            p[52] = r;
        } else {
            p[52] = -1.0;
        }
        if let Some(d) = self.grow_dir {
            p[53] = 1.0;
            p[54..57].copy_from_slice(&d);
        }
        for (c, plane) in self.u.clip.iter().enumerate() {
            p[57 + 4 * c..61 + 4 * c].copy_from_slice(plane);
        }
        p
    }
}

/// Per-voxel memo of the projection, clip test and transfer function, so the init pass and
/// the stop function evaluate each once.
#[derive(Default)]
pub struct VoxelCache {
    clip: Option<bool>,
    proj: Option<Option<(f32, [f64; 2])>>,
    tf: Option<(f64, f64)>,
}

impl VoxelCache {
    fn clipped(&mut self, f: &Field, x: u32, y: u32, z: u32) -> bool {
        *self
            .clip
            .get_or_insert_with(|| f.clipped(f.unit_centre(x, y, z)))
    }
    fn project(&mut self, f: &Field, x: u32, y: u32, z: u32) -> Option<(f32, [f64; 2])> {
        *self.proj.get_or_insert_with(|| f.project(x, y, z))
    }
    fn tf(&mut self, f: &Field, x: u32, y: u32, z: u32) -> (f64, f64) {
        *self.tf.get_or_insert_with(|| f.tf_voxel(x, y, z))
    }
}

/// The `tf` of the display's transfer function (§2.5), without the alpha power the brush does
/// not use: [`crate::render::transfer::transfer_tf`] itself, so the brush and the renderer agree.
#[inline]
pub fn tf(x: f64, g: f64, u: &VolumeUniforms) -> f64 {
    crate::render::transfer::transfer_tf(x, g, u)
}

/// Length of [`Field::cl_params`].
pub const PARAMS_LEN: usize = 81;

/// GL's float → UNORM8 conversion: `floor(clamp(v,0,1)·255 + 0.5)`.
#[inline]
pub fn quantize(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5).floor() as u8
}

/// The voxels whose centres can project into the pixel rectangle `[x0,x1)×[y0,y1)`
/// (FluoRender's `PaintBoxes`, done exactly per row): along each voxel row the homogeneous
/// projection is linear in x, so each edge of the rectangle bounds x by one inequality.
/// One voxel of slack each side; the passes still test every voxel.
pub fn work_box(dims: [u32; 3], pixel_from_voxel: &DMat4, rect: [u32; 4]) -> VoxelBox {
    let [x0, x1, y0, y1] = rect.map(|v| v as f64);
    let m = pixel_from_voxel;
    let col = |c: usize| m.col(c);
    let (cx, cy, cz, cw) = (col(0), col(1), col(2), col(3));
    let nx = dims[0] as f64;
    let mut lo = [u32::MAX; 3];
    let mut hi = [0u32; 3];
    let mut any = false;
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            // h(x) = a + b·x for x the voxel centre.
            let a = cy * (y as f64 + 0.5) + cz * (z as f64 + 0.5) + cw;
            let b = cx;
            let mut lo_x = 0.0f64;
            let mut hi_x = nx;
            let mut empty = false;
            // Each constraint: alpha + beta·xc ≥ 0 with xc = x + 0.5.
            let cons = [
                (a.w, b.w),
                (a.x - x0 * a.w, b.x - x0 * b.w),
                (x1 * a.w - a.x, x1 * b.w - b.x),
                (a.y - y0 * a.w, b.y - y0 * b.w),
                (y1 * a.w - a.y, y1 * b.w - b.y),
            ];
            for (al, be) in cons {
                if be.abs() < 1e-12 {
                    if al < 0.0 {
                        empty = true;
                    }
                } else {
                    let t = -al / be - 0.5;
                    if be > 0.0 {
                        lo_x = lo_x.max(t - 1.0);
                    } else {
                        hi_x = hi_x.min(t + 1.0);
                    }
                }
            }
            if empty || lo_x > hi_x || hi_x < 0.0 || lo_x > nx - 1.0 {
                continue;
            }
            let a0 = lo_x.floor().max(0.0) as u32;
            let a1 = (hi_x.ceil().min(nx - 1.0)) as u32;
            if a0 > a1 {
                continue;
            }
            any = true;
            lo[0] = lo[0].min(a0);
            hi[0] = hi[0].max(a1);
            lo[1] = lo[1].min(y);
            hi[1] = hi[1].max(y);
            lo[2] = lo[2].min(z);
            hi[2] = hi[2].max(z);
        }
    }
    if !any {
        return VoxelBox::default();
    }
    VoxelBox::new(lo, [0, 1, 2].map(|a| hi[a] - lo[a] + 1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::transfer::transfer;

    #[test]
    fn tf_is_bit_identical_to_the_display_transfer_function() {
        let cases = [
            ChannelSettings::default(),
            ChannelSettings {
                gamma3d: 1.7,
                lo_thresh: 0.1,
                hi_thresh: 0.8,
                soft_thresh: 0.05,
                boundary: [0.05, 0.3, 0.6],
                offsets: [0.1, 0.9],
                invert: true,
                ..ChannelSettings::default()
            },
        ];
        for s in &cases {
            for scale in [1.0, 65535.0 / 4095.0] {
                let u = VolumeUniforms::new(s, scale, 2.0);
                for i in 0..=400 {
                    for g in [0.0, 0.01, 0.2, 0.7] {
                        let x = i as f64 / 400.0;
                        assert_eq!(
                            tf(x, g, &u).to_bits(),
                            transfer(x, g, &u).0.to_bits(),
                            "x {x} g {g}"
                        );
                    }
                }
            }
        }
    }
}
