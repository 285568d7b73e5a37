//! Axis-aligned boxes: operands that need no revolve, with exactly coplanar faces on all three axes.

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
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let t = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh::from_triangles(p, t, tag)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_is_a_solid_with_its_volume() {
        let m = cuboid(
            DVec3::new(-1.0, 0.0, 0.5),
            DVec3::new(1.0, 0.5, 2.0),
            SourceTag(0),
        );
        let v = m.validity();
        assert!(v.is_solid(), "{v:?}");
        assert_eq!(v.volume, 1.5);
        assert_eq!(v.area, 2.0 * (1.0 + 3.0 + 0.75));
    }
}
