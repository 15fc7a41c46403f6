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

use crate::volume::brick::{Brick, UnitBox};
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

/// Slices of one brick, back to front (`dir` points away from the eye), on the lattice
/// `t = k·dt`.
pub fn brick_slices(brick: &Brick, dir: DVec3, dt: f64) -> Vec<Slice> {
    let c = corners(&brick.bbox);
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
        let poly = plane_box_polygon(&brick.bbox, dir, t);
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
