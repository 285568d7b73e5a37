//! Stage 2 — exact intersection of one candidate pair of triangles.
//!
//! Every decision is an `orient3d` sign of **input** vertices. The intersection of two non-coplanar
//! triangles is the overlap of two intervals on the line `L = plane(A) ∩ plane(B)`: each triangle meets
//! the other's plane in an interval whose ends are one of its vertices or the crossing of one of its edges
//! (read from the signs of its corners against the other plane). An end is represented by a line `p q`
//! through two corners of its triangle, `p` strictly off the other plane; two ends `x` (of A) and `y` (of
//! B) compare along `D = n_A × n_B` by `sign((y − x)·D) = orient3d(p_x, q_x, p_y, q_y)·σ_x·σ_y`, where `σ`
//! is the side of `p` (derivation: `det[q−p, r−p, s−p] = (y−x)·((s−r)×(q−p))`, and
//! `D·((s−r)×(q−p)) = (n_A·(s−r))(n_B·(q−p))`, whose sign is `σ_x σ_y`). So both the endpoints and their
//! order are exact, and each new point is *named* by its cause (see [`Name`]); its coordinates are
//! computed later, once per name, by [`Name::position`].
//!
//! Such comparisons are close calls where the operands are coaxial: the intersection curve of two
//! coaxial revolved surfaces passes (up to the rounding of `r·cos θ`) through the meridian edges of
//! both, and the two edges' lines are an ulp off coplanar, so the floating filter of `orient3d` fails and
//! its exact expansion runs (on the 2048-segment coaxial revolve: one of the four comparisons of every
//! pair, half of this stage's instructions). The same two edges are compared by the up to four pairs
//! around them, so [`intersect_pairs`] keeps those exact signs ([`Memo`]) for a run of candidates.

use glam::DVec3;
use rayon::prelude::*;
use smallvec::{smallvec, SmallVec};

use super::coplanar;
use super::retriangulate::FxMap;
use crate::geom::{collinear3d, orient3d, orient3d_fast, orient3d_filtered, Sign};
use crate::mesh::Mesh;

/// The two input meshes of one boolean.
#[derive(Clone, Copy)]
pub(crate) struct Operands<'a> {
    /// The meshes, A then B.
    pub mesh: [&'a Mesh; 2],
}

impl Operands<'_> {
    /// Corner indices of triangle `t` of side `s`.
    pub fn tri(&self, s: usize, t: u32) -> [u32; 3] {
        self.mesh[s].triangles[t as usize]
    }

    /// Position of vertex `v` of side `s`.
    pub fn pos(&self, s: usize, v: u32) -> DVec3 {
        self.mesh[s].positions[v as usize]
    }

    /// Corner positions of triangle `t` of side `s`.
    pub fn corners(&self, s: usize, t: u32) -> [DVec3; 3] {
        self.tri(s, t).map(|v| self.pos(s, v))
    }
}

/// The cause of a point of the intersection: its name is the same whichever pair of triangles finds it,
/// which is what makes the two sides share vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Name {
    /// Input vertex `v` of side `side` (0 = A, 1 = B).
    Vertex {
        /// 0 for A, 1 for B.
        side: u8,
        /// Vertex index in that mesh.
        v: u32,
    },
    /// Edge `e` (sorted vertex pair) of side `side` crossing the interior of triangle `t` of the other side.
    EdgeTri {
        /// Side of the edge.
        side: u8,
        /// The edge as a sorted vertex pair.
        e: [u32; 2],
        /// Triangle of the other side.
        t: u32,
    },
    /// Edge `ea` of A crossing edge `eb` of B at one point.
    EdgeEdge {
        /// Edge of A, sorted.
        ea: [u32; 2],
        /// Edge of B, sorted.
        eb: [u32; 2],
    },
}

impl Name {
    /// The f64 position, computed from the name alone so that every discoverer gets the same bits.
    ///
    /// The crossing parameter is evaluated in double-double arithmetic from the input coordinates and
    /// the point rounded once: a plain f64 evaluation loses all accuracy where it matters most to us —
    /// edges that cross at a tiny angle (the walls and caps of coaxial bodies, whose vertices are
    /// `r·cos θ` rounded) and thin triangles — and a point misplaced along its edge by many ulps makes
    /// cut segments cross or fold once the triangles are re-triangulated in rounded coordinates.
    pub fn position(&self, ops: &Operands) -> DVec3 {
        match *self {
            Name::Vertex { side, v } => ops.pos(side as usize, v),
            Name::EdgeTri { side, e, t } => {
                let (p, q) = (ops.pos(side as usize, e[0]), ops.pos(side as usize, e[1]));
                let c = ops.corners(1 - side as usize, t);
                // Signed volumes of p and q against the triangle's plane (orient3d determinants).
                let n = dd::normal(c[0], c[1], c[2]);
                let (dp, dq) = (dd::side(&n, c[0], p), dd::side(&n, c[0], q));
                on_level(clamp_to(dd::lerp(p, q, dp, dq), p, q), &c)
            }
            Name::EdgeEdge { ea, eb } => {
                let (p, q) = (ops.pos(0, ea[0]), ops.pos(0, ea[1]));
                let (r, w) = (ops.pos(1, eb[0]), ops.pos(1, eb[1]));
                // The edges meet, so they are coplanar: intersect them in the axis plane where they are
                // farthest from parallel; the parameter along `p q` is the same in 3D. That plane is
                // the one where `p` and `q` are farthest apart across the line of `r w` (the largest
                // denominator of the parameter, in double-double). An axis chosen by the f64 normal
                // `(q − p) × (w − r)` fails for edges at a tiny angle: its one non-zero component can
                // round to zero, and the edges then project onto one line, the parameter 0/0 (seed 123
                // case 313: coaxial radial edges of a cap and an annulus in one plane h = const, an
                // ulp off parallel; the point went to the middle of the annulus edge, far off the cap).
                let by_axis = [0, 1, 2].map(|axis| {
                    let pr = |x: DVec3| coplanar::project(x, axis);
                    (dd::orient2d(pr(r), pr(w), pr(p)), dd::orient2d(pr(r), pr(w), pr(q)))
                });
                let den = |x: &(dd::Dd, dd::Dd)| x.0.sub(x.1).to_f64().abs();
                let (mut dp, mut dq) = by_axis[0];
                for x in &by_axis[1..] {
                    if den(x) > den(&(dp, dq)) {
                        (dp, dq) = *x;
                    }
                }
                on_level(clamp_to(dd::lerp(p, q, dp, dq), p, q), &[r, w])
            }
        }
    }

