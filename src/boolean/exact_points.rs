//! Which points of a subdivision lie exactly where their names put them.
//!
//! A named point (an edge crossing a triangle, two edges crossing) is rounded once to f64, so in
//! general it lies within rounding of the exact point, not on it. Where two points of a result are
//! within rounding of each other, assembling may join them (a *needle*, see `assemble::remove_caps`):
//! they may be one point in exact arithmetic, or distinct points whose rounding folds the surface.
//! But when both are exact — input vertices, or named points whose rounded coordinates satisfy the
//! exact incidences of every name they carry — they are two distinct points of the exact answer, and
//! joining them would change it (two unit cubes overlapping by 2⁻⁵⁰ along an edge: the 2⁻⁵⁰ notch of
//! the difference was collapsed into a moved corner, the intersection vanished and the union failed).
//! This module answers that question per point, lazily: it is asked only about the ends of edges
//! within rounding (a few thousand on the 2048-segment coaxial revolve).

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::OnceLock;

use glam::DVec3;

use super::intersect::{Name, Operands};

/// The names behind each point of a subdivision: the named points' names and the input vertices.
#[derive(Debug, Default)]
pub(crate) struct PointNames {
    /// Every distinct name of an intersection point.
    pub names: Vec<Name>,
    /// The point id of each of `names` (after merges).
    pub point: Vec<u32>,
    /// Per side, the point id of each input vertex (after merges).
    pub vertex: [Vec<u32>; 2],
}

/// Per-point exactness over one subdivision's positions, built on first use.
pub(crate) struct Exactness<'a> {
    ops: &'a Operands<'a>,
    positions: &'a [DVec3],
    names: &'a PointNames,
    /// Per point, the number of the one name it carries ([`Exactness::name`]), [`NONE`] or [`SEVERAL`].
    owner: OnceLock<Vec<u32>>,
    /// Per point, the answer once known (0: not yet, 1: inexact, 2: exact). A needle's ends are asked
    /// about again in each round of repairs, and the exact tests on a point within rounding of its
    /// edge always take their slow path.
    known: OnceLock<Vec<AtomicU8>>,
    /// (point, name number) for the points with several names, sorted: made when first needed.
    several: OnceLock<Vec<(u32, u32)>>,
}

/// No name at all.
const NONE: u32 = u32::MAX;

/// More than one name: they are all looked up.
const SEVERAL: u32 = u32::MAX - 1;

