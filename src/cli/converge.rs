//! `ibsweep converge`: a spanning subset of a campaign on a resolution ladder and/or with
//! refined knobs (`--refine`), and the table, notes, error budget and charts of how its
//! observables change.

use crate::campaign::budget::{Knob, parse_refine, run_knob, write_budget_outputs};
use crate::campaign::converge::{
    Level, chosen_cases_from, level_dir, parse_ladder, run_ladder, write_outputs,
};
use crate::campaign::runner::RunConfig;
use crate::campaign::sweep::Sweep;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Sweep file of the campaign (e.g. sweeps/two_filaments.toml).
    pub sweep: PathBuf,
    /// Grids, coarse to fine, e.g. 128x32,256x64,512x128 (the knob `h`; optional with
    /// --refine).
    #[arg(long)]
    pub ladder: Option<String>,
    /// Refine one knob with everything else at the case's value, values coarse to fine, e.g.
    /// N=26,39,52 or spacing_filter=6,4,3 (repeatable; each a column of the error budget).
    #[arg(long = "refine", value_name = "KEY=V1,V2,…")]
    pub refine: Vec<String>,
    /// Cases of the campaign to run (chosen to span every axis, corners first; with --from,
    /// the cases that can fail first).
    #[arg(long, default_value_t = 6, value_parser = super::check::count)]
    pub subset: usize,
    /// A summary table of the campaign (results/campaigns/<name>.parquet or a campaign
    /// folder's summary.parquet): the subset then starts with the largest tumbling count, the
    /// min β nearest a class boundary and the earliest and latest t_sb.
    #[arg(long)]
    pub from: Option<PathBuf>,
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
    let levels = args.ladder.as_deref().map(parse_ladder).transpose()?;
    let knobs: Vec<Knob> = args
        .refine
        .iter()
        .map(|r| parse_refine(r, &sweep))
        .collect::<Result<_, _>>()?;
    if levels.is_none() && knobs.is_empty() {
        anyhow::bail!("converge needs --ladder, --refine KEY=v1,v2,… or both");
    }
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
    let from = match &args.from {
        Some(p) => Some(
            crate::output::read_parquet(p)
                .map_err(|e| anyhow::anyhow!("--from {}: {e:#}", p.display()))?,
        ),
        None => None,
    };
    let cases = chosen_cases_from(&sweep, args.subset, from.as_ref())?;
    let mut plan: Vec<String> = levels.iter().flatten().map(Level::name).collect::<Vec<_>>();
    plan.extend(knobs.iter().map(|k| {
        (0..k.values.len())
            .map(|i| k.setting(i))
            .collect::<Vec<_>>()
            .join(", ")
    }));
    eprintln!(
        "converge `{}`: {} of {} cases on {}",
        sweep.name,
        cases.len(),
        sweep.len(),
        plan.join("; ")
    );
    for (_, label) in &cases {
        eprintln!("  {label}");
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
    let mut runs = Vec::new();
    if let Some(levels) = &levels {
        let run = run_ladder(&sweep, &cases, levels, &args.out, &cfg, &stop)?;
        if run.reports.iter().any(|r| r.interrupted) {
            eprintln!("interrupted; resume with the same command");
            return Ok(ExitCode::from(130));
        }
        for (l, r) in levels.iter().zip(&run.reports) {
            report_level(&l.name(), r, &level_dir(&args.out, *l));
        }
        if knobs.is_empty() {
            let files = write_outputs(&args.out, &title, levels, &run)?;
            return Ok(wrote(&args.out, files.len()));
        }
        runs.push(("h".to_string(), plan_names(levels), run));
    }
    for k in &knobs {
        let run = run_knob(&sweep, &cases, k, &args.out, &cfg, &stop)?;
        if run.reports.iter().any(|r| r.interrupted) {
            eprintln!("interrupted; resume with the same command");
            return Ok(ExitCode::from(130));
        }
        for (i, r) in run.reports.iter().enumerate() {
            report_level(&k.setting(i), r, &args.out.join(k.setting(i)));
        }
        let names = (0..k.values.len()).map(|i| k.setting(i)).collect();
        runs.push((k.key.clone(), names, run));
    }
    let files = write_budget_outputs(&args.out, &title, &runs)?;
    Ok(wrote(&args.out, files.len()))
}

fn plan_names(levels: &[Level]) -> Vec<String> {
    levels.iter().map(Level::name).collect()
}

fn report_level(name: &str, r: &crate::campaign::runner::Report, dir: &std::path::Path) {
    eprintln!(
        "{name}: {} cases, {} done before, {} finished now, {} unstable, {} failed ({})",
        r.total,
        r.already_done,
        r.finished,
        r.unstable,
        r.failed,
        dir.display()
    );
}

fn wrote(out: &std::path::Path, charts: usize) -> ExitCode {
    eprintln!(
        "wrote {} (long table), {} and {charts} charts in {}",
        out.join("converge.parquet").display(),
        out.join("converge.md").display(),
        out.join("charts").display()
    );
    ExitCode::SUCCESS
}
