//! The editor's panels: menu bar (top), scene tree (left), properties (right), status (bottom) and
//! the viewport (centre), plus keyboard shortcuts and the file dialogs and prompts. Each widget
//! calls one [`EditorState`] method.

use std::path::PathBuf;
use std::time::Duration;

use egui::{Color32, Key, KeyboardShortcut, Modifiers, RichText, TextEdit};
use lathe::scene::{Node, NodeKind};
use lathe::Op;

use crate::dialogs::{recovery_modal, unsaved_modal, FileAction, FileDialogs};
use crate::edit::{NodePath, Place};
use crate::files::{Answer, Guarded, RecoveryOffer};
use crate::props::node_color;
use crate::state::{EditorState, Notice};
use crate::viewport::Viewport;

/// How often the UI redraws while an evaluation runs, for its progress (and to pick up its result).
const EVAL_POLL: Duration = Duration::from_millis(30);

/// The whole editor: state plus viewport.
#[derive(Default)]
pub struct Editor {
    /// Scene, selection, history, files.
    pub state: EditorState,
    /// The 3D view.
    pub viewport: Viewport,
    /// The profile canvas of the selected body.
    pub profile_editor: crate::profile_editor::ProfileEditor,
    /// File dialogs, native or typed.
    pub dialogs: FileDialogs,
    /// The autosaved scene offered at start, while the offer is up.
    pub recovery: Option<RecoveryOffer>,
    /// The action to carry out once the Save As it waits for has saved.
    after_save: Option<Guarded>,
    /// The user agreed to close; the next close request goes through.
    close_confirmed: bool,
    /// The name being typed for the selected node: its path, its name when the field was loaded
    /// (a rename, undo or another selection reloads it), and the text.
    name_edit: Option<(NodePath, String, String)>,
}

impl Editor {
    /// An editor on `state`.
    pub fn new(state: EditorState) -> Editor {
        Editor {
            state,
            viewport: Viewport::default(),
            profile_editor: Default::default(),
            dialogs: FileDialogs::default(),
            recovery: None,
            after_save: None,
            close_confirmed: false,
            name_edit: None,
        }
    }

    /// Offers the autosaved scene an earlier session left, if there is one.
    pub fn offer_recovery(&mut self) {
        self.recovery = self.state.recovery_offer();
    }

