//! The common axis of two revolved operands, and conservative cylindrical bounds about it.
//!
//! Cap fans and cut annulus pieces of revolved bodies are radial slivers: one at 45° has an axis-aligned
//! box as wide as it is long, so boxes and kd cells cannot tell it from its neighbours. About the bodies'
//! own axis the same sliver spans one angular step. When both operands share an axis ([`common_axis_and_hubs`]),
//! the broadphase and the result check cull in that frame instead ([`CylBound`], [`CylSweep`]).
//!
//! The axis only steers: every bound is conservative for *whatever* frame is used, under rounding, so
//! two triangles whose bounds are apart are provably disjoint (see [`CylBound::of`]). A poorly found
//! axis costs candidates, never a missed pair.

use glam::DVec3;
use rayon::prelude::*;

use super::hub::{self, HubArc};
use super::retriangulate::{coord_key, FxMap};
use crate::mesh::Mesh;

/// A vertex with at least this many triangles, and [`FAN_RATIO`] times the mean, is a fan centre.
const FAN_MIN: usize = 16;
/// See [`FAN_MIN`].
const FAN_RATIO: usize = 3;
/// Fan centres further than this (relative to the meshes' reach) from the axis line are not on it.
const AXIS_TOL: f64 = 1e-7;
/// Bound on the error of one float pseudo-angle ([`dia`]) of a float point: a handful of roundings of
/// values at most 4, with a wide margin.
const DIA_ERR: f64 = 1e-14;
/// Relative slack on a float product or square root (a few ulps, with a wide margin).
const REL: f64 = 1e-13;

/// A right-handed frame on the common axis: origin `o` on it, `d` along it, `u` and `w` across.
/// Frame coordinates of `p` are `(u·(p − o), w·(p − o), d·(p − o))`, an injective affine map whatever
/// the rounding of `u`, `w`, `d`: culling reasons on the exact image of each triangle under it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    o: DVec3,
    u: DVec3,
    w: DVec3,
    d: DVec3,
}

/// Fan centres of `m`: up to two vertices of highest valence (ties by id), each with at least
/// [`FAN_MIN`] triangles and [`FAN_RATIO`] times the mean valence (cap centres, apices, poles).
pub(super) fn fan_centres(m: &Mesh) -> Vec<DVec3> {
    let valence = valences(m);
    let min = fan_min(m);
    top_two(valence.iter().enumerate().map(|(v, &n)| (n, v)), min).iter().map(|&v| m.positions[v]).collect()
}

/// The fan centres of [`fan_centres`] counted per position instead (−0 as +0; ties by the first id
/// there), among the vertices `near` holds: a result's vertex split where the solid touches itself
/// has copies at one position, each with a share of the fan (a rotated tube's difference splits each
/// cap centre into hundreds, where ulp-thin slivers of the two caps meet), and the culling's arcs
/// about a hub take every triangle with a corner at its position ([`super::hub::arc_of`]). The mean
/// valence is still that of all vertices. Only the vertices `near` holds are hashed (a hash of every
/// vertex was 1.5 ms on a 131k-triangle sphere, 1 ms of the 2048-segment coaxial check, where none
/// is near the axis).
pub(super) fn fan_centres_by_position(m: &Mesh, near: &[bool]) -> Vec<DVec3> {
    if !near.contains(&true) {
        return Vec::new();
    }
    let valence = valences(m);
    let mut group_of: FxMap<(u64, u64, u64), u32> = FxMap::default();
    let mut groups: Vec<(usize, usize)> = Vec::new();
    for (v, &n) in valence.iter().enumerate().filter(|&(v, &n)| n > 0 && near[v]) {
        let next = groups.len() as u32;
        let g = *group_of.entry(coord_key(m.positions[v])).or_insert(next);
        if g == next {
            groups.push((n, v));
        } else {
            groups[g as usize].0 += n;
        }
    }
    top_two(groups.into_iter(), fan_min(m)).iter().map(|&v| m.positions[v]).collect()
}

/// The number of triangles at each vertex of `m`.
fn valences(m: &Mesh) -> Vec<usize> {
    let mut valence = vec![0usize; m.positions.len()];
    for t in &m.triangles {
        for &v in t {
            valence[v as usize] += 1;
        }
    }
    valence
}

/// The least valence of a fan centre of `m` ([`FAN_MIN`], [`FAN_RATIO`]).
fn fan_min(m: &Mesh) -> usize {
    let mean = (3 * m.triangles.len()).div_ceil(m.positions.len().max(1));
    FAN_MIN.max(FAN_RATIO * mean)
}

/// Of `(valence, vertex)` candidates, the vertices of the two highest valences at least `min` (ties by
/// the order given).
fn top_two(candidates: impl Iterator<Item = (usize, usize)>, min: usize) -> Vec<usize> {
    let mut top: Vec<(usize, usize)> = Vec::new();
    for (n, v) in candidates {
        if n >= min {
            top.push((n, v));
            top.sort_by(|x, y| y.0.cmp(&x.0).then(x.1.cmp(&y.1)));
            top.truncate(2);
        }
    }
    top.into_iter().map(|(_, v)| v).collect()
}

/// The axis both operands revolve about, found from their fan centres: at least one on each, two
/// distinct points in all, every one on the line through the two furthest apart. `None` when there is
/// no such axis (spheres moved apart, imported meshes, bodies without a point on their axis). With
/// one, the fan centres both operands have (the hubs of the culling, [`super::hub::shared`]): one
/// count of each mesh's valences serves both.
pub(crate) fn common_axis_and_hubs(a: &Mesh, b: &Mesh) -> (Option<Frame>, Vec<DVec3>) {
    let (fa, fb) = (fan_centres(a), fan_centres(b));
    let axis = axis_through(&fa, &fb);
    let hubs = if axis.is_some() { hub::shared(&fa, &fb) } else { Vec::new() };
    (axis, hubs)
}

/// The axis of [`common_axis_and_hubs`] from the two operands' fan centres `fa`, `fb`.
fn axis_through(fa: &[DVec3], fb: &[DVec3]) -> Option<Frame> {
    if fa.is_empty() || fb.is_empty() {
        return None;
    }
    let pts: Vec<DVec3> = fa.iter().chain(fb).copied().collect();
    let reach = pts.iter().fold(0.0f64, |r, p| r.max(p.abs().max_element()));
    let mut best = (0.0, 0, 0);
    for i in 0..pts.len() {
        for j in i + 1..pts.len() {
            let l = pts[i].distance_squared(pts[j]);
            if l > best.0 {
                best = (l, i, j);
            }
        }
    }
    let (l2, i, j) = best;
    if l2 <= 0.0 || !l2.is_finite() {
        return None;
    }
    let o = pts[i];
    let d = (pts[j] - o).normalize();
    let tol = AXIS_TOL * reach;
    if pts.iter().any(|&p| (p - o).reject_from_normalized(d).length() > tol) {
        return None;
    }
    Some(Frame::along(o, d))
}

/// The largest coordinate magnitude of `points`: the `reach` of [`CylBounds::of`].
pub(crate) fn reach(points: &[DVec3]) -> f64 {
    points.iter().fold(0.0f64, |r, p| r.max(p.abs().max_element()))
}

impl Frame {
    /// The frame on the line through `o` along the unit vector `d`.
    pub(crate) fn along(o: DVec3, d: DVec3) -> Frame {
        let (u, w) = d.any_orthonormal_pair();
        Frame { o, u, w, d }
    }

    /// The coordinates across the axis of the vector `q`, `(u·q, w·q)`: [`Frame::coords`] of `o + q`
    /// without the subtraction.
    pub(crate) fn across(&self, q: DVec3) -> [f64; 2] {
        [self.u.dot(q), self.w.dot(q)]
    }

    /// The point at frame coordinates `(r cos a, r sin a, h)`, rounded to f64.
    #[cfg(test)]
    pub(crate) fn point_at(&self, r: f64, a: f64, h: f64) -> DVec3 {
        self.o + self.u * (r * a.cos()) + self.w * (r * a.sin()) + self.d * h
    }

    /// Frame coordinates `(x, y, h)` of `points`, each within [`Frame::coord_err`] of the exact image.
    fn coords(&self, points: &[DVec3]) -> Vec<[f64; 3]> {
        points
            .par_iter()
            .map(|&p| {
                let q = p - self.o;
                [self.u.dot(q), self.w.dot(q), self.d.dot(q)]
            })
            .collect()
    }

    /// The radii of [`CylBounds::of`] for points within `reach` and bounds grown by `margin`: `τ`,
    /// within which a corner counts as on the axis, and `ρ`, within which a point is bounded by height
    /// only (its core).
    fn radii(&self, reach: f64, margin: f64) -> (f64, f64) {
        let delta = self.coord_err(reach);
        let tau = 1024.0 * delta + margin;
        let s_max = 1.5 * delta + margin + tau * (1.0 + REL);
        (tau, 65536.0 * s_max)
    }

