//! The profile editor: a 2D canvas of the selected body's profile in the (r, h) half-plane, with
//! the axis drawn. Drag a point to move it, double-click a segment to add a point there, select a
//! point and press Delete to remove it, toggle it sharp or smooth, snap to a grid. Every change
//! revolves live in the viewport; one drag is one undo step. Editing a preset body turns it into a
//! custom profile. Invalid profiles (self-crossing, r < 0, …) are refused with the profile
//! module's own message, and the body keeps its last valid profile.

use egui::{Color32, DragValue, Key, Modifiers, Pos2, Rect, RichText, Sense, Stroke};
use glam::DVec2;
use lathe::profile::{preset, PresetParams, Profile, ProfilePoint};
use lathe::scene::{BodySource, NodeKind};

use crate::edit::NodePath;
use crate::state::{EditorState, Notice};
use crate::undo_keys::{drag_key, end_drag};

/// Points (screen) within which a point or segment is grabbed.
const GRAB: f32 = 8.0;
/// Empty margin around the fitted profile, in points.
const MARGIN: f32 = 24.0;
/// Height of the canvas in points.
pub const CANVAS_HEIGHT: f32 = 200.0;

/// World (r, h) ↔ canvas points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CanvasMap {
    /// The canvas.
    pub rect: Rect,
    /// World point at the canvas centre.
    pub center: DVec2,
    /// Points per world unit.
    pub scale: f64,
}

impl CanvasMap {
    /// A map showing `profile`'s points and the axis, uniformly scaled into `rect`.
    pub fn fit(profile: &Profile, rect: Rect) -> CanvasMap {
        let (mut lo, mut hi) = (DVec2::new(0.0, f64::INFINITY), DVec2::new(0.0, f64::NEG_INFINITY));
        for p in &profile.points {
            lo = lo.min(DVec2::new(p.r, p.h));
            hi = hi.max(DVec2::new(p.r, p.h));
        }
        if !(lo.is_finite() && hi.is_finite()) {
            (lo, hi) = (DVec2::ZERO, DVec2::ONE);
        }
        let size = (hi - lo).max(DVec2::splat(1e-6));
        let avail =
            DVec2::new((rect.width() - 2.0 * MARGIN).max(10.0) as f64, (rect.height() - 2.0 * MARGIN).max(10.0) as f64);
        let scale = (avail.x / size.x).min(avail.y / size.y);
        CanvasMap { rect, center: (lo + hi) * 0.5, scale }
    }

    /// The canvas point of (r, h).
    pub fn to_screen(&self, p: DVec2) -> Pos2 {
        let c = self.rect.center();
        Pos2::new(c.x + ((p.x - self.center.x) * self.scale) as f32, c.y - ((p.y - self.center.y) * self.scale) as f32)
    }

    /// The (r, h) of a canvas point.
    pub fn to_world(&self, s: Pos2) -> DVec2 {
        let c = self.rect.center();
        DVec2::new(self.center.x + (s.x - c.x) as f64 / self.scale, self.center.y - (s.y - c.y) as f64 / self.scale)
    }
}

/// A point drag in progress.
#[derive(Clone, Debug)]
struct PointDrag {
    index: usize,
    /// The canvas mapping frozen for the drag, so the profile does not slide under the pointer.
    map: CanvasMap,
    profile: Profile,
    /// Whether an edit of this drag was committed (Escape then undoes it).
    committed: bool,
}

/// Profile editor state that outlives a frame.
#[derive(Clone, Debug)]
pub struct ProfileEditor {
    /// Whether dragged and added points snap to the grid.
    pub snap: bool,
    /// Grid spacing in scene units.
    pub grid: f64,
    /// The selected point.
    pub selected: Option<usize>,
    /// The node being edited (a change of selection resets the point selection).
    path: Option<NodePath>,
    drag: Option<PointDrag>,
    /// The mapping of the last frame.
    pub map: Option<CanvasMap>,
    /// Whether the pointer was over the canvas last frame (Delete then removes a point).
    hovered: bool,
    /// Why the last edit was refused.
    pub error: Option<String>,
}

impl Default for ProfileEditor {
    fn default() -> Self {
        ProfileEditor {
            snap: false,
            grid: 0.25,
            selected: None,
            path: None,
            drag: None,
            map: None,
            hovered: false,
            error: None,
        }
    }
}