    /// Whether `p` is exactly this point, by exact predicates: the input vertex itself, or a point on
    /// both input features that name it. A line meets a plane it crosses, or a line it crosses, in one
    /// point, so a rounded position that passes is the named point, not a neighbour within rounding.
    pub fn is_exactly_at(&self, ops: &Operands, p: DVec3) -> bool {
        let on_edge = |s: usize, e: [u32; 2]| collinear3d(ops.pos(s, e[0]), ops.pos(s, e[1]), p);
        match *self {
            Name::Vertex { side, v } => ops.pos(side as usize, v) == p,
            Name::EdgeTri { side, e, t } => {
                let c = ops.corners(1 - side as usize, t);
                on_edge(side as usize, e) && orient3d(c[0], c[1], c[2], p) == Sign::Zero
            }
            Name::EdgeEdge { ea, eb } => on_edge(0, ea) && on_edge(1, eb),
        }
    }
}

/// Double-double arithmetic (about 106 bits) for the positions of named points; never for decisions.
mod dd {
    use glam::{DVec2, DVec3};

    /// An unevaluated sum `hi + lo` with `|lo| ≤ ulp(hi)/2`.
    #[derive(Clone, Copy, Debug)]
    pub struct Dd {
        hi: f64,
        lo: f64,
    }

    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let bb = s - a;
        Dd { hi: s, lo: (a - (s - bb)) + (b - bb) }
    }

    fn quick(a: f64, b: f64) -> Dd {
        let s = a + b;
        Dd { hi: s, lo: b - (s - a) }
    }

    impl Dd {
        /// The exact difference of two doubles.
        pub fn diff(a: f64, b: f64) -> Dd {
            two_sum(a, -b)
        }
        pub fn add(self, o: Dd) -> Dd {
            let s = two_sum(self.hi, o.hi);
            let t = two_sum(self.lo, o.lo);
            let u = quick(s.hi, s.lo + t.hi);
            quick(u.hi, u.lo + t.lo)
        }
        pub fn neg(self) -> Dd {
            Dd { hi: -self.hi, lo: -self.lo }
        }
        pub fn sub(self, o: Dd) -> Dd {
            self.add(o.neg())
        }
        pub fn mul(self, o: Dd) -> Dd {
            let p = self.hi * o.hi;
            let e = self.hi.mul_add(o.hi, -p);
            quick(p, e + (self.hi * o.lo + self.lo * o.hi))
        }
        pub fn div(self, o: Dd) -> Dd {
            let q1 = self.hi / o.hi;
            let r = self.sub(o.mul(Dd { hi: q1, lo: 0.0 }));
            let q2 = r.hi / o.hi;
            quick(q1, q2)
        }
        pub fn to_f64(self) -> f64 {
            self.hi + self.lo
        }
    }

    fn d3(a: DVec3, b: DVec3) -> [Dd; 3] {
        [Dd::diff(a.x, b.x), Dd::diff(a.y, b.y), Dd::diff(a.z, b.z)]
    }

    /// The normal `(b − a) × (c − a)` of the plane through `a, b, c`, for [`side`].
    pub fn normal(a: DVec3, b: DVec3, c: DVec3) -> [Dd; 3] {
        let (u, v) = (d3(b, a), d3(c, a));
        let cx = u[1].mul(v[2]).sub(u[2].mul(v[1]));
        let cy = u[2].mul(v[0]).sub(u[0].mul(v[2]));
        let cz = u[0].mul(v[1]).sub(u[1].mul(v[0]));
        [cx, cy, cz]
    }

    /// `det[b − a, c − a, d − a]`, the orient3d determinant, from `n = normal(a, b, c)`: one normal
    /// serves both ends of an edge crossing the plane, with the very operations (so the very value) of
    /// the determinant evaluated whole.
    pub fn side(n: &[Dd; 3], a: DVec3, d: DVec3) -> Dd {
        let w = d3(d, a);
        n[0].mul(w[0]).add(n[1].mul(w[1])).add(n[2].mul(w[2]))
    }

    /// Relative error allowed per double-double operation in [`orient3d_sign`]'s bound: 16u² (u = 2⁻⁵³),
    /// over twice the proven bounds of the two algorithms used (see there).
    const OP_ERR: f64 = 16.0 * (f64::EPSILON / 2.0) * (f64::EPSILON / 2.0);
    /// [`orient3d_sign`]'s error factor on the permanent, 2⁻⁹⁶: ten times the `5·OP_ERR + O(u³)` derived
    /// there (which covers the permanent's own rounding, a factor `1 + 12u`, with room to spare).
    const DET_ERR: f64 = 256.0 * f64::EPSILON * f64::EPSILON;
    const _: () = assert!(DET_ERR > 10.0 * 5.0 * OP_ERR);

    /// The sign of `det[b − a, c − a, d − a]` (that of [`crate::geom::orient3d`]) as `-1, 0, 1` when
    /// its double-double evaluation proves it, else `None` (an exact zero is never proven): the second
    /// stage after the float filter, for the close calls of coaxial operands, where the determinant
    /// is about a rounding of `r·cos θ` times the permanent — far above this evaluation's error, and
    /// below the float filter's — and robust's adaptive stages cost about five times as much.
    ///
    /// Why the bound holds. The differences are exact (two-sum). The determinant is then
    /// `Σ_k (u_i v_j − u_j v_i) w_k` by double-double products (`mul`: Dekker's product of the high
    /// parts plus the rounded cross terms, DWTimesDW1 in Joldes, Muller & Popescu, "Tight and rigorous
    /// error bounds for basic building blocks of double-word arithmetic", 2017: relative error ≤ 7u²)
    /// and sums (`add`: AccurateDWPlusDW there, ≤ 3u² + 13u³). With ε ≥ either per operation and
    /// `M_k = |u_i v_j| + |u_j v_i|`: each product is within `ε|u_i v_j|`, the minor within
    /// `(2ε + ε²) M_k`, its product with `w_k` within `(3ε + O(ε²)) M_k |w_k|`, and the two sums add
    /// `ε` each of at most `(1 + O(ε))` times the permanent `P = Σ M_k |w_k|`: in all
    /// `(5ε + O(ε²)) P`. The permanent is computed from the high parts (`|x| ≤ |x_hi|(1 + u)`, eight
    /// roundings of non-negative terms): within a factor `1 + 12u` of a bound of `P`. Underflow
    /// adds at most a few `2⁻¹⁰⁷⁴` per operation, times at most `|w| ≤ 2·10¹⁰⁰` (the kernel's
    /// coordinate limit, which also keeps every value below overflow): the floor `1e-200` holds
    /// all of it.
    pub fn orient3d_sign(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> Option<i32> {
        let (u, v, w) = (d3(b, a), d3(c, a), d3(d, a));
        let minor = |i: usize, j: usize| u[i].mul(v[j]).sub(u[j].mul(v[i]));
        let det = minor(1, 2).mul(w[0]).add(minor(2, 0).mul(w[1])).add(minor(0, 1).mul(w[2]));
        let m = |i: usize, j: usize| (u[i].hi * v[j].hi).abs() + (u[j].hi * v[i].hi).abs();
        let permanent = m(1, 2) * w[0].hi.abs() + m(2, 0) * w[1].hi.abs() + m(0, 1) * w[2].hi.abs();
        // `det.hi` is `hi + lo` rounded: beyond the bound it has the sign of the evaluated value.
        let err = DET_ERR * permanent + 1e-200;
        if det.hi > err {
            Some(1)
        } else if det.hi < -err {
            Some(-1)
        } else {
            None
        }
    }

    /// `det[b − a, c − a]`, the orient2d determinant.
    pub fn orient2d(a: DVec2, b: DVec2, c: DVec2) -> Dd {
        let (ux, uy) = (Dd::diff(b.x, a.x), Dd::diff(b.y, a.y));
        let (vx, vy) = (Dd::diff(c.x, a.x), Dd::diff(c.y, a.y));
        ux.mul(vy).sub(uy.mul(vx))
    }

    /// The point where a quantity that is `dp` at `p` and `dq` at `q` (affinely) vanishes, rounded once.
    pub fn lerp(p: DVec3, q: DVec3, dp: Dd, dq: Dd) -> DVec3 {
        let den = dp.sub(dq);
        let s = if den.hi == 0.0 { Dd { hi: 0.5, lo: 0.0 } } else { dp.div(den) };
        let s = if s.hi < 0.0 {
            Dd { hi: 0.0, lo: 0.0 }
        } else if s.hi > 1.0 {
            Dd { hi: 1.0, lo: 0.0 }
        } else {
            s
        };
        let at = |a: f64, b: f64| Dd { hi: a, lo: 0.0 }.add(Dd::diff(b, a).mul(s)).to_f64();
        DVec3::new(at(p.x, q.x), at(p.y, q.y), at(p.z, q.z))
    }
}

