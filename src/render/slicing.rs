//! View-aligned slicing (§2.2–2.3), pure math: no GL.
//!
//! * The view direction is expressed in unit volume coordinates, after FluoRender's snapping
//!   (`compute_snapview(0.4)`: each component `v_i ← smoothstep(0.3, 0.4, |v_i|)·v_i`,
//!   renormalised, applied in object space before the texture scale).
//! * Slice spacing `dt = |cell_diag| / rate_scale(dir) / rate` with FluoRender's
//!   `compute_rate_scale`; slice planes sit at integer multiples of `dt` along the direction, so
//!   they line up across bricks ("anchored").
//! * Each slice is the polygon plane ∩ brick geometry box (3–6 vertices, sorted around their
//!   centroid), emitted back to front.
//! * Empty-space clipping: where zero draws nothing, a brick's slices may be cut to its
//!   *occupied box* ([`occupied_box`], the non-zero voxels) grown by one voxel
//!   ([`occupied_unit_box`]): outside it every trilinear sample is exactly zero. The planes stay
//!   on the same lattice ([`brick_slices_in`]) and the texture coordinates stay the brick's;
//!   neighbours that both reach a shared face get the same face rectangle
//!   ([`seam_consistent_ranges`]).

use crate::volume::brick::{Brick, UnitBox};
use crate::volume::VoxelBox;
use glam::{DMat4, DVec3, DVec4};

/// Hermite smoothstep as GLSL defines it.
pub fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// FluoRender's snap: components below 0.3 vanish, above 0.4 stay, smooth in between.
pub fn snap_direction(v: DVec3) -> DVec3 {
    let s = DVec3::new(
        smoothstep(0.3, 0.4, v.x.abs()) * v.x,
        smoothstep(0.3, 0.4, v.y.abs()) * v.y,
        smoothstep(0.3, 0.4, v.z.abs()) * v.z,
    );
    if s.length_squared() > 0.0 {
        s.normalize()
    } else {
        v.normalize()
    }
}

/// View direction (eye → scene) in unit volume coordinates, snapped, normalised.
/// `object_from_unit` is the texture scale `S(res·spacing)`; `eye_from_object` the rest of the
/// model-view (view · T · R · T(−centre)).
pub fn unit_view_direction(eye_from_object: DMat4, object_scale: DVec3, snap: bool) -> DVec3 {
    let inv = eye_from_object.inverse();
    let d = inv * DVec4::new(0.0, 0.0, -1.0, 0.0);
    let mut d = DVec3::new(d.x, d.y, d.z).normalize();
    if snap {
        d = snap_direction(d);
    }
    // Plane normals transform with the transpose of unit→object, a diagonal scale here.
    (d * object_scale).normalize()
}

/// FluoRender's `TextureRenderer::compute_rate_scale` (ported as is).
pub fn rate_scale(dir: DVec3, dims: [u32; 3], spacing: [f64; 3]) -> f64 {
    let z_factor = spacing[2] / spacing[0].max(spacing[1]);
    let n = DVec3::new(
        dims[0] as f64 / dims[2] as f64,
        dims[1] as f64 / dims[2] as f64,
        if z_factor > 1.0 && z_factor < 100.0 {
            z_factor.sqrt()
        } else {
            1.0
        },
    );
    let e = 1e-4;
    let v = dir;
    let l2 = v.length_squared();
    let (ax, ay, az) = (v.x.abs() >= e, v.y.abs() >= e, v.z.abs() >= e);
    match (ax, ay, az) {
        (true, true, true) => {
            let (a, b, c) = (l2 / v.x, l2 / v.y, l2 / v.z);
            n.x * n.y * n.z * (a * a * b * b + b * b * c * c + c * c * a * a).sqrt()
                / (n.x * n.x * a * a * n.y * n.y * b * b
                    + n.x * n.x * a * a * n.z * n.z * c * c
                    + n.y * n.y * b * b * n.z * n.z * c * c)
                    .sqrt()
        }
        (false, true, true) => {
            let (b, c) = (l2 / v.y, l2 / v.z);
            n.y * n.z * (b * b + c * c).sqrt() / (n.y * n.y * b * b + n.z * n.z * c * c).sqrt()
        }
        (true, false, true) => {
            let (a, c) = (l2 / v.x, l2 / v.z);
            n.x * n.z * (a * a + c * c).sqrt() / (n.x * n.x * a * a + n.z * n.z * c * c).sqrt()
        }
        (true, true, false) => {
            let (a, b) = (l2 / v.x, l2 / v.y);
            n.x * n.y * (a * a + b * b).sqrt() / (n.x * n.x * a * a + n.y * n.y * b * b).sqrt()
        }
        (true, false, false) => n.x,
        (false, true, false) => n.y,
        (false, false, true) => n.z,
        (false, false, false) => 1.0,
    }
}

