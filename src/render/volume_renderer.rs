//! The many-channel slice renderer (FluoRender `VolumeRenderer`, `MultiVolumeRenderer` and
//! `RenderView::DrawVolumes`, reference §2–3, §11).
//!
//! Per frame:
//!
//! 1. The scene is cut into *draw units*: the layer list walked in reverse (groups last to
//!    first, channels in a group last to first); a group (or the whole view) in depth mode is
//!    one unit whose channels are interleaved slice by slice inside each brick.
//! 2. Each unit draws its bricks back to front into the **channel buffer** (RGBA32F): the
//!    slices of each brick are view-aligned polygons ([`super::slicing`]), blended with
//!    ONE / ONE_MINUS_SRC_ALPHA (DVR) or MAX (MIP). Bricks come from the [`TexturePool`]; bricks
//!    whose voxels are all zero are skipped when zero maps to nothing.
//!    Under the same condition (and [`RendererSettings::empty_space_clip`]) a brick's slices are
//!    cut to its occupied box grown by one voxel ([`slicing::occupied_unit_box`]), outside which
//!    every sample is zero and so draws nothing: same planes, fewer fragments. Touching
//!    neighbours share their face rectangle ([`slicing::seam_consistent_ranges`]) so seams
//!    rasterise as with whole bricks. Not with colormapped MIP, whose encoding lets a zero
//!    sample's colormap value win the MAX.
//! 3. The channel buffer goes into the **output buffer** through the channel's 2-D adjustment
//!    (`glsl/compose/channel_to_output.frag`), added (composite) or laid over (layered, depth).
//! 4. The output buffer goes onto the **base buffer**, cleared to the background, through the
//!    view's adjustment (`glsl/compose/output_to_base.frag`).
//!
//! Streaming (§3): with a time budget a frame stops after the brick that exceeds it; the
//! channel buffer persists, and the output buffer is restored each frame from the
//! **temporary buffer** (its snapshot before the current unit), so a partially drawn channel is
//! composited correctly and the final frame equals an unbudgeted one.
//!
//! Deliberate differences from FluoRender (kept small, stated here): without noise reduction
//! and outside interaction, slices are drawn straight into the full-size channel buffer
//! (FluoRender's quality blend buffer at `clamp(1/zoom_data, 0.5, 2)` is not used). While the
//! camera moves they go to the interactive blend buffer, the view × `clamp(1/zoom_data, 0.1,
//! 1)`, read back bilinearly (`gstRBBlendInteractive`). With noise
//! reduction ([`super::denoise`]) a unit's slices go to a blend buffer at the denoise size and
//! the Lanczos/bicubic filter resamples it into the channel buffer before shadows and
//! compositing, as FluoRender's `draw_volume` does.
//!
//! Screen-space shadows (§2.9) accumulate weighted depth in a second pass over the same slices
//! (GL 3.3 has no per-attachment blending), then FluoRender's depth-gradient and
//! gradient-to-shadow passes darken the channel buffer. The shadow pass skips the centre tap,
//! whose direction FluoRender normalises from a zero vector.
//!
//! The 4-D colormap projections 10 (intensity delta) and 11 (speed) bind the same brick at
//! t − 1 ([`crate::scene::VoxelSource::previous_time`]) on texture unit 10, a second pool
//! texture under the same budget; without a t − 1 the current brick is bound there (FluoRender
//! clamps t − 1 to 0), so the delta and the speed are 0.
//!
//! MIP with a colormap (main or mask colour mode) uses FluoRender 2.34's float encoding (§2.10):
//! the slices write `(256.3·t+cm, 1053.1·t+cm, t, t)` under MAX, `t` the factor the colour stage
//! leaves (`luminance·pa·tf`), and a decode pass colours the result.
//!
//! FluoRender's global `clear_color_bg` (off by default) is not implemented: channel buffers
//! clear to transparent black and fog fades towards black, as with it off.

use super::denoise::{self, NoiseFilter};
use super::pool::{PoolStats, TexturePool};
use super::slicing::{self, RateContext, VoxelRange};
use super::transfer::{self, VolumeUniforms};
use crate::assets::Assets;
use crate::gpu::{
    Blend, Buffer, Framebuffer, GpuContext, GpuError, Program, ProgramCache, VertexArray,
};
use crate::scene::{MixMode, RenderMode, Scene, ToneMap};
use crate::volume::brick::{self, Brick, UnitBox};
use crate::volume::VoxelBox;
use glam::{DMat4, DVec3, DVec4};
use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The variant of the volume shader a channel needs (FluoRender's `ShaderParams`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VolumeShaderKey {
    /// Gradient needed (shading, boundary, gradient colormap).
    pub gradient: bool,
    /// Shading on.
    pub shading: bool,
    /// Depth attenuation on.
    pub fog: bool,
    /// Clip planes cut the volume.
    pub clip: bool,
    /// A mask texture is bound and shown.
    pub mask: bool,
    /// Alpha disabled.
    pub solid: bool,
    /// Main colour mode is colormap.
    pub main_colormap: bool,
    /// Mask colour mode is colormap.
    pub mask_colormap: bool,
    /// Colormap id (0..=8).
    pub colormap: u32,
    /// Colormap value source.
    pub colormap_proj: u32,
    /// MIP with a colormap: encode for the decode pass (§2.10).
    pub mip_colormap: bool,
    /// Shading with the ≤ 2.24 model.
    pub legacy_shading: bool,
    /// A label texture is bound.
    pub label: bool,
    /// Main colour mode is component.
    pub main_component: bool,
    /// Mask colour mode is component.
    pub mask_component: bool,
    /// The depth-accumulation pass of screen-space shadows (§2.9).
    pub depth_acc: bool,
}

impl VolumeShaderKey {
    /// The `#define`s of this variant.
    pub fn defines(&self) -> Vec<(String, String)> {
        let mut d = Vec::new();
        let mut flag = |on: bool, name: &str| {
            if on {
                d.push((name.to_string(), "1".to_string()));
            }
        };
        flag(self.gradient || self.shading, "USE_GRADIENT");
        flag(self.shading, "USE_SHADING");
        flag(self.fog, "USE_FOG");
        flag(self.clip, "USE_CLIP");
        flag(self.mask, "USE_MASK");
        flag(self.solid, "SOLID");
        flag(self.main_colormap, "MAIN_COLORMAP");
        flag(self.mask_colormap, "MASK_COLORMAP");
        flag(self.mip_colormap, "MIP_COLORMAP");
        flag(self.legacy_shading, "LEGACY_SHADING");
        flag(self.label, "USE_LABEL");
        flag(self.main_component, "MAIN_COMPONENT");
        flag(self.mask_component, "MASK_COMPONENT");
        flag(self.depth_acc, "DEPTH_ACC");
        d.push(("COLORMAP_ID".into(), self.colormap.to_string()));
        d.push(("COLORMAP_PROJ".into(), self.colormap_proj.to_string()));
        d
    }

