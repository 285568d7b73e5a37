//! The editor's state and every edit as a method, independent of any window: the scene, the
//! selection, undo history, the current evaluation, files and messages. The UI only calls these.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use lathe::io::{write_mesh, ExportOptions};
use lathe::scene::{demo_scene, Color, Evaluation, Evaluator};
use lathe::{Op, Scene};

use crate::edit::{self, NodePath};
use crate::history::History;
use crate::props::PropsForm;

/// A message for the user.
#[derive(Clone, Debug, PartialEq)]
pub enum Notice {
    /// Something was refused or failed.
    Error(String),
    /// Something worked (a save, an export).
    Info(String),
}

/// Everything the editor knows apart from widgets and textures.
pub struct EditorState {
    /// The scene being edited (always one that evaluated successfully, except right after a failed open of a file that was kept).
    pub scene: Scene,
    /// Selected nodes, in the order they were selected.
    pub selection: Vec<NodePath>,
    /// The current scene's evaluation.
    pub evaluation: Option<Arc<Evaluation>>,
    /// Bumped on every change of `evaluation`, so the viewport knows to redraw.
    pub revision: u64,
    /// Milliseconds the last evaluation took.
    pub eval_ms: f64,
    /// Path text of the scene file (save / open).
    pub file_path: String,
    /// Path text of the GLB export.
    pub export_path: String,
    /// Where autosave writes.
    pub recovery_path: PathBuf,
    /// Unsaved changes since the last save or open.
    pub dirty: bool,
    /// Changes not yet written by autosave.
    autosave_pending: bool,
    /// The last message.
    pub notice: Option<Notice>,
    /// The properties form of the first selected node.
    pub props: PropsForm,
    history: History,
    evaluator: Evaluator,
    base_dir: PathBuf,
}

impl Default for EditorState {
    fn default() -> Self {
        EditorState::demo()
    }
}

impl EditorState {
    /// An editor on `scene` (imports resolve against `base_dir`); an evaluation error is shown, not raised.
    pub fn new(scene: Scene, base_dir: &Path) -> EditorState {
        let mut s = EditorState {
            scene: Scene::default(),
            selection: Vec::new(),
            evaluation: None,
            revision: 0,
            eval_ms: 0.0,
            file_path: "scene.json".into(),
            export_path: "scene.glb".into(),
            recovery_path: std::env::temp_dir().join("lathe-ui-recovery.json"),
            dirty: false,
            autosave_pending: false,
            notice: None,
            props: PropsForm::default(),
            history: History::default(),
            evaluator: Evaluator::new(),
            base_dir: base_dir.to_path_buf(),
        };
        match s.evaluate(&scene) {
            Ok(e) => s.evaluation = Some(Arc::new(e)),
            Err(e) => s.notice = Some(Notice::Error(e)),
        }
        s.scene = scene;
        s
    }

    /// An editor on the embedded demo scene.
    pub fn demo() -> EditorState {
        match demo_scene() {
            Ok(scene) => EditorState::new(scene, Path::new(".")),
            Err(e) => {
                let mut s = EditorState::new(Scene::default(), Path::new("."));
                s.notice = Some(Notice::Error(format!("the demo scene did not load: {e}")));
                s
            }
        }
    }

    fn evaluate(&mut self, scene: &Scene) -> Result<Evaluation, String> {
        let start = Instant::now();
        let result = self.evaluator.evaluate(scene, &self.base_dir).map_err(|e| e.to_string());
        self.eval_ms = start.elapsed().as_secs_f64() * 1e3;
        result
    }

    /// Makes `scene` current if it evaluates, recording the old one for undo (edits with the same
    /// `key` coalesce); otherwise keeps the old scene and shows why. Returns whether it applied.
    pub fn commit(&mut self, scene: Scene, key: Option<&str>) -> bool {
        match self.evaluate(&scene) {
            Ok(e) => {
                let before = std::mem::replace(&mut self.scene, scene);
                self.history.record(before, key);
                self.set_evaluation(e);
                self.dirty = true;
                self.autosave_pending = true;
                self.notice = None;
                true
            }
            Err(e) => {
                self.notice = Some(Notice::Error(format!("edit refused: {e}")));
                false
            }
        }
    }

    fn set_evaluation(&mut self, e: Evaluation) {
        self.evaluation = Some(Arc::new(e));
        self.revision += 1;
        self.selection.retain(|p| self.scene.node(p).is_some());
        self.reload_props();
    }

