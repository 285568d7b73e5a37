//! The 3D view: the software renderer's frame shown as an egui texture, redrawn only when what it
//! depends on changed; orbit / pan / zoom, view presets, picking by click, the axis handles that
//! move and turn the selection, and the light's handle.
//!
//! A handle drag of a top-level node is previewed by moving its render item (no re-evaluation, so
//! it stays fluid even for a big boolean) and committed once on release. A node inside a
//! composite changes its composite's boolean: its own mesh is shown as an overlay that follows
//! the pointer (as Blender shows an operand while the result recomputes), and the composite is
//! re-evaluated for the latest position whenever the previous evaluation is done — never one per
//! frame, so a slow boolean is not restarted by every pointer move. Either way the drag is one
//! undo step, and Escape puts everything back.

use std::time::Instant;

use egui::{Color32, ColorImage, Key, Modifiers, Pos2, Rect, Sense, Stroke, TextureHandle, TextureOptions, Vec2};
use glam::{DMat4, DVec3};
use lathe::geom::Aabb;
use lathe::mesh::{Mesh, SourceTag};
use lathe::render::{items_bounds, scene_camera, Frame, Overlay, RenderItem, Renderer, Rgba, Settings, Shading};
use lathe::scene::{leaf_of_tag, leaf_paths, Camera, Evaluator, Light, LightKind, NodeKind, Projection, ViewPreset};
use lathe::Scene;

use crate::edit::NodePath;
use crate::handles::{
    angle_about, light_anchor, light_at, moved, node_origin, on_sphere, parent_world, rotated, snapped, turn_about,
    Gizmo, Handle, ANGLE_STEP, GRAB_POINTS, MOVE_STEP,
};
use crate::pick::PickIndex;
use crate::screen::ScreenMap;
use crate::state::EditorState;

/// Radians of orbit per point of drag.
const ORBIT_PER_POINT: f64 = 0.01;
/// Zoom factor exponent per point of scroll.
const ZOOM_PER_POINT: f64 = 0.002;

/// Linear colour of the selection outline (orange).
const SELECTION_COLOR: Rgba = [1.0, 0.35, 0.02, 1.0];
/// Linear colour of a selected node's own triangles inside a composite (light orange).
const HIGHLIGHT_COLOR: Rgba = [1.0, 0.55, 0.25, 1.0];
/// Linear colour of a dragged operand's overlay inside a composite (light blue).
const OPERAND_COLOR: Rgba = [0.35, 0.62, 1.0, 1.0];
/// Linear colour of the wireframe overlay when it replaces the selection outline.
const WIRE_COLOR: Rgba = [0.02, 0.02, 0.02, 1.0];

/// What was last drawn, to skip identical frames.
#[derive(Clone, Debug, PartialEq)]
struct Drawn {
    revision: u64,
    /// Top-level scene indices drawn with a selection outline.
    outlined: Vec<usize>,
    /// The selection (a node inside a composite is drawn tinted).
    selection: Vec<NodePath>,
    size: [u32; 2],
    camera: Camera,
    light: Light,
    display: DisplayOptions,
    preview: Option<(usize, DMat4)>,
    /// The transform of the dragged operand's overlay.
    operand: Option<DMat4>,
}

/// How the view draws, independent of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayOptions {
    /// Gouraud, flat or Phong.
    pub shading: Shading,
    /// Whether the light casts shadows in the view (also needs the light's own switch).
    pub shadows: bool,
    /// Whether a ground plane is drawn under the scene.
    pub ground: bool,
    /// Triangle edges instead of the selection outline.
    pub wireframe: bool,
}

impl Default for DisplayOptions {
    fn default() -> Self {
        DisplayOptions { shading: Shading::Gouraud, shadows: true, ground: true, wireframe: false }
    }
}

/// A drag in progress.
#[derive(Clone, Debug)]
enum Drag {
    /// Moving `path` along an axis or in a plane.
    Move {
        path: NodePath,
        handle: Handle,
        /// Handle origin and the point of the axis or plane under the pointer when the drag began.
        origin: DVec3,
        start: DVec3,
        /// The scene when the drag began (each frame moves from it, so nothing accumulates).
        scene: Scene,
        /// World offset so far (arrows and squares), snapped while Ctrl is held ([`snapped`]).
        delta: DVec3,
        /// Turn so far in radians, snapped while Ctrl is held ([`snapped`]) (rings).
        angle: f64,
        /// The pointer's own turn so far, unsnapped, and the handle point it was last measured from.
        turned: f64,
        last: DVec3,
        /// Whether the node is inside a composite (commits while dragging) rather than top-level.
        nested: bool,
        /// A nested drag's newest scene not yet committed: it waits for the running evaluation.
        latest: Option<Box<Scene>>,
        key: String,
        committed: bool,
    },
    /// Dragging the light's handle: a point light in the image plane through it, a directional
    /// light's handle on its sphere around the scene.
    Light { light: Light, anchor: DVec3, center: DVec3, key: String },
}

