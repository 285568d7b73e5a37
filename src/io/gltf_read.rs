//! glTF reader (placeholder while writing).
use super::IoError;
use crate::mesh::Mesh;
use std::path::Path;
/// Reads glTF.
pub fn read_gltf_bytes(_bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>), IoError> {
    Err(super::error::unsupported(path, super::Place::File, "todo"))
}
