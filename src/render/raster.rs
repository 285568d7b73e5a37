//! Triangle setup, binning into bands of rows, and rasterization with exact integer edge functions.
//!
//! Vertices snap to 1/256 pixel; coverage is decided with i64 edge functions at pixel centres and
//! the top-left rule, so two triangles sharing an edge cover every pixel along it exactly once.
//! The screen is split into bands of [`BAND_ROWS`] full-width rows. A band is the unit of
//! parallel work: bands own disjoint slices of the frame buffers (so rayon can hand them out
//! with `par_chunks_mut`, without copying tiles back), and each band draws its triangles in
//! submission order, which makes the result independent of the thread count.

use glam::Vec4;
use rayon::prelude::*;

/// Sub-pixel precision of the snapped vertex coordinates, in bits.
const SUB_BITS: u32 = 8;
/// One pixel in fixed-point units.
const ONE: i64 = 1 << SUB_BITS;
/// Rows per band (the tile height; a tile spans the full width).
pub const BAND_ROWS: u32 = 32;
/// Triangles per binning job.
const BIN_CHUNK: usize = 8192;

/// A vertex after the perspective divide: pixel coordinates (y down), depth in [0, 1], 1/w.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ScreenVertex {
    /// Horizontal pixel coordinate; pixel `i` spans [i, i+1).
    pub x: f32,
    /// Vertical pixel coordinate from the top.
    pub y: f32,
    /// Normalized device depth.
    pub z: f32,
    /// Reciprocal of the clip-space w (1 for orthographic projections).
    pub inv_w: f32,
}

/// The clip-space point `c` on a `width`×`height` viewport.
pub fn to_screen(c: Vec4, width: u32, height: u32) -> ScreenVertex {
    let inv_w = 1.0 / c.w;
    ScreenVertex {
        x: (c.x * inv_w * 0.5 + 0.5) * width as f32,
        y: (0.5 - c.y * inv_w * 0.5) * height as f32,
        z: c.z * inv_w,
        inv_w,
    }
}

/// Which triangles setup discards by orientation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cull {
    /// Drop triangles seen from behind (clockwise on screen in world terms).
    Back,
    /// Keep both sides (the shadow pass: a closed body casts with either side).
    None,
}

/// A triangle ready for the rasterizer, with counter-clockwise-on-screen (positive) orientation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterTri {
    /// Snapped x of the corners (1/256 pixel).
    x: [i32; 3],
    /// Snapped y of the corners.
    y: [i32; 3],
    /// Per edge (corner i → i+1): 0 when pixels exactly on it belong to this triangle (top-left), else 1.
    bias: [u8; 3],
    /// Inclusive pixel bounds `[x0, y0, x1, y1]`, clamped to the viewport.
    pub bbox: [u16; 4],
    /// Depth at the centre of pixel (x0, y0), and its change per pixel in x and y.
    z: [f32; 3],
    /// The caller's id for this triangle, passed to every fragment.
    pub id: u32,
}

impl Default for RasterTri {
    /// A placeholder that covers no pixel (all corners at the origin, empty bounds), for
    /// buffers about to be overwritten.
    fn default() -> Self {
        RasterTri { x: [0; 3], y: [0; 3], bias: [1; 3], bbox: [1, 1, 0, 0], z: [f32::INFINITY, 0.0, 0.0], id: u32::MAX }
    }
}

/// The result of setup: the raster triangle and the order in which it took the input corners
/// (setup may swap two to make the orientation positive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setup {
    /// The rasterizable triangle.
    pub tri: RasterTri,
    /// `order[k]` is the input corner that became corner `k`.
    pub order: [usize; 3],
    /// Corner positions in pixels as snapped (after reordering).
    pub snapped: [[f32; 2]; 3],
}

