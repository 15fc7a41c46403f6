//! The CPU reference renderer (plain Rust, f64): the same bricks, slices, transfer function,
//! blending, channel/output/base compositing and tone mapping as [`super::volume_renderer`],
//! evaluated per pixel for small images. Tests compare the GL result with it.
//!
//! A pixel's ray (through its centre) meets each slice plane of a brick in one point; the point
//! counts when it lies inside the brick's geometry box — exactly the fragments GL rasterises for
//! the slice polygon, up to edge ties. Texture reads are trilinear with clamp-to-edge, as GL's
//! LINEAR filter on the brick texture. Gradients (shading, boundary, gradient colormaps),
//! shading and fog follow the shader too.

use super::slicing;
use super::transfer::{self, VolumeUniforms};
use super::volume_renderer::{view_dirs, RendererSettings};
use crate::scene::{RenderMode, Scene, ToneMap};
use crate::volume::brick::{self, Brick};
use glam::{DMat4, DVec3, DVec4};

/// An RGBA f64 image, bottom row first (as GL reads).
#[derive(Clone, Debug)]
pub struct ImageF64 {
    /// Width.
    pub w: u32,
    /// Height.
    pub h: u32,
    /// RGBA per pixel.
    pub px: Vec<[f64; 4]>,
}

impl ImageF64 {
    /// A transparent black `w`×`h` image.
    pub fn new(w: u32, h: u32) -> Self {
        Self {
            w,
            h,
            px: vec![[0.0; 4]; (w * h) as usize],
        }
    }
}

fn sample(data: &[f64], n: [u32; 3], tc: [f64; 3]) -> f64 {
    let mut i0 = [0usize; 3];
    let mut i1 = [0usize; 3];
    let mut f = [0.0; 3];
    for a in 0..3 {
        let u = tc[a] * n[a] as f64 - 0.5;
        let fl = u.floor();
        f[a] = u - fl;
        let clamp = |v: f64| v.clamp(0.0, (n[a] - 1) as f64) as usize;
        i0[a] = clamp(fl);
        i1[a] = clamp(fl + 1.0);
    }
    let at = |x: usize, y: usize, z: usize| data[(z * n[1] as usize + y) * n[0] as usize + x];
    let mut v = 0.0;
    for (dz, wz) in [(i0[2], 1.0 - f[2]), (i1[2], f[2])] {
        for (dy, wy) in [(i0[1], 1.0 - f[1]), (i1[1], f[1])] {
            for (dx, wx) in [(i0[0], 1.0 - f[0]), (i1[0], f[0])] {
                v += wx * wy * wz * at(dx, dy, dz);
            }
        }
    }
    v
}

/// Texture values (as GL samples them) of one brick.
fn brick_values(src: &dyn crate::scene::VoxelSource, b: &Brick) -> Vec<f64> {
    let st = src.sample_type();
    let mut bytes = vec![0u8; b.voxels.voxel_count() * st.bytes()];
    src.read_box(&b.voxels, &mut bytes);
    match st {
        crate::volume::SampleType::U8 => bytes.iter().map(|&v| v as f64 / 255.0).collect(),
        crate::volume::SampleType::U16 => bytes
            .chunks_exact(2)
            .map(|c| u16::from_ne_bytes([c[0], c[1]]) as f64 / 65535.0)
            .collect(),
        crate::volume::SampleType::F32 => bytes
            .chunks_exact(4)
            .map(|c| f32::from_ne_bytes([c[0], c[1], c[2], c[3]]) as f64)
            .collect(),
    }
}

struct ChannelPrep {
    u: VolumeUniforms,
    gradient: bool,
    shading: Option<([f64; 3], f64, f64)>,
    legacy: Option<[f64; 4]>,
    light: [f64; 3],
    fog: Option<(f64, f64, f64)>,
    eye_from_unit: DMat4,
    spacing: [f64; 3],
    mask: Option<std::sync::Arc<crate::volume::Mask>>,
    labels: Option<std::sync::Arc<crate::volume::LabelVolume>>,
    mip: bool,
    bricks: Vec<Brick>,
    values: Vec<Vec<f64>>,
    /// The bricks at t − 1 (projections 10, 11; the current ones when there is no t − 1).
    previous: Option<Vec<Vec<f64>>>,
    clip_from_unit: DMat4,
}

