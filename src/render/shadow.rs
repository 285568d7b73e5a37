//! The shadow z-buffer: depth of the casters seen from the light, then a 3×3 percentage-closer
//! lookup per shaded point.
//!
//! A directional light gets an orthographic map fitted to the casters' bounding sphere; a point
//! light outside that sphere gets one perspective map whose cone just holds it, and a point light
//! inside gets a cube of six 90° maps. Casters are drawn with a slope-scaled depth
//! bias (constant + 1.75 × (|∂z/∂x| + |∂z/∂y|) per texel), enough for the 3×3 kernel's reach of
//! 1.5 texels on each axis, so lit faces do not shadow themselves (acne). Points outside the map are lit: no
//! caster can be there.

use glam::dcamera::rh::proj::directx;
use glam::dcamera::rh::view::look_at_mat4;
use glam::{BVec4A, DMat4, DVec3, DVec4, Mat4, Vec3, Vec4};
use rayon::prelude::*;

use super::clip::{clip_triangle, outcode};
use super::geometry::clip_positions;
use super::raster::{self, Cull, DepthBias, RasterTri};
use super::RenderItem;
use crate::geom::Aabb;
use crate::scene::{Light, LightKind};

/// Bias of caster depths, in [0, 1] depth units and texel slopes.
const BIAS: DepthBias = DepthBias { constant: 1.0 / 8192.0, slope: 2.0, max: 0.02 };
/// Receiver offset along its normal, in texels.
const NORMAL_OFFSET: f32 = 1.0;
/// `k / 9` for k lit taps of the 3×3 kernel (a table lookup instead of a division per pixel).
const PCF_FRACTION: [f32; 10] =
    [0.0, 1.0 / 9.0, 2.0 / 9.0, 3.0 / 9.0, 4.0 / 9.0, 5.0 / 9.0, 6.0 / 9.0, 7.0 / 9.0, 8.0 / 9.0, 1.0];
/// Triangles per parallel setup job.
const CHUNK: usize = 4096;

/// One depth map with its world → light clip transform.
#[derive(Clone, Debug)]
struct ShadowView {
    /// World → light clip space, then to texel units: the product of a point `p` is
    /// (u·w, v·w, z, w) for texel coordinates (u, v) (y down) and depth z/w, so a lookup
    /// divides by w (not even that for an orthographic map) and needs no viewport mapping.
    texel_proj: Mat4,
    size: u32,
    depth: TiledDepth,
    /// World size of one texel: constant for an orthographic map, proportional to the distance
    /// from the light for a perspective one.
    texel: TexelSize,
    /// Whether `texel` is constant: the map is orthographic and its lookups divide by no w.
    orthographic: bool,
}

/// World size of a texel at a point.
#[derive(Clone, Copy, Debug)]
enum TexelSize {
    Constant(f32),
    PerDistance { origin: Vec3, per_unit: f32 },
}

/// Texels per side of one tile of the stored map: 4×4 f32 is one 64-byte cache line.
const TILE: usize = 4;

/// A depth map stored in 4×4 tiles, so that the 3×3 kernel of a lookup touches two cache lines
/// on average instead of three or four, and a screen row that crosses the map diagonally
/// reuses the lines of its neighbours (row-major storage puts every texel row on its own line).
///
/// Per tile it also keeps the nearest and farthest depth of the tile and its eight neighbours:
/// every texel of a kernel centred in the tile is among them, so a receiver nearer than the
/// nearest is fully lit and one beyond the farthest fully shadowed, exactly as the nine
/// compares would say, from one load of a small table (a 1024² map has a 512 KiB table, which
/// stays in cache where the map does not). Only pixels near a shadow's edge or on a caster's
/// own sloping surface read the nine texels.
#[derive(Clone, Debug)]
struct TiledDepth {
    /// Tiles per row.
    tiles_x: usize,
    texels: Vec<f32>,
    /// Per tile, (nearest, farthest) depth over it and its neighbours.
    bounds: Vec<[f32; 2]>,
}