/// Viewport state: camera, prepared render items, renderer buffers and the texture.
#[derive(Default)]
pub struct Viewport {
    /// The view camera (made from the scene's camera on first draw).
    pub camera: Option<Camera>,
    /// Shading, shadows, ground, wireframe.
    pub display: DisplayOptions,
    items: Vec<RenderItem>,
    items_revision: Option<u64>,
    /// Built on the first click after each evaluation (a drag re-evaluates often and never picks).
    pick: std::cell::OnceCell<PickIndex>,
    renderer: Renderer,
    texture: Option<TextureHandle>,
    drawn: Option<Drawn>,
    /// The scene's active camera as last seen, to follow a switch of camera.
    active_seen: Option<Option<Camera>>,
    /// The first view, framed automatically, and the aspect it was framed for: refitted while
    /// the panels settle, until the user moves the view.
    auto_framed: Option<(Camera, f64)>,
    drag: Option<Drag>,
    /// Counts drags, so each one coalesces under its own undo key.
    drags: u64,
    /// Render preview of a top-level move or turn: scene index and world transform.
    preview: Option<(usize, DMat4)>,
    /// Render preview of a light drag.
    light_preview: Option<Light>,
    /// A nested drag's operand: its own mesh in world space as the drag began (`None` for a
    /// composite operand, whose mesh would need its boolean), and where the drag has moved it.
    operand: Option<(RenderItem, DMat4)>,
    /// Tinted copies of the visible triangles of selected nodes inside composites, keyed by the
    /// revision and (top-level index, source tags) they were cut for.
    highlight: Option<Highlight>,
    /// The revision before a drag's commit: the previews stay until the committed result
    /// arrives (a later revision), so the body does not jump back meanwhile.
    preview_until: Option<u64>,
    /// The viewport rectangle in points, as last laid out.
    pub rect: Option<Rect>,
    /// Image width / height in pixels, as last rendered.
    pub aspect: f64,
    /// The last rendered frame.
    pub frame: Option<Frame>,
    /// The camera is being orbited or panned by a drag: frames render at reduced resolution
    /// (as Blender's viewport does while navigating) and the full one follows on release.
    navigating: bool,
    /// The divisor of width and height while navigating: 2, made coarser (up to
    /// [`NAV_MAX_DIVISOR`]) while frames render slowly — on a loaded machine or while an
    /// evaluation runs — and finer again once they are fast (0 before the first navigation).
    nav_divisor: u32,
    /// Milliseconds the last frame took to render.
    pub frame_ms: f64,
    /// Why the last frame failed, if it did.
    pub error: Option<String>,
}

/// Tinted parts of selected nodes inside composites: the revision and the (top-level index,
/// source tags) they were cut for, and the parts with their top-level index.
#[derive(Clone, Debug)]
struct Highlight {
    revision: u64,
    wanted: Vec<(usize, Vec<SourceTag>)>,
    parts: Vec<(usize, RenderItem)>,
}

/// The change a handle drag makes so far.
#[derive(Clone, Copy, Debug)]
struct Edit {
    handle: Handle,
    origin: DVec3,
    delta: DVec3,
    angle: f64,
}

impl Edit {
    /// Whether it changes nothing.
    fn is_none(&self) -> bool {
        match self.handle {
            Handle::Ring(_) => self.angle == 0.0,
            _ => self.delta == DVec3::ZERO,
        }
    }

    /// `scene` with the change applied to the node at `path`.
    fn apply(&self, scene: &Scene, path: &[usize]) -> Option<Scene> {
        match self.handle {
            Handle::Ring(a) => rotated(scene, path, a.vec(), self.angle),
            _ => moved(scene, path, self.delta),
        }
    }

    /// The world transform that shows the change on a top-level node's evaluated mesh.
    fn preview(&self) -> DMat4 {
        match self.handle {
            Handle::Ring(a) => turn_about(self.origin, a.vec(), self.angle),
            _ => DMat4::from_translation(self.delta),
        }
    }
}

/// Whether every corner of `bounds` projects inside the image of `camera`.
fn fits(camera: &Camera, bounds: &Aabb, aspect: f64) -> bool {
    if bounds.is_empty() {
        return true;
    }
    let vp = crate::pick::view_projection(camera, aspect);
    (0..8).all(|i| {
        let c = DVec3::new(
            if i & 1 == 0 { bounds.min.x } else { bounds.max.x },
            if i & 2 == 0 { bounds.min.y } else { bounds.max.y },
            if i & 4 == 0 { bounds.min.z } else { bounds.max.z },
        );
        let p = vp * c.extend(1.0);
        p.w > 0.0 && (p.x / p.w).abs() <= 1.0 && (p.y / p.w).abs() <= 1.0
    })
}

