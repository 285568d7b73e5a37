//! Exact geometric predicates and small math on `glam::DVec3`.
//!
//! Every topological decision in lathe goes through [`orient2d`] or [`orient3d`]: they return the exact
//! sign of a determinant of f64 inputs (Shewchuk's adaptive predicates, via the `robust` crate, the same
//! that spade uses). There are no epsilons here.

mod aabb;
mod predicates;

pub use aabb::Aabb;
pub use predicates::{
    collinear3d, on_exact_grid, onto_exact_grid, orient2d, orient3d, orient3d_fast, orient3d_filtered, Sign,
    EXACT_GRID, EXACT_GRID_FREE, UNDERFLOW_FLOOR,
};
