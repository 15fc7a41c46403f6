//! The scene: channels with their render settings, groups, the view (mix mode, background,
//! camera, tone mapping, fog), masks and component labels. Plain data — no GL. The renderer
//! reads it every frame; the app, projects and the command line write it.
//!
//! ## What lives where
//!
//! ```text
//! Scene { channels: [SceneChannel { name, source: Arc<dyn VoxelSource>, settings }],
//!         groups, mix, background, camera, tone, fog, masks, labels }            mod.rs
//!   VoxelSource: dims, sample type, max_value, spacing, read_box(box) — a Volume, a demo
//!                channel, a lazily read file channel (io::scene_source), t − 1 for 4-D
//!   ChannelSettings (§2.5 transfer function, colour modes, colormaps, clipping…)  settings.rs
//!   Range: the valid values of a setting, the one check everyone calls             range.rs
//!   Camera: FluoRender's orbit camera, model/view/projection, pixel_from_voxel     camera.rs
//! ```
//!
//! [`Scene::from_files`] (in [`crate::io::scene_source`]) builds a scene of files,
//! [`Scene::demo`] of the embedded atlas; [`SceneChannel::to_volume`] reads a whole channel
//! for the brush, the analysis jobs and project saves.
//!
//! ## Deliberate differences from FluoRender
//!
//! * A channel's voxels are a source read by boxes, so the renderer never needs the whole
//!   volume in memory (the demo holds only each channel's occupied box).
//! * A value outside its [`range::Range`] is refused or clamped by the model, not by each
//!   widget, flag or file reader.
//!
//! ## Where it fails (each case has a test)
//!
//! * A mask history longer than 64 edits: the renderer uploads the whole mask instead of the
//!   changed boxes (`mask_tests::dirty_boxes_accumulate_and_expire`).
//! * A gamma that is not positive, a colormap id past 8: refused (`range::tests`).

pub mod camera;
pub mod range;
pub mod settings;

pub use camera::Camera;
pub use settings::{ChannelSettings, ColorMode, MixMode, RenderMode, ToneMap};

use crate::volume::{Mask, SampleType, Volume, VoxelBox, Voxels};
use std::collections::HashMap;
use std::sync::Arc;

/// Where a channel's voxels come from. The renderer asks for one brick box at a time, so a
/// source need not hold the whole volume (the demo holds only each channel's occupied box;
/// file sources can read lazily).
pub trait VoxelSource: Send + Sync {
    /// Size in voxels.
    fn dims(&self) -> [u32; 3];
    /// Sample type of the bytes `read_box` writes.
    fn sample_type(&self) -> SampleType;
    /// FluoRender's `max_value` (see [`crate::volume::Volume::max_value`]).
    fn max_value(&self) -> f64;
    /// Voxel spacing (x, y, z).
    fn spacing(&self) -> [f64; 3];
    /// Writes the voxels of `b` (x fastest, native-endian samples) into `out`, which holds
    /// exactly `b.voxel_count() * sample_type().bytes()` bytes.
    fn read_box(&self, b: &VoxelBox, out: &mut [u8]);
    /// `Some(true)` when the box is known to hold only zeros without reading it.
    fn box_is_empty(&self, _b: &VoxelBox) -> Option<bool> {
        None
    }
    /// The same channel at the previous time point (t − 1), for the intensity-delta and speed
    /// colormap projections (10, 11). `None` when there is none (t = 0 or a single time point):
    /// the renderer then uses the current time point itself, as FluoRender's
    /// `CacheQueue::get_offset` clamps `t − 1` to 0 (Δ = 0, speed 0). The same `Arc` should
    /// come back on every call.
    fn previous_time(&self) -> Option<Arc<dyn VoxelSource>> {
        None
    }
}

/// A source with an explicit previous time point: delegates everything to `current` and
/// answers [`VoxelSource::previous_time`] with `previous`.
pub struct TimeStep {
    /// The voxels at time t.
    pub current: Arc<dyn VoxelSource>,
    /// The voxels at time t − 1 (same dims and sample type).
    pub previous: Option<Arc<dyn VoxelSource>>,
}

