//! Smooth runs of a profile: centripetal Catmull–Rom through the points, sampled to a chord tolerance.
//!
//! Each profile segment is a cubic Hermite span. The tangent at a smooth point comes from its two
//! neighbours (centripetal Catmull–Rom, which has no cusps or self-loops inside a span); the same
//! direction is used on both sides, so the curve is tangent-continuous there. A sharp point ends a run:
//! the span next to it takes the tangent of the parabola through the sharp point and its next two
//! points (Bessel's end condition), which follows circular arcs closely — a quarter circle of
//! smooth points ending at a sharp point meets a straight side without a visible kink. A smooth end of
//! an open profile on the axis gets a tangent perpendicular to the axis, so the body is smooth at its
//! pole (a sphere, not a spindle). A segment between two sharp points is a straight line.

use glam::DVec2;

/// One input point after validation: position (r, h), effective smoothness, index in the profile.
#[derive(Clone, Copy, Debug)]
pub(super) struct Control {
    pub p: DVec2,
    pub smooth: bool,
    pub index: usize,
}

/// One point of a sampled profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolylinePoint {
    /// Position (r, h).
    pub position: DVec2,
    /// Unit tangent of the curve arriving at the point (in profile order).
    pub tangent_in: DVec2,
    /// Unit tangent of the curve leaving the point; differs from `tangent_in` only at sharp points.
    pub tangent_out: DVec2,
    /// Index of the profile segment (= its start point) this sample lies on; the last point of an
    /// open profile carries its own index.
    pub segment: usize,
    /// `Some(i)` when the sample is profile point `i` itself.
    pub control: Option<usize>,
}

/// A profile sampled into straight pieces, in the profile's own order.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    /// The samples; a closed polyline does not repeat its first point.
    pub points: Vec<PolylinePoint>,
    /// True for a closed loop.
    pub closed: bool,
}

impl Polyline {
    /// The sample positions (r, h).
    pub fn positions(&self) -> impl Iterator<Item = DVec2> + '_ {
        self.points.iter().map(|p| p.position)
    }
}

/// Deepest bisection of one span: at most 2^16 pieces, whatever the tolerance.
const MAX_DEPTH: u32 = 16;

/// Most samples a profile may have (a full turn of them already makes billions of triangles).
pub(super) const MAX_SAMPLES: usize = 1 << 22;

/// Samples the controls (already validated: finite, no repeats) into a polyline; `None` when the
/// tolerance would need more than [`MAX_SAMPLES`] points.
pub(super) fn sample(controls: &[Control], closed: bool, tolerance: f64) -> Option<Polyline> {
    let n = controls.len();
    let spans = if closed { n } else { n.saturating_sub(1) };
    let curve = Curve { c: controls, closed };
    let tangents: Vec<(DVec2, DVec2)> = (0..n).map(|i| curve.point_tangents(i)).collect();
    let mut points = Vec::with_capacity(n * 4);
    for i in 0..spans {
        let j = (i + 1) % n;
        let (p0, p1) = (controls[i].p, controls[j].p);
        points.push(PolylinePoint {
            position: p0,
            tangent_in: tangents[i].0,
            tangent_out: tangents[i].1,
            segment: controls[i].index,
            control: Some(controls[i].index),
        });
        if let Some((m0, m1)) = curve.span_tangents(i) {
            let span = Hermite { p0, m0, p1, m1 };
            let mut ts = Vec::new();
            span.subdivide(0.0, p0, 1.0, p1, tolerance, 0, &mut ts);
            if points.len() + ts.len() > MAX_SAMPLES {
                return None;
            }
            let chord = (p1 - p0).normalize_or_zero();
            for t in ts {
                let tangent = span.derivative(t).try_normalize().unwrap_or(chord);
                points.push(PolylinePoint {
                    position: span.at(t),
                    tangent_in: tangent,
                    tangent_out: tangent,
                    segment: controls[i].index,
                    control: None,
                });
            }
        }
    }
    if !closed {
        if let Some(last) = controls.last() {
            let t = tangents[n - 1];
            points.push(PolylinePoint {
                position: last.p,
                tangent_in: t.0,
                tangent_out: t.1,
                segment: last.index,
                control: Some(last.index),
            });
        }
    }
    Some(Polyline { points, closed })
}

