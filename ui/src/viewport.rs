//! The 3D view: the software renderer's frame shown as an egui texture, redrawn only when the
//! evaluation, the camera or the panel size changed; orbit / pan / zoom / frame-all input.

use std::time::Instant;

use egui::{Color32, ColorImage, Key, Rect, Sense, TextureHandle, TextureOptions, Vec2};
use lathe::render::{items_bounds, scene_camera, scene_items, Overlay, RenderItem, Renderer, Rgba, Settings};
use lathe::scene::Camera;

use crate::state::EditorState;

/// Radians of orbit per point of drag.
const ORBIT_PER_POINT: f64 = 0.01;
/// Zoom factor exponent per point of scroll.
const ZOOM_PER_POINT: f64 = 0.002;

/// Linear colour of the selection outline (orange).
const SELECTION_COLOR: Rgba = [1.0, 0.35, 0.02, 1.0];

/// What was last drawn, to skip identical frames.
#[derive(Clone, Debug, PartialEq)]
struct Drawn {
    revision: u64,
    /// Top-level scene indices drawn with a selection outline.
    outlined: Vec<usize>,
    size: [u32; 2],
    camera: Camera,
}

/// Viewport state: camera, prepared render items, renderer buffers and the texture.
#[derive(Default)]
pub struct Viewport {
    /// The view camera (made from the scene's camera on first draw).
    pub camera: Option<Camera>,
    items: Vec<RenderItem>,
    items_revision: Option<u64>,
    renderer: Renderer,
    texture: Option<TextureHandle>,
    drawn: Option<Drawn>,
    /// Milliseconds the last frame took to render.
    pub frame_ms: f64,
    /// Why the last frame failed, if it did.
    pub error: Option<String>,
}

impl Viewport {
    /// Shows the view in all of `ui`'s remaining space and handles its input.
    pub fn show(&mut self, ui: &mut egui::Ui, state: &EditorState) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        let size = [(rect.width() * ppp).round().max(1.0) as u32, (rect.height() * ppp).round().max(1.0) as u32];
        let aspect = size[0] as f64 / size[1] as f64;

        if self.items_revision != Some(state.revision) {
            self.items = match &state.evaluation {
                Some(e) => scene_items(e).unwrap_or_else(|e| {
                    self.error = Some(e.to_string());
                    Vec::new()
                }),
                None => Vec::new(),
            };
            self.items_revision = Some(state.revision);
        }
        if self.camera.is_none() {
            self.camera = scene_camera(&state.scene, None, &self.items, aspect);
        }
        if let Some(cam) = &mut self.camera {
            let d = response.drag_delta();
            let (shift, right) = (ui.input(|i| i.modifiers.shift), response.dragged_by(egui::PointerButton::Secondary));
            if d != Vec2::ZERO {
                if shift || right || response.dragged_by(egui::PointerButton::Middle) {
                    let h = rect.height().max(1.0) as f64;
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
            let typing = ui.ctx().egui_wants_keyboard_input();
            if !typing && ui.input(|i| i.key_pressed(Key::F) && i.modifiers.is_none()) {
                cam.frame(&items_bounds(&self.items), aspect);
            }
        }
        self.redraw(ui.ctx(), state, size);
        match &self.texture {
            Some(t) => {
                let uv = Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                ui.painter_at(rect).image(t.id(), rect, uv, Color32::WHITE);
            }
            None => {
                ui.painter_at(rect).rect_filled(rect, 0.0, Color32::from_gray(40));
            }
        }
        if let Some(e) = &self.error {
            ui.painter_at(rect).text(
                rect.left_top() + Vec2::splat(8.0),
                egui::Align2::LEFT_TOP,
                format!("render failed: {e}"),
                egui::FontId::proportional(14.0),
                Color32::LIGHT_RED,
            );
        }
    }

    /// Renders a new frame if anything it depends on changed.
    fn redraw(&mut self, ctx: &egui::Context, state: &EditorState, size: [u32; 2]) {
        let Some(camera) = self.camera.clone() else {
            return;
        };
        // A selected node inside a composite outlines the top-level object that contains it.
        let mut outlined: Vec<usize> = state.selection.iter().filter_map(|p| p.first().copied()).collect();
        outlined.sort();
        outlined.dedup();
        let now = Drawn { revision: state.revision, outlined, size, camera };
        if self.drawn.as_ref() == Some(&now) {
            return;
        }
        if let Some(e) = &state.evaluation {
            for (item, top) in self.items.iter_mut().zip(&e.nodes) {
                item.outlined = now.outlined.contains(&top.index);
            }
        }
        let light = state.scene.light.clone().unwrap_or_default();
        let mut settings = Settings::sized(size[0], size[1]);
        settings.overlay = Overlay::Silhouette;
        settings.overlay_color = SELECTION_COLOR;
        let start = Instant::now();
        match self.renderer.render(&self.items, &now.camera, &light, &settings) {
            Ok(frame) => {
                self.frame_ms = start.elapsed().as_secs_f64() * 1e3;
                let image =
                    ColorImage::from_rgba_unmultiplied([frame.width as usize, frame.height as usize], &frame.rgba);
                match &mut self.texture {
                    Some(t) => t.set(image, TextureOptions::LINEAR),
                    None => self.texture = Some(ctx.load_texture("lathe-viewport", image, TextureOptions::LINEAR)),
                }
                self.error = None;
            }
            Err(e) => self.error = Some(e.to_string()),
        }
        self.drawn = Some(now);
    }
}