/// A depth bias added to every fragment of a triangle: `constant + slope · (|∂z/∂x| + |∂z/∂y|)`,
/// capped at `max`. The sum (not the max) of the gradients bounds how much the plane's depth can
/// fall over a diagonal step, which is what a percentage-closer kernel's corner taps see.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthBias {
    /// Bias in depth units.
    pub constant: f32,
    /// Multiple of the depth change across one pixel.
    pub slope: f32,
    /// Largest total bias.
    pub max: f32,
}

/// `v` pixels in fixed-point units (1/256 pixel), rounded half away from zero.
pub fn snap(v: f32) -> i32 {
    // Round half away from zero without a libm call; the saturating cast turns NaN into 0,
    // which at worst draws garbage, never panics.
    let x = v * ONE as f32;
    (x + 0.5f32.copysign(x)) as i32
}

/// Prepares a triangle; `None` when it is culled, degenerate, or covers no pixel centre.
pub fn setup(
    v: [ScreenVertex; 3],
    cull: Cull,
    width: u32,
    height: u32,
    bias: Option<DepthBias>,
    id: u32,
) -> Option<Setup> {
    let fixed = v.map(|p| [snap(p.x), snap(p.y)]);
    setup_fixed(fixed, v.map(|p| p.z), cull, width, height, bias, id)
}

/// [`setup`] of corners already snapped with [`snap`] (`fixed[k]` = x, y) at depths `z`: a mesh
/// vertex is shared by about six triangles, so the geometry stage snaps each vertex once.
pub fn setup_fixed(
    fixed: [[i32; 2]; 3],
    z: [f32; 3],
    cull: Cull,
    width: u32,
    height: u32,
    bias: Option<DepthBias>,
    id: u32,
) -> Option<Setup> {
    let (mut x, mut y) = (fixed.map(|p| p[0]), fixed.map(|p| p[1]));
    let area = |x: &[i32; 3], y: &[i32; 3]| {
        (x[1] as i64 - x[0] as i64) * (y[2] as i64 - y[0] as i64)
            - (x[2] as i64 - x[0] as i64) * (y[1] as i64 - y[0] as i64)
    };
    let mut order = [0, 1, 2];
    let a2 = area(&x, &y);
    // y points down, so a triangle counter-clockwise in the world (front-facing) has negative area.
    if a2 == 0 || (cull == Cull::Back && a2 > 0) {
        return None;
    }
    if a2 < 0 {
        order = [0, 2, 1];
        x.swap(1, 2);
        y.swap(1, 2);
    }
    let min_x = *x.iter().min()? as i64;
    let max_x = *x.iter().max()? as i64;
    let min_y = *y.iter().min()? as i64;
    let max_y = *y.iter().max()? as i64;
    // Pixel p has its centre at p·ONE + ONE/2.
    let first = |lo: i64| (lo - ONE / 2 + ONE - 1).div_euclid(ONE);
    let last = |hi: i64| (hi - ONE / 2).div_euclid(ONE);
    let (x0, x1) = (first(min_x).max(0), last(max_x).min(width as i64 - 1));
    let (y0, y1) = (first(min_y).max(0), last(max_y).min(height as i64 - 1));
    if x0 > x1 || y0 > y1 {
        return None;
    }
    let mut edge_bias = [0u8; 3];
    for (i, b) in edge_bias.iter_mut().enumerate() {
        let j = (i + 1) % 3;
        let (dx, dy) = (x[j] as i64 - x[i] as i64, y[j] as i64 - y[i] as i64);
        let top_left = (dy == 0 && dx > 0) || dy < 0;
        *b = u8::from(!top_left);
    }
    // Depth plane from the snapped corners, in f64 so that long thin triangles keep their slope.
    let vz = order.map(|k| z[k] as f64);
    let px = x.map(|c| c as f64 / ONE as f64);
    let py = y.map(|c| c as f64 / ONE as f64);
    let (dx1, dy1, dz1) = (px[1] - px[0], py[1] - py[0], vz[1] - vz[0]);
    let (dx2, dy2, dz2) = (px[2] - px[0], py[2] - py[0], vz[2] - vz[0]);
    let det = dx1 * dy2 - dx2 * dy1;
    let zx = (dz1 * dy2 - dz2 * dy1) / det;
    let zy = (dx1 * dz2 - dx2 * dz1) / det;
    let (cx, cy) = (x0 as f64 + 0.5, y0 as f64 + 0.5);
    let mut zc = vz[0] + zx * (cx - px[0]) + zy * (cy - py[0]);
    if let Some(b) = bias {
        let slope = (zx.abs() + zy.abs()) as f32;
        zc += (b.constant + b.slope * slope).min(b.max) as f64;
    }
    let snapped = [0, 1, 2].map(|k| [px[k] as f32, py[k] as f32]);
    Some(Setup {
        tri: RasterTri {
            x,
            y,
            bias: edge_bias,
            bbox: [x0 as u16, y0 as u16, x1 as u16, y1 as u16],
            z: [zc as f32, zx as f32, zy as f32],
            id,
        },
        order,
        snapped,
    })
}

