//! The mapping between world space and viewport points for one camera and viewport rectangle,
//! shared by picking, the handles and the light handle so all three agree with the rendered image.

use egui::{Pos2, Rect};
use glam::{DMat4, DVec2, DVec3};
use lathe::scene::Camera;

use crate::pick::{ray_through, view_projection, Ray};

/// World ↔ screen for one frame.
#[derive(Clone, Debug)]
pub struct ScreenMap {
    /// The viewport in egui points.
    pub rect: Rect,
    /// The view camera.
    pub camera: Camera,
    /// Image width / height as rendered (in pixels, which may round differently from points).
    pub aspect: f64,
    view_proj: DMat4,
}

impl ScreenMap {
    /// The mapping for `camera` drawn into `rect` with an image of `aspect`.
    pub fn new(camera: &Camera, rect: Rect, aspect: f64) -> ScreenMap {
        ScreenMap { rect, camera: camera.clone(), aspect, view_proj: view_projection(camera, aspect) }
    }

    /// Normalized device coordinates of the viewport point `pos`.
    pub fn ndc(&self, pos: Pos2) -> DVec2 {
        let (w, h) = (self.rect.width().max(1.0) as f64, self.rect.height().max(1.0) as f64);
        DVec2::new(2.0 * (pos.x - self.rect.left()) as f64 / w - 1.0, 1.0 - 2.0 * (pos.y - self.rect.top()) as f64 / h)
    }

    /// The viewport point of world point `p`, or `None` behind the eye.
    pub fn project(&self, p: DVec3) -> Option<Pos2> {
        let c = self.view_proj * p.extend(1.0);
        // Checking finiteness first leaves a plain comparison for w (NaN already rejected).
        if !c.is_finite() || c.w <= 0.0 {
            return None;
        }
        let (x, y) = (c.x / c.w, c.y / c.w);
        let (w, h) = (self.rect.width() as f64, self.rect.height() as f64);
        Some(Pos2::new(self.rect.left() + ((x + 1.0) * 0.5 * w) as f32, self.rect.top() + ((1.0 - y) * 0.5 * h) as f32))
    }

    /// The pick ray through viewport point `pos`.
    pub fn ray(&self, pos: Pos2) -> Option<Ray> {
        ray_through(&self.camera, self.aspect, self.ndc(pos))
    }

    /// World units per viewport point at world point `p` (across the image plane through `p`).
    pub fn world_per_point(&self, p: DVec3) -> f64 {
        let depth = (p - self.camera.position).dot(self.camera.forward()).abs();
        let at_target = self.camera.visible_height() / self.camera.distance().max(1e-12);
        let height = match self.camera.projection {
            lathe::scene::Projection::Perspective { .. } => at_target * depth,
            lathe::scene::Projection::Orthographic { .. } => self.camera.visible_height(),
        };
        height / self.rect.height().max(1.0) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projecting_a_point_and_casting_the_ray_back_passes_through_it() {
        let cam = Camera::perspective("p", DVec3::new(2.0, 3.0, 10.0), DVec3::new(0.0, 1.0, 0.0), 45.0);
        let rect = Rect::from_min_size(Pos2::new(100.0, 50.0), egui::vec2(400.0, 300.0));
        let map = ScreenMap::new(&cam, rect, 400.0 / 300.0);
        for p in [DVec3::new(0.0, 1.0, 0.0), DVec3::new(1.5, -0.5, 2.0), DVec3::new(-2.0, 2.0, -3.0)] {
            let s = map.project(p).unwrap();
            let ray = map.ray(s).unwrap();
            let off = (p - ray.origin).cross(ray.dir).length();
            assert!(off < 1e-4 * (p - ray.origin).length(), "{p} misses by {off}");
        }
        assert_eq!(map.project(cam.target), Some(rect.center()));
        assert_eq!(map.project(DVec3::new(2.0, 3.0, 20.0)), None);
    }
}
