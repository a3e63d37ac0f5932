//! `ibsweep fit`: train a surrogate network on columns of a table, cross-validate it and the
//! smartcore baselines on the same folds, print the CV table, write the model file and a
//! parity plot of the network's out-of-fold predictions. The study itself (dataset checks,
//! report text, figures, out-of-fold table) is [`crate::surrogate::study`].

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};

use crate::output::frame;
use crate::surrogate::pipeline::default_candidates;
use crate::surrogate::{
    ALL_BASELINES, Activation, ArchitectureChoice, FitOptions, InputSpec, Optimizer, ScalingKind,
    TrainConfig, fit_and_cross_validate, study,
};
use polars::prelude::DataFrame;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Table to learn from (Parquet), e.g. a campaign's summary.parquet.
    #[arg(long)]
    pub table: PathBuf,
    /// Input columns, comma-separated, e.g. L,K,Kb.
    #[arg(long, value_delimiter = ',', required = true)]
    pub inputs: Vec<String>,
    /// Target column(s), comma-separated; several targets train one multi-output network.
    #[arg(long, value_delimiter = ',', required = true)]
    pub target: Vec<String>,
    /// Hidden-layer widths, e.g. 10 or 9,9,9. Without it the widths are chosen by nested
    /// cross-validation among --candidates.
    #[arg(long, value_delimiter = ',', value_parser = super::check::count)]
    pub arch: Option<Vec<usize>>,
    /// Candidate architectures for the nested choice, `;`-separated, e.g. "5;10;9,9,9".
    #[arg(long)]
    pub candidates: Option<String>,
    /// Inputs used through their natural logarithm (comma-separated), e.g. Kb.
    #[arg(long, value_delimiter = ',')]
    pub log_inputs: Vec<String>,
    /// Cross-validation folds.
    #[arg(long, default_value_t = 5, value_parser = super::check::folds)]
    pub folds: usize,
    /// Targets fitted through their natural logarithm (positive targets spanning decades);
    /// predictions and metrics stay in the target's units.
    #[arg(long, value_delimiter = ',')]
    pub log_targets: Vec<String>,
    /// Folds of the inner CV that chooses the architecture inside each outer training fold.
    #[arg(long, default_value_t = 4, value_parser = super::check::folds)]
    pub inner_folds: usize,
    /// Repeats of the k-fold partition (repeated k-fold).
    #[arg(long, default_value_t = 1, value_parser = super::check::count)]
    pub repeats: usize,
    /// Hidden activation: sigmoid (the thesis's eq. 6.2), tanh or relu.
    #[arg(long, default_value = "tanh")]
    pub activation: Activation,
    /// Scaling of inputs and targets: minmax ([0, 1], eq. 6.5) or standard.
    #[arg(long, default_value = "minmax")]
    pub scaling: ScalingKind,
    /// Optimiser: lm (Levenberg–Marquardt), adam, or auto (LM for small nets).
    #[arg(long, default_value = "auto")]
    pub optimizer: Optimizer,
    /// Random initialisations per training; the best on the validation rows is kept.
    #[arg(long, default_value_t = 3, value_parser = super::check::count)]
    pub restarts: usize,
    /// Seed of folds, validation splits and initial weights.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Leave out rows whose target is missing (failed cases) instead of refusing.
    #[arg(long)]
    pub drop_missing: bool,
    /// Keep only rows where COLUMN OP VALUE holds, OP one of = != < <= > >=, e.g.
    /// --filter status=done --filter 'L<0.3' (repeatable; all must hold).
    #[arg(long = "filter", value_name = "COLUMN OP VALUE")]
    pub filters: Vec<String>,
    /// Skip the smartcore baselines.
    #[arg(long)]
    pub no_baselines: bool,
    /// Nominal coverage of the prediction interval stored with the model (the k-fold
    /// ensemble's spread, calibrated split-conformally on the out-of-fold residuals).
    #[arg(long, default_value_t = 0.9)]
    pub interval: f64,
    /// Model file to write (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// Parity plot (PNG) of out-of-fold predictions; default: next to --out. With several
    /// targets, one file per target with the target's name appended.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Also write the out-of-fold predictions (.parquet or .csv): the source row, the raw
    /// inputs, each target and `<target>_oof` from the network and every baseline (first
    /// repeat), e.g. to judge the fit within one level of an input.
    #[arg(long)]
    pub oof_out: Option<PathBuf>,
}

fn parse_candidates(text: &str) -> anyhow::Result<Vec<Vec<usize>>> {
    text.split(';')
        .map(|arch| {
            arch.split(',')
                .map(|w| {
                    w.trim()
                        .parse::<usize>()
                        .ok()
                        .filter(|&w| w > 0)
                        .with_context(|| format!("--candidates: `{w}` is not a positive width"))
                })
                .collect()
        })
        .collect()
}

