//! The geometry stage: vertices to clip space (lit at the vertices for Gouraud), triangles
//! culled, clipped where they cross a clip plane, and set up for the rasterizer and the shader.

use glam::{DMat4, Mat3, Mat4, Vec3, Vec4};
use rayon::prelude::*;

use super::clip::{clip_triangle, outcode, ClipVertex};
use super::lighting::Lighting;
use super::raster::{self, Cull, RasterTri, ScreenVertex, Setup};
use super::shadow::ShadowMap;
use super::{RenderItem, Shading};

/// A transformed vertex: what clipping and triangle setup read.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VertexOut {
    /// Clip-space position.
    pub clip: Vec4,
    /// Screen position (meaningful when `code` is 0).
    pub screen: ScreenVertex,
    /// `screen`'s x and y snapped to the rasterizer's fixed point ([`raster::snap`]).
    pub fixed: [i32; 2],
    /// Clip outcode: which clip planes the vertex is outside of.
    pub code: u8,
}

/// What the shader interpolates at every vertex in every mode, kept small (24 bytes) because a
/// pixel of a dense mesh fetches three of them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Varying {
    /// Where the shadow map looks the vertex up ([`ShadowMap::coords`]); zero without shadows.
    /// An array, not a `Vec4`, so that the struct is not padded to 32 bytes for alignment.
    pub shadow: [f32; 4],
    /// Unshadowed N·L, a multiple of the light's colour (Gouraud only).
    pub diffuse: f32,
    /// Unshadowed specular factor, a multiple of the light's colour (Gouraud only).
    pub specular: f32,
}

/// The world-space surface at a vertex, for the modes that light elsewhere than at vertices
/// (Phong per pixel, flat per face); not computed for Gouraud.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Surface {
    /// World position.
    pub world: Vec3,
    /// World unit normal.
    pub normal: Vec3,
}

/// The three corners' values blended with barycentric weights `w`.
fn mix<T, U>(v: [&T; 3], w: Vec3, f: impl Fn(&T) -> U) -> U
where
    U: std::ops::Mul<f32, Output = U> + std::ops::Add<Output = U>,
{
    f(v[0]) * w.x + f(v[1]) * w.y + f(v[2]) * w.z
}

/// What the shader needs of a rasterized triangle. Aligned to a cache line so that fetching one
/// (a cache miss at almost every triangle change along a row) touches one line, not two.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(align(64))]
pub struct ShadeTri {
    /// Vertex indices (in the rasterized corner order).
    pub v: [u32; 3],
    /// Screen position of corner 0.
    pub origin: [f32; 2],
    /// Barycentric planes: λ1 = b[0]·dx + b[1]·dy, λ2 = b[2]·dx + b[3]·dy from `origin`.
    pub bary: [f32; 4],
    /// 1/w per corner, for perspective-correct interpolation.
    pub inv_w: [f32; 3],
    /// Linear albedo.
    pub albedo: Vec3,
    /// Render item index.
    pub item: u32,
}

/// Shader data only some modes need, kept apart so [`ShadeTri`] stays one cache line.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShadeExtra {
    /// Distance in pixels from each corner to its opposite edge; infinite for edges made by clipping.
    pub altitude: [f32; 3],
    /// Face lighting (N·L, specular factor; multiples of the light's colour) for flat shading.
    pub flat: [f32; 2],
}

/// The output of the stage.
#[derive(Debug, Default)]
pub struct Geometry {
    /// Transformed vertices (clipping appends its new vertices at the end).
    pub vertices: Vec<VertexOut>,
    /// Per vertex, the shader's inputs.
    pub varyings: Vec<Varying>,
    /// Per vertex for Phong and flat shading (empty for Gouraud).
    pub surfaces: Vec<Surface>,
    /// Triangles for the rasterizer, with gaps: each parallel job of 4096 input
    /// triangles owns as many slots and fills the first ones, and the triangles made by
    /// clipping follow. Only the triangles in `bins` are real; `id` is the index and indexes
    /// `shade`.
    pub raster: Vec<RasterTri>,
    /// Triangles for the shader, in the slots of `raster`.
    pub shade: Vec<ShadeTri>,
    /// Per shade triangle, for flat shading and the wireframe only (empty otherwise).
    pub extra: Vec<ShadeExtra>,
    /// How many triangles were set up (the real ones in `raster`).
    pub drawn: usize,
    /// Per band of [`raster::BAND_ROWS`] rows, the indices of the raster triangles touching it
    /// in submission order ([`raster::bin`]'s result, binned as the triangles are set up).
    pub bins: Vec<Vec<u32>>,
    /// Per parallel job, its output before it is appended in order; kept so that a renderer
    /// drawing frame after frame does not allocate (and page-fault in) tens of megabytes anew.
    scratch: Vec<Chunk>,
}

