//! Freehand segmentation: brush strokes on the view become a 3-D mask, as FluoRender 2.34 does
//! it (reference §4; `Selection/VolumeSelector.cpp`, `Graphics/SegShaderCode.h`).
//!
//! ## Pipeline
//!
//! ```text
//! stroke (pixels + pressure) ──► PaintBuffer (1.0 seed disc r1, 0.5 grow disc r2, MAX)   paint.rs
//!        │
//!        ▼  every voxel centre through the render's camera (Camera::pixel_from_voxel)
//! work box  = voxels whose projection can land in the painted pixels (PaintBoxes idea)  field.rs
//!        │
//!        ▼  init pass: seed test (≥ 0.95), transfer function §2.5 on the data,
//!        │  occlusion test (backward ray towards the eye, ≤ 256 steps, th = max(ini, 0.01))
//!        ▼  diffusion: u ← (1−g)·u + g·max₂₆(u), cull ≥ 0.45, ping-pong buffers          rust.rs / opencl.rs
//! Mask (u8, host-authoritative) + History (dirty-box deltas, undo/redo)                   history.rs
//! ```
//!
//! Both backends ([`Backend::Rust`], [`Backend::Opencl`] with `opencl/segment/brush.cl`)
//! evaluate the same formulas in f64 (the kernels use `double`, `FP_CONTRACT OFF`, and read
//! the data from a plain buffer instead of a CL image; the occlusion ray takes the nearest
//! voxel, as FluoRender binds the brick `GL_NEAREST` in `draw_mask`) — so on a device with
//! `cl_khr_fp64` the masks are identical; the tests compare them voxel for voxel. A device
//! without fp64 is refused with a message and the selector uses Rust.
//!
//! ## Deliberate differences from FluoRender (pitfalls of reference §12)
//!
//! * **Ping-pong** diffusion (each iteration reads the previous one), where FluoRender reads and
//!   writes the mask texture in place (§12.5, undefined order on a GPU).
//! * **No bricks**: the whole channel is one domain, so there are no seams and no border
//!   copying (§4.6 multi-brick continuity); the occlusion ray is marched through the whole
//!   volume, not stopped at a brick border (§12.6). The tests show a structure straddling
//!   where a brick border would be is selected as one piece.
//! * **Invert** does not exist in FluoRender: here it is `255 − mask` over the whole channel.
//! * The paint buffer is sampled at the pixel a voxel centre projects into (nearest).
//! * Stamp spacing is `max(r1·pressure·spacing, 0.5 px)`, since Diffuse mode has r1 = 0.
//!
//! ## Where the method fails (each case has a test in `tests/it/segment.rs`)
//!
//! * A stroke over empty space selects nothing (every seed fails the threshold).
//! * Threshold 0: `ini_thresh = 0`, and the scalar stop term is 1 for every voxel with any
//!   intensity, so the selection fills all non-zero data inside the outer disc (bounded by
//!   the disc and the iteration count). Threshold 1: nothing is above it; nothing is selected.
//! * `g ≈ 1` everywhere (a low threshold on data with a bright background) leaks through the
//!   whole grow disc: diffusion is confined only by the stroke's 0.5 region.
//! * Structures on volume borders: neighbours are clamped to the edge (as GL's clamp to
//!   edge), so the selection stops at the border without wrapping.
//! * A brush larger than the view: the paint buffer is clipped to the view; everything visible
//!   can be seeded; nothing outside the view is. Where the seed disc covers an occluder's
//!   silhouette rim, the rim is as dim as the hidden object behind it, a few hidden voxels pass
//!   the occlusion test and diffusion floods the hidden object from them (FluoRender does the
//!   same); a stroke inside the silhouette does not leak.
//! * A huge grow radius asks for `iter·(r2−r1)/200` passes (radii in brush units, truncated);
//!   at most [`MAX_ITERATIONS`] run.
//! * Strokes outside the view or the volume: no voxel projects there; the mask is unchanged
//!   and the dirty box is empty.