/// `model.json` → `model.parity.png`, or `model.<target>.parity.png` with several targets.
fn plot_path(args: &Args, target: &str) -> PathBuf {
    let several = args.target.len() > 1;
    match &args.plot {
        Some(p) if !several => p.clone(),
        Some(p) => {
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
            p.with_file_name(format!("{stem}.{target}.png"))
        }
        None => {
            let stem = args
                .out
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "model".into());
            let name = if several {
                format!("{stem}.{target}.parity.png")
            } else {
                format!("{stem}.parity.png")
            };
            args.out.with_file_name(name)
        }
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // checked before the fit, which can take minutes
    check_args(&args)?;
    let (table, source) = load_table(&args)?;
    let inputs: Vec<InputSpec> = args
        .inputs
        .iter()
        .map(|name| InputSpec {
            name: name.clone(),
            log: args.log_inputs.contains(name),
        })
        .collect();
    let ds = study::checked_dataset(
        &table,
        &source,
        &inputs,
        &args.target,
        &args.log_targets,
        args.drop_missing,
    )?;
    if !ds.dropped_rows.is_empty() {
        eprintln!(
            "left out {} rows with a missing target (rows {:?})",
            ds.dropped_rows.len(),
            ds.dropped_rows
        );
    }
    let opts = fit_options(&args)?;
    let started = std::time::Instant::now();
    let outcome = fit_and_cross_validate(&ds, &opts)?;
    let seconds = started.elapsed().as_secs_f64();

    let setup = study::StudySetup {
        source: &source,
        inputs: &inputs,
        folds: args.folds,
        repeats: args.repeats,
        seed: args.seed,
        seconds,
    };
    print!("{}", study::fit_report(&ds, &setup, &outcome));
    outcome.model.save(&args.out)?;
    println!("model → {}", args.out.display());
    for path in study::write_parity_figures(&table, &ds, &setup, &outcome, |t| plot_path(&args, t))?
    {
        println!("parity plot → {}", path.display());
    }
    if let Some(path) = &args.oof_out {
        study::write_oof(path, &table, &ds, &outcome)?;
        println!("out-of-fold predictions → {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The options' consistency: output names, log inputs among the inputs, positive widths,
/// no column given twice or as both an input and a target.
fn check_args(args: &Args) -> anyhow::Result<()> {
    if let Some(path) = &args.oof_out
        && !matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("parquet" | "csv")
        )
    {
        bail!(
            "--oof-out {}: use a .parquet or .csv file name",
            path.display()
        );
    }
    for name in &args.log_inputs {
        if !args.inputs.contains(name) {
            bail!(
                "--log-inputs: `{name}` is not one of --inputs ({})",
                args.inputs.join(",")
            );
        }
    }
    for (option, names) in [("--inputs", &args.inputs), ("--target", &args.target)] {
        for (i, name) in names.iter().enumerate() {
            if names[..i].contains(name) {
                bail!(
                    "{option}: `{name}` is given twice ({}); give it once",
                    names.join(",")
                );
            }
        }
    }
    if let Some(name) = args.target.iter().find(|t| args.inputs.contains(t)) {
        bail!("`{name}` is both an input (--inputs) and a target (--target)");
    }
    if let Some(arch) = &args.arch
        && (arch.is_empty() || arch.contains(&0))
    {
        bail!("--arch: widths must be positive, e.g. --arch 10 or --arch 9,9,9");
    }
    Ok(())
}

/// The table, its `--filter` rows kept, and its name for messages.
fn load_table(args: &Args) -> anyhow::Result<(DataFrame, String)> {
    let mut source = args.table.display().to_string();
    let mut table = frame::read_table(&args.table)?;
    if !args.filters.is_empty() {
        let before = table.height();
        table = filter_rows(&table, &source, &args.filters)?;
        eprintln!(
            "--filter {}: kept {} of {before} rows",
            args.filters.join(" --filter "),
            table.height()
        );
        source = format!("{source} [{}]", args.filters.join(", "));
    }
    Ok((table, source))
}

fn fit_options(args: &Args) -> anyhow::Result<FitOptions> {
    let architecture = match (&args.arch, &args.candidates) {
        (Some(arch), _) => ArchitectureChoice::Fixed(arch.clone()),
        (None, Some(text)) => ArchitectureChoice::Select(parse_candidates(text)?),
        (None, None) => ArchitectureChoice::Select(default_candidates()),
    };
    Ok(FitOptions {
        train: TrainConfig {
            activation: args.activation,
            optimizer: args.optimizer,
            restarts: args.restarts,
            ..TrainConfig::default()
        },
        architecture,
        scaling: args.scaling,
        folds: args.folds,
        repeats: args.repeats,
        inner_folds: args.inner_folds,
        seed: args.seed,
        baselines: if args.no_baselines {
            Vec::new()
        } else {
            ALL_BASELINES.to_vec()
        },
        interval_level: args.interval,
    })
}

/// The rows of `table` where every `COLUMN OP VALUE` holds (text compared as text, numbers
/// numerically, booleans as true/false; a null never passes).
fn filter_rows(table: &DataFrame, source: &str, filters: &[String]) -> anyhow::Result<DataFrame> {
    let conditions = super::filter::parse_all(filters)?;
    let kept =
        super::filter::filter(table, &conditions).with_context(|| format!("{source}: --filter"))?;
    if kept.height() == 0 {
        bail!(
            "{source}: no row passes --filter {}",
            filters.join(" --filter ")
        );
    }
    Ok(kept)
}
