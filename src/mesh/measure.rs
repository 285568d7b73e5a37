//! Volume and surface area with compensated summation.

use glam::DVec3;

use super::Mesh;

/// Neumaier's compensated sum: the error stays near one rounding of the total, independent of the
/// number of terms, which the 1e-12 volume checks on million-triangle meshes need.
#[derive(Clone, Copy, Debug, Default)]
pub struct NeumaierSum {
    sum: f64,
    compensation: f64,
}

impl NeumaierSum {
    /// Adds one term.
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.compensation += (self.sum - t) + x;
        } else {
            self.compensation += (x - t) + self.sum;
        }
        self.sum = t;
    }

    /// The compensated total.
    pub fn total(&self) -> f64 {
        self.sum + self.compensation
    }
}

impl FromIterator<f64> for NeumaierSum {
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Self {
        let mut s = NeumaierSum::default();
        iter.into_iter().for_each(|x| s.add(x));
        s
    }
}

/// Signed volume: sum of tetrahedra (origin, a, b, c) / 6. The origin is moved to the bounding box
/// centre first, so a mesh far from the world origin loses no precision.
pub(super) fn volume(mesh: &Mesh) -> f64 {
    let o = mesh.bbox().center();
    if !o.is_finite() {
        return 0.0;
    }
    let s: NeumaierSum = (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t).map(|p| p - o);
            a.dot(b.cross(c))
        })
        .collect();
    s.total() / 6.0
}

/// Total area of all triangles.
pub(super) fn area(mesh: &Mesh) -> f64 {
    let s: NeumaierSum = (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            triangle_area(a, b, c)
        })
        .collect();
    s.total()
}

/// Area of one triangle.
pub(crate) fn triangle_area(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    0.5 * (b - a).cross(c - a).length()
}

#[cfg(test)]
mod tests {
    use crate::mesh::test_shapes::cube;

    #[test]
    fn cube_volume_and_area() {
        let m = cube(2.0);
        assert_eq!(m.volume(), 8.0);
        assert_eq!(m.area(), 24.0);
        assert_eq!(m.flipped().volume(), -8.0);
    }

    #[test]
    fn neumaier_keeps_small_terms() {
        let s: super::NeumaierSum = [1e16, 1.0, -1e16].into_iter().collect();
        assert_eq!(s.total(), 1.0);
    }
}