fn prep(scene: &Scene, c: usize, settings: &RendererSettings, aspect: f64) -> ChannelPrep {
    let ch = &scene.channels[c];
    let src = &ch.source;
    let dims = src.dims();
    let (u, _) = super::volume_renderer::channel_uniforms(ch, settings);
    let bricks = brick::bricks(dims, settings.brick_size);
    let values = bricks
        .iter()
        .map(|b| brick_values(src.as_ref(), b))
        .collect();
    let previous = ch
        .previous_time_source()
        .map(|p| bricks.iter().map(|b| brick_values(p.as_ref(), b)).collect());
    let s = &ch.settings;
    let (_, light) = view_dirs(scene, ch);
    let (fs, fe) = super::volume_renderer::fog_range(scene, ch);
    ChannelPrep {
        gradient: s.shading
            || s.boundary[0] > 0.0
            || (matches!(s.colormap_proj, 8 | 9 | 11) && (u.main_colormap || u.mask_colormap)),
        light: [light.x, light.y, light.z],
        shading: s.shading.then_some((
            [light.x, light.y, light.z],
            s.shading_params[0],
            s.shading_params[1],
        )),
        legacy: s.legacy_shading,
        fog: scene.fog.enabled.then_some((scene.fog.intensity, fs, fe)),
        eye_from_unit: scene.camera.view() * scene.camera.channel_model(ch),
        spacing: src.spacing(),
        u,
        mask: scene
            .masks
            .get(&c)
            .map(|m| m.mask.clone())
            .filter(|m| m.dims == dims),
        labels: scene.labels.get(&c).cloned().filter(|l| l.dims == dims),
        mip: ch.settings.render_mode == RenderMode::Mip,
        bricks,
        values,
        previous,
        clip_from_unit: scene.camera.projection(aspect)
            * scene.camera.view()
            * scene.camera.channel_model(ch),
    }
}

fn clipped(p: [f64; 3], u: &VolumeUniforms) -> bool {
    u.clip
        .iter()
        .any(|pl| p[0] * pl[0] + p[1] * pl[1] + p[2] * pl[2] + pl[3] < 0.0)
}

/// Renders one draw unit (its channels interleaved per slice when several) into a `w`×`h`
/// channel image of a view with `aspect` (the full view's, also for a denoise-size buffer).
fn render_unit(
    scene: &Scene,
    channels: &[usize],
    settings: &RendererSettings,
    w: u32,
    h: u32,
    aspect: f64,
) -> ImageF64 {
    let preps: Vec<ChannelPrep> = channels
        .iter()
        .map(|&c| prep(scene, c, settings, aspect))
        .collect();
    let first = &scene.channels[channels[0]];
    let dims = first.source.dims();
    let (dir, _) = view_dirs(scene, first);
    let rate0 = super::volume_renderer::channel_rate(first, settings);
    let dt = slicing::slice_spacing(dir, dims, first.display_spacing(), rate0);
    let eye = super::volume_renderer::eye_in_unit(scene, first);
    let order = slicing::sort_bricks_back_to_front(&preps[0].bricks, dir, eye);
    let inv = preps[0].clip_from_unit.inverse();
    let mip = preps[0].mip;
    let mut img = ImageF64::new(w, h);
    for py in 0..h {
        for px in 0..w {
            let ndc = [
                (px as f64 + 0.5) / w as f64 * 2.0 - 1.0,
                (py as f64 + 0.5) / h as f64 * 2.0 - 1.0,
            ];
            let unproject = |z: f64| {
                let p = inv * DVec4::new(ndc[0], ndc[1], z, 1.0);
                DVec3::new(p.x, p.y, p.z) / p.w
            };
            let (o, e) = (unproject(-1.0), unproject(1.0));
            let d = e - o;
            let mut acc = [0.0f64; 4];
            for &bi in &order {
                let b = &preps[0].bricks[bi];
                for s in slicing::brick_slices(b, dir, dt) {
                    let denom = d.dot(dir);
                    if denom.abs() < 1e-15 {
                        continue;
                    }
                    let k = (s.t - o.dot(dir)) / denom;
                    let p = o + d * k;
                    let inside = (0..3)
                        .all(|a| p[a] >= b.bbox.min[a] - 1e-12 && p[a] <= b.bbox.max[a] + 1e-12);
                    if !inside {
                        continue;
                    }
                    let tc = b.tex_from_unit([p.x, p.y, p.z]);
                    for cp in &preps {
                        let u = &cp.u;
                        if clipped([p.x, p.y, p.z], u) {
                            continue;
                        }
                        let x = sample(&cp.values[bi], b.voxels.size, tc);
                        // Masks and labels are sampled NEAREST: the voxel whose cell holds the point.
                        let v: [usize; 3] = std::array::from_fn(|a| {
                            let t = (tc[a] * b.voxels.size[a] as f64)
                                .floor()
                                .clamp(0.0, (b.voxels.size[a] - 1) as f64);
                            b.voxels.offset[a] as usize + t as usize
                        });
                        let masked = cp.mask.as_ref().is_some_and(|m| {
                            m.data[(v[2] * m.dims[1] as usize + v[1]) * m.dims[0] as usize + v[0]]
                                > 0
                        });
                        let mut ctx = transfer::SampleContext::default();
                        let mut g = 0.0;
                        if cp.gradient {
                            let n = b.voxels.size;
                            let at = |d: [f64; 3]| {
                                let t: [f64; 3] =
                                    std::array::from_fn(|a| (tc[a] + d[a]).clamp(0.0, 1.0));
                                sample(&cp.values[bi], n, t)
                            };
                            let step: [f64; 3] = std::array::from_fn(|a| 1.0 / n[a] as f64);
                            let grad: [f64; 3] = std::array::from_fn(|a| {
                                let mut e = [0.0; 3];
                                e[a] = step[a];
                                let mut m = [0.0; 3];
                                m[a] = -step[a];
                                0.5 * (at(e) - at(m)) / cp.spacing[a]
                            });
                            g = transfer::gradient_magnitude(grad, u);
                            ctx.grad = grad;
                        }
                        ctx.shading = cp.shading;
                        ctx.light = cp.light;
                        ctx.legacy = cp.legacy;
                        ctx.label = cp.labels.as_ref().map(|l| {
                            l.labels[(v[2] * l.dims[1] as usize + v[1]) * l.dims[0] as usize + v[0]]
                        });
                        if let Some((i, fs, fe)) = cp.fog {
                            let e = cp.eye_from_unit * DVec4::new(p.x, p.y, p.z, 1.0);
                            ctx.fog = Some((i, fs, fe, (e.z / e.w).abs()));
                        }
                        if let Some(prev) = &cp.previous {
                            let xp = sample(&prev[bi], b.voxels.size, tc);
                            ctx.v4d = transfer::v4d(u.colormap_proj, x, xp, ctx.grad, cp.spacing);
                        }
                        let f = if transfer::mip_colormap(cp.mip, u) {
                            transfer::mip_encode_with(x, g, masked, [p.x, p.y, p.z], u, &ctx)
                        } else {
                            transfer::fragment_with(x, g, masked, [p.x, p.y, p.z], u, &ctx)
                        };
                        if mip {
                            for i in 0..4 {
                                acc[i] = acc[i].max(f[i]);
                            }
                        } else {
                            let keep = 1.0 - f[3];
                            for i in 0..4 {
                                acc[i] = f[i] + acc[i] * keep;
                            }
                        }
                    }
                }
            }
            if transfer::mip_colormap(mip, &preps[0].u) {
                acc = transfer::mip_decode(acc, &preps[0].u);
            }
            img.px[(py * w + px) as usize] = acc;
        }
    }
    img
}

