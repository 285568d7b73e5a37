//! Per-pixel shading of the visibility buffer: perspective-correct interpolation from the
//! triangle id and the pixel position, the shadow lookup, the lighting mode, sRGB encoding.
//!
//! Shading after visibility (deferred) means every pixel is lit once however deep the overdraw.

use glam::{Vec3A, Vec4};

use super::color::{Rgba, SrgbEncoder};
use super::geometry::{Geometry, ShadeExtra, ShadeTri, Surface, Varying};
use super::lighting::{Lighting, Tinted};
use super::shadow::{Coords4, ShadowMap};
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
///
/// Along a row, each corner's perspective weight q_k = λ_k / w_k is linear in x, and so are
/// their sum (1/w at the pixel) and every attribute's numerator Σ a_k q_k: the run computes
/// each at its first pixel and per pixel step, and a pixel evaluates them at its offset (no
/// accumulated rounding) and divides once, instead of rebuilding barycentrics and blending
/// three corners per attribute.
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
    // Barycentrics at the first pixel's centre and their change per pixel.
    let (dx, dy) = (x0 as f32 + 0.5 - t.origin[0], y - t.origin[1]);
    let l1 = t.bary[0] * dx + t.bary[1] * dy;
    let l2 = t.bary[2] * dx + t.bary[3] * dy;
    let l = Vec3A::new(1.0 - l1 - l2, l1, l2);
    let dl = Vec3A::new(-t.bary[0] - t.bary[2], t.bary[0], t.bary[2]);
    let inv_w = Vec3A::from(t.inv_w);
    let (q, dq) = (l * inv_w, dl * inv_w);
    let (s0, ds) = (q.element_sum(), dq.element_sum());
    let gouraud_d = Vec3A::new(v0.diffuse, v1.diffuse, v2.diffuse);
    let gouraud_s = Vec3A::new(v0.specular, v1.specular, v2.specular);
    let (nd0, ndd, ns0, nsd) = (gouraud_d.dot(q), gouraud_d.dot(dq), gouraud_s.dot(q), gouraud_s.dot(dq));
    let shadow = [v0, v1, v2].map(|v| Vec4::from(v.shadow));
    let sh0 = shadow[0] * q.x + shadow[1] * q.y + shadow[2] * q.z;
    let shd = shadow[0] * dq.x + shadow[1] * dq.y + shadow[2] * dq.z;
    let tint = lighting.tinted(t.albedo);
    let perspective = matches!(p.depth_map, DepthMap::Perspective { .. });
    // Slices of one length and an index loop: the compiler drops every bounds check, and the
    // loop carries one counter instead of three iterators.
    let n = vis.len().min(depth.len()).min(rgba.len() / 4);
    let (vis, depth, rgba) = (&vis[..n], &mut depth[..n], &mut rgba[..n * 4]);
    // Four pixels at a time while the run lasts (the ground and large faces: most of a frame's
    // pixels), each lane computing exactly what the per-pixel loop below would; that loop takes
    // the rest of the run, and any four whose 1/w is not positive everywhere.
    let mut first = 0;
    if MODE != PHONG && !WIRE {
        let flat = extra.map_or([0.0; 2], |e| e.flat);
        let flat = (MODE == FLAT).then_some(flat);
        let quad = Quad { s0, ds, nd0, ndd, ns0, nsd, sh0, shd, flat, perspective };
        while first + 4 <= n {
            let out = (&mut rgba[first * 4..first * 4 + 16], &mut depth[first..first + 4]);
            if !quad.shade(p, &tint, enc, first, &vis[first..first + 4], out) {
                break;
            }
            first += 4;
        }
    }
    for i in first..n {
        let fi = i as f32;
        let s = s0 + ds * fi;
        // 1/w is positive at every covered pixel; where rounding makes it vanish, fall back to
        // affine weights (the blend of the corners' values without perspective).
        let (r, nd, ns, sh, r_is_w) = if s != 0.0 {
            (1.0 / s, nd0 + ndd * fi, ns0 + nsd * fi, sh0 + shd * fi, s > 0.0)
        } else {
            let la = l + dl * fi;
            (1.0, gouraud_d.dot(la), gouraud_s.dot(la), shadow[0] * la.x + shadow[1] * la.y + shadow[2] * la.z, false)
        };
        let (d, sp) = match (MODE, surf) {
            (PHONG, Some([s0, s1, s2])) => {
                let m = if s != 0.0 { (q + dq * fi) * r } else { l + dl * fi };
                let world = s0.world * m.x + s1.world * m.y + s2.world * m.z;
                let normal = s0.normal * m.x + s1.normal * m.y + s2.normal * m.z;
                lighting.direct_terms(world, normal.normalize_or_zero())
            }
            (FLAT, _) => extra.map_or((0.0, 0.0), |e| (e.flat[0], e.flat[1])),
            _ => (nd * r, ns * r),
        };
        let lit = match p.shadow {
            // Points the light does not reach directly need no shadow lookup.
            Some(sm) if d != 0.0 || sp != 0.0 => sm.lit_at(sh * r),
            _ => 1.0,
        };
        let mut c = tint.color(d, sp, lit);
        if let (true, Some((half, ink)), Some(e)) = (WIRE, p.wireframe, extra) {
            let la = l + dl * fi;
            let dist = (la.x * e.altitude[0]).min(la.y * e.altitude[1]).min(la.z * e.altitude[2]);
            if dist < half {
                c = Vec3A::new(ink[0], ink[1], ink[2]);
            }
        }
        let [r8, g8, b8] = enc.encode3(c);
        rgba[i * 4..i * 4 + 4].copy_from_slice(&[r8, g8, b8, 255]);
        // A perspective view's eye depth is the clip w, the reciprocal of the interpolated 1/w.
        depth[i] = if perspective && r_is_w { r } else { p.depth_map.eye_depth(vis[i].z) };
    }
}

