//! Every profile error: the right variant, and a message that names the point (and the line when
//! the profile came from JSON).

use lathe::profile::{ProfileError, ProfilePoint, SectionEdge};
use lathe::{revolve, Profile, RevolveOptions};

fn open(pts: &[(f64, f64)]) -> Profile {
    Profile::open(pts.iter().map(|&(r, h)| ProfilePoint::sharp(r, h)).collect())
}

fn closed(pts: &[(f64, f64)]) -> Profile {
    Profile::closed(pts.iter().map(|&(r, h)| ProfilePoint::sharp(r, h)).collect())
}

/// The error of revolving `p`, checked to be the same one `validate` reports.
fn error_of(p: &Profile) -> ProfileError {
    let e = revolve(p, &RevolveOptions::default()).err().unwrap_or_else(|| panic!("{p:?} was accepted"));
    // Compared as text: NaN fields make the values unequal to themselves.
    assert_eq!(p.validate().err().map(|v| v.to_string()), Some(e.to_string()));
    e
}

fn assert_names_point(e: &ProfileError, point: usize) {
    let msg = e.to_string();
    assert!(msg.contains(&format!("point {point}")), "message does not name point {point}: {msg}");
    assert_eq!(e.point(), Some(point), "{msg}");
}

fn fixture(name: &str) -> String {
    let path = format!("{}/fixtures/profiles/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn too_few_points() {
    let e = error_of(&open(&[(0.0, 0.0)]));
    assert!(matches!(e, ProfileError::TooFewPoints { found: 1, needed: 2, .. }), "{e}");
    let e = error_of(&closed(&[(1.0, 0.0), (2.0, 0.0)]));
    assert!(matches!(e, ProfileError::TooFewPoints { found: 2, needed: 3, .. }), "{e}");
    assert!(e.to_string().contains("closed"), "{e}");
}

#[test]
fn negative_radius_names_the_point() {
    let e = error_of(&open(&[(0.0, 0.0), (1.0, 0.0), (-0.5, 1.0), (0.0, 2.0)]));
    assert!(matches!(e, ProfileError::NegativeRadius { point: 2, r } if r == -0.5), "{e}");
    assert_names_point(&e, 2);
}

#[test]
fn non_finite_coordinates_name_the_point() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = error_of(&open(&[(0.0, 0.0), (1.0, bad), (0.0, 2.0)]));
        assert!(matches!(e, ProfileError::NonFinite { point: 1, .. }), "{e}");
        assert_names_point(&e, 1);
        let e = error_of(&open(&[(0.0, 0.0), (1.0, 0.0), (bad, 1.0), (0.0, 2.0)]));
        assert!(matches!(e, ProfileError::NonFinite { point: 2, .. }), "{e}");
    }
}

#[test]
fn repeated_points_are_zero_length_segments() {
    let e = error_of(&open(&[(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (0.0, 1.0)]));
    assert!(matches!(e, ProfileError::RepeatedPoint { point: 2, previous: 1, .. }), "{e}");
    assert_names_point(&e, 2);
    // The closing segment of a loop counts too.
    let e = error_of(&closed(&[(1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 0.0)]));
    assert!(matches!(e, ProfileError::RepeatedPoint { point: 0, previous: 3, .. }), "{e}");
    assert_names_point(&e, 0);
}

#[test]
fn interior_point_on_the_axis_is_a_pinch() {
    let e = error_of(&open(&[(0.0, 0.0), (1.0, 0.5), (0.0, 1.0), (1.0, 1.5), (0.0, 2.0)]));
    assert_eq!(e, ProfileError::Pinch { point: 2 });
    assert_names_point(&e, 2);
}

#[test]
fn loop_touching_the_axis_at_a_point_is_rejected() {
    let e = error_of(&closed(&[(1.0, 0.0), (2.0, 1.0), (0.0, 1.0)]));
    assert_eq!(e, ProfileError::LoopTouchesAxis { point: 2 });
    assert_names_point(&e, 2);
    // Two separate stretches on the axis would pinch too.
    let e = error_of(&closed(&[(0.0, 0.0), (0.0, 1.0), (1.0, 1.5), (0.0, 2.0), (0.0, 3.0), (2.0, 1.5)]));
    assert_eq!(e, ProfileError::LoopTouchesAxis { point: 3 });
}

#[test]
fn segment_along_the_axis_is_rejected() {
    let e = error_of(&open(&[(0.0, 0.0), (0.0, 1.0)]));
    assert_eq!(e, ProfileError::SegmentOnAxis { point: 0 });
    assert_names_point(&e, 0);
}

#[test]
fn ends_closing_at_one_axis_point_are_rejected() {
    // Both ends on the axis at the same height: a loop through one axis point.
    let e = error_of(&open(&[(0.0, 0.0), (1.0, -1.0), (1.0, 1.0), (0.0, 0.0)]));
    assert!(matches!(e, ProfileError::EndsMeetOnAxis { first: 0, last: 3, .. }), "{e}");
    assert_names_point(&e, 3);
    // One end on the axis, the other capped at the same height.
    let e = error_of(&open(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0)]));
    assert!(matches!(e, ProfileError::EndsMeetOnAxis { first: 0, last: 2, .. }), "{e}");
    // Both capped at the same height: the caps overlap.
    let e = error_of(&open(&[(1.0, 0.0), (1.0, 1.0), (2.0, 1.0), (2.0, 0.0)]));
    assert!(matches!(e, ProfileError::EndsMeetOnAxis { first: 0, last: 3, .. }), "{e}");
}