    /// Per point of `points` (coordinates within `reach`), whether it lies within twice the core
    /// radius `ρ` of the axis ([`Frame::radii`]): where a fan centre needs to be a hub of
    /// [`CylBounds::of`], so the only vertices [`super::hub::own`] looks at. Every triangle at a
    /// centre within `ρ` has a core (its nearest point is no farther), and their cores all meet at the
    /// centre's height; farther out only the few triangles turned towards the axis have one. Hubs are
    /// a choice of culling (any is sound), so the float test needs no rounding bound.
    pub(crate) fn near_axis(&self, points: &[DVec3], reach: f64) -> Vec<bool> {
        let (_, rho) = self.radii(reach, 0.0);
        let r2 = 4.0 * rho * rho;
        points
            .par_iter()
            .map(|&p| {
                let [x, y] = self.across(p - self.o);
                x * x + y * y <= r2
            })
            .collect()
    }

    /// The bound of [`Frame::coords`]'s error for points of magnitude at most `reach` (per coordinate):
    /// `p − o` is within `u·2R` per component, the dot product adds `γ₃ Σ|uᵢqᵢ|`, and `|u|₁ < 1.8`: at most
    /// `1.6e-15 R` in all; six times that, so the one rounding of a bound's own `±` stays inside.
    fn coord_err(&self, reach: f64) -> f64 {
        1e-14 * reach.max(self.o.abs().max_element()) + 1e-300
    }
}

/// Which triangles of meshes seen in one [`Frame`] may meet: bounds made under one error model.
pub(crate) struct CylBounds {
    /// One per triangle, in the order given.
    pub bounds: Vec<CylBound>,
}

/// Bounds of a triangle in cylindrical coordinates about a [`Frame`]'s axis, of its exact image grown
/// by a margin: height, radius, the pseudo-angles ([`dia`], in `[0, 4)`) of its points further than ρ
/// from the axis, and the heights of its points within ρ.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CylBound {
    /// Height interval.
    pub h: [f64; 2],
    /// Radius interval.
    pub r: [f64; 2],
    /// Pseudo-angle interval `[a0, a1]`, `0 ≤ a0 < 4`, `a1 < a0 + 4` (past 4 it wraps); `None`: all.
    pub arc: Option<[f64; 2]>,
    /// Height interval of the points within ρ of the axis; `None` when the triangle has none.
    pub core: Option<[f64; 2]>,
    /// With a core, the triangle's arc about the hub it has as a corner, if any ([`super::hub`]): two
    /// triangles of one hub whose arcs there are apart meet at the hub only, however their cores meet.
    pub hub: Option<HubArc>,
}

/// Octant-free pseudo-angle ("diamond angle") of `(x, y)` in `[0, 4)`: strictly monotone in the true
/// angle, `dia(−p) = dia(p) + 2 (mod 4)`, and its derivative by the angle lies in `[1/2, 1]`, so it moves
/// by at most the angle a point turns by.
pub(super) fn dia(x: f64, y: f64) -> f64 {
    if y >= 0.0 {
        if x >= 0.0 {
            y / (x + y)
        } else {
            1.0 - x / (y - x)
        }
    } else if x < 0.0 {
        2.0 - y / (-x - y)
    } else {
        3.0 + x / (x - y)
    }
}

/// A lower bound of the distance from the origin to the segment `a b` (2D, float corners, exact
/// segment): the distance to an end when the foot of the perpendicular lies clearly outside the
/// segment, else the distance to its line, less their rounding. `na`, `nb` are the ends' float norms
/// (`fl(√fl(x² + y²))`, which the caller has made already).
fn segment_distance_below(a: [f64; 2], b: [f64; 2], na: f64, nb: f64) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = (dx * dx + dy * dy).sqrt();
    let end = na.min(nb) * (1.0 - REL);
    if l.is_nan() || l <= 0.0 {
        return end;
    }
    // Foot parameter and its error: the dot product's rounding over `l²`, `(|a| |b − a|) u / l²`, and the
    // rounding of `b − a` itself, with a wide margin.
    let t = -(a[0] * dx + a[1] * dy) / (l * l);
    let eta = 1e-12 * (1.0 + na / l);
    if t < -eta {
        return na * (1.0 - REL);
    }
    if t > 1.0 + eta {
        return nb * (1.0 - REL);
    }
    let cross = a[0] * b[1] - a[1] * b[0];
    let err = REL * ((a[0] * b[1]).abs() + (a[1] * b[0]).abs());
    ((cross.abs() - err).max(0.0) / (l * (1.0 + REL))).min(end)
}

impl CylBounds {
    /// The bounds of triangles `tris` (vertex ids into `points`) about `frame`, each grown by `margin`
    /// (an absolute distance, 0 for the exact bound); `reach` bounds every coordinate of `points`.
    ///
    /// Why they hold. Let `δ` bound each frame coordinate's error ([`Frame::coord_err`]): the exact image
    /// `T` of a triangle, projected across the axis and grown by the margin, lies in `T̃ ⊕ D(s)` with
    /// `T̃` the triangle of the computed corners and `s = 1.5δ + margin` (`√2 δ` per corner, and convex
    /// combinations keep it). A corner within `τ` of the axis is moved onto it, which moves every point
    /// by at most its radius: `s` grows by it. Heights and radii follow (the radius is convex, its
    /// maximum at a corner). For the angle: a point `p` of `T` with `|p| > ρ` is `q + e`, `q ∈ T̃`,
    /// `|e| ≤ s < |p|`, so `q ≠ 0` and the angle from `q` to `p` is below `asin(s/ρ)`; the directions of
    /// `T̃ \ {0}` are the shortest arc holding its corners' directions (those not on the axis) when the
    /// origin is outside `T̃` — proven by a gap above π between corner directions, else the arc is
    /// the whole circle. The pseudo-angle moves by at most the angle, so widening the corners' arc by
    /// `asin(s/ρ)` and their rounding bounds every such `p`. Points within ρ of the axis are bounded
    /// by height instead ([`CylBound::core`]).
    /// Bounds compared with each other must share `reach` (it sets ρ): [`reach`] of all their points.
    /// A triangle with a core and one of `hubs` as a corner gets its arc about it ([`CylBound::hub`]).
    pub fn of(
        frame: &Frame,
        points: &[DVec3],
        tris: impl IndexedParallelIterator<Item = [u32; 3]>,
        margin: f64,
        reach: f64,
        hubs: &[DVec3],
    ) -> Self {
        let c = frame.coords(points);
        let delta = frame.coord_err(reach);
        let (tau, rho) = frame.radii(reach, margin);
        let bounds = tris
            .map(|t| {
                let mut b = CylBound::of(t.map(|v| c[v as usize]), delta, margin, tau, rho);
                if b.core.is_some() {
                    b.hub = hub::arc_of(frame, hubs, &t.map(|v| points[v as usize]));
                }
                b
            })
            .collect();
        CylBounds { bounds }
    }
}

impl CylBound {
    fn of(c: [[f64; 3]; 3], delta: f64, margin: f64, tau: f64, rho: f64) -> CylBound {
        let dh = delta + margin;
        let h = [c[0][2].min(c[1][2]).min(c[2][2]) - dh, c[0][2].max(c[1][2]).max(c[2][2]) + dh];
        let rad = c.map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt());
        let base = 1.5 * delta + margin;
        let r_hi = rad[0].max(rad[1]).max(rad[2]) * (1.0 + REL) + base;
        let xy = c.map(|p| [p[0], p[1]]);
        let j = if rad[0] <= rad[1] && rad[0] <= rad[2] {
            0
        } else if rad[1] <= rad[2] {
            1
        } else {
            2
        };
        let whole = CylBound { h, r: [0.0, r_hi], arc: None, core: Some(h), hub: None };
        if rad[j] <= tau {
            // One corner on the axis (a fan centre): the arc is the other two corners', the core the
            // points near that corner.
            let (k, l) = ((j + 1) % 3, (j + 2) % 3);
            if rad[k] <= tau || rad[l] <= tau {
                return whole;
            }
            let s = base + rad[j] * (1.0 + REL);
            let wide = DIA_ERR + 1.01 * s / rho;
            let (dk, dl) = (dia(xy[k][0], xy[k][1]), dia(xy[l][0], xy[l][1]));
            let g = (dl - dk).rem_euclid(4.0);
            let arc = if g + 2.0 * DIA_ERR < 2.0 {
                widened(dk, dk + g, wide)
            } else if g - 2.0 * DIA_ERR > 2.0 {
                widened(dl, dl + (4.0 - g), wide)
            } else {
                None
            };
            // A point within ρ of the axis is `c_j + β(c_k − c_j) + γ(c_l − c_j)` with
            // `(β + γ) D − |c_j| ≤ ρ`, `D` the distance of the far edge from the axis.
            let far = segment_distance_below(xy[k], xy[l], rad[k], rad[l]) - 1.5 * delta - margin;
            let near = (rho + rad[j] * (1.0 + REL) + 1.5 * delta + margin) * (1.0 + REL);
            let core = if far > 0.0 && near < far {
                let f = near / far * (1.0 + REL);
                let span = (c[k][2] - c[j][2]).abs().max((c[l][2] - c[j][2]).abs()) * (1.0 + REL) + 2.0 * delta;
                let reach = dh + f * span * (1.0 + REL);
                [(c[j][2] - reach).max(h[0]), (c[j][2] + reach).min(h[1])]
            } else {
                h
            };
            return CylBound { h, r: [0.0, r_hi], arc, core: Some(core), hub: None };
        }
        let d = xy.map(|p| dia(p[0], p[1]));
        let mut o = [0, 1, 2];
        o.sort_by(|&x, &y| d[x].total_cmp(&d[y]));
        let s = [d[o[0]], d[o[1]], d[o[2]]];
        // The largest cyclic gap between corner directions, from `s[i]` up to the next.
        let gaps = [(s[1] - s[0], 0), (s[2] - s[1], 1), (s[0] + 4.0 - s[2], 2)];
        let (gap, i) = gaps.iter().copied().fold((f64::NEG_INFINITY, 0), |m, g| if g.0 > m.0 { g } else { m });
        if gap - 2.0 * DIA_ERR <= 2.0 {
            // The origin may lie in the triangle: every angle, and a core.
            return whole;
        }
        let wide = DIA_ERR + 1.01 * base / rho;
        let (from, to) = (s[(i + 1) % 3], s[i]);
        let arc = widened(from, if to < from { to + 4.0 } else { to }, wide);
        let dist = (0..3)
            .map(|k| segment_distance_below(xy[k], xy[(k + 1) % 3], rad[k], rad[(k + 1) % 3]))
            .fold(f64::INFINITY, f64::min);
        let r_lo = (dist - base).max(0.0);
        CylBound { h, r: [r_lo, r_hi], arc, core: (r_lo <= rho).then_some(h), hub: None }
    }
}

