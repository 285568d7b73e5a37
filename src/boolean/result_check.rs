//! The exact self-intersection check of a boolean result, local to what the kernel made.
//!
//! A self-intersection can only involve a *fresh* triangle (cut, re-triangulated or repaired): every
//! other triangle is an input triangle passed through unchanged, and two of those meet only if the
//! inputs intersect themselves (not checked up front, see [`super::boolean`]) or if they intersect
//! each other — but then both were cut. So every pair of a fresh triangle and any result triangle
//! whose boxes overlap is decided, exactly: a hit is a kernel bug, returned as an error naming the
//! two result triangles, never as a mesh.
//!
//! Nothing is skipped, and the cost follows the number of pairs whose bounds overlap: a
//! bounding-volume hierarchy over the result triangles near a fresh one is joined with itself,
//! pruned where neither side holds a fresh triangle. The bounds are boxes plus extents along
//! fourteen directions around +Y ([`AROUND`]): the long meridian slivers of revolved bodies (cut cap
//! fans, cones) have boxes overlapping hundreds of neighbours, thin bounds only a few. A crowd of
//! triangles at one point (a cap fan at the axis) costs its pairs, each decided in a few
//! float-filtered `orient2d` when the two share an edge or a vertex — but culled about a common axis,
//! two triangles of one fan centre whose arcs about it are apart meet only there, properly, and are
//! never paired ([`super::hub`]).
//!
//! The decision is [`triangles_meet_improperly`], behind exact shortcuts that only ever prove a pair
//! proper ([`proven_proper`]). Fixed directions cannot part a cone sliver from the cap slivers a
//! few wedges away where it hangs over their annulus at a ring (on the 2048-segment coaxial
//! revolve, a million of the 1.4 million pairs whose bounds overlap share no vertex), but each
//! triangle's own normal and edge normals can: four such axes per triangle ([`Axes`]), computed
//! once, prove 99% of those pairs apart in a few float dot products with a proven rounding bound;
//! the axes of a leaf's first triangle, with the extents of all its triangles, likewise skip a
//! whole leaf pair (neighbouring slivers of one strip share their directions).
//! A pair sharing one vertex is proper when one triangle's other corners lie strictly on one side
//! of the other's plane ([`beyond_plane`], a float filter): that took the exact test from 50k
//! pairs to 4k there.
//!
//! Most pairs whose bounds overlap are neighbours sharing a vertex (264k of 342k on the 2048-segment
//! coaxial revolve, every vertex of its result a proven star; of the 78k sharing none, 55k have
//! overlapping boxes, and the axes prove each apart, none reaching the exact test). They are settled
//! once per vertex from the mesh's adjacency instead: a vertex whose fan is a proven star
//! ([`fan_is_star`]: one cycle of wedges, one orientation, winding once in a parallel projection)
//! excuses every pair through it, in a few integer compares per pair ([`Tag::excused`]).
//!
//! When the operands share an axis, the pairs come from the same cylindrical culling as the
//! broadphase's instead of the hierarchy ([`super::frame`], exact bounds without margin): on the
//! 2048-segment coaxial revolve, 342k pairs of bounds instead of 2.8M leaf-bound tests. Each is
//! decided inside that sweep ([`super::frame::CylSweep::pairs`]), none stored, and the axes are made
//! only for the triangles of a pair that shares no vertex (28k of 41k there). Within a column the
//! sweep pairs only pieces of which one starts there (the 127k pairs of two pieces both continuing
//! from an earlier column are never visited), and the star test runs once per pair, on its tags.

use std::sync::OnceLock;

use glam::{DVec2, DVec3, Vec3};
use rayon::prelude::*;

use super::broadphase::{f32_above, f32_below};
use super::error::BooleanError;
use super::frame::{reach, CylBounds, CylSweep, Frame};
use crate::geom::{orient2d, orient3d, orient3d_fast, orient3d_filtered, Aabb, Sign};
use crate::mesh::{triangles_meet_improperly, Mesh};

/// Triangles per leaf of the hierarchy.
const LEAF: usize = 8;

/// Fans of at most this many triangles are projected along the bisector of their two normals
/// furthest apart, found over all pairs ([`fan_is_star`]).
const FAN_PAIRS: usize = 16;

/// Groups of fresh triangles whose boxes select the result triangles near them.
const COVER: usize = 32;

/// Node pairs to reach before the traversal is split over threads.
const TASKS: usize = 256;

/// Checks that no fresh triangle of `m` (`fresh[t]`) meets any triangle of `m` other than along the
/// positions they share (the contact rules of [`triangles_meet_improperly`]).
///
/// With `axis` (the operands' common axis, [`super::frame::common_axis_and_hubs`]) the pairs come from culling
/// about it ([`coaxial_hits`]), else (or when that culling would not pay) from the hierarchy.
pub(crate) fn check_fresh_triangles(m: &Mesh, fresh: &[bool], axis: Option<&Frame>) -> Result<(), BooleanError> {
    match first_crossing(m, fresh, axis) {
        Some((a, b)) => Err(crossing_error(a, b)),
        None => Ok(()),
    }
}

/// The error for triangles `a` and `b` of a result meeting improperly: a kernel bug.
pub(crate) fn crossing_error(a: u32, b: u32) -> BooleanError {
    BooleanError::Internal(format!("the result intersects itself: triangles {a} and {b}"))
}

/// The least pair of triangles of `m` that meet improperly, one of them fresh ([`check_fresh_triangles`]).
pub(crate) fn first_crossing(m: &Mesh, fresh: &[bool], axis: Option<&Frame>) -> Option<(u32, u32)> {
    crossings(m, fresh, axis).first().copied()
}

/// Every pair of triangles of `m` that meet improperly, one of them fresh, each once as (lower,
/// higher), in order ([`check_fresh_triangles`]). Finding them all costs what finding the least
/// does: a valid result has none, and the check visits every pair either way.
pub(crate) fn crossings(m: &Mesh, fresh: &[bool], axis: Option<&Frame>) -> Vec<(u32, u32)> {
    let corners = |t: u32| m.triangles[t as usize].map(|v| m.positions[v as usize]);
    let box_of = |t: u32| Aabb::from_points(corners(t));
    // Only triangles that can meet a fresh one take part: one hierarchy over them, joined with itself,
    // pruned where neither side holds a fresh triangle. "Can meet" is a box overlapping one of the
    // boxes of up to `COVER` groups of nearby fresh triangles (the top of a hierarchy over them):
    // where the fresh triangles follow a long intersection curve, its one box holds far more.
    // When most triangles are fresh (every one on the 2048-segment coaxial revolve) few could be left
    // out, and the cover's serial median splits cost more than they save: all take part (a superset
    // of those that can meet a fresh one is all the pairs below need).
    let all = m.triangles.len() as u32;
    let new: Vec<u32> = (0..all).filter(|&t| fresh[t as usize]).collect();
    let near: Vec<u32> = if 2 * new.len() >= all as usize {
        (0..all).collect()
    } else {
        let new_boxes: Vec<Aabb> = new.iter().map(|&t| box_of(t)).collect();
        let cover = cover_boxes(&new_boxes, COVER);
        (0..all)
            .into_par_iter()
            .filter(|&t| {
                fresh[t as usize] || {
                    let b = box_of(t);
                    cover.iter().any(|c| c.overlaps(&b))
                }
            })
            .collect()
    };
    let (found, star) = match axis {
        Some(f) => coaxial_hits(m, fresh, &near, f),
        None => (None, star_vertices(m, fresh)),
    };
    let mut found = match found {
        Some(found) => found,
        None => hierarchy_hits(m, fresh, &near, &star),
    };
    found.sort_unstable();
    found.dedup();
    found
}

/// The pairs of triangles of `m` that meet improperly, one of them fresh, both in `near` (the
/// triangles that can meet a fresh one), from the pairs whose cylindrical bounds about `f` may meet
/// ([`super::frame::CylSweep`], exact bounds: a superset of the pairs that meet); `None` when that
/// culling would not pay. With it, the star vertices ([`star_vertices`]), made alongside the culling's
/// plan of columns (whose serial pass would leave a thread idle).
fn coaxial_hits(m: &Mesh, fresh: &[bool], near: &[u32], f: &Frame) -> (Option<Vec<(u32, u32)>>, Vec<bool>) {
    // One bound on every coordinate, for the bounds and the axes' rounding (the corners of `near` are
    // among the positions).
    let reach = reach(&m.positions);
    // Two triangles of one of the result's fan centres that meet only there are proper: the culling
    // need not pair them ([`super::hub`]).
    let hubs = super::hub::own(m, f, reach);
    let bounds = CylBounds::of(f, &m.positions, near.par_iter().map(|&t| m.triangles[t as usize]), 0.0, reach, &hubs);
    // The corners and boxes are read from the mesh where a pair needs them, not kept per triangle:
    // two arrays (72 and 48 bytes a triangle) the size of the check's columns were a third of its
    // memory, nearly all of it page faults to fill, for a few loads per pair.
    let (sweep, star) = rayon::join(|| CylSweep::new(&bounds, None), || star_vertices(m, fresh));
    let Some(sweep) = sweep else {
        return (None, star);
    };
    let tag = |i: u32| {
        let t = near[i as usize] as usize;
        Tag::of(m.triangles[t], fresh[t], &star)
    };
    let err = Axes::rounding(reach);
    // The axes only serve pairs that share no vertex (a minority of the triangles take part in one):
    // each is made once, when first asked for, the same whichever thread asks.
    let axes: Vec<OnceLock<Axes>> = (0..near.len()).into_par_iter().map(|_| OnceLock::new()).collect();
    let axes_of = |i: usize, c: &[DVec3; 3]| axes[i].get_or_init(|| Axes::of(c, err));
    // Each pair is decided inside the sweep: only the pairs that meet improperly are kept (none, in a
    // valid result), so the hundreds of thousands of excused ones are never stored. Most are excused
    // by a shared star (264k of 342k on the 2048-segment coaxial revolve): that test runs first, on
    // the tags in the sweep's slots ([`Tag::excused`]), so those pairs never read the mesh by id, in
    // the sweep's order (random in memory); the sweep asks it of the pairs found apart from the
    // columns on their tags by id.
    let hits = sweep.pairs_tagged(
        |a: &Tag, b: &Tag| !a.excused(b),
        |_, i| tag(i),
        |i, j| {
            let (i, j) = (i as usize, j as usize);
            let (t, u) = (near[i] as usize, near[j] as usize);
            let (ct, cu) = (m.corners(t), m.corners(u));
            Aabb::from_points(ct).overlaps(&Aabb::from_points(cu))
                && !proven_proper(&m.triangles[t], &ct, &m.triangles[u], &cu, || {
                    axes_of(i, &ct).separate(&cu, err) || axes_of(j, &cu).separate(&ct, err)
                })
                && triangles_meet_improperly(&ct, &cu)
        },
    );
    let found = hits
        .iter()
        .map(|&(i, j)| {
            let (t, u) = (near[i as usize], near[j as usize]);
            (t.min(u), t.max(u))
        })
        .collect();
    (Some(found), star)
}

