//! The brick texture pool (FluoRender `TextureRenderer::tex_pool_`): brick textures uploaded on
//! first use, kept under a GPU memory budget; when a new brick does not fit, the bricks
//! farthest from it are evicted (`check_swap_memory`). Hidden channels are evicted whole.
//! A brick's previous time point (t − 1, for the intensity-delta and speed colormaps) is a
//! texture of its own under the same budget; neither time point of the brick being loaded is
//! evicted to make room for the other (the budget may then be exceeded by that one brick).

use crate::gpu::{GpuContext, GpuError, TexFormat, Texture3d};
use crate::scene::VoxelSource;
use crate::volume::brick::Brick;
use crate::volume::SampleType;
use std::collections::HashMap;

/// Pool key: (channel index, brick index).
pub type BrickKey = (usize, usize);

/// A resident texture: a brick at the current (false) or previous (true) time point.
type TexKey = (BrickKey, bool);

struct Entry {
    tex: Texture3d,
    centre: [f64; 3],
}

/// Counters of what the pool did.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct PoolStats {
    /// Bricks uploaded.
    pub uploads: u64,
    /// Bytes uploaded.
    pub uploaded_bytes: u64,
    /// Bricks evicted to stay under the budget.
    pub evictions: u64,
    /// Highest resident bytes seen.
    pub peak_bytes: u64,
}

/// Brick textures resident on the GPU.
pub struct TexturePool {
    entries: HashMap<TexKey, Entry>,
    masks: HashMap<BrickKey, (Texture3d, u64)>,
    labels: HashMap<BrickKey, (Texture3d, usize)>,
    budget_bytes: u64,
    used_bytes: u64,
    staging: Vec<u8>,
    /// The brick whose voxels `staging` holds (read for the empty-brick test, reused by the
    /// upload that follows instead of reading the source twice).
    staged: Option<TexKey>,
    /// What happened so far.
    pub stats: PoolStats,
}

/// The texture format a sample type is uploaded as: R8 / R16 normalized, float as R32F (raw
/// values; the shader's scalar scale is 1/max for float, see `Volume::scalar_scale`).
pub fn tex_format(sample: SampleType) -> TexFormat {
    match sample {
        SampleType::U8 => TexFormat::R8,
        SampleType::U16 => TexFormat::R16,
        SampleType::F32 => TexFormat::R32F,
    }
}

impl TexturePool {
    /// A pool holding at most `budget_mb` MiB of brick textures.
    pub fn new(budget_mb: f64) -> Self {
        Self {
            entries: HashMap::new(),
            masks: HashMap::new(),
            labels: HashMap::new(),
            budget_bytes: (budget_mb.max(1.0 / 1024.0) * 1024.0 * 1024.0) as u64,
            used_bytes: 0,
            staging: Vec::new(),
            staged: None,
            stats: PoolStats::default(),
        }
    }

    /// Bytes resident now.
    pub fn used_bytes(&self) -> u64 {
        self.used_bytes
    }

    /// Number of resident bricks.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing is resident.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Whether channel `c` holds any brick.
    pub fn holds_channel(&self, c: usize) -> bool {
        self.entries.keys().any(|k| k.0 .0 == c)
    }

    /// Drops every brick (data and mask) of channel `c`.
    pub fn evict_channel(&mut self, c: usize) {
        let keys: Vec<TexKey> = self
            .entries
            .keys()
            .filter(|k| k.0 .0 == c)
            .copied()
            .collect();
        for k in keys {
            self.remove(k);
        }
        self.masks.retain(|k, _| k.0 != c);
        self.labels.retain(|k, _| k.0 != c);
    }

    /// The R32UI label texture of a brick (re-uploaded when a different label volume is given).
    pub fn label_texture(
        &mut self,
        gpu: &GpuContext,
        key: BrickKey,
        brick: &Brick,
        labels: &std::sync::Arc<crate::volume::LabelVolume>,
    ) -> Result<&Texture3d, GpuError> {
        let id = std::sync::Arc::as_ptr(labels) as usize;
        if self.labels.get(&key).is_none_or(|(_, have)| *have != id) {
            let bv = brick.voxels;
            let mut bytes = Vec::with_capacity(bv.voxel_count() * 4);
            for z in bv.offset[2]..bv.offset[2] + bv.size[2] {
                for y in bv.offset[1]..bv.offset[1] + bv.size[1] {
                    let row = (z as usize * labels.dims[1] as usize + y as usize)
                        * labels.dims[0] as usize;
                    for x in bv.offset[0]..bv.offset[0] + bv.size[0] {
                        bytes.extend_from_slice(&labels.labels[row + x as usize].to_ne_bytes());
                    }
                }
            }
            let tex = Texture3d::new(gpu.gl(), bv.size, TexFormat::R32UI, Some(&bytes))?;
            self.stats.uploaded_bytes += bytes.len() as u64;
            self.labels.insert(key, (tex, id));
        }
        self.labels
            .get(&key)
            .map(|e| &e.0)
            .ok_or_else(|| GpuError::Resource("label brick vanished".into()))
    }

    /// Bytes of mask textures resident.
    pub fn mask_bytes(&self) -> u64 {
        self.masks.values().map(|(t, _)| t.byte_size() as u64).sum()
    }