/// The editable profile of the node at `path`: its own, or its preset's evaluated profile.
pub fn editable_profile(state: &EditorState, path: &[usize]) -> Result<Profile, String> {
    let node = state.scene.node(path).ok_or("no node selected")?;
    let NodeKind::Body(body) = &node.kind else {
        return Err("the selection is not a body of revolution".into());
    };
    match &body.source {
        BodySource::Profile(p) => Ok(p.clone()),
        BodySource::Preset(spec) => {
            let params = PresetParams {
                width: spec.width.map(|w| w.get()),
                height: spec.height.map(|h| h.get()),
                params: spec.params.clone(),
            };
            preset(&spec.name, &params).map_err(|e| e.to_string())
        }
        BodySource::Composition(_) => Err("a 2D composition body has no single profile to edit".into()),
    }
}

impl ProfileEditor {
    /// Canvas position of point `i` as last drawn.
    pub fn point_pos(&self, state: &EditorState, i: usize) -> Option<Pos2> {
        let p = editable_profile(state, self.path.as_ref()?).ok()?.points.get(i).copied()?;
        Some(self.map?.to_screen(DVec2::new(p.r, p.h)))
    }

    /// Handles Delete for the selected point before the editor's global shortcuts see it (which
    /// would delete the selected node); call once per frame before them.
    pub fn keys(&mut self, ui: &mut egui::Ui, state: &mut EditorState) {
        if !self.hovered || ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let (Some(i), Some(path)) = (self.selected, self.path.clone()) else { return };
        if !ui.input_mut(|inp| inp.consume_key(Modifiers::NONE, Key::Delete)) {
            return;
        }
        let Ok(mut profile) = editable_profile(state, &path) else { return };
        if i < profile.points.len() {
            profile.points.remove(i);
            self.selected = None;
            self.apply(state, &path, profile, None);
        }
    }

    fn apply(&mut self, state: &mut EditorState, path: &[usize], profile: Profile, key: Option<&str>) -> bool {
        let ok = state.set_profile(path, profile, key);
        self.error = if ok {
            None
        } else {
            match &state.notice {
                Some(Notice::Error(e)) => Some(e.clone()),
                _ => Some("the profile was refused".into()),
            }
        };
        ok
    }

    fn snapped(&self, p: DVec2) -> DVec2 {
        if self.snap && self.grid > 0.0 {
            (p / self.grid).round() * self.grid
        } else {
            p
        }
    }