    /// Draws every panel into `ui` and handles shortcuts.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.state.poll_evaluation();
        if self.state.is_evaluating() {
            ui.ctx().request_repaint_after(EVAL_POLL);
        }
        self.close_request(ui);
        self.profile_editor.keys(ui, &mut self.state);
        self.shortcuts(ui);
        egui::Panel::top("files").show(ui, |ui| self.file_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("tree").default_size(230.0).show(ui, |ui| self.tree_panel(ui));
        egui::Panel::right("properties").default_size(260.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                self.properties_panel(ui);
                crate::canvas_panels::side_sections(ui, &mut self.state, &mut self.viewport);
            })
        });
        egui::Panel::bottom("profile").show(ui, |ui| self.profile_editor.show(ui, &mut self.state));
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| self.viewport.show(ui, &mut self.state));
        self.dialogs_and_prompts(ui);
    }

    /// Closing the window with unsaved changes asks first; a clean close drops the recovery file.
    fn close_request(&mut self, ui: &mut egui::Ui) {
        if !ui.input(|i| i.viewport().close_requested()) || self.close_confirmed {
            return;
        }
        if self.state.dirty {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::CancelClose);
            if let Some(action) = self.state.guard(Guarded::Close) {
                self.perform(ui.ctx(), action);
            }
        } else {
            self.state.discard_recovery();
        }
    }

    /// Asks for `action`, through the unsaved-changes prompt if needed.
    fn request(&mut self, ctx: &egui::Context, action: Guarded) {
        if let Some(action) = self.state.guard(action) {
            self.perform(ctx, action);
        }
    }

    /// Carries out an action the user confirmed.
    fn perform(&mut self, ctx: &egui::Context, action: Guarded) {
        match action {
            Guarded::New => self.state.new_scene(),
            Guarded::Open(Some(path)) => {
                self.state.open_file(&path);
            }
            Guarded::Open(None) => self.dialogs.ask(FileAction::Open, &self.state.file_path),
            Guarded::Close => {
                self.close_confirmed = true;
                self.state.discard_recovery();
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }

    /// Save, or Save As when the scene has no file yet.
    fn save(&mut self) {
        if self.state.file_path.trim().is_empty() {
            self.dialogs.ask(FileAction::SaveAs, "scene.json");
        } else {
            self.state.save();
        }
    }

    /// What the user chose in a file dialog.
    fn chosen(&mut self, ctx: &egui::Context, action: FileAction, path: PathBuf) {
        match action {
            FileAction::Open => {
                self.state.open_file(&path);
            }
            FileAction::SaveAs => {
                if self.state.save_as(&path) {
                    if let Some(next) = self.after_save.take() {
                        self.perform(ctx, next);
                    }
                } else {
                    self.after_save = None;
                }
            }
            FileAction::Export => {
                self.state.export(&path);
            }
            FileAction::Import => {
                self.state.import_mesh(&path);
            }
        }
    }

    /// Native dialog results, the typed-path prompt, the recovery offer and the unsaved prompt.
    fn dialogs_and_prompts(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if self.dialogs.is_open() {
            ctx.request_repaint_after(EVAL_POLL);
        }
        if let Some(message) = &self.dialogs.unavailable {
            if self.dialogs.typed.is_some() && self.state.notice.is_none() {
                self.state.notice = Some(Notice::Info(message.clone()));
            }
        }
        if let Some((action, path)) = self.dialogs.poll().or_else(|| self.dialogs.show_typed(&ctx)) {
            self.chosen(&ctx, action, path);
        }
        if let Some(offer) = self.recovery.clone() {
            if let Some(recover) = recovery_modal(&ctx, &offer) {
                self.recovery = None;
                if recover {
                    self.state.recover();
                } else {
                    self.state.discard_recovery();
                }
            }
            return;
        }
        let Some(action) = self.state.unsaved_prompt.clone() else {
            return;
        };
        let what = match action {
            Guarded::New => "starting a new scene",
            Guarded::Open(_) => "opening another scene",
            Guarded::Close => "closing",
        };
        match unsaved_modal(&ctx, what) {
            Some(Answer::Save) if self.state.file_path.trim().is_empty() => {
                self.state.unsaved_prompt = None;
                self.after_save = Some(action);
                self.dialogs.ask(FileAction::SaveAs, "scene.json");
            }
            Some(answer) => {
                if let Some(next) = self.state.answer(answer) {
                    self.perform(&ctx, next);
                }
            }
            None => {}
        }
    }

    fn shortcuts(&mut self, ui: &mut egui::Ui) {
        let typing = ui.ctx().egui_wants_keyboard_input();
        let shortcut = |ui: &mut egui::Ui, m: Modifiers, k: Key| {
            ui.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(m, k)))
        };
        // Shift+Z first: consume_shortcut(Ctrl+Z) would also match Ctrl+Shift+Z.
        if shortcut(ui, Modifiers::COMMAND | Modifiers::SHIFT, Key::Z) || shortcut(ui, Modifiers::COMMAND, Key::Y) {
            self.state.redo();
        } else if !typing && shortcut(ui, Modifiers::COMMAND, Key::Z) {
            self.state.undo();
        }
        // Shift+S first, for the same reason.
        if shortcut(ui, Modifiers::COMMAND | Modifiers::SHIFT, Key::S) {
            self.dialogs.ask(FileAction::SaveAs, &self.state.file_path);
        } else if shortcut(ui, Modifiers::COMMAND, Key::S) {
            self.save();
        }
        if shortcut(ui, Modifiers::COMMAND, Key::O) {
            self.request(&ui.ctx().clone(), Guarded::Open(None));
        }
        if shortcut(ui, Modifiers::COMMAND, Key::N) {
            self.request(&ui.ctx().clone(), Guarded::New);
        }
        if !typing && ui.input(|i| i.key_pressed(Key::Delete)) && !self.state.selection.is_empty() {
            self.state.delete_selected();
        }
    }

    fn file_bar(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| self.file_menu(ui, &ctx));
            ui.separator();
            let (can_undo, can_redo) = self.state.can_undo_redo();
            if ui.add_enabled(can_undo, egui::Button::new("Undo")).on_hover_text("Ctrl+Z").clicked() {
                self.state.undo();
            }
            if ui.add_enabled(can_redo, egui::Button::new("Redo")).on_hover_text("Ctrl+Shift+Z / Ctrl+Y").clicked() {
                self.state.redo();
            }
            ui.separator();
            ui.label(if self.state.dirty { "* unsaved changes" } else { "no unsaved changes" });
        });
    }

    fn file_menu(&mut self, ui: &mut egui::Ui, ctx: &egui::Context) {
        if ui.button("New").on_hover_text("Ctrl+N").clicked() {
            self.request(ctx, Guarded::New);
        }
        if ui.button("Open…").on_hover_text("Ctrl+O").clicked() {
            self.request(ctx, Guarded::Open(None));
        }
        let recent: Vec<PathBuf> = self.state.recent.paths().to_vec();
        ui.add_enabled_ui(!recent.is_empty(), |ui| {
            ui.menu_button("Open Recent", |ui| {
                for path in recent {
                    if ui.button(path.display().to_string()).clicked() {
                        self.request(ctx, Guarded::Open(Some(path)));
                    }
                }
            });
        });
        ui.separator();
        if ui.button("Save").on_hover_text("Ctrl+S").clicked() {
            self.save();
        }
        if ui.button("Save As…").on_hover_text("Ctrl+Shift+S").clicked() {
            self.dialogs.ask(FileAction::SaveAs, &self.state.file_path);
        }
        ui.separator();
        if ui.button("Import mesh…").on_hover_text("OBJ, glTF/GLB or STL, as an import node").clicked() {
            self.dialogs.ask(FileAction::Import, "");
        }
        if ui.button("Export…").on_hover_text("the visible result; .glb, .gltf, .obj or .stl").clicked() {
            self.dialogs.ask(FileAction::Export, &self.state.export_path);
        }
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.label(format!("{} · frame {:.1} ms", self.state.status(), self.viewport.frame_ms));
            if let Some(p) = self.state.progress() {
                ui.separator();
                let current = if p.current.is_empty() { String::new() } else { format!(" · building {}", p.current) };
                ui.label(format!("evaluating: {}/{} nodes{current}", p.done, p.total));
                if ui.button("Cancel evaluation").clicked() {
                    self.state.cancel_evaluation();
                }
            }
            match &self.state.notice {
                Some(Notice::Error(e)) => {
                    ui.label(RichText::new(e).color(Color32::LIGHT_RED));
                }
                Some(Notice::Info(m)) => {
                    ui.label(m);
                }
                None => {}
            }
        });
    }

    fn tree_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Scene");
        ui.label("Add a body:");
        ui.horizontal_wrapped(|ui| {
            for p in lathe::profile::presets() {
                if ui.button(format!("+ {}", p.name)).on_hover_text(p.doc).clicked() {
                    self.state.add_preset(p.name);
                }
            }
        });
        ui.separator();
        let has = !self.state.selection.is_empty();
        ui.horizontal_wrapped(|ui| {
            if ui.add_enabled(has, egui::Button::new("Delete")).clicked() {
                self.state.delete_selected();
            }
            if ui.add_enabled(has, egui::Button::new("Duplicate")).clicked() {
                self.state.duplicate_selected();
            }
        });
        ui.label("Combine the selection (Ctrl+click selects several):");
        ui.horizontal_wrapped(|ui| {
            let many = self.state.selection.len() >= 2;
            for (label, op) in
                [("Union", Op::Union), ("Intersection", Op::Intersection), ("Difference", Op::Difference)]
            {
                if ui.add_enabled(many, egui::Button::new(label)).clicked() {
                    self.state.group_selected(op);
                }
            }
        });
        ui.separator();
        let nodes = self.state.scene.nodes.clone();
        let mut action = None;
        egui::ScrollArea::vertical().show(ui, |ui| {
            for (i, n) in nodes.iter().enumerate() {
                tree_row(ui, n, vec![i], &self.state.selection, &mut action);
            }
            // Below the last row: drop here to move a node to the end of the top level.
            let (_, end) = ui.allocate_exact_size(egui::vec2(ui.available_width(), 24.0), egui::Sense::hover());
            ui.painter().text(
                end.rect.left_center(),
                egui::Align2::LEFT_CENTER,
                "drag names to reorder or regroup",
                egui::FontId::proportional(11.0),
                ui.visuals().weak_text_color(),
            );
            drop_target(ui, &end, Place { parent: vec![], index: nodes.len() }, &mut action);
        });
        match action {
            Some(TreeAction::Select(p, additive)) => self.state.select(p, additive),
            Some(TreeAction::ToggleVisible(p)) => {
                self.state.toggle_visible(&p);
            }
            Some(TreeAction::Move(from, to)) => {
                self.state.move_node_to(&from, &to);
            }
            None => {}
        }
    }

    fn properties_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Properties");
        let s = &mut self.state;
        let Some(node) = s.selection.first().and_then(|p| s.scene.node(p)).cloned() else {
            ui.label("Select a node in the scene tree.");
            return;
        };
        ui.label(RichText::new(format!("Selected: {}", node.name)).strong());
        ui.label(kind_text(&node));
        let path = s.selection.first().cloned().unwrap_or_default();
        if self.name_edit.as_ref().is_none_or(|(p, loaded, _)| *p != path || *loaded != node.name) {
            self.name_edit = Some((path.clone(), node.name.clone(), node.name.clone()));
        }
        if let Some((_, _, text)) = &mut self.name_edit {
            let renamed = ui
                .horizontal(|ui| {
                    let l = ui.label("Name");
                    let r = ui.add(TextEdit::singleline(text).desired_width(150.0)).labelled_by(l.id);
                    entered(ui, &r) || (r.lost_focus() && *text != node.name)
                })
                .inner;
            if renamed && !s.rename_node(&path, text) {
                // Refused: the reason is in the status bar; show the name it still has.
                *text = node.name.clone();
            }
        }
        ui.separator();
        ui.horizontal(|ui| {
            ui.label("Colour");
            let mut rgba = node_color(&node);
            if ui.color_edit_button_rgba_unmultiplied(&mut rgba).changed() {
                s.set_color(rgba);
            }
        });
    }
}