/// What one parallel job of triangles leaves besides the triangles it wrote into its slots.
#[derive(Debug, Default)]
struct Chunk {
    /// Triangles written (the first `count` of the job's slots).
    count: usize,
    clip: Vec<Pending>,
    /// Per band, indices of this job's triangles: binning in the job that sets the triangles
    /// up saves a second pass over them, and bins per job need no lock to merge.
    bins: Vec<Vec<u32>>,
}

/// Per-frame constants of the stage.
pub struct Params<'a> {
    /// World → clip.
    pub view_proj: DMat4,
    /// The light seen from the camera.
    pub lighting: &'a Lighting,
    /// The shadow map, whose lookup coordinates are computed at the vertices.
    pub shadow: Option<&'a ShadowMap>,
    /// Shading mode (decides what is lit where).
    pub shading: Shading,
    /// Viewport.
    pub width: u32,
    /// Viewport.
    pub height: u32,
    /// Whether the wireframe overlay needs the distances to triangle edges.
    pub wireframe: bool,
}

impl Params<'_> {
    /// Whether the shader reads [`ShadeExtra`].
    fn needs_extra(&self) -> bool {
        self.wireframe || self.shading == Shading::Flat
    }

    /// Whether the stage keeps each vertex's [`Surface`].
    fn needs_surface(&self) -> bool {
        self.shading != Shading::Gouraud
    }
}

/// Triangles per parallel job.
const CHUNK: usize = 4096;

/// A triangle that crosses a clip plane: its vertex indices and what the shader needs from it.
#[derive(Debug)]
struct Pending {
    v: [u32; 3],
    albedo: Vec3,
    item: u32,
    flat: [f32; 2],
    outlined: bool,
}

/// Transforms, lights, culls, clips and sets up every triangle of `items`.
pub fn build(items: &[&RenderItem], p: &Params) -> Geometry {
    let mut geo = Geometry::default();
    build_into(items, p, &mut geo);
    geo
}

