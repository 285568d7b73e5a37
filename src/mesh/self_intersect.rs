//! Exact self-intersection check. OWNER: harness helper — fill in.

use super::Mesh;

/// Two triangles of one mesh that intersect other than along their shared edge or vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SelfIntersection {
    /// First triangle index.
    pub a: usize,
    /// Second triangle index.
    pub b: usize,
}

/// All (or, with `limit`, the first `limit`) pairs of triangles that intersect improperly.
pub fn self_intersections(mesh: &Mesh, limit: Option<usize>) -> Vec<SelfIntersection> {
    let _ = (mesh, limit);
    Vec::new()
}
