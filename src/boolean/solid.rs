//! Exact point-in-solid test: ray parity against the input triangles with exact predicates.
//!
//! The ray is the segment from the query point to a far point outside the mesh's box. A crossing is
//! decided by `orient3d` alone (the endpoints on opposite sides of the triangle's plane, the segment on the
//! same side of all three edge lines). When the segment meets an edge or a vertex exactly, the answer could
//! be wrong, so another direction is tried — no epsilon, only a symbolic re-pick.
//!
//! A boolean asks few questions (one per patch), often only a handful on meshes of 100k triangles, so
//! the first queries scan all triangles with a box filter (a few nanoseconds each, since the first rays
//! run nearly along a coordinate axis and their box is thin); only when many queries come is a
//! bounding-volume hierarchy (f64 boxes, inflated, used only as a filter) built to keep each ray
//! logarithmic. Which path answers never changes the answer: both count the same exact crossings.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use glam::DVec3;

use crate::geom::{orient3d, Aabb, Sign};
use crate::mesh::Mesh;

use super::coplanar::{project, projection_of};

/// Where a point is with respect to a closed mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    /// Strictly inside.
    Inside,
    /// Strictly outside.
    Outside,
    /// On the surface.
    OnSurface,
}

/// A node of the hierarchy: children `a, b` or, for a leaf, triangles `items[a..b]`.
#[derive(Clone, Copy, Debug)]
struct Node {
    bbox: Aabb,
    a: u32,
    b: u32,
    leaf: bool,
}

/// A closed input mesh prepared for point queries.
pub(crate) struct Solid<'a> {
    mesh: &'a Mesh,
    bbox: Aabb,
    /// Queries answered so far (decides when the hierarchy pays for itself).
    queries: AtomicUsize,
    tree: OnceLock<Tree>,
}

/// The hierarchy: `nodes[0]` is the root; leaves index `items`.
struct Tree {
    nodes: Vec<Node>,
    items: Vec<u32>,
}

const LEAF_SIZE: usize = 4;
/// Queries answered by a linear scan before the hierarchy is built (a scan costs about as much as a
/// tenth of a build).
const LINEAR_QUERIES: usize = 8;
/// The first directions run along ±X, ±Y, ±Z, tilted by at most this much in the other components.
const TILT: f64 = 1.0 / 64.0;
/// Directions tried before giving up (each degenerate hit is an exact coincidence; many in a row mean the
/// query point itself is special).
const MAX_TRIES: usize = 64;

impl<'a> Solid<'a> {
    /// Prepares `mesh` for queries (cheap: the hierarchy is built on demand).
    pub fn new(mesh: &'a Mesh) -> Solid<'a> {
        Solid { mesh, bbox: mesh.bbox(), queries: AtomicUsize::new(0), tree: OnceLock::new() }
    }

    /// The mesh queried.
    pub fn mesh(&self) -> &'a Mesh {
        self.mesh
    }

    /// Where `p` is; `None` only if every tried ray met an edge or vertex exactly.
    #[cfg(test)]
    pub fn side_of(&self, p: DVec3) -> Option<Side> {
        self.side_of_leaving(p, DVec3::ZERO)
    }

    /// [`Solid::side_of`], the rays first along the coordinate axes nearest to `normal` (a hint,
    /// any vector; zero for none): a point on a surface that lies within rounding of this mesh's, as
    /// a sliver's centroid does, has a ray along that surface skim past every triangle of the mesh
    /// near it, each decided by `orient3d` at full precision (a rotated tube's cap: 650 triangles a
    /// ray), where a ray leaving the surface meets a few. The answer is the same either way: only
    /// the cost of the rays changes.
    pub fn side_of_leaving(&self, p: DVec3, normal: DVec3) -> Option<Side> {
        if self.mesh.triangles.is_empty() || p.cmplt(self.bbox.min).any() || p.cmpgt(self.bbox.max).any() {
            return Some(Side::Outside);
        }
        let tree = if self.queries.fetch_add(1, Ordering::Relaxed) < LINEAR_QUERIES {
            self.tree.get()
        } else {
            Some(self.tree.get_or_init(|| Tree::new(self.mesh)))
        };
        let reach = 2.0 * (self.bbox.size().length() + (p - self.bbox.center()).length()) + 1.0;
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let axes = axis_order(normal);
        for i in 0..MAX_TRIES {
            let d = direction(axes.get(i).copied().unwrap_or(i), &mut seed);
            let q = p + d * reach;
            let cast = match tree {
                Some(tree) => self.cast(tree, p, q),
                None => self.scan(p, q),
            };
            match cast {
                Cast::Parity(odd) => return Some(if odd { Side::Inside } else { Side::Outside }),
                Cast::OnSurface => return Some(Side::OnSurface),
                Cast::Degenerate => continue,
            }
        }
        None
    }

