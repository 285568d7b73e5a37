//! Simple closed shapes that need no profile: boxes (clip volumes, exactly coplanar test operands)
//! and UV spheres (renderer benchmarks and image tests).

use glam::DVec3;

use crate::mesh::{Mesh, SourceTag};

/// The closed, outward box `[min, max]`, 12 triangles.
pub fn cuboid(min: DVec3, max: DVec3, tag: SourceTag) -> Mesh {
    let p: Vec<DVec3> = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        })
        .collect();
    // Faces as quads, counter-clockwise seen from outside: -z, +z, -y, +y, -x, +x.
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let t = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    Mesh::from_triangles(p, t, tag)
}

/// A UV sphere of radius `r` at `c` with `segments` around and `rings` bands from pole to pole,
/// closed and outward, one vertex per pole; `None` for fewer than 3 segments or 2 rings.
pub fn uv_sphere(c: DVec3, r: f64, segments: u32, rings: u32, tag: SourceTag) -> Option<Mesh> {
    if segments < 3 || rings < 2 {
        return None;
    }
    let (seg, rings) = (segments, rings);
    let mut p = vec![c + DVec3::Y * r];
    for i in 1..rings {
        let phi = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..seg {
            let th = std::f64::consts::TAU * j as f64 / seg as f64;
            p.push(c + DVec3::new(phi.sin() * th.cos(), phi.cos(), -phi.sin() * th.sin()) * r);
        }
    }
    p.push(c - DVec3::Y * r);
    let ring = |i: u32, j: u32| 1 + (i - 1) * seg + j % seg;
    let south = p.len() as u32 - 1;
    let mut t = Vec::new();
    for j in 0..seg {
        t.push([0, ring(1, j), ring(1, j + 1)]);
        for i in 1..rings - 1 {
            let (a, b, cc, d) = (ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1));
            t.push([a, b, cc]);
            t.push([a, cc, d]);
        }
        t.push([ring(rings - 1, j), south, ring(rings - 1, j + 1)]);
    }
    Some(Mesh::from_triangles(p, t, tag))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_is_a_solid_with_its_volume() {
        let m = cuboid(DVec3::new(-1.0, 0.0, 0.5), DVec3::new(1.0, 0.5, 2.0), SourceTag(0));
        let v = m.validity();
        assert!(v.is_solid(), "{v:?}");
        assert_eq!(v.volume, 1.5);
        assert_eq!(v.area, 2.0 * (1.0 + 3.0 + 0.75));
    }

    #[test]
    fn uv_sphere_is_a_solid() {
        let m = uv_sphere(DVec3::ONE, 2.0, 12, 6, SourceTag(1)).unwrap();
        let v = m.validity();
        assert!(v.is_solid(), "{v:?}");
        assert_eq!((v.triangles, v.genus), (2 * 12 * 5, Some(0)));
        assert!(uv_sphere(DVec3::ZERO, 1.0, 2, 6, SourceTag(0)).is_none());
    }
}