/// The arc `[a0 − w, a1 + w]` with its start in `[0, 4)`, or `None` (all) when that is the whole circle.
pub(super) fn widened(a0: f64, a1: f64, w: f64) -> Option<[f64; 2]> {
    let (lo, hi) = (a0 - w, a1 + w);
    if hi - lo >= 4.0 {
        return None;
    }
    let shift = lo.div_euclid(4.0) * 4.0;
    Some([lo - shift, hi - shift])
}

fn overlap<F: PartialOrd>(a: [F; 2], b: [F; 2]) -> bool {
    a[0] <= b[1] && b[0] <= a[1]
}

impl CylBound {
    /// The bounds leave room for a common point: heights and radii overlap and either the arcs do or
    /// both have a core and those heights overlap. A common point `p` further than ρ from the axis has
    /// its pseudo-angle in both arcs; one within ρ is in both cores.
    pub fn may_meet(&self, o: &CylBound) -> bool {
        overlap(self.h, o.h) && overlap(self.r, o.r) && (arcs_overlap(self.arc, o.arc) || cores_overlap(self, o))
    }
}

fn cores_overlap(a: &CylBound, b: &CylBound) -> bool {
    matches!((a.core, b.core), (Some(x), Some(y)) if overlap(x, y))
}

fn arcs_overlap(a: Option<[f64; 2]>, b: Option<[f64; 2]>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => [-4.0, 0.0, 4.0].iter().any(|&k| overlap(a, [b[0] + k, b[1] + k])),
        _ => true,
    }
}

/// Pieces of an arc in `[0, 4]` that do not wrap: one, or two for an arc past 4.
fn pieces(arc: Option<[f64; 2]>) -> ([f64; 2], Option<[f64; 2]>) {
    match arc {
        None => ([0.0, 4.0], None),
        Some([a0, a1]) if a1 > 4.0 => ([a0, 4.0], Some([0.0, a1 - 4.0])),
        Some(a) => (a, None),
    }
}

/// A triangle (by position) with an interval: a height, for the sweeps apart from the columns.
type Keyed = (u32, [f64; 2]);
/// Which interval of a bound a secondary sweep goes by, if the bound takes part.
type Key = fn(&CylBound) -> Option<[f64; 2]>;

/// Groups of columns per thread ([`Plan`]): the sweep holds about one group per thread at a time.
const GROUPS_PER_THREAD: usize = 4;

/// Column insertions allowed per triangle on average before [`CylSweep::new`] gives up (most triangles
/// of a revolved body take one or two; whole-circle ones take none, they are swept apart).
const INSERT_BUDGET: usize = 24;

/// A triangle's piece of arc in one column, with everything the column's sweep reads inline: reading
/// the bounds by id was a random access per pair compared. `T` is the caller's tag of the triangle
/// ([`CylSweep::pairs_tagged`]), read by its first test of a pair, inline for the same reason.
#[derive(Clone, Copy)]
struct Slot<T> {
    /// The triangle's position on its side.
    id: u32,
    /// The column the piece starts in. Two pieces' common part starts at the later start, and the
    /// column of a pseudo-angle is monotone in it, so the column owning a pair is the later of the
    /// two pieces' first columns: an integer comparison per pair instead of a float conversion.
    first: u32,
    /// The piece's arc, height and radius intervals, rounded outward to `f32` ([`outward`]).
    piece: [f32; 2],
    h: [f32; 2],
    r: [f32; 2],
    tag: T,
}

/// `[lo, hi]` rounded outward to `f32`: a superset, so the pairs whose slots overlap include those
/// whose bounds do. The slots are read by every pair the columns' sweeps visit and are written once
/// per column a piece reaches; in `f32` a slot is 48 bytes instead of 72 (with the result check's
/// tag). Pieces in one column whose bounds are apart by less than an `f32` rounding may become
/// pairs too; they are decided as any other (on the 2048-segment coaxial check there are none).
fn outward([lo, hi]: [f64; 2]) -> [f32; 2] {
    [super::broadphase::f32_below(lo), super::broadphase::f32_above(hi)]
}

/// One side's slots per column, each column by the start of the height interval (ties by id), in
/// groups of neighbouring columns ([`Group`]), each group's columns in one flat array (no vector per
/// column to grow). With starters apart ([`Plan::group`]), the pieces starting in a column come first,
/// the ones continuing there after them, each part in that order. The sweep makes each group where
/// it sweeps it ([`CylSweep::pairs_tagged`]); all at once, for the tests.
#[cfg(test)]
struct Columns<T> {
    /// Columns per group (the last group may hold fewer).
    width: usize,
    groups: Vec<Group<T>>,
}

/// The slots of a run of neighbouring columns: its column `c` is `slots[start[c]..start[c + 1]]`, the
/// pieces starting there `slots[start[c]..mid[c]]`.
struct Group<T> {
    start: Vec<u32>,
    mid: Vec<u32>,
    slots: Vec<Slot<T>>,
}

/// How one side's `k` columns are split into groups of neighbouring columns ([`Group`]), and which
/// triangles have a piece in each: enough to make any group on its own ([`Plan::group`]), so the
/// sweep holds only the groups it is sweeping. Made all at once, the columns' slots (72 bytes a
/// piece in the result check) were its largest table, nearly all of it page faults to fill.
struct Plan {
    k: usize,
    /// Columns per group (the last group may hold fewer).
    width: usize,
    /// The triangles with a piece in each group, in id order; none listed when one group holds all.
    members: Vec<Vec<u32>>,
}

impl Plan {
    /// The plan of `k` columns in about `groups` groups, `cols` each triangle's columns ([`Spans`]).
    /// Made in one, the groups' serial passes over the triangles took 5.6 of the 7.7 ms of the
    /// columns in the result check of the 2048-segment coaxial revolve (one thread), 3.7 ms at two
    /// while the other thread ran out of work beside them: each group is made on its own thread.
    /// Any number of groups gives the same columns.
    fn of(cols: &[Spans], k: usize, groups: usize) -> Plan {
        let width = k.div_ceil(groups.clamp(1, k.max(1))).max(1);
        let n = k.div_ceil(width);
        if n == 1 {
            return Plan { k, width, members: Vec::new() };
        }
        // The triangles with a piece in each group, in id order (one pass over their columns): each
        // group then passes over its own only.
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (t, c) in cols.iter().enumerate() {
            let [p0, p1, q0, q1] = c.0;
            for (c0, c1) in [(p0, p1), (q0, q1)].into_iter().filter(|&(c0, _)| c0 != u32::MAX) {
                for g in members[c0 as usize / width..=c1 as usize / width].iter_mut() {
                    if g.last() != Some(&(t as u32)) {
                        g.push(t as u32);
                    }
                }
            }
        }
        Plan { k, width, members }
    }

    /// The number of groups.
    fn len(&self) -> usize {
        self.k.div_ceil(self.width)
    }

    /// The columns `[lo, hi)` of group `g`.
    fn range(&self, g: usize) -> [usize; 2] {
        [g * self.width, ((g + 1) * self.width).min(self.k)]
    }

    /// Group `g` of the columns of bounds `s` (`cols` as in [`Plan::of`]), `tag` each triangle's tag;
    /// with `starters_apart`, each column holds the pieces that start in it first, for a sweep that
    /// skips the pairs of two pieces both continuing from an earlier column
    /// ([`CylSweep::pairs_tagged`]).
    fn group<T: Copy + Send + Default>(
        &self,
        g: usize,
        s: &[CylBound],
        cols: &[Spans],
        tag: impl Fn(u32) -> T,
        starters_apart: bool,
    ) -> Group<T> {
        match self.members.get(g) {
            Some(ids) => Group::of(s, cols, self.range(g), ids.iter().copied(), tag, starters_apart),
            None => Group::of(s, cols, self.range(g), 0..cols.len() as u32, tag, starters_apart),
        }
    }
}

