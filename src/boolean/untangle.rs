//! Repair of a result that the exact check found crossing itself: rounded points moved by an ulp or two.
//!
//! The kernel's decisions are exact, but a named point (an edge crossing a triangle, two edges
//! crossing) is stored as the nearest f64 point to an exact one that floats cannot hold. Where the
//! exact arrangement has features below that rounding the rounded triangles can cross. All the
//! failures found so far are one shape: a ring of one body lying, in the profile, exactly on a cone
//! of the other (seed 1 case 335, seed 14 case 863, seed 17 case 217, seed 20 case 531 of the
//! differential fuzz), so each ring chord passes within 1e-17 of the other body's faces and the
//! crossings cut slivers of that width.
//!
//! No f64 mesh can hold the exact answer there, and any point within a few units in the last place of
//! the rounded one is as good a rounding of it. So the corners of the crossing pair that are not exact
//! ([`super::exact_points::Exactness`]: input vertices and exactly representable crossings never move)
//! are tried, one at a time, at the float points around them, nearest first, in a fixed order, until
//! the triangles around the moved point are well shaped and meet no triangle improperly — decided by
//! the same exact check on the triangles near them. Every crossing one check finds is repaired so,
//! in order; then the whole result is checked again, and what is left is repaired the same way.
//! Where no one move clears every triangle around a corner (a line of the other body within an ulp
//! of a fan of them: seed 30 case 597), the first move that leaves fewer crossings is taken, so the
//! count of crossing pairs falls round after round. When no move clears a crossing, the error
//! stands: a result is never returned unchecked.
//!
//! The same moves mend the other trace of such slivers ([`reorder_edges`]): around an edge with
//! more than two faces, a sliver's two sides rounded an ulp apart the wrong way round, so that the
//! faces' exact order there does not alternate and no pairing into wedges exists (a tube under a
//! rigid motion no float rotation holds exactly: the bore's cap lies a rounding off the outer cap).
//! Where no move orders them either, or an edge an ulp long does not close, the crossing is merged
//! into the point beside it ([`merge_within_rounding`]): a sliver thinner than the rounding becomes
//! one triangle both ways round, which bounds nothing. A crossing that no move clears can lie on
//! such a needle too, a rounded crossing an ulp from a corner on the wrong side of a face through it
//! (a rotated tube minus its bore at 5.3 rad and 96 segments): that needle is merged into the corner
//! ([`merge_needles`]) and the result made and checked again.

use std::collections::BTreeMap;

use glam::DVec3;

use super::error::BooleanError;
use super::frame::Frame;
use super::result_check::{crossing_error, crossings};
use crate::geom::{collinear3d, orient3d, Aabb, Sign};
use crate::mesh::{triangles_meet_improperly, Mesh};

/// Rounds of repairs (a full check each) in one result at most before the error stands. Each repair
/// clears the crossing it was made for and makes none (every pair through the moved point is
/// checked), so a round that repairs nothing ends them anyway; this bounds their time.
const MAX_ROUNDS: usize = 16;

/// How far a point may move: up to this many units in the last place of its largest coordinate,
/// along each axis.
const REACH: i32 = 2;

/// Checks `m` (its fresh triangles `fresh`, culled about `axis` as in
/// [`super::result_check::check_fresh_triangles`]); where it crosses itself, moves rounded points
/// (`movable`: per vertex of `m`, asked for only then) by an ulp or two until it does not, or
/// returns the error, which names the first crossing the check found.
pub(crate) fn check_or_untangle(
    m: &mut Mesh,
    fresh: &[bool],
    axis: Option<&Frame>,
    movable: impl FnOnce(&Mesh) -> Vec<bool>,
) -> Result<(), BooleanError> {
    untangle(m, fresh, axis, movable).map_err(|t| crossing_error(t.first.0, t.first.1))
}

/// The crossings [`untangle`] could not clear: the first the check found, and every pair still
/// crossing after the last round, as (lower, higher) triangle ids in order.
pub(crate) struct Tangled {
    pub first: (u32, u32),
    pub left: Vec<(u32, u32)>,
}

