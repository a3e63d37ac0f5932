//! Command-line interface: argument parsing and one file per subcommand, thin over the library.

mod accuracy;
mod bench;
mod case;
mod check;
mod converge;
mod export;
mod filter;
mod fit;
mod plan;
mod plot;
mod predict;
mod refine;
mod report;
mod run;
mod scenes;
mod slurm;
mod stability;
mod status;
mod verify;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "ibsweep",
    version,
    about = "Campaigns of 2D immersed-boundary simulations of filaments, membranes and walls \
             in channel flow",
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
    /// Run (or resume) a campaign from a sweep file (exit 0 only when every case is done; 5:
    /// cases still running in another process).
    Run(run::Args),
    /// Show what a sweep expands to, which cases are done, and a cost estimate.
    Plan(plan::Args),
    /// Counts by state, failures with reasons, and time estimates of a campaign folder.
    Status(status::Args),
    /// Write a campaign's merged summary as Parquet or CSV.
    Export(export::Args),
    /// Figures from a summary table (regime map, response surface) or a case's time series.
    Plot(plot::Args),
    /// One self-contained HTML page for a campaign (figures embedded), e.g. to mail.
    Report(report::Args),
    /// Map stable/unstable over dt × Ks (× Kb, scheme) for a scene.
    Stability(stability::Args),
    /// Error against CPU seconds over grids × dt × schemes, against a refined reference.
    Accuracy(accuracy::Args),
    /// Time the fluid step on a ladder of grids (single thread).
    Bench(bench::Args),
    /// Train and cross-validate a surrogate network (and baselines) on columns of a table.
    Fit(fit::Args),
    /// Evaluate a saved surrogate model at given inputs or for every row of a table.
    Predict(predict::Args),
    /// Propose new cases where a campaign's target changes or its surrogates disagree, as a
    /// sweep with `[[cases]]`; with --rounds, alternate proposing and running.
    Refine(refine::Args),
    /// Write (and with --submit, submit) SLURM job-array scripts that run a campaign in shards.
    Slurm(slurm::Args),
    /// Run a spanning subset of a campaign on a resolution ladder and report how every
    /// observable changes with h (long table, notes, one chart per observable).
    Converge(converge::Args),
    /// Merge every shard's finished cases into DIR/summary.parquet (the SLURM aggregation job).
    Merge(slurm::MergeArgs),
}

/// Cores on this machine (1 if unknown): the default of every `--jobs`.
fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Verify(a) => verify::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Stability(a) => stability::run(a),
        Command::Accuracy(a) => accuracy::run(a),
        Command::Scenes(a) => scenes::run(a),
        Command::Case(a) => case::run(a),
        Command::Run(a) => run::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Status(a) => status::run(a),
        Command::Export(a) => export::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Report(a) => report::run(a),
        Command::Fit(a) => fit::run(a),
        Command::Predict(a) => predict::run(a),
        Command::Refine(a) => refine::run(a),
        Command::Slurm(a) => slurm::run(a),
        Command::Merge(a) => slurm::merge(a),
        Command::Converge(a) => converge::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            crate::note!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// Wall-clock interval between checkpoints: `--checkpoint-seconds` if given, else the
/// IBSWEEP_CHECKPOINT_SECONDS environment variable (which job scripts inherit), else 10 s.
pub(crate) fn checkpoint_every(given: Option<f64>) -> anyhow::Result<std::time::Duration> {
    let seconds = match given {
        Some(s) => s,
        None => check::env("IBSWEEP_CHECKPOINT_SECONDS", check::seconds)?.unwrap_or(10.0),
    };
    Ok(std::time::Duration::from_secs_f64(seconds))
}

/// A stop flag set by the first Ctrl-C (running cases then write a checkpoint and stop); a
/// second Ctrl-C exits at once with 130.
pub(crate) fn stop_on_ctrl_c() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let stop = std::sync::Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        crate::note!(
            "\nstopping: running cases write a checkpoint first (Ctrl-C again to quit at once)"
        );
    });
    stop
}
