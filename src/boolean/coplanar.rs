//! Stage 3 — coplanar pairs: overlay two triangles that lie in one plane.
//!
//! Both triangles are projected on the axis plane where A's projection is not degenerate (dropping a
//! coordinate is exact, so `orient2d` there decides exactly); each triangle's own projected orientation is
//! folded into its tests. The overlay's points are the corners of each triangle inside or on the other and
//! the proper crossings of their edges; its segments are each triangle's edges clipped to the other, which
//! bound the shared region. Whether the normals agree is the sign of the two projected orientations.

use glam::{DVec2, DVec3};

use super::intersect::{cmp_along, Hit, Loc, Name, Operands, PairResult};
use crate::geom::orient2d;

/// Projection of a point on the axis plane that drops coordinate `axis`.
pub(crate) fn project(p: DVec3, axis: usize) -> DVec2 {
    match axis {
        0 => DVec2::new(p.y, p.z),
        1 => DVec2::new(p.z, p.x),
        _ => DVec2::new(p.x, p.y),
    }
}

/// An axis to drop for triangle `p` whose projection is not degenerate, largest normal component first,
/// with the projected orientation (+1 or −1); `None` only for an exactly degenerate triangle.
pub(crate) fn projection_of(p: &[DVec3; 3]) -> Option<(usize, i32)> {
    let n = (p[1] - p[0]).cross(p[2] - p[0]).abs();
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|&i, &j| n[j].total_cmp(&n[i]));
    axes.into_iter().find_map(|axis| {
        let q = p.map(|x| project(x, axis));
        let o = orient2d(q[0], q[1], q[2]).as_i32();
        (o != 0).then_some((axis, o))
    })
}

/// Location of `x` in the closed projected triangle `t` of orientation `o`, `None` outside.
fn locate(t: &[DVec2; 3], o: i32, x: DVec2) -> Option<Loc> {
    let s: [i32; 3] = std::array::from_fn(|k| orient2d(t[k], t[(k + 1) % 3], x).as_i32() * o);
    if s.iter().any(|&v| v < 0) {
        return None;
    }
    match s.iter().filter(|&&v| v == 0).count() {
        0 => Some(Loc::Interior),
        1 => s.iter().position(|&v| v == 0).map(|k| Loc::Edge(k as u8)),
        _ => (0..3).find(|&k| s[k] != 0).map(|k| Loc::Corner(((k + 2) % 3) as u8)),
    }
}

fn sorted(a: u32, b: u32) -> [u32; 2] {
    [a.min(b), a.max(b)]
}

/// True when `loc` is on closed edge `k` of its triangle.
fn on_edge(loc: Loc, k: usize) -> bool {
    match loc {
        Loc::Edge(j) => j as usize == k,
        Loc::Corner(j) => j as usize == k || j as usize == (k + 1) % 3,
        Loc::Interior => false,
    }
}

