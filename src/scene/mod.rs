//! The scene: a CSG tree of bodies, imports and composites, one light, named cameras.
//!
//! - [`Node`]s (in `node.rs`) say *what* each solid is; [`Transform`] and [`ClipPlane`] where it is
//!   and how it is cut; colour and visibility rules are in `node.rs`'s docs.
//! - Scene files are JSON with `"version": 1` (`file.rs`); errors carry the JSON path and line.
//! - [`Evaluator`] (`eval.rs`) turns a scene into meshes, caching every node's mesh by a hash of
//!   everything that determines it.
//! - [`demo_scene`] is the built-in demo (`fixtures/scenes/demo.json`).
//!
//! Camera and light types come from the renderer's side (`camera.rs`, `light.rs`).

mod camera;
mod clip;
mod demo;
mod error;
mod eval;
mod file;
mod light;
mod locate;
mod node;
mod tags;
mod transform;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use camera::{Camera, CameraError, Projection, ViewPreset};
pub use clip::{ClipPlane, Keep, Normal};
pub use demo::{demo_scene, DEMO_JSON};
pub use error::{EvalError, SceneError};
pub use eval::{EvalControl, EvalProgress, EvalStats, Evaluation, Evaluator, TopLevelMesh};
pub use light::{Light, LightError, LightKind};
pub use node::{Body, BodySource, Color, Composite, Import, Node, NodeKind, PresetSpec, Segments, Sweep};
pub use tags::{leaf_of_tag, leaf_paths};
pub use transform::{Quaternion, Rotation, Scale, Transform};

/// The scene file format version this build reads and writes.
pub const SCENE_VERSION: u32 = 1;

/// The `version` field; only [`SCENE_VERSION`] is accepted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "u32", into = "u32")]
pub struct Version(u32);

impl Default for Version {
    fn default() -> Self {
        Version(SCENE_VERSION)
    }
}

impl TryFrom<u32> for Version {
    type Error = String;
    fn try_from(v: u32) -> Result<Self, Self::Error> {
        if v == SCENE_VERSION {
            Ok(Version(v))
        } else {
            Err(format!("scene file version {v} is not supported; this build reads version {SCENE_VERSION}"))
        }
    }
}

impl From<Version> for u32 {
    fn from(v: Version) -> u32 {
        v.0
    }
}

/// A whole scene.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// File format version (1).
    pub version: Version,
    /// The top-level nodes, each its own object in rendering and export.
    #[serde(default)]
    pub nodes: Vec<Node>,
    /// The light; `None` uses the renderer's default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub light: Option<Light>,
    /// The cameras, each with a unique name.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cameras: Vec<Camera>,
    /// The name of the camera in use (must name one of `cameras`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub active_camera: Option<String>,
}

impl Scene {
    /// Parses scene JSON; import paths are relative to `base_dir` and must exist.
    pub fn from_json_str(text: &str, base_dir: &Path) -> Result<Scene, SceneError> {
        file::parse(text, base_dir)
    }

    /// Loads a scene file (imports relative to its directory).
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        file::load(path)
    }

    /// The scene as pretty JSON.
    pub fn to_json_string(&self) -> String {
        // Every field serializes (numbers, strings, maps with string keys); NaN cannot occur
        // because all numbers come from JSON or validated constructors.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Saves atomically: a temporary file in the same directory, fsynced, renamed over `path`.
    pub fn save(&self, path: &Path) -> Result<(), SceneError> {
        let mut text = self.to_json_string();
        text.push('\n');
        file::save_text(&text, path)
    }

    /// The directory import paths of a scene file at `path` are relative to.
    pub fn base_dir_of(path: &Path) -> std::path::PathBuf {
        file::base_dir_of(path)
    }

    /// The node at `path`: indices into `nodes`, then into each composite's children.
    pub fn node(&self, path: &[usize]) -> Option<&Node> {
        let (first, rest) = path.split_first()?;
        rest.iter().try_fold(self.nodes.get(*first)?, |n, &i| n.children().get(i))
    }

    /// The node at `path`, mutably (see [`Scene::node`]).
    pub fn node_mut(&mut self, path: &[usize]) -> Option<&mut Node> {
        let (first, rest) = path.split_first()?;
        let mut node = self.nodes.get_mut(*first)?;
        for &i in rest {
            node = node.children_mut()?.get_mut(i)?;
        }
        Some(node)
    }

    /// The active camera, if one is named.
    pub fn camera(&self) -> Option<&Camera> {
        self.active_camera.as_ref().and_then(|n| self.cameras.iter().find(|c| &c.name == n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_node_paths_reach_nested_children() {
        let mut scene = demo_scene().unwrap();
        assert_eq!(scene.node(&[2, 1]).map(|n| n.name.as_str()), Some("cutter"));
        assert!(scene.node(&[2, 5]).is_none() && scene.node(&[0, 0]).is_none() && scene.node(&[]).is_none());
        if let Some(n) = scene.node_mut(&[2, 0]) {
            n.visible = false;
        }
        assert_eq!(scene.node(&[2, 0]).map(|n| n.visible), Some(false));
    }
}
