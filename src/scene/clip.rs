//! Clip planes: cut a node's solid by a plane and keep one side as a closed, capped solid.
//!
//! The cut is real geometry through the kernel: the solid is intersected with a box (a closed
//! mesh) that has one face on the plane and otherwise contains the solid's bounding box on the
//! kept side with a margin, so no other box face touches the solid. The plane is
//! `{x : normal · x = offset}` in the node's local frame (before its transform), so the cut moves
//! with the node. For axis-aligned normals the box face lies exactly on the plane; for other
//! normals its corners are rounded once to f64, and the cut is by the plane through them.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::boolean::{boolean, BooleanError, Op};
use crate::geom::orient3d;
use crate::mesh::{Mesh, SourceTag};

/// Which side of the plane a clip keeps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Keep {
    /// Keep `normal · x ≤ offset` (the side the normal points away from).
    #[default]
    Below,
    /// Keep `normal · x ≥ offset`.
    Above,
}

/// A non-zero plane normal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "[f64; 3]", into = "[f64; 3]")]
pub struct Normal([f64; 3]);

impl Normal {
    /// `n` unless it is zero or not finite.
    pub fn new(n: [f64; 3]) -> Option<Normal> {
        let v = DVec3::from_array(n);
        (v.is_finite() && v.length_squared() > 0.0).then_some(Normal(n))
    }

    /// As a vector (not normalized).
    pub fn vec(self) -> DVec3 {
        DVec3::from_array(self.0)
    }
}

impl TryFrom<[f64; 3]> for Normal {
    type Error = String;
    fn try_from(n: [f64; 3]) -> Result<Self, Self::Error> {
        Normal::new(n)
            .ok_or_else(|| "the clip normal is zero; give the direction the plane faces, e.g. [0, 1, 0]".into())
    }
}

impl From<Normal> for [f64; 3] {
    fn from(n: Normal) -> [f64; 3] {
        n.0
    }
}

/// A clip plane `normal · x = offset` and the side to keep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClipPlane {
    /// Plane normal (any non-zero length).
    pub normal: Normal,
    /// Plane offset: the plane holds the points x with `normal · x = offset`.
    #[serde(default)]
    pub offset: f64,
    /// Side kept.
    #[serde(default)]
    pub keep: Keep,
}

impl ClipPlane {
    /// The plane `normal · x = offset`, keeping `keep` (`None` for a zero normal).
    pub fn new(normal: DVec3, offset: f64, keep: Keep) -> Option<ClipPlane> {
        Some(ClipPlane { normal: Normal::new(normal.to_array())?, offset, keep })
    }

    /// `mesh` cut by this plane, the kept side capped. A mesh entirely on the kept side comes back
    /// unchanged and one entirely on the other side comes back empty, without calling the kernel
    /// (decided exactly against the box's plane face).
    pub fn apply(&self, mesh: &Mesh) -> Result<Mesh, BooleanError> {
        if mesh.is_empty() {
            return Ok(mesh.clone());
        }
        let cutter = self.half_space_box(mesh);
        let (a, b, c, far) = (cutter.plane[0], cutter.plane[1], cutter.plane[2], cutter.far);
        let kept = orient3d(a, b, c, far);
        let mut used = vec![false; mesh.positions.len()];
        for t in &mesh.triangles {
            for &i in t {
                if let Some(u) = used.get_mut(i as usize) {
                    *u = true;
                }
            }
        }
        let (mut inside, mut outside) = (false, false);
        for (p, _) in mesh.positions.iter().zip(&used).filter(|(_, u)| **u) {
            let s = orient3d(a, b, c, *p);
            inside |= s == kept;
            outside |= s == kept.flipped();
        }
        match (inside, outside) {
            (true, false) => Ok(mesh.clone()),
            (false, _) => Ok(Mesh { materials: mesh.materials.clone(), ..Mesh::new() }),
            (true, true) => {
                let mut out = boolean(mesh, &cutter.mesh, Op::Intersection)?;
                // The cap takes the colour of the solid it closes, not the cutter's.
                let tag = mesh.tags.first().copied().unwrap_or_default();
                for t in out.tags.iter_mut().filter(|t| **t == CUTTER_TAG) {
                    *t = tag;
                }
                out.materials = mesh.materials.clone();
                Ok(out)
            }
        }
    }

