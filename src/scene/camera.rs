//! Cameras: a position looking at a target, a perspective or orthographic projection, and the
//! moves an editor needs (orbit, pan, zoom, frame a box, view presets).
//!
//! Matrices are right-handed with +Y up and map depth to [0, 1] (glam's `*_rh`), so the renderer's
//! near plane is `z_clip = 0` and its far plane `z_clip = w`.

use glam::dcamera::rh::proj::directx;
use glam::dcamera::rh::view::look_at_mat4;
use glam::{DMat4, DVec3};

use crate::geom::Aabb;

/// How the camera projects the view volume onto the image.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Projection {
    /// A pinhole camera with this vertical field of view in degrees (strictly between 0 and 180).
    Perspective {
        /// Vertical field of view, degrees.
        fov_y_deg: f64,
    },
    /// A parallel projection showing `height` world units from the bottom to the top of the image.
    Orthographic {
        /// Visible height in world units.
        height: f64,
    },
}

/// A camera that cannot produce a view: the message says which parameter to fix.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// A position, target, up vector or projection parameter is NaN or infinite.
    #[error("camera '{0}' has a non-finite position, target, up vector or projection parameter")]
    NonFinite(String),
    /// Position and target coincide, so there is no viewing direction.
    #[error("camera '{0}' has its position on its target: there is no viewing direction")]
    NoDirection(String),
    /// The up vector is zero or parallel to the viewing direction.
    #[error("camera '{0}' has an up vector parallel to its viewing direction (or zero)")]
    BadUp(String),
    /// The vertical field of view is not strictly between 0 and 180 degrees.
    #[error("camera '{name}' has a field of view of {fov} degrees; it must lie strictly between 0 and 180")]
    BadFov {
        /// Camera name.
        name: String,
        /// The rejected value.
        fov: f64,
    },
    /// The orthographic height is not positive.
    #[error("camera '{name}' has an orthographic height of {height}; it must be positive")]
    BadHeight {
        /// Camera name.
        name: String,
        /// The rejected value.
        height: f64,
    },
    /// The near/far distances are not `0 < near < far` (perspective) or `near < far` (orthographic).
    #[error("camera '{name}' has near {near} and far {far}; they must satisfy 0 < near < far")]
    BadClip {
        /// Camera name.
        name: String,
        /// Near distance.
        near: f64,
        /// Far distance.
        far: f64,
    },
}

/// A named viewpoint of the scene.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Camera {
    /// Name shown in the editor and used in scene files.
    pub name: String,
    /// Eye position in world space.
    pub position: DVec3,
    /// The point the camera looks at (the orbit centre).
    pub target: DVec3,
    /// Approximate up direction; only its component orthogonal to the view direction matters.
    pub up: DVec3,
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Near clip distance; `None` derives it from the scene bounds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub near: Option<f64>,
    /// Far clip distance; `None` derives it from the scene bounds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub far: Option<f64>,
}

/// A standard view direction (the camera looks at the target from this side).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViewPreset {
    /// From +Z looking towards −Z.
    Front,
    /// From −Z looking towards +Z.
    Back,
    /// From +Y looking down, −Z up in the image.
    Top,
    /// From −Y looking up, +Z up in the image.
    Bottom,
    /// From +X looking towards −X (the right side).
    Right,
    /// From −X looking towards +X.
    Left,
    /// From (+1, +1, +1) diagonally above.
    Iso,
}

/// How far a pitch may go towards the poles, so that orbiting never flips the view over the top.
const MAX_PITCH: f64 = 89.0 * std::f64::consts::PI / 180.0;

impl Default for Camera {
    fn default() -> Self {
        Camera {
            name: "camera".into(),
            position: DVec3::new(0.0, 0.0, 5.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            projection: Projection::Perspective { fov_y_deg: 45.0 },
            near: None,
            far: None,
        }
    }
}

impl Camera {
    /// A perspective camera at `position` looking at `target` with +Y up and automatic clipping.
    pub fn perspective(name: &str, position: DVec3, target: DVec3, fov_y_deg: f64) -> Camera {
        Camera {
            name: name.into(),
            position,
            target,
            up: DVec3::Y,
            projection: Projection::Perspective { fov_y_deg },
            near: None,
            far: None,
        }
    }