impl Viewport {
    /// The mapping between world and screen for the current camera, once the view was laid out.
    pub fn screen_map(&self) -> Option<ScreenMap> {
        Some(ScreenMap::new(self.camera.as_ref()?, self.rect?, self.aspect))
    }

    /// How many shadow maps the view's frames built on the UI thread (an evaluation's arrive
    /// built by the worker; a moved light or a drag preview builds one).
    pub fn shadow_builds(&self) -> u64 {
        self.renderer.shadow_builds()
    }

    /// Where the overlay of a body dragged inside a composite is drawn: the world transform from
    /// its place when the drag began (`None` without such a drag).
    pub fn operand_preview(&self) -> Option<DMat4> {
        self.operand.as_ref().map(|(_, at)| *at)
    }

    /// World bounds of everything drawn.
    pub fn bounds(&self) -> Aabb {
        items_bounds(&self.items)
    }

    /// The light as drawn (a drag's preview, else the scene's, else the default).
    pub fn light(&self, scene: &Scene) -> Light {
        self.light_preview.clone().or_else(|| scene.light.clone()).unwrap_or_default()
    }

    /// Points the view from `preset`'s side, framing everything drawn.
    pub fn view_preset(&mut self, preset: ViewPreset) {
        let bounds = self.bounds();
        if let Some(cam) = &mut self.camera {
            *cam = cam.preset(preset, &bounds, self.aspect.max(1e-3));
        }
    }

    /// Frames everything drawn, keeping the view direction.
    pub fn frame_all(&mut self) {
        let bounds = self.bounds();
        if let Some(cam) = &mut self.camera {
            cam.frame(&bounds, self.aspect.max(1e-3));
        }
    }

    /// Switches the view between perspective and orthographic, keeping what is seen at the target.
    pub fn toggle_projection(&mut self) {
        if let Some(cam) = &mut self.camera {
            let h = cam.visible_height();
            cam.projection = match cam.projection {
                Projection::Perspective { .. } => Projection::Orthographic { height: h },
                Projection::Orthographic { .. } => {
                    let fov = 40.0f64;
                    // Move the eye so the target plane shows the same height.
                    let d = h * 0.5 / (fov.to_radians() * 0.5).tan();
                    cam.position = cam.target - cam.forward() * d;
                    Projection::Perspective { fov_y_deg: fov }
                }
            };
        }
    }

    /// Puts the view back on the scene's active camera (or the default framed view without one).
    pub fn reset_view(&mut self, scene: &Scene) {
        let aspect = self.aspect.max(1e-3);
        self.camera = scene_camera(scene, None, &self.items, aspect);
    }

    /// The node whose body is under viewport point `pos`, if any.
    pub fn pick(&self, state: &EditorState, pos: Pos2) -> Option<NodePath> {
        let ray = self.screen_map()?.ray(pos)?;
        let index = self.pick.get_or_init(|| state.evaluation.as_ref().map(|e| PickIndex::new(e)).unwrap_or_default());
        let hit = index.pick(&ray)?;
        leaf_of_tag(&state.scene, hit.tag)
            .or_else(|| state.evaluation.as_ref().and_then(|e| e.nodes.get(hit.item)).map(|n| vec![n.index]))
    }

    /// The handles at the first selected node, if it exists and a view is laid out.
    pub fn gizmo(&self, state: &EditorState) -> Option<Gizmo> {
        let map = self.screen_map()?;
        let path = state.selection.first()?;
        let mut origin = node_origin(&state.scene, path)?;
        if let Some(Drag::Move { origin: o, delta, .. }) = &self.drag {
            origin = *o + *delta;
        }
        Some(Gizmo::new(origin, &map))
    }

    /// Centre and radius of the sphere on which a directional light's handle sits.
    fn light_sphere(&self) -> (DVec3, f64) {
        let b = self.bounds();
        if b.is_empty() {
            (DVec3::ZERO, 5.0)
        } else {
            // A little outside the bounding sphere's core, so the handle is in view when the scene is.
            (b.center(), (b.size().length() * 0.35).max(1.0))
        }
    }

    /// Screen position of the light's handle.
    pub fn light_handle(&self, state: &EditorState) -> Option<Pos2> {
        let (c, r) = self.light_sphere();
        self.screen_map()?.project(light_anchor(&self.light(&state.scene), c, r)?)
    }

