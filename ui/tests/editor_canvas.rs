//! The viewport, its handles, the light and camera panels and the profile editor, driven through
//! the UI (pointer events at computed screen positions, clicks by label).

use std::path::Path;

use egui::{Event, Key, Modifiers, PointerButton, Pos2};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use glam::DVec3;
use lathe::profile::{Profile, ProfilePoint};
use lathe::scene::{Body, BodySource, Camera, LightKind, Node, NodeKind, Projection, Segments, Transform};
use lathe::Scene;
use lathe_ui::{Editor, EditorState, Notice};

/// Waits for the evaluation of the last edit (it runs on the worker thread).
fn settle(state: &mut EditorState) {
    state.wait_for_evaluation();
}

/// Orthographic height of the test camera, in scene units.
const ORTHO_HEIGHT: f64 = 12.0;

/// Two spheres at x = −3 and x = +3, seen from the front by an orthographic camera.
fn two_spheres() -> Scene {
    let mut scene = Scene::default();
    for (name, x) in [("left ball", -3.0), ("right ball", 3.0)] {
        let mut n = Node::new(name, NodeKind::Body(Body::preset("sphere", Segments::default())));
        n.transform = Transform::translation(x, 0.0, 0.0);
        scene.nodes.push(n);
    }
    scene.cameras.push(Camera::orthographic(
        "front",
        DVec3::new(0.0, 1.0, 20.0),
        DVec3::new(0.0, 1.0, 0.0),
        ORTHO_HEIGHT,
    ));
    scene.cameras.push(Camera::perspective("high", DVec3::new(4.0, 14.0, 8.0), DVec3::ZERO, 40.0));
    scene.active_camera = Some("front".into());
    scene
}

fn harness(state: EditorState) -> Harness<'static, Editor> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        // Real frame times, so two clicks in consecutive frames are a double click.
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, e: &mut Editor| e.ui(ui), Editor::new(state));
    h.run();
    h
}

fn on(scene: Scene) -> Harness<'static, Editor> {
    harness(EditorState::new(scene, Path::new(".")))
}

fn click(h: &mut Harness<'static, Editor>, label: &str) {
    h.get_by_label(label).click();
    h.run();
    settle(&mut h.state_mut().state);
}

fn button(h: &Harness<'static, Editor>, pos: Pos2, pressed: bool, modifiers: Modifiers) {
    h.event(Event::PointerButton { pos, button: PointerButton::Primary, pressed, modifiers });
}

/// A click at `pos` in the viewport.
fn click_at(h: &mut Harness<'static, Editor>, pos: Pos2, modifiers: Modifiers) {
    h.event(Event::ModifiersChanged(modifiers));
    h.hover_at(pos);
    h.run();
    button(h, pos, true, modifiers);
    h.run();
    button(h, pos, false, modifiers);
    h.run();
    h.event(Event::ModifiersChanged(Modifiers::NONE));
    h.run();
    settle(&mut h.state_mut().state);
}

/// Presses at `from`, moves to `to` in `steps` steps (a frame each), then releases unless told not to.
fn drag(h: &mut Harness<'static, Editor>, from: Pos2, to: Pos2, steps: usize, release: bool) {
    let path = (0..=steps).map(|k| from + (to - from) * (k as f32 / steps as f32));
    press_along(h, path, Modifiers::NONE);
    if release {
        release_at(h, to, Modifiers::NONE);
    }
}

/// Presses at the first point of `path` with `modifiers` held, then moves through the others (a
/// frame each), without releasing.
fn press_along(h: &mut Harness<'static, Editor>, path: impl IntoIterator<Item = Pos2>, modifiers: Modifiers) {
    let mut path = path.into_iter();
    let Some(from) = path.next() else { return };
    h.hover_at(from);
    h.run();
    button(h, from, true, modifiers);
    h.run();
    for p in path {
        h.hover_at(p);
        h.run();
    }
}

