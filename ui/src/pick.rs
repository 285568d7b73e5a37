//! Picking: the ray through a viewport point and the nearest evaluated triangle it hits.
//!
//! Triangles are tested in f64 (Möller–Trumbore, both sides). Each mesh keeps its world box and
//! boxes of runs of [`CHUNK`] consecutive triangles: revolved and boolean meshes come out in
//! spatially coherent order, so a ray rejects whole runs at once and a click on a million
//! triangles tests only the runs its ray actually crosses.

use std::sync::Arc;

use glam::{DMat4, DVec2, DVec3};
use lathe::geom::Aabb;
use lathe::mesh::{Mesh, SourceTag};
use lathe::scene::{Camera, Evaluation, Projection};

/// Triangles per bounding box run.
const CHUNK: usize = 256;

/// A half-line `origin + t · dir`, `t ≥ 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start (on the near side of the view).
    pub origin: DVec3,
    /// Direction (unit length).
    pub dir: DVec3,
}

impl Ray {
    /// The point at parameter `t`.
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }
}

/// The world → clip matrix used for picking and handles: the camera's view and projection with a
/// clip range around its target (the line through a pixel does not depend on near and far).
pub fn view_projection(camera: &Camera, aspect: f64) -> DMat4 {
    let d = camera.distance().max(1e-9);
    let (near, far) = match camera.projection {
        Projection::Perspective { .. } => (d * 1e-3, d * 1e3),
        Projection::Orthographic { .. } => (-d * 1e3, d * 1e3),
    };
    camera.projection_matrix(aspect, near, far) * camera.view_matrix()
}

/// The ray through normalized device coordinates `ndc` (x right, y up, both in [−1, 1]).
pub fn ray_through(camera: &Camera, aspect: f64, ndc: DVec2) -> Option<Ray> {
    let inv = view_projection(camera, aspect).inverse();
    if !inv.is_finite() {
        return None;
    }
    let a = inv.project_point3(DVec3::new(ndc.x, ndc.y, 0.0));
    let b = inv.project_point3(DVec3::new(ndc.x, ndc.y, 1.0));
    let dir = (b - a).normalize_or_zero();
    (dir != DVec3::ZERO && a.is_finite()).then_some(Ray { origin: a, dir })
}

/// What a ray hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index in `Evaluation::nodes` of the mesh hit.
    pub item: usize,
    /// The triangle's index in that mesh.
    pub triangle: usize,
    /// The triangle's source tag (which leaf it came from).
    pub tag: SourceTag,
    /// Ray parameter of the hit.
    pub t: f64,
}

/// One mesh and its boxes.
#[derive(Debug)]
struct Indexed {
    mesh: Arc<Mesh>,
    bounds: Aabb,
    chunks: Vec<Aabb>,
}

/// The meshes of one evaluation prepared for ray casts.
#[derive(Debug, Default)]
pub struct PickIndex {
    items: Vec<Indexed>,
}

impl PickIndex {
    /// Boxes for every top-level mesh of `evaluation`.
    pub fn new(evaluation: &Evaluation) -> PickIndex {
        let items = evaluation
            .nodes
            .iter()
            .map(|n| {
                let m = &n.mesh;
                let chunks: Vec<Aabb> = m
                    .triangles
                    .chunks(CHUNK)
                    .map(|c| {
                        Aabb::from_points(c.iter().flatten().filter_map(|&k| m.positions.get(k as usize).copied()))
                    })
                    .collect();
                let bounds = chunks.iter().fold(Aabb::EMPTY, |b, c| b.union(*c));
                Indexed { mesh: n.mesh.clone(), bounds, chunks }
            })
            .collect();
        PickIndex { items }
    }

    /// The nearest triangle `ray` hits, if any.
    pub fn pick(&self, ray: &Ray) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let inv = ray.dir.recip();
        for (item, ix) in self.items.iter().enumerate() {
            let limit = best.map_or(f64::INFINITY, |b| b.t);
            if !slab(&ix.bounds, ray.origin, inv, limit) {
                continue;
            }
            for (c, cb) in ix.chunks.iter().enumerate() {
                if !slab(cb, ray.origin, inv, best.map_or(f64::INFINITY, |b| b.t)) {
                    continue;
                }
                let start = c * CHUNK;
                let end = (start + CHUNK).min(ix.mesh.triangles.len());
                for triangle in start..end {
                    let Some([a, b, d]) = corners(&ix.mesh, triangle) else { continue };
                    if let Some(t) = intersect(ray, a, b, d) {
                        if best.is_none_or(|h| t < h.t) {
                            let tag = ix.mesh.tags.get(triangle).copied().unwrap_or_default();
                            best = Some(Hit { item, triangle, tag, t });
                        }
                    }
                }
            }
        }
        best
    }
}

impl PickIndex {
    /// The nearest hit found by testing every triangle, without the boxes: the reference that
    /// [`PickIndex::pick`] must agree with, and the baseline of the picking benchmark.
    pub fn pick_exhaustive(&self, ray: &Ray) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for (item, ix) in self.items.iter().enumerate() {
            for triangle in 0..ix.mesh.triangles.len() {
                let Some([a, b, c]) = corners(&ix.mesh, triangle) else { continue };
                if let Some(t) = intersect(ray, a, b, c) {
                    if best.is_none_or(|h| t < h.t) {
                        let tag = ix.mesh.tags.get(triangle).copied().unwrap_or_default();
                        best = Some(Hit { item, triangle, tag, t });
                    }
                }
            }
        }
        best
    }

    /// Total triangles indexed.
    pub fn triangles(&self) -> usize {
        self.items.iter().map(|i| i.mesh.triangles.len()).sum()
    }
}

