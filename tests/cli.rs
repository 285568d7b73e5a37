//! The `lathe` binary end to end: commands, formats, JSON keys, one-line errors and exit codes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lathe(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lathe")).args(args).output().expect("the lathe binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lathe-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A bad-input failure: exit code 2, exactly one line on stderr, no panic text.
fn assert_bad_input(o: &Output, must_mention: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected: {err}");
    assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "{err}");
    for m in must_mention {
        assert!(err.contains(m), "stderr should mention {m:?}: {err}");
    }
}

fn info_json(path: &Path) -> serde_json::Value {
    let o = lathe(&["info", s(path), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("info --json prints one JSON object")
}

#[test]
fn revolve_every_preset_to_every_format_gives_a_solid() {
    let presets = ["cylinder", "cone", "frustum", "sphere", "torus", "capsule", "tube", "bowl", "vase", "pawn"];
    let exts = ["glb", "gltf", "obj", "stl"];
    for (i, preset) in presets.iter().enumerate() {
        let ext = exts[i % exts.len()];
        let out = tmp(&format!("{preset}.{ext}"));
        let o = lathe(&["revolve", "--preset", preset, "--segments", "24", "-o", s(&out)]);
        assert!(o.status.success(), "{preset}: {}", stderr(&o));
        let j = info_json(&out);
        for key in
            ["triangles", "vertices", "closed", "manifold", "oriented", "volume", "area", "genus", "components", "bbox"]
        {
            assert!(j.get(key).is_some(), "info --json lacks {key}: {j}");
        }
        assert_eq!(j["closed"], true, "{preset}.{ext}: {j}");
        assert_eq!(j["manifold"], true, "{preset}.{ext}: {j}");
        assert_eq!(j["oriented"], true, "{preset}.{ext}: {j}");
        assert!(j["volume"].as_f64().unwrap() > 0.0);
        let genus = if matches!(*preset, "torus" | "tube") { 1 } else { 0 };
        assert_eq!(j["genus"], genus, "{preset}: {j}");
    }
}

#[test]
fn revolve_with_size_params_and_sweep() {
    let out = tmp("cyl.obj");
    let o =
        lathe(&["revolve", "--preset", "cylinder", "--width", "2", "--height", "3", "--segments", "4", "-o", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A square prism with circumradius 1: area 2, height 3.
    let v = info_json(&out)["volume"].as_f64().unwrap();
    assert!((v - 6.0).abs() < 1e-12, "{v}");
    let out = tmp("quarter.stl");
    let o = lathe(&["revolve", "--preset", "torus", "--param", "tube=0.2", "--sweep", "0:90", "-o", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j = info_json(&out);
    assert_eq!(j["genus"], 0);
    assert_eq!(j["closed"], true);
}

#[test]
fn revolve_profile_file() {
    let profile = tmp("ring.json");
    std::fs::write(
        &profile,
        r#"{"points": [{"r": 1, "h": 0}, {"r": 2, "h": 0}, {"r": 2, "h": 1}, {"r": 1, "h": 1}], "closed": true}"#,
    )
    .unwrap();
    let out = tmp("ring.glb");
    let o = lathe(&["revolve", "--profile", s(&profile), "--segments", "3", "-o", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j = info_json(&out);
    assert_eq!(j["genus"], 1);
    // Triangular prism ring: (3/2)·sin(2π/3)·(2² − 1²)·1.
    let expected = 1.5 * (2.0 * std::f64::consts::PI / 3.0).sin() * 3.0;
    let v = j["volume"].as_f64().unwrap();
    assert!((v - expected).abs() < 1e-6 * expected, "{v} vs {expected}");
}

#[test]
fn convert_keeps_triangles_and_volume() {
    let a = tmp("pawn.obj");
    assert!(lathe(&["revolve", "--preset", "pawn", "-o", s(&a)]).status.success());
    let b = tmp("pawn-ascii.stl");
    let o = lathe(&["convert", s(&a), s(&b), "--ascii"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (ja, jb) = (info_json(&a), info_json(&b));
    assert_eq!(ja["triangles"], jb["triangles"]);
    assert_eq!(ja["vertices"], jb["vertices"]);
    assert_eq!(ja["volume"], jb["volume"], "OBJ and ASCII STL both keep f64 exactly");
}

#[test]
fn presets_lists_all_ten_with_parameters() {
    let o = lathe(&["presets"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for p in ["cylinder", "cone", "frustum", "sphere", "torus", "capsule", "tube", "bowl", "vase", "pawn"] {
        assert!(text.lines().any(|l| l.starts_with(p)), "{p} missing:\n{text}");
    }
    assert!(text.contains("--param"), "{text}");
}

#[test]
fn bad_inputs_exit_2_with_one_line_naming_the_place() {
    let out = tmp("x.stl");
    assert_bad_input(&lathe(&["revolve", "--preset", "nope", "-o", s(&out)]), &["nope", "cylinder"]);
    assert_bad_input(&lathe(&["revolve", "--preset", "cylinder", "--segments", "2", "-o", s(&out)]), &["3"]);
    assert_bad_input(&lathe(&["revolve", "--preset", "cylinder", "--sweep", "10:10", "-o", s(&out)]), &[]);
    assert_bad_input(&lathe(&["revolve", "--preset", "cylinder", "--sweep", "0:400", "-o", s(&out)]), &[]);
    assert_bad_input(&lathe(&["revolve", "--preset", "cylinder", "-o", s(&tmp("x.xyz"))]), &["xyz"]);
    assert_bad_input(&lathe(&["info", s(&tmp("missing.stl"))]), &["missing.stl"]);
    let nowhere = tmp("no-such-dir").join("x.glb");
    assert_bad_input(&lathe(&["revolve", "--preset", "cone", "-o", s(&nowhere)]), &["no-such-dir"]);

    let profile = tmp("bad.json");
    std::fs::write(&profile, "{\"points\": [\n  {\"r\": 0, \"h\": 0},\n  {\"r\": -1, \"h\": 1}\n]}").unwrap();
    assert_bad_input(&lathe(&["revolve", "--profile", s(&profile), "-o", s(&out)]), &["bad.json", "line 3"]);

    let obj = tmp("bad.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap();
    assert_bad_input(&lathe(&["info", s(&obj)]), &["bad.obj:4"]);

    let stl = tmp("truncated.stl");
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&5u32.to_le_bytes());
    bytes.extend_from_slice(&[0u8; 60]);
    std::fs::write(&stl, bytes).unwrap();
    assert_bad_input(&lathe(&["info", s(&stl)]), &["truncated.stl", "byte"]);
}

#[test]
fn usage_errors_exit_2() {
    let o = lathe(&["revolve"]);
    assert_eq!(o.status.code(), Some(2));
    let o = lathe(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}
