//! The software z-buffer renderer.
//!
//! [`render`] draws [`RenderItem`]s (prepared meshes with a transform) seen by a [`Camera`] under
//! a [`Light`] into a [`Frame`] of sRGB pixels and depths. The pipeline, in f32:
//!
//! 1. **geometry** — vertices to clip space (lit there for Gouraud); triangles outside one clip
//!    plane dropped, those crossing the near/far/guard planes clipped in homogeneous space before
//!    the divide; back faces culled; exact fixed-point setup.
//! 2. **shadow** — the casters' depth from the light (orthographic for a directional light,
//!    perspective or a cube for a point light) with slope-scaled bias.
//! 3. **raster** — triangles binned into bands of rows, bands rasterized in parallel into a
//!    visibility buffer (depth + triangle id), top-left fill rule, strict depth test in
//!    submission order (deterministic for any thread count).
//! 4. **shade** — per pixel: perspective-correct interpolation, 3×3 PCF shadow lookup, Gouraud /
//!    flat / Phong, overlays, sRGB encoding.
//!
//! Vertex normals come from the mesh or from crease-angle smoothing ([`RenderMesh`]).

mod bench;
mod clip;
mod color;
mod error;
mod frame;
mod geometry;
mod ground;
mod lighting;
mod overlay;
mod prepare;
mod raster;
mod scene_view;
mod shade;
mod shadow;

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

use glam::{DMat3, DMat4, DVec3};
use rayon::prelude::*;

use crate::geom::Aabb;
use crate::mesh::{Mesh, MeshError};
use crate::scene::{Camera, Light, Projection};

pub use bench::{bench_frame, bench_scene};
pub use color::{decode_srgb8, encode_srgb8, linear_to_srgb, srgb_to_linear, Rgba};
pub use error::RenderError;
pub use frame::{Frame, RenderStats};
pub use prepare::{RenderMesh, DEFAULT_CREASE_DEG};
pub use scene_view::{render_scene, scene_camera, scene_items};

use geometry::Params;
use lighting::{Eye, Lighting};
use shade::{Px, ShadeParams};
use shadow::ShadowMap;

/// Largest image side in pixels.
pub const MAX_SIDE: u32 = 16384;
/// Largest image in pixels (64 Mpx: 1 GiB of buffers).
pub const MAX_PIXELS: u64 = 1 << 26;
/// Largest shadow map side in texels.
pub const MAX_SHADOW_MAP: u32 = 8192;

/// How surfaces are lit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shading {
    /// Lighting at the vertices, interpolated across triangles.
    #[default]
    Gouraud,
    /// One colour per triangle, lit at its centroid with its face normal.
    Flat,
    /// Lighting per pixel with the interpolated normal.
    Phong,
}

/// Lines drawn over the shaded image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Overlay {
    /// No lines.
    #[default]
    None,
    /// Outlines where an object meets the background or a farther object.
    Silhouette,
    /// The visible triangle edges.
    Wireframe,
}

/// How to render a frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Lighting mode.
    pub shading: Shading,
    /// Whether the light casts shadows (also needs [`Light::shadows`]).
    pub shadows: bool,
    /// Whether to draw a ground plane under the scene (it receives shadows, casts none).
    pub ground_plane: bool,
    /// Line overlay.
    pub overlay: Overlay,
    /// Linear colour of overlay lines.
    pub overlay_color: Rgba,
    /// Linear RGBA background; its alpha becomes the alpha of background pixels.
    pub background: Rgba,
    /// Linear colour of the ground plane.
    pub ground_color: Rgba,
    /// Shadow map side in texels (a cube map uses half this per face).
    pub shadow_map_size: u32,
    /// Specular strength in [0, 1] (0 turns highlights off).
    pub specular: f32,
    /// Blinn–Phong exponent of the highlights (> 0).
    pub shininess: f32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            width: 640,
            height: 480,
            shading: Shading::Gouraud,
            shadows: true,
            ground_plane: true,
            overlay: Overlay::None,
            overlay_color: [0.02, 0.02, 0.02, 1.0],
            background: [0.18, 0.2, 0.24, 1.0],
            ground_color: [0.45, 0.45, 0.42, 1.0],
            shadow_map_size: 1024,
            specular: 0.2,
            shininess: 32.0,
        }
    }
}

impl Settings {
    /// Default settings at `width`×`height`.
    pub fn sized(width: u32, height: u32) -> Settings {
        Settings { width, height, ..Settings::default() }
    }

