//! A node's placement: translate, rotate, non-uniform scale.
//!
//! The matrix is `T · R · S`: scale first (about the node's origin), then rotate, then translate.
//! Rotations are either Euler angles in degrees applied about the fixed X, then Y, then Z axes
//! (`R = Rz · Ry · Rx`, Blender's "XYZ Euler" mode), or a unit quaternion `[x, y, z, w]`
//! (normalized on load; glTF's order). As in OpenSCAD, the sines and cosines of Euler angles are exact
//! at multiples of 90°, so a quarter turn maps axes onto axes exactly ([`Rotation::matrix`]).

use glam::{DMat3, DMat4, DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::revolve::sin_cos_deg;

/// A rotation as the scene file spells it: `{"euler": [x, y, z]}`, `{"quaternion": [x, y, z, w]}`,
/// or, as OpenSCAD's `rotate([x, y, z])`, a bare `[x, y, z]` of Euler degrees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Rotation {
    /// Degrees about X, then Y, then Z (fixed axes).
    Euler([f64; 3]),
    /// A quaternion `[x, y, z, w]`, not zero; normalized when used.
    Quaternion(Quaternion),
}

/// The tagged spellings, as serde derives them (with their error messages).
#[derive(Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
enum TaggedRotation {
    Euler([f64; 3]),
    Quaternion(Quaternion),
}

impl<'de> Deserialize<'de> for Rotation {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Rotation;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(r#"Euler degrees [x, y, z], {"euler": [x, y, z]} or {"quaternion": [x, y, z, w]}"#)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Rotation, A::Error> {
                let xyz = <[f64; 3]>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))?;
                Ok(Rotation::Euler(xyz))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Rotation, A::Error> {
                Ok(match TaggedRotation::deserialize(serde::de::value::MapAccessDeserializer::new(map))? {
                    TaggedRotation::Euler(e) => Rotation::Euler(e),
                    TaggedRotation::Quaternion(q) => Rotation::Quaternion(q),
                })
            }
        }
        d.deserialize_any(V)
    }
}

impl Default for Rotation {
    fn default() -> Self {
        Rotation::Euler([0.0; 3])
    }
}

impl Rotation {
    /// The rotation matrix. Euler angles are turned into sines and cosines in degrees, exact at
    /// multiples of 90° as a revolve's angles are ([`sin_cos_deg`]), so a quarter turn maps axes onto
    /// axes exactly. Through a quaternion, cos 90° is 6·10⁻¹⁷ and a quarter turn's
    /// matrix has entries of 2·10⁻¹⁶ where 0 belongs: a body laid on its side would have its caps
    /// tilted by that much, and an exact boolean would keep what the tilt makes (slabs an ulp thick
    /// where caps were meant to be flush).
    pub fn matrix(&self) -> DMat3 {
        match *self {
            Rotation::Euler([x, y, z]) => {
                let ((sx, cx), (sy, cy), (sz, cz)) = (sin_cos_deg(x), sin_cos_deg(y), sin_cos_deg(z));
                let rx = DMat3::from_cols(DVec3::X, DVec3::new(0.0, cx, sx), DVec3::new(0.0, -sx, cx));
                let ry = DMat3::from_cols(DVec3::new(cy, 0.0, -sy), DVec3::Y, DVec3::new(sy, 0.0, cy));
                let rz = DMat3::from_cols(DVec3::new(cz, sz, 0.0), DVec3::new(-sz, cz, 0.0), DVec3::Z);
                rz * ry * rx
            }
            Rotation::Quaternion(q) => DMat3::from_quat(q.quat()),
        }
    }

    /// The unit quaternion of this rotation.
    pub fn quat(&self) -> DQuat {
        match *self {
            Rotation::Euler([x, y, z]) => {
                DQuat::from_rotation_z(z.to_radians())
                    * DQuat::from_rotation_y(y.to_radians())
                    * DQuat::from_rotation_x(x.to_radians())
            }
            Rotation::Quaternion(q) => q.quat(),
        }
    }
}

/// A non-zero quaternion `[x, y, z, w]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "[f64; 4]", into = "[f64; 4]")]
pub struct Quaternion([f64; 4]);

impl Quaternion {
    /// `q` unless it is zero (a zero quaternion is no rotation at all).
    pub fn new(q: [f64; 4]) -> Option<Quaternion> {
        let n2: f64 = q.iter().map(|c| c * c).sum();
        (n2.is_finite() && n2 > 0.0).then_some(Quaternion(q))
    }

    /// The normalized quaternion.
    pub fn quat(self) -> DQuat {
        DQuat::from_array(self.0).normalize()
    }
}

impl TryFrom<[f64; 4]> for Quaternion {
    type Error = String;
    fn try_from(q: [f64; 4]) -> Result<Self, Self::Error> {
        Quaternion::new(q).ok_or_else(|| "the quaternion is zero; use [0, 0, 0, 1] for no rotation".to_string())
    }
}

