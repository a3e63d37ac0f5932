//! `ibsweep status`: counts by state, running and partial cases with their step, time and
//! percent (from their newest checkpoint), failures and unstable cases with reasons, and a
//! wall-clock estimate of the rest for a given `--jobs`, and any problem with the merged
//! summary ([`crate::campaign::status`] reads them; this file prints, and a stdout that
//! cannot be written is an error, not a panic).

use crate::campaign::progress::CaseProgress;
use crate::campaign::status::CampaignStatus;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Campaign folder.
    pub dir: PathBuf,
    /// Output format.
    #[arg(long, default_value = "text", value_parser = ["text", "json"])]
    pub format: String,
    /// Cases run at once, for the wall-clock estimate (default: all cores).
    #[arg(long, value_parser = super::check::jobs)]
    pub jobs: Option<usize>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let jobs = args.jobs.unwrap_or_else(super::cores);
    let s = CampaignStatus::read(&args.dir, jobs)?;
    let text = if args.format == "json" {
        json_text(&args.dir, &s)?
    } else {
        text(&args.dir, &s)
    };
    crate::say!("{}", text.trim_end())?;
    Ok(ExitCode::SUCCESS)
}

fn json_text(dir: &Path, s: &CampaignStatus) -> anyhow::Result<String> {
    let progress_json = |(id, state, p): &(String, &str, Option<CaseProgress>)| {
        serde_json::json!({
            "case_id": id,
            "state": state,
            "step": p.as_ref().map(|p| p.step),
            "t": p.as_ref().map(|p| p.t),
            "t_end": p.as_ref().map(|p| p.t_end),
            "percent": p.as_ref().map(|p| 100.0 * p.fraction()),
        })
    };
    let failures: Vec<serde_json::Value> = s
        .failures
        .iter()
        .map(|(i, st, r)| serde_json::json!({"case_id": i, "state": st, "reason": r}))
        .collect();
    let damaged: Vec<serde_json::Value> = s
        .damaged
        .iter()
        .map(|(i, r)| serde_json::json!({"case_id": i, "reason": r}))
        .collect();
    let v = serde_json::json!({
        "sweep": s.manifest.sweep,
        "cases": s.ids.len(),
        "counts": s.counts,
        "failures": failures,
        "in_progress": s.in_progress.iter().map(progress_json).collect::<Vec<_>>(),
        "stale": s.stale,
        "damaged": damaged,
        "slurm": crate::campaign::slurm::status_json(dir, &s.ids, &s.states),
        "case_seconds_done": s.case_seconds_done,
        "case_seconds_left_estimate": s.case_seconds_left,
        "jobs": s.jobs,
        "wall_seconds_left_estimate": s.wall_seconds_left,
        "audit_verdict": s.audit_verdict,
        "summary_problem": s.summary_problem,
    });
    Ok(serde_json::to_string_pretty(&v)?)
}

fn text(dir: &Path, s: &CampaignStatus) -> String {
    let mut o = String::new();
    // writing to a String cannot fail
    let _ = write_text(&mut o, dir, s);
    o
}

fn write_text(o: &mut String, dir: &Path, s: &CampaignStatus) -> std::fmt::Result {
    writeln!(o, "campaign `{}`: {} cases", s.manifest.sweep, s.ids.len())?;
    for (k, n) in &s.counts {
        writeln!(o, "  {k:<9} {n}")?;
    }
    if let Some(n) = s.counts.get(crate::campaign::status::OTHER_CODE) {
        writeln!(
            o,
            "  ({n} finished by another build of ibsweep: `ibsweep run` recomputes them, \
             `--reuse-stale` keeps them)"
        )?;
    }
    for line in crate::campaign::slurm::status_lines(dir, &s.ids, &s.states) {
        writeln!(o, "  {line}")?;
    }
    for (id, state, p) in &s.in_progress {
        match p {
            Some(p) => writeln!(
                o,
                "  {state} {id}: step {}, t = {:.6} of {} ({:.1} %)",
                p.step,
                p.t,
                p.t_end,
                100.0 * p.fraction()
            )?,
            None => writeln!(o, "  {state} {id}: no checkpoint yet")?,
        }
    }
    for (id, state, r) in &s.failures {
        writeln!(o, "  {state} {id}: {r}")?;
    }
    for (id, r) in &s.damaged {
        writeln!(o, "  damaged {id}: {r} (`ibsweep run` recomputes it)")?;
    }
    for id in &s.stale {
        writeln!(o, "  stale  {id} (not in the current sweep; not merged)")?;
    }
    writeln!(
        o,
        "  run time of the finished cases (sum over cases) {:.1} s",
        s.case_seconds_done
    )?;
    if s.work_left {
        match (s.wall_seconds_left, s.case_seconds_left) {
            (Some(w), Some(left)) => writeln!(
                o,
                "  estimated wall time left with {} jobs: {w:.0} s (case time left {left:.0} s)",
                s.jobs
            )?,
            _ => writeln!(
                o,
                "  time left: not estimated until a case has finished (its speed is the measure)"
            )?,
        }
    }
    if let Some(p) = &s.summary_problem {
        writeln!(o, "  summary  {p}")?;
    }
    if let Some(v) = &s.audit_verdict {
        writeln!(o, "\n{v}")?;
    }
    Ok(())
}