fn pow4(c: [f64; 4], g: [f64; 4]) -> [f64; 4] {
    std::array::from_fn(|i| c[i].max(0.0).powf(g[i]))
}

/// Box-filtered mip levels 0..=5 of an image with power-of-two size (as glGenerateMipmap).
fn mips(img: &ImageF64) -> Vec<ImageF64> {
    let mut levels = vec![img.clone()];
    for _ in 0..5 {
        let prev = levels.last().cloned().unwrap_or_else(|| img.clone());
        let (w, h) = ((prev.w / 2).max(1), (prev.h / 2).max(1));
        let mut next = ImageF64::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let mut s = [0.0; 4];
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (sx, sy) = ((2 * x + dx).min(prev.w - 1), (2 * y + dy).min(prev.h - 1));
                    let p = prev.px[(sy * prev.w + sx) as usize];
                    for i in 0..4 {
                        s[i] += p[i] * 0.25;
                    }
                }
                next.px[(y * w + x) as usize] = s;
            }
        }
        levels.push(next);
    }
    levels
}

/// GL's LINEAR + CLAMP_TO_EDGE lookup of `img` at `uv` (also the noise filter's mirror).
pub(crate) fn bilinear(img: &ImageF64, uv: [f64; 2]) -> [f64; 4] {
    let u = uv[0] * img.w as f64 - 0.5;
    let v = uv[1] * img.h as f64 - 0.5;
    let (x0, y0) = (u.floor(), v.floor());
    let (fx, fy) = (u - x0, v - y0);
    let cx = |x: f64| x.clamp(0.0, (img.w - 1) as f64) as u32;
    let cy = |y: f64| y.clamp(0.0, (img.h - 1) as f64) as u32;
    let at = |x: u32, y: u32| img.px[(y * img.w + x) as usize];
    let mut out = [0.0; 4];
    for (x, wx) in [(cx(x0), 1.0 - fx), (cx(x0 + 1.0), fx)] {
        for (y, wy) in [(cy(y0), 1.0 - fy), (cy(y0 + 1.0), fy)] {
            let p = at(x, y);
            for i in 0..4 {
                out[i] += wx * wy * p[i];
            }
        }
    }
    out
}

