//! `ibsweep slurm` (write, and with `--submit` submit, the job-array and aggregation scripts
//! of a campaign) and `ibsweep merge` (merge every shard's finished cases into
//! `DIR/summary.parquet`; what the aggregation job runs). Thin over `campaign::slurm`.

use crate::campaign::plan::{CostModel, Rate, ShardEstimate, shard_estimate};
use crate::campaign::slurm::{self, SlurmJob};
use crate::campaign::sweep::Sweep;
use anyhow::{Context, bail};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Sweep file (e.g. sweeps/two_filaments.toml).
    pub sweep: PathBuf,
    /// Campaign folder, on a file system every node sees (created; scripts and logs go to
    /// DIR/slurm/).
    #[arg(long)]
    pub out: PathBuf,
    /// Number of shards = array tasks; task I runs `ibsweep run --shard I/N`.
    #[arg(long)]
    pub shards: usize,
    /// CPUs per task; each task runs this many cases at once (`ibsweep run --jobs`).
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: usize,
    /// Time limit of each task (SLURM syntax, e.g. 4:00:00 or 1-00:00:00). At the limit
    /// SLURM sends SIGTERM: running cases checkpoint, and resubmitting resumes them.
    #[arg(long)]
    pub time: Option<String>,
    /// Time limit of the aggregation (merge) job.
    #[arg(long, default_value = "00:15:00")]
    pub merge_time: String,
    /// Partition for both jobs.
    #[arg(long)]
    pub partition: Option<String>,
    /// Run at most M tasks at once (`--array=0-(N-1)%M`).
    #[arg(long, value_name = "M")]
    pub max_parallel: Option<usize>,
    /// Another `#SBATCH` option for both scripts, e.g. --sbatch-option=--account=proj1
    /// (repeatable).
    #[arg(long = "sbatch-option", value_name = "OPT", allow_hyphen_values = true)]
    pub sbatch_options: Vec<String>,
    /// Submit both jobs with sbatch and print their ids.
    #[arg(long)]
    pub submit: bool,
    /// --max-cases and --force as `run` has them (the tasks run with the accepted size).
    #[command(flatten)]
    pub limits: super::check::Limits,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !args.sweep.is_file() {
        bail!("sweep file {} not found", args.sweep.display());
    }
    let sweep = Sweep::load(&args.sweep)?;
    // refused before anything is written, as `run` and `plan` refuse it
    args.limits.check(&sweep)?;
    let job = job_of(&args, &sweep)?;
    let sbatch = if args.submit {
        Some(slurm::find_on_path("sbatch").with_context(|| {
            "--submit: `sbatch` is not on PATH (run on a machine with SLURM's client \
             commands, or leave out --submit and submit the scripts yourself)"
        })?)
    } else {
        None
    };
    job.write()?;

    // what each task will do (the runner's own shard map), and a rough duration as
    // `ibsweep plan` estimates it before anything is measured (calibrated or assumed)
    let cases = sweep.expand()?;
    let total = cases.len();
    // the estimate `plan` gives: this machine's calibration, else the reference scaled by
    // a probe (on a login node that never calibrates)
    let rate = Rate::with_model(
        None,
        CostModel::for_this_machine(crate::bench::probe),
        &Default::default(),
    );
    let est = shard_estimate(cases, job.shards, job.cpus_per_task, &rate);
    print_shards(&job, &sweep.name, total, &est, &rate);
    eprintln!(
        "wrote {}\n      {}\n      {}",
        job.array_script_path().display(),
        job.merge_script_path().display(),
        job.submit_script_path().display()
    );
    eprintln!("logs go to {}/", job.slurm_dir().display());
    match sbatch {
        None => {
            eprintln!(
                "submit with:\n  {}\nthen follow with:\n  ibsweep status {}",
                quoted(&job.submit_script_path()),
                quoted(&job.out)
            );
        }
        Some(sbatch) => {
            let (array, merge) = job.submit(&sbatch)?;
            eprintln!(
                "submitted array job {array} (tasks {}) and merge job {merge} ({})",
                slurm::array_spec(job.shards, job.max_parallel),
                slurm::dependency_arg(&array)
            );
            eprintln!(
                "follow with:  squeue -j {array},{merge}   ibsweep status {}",
                quoted(&job.out)
            );
            println!("array_job_id={array}");
            println!("merge_job_id={merge}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The job of `args` (options validated; `--out` created and resolved).
fn job_of(args: &Args, sweep: &Sweep) -> anyhow::Result<SlurmJob> {
    let sweep_path = args
        .sweep
        .canonicalize()
        .with_context(|| format!("resolving {}", args.sweep.display()))?;
    let exe = std::env::current_exe().context("finding the ibsweep binary")?;
    if !exe.is_file() {
        bail!(
            "the running ibsweep binary {} no longer exists (rebuilt?); run the new one",
            exe.display()
        );
    }
    let mut job = SlurmJob {
        exe,
        sweep: sweep_path,
        out: PathBuf::new(),
        name: sweep.name.clone(),
        shards: args.shards,
        cpus_per_task: args.cpus_per_task,
        time: args.time.clone(),
        merge_time: Some(args.merge_time.clone()),
        partition: args.partition.clone(),
        max_parallel: args.max_parallel,
        extra: args.sbatch_options.clone(),
        // the tasks must accept the size this command accepted (`--force` or a larger
        // `--max-cases`); within `run`'s default limit they need no option
        max_cases: (sweep.len() > super::check::DEFAULT_MAX_CASES).then_some(sweep.len()),
    };
    // check the options before creating anything
    job.out = std::path::absolute(&args.out)
        .with_context(|| format!("resolving {}", args.out.display()))?;
    job.validate()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    job.out = args
        .out
        .canonicalize()
        .with_context(|| format!("resolving {}", args.out.display()))?;
    Ok(job)
}

/// How the cases spread over the shards, and the longest shard's duration.
fn print_shards(job: &SlurmJob, name: &str, total: usize, est: &ShardEstimate, rate: &Rate) {
    let (longest, empty) = ((est.longest_cases, est.longest_seconds), est.empty);
    let source = rate.describe();
    eprintln!(
        "campaign `{}`: {total} cases in {} shard{} (about {} per shard), {} CPU{} per task",
        name,
        job.shards,
        if job.shards == 1 { "" } else { "s" },
        total.div_ceil(job.shards),
        job.cpus_per_task,
        if job.cpus_per_task == 1 { "" } else { "s" }
    );
    if empty > 0 {
        eprintln!(
            "warning: {empty} of the {} shards have no case (more shards than cases)",
            job.shards
        );
    }
    eprintln!(
        "longest shard: {} cases, about {} ({source}){}",
        longest.0,
        duration(longest.1),
        job.time
            .as_ref()
            .map(|t| format!(" (--time {t})"))
            .unwrap_or_default()
    );
    if job.time.is_none() && longest.1 > 0.0 {
        // twice the estimate, in whole minutes: the estimate is ±30 % on an idle node
        let minutes = (2.0 * longest.1 / 60.0).ceil().max(1.0) as u64;
        eprintln!(
            "no --time given (the partition's default applies): --time {}:{:02}:00 is twice \
             that estimate",
            minutes / 60,
            minutes % 60
        );
    }
}

/// A path as one shell word (for the commands we print).
fn quoted(p: &std::path::Path) -> String {
    let s = p.display().to_string();
    if s.bytes()
        .all(|b| b.is_ascii_alphanumeric() || b"/._-+,:=@".contains(&b))
    {
        s
    } else {
        slurm::shell_quote(&s)
    }
}

fn duration(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Campaign folder (shared by all shards).
    pub dir: PathBuf,
}

/// Exit 0 when every case is done (or unstable), 4 when the summary was written without
/// some cases (failed, interrupted or never run).
pub fn merge(args: MergeArgs) -> anyhow::Result<ExitCode> {
    let r = slurm::merge(&args.dir)?;
    let summary = crate::campaign::folder::merged_summary_path(&args.dir);
    crate::say!(
        "merged {} of {} cases → {}",
        r.merged,
        r.cases,
        summary.display()
    )?;
    for (k, n) in &r.counts {
        crate::say!("  {k:<9} {n}")?;
    }
    for (id, reason) in &r.failures {
        crate::say!("  failed {id}: {reason}")?;
    }
    for p in &r.shards {
        crate::say!("  {}", p.describe())?;
    }
    let unfinished = r.unfinished_shards();
    if !unfinished.is_empty() {
        let list: Vec<String> = unfinished.iter().map(|i| i.to_string()).collect();
        let script = args.dir.join(slurm::SLURM_DIR).join(slurm::ARRAY_SCRIPT);
        crate::say!(
            "shards with cases left: {}; resubmit them (finished cases are skipped) with\n  \
             sbatch --array={} {}\nand merge again with `ibsweep merge {}`",
            list.join(", "),
            list.join(","),
            quoted(&script),
            quoted(&args.dir)
        )?;
    }
    Ok(if r.complete() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(4)
    })
}