    fn try_edit(&mut self, result: Result<(Scene, Option<NodePath>), String>) -> bool {
        match result {
            Ok((scene, select)) => {
                let ok = self.commit(scene, None);
                if ok {
                    if let Some(p) = select {
                        self.selection = vec![p];
                        self.reload_props();
                    }
                }
                ok
            }
            Err(e) => {
                self.notice = Some(Notice::Error(e));
                false
            }
        }
    }

    /// Adds a body of preset `name` at the root and selects it.
    pub fn add_preset(&mut self, name: &str) -> bool {
        let r = edit::add_preset(&self.scene, name).map(|(s, p)| (s, Some(p)));
        self.try_edit(r)
    }

    /// Deletes the selected nodes.
    pub fn delete_selected(&mut self) -> bool {
        let r = edit::delete(&self.scene, &self.selection).map(|s| (s, None));
        let ok = self.try_edit(r);
        if ok {
            self.selection.clear();
            self.reload_props();
        }
        ok
    }

    /// Duplicates the first selected node and selects the copy.
    pub fn duplicate_selected(&mut self) -> bool {
        let first = self.selection.first().cloned().unwrap_or_default();
        let r = edit::duplicate(&self.scene, &first).map(|(s, p)| (s, Some(p)));
        self.try_edit(r)
    }

    /// Replaces the selected siblings by a composite `op` of them and selects it.
    pub fn group_selected(&mut self, op: Op) -> bool {
        let r = edit::group(&self.scene, &self.selection, op).map(|(s, p)| (s, Some(p)));
        self.try_edit(r)
    }

    /// Hides or shows the node at `path`.
    pub fn toggle_visible(&mut self, path: &[usize]) -> bool {
        let r = edit::toggle_visible(&self.scene, path).map(|s| (s, None));
        self.try_edit(r)
    }

    /// Selects `path` alone, or adds/removes it when `additive`.
    pub fn select(&mut self, path: NodePath, additive: bool) {
        if additive {
            if let Some(i) = self.selection.iter().position(|p| *p == path) {
                self.selection.remove(i);
            } else {
                self.selection.push(path);
            }
        } else {
            self.selection = vec![path];
        }
        self.history.seal();
        self.reload_props();
    }

    /// Loads the properties form from the first selected node.
    pub fn reload_props(&mut self) {
        self.props = match self.selection.first().and_then(|p| self.scene.node(p)) {
            Some(node) => PropsForm::from_node(node),
            None => PropsForm::default(),
        };
    }

    /// Applies the properties form to the first selected node; bad values are refused with reasons in `props.errors`.
    pub fn apply_props(&mut self) -> bool {
        let Some(path) = self.selection.first().cloned() else {
            self.props.errors = vec!["select a node first".into()];
            return false;
        };
        let Some(node) = self.scene.node(&path) else {
            return false;
        };
        match self.props.apply(node) {
            Ok(new_node) => {
                if &new_node == node {
                    return true;
                }
                let mut scene = self.scene.clone();
                if let Some(slot) = scene.node_mut(&path) {
                    *slot = new_node;
                }
                self.history.seal();
                let ok = self.commit(scene, None);
                if !ok {
                    let reason = match &self.notice {
                        Some(Notice::Error(e)) => e.clone(),
                        _ => "the scene did not evaluate".into(),
                    };
                    self.props.errors = vec![reason];
                }
                ok
            }
            Err(errors) => {
                self.props.errors = errors;
                false
            }
        }
    }

    /// Sets the colour of the selected nodes (a drag of the picker is one undo step).
    pub fn set_color(&mut self, rgba: [f32; 4]) -> bool {
        let Some(color) = Color::new(rgba) else {
            self.notice = Some(Notice::Error(format!("colour {rgba:?} has a channel outside [0, 1]")));
            return false;
        };
        let mut scene = self.scene.clone();
        for p in &self.selection {
            if let Some(n) = scene.node_mut(p) {
                n.color = Some(color);
            }
        }
        let key = format!("colour {:?}", self.selection);
        self.commit(scene, Some(&key))
    }

    /// Goes back one edit.
    pub fn undo(&mut self) -> bool {
        let mut scene = self.scene.clone();
        self.history.undo(&mut scene) && self.restore(scene)
    }

