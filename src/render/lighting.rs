//! The lighting model: ambient + Lambert diffuse + Blinn–Phong specular, in linear RGB.
//!
//! The same function lights vertices (Gouraud), face centroids (flat) and pixels (Phong), so the
//! three modes differ only in where it is evaluated. Shadowing scales the direct part only.

use glam::{Vec3, Vec3A};

use crate::scene::{Light, LightKind};

/// Where the direct light comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// No direct light.
    None,
    /// Unit vector towards the light (the opposite of the travel direction).
    Towards(Vec3),
    /// Light position.
    At(Vec3),
}

/// Where the viewer is, for the specular half vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Eye {
    /// Perspective eye position.
    At(Vec3),
    /// Orthographic: unit vector towards the viewer.
    Towards(Vec3),
}

/// Everything needed to light a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    /// Ambient irradiance (colour × intensity).
    pub ambient: Vec3,
    /// Direct irradiance (colour × intensity).
    pub direct: Vec3,
    /// Direction or position of the light.
    pub source: Source,
    /// The viewer.
    pub eye: Eye,
    /// Specular strength in [0, 1].
    pub specular: f32,
    /// Blinn–Phong exponent.
    pub shininess: f32,
}

impl Lighting {
    /// The lighting of `light` seen from `eye` with the given specular response.
    pub fn new(light: &Light, eye: Eye, specular: f32, shininess: f32) -> Lighting {
        let source = match light.kind {
            LightKind::Ambient => Source::None,
            LightKind::Directional { direction } => Source::Towards(-direction.normalize_or_zero().as_vec3()),
            LightKind::Point { position } => Source::At(position.as_vec3()),
        };
        Lighting {
            ambient: Vec3::from(light.ambient_rgb()),
            direct: Vec3::from(light.direct_rgb()),
            source,
            eye,
            specular,
            shininess,
        }
    }

    /// The direct terms as multiples of the light's colour: (N·L, specular factor), both zero
    /// where the light does not reach. Both terms scale one colour, so Gouraud shading
    /// interpolates two scalars per vertex instead of two colours.
    #[inline]
    pub fn direct_terms(&self, p: Vec3, n: Vec3) -> (f32, f32) {
        let l = match self.source {
            Source::None => return (0.0, 0.0),
            Source::Towards(l) => l,
            Source::At(pos) => (pos - p).normalize_or_zero(),
        };
        let ndl = n.dot(l);
        if ndl <= 0.0 {
            return (0.0, 0.0);
        }
        if self.specular <= 0.0 {
            return (ndl, 0.0);
        }
        let v = match self.eye {
            Eye::At(e) => (e - p).normalize_or_zero(),
            Eye::Towards(v) => v,
        };
        let h = (l + v).normalize_or_zero();
        let ndh = n.dot(h);
        // No highlight facing away from the half vector: skip the power (0^k = 0 for k > 0).
        (ndl, if ndh > 0.0 { self.highlight(ndh) * self.specular } else { 0.0 })
    }

    /// `ndh` (> 0) to the power of the shininess: by multiplications for a whole exponent (the
    /// usual 8, 16, 32, 64: a few multiplications where `powf` costs a log and an exp, at every
    /// vertex for Gouraud and every pixel for Phong), by `powf` otherwise.
    #[inline]
    fn highlight(&self, ndh: f32) -> f32 {
        let k = self.shininess;
        if k.fract() == 0.0 && (1.0..=256.0).contains(&k) {
            ndh.powi(k as i32)
        } else {
            ndh.powf(k)
        }
    }

    /// The final linear colour of a surface of `albedo` as `base + diffuse · (d · lit) +
    /// specular · (s · lit)` for the terms (d, s) of [`Lighting::direct_terms`] and the lit
    /// fraction (1 = unshadowed): the three colours of that sum, which a shader computes once
    /// per triangle rather than per pixel.
    #[inline]
    pub fn tinted(&self, albedo: Vec3) -> Tinted {
        let (albedo, ambient, direct) = (Vec3A::from(albedo), Vec3A::from(self.ambient), Vec3A::from(self.direct));
        Tinted { base: albedo * ambient, diffuse: albedo * direct, specular: direct }
    }
}

/// The lighting of one albedo ([`Lighting::tinted`]), in SIMD vectors: a pixel's colour is
/// then two multiply-adds of all three channels at once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tinted {
    /// Ambient light on the surface.
    pub base: Vec3A,
    /// Direct diffuse light on the surface per unit of N·L.
    pub diffuse: Vec3A,
    /// The highlight colour per unit of specular factor.
    pub specular: Vec3A,
}

impl Tinted {
    /// The colour for direct terms `d`, `s` and lit fraction `lit`.
    #[inline]
    pub fn color(&self, d: f32, s: f32, lit: f32) -> Vec3A {
        self.base + self.diffuse * (d * lit) + self.specular * (s * lit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn lighting_follows_lambert_and_ignores_back_sides() {
        let mut light = Light::directional(DVec3::NEG_Y);
        light.intensity = 1.0;
        let lit = Lighting::new(&light, Eye::Towards(Vec3::Y), 0.0, 1.0);
        let (d, _) = lit.direct_terms(Vec3::ZERO, Vec3::Y);
        assert!((d - 1.0).abs() < 1e-6);
        let tilted = Vec3::new(1.0, 1.0, 0.0).normalize();
        assert!((lit.direct_terms(Vec3::ZERO, tilted).0 - tilted.y).abs() < 1e-6);
        assert_eq!(lit.direct_terms(Vec3::ZERO, -Vec3::Y), (0.0, 0.0));
    }

    #[test]
    fn lighting_point_light_direction_depends_on_position() {
        let light = Light::point(DVec3::new(0.0, 1.0, 0.0));
        let lit = Lighting::new(&light, Eye::Towards(Vec3::Y), 0.0, 1.0);
        let below = lit.direct_terms(Vec3::ZERO, Vec3::Y).0;
        let aside = lit.direct_terms(Vec3::new(1.0, 0.0, 0.0), Vec3::Y).0;
        assert!(below > aside && aside > 0.0);
    }

    #[test]
    fn lighting_whole_exponents_match_powf() {
        for k in [1.0, 8.0, 32.0, 64.0, 200.0, 2.5] {
            let lit = Lighting::new(&Light::default(), Eye::Towards(Vec3::Y), 1.0, k);
            for x in [1e-3f32, 0.2, 0.5, 0.9, 0.999, 1.0] {
                let (fast, slow) = (lit.highlight(x), x.powf(k));
                assert!((fast - slow).abs() <= 1e-5 * slow.max(1e-30), "{x}^{k}: {fast} vs {slow}");
            }
        }
    }

    #[test]
    fn lighting_shadow_scales_only_direct_light() {
        let lit = Lighting::new(&Light::default(), Eye::Towards(Vec3::Y), 0.5, 16.0);
        let c = lit.tinted(Vec3::ONE).color(0.5, 0.1, 0.0);
        assert!((Vec3::from(c) - lit.ambient).length() < 1e-6);
    }
}
