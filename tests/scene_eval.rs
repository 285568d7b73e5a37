//! Scene evaluation: the per-node cache, colours through composites, clips, compositions,
//! imports, visibility, and errors that name the node.

use std::collections::BTreeSet;
use std::f64::consts::TAU;
use std::fs;
use std::path::{Path, PathBuf};

use lathe::boolean::Op;
use lathe::profile2d::Shape2d;
use lathe::scene::{
    Body, BodySource, ClipPlane, Color, Composite, Evaluator, Import, Keep, Node, NodeKind, PresetSpec, Scene,
    SceneError, Segments, Transform,
};
use lathe::{Mesh, SourceTag};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenes")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("scene_eval_{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// A cylinder of radius `r` and height `h` standing on y = 0, placed at `at`.
fn cylinder(name: &str, r: f64, h: f64, segments: u32, at: [f64; 3]) -> Node {
    let spec = PresetSpec {
        name: "cylinder".into(),
        width: lathe::profile2d::Positive::new(2.0 * r),
        height: lathe::profile2d::Positive::new(h),
        params: Default::default(),
    };
    let body = Body { source: BodySource::Preset(spec), segments: Segments::new(segments).unwrap(), sweep: None };
    Node { transform: Transform::translation(at[0], at[1], at[2]), ..Node::new(name, NodeKind::Body(body)) }
}

fn composite(name: &str, op: Op, children: Vec<Node>) -> Node {
    Node::new(name, NodeKind::Composite(Composite { op, children }))
}

fn scene(nodes: Vec<Node>) -> Scene {
    Scene { nodes, ..Scene::default() }
}

/// Area of the regular `n`-gon of circumradius `r`.
fn ngon_area(n: u32, r: f64) -> f64 {
    0.5 * f64::from(n) * r * r * (TAU / f64::from(n)).sin()
}

fn body_mut(node: &mut Node) -> &mut Body {
    match &mut node.kind {
        NodeKind::Body(b) => b,
        _ => panic!("not a body"),
    }
}

fn children_mut(node: &mut Node) -> &mut Vec<Node> {
    match &mut node.kind {
        NodeKind::Composite(c) => &mut c.children,
        _ => panic!("not a composite"),
    }
}

/// Two nested unions of bodies that lie apart (no kernel needed) and a separate top-level body.
fn nested_scene() -> Scene {
    let inner = composite(
        "inner",
        Op::Union,
        vec![cylinder("b1", 0.5, 1.0, 12, [0.0, 0.0, 0.0]), cylinder("b2", 0.5, 1.0, 12, [2.0, 0.0, 0.0])],
    );
    let outer = composite("outer", Op::Union, vec![inner, cylinder("a2", 0.5, 1.0, 12, [4.0, 0.0, 0.0])]);
    scene(vec![outer, cylinder("c", 0.5, 1.0, 12, [0.0, 0.0, 5.0])])
}

#[test]
fn scene_edit_one_leaf_reevaluates_only_its_ancestors() {
    let mut s = nested_scene();
    let mut ev = Evaluator::new();
    let first = ev.evaluate(&s, &fixtures()).unwrap();
    assert_eq!(first.stats.evaluated.len(), 6, "{:?}", first.stats.evaluated);
    assert_eq!(first.stats.reused, 0);

    let again = ev.evaluate(&s, &fixtures()).unwrap();
    assert!(again.stats.evaluated.is_empty(), "{:?}", again.stats.evaluated);
    assert_eq!(again.stats.reused, 6);

    // Edit leaf b1: b1, inner and outer are rebuilt; b2, a2 and c come from the cache.
    let b1 = &mut children_mut(&mut children_mut(&mut s.nodes[0])[0])[0];
    body_mut(b1).segments = Segments::new(20).unwrap();
    let edited = ev.evaluate(&s, &fixtures()).unwrap();
    assert_eq!(
        edited.stats.evaluated,
        ["nodes[0].composite.children[0].composite.children[0]", "nodes[0].composite.children[0]", "nodes[0]"]
    );
    assert_eq!(edited.stats.reused, 3);
    assert_eq!(ev.total_evaluated(), 9);
    assert_ne!(edited.nodes[0].mesh.triangle_count(), first.nodes[0].mesh.triangle_count());
    assert!(std::sync::Arc::ptr_eq(&edited.nodes[1].mesh, &first.nodes[1].mesh));

    // A colour edit on a leaf also reaches its ancestors only.
    children_mut(&mut s.nodes[0])[1].color = Color::new([0.0, 1.0, 0.0, 1.0]);
    let recoloured = ev.evaluate(&s, &fixtures()).unwrap();
    assert_eq!(recoloured.stats.evaluated, ["nodes[0].composite.children[1]", "nodes[0]"]);

    // Moving a composite rebuilds it alone: its children's meshes are in its own frame.
    s.nodes[0].transform = Transform::translation(0.0, 3.0, 0.0);
    let moved = ev.evaluate(&s, &fixtures()).unwrap();
    assert_eq!(moved.stats.evaluated, ["nodes[0]"]);
    // The cache holds exactly the current scene's nodes.
    assert_eq!(ev.cached(), 6);
}

#[test]
fn scene_colours_of_two_bodies_survive_a_union() {
    let s = Scene::load(&fixtures().join("two_colours.json")).unwrap();
    let out = Evaluator::new().evaluate(&s, &fixtures()).unwrap();
    let merged = &out.merged;
    let tags: BTreeSet<SourceTag> = merged.tags.iter().copied().collect();
    assert_eq!(tags, BTreeSet::from([SourceTag(1), SourceTag(2)]));
    assert_eq!(merged.materials.len(), 2);
    assert_eq!(merged.materials[&SourceTag(1)].color, [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(merged.materials[&SourceTag(1)].name, "red");
    assert_eq!(merged.materials[&SourceTag(2)].color, [0.0, 0.0, 1.0, 1.0]);
    assert!(merged.validity().is_solid());
}

#[test]
fn scene_colours_survive_an_overlapping_difference() {
    // Needs the boolean kernel: the cutter overlaps the block.
    let mut cutter = cylinder("cutter", 0.5, 3.0, 16, [0.0, -0.5, 0.0]);
    cutter.color = Color::new([0.0, 0.0, 1.0, 1.0]);
    let mut block = cylinder("block", 1.0, 2.0, 16, [0.0, 0.0, 0.0]);
    block.color = Color::new([1.0, 0.0, 0.0, 1.0]);
    let s = scene(vec![composite("tube", Op::Difference, vec![block, cutter])]);
    let out = Evaluator::new().evaluate(&s, &fixtures()).unwrap();
    let m = &out.merged;
    let tags: BTreeSet<SourceTag> = m.tags.iter().copied().collect();
    assert_eq!(tags, BTreeSet::from([SourceTag(1), SourceTag(2)]));
    assert_eq!(m.materials[&SourceTag(1)].color, [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(m.materials[&SourceTag(2)].color, [0.0, 0.0, 1.0, 1.0]);
    let expected = 2.0 * (ngon_area(16, 1.0) - ngon_area(16, 0.5));
    assert!((m.volume() - expected).abs() < 1e-9 * expected, "{} vs {expected}", m.volume());
}

#[test]
fn scene_clipped_cylinder_is_closed_with_analytic_volume() {
    // Needs the boolean kernel. Cylinder r = 1, h = 2, 32 segments, cut at y = 0.5 keeping below,
    // then cut at x = 0.3 keeping x <= 0.3.
    let n = 32;
    let mut node = cylinder("c", 1.0, 2.0, n, [0.0, 0.0, 0.0]);
    node.clip = ClipPlane::new(glam::DVec3::Y, 0.5, Keep::Below);
    let out = Evaluator::new().evaluate(&scene(vec![node.clone()]), &fixtures()).unwrap();
    let m = &out.merged;
    assert!(m.validity().closed() && m.validity().is_solid(), "{:?}", m.validity());
    let expected = ngon_area(n, 1.0) * 0.5;
    assert!((m.volume() - expected).abs() < 1e-9 * expected, "{} vs {expected}", m.volume());

    node.clip = ClipPlane::new(glam::DVec3::X, 0.3, Keep::Below);
    let out = Evaluator::new().evaluate(&scene(vec![node]), &fixtures()).unwrap();
    let m = &out.merged;
    assert!(m.validity().is_solid(), "{:?}", m.validity());
    let expected = clipped_ngon_area(n, 1.0, 0.3) * 2.0;
    assert!((m.volume() - expected).abs() < 1e-9 * expected, "{} vs {expected}", m.volume());
    // The cap takes the body's colour: one tag only.
    assert!(m.tags.iter().all(|t| *t == SourceTag(1)));
}

/// Area of the part x ≤ `cut` of the regular n-gon with vertices (r cos θk, −r sin θk).
fn clipped_ngon_area(n: u32, r: f64, cut: f64) -> f64 {
    let pts: Vec<(f64, f64)> = (0..n)
        .map(|k| {
            let t = TAU * f64::from(k) / f64::from(n);
            (r * t.cos(), -r * t.sin())
        })
        .collect();
    let mut kept = Vec::new();
    for i in 0..pts.len() {
        let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
        let (ina, inb) = (a.0 <= cut, b.0 <= cut);
        if ina {
            kept.push(a);
        }
        if ina != inb {
            let s = (cut - a.0) / (b.0 - a.0);
            kept.push((cut, a.1 + s * (b.1 - a.1)));
        }
    }
    let m = kept.len();
    ((0..m).map(|i| kept[i].0 * kept[(i + 1) % m].1 - kept[(i + 1) % m].0 * kept[i].1).sum::<f64>() / 2.0).abs()
}

#[test]
fn scene_composition_with_hole_revolves_to_exact_volume() {
    // A 3 × 3 square on the axis minus a 1 × 1 square at r 1..2, h 1..2: a solid with an inner
    // toroidal void. Volumes of revolved n-gon prisms are exact up to rounding.
    let n = 24;
    let shape = Shape2d::Difference(vec![
        Shape2d::rect(0.0, 0.0, 3.0, 3.0).unwrap(),
        Shape2d::rect(1.0, 1.0, 2.0, 2.0).unwrap(),
    ]);
    let body = Body { source: BodySource::Composition(shape), segments: Segments::new(n).unwrap(), sweep: None };
    let s = scene(vec![Node::new("hollow", NodeKind::Body(body))]);
    let out = Evaluator::new().evaluate(&s, &fixtures()).unwrap();
    let m = &out.merged;
    let v = m.validity();
    assert!(v.is_solid(), "{v:?}");
    assert_eq!(v.components, 2);
    let unit = ngon_area(n, 1.0);
    let expected = unit * 9.0 * 3.0 - unit * (4.0 - 1.0) * 1.0;
    assert!((m.volume() - expected).abs() < 1e-9 * expected, "{} vs {expected}", m.volume());
}

#[test]
fn scene_composition_with_hole_over_a_half_turn_is_exact() {
    // Needs the boolean kernel: over a partial sweep the hole's end caps lie on the outer ones.
    let n = 12;
    let shape = Shape2d::Difference(vec![
        Shape2d::rect(0.0, 0.0, 3.0, 3.0).unwrap(),
        Shape2d::rect(1.0, 1.0, 2.0, 2.0).unwrap(),
    ]);
    let sweep = lathe::scene::Sweep::new(0.0, 180.0);
    let body = Body { source: BodySource::Composition(shape), segments: Segments::new(n).unwrap(), sweep };
    let s = scene(vec![Node::new("half", NodeKind::Body(body))]);
    let m = Evaluator::new().evaluate(&s, &fixtures()).unwrap().merged;
    assert!(m.validity().is_solid(), "{:?}", m.validity());
    let wedge = 0.5 * f64::from(n) * (std::f64::consts::PI / f64::from(n)).sin();
    let expected = wedge * (9.0 * 3.0 - 3.0 * 1.0);
    assert!((m.volume() - expected).abs() < 1e-9 * expected, "{} vs {expected}", m.volume());
}

#[test]
fn scene_composition_of_circle_on_axis_is_a_sphere() {
    let shape: Shape2d =
        serde_json::from_str(r#"{"circle": {"center": [0, 2], "radius": 1, "segments": 32}}"#).unwrap();
    let body = Body { source: BodySource::Composition(shape), segments: Segments::new(32).unwrap(), sweep: None };
    let s = scene(vec![Node::new("ball", NodeKind::Body(body))]);
    let m = Evaluator::new().evaluate(&s, &fixtures()).unwrap().merged;
    assert!(m.validity().is_solid(), "{:?}", m.validity());
    assert_eq!(m.validity().genus, Some(0));
    let sphere = 4.0 / 3.0 * std::f64::consts::PI;
    assert!(m.volume() < sphere && m.volume() > 0.95 * sphere, "{}", m.volume());
    let bb = m.bbox();
    assert_eq!((bb.min.y, bb.max.y), (1.0, 3.0));
}

#[test]
fn scene_import_is_reevaluated_when_the_file_changes() {
    let dir = scratch("import");
    let cube = fs::read_to_string(fixtures().join("meshes/cube.obj")).unwrap();
    fs::write(dir.join("part.obj"), &cube).unwrap();
    let import = Import { path: "part.obj".into(), weld: None };
    let mut node = Node::new("part", NodeKind::Import(import));
    node.color = Color::new([0.2, 0.4, 0.6, 1.0]);
    let s = scene(vec![node]);
    let mut ev = Evaluator::new();
    let first = ev.evaluate(&s, &dir).unwrap();
    assert!((first.merged.volume() - 1.0).abs() < 1e-12);
    assert!(first.merged.tags.iter().all(|t| *t == SourceTag(1)));
    assert_eq!(first.merged.materials[&SourceTag(1)].name, "part");
    assert!(ev.evaluate(&s, &dir).unwrap().stats.evaluated.is_empty());

    let doubled: String = cube
        .lines()
        .map(|l| match l.strip_prefix("v ") {
            Some(rest) => format!(
                "v {}\n",
                rest.split(' ').map(|c| format!("{}", 2.0 * c.parse::<f64>().unwrap())).collect::<Vec<_>>().join(" ")
            ),
            None => format!("{l}\n"),
        })
        .collect();
    fs::write(dir.join("part.obj"), doubled).unwrap();
    let second = ev.evaluate(&s, &dir).unwrap();
    assert_eq!(second.stats.evaluated, ["nodes[0]"]);
    assert!((second.merged.volume() - 8.0).abs() < 1e-12);

    fs::remove_file(dir.join("part.obj")).unwrap();
    let err = ev.evaluate(&s, &dir).unwrap_err();
    assert!(err.to_string().starts_with("node nodes[0] \"part\": cannot read"), "{err}");
}

#[test]
fn scene_hidden_nodes_skip_output_but_count_as_operands() {
    let mut hidden_child = cylinder("hidden", 0.5, 1.0, 8, [3.0, 0.0, 0.0]);
    hidden_child.visible = false;
    let group = composite("group", Op::Union, vec![cylinder("shown", 0.5, 1.0, 8, [0.0, 0.0, 0.0]), hidden_child]);
    let mut hidden_top = cylinder("ghost", 0.5, 1.0, 8, [0.0, 0.0, 9.0]);
    hidden_top.visible = false;
    let s = scene(vec![group, hidden_top]);
    let out = Evaluator::new().evaluate(&s, &fixtures()).unwrap();
    assert_eq!(out.nodes.len(), 1);
    assert_eq!(out.nodes[0].name, "group");
    let tags: BTreeSet<SourceTag> = out.merged.tags.iter().copied().collect();
    // The hidden child is in its parent's union; the hidden top-level node (tag 3) is not exported.
    assert_eq!(tags, BTreeSet::from([SourceTag(1), SourceTag(2)]));
}

#[test]
fn scene_children_inherit_the_composite_colour() {
    let mut own = cylinder("own", 0.5, 1.0, 8, [0.0, 0.0, 0.0]);
    own.color = Color::new([1.0, 1.0, 0.0, 1.0]);
    let mut group = composite("g", Op::Union, vec![own, cylinder("plain", 0.5, 1.0, 8, [2.0, 0.0, 0.0])]);
    group.color = Color::new([0.0, 1.0, 1.0, 1.0]);
    let loose = cylinder("loose", 0.5, 1.0, 8, [0.0, 0.0, 4.0]);
    let out = Evaluator::new().evaluate(&scene(vec![group, loose]), &fixtures()).unwrap();
    let mats = &out.merged.materials;
    assert_eq!(mats[&SourceTag(1)].color, [1.0, 1.0, 0.0, 1.0]);
    assert_eq!(mats[&SourceTag(2)].color, [0.0, 1.0, 1.0, 1.0]);
    assert_eq!(mats[&SourceTag(3)].color, Color::DEFAULT.rgba());
}

#[test]
fn scene_transforms_place_node_meshes() {
    let mut node = cylinder("c", 1.0, 2.0, 16, [1.0, 2.0, 3.0]);
    node.transform.scale = lathe::scene::Scale::new([1.0, -1.0, 1.0]).unwrap();
    let m: Mesh = Evaluator::new().evaluate(&scene(vec![node]), &fixtures()).unwrap().merged;
    let bb = m.bbox();
    assert_eq!((bb.min.y, bb.max.y), (0.0, 2.0));
    assert_eq!((bb.min.x, bb.max.x), (0.0, 2.0));
    // The mirror keeps the solid outward.
    assert!(m.validity().is_solid() && m.volume() > 0.0);
}

#[test]
fn scene_eval_error_names_the_node_path() {
    let mut bad = cylinder("bad", 0.5, 1.0, 8, [3.0, 0.0, 0.0]);
    if let BodySource::Preset(p) = &mut body_mut(&mut bad).source {
        p.name = "teapot".into();
    }
    let s = scene(vec![composite("g", Op::Union, vec![cylinder("ok", 0.5, 1.0, 8, [0.0; 3]), bad])]);
    let err = Evaluator::new().evaluate(&s, &fixtures()).unwrap_err();
    let SceneError::Eval { node, .. } = &err else { panic!("{err:?}") };
    assert_eq!(node, "nodes[0].composite.children[1] \"bad\"");
    let msg = err.to_string();
    assert!(msg.contains("teapot") && msg.contains("cylinder"), "{msg}");
}

#[test]
fn scene_all_features_fixture_evaluates_its_kernel_free_parts() {
    // The group is a union of a ring and a rod that lie apart; the vase is a partial sweep.
    let mut s = Scene::load(&fixtures().join("all_features.json")).unwrap();
    s.nodes.remove(1); // The clipped import needs the kernel (its plane crosses the cube).
    let out = Evaluator::new().evaluate(&s, &fixtures()).unwrap();
    assert_eq!(out.nodes.len(), 2);
    for top in &out.nodes {
        assert!(top.mesh.validity().is_solid(), "{}: {:?}", top.name, top.mesh.validity());
    }
}

#[test]
fn scene_demo_evaluates_to_solids() {
    // Needs the boolean kernel (the composite is a difference with an overlapping cutter, clipped).
    let s = lathe::scene::demo_scene().unwrap();
    let out = Evaluator::new().evaluate(&s, Path::new(".")).unwrap();
    assert_eq!(out.nodes.len(), 3);
    for top in &out.nodes {
        assert!(top.mesh.validity().is_solid(), "{}: {:?}", top.name, top.mesh.validity());
    }
    let tags: BTreeSet<SourceTag> = out.merged.tags.iter().copied().collect();
    assert_eq!(tags.len(), 4, "goblet, pawn, stepped base and cutter: {tags:?}");
}

#[test]
fn scene_composition_touching_the_axis_at_a_point_is_an_error() {
    // A square standing on one corner at the axis: revolved, it would pinch to a point.
    let shape: Shape2d = serde_json::from_str(r#"{"polygon": {"points": [[0, 1], [1, 0], [2, 1], [1, 2]]}}"#).unwrap();
    let body = Body { source: BodySource::Composition(shape), segments: Segments::new(16).unwrap(), sweep: None };
    let s = scene(vec![Node::new("diamond", NodeKind::Body(body))]);
    let err = Evaluator::new().evaluate(&s, &fixtures()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.starts_with("node nodes[0] \"diamond\": region 0, outer contour:"), "{msg}");
    assert!(msg.contains("axis"), "{msg}");
}

#[test]
fn scene_warnings_name_the_node_and_survive_the_cache() {
    let dir = scratch("warnings");
    // One triangle: an open mesh, which the reader accepts with a warning.
    fs::write(dir.join("sheet.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let sheet = Node::new("sheet", NodeKind::Import(Import { path: "sheet.obj".into(), weld: None }));
    let mut gone = cylinder("gone", 0.5, 1.0, 8, [5.0, 0.0, 0.0]);
    gone.clip = ClipPlane::new(glam::DVec3::Y, 3.0, Keep::Above);
    let apart = composite(
        "apart",
        Op::Intersection,
        vec![cylinder("a", 0.5, 1.0, 8, [0.0, 0.0, 9.0]), cylinder("b", 0.5, 1.0, 8, [3.0, 0.0, 9.0])],
    );
    let s = scene(vec![sheet, gone, apart]);
    let mut ev = Evaluator::new();
    for _ in 0..2 {
        let out = ev.evaluate(&s, &dir).unwrap();
        assert_eq!(out.warnings.len(), 3, "{:?}", out.warnings);
        assert!(out.warnings[0].starts_with("nodes[0] \"sheet\": ") && out.warnings[0].contains("open"));
        assert!(out.warnings[1].starts_with("nodes[1] \"gone\": the clip plane removes the whole solid"));
        assert!(out.warnings[2].starts_with("nodes[2] \"apart\": the intersection of its children is empty"));
        assert!(out.nodes[1].mesh.is_empty() && out.nodes[2].mesh.is_empty());
    }
}

/// Area of the side of the regular `n`-gon prism of circumradius `r` and height `h`.
fn ngon_side_area(n: u32, r: f64, h: f64) -> f64 {
    f64::from(n) * 2.0 * r * (TAU / f64::from(2 * n)).sin() * h
}

#[test]
fn scene_bodies_turned_alike_combine_as_they_were_built() {
    // A bore flush with both caps of its cylinder, the two bodies turned and moved alike, one by
    // one (not as a composite). Turned in world coordinates the caps no longer lie in one plane to
    // the last bit, and the exact difference of those rounded solids keeps slabs an ulp thick over
    // the bore's ends (area 25.09 for 23.54 at 40°, 25° and 48 segments; 24.89 for 23.45 at 0.3 rad
    // about (2, −1, 3) and 24 segments); combined in the bodies' common frame, the tube is the one
    // they were built as, turned after. The third bore is a narrower one widened by its scale.
    use lathe::scene::{Quaternion, Rotation, Scale};
    let h = 2.0;
    let axis = glam::DVec3::new(2.0, -1.0, 3.0).normalize();
    let about_axis = Rotation::Quaternion(Quaternion::new(glam::DQuat::from_axis_angle(axis, 0.3).to_array()).unwrap());
    for (rotate, n, bore_scale) in [
        (Rotation::Euler([40.0, 0.0, 25.0]), 48, 1.0),
        (about_axis, 24, 1.0),
        (Rotation::Euler([0.0, 30.0, 70.0]), 32, 2.0),
    ] {
        let turned = |mut node: Node| {
            node.transform.rotate = rotate;
            node.transform.translate = [0.4, -1.1, 0.7];
            node
        };
        let outer = turned(cylinder("outer", 1.0, h, n, [0.0; 3]));
        let mut bore = turned(cylinder("bore", 0.5 / bore_scale, h, n, [0.0; 3]));
        bore.transform.scale = Scale::new([bore_scale, 1.0, bore_scale]).unwrap();
        let tube = composite("tube", Op::Difference, vec![outer, bore]);
        let m = Evaluator::new().evaluate(&scene(vec![tube]), &fixtures()).unwrap().merged;
        assert!(m.validity().is_solid(), "{rotate:?}: {:?}", m.validity());
        let volume = h * (ngon_area(n, 1.0) - ngon_area(n, 0.5));
        let area =
            ngon_side_area(n, 1.0, h) + ngon_side_area(n, 0.5, h) + 2.0 * (ngon_area(n, 1.0) - ngon_area(n, 0.5));
        assert!((m.volume() - volume).abs() < 1e-9 * volume, "{rotate:?}: volume {} vs {volume}", m.volume());
        assert!((m.area() - area).abs() < 1e-9 * area, "{rotate:?}: area {} vs {area}", m.area());
    }
}

/// The turn (Euler degrees) and the place of [`turned`].
const TURN: [f64; 3] = [35.0, -20.0, 50.0];
const PLACE: [f64; 3] = [0.4, -1.1, 0.7];

/// `node` turned by [`TURN`] and moved to [`PLACE`]: how the tests of bodies turned alike place
/// each of them.
fn turned(mut node: Node) -> Node {
    node.transform.rotate = lathe::scene::Rotation::Euler(TURN);
    node.transform.translate = PLACE;
    node
}

#[test]
fn scene_operands_turned_alike_among_others_are_combined_in_their_frame_first() {
    // A tube made of a cylinder and a bore flush with its caps, both turned alike, with a third
    // operand that is not turned: a cross bore (difference), a ball (union). The two turned alike
    // are combined in their common frame first, so the result is that of the tube built as a
    // composite and turned as a whole: the same mesh. Combined in world coordinates, all three at
    // once, the rounded caps left slabs an ulp thick over the bore's ends.
    let n = 40;
    // Unturned, upright through points of the tube's wall (a cross bore) and of its outer side.
    let at = |local: glam::DVec3, h: f64| {
        let p = lathe::scene::Rotation::Euler(TURN).matrix() * local + glam::DVec3::from_array(PLACE);
        [p.x, p.y - h / 2.0, p.z]
    };
    let cross = cylinder("cross", 0.15, 3.0, 16, at(glam::DVec3::new(0.75, 1.0, 0.0), 3.0));
    let ball = cylinder("ball", 0.6, 1.2, 24, at(glam::DVec3::new(0.0, 1.0, 1.0), 1.2));
    for (op, other) in [(Op::Difference, cross), (Op::Union, ball)] {
        let (a, b) = (cylinder("outer", 1.0, 2.0, n, [0.0; 3]), cylinder("bore", 0.5, 2.0, n, [0.0; 3]));
        let (b, inner) = match op {
            // The union's second body is a flange on the same cap plane.
            Op::Union => (cylinder("flange", 1.5, 0.5, n, [0.0; 3]), Op::Union),
            _ => (b, Op::Difference),
        };
        let tube = turned(composite("tube", inner, vec![a.clone(), b.clone()]));
        let mixed = composite("mixed", op, vec![turned(a), turned(b), other.clone()]);
        let built = composite("built", op, vec![tube.clone(), other]);
        let mut ev = Evaluator::new();
        let m = ev.evaluate(&scene(vec![mixed]), &fixtures()).unwrap().merged;
        let want = ev.evaluate(&scene(vec![built]), &fixtures()).unwrap().merged;
        assert!(m.validity().is_solid(), "{op:?}: {:?}", m.validity());
        let alone = ev.evaluate(&scene(vec![tube]), &fixtures()).unwrap().merged;
        assert!((m.volume() - alone.volume()).abs() > 0.01, "{op:?}: the third operand changes nothing");
        assert!((m.area() - want.area()).abs() < 1e-12 * want.area(), "{op:?}: area {} vs {}", m.area(), want.area());
        assert!(
            (m.volume() - want.volume()).abs() < 1e-12 * want.volume(),
            "{op:?}: volume {} vs {}",
            m.volume(),
            want.volume()
        );
        assert_eq!((&m.positions, &m.triangles), (&want.positions, &want.triangles), "{op:?}");
    }
}

#[test]
fn scene_composites_of_bodies_turned_alike_keep_their_common_frame() {
    // A flanged tube: the union of a cylinder and a wider, shorter one standing on the same cap
    // plane, minus a bore flush with both ends, every body turned and moved alike. The union is made
    // in the bodies' common frame and keeps it, so the difference with the bore is made there too.
    let n = 40;
    let body = composite(
        "body",
        Op::Union,
        vec![turned(cylinder("tube", 1.0, 2.0, n, [0.0; 3])), turned(cylinder("flange", 1.5, 0.5, n, [0.0; 3]))],
    );
    let bore = turned(cylinder("bore", 0.5, 2.0, n, [0.0; 3]));
    let part = composite("part", Op::Difference, vec![body, bore]);
    let m = Evaluator::new().evaluate(&scene(vec![part]), &fixtures()).unwrap().merged;
    assert!(m.validity().is_solid(), "{:?}", m.validity());
    let disc = |r: f64| ngon_area(n, r);
    let volume = 2.0 * (disc(1.0) - disc(0.5)) + 0.5 * (disc(1.5) - disc(1.0));
    let area = ngon_side_area(n, 1.0, 1.5)
        + ngon_side_area(n, 1.5, 0.5)
        + ngon_side_area(n, 0.5, 2.0)
        + (disc(1.5) - disc(0.5))
        + (disc(1.5) - disc(1.0))
        + (disc(1.0) - disc(0.5));
    assert!((m.volume() - volume).abs() < 1e-9 * volume, "volume {} vs {volume}", m.volume());
    assert!((m.area() - area).abs() < 1e-9 * area, "area {} vs {area}", m.area());
}

#[test]
fn scene_quarter_turns_are_exact() {
    // A cylinder laid along +Z by a quarter turn about X, minus a bore laid along it by the opposite
    // quarter turn and moved back by its length, flush with both caps. Through a quaternion, cos 90°
    // is 6·10⁻¹⁷ and the matrix has entries of 2·10⁻¹⁶ where 0 belongs: the caps were tilted, not
    // flush, and the difference kept slabs an ulp thick over the bore's ends. As in OpenSCAD (and as a
    // revolve's angles), the sine and cosine of a multiple of 90° are exact.
    use lathe::scene::{Rotation, Transform};
    let (n, h) = (40, 2.0);
    let mut outer = cylinder("outer", 1.0, h, n, [0.0; 3]);
    outer.transform.rotate = Rotation::Euler([90.0, 0.0, 0.0]);
    let mut bore = cylinder("bore", 0.5, h, n, [0.0, 0.0, h]);
    bore.transform.rotate = Rotation::Euler([-90.0, 0.0, 0.0]);
    let tube = composite("tube", Op::Difference, vec![outer, bore]);
    let m = Evaluator::new().evaluate(&scene(vec![tube]), &fixtures()).unwrap().merged;
    assert!(m.validity().is_solid(), "{:?}", m.validity());
    let volume = h * (ngon_area(n, 1.0) - ngon_area(n, 0.5));
    let area = ngon_side_area(n, 1.0, h) + ngon_side_area(n, 0.5, h) + 2.0 * (ngon_area(n, 1.0) - ngon_area(n, 0.5));
    assert!((m.volume() - volume).abs() < 1e-9 * volume, "volume {} vs {volume}", m.volume());
    assert!((m.area() - area).abs() < 1e-9 * area, "area {} vs {area}", m.area());
    let bb = m.bbox();
    assert_eq!((bb.min.z, bb.max.z), (0.0, h));
    // Quarter and half turns map axes onto axes exactly.
    let t = |e: [f64; 3]| Transform { rotate: Rotation::Euler(e), ..Transform::IDENTITY }.matrix();
    let p = glam::DVec3::new(0.3, 2.0, -0.7);
    assert_eq!(t([90.0, 0.0, 0.0]).transform_point3(p), glam::DVec3::new(0.3, 0.7, 2.0));
    assert_eq!(t([0.0, 180.0, 0.0]).transform_point3(p), glam::DVec3::new(-0.3, 2.0, 0.7));
    assert_eq!(t([0.0, 0.0, -270.0]).transform_point3(p), glam::DVec3::new(-2.0, 0.3, -0.7));
}
