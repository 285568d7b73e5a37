//! Atomic export: a failed write leaves every existing file as it was, and leaves no temp files.

mod io_support;

use std::fs;
use std::path::Path;

use glam::DVec3;
use io_support::*;
use lathe::io::{write_mesh, ExportOptions, IoError};
use lathe::SourceTag;

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn failed_gltf_write_keeps_the_old_bin_untouched() {
    // The .bin stages fine, then the .gltf cannot be written (its name is taken by a directory):
    // nothing may be renamed, so the old .bin keeps its content.
    let dir = scratch("atomic-gltf");
    fs::write(dir.join("m.bin"), b"old buffer").unwrap();
    fs::create_dir(dir.join("m.gltf")).unwrap();
    let m = cylinder(1.0, 1.0, 12, DVec3::ZERO, false, SourceTag(0));
    let e = write_mesh(&dir.join("m.gltf"), &m, &ExportOptions::default()).unwrap_err();
    assert!(matches!(e, IoError::Write { .. }) && !e.is_bad_input(), "{e:?}");
    assert_eq!(fs::read(dir.join("m.bin")).unwrap(), b"old buffer");
    assert_eq!(names(&dir), vec!["m.bin".to_string(), "m.gltf".to_string()]);
}

#[test]
fn failing_os_write_keeps_the_old_file() {
    // A target name so long that the temp file's name exceeds the file-system limit: the OS
    // refuses the write (even for root), and the existing file must survive intact.
    let dir = scratch("atomic-long");
    let target = dir.join(format!("{}.stl", "x".repeat(247)));
    fs::write(&target, b"old stl").unwrap();
    let m = cylinder(1.0, 1.0, 12, DVec3::ZERO, false, SourceTag(0));
    let e = write_mesh(&target, &m, &ExportOptions::default()).unwrap_err();
    assert!(matches!(e, IoError::Write { .. }), "{e:?}");
    assert!(e.to_string().contains("left unchanged"), "{e}");
    assert_eq!(fs::read(&target).unwrap(), b"old stl");
    assert_eq!(names(&dir).len(), 1);
}

#[test]
fn successful_write_replaces_files_and_leaves_no_temp_files() {
    let dir = scratch("atomic-ok");
    fs::write(dir.join("m.obj"), b"old obj").unwrap();
    fs::write(dir.join("m.mtl"), b"old mtl").unwrap();
    let m = two_bodies(false);
    let written = write_mesh(&dir.join("m.obj"), &m, &ExportOptions::default()).unwrap();
    assert_eq!(written, vec![dir.join("m.mtl"), dir.join("m.obj")]);
    assert!(fs::read_to_string(dir.join("m.mtl")).unwrap().contains("newmtl red"));
    assert!(fs::read_to_string(dir.join("m.obj")).unwrap().contains("usemtl blue_glass"));
    assert_eq!(names(&dir), vec!["m.mtl".to_string(), "m.obj".to_string()]);
}

#[test]
fn writing_into_a_missing_directory_is_an_os_error() {
    let dir = scratch("atomic-missing");
    let m = cylinder(1.0, 1.0, 12, DVec3::ZERO, false, SourceTag(0));
    let e = write_mesh(&dir.join("nope/m.glb"), &m, &ExportOptions::default()).unwrap_err();
    assert!(matches!(e, IoError::Write { .. }) && e.to_string().contains("nope/m.glb"), "{e}");
}