/// [`build`] into `geo`, reusing its allocations (a renderer drawing frame after frame keeps
/// tens of megabytes of vertices and triangles instead of faulting them in again).
pub fn build_into(items: &[&RenderItem], p: &Params, geo: &mut Geometry) {
    // The per-vertex and per-triangle arrays keep last frame's length until they are resized
    // to this frame's: to about the same length, which writes next to nothing, where clearing
    // and refilling would write every element twice (the filler, then the value).
    let n_vertices = items.iter().map(|i| i.mesh.positions.len()).sum();
    geo.vertices.resize(n_vertices, VertexOut::default());
    geo.varyings.resize(n_vertices, Varying::default());
    geo.surfaces.resize(if p.needs_surface() { n_vertices } else { 0 }, Surface::default());
    transform_vertices(items, p, geo);

    // One parallel pass over the triangles of all items (a pass per item would make every
    // thread wait for the slowest at each item's end, which on a busy machine is often late).
    let mut jobs = Vec::new();
    let mut base = 0u32;
    for (item_index, item) in items.iter().enumerate() {
        for c in 0..item.mesh.triangles.len().div_ceil(CHUNK) {
            jobs.push((item_index, c, base));
        }
        base += item.mesh.positions.len() as u32;
    }
    if geo.scratch.len() < jobs.len() {
        geo.scratch.resize_with(jobs.len(), Chunk::default);
    }
    // Job j writes its triangles straight into slots j·CHUNK.. of the triangle arrays (a job
    // has at most CHUNK): no copy of its output into place afterwards, and its triangles' ids
    // are final as it bins them. The slots a job leaves unused are never binned, so never
    // read. The arrays keep last frame's length, so resizing them writes next to nothing.
    let slots = jobs.len() * CHUNK;
    geo.raster.resize(slots, RasterTri::default());
    geo.shade.resize(slots, ShadeTri::default());
    geo.extra.resize(if p.needs_extra() { slots } else { 0 }, ShadeExtra::default());
    let bands = p.height.div_ceil(raster::BAND_ROWS) as usize;
    let (verts, surfaces) = (&geo.vertices, &geo.surfaces);
    let mut extra_slots: Vec<&mut [ShadeExtra]> = geo.extra.chunks_mut(CHUNK).collect();
    extra_slots.resize_with(jobs.len(), Default::default);
    let outputs = geo.raster.par_chunks_mut(CHUNK).zip(geo.shade.par_chunks_mut(CHUNK)).zip(extra_slots);
    geo.scratch[..jobs.len()].par_iter_mut().zip(jobs.par_iter()).zip(outputs).enumerate().for_each(
        |(j, ((out, &(item_index, c, base)), ((raster_out, shade_out), extra_out)))| {
            out.count = 0;
            out.clip.clear();
            // Cleared, not reallocated: the bins keep last frame's capacity.
            out.bins.resize_with(bands, Vec::new);
            out.bins.iter_mut().for_each(Vec::clear);
            let Some(item) = items.get(item_index) else { return };
            let mirrored = item.mirrored();
            let tris = &item.mesh.triangles;
            let chunk = tris.get(c * CHUNK..((c + 1) * CHUNK).min(tris.len())).unwrap_or_default();
            for (i, tri) in chunk.iter().enumerate() {
                let t = c * CHUNK + i;
                let mut v = tri.map(|k| base + k);
                if mirrored {
                    // A mirroring transform turns counter-clockwise corners clockwise.
                    v.swap(1, 2);
                }
                let Some(vo) = fetch(verts, v) else { continue };
                let codes = vo.map(|x| x.code);
                if codes[0] & codes[1] & codes[2] != 0 {
                    continue;
                }
                if codes[0] | codes[1] | codes[2] != 0 {
                    let (albedo, flat) = (albedo_of(item, t), flat_of(surfaces, v, p));
                    let (item, outlined) = (item_index as u32, item.outlined);
                    out.clip.push(Pending { v, albedo, item, flat, outlined });
                    continue;
                }
                let (fixed, z) = (vo.map(|x| x.fixed), vo.map(|x| x.screen.z));
                let id = (j * CHUNK + out.count) as u32;
                let Some(s) = raster::setup_fixed(fixed, z, Cull::Back, p.width, p.height, None, id) else {
                    continue;
                };
                let (Some(r), Some(sh)) = (raster_out.get_mut(out.count), shade_out.get_mut(out.count)) else {
                    continue;
                };
                let inv_w = vo.map(|x| x.screen.inv_w);
                let (albedo, flat) = (albedo_of(item, t), flat_of(surfaces, v, p));
                let edges = [p.wireframe && item.outlined; 3];
                raster::bin_one(&mut out.bins, &s.tri, id);
                *r = s.tri;
                let (tri, ex) = shade_tri(&s, v, inv_w, edges, albedo, item_index as u32, flat);
                *sh = tri;
                if let Some(e) = extra_out.get_mut(out.count) {
                    *e = ex;
                }
                out.count += 1;
            }
        },
    );
    let results = &mut geo.scratch[..jobs.len()];
    geo.drawn = results.iter().map(|r| r.count).sum();
    merge_bins(results, bands, &mut geo.bins);
    let mut pending = Vec::new();
    for r in results {
        pending.append(&mut r.clip);
    }
    for t in pending {
        clip_and_setup(geo, &t, p);
    }
}

/// Sets `bins` to the jobs' bins in job order (their indices are final); one parallel job per
/// band, into bins kept from the last frame.
fn merge_bins(chunks: &[Chunk], bands: usize, bins: &mut Vec<Vec<u32>>) {
    bins.resize_with(bands, Vec::new);
    bins.truncate(bands);
    bins.par_iter_mut().enumerate().for_each(|(b, out)| {
        out.clear();
        out.reserve(chunks.iter().map(|c| c.bins.get(b).map_or(0, Vec::len)).sum());
        for c in chunks {
            if let Some(bin) = c.bins.get(b) {
                out.extend_from_slice(bin);
            }
        }
    });
}

