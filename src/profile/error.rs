//! What can be wrong with a profile, a preset request or revolve parameters.

use std::fmt;

/// An edge of the closed section polygon, named after the profile element it came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SectionEdge {
    /// Part of profile segment `i`: from point `i` to point `i + 1` (to point 0 for the closing
    /// segment of a loop), sampled when it is a spline.
    Segment(usize),
    /// The flat cap that joins end point `i` to the axis.
    Cap(usize),
    /// The stretch of the axis between the two ends.
    Axis,
}

impl SectionEdge {
    /// The profile point this edge starts at, if any (the axis belongs to no point).
    pub fn point(self) -> Option<usize> {
        match self {
            SectionEdge::Segment(i) | SectionEdge::Cap(i) => Some(i),
            SectionEdge::Axis => None,
        }
    }
}

impl fmt::Display for SectionEdge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SectionEdge::Segment(i) => write!(f, "the segment from point {i} to the next point"),
            SectionEdge::Cap(i) => write!(f, "the flat cap from point {i} to the axis"),
            SectionEdge::Axis => write!(f, "the axis between the two ends"),
        }
    }
}

/// What is wrong with a profile or revolve parameters. Each message names the point and says what to
/// change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// Too few points for the profile kind.
    #[error("the profile has {found} point(s), but an {kind} profile needs at least {needed}; add points")]
    TooFewPoints {
        /// Points given.
        found: usize,
        /// Points needed (2 open, 3 closed).
        needed: usize,
        /// "open" or "closed".
        kind: &'static str,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {point} has a non-finite coordinate (r = {r}, h = {h}); use finite numbers")]
    NonFinite {
        /// Point index.
        point: usize,
        /// Its radius.
        r: f64,
        /// Its height.
        h: f64,
    },
    /// A coordinate so large that squaring it could overflow.
    #[error("point {point} is too far out (r = {r}, h = {h}); coordinates must be within ±1e100: rescale the profile")]
    TooFar {
        /// Point index.
        point: usize,
        /// Its radius.
        r: f64,
        /// Its height.
        h: f64,
    },
    /// The chord tolerance asks for more samples than any mesh could use.
    #[error(
        "chord tolerance {tolerance} is too fine for this profile (more than {limit} samples); use a \
         larger tolerance"
    )]
    ToleranceTooFine {
        /// The tolerance given.
        tolerance: f64,
        /// The sample limit.
        limit: usize,
    },
    /// A point lies on the wrong side of the axis.
    #[error("point {point} has negative radius r = {r}; profiles live in r >= 0 (mirror it to r = {})", -r)]
    NegativeRadius {
        /// Point index.
        point: usize,
        /// Its radius.
        r: f64,
    },
    /// Two consecutive points coincide (a zero-length segment).
    #[error("point {point} repeats point {previous} at (r = {r}, h = {h}); remove one of them")]
    RepeatedPoint {
        /// Index of the repeat.
        point: usize,
        /// Index of the point it repeats.
        previous: usize,
        /// Radius.
        r: f64,
        /// Height.
        h: f64,
    },
    /// An interior point of an open profile lies on the axis: the body would pinch to a point there.
    #[error(
        "point {point} lies on the axis (r = 0) in the middle of an open profile, which pinches the \
         body to a point; only the two end points may lie on the axis: move it off the axis or split \
         the profile into two bodies"
    )]
    Pinch {
        /// Point index.
        point: usize,
    },
    /// A closed loop touches the axis in a way that cannot give a manifold solid.
    #[error(
        "point {point} of the closed loop lies on the axis; a loop may touch the axis only along one \
         straight stretch of two or more consecutive points: move it off the axis (r > 0)"
    )]
    LoopTouchesAxis {
        /// Point index.
        point: usize,
    },
    /// A profile segment lies along the axis: it encloses no area.
    #[error("the segment from point {point} to the next point lies on the axis; move one of its points off the axis")]
    SegmentOnAxis {
        /// Point index where the segment starts.
        point: usize,
    },
    /// The two ends close on the same axis point: the body would touch the axis in one point.
    #[error(
        "the ends (point {first} and point {last}) are closed at the same axis point h = {h}, so the \
         body would touch the axis in a single point; give the ends different heights or make the \
         profile a closed loop"
    )]
    EndsMeetOnAxis {
        /// First point index (0).
        first: usize,
        /// Last point index.
        last: usize,
        /// The shared height.
        h: f64,
    },
    /// The closed section (profile plus caps and axis) crosses or touches itself.
    #[error("the profile intersects itself: {first} meets {second} near (r = {r}, h = {h}); move point {point} so they no longer touch")]
    SelfIntersection {
        /// The first edge involved.
        first: SectionEdge,
        /// The second edge involved.
        second: SectionEdge,
        /// The point to blame: the start of the first edge that belongs to a point.
        point: usize,
        /// Approximate radius where they meet (for the message only).
        r: f64,
        /// Approximate height where they meet (for the message only).
        h: f64,
    },
    /// A spline between smooth points swings across (or onto) the axis.
    #[error(
        "the smooth curve from point {point} to the next point reaches r <= 0 (at h = {h}); make point \
         {point} or its neighbours sharp, or move them away from the axis"
    )]
    SplineCrossesAxis {
        /// Point index where the spline segment starts.
        point: usize,
        /// Height where it happens.
        h: f64,
    },
    /// Chord tolerance that is not a positive finite number.
    #[error("chord tolerance {value} is not a positive finite number")]
    BadTolerance {
        /// The value given.
        value: f64,
    },
    /// Too few segments around the axis.
    #[error("{segments} segment(s) around the axis is too few; use at least 3")]
    TooFewSegments {
        /// The value given.
        segments: u32,
    },
    /// The sweep is not an angle range 0 < end − start ≤ 360 degrees.
    #[error(
        "sweep [{start}°, {end}°] is not valid; it needs finite angles with 0 < end - start <= 360 \
         (e.g. [0, 90])"
    )]
    BadSweep {
        /// Start angle, degrees.
        start: f64,
        /// End angle, degrees.
        end: f64,
    },
    /// The mesh would need more vertices than 32-bit indices can address.
    #[error("the revolved mesh would need {vertices} vertices, more than 32-bit indices allow; use fewer segments or a coarser tolerance")]
    TooLarge {
        /// Vertices needed.
        vertices: u64,
    },
    /// The cap triangulation rejected a coordinate (far too small or large for exact arithmetic).
    #[error("point {point} cannot be triangulated for the sweep caps ({reason}); rescale the profile")]
    Triangulation {
        /// Section vertex's nearest profile point.
        point: usize,
        /// What the triangulator said.
        reason: String,
    },
    /// The JSON could not be parsed.
    #[error("line {line}, column {column}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// A validation error found after parsing JSON, located at its point in the source.
    #[error("line {line}, column {column}: {error}")]
    AtLine {
        /// 1-based line of the offending point.
        line: usize,
        /// 1-based column of the offending point.
        column: usize,
        /// The error itself.
        error: Box<ProfileError>,
    },
    /// No preset of that name.
    #[error("unknown preset `{name}`; valid presets: {valid}")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// Comma-separated valid names.
        valid: String,
    },
    /// The preset has no parameter of that name.
    #[error("preset `{preset}` has no parameter `{name}`; valid parameters: {valid}")]
    UnknownParam {
        /// The preset.
        preset: &'static str,
        /// The parameter asked for.
        name: String,
        /// Comma-separated valid names.
        valid: String,
    },
    /// A preset parameter (or width/height) is outside its range.
    #[error("preset `{preset}`: {name} = {value} is out of range; use a value in [{min}, {max}]")]
    ParamOutOfRange {
        /// The preset.
        preset: &'static str,
        /// The parameter.
        name: String,
        /// The value given.
        value: f64,
        /// Smallest allowed.
        min: f64,
        /// Largest allowed.
        max: f64,
    },
    /// A `key=value` parameter assignment could not be read.
    #[error("cannot read parameter `{text}`: write it as name=number, e.g. tube=0.3")]
    BadAssignment {
        /// The text given.
        text: String,
    },
}

