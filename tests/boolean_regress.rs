//! Regressions of the exact kernel found by fuzzing the differential corpus with other seeds
//! (`LATHE_SEED=<seed> cargo test --release --test differential`). Each case is rebuilt from
//! `lathe::cases` by seed and index and checked without manifold3d: every result a solid without
//! self-intersections, and the two volume identities.

use lathe::cases;
use lathe::mesh::self_intersections;
use lathe::{boolean, Mesh, Op};

/// All three operations of case `index` of the corpus of `seed`, checked ([`check_op`]); returns their
/// volumes after checking the two volume identities.
fn check_case(seed: u64, index: usize) -> [f64; 3] {
    let spec = cases::case_spec(seed, index);
    let case = spec.build(None).unwrap_or_else(|e| panic!("{e}"));
    let vols = [Op::Union, Op::Intersection, Op::Difference].map(|op| check_op(seed, index, op).volume());
    let (va, vb) = (case.a.volume(), case.b.volume());
    let tol = 1e-9 * (va.abs() + vb.abs());
    assert!((vols[0] + vols[1] - (va + vb)).abs() <= tol, "{}: vol(A∪B)+vol(A∩B) {vols:?} vs {}", spec.name, va + vb);
    assert!((vols[2] - (va - vols[1])).abs() <= tol, "{}: vol(A−B) {vols:?} vs {}", spec.name, va - vols[1]);
    vols
}

/// Seed 2026, case 1: coaxial stepped bodies (44 segments) whose caps meet in the plane h = 0.328125
/// with opposite normals. Points of A's and B's radial edges lie within one ulp of each other:
/// crossings of nearly parallel edges computed in plain f64 landed out of order along an edge ("rounding
/// made two cut segments cross"); then slivers of an overlay narrower than one ulp had no test point
/// off B's surface; then two names on different edges of one fan rounded onto one point (three faces
/// on a sub-ulp edge).
#[test]
fn coaxial_caps_meeting_within_an_ulp_seed_2026_case_1() {
    let [u, i, d] = check_case(2026, 1);
    assert!(u > 0.0 && i > 0.0 && d > 0.0, "{u} {i} {d}");
}

/// Seed 11, case 21: a half-step rotated copy. An interior point within rounding of its triangle's
/// edge was nudged by a fixed 2⁻³⁶ into the triangle, which folded the re-triangulation: the
/// difference intersected itself (and was returned, the result check not looking for it). Interior
/// points that round onto an edge now become points of that edge, and every result is checked for
/// self-intersections among the triangles the kernel made.
#[test]
fn half_step_copy_seed_11_case_21() {
    let [u, i, d] = check_case(11, 21);
    assert!(u > 0.0 && i >= 0.0 && d >= 0.0, "{u} {i} {d}");
}

/// One operation of case `index` of the corpus of `seed`, checked: a solid (or empty) without
/// self-intersections.
fn check_op(seed: u64, index: usize, op: Op) -> Mesh {
    let spec = cases::case_spec(seed, index);
    let case = spec.build(None).unwrap_or_else(|e| panic!("{e}"));
    let m = boolean(&case.a, &case.b, op).unwrap_or_else(|e| panic!("{} {op:?}: {e}", spec.name));
    let v = m.validity();
    assert!(m.is_empty() || v.is_solid(), "{} {op:?}: not a solid: {v:?}", spec.name);
    assert_eq!(v.degenerate_triangles, 0, "{} {op:?}", spec.name);
    let x = self_intersections(&m, Some(1));
    assert!(x.is_empty(), "{} {op:?}: self-intersecting triangles {x:?}", spec.name);
    m
}