/// The screen centre and radius of the selection's ring about Z, seen from the front: the only ring
/// that faces the view.
fn z_ring(h: &Harness<'static, Editor>) -> (Pos2, f32) {
    let map = h.state().viewport.screen_map().unwrap();
    let gizmo = h.state().viewport.gizmo(&h.state().state).unwrap();
    let o = map.project(gizmo.origin).unwrap();
    let rings = gizmo.rings(&map);
    assert_eq!(rings.iter().map(|(a, _)| *a).collect::<Vec<_>>(), vec![lathe_ui::handles::Axis::Z]);
    (o, (rings[0].1[0] - o).length())
}

/// The point `deg` degrees down the Z ring of centre `o` and radius `r` on screen from its left end
/// (clockwise on screen, seen from the front).
fn on_ring(o: Pos2, r: f32, deg: f32) -> Pos2 {
    o + egui::vec2(-r * deg.to_radians().cos(), -r * deg.to_radians().sin())
}

/// Releases the button at `at` with `modifiers` held, and waits for the evaluation.
fn release_at(h: &mut Harness<'static, Editor>, at: Pos2, modifiers: Modifiers) {
    button(h, at, false, modifiers);
    h.run();
    settle(&mut h.state_mut().state);
}

/// Screen position of a point on top-level mesh `i`, left of and below its box's centre (clear
/// of the handles, which start at the body's origin and point right and up).
fn mesh_center(h: &Harness<'static, Editor>, i: usize) -> Pos2 {
    let e = h.state().state.evaluation.clone().unwrap();
    let b = e.nodes[i].mesh.bbox();
    let c = b.center() - DVec3::new(b.size().x * 0.3, b.size().y * 0.3, 0.0);
    h.state().viewport.screen_map().unwrap().project(c).unwrap()
}

/// The last rendered frame: size and pixels.
fn image(h: &Harness<'static, Editor>) -> (u32, u32, Vec<u8>) {
    let f = h.state().viewport.frame.as_ref().expect("no frame rendered");
    (f.width, f.height, f.rgba.clone())
}

/// How many bytes two frames differ in (all of them if the sizes differ), without printing pixels.
fn differing(a: &(u32, u32, Vec<u8>), b: &(u32, u32, Vec<u8>)) -> usize {
    if (a.0, a.1) != (b.0, b.1) {
        return a.2.len().max(b.2.len());
    }
    a.2.iter().zip(&b.2).filter(|(x, y)| x != y).count()
}

fn positions(h: &Harness<'static, Editor>) -> Vec<[f64; 3]> {
    let e = h.state().state.evaluation.clone().unwrap();
    e.merged.positions.iter().map(|p| p.to_array()).collect()
}

#[test]
fn clicking_picks_the_body_under_the_pointer_and_empty_space_clears() {
    let mut h = on(two_spheres());
    let (left, right) = (mesh_center(&h, 0), mesh_center(&h, 1));
    assert!(left.x < right.x);
    click_at(&mut h, right, Modifiers::NONE);
    assert_eq!(h.state().state.selection, vec![vec![1]]);
    assert!(h.query_by_label_contains("Selected: right ball").is_some());
    let left = mesh_center(&h, 0);
    click_at(&mut h, left, Modifiers::SHIFT);
    assert_eq!(h.state().state.selection, vec![vec![1], vec![0]]);
    let right = mesh_center(&h, 1);
    click_at(&mut h, right, Modifiers::SHIFT);
    assert_eq!(h.state().state.selection, vec![vec![0]]);
    // Halfway between the balls, below the selection's handles, there is only background.
    let (left, right) = (mesh_center(&h, 0), mesh_center(&h, 1));
    let (g, map) = (h.state().viewport.gizmo(&h.state().state).unwrap(), h.state().viewport.screen_map().unwrap());
    let o = map.project(g.origin).unwrap();
    let ring = g.rings(&map).iter().map(|(_, p)| (p[0] - o).length()).fold(0.0, f32::max);
    let x = (left.x + right.x) * 0.5;
    let below = ((ring + 20.0).powi(2) - (x - o.x).powi(2)).max(0.0).sqrt();
    let between = Pos2::new(x, o.y + below);
    assert_eq!(h.state().viewport.pick(&h.state().state, between), None);
    assert_eq!(g.grab(&map, between), None);
    click_at(&mut h, between, Modifiers::NONE);
    assert!(h.state().state.selection.is_empty());
}

