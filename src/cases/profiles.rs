//! Random valid profiles and fixed shapes: the generatrices the case generator revolves.
//!
//! Every generated profile is valid by construction: r ≥ 0 everywhere, only the two ends of an open
//! profile touch the axis, and the polygon closed by the axis is simple (open profiles are monotone
//! in h; closed loops are star-shaped around a centre off the axis with angular gaps below π).
//! Coordinates are dyadic (multiples of 1/64 or 1/256) so that cases built from them can share
//! heights, radii and planes exactly.

use crate::profile::{Profile, ProfilePoint};

use super::rng::SplitMix64;

/// A sharp profile point.
pub fn pt(r: f64, h: f64) -> ProfilePoint {
    ProfilePoint { r, h, smooth: false }
}

/// An open profile from sharp points.
pub fn open(points: &[(f64, f64)]) -> Profile {
    Profile { points: points.iter().map(|&(r, h)| pt(r, h)).collect(), closed: false }
}

/// Which random family a profile comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Family {
    /// Axis to axis, strictly increasing h inside, optional flat caps at the ends.
    Monotone,
    /// Axis to axis in alternating horizontal and vertical steps: flat rings and cylinders.
    Stepped,
    /// A closed star-shaped loop off the axis: a ring or a lumpy torus.
    StarLoop,
    /// One of the fixed shapes of [`fixed_shape`].
    Fixed,
    /// One of the named presets of [`crate::profile::presets`] (smooth points included), centred
    /// on h = 0.
    Preset,
}

/// A random open profile, monotone in h, centred near h = 0, with a flat cap at the bottom and/or
/// top when asked for.
pub fn monotone(rng: &mut SplitMix64, bottom_cap: bool, top_cap: bool) -> Profile {
    let k = rng.range_u32(2, 6) as usize;
    let mut h = rng.dyadic(-1.0, -0.5, 6);
    let mut inner = Vec::with_capacity(k);
    for _ in 0..k {
        inner.push((rng.dyadic(1.0 / 16.0, 1.5, 6), h));
        h += rng.dyadic(1.0 / 16.0, 2.0 / k as f64, 6).max(1.0 / 64.0);
    }
    let (first, last) = (inner[0], inner[k - 1]);
    let mut points = Vec::with_capacity(k + 2);
    points.push(if bottom_cap { (0.0, first.1) } else { (0.0, first.1 - rng.dyadic(1.0 / 8.0, 0.5, 6)) });
    points.extend(inner);
    points.push(if top_cap { (0.0, last.1) } else { (0.0, last.1 + rng.dyadic(1.0 / 8.0, 0.5, 6)) });
    open(&points)
}

/// A random stepped profile: flat rings and cylinder walls, one to four walls.
pub fn stepped(rng: &mut SplitMix64) -> Profile {
    let walls = rng.range_u32(1, 4) as usize;
    let radii: Vec<f64> = (0..walls).map(|_| rng.dyadic(1.0 / 8.0, 1.5, 6)).collect();
    stepped_with_radii(rng, &radii)
}

/// A stepped profile with the given wall radii (bottom to top) and random heights.
pub fn stepped_with_radii(rng: &mut SplitMix64, radii: &[f64]) -> Profile {
    let mut h = rng.dyadic(-1.0, -0.25, 6);
    let mut r_prev = 0.0;
    let mut points = vec![(0.0, h)];
    for &r0 in radii {
        // Different from the last radius so that no three consecutive points are collinear.
        let r = if r0 == r_prev { r0 + 1.0 / 64.0 } else { r0 };
        points.push((r, h));
        h += rng.dyadic(1.0 / 8.0, 1.0, 6);
        points.push((r, h));
        r_prev = r;
    }
    points.push((0.0, h));
    open(&points)
}

/// The profile with its largest radius reached at one corner only: other corners at that radius
/// are pulled in by 1/64 (profiles stay valid: they are monotone in h).
pub fn with_unique_max(p: &Profile) -> Profile {
    let (r, _, _) = max_radius(p);
    let mut out = p.clone();
    let mut seen = false;
    for q in &mut out.points {
        if q.r == r {
            if seen {
                q.r -= 1.0 / 64.0;
            }
            seen = true;
        }
    }
    out
}

