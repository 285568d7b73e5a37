//! Per-pixel shading of the visibility buffer: perspective-correct interpolation from the
//! triangle id and the pixel position, the shadow lookup, the lighting mode, sRGB encoding.
//!
//! Shading after visibility (deferred) means every pixel is lit once however deep the overdraw.

use glam::Vec3;

use super::color::{encode_srgb8, Rgba};
use super::geometry::Geometry;
use super::lighting::Lighting;
use super::shadow::ShadowMap;
use super::{Overlay, Shading};

/// One visibility-buffer entry: normalized depth and the shade-triangle id (`u32::MAX` = none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Px {
    /// Normalized device depth (infinite where nothing was drawn).
    pub z: f32,
    /// Index into [`Geometry::shade`].
    pub id: u32,
}

impl Px {
    /// Nothing drawn.
    pub const EMPTY: Px = Px {
        z: f32::INFINITY,
        id: u32::MAX,
    };
}

/// Per-frame constants of the shader.
pub struct ShadeParams<'a> {
    /// Triangles and vertices.
    pub geo: &'a Geometry,
    /// The light.
    pub lighting: &'a Lighting,
    /// Shadow maps, if shadows are on.
    pub shadow: Option<&'a ShadowMap>,
    /// Lighting mode.
    pub shading: Shading,
    /// Linear background colour.
    pub background: Rgba,
    /// Wireframe lines (half width in pixels) and their colour, if the wireframe is on.
    pub wireframe: Option<(f32, Rgba)>,
    /// Converts normalized depth to eye depth.
    pub eye_depth: &'a (dyn Fn(f32) -> f32 + Sync),
    /// Image width.
    pub width: u32,
}

/// The overlay mode's wireframe half width, if any.
pub fn wire(overlay: Overlay, color: Rgba) -> Option<(f32, Rgba)> {
    matches!(overlay, Overlay::Wireframe).then_some((0.6, color))
}

/// Shades rows `y0..` of one band: `vis` in, `rgba` and `depth` out (all band-sized).
pub fn shade_band(p: &ShadeParams, y0: u32, vis: &[Px], rgba: &mut [u8], depth: &mut [f32]) {
    let w = p.width as usize;
    let bg = [
        encode_srgb8(p.background[0]),
        encode_srgb8(p.background[1]),
        encode_srgb8(p.background[2]),
    ];
    let bg_alpha = (p.background[3].clamp(0.0, 1.0) * 255.0).round() as u8;
    for (i, px) in vis.iter().enumerate() {
        let out = &mut rgba[i * 4..i * 4 + 4];
        let Some(t) = p.geo.shade.get(px.id as usize) else {
            out.copy_from_slice(&[bg[0], bg[1], bg[2], bg_alpha]);
            depth[i] = f32::INFINITY;
            continue;
        };
        let (x, y) = ((i % w) as f32 + 0.5, (y0 as usize + i / w) as f32 + 0.5);
        let (dx, dy) = (x - t.origin[0], y - t.origin[1]);
        let l1 = t.bary[0] * dx + t.bary[1] * dy;
        let l2 = t.bary[2] * dx + t.bary[3] * dy;
        let l = [1.0 - l1 - l2, l1, l2];
        let q = [l[0] * t.inv_w[0], l[1] * t.inv_w[1], l[2] * t.inv_w[2]];
        let s = q[0] + q[1] + q[2];
        let m = if s != 0.0 { [q[0] / s, q[1] / s, q[2] / s] } else { l };
        let vs = t.v.map(|k| p.geo.vertices.get(k as usize).copied().unwrap_or_default());
        let mix = |f: fn(&super::geometry::VertexOut) -> Vec3| f(&vs[0]) * m[0] + f(&vs[1]) * m[1] + f(&vs[2]) * m[2];
        let world = mix(|v| v.world);
        let lit = p.shadow.map_or(1.0, |s| s.lit(world));
        let (d, sp) = match p.shading {
            Shading::Gouraud => (mix(|v| v.diffuse), mix(|v| v.specular)),
            Shading::Flat => (t.flat[0], t.flat[1]),
            Shading::Phong => p.lighting.direct_at(world, mix(|v| v.normal).normalize_or_zero()),
        };
        let mut c = p.lighting.combine(t.albedo, d, sp, lit);
        if let Some((half, ink)) = p.wireframe {
            let dist = (l[0] * t.altitude[0])
                .min(l[1] * t.altitude[1])
                .min(l[2] * t.altitude[2]);
            if dist < half {
                c = Vec3::new(ink[0], ink[1], ink[2]);
            }
        }
        out.copy_from_slice(&[encode_srgb8(c.x), encode_srgb8(c.y), encode_srgb8(c.z), 255]);
        depth[i] = (p.eye_depth)(px.z);
    }
}
