//! Smoke test of the real editor binary: started on an Xvfb display with the eframe glow backend
//! on Mesa, it waits until the demo scene's evaluation is on screen, captures the real GL
//! framebuffer (`--screenshot`), and exits. The test checks that the viewport region shows a
//! rendered scene, not a blank or single-colour area. Xvfb missing is a failure, not a skip:
//! `bash tests/run.sh` installs it.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use lathe::render::Frame;

/// How long the editor may take to start, evaluate, draw and write the screenshot (debug builds
/// on a shared machine are slow; this bounds a hang, it does not measure speed).
const APP_DEADLINE: Duration = Duration::from_secs(240);

/// Kills the child when dropped, so a failing assertion leaves no X server behind.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn on_path(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|d| d.join(program)).find(|p| p.is_file())
}

/// Starts Xvfb on a free display (it picks one and tells us through `-displayfd`).
fn start_xvfb() -> (Killed, String) {
    let xvfb = on_path("Xvfb").unwrap_or_else(|| {
        panic!(
            "Xvfb is not installed: run `bash tests/run.sh`, which installs xvfb, libgl1-mesa-dri, libegl1 and libgl1"
        )
    });
    let mut child = Command::new(xvfb)
        .args(["-displayfd", "1", "-screen", "0", "1280x800x24", "-nolisten", "tcp"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("Xvfb starts");
    let stdout = child.stdout.take().expect("Xvfb's stdout");
    let server = Killed(child);
    let mut line = String::new();
    BufReader::new(stdout).read_line(&mut line).expect("Xvfb reports its display");
    let number = line.trim();
    assert!(!number.is_empty() && number.chars().all(|c| c.is_ascii_digit()), "Xvfb said {line:?}");
    (server, format!(":{number}"))
}

fn run_editor(display: &str, dir: &Path, screenshot: &Path) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_lathe-ui"));
    cmd.arg("--screenshot")
        .arg(screenshot)
        .env("DISPLAY", display)
        .env_remove("WAYLAND_DISPLAY")
        // Mesa's software rasterizer: there is no GPU under Xvfb.
        .env("LIBGL_ALWAYS_SOFTWARE", "1")
        // Keep the user's config and recovery file out of it.
        .env("XDG_CONFIG_HOME", dir.join("config"))
        .env("TMPDIR", dir)
        .env("LATHE_UI_DIALOGS", "typed")
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let child = cmd.spawn().expect("the editor binary starts");
    let mut app = Killed(child);
    let start = Instant::now();
    let status = loop {
        if let Some(status) = app.0.try_wait().expect("wait for the editor") {
            break status;
        }
        assert!(start.elapsed() < APP_DEADLINE, "the editor did not write its screenshot within {APP_DEADLINE:?}");
        std::thread::sleep(Duration::from_millis(100));
    };
    let mut err = String::new();
    if let Some(mut e) = app.0.stderr.take() {
        let _ = std::io::Read::read_to_string(&mut e, &mut err);
    }
    assert!(status.success(), "the editor failed ({status}): {err}");
}

#[test]
fn the_real_editor_draws_the_demo_scene_under_xvfb() {
    let dir = std::env::temp_dir().join(format!("lathe-ui-smoke-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("editor.png");
    let (_xvfb, display) = start_xvfb();
    run_editor(&display, &dir, &shot);

    let frame = Frame::decode_png(&std::fs::read(&shot).expect("the screenshot was written")).unwrap();
    assert!(frame.width >= 1000 && frame.height >= 600, "window is {}×{}", frame.width, frame.height);
    // The viewport is the centre panel, between the tree (left) and the properties (right).
    let (x0, x1) = (frame.width * 3 / 10, frame.width * 7 / 10);
    let (y0, y1) = (frame.height / 5, frame.height * 4 / 5);
    let mut counts = std::collections::HashMap::<[u8; 4], usize>::new();
    for y in y0..y1 {
        for x in x0..x1 {
            *counts.entry(frame.pixel(x, y).unwrap()).or_default() += 1;
        }
    }
    let total = ((x1 - x0) * (y1 - y0)) as usize;
    let background = counts.values().copied().max().unwrap_or(0);
    let not_background = total - background;
    assert!(counts.len() >= 64, "only {} distinct colours in the viewport: is it blank?", counts.len());
    assert!(
        not_background * 20 >= total,
        "{not_background} of {total} viewport pixels differ from the most common colour: the bodies are not drawn"
    );
    // The editor closed cleanly: no recovery file is left for the next start.
    assert!(!dir.join("lathe-ui-recovery.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
