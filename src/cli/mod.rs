//! The `lathe` command line: argument parsing and dispatch. Each command lives in its own file and
//! returns a [`CliResult`]; this file turns errors into one line on stderr and an exit code
//! (2 for bad input, 1 for internal failures) and keeps panics from reaching the user as backtraces.

mod bench;
mod bench_booleans;
mod bench_edit;
mod bench_render;
mod boolean;
mod build;
mod convert;
mod demo;
mod error;
mod info;
mod presets;
mod render;
mod revolve;
mod scene_input;

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

pub use error::{CliError, CliResult};

/// lathe — bodies of revolution, exact mesh booleans, glTF/OBJ/STL.
#[derive(Parser, Debug)]
#[command(name = "lathe", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Revolve a preset or a profile file into a mesh file (.glb .gltf .obj .stl).
    Revolve(revolve::Args),
    /// Print a mesh file's validity report: triangles, closed, manifold, volume, genus, ...
    Info(info::Args),
    /// Convert a mesh file from one format to another (by extension).
    Convert(convert::Args),
    /// List the presets and their parameters.
    Presets,
    /// Boolean of two mesh files: union, intersection or difference.
    Bool(boolean::Args),
    /// Benchmarks (printed, with ratios against peers where a peer runs).
    Bench(bench::Args),
    /// Evaluate a scene file's CSG tree and export the result.
    Build(build::Args),
    /// Render a scene file to PNG with the software renderer.
    Render(render::Args),
    /// The embedded demo scene: write demo.png, demo.glb and demo.obj and print the validity report.
    Demo(demo::Args),
}

/// The three boolean operations as command-line values.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum OpArg {
    /// A ∪ B.
    Union,
    /// A ∩ B.
    Intersection,
    /// A − B.
    Difference,
}

impl From<OpArg> for lathe::Op {
    fn from(op: OpArg) -> Self {
        match op {
            OpArg::Union => lathe::Op::Union,
            OpArg::Intersection => lathe::Op::Intersection,
            OpArg::Difference => lathe::Op::Difference,
        }
    }
}

/// An output path, shared by the commands that write a mesh.
#[derive(clap::Args, Debug)]
pub struct OutArgs {
    /// Output file; the format follows from the extension (.glb .gltf .obj .stl).
    #[arg(short, long)]
    pub out: PathBuf,
    /// Write STL as ASCII instead of binary.
    #[arg(long)]
    pub ascii: bool,
}

/// Runs the CLI and returns the process exit code.
pub fn run() -> i32 {
    // A panic is a bug; the user still gets one line and exit code 1, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let place = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        eprintln!("lathe: internal error{place}: {msg} (please report this)");
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = std::panic::catch_unwind(|| dispatch(cli.command));
    match result {
        Ok(Ok(())) => 0,
        Ok(Err(e)) => {
            eprintln!("lathe: {e}");
            e.exit_code()
        }
        Err(_) => 1,
    }
}

fn dispatch(command: Command) -> CliResult {
    match command {
        Command::Revolve(a) => revolve::run(a),
        Command::Info(a) => info::run(a),
        Command::Convert(a) => convert::run(a),
        Command::Presets => presets::run(),
        Command::Bool(a) => boolean::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Build(a) => build::run(a),
        Command::Render(a) => render::run(a),
        Command::Demo(a) => demo::run(a),
    }
}

/// Writes `mesh` to `out`, printing what was written.
pub fn write_output(mesh: &lathe::Mesh, out: &OutArgs) -> CliResult<Vec<PathBuf>> {
    let options = lathe::io::ExportOptions { stl_ascii: out.ascii };
    let written = lathe::io::write_mesh(&out.out, mesh, &options)?;
    Ok(written)
}

/// Reads a mesh file with the given weld tolerance, passing import warnings to stderr.
pub fn read_input(path: &std::path::Path, weld: Option<f64>) -> CliResult<lathe::Mesh> {
    let options = lathe::io::ImportOptions { weld };
    let imported = lathe::io::read_mesh(path, &options)?;
    for w in &imported.warnings {
        eprintln!("lathe: warning: {}: {w}", path.display());
    }
    Ok(imported.mesh)
}
