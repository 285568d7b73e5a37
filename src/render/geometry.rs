//! The geometry stage: vertices to clip space (lit at the vertices for Gouraud), triangles
//! culled, clipped where they cross a clip plane, and set up for the rasterizer and the shader.

use glam::{DMat4, Mat3, Mat4, Vec3, Vec4};
use rayon::prelude::*;

use super::clip::{clip_triangle, outcode, ClipVertex};
use super::lighting::Lighting;
use super::raster::{self, Cull, RasterTri, ScreenVertex, Setup};
use super::{RenderItem, Shading};

/// A transformed vertex.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VertexOut {
    /// Clip-space position.
    pub clip: Vec4,
    /// World position.
    pub world: Vec3,
    /// World unit normal.
    pub normal: Vec3,
    /// Unshadowed diffuse irradiance at the vertex (Gouraud only).
    pub diffuse: Vec3,
    /// Unshadowed specular radiance at the vertex (Gouraud only).
    pub specular: Vec3,
    /// Screen position (meaningful when `code` is 0).
    pub screen: ScreenVertex,
    /// Clip outcode: which clip planes the vertex is outside of.
    pub code: u8,
}

impl VertexOut {
    fn blend(v: [&VertexOut; 3], w: Vec3) -> VertexOut {
        let mix3 = |f: fn(&VertexOut) -> Vec3| f(v[0]) * w.x + f(v[1]) * w.y + f(v[2]) * w.z;
        VertexOut {
            clip: v[0].clip * w.x + v[1].clip * w.y + v[2].clip * w.z,
            world: mix3(|v| v.world),
            normal: mix3(|v| v.normal).normalize_or_zero(),
            diffuse: mix3(|v| v.diffuse),
            specular: mix3(|v| v.specular),
            screen: ScreenVertex::default(),
            code: 0,
        }
    }
}

/// What the shader needs of a rasterized triangle. Aligned to a cache line so that fetching one
/// (a cache miss at almost every triangle change along a row) touches one line, not two.
#[derive(Clone, Copy, Debug, PartialEq)]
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadeExtra {
    /// Distance in pixels from each corner to its opposite edge; infinite for edges made by clipping.
    pub altitude: [f32; 3],
    /// Face lighting (diffuse, specular) for flat shading.
    pub flat: [Vec3; 2],
}

/// The output of the stage.
#[derive(Debug, Default)]
pub struct Geometry {
    /// Transformed vertices (clipping appends its new vertices at the end).
    pub vertices: Vec<VertexOut>,
    /// Triangles for the rasterizer; `id` indexes `shade`.
    pub raster: Vec<RasterTri>,
    /// Triangles for the shader.
    pub shade: Vec<ShadeTri>,
    /// Per shade triangle, for flat shading and the wireframe only (empty otherwise).
    pub extra: Vec<ShadeExtra>,
    /// Per parallel job, its output before it is appended in order; kept so that a renderer
    /// drawing frame after frame does not allocate (and page-fault in) tens of megabytes anew.
    scratch: Vec<Chunk>,
}

/// The output of one parallel job of triangles.
#[derive(Debug, Default)]
struct Chunk {
    raster: Vec<RasterTri>,
    shade: Vec<ShadeTri>,
    extra: Vec<ShadeExtra>,
    clip: Vec<Pending>,
}

/// Per-frame constants of the stage.
pub struct Params<'a> {
    /// World → clip.
    pub view_proj: DMat4,
    /// The light seen from the camera.
    pub lighting: &'a Lighting,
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
}

/// Triangles per parallel job.
const CHUNK: usize = 4096;

