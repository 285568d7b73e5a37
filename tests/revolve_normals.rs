//! Analytic normals: unit length, outward (positive dot with the face normal) at every corner of
//! every preset, shared at smooth points and split at creases.

use glam::DVec3;
use lathe::profile::{preset, presets, PresetParams};
use lathe::{revolve, Mesh, RevolveOptions};

fn check_normals(what: &str, mesh: &Mesh) {
    let normals = mesh.normals.as_ref().unwrap_or_else(|| panic!("{what}: no normals"));
    assert_eq!(mesh.check_structure(), Ok(()), "{what}");
    for n in &normals.vectors {
        assert!((n.length() - 1.0).abs() < 1e-12, "{what}: normal {n} has length {}", n.length());
    }
    let mut worst = f64::INFINITY;
    for (t, tri) in normals.triangles.iter().enumerate() {
        let [a, b, c] = mesh.corners(t);
        let face = (b - a).cross(c - a).normalize();
        for &i in tri {
            let d = normals.vectors[i as usize].dot(face);
            worst = worst.min(d);
            assert!(d > 0.0, "{what}: triangle {t} corner normal points inward (dot {d})");
        }
    }
    assert!(worst > 0.2, "{what}: worst corner normal is {worst} from its face");
}

#[test]
fn every_preset_has_unit_outward_normals() {
    for info in presets() {
        let profile = preset(info.name, &PresetParams::new()).unwrap_or_else(|e| panic!("{e}"));
        for (segments, sweep) in [(3, None), (64, None), (64, Some((30.0, 300.0))), (7, Some((0.0, 90.0)))] {
            let options = RevolveOptions { segments, sweep, ..RevolveOptions::default() };
            let what = format!("{} N={segments} {sweep:?}", info.name);
            let mesh = revolve(&profile, &options).unwrap_or_else(|e| panic!("{what}: {e}"));
            check_normals(&what, &mesh);
        }
    }
}

#[test]
fn sphere_normals_point_from_the_centre() {
    let profile = preset("sphere", &PresetParams::new().width(2.0)).unwrap_or_else(|e| panic!("{e}"));
    let mesh = revolve(&profile, &RevolveOptions::with_segments(48)).unwrap_or_else(|e| panic!("{e}"));
    let Some(normals) = &mesh.normals else { panic!("no normals") };
    let centre = DVec3::new(0.0, 1.0, 0.0);
    for (tri, corner) in mesh.triangles.iter().zip(&normals.triangles) {
        for (&v, &c) in tri.iter().zip(corner) {
            let p = mesh.positions[v as usize];
            let n = normals.vectors[c as usize];
            let radial = (p - centre).normalize();
            assert!(n.dot(radial) > 0.999, "at {p}: normal {n} vs radial {radial}");
        }
    }
}

#[test]
fn smooth_points_share_normals_and_creases_split_them() {
    // The cylinder's rim is sharp: every rim vertex has one normal on the side and one on the cap.
    let cylinder = preset("cylinder", &PresetParams::new()).unwrap_or_else(|e| panic!("{e}"));
    let mesh = revolve(&cylinder, &RevolveOptions::with_segments(16)).unwrap_or_else(|e| panic!("{e}"));
    let Some(normals) = &mesh.normals else { panic!("no normals") };
    let mut per_vertex = vec![std::collections::BTreeSet::new(); mesh.vertex_count()];
    for (tri, corner) in mesh.triangles.iter().zip(&normals.triangles) {
        for (&v, &c) in tri.iter().zip(corner) {
            per_vertex[v as usize].insert(c);
        }
    }
    let rim = per_vertex.iter().filter(|s| s.len() == 2).count();
    assert_eq!(rim, 32, "every rim vertex has a side and a cap normal");
    // A torus is smooth everywhere: one normal per vertex.
    let torus = preset("torus", &PresetParams::new()).unwrap_or_else(|e| panic!("{e}"));
    let mesh = revolve(&torus, &RevolveOptions::with_segments(16)).unwrap_or_else(|e| panic!("{e}"));
    let Some(normals) = &mesh.normals else { panic!("no normals") };
    let mut per_vertex = vec![std::collections::BTreeSet::new(); mesh.vertex_count()];
    for (tri, corner) in mesh.triangles.iter().zip(&normals.triangles) {
        for (&v, &c) in tri.iter().zip(corner) {
            per_vertex[v as usize].insert(c);
        }
    }
    assert!(per_vertex.iter().all(|s| s.len() == 1));
}

#[test]
fn partial_sweep_caps_have_flat_normals_facing_away() {
    let profile = preset("tube", &PresetParams::new()).unwrap_or_else(|e| panic!("{e}"));
    let options = RevolveOptions { segments: 12, sweep: Some((0.0, 90.0)), ..RevolveOptions::default() };
    let mesh = revolve(&profile, &options).unwrap_or_else(|e| panic!("{e}"));
    let Some(normals) = &mesh.normals else { panic!("no normals") };
    let has = |v: DVec3| normals.vectors.iter().any(|n| (*n - v).length() < 1e-15);
    // The body lies in x ≥ 0, z ≤ 0. The start cap (θ = 0, plane z = 0) faces +z.
    assert!(has(DVec3::Z), "start cap normal");
    // The end cap (θ = 90°, plane x = 0) faces −x.
    assert!(has(-DVec3::X), "end cap normal");
}
