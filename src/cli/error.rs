//! The CLI's error: one line for the user and an exit code.

use std::fmt;

/// A failed command: bad input (exit 2) or an internal failure (exit 1).
#[derive(Debug)]
pub enum CliError {
    /// The user's input is wrong (a file, a parameter); the message says where and what to do.
    BadInput(String),
    /// Something failed that is not the user's doing (disk full, a bug).
    Internal(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::BadInput(_) => 2,
            CliError::Internal(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::BadInput(m) | CliError::Internal(m) => f.write_str(m),
        }
    }
}

impl From<lathe::io::IoError> for CliError {
    fn from(e: lathe::io::IoError) -> Self {
        if e.is_bad_input() {
            CliError::BadInput(e.to_string())
        } else {
            CliError::Internal(e.to_string())
        }
    }
}

impl From<lathe::ProfileError> for CliError {
    fn from(e: lathe::ProfileError) -> Self {
        CliError::BadInput(e.to_string())
    }
}

impl From<lathe::BooleanError> for CliError {
    fn from(e: lathe::BooleanError) -> Self {
        if e.is_bad_input() {
            CliError::BadInput(e.to_string())
        } else {
            CliError::Internal(e.to_string())
        }
    }
}

/// Shorthand for command results.
pub type CliResult<T = ()> = Result<T, CliError>;