/// Slice spacing in unit coordinates for `rate` (the effective sample rate).
pub fn slice_spacing(dir: DVec3, dims: [u32; 3], spacing: [f64; 3], rate: f64) -> f64 {
    let cell = DVec3::new(
        1.0 / dims[0] as f64,
        1.0 / dims[1] as f64,
        1.0 / dims[2] as f64,
    );
    cell.length() / rate_scale(dir, dims, spacing) / rate.max(1e-6)
}

/// Multipliers of the sample rate (§2.3, `get_sample_rate`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateContext {
    /// Camera moving and adaptive quality on: × `int_scale` (0.5).
    pub interactive: bool,
    /// Capturing an image or movie: × `capture_scale` (2).
    pub capture: bool,
    /// Voxel count of the data (small data × 2 below 100·1.04e6, large × 0.5 above 1000·1.04e6).
    pub voxels: u64,
}

/// The effective sample rate.
pub fn effective_rate(base: f64, ctx: RateContext) -> f64 {
    let mut r = base;
    if ctx.interactive {
        r *= 0.5;
    }
    if ctx.capture {
        r *= 2.0;
    }
    let size = ctx.voxels as f64 / 1.04e6;
    if size < 100.0 {
        r *= 2.0;
    } else if size > 1000.0 {
        r *= 0.5;
    }
    r
}

/// A vertex: position in unit volume coordinates and texture coordinate in the brick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SliceVertex {
    /// Unit volume coordinates.
    pub pos: [f64; 3],
    /// Brick texture coordinates.
    pub tex: [f64; 3],
}

/// One slice polygon (3–6 vertices in order around the polygon).
#[derive(Clone, Debug, PartialEq)]
pub struct Slice {
    /// Plane parameter `t = dot(p, dir)`.
    pub t: f64,
    /// Index of the plane on the global lattice (`t = index · dt`).
    pub lattice_index: i64,
    /// Vertices.
    pub vertices: Vec<SliceVertex>,
}

const EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

fn corners(b: &UnitBox) -> [DVec3; 8] {
    std::array::from_fn(|i| {
        DVec3::new(
            if i & 1 == 0 { b.min[0] } else { b.max[0] },
            if i & 2 == 0 { b.min[1] } else { b.max[1] },
            if i & 4 == 0 { b.min[2] } else { b.max[2] },
        )
    })
}

/// The polygon plane `dot(p, dir) = t` ∩ `b`, vertices sorted around their centroid
/// (counter-clockwise seen from the eye). Fewer than 3 points: none.
pub fn plane_box_polygon(b: &UnitBox, dir: DVec3, t: f64) -> Vec<DVec3> {
    let c = corners(b);
    let mut pts: Vec<DVec3> = Vec::with_capacity(6);
    for (i, j) in EDGES {
        let (di, dj) = (c[i].dot(dir) - t, c[j].dot(dir) - t);
        if (di <= 0.0 && dj >= 0.0) || (di >= 0.0 && dj <= 0.0) {
            let p = if (di - dj).abs() < 1e-15 {
                c[i]
            } else {
                c[i] + (c[j] - c[i]) * (di / (di - dj))
            };
            if !pts.iter().any(|q| (*q - p).length_squared() < 1e-20) {
                pts.push(p);
            }
        }
    }
    if pts.len() < 3 {
        return Vec::new();
    }
    let centroid = pts.iter().fold(DVec3::ZERO, |a, p| a + *p) / pts.len() as f64;
    // A basis of the plane.
    let helper = if dir.x.abs() < 0.9 {
        DVec3::X
    } else {
        DVec3::Y
    };
    let u = dir.cross(helper).normalize();
    let v = dir.cross(u);
    pts.sort_by(|a, b| {
        let (da, db) = (*a - centroid, *b - centroid);
        let aa = da.dot(v).atan2(da.dot(u));
        let ab = db.dot(v).atan2(db.dot(u));
        aa.total_cmp(&ab)
    });
    pts
}