/// `x` with each coordinate that all of `on` share set to that value: the exact point lies on the
/// feature they span (a triangle, an edge), and where that feature is level along an axis (a cap in
/// the plane h = 0) its coordinate there is known exactly. The double-double position is not exact
/// (about 2⁻¹⁰⁶ relative to the inputs), which near zero is no rounding at all: crossings of the
/// cutter's meridian edges with the cylinder's bottom cap came out at h = −6·10⁻³³, so the
/// 2048-segment coaxial revolve's difference had 1,554 vertices within 10⁻¹² of its caps' planes and
/// not on them, and a body standing on its cap overlapped it (`boolean_regress`). Set on the cap,
/// 864 of those crossings also round to the crossing of the cap's radial edge beside them (one point
/// instead of a needle to repair).
fn on_level(mut x: DVec3, on: &[DVec3]) -> DVec3 {
    for k in 0..3 {
        if on.iter().all(|c| c[k] == on[0][k]) {
            x[k] = on[0][k];
        }
    }
    x
}

/// Rounding may push a computed point a hair outside its edge; keep it in the edge's box.
fn clamp_to(x: DVec3, p: DVec3, q: DVec3) -> DVec3 {
    // Onto the exact predicates' grid too (a change only within 2⁻³⁰⁶ of zero, by at most 2⁻³⁵⁹): the
    // result is an operand of the next boolean, whose exact tests need it (`geom::EXACT_GRID`). Both
    // ends are on the grid and the rounding is monotone, so the point stays between them.
    x.clamp(p.min(q), p.max(q)).to_array().map(crate::geom::onto_exact_grid).into()
}

