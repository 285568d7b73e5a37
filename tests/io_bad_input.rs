//! Broken files of every format: each gives a clear error (or a warning) that names the file and
//! the place — line and column for text, byte offset for binary, JSON path for glTF structure.

use std::path::PathBuf;

use lathe::io::{read_mesh, ImportOptions, IoError, Place};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/bad").join(name)
}

/// Reads a fixture that must fail; checks the message names the file, the place and `words`.
fn fails(name: &str, place: Place, words: &[&str]) -> IoError {
    let e = read_mesh(&fixture(name), &ImportOptions::default()).expect_err(name);
    let msg = e.to_string();
    assert!(msg.contains(name), "{name}: message does not name the file: {msg}");
    assert_eq!(e.place(), Some(&place), "{name}: {msg}");
    for w in words {
        assert!(msg.contains(w), "{name}: message lacks {w:?}: {msg}");
    }
    assert!(e.is_bad_input(), "{name}: {e:?}");
    e
}

#[test]
fn truncated_binary_stl_names_the_byte_offset() {
    let e = fails("truncated.stl", Place::Byte(134), &["truncated", "2 triangles", "triangle 1"]);
    assert!(e.to_string().contains(": byte 134:"), "{e}");
}

#[test]
fn binary_stl_with_wrong_triangle_count_is_refused() {
    fails("wrong_count.stl", Place::Byte(80), &["count is wrong", "announces 1 triangles", "room for 3"]);
}

#[test]
fn ascii_stl_with_a_bad_number_names_line_and_column() {
    let e = fails("bad_number.stl", Place::line_col(13, 16), &["bad number \"1,5\""]);
    assert!(e.to_string().contains("bad_number.stl:13:16:"), "{e}");
}

#[test]
fn ascii_stl_with_nan_is_refused() {
    fails("nan.stl", Place::line_col(5, 16), &["non-finite"]);
}

#[test]
fn obj_index_out_of_range_names_the_line() {
    fails("index_out_of_range.obj", Place::line_col(9, 7), &["index 5 is out of range", "4 vertices are defined"]);
}

#[test]
fn obj_with_nan_is_refused() {
    fails("nan.obj", Place::line_col(3, 5), &["non-finite"]);
}

#[test]
fn obj_with_missing_mtl_warns_and_reads_the_mesh() {
    let r = read_mesh(&fixture("missing_mtl.obj"), &ImportOptions::default()).unwrap();
    assert_eq!(r.mesh.triangle_count(), 4);
    assert!(r.mesh.validity().is_solid());
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    assert!(r.warnings[0].contains("missing_mtl.obj:2:") && r.warnings[0].contains("does_not_exist.mtl"));
    assert_eq!(r.mesh.materials.values().next().map(|m| m.name.as_str()), Some("steel"));
}

#[test]
fn gltf_with_bad_json_names_the_line() {
    let e = fails("bad_json.gltf", Place::line_col(5, 3), &["invalid glTF JSON", "expected `,`"]);
    assert!(e.to_string().contains("bad_json.gltf:5:3:"), "{e}");
}

#[test]
fn gltf_with_missing_bin_names_the_buffer_and_the_file() {
    let e = fails("missing_bin.gltf", Place::Json("buffers[0]".into()), &["missing.bin", "cannot be read"]);
    assert!(matches!(e, IoError::MissingFile { .. }));
}

#[test]
fn glb_with_bad_header_names_the_byte_offset() {
    fails("bad_header.glb", Place::Byte(8), &["declares 1000 bytes", "has 48"]);
}

#[test]
fn gltf_with_only_line_primitives_is_unsupported() {
    let e =
        fails("lines.gltf", Place::Json("meshes[0].primitives[0]".into()), &["only triangle primitives", "(Lines)"]);
    assert!(matches!(e, IoError::Unsupported { .. }));
}

#[test]
fn gltf_with_nan_position_names_the_accessor() {
    fails("nan.gltf", Place::Json("accessors[0]".into()), &["POSITION 2", "non-finite"]);
}

#[test]
fn missing_file_is_bad_input_and_named() {
    let e = read_mesh(&fixture("no_such_file.stl"), &ImportOptions::default()).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("no_such_file.stl"), "{e}");
}
