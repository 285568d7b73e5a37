//! The editor driven through its widgets by label, as a user would, without a window or GPU.

use std::path::Path;

use egui::accesskit::Role;
use egui::{Key, Modifiers};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use lathe::scene::NodeKind;
use lathe::{Op, Scene};
use lathe_ui::{Editor, EditorState, Notice};

fn harness(scene: Scene) -> Harness<'static, Editor> {
    let editor = Editor::new(EditorState::new(scene, Path::new(".")));
    let mut h =
        Harness::builder().with_size(egui::vec2(1200.0, 720.0)).build_ui_state(|ui, e: &mut Editor| e.ui(ui), editor);
    h.run();
    h
}

fn click(h: &mut Harness<'static, Editor>, label: &str) {
    h.get_by_label(label).click();
    h.run();
}

/// Replaces the text of the text field labelled `label` with `text`.
fn set_field(h: &mut Harness<'static, Editor>, label: &str, text: &str) {
    h.get_by_role_and_label(Role::TextInput, label).click();
    h.run();
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.run();
    h.get_by_role_and_label(Role::TextInput, label).type_text(text);
    h.run();
}

fn positions(h: &Harness<'static, Editor>) -> Vec<[f64; 3]> {
    h.state()
        .state
        .evaluation
        .as_ref()
        .map(|e| e.merged.positions.iter().map(|p| p.to_array()).collect())
        .unwrap_or_default()
}

#[test]
fn cylinder_minus_sphere_through_the_ui_is_a_valid_composite() {
    let mut h = harness(Scene::default());
    click(&mut h, "+ cylinder");
    click(&mut h, "+ sphere");
    click(&mut h, "cylinder");
    h.get_by_label("sphere").click_modifiers(Modifiers::COMMAND);
    h.run();
    assert_eq!(h.state().state.selection, vec![vec![0], vec![1]]);
    click(&mut h, "Difference");
    let s = &h.state().state;
    assert_eq!(s.notice, None);
    assert_eq!(s.scene.nodes.len(), 1);
    let NodeKind::Composite(c) = &s.scene.nodes[0].kind else { panic!("no composite: {:?}", s.scene.nodes[0].kind) };
    assert_eq!(c.op, Op::Difference);
    assert_eq!(c.children.iter().map(|n| n.name.as_str()).collect::<Vec<_>>(), ["cylinder", "sphere"]);
    let e = s.evaluation.as_ref().unwrap();
    assert!(!e.merged.triangles.is_empty() && e.merged.validity().is_solid());
    assert!(h.query_by_label_contains("valid solid").is_some());
    assert!(h.state().viewport.error.is_none() && h.state().viewport.frame_ms > 0.0);
}

#[test]
fn width_edit_changes_the_mesh_and_undo_redo_restore_it_exactly() {
    let mut h = harness(Scene::default());
    click(&mut h, "+ cylinder");
    let (scene0, mesh0) = (h.state().state.scene.clone(), positions(&h));
    set_field(&mut h, "Width", "2.5");
    click(&mut h, "Apply");
    let (scene1, mesh1) = (h.state().state.scene.clone(), positions(&h));
    assert_ne!(scene1, scene0);
    assert_ne!(mesh1, mesh0);
    assert!(h.state().state.title().ends_with('*'));

    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(h.state().state.scene, scene0);
    assert_eq!(positions(&h), mesh0);
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run();
    assert_eq!(h.state().state.scene, scene1);
    assert_eq!(positions(&h), mesh1);
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene, scene0);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    h.run();
    assert_eq!(h.state().state.scene, scene1);
}

#[test]
fn too_few_segments_are_refused_with_a_visible_reason() {
    let mut h = harness(Scene::default());
    click(&mut h, "+ sphere");
    let before = h.state().state.scene.clone();
    set_field(&mut h, "Segments", "2");
    click(&mut h, "Apply");
    assert!(h.query_by_label_contains("refused: segments: 2 segments is too few").is_some());
    assert!(h.query_by_label_contains("use at least 3").is_some());
    assert_eq!(h.state().state.scene, before);
    set_field(&mut h, "Segments", "12");
    click(&mut h, "Apply");
    assert!(h.query_by_label_contains("refused").is_none());
    let NodeKind::Body(b) = &h.state().state.scene.nodes[0].kind else { panic!("not a body") };
    assert_eq!(b.segments.get(), 12);
}

