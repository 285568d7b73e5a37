//! Homogeneous clipping of triangles, before the perspective divide.
//!
//! Clipping at the near plane is what makes triangles that pass behind the eye safe: their
//! vertices with `w ≤ 0` would project to nonsense. The far plane and a guard band around the
//! viewport (|x|, |y| ≤ `GUARD`·w) are clipped as well, which bounds screen coordinates so the
//! fixed-point rasterizer cannot overflow. Only triangles that cross a plane pay for this.

use glam::{Vec3, Vec4};

/// The guard band in normalized device units: geometry is kept up to this many half-viewports
/// from the centre, so most triangles that leave the screen are not clipped at all.
pub const GUARD: f32 = 4.0;

/// Inside ⇔ `plane · clip ≥ 0`: near (z ≥ 0), far (z ≤ w), then the four guard-band sides.
const PLANES: [Vec4; 6] = [
    Vec4::new(0.0, 0.0, 1.0, 0.0),
    Vec4::new(0.0, 0.0, -1.0, 1.0),
    Vec4::new(1.0, 0.0, 0.0, GUARD),
    Vec4::new(-1.0, 0.0, 0.0, GUARD),
    Vec4::new(0.0, 1.0, 0.0, GUARD),
    Vec4::new(0.0, -1.0, 0.0, GUARD),
];

/// A vertex of a clipped polygon: its clip position and its barycentric weights with respect to
/// the original triangle (so any vertex attribute can be interpolated afterwards).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipVertex {
    /// Clip-space position.
    pub clip: Vec4,
    /// Weights of the original triangle's three vertices.
    pub weights: Vec3,
    /// Whether the polygon edge from this vertex to the next lies on an original triangle edge
    /// (and not on a clip plane): used to draw wireframes without the clipping seams.
    pub edge_original: bool,
}

/// Bit `i` set when `clip` is outside plane `i` (the same tests as `PLANES`, spelled out because
/// this runs for every vertex of every triangle).
#[inline]
pub fn outcode(c: Vec4) -> u8 {
    let g = GUARD * c.w;
    u8::from(c.z < 0.0)
        | u8::from(c.z > c.w) << 1
        | u8::from(c.x < -g) << 2
        | u8::from(c.x > g) << 3
        | u8::from(c.y < -g) << 4
        | u8::from(c.y > g) << 5
}

/// The part of the triangle inside all planes as a convex polygon (empty if nothing is left).
pub fn clip_triangle(v: [Vec4; 3]) -> Vec<ClipVertex> {
    let mut poly: Vec<ClipVertex> =
        (0..3).map(|i| ClipVertex { clip: v[i], weights: Vec3::AXES[i], edge_original: true }).collect();
    let mut next = Vec::with_capacity(9);
    for plane in PLANES {
        if poly.is_empty() {
            break;
        }
        next.clear();
        for (i, a) in poly.iter().enumerate() {
            let b = &poly[(i + 1) % poly.len()];
            let (da, db) = (plane.dot(a.clip), plane.dot(b.clip));
            if da >= 0.0 {
                next.push(*a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                let t = da / (da - db);
                next.push(ClipVertex {
                    clip: a.clip.lerp(b.clip, t),
                    weights: a.weights.lerp(b.weights, t),
                    // Entering: the rest of edge a→b follows; leaving: the clip plane follows.
                    edge_original: if da >= 0.0 { false } else { a.edge_original },
                });
            }
        }
        std::mem::swap(&mut poly, &mut next);
    }
    if poly.len() < 3 {
        poly.clear();
    }
    poly
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_keeps_inside_triangle_unchanged() {
        let v = [Vec4::new(0.0, 0.0, 0.5, 1.0), Vec4::new(0.5, 0.0, 0.5, 1.0), Vec4::new(0.0, 0.5, 0.5, 1.0)];
        assert_eq!(v.map(outcode), [0, 0, 0]);
        let p = clip_triangle(v);
        assert_eq!(p.len(), 3);
        assert!(p.iter().all(|c| c.edge_original));
    }

    #[test]
    fn clip_cuts_triangle_crossing_near_plane_into_quad() {
        // One vertex behind the eye (z < 0): the near plane cuts two edges.
        let v = [Vec4::new(0.0, 0.0, -1.0, 0.5), Vec4::new(0.5, 0.0, 1.0, 2.0), Vec4::new(0.0, 0.5, 1.0, 2.0)];
        let p = clip_triangle(v);
        assert_eq!(p.len(), 4);
        for c in &p {
            assert!(c.clip.z >= -1e-6, "{c:?}");
            let w = c.weights;
            assert!((w.x + w.y + w.z - 1.0).abs() < 1e-6);
            let rebuilt = v[0] * w.x + v[1] * w.y + v[2] * w.z;
            assert!((rebuilt - c.clip).length() < 1e-5);
        }
        assert_eq!(p.iter().filter(|c| !c.edge_original).count(), 1);
    }

    #[test]
    fn outcode_agrees_with_planes() {
        let pts = [Vec4::new(5.0, -5.0, -1.0, 1.0), Vec4::new(0.0, 0.0, 2.0, 1.0), Vec4::new(-0.5, 9.0, 0.5, 2.0)];
        for c in pts {
            let slow = PLANES.iter().enumerate().fold(0u8, |m, (i, p)| m | (u8::from(p.dot(c) < 0.0) << i));
            assert_eq!(outcode(c), slow, "{c}");
        }
    }

    #[test]
    fn clip_drops_triangle_behind_eye() {
        let v = [Vec4::new(0.0, 0.0, -1.0, 1.0), Vec4::new(1.0, 0.0, -2.0, 1.0), Vec4::new(0.0, 1.0, -1.0, 1.0)];
        assert!(clip_triangle(v).is_empty());
    }
}
