//! Stage 4 — retriangulate every cut triangle so that both sides share the intersection curves.
//!
//! Named points get one output vertex each (keyed by their f64 coordinates, so an A and a B vertex at one
//! position are one vertex). Each triangle collects the points on its edges (shared with its neighbour
//! through a per-edge list, ordered once per edge) and inside it, and the cut segments lying on it.
//!
//! The triangulation runs in *reference coordinates*: corners at (0, 0), (1, 0), (0, H) with H a power of
//! two near the triangle's aspect ratio; a point on an edge sits at its parameter `t` along that edge,
//! quantised to a multiple of 2⁻⁵², so points on one edge are **exactly** collinear for spade (1 − t and
//! H·t are exact), the hull is exactly the triangle and no sliver can form between rounded points on an
//! edge. Interior points go in by their barycentric coordinates. The affine map keeps orientation, so
//! spade's counter-clockwise faces are the triangle's orientation.
//!
//! Most cut triangles are triangulated by the small constrained Delaunay triangulation of
//! [`lawson`] (a handful of points, exact `incircle` only within the float one's error bound); spade
//! takes coplanar overlays and whatever the small one refuses, and reports what neither can do.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use smallvec::SmallVec;
use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation as _};

use super::coplanar::{project, projection_of};
use super::error::BooleanError;
use super::exact_points::{Exactness, PointNames};
use super::intersect::{cmp_along, Hit, Loc, Name, Operands, PairResult};
use crate::geom::orient2d;
use crate::mesh::vertex_sort::sort_by_first_key;
use lawson::Lawson;
use places::{alike_across_an_edge, meet, two_places, Feat, Held, Places};

mod lawson;
mod places;

/// One triangle of a subdivided input triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Sub {
    /// Output vertex ids, in the input triangle's orientation.
    pub v: [u32; 3],
    /// Index of the input triangle it lies on.
    pub src: u32,
    /// Bit `k` set: edge `v[k] → v[k+1]` lies on the other surface (a cut).
    pub cut: u8,
    /// 0: not on the other surface; 1: on a coplanar triangle with the same normal; 2: opposite normal.
    /// Set when all three corners are points of one coplanar overlay (a convex region, so the
    /// sub-triangle lies in it).
    pub coplanar: u8,
    /// Like `coplanar`, but each corner may come from a different overlay of that relation. Weaker
    /// evidence (the union of overlays is not convex); used only for a patch whose test point lies
    /// exactly on the other surface, where rounding merged overlays finer than one ulp.
    pub near_coplanar: u8,
    /// 0: no sub-triangle of the other side has the same three corners; 1: one has, in the same
    /// orientation; 2: in the opposite one (see [`mark_twins`]).
    pub twin: u8,
    /// Not an input triangle passed through: cut, re-triangulated, or with a corner renamed by a merge.
    /// Only fresh triangles can make the result intersect itself (see `assemble`).
    pub fresh: bool,
}

/// Both inputs subdivided along their intersection.
#[derive(Debug)]
pub(crate) struct Subdivision {
    /// Output vertex positions.
    pub positions: Vec<DVec3>,
    /// `true` for vertices that lie on both surfaces.
    pub on_both: Vec<bool>,
    /// Sub-triangles of A, then of B, grouped by input triangle in input order.
    pub subs: [Vec<Sub>; 2],
    /// What names each point (for [`super::exact_points::Exactness`]).
    pub names: PointNames,
}

/// FxHash: the keys here are integers already well mixed by their values; std's SipHash is slower.
#[derive(Default)]
pub(crate) struct FxHasher(u64);

impl Hasher for FxHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.write_u64(i as u64);
    }
    fn write_u32(&mut self, i: u32) {
        self.write_u64(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64);
    }
}

/// A `HashMap` with [`FxHasher`].
pub(crate) type FxMap<K, V> = HashMap<K, V, BuildHasherDefault<FxHasher>>;

/// The key of `p`'s exact coordinates, −0 as +0 (one point, as `==` has it).
pub(crate) fn coord_key(p: DVec3) -> (u64, u64, u64) {
    let bits = |x: f64| if x == 0.0 { 0 } else { x.to_bits() };
    (bits(p.x), bits(p.y), bits(p.z))
}

/// Output vertices keyed by exact coordinates (−0 and +0 are one point).
struct Points {
    positions: Vec<DVec3>,
    on_both: Vec<bool>,
    /// Keyed by a tuple, not an array: the derived `Hash` of `[u64; 3]` feeds [`FxHasher`] its 24
    /// bytes one by one (plus a length); a tuple is three words.
    by_coord: FxMap<(u64, u64, u64), u32>,
}

impl Points {
    /// A vertex of its own for `p`, known to coincide with no other point (see [`subdivide`]).
    fn apart(&mut self, p: DVec3) -> u32 {
        self.positions.push(p);
        self.on_both.push(false);
        self.positions.len() as u32 - 1
    }

    fn id(&mut self, p: DVec3) -> u32 {
        let next = self.positions.len() as u32;
        let id = *self.by_coord.entry(coord_key(p)).or_insert(next);
        if id == next {
            self.positions.push(p);
            self.on_both.push(false);
        }
        id
    }

    /// The ids of `ps`, exactly as `ps.iter().map(|&p| self.id(p))` numbers them, as the last use of
    /// the coordinate map (freed here: no point is keyed after the named ones). The look-ups of
    /// points held already run in parallel, the points repeating an earlier one of `ps` are found by a
    /// parallel sort, and only the numbering is one serial pass: a serial insertion per point, a
    /// cache miss each in a map sized for every keyed vertex, was a tenth of the stage's wall time on
    /// the 2048-segment coaxial revolve (24k named points).
    fn ids_of(&mut self, ps: &[DVec3]) -> Vec<u32> {
        let by_coord = std::mem::take(&mut self.by_coord);
        let keys: Vec<(u64, u64, u64)> = ps.par_iter().map(|&p| coord_key(p)).collect();
        let held: Vec<Option<u32>> = keys.par_iter().map(|k| by_coord.get(k).copied()).collect();
        drop(by_coord);
        // Per point, the first of `ps` with its key (itself when none comes before it).
        let mut order: Vec<u32> = (0..ps.len() as u32).collect();
        order.par_sort_unstable_by_key(|&i| (keys[i as usize], i));
        let mut first: Vec<u32> = vec![0; ps.len()];
        for run in order.chunk_by(|&x, &y| keys[x as usize] == keys[y as usize]) {
            for &i in run {
                first[i as usize] = run[0];
            }
        }
        let mut ids: Vec<u32> = Vec::with_capacity(ps.len());
        for (i, &p) in ps.iter().enumerate() {
            let id = match held[i] {
                Some(id) => id,
                None if first[i] as usize != i => ids[first[i] as usize],
                None => self.apart(p),
            };
            ids.push(id);
        }
        ids
    }
}

/// Numbers the names of all pairs' hits (in pair, then hit order) by first use: each hit's number
/// (`u32::MAX` for an input vertex), and the names in number order.
fn number_names(pairs: &[PairResult]) -> (Vec<u32>, Vec<Name>) {
    // Keyed by the name packed into two words, one map per kind of name: two rounds of the hash where
    // the derived `Hash` takes a dozen or more (it feeds the edges' vertex pairs byte by byte). This
    // serial pass is the long pole beside the input vertices' ids; three words in one map took 1.1
    // against 0.83 ms on the 2048-segment coaxial revolve (one thread).
    let edge = |e: [u32; 2]| (e[0] as u64) << 32 | e[1] as u64;
    let total: usize = pairs.iter().map(|pr| pr.hits.len()).sum();
    let mut edge_tri: FxMap<(u64, u64), u32> = FxMap::with_capacity_and_hasher(total, Default::default());
    let mut edge_edge: FxMap<(u64, u64), u32> = FxMap::default();
    let mut order: Vec<Name> = Vec::new();
    let mut number = |map: &mut FxMap<(u64, u64), u32>, key: (u64, u64), n: Name| {
        *map.entry(key).or_insert_with(|| {
            order.push(n);
            order.len() as u32 - 1
        })
    };
    let numbers = pairs
        .iter()
        .flat_map(|pr| &pr.hits)
        .map(|h| match h.name {
            Name::Vertex { .. } => u32::MAX,
            n @ Name::EdgeTri { side, e, t } => number(&mut edge_tri, (edge(e), (t as u64) << 1 | side as u64), n),
            n @ Name::EdgeEdge { ea, eb } => number(&mut edge_edge, (edge(ea), edge(eb)), n),
        })
        .collect();
    (numbers, order)
}

/// What lies on the triangles of one side.
#[derive(Default)]
struct Marks {
    /// (triangle, point) for points inside a triangle.
    interior: Vec<(u32, u32)>,
    /// The reference position of each of `interior` in its triangle, as the last [`snap_to_edges`]
    /// placed it (which runs after every change of `interior`, just before cutting): placed once, not
    /// again for the cut.
    interior_at: Vec<DVec2>,
    /// (edge as sorted input vertex pair, point) for points inside an edge.
    edge: Vec<([u32; 2], u32)>,
    /// (triangle, p, q) with p < q: cut segments on a triangle.
    segs: Vec<(u32, u32, u32)>,
    /// (triangle, index into the coplanar table).
    coplanar: Vec<(u32, u32)>,
}

/// A coplanar pair's shared region: the ids of the points of its overlay, and whether normals agree.
struct CoplanarRegion {
    same: bool,
    points: Vec<u32>,
    /// The coplanar pair: triangle of A, triangle of B.
    tri: [u32; 2],
}

/// A point on an edge: (edge, t from its lower vertex, point).
type EdgePoint = ([u32; 2], f64, u32);

/// Points on edges, sorted by edge and along each.
type EdgeTable = Vec<EdgePoint>;

/// Pairs of point ids (a merge: the first into the second, or two points to weigh for one).
type PointPairs = Vec<(u32, u32)>;

/// 2⁵²: edge parameters are multiples of its inverse.
const QUANTUM: f64 = 4503599627370496.0;

