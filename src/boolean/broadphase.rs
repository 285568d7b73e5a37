//! Stage 1 — broadphase: which (A triangle, B triangle) pairs may touch.
//!
//! Revolved bodies are made of long thin triangles (side strips spanning the height, cap fans meeting on
//! the axis) whose bounding boxes overlap quadratically. An adaptive kd split over the region where the two
//! meshes' boxes overlap sends each triangle only into the cells it really touches (separating-axis
//! triangle–box test), so a fan wedge occupies the few cells along it, not its whole box. Each child cell
//! is shrunk to where boxes of both sides meet, so empty space and one-sided regions cost nothing. Leaves
//! stop splitting when few pairs remain and emit only pairs whose boxes overlap. Every test is
//! conservative (boxes and separating distances carry a margin far above rounding), so a pair that touches
//! is never missed; pairs that do not touch are rejected exactly by the next stage.
//!
//! When the operands share an axis (coaxial revolved bodies, under any rigid motion) the kd split is
//! replaced by culling in cylindrical coordinates about it ([`super::frame`]): a radial sliver that
//! no axis-aligned cell can part from its neighbours spans one angular step there. On the
//! 2048-segment coaxial revolve that took 1.09M triangle–cell tests and 365k leaf pairs to 55k pairs
//! of bounds, each then given the same plane and edge tests as a kd leaf's pairs. Cap fans sharing
//! their centre (a tube: a cylinder minus a narrower one on the same caps) are paired there by their
//! arcs about that centre ([`super::hub`]), each wedge with its few neighbours: at 2048 segments,
//! instead of 8.4M pairs of wedges touching only at the centre.

use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use super::frame::{self, CylBounds, Frame};
use crate::geom::Aabb;
use crate::mesh::Mesh;

/// A leaf emits its pairs once it holds at most this many (A, B) combinations.
const LEAF_PAIRS: usize = 128;
/// A split whose child keeps every triangle of its parent this many times in a row stops (all triangles
/// meet at one point, as cap fans on a shared axis do: those pairs really touch).
const MAX_STALL: u32 = 6;
/// Hard depth limit of the kd split.
const MAX_DEPTH: u32 = 60;
/// Nodes with more triangles than this split their two halves in parallel.
const PARALLEL_MIN: usize = 2048;
/// Relative margin of every floating test, far above the rounding error of the few operations involved.
const REL_MARGIN: f64 = 2e-9;

/// All candidate pairs `(triangle of a, triangle of b)`, sorted and without duplicates. With `axis`
/// (the operands' common axis, [`frame::common_axis_and_hubs`]) they are culled about it where that pays.
/// The pairs of two triangles of one of `hubs` (fan centres both operands have, [`super::hub`]) whose
/// arcs about it are apart are left out: they touch at the hub only.
pub(crate) fn candidate_pairs(a: &Mesh, b: &Mesh, axis: Option<&Frame>, hubs: &[DVec3]) -> Vec<(u32, u32)> {
    let all_a = a.bbox();
    let all_b = b.bbox();
    let root = Aabb { min: all_a.min.max(all_b.min), max: all_a.max.min(all_b.max) };
    if a.triangles.is_empty() || b.triangles.is_empty() || root.is_empty() {
        return Vec::new();
    }
    let scale = all_a.min.abs().max(all_a.max.abs()).max(all_b.min.abs()).max(all_b.max.abs()).max_element();
    let margin = scale * REL_MARGIN + f64::MIN_POSITIVE;
    let grown = grow(&root, margin);
    // Only boxes at the root: a triangle's box meeting the overlap region is cheap to test and rejects
    // everything far away; the exact shape test starts with the first split. Only those triangles are
    // prepared (a `Tri` is about 180 bytes: on the 131k spheres, preparing all of both meshes was the
    // boolean's peak memory); the split works on their positions in `ta` / `tb`, whose boxes are kept
    // apart in `ba` / `bb` (see [`Sides`]).
    let near = |m: &Mesh| -> Vec<u32> {
        (0..m.triangles.len() as u32)
            .into_par_iter()
            .filter(|&t| Aabb::from_points(m.corners(t as usize)).overlaps(&grown))
            .collect()
    };
    let (ids_a, ids_b) = rayon::join(|| near(a), || near(b));
    let ((ta, ba), (tb, bb)) = rayon::join(|| prepared(a, &ids_a), || prepared(b, &ids_b));
    let sides = Sides { ta: &ta, tb: &tb, ba: &ba, bb: &bb, margin };
    let coaxial = axis.and_then(|f| sides.coaxial_pairs(f, a, b, &ids_a, &ids_b, hubs));
    let pairs = match coaxial {
        Some(p) => p,
        None => {
            let mut pairs = Vec::new();
            sides.split(root, (0..ta.len() as u32).collect(), (0..tb.len() as u32).collect(), 0, 0, &mut pairs);
            pairs
        }
    };
    drop((ta, tb, ba, bb));
    // Sorted as one integer key per pair (A triangle high, B low: the order of the pairs), cheaper to
    // compare than the pair, and the key made while mapping positions to triangles.
    let mut keys: Vec<u64> =
        pairs.par_iter().map(|&(x, y)| (ids_a[x as usize] as u64) << 32 | ids_b[y as usize] as u64).collect();
    drop(pairs);
    crate::mesh::vertex_sort::sort_by_first_key(&mut keys, |&k| (k >> 32) as u32);
    keys.dedup();
    keys.par_iter().map(|&k| ((k >> 32) as u32, k as u32)).collect()
}

