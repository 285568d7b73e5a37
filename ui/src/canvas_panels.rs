//! The sections under the properties form: the drag-edited node values, the light, and the view
//! with its cameras.

use crate::camera_panel::camera_panel;
use crate::light_panel::light_panel;
use crate::props::extra_properties;
use crate::state::EditorState;
use crate::viewport::Viewport;

/// Draws the sections one below the other.
pub fn side_sections(ui: &mut egui::Ui, state: &mut EditorState, viewport: &mut Viewport) {
    extra_properties(ui, state);
    ui.separator();
    egui::CollapsingHeader::new("Light").default_open(true).show(ui, |ui| light_panel(ui, state));
    egui::CollapsingHeader::new("View and cameras").default_open(true).show(ui, |ui| camera_panel(ui, state, viewport));
}