impl TiledDepth {
    /// A `size`² map (padded with infinitely far texels) whose bands of [`raster::BAND_ROWS`]
    /// rows `fill(band, first row, rows, band texels, tiles per row)` writes in parallel, at
    /// [`TiledDepth::row_base`] of the row within the band plus [`TiledDepth::column`].
    fn from_bands<F>(size: usize, fill: F) -> TiledDepth
    where
        F: Fn(usize, u32, u32, &mut [f32], usize) + Sync,
    {
        let tiles_x = size.div_ceil(TILE);
        let mut texels = vec![f32::INFINITY; tiles_x * tiles_x * TILE * TILE];
        // A band is a whole number of tile rows, so its texels are one contiguous run.
        const { assert!((raster::BAND_ROWS as usize).is_multiple_of(TILE)) };
        let band_rows = raster::BAND_ROWS as usize;
        texels.par_chunks_mut((band_rows * tiles_x * TILE).max(1)).enumerate().for_each(|(b, out)| {
            let y0 = b * band_rows;
            let rows = band_rows.min(size.saturating_sub(y0));
            if rows > 0 {
                fill(b, y0 as u32, rows as u32, out, tiles_x);
            }
        });
        let bounds = tile_bounds(&texels, tiles_x);
        TiledDepth { tiles_x, texels, bounds }
    }

    /// Offset of texel row `y`'s first texel; add [`TiledDepth::column`] for a texel.
    #[inline]
    fn row_base(tiles_x: usize, y: usize) -> usize {
        ((y / TILE) * tiles_x) * TILE * TILE + (y % TILE) * TILE
    }

    /// Offset of column `x` within a row.
    #[inline]
    fn column(x: usize) -> usize {
        (x / TILE) * TILE * TILE + x % TILE
    }

    /// The texel at (`x`, `y`) (infinitely far outside the map).
    #[inline]
    fn at(&self, x: usize, y: usize) -> f32 {
        self.texels.get(Self::row_base(self.tiles_x, y) + Self::column(x)).copied().unwrap_or(f32::INFINITY)
    }
}

/// Per tile of `texels` (`tiles_x`² tiles of [`TILE`]² texels), the nearest and farthest depth
/// over the tile and its (up to) eight neighbours.
fn tile_bounds(texels: &[f32], tiles_x: usize) -> Vec<[f32; 2]> {
    let per_tile = TILE * TILE;
    let own: Vec<[f32; 2]> = texels
        .par_chunks(per_tile)
        .map(|t| t.iter().fold([f32::INFINITY, f32::NEG_INFINITY], |[lo, hi], &d| [lo.min(d), hi.max(d)]))
        .collect();
    let mut out = vec![[f32::INFINITY, f32::NEG_INFINITY]; own.len()];
    out.par_chunks_mut(tiles_x.max(1)).enumerate().for_each(|(ty, row)| {
        for (tx, o) in row.iter_mut().enumerate() {
            for ny in ty.saturating_sub(1)..(ty + 2).min(tiles_x) {
                for nx in tx.saturating_sub(1)..(tx + 2).min(tiles_x) {
                    if let Some(&[lo, hi]) = own.get(ny * tiles_x + nx) {
                        *o = [o[0].min(lo), o[1].max(hi)];
                    }
                }
            }
        }
    });
    out
}

/// The depth maps of one light.
#[derive(Clone, Debug)]
pub struct ShadowMap {
    views: Vec<ShadowView>,
    /// For a cube map, the light position (faces are chosen by the major axis from it).
    cube_center: Option<Vec3>,
}

/// Faces of a cube map: (look direction, up).
const CUBE_FACES: [(DVec3, DVec3); 6] = [
    (DVec3::X, DVec3::NEG_Y),
    (DVec3::NEG_X, DVec3::NEG_Y),
    (DVec3::Y, DVec3::Z),
    (DVec3::NEG_Y, DVec3::NEG_Z),
    (DVec3::Z, DVec3::NEG_Y),
    (DVec3::NEG_Z, DVec3::NEG_Y),
];

