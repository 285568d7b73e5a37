//! Hubs: fan centres the triangles of the cylindrical culling have exactly as a corner, and each such
//! triangle's arc about its hub.
//!
//! Coaxial bodies on a shared cap plane share its centre: both cap fans meet there, and so do the
//! fan triangles of one body's cap (in a result's check, where one mesh is paired with itself). Near
//! the axis no angle about the culling's float axis holds, so [`super::frame::CylBound`] bounds the
//! points there by height only (its core), and every two fan triangles' cores meet at the centre: n²
//! pairs, 8.4 million for a 2048-segment tube (a cylinder minus a narrower one on the same caps),
//! swept one by one and then set apart one by one ([`super::corner_contact`]), nine tenths of its
//! boolean.
//!
//! About the hub itself the angle does hold. Seen from hub `c` across the frame's axis, through the
//! exact linear map `L(p) = (u·(p − c), w·(p − c))` of the frame's float vectors `u`, `w`, the hub's
//! image is exactly 0, and a triangle `(c, k, l)` is the cone `β L(k) + γ L(l)` (β, γ ≥ 0). When
//! `L(k)` and `L(l)` are proven less than a half turn apart, that cone is the short arc between their
//! directions, each known to within its rounding, and `L` maps the triangle one to one onto it. Two
//! triangles at one hub whose arcs are apart then meet at the hub only: a common point has image 0,
//! which in each triangle is `c` alone. The culling sweeps such triangles by these arcs instead of by
//! their cores ([`super::frame::CylSweep`]), so a fan meets only its neighbours there; a pair it skips
//! touches only at a corner both have, as a pair [`super::corner_contact`] sets apart does.

use glam::DVec3;

use super::frame::{self, Frame};
use crate::mesh::Mesh;

/// Bound on the error of one float pseudo-angle of a float point (as `frame`'s, a handful of
/// roundings of values at most 4, with a wide margin).
const DIA_ERR: f64 = 1e-14;
/// Relative bound on the error of each computed coordinate of `L(p)`, of `|p − c|∞`: `fl(p − c)` is
/// within one rounding per component, the dot product with a unit vector (`|u|₁ < 1.8`) adds `γ₃`:
/// below `1e-15`, with a wide margin.
const IMAGE_ERR: f64 = 1e-14;
/// Absolute floor of that bound, for differences whose products reach the subnormal range.
const IMAGE_FLOOR: f64 = 1e-300;
/// An image whose error bound exceeds this fraction of its radius gives no arc: the angle would not
/// hold (a corner too near the axis seen from the hub).
const MAX_TURN: f64 = 0.01;

/// A triangle's arc about its hub ([`arc_of`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct HubArc {
    /// The hub's position in the list of hubs the bounds were made with.
    pub hub: u8,
    /// Pseudo-angle interval `[a0, a1]` as [`super::frame::CylBound::arc`]'s: `0 ≤ a0 < 4`, `a1 < a0 + 4`,
    /// past 4 it wraps.
    pub arc: [f64; 2],
}

/// The fan centres of one operand, `fa`, that the other's, `fb`, also has (equal coordinates): the
/// hubs of a boolean's culling ([`super::frame::common_axis_and_hubs`]).
pub(crate) fn shared(fa: &[DVec3], fb: &[DVec3]) -> Vec<DVec3> {
    fa.iter().copied().filter(|c| fb.contains(c)).collect()
}

/// The fan centres of `m` near `f`'s axis, counted by position (a result's split vertices are one
/// centre): the hubs of its culling with itself about `f` (`reach` bounds `m`'s coordinates). Only
/// near the axis do the bounds have cores for the arcs to replace ([`Frame::near_axis`]); a fan
/// centre elsewhere needs none.
pub(crate) fn own(m: &Mesh, f: &Frame, reach: f64) -> Vec<DVec3> {
    frame::fan_centres_by_position(m, &f.near_axis(&m.positions, reach))
}

/// The arc about its hub of the triangle with corners `t`, when a corner is one of `hubs` (equal
/// coordinates; the first such corner) and the other two are proven less than a half turn apart
/// seen from it along `f`'s axis; the interval holds the direction of the image of every point of the
/// triangle but the hub (see the module's doc). `None` otherwise.
pub(crate) fn arc_of(f: &Frame, hubs: &[DVec3], t: &[DVec3; 3]) -> Option<HubArc> {
    if hubs.is_empty() {
        return None;
    }
    let (j, h) = (0..3).find_map(|j| hubs.iter().position(|&c| c == t[j]).map(|h| (j, h)))?;
    let c = t[j];
    let (dk, wk) = direction(f, t[(j + 1) % 3] - c)?;
    let (dl, wl) = direction(f, t[(j + 2) % 3] - c)?;
    let wide = wk.max(wl);
    let g = (dl - dk).rem_euclid(4.0);
    let (from, len) = if g + 2.0 * wide < 2.0 {
        (dk, g)
    } else if g - 2.0 * wide > 2.0 {
        (dl, 4.0 - g)
    } else {
        return None;
    };
    // Less than a half turn wide: never the whole circle.
    Some(HubArc { hub: h as u8, arc: frame::widened(from, from + len, wide)? })
}

