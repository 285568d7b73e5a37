//! Revolved volumes equal the exact discrete formula: a section edge (r1, h1) → (r2, h2) revolved
//! with N segments over a sweep α is a frustum of a regular N-gon,
//! V = (N/2)·sin(α/N)·(h2 − h1)/3·(r1² + r1·r2 + r2²), summed over the closed section polygon.

use lathe::mesh::NeumaierSum;
use lathe::profile::{preset, presets, PresetParams, Profile, Section};
use lathe::{revolve, RevolveOptions};

const SEGMENTS: [u32; 5] = [3, 4, 7, 64, 1000];
const SWEEPS: [Option<(f64, f64)>; 4] = [None, Some((0.0, 90.0)), Some((30.0, 300.0)), Some((0.0, 360.0))];

/// The discrete formula over the section polygon (axis edges contribute 0 since r1 = r2 = 0).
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

fn check(name: &str, profile: &Profile, segments: u32, sweep: Option<(f64, f64)>) -> f64 {
    let options = RevolveOptions { segments, sweep, ..RevolveOptions::default() };
    let mesh = revolve(profile, &options).unwrap_or_else(|e| panic!("{name} N={segments} {sweep:?}: {e}"));
    let section = profile.section(profile.default_tolerance()).unwrap_or_else(|e| panic!("{name}: {e}"));
    let degrees = sweep.map_or(360.0, |(a, b)| b - a);
    let expected = expected_volume(&section, segments, degrees);
    let got = mesh.volume();
    let rel = ((got - expected) / expected).abs();
    assert!(expected > 0.0, "{name}: expected volume {expected}");
    assert!(rel <= 1e-12, "{name} N={segments} sweep {sweep:?}: volume {got} vs {expected} (rel {rel:e})");
    got
}

#[test]
fn every_preset_volume_matches_the_discrete_formula() {
    for info in presets() {
        let profile = preset(info.name, &PresetParams::new()).unwrap_or_else(|e| panic!("{}: {e}", info.name));
        for &n in &SEGMENTS {
            for &sweep in &SWEEPS {
                check(info.name, &profile, n, sweep);
            }
        }
    }
}

#[test]
fn full_sweep_of_360_degrees_equals_the_full_turn() {
    for info in presets() {
        let profile = preset(info.name, &PresetParams::new().width(2.5).height(3.0)).unwrap_or_else(|e| panic!("{e}"));
        let full = check(info.name, &profile, 64, None);
        let swept = check(info.name, &profile, 64, Some((0.0, 360.0)));
        let shifted = check(info.name, &profile, 64, Some((-45.0, 315.0)));
        assert!(((full - swept) / full).abs() < 1e-13, "{}: {full} vs {swept}", info.name);
        assert!(((full - shifted) / full).abs() < 1e-13, "{}: {full} vs {shifted}", info.name);
    }
}

#[test]
fn partial_sweeps_add_up_to_the_whole() {
    // Two halves of 32 segments each are exactly the 64-segment full turn.
    let profile = preset("vase", &PresetParams::new()).unwrap_or_else(|e| panic!("{e}"));
    let full = check("vase", &profile, 64, None);
    let a = check("vase", &profile, 32, Some((0.0, 180.0)));
    let b = check("vase", &profile, 32, Some((180.0, 360.0)));
    assert!(((a + b - full) / full).abs() < 1e-12, "{a} + {b} vs {full}");
}

#[test]
fn dense_cylinder_converges_to_pi_r2_h() {
    let profile = preset("cylinder", &PresetParams::new().width(2.0).height(3.0)).unwrap_or_else(|e| panic!("{e}"));
    let v = check("cylinder", &profile, 1000, None);
    let exact = std::f64::consts::PI * 3.0;
    assert!(((v - exact) / exact).abs() < 1e-5, "{v} vs {exact}");
}

#[test]
fn sphere_volume_is_close_to_four_thirds_pi_r3() {
    let profile = preset("sphere", &PresetParams::new().width(2.0)).unwrap_or_else(|e| panic!("{e}"));
    let exact = 4.0 / 3.0 * std::f64::consts::PI;
    let mut errors = Vec::new();
    for tolerance in [1e-2, 1e-4, 1e-6] {
        let options = RevolveOptions { segments: 4000, tolerance: Some(tolerance), ..RevolveOptions::default() };
        let v = revolve(&profile, &options).unwrap_or_else(|e| panic!("{e}")).volume();
        eprintln!("tolerance {tolerance:e}: volume {v}, relative error {:e}", (v - exact) / exact);
        errors.push(((v - exact) / exact).abs());
    }
    // Inscribed samples lose volume like the sagitta; what remains is the spline's own distance to
    // the circle through its 25 points (error ~ step⁴).
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 3e-5, "{errors:?}");
}
