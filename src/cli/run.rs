//! `ibsweep run`: run or resume a campaign from a sweep file.
//!
//! Exit codes: 0 every case done; 3 a case ended unstable (after its retries); 4 a case
//! failed (an error, see `ibsweep status`); 5 cases left running in another process (run again,
//! or `ibsweep status`, once it ends); 130 interrupted; 2 bad input or another error.
//! `--allow-failures` makes 3 and 4 into 0 (the counts are still printed).

use crate::campaign::audit::run_audited;
use crate::campaign::folder;
use crate::campaign::runner::{Report, RunConfig};
use crate::campaign::store::{self, CaseState};
use crate::campaign::sweep::Sweep;
use crate::note;
use anyhow::bail;
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit code when cases are still running in another process.
pub const EXIT_RUNNING_ELSEWHERE: u8 = 5;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Exit codes: 0 every case done; 3 a case unstable; 4 a case failed; \
5 cases still running in another process; 130 interrupted; 2 bad input or another error."
)]
pub struct Args {
    /// Sweep file (e.g. sweeps/quick.toml).
    pub sweep: PathBuf,
    /// Campaign folder (created; an existing one is resumed).
    #[arg(long)]
    pub out: PathBuf,
    /// Cases run at once (default: all cores).
    #[arg(long, value_parser = super::check::jobs)]
    pub jobs: Option<usize>,
    /// Run only shard I of N (I in 0..N), e.g. --shard 0/4, for cluster job arrays.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Wall-clock seconds between checkpoints inside each case (default 10, or the
    /// IBSWEEP_CHECKPOINT_SECONDS environment variable, which job scripts inherit).
    #[arg(long, value_parser = super::check::seconds)]
    pub checkpoint_seconds: Option<f64>,
    /// Retries of an unstable case, each with half the previous dt (0–30).
    #[arg(long, default_value_t = 2, value_parser = super::check::retries)]
    pub max_retries: u32,
    /// Skip the per-case evolution PNGs.
    #[arg(long)]
    pub no_figures: bool,
    /// Also run this fraction of the cases (spanning the axes) at twice nx and ny, into
    /// OUT/audit, and add `audited` and `audit_<observable>` (fine − coarse) to the summary.
    #[arg(long, value_name = "F")]
    pub audit: Option<f64>,
    /// Override a parameter in every case, e.g. --set nx=256 (repeatable). The case ids
    /// follow the parameters, so overridden cases get new ids (and folders).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Exit 0 even when cases ended unstable or failed (by default: exit 3 / 4).
    #[arg(long)]
    pub allow_failures: bool,
    /// Keep the results of cases computed by different code (another code hash in their
    /// case.json) instead of recomputing them.
    #[arg(long)]
    pub reuse_stale: bool,
    /// Run each case on one thread. By default threads left without a case (the last cases
    /// of a campaign, or --jobs below the core count) help the running cases with their FFT
    /// rows and u/v solves; the results are bitwise the same either way.
    #[arg(long)]
    pub serial_cases: bool,
    /// Seconds between progress lines when stderr is not a terminal (0: none).
    #[arg(long, default_value_t = 30.0, value_parser = super::check::seconds_or_zero)]
    pub progress_seconds: f64,
    #[command(flatten)]
    pub limits: super::check::Limits,
}

