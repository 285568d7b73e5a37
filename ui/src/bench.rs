//! `lathe-ui --bench`: the editor's responsiveness without a window. It drives [`Editor::ui`]
//! through a headless egui context at 1280×720 (layout, the software-rendered viewport, texture
//! updates; everything but the GPU upload) and reports, against the budgets:
//! UI frame time while orbiting, UI frame time while a long evaluation runs on the worker, and the
//! latency from a width edit to the frame that shows its new image.

use std::time::{Duration, Instant};

use egui::{Pos2, RawInput, Rect, Vec2};
use lathe::scene::{demo_scene, Body, Composite, Node, NodeKind, Segments};
use lathe::{Op, Scene};

use crate::{Editor, EditorState};

/// The per-frame budget (30 fps).
const FRAME_BUDGET_MS: f64 = 33.3;
/// Spheres in the union the evaluation-time frames are measured during.
const HEAVY_SPHERES: usize = 16;
/// The viewport size the budgets are for (pixels per point is 1 headless).
const VIEWPORT: Vec2 = Vec2::new(1280.0, 720.0);
/// The edit → image budget.
const EDIT_BUDGET_MS: f64 = 100.0;
/// Longest the bench waits for one evaluation.
const EVAL_CAP: Duration = Duration::from_secs(120);

/// Frame-time summary in milliseconds.
struct Times(Vec<f64>);

impl Times {
    fn mean(&self) -> f64 {
        self.0.iter().sum::<f64>() / self.0.len().max(1) as f64
    }
    fn quantile(&self, q: f64) -> f64 {
        let mut v = self.0.clone();
        v.sort_by(f64::total_cmp);
        v.get(((v.len() as f64 - 1.0) * q).round() as usize).copied().unwrap_or(0.0)
    }
    fn line(&self, what: &str) -> String {
        let p95 = self.quantile(0.95);
        format!(
            "{what}: {} frames, mean {:.1} ms, p95 {p95:.1} ms, max {:.1} ms; p95 / budget {FRAME_BUDGET_MS} ms = {:.2}",
            self.0.len(),
            self.mean(),
            self.quantile(1.0),
            p95 / FRAME_BUDGET_MS
        )
    }
}

struct Headless {
    ctx: egui::Context,
    editor: Editor,
    /// Where the simulated orbit drag's pointer is, while the button is held.
    pointer: Option<Pos2>,
    /// The window size in points.
    screen: Vec2,
}

/// Points the simulated pointer moves per orbiting frame (about 1.4° of orbit).
const ORBIT_STEP: f32 = 4.0;

impl Headless {
    /// One UI frame; with `orbit`, the frame's input continues a left-button drag across the
    /// viewport, exactly as a user orbiting sends it (the first such frame presses the button in
    /// the viewport's centre, the first frame without `orbit` releases it).
    fn frame(&mut self, orbit: bool) -> f64 {
        let mut events = Vec::new();
        let button = |pos, pressed| egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        };
        match (orbit, self.pointer) {
            (true, None) => {
                let at = self.editor.viewport.rect.map_or(Pos2::new(640.0, 360.0), |r| r.center());
                events.extend([egui::Event::PointerMoved(at), button(at, true)]);
                self.pointer = Some(at);
            }
            (true, Some(at)) => {
                // Back and forth, so the pointer stays inside the viewport however long it runs.
                let forth = (self.ctx.cumulative_frame_nr() / 40).is_multiple_of(2);
                let next = at + Vec2::new(if forth { ORBIT_STEP } else { -ORBIT_STEP }, 0.0);
                events.push(egui::Event::PointerMoved(next));
                self.pointer = Some(next);
            }
            (false, Some(at)) => {
                events.push(button(at, false));
                self.pointer = None;
            }
            (false, None) => {}
        }
        let input =
            RawInput { screen_rect: Some(Rect::from_min_size(Pos2::ZERO, self.screen)), events, ..Default::default() };
        let start = Instant::now();
        let editor = &mut self.editor;
        let _ = self.ctx.run_ui(input, |ui| editor.ui(ui));
        start.elapsed().as_secs_f64() * 1e3
    }
}

fn heavy_scene(base: &Scene, spheres: usize, segments: u32) -> Scene {
    let mut scene = base.clone();
    let seg = Segments::new(segments).unwrap_or_default();
    let children = (0..spheres)
        .map(|i| {
            let mut n = Node::new(&format!("s{i}"), NodeKind::Body(Body::preset("sphere", seg)));
            let a = i as f64 * std::f64::consts::TAU / spheres as f64;
            n.transform.translate = [0.35 * a.cos(), 0.5 + 0.05 * i as f64, 0.35 * a.sin()];
            n
        })
        .collect();
    scene.nodes.push(Node::new("heavy", NodeKind::Composite(Composite { op: Op::Union, children })));
    scene
}

