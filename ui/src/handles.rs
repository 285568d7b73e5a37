//! On-canvas handles drawn with egui's painter: three axis arrows at the selection's origin that
//! move it along X, Y or Z, three squares that move it in the XY, YZ or ZX plane, and the light's
//! handle. An arrow drag follows the point of the axis nearest to the pointer's ray, a square the
//! point where the ray meets the plane, so the body stays under the pointer at any camera,
//! perspective or not. Held Ctrl snaps a drag to steps, as in Blender: turns to [`ANGLE_STEP`],
//! moves to [`MOVE_STEP`].

use egui::{Color32, Painter, Pos2, Stroke};
use glam::{DMat4, DQuat, DVec3, EulerRot};
use lathe::scene::{Light, LightKind, Rotation};
use lathe::Scene;

use crate::pick::Ray;
use crate::screen::ScreenMap;

/// Arrow length on screen, in points.
pub const ARROW_POINTS: f64 = 90.0;
/// How close (points) the pointer must be to an arrow or the light handle to grab it.
pub const GRAB_POINTS: f32 = 9.0;
/// Arrows shorter than this on screen (looking along the axis) are not drawn or grabbed.
const MIN_ARROW_POINTS: f32 = 12.0;
/// The step of a ring's turn while Ctrl is held: 5°, Blender's rotation increment.
pub const ANGLE_STEP: f64 = std::f64::consts::PI / 36.0;
/// The step of each world coordinate of a move while Ctrl is held, in scene units.
pub const MOVE_STEP: f64 = 0.1;
/// Stored Euler angles this close (degrees) to a whole degree are that degree: the quaternion
/// round trip of [`rotated`] leaves 89.99999999999999 for a snapped quarter turn, and only the
/// exact 90 gives an exact rotation matrix (`Rotation::matrix`), with flush caps staying flush.
const WHOLE_DEGREE: f64 = 1e-9;

/// `x` rounded to the nearest multiple of `step`.
pub fn snapped(x: f64, step: f64) -> f64 {
    (x / step).round() * step
}

/// A world axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// +X.
    X,
    /// +Y.
    Y,
    /// +Z.
    Z,
}

impl Axis {
    /// All three, in order.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// The unit vector.
    pub fn vec(self) -> DVec3 {
        match self {
            Axis::X => DVec3::X,
            Axis::Y => DVec3::Y,
            Axis::Z => DVec3::Z,
        }
    }

    /// Red, green, blue as in most modelers.
    pub fn color(self) -> Color32 {
        match self {
            Axis::X => Color32::from_rgb(230, 60, 60),
            Axis::Y => Color32::from_rgb(80, 200, 70),
            Axis::Z => Color32::from_rgb(70, 120, 240),
        }
    }
}

/// What a handle constrains a move to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handle {
    /// Along this axis.
    Axis(Axis),
    /// In the plane through the origin normal to this axis.
    Plane(Axis),
    /// Turning about this axis through the origin.
    Ring(Axis),
}

impl Handle {
    /// The world point under `ray` on this handle's line or plane through `origin`, or `None`
    /// where the ray runs parallel to it.
    pub fn point(self, ray: &Ray, origin: DVec3) -> Option<DVec3> {
        match self {
            Handle::Axis(a) => axis_param(ray, origin, a.vec()).map(|s| origin + a.vec() * s),
            Handle::Plane(n) | Handle::Ring(n) => {
                let denom = ray.dir.dot(n.vec());
                if denom.abs() < 1e-9 {
                    return None;
                }
                let t = (origin - ray.origin).dot(n.vec()) / denom;
                (t.is_finite() && t >= 0.0).then(|| ray.at(t))
            }
        }
    }
}

/// Signed angle (radians, right-handed about `axis`) from `u` to `w`, both taken in the plane
/// normal to `axis`.
pub fn angle_about(axis: DVec3, u: DVec3, w: DVec3) -> f64 {
    let (u, w) = (u - axis * u.dot(axis), w - axis * w.dot(axis));
    axis.dot(u.cross(w)).atan2(u.dot(w))
}

