//! The edits the viewport and the canvas panels make (moves, light, cameras, profiles, node
//! fields), as [`EditorState`] methods so they are testable without a window. Each checks its
//! input, explains a refusal in `notice`, and goes through `commit` (drags pass a coalescing key,
//! so one drag is one undo step).

use glam::DVec3;
use lathe::profile::Profile;
use lathe::scene::{BodySource, Camera, Light, Node, NodeKind};

use crate::handles::moved;
use crate::state::{EditorState, Notice};

impl EditorState {
    fn refuse(&mut self, why: String) -> bool {
        self.notice = Some(Notice::Error(why));
        false
    }

    /// Moves the node at `path` by `delta` in world space.
    pub fn move_node(&mut self, path: &[usize], delta: DVec3, key: Option<&str>) -> bool {
        match moved(&self.scene, path, delta) {
            Some(s) => self.commit(s, key),
            None => self.refuse(format!("cannot move node {path:?}: it does not exist or its parent is degenerate")),
        }
    }

    /// Replaces the node at `path` by `node` (the properties panel's drags and toggles).
    pub fn set_node(&mut self, path: &[usize], node: Node, key: Option<&str>) -> bool {
        let mut s = self.scene.clone();
        match s.node_mut(path) {
            Some(slot) => {
                *slot = node;
                self.commit(s, key)
            }
            None => self.refuse(format!("node {path:?} does not exist")),
        }
    }

    /// Sets the scene's light; a light with non-finite, negative or zero-direction values is refused.
    pub fn set_light(&mut self, light: Light, key: Option<&str>) -> bool {
        if let Err(e) = light.check() {
            return self.refuse(format!("light refused: {e}"));
        }
        if self.scene.light.as_ref() == Some(&light) {
            return true;
        }
        let mut s = self.scene.clone();
        s.light = Some(light);
        self.commit(s, key)
    }

    /// Adds `camera` under a fresh name (its own if unused) and makes it the active camera.
    pub fn add_camera(&mut self, mut camera: Camera) -> bool {
        if let Err(e) = camera.check() {
            return self.refuse(format!("camera refused: {e}"));
        }
        let base = if camera.name.trim().is_empty() { "camera".to_string() } else { camera.name.clone() };
        let mut name = base.clone();
        let mut i = 2;
        while self.scene.cameras.iter().any(|c| c.name == name) {
            name = format!("{base} {i}");
            i += 1;
        }
        camera.name = name.clone();
        let mut s = self.scene.clone();
        s.cameras.push(camera);
        s.active_camera = Some(name);
        self.commit(s, None)
    }

    /// Makes the camera `name` the active one.
    pub fn activate_camera(&mut self, name: &str) -> bool {
        if !self.scene.cameras.iter().any(|c| c.name == name) {
            return self.refuse(format!("there is no camera named {name:?}"));
        }
        if self.scene.active_camera.as_deref() == Some(name) {
            return true;
        }
        let mut s = self.scene.clone();
        s.active_camera = Some(name.to_string());
        self.commit(s, None)
    }

    /// Renames camera `old` to `new`; an empty or already used name is refused.
    pub fn rename_camera(&mut self, old: &str, new: &str) -> bool {
        let new = new.trim();
        if new.is_empty() {
            return self.refuse("a camera name cannot be empty".into());
        }
        if new == old {
            return true;
        }
        if self.scene.cameras.iter().any(|c| c.name == new) {
            return self.refuse(format!("there is already a camera named {new:?}"));
        }
        let mut s = self.scene.clone();
        let Some(c) = s.cameras.iter_mut().find(|c| c.name == old) else {
            return self.refuse(format!("there is no camera named {old:?}"));
        };
        c.name = new.to_string();
        if s.active_camera.as_deref() == Some(old) {
            s.active_camera = Some(new.to_string());
        }
        self.commit(s, None)
    }

    /// Replaces the pose and projection of camera `name` by `view`'s (keeping its name).
    pub fn update_camera(&mut self, name: &str, view: &Camera) -> bool {
        let mut s = self.scene.clone();
        let Some(c) = s.cameras.iter_mut().find(|c| c.name == name) else {
            return self.refuse(format!("there is no camera named {name:?}"));
        };
        *c = Camera { name: name.to_string(), ..view.clone() };
        self.commit(s, None)
    }

    /// Deletes camera `name`; if it was active, the first remaining camera becomes active.
    pub fn delete_camera(&mut self, name: &str) -> bool {
        let mut s = self.scene.clone();
        let before = s.cameras.len();
        s.cameras.retain(|c| c.name != name);
        if s.cameras.len() == before {
            return self.refuse(format!("there is no camera named {name:?}"));
        }
        if s.active_camera.as_deref() == Some(name) {
            s.active_camera = s.cameras.first().map(|c| c.name.clone());
        }
        self.commit(s, None)
    }

