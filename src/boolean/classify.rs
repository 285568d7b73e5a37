//! Stage 5 — classify each sub-triangle as inside / outside the other solid, or on it (coplanar).
//!
//! Patches are sub-triangles connected across edges that are not cuts (a cut edge lies on the other
//! surface, so the side can change there; elsewhere it cannot). Each patch needs one test:
//! * coplanar patches take the label of their overlay (same or opposite normals, stage 3): an overlay is
//!   bounded by cuts, so one sub-triangle inside an overlay labels its whole patch;
//! * otherwise the test point is an **input vertex** of the patch that is not on the other surface, and
//!   the exact ray-parity test of [`Solid`] decides; only when a patch has no such vertex (all its
//!   vertices are intersection points) are the centroids of its largest sub-triangles used. A centroid
//!   exactly on the other surface means a sliver of overlays that rounding split off (narrower than an
//!   ulp); it takes their relation when all its corners are points of overlays of one relation.

use crate::mesh::disjoint_sets::{disjoint_sets, find, union};
use glam::DVec3;
use rayon::prelude::*;

use super::assemble::keep;
use super::error::BooleanError;
use super::retriangulate::{Sub, Subdivision};
use super::solid::{Side, Solid};
use super::Op;
use crate::mesh::Mesh;

/// The place of a sub-triangle relative to the other operand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Label {
    /// Inside the other solid.
    Inside,
    /// Outside the other solid.
    Outside,
    /// On the other surface, normals agreeing.
    CoplanarSame,
    /// On the other surface, normals opposite.
    CoplanarOpposite,
}

/// One label per sub-triangle of both sides (A against `solids[1]`, B against `solids[0]`): twin
/// regions reconciled ([`reconcile_twin_regions`]), then patches no exact test decided settled where
/// the result does not close around them ([`settle_soft`]).
pub(crate) fn label_both(sub: &Subdivision, solids: &[Solid; 2], op: Op) -> Result<[Vec<Label>; 2], BooleanError> {
    if let Some(e) = too_large(sub.subs.each_ref().map(Vec::len), MAX_SUBS) {
        return Err(e);
    }
    let (a, b) = rayon::join(|| label(sub, 0, solids), || label(sub, 1, solids));
    let mut labels = [a.labels, b.labels];
    let soft: Vec<SoftPatch> = [a.soft, b.soft]
        .into_iter()
        .enumerate()
        .flat_map(|(s, u)| u.into_iter().map(move |(g, e)| (s, g, e)))
        .collect();
    let twins_soft: Vec<SoftPatch> = [a.twins_soft, b.twins_soft]
        .into_iter()
        .enumerate()
        .flat_map(|(s, u)| u.into_iter().map(move |g| (s, g, None)))
        .collect();
    let (tables, across) = ([&a.edges, &b.edges], [&a.across[..], &b.across[..]]);
    // Which soft patches are open is found beside the reconciling of twin regions, on the labels from
    // before it: they are those after it unless it changed one (rare: then it is found again), and the
    // reconciling has serial stretches.
    let before = labels.clone();
    let ((), open) = rayon::join(
        || reconcile_twin_regions(sub, [&a.twins, &b.twins], &mut labels),
        || open_soft(sub, tables, across, &before, &soft),
    );
    let open = (labels == before).then_some(open);
    drop(before);
    settle_soft(sub, tables, across, &mut labels, [soft, twins_soft], open, op)?;
    Ok(labels)
}

/// The error for sides of `lens` sub-triangles when one has more than `limit` (the edge tables pack a
/// sub-triangle's index with [`HALF_FLAGS`] bits of flags into a u32: [`MAX_SUBS`]).
fn too_large(lens: [usize; 2], limit: usize) -> Option<BooleanError> {
    let most = lens[0].max(lens[1]);
    (most > limit).then_some(BooleanError::TooLarge { sub_triangles: most, limit })
}

/// The labels of one side, and the patches later steps look at again.
struct SideLabels {
    /// One per sub-triangle.
    labels: Vec<Label>,
    /// Patches that may be twin regions (see [`twin_region_candidate`]), as sub-triangle lists.
    twins: Vec<Vec<u32>>,
    /// Patches of twins alone, labelled by their relation ([`patch_label`]): soft, but settled only
    /// where the other soft patches alone do not close ([`settle_soft`]).
    twins_soft: Vec<Vec<u32>>,
    /// Patches labelled by a test point inside a sub-triangle, not by an exact test, and those no test
    /// point decided (label a placeholder, with the error to report should their neighbours not
    /// decide them either).
    soft: Vec<(Vec<u32>, Option<BooleanError>)>,
    /// The side's edges, for [`settle_soft`].
    edges: EdgeTable,
    /// The neighbours across joining edges ([`patches`]), for [`settle_soft`].
    across: Vec<u32>,
}

/// One label per sub-triangle of side `side`, tested against the other operand (`solids[1 - side]`).
fn label(sub: &Subdivision, side: usize, solids: &[Solid; 2]) -> SideLabels {
    let (own, other) = (solids[side].mesh(), &solids[1 - side]);
    let subs = &sub.subs[side];
    let (edges, across) = EdgeTable::new(subs, sub.positions.len());
    let patch_of = patches(&across);
    // Sub-triangles grouped by patch by counting (a patch's id is its smallest sub-triangle, so groups
    // come in order of their first sub-triangle, each listing its sub-triangles in order).
    let (start, order) = counting_sort(&patch_of);
    drop(patch_of);
    let groups: Vec<&[u32]> =
        start.windows(2).filter(|w| w[1] > w[0]).map(|w| &order[w[0] as usize..w[1] as usize]).collect();
    let labels: Vec<Result<(Label, bool), BooleanError>> =
        groups.par_iter().map(|g| patch_label(sub, subs, g, own, other, side)).collect();
    let mut out = vec![Label::Outside; subs.len()];
    let (mut soft, mut twins_soft) = (Vec::new(), Vec::new());
    for (g, l) in groups.iter().zip(labels) {
        let l = match l {
            Ok((l, true)) => l,
            Ok((l, false)) if all_twins(subs, g) => {
                twins_soft.push(g.to_vec());
                l
            }
            Ok((l, false)) => {
                soft.push((g.to_vec(), None));
                l
            }
            Err(e) => {
                soft.push((g.to_vec(), Some(e)));
                Label::Outside
            }
        };
        for &i in g.iter() {
            // A twin is on both surfaces whatever the rest of its patch is (see `patch_label`).
            out[i as usize] = twin_label(subs[i as usize].twin).unwrap_or(l);
        }
    }
    let twins = groups.iter().filter(|g| twin_region_candidate(sub, subs, g)).map(|g| g.to_vec()).collect();
    SideLabels { labels: out, twins, soft, twins_soft, edges, across }
}

/// A soft patch ([`settle_soft`]): its side, its sub-triangles, and the error to report should
/// nothing settle it (a patch no test decided).
type SoftPatch = (usize, Vec<u32>, Option<BooleanError>);

