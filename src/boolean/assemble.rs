//! Stage 6 — assemble the result from the classified sub-triangles.
//!
//! Regularised set rules pick sub-triangles by label (one copy of a shared coplanar region). Where the
//! exact result touches itself along an edge (more than two faces on it) the faces are paired around the
//! edge, in exact angular order, so that each pair bounds one solid wedge (or one empty wedge, where
//! solid ones cannot part the edge); vertices are then split per fan of faces connected through such
//! pairings, so every edge has two faces and every vertex one fan. The result is checked
//! (`result_check`) before it is returned.

use crate::mesh::disjoint_sets::{disjoint_sets, find, union};
use std::collections::BTreeMap;

use glam::DVec3;
use rayon::prelude::*;
use smallvec::SmallVec;

use super::classify::Label;
use super::error::BooleanError;
use super::exact_points::Exactness;
use super::frame::Frame;
use super::intersect::Operands;
use super::retriangulate::{FxMap, Subdivision};
use super::Op;
use crate::mesh::{Mesh, SourceTag};

/// Whether a sub-triangle of `side` with `label` is kept by `op`, and whether it is flipped.
pub(crate) fn keep(op: Op, side: usize, label: Label) -> Option<bool> {
    use Label::*;
    match (op, side, label) {
        (Op::Union, 0, Outside | CoplanarSame) | (Op::Union, 1, Outside) => Some(false),
        (Op::Intersection, 0, Inside | CoplanarSame) | (Op::Intersection, 1, Inside) => Some(false),
        (Op::Difference, 0, Outside | CoplanarOpposite) => Some(false),
        (Op::Difference, 1, Inside) => Some(true),
        _ => None,
    }
}

/// The result mesh: kept faces, non-manifold edges and vertices split, unused vertices dropped; checked
/// for self-intersections, culled about `axis` (the operands' common axis) when there is one.
pub(crate) fn assemble(
    ops: &Operands,
    sub: &Subdivision,
    labels: [&[Label]; 2],
    op: Op,
    axis: Option<&Frame>,
) -> Result<Mesh, BooleanError> {
    // The kept sub-triangles of A, then of B: each side gathered on its own thread.
    let side = |side: usize| {
        let (subs, tags_of) = (&sub.subs[side], &ops.mesh[side].tags);
        let mut out = (Vec::with_capacity(subs.len()), Vec::with_capacity(subs.len()), Vec::with_capacity(subs.len()));
        for (s, &l) in subs.iter().zip(labels[side]) {
            if let Some(flip) = keep(op, side, l) {
                out.0.push(if flip { [s.v[0], s.v[2], s.v[1]] } else { s.v });
                out.1.push(tags_of[s.src as usize]);
                out.2.push(s.fresh);
            }
        }
        out
    };
    let ((mut faces, mut tags, mut fresh), b) = rayon::join(|| side(0), || side(1));
    faces.extend_from_slice(&b.0);
    tags.extend_from_slice(&b.1);
    fresh.extend_from_slice(&b.2);
    drop(b);
    let mut materials = BTreeMap::new();
    for m in ops.mesh {
        for (t, mat) in &m.materials {
            materials.entry(*t).or_insert_with(|| mat.clone());
        }
    }
    let exact = Exactness::new(ops, &sub.positions, &sub.names);
    let both_exact = |u: u32, w: u32| exact.both_exact(u, w);
    let (mut faces, tags, mut fresh, no_caps) = remove_caps(&sub.positions, faces, tags, fresh, &both_exact);
    let (positions, triangles) = compact(&sub.positions, &faces);
    let mut mesh = Mesh { positions, triangles, tags, normals: None, materials };
    let movable_point = |v: u32| exact.is_rounded_crossing(v);
    let finish = |mesh: Mesh, faces: Vec<[u32; 3]>, fresh: Vec<bool>| {
        settle(&sub.positions, mesh, faces, fresh, axis, &movable_point)
    };
    let check = |m: &Mesh, fresh: &[bool]| super::result_check::check_fresh_triangles(m, fresh, axis);
    // The usual case: no faces cancel ([`opposite_faces`]) and the compact mesh is a solid as it stands,
    // and then it is the result. Its check runs alongside both tests (their serial parts would leave a
    // thread idle) and counts only when both hold. With a fresh face possibly collinear the check waits
    // for them (it then has seen every face well-shaped). Dropping faces makes no face collinear, so
    // `no_caps` still holds after it.
    let mut tested = None;
    if no_caps {
        let ((gone, solid), checked) = rayon::join(
            || rayon::join(|| opposite_faces(&faces, &fresh), || is_compact_solid(&mesh, &fresh, no_caps)),
            || check(&mesh, &fresh),
        );
        if gone.is_none() && solid {
            return if checked.is_err() { finish(mesh, faces, fresh) } else { Ok(mesh) };
        }
        tested = Some(gone);
    }
    // Not a solid as it stands without cancelling faces, when that was tested above.
    let not_solid = matches!(tested, Some(None));
    if let Some(gone) = tested.unwrap_or_else(|| opposite_faces(&faces, &fresh)) {
        (faces, mesh.tags, fresh) = without_faces(&gone, faces, std::mem::take(&mut mesh.tags), fresh);
        (mesh.positions, mesh.triangles) = compact(&sub.positions, &faces);
    }
    if !not_solid && is_compact_solid(&mesh, &fresh, no_caps) {
        return finish(mesh, faces, fresh);
    }
    // Where the faces still do not make a surface, rounded crossings are merged into points within
    // an ulp or two ([`super::untangle::merge_within_rounding`]): an edge that short which does not
    // close, the two sides of a sliver thinner than the rounding, a needle. A merge can leave another
    // such place on a neighbouring edge, so a few rounds.
    let mut round = 0;
    (mesh.positions, mesh.triangles) = loop {
        let e = match split_reordered(&sub.positions, &faces, movable_point) {
            Ok(split) => break split,
            Err(e) => e,
        };
        round += 1;
        let merged = (round <= MERGE_ROUNDS)
            .then(|| super::untangle::merge_within_rounding(&sub.positions, &faces, movable_point));
        let m = merged.flatten().ok_or(e)?;
        (faces, mesh.tags, fresh) = after_merge(m, std::mem::take(&mut mesh.tags), fresh);
    };
    check_result(&mesh)?;
    finish(mesh, faces, fresh)
}

