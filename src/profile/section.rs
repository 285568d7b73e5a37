//! The closed section: the sampled profile closed by flat caps and the axis, checked to be a simple
//! polygon with exact predicates, and turned counter-clockwise in the (r, h) plane.
//!
//! Counter-clockwise with r to the right and h up is the orientation whose revolution faces outward
//! with the mapping (r, h, θ) ↦ (r cos θ, h, −r sin θ): the surface normal at a point with tangent
//! (dr, dh) is then (dh cos θ, −dr, −dh sin θ).

use glam::DVec2;

use super::error::{ProfileError, SectionEdge};
use super::spline::Polyline;
use crate::geom::{orient2d, Sign};

/// One edge of a [`Section`]: where it came from and the curve's unit tangents at its two ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionSegment {
    /// The profile element the edge belongs to.
    pub origin: SectionEdge,
    /// Unit tangent of the profile curve at the edge's start (in section order).
    pub tangent_start: DVec2,
    /// Unit tangent of the profile curve at the edge's end.
    pub tangent_end: DVec2,
}

/// The region a profile revolves: a simple, counter-clockwise polygon in (r, h), r ≥ 0. Edge `k` goes
/// from `points[k]` to `points[(k + 1) % n]`. Points on the axis (r = 0) are exactly the two ends of
/// the one [`SectionEdge::Axis`] edge, or there are none (a ring).
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// Polygon vertices (r, h), counter-clockwise.
    pub points: Vec<DVec2>,
    /// One entry per edge.
    pub segments: Vec<SectionSegment>,
}

impl Section {
    /// Builds, checks and orients the section of a sampled profile.
    pub(super) fn from_polyline(line: &Polyline) -> Result<Section, ProfileError> {
        let mut points: Vec<DVec2> = line.points.iter().map(|p| p.position).collect();
        let mut segments: Vec<SectionSegment> = line
            .points
            .windows(2)
            .map(|w| SectionSegment {
                origin: SectionEdge::Segment(w[0].segment),
                tangent_start: w[0].tangent_out,
                tangent_end: w[1].tangent_in,
            })
            .collect();
        let (Some(first), Some(last)) = (line.points.first().copied(), line.points.last().copied()) else {
            return Err(ProfileError::TooFewPoints { found: 0, needed: 2, kind: "open" });
        };
        if line.closed {
            segments.push(SectionSegment {
                origin: SectionEdge::Segment(last.segment),
                tangent_start: last.tangent_out,
                tangent_end: first.tangent_in,
            });
        } else {
            let first_index = first.control.unwrap_or(0);
            let last_index = last.control.unwrap_or(first_index);
            let flat = |dir: f64| SectionSegment {
                origin: SectionEdge::Cap(0),
                tangent_start: DVec2::new(dir, 0.0),
                tangent_end: DVec2::new(dir, 0.0),
            };
            let axis_last = DVec2::new(0.0, last.position.y);
            let axis_first = DVec2::new(0.0, first.position.y);
            if axis_last == axis_first {
                return Err(ProfileError::EndsMeetOnAxis { first: first_index, last: last_index, h: axis_last.y });
            }
            if last.position.x > 0.0 {
                points.push(axis_last);
                segments.push(SectionSegment { origin: SectionEdge::Cap(last_index), ..flat(-1.0) });
            }
            let up = (axis_first.y - axis_last.y).signum();
            let axis = SectionSegment {
                origin: SectionEdge::Axis,
                tangent_start: DVec2::new(0.0, up),
                tangent_end: DVec2::new(0.0, up),
            };
            segments.push(axis);
            if first.position.x > 0.0 {
                points.push(axis_first);
                segments.push(SectionSegment { origin: SectionEdge::Cap(first_index), ..flat(1.0) });
            }
        }
        let section = Section { points, segments };
        section.check_axis()?;
        section.check_simple()?;
        section.oriented()
    }

    /// Number of edges (= number of points).
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True for an empty section (never returned by a successful build).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The two ends of edge `k`.
    pub fn edge(&self, k: usize) -> (DVec2, DVec2) {
        let n = self.points.len();
        (self.points[k % n], self.points[(k + 1) % n])
    }

