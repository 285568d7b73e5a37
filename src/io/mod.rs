//! Mesh file formats: glTF 2.0 (.gltf + .bin, .glb), Wavefront OBJ (+ MTL), STL (binary and ASCII).
//!
//! One reader and one writer per format, each in its own file. [`write_mesh`] and [`read_mesh`]
//! pick the format from the extension; `write_mesh_bytes` / `read_mesh_bytes` do the same in memory.
//! The per-format `read_*_bytes` return the raw mesh as the file holds it (unmerged, unreported);
//! only `read_mesh` / `read_mesh_bytes` run the whole import (merge, drop, report).
//!
//! * **Precision.** The core is f64. glTF and binary STL store f32, so a round trip through them is
//!   exact only for f32-representable coordinates. OBJ and ASCII STL write every f64 with Rust's
//!   shortest round-trip formatting and read it back with a correctly rounded parser: bitwise exact.
//! * **Vertices.** Import merges positions that are bitwise equal (STL has no indices; glTF splits
//!   vertices wherever a normal changes), or, with [`ImportOptions::weld`], positions within a
//!   tolerance (see `weld.rs`). Triangles that collapse are dropped, with a warning saying how many.
//! * **Reporting.** An open, non-manifold or misoriented result is kept as read and reported in
//!   [`Imported::warnings`]; it is never repaired silently.
//! * **Atomic writes.** Every file goes to a temp file in the same directory, is fsynced and renamed
//!   over the target (`atomic.rs`): a failed write never damages an existing file.
//! * **Materials.** Each source tag present becomes one glTF material/primitive or one OBJ `newmtl`;
//!   colours are linear RGBA in both (see `obj_write.rs` for why MTL `Kd` is not sRGB-encoded).
//!   On import, tags number the file's materials: the glTF material index (primitives without one
//!   share the next number), or the OBJ order of first `usemtl`; STL triangles all get tag 0.

mod atomic;
mod error;
mod gltf_read;
mod gltf_write;
mod number;
mod obj_read;
mod obj_write;
mod stl_read;
mod stl_write;
mod weld;

use std::io::Write;
use std::path::{Path, PathBuf};

pub use error::{IoError, Place};
pub use gltf_read::read_gltf_bytes;
pub use gltf_write::{gltf_documents, write_glb};
pub use obj_read::{read_mtl_bytes, read_obj_bytes};
pub use obj_write::{material_names, write_mtl, write_obj};
pub use stl_read::read_stl_bytes;
pub use stl_write::write_stl;
pub use weld::{merge_exact, merge_within, Merge};

use crate::mesh::Mesh;

/// A supported mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// glTF 2.0 JSON with an external `.bin` buffer.
    Gltf,
    /// glTF 2.0 binary container.
    Glb,
    /// Wavefront OBJ with an `.mtl` material library.
    Obj,
    /// STL, binary or ASCII.
    Stl,
}

impl Format {
    /// The format named by a path's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Format, IoError> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "gltf" => Ok(Format::Gltf),
            "glb" => Ok(Format::Glb),
            "obj" => Ok(Format::Obj),
            "stl" => Ok(Format::Stl),
            _ => Err(IoError::UnknownFormat { path: path.to_path_buf(), extension: ext }),
        }
    }

    /// The usual lower-case extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Gltf => "gltf",
            Format::Glb => "glb",
            Format::Obj => "obj",
            Format::Stl => "stl",
        }
    }
}

/// How to write a mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExportOptions {
    /// Write ASCII STL instead of binary STL.
    pub stl_ascii: bool,
}

/// How to read a mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportOptions {
    /// Merge vertices within this distance (chaining, see `weld.rs`); `None` merges only
    /// bitwise-equal positions.
    pub weld: Option<f64>,
}

/// A mesh read from a file, with what the reader noticed but did not reject.
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
    /// The mesh, vertices merged, degenerate triangles dropped.
    pub mesh: Mesh,
    /// Human-readable notes: missing material library, dropped triangles, open or non-manifold result, …
    pub warnings: Vec<String>,
}

/// One output file: where it goes and how to produce its bytes.
type Job<'a> = (PathBuf, Box<dyn FnOnce(&mut dyn Write) -> std::io::Result<()> + 'a>);

