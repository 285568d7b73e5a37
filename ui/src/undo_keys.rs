//! Coalescing keys for widget edits: every change during one drag of a value commits under the
//! same key (one undo step), and releasing the value or leaving its text field starts a new key,
//! so the next drag is a step of its own.

/// The current key for edits made by the widgets under `base`.
pub fn drag_key(ui: &egui::Ui, base: &str) -> String {
    let n = ui.data(|d| d.get_temp::<u64>(egui::Id::NULL.with(("undo key", base))).unwrap_or(0));
    format!("{base} #{n}")
}

/// Ends the current drag of `base`'s widgets: the next edit gets a new key.
pub fn end_drag(ui: &egui::Ui, base: &str) {
    ui.data_mut(|d| *d.get_temp_mut_or(egui::Id::NULL.with(("undo key", base)), 0u64) += 1);
}
