//! Revolve is linear: about a million triangles, timed. In release (`cargo test --release --test
//! revolve_perf -- --nocapture`) it must take well under a second; the dev profile (opt-level 1)
//! gets a bound that only catches a loss of linearity.

use std::time::Duration;

use lathe::profile::ProfilePoint;
use lathe::revolve::time_revolve;
use lathe::{Profile, RevolveOptions};

/// A wavy open profile of `n` sharp points between the poles.
fn wavy(n: usize) -> Profile {
    let mut points = vec![ProfilePoint::sharp(0.0, 0.0)];
    for i in 1..n - 1 {
        let t = i as f64 / (n - 1) as f64;
        points.push(ProfilePoint::sharp(1.0 + 0.3 * (t * 40.0).sin(), t * 10.0));
    }
    points.push(ProfilePoint::sharp(0.0, 10.0));
    Profile::open(points)
}

#[test]
fn a_million_triangles_revolve_fast() {
    let profile = wavy(502);
    // 500 off-axis points: 499 quad strips and 2 fans per step.
    let options = RevolveOptions {
        segments: 1000,
        ..RevolveOptions::default()
    };
    let mut best = Duration::MAX;
    let mut triangles = 0;
    for _ in 0..3 {
        let (mesh, t) = time_revolve(&profile, &options).unwrap_or_else(|e| panic!("{e}"));
        triangles = mesh.triangle_count();
        best = best.min(t);
    }
    assert_eq!(triangles, 1000 * (2 * 499 + 2));
    let rate = triangles as f64 / best.as_secs_f64();
    eprintln!(
        "revolve: {triangles} triangles in {best:?} ({:.1} M triangles/s)",
        rate / 1e6
    );
    let bound = if cfg!(debug_assertions) {
        Duration::from_secs(5)
    } else {
        Duration::from_millis(500)
    };
    assert!(best < bound, "{triangles} triangles took {best:?}");
}
