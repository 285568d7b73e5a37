//! Export → import round trips for every format, and the Khronos glTF-Validator on every export.

mod io_support;

use std::path::Path;

use glam::DVec3;
use io_support::*;
use lathe::io::{read_mesh, write_mesh, ExportOptions, ImportOptions};
use lathe::{Mesh, SourceTag};

fn round_trip(mesh: &Mesh, name: &str, options: &ExportOptions, with_look: bool) -> Mesh {
    let dir = scratch(&format!("{}-{}", name.replace('.', "-"), options.stl_ascii));
    let path = dir.join(name);
    let written = write_mesh(&path, mesh, options).unwrap();
    assert!(written.iter().all(|p| p.is_file()), "{written:?}");
    let imported = read_mesh(&path, &ImportOptions::default()).unwrap();
    assert!(imported.warnings.is_empty(), "{name}: {:?}", imported.warnings);
    let back = imported.mesh;
    assert_eq!(back.vertex_count(), mesh.vertex_count(), "{name}: vertex count after merging");
    assert_eq!(back.triangle_count(), mesh.triangle_count(), "{name}");
    assert!(triangle_set(&back, with_look) == triangle_set(mesh, with_look), "{name}: triangle sets differ");
    assert_eq!(back.volume(), mesh.volume(), "{name}: volume");
    let v = back.validity();
    assert!(v.is_solid() && v.genus == Some(0) && v.components == 2, "{name}: {v:?}");
    back
}

#[test]
fn obj_round_trip_is_bitwise_with_materials() {
    let m = two_bodies(false);
    let back = round_trip(&m, "two.obj", &ExportOptions::default(), true);
    let mut names: Vec<&str> = back.materials.values().map(|m| m.name.as_str()).collect();
    names.sort();
    // MTL names cannot hold whitespace.
    assert_eq!(names, vec!["blue_glass", "red"]);
}

#[test]
fn ascii_stl_round_trip_is_bitwise() {
    round_trip(&two_bodies(false), "two.stl", &ExportOptions { stl_ascii: true }, false);
}

#[test]
fn binary_stl_round_trip_is_exact_for_f32_coordinates() {
    round_trip(&two_bodies(true), "two.stl", &ExportOptions::default(), false);
}

#[test]
fn gltf_round_trip_is_exact_for_f32_coordinates_with_materials() {
    let back = round_trip(&two_bodies(true), "two.gltf", &ExportOptions::default(), true);
    let glass = back.materials.values().find(|m| m.name == "blue glass").unwrap();
    assert_eq!(glass.color, [0.1, 0.2, 0.9, 0.5]);
    assert_eq!(back.materials.len(), 2);
}

#[test]
fn glb_round_trip_is_exact_for_f32_coordinates_with_materials() {
    round_trip(&two_bodies(true), "two.glb", &ExportOptions::default(), true);
}

#[test]
fn binary_stl_rounds_f64_coordinates_to_f32() {
    let m = two_bodies(false);
    let dir = scratch("stl-f64");
    let path = dir.join("r.stl");
    write_mesh(&path, &m, &ExportOptions::default()).unwrap();
    let back = read_mesh(&path, &ImportOptions::default()).unwrap().mesh;
    let mut rounded = m.clone();
    rounded.positions.iter_mut().for_each(|p| *p = p.as_vec3().as_dvec3());
    assert!(triangle_set(&back, false) == triangle_set(&rounded, false));
}

#[test]
fn per_corner_normals_survive_obj_and_gltf() {
    let m = radial_normals(ball(2.0, 9, 20, DVec3::ZERO, true, SourceTag(0)), DVec3::ZERO);
    for name in ["n.obj", "n.glb"] {
        let dir = scratch(&name.replace('.', "-"));
        let path = dir.join(name);
        write_mesh(&path, &m, &ExportOptions::default()).unwrap();
        let back = read_mesh(&path, &ImportOptions::default()).unwrap().mesh;
        assert_eq!(back.vertex_count(), m.vertex_count(), "{name}");
        let n = back.normals.as_ref().unwrap();
        for t in 0..back.triangle_count() {
            for k in 0..3 {
                let p = back.positions[back.triangles[t][k] as usize];
                let got = n.vectors[n.triangles[t][k] as usize];
                assert!((got - p.normalize()).length() < 1e-6, "{name}: normal at {p} is {got}");
            }
        }
    }
}