/// The control sequence with its neighbourhood rules (cyclic for loops).
struct Curve<'a> {
    c: &'a [Control],
    closed: bool,
}

impl Curve<'_> {
    fn at(&self, i: isize) -> Option<&Control> {
        let n = self.c.len() as isize;
        if self.closed {
            self.c.get(i.rem_euclid(n) as usize)
        } else if (0..n).contains(&i) {
            self.c.get(i as usize)
        } else {
            None
        }
    }

    fn is_end(&self, i: usize) -> bool {
        !self.closed && (i == 0 || i + 1 == self.c.len())
    }

    /// Direction of the curve at smooth point `i`, in units of length per centripetal parameter.
    fn smooth_direction(&self, i: usize) -> Option<DVec2> {
        let i = i as isize;
        let (prev, here, next) = (self.at(i - 1)?, self.at(i)?, self.at(i + 1)?);
        Some(catmull_rom(prev.p, here.p, next.p))
    }

    /// Tangents arriving at and leaving point `i` (unit vectors).
    fn point_tangents(&self, i: usize) -> (DVec2, DVec2) {
        let here = self.c[i];
        let n = self.c.len();
        let chord_in = self.at(i as isize - 1).map(|c| (here.p - c.p).normalize_or_zero());
        let chord_out = self.at(i as isize + 1).map(|c| (c.p - here.p).normalize_or_zero());
        let span_in = (i > 0 || self.closed).then(|| (i + n - 1) % n);
        let incoming = span_in
            .and_then(|s| self.span_tangents(s).map(|(_, m1)| m1.normalize_or_zero()))
            .filter(|t| *t != DVec2::ZERO)
            .or(chord_in);
        let outgoing = (self.closed || i + 1 < n)
            .then(|| self.span_tangents(i).map(|(m0, _)| m0.normalize_or_zero()))
            .flatten()
            .filter(|t| *t != DVec2::ZERO)
            .or(chord_out);
        if here.smooth {
            // One direction for both sides, bit for bit, so the normals are shared.
            let t = if self.is_end(i) {
                incoming.or(outgoing)
            } else {
                self.smooth_direction(i).and_then(|d| d.try_normalize()).or(outgoing)
            };
            let t = t.unwrap_or(DVec2::ZERO);
            return (t, t);
        }
        match (incoming, outgoing) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => (a, a),
            (None, Some(b)) => (b, b),
            (None, None) => (DVec2::ZERO, DVec2::ZERO),
        }
    }

    /// Hermite tangents `(m0, m1)` of span `i` (point `i` to the next), or `None` for a straight line.
    fn span_tangents(&self, i: usize) -> Option<(DVec2, DVec2)> {
        let j = (i + 1) % self.c.len();
        let (c0, c1) = (self.c[i], self.c[j]);
        if !c0.smooth && !c1.smooth {
            return None;
        }
        let (p0, p1) = (c0.p, c1.p);
        let s = knot(p0, p1);
        let across_axis = || DVec2::new((p1.x - p0.x).signum() * (p1 - p0).length(), 0.0);
        let m0 = if c0.smooth {
            Some(if self.is_end(i) { across_axis() } else { self.smooth_direction(i)? * s })
        } else {
            self.at(i as isize + 2).map(|c2| bessel_start(p0, p1, c2.p) * s)
        };
        let m1 = if c1.smooth {
            Some(if self.is_end(j) { across_axis() } else { self.smooth_direction(j)? * s })
        } else {
            self.at(i as isize - 1).map(|cm| bessel_end(cm.p, p0, p1) * s)
        };
        let chord = p1 - p0;
        match (m0, m1) {
            (Some(a), Some(b)) => Some((a, b)),
            // The free end of a two-point run: zero curvature there.
            (None, Some(b)) => Some(((3.0 * chord - b) * 0.5, b)),
            (Some(a), None) => Some((a, (3.0 * chord - a) * 0.5)),
            (None, None) => None,
        }
    }
}