/// A triangle, its (unnormalised) normal `(v1 − v0) × (v2 − v1)` and, once a split plane crosses its
/// box (kept apart, in [`Sides`]), the extent of its corners along the ten separating axes of [`touches`].
/// Those extents do not depend on the cell, so each box test only projects the cell's centre: the
/// triangle is tested against cells about a million times on a 2048-segment revolve, against ~16k
/// triangles. They are made on first use: most triangles of two fine meshes never straddle a split
/// plane (they leave the split with their cell once it is shrunk to where both sides' boxes meet), and
/// preparing them for every triangle near the overlap was half of the broadphase on the 131k spheres.
/// The edges are three subtractions and are recomputed.
#[derive(Debug)]
struct Tri {
    v: [DVec3; 3],
    n: DVec3,
    /// Filled by whichever thread first needs it; see [`LazyExtents`].
    ext: LazyExtents,
    /// The longest of [`Tri::edges`]: see [`long_edges_separate`].
    long: u8,
}

/// A triangle's extent along the separating axes of [`touches`] (the normal, then edge k × unit axis j
/// at `1 + 3k + j`), rounded outwards to f32.
#[derive(Debug)]
struct Extents {
    lo: [f32; 10],
    hi: [f32; 10],
}

/// [`Extents`] made on first use and kept, safe to share between the threads of the split. The value
/// depends on the triangle's corners only, so threads that race to make it store the same bits and
/// every answer is the same for any thread count. Plain atomics, not a `OnceLock`: they have no drop
/// glue, so freeing the prepared triangles stays one deallocation instead of a pass over all of them.
#[derive(Debug, Default)]
struct LazyExtents {
    ready: AtomicBool,
    /// `lo` then `hi`, as f32 bits.
    bits: [AtomicU32; 20],
}

impl LazyExtents {
    /// Makes the extents with `make` unless some thread already has; reads then go through
    /// [`LazyExtents::lo`] / [`LazyExtents::hi`], one axis at a time, as the test needs them (most box
    /// tests stop at the first axes, and copying all twenty out cost 2% of the coaxial revolve's
    /// instructions).
    fn ensure(&self, make: impl FnOnce() -> Extents) -> &LazyExtents {
        if !self.ready.load(Ordering::Acquire) {
            let x = make();
            for (b, v) in self.bits.iter().zip(x.lo.iter().chain(&x.hi)) {
                b.store(v.to_bits(), Ordering::Relaxed);
            }
            self.ready.store(true, Ordering::Release);
        }
        self
    }

    /// The lower end along axis `i`, of extents made by [`LazyExtents::ensure`].
    #[inline]
    fn lo(&self, i: usize) -> f64 {
        f32::from_bits(self.bits[i].load(Ordering::Relaxed)) as f64
    }

    /// The upper end along axis `i`, of extents made by [`LazyExtents::ensure`].
    #[inline]
    fn hi(&self, i: usize) -> f64 {
        f32::from_bits(self.bits[10 + i].load(Ordering::Relaxed)) as f64
    }
}

impl Extents {
    fn of(v: &[DVec3; 3], n: DVec3) -> Extents {
        let mut x = Extents { lo: [0.0; 10], hi: [0.0; 10] };
        let mut put = |i: usize, p: [f64; 3]| {
            x.lo[i] = f32_below(p[0].min(p[1]).min(p[2]));
            x.hi[i] = f32_above(p[0].max(p[1]).max(p[2]));
        };
        put(0, v.map(|p| n.dot(p)));
        for (k, e) in [v[1] - v[0], v[2] - v[1], v[0] - v[2]].into_iter().enumerate() {
            put(1 + 3 * k, v.map(|p| axis_x(e, p)));
            put(2 + 3 * k, v.map(|p| axis_y(e, p)));
            put(3 + 3 * k, v.map(|p| axis_z(e, p)));
        }
        x
    }
}

