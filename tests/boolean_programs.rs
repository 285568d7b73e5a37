//! Booleans as a modelling session makes them: CSG programs of primitives (boxes, cylinders, cones,
//! spheres, rings) under rigid motions (none, quarter turns, multiples of 15°, any angle; dyadic
//! translations or none), each step combining the result so far with one more body, as an OpenSCAD
//! model or a Blender modifier stack does. A result is an operand of the next step, so every ulp-wide
//! sliver the rounding of one step leaves is cut again by the next.
//!
//! Every step runs all three operations on the same pair. Each result is a valid solid, and where
//! all three succeed their volumes satisfy vol(A ∪ B) + vol(A ∩ B) = vol(A) + vol(B) and
//! vol(A − B) = vol(A) − vol(A ∩ B): a wrong labelling or a merge that moves a point moves a volume
//! by far more than rounding. A failure must be an error, and errors stay rare.

use glam::{DMat4, DVec3};
use lathe::cases::{profiles, SplitMix64};
use lathe::mesh::{cuboid, SourceTag};
use lathe::revolve::{revolve, RevolveOptions};
use lathe::{boolean, Mesh, Op};

/// A body revolved from the profile through `points` (r, h), with `segments`.
fn revolved(points: &[(f64, f64)], segments: u32) -> Mesh {
    revolve(&profiles::open(points), &RevolveOptions::with_segments(segments)).unwrap_or_else(|e| panic!("{e}"))
}

/// A random primitive centred near the origin, sizes dyadic in [1/4, 1].
fn primitive(rng: &mut SplitMix64) -> Mesh {
    let segments = [8, 12, 16, 24, 32, 48][rng.index(6)];
    let kind = rng.index(5);
    let mut size = || rng.dyadic(0.25, 1.0, 4);
    match kind {
        0 => {
            let half = DVec3::new(size(), size(), size());
            cuboid(-half, half, SourceTag(1))
        }
        1 => {
            let (r, h) = (0.7 * size(), 1.5 * size());
            revolved(&[(0.0, -h), (r, -h), (r, h), (0.0, h)], segments)
        }
        2 => {
            let (r, h) = (size(), size());
            revolved(&[(0.0, -h), (r, -h), (0.0, h)], segments)
        }
        3 => {
            let r = size();
            let k = segments / 2;
            let arc: Vec<(f64, f64)> = (0..=k)
                .map(|i| {
                    let a = std::f64::consts::PI * f64::from(i) / f64::from(k) - std::f64::consts::FRAC_PI_2;
                    (if i == 0 || i == k { 0.0 } else { r * a.cos() }, r * a.sin())
                })
                .collect();
            revolved(&arc, segments)
        }
        _ => {
            // A ring of square section: a closed profile off the axis.
            let (r, w) = (size(), 0.2 * size());
            let ring = lathe::profile::Profile {
                points: [(r - w, -w), (r + w, -w), (r + w, w), (r - w, w)]
                    .iter()
                    .map(|&(r, h)| profiles::pt(r, h))
                    .collect(),
                closed: true,
            };
            revolve(&ring, &RevolveOptions::with_segments(segments)).unwrap_or_else(|e| panic!("{e}"))
        }
    }
}

/// A random rigid motion: rotations about Z, Y and X by none, a quarter turn, a multiple of 15° or any
/// angle each, then a dyadic translation (or none).
fn motion(rng: &mut SplitMix64) -> DMat4 {
    let angle = |rng: &mut SplitMix64| match rng.index(4) {
        0 => 0.0,
        1 => 90.0 * rng.index(4) as f64,
        2 => 15.0 * rng.index(24) as f64,
        _ => rng.range_f64(0.0, 360.0),
    };
    let (z, y, x) = (angle(rng), angle(rng), angle(rng));
    let t = if rng.chance(0.3) {
        DVec3::ZERO
    } else {
        DVec3::new(rng.dyadic(-0.5, 0.5, 3), rng.dyadic(-0.5, 0.5, 3), rng.dyadic(-0.5, 0.5, 3))
    };
    DMat4::from_translation(t)
        * DMat4::from_rotation_z(z.to_radians())
        * DMat4::from_rotation_y(y.to_radians())
        * DMat4::from_rotation_x(x.to_radians())
}