/// Centripetal knot interval between two points.
fn knot(a: DVec2, b: DVec2) -> f64 {
    (b - a).length().sqrt()
}

/// Centripetal Catmull–Rom derivative at `p` (Yuksel et al.'s non-uniform form).
fn catmull_rom(prev: DVec2, p: DVec2, next: DVec2) -> DVec2 {
    let (a, b) = (knot(prev, p), knot(p, next));
    (p - prev) / a - (next - prev) / (a + b) + (next - p) / b
}

/// Derivative at `p0` of the parabola through `p0, p1, p2` (centripetal parameters).
fn bessel_start(p0: DVec2, p1: DVec2, p2: DVec2) -> DVec2 {
    let (a, b) = (knot(p0, p1), knot(p1, p2));
    let (f01, f12) = ((p1 - p0) / a, (p2 - p1) / b);
    f01 - (f12 - f01) * (a / (a + b))
}

/// Derivative at `p1` of the parabola through `pm, p0, p1` (centripetal parameters).
fn bessel_end(pm: DVec2, p0: DVec2, p1: DVec2) -> DVec2 {
    let (a, b) = (knot(pm, p0), knot(p0, p1));
    let (f01, f12) = ((p0 - pm) / a, (p1 - p0) / b);
    f01 + (f12 - f01) * ((a + 2.0 * b) / (a + b))
}

/// A cubic Hermite span on t ∈ [0, 1].
struct Hermite {
    p0: DVec2,
    m0: DVec2,
    p1: DVec2,
    m1: DVec2,
}

impl Hermite {
    fn at(&self, t: f64) -> DVec2 {
        let (t2, t3) = (t * t, t * t * t);
        self.p0 * (2.0 * t3 - 3.0 * t2 + 1.0)
            + self.m0 * (t3 - 2.0 * t2 + t)
            + self.p1 * (-2.0 * t3 + 3.0 * t2)
            + self.m1 * (t3 - t2)
    }

    fn derivative(&self, t: f64) -> DVec2 {
        let t2 = t * t;
        self.p0 * (6.0 * t2 - 6.0 * t)
            + self.m0 * (3.0 * t2 - 4.0 * t + 1.0)
            + self.p1 * (-6.0 * t2 + 6.0 * t)
            + self.m1 * (3.0 * t2 - 2.0 * t)
    }

    /// Appends the interior parameters of [t0, t1] where the curve leaves the chord by more than `tol`.
    #[allow(clippy::too_many_arguments)]
    fn subdivide(&self, t0: f64, q0: DVec2, t1: f64, q1: DVec2, tol: f64, depth: u32, out: &mut Vec<f64>) {
        if depth >= MAX_DEPTH {
            return;
        }
        let tm = 0.5 * (t0 + t1);
        let qm = self.at(tm);
        // Three probes: an S-shaped piece can cross its chord at the midpoint.
        let far = [0.25, 0.5, 0.75].iter().any(|&f| {
            let q = if f == 0.5 { qm } else { self.at(t0 + f * (t1 - t0)) };
            distance_to_segment(q, q0, q1) > tol
        });
        if !far {
            return;
        }
        self.subdivide(t0, q0, tm, qm, tol, depth + 1, out);
        out.push(tm);
        self.subdivide(tm, qm, t1, q1, tol, depth + 1, out);
    }
}