/// [`check_or_untangle`], with the crossings left when it fails.
pub(crate) fn untangle(
    m: &mut Mesh,
    fresh: &[bool],
    axis: Option<&Frame>,
    movable: impl FnOnce(&Mesh) -> Vec<bool>,
) -> Result<(), Tangled> {
    let mut all = crossings(m, fresh, axis);
    let Some(&first) = all.first() else {
        return Ok(());
    };
    let movable = movable(m);
    let movable = movable.as_slice();
    let around = triangles_around(m);
    // All crossings of a round are repaired before the next full check: a ring contact crosses at
    // hundreds of points at 1024 segments, and a full check per crossing took seconds. A pair
    // that a move for an earlier one cleared is passed over.
    for _ in 0..MAX_ROUNDS {
        let mut cleared = false;
        for (a, b) in all {
            let corners = |t: u32| m.triangles[t as usize].map(|v| m.positions[v as usize]);
            if triangles_meet_improperly(&corners(a), &corners(b)) {
                cleared |= clear_crossing(m, movable, &around, (a, b));
            }
        }
        all = crossings(m, fresh, axis);
        if all.is_empty() {
            return Ok(());
        }
        if !cleared {
            break;
        }
    }
    Err(Tangled { first, left: all })
}

/// Per vertex of `m`, the triangles with it as a corner.
fn triangles_around(m: &Mesh) -> Vec<Vec<u32>> {
    let mut around = vec![Vec::new(); m.positions.len()];
    for (t, tri) in m.triangles.iter().enumerate() {
        for &v in tri {
            around[v as usize].push(t as u32);
        }
    }
    around
}

/// Moves one movable corner of the crossing pair `hit` to the nearest float point around it where its
/// triangles are well shaped and meet nothing improperly: all corners one ulp away first, then two
/// ([`offsets`] order within each). False when no corner has such a point; `m` is then unchanged.
fn clear_crossing(m: &mut Mesh, movable: &[bool], around: &[Vec<u32>], hit: (u32, u32)) -> bool {
    let mut corners: Vec<u32> = [hit.0, hit.1].iter().flat_map(|&t| m.triangles[t as usize]).collect();
    corners.sort_unstable();
    corners.dedup();
    corners.retain(|&v| movable.get(v as usize) == Some(&true));
    let mut trials: Vec<Trial> = corners.iter().map(|&v| Trial::new(m, v, &around[v as usize])).collect();
    let offsets = offsets();
    for reach in 1..=REACH {
        for trial in &mut trials {
            for q in moves(&offsets, trial.p, reach) {
                if trial.clears(m, q) {
                    m.positions[trial.v as usize] = q;
                    return true;
                }
            }
        }
    }
    // No one move clears every triangle around a corner: the first that leaves fewer crossings
    // around it, in the same order (a line of the other solid within an ulp of a fan of sub-triangles
    // crosses them all, and no corner but the fan's own is shared by all of them). Each such move
    // lowers the mesh's count of crossing pairs, so the rounds of [`check_or_untangle`] end.
    for reach in 1..=REACH {
        for trial in &mut trials {
            let Some(now) = trial.crossings_at(m, trial.p) else {
                continue;
            };
            for q in moves(&offsets, trial.p, reach) {
                if trial.crossings_at(m, q).is_some_and(|n| n < now) {
                    m.positions[trial.v as usize] = q;
                    return true;
                }
            }
        }
    }
    false
}

