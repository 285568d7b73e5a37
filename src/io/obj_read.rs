//! Wavefront OBJ + MTL reader.
//!
//! A hand-written parser rather than `tobj`: tobj 4 reports errors without a line number and
//! parses f32 unless a crate feature is switched on, while lathe promises `file:line:column`
//! messages and bit-exact f64 round trips. Supported: `v` (extra colour components ignored),
//! `vn`, `vt` (counted for index checks, otherwise ignored), `f` with `v`, `v/vt`, `v//vn`,
//! `v/vt/vn` and negative (relative) indices, polygons (ear-clipped with exact orientation tests
//! on the projection along the dominant axis of the Newell normal), `o`/`g` (all objects and
//! groups go into one mesh), `usemtl` (one source tag per material name, numbered in order of
//! first use), `mtllib` (a missing library is a warning). `l` and `p` elements are skipped with a
//! warning; other statements (`s`, free-form geometry, …) are ignored.

use std::collections::HashMap;
use std::path::Path;

use glam::{DVec2, DVec3};

use super::error::{syntax, Place};
use super::IoError;
use crate::geom::{orient2d, Sign};
use crate::mesh::{Material, Mesh, Normals, SourceTag};

/// Decodes UTF-8 or names the line where it stops being text.
fn text<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a str, IoError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        syntax(path, Place::line(line), "the file is not UTF-8 text")
    })
}

/// Splits a line (comment removed) into words with 1-based columns.
fn words(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let line = line.split('#').next().unwrap_or("");
    let base = line.as_ptr() as usize;
    line.split_whitespace().map(move |w| (w.as_ptr() as usize - base + 1, w))
}

fn number<T: std::str::FromStr + Copy>(
    path: &Path,
    line: usize,
    word: Option<(usize, &str)>,
    what: &str,
    end_col: usize,
) -> Result<T, IoError> {
    match word {
        Some((col, w)) => w
            .parse::<T>()
            .map_err(|_| syntax(path, Place::line_col(line, col), format!("bad number \"{w}\" in {what}"))),
        None => Err(syntax(path, Place::line_col(line, end_col), format!("{what} needs more numbers"))),
    }
}

fn coords(
    path: &Path,
    n: usize,
    it: &mut dyn Iterator<Item = (usize, &str)>,
    end: usize,
    what: &str,
) -> Result<DVec3, IoError> {
    let mut v = [0.0; 3];
    for x in &mut v {
        let word = it.next();
        *x = number::<f64>(path, n, word, what, end)?;
        if !x.is_finite() {
            let col = word.map_or(end, |w| w.0);
            return Err(syntax(path, Place::line_col(n, col), format!("non-finite coordinate in {what}")));
        }
    }
    Ok(DVec3::from_array(v))
}

/// Reads an MTL library: each `newmtl` with its `Kd` (linear RGB, see `obj_write.rs`) and `d`/`Tr`.
pub fn read_mtl_bytes(bytes: &[u8], path: &Path) -> Result<Vec<Material>, IoError> {
    let src = text(bytes, path)?;
    let mut out: Vec<Material> = Vec::new();
    for (i, line) in src.lines().enumerate() {
        let n = i + 1;
        let end = line.len() + 1;
        let mut it = words(line);
        let Some((col, key)) = it.next() else {
            continue;
        };
        let before = |key: &str| syntax(path, Place::line_col(n, col), format!("\"{key}\" before any \"newmtl\""));
        match key {
            "newmtl" => {
                let name = line.split('#').next().unwrap_or("").trim()["newmtl".len()..].trim();
                if name.is_empty() {
                    return Err(syntax(path, Place::line_col(n, end), "\"newmtl\" needs a name"));
                }
                out.push(Material { name: name.to_string(), ..Material::default() });
            }
            "Kd" => {
                let m = out.last_mut().ok_or_else(|| before("Kd"))?;
                let first = it.next();
                if matches!(first, Some((_, "spectral" | "xyz"))) {
                    continue; // Not RGB: keep the default colour.
                }
                let mut rgb = [0f32; 3];
                rgb[0] = number(path, n, first, "Kd", end)?;
                // "Kd r" alone means grey r.
                let g = it.next();
                if g.is_none() {
                    rgb = [rgb[0]; 3];
                } else {
                    rgb[1] = number(path, n, g, "Kd", end)?;
                    rgb[2] = number(path, n, it.next(), "Kd", end)?;
                }
                m.color[..3].copy_from_slice(&rgb);
            }
            "d" => {
                let m = out.last_mut().ok_or_else(|| before("d"))?;
                // Skip the "-halo" option, which changes nothing for a solid colour.
                let w = it.next().filter(|w| w.1 != "-halo").or_else(|| it.next());
                m.color[3] = number(path, n, w, "d", end)?;
            }
            "Tr" => {
                let m = out.last_mut().ok_or_else(|| before("Tr"))?;
                let t: f32 = number(path, n, it.next(), "Tr", end)?;
                m.color[3] = 1.0 - t;
            }
            _ => {}
        }
    }
    Ok(out)
}

