//! Render-ready meshes: f32 vertices that each carry one normal, and a colour per triangle.
//!
//! A [`Mesh`] has per-corner normals only when its maker knew them (revolve does); boolean output
//! has none. Then normals come from crease-angle smoothing: two triangles sharing an edge are
//! smoothed across it when their face normals differ by at most the crease angle, and every corner
//! takes the angle-weighted mean of the face normals of its smoothing group around the vertex.
//! Preparing costs a sort of the half-edges, so callers that draw the same mesh again (the
//! editor) keep the [`RenderMesh`] in an `Arc` and reuse it.

use crate::mesh::disjoint_sets::{disjoint_sets, find, union};
use std::collections::HashMap;

use glam::{DVec3, Vec3};

use crate::geom::Aabb;
use crate::mesh::{Material, Mesh, MeshError};

use super::color::Rgba;

/// Default crease angle in degrees: below it, neighbouring faces are shaded as one smooth surface.
pub const DEFAULT_CREASE_DEG: f64 = 30.0;

/// A mesh prepared for drawing.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderMesh {
    /// Vertex positions (object space).
    pub positions: Vec<Vec3>,
    /// One unit normal per vertex (object space; zero where no face defines one).
    pub normals: Vec<Vec3>,
    /// Triangles as indices into `positions`/`normals`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Index into `palette` per triangle.
    pub triangle_colors: Vec<u32>,
    /// Linear RGBA colours used by the triangles.
    pub palette: Vec<Rgba>,
    /// Object-space bounds of the vertices.
    pub bounds: Aabb,
    /// Whether every edge has exactly one opposite partner (closed and consistently oriented):
    /// then the shadow pass may skip faces turned away from the light, since any ray into the
    /// body crosses a face turned towards it first.
    pub closed: bool,
}

/// Corner `k` of triangle `t` as one flat index.
fn corner(t: usize, k: usize) -> usize {
    t * 3 + k
}

impl RenderMesh {
    /// Prepares `mesh` with its own normals, or with [`DEFAULT_CREASE_DEG`] smoothing if it has none.
    pub fn new(mesh: &Mesh) -> Result<RenderMesh, MeshError> {
        RenderMesh::with_crease_angle(mesh, DEFAULT_CREASE_DEG)
    }

    /// Prepares `mesh`; without per-corner normals in the mesh, faces meeting at less than
    /// `crease_deg` degrees are smoothed (0 gives faceted shading).
    pub fn with_crease_angle(mesh: &Mesh, crease_deg: f64) -> Result<RenderMesh, MeshError> {
        mesh.check_structure()?;
        let (palette, triangle_colors) = colors(mesh);
        let (positions, normals, triangles) = match &mesh.normals {
            Some(n) => with_given_normals(mesh, &n.vectors, &n.triangles),
            None => with_crease_normals(mesh, crease_deg),
        };
        Ok(RenderMesh {
            bounds: mesh.bbox(),
            closed: is_closed_oriented(&mesh.triangles),
            positions,
            normals,
            triangles,
            triangle_colors,
            palette,
        })
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }
}

/// True when every directed edge a→b is matched by exactly one b→a and no other a→b.
fn is_closed_oriented(triangles: &[[u32; 3]]) -> bool {
    let mut directed: Vec<(u32, u32)> =
        triangles.iter().flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]).collect();
    directed.sort_unstable();
    if directed.windows(2).any(|w| w[0] == w[1]) {
        return false;
    }
    !triangles.is_empty() && directed.iter().all(|&(a, b)| directed.binary_search(&(b, a)).is_ok())
}

/// The palette (materials in tag order, then the default) and each triangle's entry.
fn colors(mesh: &Mesh) -> (Vec<Rgba>, Vec<u32>) {
    let mut palette: Vec<Rgba> = mesh.materials.values().map(|m| m.color).collect();
    let default_index = palette.len() as u32;
    palette.push(Material::default().color);
    let index: HashMap<_, u32> = mesh.materials.keys().enumerate().map(|(i, t)| (*t, i as u32)).collect();
    let per_tri = mesh.tags.iter().map(|t| index.get(t).copied().unwrap_or(default_index)).collect();
    (palette, per_tri)
}

type Prepared = (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>);

/// One render vertex per distinct (position, normal) pair the corners use.
fn with_given_normals(mesh: &Mesh, vectors: &[DVec3], corners: &[[u32; 3]]) -> Prepared {
    let mut ids: HashMap<(u32, u32), u32> = HashMap::new();
    let (mut positions, mut normals) = (Vec::new(), Vec::new());
    let triangles = mesh
        .triangles
        .iter()
        .zip(corners)
        .map(|(tri, ntri)| {
            std::array::from_fn(|k| {
                *ids.entry((tri[k], ntri[k])).or_insert_with(|| {
                    positions.push(mesh.positions[tri[k] as usize].as_vec3());
                    normals.push(vectors[ntri[k] as usize].normalize_or_zero().as_vec3());
                    positions.len() as u32 - 1
                })
            })
        })
        .collect();
    (positions, normals, triangles)
}