/// Moves rounded points by an ulp or two where the faces around an edge with more than two faces do
/// not alternate in their exact order on the rounded vertices ([`super::assemble::around_edge`]): the
/// two sides of a sliver, whose named points rounded a unit apart the wrong way round (a rotated
/// tube: the bore's cap a rounding off the outer cap). For each such edge the third vertices of its
/// faces that are rounded crossings (`movable`), in id order, are tried one ulp away and then two, in
/// the order of [`clear_crossing`], never onto a position one of those faces has, until the order
/// alternates with no more ties there and every other such edge around the point that alternated
/// still does. Returns the positions with every move made, or `None` when no edge was helped. What is
/// moved is checked as every result is (and untangled where a move made it cross).
pub(crate) fn reorder_edges(pos: &[DVec3], faces: &[[u32; 3]], movable: impl Fn(u32) -> bool) -> Option<Vec<DVec3>> {
    use super::assemble::{around_edge, half_edges};
    let half = half_edges(faces);
    let offsets = offsets();
    let mut moved = pos.to_vec();
    let mut any = false;
    let groups: Vec<&[super::assemble::HalfEdge]> =
        half.chunk_by(|x, y| x.0 == y.0 && x.1 == y.1).filter(|g| g.len() > 2 && g.len() % 2 == 0).collect();
    // Per vertex, the edges whose order it takes part in (a corner of one of their faces): a move may
    // not upset one of those that alternated (else two edges an ulp apart trade the move back and
    // forth, round after round).
    let mut of_vertex: std::collections::HashMap<u32, Vec<usize>> = std::collections::HashMap::new();
    for (i, g) in groups.iter().enumerate() {
        for v in g.iter().flat_map(|h| faces[h.2 as usize]) {
            let list = of_vertex.entry(v).or_default();
            if list.last() != Some(&i) {
                list.push(i);
            }
        }
    }
    for (gi, &g) in groups.iter().enumerate() {
        if around_edge(&moved, faces, g).is_ok() {
            continue;
        }
        let corners: Vec<u32> = g.iter().flat_map(|h| faces[h.2 as usize]).collect();
        // The third vertices first, then the edge's own ends: an edge an ulp long (a crossing rounded
        // next to an input vertex) has an order no third vertex can mend.
        let mut tried: Vec<u32> =
            corners.iter().copied().filter(|&v| v != g[0].0 && v != g[0].1 && movable(v)).collect();
        tried.sort_unstable();
        tried.dedup();
        tried.extend([g[0].0, g[0].1].into_iter().filter(|&v| movable(v)));
        let taken = |q: DVec3, moved: &[DVec3]| corners.iter().any(|&w| moved[w as usize] == q);
        // Pairs of faces exactly in one direction around the edge: a move may not make more (it
        // would lay two faces on each other).
        let ties = |moved: &[DVec3]| {
            let (pu, pv) = (moved[g[0].0 as usize], moved[g[0].1 as usize]);
            let third = |h: &super::assemble::HalfEdge| {
                let t = faces[h.2 as usize];
                moved[t.into_iter().find(|&v| v != g[0].0 && v != g[0].1).unwrap_or(g[0].0) as usize]
            };
            let x: Vec<DVec3> = g.iter().map(third).collect();
            let mut n = 0;
            for i in 0..x.len() {
                for j in i + 1..x.len() {
                    n += usize::from(orient3d(pu, pv, x[i], x[j]) == Sign::Zero);
                }
            }
            n
        };
        let ties_before = ties(&moved);
        'edge: for reach in 1..=REACH {
            for &v in &tried {
                let p = moved[v as usize];
                let others: Vec<usize> = of_vertex
                    .get(&v)
                    .map_or(&[][..], |l| l.as_slice())
                    .iter()
                    .copied()
                    .filter(|&j| j != gi && around_edge(&moved, faces, groups[j]).is_ok())
                    .collect();
                for q in moves(&offsets, p, reach) {
                    if taken(q, &moved) {
                        continue;
                    }
                    moved[v as usize] = q;
                    if around_edge(&moved, faces, g).is_ok()
                        && ties(&moved) <= ties_before
                        && others.iter().all(|&j| around_edge(&moved, faces, groups[j]).is_ok())
                    {
                        any = true;
                        break 'edge;
                    }
                    moved[v as usize] = p;
                }
            }
        }
    }
    any.then_some(moved)
}