/// The box of the voxels of a brick whose sample is non-zero (any byte non-zero, the same test
/// as the empty-brick one), in voxels relative to the brick; `None` when every voxel is zero.
/// `bytes` holds the brick's `size` voxels x-fastest, `sample_bytes` bytes each.
pub fn occupied_box(bytes: &[u8], sample_bytes: usize, size: [u32; 3]) -> Option<VoxelBox> {
    let sb = sample_bytes.max(1);
    let row = size[0] as usize * sb;
    if row == 0 || bytes.len() < row * size[1] as usize * size[2] as usize {
        return None;
    }
    let (mut lo, mut hi) = ([u32::MAX; 3], [0u32; 3]);
    for z in 0..size[2] {
        for y in 0..size[1] {
            let start = (z as usize * size[1] as usize + y as usize) * row;
            let r = &bytes[start..start + row];
            // Whole rows of zeros are the common case: one pass finds the first non-zero byte.
            let Some(first) = r.iter().position(|&v| v != 0) else {
                continue;
            };
            let last = r.iter().rposition(|&v| v != 0).unwrap_or(first);
            let (x0, x1) = ((first / sb) as u32, (last / sb) as u32);
            lo[0] = lo[0].min(x0);
            hi[0] = hi[0].max(x1);
            lo[1] = lo[1].min(y);
            hi[1] = hi[1].max(y);
            lo[2] = lo[2].min(z);
            hi[2] = hi[2].max(z);
        }
    }
    if lo[0] == u32::MAX {
        return None;
    }
    Some(VoxelBox::new(
        lo,
        std::array::from_fn(|a| hi[a] - lo[a] + 1),
    ))
}

/// An inclusive range of voxels `[lo, hi]` per axis, in volume voxel indices.
pub type VoxelRange = [[u32; 3]; 2];

/// The voxels of `brick` whose neighbourhood holds a non-zero voxel: its occupied box `occ`
/// (relative to the brick, from [`occupied_box`]) grown by one voxel on every side (linear
/// filtering reaches one voxel; the gradient only matters where the sample is non-zero) and
/// clamped to the brick, in volume voxel indices.
pub fn grown_range(brick: &Brick, occ: &VoxelBox) -> VoxelRange {
    let o = brick.voxels.offset;
    let last: [u32; 3] = std::array::from_fn(|a| o[a] + brick.voxels.size[a].max(1) - 1);
    [
        std::array::from_fn(|a| (o[a] + occ.offset[a]).saturating_sub(1).max(o[a])),
        std::array::from_fn(|a| (o[a] + occ.offset[a] + occ.size[a].max(1)).min(last[a])),
    ]
}

/// The geometry box of the voxel range `r` inside `brick` (volume of `dims` voxels): from the
/// centre of its first voxel to the centre of its last, the brick's own `bbox` face where the
/// range reaches the brick's first or last voxel (so shared faces are bit-identical).
pub fn range_unit_box(brick: &Brick, r: &VoxelRange, dims: [u32; 3]) -> UnitBox {
    let mut b = brick.bbox;
    for a in 0..3 {
        let n = dims[a].max(1) as f64;
        let (o, last) = (
            brick.voxels.offset[a],
            brick.voxels.offset[a] + brick.voxels.size[a].max(1) - 1,
        );
        if r[0][a] > o {
            b.min[a] = (r[0][a] as f64 + 0.5) / n;
        }
        if r[1][a] < last {
            b.max[a] = (r[1][a] as f64 + 0.5) / n;
        }
    }
    b
}

