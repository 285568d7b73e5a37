//! Seeded random boolean cases: revolved bodies (equal and unequal segment counts, shared and offset
//! phases), spheres, rotated and offset cubes. Every result must be a solid and satisfy the volume
//! identities.

mod boolean_support;

use std::f64::consts::PI;

use boolean_support::revolved;
use glam::{DMat4, DVec3};
use lathe::{boolean, Mesh, Op, SourceTag};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    /// Uniform in [0, 1) on a grid of 1/64 (binary fractions keep many coincidences exact).
    fn grid(&mut self) -> f64 {
        (self.next() % 64) as f64 / 64.0
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random star-shaped profile: heights increasing, radii in (0.25, 1.25].
fn random_profile(rng: &mut Rng) -> Vec<(f64, f64)> {
    let k = 2 + (rng.next() % 4) as usize;
    let mut h = rng.grid() - 0.5;
    let mut p = vec![(0.0, h)];
    for _ in 0..k {
        p.push((0.25 + rng.grid(), h));
        h += 0.25 + rng.grid();
    }
    let last = p[p.len() - 1].1;
    p.push((0.25 + rng.grid(), last.max(h - 0.25)));
    let top = p[p.len() - 1].1;
    p.push((0.0, top));
    p.dedup();
    p
}

fn check(a: &Mesh, b: &Mesh, what: &str) {
    let mut vol = [0.0; 3];
    for (i, op) in [Op::Union, Op::Intersection, Op::Difference].into_iter().enumerate() {
        let m = boolean(a, b, op).unwrap_or_else(|e| panic!("{what} {op:?}: {e}"));
        let v = m.validity();
        assert!(v.closed() && v.manifold() && v.oriented() && v.degenerate_triangles == 0, "{what} {op:?}: {v:?}");
        assert!(v.volume >= 0.0, "{what} {op:?}: volume {}", v.volume);
        let crossings = lathe::mesh::self_intersections(&m, Some(1));
        assert!(crossings.is_empty(), "{what} {op:?}: self-intersecting triangles {crossings:?}");
        vol[i] = v.volume;
    }
    let (va, vb) = (a.volume(), b.volume());
    let scale = va + vb;
    assert!(
        ((vol[0] + vol[1]) - (va + vb)).abs() <= 1e-12 * scale,
        "{what}: union + intersection {vol:?} vs {va} + {vb}"
    );
    assert!((vol[2] - (va - vol[1])).abs() <= 1e-12 * scale, "{what}: difference {vol:?} vs {va}");
}

#[test]
fn random_coaxial_revolved_pairs() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for case in 0..60 {
        let pa = random_profile(&mut rng);
        let pb = random_profile(&mut rng);
        let na = 3 + (rng.next() % 30) as usize;
        let nb = if rng.next().is_multiple_of(2) { na } else { 3 + (rng.next() % 30) as usize };
        let phase = match rng.next() % 3 {
            0 => 0.0,
            1 => PI / nb as f64,
            _ => rng.unit(),
        };
        let a = revolved(&pa, na, 0.0, 1);
        let b = revolved(&pb, nb, phase, 2);
        check(&a, &b, &format!("case {case}: {pa:?} n {na} / {pb:?} n {nb} phase {phase}"));
    }
}

#[test]
fn random_offset_spheres_and_tilted_bodies() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let sphere = |n: usize, tag| {
        let profile: Vec<(f64, f64)> = (0..=n / 2)
            .map(|i| ((PI * i as f64 / (n / 2) as f64).sin(), -(PI * i as f64 / (n / 2) as f64).cos()))
            .collect();
        let mut profile = profile;
        profile[0].0 = 0.0;
        let last = profile.len() - 1;
        profile[last].0 = 0.0;
        revolved(&profile, n, 0.0, tag)
    };
    for case in 0..16 {
        let n = 8 + (rng.next() % 24) as usize;
        let a = sphere(n, 1);
        let offset = DVec3::new(rng.grid(), rng.grid(), rng.grid());
        let rot =
            DMat4::from_axis_angle(DVec3::new(rng.unit(), rng.unit(), rng.unit() + 0.1).normalize(), rng.unit() * PI);
        let b = sphere(n, 2).transformed(&(DMat4::from_translation(offset) * rot));
        check(&a, &b, &format!("sphere case {case}: n {n} offset {offset}"));
        let c = sphere(n, 3).transformed(&DMat4::from_translation(offset));
        check(&a, &c, &format!("translated sphere case {case}: n {n} offset {offset}"));
    }
}

fn boxed(lo: [i32; 3], hi: [i32; 3], tag: u32) -> Mesh {
    let p: Vec<DVec3> = (0..8)
        .map(|i| {
            let pick = |bit: usize, k: usize| if (i >> bit) & 1 == 1 { hi[k] } else { lo[k] } as f64;
            DVec3::new(pick(0, 0), pick(1, 1), pick(2, 2))
        })
        .collect();
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut t = Vec::new();
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    Mesh::from_triangles(p, t, SourceTag(tag))
}

/// Chains of unions, intersections and differences of grid boxes (every face coplanar with others,
/// every edge touching others) against exact voxel counts.
#[test]
fn grid_box_chains_match_voxel_counts() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    const G: usize = 4;
    let (mut nonempty, mut empty) = (0, 0);
    for case in 0..40 {
        let mut occupied = [[[false; G]; G]; G];
        let mut mesh = Mesh::new();
        for step in 0..5 {
            let mut lo = [0i32; 3];
            let mut hi = [0i32; 3];
            for k in 0..3 {
                let (x, y) = ((rng.next() % (G as u64 + 1)) as i32, (rng.next() % (G as u64 + 1)) as i32);
                lo[k] = x.min(y);
                hi[k] = x.max(y).max(x.min(y) + 1).min(G as i32);
                if lo[k] == hi[k] {
                    lo[k] -= 1;
                }
            }
            let op = if step == 0 {
                Op::Union
            } else {
                [Op::Union, Op::Difference, Op::Intersection][(rng.next() % 3) as usize]
            };
            let b = boxed(lo, hi, step);
            mesh =
                boolean(&mesh, &b, op).unwrap_or_else(|e| panic!("case {case} step {step} {op:?} {lo:?}-{hi:?}: {e}"));
            for (x, plane) in occupied.iter_mut().enumerate() {
                for (y, row) in plane.iter_mut().enumerate() {
                    for (z, cell) in row.iter_mut().enumerate() {
                        let inside = (0..3).all(|k| {
                            let c = [x, y, z][k] as i32;
                            lo[k] <= c && c < hi[k]
                        });
                        *cell = match op {
                            Op::Union => *cell || inside,
                            Op::Intersection => *cell && inside,
                            Op::Difference => *cell && !inside,
                        };
                    }
                }
            }
            let count = occupied.iter().flatten().flatten().filter(|&&c| c).count() as f64;
            let v = mesh.validity();
            assert!(
                v.closed() && v.manifold() && v.oriented() && v.degenerate_triangles == 0,
                "case {case} step {step}: {v:?}"
            );
            assert_eq!(v.volume, count, "case {case} step {step} {op:?} {lo:?}-{hi:?}");
            if count > 0.0 {
                nonempty += 1;
            } else {
                empty += 1;
            }
        }
    }
    // The generator must exercise both outcomes.
    assert!(nonempty > 50 && empty > 5, "{nonempty} non-empty, {empty} empty results");
}