#[cfg(test)]
impl<T: Copy + Send + Default> Columns<T> {
    /// All the columns of [`Plan::of`] and [`Plan::group`] (same arguments).
    fn of(
        s: &[CylBound],
        cols: &[Spans],
        k: usize,
        tag: impl Fn(u32) -> T + Sync,
        starters_apart: bool,
        groups: usize,
    ) -> Columns<T> {
        let plan = Plan::of(cols, k, groups);
        let groups = (0..plan.len()).into_par_iter().map(|g| plan.group(g, s, cols, &tag, starters_apart)).collect();
        Columns { width: plan.width, groups }
    }

    fn column(&self, c: usize) -> &[Slot<T>] {
        self.groups[c / self.width].column(c % self.width)
    }

    fn parts(&self, c: usize) -> (&[Slot<T>], &[Slot<T>]) {
        self.groups[c / self.width].parts(c % self.width)
    }
}

impl<T: Copy + Send + Default> Group<T> {
    /// The columns `lo..hi` of [`Plan::group`] (same arguments), `ids` in id order: the triangles with
    /// a piece in them, and maybe others.
    fn of(
        s: &[CylBound],
        cols: &[Spans],
        [lo, hi]: [usize; 2],
        ids: impl Iterator<Item = u32> + Clone,
        tag: impl Fn(u32) -> T,
        starters_apart: bool,
    ) -> Group<T> {
        // Each piece of a triangle here (whole-circle ones have none) with its columns clipped to the
        // group's, and its first column; the columns alone, from the spans (the bounds are read to
        // fill a slot only).
        let here = |t: usize| {
            let c = cols[t].0;
            [(c[0], c[1]), (c[2], c[3])].into_iter().enumerate().filter_map(move |(i, (c0, c1))| {
                let (c0, c1) = (c0 as usize, c1 as usize);
                (c0 != u32::MAX as usize && c0 < hi && c1 >= lo).then_some((i, c0, c0.max(lo), c1.min(hi - 1)))
            })
        };
        let k = hi - lo;
        // Counts, prefix sums, fill in id order (one pass each over the triangles, a few instructions
        // per slot); then each column (each part, with starters apart) sorted by height on its own.
        // The sort is stable, so ties stay in fill order: by id, and a triangle's two pieces (an arc
        // past 4) in piece order — the order a stable sort of all triangles by height would give,
        // column by column, without its serial passes over every triangle. (One sort of the
        // triangles by height, filling the columns in order, cost more instructions.) Per column, the
        // count of starters (its first part) and of all.
        let mut first = vec![0u32; k];
        let mut start = vec![0u32; k + 1];
        for t in ids.clone() {
            for (_, c0, a, b) in here(t as usize) {
                if c0 >= lo {
                    first[c0 - lo] += u32::from(starters_apart);
                }
                for n in &mut start[a - lo + 1..=b - lo + 1] {
                    *n += 1;
                }
            }
        }
        for c in 0..k {
            start[c + 1] += start[c];
        }
        let mid: Vec<u32> = (0..k).map(|c| start[c] + first[c]).collect();
        let (mut fill_first, mut fill_rest) = (start.clone(), mid.clone());
        let empty = Slot { id: 0, first: 0, piece: [0.0; 2], h: [0.0; 2], r: [0.0; 2], tag: T::default() };
        let mut slots = vec![empty; start[k] as usize];
        for t in ids {
            let mut tagged = None;
            for (i, c0, a, b) in here(t as usize) {
                let bound = &s[t as usize];
                let (p, q) = pieces(bound.arc);
                let piece = if i == 0 { p } else { q.unwrap_or(p) };
                let tag = *tagged.get_or_insert_with(|| tag(t));
                let (piece, h, r) = (outward(piece), outward(bound.h), outward(bound.r));
                let slot = Slot { id: t, first: c0 as u32, piece, h, r, tag };
                let mut put = |f: &mut u32| {
                    slots[*f as usize] = slot;
                    *f += 1;
                };
                if c0 >= lo {
                    put(if starters_apart { &mut fill_first[c0 - lo] } else { &mut fill_rest[c0 - lo] });
                }
                for f in &mut fill_rest[(a.max(c0 + 1)) - lo..=b - lo] {
                    put(f);
                }
            }
        }
        drop((fill_first, fill_rest));
        let mut rest: &mut [Slot<T>] = &mut slots;
        let mut parts: Vec<&mut [Slot<T>]> = Vec::with_capacity(2 * k);
        for c in 0..k {
            for n in [mid[c] - start[c], start[c + 1] - mid[c]] {
                let (here, after) = std::mem::take(&mut rest).split_at_mut(n as usize);
                parts.push(here);
                rest = after;
            }
        }
        parts.into_par_iter().for_each(|p| p.sort_by_key(|x| total_order_key(f64::from(x.h[0]))));
        Group { start, mid, slots }
    }

    /// The group's column `c` (counted from its first).
    fn column(&self, c: usize) -> &[Slot<T>] {
        &self.slots[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// The group's column `c` in its two parts: the pieces starting there and the ones continuing
    /// there (all in the second part unless the group was made with starters apart).
    fn parts(&self, c: usize) -> (&[Slot<T>], &[Slot<T>]) {
        let (a, m, b) = (self.start[c] as usize, self.mid[c] as usize, self.start[c + 1] as usize);
        (&self.slots[a..m], &self.slots[m..b])
    }
}

/// The first and last column of each of a triangle's pieces ([`pieces`]): `[c0, c1]` of the first,
/// then of the second (`u32::MAX` for none, or for no piece: a whole-circle arc).
#[derive(Clone, Copy)]
struct Spans([u32; 4]);

impl Spans {
    fn of(t: &CylBound, col: impl Fn(f64) -> usize) -> Spans {
        if t.arc.is_none() {
            return Spans([u32::MAX; 4]);
        }
        let (p, q) = pieces(t.arc);
        let (q0, q1) = q.map_or((u32::MAX, u32::MAX), |q| (col(q[0]) as u32, col(q[1]) as u32));
        Spans([col(p[0]) as u32, col(p[1]) as u32, q0, q1])
    }

    /// Column insertions: the columns the pieces reach.
    fn inserts(&self) -> usize {
        let [p0, p1, q0, q1] = self.0;
        let n = |a: u32, b: u32| if a == u32::MAX { 0 } else { (b - a) as usize + 1 };
        n(p0, p1) + n(q0, q1)
    }
}

/// An integer whose order is that of [`f64::total_cmp`] on `x`: negative values (sign bit set) with
/// all bits flipped, so larger magnitudes come first, below the non-negative ones with the sign bit
/// set.
fn total_order_key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// The angular columns of the culling, planned once: [`CylSweep::pairs`] then sweeps them with any
/// filter, so a caller that decides pairs (the result check) does so inside the sweep, in parallel,
/// and never stores the pairs it excuses. Each group of columns is made where it is swept and
/// dropped after ([`Plan`]).
pub(crate) struct CylSweep<'a> {
    sides: Vec<&'a [CylBound]>,
    /// Each side's triangles' columns.
    spans: Vec<Vec<Spans>>,
    /// Each side's groups of columns (the same columns per group on both sides); none for no triangle.
    plans: Vec<Plan>,
}

/// Every pair of [`CylSweep::pairs`], unfiltered, or `None` where [`CylSweep::new`] is: the tests'
/// reference for the culling (the kernel's callers all sweep with a filter).
#[cfg(test)]
pub(crate) fn cyl_pairs(a: &CylBounds, b: Option<&CylBounds>) -> Option<Vec<(u32, u32)>> {
    Some(CylSweep::new(a, b)?.pairs(|_, _| true))
}

impl<'a> CylSweep<'a> {
    /// The columns for `a` × `b` (or `a` with itself); `None` when the bounds are too coarse for
    /// angular culling to pay (many triangles around the axis), and the caller's general path should run.
    ///
    /// Pairs come from angular columns: a pair whose arcs overlap has a common piece, which starts in
    /// exactly one column, and is reported there; within a column triangles are swept by height. Pairs
    /// whose arcs do not overlap but whose cores may are swept apart, by core height, and so are those
    /// of a triangle whose arc is the whole circle, against all, by height.
    pub(crate) fn new(a: &'a CylBounds, b: Option<&'a CylBounds>) -> Option<CylSweep<'a>> {
        let sides: Vec<&[CylBound]> = match b {
            Some(b) => vec![&a.bounds, &b.bounds],
            None => vec![&a.bounds],
        };
        let n: usize = sides.iter().map(|s| s.len()).sum();
        if n == 0 {
            return Some(CylSweep { sides, spans: Vec::new(), plans: Vec::new() });
        }
        // Columns about as wide as the typical arc.
        let mut widths: Vec<f64> = Vec::new();
        for s in &sides {
            widths.par_extend(s.par_iter().filter_map(|t| t.arc.map(|a| a[1] - a[0])));
        }
        if widths.is_empty() || widths.len() < n / 2 {
            return None;
        }
        let mid = widths.len() / 2;
        let (_, &mut median, _) = widths.select_nth_unstable_by(mid, f64::total_cmp);
        let k = if median > 0.0 { (4.0 / median).round().clamp(1.0, 65536.0) as usize } else { 65536 }.min(n.max(1));
        let col = |x: f64| ((x * k as f64 / 4.0) as usize).min(k - 1);
        // Each triangle's columns once, in parallel (the columns' serial passes read them).
        let spans: Vec<Vec<Spans>> = sides.iter().map(|s| s.par_iter().map(|t| Spans::of(t, col)).collect()).collect();
        let inserts: usize = spans.iter().map(|s| s.par_iter().map(Spans::inserts).sum::<usize>()).sum();
        if inserts > INSERT_BUDGET * n + 4 * k {
            return None;
        }
        // Groups of columns made on their own threads, a few per thread (one with one thread): the
        // more groups, the fewer slots held at once.
        let groups = match rayon::current_num_threads() {
            1 => 1,
            n => GROUPS_PER_THREAD * n,
        };
        let plans = spans.par_iter().map(|c| Plan::of(c, k, groups)).collect();
        Some(CylSweep { sides, spans, plans })
    }

