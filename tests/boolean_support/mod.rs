//! Shared by the kernel's integration tests: a revolved-body generator independent of
//! `lathe::revolve` (same topology, raw `sin`/`cos`, any phase) and the exact frustum-sum volume.

#![allow(dead_code)]

use std::f64::consts::PI;

use glam::DVec3;
use lathe::{Mesh, SourceTag};

/// A body of revolution around +Y with `n` segments: `profile` runs counter-clockwise in the (r, h)
/// half-plane from a point on the axis to a point on the axis; a point (r, h) at angle θ maps to
/// (r cos θ, h, −r sin θ), θ = phase + 2πk/n. Same topology as `lathe::revolve`: rings, fan caps with
/// a centre vertex on the axis.
pub fn revolved(profile: &[(f64, f64)], n: usize, phase: f64, tag: u32) -> Mesh {
    let mut positions = Vec::new();
    // Per profile point: first vertex index, and whether it is a single axis vertex.
    let mut first = Vec::new();
    for &(r, h) in profile {
        first.push((positions.len() as u32, r == 0.0));
        if r == 0.0 {
            positions.push(DVec3::new(0.0, h, 0.0));
        } else {
            for k in 0..n {
                let t = phase + 2.0 * PI * k as f64 / n as f64;
                positions.push(DVec3::new(r * t.cos(), h, -r * t.sin()));
            }
        }
    }
    let at = |i: usize, k: usize| -> u32 {
        let (f, axis) = first[i];
        if axis {
            f
        } else {
            f + (k % n) as u32
        }
    };
    let mut triangles = Vec::new();
    for i in 0..profile.len() - 1 {
        for k in 0..n {
            let (p0, p1, q0, q1) = (at(i, k), at(i, k + 1), at(i + 1, k), at(i + 1, k + 1));
            if p0 != p1 {
                triangles.push([p0, p1, q1]);
            }
            if q0 != q1 {
                triangles.push([p0, q1, q0]);
            }
        }
    }
    Mesh::from_triangles(positions, triangles, SourceTag(tag))
}

/// Exact volume of the N-gon body of `profile`: Σ over segments of the frustum formula.
pub fn analytic(profile: &[(f64, f64)], n: usize) -> f64 {
    let k = n as f64 / 2.0 * (2.0 * PI / n as f64).sin();
    profile
        .windows(2)
        .map(|w| {
            let ((r1, h1), (r2, h2)) = (w[0], w[1]);
            k * (h2 - h1) / 3.0 * (r1 * r1 + r1 * r2 + r2 * r2)
        })
        .sum()
}
