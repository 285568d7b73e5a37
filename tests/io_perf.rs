//! Scale: a 1M-triangle mesh through OBJ, GLB and binary STL and back, with timings printed
//! (`cargo test --release --test io_perf -- --nocapture` for the numbers in the README).

mod io_support;

use std::time::Instant;

use glam::DVec3;
use io_support::*;
use lathe::io::{read_mesh, write_mesh, ExportOptions, ImportOptions};
use lathe::SourceTag;

#[test]
fn million_triangle_mesh_round_trips_through_obj_glb_and_stl() {
    let m = ball(1.0, 500, 1000, DVec3::ZERO, true, SourceTag(0));
    assert_eq!(m.triangle_count(), 1_000_000);
    let volume = m.volume();
    let dir = scratch("perf");
    for name in ["big.obj", "big.glb", "big.stl"] {
        let path = dir.join(name);
        let t0 = Instant::now();
        let files = write_mesh(&path, &m, &ExportOptions::default()).unwrap();
        let t1 = Instant::now();
        let r = read_mesh(&path, &ImportOptions::default()).unwrap();
        let t2 = Instant::now();
        let bytes: u64 = files.iter().map(|f| std::fs::metadata(f).map_or(0, |m| m.len())).sum();
        println!(
            "{name}: write {:.3} s, read {:.3} s, {:.1} MB",
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            bytes as f64 / 1e6
        );
        assert!(r.warnings.is_empty(), "{name}: {:?}", r.warnings);
        assert_eq!(r.mesh.triangle_count(), m.triangle_count(), "{name}");
        assert_eq!(r.mesh.vertex_count(), m.vertex_count(), "{name}");
        assert_eq!(r.mesh.volume(), volume, "{name}");
        for f in files {
            let _ = std::fs::remove_file(f);
        }
    }
}