impl Tri {
    fn new(v: [DVec3; 3]) -> Tri {
        let n = (v[1] - v[0]).cross(v[2] - v[1]);
        let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]].map(|e| e.length_squared());
        let long = if e[0] >= e[1] && e[0] >= e[2] {
            0
        } else if e[1] >= e[2] {
            1
        } else {
            2
        };
        Tri { v, n, ext: LazyExtents::default(), long }
    }

    /// The extents along the separating axes of [`touches`], made on first use.
    fn extents(&self) -> &LazyExtents {
        self.ext.ensure(|| Extents::of(&self.v, self.n))
    }

    /// Edges `v1 − v0, v2 − v1, v0 − v2`.
    fn edges(&self) -> [DVec3; 3] {
        let v = &self.v;
        [v[1] - v[0], v[2] - v[1], v[0] - v[2]]
    }
}

/// The triangles `ids` of `m`, prepared, and their boxes, in that order.
fn prepared(m: &Mesh, ids: &[u32]) -> (Vec<Tri>, Vec<Aabb>) {
    let (mut tris, mut boxes) = (Vec::new(), Vec::new());
    ids.par_iter()
        .map(|&t| {
            let v = m.corners(t as usize);
            (Tri::new(v), Aabb::from_points(v))
        })
        .unzip_into_vecs(&mut tris, &mut boxes);
    (tris, boxes)
}

/// The triangles of both meshes, their boxes and the absolute margin of the floating tests.
///
/// The boxes are an array of their own, not a field of [`Tri`]: a split's partition reads only the
/// box of most triangles (those wholly on one side of the plane), and the first levels stream through
/// nearly all of them. In the 230-byte `Tri`s of before, each box was a cache miss of its own: that load was two
/// thirds of the partition's time and the partition the hottest function of the 131k spheres' boolean;
/// 48-byte boxes in a row are read as a stream.
struct Sides<'a> {
    ta: &'a [Tri],
    tb: &'a [Tri],
    ba: &'a [Aabb],
    bb: &'a [Aabb],
    margin: f64,
}