/// At most this many soft patches are settled together (4^n label choices, searched depth-first
/// within [`SETTLE_STEPS`]).
const SETTLE_MAX: usize = 12;

/// Soft patches — labelled by a test point inside a sub-triangle, by none at all, or patches of twins
/// labelled by their relation — are slivers when their label is wrong: every corner within rounding
/// of both surfaces, the test point misled by the rounding of the corners, or exactly on the other
/// surface (seed 0xC0FFEE case 147: a wall of one body passing, up to rounding, through the rim of the
/// other's cap; triangles spanning two ulps between twins; a tube under a rotation, whose bore's
/// cap lies an ulp off the outer cap and whose wall's crossings with it round onto its rim).
/// An exact labelling closes the result for every operation: each edge has as many kept faces
/// running one way as the other. Where an edge of a soft patch does not close, the soft patches on
/// such edges (at most [`SETTLE_MAX`]) take the labels that close all their edges for all three
/// operations, changing as few of them as possible (first in the order inside, outside,
/// coplanar-same, -opposite), and under which `op` keeps no twin and its twin as one face twice
/// ([`twice`]; the only rule that depends on the operation: opposite twins labelled outside and
/// inside are one face in a union and in an intersection, but twice in a difference). Exact labels
/// never change. Patches of twins alone are settled with the others only where those alone do not
/// close (`soft[1]`, after `soft[0]`). A patch no test decided keeps its error when
/// nothing closes. Each soft group is a whole patch of its side; `across` gives the sides' neighbours
/// across joining edges ([`patches`]). `open`: the open soft patches ([`open_soft`]) when they are
/// known already for these labels.
fn settle_soft(
    sub: &Subdivision,
    tables: [&EdgeTable; 2],
    across: [&[u32]; 2],
    labels: &mut [Vec<Label>; 2],
    [soft, twins]: [Vec<SoftPatch>; 2],
    open: Option<Vec<usize>>,
    op: Op,
) -> Result<(), BooleanError> {
    let open = open.unwrap_or_else(|| open_soft(sub, tables, across, labels, &soft));
    let Some(mut left) = settle_open(sub, tables, labels, &soft, open, op) else {
        return Ok(());
    };
    // Then with the patches of twins too, on the labels as far as they are settled: only where
    // those alone do not close (a rotated tube's cap), so that twins keep their relation wherever
    // it closes, and their patches do not join clusters that close without them into ones too large.
    if !twins.is_empty() {
        let all: Vec<_> = soft.into_iter().chain(twins).collect();
        let open = open_soft(sub, tables, across, labels, &all);
        left = settle_open(sub, tables, labels, &all, open, op).unwrap_or(None);
    }
    left.map_or(Ok(()), Err)
}

/// What one face adds to an edge's count for each operation (union, intersection, difference), by the
/// face's side and label (`Label as usize`), when it runs the edge from its lower vertex (the opposite
/// when it runs it the other way): +1 kept as it is, −1 kept flipped, 0 dropped ([`keep`]). Made once
/// per settling, so [`closes`] adds three numbers per face instead of deciding three `keep`s.
type Nets = [[[i32; 3]; 4]; 2];

/// The [`Nets`] table.
fn nets() -> Nets {
    use Label::*;
    let mut t = [[[0; 3]; 4]; 2];
    for (s, side) in t.iter_mut().enumerate() {
        for l in [Inside, Outside, CoplanarSame, CoplanarOpposite] {
            for (n, op) in side[l as usize].iter_mut().zip([Op::Union, Op::Intersection, Op::Difference]) {
                *n = keep(op, s, l).map_or(0, |flip| if flip { -1 } else { 1 });
            }
        }
    }
    t
}

/// Whether edge `e` (lower vertex first) closes under `labels` for every operation: as many kept faces
/// run it one way as the other ([`settle_soft`]; `nets`: [`nets`]).
fn closes(sub: &Subdivision, tables: [&EdgeTable; 2], labels: &[Vec<Label>; 2], nets: &Nets, e: (u32, u32)) -> bool {
    let mut net = [0i32; 3];
    // The faces on the edge, looked up in both sides' tables (plain loops: this runs for most edges of
    // the soft patches, tens of thousands of times). A half-edge carries its place `k` in its face, so
    // only the face's direction along it is read from the face.
    for (s, (table, labels)) in tables.iter().zip(labels).enumerate() {
        for x in table.faces(e.0, e.1) {
            let i = (x >> HALF_FLAGS) as usize;
            let k = ((x >> 2) & 3) as usize;
            let forward = sub.subs[s][i].v[k] == e.0;
            let c = &nets[s][labels[i] as usize];
            for (n, &c) in net.iter_mut().zip(c) {
                *n += if forward { c } else { -c };
            }
        }
    }
    net == [0; 3]
}

/// The soft patches (indices into `soft`, in order) with an edge that does not close under `labels`
/// ([`settle_soft`]).
fn open_soft(
    sub: &Subdivision,
    tables: [&EdgeTable; 2],
    across: [&[u32]; 2],
    labels: &[Vec<Label>; 2],
    soft: &[SoftPatch],
) -> Vec<usize> {
    let key = |u: u32, w: u32| (u.min(w), u.max(w));
    let nets = nets();
    // An edge whose only two faces are of one side and one label, running it opposite ways, closes for
    // every operation (the faces are kept or dropped together, flipped alike). That is every edge inside
    // a patch: when edge `k` of sub-triangle `i` joins `i` to `j` ([`patches`]), the edge's only two
    // faces in its side's table are known, `i` runs it from `v[k]` to `v[k + 1]`, and only `j`'s
    // direction and the other side's table are left to look at. The rest (cut edges, mostly) are
    // tested in full by `closes` (which finds such an edge closed too), so without an open patch
    // settling costs a look-up or two per edge.
    let joined = |s: usize, i: usize, j: usize, u: u32, w: u32| {
        let v = sub.subs[s][j].v;
        let j_runs = (0..3).any(|k| v[k] == u && v[(k + 1) % 3] == w);
        let (lo, hi) = key(u, w);
        labels[s][i] == labels[s][j] && !j_runs && tables[1 - s].faces(lo, hi).next().is_none()
    };
    // Soft patches can be large (bands of sub-triangles between two cuts): their edges are looked at
    // in parallel, and only whether one is open counts. An edge joining two sub-triangles of the patch
    // is looked at from the lower one only (whether it is open does not depend on the side it is seen
    // from, and both are in the group).
    let is_open = |(s, group, _): &SoftPatch| {
        let s = *s;
        group.par_iter().with_min_len(1024).any(|&i| {
            let v = sub.subs[s][i as usize].v;
            (0..3).any(|k| {
                let (u, w) = (v[k], v[(k + 1) % 3]);
                let j = across[s][3 * i as usize + k];
                if j == NO_SUB {
                    !closes(sub, tables, labels, &nets, key(u, w))
                } else {
                    // `joined` implies `closes`: it is only the cheaper test.
                    j >= i && !joined(s, i as usize, j as usize, u, w) && !closes(sub, tables, labels, &nets, key(u, w))
                }
            })
        })
    };
    // Most soft patches are a few sub-triangles: the patches themselves are looked at in parallel too.
    (0..soft.len()).into_par_iter().filter(|&p| is_open(&soft[p])).collect()
}