/// Compares two rounded points that lie (exactly, before rounding) on the segment from `a` to `b` by
/// their order from `a`: every coordinate of a point moving along the segment is monotone, and
/// rounding to nearest is monotone, so comparing coordinates (the edge's longest axis first, each
/// signed by the edge's direction) orders rounded points weakly right. A parameter computed from the
/// rounded coordinates (a dot product) is not monotone at the scale of one ulp, where the points of
/// coaxial bodies crowd.
pub(crate) fn cmp_along(a: DVec3, b: DVec3, x: DVec3, y: DVec3) -> std::cmp::Ordering {
    let d = b - a;
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|&i, &j| d[j].abs().total_cmp(&d[i].abs()).then(i.cmp(&j)));
    for k in axes {
        let o = x[k].total_cmp(&y[k]);
        let o = if d[k] < 0.0 { o.reverse() } else { o };
        if d[k] != 0.0 && o != std::cmp::Ordering::Equal {
            return o;
        }
    }
    std::cmp::Ordering::Equal
}

/// Where a point lies on one triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Loc {
    /// At corner `k`.
    Corner(u8),
    /// Inside edge `k` (from corner `k` to corner `k + 1`).
    Edge(u8),
    /// In the open triangle.
    Interior,
}

/// One point of a pair's intersection and where it lies on the A and on the B triangle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hit {
    /// Its cause.
    pub name: Name,
    /// Location on the A triangle, then on the B triangle.
    pub loc: [Loc; 2],
}

/// What one pair of triangles contributes. A crossing pair (all but the coplanar ones) has at most two
/// points and one segment, held inline: two allocations per pair were a tenth of this stage's time.
#[derive(Clone, Debug)]
pub(crate) struct PairResult {
    /// Triangle of A, then of B.
    pub tri: [u32; 2],
    /// Points on both triangles.
    pub hits: SmallVec<[Hit; 2]>,
    /// Segments (indices into `hits`) lying on both triangles.
    pub segments: SmallVec<[[u8; 2]; 1]>,
    /// `Some(normals agree)` when the triangles are coplanar.
    pub coplanar: Option<bool>,
}

/// A feature of one triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Feature {
    Vertex(u8),
    Edge(u8),
    Face,
}

impl Feature {
    fn loc(self) -> Loc {
        match self {
            Feature::Vertex(k) => Loc::Corner(k),
            Feature::Edge(k) => Loc::Edge(k),
            Feature::Face => Loc::Interior,
        }
    }
}

/// An end of a triangle's interval on `L`: the crossing of line `p q` with the other plane, `p` strictly on
/// side `sigma` of it. `id` holds the vertex indices of `p` and `q` (the key of [`Memo`]).
#[derive(Clone, Copy, Debug)]
struct End {
    feature: Feature,
    p: DVec3,
    q: DVec3,
    id: [u32; 2],
    sigma: i32,
}

/// A triangle's interval on `L`, ordered along its own `n × n_other`.
#[derive(Clone, Copy, Debug)]
struct Interval {
    start: End,
    end: End,
    /// The feature holding the open interval: an edge lying on the other plane, or the face.
    interior: Feature,
}

/// The interval of triangle `p` (corner indices `ix`, corner signs `s` against the other plane); `None`
/// never happens for the sign patterns the caller passes (not all equal, not all zero), but is kept for
/// safety.
fn interval(p: &[DVec3; 3], ix: &[u32; 3], s: &[i32; 3]) -> Option<Interval> {
    let zeros = s.iter().filter(|&&x| x == 0).count();
    let next = |k: usize| (k + 1) % 3;
    let prev = |k: usize| (k + 2) % 3;
    match zeros {
        0 => {
            let (mut start, mut end) = (None, None);
            for k in 0..3 {
                let (a, b) = (s[k], s[next(k)]);
                if a != b {
                    let e = End {
                        feature: Feature::Edge(k as u8),
                        p: p[k],
                        q: p[next(k)],
                        id: [ix[k], ix[next(k)]],
                        sigma: a,
                    };
                    if a < 0 {
                        start = Some(e);
                    } else {
                        end = Some(e);
                    }
                }
            }
            Some(Interval { start: start?, end: end?, interior: Feature::Face })
        }
        1 => {
            let k = s.iter().position(|&x| x == 0)?;
            let (sp, sn) = (s[prev(k)], s[next(k)]);
            let vertex =
                End { feature: Feature::Vertex(k as u8), p: p[next(k)], q: p[k], id: [ix[next(k)], ix[k]], sigma: sn };
            if sp == sn {
                return Some(Interval { start: vertex, end: vertex, interior: Feature::Face });
            }
            let edge = End {
                feature: Feature::Edge(next(k) as u8),
                p: p[next(k)],
                q: p[prev(k)],
                id: [ix[next(k)], ix[prev(k)]],
                sigma: sn,
            };
            if sp < 0 {
                Some(Interval { start: vertex, end: edge, interior: Feature::Face })
            } else {
                Some(Interval { start: edge, end: vertex, interior: Feature::Face })
            }
        }
        2 => {
            let m = s.iter().position(|&x| x != 0)?;
            let k = next(m);
            let at =
                |v: usize| End { feature: Feature::Vertex(v as u8), p: p[m], q: p[v], id: [ix[m], ix[v]], sigma: s[m] };
            let (start, end) = if s[m] > 0 { (at(next(k)), at(k)) } else { (at(k), at(next(k))) };
            Some(Interval { start, end, interior: Feature::Edge(k as u8) })
        }
        _ => None,
    }
}