    /// Draws the editor for the first selected node.
    pub fn show(&mut self, ui: &mut egui::Ui, state: &mut EditorState) {
        // One height whatever is shown (a hint, or header, point row, canvas and message), so the
        // viewport above does not jump when the selection changes.
        let row = ui.spacing().interact_size.y + ui.spacing().item_spacing.y;
        ui.set_min_height(CANVAS_HEIGHT + 4.0 * row);
        let path = state.selection.first().cloned();
        if path != self.path {
            self.path = path.clone();
            self.selected = None;
            self.drag = None;
            self.error = None;
        }
        let profile = match path.as_ref().map(|p| editable_profile(state, p)) {
            Some(Ok(p)) => p,
            other => {
                let why = match other {
                    Some(Err(e)) => e,
                    _ => "select a body to edit its profile".into(),
                };
                ui.label(format!("Profile: {why}."));
                self.hovered = false;
                self.map = None;
                return;
            }
        };
        let Some(path) = path else { return };
        let is_preset = matches!(
            state.scene.node(&path).map(|n| &n.kind),
            Some(NodeKind::Body(b)) if matches!(b.source, BodySource::Preset(_))
        );
        ui.horizontal_wrapped(|ui| {
            ui.label(RichText::new("Profile").strong());
            if is_preset {
                ui.label(RichText::new("(a preset: editing makes it a custom profile)").weak());
            }
            ui.checkbox(&mut self.snap, "Snap to grid");
            ui.add(DragValue::new(&mut self.grid).range(0.001..=100.0).speed(0.01).prefix("grid ").suffix(" u"));
            ui.label(RichText::new("drag a point · double-click a segment to add · Delete removes").weak());
        });
        let mut edited: Option<(Profile, bool)> = None;
        if let Some(i) = self.selected.filter(|&i| i < profile.points.len()) {
            let mut p = profile.points[i];
            let before = p;
            let mut released = false;
            ui.horizontal(|ui| {
                ui.label(format!("Point {i}"));
                let r = ui.add(DragValue::new(&mut p.r).speed(0.01).prefix("r ").suffix(" u"));
                released |= r.drag_stopped() || r.lost_focus();
                let r = ui.add(DragValue::new(&mut p.h).speed(0.01).prefix("h ").suffix(" u"));
                released |= r.drag_stopped() || r.lost_focus();
                ui.checkbox(&mut p.smooth, "Smooth");
                if ui.button("Delete point").clicked() {
                    let mut q = profile.clone();
                    q.points.remove(i);
                    self.selected = None;
                    edited = Some((q, false));
                }
            });
            if p != before && edited.is_none() {
                let mut q = profile.clone();
                q.points[i] = p;
                edited = Some((q, before.smooth == p.smooth));
            }
            if released {
                end_drag(ui, "profile point");
            }
        } else {
            ui.horizontal(|ui| {
                ui.label(RichText::new("Point: none selected (click one to edit its r, h and smoothness)").weak());
            });
        }
        let width = ui.available_width().max(100.0);
        let (rect, response) = ui.allocate_exact_size(egui::vec2(width, CANVAS_HEIGHT), Sense::click_and_drag());
        self.hovered = response.hovered() || response.dragged();
        let map = match &self.drag {
            Some(d) => d.map,
            None => CanvasMap::fit(&profile, rect),
        };
        self.map = Some(map);
        self.paint(ui, &map, &profile, rect);

        // Pointer input: press on a point selects it and starts a drag; double-click on a segment adds.
        let points: Vec<Pos2> = profile.points.iter().map(|p| map.to_screen(DVec2::new(p.r, p.h))).collect();
        let nearest = |pos: Pos2| {
            points
                .iter()
                .enumerate()
                .map(|(i, s)| (i, (*s - pos).length()))
                .filter(|&(_, d)| d <= GRAB)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| i)
        };
        // egui counts a click soon after two others as a triple click: add a point for that too.
        if response.double_clicked() || response.triple_clicked() {
            if let Some(pos) = response.interact_pointer_pos() {
                if let Some((k, at)) = self.segment_at(&profile, &points, &map, pos) {
                    let mut q = profile.clone();
                    q.points.insert(k + 1, ProfilePoint { r: at.x, h: at.y, smooth: profile.points[k].smooth });
                    self.selected = Some(k + 1);
                    edited = Some((q, false));
                }
            }
        } else if response.clicked() {
            self.selected = response.interact_pointer_pos().and_then(nearest);
        }
        if response.drag_started() {
            let at = ui.input(|i| i.pointer.press_origin());
            if let Some(index) = at.and_then(nearest) {
                self.selected = Some(index);
                self.drag = Some(PointDrag { index, map, profile: profile.clone(), committed: false });
                end_drag(ui, "profile point");
            }
        }
        if let Some(d) = &self.drag {
            if ui.input(|i| i.key_pressed(Key::Escape)) {
                // The drag's edits coalesced into one undo step: undoing it restores the start.
                if d.committed {
                    state.undo();
                }
                self.error = None;
                self.drag = None;
            } else if response.dragged() {
                if let Some(pos) = ui.input(|i| i.pointer.latest_pos()) {
                    let w = self.snapped(d.map.to_world(pos));
                    let mut q = d.profile.clone();
                    if let Some(p) = q.points.get_mut(d.index) {
                        (p.r, p.h) = (w.x, w.y);
                    }
                    edited = Some((q, true));
                }
            }
            if response.drag_stopped() {
                self.drag = None;
            }
        }
        if let Some((q, coalesce)) = edited {
            let key = drag_key(ui, "profile point");
            let ok = self.apply(state, &path, q, coalesce.then_some(key.as_str()));
            if let Some(d) = &mut self.drag {
                d.committed |= ok;
            }
        }
        // Always one line, so a message does not change the panel's height.
        match &self.error {
            Some(e) => ui.label(RichText::new(e).color(ui.visuals().error_fg_color)),
            None => ui.label(""),
        };
    }

    /// The segment `(k, k+1)` under `pos` and the (snapped) point on it there.
    fn segment_at(&self, profile: &Profile, pts: &[Pos2], map: &CanvasMap, pos: Pos2) -> Option<(usize, DVec2)> {
        let n = pts.len();
        let count = if profile.closed { n } else { n.saturating_sub(1) };
        let mut best: Option<(usize, f32, f32)> = None;
        for k in 0..count {
            let (a, b) = (pts[k], pts[(k + 1) % n]);
            let ab = b - a;
            if ab.length_sq() == 0.0 {
                continue;
            }
            let t = ((pos - a).dot(ab) / ab.length_sq()).clamp(0.0, 1.0);
            let d = (pos - (a + ab * t)).length();
            if d <= GRAB && best.is_none_or(|(_, bd, _)| d < bd) {
                best = Some((k, d, t));
            }
        }
        let (k, _, t) = best?;
        let (a, b) = (pts[k], pts[(k + 1) % n]);
        Some((k, self.snapped(map.to_world(a + (b - a) * t))))
    }

    fn paint(&self, ui: &egui::Ui, map: &CanvasMap, profile: &Profile, rect: Rect) {
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 2.0, Color32::from_gray(28));
        // Grid lines (when they are not too dense to see).
        let step = self.grid * map.scale;
        if step >= 6.0 {
            let lo = map.to_world(rect.left_bottom());
            let hi = map.to_world(rect.right_top());
            let line = Stroke::new(1.0, Color32::from_gray(if self.snap { 55 } else { 40 }));
            let mut r = (lo.x / self.grid).floor() * self.grid;
            while r <= hi.x {
                let x = map.to_screen(DVec2::new(r, 0.0)).x;
                painter.line_segment([Pos2::new(x, rect.top()), Pos2::new(x, rect.bottom())], line);
                r += self.grid;
            }
            let mut h = (lo.y / self.grid).floor() * self.grid;
            while h <= hi.y {
                let y = map.to_screen(DVec2::new(0.0, h)).y;
                painter.line_segment([Pos2::new(rect.left(), y), Pos2::new(rect.right(), y)], line);
                h += self.grid;
            }
        }
        // The axis r = 0, and the forbidden half-plane r < 0 shaded.
        let x0 = map.to_screen(DVec2::ZERO).x;
        if x0 > rect.left() {
            painter.rect_filled(
                Rect::from_min_max(rect.left_top(), Pos2::new(x0.min(rect.right()), rect.bottom())),
                0.0,
                Color32::from_rgba_unmultiplied(120, 30, 30, 24),
            );
        }
        painter.line_segment(
            [Pos2::new(x0, rect.top()), Pos2::new(x0, rect.bottom())],
            Stroke::new(1.5, Color32::from_rgb(90, 160, 255)),
        );
        painter.text(
            Pos2::new(x0 + 4.0, rect.top() + 4.0),
            egui::Align2::LEFT_TOP,
            "axis (r = 0)",
            egui::FontId::proportional(11.0),
            Color32::from_rgb(90, 160, 255),
        );
        // The sampled curve as revolve sees it, then the control polygon and points.
        if let Ok(poly) = profile.polyline(profile.default_tolerance()) {
            let pts: Vec<Pos2> = poly.points.iter().map(|p| map.to_screen(p.position)).collect();
            painter.add(egui::Shape::line(pts, Stroke::new(2.0, Color32::from_rgb(230, 200, 120))));
        }
        let ctrl: Vec<Pos2> = profile.points.iter().map(|p| map.to_screen(DVec2::new(p.r, p.h))).collect();
        let polygon = if profile.closed {
            egui::Shape::closed_line(ctrl.clone(), Stroke::new(1.0, Color32::from_gray(120)))
        } else {
            egui::Shape::line(ctrl.clone(), Stroke::new(1.0, Color32::from_gray(120)))
        };
        painter.add(polygon);
        for (i, (s, p)) in ctrl.iter().zip(&profile.points).enumerate() {
            let fill = if self.selected == Some(i) { Color32::YELLOW } else { Color32::WHITE };
            if p.smooth {
                painter.circle_filled(*s, 4.5, fill);
            } else {
                painter.rect_filled(Rect::from_center_size(*s, egui::vec2(8.0, 8.0)), 0.0, fill);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canvas_map_round_trips_and_fits_the_points() {
        let profile = Profile::open(vec![
            ProfilePoint::sharp(0.0, 0.0),
            ProfilePoint::sharp(2.0, 1.0),
            ProfilePoint::sharp(0.0, 4.0),
        ]);
        let rect = Rect::from_min_size(Pos2::new(10.0, 20.0), egui::vec2(300.0, 200.0));
        let map = CanvasMap::fit(&profile, rect);
        for p in &profile.points {
            let s = map.to_screen(DVec2::new(p.r, p.h));
            assert!(rect.shrink(MARGIN - 0.01).contains(s), "{s:?}");
            assert!((map.to_world(s) - DVec2::new(p.r, p.h)).length() < 1e-9);
        }
        // Up on screen is up in h.
        assert!(map.to_screen(DVec2::new(0.0, 4.0)).y < map.to_screen(DVec2::ZERO).y);
    }
}
