//! FluoRender's camera (§7.3): an orbiting camera looking at the origin, an object transform
//! that centres the data, orthographic (default) or perspective projection.
//!
//! ```text
//! model = T(obj_trans) · Rx(obj_rot.x) · Ry(obj_rot.y) · Rz(obj_rot.z) · T(−obj_center) · S(scaling) · S(res·spacing)
//! view  = lookAt(eye = q·(0,0,distance), centre 0, up = q·(0,1,0)),  distance = radius / tan(aov/2) / scale
//! ortho = (∓radius·aspect/scale, ∓radius/scale, −far/100, far);  persp = perspective(aov, aspect, near, far)
//! ```
//! `model` maps unit volume coordinates (\[0,1\]³, the texture box) to world (physical) units.
//! `scaling` is the channel's display scaling (project key `scaling`); every caller — renderer,
//! CPU reference, brush, `--json` matrices — goes through [`Camera::model`] (or
//! [`Camera::channel_model`]) so they agree on it.
//! With every rotation 0 the view looks down the volume's −Z axis, X to the right, Y up.
//! `obj_rot` is applied as FluoRender does, `Rx·Ry·Rz`: about X first, then about the rotated Y,
//! then about the twice-rotated Z (intrinsic order).

use glam::{DMat4, DQuat, DVec3, DVec4};

/// The displayed size of a volume in world units: `dims · spacing · scaling` per axis.
pub fn display_size(dims: [u32; 3], spacing: [f64; 3], scaling: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|a| dims[a] as f64 * spacing[a] * scaling[a])
}

/// The displayed voxel size: `spacing · scaling` per axis (what slicing, fog and brick order
/// see; the gradient still uses the data spacing, as FluoRender's `loc5` does).
pub fn display_spacing(spacing: [f64; 3], scaling: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|a| spacing[a] * scaling[a])
}

/// The camera and object transform.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Camera {
    /// Perspective (true) or orthographic (false, default).
    pub perspective: bool,
    /// Angle of view in degrees (default 15).
    pub aov: f64,
    /// Zoom factor (`scale`), default 1.
    pub scale: f64,
    /// Scene radius in world units (half the data's XY diagonal).
    pub radius: f64,
    /// Rotation centre = data bounds centre, world units.
    pub obj_center: [f64; 3],
    /// Object translation (panning), world units.
    pub obj_trans: [f64; 3],
    /// Object rotation (degrees about X, Y, Z).
    pub obj_rot: [f64; 3],
    /// Camera orientation (identity = on +Z looking at the origin, Y up).
    pub orientation: [f64; 4],
    /// Near clip distance (radius / 1000).
    pub near_clip: f64,
    /// Far clip distance (radius · 100).
    pub far_clip: f64,
}

impl Camera {
    /// FluoRender's `InitView` for data of `dims` voxels with `spacing`.
    pub fn fit(dims: [u32; 3], spacing: [f64; 3]) -> Self {
        let ext: [f64; 3] = std::array::from_fn(|a| dims[a] as f64 * spacing[a]);
        let radius = (ext[0] * ext[0] + ext[1] * ext[1]).sqrt() / 2.0;
        let radius = if radius > 0.0 { radius } else { 1.0 };
        Self {
            perspective: false,
            aov: 15.0,
            scale: 1.0,
            radius,
            obj_center: [ext[0] / 2.0, ext[1] / 2.0, ext[2] / 2.0],
            obj_trans: [0.0; 3],
            obj_rot: [0.0; 3],
            orientation: [0.0, 0.0, 0.0, 1.0],
            near_clip: radius / 1000.0,
            far_clip: radius * 100.0,
        }
    }

    fn quat(&self) -> DQuat {
        let [x, y, z, w] = self.orientation;
        let q = DQuat::from_xyzw(x, y, z, w);
        if q.length_squared() > 0.0 {
            q.normalize()
        } else {
            DQuat::IDENTITY
        }
    }

    /// Camera distance from the origin.
    pub fn distance(&self) -> f64 {
        self.radius / (self.aov.to_radians() / 2.0).tan() / self.scale
    }

    /// Eye position in world units.
    pub fn eye(&self) -> DVec3 {
        self.quat() * DVec3::new(0.0, 0.0, self.distance())
    }

