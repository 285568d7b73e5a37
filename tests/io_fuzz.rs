//! Mutation fuzzing of every reader: corrupted files must give an error or a mesh, never a panic.

mod io_support;

use std::path::Path;

use glam::DVec3;
use io_support::*;
use lathe::io::{read_mesh_bytes, write_mesh_bytes, ExportOptions, Format, ImportOptions};
use lathe::SourceTag;

/// xorshift64*: deterministic, so a failure reproduces.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// A few random edits: overwrite, insert or delete bytes, or cut the file short. Text formats
/// also get edits drawn from their own vocabulary, which reach deeper than random bytes.
fn mutate(rng: &mut Rng, bytes: &[u8], words: &[&[u8]]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(b.len());
        match rng.below(6) {
            0 => {
                if let Some(x) = b.get_mut(at) {
                    *x = rng.next() as u8;
                }
            }
            1 => b.insert(at.min(b.len()), rng.next() as u8),
            2 if !b.is_empty() => {
                b.remove(at);
            }
            3 => b.truncate(at),
            _ if !words.is_empty() => {
                let w = words[rng.below(words.len())];
                let end = (at + rng.below(8)).min(b.len());
                b.splice(at.min(b.len())..end, w.iter().copied());
            }
            _ => {}
        }
    }
    b
}

fn fuzz(format: Format, name: &str, ascii: bool, words: &[&[u8]], rounds: usize, seed: u64) {
    let mesh = ball(1.0, 3, 6, DVec3::ZERO, true, SourceTag(2));
    let path = Path::new("/nonexistent-dir").join(name);
    let files = write_mesh_bytes(&path, &mesh, &ExportOptions { stl_ascii: ascii }).unwrap();
    let (_, bytes) = files.last().unwrap();
    // The unmutated file reads (the .bin is missing for .gltf, so use the GLB form there).
    if format != Format::Gltf {
        read_mesh_bytes(format, bytes, &path, &ImportOptions::default()).unwrap();
    }
    let mut rng = Rng(seed);
    let (mut ok, mut err) = (0, 0);
    for _ in 0..rounds {
        let b = mutate(&mut rng, bytes, words);
        let weld = if rng.below(4) == 0 { Some(1e-3) } else { None };
        match read_mesh_bytes(format, &b, &path, &ImportOptions { weld }) {
            Ok(_) => ok += 1,
            Err(e) => {
                assert!(e.is_bad_input(), "{name}: {e}");
                err += 1;
            }
        }
    }
    println!("{name} (ascii {ascii}): {ok} read, {err} refused");
    // Both outcomes must occur, or the mutations are not exercising the reader.
    assert!(ok > 0 && err > 0, "{name}: {ok} read, {err} refused");
}

#[test]
fn corrupted_binary_stl_never_panics() {
    fuzz(Format::Stl, "f.stl", false, &[], 3000, 1);
}

#[test]
fn corrupted_ascii_stl_never_panics() {
    let words: &[&[u8]] = &[b"facet", b"endloop", b"vertex", b"nan", b"1e999", b"-", b"\n", b"endsolid", b"solid x\n"];
    fuzz(Format::Stl, "f.stl", true, words, 3000, 2);
}

#[test]
fn corrupted_obj_never_panics() {
    let words: &[&[u8]] =
        &[b"f ", b"-1", b"0", b"//", b"/", b"v ", b"vn ", b"usemtl ", b"\n", b"99999999999", b"#", b"1 2 3 4 5"];
    fuzz(Format::Obj, "f.obj", false, words, 3000, 3);
}

#[test]
fn corrupted_glb_never_panics() {
    let words: &[&[u8]] = &[b"\xff\xff\xff\xff", b"\0\0\0\0", b"5", b"-1", b"\"", b"null", b"4294967295", b"9"];
    fuzz(Format::Glb, "f.glb", false, words, 3000, 4);
}

#[test]
fn corrupted_gltf_json_never_panics() {
    // A .gltf whose buffer is inline, so mutations of the JSON reach the accessor code.
    let mesh = ball(1.0, 3, 6, DVec3::ZERO, true, SourceTag(0));
    let files = write_mesh_bytes(Path::new("x.gltf"), &mesh, &ExportOptions::default()).unwrap();
    let bin = &files[0].1;
    let json = String::from_utf8(files[1].1.clone()).unwrap();
    let alphabet = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut enc = String::new();
    for c in bin.chunks(3) {
        let v = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            enc.push(if k <= c.len() { alphabet[(v >> (18 - 6 * k) & 63) as usize] as char } else { '=' });
        }
    }
    let inline = json.replace("\"x.bin\"", &format!("\"data:application/octet-stream;base64,{enc}\""));
    let path = Path::new("/nonexistent-dir/f.gltf");
    read_mesh_bytes(Format::Gltf, inline.as_bytes(), path, &ImportOptions::default()).unwrap();
    let start = inline.find("base64,").unwrap() + 7;
    let payload = start..start + enc.len();
    let words: &[&[u8]] =
        &[b"0", b"1", b"2", b"5", b"4294967295", b"-1", b"12", b"5123", b"5121", b"\"VEC2\"", b"null", b"9e99"];
    let mut rng = Rng(5);
    let (mut ok, mut err) = (0, 0);
    for _ in 0..3000 {
        // Edit only the JSON part (not the base64 payload) by picking a digit and replacing it.
        let mut b = inline.as_bytes().to_vec();
        let digits: Vec<usize> = (0..b.len()).filter(|&i| b[i].is_ascii_digit() && !payload.contains(&i)).collect();
        for _ in 0..1 + rng.below(3) {
            let at = digits[rng.below(digits.len())];
            let w = words[rng.below(words.len())];
            b.splice(at..at + 1, w.iter().copied());
        }
        match read_mesh_bytes(Format::Gltf, &b, path, &ImportOptions::default()) {
            Ok(_) => ok += 1,
            Err(e) => {
                assert!(e.is_bad_input(), "{e}");
                err += 1;
            }
        }
    }
    println!("glTF JSON: {ok} read, {err} refused");
    assert!(ok > 0 && err > 0, "{ok} read, {err} refused");
}