/// A triangle that crosses a clip plane: its vertex indices and what the shader needs from it.
#[derive(Debug)]
struct Pending {
    v: [u32; 3],
    albedo: Vec3,
    item: u32,
    flat: [Vec3; 2],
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
    geo.vertices.clear();
    geo.raster.clear();
    geo.shade.clear();
    geo.extra.clear();
    let mut pending = Vec::new();
    for (item_index, item) in items.iter().enumerate() {
        let base = geo.vertices.len() as u32;
        transform_vertices(item, p, &mut geo.vertices);
        let mesh = &item.mesh;
        let verts = &geo.vertices;
        let mirrored = item.mirrored();
        let jobs = mesh.triangles.len().div_ceil(CHUNK);
        if geo.scratch.len() < jobs {
            geo.scratch.resize_with(jobs, Chunk::default);
        }
        geo.scratch[..jobs].par_iter_mut().zip(mesh.triangles.par_chunks(CHUNK)).enumerate().for_each(
            |(c, (out, chunk))| {
                out.raster.clear();
                out.shade.clear();
                out.extra.clear();
                out.clip.clear();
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
                        let (albedo, flat) = (albedo_of(item, t), flat_of(vo, p));
                        let (item, outlined) = (item_index as u32, item.outlined);
                        out.clip.push(Pending { v, albedo, item, flat, outlined });
                        continue;
                    }
                    let screen = vo.map(|x| x.screen);
                    if let Some(s) = raster::setup(screen, Cull::Back, p.width, p.height, None, 0) {
                        let inv_w = screen.map(|x| x.inv_w);
                        let (albedo, flat) = (albedo_of(item, t), flat_of(vo, p));
                        let edges = [p.wireframe && item.outlined; 3];
                        out.raster.push(s.tri);
                        let (tri, ex) = shade_tri(&s, v, inv_w, edges, albedo, item_index as u32, flat);
                        out.shade.push(tri);
                        if p.needs_extra() {
                            out.extra.push(ex);
                        }
                    }
                }
            },
        );
        let results = &mut geo.scratch[..jobs];
        let n: usize = results.iter().map(|r| r.raster.len()).sum();
        geo.raster.reserve(n);
        geo.shade.reserve(n);
        for r in results {
            geo.raster.extend_from_slice(&r.raster);
            geo.shade.extend_from_slice(&r.shade);
            geo.extra.extend_from_slice(&r.extra);
            pending.append(&mut r.clip);
        }
    }
    for t in pending {
        clip_and_setup(geo, &t, p);
    }
    for (i, r) in geo.raster.iter_mut().enumerate() {
        r.id = i as u32;
    }
}

fn fetch(verts: &[VertexOut], v: [u32; 3]) -> Option<[&VertexOut; 3]> {
    Some([verts.get(v[0] as usize)?, verts.get(v[1] as usize)?, verts.get(v[2] as usize)?])
}

fn albedo_of(item: &RenderItem, t: usize) -> Vec3 {
    let c = item.color.or_else(|| {
        let k = *item.mesh.triangle_colors.get(t)? as usize;
        item.mesh.palette.get(k).copied()
    });
    c.map(|c| Vec3::new(c[0], c[1], c[2])).unwrap_or(Vec3::splat(0.8))
}

/// Face lighting for flat shading (zero otherwise).
fn flat_of(v: [&VertexOut; 3], p: &Params) -> [Vec3; 2] {
    match p.shading {
        Shading::Flat => flat_lighting(v, p.lighting),
        _ => [Vec3::ZERO; 2],
    }
}

/// The face's lighting at its centroid with its geometric normal (constant over the face).
fn flat_lighting(v: [&VertexOut; 3], lighting: &Lighting) -> [Vec3; 2] {
    let n = (v[1].world - v[0].world).cross(v[2].world - v[0].world).normalize_or_zero();
    let c = (v[0].world + v[1].world + v[2].world) / 3.0;
    let (d, s) = lighting.direct_at(c, n);
    [d, s]
}

