//! The operand pairs of each case kind: random placements and the degenerate ones, built so that the
//! degeneracy is exact (dyadic coordinates, exact motions, the seam at θ = 0 lying in z = 0).

use glam::DVec3;

use super::motion::{random_exact_frame, random_rigid_frame, Frame, Spin};
use super::profiles::{self as pr, Family};
use super::rng::SplitMix64;
use super::{BodySpec, CaseKind, Operand};
use crate::profile::Profile;

/// Segment counts skewed low: most in 3..=64, some up to 255, a few in 256..=512.
pub fn segments(rng: &mut SplitMix64) -> u32 {
    let u = rng.unit();
    if u < 0.88 {
        let v = rng.unit();
        3 + (61.0 * v * v).round() as u32
    } else if u < 0.96 {
        rng.range_u32(65, 255)
    } else {
        rng.range_u32(256, 512)
    }
}

fn body(profile: Profile, segments: u32) -> BodySpec {
    BodySpec { profile, segments, spin: Spin::None, frame: Frame::IDENTITY }
}

fn random_body(rng: &mut SplitMix64) -> BodySpec {
    let fam = pr::random_family(rng);
    let p = pr::of_family(rng, fam);
    body(p, segments(rng))
}

/// A monotone profile; `None` picks whether it has that cap at random.
fn mono(rng: &mut SplitMix64, bottom: Option<bool>, top: Option<bool>) -> Profile {
    let b = bottom.unwrap_or_else(|| rng.chance(0.5));
    let t = top.unwrap_or_else(|| rng.chance(0.5));
    pr::monotone(rng, b, t)
}

/// An open axis-to-axis profile: monotone or stepped.
fn solid_profile(rng: &mut SplitMix64) -> Profile {
    if rng.chance(0.5) {
        pr::of_family(rng, Family::Monotone)
    } else {
        pr::stepped(rng)
    }
}

/// The operands and the frame applied to both, for `kind`.
pub fn operands(kind: CaseKind, rng: &mut SplitMix64) -> (Operand, Operand, Frame) {
    let exact_common = |rng: &mut SplitMix64| {
        if rng.chance(0.5) {
            Frame::IDENTITY
        } else {
            random_exact_frame(rng, 1.0)
        }
    };
    let (a, b) = match kind {
        CaseKind::General | CaseKind::Bunny | CaseKind::Bench => general(rng),
        CaseKind::Coaxial => coaxial(rng),
        CaseKind::SharedCap => shared_cap(rng),
        CaseKind::Identical => {
            let a = random_body(rng);
            (a.clone(), a)
        }
        CaseKind::Nested => nested(rng),
        CaseKind::Disjoint => disjoint(rng),
        CaseKind::TouchFace => touch_face(rng),
        CaseKind::TouchEdge => touch_side(rng, false),
        CaseKind::TouchVertex => touch_side(rng, true),
        CaseKind::VertexOnFace => vertex_on_face(rng),
        CaseKind::EdgeCrossing => edge_crossing(rng),
        CaseKind::HalfStep => half_step(rng),
        CaseKind::DyadicShift => dyadic_shift(rng),
    };
    // Random placements may move both operands together by any rigid motion; degenerate ones only
    // by an exact one.
    let common = if kind.is_degenerate() {
        exact_common(rng)
    } else if rng.chance(0.5) {
        random_rigid_frame(rng, 1.0)
    } else {
        Frame::IDENTITY
    };
    (Operand::Revolved(a), Operand::Revolved(b), common)
}

/// Two random bodies, the second moved by a random rigid motion near the first.
fn general(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    let a = random_body(rng);
    let mut b = random_body(rng);
    b.frame = random_rigid_frame(rng, 0.5);
    (a, b)
}

/// Equal segment counts around one axis: shared side planes wherever the walls have equal radii.
fn coaxial(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    let n = segments(rng);
    let p = solid_profile(rng);
    let q = if rng.chance(0.5) {
        // The same body shifted along the axis (the peers' offset-cylinder failure).
        pr::shifted(&p, rng.dyadic(-1.0, 1.0, 3))
    } else {
        // Walls of the same radii at other heights.
        let radii: Vec<f64> = p.points.iter().map(|q| q.r).filter(|&r| r > 0.0).collect();
        let mut picked: Vec<f64> = radii.iter().copied().filter(|_| rng.chance(0.6)).collect();
        if picked.is_empty() {
            picked.push(radii.first().copied().unwrap_or(1.0));
        }
        pr::stepped_with_radii(rng, &picked)
    };
    (body(p, n), body(q, n))
}