#[test]
fn opening_a_broken_file_shows_the_error_and_keeps_the_scene() {
    let dir = std::env::temp_dir().join(format!("lathe-ui-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("broken.json");
    std::fs::write(&bad, "{\"version\": 1, \"nodes\": [{\"name\": 3}]}").unwrap();
    let mut h = harness(Scene::default());
    click(&mut h, "+ torus");
    let before = h.state().state.scene.clone();
    set_field(&mut h, "Scene file", &bad.display().to_string());
    click(&mut h, "Open");
    assert!(matches!(&h.state().state.notice, Some(Notice::Error(m)) if m.contains("open failed")));
    assert!(h.query_by_label_contains("open failed").is_some());
    assert_eq!(h.state().state.scene, before);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_demo_scene_opens_and_renders() {
    let mut h = harness(lathe::scene::demo_scene().unwrap());
    h.run();
    let e = &h.state();
    assert_eq!(e.state.scene.nodes.len(), 3);
    assert!(e.state.notice.is_none(), "{:?}", e.state.notice);
    assert!(e.viewport.error.is_none() && e.viewport.frame_ms > 0.0);
    assert!(h.query_by_label("goblet").is_some());
}

fn pointer(h: &Harness<'static, Editor>, pos: egui::Pos2, pressed: Option<bool>) {
    h.event(egui::Event::PointerMoved(pos));
    if let Some(pressed) = pressed {
        h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
    }
}

#[test]
fn viewport_drag_orbits_wheel_zooms_and_f_frames() {
    let mut h = harness(lathe::scene::demo_scene().unwrap());
    let cam0 = h.state().viewport.camera.clone().unwrap();
    let centre = egui::pos2(650.0, 360.0);
    pointer(&h, centre, Some(true));
    h.run();
    for i in 1..=5 {
        pointer(&h, centre + egui::vec2(12.0 * i as f32, 4.0 * i as f32), None);
        h.run();
    }
    pointer(&h, centre + egui::vec2(60.0, 20.0), Some(false));
    h.run();
    let cam1 = h.state().viewport.camera.clone().unwrap();
    assert_ne!(cam1.position, cam0.position, "drag did not orbit");
    assert!((cam1.distance() - cam0.distance()).abs() < 1e-9 * cam0.distance(), "orbit changed the distance");
    assert_eq!(cam1.target, cam0.target);

    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 120.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers: Modifiers::NONE,
    });
    h.run();
    let cam2 = h.state().viewport.camera.clone().unwrap();
    assert!(cam2.distance() < cam1.distance(), "wheel did not zoom in");

    h.key_press(Key::F);
    h.run();
    let cam3 = h.state().viewport.camera.clone().unwrap();
    assert_ne!(cam3.target, cam2.target, "F did not frame the scene");
    assert!(h.state().viewport.frame_ms > 0.0);
}

#[test]
fn duplicate_hide_and_delete_from_the_tree() {
    let mut h = harness(Scene::default());
    click(&mut h, "+ vase");
    click(&mut h, "Duplicate");
    let names: Vec<String> = h.state().state.scene.nodes.iter().map(|n| n.name.clone()).collect();
    assert_eq!(names, ["vase", "vase copy"]);
    let tris = h.state().state.evaluation.as_ref().unwrap().merged.triangles.len();
    h.get_all_by_label("hide").next().unwrap().click();
    h.run();
    assert!(!h.state().state.scene.nodes[0].visible);
    assert_eq!(h.state().state.evaluation.as_ref().unwrap().merged.triangles.len() * 2, tris);
    click(&mut h, "vase copy");
    click(&mut h, "Delete");
    assert_eq!(h.state().state.scene.nodes.len(), 1);
    click(&mut h, "show");
    assert!(h.state().state.scene.nodes[0].visible);
}