impl VoxelSource for TimeStep {
    fn dims(&self) -> [u32; 3] {
        self.current.dims()
    }
    fn sample_type(&self) -> SampleType {
        self.current.sample_type()
    }
    fn max_value(&self) -> f64 {
        self.current.max_value()
    }
    fn spacing(&self) -> [f64; 3] {
        self.current.spacing()
    }
    fn read_box(&self, b: &VoxelBox, out: &mut [u8]) {
        self.current.read_box(b, out)
    }
    fn box_is_empty(&self, b: &VoxelBox) -> Option<bool> {
        self.current.box_is_empty(b)
    }
    fn previous_time(&self) -> Option<Arc<dyn VoxelSource>> {
        self.previous.clone()
    }
}

impl VoxelSource for crate::volume::Volume {
    fn dims(&self) -> [u32; 3] {
        self.dims
    }
    fn sample_type(&self) -> SampleType {
        self.voxels.sample_type()
    }
    fn max_value(&self) -> f64 {
        self.max_value
    }
    fn spacing(&self) -> [f64; 3] {
        self.spacing
    }
    fn read_box(&self, b: &VoxelBox, out: &mut [u8]) {
        let bpp = self.voxels.sample_type().bytes();
        let row = b.size[0] as usize;
        let mut o = 0;
        for z in b.offset[2]..b.offset[2] + b.size[2] {
            for y in b.offset[1]..b.offset[1] + b.size[1] {
                let start = self.index(b.offset[0], y, z);
                match &self.voxels {
                    crate::volume::Voxels::U8(v) => {
                        out[o..o + row].copy_from_slice(&v[start..start + row])
                    }
                    crate::volume::Voxels::U16(v) => {
                        for (k, s) in v[start..start + row].iter().enumerate() {
                            out[o + 2 * k..o + 2 * k + 2].copy_from_slice(&s.to_ne_bytes());
                        }
                    }
                    crate::volume::Voxels::F32(v) => {
                        for (k, s) in v[start..start + row].iter().enumerate() {
                            out[o + 4 * k..o + 4 * k + 4].copy_from_slice(&s.to_ne_bytes());
                        }
                    }
                }
                o += row * bpp;
            }
        }
    }
}

impl VoxelSource for crate::volume::demo::DemoChannelSource {
    fn dims(&self) -> [u32; 3] {
        self.dims
    }
    fn sample_type(&self) -> SampleType {
        SampleType::U8
    }
    fn max_value(&self) -> f64 {
        255.0
    }
    fn spacing(&self) -> [f64; 3] {
        [1.0; 3]
    }
    fn read_box(&self, b: &VoxelBox, out: &mut [u8]) {
        self.read_box_u8(b, out);
    }
    fn box_is_empty(&self, b: &VoxelBox) -> Option<bool> {
        Some(!self.overlaps(b))
    }
}

/// A channel's selection mask as the view shows it, with the boxes changed by each edit so the
/// renderer can push only those to the GPU (the mask itself lives here, on the host).
#[derive(Clone, Debug)]
pub struct ChannelMask {
    /// The mask (same dims as the channel).
    pub mask: Arc<Mask>,
    /// Bumped by every edit.
    pub revision: u64,
    /// (revision, box changed by it), oldest first; older entries may be dropped, in which case
    /// the renderer uploads the whole mask.
    pub changes: Vec<(u64, VoxelBox)>,
}

impl ChannelMask {
    /// A freshly loaded mask (revision 1, everything changed).
    pub fn new(mask: Mask) -> Self {
        let whole = VoxelBox::whole(mask.dims);
        Self {
            mask: Arc::new(mask),
            revision: 1,
            changes: vec![(1, whole)],
        }
    }

    /// Replaces the mask after an edit that touched `dirty`.
    pub fn update(&mut self, mask: Arc<Mask>, dirty: VoxelBox) {
        self.revision += 1;
        self.mask = mask;
        self.changes.push((self.revision, dirty));
        if self.changes.len() > 64 {
            self.changes.remove(0);
        }
    }