/// `mesh` checked and, where it crosses itself, untangled ([`super::untangle::check_or_untangle`]).
/// Its triangles follow `faces` (ids into `pos`) one for one; `movable` tells the rounded crossings
/// among those ids, the points a repair may move. Where a crossing stands, the needles at it are
/// merged ([`super::untangle::merge_needles`]), the surface is made again from the merged faces as
/// [`assemble`] makes it, and checked and untangled once more; failing that, the first error stands.
fn settle(
    pos: &[DVec3],
    mut mesh: Mesh,
    faces: Vec<[u32; 3]>,
    fresh: Vec<bool>,
    axis: Option<&Frame>,
    movable: &(dyn Fn(u32) -> bool + Sync),
) -> Result<Mesh, BooleanError> {
    // Per result vertex, through the faces, whether a repair may move it.
    let per_vertex = |m: &Mesh, faces: &[[u32; 3]]| {
        let mut out = vec![false; m.positions.len()];
        for (t, f) in m.triangles.iter().zip(faces) {
            for k in 0..3 {
                out[t[k] as usize] = movable(f[k]);
            }
        }
        out
    };
    let tangled = match super::untangle::untangle(&mut mesh, &fresh, axis, |m| per_vertex(m, &faces)) {
        Ok(()) => return Ok(mesh),
        Err(t) => t,
    };
    let first = super::result_check::crossing_error(tangled.first.0, tangled.first.1);
    let Some(merged) = super::untangle::merge_needles(pos, &faces, &tangled.left, movable) else {
        return Err(first);
    };
    let (faces, tags, fresh) = after_merge(merged, mesh.tags, fresh);
    let Ok((positions, triangles)) = split_reordered(pos, &faces, movable) else {
        return Err(first);
    };
    let mut out = Mesh { positions, triangles, tags, normals: None, materials: mesh.materials };
    match check_result(&out)
        .and_then(|()| super::untangle::check_or_untangle(&mut out, &fresh, axis, |m| per_vertex(m, &faces)))
    {
        Ok(()) => Ok(out),
        Err(_) => Err(first),
    }
}

/// The faces after a merge of points `m`, with their tags and fresh flags: a renamed face is fresh, a
/// face that lost a corner goes, and so do the two sides of a merged sliver, one triangle both ways
/// round ([`opposite_faces`]).
fn after_merge(
    m: super::untangle::Merged,
    tags: Vec<SourceTag>,
    mut fresh: Vec<bool>,
) -> (Vec<[u32; 3]>, Vec<SourceTag>, Vec<bool>) {
    for (f, r) in fresh.iter_mut().zip(&m.renamed) {
        *f |= *r;
    }
    let (faces, tags, fresh) = without_faces(&m.gone, m.faces, tags, fresh);
    match opposite_faces(&faces, &fresh) {
        Some(gone) => without_faces(&gone, faces, tags, fresh),
        None => (faces, tags, fresh),
    }
}

/// [`split_nonmanifold`] of `faces` on `pos`; where the faces around an edge do not alternate, again
/// with rounded points there moved by an ulp or two (`movable`: per vertex, whether it is a rounded
/// crossing; [`super::untangle::reorder_edges`]), a few rounds at most, or the error stands.
fn split_reordered(
    pos: &[DVec3],
    faces: &[[u32; 3]],
    movable: impl Fn(u32) -> bool,
) -> Result<(Vec<DVec3>, Vec<[u32; 3]>), BooleanError> {
    let mut moved: Option<Vec<DVec3>> = None;
    for _ in 0..REORDER_ROUNDS {
        let at = moved.as_deref().unwrap_or(pos);
        let e = match split_nonmanifold(at, faces) {
            Ok(split) => return Ok(split),
            Err(e) => e,
        };
        moved = Some(super::untangle::reorder_edges(at, faces, &movable).ok_or(e)?);
    }
    split_nonmanifold(moved.as_deref().unwrap_or(pos), faces)
}

/// Rounds of [`split_reordered`]: each moves points for every edge whose faces do not alternate, and
/// one move can upset an edge passed before it.
const REORDER_ROUNDS: usize = 4;

/// Rounds of [`super::untangle::merge_within_rounding`] in [`assemble`].
const MERGE_ROUNDS: usize = 4;

/// `faces` in compact form: vertices numbered by first use, unused ones dropped.
fn compact(pos: &[DVec3], faces: &[[u32; 3]]) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut new_id: Vec<u32> = vec![u32::MAX; pos.len()];
    let mut positions = Vec::with_capacity(pos.len().min(3 * faces.len()));
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(faces.len());
    for t in faces {
        let mut out = [0u32; 3];
        for k in 0..3 {
            let id = &mut new_id[t[k] as usize];
            if *id == u32::MAX {
                *id = positions.len() as u32;
                positions.push(pos[t[k] as usize]);
            }
            out[k] = *id;
        }
        triangles.push(out);
    }
    (positions, triangles)
}

/// Whether the [`compact`] form `m` of the kept faces is the result as it stands: closed, edge-manifold,
/// oriented, no pinched vertex and no zero-area fresh triangle. That is the usual case, decided in
/// linear time; otherwise (the exact solid touches itself, or something is wrong) the general pass
/// ([`split_nonmanifold`], then [`check_result`]) runs on the faces. When both apply they give the same
/// mesh: with every vertex a single fan, each corner class of [`split_nonmanifold`] is one vertex,
/// numbered by first use as in [`compact`]. A triangle that is not fresh is an input triangle with its
/// input corners, which the operand check found to have a non-zero area. `no_caps`: no fresh face is
/// exactly collinear, known already ([`remove_caps`] found none in its last scan of them).
fn is_compact_solid(m: &Mesh, fresh: &[bool], no_caps: bool) -> bool {
    let (positions, triangles) = (&m.positions, &m.triangles);
    let flat = || {
        !no_caps
            && triangles.par_iter().zip(fresh).with_min_len(4096).any(|(t, &f)| {
                f && crate::geom::collinear3d(
                    positions[t[0] as usize],
                    positions[t[1] as usize],
                    positions[t[2] as usize],
                )
            })
    };
    let (solid, flat) = rayon::join(|| crate::mesh::is_closed_manifold(positions.len(), triangles), flat);
    solid && !flat
}

