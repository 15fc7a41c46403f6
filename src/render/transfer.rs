//! The uniforms of the volume shader, computed once from a channel's settings, and a plain
//! Rust (f64) mirror of the shader's per-sample colour (`glsl/volume/volume.frag`) for the
//! CPU reference renderer. Keep the two in sync: the reference tests compare them.

use crate::scene::{ChannelSettings, ColorMode, RenderMode};
use crate::volume::SampleType;

/// FluoRender's uniform layout for one channel (`locN`), in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeUniforms {
    /// (shading strength, shine, shadow dir x, y).
    pub loc1: [f64; 4],
    /// (±scalar_scale, gm_scale, lo_thresh, hi_thresh).
    pub loc2: [f64; 4],
    /// (1/gamma3d, lo_offset, hi_offset, soft threshold).
    pub loc3: [f64; 4],
    /// `loc4.w`: 1/rate for DVR, 1 for MIP (opacity correction).
    pub opacity_exponent: f64,
    /// (colormap low, high, high − low, ±1).
    pub loc6: [f64; 4],
    /// Main colour.
    pub loc9: [f64; 3],
    /// Mask colour.
    pub loc16: [f64; 3],
    /// (gm_low, gm_high, gm_max).
    pub loc17: [f64; 3],
    /// (alpha, alpha_power, luminance).
    pub loc18: [f64; 3],
    /// Clip planes (n, d) in unit coordinates: clipped where `dot(p, n) + d < 0`.
    pub clip: [[f64; 4]; 6],
    /// Solid (alpha disabled).
    pub solid: bool,
    /// Colormap id when the main colour mode is colormap.
    pub main_colormap: bool,
    /// Colormap id when the mask colour mode is colormap.
    pub mask_colormap: bool,
    /// Main colour mode is component (label colours).
    pub main_component: bool,
    /// Mask colour mode is component.
    pub mask_component: bool,
    /// Colormap id.
    pub colormap: u32,
    /// Colormap value source.
    pub colormap_proj: u32,
    /// Radial colormap centre and radius (physical).
    pub loc22: [f64; 4],
    /// Linear colormap planes (physical).
    pub planes: [[f64; 4]; 2],
    /// (time point, time points).
    pub time: [f64; 2],
    /// The volume's physical extent (unit → physical), set by the renderer from the source.
    pub extent: [f64; 3],
}

impl VolumeUniforms {
    /// Uniforms for `s` on data whose `scalar_scale` is given, drawn at effective sample `rate`.
    pub fn new(s: &ChannelSettings, scalar_scale: f64, rate: f64) -> Self {
        let sc = if s.invert {
            -scalar_scale
        } else {
            scalar_scale
        };
        let [x0, x1, y0, y1, z0, z1] = s.clip;
        Self {
            // Settings `shadow/dir_x, dir_y` = ±0.7071 (written as FluoRender stores them).
            loc1: [
                s.shading_params[0],
                s.shading_params[1],
                std::f64::consts::FRAC_1_SQRT_2,
                -std::f64::consts::FRAC_1_SQRT_2,
            ],
            loc2: [sc, scalar_scale, s.lo_thresh, s.hi_thresh],
            loc3: [1.0 / s.gamma3d, s.offsets[0], s.offsets[1], s.soft_thresh],
            opacity_exponent: match s.render_mode {
                RenderMode::Dvr => 1.0 / rate.max(1e-6),
                RenderMode::Mip => 1.0,
            },
            loc6: [
                s.colormap_range[0],
                s.colormap_range[1],
                s.colormap_range[1] - s.colormap_range[0],
                s.colormap_inv,
            ],
            loc9: s.color,
            loc16: s.effective_mask_color(),
            loc17: s.boundary,
            loc18: [s.alpha, s.alpha_power, s.luminance],
            clip: [
                [1.0, 0.0, 0.0, -x0],
                [-1.0, 0.0, 0.0, x1],
                [0.0, 1.0, 0.0, -y0],
                [0.0, -1.0, 0.0, y1],
                [0.0, 0.0, 1.0, -z0],
                [0.0, 0.0, -1.0, z1],
            ],
            solid: !s.alpha_enabled,
            main_colormap: s.main_mode == ColorMode::Colormap,
            mask_colormap: s.mask_mode == ColorMode::Colormap,
            main_component: s.main_mode == ColorMode::Component,
            mask_component: s.mask_mode == ColorMode::Component,
            colormap: s.colormap.min(8),
            colormap_proj: s.colormap_proj,
            loc22: s.colormap_radial,
            planes: s.colormap_planes,
            time: s.time_position,
            extent: [1.0; 3],
        }
    }