/// Appends `index` to the bins of the bands that `t`'s bounds touch (bands past the end of
/// `bins` are skipped: a triangle is clamped to the viewport the bins were made for).
#[inline]
pub fn bin_one(bins: &mut [Vec<u32>], t: &RasterTri, index: u32) {
    let (b0, b1) = (t.bbox[1] as usize / BAND_ROWS as usize, t.bbox[3] as usize / BAND_ROWS as usize);
    for bin in bins.get_mut(b0..=b1.min(bins.len().saturating_sub(1))).unwrap_or_default() {
        bin.push(index);
    }
}

/// For each band of rows, the indices of the triangles touching it, in submission order.
pub fn bin(tris: &[RasterTri], height: u32) -> Vec<Vec<u32>> {
    let bands = height.div_ceil(BAND_ROWS) as usize;
    let partial: Vec<Vec<Vec<u32>>> = tris
        .par_chunks(BIN_CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let mut bins = vec![Vec::new(); bands];
            for (i, t) in chunk.iter().enumerate() {
                bin_one(&mut bins, t, (c * BIN_CHUNK + i) as u32);
            }
            bins
        })
        .collect();
    (0..bands)
        .into_par_iter()
        .map(|b| {
            let n = partial.iter().map(|p| p[b].len()).sum();
            let mut out = Vec::with_capacity(n);
            for p in &partial {
                out.extend_from_slice(&p[b]);
            }
            out
        })
        .collect()
}

/// Rasterizes the triangles `bin` (indices into `tris`) inside band rows `y_start..y_start + rows`
/// of a `width`-wide image, calling `frag(index in the band, depth, id)` for every covered pixel
/// centre, in triangle order.
pub fn raster_band<F: FnMut(usize, f32, u32)>(
    tris: &[RasterTri],
    bin: &[u32],
    y_start: u32,
    rows: u32,
    width: u32,
    mut frag: F,
) {
    let w = width as usize;
    raster_rows(tris, bin, y_start, rows, |row, x, z, id| frag(row * w + x, z, id));
}