    /// Unit volume coordinates → world for data of `dims` voxels of `spacing`, shown with the
    /// display `scaling`.
    pub fn model(&self, dims: [u32; 3], spacing: [f64; 3], scaling: [f64; 3]) -> DMat4 {
        let r = self.obj_rot.map(f64::to_radians);
        let size = DVec3::from(display_size(dims, spacing, scaling));
        DMat4::from_translation(DVec3::from(self.obj_trans))
            * DMat4::from_rotation_x(r[0])
            * DMat4::from_rotation_y(r[1])
            * DMat4::from_rotation_z(r[2])
            * DMat4::from_translation(-DVec3::from(self.obj_center))
            * DMat4::from_scale(size)
    }

    /// [`Camera::model`] of a scene channel (its dims, spacing and scaling).
    pub fn channel_model(&self, ch: &super::SceneChannel) -> DMat4 {
        self.model(ch.source.dims(), ch.source.spacing(), ch.settings.scaling)
    }

    /// World → eye.
    pub fn view(&self) -> DMat4 {
        let q = self.quat();
        DMat4::look_at_rh(self.eye(), DVec3::ZERO, q * DVec3::Y)
    }

    /// Eye → clip for an image of `aspect` = width / height.
    pub fn projection(&self, aspect: f64) -> DMat4 {
        if self.perspective {
            DMat4::perspective_rh_gl(self.aov.to_radians(), aspect, self.near_clip, self.far_clip)
        } else {
            let (hw, hh) = (self.radius * aspect / self.scale, self.radius / self.scale);
            DMat4::orthographic_rh_gl(-hw, hw, -hh, hh, -self.far_clip / 100.0, self.far_clip)
        }
    }

    /// Unit volume coordinates → clip.
    pub fn clip_from_unit(
        &self,
        dims: [u32; 3],
        spacing: [f64; 3],
        scaling: [f64; 3],
        aspect: f64,
    ) -> DMat4 {
        self.projection(aspect) * self.view() * self.model(dims, spacing, scaling)
    }

    /// The 4×4 matrix taking voxel coordinates (x, y, z, 1) — voxel (i, j, k) has its centre at
    /// (i+½, j+½, k+½) — to homogeneous pixel coordinates of a `w`×`h` image: divide x and y
    /// by the 4th component; origin at the image's top-left corner, y down, pixel centres at +½.
    pub fn pixel_from_voxel(
        &self,
        dims: [u32; 3],
        spacing: [f64; 3],
        scaling: [f64; 3],
        w: u32,
        h: u32,
    ) -> DMat4 {
        let unit_from_voxel = DMat4::from_scale(DVec3::new(
            1.0 / dims[0] as f64,
            1.0 / dims[1] as f64,
            1.0 / dims[2] as f64,
        ));
        let pixel_from_ndc = DMat4::from_cols(
            DVec4::new(w as f64 / 2.0, 0.0, 0.0, 0.0),
            DVec4::new(0.0, -(h as f64) / 2.0, 0.0, 0.0),
            DVec4::new(0.0, 0.0, 0.5, 0.0),
            DVec4::new(w as f64 / 2.0, h as f64 / 2.0, 0.5, 1.0),
        );
        pixel_from_ndc
            * self.clip_from_unit(dims, spacing, scaling, w as f64 / h as f64)
            * unit_from_voxel
    }

    /// View direction (from eye towards the centre) in world units.
    pub fn view_dir_world(&self) -> DVec3 {
        -(self.eye().normalize())
    }

    /// Rotates the camera about its own up and right axes by `dx`, `dy` degrees (left drag).
    pub fn orbit(&mut self, dx_deg: f64, dy_deg: f64) {
        let q = self.quat();
        let up = q * DVec3::Y;
        let right = q * DVec3::X;
        let r = DQuat::from_axis_angle(up, -dx_deg.to_radians())
            * DQuat::from_axis_angle(right, -dy_deg.to_radians());
        let n = (r * q).normalize();
        self.orientation = [n.x, n.y, n.z, n.w];
    }

    /// Rotates the camera about its viewing axis by `deg` degrees (a roll; the data turns
    /// counter-clockwise on screen for positive angles).
    pub fn roll(&mut self, deg: f64) {
        let q = self.quat();
        let forward = q * DVec3::Z;
        let n = (DQuat::from_axis_angle(forward, -deg.to_radians()) * q).normalize();
        self.orientation = [n.x, n.y, n.z, n.w];
    }