    /// The mask texture of a brick, brought up to date with `mask` by its dirty boxes: only the
    /// part of the brick that changed since the texture's revision is uploaded.
    pub fn mask_texture(
        &mut self,
        gpu: &GpuContext,
        key: BrickKey,
        brick: &Brick,
        mask: &crate::scene::ChannelMask,
    ) -> Result<&Texture3d, GpuError> {
        let m = &mask.mask;
        let bv = brick.voxels;
        let have = match self.masks.get(&key) {
            Some((_, rev)) => *rev,
            None => {
                let tex = Texture3d::new(gpu.gl(), bv.size, TexFormat::R8, None)?;
                tex.set_nearest(true);
                self.masks.insert(key, (tex, 0));
                0
            }
        };
        let dirty = if have == 0 {
            Some(crate::volume::VoxelBox::whole(m.dims))
        } else {
            mask.dirty_since(have)
        };
        let entry = self
            .masks
            .get_mut(&key)
            .ok_or_else(|| GpuError::Resource("mask brick vanished".into()))?;
        if let Some(d) = dirty {
            // The part of the brick inside the dirty box.
            let lo: [u32; 3] = std::array::from_fn(|a| d.offset[a].max(bv.offset[a]));
            let hi: [u32; 3] =
                std::array::from_fn(|a| (d.offset[a] + d.size[a]).min(bv.offset[a] + bv.size[a]));
            if (0..3).all(|a| lo[a] < hi[a]) {
                let size: [u32; 3] = std::array::from_fn(|a| hi[a] - lo[a]);
                let tex_off: [u32; 3] = std::array::from_fn(|a| lo[a] - bv.offset[a]);
                entry.0.upload_box(tex_off, size, &m.data, m.dims, lo)?;
                self.stats.uploaded_bytes += size.iter().map(|&v| v as u64).product::<u64>();
            }
            entry.1 = mask.revision;
        }
        Ok(&entry.0)
    }

    /// Drops everything.
    pub fn clear(&mut self) {
        self.masks.clear();
        self.labels.clear();
        let keys: Vec<TexKey> = self.entries.keys().copied().collect();
        for k in keys {
            self.remove(k);
        }
    }

    fn remove(&mut self, k: TexKey) {
        if let Some(e) = self.entries.remove(&k) {
            self.used_bytes -= e.tex.byte_size() as u64;
        }
    }

    /// Reads brick `key`'s voxels from `source` into the staging buffer (unless it holds them
    /// already) and returns them.
    pub fn read_brick<'a>(
        &'a mut self,
        key: BrickKey,
        source: &dyn VoxelSource,
        brick: &Brick,
    ) -> &'a [u8] {
        self.stage((key, false), source, brick)
    }

    fn stage<'a>(&'a mut self, key: TexKey, source: &dyn VoxelSource, brick: &Brick) -> &'a [u8] {
        let n = brick.voxels.voxel_count() * source.sample_type().bytes();
        if self.staged != Some(key) || self.staging.len() != n {
            self.staging.resize(n, 0);
            source.read_box(&brick.voxels, &mut self.staging[..n]);
            self.staged = Some(key);
        }
        &self.staging[..n]
    }

    /// Number of resident previous-time-point bricks.
    pub fn previous_len(&self) -> usize {
        self.entries.keys().filter(|k| k.1).count()
    }

    /// The texture of `key`, uploading it from `source` if needed (evicting far bricks first).
    pub fn get(
        &mut self,
        gpu: &GpuContext,
        key: BrickKey,
        brick: &Brick,
        source: &dyn VoxelSource,
    ) -> Result<&Texture3d, GpuError> {
        self.get_at((key, false), gpu, brick, source)
    }

    /// The texture of `key` at the previous time point, uploaded from `previous` (the channel's
    /// t − 1 source) if needed.
    pub fn get_previous(
        &mut self,
        gpu: &GpuContext,
        key: BrickKey,
        brick: &Brick,
        previous: &dyn VoxelSource,
    ) -> Result<&Texture3d, GpuError> {
        self.get_at((key, true), gpu, brick, previous)
    }

    fn get_at(
        &mut self,
        key: TexKey,
        gpu: &GpuContext,
        brick: &Brick,
        source: &dyn VoxelSource,
    ) -> Result<&Texture3d, GpuError> {
        if !self.entries.contains_key(&key) {
            let fmt = tex_format(source.sample_type());
            let bytes = (brick.voxels.voxel_count() * fmt.bytes()) as u64;
            let centre: [f64; 3] =
                std::array::from_fn(|a| 0.5 * (brick.bbox.min[a] + brick.bbox.max[a]));
            while self.used_bytes + bytes > self.budget_bytes && !self.entries.is_empty() {
                // Evict the resident brick farthest from the one being loaded.
                let far = self
                    .entries
                    .iter()
                    .filter(|(k, _)| k.0 != key.0)
                    .map(|(k, e)| {
                        let d: f64 = (0..3).map(|a| (e.centre[a] - centre[a]).powi(2)).sum();
                        (*k, d)
                    })
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(k, _)| k);
                match far {
                    Some(k) => {
                        self.remove(k);
                        self.stats.evictions += 1;
                    }
                    None => break,
                }
            }
            self.stage(key, source, brick);
            let tex = Texture3d::new(gpu.gl(), brick.voxels.size, fmt, Some(&self.staging))?;
            self.used_bytes += bytes;
            self.stats.uploads += 1;
            self.stats.uploaded_bytes += bytes;
            self.stats.peak_bytes = self.stats.peak_bytes.max(self.used_bytes);
            self.entries.insert(key, Entry { tex, centre });
        }
        self.entries
            .get(&key)
            .map(|e| &e.tex)
            .ok_or_else(|| GpuError::Resource("brick vanished from the pool".into()))
    }
}
