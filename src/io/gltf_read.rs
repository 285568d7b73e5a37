//! glTF 2.0 reader (.gltf with external or `data:` buffers, and .glb), parsed with the `gltf` crate.
//!
//! Reads every mesh primitive of every node of the default scene (of all scenes when none is the
//! default; of every root node when there are no scenes), with the nodes' world matrices applied
//! in f64; a negative determinant reverses the winding so the result stays outward. Triangle
//! strips and fans are converted to triangles; points and lines are skipped with a warning (an
//! error when nothing else is left). Each glTF material becomes a source tag (its index; primitives
//! without material share one more tag with the default material).
//!
//! The GLB container and accessor data are decoded here rather than by `gltf`'s importer, so that
//! every bound is checked against the bytes (no panics on hostile files) and errors name the byte
//! offset or the JSON path; the importer would also load images, which a mesh does not need.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::{DMat3, DMat4, DVec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;

use super::error::{syntax, unsupported, Place};
use super::{Format, IoError};
use crate::mesh::{Material, Mesh, Normals, SourceTag};

/// The JSON and BIN chunk of a GLB, or the whole file as JSON.
struct Container<'a> {
    json: &'a [u8],
    json_offset: usize,
    bin: Option<&'a [u8]>,
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at + 4)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

fn glb<'a>(bytes: &'a [u8], path: &Path) -> Result<Container<'a>, IoError> {
    let err = |at: usize, msg: String| syntax(path, Place::Byte(at as u64), msg);
    let len = bytes.len();
    if len < 12 {
        return Err(err(len, format!("GLB header truncated: the file has {len} bytes, the header needs 12")));
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(err(4, format!("GLB version {version} is not supported; only glTF 2.0 (version 2) is")));
    }
    let declared = u32_at(bytes, 8).unwrap_or(0) as usize;
    if declared != len {
        return Err(err(8, format!("GLB header declares {declared} bytes but the file has {len}")));
    }
    let mut chunks = Vec::new();
    let mut at = 12;
    while at < len {
        let (Some(size), Some(kind)) = (u32_at(bytes, at), bytes.get(at + 4..at + 8)) else {
            return Err(err(at, "GLB chunk header truncated".into()));
        };
        let start = at + 8;
        let end = start.checked_add(size as usize).filter(|&e| e <= len);
        let Some(end) = end else {
            return Err(err(at, format!("GLB chunk of {size} bytes runs past the end of the file ({len} bytes)")));
        };
        chunks.push((at, kind, &bytes[start..end]));
        // Chunks are 4-byte aligned; a writer that forgot the padding still leaves `end` usable.
        at = end.next_multiple_of(4).min(len);
    }
    match chunks.first() {
        Some((_, kind, _)) if *kind == b"JSON" => {}
        Some((at, kind, _)) => {
            return Err(err(at + 4, format!("first GLB chunk must be JSON, found {:?}", String::from_utf8_lossy(kind))))
        }
        None => return Err(err(12, "GLB has no JSON chunk".into())),
    }
    let bin = chunks.get(1).filter(|c| c.1 == b"BIN\0").map(|c| c.2);
    Ok(Container { json: chunks[0].2, json_offset: chunks[0].0 + 8, bin })
}

fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in text.bytes().filter(|c| !c.is_ascii_whitespace()) {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => break,
            _ => return None,
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Loads every buffer: the GLB BIN chunk, a `data:` URI, or a file next to `path`.
fn buffers(doc: &gltf::Document, bin: Option<&[u8]>, path: &Path) -> Result<Vec<Vec<u8>>, IoError> {
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut out = Vec::new();
    for b in doc.buffers() {
        let at = Place::Json(format!("buffers[{}]", b.index()));
        let data = match b.source() {
            gltf::buffer::Source::Bin => match bin {
                Some(d) => d.to_vec(),
                None => return Err(syntax(path, at, "buffer has no uri and the file has no GLB BIN chunk")),
            },
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let payload = uri.split_once(";base64,").map(|(_, p)| p);
                match payload.and_then(base64_decode) {
                    Some(d) => d,
                    None => {
                        return Err(syntax(path, at, "buffer data: URI is not valid base64 (\";base64,\" payload)"))
                    }
                }
            }
            gltf::buffer::Source::Uri(uri) => {
                let file: PathBuf = dir.join(percent_decode(uri));
                std::fs::read(&file).map_err(|source| IoError::MissingFile {
                    path: path.to_path_buf(),
                    at: at.clone(),
                    missing: file.clone(),
                    source,
                })?
            }
        };
        if data.len() < b.length() {
            return Err(syntax(
                path,
                at,
                format!("buffer declares {} bytes but its data has only {}", b.length(), data.len()),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Bounds-checked access to an accessor's elements.
struct Elements<'a> {
    data: &'a [u8],
    start: usize,
    stride: usize,
    count: usize,
}

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

fn elements<'a>(
    acc: &gltf::Accessor,
    buffers: &'a [Vec<u8>],
    path: &Path,
    want: Dimensions,
    types: &[DataType],
    role: &str,
) -> Result<Elements<'a>, IoError> {
    let at = || Place::Json(format!("accessors[{}]", acc.index()));
    if acc.dimensions() != want || !types.contains(&acc.data_type()) {
        return Err(unsupported(
            path,
            at(),
            format!("{role} accessor is {:?} {:?}; expected {want:?} of {types:?}", acc.dimensions(), acc.data_type()),
        ));
    }
    if acc.sparse().is_some() {
        return Err(unsupported(path, at(), format!("sparse {role} accessor")));
    }
    let elem = component_size(acc.data_type()) * acc.dimensions().multiplicity();
    let count = acc.count();
    let Some(view) = acc.view() else {
        // All-zero data (what glTF means by an accessor without a view) is no geometry, and an
        // unbounded count would let a tiny file demand any amount of memory.
        return Err(unsupported(path, at(), format!("{role} accessor without a bufferView (all zeros)")));
    };
    let buffer = buffers.get(view.buffer().index()).map(|b| b.as_slice()).unwrap_or(&[]);
    let stride = view.stride().unwrap_or(elem);
    let view_end = view.offset().checked_add(view.length());
    let needed = if count == 0 { Some(0) } else { (count - 1).checked_mul(stride).and_then(|x| x.checked_add(elem)) };
    let fits = match (view_end, needed.and_then(|n| n.checked_add(acc.offset()))) {
        (Some(ve), Some(n)) => ve <= buffer.len() && n <= view.length() && stride >= elem,
        _ => false,
    };
    if !fits {
        return Err(syntax(
            path,
            at(),
            format!(
                "{role} accessor ({count} elements, offset {}, stride {stride}) does not fit its buffer view \
                 {} ({} bytes at offset {}) in a buffer of {} bytes",
                acc.offset(),
                view.index(),
                view.length(),
                view.offset(),
                buffer.len()
            ),
        ));
    }
    Ok(Elements { data: buffer, start: view.offset() + acc.offset(), stride, count })
}

impl Elements<'_> {
    fn bytes(&self, i: usize, k: usize, size: usize) -> &[u8] {
        // In range by the check in `elements`.
        &self.data[self.start + i * self.stride + k * size..][..size]
    }

    fn f32(&self, i: usize, k: usize) -> f32 {
        let b = self.bytes(i, k, 4);
        f32::from_le_bytes([b[0], b[1], b[2], b[3]])
    }

    fn vec3(&self, i: usize) -> DVec3 {
        DVec3::new(self.f32(i, 0) as f64, self.f32(i, 1) as f64, self.f32(i, 2) as f64)
    }

    fn index(&self, i: usize, t: DataType) -> u32 {
        match t {
            DataType::U8 => self.bytes(i, 0, 1)[0] as u32,
            DataType::U16 => {
                let b = self.bytes(i, 0, 2);
                u16::from_le_bytes([b[0], b[1]]) as u32
            }
            _ => {
                let b = self.bytes(i, 0, 4);
                u32::from_le_bytes([b[0], b[1], b[2], b[3]])
            }
        }
    }
}

/// What the primitives add up to.
#[derive(Default)]
struct Soup {
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    tags: Vec<SourceTag>,
    all_normals: bool,
    /// Point and line primitives: JSON path and mode.
    skipped: Vec<(String, Mode)>,
}

fn read_primitive(
    prim: &gltf::Primitive,
    at: &str,
    world: &DMat4,
    buffers: &[Vec<u8>],
    default_tag: SourceTag,
    path: &Path,
    soup: &mut Soup,
) -> Result<(), IoError> {
    let mode = prim.mode();
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        soup.skipped.push((at.to_string(), mode));
        return Ok(());
    }
    let Some(pos) = prim.get(&gltf::Semantic::Positions) else {
        return Err(syntax(path, Place::Json(at.to_string()), "primitive has no POSITION attribute"));
    };
    let p = elements(&pos, buffers, path, Dimensions::Vec3, &[DataType::F32], "POSITION")?;
    let normal_acc = prim.get(&gltf::Semantic::Normals);
    let n = match &normal_acc {
        Some(a) => Some(elements(a, buffers, path, Dimensions::Vec3, &[DataType::F32], "NORMAL")?),
        None => None,
    };
    if n.as_ref().is_some_and(|n| n.count != p.count) {
        return Err(syntax(path, Place::Json(at.to_string()), "NORMAL and POSITION have different counts"));
    }
    soup.all_normals &= n.is_some();
    if soup.positions.len() + p.count > u32::MAX as usize {
        return Err(IoError::TooLarge {
            path: path.to_path_buf(),
            message: format!("{at}: more than 2^32 vertices in all; lathe indexes vertices with u32"),
        });
    }
    let base = soup.positions.len() as u32;
    let identity = *world == DMat4::IDENTITY;
    let linear = DMat3::from_mat4(*world);
    let normal_matrix = linear.inverse().transpose();
    for i in 0..p.count {
        let q = p.vec3(i);
        if !q.is_finite() {
            return Err(syntax(
                path,
                Place::Json(format!("accessors[{}]", pos.index())),
                format!("POSITION {i} has a non-finite coordinate {q}"),
            ));
        }
        // The identity is skipped, not applied: `1·x + 0·y + 0·z + 0` turns -0.0 into +0.0, and
        // bitwise merging must see the coordinates the file holds.
        soup.positions.push(if identity { q } else { world.transform_point3(q) });
        let v = n.as_ref().map_or(DVec3::ZERO, |n| n.vec3(i));
        soup.normals.push((normal_matrix * v).normalize_or_zero());
    }
    let vertex_count = p.count;
    let indices: Vec<u32> = match prim.indices() {
        Some(acc) => {
            let e = elements(
                &acc,
                buffers,
                path,
                Dimensions::Scalar,
                &[DataType::U8, DataType::U16, DataType::U32],
                "index",
            )?;
            let mut out = Vec::with_capacity(e.count);
            for i in 0..e.count {
                let v = e.index(i, acc.data_type());
                if v as usize >= vertex_count {
                    return Err(syntax(
                        path,
                        Place::Json(format!("accessors[{}]", acc.index())),
                        format!("index {i} is {v}, but the primitive has {vertex_count} vertices"),
                    ));
                }
                out.push(v);
            }
            out
        }
        None => (0..vertex_count as u32).collect(),
    };
    let flip = linear.determinant() < 0.0;
    let tag = prim.material().index().map_or(default_tag, |m| SourceTag(m as u32));
    let mut push = |t: [u32; 3]| {
        let [a, b, c] = t.map(|i| i + base);
        soup.triangles.push(if flip { [a, c, b] } else { [a, b, c] });
        soup.tags.push(tag);
    };
    match mode {
        Mode::TriangleStrip => {
            for k in 0..indices.len().saturating_sub(2) {
                // Every other triangle of a strip runs backwards.
                let (a, b, c) = (indices[k], indices[k + 1], indices[k + 2]);
                push(if k % 2 == 0 { [a, b, c] } else { [b, a, c] });
            }
        }
        Mode::TriangleFan => {
            for k in 1..indices.len().saturating_sub(1) {
                push([indices[0], indices[k], indices[k + 1]]);
            }
        }
        _ => {
            if !indices.len().is_multiple_of(3) {
                return Err(syntax(
                    path,
                    Place::Json(at.to_string()),
                    format!("triangle primitive has {} indices, not a multiple of 3", indices.len()),
                ));
            }
            indices.chunks_exact(3).for_each(|c| push([c[0], c[1], c[2]]));
        }
    }
    Ok(())
}

