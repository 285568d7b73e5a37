//! STL reader, binary and ASCII, told apart by content rather than by the `solid` prefix.
//!
//! Many binary files begin with `solid` in their 80-byte header, so the prefix alone decides
//! nothing. A file is binary when its size is exactly `84 + 50·n` for the `n` in its header;
//! otherwise it is ASCII when it begins with `solid` and has no NUL byte before its first facet;
//! anything else is a binary file whose size contradicts its header, reported as such.
//! Facet normals are read (and must be numbers) but not used: they are derived from the corners.

use std::path::Path;

use glam::DVec3;

use super::error::{syntax, Place};
use super::IoError;
use crate::mesh::{Mesh, SourceTag};

/// Reads STL `bytes` into an unmerged triangle soup; `path` names the file in messages.
pub fn read_stl_bytes(bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>), IoError> {
    if binary_size_matches(bytes) || !looks_ascii(bytes) {
        read_binary(bytes, path)
    } else {
        read_ascii(bytes, path)
    }
}

fn header_count(bytes: &[u8]) -> Option<u64> {
    let c = bytes.get(80..84)?;
    Some(u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as u64)
}

fn binary_size_matches(bytes: &[u8]) -> bool {
    header_count(bytes).is_some_and(|n| 84 + 50 * n == bytes.len() as u64)
}

fn looks_ascii(bytes: &[u8]) -> bool {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    let rest = &bytes[start..];
    if !rest.starts_with(b"solid") {
        return false;
    }
    // Text up to the first facet (or the whole of a small file) has no NUL; binary headers
    // are usually NUL-padded and binary records almost always contain one.
    let probe = &rest[..rest.len().min(1024)];
    let upto = find(probe, b"facet").unwrap_or(probe.len());
    !probe[..upto].contains(&0) && (find(probe, b"facet").is_some() || find(probe, b"endsolid").is_some())
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn soup(corners: Vec<DVec3>) -> Mesh {
    let n = (corners.len() / 3) as u32;
    let triangles = (0..n).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    Mesh::from_triangles(corners, triangles, SourceTag(0))
}

fn read_binary(bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>), IoError> {
    let len = bytes.len() as u64;
    let Some(n) = header_count(bytes) else {
        return Err(syntax(
            path,
            Place::Byte(len),
            format!(
                "binary STL truncated in its 84-byte header (the file has {len} bytes); \
                 an ASCII STL must begin with \"solid\" and contain facets"
            ),
        ));
    };
    let expected = 84 + 50 * n;
    let mut warnings = Vec::new();
    if len < expected {
        let whole = (len - 84) / 50;
        return Err(syntax(
            path,
            Place::Byte(84 + 50 * whole),
            format!(
                "binary STL truncated: the header announces {n} triangles ({expected} bytes) but the file \
                 has {len} bytes; triangle {whole} is incomplete"
            ),
        ));
    }
    if len - expected >= 50 {
        return Err(syntax(
            path,
            Place::Byte(80),
            format!(
                "binary STL triangle count is wrong: the header announces {n} triangles ({expected} bytes) \
                 but the file has {len} bytes, room for {} triangles",
                (len - 84) / 50
            ),
        ));
    }
    if len > expected {
        warnings.push(format!("{}: ignored {} trailing bytes after the last triangle", path.display(), len - expected));
    }
    let mut corners = Vec::with_capacity(3 * n as usize);
    for (t, record) in bytes[84..expected as usize].chunks_exact(50).enumerate() {
        // Skip the facet normal (bytes 0..12) and read the three corners.
        for k in 0..3 {
            let mut v = [0f64; 3];
            for (j, x) in v.iter_mut().enumerate() {
                let at = 12 + 12 * k + 4 * j;
                let f = f32::from_le_bytes([record[at], record[at + 1], record[at + 2], record[at + 3]]);
                if !f.is_finite() {
                    let offset = 84 + 50 * t as u64 + at as u64;
                    return Err(syntax(
                        path,
                        Place::Byte(offset),
                        format!("triangle {t} has a non-finite coordinate ({f})"),
                    ));
                }
                *x = f as f64;
            }
            corners.push(DVec3::from_array(v));
        }
    }
    Ok((soup(corners), warnings))
}

/// Whitespace-separated words with their 1-based line and column.
struct Words<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    line: usize,
    rest: &'a str,
    line_start: &'a str,
}