    /// An orthographic camera at `position` looking at `target` showing `height` units vertically.
    pub fn orthographic(name: &str, position: DVec3, target: DVec3, height: f64) -> Camera {
        Camera {
            name: name.into(),
            position,
            target,
            up: DVec3::Y,
            projection: Projection::Orthographic { height },
            near: None,
            far: None,
        }
    }

    /// Checks that the camera defines a view: finite numbers, a direction, a usable up vector and
    /// projection, consistent fixed clip distances.
    pub fn check(&self) -> Result<(), CameraError> {
        let name = || self.name.clone();
        let param = match self.projection {
            Projection::Perspective { fov_y_deg } => fov_y_deg,
            Projection::Orthographic { height } => height,
        };
        let finite = self.position.is_finite()
            && self.target.is_finite()
            && self.up.is_finite()
            && param.is_finite()
            && self.near.is_none_or(f64::is_finite)
            && self.far.is_none_or(f64::is_finite);
        if !finite {
            return Err(CameraError::NonFinite(name()));
        }
        let dir = self.target - self.position;
        if dir.length_squared() == 0.0 {
            return Err(CameraError::NoDirection(name()));
        }
        if dir.normalize().cross(self.up).length_squared() <= 1e-20 * self.up.length_squared().max(1e-300) {
            return Err(CameraError::BadUp(name()));
        }
        match self.projection {
            Projection::Perspective { fov_y_deg } if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) => {
                return Err(CameraError::BadFov { name: name(), fov: fov_y_deg });
            }
            Projection::Orthographic { height } if height <= 0.0 => {
                return Err(CameraError::BadHeight { name: name(), height });
            }
            _ => {}
        }
        if let (Some(near), Some(far)) = (self.near, self.far) {
            let perspective = matches!(self.projection, Projection::Perspective { .. });
            if near >= far || (perspective && near <= 0.0) {
                return Err(CameraError::BadClip { name: name(), near, far });
            }
        }
        Ok(())
    }

    /// Unit vector from the eye towards the target.
    pub fn forward(&self) -> DVec3 {
        (self.target - self.position).normalize_or_zero()
    }

    /// Unit vector pointing to the right of the image.
    pub fn right(&self) -> DVec3 {
        self.forward().cross(self.up).normalize_or_zero()
    }

    /// Unit vector pointing to the top of the image (orthogonal to the view direction).
    pub fn true_up(&self) -> DVec3 {
        self.right().cross(self.forward())
    }

    /// Distance from the eye to the target.
    pub fn distance(&self) -> f64 {
        (self.target - self.position).length()
    }

    /// World → eye transform (the eye looks down its −Z axis).
    pub fn view_matrix(&self) -> DMat4 {
        look_at_mat4(self.position, self.target, self.up)
    }

    /// Near and far clip distances: the fixed ones where set, otherwise fitted to `scene` (the world
    /// bounds of everything drawn) with a small margin. Always `near < far`, and `near > 0` for a
    /// perspective camera.
    pub fn clip_range(&self, scene: &Aabb) -> (f64, f64) {
        let (auto_near, auto_far) = self.fitted_clip_range(scene);
        let perspective = matches!(self.projection, Projection::Perspective { .. });
        let far = self.far.unwrap_or(auto_far);
        let mut near = self.near.unwrap_or(auto_near);
        if perspective {
            // Keep the depth ratio bounded so that f32 depth still separates surfaces.
            near = near.max(far * 1e-5);
        }
        if near >= far {
            near = if perspective { far * 1e-3 } else { far - far.abs().max(1.0) };
        }
        (near, far)
    }

