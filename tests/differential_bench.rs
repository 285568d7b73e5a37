//! `lathe bench booleans` on a small configuration: both libraries run on the same meshes and the
//! report has every field, in text and in JSON.

#[path = "../src/cli/bench_booleans.rs"]
#[allow(dead_code)]
mod bench_booleans;

use bench_booleans::{run_config, Config};

fn small() -> Config {
    Config { spheres: vec![24], segments: vec![16, 32, 64], tubes: vec![16], reps: 2, memory_sphere: Some(24) }
}

#[test]
fn bench_json_reports_both_libraries_on_every_case() {
    let mut out = Vec::new();
    let result = run_config(&small(), true, &mut out);
    let text = String::from_utf8(out).expect("UTF-8 report");
    assert!(result.is_ok(), "{result:?}\n{text}");
    let lines: Vec<serde_json::Value> =
        text.lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"))).collect();
    let cases: Vec<&serde_json::Value> = lines.iter().filter(|v| v.get("case").is_some()).collect();
    let names: Vec<&str> = cases.iter().filter_map(|v| v["case"].as_str()).collect();
    assert_eq!(names, ["spheres-24", "coaxial-revolve-16", "coaxial-revolve-32", "coaxial-revolve-64", "tube-16"]);
    for v in &cases {
        assert!(v["lathe_ms"].as_f64().is_some_and(|t| t >= 0.0), "{v}");
        assert!(v["lathe_checked_ms"].as_f64().is_some_and(|t| t >= 0.0), "{v}");
        assert!(v["manifold_ms"].as_f64().is_some_and(|t| t > 0.0), "{v}");
        assert!(v["ratio"].as_f64().is_some(), "{v}");
        assert!(v["lathe_tris_out"].as_u64().is_some_and(|n| n > 0), "{v}");
        assert!(v["manifold_tris_out"].as_u64().is_some_and(|n| n > 0), "{v}");
        assert!(v["tris_in"][0].as_u64().is_some_and(|n| n > 0), "{v}");
    }
    // The sphere meshes are manifold3d's own: sphere(1, 24) has 24²/2 triangles, and so has its copy.
    assert_eq!(cases[0]["tris_in"], serde_json::json!([288, 288]));
    let growth = lines.iter().find_map(|v| v.get("growth")).expect("growth line");
    assert!(growth["lathe"].as_f64().is_some() && growth["manifold"].as_f64().is_some(), "{growth}");
    let memory = lines.iter().find_map(|v| v.get("memory")).expect("memory line");
    assert!(memory["manifold_peak_delta_kib"].as_u64().is_some(), "{memory}");
    assert!(memory["lathe_peak_delta_kib"].as_u64().is_some(), "{memory}");
}

#[test]
fn bench_table_has_one_line_per_case_and_the_summaries() {
    let mut out = Vec::new();
    let result = run_config(&small(), false, &mut out);
    let text = String::from_utf8(out).expect("UTF-8 report");
    assert!(result.is_ok(), "{result:?}\n{text}");
    assert_eq!(text.lines().filter(|l| l.contains("ratio")).count(), 5, "{text}");
    assert!(text.contains("growth exponent 32->64 segments"), "{text}");
    assert!(text.contains("peak memory of the boolean on spheres-24"), "{text}");
}