/// What the first test of a pair reads of a triangle, carried in the culling's slots
/// ([`CylSweep::pairs_tagged`]): its corners' ids, which of them are stars ([`star_vertices`]) and
/// whether it is fresh.
#[derive(Clone, Copy, Default)]
struct Tag {
    ids: [u32; 3],
    /// Bit `k` set when corner `k` is a star.
    stars: u8,
    fresh: bool,
}

impl Tag {
    /// The tag of the triangle with corners `ids`, `star` per vertex as [`star_vertices`] gives it.
    fn of(ids: [u32; 3], fresh: bool, star: &[bool]) -> Tag {
        Tag { ids, stars: star_bits(&ids, star), fresh }
    }

    /// Whether the pair of this triangle and `o` needs no test: neither is fresh, or they share a
    /// vertex whose fan is a proven star, so they meet properly, at that vertex or along an edge
    /// they share. Without a branch or a load: this runs on every pair of the culling
    /// (342k on the 2048-segment coaxial revolve), where looking the shared corners up in the star
    /// table, behind branches the data cannot predict, was a third of the check's pair stage.
    fn excused(&self, o: &Tag) -> bool {
        !(self.fresh | o.fresh) | (shared_corners(&self.ids, &o.ids) & self.stars != 0)
    }
}

/// The pairs as in [`coaxial_hits`], from the self-join of a hierarchy over the `near` triangles.
fn hierarchy_hits(m: &Mesh, fresh: &[bool], near: &[u32], star: &[bool]) -> Vec<(u32, u32)> {
    let corners = |t: u32| m.triangles[t as usize].map(|v| m.positions[v as usize]);
    let mut bounds: Vec<Bound> = near.par_iter().map(|&t| Bound::of(&corners(t))).collect();
    let near_fresh: Vec<bool> = near.iter().map(|&t| fresh[t as usize]).collect();
    let Some(tree) = Bvh::build((0..near.len() as u32).collect(), &bounds, &near_fresh) else {
        return Vec::new();
    };
    // The triangles in leaf order, so the pairs of a leaf read neighbouring memory (the bounds are
    // permuted in place: on the 131k spheres they are the check's largest array).
    permute(&mut bounds, &tree.items);
    let order: Vec<u32> = tree.items.iter().map(|&k| near[k as usize]).collect();
    let ids: Vec<[u32; 3]> = order.iter().map(|&t| m.triangles[t as usize]).collect();
    let pts: Vec<[DVec3; 3]> = order.iter().map(|&t| corners(t)).collect();
    let lfresh: Vec<bool> = order.iter().map(|&t| fresh[t as usize]).collect();
    let stars: Vec<u8> = ids.iter().map(|t| star_bits(t, star)).collect();
    let reach = pts.iter().flatten().fold(0.0f64, |r, p| r.max(p.abs().max_element()));
    let err = Axes::rounding(reach);
    let axes: Vec<Axes> = pts.par_iter().map(|t| Axes::of(t, err)).collect();
    // Each leaf's triangles along the axes of its first one: neighbouring slivers of one strip share
    // their directions, so a leaf a few wedges away is apart across them (on coaxial 2048 this skips
    // most leaf pairs whose bounds overlap, before their triangle pairs are looked at).
    let leaf_axes: Vec<Option<Axes>> = tree
        .nodes
        .par_iter()
        .map(|n| match n.kind {
            Kind::Leaf(a, b) => Some(Axes::over(&pts[a as usize..b as usize], err)),
            Kind::Inner(..) => None,
        })
        .collect();
    let leaves_apart = |x: u32, y: u32| match (&leaf_axes[x as usize], &leaf_axes[y as usize], &tree.nodes) {
        (Some(ax), Some(ay), nodes) => {
            let range = |n: u32| match nodes[n as usize].kind {
                Kind::Leaf(a, b) => &pts[a as usize..b as usize],
                Kind::Inner(..) => &pts[0..0],
            };
            ax.separate_all(range(y), err) || ay.separate_all(range(x), err)
        }
        _ => false,
    };
    let decide = |i: usize, j: usize| -> bool {
        shared_corners(&ids[i], &ids[j]) & stars[i] == 0
            && !proven_proper(&ids[i], &pts[i], &ids[j], &pts[j], || {
                axes[i].separate(&pts[j], err) || axes[j].separate(&pts[i], err)
            })
            && triangles_meet_improperly(&pts[i], &pts[j])
    };
    // Every pair is visited once (sorted by the caller: the same whatever the number of threads).
    tree.tasks(TASKS)
        .into_par_iter()
        .flat_map_iter(|(x, y)| {
            let mut hits = Vec::new();
            tree.overlapping_pairs(x, y, &bounds, &lfresh, leaves_apart, |i, j| {
                if decide(i, j) {
                    let (t, u) = (order[i], order[j]);
                    hits.push((t.min(u), t.max(u)));
                }
            });
            hits
        })
        .collect()
}

/// Which corners of `t` are corners of `u`: bit `k` for `t[k]`.
fn shared_corners(t: &[u32; 3], u: &[u32; 3]) -> u8 {
    u8::from(corner_of(u, t[0])) | u8::from(corner_of(u, t[1])) << 1 | u8::from(corner_of(u, t[2])) << 2
}

/// Which corners of `t` are stars (`star`, [`star_vertices`]): bit `k` for `t[k]`.
fn star_bits(t: &[u32; 3], star: &[bool]) -> u8 {
    u8::from(star[t[0] as usize]) | u8::from(star[t[1] as usize]) << 1 | u8::from(star[t[2] as usize]) << 2
}

/// Whether `v` is a corner of `u`. Spelled out: the iterator form (`contains`) cost a few times the
/// instructions, and this runs a few times per pair of the culling (342k on the 2048-segment coaxial
/// revolve).
fn corner_of(u: &[u32; 3], v: u32) -> bool {
    (v == u[0]) | (v == u[1]) | (v == u[2])
}

