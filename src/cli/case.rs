//! `ibsweep case`: run one case of a scene (or a case file) into a folder.

use crate::case::snapshots::FieldOptions;
use crate::case::{CaseSpec, CostInfo, Outcome, RunOptions, run_case};
use crate::scene::{case_file, scene};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene name (see `ibsweep scenes`) or a case file (`scene = "…"` and a [params] table).
    #[arg(required_unless_present = "from", conflicts_with = "from")]
    pub scene: Option<String>,
    /// Rerun a campaign's case exactly, from its folder (runs/X/cases/<id>, read from its
    /// case.json): same scene, parameters and id; --set still applies on top.
    #[arg(long, value_name = "CASE_DIR")]
    pub from: Option<PathBuf>,
    /// Override a parameter, e.g. --set Kb=0.01 --set nx=256 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Output folder (time series, summary, evolution figure, checkpoints while running).
    #[arg(long)]
    pub out: PathBuf,
    /// Wall-clock seconds between checkpoints.
    #[arg(long, default_value_t = 10.0, value_parser = super::check::seconds)]
    pub checkpoint_seconds: f64,
    /// Write field snapshots into OUT/fields/: `png` (vorticity heatmap with 15
    /// stream-function lines and the bodies), `vtk` (ParaView: flow_t<time>.vtr with
    /// velocity, pressure, vorticity and stream function, bodies_t<time>.vtp, and the
    /// series fields.pvd), or `png,vtk`.
    #[arg(long, value_name = "FORMATS")]
    pub fields: Option<String>,
    /// Time between field snapshots (in the scene's time unit; rounded to whole steps;
    /// t = 0 and t_end are always included). Default: `frames` snapshots evenly spread
    /// over the run, like the evolution figure (t = 0, t_end/6, …, t_end for 7 frames).
    #[arg(long, value_name = "TIME", requires = "fields", value_parser = super::check::time)]
    pub field_interval: Option<f64>,
    /// Threads for this case (default: all cores): the FFT rows and the u/v solves of each
    /// step are shared among them. The results are bitwise the same for any count.
    #[arg(long, value_parser = super::check::jobs)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub memory: super::check::Memory,
}

/// Resolve a scene name or case file plus `--set` overrides into a validated case.
pub fn resolve(scene_or_file: &str, sets: &[String]) -> anyhow::Result<CaseSpec> {
    // a campaign case's own record (what `--from` reads), not a TOML case file
    if scene_or_file.ends_with(".json") {
        let dir = std::path::Path::new(scene_or_file)
            .parent()
            .unwrap_or(std::path::Path::new("."));
        return from_case_dir(dir, sets);
    }
    let (name, mut params) =
        if scene_or_file.ends_with(".toml") || std::path::Path::new(scene_or_file).is_file() {
            let text = std::fs::read_to_string(scene_or_file)
                .with_context(|| format!("reading {scene_or_file}"))?;
            let (def, p) = case_file(&text, scene_or_file)?;
            (def.name, p)
        } else {
            let def = scene(scene_or_file)?;
            (def.name.clone(), def.defaults)
        };
    params.apply_text(sets)?;
    let spec = CaseSpec {
        scene: name,
        params,
    };
    spec.build()?; // every check that can be made before the run
    Ok(spec)
}