/// A random closed star-shaped loop around a centre well off the axis.
pub fn star_loop(rng: &mut SplitMix64) -> Profile {
    let k = rng.range_u32(4, 8);
    let rc = rng.dyadic(0.75, 1.25, 6);
    let hc = rng.dyadic(-0.25, 0.25, 6);
    let rho_max = 0.6 * rc;
    let step = std::f64::consts::TAU / f64::from(k);
    let points = (0..k)
        .map(|i| {
            // Angles strictly increasing with gaps in (0.4, 1.6)·step < π, radii ≥ 0.25·rho_max: the
            // rounding to 1/256 cannot reorder them.
            let phi = (f64::from(i) + rng.range_f64(0.2, 0.8)) * step;
            let rho = rng.range_f64(0.4, 1.0) * rho_max;
            let q = |x: f64| (x * 256.0).round() / 256.0;
            pt(q(rc + rho * phi.cos()), q(hc + rho * phi.sin()))
        })
        .collect();
    Profile { points, closed: true }
}

/// Names of the fixed shapes, in [`fixed_shape`] order.
pub const FIXED_SHAPES: [&str; 6] = ["cylinder", "cone", "bicone", "ring", "vase", "bench-cutter"];

/// A fixed shape by index (wrapping): the bench's cylinder and cutter, a cone, a bicone (one corner
/// at the largest radius), a rectangular ring and a vase.
pub fn fixed_shape(i: usize) -> Profile {
    match i % FIXED_SHAPES.len() {
        0 => bench_cylinder(),
        1 => open(&[(0.0, -1.0), (1.0, -1.0), (0.0, 1.0)]),
        2 => open(&[(0.0, -1.0), (1.0, 0.0), (0.0, 1.0)]),
        3 => Profile {
            points: [(0.5, -0.5), (1.0, -0.5), (1.0, 0.5), (0.5, 0.5)].map(|(r, h)| pt(r, h)).into(),
            closed: true,
        },
        4 => open(&[(0.0, -1.0), (0.5, -1.0), (0.75, -0.5), (0.375, 0.25), (0.625, 1.0), (0.0, 1.0)]),
        _ => bench_cutter(),
    }
}

/// The bench's cylinder: (0,0)(1,0)(1,2)(0,2).
pub fn bench_cylinder() -> Profile {
    open(&[(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0)])
}

/// The bench's bore: (0,0)(0.5,0)(0.5,2)(0,2), a narrower cylinder on [`bench_cylinder`]'s caps.
pub fn bench_bore() -> Profile {
    open(&[(0.0, 0.0), (0.5, 0.0), (0.5, 2.0), (0.0, 2.0)])
}

/// The bench's cutter: (0,−0.5)(0.6,−0.5)(1.2,1.0)(0,2.5).
pub fn bench_cutter() -> Profile {
    open(&[(0.0, -0.5), (0.6, -0.5), (1.2, 1.0), (0.0, 2.5)])
}

/// A random profile of the given family.
pub fn of_family(rng: &mut SplitMix64, family: Family) -> Profile {
    match family {
        Family::Monotone => {
            let (b, t) = (rng.chance(0.5), rng.chance(0.5));
            monotone(rng, b, t)
        }
        Family::Stepped => stepped(rng),
        Family::StarLoop => star_loop(rng),
        Family::Fixed => fixed_shape(rng.index(FIXED_SHAPES.len())),
        Family::Preset => preset(rng),
    }
}

/// A random named preset with a dyadic width in [1, 2] and height in [1, 2.5], moved down by half its
/// height; a fixed shape if the preset rejects the size (it reports why, and the corpus must build).
pub fn preset(rng: &mut SplitMix64) -> Profile {
    let all = crate::profile::presets();
    let info = all[rng.index(all.len())];
    let (w, h) = (rng.dyadic(1.0, 2.0, 4), rng.dyadic(1.0, 2.5, 4));
    let params = crate::profile::PresetParams::new().width(w).height(h);
    match crate::profile::preset(info.name, &params) {
        Ok(p) => shifted(&p, -h / 2.0),
        Err(_) => fixed_shape(rng.index(FIXED_SHAPES.len())),
    }
}

/// A random family: monotone 35 %, stepped 25 %, star loop 15 %, fixed 10 %, preset 15 %.
pub fn random_family(rng: &mut SplitMix64) -> Family {
    let u = rng.unit();
    if u < 0.35 {
        Family::Monotone
    } else if u < 0.60 {
        Family::Stepped
    } else if u < 0.75 {
        Family::StarLoop
    } else if u < 0.85 {
        Family::Fixed
    } else {
        Family::Preset
    }
}

/// The profile with every coordinate multiplied by `s` (exact for powers of two).
pub fn scaled(p: &Profile, s: f64) -> Profile {
    Profile { points: p.points.iter().map(|q| ProfilePoint { r: q.r * s, h: q.h * s, ..*q }).collect(), ..p.clone() }
}

/// The profile moved by `dh` along the axis.
pub fn shifted(p: &Profile, dh: f64) -> Profile {
    Profile { points: p.points.iter().map(|q| ProfilePoint { h: q.h + dh, ..*q }).collect(), ..p.clone() }
}