    /// A representative set of variants (every flag alone, every colormap and projection), for
    /// the shader tests.
    pub fn representative() -> Vec<Self> {
        let base = Self::default();
        let mut v = vec![
            base,
            Self {
                gradient: true,
                ..base
            },
            Self {
                shading: true,
                ..base
            },
            Self { fog: true, ..base },
            Self { clip: true, ..base },
            Self { mask: true, ..base },
            Self {
                solid: true,
                ..base
            },
            Self {
                gradient: true,
                shading: true,
                fog: true,
                clip: true,
                mask: true,
                main_colormap: true,
                mask_colormap: true,
                colormap: 4,
                colormap_proj: 8,
                solid: false,
                mip_colormap: false,
                legacy_shading: false,
                label: false,
                main_component: false,
                mask_component: false,
                depth_acc: false,
            },
        ];
        for colormap in 0..=8 {
            v.push(Self {
                main_colormap: true,
                colormap,
                ..base
            });
        }
        // The colormapped MIP: main colormap, solid, mask colormap, component main mode.
        let mip = Self {
            main_colormap: true,
            mip_colormap: true,
            ..base
        };
        v.push(mip);
        v.push(Self { solid: true, ..mip });
        v.push(Self {
            main_colormap: false,
            mask: true,
            mask_colormap: true,
            ..mip
        });
        v.push(Self {
            main_colormap: false,
            main_component: true,
            label: true,
            mask: true,
            mask_colormap: true,
            colormap_proj: 8,
            gradient: true,
            ..mip
        });
        for colormap_proj in [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11] {
            v.push(Self {
                main_colormap: true,
                colormap_proj,
                gradient: matches!(colormap_proj, 8 | 9 | 11),
                ..base
            });
        }
        v
    }
}

impl Default for VolumeShaderKey {
    fn default() -> Self {
        Self {
            gradient: false,
            shading: false,
            fog: false,
            clip: false,
            mask: false,
            solid: false,
            main_colormap: false,
            mask_colormap: false,
            colormap: 0,
            colormap_proj: 1,
            mip_colormap: false,
            legacy_shading: false,
            label: false,
            main_component: false,
            mask_component: false,
            depth_acc: false,
        }
    }
}

/// Renderer settings (FluoRender `memory` settings, §9.2).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RendererSettings {
    /// Largest brick edge (`force_brick_size`, default 256).
    pub brick_size: u32,
    /// GPU memory budget for brick textures, MiB.
    pub gpu_memory_mb: f64,
    /// The camera is moving: sample rate × 0.5.
    pub interactive: bool,
    /// Rendering for capture (image file, movie): sample rate × 2.
    pub capture: bool,
    /// Time budget of one interactive frame (`up_time`, ms): sizes the interactive brick quota.
    pub up_time_ms: f64,
    /// Empty-space clipping: where zero draws nothing, cut each brick's slices to the box of its
    /// non-zero voxels grown by one voxel (the image is unchanged, fewer fragments are shaded).
    pub empty_space_clip: bool,
}

impl Default for RendererSettings {
    fn default() -> Self {
        Self {
            brick_size: 256,
            gpu_memory_mb: 2048.0,
            interactive: false,
            capture: false,
            up_time_ms: 100.0,
            empty_space_clip: true,
        }
    }
}

/// FluoRender's interactive brick quota (`get_est_bricks`, `BrickQueue(5)`): the number of
/// bricks an interactive frame may draw, the mean of the last five estimates, each
/// `max(1, quota · up_time / consumed)` of the frame before; the first frame draws everything.
#[derive(Clone, Debug, Default)]
pub struct BrickQuota {
    last: std::collections::VecDeque<f64>,
}

impl BrickQuota {
    /// The quota for the next frame of a scene with `total` bricks.
    pub fn estimate(&self, total: usize) -> usize {
        if self.last.is_empty() {
            return total.max(1);
        }
        let mean = self.last.iter().sum::<f64>() / self.last.len() as f64;
        (mean.round() as usize).clamp(1, total.max(1))
    }

    /// Records that `quota` bricks took `consumed_ms` against an `up_time_ms` budget.
    pub fn record(&mut self, quota: usize, consumed_ms: f64, up_time_ms: f64) {
        let adj = (quota as f64 * up_time_ms / consumed_ms.max(1e-3)).max(1.0);
        self.last.push_back(adj);
        if self.last.len() > 5 {
            self.last.pop_front();
        }
    }
}

/// What one call drew.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct FrameStats {
    /// The frame is complete (every unit drawn).
    pub done: bool,
    /// Bricks drawn in this call.
    pub bricks_drawn: usize,
    /// Bricks skipped as empty in this call.
    pub bricks_empty: usize,
    /// Bricks drawn cut to their occupied box (smaller than the brick) in this call.
    pub bricks_clipped: usize,
    /// Slice polygons drawn in this call (per channel).
    pub slices: usize,
    /// Fragments shaded in this call: the slice polygons' areas in pixels (one sample each).
    pub fragments: u64,
    /// Draw units (channels or depth groups) in the frame.
    pub units: usize,
    /// Milliseconds spent in this call (GL finished).
    pub ms: f64,
    /// The longest single brick of this call, ms (upload and drawing; measured only under a
    /// time budget, where each brick is waited for).
    pub max_brick_ms: f64,
    /// Texture pool counters (cumulative).
    pub pool: PoolStats,
}

#[derive(Clone, Debug, PartialEq)]
enum UnitKind {
    Single(usize),
    Depth(Vec<usize>),
}

#[derive(Clone, Debug)]
struct Unit {
    kind: UnitKind,
    into_output: Blend,
}

struct Progress {
    units: Vec<Unit>,
    unit: usize,
    started: bool,
    order: Vec<usize>,
    cursor: usize,
    output_partial: bool,
}

/// A channel's view-dependent uniforms: model-view, light direction, fog range.
struct ChannelView {
    mv: DMat4,
    light: DVec3,
    fog: (f64, f64),
}

impl ChannelView {
    fn of(scene: &Scene, c: usize) -> Self {
        let ch = &scene.channels[c];
        Self {
            mv: scene.camera.view() * scene.camera.channel_model(ch),
            light: view_dirs(scene, ch).1,
            fog: fog_range(scene, ch),
        }
    }
}

/// Channel-independent geometry of one frame.
#[derive(Clone, Copy, Debug)]
struct FrameGeometry {
    proj: DMat4,
}

/// The renderer: programs, buffers and the brick pool, reused across frames.
pub struct VolumeRenderer {
    assets: Assets,
    programs: ProgramCache<VolumeShaderKey>,
    mip_decode: ProgramCache<u32>,
    to_output: Program,
    to_base: Program,
    copy: Program,
    depth_to_gradient: Program,
    gradient_to_shadow: Program,
    slice_vbo: Buffer,
    slice_vao: VertexArray,
    quad: VertexArray,
    chan: Framebuffer,
    chan_decoded: Framebuffer,
    depth: Framebuffer,
    gradient: Framebuffer,
    fx: Framebuffer,
    output: Framebuffer,
    temp: Framebuffer,
    base: Framebuffer,
    /// Noise reduction's blend buffer at the denoise size (made when first needed).
    blend: Option<Framebuffer>,
    denoise: NoiseFilter,
    /// Brick textures.
    pub pool: TexturePool,
    layouts: HashMap<([u32; 3], u32), Rc<Vec<Brick>>>,
    empty: HashMap<(usize, usize), bool>,
    /// Occupied box (non-zero voxels, relative to the brick) per (channel, brick size, brick);
    /// `None`: all
    /// zero. Like `empty`, it depends on the data only.
    occupied: HashMap<(usize, u32, usize), Option<VoxelBox>>,
    /// Seam-consistent draw ranges per (unit channels, brick size).
    ranges: HashMap<(Vec<usize>, u32), UnitRanges>,
    /// The voxel source of each channel when it was last drawn ([`Self::sync_sources`]).
    sources: Vec<Option<Arc<dyn crate::scene::VoxelSource>>>,
    /// Settings.
    pub settings: RendererSettings,
    size: [u32; 2],
    progress: Option<Progress>,
    /// Interactive quota history.
    pub quota: BrickQuota,
}

/// Per brick of a layout: where a unit draws it (`None`: nowhere).
type UnitRanges = Rc<Vec<Option<VoxelRange>>>;

fn f32s(m: DMat4) -> [f32; 16] {
    m.to_cols_array().map(|v| v as f32)
}

