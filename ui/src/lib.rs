//! lathe-ui: the interactive editor for lathe scenes. [`state::EditorState`] holds the scene, the
//! selection, undo history and files, with one method per edit (testable without a window);
//! [`panels::Editor`] draws it with egui; `main.rs` runs it with eframe.

pub mod bench;
pub mod camera_panel;
pub mod canvas_panels;
pub mod dialogs;
pub mod edit;
pub mod files;
pub mod handles;
pub mod history;
pub mod light_panel;
pub mod panels;
pub mod pick;
pub mod priority;
pub mod profile_editor;
pub mod props;
pub mod recent;
pub mod screen;
pub mod state;
mod state_canvas;
pub mod undo_keys;
pub mod viewport;
pub mod worker;

pub use files::{Answer, Guarded};
pub use panels::Editor;
pub use state::{EditorState, Notice};