/// The part of `brick`'s geometry box where a sample can be non-zero, given its occupied box
/// `occ` in a volume of `dims`: [`grown_range`] as a unit box.
pub fn occupied_unit_box(brick: &Brick, occ: &VoxelBox, dims: [u32; 3]) -> UnitBox {
    range_unit_box(brick, &grown_range(brick, occ), dims)
}

/// Seam-consistent draw ranges for a brick layout (x-fastest, as [`crate::volume::brick::bricks`]
/// makes it) from each brick's occupied box (`None`: empty, drawn nowhere).
///
/// Each brick starts from its [`grown_range`]. Where two face neighbours both reach their
/// shared face, their ranges in the other two axes are made equal (the union), repeated until
/// nothing changes: the slice polygons of both then meet that face in the same segment with the
/// same end points, so the rasteriser's tie rule covers each seam pixel exactly once, as with
/// whole bricks. (End points computed from different boxes would lie on the same line only up
/// to rounding, and single pixels along the seam would be drawn twice or not at all.)
pub fn seam_consistent_ranges(
    bricks: &[Brick],
    occupied: &[Option<VoxelBox>],
) -> Vec<Option<VoxelRange>> {
    let mut r: Vec<Option<VoxelRange>> = bricks
        .iter()
        .zip(occupied)
        .map(|(b, o)| o.as_ref().map(|o| grown_range(b, o)))
        .collect();
    // The brick grid: bricks per axis.
    let count = |a: usize| {
        bricks
            .iter()
            .filter(|b| (0..3).all(|k| k == a || b.voxels.offset[k] == 0))
            .count()
            .max(1)
    };
    let n = [count(0), count(1), count(2)];
    if n[0] * n[1] * n[2] != bricks.len() {
        return r;
    }
    let stride = [1, n[0], n[0] * n[1]];
    loop {
        let mut changed = false;
        for i in 0..bricks.len() {
            let g = [i % n[0], i / n[0] % n[1], i / (n[0] * n[1])];
            for a in 0..3 {
                if g[a] + 1 >= n[a] {
                    continue;
                }
                let j = i + stride[a];
                let (Some(ri), Some(rj)) = (r[i], r[j]) else {
                    continue;
                };
                let bi = &bricks[i].voxels;
                let face = bi.offset[a] + bi.size[a] - 1;
                if ri[1][a] != face || rj[0][a] != face {
                    continue;
                }
                let mut u = [ri, rj];
                for k in (0..3).filter(|&k| k != a) {
                    let (lo, hi) = (ri[0][k].min(rj[0][k]), ri[1][k].max(rj[1][k]));
                    for v in &mut u {
                        v[0][k] = lo;
                        v[1][k] = hi;
                    }
                }
                if u[0] != ri || u[1] != rj {
                    r[i] = Some(u[0]);
                    r[j] = Some(u[1]);
                    changed = true;
                }
            }
        }
        if !changed {
            return r;
        }
    }
}

/// Slices of one brick, back to front (`dir` points away from the eye), on the lattice
/// `t = k·dt`.
pub fn brick_slices(brick: &Brick, dir: DVec3, dt: f64) -> Vec<Slice> {
    brick_slices_in(brick, &brick.bbox, dir, dt)
}

