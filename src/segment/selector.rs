//! The selection sequence (§4.7) on one channel: stroke → paint buffer → work box → init →
//! diffusion → mask, with undo/redo and the dirty box of each operation for display updates.

use super::field::{work_box, Field};
use super::history::{changed_box, sub_box, History};
use super::opencl::ClBrush;
use super::paint::{BrushUnits, PaintBuffer, Stroke};
use super::rust::{self as rust_backend, read_box, StageTimes};
use super::threshold::{self, AutoThreshold};
use super::{iterations, Backend, BrushParams, DerivedParams, SegmentError, SelectMode};
use crate::compute::ComputeContext;
use crate::scene::{Camera, ChannelSettings, SceneChannel};
use crate::volume::{Mask, Volume, VoxelBox};
use glam::{DVec3, DVec4};
use std::sync::Arc;
use std::time::Instant;

/// The view a stroke was drawn on: the render's camera and image size.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewSpec {
    /// The camera (as `render` builds it from the view flags).
    pub camera: Camera,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl ViewSpec {
    /// Pixels per world (data) unit — what FluoRender's data-unit brush sizes scale by.
    pub fn px_per_world(&self) -> f64 {
        self.height as f64 * self.camera.scale / (2.0 * self.camera.radius)
    }
}

/// What one stroke did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StrokeReport {
    /// Mode.
    pub mode: SelectMode,
    /// Backend that ran it.
    pub backend: Backend,
    /// Diffusion passes run.
    pub iterations: u32,
    /// Parameters used (threshold = `scl_translate`).
    pub params: DerivedParams,
    /// Voxels the passes were allowed to change.
    pub work_box: VoxelBox,
    /// Voxels that changed (tight box; empty if none) — push this box to the display.
    pub dirty_box: VoxelBox,
    /// Voxels selected (mask > 0) after the stroke.
    pub selected: usize,
    /// Milliseconds stamping the paint buffer and finding the work box.
    pub paint_ms: f64,
    /// Stage times.
    pub stages: StageTimes,
    /// Milliseconds for the whole stroke, history included.
    pub total_ms: f64,
}

/// Brush segmentation of one channel.
pub struct Selector {
    /// The channel's voxels (the brush needs all of them).
    pub volume: Arc<Volume>,
    /// Its render settings (the brush applies the same transfer function).
    pub settings: ChannelSettings,
    /// The mask (host-authoritative).
    pub mask: Mask,
    /// Undo/redo.
    pub history: History,
    /// Brush parameters.
    pub params: BrushParams,
    cl: Option<ClBrush>,
    head_threshold: Option<f64>,
}

impl Selector {
    /// A selector with an empty mask, Rust backend, default parameters.
    pub fn new(volume: Arc<Volume>, settings: ChannelSettings) -> Self {
        let mask = Mask::empty(volume.dims);
        Self {
            volume,
            settings,
            mask,
            history: History::default(),
            params: BrushParams::default(),
            cl: None,
            head_threshold: None,
        }
    }

    /// A selector for a scene channel: reads its whole voxel source once into a [`Volume`]
    /// (the brush needs every voxel; the renderer's sources may hold only boxes) and copies
    /// its render settings.
    pub fn for_channel(ch: &SceneChannel) -> Self {
        Self::new(Arc::new(ch.to_volume()), ch.settings.clone())
    }

    /// Runs the passes on OpenCL from now on (uploads the channel once).
    pub fn use_opencl(&mut self, cl: ComputeContext) -> Result<(), SegmentError> {
        self.cl = Some(ClBrush::new(cl, &self.volume)?);
        Ok(())
    }

    /// Back to the Rust backend.
    pub fn use_rust(&mut self) {
        self.cl = None;
    }

    /// The backend in use.
    pub fn backend(&self) -> Backend {
        if self.cl.is_some() {
            Backend::Opencl
        } else {
            Backend::Rust
        }
    }

    /// Replaces the mask (e.g. loaded from `.msk`); recorded in the history.
    pub fn set_mask(&mut self, m: Mask) -> Result<VoxelBox, SegmentError> {
        if m.dims != self.volume.dims || m.data.len() != self.mask.data.len() {
            return Err(SegmentError::MaskDims {
                channel: self.volume.name.clone(),
                dims: self.volume.dims,
                mask: m.dims,
            });
        }
        let whole = VoxelBox::whole(self.volume.dims);
        let before = std::mem::replace(&mut self.mask, m);
        let dirty = changed_box(&self.mask, &whole, &before.data);
        self.history
            .record(&self.mask, dirty, sub_box(&before.data, &whole, &dirty));
        Ok(dirty)
    }