/// Per vertex of `m`, whether its fan is proven a star ([`fan_is_star`]); only the vertices of fresh
/// triangles are tried (every pair checked holds a fresh triangle, and a vertex the pair shares is
/// one of its corners). Most pairs whose bounds overlap are neighbours sharing a vertex (264k of 342k on
/// the 2048-segment coaxial revolve); one proof per vertex, in about `2d` float determinants of
/// projected points for `d` triangles around it ([`star_in_projection`]; every fan there, the filtered
/// `orient3d`s of [`fan_is_star`] only where those cannot prove a sign), settles all `d(d − 1)/2` pairs
/// of its fan, so the culling's pairs through it cost a lookup.
fn star_vertices(m: &Mesh, fresh: &[bool]) -> Vec<bool> {
    let nv = m.positions.len();
    let mut want = vec![false; nv];
    for (t, _) in m.triangles.iter().zip(fresh).filter(|(_, &f)| f) {
        for &v in t {
            want[v as usize] = true;
        }
    }
    // The triangles around each wanted vertex, as the two corners after it (counter-clockwise) and the
    // triangle, in one flat array (counts, prefix sums, fill).
    let mut start = vec![0u32; nv + 1];
    for t in &m.triangles {
        for &v in t {
            start[v as usize + 1] += u32::from(want[v as usize]);
        }
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut around = vec![[0u32; 3]; start[nv] as usize];
    for (i, t) in m.triangles.iter().enumerate() {
        for k in 0..3 {
            let v = t[k] as usize;
            if want[v] {
                around[fill[v] as usize] = [t[(k + 1) % 3], t[(k + 2) % 3], i as u32];
                fill[v] += 1;
            }
        }
    }
    drop(fill);
    // Each triangle's unit normal once, for the fans of its (up to) three corners: the direction of
    // each fan's projection is made of them, and any direction is sound.
    let unit: Vec<DVec3> = m
        .triangles
        .par_iter()
        .map(|t| {
            if t.iter().any(|&v| want[v as usize]) {
                let [a, b, c] = t.map(|v| m.positions[v as usize]);
                (b - a).cross(c - a).normalize_or_zero()
            } else {
                DVec3::ZERO
            }
        })
        .collect();
    (0..nv)
        .into_par_iter()
        .with_min_len(1024)
        .map_init(
            || (Vec::new(), Vec::new(), Vec::new(), Vec::new()),
            |(fan, ring, normals, flat), v| {
                want[v] && {
                    fan.clear();
                    fan.extend_from_slice(&around[start[v] as usize..start[v + 1] as usize]);
                    fan_is_star(m.positions[v], fan, (&m.positions, &unit), ring, (normals, flat))
                }
            },
        )
        .collect()
}

/// A sufficient exact test that the triangles around a vertex at `v` meet one another properly: only at
/// `v` and along the edges that neighbours in the fan share. `fan` holds, per triangle around `v`, the
/// ids of its other two corners in counter-clockwise order and its own id (reordered here); `mesh` is
/// the corners' positions and the triangles' unit normals (any float vectors: they only steer the
/// choice of a projection); `ring` and `scratch` are scratch.
///
/// The proof. The triangles must form one closed cycle `(v, r_i, r_{i+1})`, `i = 0..d` (indices mod
/// `d`, `d ≥ 3`, each `r_i` once first and once second): consecutive triangles share the edge `v r_{i+1}`
/// and no others share an edge at `v`. Let `P` be the parallel projection along `D = w − v`, `w` a float
/// point off every triangle's plane; `orient3d(v, p, q, w)` is, up to one fixed sign, the orientation
/// of `P(v), P(p), P(q)`, exactly. Every wedge must have the same non-zero sign `s`: each `P(t_i)` is a
/// triangle spanning the cone `C_i` from `P(v)` between the rays to `P(r_i)` and `P(r_{i+1})`, of angle
/// in `(0, π)`, and `P` is injective on `t_i`'s plane. The angles then add up to `2πk`, `k ≥ 1`, and a
/// direction `X` strictly inside the first cone (a float point `c` near the middle of `r_0 r_1`,
/// proven inside) lies in the half-open arcs `(r_i, r_{i+1}]` exactly `k` times, once in the first.
/// So when no other arc holds it, `k = 1`: the cones tile the plane around `P(v)` once, two that are not
/// neighbours meet only at `P(v)` and neighbours only on their common ray. A common point `x` of
/// `t_i` and `t_j` projects into both cones: to `P(v)`, so `x = v` (injectivity), or for neighbours
/// to the ray, whose points in `P(t_i)` are the image of the edge `v r_{i+1}`, so `x` is on that edge,
/// which both share. The arc test for direction `X` in `(A, B]` (`orient(v, A, B) = s`, angle below
/// π): `orient(v, A, X) = s` (X within π after A) and `orient(v, X, B) ≠ −s` (B within π after X,
/// or on its line: not opposite, as the angle from A to B is below π); two orientations per arc,
/// shared by neighbouring arcs. (The ray `r_0` itself as `X` would be as sound, but rays of a revolved
/// mesh are often exactly collinear, along a meridian or a ring's chord, and a zero orientation is
/// the one a float filter cannot prove: the exact path, ten times the cost.)
fn fan_is_star(
    v: DVec3,
    fan: &mut [[u32; 3]],
    mesh: (&[DVec3], &[DVec3]),
    ring: &mut Vec<DVec3>,
    scratch: (&mut Vec<DVec3>, &mut Vec<[f64; 2]>),
) -> bool {
    let ((points, tri_unit), (normals, flat)) = (mesh, scratch);
    let d = fan.len();
    if d < 3 {
        return false;
    }
    // The cycle from the first triangle, each next one the one starting where it ends: back at the
    // start after exactly `d` steps and not before, it visits every triangle once (the walk is a
    // function of the triangle it is at, so one visited twice before the start comes back would
    // repeat a loop without the start). Then no two start at one corner, and so no two end at one:
    // a small fan finds each next one by a scan from the front, which only ever finds the first of
    // two starting alike, leaving the other unvisited and the walk failing; a large one (a cap
    // centre) sorts and searches, duplicates ruled out by the sort.
    let small = d <= FAN_PAIRS;
    if !small {
        fan.sort_unstable_by_key(|e| e[0]);
        if fan.windows(2).any(|w| w[0][0] == w[1][0]) {
            return false;
        }
    }
    ring.clear();
    normals.clear();
    let mut at = 0;
    for step in 0..d {
        ring.push(points[fan[at][0] as usize]);
        normals.push(tri_unit[fan[at][2] as usize]);
        let end = fan[at][1];
        let next =
            if small { fan.iter().position(|e| e[0] == end) } else { fan.binary_search_by_key(&end, |e| e[0]).ok() };
        match next {
            Some(next) if (next == 0) == (step + 1 == d) => at = next,
            _ => return false,
        }
    }
    // The direction (any float point `w` off the wedges' planes is sound): one at an acute angle to every
    // wedge's normal keeps the projection of each wide. The bisector of the two normals furthest apart
    // does that at a crease between two smooth sheets, also a sharp one (the 2048-segment coaxial
    // difference has creases of 22° between a cylinder and a cone, most of its fans three wedges on
    // one side and two on the other, where any sum of the normals leans too far to one side); a large
    // fan (a cap centre) takes the sum of the unit normals instead, in linear time. The wedges' unit
    // normals are their triangles' (made once per triangle, not once per corner).
    let unit: &[DVec3] = normals;
    let normal = if d <= FAN_PAIRS {
        let mut best = (f64::INFINITY, 0, 0);
        for i in 0..d {
            for j in i + 1..d {
                let c = unit[i].dot(unit[j]);
                if c < best.0 {
                    best = (c, i, j);
                }
            }
        }
        unit[best.1] + unit[best.2]
    } else {
        unit.iter().sum()
    };
    // The same proof in a float projection with one error bound per fan first (a tenth of the cost of
    // the filtered `orient3d`s below); only where it cannot prove a sign does the full one run.
    if star_in_projection(v, ring, normal, flat) {
        return true;
    }
    let len = (ring[0] - v).length();
    let w = v + normal * (len / normal.length());
    if !w.is_finite() || w == v {
        return false;
    }
    let s = orient3d_fast(v, ring[0], ring[1], w);
    if s == Sign::Zero {
        return false;
    }
    // `c` strictly inside the first cone: `orient(v, r_0, c) = s = orient(v, c, r_1)`.
    let c = v + ((ring[0] - v) + (ring[1] - v)) * 0.5;
    if orient3d_fast(v, ring[0], c, w) != s || orient3d_fast(v, c, ring[1], w) != s {
        return false;
    }
    // With `o_i = orient(v, r_i, c)` (so `orient(v, c, r_i) = −o_i`), arc `j` holds `X` when `o_j = s`
    // and `o_{j+1} ≠ s`; arc `j = i − 1` is tested once `o_i` is known, for `1 ≤ j ≤ d − 2`. Arc
    // `d − 1` cannot hold it: it ends at `r_0`, and `o_0 = s`.
    let mut prev = s.flipped();
    for i in 1..d {
        if orient3d_fast(v, ring[i], ring[(i + 1) % d], w) != s {
            return false;
        }
        let here = if i == 1 { s.flipped() } else { orient3d_fast(v, ring[i], c, w) };
        if prev == s && here != s {
            return false;
        }
        prev = here;
    }
    true
}

/// Bound on the error of one projected coordinate `x̂ = fl(x · fl(r − v))` of [`star_in_projection`],
/// per unit of `|x|₁ · max|fl(r − v)|∞`: the subtraction's `u |r − v|` per component and the dot
/// product's `γ₃ Σ|xₖ êₖ|` add up to below `4.01 u` (`u = 2⁻⁵³`, `1.1e-16`); 5e-16 leaves a margin for
/// the rounding of the bound itself.
const PROJ_ERR: f64 = 5e-16;

/// The star proof of [`fan_is_star`] (for its cycle `ring` around `v`, already checked), with the
/// projection taken across `normal` by two float vectors `x`, `y` and every orientation a float
/// determinant of projected points against one proven error bound; true only when every sign it
/// needs is proven, false decides nothing.
///
/// Why it holds. `P(e) = (x · e, y · e)` is a linear map whose kernel is spanned by `D = x × y`
/// (exact, of the float vectors; any `D` is as good as another), and by the Binet–Cauchy identity
/// `det(P a, P b) = (a × b) · D`: the sign of the orientation of `P(v), P(p), P(q)` is that of
/// `orient3d(v, p, q, v + D)` up to one fixed sign, which is all [`fan_is_star`]'s proof reads (and
/// there `X`, the direction inside the first cone, may be any vector of the projected plane: here the
/// float sum of the first two projected rays). The error: each projected coordinate is within
/// `ε = PROJ_ERR · |x|₁ · max|fl(r − v)|∞` of the exact one ([`PROJ_ERR`]); with `m` the largest float
/// coordinate, a determinant of two such points moves by at most `4mε + 2ε²`, and its float evaluation
/// adds `γ₂ · 2m² < 4.5e-16 m²`; the floor covers underflow. A determinant beyond the bound has its
/// exact sign; any other, or anything not finite, gives up.
fn star_in_projection(v: DVec3, ring: &[DVec3], normal: DVec3, flat: &mut Vec<[f64; 2]>) -> bool {
    let d = ring.len();
    let n = normal.normalize_or_zero();
    if n == DVec3::ZERO || !n.is_finite() {
        return false;
    }
    let (x, y) = n.any_orthonormal_pair();
    // The projected points and both maxima in one pass. Maxima by plain comparison (`f64::max`
    // spends a few instructions on NaN): a NaN is skipped or taken, and either way a NaN coordinate
    // leaves a determinant (every point is in one below) or the bound NaN, which proves nothing.
    let big = |m: f64, x: f64| if x > m { x } else { m };
    let (mut emax, mut m) = (0.0f64, 0.0f64);
    flat.clear();
    for &r in ring {
        let e = r - v;
        let a = e.abs();
        emax = big(big(big(emax, a.x), a.y), a.z);
        let p = [x.dot(e), y.dot(e)];
        m = big(big(m, p[0].abs()), p[1].abs());
        flat.push(p);
    }
    let c = [flat[0][0] + flat[1][0], flat[0][1] + flat[1][1]];
    let m = big(big(m, c[0].abs()), c[1].abs());
    let eps = PROJ_ERR * x.abs().element_sum().max(y.abs().element_sum()) * emax + 1e-300;
    let bound = (4.0 * m * eps + 2.0 * eps * eps) * (1.0 + 1e-12) + 1e-15 * m * m + 1e-300;
    if !bound.is_finite() {
        return false;
    }
    let sign = |a: [f64; 2], b: [f64; 2]| {
        let det = a[0] * b[1] - a[1] * b[0];
        if det > bound {
            Sign::Positive
        } else if det < -bound {
            Sign::Negative
        } else {
            Sign::Zero
        }
    };
    // As in `fan_is_star`, every `Zero` is "not proven": the wedges, `X` inside the first cone, and
    // each arc after the first not holding `X` (`o_j = s` and `o_{j+1} ≠ s`, proven: the sign of
    // `o_{j+1}` must be proven too, as a `Zero` there would hide either).
    let s = sign(flat[0], flat[1]);
    if s == Sign::Zero || sign(flat[0], c) != s || sign(c, flat[1]) != s {
        return false;
    }
    let mut prev = s.flipped();
    for i in 1..d {
        let next = if i + 1 == d { 0 } else { i + 1 };
        if sign(flat[i], flat[next]) != s {
            return false;
        }
        let here = if i == 1 { s.flipped() } else { sign(flat[i], c) };
        if here == Sign::Zero || (prev == s && here != s) {
            return false;
        }
        prev = here;
    }
    true
}

/// The boxes of at most `n` groups of `boxes` that together hold them all: median splits of the
/// groups' centres on their longest axis, ties by position, so the result is deterministic.
fn cover_boxes(boxes: &[Aabb], n: usize) -> Vec<Aabb> {
    let mut groups: Vec<Vec<usize>> = if boxes.is_empty() { Vec::new() } else { vec![(0..boxes.len()).collect()] };
    // Twice the centres, once: the splits compare nothing else.
    let centres: Vec<DVec3> = boxes.iter().map(|b| b.min + b.max).collect();
    while groups.len() * 2 <= n && groups.iter().any(|g| g.len() > 1) {
        let mut next = Vec::with_capacity(groups.len() * 2);
        for mut g in groups {
            if g.len() < 2 {
                next.push(g);
                continue;
            }
            let c = |i: usize| centres[i];
            let (lo, hi) =
                g.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &i| (lo.min(c(i)), hi.max(c(i))));
            let size = hi - lo;
            let axis = if size.x >= size.y && size.x >= size.z {
                0
            } else if size.y >= size.z {
                1
            } else {
                2
            };
            let mid = g.len() / 2;
            g.select_nth_unstable_by(mid, |&x, &y| c(x)[axis].total_cmp(&c(y)[axis]).then(x.cmp(&y)));
            let upper = g.split_off(mid);
            next.push(g);
            next.push(upper);
        }
        groups = next;
    }
    groups.iter().map(|g| g.iter().fold(Aabb::EMPTY, |b, &i| b.union(boxes[i]))).collect()
}