    /// The box to upload to bring a copy at `have` up to date: `None` = nothing changed,
    /// `Some(whole)` when the history no longer reaches back that far.
    pub fn dirty_since(&self, have: u64) -> Option<VoxelBox> {
        if have >= self.revision {
            return None;
        }
        let oldest = self.changes.first().map(|c| c.0).unwrap_or(u64::MAX);
        if have + 1 < oldest {
            return Some(VoxelBox::whole(self.mask.dims));
        }
        Some(
            self.changes
                .iter()
                .filter(|c| c.0 > have)
                .fold(VoxelBox::default(), |acc, c| acc.union(&c.1)),
        )
    }
}

/// One channel of the scene.
#[derive(Clone)]
pub struct SceneChannel {
    /// Display name.
    pub name: String,
    /// Its voxels.
    pub source: Arc<dyn VoxelSource>,
    /// How it is drawn.
    pub settings: ChannelSettings,
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod mask_tests {
    use super::*;

    #[test]
    fn dirty_boxes_accumulate_and_expire() {
        let mut m = ChannelMask::new(Mask::empty([10, 10, 10]));
        assert_eq!(m.dirty_since(0), Some(VoxelBox::whole([10, 10, 10])));
        assert_eq!(m.dirty_since(1), None);
        let a = VoxelBox::new([1, 1, 1], [2, 2, 2]);
        let b = VoxelBox::new([5, 5, 5], [1, 1, 1]);
        m.update(m.mask.clone(), a);
        m.update(m.mask.clone(), b);
        assert_eq!(m.dirty_since(2), Some(b));
        assert_eq!(m.dirty_since(1), Some(a.union(&b)));
        for _ in 0..100 {
            m.update(m.mask.clone(), b);
        }
        assert_eq!(
            m.dirty_since(2),
            Some(VoxelBox::whole([10, 10, 10])),
            "history expired"
        );
    }
}

impl SceneChannel {
    /// The channel's voxels at t − 1 when its colormap needs them (projections 10, 11 in a
    /// colormap colour mode or colormapped MIP): the previous time point, or the current one
    /// when there is none (FluoRender clamps t − 1 to 0).
    pub fn previous_time_source(&self) -> Option<Arc<dyn VoxelSource>> {
        let s = &self.settings;
        let cmap = s.main_mode == ColorMode::Colormap || s.mask_mode == ColorMode::Colormap;
        if !(cmap && matches!(s.colormap_proj, 10 | 11)) {
            return None;
        }
        Some(
            self.source
                .previous_time()
                .filter(|p| {
                    p.dims() == self.source.dims() && p.sample_type() == self.source.sample_type()
                })
                .unwrap_or_else(|| self.source.clone()),
        )
    }

    /// Displayed voxel size: the source's spacing times the display `scaling`.
    pub fn display_spacing(&self) -> [f64; 3] {
        camera::display_spacing(self.source.spacing(), self.settings.scaling)
    }

    /// The whole voxel source as a [`Volume`] (the channel's name, the source's dims, spacing
    /// and `max_value`): what the brush, the analysis jobs and project saves need, since a
    /// source may hold only boxes. A box the source knows to be empty is not read.
    pub fn to_volume(&self) -> Volume {
        let src = &self.source;
        let dims = src.dims();
        let whole = VoxelBox::whole(dims);
        let st = src.sample_type();
        let mut bytes = vec![0u8; whole.voxel_count() * st.bytes()];
        if src.box_is_empty(&whole) != Some(true) {
            src.read_box(&whole, &mut bytes);
        }
        let voxels = match st {
            SampleType::U8 => Voxels::U8(bytes),
            SampleType::U16 => Voxels::U16(
                bytes
                    .chunks_exact(2)
                    .map(|b| u16::from_ne_bytes([b[0], b[1]]))
                    .collect(),
            ),
            SampleType::F32 => Voxels::F32(
                bytes
                    .chunks_exact(4)
                    .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
                    .collect(),
            ),
        };
        Volume {
            name: self.name.clone(),
            dims,
            spacing: src.spacing(),
            unit: String::new(),
            voxels,
            max_value: src.max_value(),
        }
    }
}

impl std::fmt::Debug for SceneChannel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneChannel")
            .field("name", &self.name)
            .field("dims", &self.source.dims())
            .field("settings", &self.settings)
            .finish()
    }
}

