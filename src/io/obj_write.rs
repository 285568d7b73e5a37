//! Wavefront OBJ + MTL writer: f64 positions with shortest round-trip digits, `vn` normals, one
//! `newmtl` per source tag.
//!
//! Normals are the mesh's per-corner normals when it has them, else one flat normal per triangle.
//! Triangles keep their order; `usemtl` is written wherever the tag changes.
//!
//! **Colour choice:** MTL `Kd` holds the *linear* RGB of [`Material::color`], not an sRGB
//! encoding. The MTL spec predates colour management and says nothing; Blender's OBJ exporter and
//! importer treat `Kd` as the linear base colour, and so do glTF-based converters, so linear keeps
//! a lathe → OBJ → Blender trip faithful and our own round trip bit-exact (f32 written with
//! shortest round-trip digits). Alpha goes to `d` (dissolve, 1 = opaque).

use std::collections::{BTreeSet, HashSet};
use std::io::{self, Write};

use glam::DVec3;

use super::number::{Shortest, Shortest32};
use crate::mesh::{Material, Mesh, SourceTag};

/// The tags present in `mesh` (ascending) with their material and a unique MTL-safe name:
/// whitespace becomes `_`, and a name used twice gets the tag number appended.
pub fn material_names(mesh: &Mesh) -> Vec<(SourceTag, String, Material)> {
    let present: BTreeSet<SourceTag> = mesh.tags.iter().copied().collect();
    let mut used = HashSet::new();
    let mut out = Vec::with_capacity(present.len());
    for tag in present {
        let material = mesh.materials.get(&tag).cloned().unwrap_or_default();
        let mut name: String =
            material.name.chars().map(|c| if c.is_whitespace() || c == '#' { '_' } else { c }).collect();
        if name.is_empty() {
            name = "material".into();
        }
        let mut unique = name.clone();
        let mut k = 0u32;
        while !used.insert(unique.clone()) {
            unique = if k == 0 { format!("{name}_{}", tag.0) } else { format!("{name}_{}_{k}", tag.0) };
            k += 1;
        }
        out.push((tag, unique, material));
    }
    out
}

/// Writes the material library of `mesh`: one `newmtl` per tag present.
pub fn write_mtl(w: &mut dyn Write, mesh: &Mesh) -> io::Result<()> {
    writeln!(w, "# material library written by lathe; Kd is linear RGB")?;
    for (_, name, m) in material_names(mesh) {
        let [r, g, b, a] = m.color;
        writeln!(w, "newmtl {name}")?;
        writeln!(w, "Kd {} {} {}", Shortest32(r), Shortest32(g), Shortest32(b))?;
        writeln!(w, "d {}", Shortest32(a))?;
        writeln!(w, "illum 1\n")?;
    }
    Ok(())
}

/// Writes `mesh` as OBJ; `mtllib` names its material library (written with [`write_mtl`]).
/// The mesh must pass `check_structure`.
pub fn write_obj(w: &mut dyn Write, mesh: &Mesh, mtllib: Option<&str>) -> io::Result<()> {
    writeln!(w, "# written by lathe: {} vertices, {} triangles", mesh.vertex_count(), mesh.triangle_count())?;
    if let Some(lib) = mtllib {
        writeln!(w, "mtllib {lib}")?;
    }
    writeln!(w, "o lathe")?;
    for p in &mesh.positions {
        writeln!(w, "v {} {} {}", Shortest(p.x), Shortest(p.y), Shortest(p.z))?;
    }
    match &mesh.normals {
        Some(n) => {
            for v in &n.vectors {
                // A broken normal must not make the file unreadable: write the zero vector instead.
                let v = if v.is_finite() { *v } else { DVec3::ZERO };
                writeln!(w, "vn {} {} {}", Shortest(v.x), Shortest(v.y), Shortest(v.z))?;
            }
        }
        None => {
            for t in 0..mesh.triangle_count() {
                let [a, b, c] = mesh.corners(t);
                let v = (b - a).cross(c - a).normalize_or_zero();
                writeln!(w, "vn {} {} {}", Shortest(v.x), Shortest(v.y), Shortest(v.z))?;
            }
        }
    }
    let names = material_names(mesh);
    let name_of = |tag: SourceTag| names.iter().find(|(t, _, _)| *t == tag).map(|(_, n, _)| n.as_str());
    let mut current = None;
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let tag = mesh.tags[t];
        if current != Some(tag) {
            writeln!(w, "usemtl {}", name_of(tag).unwrap_or("default"))?;
            current = Some(tag);
        }
        // OBJ indices are 1-based.
        let n = match &mesh.normals {
            Some(n) => n.triangles[t].map(|i| i as u64 + 1),
            None => [t as u64 + 1; 3],
        };
        let [a, b, c] = tri.map(|i| i as u64 + 1);
        writeln!(w, "f {a}//{} {b}//{} {c}//{}", n[0], n[1], n[2])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::cube;

    #[test]
    fn duplicate_and_spaced_material_names_become_unique() {
        let mut m = cube(1.0);
        for t in 6..12 {
            m.tags[t] = SourceTag(4);
        }
        m.materials.insert(SourceTag(0), Material { name: "red paint".into(), color: [1.0, 0.0, 0.0, 1.0] });
        m.materials.insert(SourceTag(4), Material { name: "red paint".into(), color: [0.5, 0.0, 0.0, 1.0] });
        let names: Vec<String> = material_names(&m).into_iter().map(|(_, n, _)| n).collect();
        assert_eq!(names, vec!["red_paint".to_string(), "red_paint_4".to_string()]);
    }

    #[test]
    fn obj_switches_material_only_where_the_tag_changes() {
        let mut m = cube(1.0);
        for t in 6..12 {
            m.tags[t] = SourceTag(1);
        }
        let mut out = Vec::new();
        write_obj(&mut out, &m, Some("x.mtl")).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(text.matches("usemtl").count(), 2);
        assert_eq!(text.matches("\nvn ").count(), 12);
        assert!(text.contains("mtllib x.mtl\n"));
        assert!(text.contains("f 1//1 3//1 4//1\n"), "{text}");
    }
}