    /// The pairs `(i, j)` of `a` × `b` (or of `a` with itself, `i < j`, when `b` is `None`) whose bounds
    /// [`CylBound::may_meet`] — a superset of the pairs of triangles that meet — and for which `keep`
    /// holds, `keep` called on each (with its repeats: pairs found by two sweeps, arcs that both wrap)
    /// from many threads; in column order, so the same for any number of threads.
    pub(crate) fn pairs(&self, keep: impl Fn(u32, u32) -> bool + Sync) -> Vec<(u32, u32)> {
        self.pairs_tagged(|_, _| true, |_, _| (), keep)
    }

    /// [`CylSweep::pairs`] with a first test on the two triangles' tags, `pass(tag of i, tag of j)`:
    /// the pairs kept are those for which both `pass` and `keep` hold, and `keep` is only called on
    /// pairs that pass (so it need not repeat that test). The tags of a pair found in a column are
    /// read from its slots; those of the others (found near the axis, or with a whole-circle triangle,
    /// which carry no slot) are `tag_of(side, i)`, as are those in the slots (`tag_of(side, i)` of
    /// each triangle, side 0 for `a`, 1 for `b`).
    pub(crate) fn pairs_tagged<T: Copy + Send + Sync + Default>(
        &self,
        pass: impl Fn(&T, &T) -> bool + Sync,
        tag_of: impl Fn(usize, u32) -> T + Sync,
        keep: impl Fn(u32, u32) -> bool + Sync,
    ) -> Vec<(u32, u32)> {
        if self.plans.is_empty() {
            return Vec::new();
        }
        // The pairs apart from the columns are found beside them: their serial sweeps would leave a
        // thread idle after the columns' parallel ones. They come after the columns' pairs.
        let (mut pairs, apart) =
            rayon::join(|| self.column_pairs(&pass, &tag_of, &keep), || self.pairs_apart(&pass, &tag_of, &keep));
        pairs.extend(apart);
        pairs
    }

    /// The pairs of [`CylSweep::pairs_tagged`] found in the columns, in column order.
    fn column_pairs<T: Copy + Send + Sync + Default>(
        &self,
        pass: &(impl Fn(&T, &T) -> bool + Sync),
        tag_of: &(impl Fn(usize, u32) -> T + Sync),
        keep: &(impl Fn(u32, u32) -> bool + Sync),
    ) -> Vec<(u32, u32)> {
        let two = self.sides.len() == 2;
        // One side is swept within each column, starters apart from the pieces continuing there; two
        // sides keep the plain order by height (the broadphase's order of pairs).
        let one = !two;
        let plan = &self.plans[0];
        // Group by group, each made here and dropped once swept; the groups' pairs joined in order.
        (0..plan.len())
            .into_par_iter()
            .map(|g| {
                let make = |n: usize| self.plans[n].group(g, self.sides[n], &self.spans[n], |t| tag_of(n, t), one);
                let (first, second) = if two { rayon::join(|| make(0), || Some(make(1))) } else { (make(0), None) };
                let [lo, hi] = plan.range(g);
                Self::group_pairs(lo..hi, &first, second.as_ref(), pass, keep)
            })
            .reduce(Vec::new, |mut a, mut b| {
                a.append(&mut b);
                a
            })
    }

    /// The pairs of [`CylSweep::column_pairs`] in columns `cs`, those of groups `first` (side 0) and
    /// `second` (side 1, if two sides) that hold them, in column order.
    fn group_pairs<T: Copy + Send + Sync + Default>(
        cs: std::ops::Range<usize>,
        first: &Group<T>,
        second: Option<&Group<T>>,
        pass: &(impl Fn(&T, &T) -> bool + Sync),
        keep: &(impl Fn(u32, u32) -> bool + Sync),
    ) -> Vec<(u32, u32)> {
        let lo = cs.start;
        // Per column, the pairs whose common piece starts there and whose heights and radii overlap;
        // one output buffer and one pair of active lists per parallel fold, the buffers joined in
        // column order.
        cs.into_par_iter()
            .fold(
                || (Vec::new(), Vec::new(), Vec::new()),
                |(mut out, mut ax, mut ay), c| {
                    let own = |x: &Slot<T>, y: &Slot<T>| {
                        (x.first as usize == c || y.first as usize == c)
                            && x.piece[0].max(y.piece[0]) <= x.piece[1].min(y.piece[1])
                            && overlap(x.r, y.r)
                    };
                    if let Some(second) = second {
                        let (xs, ys) = (first.column(c - lo), second.column(c - lo));
                        sweep2(
                            xs,
                            ys,
                            |x| x.h.map(f64::from),
                            |y| y.h.map(f64::from),
                            (&mut ax, &mut ay),
                            |x, y| {
                                if own(x, y) && pass(&x.tag, &y.tag) && keep(x.id, y.id) {
                                    out.push((x.id, y.id));
                                }
                            },
                        );
                    } else {
                        // The pieces starting here come first ([`Plan::group`]): their pairs with each
                        // other and with the pieces continuing here are the column's own, and the
                        // pairs of two continuing pieces (a quarter of those whose heights overlap, on
                        // the 2048-segment coaxial revolve) are not visited at all. Arcs are not
                        // empty, so two overlap exactly when their pieces here do.
                        let (starts, goes_on) = first.parts(c - lo);
                        let mut meet = |x: &Slot<T>, y: &Slot<T>| {
                            if x.id != y.id && overlap(x.piece, y.piece) && overlap(x.r, y.r) {
                                let (x, y) = if x.id < y.id { (x, y) } else { (y, x) };
                                if pass(&x.tag, &y.tag) && keep(x.id, y.id) {
                                    out.push((x.id, y.id));
                                }
                            }
                        };
                        let h = |x: &Slot<T>| x.h.map(f64::from);
                        sweep1(starts, h, &mut ax, &mut meet);
                        sweep2(starts, goes_on, h, h, (&mut ax, &mut ay), &mut meet);
                    }
                    (out, ax, ay)
                },
            )
            .map(|(out, _, _)| out)
            .reduce(Vec::new, |mut a, mut b| {
                a.append(&mut b);
                a
            })
    }

    /// The pairs of [`CylSweep::pairs_tagged`] found apart from the columns: near the axis, and with a
    /// triangle whose arc is the whole circle.
    fn pairs_apart<T: Copy + Send + Sync + Default>(
        &self,
        pass: &(impl Fn(&T, &T) -> bool + Sync),
        tag_of: &(impl Fn(usize, u32) -> T + Sync),
        keep: &(impl Fn(u32, u32) -> bool + Sync),
    ) -> Vec<(u32, u32)> {
        let two = self.sides.len() == 2;
        // Near the axis, pairs whose cores' heights overlap, but two triangles of one hub by their arcs
        // about it ([`NearAxis`]); whole-circle triangles (in no column) against all, by height. Found
        // serially (few), then filtered in parallel.
        let sides = &self.sides;
        let bound = |side: usize, t: u32| &sides[side][t as usize];
        let (whole, all): (Key, Key) = (|t| t.arc.is_none().then_some(t.h), |t| Some(t.h));
        let key = |e: &Keyed| e.1;
        // A triangle whose arc is the whole circle is rare (one across the axis): without one, the sweeps
        // against all need not sort all by height (two fifths of the culling in the check of the coaxial
        // revolve).
        let none_whole = |s: &[CylBound]| s.iter().all(|t| t.arc.is_some());
        let mut extra: Vec<(u32, u32)> = Vec::new();
        let (mut ax, mut ay) = (Vec::new(), Vec::new());
        let near: Vec<NearAxis> = sides.iter().map(|s| NearAxis::of(s)).collect();
        let groups = near.iter().map(|n| n.cores.len()).max().unwrap_or(0);
        let group = NearAxis::group;
        if two {
            let mut push = |x: &Keyed, y: &Keyed| {
                if bound(0, x.0).may_meet(bound(1, y.0)) {
                    extra.push((x.0, y.0));
                }
            };
            for gx in 0..groups {
                for gy in 0..groups {
                    // Two triangles of one hub (group 0 holds those of none) by their arcs about it.
                    let by_hub = gx == gy && gx > 0;
                    let (xs, ys) = (group(&near[0], gx, by_hub), group(&near[1], gy, by_hub));
                    sweep2(xs, ys, key, key, (&mut ax, &mut ay), &mut push);
                }
            }
            for (kx, ky, needed) in [(whole, all, !none_whole(sides[0])), (all, whole, !none_whole(sides[1]))] {
                if needed {
                    sweep2(&keyed(sides[0], kx), &keyed(sides[1], ky), key, key, (&mut ax, &mut ay), &mut push);
                }
            }
        } else {
            let mut push = |x: &Keyed, y: &Keyed| {
                if x.0 != y.0 && bound(0, x.0).may_meet(bound(0, y.0)) {
                    extra.push((x.0.min(y.0), x.0.max(y.0)));
                }
            };
            let n = &near[0];
            for gx in 0..groups {
                sweep1(group(n, gx, gx > 0), key, &mut ax, &mut push);
                for gy in gx + 1..groups {
                    sweep2(group(n, gx, false), group(n, gy, false), key, key, (&mut ax, &mut ay), &mut push);
                }
            }
            if !none_whole(sides[0]) {
                sweep2(&keyed(sides[0], whole), &keyed(sides[0], all), key, key, (&mut ax, &mut ay), &mut push);
            }
        }
        let other = usize::from(two);
        extra.into_par_iter().filter(|&(x, y)| pass(&tag_of(0, x), &tag_of(other, y)) && keep(x, y)).collect()
    }
}

