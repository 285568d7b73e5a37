//! Set-up shared by the editor's kittest tests: an editor that never opens native dialogs, fresh
//! directories, and waiting for the evaluation an input started.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use egui_kittest::Harness;
use lathe::Scene;
use lathe_ui::dialogs::FileDialogs;
use lathe_ui::{Editor, EditorState};

/// An editor on `scene` in a window of `size`, one frame run. It types paths instead of opening
/// native dialogs (as on a machine without a desktop portal) and keeps its crash-recovery file in
/// `tmp(name)`, away from the user's.
pub fn harness(scene: Scene, size: egui::Vec2, name: &str) -> Harness<'static, Editor> {
    let mut editor = Editor::new(EditorState::new(scene, Path::new(".")));
    editor.dialogs = FileDialogs::typed_only("no file dialogs in tests");
    editor.state.recovery_path = tmp(name).join("recovery.json");
    let mut h = Harness::builder().with_size(size).build_ui_state(|ui, e: &mut Editor| e.ui(ui), editor);
    h.run();
    h
}

/// A fresh, empty directory for one test (named per process, so test binaries never share one).
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lathe-ui-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs frames, waits for the evaluation the last input started, and runs frames again so the
/// result is on screen.
pub fn settle(h: &mut Harness<'static, Editor>) {
    h.run();
    h.state_mut().state.wait_for_evaluation();
    h.run();
}
