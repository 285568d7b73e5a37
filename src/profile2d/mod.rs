//! 2D profile compositions: regions of the (r, h) half-plane built from rectangles, circles,
//! ellipses, polygons and profiles by union, intersection and difference, then revolved.
//!
//! The 2D booleans run on `i_overlay`'s **integer** engine, so every decision is exact on a grid:
//! the inputs are snapped once to multiples of 2^-k, with k chosen so that the largest coordinate
//! uses 50 bits ([`Grid`]). The grid origin is the axis itself, so r = 0 stays exactly 0 and a
//! region touching the axis still touches it after the overlay. Circles and ellipses are inscribed
//! regular polygons with `segments` sides.
//!
//! The composition is cut to the half-plane r ≥ 0 before revolving: a circle centred on the axis
//! gives the half-disc, which revolves into the sphere the user meant.
//!
//! Each resulting region (an outer contour with holes) becomes closed-loop [`Profile`](crate::profile::Profile)s: the outer
//! contour is revolved (a loop running along the axis over one stretch is a solid body), each hole
//! is revolved and subtracted. For a full turn a hole's solid lies strictly inside the outer one,
//! so the difference is exactly the outer mesh plus the flipped hole mesh; for a partial sweep the
//! end caps overlap and the kernel computes the difference.

mod overlay;
mod shape;

pub use overlay::{regions, Grid, Region};
pub use shape::{CircleSegments, Positive, Shape2d};

use crate::boolean::{boolean, BooleanError, Op};
use crate::mesh::Mesh;
use crate::profile::ProfileError;
use crate::revolve::{revolve, RevolveOptions};

/// Why a composition could not be built or revolved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Profile2dError {
    /// A coordinate is too large (or not finite) for the exact 2D overlay.
    #[error(
        "coordinate {value} is out of range for profile compositions (|x| must be below 1e15); scale the profile down"
    )]
    OutOfRange {
        /// The offending value.
        value: f64,
    },
    /// A polygon with fewer than three points.
    #[error("a polygon needs at least 3 points, found {found}; add points")]
    TooFewPoints {
        /// Points given.
        found: usize,
    },
    /// A profile used as an operand is invalid.
    #[error("a profile operand is invalid: {0}")]
    Operand(ProfileError),
    /// The composition covers no area in r ≥ 0.
    #[error("the profile composition is empty in the half-plane r >= 0 (nothing to revolve); check the operands and the difference order")]
    Empty,
    /// A contour of the result cannot be revolved.
    #[error("region {region}, {contour}: {source}")]
    Contour {
        /// Region index.
        region: usize,
        /// "outer contour" or "hole k".
        contour: String,
        /// What revolve said.
        source: ProfileError,
    },
    /// Subtracting a hole over a partial sweep failed in the kernel.
    #[error("region {region}: subtracting its holes failed: {source}")]
    Hole {
        /// Region index.
        region: usize,
        /// What the kernel said.
        source: BooleanError,
    },
}

/// Revolves the region `shape` with `options` (segments, sweep, tag) into one mesh.
pub fn revolve_composition(shape: &Shape2d, options: &RevolveOptions) -> Result<Mesh, Profile2dError> {
    let regions = regions(shape)?;
    if regions.is_empty() {
        return Err(Profile2dError::Empty);
    }
    let mut out = Mesh::new();
    for (k, region) in regions.iter().enumerate() {
        let contour_err = |contour: String| move |source| Profile2dError::Contour { region: k, contour, source };
        let mut body = revolve(&region.outer, options).map_err(contour_err("outer contour".into()))?;
        for (j, hole) in region.holes.iter().enumerate() {
            let hole_mesh = revolve(hole, options).map_err(contour_err(format!("hole {j}")))?;
            body = if options.sweep.is_none() {
                // The hole's solid is strictly inside the outer solid: the difference is exact by
                // concatenation, no kernel needed.
                let mut m = body;
                m.append(&hole_mesh.flipped());
                m
            } else {
                boolean(&body, &hole_mesh, Op::Difference)
                    .map_err(|source| Profile2dError::Hole { region: k, source })?
            };
        }
        // Distinct regions are disjoint, so their solids are too: concatenation is their union.
        out.append(&body);
    }
    Ok(out)
}
