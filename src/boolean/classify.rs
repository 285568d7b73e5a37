//! Stage 5 — classify each sub-triangle as inside / outside the other solid, or on it (coplanar).
//!
//! Patches are sub-triangles connected across edges that are not cuts (a cut edge lies on the other
//! surface, so the side can change there; elsewhere it cannot). Each patch needs one test:
//! * coplanar patches take the label of their overlay (same or opposite normals, stage 3): an overlay is
//!   bounded by cuts, so one sub-triangle inside an overlay labels its whole patch;
//! * otherwise the test point is an **input vertex** of the patch that is not on the other surface, and
//!   the exact ray-parity test of [`Solid`] decides; only when a patch has no such vertex (all its
//!   vertices are intersection points) are the centroids of its largest sub-triangles used. A centroid
//!   exactly on the other surface means a sliver of overlays that rounding split off (narrower than an
//!   ulp); it takes their relation when all its corners are points of overlays of one relation.

use crate::mesh::disjoint_sets::{disjoint_sets, find, union};
use crate::mesh::vertex_sort::sort_by_first_vertex;
use glam::DVec3;
use rayon::prelude::*;

use super::error::BooleanError;
use super::retriangulate::{Sub, Subdivision};
use super::solid::{Side, Solid};

/// The place of a sub-triangle relative to the other operand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Label {
    /// Inside the other solid.
    Inside,
    /// Outside the other solid.
    Outside,
    /// On the other surface, normals agreeing.
    CoplanarSame,
    /// On the other surface, normals opposite.
    CoplanarOpposite,
}

/// One label per sub-triangle of side `side`, tested against the other operand `other`.
pub(crate) fn label(sub: &Subdivision, side: usize, other: &Solid) -> Result<Vec<Label>, BooleanError> {
    let subs = &sub.subs[side];
    let patch_of = patches(subs);
    // Sub-triangles grouped by patch, patches in order of their first sub-triangle.
    let mut order: Vec<(u32, u32)> = patch_of.iter().enumerate().map(|(i, &p)| (p, i as u32)).collect();
    sort_by_first_vertex(&mut order, |x| x.0);
    let mut groups: Vec<&[(u32, u32)]> = order.chunk_by(|x, y| x.0 == y.0).collect();
    groups.sort_by_key(|g| g[0].1);
    let labels: Vec<Result<Label, BooleanError>> =
        groups.par_iter().map(|g| patch_label(sub, subs, g, other, side)).collect();
    let mut out = vec![Label::Outside; subs.len()];
    for (g, l) in groups.iter().zip(labels) {
        let l = l?;
        for &(_, i) in g.iter() {
            out[i as usize] = l;
        }
    }
    Ok(out)
}

/// Patch id (a representative sub-triangle) for every sub-triangle.
fn patches(subs: &[Sub]) -> Vec<u32> {
    let mut half: Vec<(u32, u32, bool, u32)> = Vec::with_capacity(subs.len() * 3);
    for (i, s) in subs.iter().enumerate() {
        for k in 0..3 {
            let (u, w) = (s.v[k], s.v[(k + 1) % 3]);
            half.push((u.min(w), u.max(w), s.cut & (1 << k) != 0, i as u32));
        }
    }
    sort_by_first_vertex(&mut half, |h| h.0);
    let mut parent = disjoint_sets(subs.len() as u32);
    for g in half.chunk_by(|x, y| x.0 == y.0 && x.1 == y.1) {
        if g.len() == 2 && !g[0].2 && !g[1].2 {
            union(&mut parent, g[0].3, g[1].3);
        }
    }
    (0..subs.len() as u32).map(|i| find(&mut parent, i)).collect()
}

fn area2(p: &[DVec3], s: &Sub) -> f64 {
    let [a, b, c] = s.v.map(|i| p[i as usize]);
    (b - a).cross(c - a).length()
}