    /// Checks sizes and numeric ranges.
    pub fn check(&self) -> Result<(), RenderError> {
        let (w, h) = (self.width, self.height);
        if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE || w as u64 * h as u64 > MAX_PIXELS {
            return Err(RenderError::BadSize { width: w, height: h, max: MAX_SIDE, max_pixels: MAX_PIXELS });
        }
        if !(16..=MAX_SHADOW_MAP).contains(&self.shadow_map_size) {
            return Err(RenderError::BadShadowMapSize { size: self.shadow_map_size, max: MAX_SHADOW_MAP });
        }
        if !(0.0..=1.0).contains(&self.specular) {
            return Err(RenderError::BadSetting { name: "specular", value: self.specular as f64 });
        }
        if !(self.shininess > 0.0 && self.shininess.is_finite()) {
            return Err(RenderError::BadSetting { name: "shininess", value: self.shininess as f64 });
        }
        let colors = [
            ("overlay_color", self.overlay_color),
            ("background", self.background),
            ("ground_color", self.ground_color),
        ];
        for (name, c) in colors {
            if let Some(&v) = c.iter().find(|v| !v.is_finite()) {
                return Err(RenderError::BadSetting { name, value: v as f64 });
            }
        }
        Ok(())
    }
}

/// A mesh placed in the world.
#[derive(Clone, Debug)]
pub struct RenderItem {
    /// The prepared mesh (shared: preparing computes normals, so keep it across frames).
    pub mesh: Arc<RenderMesh>,
    /// Object → world transform (affine, invertible).
    pub transform: DMat4,
    /// A colour for the whole item instead of its materials (e.g. a selection highlight).
    pub color: Option<Rgba>,
    /// Whether it casts shadows.
    pub casts_shadow: bool,
    /// Whether the silhouette and wireframe overlays draw it (off for the ground plane).
    pub outlined: bool,
}

impl RenderItem {
    /// Prepares `mesh` (its normals, or crease-angle smoothing) at the identity transform.
    pub fn new(mesh: &Mesh) -> Result<RenderItem, MeshError> {
        Ok(RenderItem::prepared(Arc::new(RenderMesh::new(mesh)?)))
    }

    /// An item of an already prepared mesh at the identity transform.
    pub fn prepared(mesh: Arc<RenderMesh>) -> RenderItem {
        RenderItem { mesh, transform: DMat4::IDENTITY, color: None, casts_shadow: true, outlined: true }
    }

    /// This item moved by `transform`.
    pub fn with_transform(mut self, transform: DMat4) -> RenderItem {
        self.transform = transform;
        self
    }

    /// This item drawn in one colour.
    pub fn with_color(mut self, color: Rgba) -> RenderItem {
        self.color = Some(color);
        self
    }

    /// Whether the transform mirrors (negative determinant), which reverses triangle orientation.
    pub fn mirrored(&self) -> bool {
        DMat3::from_mat4(self.transform).determinant() < 0.0
    }

    /// World-space bounds (of the transformed object-space box).
    pub fn world_bounds(&self) -> Aabb {
        let b = self.mesh.bounds;
        if b.is_empty() {
            return Aabb::EMPTY;
        }
        Aabb::from_points((0..8).map(|i| {
            let c = DVec3::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
                if i & 4 == 0 { b.min.z } else { b.max.z },
            );
            self.transform.transform_point3(c)
        }))
    }
}

/// World bounds of all items.
pub fn items_bounds(items: &[RenderItem]) -> Aabb {
    items.iter().fold(Aabb::EMPTY, |b, i| b.union(i.world_bounds()))
}

fn check_items(items: &[RenderItem]) -> Result<(), RenderError> {
    for (i, item) in items.iter().enumerate() {
        let m = item.transform;
        let det = DMat3::from_mat4(m).determinant();
        if !m.is_finite() || det == 0.0 || !det.is_finite() {
            return Err(RenderError::BadTransform { item: i });
        }
        let mesh = &item.mesh;
        let corners = mesh.triangles.len().saturating_mul(3);
        if corners > i32::MAX as usize || mesh.positions.len() > i32::MAX as usize {
            return Err(RenderError::TooLarge { count: corners });
        }
        let n = mesh.positions.len();
        let broken = mesh.triangles.iter().position(|t| t.iter().any(|&k| k as usize >= n));
        if let Some(t) = broken {
            let index = mesh.triangles[t].iter().copied().find(|&k| k as usize >= n).unwrap_or(0);
            return Err(RenderError::Mesh {
                item: i,
                source: MeshError::IndexOutOfRange { triangle: t, index, vertices: n },
            });
        }
        if mesh.normals.len() != n || mesh.triangle_colors.len() != mesh.triangles.len() {
            return Err(RenderError::InconsistentMesh {
                item: i,
                vertices: n,
                normals: mesh.normals.len(),
                triangles: mesh.triangles.len(),
                colors: mesh.triangle_colors.len(),
            });
        }
    }
    Ok(())
}

