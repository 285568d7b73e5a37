//! The properties form: a selected node's editable values as text, and their checked application.
//! Only fields whose text the user changed are written back, so an untouched quaternion rotation or
//! an unset preset width stays exactly as it was.

use egui::{DragValue, RichText};
use glam::EulerRot;
use lathe::profile2d::Positive;
use lathe::scene::{BodySource, ClipPlane, Color, Keep, Node, NodeKind, Rotation, Scale, Segments, Sweep};

use crate::state::EditorState;
use crate::undo_keys::{drag_key, end_drag};

/// Text of every editable field of one node.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fields {
    /// Preset diameter (empty when the body is not a preset).
    pub width: String,
    /// Preset height.
    pub height: String,
    /// Segments around the axis (empty for imports and composites).
    pub segments: String,
    /// Translation x, y, z.
    pub translate: [String; 3],
    /// Euler degrees about X, Y, Z.
    pub rotate: [String; 3],
    /// Scale x, y, z.
    pub scale: [String; 3],
}

/// The form shown in the properties panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PropsForm {
    /// What the user is editing.
    pub fields: Fields,
    /// The fields as loaded from the node, to tell which ones changed.
    loaded: Fields,
    /// Whether the node is a preset body (width and height apply).
    pub has_preset: bool,
    /// Whether the node is a body (segments apply).
    pub has_segments: bool,
    /// Why the last apply was refused, one line per bad field.
    pub errors: Vec<String>,
}

fn num(v: f64) -> String {
    format!("{v}")
}

impl PropsForm {
    /// The form for `node`.
    pub fn from_node(node: &Node) -> PropsForm {
        let mut f = Fields::default();
        let (mut has_preset, mut has_segments) = (false, false);
        if let NodeKind::Body(body) = &node.kind {
            has_segments = true;
            f.segments = body.segments.get().to_string();
            if let BodySource::Preset(spec) = &body.source {
                has_preset = true;
                let info = lathe::profile::presets().iter().find(|p| p.name == spec.name);
                let w = spec.width.map(Positive::get).or(info.map(|i| i.default_width));
                let h = spec.height.map(Positive::get).or(info.map(|i| i.default_height));
                f.width = w.map(num).unwrap_or_default();
                f.height = h.map(num).unwrap_or_default();
            }
        }
        let t = &node.transform;
        f.translate = t.translate.map(num);
        let [x, y, z] = match t.rotate {
            Rotation::Euler(e) => e,
            Rotation::Quaternion(q) => {
                let (z, y, x) = q.quat().to_euler(EulerRot::ZYX);
                [x.to_degrees(), y.to_degrees(), z.to_degrees()]
            }
        };
        f.rotate = [num(x), num(y), num(z)];
        f.scale = t.scale.vec().to_array().map(num);
        PropsForm { loaded: f.clone(), fields: f, has_preset, has_segments, errors: Vec::new() }
    }

    /// `node` with the changed fields applied, or every reason the values are refused.
    pub fn apply(&self, node: &Node) -> Result<Node, Vec<String>> {
        let mut out = node.clone();
        let mut errors = Vec::new();
        let (f, l) = (&self.fields, &self.loaded);
        if let NodeKind::Body(body) = &mut out.kind {
            if f.segments != l.segments {
                match f.segments.trim().parse::<u32>() {
                    Ok(n) => match Segments::try_from(n) {
                        Ok(s) => body.segments = s,
                        Err(e) => errors.push(format!("segments: {e}")),
                    },
                    Err(_) => errors.push(format!("segments: {:?} is not a whole number", f.segments)),
                }
            }
            if let BodySource::Preset(spec) = &mut body.source {
                for (label, text, old, slot) in
                    [("width", &f.width, &l.width, &mut spec.width), ("height", &f.height, &l.height, &mut spec.height)]
                {
                    if text != old {
                        match positive(text) {
                            Ok(v) => *slot = Some(v),
                            Err(e) => errors.push(format!("{label}: {e}")),
                        }
                    }
                }
            }
        }
        let axes = ["x", "y", "z"];
        if f.translate != l.translate {
            match triple(&f.translate) {
                Ok(t) => out.transform.translate = t,
                Err((i, e)) => errors.push(format!("translate {}: {e}", axes[i])),
            }
        }
        if f.rotate != l.rotate {
            match triple(&f.rotate) {
                Ok(r) => out.transform.rotate = Rotation::Euler(r),
                Err((i, e)) => errors.push(format!("rotate {}: {e}", axes[i])),
            }
        }
        if f.scale != l.scale {
            match triple(&f.scale).map_err(|(i, e)| format!("scale {}: {e}", axes[i])) {
                Ok(s) => match Scale::try_from(s) {
                    Ok(s) => out.transform.scale = s,
                    Err(e) => errors.push(e),
                },
                Err(e) => errors.push(e),
            }
        }
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(errors)
        }
    }
}

