//! Shapes and comparisons shared by the `io_*` integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::DVec3;
use lathe::mesh::Normals;
use lathe::{Material, Mesh, SourceTag};

/// A closed body of revolution: `profile` runs from the axis (r = 0) out and back to the axis,
/// revolved with `n` segments; `f32` rounds every coordinate to f32 first. Outward, genus 0.
pub fn revolved(profile: &[(f64, f64)], n: usize, offset: DVec3, f32: bool, tag: SourceTag) -> Mesh {
    let round = |x: f64| if f32 { x as f32 as f64 } else { x };
    let mut positions = vec![DVec3::new(round(offset.x), round(profile[0].1 + offset.y), round(offset.z))];
    let inner = &profile[1..profile.len() - 1];
    for &(r, h) in inner {
        for j in 0..n {
            let a = std::f64::consts::TAU * j as f64 / n as f64;
            positions.push(DVec3::new(
                round(r * a.cos() + offset.x),
                round(h + offset.y),
                round(-r * a.sin() + offset.z),
            ));
        }
    }
    let top = positions.len() as u32;
    let last = profile[profile.len() - 1];
    positions.push(DVec3::new(round(offset.x), round(last.1 + offset.y), round(offset.z)));
    let ring = |i: usize, j: usize| (1 + i * n + j % n) as u32;
    let mut triangles = Vec::new();
    for j in 0..n {
        triangles.push([0, ring(0, j + 1), ring(0, j)]);
        for i in 0..inner.len() - 1 {
            triangles.push([ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)]);
            triangles.push([ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)]);
        }
        triangles.push([top, ring(inner.len() - 1, j), ring(inner.len() - 1, j + 1)]);
    }
    let m = Mesh::from_triangles(positions, triangles, tag);
    if m.volume() < 0.0 {
        m.flipped()
    } else {
        m
    }
}

/// A cylinder of radius `r`, height `h` (bottom at `offset`), `n` segments.
pub fn cylinder(r: f64, h: f64, n: usize, offset: DVec3, f32: bool, tag: SourceTag) -> Mesh {
    revolved(&[(0.0, 0.0), (r, 0.0), (r, h), (0.0, h)], n, offset, f32, tag)
}

/// A sphere-like body of radius `r` with `rings` latitude rings.
pub fn ball(r: f64, rings: usize, n: usize, offset: DVec3, f32: bool, tag: SourceTag) -> Mesh {
    let profile: Vec<(f64, f64)> = (0..=rings + 1)
        .map(|i| {
            let t = std::f64::consts::PI * i as f64 / (rings + 1) as f64;
            (if i == 0 || i == rings + 1 { 0.0 } else { r * t.sin() }, -r * t.cos())
        })
        .collect();
    revolved(&profile, n, offset, f32, tag)
}

/// Smooth per-corner normals: the unit vector from `centre` to each corner.
pub fn radial_normals(mut m: Mesh, centre: DVec3) -> Mesh {
    let vectors = m.positions.iter().map(|p| (*p - centre).normalize()).collect();
    m.normals = Some(Normals { vectors, triangles: m.triangles.clone() });
    m
}

/// Two disjoint bodies with two materials (one translucent, a name with a space), not f32-rounded
/// unless asked.
pub fn two_bodies(f32: bool) -> Mesh {
    let mut m = ball(1.0, 7, 24, DVec3::ZERO, f32, SourceTag(3));
    m.materials.insert(SourceTag(3), Material { name: "red".into(), color: [0.8, 0.1, 0.05, 1.0] });
    let mut c = cylinder(0.5, 2.0, 16, DVec3::new(3.0, -1.0, 0.25), f32, SourceTag(7));
    c.materials.insert(SourceTag(7), Material { name: "blue glass".into(), color: [0.1, 0.2, 0.9, 0.5] });
    m.append(&c);
    m
}

/// The material key a triangle carries through a format: its colour's bits (names may be
/// sanitised by a format, so they are compared apart).
pub type Look = [u32; 4];

/// Triangles as position triples rotated to start at their smallest corner (keeps orientation),
/// each with its material look when `with_look`, sorted.
pub fn triangle_set(m: &Mesh, with_look: bool) -> Vec<([[u64; 3]; 3], Option<Look>)> {
    let mut out: Vec<_> = (0..m.triangle_count())
        .map(|t| {
            let c = m.corners(t).map(|p| p.to_array().map(f64::to_bits));
            let k = (0..3).min_by_key(|&k| c[k]).unwrap();
            let tri = [c[k], c[(k + 1) % 3], c[(k + 2) % 3]];
            let look = with_look.then(|| {
                let mat = m.materials.get(&m.tags[t]).cloned().unwrap_or_default();
                mat.color.map(f32::to_bits)
            });
            (tri, look)
        })
        .collect();
    out.sort();
    out
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lathe-io-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The repository root.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs a node helper script from `tests/js`; fails (never skips) when node or the npm packages
/// are missing.
pub fn node(script: &str, args: &[&Path]) -> (i32, String) {
    let script = root().join("tests/js").join(script);
    let out = Command::new("node").arg(&script).args(args).output().unwrap_or_else(|e| {
        panic!("cannot run `node` ({e}): install Node.js and run `bash tests/run.sh` to get the test tools")
    });
    let code = out.status.code().unwrap_or(-1);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_ne!(
        code,
        2,
        "{} could not run: {stderr}\nrun `bash tests/run.sh` to install tests/node_modules",
        script.display()
    );
    (code, String::from_utf8_lossy(&out.stdout).into_owned())
}
