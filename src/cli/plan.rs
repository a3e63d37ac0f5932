//! `ibsweep plan`: what a sweep expands to, what is done, and what it will cost (the plan
//! and its estimate are [`crate::campaign::plan`]; this file prints them).

use crate::campaign::plan::{CostModel, ModelOrigin, Plan, PlannedCase};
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
    /// Throughput for the estimate, cell·steps per second per job. Default: the cost model
    /// scaled per scheme to the finished cases in `--out` if there are any, else this
    /// machine's calibration (`ibsweep bench --calibrate`), else the reference calibration
    /// shipped with ibsweep scaled by a probe of this machine (about 2 s). The estimate says
    /// which (`rate_source`).
    #[arg(long, value_parser = super::check::rate)]
    pub rate: Option<f64>,
    /// Cases listed one per line in text output; a larger sweep is summarised (its axes,
    /// the first and last cases).
    #[arg(long, default_value_t = 200, value_parser = super::check::count)]
    pub list: usize,
    #[command(flatten)]
    pub limits: super::check::Limits,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let sweep = Sweep::load(&args.sweep)?;
    args.limits.check(&sweep)?;
    // a given rate needs no cost model (and should not warn about a bad one, or probe)
    let model = || {
        args.rate
            .is_none()
            .then(|| CostModel::for_this_machine(crate::bench::probe))
            .flatten()
    };
    let plan = Plan::of(&sweep, args.out.as_deref(), args.rate, model)?;
    let memory_limit = crate::scene::memory::limit();
    let varying = sweep.varying();
    let varying_values = |c: &PlannedCase| -> serde_json::Map<String, serde_json::Value> {
        varying
            .iter()
            .zip(&c.values)
            .filter_map(|(k, v)| {
                let v = v.as_ref()?;
                Some((k.clone(), serde_json::to_value(v).unwrap_or_default()))
            })
            .collect()
    };
    let rate_source = plan.rate.source.name();
    let rate_detail = plan.rate.describe();
    let seconds = plan.cpu_seconds_left();
    // the mean rate of the cases left, so the line reads as before whatever the model
    let rate = plan.cell_steps_left / seconds;
    let cores = super::cores();
    if args.format == "json" {
        let v = serde_json::json!({
            "sweep": sweep.name,
            "scene": sweep.scene,
            "cases": plan.cases.len(),
            "done": plan.done,
            "varying": varying,
            "cost_cell_steps_left": plan.cell_steps_left,
            "cpu_seconds_left_estimate": seconds,
            "wall_seconds_left_estimate": plan.wall_seconds_left(cores),
            "rate_cell_steps_per_second": rate.is_finite().then_some(rate),
            "rate_source": rate_source,
            "rate_detail": rate_detail,
            "probe": probe_json(&plan),
            "peak_memory_bytes_estimate": plan.peak_memory.0 as f64,
            "peak_memory_case": plan.peak_memory.1,
            "memory_limit_bytes": memory_limit,
            "cases_built": plan.built,
            "table": plan.cases.iter().map(|c| serde_json::json!({
                "case_id": c.id,
                "state": c.state,
                "params": varying_values(c),
                "cell_steps": c.cell_steps,
            })).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    print_cases(&args, &sweep, &plan, &varying);
    println!(
        "estimated peak memory per case: {} (case {}; limit {}, --max-memory)",
        crate::scene::memory::human(plan.peak_memory.0),
        plan.peak_memory.1,
        crate::scene::memory::human(memory_limit as u128)
    );
    if plan.built < plan.cases.len() {
        println!(
            "{} of the {} cases were built to check them (evenly spread); `run` builds each \
             before it runs it",
            plan.built,
            plan.cases.len()
        );
    }
    println!(
        "estimated cpu time left: {:.0} s at {:.1e} cell·steps/s per job; {:.0} s wall on \
         {cores} cores, longest first",
        seconds,
        rate,
        plan.wall_seconds_left(cores),
    );
    println!("rate_source: {rate_source} ({rate_detail})");
    Ok(ExitCode::SUCCESS)
}

/// The probe behind a probe-scaled estimate, for scripts (null otherwise).
fn probe_json(plan: &Plan) -> serde_json::Value {
    match plan.rate.model_origin() {
        Some(ModelOrigin::Probed {
            ratio,
            probe,
            reference_cpu_seconds,
            reference_note,
        }) => serde_json::json!({
            "cpu_seconds": probe.cpu_seconds,
            "wall_seconds": probe.wall_seconds,
            "reference_cpu_seconds": reference_cpu_seconds,
            "ratio": ratio,
            "reference": reference_note,
        }),
        _ => serde_json::Value::Null,
    }
}

/// The text listing: one line per case, or for a large sweep its axes, counts by state and a
/// few rows at each end.
fn print_cases(args: &Args, sweep: &Sweep, plan: &Plan, varying: &[String]) {
    let (cases, done) = (&plan.cases, plan.done);
    let rows = cases;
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
    for k in varying {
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
        let c = &rows[i];
        print!("{:<17} {:<9}", c.id, c.state);
        for v in &c.values {
            print!(
                " {:>10}",
                v.as_ref().map(|v| v.to_string()).unwrap_or_default()
            );
        }
        println!(" {:>12.3e}", c.cell_steps);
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
        for c in rows {
            *by_state.entry(c.state).or_default() += 1;
        }
        let counts: Vec<String> = by_state.iter().map(|(k, n)| format!("{k} {n}")).collect();
        println!("states: {}", counts.join(", "));
    }
}