/// Reorders `v` in place so that `v[i]` becomes the old `v[order[i]]` (`order` a permutation),
/// following each cycle once.
fn permute<T: Copy>(v: &mut [T], order: &[u32]) {
    let mut done = vec![false; v.len()];
    for start in 0..v.len() {
        if done[start] {
            continue;
        }
        let first = v[start];
        let mut j = start;
        loop {
            done[j] = true;
            let k = order[j] as usize;
            if k == start {
                v[j] = first;
                break;
            }
            v[j] = v[k];
            j = k;
        }
    }
}

/// The three coordinate projections, indexed by the axis they drop (x, y, z).
const PROJECTIONS: [fn(DVec3) -> DVec2; 3] =
    [|v| DVec2::new(v.y, v.z), |v| DVec2::new(v.z, v.x), |v| DVec2::new(v.x, v.y)];

/// The projection along the largest normal component of `t`: the one that keeps it widest.
fn dominant_projection(t: &[DVec3; 3]) -> usize {
    let n = (t[1] - t[0]).cross(t[2] - t[0]).abs();
    if n.x >= n.y && n.x >= n.z {
        0
    } else if n.y >= n.z {
        1
    } else {
        2
    }
}

/// A sufficient exact test that result triangles `t` and `u` (vertex ids, corners) meet properly
/// (`apart`: their [`Axes`] test, asked only of pairs that share no vertex), by the vertex ids they
/// share; `false` decides nothing. Each case is a few float tests with proven rounding bounds or
/// float-filtered `orient2d` in a coordinate projection `P`, settling the neighbours of a smooth or
/// flat surface without the general test's exact 3D predicates. The common argument of the `P`
/// tests: a common point `x` of `t` and `u` projects to a common point of `P(t)` and `P(u)`.
/// * no id shared: one triangle's [`Axes`] separate the other (the long slivers of revolved bodies
///   beside each other, on one plane or hanging over one another at a ring, are apart across their
///   own edges and normal: 99% of those pairs on the coaxial revolve); else a line through an edge
///   of `P(t)` or `P(u)` with that triangle's third corner strictly on one side and the other
///   triangle strictly on the other: the projections are disjoint, so are the triangles; else a
///   separating axis in space ([`separated`]);
/// * one id `v` shared: one triangle's other corners strictly on one side of the other's plane
///   ([`beyond_plane`]: it meets that plane, so the other triangle, only at `v`); else a line
///   through `P(v)` with one triangle's other corners strictly on one side and the other's on the
///   closed other side: `P(t) ∩ P(u) = {P(v)}`, and where `P(t)` is not degenerate `P` is injective
///   on `t`'s plane, so `x = v`, which both share;
/// * an edge shared: see [`edge_pair_is_proper`].
fn proven_proper(t: &[u32; 3], ct: &[DVec3; 3], u: &[u32; 3], cu: &[DVec3; 3], apart: impl FnOnce() -> bool) -> bool {
    let in_u = t.map(|v| corner_of(u, v));
    match usize::from(in_u[0]) + usize::from(in_u[1]) + usize::from(in_u[2]) {
        0 => {
            if apart() {
                return true;
            }
            let f = PROJECTIONS[dominant_projection(ct)];
            let (pt, pu) = (ct.map(f), cu.map(f));
            separated_by_an_edge(&pt, &pu) || separated_by_an_edge(&pu, &pt) || separated(ct, cu)
        }
        1 => {
            let i = (0..3).find(|&k| in_u[k]).unwrap_or(0);
            let j = (0..3).find(|&k| u[k] == t[i]).unwrap_or(0);
            let (o1, o2) = (cu[(j + 1) % 3], cu[(j + 2) % 3]);
            let (p1, p2) = (ct[(i + 1) % 3], ct[(i + 2) % 3]);
            if beyond_plane(ct, o1, o2) || beyond_plane(cu, p1, p2) {
                return true;
            }
            let f = PROJECTIONS[dominant_projection(ct)];
            let (v, t1, t2) = (f(ct[i]), f(p1), f(p2));
            let (u1, u2) = (f(o1), f(o2));
            if orient2d(v, t1, t2) == Sign::Zero {
                return false;
            }
            [t1, t2, u1, u2].iter().any(|&w| {
                let [a1, a2, b1, b2] = [t1, t2, u1, u2].map(|x| orient2d(v, w, x));
                // One triangle strictly on one side, the other on the closed other side.
                let apart =
                    |s1: Sign, s2: Sign, o1: Sign, o2: Sign| s1 != Sign::Zero && s2 == s1 && o1 != s1 && o2 != s1;
                apart(a1, a2, b1, b2) || apart(b1, b2, a1, a2)
            })
        }
        2 => {
            let far_t = (0..3).find(|&k| !in_u[k]).unwrap_or(0);
            let far_u = (0..3).find(|&k| !t.contains(&u[k])).unwrap_or(0);
            edge_pair_is_proper(ct, far_t, cu, far_u)
        }
        _ => false,
    }
}

/// Points `p` and `q` lie strictly on one side of the plane of `t`, proven by a float filter
/// ([`orient3d_filtered`]); `false` when the
/// filter cannot tell, never an exact evaluation (the coplanar neighbours this is asked about would
/// all take the slow path). A triangle with a corner on `t`'s plane and the other two strictly on one
/// side meets that plane, hence `t`, only at that corner.
fn beyond_plane(t: &[DVec3; 3], p: DVec3, q: DVec3) -> bool {
    let s = orient3d_filtered(t[0], t[1], t[2], p);
    s.is_some() && orient3d_filtered(t[0], t[1], t[2], q) == s
}

/// Bound on the relative rounding error of a float dot product of two 3-vectors (γ₃ = 3u/(1 − 3u)
/// with u = 2⁻⁵³ is 3.3e-16; three times that, for the rounding of the bound itself).
const DOT_REL_ERR: f64 = 1e-15;

/// A float separating-axis test that only ever proves: true when one of the eleven axes of two
/// triangles in space (both normals, the nine edge × edge directions) separates them by more than
/// the rounding of the projections. Any float vector is a valid axis; only the projections of the
/// corners on it are rounded, by at most [`DOT_REL_ERR`] of `Σ |aᵢ pᵢ|`, so a gap above both
/// bounds is a gap between the exact projections, and the closed triangles are disjoint.
fn separated(t: &[DVec3; 3], u: &[DVec3; 3]) -> bool {
    let et = [t[1] - t[0], t[2] - t[1], t[0] - t[2]];
    let eu = [u[1] - u[0], u[2] - u[1], u[0] - u[2]];
    let apart = |a: DVec3| {
        let range = |p: &[DVec3; 3]| {
            let (mut lo, mut hi, mut err) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
            for q in p {
                let s = a.dot(*q);
                (lo, hi) = (lo.min(s), hi.max(s));
                err = err.max((a.abs() * q.abs()).element_sum());
            }
            (lo, hi, err * DOT_REL_ERR + 1e-300)
        };
        let ((lt, ht, rt), (lu, hu, ru)) = (range(t), range(u));
        lu - ru > ht + rt || lt - rt > hu + ru
    };
    apart(et[0].cross(et[1])) || apart(eu[0].cross(eu[1])) || et.iter().any(|&e| eu.iter().any(|&f| apart(e.cross(f))))
}