impl Sides<'_> {
    /// The pairs of positions in `ta` × `tb` that may touch, culled about the operands' common axis
    /// (`ids_a`, `ids_b`: their triangles in `a`, `b`), or `None` when that culling would not pay.
    ///
    /// Why nothing is missed: the cylindrical bounds hold each triangle grown by the margin
    /// ([`CylBounds::of`]), so a pair within the margin of each other has bounds that may meet, and
    /// [`frame::CylSweep::pairs`] visits every such pair; the tests it applies are those of
    /// [`Sides::leaf_pairs`].
    fn coaxial_pairs(
        &self,
        f: &Frame,
        a: &Mesh,
        b: &Mesh,
        ids_a: &[u32],
        ids_b: &[u32],
        hubs: &[DVec3],
    ) -> Option<Vec<(u32, u32)>> {
        let reach = frame::reach(&a.positions).max(frame::reach(&b.positions));
        let of = |m: &Mesh, ids: &[u32]| {
            CylBounds::of(f, &m.positions, ids.par_iter().map(|&t| m.triangles[t as usize]), self.margin, reach, hubs)
        };
        // Planes once per triangle (most triangles are in several pairs), made beside the bounds.
        let planes = |ts: &[Tri]| -> Vec<Plane> { ts.par_iter().map(Plane::of).collect() };
        let ((ca, cb), (pa, pb)) = rayon::join(
            || rayon::join(|| of(a, ids_a), || of(b, ids_b)),
            || rayon::join(|| planes(self.ta), || planes(self.tb)),
        );
        // The tests of a leaf in another order (the answer is the same): on a coaxial revolve the
        // planes part almost none of these pairs (52 of 55k on the 2048-segment bench) and the long
        // edges' direction 40%, so that goes first. They run inside the sweep, on the thread that found the
        // pair: the 55k pairs of bounds are never stored, nor passed over a second time.
        let keep = |x: u32, y: u32| {
            let (tx, ty) = (&self.ta[x as usize], &self.tb[y as usize]);
            grow(&self.ba[x as usize], self.margin).overlaps(&self.bb[y as usize])
                && !long_edges_separate(tx, ty, self.margin)
                && !pa[x as usize].one_side(&ty.v)
                && !pb[y as usize].one_side(&tx.v)
        };
        Some(frame::CylSweep::new(&ca, Some(&cb))?.pairs(keep))
    }

    /// Recursive kd split of `cell`; appends the (unsorted, possibly repeated) pairs of its leaves to
    /// `out` (one buffer per parallel branch: returning a vector per node copied every pair once per
    /// level on its way up). Every triangle of `la` and `lb` may touch `cell` (a superset is fine: it
    /// only adds candidates).
    fn split(&self, cell: Aabb, la: Vec<u32>, lb: Vec<u32>, depth: u32, stall: u32, out: &mut Vec<(u32, u32)>) {
        if la.is_empty() || lb.is_empty() {
            return;
        }
        if la.len() * lb.len() <= LEAF_PAIRS || depth >= MAX_DEPTH || stall >= MAX_STALL {
            self.leaf_pairs(&la, &lb, out);
            return;
        }
        let size = cell.size();
        let axis = if size.x >= size.y && size.x >= size.z {
            0
        } else if size.y >= size.z {
            1
        } else {
            2
        };
        let mid = 0.5 * (cell.min[axis] + cell.max[axis]);
        let (mut lo, mut hi) = (cell, cell);
        lo.max[axis] = mid;
        hi.min[axis] = mid;
        let (n_a, n_b) = (la.len(), lb.len());
        let part_a = || self.partition(self.ta, self.ba, &la, [&lo, &hi], axis, mid);
        let part_b = || self.partition(self.tb, self.bb, &lb, [&lo, &hi], axis, mid);
        // The first splits hold nearly every triangle and would run on one thread before the halves fork.
        let ([(a_lo, ua_lo), (a_hi, ua_hi)], [(b_lo, ub_lo), (b_hi, ub_hi)]) =
            if n_a + n_b > PARALLEL_MIN { rayon::join(part_a, part_b) } else { (part_a(), part_b()) };
        drop((la, lb));
        let go = |c: Aabb, (ca, ua): (Vec<u32>, Aabb), (cb, ub): (Vec<u32>, Aabb), out: &mut Vec<(u32, u32)>| {
            if ca.is_empty() || cb.is_empty() {
                return;
            }
            // Shrink the child to where boxes of both sides meet: a touching pair touches there.
            let tight = Aabb { min: c.min.max(ua.min).max(ub.min), max: c.max.min(ua.max).min(ub.max) };
            if tight.is_empty() {
                return;
            }
            let st = if ca.len() == n_a && cb.len() == n_b { stall + 1 } else { 0 };
            self.split(tight, ca, cb, depth + 1, st, out)
        };
        if n_a + n_b > PARALLEL_MIN {
            let mut y = Vec::new();
            rayon::join(|| go(lo, (a_lo, ua_lo), (b_lo, ub_lo), out), || go(hi, (a_hi, ua_hi), (b_hi, ub_hi), &mut y));
            out.extend(y);
        } else {
            go(lo, (a_lo, ua_lo), (b_lo, ub_lo), out);
            go(hi, (a_hi, ua_hi), (b_hi, ub_hi), out);
        }
    }

    /// The triangles of `list` that may touch each child cell, `cells[0]` below and `cells[1]` above
    /// the plane `axis = mid`, each with the union of their boxes (gathered here, while the boxes are
    /// in cache, instead of in a second pass).
    fn partition(
        &self,
        tris: &[Tri],
        boxes: &[Aabb],
        list: &[u32],
        cells: [&Aabb; 2],
        axis: usize,
        mid: f64,
    ) -> [(Vec<u32>, Aabb); 2] {
        let grown = cells.map(|c| grow(c, self.margin));
        let center = cells.map(|c| c.center());
        let half = cells.map(|c| c.size() * 0.5 + DVec3::splat(self.margin));
        let (mut lo, mut hi) = (Vec::with_capacity(list.len()), Vec::with_capacity(list.len()));
        let (mut u_lo, mut u_hi) = (Aabb::EMPTY, Aabb::EMPTY);
        for &i in list {
            let b = &boxes[i as usize];
            // A triangle lying wholly on one side of the split plane can only touch that child.
            if b.max[axis] < mid {
                if b.overlaps(&grown[0]) {
                    lo.push(i);
                    u_lo = u_lo.union(*b);
                }
                continue;
            }
            if b.min[axis] > mid {
                if b.overlaps(&grown[1]) {
                    hi.push(i);
                    u_hi = u_hi.union(*b);
                }
                continue;
            }
            let t = &tris[i as usize];
            let in_lo = b.overlaps(&grown[0]) && touches(t, center[0], half[0], self.margin);
            if in_lo {
                lo.push(i);
                u_lo = u_lo.union(*b);
            }
            // A straddler that may touch the parent but surely misses the lower child is kept above
            // untested: keeping it can only add candidates.
            if !in_lo || (b.overlaps(&grown[1]) && touches(t, center[1], half[1], self.margin)) {
                hi.push(i);
                u_hi = u_hi.union(*b);
            }
        }
        [(lo, u_lo), (hi, u_hi)]
    }

    /// The combinations of a leaf that may touch: boxes overlap, neither triangle lies clearly on one
    /// side of the other's plane, and the direction of their longest edges does not separate them ([`long_edges_separate`]).
    fn leaf_pairs(&self, la: &[u32], lb: &[u32], out: &mut Vec<(u32, u32)>) {
        // Planes are computed once per triangle of the leaf, not once per combination.
        let planes_b: Vec<Plane> = lb.iter().map(|&y| Plane::of(&self.tb[y as usize])).collect();
        for &x in la {
            let tx = &self.ta[x as usize];
            let bx = grow(&self.ba[x as usize], self.margin);
            let px = Plane::of(tx);
            for (&y, py) in lb.iter().zip(&planes_b) {
                let ty = &self.tb[y as usize];
                if bx.overlaps(&self.bb[y as usize])
                    && !px.one_side(&ty.v)
                    && !py.one_side(&tx.v)
                    && !long_edges_separate(tx, ty, self.margin)
                {
                    out.push((x, y));
                }
            }
        }
    }
}

