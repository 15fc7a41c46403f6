//! Picking a voxel along the view ray through a pixel: where a ruler point goes when it is
//! placed by clicking the view (FluoRender's ruler point modes). Pure geometry on a
//! [`Volume`] and its pixel-from-voxel matrix, no GL.

use crate::volume::Volume;
use glam::{DMat4, DVec4};

/// How a ruler point is picked along the view ray through a pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RayPick {
    /// The brightest voxel along the ray (the nearest of equals); FluoRender's default
    /// "maximum intensity" point mode.
    #[default]
    Brightest,
    /// The first voxel from the eye above the channel's low threshold (`lo_thresh`, or 0).
    FirstAbove,
}

/// The voxel along the view ray through pixel (`x`, `y`) that `pick` chooses, or `None` when the
/// ray misses the volume or no voxel qualifies (all zero, or none above `threshold`).
///
/// `pixel_from_voxel` is [`crate::scene::Camera::pixel_from_voxel`] for `vol` and its channel's
/// display scaling (voxel `i` spans `[i, i+1]`); the ray runs from the near to the far clip plane
/// and is sampled every half voxel.
/// The result is a voxel index; as a ruler point (centres at integers) it is used as is.
/// `threshold` is normalized and used by [`RayPick::FirstAbove`].
pub fn pick_along_ray(
    vol: &Volume,
    pixel_from_voxel: DMat4,
    x: f64,
    y: f64,
    pick: RayPick,
    threshold: f64,
) -> Option<[u32; 3]> {
    let inv = pixel_from_voxel.inverse();
    let unproject = |z: f64| {
        let p = inv * DVec4::new(x, y, z, 1.0);
        (p.w.abs() > 1e-300).then(|| [p.x / p.w, p.y / p.w, p.z / p.w])
    };
    let (a, b) = (unproject(0.0)?, unproject(1.0)?);
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) || vol.voxel_count() == 0 {
        return None;
    }
    // Clip the segment a→b to the box [0, dims] (slab method).
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let hi = vol.dims[k] as f64;
        if d[k].abs() < 1e-12 {
            if a[k] < 0.0 || a[k] >= hi {
                return None;
            }
        } else {
            let (u, v) = ((0.0 - a[k]) / d[k], (hi - a[k]) / d[k]);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
        }
    }
    if t0 >= t1 {
        return None;
    }
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() * (t1 - t0);
    let steps = (len * 2.0).ceil().max(1.0) as usize;
    let mut best: Option<([u32; 3], f64)> = None;
    let mut last = None;
    for s in 0..=steps {
        let t = t0 + (t1 - t0) * (s as f64 + 0.5) / (steps as f64 + 1.0);
        let v = [0, 1, 2].map(|k| {
            let c = (a[k] + d[k] * t).floor();
            c.clamp(0.0, vol.dims[k].saturating_sub(1) as f64) as u32
        });
        if last == Some(v) {
            continue;
        }
        last = Some(v);
        let val = vol.normalized(vol.index(v[0], v[1], v[2]));
        match pick {
            RayPick::FirstAbove => {
                if val > threshold {
                    return Some(v);
                }
            }
            RayPick::Brightest => {
                if val > 0.0 && best.is_none_or(|(_, bv)| val > bv) {
                    best = Some((v, val));
                }
            }
        }
    }
    best.map(|(v, _)| v)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::scene::Camera;

    fn vol(dims: [u32; 3], f: impl Fn(u32, u32, u32) -> u8) -> Volume {
        crate::volume::test_volume_u8(dims, f)
    }

    fn pixel_of(m: DMat4, v: [u32; 3]) -> (f64, f64) {
        let p = m * DVec4::new(v[0] as f64 + 0.5, v[1] as f64 + 0.5, v[2] as f64 + 0.5, 1.0);
        (p.x / p.w, p.y / p.w)
    }

    #[test]
    fn picks_the_brightest_voxel_and_the_first_above_a_threshold() {
        // Along the ray through voxel (8, 9, z): dim at z = 3, bright at z = 11.
        let v = vol([20, 20, 16], |x, y, z| match (x, y, z) {
            (8, 9, 3) => 60,
            (8, 9, 11) => 200,
            _ => 0,
        });
        for persp in [false, true] {
            let mut cam = Camera::fit(v.dims, v.spacing);
            cam.perspective = persp;
            // Seen from +z (the default) the ray through the voxel's pixel runs along z.
            let m = cam.pixel_from_voxel(v.dims, v.spacing, [1.0; 3], 200, 200);
            let (x, y) = pixel_of(m, [8, 9, 11]);
            let (x3, y3) = pixel_of(m, [8, 9, 3]);
            assert_eq!(
                pick_along_ray(&v, m, x, y, RayPick::Brightest, 0.0),
                Some([8, 9, 11]),
                "perspective {persp}"
            );
            if !persp {
                // Both voxels lie on one ray: the first above 0.1 is the one nearer the eye
                // (smaller depth).
                assert!((x - x3).abs() < 1e-6 && (y - y3).abs() < 1e-6);
                let depth = |v: [u32; 3]| {
                    let p = m * DVec4::new(
                        v[0] as f64 + 0.5,
                        v[1] as f64 + 0.5,
                        v[2] as f64 + 0.5,
                        1.0,
                    );
                    p.z / p.w
                };
                let near = if depth([8, 9, 3]) < depth([8, 9, 11]) {
                    3
                } else {
                    11
                };
                assert_eq!(
                    pick_along_ray(&v, m, x3, y3, RayPick::FirstAbove, 0.1),
                    Some([8, 9, near])
                );
            }
            // Above the dim voxel only the bright one qualifies.
            assert_eq!(
                pick_along_ray(&v, m, x, y, RayPick::FirstAbove, 0.5),
                Some([8, 9, 11])
            );
            // A pixel whose ray meets only zeros, and one off the volume.
            let (ex, ey) = pixel_of(m, [2, 2, 8]);
            assert_eq!(pick_along_ray(&v, m, ex, ey, RayPick::Brightest, 0.0), None);
            assert_eq!(
                pick_along_ray(&v, m, -500.0, 5.0, RayPick::Brightest, 0.0),
                None
            );
        }
    }

    #[test]
    fn picks_through_an_oblique_view() {
        let v = vol([24, 24, 24], |x, y, z| {
            u8::from((x, y, z) == (5, 17, 12)) * 250
        });
        let mut cam = Camera::fit(v.dims, v.spacing);
        cam.orbit(35.0, -20.0);
        let m = cam.pixel_from_voxel(v.dims, v.spacing, [1.0; 3], 300, 240);
        let (x, y) = pixel_of(m, [5, 17, 12]);
        assert_eq!(
            pick_along_ray(&v, m, x, y, RayPick::Brightest, 0.0),
            Some([5, 17, 12])
        );
        // Two pixels away the ray misses the only bright voxel.
        assert_eq!(
            pick_along_ray(&v, m, x + 6.0, y, RayPick::Brightest, 0.0),
            None
        );
    }
}
