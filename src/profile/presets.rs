//! Named presets: profiles defined by a width (diameter), a height and a few documented parameters.
//!
//! Every preset stands on h = 0 and reaches h = height; its widest point is at r = width / 2. Curved
//! parts are smooth points on the exact curve (ellipse arcs), so the spline follows them closely and
//! the normals are smooth.

use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, TAU};

use super::{Profile, ProfileError, ProfilePoint};

/// One documented parameter of a preset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamInfo {
    /// Name used in `--param name=value`.
    pub name: &'static str,
    /// What it does.
    pub doc: &'static str,
    /// Value when not given.
    pub default: f64,
    /// Smallest allowed value (inclusive).
    pub min: f64,
    /// Largest allowed value (inclusive).
    pub max: f64,
}

/// One preset: its name, what it makes, its default size and its parameters.
#[derive(Clone, Copy, Debug)]
pub struct PresetInfo {
    /// Name used by `preset()` and the CLI.
    pub name: &'static str,
    /// What the preset makes and how width and height are read.
    pub doc: &'static str,
    /// Width (diameter) when not given.
    pub default_width: f64,
    /// Height when not given, for the default width (sphere and torus derive it from the width).
    pub default_height: f64,
    /// Extra parameters.
    pub params: &'static [ParamInfo],
    build: fn(&Dims) -> Result<Profile, ProfileError>,
}

/// The size and named parameters for [`preset`]. Unset width and height take the preset's defaults.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PresetParams {
    /// Overall width (diameter); `None` for the preset default.
    pub width: Option<f64>,
    /// Overall height; `None` for the preset default.
    pub height: Option<f64>,
    /// Extra parameters by name.
    pub params: BTreeMap<String, f64>,
}

impl PresetParams {
    /// No size and no parameters: all defaults.
    pub fn new() -> PresetParams {
        PresetParams::default()
    }

    /// With this width.
    pub fn width(mut self, width: f64) -> PresetParams {
        self.width = Some(width);
        self
    }

    /// With this height.
    pub fn height(mut self, height: f64) -> PresetParams {
        self.height = Some(height);
        self
    }

    /// With parameter `name` set to `value`.
    pub fn param(mut self, name: &str, value: f64) -> PresetParams {
        self.params.insert(name.to_string(), value);
        self
    }

    /// Reads one `name=value` assignment (as from `--param`); `width` and `height` set the size.
    pub fn assign(&mut self, text: &str) -> Result<(), ProfileError> {
        let bad = || ProfileError::BadAssignment { text: text.to_string() };
        let (name, value) = text.split_once('=').ok_or_else(bad)?;
        let (name, value) = (name.trim(), value.trim().parse::<f64>().map_err(|_| bad())?);
        match name {
            "" => return Err(bad()),
            "width" => self.width = Some(value),
            "height" => self.height = Some(value),
            _ => {
                self.params.insert(name.to_string(), value);
            }
        }
        Ok(())
    }
}

/// Every preset, in a stable order.
pub fn presets() -> &'static [PresetInfo] {
    PRESETS
}

/// The profile of preset `name` with `params`; unknown names, unknown parameters and values out of
/// range are errors that list what is valid.
pub fn preset(name: &str, params: &PresetParams) -> Result<Profile, ProfileError> {
    let info = PRESETS.iter().find(|p| p.name == name).ok_or_else(|| ProfileError::UnknownPreset {
        name: name.to_string(),
        valid: PRESETS.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
    })?;
    let dims = Dims::resolve(info, params)?;
    (info.build)(&dims)
}

/// Width, height and parameters after defaults and range checks.
struct Dims {
    preset: &'static str,
    w: f64,
    h: f64,
    values: BTreeMap<&'static str, f64>,
}

/// Sizes are checked against this range: positive and small enough to square without overflow.
const SIZE_RANGE: (f64, f64) = (1e-100, 1e100);