/// `sign((y − x)·D)` for an end `x` of A and an end `y` of B.
fn cmp(x: &End, y: &End, memo: &mut Memo) -> i32 {
    memo.orient3d(x, y) * x.sigma * y.sigma
}

/// Candidate pairs per [`Memo`]: the pairs come sorted by A triangle, and the pairs around one
/// (A edge, B edge) are those of the two A triangles beside it, a few dozen positions apart in the
/// coaxial revolves' order (most repeats fall in one run; a run per thread is what keeps it exact and
/// lock-free).
const MEMO_RUN: usize = 1024;

/// The exact signs of `orient3d(p, q, r, s)` for an A edge line `p q` and a B edge line `r s` that the
/// floating filter could not settle, by the lines' sorted vertex indices (the determinant changes sign
/// when either pair is swapped, so one entry serves both orders).
#[derive(Default)]
pub(crate) struct Memo {
    signs: FxMap<(u64, u64), i8>,
}

impl Memo {
    /// `orient3d(x.p, x.q, y.p, y.q)` as `-1, 0, 1`, exactly: [`orient3d_filtered`], else, once per pair
    /// of lines in this memo, the double-double filter [`dd::orient3d_sign`], else the exact predicate.
    fn orient3d(&mut self, x: &End, y: &End) -> i32 {
        let (pa, pb, pc, pd) = (x.p, x.q, y.p, y.q);
        if let Some(s) = orient3d_filtered(pa, pb, pc, pd) {
            return s.as_i32();
        }
        let line = |id: [u32; 2]| {
            let (lo, hi) = (id[0].min(id[1]), id[0].max(id[1]));
            ((lo as u64) << 32 | hi as u64, id[0] > id[1])
        };
        let ((ka, fa), (kb, fb)) = (line(x.id), line(y.id));
        let flip = if fa != fb { -1 } else { 1 };
        let exact = || dd::orient3d_sign(pa, pb, pc, pd).unwrap_or_else(|| orient3d(pa, pb, pc, pd).as_i32());
        let s = *self.signs.entry((ka, kb)).or_insert_with(|| (exact() * flip) as i8);
        s as i32 * flip
    }
}

/// The sign of [`crate::geom::orient3d`]`(pa, pb, pc, pd)` as `-1, 0, 1`, exactly, filtered first.
#[inline]
fn orient(pa: DVec3, pb: DVec3, pc: DVec3, pd: DVec3) -> i32 {
    orient3d_fast(pa, pb, pc, pd).as_i32()
}

/// [`intersect_pair`] of every candidate `(A triangle, B triangle)`, in order, keeping those that meet;
/// `stop` is asked before each pair (once it is true the remaining pairs are skipped). The result is the
/// same for any thread count: the memo only keeps exact signs.
pub(crate) fn intersect_pairs(
    ops: &Operands,
    candidates: &[(u32, u32)],
    stop: &(dyn Fn() -> bool + Sync),
) -> Vec<PairResult> {
    candidates
        .par_chunks(MEMO_RUN)
        .flat_map_iter(|run| {
            // Sized for a run's lines up front: growing it rehashed every run's table several times.
            let mut memo = Memo { signs: FxMap::with_capacity_and_hasher(MEMO_RUN / 2, Default::default()) };
            run.iter().filter_map(move |&(x, y)| if stop() { None } else { intersect_with(ops, x, y, &mut memo) })
        })
        .collect()
}

fn sorted(a: u32, b: u32) -> [u32; 2] {
    [a.min(b), a.max(b)]
}

/// The exact intersection of triangle `ta` of A with triangle `tb` of B, or `None` when they are disjoint.
#[cfg(test)]
pub(crate) fn intersect_pair(ops: &Operands, ta: u32, tb: u32) -> Option<PairResult> {
    intersect_with(ops, ta, tb, &mut Memo::default())
}

