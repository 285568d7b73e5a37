//! The editor while evaluations run: a big boolean cancelled from the status bar, the frame in
//! which a result arrives, the priority of the evaluation while the view moves, and the prompt
//! when the window is closed with unsaved edits.

use std::path::{Path, PathBuf};
use std::time::Duration;

use egui::{Pos2, ViewportCommand, ViewportEvent, ViewportId};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use lathe::scene::{Body, Composite, Node, NodeKind, Segments};
use lathe::{Op, Scene};
use lathe_ui::priority::{nice_of, YIELDING_NICE};
use lathe_ui::Editor;

mod editor_support;
use editor_support::{settle, tmp};

fn harness(scene: Scene, name: &str) -> Harness<'static, Editor> {
    editor_support::harness(scene, egui::vec2(1000.0, 640.0), name)
}

/// A union of `n` overlapping spheres: one composite node whose boolean takes long enough that a
/// cancel lands inside it.
fn big_union(n: usize, segments: u32) -> Node {
    let seg = Segments::new(segments).unwrap();
    let children = (0..n)
        .map(|i| {
            let mut s = Node::new(&format!("s{i}"), NodeKind::Body(Body::preset("sphere", seg)));
            let a = i as f64 * std::f64::consts::TAU / n as f64;
            s.transform.translate = [0.35 * a.cos(), 0.05 * i as f64, 0.35 * a.sin()];
            s
        })
        .collect();
    Node::new("big union", NodeKind::Composite(Composite { op: Op::Union, children }))
}

#[test]
fn a_big_boolean_is_cancelled_inside_the_kernel_and_the_last_good_state_stays() {
    let mut h = harness(Scene::default(), "cancel-boolean");
    h.get_by_label("+ cone").click();
    settle(&mut h);
    let (good, rev) = (h.state().state.scene.clone(), h.state().state.revision);
    let cached_before = h.state().state.cached_nodes().expect("idle evaluator");
    let mut next = good.clone();
    next.nodes.push(big_union(16, 256));
    h.state_mut().state.commit(next, None);
    // Frames until the status bar shows the composite being built: every sphere is done, the
    // boolean runs.
    loop {
        h.step();
        let p = h.state().state.progress().expect("still evaluating");
        if p.current.contains("big union") {
            break;
        }
        assert!(p.total == 0 || p.done < p.total, "the evaluation finished before its boolean was seen: {p:?}");
        std::thread::sleep(Duration::from_millis(1));
    }
    // The Cancel button sits after the progress text, which changes length from frame to frame: a
    // click aimed at where it was may land beside it, so aim again (a few frames at most).
    for _ in 0..5 {
        h.get_by_label("Cancel evaluation").click();
        h.step();
        if !h.state().state.is_evaluating() {
            break;
        }
    }
    let s = &mut h.state_mut().state;
    assert!(!s.is_evaluating());
    assert_eq!((&s.scene, s.revision), (&good, rev), "back to the last good state at once");
    s.wait_for_evaluation();
    // The sixteen spheres were built and kept; the union was not: the kernel stopped inside it.
    // (Cancelled only between nodes, it would have finished and been cached: 17.)
    assert_eq!(s.cached_nodes(), Some(cached_before + 16));
    h.run();
    assert!(h.query_by_label_contains("evaluation cancelled").is_some());
    assert_eq!(h.state().state.evaluation.as_ref().unwrap().nodes.len(), 1, "the cone is still shown");
    // The editor goes on: the next edit evaluates.
    h.get_by_label("+ torus").click();
    settle(&mut h);
    assert_eq!(h.state().state.evaluation.as_ref().unwrap().nodes.len(), 2);
}

/// Clicks `label` and waits for the evaluation it starts without running a frame, so the next
/// frame is the one in which the result arrives.
fn click_and_wait(h: &mut Harness<'static, Editor>, label: &str) {
    h.get_by_label(label).click();
    h.step();
    let rev = h.state().state.revision;
    h.state_mut().state.wait_for_evaluation();
    assert_ne!(h.state().state.revision, rev, "{label}: the result came in a frame before");
}