/// [`settle_soft`] once the open soft patches (`open`: indices into `soft`) are known: `None` when
/// every cluster of them closed, else the first error of a patch no test decided in a cluster that
/// did not (those keep their labels). A patch elsewhere closes under its placeholder label, which
/// is then as good as any; a cluster left open without such a patch is left to the result's checks,
/// which refuse an open or crossing result (seed 30 case 597: a sliver no test decided, closed, beside
/// a cluster open for one operation only).
fn settle_open(
    sub: &Subdivision,
    tables: [&EdgeTable; 2],
    labels: &mut [Vec<Label>; 2],
    soft: &[SoftPatch],
    open: Vec<usize>,
    op: Op,
) -> Option<Option<BooleanError>> {
    if open.is_empty() {
        return None;
    }
    let key = |u: u32, w: u32| (u.min(w), u.max(w));
    let nets = nets();
    let closes = |labels: &[Vec<Label>; 2], e: (u32, u32)| closes(sub, tables, labels, &nets, e);
    let edges_of = |v: [u32; 3]| (0..3).map(move |k| key(v[k], v[(k + 1) % 3]));
    let open_edges: Vec<Vec<(u32, u32)>> = open
        .par_iter()
        .map(|&p| {
            let (s, group, _) = &soft[p];
            let mut e: Vec<(u32, u32)> = group.iter().flat_map(|&i| edges_of(sub.subs[*s][i as usize].v)).collect();
            // Led by the lower vertex: a counting pass sorts them (as `sort_unstable` would).
            crate::mesh::vertex_sort::sort_by_first_vertex(&mut e, |x| x.0);
            e.dedup();
            e
        })
        .collect();
    let mut patch_edges: Vec<Vec<(u32, u32)>> = vec![Vec::new(); soft.len()];
    for (&p, e) in open.iter().zip(open_edges) {
        patch_edges[p] = e;
    }
    // Open patches sharing an edge are settled together; clusters apart, independently.
    let mut parent = disjoint_sets(open.len() as u32);
    let mut by_edge: Vec<((u32, u32), u32)> =
        open.iter().enumerate().flat_map(|(j, &p)| patch_edges[p].iter().map(move |&e| (e, j as u32))).collect();
    // Keyed by lower vertex first: a counting pass sorts them (as `sort_unstable` would).
    crate::mesh::vertex_sort::sort_by_first_vertex(&mut by_edge, |x| x.0 .0);
    for g in by_edge.chunk_by(|x, y| x.0 == y.0) {
        for w in g.windows(2) {
            union(&mut parent, w[0].1, w[1].1);
        }
    }
    let mut clusters: Vec<(u32, usize)> = (0..open.len()).map(|j| (find(&mut parent, j as u32), open[j])).collect();
    clusters.sort_unstable();
    let mut left: Option<Option<BooleanError>> = None;
    for cluster in clusters.chunk_by(|x, y| x.0 == y.0) {
        let members: Vec<usize> = cluster.iter().map(|x| x.1).collect();
        let ok = members.len() <= SETTLE_MAX
            && settle_cluster(sub, tables, labels, soft, &patch_edges, &members, &Rules { closes: &closes, op });
        if !ok {
            let error = members.iter().find_map(|&p| soft[p].2.clone());
            left = Some(left.flatten().or(error));
        }
    }
    left
}

/// Settles one cluster of open soft patches (indices `members` into `soft`): the labels, fewest changes
/// first, under which every edge of the cluster closes and no twin pair is one face twice (`rules`);
/// `false`, labels as they were, when none does.
fn settle_cluster(
    sub: &Subdivision,
    tables: [&EdgeTable; 2],
    labels: &mut [Vec<Label>; 2],
    soft: &[SoftPatch],
    patch_edges: &[Vec<(u32, u32)>],
    members: &[usize],
    rules: &Rules<impl Fn(&[Vec<Label>; 2], (u32, u32)) -> bool>,
) -> bool {
    use Label::*;
    // The sub-triangles each patch's label sets (twins inside a larger patch keep their relation; a
    // patch of twins alone changes as a whole) and its label choices, its current label first.
    let own: Vec<(usize, Vec<u32>)> = members
        .iter()
        .map(|&p| {
            let (s, group, _) = &soft[p];
            let whole = all_twins(&sub.subs[*s], group);
            (*s, group.iter().copied().filter(|&i| whole || sub.subs[*s][i as usize].twin == 0).collect())
        })
        .collect();
    let choices: Vec<[Label; 4]> = own
        .iter()
        .map(|(s, o)| {
            let now = o.first().map_or(Outside, |&i| labels[*s][i as usize]);
            let mut c = [now; 4];
            let mut k = 1;
            for l in [Inside, Outside, CoplanarSame, CoplanarOpposite] {
                if l != now && k < 4 {
                    c[k] = l;
                    k += 1;
                }
            }
            c
        })
        .collect();
    let n = members.len();
    // Each edge is tested once every patch on it has its label: right after the lowest of them (the
    // search fixes the highest patch first).
    let mut edges: Vec<((u32, u32), usize)> =
        members.iter().enumerate().flat_map(|(j, &p)| patch_edges[p].iter().map(move |&e| (e, j))).collect();
    edges.sort_unstable();
    let mut due: Vec<Vec<Due>> = vec![Vec::new(); n];
    for g in edges.chunk_by(|x, y| x.0 == y.0) {
        due[g[0].1].push(Due::Closes(g[0].0));
    }
    // A twin whose label may change must not be kept with its twin on the other side as one face
    // twice ([`twice`]): that closes every edge's count but is no surface. Tested once both have
    // their labels.
    let member_of = |s: usize, i: u32| own.iter().position(|(t, o)| *t == s && o.contains(&i));
    for (j, (s, o)) in own.iter().enumerate() {
        for &i in o {
            let x = &sub.subs[*s][i as usize];
            if x.twin == 0 {
                continue;
            }
            if let Some(t) = twin_of(sub, tables, *s, i) {
                let at = member_of(1 - s, t).map_or(j, |k| k.min(j));
                // Each pair once: from A's twin, or from B's when A's is not in the cluster.
                if *s == 0 || member_of(0, t).is_none() {
                    let (a, b) = if *s == 0 { (i, t) } else { (t, i) };
                    due[at].push(Due::Single { a, b, same: x.twin == 1 });
                }
            }
        }
    }
    let set = |labels: &mut [Vec<Label>; 2], j: usize, d: usize| {
        let (s, o) = &own[j];
        for &i in o {
            labels[*s][i as usize] = choices[j][d];
        }
    };
    // Assignments as base-4 numbers (digit j: choice of patch j, 0 its label now), fewest changes
    // first, then the least number: for each count of changes, a depth-first search from the highest
    // digit down, each digit's choices in increasing order, meets them in exactly that order, and
    // stops a branch at the first edge that does not close.
    let mut budget = SETTLE_STEPS;
    for changes in 1..=n {
        if search(labels, &set, &due, rules, n, changes, &mut budget) {
            return true;
        }
        if budget == 0 {
            break;
        }
    }
    for j in 0..n {
        set(labels, j, 0);
    }
    false
}