/// The label of one patch (`group` lists its sub-triangles).
fn patch_label(
    sub: &Subdivision,
    subs: &[Sub],
    group: &[(u32, u32)],
    other: &Solid,
    side: usize,
) -> Result<Label, BooleanError> {
    let p = &sub.positions;
    // Largest area first, lower index on ties. Areas (costly on the huge untouched patches) are computed
    // for coplanar sub-triangles only, and for all only once the exact tests have failed.
    let order = |x: &(f64, u32), y: &(f64, u32)| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1));
    // A coplanar overlay is bounded by cuts, so a patch is on the other surface as a whole or not at
    // all: one sub-triangle known to lie in an overlay decides it (the largest such one, should
    // rounding have merged patches).
    let coplanar = |c: u8| match c {
        1 => Some(Label::CoplanarSame),
        2 => Some(Label::CoplanarOpposite),
        _ => None,
    };
    let in_overlay = group
        .iter()
        .filter_map(|&(_, i)| coplanar(subs[i as usize].coplanar).map(|l| ((area2(p, &subs[i as usize]), i), l)))
        .min_by(|x, y| order(&x.0, &y.0));
    if let Some((_, l)) = in_overlay {
        return Ok(l);
    }
    // Every sub-triangle also one of the other side's (same corners, see `retriangulate::mark_twins`):
    // the patch is on both surfaces, a sliver rounding closed between surfaces an ulp apart.
    let twin = subs[group[0].1 as usize].twin;
    if twin != 0 && group.iter().all(|&(_, i)| subs[i as usize].twin == twin) {
        return Ok(coplanar(twin).unwrap_or(Label::Outside));
    }
    let exact = group.iter().flat_map(|&(_, i)| subs[i as usize].v).find(|&v| !sub.on_both[v as usize]);
    if let Some(v) = exact {
        match other.side_of(p[v as usize]) {
            Some(Side::Inside) => return Ok(Label::Inside),
            Some(Side::Outside) => return Ok(Label::Outside),
            _ => {}
        }
    }
    // Largest sub-triangles first: their centroids are the farthest from the patch's rounded edges.
    let mut by_area: Vec<(f64, u32)> = group.iter().map(|&(_, i)| (area2(p, &subs[i as usize]), i)).collect();
    by_area.sort_by(order);
    for &(_, i) in by_area.iter().take(16) {
        let s = &subs[i as usize];
        let [a, b, c] = s.v.map(|v| p[v as usize]);
        match other.side_of((a + b + c) / 3.0) {
            Some(Side::Inside) => return Ok(Label::Inside),
            Some(Side::Outside) => return Ok(Label::Outside),
            // Exactly on the other surface, and every corner a point of overlays of one relation: a
            // sliver of overlays that rounding split off (narrower than one ulp).
            Some(Side::OnSurface) => {
                if let Some(l) = coplanar(s.near_coplanar) {
                    return Ok(l);
                }
            }
            None => {}
        }
    }
    let op = if side == 0 { "A" } else { "B" };
    let src = by_area.first().map(|&(_, i)| subs[i as usize].src);
    Err(BooleanError::Internal(format!(
        "could not tell whether a patch of operand {op} (input triangle {src:?}) is inside the other operand"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sub(v: [u32; 3], cut: u8) -> Sub {
        Sub { v, src: 0, cut, coplanar: 0, near_coplanar: 0, twin: 0, fresh: true }
    }

    #[test]
    fn patches_stop_at_cut_edges_only() {
        // A strip of four triangles 0-1-2-3 along edges (1,2), (2,3), (3,4); the middle edge is cut.
        let subs = [sub([0, 1, 2], 0), sub([2, 1, 3], 0b100), sub([2, 3, 4], 0b001), sub([4, 3, 5], 0)];
        let p = patches(&subs);
        assert_eq!(p[0], p[1]);
        assert_eq!(p[2], p[3]);
        assert_ne!(p[1], p[2]);
    }
}
