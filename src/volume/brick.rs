//! Brick decomposition as FluoRender's `Texture::build_bricks` does it (`Texture.cpp:465`).
//!
//! A volume larger than the texture limit is cut into bricks of at most `brick_size` voxels per
//! axis (`bsize = min(pow2(size), brick_size)`), `ceil((size − 1) / (bsize − 1))` bricks per
//! axis, adjacent bricks **overlapping by one voxel** so that they meet at voxel centres.
//! Each brick carries three boxes in volume unit coordinates (`[0,1]³` is the whole volume):
//!
//! * `tbox` — the texture coordinates inside the brick's own texture that are drawn:
//!   `t0 = 0.5 / n` (0 on the first brick of an axis), `t1 = 1 − 0.5 / n` (1 on the last);
//! * `bbox` — the geometry drawn: `b0 = (i + 0.5) / size` (0 on the first),
//!   `b1 = min((i + bsize − 0.5) / size, 1)` (1 on the last);
//! * `dbox` — the full extent of the brick's texture: `i / size .. (i + n) / size`.
//!
//! Bricks are listed x fastest, then y, then z (FluoRender's loop order). Textures are
//! non-power-of-two (as on every GL 3.3 device), so a brick's texture is exactly its voxels.

use serde::Serialize;

/// An axis-aligned box in volume unit coordinates (`[0,1]³` = the whole volume).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize)]
pub struct UnitBox {
    /// Lower corner (x, y, z).
    pub min: [f64; 3],
    /// Upper corner (x, y, z).
    pub max: [f64; 3],
}

/// One brick of a volume.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Brick {
    /// Index in the list (x fastest, then y, then z).
    pub index: usize,
    /// First voxel of the brick's data, overlap included (x, y, z).
    pub offset: [u32; 3],
    /// Voxels in the brick's data, overlap included (x, y, z).
    pub size: [u32; 3],
    /// Texture coordinates inside the brick texture that are drawn (FluoRender's `tbox`).
    pub tbox: UnitBox,
    /// Geometry drawn, in volume unit coordinates (FluoRender's `bbox`).
    pub bbox: UnitBox,
    /// Full extent of the brick texture, in volume unit coordinates (FluoRender's `dbox`).
    pub dbox: UnitBox,
}

impl Brick {
    /// The brick's voxels as a box of the volume.
    pub fn voxel_box(&self) -> crate::volume::VoxelBox {
        crate::volume::VoxelBox::new(self.offset, self.size)
    }
}

/// The smallest power of two ≥ `v` (FluoRender's `Pow2`).
pub fn pow2(v: u32) -> u32 {
    v.max(1).checked_next_power_of_two().unwrap_or(1 << 31)
}

/// Brick size used per axis: `min(pow2(size), brick_size)`, at least 2 (a brick of one voxel
/// cannot overlap its neighbour).
pub fn axis_brick_size(size: u32, brick_size: u32) -> u32 {
    pow2(size).min(brick_size.max(2))
}

/// Start voxels of the bricks along one axis (each brick after the first starts one voxel
/// before the previous one ended).
fn axis_starts(size: u32, bsize: u32) -> Vec<u32> {
    let mut starts = vec![0];
    if size <= 1 {
        return starts;
    }
    let step = bsize - 1;
    let mut s = step;
    while s < size - 1 {
        starts.push(s);
        s += step;
    }
    starts
}