fn fetch<T>(verts: &[T], v: [u32; 3]) -> Option<[&T; 3]> {
    Some([verts.get(v[0] as usize)?, verts.get(v[1] as usize)?, verts.get(v[2] as usize)?])
}

fn albedo_of(item: &RenderItem, t: usize) -> Vec3 {
    let c = item.color.or_else(|| {
        let k = *item.mesh.triangle_colors.get(t)? as usize;
        item.mesh.palette.get(k).copied()
    });
    c.map(|c| Vec3::new(c[0], c[1], c[2])).unwrap_or(Vec3::splat(0.8))
}

/// Face lighting for flat shading (zero otherwise) of the triangle of vertices `v`.
fn flat_of(surfaces: &[Surface], v: [u32; 3], p: &Params) -> [f32; 2] {
    match (p.shading, fetch(surfaces, v)) {
        (Shading::Flat, Some(s)) => flat_lighting(s.map(|s| s.world), p.lighting),
        _ => [0.0; 2],
    }
}

/// The face's lighting at its centroid with its geometric normal (constant over the face).
fn flat_lighting(w: [Vec3; 3], lighting: &Lighting) -> [f32; 2] {
    let n = (w[1] - w[0]).cross(w[2] - w[0]).normalize_or_zero();
    let (d, s) = lighting.direct_terms((w[0] + w[1] + w[2]) / 3.0, n);
    [d, s]
}

/// Vertices per parallel job of the vertex pass.
const VERTEX_CHUNK: usize = 4096;

/// An item's transforms as the vertex pass uses them.
struct ItemTransform {
    model: Mat4,
    mvp: Mat4,
    normal: Mat3,
}

/// Transforms the vertices of all `items` to clip space and computes what the shader needs of
/// them, into `geo`'s vertex arrays (already sized), in one parallel pass over chunks of every
/// item's vertices.
fn transform_vertices(items: &[&RenderItem], p: &Params, geo: &mut Geometry) {
    let transforms: Vec<ItemTransform> = items
        .iter()
        .map(|item| {
            let model = item.transform.as_mat4();
            let mvp = (p.view_proj * item.transform).as_mat4();
            ItemTransform { model, mvp, normal: Mat3::from_mat4(model).inverse().transpose() }
        })
        .collect();
    let gouraud = p.shading == Shading::Gouraud;
    // Cut the arrays into one disjoint slice per job.
    let mut jobs = Vec::new();
    let (mut vo, mut va) = (&mut geo.vertices[..], &mut geo.varyings[..]);
    let mut su = if p.needs_surface() { Some(&mut geo.surfaces[..]) } else { None };
    for (item_index, item) in items.iter().enumerate() {
        let n = item.mesh.positions.len();
        for start in (0..n).step_by(VERTEX_CHUNK) {
            // The arrays hold every item's vertices, so `k` never exceeds what is left.
            let k = VERTEX_CHUNK.min(n - start).min(vo.len()).min(va.len());
            let (a, rest) = std::mem::take(&mut vo).split_at_mut(k);
            vo = rest;
            let (b, rest) = std::mem::take(&mut va).split_at_mut(k);
            va = rest;
            let c = su.take().map(|s| {
                let (c, rest) = s.split_at_mut(k.min(s.len()));
                su = Some(rest);
                c
            });
            jobs.push((item_index, start, a, b, c));
        }
    }
    jobs.into_par_iter().for_each(|(item_index, start, out, vary, surf)| {
        let (Some(item), Some(m)) = (items.get(item_index), transforms.get(item_index)) else { return };
        let mesh = &item.mesh;
        let end = (start + out.len()).min(mesh.positions.len()).min(mesh.normals.len());
        let (positions, normals) = (&mesh.positions[start.min(end)..end], &mesh.normals[start.min(end)..end]);
        let surface = |pos: Vec3, n: Vec3| Surface {
            world: m.model.transform_point3(pos),
            normal: (m.normal * n).normalize_or_zero(),
        };
        for (((o, vy), pos), n) in out.iter_mut().zip(vary.iter_mut()).zip(positions).zip(normals) {
            let clip = m.mvp * pos.extend(1.0);
            let code = outcode(clip);
            let screen = if code == 0 { raster::to_screen(clip, p.width, p.height) } else { ScreenVertex::default() };
            let fixed = [raster::snap(screen.x), raster::snap(screen.y)];
            *o = VertexOut { clip, screen, fixed, code };
            let s = surface(*pos, *n);
            let (diffuse, specular) = if gouraud { p.lighting.direct_terms(s.world, s.normal) } else { (0.0, 0.0) };
            let shadow = p.shadow.map_or([0.0; 4], |m| m.coords(s.world, s.normal).to_array());
            *vy = Varying { shadow, diffuse, specular };
        }
        if let Some(surf) = surf {
            for ((o, pos), n) in surf.iter_mut().zip(positions).zip(normals) {
                *o = surface(*pos, *n);
            }
        }
    });
}