/// The selected node's values, one widget each (drag it, or click and type): size, segments,
/// translation, rotation, scale, a preset's documented parameters, the sweep and the clip plane.
/// Each change is committed at once (one drag or one typed value is one undo step); a value or a
/// combination the scene cannot hold (a non-positive size, an empty sweep, a zero clip normal) is
/// not committed and the reason is shown until the next accepted change.
pub fn extra_properties(ui: &mut egui::Ui, state: &mut EditorState) {
    let Some(path) = state.selection.first().cloned() else { return };
    let Some(node) = state.scene.node(&path).cloned() else { return };
    let mut n = node.clone();
    let mut released = false;
    let mut refused: Vec<String> = Vec::new();
    value_rows(ui, &mut n, &mut released, &mut refused);
    if let NodeKind::Body(body) = &mut n.kind {
        if let BodySource::Preset(spec) = &mut body.source {
            let info = lathe::profile::presets().iter().find(|p| p.name == spec.name);
            if let Some(info) = info.filter(|i| !i.params.is_empty()) {
                ui.label(RichText::new(format!("{} parameters", info.name)).strong());
                egui::Grid::new("preset params").num_columns(2).show(ui, |ui| {
                    for p in info.params {
                        let l = ui.label(p.name).on_hover_text(p.doc);
                        let mut v = spec.params.get(p.name).copied().unwrap_or(p.default);
                        let speed = ((p.max - p.min) / 200.0).max(1e-4);
                        let r = ui
                            .add(DragValue::new(&mut v).range(p.min..=p.max).speed(speed).max_decimals(4))
                            .labelled_by(l.id)
                            .on_hover_text(format!("{} ({} to {}, default {})", p.doc, p.min, p.max, p.default));
                        released |= r.drag_stopped() || r.lost_focus();
                        if r.changed() {
                            spec.params.insert(p.name.to_string(), v);
                        }
                        ui.end_row();
                    }
                });
            }
        }
        ui.horizontal(|ui| {
            let mut on = body.sweep.is_some();
            if ui.checkbox(&mut on, "Partial sweep").changed() {
                body.sweep = if on { Sweep::new(0.0, 270.0) } else { None };
            }
            if let Some(sw) = body.sweep {
                let (mut a, mut b) = sw.degrees();
                let r1 = ui.add(DragValue::new(&mut a).range(-720.0..=720.0).speed(1.0).prefix("from ").suffix("°"));
                let r2 = ui.add(DragValue::new(&mut b).range(-720.0..=720.0).speed(1.0).prefix("to ").suffix("°"));
                released |= r1.drag_stopped() || r1.lost_focus() || r2.drag_stopped() || r2.lost_focus();
                match Sweep::new(a, b) {
                    Some(s) => body.sweep = Some(s),
                    None if (a, b) != sw.degrees() => {
                        refused.push(format!("sweep {a}° to {b}°: need 0 < end − start ≤ 360°"));
                    }
                    None => {}
                }
            }
        });
    }
    ui.horizontal(|ui| {
        let mut on = n.clip.is_some();
        if ui.checkbox(&mut on, "Clip plane").changed() {
            n.clip = if on { ClipPlane::new(glam::DVec3::Y, 0.0, Keep::Below) } else { None };
        }
    });
    if let Some(clip) = n.clip {
        let mut v = clip.normal.vec().to_array();
        let (mut offset, mut keep) = (clip.offset, clip.keep);
        ui.horizontal(|ui| {
            ui.label("normal");
            for (axis, c) in ["x", "y", "z"].into_iter().zip(v.iter_mut()) {
                let r =
                    ui.add(DragValue::new(c).range(-1.0..=1.0).speed(0.01).prefix(format!("{axis} ")).max_decimals(3));
                released |= r.drag_stopped() || r.lost_focus();
            }
        });
        ui.horizontal(|ui| {
            let r = ui.add(DragValue::new(&mut offset).speed(0.02).prefix("offset ").suffix(" u"));
            released |= r.drag_stopped() || r.lost_focus();
            ui.selectable_value(&mut keep, Keep::Below, "keep below");
            ui.selectable_value(&mut keep, Keep::Above, "keep above");
        });
        match ClipPlane::new(glam::DVec3::from_array(v), offset, keep) {
            Some(c) => n.clip = Some(c),
            None => refused.push("clip normal: the normal is zero; give the direction the plane faces".into()),
        }
    }
    if refused.is_empty() && n != node {
        state.set_node(&path, n, Some(&drag_key(ui, "node values")));
        state.reload_props();
    } else if !refused.is_empty() {
        // Kept until the next accepted change or another selection: a typed value is refused
        // once, when its field is left, and the reason must stay readable after that.
        state.props.errors = refused;
    }
    for e in &state.props.errors {
        ui.label(RichText::new(format!("refused: {e}")).color(ui.visuals().error_fg_color));
    }
    if released {
        end_drag(ui, "node values");
    }
}