/// The pairs of kept faces with the same three vertices in opposite orientations, marked per face to be
/// dropped (`None`: there are none, the usual case). Such a pair bounds
/// no volume: as an oriented surface the two cancel, so the result without them is closed and
/// oriented wherever it was, and the regularised solid is the same. The test is on vertex ids alone.
/// Both cases so far come from slivers between surfaces that pass within rounding of each other,
/// whose quad of named points each side cut along a different diagonal (kept by both, each outside
/// or inside the other), until `remove_caps` flipped a diagonal it found collinear on one side: the
/// two copies are then one triangle twice. Seed 1 case 335 (union): no pairing around its edges
/// can separate it from the real ring contact there. Seed 0xC0FFEE case 147 (difference): the pair
/// is a closed component of its own, two triangles in one place. (The first of each orientation
/// goes, in input order, so the result is deterministic.)
fn opposite_faces(faces: &[[u32; 3]], fresh: &[bool]) -> Option<Vec<bool>> {
    // The corners rotated to start at the smallest, the other two sorted; and whether they were.
    let key = |v: [u32; 3]| {
        let k = (0..3).min_by_key(|&k| v[k]).unwrap_or(0);
        let (a, b, c) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
        ([a, b.min(c), b.max(c)], b < c)
    };
    // Fresh faces, and the input triangles passed through that have a fresh copy: a coinciding face
    // of the other operand would have cut one, but rounding can merge a cut piece's corners onto an
    // uncut triangle's own (a rotated tube: the bore's cap triangle, uncut, and the sliver of the
    // outer cap over it, whose crossings rounded onto the bore's rim vertices).
    // (key, whether it was sorted already, face)
    type Keyed = ([u32; 3], bool, u32);
    let keyed_face = |(f, &t): (usize, &[u32; 3])| {
        let (k, up) = key(t);
        (k, up, f as u32)
    };
    let mut keyed: Vec<Keyed> = faces.iter().enumerate().filter(|&(f, _)| fresh[f]).map(keyed_face).collect();
    // Keys lead with their smallest vertex: a counting pass sorts them (as `sort_unstable` would).
    let sort = |keyed: &mut Vec<Keyed>| crate::mesh::vertex_sort::sort_by_first_vertex(keyed, |k| k.0[0]);
    sort(&mut keyed);
    // An input triangle is looked up only when its smallest vertex leads a fresh key.
    let mut leads = vec![false; keyed.last().map_or(0, |k| k.0[0] as usize + 1)];
    for k in &keyed {
        leads[k.0[0] as usize] = true;
    }
    let copies: Vec<Keyed> = faces
        .par_iter()
        .enumerate()
        .with_min_len(4096)
        .filter(|&(f, _)| !fresh[f])
        .map(keyed_face)
        .filter(|k| leads.get(k.0[0] as usize) == Some(&true) && keyed.binary_search_by(|x| x.0.cmp(&k.0)).is_ok())
        .collect();
    if !copies.is_empty() {
        keyed.extend(copies);
        sort(&mut keyed);
    }
    let mut drop_face = vec![false; faces.len()];
    let mut any = false;
    for g in keyed.chunk_by(|x, y| x.0 == y.0).filter(|g| g.len() > 1) {
        let (down, mut up): (Vec<&Keyed>, Vec<_>) = g.iter().partition(|x| !x.1);
        // Each face of one orientation with the first of the other left, in face order; two input
        // triangles never (one face twice in the operands is no copy the kernel made).
        for x in down {
            let Some(i) = up.iter().position(|y| fresh[x.2 as usize] || fresh[y.2 as usize]) else { continue };
            let y = up.remove(i);
            drop_face[x.2 as usize] = true;
            drop_face[y.2 as usize] = true;
            any = true;
        }
    }
    any.then_some(drop_face)
}

/// `faces` and their `tags` and `fresh` flags without the faces marked in `gone`.
#[allow(clippy::type_complexity)]
fn without_faces(
    gone: &[bool],
    faces: Vec<[u32; 3]>,
    tags: Vec<SourceTag>,
    fresh: Vec<bool>,
) -> (Vec<[u32; 3]>, Vec<SourceTag>, Vec<bool>) {
    let kept = |f: &usize| !gone[*f];
    let pick = |n: usize| (0..n).filter(kept);
    (
        pick(faces.len()).map(|f| faces[f]).collect(),
        pick(tags.len()).map(|f| tags[f]).collect(),
        pick(fresh.len()).map(|f| fresh[f]).collect(),
    )
}

/// Pairs faces at every edge and splits vertices per fan; returns compact positions and triangles.
///
/// Around an edge with more than two faces, the faces in their exact angular order alternate in
/// direction ([`around_edge`]); pairing each with its neighbour on one side separates the solid
/// wedges there (the solid pinched apart along the edge), with its neighbour on the other side, the
/// empty wedges (the solid joined across the edge, the space around it pinched). Both are the same
/// regularised solid. Solid wedges are tried first; an edge whose faces still share both end
/// vertices after the split — both ends are vertices where the surface passes from one body to the
/// other around the edge, so no split of the ends can part the pairs (seed 1 case 335: a ring edge
/// where the bodies touch between two slivers where they overlap) — takes the other pairing, and
/// the split is redone, a few rounds at most. This is a combinatorial choice on exact orders.
fn split_nonmanifold(pos: &[DVec3], faces: &[[u32; 3]]) -> Result<(Vec<DVec3>, Vec<[u32; 3]>), BooleanError> {
    let half = half_edges(faces);
    let corner_of = |f: u32, v: u32| -> u32 {
        let t = faces[f as usize];
        f * 3 + t.iter().position(|&x| x == v).unwrap_or(0) as u32
    };
    // Plain edges (two faces, one pair) and edges with more faces (their faces in alternating order).
    let mut plain: Vec<(u32, u32, u32, u32)> = Vec::new();
    let mut multi: Vec<(u32, u32, Fan)> = Vec::new();
    for g in half.chunk_by(|x, y| x.0 == y.0 && x.1 == y.1) {
        let (lo, hi) = (g[0].0, g[0].1);
        if g.len() == 2 {
            if g[0].4 == g[1].4 {
                return Err(BooleanError::Internal(format!("result edge {lo}–{hi} has two faces running one way")));
            }
            plain.push((lo, hi, g[0].2, g[1].2));
        } else if g.len() % 2 == 1 {
            return Err(BooleanError::Internal(format!("result edge {lo}–{hi} has {} faces", g.len())));
        } else {
            multi.push((lo, hi, around_edge(pos, faces, g)?));
        }
    }
    // Per edge with more faces: pair its empty wedges instead of its solid ones.
    let mut empty = vec![false; multi.len()];
    let mut parent = Vec::new();
    for _round in 0..4 {
        parent = disjoint_sets(faces.len() as u32 * 3);
        let pairs_of = |j: usize| -> Vec<(u32, u32)> {
            let (order, want) = (&multi[j].2, empty[j]);
            let n = order.len();
            // Solid wedges: a face whose solid side is ahead with the next; empty ones: the other faces.
            (0..n).filter(|&i| order[i].1 == want).map(|i| (order[i].0, order[(i + 1) % n].0)).collect()
        };
        for &(lo, hi, f1, f2) in &plain {
            for v in [lo, hi] {
                union(&mut parent, corner_of(f1, v), corner_of(f2, v));
            }
        }
        for (j, &(lo, hi, _)) in multi.iter().enumerate() {
            for (f1, f2) in pairs_of(j) {
                for v in [lo, hi] {
                    union(&mut parent, corner_of(f1, v), corner_of(f2, v));
                }
            }
        }
        // Edges whose pairs still share both ends: the other pairing.
        let mut stuck = Vec::new();
        for (j, &(lo, hi, _)) in multi.iter().enumerate() {
            let mut ends: Vec<(u32, u32)> = pairs_of(j)
                .into_iter()
                .map(|(f, _)| (find(&mut parent, corner_of(f, lo)), find(&mut parent, corner_of(f, hi))))
                .collect();
            ends.sort_unstable();
            if ends.windows(2).any(|w| w[0] == w[1]) {
                stuck.push(j);
            }
        }
        if stuck.is_empty() {
            break;
        }
        for j in stuck {
            empty[j] = !empty[j];
        }
    }
    let mut new_id: Vec<u32> = vec![u32::MAX; faces.len() * 3];
    let mut positions = Vec::new();
    let mut triangles = Vec::with_capacity(faces.len());
    for (f, t) in faces.iter().enumerate() {
        let mut out = [0u32; 3];
        for k in 0..3 {
            let r = find(&mut parent, (f * 3 + k) as u32) as usize;
            if new_id[r] == u32::MAX {
                new_id[r] = positions.len() as u32;
                positions.push(pos[t[k] as usize]);
            }
            out[k] = new_id[r];
        }
        triangles.push(out);
    }
    Ok((positions, triangles))
}

