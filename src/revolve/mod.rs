//! Revolving a profile around the +Y axis into a closed triangle mesh.
//!
//! OWNER: profile/revolve helper — fill in.

use crate::mesh::{Mesh, SourceTag};
use crate::profile::{Profile, ProfileError};

/// How to revolve.
#[derive(Clone, Debug, PartialEq)]
pub struct RevolveOptions {
    /// Segments over the swept angle (≥ 3).
    pub segments: u32,
    /// Sweep in degrees `(start, end)`; `None` is a full turn.
    pub sweep: Option<(f64, f64)>,
    /// Tag for every triangle.
    pub tag: SourceTag,
}

impl Default for RevolveOptions {
    fn default() -> Self {
        RevolveOptions { segments: 64, sweep: None, tag: SourceTag(0) }
    }
}

/// Revolves `profile` into a closed, outward, edge-manifold mesh.
pub fn revolve(profile: &Profile, options: &RevolveOptions) -> Result<Mesh, ProfileError> {
    let _ = (profile, options);
    Err(ProfileError::NotBuilt)
}