    /// Signed area (shoelace, compensated): positive for a valid section.
    pub fn area(&self) -> f64 {
        let s: crate::mesh::NeumaierSum = (0..self.len())
            .map(|k| {
                let (a, b) = self.edge(k);
                0.5 * (a.x * b.y - b.x * a.y)
            })
            .collect();
        s.total()
    }

    /// Profile samples may reach the axis only at the ends of the axis edge.
    fn check_axis(&self) -> Result<(), ProfileError> {
        for (k, seg) in self.segments.iter().enumerate() {
            let (a, b) = self.edge(k);
            match seg.origin {
                SectionEdge::Segment(point) if a.x == 0.0 && b.x == 0.0 => {
                    return Err(ProfileError::SegmentOnAxis { point });
                }
                SectionEdge::Segment(point) if b.x <= 0.0 && !self.is_axis_end(k + 1) => {
                    return Err(ProfileError::SplineCrossesAxis { point, h: b.y });
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// True when vertex `v` is an end of the axis edge.
    fn is_axis_end(&self, v: usize) -> bool {
        let n = self.len();
        let v = v % n;
        let before = self.segments[(v + n - 1) % n].origin == SectionEdge::Axis;
        before || self.segments[v].origin == SectionEdge::Axis
    }

    /// Exact simplicity test: no two edges meet except neighbours at their shared vertex.
    fn check_simple(&self) -> Result<(), ProfileError> {
        let n = self.len();
        // Sweep and prune on h: profiles are long in h, so few boxes overlap.
        let bounds: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let (a, b) = self.edge(k);
                (a.y.min(b.y), a.y.max(b.y))
            })
            .collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| bounds[i].0.total_cmp(&bounds[j].0).then(i.cmp(&j)));
        for (oi, &i) in order.iter().enumerate() {
            for &j in &order[oi + 1..] {
                if bounds[j].0 > bounds[i].1 {
                    break;
                }
                let (lo, hi) = (i.min(j), i.max(j));
                if let Some(at) = self.edges_meet(lo, hi) {
                    return Err(self.crossing(lo, hi, at));
                }
            }
        }
        Ok(())
    }

    /// Where edges `i` and `j` (i < j) meet, if they do other than at a shared vertex.
    fn edges_meet(&self, i: usize, j: usize) -> Option<DVec2> {
        let n = self.len();
        let (a, b) = self.edge(i);
        let (c, d) = self.edge(j);
        if a == b {
            return Some(a);
        }
        if j == i + 1 {
            return folds_back(a, b, d).then_some(b);
        }
        if i == 0 && j == n - 1 {
            return folds_back(c, a, b).then_some(a);
        }
        segments_meet(a, b, c, d)
    }

    fn crossing(&self, i: usize, j: usize, at: DVec2) -> ProfileError {
        let (first, second) = (self.segments[i].origin, self.segments[j].origin);
        let point = first.point().or(second.point()).unwrap_or(0);
        ProfileError::SelfIntersection { first, second, point, r: at.x, h: at.y }
    }

    /// This section counter-clockwise, reversing it if needed.
    fn oriented(self) -> Result<Section, ProfileError> {
        let n = self.len();
        // The lexicographically lowest vertex is convex in a simple polygon: its turn is the
        // polygon's orientation, decided exactly.
        let v = (0..n)
            .min_by(|&a, &b| {
                let (p, q) = (self.points[a], self.points[b]);
                p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y))
            })
            .unwrap_or(0);
        let (prev, here, next) = (self.points[(v + n - 1) % n], self.points[v], self.points[(v + 1) % n]);
        match orient2d(prev, here, next) {
            Sign::Positive => Ok(self),
            Sign::Negative => Ok(self.reversed()),
            Sign::Zero => Err(self.crossing((v + n - 1) % n, v, here)),
        }
    }

    /// The same polygon traversed the other way.
    fn reversed(self) -> Section {
        let n = self.len();
        // Edge k (p_k → p_k+1) becomes the edge from p'_(n-2-k) = p_k+1 to p'_(n-1-k) = p_k once the
        // points are reversed; rotate by one so edge k' still starts at point k'.
        let points: Vec<DVec2> = (0..n).map(|k| self.points[(n - k) % n]).collect();
        let segments = (0..n)
            .map(|k| {
                let s = self.segments[(2 * n - 1 - k) % n];
                SectionSegment { origin: s.origin, tangent_start: -s.tangent_end, tangent_end: -s.tangent_start }
            })
            .collect();
        Section { points, segments }
    }
}

