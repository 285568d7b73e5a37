//! The light panel: kind (ambient / directional / point), direction or position, intensity and
//! colour of the direct and ambient light, shadows. Each change is committed; a drag of a value
//! coalesces into one undo step.

use egui::{DragValue, RichText};
use glam::DVec3;
use lathe::scene::LightKind;

use crate::state::EditorState;
use crate::undo_keys::{drag_key, end_drag};

/// Draws the light section and commits its changes.
pub fn light_panel(ui: &mut egui::Ui, state: &mut EditorState) {
    let before = state.scene.light.clone().unwrap_or_default();
    let mut light = before.clone();
    let mut released = false;
    ui.horizontal(|ui| {
        ui.label("Type");
        let kinds = [("Ambient", 0), ("Directional", 1), ("Point", 2)];
        let current = match light.kind {
            LightKind::Ambient => 0,
            LightKind::Directional { .. } => 1,
            LightKind::Point { .. } => 2,
        };
        for (label, k) in kinds {
            if ui.selectable_label(current == k, label).clicked() && current != k {
                light.kind = switch_kind(&light.kind, k);
                if k != 0 && light.intensity == 0.0 {
                    light.intensity = 0.85;
                    light.color = [1.0; 3];
                }
            }
        }
    });
    // The vector row sits above the grid: three values do not fit in a grid cell of a narrow panel.
    let directional = matches!(light.kind, LightKind::Directional { .. });
    if let LightKind::Directional { direction: v } | LightKind::Point { position: v } = &mut light.kind {
        ui.horizontal(|ui| {
            ui.label(if directional { "Direction" } else { "Position" });
            for (axis, c) in ["x", "y", "z"].into_iter().zip([&mut v.x, &mut v.y, &mut v.z]) {
                let r = ui.add(DragValue::new(c).speed(0.05).prefix(format!("{axis} ")).max_decimals(2));
                released |= r.drag_stopped() || r.lost_focus();
            }
        });
    }
    egui::Grid::new("light").num_columns(2).show(ui, |ui| {
        if !matches!(light.kind, LightKind::Ambient) {
            let l = ui.label("Intensity");
            let r = ui.add(DragValue::new(&mut light.intensity).range(0.0..=10.0).speed(0.01)).labelled_by(l.id);
            released |= r.drag_stopped();
            ui.end_row();
            let l = ui.label("Light colour");
            ui.color_edit_button_rgb(&mut light.color).labelled_by(l.id);
            ui.end_row();
        }
        let l = ui.label("Ambient intensity");
        let r = ui.add(DragValue::new(&mut light.ambient_intensity).range(0.0..=10.0).speed(0.01)).labelled_by(l.id);
        released |= r.drag_stopped();
        ui.end_row();
        let l = ui.label("Ambient colour");
        ui.color_edit_button_rgb(&mut light.ambient_color).labelled_by(l.id);
        ui.end_row();
    });
    if !matches!(light.kind, LightKind::Ambient) {
        ui.checkbox(&mut light.shadows, "Light casts shadows");
    }
    if let LightKind::Directional { direction } = light.kind {
        if direction == DVec3::ZERO {
            ui.label(
                RichText::new("refused: a directional light needs a non-zero direction")
                    .color(ui.visuals().error_fg_color),
            );
            return;
        }
    }
    if light != before {
        state.set_light(light, Some(&drag_key(ui, "light")));
    }
    if released {
        end_drag(ui, "light");
    }
}

/// `kind` turned into kind number `k` (0 ambient, 1 directional, 2 point), keeping a sensible
/// direction or position.
fn switch_kind(kind: &LightKind, k: usize) -> LightKind {
    let default_dir = DVec3::new(-0.4, -1.0, -0.6);
    match (kind, k) {
        (_, 0) => LightKind::Ambient,
        (LightKind::Point { position }, 1) => {
            LightKind::Directional { direction: if *position == DVec3::ZERO { default_dir } else { -*position } }
        }
        (_, 1) => LightKind::Directional { direction: default_dir },
        (LightKind::Directional { direction }, _) => {
            LightKind::Point { position: -direction.normalize_or_zero() * 10.0 }
        }
        _ => LightKind::Point { position: -default_dir.normalize() * 10.0 },
    }
}
