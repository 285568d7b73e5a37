//! Profiles (generatrices) in the (r, h) half-plane, r ≥ 0, and the named presets.
//!
//! A [`Profile`] is one of three kinds:
//! - an open polyline whose two ends lie on the axis: a solid body (sphere, vase);
//! - an open polyline with one or both ends off the axis: each such end is joined to the axis by a
//!   flat cap (a disc when revolved);
//! - a closed loop off the axis: a ring (torus, tube). A loop may also run along the axis over one
//!   straight stretch; it is then the same body as the open profile that leaves that stretch out.
//!
//! Points are sharp (corners) or smooth; smooth runs are centripetal Catmull–Rom splines (see
//! `spline.rs`) sampled to a chord tolerance into a [`Polyline`]. Closing that by caps and the axis
//! gives the [`Section`], a simple polygon checked with exact predicates and oriented
//! counter-clockwise, which is what `revolve` turns. Profiles may be given in either direction.

mod error;
mod json;
mod presets;
mod section;
mod spline;

use glam::DVec2;
use serde::{Deserialize, Serialize};

pub use error::{ProfileError, SectionEdge};
pub use presets::{preset, presets, ParamInfo, PresetInfo, PresetParams};
pub use section::{Section, SectionSegment};
pub use spline::{Polyline, PolylinePoint};

use spline::Control;

/// One profile point: radius `r` ≥ 0, height `h`, and whether the curve is smooth through it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfilePoint {
    /// Distance from the axis, ≥ 0.
    pub r: f64,
    /// Height along the axis (+Y).
    pub h: f64,
    /// Smooth points are interpolated by a spline; sharp points are corners. An end of an open
    /// profile is smooth only when it lies on the axis (a rounded pole); otherwise it is a corner.
    #[serde(default)]
    pub smooth: bool,
}

impl ProfilePoint {
    /// A sharp point.
    pub fn sharp(r: f64, h: f64) -> ProfilePoint {
        ProfilePoint { r, h, smooth: false }
    }

    /// A smooth point.
    pub fn smooth(r: f64, h: f64) -> ProfilePoint {
        ProfilePoint { r, h, smooth: true }
    }
}

/// A generatrix: an open polyline (ends on the axis → a solid; ends off the axis → closed by flat
/// caps) or a closed loop off the axis (ring, torus).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// The points in order.
    pub points: Vec<ProfilePoint>,
    /// True for a closed loop.
    #[serde(default)]
    pub closed: bool,
}

/// Largest coordinate magnitude: spline and predicate arithmetic squares coordinates.
const MAX_COORDINATE: f64 = 1e100;

/// Chord tolerance relative to the profile's size when none is given: 1/1000 of the diagonal.
const RELATIVE_TOLERANCE: f64 = 1e-3;

impl Profile {
    /// An open profile through `points`.
    pub fn open(points: Vec<ProfilePoint>) -> Profile {
        Profile { points, closed: false }
    }

    /// A closed loop through `points`.
    pub fn closed(points: Vec<ProfilePoint>) -> Profile {
        Profile { points, closed: true }
    }

    /// The same profile traversed the other way (the body is the same).
    pub fn reversed(&self) -> Profile {
        Profile { points: self.points.iter().rev().copied().collect(), closed: self.closed }
    }

    /// The chord tolerance used when none is given: 1/1000 of the diagonal of the points' box.
    pub fn default_tolerance(&self) -> f64 {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for p in &self.points {
            let q = DVec2::new(p.r, p.h);
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let d = (hi - lo).length() * RELATIVE_TOLERANCE;
        if d.is_finite() && d > 0.0 {
            d
        } else {
            RELATIVE_TOLERANCE
        }
    }

    /// Checks the profile with the default tolerance; `Ok` means `revolve` will accept it.
    pub fn validate(&self) -> Result<(), ProfileError> {
        self.section(self.default_tolerance()).map(|_| ())
    }

    /// The profile sampled into straight pieces whose distance to the spline is at most `tolerance`
    /// (sharp-to-sharp segments are kept as they are). A loop that runs along the axis comes back as
    /// the equivalent open polyline from axis to axis. The points are checked (finite, r ≥ 0, no
    /// repeats, axis rules) but self-intersection is not: see [`Profile::section`].
    pub fn polyline(&self, tolerance: f64) -> Result<Polyline, ProfileError> {
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(ProfileError::BadTolerance { value: tolerance });
        }
        let (controls, closed) = self.controls()?;
        spline::sample(&controls, closed, tolerance)
            .ok_or(ProfileError::ToleranceTooFine { tolerance, limit: spline::MAX_SAMPLES })
    }