/// Consecutive edges a→b→c overlap iff c lies on the line back towards a.
fn folds_back(a: DVec2, b: DVec2, c: DVec2) -> bool {
    if orient2d(a, b, c) != Sign::Zero {
        return false;
    }
    // Collinear: compare directions on a coordinate where a and b differ (exact comparisons).
    if a.x != b.x {
        (a.x > b.x) == (c.x > b.x) && c.x != b.x
    } else {
        (a.y > b.y) == (c.y > b.y) && c.y != b.y
    }
}

/// Exact closed-segment intersection test (touching counts); returns an approximate meeting point.
fn segments_meet(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Option<DVec2> {
    let (o1, o2) = (orient2d(a, b, c), orient2d(a, b, d));
    let (o3, o4) = (orient2d(c, d, a), orient2d(c, d, b));
    if o1 != o2 && o3 != o4 {
        let (ab, cd) = (b - a, d - c);
        let den = ab.perp_dot(cd);
        let t = if den != 0.0 { (c - a).perp_dot(cd) / den } else { 0.0 };
        return Some(a + ab * t.clamp(0.0, 1.0));
    }
    let within = |p: DVec2, s: DVec2, e: DVec2| {
        p.x >= s.x.min(e.x) && p.x <= s.x.max(e.x) && p.y >= s.y.min(e.y) && p.y <= s.y.max(e.y)
    };
    [(o1, c, a, b), (o2, d, a, b), (o3, a, c, d), (o4, b, c, d)]
        .into_iter()
        .find(|&(o, p, s, e)| o == Sign::Zero && within(p, s, e))
        .map(|(_, p, _, _)| p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn crossing_and_touching_segments_meet() {
        assert!(segments_meet(v(0.0, 0.0), v(2.0, 2.0), v(0.0, 2.0), v(2.0, 0.0)).is_some());
        assert!(segments_meet(v(0.0, 0.0), v(2.0, 0.0), v(1.0, 0.0), v(1.0, 3.0)).is_some());
        assert!(segments_meet(v(0.0, 0.0), v(2.0, 0.0), v(3.0, 0.0), v(4.0, 0.0)).is_none());
        assert!(segments_meet(v(0.0, 0.0), v(2.0, 0.0), v(1.0, 1e-300), v(1.0, 3.0)).is_none());
    }

    #[test]
    fn folding_back_is_detected_exactly() {
        assert!(folds_back(v(0.0, 0.0), v(2.0, 0.0), v(1.0, 0.0)));
        assert!(!folds_back(v(0.0, 0.0), v(2.0, 0.0), v(3.0, 0.0)));
        assert!(folds_back(v(0.0, 0.0), v(0.0, 2.0), v(0.0, -1.0)));
        assert!(!folds_back(v(0.0, 0.0), v(2.0, 0.0), v(1.0, 1.0)));
    }

    #[test]
    fn reversed_keeps_edges_with_their_points() {
        let s = Section {
            points: vec![v(0.0, 0.0), v(0.0, 1.0), v(1.0, 0.0)],
            segments: vec![
                SectionSegment { origin: SectionEdge::Axis, tangent_start: v(0.0, 1.0), tangent_end: v(0.0, 1.0) },
                SectionSegment {
                    origin: SectionEdge::Segment(0),
                    tangent_start: v(1.0, -1.0),
                    tangent_end: v(1.0, -1.0),
                },
                SectionSegment { origin: SectionEdge::Cap(1), tangent_start: v(-1.0, 0.0), tangent_end: v(-1.0, 0.0) },
            ],
        };
        let r = s.clone().oriented();
        let Ok(r) = r else { panic!("orientation failed") };
        assert!(r.area() > 0.0);
        for k in 0..r.len() {
            let (a, b) = r.edge(k);
            let t = r.segments[k].tangent_start;
            assert!((b - a).normalize().dot(t.normalize()) > 0.99, "edge {k} tangent {t} vs {}", b - a);
        }
    }
}
