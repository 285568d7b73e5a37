//! Errors of the renderer.

use std::path::PathBuf;

use crate::mesh::MeshError;
use crate::scene::{CameraError, LightError};

/// Why a frame could not be rendered or written.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The image has a zero side or is larger than the renderer supports.
    #[error("cannot render a {width}x{height} image: each side must be 1 to {max} pixels, {max_pixels} pixels in all")]
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Largest supported side.
        max: u32,
        /// Largest supported pixel count.
        max_pixels: u64,
    },
    /// The shadow map size is zero or too large.
    #[error("shadow map size {size} is out of range 16..={max}")]
    BadShadowMapSize {
        /// Requested size.
        size: u32,
        /// Largest supported size.
        max: u32,
    },
    /// A setting is NaN, infinite or out of its range.
    #[error("render setting '{name}' has the unusable value {value}")]
    BadSetting {
        /// Name of the setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The camera cannot produce a view.
    #[error(transparent)]
    Camera(#[from] CameraError),
    /// The light cannot be used.
    #[error(transparent)]
    Light(#[from] LightError),
    /// A mesh has broken indices or non-finite coordinates.
    #[error("render item {item}: {source}")]
    Mesh {
        /// Index of the offending item.
        item: usize,
        /// What is wrong with its mesh.
        source: MeshError,
    },
    /// A hand-built [`super::RenderMesh`] whose arrays disagree in length.
    #[error(
        "render item {item}: {vertices} positions but {normals} normals, {triangles} triangles but {colors} colour indices"
    )]
    InconsistentMesh {
        /// Index of the offending item.
        item: usize,
        /// Number of positions.
        vertices: usize,
        /// Number of normals.
        normals: usize,
        /// Number of triangles.
        triangles: usize,
        /// Number of per-triangle colour indices.
        colors: usize,
    },
    /// A render item's transform is not finite or not invertible.
    #[error("render item {item} has a non-finite or singular transform")]
    BadTransform {
        /// Index of the offending item.
        item: usize,
    },
    /// The mesh has more vertices or triangles than the renderer indexes (2^31).
    #[error("a mesh with {count} corners is too large to render")]
    TooLarge {
        /// Number of triangle corners.
        count: usize,
    },
    /// A camera was asked for by a name the scene does not have.
    #[error("the scene has no camera named '{name}'; its cameras are: {}", if known.is_empty() { "(none)".to_string() } else { known.join(", ") })]
    UnknownCamera {
        /// The name asked for.
        name: String,
        /// The scene's camera names.
        known: Vec<String>,
    },
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
    /// Writing the image file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}
