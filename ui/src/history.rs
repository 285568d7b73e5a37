//! Undo/redo as whole-scene snapshots: scenes are small trees (meshes live in the evaluator's
//! cache), so a snapshot per edit is cheap and makes every edit undoable without per-edit inverses.

use lathe::Scene;

/// Most snapshots kept; the oldest are dropped first.
const LIMIT: usize = 200;

/// Past and undone scenes.
#[derive(Clone, Debug, Default)]
pub struct History {
    undo: Vec<Scene>,
    redo: Vec<Scene>,
    /// The coalescing key of the last recorded edit (a colour drag records one snapshot, not one per frame).
    last_key: Option<String>,
}

impl History {
    /// Records `before` as the state to return to; a repeat of the same `key` is merged into the
    /// previous edit. Any redo branch is dropped.
    pub fn record(&mut self, before: Scene, key: Option<&str>) {
        self.redo.clear();
        if self.continues(key) {
            return;
        }
        self.last_key = key.map(str::to_string);
        self.undo.push(before);
        if self.undo.len() > LIMIT {
            self.undo.remove(0);
        }
    }

    /// Whether recording an edit with `key` now would merge it into the last step.
    pub fn continues(&self, key: Option<&str>) -> bool {
        key.is_some() && key.map(str::to_string) == self.last_key
    }

    /// Replaces `current` by the previous scene (`current` becomes redoable); false when there is none.
    pub fn undo(&mut self, current: &mut Scene) -> bool {
        self.last_key = None;
        match self.undo.pop() {
            Some(s) => {
                self.redo.push(std::mem::replace(current, s));
                true
            }
            None => false,
        }
    }

    /// Replaces `current` by the next undone scene (`current` becomes undoable); false when there is none.
    pub fn redo(&mut self, current: &mut Scene) -> bool {
        self.last_key = None;
        match self.redo.pop() {
            Some(s) => {
                self.undo.push(std::mem::replace(current, s));
                true
            }
            None => false,
        }
    }

    /// Ends coalescing, so the next edit is recorded on its own even with the same key.
    pub fn seal(&mut self) {
        self.last_key = None;
    }

    /// Whether there is something to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is something to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Forgets everything (after opening another file).
    pub fn clear(&mut self) {
        *self = History::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lathe::scene::{Body, Node, NodeKind, Segments};

    fn scene_with(n: usize) -> Scene {
        let mut s = Scene::default();
        for i in 0..n {
            s.nodes.push(Node::new(&format!("n{i}"), NodeKind::Body(Body::preset("sphere", Segments::default()))));
        }
        s
    }

    #[test]
    fn undo_then_redo_returns_the_same_scenes() {
        let mut h = History::default();
        h.record(scene_with(0), None);
        h.record(scene_with(1), None);
        let mut cur = scene_with(2);
        assert!(h.undo(&mut cur));
        assert_eq!(cur, scene_with(1));
        assert!(h.undo(&mut cur));
        assert_eq!(cur, scene_with(0));
        assert!(!h.undo(&mut cur));
        assert_eq!(cur, scene_with(0));
        assert!(h.redo(&mut cur) && h.redo(&mut cur));
        assert_eq!(cur, scene_with(2));
        assert!(!h.can_redo() && !h.redo(&mut cur));
    }

    #[test]
    fn same_key_edits_coalesce_until_sealed() {
        let mut h = History::default();
        h.record(scene_with(0), Some("colour"));
        h.record(scene_with(1), Some("colour"));
        let mut cur = scene_with(2);
        assert!(h.undo(&mut cur));
        assert_eq!(cur, scene_with(0));
        assert!(!h.can_undo());
        h.record(scene_with(0), Some("colour"));
        h.seal();
        h.record(scene_with(1), Some("colour"));
        assert_eq!(h.undo.len(), 2);
    }
}