fn transform_vertices(item: &RenderItem, p: &Params, out: &mut Vec<VertexOut>) {
    let model = item.transform.as_mat4();
    let mvp = (p.view_proj * item.transform).as_mat4();
    let normal_m = Mat3::from_mat4(model).inverse().transpose();
    let gouraud = p.shading == Shading::Gouraud;
    let mesh = &item.mesh;
    let start = out.len();
    out.resize(start + mesh.positions.len(), VertexOut::default());
    out[start..].par_iter_mut().zip(mesh.positions.par_iter().zip(mesh.normals.par_iter())).for_each(
        |(o, (pos, n))| {
            let world = model.transform_point3(*pos);
            let normal = (normal_m * *n).normalize_or_zero();
            let (diffuse, specular) =
                if gouraud { p.lighting.direct_at(world, normal) } else { (Vec3::ZERO, Vec3::ZERO) };
            let clip = mvp * pos.extend(1.0);
            let code = outcode(clip);
            let screen = if code == 0 { raster::to_screen(clip, p.width, p.height) } else { ScreenVertex::default() };
            *o = VertexOut { clip, world, normal, diffuse, specular, screen, code };
        },
    );
}

/// Shader data for a set-up triangle whose input corners are the vertices `v`.
fn shade_tri(
    s: &Setup,
    v: [u32; 3],
    inv_w: [f32; 3],
    edge_original: [bool; 3],
    albedo: Vec3,
    item: u32,
    flat: [Vec3; 2],
) -> (ShadeTri, ShadeExtra) {
    let [p0, p1, p2] = s.snapped;
    let area = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
    let inv = 1.0 / area;
    let bary = [(p2[1] - p0[1]) * inv, (p0[0] - p2[0]) * inv, (p0[1] - p1[1]) * inv, (p1[0] - p0[0]) * inv];
    let len = |a: [f32; 2], b: [f32; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    let opposite = [len(p1, p2), len(p2, p0), len(p0, p1)];
    let altitude = [0, 1, 2].map(|k| if edge_original[s.order[k]] { area / opposite[k] } else { f32::INFINITY });
    let tri = ShadeTri { v: s.order.map(|k| v[k]), origin: p0, bary, inv_w: s.order.map(|k| inv_w[k]), albedo, item };
    (tri, ShadeExtra { altitude, flat })
}

/// Clips a triangle crossing a plane into a fan of new triangles over new vertices.
fn clip_and_setup(geo: &mut Geometry, t: &Pending, p: &Params) {
    let Some(vo) = fetch(&geo.vertices, t.v) else {
        return;
    };
    let vo = vo.map(|v| *v);
    let poly: Vec<ClipVertex> = clip_triangle(vo.map(|v| v.clip));
    if poly.len() < 3 {
        return;
    }
    let base = geo.vertices.len() as u32;
    for c in &poly {
        geo.vertices.push(VertexOut::blend([&vo[0], &vo[1], &vo[2]], c.weights));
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
        if let Some(s) = raster::setup(screen, Cull::Back, p.width, p.height, None, 0) {
            let v = corners.map(|k| base + k as u32);
            let inv_w = screen.map(|x| x.inv_w);
            geo.raster.push(s.tri);
            let (tri, extra) = shade_tri(&s, v, inv_w, original, t.albedo, t.item, t.flat);
            geo.shade.push(tri);
            if p.needs_extra() {
                geo.extra.push(extra);
            }
        }
    }
}

/// Clip positions of every vertex of `items` under `view_proj` (for depth-only passes).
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
    fn blended_vertex_interpolates_attributes() {
        let v = |x: f32| VertexOut {
            clip: Vec4::new(x, 0.0, 0.5, 1.0),
            world: Vec3::splat(x),
            normal: Vec3::Y,
            ..Default::default()
        };
        let (a, b, c) = (v(0.0), v(1.0), v(2.0));
        let m = VertexOut::blend([&a, &b, &c], Vec3::new(0.5, 0.25, 0.25));
        assert!((m.world - Vec3::splat(0.75)).length() < 1e-6);
        assert!((m.normal - Vec3::Y).length() < 1e-6);
    }
}
