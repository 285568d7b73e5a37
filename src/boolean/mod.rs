//! The exact boolean kernel (CTIN: exact decisions, named intersection points).
//!
//! Stages, one file each, in the order the data flows:
//! 1. `broadphase` — candidate triangle pairs from an adaptive kd split with conservative
//!    triangle–box tests (tight for the long thin triangles of revolved bodies);
//! 2. `intersect` — per pair, the exact intersection from `orient3d` signs of input vertices; new
//!    points are *named* by their cause, so both meshes share them by construction;
//! 3. `coplanar` — coplanar pairs overlaid with `orient2d` in a projection;
//! 4. `retriangulate` — each cut triangle re-triangulated with spade's CDT in reference coordinates
//!    where points on an edge are exactly collinear;
//! 5. `classify` — patches between cut edges, one exact inside/outside test each (`solid`);
//! 6. `assemble` — regularised set rules, rounding repair, non-manifold touching split, result checked
//!    (and, where rounding made it cross itself, untangled: `untangle`).
//!
//! **Where rounding enters.** All topological decisions use exact predicates on input coordinates. New
//! points get f64 coordinates, computed once per name from the input coordinates in double-double
//! arithmetic and rounded once, so they are (all but) correctly rounded; in particular points on one
//! edge keep their order coordinate by coordinate. A coordinate that the point's feature fixes (a
//! crossing of a level cap, or of a level edge) is that coordinate exactly, so a result's level faces
//! stay level (`intersect`). Four places look at those rounded values, each
//! documented where it happens:
//! * distinct names whose coordinates round to the same bits become one vertex (consistently, since
//!   vertex ids are keyed by coordinates), points on an edge are ordered by their coordinates, an
//!   interior point that rounds onto or beyond its triangle's edge becomes a point of that edge (for
//!   both triangles of the edge), interior points of one triangle that place alike, points crowding
//!   an edge's end within one quantum or whose parameter quantises onto it, and neighbours on an
//!   edge whose parameters quantise alike there and that lie inside two triangles of the other input
//!   meeting at an edge (one edge crossing a ridge twice within an ulp) are merged into one named
//!   point (`retriangulate`, `coplanar`, `retriangulate/places`).
//!   A merged point lies, on each input, where the places (vertex, edge or triangle) of the names it
//!   joins meet — two edges of one fan at their vertex — so every triangle that held one of them holds
//!   it; a merge is refused where the places do not meet, or where it would move a point farther
//!   than 2⁻⁴² of the model's largest coordinate (along an operand's ulp-wide sliver two edges meet
//!   only at its far corner). Interior points of one triangle that place alike and may not merge
//!   are moved an ulp apart in its reference plane instead, and one point left on two edges of a
//!   triangle (two names that rounded alike across such a sliver) stays on both, the triangle
//!   pinched shut between them. Where an edge of each input crosses the other's triangle and the
//!   two crossings lie within that resolution (two edges passing each other an ulp apart, as the
//!   meridians of coaxial bodies do), the two are one point of both edges from the start, under the
//!   rule the edge collapse below applies to them (`retriangulate`). A point lying on an edge
//!   between the positions of the names a merged point was made of joins it (points on an edge keep
//!   their order), and two cuts that rounding made cross on one triangle merge their ends nearest
//!   the crossing (`retriangulate`, `retriangulate/places`);
//! * a patch with no input vertex off the other surface and no sub-triangle inside one coplanar overlay
//!   is tested at the centroid of its largest sub-triangles; a centroid exactly on the other surface
//!   takes the relation of the overlays its corners belong to (a sliver narrower than one ulp,
//!   `classify`). Such test points can be misled by the rounding of a sliver's corners, so: a
//!   sub-triangle both sides hold with the same corners (a twin) takes its relation alone; a patch of
//!   A and one of B with the same boundary of named points whose labels disagree are coplanar; and
//!   where the result would not close around a patch labelled by a centroid (or by nothing), the few
//!   such patches there take the labels that close it for all three operations (`classify`);
//! * the result is repaired where rounding made a triangle exactly collinear (edge flip) or an edge
//!   shorter than 2⁻⁴² of the model size (edge collapse under the link condition, also where two names
//!   rounded onto one point folded a fan shut) — but an edge between two exact points (input
//!   vertices, or named points whose rounded coordinates satisfy their names' incidences exactly,
//!   `exact_points`) only where it bounds a face of zero area that no flip removes: such points are
//!   apart in the exact answer however close, but that face can be in no result; fresh faces that
//!   have become one triangle twice in opposite orientations (a sliver both sides kept, once a flip
//!   made its two triangulations agree, or whose crossings rounded onto the corners of an input
//!   triangle passed through, which then cancels with it) cancel, by vertex ids, bounding nothing;
//!   and faces around a non-manifold edge are ordered by exact `orient3d` on their rounded vertices
//!   and paired into solid wedges, or into empty ones where solid ones cannot part the edge
//!   (`assemble`) — where rounding put a sliver's two sides the wrong way round there, so that the
//!   order does not alternate, a rounded crossing among the faces' corners is moved by an ulp or two
//!   until it does (`untangle`);
//! * where the exact check below finds two triangles crossing (a feature of the exact answer below
//!   the rounding: a ring of one body lying, in the profile, on a cone of the other), a corner of the
//!   pair that is a rounded crossing (never an input vertex or an exact point) is moved by one or two
//!   units in the last place, nearest first, to where the triangles around it meet nothing
//!   improperly, by the same exact check on the triangles near them; every crossing found is
//!   repaired so, then the whole result is checked again (`untangle`). Where no move clears a
//!   crossing, a rounded crossing within two ulps of another corner of a crossing triangle (a
//!   needle) is merged into that corner, and the result is made and checked again (`assemble`);
//! * where all that still leaves a failure (faces that do not close where both sides of an ulp-wide
//!   wedge were labelled inside the other body), the subdivision is made again with every rounded
//!   crossing inside a triangle within two ulps of one of that triangle's corners merged into the
//!   corner, its places meeting as any merge's do, then labelled and assembled from that; if that
//!   fails too, the first error stands (`solve_with`, `retriangulate`). Only a failing result
//!   takes this path: done up front, it would also join real features an ulp across (two cubes
//!   overlapping by 2⁻⁵⁰ along an edge lost their intersection's corners).
//!
//! Every result is checked (closed, oriented, edge- and vertex-manifold, no zero-area triangle, and
//! exactly for self-intersections of every triangle the kernel made against every result triangle
//! whose bounds overlap it, crowds such as the axis of coaxial cap fans included: `result_check`); a
//! failure is returned as [`BooleanError::Internal`] — or, when an operand intersects itself (the usual
//! cause), as [`BooleanError::SelfIntersecting`] — never as a broken mesh.