#[test]
fn picking_inside_a_composite_selects_the_leaf_it_came_from() {
    let mut scene = two_spheres();
    let group = lathe::scene::Composite { op: lathe::Op::Union, children: scene.nodes.drain(..).collect() };
    scene.nodes.push(Node::new("pair", NodeKind::Composite(group)));
    let mut h = on(scene);
    let e = h.state().state.evaluation.clone().unwrap();
    // The union of two apart balls is one mesh; aim at the right half of its box.
    let b = e.nodes[0].mesh.bbox();
    let p = h.state().viewport.screen_map().unwrap().project(DVec3::new(3.0, b.center().y, 0.0)).unwrap();
    let plain = image(&h);
    click_at(&mut h, p, Modifiers::NONE);
    assert_eq!(h.state().state.selection, vec![vec![0, 1]]);
    // The picked ball is tinted: the pixel under the pointer turns orange (red well above blue).
    let f = h.state().viewport.frame.as_ref().unwrap();
    let rect = h.state().viewport.rect.unwrap();
    let ppp = f.width as f32 / rect.width();
    let px = f.pixel(((p.x - rect.left()) * ppp) as u32, ((p.y - rect.top()) * ppp) as u32).unwrap();
    assert!(px[0] as i32 > px[2] as i32 + 60, "pixel {px:?} is not tinted");
    assert!(differing(&image(&h), &plain) > 0);
}

#[test]
fn dragging_the_x_arrow_moves_the_body_by_the_pointer_distance_and_undoes_in_one_step() {
    let mut h = on(two_spheres());
    click(&mut h, "left ball");
    let before = h.state().state.scene.clone();
    let map = h.state().viewport.screen_map().unwrap();
    let gizmo = h.state().viewport.gizmo(&h.state().state).unwrap();
    let arrows = gizmo.arrows(&map);
    let &(_, o, e) = arrows.iter().find(|(a, _, _)| *a == lathe_ui::handles::Axis::X).expect("no X arrow");
    let grab = o + (e - o) * 0.6;
    drag(&mut h, grab, grab + egui::vec2(80.0, 25.0), 8, true);
    // Orthographic: a point of pointer motion along X is ORTHO_HEIGHT / viewport height units;
    // the vertical part of the motion is off the axis and ignored.
    let expected = 80.0 * ORTHO_HEIGHT / map.rect.height() as f64;
    let t = h.state().state.scene.nodes[0].transform.translate;
    assert!((t[0] - (-3.0 + expected)).abs() < 0.01 * expected, "moved to {t:?}, expected x {}", -3.0 + expected);
    assert_eq!((t[1], t[2]), (0.0, 0.0));
    assert_eq!(h.state().state.scene.nodes[1], before.nodes[1]);
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene, before);
}

#[test]
fn escape_cancels_a_handle_drag() {
    let mut h = on(two_spheres());
    click(&mut h, "right ball");
    let before = (h.state().state.scene.clone(), image(&h));
    let map = h.state().viewport.screen_map().unwrap();
    let gizmo = h.state().viewport.gizmo(&h.state().state).unwrap();
    let &(_, o, e) = gizmo.arrows(&map).iter().find(|(a, _, _)| *a == lathe_ui::handles::Axis::Y).unwrap();
    let grab = o + (e - o) * 0.6;
    drag(&mut h, grab, grab + egui::vec2(0.0, -60.0), 4, false);
    // The moved body is drawn while dragging, before anything is committed.
    assert!(differing(&image(&h), &before.1) > 0);
    assert_eq!(h.state().state.scene, before.0);
    h.key_press(Key::Escape);
    h.run();
    button(&h, grab + egui::vec2(0.0, -60.0), false, Modifiers::NONE);
    h.run();
    assert_eq!(h.state().state.scene, before.0);
    assert!(!h.state().state.can_undo_redo().0);
}