/// Unit face normals and the interior angle at each corner (zero for degenerate triangles).
fn face_normals_and_angles(mesh: &Mesh) -> (Vec<DVec3>, Vec<f64>) {
    let mut angles = vec![0.0; mesh.triangles.len() * 3];
    let normals = (0..mesh.triangles.len())
        .map(|t| {
            let p = mesh.corners(t);
            for k in 0..3 {
                let (a, b) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
                angles[corner(t, k)] = a.angle_between(b);
                if !angles[corner(t, k)].is_finite() {
                    angles[corner(t, k)] = 0.0;
                }
            }
            (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
        })
        .collect();
    (normals, angles)
}

fn with_crease_normals(mesh: &Mesh, crease_deg: f64) -> Prepared {
    let cos_crease = crease_deg.clamp(0.0, 180.0).to_radians().cos();
    let (face_n, angles) = face_normals_and_angles(mesh);
    let n_corners = mesh.triangles.len() * 3;
    let mut parent = disjoint_sets(n_corners as u32);

    // Half-edges keyed by their undirected edge; equal keys are the faces around one edge.
    let mut half: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(n_corners);
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if a != b {
                half.push((a.min(b), a.max(b), t as u32, k as u8));
            }
        }
    }
    half.sort_unstable();
    let mut start = 0;
    while start < half.len() {
        let mut end = start + 1;
        while end < half.len() && (half[end].0, half[end].1) == (half[start].0, half[start].1) {
            end += 1;
        }
        let group = &half[start..end];
        for (i, &(va, vb, f, _)) in group.iter().enumerate() {
            for &(_, _, g, _) in &group[i + 1..] {
                let (nf, ng) = (face_n[f as usize], face_n[g as usize]);
                if nf == DVec3::ZERO || ng == DVec3::ZERO || nf.dot(ng) < cos_crease {
                    continue;
                }
                for v in [va, vb] {
                    let cf = corner_of(mesh, f as usize, v);
                    let cg = corner_of(mesh, g as usize, v);
                    if let (Some(cf), Some(cg)) = (cf, cg) {
                        union(&mut parent, cf as u32, cg as u32);
                    }
                }
            }
        }
        start = end;
    }

    // Sum angle-weighted face normals per group, then number groups in corner order.
    let mut sum = vec![DVec3::ZERO; n_corners];
    for c in 0..n_corners {
        let r = find(&mut parent, c as u32) as usize;
        sum[r] += face_n[c / 3] * angles[c];
    }
    let mut vertex_of_root = vec![u32::MAX; n_corners];
    let (mut positions, mut normals) = (Vec::new(), Vec::new());
    let mut triangles = vec![[0u32; 3]; mesh.triangles.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let r = find(&mut parent, corner(t, k) as u32) as usize;
            if vertex_of_root[r] == u32::MAX {
                vertex_of_root[r] = positions.len() as u32;
                positions.push(mesh.positions[tri[k] as usize].as_vec3());
                let n = sum[r].normalize_or_zero();
                normals.push(if n == DVec3::ZERO { face_n[t] } else { n }.as_vec3());
            }
            triangles[t][k] = vertex_of_root[r];
        }
    }
    (positions, normals, triangles)
}

/// The corner of triangle `t` at mesh vertex `v`.
fn corner_of(mesh: &Mesh, t: usize, v: u32) -> Option<usize> {
    mesh.triangles[t].iter().position(|&i| i == v).map(|k| corner(t, k))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::cube;
    use crate::mesh::{Normals, SourceTag};

    #[test]
    fn crease_normals_keep_cube_faces_flat() {
        let rm = RenderMesh::new(&cube(1.0)).unwrap();
        // 6 faces x 4 corners: the 90-degree edges are creases, the face diagonals are not.
        assert_eq!(rm.positions.len(), 24);
        for (t, tri) in rm.triangles.iter().enumerate() {
            let p = tri.map(|i| rm.positions[i as usize]);
            let face = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
            for &i in tri {
                assert!((rm.normals[i as usize] - face).length() < 1e-6, "triangle {t}");
            }
        }
    }

    #[test]
    fn crease_normals_smooth_a_cube_above_ninety_degrees() {
        let rm = RenderMesh::with_crease_angle(&cube(1.0), 91.0).unwrap();
        assert_eq!(rm.positions.len(), 8);
        for (p, n) in rm.positions.iter().zip(&rm.normals) {
            let expected = (*p - Vec3::splat(0.5)).normalize();
            assert!((*n - expected).length() < 1e-5);
        }
    }

    #[test]
    fn given_normals_are_used_per_corner() {
        let mut m = cube(1.0);
        m.normals = Some(Normals { vectors: vec![DVec3::Y * 2.0], triangles: vec![[0, 0, 0]; 12] });
        let rm = RenderMesh::new(&m).unwrap();
        assert_eq!(rm.positions.len(), 8);
        assert!(rm.normals.iter().all(|n| *n == Vec3::Y));
    }

    #[test]
    fn colors_follow_tags_and_fall_back_to_default() {
        let mut m = cube(1.0);
        m.tags[0] = SourceTag(7);
        m.materials.insert(SourceTag(7), Material { name: "red".into(), color: [1.0, 0.0, 0.0, 1.0] });
        let rm = RenderMesh::new(&m).unwrap();
        assert_eq!(rm.palette[rm.triangle_colors[0] as usize], [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(rm.palette[rm.triangle_colors[1] as usize], Material::default().color);
    }

    #[test]
    fn closedness_is_detected() {
        assert!(RenderMesh::new(&cube(1.0)).unwrap().closed);
        let mut open = cube(1.0);
        open.triangles.pop();
        open.tags.pop();
        assert!(!RenderMesh::new(&open).unwrap().closed);
    }

    #[test]
    fn broken_mesh_is_an_error() {
        let mut m = cube(1.0);
        m.triangles[3][1] = 99;
        assert!(RenderMesh::new(&m).is_err());
    }
}
