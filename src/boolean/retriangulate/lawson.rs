//! A small constrained triangulation of one cut triangle.
//!
//! Spade's Delaunay insertion spent most of the cut triangles' time in its `incircle` tests, many of
//! them exact ties (the points of a cut often lie exactly on a circle) that cost the slow adaptive
//! path, and in its general machinery, sized for large triangulations. A cut triangle holds a handful
//! of points, and needs a *valid* constrained triangulation — the same vertex set, every cut an edge,
//! no zero-area triangle — of Delaunay shape. This one:
//!
//! 1. splits the reference triangle at the points of its edges, in order along each edge (each lies
//!    inside the one hull edge that spans it: no search), then at the interior points (located by exact
//!    `orient2d` among the few triangles);
//! 2. inserts each cut by Sloan's flips of the edges that cross it properly;
//! 3. flips (Lawson) every other edge whose quad is strictly convex and whose opposite point lies
//!    strictly inside the circle: the float `incircle` decides beyond Shewchuk's first error bound,
//!    the exact one within it; an exact tie stays. This converges to the constrained Delaunay
//!    triangulation, the one spade builds wherever no four points are cocircular.
//!
//! Validity: every triangle it makes is checked strictly counter-clockwise by exact `orient2d`, and
//! every step replaces a region by a tiling of the same region (a split at a point inside a triangle
//! or an edge, a flip of a strictly convex quad), so the result tiles the reference triangle with
//! positive triangles on exactly the given points. A cut is an edge once inserted and never flipped.
//! Anything it does not handle — a point on a cut, two cuts crossing, a point on an existing vertex,
//! a step budget exceeded — returns `false`, and the caller uses spade, which reports those cases.

use glam::DVec2;

use crate::geom::{orient2d, Sign};

/// Shewchuk's first error bound of the float `incircle` (as in `robust`): `(10 + 96ε)ε` times the
/// permanent, with ε = 2⁻⁵³; beyond it the float determinant has the exact sign.
const ICC_ERRBOUND_A: f64 = (10.0 + 96.0 * f64::EPSILON / 2.0) * f64::EPSILON / 2.0;