#[test]
fn switching_camera_changes_the_view_and_a_camera_can_be_added_from_it() {
    let mut h = on(two_spheres());
    let front = image(&h);
    assert_eq!(h.state().viewport.camera.as_ref().map(|c| c.name.as_str()), Some("front"));
    click(&mut h, "camera: high");
    assert_eq!(h.state().state.scene.active_camera.as_deref(), Some("high"));
    let cam = h.state().viewport.camera.clone().unwrap();
    assert!(matches!(cam.projection, Projection::Perspective { .. }) && cam.position.y == 14.0);
    assert!(differing(&image(&h), &front) > 0);
    h.key_press(Key::Num7);
    h.run();
    let top = h.state().viewport.camera.clone().unwrap();
    assert!(top.forward().dot(DVec3::NEG_Y) > 0.999, "numpad 7 should look down, looks {}", top.forward());
    click(&mut h, "Add camera from view");
    let s = &h.state().state.scene;
    assert_eq!(s.cameras.len(), 3);
    assert_eq!(s.active_camera.as_deref(), Some("camera"));
    assert!((s.cameras[2].position - top.position).length() < 1e-12);
    click(&mut h, "camera: front");
    assert_eq!(differing(&image(&h), &front), 0);
}

#[test]
fn the_light_panel_changes_the_rendered_image() {
    let mut h = on(two_spheres());
    let directional = image(&h);
    click(&mut h, "Point");
    assert!(matches!(h.state().state.scene.light.as_ref().map(|l| l.kind), Some(LightKind::Point { .. })));
    let point = image(&h);
    assert!(differing(&point, &directional) > 0);
    click(&mut h, "Ambient");
    assert!(differing(&image(&h), &point) > 0);
    click(&mut h, "Undo");
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene.light, None);
    let back = image(&h);
    assert_eq!(differing(&back, &directional), 0, "{:?} vs {:?}", (back.0, back.1), (directional.0, directional.1));
}

#[test]
fn the_first_view_of_the_demo_frames_the_whole_scene() {
    let h = harness(EditorState::demo());
    let v = &h.state().viewport;
    let (map, b) = (v.screen_map().unwrap(), v.bounds());
    assert!(!b.is_empty());
    for i in 0..8 {
        let c = DVec3::new(
            if i & 1 == 0 { b.min.x } else { b.max.x },
            if i & 2 == 0 { b.min.y } else { b.max.y },
            if i & 4 == 0 { b.min.z } else { b.max.z },
        );
        let p = map.project(c).unwrap();
        assert!(map.rect.expand(0.5).contains(p), "corner {c} at {p:?} is outside {:?}", map.rect);
    }
}

fn cone_scene() -> Scene {
    let profile = Profile::open(vec![
        ProfilePoint::sharp(0.0, 0.0),
        ProfilePoint::sharp(1.5, 0.0),
        ProfilePoint::sharp(0.0, 3.0),
    ]);
    let body = Body { source: BodySource::Profile(profile), segments: Segments::default(), sweep: None };
    let mut scene = Scene::default();
    scene.nodes.push(Node::new("cone", NodeKind::Body(body)));
    scene
}

fn profile_of(h: &Harness<'static, Editor>) -> Profile {
    match &h.state().state.scene.nodes[0].kind {
        NodeKind::Body(Body { source: BodySource::Profile(p), .. }) => p.clone(),
        other => panic!("not a profile body: {other:?}"),
    }
}

#[test]
fn dragging_a_profile_point_changes_the_mesh_and_one_undo_restores_it() {
    let mut h = on(cone_scene());
    click(&mut h, "cone");
    let (scene0, mesh0) = (h.state().state.scene.clone(), positions(&h));
    let p = h.state().profile_editor.point_pos(&h.state().state, 1).expect("point 1 not drawn");
    drag(&mut h, p, p + egui::vec2(40.0, -20.0), 5, true);
    let moved = profile_of(&h).points[1];
    assert!(moved.r > 1.5 && moved.h > 0.0, "{moved:?}");
    assert_ne!(positions(&h), mesh0);
    assert_eq!(h.state().profile_editor.selected, Some(1));
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene, scene0);
    assert_eq!(positions(&h), mesh0);
}