/// The corners of triangle `t` (`None` for an index out of range, which a valid mesh never has).
fn corners(mesh: &Mesh, t: usize) -> Option<[DVec3; 3]> {
    let [a, b, c] = *mesh.triangles.get(t)?;
    let p = |k: u32| mesh.positions.get(k as usize).copied();
    Some([p(a)?, p(b)?, p(c)?])
}

/// Whether the ray meets `b` at some `t` in `[0, limit)` (slab test; `inv` = 1 / direction).
fn slab(b: &Aabb, origin: DVec3, inv: DVec3, limit: f64) -> bool {
    if b.is_empty() {
        return false;
    }
    let (mut lo, mut hi) = (0.0f64, limit);
    for k in 0..3 {
        let (t1, t2) = ((b.min[k] - origin[k]) * inv[k], (b.max[k] - origin[k]) * inv[k]);
        // A ray parallel to the slab gives ±inf or NaN (0 · inf) here; NaN means "inside the slab
        // plane", which max/min ignore, so such axes do not reject.
        lo = lo.max(t1.min(t2));
        hi = hi.min(t1.max(t2));
    }
    lo <= hi
}

/// Möller–Trumbore, two-sided: the ray parameter where it crosses triangle `a b c`.
fn intersect(ray: &Ray, a: DVec3, b: DVec3, c: DVec3) -> Option<f64> {
    let (e1, e2) = (b - a, c - a);
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t >= 0.0).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lathe::scene::{Body, Evaluator, Node, NodeKind, Segments, Transform};
    use lathe::Scene;
    use std::path::Path;

    fn two_spheres() -> (Scene, Evaluation) {
        let mut scene = Scene::default();
        for (name, x) in [("left", -3.0), ("right", 3.0)] {
            let mut n = Node::new(name, NodeKind::Body(Body::preset("sphere", Segments::default())));
            n.transform = Transform::translation(x, 0.0, 0.0);
            scene.nodes.push(n);
        }
        let e = Evaluator::new().evaluate(&scene, Path::new(".")).unwrap();
        (scene, e)
    }

    #[test]
    fn a_ray_at_each_sphere_hits_that_sphere_and_a_ray_between_misses() {
        let (_, e) = two_spheres();
        let index = PickIndex::new(&e);
        let c = e.nodes[0].mesh.bbox().center();
        let down = |x: f64| Ray { origin: DVec3::new(x, c.y, 50.0), dir: DVec3::NEG_Z };
        let left = index.pick(&down(-3.0)).unwrap();
        assert_eq!((left.item, left.tag), (0, SourceTag(1)));
        assert_eq!(index.pick(&down(3.0)).map(|h| h.item), Some(1));
        assert_eq!(index.pick(&down(0.0)), None);
        // The hit is on the near side: the sphere's front is at z = +radius.
        let r = e.nodes[0].mesh.bbox().size().z * 0.5;
        assert!((left.t - (50.0 - r)).abs() < 0.05 * r, "t = {}", left.t);
    }

    #[test]
    fn the_boxes_never_change_the_answer() {
        let (_, e) = two_spheres();
        let index = PickIndex::new(&e);
        let cam = Camera::perspective("p", DVec3::new(-2.5, 1.0, 3.0), DVec3::new(-3.0, 0.5, 0.0), 45.0);
        let mut hits = 0;
        for i in 0..40 {
            for j in 0..30 {
                let ndc = DVec2::new(i as f64 / 19.5 - 1.0, j as f64 / 14.5 - 1.0);
                let ray = ray_through(&cam, 1.5, ndc).unwrap();
                let (fast, slow) = (index.pick(&ray), index.pick_exhaustive(&ray));
                assert_eq!(fast.map(|h| (h.item, h.triangle)), slow.map(|h| (h.item, h.triangle)), "{ndc}");
                hits += fast.is_some() as usize;
            }
        }
        assert!(hits > 20 && hits < 1200, "{hits} hits: the rays do not sample both hits and misses");
    }

    #[test]
    fn the_ray_through_the_image_centre_runs_along_the_view_axis() {
        for cam in [
            Camera::perspective("p", DVec3::new(1.0, 2.0, 9.0), DVec3::new(0.5, 0.0, 0.0), 40.0),
            Camera::orthographic("o", DVec3::new(0.0, 0.0, 9.0), DVec3::ZERO, 4.0),
        ] {
            let ray = ray_through(&cam, 1.5, DVec2::ZERO).unwrap();
            assert!((ray.dir - cam.forward()).length() < 1e-9, "{:?}", cam.projection);
            let to_target = cam.target - ray.origin;
            assert!(to_target.cross(ray.dir).length() < 1e-6 * to_target.length());
        }
        // An orthographic ray at the right edge starts half the visible width to the right.
        let cam = Camera::orthographic("o", DVec3::new(0.0, 0.0, 9.0), DVec3::ZERO, 4.0);
        let ray = ray_through(&cam, 2.0, DVec2::new(1.0, 0.0)).unwrap();
        assert!((ray.origin.x - 4.0).abs() < 1e-9 && ray.dir == DVec3::NEG_Z);
    }
}