/// Everything about the view that the stages share.
struct View {
    view_proj: DMat4,
    near: f64,
    far: f64,
    eye: Eye,
}

fn view_of(camera: &Camera, all: &[&RenderItem], settings: &Settings) -> View {
    let bounds = all.iter().fold(Aabb::EMPTY, |b, i| b.union(i.world_bounds()));
    let (near, far) = camera.clip_range(&bounds);
    let aspect = settings.width as f64 / settings.height as f64;
    let view_proj = camera.projection_matrix(aspect, near, far) * camera.view_matrix();
    let eye = match camera.projection {
        Projection::Perspective { .. } => Eye::At(camera.position.as_vec3()),
        Projection::Orthographic { .. } => Eye::Towards(-camera.forward().as_vec3()),
    };
    View { view_proj, near, far, eye }
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1000.0
}

/// Renders `items` seen by `camera` under `light` (with fresh buffers; see [`Renderer`] to keep
/// them across frames).
pub fn render(items: &[RenderItem], camera: &Camera, light: &Light, settings: &Settings) -> Result<Frame, RenderError> {
    Renderer::new().render(items, camera, light, settings)
}

/// A renderer that keeps its working buffers (transformed vertices, triangle setups, the
/// visibility buffer) from one frame to the next, for callers that draw repeatedly (the editor,
/// benchmarks). The output is identical to [`render`]'s.
///
/// It also keeps the last shadow map with what it was built from (the light, the map size and
/// each caster's mesh and transform) and reuses it while none of these change, as when only the
/// camera moves: the depth pass from the light is then skipped.
#[derive(Debug, Default)]
pub struct Renderer {
    geo: geometry::Geometry,
    vis: Vec<Px>,
    shadow: Option<CachedShadow>,
    /// Colour and depth buffers of a frame handed back with [`Renderer::recycle`].
    spare: Option<(Vec<u8>, Vec<f32>)>,
    /// Shadow maps built by this renderer's frames (not adopted ones, not cache hits).
    shadow_builds: u64,
}

/// A shadow map made ahead of a frame, e.g. on the thread that prepared the items, for
/// [`Renderer::adopt_shadow`]: the next frame of the same casters under the same light then skips
/// the depth pass from the light, so the thread that draws does not pay for it.
#[derive(Debug)]
pub struct PreparedShadow(CachedShadow);

impl PreparedShadow {
    /// The shadow map [`Renderer::render`] would build for `items` under `light` with `settings`'
    /// map size (the casters are the items that cast shadows; the ground plane casts none).
    pub fn build(items: &[RenderItem], light: &Light, settings: &Settings) -> PreparedShadow {
        let casters: Vec<&RenderItem> = items.iter().filter(|i| i.casts_shadow).collect();
        let size = settings.shadow_map_size.clamp(16, MAX_SHADOW_MAP);
        PreparedShadow(CachedShadow::build(&casters, light, size))
    }
}

/// A shadow map and the inputs it was rendered from.
#[derive(Debug)]
struct CachedShadow {
    light: Light,
    size: u32,
    /// The casters' meshes and transforms. Holding the `Arc`s keeps each mesh alive and
    /// unchanged (`Arc::get_mut` fails and `make_mut` copies while we hold a clone), so pointer
    /// equality means the same triangles.
    casters: Vec<(Arc<RenderMesh>, DMat4)>,
    map: Option<ShadowMap>,
}

impl CachedShadow {
    /// The shadow map of `casters` under `light` at `size`² texels, with what it was built from
    /// (no map for a light that fails its check: a frame under it is refused anyway).
    fn build(casters: &[&RenderItem], light: &Light, size: u32) -> CachedShadow {
        CachedShadow {
            light: light.clone(),
            size,
            casters: casters.iter().map(|i| (i.mesh.clone(), i.transform)).collect(),
            map: if light.check().is_ok() { ShadowMap::build(casters, light, size) } else { None },
        }
    }

    fn matches(&self, casters: &[&RenderItem], light: &Light, size: u32) -> bool {
        self.size == size
            && self.light == *light
            && self.casters.len() == casters.len()
            && self
                .casters
                .iter()
                .zip(casters)
                .all(|((mesh, m), item)| Arc::ptr_eq(mesh, &item.mesh) && *m == item.transform)
    }
}

