//! Cameras. OWNER: render helper — fill in.

/// A camera.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Camera {}
