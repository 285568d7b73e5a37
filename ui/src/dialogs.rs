//! Asking the user: native file dialogs (rfd, xdg desktop portal or zenity) on a background
//! thread so the UI keeps drawing, the typed-path prompt that replaces them where no dialog can be
//! shown, and the two modals: the recovery offer and the unsaved-changes prompt.

use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

use egui::{Id, Modal, RichText, TextEdit};

use crate::files::{Answer, RecoveryOffer};

/// What a chosen file is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileAction {
    /// Open a scene file.
    Open,
    /// Save the scene under a new name.
    SaveAs,
    /// Export the result as a mesh file.
    Export,
    /// Add a mesh file as an import node.
    Import,
}

impl FileAction {
    fn title(self) -> &'static str {
        match self {
            FileAction::Open => "Open scene",
            FileAction::SaveAs => "Save scene as",
            FileAction::Export => "Export mesh (.glb, .gltf, .obj, .stl)",
            FileAction::Import => "Import mesh (.obj, .gltf, .glb, .stl)",
        }
    }

    fn filters(self) -> &'static [(&'static str, &'static [&'static str])] {
        match self {
            FileAction::Open | FileAction::SaveAs => &[("lathe scene", &["json"])],
            FileAction::Export | FileAction::Import => &[
                ("mesh", &["glb", "gltf", "obj", "stl"]),
                ("glTF binary", &["glb"]),
                ("glTF", &["gltf"]),
                ("Wavefront OBJ", &["obj"]),
                ("STL", &["stl"]),
            ],
        }
    }

    fn saves(self) -> bool {
        matches!(self, FileAction::SaveAs | FileAction::Export)
    }
}

/// The typed-path prompt's state.
#[derive(Clone, Debug, PartialEq)]
pub struct TypedPath {
    /// What the path is for.
    pub action: FileAction,
    /// The path typed so far.
    pub text: String,
    /// Why there is no native dialog.
    pub reason: String,
}

/// A native dialog returning nothing faster than this could not have been cancelled by a person:
/// it failed to show, and the typed prompt takes over.
const NO_HUMAN_IS_THIS_FAST: Duration = Duration::from_millis(300);

/// File choosing: native dialogs when possible, else the typed-path prompt.
pub struct FileDialogs {
    /// Why native dialogs are not used; `None` when they are.
    pub unavailable: Option<String>,
    waiting: Option<(FileAction, Instant, Receiver<Option<PathBuf>>)>,
    /// The typed-path prompt, while it is up.
    pub typed: Option<TypedPath>,
}

impl Default for FileDialogs {
    fn default() -> Self {
        FileDialogs::detect()
    }
}

impl FileDialogs {
    /// Native dialogs if something can show them (a session bus for the desktop portal, or
    /// zenity), unless `LATHE_UI_DIALOGS=typed`.
    pub fn detect() -> FileDialogs {
        let forced = std::env::var("LATHE_UI_DIALOGS").is_ok_and(|v| v == "typed");
        let unavailable = if forced {
            Some("file dialogs are off (LATHE_UI_DIALOGS=typed)".to_string())
        } else if !(session_bus() || on_path("zenity")) {
            Some("no file dialog can be shown here (no session bus for a desktop portal, no zenity)".to_string())
        } else {
            None
        };
        FileDialogs { unavailable, waiting: None, typed: None }
    }

    /// Only the typed-path prompt, for `reason`.
    pub fn typed_only(reason: &str) -> FileDialogs {
        FileDialogs { unavailable: Some(reason.to_string()), waiting: None, typed: None }
    }

    /// Whether a dialog or the prompt is up.
    pub fn is_open(&self) -> bool {
        self.waiting.is_some() || self.typed.is_some()
    }

