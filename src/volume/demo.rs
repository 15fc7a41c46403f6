//! The embedded demo atlas: a deterministic procedural "brain" of clonal units.
//!
//! Like the paper's Drosophila clonal units, each channel is one labelled lineage: a cell body
//! blob, a few neurite tubes wandering from it, and a terminal arbor, all inside a
//! two-hemisphere envelope of 256×256×128 voxels. Channel *i* depends only on the seed and *i*,
//! and is generated on demand, cropped to its own bounding box, so 96 channels never need to be
//! in memory at once.

use super::{VoxelBox, Voxels};

/// Default number of channels, as the paper's many-channel brain atlases.
pub const DEFAULT_CHANNELS: usize = 96;
/// Default volume size in voxels.
pub const DEFAULT_DIMS: [u32; 3] = [256, 256, 128];

/// The atlas description: size, channel count and seed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DemoAtlas {
    /// Volume size in voxels.
    pub dims: [u32; 3],
    /// Number of channels.
    pub channels: usize,
    /// Seed of the generator.
    pub seed: u64,
}

impl Default for DemoAtlas {
    fn default() -> Self {
        Self {
            dims: DEFAULT_DIMS,
            channels: DEFAULT_CHANNELS,
            seed: 2017,
        }
    }
}

/// One generated channel, cropped to the box where it has signal.
#[derive(Clone, Debug)]
pub struct DemoChannel {
    /// `clone_NN`.
    pub name: String,
    /// Display colour (linear RGB in [0, 1]).
    pub color: [f32; 3],
    /// Size of the full volume.
    pub dims: [u32; 3],
    /// Where the stored voxels sit in the full volume.
    pub bbox: VoxelBox,
    /// 8-bit voxels of `bbox`, x fastest.
    pub voxels: Vec<u8>,
}

/// A demo channel used as a voxel source (zeros outside its box).
pub type DemoChannelSource = DemoChannel;

impl DemoChannel {
    /// Whether `b` overlaps the stored box (outside it every voxel is 0).
    pub fn overlaps(&self, b: &VoxelBox) -> bool {
        (0..3).all(|a| {
            b.offset[a] < self.bbox.offset[a] + self.bbox.size[a]
                && self.bbox.offset[a] < b.offset[a] + b.size[a]
        }) && !b.is_empty()
            && !self.bbox.is_empty()
    }

    /// Writes the 8-bit voxels of `b` (any box of the full volume) into `out`.
    pub fn read_box_u8(&self, b: &VoxelBox, out: &mut [u8]) {
        out.fill(0);
        if !self.overlaps(b) {
            return;
        }
        let lo: [u32; 3] = std::array::from_fn(|a| b.offset[a].max(self.bbox.offset[a]));
        let hi: [u32; 3] = std::array::from_fn(|a| {
            (b.offset[a] + b.size[a]).min(self.bbox.offset[a] + self.bbox.size[a])
        });
        let [bx, by, _] = self.bbox.size.map(|v| v as usize);
        let row = (hi[0] - lo[0]) as usize;
        for z in lo[2]..hi[2] {
            for y in lo[1]..hi[1] {
                let src = ((z - self.bbox.offset[2]) as usize * by
                    + (y - self.bbox.offset[1]) as usize)
                    * bx
                    + (lo[0] - self.bbox.offset[0]) as usize;
                let dst = ((z - b.offset[2]) as usize * b.size[1] as usize
                    + (y - b.offset[1]) as usize)
                    * b.size[0] as usize
                    + (lo[0] - b.offset[0]) as usize;
                out[dst..dst + row].copy_from_slice(&self.voxels[src..src + row]);
            }
        }
    }

    /// The channel as a full-size volume of `dims` (zeros outside its box).
    pub fn to_full(&self, dims: [u32; 3]) -> Voxels {
        let mut full = vec![0u8; dims.iter().map(|&d| d as usize).product()];
        let [bx, by, bz] = self.bbox.size.map(|v| v as usize);
        for z in 0..bz {
            for y in 0..by {
                let src = (z * by + y) * bx;
                let dst = ((z + self.bbox.offset[2] as usize) * dims[1] as usize
                    + y
                    + self.bbox.offset[1] as usize)
                    * dims[0] as usize
                    + self.bbox.offset[0] as usize;
                full[dst..dst + bx].copy_from_slice(&self.voxels[src..src + bx]);
            }
        }
        Voxels::U8(full)
    }
}