/// [`intersect_pair`] with the exact signs of `memo`.
fn intersect_with(ops: &Operands, ta: u32, tb: u32, memo: &mut Memo) -> Option<PairResult> {
    let (ia, ib) = (ops.tri(0, ta), ops.tri(1, tb));
    let (pa, pb) = (ops.corners(0, ta), ops.corners(1, tb));
    let sb = pb.map(|x| orient(pa[0], pa[1], pa[2], x));
    if sb.iter().all(|&x| x > 0) || sb.iter().all(|&x| x < 0) {
        return None;
    }
    if sb.iter().all(|&x| x == 0) {
        return coplanar::overlay(ops, ta, tb);
    }
    let sa = pa.map(|x| orient(pb[0], pb[1], pb[2], x));
    if sa.iter().all(|&x| x > 0) || sa.iter().all(|&x| x < 0) || sa.iter().all(|&x| x == 0) {
        return None;
    }
    let it = interval(&pa, &ia, &sa)?;
    let iu = interval(&pb, &ib, &sb)?;
    // B's interval is ordered along −D: its start is its high end.
    let (u_lo, u_hi) = (iu.end, iu.start);
    // The two comparisons that pick each end of the overlap, then only those of the other two that
    // the outcome reads (`c_el` where the low end is B's or the high end is A's and may be B's low
    // end, `c_sh` the other way round): a fifth of the comparisons fewer on the coaxial revolve.
    let c_sl = cmp(&it.start, &u_lo, memo);
    let c_eh = cmp(&it.end, &u_hi, memo);
    let lo_from_b = c_sl > 0;
    let hi_from_b = c_eh < 0;
    // Never read unless computed (see each use below): the placeholder is not a sign.
    const UNREAD: i32 = 2;
    let c_el = if lo_from_b || (!hi_from_b && c_eh != 0) { cmp(&it.end, &u_lo, memo) } else { UNREAD };
    let c_sh = if hi_from_b || (!lo_from_b && c_sl != 0) { cmp(&it.start, &u_hi, memo) } else { UNREAD };
    if (lo_from_b && !hi_from_b && c_el > 0) || (!lo_from_b && hi_from_b && c_sh < 0) {
        return None;
    }
    // Each end of the overlap as (feature on A, feature on B).
    let lo = if lo_from_b {
        let fa = if c_el == 0 { it.end.feature } else { it.interior };
        (fa, u_lo.feature)
    } else {
        let fb = if c_sl == 0 {
            u_lo.feature
        } else if c_sh == 0 {
            u_hi.feature
        } else {
            iu.interior
        };
        (it.start.feature, fb)
    };
    let hi = if hi_from_b {
        let fa = if c_sh == 0 { it.start.feature } else { it.interior };
        (fa, u_hi.feature)
    } else {
        let fb = if c_eh == 0 {
            u_hi.feature
        } else if c_el == 0 {
            u_lo.feature
        } else {
            iu.interior
        };
        (it.end.feature, fb)
    };
    let hit = |(fa, fb): (Feature, Feature)| -> Option<Hit> {
        let edge_a = |k: u8| sorted(ia[k as usize], ia[(k as usize + 1) % 3]);
        let edge_b = |k: u8| sorted(ib[k as usize], ib[(k as usize + 1) % 3]);
        let name = match (fa, fb) {
            (Feature::Vertex(k), _) => Name::Vertex { side: 0, v: ia[k as usize] },
            (_, Feature::Vertex(k)) => Name::Vertex { side: 1, v: ib[k as usize] },
            (Feature::Edge(i), Feature::Edge(j)) => Name::EdgeEdge { ea: edge_a(i), eb: edge_b(j) },
            (Feature::Edge(i), Feature::Face) => Name::EdgeTri { side: 0, e: edge_a(i), t: tb },
            (Feature::Face, Feature::Edge(j)) => Name::EdgeTri { side: 1, e: edge_b(j), t: ta },
            (Feature::Face, Feature::Face) => return None,
        };
        Some(Hit { name, loc: [fa.loc(), fb.loc()] })
    };
    let (h0, h1) = (hit(lo)?, hit(hi)?);
    if h0.name == h1.name || same_point(&h0, &h1) {
        return Some(PairResult { tri: [ta, tb], hits: smallvec![h0], segments: SmallVec::new(), coplanar: None });
    }
    Some(PairResult { tri: [ta, tb], hits: smallvec![h0, h1], segments: smallvec![[0, 1]], coplanar: None })
}