#[test]
fn double_click_adds_a_point_delete_removes_it_and_snap_rounds_it() {
    let mut h = on(cone_scene());
    click(&mut h, "cone");
    click(&mut h, "Snap to grid");
    let (a, b) = {
        let s = h.state();
        (s.profile_editor.point_pos(&s.state, 1).unwrap(), s.profile_editor.point_pos(&s.state, 2).unwrap())
    };
    let mid = a + (b - a) * 0.5;
    h.hover_at(mid);
    h.run();
    // Queued together, the four events land in consecutive frames: one double click.
    for _ in 0..2 {
        button(&h, mid, true, Modifiers::NONE);
        button(&h, mid, false, Modifiers::NONE);
    }
    h.run();
    settle(&mut h.state_mut().state);
    let p = profile_of(&h);
    assert_eq!(p.points.len(), 4, "{p:?}");
    let added = p.points[2];
    // The midpoint (0.75, 1.5) snapped to the 0.25 grid.
    assert_eq!((added.r, added.h), (0.75, 1.5));
    click(&mut h, "Smooth");
    assert!(profile_of(&h).points[2].smooth);
    h.hover_at(mid);
    h.key_press(Key::Delete);
    h.run();
    assert_eq!(profile_of(&h).points.len(), 3);
    assert_eq!(h.state().state.scene.nodes.len(), 1, "Delete removed the node instead of the point");
}

#[test]
fn a_profile_point_dragged_across_the_axis_is_refused_with_the_profile_message() {
    let mut h = on(Scene::default());
    click(&mut h, "+ cylinder");
    let before = h.state().state.scene.clone();
    let p = h.state().profile_editor.point_pos(&h.state().state, 1).expect("point 1 not drawn");
    let axis_x = h.state().profile_editor.map.unwrap().to_screen(glam::DVec2::ZERO).x;
    drag(&mut h, p, Pos2::new(axis_x - 15.0, p.y), 1, true);
    assert_eq!(h.state().state.scene, before, "an invalid profile was committed");
    let Some(Notice::Error(m)) = &h.state().state.notice else { panic!("no refusal: {:?}", h.state().state.notice) };
    assert!(m.starts_with("profile refused") && m.contains("negative radius"), "{m}");
    assert!(h.query_all_by_label_contains("negative radius").count() >= 1);
}

#[test]
fn the_clip_plane_and_partial_sweep_toggles_change_the_body() {
    let mut h = on(cone_scene());
    click(&mut h, "cone");
    let full = positions(&h);
    click(&mut h, "Clip plane");
    assert!(h.state().state.scene.nodes[0].clip.is_some());
    assert_ne!(positions(&h), full);
    click(&mut h, "Partial sweep");
    let NodeKind::Body(b) = &h.state().state.scene.nodes[0].kind else { panic!() };
    assert_eq!(b.sweep.map(|s| s.degrees()), Some((0.0, 270.0)));
}

#[test]
fn dragging_the_light_handle_re_aims_the_light_in_one_undo_step() {
    let mut h = on(two_spheres());
    let start = h.state().viewport.light_handle(&h.state().state).expect("no light handle");
    let before = (h.state().state.scene.clone(), image(&h));
    drag(&mut h, start, start + egui::vec2(-60.0, 20.0), 6, true);
    let light = h.state().state.scene.light.clone().expect("the drag set no light");
    let LightKind::Directional { direction } = light.kind else { panic!("{:?}", light.kind) };
    let old = lathe::scene::Light::default();
    let LightKind::Directional { direction: old_dir } = old.kind else { unreachable!() };
    assert!(direction.normalize().dot(old_dir.normalize()) < 0.99, "{direction} vs {old_dir}");
    assert!(differing(&image(&h), &before.1) > 0);
    // The handle followed the pointer.
    let end = h.state().viewport.light_handle(&h.state().state).unwrap();
    assert!((end - (start + egui::vec2(-60.0, 20.0))).length() < 1.0, "{end:?}");
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene, before.0);
}