pub fn parse_shard(s: &str) -> anyhow::Result<(usize, usize)> {
    let parsed = s.split_once('/').and_then(|(i, n)| {
        Some((
            i.trim().parse::<usize>().ok()?,
            n.trim().parse::<usize>().ok()?,
        ))
    });
    match parsed {
        Some((i, n)) if n > 0 && i < n => Ok((i, n)),
        _ => bail!("--shard `{s}`: expected I/N with 0 ≤ I < N, e.g. --shard 0/4"),
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut sweep = Sweep::load(&args.sweep)?;
    sweep.apply_sets(&args.sets)?;
    args.limits.check(&sweep)?;
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    if let Some(f) = args.audit {
        crate::campaign::audit::check_fraction(f)?;
        if shard.is_some() {
            bail!("--audit runs in the unsharded campaign only (run it after the shards merge)");
        }
    }
    // --force (of the limits) also replaces a folder of another campaign
    if !args.limits.force {
        let ids = || Ok(sweep.expand()?.iter().map(|c| c.id()).collect());
        folder::check_same_campaign(&args.out, &sweep.name, &sweep.scene, ids)?;
    }
    let jobs = args.jobs.unwrap_or_else(super::cores);
    let stop = super::stop_on_ctrl_c();
    let cfg = RunConfig {
        jobs,
        checkpoint_every: super::checkpoint_every(args.checkpoint_seconds)?,
        max_retries: args.max_retries,
        shard,
        figures: !args.no_figures,
        reuse_stale: args.reuse_stale,
        progress_every: args.progress_seconds,
        serial_cases: args.serial_cases,
    };
    note!(
        "campaign `{}` ({} cases{}) → {} with {jobs} jobs",
        sweep.name,
        sweep.len(),
        shard
            .map(|(i, n)| format!(", shard {i}/{n}"))
            .unwrap_or_default(),
        args.out.display()
    );
    if let Some(f) = args.audit {
        note!(
            "audit: {:.0} % of the cases at twice the resolution → {}",
            100.0 * f,
            crate::campaign::audit::audit_dir(&args.out).display()
        );
    }
    let (mut r, audit) = run_audited(&sweep, &args.out, &cfg, args.audit, &stop)?;
    // the main campaign's unstable cases finished before this run (the audit's are counted
    // on their own below)
    let earlier_unstable = previously_unstable(&args.out, &r);
    let (mut audit_unstable, mut audit_failed) = (0, 0);
    if let Some(a) = audit {
        r.interrupted |= a.interrupted;
        (audit_unstable, audit_failed) = (a.unstable, a.failed);
        if a.unstable + a.failed > 0 {
            note!(
                "audit: {} unstable, {} failed at the finer level",
                a.unstable,
                a.failed
            );
        }
        let (_, table) = crate::campaign::audit::campaign_frame(&args.out)?;
        if let Some(v) = crate::campaign::audit::verdict(&table) {
            note!("{v}");
        }
    }
    print_report(&args, &r);
    let unstable = r.unstable + earlier_unstable + audit_unstable;
    let failed = r.failed + audit_failed;
    Ok(exit_code(&args, &r, unstable, failed))
}

/// The run's notes and counts on stderr (every case of the run in exactly one count).
fn print_report(args: &Args, r: &Report) {
    for id in &r.stale {
        note!("note: stale case folder {id} is not part of this sweep (kept, not merged)");
    }
    if !r.other_code.is_empty() {
        note!(
            "warning: {} case folder(s) were made by other code than this binary ({}): {}",
            r.other_code.len(),
            crate::provenance::code_hash(),
            if args.reuse_stale {
                "their results are kept (--reuse-stale)"
            } else {
                "recomputed (each keeps its old result until this run starts it)"
            }
        );
    }
    note!(
        "{} cases: {} already done, {} finished now, {} unstable, {} failed, {} running \
         elsewhere, {} not run — {:.1} s",
        r.total,
        r.already_done,
        r.finished,
        r.unstable,
        r.failed,
        r.skipped_locked,
        r.not_run,
        r.wall_seconds
    );
    if r.summary_rows > 0 {
        note!(
            "summary: {}",
            folder::merged_summary_path(&args.out).display()
        );
    } else {
        note!("summary: none yet (no case has finished)");
    }
}

/// 0 only when every case is done (unstable and failed cases allowed by --allow-failures).
fn exit_code(args: &Args, r: &Report, unstable: usize, failed: usize) -> ExitCode {
    if r.interrupted {
        note!(
            "interrupted; resume with the same command:\n  ibsweep run {} --out {}{}",
            args.sweep.display(),
            args.out.display(),
            args.shard
                .as_ref()
                .map(|s| format!(" --shard {s}"))
                .unwrap_or_default()
        );
        return ExitCode::from(130);
    }
    if !args.allow_failures && failed + unstable > 0 {
        let code = if failed > 0 { 4 } else { 3 };
        note!(
            "exit {code}: {unstable} case(s) unstable, {failed} failed (`ibsweep status {}` gives \
             the reasons; --allow-failures exits 0)",
            args.out.display()
        );
        return ExitCode::from(code);
    }
    if r.skipped_locked > 0 || r.not_run > 0 {
        note!(
            "exit {EXIT_RUNNING_ELSEWHERE}: {} case(s) are running in another process; run \
             again (or `ibsweep status {}`) once it ends",
            r.skipped_locked + r.not_run,
            args.out.display()
        );
        return ExitCode::from(EXIT_RUNNING_ELSEWHERE);
    }
    ExitCode::SUCCESS
}

/// Unstable cases among those already finished before this run (so that running a
/// finished campaign again gives the same exit code as the run that finished it).
fn previously_unstable(out: &std::path::Path, r: &Report) -> usize {
    if r.already_done == 0 {
        return 0;
    }
    let Ok(manifest) = folder::read_manifest(out) else {
        return 0;
    };
    let unstable = manifest
        .ids()
        .iter()
        .filter(|id| store::case_state(&store::case_dir(out, id)) == CaseState::Unstable)
        .count();
    unstable.saturating_sub(r.unstable)
}