fn v4(v: [f64; 4]) -> [f32; 4] {
    v.map(|x| x as f32)
}

impl VolumeRenderer {
    /// A renderer for `w`×`h` images.
    pub fn new(
        gpu: &GpuContext,
        assets: &Assets,
        w: u32,
        h: u32,
        settings: RendererSettings,
    ) -> Result<Self, GpuError> {
        let gl = gpu.gl();
        let full = |frag: &str| Program::from_assets(gl, assets, "util/fullscreen.vert", frag, &[]);
        let slice_vbo = Buffer::new(gl)?;
        let slice_vao = VertexArray::new(gl, &slice_vbo, &[3, 3])?;
        Ok(Self {
            assets: assets.clone(),
            programs: ProgramCache::default(),
            mip_decode: ProgramCache::default(),
            to_output: full("compose/channel_to_output.frag")?,
            to_base: full("compose/output_to_base.frag")?,
            copy: full("util/copy.frag")?,
            depth_to_gradient: full("compose/depth_to_gradient.frag")?,
            gradient_to_shadow: full("compose/gradient_to_shadow.frag")?,
            slice_vbo,
            slice_vao,
            quad: VertexArray::empty(gl)?,
            chan: Framebuffer::new_rgba32f_mipmapped(gl, w, h, "channel buffer")?,
            chan_decoded: Framebuffer::new_rgba32f_mipmapped(
                gl,
                w,
                h,
                "decoded MIP channel buffer",
            )?,
            depth: Framebuffer::new_rgba32f(gl, w, h, "depth accumulation buffer")?,
            gradient: Framebuffer::new_rgba32f_mipmapped(gl, w, h, "depth gradient buffer")?,
            fx: Framebuffer::new_rgba32f(gl, w, h, "shadow buffer")?,
            output: Framebuffer::new_rgba32f(gl, w, h, "output buffer")?,
            temp: Framebuffer::new_rgba32f(gl, w, h, "temporary buffer")?,
            base: Framebuffer::new_rgba32f(gl, w, h, "base buffer")?,
            blend: None,
            denoise: NoiseFilter::new(gpu, assets)?,
            pool: TexturePool::new(settings.gpu_memory_mb),
            layouts: HashMap::new(),
            empty: HashMap::new(),
            occupied: HashMap::new(),
            sources: Vec::new(),
            ranges: HashMap::new(),
            settings,
            size: [w, h],
            progress: None,
            quota: BrickQuota::default(),
        })
    }

    /// Image size.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// Forgets what is cached for channels whose voxel source is not the one seen last time
    /// (a scene replaced with the same channel indices, a channel filtered or edited in place):
    /// its bricks, masks and labels in the pool, its empty flags and occupied boxes. The
    /// renderer holds the sources it has seen, so a new source can never reuse an old one's
    /// address. Returns whether anything was forgotten.
    fn sync_sources(&mut self, scene: &Scene) -> bool {
        let n = scene.channels.len().max(self.sources.len());
        let mut changed = Vec::new();
        for c in 0..n {
            let now = scene.channels.get(c).map(|ch| &ch.source);
            let same = match (self.sources.get(c).and_then(|s| s.as_ref()), now) {
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                (None, None) => true,
                _ => false,
            };
            if !same {
                changed.push(c);
            }
        }
        if changed.is_empty() {
            return false;
        }
        for &c in &changed {
            self.pool.evict_channel(c);
            self.empty.retain(|k, _| k.0 != c);
            self.occupied.retain(|k, _| k.0 != c);
            self.ranges.retain(|k, _| !k.0.contains(&c));
        }
        self.sources = scene
            .channels
            .iter()
            .map(|ch| Some(ch.source.clone()))
            .collect();
        true
    }

    /// Resizes the image buffers to `w`×`h` (the window's view was resized); the brick pool
    /// and programs are kept, the frame in progress is dropped.
    pub fn resize(&mut self, gpu: &GpuContext, w: u32, h: u32) -> Result<(), GpuError> {
        let (w, h) = (w.max(1), h.max(1));
        if self.size == [w, h] {
            return Ok(());
        }
        let gl = gpu.gl();
        self.chan = Framebuffer::new_rgba32f_mipmapped(gl, w, h, "channel buffer")?;
        self.chan_decoded =
            Framebuffer::new_rgba32f_mipmapped(gl, w, h, "decoded MIP channel buffer")?;
        self.depth = Framebuffer::new_rgba32f(gl, w, h, "depth accumulation buffer")?;
        self.gradient = Framebuffer::new_rgba32f_mipmapped(gl, w, h, "depth gradient buffer")?;
        self.fx = Framebuffer::new_rgba32f(gl, w, h, "shadow buffer")?;
        self.output = Framebuffer::new_rgba32f(gl, w, h, "output buffer")?;
        self.temp = Framebuffer::new_rgba32f(gl, w, h, "temporary buffer")?;
        self.base = Framebuffer::new_rgba32f(gl, w, h, "base buffer")?;
        self.size = [w, h];
        self.progress = None;
        Ok(())
    }

    /// Whether a frame is in progress (started and not yet complete).
    pub fn in_progress(&self) -> bool {
        self.progress.is_some()
    }

    /// Forgets the frame in progress: the next call starts a new one (after any scene change).
    pub fn restart(&mut self) {
        self.progress = None;
    }

    /// The base buffer (the finished image over the background).
    pub fn base(&self) -> &Framebuffer {
        &self.base
    }

    /// The output buffer (all channels, before the view's adjustment).
    pub fn output(&self) -> &Framebuffer {
        &self.output
    }

    /// Draws the whole frame.
    pub fn render(&mut self, gpu: &GpuContext, scene: &Scene) -> Result<FrameStats, GpuError> {
        self.restart();
        self.render_progressive(gpu, scene, None)
    }

