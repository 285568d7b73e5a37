//! lathe-ui: the interactive editor for lathe scenes. [`state::EditorState`] holds the scene, the
//! selection, undo history and files, with one method per edit (testable without a window);
//! [`panels::Editor`] draws it with egui; `main.rs` runs it with eframe.

pub mod camera_panel;
pub mod canvas_panels;
pub mod edit;
pub mod handles;
pub mod history;
pub mod light_panel;
pub mod panels;
pub mod pick;
pub mod profile_editor;
pub mod props;
pub mod screen;
pub mod state;
mod state_canvas;
pub mod undo_keys;
pub mod viewport;

pub use panels::Editor;
pub use state::{EditorState, Notice};