/// The shadow map of `casters`, from `cache` when it was built from the same inputs; `builds`
/// counts the times it was not.
fn cached_shadow<'a>(
    cache: &'a mut Option<CachedShadow>,
    builds: &mut u64,
    casters: &[&RenderItem],
    light: &Light,
    size: u32,
) -> Option<&'a ShadowMap> {
    if !cache.as_ref().is_some_and(|c| c.matches(casters, light, size)) {
        *builds += 1;
        *cache = Some(CachedShadow::build(casters, light, size));
    }
    cache.as_ref().and_then(|c| c.map.as_ref())
}

impl Renderer {
    /// A renderer with empty buffers.
    pub fn new() -> Renderer {
        Renderer::default()
    }

    /// Renders `items` seen by `camera` under `light`.
    pub fn render(
        &mut self,
        items: &[RenderItem],
        camera: &Camera,
        light: &Light,
        settings: &Settings,
    ) -> Result<Frame, RenderError> {
        render_with(self, items, camera, light, settings)
    }

    /// Hands `frame`'s buffers back for the next [`Renderer::render`] to fill, which then
    /// allocates (and page-faults in) no screen-sized buffer of its own; a caller that draws
    /// frame after frame and is done with the previous one's pixels should do this.
    pub fn recycle(&mut self, frame: Frame) {
        self.spare = Some((frame.rgba, frame.depth));
    }

    /// Takes `shadow` as the cached shadow map; a frame whose casters, light and map size are the
    /// ones it was built for uses it instead of building its own.
    pub fn adopt_shadow(&mut self, shadow: PreparedShadow) {
        self.shadow = Some(shadow.0);
    }

    /// How many shadow maps this renderer's frames have built themselves (a frame that reused the
    /// cached or an adopted map builds none).
    pub fn shadow_builds(&self) -> u64 {
        self.shadow_builds
    }
}

/// A buffer of exactly `n` elements, from `spare` when there is one: its old contents stay, as
/// the shader overwrites every pixel.
fn buffer<T: Copy + Default>(spare: Option<Vec<T>>, n: usize) -> Vec<T> {
    match spare {
        Some(v) if v.len() == n => v,
        // `vec!` of zeros asks the allocator for zeroed memory, which the system maps lazily
        // instead of writing every byte.
        _ => vec![T::default(); n],
    }
}

