//! The view panel: view presets (with their Blender keys), frame and reset, shading mode and
//! display toggles, and the scene's named cameras (add from the view, switch, rename, update,
//! delete).

use egui::{RichText, TextEdit};
use lathe::render::Shading;
use lathe::scene::{Projection, ViewPreset};

use crate::state::EditorState;
use crate::viewport::Viewport;

/// Draws the view and cameras sections.
pub fn camera_panel(ui: &mut egui::Ui, state: &mut EditorState, viewport: &mut Viewport) {
    ui.label("View");
    ui.horizontal_wrapped(|ui| {
        for (label, key, preset) in
            [("Front", "1", ViewPreset::Front), ("Side", "3", ViewPreset::Right), ("Top", "7", ViewPreset::Top)]
        {
            if ui.button(label).on_hover_text(format!("key {key}; Ctrl+{key} for the opposite side")).clicked() {
                viewport.view_preset(preset);
            }
        }
        if ui.button("Perspective").on_hover_text("key 9: from above the front right, perspective").clicked() {
            if let Some(Projection::Orthographic { .. }) = viewport.camera.as_ref().map(|c| c.projection) {
                viewport.toggle_projection();
            }
            viewport.view_preset(ViewPreset::Iso);
        }
        let ortho = matches!(viewport.camera.as_ref().map(|c| c.projection), Some(Projection::Orthographic { .. }));
        if ui.selectable_label(ortho, "Orthographic").on_hover_text("key 5").clicked() {
            viewport.toggle_projection();
        }
        if ui.button("Frame all").on_hover_text("key F").clicked() {
            viewport.frame_all();
        }
        if ui.button("Reset view").on_hover_text("key 0: back to the active camera").clicked() {
            viewport.reset_view(&state.scene);
        }
    });
    ui.horizontal(|ui| {
        ui.label("Shading");
        let d = &mut viewport.display;
        for (label, s) in [("Gouraud", Shading::Gouraud), ("Flat", Shading::Flat), ("Phong", Shading::Phong)] {
            ui.selectable_value(&mut d.shading, s, label);
        }
    });
    ui.horizontal_wrapped(|ui| {
        let d = &mut viewport.display;
        ui.checkbox(&mut d.shadows, "Shadows");
        ui.checkbox(&mut d.ground, "Ground");
        ui.checkbox(&mut d.wireframe, "Wireframe");
    });
    ui.separator();
    ui.label("Cameras");
    let cameras = state.scene.cameras.clone();
    let active = state.scene.active_camera.clone();
    if cameras.is_empty() {
        ui.label(RichText::new("none: the view starts framed on the scene").weak());
    }
    for c in &cameras {
        let is_active = active.as_deref() == Some(c.name.as_str());
        if ui.selectable_label(is_active, format!("camera: {}", c.name)).clicked() && state.activate_camera(&c.name) {
            viewport.camera = Some(c.clone());
        }
    }
    ui.horizontal_wrapped(|ui| {
        if ui.button("Add camera from view").clicked() {
            if let Some(view) = viewport.camera.clone() {
                state.add_camera(lathe::scene::Camera { name: "camera".into(), ..view });
            }
        }
        let Some(name) = active.clone() else { return };
        if ui.button("Update from view").on_hover_text(format!("move {name:?} to the current view")).clicked() {
            if let Some(view) = viewport.camera.clone() {
                state.update_camera(&name, &view);
            }
        }
        if ui.button("Delete camera").on_hover_text(format!("delete {name:?}")).clicked() {
            state.delete_camera(&name);
        }
    });
    if let Some(name) = active {
        let id = egui::Id::NULL.with(("camera rename", &name));
        let mut text = ui.data(|d| d.get_temp::<String>(id)).unwrap_or_else(|| name.clone());
        ui.horizontal(|ui| {
            let l = ui.label("Camera name");
            let r = ui.add(TextEdit::singleline(&mut text).desired_width(110.0)).labelled_by(l.id);
            let submit = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if ui.button("Rename").clicked() || submit {
                state.rename_camera(&name, &text);
            }
        });
        ui.data_mut(|d| d.insert_temp(id, text));
    }
}