    /// With the volume's physical extent (dims × spacing) for the radial and linear colormaps.
    pub fn with_extent(mut self, dims: [u32; 3], spacing: [f64; 3]) -> Self {
        self.extent = std::array::from_fn(|a| dims[a] as f64 * spacing[a]);
        self
    }

    /// Whether any clip plane cuts into the volume.
    pub fn clips(&self) -> bool {
        self.clip
            .iter()
            .any(|p| p[3] != 0.0 && p[3] != 1.0 && p[3] != -0.0)
            || self.clip[0][3] != 0.0
            || self.clip[1][3] != 1.0
            || self.clip[2][3] != 0.0
            || self.clip[3][3] != 1.0
            || self.clip[4][3] != 0.0
            || self.clip[5][3] != 1.0
    }
}

/// `scalar_scale` of a sample type with `max_value` (see [`crate::volume::Volume::scalar_scale`]).
pub fn scalar_scale(sample: SampleType, max_value: f64) -> f64 {
    match sample {
        SampleType::U8 => 1.0,
        SampleType::U16 => 65535.0 / max_value.max(1.0),
        SampleType::F32 => 1.0 / if max_value > 0.0 { max_value } else { 1.0 },
    }
}

/// §2.5: (tf, alpha) of raw texture value `x` with gradient magnitude `g`.
pub fn transfer(x: f64, g: f64, u: &VolumeUniforms) -> (f64, f64) {
    let tf = transfer_tf(x, g, u);
    (tf, if tf == 0.0 { 0.0 } else { tf.powf(u.loc18[1]) })
}

/// The `tf` of §2.5 alone (the brush uses it without the alpha power).
#[inline]
pub fn transfer_tf(x: f64, g: f64, u: &VolumeUniforms) -> f64 {
    let s = u.loc2[0];
    let x = if s < 0.0 { 1.0 + x * s } else { x * s };
    let (lo, hi, sw) = (u.loc2[2], u.loc2[3], u.loc3[3]);
    if x >= lo - sw && (hi >= 1.0 || x <= hi + sw) {
        let mut x = x;
        x *= if x < lo {
            (sw - lo + x) / sw
        } else if hi < 1.0 && x > hi {
            (sw - x + hi) / sw
        } else {
            1.0
        };
        let [gl, gh, gm] = u.loc17;
        let gmf = 5.0 * (g - gl) * (gm - gh) / gm / (gh - gl);
        x *= if g < gl { g / gl } else { 1.0 + gmf * gmf };
        let gi = u.loc3[0];
        let lo_clamp = if gi < 1.0 { -(gi - 1.0) * 0.00001 } else { 0.0 };
        ((x - u.loc3[1]) / (u.loc3[2] - u.loc3[1]))
            .clamp(lo_clamp, 1.0)
            .powf(gi)
    } else {
        0.0
    }
}

/// FluoRender's `VOL_COMMON_TRANSFER_FUNCTION_CALC` (the colormap colour mode's second `tf`):
/// from the value the transfer function left in `v.x` — inside the thresholds `tf` itself
/// ([`transfer_tf`]'s result, passed in), outside them the scaled value only, so a voxel the
/// thresholds dropped still gets a tf (2.34's colormapped MIP encodes it, §2.10).
pub fn transfer_tf_recomputed(x: f64, tf: f64, u: &VolumeUniforms) -> f64 {
    let s = u.loc2[0];
    let x = if s < 0.0 { 1.0 + x * s } else { x * s };
    let (lo, hi, sw) = (u.loc2[2], u.loc2[3], u.loc3[3]);
    if x >= lo - sw && (hi >= 1.0 || x <= hi + sw) {
        return tf;
    }
    let gi = u.loc3[0];
    let lo_clamp = if gi < 1.0 { -(gi - 1.0) * 0.00001 } else { 0.0 };
    ((x - u.loc3[1]) / (u.loc3[2] - u.loc3[1]))
        .clamp(lo_clamp, 1.0)
        .powf(gi)
}