/// [`raster_band`] calling `frag(row in the band, column, depth, id)` instead, for a buffer
/// laid out otherwise than row-major (the tiled shadow map).
pub fn raster_rows<F: FnMut(usize, usize, f32, u32)>(
    tris: &[RasterTri],
    bin: &[u32],
    y_start: u32,
    rows: u32,
    mut frag: F,
) {
    let y_end = y_start + rows - 1;
    for &ti in bin {
        let Some(t) = tris.get(ti as usize) else {
            continue;
        };
        let [bx0, by0, bx1, by1] = t.bbox.map(u32::from);
        let (ry0, ry1) = (by0.max(y_start), by1.min(y_end));
        if ry0 > ry1 {
            continue;
        }
        // Edge i: E(p) = ex·X + ey·Y + c, positive inside; bias folds in the top-left rule.
        let mut ex = [0i64; 3];
        let mut ey = [0i64; 3];
        let mut ec = [0i64; 3];
        for i in 0..3 {
            let j = (i + 1) % 3;
            let (ax, ay) = (t.x[i] as i64, t.y[i] as i64);
            let (dx, dy) = (t.x[j] as i64 - ax, t.y[j] as i64 - ay);
            ex[i] = -dy;
            ey[i] = dx;
            ec[i] = dy * ax - dx * ay - t.bias[i] as i64;
        }
        let cx = bx0 as i64 * ONE + ONE / 2;
        let [zc, zx, zy] = t.z;
        for py in ry0..=ry1 {
            let cy = py as i64 * ONE + ONE / 2;
            let mut e = [0usize, 1, 2].map(|i| ex[i] * cx + ey[i] * cy + ec[i]);
            let step = ex.map(|v| v * ONE);
            let mut z = zc + zy * (py - by0) as f32;
            let row = (py - y_start) as usize;
            for px in bx0..=bx1 {
                if (e[0] | e[1] | e[2]) >= 0 {
                    frag(row, px as usize, z, t.id);
                }
                e[0] += step[0];
                e[1] += step[1];
                e[2] += step[2];
                z += zx;
            }
        }
    }
}