    /// Draws as much of the frame as `budget` allows (at least one brick), continuing the frame
    /// in progress, and composes the base buffer from what is drawn so far.
    pub fn render_progressive(
        &mut self,
        gpu: &GpuContext,
        scene: &Scene,
        budget: Option<Duration>,
    ) -> Result<FrameStats, GpuError> {
        let start = Instant::now();
        let mut stats = FrameStats::default();
        if self.sync_sources(scene) {
            self.progress = None;
        }
        // Hidden channels hold no GPU memory.
        for (c, ch) in scene.channels.iter().enumerate() {
            if !ch.settings.visible && self.pool.holds_channel(c) {
                self.pool.evict_channel(c);
            }
        }
        let geometry = FrameGeometry {
            proj: scene
                .camera
                .projection(self.size[0] as f64 / self.size[1] as f64),
        };
        if self.progress.is_none() {
            let units = plan_units(scene);
            self.output.bind();
            gpu.clear_color([0.0; 4]);
            if budget.is_some() {
                self.temp.bind();
                gpu.clear_color([0.0; 4]);
            }
            self.progress = Some(Progress {
                units,
                unit: 0,
                started: false,
                order: Vec::new(),
                cursor: 0,
                output_partial: false,
            });
        }
        // The passes after the last brick (compositing the partial channel and the base
        // buffer) come on top of the budget: keeping them inside it was tried and made
        // frames end after fewer bricks, so a full frame took 1.8× as long (24 demo channels).
        let over_budget = |drawn: usize| budget.is_some_and(|b| drawn > 0 && start.elapsed() >= b);
        // Work on the frame state outside `self`, so drawing can borrow the renderer freely.
        let mut p = self
            .progress
            .take()
            .ok_or_else(|| GpuError::Resource("no frame in progress".into()))?;
        stats.units = p.units.len();
        let result = (|| -> Result<(), GpuError> {
            while p.unit < p.units.len() {
                if p.output_partial {
                    // Restore the output to its state before the current unit.
                    self.output.bind();
                    gpu.set_blend(None);
                    self.copy.use_program();
                    self.copy.set_i32("tex0", 0);
                    self.temp.color.bind(0);
                    self.quad.draw(glow::TRIANGLES, 0, 3);
                    p.output_partial = false;
                }
                let unit = p.units[p.unit].clone();
                if !p.started {
                    self.chan.bind();
                    gpu.clear_color([0.0; 4]);
                    if let Some((size, _)) = self.noise_reduction(scene, unit_first(&unit)) {
                        self.ensure_blend(gpu, size)?;
                        if let Some(b) = &self.blend {
                            b.bind();
                            gpu.clear_color([0.0; 4]);
                        }
                    }
                    if let UnitKind::Single(c) = unit.kind {
                        if scene.channels[c].settings.shadow {
                            self.depth.bind();
                            gpu.clear_color([0.0; 4]);
                        }
                    }
                    let quota = if self.settings.interactive {
                        let total = self.layout_len(scene, &unit) * p.units.len();
                        Some(
                            self.quota
                                .estimate(total)
                                .div_ceil(p.units.len().max(1))
                                .max(1),
                        )
                    } else {
                        None
                    };
                    p.order = self.unit_order(scene, &unit, quota);
                    p.cursor = 0;
                    p.started = true;
                }
                // Draw bricks of the current unit until done or out of time.
                while p.cursor < p.order.len() && !over_budget(stats.bricks_drawn) {
                    let brick_start = Instant::now();
                    self.draw_unit_brick(
                        gpu,
                        scene,
                        &unit,
                        p.order[p.cursor],
                        geometry,
                        &mut stats,
                    )?;
                    p.cursor += 1;
                    if budget.is_some() {
                        // GL runs behind the calls that queue it (llvmpipe's rasteriser threads,
                        // a GPU's command buffer): wait for the brick, so the budget measures the
                        // drawing itself and a frame overruns it by at most one brick.
                        gpu.finish();
                        stats.max_brick_ms = stats
                            .max_brick_ms
                            .max(brick_start.elapsed().as_secs_f64() * 1e3);
                    }
                }
                self.composite_unit(gpu, scene, &unit)?;
                if p.cursor < p.order.len() {
                    // Out of time inside this unit: show it partially, restore next frame.
                    p.output_partial = true;
                    return Ok(());
                }
                if budget.is_some() {
                    self.snapshot_output(gpu);
                }
                p.unit += 1;
                p.started = false;
                if over_budget(stats.bricks_drawn) {
                    return Ok(());
                }
            }
            Ok(())
        })();
        stats.done = p.unit >= p.units.len();
        self.progress = Some(p);
        result?;
        if self.settings.interactive && stats.done {
            let ms = start.elapsed().as_secs_f64() * 1e3;
            self.quota
                .record(stats.bricks_drawn.max(1), ms, self.settings.up_time_ms);
        }
        self.compose_base(gpu, scene);
        gpu.finish();
        stats.ms = start.elapsed().as_secs_f64() * 1e3;

        stats.pool = self.pool.stats;
        crate::gl_check!(gpu.gl())?;
        Ok(stats)
    }

    fn snapshot_output(&self, gpu: &GpuContext) {
        self.temp.bind();
        gpu.set_blend(None);
        self.copy.use_program();
        self.copy.set_i32("tex0", 0);
        self.output.color.bind(0);
        self.quad.draw(glow::TRIANGLES, 0, 3);
    }

    fn layout_len(&mut self, scene: &Scene, unit: &Unit) -> usize {
        let c = match &unit.kind {
            UnitKind::Single(c) => *c,
            UnitKind::Depth(cs) => cs[0],
        };
        self.layout(scene.channels[c].source.dims()).len()
    }

    fn layout(&mut self, dims: [u32; 3]) -> Rc<Vec<Brick>> {
        let key = (dims, self.settings.brick_size);
        self.layouts
            .entry(key)
            .or_insert_with(|| Rc::new(brick::bricks(dims, key.1)))
            .clone()
    }

    /// The unit's brick order (back to front) from its first channel's layout; while
    /// interactive, only the `quota` bricks nearest the point under the screen centre.
    fn unit_order(&mut self, scene: &Scene, unit: &Unit, quota: Option<usize>) -> Vec<usize> {
        let c = match &unit.kind {
            UnitKind::Single(c) => *c,
            UnitKind::Depth(cs) => cs[0],
        };
        let ch = &scene.channels[c];
        let bricks = self.layout(ch.source.dims());
        let (dir, _) = view_dirs(scene, ch);
        let eye = eye_in_unit(scene, ch);
        let order = slicing::sort_bricks_back_to_front(&bricks, dir, eye);
        let Some(q) = quota else { return order };
        if q >= order.len() {
            return order;
        }
        let centre = self.quota_centre(scene, ch);
        let mut near: Vec<(usize, f64)> = order
            .iter()
            .map(|&i| {
                let b = &bricks[i];
                let d: f64 = (0..3)
                    .map(|a| (0.5 * (b.bbox.min[a] + b.bbox.max[a]) - centre[a]).powi(2))
                    .sum();
                (i, d)
            })
            .collect();
        near.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        let keep: std::collections::HashSet<usize> = near.iter().take(q).map(|n| n.0).collect();
        // Still drawn back to front among themselves.
        order.into_iter().filter(|i| keep.contains(i)).collect()
    }

    /// FluoRender's `quota_center`: the point (unit coordinates) of the ray through the screen
    /// centre closest to the volume centre.
    fn quota_centre(&self, scene: &Scene, ch: &crate::scene::SceneChannel) -> [f64; 3] {
        let aspect = self.size[0] as f64 / self.size[1] as f64;
        let inv = (scene.camera.projection(aspect)
            * scene.camera.view()
            * scene.camera.channel_model(ch))
        .inverse();
        let un = |z: f64| {
            let p = inv * DVec4::new(0.0, 0.0, z, 1.0);
            DVec3::new(p.x, p.y, p.z) / p.w
        };
        let (o, e) = (un(-1.0), un(1.0));
        let d = (e - o).normalize();
        let c = DVec3::splat(0.5);
        let p = o + d * (c - o).dot(d);
        [p.x, p.y, p.z]
    }

    fn program_for(
        &mut self,
        gpu: &GpuContext,
        key: VolumeShaderKey,
    ) -> Result<Rc<Program>, GpuError> {
        let assets = self.assets.clone();
        self.programs.get_or_create(&key, || {
            Program::from_assets(
                gpu.gl(),
                &assets,
                "volume/volume.vert",
                "volume/volume.frag",
                &key.defines(),
            )
        })
    }

    /// Whether brick `b` of channel `c` can be skipped: all its voxels are zero and zero draws
    /// nothing with these settings.
    fn brick_is_skippable(
        &mut self,
        scene: &Scene,
        c: usize,
        b: &Brick,
        u: &VolumeUniforms,
    ) -> bool {
        let mip = scene.channels[c].settings.render_mode == RenderMode::Mip;
        if !zero_draws_nothing(u, mip) {
            return false;
        }
        if let Some(&e) = self.empty.get(&(c, b.index)) {
            return e;
        }
        let src = &scene.channels[c].source;
        let e = match src.box_is_empty(&b.voxels) {
            Some(e) => e,
            None => self
                .pool
                .read_brick((c, b.index), src.as_ref(), b)
                .iter()
                .all(|&v| v == 0),
        };
        self.empty.insert((c, b.index), e);
        e
    }