    /// Parity of the crossings of `p q` with every triangle, filtered by boxes only.
    fn scan(&self, p: DVec3, q: DVec3) -> Cast {
        let seg = Aabb::from_points([p, q]);
        let mut odd = false;
        for t in 0..self.mesh.triangles.len() {
            let c = self.mesh.corners(t);
            let b = Aabb::from_points(c);
            // Both boxes are exact (minima and maxima of the coordinates), so a triangle the segment
            // meets has a box overlapping the segment's without any margin: most are rejected by that
            // before the slab test, which needs one for its rounded divisions.
            if !seg.overlaps(&b) || !segment_hits_box(p, q, &seg, &b) {
                continue;
            }
            match crossing(&c, p, q) {
                Hit::Miss => {}
                Hit::Cross => odd = !odd,
                Hit::OnSurface => return Cast::OnSurface,
                Hit::Degenerate => return Cast::Degenerate,
            }
        }
        Cast::Parity(odd)
    }

    /// Parity of the crossings of `p q`, walking the hierarchy.
    fn cast(&self, tree: &Tree, p: DVec3, q: DVec3) -> Cast {
        let seg = Aabb::from_points([p, q]);
        let mut odd = false;
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = tree.nodes[n as usize];
            if !segment_hits_box(p, q, &seg, &node.bbox) {
                continue;
            }
            if !node.leaf {
                stack.push(node.a);
                stack.push(node.b);
                continue;
            }
            for &t in &tree.items[node.a as usize..node.b as usize] {
                match crossing(&self.mesh.corners(t as usize), p, q) {
                    Hit::Miss => {}
                    Hit::Cross => odd = !odd,
                    Hit::OnSurface => return Cast::OnSurface,
                    Hit::Degenerate => return Cast::Degenerate,
                }
            }
        }
        Cast::Parity(odd)
    }
}

impl Tree {
    fn new(mesh: &Mesh) -> Tree {
        let boxes: Vec<Aabb> = (0..mesh.triangles.len()).map(|t| Aabb::from_points(mesh.corners(t))).collect();
        let centers: Vec<DVec3> = boxes.iter().map(Aabb::center).collect();
        let mut items: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * items.len() / LEAF_SIZE + 1);
        if !items.is_empty() {
            build(&boxes, &centers, &mut items, 0, &mut nodes);
        }
        Tree { nodes, items }
    }
}

enum Cast {
    Parity(bool),
    OnSurface,
    Degenerate,
}

enum Hit {
    Miss,
    Cross,
    OnSurface,
    Degenerate,
}

/// How segment `p q` (with `q` outside the mesh box) meets triangle `c`.
fn crossing(c: &[DVec3; 3], p: DVec3, q: DVec3) -> Hit {
    let s1 = orient3d(c[0], c[1], c[2], p);
    let s2 = orient3d(c[0], c[1], c[2], q);
    if s1 == Sign::Zero {
        if point_in_coplanar_triangle(c, p) {
            return Hit::OnSurface;
        }
        return if s2 == Sign::Zero { Hit::Degenerate } else { Hit::Miss };
    }
    if s2 == Sign::Zero || s1 == s2 {
        // q is outside the box, so touching the plane at q cannot be inside the triangle.
        return Hit::Miss;
    }
    let e = [orient3d(p, q, c[0], c[1]), orient3d(p, q, c[1], c[2]), orient3d(p, q, c[2], c[0])];
    let pos = e.iter().filter(|&&s| s == Sign::Positive).count();
    let neg = e.iter().filter(|&&s| s == Sign::Negative).count();
    if pos > 0 && neg > 0 {
        Hit::Miss
    } else if pos == 3 || neg == 3 {
        Hit::Cross
    } else {
        Hit::Degenerate
    }
}

