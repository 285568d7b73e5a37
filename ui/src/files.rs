//! The editor's files: new / open / save / save as, export of the result (format by extension),
//! import of a mesh file as an `Import` node, recent files, autosave and the recovery offer, and
//! the unsaved-changes guard in front of actions that would lose edits. All as [`EditorState`]
//! methods, so they work the same from the menu, shortcuts and tests.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use lathe::io::{write_mesh, ExportOptions, Format};
use lathe::scene::{Import, Node, NodeKind};
use lathe::Scene;

use crate::edit;
use crate::state::{EditorState, Notice, Pending, PendingKind};

/// An action that would replace the scene, guarded by the unsaved-changes prompt.
#[derive(Clone, Debug, PartialEq)]
pub enum Guarded {
    /// Start an empty scene.
    New,
    /// Open a scene file: this one, or ask for one (`None`).
    Open(Option<PathBuf>),
    /// Close the editor.
    Close,
}

/// The user's answer to the unsaved-changes prompt.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Answer {
    /// Save first, then go on.
    Save,
    /// Go on and lose the changes.
    Discard,
    /// Do nothing.
    Cancel,
}

/// An autosaved scene left by an earlier session.
#[derive(Clone, Debug, PartialEq)]
pub struct RecoveryOffer {
    /// The recovery file.
    pub path: PathBuf,
    /// When it was written, e.g. `2026-12-12 15:04:05 UTC`.
    pub written: String,
}

impl EditorState {
    /// Replaces the scene by the scene `scene` read from `path` (or an empty one), clearing
    /// history and selection; rolled back whole if it does not evaluate.
    fn replace_scene(&mut self, scene: Scene, base_dir: PathBuf, file_path: String, pending: Pending) {
        self.keep_checkpoint();
        self.scene = scene;
        self.base_dir = base_dir;
        self.file_path = file_path;
        self.history.clear();
        self.selection.clear();
        self.reload_props();
        self.dirty = false;
        self.autosave_pending = false;
        self.notice = None;
        self.start_evaluation(pending);
    }

    /// Starts an empty, untitled scene (no prompt: see [`guard`](Self::guard)).
    pub fn new_scene(&mut self) {
        let pending = Pending { kind: PendingKind::Open, refusal: "new failed".into(), success: None, to_props: false };
        self.replace_scene(Scene::default(), PathBuf::from("."), String::new(), pending);
    }

    /// Opens the scene file at `file_path` (see [`open_file`](Self::open_file)).
    pub fn open(&mut self) -> bool {
        let path = PathBuf::from(self.file_path.trim());
        self.open_file(&path)
    }

    /// Opens the scene file at `path`, replacing the current scene and its history. A file that
    /// does not load is refused at once; one that does not evaluate is refused when its
    /// evaluation ends. Either way the current scene stays, and the message says why.
    pub fn open_file(&mut self, path: &Path) -> bool {
        let scene = match Scene::load(path) {
            Ok(s) => s,
            Err(e) => {
                self.notice = Some(Notice::Error(format!("open failed: {e}")));
                return false;
            }
        };
        let pending = Pending {
            kind: PendingKind::Open,
            refusal: format!("open failed: {} does not evaluate", path.display()),
            success: Some(format!("opened {}", path.display())),
            to_props: false,
        };
        self.replace_scene(scene, Scene::base_dir_of(path), path.display().to_string(), pending);
        self.remember(path);
        true
    }

    /// The scene to write: the current one, or while an edit is still evaluating the last one
    /// that evaluated (a file should never hold a scene that may be refused).
    fn scene_to_save(&self) -> (&Scene, bool) {
        match self.checkpoint_scene() {
            Some(s) => (s, true),
            None => (&self.scene, false),
        }
    }

    /// Saves the scene to `file_path` (atomically); an untitled scene needs [`save_as`](Self::save_as).
    pub fn save(&mut self) -> bool {
        if self.file_path.trim().is_empty() {
            self.notice = Some(Notice::Error("the scene has no file yet: use Save As".into()));
            return false;
        }
        let path = PathBuf::from(self.file_path.trim());
        self.save_as(&path)
    }

    /// Saves the scene to `path` (atomically) and makes it the scene's file.
    pub fn save_as(&mut self, path: &Path) -> bool {
        let (scene, older) = self.scene_to_save();
        match scene.save(path) {
            Ok(()) => {
                // Import paths stay relative to the directory they were resolved in until the
                // file is opened again, so the base directory does not move with a Save As.
                self.file_path = path.display().to_string();
                // Saved while an edit evaluates: the file has the scene before it, so the edit is
                // still unsaved; the rollback state, however, now matches the file.
                self.mark_saved(older);
                self.notice = Some(Notice::Info(if older {
                    format!("saved {} (without the edit still evaluating)", path.display())
                } else {
                    format!("saved {}", path.display())
                }));
                self.remember(path);
                true
            }
            Err(e) => {
                self.notice = Some(Notice::Error(format!("save failed: {e}")));
                false
            }
        }
    }