    /// The occupied box of brick `b` of channel `c` (relative to the brick; `None`: all zero),
    /// read once and kept.
    fn occupancy(&mut self, scene: &Scene, c: usize, b: &Brick) -> Option<VoxelBox> {
        let key = (c, self.settings.brick_size, b.index);
        if let Some(o) = self.occupied.get(&key) {
            return *o;
        }
        let src = &scene.channels[c].source;
        let o = if src.box_is_empty(&b.voxels) == Some(true) {
            None
        } else {
            // When this brick is drawn next, its upload reuses the staged voxels.
            slicing::occupied_box(
                self.pool.read_brick((c, b.index), src.as_ref(), b),
                src.sample_type().bytes(),
                b.voxels.size,
            )
        };
        self.occupied.insert(key, o);
        o
    }

    /// The seam-consistent draw ranges ([`slicing::seam_consistent_ranges`]) of every brick of a
    /// unit drawing `channels` (a depth unit shares its slices: the union of its channels'
    /// occupied boxes). Reads each brick of the channels once, on first use.
    fn unit_ranges(&mut self, scene: &Scene, channels: &[usize]) -> UnitRanges {
        let key = (channels.to_vec(), self.settings.brick_size);
        if let Some(r) = self.ranges.get(&key) {
            return r.clone();
        }
        let bricks = self.layout(scene.channels[channels[0]].source.dims());
        let occupied: Vec<Option<VoxelBox>> = bricks
            .iter()
            .map(|b| {
                channels
                    .iter()
                    .filter_map(|&c| self.occupancy(scene, c, b))
                    .reduce(|u, o| {
                        let lo: [u32; 3] = std::array::from_fn(|a| u.offset[a].min(o.offset[a]));
                        let hi: [u32; 3] = std::array::from_fn(|a| {
                            (u.offset[a] + u.size[a]).max(o.offset[a] + o.size[a])
                        });
                        VoxelBox::new(lo, std::array::from_fn(|a| hi[a] - lo[a]))
                    })
            })
            .collect();
        let r = Rc::new(slicing::seam_consistent_ranges(&bricks, &occupied));
        self.ranges.insert(key, r.clone());
        r
    }

    fn channel_key(scene: &Scene, c: usize, u: &VolumeUniforms) -> VolumeShaderKey {
        let s = &scene.channels[c].settings;
        VolumeShaderKey {
            gradient: s.boundary[0] > 0.0
                || (matches!(s.colormap_proj, 8 | 9 | 11) && (u.main_colormap || u.mask_colormap)),
            shading: s.shading,
            fog: scene.fog.enabled,
            clip: s.clip != [0.0, 1.0, 0.0, 1.0, 0.0, 1.0],
            mask: scene.masks.contains_key(&c),
            solid: u.solid,
            main_colormap: u.main_colormap,
            mask_colormap: u.mask_colormap,
            colormap: u.colormap,
            colormap_proj: u.colormap_proj,
            mip_colormap: transfer::mip_colormap(s.render_mode == RenderMode::Mip, u),
            legacy_shading: s.shading && s.legacy_shading.is_some(),
            label: scene.labels.contains_key(&c) && (u.main_component || u.mask_component),
            main_component: u.main_component,
            mask_component: u.mask_component,
            depth_acc: false,
        }
    }

    /// The blend buffer channel `c` draws into, when not the channel buffer: its size, and the
    /// Lanczos filter's zoom (noise reduction) or `None` (the interactive buffer, bilinear).
    fn noise_reduction(&self, scene: &Scene, c: usize) -> Option<([u32; 2], Option<f64>)> {
        let ch = &scene.channels[c];
        let [w, h] = self.size;
        let zd = denoise::zoom_data(scene, ch, h);
        if ch.settings.noise_reduction {
            return Some((
                denoise::denoise_size(w, h, zd),
                Some(denoise::filter_zoom(zd, scene.camera.perspective)),
            ));
        }
        if self.settings.interactive {
            // FluoRender's interactive blend buffer (`gstRBBlendInteractive`): the view ×
            // clamp(1/zoom_data, 0.1, 1) while the camera moves, drawn into the channel buffer
            // with a linear lookup.
            let size = denoise::interactive_size(w, h, zd);
            if size != [w, h] {
                return Some((size, None));
            }
        }
        None
    }

    fn ensure_blend(&mut self, gpu: &GpuContext, size: [u32; 2]) -> Result<(), GpuError> {
        if self.blend.as_ref().is_none_or(|b| b.size() != size) {
            self.blend = Some(Framebuffer::new_rgba32f(
                gpu.gl(),
                size[0],
                size[1],
                "noise reduction blend buffer",
            )?);
        }
        Ok(())
    }

    fn uniforms(&self, scene: &Scene, c: usize) -> (VolumeUniforms, f64) {
        channel_uniforms(&scene.channels[c], &self.settings)
    }

    /// Sets every per-channel uniform of `program` for channel `c`.
    fn set_channel_uniforms(
        &self,
        program: &Program,
        scene: &Scene,
        c: usize,
        u: &VolumeUniforms,
        g: FrameGeometry,
        view: &ChannelView,
    ) {
        let spacing = scene.channels[c].source.spacing();
        let (mv, light, (fs, fe)) = (view.mv, view.light, view.fog);
        program.use_program();
        program.set_i32("tex0", 0);
        program.set_i32("tex2", 2);
        program.set_i32("tex3", 3);
        program.set_i32("tex10", 10);
        program.set_mat4("matrix0", &f32s(g.proj));
        program.set_mat4("matrix1", &f32s(mv));
        program.set_vec4(
            "loc0",
            [light.x as f32, light.y as f32, light.z as f32, 0.0],
        );
        match scene.channels[c].settings.legacy_shading {
            Some([amb, dif, spec, shine]) => {
                program.set_vec4("loc1", v4([2.0 - amb, dif, spec, shine]))
            }
            None => program.set_vec4("loc1", v4(u.loc1)),
        }
        program.set_vec4("loc2", v4(u.loc2));
        program.set_vec4("loc3", v4(u.loc3));
        program.set_vec4(
            "loc5",
            [spacing[0] as f32, spacing[1] as f32, spacing[2] as f32, 0.0],
        );
        program.set_vec4("loc6", v4(u.loc6));
        program.set_vec4(
            "loc8",
            [scene.fog.intensity as f32, fs as f32, fe as f32, 0.0],
        );
        program.set_vec4(
            "loc9",
            [u.loc9[0] as f32, u.loc9[1] as f32, u.loc9[2] as f32, 1.0],
        );
        program.set_vec4(
            "loc16",
            [u.loc16[0] as f32, u.loc16[1] as f32, u.loc16[2] as f32, 1.0],
        );
        for (i, plane) in u.clip.iter().enumerate() {
            program.set_vec4(&format!("loc{}", 10 + i), v4(*plane));
        }
        program.set_vec4("loc22", v4(u.loc22));
        program.set_vec4("loc23", v4(u.planes[0]));
        program.set_vec4("loc25", v4(u.planes[1]));
        program.set_vec4("loc24", [u.time[0] as f32, u.time[1] as f32, 0.0, 0.0]);
        program.set_vec4(
            "loc26",
            [
                u.extent[0] as f32,
                u.extent[1] as f32,
                u.extent[2] as f32,
                0.0,
            ],
        );
        program.set_vec4(
            "loc17",
            [u.loc17[0] as f32, u.loc17[1] as f32, u.loc17[2] as f32, 0.0],
        );
        program.set_vec4(
            "loc18",
            [u.loc18[0] as f32, u.loc18[1] as f32, u.loc18[2] as f32, 0.0],
        );
        // Fog fades to black (FluoRender's default `clear_color_bg` 0).
        program.set_vec4("loc19", [0.0, 0.0, 0.0, 0.0]);
    }