/// A group of channels (FluoRender's volume group) with its own mix mode and tone mapping.
#[derive(Clone, Debug)]
pub struct Group {
    /// Display name.
    pub name: String,
    /// Indices into [`Scene::channels`], in list order.
    pub channels: Vec<usize>,
    /// How its channels combine.
    pub mix: MixMode,
    /// Group-level 2-D adjustment. As in FluoRender 2.34, setting a group's gamma, brightness or
    /// equalization sets it on every channel of the group ([`Scene::set_group_tone`]); the
    /// renderer reads the channels'. A depth-mixed group is adjusted once, with its first
    /// channel's values (§2.13).
    pub tone: ToneMap,
    /// Whether it is drawn.
    pub visible: bool,
}

/// Depth attenuation ("fog", §2.8).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fog {
    /// On or off (view default off).
    pub enabled: bool,
    /// Strength (default 0.5).
    pub intensity: f64,
}

impl Default for Fog {
    fn default() -> Self {
        Self {
            enabled: false,
            intensity: 0.5,
        }
    }
}

/// The whole scene as a view shows it.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Every channel.
    pub channels: Vec<SceneChannel>,
    /// Groups in layer-list order (FluoRender draws the list in reverse).
    pub groups: Vec<Group>,
    /// View-level mix mode (default composite).
    pub mix: MixMode,
    /// Background colour (default black).
    pub background: [f64; 3],
    /// The camera.
    pub camera: Camera,
    /// View-level tone mapping (`outadj_default`).
    pub tone: ToneMap,
    /// Depth attenuation.
    pub fog: Fog,
    /// Selection masks by channel index (shown with the channel's mask colour mode).
    pub masks: HashMap<usize, ChannelMask>,
    /// Component labels by channel index (shown when a colour mode is `Component`).
    pub labels: HashMap<usize, Arc<crate::volume::LabelVolume>>,
}

impl Scene {
    /// Sets group `g`'s 2-D adjustment and, as FluoRender syncs it, every channel's in the group.
    pub fn set_group_tone(&mut self, g: usize, tone: ToneMap) {
        if let Some(group) = self.groups.get_mut(g) {
            group.tone = tone;
            for &c in &group.channels {
                if let Some(ch) = self.channels.get_mut(c) {
                    ch.settings.tone = tone;
                }
            }
        }
    }

    /// The embedded demo atlas as a scene: one channel per clonal unit, each its own colour,
    /// composite mixing, looked at from the default camera.
    pub fn demo(atlas: &crate::volume::demo::DemoAtlas) -> Self {
        let channels = (0..atlas.channels)
            .map(|i| {
                let ch = atlas.channel(i);
                let color = ch.color.map(f64::from);
                SceneChannel {
                    name: ch.name.clone(),
                    source: Arc::new(ch),
                    settings: ChannelSettings::with_color(color),
                }
            })
            .collect();
        Self::new(channels)
    }

    /// A scene with every channel in one group, composite mixing, default camera fitted to the
    /// first channel's physical size.
    pub fn new(channels: Vec<SceneChannel>) -> Self {
        let camera = match channels.first() {
            Some(c) => Camera::fit(c.source.dims(), c.source.spacing()),
            None => Camera::fit([1, 1, 1], [1.0; 3]),
        };
        let groups = vec![Group {
            name: "Group 1".into(),
            channels: (0..channels.len()).collect(),
            mix: MixMode::Composite,
            tone: ToneMap::identity(),
            visible: true,
        }];
        Self {
            channels,
            groups,
            mix: MixMode::Composite,
            background: [0.0; 3],
            camera,
            tone: ToneMap::default(),
            fog: Fog::default(),
            masks: HashMap::new(),
            labels: HashMap::new(),
        }
    }
}
