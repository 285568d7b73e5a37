//! Vertex merging on import: bitwise-equal positions always, within a user tolerance on request.
//!
//! STL has no indices and glTF splits vertices wherever a normal changes, so an imported mesh is
//! a soup until equal positions are merged. The default merges only positions whose three f64
//! coordinates are bitwise equal (so `0.0` and `-0.0` stay apart): no tolerance is invented.
//!
//! With a tolerance `eps`, points are hashed into a grid of cells of edge `eps`; each point is
//! compared with the points of its own and the 26 neighbouring cells, and every pair at distance
//! `≤ eps` is joined in a union-find. Merging therefore **chains**: `a~b` and `b~c` merge `a`, `b`
//! and `c` even when `|a − c| > eps`. Each class takes the position of its first point (lowest
//! index), so welded coordinates are input coordinates, never averages.

use crate::mesh::disjoint_sets::{disjoint_sets, find, union};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use glam::DVec3;

/// A fast non-cryptographic hasher (the multiply-rotate of rustc's FxHash) for the vertex maps of
/// import and export, which hash millions of small keys from one file; std's SipHash, built to
/// resist flooding attacks, is several times slower here. Output never depends on map order.
#[derive(Clone, Copy, Default)]
pub(crate) struct FastHasher(u64);

impl Hasher for FastHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(b));
        }
    }

    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_u32(&mut self, x: u32) {
        self.write_u64(x as u64);
    }

    fn write_i64(&mut self, x: i64) {
        self.write_u64(x as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// A `HashMap` with [`FastHasher`].
pub(crate) type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FastHasher>>;

/// The result of merging: the kept positions and, for each input position, its new index.
#[derive(Clone, Debug, PartialEq)]
pub struct Merge {
    /// Distinct positions, in order of first occurrence.
    pub positions: Vec<DVec3>,
    /// `remap[i]` is the new index of input position `i`.
    pub remap: Vec<u32>,
}

/// Merges positions whose coordinates are bitwise equal.
pub fn merge_exact(points: &[DVec3]) -> Merge {
    let mut seen: FastMap<[u64; 3], u32> = FastMap::with_capacity_and_hasher(points.len(), Default::default());
    let mut positions = Vec::with_capacity(points.len());
    let mut remap = Vec::with_capacity(points.len());
    for p in points {
        let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let next = positions.len() as u32;
        let id = *seen.entry(key).or_insert(next);
        if id == next {
            positions.push(*p);
        }
        remap.push(id);
    }
    Merge { positions, remap }
}

/// Merges positions within distance `eps` of each other, chaining (see the module docs).
/// `eps` must be finite and positive; the caller checks.
pub fn merge_within(points: &[DVec3], eps: f64) -> Merge {
    let exact = merge_exact(points);
    let unique = &exact.positions;
    let cell = |p: DVec3| -> [i64; 3] {
        // `as` saturates: absurd coordinate/eps ratios share an extreme cell, which costs time only.
        [(p.x / eps).floor() as i64, (p.y / eps).floor() as i64, (p.z / eps).floor() as i64]
    };
    let mut grid: FastMap<[i64; 3], Vec<u32>> = FastMap::with_capacity_and_hasher(unique.len(), Default::default());
    for (i, p) in unique.iter().enumerate() {
        grid.entry(cell(*p)).or_default().push(i as u32);
    }
    let mut parent = disjoint_sets(unique.len() as u32);
    let eps2 = eps * eps;
    for (i, p) in unique.iter().enumerate() {
        let [cx, cy, cz] = cell(*p);
        for dx in -1..=1i64 {
            for dy in -1..=1i64 {
                for dz in -1..=1i64 {
                    let key = [cx.saturating_add(dx), cy.saturating_add(dy), cz.saturating_add(dz)];
                    let Some(bucket) = grid.get(&key) else {
                        continue;
                    };
                    for &j in bucket {
                        // Each unordered pair once; the distance test is the user's tolerance.
                        if (j as usize) > i && (unique[j as usize] - *p).length_squared() <= eps2 {
                            union(&mut parent, i as u32, j);
                        }
                    }
                }
            }
        }
    }
    // Roots are the smallest index of each class (see `union`), so first-occurrence order holds.
    let mut new_id = vec![u32::MAX; unique.len()];
    let mut positions = Vec::new();
    for i in 0..unique.len() {
        let r = find(&mut parent, i as u32) as usize;
        if new_id[r] == u32::MAX {
            new_id[r] = positions.len() as u32;
            positions.push(unique[r]);
        }
        new_id[i] = new_id[r];
    }
    let remap = exact.remap.iter().map(|&u| new_id[u as usize]).collect();
    Merge { positions, remap }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_merge_joins_only_bitwise_equal_points() {
        let p = [DVec3::new(1.0, 2.0, 3.0), DVec3::new(1.0, 2.0, 3.0 + 1e-15), DVec3::new(1.0, 2.0, 3.0)];
        let m = merge_exact(&p);
        assert_eq!(m.positions.len(), 2);
        assert_eq!(m.remap, vec![0, 1, 0]);
    }

    #[test]
    fn exact_merge_keeps_signed_zeros_apart() {
        let m = merge_exact(&[DVec3::new(0.0, 0.0, 0.0), DVec3::new(-0.0, 0.0, 0.0)]);
        assert_eq!(m.positions.len(), 2);
    }

    #[test]
    fn tolerance_merge_joins_close_points_across_cells() {
        // 0.999 and 1.0005 fall in different cells of size 0.01 but are 0.0015 apart.
        let p = [DVec3::new(0.999, 0.0, 0.0), DVec3::new(1.0005, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0)];
        let m = merge_within(&p, 0.01);
        assert_eq!(m.remap, vec![0, 0, 1]);
        assert_eq!(m.positions, vec![p[0], p[2]]);
    }

    #[test]
    fn tolerance_merge_chains() {
        // Neighbours are 0.6 apart, ends 1.2 apart: with eps 0.7 all three merge.
        let p = [DVec3::ZERO, DVec3::new(0.6, 0.0, 0.0), DVec3::new(1.2, 0.0, 0.0)];
        let m = merge_within(&p, 0.7);
        assert_eq!(m.positions.len(), 1);
        assert_eq!(m.remap, vec![0, 0, 0]);
    }

    #[test]
    fn tolerance_merge_keeps_first_point_as_representative() {
        let p = [DVec3::new(5.0, 0.0, 0.0), DVec3::new(5.05, 0.0, 0.0), DVec3::new(4.96, 0.0, 0.0)];
        let m = merge_within(&p, 0.1);
        assert_eq!(m.positions, vec![p[0]]);
    }

    #[test]
    fn tolerance_merge_leaves_distant_points() {
        let p = [DVec3::ZERO, DVec3::new(0.0, 0.11, 0.0)];
        assert_eq!(merge_within(&p, 0.1).positions.len(), 2);
    }
}
