//! Triangle meshes: f64 positions, indexed triangles, a source tag per triangle.
//!
//! A [`Mesh`] is the one currency of the core: revolve makes them, the boolean kernel consumes and
//! produces them, the file formats read and write them. Closed, consistently oriented, edge-manifold
//! meshes with outward normals are *solids*; [`Mesh::validity`] says whether a mesh is one.

pub(crate) mod disjoint_sets;
mod error;
mod measure;
mod self_intersect;
mod shapes;
mod validity;
pub(crate) mod vertex_sort;

use std::collections::BTreeMap;

use glam::{DMat4, DVec3};

use crate::geom::Aabb;

pub use error::MeshError;
pub use measure::NeumaierSum;
pub use self_intersect::{self_intersections, triangles_meet_improperly, SelfIntersection};
pub use shapes::{cuboid, uv_sphere};
pub use validity::Validity;
pub(crate) use validity::{check_solid, is_closed_manifold};

/// Which body or import a triangle came from. Colours and names hang off it
/// ([`Mesh::materials`]), so they survive booleans, which copy each output triangle's tag from the
/// input face it lies on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub struct SourceTag(pub u32);

/// The look of one source: a name and a linear-RGBA base colour (glTF's `baseColorFactor`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Name used for the exported material (glTF material name, OBJ `newmtl`).
    pub name: String,
    /// Linear RGBA, each in [0, 1].
    pub color: [f32; 4],
}

impl Default for Material {
    fn default() -> Self {
        Material { name: "default".into(), color: [0.8, 0.8, 0.8, 1.0] }
    }
}

/// Per-corner normals: `triangles[t][k]` indexes `vectors` for corner `k` of mesh triangle `t`.
///
/// Kept apart from positions so that a crease (a sharp profile point, a cap edge) splits normals
/// without splitting vertices: the mesh stays closed and edge-manifold.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Normals {
    /// Unit normal vectors.
    pub vectors: Vec<DVec3>,
    /// One triple of indices into `vectors` per mesh triangle.
    pub triangles: Vec<[u32; 3]>,
}

/// An indexed triangle mesh in f64.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Triangles as counter-clockwise (seen from outside) vertex index triples.
    pub triangles: Vec<[u32; 3]>,
    /// One source tag per triangle (`tags.len() == triangles.len()`).
    pub tags: Vec<SourceTag>,
    /// Optional per-corner normals; `None` means "derive from the geometry" (flat or crease-angle).
    pub normals: Option<Normals>,
    /// The material of each tag that occurs in `tags`. A tag without an entry gets
    /// [`Material::default`] on export.
    pub materials: BTreeMap<SourceTag, Material>,
}

impl Mesh {
    /// An empty mesh.
    pub fn new() -> Mesh {
        Mesh::default()
    }

    /// A mesh from positions and triangles, every triangle tagged `tag`, no normals.
    pub fn from_triangles(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>, tag: SourceTag) -> Mesh {
        let tags = vec![tag; triangles.len()];
        Mesh { positions, triangles, tags, normals: None, materials: BTreeMap::new() }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Number of vertices (including unreferenced ones).
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// True when there are no triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The three corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.positions[a as usize], self.positions[b as usize], self.positions[c as usize]]
    }