    /// Gives the body at `path` the profile `profile` (a preset body becomes a custom profile, as
    /// "apply" does in other modelers). An invalid profile is refused with the profile module's
    /// reason and the scene is left as it was.
    pub fn set_profile(&mut self, path: &[usize], profile: Profile, key: Option<&str>) -> bool {
        if let Err(e) = profile.validate() {
            return self.refuse(format!("profile refused: {e}"));
        }
        let mut s = self.scene.clone();
        let Some(Node { kind: NodeKind::Body(body), .. }) = s.node_mut(path) else {
            return self.refuse(format!("node {path:?} is not a body of revolution"));
        };
        if matches!(&body.source, BodySource::Profile(p) if *p == profile) {
            return true;
        }
        body.source = BodySource::Profile(profile);
        self.commit(s, key)
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use lathe::profile::ProfilePoint;
    use lathe::Scene;

    fn one_cylinder() -> EditorState {
        let mut s = EditorState::new(Scene::default(), Path::new("."));
        assert!(s.add_preset("cylinder"));
        // An edit superseded while it evaluates joins the next one's undo step: let this one land.
        s.wait_for_evaluation();
        s
    }

    #[test]
    fn cameras_add_rename_and_delete_with_refusals() {
        let mut s = one_cylinder();
        assert!(s.add_camera(Camera::default()) && s.add_camera(Camera::default()));
        assert_eq!(s.scene.cameras.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(), ["camera", "camera 2"]);
        assert_eq!(s.scene.active_camera.as_deref(), Some("camera 2"));
        assert!(!s.rename_camera("camera 2", "camera"));
        assert!(matches!(&s.notice, Some(Notice::Error(m)) if m.contains("already")));
        assert!(!s.rename_camera("camera 2", "  "));
        assert!(s.rename_camera("camera 2", "close-up"));
        assert_eq!(s.scene.active_camera.as_deref(), Some("close-up"));
        assert!(s.delete_camera("close-up"));
        assert_eq!(s.scene.active_camera.as_deref(), Some("camera"));
        assert!(!s.delete_camera("close-up"));
        let bad = Camera { position: DVec3::ZERO, target: DVec3::ZERO, ..Camera::default() };
        assert!(!s.add_camera(bad));
    }

    #[test]
    fn a_bad_light_is_refused_and_a_good_one_is_one_undo_step() {
        let mut s = one_cylinder();
        let before = s.scene.clone();
        assert!(!s.set_light(Light::directional(DVec3::ZERO), None));
        assert!(matches!(&s.notice, Some(Notice::Error(m)) if m.contains("zero direction")));
        assert!(s.set_light(Light::point(DVec3::new(1.0, 5.0, 1.0)), Some("drag 1")));
        assert!(s.set_light(Light::point(DVec3::new(2.0, 5.0, 1.0)), Some("drag 1")));
        s.wait_for_evaluation();
        assert!(s.undo());
        assert_eq!(s.scene, before);
    }

    #[test]
    fn a_self_crossing_profile_is_refused_and_a_good_one_replaces_the_preset() {
        let mut s = one_cylinder();
        let bow = Profile::open(vec![
            ProfilePoint::sharp(0.0, 0.0),
            ProfilePoint::sharp(1.0, 0.0),
            ProfilePoint::sharp(0.2, 1.0),
            ProfilePoint::sharp(1.0, 1.0),
            ProfilePoint::sharp(0.5, -0.5),
            ProfilePoint::sharp(0.0, 1.5),
        ]);
        let before = s.scene.clone();
        assert!(!s.set_profile(&[0], bow, None));
        assert!(matches!(&s.notice, Some(Notice::Error(m)) if m.starts_with("profile refused")), "{:?}", s.notice);
        assert_eq!(s.scene, before);
        let cone = Profile::open(vec![
            ProfilePoint::sharp(0.0, 0.0),
            ProfilePoint::sharp(1.0, 0.0),
            ProfilePoint::sharp(0.0, 2.0),
        ]);
        assert!(s.set_profile(&[0], cone.clone(), None));
        let Some(Node { kind: NodeKind::Body(b), .. }) = s.scene.node(&[0]) else { panic!("no body") };
        assert_eq!(b.source, BodySource::Profile(cone));
    }

    #[test]
    fn move_node_moves_by_the_world_delta() {
        let mut s = one_cylinder();
        assert!(s.move_node(&[0], DVec3::new(0.0, 1.5, 0.0), Some("m")));
        assert_eq!(s.scene.nodes[0].transform.translate, [0.0, 1.5, 0.0]);
        assert!(!s.move_node(&[3], DVec3::X, None));
    }
}
