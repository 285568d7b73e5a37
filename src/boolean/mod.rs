//! The exact boolean kernel (CTIN).
//!
//! OWNER: kernel helper — fill in.

use crate::mesh::Mesh;

/// A regularized set operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Op {
    /// A ∪ B.
    Union,
    /// A ∩ B.
    Intersection,
    /// A − B.
    Difference,
}

/// Why a boolean could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BooleanError {
    /// Placeholder until the kernel is written.
    #[error("the boolean kernel is not built yet")]
    NotBuilt,
}

/// `a op b`.
pub fn boolean(a: &Mesh, b: &Mesh, op: Op) -> Result<Mesh, BooleanError> {
    let _ = (a, b, op);
    Err(BooleanError::NotBuilt)
}

/// Left fold of `op` over `operands` (difference: the first minus all others).
pub fn boolean_n(operands: &[Mesh], op: Op) -> Result<Mesh, BooleanError> {
    let _ = (operands, op);
    Err(BooleanError::NotBuilt)
}
