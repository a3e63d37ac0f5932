//! `ibsweep fit`: train a surrogate network on columns of a table, cross-validate it and the
//! smartcore baselines on the same folds, print the CV table, write the model file and a
//! parity plot of the network's out-of-fold predictions.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};

use crate::output::{Table, frame, write_csv, write_parquet};
use crate::surrogate::pipeline::{architecture_label, default_candidates};
use crate::surrogate::report::cv_table;
use crate::surrogate::{
    ALL_BASELINES, Activation, ArchitectureChoice, Dataset, FitOptions, InputSpec, Optimizer,
    ScalingKind, TrainConfig, fit_and_cross_validate,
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
            anyhow::bail!(
                "--log-inputs: `{name}` is not one of --inputs ({})",
                args.inputs.join(",")
            );
        }
    }
    if let Some(arch) = &args.arch
        && (arch.is_empty() || arch.contains(&0))
    {
        anyhow::bail!("--arch: widths must be positive, e.g. --arch 10 or --arch 9,9,9");
    }
    let mut source = args.table.display().to_string();
    let mut table = frame::read_frame(&args.table)?;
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
    let inputs: Vec<InputSpec> = args
        .inputs
        .iter()
        .map(|name| InputSpec {
            name: name.clone(),
            log: args.log_inputs.contains(name),
        })
        .collect();
    let ds = Dataset::from_frame(&table, &source, &inputs, &args.target, args.drop_missing)?
        .with_log_targets(&args.log_targets)?;
    // A constant input carries no information and scales to nothing: refuse it by name.
    for (j, spec) in inputs.iter().enumerate() {
        let (lo, hi) = ds.input_ranges[j];
        if lo == hi {
            bail!(
                "--inputs: column `{}` of {source} is constant ({lo} in all {} rows), so a \
                 model cannot learn from it; leave it out of --inputs (or --filter to rows \
                 where it varies)",
                spec.name,
                ds.rows()
            );
        }
    }
    if !ds.dropped_rows.is_empty() {
        eprintln!(
            "left out {} rows with a missing target (rows {:?})",
            ds.dropped_rows.len(),
            ds.dropped_rows
        );
    }
    let architecture = match (&args.arch, &args.candidates) {
        (Some(arch), _) => ArchitectureChoice::Fixed(arch.clone()),
        (None, Some(text)) => ArchitectureChoice::Select(parse_candidates(text)?),
        (None, None) => ArchitectureChoice::Select(default_candidates()),
    };
    let opts = FitOptions {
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
    };
    let started = std::time::Instant::now();
    let outcome = fit_and_cross_validate(&ds, &opts)?;
    let seconds = started.elapsed().as_secs_f64();

    let model = &outcome.model;
    let report = &model.training.report;
    println!(
        "{} rows of {} · inputs {} · {}-fold CV × {} repeat(s), seed {} · {:.1} s",
        ds.rows(),
        source,
        inputs
            .iter()
            .map(|s| if s.log {
                format!("ln({})", s.name)
            } else {
                s.name.clone()
            })
            .collect::<Vec<_>>()
            .join(", "),
        args.folds,
        args.repeats,
        args.seed,
        seconds
    );
    let fitted_as: Vec<&str> = ds
        .targets
        .iter()
        .zip(&ds.log_targets)
        .filter(|(_, log)| **log)
        .map(|(t, _)| t.as_str())
        .collect();
    if !fitted_as.is_empty() {
        println!(
            "fitted to ln({}); metrics below are in the target's own units",
            fitted_as.join("), ln(")
        );
    }
    println!();
    print!("{}", cv_table(&outcome));
    println!();
    print!("{}", crate::surrogate::report::count_notes(&outcome));
    if let Some(iv) = &model.interval {
        for (j, t) in model.targets.iter().enumerate() {
            println!(
                "prediction interval {t}: nominal {:.0} %, measured out-of-fold coverage {:.1} % of {} rows \
                 ({}-fold ensemble mean ± {:.3} × (spread + {:.3e}){})",
                100.0 * iv.level,
                100.0 * iv.oof_coverage[j],
                iv.rows,
                model.ensemble.len(),
                iv.quantile[j],
                iv.floor[j],
                if model.log_targets[j] { ", on ln" } else { "" }
            );
        }
    }
    if !outcome.chosen_per_split.is_empty() {
        let labels: Vec<String> = outcome
            .chosen_per_split
            .iter()
            .map(|h| architecture_label(h))
            .collect();
        println!(
            "architecture chosen by the inner CV of each outer fold: {}",
            labels.join(", ")
        );
    }
    if let Some(sel) = &model.training.architecture_selection {
        let scores: Vec<String> = sel
            .candidates
            .iter()
            .map(|(h, s)| format!("{} {:.3e}", architecture_label(h), s))
            .collect();
        println!(
            "final model's architecture by {}-fold CV on all rows (MSE/variance): {} → {}",
            sel.folds,
            scores.join(", "),
            architecture_label(&sel.chosen)
        );
    }
    println!(
        "final model: {} {} ({} parameters), {} on {} rows + {} validation rows, {} epochs (kept {}), stop: {}",
        architecture_label(&model.architecture.hidden),
        model.architecture.hidden_activation.name(),
        report.parameters,
        report.optimizer.name(),
        report.train_rows,
        report.validation_rows,
        report.epochs,
        report.best_epoch,
        report.stop_reason
    );
    for (t, m) in model.targets.iter().zip(&model.training.in_sample) {
        println!(
            "  in-sample (its own training rows, not a test score) {t}: R² {} · thesis R² {} · MSE {:.4e}",
            m.r2.map_or("n/a".into(), |v| format!("{v:.4}")),
            m.r2_thesis.map_or("n/a".into(), |v| format!("{v:.4}")),
            m.mse
        );
    }
    model.save(&args.out)?;
    println!("model → {}", args.out.display());
    // The final model's predictions of its own rows (drawn apart from the held-out ones),
    // and the inputs with few levels, for per-level panels.
    let input_values: Vec<Vec<f64>> = inputs
        .iter()
        .map(|s| frame::f64_values(&table, &s.name))
        .collect::<Result<_, _>>()?;
    let raw = nalgebra::DMatrix::from_fn(ds.rows(), inputs.len(), |i, k| {
        input_values[k][ds.source_rows[i]]
    });
    let in_sample = model.predict_raw(&raw, &source)?;
    let level_candidates: Vec<(String, Vec<String>)> = inputs
        .iter()
        .filter_map(|s| {
            let v = frame::f64_values(&table, &s.name).ok()?;
            let rows: Vec<f64> = ds.source_rows.iter().map(|&i| v[i]).collect();
            Some((s.name.clone(), crate::plot::level_names(&rows)))
        })
        .collect();
    for (j, target) in ds.targets.iter().enumerate() {
        let path = plot_path(&args, target);
        let targets: Vec<f64> = ds.y_original.column(j).iter().copied().collect();
        let predictions: Vec<f64> = outcome
            .network_cv
            .oof_first_repeat
            .column(j)
            .iter()
            .copied()
            .collect();
        let fitted = if ds.log_targets[j] { " on ln" } else { "" };
        let title = format!(
            "{target}: surrogate {}{fitted} against the simulations",
            outcome.network_cv.model
        );
        let training: Vec<f64> = in_sample.column(j).iter().copied().collect();
        let dominant = crate::plot::dominant_level(&targets, &level_candidates);
        let quantity = crate::plot::tables::quantity_label(target);
        let footer = format!(
            "{source} · inputs {} · {}-fold CV, seed {}",
            args.inputs.join(", "),
            args.folds,
            args.seed
        );
        let figure = crate::plot::Parity {
            title: &title,
            quantity: &quantity,
            targets: &targets,
            held_out: &predictions,
            training: Some(&training),
            levels: dominant.map(|(n, l)| (n.as_str(), l.as_slice())),
            footer: Some(&footer),
        };
        write_parity(&path, &figure)?;
        println!("parity plot → {}", path.display());
    }
    if let Some(path) = &args.oof_out {
        write_oof(path, &table, &ds, &outcome)?;
        println!("out-of-fold predictions → {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The out-of-fold table: one row per data row, raw inputs from the (filtered) table.
fn write_oof(
    path: &Path,
    table: &DataFrame,
    ds: &Dataset,
    outcome: &crate::surrogate::FitOutcome,
) -> anyhow::Result<()> {
    let rows = &ds.source_rows;
    let mut out = Table::new();
    out.add_column(
        "source_row",
        rows.iter().map(|&r| r as i64).collect::<Vec<i64>>(),
    )?;
    for spec in &ds.inputs {
        let col = frame::f64_values(table, &spec.name)?;
        out.add_column(
            &spec.name,
            rows.iter().map(|&r| col[r]).collect::<Vec<f64>>(),
        )?;
    }
    for (j, target) in ds.targets.iter().enumerate() {
        let values: Vec<f64> = ds.y_original.column(j).iter().copied().collect();
        out.add_column(target, values)?;
        for model in std::iter::once(&outcome.network_cv).chain(&outcome.baselines_cv) {
            let name = if std::ptr::eq(model, &outcome.network_cv) {
                format!("{target}_oof")
            } else {
                format!("{target}_oof_{}", model.model)
            };
            let values: Vec<f64> = model.oof_first_repeat.column(j).iter().copied().collect();
            out.add_column(&name, values)?;
        }
    }
    match path.extension().and_then(|e| e.to_str()) {
        Some("parquet") => write_parquet(&out, path)?,
        Some("csv") => write_csv(&out, path)?,
        _ => bail!(
            "--oof-out {}: use a .parquet or .csv file name",
            path.display()
        ),
    }
    Ok(())
}

/// The rows of `table` where every `COLUMN OP VALUE` holds (text compared as text, numbers
/// numerically, booleans as true/false; a null never passes).
fn filter_rows(table: &DataFrame, source: &str, filters: &[String]) -> anyhow::Result<DataFrame> {
    let conditions = filters
        .iter()
        .map(|f| frame::Condition::parse(f).map_err(|e| anyhow::anyhow!("--filter {e}")))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let kept = frame::filter(table, &conditions).with_context(|| format!("{source}: --filter"))?;
    if kept.height() == 0 {
        bail!(
            "{source}: no row passes --filter {}",
            filters.join(" --filter ")
        );
    }
    Ok(kept)
}

fn write_parity(path: &Path, figure: &crate::plot::Parity<'_>) -> anyhow::Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    crate::plot::parity_figure(path, figure)?;
    Ok(())
}