impl<'a> Words<'a> {
    fn new(text: &'a str) -> Self {
        Words { lines: text.lines().enumerate(), line: 0, rest: "", line_start: "" }
    }

    /// The next word and its place, or the place of the end of the file.
    fn next(&mut self) -> Result<(&'a str, Place), Place> {
        loop {
            let trimmed = self.rest.trim_start();
            if !trimmed.is_empty() {
                let col = self.line_start.len() - trimmed.len() + 1;
                let end = trimmed.find(|c: char| c.is_whitespace()).unwrap_or(trimmed.len());
                self.rest = &trimmed[end..];
                return Ok((&trimmed[..end], Place::line_col(self.line, col)));
            }
            match self.lines.next() {
                Some((i, l)) => {
                    self.line = i + 1;
                    self.rest = l;
                    self.line_start = l;
                }
                None => return Err(Place::line(self.line.max(1))),
            }
        }
    }

    /// Drops the rest of the current line (the name after `solid` / `endsolid`).
    fn skip_line(&mut self) {
        self.rest = "";
    }
}

fn read_ascii(bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>), IoError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        syntax(path, Place::line(line), "ASCII STL contains bytes that are not UTF-8 text")
    })?;
    let mut words = Words::new(text);
    let mut corners = Vec::new();
    let mut warnings = Vec::new();
    let mut polygons = 0usize;
    let eof = |at: Place, wanted: &str| syntax(path, at, format!("ASCII STL ends early: expected {wanted}"));
    let expect = |words: &mut Words, wanted: &str| -> Result<(), IoError> {
        match words.next() {
            Ok((w, _)) if w == wanted => Ok(()),
            Ok((w, at)) => Err(syntax(path, at, format!("expected \"{wanted}\", found \"{w}\""))),
            Err(at) => Err(eof(at, &format!("\"{wanted}\""))),
        }
    };
    let number = |words: &mut Words, what: &str| -> Result<f64, IoError> {
        match words.next() {
            Ok((w, at)) => match w.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                Ok(x) => Err(syntax(path, at, format!("non-finite {what} coordinate \"{w}\" ({x})"))),
                Err(_) => Err(syntax(path, at, format!("bad number \"{w}\" in {what}"))),
            },
            Err(at) => Err(eof(at, &format!("a {what} coordinate"))),
        }
    };
    let mut solids = 0usize;
    loop {
        match words.next() {
            Err(_) if solids > 0 => break,
            Err(at) => return Err(eof(at, "\"solid\"")),
            Ok(("solid", _)) => {
                words.skip_line();
                solids += 1;
            }
            Ok((w, at)) => return Err(syntax(path, at, format!("expected \"solid\", found \"{w}\""))),
        }
        loop {
            match words.next() {
                Ok(("endsolid", _)) => {
                    words.skip_line();
                    break;
                }
                Ok(("facet", _)) => {}
                Ok((w, at)) => {
                    return Err(syntax(path, at, format!("expected \"facet\" or \"endsolid\", found \"{w}\"")))
                }
                Err(at) => return Err(eof(at, "\"endsolid\"")),
            }
            expect(&mut words, "normal")?;
            for _ in 0..3 {
                number(&mut words, "normal")?;
            }
            expect(&mut words, "outer")?;
            expect(&mut words, "loop")?;
            let mut polygon = Vec::with_capacity(3);
            loop {
                match words.next() {
                    Ok(("vertex", _)) => {
                        let v = [
                            number(&mut words, "vertex")?,
                            number(&mut words, "vertex")?,
                            number(&mut words, "vertex")?,
                        ];
                        polygon.push(DVec3::from_array(v));
                    }
                    Ok(("endloop", at)) => {
                        if polygon.len() < 3 {
                            return Err(syntax(path, at, format!("facet has {} vertices, needs 3", polygon.len())));
                        }
                        break;
                    }
                    Ok((w, at)) => {
                        return Err(syntax(path, at, format!("expected \"vertex\" or \"endloop\", found \"{w}\"")))
                    }
                    Err(at) => return Err(eof(at, "\"endloop\"")),
                }
            }
            expect(&mut words, "endfacet")?;
            if polygon.len() > 3 {
                polygons += 1;
            }
            // A facet with more corners (non-standard, but written by some tools) is a fan.
            for k in 1..polygon.len() - 1 {
                corners.extend([polygon[0], polygon[k], polygon[k + 1]]);
            }
        }
    }
    if polygons > 0 {
        warnings.push(format!("{}: split {polygons} facets with more than 3 vertices into fans", path.display()));
    }
    Ok((soup(corners), warnings))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::write_stl;
    use crate::mesh::test_shapes::cube;

    fn p() -> &'static Path {
        Path::new("t.stl")
    }

    #[test]
    fn ascii_round_trip_is_bitwise() {
        let mut m = cube(1.0);
        m.positions[3] = DVec3::new(0.1, 1.0 / 3.0, -1e-300);
        let mut out = Vec::new();
        write_stl(&mut out, &m, true).unwrap();
        let (r, w) = read_stl_bytes(&out, p()).unwrap();
        assert!(w.is_empty());
        for t in 0..12 {
            assert_eq!(r.corners(t), m.corners(t));
        }
    }

    #[test]
    fn binary_file_starting_with_solid_is_read_as_binary() {
        let mut out = Vec::new();
        write_stl(&mut out, &cube(1.0), false).unwrap();
        out[..13].copy_from_slice(b"solid facet x");
        let (r, _) = read_stl_bytes(&out, p()).unwrap();
        assert_eq!(r.triangle_count(), 12);
    }

    #[test]
    fn truncated_binary_names_the_byte_offset() {
        let mut out = Vec::new();
        write_stl(&mut out, &cube(1.0), false).unwrap();
        out.truncate(84 + 50 * 5 + 20);
        let e = read_stl_bytes(&out, p()).unwrap_err();
        assert_eq!(e.place(), Some(&Place::Byte(334)));
        assert!(e.to_string().contains("truncated"), "{e}");
    }

    #[test]
    fn too_short_for_a_header_is_an_error() {
        let e = read_stl_bytes(b"\0\0\0", p()).unwrap_err();
        assert_eq!(e.place(), Some(&Place::Byte(3)));
    }

    #[test]
    fn binary_nan_names_its_byte() {
        let mut out = Vec::new();
        write_stl(&mut out, &cube(1.0), false).unwrap();
        let at = 84 + 50 + 12 + 4;
        out[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let e = read_stl_bytes(&out, p()).unwrap_err();
        assert_eq!(e.place(), Some(&Place::Byte(at as u64)));
    }

    #[test]
    fn ascii_bad_number_names_line_and_column() {
        let text = "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1.2.3 0\n endloop\nendfacet\nendsolid x\n";
        let e = read_stl_bytes(text.as_bytes(), p()).unwrap_err();
        assert_eq!(e.place(), Some(&Place::line_col(6, 12)));
        assert!(e.to_string().contains("1.2.3"), "{e}");
    }

    #[test]
    fn ascii_quad_facet_becomes_two_triangles_with_a_warning() {
        let text = "solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";
        let (m, w) = read_stl_bytes(text.as_bytes(), p()).unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(w.len(), 1);
    }

    #[test]
    fn ascii_missing_endloop_is_reported_at_the_end() {
        let text = "solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n";
        let e = read_stl_bytes(text.as_bytes(), p()).unwrap_err();
        assert!(e.to_string().contains("ends early"), "{e}");
    }
}