/// §2.6: colormap `id` at `cm` with direction `w`.
pub fn colormap(id: u32, cm: f64, w: f64, main: [f64; 3], alt: [f64; 3]) -> [f64; 3] {
    let mix = |a: [f64; 3], b: [f64; 3], t: f64| -> [f64; 3] {
        std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
    };
    let pos = w > 0.0;
    let c = match id {
        0 => [
            (4.0 * cm - 2.0) * w,
            if cm < 0.5 { 4.0 * cm } else { 4.0 - 4.0 * cm },
            (2.0 - 4.0 * cm) * w,
        ],
        1 => mix(
            if pos { alt } else { main },
            if pos { main } else { alt },
            cm,
        ),
        2 => [
            2.0 * w * cm + if pos { 0.0 } else { 2.0 },
            w * (4.0 * cm - 2.0),
            4.0 * w * cm + if pos { -3.0 } else { 1.0 },
        ],
        3 => [
            if pos { cm } else { 1.0 - cm },
            if pos { 1.0 - cm } else { cm },
            1.0,
        ],
        4 => {
            let x = if pos { cm } else { 1.0 - cm };
            if x < 0.5 {
                [0.9 * x + 0.25, 0.8 * x + 0.3, 0.75 - 0.1 * x]
            } else {
                [0.7, 1.4 - 1.4 * x, 1.25 - 1.1 * x]
            }
        }
        5 => [(if pos { 0.0 } else { 1.0 }) + w * cm; 3],
        6 => mix(
            if pos { [1.0; 3] } else { main },
            if pos { main } else { [1.0; 3] },
            cm,
        ),
        7 => {
            let dim = main.map(|v| 0.1 * v);
            mix(
                if pos { main } else { dim },
                if pos { dim } else { main },
                cm,
            )
        }
        _ => mix(
            if pos { [0.0; 3] } else { main },
            if pos { main } else { [0.0; 3] },
            cm,
        ),
    };
    c.map(|v| v.clamp(0.0, 1.0))
}

/// The 4-D value `v4d` of the intensity-delta (10) and speed (11) projections from the raw
/// texture values `v` (time t) and `v_prev` (t − 1) and the gradient `grad` (central
/// difference / spacing, as [`SampleContext::grad`]); 0 for every other projection.
/// FluoRender `VOL_DATA_4D_INTENSITY_DELTA`: `v − v_prev`; `VOL_DATA_4D_SPEED`: the normal-flow
/// magnitude `|∇s·∇t| / (|∇s|² + 1e-4)` with `∇s = grad·spacing` (texels) and `∇t = v − v_prev`.
pub fn v4d(proj: u32, v: f64, v_prev: f64, grad: [f64; 3], spacing: [f64; 3]) -> f64 {
    match proj {
        10 => v - v_prev,
        11 => {
            let gt = v - v_prev;
            let gs: [f64; 3] = std::array::from_fn(|a| grad[a] * spacing[a]);
            let denom = dot(gs, gs) + 1e-4;
            dot(gs, gs).sqrt() * gt.abs() / denom
        }
        _ => 0.0,
    }
}

/// §2.6's colormap value in [0, 1], every projection (`grad` and `light` for the normal
/// projection 9, `v4d` (see [`v4d`]) for the intensity-delta 10 and speed 11 projections).
pub fn colormap_value_with(
    tf: f64,
    g: f64,
    grad: [f64; 3],
    light: [f64; 3],
    unit_pos: [f64; 3],
    v4d: f64,
    u: &VolumeUniforms,
) -> f64 {
    colormap_value_raw(tf, g, grad, light, unit_pos, v4d, u).clamp(0.0, 1.0)
}

/// [`colormap_value_with`] before the clamp to [0, 1]: FluoRender's `cm_value`, which the
/// colormapped MIP encodes as it is (projections 5, 6, 7 and 9 are in [0, 1] already).
pub fn colormap_value_raw(
    tf: f64,
    g: f64,
    grad: [f64; 3],
    light: [f64; 3],
    unit_pos: [f64; 3],
    v4d: f64,
    u: &VolumeUniforms,
) -> f64 {
    let pp: [f64; 3] = std::array::from_fn(|a| unit_pos[a] * u.extent[a]);
    match u.colormap_proj {
        10 => {
            // VOL_TRANSFER_FUNCTION_COLORMAP9: signed power, then (x + 1) / 2.
            let e = (u.loc6[2] / 10.0).max(0.01);
            let d = v4d.signum() * v4d.abs().powf(e);
            return ((d + 1.0) / 2.0 - u.loc6[0]) / u.loc6[2];
        }
        11 => {
            // VOL_TRANSFER_FUNCTION_COLORMAP10.
            let e = u.loc6[2].max(0.01);
            return (v4d.powf(e) - u.loc6[0]) / u.loc6[2];
        }
        5 => return (u.time[0] / u.time[1].max(1.0)).clamp(0.0, 1.0),
        6 => {
            let d = ((pp[0] - u.loc22[0]).powi(2)
                + (pp[1] - u.loc22[1]).powi(2)
                + (pp[2] - u.loc22[2]).powi(2))
            .sqrt();
            return (1.0 - d / u.loc22[3]).clamp(0.0, 1.0);
        }
        7 => {
            let [a, b] = u.planes;
            let d0 = pp[0] * a[0] + pp[1] * a[1] + pp[2] * a[2] + a[3];
            let d1 = pp[0] * b[0] + pp[1] * b[1] + pp[2] * b[2] + b[3];
            return (d0 / (d0 - d1)).clamp(0.0, 1.0);
        }
        9 => {
            let n = normalize(grad);
            return (0.5 * (dot(n, light) + 1.0)).clamp(0.0, 1.0);
        }
        _ => {}
    }
    let val = match u.colormap_proj {
        2 => unit_pos[2],
        3 => unit_pos[1],
        4 => unit_pos[0],
        8 => g,
        _ => tf,
    };
    (val - u.loc6[0]) / u.loc6[2]
}