    fn remember(&mut self, path: &Path) {
        if let Err(e) = self.recent.add(path) {
            self.notice = Some(Notice::Error(e));
        }
    }

    /// Exports every visible top-level mesh of the last evaluation, merged, to `path`; the
    /// extension picks the format (.glb, .gltf + .bin, .obj + .mtl, .stl).
    pub fn export(&mut self, path: &Path) -> bool {
        if let Err(e) = Format::from_path(path) {
            self.notice = Some(Notice::Error(format!("export failed: {e} (use .glb, .gltf, .obj or .stl)")));
            return false;
        }
        let Some(eval) = &self.evaluation else {
            self.notice = Some(Notice::Error("nothing to export: the scene did not evaluate".into()));
            return false;
        };
        match write_mesh(path, &eval.merged, &ExportOptions::default()) {
            Ok(files) => {
                let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
                self.export_path = path.display().to_string();
                self.notice = Some(Notice::Info(format!("exported {}", names.join(" + "))));
                true
            }
            Err(e) => {
                self.notice = Some(Notice::Error(format!("export failed: {e}")));
                false
            }
        }
    }

    /// Exports to `export_path` as GLB (the extension is set to `.glb`).
    pub fn export_glb(&mut self) -> bool {
        let mut path = PathBuf::from(self.export_path.trim());
        if path.extension().is_none_or(|e| !e.eq_ignore_ascii_case("glb")) {
            path.set_extension("glb");
        }
        self.export(&path)
    }

    /// Adds the mesh file at `path` (OBJ, glTF/GLB, STL) as an `Import` node at the root and
    /// selects it. The path is stored absolute, so it stays right when the scene is saved
    /// elsewhere. A file that does not read is refused, with the reader's message, when its
    /// evaluation ends.
    pub fn import_mesh(&mut self, path: &Path) -> bool {
        if let Err(e) = Format::from_path(path) {
            self.notice = Some(Notice::Error(format!("import refused: {e} (use .obj, .gltf, .glb or .stl)")));
            return false;
        }
        let stored = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "import".into());
        let mut scene = self.scene.clone();
        let name = edit::fresh_name(&scene, &stem);
        scene.nodes.push(Node::new(&name, NodeKind::Import(Import { path: stored, weld: None })));
        let index = scene.nodes.len() - 1;
        self.commit(scene, None);
        if let Some(p) = &mut self.pending {
            p.refusal = format!("import of {} refused", path.display());
        }
        self.selection = vec![vec![index]];
        self.reload_props();
        true
    }

    /// Writes the scene to the recovery file if it changed since the last autosave (not while an
    /// edit evaluates: the recovery file only holds scenes that evaluated).
    pub fn autosave(&mut self) -> Result<bool, String> {
        if !self.autosave_pending || self.is_evaluating() {
            return Ok(false);
        }
        self.scene.save(&self.recovery_path).map_err(|e| format!("autosave failed: {e}"))?;
        self.autosave_pending = false;
        Ok(true)
    }

    /// The recovery file an earlier session left, if any.
    pub fn recovery_offer(&self) -> Option<RecoveryOffer> {
        let meta = std::fs::metadata(&self.recovery_path).ok()?;
        let written = meta.modified().map(format_utc).unwrap_or_else(|_| "an unknown time".into());
        Some(RecoveryOffer { path: self.recovery_path.clone(), written })
    }

    /// Opens the recovery file as an untitled, unsaved scene.
    pub fn recover(&mut self) -> bool {
        let path = self.recovery_path.clone();
        let written = self.recovery_offer().map(|o| o.written).unwrap_or_default();
        if !self.open_file(&path) {
            return false;
        }
        self.file_path.clear();
        self.dirty = true;
        self.autosave_pending = true;
        if let Some(p) = &mut self.pending {
            p.success = Some(format!("recovered the scene autosaved at {written}"));
            p.refusal = "the autosaved scene does not evaluate".into();
        }
        // The recovery file is not a document: keep it out of the recent list.
        let _ = self.recent.remove(&std::path::absolute(&path).unwrap_or(path));
        true
    }

    /// Deletes the recovery file (the user discarded it, or the editor closed cleanly).
    pub fn discard_recovery(&mut self) {
        match std::fs::remove_file(&self.recovery_path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                self.notice = Some(Notice::Error(format!(
                    "cannot delete the recovery file {}: {e}",
                    self.recovery_path.display()
                )))
            }
        }
    }

    /// `Some(action)` when `action` can go ahead; `None` when there are unsaved changes, in which
    /// case the prompt is shown (`unsaved_prompt`) and [`answer`](Self::answer) decides.
    pub fn guard(&mut self, action: Guarded) -> Option<Guarded> {
        if self.dirty {
            self.unsaved_prompt = Some(action);
            None
        } else {
            Some(action)
        }
    }

    /// Answers the unsaved-changes prompt; returns the action to carry out now, if any. `Save`
    /// of an untitled scene returns nothing and leaves the prompt up with a message (save it
    /// with Save As first).
    pub fn answer(&mut self, answer: Answer) -> Option<Guarded> {
        let action = self.unsaved_prompt.take()?;
        match answer {
            Answer::Cancel => None,
            Answer::Discard => Some(action),
            Answer::Save if self.save() => Some(action),
            Answer::Save => {
                self.unsaved_prompt = Some(action);
                None
            }
        }
    }
}