/// Builds the subdivision of both meshes along the pair results.
///
/// `near[s][v]`: vertex `v` of side `s` is a corner of a broadphase candidate. Only those vertices are
/// keyed by coordinates: a vertex at the position of a point of the other side (its vertex, or a named
/// point, which lies within a few roundings of both surfaces) is within the broadphase's margin of the
/// other mesh, so its triangles are candidates. Every other vertex is a vertex of its own, unhashed
/// (on the 131k spheres hashing all input vertices was half of this stage).
///
/// With `snap` (a retry where the result made without it fails, see [`super::boolean`]), the merges
/// also join a rounded crossing inside a triangle into a corner of that triangle within rounding of it
/// ([`rounded_near_corners`]).
pub(crate) fn subdivide(
    ops: &Operands,
    pairs: &[PairResult],
    near: [&[bool]; 2],
    snap: bool,
) -> Result<Subdivision, BooleanError> {
    // Sized for every input vertex and a new point per pair up front: no rehash while filling.
    let n = ops.mesh[0].positions.len() + ops.mesh[1].positions.len() + pairs.len();
    let keyed = near.iter().map(|x| x.iter().filter(|&&y| y).count()).sum::<usize>() + pairs.len();
    let mut pts = Points {
        positions: Vec::with_capacity(n),
        on_both: Vec::with_capacity(n),
        by_coord: FxMap::with_capacity_and_hasher(keyed, Default::default()),
    };
    // The input vertices' ids and the names' numbering are independent: side by side.
    let (vid, (first_use, order)) = rayon::join(
        || {
            [0, 1].map(|s| {
                let at = |v: usize| near[s].get(v).copied().unwrap_or(true);
                let pos = ops.mesh[s].positions.iter().enumerate();
                pos.map(|(v, &p)| if at(v) { pts.id(p) } else { pts.apart(p) }).collect::<Vec<u32>>()
            })
        },
        || number_names(pairs),
    );
    let vid: [Vec<u32>; 2] = vid;
    // The positions (double-double arithmetic) in parallel.
    let at: Vec<DVec3> = order.par_iter().map(|n| n.position(ops)).collect();
    let point: Vec<u32> = pts.ids_of(&at);
    drop(at);
    let mut marks = [Marks::default(), Marks::default()];
    let mut regions: Vec<CoplanarRegion> = Vec::new();
    let mut ids: Vec<u32> = Vec::new();
    // The model's resolution (2⁻⁴² of its largest coordinate): no merge joins points farther apart
    // ([`join`]). Found when a merge is first tried (usually none is).
    let resolution = std::cell::OnceCell::new();
    let merge_reach = || {
        *resolution.get_or_init(|| {
            let size = ops.mesh.iter().flat_map(|m| &m.positions).fold(0.0f64, |r, p| r.max(p.abs().max_element()));
            size * super::assemble::RESOLUTION
        })
    };
    // Needles where two edges pass each other within rounding are one point from the start.
    let (order, point, vid, skew) = {
        let names = PointNames { names: order, point, vertex: vid };
        let skew = skew_needles(ops, pairs, &first_use, &names, &pts.positions, merge_reach);
        let PointNames { names: order, point, vertex: vid } = names;
        (order, point, vid, skew)
    };
    let mut alias: FxMap<u32, u32> = FxMap::with_capacity_and_hasher(skew.len(), Default::default());
    // The ids a merged point was made of (survivor first), for the points that merges made.
    let mut spread: FxMap<u32, Vec<u32>> = FxMap::with_capacity_and_hasher(skew.len(), Default::default());
    for &(p, c) in &skew {
        alias.insert(p, c);
        spread.insert(c, vec![c, p]);
    }
    // A survivor of those merges (the only points in `spread` yet); no look-up per hit without any.
    let merged = |id: u32| !skew.is_empty() && spread.contains_key(&id);
    let mut first_use = first_use.into_iter();
    for pr in pairs {
        ids.clear();
        ids.extend(pr.hits.iter().zip(first_use.by_ref()).map(|(h, n)| match h.name {
            Name::Vertex { side, v } => vid[side as usize][v as usize],
            _ => resolve(&alias, point[n as usize]),
        }));
        for (h, &id) in pr.hits.iter().zip(&ids) {
            pts.on_both[id as usize] = true;
            for (s, m) in marks.iter_mut().enumerate() {
                let t = pr.tri[s];
                match h.loc[s] {
                    Loc::Corner(_) => {}
                    // A needle's point lies on an edge of that triangle ([`skew_needles`]).
                    Loc::Interior if merged(id) => {}
                    Loc::Interior => m.interior.push((t, id)),
                    Loc::Edge(k) => {
                        let tri = ops.tri(s, t);
                        let (u, w) = (tri[k as usize], tri[(k as usize + 1) % 3]);
                        m.edge.push(([u.min(w), u.max(w)], id));
                    }
                }
            }
        }
        for seg in &pr.segments {
            let (p, q) = (ids[seg[0] as usize], ids[seg[1] as usize]);
            if p != q {
                for (m, &t) in marks.iter_mut().zip(&pr.tri) {
                    m.segs.push((t, p.min(q), p.max(q)));
                }
            }
        }
        if let Some(same) = pr.coplanar {
            let mut points = ids.clone();
            points.sort_unstable();
            points.dedup();
            let r = regions.len() as u32;
            regions.push(CoplanarRegion { same, points, tri: pr.tri });
            marks[0].coplanar.push((pr.tri[0], r));
            marks[1].coplanar.push((pr.tri[1], r));
        }
    }
    // Snap and merge until stable: interior points that round onto an edge become points of that
    // edge, interior points that place alike become one (`snap_to_edges`), points crowding an edge's
    // end within one quantum or quantising onto it become its corner (`edge_table`), neighbours on an
    // edge that quantise alike there and lie in two triangles across an edge of the other side become
    // one point of that edge (`places::alike_across_an_edge`), names rounding to one bit pattern are one point already
    // (`Points::id`). A merged point lies where the places of the points it joins
    // meet (`places`), on both sides; a merge renames the point everywhere, so it can move other
    // points in turn. Usually no merge at all, rarely one round.
    let vid_input = vid.clone();
    // Snapping (a retry, see [`super::boolean`]) asks which points are rounded crossings, by their names
    // as numbered before any merge.
    let before_merges = snap.then(|| PointNames { names: order.clone(), point: point.clone(), vertex: vid.clone() });
    let exact = before_merges.as_ref().map(|n| Exactness::new(ops, &pts.positions, n));
    let mut vid = vid;
    let mut tables: [EdgeTable; 2] = [Vec::new(), Vec::new()];
    // Cutting may find two cuts that rounding made cross (see `Cut::Merge`): the merge it asks for
    // renames points, and the snapping and cutting run again (rarely more than once).
    let mut attempt = 0;
    loop {
        for round in 0.. {
            // The two sides are independent here (each reads only shared positions and its own
            // marks): they run side by side, and their merges are taken in side order, as a loop
            // over the sides would give them.
            let side = |s: usize, m: &mut Marks| -> Result<(EdgeTable, PointPairs, PointPairs), BooleanError> {
                sort_by_first_key(&mut m.interior, |x| x.0);
                m.interior.dedup();
                let (snapped, mut merges, at) = snap_to_edges(ops, s, &mut m.interior, &pts.positions)?;
                m.interior_at = at;
                m.edge.extend(snapped);
                sort_by_first_key(&mut m.edge, |x| x.0[0]);
                m.edge.dedup();
                sort_by_first_key(&mut m.segs, |x| x.0);
                m.segs.dedup();
                sort_by_first_key(&mut m.coplanar, |x| x.0);
                m.coplanar.dedup();
                let (table, crowded, same) = edge_table(ops, s, &m.edge, &pts.positions, &vid[s], &spread);
                merges.extend(crowded);
                if let Some(exact) = &exact {
                    // A point merged already is rounded (its survivor's names are not all of its own).
                    let rounded = |p: u32| spread.contains_key(&p) || exact.is_rounded_crossing(p);
                    merges.extend(rounded_near_corners(ops, s, m, &vid[s], &pts.positions, rounded));
                }
                Ok((table, merges, same))
            };
            let [m0, m1] = &mut marks;
            let (r0, r1) = rayon::join(|| side(0, m0), || side(1, m1));
            let ((t0, mut merges, s0), (t1, merges1, s1)) = (r0?, r1?);
            merges.extend(merges1);
            tables = [t0, t1];
            let alike: [PointPairs; 2] = [s0, s1];
            // Usually nothing can merge at all: no merge asked for, no pair alike on an edge, and no
            // point with two places on a side (only those can call for a merge of their own, see
            // `places::two_places`). Then there are no places to build.
            let may_merge = !merges.is_empty() || alike.iter().any(|a| !a.is_empty()) || {
                let (a, b) = rayon::join(|| two_places(ops, 0, &marks[0]), || two_places(ops, 1, &marks[1]));
                a || b
            };
            if !may_merge {
                break;
            }
            let (mut places, own) = Places::build(ops, pts.positions.len(), &vid, &marks);
            merges.extend(own);
            for (s, pairs) in alike.iter().enumerate() {
                merges.extend(pairs.iter().copied().filter(|&(p, q)| alike_across_an_edge(ops, &places, 1 - s, p, q)));
            }
            let at = (&mut pts.on_both[..], &pts.positions[..], merge_reach());
            let joined = join_all(ops, &vid, &mut alias, &mut places, &mut spread, at, merges);
            // A refused merge leaves its point where it was: the triangulation reports what it cannot do.
            if !joined {
                break;
            }
            if round == 8 {
                return Err(BooleanError::Internal(
                    "merging intersection points crowded on edges does not settle".into(),
                ));
            }
            merge_points(&mut vid, &mut marks, &mut regions, &places, |x| resolve(&alias, x));
        }
        let (r0, r1) = rayon::join(
            || EdgeRuns::of(&tables[0], ops.mesh[0].positions.len()),
            || EdgeRuns::of(&tables[1], ops.mesh[1].positions.len()),
        );
        let runs = [r0, r1];
        let ctx: [SideCtx; 2] = std::array::from_fn(|s| SideCtx {
            ops,
            side: s,
            vid: &vid[s],
            marks: &marks[s],
            edges: &tables[s],
            runs: &runs[s],
            regions: &regions,
            pts: &pts,
        });
        // Most triangles are far from the other mesh: mark the few that carry anything (a point, a
        // segment, a coplanar region, or a vertex of an edge with points) and pass the rest through.
        let touched: [Vec<bool>; 2] = std::array::from_fn(|s| {
            let (m, mesh) = (&marks[s], ops.mesh[s]);
            let mut on_cut_edge = vec![false; mesh.positions.len()];
            for (e, _) in &m.edge {
                on_cut_edge[e[0] as usize] = true;
                on_cut_edge[e[1] as usize] = true;
            }
            let mut touched: Vec<bool> =
                mesh.triangles.iter().map(|t| t.iter().any(|&v| on_cut_edge[v as usize])).collect();
            for &t in m
                .interior
                .iter()
                .map(|x| &x.0)
                .chain(m.segs.iter().map(|x| &x.0))
                .chain(m.coplanar.iter().map(|x| &x.0))
            {
                touched[t as usize] = true;
            }
            touched
        });
        // Both sides' cut triangles in one parallel pass (one join, better balance than a pass per
        // side); the results are consumed in side, then triangle order, as before.
        // Each with its runs of the side's marks (sorted by triangle), found by one walk along them in
        // triangle order rather than by three binary searches per triangle.
        let mut cut: Vec<CutTri> = Vec::new();
        for (s, m) in marks.iter().enumerate() {
            let mut at = [0usize; 3];
            for t in (0..touched[s].len() as u32).filter(|&t| touched[s][t as usize]) {
                let interior = run_at(&m.interior, &mut at[0], t, |x| x.0);
                let segs = run_at(&m.segs, &mut at[1], t, |x| x.0);
                let coplanar = run_at(&m.coplanar, &mut at[2], t, |x| x.0);
                cut.push(CutTri { side: s, t, interior, segs, coplanar });
            }
        }
        let parts: Vec<Result<Cut, BooleanError>> =
            cut.par_iter().map_init(Scratch::default, |sc, c| ctx[c.side].cut_triangle(sc, c)).collect();
        // Each side's list in triangle order, the two sides side by side; the first error in side,
        // then triangle order wins, and the merges come in that order, as one loop would give them.
        let n_cut0 = cut.iter().filter(|x| x.side == 0).count();
        let mut parts0 = parts;
        let parts1 = parts0.split_off(n_cut0);
        type Gathered = Result<(Vec<Sub>, Vec<(u32, u32, BooleanError)>), BooleanError>;
        let gather = |s: usize, parts: Vec<Result<Cut, BooleanError>>| -> Gathered {
            let mesh = ops.mesh[s];
            let mut all = Vec::with_capacity(mesh.triangles.len() + 4 * parts.len());
            let mut merges = Vec::new();
            let mut parts = parts.into_iter();
            for (t, tri) in mesh.triangles.iter().enumerate() {
                if !touched[s][t] {
                    // Unchanged, unless a merge renamed a corner.
                    let fresh = tri.iter().any(|&v| vid[s][v as usize] != vid_input[s][v as usize]);
                    all.push(Sub {
                        v: tri.map(|v| vid[s][v as usize]),
                        src: t as u32,
                        cut: 0,
                        coplanar: 0,
                        near_coplanar: 0,
                        twin: 0,
                        fresh,
                    });
                } else if let Some(p) = parts.next() {
                    match p? {
                        Cut::Subs(v) => all.extend(v),
                        Cut::Merge(p, q, e) => merges.push((p, q, e)),
                    }
                }
            }
            Ok((all, merges))
        };
        let (g0, g1) = rayon::join(|| gather(0, parts0), || gather(1, parts1));
        let ((all0, m0), (all1, m1)) = (g0?, g1?);
        let mut subs = [all0, all1];
        let mut merges = m0;
        merges.extend(m1);
        let Some((_, _, first)) = merges.first().cloned() else {
            mark_twins(&mut subs, &pts.on_both);
            // The names' points after the merges (usually none: then they are as numbered).
            let point = if alias.is_empty() { point } else { point.iter().map(|&x| resolve(&alias, x)).collect() };
            let names = PointNames { names: order, point, vertex: vid };
            return Ok(Subdivision { positions: pts.positions, on_both: pts.on_both, subs, names });
        };
        let (mut places, _) = Places::build(ops, pts.positions.len(), &vid, &marks);
        let at = (&mut pts.on_both[..], &pts.positions[..], merge_reach());
        let joined =
            join_all(ops, &vid, &mut alias, &mut places, &mut spread, at, merges.into_iter().map(|(p, q, _)| (p, q)));
        if !joined || attempt == 4 {
            return Err(first);
        }
        merge_points(&mut vid, &mut marks, &mut regions, &places, |x| resolve(&alias, x));
        attempt += 1;
    }
}

