//! The data model: channels of voxels, their sample types and boxes. No GL, no CL, no imgui.

pub mod demo;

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
