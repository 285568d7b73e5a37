//! Exact self-intersection check: which triangles of a mesh meet other than along what they share.
//!
//! This is the oracle that checks the boolean kernel, so it shares no code with it: a bounding-volume
//! hierarchy over triangle boxes finds candidate pairs, and every decision after that is a sign of
//! [`orient3d`] or [`orient2d`] on the input coordinates — no epsilons, coplanar overlaps included.
//!
//! What two triangles *share* is decided by position (bitwise-equal coordinates), not by index: the
//! kernel splits a vertex where the exact result touches itself (two cubes meeting along an edge), so
//! the output has distinct vertices at one point, and the surface meeting itself there is correct.
//! A contact is improper when the closed triangles have a common point outside the convex hull of
//! their shared positions:
//! - nothing shared: any common point at all;
//! - one shared point `v`: a common point other than `v`;
//! - a shared edge: a common point off that edge, which for non-degenerate triangles happens exactly
//!   when they are coplanar and lie on the same side of the edge (a fold);
//! - all three corners shared: a duplicated face, always improper.
//!
//! Triangles with out-of-range indices, non-finite coordinates or collinear corners are skipped:
//! [`Mesh::check_structure`] and [`Mesh::validity`] report those, and a segment has no side to
//! pierce.

use glam::{DVec2, DVec3};

use super::Mesh;
use crate::geom::{orient2d, orient3d, Aabb, Sign};

/// Two triangles of one mesh that intersect other than along their shared edge or vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SelfIntersection {
    /// First triangle index.
    pub a: usize,
    /// Second triangle index.
    pub b: usize,
}

/// All (or, with `limit`, the first `limit`) pairs of triangles that intersect improperly, with
/// `a < b`. Without a limit the pairs are sorted; the result is deterministic either way.
pub fn self_intersections(mesh: &Mesh, limit: Option<usize>) -> Vec<SelfIntersection> {
    let limit = limit.unwrap_or(usize::MAX);
    let mut found = Vec::new();
    if limit == 0 {
        return found;
    }
    let tris: Vec<Option<[DVec3; 3]>> = mesh.triangles.iter().map(|t| usable_corners(mesh, t)).collect();
    let items: Vec<(usize, Aabb)> =
        tris.iter().enumerate().filter_map(|(i, c)| c.map(|c| (i, Aabb::from_points(c)))).collect();
    let bvh = Bvh::build(items);
    bvh.overlapping_pairs(|i, j| {
        let (Some(ti), Some(tj)) = (tris[i], tris[j]) else {
            return true;
        };
        if improper_contact(&ti, &tj) {
            found.push(SelfIntersection { a: i.min(j), b: i.max(j) });
        }
        found.len() < limit
    });
    found.sort_unstable_by_key(|s| (s.a, s.b));
    found
}

/// True when two non-degenerate triangles meet other than along the positions they share (the test
/// [`self_intersections`] applies to each candidate pair). For checks of a few triangles against their
/// neighbourhood, such as the boolean kernel's check of the triangles it made.
pub fn triangles_meet_improperly(t: &[DVec3; 3], u: &[DVec3; 3]) -> bool {
    improper_contact(t, u)
}

/// The corners of triangle `t` when it takes part in the check (see the module docs).
fn usable_corners(mesh: &Mesh, t: &[u32; 3]) -> Option<[DVec3; 3]> {
    let mut c = [DVec3::ZERO; 3];
    for (k, &i) in t.iter().enumerate() {
        c[k] = *mesh.positions.get(i as usize)?;
    }
    if !c.iter().all(|p| p.is_finite()) || projection_of(&c).is_none() {
        return None;
    }
    Some(c)
}

