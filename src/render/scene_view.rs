//! Rendering an evaluated scene: its visible top-level meshes, its active (or a named) camera and
//! its light. Shared by `lathe render`, `lathe demo` and the editor so all three show the same view.

use glam::DVec3;

use super::{items_bounds, render, Frame, RenderError, RenderItem, Settings};
use crate::scene::{Camera, Evaluation, Scene};

/// The camera to use: the scene's camera `name` if given (`None` when the scene has no such
/// camera), else the scene's active camera, else a default perspective view from the front right
/// framing everything visible.
pub fn scene_camera(scene: &Scene, name: Option<&str>, items: &[RenderItem], aspect: f64) -> Option<Camera> {
    if let Some(name) = name {
        return scene.cameras.iter().find(|c| c.name == name).cloned();
    }
    if let Some(c) = scene.camera() {
        return Some(c.clone());
    }
    let mut camera = Camera::perspective("default", DVec3::new(0.6, 0.45, 1.0), DVec3::ZERO, 35.0);
    camera.frame(&items_bounds(items), aspect);
    Some(camera)
}

/// Render items for every visible top-level node of `evaluation`.
pub fn scene_items(evaluation: &Evaluation) -> Result<Vec<RenderItem>, RenderError> {
    evaluation
        .nodes
        .iter()
        .enumerate()
        .map(|(item, n)| RenderItem::new(&n.mesh).map_err(|source| RenderError::Mesh { item, source }))
        .collect()
}

/// Renders an evaluated scene with `settings` through camera `camera` (the choice of
/// [`scene_camera`]; an unknown name is an error listing the scene's cameras).
pub fn render_scene(
    scene: &Scene,
    evaluation: &Evaluation,
    camera: Option<&str>,
    settings: &Settings,
) -> Result<Frame, RenderError> {
    let items = scene_items(evaluation)?;
    let aspect = settings.width as f64 / settings.height.max(1) as f64;
    let camera = scene_camera(scene, camera, &items, aspect).ok_or_else(|| RenderError::UnknownCamera {
        name: camera.unwrap_or_default().to_string(),
        known: scene.cameras.iter().map(|c| c.name.clone()).collect(),
    })?;
    let light = scene.light.clone().unwrap_or_default();
    render(&items, &camera, &light, settings)
}