mod assemble;
mod broadphase;
mod classify;
mod coplanar;
mod corner_contact;
mod error;
mod exact_points;
mod frame;
mod hub;
mod intersect;
mod result_check;
mod retriangulate;
mod solid;
mod untangle;
mod valid;

use std::borrow::Cow;

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;
use rayon::prelude::*;

pub use error::{BooleanError, Operand};
pub use valid::Solid;

use crate::mesh::Mesh;
use intersect::Operands;

/// A regularized set operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Op {
    /// A ∪ B.
    Union,
    /// A ∩ B.
    Intersection,
    /// A − B.
    Difference,
}

/// `a op b` for two closed, oriented, manifold meshes (solids). The result is a solid (possibly empty):
/// every triangle keeps the source tag of the input face it lies on, materials are the union of both
/// inputs', normals are `None`.
///
/// Self-intersection of an operand is not checked up front (it costs as much as the boolean on cap fans);
/// when the kernel cannot produce a solid, the operands are checked and a self-intersection is reported
/// as [`BooleanError::SelfIntersecting`] instead of an internal failure.
///
/// Both operands are checked on every call; [`Solid::boolean`] checks each operand once, for chains.
pub fn boolean(a: &Mesh, b: &Mesh, op: Op) -> Result<Mesh, BooleanError> {
    // The checks that make the operands safe to index and to compute with come first; the rest of the
    // operand checks (the topology and volume of `check_operand`, most of its cost) runs beside the
    // broadphase, the one stage that reads the operands before them ([`solve_with`]). Errors are those
    // of the checks in operand order either way: with an unusable operand they simply run first.
    if check_usable(a, Operand::A).and(check_usable(b, Operand::B)).is_err() {
        check_operand(a, Operand::A)?;
        check_operand(b, Operand::B)?;
    }
    let check = || {
        let (ca, cb) = rayon::join(|| check_solid_operand(a, Operand::A), || check_solid_operand(b, Operand::B));
        ca.and(cb)
    };
    solve_with(a, b, op, None, check).map_err(|e| explain(e, &[(a, Operand::A), (b, Operand::B)]))
}

