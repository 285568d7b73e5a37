//! The scene's one light: an ambient term that is always there, plus optionally one directional
//! or point light that can cast shadows.
//!
//! Colours are linear RGB. A point light does not fall off with distance: scene units are whatever
//! the user means, so an inverse-square law would make the same scene bright or black depending
//! on whether it was modelled in millimetres or metres.

use glam::DVec3;

/// The kind of direct light.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum LightKind {
    /// No direct light: only the ambient term lights the scene.
    Ambient,
    /// Parallel rays travelling along `direction` (from the light towards the scene).
    Directional {
        /// Direction the light travels; need not be unit length.
        direction: DVec3,
    },
    /// Rays from a point.
    Point {
        /// Light position in world space.
        position: DVec3,
    },
}

/// A light that cannot be used: the message says which parameter to fix.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LightError {
    /// A direction, position, colour or intensity is NaN or infinite.
    #[error("the light has a non-finite direction, position, colour or intensity")]
    NonFinite,
    /// The directional light's direction is the zero vector.
    #[error("the directional light has a zero direction")]
    ZeroDirection,
    /// A colour component or intensity is negative.
    #[error("the light has a negative colour component or intensity")]
    Negative,
}

/// The light of a scene.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Light {
    /// Directional, point or ambient-only.
    pub kind: LightKind,
    /// Linear RGB colour of the direct light.
    pub color: [f32; 3],
    /// Multiplier of `color`.
    pub intensity: f32,
    /// Linear RGB colour of the ambient term.
    pub ambient_color: [f32; 3],
    /// Multiplier of `ambient_color`.
    pub ambient_intensity: f32,
    /// Whether the direct light casts shadows.
    pub shadows: bool,
}

impl Default for Light {
    /// A white directional light from the upper front right, with shadows and a dim ambient term.
    fn default() -> Self {
        Light::directional(DVec3::new(-0.4, -1.0, -0.6))
    }
}

impl Light {
    /// A white directional light travelling along `direction`, casting shadows, ambient 0.2.
    pub fn directional(direction: DVec3) -> Light {
        Light {
            kind: LightKind::Directional { direction },
            color: [1.0; 3],
            intensity: 0.85,
            ambient_color: [1.0; 3],
            ambient_intensity: 0.2,
            shadows: true,
        }
    }

    /// A white point light at `position`, casting shadows, ambient 0.2.
    pub fn point(position: DVec3) -> Light {
        Light { kind: LightKind::Point { position }, ..Light::directional(DVec3::NEG_Y) }
    }

    /// Ambient light only, of this intensity.
    pub fn ambient(intensity: f32) -> Light {
        Light {
            kind: LightKind::Ambient,
            color: [0.0; 3],
            intensity: 0.0,
            ambient_color: [1.0; 3],
            ambient_intensity: intensity,
            shadows: false,
        }
    }

    /// Checks numbers are finite and non-negative and a direction is not zero.
    pub fn check(&self) -> Result<(), LightError> {
        let scalars = self.color.iter().chain(&self.ambient_color).chain([&self.intensity, &self.ambient_intensity]);
        let mut negative = false;
        for &s in scalars {
            if !s.is_finite() {
                return Err(LightError::NonFinite);
            }
            negative |= s < 0.0;
        }
        match self.kind {
            LightKind::Directional { direction } if !direction.is_finite() => return Err(LightError::NonFinite),
            LightKind::Directional { direction } if direction.length_squared() == 0.0 => {
                return Err(LightError::ZeroDirection)
            }
            LightKind::Point { position } if !position.is_finite() => return Err(LightError::NonFinite),
            _ => {}
        }
        if negative {
            return Err(LightError::Negative);
        }
        Ok(())
    }

    /// Linear RGB of the ambient term (colour × intensity).
    pub fn ambient_rgb(&self) -> [f32; 3] {
        self.ambient_color.map(|c| c * self.ambient_intensity)
    }

    /// Linear RGB of the direct light (colour × intensity); zero for ambient-only.
    pub fn direct_rgb(&self) -> [f32; 3] {
        match self.kind {
            LightKind::Ambient => [0.0; 3],
            _ => self.color.map(|c| c * self.intensity),
        }
    }

    /// Whether this light casts shadows at all (a direct light with `shadows` on).
    pub fn casts_shadows(&self) -> bool {
        self.shadows && !matches!(self.kind, LightKind::Ambient)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn light_check_rejects_bad_values() {
        assert!(Light::default().check().is_ok());
        assert_eq!(Light::directional(DVec3::ZERO).check(), Err(LightError::ZeroDirection));
        let mut l = Light::point(DVec3::ONE);
        l.intensity = -1.0;
        assert_eq!(l.check(), Err(LightError::Negative));
        l.intensity = f32::NAN;
        assert_eq!(l.check(), Err(LightError::NonFinite));
    }

    #[test]
    fn light_ambient_only_has_no_direct_term_or_shadows() {
        let l = Light::ambient(0.5);
        assert_eq!(l.direct_rgb(), [0.0; 3]);
        assert_eq!(l.ambient_rgb(), [0.5; 3]);
        assert!(!l.casts_shadows());
    }

    #[test]
    fn light_round_trips_through_json() {
        let l = Light::point(DVec3::new(1.0, 5.0, 2.0));
        let s = serde_json::to_string(&l).unwrap();
        assert_eq!(serde_json::from_str::<Light>(&s).unwrap(), l);
    }
}