/// Lowest and highest h.
pub fn h_range(p: &Profile) -> (f64, f64) {
    p.points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| (lo.min(q.h), hi.max(q.h)))
}

/// The largest radius and the h-range of the points that reach it (a single h when one corner
/// reaches it, a wall when two consecutive points do).
pub fn max_radius(p: &Profile) -> (f64, f64, f64) {
    let r = p.points.iter().fold(0.0f64, |m, q| m.max(q.r));
    let (lo, hi) = p
        .points
        .iter()
        .filter(|q| q.r == r)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| (lo.min(q.h), hi.max(q.h)));
    (r, lo, hi)
}

/// The flat bottom cap of an open axis-to-axis profile: its height and radius.
pub fn bottom_cap(p: &Profile) -> Option<(f64, f64)> {
    match p.points.as_slice() {
        [a, b, ..] if !p.closed && a.r == 0.0 && a.h == b.h && b.r > 0.0 => Some((a.h, b.r)),
        _ => None,
    }
}

/// The flat top cap of an open axis-to-axis profile: its height and radius.
pub fn top_cap(p: &Profile) -> Option<(f64, f64)> {
    match p.points.as_slice() {
        [.., a, b] if !p.closed && b.r == 0.0 && a.h == b.h && a.r > 0.0 => Some((b.h, a.r)),
        _ => None,
    }
}

/// A wall segment strictly inside an open axis-to-axis profile that is monotone in h: a height
/// range `[lo, hi]` and a radius `rho` such that the cylinder of radius `rho` over `[lo, hi]`,
/// revolved with any segment count, lies strictly inside the profile's body revolved with any
/// segment count ≥ 3 (the inscribed polygon keeps at least half of the radius).
pub fn inner_cylinder(p: &Profile) -> Option<(f64, f64, f64)> {
    if p.closed {
        return None;
    }
    let pts = &p.points;
    let (i, best) = pts.iter().enumerate().max_by(|a, b| a.1.r.total_cmp(&b.1.r).then(b.0.cmp(&a.0)))?;
    let r = best.r;
    if r <= 0.0 {
        return None;
    }
    // The largest radius is held on [lo, hi] (a wall) or at one corner with neighbours below it.
    let j = if pts.get(i + 1).is_some_and(|q| q.r == r) { i + 1 } else { i };
    let (prev, next) = (pts.get(i.checked_sub(1)?)?, pts.get(j + 1)?);
    let (lo, hi) = (pts[i].h, pts[j].h);
    // On [lo − dp, hi + dn] the radius stays ≥ 3/4 r; the inscribed N-gon keeps ≥ 3/8 r > r / 4.
    // A horizontal neighbour (a cap or a ring) gives no room beyond the wall: stay inside it.
    let (dp, dn) = ((lo - prev.h) / 4.0, (next.h - hi) / 4.0);
    let bottom = if dp > 0.0 {
        lo - dp
    } else if hi > lo {
        lo + (hi - lo) / 4.0
    } else {
        lo + dn / 2.0
    };
    let top = if dn > 0.0 {
        hi + dn
    } else if hi > lo {
        hi - (hi - lo) / 4.0
    } else {
        hi - dp / 2.0
    };
    (bottom < top).then_some((bottom, top, r / 4.0))
}

/// A cylinder profile of radius `r` over heights `[lo, hi]`.
pub fn cylinder(r: f64, lo: f64, hi: f64) -> Profile {
    open(&[(0.0, lo), (r, lo), (r, hi), (0.0, hi)])
}