/// Sorts `v` by `cmp`, given that `v` is already grouped by `same` (runs of equal first keys, in
/// order) and that `cmp` orders by that key first: each run is sorted on its own. Falls back to a
/// sort of the whole when the runs are not in order. `cmp` is a total order, so the result is the
/// one any sort gives.
fn sort_runs<T: Send>(v: &mut [T], same: impl Fn(&T, &T) -> bool, cmp: impl Fn(&T, &T) -> std::cmp::Ordering + Sync) {
    let grouped = v.windows(2).all(|w| same(&w[0], &w[1]) || cmp(&w[0], &w[1]) == std::cmp::Ordering::Less);
    if !grouped {
        v.par_sort_unstable_by(cmp);
        return;
    }
    for run in v.chunk_by_mut(|x, y| same(x, y)) {
        run.sort_unstable_by(&cmp);
    }
}

/// Orders the points of every edge by their quantised parameter from the edge's lower vertex. Also
/// returns the points that crowd the edge's upper end (no quantum left before it) as merges into its
/// upper corner, `vid` giving the corners' point ids; and the pairs of neighbours on an edge whose
/// parameters quantise alike (one reference position in every triangle of the edge, before they are
/// spread a quantum apart), for [`places::alike_across_an_edge`].
fn edge_table(
    ops: &Operands,
    s: usize,
    marks: &[([u32; 2], u32)],
    pos: &[DVec3],
    vid: &[u32],
    spread: &FxMap<u32, Vec<u32>>,
) -> (EdgeTable, PointPairs, PointPairs) {
    // A point whose parameter quantises onto an end of its edge is that corner up to rounding, as
    // one pushed there below: it becomes the corner (seed 77 case 1197: A's vertex within rounding
    // of B's wall, A's edges from it crossing B's wall and rim within an ulp of it, one such point
    // snapped onto B's rim as a point of B's cap beside the vertex, which A's cap could not hold).
    // It keeps its clamped place in the table in case the merge is refused.
    let mut at_ends: PointPairs = Vec::new();
    let mut table: EdgeTable = marks
        .iter()
        .map(|&(e, id)| {
            let (a, b) = (ops.pos(s, e[0]), ops.pos(s, e[1]));
            let d = b - a;
            let t = (pos[id as usize] - a).dot(d) / d.dot(d);
            let steps = (t * QUANTUM).round();
            if steps <= 0.0 {
                at_ends.push((id, vid[e[0] as usize]));
            } else if steps >= QUANTUM {
                at_ends.push((id, vid[e[1] as usize]));
            }
            let q = (steps / QUANTUM).clamp(1.0 / QUANTUM, 1.0 - 1.0 / QUANTUM);
            (e, q, id)
        })
        .collect();
    // The order along an edge comes from the coordinates themselves (see `cmp_along`), not from the
    // computed parameter, which only places the points.
    // The marks come sorted by edge: only each edge's few points need ordering.
    sort_runs(
        &mut table,
        |x, y| x.0 == y.0,
        |x, y| {
            let (a, b) = (ops.pos(s, x.0[0]), ops.pos(s, x.0[1]));
            x.0.cmp(&y.0).then_with(|| cmp_along(a, b, pos[x.2 as usize], pos[y.2 as usize])).then(x.2.cmp(&y.2))
        },
    );
    // Distinct points whose parameters quantise alike (or out of order) are spread one quantum apart.
    // Those pushed onto the upper end are within a few quanta (2⁻⁵² of the edge) of its corner, and
    // on or within rounding of the edge: they are that corner up to rounding, and become it — the
    // named-point model's "names that round alike are one point", one quantum coarser.
    let mut merges = passed_by_merges(ops, s, &table, pos, spread);
    merges.extend(at_ends);
    let alike: Vec<(u32, u32)> =
        table.windows(2).filter(|w| w[0].0 == w[1].0 && w[0].1 == w[1].1).map(|w| (w[1].2, w[0].2)).collect();
    let mut keep = vec![true; table.len()];
    for i in 1..table.len() {
        if table[i].0 == table[i - 1].0 && table[i].1 <= table[i - 1].1 {
            table[i].1 = table[i - 1].1 + 1.0 / QUANTUM;
            if table[i].1 >= 1.0 {
                table[i].1 = table[i - 1].1;
                keep[i] = false;
                merges.push((table[i].2, vid[table[i].0[1] as usize]));
            }
        }
    }
    if !merges.is_empty() {
        let mut k = keep.iter();
        table.retain(|_| *k.next().unwrap_or(&true));
    }
    (table, merges, alike)
}

/// The points inside a triangle of side `s` (its marks `m`) that are `rounded` crossings within
/// rounding of one of its corners ([`super::untangle::within_reach`]), as merges into that corner's
/// point (`vid`). An input vertex or an exact crossing is a distinct point of the exact answer however
/// close, and stays.
fn rounded_near_corners(
    ops: &Operands,
    s: usize,
    m: &Marks,
    vid: &[u32],
    pos: &[DVec3],
    rounded: impl Fn(u32) -> bool,
) -> PointPairs {
    let mut out = Vec::new();
    for &(t, p) in &m.interior {
        for v in ops.tri(s, t) {
            let c = vid[v as usize];
            if c != p && super::untangle::within_reach(pos, p, c) && rounded(p) {
                out.push((p, c));
            }
        }
    }
    out
}

/// The surviving id of point `x`.
fn resolve(alias: &FxMap<u32, u32>, mut x: u32) -> u32 {
    while let Some(&y) = alias.get(&x) {
        x = y;
    }
    x
}

/// Merges (point, survivor) for the needles two edges make where they pass each other within
/// rounding: an edge of A crossing a B triangle at `p` and an edge of that triangle crossing the A
/// triangle at `q`, the pair's whole intersection the segment `p q`, shorter than the model's
/// resolution (`reach()`, asked only when there is such a pair). On coaxial revolved bodies whose
/// meridians were rounded apart by an ulp, the loops cross the meridians so: 1,984 such pairs on the
/// 2048-segment bench, whose slivers were 3,744 of the 44,704 triangles assembled (8%), every one
/// repaired away there. Assembling would collapse each such edge later (a needle of
/// `assemble::remove_caps`: into the lower id, unless both ends are exact, two distinct points of the
/// exact answer); merged before the marks are made, under the same rule, the point lies on both edges
/// (the meet of the two points' places) and no sub-ulp slivers are cut, labelled and repaired. The
/// marks are made right in their one pass (ids through the alias, the interior marks of a merged point
/// dropped) rather than by the general merges (`join`, then every mark renamed and the sides snapped
/// again), which on that bench took 4.5 ms for what this does in 0.8. Only points in one such pair
/// each: where needles chain, the general merges and repairs decide. `first_use` numbers the pairs'
/// hits as [`number_names`] does; `names` are the names before merges.
fn skew_needles(
    ops: &Operands,
    pairs: &[PairResult],
    first_use: &[u32],
    names: &PointNames,
    pos: &[DVec3],
    reach: impl Fn() -> f64,
) -> PointPairs {
    let crossed =
        |a: &Hit, b: &Hit| matches!((a.loc, b.loc), ([Loc::Edge(_), Loc::Interior], [Loc::Interior, Loc::Edge(_)]));
    let mut at = 0usize;
    let mut skew: PointPairs = Vec::new();
    for pr in pairs {
        let n = pr.hits.len();
        if let ([x, y], [[0, 1]], None) = (&pr.hits[..], &pr.segments[..], pr.coplanar) {
            if crossed(x, y) || crossed(y, x) {
                let [p, q] = [first_use[at], first_use[at + 1]].map(|n| names.point.get(n as usize).copied());
                if let (Some(p), Some(q)) = (p, q) {
                    if p != q {
                        skew.push((p.max(q), p.min(q)));
                    }
                }
            }
        }
        at += n;
    }
    if skew.is_empty() {
        return skew;
    }
    let r = reach();
    skew.retain(|&(p, q)| (pos[p as usize] - pos[q as usize]).abs().max_element() <= r);
    // Points in one pair only.
    let mut count: FxMap<u32, u8> = FxMap::with_capacity_and_hasher(2 * skew.len(), Default::default());
    for &(p, q) in &skew {
        for x in [p, q] {
            let c = count.entry(x).or_insert(0);
            *c = c.saturating_add(1);
        }
    }
    skew.retain(|(p, q)| count[p] == 1 && count[q] == 1);
    if skew.is_empty() {
        return skew;
    }
    // A point with another name (two names rounded alike, or onto an input vertex) may lie inside
    // another triangle too: left to the general merges.
    let exact = Exactness::new(ops, pos, names);
    skew.retain(|&(p, q)| exact.has_one_name(p) && exact.has_one_name(q));
    skew.into_par_iter().filter(|&(p, q)| !exact.both_exact(p, q)).collect()
}

/// [`join`] of each of `merges` in turn (a merge renames points, and later ones see the new names);
/// whether any was made.
fn join_all(
    ops: &Operands,
    vid: &[Vec<u32>; 2],
    alias: &mut FxMap<u32, u32>,
    places: &mut Places,
    spread: &mut FxMap<u32, Vec<u32>>,
    at: (&mut [bool], &[DVec3], f64),
    merges: impl IntoIterator<Item = (u32, u32)>,
) -> bool {
    let (on_both, pos, reach) = at;
    let mut joined = false;
    for (p, c) in merges {
        joined |= join(ops, vid, alias, places, spread, (&mut *on_both, pos, reach), p, c);
    }
    joined
}

