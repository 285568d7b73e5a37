//! Where a point lies on each input mesh, and where a merge of points puts the survivor.
//!
//! On one input a point has one *place*: an input vertex, the inside of an edge, or the inside of a
//! triangle (a [`Feat`]). Two names become one point only where rounding already made them alike (equal
//! bits, equal reference positions, no quantum left before an edge's end). The survivor then lies, up to
//! that rounding, on the closures of all the places it joins, so its place is their **meet**: the
//! feature spanned by the input vertices the closures have in common. Two edges of one fan meet at
//! their shared vertex, a triangle and one of its edges at that edge, two triangles across an edge at
//! that edge. Every triangle that held one of the joined points (and cuts ending there) still holds the
//! survivor, which is what the re-triangulation needs (seed 0xC0FFEE case 147: two names on two edges of
//! one fan, two ulps from the fan's vertex, placed alike in the other mesh's triangle; keeping either
//! one's edge left a cut on the other edge's triangle ending at a point it did not hold). Where the
//! closures are disjoint the names are far apart on that input, and the merge is refused.

use std::collections::hash_map::Entry;

use smallvec::SmallVec;

use super::{FxMap, Marks, Operands};

/// A feature of one input mesh, in its input vertex indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(super) enum Feat {
    /// An input vertex.
    Vertex(u32),
    /// The inside of an edge (sorted vertex pair).
    Edge([u32; 2]),
    /// The inside of a triangle.
    Tri(u32),
}

/// The vertices of the closure of `f`: the first `n` of the array.
fn closure(ops: &Operands, s: usize, f: Feat) -> ([u32; 3], usize) {
    match f {
        Feat::Vertex(v) => ([v, v, v], 1),
        Feat::Edge(e) => ([e[0], e[1], e[1]], 2),
        Feat::Tri(t) => (ops.tri(s, t), 3),
    }
}

/// The feature where closures of `f` and `g` (features of side `s`) meet; `None` when they are disjoint.
pub(super) fn meet(ops: &Operands, s: usize, f: Feat, g: Feat) -> Option<Feat> {
    if f == g {
        return Some(f);
    }
    let ((a, na), (b, nb)) = (closure(ops, s, f), closure(ops, s, g));
    // At most three: inline (one call per repeated mark of a point in `Places::build`).
    let mut common: SmallVec<[u32; 3]> = a[..na].iter().copied().filter(|v| b[..nb].contains(v)).collect();
    common.sort_unstable();
    common.dedup();
    match common[..] {
        [v] => Some(Feat::Vertex(v)),
        [u, w] => Some(Feat::Edge([u, w])),
        // Two distinct triangles on the same three vertices, or nothing in common.
        _ => None,
    }
}

/// Whether points `p` and `q`, neighbours on an edge of the other side whose parameters quantise alike
/// there (see `edge_table`), should merge because of where they lie on side `s`: inside two triangles
/// that meet at an edge. The usual pair is one edge crossing a ridge of side `s` twice, within an ulp,
/// once through each of the ridge's triangles (seed 9 case 3: B's wall diagonal just inside A's
/// ridge ring). Each crossing rounds onto the ridge's plane, on the same side of the ridge, and the two
/// slivers between the ridge and them fold onto each other. Nothing is left between them after the
/// rounding that already happened: on the edge they share one reference position (spread a quantum
/// apart only to keep the triangulation's points distinct), and across the ridge nothing lies between
/// two triangles of it. So they are one point, on the ridge edge where the triangles meet ([`meet`]),
/// and each triangle holds it on its edge. Points inside one triangle, or two triangles that meet at a
/// vertex only, are left alone (their own rules, or far apart on side `s`).
pub(super) fn alike_across_an_edge(ops: &Operands, places: &Places, s: usize, p: u32, q: u32) -> bool {
    match (places.get(s, p), places.get(s, q)) {
        (Some(Held::One(f @ Feat::Tri(t))), Some(Held::One(g @ Feat::Tri(u)))) if t != u => {
            matches!(meet(ops, s, f, g), Some(Feat::Edge(_)))
        }
        _ => false,
    }
}

