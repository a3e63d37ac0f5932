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
    let mut damaged = Vec::new();
    let mut states = Vec::with_capacity(ids.len());
    let (mut wall_done, mut cost_done, mut cost_left) = (0.0f64, 0.0f64, 0.0f64);
    for id in &ids {
        let dir = case_dir(&args.dir, id);
        let st = store::case_state(&dir);
        *counts.entry(st.name()).or_default() += 1;
        states.push(st.name());
        // case.json once the case has started; before that (folders are made lazily) the
        // manifest's scene, fixed and varying values give the parameters
        let cost = std::fs::read_to_string(dir.join("case.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .map(|v| v["params"].clone())
            .or_else(|| manifest_params(&manifest, id))
            .map(|p| {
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
            CaseState::Damaged(r) => {
                damaged.push((id.clone(), r.clone()));
                cost_left += cost.unwrap_or(f64::NAN);
            }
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
    // the audit's one-paragraph verdict, if the campaign has an audit
    let verdict = store::campaign_table(&args.dir)
        .ok()
        .and_then(|(_, t)| crate::campaign::audit::verdict(&t));
    if args.format == "json" {
        let v = serde_json::json!({
            "sweep": manifest["sweep"],
            "cases": ids.len(),
            "counts": counts,
            "failures": failures.iter().map(|(i, r)| serde_json::json!({"case_id": i, "reason": r})).collect::<Vec<_>>(),
            "stale": stale,
            "damaged": damaged.iter().map(|(i, r)| serde_json::json!({"case_id": i, "reason": r})).collect::<Vec<_>>(),
            "slurm": crate::campaign::slurm::status_json(&args.dir, &ids, &states),
            "cpu_seconds_done": wall_done,
            "cpu_seconds_left_estimate": if left_s.is_finite() { serde_json::json!(left_s) } else { serde_json::Value::Null },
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
        for (id, r) in &failures {
            println!("  failed {id}: {r}");
        }
        for (id, r) in &damaged {
            println!("  damaged {id}: {r} (`ibsweep run` recomputes it)");
        }
        for id in &stale {
            println!("  stale  {id} (not in the current sweep; not merged)");
        }
        println!("  cpu time so far {wall_done:.1} s");
        if left_s.is_finite() && cost_left > 0.0 {
            println!("  estimated cpu time left {left_s:.0} s (divide by --jobs for wall time)");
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
