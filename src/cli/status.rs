//! `ibsweep status`: counts by state, failures with reasons, time estimates.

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
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let manifest = store::read_manifest(&args.dir)?;
    let ids = store::manifest_ids(&manifest);
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut states = Vec::with_capacity(ids.len());
    let (mut wall_done, mut cost_done, mut cost_left) = (0.0f64, 0.0f64, 0.0f64);
    for id in &ids {
        let dir = case_dir(&args.dir, id);
        let st = store::case_state(&dir);
        *counts.entry(st.name()).or_default() += 1;
        states.push(st.name());
        let cost = std::fs::read_to_string(dir.join("case.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .map(|v| {
                let p = &v["params"];
                let cells = p["nx"].as_f64().unwrap_or(0.0) * p["ny"].as_f64().unwrap_or(0.0);
                cells * (p["t_end"].as_f64().unwrap_or(0.0) / p["dt"].as_f64().unwrap_or(1.0))
            });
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
            CaseState::Failed(r) => failures.push((id.clone(), r.clone())),
            _ => cost_left += cost.unwrap_or(f64::NAN),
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
    if args.format == "json" {
        let v = serde_json::json!({
            "sweep": manifest["sweep"],
            "cases": ids.len(),
            "counts": counts,
            "failures": failures.iter().map(|(i, r)| serde_json::json!({"case_id": i, "reason": r})).collect::<Vec<_>>(),
            "stale": stale,
            "slurm": crate::campaign::slurm::status_json(&args.dir, &ids, &states),
            "cpu_seconds_done": wall_done,
            "cpu_seconds_left_estimate": if left_s.is_finite() { serde_json::json!(left_s) } else { serde_json::Value::Null },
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
        for (id, r) in &failures {
            println!("  failed {id}: {r}");
        }
        for id in &stale {
            println!("  stale  {id} (not in the current sweep; not merged)");
        }
        println!("  cpu time so far {wall_done:.1} s");
        if left_s.is_finite() && cost_left > 0.0 {
            println!("  estimated cpu time left {left_s:.0} s (divide by --jobs for wall time)");
        }
    }
    Ok(ExitCode::SUCCESS)
}