#[test]
fn crossing_segments_are_a_self_intersection() {
    let e = error_of(&open(&[(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (2.0, 1.0), (0.5, 1.0), (0.0, 3.0)]));
    let ProfileError::SelfIntersection { first, second, point, .. } = e.clone() else { panic!("{e}") };
    assert_eq!((first, second), (SectionEdge::Segment(1), SectionEdge::Segment(3)));
    assert_names_point(&e, point);
    assert_eq!(point, 1);
}

#[test]
fn touching_a_vertex_is_a_self_intersection() {
    // Point 4 lies exactly on segment 1–2: touching counts, decided exactly.
    let e = error_of(&open(&[(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (2.0, 2.0), (1.0, 1.0), (0.0, 3.0)]));
    assert!(matches!(e, ProfileError::SelfIntersection { first: SectionEdge::Segment(1), .. }), "{e}");
}

#[test]
fn profile_crossing_its_cap_is_a_self_intersection() {
    // The profile dips below the height of its own bottom cap and crosses it.
    let e = error_of(&open(&[(1.0, 0.0), (2.0, 1.0), (0.5, -1.0), (0.5, 2.0)]));
    let ProfileError::SelfIntersection { first, second, .. } = e.clone() else { panic!("{e}") };
    assert!(first == SectionEdge::Cap(0) || second == SectionEdge::Cap(0), "{e}");
    assert!(e.to_string().contains("cap"), "{e}");
}

#[test]
fn folding_back_is_a_self_intersection() {
    let e = error_of(&open(&[(0.0, 0.0), (2.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]));
    assert!(matches!(e, ProfileError::SelfIntersection { point: 0, .. }), "{e}");
}

#[test]
fn spline_swinging_across_the_axis_is_rejected() {
    // The curve leaves point 3 heading for the axis and crosses it before turning back.
    let pts = vec![
        ProfilePoint::sharp(0.0, 0.0),
        ProfilePoint::sharp(1.0, 0.0),
        ProfilePoint::smooth(1.0, 0.5),
        ProfilePoint::smooth(0.05, 1.0),
        ProfilePoint::smooth(0.05, 2.0),
        ProfilePoint::sharp(1.0, 2.5),
        ProfilePoint::sharp(0.0, 2.5),
    ];
    let e = error_of(&Profile::open(pts));
    assert!(matches!(e, ProfileError::SplineCrossesAxis { point: 3, .. }), "{e}");
    assert_names_point(&e, 3);
    // Sharp points there make straight segments, which stay off the axis.
    let mut sharp = pts_sharp();
    assert_eq!(Profile::open(std::mem::take(&mut sharp)).validate(), Ok(()));
}

fn pts_sharp() -> Vec<ProfilePoint> {
    [(0.0, 0.0), (1.0, 0.0), (1.0, 0.5), (0.05, 1.0), (0.05, 2.0), (1.0, 2.5), (0.0, 2.5)]
        .iter()
        .map(|&(r, h)| ProfilePoint::sharp(r, h))
        .collect()
}

#[test]
fn bad_revolve_options_are_rejected() {
    let p = open(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]);
    for segments in [0, 1, 2] {
        let e = revolve(&p, &RevolveOptions::with_segments(segments));
        assert_eq!(e, Err(ProfileError::TooFewSegments { segments }));
    }
    for sweep in [(0.0, 0.0), (90.0, 30.0), (-1.0, 360.0), (f64::NAN, 1.0), (0.0, f64::INFINITY)] {
        let e = revolve(&p, &RevolveOptions { sweep: Some(sweep), ..RevolveOptions::default() });
        let Err(e) = e else { panic!("{sweep:?} accepted") };
        assert!(matches!(e, ProfileError::BadSweep { .. }), "{e}");
        assert!(e.to_string().contains("0 < end - start <= 360"), "{e}");
    }
    for tolerance in [0.0, -1.0, f64::NAN] {
        let e = revolve(&p, &RevolveOptions { tolerance: Some(tolerance), ..RevolveOptions::default() });
        assert!(matches!(e, Err(ProfileError::BadTolerance { .. })), "{e:?}");
    }
    let e = revolve(&p, &RevolveOptions::with_segments(u32::MAX));
    assert!(matches!(e, Err(ProfileError::TooLarge { .. })), "{e:?}");
}

#[test]
fn good_fixtures_parse_and_revolve_to_solids() {
    for name in ["good_goblet.json", "good_ring.json", "good_capped_washer.json", "good_clockwise.json"] {
        let p = Profile::from_json_str(&fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let m = revolve(&p, &RevolveOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let v = m.validity();
        assert!(v.is_solid() && v.volume > 0.0, "{name}: {v:?}");
        let genus = if name == "good_ring.json" { 1 } else { 0 };
        assert_eq!(v.genus, Some(genus), "{name}");
    }
}

#[test]
fn bad_fixtures_report_line_and_point() {
    let cases: &[(&str, usize, usize)] = &[
        ("bad_negative_radius.json", 5, 2),
        ("bad_self_intersecting.json", 4, 1),
        ("bad_pinch.json", 5, 2),
        ("bad_repeated_point.json", 5, 2),
        ("bad_loop_touches_axis.json", 6, 2),
    ];
    for &(name, line, point) in cases {
        let e = Profile::from_json_str(&fixture(name)).err().unwrap_or_else(|| panic!("{name} accepted"));
        let ProfileError::AtLine { line: l, column, ref error } = e else { panic!("{name}: {e}") };
        assert_eq!((l, column), (line, 5), "{name}: {e}");
        assert_eq!(error.point(), Some(point), "{name}: {e}");
        let msg = e.to_string();
        assert!(msg.starts_with(&format!("line {line}, column 5: ")), "{name}: {msg}");
        assert!(msg.contains(&format!("point {point}")), "{name}: {msg}");
    }
    let e = Profile::from_json_str(&fixture("bad_spline_crosses_axis.json"));
    let Err(ProfileError::AtLine { line: 6, column: 5, error }) = &e else { panic!("{e:?}") };
    assert!(matches!(**error, ProfileError::SplineCrossesAxis { point: 3, .. }), "{e:?}");
}

#[test]
fn json_without_line_mapping_reports_its_own_position() {
    let e = Profile::from_json_str(&fixture("bad_too_few_points.json"));
    assert!(
        matches!(&e, Err(ProfileError::AtLine { error, .. }) if matches!(**error, ProfileError::TooFewPoints { .. })),
        "{e:?}"
    );
    let e = Profile::from_json_str(&fixture("bad_syntax.json"));
    assert!(matches!(&e, Err(ProfileError::Json { line: 4, .. })), "{e:?}");
    let e = Profile::from_json_str(&fixture("bad_unknown_field.json"));
    let Err(ProfileError::Json { line, message, .. }) = &e else { panic!("{e:?}") };
    assert_eq!(*line, 4, "{e:?}");
    assert!(message.contains("smoth") && message.contains("smooth"), "{message}");
    let e = Profile::from_json_str("{\"points\": [{\"r\": 0, \"h\": NaN}]}");
    assert!(matches!(e, Err(ProfileError::Json { line: 1, .. })), "{e:?}");
}

#[test]
fn json_round_trips() {
    let p = Profile::from_json_str(&fixture("good_goblet.json")).unwrap_or_else(|e| panic!("{e}"));
    let q = Profile::from_json_str(&p.to_json_string()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p, q);
}

#[test]
fn huge_coordinates_are_rejected() {
    let e = error_of(&open(&[(0.0, 0.0), (1e200, 0.0), (0.0, 1.0)]));
    assert!(matches!(e, ProfileError::TooFar { point: 1, .. }), "{e}");
    assert_names_point(&e, 1);
}

#[test]
fn absurdly_fine_tolerance_is_an_error_not_an_allocation() {
    let pts = (0..80).map(|i| ProfilePoint::smooth(2.0 + (i as f64 * 0.3).sin(), i as f64)).collect();
    let p = Profile::open(pts);
    let e = p.polyline(1e-300);
    assert!(matches!(e, Err(ProfileError::ToleranceTooFine { .. })), "{e:?}");
    assert!(p.polyline(1e-3).is_ok());
}