impl ShadowMap {
    /// Renders the depth of `casters` from `light` into maps of `size`² texels; `None` when the
    /// light casts no shadows or nothing casts. Closed meshes draw only their faces turned
    /// towards the light (half the work); open ones draw both sides.
    pub fn build(casters: &[&RenderItem], light: &Light, size: u32) -> Option<ShadowMap> {
        let bounds = casters.iter().fold(Aabb::EMPTY, |b, i| b.union(i.world_bounds()));
        if bounds.is_empty() || !light.casts_shadows() {
            return None;
        }
        let center = bounds.center();
        let radius = (bounds.size().length() * 0.5).max(1e-9);
        let (matrices, cube_center, size) = match light.kind {
            LightKind::Ambient => return None,
            LightKind::Directional { direction } => {
                let m = directional_matrix(direction.normalize_or_zero(), center, radius);
                let texel = TexelSize::Constant((2.0 * radius * 1.01 / size as f64) as f32);
                (vec![(m, texel)], None, size)
            }
            LightKind::Point { position } => {
                let d = (center - position).length();
                let origin = position.as_vec3();
                if d > radius * 1.05 {
                    let (m, tan_half) = spot_matrix(position, center, radius, d);
                    let texel = TexelSize::PerDistance { origin, per_unit: (2.0 * tan_half / size as f64) as f32 };
                    (vec![(m, texel)], None, size)
                } else {
                    let far = d + radius * 1.05;
                    let near = (far * 1e-4).max(1e-9);
                    let proj = directx::perspective(std::f64::consts::FRAC_PI_2, 1.0, near, far);
                    let face_size = (size / 2).max(16);
                    let texel = TexelSize::PerDistance { origin, per_unit: 2.0 / face_size as f32 };
                    let faces = CUBE_FACES
                        .iter()
                        .map(|(dir, up)| (proj * look_at_mat4(position, position + *dir, *up), texel))
                        .collect();
                    (faces, Some(origin), face_size)
                }
            }
        };
        let views = matrices.into_iter().map(|(m, texel)| render_view(casters, m, size, texel)).collect();
        Some(ShadowMap { views, cube_center })
    }

    /// Fraction of the 3×3 kernel around `p` (world space, normal `n` of at most unit length) that the light
    /// reaches, in [0, 1]. The point is looked up one texel out along its normal: across a
    /// crease the neighbouring face's depth can fall faster than its own slope bias covers, and
    /// the offset keeps such grazing receivers clear of it.
    /// (The renderer splits this in two: [`ShadowMap::coords`] per vertex, [`ShadowMap::lit_at`]
    /// per pixel.)
    #[cfg(test)]
    pub fn lit(&self, p: Vec3, n: Vec3) -> f32 {
        self.lit_at(self.coords(p, n))
    }

    /// Where [`ShadowMap::lit`] looks `p` up, as a homogeneous point that may be interpolated
    /// linearly across a triangle: the light clip position of the normal-offset point for a
    /// single map, the offset point itself (w = 1) for a cube, whose face is picked per pixel.
    /// The renderer computes it once per vertex, so a pixel pays no matrix product.
    #[inline]
    pub fn coords(&self, p: Vec3, n: Vec3) -> Vec4 {
        let Some(view) = self.views.first() else { return Vec4::ZERO };
        // Every face of a cube has the same texel size at a distance, so the offset does not
        // depend on the face.
        let texel = match view.texel {
            TexelSize::Constant(t) => t,
            TexelSize::PerDistance { origin, per_unit } => (p - origin).length() * per_unit,
        };
        let p = p + n * (NORMAL_OFFSET * texel);
        match self.cube_center {
            None => view.texel_proj * p.extend(1.0),
            Some(_) => p.extend(1.0),
        }
    }

    /// [`ShadowMap::lit`] at coordinates from [`ShadowMap::coords`] (or a linear blend of them).
    #[inline]
    pub fn lit_at(&self, c: Vec4) -> f32 {
        match self.cube_center {
            None => self.views.first().map_or(1.0, |v| v.lit_texel(c)),
            Some(center) => {
                let p = c.truncate();
                self.views.get(cube_face(p - center)).map_or(1.0, |v| v.lit_texel(v.texel_proj * p.extend(1.0)))
            }
        }
    }
}

/// Four lookup coordinates as [`ShadowMap::coords`] gives them, one vector per component
/// (lane k of each is point k).
#[derive(Clone, Copy, Debug)]
pub struct Coords4 {
    /// The x (u·w) of the four points.
    pub x: Vec4,
    /// The y (v·w) of the four points.
    pub y: Vec4,
    /// The z of the four points.
    pub z: Vec4,
    /// The w of the four points.
    pub w: Vec4,
}

impl Coords4 {
    /// Point `k`.
    #[inline(always)]
    fn lane(&self, k: usize) -> Vec4 {
        Vec4::new(self.x[k], self.y[k], self.z[k], self.w[k])
    }
}

impl ShadowMap {
    /// [`ShadowMap::lit_at`] of the four points `c` where `need` is set (1 elsewhere), the same
    /// values lane by lane. A single orthographic map (a directional light's) does the range
    /// checks, the tile index and the tile-bounds compares for all four at once, leaving only the
    /// loads and the rare nine-tap kernels per point; other maps look each point up in turn.
    #[inline]
    pub fn lit_at4(&self, c: &Coords4, need: BVec4A) -> Vec4 {
        match (self.views.first(), self.cube_center) {
            (Some(view), None) if view.orthographic => view.lit_texel4(c, need),
            _ => {
                let lane = |k: usize| if need.test(k) { self.lit_at(c.lane(k)) } else { 1.0 };
                Vec4::new(lane(0), lane(1), lane(2), lane(3))
            }
        }
    }
}

