//! Stage 1 — broadphase: which (A triangle, B triangle) pairs may touch.
//!
//! Revolved bodies are made of long thin triangles (side strips spanning the height, cap fans meeting on
//! the axis) whose bounding boxes overlap quadratically. An adaptive kd split over the region where the two
//! meshes' boxes overlap sends each triangle only into the cells it really touches (separating-axis
//! triangle–box test), so a fan wedge occupies the few cells along it, not its whole box. Leaves stop
//! splitting when few pairs remain. The test is conservative (boxes are inflated a little), so a pair that
//! touches is never missed; pairs that do not touch are rejected exactly by the next stage.

use glam::DVec3;

use crate::geom::Aabb;
use crate::mesh::Mesh;

/// A leaf emits its pairs once it holds at most this many (A, B) combinations.
const LEAF_PAIRS: usize = 128;
/// A split whose child keeps every triangle of its parent this many times in a row stops (all triangles
/// meet at one point, as cap fans on a shared axis do: those pairs really touch).
const MAX_STALL: u32 = 6;
/// Hard depth limit of the kd split.
const MAX_DEPTH: u32 = 60;
/// Nodes with more triangles than this split their two halves in parallel.
const PARALLEL_MIN: usize = 2048;

/// All candidate pairs `(triangle of a, triangle of b)`, sorted and without duplicates.
pub(crate) fn candidate_pairs(a: &Mesh, b: &Mesh) -> Vec<(u32, u32)> {
    let ta: Vec<[DVec3; 3]> = (0..a.triangles.len()).map(|t| a.corners(t)).collect();
    let tb: Vec<[DVec3; 3]> = (0..b.triangles.len()).map(|t| b.corners(t)).collect();
    let ba: Vec<Aabb> = ta.iter().map(|p| Aabb::from_points(*p)).collect();
    let bb: Vec<Aabb> = tb.iter().map(|p| Aabb::from_points(*p)).collect();
    let all_a = ba.iter().fold(Aabb::EMPTY, |x, y| x.union(*y));
    let all_b = bb.iter().fold(Aabb::EMPTY, |x, y| x.union(*y));
    let root = Aabb { min: all_a.min.max(all_b.min), max: all_a.max.min(all_b.max) };
    if root.is_empty() {
        return Vec::new();
    }
    let sides = Sides { ta: &ta, tb: &tb, ba: &ba, bb: &bb };
    let la: Vec<u32> = (0..ta.len() as u32).filter(|&t| sides.touches_a(t, &root)).collect();
    let lb: Vec<u32> = (0..tb.len() as u32).filter(|&t| sides.touches_b(t, &root)).collect();
    let mut pairs = sides.split(root, la, lb, 0, 0);
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

/// The triangles and boxes of both meshes.
struct Sides<'a> {
    ta: &'a [[DVec3; 3]],
    tb: &'a [[DVec3; 3]],
    ba: &'a [Aabb],
    bb: &'a [Aabb],
}

