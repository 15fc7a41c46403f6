//! Noise reduction (FluoRender `noise_red`, reference §2.14): a channel with it on draws its
//! slices into a blend buffer at the *denoise size*, the view × `clamp(1/zoom_data, 0.5, 3.5)`,
//! and that buffer is resampled to the full view by `IMG_SHDR_FILTER_LANCZOS_BICUBIC`
//! (`glsl/compose/lanczos_bicubic.frag`): a Lanczos (a = 5) sum and an 8-sample jittered
//! Catmull-Rom bicubic, mixed by `smoothstep(0.6, 1.6, zoom)`, where the filter's zoom is
//! `zoom_data` clamped to 0.2..35 (orthographic) or 1..10 (perspective).
//!
//! `zoom_data` is FluoRender's `zoom / zoom_1:1`: screen pixels per voxel (x axis, display
//! scaling included) — the same measure the brush's grow-from-point radius uses.
//!
//! [`lanczos_bicubic`] is the filter in plain Rust (f64) for the CPU reference and the tests;
//! [`NoiseFilter`] runs the shader.

use super::reference::{bilinear, ImageF64};
use crate::assets::Assets;
use crate::gpu::{Framebuffer, GpuContext, GpuError, Program, Texture2d, VertexArray};
use crate::scene::{Scene, SceneChannel};

/// Screen pixels per voxel of channel `ch` in a view `h` pixels high (FluoRender `zoom_data`).
pub fn zoom_data(scene: &Scene, ch: &SceneChannel, h: u32) -> f64 {
    let cam = &scene.camera;
    let px_per_world = h.max(1) as f64 * cam.scale / (2.0 * cam.radius);
    px_per_world * ch.display_spacing()[0]
}

/// A blend buffer's scale, `clamp(1/zoom_data, lo, hi)` (1 for a degenerate zoom).
fn blend_scale(zoom_data: f64, lo: f64, hi: f64) -> f64 {
    if zoom_data.is_finite() && zoom_data > 0.0 {
        (1.0 / zoom_data).clamp(lo, hi)
    } else {
        1.0
    }
}

/// A `w`×`h` view scaled by `sf` (`VolumeRenderer::resize`: rounded, at least 1).
fn scaled_size(w: u32, h: u32, sf: f64) -> [u32; 2] {
    [
        ((w as f64 * sf).round() as u32).max(1),
        ((h as f64 * sf).round() as u32).max(1),
    ]
}

/// The blend buffer's scale for noise reduction, `clamp(1/zoom_data, 0.5, 3.5)`.
pub fn denoise_scale(zoom_data: f64) -> f64 {
    blend_scale(zoom_data, 0.5, 3.5)
}

/// The noise-reduction blend buffer size for a `w`×`h` view.
pub fn denoise_size(w: u32, h: u32, zoom_data: f64) -> [u32; 2] {
    scaled_size(w, h, denoise_scale(zoom_data))
}

/// The interactive blend buffer's scale, `clamp(1/zoom_data, 0.1, 1)` (FluoRender
/// `VolumeRenderer::resize`, `gstRBBlendInteractive`).
pub fn interactive_scale(zoom_data: f64) -> f64 {
    blend_scale(zoom_data, 0.1, 1.0)
}

/// The interactive blend buffer size for a `w`×`h` view.
pub fn interactive_size(w: u32, h: u32, zoom_data: f64) -> [u32; 2] {
    scaled_size(w, h, interactive_scale(zoom_data))
}

/// The filter's zoom (`zoom_data_clamp` of `draw_volume`).
pub fn filter_zoom(zoom_data: f64, perspective: bool) -> f64 {
    if perspective {
        zoom_data.clamp(1.0, 10.0)
    } else {
        zoom_data.clamp(0.2, 35.0)
    }
}

fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-5 {
        return 1.0;
    }
    let px = x * std::f64::consts::PI;
    px.sin() / px
}

fn lanczos(x: f64) -> f64 {
    if x.abs() >= 5.0 {
        0.0
    } else {
        sinc(x) * sinc(x / 5.0)
    }
}

