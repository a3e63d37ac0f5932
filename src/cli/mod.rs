//! Command-line interface: argument parsing and one file per subcommand, thin over the library.

mod bench;
mod case;
mod scenes;
mod verify;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "ibsweep",
    version,
    about = "Campaigns of 2D immersed-boundary simulations of filaments, membranes and walls in channel flow",
    long_about = "ibsweep runs, resumes and analyses campaigns of 2D immersed-boundary \
simulations (Kanchan 2020's scenes: tethered and free filaments, diatom chains, membranes, \
wavy channels) and checks its own solver against exact solutions (`ibsweep verify`)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the verification suite: one line per check, non-zero exit if any fails.
    Verify(verify::Args),
    /// List the scenes, or show one scene's parameters and defaults.
    Scenes(scenes::Args),
    /// Run one case of a scene into a folder (time series, summary, evolution figure).
    Case(case::Args),
    /// Time the fluid step on a ladder of grids (single thread).
    Bench(bench::Args),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Verify(a) => verify::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Scenes(a) => scenes::run(a),
        Command::Case(a) => case::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