/// Merges points `p` and `c` (and the input vertex their places meet at, if any) into one, placed on
/// each side where their places meet; `false` when they are one already or their places on a side do
/// not meet (they are far apart on that input: the merge is refused). The survivor is the input
/// vertex's point if there is one (an input vertex never moves), else `c`. `at` is the points'
/// `on_both` flags, their positions and the model's resolution: a merge is refused, too, where a
/// point it joins lies farther than that from the survivor. Places meet by topology alone, and along
/// a sliver of an operand (two long edges an ulp apart) a point placed on both edges meets them at
/// their common corner, however far away (a cube with a bore cut twice an ulp apart, then cut by a
/// sphere: a crossing near the bore went into the cube's corner, 0.6 away, and the result, closed
/// and valid, lost 0.02 of its volume).
#[allow(clippy::too_many_arguments)]
fn join(
    ops: &Operands,
    vid: &[Vec<u32>; 2],
    alias: &mut FxMap<u32, u32>,
    places: &mut Places,
    spread: &mut FxMap<u32, Vec<u32>>,
    at: (&mut [bool], &[DVec3], f64),
    p: u32,
    c: u32,
) -> bool {
    let (on_both, pos, near) = at;
    let (p, c) = (resolve(alias, p), resolve(alias, c));
    if p == c {
        return false;
    }
    let mut members = vec![c, p];
    let mut place: [Option<Held>; 2];
    let vertex_point = |place: &[Option<Held>; 2], s: usize| match place[s] {
        Some(Held::One(Feat::Vertex(v))) => Some(resolve(alias, vid[s][v as usize])),
        _ => None,
    };
    loop {
        place = [None, None];
        for (s, x) in place.iter_mut().enumerate() {
            for &m in &members {
                *x = match (*x, places.get(s, m)) {
                    (x, None) => x,
                    (None, y) => y,
                    (Some(Held::One(f)), Some(Held::One(g))) => match meet(ops, s, f, g) {
                        Some(h) => Some(Held::One(h)),
                        None => return false,
                    },
                    _ => return false,
                };
            }
        }
        // Meeting at an input vertex: the point is that vertex, which joins the cluster (and brings
        // its own places, checked on the next pass).
        let before = members.len();
        for s in 0..2 {
            if let Some(r) = vertex_point(&place, s) {
                if !members.contains(&r) {
                    members.push(r);
                }
            }
        }
        if members.len() == before {
            break;
        }
    }
    let survivor = vertex_point(&place, 0).or_else(|| vertex_point(&place, 1)).unwrap_or(c);
    let s = pos[survivor as usize];
    if members.iter().any(|&m| (pos[m as usize] - s).abs().max_element() > near) {
        return false;
    }
    let mut made_of = spread.remove(&survivor).unwrap_or_else(|| vec![survivor]);
    for &m in &members {
        if m != survivor {
            alias.insert(m, survivor);
            for s in 0..2 {
                places.set(s, m, None);
            }
            made_of.extend(spread.remove(&m).unwrap_or_else(|| vec![m]));
        }
    }
    spread.insert(survivor, made_of);
    for (s, &x) in place.iter().enumerate() {
        places.set(s, survivor, x);
    }
    on_both[survivor as usize] = true;
    true
}

/// A merged point sits at its survivor's position, which may lie along an edge beyond other points
/// of that edge that the merged names were, exactly, before or after: points on an edge keep their
/// order, so a point lying between the positions of the names a merged point was made of is that
/// point up to the same rounding, and joins it (seed 0xC0FFEE case 147: a name crowding an input
/// vertex on one side was merged into it, which moved it past a point one ulp away on the other side's
/// edge, and the two cuts leaving those points crossed). Returned as merges for every edge of `table`
/// where the spans (by [`cmp_along`]) of the positions of the points' names overlap.
fn passed_by_merges(
    ops: &Operands,
    s: usize,
    table: &EdgeTable,
    pos: &[DVec3],
    spread: &FxMap<u32, Vec<u32>>,
) -> Vec<(u32, u32)> {
    let mut merges = Vec::new();
    if spread.is_empty() {
        return merges;
    }
    for group in table.chunk_by(|x, y| x.0 == y.0) {
        if !group.iter().any(|x| spread.contains_key(&x.2)) {
            continue;
        }
        let (a, b) = (ops.pos(s, group[0].0[0]), ops.pos(s, group[0].0[1]));
        let along = |x: &DVec3, y: &DVec3| cmp_along(a, b, *x, *y);
        // Each point's span along the edge: (first, last, id).
        let mut spans: Vec<(DVec3, DVec3, u32)> = group
            .iter()
            .map(|&(_, _, id)| {
                let own = [id];
                let made_of = spread.get(&id).map_or(&own[..], |v| &v[..]);
                let first = made_of.iter().map(|&m| pos[m as usize]).min_by(along).unwrap_or(pos[id as usize]);
                let last = made_of.iter().map(|&m| pos[m as usize]).max_by(along).unwrap_or(pos[id as usize]);
                (first, last, id)
            })
            .collect();
        spans.sort_by(|x, y| along(&x.0, &y.0).then(x.2.cmp(&y.2)));
        let (mut rep, mut reach) = (spans[0].2, spans[0].1);
        for &(first, last, id) in &spans[1..] {
            if along(&first, &reach) != std::cmp::Ordering::Greater {
                // The merged point (the one with a span) survives, unless both have one.
                let (p, c) = if spread.contains_key(&id) && !spread.contains_key(&rep) { (rep, id) } else { (id, rep) };
                merges.push((p, c));
                rep = c;
                if along(&last, &reach) == std::cmp::Ordering::Greater {
                    reach = last;
                }
            } else {
                (rep, reach) = (id, last);
            }
        }
    }
    merges
}

/// Renames merged points (`resolve` gives a point's surviving id) in the corners and all marks of both
/// sides. Each point's place inside an edge or a triangle comes from `places` (one per point; a point
/// whose places conflict keeps them all), which drops what a merge made trivial: a point on an edge or
/// inside a triangle that is now an input vertex. A segment whose ends are now one point goes.
fn merge_points(
    vid: &mut [Vec<u32>; 2],
    marks: &mut [Marks; 2],
    regions: &mut [CoplanarRegion],
    places: &Places,
    resolve: impl Fn(u32) -> u32,
) {
    for s in 0..2 {
        for v in vid[s].iter_mut() {
            *v = resolve(*v);
        }
        let m = &mut marks[s];
        let (mut edge, mut interior, conflict) = places.marks(s);
        let in_conflict = |id: u32| conflict.binary_search(&id).is_ok();
        if !conflict.is_empty() {
            edge.extend(m.edge.iter().filter(|x| in_conflict(x.1)));
            interior.extend(m.interior.iter().filter(|x| in_conflict(x.1)));
        }
        m.edge = edge;
        m.interior = interior;
        m.segs = m
            .segs
            .iter()
            .map(|&(t, p, q)| (t, resolve(p), resolve(q)))
            .filter(|&(_, p, q)| p != q)
            .map(|(t, p, q)| (t, p.min(q), p.max(q)))
            .collect();
    }
    for r in regions.iter_mut() {
        for x in r.points.iter_mut() {
            *x = resolve(*x);
        }
        r.points.sort_unstable();
        r.points.dedup();
    }
}

/// Height `H` of the reference triangle (0, 0), (1, 0), (0, H) of a triangle with corners `p`: a power of
/// two near its aspect ratio, so that `H·t` is exact and spade sees well-shaped triangles.
fn reference_height(p: &[DVec3; 3]) -> f64 {
    let len = (p[1] - p[0]).length();
    let height = (p[1] - p[0]).cross(p[2] - p[0]).length() / len;
    let h = (height / len).log2().round().clamp(-40.0, 40.0).exp2();
    if h.is_finite() && h > 0.0 {
        h
    } else {
        1.0
    }
}

/// Where a point that is exactly inside a triangle goes in the triangle's reference coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Place {
    /// Its rounded barycentric coordinates put it strictly inside: there.
    Inside(DVec2),
    /// Its rounded coordinates put it on or beyond edge `k` (corner `k` → corner `k + 1`).
    Edge(u8),
}

/// The reference position of `x`, a point exactly inside the triangle with corners `p` (projected on the
/// axis plane where the triangle is widest, which keeps the barycentric coordinates of the plane).
///
/// A point exactly inside but within rounding of an edge (common: a vertex of one coaxial revolved body
/// lies a rounding off the meridian edge of the other) may round onto or beyond the edge. It is **not**
/// nudged by a fixed margin: a margin crosses any cut that lies between the point and the edge (two
/// names a few ulps apart, seed 0xC0FFEE case 147). It becomes a point *of that edge* instead, for both
/// triangles of the edge (see [`snap_to_edges`]): on the hull of a triangulation a point cannot cross
/// a constraint, and its own cuts leave from the edge in the order the edge's points have (by
/// coordinates, like every point on an edge). No tolerance: only where rounding already put it.
/// (Snapping within a resolution of 2⁻⁴⁶ was tried; it broke more cases than it fixed.)
///
/// What depends on the triangle alone (its projection, an exact `orient2d`, and its reference height)
/// is found once per triangle by [`Reference::of`]: a cut triangle holds a few interior points.
struct Reference {
    /// The axis the triangle is projected along.
    axis: usize,
    /// Its first corner, projected.
    q0: DVec2,
    /// Its edges from the first corner, projected.
    e: [DVec2; 2],
    /// `e[0] × e[1]`.
    det: f64,
    /// The reference height ([`reference_height`]).
    h: f64,
}

impl Reference {
    /// The reference of the triangle with corners `p`; `None` for a degenerate triangle.
    fn of(p: &[DVec3; 3]) -> Option<Reference> {
        let (axis, _) = projection_of(p)?;
        let q = p.map(|c| project(c, axis));
        let e = [q[1] - q[0], q[2] - q[0]];
        Some(Reference { axis, q0: q[0], e, det: e[0].perp_dot(e[1]), h: reference_height(p) })
    }

    /// Where `x`, exactly inside the triangle, goes (see above).
    fn place(&self, x: DVec3) -> Place {
        let ([e1, e2], det, h) = (self.e, self.det, self.h);
        let d = project(x, self.axis) - self.q0;
        let (l1, l2) = (d.perp_dot(e2) / det, e1.perp_dot(d) / det);
        let at = DVec2::new(l1, h * l2);
        let r = [DVec2::ZERO, DVec2::X, DVec2::new(0.0, h)];
        let outside: [bool; 3] =
            std::array::from_fn(|k| orient2d(r[k], r[(k + 1) % 3], at) != crate::geom::Sign::Positive);
        if !outside.iter().any(|&o| o) {
            return Place::Inside(at);
        }
        // The barycentric coordinate that vanishes on edge k: l2 on edge 0, l0 on edge 1, l1 on edge 2.
        // Beyond two edges (within rounding of a corner), the one it is farthest beyond.
        let bary = [l2, 1.0 - l1 - l2, l1];
        let k = (0..3).filter(|&k| outside[k]).min_by(|&i, &j| bary[i].total_cmp(&bary[j])).unwrap_or(0);
        Place::Edge(k as u8)
    }
}

/// Moves the interior points of side `s` that cannot be placed inside their triangle (see
/// [`Reference`]) to that edge: returned as edge marks, removed from `interior`. The neighbour
/// across the edge gets the point on its edge too, so the two stay watertight; only the combinatorics
/// change, never a coordinate. Distinct interior points of one triangle that place at one reference
/// position are one point up to rounding: returned as merges (the larger id into the smaller), the
/// later one's reference position also moved apart by an ulp, which stands where the merge is refused.
/// Also returns the reference positions of the points kept, aligned with `interior`.
#[allow(clippy::type_complexity)]
fn snap_to_edges(
    ops: &Operands,
    s: usize,
    interior: &mut Vec<(u32, u32)>,
    pos: &[DVec3],
) -> Result<(Vec<([u32; 2], u32)>, Vec<(u32, u32)>, Vec<DVec2>), BooleanError> {
    // `interior` comes sorted by triangle: each run's triangle referenced once.
    let places: Vec<Option<Place>> = interior
        .par_chunk_by(|x, y| x.0 == y.0)
        .flat_map_iter(|run| {
            let r = Reference::of(&ops.corners(s, run[0].0));
            run.iter().map(move |&(_, id)| r.as_ref().map(|r| r.place(pos[id as usize])))
        })
        .collect();
    let mut moved = Vec::new();
    let mut keep = Vec::with_capacity(interior.len());
    let mut at = Vec::with_capacity(interior.len());
    let mut placed: Vec<(u32, [u64; 2], u32, usize)> = Vec::new();
    for (&(t, id), place) in interior.iter().zip(places) {
        match place {
            Some(Place::Inside(x)) => {
                placed.push((t, [x.x.to_bits(), x.y.to_bits()], id, at.len()));
                keep.push((t, id));
                at.push(x);
            }
            Some(Place::Edge(k)) => {
                let tri = ops.tri(s, t);
                let (u, w) = (tri[k as usize], tri[(k as usize + 1) % 3]);
                moved.push(([u.min(w), u.max(w)], id));
            }
            None => {
                let op = if s == 0 { "A" } else { "B" };
                return Err(BooleanError::Internal(format!("triangle {t} of operand {op} is degenerate")));
            }
        }
    }
    *interior = keep;
    // `interior` comes sorted by triangle: only each triangle's few points need ordering.
    sort_runs(&mut placed, |x, y| x.0 == y.0, |x, y| x.cmp(y));
    let alike: Vec<[usize; 2]> = (1..placed.len())
        .filter(|&i| placed[i - 1].0 == placed[i].0 && placed[i - 1].1 == placed[i].1)
        .map(|i| [i - 1, i])
        .collect();
    let merges = alike.iter().map(|&[i, j]| (placed[j].2, placed[i].2)).collect();
    // Should a merge be refused (their places meet only far away: two edges of an ulp-wide sliver of
    // the other side, each crossing this triangle an ulp from the other), the two stay distinct
    // points, so each later one is moved apart in the reference plane ([`apart_in_reference`]).
    for &[i, j] in &alike {
        let (t, first, later) = (placed[j].0, placed[i].2, placed[j].2);
        let others: Vec<DVec2> = placed.iter().filter(|x| x.0 == t).map(|x| at[x.3]).collect();
        if let Some(r) = Reference::of(&ops.corners(s, t)) {
            if let Some(x) = apart_in_reference(&r, at[placed[j].3], pos[later as usize] - pos[first as usize], &others)
            {
                at[placed[j].3] = x;
            }
        }
    }
    Ok((moved, merges, at))
}

