//! Small known meshes for unit tests.

use glam::DVec3;

use super::{Mesh, SourceTag};

/// An axis-aligned cube with edge `s`, corner at the origin, outward, 12 triangles.
pub fn cube(s: f64) -> Mesh {
    cube_at(DVec3::ZERO, s)
}

/// An axis-aligned cube with edge `s` and minimum corner `o`.
pub fn cube_at(o: DVec3, s: f64) -> Mesh {
    super::cuboid(o, o + DVec3::splat(s), SourceTag(0))
}

/// A square torus (a square tube around a square hole): genus 1, closed, outward, 32 triangles.
pub fn square_torus() -> Mesh {
    // Outer 3x3 square minus inner 1x1 square, extruded 1 in z.
    let outer = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [0.0, 3.0]];
    let inner = [[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]];
    let mut p = Vec::new();
    for z in [0.0, 1.0] {
        for q in outer.iter().chain(inner.iter()) {
            p.push(DVec3::new(q[0], q[1], z));
        }
    }
    // Index: ring r (0 outer, 1 inner), corner k, level z -> z*8 + r*4 + k.
    let v = |z: u32, r: u32, k: u32| z * 8 + r * 4 + (k % 4);
    let mut t = Vec::new();
    for k in 0..4 {
        // Bottom (z=0, normal -z) and top (z=1, normal +z) annulus quads.
        let (o0, o1, i0, i1) = (v(0, 0, k), v(0, 0, k + 1), v(0, 1, k), v(0, 1, k + 1));
        t.push([o0, i1, o1]);
        t.push([o0, i0, i1]);
        let (o0, o1, i0, i1) = (v(1, 0, k), v(1, 0, k + 1), v(1, 1, k), v(1, 1, k + 1));
        t.push([o0, o1, i1]);
        t.push([o0, i1, i0]);
        // Outer wall (normal away from centre) and inner wall (normal towards centre).
        let (a, b, c, d) = (v(0, 0, k), v(0, 0, k + 1), v(1, 0, k + 1), v(1, 0, k));
        t.push([a, b, c]);
        t.push([a, c, d]);
        let (a, b, c, d) = (v(0, 1, k), v(0, 1, k + 1), v(1, 1, k + 1), v(1, 1, k));
        t.push([a, c, b]);
        t.push([a, d, c]);
    }
    Mesh::from_triangles(p, t, SourceTag(0))
}

/// A deterministic pseudo-random point in [-1, 1)³ times `s`, advancing `seed` (a linear
/// congruential step per coordinate).
pub fn random_point(seed: &mut u64, s: f64) -> DVec3 {
    let mut next = || {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    DVec3::new(next(), next(), next()) * s
}
