//! The editor's state and every edit as a method, independent of any window: the scene, the
//! selection, undo history, the current evaluation, files and messages. The UI only calls these.
//!
//! Evaluation runs off the UI thread ([`crate::worker`]). An edit shows in the panels at once
//! (`scene` is the edited scene) while `evaluation` still holds the last good result; the state
//! from before the first unevaluated change is kept as a checkpoint. When the evaluation succeeds
//! the checkpoint is dropped; when it fails or is cancelled, the checkpoint comes back whole
//! (scene, history, file, selection), so the scene is always either evaluated or on its way, and
//! undo history only ever holds scenes that evaluated. A newer edit supersedes a running one: the
//! two become one undo step, since the first never had a result of its own.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use lathe::render::{PreparedShadow, RenderItem};
use lathe::scene::{demo_scene, Color, EvalProgress, Evaluation};
use lathe::{Op, Scene, Validity};

use crate::edit::{self, NodePath};
use crate::files::Guarded;
use crate::history::History;
use crate::props::PropsForm;
use crate::recent::RecentFiles;
use crate::worker::{Evaluated, Finished, Worker};

/// A message for the user.
#[derive(Clone, Debug, PartialEq)]
pub enum Notice {
    /// Something was refused or failed.
    Error(String),
    /// Something worked (a save, an export).
    Info(String),
}

/// What kind of change is waiting for its evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PendingKind {
    /// A new scene that never evaluated.
    Edit,
    /// A scene from the undo history (it evaluated before; re-evaluation rarely fails).
    Known,
    /// A scene file just opened.
    Open,
}

/// The change being evaluated and what to say when it ends.
#[derive(Clone, Debug)]
pub(crate) struct Pending {
    pub(crate) kind: PendingKind,
    /// Put in front of the error when the evaluation fails, e.g. "edit refused".
    pub(crate) refusal: String,
    /// The notice on success (e.g. "opened x.json"); `None` clears an earlier error.
    pub(crate) success: Option<String>,
    /// Also show a refusal in the properties panel (the edit came from there).
    pub(crate) to_props: bool,
}

/// Everything a failed evaluation rolls back to.
#[derive(Clone, Debug)]
pub(crate) struct Checkpoint {
    scene: Scene,
    selection: Vec<NodePath>,
    history: History,
    base_dir: PathBuf,
    file_path: String,
    dirty: bool,
    autosave_pending: bool,
}

/// Everything the editor knows apart from widgets and textures.
pub struct EditorState {
    /// The scene being edited: the last one that evaluated, or an edit whose evaluation is running.
    pub scene: Scene,
    /// Selected nodes, in the order they were selected.
    pub selection: Vec<NodePath>,
    /// The evaluation of the last scene that evaluated (shown while a newer edit evaluates).
    pub evaluation: Option<Arc<Evaluation>>,
    /// `evaluation`'s top-level meshes prepared for the renderer (made on the worker thread), or
    /// why they could not be.
    pub render_items: Arc<Result<Vec<RenderItem>, String>>,
    /// The shadow map of `render_items` made on the worker, until the viewport adopts it.
    pub prepared_shadow: Option<PreparedShadow>,
    /// Validity of `evaluation`'s merged mesh (computed on the worker, shown in the status bar).
    pub validity: Option<Validity>,
    /// Bumped on every change of `evaluation`, so the viewport knows to redraw.
    pub revision: u64,
    /// Milliseconds the last evaluation took.
    pub eval_ms: f64,
    /// Path of the scene file (save / open); empty for an untitled scene.
    pub file_path: String,
    /// Path text of the last export (its extension picks the format).
    pub export_path: String,
    /// Where autosave writes.
    pub recovery_path: PathBuf,
    /// Unsaved changes since the last save or open.
    pub dirty: bool,
    /// Changes not yet written by autosave.
    pub(crate) autosave_pending: bool,
    /// The last message.
    pub notice: Option<Notice>,
    /// The properties form of the first selected node.
    pub props: PropsForm,
    /// Recently opened or saved scene files.
    pub recent: RecentFiles,
    /// The action waiting for the answer to "save the unsaved changes?", while that prompt is up.
    pub unsaved_prompt: Option<Guarded>,
    pub(crate) history: History,
    pub(crate) worker: Worker,
    pub(crate) base_dir: PathBuf,
    pub(crate) checkpoint: Option<Box<Checkpoint>>,
    pub(crate) pending: Option<Pending>,
    /// The running edit chain's first edit merged into the history's top step (same undo key),
    /// so undoing while it runs undoes that step as well.
    pub(crate) pending_continues: bool,
}