/// A face corner: position index, optional normal index (both 0-based, checked).
type Corner = (u32, Option<u32>);

fn corner(path: &Path, n: usize, col: usize, word: &str, counts: [usize; 3]) -> Result<Corner, IoError> {
    let mut parts = word.split('/');
    let index = |k: usize, part: Option<&str>| -> Result<Option<u32>, IoError> {
        let what = ["vertex", "texture coordinate", "normal"][k];
        let part = match part {
            None | Some("") if k > 0 => return Ok(None),
            None | Some("") => {
                return Err(syntax(
                    path,
                    Place::line_col(n, col),
                    format!("face corner \"{word}\" has no vertex index"),
                ))
            }
            Some(p) => p,
        };
        let i: i64 = part.parse().map_err(|_| {
            syntax(path, Place::line_col(n, col), format!("bad {what} index \"{part}\" in face corner \"{word}\""))
        })?;
        let count = counts[k] as i64;
        // OBJ is 1-based; negative indices count back from the latest element.
        let resolved = if i > 0 { i - 1 } else { count + i };
        if i == 0 || resolved < 0 || resolved >= count {
            return Err(syntax(
                path,
                Place::line_col(n, col),
                format!(
                    "{what} index {i} is out of range: {count} {} are defined before this line",
                    ["vertices", "texture coordinates", "normals"][k]
                ),
            ));
        }
        Ok(Some(resolved as u32))
    };
    let v = index(0, parts.next())?.unwrap_or(0);
    index(1, parts.next())?;
    let vn = index(2, parts.next())?;
    if parts.next().is_some() {
        return Err(syntax(path, Place::line_col(n, col), format!("face corner \"{word}\" has more than 3 parts")));
    }
    Ok((v, vn))
}