    /// Sets the per-brick uniforms and binds the brick's data texture.
    fn bind_brick(
        &mut self,
        gpu: &GpuContext,
        program: &Program,
        scene: &Scene,
        c: usize,
        b: &Brick,
        u: &VolumeUniforms,
    ) -> Result<(), GpuError> {
        let s = b.voxels.size;
        program.set_vec4(
            "loc4",
            [
                1.0 / s[0] as f32,
                1.0 / s[1] as f32,
                1.0 / s[2] as f32,
                u.opacity_exponent as f32,
            ],
        );
        let d = &b.dbox;
        let m2 = DMat4::from_translation(DVec3::from(d.min))
            * DMat4::from_scale(DVec3::new(
                d.max[0] - d.min[0],
                d.max[1] - d.min[1],
                d.max[2] - d.min[2],
            ));
        program.set_mat4("matrix2", &f32s(m2));
        let src = scene.channels[c].source.clone();
        self.pool.get(gpu, (c, b.index), b, src.as_ref())?.bind(0);
        if let Some(prev) = scene.channels[c].previous_time_source() {
            // Projections 10 and 11: the same brick at t − 1 on unit 10 (FluoRender's
            // `load_brick(b, …, 10, mode, -1)`); at t = 0 that is the current brick itself.
            if Arc::ptr_eq(&prev, &src) {
                self.pool.get(gpu, (c, b.index), b, src.as_ref())?.bind(10);
            } else {
                self.pool
                    .get_previous(gpu, (c, b.index), b, prev.as_ref())?
                    .bind(10);
            }
        }
        if let Some(m) = scene.masks.get(&c) {
            if m.mask.dims == src.dims() {
                self.pool.mask_texture(gpu, (c, b.index), b, m)?.bind(2);
            }
        }
        if let Some(l) = scene.labels.get(&c) {
            if l.dims == src.dims() {
                self.pool.label_texture(gpu, (c, b.index), b, l)?.bind(3);
            }
        }
        Ok(())
    }

    fn draw_unit_brick(
        &mut self,
        gpu: &GpuContext,
        scene: &Scene,
        unit: &Unit,
        bi: usize,
        g: FrameGeometry,
        stats: &mut FrameStats,
    ) -> Result<(), GpuError> {
        let channels: Vec<usize> = match &unit.kind {
            UnitKind::Single(c) => vec![*c],
            UnitKind::Depth(cs) => cs.clone(),
        };
        let first = channels[0];
        let src0 = scene.channels[first].source.clone();
        let dims = src0.dims();
        let bricks = self.layout(dims);
        let b = &bricks[bi];
        // Per channel: uniforms, program, and whether this brick is drawn at all.
        let mut draws = Vec::new();
        // Empty-space clipping where every channel of the unit draws nothing at zero (the
        // empty-brick condition, which covers masked samples too: the mask only picks the
        // colour, a zero sample stays zero) and none is colormapped MIP, whose encoding lets a
        // zero sample's colormap value win the MAX.
        let mut clip = self.settings.empty_space_clip;
        for &c in &channels {
            let (u, _) = self.uniforms(scene, c);
            let key = Self::channel_key(scene, c, &u);
            clip &= !key.mip_colormap && zero_draws_nothing(&u, false);
            if self.brick_is_skippable(scene, c, b, &u) {
                stats.bricks_empty += 1;
                continue;
            }
            let program = self.program_for(gpu, key)?;
            draws.push((c, u, program));
        }
        if draws.is_empty() {
            return Ok(());
        }
        let geom: UnitBox = match clip {
            true => match self.unit_ranges(scene, &channels)[bi] {
                Some(r) => slicing::range_unit_box(b, &r, dims),
                // All bytes zero although the source said otherwise: the whole brick.
                None => b.bbox,
            },
            false => b.bbox,
        };
        if geom != b.bbox {
            stats.bricks_clipped += 1;
        }
        let ch0 = &scene.channels[first];
        let (dir, _) = view_dirs(scene, ch0);
        let (_, rate0) = self.uniforms(scene, first);
        let dt = slicing::slice_spacing(dir, dims, ch0.display_spacing(), rate0);
        let slices = slicing::brick_slices_in(b, &geom, dir, dt);
        let clip_from_unit = g.proj * scene.camera.view() * scene.camera.channel_model(ch0);
        let (w, h) = (self.size[0] as f64, self.size[1] as f64);
        let frags: f64 = slices
            .iter()
            .map(|s| {
                let pts: Vec<(f64, f64)> = s
                    .vertices
                    .iter()
                    .map(|v| {
                        let c = clip_from_unit * DVec4::new(v.pos[0], v.pos[1], v.pos[2], 1.0);
                        ((c.x / c.w + 1.0) * 0.5 * w, (c.y / c.w + 1.0) * 0.5 * h)
                    })
                    .collect();
                let n = pts.len();
                (0..n)
                    .map(|i| pts[i].0 * pts[(i + 1) % n].1 - pts[(i + 1) % n].0 * pts[i].1)
                    .sum::<f64>()
                    .abs()
                    * 0.5
            })
            .sum();
        // One vertex buffer for the brick: every slice fan-triangulated, ranges remembered.
        let mut verts: Vec<f32> = Vec::new();
        let mut ranges = Vec::with_capacity(slices.len());
        for s in &slices {
            let first_vertex = verts.len() / 6;
            for tri in slicing::fan(s.vertices.len()) {
                for &i in &tri {
                    let v = &s.vertices[i];
                    verts.extend(v.pos.iter().chain(v.tex.iter()).map(|&x| x as f32));
                }
            }
            ranges.push((first_vertex as i32, (verts.len() / 6 - first_vertex) as i32));
        }
        self.slice_vbo.upload_f32(&verts);
        let nr = self.noise_reduction(scene, first);
        match (&nr, &self.blend) {
            (Some(_), Some(b)) => b.bind(),
            _ => self.chan.bind(),
        }
        let frags = match nr {
            // The slices cover the blend buffer's pixels.
            Some((size, _)) => frags * (size[0] as f64 * size[1] as f64) / (w * h),
            None => frags,
        };
        let mip = scene.channels[first].settings.render_mode == RenderMode::Mip;
        gpu.set_blend(Some(if mip { Blend::MAX } else { Blend::OVER }));
        if draws.len() == 1 {
            let (c, u, program) = &draws[0];
            self.set_channel_uniforms(program, scene, *c, u, g, &ChannelView::of(scene, *c));
            self.bind_brick(gpu, program, scene, *c, b, u)?;
            self.slice_vao
                .draw(glow::TRIANGLES, 0, (verts.len() / 6) as i32);
            stats.slices += slices.len();
            stats.fragments += frags as u64;
            if scene.channels[*c].settings.shadow {
                // The same slices once more, accumulating weighted depth for the shadow (§2.9).
                let key = VolumeShaderKey {
                    depth_acc: true,
                    ..Self::channel_key(scene, *c, u)
                };
                let dp = self.program_for(gpu, key)?;
                self.depth.bind();
                gpu.set_blend(Some(Blend::ADD));
                self.set_channel_uniforms(&dp, scene, *c, u, g, &ChannelView::of(scene, *c));
                self.bind_brick(gpu, &dp, scene, *c, b, u)?;
                self.slice_vao
                    .draw(glow::TRIANGLES, 0, (verts.len() / 6) as i32);
                stats.fragments += frags as u64;
            }
        } else {
            // Depth mode: each slice of this brick, for each channel in turn (§2.13).
            for &(start, count) in &ranges {
                for (c, u, program) in &draws {
                    self.set_channel_uniforms(
                        program,
                        scene,
                        *c,
                        u,
                        g,
                        &ChannelView::of(scene, *c),
                    );
                    self.bind_brick(gpu, program, scene, *c, b, u)?;
                    self.slice_vao.draw(glow::TRIANGLES, start, count);
                    stats.slices += 1;
                }
            }
            stats.fragments += frags as u64 * draws.len() as u64;
        }
        stats.bricks_drawn += 1;
        Ok(())
    }

