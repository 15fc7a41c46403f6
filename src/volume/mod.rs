//! The data model: channels of voxels, their sample types and boxes. No GL, no CL, no imgui.
//!
//! A [`Volume`] is one channel at one time point, as FluoRender's `VolumeData` holds it:
//! dims, spacing with unit, samples (u8 / u16 / f32 — float stays float), `max_value` and the
//! derived `scalar_scale` that maps stored values to the normalized intensities every
//! threshold, offset and brush parameter is expressed in.
//!
//! ## What lives where
//!
//! ```text
//! DatasetInfo / ChannelInfo: what a file's headers say (no voxels)   dataset.rs  ◄─ io::open
//!        │ io::Dataset::load(c, t)
//!        ▼
//! Volume { dims, spacing, unit, Voxels::U8 | U16 | F32, max_value }   mod.rs      ─► scene
//!   normalized(i) = stored value · scalar_scale (1, 65535/max, 1/max) / type range
//!   ├─ bricks overlapping by one voxel (FluoRender's Texture::build_bricks)  brick.rs ─► render
//!   ├─ Histogram over the value range                                     histogram.rs
//!   └─ Mask (u8, a selection), LabelVolume (u32 component ids)            mod.rs
//! DemoAtlas: the procedural many-channel brain, one channel at a time    demo.rs
//! ```
//!
//! ## Deliberate differences from FluoRender
//!
//! * Float channels stay float (FluoRender converts them to 16-bit): `max_value` is the
//!   scanned maximum and `scalar_scale` 1/max.
//! * Volumes are values shared by `Arc`: filters and extraction make new ones.
//!
//! ## Where it fails (each case has a test)
//!
//! * Samples that do not fill the dims are refused ([`VolumeError::WrongLength`],
//!   `volume_tests::scalar_scale_follows_fluorender`).
//! * A float channel with nothing above 0 gets `max_value` 1, so its scale stays finite
//!   (`volume_tests::an_empty_float_channel_has_max_value_1`).
//! * A volume smaller than the brick size is one brick (`brick::tests`).

pub mod brick;
pub mod color;
pub mod dataset;
pub mod demo;
pub mod histogram;

pub use dataset::{ChannelInfo, DatasetInfo};

use serde::Serialize;

/// How a channel stores a voxel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SampleType {
    /// Unsigned 8-bit.
    U8,
    /// Unsigned 16-bit.
    U16,
    /// 32-bit float (kept float; FluoRender converts it to 16-bit).
    F32,
}

impl SampleType {
    /// Bytes per voxel.
    pub fn bytes(self) -> usize {
        match self {
            SampleType::U8 => 1,
            SampleType::U16 => 2,
            SampleType::F32 => 4,
        }
    }
}

/// An axis-aligned box of voxels: `offset` .. `offset + size` (exclusive).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize)]
pub struct VoxelBox {
    /// First voxel (x, y, z).
    pub offset: [u32; 3],
    /// Extent in voxels.
    pub size: [u32; 3],
}

impl VoxelBox {
    /// The box covering a whole volume of `dims`.
    pub fn whole(dims: [u32; 3]) -> Self {
        Self {
            offset: [0; 3],
            size: dims,
        }
    }

    /// A box from offset and size.
    pub fn new(offset: [u32; 3], size: [u32; 3]) -> Self {
        Self { offset, size }
    }

    /// Whether it holds no voxel.
    pub fn is_empty(&self) -> bool {
        self.size.contains(&0)
    }

    /// Number of voxels.
    pub fn voxel_count(&self) -> usize {
        self.size.iter().map(|&s| s as usize).product()
    }

    /// Whether the box lies inside a volume of `dims`.
    pub fn fits_in(&self, dims: [u32; 3]) -> bool {
        (0..3).all(|a| self.offset[a] as u64 + self.size[a] as u64 <= dims[a] as u64)
    }

    /// Linear index (x fastest) of the box's first voxel in a volume of `dims`.
    pub fn linear_start(&self, dims: [u32; 3]) -> usize {
        (self.offset[2] as usize * dims[1] as usize + self.offset[1] as usize) * dims[0] as usize
            + self.offset[0] as usize
    }

    /// The smallest box holding both (an empty box is the identity).
    pub fn union(&self, other: &VoxelBox) -> VoxelBox {
        if self.is_empty() {
            return *other;
        }
        if other.is_empty() {
            return *self;
        }
        let mut offset = [0; 3];
        let mut size = [0; 3];
        for a in 0..3 {
            let lo = self.offset[a].min(other.offset[a]);
            let hi = (self.offset[a] + self.size[a]).max(other.offset[a] + other.size[a]);
            offset[a] = lo;
            size[a] = hi - lo;
        }
        VoxelBox { offset, size }
    }
}

