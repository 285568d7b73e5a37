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
    // Sub-triangles grouped by patch by counting (a patch's id is its smallest sub-triangle, so groups
    // come in order of their first sub-triangle, each listing its sub-triangles in order).
    let mut start = vec![0u32; subs.len() + 1];
    for &p in &patch_of {
        start[p as usize + 1] += 1;
    }
    for i in 0..subs.len() {
        start[i + 1] += start[i];
    }
    let mut next = start.clone();
    let mut order: Vec<(u32, u32)> = vec![(0, 0); subs.len()];
    for (i, &p) in patch_of.iter().enumerate() {
        order[next[p as usize] as usize] = (p, i as u32);
        next[p as usize] += 1;
    }
    drop((patch_of, next));
    let groups: Vec<&[(u32, u32)]> =
        start.windows(2).filter(|w| w[1] > w[0]).map(|w| &order[w[0] as usize..w[1] as usize]).collect();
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

/// Patch id (its smallest sub-triangle) for every sub-triangle. Half-edges are bucketed by their lower
/// vertex (a counting pass: buckets hold a vertex's few edges), and an edge joins its two sub-triangles
/// when it has exactly two half-edges, neither a cut.
fn patches(subs: &[Sub]) -> Vec<u32> {
    let nv = subs.iter().flat_map(|s| s.v).max().map_or(0, |m| m as usize + 1);
    let edge = |s: &Sub, k: usize| (s.v[k].min(s.v[(k + 1) % 3]), s.v[k].max(s.v[(k + 1) % 3]));
    let mut start = vec![0u32; nv + 1];
    for s in subs {
        for k in 0..3 {
            start[edge(s, k).0 as usize + 1] += 1;
        }
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    // (higher vertex, sub-triangle · 2 + cut bit), by lower vertex.
    let mut half: Vec<(u32, u32)> = vec![(0, 0); 3 * subs.len()];
    let mut next = start.clone();
    for (i, s) in subs.iter().enumerate() {
        for k in 0..3 {
            let (lo, hi) = edge(s, k);
            half[next[lo as usize] as usize] = (hi, (i as u32) << 1 | u32::from(s.cut & (1 << k) != 0));
            next[lo as usize] += 1;
        }
    }
    drop(next);
    let mut parent = disjoint_sets(subs.len() as u32);
    let mut join = |x: u32, y: u32| {
        if (x | y) & 1 == 0 {
            union(&mut parent, x >> 1, y >> 1);
        }
    };
    let mut sorted: Vec<(u32, u32)> = Vec::new();
    for w in start.windows(2) {
        let bucket = &half[w[0] as usize..w[1] as usize];
        // A few edges: matched by scanning. Many (the centre of a cap fan): sorted by edge first.
        if bucket.len() > 16 {
            sorted.clear();
            sorted.extend_from_slice(bucket);
            sorted.sort_unstable();
            for g in sorted.chunk_by(|a, b| a.0 == b.0) {
                if let [(_, x), (_, y)] = *g {
                    join(x, y);
                }
            }
            continue;
        }
        for (j, &(hi, x)) in bucket.iter().enumerate() {
            // The edge's first half-edge in the bucket speaks for it.
            if bucket[..j].iter().any(|h| h.0 == hi) {
                continue;
            }
            let mut rest = bucket[j + 1..].iter().filter(|h| h.0 == hi);
            if let (Some(&(_, y)), None) = (rest.next(), rest.next()) {
                join(x, y);
            }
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