/// Replaces an internal failure by the self-intersection of an operand that caused it, if any.
fn explain(e: BooleanError, operands: &[(&Mesh, Operand)]) -> BooleanError {
    if !matches!(e, BooleanError::Internal(_)) {
        return e;
    }
    for &(m, operand) in operands {
        if let Some(x) = crate::mesh::self_intersections(m, Some(1)).first() {
            return BooleanError::SelfIntersecting { operand, first: x.a, second: x.b };
        }
    }
    e
}

/// `op` over all `operands`: union and intersection as a balanced fold, difference as the first minus the
/// union of the rest. No operand gives an empty mesh. Errors about an input name its index.
pub fn boolean_n(operands: &[Mesh], op: Op) -> Result<Mesh, BooleanError> {
    boolean_n_with(operands, op, None)
}

/// [`boolean_n`] that gives up with [`BooleanError::Cancelled`] soon after `cancel` becomes true
/// (set from another thread). The flag is checked between the kernel's stages and per candidate
/// pair in its parallel intersection loop, so one big boolean stops within about one stage's time,
/// not only after it is done.
pub fn boolean_n_cancellable(operands: &[Mesh], op: Op, cancel: &AtomicBool) -> Result<Mesh, BooleanError> {
    boolean_n_with(operands, op, Some(cancel))
}

fn boolean_n_with(operands: &[Mesh], op: Op, cancel: Option<&AtomicBool>) -> Result<Mesh, BooleanError> {
    for (i, m) in operands.iter().enumerate() {
        check_operand(m, Operand::Index(i))?;
    }
    let meshes: Vec<&Mesh> = operands.iter().collect();
    let named: Vec<(&Mesh, Operand)> = operands.iter().enumerate().map(|(i, m)| (m, Operand::Index(i))).collect();
    let out = fold_operands(&meshes, op, cancel).map_err(|e| explain(e, &named))?;
    Ok(out.into_owned())
}

/// `Err(Cancelled)` once `cancel` is set.
fn check_cancel(cancel: Option<&AtomicBool>) -> Result<(), BooleanError> {
    match cancel {
        Some(c) if c.load(Ordering::Relaxed) => Err(BooleanError::Cancelled),
        _ => Ok(()),
    }
}

/// The n-ary evaluation on checked operands. Operands are borrowed, not copied, unless they need
/// [`cleaned`]: a lone operand comes back in result form, borrowed if it already was.
fn fold_operands<'a>(
    operands: &[&'a Mesh],
    op: Op,
    cancel: Option<&AtomicBool>,
) -> Result<Cow<'a, Mesh>, BooleanError> {
    match (op, operands) {
        (_, []) => Ok(Cow::Owned(Mesh::new())),
        (Op::Difference, [first]) => Ok(cleaned(first)),
        (Op::Difference, [first, rest @ ..]) => {
            let tool = fold(rest.iter().map(|m| cleaned(m)).collect(), Op::Union, cancel)?;
            Ok(Cow::Owned(solve(first, &tool, Op::Difference, cancel)?))
        }
        _ => fold(operands.iter().map(|m| cleaned(m)).collect(), op, cancel),
    }
}