/// Merges rounded crossings (`movable`) into points at most [`REACH`] ulps away on every axis (of
/// the larger coordinate), where the faces left after the moves of [`reorder_edges`] do not make a
/// surface, on the edges that show it:
/// * an edge that does not close (as many faces running it one way as the other) and is that short:
///   its ends are one point (seed 30 case 597: an edge on a cap from a bore's corner to a crossing of
///   the other body's rim rounded beside it);
/// * on an edge whose faces do not alternate, two faces running it opposite ways with third vertices
///   that near: the two sides of a sliver thinner than the rounding, which no float point between
///   them orders (a rotated tube minus its bore: the bore's cap an ulp off the outer cap, and a
///   crossing of the outer cap with the bore's rim rounded beside the rim's vertex). Merged, they are
///   one triangle both ways round, which bounds nothing (the caller drops such pairs);
/// * on such an edge, a needle: a face whose third vertex lies that near an end of the edge.
///
/// A crossing goes into the other point, of two crossings the higher id into the lower, renamed in
/// every face. Every edge but the collapsed ones keeps its balance (a face that loses a corner added
/// as much to each of its other two edges, now one). `None` when nothing was found to merge.
pub(crate) fn merge_within_rounding(
    pos: &[DVec3],
    faces: &[[u32; 3]],
    movable: impl Fn(u32) -> bool,
) -> Option<Merged> {
    use super::assemble::{around_edge, half_edges};
    let half = half_edges(faces);
    let near = |v: u32, w: u32| within_reach(pos, v, w);
    let order = |v: u32, w: u32| merge_order(&movable, v, w);
    let mut into: BTreeMap<u32, u32> = BTreeMap::new();
    for g in half.chunk_by(|x, y| x.0 == y.0 && x.1 == y.1) {
        let (lo, hi) = (g[0].0, g[0].1);
        // An edge an ulp long that does not close (as many faces running it one way as the other):
        // collapsed, its faces lose their area. Every other edge keeps its balance through a merge
        // (a face that loses a corner added as much to each of its other two edges, now one).
        let forward = g.iter().filter(|h| h.4).count();
        if 2 * forward != g.len() && near(lo, hi) {
            if let Some((from, to)) = order(lo, hi) {
                into.entry(from).or_insert(to);
            }
            continue;
        }
        if g.len() <= 2 || g.len() % 2 == 1 || around_edge(pos, faces, g).is_ok() {
            continue;
        }
        let third = |f: u32| faces[f as usize].into_iter().find(|&v| v != g[0].0 && v != g[0].1).unwrap_or(g[0].0);
        // A needle: a face whose third vertex, a crossing, lies within reach of an end of the edge.
        for x in g {
            let v = third(x.2);
            if let Some(&end) = [g[0].0, g[0].1].iter().find(|&&e| movable(v) && near(v, e)) {
                into.entry(v).or_insert(end);
            }
        }
        for (i, x) in g.iter().enumerate() {
            for y in &g[i + 1..] {
                let (v, w) = (third(x.2), third(y.2));
                if x.4 == y.4 || v == w || !near(v, w) {
                    continue;
                }
                if let Some((from, to)) = order(v, w) {
                    into.entry(from).or_insert(to);
                }
            }
        }
    }
    merged(faces, &into)
}

/// Merges, for crossings no move of [`check_or_untangle`] clears, the needles at them: where a corner
/// of a crossing triangle (`pairs`, by index into `faces`) is a rounded crossing (`movable`) within
/// [`REACH`] ulps of another of its corners, it goes into that corner as in
/// [`merge_within_rounding`]. Such a triangle is a sliver thinner than the rounding beside a point,
/// and its rounded crossing may lie on the wrong side of a face through that point, which no float
/// point within reach puts right (a rotated tube minus its bore, at 5.3 rad and 96 segments: a
/// crossing of the outer cap with the bore's rim rounded an ulp from the rim's vertex, on the cap's
/// far side). Merged, the sliver has no area and goes; the faces around keep their balance. `None`
/// when no crossing triangle has such a corner.
pub(crate) fn merge_needles(
    pos: &[DVec3],
    faces: &[[u32; 3]],
    pairs: &[(u32, u32)],
    movable: impl Fn(u32) -> bool,
) -> Option<Merged> {
    let mut into: BTreeMap<u32, u32> = BTreeMap::new();
    for &t in pairs.iter().flat_map(|(a, b)| [a, b]) {
        let f = faces.get(t as usize)?;
        for k in 0..3 {
            let (v, w) = (f[k], f[(k + 1) % 3]);
            if within_reach(pos, v, w) {
                if let Some((from, to)) = merge_order(&movable, v, w) {
                    into.entry(from).or_insert(to);
                }
            }
        }
    }
    merged(faces, &into)
}

