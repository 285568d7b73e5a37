//! Planar caps of a partial sweep: the section polygon triangulated with spade's constrained Delaunay
//! triangulation (exact predicates), keeping the faces inside the polygon.

use spade::{ConstrainedDelaunayTriangulation, HasPosition, Point2, Triangulation};

use crate::profile::{ProfileError, Section};

/// A section vertex in the triangulation, remembering its index.
struct CapVertex {
    position: Point2<f64>,
    index: u32,
}

impl HasPosition for CapVertex {
    type Scalar = f64;

    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// Triangles of the section region as counter-clockwise triples of section vertex indices. No
/// triangle has zero area (spade decides with exact predicates and adds no vertices).
pub(super) fn triangulate(section: &Section, point_of: impl Fn(usize) -> usize) -> Result<Vec<[u32; 3]>, ProfileError> {
    let n = section.len();
    let mut cdt = ConstrainedDelaunayTriangulation::<CapVertex>::new();
    let mut handles = Vec::with_capacity(n);
    for (k, p) in section.points.iter().enumerate() {
        let v = CapVertex { position: Point2::new(p.x, p.y), index: k as u32 };
        let h =
            cdt.insert(v).map_err(|e| ProfileError::Triangulation { point: point_of(k), reason: format!("{e:?}") })?;
        handles.push(h);
    }
    if cdt.num_vertices() != n {
        return Err(ProfileError::Triangulation { point: point_of(0), reason: "two section points coincide".into() });
    }
    for k in 0..n {
        let (a, b) = (handles[k], handles[(k + 1) % n]);
        // The section is simple (checked exactly), so this holds; checking keeps spade from panicking.
        if !cdt.can_add_constraint(a, b) {
            return Err(ProfileError::Triangulation {
                point: point_of(k),
                reason: "a section edge crosses another".into(),
            });
        }
        cdt.add_constraint(a, b);
    }
    // Flood the inside from the left side of every (counter-clockwise) polygon edge, never crossing
    // a constraint.
    let mut inside = vec![false; cdt.num_all_faces()];
    let mut stack = Vec::new();
    for k in 0..n {
        if let Some(e) = cdt.get_edge_from_neighbors(handles[k], handles[(k + 1) % n]) {
            if let Some(f) = e.face().as_inner() {
                stack.push(f.fix());
            }
        }
    }
    let mut triangles = Vec::new();
    while let Some(f) = stack.pop() {
        if std::mem::replace(&mut inside[f.index()], true) {
            continue;
        }
        let face = cdt.face(f);
        triangles.push(face.vertices().map(|v| v.data().index));
        for e in face.adjacent_edges() {
            if e.is_constraint_edge() {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner() {
                if !inside[g.fix().index()] {
                    stack.push(g.fix());
                }
            }
        }
    }
    if triangles.len() + 2 != n {
        return Err(ProfileError::Triangulation {
            point: point_of(0),
            reason: format!("{} triangles for a {n}-gon", triangles.len()),
        });
    }
    triangles.sort_unstable();
    Ok(triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{Profile, ProfilePoint};

    #[test]
    fn concave_section_gives_n_minus_two_inside_triangles() {
        // An L-shaped section: the CDT hull has a face outside the polygon that must be dropped.
        let p = Profile::open(vec![
            ProfilePoint::sharp(0.0, 0.0),
            ProfilePoint::sharp(2.0, 0.0),
            ProfilePoint::sharp(2.0, 1.0),
            ProfilePoint::sharp(1.0, 1.0),
            ProfilePoint::sharp(1.0, 2.0),
            ProfilePoint::sharp(0.0, 2.0),
        ]);
        let s = p.section(1e-3);
        let Ok(s) = s else { panic!("{s:?}") };
        let t = triangulate(&s, |k| k);
        let Ok(t) = t else { panic!("{t:?}") };
        assert_eq!(t.len(), 4);
        let area: f64 = t
            .iter()
            .map(|tri| {
                let [a, b, c] = tri.map(|i| s.points[i as usize]);
                0.5 * (b - a).perp_dot(c - a)
            })
            .sum();
        assert_eq!(area, 3.0);
    }
}