fn json_error(e: &serde_json::Error, c: &Container, path: &Path) -> IoError {
    let where_ =
        if c.json_offset > 0 { format!(" (in the GLB JSON chunk at byte {})", c.json_offset) } else { String::new() };
    syntax(path, Place::line_col(e.line(), e.column()), format!("invalid glTF JSON{where_}: {e}"))
}

/// gltf-json 1.4's validation indexes the POSITION accessor before checking that it exists (a
/// panic on a hostile file), so that one reference is checked here first.
fn check_position_indices(root: &gltf::json::Root, path: &Path) -> Result<(), IoError> {
    let semantic = gltf::json::validation::Checked::Valid(gltf::json::mesh::Semantic::Positions);
    for (i, mesh) in root.meshes.iter().enumerate() {
        for (j, prim) in mesh.primitives.iter().enumerate() {
            if let Some(index) = prim.attributes.get(&semantic) {
                if index.value() >= root.accessors.len() {
                    return Err(syntax(
                        path,
                        Place::Json(format!("meshes[{i}].primitives[{j}].attributes.POSITION")),
                        format!(
                            "invalid glTF: accessor {} does not exist (the file has {})",
                            index.value(),
                            root.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Reads a .gltf or .glb from `bytes` (told apart by the GLB magic); external buffers are found
/// relative to `path`.
pub fn read_gltf_bytes(bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>), IoError> {
    let container = if bytes.starts_with(b"glTF") {
        glb(bytes, path)?
    } else if matches!(Format::from_path(path), Ok(Format::Glb)) {
        let head = String::from_utf8_lossy(&bytes[..bytes.len().min(4)]).into_owned();
        return Err(syntax(path, Place::Byte(0), format!("not a GLB file: the magic is {head:?}, expected \"glTF\"")));
    } else {
        Container { json: bytes, json_offset: 0, bin: None }
    };
    // A UTF-8 byte-order mark is not JSON; some Windows tools write one anyway.
    let json = container.json.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(container.json);
    let root = gltf::json::Root::from_slice(json).map_err(|e| json_error(&e, &container, path))?;
    check_position_indices(&root, path)?;
    let doc = gltf::Document::from_json(root).map_err(|e| match e {
        gltf::Error::Validation(errors) => {
            let more = if errors.len() > 1 { format!(" ({} more problems)", errors.len() - 1) } else { String::new() };
            match errors.first() {
                Some((p, gltf::json::validation::Error::Unsupported)) => unsupported(
                    path,
                    Place::Json(p.to_string()),
                    format!("the file requires a glTF extension that lathe does not read{more}"),
                ),
                Some((p, e)) => {
                    let what = match e {
                        gltf::json::validation::Error::IndexOutOfBounds => "an index refers to nothing",
                        gltf::json::validation::Error::Invalid => "an invalid value",
                        gltf::json::validation::Error::Missing => "a required property is missing",
                        _ => "a size exceeds the system's limits",
                    };
                    syntax(path, Place::Json(p.to_string()), format!("invalid glTF: {what}{more}"))
                }
                None => syntax(path, Place::File, "invalid glTF"),
            }
        }
        other => syntax(path, Place::File, format!("invalid glTF: {other}")),
    })?;
    let data = buffers(&doc, container.bin, path)?;
    let n_materials = doc.materials().len();
    let default_tag = SourceTag(n_materials as u32);
    let mut soup = Soup { all_normals: true, ..Soup::default() };

    // Roots to walk: the default scene, else every scene, else every node without a parent.
    let roots: Vec<Vec<gltf::Node>> = if let Some(s) = doc.default_scene() {
        vec![s.nodes().collect()]
    } else if doc.scenes().len() > 0 {
        doc.scenes().map(|s| s.nodes().collect()).collect()
    } else {
        let mut child = vec![false; doc.nodes().len()];
        doc.nodes().flat_map(|n| n.children()).for_each(|c| child[c.index()] = true);
        vec![doc.nodes().filter(|n| !child[n.index()]).collect()]
    };
    for scene in roots {
        let mut visited = vec![false; doc.nodes().len()];
        let mut stack: Vec<(gltf::Node, DMat4)> = scene.into_iter().map(|n| (n, DMat4::IDENTITY)).collect();
        while let Some((node, parent)) = stack.pop() {
            if std::mem::replace(&mut visited[node.index()], true) {
                return Err(syntax(
                    path,
                    Place::Json(format!("nodes[{}]", node.index())),
                    "node is reached twice: the node hierarchy has a cycle or a node with two parents",
                ));
            }
            let local = node.transform().matrix();
            let local = DMat4::from_cols_array_2d(&local.map(|c| c.map(|x| x as f64)));
            let world = parent * local;
            if let Some(mesh) = node.mesh() {
                for prim in mesh.primitives() {
                    let at = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
                    read_primitive(&prim, &at, &world, &data, default_tag, path, &mut soup)?;
                }
            }
            stack.extend(node.children().map(|c| (c, world)));
        }
    }
    let mut warnings = Vec::new();
    if !soup.skipped.is_empty() {
        if soup.triangles.is_empty() {
            return Err(unsupported(
                path,
                Place::Json(soup.skipped[0].0.clone()),
                format!(
                    "only triangle primitives are read; this file has only points or lines ({:?})",
                    soup.skipped[0].1
                ),
            ));
        }
        warnings.push(format!(
            "{}: skipped {} point/line primitives: {}",
            path.display(),
            soup.skipped.len(),
            soup.skipped.iter().map(|(at, mode)| format!("{at} ({mode:?})")).collect::<Vec<_>>().join(", ")
        ));
    }
    let mut materials = BTreeMap::new();
    for m in doc.materials() {
        let Some(i) = m.index() else { continue };
        let name = m.name().map_or_else(|| format!("material{i}"), str::to_string);
        let color = m.pbr_metallic_roughness().base_color_factor();
        materials.insert(SourceTag(i as u32), Material { name, color });
    }
    if soup.tags.contains(&default_tag) {
        materials.insert(default_tag, Material::default());
    }
    let normals = (soup.all_normals && !soup.triangles.is_empty())
        .then(|| Normals { vectors: soup.normals, triangles: soup.triangles.clone() });
    let mesh = Mesh { positions: soup.positions, triangles: soup.triangles, tags: soup.tags, normals, materials };
    Ok((mesh, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{gltf_documents, write_glb};
    use crate::mesh::test_shapes::cube;

    fn p(name: &str) -> PathBuf {
        PathBuf::from(format!("/nonexistent/{name}"))
    }

    #[test]
    fn glb_round_trip_keeps_triangles() {
        let glb = write_glb(&cube(1.0)).unwrap();
        let (m, w) = read_gltf_bytes(&glb, &p("c.glb")).unwrap();
        assert!(w.is_empty());
        assert_eq!(m.triangle_count(), 12);
        assert_eq!(m.positions.len(), 24);
        assert_eq!(m.volume(), 1.0);
    }

    #[test]
    fn base64_data_uri_buffer_is_read() {
        let (json, bin) = gltf_documents(&cube(2.0), Some("x.bin")).unwrap();
        let alphabet = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut enc = String::new();
        for c in bin.chunks(3) {
            let v = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
            for k in 0..4 {
                if k <= c.len() {
                    enc.push(alphabet[(v >> (18 - 6 * k) & 63) as usize] as char);
                } else {
                    enc.push('=');
                }
            }
        }
        let text = String::from_utf8(json)
            .unwrap()
            .replace("\"x.bin\"", &format!("\"data:application/octet-stream;base64,{enc}\""));
        let (m, _) = read_gltf_bytes(text.as_bytes(), &p("c.gltf")).unwrap();
        assert_eq!(m.volume(), 8.0);
    }

    #[test]
    fn bad_glb_version_names_byte_4() {
        let mut glb = write_glb(&cube(1.0)).unwrap();
        glb[4] = 1;
        let e = read_gltf_bytes(&glb, &p("c.glb")).unwrap_err();
        assert_eq!(e.place(), Some(&Place::Byte(4)));
    }

    #[test]
    fn truncated_glb_names_the_length_field() {
        let glb = write_glb(&cube(1.0)).unwrap();
        let e = read_gltf_bytes(&glb[..glb.len() - 8], &p("c.glb")).unwrap_err();
        assert_eq!(e.place(), Some(&Place::Byte(8)));
    }

    fn minimal(primitive: &str, extra: &str) -> String {
        format!(
            r#"{{"asset":{{"version":"2.0"}},{extra}"meshes":[{{"primitives":[{primitive}]}}],"nodes":[{{"mesh":0}}],
            "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}}],
            "bufferViews":[{{"buffer":0,"byteLength":36}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}]}}"#
        )
    }

    #[test]
    fn sceneless_file_reads_its_root_nodes() {
        let text = minimal(r#"{"attributes":{"POSITION":0}}"#, "");
        let (m, _) = read_gltf_bytes(text.as_bytes(), &p("t.gltf")).unwrap();
        assert_eq!(m.corners(0), [DVec3::ZERO, DVec3::X, DVec3::Y]);
    }

    #[test]
    fn invalid_mode_names_its_json_path() {
        let text = minimal(r#"{"attributes":{"POSITION":0},"mode":9}"#, "");
        let e = read_gltf_bytes(text.as_bytes(), &p("t.gltf")).unwrap_err();
        assert_eq!(e.place(), Some(&Place::Json("meshes[0].primitives[0].mode".into())), "{e}");
    }

    #[test]
    fn required_unknown_extension_is_unsupported() {
        let extra =
            r#""extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"],"#;
        let text = minimal(r#"{"attributes":{"POSITION":0}}"#, extra);
        let e = read_gltf_bytes(text.as_bytes(), &p("t.gltf")).unwrap_err();
        assert!(matches!(e, IoError::Unsupported { .. }), "{e}");
        assert!(e.to_string().contains("extensionsRequired"), "{e}");
    }

    #[test]
    fn accessor_past_its_view_is_refused() {
        let text = minimal(r#"{"attributes":{"POSITION":0}}"#, "").replace("\"count\":3", "\"count\":4");
        let e = read_gltf_bytes(text.as_bytes(), &p("t.gltf")).unwrap_err();
        assert_eq!(e.place(), Some(&Place::Json("accessors[0]".into())), "{e}");
        assert!(e.to_string().contains("does not fit"), "{e}");
    }

    #[test]
    fn out_of_range_index_is_refused() {
        let text = minimal(r#"{"attributes":{"POSITION":0},"indices":1}"#, "")
            .replace(
                r#""max":[1,1,0]}]"#,
                r#""max":[1,1,0]},{"bufferView":1,"componentType":5121,"count":3,"type":"SCALAR"}]"#,
            )
            .replace(
                r#""bufferViews":[{"buffer":0,"byteLength":36}]"#,
                r#""bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":14,"byteLength":3}]"#,
            );
        // Bytes 14..17 of the buffer (inside the f32 1.0) are 128, 63, 0: index 128 of a 3-vertex primitive.
        let e = read_gltf_bytes(text.as_bytes(), &p("t.gltf")).unwrap_err();
        assert!(e.to_string().contains("index 0 is 128"), "{e}");
    }

    #[test]
    fn glb_extension_without_magic_names_byte_0() {
        let e = read_gltf_bytes(b"GLTF\x02\0\0\0", &p("c.glb")).unwrap_err();
        assert_eq!(e.place(), Some(&Place::Byte(0)));
        assert!(e.to_string().contains("not a GLB"), "{e}");
    }

    #[test]
    fn glb_chunk_past_the_end_names_its_header() {
        let mut glb = write_glb(&cube(1.0)).unwrap();
        let json_len = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
        let bin_header = 20 + json_len;
        glb[bin_header..bin_header + 4].copy_from_slice(&100_000u32.to_le_bytes());
        let e = read_gltf_bytes(&glb, &p("c.glb")).unwrap_err();
        assert_eq!(e.place(), Some(&Place::Byte(bin_header as u64)));
    }

    #[test]
    fn percent_decoding_handles_escapes() {
        assert_eq!(percent_decode("a%20b%2"), "a b%2");
        assert_eq!(percent_decode("%41"), "A");
    }

    #[test]
    fn node_transform_with_negative_determinant_keeps_volume_positive() {
        let (json, bin) = gltf_documents(&cube(1.0), None).unwrap();
        let text = String::from_utf8(json).unwrap().replace("{\"mesh\":0,", "{\"scale\":[-1,2,1],\"mesh\":0,");
        assert!(text.contains("scale"), "{text}");
        let mut glb_json = text.into_bytes();
        while !glb_json.len().is_multiple_of(4) {
            glb_json.push(b' ');
        }
        let mut glb = Vec::new();
        let total = 12 + 8 + glb_json.len() + 8 + bin.len();
        glb.extend_from_slice(b"glTF");
        glb.extend_from_slice(&2u32.to_le_bytes());
        glb.extend_from_slice(&(total as u32).to_le_bytes());
        glb.extend_from_slice(&(glb_json.len() as u32).to_le_bytes());
        glb.extend_from_slice(b"JSON");
        glb.extend_from_slice(&glb_json);
        glb.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        glb.extend_from_slice(b"BIN\0");
        glb.extend_from_slice(&bin);
        let (m, _) = read_gltf_bytes(&glb, &p("c.glb")).unwrap();
        assert_eq!(m.volume(), 2.0);
        assert!(m.positions.iter().all(|q| q.x <= 0.0 && q.y >= 0.0 && q.y <= 2.0));
    }
}