/// Four separating axes of a triangle (its normal, the normals of its edges in its plane) with its
/// extent along each, for a float test that only ever proves two triangles apart. An axis is any
/// float vector (here a unit vector as computed in f64, rounded to f32: the result check's largest
/// table holds one per triangle, and f32 axes take a third less memory, for a conversion per
/// coordinate, exact); the extents are widened by a bound `err` on the rounding of every dot product
/// of an axis with a point of the mesh ([`Axes::rounding`]), and the other triangle's corners are
/// projected with the same bound, so a gap between the widened intervals is a gap between the exact
/// ones. The widening and the comparison are themselves float operations, on values at most
/// `2 reach` in magnitude: see [`Axes::rounding`] for why `err` covers them too. (Extents in f32 as
/// well cost an outward rounding per extent: with the axes, a third of the test.)
#[derive(Clone, Copy)]
struct Axes {
    axis: [Vec3; 4],
    range: [[f64; 2]; 4],
}

impl Axes {
    /// The rounding bound `err` of a float dot product of an axis with a point whose coordinates are
    /// at most `R = reach` in magnitude, with room for the float operations that use it.
    ///
    /// A unit vector computed in f64 and rounded to f32 has `|a|₁ ≤ √3 (1 + 4u)(1 + 2⁻²⁴) < 1.75`
    /// (`u = 2⁻⁵³`), so `|a · p| < 1.75 R`
    /// and the dot product's rounding is at most `γ₃ Σ |aᵢ pᵢ| ≤ γ₃ · 1.75 R < 5.9e-16 R =: E`. Here
    /// `err = 2e-15 R` (plus a floor for underflow). A test `fl(s − err) > hi` with `hi = fl(s' + err)`
    /// (`s`, `s'` computed projections) rounds each side by at most `u (1.75 R + E + err) < 2e-16 R`,
    /// so it implies `s − s' > 2 err − 4e-16 R > 3.5e-15 R > 2E`: the exact projections are apart.
    /// Likewise for the lower side and for `min`, `max` (exact in floats).
    fn rounding(reach: f64) -> f64 {
        2.0 * reach * DOT_REL_ERR + 1e-300
    }

    /// The axes of `t`, with extents widened by `err` ([`Axes::rounding`]).
    fn of(t: &[DVec3; 3], err: f64) -> Axes {
        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
        let dirs = [n, n.cross(t[1] - t[0]), n.cross(t[2] - t[1]), n.cross(t[0] - t[2])];
        // All axes first, then all extents: two loops over the four axes (one through both took a
        // sixth more instructions).
        let axis = dirs.map(|d| d.normalize_or_zero().as_vec3());
        let range = axis.map(|a| {
            let a = a.as_dvec3();
            let s = t.map(|p| a.dot(p));
            [s[0].min(s[1]).min(s[2]) - err, s[0].max(s[1]).max(s[2]) + err]
        });
        Axes { axis, range }
    }

    /// The axes of the first of `ts` with the extents of all of them (not empty).
    fn over(ts: &[[DVec3; 3]], err: f64) -> Axes {
        let mut out = Axes::of(&ts[0], err);
        for k in 0..4 {
            let a = out.axis[k].as_dvec3();
            for t in &ts[1..] {
                for p in t {
                    let s = a.dot(*p);
                    out.range[k] = [out.range[k][0].min(s - err), out.range[k][1].max(s + err)];
                }
            }
        }
        out
    }

    /// True when one of the axes proves every triangle of `ts` apart from those the extents hold,
    /// all on one side; `err` as in [`Axes::of`].
    fn separate_all(&self, ts: &[[DVec3; 3]], err: f64) -> bool {
        (0..4).any(|k| {
            let a = self.axis[k].as_dvec3();
            let [lo, hi] = self.range[k];
            let mut points = ts.iter().flatten().map(|p| a.dot(*p));
            match points.next() {
                Some(s) if s - err > hi => points.all(|s| s - err > hi),
                Some(s) if s + err < lo => points.all(|s| s + err < lo),
                _ => false,
            }
        })
    }

    /// True when one of the axes proves `u` apart from the triangle; `err` as in [`Axes::of`].
    fn separate(&self, u: &[DVec3; 3], err: f64) -> bool {
        (0..4).any(|k| {
            let a = self.axis[k].as_dvec3();
            let (s0, s1, s2) = (a.dot(u[0]), a.dot(u[1]), a.dot(u[2]));
            // Each projection against the extent, not their least and greatest: the same answer
            // (rounding `s − err` is monotone in `s`), without `f64::min`'s NaN handling; a NaN
            // projection proves nothing.
            let [lo, hi] = self.range[k];
            (s0 - err > hi && s1 - err > hi && s2 - err > hi) || (s0 + err < lo && s1 + err < lo && s2 + err < lo)
        })
    }
}

/// Some edge line of `a` has `a`'s third corner strictly on one side and all of `b` strictly on
/// the other (2D).
fn separated_by_an_edge(a: &[DVec2; 3], b: &[DVec2; 3]) -> bool {
    (0..3).any(|k| {
        let (p, q, r) = (a[k], a[(k + 1) % 3], a[(k + 2) % 3]);
        let s = orient2d(p, q, r);
        s != Sign::Zero && b.iter().all(|&x| orient2d(p, q, x) == s.flipped())
    })
}

/// A sufficient exact test that two triangles on one edge meet properly, for `t` and `u` sharing the
/// edge opposite `t[a]` and `u[c]`; `false` decides nothing. Two non-degenerate triangles on an edge
/// meet improperly only when they fold: in one plane, far corners on one side of the edge. So the
/// pair is proper when the far corners lie strictly on opposite sides of the edge's line in some
/// coordinate projection (a projection either keeps the sides of the common plane, being a
/// bijection of it, or squashes the plane onto a line, every sign zero) — two float-filtered
/// `orient2d` for neighbours on a smooth surface — or, at a crease, when the four points are not
/// coplanar.
fn edge_pair_is_proper(t: &[DVec3; 3], a: usize, u: &[DVec3; 3], c: usize) -> bool {
    let (e0, e1) = (t[(a + 1) % 3], t[(a + 2) % 3]);
    let (p, q) = (t[a], u[c]);
    let first = dominant_projection(t);
    let opposite = (0..3).map(|k| PROJECTIONS[(first + k) % 3]).any(|f| {
        let sp = orient2d(f(e0), f(e1), f(p));
        sp != Sign::Zero && orient2d(f(e0), f(e1), f(q)) == sp.flipped()
    });
    opposite || orient3d(e0, e1, p, q) != Sign::Zero
}

/// Unit directions around +Y, in the xz-plane, at k · 22.5° from +X for k = 1, 2, 3, 5, 6, 7 (the
/// axes themselves are the box's). Every body revolves around +Y before it is placed, and most of its
/// triangles are long and thin along a meridian (cap fans, cones): their boxes overlap those of
/// dozens of neighbours, while across some direction here each is at most L · sin 11.25° wide.
// The entries are (cos, sin) of those angles as computed in f64; two of them read like 1/√2 to
// clippy, and their exact bits do not matter (any float direction is sound, see `Bound::of`).
#[allow(clippy::approx_constant)]
const AROUND: [(f64, f64); 14] = [
    (0.9807852804032304, 0.19509032201612825),
    (0.9238795325112867, 0.3826834323650898),
    (0.8314696123025452, 0.5555702330196022),
    (0.7071067811865476, 0.7071067811865475),
    (0.5555702330196023, 0.8314696123025452),
    (0.38268343236508984, 0.9238795325112867),
    (0.19509032201612833, 0.9807852804032304),
    (-0.1950903220161282, 0.9807852804032304),
    (-0.3826834323650897, 0.9238795325112867),
    (-0.555570233019602, 0.8314696123025455),
    (-0.7071067811865475, 0.7071067811865476),
    (-0.8314696123025453, 0.5555702330196022),
    (-0.9238795325112867, 0.3826834323650899),
    (-0.9807852804032304, 0.1950903220161286),
];

/// A box and the extents along [`AROUND`], each widened by the rounding of its projections and
/// rounded outwards to f32 (half the memory), so it holds its triangles exactly: two bounds that do
/// not overlap hold no common point. The f32 extents (lanes 0–13 along [`AROUND`], 14 and 15 along
/// x and z, their box's extents rounded outwards) sit in two arrays of 16 so that the overlap test
/// compiles to a few vector comparisons: it runs once per pair the hierarchy leaves, millions of
/// times on a 2048-segment revolve.
#[derive(Clone, Copy)]
struct Bound {
    bbox: Aabb,
    lo: [f32; 16],
    hi: [f32; 16],
}

impl Bound {
    const EMPTY: Bound = Bound { bbox: Aabb::EMPTY, lo: [f32::INFINITY; 16], hi: [f32::NEG_INFINITY; 16] };

    fn of(t: &[DVec3; 3]) -> Bound {
        let mut b = Bound { bbox: Aabb::from_points(*t), ..Bound::EMPTY };
        for (k, &(dx, dz)) in AROUND.iter().enumerate() {
            // The extent in f64 first, then one rounding to f32 each way (the f32 rounding was the
            // costliest part of this, once per corner).
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for p in t {
                let (x, z) = (dx * p.x, dz * p.z);
                let err = (x.abs() + z.abs()) * DOT_REL_ERR + 1e-300;
                (lo, hi) = (lo.min(x + z - err), hi.max(x + z + err));
            }
            (b.lo[k], b.hi[k]) = (f32_below(lo), f32_above(hi));
        }
        (b.lo[14], b.hi[14]) = (f32_below(b.bbox.min.x), f32_above(b.bbox.max.x));
        (b.lo[15], b.hi[15]) = (f32_below(b.bbox.min.z), f32_above(b.bbox.max.z));
        b
    }

    fn union(&self, o: &Bound) -> Bound {
        let mut b = Bound { bbox: self.bbox.union(o.bbox), ..*self };
        for k in 0..16 {
            b.lo[k] = b.lo[k].min(o.lo[k]);
            b.hi[k] = b.hi[k].max(o.hi[k]);
        }
        b
    }