/// Both bottoms in one plane (coaxial or offset by a dyadic step), overlapping.
fn shared_cap(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    let p = mono(rng, Some(true), None);
    let q0 = if rng.chance(0.5) { pr::stepped(rng) } else { mono(rng, Some(true), None) };
    let (hp, rp) = pr::bottom_cap(&p).unwrap_or((0.0, 1.0));
    let (hq, rq) = pr::bottom_cap(&q0).unwrap_or((0.0, 1.0));
    let q = pr::shifted(&q0, hp - hq);
    let na = segments(rng);
    let nb = if rng.chance(0.5) { na } else { segments(rng) };
    let mut b = body(q, nb);
    if rng.chance(0.5) {
        let d = rp.min(rq) / 4.0;
        b.frame = Frame::translation(DVec3::new(rng.dyadic(-d, d, 6), 0.0, rng.dyadic(-d, d, 6)));
    }
    (body(p, na), b)
}

/// A thin cylinder strictly inside a solid, in either order.
fn nested(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    let p = solid_profile(rng);
    let (lo, hi, rho) = pr::inner_cylinder(&p).unwrap_or((-0.25, 0.25, 1.0 / 64.0));
    let outer = body(p, segments(rng));
    let inner = body(pr::cylinder(rho, lo, hi), segments(rng));
    if rng.chance(0.5) {
        (outer, inner)
    } else {
        (inner, outer)
    }
}

/// Apart by a dyadic gap along x.
fn disjoint(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    let a = random_body(rng);
    let mut b = random_body(rng);
    let gap = pr::max_radius(&a.profile).0 + pr::max_radius(&b.profile).0 + rng.dyadic(1.0 / 8.0, 1.0, 3);
    b.frame = Frame::translation(DVec3::new(gap, rng.dyadic(-0.5, 0.5, 3), 0.0));
    (a, b)
}

/// The second body stands on the first's flat top: contact along a face only.
fn touch_face(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    let p = if rng.chance(0.5) { pr::stepped(rng) } else { mono(rng, None, Some(true)) };
    let q = if rng.chance(0.5) { pr::stepped(rng) } else { mono(rng, Some(true), None) };
    let (top, rp) = pr::top_cap(&p).unwrap_or((0.0, 1.0));
    let (bottom, rq) = pr::bottom_cap(&q).unwrap_or((0.0, 1.0));
    let mut b = body(pr::shifted(&q, top - bottom), segments(rng));
    if rng.chance(0.5) {
        let d = rp.min(rq) / 4.0;
        b.frame = Frame::translation(DVec3::new(rng.dyadic(-d, d, 6), 0.0, rng.dyadic(-d, d, 6)));
    }
    (body(p, segments(rng)), b)
}

/// Side by side, the second turned half a turn so that both seams (θ = 0, in z = 0) meet at
/// x = r_max(A): along a wall (edge contact, stepped profiles) or at one corner (vertex contact).
fn touch_side(rng: &mut SplitMix64, at_vertex: bool) -> (BodySpec, BodySpec) {
    let (p, q) = if at_vertex {
        let pick = |rng: &mut SplitMix64| {
            if rng.chance(0.2) {
                pr::fixed_shape(2)
            } else {
                pr::with_unique_max(&pr::of_family(rng, Family::Monotone))
            }
        };
        (pick(rng), pick(rng))
    } else {
        (pr::stepped(rng), pr::stepped(rng))
    };
    let (ra, alo, ahi) = pr::max_radius(&p);
    let (rb, blo, bhi) = pr::max_radius(&q);
    let dy = if at_vertex { alo - blo } else { (alo + ahi) / 2.0 - (blo + bhi) / 2.0 };
    let mut b = body(q, segments(rng));
    b.spin = Spin::HalfTurn;
    b.frame = Frame::translation(DVec3::new(ra + rb, dy, 0.0));
    (body(p, segments(rng)), b)
}

