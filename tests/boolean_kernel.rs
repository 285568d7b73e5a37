//! Integration tests of the exact boolean kernel: guarantees, identities, degenerate configurations,
//! analytic volumes of coaxial revolved bodies, and bad input.

mod boolean_support;

use std::f64::consts::PI;

use boolean_support::{analytic, revolved};
use glam::{DMat4, DVec3};
use lathe::{boolean, boolean_n, BooleanError, Mesh, Op, SourceTag};

fn cylinder(r: f64, h1: f64, h2: f64) -> Vec<(f64, f64)> {
    vec![(0.0, h1), (r, h1), (r, h2), (0.0, h2)]
}

fn cube_at(o: DVec3, s: f64) -> Mesh {
    lathe::mesh::cuboid(o, o + DVec3::splat(s), SourceTag(0))
}

/// The output guarantees: a solid (closed, manifold, oriented, no zero-area triangle) or empty.
fn assert_solid(m: &Mesh, what: &str) {
    let v = m.validity();
    assert!(v.closed() && v.manifold() && v.oriented(), "{what}: not a solid: {v:?}");
    assert_eq!(v.degenerate_triangles, 0, "{what}: zero-area triangles");
    assert!(v.volume >= 0.0, "{what}: negative volume {}", v.volume);
    assert_eq!(v.unused_vertices, 0, "{what}: unused vertices");
    let crossings = lathe::mesh::self_intersections(m, Some(1));
    assert!(crossings.is_empty(), "{what}: self-intersecting triangles {crossings:?}");
    assert!(m.normals.is_none());
}

fn run(a: &Mesh, b: &Mesh, op: Op) -> Mesh {
    let m = boolean(a, b, op).unwrap_or_else(|e| panic!("{op:?} failed: {e}"));
    assert_solid(&m, &format!("{op:?}"));
    m
}

fn rel(x: f64, y: f64) -> f64 {
    if y == 0.0 {
        x.abs()
    } else {
        ((x - y) / y).abs()
    }
}

/// All three operations with their expected volumes, plus the two identities.
fn check_volumes(a: &Mesh, b: &Mesh, union: f64, inter: f64, diff: f64, tol: f64) -> [Mesh; 3] {
    let u = run(a, b, Op::Union);
    let i = run(a, b, Op::Intersection);
    let d = run(a, b, Op::Difference);
    let (vu, vi, vd) = (u.volume(), i.volume(), d.volume());
    assert!(rel(vu, union) <= tol, "union {vu} expected {union}");
    assert!(rel(vi, inter) <= tol || (inter == 0.0 && i.is_empty()), "intersection {vi} expected {inter}");
    assert!(rel(vd, diff) <= tol, "difference {vd} expected {diff}");
    let (va, vb) = (a.volume(), b.volume());
    assert!(rel(vu + vi, va + vb) <= tol, "vol(A∪B) + vol(A∩B) = {} vs {}", vu + vi, va + vb);
    assert!(rel(vd, va - vi) <= tol.max(1e-15), "vol(A−B) = {vd} vs {}", va - vi);
    [u, i, d]
}

#[test]
fn coaxial_cylinders_with_equal_segments_offset_along_axis() {
    let n = 64;
    let a = revolved(&cylinder(1.0, 0.0, 2.0), n, 0.0, 1);
    let b = revolved(&cylinder(1.0, 1.0, 3.0), n, 0.0, 2);
    let v = |h1, h2| analytic(&cylinder(1.0, h1, h2), n);
    let [u, _, d] = check_volumes(&a, &b, v(0.0, 3.0), v(1.0, 2.0), v(0.0, 1.0), 1e-12);
    assert_eq!(u.validity().genus, Some(0));
    assert_eq!(d.validity().components, 1);
    // Tags survive: the union carries faces of both bodies.
    assert!(u.tags.contains(&SourceTag(1)) && u.tags.contains(&SourceTag(2)));
}

#[test]
fn coaxial_bodies_sharing_a_cap_plane() {
    let n = 48;
    let a = revolved(&cylinder(1.0, 0.0, 2.0), n, 0.0, 1);
    let b = revolved(&cylinder(0.5, 0.0, 3.0), n, 0.0, 2);
    let v = |r, h1, h2| analytic(&cylinder(r, h1, h2), n);
    check_volumes(
        &a,
        &b,
        v(1.0, 0.0, 2.0) + v(0.5, 2.0, 3.0),
        v(0.5, 0.0, 2.0),
        v(1.0, 0.0, 2.0) - v(0.5, 0.0, 2.0),
        1e-12,
    );
}