/// Balanced pairwise reduction (depth log n keeps intermediate meshes small and work parallel). A lone
/// operand stays borrowed.
fn fold<'a>(mut level: Vec<Cow<'a, Mesh>>, op: Op, cancel: Option<&AtomicBool>) -> Result<Cow<'a, Mesh>, BooleanError> {
    while level.len() > 1 {
        let next: Vec<Option<Result<Mesh, BooleanError>>> = level
            .par_chunks(2)
            .map(|c| match c {
                [x, y] => Some(solve(x, y, op, cancel)),
                _ => None,
            })
            .collect();
        let odd = if level.len().is_multiple_of(2) { None } else { level.pop() };
        let mut solved: Vec<Cow<'_, Mesh>> = Vec::with_capacity(next.len());
        for r in next.into_iter().flatten() {
            solved.push(Cow::Owned(r?));
        }
        solved.extend(odd);
        level = solved;
    }
    Ok(level.pop().unwrap_or(Cow::Owned(Mesh::new())))
}

/// `m` in result form: no normals, no unused vertices; borrowed when it already is.
fn cleaned(m: &Mesh) -> Cow<'_, Mesh> {
    if m.normals.is_none() && all_vertices_used(m) {
        return Cow::Borrowed(m);
    }
    let mut c = m.clone();
    c.normals = None;
    Cow::Owned(c.without_unused_vertices())
}

/// Every vertex is a corner of some triangle (then [`Mesh::without_unused_vertices`] changes nothing).
fn all_vertices_used(m: &Mesh) -> bool {
    let mut used = vec![false; m.positions.len()];
    let mut count = 0;
    for &i in m.triangles.iter().flatten() {
        if let Some(u) = used.get_mut(i as usize) {
            count += usize::from(!*u);
            *u = true;
        }
    }
    count == m.positions.len()
}

/// Coordinates beyond this are refused (products in the exact predicates must stay finite).
const MAX_COORDINATE: f64 = 1e100;

/// The part of [`check_operand`] the kernel's stages rely on not to panic, or its predicates to be
/// exact: usable structure (vertex ids in range, finite coordinates), coordinates within
/// [`MAX_COORDINATE`] and on [`crate::geom::EXACT_GRID`], with its errors. The broadphase may run on an
/// operand that has passed only this (see [`solve_with`]).
fn check_usable(m: &Mesh, operand: Operand) -> Result<(), BooleanError> {
    m.check_structure().map_err(|source| BooleanError::Structure { operand, source })?;
    if let Some(vertex) = m.positions.iter().position(|p| p.abs().max_element() > MAX_COORDINATE) {
        return Err(BooleanError::OutOfRange { operand, vertex });
    }
    if let Some((vertex, value)) = first_off_grid(&m.positions) {
        return Err(BooleanError::TooFine { operand, vertex, value });
    }
    Ok(())
}

/// The first vertex with a coordinate off [`crate::geom::EXACT_GRID`], and that coordinate (the kernel's
/// own new points are rounded onto it, so a result is a valid operand again).
fn first_off_grid(positions: &[glam::DVec3]) -> Option<(usize, f64)> {
    let off = |p: &glam::DVec3| p.to_array().into_iter().find(|&x| !crate::geom::on_exact_grid(x));
    positions.iter().enumerate().find_map(|(v, p)| off(p).map(|x| (v, x)))
}

/// An input must be a solid: usable structure, closed, manifold, oriented, no degenerate triangle,
/// non-negative volume.
fn check_operand(m: &Mesh, operand: Operand) -> Result<(), BooleanError> {
    check_usable(m, operand)?;
    check_solid_operand(m, operand)
}