/// `p` is in the closed triangle `c`, given that it lies in its plane.
fn point_in_coplanar_triangle(c: &[DVec3; 3], p: DVec3) -> bool {
    let Some((axis, o)) = projection_of(c) else {
        return false;
    };
    let q = c.map(|x| project(x, axis));
    let x = project(p, axis);
    (0..3).all(|k| crate::geom::orient2d(q[k], q[(k + 1) % 3], x).as_i32() * o >= 0)
}

/// The six axis directions of [`direction`] (`2k` along +axis `k`, `2k + 1` along −) in the order
/// [`Solid::side_of_leaving`] tries them: by the size of `normal`'s component along them, largest
/// first (ties in axis order), the one `normal` points to before its opposite; for a zero `normal`,
/// +X, −X, +Y, −Y, +Z, −Z.
fn axis_order(normal: DVec3) -> [usize; 6] {
    let mut axes = [0, 1, 2];
    axes.sort_by(|&a, &b| normal[b].abs().total_cmp(&normal[a].abs()));
    let mut out = [0; 6];
    for (j, &k) in axes.iter().enumerate() {
        let first = if normal[k] < 0.0 { 2 * k + 1 } else { 2 * k };
        out[2 * j] = first;
        out[2 * j + 1] = first ^ 1;
    }
    out
}

/// The `i`-th ray direction: first the six axis directions, each tilted by small pseudo-random amounts
/// (so the ray's box is thin and filters well, yet the ray is not special), then random directions.
fn direction(i: usize, seed: &mut u64) -> DVec3 {
    if i < 6 {
        let r = random_direction(seed) * TILT;
        let mut d = r;
        let sign = if i.is_multiple_of(2) { 1.0 } else { -1.0 };
        d[i / 2] = sign;
        return d.normalize();
    }
    random_direction(seed)
}

