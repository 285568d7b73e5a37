//! `lathe build SCENE -o OUT`: evaluate a scene's CSG tree and export the result.

use std::path::PathBuf;

use super::{info, scene_input, write_output, CliResult, OutArgs};

/// Arguments of `lathe build`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene file (JSON).
    pub scene: PathBuf,
    #[command(flatten)]
    pub out: OutArgs,
}

/// Runs `lathe build`.
pub fn run(args: Args) -> CliResult {
    let e = scene_input::load(&args.scene)?;
    let mesh = &e.evaluation.merged;
    for p in write_output(mesh, &args.out)? {
        println!("wrote {}", p.display());
    }
    println!("evaluated {} nodes in {:.1} ms", e.evaluation.stats.evaluated.len(), e.eval_ms);
    print!("{}", info::report_text(&mesh.validity()));
    Ok(())
}
