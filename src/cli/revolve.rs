//! `lathe revolve (--preset NAME [--width W] [--height H] [--param K=V]... | --profile FILE.json)
//! [--segments N] [--sweep START:END] -o OUT`.

use std::path::PathBuf;

use lathe::profile::{preset, PresetParams, Profile};
use lathe::RevolveOptions;

use super::{write_output, CliError, CliResult, OutArgs};

/// Arguments of `lathe revolve`.
#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["preset", "profile"])))]
pub struct Args {
    /// A preset name (see `lathe presets`).
    #[arg(long)]
    pub preset: Option<String>,
    /// A profile file (JSON: {"points": [{"r":0,"h":0}, ...], "closed": false}).
    #[arg(long, value_name = "FILE.json")]
    pub profile: Option<PathBuf>,
    /// Preset width (diameter).
    #[arg(long, requires = "preset")]
    pub width: Option<f64>,
    /// Preset height.
    #[arg(long, requires = "preset")]
    pub height: Option<f64>,
    /// A preset parameter as NAME=VALUE (repeatable; see `lathe presets`).
    #[arg(long = "param", value_name = "NAME=VALUE", requires = "preset")]
    pub params: Vec<String>,
    /// Segments over the swept angle (≥ 3).
    #[arg(long, default_value_t = 64)]
    pub segments: u32,
    /// Partial sweep in degrees, START:END with 0 < END − START ≤ 360.
    #[arg(long, value_name = "START:END", value_parser = parse_sweep, allow_hyphen_values = true)]
    pub sweep: Option<(f64, f64)>,
    /// Chord tolerance for smooth profile runs (default: 1/1000 of the profile size).
    #[arg(long)]
    pub tolerance: Option<f64>,
    #[command(flatten)]
    pub out: OutArgs,
}

fn parse_sweep(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("'{s}' is not START:END in degrees, e.g. 0:90");
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    Ok((a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?))
}

/// Runs `lathe revolve`.
pub fn run(args: Args) -> CliResult {
    let profile = match (&args.preset, &args.profile) {
        (Some(name), _) => {
            let mut params = PresetParams { width: args.width, height: args.height, ..PresetParams::default() };
            for p in &args.params {
                params.assign(p)?;
            }
            preset(name, &params)?
        }
        (None, Some(path)) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| CliError::BadInput(format!("{}: cannot read the profile: {e}", path.display())))?;
            Profile::from_json_str(&text).map_err(|e| CliError::BadInput(format!("{}: {e}", path.display())))?
        }
        (None, None) => return Err(CliError::BadInput("give --preset NAME or --profile FILE.json".into())),
    };
    let options =
        RevolveOptions { segments: args.segments, sweep: args.sweep, tolerance: args.tolerance, ..Default::default() };
    let mesh = lathe::revolve(&profile, &options)?;
    let written = write_output(&mesh, &args.out)?;
    println!("revolved {} triangles, volume {}", mesh.triangle_count(), mesh.volume());
    for p in written {
        println!("wrote {}", p.display());
    }
    Ok(())
}
