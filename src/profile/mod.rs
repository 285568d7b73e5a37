//! Profiles (generatrices) in the (r, h) half-plane, r ≥ 0, and the named presets.
//!
//! OWNER: profile/revolve helper — fill in. Public API below is the contract other modules use.

use serde::{Deserialize, Serialize};

/// One profile point: radius `r` ≥ 0, height `h`, and whether the curve is smooth through it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProfilePoint {
    /// Distance from the axis, ≥ 0.
    pub r: f64,
    /// Height along the axis (+Y).
    pub h: f64,
    /// Smooth points are interpolated by a spline; sharp points are corners.
    #[serde(default)]
    pub smooth: bool,
}

/// A generatrix: an open polyline (ends on the axis → a solid; ends off the axis → closed by flat
/// caps) or a closed loop off the axis (ring, torus).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// The points in order.
    pub points: Vec<ProfilePoint>,
    /// True for a closed loop.
    #[serde(default)]
    pub closed: bool,
}

/// What is wrong with a profile or revolve parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// Placeholder until the profile module is written.
    #[error("profile support is not built yet")]
    NotBuilt,
}