/// What every assignment [`settle_cluster`] accepts must satisfy: each edge closes (`closes`), and
/// `op` keeps no twin and its twin as one face twice ([`twice`]).
struct Rules<'a, C> {
    closes: &'a C,
    op: Op,
}

/// What must hold of an assignment once the labels it reads are set ([`settle_cluster`]).
#[derive(Clone, Copy)]
enum Due {
    /// The edge closes for every operation ([`closes`]).
    Closes((u32, u32)),
    /// Sub-triangle `a` of A and its twin `b` of B (`same`: in the same orientation) are not one face
    /// kept twice ([`twice`]).
    Single { a: u32, b: u32, same: bool },
}

/// The twin on the other side of sub-triangle `i` of side `s` (`Sub::twin`): the sub-triangle there
/// with the same three corners, found on the table of its first edge.
fn twin_of(sub: &Subdivision, tables: [&EdgeTable; 2], s: usize, i: u32) -> Option<u32> {
    let v = sub.subs[s][i as usize].v;
    let mut key = v;
    key.sort_unstable();
    tables[1 - s].faces(v[0].min(v[1]), v[0].max(v[1])).map(|x| x >> HALF_FLAGS).find(|&t| {
        let mut w = sub.subs[1 - s][t as usize].v;
        w.sort_unstable();
        w == key
    })
}

/// Labels tried at most, over all counts of changes, in one [`settle_cluster`]: its worst case is
/// 4^[`SETTLE_MAX`] assignments, and real clusters close or fail within a few thousand.
const SETTLE_STEPS: usize = 1 << 20;

/// The depth-first step of [`settle_cluster`]: digits `j` and below of an assignment with exactly
/// `changes` non-zero digits among them, the least such that every edge and twin pair due at those
/// digits (`due`) holds (`rules`); the labels are left set to it. `set(labels, j, d)` gives patch `j`
/// its choice `d`; `budget` counts down the labels tried.
fn search<S: Fn(&mut [Vec<Label>; 2], usize, usize), C: Fn(&[Vec<Label>; 2], (u32, u32)) -> bool>(
    labels: &mut [Vec<Label>; 2],
    set: &S,
    due: &[Vec<Due>],
    rules: &Rules<C>,
    j: usize,
    changes: usize,
    budget: &mut usize,
) -> bool {
    let Some(j) = j.checked_sub(1) else {
        return changes == 0;
    };
    // Digits below this one: `j` of them.
    for d in 0..4 {
        let left = changes - usize::from(d != 0);
        if (d != 0 && changes == 0) || left > j {
            continue;
        }
        if *budget == 0 {
            return false;
        }
        *budget -= 1;
        set(labels, j, d);
        let holds = |d: &Due| match *d {
            Due::Closes(e) => (rules.closes)(labels, e),
            Due::Single { a, b, same } => !twice(rules.op, same, labels[0][a as usize], labels[1][b as usize]),
        };
        if due[j].iter().all(holds) && search(labels, set, due, rules, j, left, budget) {
            return true;
        }
    }
    false
}

/// Patches larger than this are never twin regions (those are slivers rounding made: a few triangles).
const TWIN_REGION_MAX: usize = 64;

/// A patch that can be a twin region: small, every sub-triangle made by the kernel, every corner a
/// point on both surfaces.
fn twin_region_candidate(sub: &Subdivision, subs: &[Sub], group: &[u32]) -> bool {
    group.len() <= TWIN_REGION_MAX
        && group.iter().all(|&i| {
            let s = &subs[i as usize];
            s.fresh && s.v.iter().all(|&v| sub.on_both[v as usize])
        })
}

/// The boundary of a patch (sub-triangle indices `group` of `subs`) as directed edges sorted by their
/// undirected key; `None` when it is not a plain oriented surface (an edge twice one way).
fn boundary(subs: &[Sub], group: &[u32]) -> Option<Vec<([u32; 2], bool)>> {
    let mut half: Vec<([u32; 2], bool)> = Vec::with_capacity(group.len() * 3);
    for &i in group {
        let v = subs[i as usize].v;
        for k in 0..3 {
            let (u, w) = (v[k], v[(k + 1) % 3]);
            half.push(([u.min(w), u.max(w)], u < w));
        }
    }
    half.sort_unstable();
    let mut out = Vec::new();
    for g in half.chunk_by(|x, y| x.0 == y.0) {
        match g {
            [one] => out.push(*one),
            [x, y] if x.1 != y.1 => {}
            _ => return None,
        }
    }
    Some(out)
}

/// Where a patch of A and a patch of B have the same boundary (the same cycle of named points, both
/// ways bounded by cuts) and every corner of both is on both surfaces, they are a *twin region*: two
/// triangulations of one polygon, which only rounding can have told apart (seed 0xC0FFEE case 147,
/// seed 1 case 335: a ring edge of one body lying, up to the rounding of its vertices, in the plane of
/// the other's wall; the sliver between the two surfaces is narrower than an ulp, and spade cut the
/// quad on each side along a different diagonal). Each patch was labelled by a test point of its own,
/// and exactly those labels agree: with equal orientations one region lies inside the other solid and
/// the other outside (or both on it), with opposite ones both inside (a lens) or both outside. A
/// test point in a sliver can be misled by the rounding of its corners, so labels that disagree are
/// replaced by the relation the boundary shows — coplanar-same or -opposite, the zero-width region it
/// is up to that rounding. Labels that agree stay (a real lens of crossing ridges has a twin boundary
/// too).
fn reconcile_twin_regions(sub: &Subdivision, twins: [&[Vec<u32>]; 2], labels: &mut [Vec<Label>; 2]) {
    use Label::*;
    if twins[0].is_empty() || twins[1].is_empty() {
        return;
    }
    let keyed = |s: usize| -> Vec<(Vec<[u32; 2]>, Vec<bool>, usize)> {
        let mut v: Vec<_> = twins[s]
            .par_iter()
            .enumerate()
            .filter_map(|(g, group)| {
                let b = boundary(&sub.subs[s], group)?;
                Some((b.iter().map(|x| x.0).collect(), b.iter().map(|x| x.1).collect(), g))
            })
            .collect();
        v.sort();
        v
    };
    let (ka, kb) = rayon::join(|| keyed(0), || keyed(1));
    for (edges, dir_b, gb) in &kb {
        let lo = ka.partition_point(|x| x.0 < *edges);
        for (_, dir_a, ga) in ka[lo..].iter().take_while(|x| x.0 == *edges) {
            let same = dir_a == dir_b;
            if !same && dir_a.iter().zip(dir_b).any(|(x, y)| x == y) {
                continue;
            }
            // The label of the patch, not of its twins (which take their relation anyway).
            let of = |s: usize, g: &[u32]| {
                g.iter().find(|&&i| sub.subs[s][i as usize].twin == 0).map(|&i| labels[s][i as usize])
            };
            let (Some(la), Some(lb)) = (of(0, &twins[0][*ga]), of(1, &twins[1][*gb])) else {
                continue;
            };
            if !twins_agree(same, la, lb) {
                let l = if same { CoplanarSame } else { CoplanarOpposite };
                for (s, g) in [(0, &twins[0][*ga]), (1, &twins[1][*gb])] {
                    for &i in g {
                        labels[s][i as usize] = l;
                    }
                }
            }
        }
    }
}