    /// The channel buffer into the output buffer with the unit's (first channel's) adjustment.
    fn composite_unit(
        &mut self,
        gpu: &GpuContext,
        scene: &Scene,
        unit: &Unit,
    ) -> Result<(), GpuError> {
        let c = match &unit.kind {
            UnitKind::Single(c) => *c,
            UnitKind::Depth(cs) => cs[0],
        };
        let tone = scene.channels[c].settings.tone;
        let (u, _) = self.uniforms(scene, c);
        if let (Some((_, filter)), Some(blend)) = (self.noise_reduction(scene, c), &self.blend) {
            match filter {
                // Resample the denoise-size blend buffer into the channel buffer (§2.14).
                Some(zoom) => self.denoise.apply(gpu, &blend.color, &self.chan, zoom),
                // The interactive blend buffer: a bilinear lookup.
                None => {
                    self.chan.bind();
                    gpu.set_blend(None);
                    blend.color.set_linear(true);
                    self.copy.use_program();
                    self.copy.set_i32("tex0", 0);
                    blend.color.bind(0);
                    self.quad.draw(glow::TRIANGLES, 0, 3);
                }
            }
        }
        if matches!(unit.kind, UnitKind::Single(_)) && scene.channels[c].settings.shadow {
            self.apply_shadow(gpu, scene, c);
        }
        let mip_cmap = transfer::mip_colormap(
            scene.channels[c].settings.render_mode == RenderMode::Mip,
            &u,
        );
        if mip_cmap {
            // Decode the colormapped MIP into the second channel buffer.
            let assets = self.assets.clone();
            let id = u.colormap;
            let prog = self.mip_decode.get_or_create(&id, || {
                Program::from_assets(
                    gpu.gl(),
                    &assets,
                    "util/fullscreen.vert",
                    "compose/mip_colormap.frag",
                    &[("COLORMAP_ID".into(), id.to_string())],
                )
            })?;
            self.chan_decoded.bind();
            gpu.set_blend(None);
            prog.use_program();
            prog.set_i32("tex0", 0);
            prog.set_vec4("loc6", v4(u.loc6));
            prog.set_vec4(
                "loc9",
                [u.loc9[0] as f32, u.loc9[1] as f32, u.loc9[2] as f32, 1.0],
            );
            prog.set_vec4(
                "loc16",
                [u.loc16[0] as f32, u.loc16[1] as f32, u.loc16[2] as f32, 1.0],
            );
            prog.set_vec4(
                "loc18",
                [u.loc18[0] as f32, u.loc18[1] as f32, u.loc18[2] as f32, 0.0],
            );
            self.chan.color.bind(0);
            self.quad.draw(glow::TRIANGLES, 0, 3);
        }
        let src = if mip_cmap {
            &self.chan_decoded
        } else {
            &self.chan
        };
        if tone.uses_hdr() {
            src.generate_mipmaps();
        }
        self.output.bind();
        gpu.set_blend(Some(unit.into_output));
        set_tone(&self.to_output, &tone);
        src.color.bind(0);
        self.quad.draw(glow::TRIANGLES, 0, 3);
        Ok(())
    }

    /// Screen-space shadow (§2.9): depth gradient → mip pyramid → shadow factor → multiplied
    /// into the channel buffer (blend DST_COLOR, ZERO).
    fn apply_shadow(&self, gpu: &GpuContext, scene: &Scene, c: usize) {
        let [w, h] = self.size;
        let texel = [1.0 / w as f32, 1.0 / h as f32];
        let zoom = scene.camera.scale as f32;
        gpu.set_blend(None);
        self.gradient.bind();
        let p = &self.depth_to_gradient;
        p.use_program();
        p.set_i32("tex0", 0);
        p.set_vec4("loc0", [texel[0], texel[1], zoom.max(1.0), 0.0]);
        p.set_vec4(
            "loc1",
            [
                std::f32::consts::FRAC_1_SQRT_2,
                -std::f32::consts::FRAC_1_SQRT_2,
                0.0,
                0.0,
            ],
        );
        self.depth.color.bind(0);
        self.quad.draw(glow::TRIANGLES, 0, 3);
        self.gradient.generate_mipmaps();
        self.fx.bind();
        let s = &self.gradient_to_shadow;
        s.use_program();
        s.set_i32("tex0", 0);
        s.set_i32("tex1", 1);
        s.set_vec4("loc0", [texel[0], texel[1], zoom, 0.0]);
        let darkness = scene.channels[c].settings.shadow_intensity.max(0.0).sqrt() as f32;
        s.set_vec4("loc1", [darkness, 0.0, 0.0, 0.0]);
        self.gradient.color.bind(0);
        self.chan.color.bind(1);
        self.quad.draw(glow::TRIANGLES, 0, 3);
        // Multiply the channel buffer by the shadow factor.
        self.chan.bind();
        gpu.set_blend(Some(Blend {
            equation: glow::FUNC_ADD,
            src: glow::DST_COLOR,
            dst: glow::ZERO,
        }));
        self.copy.use_program();
        self.copy.set_i32("tex0", 0);
        self.fx.color.bind(0);
        self.quad.draw(glow::TRIANGLES, 0, 3);
    }

    fn compose_base(&self, gpu: &GpuContext, scene: &Scene) {
        self.base.bind();
        let bg = scene.background;
        gpu.clear_color([bg[0] as f32, bg[1] as f32, bg[2] as f32, 1.0]);
        gpu.set_blend(Some(Blend {
            equation: glow::FUNC_ADD,
            src: glow::SRC_ALPHA,
            dst: glow::ONE_MINUS_SRC_ALPHA,
        }));
        set_tone(&self.to_base, &scene.tone);
        self.output.color.bind(0);
        self.quad.draw(glow::TRIANGLES, 0, 3);
        gpu.set_blend(None);
    }
}

/// Whether a zero sample draws nothing, unmasked and masked (inversion, thresholds and offsets
/// below zero, solid mode etc. make zero visible). For a colormapped MIP also its encoded
/// intensity and alpha must be zero (2.34 encodes voxels outside the thresholds with their
/// recomputed tf); its colormap value alone, in r and g, is not counted.
fn zero_draws_nothing(u: &VolumeUniforms, mip: bool) -> bool {
    let zero = transfer::fragment(0.0, 0.0, false, [0.5; 3], u);
    let zero_masked = transfer::fragment(0.0, 0.0, true, [0.5; 3], u);
    let dvr = zero.iter().chain(zero_masked.iter()).all(|&v| v == 0.0);
    if !transfer::mip_colormap(mip, u) {
        return dvr;
    }
    let enc = transfer::mip_encode(0.0, 0.0, false, [0.5; 3], u);
    let enc_masked = transfer::mip_encode(0.0, 0.0, true, [0.5; 3], u);
    dvr && [enc[2], enc[3], enc_masked[2], enc_masked[3]]
        .iter()
        .all(|&v| v == 0.0)
}

fn set_tone(p: &Program, t: &ToneMap) {
    p.use_program();
    p.set_i32("tex0", 0);
    p.set_vec4(
        "loc0",
        [t.gamma[0] as f32, t.gamma[1] as f32, t.gamma[2] as f32, 1.0],
    );
    let b = t
        .brightness
        .map(|b| ToneMap::effective_brightness(b) as f32);
    p.set_vec4("loc1", [b[0], b[1], b[2], 1.0]);
    p.set_vec4(
        "loc2",
        [t.hdr[0] as f32, t.hdr[1] as f32, t.hdr[2] as f32, 0.0],
    );
}