    /// Goes forward one undone edit.
    pub fn redo(&mut self) -> bool {
        let mut scene = self.scene.clone();
        self.history.redo(&mut scene) && self.restore(scene)
    }

    fn restore(&mut self, scene: Scene) -> bool {
        let result = self.evaluate(&scene);
        self.scene = scene;
        self.dirty = true;
        self.autosave_pending = true;
        match result {
            Ok(e) => {
                self.set_evaluation(e);
                self.notice = None;
                true
            }
            Err(e) => {
                self.notice = Some(Notice::Error(e));
                self.evaluation = None;
                self.revision += 1;
                false
            }
        }
    }

    /// Whether undo / redo have something to do.
    pub fn can_undo_redo(&self) -> (bool, bool) {
        (self.history.can_undo(), self.history.can_redo())
    }

    /// Saves the scene to `file_path` (atomically).
    pub fn save(&mut self) -> bool {
        let path = PathBuf::from(self.file_path.trim());
        match self.scene.save(&path) {
            Ok(()) => {
                self.dirty = false;
                self.notice = Some(Notice::Info(format!("saved {}", path.display())));
                true
            }
            Err(e) => {
                self.notice = Some(Notice::Error(format!("save failed: {e}")));
                false
            }
        }
    }

    /// Opens the scene file at `file_path`, replacing the current scene and its history; a broken
    /// or failing file is reported and the current scene stays.
    pub fn open(&mut self) -> bool {
        let path = PathBuf::from(self.file_path.trim());
        let scene = match Scene::load(&path) {
            Ok(s) => s,
            Err(e) => {
                self.notice = Some(Notice::Error(format!("open failed: {e}")));
                return false;
            }
        };
        let old_base = std::mem::replace(&mut self.base_dir, Scene::base_dir_of(&path));
        match self.evaluate(&scene) {
            Ok(e) => {
                self.scene = scene;
                self.history.clear();
                self.selection.clear();
                self.set_evaluation(e);
                self.dirty = false;
                self.autosave_pending = false;
                self.notice = Some(Notice::Info(format!("opened {}", path.display())));
                true
            }
            Err(e) => {
                self.base_dir = old_base;
                self.notice = Some(Notice::Error(format!("open failed: {} does not evaluate: {e}", path.display())));
                false
            }
        }
    }

    /// Exports every visible top-level mesh, merged, to `export_path` as GLB.
    pub fn export_glb(&mut self) -> bool {
        let mut path = PathBuf::from(self.export_path.trim());
        if path.extension().is_none_or(|e| !e.eq_ignore_ascii_case("glb")) {
            path.set_extension("glb");
        }
        let Some(eval) = &self.evaluation else {
            self.notice = Some(Notice::Error("nothing to export: the scene did not evaluate".into()));
            return false;
        };
        match write_mesh(&path, &eval.merged, &ExportOptions::default()) {
            Ok(_) => {
                self.notice = Some(Notice::Info(format!("exported {}", path.display())));
                true
            }
            Err(e) => {
                self.notice = Some(Notice::Error(format!("export failed: {e}")));
                false
            }
        }
    }

    /// Writes the scene to the recovery file if it changed since the last autosave.
    pub fn autosave(&mut self) -> Result<bool, String> {
        if !self.autosave_pending {
            return Ok(false);
        }
        self.scene.save(&self.recovery_path).map_err(|e| format!("autosave failed: {e}"))?;
        self.autosave_pending = false;
        Ok(true)
    }

    /// The window title: file name and a `*` when there are unsaved changes.
    pub fn title(&self) -> String {
        let name = Path::new(self.file_path.trim()).file_name().map(|n| n.to_string_lossy().into_owned());
        format!("lathe — {}{}", name.unwrap_or_else(|| "untitled".into()), if self.dirty { " *" } else { "" })
    }