#[test]
fn coaxial_cylinder_minus_frustum_and_cone_is_analytic() {
    // The benchmark pair: cylinder (0,0)(1,0)(1,2)(0,2) and profile (0,−0.5)(0.6,−0.5)(1.2,1.0)(0,2.5).
    for n in [16, 100] {
        let a = revolved(&cylinder(1.0, 0.0, 2.0), n, 0.0, 1);
        let pb = [(0.0, -0.5), (0.6, -0.5), (1.2, 1.0), (0.0, 2.5)];
        let b = revolved(&pb, n, 0.0, 2);
        // Cross-section radius of the intersection: min(1, r_B(h)) on [0, 2]; r_B = 1 at h = 0.5 and 1.25.
        let inter = analytic(&[(0.0, 0.0), (0.8, 0.0), (1.0, 0.5), (1.0, 1.25), (0.4, 2.0), (0.0, 2.0)], n);
        let (va, vb) = (analytic(&cylinder(1.0, 0.0, 2.0), n), analytic(&pb, n));
        check_volumes(&a, &b, va + vb - inter, inter, va - inter, 1e-12);
    }
}

#[test]
fn coaxial_frustum_crossing_a_cylinder_is_analytic() {
    let n = 40;
    let a = revolved(&cylinder(1.0, 0.0, 2.0), n, 0.0, 1);
    let pb = [(0.0, 0.5), (1.5, 0.5), (0.75, 2.0), (0.5, 2.5), (0.0, 2.5)];
    let b = revolved(&pb, n, 0.0, 2);
    // r_B(h) = 1.5 − 0.5 (h − 0.5) on [0.5, 2.5]: 1 at h = 1.5, 0.75 at h = 2.
    let inter = analytic(&[(0.0, 0.5), (1.0, 0.5), (1.0, 1.5), (0.75, 2.0), (0.0, 2.0)], n);
    let (va, vb) = (analytic(&cylinder(1.0, 0.0, 2.0), n), analytic(&pb, n));
    check_volumes(&a, &b, va + vb - inter, inter, va - inter, 1e-12);
}

#[test]
fn identical_operands_give_themselves_and_empty_difference() {
    let a = revolved(&cylinder(1.0, 0.0, 1.0), 24, 0.0, 1);
    let u = run(&a, &a, Op::Union);
    let i = run(&a, &a, Op::Intersection);
    let d = run(&a, &a, Op::Difference);
    assert!(rel(u.volume(), a.volume()) < 1e-14);
    assert!(rel(i.volume(), a.volume()) < 1e-14);
    assert_eq!(u.triangle_count(), a.triangle_count());
    assert!(d.is_empty());
    let c = cube_at(DVec3::ZERO, 1.0);
    assert!(run(&c, &c, Op::Difference).is_empty());
    assert_eq!(run(&c, &c, Op::Union).volume(), 1.0);
}

#[test]
fn nested_bodies_keep_the_inner_surface_as_a_cavity() {
    let big = cube_at(DVec3::ZERO, 4.0);
    let small =
        revolved(&cylinder(1.0, 1.0, 3.0), 32, 0.3, 2).transformed(&DMat4::from_translation(DVec3::new(2.0, 0.0, 2.0)));
    let (vb, vs) = (big.volume(), small.volume());
    let [u, i, d] = check_volumes(&big, &small, vb, vs, vb - vs, 1e-14);
    assert_eq!(u.triangle_count(), big.triangle_count());
    assert_eq!(i.triangle_count(), small.triangle_count());
    assert_eq!(d.validity().components, 2);
    // The other way round: small − big is empty, big ∩ small is small.
    assert!(run(&small, &big, Op::Difference).is_empty());
}

#[test]
fn disjoint_bodies() {
    let a = cube_at(DVec3::ZERO, 1.0);
    let b = cube_at(DVec3::new(3.0, 0.5, 0.0), 1.0);
    let [u, i, d] = check_volumes(&a, &b, 2.0, 0.0, 1.0, 0.0);
    assert_eq!(u.validity().components, 2);
    assert!(i.is_empty());
    assert_eq!(d.triangle_count(), 12);
}

