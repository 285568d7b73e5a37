//! glTF import of a file lathe did not write: node hierarchy, TRS and matrix transforms, a
//! mirroring node, a triangle strip, u16 indices, materials, the default scene only.

mod io_support;

use std::path::PathBuf;

use glam::DVec3;
use io_support::node;
use lathe::io::{read_mesh, ImportOptions};
use lathe::{Mesh, SourceTag};

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/meshes/nested_nodes.gltf")
}

fn only(m: &Mesh, keep: impl Fn(&[DVec3; 3]) -> bool) -> Mesh {
    let mut out = Mesh { positions: m.positions.clone(), materials: m.materials.clone(), ..Mesh::default() };
    for t in 0..m.triangle_count() {
        if keep(&m.corners(t)) {
            out.triangles.push(m.triangles[t]);
            out.tags.push(m.tags[t]);
        }
    }
    out.without_unused_vertices()
}

#[test]
fn fixture_is_valid_gltf() {
    let (code, out) = node("validate_gltf.js", &[&fixture()]);
    assert_eq!(code, 0, "{out}");
}

#[test]
fn nested_nodes_are_placed_by_their_world_matrices() {
    let r = read_mesh(&fixture(), &ImportOptions::default()).unwrap();
    let m = &r.mesh;
    // Two cubes and the two strip triangles; the cube of the non-default scene is not read.
    assert_eq!(m.triangle_count(), 26);
    // The strip is an open surface, which import reports.
    assert!(r.warnings.iter().any(|w| w.contains("open") && w.contains("4 boundary edges")), "{:?}", r.warnings);

    let parent = only(m, |c| c.iter().all(|p| p.y < 2.0 && p.x > 5.0));
    let pv = parent.validity();
    assert!(pv.is_solid(), "{pv:?}");
    assert_eq!(pv.volume, 1.0);
    assert_eq!((pv.bbox.min, pv.bbox.max), (DVec3::new(10.0, 0.0, 5.0), DVec3::new(11.0, 1.0, 6.0)));

    // Child: translate (10, 0, 5) · translate (0, 3, 0) · rotate 90° about +Y · scale 2.
    // The rotation comes from an f32 quaternion, so positions are exact only to f32 rounding.
    let child = only(m, |c| c.iter().all(|p| p.y > 2.0));
    let cv = child.validity();
    assert!(cv.closed() && cv.manifold() && cv.oriented(), "{cv:?}");
    assert!((cv.volume - 8.0).abs() < 1e-5, "{}", cv.volume);
    let (lo, hi) = (DVec3::new(10.0, 3.0, 3.0), DVec3::new(12.0, 5.0, 5.0));
    assert!((cv.bbox.min - lo).abs().max_element() < 1e-6 && (cv.bbox.max - hi).abs().max_element() < 1e-6, "{cv:?}");
    assert!(child.tags.iter().chain(&parent.tags).all(|&t| t == SourceTag(1)));
    assert_eq!(m.materials[&SourceTag(1)].name, "green");
    assert_eq!(m.materials[&SourceTag(1)].color, [0.1, 0.7, 0.2, 1.0]);

    // The strip: mirrored in x by a matrix with determinant −1, winding reversed so it still
    // faces +z; no material → the default-material tag after the file's two materials.
    let strip = only(m, |c| c.iter().all(|p| p.z == 5.0 && p.x <= 0.0));
    assert_eq!(strip.triangle_count(), 2);
    for t in 0..2 {
        let [a, b, c] = strip.corners(t);
        assert!((b - a).cross(c - a).z > 0.0, "strip triangle {t} faces -z");
        assert!([a, b, c].iter().all(|p| p.x >= -1.0));
    }
    assert_eq!(strip.tags, vec![SourceTag(2); 2]);
    assert_eq!(m.materials[&SourceTag(2)], lathe::Material::default());
    // The unused material 0 is not kept.
    assert!(!m.materials.contains_key(&SourceTag(0)));
}
