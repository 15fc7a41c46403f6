//! FluoRender's brick decomposition (§2.1, `Texture::build_bricks`): per axis
//! `bsize = min(pow2(size), brick_size)`, `ceil((size−1)/(bsize−1))` bricks that overlap by
//! one voxel, so adjacent bricks meet at voxel centres.

use super::VoxelBox;

/// An axis-aligned box in unit volume coordinates (\[0,1\]³ = the whole volume).
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize)]
pub struct UnitBox {
    /// Minimum corner.
    pub min: [f64; 3],
    /// Maximum corner.
    pub max: [f64; 3],
}

/// One brick.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Brick {
    /// Index in x-fastest order.
    pub index: usize,
    /// Voxels of the volume the brick's texture holds (including the one-voxel overlap).
    pub voxels: VoxelBox,
    /// Geometry box (`bbox`): what the brick draws, in unit coordinates; starts at the centre
    /// of its first voxel (0 on the first brick) and ends at the centre of its last (1 on the last).
    pub bbox: UnitBox,
    /// Texture coordinates of `bbox` inside the brick's texture (`tbox`).
    pub tbox: UnitBox,
    /// The whole texture's extent in unit coordinates (`dbox`).
    pub dbox: UnitBox,
}

/// Smallest power of two ≥ `n` (n ≥ 1).
pub fn pow2(n: u32) -> u32 {
    n.max(1).next_power_of_two()
}

/// Per-axis brick texture size: `min(pow2(size), brick_size)`.
pub fn brick_dims(dims: [u32; 3], brick_size: u32) -> [u32; 3] {
    dims.map(|d| pow2(d).min(brick_size.max(2)))
}

/// Splits a volume of `dims` voxels into bricks of at most `brick_size` per axis.
pub fn bricks(dims: [u32; 3], brick_size: u32) -> Vec<Brick> {
    let bsize = brick_dims(dims, brick_size);
    // Start voxel and length of each brick along one axis.
    let spans = |a: usize| -> Vec<(u32, u32)> {
        let (n, b) = (dims[a].max(1), bsize[a]);
        if n <= b {
            return vec![(0, n)];
        }
        let count = (n - 1).div_ceil(b - 1);
        (0..count)
            .map(|i| {
                let start = i * (b - 1);
                (start, (start + b).min(n) - start)
            })
            .collect()
    };
    let (sx, sy, sz) = (spans(0), spans(1), spans(2));
    let mut out = Vec::with_capacity(sx.len() * sy.len() * sz.len());
    for &(z0, nz) in &sz {
        for &(y0, ny) in &sy {
            for &(x0, nx) in &sx {
                let start = [x0, y0, z0];
                let len = [nx, ny, nz];
                let mut bbox = UnitBox::default();
                let mut tbox = UnitBox::default();
                let mut dbox = UnitBox::default();
                for a in 0..3 {
                    let size = dims[a].max(1) as f64;
                    let (s, n) = (start[a] as f64, len[a] as f64);
                    let first = start[a] == 0;
                    let last = start[a] + len[a] >= dims[a];
                    bbox.min[a] = if first { 0.0 } else { (s + 0.5) / size };
                    bbox.max[a] = if last { 1.0 } else { (s + n - 0.5) / size };
                    tbox.min[a] = if first { 0.0 } else { 0.5 / n };
                    tbox.max[a] = if last { 1.0 } else { (n - 0.5) / n };
                    dbox.min[a] = s / size;
                    dbox.max[a] = (s + n) / size;
                }
                out.push(Brick {
                    index: out.len(),
                    voxels: VoxelBox::new(start, len),
                    bbox,
                    tbox,
                    dbox,
                });
            }
        }
    }
    out
}

impl Brick {
    /// Texture coordinate (inside this brick's texture) of unit coordinate `p`.
    pub fn tex_from_unit(&self, p: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|a| (p[a] - self.dbox.min[a]) / (self.dbox.max[a] - self.dbox.min[a]))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn single_brick_when_it_fits() {
        let b = bricks([256, 256, 128], 256);
        assert_eq!(b.len(), 1);
        assert_eq!(b[0].voxels, VoxelBox::whole([256, 256, 128]));
        assert_eq!(b[0].bbox.min, [0.0; 3]);
        assert_eq!(b[0].bbox.max, [1.0; 3]);
        assert_eq!(b[0].tbox, b[0].bbox);
    }

    #[test]
    fn bricks_overlap_by_one_voxel_and_meet_at_voxel_centres() {
        let dims = [100, 40, 9];
        let b = bricks(dims, 32);
        // x: bsize 32 → ceil(99/31) = 4 bricks; y: ceil(39/31) = 2; z: 9 ≤ 16 → 1.
        assert_eq!(b.len(), 4 * 2);
        let xs: Vec<_> = b
            .iter()
            .filter(|b| b.voxels.offset[1] == 0)
            .map(|b| b.voxels)
            .collect();
        assert_eq!(
            xs.iter().map(|v| v.offset[0]).collect::<Vec<_>>(),
            vec![0, 31, 62, 93]
        );
        assert_eq!(xs.last().unwrap().size[0], 7);
        for w in b
            .windows(2)
            .filter(|w| w[0].voxels.offset[1] == w[1].voxels.offset[1])
        {
            assert_eq!(
                w[0].voxels.offset[0] + w[0].voxels.size[0] - 1,
                w[1].voxels.offset[0]
            );
            assert!(
                (w[0].bbox.max[0] - w[1].bbox.min[0]).abs() < 1e-12,
                "geometry boxes meet"
            );
        }
        // Every unit point maps to the same voxel position through any brick holding it.
        let p = [31.5 / 100.0, 0.3, 0.5];
        for br in b
            .iter()
            .filter(|br| (0..3).all(|a| br.bbox.min[a] <= p[a] && p[a] <= br.bbox.max[a]))
        {
            let t = br.tex_from_unit(p);
            let voxel = br.voxels.offset[0] as f64 + t[0] * br.voxels.size[0] as f64;
            assert!((voxel - 31.5).abs() < 1e-9);
        }
        // tbox is bbox seen through tex_from_unit.
        for br in &b {
            let t0 = br.tex_from_unit(br.bbox.min);
            let t1 = br.tex_from_unit(br.bbox.max);
            for a in 0..3 {
                assert!(
                    (t0[a] - br.tbox.min[a]).abs() < 1e-12
                        && (t1[a] - br.tbox.max[a]).abs() < 1e-12
                );
            }
        }
    }

    #[test]
    fn bricks_cover_every_voxel() {
        let dims = [70, 33, 20];
        let b = bricks(dims, 16);
        let mut hit = vec![0u8; 70 * 33 * 20];
        for br in &b {
            let v = br.voxels;
            for z in v.offset[2]..v.offset[2] + v.size[2] {
                for y in v.offset[1]..v.offset[1] + v.size[1] {
                    for x in v.offset[0]..v.offset[0] + v.size[0] {
                        hit[((z * 33 + y) * 70 + x) as usize] = 1;
                    }
                }
            }
        }
        assert!(hit.iter().all(|&h| h == 1));
    }
}
