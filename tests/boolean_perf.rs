//! Scale tests of the kernel: large coaxial revolved pairs and offset spheres must come out exact and
//! solid. Timings are printed; `LATHE_BENCH=1 cargo test --release --test boolean_perf -- --nocapture`
//! runs the benchmark sizes (coaxial 256 / 1024 / 2048 segments, spheres of 33k and 131k triangles).

mod boolean_support;

use std::f64::consts::PI;
use std::time::Instant;

use boolean_support::{analytic, revolved};
use glam::{DMat4, DVec3};
use lathe::{boolean, Mesh, Op};

fn bench() -> bool {
    std::env::var_os("LATHE_BENCH").is_some()
}

/// The best of `reps` runs, in milliseconds, and the result.
fn timed(reps: usize, f: impl Fn() -> Mesh) -> (f64, Mesh) {
    let mut best = f64::INFINITY;
    let mut out = Mesh::new();
    for _ in 0..reps {
        let t = Instant::now();
        out = f();
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
    }
    (best, out)
}

#[test]
fn coaxial_cylinder_minus_cone_body_scales_and_stays_exact() {
    let sizes: &[usize] = if bench() { &[256, 1024, 2048] } else { &[64, 256] };
    let pa = [(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0)];
    let pb = [(0.0, -0.5), (0.6, -0.5), (1.2, 1.0), (0.0, 2.5)];
    let mut times = Vec::new();
    for &n in sizes {
        let a = revolved(&pa, n, 0.0, 1);
        let b = revolved(&pb, n, 0.0, 2);
        let (ms, d) = timed(if bench() { 3 } else { 1 }, || boolean(&a, &b, Op::Difference).expect("difference"));
        let inter = analytic(&[(0.0, 0.0), (0.8, 0.0), (1.0, 0.5), (1.0, 1.25), (0.4, 2.0), (0.0, 2.0)], n);
        let expected = analytic(&pa, n) - inter;
        let v = d.validity();
        assert!(v.is_solid(), "{v:?}");
        assert!(((v.volume - expected) / expected).abs() <= 1e-12, "n {n}: {} vs {expected}", v.volume);
        eprintln!("coaxial difference, {n} segments: {ms:.1} ms, {} triangles out", d.triangle_count());
        times.push((n as f64, ms));
    }
    if let [(n0, t0), .., (n1, t1)] = times[..] {
        eprintln!("growth exponent {:.2}", (t1 / t0).ln() / (n1 / n0).ln());
    }
}

#[test]
fn coaxial_pair_on_a_tilted_axis_stays_exact_and_solid() {
    // The coaxial case after one rigid motion of both bodies (their common axis no longer +Y, not
    // through the origin): the kernel culls about the axis it finds in the data, and the result must
    // be what the same bodies give in place, up to the rounding of the moved vertices.
    let n = if bench() { 2048 } else { 512 };
    let pa = [(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0)];
    let pb = [(0.0, -0.5), (0.6, -0.5), (1.2, 1.0), (0.0, 2.5)];
    let motion = DMat4::from_translation(DVec3::new(3.0, -1.5, 0.25))
        * DMat4::from_axis_angle(DVec3::new(1.0, 2.0, -2.0) / 3.0, 0.9);
    let (a, b) = (revolved(&pa, n, 0.0, 1), revolved(&pb, n, 0.0, 2));
    let (ma, mb) = (a.transformed(&motion), b.transformed(&motion));
    let (ms, d) = timed(if bench() { 3 } else { 1 }, || boolean(&ma, &mb, Op::Difference).expect("difference"));
    let i = boolean(&ma, &mb, Op::Intersection).expect("intersection");
    let u = boolean(&ma, &mb, Op::Union).expect("union");
    let in_place = boolean(&a, &b, Op::Difference).expect("difference in place");
    for m in [&d, &i, &u] {
        let v = m.validity();
        assert!(v.is_solid(), "{v:?}");
    }
    assert_eq!(d.triangle_count(), in_place.triangle_count());
    let (va, vb) = (ma.volume(), mb.volume());
    assert!(((u.volume() + i.volume() - va - vb) / va).abs() <= 1e-12, "union + intersection");
    assert!(((d.volume() + i.volume() - va) / va).abs() <= 1e-12, "difference + intersection");
    assert!(
        ((d.volume() - in_place.volume()) / in_place.volume()).abs() <= 1e-9,
        "{} vs {}",
        d.volume(),
        in_place.volume()
    );
    eprintln!("coaxial difference on a tilted axis, {n} segments: {ms:.1} ms");
}

#[test]
fn offset_spheres_difference_is_solid() {
    let sizes: &[usize] = if bench() { &[182, 362] } else { &[48] };
    for &n in sizes {
        let rings = n / 2;
        let mut profile: Vec<(f64, f64)> = (0..=rings)
            .map(|i| ((PI * i as f64 / rings as f64).sin(), -(PI * i as f64 / rings as f64).cos()))
            .collect();
        profile[0].0 = 0.0;
        profile[rings].0 = 0.0;
        let a = revolved(&profile, n, 0.0, 1);
        let tilt = DMat4::from_translation(DVec3::new(0.5, 0.25, 0.125)) * DMat4::from_rotation_x(0.3);
        let b = revolved(&profile, n, 0.0, 2).transformed(&tilt);
        let (ms, d) = timed(if bench() { 3 } else { 1 }, || boolean(&a, &b, Op::Difference).expect("difference"));
        let i = boolean(&a, &b, Op::Intersection).expect("intersection");
        assert!(d.validity().is_solid());
        let (va, vd, vi) = (a.volume(), d.volume(), i.volume());
        assert!(((vd + vi - va) / va).abs() <= 1e-12, "{vd} + {vi} vs {va}");
        eprintln!("offset spheres {} + {} triangles, difference: {ms:.1} ms", a.triangle_count(), b.triangle_count());
    }
}
