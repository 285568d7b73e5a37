//! Errors of the file formats: each names the file and the place in it.

use std::fmt;
use std::path::PathBuf;

use crate::mesh::MeshError;

/// Where in a file something went wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Place {
    /// Nowhere in particular (the file as a whole).
    File,
    /// A 1-based line, and a 1-based column where known (OBJ, MTL, ASCII STL, glTF JSON).
    Line {
        /// 1-based line number.
        line: usize,
        /// 1-based column number, if known.
        column: Option<usize>,
    },
    /// A byte offset from the start of the file (binary STL, GLB).
    Byte(u64),
    /// A JSON pointer-like path into a glTF document (`meshes[0].primitives[1].mode`).
    Json(String),
}

impl Place {
    /// A line without column.
    pub fn line(line: usize) -> Place {
        Place::Line { line, column: None }
    }

    /// A line and column.
    pub fn line_col(line: usize, column: usize) -> Place {
        Place::Line { line, column: Some(column) }
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::File => Ok(()),
            Place::Line { line, column: None } => write!(f, ":{line}"),
            Place::Line { line, column: Some(c) } => write!(f, ":{line}:{c}"),
            Place::Byte(b) => write!(f, ": byte {b}"),
            Place::Json(p) => write!(f, ": at {p}"),
        }
    }
}

/// A mesh file that could not be read or written.
///
/// Messages read `file:line:column: what is wrong` (or `file: byte N: ...`), in the style of a
/// compiler, so that a user can jump to the place.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file extension names no supported format.
    #[error("{}: unknown mesh format {extension:?}; supported extensions are .gltf, .glb, .obj and .stl", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// Its extension ("" when it has none).
        extension: String,
    },
    /// The operating system refused to read a file.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The operating system refused to write a file (nothing existing was changed).
    #[error("{}: cannot write: {source} (any existing file was left unchanged)", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file's content is malformed.
    #[error("{}{at}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Where in it.
        at: Place,
        /// What is wrong, and what to do where that helps.
        message: String,
    },
    /// The file is well-formed but uses something lathe does not read (points, lines, sparse data, …).
    #[error("{}{at}: unsupported: {message}", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// Where in it.
        at: Place,
        /// What is not supported.
        message: String,
    },
    /// A file that this file refers to (a glTF buffer) is missing or unreadable.
    #[error("{}{at}: referenced file {} cannot be read: {source}; keep it next to the file that refers to it", path.display(), missing.display())]
    MissingFile {
        /// The referring file.
        path: PathBuf,
        /// Where the reference is.
        at: Place,
        /// The referenced file.
        missing: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The mesh to write is structurally broken (bad index, NaN, …).
    #[error("{}: cannot write this mesh: {source}", path.display())]
    InvalidMesh {
        /// The file that was to be written.
        path: PathBuf,
        /// What is wrong with the mesh.
        source: MeshError,
    },
    /// The mesh does not fit the format (too many vertices for u32, GLB over 4 GiB, …).
    #[error("{}: {message}", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What limit was hit.
        message: String,
    },
    /// An import option is unusable.
    #[error("{}: invalid import option: {message}", path.display())]
    InvalidOption {
        /// The file being imported.
        path: PathBuf,
        /// What is wrong with the option.
        message: String,
    },
}

impl IoError {
    /// True when the user's input (a file, a mesh, an option) is at fault, false for OS or
    /// internal failures. The CLI maps the first to exit code 2, the second to exit code 1.
    pub fn is_bad_input(&self) -> bool {
        match self {
            // A path that names nothing readable is the user's mistake; a failing disk is not.
            IoError::Read { source, .. } => matches!(
                source.kind(),
                std::io::ErrorKind::NotFound | std::io::ErrorKind::IsADirectory | std::io::ErrorKind::InvalidFilename
            ),
            // Writing into a folder that does not exist or that the user may not write is the
            // user's to fix; a full or failing disk is not.
            IoError::Write { source, .. } => matches!(
                source.kind(),
                std::io::ErrorKind::NotFound
                    | std::io::ErrorKind::PermissionDenied
                    | std::io::ErrorKind::IsADirectory
                    | std::io::ErrorKind::NotADirectory
                    | std::io::ErrorKind::InvalidFilename
            ),
            IoError::UnknownFormat { .. }
            | IoError::Syntax { .. }
            | IoError::Unsupported { .. }
            | IoError::MissingFile { .. }
            | IoError::InvalidMesh { .. }
            | IoError::TooLarge { .. }
            | IoError::InvalidOption { .. } => true,
        }
    }

    /// The place in the file the error points at, if any.
    pub fn place(&self) -> Option<&Place> {
        match self {
            IoError::Syntax { at, .. } | IoError::Unsupported { at, .. } | IoError::MissingFile { at, .. } => Some(at),
            _ => None,
        }
    }
}

/// Shorthand for a [`IoError::Syntax`].
pub(crate) fn syntax(path: &std::path::Path, at: Place, message: impl Into<String>) -> IoError {
    IoError::Syntax { path: path.to_path_buf(), at, message: message.into() }
}

/// Shorthand for a [`IoError::Unsupported`].
pub(crate) fn unsupported(path: &std::path::Path, at: Place, message: impl Into<String>) -> IoError {
    IoError::Unsupported { path: path.to_path_buf(), at, message: message.into() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn syntax_error_reads_like_a_compiler_message() {
        let e = syntax(std::path::Path::new("a.obj"), Place::line_col(3, 7), "bad number \"1.x\"");
        assert_eq!(e.to_string(), "a.obj:3:7: bad number \"1.x\"");
        assert!(e.is_bad_input());
    }

    #[test]
    fn byte_offsets_are_named() {
        let e = syntax(std::path::Path::new("a.stl"), Place::Byte(84), "truncated");
        assert_eq!(e.to_string(), "a.stl: byte 84: truncated");
    }

    #[test]
    fn disk_failures_are_not_bad_input_but_wrong_paths_are() {
        let e = IoError::Write { path: "x.stl".into(), source: std::io::Error::other("disk full") };
        assert!(!e.is_bad_input());
        assert!(e.to_string().contains("left unchanged"));
        let missing_dir = IoError::Write {
            path: "no/such/dir/x.stl".into(),
            source: std::io::Error::from(std::io::ErrorKind::NotFound),
        };
        assert!(missing_dir.is_bad_input());
    }
}
