//! `ibsweep status`: counts by state, running and partial cases with their step, time and
//! percent (from their newest checkpoint), failures and unstable cases with reasons, and a
//! wall-clock estimate of the rest for a given `--jobs`.

use crate::campaign::progress;
use crate::campaign::store::{self, CaseState, case_dir};
use std::collections::BTreeMap;
use std::path::PathBuf;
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
    let manifest = store::read_manifest(&args.dir)?;
    let ids = store::manifest_ids(&manifest);
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut damaged = Vec::new();
    let mut states = Vec::with_capacity(ids.len());
    let mut in_progress = Vec::new();
    let mut left_costs = Vec::new();
    let (mut wall_done, mut cost_done, mut cost_left) = (0.0f64, 0.0f64, 0.0f64);
    for id in &ids {
        let dir = case_dir(&args.dir, id);
        let st = store::case_state(&dir);
        *counts.entry(st.name()).or_default() += 1;
        states.push(st.name());
        // case.json once the case has started; before that (folders are made lazily) the
        // manifest's scene, fixed and varying values give the parameters
        let params = std::fs::read_to_string(dir.join("case.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .map(|v| v["params"].clone())
            .or_else(|| manifest_params(&manifest, id));
        let t_end = params
            .as_ref()
            .and_then(|p| p["t_end"].as_f64())
            .unwrap_or(f64::NAN);
        // a retry runs at its own (smaller) dt: its cost follows that dt
        let dt = crate::campaign::runner::read_retry(&dir)
            .ok()
            .flatten()
            .map(|r| r.dt)
            .or_else(|| params.as_ref().and_then(|p| p["dt"].as_f64()));
        let cost = params.as_ref().map(|p| {
            let cells = p["nx"].as_f64().unwrap_or(0.0) * p["ny"].as_f64().unwrap_or(0.0);
            cells * (p["t_end"].as_f64().unwrap_or(0.0) / dt.unwrap_or(1.0))
        });
        let mut left = |frac: f64| {
            let c = cost.unwrap_or(f64::NAN) * (1.0 - frac);
            cost_left += c;
            left_costs.push(c);
        };
        match &st {
            CaseState::Done | CaseState::Unstable => {
                if let Some(t) = store::case_summary(&dir) {
                    wall_done += t
                        .get_f64("wall_seconds")
                        .ok()
                        .and_then(|w| w.first().copied())
                        .unwrap_or(0.0);
                    cost_done += cost.unwrap_or(0.0);
                }
            }
            CaseState::Failed(r) => failures.push((id.clone(), "failed", r.clone())),
            CaseState::Damaged(r) => {
                damaged.push((id.clone(), r.clone()));
                left(0.0);
            }
            CaseState::Running | CaseState::Partial => {
                let p = progress::case_progress(&dir, t_end);
                left(p.as_ref().map_or(0.0, |p| p.fraction()));
                in_progress.push((id.clone(), st.name(), p));
            }
            CaseState::Pending => left(0.0),
        }
        if st == CaseState::Unstable {
            let reason = store::case_summary(&dir)
                .and_then(|t| t.get_str("failure").ok().and_then(|f| f.first().cloned()))
                .unwrap_or_else(|| "unstable (no reason recorded)".into());
            failures.push((id.clone(), "unstable", reason));
        }
    }
    let stale: Vec<String> = store::case_ids_on_disk(&args.dir)
        .into_iter()
        .filter(|i| !ids.contains(i))
        .collect();
    let rate = if wall_done > 0.0 {
        cost_done / wall_done
    } else {
        f64::NAN
    };
    let left_s = cost_left / rate;
    // the audit's one-paragraph verdict, if the campaign has an audit
    let verdict = store::campaign_table(&args.dir)
        .ok()
        .and_then(|(_, t)| crate::campaign::audit::verdict(&t));
    let jobs = args.jobs.unwrap_or_else(super::cores);
    let left_costs: Vec<f64> = left_costs.iter().map(|c| c / rate).collect();
    let wall_left = progress::makespan(&left_costs, jobs);
    let wall_left = (left_s.is_finite()).then_some(wall_left);
    let progress_json = |(id, state, p): &(String, &str, Option<progress::CaseProgress>)| {
        serde_json::json!({
            "case_id": id,
            "state": state,
            "step": p.as_ref().map(|p| p.step),
            "t": p.as_ref().map(|p| p.t),
            "t_end": p.as_ref().map(|p| p.t_end),
            "percent": p.as_ref().map(|p| 100.0 * p.fraction()),
        })
    };
    if args.format == "json" {
        let v = serde_json::json!({
            "sweep": manifest["sweep"],
            "cases": ids.len(),
            "counts": counts,
            "failures": failures.iter().map(|(i, s, r)| serde_json::json!({"case_id": i, "state": s, "reason": r})).collect::<Vec<_>>(),
            "in_progress": in_progress.iter().map(progress_json).collect::<Vec<_>>(),
            "stale": stale,
            "damaged": damaged.iter().map(|(i, r)| serde_json::json!({"case_id": i, "reason": r})).collect::<Vec<_>>(),
            "slurm": crate::campaign::slurm::status_json(&args.dir, &ids, &states),
            "case_seconds_done": wall_done,
            "case_seconds_left_estimate": left_s.is_finite().then_some(left_s),
            "jobs": jobs,
            "wall_seconds_left_estimate": wall_left,
            "audit_verdict": verdict,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "campaign `{}`: {} cases",
            manifest["sweep"].as_str().unwrap_or("?"),
            ids.len()
        );
        for (k, n) in &counts {
            println!("  {k:<9} {n}");
        }
        for line in crate::campaign::slurm::status_lines(&args.dir, &ids, &states) {
            println!("  {line}");
        }
        for (id, state, p) in &in_progress {
            match p {
                Some(p) => println!(
                    "  {state} {id}: step {}, t = {:.6} of {} ({:.1} %)",
                    p.step,
                    p.t,
                    p.t_end,
                    100.0 * p.fraction()
                ),
                None => println!("  {state} {id}: no checkpoint yet"),
            }
        }
        for (id, state, r) in &failures {
            println!("  {state} {id}: {r}");
        }
        for (id, r) in &damaged {
            println!("  damaged {id}: {r} (`ibsweep run` recomputes it)");
        }
        for id in &stale {
            println!("  stale  {id} (not in the current sweep; not merged)");
        }
        println!("  run time of the finished cases (sum over cases) {wall_done:.1} s");
        if cost_left > 0.0 {
            match wall_left {
                Some(w) => println!(
                    "  estimated wall time left with {jobs} jobs: {w:.0} s (case time left {left_s:.0} s)"
                ),
                None => println!(
                    "  time left: not estimated until a case has finished (its speed is the measure)"
                ),
            }
        }
        if let Some(v) = &verdict {
            println!("\n{v}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// A case's parameters from the manifest: the scene's defaults, the sweep's fixed values and
/// the case's varying values (JSON, like case.json's `params`).
fn manifest_params(manifest: &serde_json::Value, id: &str) -> Option<serde_json::Value> {
    let def = crate::scene::scene(manifest["scene"].as_str()?).ok()?;
    let mut p = serde_json::to_value(&def.defaults).ok()?;
    let obj = p.as_object_mut()?;
    for (k, v) in manifest["fixed"].as_object()? {
        obj.insert(k.clone(), v.clone());
    }
    let case = manifest["cases"]
        .as_array()?
        .iter()
        .find(|c| c["case_id"].as_str() == Some(id))?;
    for (k, v) in case["varying"].as_object()? {
        obj.insert(k.clone(), v.clone());
    }
    Some(p)
}
