//! Why a boolean could not be computed.

use std::fmt;

use crate::mesh::MeshError;

/// Which input a message is about: `A`/`B` in a binary boolean, an index in an n-ary one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operand {
    /// The first operand of [`crate::boolean::boolean`].
    A,
    /// The second operand of [`crate::boolean::boolean`].
    B,
    /// Operand `i` (from 0) of [`crate::boolean::boolean_n`].
    Index(usize),
}

impl fmt::Display for Operand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Operand::A => write!(f, "A"),
            Operand::B => write!(f, "B"),
            Operand::Index(i) => write!(f, "#{i}"),
        }
    }
}

/// Why a boolean could not be computed. Every input problem names the operand and the first offending
/// vertex or triangle so that a user can find it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BooleanError {
    /// Broken indices, non-finite coordinates or a tag list of the wrong length.
    #[error("operand {operand} is not a usable mesh: {source}")]
    Structure {
        /// The operand.
        operand: Operand,
        /// What is broken.
        source: MeshError,
    },
    /// Some edges have only one triangle: the mesh does not enclose a volume.
    #[error("operand {operand} is open: {edges} boundary edges, first at vertex {first_vertex}")]
    Open {
        /// The operand.
        operand: Operand,
        /// Number of boundary edges.
        edges: usize,
        /// A vertex of the first boundary edge.
        first_vertex: u32,
    },
    /// Some edges have more than two triangles.
    #[error(
        "operand {operand} is not manifold: {edges} edges with more than two triangles, first at vertex {first_vertex}"
    )]
    NonManifoldEdge {
        /// The operand.
        operand: Operand,
        /// Number of such edges.
        edges: usize,
        /// A vertex of the first one.
        first_vertex: u32,
    },
    /// Some vertices join surface sheets that share no edge (bow-tie vertices).
    #[error(
        "operand {operand} is not manifold: {vertices} pinched vertices, first is vertex {first_vertex}; split them"
    )]
    NonManifoldVertex {
        /// The operand.
        operand: Operand,
        /// Number of pinched vertices.
        vertices: usize,
        /// The first one.
        first_vertex: u32,
    },
    /// Neighbouring triangles disagree on orientation.
    #[error("operand {operand} is inconsistently oriented: {edges} edges run the same way in both triangles, first at vertex {first_vertex}")]
    Misoriented {
        /// The operand.
        operand: Operand,
        /// Number of such edges.
        edges: usize,
        /// A vertex of the first one.
        first_vertex: u32,
    },
    /// The mesh is closed and oriented but its normals point inwards.
    #[error("operand {operand} is inside out (volume {volume}); flip its triangles")]
    InsideOut {
        /// The operand.
        operand: Operand,
        /// Its (negative) signed volume.
        volume: f64,
    },
    /// Triangles with a repeated vertex or three exactly collinear corners.
    #[error("operand {operand} has {triangles} degenerate (zero-area) triangles, first is triangle {first_triangle}")]
    Degenerate {
        /// The operand.
        operand: Operand,
        /// Number of degenerate triangles.
        triangles: usize,
        /// The first one.
        first_triangle: usize,
    },
    /// Two triangles of one operand cross each other, so it does not bound a solid. Checked when the
    /// kernel cannot produce a solid result (a self-intersecting input is the usual cause).
    #[error("operand {operand} intersects itself: triangles {first} and {second} cross; repair it first")]
    SelfIntersecting {
        /// The operand.
        operand: Operand,
        /// One triangle of the first crossing pair.
        first: usize,
        /// The other one.
        second: usize,
    },
    /// A coordinate beyond ±1e100: exact predicates still work, but new points' coordinates overflow.
    #[error("operand {operand} has vertex {vertex} beyond ±1e100; scale the model down")]
    OutOfRange {
        /// The operand.
        operand: Operand,
        /// The vertex.
        vertex: usize,
    },
    /// A non-zero coordinate so near zero (below 2⁻³⁰⁶, about 7.7e-93) that its last bits are finer than
    /// the exact predicates can take ([`crate::geom::EXACT_GRID`]: their products would underflow).
    #[error(
        "operand {operand} has vertex {vertex} with coordinate {value:e}, too near zero for exact arithmetic (non-zero coordinates must be at least about 7.7e-93 in magnitude, or multiples of 2^-358); set it to 0 or scale the model up"
    )]
    TooFine {
        /// The operand.
        operand: Operand,
        /// The vertex.
        vertex: usize,
        /// The coordinate.
        value: f64,
    },
    /// The operands cut one another into more sub-triangles on one side than the kernel's tables
    /// index (far beyond what fits in memory for most machines).
    #[error("the operands cut into {sub_triangles} sub-triangles on one side, beyond the limit of {limit}; use fewer segments")]
    TooLarge {
        /// Sub-triangles of the larger side.
        sub_triangles: usize,
        /// The most the kernel takes.
        limit: usize,
    },
    /// The caller asked the computation to stop (through the flag given to
    /// [`crate::boolean::boolean_n_cancellable`]); there is no result.
    #[error("the boolean was cancelled")]
    Cancelled,
    /// The kernel could not finish; this is a bug in lathe, never expected, reported instead of a panic.
    #[error("internal boolean failure ({0}); please report it with the input meshes")]
    Internal(String),
}

impl BooleanError {
    /// True when the operands are to blame (and the user can fix them); false for an internal
    /// failure of the kernel or a cancel. The CLI maps the first to exit code 2, the second to 1.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, BooleanError::Internal(_) | BooleanError::Cancelled)
    }
}