/// Slices of `brick` cut to `geom` (a box inside its `bbox`, e.g. [`occupied_unit_box`]): the
/// planes of [`brick_slices`] that cross `geom`, each polygon plane ∩ `geom`, texture coordinates
/// in the brick's texture.
pub fn brick_slices_in(brick: &Brick, geom: &UnitBox, dir: DVec3, dt: f64) -> Vec<Slice> {
    let c = corners(geom);
    let (mut tmin, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in &c {
        let t = p.dot(dir);
        tmin = tmin.min(t);
        tmax = tmax.max(t);
    }
    if dt <= 0.0 || !dt.is_finite() {
        return Vec::new();
    }
    let k_hi = (tmax / dt).floor() as i64;
    let k_lo = (tmin / dt).ceil() as i64;
    let mut out = Vec::new();
    let mut k = k_hi;
    while k >= k_lo {
        let t = k as f64 * dt;
        let poly = plane_box_polygon(geom, dir, t);
        if !poly.is_empty() {
            let vertices = poly
                .into_iter()
                .map(|p| {
                    let pos = [p.x, p.y, p.z];
                    SliceVertex {
                        pos,
                        tex: brick.tex_from_unit(pos),
                    }
                })
                .collect();
            out.push(Slice {
                t,
                lattice_index: k,
                vertices,
            });
        }
        k -= 1;
    }
    out
}

/// Sort key of a brick for back-to-front drawing: orthographic — the smallest `dot(corner, dir)`
/// of its slightly shrunken box (larger = farther); perspective — distance from `eye_unit`.
pub fn brick_sort_key(brick: &Brick, dir: DVec3, eye_unit: Option<DVec3>) -> f64 {
    let shrink = |a: usize, v: f64| {
        let c = 0.5 * (brick.bbox.min[a] + brick.bbox.max[a]);
        c + (v - c) * 0.999
    };
    let mut b = brick.bbox;
    for a in 0..3 {
        b.min[a] = shrink(a, b.min[a]);
        b.max[a] = shrink(a, b.max[a]);
    }
    match eye_unit {
        None => corners(&b)
            .iter()
            .map(|p| p.dot(dir))
            .fold(f64::INFINITY, f64::min),
        Some(eye) => corners(&b)
            .iter()
            .map(|p| (*p - eye).length())
            .fold(f64::INFINITY, f64::min),
    }
}

/// Brick indices sorted back to front.
pub fn sort_bricks_back_to_front(
    bricks: &[Brick],
    dir: DVec3,
    eye_unit: Option<DVec3>,
) -> Vec<usize> {
    let mut idx: Vec<(usize, f64)> = bricks
        .iter()
        .enumerate()
        .map(|(i, b)| (i, brick_sort_key(b, dir, eye_unit)))
        .collect();
    idx.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    idx.into_iter().map(|(i, _)| i).collect()
}

/// Triangle-fan triangulation of a polygon: (n − 2) triangles as vertex index triples.
pub fn fan(n: usize) -> Vec<[usize; 3]> {
    (1..n.saturating_sub(1)).map(|i| [0, i, i + 1]).collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::volume::brick::bricks;

    #[test]
    fn snapping_matches_fluorender() {
        let d = snap_direction(DVec3::new(0.2, 0.0, 0.98).normalize());
        assert_eq!(d, DVec3::Z, "small components vanish");
        let d = snap_direction(DVec3::new(0.6, 0.0, 0.8));
        assert!(
            (d - DVec3::new(0.6, 0.0, 0.8)).length() < 1e-12,
            "large components stay"
        );
        let mid = snap_direction(DVec3::new(0.35, 0.0, (1.0f64 - 0.35 * 0.35).sqrt()));
        assert!(mid.x > 0.0 && mid.x < 0.35, "smooth in between: {mid:?}");
    }

    #[test]
    fn rate_scale_axis_aligned_is_the_axis_factor() {
        assert_eq!(rate_scale(DVec3::Z, [256, 256, 128], [1.0; 3]), 1.0);
        assert_eq!(rate_scale(DVec3::X, [256, 256, 128], [1.0; 3]), 2.0);
        // Anisotropic z spacing 3: n.z = sqrt(3).
        assert!(
            (rate_scale(DVec3::Z, [640, 640, 88], [1.0, 1.0, 3.0]) - 3f64.sqrt()).abs() < 1e-12
        );
    }

    #[test]
    fn polygons_have_three_to_six_vertices_inside_the_box() {
        let b = UnitBox {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        let dirs = [
            DVec3::Z,
            DVec3::new(1.0, 1.0, 1.0).normalize(),
            DVec3::new(0.3, -0.5, 0.8).normalize(),
        ];
        for dir in dirs {
            let mut seen = std::collections::BTreeSet::new();
            for k in -5..=25 {
                let t = k as f64 * 0.1;
                let p = plane_box_polygon(&b, dir, t);
                if p.is_empty() {
                    continue;
                }
                assert!((3..=6).contains(&p.len()), "{} vertices", p.len());
                seen.insert(p.len());
                for v in &p {
                    assert!((v.dot(dir) - t).abs() < 1e-9, "on the plane");
                    assert!(
                        v.to_array()
                            .iter()
                            .all(|c| (-1e-12..=1.0 + 1e-12).contains(c)),
                        "in the box"
                    );
                }
                // Convex and consistently ordered: all cross products point the same way.
                let n = p.len();
                let signs: Vec<f64> = (0..n)
                    .map(|i| {
                        (p[(i + 1) % n] - p[i])
                            .cross(p[(i + 2) % n] - p[(i + 1) % n])
                            .dot(dir)
                    })
                    .collect();
                assert!(signs.iter().all(|s| *s >= -1e-12) || signs.iter().all(|s| *s <= 1e-12));
            }
            if dir == DVec3::new(1.0, 1.0, 1.0).normalize() {
                assert!(
                    seen.contains(&3) && seen.contains(&6),
                    "diagonal view gives triangles and hexagons"
                );
            }
        }
    }

    #[test]
    fn slices_are_back_to_front_and_anchored_across_bricks() {
        let bs = bricks([64, 64, 64], 32);
        // 63 / 31 → 3 bricks per axis (the one-voxel overlap makes 64 not fit in 2).
        assert_eq!(bs.len(), 27);
        let dir = DVec3::new(0.2, 0.5, 0.84).normalize();
        let dt = slice_spacing(dir, [64, 64, 64], [1.0; 3], 2.0);
        for b in &bs {
            let s = brick_slices(b, dir, dt);
            assert!(!s.is_empty());
            for w in s.windows(2) {
                assert!(w[0].t > w[1].t, "back to front");
                assert_eq!(w[0].lattice_index - 1, w[1].lattice_index);
            }
            for sl in &s {
                assert!(
                    (sl.t - sl.lattice_index as f64 * dt).abs() < 1e-12,
                    "on the global lattice"
                );
            }
        }
        // Texture coordinates stay inside the brick's tbox.
        for b in &bs {
            for sl in brick_slices(b, dir, dt) {
                for v in sl.vertices {
                    for a in 0..3 {
                        assert!(
                            v.tex[a] >= b.tbox.min[a] - 1e-9 && v.tex[a] <= b.tbox.max[a] + 1e-9
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn bricks_sort_far_first() {
        let bs = bricks([64, 64, 64], 32);
        let order = sort_bricks_back_to_front(&bs, DVec3::Z, None);
        // Looking along +z (away from the eye): bricks with larger z come first.
        let zs: Vec<u32> = order.iter().map(|&i| bs[i].voxels.offset[2]).collect();
        assert!(zs.windows(2).all(|w| w[0] >= w[1]), "{zs:?}");
        assert_eq!(zs[0], 62);
    }

    #[test]
    fn occupied_box_is_the_tight_box_of_non_zero_samples() {
        let size = [8u32, 6, 5];
        let n = 8 * 6 * 5;
        assert_eq!(occupied_box(&vec![0u8; n], 1, size), None);
        let mut v = vec![0u8; n];
        let at = |x: u32, y: u32, z: u32| ((z * 6 + y) * 8 + x) as usize;
        v[at(2, 1, 3)] = 7;
        v[at(5, 4, 3)] = 1;
        v[at(3, 2, 4)] = 255;
        assert_eq!(
            occupied_box(&v, 1, size),
            Some(VoxelBox::new([2, 1, 3], [4, 4, 2]))
        );
        // 16-bit samples: a non-zero high byte alone counts; the x index is per sample.
        let mut w = vec![0u8; 2 * n];
        w[2 * at(7, 0, 0) + 1] = 1;
        w[2 * at(1, 5, 2)] = 3;
        assert_eq!(
            occupied_box(&w, 2, size),
            Some(VoxelBox::new([1, 0, 0], [7, 6, 3]))
        );
        // Float -0.0 is not all-zero bytes: it counts, as in the empty-brick test.
        let mut f = vec![0u8; 4 * n];
        f[4 * at(0, 0, 0)..4 * at(0, 0, 0) + 4].copy_from_slice(&(-0.0f32).to_ne_bytes());
        assert_eq!(
            occupied_box(&f, 4, size),
            Some(VoxelBox::new([0, 0, 0], [1, 1, 1]))
        );
    }

    /// Trilinear sample (texture convention: voxel i's centre at i + 0.5, clamp to edge) of a
    /// u8 volume at unit position `p`.
    fn trilinear(v: &[u8], dims: [u32; 3], p: [f64; 3]) -> f64 {
        let mut i0 = [0i64; 3];
        let mut f = [0.0; 3];
        for a in 0..3 {
            let x = p[a] * dims[a] as f64 - 0.5;
            i0[a] = x.floor() as i64;
            f[a] = x - x.floor();
        }
        let mut s = 0.0;
        for corner in 0..8 {
            let mut w = 1.0;
            let mut idx = [0usize; 3];
            for a in 0..3 {
                let hi = corner >> a & 1 == 1;
                w *= if hi { f[a] } else { 1.0 - f[a] };
                let i = (i0[a] + hi as i64).clamp(0, dims[a] as i64 - 1);
                idx[a] = i as usize;
            }
            s += w * v[(idx[2] * dims[1] as usize + idx[1]) * dims[0] as usize + idx[0]] as f64;
        }
        s
    }

    #[test]
    fn outside_the_occupied_unit_box_every_sample_is_zero() {
        let dims = [40u32, 24, 20];
        let mut v = vec![0u8; 40 * 24 * 20];
        // A few voxels inside one brick of the x-last column.
        for (x, y, z) in [(33u32, 4u32, 3u32), (34, 5, 4), (32, 6, 3)] {
            v[((z * 24 + y) * 40 + x) as usize] = 200;
        }
        let bs = bricks(dims, 16);
        let mut clipped_some = false;
        for b in &bs {
            let mut bytes = Vec::new();
            let o = b.voxels.offset;
            for z in o[2]..o[2] + b.voxels.size[2] {
                for y in o[1]..o[1] + b.voxels.size[1] {
                    for x in o[0]..o[0] + b.voxels.size[0] {
                        bytes.push(v[((z * 24 + y) * 40 + x) as usize]);
                    }
                }
            }
            let Some(occ) = occupied_box(&bytes, 1, b.voxels.size) else {
                continue;
            };
            let ub = occupied_unit_box(b, &occ, dims);
            for a in 0..3 {
                assert!(ub.min[a] >= b.bbox.min[a] && ub.max[a] <= b.bbox.max[a]);
                assert!(ub.max[a] > ub.min[a], "at least a voxel thick");
            }
            clipped_some |= ub != b.bbox;
            // Sample the brick's bbox densely: non-zero samples lie inside `ub`.
            let steps = 97;
            for k in 0..steps * steps * steps {
                let t = [k % steps, k / steps % steps, k / steps / steps];
                let p: [f64; 3] = std::array::from_fn(|a| {
                    b.bbox.min[a]
                        + (b.bbox.max[a] - b.bbox.min[a]) * t[a] as f64 / (steps - 1) as f64
                });
                if trilinear(&v, dims, p) > 0.0 {
                    assert!(
                        (0..3).all(|a| p[a] >= ub.min[a] - 1e-12 && p[a] <= ub.max[a] + 1e-12),
                        "non-zero sample at {p:?} outside {ub:?}"
                    );
                }
            }
        }
        assert!(clipped_some);
    }

    #[test]
    fn touching_neighbours_get_the_same_face_rectangle() {
        let dims = [40u32, 24, 20];
        let bs = bricks(dims, 16);
        // Brick 0 holds a blob reaching its +x face; its x neighbour a thin one at the face.
        let mut occ: Vec<Option<VoxelBox>> = vec![None; bs.len()];
        occ[0] = Some(VoxelBox::new([10, 2, 3], [5, 4, 4]));
        occ[1] = Some(VoxelBox::new([0, 8, 1], [2, 3, 2]));
        // A far brick that touches nothing.
        let far = bs.len() - 1;
        occ[far] = Some(VoxelBox::new([3, 3, 3], [2, 2, 2]));
        let r = seam_consistent_ranges(&bs, &occ);
        let (r0, r1) = (r[0].unwrap(), r[1].unwrap());
        let face = bs[0].voxels.offset[0] + bs[0].voxels.size[0] - 1;
        assert_eq!(
            (r0[1][0], r1[0][0]),
            (face, face),
            "both reach the shared face"
        );
        for k in [1, 2] {
            assert_eq!((r0[0][k], r0[1][k]), (r1[0][k], r1[1][k]), "axis {k}");
        }
        // The union of both grown boxes: y 1..=11, z 0..=7 (brick 1 grown to z 0, clamped).
        assert_eq!((r0[0][1], r0[1][1]), (1, 11));
        assert_eq!((r0[0][2], r0[1][2]), (0, 7));
        // Each range holds its own grown box.
        for (i, o) in occ.iter().enumerate() {
            if let (Some(o), Some(ri)) = (o, r[i]) {
                let g = grown_range(&bs[i], o);
                assert!((0..3).all(|a| ri[0][a] <= g[0][a] && ri[1][a] >= g[1][a]));
            } else {
                assert!(o.is_none() && r[i].is_none());
            }
        }
        assert_eq!(
            r[far],
            Some(grown_range(&bs[far], occ[far].as_ref().unwrap()))
        );
        // The face rectangles are bit-identical in unit coordinates.
        let (u0, u1) = (
            range_unit_box(&bs[0], &r0, dims),
            range_unit_box(&bs[1], &r1, dims),
        );
        assert_eq!(u0.max[0], u1.min[0]);
        for k in [1, 2] {
            assert_eq!((u0.min[k], u0.max[k]), (u1.min[k], u1.max[k]));
        }
    }

    #[test]
    fn clipped_slices_keep_the_lattice_and_stay_in_the_box() {
        let bs = bricks([64, 64, 64], 64);
        let b = &bs[0];
        let geom = UnitBox {
            min: [0.1, 0.6, 0.2],
            max: [0.3, 0.9, 0.25],
        };
        let dir = DVec3::new(0.3, -0.5, 0.8).normalize();
        let dt = slice_spacing(dir, [64, 64, 64], [1.0; 3], 2.0);
        let full = brick_slices(b, dir, dt);
        let cut = brick_slices_in(b, &geom, dir, dt);
        assert!(!cut.is_empty() && cut.len() < full.len());
        for s in &cut {
            let f = full
                .iter()
                .find(|f| f.lattice_index == s.lattice_index)
                .unwrap();
            assert_eq!(f.t, s.t, "same plane as the unclipped slice");
            for v in &s.vertices {
                for a in 0..3 {
                    assert!(v.pos[a] >= geom.min[a] - 1e-12 && v.pos[a] <= geom.max[a] + 1e-12);
                }
                assert_eq!(
                    v.tex,
                    b.tex_from_unit(v.pos),
                    "the brick's texture coordinates"
                );
            }
        }
    }

    #[test]
    fn sample_rate_multipliers() {
        let ctx = RateContext {
            interactive: false,
            capture: false,
            voxels: 256 * 256 * 128,
        };
        // 8.4 M voxels is "small data" (< 100 · 1.04e6): ×2.
        assert_eq!(effective_rate(2.0, ctx), 4.0);
        assert_eq!(
            effective_rate(
                2.0,
                RateContext {
                    interactive: true,
                    ..ctx
                }
            ),
            2.0
        );
        assert_eq!(
            effective_rate(
                2.0,
                RateContext {
                    voxels: 2_000_000_000,
                    ..ctx
                }
            ),
            1.0,
            "large data ×0.5"
        );
        assert_eq!(fan(5), vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    }
}
