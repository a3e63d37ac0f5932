//! `ibsweep plan`: what a sweep expands to, what is done, and what it will cost.

use crate::campaign::runner::shard_cases;
use crate::campaign::store::{self, case_dir};
use crate::campaign::sweep::Sweep;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Sweep file.
    pub sweep: PathBuf,
    /// Campaign folder to compare against (which cases are done).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Output format.
    #[arg(long, default_value = "text", value_parser = ["text", "json"])]
    pub format: String,
    /// Throughput for the estimate, cell·steps per second per job. Default: measured from the
    /// finished cases in `--out` if there are any, else an assumed 1.2e7 (explicit scheme at
    /// 512×128; implicit cases measured 2e6–9e6, see the README).
    #[arg(long, value_parser = super::check::rate)]
    pub rate: Option<f64>,
    /// Cases listed one per line in text output; a larger sweep is summarised (its axes,
    /// the first and last cases).
    #[arg(long, default_value_t = 200, value_parser = super::check::count)]
    pub list: usize,
    #[command(flatten)]
    pub limits: super::check::Limits,
}

/// Throughput assumed when nothing has been measured yet (explicit step, 512×128, one core).
pub const ASSUMED_RATE: f64 = 1.2e7;

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let sweep = Sweep::load(&args.sweep)?;
    args.limits.check(&sweep)?;
    let cases = shard_cases(sweep.expand()?, None);
    // every case passed the memory check while expanding; show the largest estimate
    let mut peak = (0u128, String::new());
    for (id, c) in &cases {
        let m = crate::scene::memory::estimate(&c.scene, &c.params)?;
        if m > peak.0 {
            peak = (m, id.clone());
        }
    }
    let memory_limit = crate::scene::memory::limit();
    let varying = sweep.varying();
    let mut rows = Vec::new();
    let mut cost = 0.0;
    let mut done = 0;
    // Finished cases' own cost and wall time give the measured throughput.
    let (mut cost_done, mut wall_done) = (0.0, 0.0);
    for (id, c) in &cases {
        let state = args
            .out
            .as_ref()
            .map(|o| store::case_state(&case_dir(o, id)).name())
            .unwrap_or("pending");
        if state == "done" || state == "unstable" {
            done += 1;
            let wall = args
                .out
                .as_ref()
                .and_then(|o| store::case_summary(&case_dir(o, id)))
                .and_then(|t| t.get_f64("wall_seconds").ok()?.first().copied())
                .filter(|w| *w > 0.0);
            if let Some(w) = wall {
                wall_done += w;
                cost_done += c.cost_cell_steps();
            }
        } else {
            cost += c.cost_cell_steps();
        }
        let vals: serde_json::Map<String, serde_json::Value> = varying
            .iter()
            .filter_map(|k| {
                c.params
                    .get(k)
                    .map(|v| (k.clone(), serde_json::to_value(v).unwrap_or_default()))
            })
            .collect();
        rows.push((id.clone(), state, vals, c.cost_cell_steps()));
    }
    let (rate, rate_source) = match args.rate {
        Some(r) => (r, "given".to_string()),
        None if wall_done > 0.0 => (
            cost_done / wall_done,
            "measured on the finished cases".to_string(),
        ),
        None => (
            ASSUMED_RATE,
            "assumed; --out with finished cases measures it".into(),
        ),
    };
    let seconds = cost / rate;
    if args.format == "json" {
        let v = serde_json::json!({
            "sweep": sweep.name,
            "scene": sweep.scene,
            "cases": cases.len(),
            "done": done,
            "varying": varying,
            "cost_cell_steps_left": cost,
            "cpu_seconds_left_estimate": seconds,
            "rate_cell_steps_per_second": rate,
            "rate_source": rate_source,
            "peak_memory_bytes_estimate": peak.0 as f64,
            "peak_memory_case": peak.1,
            "memory_limit_bytes": memory_limit,
            "table": rows.iter().map(|(id, st, vals, c)| serde_json::json!({"case_id": id, "state": st, "params": vals, "cell_steps": c})).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "sweep `{}` on scene `{}`: {} cases ({} done)",
        sweep.name,
        sweep.scene,
        cases.len(),
        done
    );
    if !sweep.description.is_empty() {
        println!("  {}", sweep.description);
    }
    print!("{:<17} {:<9}", "case_id", "state");
    for k in &varying {
        print!(" {k:>10}");
    }
    println!(" {:>12}", "cell·steps");
    // A large sweep is summarised: its axes, the counts by state, and a few rows at each end.
    let shown: Vec<usize> = if rows.len() <= args.list {
        (0..rows.len()).collect()
    } else {
        let half = (args.list / 2).clamp(1, 10);
        (0..half).chain(rows.len() - half..rows.len()).collect()
    };
    for (n, &i) in shown.iter().enumerate() {
        if n > 0 && shown[n - 1] + 1 != i {
            println!(
                "… {} more cases (--list {} shows them all, --format json lists them)",
                i - shown[n - 1] - 1,
                rows.len()
            );
        }
        let (id, st, vals, c) = &rows[i];
        print!("{id:<17} {st:<9}");
        for k in &varying {
            print!(
                " {:>10}",
                vals.get(k).map(|v| v.to_string()).unwrap_or_default()
            );
        }
        println!(" {c:>12.3e}");
    }
    if rows.len() > args.list {
        for a in &sweep.axes {
            let cols: Vec<String> = a
                .columns
                .iter()
                .map(|(k, v)| {
                    let (lo, hi) = (&v[0], &v[v.len() - 1]);
                    format!("{k} {lo} … {hi}")
                })
                .collect();
            println!("axis {}: {} values ({})", a.name, a.len(), cols.join("; "));
        }
        let mut by_state: std::collections::BTreeMap<&str, usize> = Default::default();
        for (_, st, _, _) in &rows {
            *by_state.entry(st).or_default() += 1;
        }
        let counts: Vec<String> = by_state.iter().map(|(k, n)| format!("{k} {n}")).collect();
        println!("states: {}", counts.join(", "));
    }
    println!(
        "estimated peak memory per case: {} (case {}; limit {}, --max-memory)",
        crate::scene::memory::human(peak.0),
        peak.1,
        crate::scene::memory::human(memory_limit as u128)
    );
    println!(
        "estimated cpu time left: {:.0} s at {:.1e} cell·steps/s per job ({rate_source}; {:.0} s wall on {} cores)",
        seconds,
        rate,
        seconds / super::cores() as f64,
        super::cores()
    );
    Ok(ExitCode::SUCCESS)
}
