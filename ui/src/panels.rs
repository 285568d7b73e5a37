//! The editor's panels: file bar (top), scene tree (left), properties (right), status (bottom) and
//! the viewport (centre), plus keyboard shortcuts. Each widget calls one [`EditorState`] method.

use egui::{Color32, Key, KeyboardShortcut, Modifiers, RichText, TextEdit};
use lathe::scene::{Node, NodeKind};
use lathe::Op;

use crate::edit::NodePath;
use crate::props::node_color;
use crate::state::{EditorState, Notice};
use crate::viewport::Viewport;

/// The whole editor: state plus viewport.
#[derive(Default)]
pub struct Editor {
    /// Scene, selection, history, files.
    pub state: EditorState,
    /// The 3D view.
    pub viewport: Viewport,
    /// The profile canvas of the selected body.
    pub profile_editor: crate::profile_editor::ProfileEditor,
}

impl Editor {
    /// An editor on `state`.
    pub fn new(state: EditorState) -> Editor {
        Editor { state, viewport: Viewport::default(), profile_editor: Default::default() }
    }

    /// Draws every panel into `ui` and handles shortcuts.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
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
        if shortcut(ui, Modifiers::COMMAND, Key::S) {
            self.state.save();
        }
        if shortcut(ui, Modifiers::COMMAND, Key::O) {
            self.state.open();
        }
        if !typing && ui.input(|i| i.key_pressed(Key::Delete)) && !self.state.selection.is_empty() {
            self.state.delete_selected();
        }
    }

    fn file_bar(&mut self, ui: &mut egui::Ui) {
        let s = &mut self.state;
        ui.horizontal(|ui| {
            let l = ui.label("Scene file");
            ui.add(TextEdit::singleline(&mut s.file_path).desired_width(220.0)).labelled_by(l.id);
            if ui.button("Open").on_hover_text("Ctrl+O").clicked() {
                s.open();
            }
            if ui.button("Save").on_hover_text("Ctrl+S").clicked() {
                s.save();
            }
            ui.separator();
            let l = ui.label("GLB file");
            ui.add(TextEdit::singleline(&mut s.export_path).desired_width(160.0)).labelled_by(l.id);
            if ui.button("Export GLB").clicked() {
                s.export_glb();
            }
            ui.separator();
            let (can_undo, can_redo) = s.can_undo_redo();
            if ui.add_enabled(can_undo, egui::Button::new("Undo")).on_hover_text("Ctrl+Z").clicked() {
                s.undo();
            }
            if ui.add_enabled(can_redo, egui::Button::new("Redo")).on_hover_text("Ctrl+Shift+Z / Ctrl+Y").clicked() {
                s.redo();
            }
            ui.label(if s.dirty { "* unsaved changes" } else { "no unsaved changes" });
        });
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.label(format!("{} · frame {:.1} ms", self.state.status(), self.viewport.frame_ms));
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
        });
        match action {
            Some(TreeAction::Select(p, additive)) => self.state.select(p, additive),
            Some(TreeAction::ToggleVisible(p)) => {
                self.state.toggle_visible(&p);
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
        let f = &mut s.props.fields;
        let mut submitted = false;
        egui::Grid::new("props").num_columns(2).show(ui, |ui| {
            if s.props.has_preset {
                submitted |= field(ui, "Width", &mut f.width);
                submitted |= field(ui, "Height", &mut f.height);
            }
            if s.props.has_segments {
                submitted |= field(ui, "Segments", &mut f.segments);
            }
            submitted |= triple(ui, "Translate", &mut f.translate);
            submitted |= triple(ui, "Rotate (deg)", &mut f.rotate);
            submitted |= triple(ui, "Scale", &mut f.scale);
        });
        if ui.button("Apply").on_hover_text("or Enter in a field").clicked() || submitted {
            s.apply_props();
        }
        for e in &s.props.errors {
            ui.label(RichText::new(format!("refused: {e}")).color(Color32::LIGHT_RED));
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

/// A labelled text field row; true when the user submitted it with Enter.
fn field(ui: &mut egui::Ui, label: &str, text: &mut String) -> bool {
    let l = ui.label(label);
    let r = ui.add(TextEdit::singleline(text).desired_width(90.0)).labelled_by(l.id);
    ui.end_row();
    entered(ui, &r)
}

/// A row of x, y, z text fields; true when one was submitted with Enter.
fn triple(ui: &mut egui::Ui, label: &str, texts: &mut [String; 3]) -> bool {
    let l = ui.label(label);
    let mut submitted = false;
    ui.horizontal(|ui| {
        for (axis, t) in ["x", "y", "z"].iter().zip(texts.iter_mut()) {
            let r = ui.add(TextEdit::singleline(t).desired_width(48.0)).labelled_by(l.id);
            submitted |= entered(ui, &r);
            r.on_hover_text(*axis);
        }
    });
    ui.end_row();
    submitted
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
}

fn tree_row(ui: &mut egui::Ui, node: &Node, path: NodePath, selection: &[NodePath], action: &mut Option<TreeAction>) {
    ui.horizontal(|ui| {
        let eye = if node.visible { "hide" } else { "show" };
        if ui.small_button(eye).clicked() {
            *action = Some(TreeAction::ToggleVisible(path.clone()));
        }
        let text = if node.visible { RichText::new(&node.name) } else { RichText::new(&node.name).weak().italics() };
        let r = ui.selectable_label(selection.contains(&path), text);
        if r.clicked() {
            let additive = ui.input(|i| i.modifiers.command || i.modifiers.shift);
            *action = Some(TreeAction::Select(path.clone(), additive));
        }
    });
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