/// Voxel storage of one channel at one time point, x fastest, then y, then z.
#[derive(Clone, Debug, PartialEq)]
pub enum Voxels {
    /// 8-bit samples.
    U8(Vec<u8>),
    /// 16-bit samples.
    U16(Vec<u16>),
    /// Float samples.
    F32(Vec<f32>),
}

impl Voxels {
    /// The sample type.
    pub fn sample_type(&self) -> SampleType {
        match self {
            Voxels::U8(_) => SampleType::U8,
            Voxels::U16(_) => SampleType::U16,
            Voxels::F32(_) => SampleType::F32,
        }
    }

    /// Number of voxels.
    pub fn len(&self) -> usize {
        match self {
            Voxels::U8(v) => v.len(),
            Voxels::U16(v) => v.len(),
            Voxels::F32(v) => v.len(),
        }
    }

    /// Whether there are no voxels.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The samples as native-endian bytes (for GL/CL uploads).
    pub fn as_bytes(&self) -> std::borrow::Cow<'_, [u8]> {
        match self {
            Voxels::U8(v) => std::borrow::Cow::Borrowed(v.as_slice()),
            Voxels::U16(v) => {
                std::borrow::Cow::Owned(v.iter().flat_map(|x| x.to_ne_bytes()).collect())
            }
            Voxels::F32(v) => {
                std::borrow::Cow::Owned(v.iter().flat_map(|x| x.to_ne_bytes()).collect())
            }
        }
    }
}

/// Errors building a volume.
#[derive(Debug, thiserror::Error)]
pub enum VolumeError {
    /// The voxel count does not match the dims.
    #[error("volume {name:?}: {got} voxels for dims {dims:?} (need {want})")]
    WrongLength {
        /// Volume name.
        name: String,
        /// Dims given.
        dims: [u32; 3],
        /// Voxels given.
        got: usize,
        /// Voxels needed.
        want: usize,
    },
}

/// One channel at one time point.
#[derive(Clone, Debug, PartialEq)]
pub struct Volume {
    /// Display name (FluoRender's volume name, e.g. `zf_ch01.tif` or `<name>_EXTRACTED`).
    pub name: String,
    /// Size in voxels (x, y, z).
    pub dims: [u32; 3],
    /// Voxel spacing (x, y, z) in `unit`.
    pub spacing: [f64; 3],
    /// Unit of `spacing` (e.g. `µm`; empty when unknown).
    pub unit: String,
    /// The samples, x fastest, then y, then z.
    pub voxels: Voxels,
    /// FluoRender's `max_value`: 255 for 8-bit; for 16-bit the ImageJ `max=` or the scanned
    /// maximum; for float the scanned maximum (1 when the data has none above 0).
    pub max_value: f64,
}

impl Volume {
    /// A volume whose `max_value` is derived from the samples (see the field).
    pub fn new(
        name: impl Into<String>,
        dims: [u32; 3],
        voxels: Voxels,
    ) -> Result<Self, VolumeError> {
        let name = name.into();
        let want = dims.iter().map(|&d| d as usize).product::<usize>();
        if voxels.len() != want {
            return Err(VolumeError::WrongLength {
                name,
                dims,
                got: voxels.len(),
                want,
            });
        }
        let max_value = default_max_value(&voxels);
        Ok(Self {
            name,
            dims,
            spacing: [1.0; 3],
            unit: String::new(),
            voxels,
            max_value,
        })
    }

    /// Number of voxels.
    pub fn voxel_count(&self) -> usize {
        self.dims.iter().map(|&d| d as usize).product()
    }

    /// Linear index of voxel (x, y, z).
    pub fn index(&self, x: u32, y: u32, z: u32) -> usize {
        (z as usize * self.dims[1] as usize + y as usize) * self.dims[0] as usize + x as usize
    }

    /// The stored value at linear index `i`, as f64.
    pub fn raw(&self, i: usize) -> f64 {
        match &self.voxels {
            Voxels::U8(v) => v[i] as f64,
            Voxels::U16(v) => v[i] as f64,
            Voxels::F32(v) => v[i] as f64,
        }
    }

    /// The value GL/CL see when sampling the texture: integer types normalized by their type
    /// range (R8/R16 UNORM: raw/255, raw/65535), float as stored (R32F).
    pub fn texture_value(&self, i: usize) -> f64 {
        match &self.voxels {
            Voxels::U8(v) => v[i] as f64 / 255.0,
            Voxels::U16(v) => v[i] as f64 / 65535.0,
            Voxels::F32(v) => v[i] as f64,
        }
    }

