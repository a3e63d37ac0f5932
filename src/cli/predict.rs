//! `ibsweep predict`: evaluate a saved surrogate model at one point (`--set NAME=VALUE` for
//! every input) or for every row of a table (`--table IN --out OUT`, the input table with a
//! `<target>_pred` column appended per target).

use std::collections::BTreeMap;
use std::path::PathBuf;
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
    /// Output table (.parquet or .csv): the input table plus `<target>_pred` columns.
    #[arg(long, requires = "table")]
    pub out: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let model = SurrogateModel::load(&args.model)?;
    match (&args.table, &args.out) {
        (Some(input), Some(output)) => {
            let mut table = frame::read_parquet_frame(input)?;
            let source = input.display().to_string();
            let pred = model.predict_table(&table, &source)?;
            let intervals =
                model.predict_interval_raw(&model.raw_table(&table, &source)?, &source)?;
            for (j, target) in model.targets.iter().enumerate() {
                let mut columns = vec![(
                    format!("{target}_pred"),
                    pred.column(j).iter().copied().collect::<Vec<f64>>(),
                )];
                if let Some(rows) = &intervals {
                    let pick = |f: fn(&IntervalPrediction) -> f64| -> Vec<f64> {
                        rows.iter().map(|r| f(&r[j])).collect()
                    };
                    columns.push((format!("{target}_mean"), pick(|p| p.mean)));
                    columns.push((format!("{target}_lo"), pick(|p| p.lower)));
                    columns.push((format!("{target}_hi"), pick(|p| p.upper)));
                }
                for (name, values) in columns {
                    if table.column(&name).is_ok() {
                        bail!("{}: already has a column `{name}`", input.display());
                    }
                    let column = Series::new(PlSmallStr::from_str(&name), values).into_column();
                    table.with_column(column)?;
                }
            }
            match output.extension().and_then(|e| e.to_str()) {
                Some("parquet") => frame::write_parquet_frame(&table, output)?,
                Some("csv") => frame::write_csv_frame(&table, output)?,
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
        }
        _ => {
            if args.sets.is_empty() {
                bail!(
                    "give every input with --set NAME=VALUE ({}), or --table IN --out OUT",
                    model.input_names().join(", ")
                );
            }
            let mut values = BTreeMap::new();
            for s in &args.sets {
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
                            "{target}: ensemble mean {} · {:.0} % interval [{}, {}] (out-of-fold coverage {:.1} %)",
                            p.mean,
                            100.0 * iv.level,
                            p.lower,
                            p.upper,
                            100.0 * iv.oof_coverage[j]
                        );
                    }
                    _ => eprintln!(
                        "note: {} has no k-fold ensemble (written before intervals); refit with `ibsweep fit` for one",
                        args.model.display()
                    ),
                }
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