/// Splits a volume of `dims` voxels into bricks of at most `brick_size` voxels per axis.
pub fn bricks(dims: [u32; 3], brick_size: u32) -> Vec<Brick> {
    if dims.contains(&0) {
        return Vec::new();
    }
    let bsize: [u32; 3] = std::array::from_fn(|a| axis_brick_size(dims[a], brick_size));
    let starts: [Vec<u32>; 3] = std::array::from_fn(|a| axis_starts(dims[a], bsize[a]));
    let mut out = Vec::with_capacity(starts.iter().map(Vec::len).product());
    for &k in &starts[2] {
        for &j in &starts[1] {
            for &i in &starts[0] {
                let ijk = [i, j, k];
                let mut b = Brick {
                    index: out.len(),
                    offset: ijk,
                    size: [0; 3],
                    tbox: UnitBox::default(),
                    bbox: UnitBox::default(),
                    dbox: UnitBox::default(),
                };
                for a in 0..3 {
                    let (s, bs, o) = (dims[a] as f64, bsize[a], ijk[a]);
                    let n = bs.min(dims[a] - o);
                    b.size[a] = n;
                    let nf = n as f64;
                    let last = n < bs || dims[a] - o == bs;
                    b.tbox.min[a] = if o == 0 { 0.0 } else { 0.5 / nf };
                    b.tbox.max[a] = if last { 1.0 } else { 1.0 - 0.5 / nf };
                    b.bbox.min[a] = if o == 0 { 0.0 } else { (o as f64 + 0.5) / s };
                    b.bbox.max[a] = if dims[a] - o == bs {
                        1.0
                    } else {
                        ((o as f64 + bs as f64 - 0.5) / s).min(1.0)
                    };
                    b.dbox.min[a] = o as f64 / s;
                    b.dbox.max[a] = (o as f64 + nf) / s;
                }
                out.push(b);
            }
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn small_volume_is_one_brick() {
        let b = bricks([100, 50, 3], 256);
        assert_eq!(b.len(), 1);
        assert_eq!(b[0].offset, [0; 3]);
        assert_eq!(b[0].size, [100, 50, 3]);
        let unit = UnitBox {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        assert_eq!(b[0].tbox, unit);
        assert_eq!(b[0].bbox, unit);
        assert_eq!(b[0].dbox, unit);
    }

    #[test]
    fn counts_follow_fluorender() {
        // ceil((size-1)/(bsize-1)) per axis.
        for (size, bs, want) in [
            (256, 256, 1),
            (257, 256, 2),
            (300, 256, 2),
            (511, 256, 2),
            (512, 256, 3),
            (1000, 128, 8),
        ] {
            let n = bricks([size, 1, 1], bs).len();
            let expect = ((size - 1) as f64 / (bs.min(pow2(size)) - 1) as f64).ceil() as usize;
            assert_eq!(n, want, "size {size} brick {bs}");
            assert_eq!(n, expect);
        }
        assert_eq!(bricks([300, 300, 300], 256).len(), 8);
        assert!(bricks([0, 3, 3], 256).is_empty());
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn bricks_overlap_by_one_voxel_and_cover() {
        let dims = [300, 130, 17];
        let b = bricks(dims, 64);
        for a in 0..3 {
            let mut starts: Vec<(u32, u32)> = b.iter().map(|x| (x.offset[a], x.size[a])).collect();
            starts.sort();
            starts.dedup();
            assert_eq!(starts[0].0, 0);
            for w in starts.windows(2) {
                assert_eq!(w[1].0, w[0].0 + w[0].1 - 1, "axis {a}: one voxel overlap");
            }
            let last = starts.last().unwrap();
            assert_eq!(last.0 + last.1, dims[a]);
        }
        // x fastest.
        assert_eq!(b[1].offset[0], 63);
        assert_eq!(b[1].offset[1], 0);
    }

    #[test]
    fn boxes_meet_at_voxel_centres() {
        let dims = [300, 1, 1];
        let b = bricks(dims, 256);
        assert_eq!(b.len(), 2);
        let (b0, b1) = (&b[0], &b[1]);
        assert_eq!(b0.size[0], 256);
        assert_eq!(b1.offset[0], 255);
        assert_eq!(b1.size[0], 45);
        // first brick: tbox 0 .. 1-0.5/256, bbox 0 .. (256-0.5)/300
        assert_eq!(b0.tbox.min[0], 0.0);
        assert_eq!(b0.tbox.max[0], 1.0 - 0.5 / 256.0);
        assert_eq!(b0.bbox.max[0], 255.5 / 300.0);
        assert_eq!(b0.dbox.max[0], 256.0 / 300.0);
        // second: tbox 0.5/45 .. 1, bbox (255.5)/300 .. 1
        assert_eq!(b1.tbox.min[0], 0.5 / 45.0);
        assert_eq!(b1.tbox.max[0], 1.0);
        assert_eq!(b1.bbox.min[0], 255.5 / 300.0);
        assert_eq!(b1.bbox.max[0], 1.0);
        assert_eq!(b1.dbox.min[0], 255.0 / 300.0);
        assert_eq!(b1.dbox.max[0], 1.0);
        // Adjacent bbox edges coincide; the geometry edge maps to the same texel centre in both.
        assert_eq!(b0.bbox.max[0], b1.bbox.min[0]);
        let tex0 = (b0.bbox.max[0] - b0.dbox.min[0]) / (b0.dbox.max[0] - b0.dbox.min[0]);
        assert!((tex0 - b0.tbox.max[0]).abs() < 1e-12);
        let tex1 = (b1.bbox.min[0] - b1.dbox.min[0]) / (b1.dbox.max[0] - b1.dbox.min[0]);
        assert!((tex1 - b1.tbox.min[0]).abs() < 1e-12);
    }

    #[test]
    fn exact_multiple_last_brick_reaches_one() {
        // size 511 = 2·256 − 1: second brick is exactly bsize voxels and ends the axis.
        let b = bricks([511, 1, 1], 256);
        assert_eq!(b.len(), 2);
        assert_eq!(b[1].offset[0], 255);
        assert_eq!(b[1].size[0], 256);
        assert_eq!(b[1].tbox.max[0], 1.0);
        assert_eq!(b[1].bbox.max[0], 1.0);
    }
}
