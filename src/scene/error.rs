//! Errors of the scene layer: every message says where (JSON path and line, or node path) and
//! what to do.

use std::path::PathBuf;

use crate::boolean::BooleanError;
use crate::profile::ProfileError;
use crate::profile2d::Profile2dError;

/// What went wrong loading, saving or evaluating a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file is not valid JSON, or a value has the wrong type, an unknown field, or is out of
    /// range (negative size, segments < 3, …).
    #[error("line {line}, column {column}, at `{path}`: {message}")]
    Invalid {
        /// JSON path of the offending value, e.g. `nodes[2].composite.children[0].body.segments`.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong and what was expected.
        message: String,
    },
    /// An import names a file that does not exist.
    #[error(
        "line {line}, at `{path}`: mesh file {} not found (looked for {}); import paths are relative to the scene file's directory",
        file.display(),
        resolved.display()
    )]
    MissingImport {
        /// JSON path of the `path` field.
        path: String,
        /// 1-based line.
        line: usize,
        /// The path as written.
        file: PathBuf,
        /// Where it was looked for.
        resolved: PathBuf,
    },
    /// A camera or the light cannot be used.
    #[error("line {line}, at `{path}`: {message}")]
    View {
        /// JSON path of the camera or light.
        path: String,
        /// 1-based line.
        line: usize,
        /// What to fix.
        message: String,
    },
    /// `active_camera` names no camera in `cameras`.
    #[error("line {line}, at `active_camera`: no camera named {name:?}; defined cameras: {known}")]
    UnknownCamera {
        /// The name given.
        name: String,
        /// 1-based line.
        line: usize,
        /// The defined camera names, comma-separated (or "none").
        known: String,
    },
    /// The scene file could not be read.
    #[error("cannot read scene file {}: {source}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The scene file could not be written; the previous file, if any, is unchanged.
    #[error("cannot save scene to {}: {source}; the previous file is unchanged", file.display())]
    Write {
        /// The file.
        file: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A node could not be evaluated.
    #[error("node {node}: {source}")]
    Eval {
        /// The node's path, e.g. `nodes[1].composite.children[0] "bowl"`.
        node: String,
        /// Why (boxed: some causes carry whole file errors).
        source: Box<EvalError>,
    },
    /// The evaluation was cancelled through its `EvalControl` before it finished.
    #[error("evaluation cancelled")]
    Cancelled,
}

/// Why one node's geometry could not be built.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The profile or preset is invalid.
    #[error("{0}")]
    Profile(#[from] ProfileError),
    /// The 2D composition is invalid.
    #[error("{0}")]
    Composition(#[from] Profile2dError),
    /// The kernel failed on a composite or a clip.
    #[error("{0}")]
    Boolean(#[from] BooleanError),
    /// The imported file could not be read.
    #[error("{0}")]
    Import(#[from] crate::io::IoError),
    /// The imported file changed or vanished since loading.
    #[error("cannot read {}: {source}", file.display())]
    ImportFile {
        /// The resolved file.
        file: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}