/// Reference position `x` of a point that placed where another did, moved by an ulp or a few toward
/// where it lies from that one in space (`d`, mapped into the reference plane by `r`), so that both
/// keep a place of their own: strictly inside the reference triangle and at none of `others`;
/// `None` if no such step is found. The moves only steer the triangulation of the cut triangle; no
/// coordinate of a point changes.
fn apart_in_reference(r: &Reference, x: DVec2, d: DVec3, others: &[DVec2]) -> Option<DVec2> {
    let ([e1, e2], det, h) = (r.e, r.det, r.h);
    let dp = project(d, r.axis);
    let dir = DVec2::new(dp.perp_dot(e2) / det, h * (e1.perp_dot(dp) / det));
    let step = |v: f64, toward: f64| if toward < 0.0 { v.next_down() } else { v.next_up() };
    let corners = [DVec2::ZERO, DVec2::X, DVec2::new(0.0, h)];
    let inside =
        |y: DVec2| (0..3).all(|k| orient2d(corners[k], corners[(k + 1) % 3], y) == crate::geom::Sign::Positive);
    let mut y = x;
    for _ in 0..4 {
        y = if dir.x.abs() >= dir.y.abs() {
            DVec2::new(step(y.x, dir.x), y.y)
        } else {
            DVec2::new(y.x, step(y.y, dir.y))
        };
        if !inside(y) {
            return None;
        }
        if !others.iter().any(|o| o.x.to_bits() == y.x.to_bits() && o.y.to_bits() == y.y.to_bits()) {
            return Some(y);
        }
    }
    None
}

/// True when `x` projects strictly inside triangle `o`, coplanar with triangle `p`, on the axis plane of
/// `p`'s projection (exact `orient2d` on the rounded `x`).
fn strictly_inside_projected(p: &[DVec3; 3], o: &[DVec3; 3], x: DVec3) -> bool {
    let Some((axis, _)) = projection_of(p) else {
        return false;
    };
    let q = o.map(|c| project(c, axis));
    let sign = orient2d(q[0], q[1], q[2]).as_i32();
    let y = project(x, axis);
    sign != 0 && (0..3).all(|k| orient2d(q[k], q[(k + 1) % 3], y).as_i32() == sign)
}

/// Everything one side's triangles need to be cut.
struct SideCtx<'a> {
    ops: &'a Operands<'a>,
    side: usize,
    vid: &'a [u32],
    marks: &'a Marks,
    edges: &'a EdgeTable,
    runs: &'a EdgeRuns,
    regions: &'a [CoplanarRegion],
    pts: &'a Points,
}

/// A triangle to cut: its side, its index, and the index ranges of its interior points, cut segments
/// and coplanar regions in the side's marks.
struct CutTri {
    side: usize,
    t: u32,
    interior: std::ops::Range<usize>,
    segs: std::ops::Range<usize>,
    coplanar: std::ops::Range<usize>,
}

/// Each point of an edge's chain (its run of the edge table, and whether the edge runs from its lower
/// vertex), in order from the edge's first corner, with its parameter from that corner: plain loops,
/// which a chain of filtered iterators is not (that extends one checked push at a time).
fn along(chain: (&[EdgePoint], bool), mut emit: impl FnMut(f64, u32)) {
    let (items, forward) = chain;
    if forward {
        items.iter().for_each(|x| emit(x.1, x.2));
    } else {
        items.iter().rev().for_each(|x| emit(1.0 - x.1, x.2));
    }
}

/// The run of items with key `t` in `v` (sorted by `key`), searched from `*at` on and `*at` moved
/// past it: for increasing `t`, one walk along `v` finds all the runs.
fn run_at<T>(v: &[T], at: &mut usize, t: u32, key: impl Fn(&T) -> u32) -> std::ops::Range<usize> {
    while *at < v.len() && key(&v[*at]) < t {
        *at += 1;
    }
    let lo = *at;
    while *at < v.len() && key(&v[*at]) == t {
        *at += 1;
    }
    lo..*at
}

/// The edges of an [`EdgeTable`] (sorted by edge), each once, grouped by lower vertex: an edge's
/// points by a search among the edges with points from its lower vertex (most often one or two),
/// not a binary search of the whole table, three per cut triangle.
struct EdgeRuns {
    /// Per edge, its upper vertex.
    upper: Vec<u32>,
    /// `starts[i]..starts[i + 1]` is the run of edge `i` in the table; one more entry than `upper`.
    starts: Vec<u32>,
    /// `by_lower[v]..by_lower[v + 1]`: the edges whose lower vertex is `v`; one more entry than the
    /// mesh has vertices.
    by_lower: Vec<u32>,
}

impl EdgeRuns {
    /// The runs of `table`, whose vertices are below `n_vertices`.
    fn of(table: &EdgeTable, n_vertices: usize) -> EdgeRuns {
        let (mut upper, mut starts) = (Vec::new(), Vec::new());
        let mut by_lower = vec![0u32; n_vertices + 1];
        let mut last = None;
        for (i, x) in table.iter().enumerate() {
            if last != Some(x.0) {
                last = Some(x.0);
                upper.push(x.0[1]);
                starts.push(i as u32);
                by_lower[x.0[0] as usize + 1] += 1;
            }
        }
        starts.push(table.len() as u32);
        for v in 0..n_vertices {
            by_lower[v + 1] += by_lower[v];
        }
        EdgeRuns { upper, starts, by_lower }
    }

    /// The index range in the table of the points on edge `u`–`w` (either order).
    fn run(&self, u: u32, w: u32) -> std::ops::Range<usize> {
        let (lo, hi) = (u.min(w) as usize, u.max(w));
        let Some(&[from, to]) = self.by_lower.get(lo..lo + 2) else {
            return 0..0;
        };
        // Sorted (the table is); most groups hold an edge or two, a fan's centre many.
        match self.upper[from as usize..to as usize].binary_search(&hi) {
            Ok(i) => {
                let i = from as usize + i;
                self.starts[i] as usize..self.starts[i + 1] as usize
            }
            Err(_) => 0..0,
        }
    }
}