/// Relative error bound of the f64 plane-side value below (thousands of times the worst-case rounding
/// of its dozen operations, so the filter is safe with a wide margin).
const SIDE_REL_ERR: f64 = 1e-12;
/// Absolute floor of that bound, for coordinates whose products reach the subnormal range (the side
/// value multiplies a product of two differences by a third, as a determinant does).
const SIDE_ABS_ERR: f64 = crate::geom::UNDERFLOW_FLOOR;

/// [`Plane::one_side`] of the plane of `t`.
#[cfg(test)]
fn one_side(t: &Tri, p: &[DVec3; 3]) -> bool {
    Plane::of(t).one_side(p)
}

/// The plane of a triangle for [`Plane::one_side`]: a point on it, its (unnormalised) normal and the
/// error factor of the side value.
struct Plane {
    o: DVec3,
    n: DVec3,
    k: f64,
}

fn norm1(v: DVec3) -> f64 {
    v.x.abs() + v.y.abs() + v.z.abs()
}

impl Plane {
    fn of(t: &Tri) -> Plane {
        let e = t.edges();
        Plane { o: t.v[0], n: t.n, k: SIDE_REL_ERR * norm1(e[0]) * norm1(e[1]) }
    }

    /// True when all three points lie strictly on one side of the plane, decided by f64 values whose
    /// rounding error is bounded far below the margin (so `true` agrees with exact `orient3d`); a point
    /// within the margin answers `false`, and the exact stage decides.
    fn one_side(&self, p: &[DVec3; 3]) -> bool {
        let side = |q: DVec3| {
            let d = q - self.o;
            let s = self.n.dot(d);
            let err = self.k * norm1(d) + SIDE_ABS_ERR;
            if s > err {
                1
            } else if s < -err {
                -1
            } else {
                0
            }
        };
        let s0 = side(p[0]);
        s0 != 0 && side(p[1]) == s0 && side(p[2]) == s0
    }
}

/// True when the direction `longest edge of s × longest edge of t` separates the two triangles by more
/// than `margin` (scaled by the direction's 1-norm, far above the rounding of the projections); a pair
/// it does not part goes on to the exact intersection, which finds it apart if it is.
///
/// With the two normals (tested exactly before) the nine edge × edge directions are all the separating
/// axes of two triangles (except in-plane ones for coplanar pairs), but only this one is worth its
/// evaluation: the pairs that get here are mostly slivers crossing each other's planes beside each other
/// (a cap wedge and a cone strip a few segments apart at their ring), which the plane through one long
/// edge parallel to the other's parts. Over the 1,800 booleans of the generated corpus it parted
/// 2,031,396 of the 2,032,095 pairs any of the nine parts (every one of them on the coaxial revolve and
/// the offset spheres), while the other eight were evaluated in vain on the 3.2 million pairs none
/// parts (coaxial 2048: 28M instructions of the broadphase's 75M).
fn long_edges_separate(s: &Tri, t: &Tri, margin: f64) -> bool {
    let edge = |x: &Tri| {
        let k = x.long as usize;
        x.v[(k + 1) % 3] - x.v[k]
    };
    let a = edge(s).cross(edge(t));
    let (p0, p1, p2) = (a.dot(s.v[0]), a.dot(s.v[1]), a.dot(s.v[2]));
    let (q0, q1, q2) = (a.dot(t.v[0]), a.dot(t.v[1]), a.dot(t.v[2]));
    let (pmin, pmax) = (p0.min(p1).min(p2), p0.max(p1).max(p2));
    let (qmin, qmax) = (q0.min(q1).min(q2), q0.max(q1).max(q2));
    // Overlapping projections (most pairs) are not parted by any margin: `tol ≥ 0`, so `qmax + tol`
    // rounds to at least `qmax`. Only the others pay for `tol`.
    if pmin <= qmax && qmin <= pmax {
        return false;
    }
    let tol = margin * (a.x.abs() + a.y.abs() + a.z.abs());
    pmin > qmax + tol || qmin > pmax + tol
}