/// The files a format writes for `mesh` at `path`, in commit order (side files first, so the main
/// file never refers to a missing one).
fn jobs<'a>(path: &Path, mesh: &'a Mesh, options: &ExportOptions) -> Result<Vec<Job<'a>>, IoError> {
    mesh.check_structure().map_err(|source| IoError::InvalidMesh { path: path.to_path_buf(), source })?;
    let format = Format::from_path(path)?;
    let too_large = |message: String| IoError::TooLarge { path: path.to_path_buf(), message };
    Ok(match format {
        Format::Stl => {
            stl_write::check_size(mesh, options.stl_ascii).map_err(too_large)?;
            let ascii = options.stl_ascii;
            vec![(path.to_path_buf(), Box::new(move |w: &mut dyn Write| write_stl(w, mesh, ascii)))]
        }
        Format::Obj => {
            let mtl = path.with_extension("mtl");
            let mtl_name = file_name(&mtl);
            vec![
                (mtl, Box::new(move |w: &mut dyn Write| write_mtl(w, mesh))),
                (path.to_path_buf(), Box::new(move |w: &mut dyn Write| write_obj(w, mesh, Some(&mtl_name)))),
            ]
        }
        Format::Gltf => {
            let bin_path = path.with_extension("bin");
            let (json, bin) = gltf_documents(mesh, Some(&file_name(&bin_path))).map_err(too_large)?;
            let mut jobs: Vec<Job> = Vec::new();
            // An empty mesh has no buffer, so no .bin to refer to.
            if !bin.is_empty() {
                jobs.push((bin_path, Box::new(move |w: &mut dyn Write| w.write_all(&bin))));
            }
            jobs.push((path.to_path_buf(), Box::new(move |w: &mut dyn Write| w.write_all(&json))));
            jobs
        }
        Format::Glb => {
            let glb = write_glb(mesh).map_err(too_large)?;
            vec![(path.to_path_buf(), Box::new(move |w: &mut dyn Write| w.write_all(&glb)))]
        }
    })
}

fn file_name(path: &Path) -> String {
    path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

/// Writes `mesh` to `path` in the format of its extension, atomically; returns every file written
/// (.gltf + .bin, .obj + .mtl, or the one file).
pub fn write_mesh(path: &Path, mesh: &Mesh, options: &ExportOptions) -> Result<Vec<PathBuf>, IoError> {
    let mut staged = Vec::new();
    for (target, job) in jobs(path, mesh, options)? {
        staged.push(atomic::stage(&target, job)?);
    }
    atomic::commit(staged)
}

/// What [`write_mesh`] would write, in memory: each file's path and bytes.
pub fn write_mesh_bytes(path: &Path, mesh: &Mesh, options: &ExportOptions) -> Result<Vec<(PathBuf, Vec<u8>)>, IoError> {
    let mut out = Vec::new();
    for (target, job) in jobs(path, mesh, options)? {
        let mut bytes = Vec::new();
        job(&mut bytes).map_err(|source| IoError::Write { path: target.clone(), source })?;
        out.push((target, bytes));
    }
    Ok(out)
}

/// Reads the mesh file at `path` (format by extension); side files (.mtl, .bin) are found relative
/// to its directory.
pub fn read_mesh(path: &Path, options: &ImportOptions) -> Result<Imported, IoError> {
    let format = Format::from_path(path)?;
    let bytes = std::fs::read(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    read_mesh_bytes(format, &bytes, path, options)
}

/// Reads a mesh from `bytes` in `format`; `path` names the file in messages and locates side files.
pub fn read_mesh_bytes(
    format: Format,
    bytes: &[u8],
    path: &Path,
    options: &ImportOptions,
) -> Result<Imported, IoError> {
    if let Some(eps) = options.weld {
        if !(eps.is_finite() && eps > 0.0) {
            return Err(IoError::InvalidOption {
                path: path.to_path_buf(),
                message: format!("weld distance must be a positive finite number, got {eps}"),
            });
        }
    }
    let (mesh, warnings) = match format {
        Format::Stl => read_stl_bytes(bytes, path)?,
        Format::Obj => read_obj_bytes(bytes, path)?,
        Format::Gltf | Format::Glb => read_gltf_bytes(bytes, path)?,
    };
    finish(mesh, warnings, path, options)
}

/// Merges vertices, drops collapsed triangles and unused vertices, and reports what the result is.
fn finish(mesh: Mesh, mut warnings: Vec<String>, path: &Path, options: &ImportOptions) -> Result<Imported, IoError> {
    // Readers check their numbers and indices where they can name the place; this is the backstop.
    mesh.check_structure().map_err(|e| error::syntax(path, Place::File, e.to_string()))?;
    let merge = match options.weld {
        Some(eps) => merge_within(&mesh.positions, eps),
        None => merge_exact(&mesh.positions),
    };
    let Mesh { triangles, tags, normals, materials, .. } = mesh;
    let mut out = Mesh { positions: merge.positions, materials, ..Mesh::default() };
    let mut normal_triangles = Vec::new();
    out.triangles.reserve(triangles.len());
    out.tags.reserve(triangles.len());
    let mut collapsed = 0usize;
    for (t, tri) in triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|i| merge.remap[i as usize]);
        if a == b || b == c || a == c {
            collapsed += 1;
            continue;
        }
        out.triangles.push([a, b, c]);
        out.tags.push(tags[t]);
        if let Some(n) = &normals {
            normal_triangles.push(n.triangles[t]);
        }
    }
    out.normals = normals.map(|n| crate::mesh::Normals { vectors: n.vectors, triangles: normal_triangles });
    if collapsed > 0 {
        let why = if options.weld.is_some() { "collapsed by welding" } else { "had a repeated vertex" };
        warnings.push(format!("{}: dropped {collapsed} degenerate triangles that {why}", path.display()));
    }
    let before = out.positions.len();
    let mut out = out.without_unused_vertices();
    let unused = before - out.positions.len();
    if unused > 0 {
        warnings.push(format!("{}: dropped {unused} vertices that no triangle uses", path.display()));
    }
    out.materials.retain(|tag, _| out.tags.contains(tag));
    report_validity(&out, path, &mut warnings);
    Ok(Imported { mesh: out, warnings })
}

