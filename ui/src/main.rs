//! `lathe-ui`: opens the editor on the embedded demo scene, or on the scene file given as argument.

use lathe_ui::{Editor, EditorState};

/// The eframe application: a thin shell that draws the [`Editor`] and keeps the title and autosave current.
struct App {
    editor: Editor,
    title: String,
    last_autosave: std::time::Instant,
}

/// Seconds between autosaves of a changed scene.
const AUTOSAVE_SECS: u64 = 5;

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.editor.ui(ui);
        let title = self.editor.state.title();
        if title != self.title {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
        if self.last_autosave.elapsed().as_secs() >= AUTOSAVE_SECS {
            self.last_autosave = std::time::Instant::now();
            if let Err(e) = self.editor.state.autosave() {
                self.editor.state.notice = Some(lathe_ui::Notice::Error(e));
            }
        }
        ui.ctx().request_repaint_after(std::time::Duration::from_secs(AUTOSAVE_SECS));
    }
}

fn main() -> std::process::ExitCode {
    let mut state = EditorState::demo();
    if let Some(path) = std::env::args().nth(1) {
        state.file_path = path;
        state.open();
    }
    if state.notice.is_none() && state.recovery_path.exists() {
        // A previous session left an autosaved copy: say where, before the next autosave replaces it.
        state.notice = Some(lathe_ui::Notice::Info(format!(
            "an autosaved scene from an earlier session is at {} (open it via the Scene file field)",
            state.recovery_path.display()
        )));
    }
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    let title = state.title();
    let app = App { editor: Editor::new(state), title: title.clone(), last_autosave: std::time::Instant::now() };
    match eframe::run_native(&title, options, Box::new(|_cc| Ok(Box::new(app)))) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lathe-ui: could not open a window: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