impl Default for EditorState {
    fn default() -> Self {
        EditorState::demo()
    }
}

impl EditorState {
    /// An editor on `scene` (imports resolve against `base_dir`), evaluated before this returns;
    /// an evaluation error is shown, not raised.
    pub fn new(scene: Scene, base_dir: &Path) -> EditorState {
        let mut s = EditorState {
            scene,
            selection: Vec::new(),
            evaluation: None,
            render_items: Arc::new(Ok(Vec::new())),
            prepared_shadow: None,
            validity: None,
            revision: 0,
            eval_ms: 0.0,
            file_path: String::new(),
            export_path: "scene.glb".into(),
            recovery_path: std::env::temp_dir().join("lathe-ui-recovery.json"),
            dirty: false,
            autosave_pending: false,
            notice: None,
            props: PropsForm::default(),
            recent: RecentFiles::in_memory(),
            unsaved_prompt: None,
            history: History::default(),
            worker: Worker::default(),
            base_dir: base_dir.to_path_buf(),
            checkpoint: None,
            pending: None,
            pending_continues: false,
        };
        s.worker.submit(s.scene.clone(), s.base_dir.clone());
        if let Some(f) = s.worker.wait() {
            s.eval_ms = f.ms;
            match f.result {
                Ok(e) => s.set_evaluation(e),
                Err(e) => s.notice = Some(Notice::Error(e)),
            }
        }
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

    /// The directory import paths are resolved against (the scene file's directory).
    pub fn base_dir(&self) -> &Path {
        &self.base_dir
    }

    fn snapshot(&self) -> Box<Checkpoint> {
        Box::new(Checkpoint {
            scene: self.scene.clone(),
            selection: self.selection.clone(),
            history: self.history.clone(),
            base_dir: self.base_dir.clone(),
            file_path: self.file_path.clone(),
            dirty: self.dirty,
            autosave_pending: self.autosave_pending,
        })
    }

    /// Keeps the current state as the one to return to, unless one is kept already (the current
    /// scene then has not evaluated, and the kept state is still the last good one).
    pub(crate) fn keep_checkpoint(&mut self) {
        if self.checkpoint.is_none() {
            self.checkpoint = Some(self.snapshot());
        }
    }

    /// Starts evaluating the current scene in the background, superseding any running evaluation.
    pub(crate) fn start_evaluation(&mut self, pending: Pending) {
        self.pending = Some(pending);
        self.worker.submit(self.scene.clone(), self.base_dir.clone());
    }

    /// Makes `scene` the edited scene and starts its evaluation; returns whether the edit was
    /// accepted, which it always is: the verdict comes with the evaluation (see
    /// [`poll_evaluation`](Self::poll_evaluation)), which either keeps the edit or refuses it,
    /// restoring the last good scene and showing why. The scene before the edit is recorded for
    /// undo (edits with the same `key` coalesce into one step).
    pub fn commit(&mut self, scene: Scene, key: Option<&str>) -> bool {
        if scene == self.scene {
            // Nothing changed (a drop where the node already is, a name typed again, a drag frame
            // that did not move): no evaluation and no undo step.
            return true;
        }
        let superseding_edit = matches!(&self.pending, Some(p) if p.kind == PendingKind::Edit);
        self.keep_checkpoint();
        if !superseding_edit {
            // The current scene evaluated (or comes from history): it is the state to undo to.
            self.pending_continues = self.history.continues(key);
            self.history.record(self.scene.clone(), key);
        }
        self.scene = scene;
        self.dirty = true;
        self.autosave_pending = true;
        self.notice = None;
        self.selection.retain(|p| self.scene.node(p).is_some());
        self.start_evaluation(Pending {
            kind: PendingKind::Edit,
            refusal: "edit refused".into(),
            success: None,
            to_props: false,
        });
        true
    }

    /// Whether an evaluation is running (its result not yet applied).
    pub fn is_evaluating(&self) -> bool {
        self.pending.is_some()
    }

    /// Progress of the running evaluation: nodes done, total, and the node being built.
    pub fn progress(&self) -> Option<EvalProgress> {
        self.pending.as_ref().and(self.worker.progress())
    }

    /// The user is moving the view: the running evaluation, if any, yields the CPU to the UI for
    /// the rest of it (see [`Worker::yield_to_ui`]).
    pub fn yield_to_ui(&self) {
        self.worker.yield_to_ui();
    }

    /// The running evaluation's threads (tests look at their priority).
    pub fn evaluation_threads(&self) -> Option<Arc<crate::priority::Threads>> {
        self.worker.running_threads()
    }

    /// Node meshes in the evaluator's cache, while no evaluation runs (`None` while one does):
    /// shows which nodes a cancelled evaluation finished building.
    pub fn cached_nodes(&self) -> Option<usize> {
        self.worker.cached_nodes()
    }

    /// Applies the running evaluation's result if it is ready (never blocks); true if it was.
    pub fn poll_evaluation(&mut self) -> bool {
        match self.worker.poll() {
            Some(f) => {
                self.finish(f);
                true
            }
            None => false,
        }
    }

    /// Blocks until the running evaluation, if any, has finished, and applies its result (tests
    /// use this; the UI polls instead).
    pub fn wait_for_evaluation(&mut self) {
        if let Some(f) = self.worker.wait() {
            self.finish(f);
        }
    }

    /// Cancels the running evaluation and goes back to the last scene that evaluated.
    pub fn cancel_evaluation(&mut self) -> bool {
        if self.pending.is_none() {
            return false;
        }
        self.worker.cancel();
        self.pending = None;
        self.rollback();
        self.notice = Some(Notice::Info("evaluation cancelled: back to the last evaluated scene".into()));
        true
    }

    /// The last scene that evaluated while an edit of it is still evaluating.
    pub(crate) fn checkpoint_scene(&self) -> Option<&Scene> {
        match (&self.pending, &self.checkpoint) {
            (Some(p), Some(c)) if p.kind == PendingKind::Edit => Some(&c.scene),
            _ => None,
        }
    }

    /// Records a save: of the current scene, or (`older`) of the checkpoint's scene, in which
    /// case the current edit stays unsaved but a rollback returns to a saved state.
    pub(crate) fn mark_saved(&mut self, older: bool) {
        if !older {
            self.dirty = false;
        }
        let file_path = self.file_path.clone();
        if let Some(c) = &mut self.checkpoint {
            c.file_path = file_path;
            if older {
                c.dirty = false;
            }
        }
    }

    /// Puts the checkpoint back (after a refused or cancelled change).
    fn rollback(&mut self) {
        if let Some(c) = self.checkpoint.take() {
            let c = *c;
            self.scene = c.scene;
            self.selection = c.selection;
            self.history = c.history;
            self.base_dir = c.base_dir;
            self.file_path = c.file_path;
            self.dirty = c.dirty;
            self.autosave_pending = c.autosave_pending;
        }
        self.selection.retain(|p| self.scene.node(p).is_some());
        self.reload_props();
    }

    fn finish(&mut self, f: Finished) {
        let Some(pending) = self.pending.take() else {
            return;
        };
        self.eval_ms = f.ms;
        match f.result {
            Ok(e) => {
                self.checkpoint = None;
                self.set_evaluation(e);
                self.notice = pending.success.map(Notice::Info);
            }
            Err(e) => {
                self.rollback();
                if pending.to_props {
                    self.props.errors = vec![e.clone()];
                }
                self.notice = Some(Notice::Error(format!("{}: {e}", pending.refusal)));
            }
        }
    }

    fn set_evaluation(&mut self, e: Evaluated) {
        self.evaluation = Some(Arc::new(e.evaluation));
        self.render_items = Arc::new(e.items);
        self.prepared_shadow = e.shadow;
        self.validity = Some(e.validity);
        self.revision += 1;
        self.selection.retain(|p| self.scene.node(p).is_some());
    }

    fn try_edit(&mut self, result: Result<(Scene, Option<NodePath>), String>) -> bool {
        match result {
            Ok((scene, select)) => {
                let ok = self.commit(scene, None);
                if let Some(p) = select {
                    self.selection = vec![p];
                }
                self.reload_props();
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

    /// Renames the node at `path` (refused, with the reason shown, when empty or taken).
    pub fn rename_node(&mut self, path: &[usize], name: &str) -> bool {
        let r = edit::rename(&self.scene, path, name).map(|s| (s, Some(path.to_vec())));
        self.try_edit(r)
    }

    /// Moves the node at `from` to `to` (drag and drop in the tree) and selects it there.
    pub fn move_node_to(&mut self, from: &[usize], to: &edit::Place) -> bool {
        let r = edit::move_to(&self.scene, from, to).map(|(s, p)| (s, Some(p)));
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
                self.props.errors.clear();
                if let Some(p) = &mut self.pending {
                    p.to_props = true;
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

    /// Goes back one edit. An edit still evaluating is simply dropped (it never had a result);
    /// otherwise the previous scene of the history comes back and is re-evaluated.
    pub fn undo(&mut self) -> bool {
        if matches!(&self.pending, Some(p) if p.kind == PendingKind::Edit) {
            self.worker.cancel();
            self.pending = None;
            self.rollback();
            self.notice = None;
            if !self.pending_continues {
                return true;
            }
            // The dropped edits continued the step on top of the history (the later frames of
            // a drag): the user undoes the whole step, so undo it too.
        }
        let mut scene = self.scene.clone();
        if !self.history.can_undo() {
            return false;
        }
        self.keep_checkpoint();
        self.history.undo(&mut scene);
        self.restore(scene, "undo failed")
    }

    /// Goes forward one undone edit.
    pub fn redo(&mut self) -> bool {
        if matches!(&self.pending, Some(p) if p.kind == PendingKind::Edit) || !self.history.can_redo() {
            return false;
        }
        let mut scene = self.scene.clone();
        self.keep_checkpoint();
        self.history.redo(&mut scene);
        self.restore(scene, "redo failed")
    }

    fn restore(&mut self, scene: Scene, refusal: &str) -> bool {
        self.scene = scene;
        self.dirty = true;
        self.autosave_pending = true;
        self.notice = None;
        self.selection.retain(|p| self.scene.node(p).is_some());
        self.reload_props();
        self.start_evaluation(Pending {
            kind: PendingKind::Known,
            refusal: refusal.into(),
            success: None,
            to_props: false,
        });
        true
    }

    /// Whether undo / redo have something to do.
    pub fn can_undo_redo(&self) -> (bool, bool) {
        if matches!(&self.pending, Some(p) if p.kind == PendingKind::Edit) {
            return (true, false);
        }
        (self.history.can_undo(), self.history.can_redo())
    }

    /// The window title: file name and a `*` when there are unsaved changes.
    pub fn title(&self) -> String {
        let name = Path::new(self.file_path.trim())
            .file_name()
            .filter(|_| !self.file_path.trim().is_empty())
            .map(|n| n.to_string_lossy().into_owned());
        format!("lathe — {}{}", name.unwrap_or_else(|| "untitled".into()), if self.dirty { " *" } else { "" })
    }

    /// Status line: triangles, validity of the result, evaluation time.
    pub fn status(&self) -> String {
        let Some(e) = &self.evaluation else {
            if self.is_evaluating() {
                return "evaluating…".into();
            }
            return "no result".into();
        };
        let solid = if e.merged.triangles.is_empty() {
            "empty".to_string()
        } else if let Some(v) = self.validity.as_ref().filter(|v| v.is_solid()) {
            format!("valid solid, genus {}", v.genus.map_or("?".into(), |g| g.to_string()))
        } else if let Some(v) = &self.validity {
            format!(
                "NOT a solid ({} boundary, {} non-manifold, {} misoriented edges)",
                v.boundary_edges, v.nonmanifold_edges, v.misoriented_edges
            )
        } else {
            "validity unknown".to_string()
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
    fn dropping_a_node_where_it_already_is_makes_no_undo_step() {
        let mut s = empty();
        assert!(s.add_preset("cylinder"));
        s.wait_for_evaluation();
        assert!(s.move_node_to(&[0], &edit::Place { parent: vec![], index: 0 }));
        assert!(!s.is_evaluating());
        // The one undo step is still the cylinder's addition.
        assert!(s.undo());
        s.wait_for_evaluation();
        assert!(s.scene.nodes.is_empty());
    }

    /// Runs `edit` on `s` and waits for its evaluation.
    fn done(s: &mut EditorState, edit: impl FnOnce(&mut EditorState) -> bool) -> bool {
        let accepted = edit(s);
        s.wait_for_evaluation();
        accepted
    }

    /// An OBJ file with one triangle: a valid mesh, but open, so booleans on it are refused.
    fn open_obj(name: &str) -> PathBuf {
        let file = std::env::temp_dir().join(format!("lathe-ui-open-{name}-{}.obj", std::process::id()));
        std::fs::write(&file, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        file
    }

    #[test]
    fn difference_of_cylinder_and_sphere_is_a_valid_solid() {
        let mut s = empty();
        assert!(done(&mut s, |s| s.add_preset("cylinder")) && done(&mut s, |s| s.add_preset("sphere")));
        s.select(vec![0], false);
        s.select(vec![1], true);
        assert!(done(&mut s, |s| s.group_selected(Op::Difference)), "{:?}", s.notice);
        assert_eq!(s.scene.nodes.len(), 1);
        let e = s.evaluation.clone().unwrap();
        assert!(e.merged.validity().is_solid() && !e.merged.triangles.is_empty());
        assert!(s.status().contains("valid solid"), "{}", s.status());
    }

    #[test]
    fn an_edit_shows_at_once_and_its_result_follows() {
        let mut s = empty();
        let rev = s.revision;
        assert!(s.add_preset("torus"));
        assert_eq!(s.scene.nodes.len(), 1, "the panels see the edit before it evaluated");
        assert!(s.is_evaluating() && s.progress().is_some());
        s.wait_for_evaluation();
        assert!(!s.is_evaluating() && s.progress().is_none());
        assert_eq!(s.revision, rev + 1);
        assert_eq!(s.evaluation.as_ref().unwrap().nodes.len(), 1);
    }

    #[test]
    fn a_newer_edit_supersedes_a_running_one_as_one_undo_step() {
        let mut s = empty();
        s.add_preset("vase");
        s.add_preset("bowl");
        s.wait_for_evaluation();
        assert_eq!(s.evaluation.as_ref().unwrap().nodes.len(), 2);
        assert!(s.undo());
        s.wait_for_evaluation();
        assert_eq!(s.scene, Scene::default());
        assert!(!s.can_undo_redo().0);
    }

    #[test]
    fn undo_and_redo_restore_scenes_exactly() {
        let mut s = empty();
        done(&mut s, |s| s.add_preset("cone"));
        let after_add = s.scene.clone();
        s.props.fields.width = "3".into();
        assert!(done(&mut s, |s| s.apply_props()));
        let after_width = s.scene.clone();
        assert_ne!(after_add, after_width);
        assert!(done(&mut s, |s| s.undo()));
        assert_eq!(s.scene, after_add);
        assert!(done(&mut s, |s| s.redo()));
        assert_eq!(s.scene, after_width);
        // Two quick undos step back twice, even though the first had not evaluated yet.
        assert!(s.undo() && s.undo());
        s.wait_for_evaluation();
        assert_eq!(s.scene, Scene::default());
        assert!(s.evaluation.as_ref().unwrap().nodes.is_empty());
        assert!(!s.undo());
    }

    #[test]
    fn undo_of_an_edit_still_evaluating_drops_it() {
        let mut s = empty();
        done(&mut s, |s| s.add_preset("sphere"));
        let before = s.scene.clone();
        s.add_preset("cone");
        assert!(s.undo());
        assert_eq!(s.scene, before);
        s.wait_for_evaluation();
        assert_eq!(s.scene, before);
        assert!(s.can_undo_redo().0, "the sphere's own step is still there");
    }

    #[test]
    fn a_cancelled_evaluation_returns_to_the_last_good_state() {
        let mut s = empty();
        done(&mut s, |s| s.add_preset("bowl"));
        s.select(vec![0], false);
        let (scene, eval, rev) = (s.scene.clone(), s.evaluation.clone(), s.revision);
        assert!(s.duplicate_selected(), "{:?}", s.notice);
        assert!(s.add_preset("torus"), "{:?}", s.notice);
        assert_eq!(s.scene.nodes.len(), 3, "{:?}", s.notice);
        assert!(s.cancel_evaluation());
        assert_eq!(s.scene, scene);
        assert_eq!(s.selection, vec![vec![0]]);
        assert!(!s.is_evaluating() && !s.cancel_evaluation());
        s.wait_for_evaluation();
        assert_eq!((s.scene.clone(), s.revision), (scene.clone(), rev));
        assert!(Arc::ptr_eq(s.evaluation.as_ref().unwrap(), eval.as_ref().unwrap()));
        assert!(matches!(&s.notice, Some(Notice::Info(m)) if m.contains("cancelled")));
        // The evaluator's cache survived the cancel: the next edit evaluates normally.
        assert!(done(&mut s, |s| s.add_preset("cone")));
        assert_eq!(s.evaluation.as_ref().unwrap().nodes.len(), 2);
        assert!(done(&mut s, |s| s.undo()));
        assert_eq!(s.scene, scene);
    }

    #[test]
    fn an_edit_that_does_not_evaluate_is_refused_and_leaves_no_history() {
        let file = open_obj("refuse");
        let mut s = empty();
        done(&mut s, |s| s.add_preset("cylinder"));
        assert!(done(&mut s, |s| s.import_mesh(&file)), "{:?}", s.notice);
        assert_eq!(s.scene.nodes.len(), 2, "an open mesh imports fine on its own");
        let good = s.scene.clone();
        s.select(vec![0], false);
        s.select(vec![1], true);
        assert!(s.group_selected(Op::Difference), "accepted for evaluation");
        assert_eq!(s.scene.nodes.len(), 1);
        s.wait_for_evaluation();
        assert_eq!(s.scene, good, "refused: back to the last good scene");
        let Some(Notice::Error(m)) = &s.notice else { panic!("no message: {:?}", s.notice) };
        assert!(m.starts_with("edit refused: "), "{m}");
        assert!(done(&mut s, |s| s.undo()));
        assert_eq!(s.scene.nodes.len(), 1, "undo goes to before the import: the refused edit is not in history");
        std::fs::remove_file(&file).ok();
    }

    #[test]
    fn a_broken_file_is_reported_and_the_scene_kept() {
        let dir = std::env::temp_dir().join(format!("lathe-ui-state-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.json");
        std::fs::write(&bad, "{ \"version\": 1, \"nodes\": [ {").unwrap();
        let mut s = empty();
        done(&mut s, |s| s.add_preset("sphere"));
        let before = s.scene.clone();
        s.file_path = bad.display().to_string();
        assert!(!s.open());
        assert!(matches!(&s.notice, Some(Notice::Error(m)) if m.contains("open failed")));
        assert_eq!(s.scene, before);
        let good = dir.join("good.json");
        s.file_path = good.display().to_string();
        assert!(s.save() && !s.dirty && !s.title().contains('*'));
        done(&mut s, |s| s.add_preset("cone"));
        assert!(s.title().ends_with(" *"));
        assert!(done(&mut s, |s| s.open()));
        assert_eq!(s.scene, before);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_file_that_does_not_evaluate_is_refused_whole() {
        let mesh = open_obj("file");
        let dir = std::env::temp_dir().join(format!("lathe-ui-state-eval-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut s = empty();
        done(&mut s, |s| s.add_preset("cylinder"));
        done(&mut s, |s| s.import_mesh(&mesh));
        let mut bad = s.scene.clone();
        let children = std::mem::take(&mut bad.nodes);
        bad.nodes.push(lathe::scene::Node::new(
            "cut",
            lathe::scene::NodeKind::Composite(lathe::scene::Composite { op: Op::Difference, children }),
        ));
        let file = dir.join("bad-boolean.json");
        bad.save(&file).unwrap();
        let (scene, history_len) = (s.scene.clone(), s.can_undo_redo());
        assert!(s.open_file(&file));
        s.wait_for_evaluation();
        assert_eq!(s.scene, scene);
        assert_eq!(s.can_undo_redo(), history_len);
        assert!(s.dirty && s.file_path.is_empty());
        assert!(matches!(&s.notice, Some(Notice::Error(m)) if m.contains("does not evaluate")), "{:?}", s.notice);
        std::fs::remove_dir_all(&dir).ok();
        std::fs::remove_file(&mesh).ok();
    }

    #[test]
    fn autosave_writes_the_recovery_file_once_per_change() {
        let mut s = empty();
        s.recovery_path = std::env::temp_dir().join(format!("lathe-ui-recovery-test-{}.json", std::process::id()));
        assert_eq!(s.autosave(), Ok(false));
        s.add_preset("torus");
        assert_eq!(s.autosave(), Ok(false), "not while the edit evaluates");
        s.wait_for_evaluation();
        assert_eq!(s.autosave(), Ok(true));
        assert_eq!(s.autosave(), Ok(false));
        assert_eq!(Scene::load(&s.recovery_path).unwrap(), s.scene);
        let offer = s.recovery_offer().unwrap();
        assert!(offer.written.ends_with(" UTC"));
        let mut t = empty();
        t.recovery_path = s.recovery_path.clone();
        assert!(t.recover());
        t.wait_for_evaluation();
        assert_eq!(t.scene, s.scene);
        assert!(t.dirty && t.file_path.is_empty());
        assert!(matches!(&t.notice, Some(Notice::Info(m)) if m.contains("recovered")));
        t.discard_recovery();
        assert!(t.recovery_offer().is_none());
    }

    #[test]
    fn export_glb_writes_the_merged_result() {
        let mut s = empty();
        done(&mut s, |s| s.add_preset("capsule"));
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
        done(&mut s, |s| s.add_preset("bowl"));
        let before = s.scene.clone();
        assert!(
            done(&mut s, |s| s.set_color([1.0, 0.0, 0.0, 1.0])) && done(&mut s, |s| s.set_color([0.0, 1.0, 0.0, 1.0]))
        );
        assert_eq!(s.scene.nodes[0].color.map(|c| c.rgba()), Some([0.0, 1.0, 0.0, 1.0]));
        assert!(!s.set_color([2.0, 0.0, 0.0, 1.0]));
        assert!(done(&mut s, |s| s.undo()));
        assert_eq!(s.scene, before);
    }
}