/// Rings seen more edge-on than this (|cos| of the angle between axis and view) are hidden.
const MIN_RING_FACING: f64 = 0.2;
/// Ring radius relative to the arrow length.
const RING_RADIUS: f64 = 1.2;

/// Screen area (points²) below which a plane square is seen too edge-on to be used.
const MIN_SQUARE_AREA: f32 = 40.0;

/// The translation arrows at one world point.
#[derive(Clone, Debug)]
pub struct Gizmo {
    /// World position of the arrows' common start (the node's origin).
    pub origin: DVec3,
    /// World length of each arrow (so that it is [`ARROW_POINTS`] long on screen).
    pub length: f64,
}

impl Gizmo {
    /// Arrows at `origin`, sized for `map`.
    pub fn new(origin: DVec3, map: &ScreenMap) -> Gizmo {
        Gizmo { origin, length: ARROW_POINTS * map.world_per_point(origin) }
    }

    /// Screen start and end of each arrow that is long enough on screen to be used.
    pub fn arrows(&self, map: &ScreenMap) -> Vec<(Axis, Pos2, Pos2)> {
        let Some(o) = map.project(self.origin) else {
            return Vec::new();
        };
        Axis::ALL
            .iter()
            .filter_map(|&a| {
                let e = map.project(self.origin + a.vec() * self.length)?;
                ((e - o).length() >= MIN_ARROW_POINTS).then_some((a, o, e))
            })
            .collect()
    }

    /// Screen corners of the square handle of each plane (named by its normal) that is not seen
    /// edge-on: between 25 % and 45 % of the arrow length along the plane's two axes.
    pub fn squares(&self, map: &ScreenMap) -> Vec<(Axis, [Pos2; 4])> {
        let other = |n: Axis| match n {
            Axis::X => (Axis::Y, Axis::Z),
            Axis::Y => (Axis::Z, Axis::X),
            Axis::Z => (Axis::X, Axis::Y),
        };
        Axis::ALL
            .iter()
            .filter_map(|&n| {
                let (u, v) = other(n);
                let at = |a: f64, b: f64| map.project(self.origin + (u.vec() * a + v.vec() * b) * self.length);
                let q = [at(0.25, 0.25)?, at(0.45, 0.25)?, at(0.45, 0.45)?, at(0.25, 0.45)?];
                (quad_area(&q) >= MIN_SQUARE_AREA).then_some((n, q))
            })
            .collect()
    }

    /// The screen polyline (closed) of each rotation ring that does not face the view edge-on.
    pub fn rings(&self, map: &ScreenMap) -> Vec<(Axis, Vec<Pos2>)> {
        let f = map.camera.forward();
        Axis::ALL
            .iter()
            .filter(|a| a.vec().dot(f).abs() >= MIN_RING_FACING)
            .filter_map(|&a| {
                let (u, v) = match a {
                    Axis::X => (DVec3::Y, DVec3::Z),
                    Axis::Y => (DVec3::Z, DVec3::X),
                    Axis::Z => (DVec3::X, DVec3::Y),
                };
                let r = self.length * RING_RADIUS;
                let pts: Option<Vec<Pos2>> = (0..64)
                    .map(|k| {
                        let t = k as f64 / 64.0 * std::f64::consts::TAU;
                        map.project(self.origin + (u * t.cos() + v * t.sin()) * r)
                    })
                    .collect();
                Some((a, pts?))
            })
            .collect()
    }