/// Seed 30, case 597: a 3-segment tube and its half-step copy, whose outer wall passes, up to
/// rounding, through the corners of the other's bore. A sliver of that wall no test point could
/// place (every centroid on the other surface) closed under its placeholder label, but a cluster
/// of other soft patches beside it, open for some operation, did not settle, and every op reported
/// the sliver's error. Now only an error of a patch in a cluster that stays open stands, which
/// mended the union. The intersection and the difference did not close at an edge an ulp long on
/// the cap, from A's bore corner to a crossing of B's rim rounded beside it ("result edge … has 3
/// faces", "… has 1 faces"): such an edge is now collapsed. The intersection then crossed itself
/// where B's bore corner runs 1.4e-17 inside A's wall, through a fan of A's rounded sub-triangles
/// that no one move of a corner cleared: a move that leaves fewer crossings is now taken.
#[test]
fn half_step_tube_seed_30_case_597() {
    let case = cases::case_spec(30, 597).build(None).unwrap_or_else(|e| panic!("{e}"));
    let [u, i, d] = [Op::Union, Op::Intersection, Op::Difference].map(|op| check_op(30, 597, op).volume());
    let (va, vb) = (case.a.volume(), case.b.volume());
    assert!(u > va.max(vb) && u < va + vb, "{u} vs {va} {vb}");
    assert!(i > 0.0 && i < va.min(vb), "{i} vs {va} {vb}");
    // vol(A ∪ B) + vol(A ∩ B) = vol(A) + vol(B); vol(A − B) = vol(A) − vol(A ∩ B).
    assert!((u + i - (va + vb)).abs() <= 1e-12 * u, "{u} + {i} vs {}", va + vb);
    assert!((d - (va - i)).abs() <= 1e-12 * u, "{d} vs {}", va - i);
}

/// Seed 0xC0FFEE, case 147: a ring of A's vertices lies, up to the rounding of r·cos θ, on B's cone, so
/// A's ring edges run within an ulp of B's planes. Sub-triangles of both sides with the same corners
/// (twins) sat inside larger patches that a test point labelled, and slivers between the surfaces were
/// triangulated along different diagonals on each side, their test points misled by rounding: edges
/// with one face. Twins now take their relation alone, twin regions (one polygon on both sides) whose
/// labels disagree are coplanar, and soft patches where the result does not close are settled by
/// their neighbours. In the difference, one such sliver quad was kept by both sides (A's outside B,
/// B's inside A, flipped) and, once a collinear diagonal was flipped on one side, became one triangle
/// twice in opposite orientations, a closed component of its own that the result check found
/// crossing itself: such pairs bound nothing and cancel.
#[test]
fn ring_within_an_ulp_of_a_cone_seed_c0ffee_case_147() {
    let [u, i, d] = check_case(0xC0FFEE, 147);
    assert!(u > 0.0 && i > 0.0 && d > 0.0, "{u} {i} {d}");
}

/// Seed 1, case 335: B is A (a closed profile, 132 segments) moved down by 0.71875; B's top ring lies
/// exactly, in the profile, on A's bottom cone, so the solids only touch along that ring: A ∩ B is
/// empty and A − B is A. The slivers the rounded ring leaves between the surfaces were labelled by
/// misled test points (edges with one or three faces). The faces around ring edges, which did not
/// alternate by float angle, are now ordered exactly, and a sliver kept twice cancels. The union, A
/// and B touching along the ring, then failed with an error: the result check found two triangles
/// crossing at a point of the ring where B's rim chord, within less than an ulp of A's cone, crosses
/// it, and the rounding of that named point tilts A's sub-triangle there by more than the gap between
/// the two surfaces. Such a point is now moved by an ulp or two where that clears the crossing
/// (`boolean::untangle`): the union is a solid of the two volumes.
#[test]
fn ring_contact_seed_1_case_335() {
    let case = cases::case_spec(1, 335).build(None).unwrap_or_else(|e| panic!("{e}"));
    assert!(check_op(1, 335, Op::Intersection).is_empty());
    let d = check_op(1, 335, Op::Difference).volume();
    let (va, vb) = (case.a.volume(), case.b.volume());
    assert!((d - va).abs() <= 1e-9 * va, "vol(A−B) = {d} vs vol(A) = {va}");
    let u = check_op(1, 335, Op::Union).volume();
    assert!((u - (va + vb)).abs() <= 1e-9 * (va + vb), "vol(A∪B) = {u} vs vol(A) + vol(B) = {}", va + vb);
}

/// Seed 14 case 863, seed 17 case 217 and seed 20 case 531: the ring contact of seed 1 case 335 in
/// three more placements. B is A moved along the axis (a dyadic shift; 863) or another body (217
/// coaxial, 531 sharing a cap plane), and a ring of one lies, in the profile, exactly on a cone
/// segment of the other. In 863 A's edge crosses B's wall exactly 1e-17 above B's rim (a real
/// crossing of the f64 bodies); rounded, that named point sits 1e-17 beside B's rim chord, and
/// the A piece through it pokes through B's cap. Each difference failed with "the result intersects
/// itself"; the rounded points of the crossing pair are now moved by an ulp or two until no triangle
/// around them meets another improperly (`boolean::untangle`).
#[test]
fn ring_on_a_cone_rounded_through_a_cap_seeds_14_17_20() {
    for (seed, index) in [(14, 863), (17, 217), (20, 531)] {
        let [u, i, d] = check_case(seed, index);
        assert!(u > 0.0 && i > 0.0 && d > 0.0, "seed {seed} case {index}: {u} {i} {d}");
    }
}