/// Whether some point has two places among side `s`'s marks that may meet at an input vertex. Only
/// such a point can call for a merge of its own in [`Places::build`] (its places meeting at an input
/// vertex it is not): one place inside an edge or a triangle is no vertex, and the point of an input
/// vertex whose places meet at a vertex meets at that vertex itself (or its places conflict). Nor is
/// an edge with triangles it bounds: they meet inside the edge. (Interior points that rounded onto an
/// edge are marked on both, and on the 2048-segment coaxial revolve those alone built the places
/// for nothing: 0.6 ms.)
pub(super) fn two_places(ops: &Operands, s: usize, m: &Marks) -> bool {
    // Keyed by the marks' points only: a table over all point ids would cost more than the marks.
    let mut first: FxMap<u32, Feat> =
        FxMap::with_capacity_and_hasher(m.edge.len() + m.interior.len(), Default::default());
    let bounds = |e: [u32; 2], t: u32| {
        let tri = ops.tri(s, t);
        tri.contains(&e[0]) && tri.contains(&e[1])
    };
    let edges = m.edge.iter().map(|&(e, id)| (id, Feat::Edge(e)));
    for (id, f) in edges.chain(m.interior.iter().map(|&(t, id)| (id, Feat::Tri(t)))) {
        match first.entry(id) {
            Entry::Vacant(x) => {
                x.insert(f);
            }
            // Edges come first: a later triangle either has the point's edge as a side or not.
            Entry::Occupied(x) => match (*x.get(), f) {
                (g, f) if g == f => {}
                (Feat::Edge(e), Feat::Tri(t)) if bounds(e, t) => {}
                _ => return true,
            },
        }
    }
    false
}

/// What is known of a point's place on one side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Held {
    /// One place.
    One(Feat),
    /// Places with no common feature (names rounding to one bit pattern far apart on this input): the
    /// point is left as it is, and no further merge joins it.
    Conflict,
}

/// No input vertex at this point id (in [`Places::vertex_of`]).
const NONE: u32 = u32::MAX;

/// Two input vertices of one side at this point id (equal positions): a conflict.
const TWO: u32 = u32::MAX - 1;

/// The place of every point on both sides, keyed by point id (surviving ids only).
pub(super) struct Places {
    /// Places recorded by marks and merges.
    held: [FxMap<u32, Held>; 2],
    /// Per point id, the input vertex of each side it is ([`NONE`], [`TWO`]): a plain table, since most
    /// input vertices are nowhere near the other mesh and need no entry in `held`.
    vertex_of: [Vec<u32>; 2],
}

/// One side's places of its points, from [`Places::marks`]: (edge, point) for points inside an edge,
/// (triangle, point) for points inside a triangle, both sorted, and the points whose places conflict.
pub(super) type SideMarks = (Vec<([u32; 2], u32)>, Vec<(u32, u32)>, Vec<u32>);

impl Places {
    /// The places the corners `vid` and the marks give (`n` point ids). Also returns the merges a
    /// point's own places call for: a point whose places meet at an input vertex is that vertex.
    pub(super) fn build(
        ops: &Operands,
        n: usize,
        vid: &[Vec<u32>; 2],
        marks: &[Marks; 2],
    ) -> (Places, Vec<(u32, u32)>) {
        // The two sides are independent (and each is serial): one on each side of a join.
        let side = |s: usize| {
            let mut of = vec![NONE; n];
            for (v, &id) in vid[s].iter().enumerate() {
                let x = &mut of[id as usize];
                *x = if *x == NONE { v as u32 } else { TWO };
            }
            let m = &marks[s];
            let mut h: FxMap<u32, Held> =
                FxMap::with_capacity_and_hasher(m.edge.len() + m.interior.len(), Default::default());
            // One look-up per mark (an entry, not a get and an insert).
            let mut add = |id: u32, f: Feat| match h.entry(id) {
                Entry::Vacant(x) => {
                    x.insert(match of[id as usize] {
                        NONE => Held::One(f),
                        TWO => Held::Conflict,
                        v => meet(ops, s, Feat::Vertex(v), f).map_or(Held::Conflict, Held::One),
                    });
                }
                Entry::Occupied(mut x) => {
                    if let Held::One(g) = *x.get() {
                        x.insert(meet(ops, s, g, f).map_or(Held::Conflict, Held::One));
                    }
                }
            };
            for &(e, id) in &m.edge {
                add(id, Feat::Edge(e));
            }
            for &(t, id) in &m.interior {
                add(id, Feat::Tri(t));
            }
            let mut own: Vec<(u32, u32)> = h
                .iter()
                .filter_map(|(&id, x)| match x {
                    Held::One(Feat::Vertex(v)) if vid[s][*v as usize] != id => Some((id, vid[s][*v as usize])),
                    _ => None,
                })
                .collect();
            own.sort_unstable();
            (h, of, own)
        };
        let ((h0, of0, mut merges), (h1, of1, own1)) = rayon::join(|| side(0), || side(1));
        merges.extend(own1);
        (Places { held: [h0, h1], vertex_of: [of0, of1] }, merges)
    }