pub mod bench;
pub mod extract;
pub mod field;
pub mod history;
pub mod opencl;
pub mod paint;
pub mod rust;
pub mod script;
pub mod selector;
pub mod threshold;

pub use crate::compute::Backend;
pub use extract::{delete_selection, extract_selection};
pub use history::History;
pub use paint::{BrushUnits, PaintBuffer, Stroke, StrokePoint};
pub use selector::{Selector, StrokeReport, ViewSpec};

/// Errors of segmentation.
#[derive(Debug, thiserror::Error)]
pub enum SegmentError {
    /// The OpenCL backend failed (build, launch, or a missing capability).
    #[error("brush on OpenCL: {0}; run with --backend rust to use the Rust implementation")]
    Compute(#[from] crate::compute::ComputeError),
    /// The mask does not fit the channel.
    #[error("mask of {mask:?} voxels does not fit channel {channel:?} of {dims:?}: load a mask made for this channel")]
    MaskDims {
        /// Channel name.
        channel: String,
        /// Channel dims.
        dims: [u32; 3],
        /// Mask dims.
        mask: [u32; 3],
    },
    /// A parameter is out of range.
    #[error("brush parameter {name} = {value} is invalid: {why}")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        why: &'static str,
    },
    /// A stroke script could not be read or parsed.
    #[error("stroke script {path}: {message}; see README \"segment\" for the format")]
    Script {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Brush modes with FluoRender's numeric ids (`flrd::SelectMode`, §4.1).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum SelectMode {
    /// 1 "Isol.": clear the mask, then select.
    Isolate,
    /// 2 "Select": add to the mask (append).
    Select,
    /// 3 "Unsel.": erase inside the outer disc.
    Erase,
    /// 4 "Diff.": fine-tune — grow the existing mask inside the stroke.
    Diffuse,
    /// 5 (internal): threshold the whole channel.
    Flood,
    /// 6 "Clear": zero everything.
    Clear,
    /// 7 (internal): select all.
    All,
    /// 8 "Solid": everything under the inner disc, all depths, no threshold.
    Solid,
    /// 9 "Grow": seeds near the last point, growth without the stroke cull.
    Grow,
    /// Not in FluoRender: `255 − mask` everywhere.
    Invert,
}

impl SelectMode {
    /// FluoRender's id (`paint_mode`); `Invert` has none and reports 0.
    pub fn id(self) -> u32 {
        match self {
            SelectMode::Isolate => 1,
            SelectMode::Select => 2,
            SelectMode::Erase => 3,
            SelectMode::Diffuse => 4,
            SelectMode::Flood => 5,
            SelectMode::Clear => 6,
            SelectMode::All => 7,
            SelectMode::Solid => 8,
            SelectMode::Grow => 9,
            SelectMode::Invert => 0,
        }
    }

    /// Whether the mode has diffusion passes (§4.7: modes 1, 2, 3, 4, 9 and FluoRender's 10/11).
    pub fn diffuses(self) -> bool {
        matches!(
            self,
            SelectMode::Isolate
                | SelectMode::Select
                | SelectMode::Erase
                | SelectMode::Diffuse
                | SelectMode::Grow
        )
    }

    /// Default iteration count ("Grow Rate") of `brush_default/radius_settings` (§4.2).
    pub fn default_iterations(self) -> u32 {
        match self {
            SelectMode::Erase => 1,
            SelectMode::Diffuse => 30,
            SelectMode::Solid => 0,
            SelectMode::Grow => 3,
            _ => 10,
        }
    }

