//! Candidate pairs that touch only at a corner they share, set apart before the intersections.
//!
//! Coaxial bodies that share a cap plane share its centre: both cap fans meet there, and every
//! triangle of one fan touches every triangle of the other at that point. No bound can part them (they
//! do touch), so the broadphase yields all n² pairs of the two fans: 2.1 million for a tube (a
//! cylinder minus a narrower one on the same caps) at 1024 segments, where the intersections and
//! the subdivision then took 2 of its 2.3 s. Such a pair adds nothing to either side: where two
//! triangles meet only at a corner both have, neither is cut. So each pair that shares exactly one
//! position is tested, exactly, for meeting only there ([`meet_only_at_shared_corner`]), and those
//! that do go to the vertex marks only (the shared point must still be found as a coincidence of the
//! two sides: [`super::near_vertices`]).
//!
//! Culled about a common axis, the broadphase itself now leaves out the pairs of a shared fan centre
//! whose arcs about it are apart ([`super::hub`]): what reaches this test there are the neighbours of
//! each wedge, a few per triangle. Without a common axis (fans meeting at a point off any shared axis)
//! it still sets apart all n².

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use crate::geom::{orient2d, orient3d, Sign};
use crate::mesh::Mesh;

/// Pairs of triangles (of `a`, of `b`).
type Pairs = Vec<(u32, u32)>;

/// `pairs` (triangle of `a`, triangle of `b`) split into those that may meet beyond a shared corner,
/// in their order, and those proven to touch only at one corner both have.
pub(crate) fn set_apart(a: &Mesh, b: &Mesh, pairs: Pairs) -> (Pairs, Pairs) {
    let corners = |m: &Mesh, t: u32| m.triangles[t as usize].map(|v| m.positions[v as usize]);
    let apart: Vec<bool> = pairs
        .par_iter()
        .with_min_len(4096)
        .map(|&(x, y)| meet_only_at_shared_corner(&corners(a, x), &corners(b, y)))
        .collect();
    if !apart.contains(&true) {
        return (pairs, Vec::new());
    }
    let (mut keep, mut touch) = (Vec::with_capacity(pairs.len()), Vec::new());
    for (p, gone) in pairs.into_iter().zip(apart) {
        if gone {
            touch.push(p)
        } else {
            keep.push(p)
        }
    }
    (keep, touch)
}

/// True when triangles `t` and `u` have exactly one position in common (equal coordinates, −0 and +0 alike) and are
/// proven, exactly, to meet there only: a sufficient test (false is no answer).
///
/// With `p` the shared corner: `u` meets the plane of `t` only at `p` when its two other corners lie
/// strictly on one side of it (or the same with `t` and `u` swapped). In one plane (cap fans), `t`
/// lies in its wedge at `p`, on one side of the line through `p` and each of its other corners; `u`
/// is apart from it when both its other corners lie strictly on the far side of one such line (or the
/// same swapped). The plane is seen along a coordinate axis in which `t` keeps an area: dropping a
/// coordinate is exact.
pub(crate) fn meet_only_at_shared_corner(t: &[DVec3; 3], u: &[DVec3; 3]) -> bool {
    // The one shared corner (i of t, j of u); none or several: no answer. Every candidate pair asks
    // this, so no allocation.
    let mut shared = None;
    for (i, &x) in t.iter().enumerate() {
        for (j, &y) in u.iter().enumerate() {
            if x == y {
                if shared.is_some() {
                    return false;
                }
                shared = Some((i, j));
            }
        }
    }
    let Some((i, j)) = shared else {
        return false;
    };
    let (p, t1, t2) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
    let (u1, u2) = (u[(j + 1) % 3], u[(j + 2) % 3]);
    let strictly_one_side = |s1: Sign, s2: Sign| s1 != Sign::Zero && s1 == s2;
    if strictly_one_side(orient3d(p, t1, t2, u1), orient3d(p, t1, t2, u2))
        || strictly_one_side(orient3d(p, u1, u2, t1), orient3d(p, u1, u2, t2))
    {
        return true;
    }
    let coplanar = [u1, u2].iter().all(|&x| orient3d(p, t1, t2, x) == Sign::Zero);
    if !coplanar {
        return false;
    }
    let Some(flat) =
        [|q: DVec3| DVec2::new(q.y, q.z), |q: DVec3| DVec2::new(q.z, q.x), |q: DVec3| DVec2::new(q.x, q.y)]
            .into_iter()
            .find(|f| orient2d(f(p), f(t1), f(t2)) != Sign::Zero)
    else {
        return false;
    };
    let (p, t1, t2, u1, u2) = (flat(p), flat(t1), flat(t2), flat(u1), flat(u2));
    // `x` and `y` strictly on the side of the line through `p` and `edge` away from `other`.
    let beyond = |edge: DVec2, other: DVec2, x: DVec2, y: DVec2| {
        let away = opposite(orient2d(p, edge, other));
        away != Sign::Zero && orient2d(p, edge, x) == away && orient2d(p, edge, y) == away
    };
    beyond(t1, t2, u1, u2) || beyond(t2, t1, u1, u2) || beyond(u1, u2, t1, t2) || beyond(u2, u1, t1, t2)
}