/// Seed 17 case 217 revolved with 1024 segments instead of 12: the same ring contact crosses at
/// hundreds of points, all repaired in a few rounds (a full check per crossing took 8 s, one per
/// round 0.3 s).
#[test]
fn ring_on_a_cone_at_1024_segments_seed_17_case_217() {
    let mut spec = cases::case_spec(17, 217);
    for o in [&mut spec.a, &mut spec.b] {
        if let cases::Operand::Revolved(b) = o {
            b.segments = 1024;
        }
    }
    let case = spec.build(None).unwrap_or_else(|e| panic!("{e}"));
    let m = boolean(&case.a, &case.b, Op::Difference).unwrap_or_else(|e| panic!("{e}"));
    let v = m.validity();
    assert!(v.is_solid() && v.degenerate_triangles == 0, "{v:?}");
    assert!(self_intersections(&m, Some(1)).is_empty());
    let i = boolean(&case.a, &case.b, Op::Intersection).unwrap_or_else(|e| panic!("{e}")).volume();
    let (d, va) = (m.volume(), case.a.volume());
    assert!((d - (va - i)).abs() <= 1e-9 * va, "vol(A−B) = {d} vs vol(A)−vol(A∩B) = {}", va - i);
}

/// Seed 123, case 313: coaxial stepped bodies (35 segments) whose annulus (A) and cap (B) lie in one
/// plane h = 0.25, radial edges of both at one angle. Two such edges, an ulp off parallel, cross
/// exactly near B's rim; their crossing point was computed in a projection chosen by the f64 normal
/// of the two edges, which rounds to zero there, so both edges projected onto one line and the point
/// went to the middle of A's edge, far off B's cap (an edge with one face). The projection is now the
/// one where the crossing parameter is best conditioned.
#[test]
fn coaxial_radial_edges_an_ulp_off_parallel_seed_123_case_313() {
    let [u, i, d] = check_case(123, 313);
    assert!(u > 0.0 && i > 0.0 && d > 0.0, "{u} {i} {d}");
}

/// Seed 9, case 3: shared cap plane h = −0.765625; B (136 segments) is moved by 0.171875 in z, so its
/// wall (r 0.984375) passes A's ridge ring (r 1.15625, h −0.625) within rounding. B's wall diagonal
/// (B vertices 102–239) passes just inside A's ridge edge (A vertices 238–239) and crosses both of its
/// triangles (A 339 below, A 509 above), the two crossings rounding to points one ulp apart. Each rounds
/// onto the ridge's plane h = −0.625, on the same side of the ridge, one ulp apart in x: the slivers
/// between the ridge and them, one on each triangle, folded onto each other (the union and the
/// difference intersected themselves). On B's edge the two quantise to one reference position: they
/// are now one point, placed on A's ridge edge where the two triangles meet.
#[test]
fn edge_crossing_a_ridge_twice_within_an_ulp_seed_9_case_3() {
    let [u, i, d] = check_case(9, 3);
    assert!(u > 0.0 && i > 0.0 && d > 0.0, "{u} {i} {d}");
}

/// Seed 77, case 1197: a square tube profile revolved with 3 segments (a triangular ring) and its
/// half-step rotated copy, caps in two shared planes. Each body's inner corners lie, up to the rounding
/// of the rotation, on the midpoints of the other's outer rim edges, so the edges leaving such a vertex
/// cross the other body's wall and rim within an ulp of it. One of those crossings, on A's wall
/// diagonal, rounded one ulp above A's cap and was snapped onto B's rim: B's cap held it beside A's
/// vertex, A's cap could not, and the intersection and difference had an edge with one face. Its
/// parameter on A's edge quantises onto the vertex: it is now that vertex.
#[test]
fn corner_within_an_ulp_of_the_other_rim_seed_77_case_1197() {
    let [u, i, d] = check_case(77, 1197);
    assert!(u > 0.0 && i > 0.0 && d > 0.0, "{u} {i} {d}");
}