impl Dims {
    fn resolve(info: &PresetInfo, given: &PresetParams) -> Result<Dims, ProfileError> {
        let mut values = BTreeMap::new();
        for (name, &value) in &given.params {
            let Some(p) = info.params.iter().find(|p| p.name == name) else {
                let mut valid: Vec<&str> = info.params.iter().map(|p| p.name).collect();
                valid.extend(["width", "height"]);
                return Err(ProfileError::UnknownParam {
                    preset: info.name,
                    name: name.clone(),
                    valid: valid.join(", "),
                });
            };
            check(info.name, p.name, value, p.min, p.max)?;
            values.insert(p.name, value);
        }
        for p in info.params {
            values.entry(p.name).or_insert(p.default);
        }
        let w = given.width.unwrap_or(info.default_width);
        check(info.name, "width", w, SIZE_RANGE.0, SIZE_RANGE.1)?;
        let mut dims = Dims { preset: info.name, w, h: 0.0, values };
        let h = match given.height {
            Some(h) => h,
            None => dims.derived_height(info),
        };
        check(info.name, "height", h, SIZE_RANGE.0, SIZE_RANGE.1)?;
        dims.h = h;
        Ok(dims)
    }

    /// Presets whose natural height follows the width; the rest scale their default with it.
    fn derived_height(&self, info: &PresetInfo) -> f64 {
        match info.name {
            "sphere" => self.w,
            "torus" => self.get("tube") * self.w,
            _ => info.default_height * self.w / info.default_width,
        }
    }

    fn get(&self, name: &str) -> f64 {
        self.values.get(name).copied().unwrap_or(0.0)
    }

    fn radius(&self) -> f64 {
        self.w * 0.5
    }
}

fn check(preset: &'static str, name: &str, value: f64, min: f64, max: f64) -> Result<(), ProfileError> {
    if value.is_finite() && value >= min && value <= max {
        Ok(())
    } else {
        Err(ProfileError::ParamOutOfRange { preset, name: name.to_string(), value, min, max })
    }
}

const PRESETS: &[PresetInfo] = &[
    PresetInfo {
        name: "cylinder",
        doc: "Solid cylinder of diameter `width` and height `height`.",
        default_width: 1.0,
        default_height: 1.0,
        params: &[],
        build: cylinder,
    },
    PresetInfo {
        name: "cone",
        doc: "Solid cone: base of diameter `width` at h = 0, apex at h = `height`.",
        default_width: 1.0,
        default_height: 1.0,
        params: &[],
        build: cone,
    },
    PresetInfo {
        name: "frustum",
        doc: "Truncated cone: base diameter `width`, top diameter `top_ratio` × width.",
        default_width: 1.0,
        default_height: 1.0,
        params: &[ParamInfo {
            name: "top_ratio",
            doc: "Top diameter as a fraction of the base diameter (0 gives a cone, above 1 widens upward).",
            default: 0.5,
            min: 0.0,
            max: 10.0,
        }],
        build: frustum,
    },
    PresetInfo {
        name: "sphere",
        doc: "Sphere of diameter `width`; a different `height` makes a spheroid (height defaults to width).",
        default_width: 1.0,
        default_height: 1.0,
        params: &[],
        build: sphere,
    },
    PresetInfo {
        name: "torus",
        doc: "Torus of outer diameter `width`; the tube is `tube` × width wide and `height` tall (height \
              defaults to the tube width: a circular tube).",
        default_width: 1.0,
        default_height: 0.25,
        params: &[ParamInfo {
            name: "tube",
            doc: "Tube width (minor diameter) as a fraction of the outer diameter; below 0.5 so a hole remains.",
            default: 0.25,
            min: 0.001,
            max: 0.499,
        }],
        build: torus,
    },
    PresetInfo {
        name: "capsule",
        doc: "Cylinder of diameter `width` with hemispherical ends, `height` overall (height >= width).",
        default_width: 1.0,
        default_height: 2.0,
        params: &[],
        build: capsule,
    },
    PresetInfo {
        name: "tube",
        doc: "Hollow cylinder (pipe) of outer diameter `width` and height `height`.",
        default_width: 1.0,
        default_height: 1.0,
        params: &[ParamInfo {
            name: "wall",
            doc: "Wall thickness as a fraction of the outer radius.",
            default: 0.2,
            min: 0.001,
            max: 0.999,
        }],
        build: tube,
    },
    PresetInfo {
        name: "bowl",
        doc: "Round bowl (a half-ellipsoid shell) of rim diameter `width` and depth `height`.",
        default_width: 1.0,
        default_height: 0.5,
        params: &[ParamInfo {
            name: "wall",
            doc: "Wall thickness as a fraction of the smaller of rim radius and height.",
            default: 0.1,
            min: 0.001,
            max: 0.9,
        }],
        build: bowl,
    },
    PresetInfo {
        name: "vase",
        doc: "Solid vase: flat foot, round belly of diameter `width`, narrow neck, flared lip, `height` tall.",
        default_width: 1.0,
        default_height: 1.5,
        params: &[
            ParamInfo {
                name: "neck",
                doc: "Neck diameter as a fraction of the width.",
                default: 0.4,
                min: 0.05,
                max: 1.0,
            },
            ParamInfo {
                name: "foot",
                doc: "Foot (and lip) diameter as a fraction of the width.",
                default: 0.6,
                min: 0.05,
                max: 1.0,
            },
        ],
        build: vase,
    },
    PresetInfo {
        name: "pawn",
        doc: "Chess pawn: base of diameter `width`, tapered body, collar and a round head, `height` tall.",
        default_width: 1.0,
        default_height: 1.6,
        params: &[ParamInfo {
            name: "head",
            doc: "Head diameter as a fraction of the width.",
            default: 0.45,
            min: 0.2,
            max: 1.0,
        }],
        build: pawn,
    },
];

