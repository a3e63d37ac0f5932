//! `ibsweep converge`: a spanning subset of a campaign on a resolution ladder, and the table,
//! notes and charts of how its observables change with h.

use crate::campaign::converge::{chosen_cases, level_dir, parse_ladder, run_ladder, write_outputs};
use crate::campaign::runner::RunConfig;
use crate::campaign::sweep::Sweep;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Sweep file of the campaign (e.g. sweeps/two_filaments.toml).
    pub sweep: PathBuf,
    /// Grids, coarse to fine, e.g. 128x32,256x64,512x128.
    #[arg(long)]
    pub ladder: String,
    /// Cases of the campaign to run (chosen to span every axis, corners first).
    #[arg(long, default_value_t = 6, value_parser = super::check::count)]
    pub subset: usize,
    /// Folder (one campaign folder per level inside; an existing one is resumed).
    #[arg(long)]
    pub out: PathBuf,
    /// Cases run at once (default: all cores).
    #[arg(long, value_parser = super::check::jobs)]
    pub jobs: Option<usize>,
    /// Retries of an unstable case, each with half the previous dt.
    #[arg(long, default_value_t = 2, value_parser = super::check::retries)]
    pub max_retries: u32,
    /// Skip the per-case evolution PNGs.
    #[arg(long)]
    pub no_figures: bool,
    /// Keep the cases of the level folders computed by different code (another code hash)
    /// instead of recomputing them, e.g. to redo the tables after an update of ibsweep.
    #[arg(long)]
    pub reuse_stale: bool,
    /// Override a parameter in every case before the ladder scales it, e.g. --set
    /// scheme=implicit_cn (repeatable; as in `run`). nx and ny belong to the ladder; N and dt
    /// set here are the base the ladder scales with h (with kernel=gaussian, N stays: σ and
    /// the points are the body's, so only the grid and dt are refined).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    #[command(flatten)]
    pub limits: super::check::Limits,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut sweep = Sweep::load(&args.sweep)?;
    sweep.apply_sets(&args.sets)?;
    args.limits.check(&sweep)?;
    let levels = parse_ladder(&args.ladder)?;
    let stop = super::stop_on_ctrl_c();
    let cfg = RunConfig {
        jobs: args.jobs.unwrap_or_else(super::cores),
        checkpoint_every: super::checkpoint_every(None)?,
        max_retries: args.max_retries,
        shard: None,
        figures: !args.no_figures,
        reuse_stale: args.reuse_stale,
        progress_every: 30.0,
        serial_cases: false,
    };
    let cases = chosen_cases(&sweep, args.subset)?;
    eprintln!(
        "converge `{}`: {} of {} cases on {}",
        sweep.name,
        cases.len(),
        sweep.len(),
        levels
            .iter()
            .map(|l| l.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
    for (_, label) in &cases {
        eprintln!("  {label}");
    }
    let run = run_ladder(&sweep, &cases, &levels, &args.out, &cfg, &stop)?;
    if run.reports.iter().any(|r| r.interrupted) {
        eprintln!("interrupted; resume with the same command");
        return Ok(ExitCode::from(130));
    }
    for (l, r) in levels.iter().zip(&run.reports) {
        eprintln!(
            "{}: {} cases, {} done before, {} finished now, {} unstable, {} failed ({})",
            l.name(),
            r.total,
            r.already_done,
            r.finished,
            r.unstable,
            r.failed,
            level_dir(&args.out, *l).display()
        );
    }
    let sets = if args.sets.is_empty() {
        String::new()
    } else {
        format!(", --set {}", args.sets.join(" --set "))
    };
    let title = format!(
        "Convergence of `{}` ({}{sets})",
        sweep.name,
        args.sweep.display()
    );
    let files = write_outputs(&args.out, &title, &levels, &run)?;
    eprintln!(
        "wrote {} (long table), {} and {} charts in {}",
        args.out.join("converge.parquet").display(),
        args.out.join("converge.md").display(),
        files.len(),
        args.out.join("charts").display()
    );
    Ok(ExitCode::SUCCESS)
}