/// The rest of [`check_operand`] on an operand that passed [`check_usable`]: closed, manifold,
/// oriented, no degenerate triangle, non-negative volume.
fn check_solid_operand(m: &Mesh, operand: Operand) -> Result<(), BooleanError> {
    // The report's answers that refuse an operand, without the rest of the report.
    let v = crate::mesh::check_solid(m);
    if let (true, Some(first_triangle)) = (v.degenerate_triangles > 0, v.first_degenerate_triangle) {
        return Err(BooleanError::Degenerate { operand, triangles: v.degenerate_triangles, first_triangle });
    }
    if let (true, Some(first_vertex)) = (v.nonmanifold_edges > 0, v.first_nonmanifold_vertex) {
        return Err(BooleanError::NonManifoldEdge { operand, edges: v.nonmanifold_edges, first_vertex });
    }
    if let (true, Some(first_vertex)) = (v.boundary_edges > 0, v.first_boundary_vertex) {
        return Err(BooleanError::Open { operand, edges: v.boundary_edges, first_vertex });
    }
    if let (true, Some(first_vertex)) = (v.misoriented_edges > 0, v.first_misoriented_vertex) {
        return Err(BooleanError::Misoriented { operand, edges: v.misoriented_edges, first_vertex });
    }
    if let (true, Some(first_vertex)) = (v.nonmanifold_vertices > 0, v.first_nonmanifold_vertex_pinch) {
        return Err(BooleanError::NonManifoldVertex { operand, vertices: v.nonmanifold_vertices, first_vertex });
    }
    if v.volume < 0.0 {
        return Err(BooleanError::InsideOut { operand, volume: v.volume });
    }
    Ok(())
}

/// The kernel proper, on checked operands; with `cancel`, it stops between stages once it is set.
fn solve(a: &Mesh, b: &Mesh, op: Op, cancel: Option<&AtomicBool>) -> Result<Mesh, BooleanError> {
    solve_with(a, b, op, cancel, || Ok(()))
}

/// [`solve`] on operands that have passed [`check_usable`], with the rest of their checks, `check`,
/// run beside the broadphase: its serial stretches (the common axis, the bounds of the meshes) leave a
/// thread free. The broadphase only bounds and separates triangles by exact sign tests on their
/// coordinates, which needs no more than usable structure (it is tested on operands that fail every
/// other check). Nothing later starts before `check` has passed, and its error, if any, is the
/// result: the broadphase's candidates on a refused operand are dropped unused.
fn solve_with<C>(a: &Mesh, b: &Mesh, op: Op, cancel: Option<&AtomicBool>, check: C) -> Result<Mesh, BooleanError>
where
    C: FnOnce() -> Result<(), BooleanError> + Send,
{
    if a.is_empty() || b.is_empty() {
        check()?;
        let mut out = match op {
            Op::Union if a.is_empty() => cleaned(b).into_owned(),
            Op::Union | Op::Difference => cleaned(a).into_owned(),
            Op::Intersection => Mesh::new(),
        };
        if a.is_empty() && op == Op::Difference {
            out = Mesh::new();
        }
        for m in [a, b] {
            for (t, mat) in &m.materials {
                out.materials.entry(*t).or_insert_with(|| mat.clone());
            }
        }
        return Ok(out);
    }
    check_cancel(cancel)?;
    let ops = Operands { mesh: [a, b] };
    // One axis steers the culling of both the broadphase and the result check.
    let broadphase = || {
        let (axis, hubs) = frame::common_axis_and_hubs(a, b);
        let candidates = broadphase::candidate_pairs(a, b, axis.as_ref(), &hubs);
        (axis, hubs, corner_contact::set_apart(a, b, candidates))
    };
    let ((axis, hubs, (candidates, touching)), checked) = rayon::join(broadphase, check);
    checked?;
    check_cancel(cancel)?;
    // The vertex marks and the operands' point-in-solid preparation need only the candidates and the
    // operands: they run beside the intersections (one serial pass while the other threads intersect).
    let (pairs, (near, solids)) = rayon::join(
        // Once cancelled, the remaining pairs are skipped (rayon cannot stop a collect early).
        || intersect::intersect_pairs(&ops, &candidates, &|| check_cancel(cancel).is_err()),
        || (near_vertices(a, b, [&candidates, &touching], &hubs), [solid::Solid::new(a), solid::Solid::new(b)]),
    );
    check_cancel(cancel)?;
    drop((candidates, touching));
    // The stages after the intersections; with `snap`, rounded crossings within rounding of a corner
    // of their triangle are merged into it first. That runs only where the plain pass fails: up
    // front it would also join real features an ulp across (see the module docs).
    let finish = |snap: bool| {
        let sub = retriangulate::subdivide(&ops, &pairs, [&near[0], &near[1]], snap)?;
        check_cancel(cancel)?;
        // The two sides are independent, and much of each is one thread's work (patches).
        let [la, lb] = classify::label_both(&sub, &solids, op)?;
        check_cancel(cancel)?;
        assemble::assemble(&ops, &sub, [&la, &lb], op, axis.as_ref())
    };
    match finish(false) {
        Err(first @ BooleanError::Internal(_)) => finish(true).map_err(|e| match e {
            BooleanError::Cancelled => e,
            _ => first,
        }),
        done => done,
    }
}