fn validate(file: &Path) -> serde_json::Value {
    let (code, out) = node("validate_gltf.js", &[file]);
    let report: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("bad report ({e}): {out}"));
    assert_eq!(code, 0, "{}: glTF-Validator found errors:\n{out}", file.display());
    report
}

#[test]
fn gltf_validator_reports_no_errors_or_warnings_on_exports() {
    let dir = scratch("validator");
    let with_normals = radial_normals(ball(1.0, 5, 12, DVec3::ZERO, false, SourceTag(0)), DVec3::ZERO);
    let mut degenerate = cylinder(1.0, 1.0, 8, DVec3::ZERO, false, SourceTag(1));
    degenerate.positions.push(DVec3::new(5.0, 0.0, 0.0));
    let k = degenerate.positions.len() as u32 - 1;
    degenerate.triangles.push([k, k - 1, k]);
    degenerate.tags.push(SourceTag(1));
    let cases =
        [("two", two_bodies(false)), ("normals", with_normals), ("empty", Mesh::new()), ("degenerate", degenerate)];
    for (name, mesh) in &cases {
        for ext in ["gltf", "glb"] {
            let path = dir.join(format!("{name} mesh.{ext}"));
            let written = write_mesh(&path, mesh, &ExportOptions::default()).unwrap();
            let files = if ext == "gltf" && !mesh.is_empty() { 2 } else { 1 };
            assert_eq!(written.len(), files, "{written:?}");
            let report = validate(&path);
            let issues = &report["issues"];
            assert_eq!(issues["numErrors"], 0, "{name}.{ext}: {report}");
            assert_eq!(issues["numWarnings"], 0, "{name}.{ext}: {report}");
        }
    }
}

#[test]
fn gltf_validator_catches_a_broken_file() {
    // The oracle must be able to fail: a buffer shorter than declared is an error.
    let dir = scratch("validator-broken");
    let path = dir.join("b.gltf");
    write_mesh(&path, &two_bodies(false), &ExportOptions::default()).unwrap();
    std::fs::write(dir.join("b.bin"), [0u8; 16]).unwrap();
    let (code, out) = node("validate_gltf.js", &[&path]);
    assert_eq!(code, 1, "{out}");
}

#[test]
fn revolved_presets_with_analytic_normals_round_trip_through_every_format() {
    use lathe::profile::{preset, PresetParams};
    let dir = scratch("presets");
    for (k, name) in ["pawn", "torus", "vase"].into_iter().enumerate() {
        let profile = preset(name, &PresetParams::new().width(2.0).height(3.0)).unwrap();
        let options = lathe::RevolveOptions { tag: SourceTag(k as u32), ..lathe::RevolveOptions::with_segments(48) };
        let exact = lathe::revolve(&profile, &options).unwrap();
        assert!(exact.normals.is_some(), "{name}: revolve gives analytic normals");
        let mut rounded = exact.clone();
        rounded.positions.iter_mut().for_each(|p| *p = p.as_vec3().as_dvec3());
        let v = exact.validity();
        assert!(v.is_solid(), "{name}: {v:?}");
        for (file, ascii) in [("obj", false), ("stl", true), ("stl", false), ("gltf", false), ("glb", false)] {
            let f64_format = file == "obj" || ascii;
            let mesh = if f64_format { &exact } else { &rounded };
            let path = dir.join(format!("{name}-{ascii}.{file}"));
            write_mesh(&path, mesh, &ExportOptions { stl_ascii: ascii }).unwrap();
            let r = read_mesh(&path, &ImportOptions::default()).unwrap();
            assert!(r.warnings.is_empty(), "{name}.{file}: {:?}", r.warnings);
            let b = r.mesh.validity();
            assert_eq!((b.vertices, b.triangles, b.genus), (v.vertices, v.triangles, v.genus), "{name}.{file}");
            let (got, want) = (triangle_set(&r.mesh, false), triangle_set(mesh, false));
            if let Some(i) = (0..got.len()).find(|&i| got[i] != want[i]) {
                let show = |t: &[[u64; 3]; 3]| t.map(|c| c.map(f64::from_bits));
                panic!("{name}.{file}: triangle {i} differs: {:?} vs {:?}", show(&got[i].0), show(&want[i].0));
            }
            assert_eq!(r.mesh.volume(), mesh.volume(), "{name}.{file}");
        }
    }
}