    /// The closed region that revolves into the body: the sampled profile closed by its caps and
    /// the axis, checked to be simple (exact predicates) and oriented counter-clockwise.
    pub fn section(&self, tolerance: f64) -> Result<Section, ProfileError> {
        Section::from_polyline(&self.polyline(tolerance)?)
    }

    /// Parses a profile from JSON (`{"points":[{"r":0,"h":0},{"r":1,"h":0,"smooth":false}],
    /// "closed":false}`) and validates it; every error carries its line and column.
    pub fn from_json_str(text: &str) -> Result<Profile, ProfileError> {
        json::parse(text)
    }

    /// The profile as pretty JSON (the format [`Profile::from_json_str`] reads).
    pub fn to_json_string(&self) -> String {
        // Serialising plain numbers and bools cannot fail; NaN becomes `null`.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Point checks, then the controls the spline runs through, with the loop-along-the-axis case
    /// turned into its open equivalent.
    fn controls(&self) -> Result<(Vec<Control>, bool), ProfileError> {
        let n = self.points.len();
        let needed = if self.closed { 3 } else { 2 };
        if n < needed {
            let kind = if self.closed { "closed" } else { "open" };
            return Err(ProfileError::TooFewPoints { found: n, needed, kind });
        }
        for (point, p) in self.points.iter().enumerate() {
            if !(p.r.is_finite() && p.h.is_finite()) {
                return Err(ProfileError::NonFinite { point, r: p.r, h: p.h });
            }
            if p.r.abs() > MAX_COORDINATE || p.h.abs() > MAX_COORDINATE {
                return Err(ProfileError::TooFar { point, r: p.r, h: p.h });
            }
            if p.r < 0.0 {
                return Err(ProfileError::NegativeRadius { point, r: p.r });
            }
        }
        // `+ 0.0` turns −0 into +0, so "on the axis" is one bit pattern.
        let at = |i: usize| DVec2::new(self.points[i].r + 0.0, self.points[i].h + 0.0);
        let pairs = if self.closed { n } else { n - 1 };
        for i in 0..pairs {
            let j = (i + 1) % n;
            if at(i) == at(j) {
                let (point, previous) = if j == 0 { (0, i) } else { (j, i) };
                return Err(ProfileError::RepeatedPoint { point, previous, r: at(i).x, h: at(i).y });
            }
        }
        let control = |i: usize, smooth: bool| Control { p: at(i), smooth, index: i };
        if !self.closed {
            if let Some(point) = (1..n - 1).find(|&i| at(i).x == 0.0) {
                return Err(ProfileError::Pinch { point });
            }
            let ends_smooth = |i: usize| self.points[i].smooth && at(i).x == 0.0;
            let controls = (0..n)
                .map(|i| control(i, if i == 0 || i == n - 1 { ends_smooth(i) } else { self.points[i].smooth }))
                .collect();
            return Ok((controls, false));
        }
        let on_axis: Vec<bool> = (0..n).map(|i| at(i).x == 0.0).collect();
        if on_axis.iter().all(|&a| a) {
            return Err(ProfileError::SegmentOnAxis { point: 0 });
        }
        let Some(run) = axis_run(&on_axis)? else {
            let controls = (0..n).map(|i| control(i, self.points[i].smooth)).collect();
            return Ok((controls, true));
        };
        // The run start..=end lies on the axis: it must go one way only, then it is the axis edge.
        let (start, len) = run;
        let dir = (at((start + 1) % n).y - at(start).y).signum();
        for k in 1..len - 1 {
            let (i, j) = ((start + k) % n, (start + k + 1) % n);
            if (at(j).y - at(i).y).signum() != dir {
                let point = j;
                let (r, h) = (0.0, at(j).y);
                let (first, second) = (SectionEdge::Segment(i), SectionEdge::Segment((i + n - 1) % n));
                return Err(ProfileError::SelfIntersection { first, second, point, r, h });
            }
        }
        let end = (start + len - 1) % n;
        // Both ends lie on the axis, where a smooth flag means a rounded pole: keep every flag.
        let controls = (0..=n - len + 1)
            .map(|k| {
                let i = (end + k) % n;
                control(i, self.points[i].smooth)
            })
            .collect();
        Ok((controls, false))
    }
}

/// The one cyclic run of axis points `(start, length)` of a loop, if any; a single isolated axis
/// point or a second run cannot give a manifold body.
fn axis_run(on_axis: &[bool]) -> Result<Option<(usize, usize)>, ProfileError> {
    let n = on_axis.len();
    let starts: Vec<usize> = (0..n).filter(|&i| on_axis[i] && !on_axis[(i + n - 1) % n]).collect();
    let Some(&start) = starts.first() else {
        return Ok(None);
    };
    if let Some(&second) = starts.get(1) {
        return Err(ProfileError::LoopTouchesAxis { point: second });
    }
    let len = (0..n).take_while(|&k| on_axis[(start + k) % n]).count();
    if len < 2 {
        return Err(ProfileError::LoopTouchesAxis { point: start });
    }
    Ok(Some((start, len)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sharp(pts: &[(f64, f64)]) -> Vec<ProfilePoint> {
        pts.iter().map(|&(r, h)| ProfilePoint::sharp(r, h)).collect()
    }

    #[test]
    fn open_profile_with_caps_closes_through_the_axis() {
        let s = Profile::open(sharp(&[(1.0, 0.0), (1.0, 1.0)])).section(1e-3);
        let Ok(s) = s else { panic!("{s:?}") };
        assert_eq!(s.len(), 4);
        assert_eq!(s.area(), 1.0);
        assert_eq!(s.segments.iter().filter(|e| e.origin == SectionEdge::Axis).count(), 1);
    }

    #[test]
    fn reversed_profile_gives_the_same_counter_clockwise_section() {
        let p = Profile::open(sharp(&[(0.0, 0.0), (1.0, 0.0), (2.0, 1.0), (0.0, 2.0)]));
        let a = p.section(1e-3).map(|s| s.area());
        let b = p.reversed().section(1e-3).map(|s| s.area());
        assert_eq!(a, Ok(2.5));
        assert_eq!(b, Ok(2.5));
    }

    #[test]
    fn loop_along_the_axis_becomes_an_open_profile() {
        let p = Profile::closed(sharp(&[(0.0, 0.0), (0.0, 1.0), (0.0, 2.0), (1.0, 1.0)]));
        let line = p.polyline(1e-3);
        let Ok(line) = line else { panic!("{line:?}") };
        assert!(!line.closed);
        let ends: Vec<_> = line.points.iter().map(|q| q.control).collect();
        assert_eq!(ends, vec![Some(2), Some(3), Some(0)]);
        assert_eq!(p.section(1e-3).map(|s| s.area()), Ok(1.0));
    }

    #[test]
    fn loop_folding_back_along_the_axis_is_rejected() {
        let p = Profile::closed(sharp(&[(0.0, 0.0), (0.0, 2.0), (0.0, 1.0), (1.0, 1.0)]));
        assert!(matches!(p.section(1e-3), Err(ProfileError::SelfIntersection { .. })));
    }

    #[test]
    fn default_tolerance_scales_with_the_profile() {
        let p = Profile::open(sharp(&[(0.0, 0.0), (3.0, 4.0)]));
        assert!((p.default_tolerance() - 5e-3).abs() < 1e-15);
    }
}