    /// The handle under `pos`: a plane square containing it, else the nearest arrow within
    /// reach, else a ring within reach.
    pub fn grab(&self, map: &ScreenMap, pos: Pos2) -> Option<Handle> {
        if let Some((n, _)) = self.squares(map).into_iter().find(|(_, q)| in_quad(q, pos)) {
            return Some(Handle::Plane(n));
        }
        let nearest = |cands: Vec<(Handle, f32)>| {
            cands.into_iter().filter(|&(_, d)| d <= GRAB_POINTS).min_by(|x, y| x.1.total_cmp(&y.1)).map(|(h, _)| h)
        };
        let arrows = self.arrows(map).into_iter().map(|(a, o, e)| (Handle::Axis(a), segment_distance(pos, o, e)));
        if let Some(h) = nearest(arrows.collect()) {
            return Some(h);
        }
        let rings = self.rings(map).into_iter().map(|(a, pts)| {
            let d = (0..pts.len())
                .map(|k| segment_distance(pos, pts[k], pts[(k + 1) % pts.len()]))
                .fold(f32::INFINITY, f32::min);
            (Handle::Ring(a), d)
        });
        nearest(rings.collect())
    }

    /// Draws the squares and arrows, `active` brighter.
    pub fn paint(&self, map: &ScreenMap, painter: &Painter, active: Option<Handle>) {
        for (a, pts) in self.rings(map) {
            let on = active == Some(Handle::Ring(a));
            let c = if on { Color32::YELLOW } else { a.color().gamma_multiply(0.8) };
            painter.add(egui::Shape::closed_line(pts, Stroke::new(if on { 3.0 } else { 1.5 }, c)));
        }
        for (n, q) in self.squares(map) {
            let on = active == Some(Handle::Plane(n));
            let c = if on { Color32::YELLOW } else { n.color() };
            painter.add(egui::Shape::convex_polygon(q.to_vec(), c.gamma_multiply(0.35), Stroke::new(1.0, c)));
        }
        for (a, o, e) in self.arrows(map) {
            let on = active == Some(Handle::Axis(a));
            let width = if on { 4.0 } else { 2.5 };
            let color = if on { Color32::YELLOW } else { a.color() };
            painter.arrow(o, e - o, Stroke::new(width, color));
            let label = match a {
                Axis::X => "X",
                Axis::Y => "Y",
                Axis::Z => "Z",
            };
            painter.text(
                e + (e - o).normalized() * 8.0,
                egui::Align2::CENTER_CENTER,
                label,
                egui::FontId::monospace(11.0),
                color,
            );
        }
        if let Some(o) = map.project(self.origin) {
            painter.circle_filled(o, 3.5, Color32::WHITE);
        }
    }
}

/// Area of a screen quadrilateral (shoelace formula).
fn quad_area(q: &[Pos2; 4]) -> f32 {
    let mut twice = 0.0;
    for i in 0..4 {
        let (a, b) = (q[i], q[(i + 1) % 4]);
        twice += a.x * b.y - b.x * a.y;
    }
    twice.abs() * 0.5
}

/// Whether `p` lies inside the convex quadrilateral `q` (either orientation).
fn in_quad(q: &[Pos2; 4], p: Pos2) -> bool {
    let side = |i: usize| {
        let (a, b) = (q[i], q[(i + 1) % 4]);
        (b - a).x * (p - a).y - (b - a).y * (p - a).x
    };
    let s: Vec<f32> = (0..4).map(side).collect();
    s.iter().all(|&v| v >= 0.0) || s.iter().all(|&v| v <= 0.0)
}