impl<'a> Exactness<'a> {
    /// Exactness of the points at `positions`, named by `names`.
    pub fn new(ops: &'a Operands<'a>, positions: &'a [DVec3], names: &'a PointNames) -> Exactness<'a> {
        Exactness { ops, positions, names, owner: OnceLock::new(), known: OnceLock::new(), several: OnceLock::new() }
    }

    /// The name numbered `i`: the named points' names, then A's vertices, then B's.
    fn name(&self, i: usize) -> Name {
        let (named, a) = (self.names.names.len(), self.names.vertex[0].len());
        match i {
            i if i < named => self.names.names[i],
            i if i < named + a => Name::Vertex { side: 0, v: (i - named) as u32 },
            i => Name::Vertex { side: 1, v: (i - named - a) as u32 },
        }
    }

    /// The point of every name, in the numbering of [`Exactness::name`].
    fn points(&self) -> impl Iterator<Item = u32> + '_ {
        self.names.point.iter().chain(&self.names.vertex[0]).chain(&self.names.vertex[1]).copied()
    }

    /// Per point, its one name's number, [`NONE`] or [`SEVERAL`] (one pass over the names; most
    /// points have one).
    fn owner(&self) -> &[u32] {
        self.owner.get_or_init(|| {
            let mut owner = vec![NONE; self.positions.len()];
            for (i, id) in self.points().enumerate() {
                if let Some(o) = owner.get_mut(id as usize) {
                    *o = if *o == NONE { i as u32 } else { SEVERAL };
                }
            }
            owner
        })
    }

    /// True when point `id` carries exactly one name.
    pub fn has_one_name(&self, id: u32) -> bool {
        self.owner().get(id as usize).is_some_and(|&o| o != NONE && o != SEVERAL)
    }

    /// True when point `id` is exact: it carries at least one name and lies exactly where each of
    /// them puts it (an input vertex at its input position, a crossing on both its features).
    pub fn is_exact(&self, id: u32) -> bool {
        let known = self.known.get_or_init(|| (0..self.positions.len()).map(|_| AtomicU8::new(0)).collect());
        let Some(k) = known.get(id as usize) else {
            return false;
        };
        match k.load(Ordering::Relaxed) {
            0 => {
                let exact = self.decide(id);
                k.store(1 + exact as u8, Ordering::Relaxed);
                exact
            }
            x => x == 2,
        }
    }

    /// [`Exactness::is_exact`], decided.
    fn decide(&self, id: u32) -> bool {
        let (Some(&o), Some(&p)) = (self.owner().get(id as usize), self.positions.get(id as usize)) else {
            return false;
        };
        match o {
            NONE => false,
            // Rare (names that rounded to one bit pattern, or onto an input vertex): one sorted list
            // of all such points' names, made once.
            SEVERAL => self.several_names(id).all(|i| self.name(i as usize).is_exactly_at(self.ops, p)),
            i => self.name(i as usize).is_exactly_at(self.ops, p),
        }
    }

    /// True when point `id` is a rounded crossing (or has no name): not exact
    /// ([`Exactness::is_exact`]) and not an input vertex (which stays where the operand put it, even
    /// when a crossing rounded onto it). Only such a point may be moved to clear a crossing of the
    /// result ([`super::untangle`]).
    pub fn is_rounded_crossing(&self, id: u32) -> bool {
        let named = self.names.names.len();
        let is_vertex = |i: u32| i as usize >= named;
        let vertex = match self.owner().get(id as usize) {
            None | Some(&NONE) => false,
            Some(&SEVERAL) => self.several_names(id).any(is_vertex),
            Some(&i) => is_vertex(i),
        };
        !vertex && !self.is_exact(id)
    }

    /// The numbers of the names of point `id`, one of those with several ([`SEVERAL`]).
    fn several_names(&self, id: u32) -> impl Iterator<Item = u32> + '_ {
        let several = self.several.get_or_init(|| {
            let owner = self.owner();
            let mut v: Vec<(u32, u32)> = (self.points().enumerate())
                .filter(|&(_, x)| owner.get(x as usize) == Some(&SEVERAL))
                .map(|(i, x)| (x, i as u32))
                .collect();
            v.sort_unstable();
            v
        });
        let from = several.partition_point(|&(x, _)| x < id);
        several[from..].iter().take_while(move |&&(x, _)| x == id).map(|&(_, i)| i)
    }

    /// True when points `u` and `w` are both exact: then they are distinct points of the exact answer.
    pub fn both_exact(&self, u: u32, w: u32) -> bool {
        self.is_exact(u) && self.is_exact(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;

    fn tetra(corners: [DVec3; 4]) -> Mesh {
        Mesh { positions: corners.to_vec(), triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], ..Mesh::new() }
    }

    #[test]
    fn points_are_exact_only_where_every_name_holds_exactly() {
        let a = tetra([DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z]);
        let b = tetra([
            DVec3::new(0.25, 0.25, -0.5),
            DVec3::new(1.0, 0.1, 0.3),
            DVec3::new(0.1, 0.9, 0.2),
            DVec3::new(0.25, 0.25, 0.5),
        ]);
        let ops = Operands { mesh: [&a, &b] };
        // B's edge 0–3 (x = y = 0.25) crosses A's bottom face z = 0 at (0.25, 0.25, 0), exactly
        // representable; B's edge 0–1 crosses A's face x + y + z = 1 five sevenths of the way,
        // which rounds.
        let on_bottom = Name::EdgeTri { side: 1, e: [0, 3], t: 0 };
        let on_slope = Name::EdgeTri { side: 1, e: [0, 1], t: 3 };
        let exact = DVec3::new(0.25, 0.25, 0.0);
        let rounded = on_slope.position(&ops);
        assert!(on_bottom.is_exactly_at(&ops, on_bottom.position(&ops)));
        assert_eq!(on_bottom.position(&ops), exact);
        assert!(!on_slope.is_exactly_at(&ops, rounded));
        assert!(!on_bottom.is_exactly_at(&ops, exact + DVec3::new(0.0, 0.0, 1e-300)));
        // Points: A's four vertices (0–3), B's four (4–7), the exact crossing (8), the rounded one
        // (9), and a point with no name (10).
        let mut positions: Vec<DVec3> = a.positions.iter().chain(&b.positions).copied().collect();
        positions.extend([exact, rounded, DVec3::splat(7.0)]);
        let names = PointNames {
            names: vec![on_bottom, on_slope],
            point: vec![8, 9],
            vertex: [vec![0, 1, 2, 3], vec![4, 5, 6, 7]],
        };
        let e = Exactness::new(&ops, &positions, &names);
        let got: Vec<bool> = (0..11).map(|i| e.is_exact(i)).collect();
        assert_eq!(got, [true, true, true, true, true, true, true, true, true, false, false]);
        assert!(e.both_exact(8, 0) && !e.both_exact(8, 9) && !e.is_exact(99));
        // A vertex merged into a point elsewhere is no longer where its name puts it, and a point
        // carrying an inexact name beside an exact one is not exact.
        let merged = PointNames {
            names: vec![on_bottom, on_slope],
            point: vec![8, 8],
            vertex: [vec![0, 1, 2, 8], vec![4, 5, 6, 7]],
        };
        let e = Exactness::new(&ops, &positions, &merged);
        assert!(!e.is_exact(8) && !e.is_exact(3));
        // Of those, only a point without a vertex's name may be moved as a rounding: point 8 holds
        // A's vertex 3 (merged), point 9 of the first numbering the rounded crossing alone.
        assert!(!e.is_rounded_crossing(8) && !e.is_rounded_crossing(0));
        let e = Exactness::new(&ops, &positions, &names);
        let got: Vec<bool> = (0..11).map(|i| e.is_rounded_crossing(i)).collect();
        assert_eq!(got, [false, false, false, false, false, false, false, false, false, true, true]);
        // A rounded crossing merged into an input vertex stays with the vertex.
        let onto_vertex = PointNames { names: vec![on_slope], point: vec![5], vertex: names.vertex.clone() };
        let e = Exactness::new(&ops, &positions, &onto_vertex);
        assert!(!e.is_exact(5) && !e.is_rounded_crossing(5));
    }
}