#[test]
fn the_frame_in_which_a_result_arrives_builds_no_shadow_map() {
    let mut h = harness(Scene::default(), "arrival");
    // One pass per frame: a new tree row makes egui run the frame again (a discarded first pass),
    // and that second pass polls the worker too, so a quick evaluation could arrive inside the
    // click's own frame instead of the next one.
    h.ctx.options_mut(|o| o.max_passes = std::num::NonZeroUsize::MIN);
    for preset in ["vase", "bowl"] {
        click_and_wait(&mut h, &format!("+ {preset}"));
        let before = h.state().viewport.shadow_builds();
        h.step();
        assert_eq!(h.state().viewport.shadow_builds(), before, "the arrival frame of {preset} built a shadow map");
        assert!(h.state().viewport.frame.is_some());
    }
    // The counter does count: a result without the worker's map makes the frame build one.
    click_and_wait(&mut h, "+ cone");
    h.state_mut().state.prepared_shadow = None;
    let before = h.state().viewport.shadow_builds();
    h.step();
    assert_eq!(h.state().viewport.shadow_builds(), before + 1);
}

/// A named pipe as a mesh file: reading it blocks the evaluation until the test writes it.
fn fifo(dir: &Path) -> PathBuf {
    let f = dir.join("slow.obj");
    let status = std::process::Command::new("mkfifo").arg(&f).status().expect("mkfifo runs");
    assert!(status.success());
    f
}

#[test]
fn orbiting_while_an_evaluation_runs_lowers_its_priority_and_the_next_runs_normally() {
    let dir = tmp("priority");
    let slow = fifo(&dir);
    let mut h = harness(Scene::default(), "priority-h");
    h.get_by_label("+ bowl").click();
    settle(&mut h);
    h.state_mut().state.import_mesh(&slow);
    h.step();
    let threads = h.state().state.evaluation_threads().expect("an evaluation runs");
    assert!(!threads.is_lowered(), "nothing moved yet");
    // Away from the selected bowl's handles in the middle of the view: this drag orbits.
    let at = h.state().viewport.rect.unwrap().left_top() + egui::vec2(30.0, 30.0);
    let press = |h: &mut Harness<'static, Editor>, pos: Pos2, pressed: bool| {
        h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
    };
    h.event(egui::Event::PointerMoved(at));
    press(&mut h, at, true);
    h.step();
    for i in 1..6 {
        h.event(egui::Event::PointerMoved(at + egui::vec2(8.0 * i as f32, 0.0)));
        h.step();
    }
    assert!(threads.is_lowered(), "orbiting did not make the evaluation yield");
    let ids = threads.ids();
    assert!(!ids.is_empty());
    if let Some(n) = nice_of(ids[0]) {
        assert!(n >= YIELDING_NICE, "nice {n}");
    }
    press(&mut h, at + egui::vec2(40.0, 0.0), false);
    std::fs::write(&slow, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    settle(&mut h);
    // Undo drops the import (another evaluation would read the pipe again) and evaluates anew.
    assert!(h.state_mut().state.undo());
    let next = h.state().state.evaluation_threads().expect("the undo evaluates");
    assert!(!next.is_lowered(), "a new evaluation starts at normal priority");
    settle(&mut h);
    assert_eq!(h.state().state.scene.nodes.len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

fn request_close(h: &mut Harness<'static, Editor>) {
    h.input_mut().viewports.entry(ViewportId::ROOT).or_default().events.push(ViewportEvent::Close);
    h.step();
}

fn sent(h: &Harness<'static, Editor>, command: &ViewportCommand) -> bool {
    h.output().viewport_output.get(&ViewportId::ROOT).is_some_and(|v| v.commands.contains(command))
}

#[test]
fn closing_with_unsaved_edits_asks_cancel_keeps_the_editor_and_discard_closes() {
    let mut h = harness(Scene::default(), "close");
    // A clean editor closes without asking.
    request_close(&mut h);
    assert!(!sent(&h, &ViewportCommand::CancelClose));
    assert!(h.query_by_label_contains("changes that are not saved").is_none());

    h.get_by_label("+ capsule").click();
    settle(&mut h);
    request_close(&mut h);
    assert!(sent(&h, &ViewportCommand::CancelClose), "the close was not held back");
    h.run();
    assert!(h.query_by_label_contains("not saved. Save them before closing?").is_some());
    h.get_by_label("Cancel").click();
    h.run();
    assert!(!sent(&h, &ViewportCommand::Close));
    assert!(h.query_by_label_contains("changes that are not saved").is_none());
    assert_eq!(h.state().state.scene.nodes.len(), 1, "the editor stays with its scene");
    assert!(h.state().state.dirty);

    request_close(&mut h);
    assert!(sent(&h, &ViewportCommand::CancelClose));
    h.run();
    h.get_by_label("Discard").click();
    h.step();
    assert!(sent(&h, &ViewportCommand::Close), "discard did not close the window");
}