    /// FluoRender's `scalar_scale`: what the shader multiplies a texture value by to get the
    /// normalized intensity. 8-bit: 1; 16-bit: 65535 / max_value; float: 1 / max_value.
    pub fn scalar_scale(&self) -> f64 {
        match self.voxels.sample_type() {
            SampleType::U8 => 1.0,
            SampleType::U16 => 65535.0 / self.max_value.max(1.0),
            SampleType::F32 => {
                1.0 / if self.max_value > 0.0 {
                    self.max_value
                } else {
                    1.0
                }
            }
        }
    }

    /// Normalized intensity at linear index `i`: `texture_value · scalar_scale` (1.0 = max_value).
    pub fn normalized(&self, i: usize) -> f64 {
        self.texture_value(i) * self.scalar_scale()
    }
}

/// `max_value` as FluoRender derives it when a file gives none.
pub fn default_max_value(voxels: &Voxels) -> f64 {
    use rayon::prelude::*;
    // Scanned in parallel: a load of a 16-bit channel is otherwise dominated by this scan.
    const CHUNK: usize = 1 << 16;
    match voxels {
        Voxels::U8(_) => 255.0,
        Voxels::U16(v) => v
            .par_chunks(CHUNK)
            .map(|c| c.iter().copied().max().unwrap_or(0))
            .max()
            .unwrap_or(0)
            .max(1) as f64,
        Voxels::F32(v) => {
            let m = v
                .par_chunks(CHUNK)
                .map(|c| {
                    c.iter()
                        .copied()
                        .filter(|x| x.is_finite())
                        .fold(0.0f32, f32::max)
                })
                .reduce(|| 0.0f32, f32::max);
            if m > 0.0 {
                m as f64
            } else {
                1.0
            }
        }
    }
}

/// An 8-bit test volume named `t` of `dims` whose voxel (x, y, z) is `f(x, y, z)`.
#[cfg(test)]
pub(crate) fn test_volume_u8(dims: [u32; 3], f: impl Fn(u32, u32, u32) -> u8) -> Volume {
    let mut v = Vec::new();
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                v.push(f(x, y, z));
            }
        }
    }
    Volume {
        name: "t".into(),
        dims,
        spacing: [1.0; 3],
        unit: String::new(),
        voxels: Voxels::U8(v),
        max_value: 255.0,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod volume_tests {
    use super::*;

    #[test]
    fn scalar_scale_follows_fluorender() {
        let v8 = Volume::new("a", [2, 1, 1], Voxels::U8(vec![0, 255])).unwrap();
        assert_eq!(v8.scalar_scale(), 1.0);
        assert_eq!(v8.normalized(1), 1.0);
        // 12-bit data in 16-bit samples: max 4095 maps to 1.0.
        let v16 = Volume::new("b", [2, 1, 1], Voxels::U16(vec![0, 4095])).unwrap();
        assert_eq!(v16.max_value, 4095.0);
        assert!((v16.normalized(1) - 1.0).abs() < 1e-12);
        let vf = Volume::new("c", [2, 1, 1], Voxels::F32(vec![0.5, 2.0])).unwrap();
        assert_eq!(vf.normalized(0), 0.25);
        assert!(Volume::new("d", [3, 1, 1], Voxels::U8(vec![0])).is_err());
    }

    #[test]
    fn an_empty_float_channel_has_max_value_1() {
        let v = Volume::new("e", [3, 1, 1], Voxels::F32(vec![0.0, -2.0, f32::NAN])).unwrap();
        assert_eq!(v.max_value, 1.0);
        assert!(v.scalar_scale().is_finite());
    }
}

/// A selection mask of one channel: 8 bits per voxel (FluoRender's `.msk`); values are
/// fractional (diffusion produces them), `> 0` counts as selected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mask {
    /// Size in voxels, the same as its channel.
    pub dims: [u32; 3],
    /// 0..=255 per voxel, x fastest.
    pub data: Vec<u8>,
}

impl Mask {
    /// An empty (all-zero) mask.
    pub fn empty(dims: [u32; 3]) -> Self {
        Self {
            dims,
            data: vec![0; dims.iter().map(|&d| d as usize).product()],
        }
    }

    /// Number of selected (non-zero) voxels.
    pub fn selected(&self) -> usize {
        self.data.iter().filter(|&&v| v > 0).count()
    }
}

/// A component label volume: 32-bit ids per voxel, 0 = background (FluoRender's `.lbl`).
#[derive(Clone, Debug, PartialEq)]
pub struct LabelVolume {
    /// Size in voxels.
    pub dims: [u32; 3],
    /// Voxel spacing (x, y, z).
    pub spacing: [f64; 3],
    /// Ids, x fastest.
    pub labels: Vec<u32>,
}