/// `t` as `YYYY-MM-DD HH:MM:SS UTC`.
pub fn format_utc(t: SystemTime) -> String {
    let secs = t.duration_since(SystemTime::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC", rem / 3600, rem / 60 % 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("lathe-ui-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn empty() -> EditorState {
        EditorState::new(Scene::default(), Path::new("."))
    }

    #[test]
    fn utc_formatting_matches_known_dates() {
        assert_eq!(format_utc(SystemTime::UNIX_EPOCH), "1970-01-01 00:00:00 UTC");
        let t = SystemTime::UNIX_EPOCH + Duration::from_secs(951_782_400 + 3661);
        assert_eq!(format_utc(t), "2000-02-29 01:01:01 UTC");
        let t = SystemTime::UNIX_EPOCH + Duration::from_secs(1_797_033_599);
        assert_eq!(format_utc(t), "2026-12-11 23:59:59 UTC");
    }

    #[test]
    fn save_as_then_open_round_trips_and_fills_the_recent_list() {
        let d = tmp("roundtrip");
        let mut s = empty();
        s.recent = crate::recent::RecentFiles::load(&d).0;
        assert!(!s.save(), "an untitled scene has no file");
        s.add_preset("bowl");
        s.wait_for_evaluation();
        let file = d.join("a.json");
        assert!(s.save_as(&file) && !s.dirty);
        let saved = s.scene.clone();
        s.new_scene();
        s.wait_for_evaluation();
        assert!(s.scene.nodes.is_empty() && s.title().contains("untitled"));
        assert!(s.open_file(&file));
        s.wait_for_evaluation();
        assert_eq!(s.scene, saved);
        assert_eq!(s.notice, Some(Notice::Info(format!("opened {}", file.display()))));
        assert_eq!(s.recent.paths(), std::slice::from_ref(&file));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn export_picks_the_format_by_extension_and_refuses_unknown_ones() {
        let d = tmp("export");
        let mut s = empty();
        s.add_preset("capsule");
        s.wait_for_evaluation();
        let tris = s.evaluation.as_ref().unwrap().merged.triangles.len();
        for ext in ["glb", "gltf", "obj", "stl"] {
            let file = d.join(format!("out.{ext}"));
            assert!(s.export(&file), "{ext}: {:?}", s.notice);
            let back = lathe::io::read_mesh(&file, &Default::default()).unwrap();
            assert_eq!(back.mesh.triangles.len(), tris, "{ext}");
        }
        assert!(d.join("out.mtl").exists() && d.join("out.bin").exists());
        assert!(!s.export(&d.join("out.ply")));
        assert!(matches!(&s.notice, Some(Notice::Error(m)) if m.contains(".stl")));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn the_guard_prompts_only_with_unsaved_changes() {
        let d = tmp("guard");
        let mut s = empty();
        assert_eq!(s.guard(Guarded::New), Some(Guarded::New));
        s.add_preset("vase");
        s.wait_for_evaluation();
        assert_eq!(s.guard(Guarded::New), None);
        assert_eq!(s.unsaved_prompt, Some(Guarded::New));
        assert_eq!(s.answer(Answer::Cancel), None);
        assert_eq!(s.unsaved_prompt, None);
        s.guard(Guarded::Close);
        assert_eq!(s.answer(Answer::Save), None, "untitled: cannot save");
        assert_eq!(s.unsaved_prompt, Some(Guarded::Close));
        s.file_path = d.join("v.json").display().to_string();
        assert_eq!(s.answer(Answer::Save), Some(Guarded::Close));
        assert!(!s.dirty && d.join("v.json").exists());
        let _ = std::fs::remove_dir_all(&d);
    }
}