#[test]
fn cubes_touching_at_a_face_fuse() {
    let a = cube_at(DVec3::ZERO, 1.0);
    let b = cube_at(DVec3::new(1.0, 0.0, 0.0), 1.0);
    let [u, i, _] = check_volumes(&a, &b, 2.0, 0.0, 1.0, 0.0);
    assert_eq!(u.validity().components, 1);
    assert_eq!(u.validity().genus, Some(0));
    assert!(i.is_empty());
    // Partly overlapping contact face (offset by a binary fraction).
    let c = cube_at(DVec3::new(1.0, 0.25, 0.5), 1.0);
    check_volumes(&a, &c, 2.0, 0.0, 1.0, 0.0);
}

#[test]
fn cubes_touching_at_an_edge_are_split_into_manifold_pieces() {
    let a = cube_at(DVec3::ZERO, 1.0);
    let b = cube_at(DVec3::new(1.0, 1.0, 0.0), 1.0);
    let [u, _, _] = check_volumes(&a, &b, 2.0, 0.0, 1.0, 0.0);
    assert_eq!(u.validity().components, 2);
}

#[test]
fn cubes_touching_at_a_vertex() {
    let a = cube_at(DVec3::ZERO, 1.0);
    let b = cube_at(DVec3::ONE, 1.0);
    let [u, _, _] = check_volumes(&a, &b, 2.0, 0.0, 1.0, 0.0);
    assert_eq!(u.validity().components, 2);
}

#[test]
fn vertex_exactly_on_a_face() {
    let a = cube_at(DVec3::ZERO, 1.0);
    // A tetrahedron standing on its apex at the centre of the cube's top face.
    let p = vec![
        DVec3::new(0.5, 0.5, 1.0),
        DVec3::new(0.0, 0.0, 2.0),
        DVec3::new(1.0, 0.0, 2.0),
        DVec3::new(0.5, 1.0, 2.0),
    ];
    let tet = Mesh::from_triangles(p, vec![[0, 2, 1], [0, 3, 2], [0, 1, 3], [1, 2, 3]], SourceTag(3));
    let vt = tet.volume();
    assert!(vt > 0.0);
    check_volumes(&a, &tet, 1.0 + vt, 0.0, 1.0, 1e-15);
    // Pushed down by a quarter: the apex is inside, the cut is exact.
    let sunk = tet.transformed(&DMat4::from_translation(DVec3::new(0.0, 0.0, -0.25)));
    let inter = vt / 64.0; // similar tetrahedron scaled by 1/4
    check_volumes(&a, &sunk, 1.0 + vt - inter, inter, 1.0 - inter, 1e-12);
}

#[test]
fn edges_crossing_exactly_in_shared_planes() {
    // Both cubes span z ∈ [0, 1]: top and bottom faces are coplanar and their edges cross exactly.
    let a = cube_at(DVec3::ZERO, 1.0);
    let b = cube_at(DVec3::new(0.5, 0.5, 0.0), 1.0);
    check_volumes(&a, &b, 1.75, 0.25, 0.75, 0.0);
}