/// The other sign.
fn opposite(s: Sign) -> Sign {
    match s {
        Sign::Positive => Sign::Negative,
        Sign::Negative => Sign::Positive,
        Sign::Zero => Sign::Zero,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    #[test]
    fn slivers_of_two_fans_in_one_plane_touch_at_the_centre_only_when_their_wedges_part() {
        let o = DVec3::ZERO;
        let t = [o, v(1.0, 0.0, 0.0), v(1.0, 0.0, 0.1)];
        // Another wedge of the same plane (y = 0), apart: only the centre in common.
        assert!(meet_only_at_shared_corner(&t, &[o, v(0.0, 0.0, 1.0), v(-0.1, 0.0, 1.0)]));
        assert!(meet_only_at_shared_corner(&t, &[o, v(1.0, 0.0, -0.1), v(1.0, 0.0, -0.2)]));
        // The same wedge (shorter), overlapping: kept.
        assert!(!meet_only_at_shared_corner(&t, &[o, v(0.5, 0.0, 0.0), v(0.5, 0.0, 0.05)]));
        // Neighbours along a radial edge (the edge's line is no separator: corners on it): kept.
        assert!(!meet_only_at_shared_corner(&t, &[o, v(0.5, 0.0, 0.0), v(0.5, 0.0, -0.05)]));
        // Two positions in common: kept (that is an edge, not a corner).
        assert!(!meet_only_at_shared_corner(&t, &[o, v(1.0, 0.0, 0.0), v(1.0, 0.0, -0.1)]));
        // No position in common: not this test's question.
        assert!(!meet_only_at_shared_corner(&t, &[v(2.0, 0.0, 0.0), v(3.0, 0.0, 0.0), v(2.0, 1.0, 0.0)]));
    }

    #[test]
    fn a_cone_apex_on_a_cap_centre_touches_it_at_that_point_only_when_it_stays_on_one_side() {
        let o = DVec3::ZERO;
        let cap = [o, v(1.0, 0.0, 0.0), v(1.0, 0.0, 0.1)];
        // A cone above the cap plane y = 0, apex at its centre: apart.
        assert!(meet_only_at_shared_corner(&cap, &[o, v(0.5, 1.0, 0.0), v(0.5, 1.0, 0.1)]));
        // A triangle through the plane, crossing the cap: kept.
        assert!(!meet_only_at_shared_corner(&cap, &[o, v(1.0, 1.0, 0.05), v(1.0, -1.0, 0.05)]));
        // Through the plane beside the wedge: the cap lies on one side of its plane, so apart.
        assert!(meet_only_at_shared_corner(&cap, &[o, v(-1.0, 1.0, 0.05), v(-1.0, -1.0, 0.05)]));
    }

    #[test]
    fn pairs_set_apart_keep_their_order() {
        let fan = |r: f64, tag: u32| {
            let n = 8;
            let mut m = Mesh::new();
            m.positions.push(DVec3::ZERO);
            for k in 0..n {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                m.positions.push(v(r * a.cos(), 0.0, r * a.sin()));
            }
            m.triangles = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
            m.tags = vec![crate::mesh::SourceTag(tag); n as usize];
            m
        };
        let (a, b) = (fan(1.0, 1), fan(0.5, 2));
        let all: Vec<(u32, u32)> = (0..8).flat_map(|x| (0..8).map(move |y| (x, y))).collect();
        let (keep, touch) = set_apart(&a, &b, all.clone());
        // Each wedge meets its own and its two neighbours' (along the shared radial line).
        assert_eq!(keep.len(), 8 * 3, "{keep:?}");
        assert!(keep.iter().all(|&(x, y)| (x + 8 - y) % 8 <= 1 || (y + 8 - x) % 8 <= 1));
        assert_eq!(keep.len() + touch.len(), all.len());
        assert!(keep.windows(2).all(|w| w[0] < w[1]) && touch.windows(2).all(|w| w[0] < w[1]));
    }
}