#[test]
fn dragging_a_move_value_moves_the_body_in_one_undo_step() {
    let mut h = on(two_spheres());
    click(&mut h, "right ball");
    let before = h.state().state.scene.clone();
    let r = h.get_by_label_contains("move y").rect();
    drag(&mut h, r.center(), r.center() + egui::vec2(50.0, 0.0), 5, true);
    let t = h.state().state.scene.nodes[1].transform.translate;
    // DragValue moves by its speed (0.02 units) per point of horizontal drag.
    assert!(t[1] > 0.5 && t[1] < 1.5, "{t:?}");
    assert_eq!((t[0], t[2]), (3.0, 0.0));
    // The typed form shows the dragged value.
    assert_eq!(h.state().state.props.fields.translate[1], format!("{}", t[1]));
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene, before);
}

#[test]
fn escape_during_a_profile_drag_puts_the_profile_back() {
    let mut h = on(cone_scene());
    click(&mut h, "cone");
    let before = h.state().state.scene.clone();
    let p = h.state().profile_editor.point_pos(&h.state().state, 1).unwrap();
    drag(&mut h, p, p + egui::vec2(30.0, -30.0), 3, false);
    assert_ne!(h.state().state.scene, before);
    h.key_press(Key::Escape);
    h.run();
    button(&h, p + egui::vec2(30.0, -30.0), false, Modifiers::NONE);
    h.run();
    settle(&mut h.state_mut().state);
    assert_eq!(h.state().state.scene, before);
}

#[test]
fn dragging_the_xy_square_moves_the_body_with_the_pointer_in_both_directions() {
    let mut h = on(two_spheres());
    click(&mut h, "left ball");
    let map = h.state().viewport.screen_map().unwrap();
    let gizmo = h.state().viewport.gizmo(&h.state().state).unwrap();
    let squares = gizmo.squares(&map);
    // Seen from the front, only the square of the XY plane (normal Z) faces the camera.
    assert_eq!(squares.len(), 1);
    let (normal, q) = squares[0];
    assert_eq!(normal, lathe_ui::handles::Axis::Z);
    let centre = Pos2::new(q.iter().map(|p| p.x).sum::<f32>() / 4.0, q.iter().map(|p| p.y).sum::<f32>() / 4.0);
    drag(&mut h, centre, centre + egui::vec2(40.0, -30.0), 4, true);
    let unit = ORTHO_HEIGHT / map.rect.height() as f64;
    let t = h.state().state.scene.nodes[0].transform.translate;
    assert!((t[0] - (-3.0 + 40.0 * unit)).abs() < 0.01 * 40.0 * unit, "{t:?}");
    assert!((t[1] - 30.0 * unit).abs() < 0.01 * 30.0 * unit, "{t:?}");
    assert!(t[2].abs() < 1e-9, "{t:?}");
}

#[test]
fn dragging_the_z_ring_turns_the_body_about_its_origin() {
    let mut h = on(two_spheres());
    click(&mut h, "right ball");
    let before = h.state().state.scene.clone();
    // Grab the Z ring on its left and pull it a quarter turn down (clockwise on screen, which is
    // negative about +Z pointing at the viewer).
    let (o, r) = z_ring(&h);
    press_along(&mut h, (0..=8).map(|k| on_ring(o, r, 90.0 * k as f32 / 8.0)), Modifiers::NONE);
    release_at(&mut h, on_ring(o, r, 90.0), Modifiers::NONE);
    let n = &h.state().state.scene.nodes[1];
    let lathe::scene::Rotation::Euler([x, y, z]) = n.transform.rotate else { panic!("{:?}", n.transform.rotate) };
    assert!(x.abs() < 1e-6 && y.abs() < 1e-6 && (z + 90.0).abs() < 1.0, "turned to {:?}", [x, y, z]);
    assert_eq!(n.transform.translate, before.nodes[1].transform.translate);
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene, before);
}