/// Cubes overlapping along an edge by δ = 2⁻⁴¹ … 2⁻⁵²: every point of the exact answer is
/// representable, so each result holds exactly the exact answer's corners. Points within the
/// assembler's rounding resolution (2⁻⁴² of the model) of each other used to be joined as a needle
/// even when both were exact: at δ = 2⁻⁵⁰ the intersection vanished, the difference's notch became
/// a moved corner (volume 1 − 2⁻⁵⁰) and the union failed with a zero-area triangle.
#[test]
fn cubes_overlapping_by_a_few_ulps_keep_every_exact_corner() {
    let a = cube_at(DVec3::ZERO, 1.0);
    let corners = |lo: DVec3, hi: DVec3| -> Vec<[u64; 3]> {
        let mut c: Vec<[u64; 3]> = (0..8)
            .map(|i| {
                let pick = |k: usize, l: f64, h: f64| if i >> k & 1 == 1 { h } else { l };
                [pick(0, lo.x, hi.x), pick(1, lo.y, hi.y), pick(2, lo.z, hi.z)].map(f64::to_bits)
            })
            .collect();
        c.sort_unstable();
        c
    };
    let bits = |m: &Mesh| -> Vec<[u64; 3]> {
        let mut p: Vec<[u64; 3]> = m.positions.iter().map(|p| p.to_array().map(f64::to_bits)).collect();
        p.sort_unstable();
        p.dedup();
        p
    };
    for e in [41, 44, 47, 50, 51, 52] {
        let d = 2f64.powi(-e);
        let lo = DVec3::new(1.0 - d, 1.0 - d, 0.0);
        let b = lathe::mesh::cuboid(lo, DVec3::new(2.0, 2.0, 1.0), SourceTag(1));
        let [u, i, diff] = check_volumes(&a, &b, 2.0 + 2.0 * d, d * d, 1.0 - d * d, 1e-15);
        // The overlap box's corners, and points of its edges where the cubes' diagonals cross them.
        let got = bits(&i);
        assert!(corners(lo, DVec3::ONE).iter().all(|c| got.contains(c)), "2^-{e}: the overlap box's corners");
        assert!(i.positions.iter().all(|p| p.cmpge(lo).all() && p.cmple(DVec3::ONE).all()), "2^-{e}: inside the box");
        let has = |m: &Mesh, p: DVec3| m.positions.contains(&p);
        for z in [0.0, 1.0] {
            let (notch, side_x, side_y) =
                (DVec3::new(1.0 - d, 1.0 - d, z), DVec3::new(1.0 - d, 1.0, z), DVec3::new(1.0, 1.0 - d, z));
            assert!(has(&diff, notch) && has(&diff, side_x) && has(&diff, side_y), "2^-{e}: the difference's notch");
            assert!(!has(&diff, DVec3::new(1.0, 1.0, z)), "2^-{e}: A's corner inside B stays out of A − B");
            assert!(has(&u, side_x) && has(&u, side_y), "2^-{e}: the union's re-entrant corners");
        }
        assert_eq!(u.validity().components, 1);
    }
}

#[test]
fn cubes_offset_by_binary_fractions_are_exact() {
    let a = cube_at(DVec3::ZERO, 1.0);
    let b = cube_at(DVec3::new(0.25, 0.5, 0.125), 1.0);
    let inter = 0.75 * 0.5 * 0.875;
    check_volumes(&a, &b, 2.0 - inter, inter, 1.0 - inter, 1e-15);
}

#[test]
fn half_step_rotated_copy() {
    let n = 32;
    let a = revolved(&cylinder(1.0, 0.0, 1.0), n, 0.0, 1);
    let b = revolved(&cylinder(1.0, 0.0, 1.0), n, PI / n as f64, 2);
    // Intersection: a regular 2N-gon with the N-gon's apothem.
    let apothem = (PI / n as f64).cos();
    let inter = 2.0 * n as f64 * apothem * apothem * (PI / (2 * n) as f64).tan();
    let va = a.volume();
    check_volumes(&a, &b, 2.0 * va - inter, inter, va - inter, 1e-12);
}

#[test]
fn results_are_bitwise_deterministic_for_any_thread_count() {
    let a = revolved(&cylinder(1.0, 0.0, 2.0), 96, 0.0, 1);
    let b = revolved(&[(0.0, -0.5), (0.6, -0.5), (1.2, 1.0), (0.0, 2.5)], 96, 0.0, 2);
    let first = boolean(&a, &b, Op::Difference).expect("difference");
    let again = boolean(&a, &b, Op::Difference).expect("difference");
    assert_eq!(first, again);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let single = pool.install(|| boolean(&a, &b, Op::Difference)).expect("difference");
    assert_eq!(first, single);
    let pool4 = rayon::ThreadPoolBuilder::new().num_threads(4).build().expect("pool");
    assert_eq!(first, pool4.install(|| boolean(&a, &b, Op::Difference)).expect("difference"));
}

#[test]
fn materials_are_the_union_of_both_inputs() {
    let mut a = cube_at(DVec3::ZERO, 1.0)
        .retagged(SourceTag(1), lathe::Material { name: "red".into(), color: [1.0, 0.0, 0.0, 1.0] });
    let b = cube_at(DVec3::splat(0.5), 1.0)
        .retagged(SourceTag(2), lathe::Material { name: "blue".into(), color: [0.0, 0.0, 1.0, 1.0] });
    a.normals = None;
    let u = run(&a, &b, Op::Union);
    assert_eq!(u.materials.len(), 2);
    let d = run(&a, &b, Op::Difference);
    // The cavity walls of A − B come from B's faces and keep B's tag.
    assert!(d.tags.contains(&SourceTag(2)) && d.tags.contains(&SourceTag(1)));
}