/// The triangles of `s` that `key` gives an interval, with it, by its start (ties by position).
fn keyed(s: &[CylBound], key: Key) -> Vec<Keyed> {
    let mut v: Vec<Keyed> = s.iter().enumerate().filter_map(|(i, t)| key(t).map(|c| (i as u32, c))).collect();
    v.par_sort_unstable_by(|x, y| x.1[0].total_cmp(&y.1[0]).then(x.0.cmp(&y.0)));
    v
}

/// One side's triangles with a core, in groups: group 0 those without a hub ([`CylBound::hub`]),
/// group `1 + h` those of hub `h`. Two triangles' bounds may meet near the axis when their cores'
/// heights overlap, but two of one hub whose arcs about it are apart meet only there ([`super::hub`]):
/// a fan's triangles at a hub shared with the other side (or with itself) are paired by those arcs,
/// with their neighbours only, not each with all by height.
struct NearAxis {
    /// Per group, the triangles by core height ([`keyed`]).
    cores: Vec<Vec<Keyed>>,
    /// Per group, the triangles by their arc about the hub, a [`pieces`] entry per piece (none in
    /// group 0).
    arcs: Vec<Vec<Keyed>>,
}

impl NearAxis {
    /// Group `g`'s triangles by their arcs about its hub (`by_hub`) or by core height; none past the
    /// last group.
    fn group(&self, g: usize, by_hub: bool) -> &[Keyed] {
        let lists = if by_hub { &self.arcs } else { &self.cores };
        lists.get(g).map_or(&[], |l| l.as_slice())
    }

    fn of(s: &[CylBound]) -> NearAxis {
        let group = |t: &CylBound| t.hub.map_or(0, |h| 1 + h.hub as usize);
        let n = s.iter().filter(|t| t.core.is_some()).map(group).max().map_or(0, |g| g + 1);
        let sorted = |mut v: Vec<Keyed>| {
            v.sort_unstable_by(|x, y| x.1[0].total_cmp(&y.1[0]).then(x.0.cmp(&y.0)));
            v
        };
        if n <= 1 {
            // No hub (the usual case): one group, sorted in parallel as before hubs were known.
            return NearAxis { cores: vec![keyed(s, |t| t.core)], arcs: vec![Vec::new()] };
        }
        let (mut cores, mut arcs) = (vec![Vec::new(); n], vec![Vec::new(); n]);
        for (i, t) in s.iter().enumerate() {
            let Some(core) = t.core else { continue };
            cores[group(t)].push((i as u32, core));
            if let Some(h) = t.hub {
                let (p, q) = pieces(Some(h.arc));
                arcs[group(t)].extend(std::iter::once(p).chain(q).map(|a| (i as u32, a)));
            }
        }
        NearAxis { cores: cores.into_iter().map(sorted).collect(), arcs: arcs.into_iter().map(sorted).collect() }
    }
}

/// Calls `meet(x, y)` for every `x` of `xs` and `y` of `ys` whose intervals `hx(x)`, `hy(y)` overlap;
/// both lists sorted by their interval's start; `act` is scratch. The active lists hold each entry's
/// interval end and position ([`Active`]), not the entry: keeping one is a move of 16 bytes, not of
/// a whole slot.
fn sweep2<T>(
    xs: &[T],
    ys: &[T],
    hx: impl Fn(&T) -> [f64; 2],
    hy: impl Fn(&T) -> [f64; 2],
    act: (&mut Vec<Active>, &mut Vec<Active>),
    mut meet: impl FnMut(&T, &T),
) {
    let (act_x, act_y) = act;
    act_x.clear();
    act_y.clear();
    let (mut i, mut j) = (0, 0);
    while i < xs.len() || j < ys.len() {
        let take_x = j >= ys.len() || (i < xs.len() && hx(&xs[i])[0] <= hy(&ys[j])[0]);
        if take_x {
            let x = &xs[i];
            let [lo, hi] = hx(x);
            act_y.retain(|a| a.0 >= lo);
            for a in act_y.iter() {
                meet(x, &ys[a.1 as usize]);
            }
            act_x.push((hi, i as u32));
            i += 1;
        } else {
            let y = &ys[j];
            let [lo, hi] = hy(y);
            act_x.retain(|a| a.0 >= lo);
            for a in act_x.iter() {
                meet(&xs[a.1 as usize], y);
            }
            act_y.push((hi, j as u32));
            j += 1;
        }
    }
}

/// An entry of a sweep's active list: the end of its interval and its position in the sorted list.
type Active = (f64, u32);