/// Seed 6, case 577: coaxial stepped triangular prisms (3 segments) in a rotated frame, B's wall
/// stepping out to r = 0.78125 inside A's. The intersection left a face of zero area: two exact
/// points 3e-17 apart on one line with a third, a face that the flip could not remove (its new edge
/// was there already), and exact points are never joined as a needle. A face of zero area cannot
/// be in a result, so there the needle is collapsed after all.
#[test]
fn zero_area_face_between_exact_points_seed_6_case_577() {
    let [u, i, d] = check_case(6, 577);
    assert!(u > 0.0 && i > 0.0 && d > 0.0, "{u} {i} {d}");
}

/// A tube (a cylinder minus a narrower one on the same caps, the bench's `tube` spec) under a rigid
/// motion by an angle no float rotation holds exactly: the bore's cap vertices lie a rounding off the
/// outer cap, on either side, so the exact difference keeps slivers of the outer cap over parts of
/// the bore, an ulp thick. Their rounded traces: one triangle twice in opposite orientations, one
/// copy an input triangle passed through (now cancelled with it); and, around an edge with four
/// faces, the sliver's two sides an ulp apart the wrong way round, or the edge itself an ulp long
/// (rounded points are now moved an ulp or two until the order alternates, without upsetting a
/// neighbouring edge's). At 1.1 rad every difference from 32 to 1024 segments failed; over 22 angles
/// at 24 to 128 segments, 49 of 264 operations did.
#[test]
fn rotated_tube_caps_a_rounding_apart() {
    let cases = [(1.1, 32), (1.1, 64), (1.1, 256), (1.1, 1024), (2.0, 48), (2.9, 128), (5.1, 128)];
    for (angle, segments) in cases {
        rotated_tube(angle, segments, &[Op::Union, Op::Intersection, Op::Difference]);
    }
}

/// The tube of [`rotated_tube_caps_a_rounding_apart`] at 0.3 rad and 24 segments: the bore's wall
/// crosses the outer cap within an ulp of its rim, and those crossings round onto the rim's
/// vertices, so pieces of the outer cap become twins of the bore's cap triangles, labelled by their
/// relation, next to slivers labelled by test points in them. No labelling of the slivers alone
/// closed the result; the twin patches' labels must be free to change too, without keeping a twin
/// and its twin as one face twice. The union and the intersection failed ("result edge … has 1
/// faces", "… has 3 faces"); the difference still fails (no labelling of those patches closes it).
#[test]
fn rotated_tube_twins_settle_with_the_slivers() {
    rotated_tube(0.3, 24, &[Op::Union, Op::Intersection]);
}

/// The same tubes at 1.7 rad and 1024 segments, and at 3.1 rad and 512: settling the patches of twins
/// together with the slivers everywhere, rather than only where the slivers alone do not close,
/// joined clusters that closed without them into ones no labelling closed, and every op failed
/// ("result edge … has 1 faces", "could not tell whether a patch … is inside").
#[test]
fn rotated_tube_twins_keep_their_relation_where_the_slivers_close() {
    for (angle, segments) in [(1.7, 1024), (3.1, 512)] {
        rotated_tube(angle, segments, &[Op::Union, Op::Intersection, Op::Difference]);
    }
}

/// The same tubes' differences at 0.7, 1.9 and 2.7 rad (1024 segments) and 1.3 and 4.3 rad (512):
/// around an edge from the bore's cap centre to its rim, the sliver's two sides (a piece of the outer
/// cap, a triangle of the bore's cap) ran the edge with third vertices an ulp apart the wrong way
/// round, and no move of an ulp or two ordered them without upsetting another edge ("faces around
/// result edge … do not alternate"); at 1.9 and 4.3 rad also a needle, its third vertex an ulp from
/// an end of a rim edge. The crossing is now merged into the point beside it: the two sides become
/// one triangle both ways round, which bounds nothing, and the needle loses its area.
#[test]
fn rotated_tube_slivers_thinner_than_the_rounding_are_merged() {
    for (angle, segments) in [(0.7, 1024), (1.3, 512), (1.9, 1024), (2.7, 1024), (4.3, 512)] {
        rotated_tube(angle, segments, &[Op::Difference]);
    }
}