/// Runs the benchmark and returns its report.
pub fn run() -> Result<String, String> {
    let demo = demo_scene().map_err(|e| format!("the demo scene did not load: {e}"))?;
    let mut h = Headless {
        ctx: egui::Context::default(),
        editor: Editor::new(EditorState::new(demo.clone(), ".".as_ref())),
        pointer: None,
        screen: Vec2::new(1280.0, 720.0),
    };
    h.editor.dialogs = crate::dialogs::FileDialogs::typed_only("benchmark");
    for _ in 0..5 {
        h.frame(false);
    }
    // Grow the window until the viewport itself (between the panels) is 1280×720 pixels.
    if let Some(rect) = h.editor.viewport.rect {
        h.screen += VIEWPORT - rect.size();
    }
    for _ in 0..5 {
        h.frame(false);
    }
    let shown = h.editor.viewport.rect.map_or(Vec2::ZERO, |r| r.size());
    let mut out = vec![format!(
        "lathe-ui bench: headless egui, window {:.0}×{:.0}, viewport {:.0}×{:.0} pixels, demo scene",
        h.screen.x, h.screen.y, shown.x, shown.y
    )];

    let idle = Times((0..60).map(|_| h.frame(true)).collect());
    out.push(idle.line("orbiting by a drag (half resolution or coarser while navigating), no evaluation running"));
    h.frame(false);
    let full = Times(
        (0..30)
            .map(|_| {
                if let Some(cam) = &mut h.editor.viewport.camera {
                    cam.orbit(0.02, 0.0);
                }
                h.frame(false)
            })
            .collect(),
    );
    out.push(full.line("camera moving at full resolution (no drag)"));

    // Two long evaluations (different segment counts, so the second is no cache hit): frames
    // with the viewport re-rendering each time (orbit), then frames with a still camera, which
    // show what the worker leaves of the UI thread.
    // Big enough (about a second on 2 cores) that the frames during it are a sample, not a few.
    for (segments, orbit) in [(384, true), (392, false)] {
        h.editor.state.commit(heavy_scene(&demo, HEAVY_SPHERES, segments), None);
        let start = Instant::now();
        let mut during = Vec::new();
        let mut builds = h.editor.viewport.shadow_builds();
        let mut arrival = None;
        while h.editor.state.is_evaluating() && start.elapsed() < EVAL_CAP {
            let revision = h.editor.state.revision;
            builds = h.editor.viewport.shadow_builds();
            during.push(h.frame(orbit));
            if h.editor.state.revision != revision {
                arrival = during.last().copied();
            }
        }
        if h.editor.state.is_evaluating() {
            return Err(format!("the heavy evaluation did not finish within {EVAL_CAP:?}"));
        }
        if let Some(crate::Notice::Error(e)) = &h.editor.state.notice {
            return Err(format!("the heavy evaluation failed: {e}"));
        }
        let what = if orbit { "orbiting while an evaluation runs" } else { "still camera while an evaluation runs" };
        out.push(format!(
            "{} (union of {HEAVY_SPHERES} spheres × {segments} segments: {:.0} ms on the worker)",
            Times(during).line(what),
            h.editor.state.eval_ms
        ));
        out.push(format!(
            "  frame in which its result arrives: {}; shadow maps built on the UI thread in it: {}",
            arrival.map_or("none seen".into(), |ms| format!(
                "{ms:.1} ms, / budget {FRAME_BUDGET_MS} ms = {:.2}",
                ms / FRAME_BUDGET_MS
            )),
            h.editor.viewport.shadow_builds() - builds
        ));
        h.editor.state.undo();
        h.editor.state.wait_for_evaluation();
    }

    // Width edit of a preset body → the frame that shows the new mesh.
    h.editor.state.add_preset("cylinder");
    h.editor.state.wait_for_evaluation();
    let last = h.editor.state.scene.nodes.len() - 1;
    h.editor.state.select(vec![last], false);
    h.frame(false);
    let mut latencies = Vec::new();
    for i in 0..10 {
        h.editor.state.props.fields.width = format!("{:.2}", 1.0 + 0.1 * i as f64);
        let rev = h.editor.state.revision;
        let start = Instant::now();
        h.editor.state.apply_props();
        while h.editor.state.revision == rev && start.elapsed() < EVAL_CAP {
            h.frame(false);
        }
        latencies.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let lat = Times(latencies);
    out.push(format!(
        "width edit → new image: {} edits, mean {:.1} ms, max {:.1} ms; max / budget {EDIT_BUDGET_MS} ms = {:.2}",
        lat.0.len(),
        lat.mean(),
        lat.quantile(1.0),
        lat.quantile(1.0) / EDIT_BUDGET_MS
    ));
    Ok(out.join("\n"))
}