/// Relative resolution below which two result vertices count as one rounded point (2⁻⁴², about 2e-13
/// of the model size: new points carry tens of roundings, and real features are far above this).
pub(super) const RESOLUTION: f64 = 1.0 / 4398046511104.0;

/// Removes triangles whose rounded corners are exactly collinear. Such a triangle is exactly a thin,
/// non-degenerate triangle whose vertex was rounded onto the line of the other two. It is repaired on
/// the surface, keeping it closed and manifold:
/// * a *cap* `(a, c, b)` with `b` on `a c` and neighbour `(c, a, d)`: flip `a c` into `(c, b, d)` and
///   `(b, a, d)` — the same surface without the zero-area triangle (the neighbour's tag goes to both);
/// * otherwise, when two of its corners are within rounding of each other (a *needle*), collapse that
///   edge if the link condition holds (the two vertices share exactly the two opposite neighbours).
///
/// Two points that are both exact (`both_exact`: input vertices, or named points exactly where their
/// names put them, see [`Exactness`]) are distinct points of the exact answer however close: an edge
/// between them is no needle, and is collapsed only as the last repair of a face of zero area that no
/// flip removes (no result can hold that face).
///
/// `fresh` (per face: not an input triangle passed through) is kept aligned, and set on every face a
/// repair changes. The flag returned is true when the last scan found no cap left: then no fresh face
/// is exactly collinear.
#[allow(clippy::type_complexity)]
fn remove_caps(
    pos: &[DVec3],
    mut tris: Vec<[u32; 3]>,
    mut tags: Vec<SourceTag>,
    mut fresh: Vec<bool>,
    both_exact: &(dyn Fn(u32, u32) -> bool + Sync),
) -> (Vec<[u32; 3]>, Vec<SourceTag>, Vec<bool>, bool) {
    let p = |i: u32| pos[i as usize];
    // Coordinate resolution of the model: edges shorter than this join points that are distinct only
    // in exact arithmetic; their rounded positions fold the surface at the scale of one rounding.
    let size = crate::geom::Aabb::from_points(pos.iter().copied()).size().max_element();
    let micro2 = (size * RESOLUTION) * (size * RESOLUTION);
    // An edge within rounding whose ends are not both exact (asked only about such edges: on the
    // 2048-segment coaxial revolve, 6,912 short edges, none between exact points, about 4M
    // instructions of exact tests, a point within rounding of its edge taking their slow path).
    let needle = |t: &[u32; 3]| {
        (0..3).any(|k| {
            let (u, w) = (t[k], t[(k + 1) % 3]);
            (p(w) - p(u)).length_squared() <= micro2 && !both_exact(u, w)
        })
    };
    // Only a fresh face can be exactly collinear: the others are input triangles with their input
    // corners, which the operand check found to have a non-zero area.
    let is_cap = |t: &[u32; 3], fresh: bool| {
        *t != DEAD && (needle(t) || fresh && crate::geom::collinear3d(p(t[0]), p(t[1]), p(t[2])))
    };
    // Faces to scan: all at first; then the caps left and the faces a repair changed (whether a face is a
    // cap depends on its corners and `fresh` alone, so no other face can have become one).
    let mut scan: Option<Vec<usize>> = None;
    let mut clean = false;
    for _round in 0..8 {
        let caps: Vec<usize> = match &scan {
            None => (0..tris.len()).into_par_iter().filter(|&f| is_cap(&tris[f], fresh[f])).collect(),
            // Thousands where many caps were flipped (coaxial 2048: 16k): in parallel too.
            Some(s) => s.par_iter().copied().filter(|&f| is_cap(&tris[f], fresh[f])).collect(),
        };
        if caps.is_empty() {
            clean = true;
            break;
        }
        // The repairs look up only edges and vertex fans at corners of the caps (see `repair_caps`),
        // so the tables hold the faces at those corners. A repair gives a face only corners of the cap
        // it repairs or of that face itself, so a cap keeps marked corners through the round; should
        // one not, the round runs again from where it started with tables of all faces.
        let before = (tris.clone(), tags.clone(), fresh.clone());
        let mut corner = vec![false; pos.len()];
        for &f in &caps {
            for v in tris[f] {
                corner[v as usize] = true;
            }
        }
        let changed =
            match repair_caps(pos, &mut tris, &mut tags, &mut fresh, &caps, Some(&corner), &is_cap, micro2, both_exact)
            {
                Some(c) => c,
                None => {
                    (tris, tags, fresh) = before;
                    repair_caps(pos, &mut tris, &mut tags, &mut fresh, &caps, None, &is_cap, micro2, both_exact)
                        .unwrap_or_default()
                }
            };
        if changed.is_empty() {
            break;
        }
        let mut next = caps;
        next.extend(changed);
        next.sort_unstable();
        next.dedup();
        scan = Some(next);
    }
    // Usually no repair removed a face: nothing to filter.
    if !tris.contains(&DEAD) {
        return (tris, tags, fresh, clean);
    }
    let keep: Vec<bool> = tris.iter().map(|t| *t != DEAD).collect();
    let tags = tags.into_iter().zip(&keep).filter(|(_, k)| **k).map(|(t, _)| t).collect();
    let fresh = fresh.into_iter().zip(&keep).filter(|(_, k)| **k).map(|(f, _)| f).collect();
    tris.retain(|t| *t != DEAD);
    (tris, tags, fresh, clean)
}

