//! The light. OWNER: render helper — fill in.

/// A light.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Light {}