fn distance_to_segment(q: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((q - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (q - (a + ab * t)).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controls(pts: &[(f64, f64, bool)]) -> Vec<Control> {
        pts.iter().enumerate().map(|(index, &(r, h, smooth))| Control { p: DVec2::new(r, h), smooth, index }).collect()
    }

    #[test]
    fn sharp_points_give_straight_segments() {
        let c = controls(&[(0.0, 0.0, false), (1.0, 0.0, false), (1.0, 1.0, false), (0.0, 1.0, false)]);
        let Some(p) = sample(&c, false, 1e-3) else { panic!("too many samples") };
        assert_eq!(p.points.len(), 4);
        assert_eq!(p.points[1].tangent_in, DVec2::X);
        assert_eq!(p.points[1].tangent_out, DVec2::Y);
    }

    #[test]
    fn smooth_circle_stays_within_tolerance_of_its_spline_and_near_the_circle() {
        let k = 12;
        let pts: Vec<(f64, f64, bool)> = (0..k)
            .map(|i| {
                let a = i as f64 / k as f64 * std::f64::consts::TAU;
                (2.0 + 0.5 * a.cos(), 0.5 * a.sin(), true)
            })
            .collect();
        let c = controls(&pts);
        let Some(p) = sample(&c, true, 1e-4) else { panic!("too many samples") };
        assert!(p.points.len() > 4 * k);
        for q in &p.points {
            let d = (q.position - DVec2::new(2.0, 0.0)).length();
            assert!((d - 0.5).abs() < 2e-3, "sample off the circle by {}", d - 0.5);
            assert!((q.tangent_in.length() - 1.0).abs() < 1e-12);
            // Tangent perpendicular to the radius.
            assert!(q.tangent_in.dot(q.position - DVec2::new(2.0, 0.0)).abs() < 0.05);
        }
    }

    #[test]
    fn smooth_axis_end_is_perpendicular_to_the_axis() {
        let c = controls(&[(0.0, 0.0, true), (0.7, 0.3, true), (1.0, 1.0, true), (0.0, 2.0, true)]);
        let Some(p) = sample(&c, false, 1e-3) else { panic!("too many samples") };
        assert_eq!(p.points[0].tangent_out, DVec2::X);
        assert_eq!(p.points.last().map(|q| q.tangent_in), Some(-DVec2::X));
    }

    #[test]
    fn smooth_point_has_one_tangent_on_both_sides() {
        let c = controls(&[(0.0, 0.0, false), (1.0, 0.5, true), (0.5, 1.0, false)]);
        let Some(p) = sample(&c, false, 1e-3) else { panic!("too many samples") };
        let mid = p.points.iter().find(|q| q.control == Some(1)).copied();
        let mid = mid.unwrap_or(p.points[0]);
        assert_eq!(mid.control, Some(1));
        assert_eq!(mid.tangent_in, mid.tangent_out);
    }

    #[test]
    fn samples_stay_within_the_chord_tolerance_of_the_spline() {
        let pts: Vec<(f64, f64, bool)> = [
            (0.0, 0.0, true),
            (1.0, 0.2, true),
            (0.4, 1.0, false),
            (1.5, 1.5, true),
            (0.8, 2.5, true),
            (0.0, 3.0, true),
        ]
        .to_vec();
        let c = controls(&pts);
        let tol = 1e-4;
        let Some(line) = sample(&c, false, tol) else { panic!("too many samples") };
        let curve = Curve { c: &c, closed: false };
        for i in 0..c.len() - 1 {
            let Some((m0, m1)) = curve.span_tangents(i) else {
                continue;
            };
            let span = Hermite { p0: c[i].p, m0, p1: c[i + 1].p, m1 };
            let pieces: Vec<DVec2> =
                line.points.iter().filter(|q| q.segment == i).map(|q| q.position).chain([c[i + 1].p]).collect();
            for k in 0..=400 {
                let q = span.at(k as f64 / 400.0);
                let d = pieces.windows(2).map(|w| distance_to_segment(q, w[0], w[1])).fold(f64::MAX, f64::min);
                assert!(d <= 1.5 * tol, "span {i}: {q} is {d} from the polyline");
            }
        }
    }

    #[test]
    fn bessel_end_follows_a_circle() {
        // Points on the unit circle: the parabola's end tangent is close to the circle's.
        let p = |deg: f64| DVec2::new(deg.to_radians().cos(), deg.to_radians().sin());
        let t = bessel_start(p(0.0), p(15.0), p(30.0)).normalize();
        assert!(t.dot(DVec2::Y) > 0.9999, "{t}");
        let t = bessel_end(p(-30.0), p(-15.0), p(0.0)).normalize();
        assert!(t.dot(DVec2::Y) > 0.9999, "{t}");
    }
}