/// Shader data for a set-up triangle whose input corners are the vertices `v`. Inlined into
/// the triangle loop, which writes the result straight into its slot (no copies through the stack).
#[inline(always)]
fn shade_tri(
    s: &Setup,
    v: [u32; 3],
    inv_w: [f32; 3],
    edge_original: [bool; 3],
    albedo: Vec3,
    item: u32,
    flat: [f32; 2],
) -> (ShadeTri, ShadeExtra) {
    let [p0, p1, p2] = s.snapped;
    let area = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
    let inv = 1.0 / area;
    let bary = [(p2[1] - p0[1]) * inv, (p0[0] - p2[0]) * inv, (p0[1] - p1[1]) * inv, (p1[0] - p0[0]) * inv];
    // Only the wireframe reads altitudes, and only of original edges: without one (every
    // triangle when the wireframe is off) no root and no division at all.
    let altitude = if edge_original.iter().any(|&e| e) {
        let len = |a: [f32; 2], b: [f32; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        let opposite = [len(p1, p2), len(p2, p0), len(p0, p1)];
        [0, 1, 2].map(|k| if edge_original[s.order[k]] { area / opposite[k] } else { f32::INFINITY })
    } else {
        [f32::INFINITY; 3]
    };
    let tri = ShadeTri { v: s.order.map(|k| v[k]), origin: p0, bary, inv_w: s.order.map(|k| inv_w[k]), albedo, item };
    (tri, ShadeExtra { altitude, flat })
}

/// Clips a triangle crossing a plane into a fan of new triangles over new vertices.
fn clip_and_setup(geo: &mut Geometry, t: &Pending, p: &Params) {
    let Some(vo) = fetch(&geo.vertices, t.v) else {
        return;
    };
    let poly: Vec<ClipVertex> = clip_triangle(vo.map(|v| v.clip));
    let (Some(vary), true) = (fetch(&geo.varyings, t.v).map(|v| v.map(|v| *v)), poly.len() >= 3) else {
        return;
    };
    let surf = fetch(&geo.surfaces, t.v).map(|s| s.map(|s| *s));
    let base = geo.vertices.len() as u32;
    for c in &poly {
        let w = c.weights;
        let vr = [&vary[0], &vary[1], &vary[2]];
        geo.vertices.push(VertexOut { clip: c.clip, screen: ScreenVertex::default(), fixed: [0; 2], code: 0 });
        geo.varyings.push(Varying {
            shadow: mix(vr, w, |v| Vec4::from(v.shadow)).to_array(),
            diffuse: mix(vr, w, |v| v.diffuse),
            specular: mix(vr, w, |v| v.specular),
        });
        if let Some(s) = &surf {
            let sr = [&s[0], &s[1], &s[2]];
            let normal = mix(sr, w, |s| s.normal).normalize_or_zero();
            geo.surfaces.push(Surface { world: mix(sr, w, |s| s.world), normal });
        }
    }
    let n = poly.len();
    for i in 1..n - 1 {
        let corners = [0, i, i + 1];
        let clip = corners.map(|k| poly[k].clip);
        let screen = clip.map(|c| raster::to_screen(c, p.width, p.height));
        // Edge opposite corner 0 is polygon edge i; opposite 1 closes the fan; opposite 2 starts it.
        let original =
            [poly[i].edge_original, i + 1 == n - 1 && poly[n - 1].edge_original, i == 1 && poly[0].edge_original]
                .map(|e| e && t.outlined);
        if let Some(s) = raster::setup(screen, Cull::Back, p.width, p.height, None, geo.raster.len() as u32) {
            let v = corners.map(|k| base + k as u32);
            let inv_w = screen.map(|x| x.inv_w);
            raster::bin_one(&mut geo.bins, &s.tri, geo.raster.len() as u32);
            geo.raster.push(s.tri);
            geo.drawn += 1;
            let (tri, extra) = shade_tri(&s, v, inv_w, original, t.albedo, t.item, t.flat);
            geo.shade.push(tri);
            if p.needs_extra() {
                geo.extra.push(extra);
            }
        }
    }
}

/// Clip positions of every vertex of `item` under `view_proj` (for depth-only passes).
pub fn clip_positions(item: &RenderItem, view_proj: &DMat4) -> Vec<Vec4> {
    let mvp: Mat4 = (*view_proj * item.transform).as_mat4();
    item.mesh.positions.par_iter().map(|p| mvp * p.extend(1.0)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shade_triangle_fits_one_cache_line() {
        assert!(std::mem::size_of::<ShadeTri>() <= 64, "{}", std::mem::size_of::<ShadeTri>());
    }

    #[test]
    fn varying_is_small() {
        assert_eq!(std::mem::size_of::<Varying>(), 24);
    }

    /// The geometry of the bench scene seen from `camera_at` at 160×100 (bands of 32 rows: the
    /// last one partial).
    /// Returns how many vertices the items have (clipping adds its own after them).
    fn bench_geometry(camera_at: glam::DVec3, geo: &mut Geometry) -> usize {
        let (items, camera, light) = super::super::bench_scene(3_000).unwrap();
        let camera = crate::scene::Camera { position: camera_at, ..camera };
        let all: Vec<&RenderItem> = items.iter().collect();
        let settings = super::super::Settings::sized(160, 100);
        let view = super::super::view_of(&camera, &all, &settings);
        let lighting = Lighting::new(&light, view.eye, 0.2, 32.0);
        let p = Params {
            view_proj: view.view_proj,
            lighting: &lighting,
            shadow: None,
            shading: Shading::Gouraud,
            width: 160,
            height: 100,
            wireframe: false,
        };
        build_into(&all, &p, geo);
        items.iter().map(|i| i.mesh.positions.len()).sum()
    }

    #[test]
    fn geometry_bins_match_binning_after_setup() {
        let mut geo = Geometry::default();
        // From afar (nothing clipped), then from inside the grid of spheres, where triangles
        // cross the near plane and are clipped after the parallel jobs; the second frame reuses
        // the first one's buffers.
        for (at, clipped) in [(glam::DVec3::new(6.0, 6.0, 9.0), false), (glam::DVec3::new(-2.0, 0.9, -2.0), true)] {
            let n = bench_geometry(at, &mut geo);
            assert_eq!(geo.vertices.len() > n, clipped);
            // The real triangles are the ones binned; binning them after setup, in order,
            // gives the same bins with their own indices.
            let mut real: Vec<u32> = geo.bins.concat();
            real.sort_unstable();
            real.dedup();
            assert_eq!(real.len(), geo.drawn);
            assert!(geo.drawn > 0);
            let tris: Vec<RasterTri> = real.iter().map(|&i| geo.raster[i as usize]).collect();
            assert!(tris.iter().zip(&real).all(|(t, &i)| t.id == i));
            let again: Vec<Vec<u32>> =
                raster::bin(&tris, 100).iter().map(|b| b.iter().map(|&k| real[k as usize]).collect()).collect();
            assert_eq!(geo.bins, again);
        }
    }

    #[test]
    fn mix_interpolates_attributes() {
        let v = [Vec3::ZERO, Vec3::ONE, Vec3::splat(2.0)];
        let m = mix([&v[0], &v[1], &v[2]], Vec3::new(0.5, 0.25, 0.25), |v| *v);
        assert!((m - Vec3::splat(0.75)).length() < 1e-6);
    }
}
