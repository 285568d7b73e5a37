//! Scene files: round trips, every load error with its JSON path and line, atomic saves.

use std::fs;
use std::path::{Path, PathBuf};

use lathe::scene::{demo_scene, Scene, SceneError, DEMO_JSON};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenes")
}

/// A fresh scratch directory under the target dir, unique per test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("scene_file_{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// Parses `text` from the fixtures directory and returns the `Invalid` error's parts.
fn invalid(text: &str) -> (String, usize, String) {
    match Scene::from_json_str(text, &fixtures()) {
        Err(SceneError::Invalid { path, line, message, .. }) => (path, line, message),
        other => panic!("expected an Invalid error, got {other:?}"),
    }
}

/// A one-node scene whose node is `node`, laid out so that the node starts on line 4.
fn with_node(node: &str) -> String {
    format!("{{\n  \"version\": 1,\n  \"nodes\": [\n{node}\n  ]\n}}")
}

#[test]
fn scene_round_trip_save_load_is_equal() {
    let dir = scratch("round_trip");
    fs::create_dir_all(dir.join("meshes")).unwrap();
    fs::copy(fixtures().join("meshes/cube.obj"), dir.join("meshes/cube.obj")).unwrap();
    for name in ["demo.json", "all_features.json", "two_colours.json"] {
        let scene = Scene::load(&fixtures().join(name)).unwrap();
        let path = dir.join(name);
        scene.save(&path).unwrap();
        let back = Scene::load(&path).unwrap();
        assert_eq!(back, scene, "{name}");
        // Saving what was loaded gives the same bytes: the format is canonical.
        let again = dir.join(format!("again_{name}"));
        back.save(&again).unwrap();
        assert_eq!(fs::read(&path).unwrap(), fs::read(&again).unwrap(), "{name}");
    }
}

#[test]
fn demo_scene_is_the_embedded_fixture() {
    let scene = demo_scene().unwrap();
    assert_eq!(scene, Scene::load(&fixtures().join("demo.json")).unwrap());
    assert!(DEMO_JSON.contains("\"version\": 1"));
}

#[test]
fn scene_error_unknown_field_names_path_and_line() {
    let text = with_node("    {\n      \"name\": \"a\",\n      \"body\": {\"preset\": {\"name\": \"cylinder\"}},\n      \"colour\": [1, 0, 0, 1]\n    }");
    let (path, line, message) = invalid(&text);
    assert_eq!(path, "nodes[0].colour");
    assert_eq!(line, 7);
    assert!(message.contains("unknown field `colour`") && message.contains("`color`"), "{message}");
}

#[test]
fn scene_error_wrong_type_names_path_and_line() {
    let text =
        with_node("    {\"name\": \"a\",\n     \"body\": {\"preset\": {\"name\": \"cylinder\", \"width\": \"wide\"}}}");
    let (path, line, message) = invalid(&text);
    assert_eq!(path, "nodes[0].body.preset.width");
    assert_eq!(line, 5);
    assert!(message.contains("invalid type: string \"wide\""), "{message}");
}

#[test]
fn scene_error_negative_size_names_path_and_line() {
    let text = with_node(
        "    {\"name\": \"g\", \"composite\": {\"op\": \"union\", \"children\": [\n      {\"name\": \"ok\", \"body\": {\"preset\": {\"name\": \"sphere\"}}},\n      {\"name\": \"bad\", \"body\": {\"composition\": {\"rect\": {\"corner\": [0, 0],\n        \"size\": [1, -2]}}}}\n    ]}}",
    );
    let (path, line, message) = invalid(&text);
    assert_eq!(path, "nodes[0].composite.children[1].body.composition.rect.size[1]");
    assert_eq!(line, 7);
    assert!(message.contains("-2 is not a positive size"), "{message}");
}

