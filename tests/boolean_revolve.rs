//! The kernel on real `lathe::revolve` output: the benchmark pair analytically, and every preset body
//! against a shifted and a half-step rotated copy of itself (coaxial, equal segment counts: coplanar side
//! faces, shared cap planes, vertices on each other's edges).

mod boolean_support;

use std::f64::consts::PI;

use boolean_support::analytic;
use glam::{DMat4, DVec3};
use lathe::profile::{preset, presets, PresetParams, Profile, ProfilePoint};
use lathe::{boolean, revolve, Mesh, Op, RevolveOptions, SourceTag};

fn body(points: &[(f64, f64)], segments: u32, tag: u32) -> Mesh {
    let profile = Profile::open(points.iter().map(|&(r, h)| ProfilePoint::sharp(r, h)).collect());
    let options = RevolveOptions { segments, tag: SourceTag(tag), ..RevolveOptions::default() };
    revolve(&profile, &options).expect("revolve")
}

fn solid_volume(m: &Mesh, what: &str) -> f64 {
    let v = m.validity();
    assert!(v.closed() && v.manifold() && v.oriented() && v.degenerate_triangles == 0, "{what}: {v:?}");
    assert!(v.volume >= 0.0 && m.normals.is_none(), "{what}");
    let crossings = lathe::mesh::self_intersections(m, Some(1));
    assert!(crossings.is_empty(), "{what}: self-intersecting triangles {crossings:?}");
    v.volume
}

#[test]
fn revolved_cylinder_minus_cone_body_matches_the_frustum_formula() {
    let pa = [(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0)];
    let pb = [(0.0, -0.5), (0.6, -0.5), (1.2, 1.0), (0.0, 2.5)];
    for n in [7u32, 64, 256] {
        let (a, b) = (body(&pa, n, 1), body(&pb, n, 2));
        let n = n as usize;
        let inter = analytic(&[(0.0, 0.0), (0.8, 0.0), (1.0, 0.5), (1.0, 1.25), (0.4, 2.0), (0.0, 2.0)], n);
        let (va, vb) = (analytic(&pa, n), analytic(&pb, n));
        let expect = [(Op::Union, va + vb - inter), (Op::Intersection, inter), (Op::Difference, va - inter)];
        for (op, want) in expect {
            let m = boolean(&a, &b, op).unwrap_or_else(|e| panic!("n {n} {op:?}: {e}"));
            let got = solid_volume(&m, &format!("n {n} {op:?}"));
            assert!(((got - want) / want).abs() <= 1e-12, "n {n} {op:?}: {got} vs {want}");
        }
    }
}

#[test]
fn every_preset_against_shifted_and_rotated_copies() {
    for info in presets() {
        let profile = preset(info.name, &PresetParams::new()).unwrap_or_else(|e| panic!("{}: {e}", info.name));
        let segments = 24;
        let options = RevolveOptions { segments, tag: SourceTag(1), ..RevolveOptions::default() };
        let a = revolve(&profile, &options).unwrap_or_else(|e| panic!("{}: {e}", info.name));
        let bbox = a.bbox();
        let lift = DMat4::from_translation(DVec3::new(0.0, bbox.size().y * 0.25, 0.0));
        let turn = DMat4::from_rotation_y(PI / segments as f64);
        for (how, m) in [("shifted", lift), ("rotated", turn), ("identical", DMat4::IDENTITY)] {
            let b = a.transformed(&m).retagged(SourceTag(2), Default::default());
            let what = format!("{} {how}", info.name);
            let vol = |op| {
                let r = boolean(&a, &b, op).unwrap_or_else(|e| panic!("{what} {op:?}: {e}"));
                solid_volume(&r, &format!("{what} {op:?}"))
            };
            let (u, i, d) = (vol(Op::Union), vol(Op::Intersection), vol(Op::Difference));
            let (va, vb) = (a.volume(), b.volume());
            let tol = 1e-12 * (va + vb);
            assert!((u + i - va - vb).abs() <= tol, "{what}: {u} + {i} vs {va} + {vb}");
            assert!((d - (va - i)).abs() <= tol, "{what}: {d} vs {va} - {i}");
        }
    }
}