    /// Default (r1, r2) of `radius_settings` in brush units (type 2: 5/10; 3, 4, 8, 9: 10).
    pub fn default_radii(self) -> (f64, f64) {
        match self {
            SelectMode::Erase | SelectMode::Diffuse | SelectMode::Solid | SelectMode::Grow => {
                (10.0, 10.0)
            }
            _ => (5.0, 10.0),
        }
    }
}

/// The brush parameters of `brush_default` (§9.2) and the UI, before the derivation of §4.3.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct BrushParams {
    /// "Threshold" (`scl_translate`), normalized intensity (value / max_value). Default 0.
    pub threshold: f64,
    /// Explicit `ini_thresh` (> 0 overrides √threshold). Default 0.
    pub ini_thresh: f64,
    /// Explicit `scl_falloff` (> 0 overrides 0.008). Default 0.
    pub scl_falloff: f64,
    /// "Edge Detect" on: use `gm_falloff`. Default off.
    pub edge_detect: bool,
    /// `gm_falloff` when edge detect is on (UI value through `GM_2_ESTR`). Default 1.
    pub gm_falloff: f64,
    /// "Use size 2" (grow disc). Default on.
    pub use_size2: bool,
    /// Occlusion test ("hidden removal"). Default on.
    pub hidden_removal: bool,
    /// Stamp spacing as a fraction of r1 (default 0.1).
    pub spacing: f64,
    /// Apply pen pressure to radii and parameters. Default off (mouse).
    pub use_pressure: bool,
}

impl Default for BrushParams {
    fn default() -> Self {
        Self {
            threshold: 0.0,
            ini_thresh: 0.0,
            scl_falloff: 0.0,
            edge_detect: false,
            gm_falloff: 1.0,
            use_size2: true,
            hidden_removal: true,
            spacing: 0.1,
            use_pressure: false,
        }
    }
}

/// The shader parameters of §4.3 (`loc20`), derived from [`BrushParams`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DerivedParams {
    /// Seed threshold.
    pub ini_thresh: f64,
    /// Gradient falloff σ (≥ 1: no gradient term).
    pub gm_falloff: f64,
    /// Scalar falloff σ (0: hard cut at `scl_translate`).
    pub scl_falloff: f64,
    /// Scalar threshold.
    pub scl_translate: f64,
}

impl BrushParams {
    /// §4.3, with the pen's peak pressure applied when `use_pressure` (§4.2).
    pub fn derive(&self, peak_pressure: Option<f64>) -> DerivedParams {
        let mut scl_translate = self.threshold;
        let mut gm_falloff = if self.edge_detect {
            self.gm_falloff
        } else {
            1.0
        };
        if let (true, Some(p)) = (self.use_pressure, peak_pressure) {
            gm_falloff += p * 0.5;
            scl_translate = (scl_translate - p + 0.5).max(0.0);
        }
        let (ini_thresh, scl_falloff) = if self.use_size2 {
            (
                if self.ini_thresh > 0.0 {
                    self.ini_thresh
                } else {
                    scl_translate.max(0.0).sqrt()
                },
                if self.scl_falloff > 0.0 {
                    self.scl_falloff
                } else {
                    0.008
                },
            )
        } else {
            (scl_translate, 0.0)
        };
        DerivedParams {
            ini_thresh,
            gm_falloff,
            scl_falloff,
            scl_translate,
        }
    }
}

/// Most diffusion passes one stroke runs (FluoRender has no limit; a brush of 10⁶ pixels
/// would otherwise ask for 50 000 passes per unit of "Grow Rate").
pub const MAX_ITERATIONS: u32 = 1000;

/// FluoRender's iteration count (`VolumeSelector::Select`): `iter · max(1, (r2 − r1)/200)`
/// truncated to an integer (`m_iter` is an `int`), with r1, r2 the brush radii as set, in
/// brush units (`m_brush_radius1/2`: before pressure, the mode's radius rules and the
/// data-unit scaling); at most [`MAX_ITERATIONS`].
pub fn iterations(iter: u32, r1: f64, r2: f64) -> u32 {
    let f = ((r2 - r1) / 200.0).max(1.0);
    let n = iter as f64 * f;
    if n.is_nan() {
        return iter.min(MAX_ITERATIONS);
    }
    n.trunc().min(MAX_ITERATIONS as f64) as u32
}