    /// Asks for a file for `action`, starting from `suggestion` (a path or empty).
    pub fn ask(&mut self, action: FileAction, suggestion: &str) {
        if self.is_open() {
            return;
        }
        if let Some(reason) = &self.unavailable {
            self.typed = Some(TypedPath { action, text: suggestion.to_string(), reason: reason.clone() });
            return;
        }
        let mut dialog = rfd::FileDialog::new().set_title(action.title());
        for (name, exts) in action.filters() {
            dialog = dialog.add_filter(*name, exts);
        }
        let suggested = PathBuf::from(suggestion);
        if let Some(dir) = suggested.parent().filter(|d| d.is_dir()) {
            dialog = dialog.set_directory(dir);
        } else if let Ok(dir) = std::env::current_dir() {
            dialog = dialog.set_directory(dir);
        }
        if let Some(name) = suggested.file_name() {
            dialog = dialog.set_file_name(name.to_string_lossy());
        }
        let (tx, rx) = channel();
        let spawned = std::thread::Builder::new().name("lathe-file-dialog".into()).spawn(move || {
            let chosen = if action.saves() { dialog.save_file() } else { dialog.pick_file() };
            let _ = tx.send(chosen);
        });
        match spawned {
            Ok(_) => self.waiting = Some((action, Instant::now(), rx)),
            Err(e) => {
                let reason = format!("the file dialog could not start ({e})");
                self.typed = Some(TypedPath { action, text: suggestion.to_string(), reason });
            }
        }
    }

    /// The native dialog's answer, once it is closed; never blocks.
    pub fn poll(&mut self) -> Option<(FileAction, PathBuf)> {
        let (action, started, rx) = self.waiting.as_ref()?;
        let (action, started) = (*action, *started);
        let chosen = match rx.try_recv() {
            Ok(chosen) => chosen,
            Err(std::sync::mpsc::TryRecvError::Empty) => return None,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => None,
        };
        self.waiting = None;
        match chosen {
            Some(path) => Some((action, path)),
            None if started.elapsed() < NO_HUMAN_IS_THIS_FAST => {
                let reason = "the file dialog could not be shown (no desktop portal answered and zenity failed)";
                self.typed = Some(TypedPath { action, text: String::new(), reason: reason.into() });
                None
            }
            None => None,
        }
    }

    /// Draws the typed-path prompt if it is up; returns the path when confirmed.
    pub fn show_typed(&mut self, ctx: &egui::Context) -> Option<(FileAction, PathBuf)> {
        let typed = self.typed.as_mut()?;
        let mut result = None;
        let mut close = false;
        Modal::new(Id::unique("typed-path")).show(ctx, |ui| {
            ui.heading(typed.action.title());
            ui.label(RichText::new(format!("{}: type the path.", typed.reason)).weak());
            let l = ui.label("Path");
            let r = ui.add(TextEdit::singleline(&mut typed.text).desired_width(380.0)).labelled_by(l.id);
            let entered = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            ui.horizontal(|ui| {
                let ok = !typed.text.trim().is_empty();
                if ui.add_enabled(ok, egui::Button::new("OK")).clicked() || (ok && entered) {
                    result = Some((typed.action, PathBuf::from(typed.text.trim())));
                }
                if ui.button("Cancel").clicked() {
                    close = true;
                }
            });
        });
        if result.is_some() || close {
            self.typed = None;
        }
        result
    }
}

/// Draws the recovery offer; returns true for Recover, false for Discard, `None` while undecided.
pub fn recovery_modal(ctx: &egui::Context, offer: &RecoveryOffer) -> Option<bool> {
    let mut out = None;
    Modal::new(Id::unique("recovery")).show(ctx, |ui| {
        ui.heading("Recover unsaved work?");
        ui.label(format!("An autosaved scene from {} exists.", offer.written));
        ui.label(RichText::new(offer.path.display().to_string()).weak());
        ui.horizontal(|ui| {
            if ui.button("Recover").clicked() {
                out = Some(true);
            }
            if ui.button("Discard").clicked() {
                out = Some(false);
            }
        });
    });
    out
}

/// Draws the unsaved-changes prompt before `what` (e.g. "opening another file").
pub fn unsaved_modal(ctx: &egui::Context, what: &str) -> Option<Answer> {
    let mut out = None;
    Modal::new(Id::unique("unsaved")).show(ctx, |ui| {
        ui.heading("Unsaved changes");
        ui.label(format!("The scene has changes that are not saved. Save them before {what}?"));
        ui.horizontal(|ui| {
            if ui.button("Save").clicked() {
                out = Some(Answer::Save);
            }
            if ui.button("Discard").clicked() {
                out = Some(Answer::Discard);
            }
            if ui.button("Cancel").clicked() {
                out = Some(Answer::Cancel);
            }
        });
    });
    out
}

fn session_bus() -> bool {
    std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|a| !a.is_empty())
        || std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| PathBuf::from(d).join("bus").exists())
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(program).is_file()))
}