fn catmull_rom(x: f64) -> f64 {
    let x = x.abs();
    if x <= 1.0 {
        (1.5 * x - 2.5) * x * x + 1.0
    } else if x < 2.0 {
        ((-0.5 * x + 2.5) * x - 4.0) * x + 2.0
    } else {
        0.0
    }
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

const JITTER: [[f64; 2]; 8] = [
    [0.125, 0.375],
    [-0.375, 0.125],
    [0.375, -0.125],
    [-0.125, -0.375],
    [0.25, 0.25],
    [-0.25, 0.25],
    [0.25, -0.25],
    [-0.25, -0.25],
];

/// The noise-reduction filter of `src` (the blend buffer) into a `w`×`h` image, with the
/// filter zoom `zoom` (see [`filter_zoom`]). Rows bottom first, as GL reads.
pub fn lanczos_bicubic(src: &ImageF64, w: u32, h: u32, zoom: f64) -> ImageF64 {
    let cell = [zoom / w as f64, zoom / h as f64];
    let t = smoothstep(0.6, 1.6, zoom);
    let mut out = ImageF64::new(w, h);
    for py in 0..h {
        for px in 0..w {
            let uv = [(px as f64 + 0.5) / w as f64, (py as f64 + 0.5) / h as f64];
            // Lanczos.
            let mut lz = [0.0; 4];
            let mut lw = 0.0;
            for j in -4..=5 {
                for i in -4..=5 {
                    let wt = lanczos(i as f64 * zoom) * lanczos(j as f64 * zoom);
                    let c = bilinear(
                        src,
                        [uv[0] + i as f64 * cell[0], uv[1] + j as f64 * cell[1]],
                    );
                    for k in 0..4 {
                        lz[k] += c[k] * wt;
                    }
                    lw += wt;
                }
            }
            // Jittered bicubic.
            let mut bc = [0.0; 4];
            for jit in JITTER {
                let pc = [
                    (uv[0] + jit[0] * cell[0]) / cell[0],
                    (uv[1] + jit[1] * cell[1]) / cell[1],
                ];
                let base = [pc[0].floor(), pc[1].floor()];
                let f = [pc[0] - base[0], pc[1] - base[1]];
                let mut c = [0.0; 4];
                let mut cw = 0.0;
                for j in -1..=2 {
                    for i in -1..=2 {
                        let wt = catmull_rom(i as f64 - f[0]) * catmull_rom(j as f64 - f[1]);
                        let s = bilinear(
                            src,
                            [
                                (base[0] + i as f64) * cell[0],
                                (base[1] + j as f64) * cell[1],
                            ],
                        );
                        for k in 0..4 {
                            c[k] += s[k] * wt;
                        }
                        cw += wt;
                    }
                }
                for k in 0..4 {
                    bc[k] += c[k] / cw / JITTER.len() as f64;
                }
            }
            let centre = bilinear(src, uv);
            let keep = smoothstep(0.0, 1.0, centre[0].max(centre[1]).max(centre[2]));
            let p = &mut out.px[(py * w + px) as usize];
            for k in 0..4 {
                let b = bc[k] + (bc[k].max(centre[k]) - bc[k]) * keep;
                let l = lz[k] / lw;
                p[k] = (l + (b - l) * t).max(0.0);
            }
        }
    }
    out
}

/// The filter shader and its full-view triangle.
pub struct NoiseFilter {
    program: Program,
    quad: VertexArray,
}

impl NoiseFilter {
    /// Compiles `compose/lanczos_bicubic.frag`.
    pub fn new(gpu: &GpuContext, assets: &Assets) -> Result<Self, GpuError> {
        Ok(Self {
            program: Program::from_assets(
                gpu.gl(),
                assets,
                "util/fullscreen.vert",
                "compose/lanczos_bicubic.frag",
                &[],
            )?,
            quad: VertexArray::empty(gpu.gl())?,
        })
    }

    /// Filters `src` (set to LINEAR here) into all of `dst` (no blending) with filter zoom
    /// `zoom`.
    pub fn apply(&self, gpu: &GpuContext, src: &Texture2d, dst: &Framebuffer, zoom: f64) {
        let [w, h] = dst.size();
        dst.bind();
        gpu.set_blend(None);
        src.set_linear(true);
        let p = &self.program;
        p.use_program();
        p.set_i32("tex0", 0);
        p.set_vec4(
            "loc0",
            [
                (zoom / w as f64) as f32,
                (zoom / h as f64) as f32,
                zoom as f32,
                0.0,
            ],
        );
        src.bind(0);
        self.quad.draw(glow::TRIANGLES, 0, 3);
    }
}