    /// Shows the view in all of `ui`'s remaining space and handles its input.
    pub fn show(&mut self, ui: &mut egui::Ui, state: &mut EditorState) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        let size = [(rect.width() * ppp).round().max(1.0) as u32, (rect.height() * ppp).round().max(1.0) as u32];
        self.aspect = size[0] as f64 / size[1] as f64;
        self.rect = Some(rect);

        if self.items_revision != Some(state.revision) {
            // Prepared on the worker thread with the evaluation (cloning shares the meshes).
            self.items = match &*state.render_items {
                Ok(items) => items.clone(),
                Err(e) => {
                    self.error = Some(e.clone());
                    Vec::new()
                }
            };
            // Built on the worker for these items: the frame that shows them draws no shadow map.
            if let Some(shadow) = state.prepared_shadow.take() {
                self.renderer.adopt_shadow(shadow);
            }
            self.pick = std::cell::OnceCell::new();
            self.items_revision = Some(state.revision);
        }
        self.follow_active_camera(&state.scene);
        self.input(ui, &response, state);
        let zooming = response.hovered() && ui.input(|i| i.smooth_scroll_delta.y != 0.0);
        if self.navigating || zooming {
            // Moving the view is what must stay fluid; an evaluation running meanwhile waits.
            state.yield_to_ui();
        }
        let divisor = if self.navigating { self.nav_divisor.max(2) } else { 1 };
        if self.redraw(ui.ctx(), state, render_size(size, divisor)) && self.navigating {
            self.nav_divisor = next_divisor(divisor, self.frame_ms);
        }
        let painter = ui.painter_at(rect);
        match &self.texture {
            Some(t) => {
                let uv = Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                painter.image(t.id(), rect, uv, Color32::WHITE);
            }
            None => {
                painter.rect_filled(rect, 0.0, Color32::from_gray(40));
            }
        }
        if let (Some(map), Some(g)) = (self.screen_map(), self.gizmo(state)) {
            let active = match &self.drag {
                Some(Drag::Move { handle, .. }) => Some(*handle),
                _ => None,
            };
            g.paint(&map, &painter, active);
        }
        if let Some(p) = self.light_handle(state) {
            let dragging = matches!(self.drag, Some(Drag::Light { .. }));
            let c = if dragging { Color32::YELLOW } else { Color32::from_rgb(255, 220, 90) };
            painter.circle_filled(p, 6.0, c);
            painter.circle_stroke(p, 9.0, Stroke::new(1.5, Color32::BLACK));
            if let Some(map) = self.screen_map() {
                let (center, _) = self.light_sphere();
                if let Some(cp) = map.project(center) {
                    painter.line_segment([p, cp], Stroke::new(1.0, c.gamma_multiply(0.5)));
                }
            }
        }
        if let Some(e) = &self.error {
            painter.text(
                rect.left_top() + Vec2::splat(8.0),
                egui::Align2::LEFT_TOP,
                format!("render failed: {e}"),
                egui::FontId::proportional(14.0),
                Color32::LIGHT_RED,
            );
        }
    }

    /// Sets the view camera on first draw (framing the scene if the active camera cuts it) and
    /// whenever the scene's active camera changes (a switch, an undo, another file).
    fn follow_active_camera(&mut self, scene: &Scene) {
        let active = scene.camera().cloned();
        if let Some((framed, aspect)) = &self.auto_framed {
            if self.camera.as_ref() != Some(framed) {
                self.auto_framed = None;
            } else if *aspect != self.aspect {
                self.camera = None;
            }
        }
        if self.active_seen.as_ref() == Some(&active) && self.camera.is_some() {
            return;
        }
        let first = self.camera.is_none();
        self.active_seen = Some(active);
        let aspect = self.aspect.max(1e-3);
        self.camera = scene_camera(scene, None, &self.items, aspect);
        if first {
            let bounds = self.bounds();
            if let Some(cam) = &mut self.camera {
                if !fits(cam, &bounds, aspect) {
                    cam.frame(&bounds, aspect);
                    self.auto_framed = Some((cam.clone(), self.aspect));
                }
            }
        }
    }

    fn input(&mut self, ui: &egui::Ui, response: &egui::Response, state: &mut EditorState) {
        let typing = ui.ctx().egui_wants_keyboard_input();
        if self.drag.is_some() && ui.input(|i| i.key_pressed(Key::Escape)) {
            self.cancel_drag(state);
            return;
        }
        if response.drag_started_by(egui::PointerButton::Primary) && self.drag.is_none() {
            let at = ui.input(|i| i.pointer.press_origin()).or(response.interact_pointer_pos());
            if let Some(at) = at {
                self.start_drag(state, at);
            }
        }
        if self.drag.is_some() {
            if let Some(pos) = ui.input(|i| i.pointer.latest_pos()) {
                if response.dragged() {
                    let snap = ui.input(|i| i.modifiers.command || i.modifiers.ctrl);
                    self.update_drag(state, pos, snap);
                }
            }
            // Also when the pointer rests: the newest position goes out once the last one is in.
            self.commit_latest(state);
            if response.drag_stopped() || !ui.input(|i| i.pointer.any_down()) {
                self.finish_drag(state);
            }
            self.navigating = false;
            return;
        }
        self.navigating = response.dragged() && ui.input(|i| i.pointer.any_down());
        if let Some(pos) = response.hover_pos() {
            let on_arrow = self.gizmo(state).zip(self.screen_map()).and_then(|(g, m)| g.grab(&m, pos)).is_some();
            let on_light = self.light_handle(state).is_some_and(|p| (p - pos).length() <= GRAB_POINTS);
            if on_arrow || on_light {
                ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
            }
        }
        if response.clicked() {
            if let Some(pos) = response.interact_pointer_pos() {
                let additive = ui.input(|i| i.modifiers.shift || i.modifiers.command);
                let on_handle = self.gizmo(state).zip(self.screen_map()).and_then(|(g, m)| g.grab(&m, pos)).is_some();
                if !on_handle {
                    match self.pick(state, pos) {
                        Some(path) => state.select(path, additive),
                        None if !additive => {
                            state.selection.clear();
                            state.reload_props();
                        }
                        None => {}
                    }
                }
            }
        }
        if let Some(cam) = &mut self.camera {
            let d = response.drag_delta();
            let (shift, right) = (ui.input(|i| i.modifiers.shift), response.dragged_by(egui::PointerButton::Secondary));
            if d != Vec2::ZERO {
                if shift || right || response.dragged_by(egui::PointerButton::Middle) {
                    let h = response.rect.height().max(1.0) as f64;
                    cam.pan(-(d.x as f64) / h, d.y as f64 / h);
                } else if response.dragged_by(egui::PointerButton::Primary) {
                    cam.orbit(-(d.x as f64) * ORBIT_PER_POINT, d.y as f64 * ORBIT_PER_POINT);
                }
            }
            if response.hovered() {
                let scroll = ui.input(|i| i.smooth_scroll_delta.y);
                if scroll != 0.0 {
                    cam.zoom((scroll as f64 * ZOOM_PER_POINT).exp());
                }
            }
        }
        if typing {
            return;
        }
        let pressed = |k: Key, m: Modifiers| ui.input(|i| i.key_pressed(k) && i.modifiers.matches_exact(m));
        if pressed(Key::F, Modifiers::NONE) {
            self.frame_all();
        }
        // Blender's numpad keys. egui 0.37 cannot tell the numpad's digits from the top row's:
        // egui-winit maps both `KeyCode::Numpad1` and `KeyCode::Digit1` to `Key::Num1` (also as
        // the physical key) and drops winit's key location, so the top-row digits act too.
        let presets = [
            (Key::Num1, Modifiers::NONE, ViewPreset::Front),
            (Key::Num1, Modifiers::CTRL, ViewPreset::Back),
            (Key::Num3, Modifiers::NONE, ViewPreset::Right),
            (Key::Num3, Modifiers::CTRL, ViewPreset::Left),
            (Key::Num7, Modifiers::NONE, ViewPreset::Top),
            (Key::Num7, Modifiers::CTRL, ViewPreset::Bottom),
            (Key::Num9, Modifiers::NONE, ViewPreset::Iso),
        ];
        for (k, m, p) in presets {
            if pressed(k, m) {
                self.view_preset(p);
            }
        }
        if pressed(Key::Num5, Modifiers::NONE) {
            self.toggle_projection();
        }
        if pressed(Key::Num0, Modifiers::NONE) {
            self.reset_view(&state.scene);
        }
    }

    fn start_drag(&mut self, state: &EditorState, at: Pos2) {
        let Some(map) = self.screen_map() else { return };
        if let (Some(g), Some(path)) = (self.gizmo(state), state.selection.first()) {
            if let Some(handle) = g.grab(&map, at) {
                let Some(start) = map.ray(at).and_then(|r| handle.point(&r, g.origin)) else { return };
                self.drags += 1;
                self.drag = Some(Drag::Move {
                    path: path.clone(),
                    handle,
                    origin: g.origin,
                    start,
                    scene: state.scene.clone(),
                    delta: DVec3::ZERO,
                    angle: 0.0,
                    turned: 0.0,
                    last: start,
                    nested: path.len() > 1,
                    latest: None,
                    key: format!("move {path:?} drag {}", self.drags),
                    committed: false,
                });
                if path.len() > 1 {
                    self.operand = operand_overlay(state, path).map(|item| (item, DMat4::IDENTITY));
                }
                return;
            }
        }
        if let Some(p) = self.light_handle(state) {
            if (p - at).length() <= GRAB_POINTS {
                let (center, radius) = self.light_sphere();
                let light = self.light(&state.scene);
                if let Some(anchor) = light_anchor(&light, center, radius) {
                    self.drags += 1;
                    let key = format!("light drag {}", self.drags);
                    self.drag = Some(Drag::Light { light, anchor, center, key });
                }
            }
        }
    }

    /// Follows the pointer at `pos`; with `snap` (Ctrl held), in steps ([`snapped`]).
    fn update_drag(&mut self, state: &mut EditorState, pos: Pos2, snap: bool) {
        let Some(map) = self.screen_map() else { return };
        let Some(ray) = map.ray(pos) else { return };
        let (_, radius) = self.light_sphere();
        match &mut self.drag {
            Some(Drag::Move {
                path, handle, origin, start, scene, delta, angle, turned, last, nested, latest, ..
            }) => {
                let Some(p) = handle.point(&ray, *origin) else { return };
                if let Handle::Ring(a) = *handle {
                    // Summed in small steps, so a drag may turn more than half a turn.
                    *turned += angle_about(a.vec(), *last - *origin, p - *origin);
                    *last = p;
                    *angle = if snap { snapped(*turned, ANGLE_STEP) } else { *turned };
                } else {
                    let d = p - *start;
                    *delta = if snap { d.map(|x| snapped(x, MOVE_STEP)) } else { d };
                }
                let edit = Edit { handle: *handle, origin: *origin, delta: *delta, angle: *angle };
                if *nested {
                    if let Some(next) = edit.apply(scene, path) {
                        *latest = Some(Box::new(next));
                    }
                    if let Some((_, at)) = &mut self.operand {
                        *at = edit.preview();
                    }
                    self.commit_latest(state);
                } else if let Some(&top) = path.first() {
                    self.preview = Some((top, edit.preview()));
                }
            }
            Some(Drag::Light { light, center, .. }) if matches!(light.kind, LightKind::Directional { .. }) => {
                self.light_preview = Some(light_at(light, on_sphere(&ray, *center, radius), *center));
            }
            Some(Drag::Light { light, anchor, center, .. }) => {
                let n = map.camera.forward();
                let denom = ray.dir.dot(n);
                if denom.abs() < 1e-12 {
                    return;
                }
                let t = (*anchor - ray.origin).dot(n) / denom;
                self.light_preview = Some(light_at(light, ray.at(t), *center));
            }
            None => {}
        }
    }

    /// Commits a nested drag's newest position once no evaluation runs (each result is shown
    /// before the next starts; the overlay follows the pointer meanwhile).
    fn commit_latest(&mut self, state: &mut EditorState) {
        if let Some(Drag::Move { latest, key, committed, nested: true, .. }) = &mut self.drag {
            if !state.is_evaluating() {
                if let Some(next) = latest.take() {
                    *committed |= state.commit(*next, Some(key));
                }
            }
        }
    }

    fn finish_drag(&mut self, state: &mut EditorState) {
        let revision = state.revision;
        let committed = match self.drag.take() {
            Some(Drag::Move { nested: true, latest, key, .. }) => {
                // The final position supersedes an evaluation still running for an older one.
                let sent = latest.is_some_and(|next| state.commit(*next, Some(&key)));
                sent || state.is_evaluating()
            }
            Some(Drag::Move { path, handle, origin, scene, delta, angle, nested: false, key, .. }) => {
                let edit = Edit { handle, origin, delta, angle };
                !edit.is_none() && edit.apply(&scene, &path).is_some_and(|next| state.commit(next, Some(&key)))
            }
            Some(Drag::Light { key, .. }) => self.light_preview.clone().is_some_and(|l| state.set_light(l, Some(&key))),
            _ => false,
        };
        if committed {
            self.preview_until = Some(revision);
        } else {
            self.preview = None;
            self.light_preview = None;
            self.operand = None;
        }
    }

    fn cancel_drag(&mut self, state: &mut EditorState) {
        if let Some(Drag::Move { committed: true, .. }) = self.drag.take() {
            state.undo();
        }
        self.preview = None;
        self.light_preview = None;
        self.operand = None;
    }

    /// Keeps the tinted copies of the selected nodes inside composites up to date: a selected
    /// node inside a composite is shown by its own surviving triangles (the ones carrying the
    /// source tags of its leaves), outlined, within the object that contains it.
    fn update_highlight(&mut self, state: &EditorState) {
        let Some(e) = &state.evaluation else {
            self.highlight = None;
            return;
        };
        let leaves = leaf_paths(&state.scene);
        let mut want: Vec<(usize, Vec<SourceTag>)> = Vec::new();
        for sel in state.selection.iter().filter(|p| p.len() > 1) {
            let tags =
                leaves.iter().enumerate().filter(|(_, l)| l.starts_with(sel)).map(|(k, _)| SourceTag(k as u32 + 1));
            match want.iter_mut().find(|(t, _)| *t == sel[0]) {
                Some((_, v)) => v.extend(tags),
                None => want.push((sel[0], tags.collect())),
            }
        }
        for (_, v) in &mut want {
            v.sort();
            v.dedup();
        }
        if self.highlight.as_ref().is_some_and(|h| h.revision == state.revision && h.wanted == want) {
            return;
        }
        let parts = want
            .iter()
            .filter_map(|(top, tags)| {
                let node = e.nodes.iter().find(|n| n.index == *top)?;
                let m = &node.mesh;
                let triangles: Vec<[u32; 3]> =
                    m.triangles.iter().zip(&m.tags).filter(|(_, t)| tags.contains(t)).map(|(tri, _)| *tri).collect();
                if triangles.is_empty() {
                    return None;
                }
                let part = Mesh::from_triangles(m.positions.clone(), triangles, tags[0]);
                let mut item = RenderItem::new(&part).ok()?.with_color(HIGHLIGHT_COLOR);
                item.casts_shadow = false;
                Some((*top, item))
            })
            .collect();
        self.highlight = Some(Highlight { revision: state.revision, wanted: want, parts });
    }

    /// Renders a new frame if anything it depends on changed; true if it rendered one.
    fn redraw(&mut self, ctx: &egui::Context, state: &EditorState, size: [u32; 2]) -> bool {
        if self.preview_until.is_some_and(|r| r != state.revision) && self.drag.is_none() {
            self.preview_until = None;
            self.preview = None;
            self.light_preview = None;
            self.operand = None;
        }
        let Some(camera) = self.camera.clone() else {
            return false;
        };
        // A selected node inside a composite outlines the top-level object that contains it.
        let mut outlined: Vec<usize> = state.selection.iter().filter_map(|p| p.first().copied()).collect();
        outlined.sort();
        outlined.dedup();
        let light = self.light(&state.scene);
        let now = Drawn {
            revision: state.revision,
            outlined,
            selection: state.selection.clone(),
            size,
            camera,
            light: light.clone(),
            display: self.display,
            preview: self.preview,
            operand: self.operand.as_ref().map(|(_, at)| *at),
        };
        if self.drawn.as_ref() == Some(&now) {
            return false;
        }
        let placed = |top: usize| match now.preview {
            Some((i, m)) if i == top => m,
            _ => DMat4::IDENTITY,
        };
        if let Some(e) = &state.evaluation {
            for (item, top) in self.items.iter_mut().zip(&e.nodes) {
                item.outlined = self.display.wireframe || now.outlined.contains(&top.index);
                item.transform = placed(top.index);
            }
        }
        self.update_highlight(state);
        // The tinted copies go first: the depth test is strict in submission order, so on their
        // (identical) triangles they win over the full mesh drawn after them.
        let mut list: Vec<RenderItem> = Vec::with_capacity(self.items.len() + 2);
        if let Some((item, at)) = &self.operand {
            // First, so it shows over the composite where their surfaces coincide.
            list.push(item.clone().with_transform(*at * item.transform));
        }
        if let Some(h) = &self.highlight {
            list.extend(h.parts.iter().map(|(top, item)| item.clone().with_transform(placed(*top))));
        }
        list.extend(self.items.iter().cloned());
        let mut settings = Settings::sized(size[0], size[1]);
        settings.shading = self.display.shading;
        settings.shadows = self.display.shadows;
        settings.ground_plane = self.display.ground;
        (settings.overlay, settings.overlay_color) = if self.display.wireframe {
            (Overlay::Wireframe, WIRE_COLOR)
        } else {
            (Overlay::Silhouette, SELECTION_COLOR)
        };
        if let Some(old) = self.frame.take() {
            // Its pixels are in the texture already; the renderer refills its buffers.
            self.renderer.recycle(old);
        }
        let start = Instant::now();
        match self.renderer.render(&list, &now.camera, &light, &settings) {
            Ok(frame) => {
                self.frame_ms = start.elapsed().as_secs_f64() * 1e3;
                let image =
                    ColorImage::from_rgba_unmultiplied([frame.width as usize, frame.height as usize], &frame.rgba);
                match &mut self.texture {
                    Some(t) => t.set(image, TextureOptions::LINEAR),
                    None => self.texture = Some(ctx.load_texture("lathe-viewport", image, TextureOptions::LINEAR)),
                }
                self.frame = Some(frame);
                self.error = None;
            }
            Err(e) => self.error = Some(e.to_string()),
        }
        self.drawn = Some(now);
        true
    }
}

