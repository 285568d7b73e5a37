//! The optional ground plane: a square grid under the scene that receives shadows.
//!
//! It is a grid rather than one quad so that Gouraud shading of a point light (lit at vertices)
//! still shows the fall-off of N·L across it.

use std::sync::Arc;

use glam::{DMat4, Vec3};

use super::color::Rgba;
use super::prepare::RenderMesh;
use super::RenderItem;
use crate::geom::Aabb;

/// Quads per side of the grid.
const CELLS: u32 = 32;

/// A ground grid at the bottom of `bounds`, reaching well beyond it; `None` for empty bounds.
pub fn ground_item(bounds: &Aabb, color: Rgba) -> Option<RenderItem> {
    if bounds.is_empty() || !bounds.min.is_finite() || !bounds.max.is_finite() {
        return None;
    }
    let size = bounds.size();
    let half = (size.x.max(size.y).max(size.z) * 4.0).max(1e-6);
    let c = bounds.center();
    let y = bounds.min.y;
    let n = CELLS + 1;
    let mut positions = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            let x = c.x - half + 2.0 * half * i as f64 / CELLS as f64;
            let z = c.z - half + 2.0 * half * j as f64 / CELLS as f64;
            positions.push(Vec3::new(x as f32, y as f32, z as f32));
        }
    }
    let mut triangles = Vec::with_capacity((CELLS * CELLS * 2) as usize);
    for j in 0..CELLS {
        for i in 0..CELLS {
            let a = j * n + i;
            let (b, cc, d) = (a + n, a + n + 1, a + 1);
            // (x0,z0) → (x0,z1) → (x1,z1) is counter-clockwise seen from +Y.
            triangles.push([a, b, cc]);
            triangles.push([a, cc, d]);
        }
    }
    let lo = bounds.min - glam::DVec3::new(half, 0.0, half);
    let hi = bounds.max + glam::DVec3::new(half, 0.0, half);
    let mesh = RenderMesh {
        normals: vec![Vec3::Y; positions.len()],
        triangle_colors: vec![0; triangles.len()],
        positions,
        triangles,
        palette: vec![color],
        closed: false,
        bounds: Aabb { min: glam::DVec3::new(lo.x, y, lo.z), max: glam::DVec3::new(hi.x, y, hi.z) },
    };
    Some(RenderItem {
        mesh: Arc::new(mesh),
        transform: DMat4::IDENTITY,
        color: None,
        casts_shadow: false,
        outlined: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn ground_faces_up_below_the_scene() {
        let b = Aabb::from_points([DVec3::new(-1.0, 2.0, -1.0), DVec3::new(1.0, 4.0, 1.0)]);
        let g = ground_item(&b, [0.5; 4]).unwrap();
        let m = &g.mesh;
        assert!(m.positions.iter().all(|p| p.y == 2.0));
        for t in &m.triangles {
            let p = t.map(|i| m.positions[i as usize]);
            assert!((p[1] - p[0]).cross(p[2] - p[0]).y > 0.0);
        }
        assert!(ground_item(&Aabb::EMPTY, [0.5; 4]).is_none());
    }
}
