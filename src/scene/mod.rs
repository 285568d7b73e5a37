//! The scene: CSG tree, lights, cameras. Camera and light types are defined here and read by the
//! renderer. OWNER (camera, light): render helper.

mod camera;
mod light;

pub use camera::{Camera, CameraError, Projection, ViewPreset};
pub use light::{Light, LightError, LightKind};
