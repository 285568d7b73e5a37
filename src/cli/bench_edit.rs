//! `lathe bench edit [--json]`: edit latency — one body's width changed inside a 4-body composite
//! at 128 segments, then the scene re-evaluated (the cache rebuilds only that body and the
//! composite) and re-rendered at 1280×720 with shadows.

use std::path::Path;
use std::time::Instant;

use lathe::render::{render_scene, Settings};
use lathe::scene::{Evaluator, Scene};

use super::{CliError, CliResult};

/// The composite: a base cylinder with a sphere, a torus and a cone, at 128 segments each.
fn scene_json(width: f64) -> String {
    format!(
        r#"{{"version": 1, "nodes": [{{"name": "composite", "composite": {{"op": "union", "children": [
  {{"name": "base", "body": {{"preset": {{"name": "cylinder", "width": {width}, "height": 0.5}}, "segments": 128}}}},
  {{"name": "ball", "body": {{"preset": {{"name": "sphere", "width": 1.2}}, "segments": 128}}, "transform": {{"translate": [0.3, 0.3, 0.1]}}}},
  {{"name": "ring", "body": {{"preset": {{"name": "torus", "width": 1.8, "params": {{"tube": 0.15}}}}, "segments": 128}}, "transform": {{"translate": [0.05, 0.6, 0.0], "rotate": {{"euler": [20, 0, 10]}}}}}},
  {{"name": "spire", "body": {{"preset": {{"name": "cone", "width": 0.6, "height": 1.5}}, "segments": 128}}, "transform": {{"translate": [-0.1, 0.9, 0.2]}}}}
]}}, "color": [0.7, 0.5, 0.3, 1.0]}}]}}"#
    )
}

/// Runs the edit-latency benchmark.
pub fn run(json: bool) -> CliResult {
    let parse =
        |w: f64| Scene::from_json_str(&scene_json(w), Path::new(".")).map_err(|e| CliError::Internal(e.to_string()));
    let settings = Settings::sized(1280, 720);
    let mut evaluator = Evaluator::new();
    let first = parse(2.0)?;
    let e = evaluator.evaluate(&first, Path::new(".")).map_err(|e| CliError::Internal(e.to_string()))?;
    let triangles = e.merged.triangle_count();
    let mut rows = Vec::new();
    for k in 0..7 {
        let scene = parse(if k % 2 == 0 { 2.1 } else { 2.0 })?;
        let t0 = Instant::now();
        let e = evaluator.evaluate(&scene, Path::new(".")).map_err(|e| CliError::Internal(e.to_string()))?;
        let t1 = Instant::now();
        render_scene(&scene, &e, None, &settings).map_err(|e| CliError::Internal(e.to_string()))?;
        let t2 = Instant::now();
        rows.push(((t1 - t0).as_secs_f64() * 1e3, (t2 - t1).as_secs_f64() * 1e3, e.stats.evaluated.len()));
    }
    rows.sort_by(|a, b| (a.0 + a.1).total_cmp(&(b.0 + b.1)));
    let (eval_ms, render_ms, rebuilt) = rows[rows.len() / 2];
    if json {
        println!(
            "{}",
            serde_json::json!({"case": "edit width in 4-body composite, 128 segments", "triangles": triangles,
                "rebuilt_nodes": rebuilt, "eval_ms": eval_ms, "render_ms": render_ms, "total_ms": eval_ms + render_ms})
        );
    } else {
        println!(
            "edit one width in a 4-body union at 128 segments ({triangles} triangles): re-evaluate {eval_ms:.1} ms ({rebuilt} nodes rebuilt) + render 1280x720 {render_ms:.1} ms = {:.1} ms (median of 7)",
            eval_ms + render_ms
        );
    }
    Ok(())
}