impl Sides<'_> {
    fn touches_a(&self, t: u32, cell: &Aabb) -> bool {
        self.ba[t as usize].overlaps(&inflated(cell)) && triangle_touches_box(&self.ta[t as usize], cell)
    }

    fn touches_b(&self, t: u32, cell: &Aabb) -> bool {
        self.bb[t as usize].overlaps(&inflated(cell)) && triangle_touches_box(&self.tb[t as usize], cell)
    }

    /// Recursive kd split of `cell`; returns the (unsorted, possibly repeated) pairs of its leaves.
    fn split(&self, cell: Aabb, la: Vec<u32>, lb: Vec<u32>, depth: u32, stall: u32) -> Vec<(u32, u32)> {
        if la.is_empty() || lb.is_empty() {
            return Vec::new();
        }

        if la.len() * lb.len() <= LEAF_PAIRS || depth >= MAX_DEPTH || stall >= MAX_STALL {
            let mut out = Vec::with_capacity(la.len() * lb.len());
            for &x in &la {
                for &y in &lb {
                    out.push((x, y));
                }
            }
            return out;
        }
        let size = cell.size();
        let axis = if size.x >= size.y && size.x >= size.z {
            0
        } else if size.y >= size.z {
            1
        } else {
            2
        };
        let mid = 0.5 * (cell.min[axis] + cell.max[axis]);
        let (mut lo, mut hi) = (cell, cell);
        lo.max[axis] = mid;
        hi.min[axis] = mid;
        // A triangle already known to touch the parent and lying wholly on one side of the split
        // plane touches exactly that child; only triangles straddling the plane need the full test.
        let child = |c: Aabb, upper: bool| {
            let grown = inflated(&c);
            let keep = |boxes: &[Aabb], tris: &[[DVec3; 3]], t: u32| {
                let b = &boxes[t as usize];
                let (below, above) = (b.max[axis] < mid, b.min[axis] > mid);
                if below || above {
                    return above == upper;
                }
                b.overlaps(&grown) && triangle_touches_box(&tris[t as usize], &c)
            };
            let ca: Vec<u32> = la.iter().copied().filter(|&t| keep(self.ba, self.ta, t)).collect();
            let cb: Vec<u32> = lb.iter().copied().filter(|&t| keep(self.bb, self.tb, t)).collect();
            let st = if ca.len() == la.len() && cb.len() == lb.len() { stall + 1 } else { 0 };
            (ca, cb, st)
        };
        let go = |c: Aabb, upper: bool| {
            let (ca, cb, st) = child(c, upper);
            self.split(c, ca, cb, depth + 1, st)
        };
        if la.len() + lb.len() > PARALLEL_MIN {
            let (mut x, y) = rayon::join(|| go(lo, false), || go(hi, true));
            x.extend(y);
            x
        } else {
            let mut x = go(lo, false);
            x.extend(go(hi, true));
            x
        }
    }
}

/// The cell grown by a relative margin far above rounding error, so the filter stays conservative.
fn inflated(cell: &Aabb) -> Aabb {
    let m = margin(cell);
    Aabb { min: cell.min - DVec3::splat(m), max: cell.max + DVec3::splat(m) }
}

fn margin(cell: &Aabb) -> f64 {
    let scale = cell.min.abs().max(cell.max.abs()).max_element();
    scale * 1e-9 + f64::MIN_POSITIVE
}

/// Conservative separating-axis test (Akenine-Möller) of a triangle against a closed box: false only
/// when a separating axis exists with a clear margin.
pub(crate) fn triangle_touches_box(p: &[DVec3; 3], cell: &Aabb) -> bool {
    let c = cell.center();
    let h = cell.size() * 0.5 + DVec3::splat(margin(cell));
    let v = [p[0] - c, p[1] - c, p[2] - c];
    let scale = v[0].abs().max(v[1].abs()).max(v[2].abs()).max(h).max_element();
    let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    let separated = |axis: DVec3| -> bool {
        let (p0, p1, p2) = (axis.dot(v[0]), axis.dot(v[1]), axis.dot(v[2]));
        let r = h.x * axis.x.abs() + h.y * axis.y.abs() + h.z * axis.z.abs();
        let tol = 1e-9 * scale * (axis.x.abs() + axis.y.abs() + axis.z.abs());
        p0.min(p1).min(p2) > r + tol || p0.max(p1).max(p2) < -r - tol
    };
    for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
        if separated(axis) {
            return false;
        }
    }
    if separated(e[0].cross(e[1])) {
        return false;
    }
    for edge in e {
        for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
            if separated(edge.cross(axis)) {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{cube, cube_at};

    #[test]
    fn thin_wedge_misses_box_beside_it() {
        // A wedge from the origin along the diagonal; its bounding box covers the cell, the triangle does not.
        let wedge = [DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0), DVec3::new(1.01, 0.0, 0.99)];
        let cell = Aabb { min: DVec3::new(0.8, -0.1, 0.0), max: DVec3::new(1.0, 0.1, 0.2) };
        assert!(!triangle_touches_box(&wedge, &cell));
        let on = Aabb { min: DVec3::new(0.4, -0.1, 0.4), max: DVec3::new(0.6, 0.1, 0.6) };
        assert!(triangle_touches_box(&wedge, &on));
    }

    #[test]
    fn touching_cubes_give_pairs_disjoint_give_none() {
        let a = cube(1.0);
        let far = cube_at(DVec3::splat(3.0), 1.0);
        assert!(candidate_pairs(&a, &far).is_empty());
        let touching = cube_at(DVec3::new(1.0, 0.0, 0.0), 1.0);
        let pairs = candidate_pairs(&a, &touching);
        assert!(!pairs.is_empty());
        assert!(pairs.windows(2).all(|w| w[0] < w[1]));
    }
}
