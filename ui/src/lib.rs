//! lathe-ui: the interactive editor for lathe scenes. [`state::EditorState`] holds the scene, the
//! selection, undo history and files, with one method per edit (testable without a window);
//! [`panels::Editor`] draws it with egui; `main.rs` runs it with eframe.

pub mod edit;
pub mod history;
pub mod panels;
pub mod props;
pub mod state;
pub mod viewport;

pub use panels::Editor;
pub use state::{EditorState, Notice};