    /// The cutting box for `mesh`.
    fn half_space_box(&self, mesh: &Mesh) -> Cutter {
        let n = self.normal.vec();
        let u = n.normalize();
        let p0 = n * (self.offset / n.length_squared());
        let (e1, e2) = u.any_orthonormal_pair();
        let bb = mesh.bbox();
        let (mut t, mut a, mut b) =
            ([0.0f64, 0.0], [f64::INFINITY, f64::NEG_INFINITY], [f64::INFINITY, f64::NEG_INFINITY]);
        for i in 0..8 {
            let c = DVec3::new(
                if i & 1 == 0 { bb.min.x } else { bb.max.x },
                if i & 2 == 0 { bb.min.y } else { bb.max.y },
                if i & 4 == 0 { bb.min.z } else { bb.max.z },
            ) - p0;
            let (ct, ca, cb) = (c.dot(u), c.dot(e1), c.dot(e2));
            t = [t[0].min(ct), t[1].max(ct)];
            a = [a[0].min(ca), a[1].max(ca)];
            b = [b[0].min(cb), b[1].max(cb)];
        }
        // A margin well above rounding, so that no face but the plane face comes near the solid.
        let diag = (bb.max - bb.min).length();
        let m = if diag > 0.0 { 0.25 * diag + 1e-3 * p0.length() } else { 1.0 + p0.length() };
        let (t_lo, t_hi) = match self.keep {
            Keep::Below => (t[0] - m, 0.0),
            Keep::Above => (0.0, t[1] + m),
        };
        let (a, b) = ([a[0] - m, a[1] + m], [b[0] - m, b[1] + m]);
        let corner = |ti: f64, ai: f64, bi: f64| {
            // Plane-face corners skip the zero `t` term so axis-aligned planes stay exact.
            let along = if ti == 0.0 { DVec3::ZERO } else { u * ti };
            p0 + along + e1 * ai + e2 * bi
        };
        // Corner i + 2j + 4k is at (t[i], a[j], b[k]), the cube template's numbering.
        let mut p = Vec::with_capacity(8);
        for bk in b {
            for aj in a {
                for ti in [t_lo, t_hi] {
                    p.push(corner(ti, aj, bk));
                }
            }
        }
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let mut tris = Vec::with_capacity(12);
        for q in quads {
            tris.push([q[0], q[1], q[2]]);
            tris.push([q[0], q[2], q[3]]);
        }
        let mut mesh = Mesh::from_triangles(p, tris, CUTTER_TAG);
        if mesh.volume() < 0.0 {
            mesh = mesh.flipped();
        }
        // Plane face: i = 1 for Below (t_hi = 0), i = 0 for Above (t_lo = 0).
        let (face, far) = match self.keep {
            Keep::Below => ([1, 3, 7], 0),
            Keep::Above => ([0, 2, 6], 1),
        };
        let at = |i: usize| mesh.positions[i];
        Cutter { plane: [at(face[0]), at(face[1]), at(face[2])], far: at(far), mesh }
    }
}

/// Tag of the cutter's faces while the kernel runs; its output faces are retagged to the solid's.
const CUTTER_TAG: SourceTag = SourceTag(u32::MAX);

/// The box and the exact plane it cuts with.
struct Cutter {
    mesh: Mesh,
    /// Three corners of the box face on the plane.
    plane: [DVec3; 3],
    /// A box corner strictly on the kept side.
    far: DVec3,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Material;

    fn cube_mesh(o: DVec3, s: f64) -> Mesh {
        crate::mesh::cuboid(o, o + DVec3::splat(s), SourceTag(3))
    }

    #[test]
    fn clip_box_is_a_solid_with_its_face_on_the_plane() {
        let m = cube_mesh(DVec3::ZERO, 2.0);
        for keep in [Keep::Below, Keep::Above] {
            let plane = ClipPlane::new(DVec3::new(1.0, 0.0, 0.0), 0.5, keep).unwrap();
            let cutter = plane.half_space_box(&m);
            assert!(cutter.mesh.validity().is_solid());
            assert!(cutter.plane.iter().all(|p| p.x == 0.5), "{:?}", cutter.plane);
            let bb = cutter.mesh.bbox();
            match keep {
                Keep::Below => assert!(bb.max.x == 0.5 && bb.min.x < 0.0),
                Keep::Above => assert!(bb.min.x == 0.5 && bb.max.x > 2.0),
            }
            assert!(bb.min.y < 0.0 && bb.max.y > 2.0 && bb.min.z < 0.0 && bb.max.z > 2.0);
        }
    }

    #[test]
    fn clip_box_oblique_plane_contains_the_kept_part() {
        let m = cube_mesh(DVec3::splat(-1.0), 2.0);
        let plane = ClipPlane::new(DVec3::new(1.0, 2.0, -0.5), 0.3, Keep::Above).unwrap();
        let cutter = plane.half_space_box(&m);
        assert!(cutter.mesh.validity().is_solid());
        let n = plane.normal.vec();
        // Every cube corner on the kept side is inside the box's slab along the normal.
        let bb = cutter.mesh.bbox();
        for p in &m.positions {
            if n.dot(*p) > 0.3 {
                assert!(bb.min.cmple(*p).all() && bb.max.cmpge(*p).all());
            }
        }
    }

    #[test]
    fn clip_without_crossing_skips_the_kernel() {
        let mut m = cube_mesh(DVec3::ZERO, 1.0);
        m.materials.insert(SourceTag(3), Material::default());
        let keep_all = ClipPlane::new(DVec3::Y, 1.0, Keep::Below).unwrap();
        assert_eq!(keep_all.apply(&m).unwrap(), m);
        let drop_all = ClipPlane::new(DVec3::Y, 1.0, Keep::Above).unwrap();
        let out = drop_all.apply(&m).unwrap();
        assert!(out.is_empty());
        assert_eq!(out.materials, m.materials);
    }
}