/// A face removed by a repair.
const DEAD: [u32; 3] = [u32::MAX; 3];

/// Vertex → faces for [`repair_caps`]: the faces of its tables bucketed by corner in a counting pass
/// (in face order), and the faces a repair gave a new corner appended per vertex. Entries go stale when
/// a repair changes a face (it may no longer have that corner, or be [`DEAD`]) and are filtered on
/// use; a face can be listed twice at a vertex it lost and regained.
struct Fans {
    /// `faces[start[v]..start[v + 1]]` had `v` as a corner when the tables were built.
    start: Vec<u32>,
    faces: Vec<u32>,
    /// Faces that got `v` as a corner since (a few per repair).
    extra: FxMap<u32, SmallVec<[usize; 4]>>,
}

impl Fans {
    /// The fans of `faces` (indices into `tris`) at the `nv` vertices.
    fn new(nv: usize, tris: &[[u32; 3]], faces: &[u32]) -> Fans {
        let mut start = vec![0u32; nv + 1];
        for &f in faces {
            for v in tris[f as usize] {
                start[v as usize + 1] += 1;
            }
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        let mut next = start.clone();
        let mut out = vec![0u32; 3 * faces.len()];
        for &f in faces {
            for v in tris[f as usize] {
                out[next[v as usize] as usize] = f;
                next[v as usize] += 1;
            }
        }
        Fans { start, faces: out, extra: FxMap::default() }
    }

    /// Every entry at `v`, stale ones included, in the order they were added.
    fn of(&self, v: u32) -> impl Iterator<Item = usize> + '_ {
        let built = match (self.start.get(v as usize), self.start.get(v as usize + 1)) {
            (Some(&a), Some(&b)) => &self.faces[a as usize..b as usize],
            _ => &[],
        };
        let extra = self.extra.get(&v).map_or(&[][..], |e| &e[..]);
        built.iter().map(|&f| f as usize).chain(extra.iter().copied())
    }

    /// Entries at `v` (an upper bound on its fan's size).
    fn len(&self, v: u32) -> usize {
        let built = self.start.get(v as usize + 1).zip(self.start.get(v as usize)).map_or(0, |(b, a)| (b - a) as usize);
        built + self.extra.get(&v).map_or(0, |e| e.len())
    }

    /// Face `f` got `v` as a corner.
    fn add(&mut self, v: u32, f: usize) {
        self.extra.entry(v).or_default().push(f);
    }

    /// The faces that have edge `u`–`w` now, each once, in the order of (`stamp`, index): the fan of
    /// the end with fewer entries holds them all (a face has both ends as corners), and a short one is
    /// scanned (a cap fan's centre has thousands).
    fn on_edge(&self, tris: &[[u32; 3]], stamp: &[u32], u: u32, w: u32) -> SmallVec<[usize; 4]> {
        let x = if self.len(u) <= self.len(w) { u } else { w };
        // Pushed one by one: collecting a filter goes through `extend`'s slow path for each item.
        let mut on: SmallVec<[usize; 4]> = SmallVec::new();
        for g in self.of(x) {
            if tris[g] != DEAD && tris[g].contains(&u) && tris[g].contains(&w) {
                on.push(g);
            }
        }
        on.sort_unstable_by_key(|&g| (stamp[g], g));
        on.dedup();
        on
    }
}

/// One round of [`remove_caps`] over the faces `caps`: the faces it changed (empty: nothing changed).
/// With `corners`, the edge and fan tables hold only the faces with a corner marked there, which is
/// every face on an edge or at a vertex the repair of a cap looks up as long as every corner of the
/// cap is marked; `None` (nothing decided, the caller starts the round again with all faces) when a
/// cap has a corner that is not.
#[allow(clippy::too_many_arguments)]
fn repair_caps(
    pos: &[DVec3],
    tris: &mut [[u32; 3]],
    tags: &mut [SourceTag],
    fresh: &mut [bool],
    caps: &[usize],
    corners: Option<&[bool]>,
    is_cap: &impl Fn(&[u32; 3], bool) -> bool,
    micro2: f64,
    both_exact: &(dyn Fn(u32, u32) -> bool + Sync),
) -> Option<Vec<usize>> {
    let p = |i: u32| pos[i as usize];
    let marked = |v: u32| corners.is_none_or(|c| c[v as usize]);
    let in_tables = |t: &[u32; 3]| *t != DEAD && t.iter().any(|&v| marked(v));
    let faces: Vec<u32> = (0..tris.len() as u32).into_par_iter().filter(|&f| in_tables(&tris[f as usize])).collect();
    let mut fans = Fans::new(pos.len(), tris, &faces);
    drop(faces);
    // When each face last got its current corners (0: never in this round). The faces on an edge are
    // taken in the order of (stamp, index): the order in which they came onto the edge, as a list per
    // edge kept up to date through the repairs would hold them; `other` takes the first.
    let mut stamp: Vec<u32> = vec![0; tris.len()];
    let mut clock = 0u32;
    let mut tick = |stamp: &mut Vec<u32>, f: usize| {
        clock += 1;
        stamp[f] = clock;
    };
    let mut touched: Vec<usize> = Vec::new();
    for &f in caps {
        let t = tris[f];
        if !is_cap(&t, fresh[f]) {
            continue;
        }
        if !t.iter().all(|&v| marked(v)) {
            return None;
        }
        let len = |k: usize| (p(t[(k + 1) % 3]) - p(t[k])).length_squared();
        let k = (0..3).max_by(|&i, &j| len(i).total_cmp(&len(j))).unwrap_or(0);
        let (a, c, b) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
        let s = (0..3).min_by(|&i, &j| len(i).total_cmp(&len(j))).unwrap_or(0);
        // Two exact points are apart in the exact answer however close: no needle to collapse while
        // the face has an area (asked only where the edge could be one). A face of zero area that
        // cannot be flipped away has no place in any result, though: there the edge is collapsed
        // after all, the points being within rounding of each other (seed 6 case 577, intersection:
        // two exact points 3e-17 apart on a line with a third, the flip's new edge there already).
        let tiny = len(s) <= micro2 || len(s) <= len(k) * 1e-20;
        let exact_edge = tiny && both_exact(t[s], t[(s + 1) % 3]);
        let micro = len(s) <= micro2 && !exact_edge;
        let flat = || fresh[f] && crate::geom::collinear3d(p(a), p(c), p(b));
        let other = |u: u32, w: u32, not: usize| -> Option<usize> {
            fans.on_edge(tris, &stamp, u, w).into_iter().find(|&g| g != not)
        };
        if let Some(g) = other(a, c, f).filter(|_| !micro) {
            let tg = tris[g];
            if let Some(d) = tg.iter().copied().find(|&v| v != a && v != c) {
                let b_d_exists = !fans.on_edge(tris, &stamp, b, d).is_empty();
                if d != b && !b_d_exists {
                    tris[f] = [c, b, d];
                    tris[g] = [b, a, d];
                    fresh[f] = true;
                    fresh[g] = true;
                    fans.add(d, f);
                    fans.add(b, g);
                    tags[f] = tags[g];
                    tick(&mut stamp, f);
                    tick(&mut stamp, g);
                    touched.extend([f, g]);
                    continue;
                }
            }
        }
        // Needle: the shortest edge, if it is within rounding; the lower id (input vertices first) stays.
        if !tiny || exact_edge && !flat() {
            continue;
        }
        let (u, w) = (t[s].max(t[(s + 1) % 3]), t[s].min(t[(s + 1) % 3]));
        let on_uw = fans.on_edge(tris, &stamp, u, w);
        // Usually two faces; more where two names rounded onto one point on different edges of
        // one fan (a sub-ulp wedge folded shut): collapsing removes the whole folded fan.
        if on_uw.len() < 2 {
            continue;
        }
        let mut opposite: Vec<u32> =
            on_uw.iter().filter_map(|&x| tris[x].iter().copied().find(|&v| v != u && v != w)).collect();
        opposite.sort_unstable();
        opposite.dedup();
        // The neighbours of `x`, sorted (inline for the usual valence: no allocation).
        let ring = |x: u32| -> SmallVec<[u32; 16]> {
            let mut r: SmallVec<[u32; 16]> = SmallVec::new();
            for g in fans.of(x) {
                let t = tris[g];
                if t != DEAD && t.contains(&x) {
                    for v in t {
                        if v != x {
                            r.push(v);
                        }
                    }
                }
            }
            r.sort_unstable();
            r.dedup();
            r
        };
        let (ru, rw) = (ring(u), ring(w));
        let common: Vec<u32> = ru.iter().copied().filter(|v| rw.binary_search(v).is_ok()).collect();
        if common != opposite {
            continue;
        }
        // Every live entry, duplicates included: a face listed twice is rewritten twice, the second
        // time to itself, and comes onto its edges again (as the per-edge lists this replaces had it).
        let around: Vec<usize> = fans.of(u).filter(|&g| tris[g] != DEAD && tris[g].contains(&u)).collect();
        for g in around {
            if on_uw.contains(&g) {
                tris[g] = DEAD;
                touched.push(g);
                continue;
            }
            tris[g] = tris[g].map(|v| if v == u { w } else { v });
            touched.push(g);
            fresh[g] = true;
            tick(&mut stamp, g);
            fans.add(w, g);
        }
    }
    Some(touched)
}