/// Runs `band_fn(band index, first row, rows, band slice)` over bands of `data`, in parallel.
pub fn for_each_band<T: Send, F: Fn(usize, u32, u32, &mut [T]) + Sync>(
    data: &mut [T],
    width: u32,
    height: u32,
    band_fn: F,
) {
    let per_band = (BAND_ROWS * width) as usize;
    data.par_chunks_mut(per_band.max(1)).enumerate().for_each(|(b, chunk)| {
        let y0 = b as u32 * BAND_ROWS;
        let rows = BAND_ROWS.min(height - y0);
        band_fn(b, y0, rows, chunk);
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sv(x: f32, y: f32) -> ScreenVertex {
        ScreenVertex { x, y, z: 0.5, inv_w: 1.0 }
    }

    /// Coverage counts of screen-space triangles on a small viewport, culling nothing.
    fn coverage(tris: &[[ScreenVertex; 3]], w: u32, h: u32) -> Vec<u32> {
        let set: Vec<RasterTri> = tris
            .iter()
            .enumerate()
            .filter_map(|(i, v)| setup(*v, Cull::None, w, h, None, i as u32))
            .map(|s| s.tri)
            .collect();
        let bins = bin(&set, h);
        let mut counts = vec![0u32; (w * h) as usize];
        for_each_band(&mut counts, w, h, |b, y0, rows, chunk| {
            raster_band(&set, &bins[b], y0, rows, w, |i, _, _| chunk[i] += 1);
        });
        counts
    }

    #[test]
    fn raster_shared_edges_cover_each_pixel_once() {
        // A fan of triangles around a centre on a pixel centre, with edges through pixel centres.
        let c = sv(20.5, 20.5);
        let ring =
            [(4.5, 4.5), (20.5, 2.5), (36.5, 4.5), (38.5, 20.5), (36.5, 36.5), (20.5, 38.5), (4.5, 36.5), (2.5, 20.5)];
        let tris: Vec<_> =
            (0..8).map(|i| [c, sv(ring[i].0, ring[i].1), sv(ring[(i + 1) % 8].0, ring[(i + 1) % 8].1)]).collect();
        let counts = coverage(&tris, 48, 48);
        assert!(counts.iter().all(|&n| n <= 1), "a pixel was drawn twice");
        // Every pixel centre strictly inside the octagon is drawn.
        assert_eq!(counts[20 * 48 + 20], 1);
        assert_eq!(counts[12 * 48 + 20], 1);
    }

    #[test]
    fn raster_depth_plane_interpolates_corners() {
        let v = [
            ScreenVertex { x: 0.0, y: 0.0, z: 0.0, inv_w: 1.0 },
            ScreenVertex { x: 64.0, y: 0.0, z: 1.0, inv_w: 1.0 },
            ScreenVertex { x: 0.0, y: 64.0, z: 0.5, inv_w: 1.0 },
        ];
        let s = setup(v, Cull::None, 64, 64, None, 0).unwrap();
        let mut seen = Vec::new();
        raster_band(&[s.tri], &[0], 0, 32, 64, |i, z, _| seen.push((i, z)));
        let z_at = |x: usize, y: usize| seen.iter().find(|(i, _)| *i == y * 64 + x).map(|p| p.1);
        let expect = |x: f32, y: f32| (x + 0.5) / 64.0 + 0.5 * (y + 0.5) / 64.0;
        assert!((z_at(10, 5).unwrap() - expect(10.0, 5.0)).abs() < 1e-5);
        assert!((z_at(40, 20).unwrap() - expect(40.0, 20.0)).abs() < 1e-5);
    }

    /// Pixels whose centre the edge functions put inside `t`, evaluated at every pixel of the
    /// viewport independently (no stepping, no early end of a row).
    fn covered_brute_force(t: &RasterTri, w: u32, h: u32) -> Vec<usize> {
        let mut out = Vec::new();
        for py in 0..h as i64 {
            for px in 0..w as i64 {
                let (cx, cy) = (px * ONE + ONE / 2, py * ONE + ONE / 2);
                let inside = (0..3).all(|i| {
                    let j = (i + 1) % 3;
                    let (ax, ay) = (t.x[i] as i64, t.y[i] as i64);
                    let (dx, dy) = (t.x[j] as i64 - ax, t.y[j] as i64 - ay);
                    -dy * cx + dx * cy + dy * ax - dx * ay - t.bias[i] as i64 >= 0
                });
                if inside {
                    out.push((py * w as i64 + px) as usize);
                }
            }
        }
        out
    }

    #[test]
    fn raster_stepped_edges_match_edge_functions_at_every_pixel() {
        // Slivers, a triangle with a horizontal and one with a vertical edge, corners off the
        // pixel grid and off screen, spanning bands: what the incrementally stepped edge
        // functions cover must be exactly the pixel centres inside all three edges.
        let (w, h) = (70, 70);
        let tris = [
            [sv(1.3, 2.7), sv(60.2, 9.9), sv(3.1, 66.6)],
            [sv(0.5, 0.5), sv(40.5, 0.5), sv(20.5, 64.5)],
            [sv(10.0, 5.0), sv(10.0, 60.0), sv(11.2, 33.3)],
            [sv(-20.7, 31.1), sv(90.3, 33.9), sv(35.5, 36.2)],
            [sv(5.25, 68.75), sv(66.6, 1.1), sv(67.0, 2.0)],
        ];
        for (k, v) in tris.iter().enumerate() {
            for order in [[0, 1, 2], [0, 2, 1]] {
                let Some(s) = setup(order.map(|i| v[i]), Cull::None, w, h, None, 0) else { continue };
                let mut seen = Vec::new();
                for y0 in (0..h).step_by(BAND_ROWS as usize) {
                    raster_band(&[s.tri], &[0], y0, BAND_ROWS.min(h - y0), w, |i, _, _| {
                        seen.push(i + (y0 * w) as usize)
                    });
                }
                seen.sort_unstable();
                assert!(!seen.is_empty(), "triangle {k}");
                assert_eq!(seen, covered_brute_force(&s.tri, w, h), "triangle {k}");
            }
        }
    }

    #[test]
    fn raster_back_faces_are_culled() {
        // Clockwise in y-up terms = positive area on screen = seen from behind.
        let v = [sv(0.0, 0.0), sv(10.0, 0.0), sv(0.0, 10.0)];
        assert!(setup(v, Cull::Back, 16, 16, None, 0).is_none());
        assert!(setup([v[0], v[2], v[1]], Cull::Back, 16, 16, None, 0).is_some());
    }

    #[test]
    fn raster_tiny_triangle_between_pixel_centres_is_dropped() {
        let v = [sv(3.6, 3.6), sv(3.9, 3.6), sv(3.6, 3.9)];
        assert!(setup(v, Cull::None, 16, 16, None, 0).is_none());
    }
}