/// A value widget's check of typed text: the value, or why it is refused.
type Check<'a> = &'a dyn Fn(f64) -> Result<f64, String>;

/// One widget per value: a [`DragValue`] that is dragged, or clicked and typed into. Typed text
/// is parsed and checked with `check` when the field is left (Enter or focus loss) — not clamped
/// to the range as a plain drag value does, but refused, and the reason `what: …` joins
/// `refused`. Dragging stays inside `range`; the value shows at most `max_decimals` decimals (0 for
/// a count, which would otherwise read "48.0").
#[allow(clippy::too_many_arguments)]
fn value(
    ui: &mut egui::Ui,
    v: &mut f64,
    what: &str,
    prefix: &str,
    suffix: &str,
    range: std::ops::RangeInclusive<f64>,
    speed: f64,
    max_decimals: usize,
    check: Check<'_>,
    refused: &std::cell::RefCell<Vec<String>>,
) -> egui::Response {
    let parse = |text: &str| {
        let text = text.trim().trim_end_matches(suffix.trim()).trim();
        let text = text.strip_prefix(prefix.trim()).unwrap_or(text).trim();
        let checked = finite(text).and_then(check);
        match checked {
            Ok(x) => Some(x),
            Err(e) => {
                refused.borrow_mut().push(format!("{what}: {e}"));
                None
            }
        }
    };
    ui.add(
        DragValue::new(v)
            .range(range)
            .clamp_existing_to_range(false)
            .speed(speed)
            .max_decimals(max_decimals)
            .prefix(prefix)
            .suffix(suffix)
            .update_while_editing(false)
            .custom_parser(parse),
    )
}

/// Any finite value.
fn any(v: f64) -> Result<f64, String> {
    Ok(v)
}

/// A size: positive.
fn size(v: f64) -> Result<f64, String> {
    Positive::new(v).map(Positive::get).ok_or_else(|| format!("{v} is not positive; sizes must be > 0"))
}

/// A segment count: a whole number the scene accepts.
fn segment_count(v: f64) -> Result<f64, String> {
    if v.fract() != 0.0 || v < 0.0 || v > u32::MAX as f64 {
        return Err(format!("{v} is not a whole number"));
    }
    Segments::try_from(v as u32).map(|s| s.get() as f64).map_err(|e| e.to_string())
}

/// A scale factor: not zero (a negative one mirrors).
fn factor(v: f64) -> Result<f64, String> {
    if v == 0.0 {
        Err("0 is a zero factor: it would flatten the body".into())
    } else {
        Ok(v)
    }
}