/// Puts what makes the mesh not a solid into `warnings`.
fn report_validity(mesh: &Mesh, path: &Path, warnings: &mut Vec<String>) {
    let p = path.display();
    if mesh.is_empty() {
        warnings.push(format!("{p}: the file contains no triangles"));
        return;
    }
    let v = mesh.validity();
    let at = |first: Option<u32>| first.map(|i| format!(", first at vertex {i}")).unwrap_or_default();
    if !v.closed() {
        warnings.push(format!(
            "{p}: the mesh is open: {} boundary edges{}",
            v.boundary_edges,
            at(v.first_boundary_vertex)
        ));
    }
    if v.nonmanifold_edges > 0 {
        warnings.push(format!(
            "{p}: the mesh is not manifold: {} edges with more than two triangles{}",
            v.nonmanifold_edges,
            at(v.first_nonmanifold_vertex)
        ));
    }
    if v.nonmanifold_vertices > 0 {
        warnings.push(format!(
            "{p}: the mesh is not manifold: {} pinched vertices{}",
            v.nonmanifold_vertices,
            at(v.first_nonmanifold_vertex_pinch)
        ));
    }
    if !v.oriented() {
        warnings.push(format!(
            "{p}: the mesh is not consistently oriented: {} edges{}",
            v.misoriented_edges,
            at(v.first_misoriented_vertex)
        ));
    }
    if v.degenerate_triangles > 0 {
        let first = v.first_degenerate_triangle.map(|t| format!(", first is triangle {t}")).unwrap_or_default();
        warnings.push(format!("{p}: {} zero-area triangles{first}", v.degenerate_triangles));
    }
    if v.closed() && v.manifold() && v.oriented() && v.volume < 0.0 {
        warnings.push(format!("{p}: the mesh is inside out (negative volume {})", v.volume));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::cube;

    #[test]
    fn format_from_extension_ignores_case() {
        assert_eq!(Format::from_path(Path::new("a/B.GLB")).unwrap(), Format::Glb);
        assert_eq!(Format::from_path(Path::new("x.Obj")).unwrap(), Format::Obj);
        assert_eq!(Format::from_path(Path::new("x.gltf")).unwrap(), Format::Gltf);
        assert_eq!(Format::from_path(Path::new("x.stl")).unwrap(), Format::Stl);
    }

    #[test]
    fn unknown_extension_lists_supported_ones() {
        let e = Format::from_path(Path::new("mesh.ply")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("mesh.ply") && msg.contains(".glb") && msg.contains(".stl"), "{msg}");
        assert!(e.is_bad_input());
        assert!(Format::from_path(Path::new("noext")).is_err());
    }

    #[test]
    fn import_reports_open_mesh() {
        let mut m = cube(1.0);
        m.triangles.pop();
        m.tags.pop();
        let r = finish(m, Vec::new(), Path::new("x.stl"), &ImportOptions::default()).unwrap();
        assert!(r.warnings.iter().any(|w| w.contains("open") && w.contains("3 boundary edges")), "{:?}", r.warnings);
    }

    #[test]
    fn import_drops_collapsed_triangles_with_a_count() {
        let mut m = cube(1.0);
        let n = m.positions.len() as u32;
        m.positions.push(glam::DVec3::new(0.0, 0.0, 1e-9));
        m.triangles.push([0, n, 1]);
        m.tags.push(m.tags[0]);
        let r = finish(m.clone(), Vec::new(), Path::new("x.stl"), &ImportOptions { weld: Some(1e-6) }).unwrap();
        assert_eq!(r.mesh.triangle_count(), 12);
        assert!(r.warnings.iter().any(|w| w.contains("dropped 1 degenerate")), "{:?}", r.warnings);
        assert!(r.mesh.validity().is_solid());
    }

    #[test]
    fn bad_weld_distance_is_an_error() {
        for eps in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let r = read_mesh_bytes(Format::Stl, b"", Path::new("x.stl"), &ImportOptions { weld: Some(eps) });
            assert!(matches!(r, Err(IoError::InvalidOption { .. })), "{eps}");
        }
    }

    #[test]
    fn invalid_mesh_is_refused_before_writing() {
        let mut m = cube(1.0);
        m.positions[0].x = f64::NAN;
        let r = write_mesh_bytes(Path::new("x.stl"), &m, &ExportOptions::default());
        assert!(matches!(r, Err(IoError::InvalidMesh { .. })));
    }
}