/// True when the closed triangles `t` and `u` (both non-degenerate) meet outside what they share.
fn improper_contact(t: &[DVec3; 3], u: &[DVec3; 3]) -> bool {
    // For each corner of `t`, the index of the corner of `u` at the same position.
    let shared: Vec<(usize, usize)> = (0..3).filter_map(|i| (0..3).find(|&j| t[i] == u[j]).map(|j| (i, j))).collect();
    match shared.as_slice() {
        [] => triangles_meet(t, u),
        &[(i, j)] => meet_beyond_vertex(t, u, i, j),
        &[(i0, j0), (i1, j1)] => fold_over_edge(t[i0], t[i1], t[3 - i0 - i1], u[3 - j0 - j1]),
        _ => true,
    }
}

/// Closed triangles meet. For non-coplanar triangles the two chords on the planes' common line
/// overlap iff an endpoint of one lies in the other triangle, and every endpoint lies on an edge; the
/// coplanar case reduces the same way (containment shows up as an edge inside the other triangle).
fn triangles_meet(t: &[DVec3; 3], u: &[DVec3; 3]) -> bool {
    let side_t: [Sign; 3] = u.map(|p| orient3d(t[0], t[1], t[2], p));
    if all_strictly_same(&side_t) {
        return false;
    }
    let side_u: [Sign; 3] = t.map(|p| orient3d(u[0], u[1], u[2], p));
    if all_strictly_same(&side_u) {
        return false;
    }
    let (bt, bu) = (Aabb::from_points(*t), Aabb::from_points(*u));
    let edge_meets = |p: DVec3, q: DVec3, other: &[DVec3; 3], bo: &Aabb| {
        Aabb::from_points([p, q]).overlaps(bo) && segment_meets_triangle(p, q, other)
    };
    (0..3).any(|k| edge_meets(t[k], t[(k + 1) % 3], u, &bu)) || (0..3).any(|k| edge_meets(u[k], u[(k + 1) % 3], t, &bt))
}

/// `t[i]` and `u[j]` are the same point `v`. Any other common point either lies on an edge opposite
/// `v` (then that edge meets the other triangle), or the intersection runs along an edge from `v` into
/// the other triangle (then that edge's far corner lies in the other's plane, inside its wedge at `v`).
///
/// Bounding boxes (exact comparisons) filter each test first: this matters for cap fans, where every
/// pair of triangles shares the apex and, once rotated, is nearly coplanar — the costly case for the
/// adaptive predicates.
fn meet_beyond_vertex(t: &[DVec3; 3], u: &[DVec3; 3], i: usize, j: usize) -> bool {
    let (v, t1, t2) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
    let (u1, u2) = (u[(j + 1) % 3], u[(j + 2) % 3]);
    let (bt, bu) = (Aabb::from_points(*t), Aabb::from_points(*u));
    let (et, eu) = (Aabb::from_points([t1, t2]), Aabb::from_points([u1, u2]));
    // A corner `p` in the other's wedge lies in that triangle, or the segment from `v` to it leaves
    // the triangle through the opposite edge: either way the boxes below overlap.
    let wedge_candidate = |p: DVec3, other: &Aabb, opposite: &Aabb| {
        Aabb::from_points([p]).overlaps(other) || Aabb::from_points([v, p]).overlaps(opposite)
    };
    (et.overlaps(&bu) && segment_meets_triangle(t1, t2, u))
        || (eu.overlaps(&bt) && segment_meets_triangle(u1, u2, t))
        || [t1, t2].iter().any(|&p| wedge_candidate(p, &bu, &eu) && in_wedge(v, u1, u2, p))
        || [u1, u2].iter().any(|&p| wedge_candidate(p, &bt, &et) && in_wedge(v, t1, t2, p))
}

/// Two triangles on the common edge `e0 e1` with far corners `a` and `b` overlap beyond the edge iff
/// they are coplanar with `a` and `b` on the same side of the edge.
fn fold_over_edge(e0: DVec3, e1: DVec3, a: DVec3, b: DVec3) -> bool {
    if orient3d(e0, e1, a, b) != Sign::Zero {
        return false;
    }
    let Some(proj) = projection_of(&[e0, e1, a]) else {
        return false;
    };
    let side_a = orient2d(proj(e0), proj(e1), proj(a));
    let side_b = orient2d(proj(e0), proj(e1), proj(b));
    side_a == side_b
}