fn sharp(r: f64, h: f64) -> ProfilePoint {
    ProfilePoint::sharp(r, h)
}

fn smooth(r: f64, h: f64) -> ProfilePoint {
    ProfilePoint::smooth(r, h)
}

/// Smooth points on the ellipse arc centred at (cr, ch) with semi-axes (a, b), angles `from` to `to`
/// (radians, from the +r direction), `steps` pieces, end points included. Ends on the axis are snapped
/// to r = 0 exactly.
fn arc(cr: f64, ch: f64, a: f64, b: f64, from: f64, to: f64, steps: usize) -> Vec<ProfilePoint> {
    (0..=steps)
        .map(|k| {
            let t = from + (to - from) * k as f64 / steps as f64;
            let r = if cr == 0.0 && (t.abs() - FRAC_PI_2).abs() < 1e-9 { 0.0 } else { cr + a * t.cos() };
            smooth(r.max(0.0), ch + b * t.sin())
        })
        .collect()
}

fn cylinder(d: &Dims) -> Result<Profile, ProfileError> {
    let r = d.radius();
    Ok(Profile::open(vec![sharp(0.0, 0.0), sharp(r, 0.0), sharp(r, d.h), sharp(0.0, d.h)]))
}

fn cone(d: &Dims) -> Result<Profile, ProfileError> {
    Ok(Profile::open(vec![sharp(0.0, 0.0), sharp(d.radius(), 0.0), sharp(0.0, d.h)]))
}

fn frustum(d: &Dims) -> Result<Profile, ProfileError> {
    let (r, top) = (d.radius(), d.radius() * d.get("top_ratio"));
    let mut pts = vec![sharp(0.0, 0.0), sharp(r, 0.0)];
    if top > 0.0 {
        pts.push(sharp(top, d.h));
    }
    pts.push(sharp(0.0, d.h));
    Ok(Profile::open(pts))
}

fn sphere(d: &Dims) -> Result<Profile, ProfileError> {
    let half = d.h * 0.5;
    let points = arc(0.0, half, d.radius(), half, -FRAC_PI_2, FRAC_PI_2, 24);
    Ok(Profile::open(points))
}