    /// Undoes the last operation; the box to push to the display.
    pub fn undo(&mut self) -> Option<VoxelBox> {
        self.history.undo(&mut self.mask)
    }

    /// Redoes; the box to push to the display.
    pub fn redo(&mut self) -> Option<VoxelBox> {
        self.history.redo(&mut self.mask)
    }

    fn histogram(
        &self,
        bins: usize,
        scale: f64,
        mask: Option<&Mask>,
    ) -> Result<Vec<u64>, SegmentError> {
        match &self.cl {
            Some(cl) => cl.histogram(bins, scale, mask),
            None => Ok(rust_backend::histogram(&self.volume, bins, scale, mask)),
        }
    }

    /// FluoRender 2.34's automatic threshold of the whole channel (cached).
    pub fn head_threshold(&mut self) -> Result<f64, SegmentError> {
        if let Some(t) = self.head_threshold {
            return Ok(t);
        }
        let h = self.histogram(threshold::HEAD_BINS, self.volume.scalar_scale(), None)?;
        let t = threshold::head_rule(&h);
        self.head_threshold = Some(t);
        Ok(t)
    }

    /// The paper-era estimate for `stroke`: an init pass with threshold 0 into a scratch mask,
    /// the histogram of texture values under it, the peak scan; `est · scalar_scale`, halved
    /// when the stroke has more than 10 iterations. `None` when no bin qualifies.
    pub fn paper_threshold(
        &mut self,
        view: &ViewSpec,
        stroke: &Stroke,
    ) -> Result<Option<f64>, SegmentError> {
        let mut probe = stroke.clone();
        probe.mode = SelectMode::Select;
        let mut params = self.params;
        params.threshold = 0.0;
        params.ini_thresh = 0.0;
        let paint = self.paint(view, &probe, &params)?;
        let vol = self.volume.clone();
        let work = self.work_for(SelectMode::Select, view, &paint);
        let field = Field::new(
            &vol,
            &self.settings,
            &view.camera,
            &paint,
            SelectMode::Select,
            params.derive(None),
            params.hidden_removal,
            work,
        );
        let mut scratch = Mask::empty(vol.dims);
        rust_backend::run(&field, &mut scratch, 0, false);
        let bins = threshold::paper_bins(vol.voxels.sample_type());
        let h = self.histogram(bins, 1.0, Some(&scratch))?;
        Ok(threshold::paper_rule(&h).map(|est| {
            let t = est * vol.scalar_scale();
            if stroke.iterations > 10 {
                t / 2.0
            } else {
                t
            }
        }))
    }

    /// Picks the threshold by `rule` for `stroke` and stores it in [`Self::params`]; returns it.
    pub fn auto_threshold(
        &mut self,
        rule: AutoThreshold,
        view: &ViewSpec,
        stroke: &Stroke,
    ) -> Result<f64, SegmentError> {
        let t = match rule {
            AutoThreshold::Head => self.head_threshold()?,
            AutoThreshold::Paper => match self.paper_threshold(view, stroke)? {
                Some(t) => t,
                None => self.head_threshold()?,
            },
        };
        self.params.threshold = t;
        Ok(t)
    }

    fn paint(
        &self,
        view: &ViewSpec,
        stroke: &Stroke,
        params: &BrushParams,
    ) -> Result<PaintBuffer, SegmentError> {
        let px_per_unit = match stroke.units {
            BrushUnits::Screen => 1.0,
            BrushUnits::Data => view.px_per_world(),
        };
        let mut paint = PaintBuffer::new(view.width, view.height);
        paint.stamp_stroke(
            stroke,
            params.spacing,
            params.use_size2,
            params.use_pressure,
            px_per_unit,
        )?;
        Ok(paint)
    }

    fn work_for(&self, mode: SelectMode, view: &ViewSpec, paint: &PaintBuffer) -> VoxelBox {
        let dims = self.volume.dims;
        match mode {
            SelectMode::Clear
            | SelectMode::All
            | SelectMode::Invert
            | SelectMode::Flood
            | SelectMode::Grow => VoxelBox::whole(dims),
            _ => match paint.bounds(0.45) {
                None => VoxelBox::default(),
                Some(rect) => {
                    let m = view.camera.pixel_from_voxel(
                        dims,
                        self.volume.spacing,
                        self.settings.scaling,
                        view.width,
                        view.height,
                    );
                    work_box(dims, &m, rect)
                }
            },
        }
    }