impl SideCtx<'_> {
    fn internal(&self, t: u32, what: &str) -> BooleanError {
        let op = if self.side == 0 { "A" } else { "B" };
        BooleanError::Internal(format!("triangle {t} of operand {op}: {what}"))
    }

    /// The sub-triangles of input triangle `t`, built in `scratch` (one per rayon worker, so the
    /// triangulation and the lists keep their capacity from one triangle to the next).
    // Out of line: one call per cut triangle (the call costs nothing beside it), and profiles name it.
    #[inline(never)]
    fn cut_triangle(&self, scratch: &mut Scratch, c: &CutTri) -> Result<Cut, BooleanError> {
        let t = c.t;
        let tri = self.ops.tri(self.side, t);
        let corner = tri.map(|v| self.vid[v as usize]);
        // Points inside each edge k (corner k → corner k+1), as ranges of the sorted edge table, and
        // whether the edge runs from its lower vertex (the table's parameters are from that one).
        let chains: [(&[EdgePoint], bool); 3] = std::array::from_fn(|k| {
            let (u, w) = (tri[k], tri[(k + 1) % 3]);
            (&self.edges[self.runs.run(u, w)], u < w)
        });
        let interior = c.interior.clone();
        let segs = &self.marks.segs[c.segs.clone()];
        let cops = &self.marks.coplanar[c.coplanar.clone()];
        if interior.is_empty() && segs.is_empty() && cops.is_empty() && chains.iter().all(|c| c.0.is_empty()) {
            let sub = Sub { v: corner, src: t, cut: 0, coplanar: 0, near_coplanar: 0, twin: 0, fresh: true };
            return Ok(Cut::Subs(smallvec::smallvec![sub]));
        }
        let Scratch { cdt, points, id_of_handle, handle_of_id, chain_ids, cuts, lawson, at, inner, faces, face_cut } =
            scratch;
        let p = self.ops.corners(self.side, t);
        let h = reference_height(&p);
        points.clear();
        points.extend([(DVec2::ZERO, corner[0]), (DVec2::X, corner[1]), (DVec2::new(0.0, h), corner[2])]);
        // Each edge's points in order from corner k, at their parameter s from it.
        points.reserve(3 + chains.iter().map(|c| c.0.len()).sum::<usize>() + interior.len());
        along(chains[0], |s, id| points.push((DVec2::new(s, 0.0), id)));
        along(chains[1], |s, id| points.push((DVec2::new(1.0 - s, h * s), id)));
        along(chains[2], |s, id| points.push((DVec2::new(0.0, h * (1.0 - s)), id)));
        // Placed strictly inside by `snap_to_edges`, which moved every other point to its edge.
        let ids = self.marks.interior[interior.clone()].iter().map(|x| x.1);
        points.extend(self.marks.interior_at[interior].iter().copied().zip(ids));
        // Distinct names whose rounded coordinates coincide share one id (everywhere, so consistently):
        // the first occurrence (corners, then edges, then interior) places it.
        // How many of the kept points are on each edge: a later occurrence of an id goes, so the kept
        // ones stay in order (corners, each edge's chain along it, interior).
        let len = chains.map(|c| c.0.len());
        let mut n_edge = len;
        let mut corner_gone = false;
        // The class of point `j` before any removal: 0 a corner, 3 + k inside edge k, 6 inside.
        let class = |j: usize| -> u8 {
            match j.checked_sub(3) {
                None => 0,
                Some(e) if e < len[0] => 3,
                Some(e) if e < len[0] + len[1] => 4,
                Some(e) if e < len[0] + len[1] + len[2] => 5,
                Some(_) => 6,
            }
        };
        // A point inside two edges of this triangle (two names that rounded alike, each crossing one
        // edge of an ulp-wide sliver, whose merge into the edges' common corner was refused as too
        // far): it is kept on both, and the triangle is pinched there ([`SideCtx::spade_faces`]).
        let mut pinched = false;
        let mut classes: SmallVec<[u8; 32]> = SmallVec::new();
        // One pass compacting in place: the first `kept` points are the ones kept so far.
        let mut kept = 0usize;
        for j in 0..points.len() {
            let x = points[j];
            let c = class(j);
            let earlier = points[..kept].iter().any(|y| y.1 == x.1);
            let inside_edge = |c: u8| (3..6).contains(&c);
            let twice_on_edges = earlier
                && inside_edge(c)
                && (0..kept).all(|i| points[i].1 != x.1 || inside_edge(classes[i]) && classes[i] != c);
            if twice_on_edges {
                pinched = true;
                points[kept] = x;
                classes.push(c);
                kept += 1;
            } else if earlier {
                match c {
                    0 => corner_gone = true,
                    3..=5 => n_edge[usize::from(c - 3)] -= 1,
                    _ => {}
                }
            } else {
                points[kept] = x;
                classes.push(c);
                kept += 1;
            }
        }
        let none_removed = kept == points.len();
        points.truncate(kept);
        if points.len() < 3 {
            return Err(self.internal(t, "the triangle's points collapse"));
        }
        // Each edge as the full chain of ids from corner k to corner k+1.
        for (k, c) in chain_ids.iter_mut().enumerate() {
            c.clear();
            c.push(corner[k]);
            along(chains[k], |_, id| c.push(id));
            c.push(corner[(k + 1) % 3]);
        }
        // A cut along an edge is the chain of the edge's pieces between its ends.
        let on_edge = |chain_ids: &[Vec<u32>; 3], a: u32, b: u32| {
            (0..3).find_map(|k| {
                let c = &chain_ids[k];
                let i = c.iter().position(|&x| x == a)?;
                let j = c.iter().position(|&x| x == b)?;
                Some((k, i.min(j), i.max(j)))
            })
        };
        // The small triangulation of `lawson` (see there) where it applies: no coplanar overlay (whose
        // sub-triangles both sides should cut alike, as spade does), no corner repeated; spade else, and
        // wherever the small one refuses (a point on a cut, crossing cuts, two points at one position).
        faces.clear();
        face_cut.clear();
        // The ids are distinct now, and a handful: a scan finds one's index.
        let index = |id: u32| points.iter().position(|x| x.1 == id).map(|i| i as u32);
        // With no point removed, point indices stand for ids one to one, and the points of edge k
        // are the indices from `3 + start[k]` on, in order: a chain position is a little arithmetic,
        // and the cut flags come from the triangulation's own edge look-ups (`by_index`).
        let start = [0, len[0], len[0] + len[1]];
        let chain_pos = |i: usize, k: usize| -> Option<usize> {
            if i < 3 {
                return if i == k {
                    Some(0)
                } else if i == (k + 1) % 3 {
                    Some(len[k] + 1)
                } else {
                    None
                };
            }
            let e = i - 3;
            (e >= start[k] && e < start[k] + len[k]).then(|| e - start[k] + 1)
        };
        let at_pos = |k: usize, m: usize| -> u32 {
            if m == 0 {
                k as u32
            } else if m == len[k] + 1 {
                ((k + 1) % 3) as u32
            } else {
                (3 + start[k] + m - 1) as u32
            }
        };
        let by_index = cops.is_empty() && !corner_gone && !pinched && none_removed && {
            cuts.clear();
            inner.clear();
            let mut held = true;
            for &(_, a, b) in segs {
                let (Some(ia), Some(ib)) = (index(a), index(b)) else {
                    held = false;
                    break;
                };
                // As `on_edge`: the first edge whose chain holds both ends.
                let along = (0..3).find_map(|k| Some((k, chain_pos(ia as usize, k)?, chain_pos(ib as usize, k)?)));
                match along {
                    Some((k, i, j)) => cuts.extend((i.min(j)..i.max(j)).map(|m| [at_pos(k, m), at_pos(k, m + 1)])),
                    None => {
                        inner.push([ia, ib]);
                        cuts.push([ia, ib]);
                    }
                }
            }
            at.clear();
            at.extend(points.iter().map(|x| x.0));
            held && lawson.build(at, n_edge, inner)
        };
        if by_index {
            faces.extend(lawson.triangles().iter().map(|f| f.map(|i| points[i as usize].1)));
            // Each cut is an edge of the triangulation: flag it in the faces on either side.
            face_cut.resize(faces.len(), 0);
            for &[u, w] in cuts.iter() {
                for (p, q) in [(u, w), (w, u)] {
                    if let Some((f, k)) = lawson.face_of(p, q) {
                        face_cut[f] |= 1 << k;
                    }
                }
            }
        }
        let direct = by_index
            || cops.is_empty() && !corner_gone && !pinched && !none_removed && {
                cuts.clear();
                inner.clear();
                let mut held = true;
                for &(_, a, b) in segs {
                    if let Some((k, i, j)) = on_edge(chain_ids, a, b) {
                        for w in chain_ids[k][i..=j].windows(2) {
                            cuts.push([w[0].min(w[1]), w[0].max(w[1])]);
                        }
                        continue;
                    }
                    match (index(a), index(b)) {
                        (Some(x), Some(y)) => inner.push([x, y]),
                        _ => held = false,
                    }
                    cuts.push([a.min(b), a.max(b)]);
                }
                at.clear();
                at.extend(points.iter().map(|x| x.0));
                held && lawson.build(at, n_edge, inner)
            };
        if by_index {
        } else if direct {
            faces.extend(lawson.triangles().iter().map(|f| f.map(|i| points[i as usize].1)));
        } else {
            let sc = SpadeBufs { cdt, id_of_handle, handle_of_id };
            if let Some(merge) = self.spade_faces(t, sc, points, chain_ids, segs, cuts, faces, on_edge)? {
                return Ok(merge);
            }
        }
        if !by_index {
            // Cut flags by id. A handful of cuts (repeats harmless) is scanned; many (spade's crowded
            // triangles) sorted once.
            let many = cuts.len() > 16;
            if many {
                cuts.sort_unstable();
                cuts.dedup();
            }
            let on_cut = |e: [u32; 2]| if many { cuts.binary_search(&e).is_ok() } else { cuts.contains(&e) };
            face_cut.extend(faces.iter().map(|v| {
                (0..3).fold(0u8, |cut, k| {
                    let (u, w) = (v[k], v[(k + 1) % 3]);
                    cut | (on_cut([u.min(w), u.max(w)]) as u8) << k
                })
            }));
        }
        let regions = || cops.iter().map(|&(_, r)| &self.regions[r as usize]);
        let mut out = SubList::with_capacity(faces.len());
        for (&v, &cut) in faces.iter().zip(face_cut.iter()) {
            let (mut coplanar, mut near_coplanar) = (0, 0);
            if !cops.is_empty() {
                coplanar = regions().find(|r| v.iter().all(|id| r.points.binary_search(id).is_ok())).map_or(0, |r| {
                    if r.same {
                        1
                    } else {
                        2
                    }
                });
                let relation = |same: bool| {
                    v.iter().all(|id| regions().any(|r| r.same == same && r.points.binary_search(id).is_ok()))
                };
                // Or the centroid strictly inside the coplanar triangle of the other side: a
                // sub-triangle whose corner is a point rounding merged (or an input vertex an ulp outside
                // the overlay) still lies in the overlay, which its centroid shows unless it is a sliver.
                let centroid_in = |same: bool| {
                    let c = v.iter().map(|&id| self.pts.positions[id as usize]).sum::<DVec3>() / 3.0;
                    regions().filter(|r| r.same == same).any(|r| {
                        let o = self.ops.corners(1 - self.side, r.tri[1 - self.side]);
                        strictly_inside_projected(&p, &o, c)
                    })
                };
                near_coplanar = match (relation(true) || centroid_in(true), relation(false) || centroid_in(false)) {
                    (true, false) => 1,
                    (false, true) => 2,
                    _ => 0,
                };
            }
            out.push(Sub { v, src: t, cut, coplanar, near_coplanar, twin: 0, fresh: true });
        }
        Ok(Cut::Subs(out))
    }
}

impl SideCtx<'_> {
    /// Spade's constrained Delaunay triangulation of `points` with cuts `segs` into `faces` (point ids),
    /// the triangulation's edges on a cut into `cuts`: for the triangles [`Lawson`] does not take.
    /// `Some` merge when rounding made two cuts cross.
    #[allow(clippy::too_many_arguments)]
    fn spade_faces(
        &self,
        t: u32,
        sc: SpadeBufs,
        points: &[(DVec2, u32)],
        chain_ids: &[Vec<u32>; 3],
        segs: &[(u32, u32, u32)],
        cuts: &mut Vec<[u32; 2]>,
        faces: &mut Vec<[u32; 3]>,
        on_edge: impl Fn(&[Vec<u32>; 3], u32, u32) -> Option<(usize, usize, usize)>,
    ) -> Result<Option<Cut>, BooleanError> {
        let SpadeBufs { cdt, id_of_handle, handle_of_id } = sc;
        // Cleared, not rebuilt: `clear` keeps the capacity and resets the hint generator, so the
        // triangulation of these points is the one a fresh triangulation would build.
        cdt.clear();
        id_of_handle.clear();
        handle_of_id.clear();
        for &(x, id) in points.iter() {
            let hnd = cdt
                .insert(Point2::new(x.x, x.y))
                .map_err(|e| self.internal(t, &format!("spade rejected a point: {e:?}")))?;
            let i = hnd.index();
            if i < id_of_handle.len() {
                if id_of_handle[i] != id {
                    return Err(self.internal(t, "two intersection points round to one position"));
                }
                continue;
            }
            id_of_handle.push(id);
            handle_of_id.push((id, hnd, x));
        }
        handle_of_id.sort_unstable_by_key(|x| x.0);
        // A pinched point ([`SideCtx::cut_triangle`]) has a vertex on each of its two edges: a cut
        // from it leaves the one nearer the cut's other end.
        let handles = |id: u32| {
            let lo = handle_of_id.partition_point(|x| x.0 < id);
            let hi = handle_of_id.partition_point(|x| x.0 <= id);
            &handle_of_id[lo..hi]
        };
        let nearest = |a: u32, b: u32| {
            let mut best: Option<(f64, FixedVertexHandle, FixedVertexHandle)> = None;
            for &(_, ha, pa) in handles(a) {
                for &(_, hb, pb) in handles(b) {
                    let d = pa.distance_squared(pb);
                    if best.is_none_or(|x| d < x.0) {
                        best = Some((d, ha, hb));
                    }
                }
            }
            best.map(|x| (x.1, x.2))
        };
        cuts.clear();
        for &(_, a, b) in segs {
            if let Some((k, i, j)) = on_edge(chain_ids, a, b) {
                for w in chain_ids[k][i..=j].windows(2) {
                    cuts.push([w[0].min(w[1]), w[0].max(w[1])]);
                }
                continue;
            }
            let Some((ha, hb)) = nearest(a, b) else {
                return Err(self.internal(t, "a cut segment ends at a point the triangle does not hold"));
            };
            let added = cdt.try_add_constraint(ha, hb);
            if added.is_empty() {
                if cdt.exists_constraint(ha, hb) {
                    cuts.push([a, b]);
                    continue;
                }
                let error = self.internal(t, "rounding made two cut segments cross");
                return match crossing_merge(points, cuts, [a, b]) {
                    Some((p, q)) => Ok(Some(Cut::Merge(p, q, error))),
                    None => Err(error),
                };
            }
            for e in added {
                let e = cdt.directed_edge(e);
                let (u, w) = (id_of_handle[e.from().fix().index()], id_of_handle[e.to().fix().index()]);
                cuts.push([u.min(w), u.max(w)]);
            }
        }
        faces.clear();
        faces.extend(cdt.inner_faces().map(|f| f.vertices().map(|x| id_of_handle[x.fix().index()])));
        // At a pinched point the triangulation's triangles between its two vertices (and the corner
        // their edges share) have that point twice: the sliver there is shut, they bound nothing.
        faces.retain(|f| f[0] != f[1] && f[1] != f[2] && f[2] != f[0]);
        Ok(None)
    }
}