#[test]
fn scene_error_too_few_segments_names_path_and_line() {
    let text = with_node(
        "    {\"name\": \"g\", \"composite\": {\"op\": \"union\", \"children\": [\n      {\"name\": \"c\",\n       \"body\": {\"preset\": {\"name\": \"cone\"}, \"segments\": 2}}\n    ]}}",
    );
    let (path, line, message) = invalid(&text);
    assert_eq!(path, "nodes[0].composite.children[0].body.segments");
    assert_eq!(line, 6);
    assert!(message.contains("2 segments is too few") && message.contains("at least 3"), "{message}");
}

#[test]
fn scene_error_missing_import_names_path_and_line() {
    let text = with_node("    {\"name\": \"m\",\n     \"import\": {\n       \"path\": \"meshes/nope.obj\"}}");
    match Scene::from_json_str(&text, &fixtures()) {
        Err(e @ SceneError::MissingImport { .. }) => {
            let SceneError::MissingImport { path, line, .. } = &e else { unreachable!() };
            assert_eq!(path, "nodes[0].import.path");
            assert_eq!(*line, 6);
            let msg = e.to_string();
            assert!(msg.contains("meshes/nope.obj") && msg.contains("relative to the scene file"), "{msg}");
        }
        other => panic!("expected MissingImport, got {other:?}"),
    }
    // The same file exists next to the fixtures: relative paths resolve against the scene's dir.
    let ok = with_node("    {\"name\": \"m\", \"import\": {\"path\": \"meshes/cube.obj\"}}");
    Scene::from_json_str(&ok, &fixtures()).unwrap();
}

#[test]
fn scene_error_bad_version_syntax_and_node_kind() {
    let (path, line, message) = invalid("{\n  \"version\": 2,\n  \"nodes\": []\n}");
    assert_eq!((path.as_str(), line), ("version", 2));
    assert!(message.contains("version 2 is not supported"), "{message}");

    let (_, line, message) = invalid("{\n  \"version\": 1,\n  \"nodes\": [,]\n}");
    assert_eq!(line, 3);
    assert!(message.contains("expected value"), "{message}");

    let (path, _, message) = invalid("{\"nodes\": []}");
    assert_eq!(path, ".");
    assert!(message.contains("missing field `version`"), "{message}");

    let (path, _, message) = invalid(&with_node(
        "    {\"name\": \"two\", \"body\": {\"preset\": {\"name\": \"cone\"}}, \"import\": {\"path\": \"x.obj\"}}",
    ));
    assert_eq!(path, "nodes[0]");
    assert!(message.contains("exactly one of `body`, `import`, `composite`"), "{message}");

    let (path, _, message) = invalid(&with_node(
        "    {\"name\": \"c\", \"body\": {\"preset\": {\"name\": \"cone\"}}, \"color\": [1, 2, 0, 1]}",
    ));
    assert_eq!(path, "nodes[0].color");
    assert!(message.contains("outside [0, 1]"), "{message}");

    let (path, _, message) = invalid(&with_node(
        "    {\"name\": \"c\", \"body\": {\"preset\": {\"name\": \"cone\"}}, \"clip\": {\"normal\": [0, 0, 0]}}",
    ));
    assert_eq!(path, "nodes[0].clip.normal");
    assert!(message.contains("clip normal is zero"), "{message}");
}

#[test]
fn scene_error_unknown_active_camera() {
    let text = "{\n  \"version\": 1,\n  \"nodes\": [],\n  \"active_camera\": \"top\"\n}";
    match Scene::from_json_str(text, &fixtures()) {
        Err(e @ SceneError::UnknownCamera { line: 4, .. }) => {
            assert!(e.to_string().contains("\"top\""), "{e}")
        }
        other => panic!("expected UnknownCamera on line 4, got {other:?}"),
    }
}