/// The node's size, segments, translation, rotation and scale, one widget per value.
fn value_rows(ui: &mut egui::Ui, n: &mut Node, released: &mut bool, refused: &mut Vec<String>) {
    let typed = std::cell::RefCell::new(Vec::new());
    let mut done = |r: &egui::Response| *released |= r.drag_stopped() || r.lost_focus();
    // Rows wrap rather than widen the side panel (a wider panel would move the view under the
    // pointer while the user works in it).
    {
        if let NodeKind::Body(body) = &mut n.kind {
            if let BodySource::Preset(spec) = &mut body.source {
                let info = lathe::profile::presets().iter().find(|p| p.name == spec.name);
                for (label, slot, default) in [
                    ("Width", &mut spec.width, info.map(|i| i.default_width)),
                    ("Height", &mut spec.height, info.map(|i| i.default_height)),
                ] {
                    let old = slot.map(Positive::get).or(default).unwrap_or(1.0);
                    let mut v = old;
                    let what = label.to_lowercase();
                    ui.horizontal(|ui| {
                        let l = ui.label(label);
                        let r =
                            value(ui, &mut v, &what, "", " u", 1e-3..=1e6, 0.01, 4, &size, &typed).labelled_by(l.id);
                        done(&r);
                    });
                    if v != old {
                        match Positive::new(v) {
                            Some(p) => *slot = Some(p),
                            None => refused.push(format!("{what}: {v} is not positive")),
                        }
                    }
                }
            }
            let old = body.segments.get() as f64;
            let mut v = old;
            ui.horizontal(|ui| {
                let l = ui.label("Segments");
                let r = value(ui, &mut v, "segments", "", "", 3.0..=4096.0, 0.2, 0, &segment_count, &typed)
                    .labelled_by(l.id);
                done(&r);
            });
            if v != old {
                match Segments::try_from(v.round() as u32) {
                    Ok(sg) => body.segments = sg,
                    Err(e) => refused.push(format!("segments: {e}")),
                }
            }
        }
        let t = &mut n.transform;
        ui.horizontal_wrapped(|ui| {
            for (axis, v) in ["x", "y", "z"].into_iter().zip(t.translate.iter_mut()) {
                let what = format!("translate {axis}");
                done(&value(ui, v, &what, &format!("move {axis} "), " u", -1e6..=1e6, 0.02, 4, &any, &typed));
            }
        });
        let euler = match t.rotate {
            Rotation::Euler(e) => e,
            Rotation::Quaternion(q) => {
                let (z, y, x) = q.quat().to_euler(EulerRot::ZYX);
                [x.to_degrees(), y.to_degrees(), z.to_degrees()]
            }
        };
        let mut e = euler;
        ui.horizontal_wrapped(|ui| {
            for (axis, v) in ["x", "y", "z"].into_iter().zip(e.iter_mut()) {
                let what = format!("rotate {axis}");
                done(&value(ui, v, &what, &format!("turn {axis} "), "°", -3600.0..=3600.0, 0.5, 4, &any, &typed));
            }
        });
        if e != euler {
            t.rotate = Rotation::Euler(e);
        }
        let old = t.scale.vec().to_array();
        let mut sc = old;
        ui.horizontal_wrapped(|ui| {
            for (axis, v) in ["x", "y", "z"].into_iter().zip(sc.iter_mut()) {
                let what = format!("scale {axis}");
                done(&value(ui, v, &what, &format!("scale {axis} "), "", -1e3..=1e3, 0.01, 4, &factor, &typed));
            }
        });
        if sc != old {
            match Scale::try_from(sc) {
                Ok(s) => t.scale = s,
                Err(e) => refused.push(e),
            }
        }
    }
    refused.extend(typed.into_inner());
}

/// The colour shown for `node` (its own, else the default grey).
pub fn node_color(node: &Node) -> [f32; 4] {
    node.color.unwrap_or(Color::DEFAULT).rgba()
}

fn finite(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{text:?} is not a finite number")),
    }
}

fn positive(text: &str) -> Result<Positive, String> {
    let v = finite(text)?;
    Positive::new(v).ok_or_else(|| format!("{v} is not positive; sizes must be > 0"))
}

fn triple(texts: &[String; 3]) -> Result<[f64; 3], (usize, String)> {
    let mut out = [0.0; 3];
    for (i, t) in texts.iter().enumerate() {
        out[i] = finite(t).map_err(|e| (i, e))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lathe::scene::{Body, Quaternion};

    fn cylinder() -> Node {
        Node::new("c", NodeKind::Body(Body::preset("cylinder", Segments::default())))
    }

    #[test]
    fn untouched_form_applies_to_the_same_node() {
        let mut n = cylinder();
        n.transform.rotate = Rotation::Quaternion(Quaternion::new([0.1, 0.2, 0.3, 0.9]).unwrap());
        let form = PropsForm::from_node(&n);
        assert_eq!(form.apply(&n).unwrap(), n);
    }

    #[test]
    fn too_few_segments_and_bad_sizes_are_refused_with_reasons() {
        let n = cylinder();
        let mut form = PropsForm::from_node(&n);
        form.fields.segments = "2".into();
        form.fields.width = "-1".into();
        form.fields.scale[1] = "0".into();
        let errors = form.apply(&n).unwrap_err();
        assert_eq!(errors.len(), 3, "{errors:?}");
        assert!(errors[0].starts_with("segments:") && errors[0].contains("at least 3"));
        assert!(errors[1].starts_with("width:"));
        assert!(errors[2].contains("zero factor"));
    }

    #[test]
    fn changed_fields_are_written() {
        let n = cylinder();
        let mut form = PropsForm::from_node(&n);
        form.fields.width = "2.5".into();
        form.fields.translate[0] = "1".into();
        form.fields.rotate[2] = "90".into();
        let m = form.apply(&n).unwrap();
        let NodeKind::Body(b) = &m.kind else { panic!("not a body") };
        let BodySource::Preset(p) = &b.source else { panic!("not a preset") };
        assert_eq!(p.width.map(Positive::get), Some(2.5));
        assert_eq!(p.height, None);
        assert_eq!(m.transform.translate, [1.0, 0.0, 0.0]);
        assert_eq!(m.transform.rotate, Rotation::Euler([0.0, 0.0, 90.0]));
    }
}