#[test]
fn holding_ctrl_snaps_a_ring_turn_to_5_degree_steps_and_a_move_to_tenths() {
    let mut h = on(two_spheres());
    click(&mut h, "right ball");
    let before = h.state().state.scene.clone();
    let (o, r) = z_ring(&h);
    // About 84° down the Z ring (as in the quarter-turn test above), Ctrl held throughout: the
    // turn is 85° exactly, stored as that whole number of degrees.
    h.event(Event::ModifiersChanged(Modifiers::CTRL));
    press_along(&mut h, (0..=8).map(|k| on_ring(o, r, 84.0 * k as f32 / 8.0)), Modifiers::CTRL);
    release_at(&mut h, on_ring(o, r, 84.0), Modifiers::CTRL);
    let turned = h.state().state.scene.nodes[1].transform.rotate;
    assert_eq!(turned, lathe::scene::Rotation::Euler([0.0, 0.0, -85.0]));
    // Another 5° step makes a quarter turn, exactly: its matrix has exact zeros and ones.
    press_along(&mut h, (0..=4).map(|k| on_ring(o, r, 84.0 + 6.0 * k as f32 / 4.0)), Modifiers::CTRL);
    release_at(&mut h, on_ring(o, r, 90.0), Modifiers::CTRL);
    let n = &h.state().state.scene.nodes[1];
    assert_eq!(n.transform.rotate, lathe::scene::Rotation::Euler([0.0, 0.0, -90.0]));
    assert_eq!(n.transform.rotate.matrix().x_axis, DVec3::new(0.0, -1.0, 0.0));
    assert_eq!(n.transform.translate, before.nodes[1].transform.translate);
    // A move along X with Ctrl: the offset is a multiple of 0.1 nearest the pointer's.
    let map = h.state().viewport.screen_map().unwrap();
    let gizmo = h.state().viewport.gizmo(&h.state().state).unwrap();
    let &(_, o, e) = gizmo.arrows(&map).iter().find(|(a, _, _)| *a == lathe_ui::handles::Axis::X).unwrap();
    let grab = o + (e - o) * 0.6;
    press_along(&mut h, (0..=8).map(|k| grab + egui::vec2(77.0 * k as f32 / 8.0, 0.0)), Modifiers::CTRL);
    release_at(&mut h, grab + egui::vec2(77.0, 0.0), Modifiers::CTRL);
    h.event(Event::ModifiersChanged(Modifiers::NONE));
    h.run();
    let pointer = 77.0 * ORTHO_HEIGHT / map.rect.height() as f64;
    let t = h.state().state.scene.nodes[1].transform.translate;
    let moved = t[0] - before.nodes[1].transform.translate[0];
    assert!((moved - pointer).abs() <= 0.05 + 0.01 * pointer, "moved {moved}, pointer {pointer}");
    assert!((moved / 0.1 - (moved / 0.1).round()).abs() < 1e-9, "moved {moved}, not in tenths");
    assert_eq!((t[1], t[2]), (before.nodes[1].transform.translate[1], before.nodes[1].transform.translate[2]));
    // Three drags, three undo steps.
    for _ in 0..3 {
        click(&mut h, "Undo");
    }
    assert_eq!(h.state().state.scene, before);
}

/// A named pipe as a mesh file: every evaluation reads it, and blocks until the test writes it.
fn gate(dir: &Path) -> std::path::PathBuf {
    let f = dir.join("gate.obj");
    let _ = std::fs::remove_file(&f);
    let status = std::process::Command::new("mkfifo").arg(&f).status().expect("mkfifo runs");
    assert!(status.success());
    f
}

/// Lets one evaluation waiting at the gate read it (a write to the pipe pairs with one reader).
fn open_gate(f: &Path) {
    pass_gate(f).expect("the gate pipe takes a write");
}

fn pass_gate(f: &Path) -> std::io::Result<()> {
    std::fs::write(f, "v 5 0 0\nv 6 0 0\nv 5 1 0\nf 1 2 3\n")
}