/// Whether points `v` and `w` of `pos` are at most [`REACH`] ulps (of the larger coordinate) apart
/// on every axis.
pub(crate) fn within_reach(pos: &[DVec3], v: u32, w: u32) -> bool {
    let (p, q) = (pos[v as usize], pos[w as usize]);
    let step = ulp(p.abs().max_element().max(q.abs().max_element()));
    (p - q).abs().max_element() <= step * f64::from(REACH)
}

/// Which of `v` and `w` goes into which, as (from, to): a crossing (`movable`) into the other
/// point, of two crossings the higher id into the lower; `None` for two points that are not
/// crossings (they never move).
fn merge_order(movable: impl Fn(u32) -> bool, v: u32, w: u32) -> Option<(u32, u32)> {
    match (movable(v), movable(w)) {
        (true, true) => Some((v.max(w), v.min(w))),
        (true, false) => Some((v, w)),
        (false, true) => Some((w, v)),
        (false, false) => None,
    }
}

/// `faces` with every point renamed as `into` says (`None` when it says nothing).
fn merged(faces: &[[u32; 3]], into: &BTreeMap<u32, u32>) -> Option<Merged> {
    if into.is_empty() {
        return None;
    }
    // Chains (a into b into c) end at their last point.
    let resolve = |mut v: u32| {
        for _ in 0..into.len() {
            match into.get(&v) {
                Some(&w) => v = w,
                None => break,
            }
        }
        v
    };
    let mut renamed = vec![false; faces.len()];
    let out: Vec<[u32; 3]> = faces
        .iter()
        .zip(&mut renamed)
        .map(|(t, r)| {
            let u = t.map(resolve);
            *r = u != *t;
            u
        })
        .collect();
    let gone: Vec<bool> = out.iter().map(|t| t[0] == t[1] || t[1] == t[2] || t[2] == t[0]).collect();
    Some(Merged { faces: out, gone, renamed })
}

/// The faces after [`merge_within_rounding`], aligned with those before.
#[derive(Debug, PartialEq)]
pub(crate) struct Merged {
    /// Each face with its corners renamed.
    pub faces: Vec<[u32; 3]>,
    /// The face lost a corner to the merge (and its area).
    pub gone: Vec<bool>,
    /// A corner of the face was renamed.
    pub renamed: Vec<bool>,
}

/// The points `reach` ulps (of `p`'s largest coordinate) from `p` along some axis and at most that
/// along the others, in the order of `offsets` ([`offsets`]).
fn moves(offsets: &[glam::IVec3], p: DVec3, reach: i32) -> impl Iterator<Item = DVec3> + '_ {
    let step = ulp(p.abs().max_element());
    offsets.iter().filter(move |d| d.abs().max_element() == reach).map(move |d| p + d.as_dvec3() * step)
}

/// One corner `v` to move, with the triangles that can meet one around it wherever it goes within
/// reach, as a sub-mesh whose fresh triangles are those around `v`.
struct Trial<'a> {
    v: u32,
    /// Where `v` is.
    p: DVec3,
    /// The triangles around `v`.
    star: &'a [u32],
    /// Every triangle of the mesh whose box meets the zone the triangles around `v` can reach, with
    /// `v` numbered `sub_v`.
    sub: Mesh,
    sub_fresh: Vec<bool>,
    sub_v: u32,
}