/// The pseudo-angle of the image `L(c + q)` of `q = fl(p − c)`'s point, and the bound on how far the
/// exact image's pseudo-angle can be from it, or `None` when that bound is too wide to hold
/// ([`MAX_TURN`]). The exact image is within `s = √2 e` of the computed one, `e` the bound per
/// coordinate, so its direction within `asin(s / r) ≤ 1.01 s / r` of the computed one (`r` the exact
/// radius, at least the float one less its rounding and `s`); the pseudo-angle moves by at most the
/// angle.
fn direction(f: &Frame, q: DVec3) -> Option<(f64, f64)> {
    let [x, y] = f.across(q);
    let r = (x * x + y * y).sqrt() * (1.0 - 1e-13);
    let s = std::f64::consts::SQRT_2 * (IMAGE_ERR * q.abs().max_element() + IMAGE_FLOOR);
    // Also `None` for a NaN radius.
    (s < MAX_TURN * r).then(|| (frame::dia(x, y), DIA_ERR + 1.01 * s / (r - s)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::triangles_meet_improperly;

    /// The fan of `n` triangles about `c` in the plane across `f`'s axis, turned by `turn` steps, its
    /// rim at radius 1.
    fn fan(f: &Frame, c: DVec3, n: usize, turn: f64) -> Vec<[DVec3; 3]> {
        let step = std::f64::consts::TAU / n as f64;
        let rim = |k: f64| c + (f.point_at(1.0, (k + turn) * step, 0.0) - f.point_at(0.0, 0.0, 0.0));
        (0..n).map(|k| [c, rim(k as f64), rim(k as f64 + 1.0)]).collect()
    }

    #[test]
    fn arcs_of_a_fan_hold_its_wedges_and_part_all_but_neighbours() {
        let f = Frame::along(DVec3::new(0.3, -0.2, 0.1), DVec3::new(1.0, 2.0, -0.5).normalize());
        let c = DVec3::new(0.3, -0.2, 0.1) + DVec3::new(1.0, 2.0, -0.5).normalize() * 0.7;
        let n = 64;
        let (a, b) = (fan(&f, c, n, 0.0), fan(&f, c, n, 0.5));
        let arcs = |ts: &[[DVec3; 3]]| -> Vec<HubArc> {
            ts.iter().map(|t| arc_of(&f, &[DVec3::ZERO, c], t).expect("a wedge of a fan")).collect()
        };
        let (xa, xb) = (arcs(&a), arcs(&b));
        assert!(xa.iter().all(|x| x.hub == 1));
        let meet = |x: &HubArc, y: &HubArc| {
            [-4.0, 0.0, 4.0].iter().any(|&k| x.arc[0] <= y.arc[1] + k && y.arc[0] + k <= x.arc[1])
        };
        let mut kept = 0;
        for (t, x) in a.iter().zip(&xa) {
            for (u, y) in b.iter().zip(&xb) {
                if meet(x, y) {
                    kept += 1;
                } else {
                    // Apart by their arcs: they meet at the hub only (the rounded fans are not quite
                    // in one plane, so this is the exact general test, not a coplanar one).
                    assert!(!triangles_meet_improperly(t, u), "{t:?} {u:?}");
                }
            }
        }
        // Each wedge of one fan overlaps two of the other, turned half a step.
        assert_eq!(kept, 2 * n);
    }

    #[test]
    fn no_arc_without_exactly_one_hub_corner_or_for_a_half_turn() {
        let f = Frame::along(DVec3::ZERO, DVec3::Z);
        let c = DVec3::ZERO;
        let hubs = [c];
        // Off the hub by an ulp: no hub corner.
        let near = [DVec3::new(1e-300, 0.0, 0.0), DVec3::X, DVec3::Y];
        assert_eq!(arc_of(&f, &hubs, &near), None);
        // A half turn (the hub on the far edge, seen across the axis): no arc.
        assert_eq!(arc_of(&f, &hubs, &[c, DVec3::X, -DVec3::X + DVec3::Z]), None);
        // A corner straight above the hub: its direction does not hold.
        assert_eq!(arc_of(&f, &hubs, &[c, DVec3::X, DVec3::Z]), None);
        // A quarter turn holds, the interval wrapping past 4 when it starts below 0.
        let x = arc_of(&f, &hubs, &[c, DVec3::new(1.0, -1e-3, 0.0), DVec3::Y]).expect("quarter");
        assert!(x.arc[0] > 3.9 && x.arc[1] > 4.0 && x.arc[1] < 5.1, "{x:?}");
    }
}