    fn overlaps(&self, o: &Bound) -> bool {
        // No early exit: the sixteen comparisons vectorise.
        let mut apart = false;
        for k in 0..16 {
            apart |= (self.lo[k] > o.hi[k]) | (o.lo[k] > self.hi[k]);
        }
        !apart && self.bbox.min.y <= o.bbox.max.y && o.bbox.min.y <= self.bbox.max.y
    }
}

/// A bounding-volume hierarchy over the boxes of some triangles: median splits on the longest axis,
/// ties broken by triangle id, so the tree (and every traversal) is deterministic. Each node knows
/// whether its subtree holds a fresh triangle.
struct Bvh {
    nodes: Vec<Node>,
    /// Triangle ids, in leaf order.
    items: Vec<u32>,
}

/// A node: its box, whether a fresh triangle is below it, and either two children or a range of
/// `items`.
struct Node {
    bound: Bound,
    fresh: bool,
    kind: Kind,
}

#[derive(Clone, Copy)]
enum Kind {
    Inner(u32, u32),
    Leaf(u32, u32),
}

impl Bvh {
    /// The hierarchy over triangles `ids` with boxes `boxes[id]`; `None` for no triangle.
    fn build(mut items: Vec<u32>, bounds: &[Bound], fresh: &[bool]) -> Option<Bvh> {
        if items.is_empty() {
            return None;
        }
        let mut nodes = Vec::with_capacity(2 * items.len() / LEAF + 1);
        let n = items.len();
        // Twice the box centres, apart from the bounds: the splits read nothing else.
        let centres: Vec<DVec3> = bounds.iter().map(|b| b.bbox.min + b.bbox.max).collect();
        Self::build_range(&mut nodes, &mut items, bounds, &centres, fresh, 0, n);
        Some(Bvh { nodes, items })
    }

    fn build_range(
        nodes: &mut Vec<Node>,
        items: &mut [u32],
        bounds: &[Bound],
        centres: &[DVec3],
        fresh: &[bool],
        lo: usize,
        hi: usize,
    ) -> u32 {
        let id = nodes.len() as u32;
        nodes.push(Node { bound: Bound::EMPTY, fresh: false, kind: Kind::Leaf(lo as u32, hi as u32) });
        if hi - lo <= LEAF {
            let range = &items[lo..hi];
            nodes[id as usize].bound = range.iter().fold(Bound::EMPTY, |b, &t| b.union(&bounds[t as usize]));
            nodes[id as usize].fresh = range.iter().any(|&t| fresh[t as usize]);
            return id;
        }
        // Split the centres' extent, which separates long slivers better than the boxes' extent.
        let key = |t: u32, k: usize| centres[t as usize][k];
        let (mut cmin, mut cmax) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for &t in &items[lo..hi] {
            let c = centres[t as usize];
            (cmin, cmax) = (cmin.min(c), cmax.max(c));
        }
        let size = cmax - cmin;
        let axis = if size.x >= size.y && size.x >= size.z {
            0
        } else if size.y >= size.z {
            1
        } else {
            2
        };
        let mid = lo + (hi - lo) / 2;
        items[lo..hi].select_nth_unstable_by(mid - lo, |&x, &y| key(x, axis).total_cmp(&key(y, axis)).then(x.cmp(&y)));
        let left = Self::build_range(nodes, items, bounds, centres, fresh, lo, mid);
        let right = Self::build_range(nodes, items, bounds, centres, fresh, mid, hi);
        let (l, r) = (&nodes[left as usize], &nodes[right as usize]);
        let (bound, any) = (l.bound.union(&r.bound), l.fresh || r.fresh);
        nodes[id as usize] = Node { bound, fresh: any, kind: Kind::Inner(left, right) };
        id
    }

    /// Whether the pair of nodes `(x, y)` can hold a pair to check: boxes overlapping, a fresh
    /// triangle on one side.
    fn live(&self, x: u32, y: u32) -> bool {
        let (nx, ny) = (&self.nodes[x as usize], &self.nodes[y as usize]);
        (nx.fresh || ny.fresh) && (x == y || nx.bound.overlaps(&ny.bound))
    }

    /// The node pairs one step below `(x, y)` (itself when both are leaves), live ones only.
    fn children(&self, x: u32, y: u32, out: &mut Vec<(u32, u32)>) {
        let (nx, ny) = (&self.nodes[x as usize], &self.nodes[y as usize]);
        let start = out.len();
        match (nx.kind, ny.kind) {
            (Kind::Leaf(..), Kind::Leaf(..)) => out.push((x, y)),
            (Kind::Inner(l, r), _) if x == y => out.extend([(l, l), (l, r), (r, r)]),
            (Kind::Inner(l, r), Kind::Leaf(..)) => out.extend([(l, y), (r, y)]),
            (Kind::Leaf(..), Kind::Inner(l, r)) => out.extend([(x, l), (x, r)]),
            (Kind::Inner(l, r), Kind::Inner(l2, r2)) => {
                // Split the bigger box, so the boxes compared stay of similar size.
                if nx.bound.bbox.size().length_squared() >= ny.bound.bbox.size().length_squared() {
                    out.extend([(l, y), (r, y)]);
                } else {
                    out.extend([(x, l2), (x, r2)]);
                }
            }
        }
        let mut k = start;
        for i in start..out.len() {
            if self.live(out[i].0, out[i].1) {
                out[k] = out[i];
                k += 1;
            }
        }
        out.truncate(k);
    }

    /// At least `n` live node pairs (fewer when the join is smaller) that together cover every pair
    /// of the self-join, in a fixed order.
    fn tasks(&self, n: usize) -> Vec<(u32, u32)> {
        let mut tasks = if self.live(0, 0) { vec![(0, 0)] } else { Vec::new() };
        while tasks.len() < n {
            let mut next = Vec::with_capacity(tasks.len() * 3);
            for &(x, y) in &tasks {
                self.children(x, y, &mut next);
            }
            if next == tasks {
                break;
            }
            tasks = next;
        }
        tasks
    }

