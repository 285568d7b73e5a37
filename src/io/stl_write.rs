//! STL writer, binary (f32, the default) and ASCII (f64, shortest round-trip digits).
//!
//! STL has no shared vertices, no materials and one normal per facet; the facet normal written is
//! the unit normal of the f64 triangle (zero for a degenerate one, which readers ignore anyway).

use std::io::{self, Write};

use glam::DVec3;

use super::number::Shortest;
use crate::mesh::Mesh;

/// The 80-byte binary header. It must not begin with `solid`, or naive readers take it for ASCII.
const HEADER: &[u8; 80] = b"binary STL written by lathe                                                     ";

/// Checks that `mesh` fits the format: binary STL counts triangles in a u32 and stores f32.
pub(crate) fn check_size(mesh: &Mesh, ascii: bool) -> Result<(), String> {
    if ascii {
        return Ok(());
    }
    if mesh.triangle_count() > u32::MAX as usize {
        return Err(format!(
            "{} triangles do not fit binary STL (at most {}); write ASCII STL or another format",
            mesh.triangle_count(),
            u32::MAX
        ));
    }
    let limit = f32::MAX as f64;
    if let Some(v) = mesh.positions.iter().position(|p| p.abs().max_element() > limit) {
        return Err(format!(
            "vertex {v} ({}) is out of f32 range, which binary STL requires; write ASCII STL instead",
            mesh.positions[v]
        ));
    }
    Ok(())
}

fn facet_normal([a, b, c]: [DVec3; 3]) -> DVec3 {
    (b - a).cross(c - a).normalize_or_zero()
}

/// Writes `mesh` as STL to `w`: binary unless `ascii`. The mesh must pass `check_structure`.
pub fn write_stl(w: &mut dyn Write, mesh: &Mesh, ascii: bool) -> io::Result<()> {
    if ascii {
        write_ascii(w, mesh)
    } else {
        write_binary(w, mesh)
    }
}

fn write_binary(w: &mut dyn Write, mesh: &Mesh) -> io::Result<()> {
    w.write_all(HEADER)?;
    let count = u32::try_from(mesh.triangle_count()).map_err(|_| io::Error::other("too many triangles"))?;
    w.write_all(&count.to_le_bytes())?;
    let mut record = [0u8; 50];
    for t in 0..mesh.triangle_count() {
        let corners = mesh.corners(t);
        let n = facet_normal(corners);
        for (k, v) in std::iter::once(n).chain(corners).enumerate() {
            for (j, x) in v.to_array().into_iter().enumerate() {
                let at = 12 * k + 4 * j;
                record[at..at + 4].copy_from_slice(&(x as f32).to_le_bytes());
            }
        }
        // Bytes 48..50: attribute byte count, zero (no colour).
        w.write_all(&record)?;
    }
    Ok(())
}

fn write_ascii(w: &mut dyn Write, mesh: &Mesh) -> io::Result<()> {
    writeln!(w, "solid lathe")?;
    for t in 0..mesh.triangle_count() {
        let corners = mesh.corners(t);
        let n = facet_normal(corners);
        writeln!(w, "  facet normal {} {} {}", Shortest(n.x), Shortest(n.y), Shortest(n.z))?;
        writeln!(w, "    outer loop")?;
        for p in corners {
            writeln!(w, "      vertex {} {} {}", Shortest(p.x), Shortest(p.y), Shortest(p.z))?;
        }
        writeln!(w, "    endloop")?;
        writeln!(w, "  endfacet")?;
    }
    writeln!(w, "endsolid lathe")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::cube;

    #[test]
    fn binary_stl_has_header_count_and_records() {
        let m = cube(1.0);
        let mut out = Vec::new();
        write_stl(&mut out, &m, false).unwrap();
        assert_eq!(out.len(), 84 + 50 * 12);
        assert!(!out.starts_with(b"solid"));
        assert_eq!(u32::from_le_bytes([out[80], out[81], out[82], out[83]]), 12);
    }

    #[test]
    fn binary_stl_refuses_coordinates_beyond_f32() {
        let mut m = cube(1.0);
        m.positions[2].y = -1e39;
        assert!(check_size(&m, false).unwrap_err().contains("vertex 2"));
        assert!(check_size(&m, true).is_ok());
    }

    #[test]
    fn ascii_stl_writes_outward_facet_normals() {
        let m = cube(2.0);
        let mut out = Vec::new();
        write_stl(&mut out, &m, true).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with("solid lathe\n") && text.ends_with("endsolid lathe\n"));
        assert_eq!(text.matches("facet normal").count(), 12);
        // The first cube face (z = 0) faces -z.
        assert!(text.contains("facet normal 0 0 -1"), "{text}");
    }
}
