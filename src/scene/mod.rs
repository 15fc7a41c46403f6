//! The scene: channels with their render settings, groups, the view (mix mode, background,
//! camera, tone mapping). Plain data — no GL. The renderer reads it every frame.

pub mod camera;
pub mod settings;

pub use camera::Camera;
pub use settings::{ChannelSettings, ColorMode, MixMode, RenderMode, ToneMap};

use crate::volume::{SampleType, VoxelBox};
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
    /// Group-level 2-D adjustment (applied with the channels' in FluoRender 2.34's group sync;
    /// here: multiplied into each channel's, see `render`).
    pub tone: ToneMap,
    /// Whether it is drawn.
    pub visible: bool,
}

/// Depth attenuation ("fog", §2.8).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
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
}

impl Scene {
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
        }
    }
}
