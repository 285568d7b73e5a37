//! `lathe bool A B --op OP -o OUT [--json]`.

use std::path::PathBuf;
use std::time::Instant;

use super::{read_input, write_output, CliError, CliResult, OpArg, OutArgs};

/// Arguments of `lathe bool`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// First operand (mesh file).
    pub a: PathBuf,
    /// Second operand (mesh file).
    pub b: PathBuf,
    /// The operation.
    #[arg(long, value_enum)]
    pub op: OpArg,
    #[command(flatten)]
    pub out: OutArgs,
    /// Print one JSON object: op, triangles_in, triangles_out, boolean_ms, volume, ...
    #[arg(long)]
    pub json: bool,
    /// Merge vertices closer than EPS on import.
    #[arg(long, value_name = "EPS")]
    pub weld: Option<f64>,
}

/// Runs `lathe bool`.
pub fn run(args: Args) -> CliResult {
    let a = read_input(&args.a, args.weld)?;
    let b = read_input(&args.b, args.weld)?;
    let start = Instant::now();
    let result = lathe::boolean(&a, &b, args.op.into()).map_err(|e| {
        let e = CliError::from(e);
        match e {
            CliError::BadInput(m) => {
                CliError::BadInput(format!("{m} (A = {}, B = {})", args.a.display(), args.b.display()))
            }
            other => other,
        }
    })?;
    let boolean_ms = start.elapsed().as_secs_f64() * 1e3;
    let written = write_output(&result, &args.out)?;
    let v = result.validity();
    if args.json {
        let op = format!("{:?}", args.op).to_lowercase();
        let mut j = serde_json::json!({
            "op": op,
            "triangles_in": a.triangle_count() + b.triangle_count(),
            "triangles_out": result.triangle_count(),
            "boolean_ms": boolean_ms,
            "volume": v.volume,
            "area": v.area,
            "genus": v.genus,
            "closed": v.closed(),
            "manifold": v.manifold(),
            "oriented": v.oriented(),
        });
        j["written"] = written.iter().map(|p| p.display().to_string()).collect();
        println!("{j}");
    } else {
        println!(
            "{:?}: {} + {} triangles -> {} triangles in {:.1} ms, volume {}",
            args.op,
            a.triangle_count(),
            b.triangle_count(),
            result.triangle_count(),
            boolean_ms,
            v.volume
        );
        for p in written {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}
