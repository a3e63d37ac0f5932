//! `ibsweep predict`: evaluate a saved surrogate model at one point (`--set NAME=VALUE` for
//! every input) or for every row of a table (`--table IN --out OUT`, the input table with a
//! `<target>_pred` column appended per target, and `extrapolated` / `extrapolated_inputs`
//! naming the rows whose inputs lie outside the training ranges).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};

use crate::output::frame;
use crate::surrogate::SurrogateModel;
use crate::surrogate::model::IntervalPrediction;
use polars::prelude::{IntoColumn, NamedFrom, PlSmallStr, Series};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Model file written by `ibsweep fit`.
    #[arg(long)]
    pub model: PathBuf,
    /// An input value, e.g. --set L=0.2 --set K=16 --set Kb=0.01 (one per input).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// Table of inputs (Parquet) to predict row by row.
    #[arg(long, conflicts_with = "sets", requires = "out")]
    pub table: Option<PathBuf>,
    /// Output table (.parquet or .csv): the input table plus `<target>_pred` columns, and
    /// `extrapolated` (true where an input is outside its training range) with
    /// `extrapolated_inputs` (which ones).
    #[arg(long, requires = "table")]
    pub out: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let model = SurrogateModel::load(&args.model)?;
    match (&args.table, &args.out) {
        (Some(input), Some(output)) => predict_table(&model, input, output)?,
        _ => predict_point(&model, &args)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// `--table IN --out OUT`: the input table plus the prediction columns of every target,
/// and `extrapolated` / `extrapolated_inputs`, with a warning when any row is outside the
/// training ranges.
fn predict_table(model: &SurrogateModel, input: &Path, output: &Path) -> anyhow::Result<()> {
    let mut table = frame::read_parquet(input)?;
    let source = input.display().to_string();
    let raw = model.raw_table(&table, &source)?;
    let mut columns = prediction_columns(model, &table, &raw, &source)?;
    let (flags, names) = extrapolation_columns(model, &raw, &source);
    for (name, values) in columns.drain(..) {
        add_column(
            &mut table,
            input,
            Series::new(PlSmallStr::from_str(&name), values),
        )?;
    }
    add_column(&mut table, input, Series::new("extrapolated".into(), flags))?;
    add_column(
        &mut table,
        input,
        Series::new("extrapolated_inputs".into(), names),
    )?;
    match output.extension().and_then(|e| e.to_str()) {
        Some("parquet") => frame::write_parquet(&table, output)?,
        Some("csv") => frame::write_csv(&table, output)?,
        _ => bail!(
            "--out {}: use a .parquet or .csv file name",
            output.display()
        ),
    }
    println!(
        "{} rows → {} ({})",
        table.height(),
        output.display(),
        model
            .targets
            .iter()
            .map(|t| format!("{t}_pred"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// `<target>_pred` and, with an ensemble, `<target>_mean`, `_lo`, `_hi`, per target.
fn prediction_columns(
    model: &SurrogateModel,
    table: &polars::prelude::DataFrame,
    raw: &nalgebra::DMatrix<f64>,
    source: &str,
) -> anyhow::Result<Vec<(String, Vec<f64>)>> {
    let pred = model.predict_table(table, source)?;
    let intervals = model.predict_interval_raw(raw, source)?;
    let mut columns = Vec::new();
    for (j, target) in model.targets.iter().enumerate() {
        columns.push((
            format!("{target}_pred"),
            pred.column(j).iter().copied().collect::<Vec<f64>>(),
        ));
        if let Some(rows) = &intervals {
            let pick = |f: fn(&IntervalPrediction) -> f64| -> Vec<f64> {
                rows.iter().map(|r| f(&r[j])).collect()
            };
            columns.push((format!("{target}_mean"), pick(|p| p.mean)));
            columns.push((format!("{target}_lo"), pick(|p| p.lower)));
            columns.push((format!("{target}_hi"), pick(|p| p.upper)));
        }
    }
    Ok(columns)
}

/// Per row: whether any input is outside its training range, and which (comma-separated);
/// a warning on stderr lists the first few such rows.
fn extrapolation_columns(
    model: &SurrogateModel,
    raw: &nalgebra::DMatrix<f64>,
    source: &str,
) -> (Vec<bool>, Vec<String>) {
    let mut flags = Vec::with_capacity(raw.nrows());
    let mut names = Vec::with_capacity(raw.nrows());
    let mut examples = Vec::new();
    for i in 0..raw.nrows() {
        let row: Vec<f64> = raw.row(i).iter().copied().collect();
        let outside = model.extrapolations(&row);
        let inputs: Vec<&str> = model
            .inputs
            .iter()
            .zip(&model.input_ranges)
            .zip(&row)
            .filter(|((_, (lo, hi)), v)| **v < *lo || **v > *hi)
            .map(|((s, _), _)| s.name.as_str())
            .collect();
        if !outside.is_empty() && examples.len() < 3 {
            examples.push(format!("row {i}: {}", outside.join(", ")));
        }
        flags.push(!outside.is_empty());
        names.push(inputs.join(","));
    }
    let n = flags.iter().filter(|f| **f).count();
    if n > 0 {
        eprintln!(
            "warning: extrapolating in {n} of {} rows of {source} (column `extrapolated`): {}{}",
            flags.len(),
            examples.join("; "),
            if n > examples.len() { "; …" } else { "" }
        );
    }
    (flags, names)
}

fn add_column(
    table: &mut polars::prelude::DataFrame,
    input: &Path,
    column: Series,
) -> anyhow::Result<()> {
    if table.column(column.name().as_str()).is_ok() {
        bail!(
            "{}: already has a column `{}`",
            input.display(),
            column.name()
        );
    }
    table.with_column(column.into_column())?;
    Ok(())
}

/// `--set NAME=VALUE` lines as numbers, each name once.
fn parse_sets(sets: &[String]) -> anyhow::Result<BTreeMap<String, f64>> {
    let mut values = BTreeMap::new();
    for s in sets {
        let (name, value) = s
            .split_once('=')
            .with_context(|| format!("--set {s}: expected NAME=VALUE"))?;
        let value: f64 = value
            .trim()
            .parse()
            .with_context(|| format!("--set {s}: `{value}` is not a number"))?;
        if values.insert(name.trim().to_string(), value).is_some() {
            bail!("--set: `{name}` given twice");
        }
    }
    Ok(values)
}

/// `--set`: one prediction per target, with its interval when the model has an ensemble.
fn predict_point(model: &SurrogateModel, args: &Args) -> anyhow::Result<()> {
    if args.sets.is_empty() {
        bail!(
            "give every input with --set NAME=VALUE ({}), or --table IN --out OUT",
            model.input_names().join(", ")
        );
    }
    let values = parse_sets(&args.sets)?;
    let out = model.predict_named(&values)?;
    let raw: Vec<f64> = model.input_names().iter().map(|n| values[*n]).collect();
    for warning in model.extrapolations(&raw) {
        eprintln!("warning: extrapolating: {warning}");
    }
    let intervals = model.predict_interval_raw(&model.raw_row(&values)?, "--set")?;
    for (j, (target, value)) in model.targets.iter().zip(out).enumerate() {
        println!("{target} = {value}");
        match (&intervals, &model.interval) {
            (Some(rows), Some(iv)) => {
                let p = rows[0][j];
                println!(
                    "{target}: ensemble mean {} · {:.0} % interval [{}, {}] (out-of-fold \
                        coverage {:.1} %)",
                    p.mean,
                    100.0 * iv.level,
                    p.lower,
                    p.upper,
                    100.0 * iv.oof_coverage[j]
                );
            }
            _ => eprintln!(
                "note: {} has no k-fold ensemble (written before intervals); refit with `ibsweep \
                    fit` for one",
                args.model.display()
            ),
        }
    }
    Ok(())
}