impl ShadowView {
    /// [`ShadowView::lit_texel`] of four points of an orthographic view (see
    /// [`ShadowMap::lit_at4`]).
    #[inline(always)]
    fn lit_texel4(&self, c: &Coords4, need: BVec4A) -> Vec4 {
        let splat = Vec4::splat;
        // `min` with 1 as the second operand sends NaN to 1, as `f32::min` does.
        let z = c.z.min(Vec4::ONE);
        let skip = c.w.cmple(Vec4::ZERO) | z.cmplt(Vec4::ZERO) | !need;
        let (u, v) = (c.x, c.y);
        let inner = splat(self.size as f32 - 1.0);
        let inside = u.cmpge(Vec4::ONE) & v.cmpge(Vec4::ONE) & u.cmplt(inner) & v.cmplt(inner);
        // Kernels that reach past the map's edge (rare) take the per-point path; points farther
        // out are lit (no caster there).
        let (lo, hi) = (splat(-1.0), splat(self.size as f32 + 1.0));
        let near_map = u.cmpge(lo) & v.cmpge(lo) & u.cmplt(hi) & v.cmplt(hi);
        let fast = (inside & !skip).bitmask();
        let edge = (!inside & near_map & !skip).bitmask();
        let map = &self.depth;
        // The tile of (u, v) in [1, size − 1): floor(u / 4) = floor(floor(u) / 4), and the index
        // (below 2^22 for maps up to 8192²) is exact in f32 and read from the mantissa after
        // adding 2^23, as the sRGB encoder does.
        let (tx, ty) = ((u * 0.25).floor(), (v * 0.25).floor());
        let index = (ty * splat(map.tiles_x as f32) + tx + splat(8_388_608.0)).to_array();
        // Lanes not settled by the bounds get (+∞, +∞): fully lit, overwritten below if looked up.
        let mut near = [f32::INFINITY; 4];
        let mut far = [f32::INFINITY; 4];
        for k in 0..4 {
            if fast >> k & 1 != 0 {
                let i = index[k].to_bits() as usize & 0x7f_ffff;
                // A missing tile (never, for coordinates inside) decides nothing: the taps run.
                let [n, f] = map.bounds.get(i).copied().unwrap_or([f32::NEG_INFINITY, f32::INFINITY]);
                (near[k], far[k]) = (n, f);
            }
        }
        let (near, far) = (Vec4::from(near), Vec4::from(far));
        let lit = z.cmple(near);
        let dark = z.cmpgt(far);
        let mut out = Vec4::select(lit, Vec4::ONE, Vec4::ZERO).to_array();
        let undecided = !(lit | dark);
        let taps = undecided.bitmask() & fast;
        if taps | edge != 0 {
            for (k, o) in out.iter_mut().enumerate() {
                if taps >> k & 1 != 0 {
                    *o = self.taps_inside(u[k] as u32 as usize, v[k] as u32 as usize, z[k]);
                } else if edge >> k & 1 != 0 {
                    *o = self.lit_texel(c.lane(k));
                }
            }
        }
        Vec4::from(out)
    }

    /// The lit fraction of the 3×3 kernel at `c` = (u·w, v·w, z, w) in this view's texel space.
    ///
    /// The usual case, a kernel inside the map, is tested first and then settled by the tile
    /// bounds ([`TiledDepth::bounds`]) or the nine taps with no further range checks; a kernel
    /// reaching past the map's edge goes the slow way.
    #[inline(always)]
    fn lit_texel(&self, c: Vec4) -> f32 {
        if c.w <= 0.0 {
            return 1.0;
        }
        // An orthographic map has w = 1 (up to the rounding of interpolation): skip the division.
        let inv = if self.orthographic { 1.0 } else { 1.0 / c.w };
        let z = (c.z * inv).min(1.0);
        if z < 0.0 {
            return 1.0;
        }
        let (u, v) = (c.x * inv, c.y * inv);
        let inner = self.size as f32 - 1.0;
        if u >= 1.0 && v >= 1.0 && u < inner && v < inner {
            // Through u32 (u, v < size ≤ 8192): shorter than a saturating cast to 64 bits.
            let (x, y) = (u as u32 as usize, v as u32 as usize);
            let map = &self.depth;
            if let Some(&[near, far]) = map.bounds.get((y / TILE) * map.tiles_x + x / TILE) {
                if z <= near {
                    return 1.0;
                }
                if z > far {
                    return 0.0;
                }
            }
            return self.taps_inside(x, y, z);
        }
        let s = self.size as f32;
        if !(u >= -1.0 && v >= -1.0 && u < s + 1.0 && v < s + 1.0) {
            return 1.0;
        }
        self.taps_at_edge(u, v, z)
    }