    /// Moves the data by `dx`, `dy` pixels of a view `h` pixels high (right/middle drag).
    pub fn pan(&mut self, dx_px: f64, dy_px: f64, h: u32) {
        let q = self.quat();
        let world_per_px = 2.0 * self.radius / self.scale / h.max(1) as f64;
        let shift = (q * DVec3::X) * dx_px * world_per_px - (q * DVec3::Y) * dy_px * world_per_px;
        for a in 0..3 {
            self.obj_trans[a] += shift[a];
        }
    }

    /// Multiplies the zoom factor (wheel).
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            self.scale = (self.scale * factor).clamp(1e-3, 1e4);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9 * (1.0 + b.abs())
    }

    #[test]
    fn sample_project_distance() {
        // example01_colormap.vrp: radius 452.548, aov 45, scale 1.35 → 809.29.
        let mut c = Camera::fit([640, 640, 88], [1.0, 1.0, 3.0]);
        assert!((c.radius - 452.548).abs() < 1e-3);
        assert_eq!(c.obj_center, [320.0, 320.0, 132.0]);
        c.aov = 45.0;
        c.scale = 1.35;
        assert!((c.distance() - 809.294).abs() < 1e-2);
    }

    #[test]
    fn default_view_looks_down_minus_z_x_right_y_up() {
        let c = Camera::fit([100, 50, 20], [1.0; 3]);
        let m = c.pixel_from_voxel([100, 50, 20], [1.0; 3], [1.0; 3], 200, 100);
        let px = |p: [f64; 3]| {
            let v = m * DVec4::new(p[0], p[1], p[2], 1.0);
            (v.x / v.w, v.y / v.w)
        };
        let (cx, cy) = px([50.0, 25.0, 10.0]);
        assert!(close(cx, 100.0) && close(cy, 50.0), "centre at ({cx},{cy})");
        let (rx, _) = px([60.0, 25.0, 10.0]);
        assert!(rx > cx, "+X goes right");
        let (_, uy) = px([50.0, 35.0, 10.0]);
        assert!(uy < cy, "+Y goes up (smaller row)");
        let (zx, zy) = px([50.0, 25.0, 19.0]);
        assert!(close(zx, cx) && close(zy, cy), "Z is the view axis");
        assert!(close(c.view_dir_world().z, -1.0));
    }

    #[test]
    fn scaling_equals_spacing_in_the_model() {
        let mut c = Camera::fit([40, 30, 20], [1.0, 1.0, 1.0]);
        c.obj_rot = [20.0, 35.0, 5.0];
        let a = c.model([40, 30, 20], [1.0, 1.0, 1.0], [1.0, 1.0, 2.0]);
        let b = c.model([40, 30, 20], [1.0, 1.0, 2.0], [1.0; 3]);
        let d = c.model([40, 30, 20], [1.0; 3], [1.0; 3]);
        assert!(a.abs_diff_eq(b, 1e-12));
        assert!(!a.abs_diff_eq(d, 1e-6), "scaling changes the model");
    }

    #[test]
    fn orbit_pan_zoom() {
        let mut c = Camera::fit([64, 64, 64], [1.0; 3]);
        let d0 = c.distance();
        c.zoom(2.0);
        assert!(close(c.distance(), d0 / 2.0));
        c.orbit(90.0, 0.0);
        let v = c.view_dir_world();
        assert!(v.z.abs() < 1e-9 && close(v.x.abs(), 1.0), "{v:?}");
        c.pan(10.0, 0.0, 100);
        assert!(c.obj_trans.iter().any(|t| t.abs() > 0.0));
    }

    #[test]
    fn roll_turns_about_the_viewing_axis() {
        let mut c = Camera::fit([64, 48, 32], [1.0; 3]);
        c.orbit(25.0, -10.0);
        let start = c.clone();
        c.roll(90.0);
        assert!((c.eye() - start.eye()).length() < 1e-9, "the eye stays");
        let up = c.quat() * DVec3::Y;
        let right0 = start.quat() * DVec3::X;
        assert!((up - right0).length() < 1e-9 || (up + right0).length() < 1e-9);
        c.roll(-90.0);
        for k in 0..4 {
            assert!((c.orientation[k] - start.orientation[k]).abs() < 1e-12);
        }
    }
}