/// §2.11: the colour of component `label` with id `shuffle`.
pub fn label_color(label: u32, shuffle: u32) -> [f64; 3] {
    if label == 0 {
        return [0.2, 0.4, 0.4];
    }
    let cv = (label % 253) as u8;
    let cv = cv.rotate_left(shuffle % 8);
    let hue = cv as f64 / 45.0;
    let p3 = hue.fract();
    let p2 = 1.0 - p3;
    match hue.floor() as u32 {
        0 => [1.0, p3, 0.0],
        1 => [p2, 1.0, 0.0],
        2 => [0.0, 1.0, p3],
        3 => [0.0, p2, 1.0],
        4 => [p3, 0.0, 1.0],
        _ => [1.0, 0.0, p2],
    }
}

/// Whether the colormapped MIP (§2.10) is drawn for these settings: MIP with the main or the
/// mask colour mode colormap.
pub fn mip_colormap(mip: bool, u: &VolumeUniforms) -> bool {
    mip && (u.main_colormap || u.mask_colormap)
}

/// §2.10: a colormapped MIP sample (unmasked or `masked`), encoded for MAX blending.
pub fn mip_encode(
    x: f64,
    g: f64,
    masked: bool,
    unit_pos: [f64; 3],
    u: &VolumeUniforms,
) -> [f64; 4] {
    mip_encode_with(x, g, masked, unit_pos, u, &SampleContext::default())
}

/// [`mip_encode`] with the gradient, light and 4-D value of `ctx`. As FluoRender 2.34's shader:
/// the colour stage runs first and leaves its factor in `tf_val`, which the encode writes.
/// Unmasked samples use the colormap (single colour is turned into colormap on this path,
/// component colours are not); masked ones only when the mask mode is colormap, else cm = 0.
/// The colormap mode recomputes tf ([`transfer_tf_recomputed`]) and takes cm from it,
/// unclamped; then where alpha > 0, `t = luminance·pa·(alpha_power > 1.1 ? 1 : t)` (solid:
/// `luminance·t`). Written: `(256.3·t + cm, 1053.1·t + cm, t, t)` (solid: alpha 1).
pub fn mip_encode_with(
    x: f64,
    g: f64,
    masked: bool,
    unit_pos: [f64; 3],
    u: &VolumeUniforms,
    ctx: &SampleContext,
) -> [f64; 4] {
    let (tf, alpha) = transfer(x, g, u);
    let cmap_here = if masked {
        u.mask_colormap
    } else {
        !u.main_component
    };
    let (mut t, mut cm) = (tf, 0.0);
    if cmap_here {
        t = transfer_tf_recomputed(x, tf, u);
        cm = colormap_value_raw(t, g, ctx.grad, ctx.light, unit_pos, ctx.v4d, u);
    }
    if u.solid {
        if alpha > 0.0 {
            t *= u.loc18[2];
        }
        return [256.3 * t + cm, 1053.1 * t + cm, t, 1.0];
    }
    if alpha > 0.0 {
        let pa = 1.0 - (1.0 - alpha).powf(u.opacity_exponent);
        t = u.loc18[2] * pa * if u.loc18[1] > 1.1 { 1.0 } else { t };
    }
    [256.3 * t + cm, 1053.1 * t + cm, t, t]
}

/// §2.10: the decode pass of a colormapped MIP channel buffer pixel: cm from r, g and b, the
/// colormap range applied a second time (as 2.34), the colormap, `(a < 0.5 ? 2a : 1)`.
pub fn mip_decode(c: [f64; 4], u: &VolumeUniforms) -> [f64; 4] {
    let cm = 0.7 * (c[0] - 256.3 * c[2]) + 0.3 * (c[1] - 1053.1 * c[2]);
    let cm = ((cm - u.loc6[0]) / u.loc6[2]).clamp(0.0, 1.0);
    let rb = colormap(u.colormap, cm, u.loc6[3], u.loc9, u.loc16);
    let ap = u.loc18[0].powf(u.loc18[1]);
    let a = c[3];
    let k = u.loc18[2] * ap * if a < 0.5 { 2.0 * a } else { 1.0 };
    [rb[0] * k, rb[1] * k, rb[2] * k, a * ap]
}