    /// 1 or 0 when the tile bounds show that every texel of the kernel around texel coordinates
    /// (`u`, `v`) is at least (or less than) `z` away; `None` when they cannot tell or the kernel
    /// reaches past the map's edge. (What [`ShadowView::lit_texel`] decides inline.)
    #[cfg(test)]
    fn uniform_kernel(&self, u: f32, v: f32, z: f32) -> Option<f32> {
        let s = self.size as f32;
        if !(u >= 1.0 && v >= 1.0 && u < s - 1.0 && v < s - 1.0) {
            return None;
        }
        let (x, y) = (u as u32 as usize, v as u32 as usize);
        let map = &self.depth;
        let &[near, far] = map.bounds.get((y / TILE) * map.tiles_x + x / TILE)?;
        if z <= near {
            Some(1.0)
        } else if z > far {
            Some(0.0)
        } else {
            None
        }
    }

    /// The lit fraction of the 3×3 texels around texel coordinates (`u`, `v`) for depth `z`
    /// (texels outside the map are infinitely far), in [-1, size + 1): the nine texels read
    /// one by one, a reference for the lookups' shortcuts.
    #[cfg(test)]
    fn taps(&self, u: f32, v: f32, z: f32) -> f32 {
        let (u, v, n) = (u.floor() as i64, v.floor() as i64, self.size as i64);
        let mut lit = 0;
        for ty in v - 1..=v + 1 {
            for tx in u - 1..=u + 1 {
                let inside = tx >= 0 && ty >= 0 && tx < n && ty < n;
                let stored = if inside { self.depth.at(tx as usize, ty as usize) } else { f32::INFINITY };
                lit += usize::from(z <= stored);
            }
        }
        PCF_FRACTION[lit]
    }

    /// The lit fraction of the 3×3 texels around texel (`x`, `y`), whose kernel lies inside the
    /// map. Kept out of line: the shader inlines the cheap checks before it and calls this for
    /// a minority of pixels.
    #[inline(never)]
    fn taps_inside(&self, x: usize, y: usize, z: f32) -> f32 {
        let map = &self.depth;
        let mut lit = 0u32;
        // The three columns' offsets within a tile row serve all three rows.
        let cols = [TiledDepth::column(x.wrapping_sub(1)), TiledDepth::column(x), TiledDepth::column(x + 1)];
        for ty in [y.wrapping_sub(1), y, y + 1] {
            let base = TiledDepth::row_base(map.tiles_x, ty);
            for c in cols {
                lit += u32::from(z <= map.texels.get(base.wrapping_add(c)).copied().unwrap_or(f32::INFINITY));
            }
        }
        PCF_FRACTION.get(lit as usize).copied().unwrap_or(1.0)
    }

    /// [`ShadowView::taps_inside`] for a kernel that may reach past the map's edge, at texel
    /// coordinates (`u`, `v`) in [-1, size + 1).
    #[inline(never)]
    fn taps_at_edge(&self, u: f32, v: f32, z: f32) -> f32 {
        let mut lit = 0u32;
        let map = &self.depth;
        // Truncating u + 1 ≥ 0 is its floor plus one (and avoids a libm call per pixel).
        let (u, v, n) = ((u + 1.0) as i64 - 1, (v + 1.0) as i64 - 1, self.size as i64);
        for ty in v - 1..=v + 1 {
            for tx in u - 1..=u + 1 {
                let inside = tx >= 0 && ty >= 0 && tx < n && ty < n;
                let stored = if inside { map.at(tx as usize, ty as usize) } else { f32::INFINITY };
                lit += u32::from(z <= stored);
            }
        }
        PCF_FRACTION.get(lit as usize).copied().unwrap_or(1.0)
    }
}

/// Light clip space → (u·w, v·w, z, w) with texel coordinates u = (x/w·½ + ½)·size and
/// v = (½ − y/w·½)·size (rows down), as [`ShadowView::texel_proj`] folds it in.
fn clip_to_texel(size: u32) -> DMat4 {
    let h = size as f64 * 0.5;
    DMat4::from_cols(DVec4::new(h, 0.0, 0.0, 0.0), DVec4::new(0.0, -h, 0.0, 0.0), DVec4::Z, DVec4::new(h, h, 0.0, 1.0))
}