    /// Near/far distances from the eye along the view axis that enclose `scene` with a margin.
    fn fitted_clip_range(&self, scene: &Aabb) -> (f64, f64) {
        let perspective = matches!(self.projection, Projection::Perspective { .. });
        let fallback_far = (self.distance() * 4.0).max(1e-6);
        if scene.is_empty() || !scene.min.is_finite() || !scene.max.is_finite() {
            return (if perspective { fallback_far * 1e-3 } else { -fallback_far }, fallback_far);
        }
        let view = self.view_matrix();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..8 {
            let c = DVec3::new(
                if i & 1 == 0 { scene.min.x } else { scene.max.x },
                if i & 2 == 0 { scene.min.y } else { scene.max.y },
                if i & 4 == 0 { scene.min.z } else { scene.max.z },
            );
            let depth = -view.transform_point3(c).z;
            lo = lo.min(depth);
            hi = hi.max(depth);
        }
        let margin = ((hi - lo) * 0.01).max(hi.abs() * 1e-6).max(1e-9);
        let far = hi + margin;
        let near = lo - margin;
        if perspective {
            (near.max(far * 1e-4), far.max(1e-9))
        } else {
            (near, far)
        }
    }

    /// Eye → clip transform for an image of `aspect` = width / height with the given clip range.
    pub fn projection_matrix(&self, aspect: f64, near: f64, far: f64) -> DMat4 {
        match self.projection {
            Projection::Perspective { fov_y_deg } => directx::perspective(fov_y_deg.to_radians(), aspect, near, far),
            Projection::Orthographic { height } => {
                let (h, w) = (height * 0.5, height * 0.5 * aspect);
                directx::orthographic(-w, w, -h, h, near, far)
            }
        }
    }

    /// World → clip transform: `projection_matrix(aspect, clip_range(scene)) * view_matrix()`.
    pub fn view_projection(&self, aspect: f64, scene: &Aabb) -> DMat4 {
        let (near, far) = self.clip_range(scene);
        self.projection_matrix(aspect, near, far) * self.view_matrix()
    }

    /// Distance along the view axis of a point whose normalized device depth is `z_ndc`.
    pub fn eye_depth(&self, z_ndc: f64, near: f64, far: f64) -> f64 {
        match self.projection {
            Projection::Perspective { .. } => near * far / (far - z_ndc * (far - near)),
            Projection::Orthographic { .. } => near + z_ndc * (far - near),
        }
    }

    /// Turns the camera around its target: `dyaw` radians about world +Y (positive turns the eye
    /// to the right of the image around the target), then `dpitch` radians upwards, with the
    /// pitch kept short of the poles.
    pub fn orbit(&mut self, dyaw: f64, dpitch: f64) {
        let offset = self.position - self.target;
        let r = offset.length();
        if r == 0.0 || !dyaw.is_finite() || !dpitch.is_finite() {
            return;
        }
        let pitch = (offset.y / r).clamp(-1.0, 1.0).asin();
        let yaw = offset.x.atan2(offset.z);
        let new_pitch = (pitch + dpitch).clamp(-MAX_PITCH, MAX_PITCH);
        let new_yaw = yaw + dyaw;
        let (sp, cp) = new_pitch.sin_cos();
        let (sy, cy) = new_yaw.sin_cos();
        self.position = self.target + DVec3::new(cp * sy, sp, cp * cy) * r;
        self.up = DVec3::Y;
    }

    /// Slides eye and target together in the image plane; `dx`, `dy` are fractions of the visible
    /// height at the target (1.0 moves the view by one image height), +x right and +y up.
    pub fn pan(&mut self, dx: f64, dy: f64) {
        if !dx.is_finite() || !dy.is_finite() {
            return;
        }
        let h = self.visible_height();
        let shift = (self.right() * dx + self.true_up() * dy) * h;
        self.position += shift;
        self.target += shift;
    }

