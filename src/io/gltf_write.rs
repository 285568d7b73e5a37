//! glTF 2.0 writer (.gltf + .bin, and .glb) built with `gltf-json`.
//!
//! One primitive and one material per source tag present, all in one mesh on one node of the
//! default scene. glTF attributes are per vertex, so a mesh vertex is split wherever its corners
//! carry different normals: the key of an output vertex is (position index, normal bits). Normals
//! are the mesh's per-corner normals if present, else flat triangle normals (so coplanar
//! neighbours still share vertices). Positions go to f32 (with the min/max glTF requires on
//! POSITION), indices are u32. A zero normal (degenerate triangle) is written as +Y, because glTF
//! requires unit normals.
//!
//! Layout of the binary buffer: all positions, then all normals, then all indices, each one buffer
//! view; every primitive's accessors are ranges of those views.

use std::collections::BTreeMap;

use glam::DVec3;
use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;

use super::material_names;
use super::weld::FastMap;
use crate::mesh::Mesh;

/// Per-primitive output vertices and indices.
struct Primitive {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    indices: Vec<u32>,
    material: usize,
}

fn unit_or_up(v: DVec3) -> DVec3 {
    let n = v.normalize_or_zero();
    if n == DVec3::ZERO {
        DVec3::Y
    } else {
        n
    }
}

/// Splits `mesh` into one primitive per tag with per-vertex normals.
fn primitives(mesh: &Mesh) -> Result<Vec<Primitive>, String> {
    let names = material_names(mesh);
    let slot: BTreeMap<_, _> = names.iter().enumerate().map(|(i, (tag, _, _))| (*tag, i)).collect();
    let mut prims: Vec<Primitive> = (0..names.len())
        .map(|material| Primitive { positions: Vec::new(), normals: Vec::new(), indices: Vec::new(), material })
        .collect();
    let mut keys: Vec<FastMap<(u32, [u64; 3]), u32>> = vec![FastMap::default(); names.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let Some(&p) = slot.get(&mesh.tags[t]) else {
            continue;
        };
        let flat = match &mesh.normals {
            None => {
                let [a, b, c] = mesh.corners(t);
                Some(unit_or_up((b - a).cross(c - a)))
            }
            Some(_) => None,
        };
        for (k, &v) in tri.iter().enumerate() {
            let n = match (&mesh.normals, flat) {
                (_, Some(f)) => f,
                (Some(ns), None) => unit_or_up(ns.vectors[ns.triangles[t][k] as usize]),
                (None, None) => DVec3::Y,
            };
            let prim = &mut prims[p];
            let key = (v, [n.x.to_bits(), n.y.to_bits(), n.z.to_bits()]);
            let next = prim.positions.len() as u32;
            let id = *keys[p].entry(key).or_insert(next);
            if id == next {
                if prim.positions.len() == u32::MAX as usize {
                    return Err("a primitive needs more than 2^32 vertices; glTF indices are u32".into());
                }
                let q = mesh.positions[v as usize];
                let f = [q.x as f32, q.y as f32, q.z as f32];
                if f.iter().any(|x| !x.is_finite()) {
                    return Err(format!("vertex {v} ({q}) is out of f32 range, which glTF requires"));
                }
                prim.positions.push(f);
                // Re-normalise in f32 so the validator's unit-length check holds after rounding.
                let nf = glam::Vec3::new(n.x as f32, n.y as f32, n.z as f32).normalize_or(glam::Vec3::Y);
                prim.normals.push(nf.to_array());
            }
            prim.indices.push(id);
        }
    }
    Ok(prims)
}

fn bounds(points: &[[f32; 3]]) -> (json::Value, json::Value) {
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    for p in points {
        for i in 0..3 {
            min[i] = min[i].min(p[i]);
            max[i] = max[i].max(p[i]);
        }
    }
    (json::Value::from(min.to_vec()), json::Value::from(max.to_vec()))
}

fn view(
    root: &mut json::Root,
    offset: usize,
    length: usize,
    target: json::buffer::Target,
) -> json::Index<json::buffer::View> {
    root.push(json::buffer::View {
        buffer: json::Index::new(0),
        byte_length: USize64::from(length),
        byte_offset: Some(USize64::from(offset)),
        // Several primitives' accessors share a vertex view, which glTF allows only with a stride.
        byte_stride: (target == json::buffer::Target::ArrayBuffer).then_some(json::buffer::Stride(12)),
        extensions: None,
        extras: Default::default(),
        name: None,
        target: Some(Valid(target)),
    })
}

#[allow(clippy::too_many_arguments)]
fn accessor(
    root: &mut json::Root,
    view: json::Index<json::buffer::View>,
    offset: usize,
    count: usize,
    component: json::accessor::ComponentType,
    type_: json::accessor::Type,
    bounds: Option<(json::Value, json::Value)>,
) -> json::Index<json::Accessor> {
    let (min, max) = bounds.map_or((None, None), |(a, b)| (Some(a), Some(b)));
    root.push(json::Accessor {
        buffer_view: Some(view),
        byte_offset: Some(USize64::from(offset)),
        count: USize64::from(count),
        component_type: Valid(json::accessor::GenericComponentType(component)),
        extensions: None,
        extras: Default::default(),
        type_: Valid(type_),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    })
}