impl ProfileError {
    /// The index of the profile point the error is about, if it is about one.
    pub fn point(&self) -> Option<usize> {
        match self {
            ProfileError::NonFinite { point, .. }
            | ProfileError::TooFar { point, .. }
            | ProfileError::NegativeRadius { point, .. }
            | ProfileError::RepeatedPoint { point, .. }
            | ProfileError::Pinch { point }
            | ProfileError::LoopTouchesAxis { point }
            | ProfileError::SegmentOnAxis { point }
            | ProfileError::SelfIntersection { point, .. }
            | ProfileError::SplineCrossesAxis { point, .. }
            | ProfileError::Triangulation { point, .. } => Some(*point),
            ProfileError::EndsMeetOnAxis { last, .. } => Some(*last),
            ProfileError::AtLine { error, .. } => error.point(),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_is_reported_through_at_line() {
        let e = ProfileError::AtLine { line: 3, column: 5, error: Box::new(ProfileError::Pinch { point: 2 }) };
        assert_eq!(e.point(), Some(2));
        let msg = e.to_string();
        assert!(msg.starts_with("line 3, column 5: point 2"), "{msg}");
    }

    #[test]
    fn negative_radius_message_suggests_mirror() {
        let msg = ProfileError::NegativeRadius { point: 4, r: -1.5 }.to_string();
        assert!(msg.contains("point 4") && msg.contains("r = 1.5"), "{msg}");
    }
}
