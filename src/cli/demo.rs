//! `lathe demo [--out DIR]`: the embedded demo scene — a goblet, a chess pawn and a clipped
//! difference — evaluated, rendered and exported.

use std::path::{Path, PathBuf};

use lathe::render::{render_scene, Settings};
use lathe::scene::demo_scene;

use super::{info, scene_input, write_output, CliError, CliResult, OutArgs};

/// Arguments of `lathe demo`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output directory (created if missing).
    #[arg(long, default_value = "lathe-demo")]
    pub out: PathBuf,
    /// Image size as WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = super::render::parse_size)]
    pub size: (u32, u32),
}

/// Runs `lathe demo`.
pub fn run(args: Args) -> CliResult {
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::BadInput(format!("{}: cannot create the output directory: {e}", args.out.display())))?;
    let scene = demo_scene().map_err(|e| CliError::Internal(format!("the embedded demo scene: {e}")))?;
    let e = scene_input::evaluate(scene, Path::new("."), Path::new("<demo scene>"))?;
    let png = args.out.join("demo.png");
    let settings = Settings::sized(args.size.0, args.size.1);
    let frame =
        render_scene(&e.scene, &e.evaluation, None, &settings).map_err(|err| CliError::Internal(err.to_string()))?;
    frame.write_png(&png).map_err(|err| CliError::Internal(err.to_string()))?;
    println!("wrote {}", png.display());
    for name in ["demo.glb", "demo.obj"] {
        let out = OutArgs { out: args.out.join(name), ascii: false };
        for p in write_output(&e.evaluation.merged, &out)? {
            println!("wrote {}", p.display());
        }
    }
    println!(
        "evaluated {} nodes in {:.1} ms; rendered in {:.1} ms",
        e.evaluation.stats.evaluated.len(),
        e.eval_ms,
        frame.stats.frame_ms
    );
    for n in &e.evaluation.nodes {
        let v = n.mesh.validity();
        println!(
            "{:<12} {:>7} triangles  closed {}  manifold {}  volume {:.6}  genus {}",
            n.name,
            v.triangles,
            v.closed(),
            v.manifold(),
            v.volume,
            v.genus.map_or("-".into(), |g| g.to_string())
        );
    }
    println!("whole scene:");
    print!("{}", info::report_text(&e.evaluation.merged.validity()));
    Ok(())
}