/// `p` lies in the plane of triangle `v a b` and in its closed wedge (cone) at `v`, `p ≠ v`.
fn in_wedge(v: DVec3, a: DVec3, b: DVec3, p: DVec3) -> bool {
    if orient3d(v, a, b, p) != Sign::Zero {
        return false;
    }
    let Some(proj) = projection_of(&[v, a, b]) else {
        return false;
    };
    let (v, a, b, p) = (proj(v), proj(a), proj(b), proj(p));
    let s = orient2d(v, a, b);
    // The wedge's angle is below π, so it is the intersection of the two closed half-planes.
    let left_of_va = orient2d(v, a, p);
    let right_of_vb = orient2d(v, b, p);
    (left_of_va == s || left_of_va == Sign::Zero) && (right_of_vb == s.flipped() || right_of_vb == Sign::Zero)
}

/// The closed segment `p q` and the closed non-degenerate triangle `t` have a common point.
fn segment_meets_triangle(p: DVec3, q: DVec3, t: &[DVec3; 3]) -> bool {
    let sp = orient3d(t[0], t[1], t[2], p);
    let sq = orient3d(t[0], t[1], t[2], q);
    if sp == sq && sp != Sign::Zero {
        return false;
    }
    let Some(proj) = projection_of(t) else {
        return false;
    };
    let t2 = t.map(proj);
    match (sp, sq) {
        (Sign::Zero, Sign::Zero) => segment_meets_triangle_2d(proj(p), proj(q), &t2),
        (Sign::Zero, _) => point_in_triangle_2d(proj(p), &t2),
        (_, Sign::Zero) => point_in_triangle_2d(proj(q), &t2),
        _ => {
            // The segment crosses the plane at one inner point; it is inside iff the segment passes
            // on the inner side of (or through) all three edge lines.
            let s = [0, 1, 2].map(|k| orient3d(p, q, t[k], t[(k + 1) % 3]));
            !(s.contains(&Sign::Positive) && s.contains(&Sign::Negative))
        }
    }
}

/// Closed segment against closed triangle, all in one plane.
fn segment_meets_triangle_2d(p: DVec2, q: DVec2, t: &[DVec2; 3]) -> bool {
    point_in_triangle_2d(p, t)
        || point_in_triangle_2d(q, t)
        || (0..3).any(|k| segments_meet_2d(p, q, t[k], t[(k + 1) % 3]))
}

/// `p` in the closed triangle `t` (either orientation, non-degenerate).
fn point_in_triangle_2d(p: DVec2, t: &[DVec2; 3]) -> bool {
    let s = orient2d(t[0], t[1], t[2]);
    (0..3).all(|k| {
        let o = orient2d(t[k], t[(k + 1) % 3], p);
        o == s || o == Sign::Zero
    })
}

/// Closed segments `p q` and `a b` (each of positive length) have a common point.
fn segments_meet_2d(p: DVec2, q: DVec2, a: DVec2, b: DVec2) -> bool {
    let (o1, o2) = (orient2d(p, q, a), orient2d(p, q, b));
    let (o3, o4) = (orient2d(a, b, p), orient2d(a, b, q));
    if o1 != o2 && o3 != o4 && o1 != Sign::Zero && o2 != Sign::Zero && o3 != Sign::Zero && o4 != Sign::Zero {
        return true;
    }
    (o1 == Sign::Zero && on_collinear_segment(a, p, q))
        || (o2 == Sign::Zero && on_collinear_segment(b, p, q))
        || (o3 == Sign::Zero && on_collinear_segment(p, a, b))
        || (o4 == Sign::Zero && on_collinear_segment(q, a, b))
}