impl<'a> Trial<'a> {
    fn new(m: &Mesh, v: u32, star: &'a [u32]) -> Trial<'a> {
        let p = m.positions[v as usize];
        let step = ulp(p.abs().max_element());
        let reach = step * f64::from(REACH);
        let mut zone = Aabb::from_points([p - DVec3::splat(reach), p + DVec3::splat(reach)]);
        for &t in star {
            zone = zone.union(box_of(m, t));
        }
        let mut id = std::collections::HashMap::new();
        let (mut sub, mut sub_fresh) = (Mesh::new(), Vec::new());
        for t in (0..m.triangles.len() as u32).filter(|&t| zone.overlaps(&box_of(m, t))) {
            let tri = m.triangles[t as usize].map(|w| {
                *id.entry(w).or_insert_with(|| {
                    sub.positions.push(m.positions[w as usize]);
                    (sub.positions.len() - 1) as u32
                })
            });
            sub.triangles.push(tri);
            sub.tags.push(m.tags[t as usize]);
            // Only the pairs with a triangle through the moved point change.
            sub_fresh.push(star.contains(&t));
        }
        let sub_v = id.get(&v).copied().unwrap_or(u32::MAX);
        Trial { v, p, star, sub, sub_fresh, sub_v }
    }

    /// Whether, with `v` at `q`, the triangles around it are well shaped and meet no triangle
    /// improperly (the exact check on the sub-mesh).
    fn clears(&mut self, m: &Mesh, q: DVec3) -> bool {
        self.crossings_at(m, q) == Some(0)
    }

    /// How many pairs with a triangle around `v` cross, with `v` at `q`; `None` when one of those
    /// triangles is flat there.
    fn crossings_at(&mut self, m: &Mesh, q: DVec3) -> Option<usize> {
        let at = self.sub.positions.get_mut(self.sub_v as usize)?;
        *at = q;
        let corner = |w: u32| if w == self.v { q } else { m.positions[w as usize] };
        let flat = |t: u32| {
            let [a, b, c] = m.triangles[t as usize].map(corner);
            collinear3d(a, b, c)
        };
        (!self.star.iter().any(|&t| flat(t))).then(|| crossings(&self.sub, &self.sub_fresh, None).len())
    }
}

/// The box of triangle `t` of `m`.
fn box_of(m: &Mesh, t: u32) -> Aabb {
    Aabb::from_points(m.triangles[t as usize].map(|v| m.positions[v as usize]))
}

/// The spacing of f64 at `x` (≥ 0): one unit in the last place.
fn ulp(x: f64) -> f64 {
    let up = x.next_up();
    if up.is_finite() {
        up - x
    } else {
        x - x.next_down()
    }
}

/// The moves tried, in units of [`ulp`]: every offset of at most [`REACH`] per axis but none,
/// nearest first (by the largest, then the summed absolute component), then lexicographically.
fn offsets() -> Vec<glam::IVec3> {
    let r = REACH;
    let mut all: Vec<glam::IVec3> = (-r..=r)
        .flat_map(|x| (-r..=r).flat_map(move |y| (-r..=r).map(move |z| glam::IVec3::new(x, y, z))))
        .filter(|d| *d != glam::IVec3::ZERO)
        .collect();
    all.sort_by_key(|d| (d.abs().max_element(), d.abs().element_sum(), d.to_array()));
    all
}

#[cfg(test)]
mod tests {
    use super::super::result_check::first_crossing;
    use super::*;