#[test]
fn n_ary_union_and_difference() {
    let cubes: Vec<Mesh> = (0..5).map(|i| cube_at(DVec3::new(i as f64 * 0.5, 0.0, 0.0), 1.0)).collect();
    let u = boolean_n(&cubes, Op::Union).expect("union");
    assert_solid(&u, "n-ary union");
    assert_eq!(u.volume(), 3.0);
    let d = boolean_n(&cubes, Op::Difference).expect("difference");
    assert_eq!(d.volume(), 0.5);
    assert!(boolean_n(&cubes[1..3], Op::Difference).expect("difference").volume() == 0.5);
    let i = boolean_n(&cubes[..2], Op::Intersection).expect("intersection");
    assert_eq!(i.volume(), 0.5);
    assert!(boolean_n(&[], Op::Union).expect("empty").is_empty());
    let mut bad = cubes.clone();
    bad[3].triangles.pop();
    bad[3].tags.pop();
    let e = boolean_n(&bad, Op::Union).unwrap_err();
    assert!(e.to_string().contains("operand #3 is open"), "{e}");
}

#[test]
fn bad_inputs_give_the_right_error() {
    let good = cube_at(DVec3::ZERO, 1.0);
    let mut open = good.clone();
    open.triangles.truncate(11);
    open.tags.truncate(11);
    assert!(matches!(boolean(&good, &open, Op::Union), Err(BooleanError::Open { edges: 3, .. })));
    let mut flipped = good.clone();
    flipped.triangles[0].swap(1, 2);
    assert!(matches!(boolean(&flipped, &good, Op::Union), Err(BooleanError::Misoriented { .. })));
    let inside_out = good.flipped();
    assert!(matches!(boolean(&good, &inside_out, Op::Union), Err(BooleanError::InsideOut { .. })));
    let mut nan = good.clone();
    nan.positions[3].x = f64::NAN;
    assert!(matches!(boolean(&nan, &good, Op::Union), Err(BooleanError::Structure { .. })));
    let mut range = good.clone();
    range.triangles[2][1] = 99;
    assert!(matches!(boolean(&range, &good, Op::Union), Err(BooleanError::Structure { .. })));
    let mut nonmanifold = good.clone();
    nonmanifold.append(&cube_at(DVec3::new(1.0, 1.0, 0.0), 1.0));
    // Weld the shared edge: vertices 3 and 7 of the first cube are vertices 0 and 4 of the second.
    for t in nonmanifold.triangles.iter_mut().skip(12) {
        for i in t.iter_mut() {
            *i = match *i {
                8 => 3,
                12 => 7,
                x => x,
            };
        }
    }
    assert!(matches!(boolean(&nonmanifold, &good, Op::Union), Err(BooleanError::NonManifoldEdge { .. })));
    let mut far = good.clone();
    far.positions[5].z = 1e120;
    assert!(matches!(boolean(&good, &far, Op::Union), Err(BooleanError::OutOfRange { vertex: 5, .. })));
    // A coordinate this near zero makes the exact predicates' products underflow: refused, said how.
    let mut fine = good.clone();
    fine.positions[5].z = 1e-200;
    let e = boolean(&good, &fine, Op::Union).unwrap_err();
    assert_eq!(e, BooleanError::TooFine { operand: lathe::boolean::Operand::B, vertex: 5, value: 1e-200 });
    assert!(e.to_string().contains("vertex 5 with coordinate 1e-200") && e.is_bad_input(), "{e}");
    // A power of two that small is on the grid (its digits end there): taken.
    fine.positions[5].z = lathe::geom::EXACT_GRID * 4.0;
    assert_solid(&boolean(&good, &fine, Op::Union).expect("on the grid"), "2^-356 coordinate");
    let mut degenerate = good.clone();
    degenerate.triangles.push([0, 0, 1]);
    degenerate.tags.push(SourceTag(0));
    assert!(matches!(boolean(&degenerate, &good, Op::Union), Err(BooleanError::Degenerate { .. })));
}

