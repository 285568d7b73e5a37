//! A synthetic scene for timing the renderer (`lathe bench render`): a grid of UV spheres on a
//! ground plane under a shadow-casting directional light, at a chosen triangle count.

use std::sync::Arc;

use glam::DVec3;

use super::RenderError;
use super::{RenderItem, RenderMesh, RenderStats, Renderer, Settings};
use crate::mesh::{uv_sphere, SourceTag};
use crate::scene::{Camera, Light};

/// Items, camera and light of a 4×4 grid of spheres with about `triangles` triangles in all.
pub fn bench_scene(triangles: usize) -> Result<(Vec<RenderItem>, Camera, Light), RenderError> {
    let per = (triangles / 16).max(8) as f64;
    let rings = ((per / 4.0).sqrt().round() as u32).max(3);
    let seg = rings * 2;
    let mesh = uv_sphere(DVec3::ZERO, 0.9, seg, rings, SourceTag(0)).ok_or(RenderError::TooLarge { count: 0 })?;
    let prepared = Arc::new(RenderMesh::new(&mesh).map_err(|source| RenderError::Mesh { item: 0, source })?);
    let mut items = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            let at = DVec3::new(i as f64 * 2.0 - 3.0, 0.9, j as f64 * 2.0 - 3.0);
            let color = [0.3 + 0.2 * i as f32, 0.4, 0.3 + 0.2 * j as f32, 1.0];
            items.push(
                RenderItem::prepared(prepared.clone())
                    .with_transform(glam::DMat4::from_translation(at))
                    .with_color(color),
            );
        }
    }
    let camera = Camera::perspective("bench", DVec3::new(6.0, 6.0, 9.0), DVec3::new(0.0, 0.5, 0.0), 45.0);
    Ok((items, camera, Light::directional(DVec3::new(-0.5, -1.0, -0.3))))
}

/// Renders the bench scene `frames` times (at least once) with one [`Renderer`] at default
/// settings (Gouraud, shadows, ground), handing each frame back as an interactive viewer would,
/// and returns the stats of the median frame by total time.
pub fn bench_frame(triangles: usize, width: u32, height: u32, frames: usize) -> Result<RenderStats, RenderError> {
    let (items, camera, light) = bench_scene(triangles)?;
    let settings = Settings::sized(width, height);
    let mut renderer = Renderer::new();
    let mut all = Vec::new();
    for _ in 0..frames.max(1) {
        let frame = renderer.render(&items, &camera, &light, &settings)?;
        all.push(frame.stats);
        renderer.recycle(frame);
    }
    all.sort_by(|a, b| a.frame_ms.total_cmp(&b.frame_ms));
    Ok(all[all.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_scene_has_about_the_requested_triangles() {
        let (items, _, _) = bench_scene(50_000).unwrap();
        let n: usize = items.iter().map(|i| i.mesh.triangle_count()).sum();
        assert!((40_000..60_000).contains(&n), "{n}");
        let stats = bench_frame(2_000, 64, 48, 1).unwrap();
        assert!(stats.triangles_drawn > 0 && stats.frame_ms > 0.0);
    }
}