fn torus(d: &Dims) -> Result<Profile, ProfileError> {
    let a = d.w * d.get("tube") * 0.5;
    let centre = d.radius() - a;
    let mut pts = arc(centre, d.h * 0.5, a, d.h * 0.5, 0.0, TAU, 32);
    pts.pop(); // The loop closes by itself.
    Ok(Profile::closed(pts))
}

fn capsule(d: &Dims) -> Result<Profile, ProfileError> {
    let r = d.radius();
    if d.h < d.w {
        return Err(ProfileError::ParamOutOfRange {
            preset: d.preset,
            name: "height".into(),
            value: d.h,
            min: d.w,
            max: SIZE_RANGE.1,
        });
    }
    let mut pts = arc(0.0, r, r, r, -FRAC_PI_2, 0.0, 12);
    let mut top = arc(0.0, d.h - r, r, r, 0.0, FRAC_PI_2, 12);
    if d.h > d.w {
        // The straight side meets the round ends at sharp points; Bessel ends keep it tangent.
        if let (Some(a), Some(b)) = (pts.last_mut(), top.first_mut()) {
            a.smooth = false;
            b.smooth = false;
        }
    } else {
        top.remove(0);
    }
    pts.extend(top);
    Ok(Profile::open(pts))
}

fn tube(d: &Dims) -> Result<Profile, ProfileError> {
    let r = d.radius();
    let inner = r * (1.0 - d.get("wall"));
    Ok(Profile::closed(vec![sharp(inner, 0.0), sharp(r, 0.0), sharp(r, d.h), sharp(inner, d.h)]))
}

fn bowl(d: &Dims) -> Result<Profile, ProfileError> {
    let r = d.radius();
    let t = d.get("wall") * r.min(d.h);
    // Outer: quarter ellipse from the bottom pole up to the rim; inner: the same, shrunk by the wall.
    let mut pts = arc(0.0, d.h, r, d.h, -FRAC_PI_2, 0.0, 12);
    let mut inner = arc(0.0, d.h, r - t, d.h - t, 0.0, -FRAC_PI_2, 12);
    if let (Some(a), Some(b)) = (pts.last_mut(), inner.first_mut()) {
        a.smooth = false;
        b.smooth = false;
    }
    pts.extend(inner);
    Ok(Profile::open(pts))
}

fn vase(d: &Dims) -> Result<Profile, ProfileError> {
    let (r, h) = (d.radius(), d.h);
    let (neck, foot) = (d.get("neck") * r, d.get("foot") * r);
    Ok(Profile::open(vec![
        sharp(0.0, 0.0),
        sharp(foot, 0.0),
        smooth(0.5 * (foot + r), 0.12 * h),
        smooth(r, 0.35 * h),
        smooth(0.5 * (r + neck), 0.6 * h),
        smooth(neck, 0.78 * h),
        smooth(0.5 * (neck + foot), 0.92 * h),
        sharp(foot, h),
        sharp(0.0, h),
    ]))
}