/// True when the profile is valid: finite, r ≥ 0, only the ends of an open profile on the axis, no
/// repeated consecutive points, and the polygon (closed through the axis for an open profile) simple.
/// Exact: orient2d only. The generator's tests hold every generated profile to it.
pub fn is_valid(p: &Profile) -> bool {
    use crate::geom::{orient2d, Sign};
    use glam::DVec2;
    let pts: Vec<DVec2> = p.points.iter().map(|q| DVec2::new(q.r, q.h)).collect();
    let n = pts.len();
    if n < 3 || pts.iter().any(|q| !q.is_finite() || q.x < 0.0) {
        return false;
    }
    let on_axis_ok = |i: usize| pts[i].x > 0.0 || (!p.closed && (i == 0 || i == n - 1));
    if !(0..n).all(on_axis_ok) || (!p.closed && (pts[0].x != 0.0 || pts[n - 1].x != 0.0)) {
        return false;
    }
    let seg = |i: usize| (pts[i], pts[(i + 1) % n]);
    if (0..n).any(|i| seg(i).0 == seg(i).1) {
        return false;
    }
    let meet = |(p, q): (DVec2, DVec2), (a, b): (DVec2, DVec2)| {
        let (o1, o2, o3, o4) = (orient2d(p, q, a), orient2d(p, q, b), orient2d(a, b, p), orient2d(a, b, q));
        let on = |x: DVec2, a: DVec2, b: DVec2| {
            x.x >= a.x.min(b.x) && x.x <= a.x.max(b.x) && x.y >= a.y.min(b.y) && x.y <= a.y.max(b.y)
        };
        (o1 != o2 && o3 != o4 && [o1, o2, o3, o4].iter().all(|&o| o != Sign::Zero))
            || (o1 == Sign::Zero && on(a, p, q))
            || (o2 == Sign::Zero && on(b, p, q))
            || (o3 == Sign::Zero && on(p, a, b))
            || (o4 == Sign::Zero && on(q, a, b))
    };
    // Segments of the polygon: the profile's, plus the closing one (on the axis for open profiles).
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let (si, sj) = (seg(i), seg(j));
            if adjacent {
                // Neighbours share one endpoint; they must not fold back onto each other.
                let (a, b, c) = if j == i + 1 { (si.0, si.1, sj.1) } else { (sj.0, si.0, si.1) };
                if orient2d(a, b, c) == Sign::Zero && (c - b).dot(a - b) > 0.0 {
                    return false;
                }
            } else if meet(si, sj) {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_profiles_are_valid() {
        let mut rng = SplitMix64::new(42);
        for i in 0..2000 {
            for fam in [Family::Monotone, Family::Stepped, Family::StarLoop, Family::Fixed] {
                let p = of_family(&mut rng, fam);
                assert!(is_valid(&p), "{fam:?} #{i}: {p:?}");
            }
        }
    }

    #[test]
    fn validity_check_rejects_bad_profiles() {
        // A bow-tie loop, a point off the ends on the axis, a negative radius, a fold-back.
        let bow = Profile {
            points: [(1.0, 0.0), (2.0, 1.0), (2.0, 0.0), (1.0, 1.0)].map(|(r, h)| pt(r, h)).into(),
            closed: true,
        };
        assert!(!is_valid(&bow));
        assert!(!is_valid(&open(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 2.0), (0.0, 3.0)])));
        assert!(!is_valid(&open(&[(0.0, 0.0), (-1.0, 1.0), (0.0, 2.0)])));
        assert!(!is_valid(&open(&[(0.0, 0.0), (1.0, 0.0), (0.5, 0.0), (0.0, 1.0)])));
        assert!(is_valid(&bench_cylinder()));
        assert!(is_valid(&bench_cutter()));
    }

    #[test]
    fn inner_cylinder_is_inside_the_profile() {
        let mut rng = SplitMix64::new(3);
        for _ in 0..500 {
            let q = stepped(&mut rng);
            let (lo, hi, rho) = inner_cylinder(&q).expect("stepped profiles have an interior");
            let (r, wlo, whi) = max_radius(&q);
            assert!(rho < r / 2.0 && lo < hi, "{q:?}");
            // Inside one maximal wall, or a wall and its neighbourhood.
            assert!(lo > h_range(&q).0 && hi < h_range(&q).1 && (lo >= wlo || hi <= whi), "{q:?}");
            let (b, t) = (rng.chance(0.5), rng.chance(0.5));
            let p = monotone(&mut rng, b, t);
            let (lo, hi, rho) = inner_cylinder(&p).expect("monotone profiles have an interior");
            assert!(lo > h_range(&p).0 && hi < h_range(&p).1);
            // Sample the profile's radius at the cylinder's ends and middle: it must exceed 2·rho.
            for h in [lo, (lo + hi) / 2.0, hi] {
                let r = radius_at(&p, h);
                assert!(r > 2.0 * rho, "{p:?} h {h} r {r} rho {rho}");
            }
        }
    }

    fn radius_at(p: &Profile, h: f64) -> f64 {
        p.points
            .windows(2)
            .filter(|w| w[0].h <= h && h <= w[1].h && w[0].h < w[1].h)
            .map(|w| w[0].r + (w[1].r - w[0].r) * (h - w[0].h) / (w[1].h - w[0].h))
            .fold(0.0, f64::max)
    }

    #[test]
    fn caps_and_max_radius_are_read_off() {
        let c = bench_cylinder();
        assert_eq!(bottom_cap(&c), Some((0.0, 1.0)));
        assert_eq!(top_cap(&c), Some((2.0, 1.0)));
        assert_eq!(max_radius(&c), (1.0, 0.0, 2.0));
        assert_eq!(max_radius(&fixed_shape(2)), (1.0, 0.0, 0.0));
        assert_eq!(top_cap(&fixed_shape(2)), None);
    }
}