/// The overlay of a node inside a composite while it is dragged: its own mesh (clip included) in
/// world space, tinted, casting no shadow (so the cached shadow map stays valid while it moves).
/// Evaluated on the spot, once per drag: a body or an import is quick; a composite operand would
/// need its boolean, so it gets none.
fn operand_overlay(state: &EditorState, path: &[usize]) -> Option<RenderItem> {
    let node = state.scene.node(path)?;
    if matches!(node.kind, NodeKind::Composite(_)) {
        return None;
    }
    let mut alone = Scene::default();
    alone.nodes.push(node.clone());
    let evaluation = Evaluator::new().evaluate(&alone, state.base_dir()).ok()?;
    let mesh = &evaluation.nodes.first()?.mesh;
    let mut item =
        RenderItem::new(mesh).ok()?.with_color(OPERAND_COLOR).with_transform(parent_world(&state.scene, path));
    item.casts_shadow = false;
    Some(item)
}

/// Pixels above which a navigating frame renders at half width and height.
const NAVIGATION_FULL_PIXELS: u32 = 640 * 360;

/// Coarsest divisor of width and height while navigating.
const NAV_MAX_DIVISOR: u32 = 4;
/// Render milliseconds of a navigating frame above which the next renders coarser: with the
/// UI's own work it keeps a frame inside the 33 ms budget with room for a busy machine.
const NAV_SLOW_MS: f64 = 16.0;
/// Render milliseconds below which the next navigating frame renders finer (the gap to
/// [`NAV_SLOW_MS`] keeps the resolution from flickering between two divisors).
const NAV_FAST_MS: f64 = 6.0;