/// The case a campaign case folder's `case.json` describes, checked to give the folder's id.
pub fn from_case_dir(dir: &std::path::Path, sets: &[String]) -> anyhow::Result<CaseSpec> {
    let path = crate::campaign::folder::case_record_path(dir);
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "reading {} (--from takes a case folder of a campaign, runs/<campaign>/cases/<id>)",
            path.display()
        )
    })?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let name = v["scene"]
        .as_str()
        .with_context(|| format!("{}: no `scene`", path.display()))?;
    let given: crate::scene::Params = serde_json::from_value(v["params"].clone())
        .with_context(|| format!("{}: `params`", path.display()))?;
    let def = scene(name)?;
    let mut params = def.defaults.clone();
    params.apply_values(given.values())?;
    let spec = CaseSpec {
        scene: def.name.clone(),
        params,
    };
    let recorded = v["case_id"].as_str().unwrap_or("");
    if sets.is_empty() && spec.id() != recorded {
        anyhow::bail!(
            "{}: its parameters give case id {}, not the recorded {recorded} (written by an \
             ibsweep of another result version?)",
            path.display(),
            spec.id()
        );
    }
    let mut spec = spec;
    spec.params.apply_text(sets)?;
    spec.build()?;
    Ok(spec)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let fields = args
        .fields
        .as_deref()
        .map(|f| FieldOptions::parse(f, args.field_interval))
        .transpose()?;
    args.memory.apply();
    let spec = match (&args.from, &args.scene) {
        (Some(dir), _) => from_case_dir(dir, &args.sets)?,
        (None, Some(scene)) => resolve(scene, &args.sets)?,
        (None, None) => anyhow::bail!("give a scene, a case file or --from CASE_DIR"),
    };
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let bar = progress_bar(&spec)?;
    let opts = RunOptions {
        checkpoint_every: Duration::from_secs_f64(args.checkpoint_seconds),
        fields,
        ..Default::default()
    };
    let id = spec.id();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    crate::campaign::folder::write_case_record(&args.out, &id, &spec.scene, &spec.params)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or_else(super::cores))
        .build()
        .context("starting the case's threads")?;
    let (outcome, cost) = pool.install(|| {
        run_case(&spec, &id, &args.out, &opts, &stop, |s, _| {
            bar.set_position(s)
        })
    })?;
    bar.finish_and_clear();
    Ok(report(&args, outcome, &cost))
}

/// A progress bar over the case's steps, prefixed with its scene and id.
fn progress_bar(spec: &CaseSpec) -> anyhow::Result<ProgressBar> {
    let bar = ProgressBar::new(spec.total_steps()?);
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} steps  {per_sec}  eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("{} {}", spec.scene, spec.id()));
    Ok(bar)
}

/// Say how the case ended and where its outputs are; the exit code: 0 finished,
/// 3 unstable, 130 interrupted.
fn report(args: &Args, outcome: Outcome, cost: &CostInfo) -> ExitCode {
    match outcome {
        Outcome::Finished(_) => {
            println!(
                "done: {} steps in {:.1} s → {}/summary.parquet, timeseries.parquet, evolution.png",
                cost.steps,
                cost.wall_seconds,
                args.out.display()
            );
            if args.fields.is_some() {
                println!("field snapshots → {}", args.out.join("fields").display());
            }
            ExitCode::SUCCESS
        }
        Outcome::Unstable(e, _) => {
            println!(
                "unstable: {e}\n{}\n(summary and time series up to the failure are in {})",
                e.remedy(),
                args.out.display()
            );
            ExitCode::from(3)
        }
        Outcome::Interrupted => {
            println!(
                "interrupted: checkpoint written; run the same command again to resume:\n  {}",
                resume_command(args)
            );
            ExitCode::from(130)
        }
    }
}

/// The command that resumes an interrupted case.
fn resume_command(args: &Args) -> String {
    format!(
        "ibsweep case {} {} --out {}{}",
        match (&args.from, &args.scene) {
            (Some(d), _) => format!("--from {}", d.display()),
            (None, s) => s.clone().unwrap_or_default(),
        },
        args.sets
            .iter()
            .map(|s| format!("--set {s}"))
            .collect::<Vec<_>>()
            .join(" "),
        args.out.display(),
        match (&args.fields, args.field_interval) {
            (Some(f), Some(t)) => format!(" --fields {f} --field-interval {t}"),
            (Some(f), None) => format!(" --fields {f}"),
            _ => String::new(),
        }
    )
}
