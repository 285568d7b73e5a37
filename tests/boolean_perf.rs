//! Scale tests of the kernel: large coaxial revolved pairs and offset spheres must come out exact and
//! solid. Timings are printed; `LATHE_BENCH=1 cargo test --release --test boolean_perf -- --nocapture`
//! runs the benchmark sizes (coaxial 256 / 1024 / 2048 segments, spheres of 33k and 131k triangles).

use std::f64::consts::PI;
use std::time::Instant;

use glam::{DMat4, DVec3};
use lathe::{boolean, Mesh, Op, SourceTag};

fn revolved(profile: &[(f64, f64)], n: usize, tag: u32) -> Mesh {
    let mut positions = Vec::new();
    let mut first = Vec::new();
    for &(r, h) in profile {
        first.push((positions.len() as u32, r == 0.0));
        if r == 0.0 {
            positions.push(DVec3::new(0.0, h, 0.0));
        } else {
            for k in 0..n {
                let t = 2.0 * PI * k as f64 / n as f64;
                positions.push(DVec3::new(r * t.cos(), h, -r * t.sin()));
            }
        }
    }
    let at = |i: usize, k: usize| -> u32 {
        let (f, axis) = first[i];
        if axis {
            f
        } else {
            f + (k % n) as u32
        }
    };
    let mut triangles = Vec::new();
    for i in 0..profile.len() - 1 {
        for k in 0..n {
            let (p0, p1, q0, q1) = (at(i, k), at(i, k + 1), at(i + 1, k), at(i + 1, k + 1));
            if p0 != p1 {
                triangles.push([p0, p1, q1]);
            }
            if q0 != q1 {
                triangles.push([p0, q1, q0]);
            }
        }
    }
    Mesh::from_triangles(positions, triangles, SourceTag(tag))
}

fn analytic(profile: &[(f64, f64)], n: usize) -> f64 {
    let k = n as f64 / 2.0 * (2.0 * PI / n as f64).sin();
    profile
        .windows(2)
        .map(|w| {
            let ((r1, h1), (r2, h2)) = (w[0], w[1]);
            k * (h2 - h1) / 3.0 * (r1 * r1 + r1 * r2 + r2 * r2)
        })
        .sum()
}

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
    let sizes: &[usize] = if bench() {
        &[256, 1024, 2048]
    } else {
        &[64, 256]
    };
    let pa = [(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0)];
    let pb = [(0.0, -0.5), (0.6, -0.5), (1.2, 1.0), (0.0, 2.5)];
    let mut times = Vec::new();
    for &n in sizes {
        let a = revolved(&pa, n, 1);
        let b = revolved(&pb, n, 2);
        let (ms, d) = timed(if bench() { 3 } else { 1 }, || {
            boolean(&a, &b, Op::Difference).expect("difference")
        });
        let inter = analytic(
            &[
                (0.0, 0.0),
                (0.8, 0.0),
                (1.0, 0.5),
                (1.0, 1.25),
                (0.4, 2.0),
                (0.0, 2.0),
            ],
            n,
        );
        let expected = analytic(&pa, n) - inter;
        let v = d.validity();
        assert!(v.is_solid(), "{v:?}");
        assert!(
            ((v.volume - expected) / expected).abs() <= 1e-12,
            "n {n}: {} vs {expected}",
            v.volume
        );
        eprintln!(
            "coaxial difference, {n} segments: {ms:.1} ms, {} triangles out",
            d.triangle_count()
        );
        times.push((n as f64, ms));
    }
    if let [(n0, t0), .., (n1, t1)] = times[..] {
        eprintln!("growth exponent {:.2}", (t1 / t0).ln() / (n1 / n0).ln());
    }
}

#[test]
fn offset_spheres_difference_is_solid() {
    let sizes: &[usize] = if bench() { &[182, 362] } else { &[48] };
    for &n in sizes {
        let rings = n / 2;
        let mut profile: Vec<(f64, f64)> = (0..=rings)
            .map(|i| {
                (
                    (PI * i as f64 / rings as f64).sin(),
                    -(PI * i as f64 / rings as f64).cos(),
                )
            })
            .collect();
        profile[0].0 = 0.0;
        profile[rings].0 = 0.0;
        let a = revolved(&profile, n, 1);
        let tilt =
            DMat4::from_translation(DVec3::new(0.5, 0.25, 0.125)) * DMat4::from_rotation_x(0.3);
        let b = revolved(&profile, n, 2).transformed(&tilt);
        let (ms, d) = timed(if bench() { 3 } else { 1 }, || {
            boolean(&a, &b, Op::Difference).expect("difference")
        });
        let i = boolean(&a, &b, Op::Intersection).expect("intersection");
        assert!(d.validity().is_solid());
        let (va, vd, vi) = (a.volume(), d.volume(), i.volume());
        assert!(((vd + vi - va) / va).abs() <= 1e-12, "{vd} + {vi} vs {va}");
        eprintln!(
            "offset spheres {} + {} triangles, difference: {ms:.1} ms",
            a.triangle_count(),
            b.triangle_count()
        );
    }
}