/// A channel's effective sample rate (§2.3: its own rate × the interactive, capture and
/// data-size multipliers).
pub fn channel_rate(ch: &crate::scene::SceneChannel, settings: &RendererSettings) -> f64 {
    slicing::effective_rate(
        ch.settings.sample_rate,
        RateContext {
            interactive: settings.interactive,
            capture: settings.capture,
            voxels: ch.source.dims().iter().map(|&d| d as u64).product(),
        },
    )
}

/// What the volume shader sees of a channel, and its effective sample rate.
pub fn channel_uniforms(
    ch: &crate::scene::SceneChannel,
    settings: &RendererSettings,
) -> (VolumeUniforms, f64) {
    let src = &ch.source;
    let rate = channel_rate(ch, settings);
    let ss = transfer::scalar_scale(src.sample_type(), src.max_value());
    (
        VolumeUniforms::new(&ch.settings, ss, rate).with_extent(src.dims(), src.spacing()),
        rate,
    )
}

/// The eye in unit volume coordinates for a perspective camera (bricks then sort by distance
/// to it); `None` for orthographic.
pub fn eye_in_unit(scene: &Scene, ch: &crate::scene::SceneChannel) -> Option<DVec3> {
    if !scene.camera.perspective {
        return None;
    }
    let m = (scene.camera.view() * scene.camera.channel_model(ch)).inverse();
    let e = m * DVec4::new(0.0, 0.0, 0.0, 1.0);
    Some(DVec3::new(e.x, e.y, e.z) / e.w)
}

/// (slicing direction in unit coordinates, snapped; light direction in object space) of
/// channel `ch` (its display scaling included).
pub fn view_dirs(scene: &Scene, ch: &crate::scene::SceneChannel) -> (DVec3, DVec3) {
    let scale = DVec3::from(crate::scene::camera::display_size(
        ch.source.dims(),
        ch.source.spacing(),
        ch.settings.scaling,
    ));
    let eye_from_object = scene.camera.view()
        * scene.camera.channel_model(ch)
        * DMat4::from_scale(DVec3::ONE / scale);
    let dir = slicing::unit_view_direction(eye_from_object, scale, true);
    let light = eye_from_object.inverse() * DVec4::new(0.0, 0.0, -1.0, 0.0);
    (dir, DVec3::new(light.x, light.y, light.z).normalize())
}

/// Fog range (§2.8): min and max |eye z| of the volume's 8 corners.
pub fn fog_range(scene: &Scene, ch: &crate::scene::SceneChannel) -> (f64, f64) {
    let mv = scene.camera.view() * scene.camera.channel_model(ch);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for i in 0..8 {
        let p = DVec4::new(
            (i & 1) as f64,
            ((i >> 1) & 1) as f64,
            ((i >> 2) & 1) as f64,
            1.0,
        );
        let e = mv * p;
        let z = (e.z / e.w).abs();
        lo = lo.min(z);
        hi = hi.max(z);
    }
    (lo, hi)
}

/// The channel whose settings a unit's shared stages (tone, noise reduction) use.
fn unit_first(unit: &Unit) -> usize {
    match &unit.kind {
        UnitKind::Single(c) => *c,
        UnitKind::Depth(cs) => cs[0],
    }
}

/// The draw units as (channels, added into the output?) for the CPU reference renderer.
pub fn plan_units_for_reference(scene: &Scene) -> Vec<(Vec<usize>, bool)> {
    plan_units(scene)
        .into_iter()
        .map(|u| {
            let add = u.into_output == Blend::ADD;
            match u.kind {
                UnitKind::Single(c) => (vec![c], add),
                UnitKind::Depth(cs) => (cs, add),
            }
        })
        .collect()
}

/// The draw units of a scene (see the module docs), in drawing order.
fn plan_units(scene: &Scene) -> Vec<Unit> {
    let visible = |c: usize| scene.channels.get(c).is_some_and(|ch| ch.settings.visible);
    let into_output = match scene.mix {
        MixMode::Composite => Blend::ADD,
        MixMode::Layered | MixMode::Depth => Blend::OVER,
    };
    let same_layout = |cs: &[usize]| {
        cs.windows(2)
            .all(|w| scene.channels[w[0]].source.dims() == scene.channels[w[1]].source.dims())
    };
    let depth_unit = |cs: Vec<usize>| -> Vec<Unit> {
        if cs.is_empty() {
            return vec![];
        }
        if same_layout(&cs) {
            vec![Unit {
                kind: UnitKind::Depth(cs),
                into_output: Blend::OVER,
            }]
        } else {
            tracing::warn!("depth mixing needs channels of equal size; drawing them one by one");
            cs.into_iter()
                .map(|c| Unit {
                    kind: UnitKind::Single(c),
                    into_output,
                })
                .collect()
        }
    };
    if scene.mix == MixMode::Depth {
        let cs: Vec<usize> = scene
            .groups
            .iter()
            .filter(|g| g.visible)
            .flat_map(|g| g.channels.iter().copied())
            .filter(|&c| visible(c))
            .collect();
        return depth_unit(cs);
    }
    let mut units = Vec::new();
    for g in scene.groups.iter().rev().filter(|g| g.visible) {
        let cs: Vec<usize> = g.channels.iter().copied().filter(|&c| visible(c)).collect();
        if g.mix == MixMode::Depth {
            units.extend(depth_unit(cs));
        } else {
            units.extend(cs.into_iter().rev().map(|c| Unit {
                kind: UnitKind::Single(c),
                into_output,
            }));
        }
    }
    units
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ChannelSettings, Group, SceneChannel};
    use crate::volume::{Volume, Voxels};
    use std::sync::Arc;

    fn scene(n: usize) -> Scene {
        let chans = (0..n)
            .map(|i| SceneChannel {
                name: format!("c{i}"),
                source: Arc::new(
                    Volume::new("v", [4, 4, 4], Voxels::U8(vec![1; 64]))
                        .unwrap_or_else(|e| panic!("{e}")),
                ),
                settings: ChannelSettings::default(),
            })
            .collect();
        Scene::new(chans)
    }

    #[test]
    fn units_walk_layers_in_reverse() {
        let mut s = scene(3);
        let u = plan_units(&s);
        assert_eq!(
            u.iter().map(|u| u.kind.clone()).collect::<Vec<_>>(),
            vec![
                UnitKind::Single(2),
                UnitKind::Single(1),
                UnitKind::Single(0)
            ]
        );
        assert_eq!(u[0].into_output, Blend::ADD);
        s.channels[1].settings.visible = false;
        assert_eq!(plan_units(&s).len(), 2);
        s.mix = MixMode::Depth;
        let u = plan_units(&s);
        assert_eq!(u.len(), 1);
        assert_eq!(u[0].kind, UnitKind::Depth(vec![0, 2]));
        s.mix = MixMode::Layered;
        s.groups = vec![
            Group {
                name: "a".into(),
                channels: vec![0],
                mix: MixMode::Composite,
                tone: ToneMap::identity(),
                visible: true,
            },
            Group {
                name: "b".into(),
                channels: vec![1, 2],
                mix: MixMode::Depth,
                tone: ToneMap::identity(),
                visible: true,
            },
        ];
        s.channels[1].settings.visible = true;
        let u = plan_units(&s);
        assert_eq!(u[0].kind, UnitKind::Depth(vec![1, 2]));
        assert_eq!(u[1].kind, UnitKind::Single(0));
        assert_eq!(u[1].into_output, Blend::OVER);
    }

    #[test]
    fn representative_keys_are_distinct() {
        let keys = VolumeShaderKey::representative();
        let set: std::collections::HashSet<_> = keys.iter().collect();
        assert!(set.len() >= 20);
    }
}
