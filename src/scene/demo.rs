//! The built-in demo scene: a goblet (explicit profile), a chess pawn (preset), and a composite
//! (a 2D-composed body minus a sphere, clipped in half to show the cut).

use std::path::Path;

use super::{Scene, SceneError};

/// The demo scene file, embedded in the binary.
pub const DEMO_JSON: &str = include_str!("../../fixtures/scenes/demo.json");

/// The demo scene, parsed (it has no imports, so no base directory is needed).
pub fn demo_scene() -> Result<Scene, SceneError> {
    Scene::from_json_str(DEMO_JSON, Path::new("."))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boolean::Op;
    use crate::scene::NodeKind;

    #[test]
    fn demo_scene_has_goblet_pawn_and_clipped_difference() {
        let scene = demo_scene().unwrap();
        let names: Vec<&str> = scene.nodes.iter().map(|n| n.name.as_str()).collect();
        assert_eq!(names, ["goblet", "pawn", "cut block"]);
        let cut = &scene.nodes[2];
        assert!(cut.clip.is_some());
        assert!(matches!(&cut.kind, NodeKind::Composite(c) if c.op == Op::Difference && c.children.len() == 2));
    }
}
