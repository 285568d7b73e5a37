//! Per-pixel shading of the visibility buffer: perspective-correct interpolation from the
//! triangle id and the pixel position, the shadow lookup, the lighting mode, sRGB encoding.
//!
//! Shading after visibility (deferred) means every pixel is lit once however deep the overdraw.

use glam::{Vec3, Vec4};

use super::color::{Rgba, SrgbEncoder};
use super::geometry::{Geometry, ShadeExtra, ShadeTri, Surface, Varying};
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
    pub const EMPTY: Px = Px { z: f32::INFINITY, id: u32::MAX };
}

/// Normalized device depth → distance along the view axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DepthMap {
    /// Perspective: `near·far / (far − z·(far − near))`.
    Perspective {
        /// Near distance.
        near: f32,
        /// Far distance.
        far: f32,
    },
    /// Orthographic: `near + z·(far − near)`.
    Orthographic {
        /// Near distance.
        near: f32,
        /// Far distance.
        far: f32,
    },
}

impl DepthMap {
    #[inline]
    fn eye_depth(&self, z: f32) -> f32 {
        match *self {
            DepthMap::Perspective { near, far } => near * far / (far - z * (far - near)),
            DepthMap::Orthographic { near, far } => near + z * (far - near),
        }
    }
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
    pub depth_map: DepthMap,
    /// Image width.
    pub width: u32,
}

/// The overlay mode's wireframe half width, if any.
pub fn wire(overlay: Overlay, color: Rgba) -> Option<(f32, Rgba)> {
    matches!(overlay, Overlay::Wireframe).then_some((0.6, color))
}

