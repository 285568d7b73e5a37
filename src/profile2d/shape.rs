//! The 2D shapes of a profile composition and their JSON form.

use serde::{Deserialize, Serialize};

use crate::profile::Profile;

/// A strictly positive, finite number (a size, a radius). Deserializing anything else is an error
/// that names the value, so a scene file pointing at it gets its path and line.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct Positive(f64);

impl Positive {
    /// `value` if it is finite and > 0.
    pub fn new(value: f64) -> Option<Positive> {
        (value.is_finite() && value > 0.0).then_some(Positive(value))
    }

    /// The number.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl TryFrom<f64> for Positive {
    type Error = String;
    fn try_from(value: f64) -> Result<Self, Self::Error> {
        Positive::new(value).ok_or_else(|| format!("{value} is not a positive size; sizes must be > 0"))
    }
}

impl From<Positive> for f64 {
    fn from(p: Positive) -> f64 {
        p.0
    }
}

/// Sides of the polygon inscribed in a circle or ellipse: at least 3 (default 32).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "u32", into = "u32")]
pub struct CircleSegments(u32);

impl CircleSegments {
    /// `n` if it is at least 3.
    pub fn new(n: u32) -> Option<CircleSegments> {
        (n >= 3).then_some(CircleSegments(n))
    }

    /// The count.
    pub fn get(self) -> u32 {
        self.0
    }
}

impl Default for CircleSegments {
    fn default() -> Self {
        CircleSegments(32)
    }
}

impl TryFrom<u32> for CircleSegments {
    type Error = String;
    fn try_from(n: u32) -> Result<Self, Self::Error> {
        CircleSegments::new(n).ok_or_else(|| format!("{n} segments is too few; use at least 3"))
    }
}

impl From<CircleSegments> for u32 {
    fn from(s: CircleSegments) -> u32 {
        s.0
    }
}

/// A region of the (r, h) half-plane. Points are `[r, h]`. In JSON each shape is an object with
/// one key naming its kind: `{"rect": {"corner": [0, 0], "size": [1, 2]}}`,
/// `{"difference": [a, b, c]}` (a minus b minus c).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape2d {
    /// An axis-aligned rectangle from `corner` (smallest r and h) spanning `size` = [width, height].
    Rect {
        /// Corner with the smallest r and h.
        corner: [f64; 2],
        /// Width (along r) and height (along h).
        size: [Positive; 2],
    },
    /// A circle, as an inscribed regular polygon (one vertex at angle 0, on +r).
    Circle {
        /// Centre `[r, h]`.
        center: [f64; 2],
        /// Radius.
        radius: Positive,
        /// Polygon sides.
        #[serde(default)]
        segments: CircleSegments,
    },
    /// An axis-aligned ellipse, as an inscribed polygon.
    Ellipse {
        /// Centre `[r, h]`.
        center: [f64; 2],
        /// Semi-axes along r and along h.
        radii: [Positive; 2],
        /// Polygon sides.
        #[serde(default)]
        segments: CircleSegments,
    },
    /// A simple or self-intersecting polygon (non-zero winding), either orientation.
    Polygon {
        /// The vertices, at least 3; the last connects back to the first.
        points: Vec<[f64; 2]>,
    },
    /// The region a profile encloses with its caps and the axis (smooth points are sampled).
    Profile(Profile),
    /// The union of all operands.
    Union(Vec<Shape2d>),
    /// The intersection of all operands.
    Intersection(Vec<Shape2d>),
    /// The first operand minus all the others.
    Difference(Vec<Shape2d>),
}

impl Shape2d {
    /// A rectangle spanning `r0..r1` × `h0..h1` (`None` unless r1 > r0 and h1 > h0).
    pub fn rect(r0: f64, h0: f64, r1: f64, h1: f64) -> Option<Shape2d> {
        Some(Shape2d::Rect { corner: [r0, h0], size: [Positive::new(r1 - r0)?, Positive::new(h1 - h0)?] })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_json_uses_one_key_per_kind() {
        let text = r#"{"difference": [
            {"rect": {"corner": [0, 0], "size": [2, 3]}},
            {"circle": {"center": [0, 1.5], "radius": 0.5, "segments": 16}}
        ]}"#;
        let shape: Shape2d = serde_json::from_str(text).unwrap();
        let Shape2d::Difference(ops) = &shape else { panic!("not a difference: {shape:?}") };
        assert_eq!(ops.len(), 2);
        let back: Shape2d = serde_json::from_str(&serde_json::to_string(&shape).unwrap()).unwrap();
        assert_eq!(back, shape);
    }

    #[test]
    fn shape_rejects_negative_size_and_few_segments() {
        let e = serde_json::from_str::<Shape2d>(r#"{"rect": {"corner": [0, 0], "size": [-2, 3]}}"#).unwrap_err();
        assert!(e.to_string().contains("not a positive size"), "{e}");
        let e = serde_json::from_str::<Shape2d>(r#"{"circle": {"center": [0, 0], "radius": 1, "segments": 2}}"#)
            .unwrap_err();
        assert!(e.to_string().contains("at least 3"), "{e}");
        let e = serde_json::from_str::<Shape2d>(r#"{"rect": {"corner": [0, 0], "size": [1, 1], "x": 1}}"#).unwrap_err();
        assert!(e.to_string().contains("unknown field"), "{e}");
    }
}