/// For `x` known to be collinear with `a b`: `x` lies on the closed segment (exact: only compares).
fn on_collinear_segment(x: DVec2, a: DVec2, b: DVec2) -> bool {
    x.x >= a.x.min(b.x) && x.x <= a.x.max(b.x) && x.y >= a.y.min(b.y) && x.y <= a.y.max(b.y)
}

/// True when all three signs are the same and non-zero.
fn all_strictly_same(s: &[Sign; 3]) -> bool {
    s[0] != Sign::Zero && s[0] == s[1] && s[1] == s[2]
}

/// A projection onto a coordinate plane under which the triangle stays non-degenerate, trying the
/// plane most nearly parallel to it first (any such projection is an affine bijection of the
/// triangle's plane, so it preserves every incidence the 2D tests look at). `None`: collinear corners.
fn projection_of(t: &[DVec3; 3]) -> Option<fn(DVec3) -> DVec2> {
    let n = (t[1] - t[0]).cross(t[2] - t[0]).abs();
    let xy: fn(DVec3) -> DVec2 = |p| DVec2::new(p.x, p.y);
    let yz: fn(DVec3) -> DVec2 = |p| DVec2::new(p.y, p.z);
    let zx: fn(DVec3) -> DVec2 = |p| DVec2::new(p.z, p.x);
    let mut order = [(n.z, xy), (n.x, yz), (n.y, zx)];
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    order.into_iter().map(|(_, f)| f).find(|f| orient2d(f(t[0]), f(t[1]), f(t[2])) != Sign::Zero)
}

/// A binary bounding-volume hierarchy over triangle boxes, split at the median of the longest axis.
struct Bvh {
    nodes: Vec<Node>,
    items: Vec<(usize, Aabb)>,
}

/// A node: its box and either two children or a range of `items`.
struct Node {
    bbox: Aabb,
    kind: NodeKind,
}

/// Inner node or leaf.
enum NodeKind {
    Inner(usize, usize),
    Leaf(usize, usize),
}

/// Triangles per leaf: small enough that all-pairs inside a leaf is cheap.
const LEAF_SIZE: usize = 8;

impl Bvh {
    fn build(mut items: Vec<(usize, Aabb)>) -> Bvh {
        let mut nodes = Vec::with_capacity(2 * items.len() / LEAF_SIZE + 1);
        if !items.is_empty() {
            let n = items.len();
            Self::build_range(&mut nodes, &mut items, 0, n);
        }
        Bvh { nodes, items }
    }

    /// Builds the subtree over `items[lo..hi]` and returns its node index.
    fn build_range(nodes: &mut Vec<Node>, items: &mut [(usize, Aabb)], lo: usize, hi: usize) -> usize {
        let bbox = items[lo..hi].iter().fold(Aabb::EMPTY, |b, it| b.union(it.1));
        let id = nodes.len();
        nodes.push(Node { bbox, kind: NodeKind::Leaf(lo, hi) });
        if hi - lo <= LEAF_SIZE {
            return id;
        }
        let size = bbox.size();
        let axis = if size.x >= size.y && size.x >= size.z {
            0
        } else if size.y >= size.z {
            1
        } else {
            2
        };
        let mid = lo + (hi - lo) / 2;
        // Ties broken by triangle index so the tree (and the output order) is deterministic.
        items[lo..hi].select_nth_unstable_by(mid - lo, |a, b| {
            a.1.center()[axis].total_cmp(&b.1.center()[axis]).then(a.0.cmp(&b.0))
        });
        let left = Self::build_range(nodes, items, lo, mid);
        let right = Self::build_range(nodes, items, mid, hi);
        nodes[id].kind = NodeKind::Inner(left, right);
        id
    }