/// Distance from `p` to the segment `a b`.
fn segment_distance(p: Pos2, a: Pos2, b: Pos2) -> f32 {
    let ab = b - a;
    let t = if ab.length_sq() > 0.0 { ((p - a).dot(ab) / ab.length_sq()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

/// The parameter `s` of the point `origin + s · axis` nearest to `ray` (`axis` unit length), or
/// `None` when the ray runs parallel to the axis.
pub fn axis_param(ray: &Ray, origin: DVec3, axis: DVec3) -> Option<f64> {
    let w = origin - ray.origin;
    let b = axis.dot(ray.dir);
    let denom = 1.0 - b * b;
    if denom < 1e-9 {
        return None;
    }
    let s = (b * ray.dir.dot(w) - axis.dot(w)) / denom;
    s.is_finite().then_some(s)
}

/// World transform of the frame the node at `path` is placed in (its ancestors' transforms).
pub fn parent_world(scene: &Scene, path: &[usize]) -> DMat4 {
    let mut m = DMat4::IDENTITY;
    for k in 1..path.len() {
        if let Some(n) = scene.node(&path[..k]) {
            m *= n.transform.matrix();
        }
    }
    m
}

/// World position of the node's origin (where its profile's axis meets h = 0).
pub fn node_origin(scene: &Scene, path: &[usize]) -> Option<DVec3> {
    let n = scene.node(path)?;
    Some((parent_world(scene, path) * n.transform.matrix()).transform_point3(DVec3::ZERO))
}

/// `scene` with the node at `path` moved by `delta` in world space (converted into its parent's
/// frame, so a node inside a rotated or scaled composite still follows the world axis).
pub fn moved(scene: &Scene, path: &[usize], delta: DVec3) -> Option<Scene> {
    let local = parent_world(scene, path).inverse().transform_vector3(delta);
    if !local.is_finite() {
        return None;
    }
    let mut s = scene.clone();
    let n = s.node_mut(path)?;
    let t = &mut n.transform.translate;
    *t = [t[0] + local.x, t[1] + local.y, t[2] + local.z];
    Some(s)
}

/// `scene` with the node at `path` turned by `angle` radians about the world axis `axis` through
/// its origin (the axis is taken into the parent's frame; the rotation is stored as Euler degrees).
pub fn rotated(scene: &Scene, path: &[usize], axis: DVec3, angle: f64) -> Option<Scene> {
    let local = parent_world(scene, path).inverse().transform_vector3(axis).normalize_or_zero();
    if local == DVec3::ZERO || !angle.is_finite() {
        return None;
    }
    let mut s = scene.clone();
    let n = s.node_mut(path)?;
    let q = DQuat::from_axis_angle(local, angle) * n.transform.rotate.quat();
    // Rotation::Euler is Rz · Ry · Rx, which is glam's ZYX order.
    let (z, y, x) = q.to_euler(EulerRot::ZYX);
    let whole = |a: f64| {
        let d = a.to_degrees();
        if (d - d.round()).abs() <= WHOLE_DEGREE {
            d.round() + 0.0 // −0 as 0
        } else {
            d
        }
    };
    n.transform.rotate = Rotation::Euler([whole(x), whole(y), whole(z)]);
    Some(s)
}

/// The world transform that shows the result of `rotated` on a top-level node's world mesh:
/// the turn about `axis` through `origin`.
pub fn turn_about(origin: DVec3, axis: DVec3, angle: f64) -> DMat4 {
    DMat4::from_translation(origin) * DMat4::from_axis_angle(axis, angle) * DMat4::from_translation(-origin)
}

/// Where the light's handle is drawn: a point light at its position; a directional light on the
/// far side of `center` from where it shines, `radius` away; an ambient light has none.
pub fn light_anchor(light: &Light, center: DVec3, radius: f64) -> Option<DVec3> {
    match light.kind {
        LightKind::Ambient => None,
        LightKind::Point { position } => Some(position),
        LightKind::Directional { direction } => Some(center - direction.normalize_or_zero() * radius),
    }
}

/// The point where `ray` first meets the sphere (`center`, `radius`), or, for a ray that passes
/// outside it, the sphere point nearest to the ray: a directional light's handle slides on its
/// sphere and stays under the pointer wherever it can.
pub fn on_sphere(ray: &Ray, center: DVec3, radius: f64) -> DVec3 {
    let oc = ray.origin - center;
    let b = oc.dot(ray.dir);
    let disc = b * b - (oc.length_squared() - radius * radius);
    if disc >= 0.0 {
        let t = -b - disc.sqrt();
        if t >= 0.0 {
            return ray.at(t);
        }
    }
    let nearest = ray.at((-b).max(0.0));
    center + (nearest - center).normalize_or(DVec3::Y) * radius
}

/// `light` with its handle dragged to `anchor` (a directional light then shines from there
/// towards `center`).
pub fn light_at(light: &Light, anchor: DVec3, center: DVec3) -> Light {
    let mut l = light.clone();
    match &mut l.kind {
        LightKind::Ambient => {}
        LightKind::Point { position } => *position = anchor,
        LightKind::Directional { direction } => {
            let d = center - anchor;
            if d.length_squared() > 0.0 {
                *direction = d;
            }
        }
    }
    l
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::Rect;
    use lathe::scene::{Body, Camera, Composite, Node, NodeKind, Rotation, Segments, Transform};
    use lathe::Op;

    #[test]
    fn the_axis_point_under_the_pointer_follows_it_in_perspective() {
        let cam = Camera::perspective("p", DVec3::new(4.0, 3.0, 8.0), DVec3::ZERO, 50.0);
        let rect = Rect::from_min_size(Pos2::ZERO, egui::vec2(640.0, 480.0));
        let map = ScreenMap::new(&cam, rect, 640.0 / 480.0);
        for s in [-2.0, 0.5, 3.0] {
            let p = map.project(DVec3::new(s, 0.0, 0.0)).unwrap();
            let got = axis_param(&map.ray(p).unwrap(), DVec3::ZERO, DVec3::X).unwrap();
            assert!((got - s).abs() < 1e-4, "{s} -> {got}");
        }
        let along = Ray { origin: DVec3::new(0.0, 0.0, 5.0), dir: DVec3::NEG_Z };
        assert_eq!(axis_param(&along, DVec3::ZERO, DVec3::Z), None);
    }

    #[test]
    fn a_plane_handle_follows_the_pointer_in_its_plane_and_squares_seen_edge_on_are_hidden() {
        let cam = Camera::perspective("p", DVec3::new(3.0, 4.0, 6.0), DVec3::ZERO, 45.0);
        let rect = Rect::from_min_size(Pos2::ZERO, egui::vec2(640.0, 480.0));
        let map = ScreenMap::new(&cam, rect, 640.0 / 480.0);
        let target = DVec3::new(1.0, 0.0, -0.5);
        let ray = map.ray(map.project(target).unwrap()).unwrap();
        let got = Handle::Plane(Axis::Y).point(&ray, DVec3::ZERO).unwrap();
        assert!((got - target).length() < 1e-4, "{got}");
        let g = Gizmo::new(DVec3::ZERO, &map);
        assert_eq!(g.squares(&map).len(), 3);
        let (_, q) = g.squares(&map).into_iter().find(|(n, _)| *n == Axis::Y).unwrap();
        let centre = Pos2::new(q.iter().map(|p| p.x).sum::<f32>() / 4.0, q.iter().map(|p| p.y).sum::<f32>() / 4.0);
        assert_eq!(g.grab(&map, centre), Some(Handle::Plane(Axis::Y)));
        let front = Camera::orthographic("f", DVec3::new(0.0, 0.0, 9.0), DVec3::ZERO, 4.0);
        let fmap = ScreenMap::new(&front, rect, 640.0 / 480.0);
        let names: Vec<Axis> = Gizmo::new(DVec3::ZERO, &fmap).squares(&fmap).into_iter().map(|(n, _)| n).collect();
        assert_eq!(names, vec![Axis::Z], "only the XY square faces a front view");
    }

    #[test]
    fn a_ring_turn_matches_its_preview_and_keeps_the_origin() {
        let mut n = Node::new("b", NodeKind::Body(Body::preset("cone", Segments::default())));
        n.transform = Transform { rotate: Rotation::Euler([10.0, 20.0, 0.0]), ..Transform::translation(1.0, 2.0, 3.0) };
        let scene = Scene { nodes: vec![n], ..Scene::default() };
        let angle = 0.7;
        let turned = rotated(&scene, &[0], DVec3::Y, angle).unwrap();
        let before = scene.nodes[0].transform.matrix();
        let after = turned.nodes[0].transform.matrix();
        let preview = turn_about(DVec3::new(1.0, 2.0, 3.0), DVec3::Y, angle) * before;
        for p in [DVec3::ZERO, DVec3::X, DVec3::new(0.3, 1.0, -2.0)] {
            let (a, b) = (after.transform_point3(p), preview.transform_point3(p));
            assert!((a - b).length() < 1e-9, "{a} vs {b}");
        }
        assert_eq!(turned.nodes[0].transform.translate, [1.0, 2.0, 3.0]);
        let q = angle_about(DVec3::Y, DVec3::X, DVec3::new(0.0, 5.0, -1.0));
        assert!((q - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{q}");
    }

    #[test]
    fn snapped_turns_are_stored_as_whole_degrees_and_give_exact_quarter_turns() {
        let n = Node::new("b", NodeKind::Body(Body::preset("cylinder", Segments::default())));
        let scene = Scene { nodes: vec![n], ..Scene::default() };
        // What a Ctrl drag gives: a multiple of the 5° step, in radians.
        let quarter = snapped(1.55, ANGLE_STEP);
        assert_eq!(quarter, std::f64::consts::FRAC_PI_2);
        let about_x = rotated(&scene, &[0], DVec3::X, quarter).unwrap();
        assert_eq!(about_x.nodes[0].transform.rotate, Rotation::Euler([90.0, 0.0, 0.0]));
        // The cylinder's axis (+Y) lies exactly along +Z: flush caps stay flush.
        assert_eq!(about_x.nodes[0].transform.matrix().transform_vector3(DVec3::Y), DVec3::Z);
        let then_z = rotated(&about_x, &[0], DVec3::Z, snapped(-0.79, ANGLE_STEP)).unwrap();
        let Rotation::Euler(e) = then_z.nodes[0].transform.rotate else { panic!() };
        assert!(e.iter().all(|d| d.fract() == 0.0), "{e:?}");
        // Angles off a whole degree are kept as they are.
        let free = rotated(&scene, &[0], DVec3::X, 0.3).unwrap();
        assert_eq!(free.nodes[0].transform.rotate, Rotation::Euler([0.3f64.to_degrees(), 0.0, 0.0]));
    }

    #[test]
    fn a_child_of_a_rotated_composite_moves_along_the_world_axis() {
        let child = Node::new("c", NodeKind::Body(Body::preset("sphere", Segments::default())));
        let mut group = Node::new("g", NodeKind::Composite(Composite { op: Op::Union, children: vec![child] }));
        group.transform =
            Transform { rotate: Rotation::Euler([0.0, 90.0, 0.0]), ..Transform::translation(1.0, 0.0, 0.0) };
        let scene = Scene { nodes: vec![group], ..Scene::default() };
        let before = node_origin(&scene, &[0, 0]).unwrap();
        let after = node_origin(&moved(&scene, &[0, 0], DVec3::new(2.0, 0.0, 0.0)).unwrap(), &[0, 0]).unwrap();
        assert!((after - before - DVec3::new(2.0, 0.0, 0.0)).length() < 1e-12, "{before} -> {after}");
    }

    #[test]
    fn a_ray_meets_the_sphere_on_its_near_side_or_at_the_nearest_point() {
        let c = DVec3::new(1.0, 0.0, 0.0);
        let hit = on_sphere(&Ray { origin: DVec3::new(1.0, 0.0, 10.0), dir: DVec3::NEG_Z }, c, 2.0);
        assert!((hit - DVec3::new(1.0, 0.0, 2.0)).length() < 1e-12);
        let miss = on_sphere(&Ray { origin: DVec3::new(1.0, 5.0, 10.0), dir: DVec3::NEG_Z }, c, 2.0);
        assert!((miss - DVec3::new(1.0, 2.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn dragging_a_directional_light_handle_aims_it_at_the_centre() {
        let light = Light::directional(DVec3::new(0.0, -1.0, 0.0));
        let c = DVec3::new(1.0, 0.0, 0.0);
        assert_eq!(light_anchor(&light, c, 5.0), Some(DVec3::new(1.0, 5.0, 0.0)));
        let l = light_at(&light, DVec3::new(1.0, 0.0, 5.0), c);
        assert_eq!(l.kind, LightKind::Directional { direction: DVec3::new(0.0, 0.0, -5.0) });
        assert_eq!(light_anchor(&Light::ambient(1.0), c, 5.0), None);
    }
}