/// The data of one visible triangle, looked up once per run of pixels that show it (on a dense
/// mesh a run is a pixel or two; on large faces and the ground it is most of a row).
#[derive(Clone, Copy)]
struct Current<'a> {
    t: &'a ShadeTri,
    vary: [&'a Varying; 3],
    /// For Phong only.
    surf: Option<[&'a Surface; 3]>,
    /// For flat shading and the wireframe only.
    extra: Option<&'a ShadeExtra>,
}

impl<'a> Current<'a> {
    /// The triangle `id` of the visibility buffer; `None` for the background (or an id that
    /// does not index the geometry, which is drawn as background rather than panicking).
    fn of(p: &ShadeParams<'a>, id: u32) -> Option<Current<'a>> {
        let geo = p.geo;
        let t = geo.shade.get(id as usize)?;
        let vary = three(&geo.varyings, t.v)?;
        let surf = if p.shading == Shading::Phong { Some(three(&geo.surfaces, t.v)?) } else { None };
        let extra = if p.wireframe.is_some() || p.shading == Shading::Flat { geo.extra.get(id as usize) } else { None };
        Some(Current { t, vary, surf, extra })
    }
}

fn three<T>(v: &[T], i: [u32; 3]) -> Option<[&T; 3]> {
    Some([v.get(i[0] as usize)?, v.get(i[1] as usize)?, v.get(i[2] as usize)?])
}

/// Shades rows `y0..` of one band: `vis` in, `rgba` and `depth` out (all band-sized; every
/// pixel is written). Each row is cut into runs of pixels that show the same triangle, whose
/// data is then looked up once and stays in registers over the run.
pub fn shade_band(p: &ShadeParams, y0: u32, vis: &[Px], rgba: &mut [u8], depth: &mut [f32]) {
    match (p.shading, p.wireframe.is_some()) {
        (Shading::Gouraud, false) => shade_rows::<GOURAUD, false>(p, y0, vis, rgba, depth),
        (Shading::Gouraud, true) => shade_rows::<GOURAUD, true>(p, y0, vis, rgba, depth),
        (Shading::Flat, false) => shade_rows::<FLAT, false>(p, y0, vis, rgba, depth),
        (Shading::Flat, true) => shade_rows::<FLAT, true>(p, y0, vis, rgba, depth),
        (Shading::Phong, false) => shade_rows::<PHONG, false>(p, y0, vis, rgba, depth),
        (Shading::Phong, true) => shade_rows::<PHONG, true>(p, y0, vis, rgba, depth),
    }
}

/// [`Shading`] as a const parameter, so that each mode (and the wireframe) gets its own copy of
/// the pixel loop with no per-pixel branch on the mode and fewer live values to spill.
const GOURAUD: u8 = 0;
const FLAT: u8 = 1;
const PHONG: u8 = 2;

fn shade_rows<const MODE: u8, const WIRE: bool>(
    p: &ShadeParams,
    y0: u32,
    vis: &[Px],
    rgba: &mut [u8],
    depth: &mut [f32],
) {
    let w = p.width as usize;
    let enc = SrgbEncoder::new();
    let bg_alpha = (p.background[3].clamp(0.0, 1.0) * 255.0).round() as u8;
    let bg = [enc.encode(p.background[0]), enc.encode(p.background[1]), enc.encode(p.background[2]), bg_alpha];
    let mut ahead = vis.chunks(w).skip(1);
    for (row, ((vis, rgba), depth)) in vis.chunks(w).zip(rgba.chunks_mut(w * 4)).zip(depth.chunks_mut(w)).enumerate() {
        if let Some(next) = ahead.next() {
            touch_row(p, next);
        }
        let y = (y0 as usize + row) as f32 + 0.5;
        let n = vis.len().min(rgba.len() / 4).min(depth.len());
        let mut x = 0;
        while x < n {
            let id = vis[x].id;
            let end = vis[x..n].iter().position(|px| px.id != id).map_or(n, |k| x + k);
            let (run, out, d_out) = (&vis[x..end], &mut rgba[x * 4..end * 4], &mut depth[x..end]);
            match Current::of(p, id) {
                Some(cur) => shade_run::<MODE, WIRE>(p, &cur, &enc, x, y, run, out, d_out),
                None => {
                    out.chunks_exact_mut(4).for_each(|px| px.copy_from_slice(&bg));
                    d_out.fill(f32::INFINITY);
                }
            }
            x = end;
        }
    }
}

/// Loads the triangle records and vertex data that the row `vis` will shade, one triangle after
/// another with nothing depending on the loads, so that their cache misses overlap; the shading
/// loop itself does a hundred instructions per pixel between two triangles and would wait for
/// each miss in turn. (Safe Rust has no prefetch instruction: these are plain loads whose
/// result is kept alive with `black_box`.)
fn touch_row(p: &ShadeParams, vis: &[Px]) {
    let geo = p.geo;
    let mut last = u32::MAX;
    let mut sum = 0.0f32;
    for px in vis {
        if px.id == last {
            continue;
        }
        last = px.id;
        if let Some(t) = geo.shade.get(px.id as usize) {
            for v in t.v {
                sum += geo.varyings.get(v as usize).map_or(0.0, |v| v.diffuse);
            }
        }
    }
    std::hint::black_box(sum);
}

/// Shades pixels `x0..` of a row at height `y` (a pixel centre) that all show the triangle `cur`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn shade_run<const MODE: u8, const WIRE: bool>(
    p: &ShadeParams,
    cur: &Current,
    enc: &SrgbEncoder,
    x0: usize,
    y: f32,
    vis: &[Px],
    rgba: &mut [u8],
    depth: &mut [f32],
) {
    let Current { t, vary: [v0, v1, v2], surf, extra } = *cur;
    let lighting = p.lighting;
    let dy = y - t.origin[1];
    let (l1_row, l2_row) = (t.bary[1] * dy, t.bary[3] * dy);
    let shadow = [v0, v1, v2].map(|v| Vec4::from(v.shadow));
    for (i, ((px, out), d_out)) in vis.iter().zip(rgba.chunks_exact_mut(4)).zip(depth.iter_mut()).enumerate() {
        let dx = (x0 + i) as f32 + 0.5 - t.origin[0];
        let l1 = t.bary[0] * dx + l1_row;
        let l2 = t.bary[2] * dx + l2_row;
        let l0 = 1.0 - l1 - l2;
        let (q0, q1, q2) = (l0 * t.inv_w[0], l1 * t.inv_w[1], l2 * t.inv_w[2]);
        let s = q0 + q1 + q2;
        let (m0, m1, m2) = if s != 0.0 {
            let r = 1.0 / s;
            (q0 * r, q1 * r, q2 * r)
        } else {
            (l0, l1, l2)
        };
        let (d, sp) = match (MODE, surf) {
            (PHONG, Some([s0, s1, s2])) => {
                let world = s0.world * m0 + s1.world * m1 + s2.world * m2;
                let normal = s0.normal * m0 + s1.normal * m1 + s2.normal * m2;
                lighting.direct_terms(world, normal.normalize_or_zero())
            }
            (FLAT, _) => extra.map_or((0.0, 0.0), |e| (e.flat[0], e.flat[1])),
            _ => (
                v0.diffuse * m0 + v1.diffuse * m1 + v2.diffuse * m2,
                v0.specular * m0 + v1.specular * m1 + v2.specular * m2,
            ),
        };
        let lit = match p.shadow {
            // Points the light does not reach directly need no shadow lookup.
            Some(sm) if d != 0.0 || sp != 0.0 => sm.lit_at(shadow[0] * m0 + shadow[1] * m1 + shadow[2] * m2),
            _ => 1.0,
        };
        let mut c = lighting.combine_terms(t.albedo, d, sp, lit);
        if let (true, Some((half, ink)), Some(e)) = (WIRE, p.wireframe, extra) {
            let dist = (l0 * e.altitude[0]).min(l1 * e.altitude[1]).min(l2 * e.altitude[2]);
            if dist < half {
                c = Vec3::new(ink[0], ink[1], ink[2]);
            }
        }
        out.copy_from_slice(&[enc.encode(c.x), enc.encode(c.y), enc.encode(c.z), 255]);
        // A perspective view's eye depth is the clip w, whose reciprocal was just interpolated.
        *d_out = match p.depth_map {
            DepthMap::Perspective { .. } if s > 0.0 => 1.0 / s,
            dm => dm.eye_depth(px.z),
        };
    }
}
