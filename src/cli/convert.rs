//! `lathe convert IN OUT`: read one mesh format, write another.

use std::path::PathBuf;

use super::{read_input, write_output, CliResult, OutArgs};

/// Arguments of `lathe convert`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Input mesh file.
    pub input: PathBuf,
    /// Output mesh file; format from the extension.
    pub output: PathBuf,
    /// Merge vertices closer than EPS on import.
    #[arg(long, value_name = "EPS")]
    pub weld: Option<f64>,
    /// Write STL as ASCII.
    #[arg(long)]
    pub ascii: bool,
}

/// Runs `lathe convert`.
pub fn run(args: Args) -> CliResult {
    let mesh = read_input(&args.input, args.weld)?;
    let out = OutArgs { out: args.output, ascii: args.ascii };
    for p in write_output(&mesh, &out)? {
        println!("wrote {}", p.display());
    }
    Ok(())
}