#[test]
fn scene_error_bad_or_duplicate_camera_names_its_line() {
    let cam = |name: &str, pos: &str| {
        format!(
            "{{\"name\": \"{name}\", \"position\": {pos}, \"target\": [0, 0, 0], \"up\": [0, 1, 0], \"projection\": {{\"type\": \"perspective\", \"fov_y_deg\": 45}}}}"
        )
    };
    let text = format!(
        "{{\n  \"version\": 1,\n  \"cameras\": [\n    {},\n    {}\n  ]\n}}",
        cam("a", "[0, 0, 5]"),
        cam("b", "[0, 0, 0]")
    );
    match Scene::from_json_str(&text, &fixtures()) {
        Err(e @ SceneError::View { line: 5, .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("`cameras[1]`") && msg.contains("no viewing direction"), "{msg}");
        }
        other => panic!("expected a camera error on line 5, got {other:?}"),
    }
    let text = format!("{{\"version\": 1,\n\"cameras\": [{}, {}]}}", cam("a", "[0, 0, 5]"), cam("a", "[0, 0, 6]"));
    let err = Scene::from_json_str(&text, &fixtures()).unwrap_err();
    assert!(err.to_string().contains("used twice"), "{err}");
    let scene = Scene::load(&fixtures().join("demo.json")).unwrap();
    assert_eq!(scene.camera().map(|c| c.name.as_str()), Some("front"));
}

#[test]
fn scene_error_message_has_line_column_and_path() {
    let text = with_node("    {\"name\": \"a\", \"body\": {\"preset\": {\"name\": \"cone\"}, \"segments\": 1}}");
    let e = Scene::from_json_str(&text, &fixtures()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("line 4, column "), "{msg}");
    assert!(msg.contains("at `nodes[0].body.segments`"), "{msg}");
}

#[test]
fn scene_save_over_a_directory_fails_and_leaves_it() {
    let dir = scratch("over_dir");
    let target = dir.join("scene.json");
    fs::create_dir(&target).unwrap();
    fs::write(target.join("keep.txt"), "x").unwrap();
    let err = demo_scene().unwrap().save(&target).unwrap_err();
    assert!(matches!(err, SceneError::Write { .. }), "{err:?}");
    assert!(err.to_string().contains("previous file is unchanged"), "{err}");
    assert_eq!(fs::read_to_string(target.join("keep.txt")).unwrap(), "x");
    // No temporary file is left behind.
    let names: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("scene.json")]);
}

#[test]
fn scene_save_failure_keeps_the_old_file() {
    let dir = scratch("blocked_tmp");
    let target = dir.join("scene.json");
    let old = "{\"version\": 1, \"nodes\": []}\n";
    fs::write(&target, old).unwrap();
    // Block the temporary file's name with a directory: creating it fails before anything is
    // written, whoever runs the test (root ignores permission bits, not file types).
    let tmp = dir.join(format!(".scene.json.tmp-{}", std::process::id()));
    fs::create_dir(&tmp).unwrap();
    let err = demo_scene().unwrap().save(&target).unwrap_err();
    assert!(matches!(err, SceneError::Write { .. }), "{err:?}");
    assert_eq!(fs::read_to_string(&target).unwrap(), old);
    fs::remove_dir(&tmp).unwrap();
    // With the way clear the save goes through, replacing the file whole.
    demo_scene().unwrap().save(&target).unwrap();
    assert_eq!(Scene::load(&target).unwrap(), demo_scene().unwrap());
}

#[test]
fn scene_save_into_read_only_dir_never_damages_the_old_file() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = scratch("read_only");
    let target = dir.join("scene.json");
    let old = Scene::default();
    old.save(&target).unwrap();
    fs::set_permissions(&dir, fs::Permissions::from_mode(0o555)).unwrap();
    let result = demo_scene().unwrap().save(&target);
    fs::set_permissions(&dir, fs::Permissions::from_mode(0o755)).unwrap();
    // Unprivileged users get an error; root may write anyway. Either way the file is whole.
    let now = Scene::load(&target).unwrap();
    match result {
        Err(SceneError::Write { .. }) => assert_eq!(now, old),
        Err(e) => panic!("unexpected error {e:?}"),
        Ok(()) => assert_eq!(now, demo_scene().unwrap()),
    }
}

#[test]
fn scene_load_missing_file_is_a_read_error() {
    let err = Scene::load(&fixtures().join("no_such_scene.json")).unwrap_err();
    assert!(matches!(err, SceneError::Read { .. }), "{err:?}");
    assert!(err.to_string().contains("no_such_scene.json"), "{err}");
}
