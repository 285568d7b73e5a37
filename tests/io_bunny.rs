//! A real mesh nobody here made: the Stanford bunny from the npm package `bunny`, written as OBJ
//! by `tests/js/bunny_to_obj.js`, read back and checked, then pushed through every format.

mod io_support;

use io_support::*;
use lathe::io::{read_mesh, write_mesh, ExportOptions, ImportOptions};

#[test]
fn npm_bunny_is_a_closed_genus_0_manifold_with_3674_triangles() {
    let dir = scratch("bunny");
    let obj = dir.join("bunny.obj");
    let (code, _) = node("bunny_to_obj.js", &[&obj]);
    assert_eq!(code, 0);
    let r = read_mesh(&obj, &ImportOptions::default()).unwrap();
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    let v = r.mesh.validity();
    assert_eq!(v.triangles, 3674);
    assert_eq!(v.vertices, 1839);
    assert!(v.closed() && v.manifold() && v.oriented(), "{v:?}");
    assert_eq!(v.genus, Some(0));
    assert_eq!(v.components, 1);
    assert!(v.volume > 0.0, "outward: {v:?}");

    // Through every format and back: ASCII STL and OBJ exactly, the f32 formats within f32 rounding
    // (the package's coordinates have 6 decimals, which f32 does not hold exactly).
    for (name, ascii) in [("b.obj", false), ("b.stl", true), ("b.stl", false), ("b.gltf", false), ("b.glb", false)] {
        let path = dir.join(name);
        write_mesh(&path, &r.mesh, &ExportOptions { stl_ascii: ascii }).unwrap();
        let back = read_mesh(&path, &ImportOptions::default()).unwrap();
        assert!(back.warnings.is_empty(), "{name}: {:?}", back.warnings);
        let bv = back.mesh.validity();
        assert_eq!((bv.triangles, bv.vertices, bv.genus), (3674, 1839, Some(0)), "{name}");
        let exact = name.ends_with(".obj") || ascii;
        if exact {
            assert!(triangle_set(&back.mesh, false) == triangle_set(&r.mesh, false), "{name}");
            assert_eq!(bv.volume, v.volume, "{name}");
        } else {
            assert!(((bv.volume - v.volume) / v.volume).abs() < 1e-6, "{name}: {} vs {}", bv.volume, v.volume);
        }
    }
}
