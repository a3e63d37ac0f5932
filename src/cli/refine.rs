//! `ibsweep refine`: propose new cases of a finished campaign where its target changes
//! (class boundaries, numeric jumps) or where the k-fold network ensemble disagrees, write
//! them as a sweep with an explicit `[[cases]]` list, and with `--rounds` run them too.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, bail};

use crate::campaign::refine::{Label, RefineOptions, labels, load_campaign, propose, sweep_text};
use crate::campaign::runner::{RunConfig, run_campaign};
use crate::campaign::sweep::Sweep;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Finished (or partly finished) campaign folder, e.g. runs/orbit_classes.
    pub run_dir: PathBuf,
    /// Summary column to refine on: a class (text) column such as orbit_class, or a number
    /// (with --threshold, the class "above or below").
    #[arg(long)]
    pub target: String,
    /// New cases in all (split evenly over the rounds).
    #[arg(long, default_value_t = 10)]
    pub budget: usize,
    /// Alternate refine and `run` this many times on RUN_DIR until the budget is spent
    /// (without it, only the sweep file is written).
    #[arg(long)]
    pub rounds: Option<usize>,
    /// Seed of the ensemble's folds and initial weights.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Numeric target → class by `target >= T`, e.g. --target contraction --threshold 0.1.
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Relative precision at which a bracket is not split further (b/a ≤ 1 + P on log axes).
    #[arg(long, default_value_t = 0.1)]
    pub precision: f64,
    /// Swept parameters that may be split (comma-separated; default all numeric ones).
    #[arg(long, value_delimiter = ',')]
    pub axes: Option<Vec<String>>,
    /// Share of each round's budget placed where the k-fold ensemble disagrees most.
    #[arg(long, default_value_t = 0.25)]
    pub ensemble_share: f64,
    /// Sweep file to write (each round overwrites it with the campaign so far + new cases).
    #[arg(long)]
    pub out: PathBuf,
    /// Cases run at once with --rounds (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Skip the per-case evolution PNGs with --rounds.
    #[arg(long)]
    pub no_figures: bool,
}

/// One refine step: read the campaign, propose, write the sweep. Returns how many cases.
fn refine_once(args: &Args, budget: usize, seed: u64) -> anyhow::Result<usize> {
    let campaign = load_campaign(&args.run_dir)?;
    let labels = labels(&args.run_dir, &campaign, &args.target, args.threshold)?;
    let usable = labels
        .iter()
        .filter(|l| !matches!(l, Label::Missing))
        .count();
    let round = campaign.points.iter().map(|p| p.round).max().unwrap_or(0) + 1;
    let opts = RefineOptions {
        budget,
        seed,
        precision: args.precision,
        ensemble_share: args.ensemble_share,
        axes: args.axes.clone(),
        ..RefineOptions::default()
    };
    let proposals = propose(&campaign.points, &labels, &campaign.varying, &opts)?;
    println!(
        "round {round}: {} cases ({usable} with a target `{}`), {} proposed",
        campaign.points.len(),
        args.target,
        proposals.len()
    );
    for p in &proposals {
        let vals: Vec<String> = p.values.iter().map(|(k, v)| format!("{k}={v}")).collect();
        println!(
            "  {}  ({} between {} and {}: {})",
            vals.join(" "),
            p.axis,
            p.between.0,
            p.between.1,
            p.reason
        );
    }
    if proposals.is_empty() {
        return Ok(0);
    }
    let note = format!(
        "--target {}{} --precision {} seed {seed}",
        args.target,
        args.threshold
            .map(|t| format!(" --threshold {t}"))
            .unwrap_or_default(),
        args.precision
    );
    let text = sweep_text(&campaign, &proposals, round, &note)?;
    // The sweep must reproduce every case already there, or `run` would orphan them.
    let origin = args.out.display().to_string();
    let sweep = Sweep::parse(&text, &origin)?;
    let ids: std::collections::BTreeSet<String> = sweep.expand()?.iter().map(|c| c.id()).collect();
    if let Some(p) = campaign.points.iter().find(|p| !ids.contains(&p.id)) {
        bail!(
            "{}: the refined sweep does not reproduce case {} (its manifest entry may be from an \
             older ibsweep); nothing written",
            args.run_dir.display(),
            p.id
        );
    }
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    crate::output::atomic_write_bytes(&args.out, text.as_bytes())
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!("sweep → {}", args.out.display());
    Ok(proposals.len())
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.precision.is_nan() || args.precision <= 0.0 {
        bail!(
            "--precision {}: expected a positive relative width",
            args.precision
        );
    }
    if !(0.0..=1.0).contains(&args.ensemble_share) {
        bail!(
            "--ensemble-share {}: expected a share between 0 and 1",
            args.ensemble_share
        );
    }
    let Some(rounds) = args.rounds else {
        let n = refine_once(&args, args.budget, args.seed)?;
        if n > 0 {
            println!(
                "run them with: ibsweep run {} --out {}",
                args.out.display(),
                args.run_dir.display()
            );
        }
        return Ok(ExitCode::SUCCESS);
    };
    if rounds == 0 {
        bail!("--rounds 0: give at least one round, or leave --rounds out to only write the sweep");
    }
    let stop = AtomicBool::new(false);
    let cfg = RunConfig {
        jobs: args.jobs.unwrap_or_else(super::cores),
        checkpoint_every: super::checkpoint_every(None)?,
        max_retries: 2,
        shard: None,
        figures: !args.no_figures,
        reuse_stale: false,
        progress_every: 30.0,
        serial_cases: false,
    };
    let mut spent = 0usize;
    for r in 0..rounds {
        let left = args.budget - spent;
        if left == 0 {
            break;
        }
        let budget = left.div_ceil(rounds - r);
        let n = refine_once(&args, budget, args.seed.wrapping_add(r as u64))?;
        if n == 0 {
            println!("nothing left to refine at --precision {}", args.precision);
            break;
        }
        spent += n;
        let sweep = Sweep::load(&args.out)?;
        let report = run_campaign(&sweep, &args.run_dir, &cfg, &stop)?;
        println!(
            "ran {n} new cases: {} finished, {} unstable, {} failed ({:.1} s)",
            report.finished, report.unstable, report.failed, report.wall_seconds
        );
    }
    println!("{spent} cases added to {}", args.run_dir.display());
    Ok(ExitCode::SUCCESS)
}