    /// Status line: triangles, validity of the result, evaluation time.
    pub fn status(&self) -> String {
        let Some(e) = &self.evaluation else {
            return "no result".into();
        };
        let v = e.merged.validity();
        let solid = if e.merged.triangles.is_empty() {
            "empty".to_string()
        } else if v.is_solid() {
            format!("valid solid, genus {}", v.genus.map_or("?".into(), |g| g.to_string()))
        } else {
            format!(
                "NOT a solid ({} boundary, {} non-manifold, {} misoriented edges)",
                v.boundary_edges, v.nonmanifold_edges, v.misoriented_edges
            )
        };
        let warn = if e.warnings.is_empty() { String::new() } else { format!(" · {}", e.warnings.join("; ")) };
        format!("{} triangles · {solid} · eval {:.1} ms{warn}", e.merged.triangles.len(), self.eval_ms)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn empty() -> EditorState {
        EditorState::new(Scene::default(), Path::new("."))
    }

    #[test]
    fn difference_of_cylinder_and_sphere_is_a_valid_solid() {
        let mut s = empty();
        assert!(s.add_preset("cylinder") && s.add_preset("sphere"));
        s.select(vec![0], false);
        s.select(vec![1], true);
        assert!(s.group_selected(Op::Difference), "{:?}", s.notice);
        assert_eq!(s.scene.nodes.len(), 1);
        let e = s.evaluation.clone().unwrap();
        assert!(e.merged.validity().is_solid() && !e.merged.triangles.is_empty());
        assert!(s.status().contains("valid solid"), "{}", s.status());
    }

    #[test]
    fn undo_and_redo_restore_scenes_exactly() {
        let mut s = empty();
        s.add_preset("cone");
        let after_add = s.scene.clone();
        s.props.fields.width = "3".into();
        assert!(s.apply_props());
        let after_width = s.scene.clone();
        assert_ne!(after_add, after_width);
        assert!(s.undo());
        assert_eq!(s.scene, after_add);
        assert!(s.redo());
        assert_eq!(s.scene, after_width);
        assert!(s.undo() && s.undo());
        assert_eq!(s.scene, Scene::default());
        assert!(!s.undo());
    }

    #[test]
    fn a_broken_file_is_reported_and_the_scene_kept() {
        let dir = std::env::temp_dir().join(format!("lathe-ui-state-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.json");
        std::fs::write(&bad, "{ \"version\": 1, \"nodes\": [ {").unwrap();
        let mut s = empty();
        s.add_preset("sphere");
        let before = s.scene.clone();
        s.file_path = bad.display().to_string();
        assert!(!s.open());
        assert!(matches!(&s.notice, Some(Notice::Error(m)) if m.contains("open failed")));
        assert_eq!(s.scene, before);
        let good = dir.join("good.json");
        s.file_path = good.display().to_string();
        assert!(s.save() && !s.dirty && !s.title().contains('*'));
        s.add_preset("cone");
        assert!(s.title().ends_with(" *"));
        assert!(s.open());
        assert_eq!(s.scene, before);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn autosave_writes_the_recovery_file_once_per_change() {
        let mut s = empty();
        s.recovery_path = std::env::temp_dir().join(format!("lathe-ui-recovery-test-{}.json", std::process::id()));
        assert_eq!(s.autosave(), Ok(false));
        s.add_preset("torus");
        assert_eq!(s.autosave(), Ok(true));
        assert_eq!(s.autosave(), Ok(false));
        assert_eq!(Scene::load(&s.recovery_path).unwrap(), s.scene);
        std::fs::remove_file(&s.recovery_path).ok();
    }

    #[test]
    fn export_glb_writes_the_merged_result() {
        let mut s = empty();
        s.add_preset("capsule");
        let path = std::env::temp_dir().join(format!("lathe-ui-export-{}.glb", std::process::id()));
        s.export_path = path.with_extension("").display().to_string();
        assert!(s.export_glb(), "{:?}", s.notice);
        let back = lathe::io::read_mesh(&path, &Default::default()).unwrap();
        let merged = &s.evaluation.as_ref().unwrap().merged;
        assert_eq!(back.mesh.triangles.len(), merged.triangles.len());
        std::fs::remove_file(&path).ok();
        s.export_path = "/nonexistent-dir-for-lathe-ui/x.glb".into();
        assert!(!s.export_glb());
        assert!(matches!(&s.notice, Some(Notice::Error(m)) if m.contains("export failed")));
    }

    #[test]
    fn a_colour_drag_is_one_undo_step() {
        let mut s = empty();
        s.add_preset("bowl");
        let before = s.scene.clone();
        assert!(s.set_color([1.0, 0.0, 0.0, 1.0]) && s.set_color([0.0, 1.0, 0.0, 1.0]));
        assert_eq!(s.scene.nodes[0].color.map(|c| c.rgba()), Some([0.0, 1.0, 0.0, 1.0]));
        assert!(!s.set_color([2.0, 0.0, 0.0, 1.0]));
        assert!(s.undo());
        assert_eq!(s.scene, before);
    }
}