/// The same tube's difference at 5.3 rad and 96 segments: a crossing of the outer cap with the bore's
/// rim rounded within an ulp of the rim's vertex, on the far side of an outer cap triangle through
/// that vertex, so the needle it made crossed that triangle, and no move of an ulp or two cleared it
/// ("the result intersects itself: triangles 442 and 734"). The needle is now merged into the vertex.
#[test]
fn rotated_tube_needles_no_move_clears_are_merged() {
    rotated_tube(5.3, 96, &[Op::Difference]);
}

/// The same tube's difference at 0.3 rad and 24 segments: an outer cap edge crossed the bore's wall
/// one ulp from the bore's rim vertex, which lies in the neighbouring outer cap triangle. The
/// pieces between them were an ulp wide, and the exact tests labelled both sides of the wedge there
/// inside the other body, which no surface can be ("result edge 49–94 has 1 faces"). Where the
/// faces do not close, the subdivision is now made again with such crossings snapped onto the
/// corner beside them, and labelled from that.
#[test]
fn rotated_tube_crossings_an_ulp_from_a_corner_are_snapped_when_the_faces_do_not_close() {
    rotated_tube(0.3, 24, &[Op::Union, Op::Intersection, Op::Difference]);
}

/// The tube (a cylinder minus a narrower one on the same caps, the bench's `tube` spec) of `segments`
/// moved by a translation and a rotation by `angle` about a skew axis: each of `ops` gives a solid
/// without self-intersections or degenerate faces, whose volume is that of the bodies (the slivers
/// are an ulp thick).
fn rotated_tube(angle: f64, segments: u32, ops: &[Op]) {
    use glam::{DMat4, DVec3};
    let motion = DMat4::from_translation(DVec3::new(0.4, -1.1, 0.7))
        * DMat4::from_axis_angle(DVec3::new(2.0, -1.0, 3.0).normalize(), angle);
    let case = cases::bench_tube_spec(segments).build(None).unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (case.a.transformed(&motion), case.b.transformed(&motion));
    let (va, vb) = (a.volume(), b.volume());
    for &op in ops {
        let m = boolean(&a, &b, op).unwrap_or_else(|e| panic!("{angle} {segments} {op:?}: {e}"));
        let v = m.validity();
        assert!(v.is_solid() && v.degenerate_triangles == 0, "{angle} {segments} {op:?}: {v:?}");
        let x = self_intersections(&m, Some(1));
        assert!(x.is_empty(), "{angle} {segments} {op:?}: self-intersecting triangles {x:?}");
        let want = match op {
            Op::Union => va,
            Op::Intersection => vb,
            Op::Difference => va - vb,
        };
        assert!((m.volume() - want).abs() <= 1e-12 * va, "{angle} {segments} {op:?}: {} vs {want}", m.volume());
    }
}

