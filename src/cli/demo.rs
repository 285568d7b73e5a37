//! `lathe demo [--out DIR]`: builds the demo composition and writes it out.

use std::path::PathBuf;

use super::CliResult;

/// Arguments of `lathe demo`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "lathe-demo")]
    pub out: PathBuf,
}

/// Runs `lathe demo`.
pub fn run(args: Args) -> CliResult {
    let _ = args;
    Err(super::CliError::Internal("demo: waiting for the scene".into()))
}