fn pawn(d: &Dims) -> Result<Profile, ProfileError> {
    let (r, h) = (d.radius(), d.h);
    let head_r = d.get("head") * r;
    // The head is an ellipse that is round at the default proportions (width 1, height 1.6).
    let head_b = head_r * h / (1.6 * d.w);
    let head_c = h - head_b;
    let neck = 0.3 * r;
    let mut pts = vec![
        sharp(0.0, 0.0),
        sharp(r, 0.0),
        sharp(r, 0.06 * h),
        smooth(0.85 * r, 0.11 * h),
        sharp(0.72 * r, 0.16 * h),
        smooth(0.5 * r, 0.3 * h),
        smooth(0.36 * r, 0.45 * h),
        sharp(neck, 0.56 * h),
        sharp(0.6 * r, 0.58 * h),
        sharp(0.6 * r, 0.61 * h),
        sharp(neck, 0.63 * h),
    ];
    let start = (-0.6f64).max(((0.63 * h + 0.01 * h - head_c) / head_b).clamp(-1.0, 1.0).asin());
    let mut head = arc(0.0, head_c, head_r, head_b, start, FRAC_PI_2, 10);
    if let Some(first) = head.first_mut() {
        first.smooth = false;
    }
    pts.extend(head);
    Ok(Profile::open(pts))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_builds_a_valid_profile_with_defaults() {
        for info in presets() {
            let p = preset(info.name, &PresetParams::new());
            let Ok(p) = p else { panic!("{}: {p:?}", info.name) };
            assert_eq!(p.validate(), Ok(()), "{}", info.name);
        }
    }

    #[test]
    fn preset_extent_matches_width_and_height() {
        for info in presets() {
            let p = preset(info.name, &PresetParams::new().width(3.0).height(4.0));
            let Ok(p) = p else { panic!("{}: {p:?}", info.name) };
            let rmax = p.points.iter().map(|q| q.r).fold(0.0, f64::max);
            let (hmin, hmax) = p.points.iter().fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.h), b.max(q.h)));
            assert!((rmax - 1.5).abs() < 1e-12, "{}: r max {rmax}", info.name);
            assert!(hmin.abs() < 1e-12 && (hmax - 4.0).abs() < 1e-12, "{}: h {hmin}..{hmax}", info.name);
        }
    }

    #[test]
    fn capsule_side_meets_the_round_ends_without_a_visible_kink() {
        let p = preset("capsule", &PresetParams::new());
        let Ok(p) = p else { panic!("{p:?}") };
        let line = p.polyline(1e-4);
        let Ok(line) = line else { panic!("{line:?}") };
        let junctions: Vec<_> = line.points.iter().filter(|q| q.control.is_some() && q.position.x == 0.5).collect();
        assert_eq!(junctions.len(), 2);
        for q in junctions {
            // Straight side: exactly vertical; round end: within 0.1° of it.
            assert!(q.tangent_in.dot(q.tangent_out) > (0.1f64).to_radians().cos(), "{q:?}");
        }
    }

    #[test]
    fn unknown_preset_lists_the_valid_ones() {
        let e = preset("donut", &PresetParams::new());
        let Err(e) = e else { panic!("accepted") };
        let msg = e.to_string();
        assert!(msg.contains("donut") && msg.contains("torus") && msg.contains("pawn"), "{msg}");
    }

    #[test]
    fn unknown_param_lists_the_valid_ones() {
        let e = preset("torus", &PresetParams::new().param("minor", 0.1));
        assert!(matches!(&e, Err(ProfileError::UnknownParam { name, .. }) if name == "minor"));
        let msg = e.map(|_| ()).unwrap_err().to_string();
        assert!(msg.contains("tube"), "{msg}");
    }

    #[test]
    fn out_of_range_param_is_rejected() {
        let e = preset("torus", &PresetParams::new().param("tube", 0.5));
        assert!(matches!(e, Err(ProfileError::ParamOutOfRange { .. })));
        let e = preset("cylinder", &PresetParams::new().width(-1.0));
        assert!(matches!(e, Err(ProfileError::ParamOutOfRange { .. })));
        let e = preset("capsule", &PresetParams::new().width(2.0).height(1.0));
        assert!(matches!(e, Err(ProfileError::ParamOutOfRange { .. })));
    }

    #[test]
    fn assignment_parses_name_equals_value() {
        let mut p = PresetParams::new();
        assert_eq!(p.assign("tube = 0.3"), Ok(()));
        assert_eq!(p.assign("width=2"), Ok(()));
        assert_eq!(p.params.get("tube"), Some(&0.3));
        assert_eq!(p.width, Some(2.0));
        assert!(matches!(p.assign("tube"), Err(ProfileError::BadAssignment { .. })));
        assert!(matches!(p.assign("tube=x"), Err(ProfileError::BadAssignment { .. })));
    }
}