/// A face's side of an edge: `(lo, hi, face, corner of lo, runs lo → hi)`, `lo < hi` the edge's ends.
pub(super) type HalfEdge = (u32, u32, u32, u8, bool);

/// The [`HalfEdge`]s of `faces`, sorted (each edge's in a run, by face).
pub(super) fn half_edges(faces: &[[u32; 3]]) -> Vec<HalfEdge> {
    let mut half: Vec<HalfEdge> = Vec::with_capacity(faces.len() * 3);
    for (f, t) in faces.iter().enumerate() {
        for k in 0..3 {
            let (u, w) = (t[k], t[(k + 1) % 3]);
            let (lo, hi) = (u.min(w), u.max(w));
            let corner_lo = if u == lo { k } else { (k + 1) % 3 };
            half.push((lo, hi, f as u32, corner_lo as u8, u == lo));
        }
    }
    crate::mesh::vertex_sort::sort_by_first_vertex(&mut half, |h| h.0);
    half
}

/// Faces around one edge, each with whether it runs from the lower vertex id to the higher.
pub(super) type Fan = Vec<(u32, bool)>;

/// The faces of one edge in order of angle around it (with whether each runs from the lower vertex id
/// to the higher), such that directions alternate: each face whose solid side is ahead (in increasing
/// angle) and the next one bound a solid wedge.
///
/// The order is exact on the rounded result vertices, the ones the result check reads: `orient3d` of
/// the edge and two faces' third vertices tells which comes first within a half-turn, and the half-turn
/// a face lies in is read against the first face (its side of that face's plane, and for a face in that
/// plane, its side of the edge against an auxiliary point off it). Float angles misorder faces whose
/// third vertices lie within rounding of one plane through the edge (seed 1 case 335: slivers along a
/// ring where the two bodies touch). Faces exactly in one direction around the edge (they overlap
/// there) are equally far round; among them the order that makes the faces alternate is taken.
pub(super) fn around_edge(pos: &[DVec3], faces: &[[u32; 3]], g: &[HalfEdge]) -> Result<Fan, BooleanError> {
    use crate::geom::{orient3d, Sign};
    use std::cmp::Ordering;
    let (lo, hi) = (g[0].0, g[0].1);
    let (pu, pv) = (pos[lo as usize], pos[hi as usize]);
    let fail = || BooleanError::Internal(format!("faces around result edge {lo}–{hi} do not alternate"));
    let third = |f: u32| {
        let t = faces[f as usize];
        pos[t.iter().copied().find(|&v| v != lo && v != hi).unwrap_or(lo) as usize]
    };
    let xr = third(g[0].2);
    // A point off the plane of the edge and the first face: in that plane, a third vertex lies on the
    // first face's side of the edge (angle 0) or on the other (angle π) as it is on q's side of the
    // plane through the edge and q, or not. Some offset from pu along the normal or an axis is off it.
    let reach = (pv - pu).abs().max_element() + pu.abs().max_element().max(1.0);
    let q = [(pv - pu).cross(xr - pu), DVec3::X * reach, DVec3::Y * reach, DVec3::Z * reach]
        .into_iter()
        .map(|d| pu + d)
        .find(|&q| orient3d(pu, pv, xr, q) != Sign::Zero)
        .ok_or_else(fail)?;
    let side_q = orient3d(pu, pv, q, xr);
    // Half-turn of a third vertex: 0 for angles in [0, π) from the first face, 1 for [π, 2π).
    let half = |x: DVec3| match orient3d(pu, pv, xr, x) {
        Sign::Positive => Ok(0u8),
        Sign::Negative => Ok(1),
        // On the line of the edge: a zero-area face, which has no angle.
        Sign::Zero => match orient3d(pu, pv, q, x) {
            Sign::Zero => Err(fail()),
            s => Ok(u8::from(s != side_q)),
        },
    };
    let mut around: Vec<(u8, DVec3, u32, bool)> =
        g.iter().map(|h| Ok((half(third(h.2))?, third(h.2), h.2, h.4))).collect::<Result<_, BooleanError>>()?;
    // Within a half-turn the angles differ by less than π, so the sign of orient3d is their order.
    let cmp = |x: &(u8, DVec3, u32, bool), y: &(u8, DVec3, u32, bool)| {
        x.0.cmp(&y.0).then_with(|| match orient3d(pu, pv, x.1, y.1) {
            Sign::Positive => Ordering::Less,
            Sign::Negative => Ordering::Greater,
            Sign::Zero => Ordering::Equal,
        })
    };
    around.sort_by(|x, y| cmp(x, y).then(x.2.cmp(&y.2)));
    // Runs of faces in one direction (exact ties), each to be ordered so the whole cycle alternates:
    // inside a run, alternate starting against the face before it.
    let runs: Vec<&[(u8, DVec3, u32, bool)]> = around.chunk_by(|x, y| cmp(x, y) == Ordering::Equal).collect();
    let n = around.len();
    let arrange = |before: bool| -> Fan {
        let mut out: Fan = Vec::with_capacity(n);
        let mut prev = before;
        for run in &runs {
            let (mut fw, mut bw): (Vec<u32>, Vec<u32>) = (Vec::new(), Vec::new());
            for x in run.iter() {
                if x.3 {
                    fw.push(x.2)
                } else {
                    bw.push(x.2)
                }
            }
            let (mut i, mut j) = (0, 0);
            while i < fw.len() || j < bw.len() {
                let take_fw = if prev { j >= bw.len() } else { i < fw.len() };
                if take_fw {
                    out.push((fw[i], true));
                    i += 1;
                } else {
                    out.push((bw[j], false));
                    j += 1;
                }
                prev = take_fw;
            }
        }
        out
    };
    let alternates = |order: &[(u32, bool)]| (0..n).all(|i| order[i].1 != order[(i + 1) % n].1);
    // The face before the first run is the last one: try both; without ties both give the same order.
    [false, true].into_iter().map(arrange).find(|o| alternates(o)).ok_or_else(fail)
}

