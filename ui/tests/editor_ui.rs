//! The editor driven through its widgets by label, as a user would, without a window or GPU.

use std::path::{Path, PathBuf};

use egui::accesskit::Role;
use egui::{Key, Modifiers};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use lathe::scene::NodeKind;
use lathe::{Op, Scene};
use lathe_ui::{Editor, Notice};

mod editor_support;
use editor_support::{settle, tmp};

fn harness(scene: Scene) -> Harness<'static, Editor> {
    editor_support::harness(scene, egui::vec2(1200.0, 720.0), "recovery")
}

fn click(h: &mut Harness<'static, Editor>, label: &str) {
    h.get_by_label(label).click();
    settle(h);
}

/// Opens the File menu and clicks `item`.
fn menu(h: &mut Harness<'static, Editor>, item: &str) {
    click(h, "File");
    click(h, item);
}

/// Answers the typed-path prompt.
fn type_path(h: &mut Harness<'static, Editor>, path: &Path) {
    assert!(h.query_by_label_contains("type the path").is_some(), "no typed-path prompt");
    set_field(h, "Path", &path.display().to_string());
    click(h, "OK");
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

/// Types `text` into the value widget labelled `label` (a drag value: a click turns it into a text
/// field) and leaves it with Enter, which applies or refuses the value.
fn type_value(h: &mut Harness<'static, Editor>, label: &str, text: &str) {
    h.get_by_label(label).click();
    h.run();
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.run();
    // The text field that replaced the drag value has the keyboard focus.
    h.event(egui::Event::Text(text.into()));
    h.run();
    h.key_press(Key::Enter);
    settle(h);
}

fn keys(h: &mut Harness<'static, Editor>, m: Modifiers, k: Key) {
    h.key_press_modifiers(m, k);
    settle(h);
}

/// An OBJ with one triangle: it imports, but a boolean on it is refused (it is not closed).
fn open_obj(dir: &Path) -> PathBuf {
    let f = dir.join("sheet.obj");
    std::fs::write(&f, "v -2 -2 0\nv 2 -2 0\nv 0 2 0\nf 1 2 3\n").unwrap();
    f
}

fn positions(h: &Harness<'static, Editor>) -> Vec<[f64; 3]> {
    h.state()
        .state
        .evaluation
        .as_ref()
        .map(|e| e.merged.positions.iter().map(|p| p.to_array()).collect())
        .unwrap_or_default()
}

/// Adds a cylinder and a sphere, selects both (the cylinder first) and groups them by Difference.
fn cylinder_minus_sphere(h: &mut Harness<'static, Editor>) {
    click(h, "+ cylinder");
    click(h, "+ sphere");
    click(h, "cylinder");
    h.get_by_label("sphere").click_modifiers(Modifiers::COMMAND);
    settle(h);
    assert_eq!(h.state().state.selection, vec![vec![0], vec![1]]);
    click(h, "Difference");
}

#[test]
fn cylinder_minus_sphere_through_the_ui_is_a_valid_composite() {
    let mut h = harness(Scene::default());
    cylinder_minus_sphere(&mut h);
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
    type_value(&mut h, "Width", "2.5");
    let (scene1, mesh1) = (h.state().state.scene.clone(), positions(&h));
    assert_ne!(scene1, scene0);
    assert_ne!(mesh1, mesh0);
    assert!(h.state().state.title().ends_with('*'));

    keys(&mut h, Modifiers::COMMAND, Key::Z);
    assert_eq!(h.state().state.scene, scene0);
    assert_eq!(positions(&h), mesh0);
    keys(&mut h, Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    assert_eq!(h.state().state.scene, scene1);
    assert_eq!(positions(&h), mesh1);
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene, scene0);
    keys(&mut h, Modifiers::COMMAND, Key::Y);
    assert_eq!(h.state().state.scene, scene1);
}

#[test]
fn bad_typed_values_are_refused_with_a_visible_reason() {
    let mut h = harness(Scene::default());
    click(&mut h, "+ sphere");
    let before = h.state().state.scene.clone();
    // One widget per value: the drag value takes typing, and refuses (not clamps) a bad value.
    type_value(&mut h, "Segments", "2");
    assert!(h.query_by_label_contains("refused: segments: 2 segments is too few").is_some());
    assert!(h.query_by_label_contains("use at least 3").is_some());
    assert_eq!(h.state().state.scene, before);
    type_value(&mut h, "Width", "-1");
    assert!(h.query_by_label_contains("refused: width: -1 is not positive").is_some());
    assert_eq!(h.state().state.scene, before);
    type_value(&mut h, "Segments", "12");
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
    menu(&mut h, "Open…");
    assert!(h.query_by_label_contains("changes that are not saved").is_some());
    click(&mut h, "Discard");
    type_path(&mut h, &bad);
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
    settle(&mut h);
    assert!(!h.state().state.scene.nodes[0].visible);
    assert_eq!(h.state().state.evaluation.as_ref().unwrap().merged.triangles.len() * 2, tris);
    click(&mut h, "vase copy");
    click(&mut h, "Delete");
    assert_eq!(h.state().state.scene.nodes.len(), 1);
    click(&mut h, "show");
    assert!(h.state().state.scene.nodes[0].visible);
}

#[test]
fn save_as_and_open_through_the_menu_with_typed_paths() {
    let dir = tmp("save-open");
    let file = dir.join("cup.json");
    let mut h = harness(Scene::default());
    click(&mut h, "+ bowl");
    click(&mut h, "+ torus");
    let saved = h.state().state.scene.clone();
    keys(&mut h, Modifiers::COMMAND | Modifiers::SHIFT, Key::S);
    type_path(&mut h, &file);
    assert!(!h.state().state.dirty && file.exists());
    assert!(h.query_by_label_contains("no unsaved changes").is_some());
    assert_eq!(Scene::load(&file).unwrap(), saved);

    menu(&mut h, "New");
    assert!(h.state().state.scene.nodes.is_empty(), "nothing unsaved: no prompt");
    menu(&mut h, "Open…");
    type_path(&mut h, &file);
    let s = &h.state().state;
    assert_eq!(s.scene, saved);
    assert_eq!(s.evaluation.as_ref().unwrap().nodes.len(), 2);
    assert!(s.title().contains("cup.json") && !s.dirty);
    assert!(h.query_by_label_contains("opened").is_some());

    // Ctrl+S saves to the same file; the recent list has it once.
    click(&mut h, "+ cone");
    keys(&mut h, Modifiers::COMMAND, Key::S);
    assert_eq!(Scene::load(&file).unwrap(), h.state().state.scene);
    assert_eq!(h.state().state.recent.paths().len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn export_obj_and_stl_through_the_menu() {
    let dir = tmp("export");
    let mut h = harness(Scene::default());
    click(&mut h, "+ vase");
    let tris = h.state().state.evaluation.as_ref().unwrap().merged.triangles.len();
    for name in ["vase.obj", "vase.stl"] {
        let file = dir.join(name);
        menu(&mut h, "Export…");
        type_path(&mut h, &file);
        assert!(h.query_by_label_contains("exported").is_some(), "{name}: {:?}", h.state().state.notice);
        let back = lathe::io::read_mesh(&file, &Default::default()).unwrap();
        assert_eq!(back.mesh.triangles.len(), tris, "{name}");
    }
    assert!(dir.join("vase.mtl").exists(), "OBJ comes with its material library");
    menu(&mut h, "Export…");
    type_path(&mut h, &dir.join("vase.ply"));
    assert!(h.query_by_label_contains("export failed").is_some());
    std::fs::remove_dir_all(&dir).ok();
}

/// The Khronos glTF-Validator's report on `file` (installed by `tests/run.sh` into
/// `tests/node_modules`; the test fails, never skips, without it).
fn gltf_validator(file: &Path) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/js/validate_gltf.js");
    let out = std::process::Command::new("node")
        .arg(&script)
        .arg(file)
        .output()
        .unwrap_or_else(|e| panic!("cannot run `node` ({e}): run `bash tests/run.sh` to install the test tools"));
    let code = out.status.code().unwrap_or(-1);
    assert_ne!(code, 2, "glTF-Validator could not run: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("bad validator report ({e}): {text}"))
}

#[test]
fn a_composite_exported_as_gltf_and_glb_through_the_menu_passes_gltf_validator() {
    let dir = tmp("export-gltf");
    let mut h = harness(Scene::default());
    cylinder_minus_sphere(&mut h);
    let merged = h.state().state.evaluation.as_ref().unwrap().merged.clone();
    assert!(merged.validity().is_solid());
    for name in ["cut.glb", "cut.gltf"] {
        let file = dir.join(name);
        menu(&mut h, "Export…");
        type_path(&mut h, &file);
        assert!(h.query_by_label_contains("exported").is_some(), "{name}: {:?}", h.state().state.notice);
        let report = gltf_validator(&file);
        assert_eq!(report["issues"]["numErrors"], 0, "{name}: {report}");
        assert_eq!(report["issues"]["numWarnings"], 0, "{name}: {report}");
        // What a viewer gets back: the same triangles and one material per source body's colour.
        let back = lathe::io::read_mesh(&file, &Default::default()).unwrap();
        assert_eq!(back.mesh.triangles.len(), merged.triangles.len(), "{name}");
        let colours = |m: &lathe::Mesh| m.materials.values().map(|x| x.name.clone()).collect::<Vec<_>>();
        assert_eq!(colours(&back.mesh), ["cylinder", "sphere"], "{name}: both bodies' colours are kept");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn import_a_mesh_through_the_menu_then_a_boolean_on_it_is_refused_with_its_message() {
    let dir = tmp("import");
    let sheet = open_obj(&dir);
    let mut h = harness(Scene::default());
    click(&mut h, "+ cylinder");
    menu(&mut h, "Import mesh…");
    type_path(&mut h, &sheet);
    let s = &h.state().state;
    assert_eq!(s.scene.nodes.len(), 2, "{:?}", s.notice);
    let NodeKind::Import(i) = &s.scene.nodes[1].kind else { panic!("not an import: {:?}", s.scene.nodes[1]) };
    assert!(i.path.ends_with("sheet.obj") && i.path.is_absolute());
    assert_eq!(s.evaluation.as_ref().unwrap().nodes.len(), 2);
    let good = s.scene.clone();

    click(&mut h, "cylinder");
    h.get_by_label("sheet").click_modifiers(Modifiers::COMMAND);
    settle(&mut h);
    click(&mut h, "Difference");
    let s = &h.state().state;
    assert_eq!(s.scene, good, "the refused edit is rolled back");
    let Some(Notice::Error(m)) = &s.notice else { panic!("no message: {:?}", s.notice) };
    assert!(m.starts_with("edit refused"), "{m}");
    assert!(h.query_by_label_contains("edit refused").is_some());
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene.nodes.len(), 1, "undo skips the refused edit");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_recovery_offer_recovers_or_discards_the_autosaved_scene() {
    let dir = tmp("recover");
    let mut autosaved = Scene::default();
    let (s, _) = lathe_ui::edit::add_preset(&autosaved, "bowl").unwrap();
    autosaved = s;
    for recover in [true, false] {
        let mut h = harness(lathe::scene::demo_scene().unwrap());
        let recovery = dir.join("recovery.json");
        autosaved.save(&recovery).unwrap();
        h.state_mut().state.recovery_path = recovery.clone();
        h.state_mut().offer_recovery();
        settle(&mut h);
        assert!(h.query_by_label_contains("An autosaved scene from").is_some());
        assert!(h.query_by_label_contains(" UTC exists").is_some());
        click(&mut h, if recover { "Recover" } else { "Discard" });
        assert!(h.query_by_label_contains("An autosaved scene from").is_none());
        let s = &h.state().state;
        if recover {
            assert_eq!(s.scene, autosaved);
            assert!(s.dirty && s.title().contains("untitled"));
            assert!(h.query_by_label_contains("recovered").is_some());
        } else {
            assert_eq!(s.scene.nodes.len(), 3, "the demo scene stays");
            assert!(!recovery.exists(), "discard deletes the recovery file");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unsaved_changes_prompt_before_new_cancel_discard_and_save() {
    let dir = tmp("prompt");
    let mut h = harness(Scene::default());
    click(&mut h, "+ capsule");
    keys(&mut h, Modifiers::COMMAND, Key::N);
    assert!(h.query_by_label_contains("changes that are not saved").is_some());
    click(&mut h, "Cancel");
    assert!(h.query_by_label_contains("changes that are not saved").is_none());
    assert_eq!(h.state().state.scene.nodes.len(), 1, "cancel keeps the scene");

    // Save of an untitled scene asks for a file, then goes on with New.
    menu(&mut h, "New");
    click(&mut h, "Save");
    let file = dir.join("capsule.json");
    type_path(&mut h, &file);
    assert_eq!(Scene::load(&file).unwrap().nodes.len(), 1);
    assert!(h.state().state.scene.nodes.is_empty() && !h.state().state.dirty);

    click(&mut h, "+ torus");
    menu(&mut h, "New");
    click(&mut h, "Discard");
    assert!(h.state().state.scene.nodes.is_empty());
    assert_eq!(Scene::load(&file).unwrap().nodes.len(), 1, "discard wrote nothing");
    std::fs::remove_dir_all(&dir).ok();
}

/// A named pipe as a mesh file: reading it blocks the evaluation until the test writes it, so an
/// evaluation is reliably still running while the test clicks.
fn fifo(dir: &Path) -> PathBuf {
    let f = dir.join("slow.obj");
    let status = std::process::Command::new("mkfifo").arg(&f).status().expect("mkfifo runs");
    assert!(status.success());
    f
}

fn release(fifo: &Path) {
    std::fs::write(fifo, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
}

#[test]
fn a_cancelled_evaluation_leaves_the_last_good_state_and_the_ui_keeps_drawing() {
    let dir = tmp("cancel");
    let slow = fifo(&dir);
    let mut h = harness(Scene::default());
    click(&mut h, "+ bowl");
    let (good, rev) = (h.state().state.scene.clone(), h.state().state.revision);
    h.state_mut().state.import_mesh(&slow);
    h.run();
    // The evaluation is blocked on the pipe, yet frames keep coming and show its progress.
    assert!(h.state().state.is_evaluating());
    assert_eq!(h.state().state.scene.nodes.len(), 2, "the edit shows at once");
    assert!(
        h.query_by_label_contains("evaluating: 1/2 nodes").is_some()
            || h.query_by_label_contains("evaluating: 0/2 nodes").is_some()
    );
    h.run();
    h.get_by_label("Cancel evaluation").click();
    h.run();
    let s = &h.state().state;
    assert!(!s.is_evaluating());
    assert_eq!((s.scene.clone(), s.revision), (good.clone(), rev));
    assert!(h.query_by_label("Cancel evaluation").is_none());
    assert!(h.query_by_label_contains("evaluation cancelled").is_some());
    release(&slow);
    settle(&mut h);
    assert_eq!(h.state().state.scene, good, "the late result of the cancelled evaluation is dropped");
    click(&mut h, "+ cone");
    assert_eq!(h.state().state.evaluation.as_ref().unwrap().nodes.len(), 2);
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene, good);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fifty_bodies_grouped_evaluate_and_undo_all_the_way_back() {
    let mut h = harness(Scene::default());
    let presets = ["sphere", "cylinder", "cone", "torus", "capsule"];
    for i in 0..50 {
        click(&mut h, &format!("+ {}", presets[i % presets.len()]));
        // Space them apart (3 units on a 10 × 5 grid, none at the origin) through the properties form.
        let s = &mut h.state_mut().state;
        s.props.fields.translate = [format!("{}", 3 * (i % 10) + 1), "0".into(), format!("{}", 3 * (i / 10))];
        assert!(s.apply_props());
        settle(&mut h);
    }
    assert_eq!(h.state().state.scene.nodes.len(), 50);
    assert_eq!(h.state().state.evaluation.as_ref().unwrap().nodes.len(), 50);
    for i in 0..50 {
        h.state_mut().state.select(vec![i], i > 0);
    }
    click(&mut h, "Union");
    let s = &h.state().state;
    assert_eq!(s.notice, None);
    assert_eq!(s.scene.nodes.len(), 1);
    let NodeKind::Composite(c) = &s.scene.nodes[0].kind else { panic!("no composite") };
    assert_eq!(c.children.len(), 50);
    let e = s.evaluation.as_ref().unwrap();
    assert!(e.merged.validity().is_solid(), "{:?}", e.merged.validity());
    assert!(h.query_by_label_contains("valid solid").is_some());
    let mut undos = 0;
    while h.state().state.can_undo_redo().0 {
        keys(&mut h, Modifiers::COMMAND, Key::Z);
        undos += 1;
        assert!(undos <= 101, "more undo steps than edits");
    }
    assert_eq!(undos, 101, "50 adds, 50 moves, 1 union");
    assert_eq!(h.state().state.scene, Scene::default());
    assert!(h.state().state.evaluation.as_ref().unwrap().nodes.is_empty());
}

/// Drags the tree row labelled `from` onto the row labelled `onto`, in small pointer steps.
fn drag_row(h: &mut Harness<'static, Editor>, from: &str, onto: &str) {
    let a = h.get_by_label(from).rect().center();
    let b = h.get_by_label(onto).rect().center();
    pointer(h, a, Some(true));
    h.run();
    for k in 1..=6 {
        pointer(h, a + (b - a) * (k as f32 / 6.0), None);
        h.run();
    }
    pointer(h, b, Some(false));
    settle(h);
}

#[test]
fn tree_drag_and_drop_regroups_and_reorders_and_the_name_field_renames() {
    let mut h = harness(Scene::default());
    click(&mut h, "+ cylinder");
    click(&mut h, "+ sphere");
    click(&mut h, "+ cone");
    click(&mut h, "sphere");
    h.get_by_label("cone").click_modifiers(Modifiers::COMMAND);
    settle(&mut h);
    click(&mut h, "Union");
    let names =
        |h: &Harness<'static, Editor>| h.state().state.scene.nodes.iter().map(|n| n.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&h), ["cylinder", "union"]);
    let before = h.state().state.scene.clone();

    // Onto a composite: the cylinder becomes its last operand, and the result evaluates.
    drag_row(&mut h, "cylinder", "union");
    assert_eq!(names(&h), ["union"]);
    let children: Vec<&str> = h.state().state.scene.nodes[0].children().iter().map(|n| n.name.as_str()).collect();
    assert_eq!(children, ["sphere", "cone", "cylinder"]);
    assert_eq!(h.state().state.selection, [vec![0, 2]]);
    let e = h.state().state.evaluation.clone().unwrap();
    assert!(e.nodes[0].mesh.validity().is_solid());

    // Onto a body: the dragged node goes before it (out of the composite to the top level here).
    drag_row(&mut h, "cylinder", "sphere");
    let children: Vec<&str> = h.state().state.scene.nodes[0].children().iter().map(|n| n.name.as_str()).collect();
    assert_eq!(children, ["cylinder", "sphere", "cone"]);

    // A composite cannot go into itself: refused with the reason.
    drag_row(&mut h, "union", "cylinder");
    assert!(
        matches!(&h.state().state.notice, Some(Notice::Error(m)) if m.contains("itself")),
        "{:?}",
        h.state().state.notice
    );

    // Rename through the Name field; a taken name is refused.
    click(&mut h, "cone");
    set_field(&mut h, "Name", "spire");
    keys(&mut h, Modifiers::NONE, Key::Enter);
    assert_eq!(h.state().state.scene.nodes[0].children()[2].name, "spire");
    set_field(&mut h, "Name", "sphere");
    keys(&mut h, Modifiers::NONE, Key::Enter);
    assert!(matches!(&h.state().state.notice, Some(Notice::Error(m)) if m.contains("already named")));
    assert_eq!(h.state().state.scene.nodes[0].children()[2].name, "spire");

    // Each move and the rename were one undo step.
    for _ in 0..3 {
        click(&mut h, "Undo");
    }
    assert_eq!(h.state().state.scene, before);
}
