//! Test shapes shared by the `render_*` integration tests.
#![allow(dead_code)]

use std::collections::BTreeMap;

use glam::DVec3;
use lathe::{Material, Mesh, SourceTag};

/// A UV sphere of radius `r` at `c`: `seg` segments around +Y, `rings` bands pole to pole.
pub fn sphere(c: DVec3, r: f64, seg: u32, rings: u32) -> Mesh {
    lathe::mesh::uv_sphere(c, r, seg, rings, SourceTag(0)).unwrap()
}

/// An axis-aligned box from `lo` to `hi`, outward.
pub fn cuboid(lo: DVec3, hi: DVec3) -> Mesh {
    lathe::mesh::cuboid(lo, hi, SourceTag(0))
}

/// `m` with every triangle tagged `tag` and one material of colour `rgb` for it.
pub fn colored(mut m: Mesh, tag: u32, rgb: [f32; 3]) -> Mesh {
    m.tags.iter_mut().for_each(|t| *t = SourceTag(tag));
    let material = Material { name: format!("m{tag}"), color: [rgb[0], rgb[1], rgb[2], 1.0] };
    m.materials = BTreeMap::from([(SourceTag(tag), material)]);
    m
}