    /// Calls `visit(i, j)` once for every pair of distinct triangles below the node pair `(x, y)`
    /// (both below `x` when `x == y`) whose boxes overlap and of which at least one is fresh, unless
    /// `leaves_apart` proves their two leaves apart; `i` and `j` are positions in `items`, `boxes` and
    /// `fresh` are in that order.
    fn overlapping_pairs(
        &self,
        x: u32,
        y: u32,
        bounds: &[Bound],
        fresh: &[bool],
        leaves_apart: impl Fn(u32, u32) -> bool,
        mut visit: impl FnMut(usize, usize),
    ) {
        let mut stack = vec![(x, y)];
        let mut next = Vec::new();
        while let Some((x, y)) = stack.pop() {
            if let (Kind::Leaf(a0, a1), Kind::Leaf(b0, b1)) = (self.nodes[x as usize].kind, self.nodes[y as usize].kind)
            {
                if x != y && leaves_apart(x, y) {
                    continue;
                }
                for i in a0 as usize..a1 as usize {
                    let start = if x == y { i + 1 } else { b0 as usize };
                    for j in start..b1 as usize {
                        if (fresh[i] || fresh[j]) && bounds[i].overlaps(&bounds[j]) {
                            visit(i, j);
                        }
                    }
                }
                continue;
            }
            next.clear();
            self.children(x, y, &mut next);
            stack.extend(next.iter().rev());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::random_point;
    use crate::mesh::test_shapes::{cube, cube_at};
    use crate::mesh::{uv_sphere, SourceTag};
    use glam::DMat4;

    /// `a` and `b` in one mesh (no shared vertices).
    fn both(a: &Mesh, b: &Mesh) -> Mesh {
        let n = a.positions.len() as u32;
        let mut m = a.clone();
        m.positions.extend(&b.positions);
        m.triangles.extend(b.triangles.iter().map(|t| t.map(|v| v + n)));
        m.tags.extend(&b.tags);
        m
    }

    /// A fan around the origin: corners `rim` (ids 1..), triangles `(0, k, k + 1)` closing the cycle.
    fn fan(rim: &[DVec3]) -> Mesh {
        let n = rim.len() as u32;
        let mut p = vec![DVec3::ZERO];
        p.extend(rim);
        Mesh::from_triangles(p, (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect(), SourceTag(0))
    }

    /// Corners at angles `deg` (degrees about +Z), radius 1, heights `z`.
    fn rim(deg: &[f64], z: impl Fn(usize) -> f64) -> Vec<DVec3> {
        deg.iter().enumerate().map(|(k, a)| DVec3::new(a.to_radians().cos(), a.to_radians().sin(), z(k))).collect()
    }

    #[test]
    fn fans_are_stars_only_when_they_wind_once_with_one_sign() {
        let is_star = |m: &Mesh| star_vertices(m, &vec![true; m.triangles.len()])[0];
        let eight: Vec<f64> = (0..8).map(|k| 45.0 * k as f64).collect();
        // Flat, a cone, a zigzag cone, a crease (half of it folded up by 80°): stars.
        assert!(is_star(&fan(&rim(&eight, |_| 0.0))));
        assert!(is_star(&fan(&rim(&eight, |_| 0.3))));
        assert!(is_star(&fan(&rim(&eight, |k| if k.is_multiple_of(2) { 0.1 } else { -0.1 }))));
        let crease: Vec<DVec3> = rim(&eight, |_| 0.0)
            .into_iter()
            .map(|p| if p.y > 1e-9 { DVec3::new(p.x, 0.17 * p.y, 0.98 * p.y) } else { p })
            .collect();
        assert!(is_star(&fan(&crease)));
        // A sharp crease, 22° between the sheets, three wedges on one and two on the other: the sum of
        // the normals leans too far to the three, their bisector does not.
        let fold = (180.0f64 - 22.0).to_radians();
        let (x, y) = (120.0f64.to_radians().cos(), 120.0f64.to_radians().sin());
        let sharp = [
            DVec3::X,
            DVec3::new(0.0, fold.cos(), fold.sin()),
            -DVec3::X,
            DVec3::new(x, -y, 0.0),
            DVec3::new(-x, -y, 0.0),
        ];
        assert!(is_star(&fan(&sharp)));
        assert!(check_fresh_triangles(&fan(&sharp), &[true; 5], None).is_ok());
        // Around twice (ten wedges of 72°), one wedge turned back, open, or too few: not.
        let twice: Vec<f64> = (0..10).map(|k| 72.0 * k as f64).collect();
        assert!(!is_star(&fan(&rim(&twice, |k| if k < 5 { 0.1 } else { -0.1 }))));
        assert!(!is_star(&fan(&rim(&[0.0, 90.0, 45.0, 180.0, 270.0], |_| 0.0))));
        let mut open = fan(&rim(&eight, |_| 0.0));
        open.triangles.pop();
        assert!(!is_star(&open));
        assert!(!is_star(&fan(&rim(&[0.0, 120.0], |_| 0.0))));
        // Two fans through one vertex (a pinch): not one cycle.
        let mut pinch = fan(&rim(&eight, |_| 0.0));
        let n = pinch.positions.len() as u32;
        pinch.positions.extend(rim(&eight, |_| 0.0).iter().map(|p| *p + DVec3::Z));
        pinch.triangles.extend((0..8).map(|k| [0, n + k, n + (k + 1) % 8]));
        assert!(!is_star(&pinch));
        // Two cycles through one ring vertex (two triangles start at it, and two end): not one cycle,
        // whichever of them the walk takes first. Small (the walk scans for the next triangle) and
        // large (it sorts): the scan only finds the first of the two starting there.
        let ring = |deg: f64, z: f64| DVec3::new(deg.to_radians().cos(), deg.to_radians().sin(), z);
        let p =
            vec![DVec3::ZERO, ring(0.0, 0.0), ring(120.0, 0.0), ring(240.0, 0.0), ring(100.0, 0.3), ring(260.0, -0.3)];
        let bow = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [0, 1, 4], [0, 4, 5], [0, 5, 1]];
        for order in [[0, 1, 2, 3, 4, 5], [3, 4, 5, 0, 1, 2], [5, 0, 4, 1, 3, 2]] {
            let m = Mesh::from_triangles(p.clone(), order.map(|k| bow[k]).to_vec(), SourceTag(0));
            assert!(!is_star(&m));
            // The second cone's wedge 0-4-5 crosses the first's 0-2-3 along the ray at 180°, through
            // the shared centre only: the check must find it, with the star excusing nothing.
            let frame = Frame::along(DVec3::ZERO, DVec3::Z);
            for axis in [None, Some(&frame)] {
                assert!(check_fresh_triangles(&m, &[true; 6], axis).is_err());
            }
        }
        let mut wide: Vec<DVec3> = vec![DVec3::ZERO, ring(0.0, 0.0)];
        wide.extend((1..9).map(|k| ring(40.0 * k as f64, 0.0)));
        wide.extend((1..9).map(|k| ring(40.0 * k as f64, 0.5)));
        let cycle = |first: u32| -> Vec<[u32; 3]> {
            let ids: Vec<u32> = std::iter::once(1).chain(first..first + 8).collect();
            (0..9).map(|k| [0, ids[k], ids[(k + 1) % 9]]).collect()
        };
        let twice = Mesh::from_triangles(wide, [cycle(2), cycle(10)].concat(), SourceTag(0));
        assert!(twice.triangles.len() > FAN_PAIRS && !is_star(&twice));
    }

    #[test]
    fn the_projected_star_proof_never_excuses_a_crossing() {
        // Random fans, turned and scaled: rims winding once (always stars), twice (cones overlap, and
        // wedges cross where heights alternate) or folding back, projected across the sum of the unit
        // normals or a random direction. Whenever the projected proof says star, no two wedges meet
        // improperly (exactly, by brute force); it proves most fans that wind once and none that cross.
        let mut seed = 29u64;
        let (mut once, mut proven_once, mut crossing) = (0, 0, 0);
        for k in 0..3000 {
            let d = 3 + (k % 10);
            let turns = [1.0, 1.0, 2.0, 0.8][k % 4];
            let mut deg: Vec<f64> = (0..d).map(|_| 0.2 + (random_point(&mut seed, 1.0).x + 1.0)).collect();
            let sum: f64 = deg.iter().sum();
            let mut at = 0.0;
            for a in &mut deg {
                (*a, at) = (at, at + *a * 360.0 * turns / sum);
            }
            if turns < 1.0 {
                deg.swap(1, 2);
            }
            let lift = random_point(&mut seed, 0.6).x;
            let zig = |i: usize| if i.is_multiple_of(2) { lift } else { -lift * 0.5 };
            let turn = DMat4::from_axis_angle(random_point(&mut seed, 1.0).normalize(), k as f64);
            let scale = [1e-3, 1.0, 1e3][k % 3];
            let o = random_point(&mut seed, 10.0);
            let place = |p: DVec3| o + turn.transform_vector3(p * scale);
            let v = place(DVec3::ZERO);
            let ring: Vec<DVec3> = rim(&deg, zig).into_iter().map(place).collect();
            let wedges: Vec<[DVec3; 3]> = (0..d).map(|i| [v, ring[i], ring[(i + 1) % d]]).collect();
            let unit: DVec3 = wedges.iter().map(|w| (w[1] - w[0]).cross(w[2] - w[0]).normalize()).sum();
            let meets = (0..d).any(|i| (i + 1..d).any(|j| triangles_meet_improperly(&wedges[i], &wedges[j])));
            crossing += usize::from(meets);
            for normal in [unit, random_point(&mut seed, 1.0)] {
                let proven = star_in_projection(v, &ring, normal, &mut Vec::new());
                assert!(!(proven && meets), "{deg:?} {lift} {normal}");
                if turns == 1.0 && normal == unit {
                    (once, proven_once) = (once + 1, proven_once + usize::from(proven));
                }
            }
        }
        assert!(proven_once * 10 >= once * 9, "{proven_once} of {once}");
        assert!(crossing > 100, "{crossing}");
    }

    #[test]
    fn crossings_inside_one_fan_are_found() {
        // Ten wedges of 72° around the origin wind twice; heights alternate, so the wedges k and
        // k + 5 over one angle tilt opposite ways and cross along a segment from the centre: pairs
        // sharing only the centre, which no star proof may excuse. With eight wedges of 45° the same
        // zigzag winds once and is proper, and the proof does settle it.
        let zig = |k: usize| if k.is_multiple_of(2) { 0.1 } else { -0.1 };
        let twice: Vec<f64> = (0..10).map(|k| 72.0 * k as f64).collect();
        let m = fan(&rim(&twice, zig));
        assert!(check_fresh_triangles(&m, &[true; 10], None).is_err());
        assert!(check_fresh_triangles(
            &m,
            &[false, false, true, false, false, false, false, false, false, false],
            None
        )
        .is_err());
        let once: Vec<f64> = (0..8).map(|k| 45.0 * k as f64).collect();
        let m = fan(&rim(&once, zig));
        assert!(check_fresh_triangles(&m, &[true; 8], None).is_ok());
        assert!(star_vertices(&m, &[true; 8])[0]);
        // A wedge folded back over its neighbour: two triangles on one edge overlapping in their plane.
        let m = fan(&rim(&[0.0, 90.0, 45.0, 180.0, 270.0], |_| 0.0));
        assert!(check_fresh_triangles(&m, &[true; 5], None).is_err());
        // The same fans about an axis through the centre: the cylindrical culling path.
        let frame = Frame::along(DVec3::ZERO, DVec3::Z);
        let m = fan(&rim(&twice, zig));
        assert!(check_fresh_triangles(&m, &[true; 10], Some(&frame)).is_err());
    }

    #[test]
    fn filtered_orient3d_agrees_with_the_exact_one() {
        // Random points, points on a plane (exact zeros) and near it (where the filter defers).
        let mut seed = 7u64;
        for k in 0..3000 {
            let [a, b, c] = [0, 1, 2].map(|_| random_point(&mut seed, 1.0));
            let d = match k % 3 {
                0 => random_point(&mut seed, 1.0),
                1 => a + (b - a) * 0.5 + (c - a) * 0.25,
                _ => a + (b - a) * 0.3 + (c - a) * 0.6 + (b - a).cross(c - a) * 1e-17,
            };
            assert_eq!(orient3d_fast(a, b, c, d), orient3d(a, b, c, d), "{a} {b} {c} {d}");
        }
    }

    #[test]
    fn permute_follows_every_cycle() {
        let mut v = [10, 11, 12, 13, 14, 15];
        let order = [3, 0, 1, 2, 5, 4];
        permute(&mut v, &order);
        assert_eq!(v, order.map(|k| 10 + k));
    }

    #[test]
    fn fresh_triangles_crossing_others_are_an_error() {
        // Two overlapping cubes in one mesh: they cross each other, and the check sees it when the
        // triangles of either one are fresh, never when none are.
        let a = cube(1.0);
        let m = both(&a, &cube_at(DVec3::splat(0.5), 1.0));
        let k = a.triangles.len();
        let fresh_b: Vec<bool> = (0..m.triangles.len()).map(|t| t >= k).collect();
        let e = check_fresh_triangles(&m, &fresh_b, None).unwrap_err();
        assert!(e.to_string().contains("the result intersects itself: triangles"), "{e}");
        let fresh_a: Vec<bool> = fresh_b.iter().map(|f| !f).collect();
        assert!(check_fresh_triangles(&m, &fresh_a, None).is_err());
        assert!(check_fresh_triangles(&m, &vec![false; m.triangles.len()], None).is_ok());
        // A solid alone passes, all of it fresh.
        assert!(check_fresh_triangles(&a, &vec![true; a.triangles.len()], None).is_ok());
    }

    #[test]
    fn crossing_inside_a_crowded_fan_is_found() {
        // With the hierarchy, and culled about the sphere's axis (the fan's centre on it).
        let frame = Frame::along(DVec3::ZERO, DVec3::Y);
        for axis in [None, Some(&frame)] {
            crossing_inside_a_crowded_fan_is_found_with(axis);
        }
    }

    fn crossing_inside_a_crowded_fan_is_found_with(axis: Option<&Frame>) {
        // 1024 fresh triangles meet at each pole of the sphere; a tiny cube through the north pole
        // crosses only fan triangles within 1e-3 of it, where the fan is densest.
        let sphere = uv_sphere(DVec3::ZERO, 1.0, 1024, 16, SourceTag(0)).unwrap();
        let all = |m: &Mesh| vec![true; m.triangles.len()];
        assert!(check_fresh_triangles(&sphere, &all(&sphere), axis).is_ok());
        let m = both(&sphere, &cube_at(DVec3::new(-5e-4, 1.0 - 5e-4, -5e-4), 1e-3));
        let BooleanError::Internal(e) = check_fresh_triangles(&m, &all(&m), axis).unwrap_err() else {
            panic!("not an internal error");
        };
        // The pair names a north pole triangle (the first of each of the 1024 columns) and a cube one.
        let ids: Vec<usize> =
            e.rsplit("triangles ").next().unwrap().split(" and ").map(|s| s.parse().unwrap()).collect();
        let per_column = 2 * 16 - 2;
        assert!(ids[0].is_multiple_of(per_column) && ids[1] >= sphere.triangles.len(), "{e}");
        // Only the fan fresh, or only the cube: still found.
        let fan_only: Vec<bool> = (0..m.triangles.len()).map(|t| t < sphere.triangles.len()).collect();
        assert!(check_fresh_triangles(&m, &fan_only, axis).is_err());
        let cube_only: Vec<bool> = fan_only.iter().map(|f| !f).collect();
        assert!(check_fresh_triangles(&m, &cube_only, axis).is_err());
    }

    #[test]
    fn folds_over_a_shared_edge_are_not_excused() {
        // Two triangles on edge 0–1, far corners on one side of it in the plane x + y + z = 4 (exact
        // coordinates, in no coordinate plane, so every projection is tried): a fold.
        let mut p = vec![DVec3::new(4.0, 0.0, 0.0), DVec3::new(0.0, 4.0, 0.0), DVec3::new(0.0, 0.0, 4.0)];
        p.push(DVec3::new(1.0, 1.0, 2.0));
        let fold = Mesh::from_triangles(p.clone(), vec![[0, 1, 2], [1, 0, 3]], SourceTag(0));
        assert!(check_fresh_triangles(&fold, &[true, true], None).is_err());
        let t: Vec<[DVec3; 3]> = fold.triangles.iter().map(|t| t.map(|v| p[v as usize])).collect();
        assert!(!edge_pair_is_proper(&t[0], 2, &t[1], 2));
        // The far corner moved across the edge: a proper pair, decided by the shortcut.
        let mut q = p.clone();
        q[3] = DVec3::new(3.0, 3.0, -2.0);
        let flat = Mesh::from_triangles(q.clone(), vec![[0, 1, 2], [1, 0, 3]], SourceTag(0));
        assert!(check_fresh_triangles(&flat, &[true, true], None).is_ok());
        let t: Vec<[DVec3; 3]> = flat.triangles.iter().map(|t| t.map(|v| q[v as usize])).collect();
        assert!(edge_pair_is_proper(&t[0], 2, &t[1], 2));
    }

    #[test]
    fn axes_never_separate_triangles_sharing_a_point() {
        // Random triangles through a common point (a corner of one, a point inside the other, or on
        // an edge), at scales from tiny to huge: no axis may prove them apart. Triangles moved apart
        // by a clear gap along one's normal are proven apart (within f32's range), so the test sees
        // a filter that does nothing as well as one that excuses too much.
        let mut seed = 11u64;
        for scale in [1e-150, 1e-3, 1.0, 1e6, 1e90] {
            let (mut apart, mut apart_leaves) = (0, 0);
            for _ in 0..2000 {
                let t =
                    [random_point(&mut seed, scale), random_point(&mut seed, scale), random_point(&mut seed, scale)];
                let w = [0.2, 0.3, 0.5].map(|x: f64| x + 0.1 * (random_point(&mut seed, 1.0).x));
                let inside = (t[0] * w[0] + t[1] * w[1] + t[2] * w[2]) / (w[0] + w[1] + w[2]);
                let on_edge = t[0] * 0.25 + t[1] * 0.75;
                for x in [t[(seed % 3) as usize], inside, on_edge] {
                    let u = [x, random_point(&mut seed, scale), random_point(&mut seed, scale)];
                    let reach = t.iter().chain(&u).fold(0.0f64, |r, p| r.max(p.abs().max_element()));
                    let err = Axes::rounding(reach);
                    let (at, au) = (Axes::of(&t, err), Axes::of(&u, err));
                    assert!(!at.separate(&u, err) && !au.separate(&t, err), "{t:?} {u:?}");
                    // As leaves: `t` first among others far away, `u` last after them.
                    let far = [t.map(|p| p + DVec3::splat(4.0 * scale)), t.map(|p| p - DVec3::splat(4.0 * scale))];
                    let (lt, lu) = ([t, far[0], far[1]], [far[0], far[1], u]);
                    let (at, au) = (Axes::over(&lt, err), Axes::over(&lu, err));
                    assert!(!at.separate_all(&lu, err) && !au.separate_all(&lt, err), "{t:?} {u:?}");
                }
                let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
                let lifted = t.map(|p| p + n * scale);
                let reach = t.iter().chain(&lifted).fold(0.0f64, |r, p| r.max(p.abs().max_element()));
                let err = Axes::rounding(reach);
                apart += usize::from(Axes::of(&t, err).separate(&lifted, err));
                apart_leaves += usize::from(Axes::over(&[t, t], err).separate_all(&[lifted, lifted], err));
            }
            // The axes are unit vectors made from cross products: where the squared length of one
            // underflows or overflows (1e-150, 1e90) they are zero and prove nothing.
            let expected = if (1e-30..1e30).contains(&scale) { 2000 } else { 0 };
            assert_eq!((apart, apart_leaves), (expected, expected), "scale {scale}");
        }
    }

    #[test]
    fn crossing_through_a_shared_corner_is_found() {
        // Two triangles sharing corner 0: the second one's far corners lie on both sides of the
        // first's plane and its far edge passes through the first: a crossing the plane test must
        // leave to the exact test. Lifted to one side, the same pair is proper and proven so.
        let p = vec![
            DVec3::ZERO,
            DVec3::new(4.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, -4.0),
            DVec3::new(1.0, 1.0, -1.0),
            DVec3::new(1.0, -1.0, -1.0),
        ];
        let cross = Mesh::from_triangles(p.clone(), vec![[0, 1, 2], [0, 3, 4]], SourceTag(0));
        assert!(check_fresh_triangles(&cross, &[true, true], None).is_err());
        assert!(check_fresh_triangles(&cross, &[false, true], None).is_err());
        let t = [p[0], p[1], p[2]];
        assert!(!beyond_plane(&t, p[3], p[4]));
        let mut q = p.clone();
        q[4] = DVec3::new(1.0, 0.5, -1.0);
        let lifted = Mesh::from_triangles(q.clone(), vec![[0, 1, 2], [0, 3, 4]], SourceTag(0));
        assert!(check_fresh_triangles(&lifted, &[true, true], None).is_ok());
        assert!(beyond_plane(&t, q[3], q[4]));
    }

    #[test]
    fn crossing_between_cap_and_cone_slivers_is_found() {
        // The coaxial revolve's worst crowd in miniature: a 2048-wedge annulus on the plane y = 0
        // and a ring of 2048 cone slivers hanging over it from the ring r = 0.8, every sliver of one
        // beside dozens of the other's in every fixed direction. As built they meet only at the
        // ring's vertices; one cone vertex pushed below the plane makes its slivers cross the
        // annulus, and the check must say so although the axes excuse nearly every other pair.
        let n = 2048;
        let ring = |r: f64, y: f64, k: usize| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            DVec3::new(r * a.cos(), y, -r * a.sin())
        };
        let mut p: Vec<DVec3> = Vec::new();
        let mut tris: Vec<[u32; 3]> = Vec::new();
        for k in 0..n {
            p.extend([ring(0.8, 0.0, k), ring(1.0, 0.0, k), ring(1.0, 0.5, k)]);
        }
        for k in 0..n {
            let (a, b) = (3 * k as u32, 3 * ((k + 1) % n) as u32);
            // Annulus (facing −y) and cone (facing the axis), sharing the inner ring.
            tris.extend([[a, b, a + 1], [b, b + 1, a + 1], [a, a + 2, b], [b, a + 2, b + 2]]);
        }
        let m = Mesh::from_triangles(p.clone(), tris.clone(), SourceTag(0));
        let all = vec![true; tris.len()];
        // With the hierarchy, and culled about the rings' axis, exactly or slightly off it.
        let frames = [
            Frame::along(DVec3::ZERO, DVec3::Y),
            Frame::along(DVec3::new(1e-4, 0.0, 0.0), DVec3::new(1e-5, 1.0, 0.0).normalize()),
        ];
        for axis in [None, Some(&frames[0]), Some(&frames[1])] {
            assert!(check_fresh_triangles(&m, &all, axis).is_ok());
            let mut bent = p.clone();
            bent[3 * 700 + 2].y = -0.5;
            let bent = Mesh::from_triangles(bent, tris.clone(), SourceTag(0));
            let BooleanError::Internal(e) = check_fresh_triangles(&bent, &all, axis).unwrap_err() else {
                panic!("not an internal error");
            };
            assert!(e.contains("the result intersects itself"), "{e}");
        }
    }
}
