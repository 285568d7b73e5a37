//! Seeded random valid profiles of every kind, in both directions, with random smooth flags,
//! segment counts and sweeps: each revolves into a solid whose volume is the discrete formula.

use lathe::mesh::NeumaierSum;
use lathe::profile::{ProfileError, ProfilePoint, Section};
use lathe::{revolve, Profile, RevolveOptions};

/// SplitMix64: a tiny seeded generator, so the cases are the same on every run.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

fn expected_volume(section: &Section, segments: u32, sweep_degrees: f64) -> f64 {
    let n = segments as f64;
    let k = 0.5 * n * (sweep_degrees.to_radians() / n).sin() / 3.0;
    let s: NeumaierSum = (0..section.len())
        .map(|i| {
            let (a, b) = section.edge(i);
            (b.y - a.y) * (a.x * a.x + a.x * b.x + b.x * b.x)
        })
        .collect();
    k * s.total()
}

/// An open profile r(h) over increasing h (a graph, so simple), ends on or off the axis.
fn random_open(rng: &mut SplitMix64, smooth: bool) -> Profile {
    let n = 2 + rng.below(12) as usize;
    let mut h = rng.range(-5.0, 5.0);
    let mut points = Vec::with_capacity(n);
    for i in 0..n {
        let end = i == 0 || i + 1 == n;
        let r = if end && rng.below(2) == 0 { 0.0 } else { rng.range(0.2, 3.0) };
        points.push(ProfilePoint { r, h, smooth: smooth && rng.below(3) != 0 });
        h += rng.range(0.05, 1.5);
    }
    if n == 2 && points.iter().all(|p| p.r == 0.0) {
        points[1].r = 1.0;
    }
    Profile::open(points)
}

/// A loop star-shaped around a centre off the axis (so simple).
fn random_loop(rng: &mut SplitMix64, smooth: bool) -> Profile {
    let n = 3 + rng.below(14) as usize;
    let (cr, ch) = (rng.range(2.0, 6.0), rng.range(-3.0, 3.0));
    // Jittered even angles: every gap is below π, so the loop is star-shaped from the centre.
    let step = std::f64::consts::TAU / n as f64;
    let angles: Vec<f64> = (0..n).map(|i| (i as f64 + rng.range(0.1, 0.9)) * step).collect();
    let points = angles
        .iter()
        .map(|&a| {
            let rho = rng.range(0.3, 1.8);
            ProfilePoint { r: cr + rho * a.cos(), h: ch + rho * a.sin(), smooth: smooth && rng.below(3) != 0 }
        })
        .collect();
    Profile::closed(points)
}

#[test]
fn random_profiles_revolve_into_solids_with_the_exact_volume() {
    let mut rng = SplitMix64(0x1a7e_2026);
    let (mut checked, mut rejected_smooth) = (0, 0);
    for case in 0..400 {
        let smooth = rng.below(2) == 0;
        let mut profile = if rng.below(2) == 0 { random_open(&mut rng, smooth) } else { random_loop(&mut rng, smooth) };
        if rng.below(2) == 0 {
            profile = profile.reversed();
        }
        let segments = [3, 4, 5, 7, 16, 64, 200][rng.below(7) as usize];
        let sweep = match rng.below(3) {
            0 => None,
            1 => Some((0.0, 360.0)),
            _ => {
                let start = rng.range(-360.0, 360.0);
                Some((start, start + rng.range(1.0, 359.0)))
            }
        };
        let options = RevolveOptions { segments, sweep, ..RevolveOptions::default() };
        let what = format!("case {case}: {profile:?} N={segments} {sweep:?}");
        let mesh = match revolve(&profile, &options) {
            Ok(m) => m,
            // A spline through random points may loop across itself or the axis; polylines may not.
            Err(ProfileError::SelfIntersection { .. } | ProfileError::SplineCrossesAxis { .. }) if smooth => {
                rejected_smooth += 1;
                continue;
            }
            Err(e) => panic!("{what}: {e}"),
        };
        let v = mesh.validity();
        assert!(v.is_solid(), "{what}: {v:?}");
        assert_eq!(v.components, 1, "{what}");
        let full = sweep.is_none_or(|(a, b)| b - a == 360.0);
        let genus = if profile.closed && full { 1 } else { 0 };
        assert_eq!(v.genus, Some(genus), "{what}");
        let section = profile.section(profile.default_tolerance()).unwrap_or_else(|e| panic!("{what}: {e}"));
        let expected = expected_volume(&section, segments, sweep.map_or(360.0, |(a, b)| b - a));
        let rel = ((mesh.volume() - expected) / expected).abs();
        assert!(rel <= 1e-12, "{what}: volume {} vs {expected} (rel {rel:e})", mesh.volume());
        checked += 1;
    }
    eprintln!("{checked} cases checked, {rejected_smooth} smooth cases rejected as self-crossing");
    assert!(rejected_smooth < 100, "{rejected_smooth} smooth cases rejected");
    assert!(checked > 300, "only {checked} cases checked");
}