    /// Calls `visit(i, j)` once for every pair of distinct items whose boxes overlap; stops when
    /// `visit` returns false.
    fn overlapping_pairs(&self, mut visit: impl FnMut(usize, usize) -> bool) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = vec![(0usize, 0usize)];
        while let Some((x, y)) = stack.pop() {
            let (nx, ny) = (&self.nodes[x], &self.nodes[y]);
            if x != y && !nx.bbox.overlaps(&ny.bbox) {
                continue;
            }
            match (&nx.kind, &ny.kind) {
                (NodeKind::Leaf(a0, a1), NodeKind::Leaf(b0, b1)) => {
                    for ia in *a0..*a1 {
                        let start = if x == y { ia + 1 } else { *b0 };
                        for ib in start..*b1 {
                            let (ta, tb) = (&self.items[ia], &self.items[ib]);
                            if ta.1.overlaps(&tb.1) && !visit(ta.0, tb.0) {
                                return;
                            }
                        }
                    }
                }
                (NodeKind::Inner(l, r), _) if x == y => {
                    stack.extend([(*l, *r), (*r, *r), (*l, *l)]);
                }
                (NodeKind::Inner(l, r), NodeKind::Leaf(..)) => stack.extend([(*r, y), (*l, y)]),
                (NodeKind::Leaf(..), NodeKind::Inner(l, r)) => stack.extend([(x, *r), (x, *l)]),
                (NodeKind::Inner(l, r), NodeKind::Inner(l2, r2)) => {
                    // Descend the bigger box first so the boxes compared stay of similar size.
                    if nx.bbox.size().length_squared() >= ny.bbox.size().length_squared() {
                        stack.extend([(*r, y), (*l, y)]);
                    } else {
                        stack.extend([(x, *r2), (x, *l2)]);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::{DMat4, DVec3};

    use super::*;
    use crate::mesh::test_shapes::{cube, cube_at, square_torus};
    use crate::mesh::SourceTag;

    fn tri_mesh(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Mesh {
        Mesh::from_triangles(positions, triangles, SourceTag(0))
    }

    #[test]
    fn closed_cube_has_no_self_intersections() {
        assert!(self_intersections(&cube(1.0), None).is_empty());
        assert!(self_intersections(&square_torus(), None).is_empty());
    }

    #[test]
    fn interpenetrating_cubes_are_found() {
        let mut m = cube(1.0);
        m.append(&cube_at(DVec3::splat(0.5), 1.0));
        let found = self_intersections(&m, None);
        assert!(!found.is_empty());
        assert!(found.iter().all(|s| s.a < 12 && s.b >= 12), "{found:?}");
        assert_eq!(self_intersections(&m, Some(1)).len(), 1);
    }

    #[test]
    fn rotated_interpenetrating_cube_is_found() {
        let mut m = cube(1.0);
        let r = DMat4::from_translation(DVec3::splat(0.5)) * DMat4::from_rotation_y(0.3);
        m.append(&cube(1.0).transformed(&r));
        assert!(!self_intersections(&m, Some(1)).is_empty());
    }

    #[test]
    fn fold_over_shared_edge_is_found() {
        // Two triangles on edge 0-1, both on the same side in the z = 0 plane.
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::new(0.2, 1.0, 0.0), DVec3::new(0.8, 0.5, 0.0)];
        let m = tri_mesh(p.clone(), vec![[0, 1, 2], [1, 0, 3]]);
        assert_eq!(self_intersections(&m, None), vec![SelfIntersection { a: 0, b: 1 }]);
        // The same edge with the second triangle on the other side is a proper fold-out.
        let mut p2 = p;
        p2[3].y = -0.5;
        assert!(self_intersections(&tri_mesh(p2, vec![[0, 1, 2], [1, 0, 3]]), None).is_empty());
    }

    #[test]
    fn coplanar_overlap_without_shared_vertices_is_found() {
        let p = vec![
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::new(0.5, 0.5, 0.0),
            DVec3::new(0.6, 0.5, 0.0),
            DVec3::new(0.5, 0.6, 0.0),
        ];
        // Small triangle strictly inside the big one: no edge crossings, containment only.
        let m = tri_mesh(p, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(self_intersections(&m, None).len(), 1);
    }

    #[test]
    fn touching_at_shared_vertex_only_is_not_an_intersection() {
        // Two triangles meeting at vertex 0 only, in different planes, and a coplanar pair too.
        let p = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::new(-1.0, 0.0, 1.0),
            DVec3::new(-1.0, 0.0, -1.0),
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(0.0, -1.0, 0.0),
        ];
        let m = tri_mesh(p, vec![[0, 1, 2], [0, 3, 4], [0, 5, 6]]);
        assert!(self_intersections(&m, None).is_empty());
    }

    #[test]
    fn touching_at_a_vertex_without_sharing_it_is_found() {
        // Triangle 1's corner lies in the interior of triangle 0.
        let p = vec![
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::new(0.5, 0.5, 0.0),
            DVec3::new(0.5, 0.5, 1.0),
            DVec3::new(1.5, 0.5, 1.0),
        ];
        let m = tri_mesh(p, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(self_intersections(&m, None).len(), 1);
    }

    #[test]
    fn shared_vertex_with_edge_running_into_the_other_is_found() {
        // Both triangles at vertex 0 in the z = 0 plane, with overlapping wedges.
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0), DVec3::new(1.0, 2.0, 0.0)];
        let m = tri_mesh(p, vec![[0, 1, 2], [0, 3, 4]]);
        assert_eq!(self_intersections(&m, None).len(), 1);
        // A triangle standing on vertex 0 whose edge lies in the other's plane, inside its wedge.
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(0.1, 0.1, 0.0), DVec3::new(0.0, 0.0, 1.0)];
        let m = tri_mesh(p, vec![[0, 1, 2], [0, 3, 4]]);
        assert_eq!(self_intersections(&m, None).len(), 1);
    }

    #[test]
    fn thin_spike_piercing_a_face_is_found() {
        // A closed tetrahedral spike standing on the cube's bottom and poking out through its top.
        let mut m = cube(1.0);
        let base = m.positions.len() as u32;
        m.positions.extend([
            DVec3::new(0.5, 0.5, 0.5),
            DVec3::new(0.501, 0.5, 0.5),
            DVec3::new(0.5, 0.501, 0.5),
            DVec3::new(0.5005, 0.5005, 3.0),
        ]);
        let (a, b, c, d) = (base, base + 1, base + 2, base + 3);
        for t in [[a, c, b], [a, b, d], [b, c, d], [c, a, d]] {
            m.triangles.push(t);
            m.tags.push(SourceTag(1));
        }
        let found = self_intersections(&m, None);
        assert!(!found.is_empty());
        // Only the top face (z = 1, triangles 2 and 3) is pierced, by the spike's three side faces.
        assert!(found.iter().all(|s| (s.a == 2 || s.a == 3) && s.b >= 12), "{found:?}");
    }

    #[test]
    fn split_vertices_at_one_position_count_as_shared() {
        // Two cubes touching along an edge, vertices not welded: the contact is the shared edge.
        let mut m = cube(1.0);
        m.append(&cube_at(DVec3::new(1.0, 1.0, 0.0), 1.0));
        assert!(self_intersections(&m, None).is_empty());
        // Touching at one corner, likewise.
        let mut m = cube(1.0);
        m.append(&cube_at(DVec3::ONE, 1.0));
        assert!(self_intersections(&m, None).is_empty());
        // But face contact (coplanar overlap) is improper.
        let mut m = cube(1.0);
        m.append(&cube_at(DVec3::new(1.0, 0.25, 0.25), 0.5));
        assert!(!self_intersections(&m, None).is_empty());
    }

    #[test]
    fn duplicated_face_is_found_and_degenerate_ones_are_skipped() {
        let mut m = cube(1.0);
        m.triangles.push(m.triangles[0]);
        m.tags.push(SourceTag(0));
        assert_eq!(self_intersections(&m, None), vec![SelfIntersection { a: 0, b: 12 }]);
        let mut m = cube(1.0);
        m.positions.push(DVec3::new(0.5, 0.5, 0.0));
        m.triangles.push([0, 3, 8]);
        m.triangles.push([0, 1, 99]);
        m.tags.extend([SourceTag(0), SourceTag(0)]);
        assert!(self_intersections(&m, None).is_empty());
    }

    #[test]
    fn exactness_on_a_nearly_touching_pair() {
        // The second triangle's corner is one ulp above the first's plane: no contact; exactly on it:
        // contact. A tolerance would get one of the two wrong.
        let z = 1.0f64;
        let above = f64::from_bits(z.to_bits() + 1);
        let mk = |h: f64| {
            tri_mesh(
                vec![
                    DVec3::new(0.0, 0.0, z),
                    DVec3::new(1.0, 0.0, z),
                    DVec3::new(0.0, 1.0, z),
                    DVec3::new(0.25, 0.25, h),
                    DVec3::new(0.25, 0.25, 2.0),
                    DVec3::new(0.5, 0.25, 2.0),
                ],
                vec![[0, 1, 2], [3, 4, 5]],
            )
        };
        assert!(self_intersections(&mk(above), None).is_empty());
        assert_eq!(self_intersections(&mk(z), None).len(), 1);
    }

    #[test]
    fn broadphase_finds_the_same_pairs_as_all_pairs() {
        // A soup of small triangles on a coarse lattice: many shared vertices, coplanar pairs and
        // exact touches, so every branch of the exact test is exercised through the BVH.
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut next = |n: u64| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) % n
        };
        let lattice = |i: u64| DVec3::new((i % 5) as f64, ((i / 5) % 5) as f64, (i / 25) as f64) * 0.5;
        let positions: Vec<DVec3> = (0..125).map(lattice).collect();
        let mut triangles = Vec::new();
        while triangles.len() < 400 {
            let t = [next(125) as u32, next(125) as u32, next(125) as u32];
            let c = t.map(|i| positions[i as usize]);
            // Keep triangles small so that the broadphase prunes something.
            if c.iter().all(|p| (*p - c[0]).length() <= 1.0) {
                triangles.push(t);
            }
        }
        let m = tri_mesh(positions, triangles);
        let fast = self_intersections(&m, None);
        let mut slow = Vec::new();
        for i in 0..m.triangles.len() {
            for j in i + 1..m.triangles.len() {
                let (Some(a), Some(b)) = (usable_corners(&m, &m.triangles[i]), usable_corners(&m, &m.triangles[j]))
                else {
                    continue;
                };
                if improper_contact(&a, &b) {
                    slow.push(SelfIntersection { a: i, b: j });
                }
            }
        }
        assert!(!slow.is_empty());
        assert_eq!(fast, slow);
    }

    #[test]
    fn contact_test_is_symmetric() {
        let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
        let tris = [
            [p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0), p(0.0, 1.0, 0.0)],
            [p(0.0, 0.0, 0.0), p(0.5, 0.5, 0.0), p(0.0, 0.0, 1.0)],
            [p(1.0, 0.0, 0.0), p(0.0, 1.0, 0.0), p(1.0, 1.0, 0.0)],
            [p(1.0, 0.0, 0.0), p(0.0, 1.0, 0.0), p(0.25, 0.25, 0.0)],
            [p(0.25, 0.25, -1.0), p(0.25, 0.25, 1.0), p(2.0, 2.0, 0.0)],
            [p(0.5, 0.5, 0.0), p(2.0, 0.0, 0.0), p(0.0, 2.0, 0.0)],
        ];
        for a in &tris {
            for b in &tris {
                if a != b {
                    assert_eq!(improper_contact(a, b), improper_contact(b, a), "{a:?} {b:?}");
                }
            }
        }
        // Edge shared, coplanar, same side: a fold. Opposite side: proper.
        assert!(improper_contact(&tris[0], &tris[3]));
        assert!(!improper_contact(&tris[0], &tris[2]));
    }
}