    /// Zooms by `factor` (> 1 magnifies): a perspective eye moves towards its target, an
    /// orthographic camera shows a smaller height. Non-positive factors are ignored.
    pub fn zoom(&mut self, factor: f64) {
        if !(factor > 0.0 && factor.is_finite()) {
            return;
        }
        match &mut self.projection {
            Projection::Perspective { .. } => {
                self.position = self.target + (self.position - self.target) / factor;
            }
            Projection::Orthographic { height } => *height /= factor,
        }
    }

    /// Height in world units of the image at the target distance.
    pub fn visible_height(&self) -> f64 {
        match self.projection {
            Projection::Perspective { fov_y_deg } => 2.0 * self.distance() * (fov_y_deg.to_radians() * 0.5).tan(),
            Projection::Orthographic { height } => height,
        }
    }

    /// Keeps the viewing direction and moves the camera so that `aabb`'s bounding sphere fills
    /// the image of `aspect` = width / height, centred. An empty box leaves the camera unchanged.
    pub fn frame(&mut self, aabb: &Aabb, aspect: f64) {
        if aabb.is_empty() || !aabb.min.is_finite() || !aabb.max.is_finite() || aspect.is_nan() || aspect <= 0.0 {
            return;
        }
        let dir = match self.forward() {
            d if d == DVec3::ZERO => DVec3::NEG_Z,
            d => d,
        };
        let center = aabb.center();
        let radius = (aabb.size().length() * 0.5).max(1e-9);
        match &mut self.projection {
            Projection::Perspective { fov_y_deg } => {
                let half_v = (fov_y_deg.to_radians() * 0.5).max(1e-6);
                let half_h = (half_v.tan() * aspect).atan();
                let half = half_v.min(half_h);
                let dist = radius / half.sin();
                self.position = center - dir * dist;
            }
            Projection::Orthographic { height } => {
                *height = 2.0 * radius * (1.0f64).max(1.0 / aspect);
                self.position = center - dir * (radius * 2.0);
            }
        }
        self.target = center;
    }