/// Per side, which vertices are corners of a candidate pair's triangle, those intersected and those
/// touching only at a shared corner alike ([`corner_contact`]), or of a triangle with one of `hubs`
/// as a corner (the broadphase skips the pairs of those that touch only at the hub: [`hub`]): only
/// those can coincide with a point of the other side (see [`retriangulate::subdivide`]).
fn near_vertices(a: &Mesh, b: &Mesh, candidates: [&[(u32, u32)]; 2], hubs: &[DVec3]) -> [Vec<bool>; 2] {
    let mut near = [vec![false; a.positions.len()], vec![false; b.positions.len()]];
    for &(x, y) in candidates.into_iter().flatten() {
        for v in a.triangles[x as usize] {
            near[0][v as usize] = true;
        }
        for v in b.triangles[y as usize] {
            near[1][v as usize] = true;
        }
    }
    if !hubs.is_empty() {
        for (m, near) in [a, b].into_iter().zip(&mut near) {
            for t in &m.triangles {
                if t.iter().any(|&v| hubs.contains(&m.positions[v as usize])) {
                    for &v in t {
                        near[v as usize] = true;
                    }
                }
            }
        }
    }
    near
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::mesh::test_shapes::{cube, cube_at};

    #[test]
    fn overlapping_cubes_volumes_are_exact() {
        let a = cube(1.0);
        let b = cube_at(DVec3::splat(0.5), 1.0);
        let u = boolean(&a, &b, Op::Union).expect("union");
        let i = boolean(&a, &b, Op::Intersection).expect("intersection");
        let d = boolean(&a, &b, Op::Difference).expect("difference");
        assert!(u.validity().is_solid());
        assert_eq!(i.volume(), 0.125);
        assert_eq!(u.volume(), 2.0 - 0.125);
        assert_eq!(d.volume(), 1.0 - 0.125);
    }

    #[test]
    fn open_operand_is_reported_with_its_name() {
        let mut b = cube(1.0);
        b.triangles.pop();
        b.tags.pop();
        let e = boolean(&cube(1.0), &b, Op::Union).unwrap_err();
        assert!(matches!(e, BooleanError::Open { operand: Operand::B, edges: 3, .. }), "{e}");
        assert!(e.to_string().starts_with("operand B is open: 3 boundary edges"), "{e}");
    }

    #[test]
    fn operand_errors_are_the_checks_first_error_though_the_broadphase_runs_beside_them() {
        use crate::mesh::test_shapes::random_point;
        use crate::profile::{Profile, ProfilePoint};
        let cylinder = |r: f64, h0: f64, h1: f64| {
            let points = [(0.0, h0), (r, h0), (r, h1), (0.0, h1)].map(|(r, h)| ProfilePoint::sharp(r, h));
            let options = crate::RevolveOptions { segments: 48, ..Default::default() };
            crate::revolve(&Profile::open(points.to_vec()), &options).expect("revolve")
        };
        // Operands that pass `check_usable` but fail a later check, each overlapping the good operands
        // (so the broadphase, coaxial or not, has candidate pairs to find on them).
        let garbage = |m: &Mesh| -> Vec<Mesh> {
            let mut open = m.clone();
            open.triangles.pop();
            open.tags.pop();
            let mut inside_out = m.clone();
            inside_out.triangles.iter_mut().for_each(|t| t.swap(1, 2));
            let mut misoriented = m.clone();
            misoriented.triangles[0].swap(1, 2);
            let mut repeated = m.clone();
            let t = repeated.triangles[0];
            repeated.triangles.push([t[0], t[0], t[1]]);
            repeated.tags.push(repeated.tags[0]);
            let mut collapsed = m.clone();
            collapsed.positions.iter_mut().for_each(|p| *p = DVec3::splat(0.25));
            let mut on_a_line = m.clone();
            on_a_line.positions.iter_mut().for_each(|p| *p = DVec3::new(p.x, 0.0, 0.0));
            let mut doubled = m.clone();
            doubled.triangles.extend_from_within(..);
            doubled.tags.extend_from_within(..);
            let mut soup = m.clone();
            let mut seed = 7u64;
            soup.positions.iter_mut().for_each(|p| *p = random_point(&mut seed, 1.0));
            // Closed and oriented as it stands (only self-intersecting): one face flipped refuses it.
            soup.triangles[1].swap(1, 2);
            vec![open, inside_out, misoriented, repeated, collapsed, on_a_line, doubled, soup]
        };
        let goods = [cube_at(DVec3::splat(0.5), 1.0), cylinder(0.7, -0.5, 0.8)];
        let bads: Vec<Mesh> = [cube(1.0), cylinder(0.5, 0.0, 1.0)].iter().flat_map(garbage).collect();
        for (i, bad) in bads.iter().enumerate() {
            let as_a = check_operand(bad, Operand::A).expect_err(&format!("garbage {i}"));
            let as_b = check_operand(bad, Operand::B).expect_err(&format!("garbage {i}"));
            for good in &goods {
                for op in [Op::Union, Op::Intersection, Op::Difference] {
                    assert_eq!(boolean(bad, good, op).unwrap_err(), as_a, "garbage {i} as A, {op:?}");
                    assert_eq!(boolean(good, bad, op).unwrap_err(), as_b, "garbage {i} as B, {op:?}");
                }
            }
            // Two refused operands: A's error; and A's even when B is not usable at all.
            assert_eq!(boolean(bad, &bads[(i + 1) % bads.len()], Op::Union).unwrap_err(), as_a);
            let mut unusable = cube(1.0);
            unusable.triangles[0][0] = 99;
            assert_eq!(boolean(bad, &unusable, Op::Union).unwrap_err(), as_a, "garbage {i}");
            assert!(matches!(
                boolean(&goods[0], &unusable, Op::Union).unwrap_err(),
                BooleanError::Structure { operand: Operand::B, .. }
            ));
            // An empty operand does not skip the other's checks.
            assert_eq!(boolean(&Mesh::new(), bad, Op::Union).unwrap_err(), as_b);
        }
    }

    #[test]
    fn edges_passing_each_other_within_rounding_leave_no_needle_in_the_subdivision() {
        // The bench's coaxial pair: equal segment counts put both bodies' meridians in the same
        // half-planes, an ulp apart after rounding, so where a loop of the intersection crosses a
        // meridian the two meridian edges pass each other: an edge of each crosses the other's
        // triangle, a segment far shorter than the model's resolution. Each such pair is one point of
        // both edges in the subdivision already (`retriangulate::skew_needles`).
        let segments = 64;
        let c = crate::cases::bench_coaxial_spec(segments).build(None).expect("case");
        let (a, b) = (&c.a, &c.b);
        let ops = Operands { mesh: [a, b] };
        let (axis, hubs) = frame::common_axis_and_hubs(a, b);
        let candidates = broadphase::candidate_pairs(a, b, axis.as_ref(), &hubs);
        let (candidates, touching) = corner_contact::set_apart(a, b, candidates);
        let pairs = intersect::intersect_pairs(&ops, &candidates, &|| false);
        let near = near_vertices(a, b, [&candidates, &touching], &hubs);
        let sub = retriangulate::subdivide(&ops, &pairs, [&near[0], &near[1]], false).expect("subdivide");
        let exact = exact_points::Exactness::new(&ops, &sub.positions, &sub.names);
        let size = sub.positions.iter().fold(0.0f64, |r, p| r.max(p.abs().max_element()));
        let reach = size * assemble::RESOLUTION;
        let p = |v: u32| sub.positions[v as usize];
        let needles = (sub.subs.iter().flatten())
            .filter(|s| {
                (0..3).any(|k| {
                    let (u, w) = (s.v[k], s.v[(k + 1) % 3]);
                    (p(u) - p(w)).abs().max_element() <= reach && !exact.both_exact(u, w)
                })
            })
            .count();
        assert_eq!(needles, 0);
        // A merged point carries names that round to different positions: one per loop and meridian
        // where the cylinder's side crosses the cutter's two cones.
        let mut at_point: std::collections::HashMap<u32, Vec<DVec3>> = std::collections::HashMap::new();
        for (n, &x) in sub.names.names.iter().zip(&sub.names.point) {
            at_point.entry(x).or_default().push(n.position(&ops));
        }
        let merged = at_point.values().filter(|at| at.iter().any(|&q| q != at[0])).count();
        // As many as there are such pairs of triangles, their two points apart but within the
        // resolution (points that round alike are one point anyway).
        use intersect::Loc::{Edge, Interior};
        let skew = (pairs.iter())
            .filter(|pr| match (&pr.hits[..], &pr.segments[..]) {
                ([x, y], [[0, 1]]) => {
                    let crossed = |x: &intersect::Hit, y: &intersect::Hit| {
                        matches!((x.loc, y.loc), ([Edge(_), Interior], [Interior, Edge(_)]))
                    };
                    let apart = (x.name.position(&ops) - y.name.position(&ops)).abs().max_element();
                    (crossed(x, y) || crossed(y, x)) && apart > 0.0 && apart <= reach
                }
                _ => false,
            })
            .count();
        assert!(skew > segments as usize, "{skew}");
        assert_eq!(merged, skew);
        // The result is the one assembling gave when it collapsed those needles itself.
        let d = boolean(a, b, Op::Difference).expect("difference");
        assert_eq!(d.triangles.len(), 20 * segments as usize);
    }

    #[test]
    fn a_set_cancel_flag_stops_the_boolean_and_a_clear_one_changes_nothing() {
        let operands = [cube(1.0), cube_at(DVec3::splat(0.5), 1.0), cube_at(DVec3::splat(-0.5), 1.0)];
        let clear = AtomicBool::new(false);
        let with = boolean_n_cancellable(&operands, Op::Union, &clear).expect("union");
        assert_eq!(with, boolean_n(&operands, Op::Union).expect("union"));
        let set = AtomicBool::new(true);
        for op in [Op::Union, Op::Intersection, Op::Difference] {
            let e = boolean_n_cancellable(&operands, op, &set).unwrap_err();
            assert_eq!(e, BooleanError::Cancelled);
            assert!(!e.is_bad_input());
        }
    }
}