/// The spade part of [`Scratch`], lent to [`SideCtx::spade_faces`].
struct SpadeBufs<'a> {
    cdt: &'a mut ConstrainedDelaunayTriangulation<Point2<f64>>,
    id_of_handle: &'a mut Vec<u32>,
    handle_of_id: &'a mut Vec<(u32, FixedVertexHandle, DVec2)>,
}

/// The sub-triangles of one cut triangle: most have a handful, kept inline.
type SubList = SmallVec<[Sub; 8]>;

/// One rayon worker's buffers for [`SideCtx::cut_triangle`], reused from triangle to triangle: a cut
/// triangle holds a handful of points, and allocating a triangulation and a few lists for each was
/// most of its cost beyond spade's own work.
#[derive(Default)]
struct Scratch {
    cdt: ConstrainedDelaunayTriangulation<Point2<f64>>,
    /// The triangle's points at their reference positions, with their ids.
    points: Vec<(DVec2, u32)>,
    /// Point id of each spade vertex handle.
    id_of_handle: Vec<u32>,
    /// (id, handle, reference position), sorted by id (a pinched point has two).
    handle_of_id: Vec<(u32, FixedVertexHandle, DVec2)>,
    /// Each edge as the chain of ids from corner k to corner k+1.
    chain_ids: [Vec<u32>; 3],
    /// The triangulation's edges on a cut, as sorted id pairs.
    cuts: Vec<[u32; 2]>,
    /// The small triangulation tried first.
    lawson: Lawson,
    /// The points' reference positions, for it.
    at: Vec<DVec2>,
    /// The cuts not along an edge, as index pairs into `points`.
    inner: Vec<[u32; 2]>,
    /// The sub-triangles' corners (point ids), counter-clockwise.
    faces: Vec<[u32; 3]>,
    /// Per sub-triangle, bit k set when its edge k (corner k → k + 1) lies on a cut.
    face_cut: Vec<u8>,
}

/// Marks the sub-triangles that both sides have, with the same three corners: one triangle of both
/// surfaces by construction (the corners are shared named points), so it lies on the other surface
/// whatever a test point says. Outside coplanar overlays this happens only where merges of names
/// closer than rounding closed a sliver between two surfaces that pass within an ulp of each other
/// (seed 0xC0FFEE case 147: a wall of one body and the cap rim of the other); `classify` labels a patch
/// made only of such triangles by their relation.
fn mark_twins(subs: &mut [Vec<Sub>; 2], on_both: &[bool]) {
    // The corners rotated to start at the smallest, then whether the other two are in increasing order.
    // (A tuple, not an array, as the map's key: three words to hash, see `Points::by_coord`.)
    let key = |v: [u32; 3]| {
        let k = (0..3).min_by_key(|&k| v[k]).unwrap_or(0);
        let (a, b, c) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
        ((a, b.min(c), b.max(c)), b < c)
    };
    let candidate = |x: &Sub| x.fresh && x.v.iter().all(|&i| on_both[i as usize]);
    let of_a_keys: Vec<((u32, u32, u32), bool, usize)> = subs[0]
        .par_iter()
        .enumerate()
        .filter(|(_, x)| candidate(x))
        .map(|(i, x)| {
            let (k, order) = key(x.v);
            (k, order, i)
        })
        .collect();
    if of_a_keys.is_empty() {
        return;
    }
    // The first of A's sub-triangles with each key, as a map filled in order gives it.
    let mut of_a: FxMap<(u32, u32, u32), (bool, usize)> =
        FxMap::with_capacity_and_hasher(of_a_keys.len(), Default::default());
    for (k, order, i) in of_a_keys {
        of_a.entry(k).or_insert((order, i));
    }
    // B's lookups are independent: in parallel, collected in B's order.
    let of_a = &of_a;
    let pairs: Vec<(usize, usize, u8)> = subs[1]
        .par_iter()
        .enumerate()
        .filter(|(_, x)| candidate(x))
        .filter_map(|(j, x)| {
            let (k, order) = key(x.v);
            of_a.get(&k).map(|&(o, i)| (i, j, if o == order { 1 } else { 2 }))
        })
        .collect();
    for (i, j, t) in pairs {
        subs[0][i].twin = t;
        subs[1][j].twin = t;
    }
}

/// What cutting one triangle gives.
enum Cut {
    /// Its sub-triangles.
    Subs(SubList),
    /// Rounding made two of its cuts cross, which they cannot exactly (cuts on one triangle meet only
    /// at named points): the two ends nearest the crossing, one of each cut, are one point up to the
    /// rounding that inverted their order, and should merge (refused, like any merge, where their places
    /// do not meet; then the error is returned). Seed 0xC0FFEE case 147: a vertex of A a rounding off
    /// B's plane, the points where A's edges from it cross B within an ulp of it, and cuts from both
    /// to one edge of B's triangle, nearly parallel, an ulp apart.
    Merge(u32, u32, BooleanError),
}