/// Which cube face sees direction `d` (major axis).
fn cube_face(d: Vec3) -> usize {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 {
            0
        } else {
            1
        }
    } else if a.y >= a.z {
        if d.y >= 0.0 {
            2
        } else {
            3
        }
    } else if d.z >= 0.0 {
        4
    } else {
        5
    }
}

fn any_up(dir: DVec3) -> DVec3 {
    if dir.y.abs() > 0.99 {
        DVec3::Z
    } else {
        DVec3::Y
    }
}

/// Orthographic light transform holding the sphere (`center`, `radius`), rays along `dir`.
fn directional_matrix(dir: DVec3, center: DVec3, radius: f64) -> DMat4 {
    let dir = if dir == DVec3::ZERO { DVec3::NEG_Y } else { dir };
    let eye = center - dir * (radius * 2.0);
    let view = look_at_mat4(eye, center, any_up(dir));
    let r = radius * 1.01;
    directx::orthographic(-r, r, -r, r, radius * 0.99, radius * 3.01) * view
}

/// Perspective light transform from `pos` whose cone holds the sphere at distance `d`, and the
/// tangent of its half angle.
fn spot_matrix(pos: DVec3, center: DVec3, radius: f64, d: f64) -> (DMat4, f64) {
    let dir = (center - pos) / d;
    let half = (radius / d).clamp(-1.0, 1.0).asin() * 1.02;
    let fov = (2.0 * half).min(170f64.to_radians());
    let near = ((d - radius) * 0.98).max(d * 1e-3);
    let far = d + radius * 1.02;
    (directx::perspective(fov, 1.0, near, far) * look_at_mat4(pos, center, any_up(dir)), (fov * 0.5).tan())
}

/// The depth of `casters` under `view_proj` into a `size`² map.
fn render_view(casters: &[&RenderItem], view_proj: DMat4, size: u32, texel: TexelSize) -> ShadowView {
    // One parallel pass over all casters' vertices, one over all their triangles: passes per
    // caster would make every thread wait for the slowest at each caster's end.
    let clips: Vec<Vec<DepthVertex>> = casters
        .par_iter()
        .map(|item| clip_positions(item, &view_proj).into_iter().map(|c| DepthVertex::new(c, size)).collect())
        .collect();
    let jobs: Vec<(usize, usize)> = casters
        .iter()
        .enumerate()
        .flat_map(|(i, item)| (0..item.mesh.triangles.len().div_ceil(CHUNK)).map(move |c| (i, c)))
        .collect();
    let tris: Vec<RasterTri> = jobs
        .par_iter()
        .flat_map_iter(|&(i, c)| {
            let mut out = Vec::new();
            if let (Some(item), Some(clip)) = (casters.get(i), clips.get(i)) {
                let (cull, mirrored) = (if item.mesh.closed { Cull::Back } else { Cull::None }, item.mirrored());
                let all = &item.mesh.triangles;
                let chunk = all.get(c * CHUNK..((c + 1) * CHUNK).min(all.len())).unwrap_or_default();
                out.reserve(chunk.len());
                for tri in chunk {
                    let (Some(&a), Some(&b), Some(&c)) =
                        (clip.get(tri[0] as usize), clip.get(tri[1] as usize), clip.get(tri[2] as usize))
                    else {
                        continue;
                    };
                    let v = if mirrored { [a, c, b] } else { [a, b, c] };
                    depth_triangle(v, size, cull, &mut out);
                }
            }
            out
        })
        .collect();
    let bins = raster::bin(&tris, size);
    // Rasterized straight into the tiled layout: no row-major map to allocate and re-lay.
    let depth = TiledDepth::from_bands(size as usize, |b, y0, rows, band, tiles_x| {
        if let Some(bin) = bins.get(b) {
            raster::raster_rows(&tris, bin, y0, rows, |row, x, z, _| {
                if let Some(t) = band.get_mut(TiledDepth::row_base(tiles_x, row) + TiledDepth::column(x)) {
                    if z < *t {
                        *t = z;
                    }
                }
            });
        }
    });
    let orthographic = matches!(texel, TexelSize::Constant(_));
    ShadowView { texel_proj: (clip_to_texel(size) * view_proj).as_mat4(), size, depth, texel, orthographic }
}

/// A caster vertex seen from the light: what setting up its triangles needs, computed once
/// per vertex rather than at each of the (about six) triangles around it.
#[derive(Clone, Copy, Debug)]
struct DepthVertex {
    clip: Vec4,
    /// Snapped map position ([`raster::snap`]; meaningful when `code` is 0).
    fixed: [i32; 2],
    /// Depth after the divide.
    z: f32,
    /// Clip outcode.
    code: u8,
}