/// Whether a region of A labelled `la` and one of B labelled `lb` with the same boundary or corners,
/// the same way round when `same`, give each operation one face or none there: with equal
/// orientations one lies inside the other solid and the other outside (or both on it), with opposite
/// ones both inside (a lens) or both outside (or both on it, opposite).
fn twins_agree(same: bool, la: Label, lb: Label) -> bool {
    use Label::*;
    matches!(
        (same, la, lb),
        (true, Inside, Outside)
            | (true, Outside, Inside)
            | (true, CoplanarSame, CoplanarSame)
            | (false, Inside, Inside)
            | (false, Outside, Outside)
            | (false, CoplanarOpposite, CoplanarOpposite)
    )
}

/// Whether `op` keeps twins labelled `la` (of A) and `lb` (of B) as one face twice, the same way round
/// (`same`: the twins run the same way). Kept opposite ways round they cancel ([`super::assemble`]).
fn twice(op: Op, same: bool, la: Label, lb: Label) -> bool {
    match (keep(op, 0, la), keep(op, 1, lb)) {
        (Some(fa), Some(fb)) => (fa == fb) == same,
        _ => false,
    }
}

/// Buckets longer than this are sorted by higher vertex.
const CROWD: usize = 16;

/// Bits below the sub-triangle index in a half-edge of an [`EdgeTable`]: its edge's place `k` in the
/// sub-triangle (two bits), the twin flag, the cut flag.
const HALF_FLAGS: u32 = 4;
/// The most sub-triangles one side may have: their indices fill the bits above [`HALF_FLAGS`].
const MAX_SUBS: usize = (u32::MAX >> HALF_FLAGS) as usize;
/// The half-edge is a cut.
const HALF_CUT: u32 = 1;
/// The half-edge's sub-triangle is a twin (`Sub::twin` non-zero): only then is its relation looked up.
const HALF_TWIN: u32 = 2;

/// The half-edges of one side's sub-triangles bucketed by their lower vertex (a counting pass: buckets
/// hold a vertex's few edges), each as higher vertex · 2³² + (sub-triangle · 16 + k · 4 + twin bit · 2 +
/// cut bit), each bucket sorted: an edge's half-edges are adjacent, in order of sub-triangle. (One u64
/// rather than a pair: the sorts compare one number, in the pair's lexicographic order.)
pub(crate) struct EdgeTable {
    /// `half[start[v]..start[v + 1]]` are the half-edges whose lower vertex is `v`.
    start: Vec<u32>,
    half: Vec<u64>,
}

/// The higher vertex of a half-edge of an [`EdgeTable`].
#[inline]
fn half_hi(h: u64) -> u32 {
    (h >> 32) as u32
}

impl EdgeTable {
    /// The table of `subs`, whose vertex ids are below `nv`, and the neighbour across each edge (see
    /// [`patches`]), found bucket by bucket right after each is sorted (one pass over the buckets, each
    /// still at hand).
    fn new(subs: &[Sub], nv: usize) -> (EdgeTable, Vec<u32>) {
        let edge = |s: &Sub, k: usize| (s.v[k].min(s.v[(k + 1) % 3]), s.v[k].max(s.v[(k + 1) % 3]));
        // Counted into each bucket's own slot and summed into its end; then filled from the back, the
        // end moving down to the bucket's start (no second array of cursors).
        let mut start = vec![0u32; nv + 1];
        for s in subs {
            for k in 0..3 {
                start[edge(s, k).0 as usize] += 1;
            }
        }
        let mut total = 0;
        for c in &mut start {
            total += *c;
            *c = total;
        }
        let mut half: Vec<u64> = vec![0; 3 * subs.len()];
        // Walked down, so each bucket starts in the order of sub-triangle and edge (the sort then has
        // the least to move).
        for (i, s) in subs.iter().enumerate().rev() {
            let twin = if s.twin != 0 { HALF_TWIN } else { 0 };
            for k in (0..3).rev() {
                let (lo, hi) = edge(s, k);
                let cut = if s.cut & (1 << k) != 0 { HALF_CUT } else { 0 };
                let at = &mut start[lo as usize];
                *at -= 1;
                let face = (i as u32) << HALF_FLAGS | (k as u32) << 2 | twin | cut;
                half[*at as usize] = (hi as u64) << 32 | face as u64;
            }
        }
        // An edge joins its two sub-triangles when it has exactly two half-edges, neither a cut, and
        // both sub-triangles are twins of one relation or neither is (twins, see
        // `retriangulate::mark_twins`, are on both surfaces whatever their neighbours are: a patch stops
        // where twins begin; without the twin flag on either half-edge both relations are 0).
        let twin = |x: u32| subs[(x >> HALF_FLAGS) as usize].twin;
        let joins = |x: u32, y: u32| (x | y) & HALF_CUT == 0 && ((x | y) & HALF_TWIN == 0 || twin(x) == twin(y));
        let slot = |x: u32| 3 * (x >> HALF_FLAGS) as usize + ((x >> 2) & 3) as usize;
        let mut across = vec![NO_SUB; 3 * subs.len()];
        // Sorted: an edge's half-edges then lie together. Many edges at one vertex (the centre of a cap
        // fan) are found by binary search; the usual few (about six) are sorted by insertion.
        for w in start.windows(2) {
            if w[1] - w[0] < 2 {
                // Nothing to sort, nor a pair to join.
                continue;
            }
            let bucket = &mut half[w[0] as usize..w[1] as usize];
            if bucket.len() > CROWD {
                bucket.sort_unstable();
            } else {
                for i in 1..bucket.len() {
                    let h = bucket[i];
                    let mut j = i;
                    while j > 0 && bucket[j - 1] > h {
                        bucket[j] = bucket[j - 1];
                        j -= 1;
                    }
                    bucket[j] = h;
                }
            }
            // An edge's half-edges are one run of the sorted bucket.
            for g in bucket.chunk_by(|&a, &b| half_hi(a) == half_hi(b)) {
                if let [x, y] = *g {
                    let (x, y) = (x as u32, y as u32);
                    if joins(x, y) {
                        across[slot(x)] = y >> HALF_FLAGS;
                        across[slot(y)] = x >> HALF_FLAGS;
                    }
                }
            }
        }
        (EdgeTable { start, half }, across)
    }

