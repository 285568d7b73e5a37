//! `lathe presets`: every preset with its size defaults and parameters.

use super::CliResult;

/// Runs `lathe presets`.
pub fn run() -> CliResult {
    for p in lathe::profile::presets() {
        println!("{} — {}", p.name, p.doc);
        println!("    --width  default {}", p.default_width);
        println!("    --height default {}", p.default_height);
        for param in p.params {
            println!(
                "    --param {}=V  default {}, range [{}, {}]: {}",
                param.name, param.default, param.min, param.max, param.doc
            );
        }
    }
    Ok(())
}