/// The size to render a `size` viewport at: divided by `divisor` in each direction on a big
/// viewport (while the camera is dragged: a quarter of the pixels or fewer keeps orbiting fluid;
/// the texture is stretched with linear filtering), the full size for a divisor of 1.
fn render_size(size: [u32; 2], divisor: u32) -> [u32; 2] {
    if divisor > 1 && size[0] * size[1] > NAVIGATION_FULL_PIXELS {
        [(size[0] / divisor).max(1), (size[1] / divisor).max(1)]
    } else {
        size
    }
}

/// The navigation divisor after a frame at `divisor` that took `render_ms` to render.
fn next_divisor(divisor: u32, render_ms: f64) -> u32 {
    if render_ms > NAV_SLOW_MS {
        (divisor + 1).min(NAV_MAX_DIVISOR)
    } else if render_ms < NAV_FAST_MS {
        divisor.saturating_sub(1).max(2)
    } else {
        divisor
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lathe::render::scene_items;

    #[test]
    fn navigating_renders_a_quarter_of_the_pixels_of_big_viewports_only() {
        assert_eq!(render_size([1280, 720], 2), [640, 360]);
        assert_eq!(render_size([1280, 720], 1), [1280, 720]);
        assert_eq!(render_size([640, 360], 2), [640, 360]);
        assert_eq!(render_size([1280, 720], 4), [320, 180]);
    }

    #[test]
    fn slow_navigating_frames_coarsen_the_resolution_and_fast_ones_refine_it() {
        assert_eq!(next_divisor(2, 30.0), 3);
        assert_eq!(next_divisor(3, 30.0), 4);
        assert_eq!(next_divisor(4, 30.0), 4, "never coarser than a sixteenth of the pixels");
        assert_eq!(next_divisor(4, 10.0), 4, "between the thresholds it stays");
        assert_eq!(next_divisor(4, 2.0), 3);
        assert_eq!(next_divisor(2, 2.0), 2, "never finer than half while navigating");
    }

    #[test]
    fn the_demo_scenes_front_camera_cuts_it_and_framing_makes_it_fit() {
        let state = EditorState::demo();
        let items = scene_items(state.evaluation.as_ref().unwrap()).unwrap();
        let bounds = items_bounds(&items);
        let mut cam = state.scene.camera().unwrap().clone();
        // A viewport between the side panels is about as wide as it is high.
        let aspect = 1.1;
        assert!(!fits(&cam, &bounds, aspect), "the demo camera now fits: this test no longer covers the fix");
        cam.frame(&bounds, aspect);
        assert!(fits(&cam, &bounds, aspect));
    }
}
