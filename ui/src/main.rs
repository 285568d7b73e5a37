//! `lathe-ui [SCENE.json] [--screenshot OUT.png]`: opens the editor on the embedded demo scene, or
//! on the scene file given. With `--screenshot`, it waits until the first evaluation is shown,
//! captures the real framebuffer (egui's `ViewportCommand::Screenshot`), writes it as PNG and
//! exits; the smoke test uses this under Xvfb. `lathe-ui --bench` prints the editor's frame
//! times and edit latency, measured without a window.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use lathe_ui::recent::RecentFiles;
use lathe_ui::{Editor, EditorState, Notice};

/// Seconds between autosaves of a changed scene.
const AUTOSAVE_SECS: u64 = 5;

/// Frames drawn with the evaluation in view before the screenshot is taken (the first frames
/// lay out panels; the texture upload needs one more).
const SCREENSHOT_AFTER_FRAMES: u32 = 3;

/// The screenshot request of `--screenshot`.
struct Screenshot {
    path: PathBuf,
    /// Frames drawn since the scene's evaluation was on screen.
    frames: u32,
    requested: bool,
    /// Set by the screenshot callback: whether writing the PNG worked.
    written: Arc<Mutex<Option<Result<(), String>>>>,
}

/// The eframe application: a thin shell that draws the [`Editor`] and keeps the title and autosave current.
struct App {
    editor: Editor,
    title: String,
    last_autosave: std::time::Instant,
    screenshot: Option<Screenshot>,
}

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
                self.editor.state.notice = Some(Notice::Error(e));
            }
        }
        if let Some(shot) = &mut self.screenshot {
            take_screenshot(ui.ctx(), shot, &self.editor);
        }
        ui.ctx().request_repaint_after(std::time::Duration::from_secs(AUTOSAVE_SECS));
    }
}

fn take_screenshot(ctx: &egui::Context, shot: &mut Screenshot, editor: &Editor) {
    if shot.written.lock().map(|w| w.is_some()).unwrap_or(true) {
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        return;
    }
    let shown = !editor.state.is_evaluating() && editor.state.evaluation.is_some() && editor.viewport.frame_ms > 0.0;
    if !shown || shot.requested {
        ctx.request_repaint();
        return;
    }
    shot.frames += 1;
    ctx.request_repaint();
    if shot.frames < SCREENSHOT_AFTER_FRAMES {
        return;
    }
    shot.requested = true;
    let (path, written, repaint) = (shot.path.clone(), shot.written.clone(), ctx.clone());
    let callback = egui::ScreenshotCallback::new(move |image: Arc<egui::ColorImage>| {
        let [w, h] = image.size;
        let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_srgba_unmultiplied()).collect();
        let frame = lathe::render::Frame {
            width: w as u32,
            height: h as u32,
            rgba,
            depth: vec![f32::INFINITY; w * h],
            stats: Default::default(),
        };
        let result = frame.write_png(&path).map_err(|e| e.to_string());
        if let Ok(mut slot) = written.lock() {
            *slot = Some(result);
        }
        repaint.request_repaint();
    });
    ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(callback));
}

/// Command-line options.
struct Args {
    scene: Option<PathBuf>,
    screenshot: Option<PathBuf>,
    bench: bool,
}

/// What `--help` prints.
const USAGE: &str = "usage: lathe-ui [SCENE.json] [--screenshot OUT.png] | lathe-ui --bench";

fn parse_args() -> Result<Args, String> {
    let mut args = Args { scene: None, screenshot: None, bench: false };
    let mut it = std::env::args_os().skip(1);
    while let Some(a) = it.next() {
        match a.to_str() {
            Some("--screenshot") => {
                args.screenshot = Some(it.next().ok_or("--screenshot needs a PNG path")?.into());
            }
            Some("--bench") => args.bench = true,
            Some("--help" | "-h") => return Err(USAGE.into()),
            Some(s) if s.starts_with("--") => return Err(format!("unknown option {s}; try --help")),
            _ if args.scene.is_none() => args.scene = Some(a.into()),
            _ => return Err("more than one scene file given; try --help".into()),
        }
    }
    Ok(args)
}

fn main() -> std::process::ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("lathe-ui: {e}");
            return std::process::ExitCode::from(2);
        }
    };
    if args.bench {
        return match lathe_ui::bench::run() {
            Ok(report) => {
                println!("{report}");
                std::process::ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("lathe-ui: bench failed: {e}");
                std::process::ExitCode::FAILURE
            }
        };
    }
    let mut state = EditorState::demo();
    if let Some(dir) = RecentFiles::default_dir() {
        let (recent, message) = RecentFiles::load(&dir);
        state.recent = recent;
        if let Some(m) = message {
            state.notice = Some(Notice::Error(m));
        }
    }
    if let Some(path) = &args.scene {
        state.open_file(path);
    }
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    let title = state.title();
    let mut editor = Editor::new(state);
    if args.screenshot.is_none() {
        editor.offer_recovery();
    }
    let written = Arc::new(Mutex::new(None));
    let screenshot =
        args.screenshot.map(|path| Screenshot { path, frames: 0, requested: false, written: written.clone() });
    let app = App { editor, title: title.clone(), last_autosave: std::time::Instant::now(), screenshot };
    let shooting = app.screenshot.is_some();
    match eframe::run_native(&title, options, Box::new(|_cc| Ok(Box::new(app)))) {
        Ok(()) => match written.lock().ok().and_then(|mut w| w.take()) {
            Some(Err(e)) => {
                eprintln!("lathe-ui: could not write the screenshot: {e}");
                std::process::ExitCode::FAILURE
            }
            None if shooting => {
                eprintln!("lathe-ui: the window closed before the screenshot was taken");
                std::process::ExitCode::FAILURE
            }
            _ => std::process::ExitCode::SUCCESS,
        },
        Err(e) => {
            eprintln!("lathe-ui: could not open a window: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