    /// A flat triangle (not fresh) and a fresh sliver whose corner `p` lies `below` under it: they
    /// cross at a point within an ulp of `p`.
    fn poke(below: f64) -> (Mesh, Vec<bool>) {
        let p = DVec3::new(0.25, 0.25, -below);
        let m = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y, p, DVec3::new(0.2, 0.3, 1.0), DVec3::new(0.3, 0.2, 1.0)],
            triangles: vec![[0, 1, 2], [3, 4, 5]],
            tags: vec![Default::default(); 2],
            ..Mesh::new()
        };
        (m, vec![false, true])
    }

    #[test]
    fn a_rounded_corner_is_moved_by_an_ulp_off_the_face_it_pokes_through() {
        let below = 2f64.powi(-60);
        let (mut m, fresh) = poke(below);
        assert_eq!(first_crossing(&m, &fresh, None), Some((0, 1)));
        let movable = [false, false, false, true, false, false];
        assert!(check_or_untangle(&mut m, &fresh, None, |_| movable.to_vec()).is_ok());
        // The first moves (−x, −y, −z) leave it crossing; +z is the first that clears it.
        assert_eq!(m.positions[3], DVec3::new(0.25, 0.25, -below + ulp(0.25)));
        assert_eq!(first_crossing(&m, &fresh, None), None);
        assert_eq!(&m.positions[..3], &[DVec3::ZERO, DVec3::X, DVec3::Y]);
    }

    #[test]
    fn a_crossing_with_no_rounded_corner_or_beyond_reach_stays_an_error() {
        let (mut m, fresh) = poke(2f64.powi(-60));
        let before = m.positions.clone();
        let e = check_or_untangle(&mut m, &fresh, None, |_| vec![false; 6]).unwrap_err();
        assert!(e.to_string().contains("the result intersects itself: triangles 0 and 1"), "{e}");
        assert_eq!(m.positions, before);
        // Three ulps under the face: two ulps of reach do not clear it.
        let (mut m, fresh) = poke(3.0 * ulp(0.25));
        assert!(check_or_untangle(&mut m, &fresh, None, |_| vec![false, false, false, true, false, false]).is_err());
        assert_eq!(m.positions[3], DVec3::new(0.25, 0.25, -3.0 * ulp(0.25)));
    }

    /// A flat triangle (not fresh) and two fresh slivers poking through it from just under it: one at
    /// its corner `m`, one along its edge `m n`. No one move clears both around `m`, nor the edge
    /// around `n`: `m` is first moved to leave fewer crossings (the edge's sliver still crosses, at
    /// `n`), then `n` clears it.
    #[test]
    fn a_fan_that_no_one_move_clears_is_cleared_by_moves_that_each_leave_fewer_crossings() {
        let below = 2f64.powi(-60);
        let (pm, pn) = (DVec3::new(0.25, 0.25, -below), DVec3::new(0.35, 0.25, -below));
        let mut m = Mesh {
            positions: vec![
                DVec3::ZERO,
                DVec3::X,
                DVec3::Y,
                pm,
                DVec3::new(0.2, 0.3, 1.0),
                DVec3::new(0.3, 0.2, 1.0),
                pn,
                DVec3::new(0.3, 0.35, 1.0),
            ],
            triangles: vec![[0, 1, 2], [3, 4, 5], [3, 6, 7]],
            tags: vec![Default::default(); 3],
            ..Mesh::new()
        };
        let fresh = vec![false, true, true];
        assert_eq!(crossings(&m, &fresh, None), vec![(0, 1), (0, 2)]);
        let movable = [false, false, false, true, false, false, true, false];
        assert!(check_or_untangle(&mut m, &fresh, None, |_| movable.to_vec()).is_ok());
        assert!(crossings(&m, &fresh, None).is_empty());
        // Both lifted off the face, within reach; nothing else moved.
        for (v, p) in [(3, pm), (6, pn)] {
            let q = m.positions[v];
            assert!(q.z > 0.0 && (q - p).abs().max_element() <= 2.0 * ulp(0.35), "{v}: {q:?}");
        }
        assert_eq!(&m.positions[..3], &[DVec3::ZERO, DVec3::X, DVec3::Y]);
        assert_eq!(m.positions[7], DVec3::new(0.3, 0.35, 1.0));
    }

    #[test]
    fn a_third_vertex_rounded_across_a_neighbour_is_moved_until_the_faces_alternate() {
        // Edge 0–1 along +z, faces forward at 0° and 180°, backward at 90°, and backward at one ulp
        // above 0° (vertex 5, the other side of a sliver with face 0): forward, backward, backward,
        // forward round the edge, which pairs no wedge.
        let e = f64::EPSILON;
        let pos = vec![DVec3::ZERO, DVec3::Z, DVec3::X, DVec3::Y, DVec3::NEG_X, DVec3::new(1.0, e, 0.5)];
        let faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 0, 5]];
        let g = super::super::assemble::half_edges(&faces);
        let edge: Vec<_> = g.iter().copied().filter(|h| (h.0, h.1) == (0, 1)).collect();
        assert!(super::super::assemble::around_edge(&pos, &faces, &edge).is_err());
        assert_eq!(reorder_edges(&pos, &faces, |_| false), None);
        let moved = reorder_edges(&pos, &faces, |v| v == 5).expect("a move");
        assert!(super::super::assemble::around_edge(&moved, &faces, &edge).is_ok());
        // Only vertex 5, to below 0° (no closer move lays it on face 0's plane, a tie refused).
        assert_eq!(&moved[..5], &pos[..5]);
        assert!(moved[5].y < 0.0 && (moved[5] - pos[5]).abs().max_element() <= 2.0 * e, "{:?}", moved[5]);
    }

    #[test]
    fn the_two_sides_of_a_sliver_out_of_order_are_merged_into_one_triangle_both_ways_round() {
        // As above, but the sliver's other side (face 3) has its third vertex an ulp from face 0's:
        // forward at 0°, backward an ulp above it, backward at 90°, forward at 180°.
        let e = f64::EPSILON;
        let pos = vec![DVec3::ZERO, DVec3::Z, DVec3::X, DVec3::Y, DVec3::NEG_X, DVec3::new(1.0, e, 0.0)];
        let faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 0, 5]];
        let edge: Vec<_> =
            super::super::assemble::half_edges(&faces).into_iter().filter(|h| (h.0, h.1) == (0, 1)).collect();
        assert!(super::super::assemble::around_edge(&pos, &faces, &edge).is_err());
        // Only a rounded crossing is merged.
        assert_eq!(merge_within_rounding(&pos, &faces, |_| false), None);
        let m = merge_within_rounding(&pos, &faces, |v| v == 5).expect("a merge");
        assert_eq!(m.faces, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 0, 2]]);
        assert_eq!(m.gone, vec![false; 4]);
        assert_eq!(m.renamed, vec![false, false, false, true]);
        // Third vertices two ulps apart are merged too, three are not.
        let far = |k: f64| {
            let mut p = pos.clone();
            p[5].y = k * e;
            merge_within_rounding(&p, &faces, |v| v == 5).is_some()
        };
        assert!(far(2.0) && !far(3.0));
        // A needle: face 3's third vertex two ulps from the edge's end 1, at 45°, merged into it.
        let mut needle = pos.clone();
        needle[5] = DVec3::new(e, e, 1.0);
        let m = merge_within_rounding(&needle, &faces, |v| v == 5).expect("a merge");
        assert_eq!(m.faces[3], [1, 0, 1]);
        assert_eq!(m.gone, vec![false, false, false, true]);
        // An edge an ulp long from vertex 2 to a crossing, with three faces, two running it one way:
        // collapsed into 2 (every face on it loses its area).
        let mut short = pos.clone();
        short[5] = DVec3::new(1.0, e, 0.0);
        let on_short = [[2, 5, 0], [5, 2, 3], [2, 5, 4]];
        let m = merge_within_rounding(&short, &on_short, |v| v == 5).expect("a merge");
        assert_eq!(m.faces, vec![[2, 2, 0], [2, 2, 3], [2, 2, 4]]);
        assert_eq!(m.gone, vec![true; 3]);
        // Balanced, it is left to the other repairs.
        assert_eq!(merge_within_rounding(&short, &on_short[..2], |v| v == 5), None);
        // Faces that alternate are left alone.
        let fine = [[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 0, 5]];
        let mut p = pos.clone();
        p[5] = DVec3::new(0.0, -1.0, 0.0);
        assert_eq!(merge_within_rounding(&p, &fine, |_| true), None);
    }

    #[test]
    fn moves_are_every_offset_within_reach_nearest_first() {
        let d = offsets();
        assert_eq!(d.len(), 124);
        assert_eq!(&d[..3], &[glam::IVec3::new(-1, 0, 0), glam::IVec3::new(0, -1, 0), glam::IVec3::new(0, 0, -1)]);
        assert!(d.windows(2).all(|w| w[0].abs().max_element() <= w[1].abs().max_element() && w[0] != w[1]));
        assert!(!d.contains(&glam::IVec3::ZERO));
        assert_eq!(ulp(1.0), f64::EPSILON);
        assert_eq!(ulp(0.25), 2f64.powi(-54));
    }
}
