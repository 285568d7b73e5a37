//! CLI entry point. OWNER: cli helper — fill in.

/// Runs the CLI and returns the process exit code.
pub fn run() -> i32 {
    eprintln!("lathe: not built yet");
    1
}