    /// The place of point `id` on side `s`: its recorded one, else the input vertex it is, else none
    /// (a point of the other side only).
    pub(super) fn get(&self, s: usize, id: u32) -> Option<Held> {
        if let Some(&h) = self.held[s].get(&id) {
            return Some(h);
        }
        match self.vertex_of[s].get(id as usize).copied().unwrap_or(NONE) {
            NONE => None,
            TWO => Some(Held::Conflict),
            v => Some(Held::One(Feat::Vertex(v))),
        }
    }

    /// Records the place of a surviving point and forgets a merged one.
    pub(super) fn set(&mut self, s: usize, id: u32, place: Option<Held>) {
        match place {
            Some(h) => {
                self.held[s].insert(id, h);
            }
            None => {
                self.held[s].remove(&id);
            }
        }
    }

    /// Every point's place on side `s` inside an edge or a triangle, sorted; and the points in conflict.
    pub(super) fn marks(&self, s: usize) -> SideMarks {
        let (mut edge, mut interior, mut conflict) = (Vec::new(), Vec::new(), Vec::new());
        for (&id, h) in &self.held[s] {
            match h {
                Held::One(Feat::Edge(e)) => edge.push((*e, id)),
                Held::One(Feat::Tri(t)) => interior.push((*t, id)),
                Held::One(Feat::Vertex(_)) => {}
                Held::Conflict => conflict.push(id),
            }
        }
        edge.sort_unstable();
        interior.sort_unstable();
        conflict.sort_unstable();
        (edge, interior, conflict)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::cube;

    #[test]
    fn places_meet_at_the_feature_their_closures_share() {
        let m = cube(1.0);
        let ops = Operands { mesh: [&m, &m] };
        let t0 = m.triangles[0];
        let e = |a: u32, b: u32| Feat::Edge([a.min(b), a.max(b)]);
        // A triangle and one of its edges: the edge; two edges of it: their shared corner.
        assert_eq!(meet(&ops, 0, Feat::Tri(0), e(t0[0], t0[1])), Some(e(t0[0], t0[1])));
        assert_eq!(meet(&ops, 0, e(t0[0], t0[1]), e(t0[1], t0[2])), Some(Feat::Vertex(t0[1])));
        assert_eq!(meet(&ops, 0, Feat::Vertex(t0[2]), Feat::Tri(0)), Some(Feat::Vertex(t0[2])));
        // A vertex not on the triangle: nothing in common.
        let off = (0..m.positions.len() as u32).find(|v| !t0.contains(v)).expect("a cube has 8 vertices");
        assert_eq!(meet(&ops, 0, Feat::Vertex(off), Feat::Tri(0)), None);
        // Two triangles across an edge: that edge.
        let across = (1..m.triangles.len())
            .find(|&u| m.triangles[u].iter().filter(|v| t0.contains(v)).count() == 2)
            .expect("a neighbour");
        let shared: Vec<u32> = m.triangles[across].iter().copied().filter(|v| t0.contains(v)).collect();
        assert_eq!(meet(&ops, 0, Feat::Tri(0), Feat::Tri(across as u32)), Some(e(shared[0], shared[1])));
    }

    #[test]
    fn only_a_point_with_two_places_on_a_side_may_merge_by_itself() {
        let m = cube(1.0);
        let ops = Operands { mesh: [&m, &m] };
        let t0 = m.triangles[0];
        let n = m.positions.len() as u32;
        let vid: [Vec<u32>; 2] = [(0..n).collect(), (0..n).collect()];
        // Point n on one edge of t0 (twice: marks repeat before dedup), point n + 1 inside t0: one
        // place each, nothing to merge.
        let mut marks = [Marks::default(), Marks::default()];
        let e = [t0[0].min(t0[1]), t0[0].max(t0[1])];
        marks[0].edge = vec![(e, n), (e, n)];
        marks[0].interior = vec![(0, n + 1)];
        assert!(!two_places(&ops, 0, &marks[0]));
        assert!(Places::build(&ops, n as usize + 2, &vid, &marks).1.is_empty());
        // Point n also inside t0 and inside the triangle across that edge (an interior point that
        // rounded onto the edge): they meet inside the edge, still nothing to merge.
        let across = (1..m.triangles.len() as u32)
            .find(|&u| m.triangles[u as usize].iter().filter(|v| e.contains(v)).count() == 2)
            .expect("a neighbour across the edge");
        marks[0].interior.extend([(0, n), (across, n)]);
        assert!(!two_places(&ops, 0, &marks[0]));
        assert!(Places::build(&ops, n as usize + 2, &vid, &marks).1.is_empty());
        // Point n + 1 inside a triangle that t0 meets at a corner only: that corner may be a merge.
        let corner = (1..m.triangles.len() as u32)
            .find(|&u| m.triangles[u as usize].iter().filter(|v| t0.contains(v)).count() == 1)
            .expect("a triangle at a corner");
        let at_corner = Marks { interior: vec![(0, n + 1), (corner, n + 1)], ..Marks::default() };
        assert!(two_places(&ops, 0, &at_corner));
        // Point n also on the next edge of t0: two places, meeting at their shared corner, a merge.
        let f = [t0[1].min(t0[2]), t0[1].max(t0[2])];
        marks[0].edge.push((f, n));
        assert!(two_places(&ops, 0, &marks[0]));
        assert_eq!(Places::build(&ops, n as usize + 2, &vid, &marks).1, vec![(n, t0[1])]);
    }

    #[test]
    fn points_alike_on_an_edge_merge_only_across_an_edge_of_the_other_side() {
        let m = cube(1.0);
        let ops = Operands { mesh: [&m, &m] };
        let t0 = m.triangles[0];
        let shares = |u: usize| m.triangles[u].iter().filter(|v| t0.contains(v)).count();
        let across = (1..m.triangles.len()).find(|&u| shares(u) == 2).expect("a neighbour") as u32;
        let corner = (1..m.triangles.len()).find(|&u| shares(u) == 1).expect("a triangle at a corner") as u32;
        let apart = (1..m.triangles.len()).find(|&u| shares(u) == 0).expect("a triangle apart") as u32;
        let n = m.positions.len() as u32;
        // Points n.. inside triangles of side 0: two across an edge, one in t0 again, one at a corner of
        // t0 only, one apart; marks of side 1 do not matter here.
        let (a, b, c, d, e) = (n, n + 1, n + 2, n + 3, n + 4);
        let mut marks = [Marks::default(), Marks::default()];
        marks[0].interior = vec![(0, a), (across, b), (0, c), (corner, d), (apart, e)];
        let vid: [Vec<u32>; 2] = [(0..n).collect(), (0..n).collect()];
        let (places, merges) = Places::build(&ops, n as usize + 5, &vid, &marks);
        assert!(merges.is_empty());
        assert!(alike_across_an_edge(&ops, &places, 0, a, b));
        assert!(alike_across_an_edge(&ops, &places, 0, b, a));
        assert!(!alike_across_an_edge(&ops, &places, 0, a, c), "one triangle");
        assert!(!alike_across_an_edge(&ops, &places, 0, a, d), "a corner only");
        assert!(!alike_across_an_edge(&ops, &places, 0, a, e), "far apart");
        // Nothing known on side 1.
        assert!(!alike_across_an_edge(&ops, &places, 1, a, b));
    }
}
