//! The `lathe` command-line tool.

fn main() {
    std::process::exit(lathe_cli::run());
}

#[path = "cli/mod.rs"]
mod lathe_cli;