/// splitmix64: tiny, fast, deterministic on every platform.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A rasterisable primitive: a capsule from `a` to `b` (a sphere when `a == b`).
#[derive(Clone, Copy, Debug)]
struct Capsule {
    a: [f64; 3],
    b: [f64; 3],
    radius: f64,
    peak: f64,
}

impl Capsule {
    fn distance(&self, p: [f64; 3]) -> f64 {
        let ab = [
            self.b[0] - self.a[0],
            self.b[1] - self.a[1],
            self.b[2] - self.a[2],
        ];
        let ap = [p[0] - self.a[0], p[1] - self.a[1], p[2] - self.a[2]];
        let len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
        let t = if len2 > 0.0 {
            ((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = [ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }

    /// Voxels that can receive signal (out to 2 radii), clipped to `dims`.
    fn bounds(&self, dims: [u32; 3]) -> VoxelBox {
        let r = 2.0 * self.radius + 1.0;
        let mut offset = [0u32; 3];
        let mut size = [0u32; 3];
        for a in 0..3 {
            let lo = (self.a[a].min(self.b[a]) - r).floor().max(0.0) as u32;
            let hi = ((self.a[a].max(self.b[a]) + r).ceil().max(0.0) as u32).min(dims[a]);
            offset[a] = lo.min(dims[a]);
            size[a] = hi.saturating_sub(offset[a]);
        }
        VoxelBox { offset, size }
    }
}

impl DemoAtlas {
    /// An atlas with `channels` channels of the default size.
    pub fn with_channels(channels: usize) -> Self {
        Self {
            channels,
            ..Self::default()
        }
    }

    /// Whether `p` (voxel coordinates) lies inside the two-hemisphere envelope.
    pub fn inside_brain(&self, p: [f64; 3]) -> bool {
        let [nx, ny, nz] = self.dims.map(|d| d as f64);
        // Two overlapping ellipsoids side by side, like the two brain hemispheres.
        let lobe = |cx: f64| {
            let dx = (p[0] - cx) / (0.30 * nx);
            let dy = (p[1] - 0.5 * ny) / (0.40 * ny);
            let dz = (p[2] - 0.5 * nz) / (0.42 * nz);
            dx * dx + dy * dy + dz * dz <= 1.0
        };
        lobe(0.33 * nx) || lobe(0.67 * nx)
    }

    fn random_point_inside(&self, rng: &mut Rng) -> [f64; 3] {
        let [nx, ny, nz] = self.dims.map(|d| d as f64);
        for _ in 0..1000 {
            let p = [rng.range(0.0, nx), rng.range(0.0, ny), rng.range(0.0, nz)];
            if self.inside_brain(p) {
                return p;
            }
        }
        [0.5 * nx, 0.5 * ny, 0.5 * nz]
    }

    fn primitives(&self, index: usize) -> Vec<Capsule> {
        let mut rng = Rng(self.seed ^ (index as u64).wrapping_mul(0xA24B_AED4_963E_E407));
        let scale = self.dims[0].min(self.dims[1]) as f64 / 256.0;
        let soma = self.random_point_inside(&mut rng);
        let peak = rng.range(0.6, 1.0);
        let mut prims = vec![Capsule {
            a: soma,
            b: soma,
            radius: rng.range(3.5, 6.0) * scale,
            peak,
        }];
        let neurites = 2 + (rng.next_u64() % 3) as usize;
        for _ in 0..neurites {
            let mut p = soma;
            let mut dir = [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-0.5, 0.5),
            ];
            let segments = 4 + (rng.next_u64() % 4) as usize;
            let radius = rng.range(1.2, 2.2) * scale;
            for _ in 0..segments {
                for d in &mut dir {
                    *d += rng.range(-0.6, 0.6);
                }
                let len = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2])
                    .sqrt()
                    .max(1e-6);
                let step = rng.range(10.0, 22.0) * scale;
                let q = [
                    p[0] + dir[0] / len * step,
                    p[1] + dir[1] / len * step,
                    p[2] + dir[2] / len * step * 0.5,
                ];
                if !self.inside_brain(q) {
                    // Turn back towards the soma instead of leaving the brain.
                    dir = [soma[0] - p[0], soma[1] - p[1], soma[2] - p[2]];
                    continue;
                }
                prims.push(Capsule {
                    a: p,
                    b: q,
                    radius,
                    peak: peak * 0.85,
                });
                p = q;
            }
            // Terminal arbor: a dim, wide blob at the tip.
            prims.push(Capsule {
                a: p,
                b: p,
                radius: rng.range(3.0, 5.0) * scale,
                peak: peak * 0.5,
            });
        }
        prims
    }

    /// Display colour of channel `index`: hues spread by the golden angle.
    pub fn color(&self, index: usize) -> [f32; 3] {
        let h = (index as f64 * 0.618_033_988_749_895).fract() * 360.0;
        super::color::hsv_to_rgb(h, 0.75, 1.0).map(|c| c as f32)
    }

    /// Generates channel `index` (0-based), cropped to its signal.
    pub fn channel(&self, index: usize) -> DemoChannel {
        let prims = self.primitives(index);
        let bbox = prims
            .iter()
            .map(|p| p.bounds(self.dims))
            .fold(VoxelBox::default(), |acc, b| acc.union(&b));
        let [bx, by, _] = bbox.size.map(|v| v as usize);
        let mut voxels = vec![0u8; bbox.voxel_count()];
        for prim in &prims {
            let pb = prim.bounds(self.dims);
            for z in pb.offset[2]..pb.offset[2] + pb.size[2] {
                for y in pb.offset[1]..pb.offset[1] + pb.size[1] {
                    let row =
                        ((z - bbox.offset[2]) as usize * by + (y - bbox.offset[1]) as usize) * bx;
                    for x in pb.offset[0]..pb.offset[0] + pb.size[0] {
                        let centre = [x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5];
                        let d = prim.distance(centre) / prim.radius;
                        if d >= 2.0 {
                            continue;
                        }
                        let v = (prim.peak * (-d * d).exp() * 255.0)
                            .round()
                            .clamp(0.0, 255.0) as u8;
                        let slot = &mut voxels[row + (x - bbox.offset[0]) as usize];
                        *slot = (*slot).max(v);
                    }
                }
            }
        }
        DemoChannel {
            name: format!("clone_{index:02}"),
            dims: self.dims,
            color: self.color(index),
            bbox,
            voxels,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_distinct() {
        let atlas = DemoAtlas::default();
        let a = atlas.channel(3);
        let b = atlas.channel(3);
        let c = atlas.channel(4);
        assert_eq!(a.voxels, b.voxels);
        assert_eq!(a.bbox, b.bbox);
        assert_ne!(a.bbox, c.bbox);
    }

    #[test]
    fn every_channel_has_signal_inside_the_volume() {
        let atlas = DemoAtlas::default();
        for i in 0..atlas.channels {
            let ch = atlas.channel(i);
            assert!(ch.bbox.fits_in(atlas.dims), "{} box {:?}", ch.name, ch.bbox);
            let max = ch.voxels.iter().copied().max().unwrap_or(0);
            assert!(max > 100, "{} peak {max}", ch.name);
            // Cropping is what keeps 96 channels cheap: each is far smaller than the volume.
            assert!(
                ch.bbox.voxel_count() * 4 < 256 * 256 * 128,
                "{} box {:?}",
                ch.name,
                ch.bbox
            );
        }
    }

    #[test]
    fn read_box_matches_full_volume() {
        let atlas = DemoAtlas::default();
        let ch = atlas.channel(11);
        let Voxels::U8(full) = ch.to_full(atlas.dims) else {
            panic!("u8 expected")
        };
        for b in [
            VoxelBox::new([0, 0, 0], [64, 64, 32]),
            VoxelBox::new([100, 90, 40], [77, 50, 30]),
            ch.bbox,
            VoxelBox::new([250, 250, 120], [6, 6, 8]),
        ] {
            let mut out = vec![7u8; b.voxel_count()];
            ch.read_box_u8(&b, &mut out);
            for z in 0..b.size[2] {
                for y in 0..b.size[1] {
                    for x in 0..b.size[0] {
                        let want = full[(((z + b.offset[2]) * 256 + y + b.offset[1]) * 256
                            + x
                            + b.offset[0]) as usize];
                        assert_eq!(out[((z * b.size[1] + y) * b.size[0] + x) as usize], want);
                    }
                }
            }
        }
    }

    #[test]
    fn full_volume_matches_crop() {
        let atlas = DemoAtlas::default();
        let ch = atlas.channel(7);
        let Voxels::U8(full) = ch.to_full(atlas.dims) else {
            panic!("u8 expected")
        };
        let sum_full: u64 = full.iter().map(|&v| v as u64).sum();
        let sum_crop: u64 = ch.voxels.iter().map(|&v| v as u64).sum();
        assert_eq!(sum_full, sum_crop);
    }
}