impl From<Quaternion> for [f64; 4] {
    fn from(q: Quaternion) -> [f64; 4] {
        q.0
    }
}

/// Per-axis scale factors, none zero (a zero factor flattens the solid). Negative factors mirror.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "[f64; 3]", into = "[f64; 3]")]
pub struct Scale([f64; 3]);

impl Scale {
    /// No scaling.
    pub const ONE: Scale = Scale([1.0; 3]);

    /// `s` unless a factor is zero or not finite.
    pub fn new(s: [f64; 3]) -> Option<Scale> {
        s.iter().all(|c| c.is_finite() && *c != 0.0).then_some(Scale(s))
    }

    /// The factors as a vector.
    pub fn vec(self) -> DVec3 {
        DVec3::from_array(self.0)
    }
}

impl Default for Scale {
    fn default() -> Self {
        Scale::ONE
    }
}

impl TryFrom<[f64; 3]> for Scale {
    type Error = String;
    fn try_from(s: [f64; 3]) -> Result<Self, Self::Error> {
        Scale::new(s)
            .ok_or_else(|| format!("scale {s:?} has a zero factor, which flattens the solid; use a non-zero factor"))
    }
}

impl From<Scale> for [f64; 3] {
    fn from(s: Scale) -> [f64; 3] {
        s.0
    }
}

/// Placement of a node in its parent's frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transform {
    /// Translation.
    #[serde(default)]
    pub translate: [f64; 3],
    /// Rotation.
    #[serde(default)]
    pub rotate: Rotation,
    /// Scale factors.
    #[serde(default)]
    pub scale: Scale,
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform =
        Transform { translate: [0.0; 3], rotate: Rotation::Euler([0.0; 3]), scale: Scale::ONE };

    /// A translation only.
    pub fn translation(x: f64, y: f64, z: f64) -> Transform {
        Transform { translate: [x, y, z], ..Transform::IDENTITY }
    }

    /// True for the identity as written (no translation, zero Euler angles, unit scale).
    pub fn is_identity(&self) -> bool {
        *self == Transform::IDENTITY
    }

    /// The matrix `T · R · S` (the rotation as [`Rotation::matrix`] makes it).
    pub fn matrix(&self) -> DMat4 {
        let m = self.rotate.matrix() * DMat3::from_diagonal(self.scale.vec());
        DMat4::from_mat3_translation(m, DVec3::from_array(self.translate))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_reads_every_spelling() {
        let bare: Rotation = serde_json::from_str("[20, 0, 10]").unwrap();
        let tagged: Rotation = serde_json::from_str(r#"{"euler": [20, 0, 10]}"#).unwrap();
        assert_eq!(bare, tagged);
        let q: Rotation = serde_json::from_str(r#"{"quaternion": [0, 0, 0, 1]}"#).unwrap();
        assert_eq!(q.quat(), DQuat::IDENTITY);
        let e = serde_json::from_str::<Rotation>("[1, 2]").unwrap_err().to_string();
        assert!(e.contains("3"), "{e}");
        let e = serde_json::from_str::<Rotation>(r#""spin""#).unwrap_err().to_string();
        assert!(e.contains("euler"), "{e}");
    }

    #[test]
    fn transform_scales_then_rotates_then_translates() {
        let t = Transform {
            translate: [1.0, 2.0, 3.0],
            rotate: Rotation::Euler([0.0, 0.0, 90.0]),
            scale: Scale::new([2.0, 1.0, 1.0]).unwrap(),
        };
        // (1,0,0) → scale (2,0,0) → Rz(90°) (0,2,0) → translate (1,4,3).
        let p = t.matrix().transform_point3(DVec3::X);
        assert!((p - DVec3::new(1.0, 4.0, 3.0)).length() < 1e-12, "{p}");
    }

    #[test]
    fn euler_applies_x_then_y_then_z() {
        let q = Rotation::Euler([90.0, 90.0, 0.0]).quat();
        // Y axis: Rx(90°) takes it to +Z, then Ry(90°) takes +Z to +X.
        let p = q * DVec3::Y;
        assert!((p - DVec3::X).length() < 1e-12, "{p}");
        let same = Rotation::Quaternion(Quaternion::new(q.to_array()).unwrap()).quat();
        assert!((same * DVec3::Y - DVec3::X).length() < 1e-12);
    }

    #[test]
    fn transform_rejects_zero_scale_and_zero_quaternion() {
        let e = serde_json::from_str::<Transform>(r#"{"scale": [1, 0, 1]}"#).unwrap_err();
        assert!(e.to_string().contains("zero factor"), "{e}");
        let e = serde_json::from_str::<Transform>(r#"{"rotate": {"quaternion": [0, 0, 0, 0]}}"#).unwrap_err();
        assert!(e.to_string().contains("quaternion is zero"), "{e}");
        let t: Transform = serde_json::from_str(r#"{"translate": [1, 2, 3]}"#).unwrap();
        assert_eq!(t, Transform::translation(1.0, 2.0, 3.0));
    }
}