fn render_with(
    buffers: &mut Renderer,
    items: &[RenderItem],
    camera: &Camera,
    light: &Light,
    settings: &Settings,
) -> Result<Frame, RenderError> {
    let start = Instant::now();
    settings.check()?;
    camera.check()?;
    light.check()?;
    check_items(items)?;
    let (w, h) = (settings.width, settings.height);
    let ground =
        if settings.ground_plane { ground::ground_item(&items_bounds(items), settings.ground_color) } else { None };
    let all: Vec<&RenderItem> = items.iter().chain(ground.as_ref()).collect();
    let view = view_of(camera, &all, settings);
    let lighting = Lighting::new(light, view.eye, settings.specular, settings.shininess);
    let mut stats =
        RenderStats { triangles_in: all.iter().map(|i| i.mesh.triangles.len()).sum(), ..RenderStats::default() };

    let t = Instant::now();
    let shadow = if settings.shadows && light.casts_shadows() {
        let casters: Vec<&RenderItem> = all.iter().copied().filter(|i| i.casts_shadow).collect();
        cached_shadow(&mut buffers.shadow, &mut buffers.shadow_builds, &casters, light, settings.shadow_map_size)
    } else {
        None
    };
    stats.shadow_ms = ms(t);

    let t = Instant::now();
    let params = Params {
        view_proj: view.view_proj,
        lighting: &lighting,
        shadow,
        shading: settings.shading,
        width: w,
        height: h,
        wireframe: settings.overlay == Overlay::Wireframe,
    };
    geometry::build_into(&all, &params, &mut buffers.geo);
    let geo = &buffers.geo;
    stats.triangles_drawn = geo.drawn;
    stats.geometry_ms = ms(t);

    // The geometry stage bins its triangles as it sets them up (its time includes binning).
    let bins = &geo.bins;
    let (near, far) = (view.near as f32, view.far as f32);
    let depth_map = match camera.projection {
        Projection::Perspective { .. } => shade::DepthMap::Perspective { near, far },
        Projection::Orthographic { .. } => shade::DepthMap::Orthographic { near, far },
    };
    let sp = ShadeParams {
        geo,
        lighting: &lighting,
        shadow,
        shading: settings.shading,
        background: settings.background,
        wireframe: shade::wire(settings.overlay, settings.overlay_color),
        depth_map,
        width: w,
    };
    let t = Instant::now();
    let vis = &mut buffers.vis;
    // Bands reset their own part of the visibility buffer, in parallel; the shader writes every
    // pixel of `rgba` and `depth`, so they start as zeroed (lazily mapped) memory or a recycled
    // frame's buffers, unfilled.
    vis.resize(w as usize * h as usize, Px::EMPTY);
    let (spare_rgba, spare_depth) = buffers.spare.take().unzip();
    let mut rgba = buffer(spare_rgba, w as usize * h as usize * 4);
    let mut depth = buffer(spare_depth, w as usize * h as usize);
    let band_px = (raster::BAND_ROWS * w) as usize;
    // Each band is shaded right after it is rasterized, while its visibility entries are still
    // in cache; the CPU time of both halves is summed to split the stage times in the stats.
    let (raster_ns, shade_ns) = (AtomicU64::new(0), AtomicU64::new(0));
    vis.par_chunks_mut(band_px)
        .zip(rgba.par_chunks_mut(band_px * 4))
        .zip(depth.par_chunks_mut(band_px))
        .enumerate()
        .for_each(|(b, ((band, rgba), depth))| {
            let t = Instant::now();
            let y0 = b as u32 * raster::BAND_ROWS;
            let rows = raster::BAND_ROWS.min(h - y0);
            band.fill(Px::EMPTY);
            if let Some(bin) = bins.get(b) {
                raster::raster_band(&geo.raster, bin, y0, rows, w, |i, z, id| {
                    if let Some(px) = band.get_mut(i) {
                        if z < px.z {
                            *px = Px { z, id };
                        }
                    }
                });
            }
            let mid = Instant::now();
            shade::shade_band(&sp, y0, band, rgba, depth);
            raster_ns.fetch_add((mid - t).as_nanos() as u64, Ordering::Relaxed);
            shade_ns.fetch_add(mid.elapsed().as_nanos() as u64, Ordering::Relaxed);
        });
    let bands_ms = ms(t);
    let (r, s) = (raster_ns.into_inner() as f64, shade_ns.into_inner() as f64);
    let raster_share = if r + s > 0.0 { r / (r + s) } else { 0.5 };
    stats.raster_ms = bands_ms * raster_share;
    let t = Instant::now();
    if settings.overlay == Overlay::Silhouette {
        // Items without outlines count as background, so objects are outlined against them.
        let outlined = |item: u32| all.get(item as usize).is_some_and(|i| i.outlined);
        let item_of: Vec<u32> = vis
            .par_iter()
            .map(|p| {
                geo.shade.get(p.id as usize).map_or(u32::MAX, |t| if outlined(t.item) { t.item } else { u32::MAX })
            })
            .collect();
        overlay::silhouette(&item_of, &depth, w, h, settings.overlay_color, &mut rgba);
    }
    stats.shade_ms = bands_ms * (1.0 - raster_share) + ms(t);
    stats.frame_ms = ms(start);
    Ok(Frame { width: w, height: h, rgba, depth, stats })
}

/// Counts per pixel how many triangle fragments cover it, without a depth test (an overdraw
/// view; back faces are culled and the ground plane is included as in [`render`]).
pub fn overdraw(items: &[RenderItem], camera: &Camera, settings: &Settings) -> Result<Vec<u32>, RenderError> {
    settings.check()?;
    camera.check()?;
    check_items(items)?;
    let (w, h) = (settings.width, settings.height);
    let ground =
        if settings.ground_plane { ground::ground_item(&items_bounds(items), settings.ground_color) } else { None };
    let all: Vec<&RenderItem> = items.iter().chain(ground.as_ref()).collect();
    let view = view_of(camera, &all, settings);
    let lighting = Lighting::new(&Light::ambient(1.0), view.eye, 0.0, 1.0);
    let params = Params {
        view_proj: view.view_proj,
        lighting: &lighting,
        shadow: None,
        shading: Shading::Flat,
        width: w,
        height: h,
        wireframe: false,
    };
    let geo = geometry::build(&all, &params);
    let bins = &geo.bins;
    let mut counts = vec![0u32; w as usize * h as usize];
    raster::for_each_band(&mut counts, w, h, |b, y0, rows, band| {
        if let Some(bin) = bins.get(b) {
            raster::raster_band(&geo.raster, bin, y0, rows, w, |i, _, _| band[i] += 1);
        }
    });
    Ok(counts)
}