    /// A camera of this camera's projection looking at `aabb` from `preset`'s side, framed.
    pub fn preset(&self, preset: ViewPreset, aabb: &Aabb, aspect: f64) -> Camera {
        let (from, up) = match preset {
            ViewPreset::Front => (DVec3::Z, DVec3::Y),
            ViewPreset::Back => (DVec3::NEG_Z, DVec3::Y),
            ViewPreset::Top => (DVec3::Y, DVec3::NEG_Z),
            ViewPreset::Bottom => (DVec3::NEG_Y, DVec3::Z),
            ViewPreset::Right => (DVec3::X, DVec3::Y),
            ViewPreset::Left => (DVec3::NEG_X, DVec3::Y),
            ViewPreset::Iso => (DVec3::ONE.normalize(), DVec3::Y),
        };
        let mut cam = self.clone();
        let center = if aabb.is_empty() { self.target } else { aabb.center() };
        cam.target = center;
        cam.position = center + from * self.distance().max(1e-9);
        cam.up = up;
        cam.frame(aabb, aspect);
        cam
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Aabb {
        Aabb::from_points([DVec3::splat(-1.0), DVec3::splat(1.0)])
    }

    #[test]
    fn camera_view_maps_target_onto_negative_z_axis() {
        let cam = Camera::perspective("c", DVec3::new(3.0, 4.0, 5.0), DVec3::new(1.0, 1.0, 1.0), 50.0);
        let t = cam.view_matrix().transform_point3(cam.target);
        assert!(t.x.abs() < 1e-12 && t.y.abs() < 1e-12);
        assert!((t.z + cam.distance()).abs() < 1e-12);
    }

    #[test]
    fn camera_projection_maps_clip_range_to_unit_depth() {
        let cam = Camera::perspective("c", DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, 60.0);
        let (n, f) = cam.clip_range(&unit_box());
        assert!(n > 0.0 && n < 9.0 && f > 11.0 && f < 12.0);
        let vp = cam.view_projection(1.5, &unit_box());
        let near_pt = vp.project_point3(DVec3::new(0.0, 0.0, 10.0 - n));
        let far_pt = vp.project_point3(DVec3::new(0.0, 0.0, 10.0 - f));
        assert!(near_pt.z.abs() < 1e-9 && (far_pt.z - 1.0).abs() < 1e-9);
        for z in [0.0, 0.3, 0.9, 1.0] {
            let d = cam.eye_depth(z, n, f);
            let p = vp.project_point3(DVec3::new(0.0, 0.0, 10.0 - d));
            assert!((p.z - z).abs() < 1e-9, "z {z} depth {d} -> {}", p.z);
        }
    }

    #[test]
    fn camera_orbit_keeps_distance_and_clamps_pitch() {
        let mut cam = Camera::perspective("c", DVec3::new(0.0, 0.0, 4.0), DVec3::ZERO, 45.0);
        cam.orbit(std::f64::consts::FRAC_PI_2, 0.0);
        assert!((cam.position - DVec3::new(4.0, 0.0, 0.0)).length() < 1e-12);
        cam.orbit(0.0, 10.0);
        assert!((cam.distance() - 4.0).abs() < 1e-12);
        assert!(cam.forward().y < -0.99 && cam.check().is_ok());
    }

    #[test]
    fn camera_pan_and_zoom_move_as_documented() {
        let mut cam = Camera::orthographic("c", DVec3::new(0.0, 0.0, 4.0), DVec3::ZERO, 2.0);
        cam.pan(0.5, 0.0);
        assert!((cam.target - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-12);
        cam.zoom(2.0);
        assert_eq!(cam.projection, Projection::Orthographic { height: 1.0 });
        let mut p = Camera::perspective("p", DVec3::new(0.0, 0.0, 4.0), DVec3::ZERO, 45.0);
        p.zoom(2.0);
        assert!((p.distance() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn camera_frame_fits_box_inside_view() {
        let b = Aabb::from_points([DVec3::new(10.0, 0.0, 0.0), DVec3::new(12.0, 3.0, 1.0)]);
        for preset in [ViewPreset::Front, ViewPreset::Top, ViewPreset::Right, ViewPreset::Iso] {
            let cam = Camera::default().preset(preset, &b, 2.0);
            assert!(cam.check().is_ok(), "{preset:?}");
            let vp = cam.view_projection(2.0, &b);
            for i in 0..8 {
                let c = DVec3::new(
                    if i & 1 == 0 { b.min.x } else { b.max.x },
                    if i & 2 == 0 { b.min.y } else { b.max.y },
                    if i & 4 == 0 { b.min.z } else { b.max.z },
                );
                let p = vp.project_point3(c);
                assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0 && (0.0..=1.0).contains(&p.z), "{preset:?} {p}");
            }
        }
    }

    #[test]
    fn camera_check_rejects_degenerate_views() {
        let cam = Camera { target: Camera::default().position, ..Camera::default() };
        assert!(matches!(cam.check(), Err(CameraError::NoDirection(_))));
        let cam = Camera { up: DVec3::Z, ..Camera::default() };
        assert!(matches!(cam.check(), Err(CameraError::BadUp(_))));
        let cam = Camera { projection: Projection::Perspective { fov_y_deg: 180.0 }, ..Camera::default() };
        assert!(matches!(cam.check(), Err(CameraError::BadFov { .. })));
        let cam = Camera { near: Some(2.0), far: Some(1.0), ..Camera::default() };
        assert!(matches!(cam.check(), Err(CameraError::BadClip { .. })));
        let mut cam = Camera::default();
        cam.position.x = f64::NAN;
        assert!(matches!(cam.check(), Err(CameraError::NonFinite(_))));
    }

    #[test]
    fn camera_round_trips_through_json() {
        let cam = Camera::orthographic("side", DVec3::new(1.0, 2.0, 3.0), DVec3::ZERO, 4.0);
        let s = serde_json::to_string(&cam).unwrap();
        let back: Camera = serde_json::from_str(&s).unwrap();
        assert_eq!(back, cam);
    }
}