/// Percent-encodes a file name for a glTF URI (RFC 3986 unreserved characters stay).
fn uri_encode(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// The glTF JSON document and its binary buffer for `mesh`. `bin_uri` is the file name of the
/// `.bin` for a .gltf, `None` for a GLB (whose buffer is the BIN chunk). The mesh must pass
/// `check_structure`. Errors say which format limit the mesh exceeds.
pub fn gltf_documents(mesh: &Mesh, bin_uri: Option<&str>) -> Result<(Vec<u8>, Vec<u8>), String> {
    use json::accessor::{ComponentType, Type};
    use json::buffer::Target;
    let prims = primitives(mesh)?;
    let vertices: usize = prims.iter().map(|p| p.positions.len()).sum();
    let indices: usize = prims.iter().map(|p| p.indices.len()).sum();
    let pos_bytes = 12 * vertices;
    let idx_bytes = 4 * indices;
    let total = 2 * pos_bytes + idx_bytes;
    let mut bin = Vec::with_capacity(total);
    let mut root = json::Root {
        asset: json::Asset { generator: Some(format!("lathe {}", env!("CARGO_PKG_VERSION"))), ..Default::default() },
        ..Default::default()
    };
    let mut gltf_prims = Vec::with_capacity(prims.len());
    if indices > 0 {
        root.push(json::Buffer {
            byte_length: USize64::from(total),
            extensions: None,
            extras: Default::default(),
            name: None,
            uri: bin_uri.map(uri_encode),
        });
        let pos_view = view(&mut root, 0, pos_bytes, Target::ArrayBuffer);
        let nrm_view = view(&mut root, pos_bytes, pos_bytes, Target::ArrayBuffer);
        let idx_view = view(&mut root, 2 * pos_bytes, idx_bytes, Target::ElementArrayBuffer);
        let (mut vo, mut io) = (0usize, 0usize);
        let names = material_names(mesh);
        for p in prims.iter().filter(|p| !p.indices.is_empty()) {
            let n = p.positions.len();
            let pos =
                accessor(&mut root, pos_view, 12 * vo, n, ComponentType::F32, Type::Vec3, Some(bounds(&p.positions)));
            let nrm = accessor(&mut root, nrm_view, 12 * vo, n, ComponentType::F32, Type::Vec3, None);
            let idx = accessor(&mut root, idx_view, 4 * io, p.indices.len(), ComponentType::U32, Type::Scalar, None);
            vo += n;
            io += p.indices.len();
            let (_, _, m) = &names[p.material];
            let alpha = m.color[3];
            let material = root.push(json::Material {
                name: Some(m.name.clone()),
                alpha_mode: Valid(if alpha < 1.0 {
                    json::material::AlphaMode::Blend
                } else {
                    json::material::AlphaMode::Opaque
                }),
                pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                    base_color_factor: json::material::PbrBaseColorFactor(m.color),
                    metallic_factor: json::material::StrengthFactor(0.0),
                    roughness_factor: json::material::StrengthFactor(0.5),
                    ..Default::default()
                },
                ..Default::default()
            });
            let mut attributes = BTreeMap::new();
            attributes.insert(Valid(json::mesh::Semantic::Positions), pos);
            attributes.insert(Valid(json::mesh::Semantic::Normals), nrm);
            gltf_prims.push(json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(idx),
                material: Some(material),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            });
        }
        for p in &prims {
            p.positions.iter().flatten().for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
        }
        for p in &prims {
            p.normals.iter().flatten().for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
        }
        for p in &prims {
            p.indices.iter().for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
        }
    }
    // An empty mesh is a scene with no nodes: glTF forbids a mesh without primitives.
    let mut nodes = Vec::new();
    if !gltf_prims.is_empty() {
        let mesh_index = root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some("lathe".into()),
            primitives: gltf_prims,
            weights: None,
        });
        nodes.push(root.push(json::Node { mesh: Some(mesh_index), name: Some("lathe".into()), ..Default::default() }));
    }
    let scene = root.push(json::Scene { extensions: None, extras: Default::default(), name: None, nodes });
    root.scene = Some(scene);
    let text = if bin_uri.is_some() { serde_json::to_vec_pretty(&root) } else { serde_json::to_vec(&root) };
    let text = text.map_err(|e| format!("glTF JSON serialisation failed: {e}"))?;
    Ok((text, bin))
}

/// The GLB container for `mesh`: 12-byte header, JSON chunk (space-padded), BIN chunk (zero-padded).
pub fn write_glb(mesh: &Mesh) -> Result<Vec<u8>, String> {
    let (mut text, mut bin) = gltf_documents(mesh, None)?;
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let bin_chunk = if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = 12 + 8 + text.len() + bin_chunk;
    let too_big = || format!("the GLB would be {total} bytes; the format's limit is 4 GiB — write .gltf instead");
    let total32 = u32::try_from(total).map_err(|_| too_big())?;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total32.to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::cube;

    #[test]
    fn flat_cube_splits_into_24_vertices() {
        let prims = primitives(&cube(1.0)).unwrap();
        assert_eq!(prims.len(), 1);
        assert_eq!(prims[0].positions.len(), 24);
        assert_eq!(prims[0].indices.len(), 36);
    }

    #[test]
    fn glb_has_aligned_chunks_and_exact_length() {
        let glb = write_glb(&cube(1.0)).unwrap();
        assert_eq!(&glb[..4], b"glTF");
        assert_eq!(u32::from_le_bytes([glb[8], glb[9], glb[10], glb[11]]) as usize, glb.len());
        let json_len = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
        assert_eq!(json_len % 4, 0);
        assert_eq!(&glb[20 + json_len + 4..20 + json_len + 8], b"BIN\0");
    }

    #[test]
    fn bin_uri_is_percent_encoded() {
        assert_eq!(uri_encode("my mesh#1.bin"), "my%20mesh%231.bin");
    }

    #[test]
    fn coordinates_beyond_f32_are_refused() {
        let mut m = cube(1.0);
        m.positions[0].x = 1e300;
        assert!(gltf_documents(&m, None).unwrap_err().contains("f32"));
    }
}