    /// The half-edges of vertex `lo`'s bucket.
    #[inline]
    fn bucket(&self, lo: u32) -> &[u64] {
        match (self.start.get(lo as usize), self.start.get(lo as usize + 1)) {
            (Some(&a), Some(&b)) => &self.half[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Sub-triangle · 16 + flags ([`HALF_FLAGS`]) of every half-edge on edge `lo`–`hi` (`lo < hi`).
    #[inline]
    fn faces(&self, lo: u32, hi: u32) -> impl Iterator<Item = u32> + '_ {
        let mut b = self.bucket(lo);
        if b.len() > CROWD {
            b = &b[b.partition_point(|&h| half_hi(h) < hi)..];
            b = &b[..b.partition_point(|&h| half_hi(h) == hi)];
        }
        b.iter().filter(move |&&h| half_hi(h) == hi).map(|&h| h as u32)
    }
}

/// Patch id (its smallest sub-triangle) for every sub-triangle, from `across`, the neighbour across
/// each edge (slot `3 · i + k` for edge `k` of sub-triangle `i`; [`NO_SUB`] where the edge joins none:
/// [`EdgeTable::new`]). An edge joins its two sub-triangles when it has exactly two half-edges, neither
/// a cut.
///
/// Patches are filled one at a time from their first sub-triangle in index order, which is thus the
/// smallest (the ids are those of a union–find whose smaller root wins, at a few steps per
/// sub-triangle).
fn patches(across: &[u32]) -> Vec<u32> {
    let n = across.len() / 3;
    let mut patch = vec![NO_SUB; n];
    let mut stack: Vec<u32> = Vec::new();
    for i in 0..n as u32 {
        if patch[i as usize] != NO_SUB {
            continue;
        }
        patch[i as usize] = i;
        stack.push(i);
        while let Some(u) = stack.pop() {
            let u = 3 * u as usize;
            for &v in &across[u..u + 3] {
                if v != NO_SUB && patch[v as usize] == NO_SUB {
                    patch[v as usize] = i;
                    stack.push(v);
                }
            }
        }
    }
    patch
}

/// The sub-triangles grouped by patch (`patch_of`: each one's patch id, itself a sub-triangle index):
/// `(start, order)` with patch `p`'s sub-triangles, in increasing order, at `order[start[p]..start[p + 1]]`.
/// A counting pass, filled from the back as [`EdgeTable::new`] does (walking the sub-triangles down, so
/// each group comes out in increasing order).
fn counting_sort(patch_of: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; patch_of.len() + 1];
    for &p in patch_of {
        start[p as usize] += 1;
    }
    let mut total = 0;
    for c in &mut start {
        total += *c;
        *c = total;
    }
    let mut order = vec![0u32; patch_of.len()];
    for (i, &p) in patch_of.iter().enumerate().rev() {
        let at = &mut start[p as usize];
        *at -= 1;
        order[*at as usize] = i as u32;
    }
    (start, order)
}

/// No sub-triangle (in `patches`' neighbour slots: the edge joins none).
const NO_SUB: u32 = u32::MAX;

/// Whether every sub-triangle of `group` is a twin of one relation (`Sub::twin`).
fn all_twins(subs: &[Sub], group: &[u32]) -> bool {
    let twin = subs[group[0] as usize].twin;
    twin != 0 && group.iter().all(|&i| subs[i as usize].twin == twin)
}

/// The relation of a twin sub-triangle (`Sub::twin`): `None` for one that is not a twin.
fn twin_label(twin: u8) -> Option<Label> {
    match twin {
        1 => Some(Label::CoplanarSame),
        2 => Some(Label::CoplanarOpposite),
        _ => None,
    }
}

fn area2(p: &[DVec3], s: &Sub) -> f64 {
    let [a, b, c] = s.v.map(|i| p[i as usize]);
    (b - a).cross(c - a).length()
}

/// Centroids of a patch's largest sub-triangles tried before giving up.
const CENTROIDS_TRIED: usize = 16;

/// The label of one patch (`group` lists its sub-triangles).
fn patch_label(
    sub: &Subdivision,
    subs: &[Sub],
    group: &[u32],
    own: &Mesh,
    other: &Solid,
    side: usize,
) -> Result<(Label, bool), BooleanError> {
    let p = &sub.positions;
    // Every sub-triangle a twin (same corners on the other side, see `retriangulate::mark_twins`): the
    // patch is on both surfaces, a sliver rounding closed between surfaces an ulp apart. Its relation
    // is the likely label but no exact test: the two exact triangles the twins round from can lie
    // either side of each other's surface, so it is soft ([`settle_soft`]). Twins inside a larger
    // patch take their relation alone (`label`), and the rest of the patch is labelled without them:
    // a twin's corners and centroid lie on the other surface, so it can tell nothing.
    if all_twins(subs, group) {
        return Ok((twin_label(subs[group[0] as usize].twin).unwrap_or(Label::Outside), false));
    }
    let untwinned: Vec<u32>;
    let group = if group.iter().any(|&i| subs[i as usize].twin != 0) {
        untwinned = group.iter().copied().filter(|&i| subs[i as usize].twin == 0).collect();
        &untwinned[..]
    } else {
        group
    };
    if group.is_empty() {
        // Twins of both relations only: each takes its own (`label`).
        return Ok((Label::Outside, true));
    }
    // Largest area first, lower index on ties. Areas (costly on the huge untouched patches) are computed
    // for coplanar sub-triangles only, and for all only once the exact tests have failed.
    let order = |x: &(f64, u32), y: &(f64, u32)| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1));
    // A coplanar overlay is bounded by cuts, so a patch is on the other surface as a whole or not at
    // all: one sub-triangle known to lie in an overlay decides it (the largest such one, should
    // rounding have merged patches).
    let coplanar = |c: u8| match c {
        1 => Some(Label::CoplanarSame),
        2 => Some(Label::CoplanarOpposite),
        _ => None,
    };
    let in_overlay = group
        .iter()
        .filter_map(|&i| coplanar(subs[i as usize].coplanar).map(|l| ((area2(p, &subs[i as usize]), i), l)))
        .min_by(|x, y| order(&x.0, &y.0));
    if let Some((_, l)) = in_overlay {
        return Ok((l, true));
    }
    // Each ray first leaves the patch's surface along its normal (a hint: [`Solid::side_of_leaving`]),
    // that of the input triangle it lies on: a sliver's own corners, an ulp apart, give its normal
    // no direction.
    let normal = |s: &Sub| {
        let [a, b, c] = own.corners(s.src as usize);
        (b - a).cross(c - a)
    };
    let exact = group.iter().find_map(|&i| {
        let s = &subs[i as usize];
        s.v.into_iter().find(|&v| !sub.on_both[v as usize]).map(|v| (v, s))
    });
    if let Some((v, s)) = exact {
        match other.side_of_leaving(p[v as usize], normal(s)) {
            Some(Side::Inside) => return Ok((Label::Inside, true)),
            Some(Side::Outside) => return Ok((Label::Outside, true)),
            _ => {}
        }
    }
    // Largest sub-triangles first: their centroids are the farthest from the patch's rounded edges.
    let mut by_area: Vec<(f64, u32)> = group.iter().map(|&i| (area2(p, &subs[i as usize]), i)).collect();
    // Only the largest few are tried: picked in linear time, then sorted (the order is total, so
    // these are the first few of the whole list sorted).
    if by_area.len() > CENTROIDS_TRIED {
        by_area.select_nth_unstable_by(CENTROIDS_TRIED, order);
        by_area.truncate(CENTROIDS_TRIED);
    }
    by_area.sort_by(order);
    for &(_, i) in &by_area {
        let s = &subs[i as usize];
        let [a, b, c] = s.v.map(|v| p[v as usize]);
        match other.side_of_leaving((a + b + c) / 3.0, normal(s)) {
            Some(Side::Inside) => return Ok((Label::Inside, false)),
            Some(Side::Outside) => return Ok((Label::Outside, false)),
            // Exactly on the other surface, and every corner a point of overlays of one relation: a
            // sliver of overlays that rounding split off (narrower than one ulp).
            Some(Side::OnSurface) => {
                if let Some(l) = coplanar(s.near_coplanar) {
                    return Ok((l, false));
                }
            }
            None => {}
        }
    }
    let op = if side == 0 { "A" } else { "B" };
    let src = by_area.first().map(|&(_, i)| subs[i as usize].src);
    Err(BooleanError::Internal(format!(
        "could not tell whether a patch of operand {op} (input triangle {src:?}) is inside the other operand"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sub(v: [u32; 3], cut: u8) -> Sub {
        Sub { v, src: 0, cut, coplanar: 0, near_coplanar: 0, twin: 0, fresh: true }
    }

    #[test]
    fn a_patch_boundary_is_its_outer_cycle() {
        // A quad 0-1-2-3 cut along its diagonal 0-2: the diagonal runs both ways and is not boundary.
        let subs = [sub([0, 1, 2], 0), sub([0, 2, 3], 0)];
        let b = boundary(&subs, &[0, 1]).expect("an oriented patch");
        assert_eq!(b, vec![([0, 1], true), ([0, 3], false), ([1, 2], true), ([2, 3], true)]);
        // Two faces running one way along an edge: not a plain surface.
        let folded = [sub([0, 1, 2], 0), sub([0, 1, 3], 0)];
        assert_eq!(boundary(&folded, &[0, 1]), None);
    }

    #[test]
    fn twin_regions_whose_labels_disagree_become_coplanar() {
        // The quad 0-1-2-3 on both sides, cut along 0-2 on A and along 1-3 on B, every corner on both
        // surfaces; B's copy in the same orientation, then in the opposite one.
        let quad = |flip: bool| {
            let t = |v: [u32; 3]| if flip { [v[0], v[2], v[1]] } else { v };
            Subdivision {
                positions: vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y],
                on_both: vec![true; 4],
                names: Default::default(),
                subs: [
                    vec![sub([0, 1, 2], 0b110), sub([0, 2, 3], 0b011)],
                    vec![sub(t([0, 1, 3]), 0), sub(t([1, 2, 3]), 0)],
                ],
            }
        };
        let groups: [&[Vec<u32>]; 2] = [&[vec![0, 1]], &[vec![0, 1]]];
        let run = |flip: bool, la: Label, lb: Label| {
            let mut labels = [vec![la; 2], vec![lb; 2]];
            reconcile_twin_regions(&quad(flip), groups, &mut labels);
            (labels[0][0], labels[1][1])
        };
        use Label::*;
        // Same orientation: both inside each other is impossible, one inside and one outside is a
        // consistent answer (the surfaces an ulp apart) and stays.
        assert_eq!(run(false, Inside, Inside), (CoplanarSame, CoplanarSame));
        assert_eq!(run(false, Inside, Outside), (Inside, Outside));
        // Opposite orientations: a lens (both inside) or a gap (both outside) stays; a mixed answer
        // becomes the zero-width contact.
        assert_eq!(run(true, Inside, Inside), (Inside, Inside));
        assert_eq!(run(true, Outside, Inside), (CoplanarOpposite, CoplanarOpposite));
    }

    #[test]
    fn the_settling_search_meets_the_fewest_changes_first_then_the_least_assignment() {
        use Label::*;
        // `n` patches of one sub-triangle each (side A), label choice d of patch j being `ALL[d]`;
        // random constraints, each a table of the label pairs it allows for two patches, stand for
        // the edges. The depth-first search must find what the plain enumeration of assignments in
        // (changes, number) order finds first, or nothing when that finds nothing.
        const ALL: [Label; 4] = [Inside, Outside, CoplanarSame, CoplanarOpposite];
        let mut rng = crate::cases::SplitMix64::new(0x9E37_79B9_7F4A_7C15);
        let (mut found, mut none) = (0, 0);
        for _ in 0..400 {
            let n = 1 + rng.index(7);
            let constraints: Vec<(usize, usize, u64)> = (0..rng.index(10))
                .map(|_| {
                    let (j, k) = (rng.index(n), rng.index(n));
                    (j.min(k), j.max(k), rng.next_u64() | rng.next_u64())
                })
                .collect();
            let index = |l: Label| ALL.iter().position(|&x| x == l).unwrap_or(0);
            let holds = |labels: &[Vec<Label>; 2], c: usize| {
                let (j, k, table) = constraints[c];
                table >> (4 * index(labels[0][j]) + index(labels[0][k])) & 1 == 1
            };
            let closes = |labels: &[Vec<Label>; 2], e: (u32, u32)| holds(labels, e.0 as usize);
            let mut due: Vec<Vec<Due>> = vec![Vec::new(); n];
            for (c, &(j, _, _)) in constraints.iter().enumerate() {
                due[j].push(Due::Closes((c as u32, 0)));
            }
            let set = |labels: &mut [Vec<Label>; 2], j: usize, d: usize| labels[0][j] = ALL[d];
            let digits = |x: usize| (0..n).map(move |j| (x >> (2 * j)) & 3);
            let mut order: Vec<usize> = (1..1 << (2 * n)).collect();
            order.sort_by_key(|&x| (digits(x).filter(|&d| d != 0).count(), x));
            let want = order.into_iter().find(|&x| {
                let labels = [digits(x).map(|d| ALL[d]).collect(), Vec::new()];
                (0..constraints.len()).all(|c| holds(&labels, c))
            });
            let mut labels = [vec![Inside; n], Vec::new()];
            let mut budget = SETTLE_STEPS;
            let rules = Rules { closes: &closes, op: Op::Union };
            let got = (1..=n).any(|k| search(&mut labels, &set, &due, &rules, n, k, &mut budget));
            match want {
                Some(x) => {
                    assert!(got, "{constraints:?}: {x} not found");
                    assert_eq!(labels[0], digits(x).map(|d| ALL[d]).collect::<Vec<_>>(), "{constraints:?}");
                    found += 1;
                }
                None => {
                    assert!(!got, "{constraints:?}: found {:?}", labels[0]);
                    none += 1;
                }
            }
        }
        assert!(found > 100 && none > 10, "{found} {none}");
    }

    #[test]
    fn twins_are_one_face_twice_only_kept_the_same_way_round() {
        use Label::*;
        // Same orientation: both outside is one face twice in a union, both inside in an
        // intersection; one inside, the other outside, is one face in each.
        assert!(twice(Op::Union, true, Outside, Outside));
        assert!(twice(Op::Intersection, true, Inside, Inside));
        assert!(!twice(Op::Union, true, Inside, Outside) && !twice(Op::Intersection, true, Inside, Outside));
        // B's faces kept in a difference are flipped: opposite twins, A outside and B inside, are one
        // face twice there, and in a union or an intersection only one of them is kept.
        assert!(twice(Op::Difference, false, Outside, Inside));
        assert!(!twice(Op::Union, false, Outside, Inside) && !twice(Op::Intersection, false, Outside, Inside));
        // Same orientation, A outside and B inside: kept the opposite ways round, they cancel.
        assert!(!twice(Op::Difference, true, Outside, Inside));
        // The relations: one copy kept at most.
        for op in [Op::Union, Op::Intersection, Op::Difference] {
            assert!(
                !twice(op, true, CoplanarSame, CoplanarSame) && !twice(op, false, CoplanarOpposite, CoplanarOpposite)
            );
        }
    }

    #[test]
    fn soft_patches_take_the_labels_that_close_the_result_and_exact_ones_never_change() {
        use Label::*;
        // A cube on side A, nothing on side B; every face outside B, so every result closes. Triangle 0
        // and a neighbour `next` (sharing an edge) are cut all round: each is a patch of its own, and
        // the other ten are one patch `rest` (soft groups are whole patches, as `label` makes them).
        let m = crate::mesh::test_shapes::cube(1.0);
        let n = m.triangles.len();
        let shares_edge = |u: [u32; 3], w: [u32; 3]| u.iter().filter(|x| w.contains(x)).count() == 2;
        let next = (1..n).find(|&j| shares_edge(m.triangles[0], m.triangles[j])).expect("a neighbour") as u32;
        let cut = |i: usize| if i == 0 || i == next as usize { 0b111 } else { 0 };
        let sub = Subdivision {
            positions: m.positions.clone(),
            on_both: vec![false; m.positions.len()],
            names: Default::default(),
            subs: [m.triangles.iter().enumerate().map(|(i, &v)| sub(v, cut(i))).collect(), Vec::new()],
        };
        let [(t0, across), (t1, _)] = sub.subs.each_ref().map(|s| EdgeTable::new(s, sub.positions.len()));
        let tables = [t0, t1];
        let patch_of = patches(&across);
        let rest: Vec<u32> = (1..n as u32).filter(|&i| i != next).collect();
        assert!(rest.iter().all(|&i| patch_of[i as usize] == rest[0]) && patch_of[next as usize] == next);
        let error = || BooleanError::Internal("no test point decided".into());
        let settle = |labels: &mut [Vec<Label>; 2], soft: Vec<SoftPatch>| {
            settle_soft(&sub, [&tables[0], &tables[1]], [&across[..], &[]], labels, [soft, Vec::new()], None, Op::Union)
        };

        // Triangle 0 soft and misled (inside): the union would lose it. It takes the label that
        // closes every edge for all three operations.
        let mut labels = [vec![Outside; n], Vec::new()];
        labels[0][0] = Inside;
        settle(&mut labels, vec![(0, vec![0], None)]).expect("settled");
        assert!(labels[0].iter().all(|&l| l == Outside), "{:?}", labels[0]);
        // So does a large patch (its inner edges seen through `patches`' joins) between exact ones.
        let mut labels = [vec![Outside; n], Vec::new()];
        for &i in &rest {
            labels[0][i as usize] = Inside;
        }
        settle(&mut labels, vec![(0, rest.clone(), None)]).expect("settled");
        assert!(labels[0].iter().all(|&l| l == Outside), "{:?}", labels[0]);

        // Triangle 0 decided by an exact test (not soft), wrongly for the sake of the test, and its
        // neighbour soft: no label of the neighbour closes its edges, so nothing changes, and the
        // neighbour's own error (when it has one) is reported.
        let mut labels = [vec![Outside; n], Vec::new()];
        labels[0][0] = Inside;
        let before = labels.clone();
        settle(&mut labels, vec![(0, vec![next], None)]).expect("no error to report");
        assert_eq!(labels, before);
        let e = settle(&mut labels, vec![(0, vec![next], Some(error()))]).unwrap_err();
        assert_eq!(e, error());
        assert_eq!(labels, before);

        // Soft patches whose edges close already are left as they are.
        let mut labels = [vec![Outside; n], Vec::new()];
        settle(&mut labels, vec![(0, vec![0], Some(error())), (0, rest, Some(error()))]).expect("closed already");
        assert!(labels[0].iter().all(|&l| l == Outside));
    }

    #[test]
    fn patches_stop_at_cut_edges_only() {
        // A strip of four triangles 0-1-2-3 along edges (1,2), (2,3), (3,4); the middle edge is cut.
        let subs = [sub([0, 1, 2], 0), sub([2, 1, 3], 0b100), sub([2, 3, 4], 0b001), sub([4, 3, 5], 0)];
        let (_, across) = EdgeTable::new(&subs, 6);
        let p = patches(&across);
        // Sub-triangle 1's edge 0 (2–1) joins sub-triangle 0; its edge 1 (1–3) has one face, edge 2 is the cut.
        assert_eq!(across[3..6], [0, NO_SUB, NO_SUB]);
        assert_eq!(p[0], p[1]);
        assert_eq!(p[2], p[3]);
        assert_ne!(p[1], p[2]);
    }

    #[test]
    fn sides_beyond_what_a_half_edge_packs_are_refused() {
        // The largest index with all flags set still fits a u32, one more would not.
        assert_eq!((MAX_SUBS as u32) << HALF_FLAGS | ((1 << HALF_FLAGS) - 1), u32::MAX);
        assert!(((MAX_SUBS as u64 + 1) << HALF_FLAGS) > u32::MAX as u64);
        assert_eq!(too_large([10, 12], 12), None);
        let e = too_large([13, 2], 12).expect("too large");
        assert_eq!(e, BooleanError::TooLarge { sub_triangles: 13, limit: 12 });
        assert!(e.is_bad_input());
        assert!(e.to_string().contains("13 sub-triangles"), "{e}");
    }
}