/// A unit direction from a fixed pseudo-random sequence (never axis-aligned in practice).
fn random_direction(seed: &mut u64) -> DVec3 {
    loop {
        let mut next = || {
            *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let d = DVec3::new(next(), next(), next());
        let l = d.length();
        if l > 0.1 && l <= 1.0 {
            return d / l;
        }
    }
}

/// Conservative slab test of segment `p q` against a box (inflated; a filter only).
fn segment_hits_box(p: DVec3, q: DVec3, seg: &Aabb, b: &Aabb) -> bool {
    let scale = b.min.abs().max(b.max.abs()).max(p.abs()).max(q.abs()).max_element();
    let m = DVec3::splat(scale * 1e-9 + f64::MIN_POSITIVE);
    let (lo, hi) = (b.min - m, b.max + m);
    if !seg.overlaps(&Aabb { min: lo, max: hi }) {
        return false;
    }
    let d = q - p;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for i in 0..3 {
        if d[i] == 0.0 {
            if p[i] < lo[i] || p[i] > hi[i] {
                return false;
            }
            continue;
        }
        let (a, c) = ((lo[i] - p[i]) / d[i], (hi[i] - p[i]) / d[i]);
        let (a, c) = (a.min(c), a.max(c));
        t0 = t0.max(a - 1e-9);
        t1 = t1.min(c + 1e-9);
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Median-split hierarchy over `items` (indices into `boxes` and their `centers`); returns the node index.
fn build(boxes: &[Aabb], centers: &[DVec3], items: &mut [u32], offset: usize, nodes: &mut Vec<Node>) -> u32 {
    let bbox = items.iter().fold(Aabb::EMPTY, |b, &t| b.union(boxes[t as usize]));
    let me = nodes.len() as u32;
    nodes.push(Node { bbox, a: offset as u32, b: (offset + items.len()) as u32, leaf: true });
    if items.len() <= LEAF_SIZE {
        return me;
    }
    let size = bbox.size();
    let axis = if size.x >= size.y && size.x >= size.z {
        0
    } else if size.y >= size.z {
        1
    } else {
        2
    };
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |&x, &y| {
        let (cx, cy) = (centers[x as usize][axis], centers[y as usize][axis]);
        cx.total_cmp(&cy).then(x.cmp(&y))
    });
    let (left, right) = items.split_at_mut(mid);
    let a = build(boxes, centers, left, offset, nodes);
    let b = build(boxes, centers, right, offset + mid, nodes);
    nodes[me as usize] = Node { bbox, a, b, leaf: false };
    me
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{cube, square_torus};
    use crate::mesh::{uv_sphere, SourceTag};

    #[test]
    fn cube_classifies_inside_outside_and_surface() {
        let m = cube(1.0);
        let s = Solid::new(&m);
        assert_eq!(s.side_of(DVec3::splat(0.5)), Some(Side::Inside));
        assert_eq!(s.side_of(DVec3::splat(1.5)), Some(Side::Outside));
        assert_eq!(s.side_of(DVec3::new(0.5, 0.5, 1.0)), Some(Side::OnSurface));
        assert_eq!(s.side_of(DVec3::new(1.0, 1.0, 1.0)), Some(Side::OnSurface));
        // On the plane of a face but outside the cube.
        assert_eq!(s.side_of(DVec3::new(0.5, 1.0, 2.0)), Some(Side::Outside));
    }

    #[test]
    fn torus_hole_is_outside() {
        let m = square_torus();
        let s = Solid::new(&m);
        assert_eq!(s.side_of(DVec3::new(1.5, 1.5, 0.5)), Some(Side::Outside));
        assert_eq!(s.side_of(DVec3::new(0.5, 1.5, 0.5)), Some(Side::Inside));
    }

    #[test]
    fn scan_and_hierarchy_agree_and_answers_stay_after_the_switch() {
        let m = uv_sphere(DVec3::ZERO, 1.0, 32, 16, SourceTag(1)).expect("sphere");
        let s = Solid::new(&m);
        let tree = Tree::new(&m);
        let mut seed = 11u64;
        let mut inside = 0;
        for i in 0..4 * LINEAR_QUERIES {
            // Points along a line through the centre: inside, outside and a vertex-like pole.
            let p = DVec3::new(0.0, 1.4 * (i as f64 / (4 * LINEAR_QUERIES) as f64) - 0.7, 0.01 * i as f64);
            let q = p + random_direction(&mut seed) * 10.0;
            match (s.scan(p, q), s.cast(&tree, p, q)) {
                (Cast::Parity(x), Cast::Parity(y)) => assert_eq!(x, y, "{p}"),
                (Cast::OnSurface, Cast::OnSurface) | (Cast::Degenerate, Cast::Degenerate) => {}
                _ => panic!("scan and hierarchy disagree at {p}"),
            }
            let side = s.side_of(p);
            let expect = if p.length() < 0.98 { Side::Inside } else { Side::Outside };
            if p.length() < 0.98 || p.length() > 1.01 {
                assert_eq!(side, Some(expect), "{p}");
            }
            inside += usize::from(side == Some(Side::Inside));
        }
        assert!(inside > LINEAR_QUERIES);
        assert!(s.tree.get().is_some(), "many queries build the hierarchy");
    }

    #[test]
    fn rays_leaving_along_a_normal_give_the_same_sides() {
        // The axis order: by the normal's components, largest first, its own sign first; the plain
        // order for none.
        assert_eq!(axis_order(DVec3::ZERO), [0, 1, 2, 3, 4, 5]);
        assert_eq!(axis_order(DVec3::new(0.1, -0.9, 0.3)), [3, 2, 4, 5, 0, 1]);
        assert_eq!(axis_order(DVec3::new(-1.0, 1.0, 0.0)), [1, 0, 2, 3, 4, 5]);
        // Points inside, outside and on a sphere, each with random normals and with its own.
        let m = uv_sphere(DVec3::ZERO, 1.0, 24, 12, SourceTag(1)).expect("sphere");
        let s = Solid::new(&m);
        let mut seed = 5u64;
        for i in 0..200 {
            let p = match i % 3 {
                0 => random_direction(&mut seed) * 0.9,
                1 => random_direction(&mut seed) * 1.2,
                _ => m.positions[i % m.positions.len()],
            };
            let plain = s.side_of(p);
            assert!(plain.is_some(), "{p}");
            for n in [random_direction(&mut seed), p, -p] {
                assert_eq!(s.side_of_leaving(p, n), plain, "{p} {n}");
            }
        }
    }
}