/// A result's level faces stay level: a crossing on the cylinder's bottom cap (the plane h = 0) came
/// out of double-double arithmetic at h = −6·10⁻³³ (1,554 vertices of the 2048-segment coaxial
/// revolve's difference; 40 at 64 segments), so the result's cap was not flat to the last bit. A
/// body standing on it then overlapped it by that much: their intersection, which touches only,
/// was 192 triangles of slivers with volume −5.8·10⁻¹⁹ at 64 segments, and failed at 256 ("the
/// result intersects itself"). A coordinate that the feature a point lies on fixes (a level
/// triangle, a level edge) is now that coordinate.
#[test]
fn a_result_keeps_its_level_faces_so_a_body_on_them_only_touches() {
    use lathe::cases::profiles;
    use lathe::revolve::{revolve, RevolveOptions};
    let slab = revolve(
        &profiles::open(&[(0.0, -1.0), (1.5, -1.0), (1.5, 0.0), (0.0, 0.0)]),
        &RevolveOptions { segments: 48, ..Default::default() },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    for n in [64, 256, 2048] {
        let case = cases::bench_coaxial_spec(n).build(None).unwrap_or_else(|e| panic!("{e}"));
        let r = boolean(&case.a, &case.b, Op::Difference).unwrap_or_else(|e| panic!("{n}: {e}"));
        let off = r.positions.iter().filter(|p| p.y != 0.0 && p.y.abs() < 1e-12).count();
        assert_eq!(off, 0, "{n}: vertices within 1e-12 of the cap plane h = 0 but not on it");
        let meet = boolean(&r, &slab, Op::Intersection).unwrap_or_else(|e| panic!("{n}: {e}"));
        assert!(meet.is_empty(), "{n}: the intersection of solids that touch has {} triangles", meet.triangles.len());
        let cut = boolean(&r, &slab, Op::Difference).unwrap_or_else(|e| panic!("{n}: {e}"));
        let joined = boolean(&r, &slab, Op::Union).unwrap_or_else(|e| panic!("{n}: {e}"));
        for (what, m, volume) in [("difference", &cut, r.volume()), ("union", &joined, r.volume() + slab.volume())] {
            assert!(m.validity().is_solid(), "{n} {what}: {:?}", m.validity());
            // The kernel checks its own results; this independent check is kept to the smaller ones.
            assert!(n > 256 || self_intersections(m, Some(1)).is_empty(), "{n} {what}: self-intersecting");
            assert!((m.volume() - volume).abs() <= 1e-12 * volume, "{n} {what}: volume {} vs {volume}", m.volume());
        }
        assert!((cut.area() - r.area()).abs() <= 1e-12 * r.area(), "{n}: area {} vs {}", cut.area(), r.area());
    }
}

/// A cube with a bore along its y axis cut twice, the second time by the bore turned a quarter turn
/// about its own axis (glam's turn: not exact, so the two bores lie an ulp apart), and a bore along
/// z, then combined with a sphere that cuts its corners. The doubled bore leaves long slivers an ulp
/// wide in the cube's faces, from their corners to the bore. The sphere crosses both long edges of
/// such a sliver at points that round alike:
/// * that one point, on two edges, was merged into the corner where those edges meet, 0.6 away: the
///   intersection and the difference came out closed, valid and free of self-intersections, but
///   0.0217 off in volume. A merge is now refused where it would move a point farther than the
///   model's resolution;
/// * refused, the point stood on one edge of the sliver only, and the union and the difference
///   failed ("result edge 4–274 has 1 faces"). It is now kept on both edges, and the sliver is
///   pinched shut there.
///
/// Each operation gives the solid the cube cut once gives.
#[test]
fn a_merge_never_moves_a_point_along_a_sliver_to_its_far_corner() {
    use glam::{DMat4, DVec3};
    use lathe::cases::profiles;
    use lathe::revolve::{revolve, RevolveOptions};
    let n = 48;
    let bore = revolve(
        &profiles::open(&[(0.0, -1.5), (0.6, -1.5), (0.6, 1.5), (0.0, 1.5)]),
        &RevolveOptions::with_segments(n),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let half_circle: Vec<(f64, f64)> = (0..=n / 2)
        .map(|i| {
            let a = std::f64::consts::PI * f64::from(i) / f64::from(n / 2) - std::f64::consts::FRAC_PI_2;
            let r = if i == 0 || i == n / 2 { 0.0 } else { 1.35 * a.cos() };
            (r, 1.35 * a.sin())
        })
        .collect();
    let sphere =
        revolve(&profiles::open(&half_circle), &RevolveOptions::with_segments(n)).unwrap_or_else(|e| panic!("{e}"));
    let cube = lathe::mesh::cuboid(DVec3::splat(-1.0), DVec3::splat(1.0), lathe::mesh::SourceTag(3));
    let cut = |m: &Mesh, tool: &Mesh| boolean(m, tool, Op::Difference).unwrap_or_else(|e| panic!("{e}"));
    let once = cut(&cut(&cube, &bore), &bore.transformed(&DMat4::from_rotation_x(std::f64::consts::FRAC_PI_2)));
    let twice = cut(&once, &bore.transformed(&DMat4::from_rotation_y(std::f64::consts::FRAC_PI_2)));
    assert!(twice.triangles.len() > once.triangles.len(), "the second cut leaves its slivers");
    assert!((twice.volume() - once.volume()).abs() <= 1e-12);
    for op in [Op::Union, Op::Intersection, Op::Difference] {
        let want = boolean(&once, &sphere, op).unwrap_or_else(|e| panic!("{op:?} of the cube cut once: {e}")).volume();
        let m = boolean(&twice, &sphere, op).unwrap_or_else(|e| panic!("{op:?}: {e}"));
        let v = m.validity();
        assert!(v.is_solid() && v.degenerate_triangles == 0, "{op:?}: {v:?}");
        assert!(self_intersections(&m, Some(1)).is_empty(), "{op:?}: self-intersecting");
        assert!((m.volume() - want).abs() <= 1e-12, "{op:?}: volume {} against {want}", m.volume());
    }
}