/// Triangulates a simple polygon by ear clipping; `None` if no ear exists (self-intersecting or
/// degenerate polygon), so the caller can fall back to a fan.
fn ear_clip(poly: &[DVec3]) -> Option<Vec<[usize; 3]>> {
    // Newell normal: its dominant axis is the projection that keeps the polygon's area largest.
    let mut nrm = DVec3::ZERO;
    for (i, a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        nrm += DVec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    let abs = nrm.abs();
    let (axis, sign) = if abs.x >= abs.y && abs.x >= abs.z {
        (0, nrm.x)
    } else if abs.y >= abs.z {
        (1, nrm.y)
    } else {
        (2, nrm.z)
    };
    // Drop `axis`, keeping a right-handed (u, v) so counter-clockwise stays counter-clockwise
    // when the normal points along +axis; otherwise mirror.
    let project = |p: DVec3| -> DVec2 {
        let q = match axis {
            0 => DVec2::new(p.y, p.z),
            1 => DVec2::new(p.z, p.x),
            _ => DVec2::new(p.x, p.y),
        };
        if sign < 0.0 {
            DVec2::new(q.y, q.x)
        } else {
            q
        }
    };
    let pts: Vec<DVec2> = poly.iter().map(|&p| project(p)).collect();
    let mut left: Vec<usize> = (0..poly.len()).collect();
    let mut out = Vec::with_capacity(poly.len() - 2);
    while left.len() > 3 {
        let m = left.len();
        let ear = (0..m).find(|&k| {
            let (a, b, c) = (left[(k + m - 1) % m], left[k], left[(k + 1) % m]);
            if orient2d(pts[a], pts[b], pts[c]) != Sign::Positive {
                return false;
            }
            // No other corner inside or on the ear (corners at the same point as an ear corner excepted).
            left.iter().all(|&o| {
                if o == a || o == b || o == c || [a, b, c].iter().any(|&x| pts[x] == pts[o]) {
                    return true;
                }
                let s = [
                    orient2d(pts[a], pts[b], pts[o]),
                    orient2d(pts[b], pts[c], pts[o]),
                    orient2d(pts[c], pts[a], pts[o]),
                ];
                s.contains(&Sign::Negative)
            })
        })?;
        out.push([left[(ear + m - 1) % m], left[ear], left[(ear + 1) % m]]);
        left.remove(ear);
    }
    out.push([left[0], left[1], left[2]]);
    Some(out)
}

/// Reads OBJ `bytes` (and the MTL libraries it names, relative to `path`) into a mesh.
pub fn read_obj_bytes(bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>), IoError> {
    let src = text(bytes, path)?;
    let mut positions: Vec<DVec3> = Vec::new();
    let mut normals: Vec<DVec3> = Vec::new();
    let mut texcoords = 0usize;
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut normal_triangles: Vec<[u32; 3]> = Vec::new();
    let mut all_have_normals = true;
    let mut tags: Vec<SourceTag> = Vec::new();
    let mut tag_names: Vec<Option<String>> = Vec::new();
    let mut tag_of: HashMap<Option<String>, SourceTag> = HashMap::new();
    let mut current: Option<SourceTag> = None;
    let mut current_name: Option<String> = None;
    let mut libraries: Vec<Material> = Vec::new();
    let mut warnings = Vec::new();
    let (mut skipped, mut fans) = (0usize, 0usize);
    let mut face: Vec<Corner> = Vec::new();
    let dir = path.parent().unwrap_or(Path::new(""));
    for (i, line) in src.lines().enumerate() {
        let n = i + 1;
        let end = line.len() + 1;
        let mut it = words(line);
        let Some((_, key)) = it.next() else { continue };
        match key {
            "v" => positions.push(coords(path, n, &mut it, end, "vertex")?),
            "vn" => normals.push(coords(path, n, &mut it, end, "normal")?.normalize_or_zero()),
            "vt" => texcoords += 1,
            "f" => {
                face.clear();
                for (col, w) in it {
                    face.push(corner(path, n, col, w, [positions.len(), texcoords, normals.len()])?);
                }
                if face.len() < 3 {
                    return Err(syntax(
                        path,
                        Place::line_col(n, end),
                        format!("face has {} corners, needs 3", face.len()),
                    ));
                }
                let tag = match current {
                    Some(t) => t,
                    None => {
                        let next = SourceTag(tag_names.len() as u32);
                        let t = *tag_of.entry(current_name.clone()).or_insert(next);
                        if t == next {
                            tag_names.push(current_name.clone());
                        }
                        current = Some(t);
                        t
                    }
                };
                let has_normals = face.iter().all(|c| c.1.is_some());
                all_have_normals &= has_normals;
                let mut push = |k: [usize; 3]| {
                    triangles.push(k.map(|j| face[j].0));
                    normal_triangles.push(k.map(|j| face[j].1.unwrap_or(0)));
                    tags.push(tag);
                };
                if face.len() == 3 {
                    push([0, 1, 2]);
                } else {
                    let poly: Vec<DVec3> = face.iter().map(|c| positions[c.0 as usize]).collect();
                    match ear_clip(&poly) {
                        Some(tris) => tris.into_iter().for_each(&mut push),
                        None => {
                            fans += 1;
                            (1..face.len() - 1).for_each(|k| push([0, k, k + 1]));
                        }
                    }
                }
            }
            "usemtl" => {
                let name = line.split('#').next().unwrap_or("").trim()["usemtl".len()..].trim().to_string();
                current_name = Some(name);
                current = None;
            }
            "mtllib" => {
                let rest = line.split('#').next().unwrap_or("").trim()["mtllib".len()..].trim();
                // A name with spaces is one file if that file exists, else several names.
                let names: Vec<&str> =
                    if dir.join(rest).is_file() { vec![rest] } else { rest.split_whitespace().collect() };
                for name in names {
                    let lib = dir.join(name);
                    match std::fs::read(&lib) {
                        Ok(b) => libraries.extend(read_mtl_bytes(&b, &lib)?),
                        Err(e) => warnings.push(format!(
                            "{}:{n}: material library {} cannot be read ({e}); using default colours",
                            path.display(),
                            lib.display()
                        )),
                    }
                }
            }
            "l" | "p" => skipped += 1,
            _ => {}
        }
    }
    if skipped > 0 {
        warnings.push(format!("{}: skipped {skipped} line and point elements", path.display()));
    }
    if fans > 0 {
        warnings.push(format!(
            "{}: {fans} polygons are not simple; they were split into fans and may overlap",
            path.display()
        ));
    }
    let mut materials = std::collections::BTreeMap::new();
    let mut undefined = Vec::new();
    for (t, name) in tag_names.iter().enumerate() {
        let material = match name {
            None => Material::default(),
            Some(name) => match libraries.iter().find(|m| &m.name == name) {
                Some(m) => m.clone(),
                None => {
                    undefined.push(name.clone());
                    Material { name: name.clone(), ..Material::default() }
                }
            },
        };
        materials.insert(SourceTag(t as u32), material);
    }
    if !undefined.is_empty() && !libraries.is_empty() {
        warnings.push(format!(
            "{}: materials not defined in any material library, given the default colour: {}",
            path.display(),
            undefined.join(", ")
        ));
    }
    let normals = (all_have_normals && !triangles.is_empty())
        .then_some(Normals { vectors: normals, triangles: normal_triangles });
    let mesh = Mesh { positions, triangles, tags, normals, materials };
    Ok((mesh, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<(Mesh, Vec<String>), IoError> {
        read_obj_bytes(text.as_bytes(), Path::new("/nonexistent/t.obj"))
    }

    #[test]
    fn negative_indices_count_back() {
        let (m, _) = read("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn out_of_range_index_names_line_and_column() {
        let e = read("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n").unwrap_err();
        assert_eq!(e.place(), Some(&Place::line_col(5, 7)));
        assert!(e.to_string().contains("index 4 is out of range"), "{e}");
        assert!(read("v 0 0 0\nf 0 1 1\n").is_err());
    }

    #[test]
    fn bad_number_names_its_column() {
        let e = read("v 0 0 0\nv 1 zero 0\n").unwrap_err();
        assert_eq!(e.place(), Some(&Place::line_col(2, 5)));
        assert!(read("v 0 nan 0\n").is_err());
    }

    #[test]
    fn concave_polygon_is_ear_clipped_inside_itself() {
        // An L-shape (concave at vertex 3): a fan from vertex 0 would cover the notch.
        let text = "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n";
        let (m, w) = read(text).unwrap();
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(m.triangle_count(), 4);
        let area: f64 = (0..4)
            .map(|t| {
                let [a, b, c] = m.corners(t);
                (b - a).cross(c - a).z / 2.0
            })
            .inspect(|&a| assert!(a > 0.0))
            .sum();
        assert_eq!(area, 3.0);
    }

    #[test]
    fn texture_indices_are_checked_and_ignored() {
        let (m, _) = read("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        let e = read("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n").unwrap_err();
        assert_eq!(e.place(), Some(&Place::line_col(5, 7)));
        assert!(e.to_string().contains("texture coordinate index 2"), "{e}");
    }

    #[test]
    fn self_intersecting_polygon_falls_back_to_a_fan_with_a_warning() {
        // A bow-tie quad has no ear.
        let (m, w) = read("v 0 0 0\nv 1 1 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert!(w.iter().any(|w| w.contains("not simple")), "{w:?}");
    }

    #[test]
    fn usemtl_groups_become_tags_in_order_of_first_use() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl red\nf 1 2 3\no other\nusemtl blue\nf 1 2 3\nusemtl red\nf 1 2 3\n";
        let (m, _) = read(text).unwrap();
        assert_eq!(m.tags, vec![SourceTag(0), SourceTag(1), SourceTag(2), SourceTag(1)]);
        assert_eq!(m.materials[&SourceTag(1)].name, "red");
        assert_eq!(m.materials[&SourceTag(0)], Material::default());
    }

    #[test]
    fn missing_mtl_is_a_warning() {
        let (m, w) = read("mtllib nothere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n").unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert!(w.iter().any(|w| w.contains("nothere.mtl") && w.contains(":1:")), "{w:?}");
    }

    #[test]
    fn normals_are_kept_per_corner() {
        let (m, _) = read("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1\n").unwrap();
        let n = m.normals.unwrap();
        assert_eq!(n.vectors, vec![DVec3::Z]);
        assert_eq!(n.triangles, vec![[0, 0, 0]]);
    }

    #[test]
    fn mtl_reads_colour_and_alpha_and_names_bad_lines() {
        let mats = read_mtl_bytes(b"newmtl a b\nKd 0.25 0.5 1\nd 0.75\n", Path::new("m.mtl")).unwrap();
        assert_eq!(mats, vec![Material { name: "a b".into(), color: [0.25, 0.5, 1.0, 0.75] }]);
        let e = read_mtl_bytes(b"newmtl a\nKd 1 x 0\n", Path::new("m.mtl")).unwrap_err();
        assert_eq!(e.place(), Some(&Place::line_col(2, 6)));
        assert!(read_mtl_bytes(b"Kd 1 1 1\n", Path::new("m.mtl")).is_err());
    }
}