#[test]
fn dragging_a_body_inside_a_composite_shows_it_moving_and_evaluates_only_the_latest_position() {
    let dir = std::env::temp_dir().join(format!("lathe-ui-nested-drag-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let gate = gate(&dir);
    let mut scene = two_spheres();
    let mut post = Node::new("post", NodeKind::Body(Body::preset("cylinder", Segments::default())));
    post.transform = Transform::translation(-3.0, 0.0, 0.0);
    let mut ball = Node::new("ball", NodeKind::Body(Body::preset("sphere", Segments::default())));
    ball.transform = Transform::translation(-3.0, 1.0, 0.0);
    scene.nodes = vec![
        Node::new(
            "cut",
            NodeKind::Composite(lathe::scene::Composite { op: lathe::Op::Difference, children: vec![post, ball] }),
        ),
        // Every evaluation reads this import: the test decides when an evaluation may finish.
        Node::new("gate", NodeKind::Import(lathe::scene::Import { path: gate.clone(), weld: None })),
    ];
    let g = gate.clone();
    let first = std::thread::spawn(move || open_gate(&g));
    let state = EditorState::new(scene, &dir);
    first.join().unwrap();
    assert_eq!(state.evaluation.as_ref().unwrap().nodes.len(), 2, "{:?}", state.notice);
    let mut h = harness(state);
    h.state_mut().state.select(vec![0, 1], false);
    h.run();
    let before = h.state().state.scene.clone();
    let map = h.state().viewport.screen_map().unwrap();
    let gizmo = h.state().viewport.gizmo(&h.state().state).unwrap();
    let &(_, o, e) = gizmo.arrows(&map).iter().find(|(a, _, _)| *a == lathe_ui::handles::Axis::X).unwrap();
    let grab = o + (e - o) * 0.6;
    let units = |points: f32| points as f64 * ORTHO_HEIGHT / map.rect.height() as f64;
    let ball_x = |h: &Harness<'static, Editor>| h.state().state.scene.node(&[0, 1]).unwrap().transform.translate[0];

    // The first move commits; its evaluation waits at the gate.
    h.hover_at(grab);
    h.run();
    button(&h, grab, true, Modifiers::NONE);
    h.run();
    h.hover_at(grab + egui::vec2(20.0, 0.0));
    h.run();
    assert!(h.state().state.is_evaluating());
    let first = h.state().state.scene.clone();
    assert_ne!(first, before);
    let shown = image(&h);
    // Further moves while it runs commit nothing: the operand's overlay follows the pointer.
    for k in 2..=4 {
        h.hover_at(grab + egui::vec2(20.0 * k as f32, 0.0));
        h.run();
        assert_eq!(h.state().state.scene, first, "a move committed while the last evaluation ran");
    }
    let at = h.state().viewport.operand_preview().expect("the dragged ball has an overlay");
    let dx = at.transform_point3(DVec3::ZERO).x;
    assert!((dx - units(80.0)).abs() < 0.02 * units(80.0), "the overlay moved {dx}, the pointer {}", units(80.0));
    assert!(differing(&image(&h), &shown) > 0, "the overlay is not drawn where the pointer is");

    // Once that evaluation is in, the newest position goes out, in the next frame.
    open_gate(&gate);
    h.state_mut().state.wait_for_evaluation();
    h.run();
    assert!(h.state().state.is_evaluating());
    assert!((ball_x(&h) - (-3.0 + units(80.0))).abs() < 0.02 * units(80.0), "ball at {}", ball_x(&h));

    // Release: the final position supersedes; the drag is one undo step.
    let g = gate.clone();
    // A write here can open the pipe while the last reader, at its end of file, is still closing it:
    // that write fails (broken pipe) and the next one pairs with the next reader. Had the failure
    // ended this thread, the next evaluation would wait at the gate for ever (seen once under load).
    std::thread::spawn(move || loop {
        let _ = pass_gate(&g);
    });
    // An evaluation runs through these frames and the gate thread lets it finish at any moment: the
    // UI repaints until it is in, so these frames are stepped, not run until idle.
    h.hover_at(grab + egui::vec2(100.0, 0.0));
    h.run_steps(2);
    button(&h, grab + egui::vec2(100.0, 0.0), false, Modifiers::NONE);
    h.run_steps(2);
    settle(&mut h.state_mut().state);
    h.run();
    assert!(!h.state().state.is_evaluating());
    assert!((ball_x(&h) - (-3.0 + units(100.0))).abs() < 0.02 * units(100.0), "ball at {}", ball_x(&h));
    assert!(h.state().viewport.operand_preview().is_none(), "the overlay outlived the drag");
    click(&mut h, "Undo");
    assert_eq!(h.state().state.scene, before);
}
