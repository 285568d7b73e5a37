//! Errors of the mesh layer.

/// A mesh that cannot be used at all: broken indices or numbers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle} uses vertex {index}, but the mesh has only {vertices} vertices")]
    IndexOutOfRange {
        /// Triangle index.
        triangle: usize,
        /// The bad vertex index.
        index: u32,
        /// Number of vertices.
        vertices: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate {position:?}")]
    NonFinite {
        /// Vertex index.
        vertex: usize,
        /// Its coordinates.
        position: [f64; 3],
    },
    /// The tag list does not match the triangle list.
    #[error("the mesh has {triangles} triangles but {tags} source tags")]
    TagCount {
        /// Number of tags.
        tags: usize,
        /// Number of triangles.
        triangles: usize,
    },
    /// The normal-index list does not match the triangle list.
    #[error("the mesh has {triangles} triangles but {normals} normal triples")]
    NormalCount {
        /// Number of normal triples.
        normals: usize,
        /// Number of triangles.
        triangles: usize,
    },
    /// A triangle refers to a normal that does not exist.
    #[error("triangle {triangle} uses normal {index}, but the mesh has only {normals} normals")]
    NormalIndexOutOfRange {
        /// Triangle index.
        triangle: usize,
        /// The bad normal index.
        index: u32,
        /// Number of normals.
        normals: usize,
    },
    /// More vertices than a `u32` index can address.
    #[error("the mesh has {vertices} vertices; at most 4294967295 are supported")]
    TooManyVertices {
        /// Number of vertices.
        vertices: usize,
    },
}