/// What [`shade_run`] steps along a run of a Gouraud or flat triangle, for four pixels at once.
struct Quad {
    /// 1/w at the run's first pixel and its change per pixel.
    s0: f32,
    ds: f32,
    /// Numerators of the diffuse and specular terms (Gouraud), likewise.
    nd0: f32,
    ndd: f32,
    ns0: f32,
    nsd: f32,
    /// Numerator of the shadow lookup coordinates, likewise.
    sh0: Vec4,
    shd: Vec4,
    /// The face's terms for flat shading (then `nd*`, `ns*` are unused).
    flat: Option<[f32; 2]>,
    /// Whether the eye depth is the reciprocal of 1/w.
    perspective: bool,
}

impl Quad {
    /// Shades the pixels `i..i + 4` of the run (`vis`, `rgba` and `depth` hold just those),
    /// lane by lane the same operations in the same order as the per-pixel loop, so the result
    /// is the same to the bit; `false` (nothing written) when 1/w is not positive at all four.
    #[inline(always)]
    fn shade(
        &self,
        p: &ShadeParams,
        tint: &Tinted,
        enc: &SrgbEncoder,
        i: usize,
        vis: &[Px],
        (rgba, depth): (&mut [u8], &mut [f32]),
    ) -> bool {
        let splat = Vec4::splat;
        let fi = splat(i as f32) + Vec4::new(0.0, 1.0, 2.0, 3.0);
        let s = splat(self.s0) + splat(self.ds) * fi;
        if !s.cmpgt(Vec4::ZERO).all() {
            return false;
        }
        let r = Vec4::ONE / s;
        let (d, sp) = match self.flat {
            Some([d, sp]) => (splat(d), splat(sp)),
            None => ((splat(self.nd0) + splat(self.ndd) * fi) * r, (splat(self.ns0) + splat(self.nsd) * fi) * r),
        };
        let lit = match p.shadow {
            Some(sm) => {
                let (h0, hd) = (self.sh0, self.shd);
                let c = Coords4 {
                    x: (splat(h0.x) + splat(hd.x) * fi) * r,
                    y: (splat(h0.y) + splat(hd.y) * fi) * r,
                    z: (splat(h0.z) + splat(hd.z) * fi) * r,
                    w: (splat(h0.w) + splat(hd.w) * fi) * r,
                };
                // Points the light does not reach directly need no shadow lookup.
                sm.lit_at4(&c, d.cmpne(Vec4::ZERO) | sp.cmpne(Vec4::ZERO))
            }
            None => Vec4::ONE,
        };
        let (dl, sl) = (d * lit, sp * lit);
        let (b, df, sc) = (tint.base, tint.diffuse, tint.specular);
        // Spelled out per channel (no closure over an index, no array `map`): these run for
        // most pixels of a frame and must inline.
        let red = enc.encode4((splat(b.x) + splat(df.x) * dl) + splat(sc.x) * sl);
        let green = enc.encode4((splat(b.y) + splat(df.y) * dl) + splat(sc.y) * sl);
        let blue = enc.encode4((splat(b.z) + splat(df.z) * dl) + splat(sc.z) * sl);
        let px = [
            red[0], green[0], blue[0], 255, red[1], green[1], blue[1], 255, red[2], green[2], blue[2], 255, red[3],
            green[3], blue[3], 255,
        ];
        if rgba.len() == px.len() {
            rgba.copy_from_slice(&px);
        }
        if self.perspective {
            depth.copy_from_slice(&r.to_array());
        } else {
            for (d, px) in depth.iter_mut().zip(vis) {
                *d = p.depth_map.eye_depth(px.z);
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::geometry::{self, Params};
    use super::super::{bench_scene, raster, view_of, RenderItem, Settings};
    use super::*;
    use crate::scene::{Camera, Projection};

    /// The bench scene at `w`×`h` (with a shadow-casting light over a ground-less grid of
    /// spheres), rasterized into a visibility buffer, and shaded twice: once with the wireframe
    /// off, where the long runs take the four-pixel path, and once with a wireframe no pixel is
    /// near enough to, which sends every pixel through the per-pixel loop. Returns both images
    /// (colours and depths).
    fn shaded_both_ways(camera: &Camera, shading: Shading, shadows: bool) -> [(Vec<u8>, Vec<f32>); 2] {
        let (w, h) = (160, 100);
        let (items, _, light) = bench_scene(3_000).expect("bench scene");
        let all: Vec<&RenderItem> = items.iter().collect();
        let view = view_of(camera, &all, &Settings::sized(w, h));
        let lighting = Lighting::new(&light, view.eye, 0.3, 24.0);
        let shadow = shadows.then(|| ShadowMap::build(&all, &light, 256).expect("shadow map"));
        let params = Params {
            view_proj: view.view_proj,
            lighting: &lighting,
            shadow: shadow.as_ref(),
            shading,
            width: w,
            height: h,
            wireframe: true,
        };
        let geo = geometry::build(&all, &params);
        let mut vis = vec![Px::EMPTY; (w * h) as usize];
        raster::for_each_band(&mut vis, w, h, |b, y0, rows, band| {
            if let Some(bin) = geo.bins.get(b) {
                raster::raster_band(&geo.raster, bin, y0, rows, w, |i, z, id| {
                    if z < band[i].z {
                        band[i] = Px { z, id };
                    }
                });
            }
        });
        let (near, far) = (view.near as f32, view.far as f32);
        let depth_map = match camera.projection {
            Projection::Perspective { .. } => DepthMap::Perspective { near, far },
            Projection::Orthographic { .. } => DepthMap::Orthographic { near, far },
        };
        [None, Some((f32::NEG_INFINITY, [1.0, 0.0, 0.0, 1.0]))].map(|wireframe| {
            let sp = ShadeParams {
                geo: &geo,
                lighting: &lighting,
                shadow: shadow.as_ref(),
                shading,
                background: [0.1, 0.2, 0.3, 1.0],
                wireframe,
                depth_map,
                width: w,
            };
            let (mut rgba, mut depth) = (vec![0u8; vis.len() * 4], vec![0f32; vis.len()]);
            shade_band(&sp, 0, &vis, &mut rgba, &mut depth);
            (rgba, depth)
        })
    }

    #[test]
    fn four_pixel_runs_shade_to_the_bit_as_the_per_pixel_loop() {
        let perspective = Camera::perspective("p", glam::DVec3::new(6.0, 6.0, 9.0), glam::DVec3::ZERO, 45.0);
        let orthographic = Camera { projection: Projection::Orthographic { height: 9.0 }, ..perspective.clone() };
        for camera in [&perspective, &orthographic] {
            for shading in [Shading::Gouraud, Shading::Flat] {
                for shadows in [false, true] {
                    let [(quad_rgba, quad_depth), (pixel_rgba, pixel_depth)] =
                        shaded_both_ways(camera, shading, shadows);
                    let case = format!("{:?} {shading:?} shadows {shadows}", camera.projection);
                    // Not a blank image: spheres cover part of it, in many shades.
                    let drawn = quad_depth.iter().filter(|d| d.is_finite()).count();
                    assert!(drawn > quad_depth.len() / 10, "{case}: {drawn} pixels drawn");
                    let shades: std::collections::BTreeSet<&[u8]> = quad_rgba.chunks(4).collect();
                    assert!(shades.len() > 50, "{case}: {} shades", shades.len());
                    assert!(quad_rgba == pixel_rgba, "{case}: colours differ");
                    let bits = |d: &[f32]| d.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
                    assert!(bits(&quad_depth) == bits(&pixel_depth), "{case}: depths differ");
                }
            }
        }
    }
}
