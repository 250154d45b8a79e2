//! grit: coupled thermo-mechanical discrete element solver (command line).

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = grit::cli::Cli::parse();
    match grit::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // `grit check scene.toml | head`: the reader has what it wanted
        Err(error) if grit::cli::stdout::is_closed(&error) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("grit: {error:#}");
            grit::cli::exit_code(&error)
        }
    }
}