/// The guarantees of the kernel, checked on every result: a failure is a kernel bug, reported as such.
fn check_result(m: &Mesh) -> Result<(), BooleanError> {
    let v = m.validity();
    let problem = if !v.closed() {
        format!("{} boundary edges, first at vertex {:?}", v.boundary_edges, v.first_boundary_vertex)
    } else if !v.manifold() {
        format!("{} non-manifold edges, {} pinched vertices", v.nonmanifold_edges, v.nonmanifold_vertices)
    } else if !v.oriented() {
        format!("{} misoriented edges", v.misoriented_edges)
    } else if v.degenerate_triangles > 0 {
        format!("{} zero-area triangles, first {:?}", v.degenerate_triangles, v.first_degenerate_triangle)
    } else {
        return Ok(());
    };
    Err(BooleanError::Internal(format!("the result is not a solid: {problem}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clean_result_compacts_as_the_general_pass_numbers_it() {
        let m = crate::mesh::test_shapes::cube(1.0);
        // The cube's vertices spread over a larger table, in another order, with unused slots.
        let mut pos = vec![DVec3::splat(9.0); 3 * m.positions.len()];
        let moved = |v: u32| 3 * (m.positions.len() as u32 - 1 - v) + 1;
        for (v, p) in m.positions.iter().enumerate() {
            pos[moved(v as u32) as usize] = *p;
        }
        let faces: Vec<[u32; 3]> = m.triangles.iter().map(|t| t.map(moved)).collect();
        let fresh = vec![true; faces.len()];
        let solid = |pos: &[DVec3], faces: &[[u32; 3]], fresh: &[bool]| {
            let (positions, triangles) = compact(pos, faces);
            let tags = vec![SourceTag::default(); triangles.len()];
            let m = Mesh { positions, triangles, tags, normals: None, materials: BTreeMap::new() };
            is_compact_solid(&m, fresh, false).then_some((m.positions, m.triangles))
        };
        let fast = solid(&pos, &faces, &fresh).expect("a cube is clean");
        assert_eq!(fast, split_nonmanifold(&pos, &faces).expect("general pass"));
        // A missing face, a flipped face and a zero-area fresh face each send it to the general pass.
        assert!(solid(&pos, &faces[1..], &fresh[1..]).is_none());
        let mut flipped = faces.clone();
        flipped[0] = [faces[0][0], faces[0][2], faces[0][1]];
        assert!(solid(&pos, &flipped, &fresh).is_none());
        let mut flat = pos.clone();
        let [a, b, c] = faces[0];
        flat[c as usize] = (flat[a as usize] + flat[b as usize]) * 0.5;
        assert!(solid(&flat, &faces, &fresh).is_none());
        // Not fresh: an input triangle, whose area the operand check has seen.
        let mut old = fresh.clone();
        old[0] = false;
        assert!(solid(&flat, &faces, &old).is_some());
    }

    #[test]
    fn caps_are_flipped_away_with_tables_of_their_corners_as_with_all_faces() {
        // A tetrahedron a c d e whose face (a c d) is split at b, the midpoint of a c, with the cap
        // (a b c) between edge a c and the split faces: closed, oriented, one zero-area face.
        let pos = [DVec3::ZERO, DVec3::new(2.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0), DVec3::new(1.0, 2.0, 0.0)];
        let mut pos = pos.to_vec();
        pos.push(DVec3::new(1.0, 1.0, 2.0));
        let (a, c, b, d, e) = (0, 1, 2, 3, 4);
        let tris = vec![[a, d, b], [b, d, c], [a, b, c], [c, e, a], [a, e, d], [c, d, e]];
        let mut m = Mesh::from_triangles(pos.clone(), tris.clone(), SourceTag::default());
        assert!(!m.validity().is_solid());
        let fresh = vec![true; tris.len()];
        let tags = vec![SourceTag::default(); tris.len()];
        let (out, _, _, no_caps) = remove_caps(&pos, tris.clone(), tags.clone(), fresh.clone(), &|_, _| false);
        assert!(no_caps);
        assert_eq!(out.len(), tris.len());
        m.triangles = out.clone();
        assert!(m.validity().is_solid(), "{:?}", m.validity());
        // One round by hand, with the corners' tables and with all faces': the same faces.
        let micro2 = 0.0;
        let is_cap = |t: &[u32; 3], _: bool| {
            *t != DEAD && crate::geom::collinear3d(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize])
        };
        let corners = [true, true, true, false, false];
        let run = |corners: Option<&[bool]>| {
            let (mut t, mut g, mut f) = (tris.clone(), tags.clone(), fresh.clone());
            let changed = repair_caps(&pos, &mut t, &mut g, &mut f, &[2], corners, &is_cap, micro2, &|_, _| false)
                .expect("marked");
            (t, changed)
        };
        assert_eq!(run(Some(&corners)), run(None));
        assert_eq!(run(None).0, out);
        // A cap with a corner outside the tables is refused, not repaired from partial tables.
        let (mut t, mut g, mut f) = (tris.clone(), tags.clone(), fresh.clone());
        assert_eq!(
            repair_caps(
                &pos,
                &mut t,
                &mut g,
                &mut f,
                &[2],
                Some(&[true, true, false, false, false]),
                &is_cap,
                micro2,
                &|_, _| false
            ),
            None
        );
    }

    #[test]
    fn keep_rules_follow_regularised_sets() {
        assert_eq!(keep(Op::Union, 0, Label::CoplanarSame), Some(false));
        assert_eq!(keep(Op::Union, 1, Label::CoplanarSame), None);
        assert_eq!(keep(Op::Union, 0, Label::CoplanarOpposite), None);
        assert_eq!(keep(Op::Difference, 1, Label::Inside), Some(true));
        assert_eq!(keep(Op::Difference, 0, Label::CoplanarOpposite), Some(false));
        assert_eq!(keep(Op::Intersection, 1, Label::Outside), None);
    }

    /// The triangles of `meshes` over one vertex table (vertices at equal positions shared), each
    /// turned inside out when `inverted`.
    fn joined(meshes: &[Mesh], inverted: bool) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut pos: Vec<DVec3> = Vec::new();
        let mut faces = Vec::new();
        for m in meshes {
            for t in &m.triangles {
                let v = t.map(|i| {
                    let p = m.positions[i as usize];
                    pos.iter().position(|&q| q == p).unwrap_or_else(|| {
                        pos.push(p);
                        pos.len() - 1
                    }) as u32
                });
                faces.push(if inverted { [v[0], v[2], v[1]] } else { v });
            }
        }
        (pos, faces)
    }

    #[test]
    fn a_surface_touching_itself_along_an_edge_splits_there_either_way_round() {
        use crate::mesh::test_shapes::cube_at;
        let cubes = [cube_at(DVec3::ZERO, 1.0), cube_at(DVec3::new(1.0, 1.0, 0.0), 1.0)];
        // Two cubes sharing an edge: pairing the solid wedges parts the cubes there. Inverted (a
        // cavity of that shape in a larger solid): the solid around the edge is one piece, so the
        // solid wedges' pairs would still share both ends of the edge, and the empty wedges part.
        for inverted in [false, true] {
            let (pos, faces) = joined(&cubes, inverted);
            let (positions, triangles) = split_nonmanifold(&pos, &faces).expect("faces pair");
            let tags = vec![SourceTag(0); triangles.len()];
            let m = Mesh { positions, triangles, tags, normals: None, materials: BTreeMap::new() };
            let v = m.validity();
            assert!(v.closed() && v.manifold() && v.oriented(), "inverted {inverted}: {v:?}");
            assert_eq!(m.positions.len(), pos.len() + 2, "inverted {inverted}: the edge's ends split");
        }
    }

    #[test]
    fn faces_around_an_edge_come_in_exact_order_ties_arranged_to_alternate() {
        // Edge 0–1 along +z; third vertices at angles 0, 90°, and (each twice: a face and its opposite
        // copy) 180°, exactly in the plane of the first face, and about 270°.
        let pos = [DVec3::ZERO, DVec3::Z, DVec3::X, DVec3::Y, DVec3::NEG_X, DVec3::new(0.001, -1.0, 0.5)];
        let faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 0, 5], [0, 1, 5], [1, 0, 4]];
        let g: Vec<(u32, u32, u32, u8, bool)> =
            faces.iter().enumerate().map(|(f, t)| (0, 1, f as u32, 0, t[0] == 0)).collect();
        let order = around_edge(&pos, &faces, &g).expect("alternates");
        let ids: Vec<u32> = order.iter().map(|x| x.0).collect();
        assert!(order.iter().zip(order.iter().cycle().skip(1)).all(|(x, y)| x.1 != y.1), "{order:?}");
        // Faces 2 and 5 (180°), 3 and 4 (270°) are ties; the rest is in angle order.
        let at = |f: u32| ids.iter().position(|&x| x == f).unwrap();
        assert!(at(0) < at(1) && at(1) < at(2).min(at(5)) && at(2).max(at(5)) < at(3).min(at(4)), "{ids:?}");
    }

    #[test]
    fn a_fresh_face_and_its_opposite_copy_cancel() {
        let m = crate::mesh::test_shapes::cube(1.0);
        let mut faces = m.triangles.clone();
        let t = faces[0];
        // An opposite copy (cancels with face 0) and a copy in the same orientation (does not).
        faces.push([t[0], t[2], t[1]]);
        faces.push(t);
        let n = faces.len();
        let tags: Vec<SourceTag> = (0..n as u32).map(SourceTag).collect();
        let cancel =
            |faces: &Vec<[u32; 3]>, tags: &Vec<SourceTag>, fresh: Vec<bool>| match opposite_faces(faces, &fresh) {
                Some(gone) => without_faces(&gone, faces.clone(), tags.clone(), fresh),
                None => (faces.clone(), tags.clone(), fresh),
            };
        let (f, tg, fr) = cancel(&faces, &tags, vec![true; n]);
        assert_eq!(f, [&faces[1..n - 2], &[t]].concat());
        assert_eq!(tg, [&tags[1..n - 2], &[SourceTag(n as u32 - 1)]].concat());
        assert_eq!(fr.len(), n - 2);
        // An input triangle passed through (not fresh) cancels with a fresh opposite copy (the
        // corners of a cut piece rounded onto its own), in the same pairs.
        let mut fresh = vec![true; n];
        fresh[0] = false;
        fresh[n - 1] = false;
        let (f, _, fr) = cancel(&faces, &tags, fresh);
        assert_eq!(f, [&faces[1..n - 2], &[t]].concat());
        assert_eq!(fr, [&vec![true; n - 3][..], &[false]].concat());
        // Two input triangles never: one face twice in the operands is no copy the kernel made.
        let mut fresh = vec![true; n - 1];
        fresh[0] = false;
        fresh[n - 2] = false;
        assert_eq!(opposite_faces(&faces[..n - 1], &fresh), None);
    }
}