/// What the shader's optional stages need beyond the sample value.
#[derive(Clone, Copy, Debug, Default)]
pub struct SampleContext {
    /// Gradient (texture-space central difference / spacing), when computed.
    pub grad: [f64; 3],
    /// Shading: (light = view direction in object space, strength, shine), when on.
    pub shading: Option<([f64; 3], f64, f64)>,
    /// The ≤ 2.24 model's material (ambient, diffuse, specular, shininess), when it applies.
    pub legacy: Option<[f64; 4]>,
    /// The sample's component label and whether the colour mode in effect is `Component`.
    pub label: Option<u32>,
    /// Light (view) direction in object space, for the normal colormap projection.
    pub light: [f64; 3],
    /// Fog: (intensity, start, end, |eye z| of the sample), when on; fades to black.
    pub fog: Option<(f64, f64, f64, f64)>,
    /// The intensity delta or speed of projections 10 and 11 (see [`v4d`]).
    pub v4d: f64,
}

/// The gradient magnitude term of §2.7 from a gradient: `0.5·(s<0 ? 1+|g|s : |g|s)`.
pub fn gradient_magnitude(grad: [f64; 3], u: &VolumeUniforms) -> f64 {
    let g = (grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2]).sqrt();
    let s = u.loc2[0];
    0.5 * if s < 0.0 { 1.0 + g * s } else { g * s }
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if l > 0.0 {
        v.map(|c| c / l)
    } else {
        [0.0; 3]
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// FluoRender 2.34's shading factor (§2.7, `VOL_BODY_SHADING`) for gradient `grad`, gradient
/// magnitude term `g`, light (view) direction `eye`, shadow direction `sd`.
pub fn shading_factor(
    grad: [f64; 3],
    g: f64,
    eye: [f64; 3],
    sd: [f64; 2],
    strength: f64,
    shine: f64,
) -> f64 {
    let n = normalize(grad);
    let side = normalize(cross(eye, [0.0, 1.0, 0.0]));
    let up2 = normalize(cross(side, eye));
    let comb = |k: f64, sign: f64| -> [f64; 3] {
        std::array::from_fn(|i| {
            eye[i] + sign * side[i] * sd[0] + sign * up2[i] * sd[1] + k * eye[i]
        })
    };
    let l_dir = normalize(comb(0.2, 1.0));
    let lam = dot(n, l_dir).max(0.0);
    let shade = 0.5 * (1.0 - smoothstep(0.0, 0.5, lam)) + 0.7 * smoothstep(0.3, 1.0, lam) + 0.3;
    let diffuse = shade + smoothstep(0.0, 0.1, g);
    let l_high = normalize(comb(5.0, -1.0));
    let h = normalize(std::array::from_fn(|i| l_high[i] + eye[i]));
    let key = 6.0 * smoothstep(0.9, 1.0, dot(h, n).abs()).powf(10.0 + (100.0 - 10.0) * shine);
    let l_diff = normalize(comb(3.0, 1.0));
    let h2 = normalize(std::array::from_fn(|i| l_diff[i] + eye[i]));
    let dh = 3.0 * dot(h2, n).abs().powf(1.0 + (10.0 - 1.0) * shine);
    1.0 + ((diffuse + key + dh) * 0.5 - 1.0) * strength
}

/// The ≤ 2.24 shading factor for material (ambient, diffuse, specular, shininess).
pub fn legacy_shading_factor(grad: [f64; 3], light: [f64; 3], m: [f64; 4]) -> f64 {
    let n = normalize(grad);
    let (ka, kd, ks, ns) = (2.0 - m[0], m[1], m[2], m[3]);
    let lambert = dot(light, n).abs();
    let nw = lambert * kd + ka;
    let nz = ks * lambert.powf(ns);
    let shd = if ka < 1.0 {
        ka * (nw + nz) + 1.0 - ka
    } else {
        (ka - 1.0) * lambert + (2.0 - ka) * (nw + nz)
    };
    if kd > 0.0 {
        shd
    } else {
        1.0
    }
}

/// The premultiplied colour one slice fragment contributes before blending (the shader's
/// `frag_color`), without shading and fog. `unit_pos` is the sample's unit volume position.
pub fn fragment(x: f64, g: f64, masked: bool, unit_pos: [f64; 3], u: &VolumeUniforms) -> [f64; 4] {
    fragment_with(x, g, masked, unit_pos, u, &SampleContext::default())
}

/// [`fragment`] with the optional shading and fog stages of `ctx`.
pub fn fragment_with(
    x: f64,
    g: f64,
    masked: bool,
    unit_pos: [f64; 3],
    u: &VolumeUniforms,
    ctx: &SampleContext,
) -> [f64; 4] {
    let (tf, alpha) = transfer(x, g, u);
    let mut color = if masked { u.loc16 } else { u.loc9 };
    let use_cmap = (u.main_colormap && !masked) || (u.mask_colormap && masked);
    if use_cmap {
        let cm = colormap_value_with(tf, g, ctx.grad, ctx.light, unit_pos, ctx.v4d, u);
        color = colormap(u.colormap, cm, u.loc6[3], u.loc9, u.loc16);
    }
    let use_label = (u.main_component && !masked) || (u.mask_component && masked);
    if let (true, Some(l)) = (use_label, ctx.label) {
        color = label_color(l, 0);
    }
    let (mut c, tfp) = if u.solid {
        let tfp = u.loc18[2] * tf;
        (
            if alpha > 0.0 {
                [color[0] * tfp, color[1] * tfp, color[2] * tfp, 1.0]
            } else {
                [0.0, 0.0, 0.0, 1.0]
            },
            tfp,
        )
    } else {
        let pa = 1.0 - (1.0 - alpha).powf(u.opacity_exponent);
        let tfp = u.loc18[2] * pa * if u.loc18[1] > 1.1 { 1.0 } else { tf };
        ([color[0] * tfp, color[1] * tfp, color[2] * tfp, pa], tfp)
    };
    if let (Some((eye, _, _)), Some(m)) = (ctx.shading, ctx.legacy) {
        let f = legacy_shading_factor(ctx.grad, eye, m);
        for v in c.iter_mut().take(3) {
            *v *= f;
        }
    } else if let Some((eye, strength, shine)) = ctx.shading {
        let f = shading_factor(ctx.grad, g, eye, [u.loc1[2], u.loc1[3]], strength, shine);
        for v in c.iter_mut().take(3) {
            *v *= f;
        }
    }
    if let Some((intensity, start, end, z)) = ctx.fog {
        let f = ((start - z) / (start - end)).clamp(0.0, 1.0);
        // Fog colour black: mix(c, 0·tf', f·I).
        for v in c.iter_mut().take(3) {
            *v *= 1.0 - f * intensity;
        }
        let _ = tfp;
    }
    if u.solid {
        return c;
    }
    let a = u.loc18[0];
    c.map(|v| v * a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn u(s: &ChannelSettings) -> VolumeUniforms {
        VolumeUniforms::new(s, 1.0, 2.0)
    }

    #[test]
    fn defaults_give_gamma_curve() {
        let s = ChannelSettings::default();
        let (tf, a) = transfer(0.5, 0.0, &u(&s));
        assert!((tf - 0.5f64.powf(1.0 / 0.7)).abs() < 1e-12);
        assert_eq!(a, tf, "alpha power 1");
    }

    #[test]
    fn thresholds_and_soft_ramp() {
        let s = ChannelSettings {
            lo_thresh: 0.4,
            hi_thresh: 0.6,
            ..Default::default()
        };
        assert_eq!(transfer(0.3, 0.0, &u(&s)).0, 0.0);
        assert_eq!(transfer(0.7, 0.0, &u(&s)).0, 0.0);
        assert!(transfer(0.5, 0.0, &u(&s)).0 > 0.0);
        let soft = ChannelSettings {
            soft_thresh: 0.1,
            ..s
        };
        // Below lo by half the soft width: scaled by (sw − lo + x)/sw = 0.5.
        let (tf, _) = transfer(0.35, 0.0, &u(&soft));
        let want = (0.35f64 * 0.5).powf(1.0 / 0.7);
        assert!((tf - want).abs() < 1e-12, "{tf} vs {want}");
    }

    #[test]
    fn inversion_and_16bit_scale() {
        let s = ChannelSettings {
            invert: true,
            ..Default::default()
        };
        // 12-bit data: scalar scale 65535/4095; raw 0.0 → inverted 1.0.
        let uu = VolumeUniforms::new(&s, 65535.0 / 4095.0, 2.0);
        assert_eq!(transfer(0.0, 0.0, &uu).0, 1.0);
    }

    #[test]
    fn opacity_correction_and_premultiplication() {
        let s = ChannelSettings::default();
        let uu = u(&s);
        let f = fragment(1.0, 0.0, false, [0.5; 3], &uu);
        // alpha 1 → pa 1; colour × luminance × pa × tf × channel alpha.
        assert!((f[3] - 0.705882).abs() < 1e-12);
        assert!((f[0] - 0.705882).abs() < 1e-12);
        let f2 = fragment(0.5, 0.0, false, [0.5; 3], &uu);
        let (tf, _) = transfer(0.5, 0.0, &uu);
        let pa = 1.0 - (1.0 - tf).powf(0.5);
        assert!((f2[3] - pa * 0.705882).abs() < 1e-12);
    }

    #[test]
    fn delta_and_speed_values() {
        // Δ = 0.2 with range 1: 0.2^0.1 → (0.851 + 1) / 2; a negative Δ mirrors it.
        let mut s = ChannelSettings {
            colormap_proj: 10,
            ..ChannelSettings::default()
        };
        let uv = u(&s);
        let d = v4d(10, 0.6, 0.4, [0.0; 3], [1.0; 3]);
        assert!((d - 0.2).abs() < 1e-12);
        let cm = colormap_value_with(0.0, 0.0, [0.0; 3], [0.0; 3], [0.5; 3], d, &uv);
        assert!((cm - (0.2f64.powf(0.1) + 1.0) / 2.0).abs() < 1e-12, "{cm}");
        let cm_neg = colormap_value_with(0.0, 0.0, [0.0; 3], [0.0; 3], [0.5; 3], -d, &uv);
        assert!((cm + cm_neg - 1.0).abs() < 1e-12);
        // No change: the middle of the map.
        let cm0 = colormap_value_with(0.0, 0.0, [0.0; 3], [0.0; 3], [0.5; 3], 0.0, &uv);
        assert!((cm0 - 0.5).abs() < 1e-12);
        // Speed: |∇s| = 0.1 texel, ∇t = 0.05 → 0.1·0.05 / (0.01 + 1e-4); spacing 2 halves ∇s
        // back to texels.
        let sp = v4d(11, 0.55, 0.5, [0.05, 0.0, 0.0], [2.0, 1.0, 1.0]);
        assert!((sp - 0.1 * 0.05 / (0.01 + 1e-4)).abs() < 1e-12, "{sp}");
        s.colormap_proj = 11;
        s.colormap_range = [0.0, 0.5];
        let us = u(&s);
        let cm = colormap_value_with(0.0, 0.0, [0.0; 3], [0.0; 3], [0.5; 3], 0.25, &us);
        assert!((cm - 0.25f64.powf(0.5) / 0.5).abs() < 1e-12, "{cm}");
        assert_eq!(v4d(4, 0.6, 0.4, [1.0; 3], [1.0; 3]), 0.0);
    }

    fn mip_settings() -> ChannelSettings {
        ChannelSettings {
            render_mode: RenderMode::Mip,
            main_mode: ColorMode::Colormap,
            ..ChannelSettings::default()
        }
    }

    fn uniforms_mip(s: &ChannelSettings) -> VolumeUniforms {
        VolumeUniforms::new(s, 1.0, 1.0)
    }

    #[test]
    fn mip_encode_writes_what_the_colour_stage_leaves() {
        let s = mip_settings();
        let u = uniforms_mip(&s);
        let tf = 0.5f64.powf(1.0 / 0.7);
        // Alpha 1·alpha_power 1: pa = alpha = tf, t = luminance·tf·tf; cm from tf.
        let e = mip_encode(0.5, 0.0, false, [0.5; 3], &u);
        let t = tf * tf;
        assert_eq!(e, [256.3 * t + tf, 1053.1 * t + tf, t, t]);
        // Transparent (alpha_power 2 > 1.1): t = luminance·pa with pa = tf².
        let tr = ChannelSettings {
            alpha_power: 2.0,
            luminance: 0.5,
            ..mip_settings()
        };
        let e = mip_encode(0.5, 0.0, false, [0.5; 3], &uniforms_mip(&tr));
        assert_eq!(e[2], 0.5 * (1.0 - (1.0 - tf * tf)));
        // Solid: t = luminance·tf, alpha 1.
        let so = ChannelSettings {
            alpha_enabled: false,
            luminance: 0.5,
            ..mip_settings()
        };
        let e = mip_encode(0.5, 0.0, false, [0.5; 3], &uniforms_mip(&so));
        assert_eq!((e[2], e[3]), (0.5 * tf, 1.0));
    }

    #[test]
    fn mip_encode_keeps_voxels_outside_the_thresholds() {
        let s = ChannelSettings {
            lo_thresh: 0.6,
            ..mip_settings()
        };
        let u = uniforms_mip(&s);
        assert_eq!(
            transfer(0.5, 0.0, &u),
            (0.0, 0.0),
            "dropped by the thresholds"
        );
        // The colormap mode recomputes tf from the scaled value; alpha 0 leaves it as it is.
        let tf = 0.5f64.powf(1.0 / 0.7);
        assert_eq!(transfer_tf_recomputed(0.5, 0.0, &u), tf);
        assert_eq!(
            mip_encode(0.5, 0.0, false, [0.5; 3], &u),
            [256.3 * tf + tf, 1053.1 * tf + tf, tf, tf]
        );
        // Inside the thresholds the recomputed tf is the tf (soft ramp included).
        let soft = ChannelSettings {
            lo_thresh: 0.4,
            soft_thresh: 0.2,
            ..mip_settings()
        };
        let us = uniforms_mip(&soft);
        let (t, _) = transfer(0.3, 0.0, &us);
        assert!(t > 0.0);
        assert_eq!(transfer_tf_recomputed(0.3, t, &us), t);
    }

    #[test]
    fn mip_colormap_by_main_or_mask_mode() {
        let tf = 0.5f64.powf(1.0 / 0.7);
        let t = tf * tf;
        let cm_of = |s: &ChannelSettings, masked: bool| {
            let e = mip_encode(0.5, 0.0, masked, [0.5; 3], &uniforms_mip(s));
            e[0] - 256.3 * e[2]
        };
        let both = mip_settings();
        assert!(mip_colormap(true, &uniforms_mip(&both)));
        assert!(!mip_colormap(false, &uniforms_mip(&both)));
        // Main colormap, mask single colour: masked voxels encode cm = 0 (t as usual).
        assert!((cm_of(&both, false) - tf).abs() < 1e-12);
        assert_eq!(cm_of(&both, true), 0.0);
        let e = mip_encode(0.5, 0.0, true, [0.5; 3], &uniforms_mip(&both));
        assert_eq!(e[2], t);
        // Main single colour, mask colormap: the path is taken; single colour is colormap here.
        let mask_only = ChannelSettings {
            main_mode: ColorMode::SingleColor,
            mask_mode: ColorMode::Colormap,
            ..mip_settings()
        };
        assert!(mip_colormap(true, &uniforms_mip(&mask_only)));
        assert!((cm_of(&mask_only, false) - tf).abs() < 1e-12);
        assert!((cm_of(&mask_only, true) - tf).abs() < 1e-12);
        // Component colours are not a colormap: cm = 0.
        let comp = ChannelSettings {
            main_mode: ColorMode::Component,
            mask_mode: ColorMode::Colormap,
            ..mip_settings()
        };
        assert_eq!(cm_of(&comp, false), 0.0);
        let neither = ChannelSettings {
            main_mode: ColorMode::SingleColor,
            ..mip_settings()
        };
        assert!(!mip_colormap(true, &uniforms_mip(&neither)));
    }

    #[test]
    fn mip_decode_applies_the_colormap_range_again() {
        let s = ChannelSettings {
            colormap_range: [0.2, 0.8],
            colormap: 5, // monochrome: the colour is cm itself
            ..mip_settings()
        };
        let u = uniforms_mip(&s);
        let x = 0.7f64;
        let tf = x.powf(1.0 / 0.7);
        let e = mip_encode(x, 0.0, false, [0.5; 3], &u);
        // The encode's cm is unclamped, (tf − 0.2)/0.6; the decode maps it once more.
        assert!((e[0] - 256.3 * e[2] - (tf - 0.2) / 0.6).abs() < 1e-9);
        let d = mip_decode(e, &u);
        let cm = (((tf - 0.2) / 0.6 - 0.2) / 0.6).clamp(0.0, 1.0);
        let k = 0.705882 * if e[3] < 0.5 { 2.0 * e[3] } else { 1.0 };
        assert!((d[0] - cm * k).abs() < 1e-9, "{} vs {}", d[0], cm * k);
        assert!((d[3] - e[3] * 0.705882).abs() < 1e-12);
    }

    #[test]
    fn colormaps_span_their_ends() {
        let red = [1.0, 0.0, 0.0];
        assert_eq!(colormap(0, 0.0, 1.0, red, red), [0.0, 0.0, 1.0]);
        assert_eq!(colormap(0, 1.0, 1.0, red, red), [1.0, 0.0, 0.0]);
        assert_eq!(
            colormap(8, 1.0, 1.0, red, red),
            red,
            "increased transparency ends at the colour"
        );
        assert_eq!(colormap(8, 0.0, 1.0, red, red), [0.0; 3]);
        assert_eq!(
            colormap(6, 0.0, 1.0, red, red),
            [1.0; 3],
            "high-key starts white"
        );
        assert_eq!(
            colormap(5, 0.25, -1.0, red, red),
            [0.75; 3],
            "monochrome inverted"
        );
    }
}