/// Two different names for one point: only vertex names can alias (an A and a B vertex at one position).
fn same_point(x: &Hit, y: &Hit) -> bool {
    x.loc[0] == y.loc[0]
        && x.loc[1] == y.loc[1]
        && matches!(x.loc[0], Loc::Corner(_))
        && matches!(x.loc[1], Loc::Corner(_))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::SourceTag;

    fn ops_of<'a>(a: &'a Mesh, b: &'a Mesh) -> Operands<'a> {
        Operands { mesh: [a, b] }
    }

    fn tri_mesh(p: [DVec3; 3]) -> Mesh {
        Mesh::from_triangles(p.to_vec(), vec![[0, 1, 2]], SourceTag(0))
    }

    /// Points of two meridian edges at one angle, `r·cos θ` rounded: an ulp off coplanar, the close
    /// calls of coaxial operands.
    fn meridian(r: f64, h: f64, theta: f64) -> DVec3 {
        DVec3::new(r * theta.cos(), h, -r * theta.sin())
    }

    #[test]
    fn filter_decides_only_with_the_exact_sign() {
        let mut seed = 99u64;
        let (mut decided, mut close) = (0, 0);
        for k in 0..4000 {
            let theta = k as f64 * 0.0123;
            let [a, b, c, d] = if k % 2 == 0 {
                [0.0; 4].map(|_| crate::mesh::test_shapes::random_point(&mut seed, 1.0))
            } else {
                [
                    meridian(1.0, 0.0, theta),
                    meridian(1.0, 2.0, theta),
                    meridian(0.6, -0.5, theta),
                    meridian(1.2, 1.0, theta),
                ]
            };
            let exact = orient3d(a, b, c, d).as_i32();
            match orient3d_filtered(a, b, c, d).map(crate::geom::Sign::as_i32) {
                Some(s) => {
                    assert_eq!(s, exact, "{a:?} {b:?} {c:?} {d:?}");
                    decided += 1;
                }
                None => close += 1,
            }
            assert_eq!(orient(a, b, c, d), exact);
        }
        // Both kinds occur: random points are clear, the meridian quadruples are not.
        assert!(decided > 1900 && close > 1900, "{decided} decided, {close} close");
    }

    #[test]
    fn double_double_filter_decides_only_with_the_exact_sign() {
        let mut seed = 5u64;
        let mut int = |n: u64| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 33) % n) as f64 - (n / 2) as f64
        };
        let (mut close, mut decided) = (0, 0);
        for k in 0..6000 {
            let theta = 0.001 + k as f64 * 0.0123;
            // Powers of two scale exactly (the same signs), tiny ones to where the floor decides.
            let scale = [1.0, 2f64.powi(-200), 2f64.powi(300), 2f64.powi(-250)][k % 4];
            let [a, b, c, d] = if k % 3 == 2 {
                // Exactly coplanar (small integers, d = b + c − a exactly): never decided.
                let [a, b, c] = [0; 3].map(|_| DVec3::new(int(64), int(64), int(64)));
                [a, b, c, b + c - a]
            } else {
                let r = 1.0 + (k % 7) as f64 * 0.1;
                [
                    meridian(1.0, 0.0, theta),
                    meridian(1.0, 2.0, theta),
                    meridian(0.6 * r, -0.5, theta),
                    meridian(r, 1.0, theta),
                ]
            }
            .map(|p| p * scale);
            let exact = orient3d(a, b, c, d).as_i32();
            let coplanar = k % 3 == 2;
            match dd::orient3d_sign(a, b, c, d) {
                Some(s) => {
                    assert_eq!(s, exact, "{a:?} {b:?} {c:?} {d:?}");
                    assert!(!coplanar);
                    decided += usize::from(scale >= 1.0 && orient3d_filtered(a, b, c, d).is_none());
                }
                None => assert!(exact == 0 || scale < 1.0, "{a:?} {b:?} {c:?} {d:?}"),
            }
            close += usize::from(scale >= 1.0 && !coplanar && exact != 0 && orient3d_filtered(a, b, c, d).is_none());
        }
        // It decides every close call of the float filter at ordinary scales.
        assert!(close > 1000 && decided == close, "{decided} of {close} close calls decided");
    }

    #[test]
    fn memo_gives_the_exact_sign_for_either_order_of_each_line() {
        // Sized for a run's lines up front: growing it rehashed every run's table several times.
        let mut memo = Memo { signs: FxMap::with_capacity_and_hasher(MEMO_RUN / 2, Default::default()) };
        for k in 0..300 {
            let theta = 0.3 + k as f64 * 0.0217;
            let pts = [meridian(1.0, 0.0, theta), meridian(1.0, 2.0, theta)];
            let qts = [meridian(0.6, -0.5, theta), meridian(1.2, 1.0, theta)];
            let (ia, ib) = ([2 * k, 2 * k + 1], [2 * k + 7, 2 * k + 3]);
            for (i, j) in [(0, 1), (1, 0)] {
                for (u, v) in [(0, 1), (1, 0)] {
                    let end = |p: DVec3, q: DVec3, id: [u32; 2]| End { feature: Feature::Face, p, q, id, sigma: 1 };
                    let x = end(pts[i], pts[j], [ia[i], ia[j]]);
                    let y = end(qts[u], qts[v], [ib[u], ib[v]]);
                    assert_eq!(memo.orient3d(&x, &y), orient3d(x.p, x.q, y.p, y.q).as_i32(), "angle {k}");
                }
            }
        }
        // One exact evaluation per pair of lines that the filter left open.
        assert!(!memo.signs.is_empty() && memo.signs.len() <= 300, "{}", memo.signs.len());
    }

    #[test]
    fn pairs_in_runs_are_those_of_each_pair_alone() {
        let a = crate::mesh::uv_sphere(DVec3::ZERO, 1.0, 16, 8, SourceTag(1)).expect("sphere");
        let b = a.transformed(&glam::DMat4::from_rotation_z(0.3));
        let ops = ops_of(&a, &b);
        let all: Vec<(u32, u32)> =
            (0..a.triangles.len() as u32).flat_map(|x| (0..b.triangles.len() as u32).map(move |y| (x, y))).collect();
        let runs = intersect_pairs(&ops, &all, &|| false);
        let alone: Vec<PairResult> = all.iter().filter_map(|&(x, y)| intersect_pair(&ops, x, y)).collect();
        assert!(!alone.is_empty());
        assert_eq!(format!("{runs:?}"), format!("{alone:?}"));
        assert!(intersect_pairs(&ops, &all, &|| true).is_empty());
    }

    #[test]
    fn crossing_triangles_give_edge_face_segment() {
        let a = tri_mesh([DVec3::new(-1.0, 0.0, -1.0), DVec3::new(1.0, 0.0, -1.0), DVec3::new(0.5, 0.0, 1.0)]);
        let b = tri_mesh([DVec3::new(0.0, -1.0, -0.5), DVec3::new(0.0, 1.0, -0.5), DVec3::new(0.0, 0.5, 3.0)]);
        let ops = ops_of(&a, &b);
        let r = intersect_pair(&ops, 0, 0).expect("they cross");
        assert_eq!(r.segments[..], [[0, 1]]);
        let names: Vec<Name> = r.hits.iter().map(|h| h.name).collect();
        assert!(names.contains(&Name::EdgeTri { side: 1, e: [0, 1], t: 0 }), "{names:?}");
        assert!(names.iter().any(|n| matches!(n, Name::EdgeTri { side: 0, .. })), "{names:?}");
        for h in &r.hits {
            let x = h.name.position(&ops);
            assert_eq!(x.y, 0.0);
            assert!(x.x.abs() < 1e-15);
        }
    }

    #[test]
    fn separated_triangles_give_nothing() {
        let a = tri_mesh([DVec3::ZERO, DVec3::X, DVec3::Z]);
        let b = tri_mesh([DVec3::new(0.0, 1.0, 0.0), DVec3::new(1.0, 1.0, 0.0), DVec3::new(0.0, 2.0, 1.0)]);
        assert!(intersect_pair(&ops_of(&a, &b), 0, 0).is_none());
    }

    #[test]
    fn overlap_order_is_exact_for_touching_intervals() {
        // B's interval on L ends exactly where A's begins: one point, an A vertex on a B edge.
        let a = tri_mesh([DVec3::new(1.0, 0.0, 0.0), DVec3::new(3.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 1.0)]);
        let b = tri_mesh([DVec3::new(0.0, -1.0, 0.0), DVec3::new(1.0, 1.0, 0.0), DVec3::new(1.0, -1.0, 0.0)]);
        // b lies in z = 0 and a touches that plane along its edge 0; they share the point (1, 0, 0).
        let r = intersect_pair(&ops_of(&a, &b), 0, 0).expect("they touch");
        assert_eq!(r.hits.len(), 1);
        assert_eq!(r.hits[0].name, Name::Vertex { side: 0, v: 0 });
        assert_eq!(r.hits[0].loc, [Loc::Corner(0), Loc::Edge(1)]);
    }

    #[test]
    fn edge_triangle_points_are_rounded_once() {
        // The plane z = c (c = 0.1 rounded) is crossed by vertical edges: the exact crossing has z = c
        // and its x, y those of the edge, so a correctly rounded position is exactly (x, y, c).
        let c = 0.1;
        let b = tri_mesh([DVec3::new(0.0, 0.0, c), DVec3::new(1.0, 0.0, c), DVec3::new(0.0, 1.0, c)]);
        for k in 1..200 {
            let (x, y) = (0.3 + k as f64 * 1e-3, 0.2 + k as f64 * 7e-4);
            let (lo, hi) = (c - 0.7 * k as f64 / 200.0, c + 0.013 * k as f64);
            let a = tri_mesh([DVec3::new(x, y, lo), DVec3::new(x, y, hi), DVec3::new(x + 1.0, y, hi)]);
            let ops = ops_of(&a, &b);
            let n = Name::EdgeTri { side: 0, e: [0, 1], t: 0 };
            assert_eq!(n.position(&ops), DVec3::new(x, y, c), "edge {k}");
        }
    }

    #[test]
    fn points_on_an_edge_compare_by_coordinates() {
        use std::cmp::Ordering::*;
        let (a, b) = (DVec3::new(1.0, 0.0, 0.0), DVec3::new(-1.0, 2.0, 0.0));
        let x = DVec3::new(0.5, 0.5, 0.0);
        let y = DVec3::new(0.5, 0.5 + f64::EPSILON, 0.0);
        // Both axes are as long: x decides first (reversed, as x decreases from a to b), then y.
        assert_eq!(cmp_along(a, b, x, y), Less);
        assert_eq!(cmp_along(a, b, y, x), Greater);
        assert_eq!(cmp_along(a, b, DVec3::new(0.0, 1.0, 0.0), DVec3::new(-1e-17, 1.0, 0.0)), Less);
        assert_eq!(cmp_along(a, b, x, x), Equal);
    }

    #[test]
    fn edge_through_edge_is_named_edge_edge() {
        // A's edge 0 runs along x at z = 0 and passes exactly through B's vertical edge at x = 0.
        let a = tri_mesh([DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, 0.0, 1.0)]);
        let b = tri_mesh([DVec3::new(0.0, -1.0, 0.0), DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.5, 0.0, -1.0)]);
        let r = intersect_pair(&ops_of(&a, &b), 0, 0).expect("they touch");
        assert!(r.hits.iter().any(|h| matches!(h.name, Name::EdgeEdge { .. })), "{r:?}");
    }

    #[test]
    fn edges_an_ulp_off_parallel_in_an_axis_plane_cross_where_they_do() {
        // Seed 123 case 313: a radial edge of an annulus and one of a cap fan, both at h = 0.25 and
        // at one angle up to the rounding of r·cos θ. The f64 normal of the two edges rounds to zero;
        // they cross exactly 1.3% along the annulus edge, 0.44% along the cap's.
        let y = 0.25;
        let a = tri_mesh([
            DVec3::new(0.09656781074217106, y, -0.29720516134223546),
            DVec3::new(0.42972675780266123, y, -1.3225629679729478),
            DVec3::new(0.6589736087515137, y, -1.2245781614882763),
        ]);
        let b = tri_mesh([
            DVec3::new(0.10139620127927962, y, -0.31206541940934723),
            DVec3::ZERO.with_y(y),
            DVec3::new(0.15548815487395268, y, -0.28894540889049214),
        ]);
        let ops = ops_of(&a, &b);
        let (p, q) = (a.positions[0], a.positions[1]);
        assert_eq!((q - p).cross(b.positions[1] - b.positions[0]).y, 0.0, "the premise: the f64 normal vanishes");
        let x = Name::EdgeEdge { ea: [0, 1], eb: [0, 1] }.position(&ops);
        let s = (x - p).length() / (q - p).length();
        assert!((s - 0.013144917500222).abs() < 1e-9, "{x:?} at {s} along A's edge");
        assert_eq!(x.y, y);
    }
}
