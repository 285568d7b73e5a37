//! `lathe bench render [--json]`: frame time at 1280×720 with Gouraud shading and the shadow map,
//! for scenes of about 50k, 250k and 1M triangles, split into shadow pass, raster and shading
//! (the median of repeated frames reuses the shadow map, so the cost of building it is reported
//! apart, from a fresh renderer's first frame);
//! and, where pyvista/VTK runs (Mesa software GL, under `xvfb-run` without a display), the same
//! meshes, camera and light through it in the same run, with the ratio lathe/peer.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use lathe::render::{bench_frame, bench_scene, items_bounds};

use super::{CliError, CliResult};

const PEER_SCRIPT: &str = include_str!("../../tests/peer/pyvista_render.py");
const SIZES: [usize; 3] = [50_000, 250_000, 1_000_000];
const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;
const FRAMES: usize = 7;

/// Runs the render benchmark.
pub fn run(json: bool) -> CliResult {
    let dir = std::env::temp_dir().join(format!("lathe-bench-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| CliError::Internal(format!("{}: {e}", dir.display())))?;
    let mut ours = Vec::new();
    let mut scenes = Vec::new();
    for (k, &n) in SIZES.iter().enumerate() {
        let stats = bench_frame(n, WIDTH, HEIGHT, FRAMES).map_err(|e| CliError::Internal(e.to_string()))?;
        // The median frame reuses the shadow map (only the camera could have moved); a fresh
        // renderer's first frame shows what building it costs when the light or a mesh changes.
        let cold = bench_frame(n, WIDTH, HEIGHT, 1).map_err(|e| CliError::Internal(e.to_string()))?;
        ours.push((stats, cold.shadow_ms));
        scenes.push(write_peer_scene(&dir, k, n)?);
    }
    let peer = run_peer(&dir, &scenes);
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(why) = &peer {
        eprintln!("lathe: peer pyvista/VTK did not run ({why}); printing lathe's times only");
    }
    for (k, (st, shadow_build_ms)) in ours.iter().enumerate() {
        let peer_ms = peer.as_ref().ok().and_then(|p| p.get(k).copied());
        if json {
            let mut j = serde_json::json!({
                "triangles": st.triangles_in, "width": WIDTH, "height": HEIGHT, "frame_ms": st.frame_ms,
                "shadow_ms": st.shadow_ms, "raster_ms": st.raster_ms, "shade_ms": st.shade_ms,
                "geometry_ms": st.geometry_ms, "shadow_build_ms": shadow_build_ms,
            });
            if let Some(p) = peer_ms {
                j["peer_ms"] = p.into();
                j["ratio"] = (st.frame_ms / p).into();
            }
            println!("{j}");
        } else {
            let peer_text =
                peer_ms.map_or(String::new(), |p| format!("   pyvista {p:7.1} ms   ratio {:.3}", st.frame_ms / p));
            println!(
                "{:>8} triangles {WIDTH}x{HEIGHT}: frame {:6.1} ms (geometry {:.1}, shadow {:.1} [build {:.1}], raster {:.1}, shade {:.1}){peer_text}",
                st.triangles_in, st.frame_ms, st.geometry_ms, st.shadow_ms, shadow_build_ms, st.raster_ms, st.shade_ms
            );
        }
    }
    Ok(())
}

/// Writes the bench scene of about `n` triangles in world space for the peer, and its manifest entry.
fn write_peer_scene(dir: &Path, k: usize, n: usize) -> CliResult<serde_json::Value> {
    let internal = |e: String| CliError::Internal(e);
    let (items, camera, light) = bench_scene(n).map_err(|e| internal(e.to_string()))?;
    let (mut pos, mut tri) = (Vec::<u8>::new(), Vec::<u8>::new());
    let mut base = 0u32;
    let mut triangles = 0usize;
    for item in &items {
        let mesh = &item.mesh;
        for p in &mesh.positions {
            let w = item.transform.transform_point3(p.as_dvec3()).as_vec3();
            for c in w.to_array() {
                pos.extend_from_slice(&c.to_le_bytes());
            }
        }
        for t in &mesh.triangles {
            for i in t {
                tri.extend_from_slice(&(i + base).to_le_bytes());
            }
        }
        triangles += mesh.triangle_count();
        base += mesh.positions.len() as u32;
    }
    let write = |name: String, bytes: &[u8]| -> CliResult<PathBuf> {
        let path = dir.join(name);
        std::fs::File::create(&path)
            .and_then(|mut f| f.write_all(bytes))
            .map_err(|e| CliError::Internal(format!("{}: {e}", path.display())))?;
        Ok(path)
    };
    let positions = write(format!("scene{k}.pos"), &pos)?;
    let tris = write(format!("scene{k}.tri"), &tri)?;
    let bounds = items_bounds(&items);
    let direction = match light.kind {
        lathe::scene::LightKind::Directional { direction } => direction,
        _ => glam::DVec3::NEG_Y,
    };
    let fov = match camera.projection {
        lathe::scene::Projection::Perspective { fov_y_deg } => fov_y_deg,
        lathe::scene::Projection::Orthographic { .. } => 45.0,
    };
    Ok(serde_json::json!({
        "triangles": triangles, "positions": positions, "triangle_indices": tris,
        "camera": {"position": camera.position.to_array(), "target": camera.target.to_array(),
                   "up": camera.up.to_array(), "fov_y_deg": fov},
        "light_direction": direction.to_array(),
        "ground": {"center": [bounds.center().x, bounds.min.y, bounds.center().z], "size": bounds.size().max_element() * 3.0},
    }))
}

/// Runs the peer over all scenes; its median frame times in order.
fn run_peer(dir: &Path, scenes: &[serde_json::Value]) -> Result<Vec<f64>, String> {
    let manifest = dir.join("batch.json");
    let batch = serde_json::json!({"width": WIDTH, "height": HEIGHT, "frames": FRAMES, "scenes": scenes});
    std::fs::write(&manifest, batch.to_string()).map_err(|e| e.to_string())?;
    let script = dir.join("pyvista_render.py");
    std::fs::write(&script, PEER_SCRIPT).map_err(|e| e.to_string())?;
    let mut cmd = if std::env::var_os("DISPLAY").is_some() {
        Command::new("python3")
    } else {
        let mut c = Command::new("xvfb-run");
        c.args(["-a", "-s", "-screen 0 1920x1080x24", "python3"]);
        c
    };
    let out = cmd.arg(&script).arg(&manifest).output().map_err(|e| format!("cannot start the peer: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(err.lines().last().unwrap_or("failed").to_string());
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).map_err(|e| format!("peer output {l:?}: {e}"))?;
            v["peer_ms"].as_f64().ok_or_else(|| format!("peer output without peer_ms: {l}"))
        })
        .collect()
}