#[test]
fn self_intersecting_operand_is_named_when_it_breaks_the_result() {
    // Two overlapping cubes in one mesh: closed, oriented, manifold, but not a solid's boundary.
    let mut twice = cube_at(DVec3::ZERO, 1.0);
    twice.append(&cube_at(DVec3::splat(0.5), 1.0));
    let tool = cube_at(DVec3::new(0.25, 0.25, -1.0), 0.5).transformed(&DMat4::from_scale(DVec3::new(1.0, 1.0, 6.0)));
    for op in [Op::Union, Op::Intersection, Op::Difference] {
        match boolean(&twice, &tool, op) {
            Err(BooleanError::SelfIntersecting { operand: lathe::boolean::Operand::A, .. }) => {}
            // The kernel may still produce a valid solid from such input; then it must be one.
            Ok(m) => {
                let v = m.validity();
                assert!(v.closed() && v.manifold() && v.oriented(), "{op:?}: {v:?}");
            }
            Err(e) => panic!("{op:?}: unexpected {e}"),
        }
    }
}

#[test]
fn garbage_meshes_never_panic() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let good = cube_at(DVec3::splat(0.25), 1.0);
    for _ in 0..300 {
        let nv = (next() % 12) as usize + 1;
        let mut positions: Vec<DVec3> = (0..nv)
            .map(|_| DVec3::new((next() % 5) as f64 * 0.5, (next() % 5) as f64 * 0.5, (next() % 5) as f64 * 0.5))
            .collect();
        if next() % 7 == 0 {
            positions.push(positions[0]);
        }
        if next() % 11 == 0 {
            positions[0].y = f64::INFINITY;
        }
        let nt = (next() % 16) as usize;
        let bound = positions.len() as u64 + if next() % 5 == 0 { 2 } else { 0 };
        let triangles: Vec<[u32; 3]> = (0..nt).map(|_| [0; 3].map(|_: u32| (next() % bound) as u32)).collect();
        let m = Mesh::from_triangles(positions, triangles, SourceTag(0));
        for op in [Op::Union, Op::Intersection, Op::Difference] {
            if let Ok(r) = boolean(&m, &good, op) {
                assert_solid(&r, "garbage result");
            }
            if let Ok(r) = boolean(&good, &m, op) {
                assert_solid(&r, "garbage result");
            }
        }
    }
}

#[test]
fn new_points_near_zero_are_rounded_onto_the_exact_grid_so_the_result_is_an_operand_again() {
    // B's face x = ε·y (ε = 2⁻³⁴⁰, a shear of an exactly representable box) is crossed by A's edges along
    // x at y = ±0.7, at x = ±0.7·ε: a point whose nearest double has digits below the exact predicates'
    // grid (2⁻³⁵⁸), which the next boolean would refuse.
    let eps = lathe::geom::EXACT_GRID * f64::from_bits((1023 + 18) << 52);
    let a = lathe::mesh::cuboid(DVec3::new(-1.0, -0.7, -0.7), DVec3::new(1.0, 0.7, 0.7), SourceTag(0));
    let mut b = lathe::mesh::cuboid(DVec3::new(0.0, -2.0, -2.0), DVec3::new(2.0, 2.0, 2.0), SourceTag(1));
    for p in &mut b.positions {
        p.x += eps * p.y;
    }
    assert!(b.positions.iter().any(|p| p.x != 0.0 && p.x.abs() < 1e-90));
    let cut = boolean(&a, &b, Op::Difference).expect("difference");
    assert_solid(&cut, "A minus the sheared box");
    let tiny: Vec<f64> =
        cut.positions.iter().flat_map(|p| p.to_array()).filter(|x| *x != 0.0 && x.abs() < 1e-90).collect();
    assert!(!tiny.is_empty(), "the crossing points near x = 0 are in the result");
    assert!(tiny.iter().all(|&x| lathe::geom::on_exact_grid(x)), "{tiny:?}");
    assert!((cut.volume() - 1.96).abs() < 1e-12, "{}", cut.volume());
    // And it is an operand again.
    let again = boolean(&cut, &cube_at(DVec3::new(-0.5, -0.5, -0.5), 0.2), Op::Difference).expect("an operand again");
    assert!((again.volume() - (1.96 - 0.008)).abs() < 1e-12, "{}", again.volume());
}