fn tone_vecs(t: &ToneMap) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let b = t.brightness.map(ToneMap::effective_brightness);
    (
        [t.gamma[0], t.gamma[1], t.gamma[2], 1.0],
        [b[0], b[1], b[2], 1.0],
        [t.hdr[0], t.hdr[1], t.hdr[2], 0.0],
    )
}

/// `channel_to_output.frag` for one pixel.
fn channel_tone(
    chan: &ImageF64,
    levels: Option<&[ImageF64]>,
    x: u32,
    y: u32,
    t: &ToneMap,
) -> [f64; 4] {
    let (g, b, e) = tone_vecs(t);
    let mut c = pow4(chan.px[(y * chan.w + x) as usize], g);
    if let Some(levels) = levels.filter(|_| e[0] + e[1] + e[2] > 0.0) {
        let uv = [
            (x as f64 + 0.5) / chan.w as f64,
            (y as f64 + 0.5) / chan.h as f64,
        ];
        let r: Vec<[f64; 4]> = (1..=5)
            .map(|k| {
                let a = bilinear(&levels[k], uv);
                let ap = pow4(a.map(|v| v.max(0.001)), g);
                std::array::from_fn(|i| c[i] / ap[i])
            })
            .collect();
        for i in 0..4 {
            c[i] *= b[i];
        }
        let w = [0.43, 0.26, 0.17, 0.10, 0.04];
        let avg: [f64; 4] = std::array::from_fn(|i| (0..5).map(|k| w[k] * r[k][i]).sum());
        for i in 0..4 {
            c[i] = c[i] * (1.0 - e[i]) + e[i] * avg[i];
        }
    } else {
        for i in 0..4 {
            c[i] *= b[i];
        }
    }
    std::array::from_fn(|i| c[i] * (1.0 - e[i]) + e[i] * (1.0 - 1.0 / (c[i] + 1.0)))
}

/// Renders the scene to the base image (RGBA over the background), bottom row first. Its RGB
/// is the finished image: every output (PNG, float, window) shows it as it is.
pub fn render(scene: &Scene, settings: &RendererSettings, w: u32, h: u32) -> ImageF64 {
    render_with_output(scene, settings, w, h).1
}

/// [`render`], with the output buffer (all channels, before the view's adjustment) it
/// composited onto the background: (output, base).
pub fn render_with_output(
    scene: &Scene,
    settings: &RendererSettings,
    w: u32,
    h: u32,
) -> (ImageF64, ImageF64) {
    let mut output = ImageF64::new(w, h);
    // The same units, in the same order, as the GL renderer.
    let units = super::volume_renderer::plan_units_for_reference(scene);
    for (channels, add) in units {
        let first = &scene.channels[channels[0]];
        let aspect = w as f64 / h as f64;
        let chan = if first.settings.noise_reduction {
            // §2.14: the unit at the denoise size, resampled by the Lanczos/bicubic filter.
            let zd = super::denoise::zoom_data(scene, first, h);
            let [sw, sh] = super::denoise::denoise_size(w, h, zd);
            let small = render_unit(scene, &channels, settings, sw, sh, aspect);
            let zoom = super::denoise::filter_zoom(zd, scene.camera.perspective);
            super::denoise::lanczos_bicubic(&small, w, h, zoom)
        } else {
            render_unit(scene, &channels, settings, w, h, aspect)
        };
        let tone = scene.channels[channels[0]].settings.tone;
        let levels = if tone.uses_hdr() {
            Some(mips(&chan))
        } else {
            None
        };
        for y in 0..h {
            for x in 0..w {
                let c = channel_tone(&chan, levels.as_deref(), x, y, &tone);
                let o = &mut output.px[(y * w + x) as usize];
                if add {
                    for i in 0..4 {
                        o[i] += c[i];
                    }
                } else {
                    let keep = 1.0 - c[3];
                    for i in 0..4 {
                        o[i] = c[i] + o[i] * keep;
                    }
                }
            }
        }
    }
    // Output onto the background (`output_to_base.frag`, SRC_ALPHA / ONE_MINUS_SRC_ALPHA).
    let (g, b, e) = tone_vecs(&scene.tone);
    let mut base = ImageF64::new(w, h);
    for (o, out) in output.px.iter().zip(base.px.iter_mut()) {
        let a = o[3].clamp(0.0, 1.0);
        let a2 = (2.0 * a - a * a).clamp(0.0, 1.0);
        let c = pow4(*o, g);
        let c: [f64; 4] = std::array::from_fn(|i| c[i] * b[i]);
        let f: [f64; 4] =
            std::array::from_fn(|i| c[i] * (1.0 - e[i]) + e[i] * (1.0 - 1.0 / (c[i] + 1.0)));
        for i in 0..3 {
            out[i] = f[i] * a2 + scene.background[i] * (1.0 - a2);
        }
        out[3] = a2 * a2 + (1.0 - a2);
    }
    (output, base)
}