/// Whether `d` is strictly inside the circle through `a b c` (counter-clockwise), where the float
/// determinant's sign is certain; `None` within its error bound.
fn in_circle(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Option<bool> {
    let (adx, ady) = (a.x - d.x, a.y - d.y);
    let (bdx, bdy) = (b.x - d.x, b.y - d.y);
    let (cdx, cdy) = (c.x - d.x, c.y - d.y);
    let (bdxcdy, cdxbdy) = (bdx * cdy, cdx * bdy);
    let alift = adx * adx + ady * ady;
    let (cdxady, adxcdy) = (cdx * ady, adx * cdy);
    let blift = bdx * bdx + bdy * bdy;
    let (adxbdy, bdxady) = (adx * bdy, bdx * ady);
    let clift = cdx * cdx + cdy * cdy;
    let det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * alift
        + (cdxady.abs() + adxcdy.abs()) * blift
        + (adxbdy.abs() + bdxady.abs()) * clift;
    let bound = ICC_ERRBOUND_A * permanent;
    if det > bound {
        Some(true)
    } else if det < -bound {
        Some(false)
    } else {
        None
    }
}

/// True when `d` is strictly inside the circle through `a b c` (counter-clockwise), exactly.
fn exactly_in_circle(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let p = |v: DVec2| robust::Coord { x: v.x, y: v.y };
    robust::incircle(p(a), p(b), p(c), p(d)) > 0.0
}

/// A point's side of the cut being inserted, not computed yet.
const UNKNOWN: i32 = i32::MIN;

/// The most points [`Lawson::build`] takes.
const MAX_POINTS: usize = 256;

/// Where directed edge `u → w` is in [`Lawson::edge_at`]. Every point index is below
/// [`MAX_POINTS`] = 2⁸ ([`Lawson::build`] refuses more points), so its low byte is the index itself.
fn slot(u: u32, w: u32) -> usize {
    (u as u8 as usize) << 8 | w as u8 as usize
}

/// One worker's triangulation buffers, reused from one cut triangle to the next.
pub(super) struct Lawson {
    /// Triangles as indices into the points, counter-clockwise.
    tris: Vec<[u32; 3]>,
    /// Cut edges (sorted index pairs): never flipped.
    fixed: Vec<[u32; 2]>,
    /// Edges to look at (Sloan's crossing edges, then Lawson's candidates), first in first out from
    /// `head`: a vector read from a cursor, which a few dozen edges per triangle never wrap.
    queue: Vec<[u32; 2]>,
    /// The next edge of `queue` to take.
    head: usize,
    /// Per point, the side of the cut being inserted it lies on, [`UNKNOWN`] until needed.
    side: Vec<i32>,
    /// Directed edge `u → w` at [`slot`]`(u, w)`: `4 t + j` for the triangle `t` that had it at
    /// position `j` when last written. Never cleared: [`Lawson::find`] checks an entry against the
    /// triangle, and every edge that exists was written when its triangle was. A fixed table of
    /// [`MAX_POINTS`]² entries, so that a slot is in range by its type (no bounds check on the
    /// triangulation's most frequent access); `u16` since `4 t + j < 4 · 2 · MAX_POINTS`.
    edge_at: Box<[u16; MAX_POINTS * MAX_POINTS]>,
    /// The number of points of the current triangulation.
    n: usize,
    /// Per point, the next point along the hull (the reference triangle's boundary, counter-clockwise),
    /// `u32::MAX` for a point inside: the hull edges are exactly these pairs.
    hull_next: Vec<u32>,
}

impl Default for Lawson {
    fn default() -> Self {
        // Built on the heap: 128 KiB would be a large stack frame.
        let edge_at = vec![u16::MAX; MAX_POINTS * MAX_POINTS]
            .into_boxed_slice()
            .try_into()
            .unwrap_or_else(|_| unreachable!("a boxed slice of MAX_POINTS² entries is a boxed array of them"));
        Lawson {
            tris: Vec::new(),
            fixed: Vec::new(),
            queue: Vec::new(),
            head: 0,
            side: Vec::new(),
            edge_at,
            n: 0,
            hull_next: Vec::new(),
        }
    }
}

impl Lawson {
    /// Triangulates `pts`: the reference triangle's corners at 0, 1, 2 (counter-clockwise), then
    /// `on_edge[k]` points inside edge k (corner k → corner k + 1) in order from corner k, then points
    /// strictly inside; `cuts` (index pairs) become edges. `false` when it cannot (see the module doc).
    pub(super) fn build(&mut self, pts: &[DVec2], on_edge: [usize; 3], cuts: &[[u32; 2]]) -> bool {
        self.constrained(pts, on_edge, cuts) && self.legalize(pts)
    }

    /// Steps 1 and 2 of [`Lawson::build`]: the points inserted, the cuts made edges.
    fn constrained(&mut self, pts: &[DVec2], on_edge: [usize; 3], cuts: &[[u32; 2]]) -> bool {
        // A cut triangle holds a handful of points; a huge one (more than `edge_at` indexes) goes to
        // spade. Fewer than three is no triangle.
        if pts.len() > MAX_POINTS || pts.len() < 3 {
            return false;
        }
        self.n = pts.len();
        self.tris.clear();
        self.fixed.clear();
        self.push([0, 1, 2]);
        if !ccw(pts, 0, 1, 2) {
            return false;
        }
        let mut next = 3u32;
        self.hull_next.clear();
        self.hull_next.resize(pts.len(), u32::MAX);
        for (k, &n) in on_edge.iter().enumerate() {
            let end = ((k + 1) % 3) as u32;
            let mut last = k as u32;
            for _ in 0..n {
                if next as usize >= pts.len() {
                    return false;
                }
                let p = next;
                next += 1;
                // Points go in along the edge, so this one lies inside the hull edge `last → end`.
                let Some((t, j)) = self.find(last, end) else {
                    return false;
                };
                let o = self.tris[t][PREV[j]];
                if !(ccw(pts, last, p, o) && ccw(pts, p, end, o)) {
                    return false;
                }
                self.set(t, [last, p, o]);
                self.push([p, end, o]);
                self.hull_next[last as usize] = p;
                last = p;
            }
            self.hull_next[last as usize] = end;
        }
        if next as usize > pts.len() {
            return false;
        }
        for p in next..pts.len() as u32 {
            if !self.insert_inside(pts, p) {
                return false;
            }
        }
        cuts.iter().all(|&[a, b]| self.constrain(pts, a, b))
    }

    /// The triangles, as indices into the points given to [`Lawson::build`], counter-clockwise.
    pub(super) fn triangles(&self) -> &[[u32; 3]] {
        &self.tris
    }

    /// The triangle (index into [`Lawson::triangles`]) holding directed edge `u → w` after a build,
    /// and the position of `u` in it.
    pub(super) fn face_of(&self, u: u32, w: u32) -> Option<(usize, usize)> {
        if u as usize >= self.n || w as usize >= self.n {
            return None;
        }
        self.find(u, w)
    }

    /// The triangle holding directed edge `u → w`, and the position of `u` in it (checked against
    /// the triangle, so a stale entry, or an index past [`MAX_POINTS`] that [`slot`] wraps, finds none).
    fn find(&self, u: u32, w: u32) -> Option<(usize, usize)> {
        let e = self.edge_at[slot(u, w)] as usize;
        let (t, j) = (e >> 2, e & 3);
        let x = self.tris.get(t)?;
        (j < 3 && x[j] == u && x[NEXT[j]] == w).then_some((t, j))
    }

    /// Writes triangle `t` and its edges.
    fn set(&mut self, t: usize, x: [u32; 3]) {
        self.tris[t] = x;
        for j in 0..3 {
            self.edge_at[slot(x[j], x[NEXT[j]])] = (4 * t + j) as u16;
        }
    }

    #[inline]
    fn push(&mut self, x: [u32; 3]) {
        self.tris.push(x);
        self.set(self.tris.len() - 1, x);
    }

    fn is_fixed(&self, u: u32, w: u32) -> bool {
        self.fixed.contains(&[u.min(w), u.max(w)])
    }

    /// Whether `u`–`w` is a hull edge: consecutive along the boundary, which no step changes (points
    /// go strictly inside, flips are of interior edges).
    fn is_hull(&self, u: u32, w: u32) -> bool {
        self.hull_next[u as usize] == w || self.hull_next[w as usize] == u
    }

    /// Queues `u`–`w` for [`Lawson::legalize`] unless it is a cut or a hull edge, which it would pass
    /// over when it took them (neither set changes there): the order of the rest is the same.
    fn queue_flip(&mut self, u: u32, w: u32) {
        if !self.is_hull(u, w) && !self.is_fixed(u, w) {
            self.queue.push([u, w]);
        }
    }

    /// Splits the triangle (or the two across the edge) holding point `p`, strictly inside the hull.
    fn insert_inside(&mut self, pts: &[DVec2], p: u32) -> bool {
        let at = pts[p as usize];
        let side = |x: &[u32; 3], k: usize| orient2d(pts[x[k] as usize], pts[x[NEXT[k]] as usize], at).as_i32();
        // The signs in order, stopping at the first negative one (the triangle is not it).
        let found = self.tris.iter().enumerate().find_map(|(t, x)| {
            let s0 = side(x, 0);
            if s0 < 0 {
                return None;
            }
            let s1 = side(x, 1);
            if s1 < 0 {
                return None;
            }
            let s2 = side(x, 2);
            (s2 >= 0).then_some((t, [s0, s1, s2]))
        });
        let Some((t, s)) = found else {
            return false;
        };
        let [a, b, c] = self.tris[t];
        match s.iter().filter(|&&v| v == 0).count() {
            0 => {
                // Strictly inside: the three signs just computed are the three new triangles'.
                self.set(t, [a, b, p]);
                self.push([b, c, p]);
                self.push([c, a, p]);
                true
            }
            1 => {
                let k = s.iter().position(|&v| v == 0).unwrap_or(0);
                let (u, w, x) = (self.tris[t][k], self.tris[t][NEXT[k]], self.tris[t][PREV[k]]);
                let Some((t2, j2)) = self.find(w, u) else {
                    return false;
                };
                let y = self.tris[t2][PREV[j2]];
                if !(ccw(pts, u, p, x) && ccw(pts, p, w, x) && ccw(pts, w, p, y) && ccw(pts, p, u, y)) {
                    return false;
                }
                self.set(t, [u, p, x]);
                self.set(t2, [w, p, y]);
                self.push([p, w, x]);
                self.push([p, u, y]);
                true
            }
            // On a vertex: two points at one position, which spade reports.
            _ => false,
        }
    }

    /// Makes `a`–`b` an edge by flipping the edges that cross it (Sloan), and fixes it.
    fn constrain(&mut self, pts: &[DVec2], a: u32, b: u32) -> bool {
        if a == b || a as usize >= pts.len() || b as usize >= pts.len() {
            return false;
        }
        if self.find(a, b).is_some() || self.find(b, a).is_some() {
            self.fix(a, b);
            return true;
        }
        let (pa, pb) = (pts[a as usize], pts[b as usize]);
        self.side.clear();
        self.side.resize(pts.len(), UNKNOWN);
        if !self.crossed_edges(pts, a, b) {
            // A point on the open segment would split the cut (spade's case), or the walk met a
            // triangulation that cannot be.
            return false;
        }
        if self.queue.is_empty() || self.queue.iter().any(|&[u, w]| self.is_fixed(u, w)) {
            // Crossing another cut: spade's case.
            return false;
        }
        let budget = 64 + 8 * pts.len() * pts.len();
        let mut steps = 0;
        while let Some([u, w]) = self.pop() {
            steps += 1;
            if steps > budget {
                return false;
            }
            let (Some((t1, j1)), Some((t2, j2))) = (self.find(u, w), self.find(w, u)) else {
                return false;
            };
            let (x, y) = (self.tris[t1][PREV[j1]], self.tris[t2][PREV[j2]]);
            if ccw(pts, u, y, x) && ccw(pts, y, w, x) {
                self.set(t1, [u, y, x]);
                self.set(t2, [y, w, x]);
                if self.crosses(pts, pa, pb, x, y) {
                    self.queue.push([x, y]);
                }
            } else {
                self.queue.push([u, w]);
            }
        }
        if self.find(a, b).is_none() && self.find(b, a).is_none() {
            return false;
        }
        self.fix(a, b);
        true
    }

    /// The side of the cut's line `pa → pb` point `v` lies on (`orient2d` as −1, 0, 1), computed at
    /// most once per cut: a cut's walk and flips meet only the points of the triangles it crosses.
    fn side_of(&mut self, pts: &[DVec2], pa: DVec2, pb: DVec2, v: u32) -> i32 {
        let s = &mut self.side[v as usize];
        if *s == UNKNOWN {
            *s = orient2d(pa, pb, pts[v as usize]).as_i32();
        }
        *s
    }

    /// Whether edge `u`–`w` crosses the cut `pa`–`pb` properly: its ends strictly on either side of
    /// the cut's line (so neither is an end of the cut, which lie on it), and the cut's ends strictly
    /// on either side of its line. The first test, cheap and cached, rules out most edges.
    fn crosses(&mut self, pts: &[DVec2], pa: DVec2, pb: DVec2, u: u32, w: u32) -> bool {
        self.side_of(pts, pa, pb, u) * self.side_of(pts, pa, pb, w) < 0
            && orient2d(pts[u as usize], pts[w as usize], pa).as_i32()
                * orient2d(pts[u as usize], pts[w as usize], pb).as_i32()
                < 0
    }

    /// Queues the edges that cross the segment `a`–`b` (not an edge) properly, found by walking from
    /// `a` across them to `b`, in the order of their directed copy `min → max` in the triangles
    /// (`4 t + j`): the order a scan of all triangles finds them in, on which Sloan's flips (and so
    /// the triangles) depend. `false` when the walk meets a point on the open segment, which would
    /// split the cut (spade's case), or cannot go on (no triangulation does that).
    ///
    /// Every edge the open segment meets in its interior is crossed properly (no point lies on the
    /// segment, or the walk stops there), and the segment passes through the triangles it meets one
    /// after another: the walk meets exactly the edges a scan with [`Lawson::crosses`] finds.
    fn crossed_edges(&mut self, pts: &[DVec2], a: u32, b: u32) -> bool {
        let (pa, pb) = (pts[a as usize], pts[b as usize]);
        self.queue.clear();
        self.head = 0;
        // The triangle at `a` whose corner holds the direction to `b` strictly: its other corners
        // strictly right and left of the line (a corner of less than a half-turn, counter-clockwise
        // from right to left, holds the direction to `b`, not its opposite). None when the segment
        // leaves `a` along an edge: that edge's far end is on the open segment (it is not `b`, and
        // `b`, a point, lies inside no edge).
        let mut start = None;
        for t in 0..self.tris.len() {
            let x = self.tris[t];
            let k = if x[0] == a {
                0
            } else if x[1] == a {
                1
            } else if x[2] == a {
                2
            } else {
                continue;
            };
            let (v1, v2) = (x[NEXT[k]], x[PREV[k]]);
            if self.side_of(pts, pa, pb, v1) < 0 && self.side_of(pts, pa, pb, v2) > 0 {
                start = Some((v1, v2));
                break;
            }
        }
        let Some((mut u, mut w)) = start else {
            return false;
        };
        // `u` right of the line and `w` left, `u → w` in the triangle on `a`'s side.
        loop {
            self.queue.push([u.min(w), u.max(w)]);
            if self.queue.len() > 3 * self.tris.len() {
                return false;
            }
            let Some((t2, j2)) = self.find(w, u) else {
                return false;
            };
            // The triangle beyond (`w → u → y`): the segment ends at `y` or leaves by the one of
            // `u → y`, `y → w` whose ends are on opposite sides (`b`, a point, is inside no triangle).
            let y = self.tris[t2][PREV[j2]];
            if y == b {
                break;
            }
            match self.side_of(pts, pa, pb, y) {
                s if s < 0 => u = y,
                s if s > 0 => w = y,
                // On the line, between the edge crossed and `b`: on the open segment.
                _ => return false,
            }
        }
        let edge_at = &self.edge_at;
        self.queue.sort_unstable_by_key(|&[u, w]| edge_at[slot(u, w)]);
        true
    }

    /// The first edge of the queue not yet taken.
    fn pop(&mut self) -> Option<[u32; 2]> {
        let e = self.queue.get(self.head).copied();
        self.head += 1;
        e
    }

    fn fix(&mut self, a: u32, b: u32) {
        let e = [a.min(b), a.max(b)];
        if !self.fixed.contains(&e) {
            self.fixed.push(e);
        }
    }

    /// Lawson's flips of the edges that are certainly not locally Delaunay.
    fn legalize(&mut self, pts: &[DVec2]) -> bool {
        self.queue.clear();
        self.head = 0;
        for t in 0..self.tris.len() {
            let x = self.tris[t];
            for k in 0..3 {
                if x[k] < x[NEXT[k]] {
                    self.queue_flip(x[k], x[NEXT[k]]);
                }
            }
        }
        let budget = 64 + 8 * pts.len() * pts.len();
        let mut flips = 0;
        while let Some([u, w]) = self.pop() {
            // Flipped away since it was queued (no cut or hull edge is queued).
            let (Some((t1, j1)), Some((t2, j2))) = (self.find(u, w), self.find(w, u)) else {
                continue;
            };
            let (x, y) = (self.tris[t1][PREV[j1]], self.tris[t2][PREV[j2]]);
            let p = |i: u32| pts[i as usize];
            let convex = || ccw(pts, u, y, x) && ccw(pts, y, w, x);
            // One determinant, evaluated about `y` and then about `x` (swapping u, w and x, y twice
            // keeps its sign): about a sliver's flat apex it is far from rounding when about the
            // opposite point it is not, which spares most exact evaluations.
            let flip = match in_circle(p(u), p(w), p(x), p(y)).or_else(|| in_circle(p(w), p(u), p(y), p(x))) {
                Some(inside) => inside && convex(),
                // Within rounding of the circle: the exact predicate decides. A tie up to rounding is
                // not always a tie: a sliver's circumcircle is huge and the float determinant tiny
                // beside its permanent, and keeping a sliver that folds once the points are back in
                // 3D made the result intersect itself (coaxial cylinder and frustum).
                None => convex() && exactly_in_circle(p(u), p(w), p(x), p(y)),
            };
            if !flip {
                continue;
            }
            flips += 1;
            if flips > budget {
                return false;
            }
            self.set(t1, [u, y, x]);
            self.set(t2, [y, w, x]);
            for [a, b] in [[u, y], [y, w], [w, x], [x, u]] {
                self.queue_flip(a, b);
            }
        }
        true
    }
}

/// The next and the previous corner of a triangle's corner `j`: `(j + 1) % 3` and `(j + 2) % 3`.
const NEXT: [usize; 3] = [1, 2, 0];
const PREV: [usize; 3] = [2, 0, 1];

/// Exactly counter-clockwise.
fn ccw(pts: &[DVec2], a: u32, b: u32, c: u32) -> bool {
    orient2d(pts[a as usize], pts[b as usize], pts[c as usize]) == Sign::Positive
}

#[cfg(test)]
mod tests {
    use super::*;
    use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation as _};

    /// A random cut triangle: reference corners, points on edges (in order), interior points, cuts.
    struct Case {
        pts: Vec<DVec2>,
        on_edge: [usize; 3],
        cuts: Vec<[u32; 2]>,
    }

    fn xorshift(seed: &mut u64) -> u64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        *seed
    }

    /// `grid`: parameters and coordinates on multiples of 1/8 (exact ties are common), else generic.
    fn case(seed: &mut u64, grid: bool) -> Case {
        let h = [0.5, 1.0, 2.0][(xorshift(seed) % 3) as usize];
        let unit = |s: &mut u64| {
            if grid {
                (1 + xorshift(s) % 7) as f64 / 8.0
            } else {
                (1 + xorshift(s) % ((1 << 40) - 1)) as f64 / (1u64 << 40) as f64
            }
        };
        let mut pts = vec![DVec2::ZERO, DVec2::X, DVec2::new(0.0, h)];
        let mut on_edge = [0; 3];
        for (k, n) in on_edge.iter_mut().enumerate() {
            let mut s: Vec<f64> = (0..xorshift(seed) % 4).map(|_| unit(seed)).collect();
            s.sort_by(f64::total_cmp);
            s.dedup();
            *n = s.len();
            pts.extend(s.iter().map(|&s| match k {
                0 => DVec2::new(s, 0.0),
                1 => DVec2::new(1.0 - s, h * s),
                _ => DVec2::new(0.0, h * (1.0 - s)),
            }));
        }
        for _ in 0..xorshift(seed) % 4 {
            let (x, y) = (unit(seed), unit(seed));
            let p = DVec2::new(x * 0.5, h * y * 0.5);
            if !pts.contains(&p) {
                pts.push(p);
            }
        }
        // Cuts between random pairs that cross no cut already taken (touching at ends is fine).
        let mut cuts: Vec<[u32; 2]> = Vec::new();
        let n = pts.len() as u64;
        for _ in 0..xorshift(seed) % 4 {
            let (a, b) = ((xorshift(seed) % n) as u32, (xorshift(seed) % n) as u32);
            if a == b {
                continue;
            }
            let (pa, pb) = (pts[a as usize], pts[b as usize]);
            let sign = |p: DVec2, q: DVec2, r: DVec2| orient2d(p, q, r).as_i32();
            let crosses = cuts.iter().any(|&[c, d]| {
                let (pc, pd) = (pts[c as usize], pts[d as usize]);
                ![a, b].contains(&c)
                    && ![a, b].contains(&d)
                    && sign(pa, pb, pc) * sign(pa, pb, pd) <= 0
                    && sign(pc, pd, pa) * sign(pc, pd, pb) <= 0
            });
            if !crosses {
                cuts.push([a, b]);
            }
        }
        Case { pts, on_edge, cuts }
    }

    /// Checks a triangulation of `c`: positive triangles, each interior edge in two triangles once
    /// each way, the hull exactly the reference triangle's boundary chain, every point used, every
    /// cut an edge, and the count Euler's formula gives.
    fn check_valid(c: &Case, tris: &[[u32; 3]]) {
        let n = c.pts.len();
        let hull = c.on_edge.iter().sum::<usize>() + 3;
        assert_eq!(tris.len(), 2 * n - hull - 2, "count");
        let mut used = vec![false; n];
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for t in tris {
            assert!(ccw(&c.pts, t[0], t[1], t[2]), "{t:?} not ccw");
            for k in 0..3 {
                used[t[k] as usize] = true;
                edges.push((t[k], t[(k + 1) % 3]));
            }
        }
        assert!(used.iter().all(|&u| u), "a point unused");
        edges.sort_unstable();
        assert!(edges.windows(2).all(|w| w[0] != w[1]), "a directed edge twice");
        let boundary = edges.iter().filter(|&&(u, w)| edges.binary_search(&(w, u)).is_err()).count();
        assert_eq!(boundary, hull, "hull edges");
        for &[a, b] in &c.cuts {
            assert!(edges.binary_search(&(a, b)).is_ok() || edges.binary_search(&(b, a)).is_ok(), "cut {a}-{b}");
        }
    }

    /// Constrained Delaunay up to ties: across every interior edge that is not a cut, the opposite
    /// point is not strictly inside the circle of the triangle (exact `incircle`).
    fn check_delaunay(c: &Case, tris: &[[u32; 3]]) {
        let cut = |u: u32, w: u32| c.cuts.iter().any(|&[a, b]| (a, b) == (u, w) || (a, b) == (w, u));
        for t in tris {
            for k in 0..3 {
                let (u, w, x) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                let Some(o) = tris.iter().find(|o| (0..3).any(|j| o[j] == w && o[(j + 1) % 3] == u)) else {
                    continue;
                };
                let Some(&y) = o.iter().find(|&&v| v != u && v != w) else { continue };
                let p = |i: u32| c.pts[i as usize];
                assert!(cut(u, w) || !exactly_in_circle(p(u), p(w), p(x), p(y)), "edge {u}-{w} not Delaunay");
            }
        }
    }

    fn spade_faces(c: &Case) -> Option<Vec<[u32; 3]>> {
        let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> = ConstrainedDelaunayTriangulation::new();
        let h: Vec<_> = c.pts.iter().map(|p| cdt.insert(Point2::new(p.x, p.y)).expect("insert")).collect();
        for &[a, b] in &c.cuts {
            let added = cdt.try_add_constraint(h[a as usize], h[b as usize]);
            if added.len() != 1 && !cdt.exists_constraint(h[a as usize], h[b as usize]) {
                return None;
            }
        }
        Some(cdt.inner_faces().map(|f| f.vertices().map(|v| v.fix().index() as u32)).collect())
    }

    /// The rotation starting at the smallest index, so equal triangles compare equal.
    fn canonical(mut t: Vec<[u32; 3]>) -> Vec<[u32; 3]> {
        for x in t.iter_mut() {
            let k = (0..3).min_by_key(|&k| x[k]).unwrap_or(0);
            *x = [x[k], x[(k + 1) % 3], x[(k + 2) % 3]];
        }
        t.sort_unstable();
        t
    }

    #[test]
    fn generic_cuts_triangulate_as_spade_does() {
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut l = Lawson::default();
        let mut built = 0;
        for i in 0..2000 {
            let c = case(&mut seed, false);
            let Some(want) = spade_faces(&c) else { continue };
            assert!(l.build(&c.pts, c.on_edge, &c.cuts), "case {i} refused");
            check_valid(&c, l.triangles());
            // Generic points have no cocircular quad: the constrained Delaunay triangulation is unique.
            assert_eq!(canonical(l.triangles().to_vec()), canonical(want), "case {i}");
            built += 1;
        }
        assert!(built > 1500);
    }

    #[test]
    fn cuts_with_exact_ties_triangulate_validly() {
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        let mut l = Lawson::default();
        let (mut built, mut refused) = (0, 0);
        for _ in 0..3000 {
            let c = case(&mut seed, true);
            if l.build(&c.pts, c.on_edge, &c.cuts) {
                check_valid(&c, l.triangles());
                check_delaunay(&c, l.triangles());
                built += 1;
            } else {
                // Refused only for a point on a cut (the grid makes those): spade's case.
                refused += 1;
            }
        }
        assert!(built > 2000, "built {built}, refused {refused}");
    }

    /// [`Lawson::legalize`] as it was before cuts and hull edges were left out of its queue: every
    /// interior edge queued, and those two kinds passed over when taken.
    fn legalize_queueing_all(l: &mut Lawson, pts: &[DVec2]) {
        let mut queue: std::collections::VecDeque<[u32; 2]> = std::collections::VecDeque::new();
        for x in &l.tris {
            for k in 0..3 {
                if x[k] < x[NEXT[k]] {
                    queue.push_back([x[k], x[NEXT[k]]]);
                }
            }
        }
        while let Some([u, w]) = queue.pop_front() {
            if l.is_fixed(u, w) {
                continue;
            }
            let (Some((t1, j1)), Some((t2, j2))) = (l.find(u, w), l.find(w, u)) else {
                continue;
            };
            let (x, y) = (l.tris[t1][PREV[j1]], l.tris[t2][PREV[j2]]);
            let p = |i: u32| pts[i as usize];
            let convex = || ccw(pts, u, y, x) && ccw(pts, y, w, x);
            let flip = match in_circle(p(u), p(w), p(x), p(y)).or_else(|| in_circle(p(w), p(u), p(y), p(x))) {
                Some(inside) => inside && convex(),
                None => convex() && exactly_in_circle(p(u), p(w), p(x), p(y)),
            };
            if flip {
                l.set(t1, [u, y, x]);
                l.set(t2, [y, w, x]);
                queue.extend([[u, y], [y, w], [w, x], [x, u]]);
            }
        }
    }

    #[test]
    fn leaving_cuts_and_hull_edges_out_of_the_queue_keeps_the_triangulation() {
        // Grid cases have exact ties, where the order of flips chooses among Delaunay triangulations:
        // the same flips in the same order give the same triangles, in the same slots.
        let mut seed = 0x0DDB_1A5E_5BAD_5EEDu64;
        let (mut l, mut r) = (Lawson::default(), Lawson::default());
        let mut compared = 0;
        for i in 0..3000 {
            let c = case(&mut seed, i % 2 == 0);
            if !l.build(&c.pts, c.on_edge, &c.cuts) {
                continue;
            }
            assert!(r.constrained(&c.pts, c.on_edge, &c.cuts), "case {i}");
            legalize_queueing_all(&mut r, &c.pts);
            assert_eq!(l.triangles(), r.triangles(), "case {i}");
            compared += 1;
        }
        assert!(compared > 2000, "compared {compared}");
    }

    /// [`Lawson::constrain`] as it was before the walk: every point's side of the cut computed, every
    /// triangle's edges scanned for the crossing ones.
    fn constrain_by_scan(l: &mut Lawson, pts: &[DVec2], a: u32, b: u32) -> bool {
        if a == b || a as usize >= pts.len() || b as usize >= pts.len() {
            return false;
        }
        if l.find(a, b).is_some() || l.find(b, a).is_some() {
            l.fix(a, b);
            return true;
        }
        let (pa, pb) = (pts[a as usize], pts[b as usize]);
        l.side.clear();
        l.side.extend(pts.iter().map(|&v| orient2d(pa, pb, v).as_i32()));
        // A point on the open segment would split the cut: spade's case.
        let between =
            |v: DVec2| v.x >= pa.x.min(pb.x) && v.x <= pa.x.max(pb.x) && v.y >= pa.y.min(pb.y) && v.y <= pa.y.max(pb.y);
        let on_cut = (0..pts.len()).any(|v| v as u32 != a && v as u32 != b && l.side[v] == 0 && between(pts[v]));
        if on_cut {
            return false;
        }
        // Ends strictly on either side of the cut's line (so neither is `a` or `b`, which lie on it),
        // and `a`, `b` strictly on either side of the edge's: the first test, cheap, is made inline by
        // the callers and rules out most edges.
        let straddles = |side: &[i32], u: u32, w: u32| side[u as usize] * side[w as usize] < 0;
        let crosses = |side: &[i32], u: u32, w: u32| {
            straddles(side, u, w)
                && orient2d(pts[u as usize], pts[w as usize], pa).as_i32()
                    * orient2d(pts[u as usize], pts[w as usize], pb).as_i32()
                    < 0
        };
        l.queue.clear();
        l.head = 0;
        for x in &l.tris {
            for k in 0..3 {
                let (u, w) = (x[k], x[NEXT[k]]);
                // Each interior edge once (it is in two triangles, once each way); a hull edge cannot
                // cross a segment between two points of the convex hull.
                if u < w && straddles(&l.side, u, w) && crosses(&l.side, u, w) {
                    l.queue.push([u, w]);
                }
            }
        }
        if l.queue.is_empty() || l.queue.iter().any(|&[u, w]| l.is_fixed(u, w)) {
            // Crossing another cut (or a triangulation that cannot be): spade's case.
            return false;
        }
        let budget = 64 + 8 * pts.len() * pts.len();
        let mut steps = 0;
        while let Some([u, w]) = l.pop() {
            steps += 1;
            if steps > budget {
                return false;
            }
            let (Some((t1, j1)), Some((t2, j2))) = (l.find(u, w), l.find(w, u)) else {
                return false;
            };
            let (x, y) = (l.tris[t1][PREV[j1]], l.tris[t2][PREV[j2]]);
            if ccw(pts, u, y, x) && ccw(pts, y, w, x) {
                l.set(t1, [u, y, x]);
                l.set(t2, [y, w, x]);
                if straddles(&l.side, x, y) && crosses(&l.side, x, y) {
                    l.queue.push([x, y]);
                }
            } else {
                l.queue.push([u, w]);
            }
        }
        if l.find(a, b).is_none() && l.find(b, a).is_none() {
            return false;
        }
        l.fix(a, b);
        true
    }

    #[test]
    fn walking_to_the_crossed_edges_flips_as_the_scan_did() {
        // The same crossing edges in the same order give the same flips: the same triangles in the
        // same slots, ties (grid cases) included, and the same refusals.
        let mut seed = 0x5EED_C0FF_EEF0_0D15u64;
        let (mut l, mut r) = (Lawson::default(), Lawson::default());
        let (mut compared, mut refused) = (0, 0);
        for i in 0..3000 {
            let c = case(&mut seed, i % 2 == 0);
            let built = l.build(&c.pts, c.on_edge, &c.cuts);
            let want = r.constrained(&c.pts, c.on_edge, &[])
                && c.cuts.iter().all(|&[a, b]| constrain_by_scan(&mut r, &c.pts, a, b))
                && r.legalize(&c.pts);
            assert_eq!(built, want, "case {i}");
            if built {
                assert_eq!(l.triangles(), r.triangles(), "case {i}");
                compared += 1;
            } else {
                refused += 1;
            }
        }
        assert!(compared > 2000 && refused > 50, "compared {compared}, refused {refused}");
    }

    #[test]
    fn the_float_incircle_is_certain_only_with_the_exact_sign() {
        let mut seed = 0x1234_5678_9ABC_DEF1u64;
        let coord = |s: &mut u64| (xorshift(s) % 4096) as f64 / 1024.0 + (xorshift(s) % 3) as f64 * 1e-17;
        let (mut certain, mut swapped) = (0, 0);
        for _ in 0..20000 {
            let q: [DVec2; 4] = std::array::from_fn(|_| DVec2::new(coord(&mut seed), coord(&mut seed)));
            let [u, w, x, y] = q;
            if orient2d(u, w, x) != Sign::Positive || orient2d(w, u, y) != Sign::Positive {
                continue;
            }
            let exact = exactly_in_circle(u, w, x, y);
            // The same determinant about the other point: what the flip test relies on.
            assert_eq!(exactly_in_circle(w, u, y, x), exact);
            if let Some(v) = in_circle(u, w, x, y) {
                assert_eq!(v, exact);
                certain += 1;
            }
            if let Some(v) = in_circle(w, u, y, x) {
                assert_eq!(v, exact);
                swapped += 1;
            }
        }
        assert!(certain > 1000 && swapped > 1000);
    }

    #[test]
    fn a_point_on_a_cut_or_crossing_cuts_are_refused() {
        let mut l = Lawson::default();
        // Corners, (0.5, 0.5) on edge 1, (0.25, 0.25) inside: the cut 0–3 passes through point 4.
        let pts = vec![DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::new(0.5, 0.5), DVec2::new(0.25, 0.25)];
        assert!(!l.build(&pts, [0, 1, 0], &[[0, 3]]));
        assert!(l.build(&pts, [0, 1, 0], &[[0, 4], [4, 3]]));
        // Midpoints of the three edges: 3–5 and 0–4 cross at (0.25, 0.25), which is no point.
        let mid =
            vec![DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::new(0.5, 0.0), DVec2::new(0.5, 0.5), DVec2::new(0.0, 0.5)];
        assert!(l.build(&mid, [1, 1, 1], &[[3, 5]]));
        assert!(!l.build(&mid, [1, 1, 1], &[[3, 5], [0, 4]]));
        // Two points at one position: refused (spade reports it).
        let twice = vec![DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::new(0.25, 0.25), DVec2::new(0.25, 0.25)];
        assert!(!l.build(&twice, [0, 0, 0], &[]));
    }
}
