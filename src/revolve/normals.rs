//! Analytic vertex normals of a surface of revolution (seed eq. 1.2).
//!
//! At a profile point with unit tangent (dr, dh) and angle θ the outward normal of the
//! counter-clockwise section's revolution is (dh cos θ, −dr, −dh sin θ). Each section edge has a
//! normal *slot* at each end: neighbouring edges share a slot at a smooth point (equal tangents), and
//! get their own at a sharp point or a cap edge, so creases split normals, never vertices.

use glam::{DVec2, DVec3};

use super::Angles;
use crate::profile::{Section, SectionEdge};

/// The outward normal for unit profile tangent `t` at the angle with cosine `c` and sine `s`.
pub fn surface_normal(t: DVec2, c: f64, s: f64) -> DVec3 {
    DVec3::new(t.y * c, -t.x, -t.y * s).normalize_or_zero()
}

/// Where the normals of one edge end are stored.
#[derive(Clone, Copy, Debug)]
pub(super) struct Slot {
    base: u32,
    per_angle: bool,
}

impl Slot {
    /// Index of the normal at ring (or fan) `j`.
    pub fn at(self, j: usize) -> u32 {
        if self.per_angle {
            self.base + j as u32
        } else {
            self.base
        }
    }
}

/// The normal slots at the start and end of every section edge, and the vectors they index.
pub(super) struct SectionNormals {
    /// Slot at the start of edge `k`.
    pub start: Vec<Slot>,
    /// Slot at the end of edge `k`.
    pub end: Vec<Slot>,
    /// All normal vectors.
    pub vectors: Vec<DVec3>,
}

impl SectionNormals {
    pub fn new(section: &Section, angles: &Angles) -> SectionNormals {
        let n = section.len();
        let on_axis = |v: usize| section.points[v % n].x == 0.0;
        let mut vectors = Vec::new();
        let add = |t: DVec2, axis: bool, vectors: &mut Vec<DVec3>| {
            let base = vectors.len() as u32;
            // A tangent across the axis (dh = 0) gives the same normal at every angle.
            if t.y == 0.0 {
                vectors.push(surface_normal(t, 1.0, 0.0));
                return Slot { base, per_angle: false };
            }
            let (cos, sin) = if axis { (&angles.mid_cos, &angles.mid_sin) } else { (&angles.cos, &angles.sin) };
            vectors.extend(cos.iter().zip(sin).map(|(&c, &s)| surface_normal(t, c, s)));
            Slot { base, per_angle: true }
        };
        let is_axis = |k: usize| section.segments[k].origin == SectionEdge::Axis;
        let empty = Slot { base: 0, per_angle: false };
        let start: Vec<Slot> = (0..n)
            .map(|k| if is_axis(k) { empty } else { add(section.segments[k].tangent_start, on_axis(k), &mut vectors) })
            .collect();
        let end = (0..n)
            .map(|k| {
                let next = (k + 1) % n;
                let seg = section.segments[k];
                if is_axis(k) {
                    empty
                } else if !is_axis(next) && !on_axis(next) && section.segments[next].tangent_start == seg.tangent_end {
                    start[next]
                } else {
                    add(seg.tangent_end, on_axis(next), &mut vectors)
                }
            })
            .collect();
        SectionNormals { start, end, vectors }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertical_tangent_points_outward_along_the_radius() {
        let n = surface_normal(DVec2::Y, 1.0, 0.0);
        assert_eq!(n, DVec3::X);
        // θ = 90°: the point (r, h) sits at (0, h, −r); outward is −Z.
        let n = surface_normal(DVec2::Y, 0.0, 1.0);
        assert_eq!(n, -DVec3::Z);
    }

    #[test]
    fn tangent_towards_the_axis_on_top_points_up() {
        assert_eq!(surface_normal(-DVec2::X, 0.3, 0.7), DVec3::Y);
    }
}