fn grow(b: &Aabb, m: f64) -> Aabb {
    Aabb { min: b.min - DVec3::splat(m), max: b.max + DVec3::splat(m) }
}

/// Projection of `p` on `e × X = (0, e.z, −e.y)`.
#[inline]
fn axis_x(e: DVec3, p: DVec3) -> f64 {
    e.z * p.y - e.y * p.z
}

/// Projection of `p` on `e × Y = (−e.z, 0, e.x)`.
#[inline]
fn axis_y(e: DVec3, p: DVec3) -> f64 {
    e.x * p.z - e.z * p.x
}

/// Projection of `p` on `e × Z = (e.y, −e.x, 0)`.
#[inline]
fn axis_z(e: DVec3, p: DVec3) -> f64 {
    e.y * p.x - e.x * p.y
}

/// Conservative separating-axis test (Akenine-Möller) of a triangle against the box `center ± half`,
/// whose own three axes the caller has already tested: false only when the triangle's normal or one of
/// the nine edge × axis directions separates them by more than `margin` (scaled by the axis' 1-norm).
/// The triangle's extents along the axes are computed once in absolute coordinates ([`Extents::of`]); their
/// rounding, and that of the centre's projection, is a few ulps of `1-norm × scale`, far below the margin.
fn touches(t: &Tri, center: DVec3, half: DVec3, margin: f64) -> bool {
    let n = t.n;
    let x = t.extents();
    let c = n.dot(center);
    let r = half.x * n.x.abs() + half.y * n.y.abs() + half.z * n.z.abs() + margin * norm1(n);
    if apart(x.lo(0) - c, x.hi(0) - c, r) {
        return false;
    }
    for (k, e) in t.edges().into_iter().enumerate() {
        let (ex, ey, ez) = (e.x.abs(), e.y.abs(), e.z.abs());
        let tol_e = margin * (ex + ey + ez);
        let i = 1 + 3 * k;
        let c = axis_x(e, center);
        if apart(x.lo(i) - c, x.hi(i) - c, half.y * ez + half.z * ey + tol_e) {
            return false;
        }
        let c = axis_y(e, center);
        if apart(x.lo(i + 1) - c, x.hi(i + 1) - c, half.x * ez + half.z * ex + tol_e) {
            return false;
        }
        let c = axis_z(e, center);
        if apart(x.lo(i + 2) - c, x.hi(i + 2) - c, half.x * ey + half.y * ex + tol_e) {
            return false;
        }
    }
    true
}

/// The largest f32 at or below `x` (−∞ below the f32 range): an extent's lower end stored in half the
/// memory, only ever widening the interval, so a test on it stays conservative. The precomputed
/// extents were most of the boolean's peak memory on large inputs.
pub(super) fn f32_below(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x {
        f.next_down()
    } else {
        f
    }
}

/// The smallest f32 at or above `x` (+∞ above the f32 range); see [`f32_below`].
pub(super) fn f32_above(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        f.next_up()
    } else {
        f
    }
}

/// The interval `[lo, hi]` (relative to the cell's centre) lies beyond `±r`.
#[inline]
fn apart(lo: f64, hi: f64, r: f64) -> bool {
    lo > r || hi < -r
}