impl DepthVertex {
    fn new(clip: Vec4, size: u32) -> DepthVertex {
        let code = outcode(clip);
        let (fixed, z) = if code == 0 {
            let s = raster::to_screen(clip, size, size);
            ([raster::snap(s.x), raster::snap(s.y)], s.z)
        } else {
            ([0; 2], 0.0)
        };
        DepthVertex { clip, fixed, z, code }
    }
}

/// Sets up one caster triangle (clipped if it crosses a plane), culled as asked, biased.
fn depth_triangle(v: [DepthVertex; 3], size: u32, cull: Cull, out: &mut Vec<RasterTri>) {
    let codes = v.map(|v| v.code);
    if codes[0] & codes[1] & codes[2] != 0 {
        return;
    }
    if codes[0] | codes[1] | codes[2] == 0 {
        if let Some(s) = raster::setup_fixed(v.map(|v| v.fixed), v.map(|v| v.z), cull, size, size, Some(BIAS), 0) {
            out.push(s.tri);
        }
        return;
    }
    let poly = clip_triangle(v.map(|v| v.clip));
    for i in 1..poly.len().saturating_sub(1) {
        let s = [poly[0].clip, poly[i].clip, poly[i + 1].clip].map(|c| raster::to_screen(c, size, size));
        if let Some(s) = raster::setup(s, cull, size, size, Some(BIAS), 0) {
            out.push(s.tri);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiled_depth_keeps_every_texel() {
        let size = 10;
        let rows: Vec<f32> = (0..size * size).map(|i| i as f32).collect();
        let map = TiledDepth::from_bands(size, |_, y0, n, band, tiles_x| {
            for row in 0..n as usize {
                for x in 0..size {
                    band[TiledDepth::row_base(tiles_x, row) + TiledDepth::column(x)] =
                        rows[(y0 as usize + row) * size + x];
                }
            }
        });
        for y in 0..size {
            for x in 0..size {
                assert_eq!(map.at(x, y), (y * size + x) as f32, "texel ({x}, {y})");
            }
        }
        assert_eq!(map.texels.len(), 12 * 12);
        // Tile (1, 1) with its neighbours is the whole map, padding (infinitely far) included.
        assert_eq!(map.bounds[4], [0.0, f32::INFINITY]);
        assert_eq!(map.bounds[0], [0.0, (7 * size + 7) as f32]);
    }

    #[test]
    fn cube_face_picks_major_axis() {
        assert_eq!(cube_face(Vec3::new(2.0, 1.0, -1.0)), 0);
        assert_eq!(cube_face(Vec3::new(0.1, -3.0, 1.0)), 3);
        assert_eq!(cube_face(Vec3::new(0.1, 0.2, -1.0)), 5);
    }

    #[test]
    fn directional_matrix_holds_the_sphere_in_unit_depth() {
        let c = DVec3::new(1.0, 2.0, 3.0);
        let m = directional_matrix(DVec3::new(-1.0, -2.0, -0.5).normalize(), c, 2.0);
        for d in [DVec3::X, DVec3::Y, DVec3::Z, DVec3::NEG_X, DVec3::NEG_Y, DVec3::NEG_Z] {
            let p = m.project_point3(c + d * 2.0);
            assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0 && (0.0..=1.0).contains(&p.z), "{p}");
        }
    }
}

#[cfg(test)]
mod acne_tests {
    use super::*;
    use crate::mesh::{Mesh, SourceTag};

    fn coarse_sphere() -> Mesh {
        crate::mesh::uv_sphere(DVec3::ZERO, 0.7, 16, 8, SourceTag(0)).unwrap()
    }

    #[test]
    fn tile_bounds_shortcut_agrees_with_the_nine_taps() {
        let mesh = crate::mesh::uv_sphere(DVec3::new(0.0, 1.0, 0.0), 0.7, 24, 12, SourceTag(0)).unwrap();
        let item = RenderItem::new(&mesh).unwrap();
        let light = Light::directional(DVec3::new(0.3, -1.0, 0.2));
        let map = ShadowMap::build(&[&item], &light, 256).unwrap();
        let view = &map.views[0];
        let (mut decided, mut lit, mut dark) = (0, 0, 0);
        // Receivers on planes through and below the sphere, and on its surface: every mix of
        // lit, shadowed and penumbra texels, and kernels over the map's edge.
        for k in 0..3 {
            let mut points = Vec::new();
            for i in 0..160 {
                for j in 0..160 {
                    let (a, b) = (i as f32 / 159.0 * 3.0 - 1.5, j as f32 / 159.0 * 3.0 - 1.5);
                    let p = match k {
                        0 => Vec3::new(a, 0.0, b),
                        1 => Vec3::new(a, 1.0, b),
                        _ => {
                            let d = Vec3::new(a, 1.0, b).normalize();
                            Vec3::new(0.0, 1.0, 0.0) + d * 0.7
                        }
                    };
                    let c = map.coords(p, Vec3::Y);
                    points.push(c);
                    let (u, v, z) = (c.x, c.y, c.z.min(1.0));
                    if !(u >= -1.0 && v >= -1.0 && z >= 0.0 && u < 257.0 && v < 257.0) {
                        continue;
                    }
                    let fast = view.uniform_kernel(u, v, z);
                    if let Some(f) = fast {
                        decided += 1;
                        assert_eq!(f, view.taps(u, v, z), "at {p}");
                        if f == 1.0 {
                            lit += 1
                        } else {
                            dark += 1
                        }
                    }
                    assert_eq!(view.lit_texel(c), view.taps(u, v, z), "at {p}");
                }
                four_at_once_agree(&map, &points);
            }
        }
        // The shortcut has work to do both ways.
        assert!(lit > 1000 && dark > 1000 && decided < 3 * 160 * 160, "lit {lit} dark {dark} decided {decided}");
    }

    /// [`ShadowMap::lit_at4`] against [`ShadowMap::lit_at`] on `points` four at a time, with
    /// every pattern of lanes that need no lookup, and on points behind the light (w ≤ 0), with
    /// NaN or negative depth, and far outside the map.
    fn four_at_once_agree(map: &ShadowMap, points: &[Vec4]) {
        let mut all = points.to_vec();
        all.extend([
            Vec4::new(10.0, 10.0, 0.5, -1.0),
            Vec4::new(10.0, 10.0, -0.5, 1.0),
            Vec4::new(10.0, 10.0, f32::NAN, 1.0),
            Vec4::new(-5.0, 3.0, 0.5, 1.0),
            Vec4::new(3.0, 1e9, 0.5, 1.0),
            Vec4::new(0.5, 0.5, 0.99, 1.0),
        ]);
        for (q, four) in all.chunks_exact(4).enumerate() {
            let four: [Vec4; 4] = four.try_into().unwrap();
            let c = Coords4 {
                x: Vec4::from(four.map(|p| p.x)),
                y: Vec4::from(four.map(|p| p.y)),
                z: Vec4::from(four.map(|p| p.z)),
                w: Vec4::from(four.map(|p| p.w)),
            };
            let mask = q % 16;
            let need =
                BVec4A::new(mask & 1 != 0 || q % 3 == 0, mask & 2 != 0, mask & 4 != 0 || q % 3 == 0, mask & 8 != 0);
            let want = (0..4).map(|k| if need.test(k) { map.lit_at(four[k]) } else { 1.0 });
            let got = map.lit_at4(&c, need).to_array();
            for (k, w) in want.enumerate() {
                assert_eq!(got[k].to_bits(), w.to_bits(), "point {:?}", four[k]);
            }
        }
    }

    #[test]
    fn convex_body_does_not_shadow_its_lit_faces() {
        let mesh = coarse_sphere();
        let item = RenderItem::new(&mesh).unwrap();
        let dir = DVec3::new(0.8, -1.0, -0.5).normalize();
        let map = ShadowMap::build(&[&item], &Light::directional(dir), 1024).unwrap();
        let mut bad = Vec::new();
        for t in 0..mesh.triangles.len() {
            let c = mesh.corners(t);
            let n = (c[1] - c[0]).cross(c[2] - c[0]).normalize();
            if n.dot(-dir) < 0.1 {
                continue;
            }
            // Points spread over the face, not only its centre.
            for (a, b) in [(0.33, 0.33), (0.1, 0.1), (0.8, 0.1), (0.1, 0.8)] {
                let p = c[0] + (c[1] - c[0]) * a + (c[2] - c[0]) * b;
                let lit = map.lit(p.as_vec3(), n.as_vec3());
                if lit < 1.0 {
                    bad.push((t, a, b, lit, n.dot(-dir)));
                }
            }
        }
        assert!(bad.is_empty(), "{} shadowed samples, e.g. {:?}", bad.len(), &bad[..bad.len().min(5)]);
    }
}
