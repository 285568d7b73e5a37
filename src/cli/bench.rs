//! `lathe bench ...`: benchmarks that print their numbers (and ratios against a peer where one runs).
//! Timings are medians of a few runs; these machines are noisy, so compare within one run only.

use std::time::Instant;

use lathe::profile::{Profile, ProfilePoint};
use lathe::{Mesh, RevolveOptions};

use super::{CliError, CliResult};

/// Arguments of `lathe bench`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    which: Which,
}

#[derive(clap::Subcommand, Debug)]
enum Which {
    /// Booleans: lathe vs manifold3d on the same f64 meshes (needs python3 with manifold3d).
    Booleans {
        /// One JSON object per case and line.
        #[arg(long)]
        json: bool,
    },
    /// Renderer: frame time at 1280x720 for ~50k, 250k and 1M triangles, against pyvista/VTK where it runs.
    Render {
        /// One JSON object per scene and line.
        #[arg(long)]
        json: bool,
    },
    /// Edit latency: one width changed in a 4-body composite, re-evaluated and re-rendered.
    Edit {
        /// One JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Revolve of ~1M triangles; OBJ and GLB write and read of the result.
    Foundation {
        /// One JSON object per measurement and line.
        #[arg(long)]
        json: bool,
        /// Approximate number of triangles.
        #[arg(long, default_value_t = 1_000_000)]
        triangles: usize,
    },
}

/// Runs `lathe bench`.
pub fn run(args: Args) -> CliResult {
    match args.which {
        Which::Booleans { json } => super::bench_booleans::run(json).map_err(CliError::Internal),
        Which::Render { json } => super::bench_render::run(json),
        Which::Edit { json } => super::bench_edit::run(json),
        Which::Foundation { json, triangles } => foundation(json, triangles),
    }
}

/// Median wall time in milliseconds of `reps` runs of `f`, and the last result.
fn median_ms<T>(reps: usize, mut f: impl FnMut() -> CliResult<T>) -> CliResult<(f64, T)> {
    let mut times = Vec::with_capacity(reps);
    let mut last = None;
    for _ in 0..reps.max(1) {
        let start = Instant::now();
        let value = f()?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
        last = Some(value);
    }
    times.sort_by(f64::total_cmp);
    let value = last.ok_or_else(|| CliError::Internal("benchmark ran zero times".into()))?;
    Ok((times[times.len() / 2], value))
}

/// A sphere-like profile of `n` points from pole to pole: revolved with `segments` it has
/// 2·segments·(n − 2) triangles.
fn sphere_profile(n: usize) -> Profile {
    let points = (0..n)
        .map(|i| {
            let t = std::f64::consts::PI * i as f64 / (n - 1) as f64;
            let (r, h) = if i == 0 || i == n - 1 { (0.0, -t.cos()) } else { (t.sin(), -t.cos()) };
            ProfilePoint { r, h, smooth: false }
        })
        .collect();
    Profile { points, closed: false }
}

fn foundation(json: bool, triangles: usize) -> CliResult {
    let segments = 1000u32;
    let n = (triangles / (2 * segments as usize)).max(1) + 2;
    let profile = sphere_profile(n);
    let options = RevolveOptions { segments, ..RevolveOptions::default() };
    let (revolve_ms, mesh): (f64, Mesh) = median_ms(3, || Ok(lathe::revolve(&profile, &options)?))?;
    let dir = std::env::temp_dir().join(format!("lathe-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| CliError::Internal(format!("{}: {e}", dir.display())))?;
    let mut rows = vec![("revolve", revolve_ms)];
    for ext in ["obj", "glb", "stl"] {
        let path = dir.join(format!("bench.{ext}"));
        let export = lathe::io::ExportOptions::default();
        let (write_ms, _) = median_ms(3, || Ok(lathe::io::write_mesh(&path, &mesh, &export)?))?;
        let import = lathe::io::ImportOptions::default();
        let (read_ms, back) = median_ms(3, || Ok(lathe::io::read_mesh(&path, &import)?))?;
        if back.mesh.triangle_count() != mesh.triangle_count() {
            return Err(CliError::Internal(format!(
                "{ext} round trip lost triangles: {} -> {}",
                mesh.triangle_count(),
                back.mesh.triangle_count()
            )));
        }
        let (w, r): (&'static str, &'static str) = match ext {
            "obj" => ("obj write", "obj read"),
            "glb" => ("glb write", "glb read"),
            _ => ("stl write", "stl read"),
        };
        rows.push((w, write_ms));
        rows.push((r, read_ms));
    }
    let _ = std::fs::remove_dir_all(&dir);
    for (what, ms) in rows {
        if json {
            println!("{}", serde_json::json!({"case": what, "triangles": mesh.triangle_count(), "ms": ms}));
        } else {
            println!("{what:<10} {:>9} triangles {ms:>9.1} ms", mesh.triangle_count());
        }
    }
    Ok(())
}