/// Calls `meet(x, y)` once for every two entries of `xs` whose intervals `hx` overlap; `xs` sorted by
/// the interval's start; `act` is scratch (as in [`sweep2`]).
fn sweep1<T>(xs: &[T], hx: impl Fn(&T) -> [f64; 2], act: &mut Vec<Active>, mut meet: impl FnMut(&T, &T)) {
    act.clear();
    for (i, x) in xs.iter().enumerate() {
        let [lo, hi] = hx(x);
        act.retain(|a| a.0 >= lo);
        for a in act.iter() {
            meet(x, &xs[a.1 as usize]);
        }
        act.push((hi, i as u32));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::random_point;
    use crate::mesh::triangles_meet_improperly;
    use crate::mesh::SourceTag;
    use crate::profile::{Profile, ProfilePoint};
    use crate::revolve::{revolve, RevolveOptions};
    use glam::DMat4;

    /// A random unit vector.
    fn direction(seed: &mut u64) -> DVec3 {
        loop {
            let v = random_point(seed, 1.0);
            if v.length() > 0.2 {
                return v.normalize();
            }
        }
    }

    /// Random triangles about `f`'s axis: small ones at random angles (some across the wrap at angle
    /// 0, where the pseudo-angle goes from 4 back to 0), fan wedges with a corner on the axis,
    /// triangles across the axis, and large random ones.
    fn triangles(f: &Frame, seed: &mut u64, n: usize) -> Vec<[DVec3; 3]> {
        let mut rnd = || (random_point(seed, 1.0).x + 1.0) * 0.5;
        let mut out = Vec::new();
        for i in 0..n {
            let (r, a, h) = (0.2 + rnd(), rnd() * std::f64::consts::TAU, rnd());
            let step = 0.05 * rnd();
            let t = match i % 10 {
                0..4 => [
                    f.point_at(r, a, h),
                    f.point_at(r + 0.1 * rnd(), a + step, h + 0.1),
                    f.point_at(r, a + step, h - 0.05 * rnd()),
                ],
                4 | 5 => {
                    [f.point_at(r, -step, h), f.point_at(r + 0.2, step, h), f.point_at(r + 0.1 * rnd(), 0.0, h + 0.1)]
                }
                6 | 7 => [f.o + f.d * h, f.point_at(r, a, h + 0.1 * rnd()), f.point_at(r, a + step, h)],
                8 => [f.point_at(r, a, h), f.point_at(r, a + 2.2, h + 0.1), f.point_at(r, a + 4.3, h - 0.1)],
                _ => {
                    [f.point_at(r, a, h), f.point_at(rnd(), rnd() * 6.3, rnd()), f.point_at(rnd(), rnd() * 6.3, rnd())]
                }
            };
            out.push(t);
        }
        out
    }

    fn bounds_of(f: &Frame, tris: &[[DVec3; 3]], reach: f64, margin: f64) -> CylBounds {
        let points: Vec<DVec3> = tris.iter().flatten().copied().collect();
        let ids: Vec<[u32; 3]> = (0..tris.len() as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        CylBounds::of(f, &points, ids.into_par_iter(), margin, reach, &[])
    }

    fn reach_of(sets: &[&[[DVec3; 3]]]) -> f64 {
        sets.iter().flat_map(|s| s.iter().flatten()).fold(0.0f64, |r, p| r.max(p.abs().max_element()))
    }

    #[test]
    fn triangles_sharing_a_point_have_bounds_that_meet() {
        // Random triangles about random axes, each paired with one through a point of it (a corner, a
        // point inside, a point on an edge; on the axis for fan wedges): the bounds must allow it. The
        // same triangles moved apart along the axis, or turned away about it, must be told apart
        // (else the test would pass on bounds that hold everything).
        let mut seed = 3u64;
        let (mut apart, mut total) = (0, 0);
        for _ in 0..40 {
            let f = Frame::along(random_point(&mut seed, 3.0), direction(&mut seed));
            let ts = triangles(&f, &mut seed, 50);
            for t in &ts {
                let w = [0.2, 0.3, 0.5];
                let inside = t[0] * w[0] + t[1] * w[1] + t[2] * w[2];
                for (x, exact) in [(t[(seed % 3) as usize], true), (inside, false), (t[1] * 0.25 + t[2] * 0.75, false)]
                {
                    let u = [x, random_point(&mut seed, 2.0) + f.o, random_point(&mut seed, 2.0) + f.o];
                    let reach = reach_of(&[&[*t, u]]);
                    // A point computed on the triangle is within a rounding of it: a margin far above.
                    let b = bounds_of(&f, &[*t, u], reach, if exact { 0.0 } else { 1e-12 * reach });
                    assert!(b.bounds[0].may_meet(&b.bounds[1]), "{t:?} {u:?}");
                }
                for moved in [
                    t.map(|p| p + f.d * 1.5),
                    t.map(|p| DMat4::from_axis_angle(f.d, 3.0).transform_vector3(p - f.o) + f.o),
                ] {
                    let b = bounds_of(&f, &[*t, moved], reach_of(&[&[*t, moved]]), 0.0);
                    total += 1;
                    apart += usize::from(!b.bounds[0].may_meet(&b.bounds[1]));
                }
            }
        }
        // Only triangles across the axis (and the random large ones) keep overlapping when turned.
        assert!(apart * 10 >= total * 6, "{apart} of {total} told apart");
    }

    #[test]
    fn triangles_that_meet_are_never_culled() {
        // Brute force: every pair of random triangles about a random axis that meets (exactly, other
        // than at shared positions: they share none) has bounds that meet, with and without a margin.
        let mut seed = 17u64;
        let mut met = 0;
        for _ in 0..20 {
            let f = Frame::along(random_point(&mut seed, 2.0), direction(&mut seed));
            let ts = triangles(&f, &mut seed, 60);
            let us = triangles(&f, &mut seed, 60);
            let reach = reach_of(&[&ts, &us]);
            for margin in [0.0, 1e-9] {
                let (bt, bu) = (bounds_of(&f, &ts, reach, margin), bounds_of(&f, &us, reach, margin));
                for (t, x) in ts.iter().zip(&bt.bounds) {
                    for (u, y) in us.iter().zip(&bu.bounds) {
                        if triangles_meet_improperly(t, u) {
                            met += 1;
                            assert!(x.may_meet(y), "{t:?} {u:?}");
                        }
                    }
                }
            }
        }
        assert!(met > 100, "{met}");
    }

    #[test]
    fn columns_hold_each_piece_by_height_ties_by_id() {
        // Each column holds the pieces that reach it, by the start of the height interval, ties by id
        // and a wrapping arc's two pieces in order: as one stable sort of all triangles by height gave.
        // Heights are rounded to few values so ties are common; some arcs wrap, some are whole.
        let mut seed = 37u64;
        let f = Frame::along(random_point(&mut seed, 2.0), direction(&mut seed));
        let ts = triangles(&f, &mut seed, 500);
        let mut b = bounds_of(&f, &ts, reach_of(&[&ts]), 0.0);
        for x in &mut b.bounds {
            x.h[0] = (x.h[0] * 4.0).floor() / 4.0;
        }
        assert!(b.bounds.iter().any(|x| matches!(x.arc, Some([_, a1]) if a1 > 4.0)));
        for k in [1usize, 7, 64] {
            let col = |x: f64| ((x * k as f64 / 4.0) as usize).min(k - 1);
            let spans: Vec<Spans> = b.bounds.iter().map(|t| Spans::of(t, col)).collect();
            for groups in [1, 2, 3, k] {
                let cols = Columns::of(&b.bounds, &spans, k, |_| (), false, groups);
                let apart = Columns::of(&b.bounds, &spans, k, |_| (), true, groups);
                let mut order: Vec<usize> = (0..b.bounds.len()).collect();
                order.sort_by(|&x, &y| b.bounds[x].h[0].total_cmp(&b.bounds[y].h[0]));
                for c in 0..k {
                    let want: Vec<(u32, [f64; 2])> = order
                        .iter()
                        .filter(|&&t| b.bounds[t].arc.is_some())
                        .flat_map(|&t| {
                            let (p, q) = pieces(b.bounds[t].arc);
                            std::iter::once(p)
                                .chain(q)
                                .filter(|p| col(p[0]) <= c && c <= col(p[1]))
                                .map(move |p| (t as u32, p))
                        })
                        .collect();
                    // The slots hold the pieces rounded outward.
                    let rounded = |w: &[&(u32, [f64; 2])]| w.iter().map(|&&(t, p)| (t, outward(p))).collect::<Vec<_>>();
                    let got: Vec<(u32, [f32; 2])> = cols.column(c).iter().map(|s| (s.id, s.piece)).collect();
                    assert_eq!(got, rounded(&want.iter().collect::<Vec<_>>()), "column {c} of {k}");
                    assert!(cols.parts(c).0.is_empty());
                    // With starters apart: the same pieces, those starting in the column first, each
                    // part in the same order.
                    let (starts, goes_on) = apart.parts(c);
                    let ids = |xs: &[Slot<()>]| xs.iter().map(|s| (s.id, s.piece)).collect::<Vec<_>>();
                    let (want_starts, want_rest): (Vec<_>, Vec<_>) = want.iter().partition(|(_, p)| col(p[0]) == c);
                    assert_eq!(ids(starts), rounded(&want_starts), "column {c} of {k}");
                    assert_eq!(ids(goes_on), rounded(&want_rest), "column {c} of {k}");
                    assert!(
                        starts.iter().all(|s| s.first as usize == c) && goes_on.iter().all(|s| (s.first as usize) < c)
                    );
                }
            }
        }
    }

    #[test]
    fn total_order_keys_sort_as_total_cmp() {
        let mut seed = 9u64;
        let mut xs: Vec<f64> = (0..500).map(|_| random_point(&mut seed, 1e3).x).collect();
        xs.extend([
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            1e-310,
            -1e-310,
        ]);
        for x in &xs {
            for y in &xs {
                assert_eq!(total_order_key(*x).cmp(&total_order_key(*y)), x.total_cmp(y), "{x} {y}");
            }
        }
    }

    #[test]
    fn cyl_pairs_are_exactly_the_pairs_whose_bounds_meet() {
        // Against all pairs, on both sides and within one side, with wrapping arcs, fan wedges meeting
        // on the axis and whole-circle triangles among them.
        let mut seed = 5u64;
        for _ in 0..10 {
            let f = Frame::along(random_point(&mut seed, 2.0), direction(&mut seed));
            let (ts, us) = (triangles(&f, &mut seed, 300), triangles(&f, &mut seed, 200));
            let reach = reach_of(&[&ts, &us]);
            let (bt, bu) = (bounds_of(&f, &ts, reach, 0.0), bounds_of(&f, &us, reach, 0.0));
            let brute = |x: &CylBounds, y: &CylBounds, same: bool| -> Vec<(u32, u32)> {
                let mut v = Vec::new();
                for (i, a) in x.bounds.iter().enumerate() {
                    for (j, b) in y.bounds.iter().enumerate() {
                        if (!same || i < j) && a.may_meet(b) {
                            v.push((i as u32, j as u32));
                        }
                    }
                }
                v
            };
            let sorted = |mut v: Vec<(u32, u32)>| {
                v.sort_unstable();
                v.dedup();
                v
            };
            let two = sorted(cyl_pairs(&bt, Some(&bu)).expect("narrow arcs"));
            assert_eq!(two, brute(&bt, &bu, false));
            let one = sorted(cyl_pairs(&bt, None).expect("narrow arcs"));
            assert_eq!(one, brute(&bt, &bt, true));
            assert!(two.len() * 3 < bt.bounds.len() * bu.bounds.len(), "{}", two.len());
        }
    }

    #[test]
    fn the_sweep_keeps_exactly_what_its_filter_keeps_in_one_order() {
        // `CylSweep::pairs` with a filter: the pairs of `cyl_pairs` the filter keeps, each repeat
        // included, in the same order for any number of threads (the check reports the least hit; the
        // broadphase sorts, but an order that followed the threads would be a trap).
        let mut seed = 23u64;
        let f = Frame::along(random_point(&mut seed, 2.0), direction(&mut seed));
        let (ts, us) = (triangles(&f, &mut seed, 400), triangles(&f, &mut seed, 300));
        let reach = reach_of(&[&ts, &us]);
        let (bt, bu) = (bounds_of(&f, &ts, reach, 0.0), bounds_of(&f, &us, reach, 0.0));
        let odd = |i: u32, j: u32| (i * 7 + j * 3) % 5 < 2;
        for b in [None, Some(&bu)] {
            let all = cyl_pairs(&bt, b).expect("narrow arcs");
            let want: Vec<(u32, u32)> = all.iter().copied().filter(|&(i, j)| odd(i, j)).collect();
            assert!(!want.is_empty() && want.len() < all.len());
            let sweep = CylSweep::new(&bt, b).expect("narrow arcs");
            // Planned and swept in pools of 1, 3 and 4 threads: one group of columns, 12 and 16, the
            // same pairs in the same order.
            let in_pool = |n: usize| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("pool");
                pool.install(|| CylSweep::new(&bt, b).expect("narrow arcs").pairs(odd))
            };
            assert_eq!(in_pool(1), want);
            assert_eq!(in_pool(3), want);
            assert_eq!(in_pool(4), want);
            assert!(sweep.pairs(|_, _| false).is_empty());
            // Tagged with (side, position): a first test that reads the pair's own tags, in pair
            // order, keeps exactly the pairs both it and the filter keep, in the same order, and
            // the filter is asked only about pairs that pass (those found near the axis or with a
            // whole-circle triangle too, whose tags come from `tag_of`); one that fails everywhere
            // drops every pair.
            let other = usize::from(b.is_some());
            let tag_of = |side: usize, i: u32| (side, i);
            let tagged = &sweep;
            let pass = |x: &(usize, u32), y: &(usize, u32)| x.0 == 0 && y.0 == other && odd(x.1, y.1);
            let asked_after_pass = |i: u32, j: u32| {
                assert!(odd(i, j), "asked about a pair that failed the first test");
                true
            };
            assert_eq!(tagged.pairs_tagged(pass, tag_of, asked_after_pass), want);
            let third = |x: &(usize, u32), y: &(usize, u32)| (x.1 + y.1).is_multiple_of(3);
            let both: Vec<(u32, u32)> = want.iter().copied().filter(|&(i, j)| (i + j).is_multiple_of(3)).collect();
            assert!(!both.is_empty() && both.len() < want.len());
            assert_eq!(tagged.pairs_tagged(third, tag_of, odd), both);
            assert!(tagged.pairs_tagged(|_, _| false, tag_of, |_, _| true).is_empty());
        }
    }

    #[test]
    fn fan_wedges_meet_through_their_centre_only_when_it_is_shared() {
        // Two fans about one axis: wedges of one at height 0 and of the other at height 0 (sharing the
        // centre) or at 1e-3 (apart). Turned half a step, no two wedges of different fans share an
        // angle: only the core can keep them, and must exactly when the centres coincide.
        let f = Frame::along(DVec3::new(0.3, -0.2, 0.1), DVec3::new(1.0, 2.0, -0.5).normalize());
        let n = 64;
        let fan = |h: f64, turn: f64| -> Vec<[DVec3; 3]> {
            let step = std::f64::consts::TAU / n as f64;
            (0..n)
                .map(|k| {
                    [
                        f.o + f.d * h,
                        f.point_at(1.0, (k as f64 + turn) * step, h),
                        f.point_at(1.0, (k as f64 + 1.0 + turn) * step, h + 0.5),
                    ]
                })
                .collect()
        };
        for (h, shared) in [(0.0, true), (1e-3, false)] {
            let (a, b) = (fan(0.0, 0.0), fan(h, 0.5));
            let reach = reach_of(&[&a, &b]);
            let mut pairs =
                cyl_pairs(&bounds_of(&f, &a, reach, 0.0), Some(&bounds_of(&f, &b, reach, 0.0))).expect("fans");
            pairs.sort_unstable();
            pairs.dedup();
            if shared {
                assert_eq!(pairs.len(), n * n);
                // With the centre known as a hub, each wedge is paired by its arc about it: with the two
                // of the other fan that share an angle with it (half a step turned), and its
                // neighbours' pairs found in the columns; one fan with itself, with its neighbours.
                let hubs = [f.o];
                let with_hubs = |t: &[[DVec3; 3]]| {
                    let points: Vec<DVec3> = t.iter().flatten().copied().collect();
                    let ids: Vec<[u32; 3]> = (0..t.len() as u32).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect();
                    CylBounds::of(&f, &points, ids.into_par_iter(), 0.0, reach, &hubs)
                };
                let (ha, hb) = (with_hubs(&a), with_hubs(&b));
                assert!(ha.bounds.iter().all(|x| x.hub.is_some()));
                let mut two = cyl_pairs(&ha, Some(&hb)).expect("fans");
                two.sort_unstable();
                two.dedup();
                assert!(two.len() >= 2 * n && two.len() <= 3 * n, "{}", two.len());
                let mut one = cyl_pairs(&ha, None).expect("fan");
                one.sort_unstable();
                one.dedup();
                assert!(one.len() >= n && one.len() <= 2 * n, "{}", one.len());
            } else {
                // Neighbours (by angle) only.
                assert!(pairs.len() <= 3 * n, "{}", pairs.len());
                assert!(pairs.len() >= n, "{}", pairs.len());
            }
        }
    }

    fn revolved(points: &[(f64, f64)], segments: u32) -> Mesh {
        let closed = points[0].0 > 0.0;
        let profile =
            Profile { points: points.iter().map(|&(r, h)| ProfilePoint { r, h, smooth: false }).collect(), closed };
        revolve(&profile, &RevolveOptions { segments, sweep: None, tag: SourceTag(1), tolerance: None })
            .expect("revolve")
    }

    #[test]
    fn common_axis_is_found_for_coaxial_bodies_under_a_rigid_motion_only() {
        let a = revolved(&[(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0)], 64);
        let b = revolved(&[(0.0, -0.5), (0.6, -0.5), (1.2, 1.0), (0.0, 2.5)], 64);
        let motion = DMat4::from_translation(DVec3::new(0.3, -1.0, 2.0))
            * DMat4::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        let (ma, mb) = (a.transformed(&motion), b.transformed(&motion));
        let f = common_axis_and_hubs(&ma, &mb).0.expect("coaxial");
        let axis = motion.transform_vector3(DVec3::Y);
        assert!(f.d.cross(axis).length() < 1e-9, "{:?} vs {axis:?}", f.d);
        assert!(common_axis_and_hubs(&a, &b).0.is_some());
        // Moved off the axis, or with no fan (a tube), there is none.
        let off = b.transformed(&DMat4::from_translation(DVec3::new(0.01, 0.0, 0.0)));
        assert!(common_axis_and_hubs(&a, &off).0.is_none());
        let tube = revolved(&[(0.5, 0.0), (1.0, 0.0), (1.0, 1.0), (0.5, 1.0)], 64);
        assert!(common_axis_and_hubs(&a, &tube).0.is_none());
    }

    #[test]
    fn fan_centres_are_counted_by_position_over_a_centre_split_into_copies() {
        // A cylinder's cap centres, then the same mesh with each centre split into one copy per fan
        // triangle (as a result's vertex where the solid touches itself is split): each copy has
        // one triangle, the position all of them.
        let a = revolved(&[(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0)], 64);
        let centres = fan_centres(&a);
        let all = vec![true; a.positions.len()];
        assert_eq!(fan_centres_by_position(&a, &all), centres);
        assert_eq!(centres.len(), 2);
        let mut split = a.clone();
        for t in 0..split.triangles.len() {
            for k in 0..3 {
                let v = split.triangles[t][k] as usize;
                if centres.contains(&split.positions[v]) {
                    split.positions.push(split.positions[v]);
                    split.triangles[t][k] = split.positions.len() as u32 - 1;
                }
            }
        }
        assert_eq!(split.positions.len(), a.positions.len() + 2 * 64);
        assert!(fan_centres(&split).is_empty());
        let mut found = fan_centres_by_position(&split, &vec![true; split.positions.len()]);
        found.sort_by(|x, y| x.y.total_cmp(&y.y));
        let mut want = centres.clone();
        want.sort_by(|x, y| x.y.total_cmp(&y.y));
        assert_eq!(found, want);
        // The hubs of its own culling about its axis (turned off the coordinate axes) are the same
        // two, split or not; about an axis parallel to it but off by a hundredth there are none.
        let turn = glam::DMat4::from_rotation_translation(
            glam::DQuat::from_axis_angle(DVec3::new(2.0, -1.0, 3.0).normalize(), 0.7),
            DVec3::new(0.25, -0.5, 0.125),
        );
        let (a, split) = (a.transformed(&turn), split.transformed(&turn));
        let centres = fan_centres(&a);
        let axis = Frame::along(centres[0], (centres[1] - centres[0]).normalize());
        let hubs = |m: &Mesh, f: &Frame| {
            let mut h = hub::own(m, f, reach(&m.positions));
            h.sort_by(|x, y| x.to_array().partial_cmp(&y.to_array()).expect("finite"));
            h
        };
        let mut want = centres.clone();
        want.sort_by(|x, y| x.to_array().partial_cmp(&y.to_array()).expect("finite"));
        assert_eq!(hubs(&a, &axis), want);
        assert_eq!(hubs(&split, &axis), want);
        let off = Frame::along(centres[0] + axis.u * 0.01, (centres[1] - centres[0]).normalize());
        assert!(hubs(&a, &off).is_empty());
    }
}