/// Whether Enter was pressed in the field `r` (a single-line field loses focus on Enter).
fn entered(ui: &egui::Ui, r: &egui::Response) -> bool {
    r.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter))
}

fn kind_text(node: &Node) -> String {
    match &node.kind {
        NodeKind::Body(b) => match &b.source {
            lathe::scene::BodySource::Preset(p) => format!("body: preset {}", p.name),
            lathe::scene::BodySource::Profile(_) => "body: profile".into(),
            lathe::scene::BodySource::Composition(_) => "body: 2D composition".into(),
        },
        NodeKind::Import(i) => format!("import: {}", i.path.display()),
        NodeKind::Composite(c) => format!("composite: {:?}", c.op).to_lowercase(),
    }
}

enum TreeAction {
    Select(NodePath, bool),
    ToggleVisible(NodePath),
    Move(NodePath, Place),
}

fn tree_row(ui: &mut egui::Ui, node: &Node, path: NodePath, selection: &[NodePath], action: &mut Option<TreeAction>) {
    let row = ui.horizontal(|ui| {
        let eye = if node.visible { "hide" } else { "show" };
        if ui.small_button(eye).clicked() {
            *action = Some(TreeAction::ToggleVisible(path.clone()));
        }
        let text = if node.visible { RichText::new(&node.name) } else { RichText::new(&node.name).weak().italics() };
        // The name is the drag handle: a click selects, a drag carries the node's path.
        let r = ui.add(egui::Button::selectable(selection.contains(&path), text).sense(egui::Sense::click_and_drag()));
        r.dnd_set_drag_payload(path.clone());
        if r.dragged() {
            ui.ctx().set_cursor_icon(egui::CursorIcon::Grabbing);
        }
        if r.clicked() {
            let additive = ui.input(|i| i.modifiers.command || i.modifiers.shift);
            *action = Some(TreeAction::Select(path.clone(), additive));
        }
    });
    // Dropping onto a composite puts the node inside it (last); onto anything else, before it.
    let place = match &node.kind {
        NodeKind::Composite(c) => Place { parent: path.clone(), index: c.children.len() },
        _ => Place { parent: path[..path.len() - 1].to_vec(), index: path[path.len() - 1] },
    };
    drop_target(ui, &row.response, place, action);
    if let NodeKind::Composite(c) = &node.kind {
        ui.indent(("children", path.clone()), |ui| {
            for (i, child) in c.children.iter().enumerate() {
                let mut p = path.clone();
                p.push(i);
                tree_row(ui, child, p, selection, action);
            }
        });
    }
}

/// Marks `response` as a drop target for a dragged tree node, which goes to `place` when released.
fn drop_target(ui: &egui::Ui, response: &egui::Response, place: Place, action: &mut Option<TreeAction>) {
    let Some(from) = response.dnd_hover_payload::<NodePath>() else {
        return;
    };
    // Red where the drop would be refused: into the dragged composite itself or its subtree.
    let allowed = !place.parent.starts_with(&from);
    let stroke = egui::Stroke::new(2.0, if allowed { ui.visuals().selection.stroke.color } else { Color32::RED });
    ui.painter().rect_stroke(response.rect, 2.0, stroke, egui::StrokeKind::Inside);
    if let Some(from) = response.dnd_release_payload::<NodePath>() {
        *action = Some(TreeAction::Move((*from).clone(), place));
    }
}