    /// Applies one stroke (§4.7).
    pub fn apply(
        &mut self,
        view: &ViewSpec,
        stroke: &Stroke,
    ) -> Result<StrokeReport, SegmentError> {
        let t0 = Instant::now();
        let params = self.params;
        if !(params.threshold.is_finite()) {
            return Err(SegmentError::Parameter {
                name: "threshold",
                value: params.threshold,
                why: "must be a finite number (normalized intensity, 0..1)",
            });
        }
        let paint = self.paint(view, stroke, &params)?;
        let peak = stroke
            .points
            .iter()
            .map(|p| p.pressure)
            .fold(None, |a: Option<f64>, p| Some(a.map_or(p, |a| a.max(p))));
        let derived = params.derive(peak);
        let mode = stroke.mode;
        let dims = self.volume.dims;
        let work = self.work_for(mode, view, &paint);
        // Isolate clears the whole mask first: the touched box includes the old selection.
        let mut touched = work;
        if mode == SelectMode::Isolate {
            let old = changed_box(
                &self.mask,
                &VoxelBox::whole(dims),
                &vec![0; self.mask.data.len()],
            );
            touched = touched.union(&old);
        }
        let before = read_box(&self.mask, &touched);
        if mode == SelectMode::Isolate {
            self.mask.data.iter_mut().for_each(|v| *v = 0);
        }
        let vol = self.volume.clone();
        let mut field = Field::new(
            &vol,
            &self.settings,
            &view.camera,
            &paint,
            mode,
            derived,
            params.hidden_removal,
            work,
        );
        if mode == SelectMode::Grow {
            if let Some(last) = stroke.points.last() {
                let zoom_data = view.px_per_world() * vol.spacing[0];
                field.grow_point = Some(([last.x, last.y], zoom_data * 0.6));
            }
            field.grow_dir = grow_direction(view, &vol, self.settings.scaling, stroke);
        }
        let paint_ms = t0.elapsed().as_secs_f64() * 1e3;
        let iters = if mode.diffuses() {
            // The radii as set, in brush units (FluoRender's `m_brush_radius2 − radius1`).
            iterations(stroke.iterations, stroke.r1, stroke.r2)
        } else {
            0
        };
        let stages = match &self.cl {
            Some(cl) => cl.run(&field, &mut self.mask, iters, mode.diffuses())?,
            None => rust_backend::run(&field, &mut self.mask, iters, mode.diffuses()),
        };
        let dirty = changed_box(&self.mask, &touched, &before);
        self.history
            .record(&self.mask, dirty, sub_box(&before, &touched, &dirty));
        let selected = self.mask.selected();
        Ok(StrokeReport {
            mode,
            backend: self.backend(),
            iterations: iters,
            params: derived,
            work_box: work,
            dirty_box: dirty,
            selected,
            paint_ms,
            stages,
            total_ms: t0.elapsed().as_secs_f64() * 1e3,
        })
    }
}

/// Grow's neighbour constraint: the last mouse movement, unprojected to voxel index space.
fn grow_direction(
    view: &ViewSpec,
    vol: &Volume,
    scaling: [f64; 3],
    stroke: &Stroke,
) -> Option<[f64; 3]> {
    let n = stroke.points.len();
    if n < 2 {
        return None;
    }
    let (a, b) = (stroke.points[n - 2], stroke.points[n - 1]);
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    if dx == 0.0 && dy == 0.0 {
        return None;
    }
    let mv = view.camera.view() * view.camera.model(vol.dims, vol.spacing, scaling);
    let d = mv.inverse() * DVec4::new(dx, -dy, 0.0, 0.0);
    let v = DVec3::new(
        d.x * vol.dims[0] as f64,
        d.y * vol.dims[1] as f64,
        d.z * vol.dims[2] as f64,
    )
    .normalize_or_zero();
    if v == DVec3::ZERO {
        None
    } else {
        Some(v.to_array())
    }
}

/// The whole voxel source of a scene channel as a [`Volume`] (name, dims, spacing, max_value):
/// [`SceneChannel::to_volume`].
pub fn volume_of(ch: &SceneChannel) -> Volume {
    ch.to_volume()
}