/// The second body's bottom apex (on the axis) rests on the first's flat top.
fn vertex_on_face(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    let p = if rng.chance(0.5) { pr::stepped(rng) } else { mono(rng, None, Some(true)) };
    let q = mono(rng, Some(false), None);
    let (top, rp) = pr::top_cap(&p).unwrap_or((0.0, 1.0));
    let apex = q.points.first().map_or(0.0, |x| x.h);
    let d = rp / 4.0;
    let mut b = body(pr::shifted(&q, top - apex), segments(rng));
    b.frame = Frame::translation(DVec3::new(rng.dyadic(-d, d, 6), 0.0, rng.dyadic(-d, d, 6)));
    (body(p, segments(rng)), b)
}

/// Both seams lie in the plane z = 0 and cross there: edges of A and B cross exactly.
fn edge_crossing(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    let a = body(solid_profile(rng), segments(rng));
    let mut b = body(solid_profile(rng), segments(rng));
    let ra = pr::max_radius(&a.profile).0;
    b.frame = Frame::translation(DVec3::new(rng.dyadic(0.25 * ra, ra, 6), rng.dyadic(-0.5, 0.5, 6), 0.0));
    (a, b)
}

/// The same segment count, the second turned by half a segment (π / N) about the shared axis.
fn half_step(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    let a = random_body(rng);
    let mut b = if rng.chance(0.5) {
        a.clone()
    } else {
        let fam = pr::random_family(rng);
        body(pr::of_family(rng, fam), a.segments)
    };
    b.spin = Spin::Radians(std::f64::consts::PI / f64::from(a.segments));
    (a, b)
}

/// A translation by an exact binary fraction: along the axis, or in all three coordinates.
fn dyadic_shift(rng: &mut SplitMix64) -> (BodySpec, BodySpec) {
    if rng.chance(0.1) {
        // The peers' failure: coaxial 64-segment cylinders (r 1, h 2) offset by 1 along the axis.
        let a = body(pr::cylinder(1.0, 0.0, 2.0), 64);
        let mut b = a.clone();
        b.frame = Frame::translation(DVec3::Y);
        return (a, b);
    }
    let a = random_body(rng);
    let mut b = if rng.chance(0.5) { a.clone() } else { random_body(rng) };
    let bits = rng.range_u32(1, 10) as i32;
    let t = if rng.chance(0.5) {
        DVec3::new(0.0, rng.dyadic(-1.0, 1.0, bits), 0.0)
    } else {
        DVec3::new(rng.dyadic(-0.5, 0.5, bits), rng.dyadic(-0.5, 0.5, bits), rng.dyadic(-0.5, 0.5, bits))
    };
    b.frame = Frame::translation(t);
    (a, b)
}

/// A revolved cutter for the bunny (≈ 10 units tall, centred near (0, 4.8, 0)): a random body
/// scaled by 4, placed by a random rigid motion around the bunny's middle, or coaxial with +Y.
pub fn bunny_cutter(rng: &mut SplitMix64) -> BodySpec {
    let fam = pr::random_family(rng);
    let p = pr::scaled(&pr::of_family(rng, fam), 4.0);
    let mut b = body(p, segments(rng));
    b.frame = if rng.chance(0.7) {
        match random_rigid_frame(rng, 2.0) {
            Frame::Rigid { rotation, translation } => {
                Frame::Rigid { rotation, translation: translation + DVec3::new(0.0, 4.75, 0.0) }
            }
            f => f,
        }
    } else {
        Frame::translation(DVec3::new(rng.dyadic(-1.0, 1.0, 3), rng.dyadic(3.0, 6.0, 3), rng.dyadic(-1.0, 1.0, 3)))
    };
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_counts_are_skewed_low() {
        let mut rng = SplitMix64::new(9);
        let n: Vec<u32> = (0..10_000).map(|_| segments(&mut rng)).collect();
        assert!(n.iter().all(|&k| (3..=512).contains(&k)));
        let low = n.iter().filter(|&&k| k <= 64).count();
        let high = n.iter().filter(|&&k| k >= 256).count();
        assert!(low > 8_500 && high > 200 && high < 800, "low {low} high {high}");
    }

    #[test]
    fn every_kind_places_valid_profiles() {
        let mut rng = SplitMix64::new(1);
        for kind in CaseKind::ALL {
            for _ in 0..200 {
                let (a, b, _) = operands(kind, &mut rng);
                for op in [a, b] {
                    let Operand::Revolved(s) = op else { continue };
                    assert!(pr::is_valid(&s.profile), "{kind:?}: {:?}", s.profile);
                    assert!((3..=512).contains(&s.segments));
                }
            }
        }
    }
}