/// [`touches`] for a bare triangle and a closed box, including the box's own axes, with a margin
/// relative to the coordinates involved.
#[cfg(test)]
fn triangle_touches_box(p: &[DVec3; 3], cell: &Aabb) -> bool {
    let scale = p[0].abs().max(p[1].abs()).max(p[2].abs()).max(cell.min.abs()).max(cell.max.abs()).max_element();
    let margin = scale * REL_MARGIN + f64::MIN_POSITIVE;
    let t = Tri::new(*p);
    Aabb::from_points(*p).overlaps(&grow(cell, margin))
        && touches(&t, cell.center(), cell.size() * 0.5 + DVec3::splat(margin), margin)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boolean::intersect::{intersect_pair, Operands};
    use crate::mesh::test_shapes::random_point;
    use crate::mesh::test_shapes::{cube, cube_at};
    use crate::mesh::{triangles_meet_improperly, uv_sphere, SourceTag};
    use crate::profile::Profile;
    use crate::revolve::{revolve, RevolveOptions};
    use glam::DMat4;

    fn tri(v: [DVec3; 3]) -> Tri {
        Tri::new(v)
    }

    #[test]
    fn thin_wedge_misses_box_beside_it() {
        // A wedge from the origin along the diagonal; its bounding box covers the cell, the triangle does not.
        let wedge = [DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0), DVec3::new(1.01, 0.0, 0.99)];
        let cell = Aabb { min: DVec3::new(0.8, -0.1, 0.0), max: DVec3::new(1.0, 0.1, 0.2) };
        assert!(!triangle_touches_box(&wedge, &cell));
        let on = Aabb { min: DVec3::new(0.4, -0.1, 0.4), max: DVec3::new(0.6, 0.1, 0.6) };
        assert!(triangle_touches_box(&wedge, &on));
    }

    #[test]
    fn extents_are_made_on_first_use_and_kept() {
        let t = tri([DVec3::new(0.1, -2.0, 3.0), DVec3::new(1.7, 0.3, -0.2), DVec3::new(-0.4, 1.1, 0.9)]);
        assert!(!t.ext.ready.load(Ordering::Relaxed));
        let direct = Extents::of(&t.v, t.n);
        t.extents();
        assert!(t.ext.ready.load(Ordering::Relaxed));
        // The kept values are read back, not made again: a maker that gives other values is not called.
        let kept = t.ext.ensure(|| Extents { lo: [f32::NAN; 10], hi: [f32::NAN; 10] });
        for i in 0..10 {
            assert_eq!(kept.lo(i), direct.lo[i] as f64);
            assert_eq!(kept.hi(i), direct.hi[i] as f64);
        }
        assert!((0..10).all(|i| direct.lo[i] <= direct.hi[i]));
    }

    #[test]
    fn touching_cubes_give_pairs_disjoint_give_none() {
        let a = cube(1.0);
        let far = cube_at(DVec3::splat(3.0), 1.0);
        assert!(candidate_pairs(&a, &far, None, &[]).is_empty());
        let touching = cube_at(DVec3::new(1.0, 0.0, 0.0), 1.0);
        let pairs = candidate_pairs(&a, &touching, None, &[]);
        assert!(!pairs.is_empty());
        assert!(pairs.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn pair_filters_reject_clear_separation_only() {
        let a = tri([DVec3::ZERO, DVec3::X, DVec3::Y]);
        // Wholly above the plane z = 0, then touching it at one corner.
        let above = [DVec3::new(0.2, 0.2, 0.5), DVec3::new(0.3, 0.2, 0.7), DVec3::new(0.2, 0.4, 0.6)];
        assert!(one_side(&a, &above));
        let touching = [DVec3::new(0.2, 0.2, 0.0), above[1], above[2]];
        assert!(!one_side(&a, &touching));
        // A vertical triangle in the plane y = 1/4 beyond A: each crosses the other's plane, the two
        // crossings lie apart on the common line, so only an edge × edge direction (here the long edges') separates them.
        let beside = tri([DVec3::new(2.0, 0.25, -1.0), DVec3::new(3.0, 0.25, -1.0), DVec3::new(2.5, 0.25, 1.0)]);
        assert!(!one_side(&a, &beside.v) && !one_side(&beside, &a.v));
        assert!(long_edges_separate(&a, &beside, 1e-9));
        // Moved over A it crosses it, and nothing may reject it.
        let on = tri(beside.v.map(|p| p - DVec3::new(2.0, 0.0, 0.0)));
        assert!(!long_edges_separate(&a, &on, 1e-9) && !one_side(&a, &on.v) && !one_side(&on, &a.v));
    }

    #[test]
    fn pair_filters_keep_every_pair_sharing_a_point_at_any_scale() {
        let mut seed = 7u64;
        for scale in [1e-150, 1e-3, 1.0, 1e6, 1e90] {
            let margin = scale * REL_MARGIN;
            for _ in 0..2000 {
                let a = tri([
                    random_point(&mut seed, scale),
                    random_point(&mut seed, scale),
                    random_point(&mut seed, scale),
                ]);
                let b = tri([a.v[(seed % 3) as usize], random_point(&mut seed, scale), random_point(&mut seed, scale)]);
                assert!(!one_side(&a, &b.v) && !one_side(&b, &a.v), "{a:?} {b:?}", a = a.v, b = b.v);
                assert!(!long_edges_separate(&a, &b, margin), "{a:?} {b:?}", a = a.v, b = b.v);
            }
        }
    }

    /// Asserts that the candidates of `a` and `b` hold every pair the exact test finds intersecting
    /// (brute force over all pairs), but those of a shared fan centre that touch only there, and not
    /// too many more; returns the number of candidates.
    fn assert_superset_of_exact(a: &Mesh, b: &Mesh) -> usize {
        let ops = Operands { mesh: [a, b] };
        let (axis, hubs) = frame::common_axis_and_hubs(a, b);
        let pairs = candidate_pairs(a, b, axis.as_ref(), &hubs);
        assert!(pairs.windows(2).all(|w| w[0] < w[1]));
        let at_hub_only = |x: u32, y: u32| {
            let (t, u) = (a.corners(x as usize), b.corners(y as usize));
            let shared: Vec<&DVec3> = t.iter().filter(|p| u.contains(p)).collect();
            shared.len() == 1 && hubs.contains(shared[0]) && !triangles_meet_improperly(&t, &u)
        };
        let mut exact = Vec::new();
        for x in 0..a.triangles.len() as u32 {
            for y in 0..b.triangles.len() as u32 {
                if intersect_pair(&ops, x, y).is_some() && !at_hub_only(x, y) {
                    exact.push((x, y));
                }
            }
        }
        assert!(!exact.is_empty());
        for p in &exact {
            assert!(pairs.binary_search(p).is_ok(), "missed {p:?}");
        }
        assert!(pairs.len() < 4 * exact.len(), "{} candidates for {} pairs", pairs.len(), exact.len());
        pairs.len()
    }

    #[test]
    fn candidates_hold_every_intersecting_pair() {
        // Brute force with the exact pair test over all pairs of two offset spheres and of a sphere and
        // a rotated copy sharing its centre (many long thin triangles near the poles).
        let a = uv_sphere(DVec3::ZERO, 1.0, 24, 12, SourceTag(1)).expect("sphere");
        let moved = a.transformed(&(DMat4::from_translation(DVec3::new(0.5, 0.3, 0.2)) * DMat4::from_rotation_x(0.7)));
        let turned = a.transformed(&DMat4::from_rotation_z(0.4));
        for b in [moved, turned] {
            assert_superset_of_exact(&a, &b);
        }
    }

    /// The open profile through `pts` (r, h), sharp corners.
    fn profile(pts: &[(f64, f64)]) -> Profile {
        Profile {
            points: pts.iter().map(|&(r, h)| crate::profile::ProfilePoint { r, h, smooth: false }).collect(),
            closed: false,
        }
    }

    /// A rigid motion about a tilted axis by an angle no float rotation holds exactly.
    fn tilted() -> DMat4 {
        DMat4::from_translation(DVec3::new(0.4, -1.1, 0.7))
            * DMat4::from_axis_angle(DVec3::new(2.0, -1.0, 3.0).normalize(), 1.1)
    }

    #[test]
    fn candidates_hold_every_intersecting_pair_of_coaxial_revolves() {
        // The bench's coaxial case at a brute-forceable size: cap fans against cone strips sharing the
        // axis, the worst fit of axis-aligned cells (every wedge's box overlaps a quadrant of strips).
        let cylinder = profile(&[(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0)]);
        let cutter = profile(&[(0.0, -0.5), (0.6, -0.5), (1.2, 1.0), (0.0, 2.5)]);
        // 7 segments take the kd split, more are culled about the common axis (found here along +Y
        // and along a tilted axis after a rigid motion).
        let motion = tilted();
        for segments in [7, 48, 96] {
            let opts = |tag| RevolveOptions { segments, sweep: None, tag: SourceTag(tag), tolerance: None };
            let a = revolve(&cylinder, &opts(1)).expect("cylinder");
            let b = revolve(&cutter, &opts(2)).expect("cutter");
            assert_eq!(frame::common_axis_and_hubs(&a, &b).0.is_some(), segments > 7);
            assert_superset_of_exact(&a, &b);
            let (ma, mb) = (a.transformed(&motion), b.transformed(&motion));
            assert_eq!(frame::common_axis_and_hubs(&ma, &mb).0.is_some(), segments > 7);
            assert_superset_of_exact(&ma, &mb);
        }
    }

    #[test]
    fn a_tubes_cap_fans_pair_only_with_neighbours_at_their_shared_centres() {
        // A cylinder minus a narrower one on the same caps: both cap fans meet at each shared centre,
        // where every wedge of one touches every wedge of the other. Only the pairs that may meet
        // beyond the centre are candidates (about two per wedge), in place and under a rigid motion
        // (where the rounded fans are not quite flat and nothing is coplanar).
        let outer = profile(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        let bore = profile(&[(0.0, 0.0), (0.5, 0.0), (0.5, 1.0), (0.0, 1.0)]);
        let motion = tilted();
        let segments = 96;
        let opts = |tag| RevolveOptions { segments, sweep: None, tag: SourceTag(tag), tolerance: None };
        let a = revolve(&outer, &opts(1)).expect("cylinder");
        let b = revolve(&bore, &opts(2)).expect("bore");
        for (a, b) in [(a.clone(), b.clone()), (a.transformed(&motion), b.transformed(&motion))] {
            assert_eq!(frame::common_axis_and_hubs(&a, &b).1.len(), 2);
            // Without the hubs: all n² wedge pairs of each cap.
            let n = segments as usize;
            assert!(candidate_pairs(&a, &b, frame::common_axis_and_hubs(&a, &b).0.as_ref(), &[]).len() > 2 * n * n);
            let kept = assert_superset_of_exact(&a, &b);
            assert!(kept < 24 * n, "{kept} candidates");
        }
    }
}