    /// Checks the indices and numbers are usable at all: every index in range, every coordinate
    /// finite, one tag per triangle, normals (if any) consistent. Says nothing about topology — see
    /// [`Mesh::validity`] for that.
    pub fn check_structure(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        if n > u32::MAX as usize {
            return Err(MeshError::TooManyVertices { vertices: n });
        }
        if let Some(v) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinite { vertex: v, position: self.positions[v].to_array() });
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(MeshError::IndexOutOfRange { triangle: t, index: i, vertices: n });
            }
        }
        if self.tags.len() != self.triangles.len() {
            return Err(MeshError::TagCount { tags: self.tags.len(), triangles: self.triangles.len() });
        }
        if let Some(normals) = &self.normals {
            if normals.triangles.len() != self.triangles.len() {
                return Err(MeshError::NormalCount {
                    normals: normals.triangles.len(),
                    triangles: self.triangles.len(),
                });
            }
            let m = normals.vectors.len();
            for (t, tri) in normals.triangles.iter().enumerate() {
                if let Some(&i) = tri.iter().find(|&&i| i as usize >= m) {
                    return Err(MeshError::NormalIndexOutOfRange { triangle: t, index: i, normals: m });
                }
            }
        }
        Ok(())
    }

    /// The topological and metric report: closed, manifold, oriented, genus, volume, …
    pub fn validity(&self) -> Validity {
        Validity::of(self)
    }

    /// Signed volume (positive for an outward-oriented closed mesh), compensated summation.
    pub fn volume(&self) -> f64 {
        measure::volume(self)
    }

    /// Surface area, compensated summation.
    pub fn area(&self) -> f64 {
        measure::area(self)
    }

    /// Bounding box of the referenced and unreferenced vertices alike.
    pub fn bbox(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().copied())
    }

    /// Appends `other` (its vertices are not merged with ours; normals are kept only if both
    /// meshes have them, or both are empty).
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        let had_triangles = !self.triangles.is_empty();
        self.normals = match (self.normals.take(), &other.normals) {
            (Some(mut a), Some(b)) => {
                let nb = a.vectors.len() as u32;
                a.vectors.extend_from_slice(&b.vectors);
                a.triangles.extend(b.triangles.iter().map(|t| t.map(|i| i + nb)));
                Some(a)
            }
            (None, Some(b)) if !had_triangles => Some(b.clone()),
            _ => None,
        };
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
        self.tags.extend_from_slice(&other.tags);
        for (tag, m) in &other.materials {
            self.materials.entry(*tag).or_insert_with(|| m.clone());
        }
    }

    /// This mesh with every triangle's orientation reversed (inside out).
    pub fn flipped(&self) -> Mesh {
        let mut m = self.clone();
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
        if let Some(n) = &mut m.normals {
            for t in &mut n.triangles {
                t.swap(1, 2);
            }
            for v in &mut n.vectors {
                *v = -*v;
            }
        }
        m
    }

    /// This mesh moved by an affine transform. Normals go through the inverse transpose; a
    /// transform with negative determinant also reverses triangle order so the mesh stays outward.
    pub fn transformed(&self, m: &DMat4) -> Mesh {
        let mut out = self.clone();
        for p in &mut out.positions {
            *p = m.transform_point3(*p);
        }
        let linear = glam::DMat3::from_mat4(*m);
        if let Some(n) = &mut out.normals {
            let nm = linear.inverse().transpose();
            for v in &mut n.vectors {
                *v = (nm * *v).normalize_or_zero();
            }
        }
        if linear.determinant() < 0.0 {
            for t in &mut out.triangles {
                t.swap(1, 2);
            }
            if let Some(n) = &mut out.normals {
                for t in &mut n.triangles {
                    t.swap(1, 2);
                }
            }
        }
        out
    }

    /// Every triangle's tag replaced by `tag`, and the material table reduced to `material`.
    pub fn retagged(mut self, tag: SourceTag, material: Material) -> Mesh {
        self.tags.iter_mut().for_each(|t| *t = tag);
        self.materials.clear();
        self.materials.insert(tag, material);
        self
    }

    /// Drops vertices no triangle uses, keeping the order of the rest.
    pub fn without_unused_vertices(mut self) -> Mesh {
        let mut map = vec![u32::MAX; self.positions.len()];
        for t in &self.triangles {
            for &i in t {
                map[i as usize] = 0;
            }
        }
        let mut next = 0u32;
        let mut kept = Vec::with_capacity(self.positions.len());
        for (i, slot) in map.iter_mut().enumerate() {
            if *slot == 0 {
                *slot = next;
                next += 1;
                kept.push(self.positions[i]);
            }
        }
        self.positions = kept;
        for t in &mut self.triangles {
            *t = t.map(|i| map[i as usize]);
        }
        self
    }
}

#[cfg(test)]
pub(crate) mod test_shapes;