/// What the programs of one seed range gave.
#[derive(Default)]
struct Tally {
    steps: usize,
    errors: Vec<String>,
    wrong: Vec<String>,
}

/// Runs `programs` programs of up to `steps` steps each, from `seed`.
fn run(seed: u64, programs: u64, steps: usize) -> Tally {
    let mut tally = Tally::default();
    for p in 0..programs {
        let mut rng = SplitMix64::new(seed.wrapping_mul(1_000_003).wrapping_add(p));
        let mut current = primitive(&mut rng).transformed(&motion(&mut rng));
        for k in 0..steps {
            let body = primitive(&mut rng).transformed(&motion(&mut rng));
            let next = rng.index(3);
            let results = [Op::Union, Op::Intersection, Op::Difference].map(|op| boolean(&current, &body, op));
            tally.steps += 1;
            let at = format!("program {p} of seed {seed}, step {k}");
            for (op, r) in ["union", "intersection", "difference"].iter().zip(&results) {
                match r {
                    Err(e) => tally.errors.push(format!("{at}, {op}: {e}")),
                    Ok(m) => {
                        // A solid, its volume not below zero by more than the float sum's own
                        // rounding (an ulp-thin sliver where the bodies touch has a volume of 10⁻³³,
                        // either sign, however it is oriented).
                        let v = m.validity();
                        let noise = 1e-15 * current.volume().abs().max(body.volume().abs());
                        if !(v.closed()
                            && v.manifold()
                            && v.oriented()
                            && v.degenerate_triangles == 0
                            && v.volume >= -noise)
                        {
                            tally.wrong.push(format!("{at}, {op}: not a solid: {v:?}"));
                        }
                    }
                }
            }
            if let [Ok(u), Ok(i), Ok(d)] = &results {
                let (va, vb) = (current.volume(), body.volume());
                let (vu, vi, vd) = (u.volume(), i.volume(), d.volume());
                let tolerance = 1e-9 * va.abs().max(vb.abs());
                if (vu + vi - va - vb).abs() > tolerance || (vd - va + vi).abs() > tolerance {
                    tally.wrong.push(format!(
                        "{at}: volumes A {va} B {vb}: A∪B + A∩B − A − B = {:e}, A−B − A + A∩B = {:e}",
                        vu + vi - va - vb,
                        vd - va + vi
                    ));
                }
            }
            match &results[next] {
                Ok(m) if !m.triangles.is_empty() => current = m.clone(),
                _ => break,
            }
        }
    }
    tally
}

/// Seeds 1–12 and 25, 59, 63, 66, 71, 25 programs of 5 steps each (about 1,900 steps of three
/// operations). The last five are among the first hundred seeds those where, before merges of points
/// were bounded by the model's resolution, a step gave a valid solid of the wrong volume (6 steps
/// here, off by up to 2·10⁻², all from one cause: a crossing placed on two edges of an ulp-wide sliver
/// of the result so far was merged into the sliver's far corner).
#[test]
fn csg_programs_give_right_volumes_or_errors() {
    let mut all = Tally::default();
    for seed in (1..=12).chain([25, 59, 63, 66, 71]) {
        let t = run(seed, 25, 5);
        all.steps += t.steps;
        all.errors.extend(t.errors);
        all.wrong.extend(t.wrong);
    }
    eprintln!("{} steps, {} errors, {} wrong", all.steps, all.errors.len(), all.wrong.len());
    for e in &all.errors {
        eprintln!("  {e}");
    }
    assert!(all.wrong.is_empty(), "{} wrong results:\n{}", all.wrong.len(), all.wrong.join("\n"));
    // Errors: the rounding of one step's slivers can still defeat the next (5 of the 5,757
    // operations when this test was written); many more would be a regression.
    assert!(all.errors.len() * 100 <= 3 * all.steps, "{} errors in {} steps", all.errors.len(), all.steps);
}
