//! Every preset, at several segment counts and sweeps, revolves into one closed, oriented,
//! edge-manifold solid of the right genus with no degenerate triangles.

use lathe::profile::{preset, presets, PresetParams};
use lathe::{revolve, RevolveOptions};

const SEGMENTS: [u32; 5] = [3, 4, 7, 64, 1000];
const SWEEPS: [Option<(f64, f64)>; 4] = [None, Some((0.0, 90.0)), Some((30.0, 300.0)), Some((0.0, 360.0))];

fn is_ring(name: &str) -> bool {
    matches!(name, "torus" | "tube")
}

#[test]
fn every_preset_is_a_solid_of_the_right_genus() {
    for info in presets() {
        let profile = preset(info.name, &PresetParams::new()).unwrap_or_else(|e| panic!("{}: {e}", info.name));
        for &segments in &SEGMENTS {
            for &sweep in &SWEEPS {
                let options = RevolveOptions { segments, sweep, ..RevolveOptions::default() };
                let what = format!("{} N={segments} sweep {sweep:?}", info.name);
                let mesh = revolve(&profile, &options).unwrap_or_else(|e| panic!("{what}: {e}"));
                assert_eq!(mesh.check_structure(), Ok(()), "{what}");
                let v = mesh.validity();
                assert!(v.is_solid(), "{what}: {v:?}");
                assert_eq!(v.components, 1, "{what}");
                assert_eq!(v.degenerate_triangles, 0, "{what}");
                assert_eq!(v.unused_vertices, 0, "{what}");
                let full_turn = sweep.is_none_or(|(a, b)| b - a == 360.0);
                let genus = if is_ring(info.name) && full_turn { 1 } else { 0 };
                assert_eq!(v.genus, Some(genus), "{what}");
                assert!(mesh.tags.iter().all(|&t| t == options.tag), "{what}");
            }
        }
    }
}

#[test]
fn full_turn_shares_the_seam_ring() {
    // Sharp cylinder: 2 axis vertices and 2 rings of N, nothing duplicated at the seam.
    let profile = preset("cylinder", &PresetParams::new()).unwrap_or_else(|e| panic!("{e}"));
    let mesh = revolve(&profile, &RevolveOptions::with_segments(64)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(mesh.vertex_count(), 2 + 2 * 64);
    let swept = RevolveOptions { sweep: Some((0.0, 120.0)), ..RevolveOptions::with_segments(64) };
    let mesh = revolve(&profile, &swept).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(mesh.vertex_count(), 2 + 2 * 65);
}

#[test]
fn tags_are_the_requested_tag() {
    let profile = preset("pawn", &PresetParams::new()).unwrap_or_else(|e| panic!("{e}"));
    let options = RevolveOptions { tag: lathe::SourceTag(7), sweep: Some((0.0, 200.0)), ..RevolveOptions::default() };
    let mesh = revolve(&profile, &options).unwrap_or_else(|e| panic!("{e}"));
    assert!(!mesh.tags.is_empty());
    assert!(mesh.tags.iter().all(|&t| t == lathe::SourceTag(7)));
}

#[test]
fn reversed_profiles_give_the_same_solid() {
    for info in presets() {
        let profile = preset(info.name, &PresetParams::new()).unwrap_or_else(|e| panic!("{e}"));
        let options = RevolveOptions { segments: 16, sweep: Some((10.0, 100.0)), ..RevolveOptions::default() };
        let a = revolve(&profile, &options).unwrap_or_else(|e| panic!("{e}"));
        let b = revolve(&profile.reversed(), &options).unwrap_or_else(|e| panic!("{}: {e}", info.name));
        assert!(b.validity().is_solid(), "{}", info.name);
        let (va, vb) = (a.volume(), b.volume());
        assert!(((va - vb) / va).abs() < 1e-12, "{}: {va} vs {vb}", info.name);
        assert_eq!(a.triangle_count(), b.triangle_count(), "{}", info.name);
    }
}

#[test]
fn presets_at_the_ends_of_their_ranges_are_solids() {
    let sizes = [(None, None), (Some(4.0), Some(0.5)), (Some(0.2), Some(5.0)), (Some(1e-3), Some(1e-3))];
    for info in presets() {
        let mut cases = vec![PresetParams::new()];
        for p in info.params {
            for v in [p.min, p.default, p.max] {
                cases.push(PresetParams::new().param(p.name, v));
            }
        }
        for base in cases {
            for &(w, h) in &sizes {
                let mut params = base.clone();
                params.width = w;
                params.height = h;
                let what = format!("{} {params:?}", info.name);
                let profile = match preset(info.name, &params) {
                    Ok(p) => p,
                    // The only size rule beyond the ranges: a capsule is at least as tall as wide.
                    Err(lathe::ProfileError::ParamOutOfRange { .. }) if info.name == "capsule" => continue,
                    Err(e) => panic!("{what}: {e}"),
                };
                let options = RevolveOptions { segments: 12, sweep: Some((0.0, 270.0)), ..RevolveOptions::default() };
                let mesh = revolve(&profile, &options).unwrap_or_else(|e| panic!("{what}: {e}"));
                let v = mesh.validity();
                assert!(v.is_solid() && v.volume > 0.0, "{what}: {v:?}");
            }
        }
    }
}