/// The merge that resolves cut `seg` crossing one of `cuts` (ids at reference positions `points`):
/// the end of each nearer the crossing. `None` when no cut crosses it (spade refused for another
/// reason).
fn crossing_merge(points: &[(DVec2, u32)], cuts: &[[u32; 2]], seg: [u32; 2]) -> Option<(u32, u32)> {
    let at = |id: u32| points.iter().find(|x| x.1 == id).map(|x| x.0);
    let (a, b) = (at(seg[0])?, at(seg[1])?);
    let sign = |p: DVec2, q: DVec2, r: DVec2| orient2d(p, q, r).as_i32();
    cuts.iter().filter(|c| !c.iter().any(|x| seg.contains(x))).find_map(|&[c, d]| {
        let (pc, pd) = (at(c)?, at(d)?);
        let crosses = sign(a, b, pc) * sign(a, b, pd) < 0 && sign(pc, pd, a) * sign(pc, pd, b) < 0;
        if !crosses {
            return None;
        }
        // Parameters of the crossing along each cut (in rounded coordinates: they only choose ends).
        let (da, db) = ((pd - pc).perp_dot(a - pc), (pd - pc).perp_dot(b - pc));
        let (dc, dd) = ((b - a).perp_dot(pc - a), (b - a).perp_dot(pd - a));
        let s = da / (da - db);
        let r = dc / (dc - dd);
        Some((if s < 0.5 { seg[0] } else { seg[1] }, if r < 0.5 { c } else { d }))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boolean::intersect::Hit;
    use crate::mesh::test_shapes::{cube, random_point};

    #[test]
    fn edge_runs_and_walked_runs_find_what_a_filter_finds() {
        // A sorted edge table with gaps, repeats and both high and low vertex ids.
        let mut rng = crate::cases::SplitMix64::new(0x5EED_1234_ABCD_0001);
        let mut next = || rng.next_u64();
        let mut table: EdgeTable = (0..400)
            .map(|i| {
                let (a, b) = ((next() % 40) as u32, (next() % 40) as u32 + 40 * (i % 2));
                ([a.min(b), a.max(b)], (next() % 1000) as f64 / 1000.0, i)
            })
            .filter(|x| x.0[0] != x.0[1])
            .collect();
        table.push(([98, 99], 0.5, 9999));
        table.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
        let runs = EdgeRuns::of(&table, 100);
        let mut edges: Vec<[u32; 2]> = table.iter().map(|x| x.0).collect();
        // Absent ones too, with vertices up to the last and beyond the mesh's.
        edges.extend([[0, 1], [3, 79], [97, 99], [0, 99], [99, 150], [150, 200]]);
        for e in edges {
            let want: Vec<usize> = (0..table.len()).filter(|&i| table[i].0 == e).collect();
            for (u, w) in [(e[0], e[1]), (e[1], e[0])] {
                let got: Vec<usize> = runs.run(u, w).collect();
                assert_eq!(got, want, "edge {e:?}");
            }
        }
        // The walk in increasing key order, over keys present and absent.
        let keyed: Vec<(u32, u32)> = table.iter().map(|x| (x.0[0], x.2)).collect();
        let mut at = 0;
        for t in 0..45 {
            let want: Vec<usize> = (0..keyed.len()).filter(|&i| keyed[i].0 == t).collect();
            assert_eq!(run_at(&keyed, &mut at, t, |x| x.0).collect::<Vec<_>>(), want, "key {t}");
        }
    }

    #[test]
    fn along_gives_an_edges_points_from_its_first_corner() {
        let items: Vec<EdgePoint> = vec![([2, 5], 0.25, 7), ([2, 5], 0.5, 8), ([2, 5], 0.875, 9)];
        let (mut fwd, mut back) = (Vec::new(), Vec::new());
        along((&items, true), |s, id| fwd.push((s, id)));
        along((&items, false), |s, id| back.push((s, id)));
        assert_eq!(fwd, vec![(0.25, 7), (0.5, 8), (0.875, 9)]);
        assert_eq!(back, vec![(0.125, 9), (0.5, 8), (0.75, 7)]);
    }

    /// `cut_triangle` reuses one triangulation per worker: after `clear` it must build, face for face
    /// and corner for corner, what a fresh one builds (output order depends on it).
    #[test]
    fn a_cleared_triangulation_builds_what_a_fresh_one_does() {
        use spade::Triangulation as _;
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            // Multiples of 1/16: exact ties (cocircular and collinear points) are common.
            (seed >> 60) as f64 / 16.0
        };
        let build = |cdt: &mut ConstrainedDelaunayTriangulation<Point2<f64>>, pts: &[Point2<f64>]| {
            let handles: Vec<FixedVertexHandle> = pts.iter().map(|&p| cdt.insert(p).expect("insert")).collect();
            for w in handles.windows(2).skip(3).step_by(3) {
                if w[0] != w[1] {
                    cdt.try_add_constraint(w[0], w[1]);
                }
            }
            let faces: Vec<[usize; 3]> = cdt.inner_faces().map(|f| f.vertices().map(|v| v.fix().index())).collect();
            faces
        };
        let mut reused: ConstrainedDelaunayTriangulation<Point2<f64>> = ConstrainedDelaunayTriangulation::new();
        for case in 0..300 {
            // The reference triangle's corners, points on its edges and inside it.
            let h = 0.5;
            let mut pts = vec![Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(0.0, h)];
            for _ in 0..(case % 9) {
                let (s, k) = (next(), next());
                pts.push(match (k * 16.0) as u32 % 4 {
                    0 => Point2::new(s, 0.0),
                    1 => Point2::new(1.0 - s, h * s),
                    2 => Point2::new(0.0, h * s),
                    _ => Point2::new(s * 0.5, h * next() * 0.5),
                });
            }
            reused.clear();
            let mut fresh = ConstrainedDelaunayTriangulation::new();
            assert_eq!(build(&mut reused, &pts), build(&mut fresh, &pts), "case {case}: {pts:?}");
        }
    }

    #[test]
    fn ids_of_numbers_points_as_one_id_each_does() {
        // Keyed vertices, a vertex of its own, then points repeating those, each other, −0 for +0.
        let fresh = || {
            let mut pts = Points { positions: Vec::new(), on_both: Vec::new(), by_coord: FxMap::default() };
            pts.id(DVec3::new(1.0, 2.0, 3.0));
            pts.apart(DVec3::new(4.0, 5.0, 6.0));
            pts.id(DVec3::new(0.0, 1.0, 0.0));
            pts
        };
        let mut seed = 11u64;
        let mut ps: Vec<DVec3> = (0..400).map(|_| (random_point(&mut seed, 2.0) * 2.0).round()).collect();
        ps.extend([DVec3::new(1.0, 2.0, 3.0), DVec3::new(4.0, 5.0, 6.0), DVec3::new(-0.0, 1.0, -0.0)]);
        ps.rotate_right(200);
        let (mut one, mut all) = (fresh(), fresh());
        let want: Vec<u32> = ps.iter().map(|&p| one.id(p)).collect();
        assert_eq!(all.ids_of(&ps), want);
        assert_eq!(all.positions, one.positions);
        assert_eq!(all.on_both, one.on_both);
        // The case holds repeats enough to test (the three points held before, and many of the draws).
        let new = one.positions.len() - 3;
        assert!(new + 50 < ps.len(), "only {} of {} repeat", ps.len() - new, ps.len());
    }

    #[test]
    fn names_are_numbered_by_first_use() {
        let hit = |name: Name| Hit { name, loc: [Loc::Interior, Loc::Interior] };
        let pair = |names: &[Name]| PairResult {
            tri: [0, 0],
            hits: names.iter().map(|&n| hit(n)).collect(),
            segments: SmallVec::new(),
            coplanar: None,
        };
        let (x, y) = (Name::EdgeTri { side: 0, e: [1, 2], t: 3 }, Name::EdgeTri { side: 1, e: [1, 2], t: 3 });
        let (z, v) = (Name::EdgeEdge { ea: [1, 2], eb: [3, 4] }, Name::Vertex { side: 0, v: 7 });
        let pairs = [pair(&[y, x]), pair(&[v, z]), pair(&[x, y]), pair(&[z])];
        let (number, order) = number_names(&pairs);
        assert_eq!(number, vec![0, 1, u32::MAX, 2, 1, 0, 2]);
        assert_eq!(order, vec![y, x, z]);
    }

    #[test]
    fn sorting_marks_by_their_first_key_is_a_plain_sort() {
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut next = |m: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % m) as u32
        };
        // Few keys (counting pass) and far more keys than marks (comparison sort).
        for range in [50u64, 1 << 30] {
            let v: Vec<(u32, u32, u32)> = (0..3000).map(|_| (next(range), next(7), next(3))).collect();
            let mut expect = v.clone();
            expect.sort_unstable();
            let mut got = v.clone();
            sort_by_first_key(&mut got, |x| x.0);
            assert_eq!(got, expect);
            // Sorting within runs of equal first keys, once grouped (and the whole when not).
            let by_rev =
                |x: &(u32, u32, u32), y: &(u32, u32, u32)| x.0.cmp(&y.0).then(y.1.cmp(&x.1)).then(x.2.cmp(&y.2));
            let mut expect2 = v.clone();
            expect2.sort_by(by_rev);
            let mut grouped = got.clone();
            sort_runs(&mut grouped, |x, y| x.0 == y.0, by_rev);
            assert_eq!(grouped, expect2);
            let mut ungrouped = v.clone();
            sort_runs(&mut ungrouped, |x, y| x.0 == y.0, by_rev);
            assert_eq!(ungrouped, expect2);
        }
    }

    #[test]
    fn points_rounding_onto_an_edge_are_placed_on_it() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::new(0.0, 0.5, 0.0)];
        assert_eq!(reference_height(&p), 0.5);
        let place = |x| Reference::of(&p).map(|r| r.place(x));
        assert_eq!(place(DVec3::new(0.25, 0.25, 0.0)), Some(Place::Inside(DVec2::new(0.25, 0.25))));
        // On the line of edge 0 (y = 0), of edge 2 (x = 0), beyond edge 1 by a rounding, near corner 1.
        assert_eq!(place(DVec3::new(0.5, 0.0, 0.0)), Some(Place::Edge(0)));
        assert_eq!(place(DVec3::new(-1e-300, 0.2, 0.0)), Some(Place::Edge(2)));
        assert_eq!(place(DVec3::new(0.5, 0.25 + 1e-17, 0.0)), Some(Place::Edge(1)));
        assert_eq!(place(DVec3::new(1.0, -1e-20, 0.0)), Some(Place::Edge(0)));
        // A tiny but representable distance inside stays where it is: no margin.
        assert_eq!(place(DVec3::new(0.5, 1e-30, 0.0)), Some(Place::Inside(DVec2::new(0.5, 0.5 * (2e-30)))));
    }

    #[test]
    fn interior_points_are_placed_triangle_by_triangle_as_one_by_one() {
        let m = cube(1.0);
        let ops = Operands { mesh: [&m, &m] };
        let mut rng = crate::cases::SplitMix64::new(0xABCD_EF01_2345_6789);
        let mut next = || rng.unit();
        // Runs of points inside triangles 0, 3, 4 and 11: strictly inside, and on an edge's line.
        let (mut pos, mut interior) = (Vec::new(), Vec::new());
        for t in [0u32, 3, 4, 11] {
            let p = ops.corners(0, t);
            for k in 0..5 {
                let (a, b) = if k == 4 { (next(), 0.0) } else { (next() * 0.5, next() * 0.5) };
                interior.push((t, pos.len() as u32));
                pos.push(p[0] + (p[1] - p[0]) * a + (p[2] - p[0]) * b);
            }
        }
        let marks = interior.clone();
        let (moved, _, at) = snap_to_edges(&ops, 0, &mut interior, &pos).expect("no degenerate triangle");
        let (mut want_moved, mut want_kept, mut want_at) = (Vec::new(), Vec::new(), Vec::new());
        for &(t, id) in &marks {
            match Reference::of(&ops.corners(0, t)).map(|r| r.place(pos[id as usize])) {
                Some(Place::Inside(x)) => {
                    want_kept.push((t, id));
                    want_at.push(x);
                }
                Some(Place::Edge(k)) => {
                    let tri = ops.tri(0, t);
                    let (u, w) = (tri[k as usize], tri[(k as usize + 1) % 3]);
                    want_moved.push(([u.min(w), u.max(w)], id));
                }
                None => panic!("degenerate"),
            }
        }
        assert_eq!((moved, interior, at), (want_moved.clone(), want_kept, want_at));
        assert_eq!(want_moved.len(), 4, "one point on an edge per triangle");
    }

    #[test]
    fn edge_parameters_are_quantised_and_spread() {
        let m = cube(1.0);
        let ops = Operands { mesh: [&m, &m] };
        // Three points on edge 0–1 of the cube (x from 0 to 1), two of them closer than a quantum.
        let pos = vec![DVec3::new(0.5, 0.0, 0.0), DVec3::new(0.5 + 1e-17, 0.0, 0.0), DVec3::new(0.25, 0.0, 0.0)];
        let marks = vec![([0, 1], 0), ([0, 1], 1), ([0, 1], 2)];
        let vid: Vec<u32> = (0..m.positions.len() as u32).collect();
        let (table, merges, alike) = edge_table(&ops, 0, &marks, &pos, &vid, &FxMap::default());
        assert!(merges.is_empty());
        // The two closer than a quantum share one reference position before they are spread.
        assert_eq!(alike, vec![(1, 0)]);
        let ids: Vec<u32> = table.iter().map(|x| x.2).collect();
        assert_eq!(ids, vec![2, 0, 1]);
        assert!(table.windows(2).all(|w| w[0].1 < w[1].1));
        for x in &table {
            // Multiples of 2^-52: 1 − t is exact.
            assert_eq!((x.1 * QUANTUM).fract(), 0.0);
            assert_eq!(1.0 - (1.0 - x.1), x.1);
        }
    }

    #[test]
    fn a_point_a_merge_moved_past_on_an_edge_joins_it() {
        let m = cube(1.0);
        let ops = Operands { mesh: [&m, &m] };
        let e = f64::EPSILON;
        // Point 0 was merged from names at 0.5 and 0.5 + 4ε (id 2) on edge 0–1 (x from 0 to 1); point 1
        // at 0.5 + 2ε lies between them, point 3 far from both.
        let x = |v: f64| DVec3::new(v, 0.0, 0.0);
        let pos = vec![x(0.5), x(0.5 + 2.0 * e), x(0.5 + 4.0 * e), x(0.75)];
        let table: EdgeTable = vec![([0, 1], 0.5, 0), ([0, 1], 0.5 + 1.0 / QUANTUM, 1), ([0, 1], 0.75, 3)];
        let mut spread = FxMap::default();
        assert!(passed_by_merges(&ops, 0, &table, &pos, &spread).is_empty());
        spread.insert(0, vec![0, 2]);
        assert_eq!(passed_by_merges(&ops, 0, &table, &pos, &spread), vec![(1, 0)]);
    }

    #[test]
    fn crossing_cuts_merge_their_ends_nearest_the_crossing() {
        // Cut 10–11 runs along y = 0.5; cut 12–13 crosses it near 10 and 12; 10–14 shares an end.
        let points = vec![
            (DVec2::new(0.0, 0.5), 10),
            (DVec2::new(1.0, 0.5), 11),
            (DVec2::new(0.01, 0.4), 12),
            (DVec2::new(0.02, 1.0), 13),
            (DVec2::new(0.0, 1.0), 14),
        ];
        assert_eq!(crossing_merge(&points, &[[10, 14], [12, 13]], [10, 11]), Some((10, 12)));
        assert_eq!(crossing_merge(&points, &[[13, 12]], [11, 10]), Some((10, 12)));
        // Only touching or apart: nothing to merge.
        assert_eq!(crossing_merge(&points, &[[10, 14], [13, 14]], [10, 11]), None);
    }

    #[test]
    fn sub_triangles_on_both_sides_are_twins_by_their_corners() {
        let sub = |v: [u32; 3], fresh: bool| Sub { v, src: 0, cut: 0, coplanar: 0, near_coplanar: 0, twin: 0, fresh };
        // A holds 0-1-2 and 2-3-4; B holds 1-2-0 (the same, rotated), 4-3-2 (flipped), 0-2-4 (no twin) and
        // an untouched 2-3-4 (input triangles passed through are not twins: they were never cut).
        let mut subs = [
            vec![sub([0, 1, 2], true), sub([2, 3, 4], true)],
            vec![sub([1, 2, 0], true), sub([4, 3, 2], true), sub([0, 2, 4], true), sub([2, 3, 4], false)],
        ];
        mark_twins(&mut subs, &[true; 5]);
        assert_eq!(subs[0].iter().map(|x| x.twin).collect::<Vec<_>>(), vec![1, 2]);
        assert_eq!(subs[1].iter().map(|x| x.twin).collect::<Vec<_>>(), vec![1, 2, 0, 0]);
        // A corner on one surface only: not a twin.
        let mut subs = [vec![sub([0, 1, 2], true)], vec![sub([1, 2, 0], true)]];
        mark_twins(&mut subs, &[true, false, true]);
        assert_eq!((subs[0][0].twin, subs[1][0].twin), (0, 0));
    }

    #[test]
    fn only_vertices_near_the_other_side_are_keyed_by_coordinates() {
        let m = cube(1.0);
        let ops = Operands { mesh: [&m, &m] };
        let (all, none) = (vec![true; m.positions.len()], vec![false; m.positions.len()]);
        // Near: an A and a B vertex at one position are one vertex.
        let keyed = subdivide(&ops, &[], [&all, &all], false).expect("subdivide");
        assert_eq!(keyed.positions.len(), 8);
        assert_eq!(
            keyed.subs[0].iter().map(|s| s.v).collect::<Vec<_>>(),
            keyed.subs[1].iter().map(|s| s.v).collect::<Vec<_>>()
        );
        // Far (the broadphase found no pair near them): each is a vertex of its own, unhashed.
        let apart = subdivide(&ops, &[], [&none, &all], false).expect("subdivide");
        assert_eq!(apart.positions.len(), 16);
        assert!(apart.subs[0].iter().flat_map(|s| s.v).all(|v| v < 8));
        assert!(apart.subs[1].iter().flat_map(|s| s.v).all(|v| v >= 8));
    }

    #[test]
    fn untouched_triangles_pass_through() {
        let m = cube(1.0);
        let ops = Operands { mesh: [&m, &m] };
        let sub = subdivide(&ops, &[], [&[], &[]], false).expect("subdivide");
        assert_eq!(sub.subs[0].len(), 12);
        assert!(sub.subs[0].iter().all(|s| s.cut == 0 && s.coplanar == 0));
        assert!(sub.on_both.iter().all(|&x| !x));
    }
}
