//! Vertex merging on import: bitwise by default (open results are reported, not hidden), within a
//! tolerance on request, with collapsed triangles dropped and counted.

mod io_support;

use std::path::Path;

use glam::DVec3;
use io_support::*;
use lathe::io::{read_mesh_bytes, write_stl, Format, ImportOptions};
use lathe::SourceTag;

/// An ASCII STL of a cylinder in which every corner copy of vertex 1 is moved by `d` in x —
/// except the first, as a sloppy exporter would write it.
fn jittered_stl(d: f64) -> (Vec<u8>, lathe::Mesh) {
    let m = cylinder(1.0, 2.0, 16, DVec3::ZERO, false, SourceTag(0));
    let mut out = Vec::new();
    write_stl(&mut out, &m, true).unwrap();
    let text = String::from_utf8(out).unwrap();
    let p = m.positions[1]; // (1, 0, -0): printed the same by `{}` and by the writer.
    let needle = format!("vertex {} {} {}", p.x, p.y, p.z);
    let moved = format!("vertex {} {} {}", p.x + d, p.y, p.z);
    let first = text.find(&needle).unwrap() + needle.len();
    let jittered = format!("{}{}", &text[..first], text[first..].replace(&needle, &moved));
    (jittered.into_bytes(), m)
}

#[test]
fn bitwise_merge_reports_a_jittered_stl_as_open() {
    let (bytes, m) = jittered_stl(1e-12);
    let r = read_mesh_bytes(Format::Stl, &bytes, Path::new("j.stl"), &ImportOptions::default()).unwrap();
    assert_eq!(r.mesh.vertex_count(), m.vertex_count() + 1);
    assert!(r.warnings.iter().any(|w| w.contains("j.stl: the mesh is open")), "{:?}", r.warnings);
}

#[test]
fn weld_within_tolerance_closes_a_jittered_stl() {
    let (bytes, m) = jittered_stl(1e-12);
    let r = read_mesh_bytes(Format::Stl, &bytes, Path::new("j.stl"), &ImportOptions { weld: Some(1e-9) }).unwrap();
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    assert_eq!(r.mesh.vertex_count(), m.vertex_count());
    assert!(r.mesh.validity().is_solid());
}

#[test]
fn coarse_weld_collapses_triangles_and_says_how_many() {
    // A weld distance larger than the cap's edge length folds the cylinder's caps away.
    let m = cylinder(1.0, 2.0, 16, DVec3::ZERO, false, SourceTag(0));
    let mut out = Vec::new();
    write_stl(&mut out, &m, true).unwrap();
    let r = read_mesh_bytes(Format::Stl, &out, Path::new("c.stl"), &ImportOptions { weld: Some(1.5) }).unwrap();
    assert!(r.mesh.triangle_count() < m.triangle_count());
    let dropped = m.triangle_count() - r.mesh.triangle_count();
    let expected = format!("dropped {dropped} degenerate triangles that collapsed by welding");
    assert!(r.warnings.iter().any(|w| w.contains(&expected)), "{:?}", r.warnings);
}