/// The overlay of coplanar triangles `ta` of A and `tb` of B; `None` when they only share nothing.
pub(crate) fn overlay(ops: &Operands, ta: u32, tb: u32) -> Option<PairResult> {
    let (ia, ib) = (ops.tri(0, ta), ops.tri(1, tb));
    let (pa, pb) = (ops.corners(0, ta), ops.corners(1, tb));
    let (axis, oa) = projection_of(&pa)?;
    let qa = pa.map(|x| project(x, axis));
    let qb = pb.map(|x| project(x, axis));
    let ob = orient2d(qb[0], qb[1], qb[2]).as_i32();
    if ob == 0 {
        return None;
    }
    let mut hits: Vec<Hit> = Vec::new();
    for i in 0..3 {
        if let Some(l) = locate(&qb, ob, qa[i]) {
            hits.push(Hit { name: Name::Vertex { side: 0, v: ia[i] }, loc: [Loc::Corner(i as u8), l] });
        }
    }
    for j in 0..3 {
        match locate(&qa, oa, qb[j]) {
            Some(Loc::Corner(_)) | None => {}
            Some(l) => hits.push(Hit { name: Name::Vertex { side: 1, v: ib[j] }, loc: [l, Loc::Corner(j as u8)] }),
        }
    }
    for i in 0..3 {
        let (a0, a1) = (qa[i], qa[(i + 1) % 3]);
        for j in 0..3 {
            let (b0, b1) = (qb[j], qb[(j + 1) % 3]);
            let d1 = orient2d(a0, a1, b0).as_i32();
            let d2 = orient2d(a0, a1, b1).as_i32();
            let d3 = orient2d(b0, b1, a0).as_i32();
            let d4 = orient2d(b0, b1, a1).as_i32();
            if d1 * d2 < 0 && d3 * d4 < 0 {
                let name = Name::EdgeEdge { ea: sorted(ia[i], ia[(i + 1) % 3]), eb: sorted(ib[j], ib[(j + 1) % 3]) };
                hits.push(Hit { name, loc: [Loc::Edge(i as u8), Loc::Edge(j as u8)] });
            }
        }
    }
    if hits.is_empty() {
        return None;
    }
    // Each triangle's edges clipped to the other: the points on that closed edge, in order along it.
    let mut segments: Vec<[u8; 2]> = Vec::new();
    for side in 0..2 {
        let p = if side == 0 { &pa } else { &pb };
        for k in 0..3 {
            let (e0, e1) = (p[k], p[(k + 1) % 3]);
            let mut on: Vec<(DVec3, u8)> = hits
                .iter()
                .enumerate()
                .filter(|(_, h)| on_edge(h.loc[side], k))
                .map(|(i, h)| (h.name.position(ops), i as u8))
                .collect();
            if on.len() < 2 {
                continue;
            }
            on.sort_by(|x, y| cmp_along(e0, e1, x.0, y.0).then(x.1.cmp(&y.1)));
            for w in on.windows(2) {
                segments.push([w[0].1, w[1].1]);
            }
        }
    }
    Some(PairResult { tri: [ta, tb], hits: hits.into(), segments: segments.into(), coplanar: Some(oa == ob) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Mesh, SourceTag};

    fn tri_mesh(p: [DVec3; 3]) -> Mesh {
        Mesh::from_triangles(p.to_vec(), vec![[0, 1, 2]], SourceTag(0))
    }

    #[test]
    fn identical_triangles_overlay_to_their_corners_and_edges() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let (a, b) = (tri_mesh(p), tri_mesh(p));
        let r = overlay(&Operands { mesh: [&a, &b] }, 0, 0).expect("overlap");
        assert_eq!(r.coplanar, Some(true));
        assert_eq!(r.hits.len(), 3);
        assert_eq!(r.segments.len(), 6);
    }

    #[test]
    fn star_of_david_has_six_crossings_and_opposite_normals() {
        let a = tri_mesh([DVec3::new(0.0, 0.0, 0.0), DVec3::new(4.0, 0.0, 0.0), DVec3::new(2.0, 3.0, 0.0)]);
        let b = tri_mesh([DVec3::new(0.0, 2.0, 0.0), DVec3::new(4.0, 2.0, 0.0), DVec3::new(2.0, -1.0, 0.0)]);
        let r = overlay(&Operands { mesh: [&a, &b] }, 0, 0).expect("overlap");
        assert_eq!(r.coplanar, Some(false));
        let crossings = r.hits.iter().filter(|h| matches!(h.name, Name::EdgeEdge { .. })).count();
        assert_eq!(crossings, 6);
        assert_eq!(r.hits.len(), 6);
        assert_eq!(r.segments.len(), 6);
    }

    #[test]
    fn locate_reports_corners_and_edges() {
        let t = [DVec2::ZERO, DVec2::X, DVec2::Y];
        assert_eq!(locate(&t, 1, DVec2::ZERO), Some(Loc::Corner(0)));
        assert_eq!(locate(&t, 1, DVec2::X), Some(Loc::Corner(1)));
        assert_eq!(locate(&t, 1, DVec2::new(0.5, 0.0)), Some(Loc::Edge(0)));
        assert_eq!(locate(&t, 1, DVec2::new(0.5, 0.5)), Some(Loc::Edge(1)));
        assert_eq!(locate(&t, 1, DVec2::new(0.2, 0.2)), Some(Loc::Interior));
        assert_eq!(locate(&t, 1, DVec2::new(1.0, 1.0)), None);
    }
}
