//! A fit study on a table, as `ibsweep fit` runs it: the checked dataset, the text report of
//! a fit, the parity figure of each target (the network's out-of-fold predictions against
//! the simulations, its own training rows drawn apart) and the table of out-of-fold
//! predictions. The CLI only parses arguments, prints this text and names the files.

use std::path::Path;

use anyhow::{Context, bail};
use polars::prelude::{Column, DataFrame};

use super::model::SurrogateModel;
use super::pipeline::architecture_label;
use super::report::{count_notes, cv_table};
use super::{Dataset, FitOutcome, InputSpec};
use crate::output::frame;

/// The dataset of `inputs` → `targets` from `table`; `log_targets` are fitted through ln.
/// A constant input carries no information and scales to nothing, so it is refused by name.
pub fn checked_dataset(
    table: &DataFrame,
    source: &str,
    inputs: &[InputSpec],
    targets: &[String],
    log_targets: &[String],
    drop_missing: bool,
) -> anyhow::Result<Dataset> {
    let ds = Dataset::from_frame(table, source, inputs, targets, drop_missing)?
        .with_log_targets(log_targets)?;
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
    Ok(ds)
}

/// How a fit was set up, for the report's first line and the figures' footers.
pub struct StudySetup<'a> {
    pub source: &'a str,
    pub inputs: &'a [InputSpec],
    pub folds: usize,
    pub repeats: usize,
    pub seed: u64,
    pub seconds: f64,
}

/// The report `fit` prints: data and CV setup, the CV table of the network and the
/// baselines, count-model notes, the interval's out-of-fold coverage, the architecture
/// choice and the final model's in-sample metrics (labelled as such).
pub fn fit_report(ds: &Dataset, setup: &StudySetup, outcome: &FitOutcome) -> String {
    use std::fmt::Write;
    let mut s = setup_lines(ds, setup);
    let _ = writeln!(s);
    s.push_str(&cv_table(outcome));
    let _ = writeln!(s);
    s.push_str(&count_notes(outcome));
    s.push_str(&interval_lines(&outcome.model));
    s.push_str(&architecture_lines(outcome));
    s.push_str(&final_model_lines(&outcome.model));
    s
}

/// The data and CV setup, and which targets were fitted on a log scale.
fn setup_lines(ds: &Dataset, setup: &StudySetup) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let inputs: Vec<String> = setup
        .inputs
        .iter()
        .map(|i| {
            if i.log {
                format!("ln({})", i.name)
            } else {
                i.name.clone()
            }
        })
        .collect();
    let _ = writeln!(
        s,
        "{} rows of {} · inputs {} · {}-fold CV × {} repeat(s), seed {} · {:.1} s",
        ds.rows(),
        setup.source,
        inputs.join(", "),
        setup.folds,
        setup.repeats,
        setup.seed,
        setup.seconds
    );
    let fitted_as: Vec<&str> = ds
        .targets
        .iter()
        .zip(&ds.log_targets)
        .filter(|(_, log)| **log)
        .map(|(t, _)| t.as_str())
        .collect();
    if !fitted_as.is_empty() {
        let _ = writeln!(
            s,
            "fitted to ln({}); metrics below are in the target's own units",
            fitted_as.join("), ln(")
        );
    }
    s
}

/// The prediction interval of each target: nominal and measured out-of-fold coverage.
fn interval_lines(model: &SurrogateModel) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    if let Some(iv) = &model.interval {
        for (j, t) in model.targets.iter().enumerate() {
            let _ = writeln!(
                s,
                "prediction interval {t}: nominal {:.0} %, measured out-of-fold coverage \
                 {:.1} % of {} rows ({}-fold ensemble mean ± {:.3} × (spread + {:.3e}){})",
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
    s
}

/// The architecture chosen in each outer fold (nested CV) and for the final model.
fn architecture_lines(outcome: &FitOutcome) -> String {
    use std::fmt::Write;
    let model = &outcome.model;
    let mut s = String::new();
    if !outcome.chosen_per_split.is_empty() {
        let labels: Vec<String> = outcome
            .chosen_per_split
            .iter()
            .map(|h| architecture_label(h))
            .collect();
        let _ = writeln!(
            s,
            "architecture chosen by the inner CV of each outer fold: {}",
            labels.join(", ")
        );
    }
    if let Some(sel) = &model.training.architecture_selection {
        let scores: Vec<String> = sel
            .candidates
            .iter()
            .map(|(h, v)| format!("{} {:.3e}", architecture_label(h), v))
            .collect();
        let _ = writeln!(
            s,
            "final model's architecture by {}-fold CV on all rows (MSE/variance): {} → {}",
            sel.folds,
            scores.join(", "),
            architecture_label(&sel.chosen)
        );
    }
    s
}

/// The final model's training and its in-sample metrics (labelled as such).
fn final_model_lines(model: &SurrogateModel) -> String {
    use std::fmt::Write;
    let report = &model.training.report;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "final model: {} {} ({} parameters), {} on {} rows + {} validation rows, \
         {} epochs (kept {}), stop: {}",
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
        let _ = writeln!(
            s,
            "  in-sample (its own training rows, not a test score) {t}: \
             R² {} · thesis R² {} · MSE {:.4e}",
            m.r2.map_or("n/a".into(), |v| format!("{v:.4}")),
            m.r2_thesis.map_or("n/a".into(), |v| format!("{v:.4}")),
            m.mse
        );
    }
    s
}

/// Writes one parity figure per target, at `path_of(target)`: the network's out-of-fold
/// predictions (first repeat) and the final model's predictions of its own rows, with one
/// panel per level of an input that has few levels.
pub fn write_parity_figures(
    table: &DataFrame,
    ds: &Dataset,
    setup: &StudySetup,
    outcome: &FitOutcome,
    path_of: impl Fn(&str) -> std::path::PathBuf,
) -> anyhow::Result<Vec<std::path::PathBuf>> {
    let model = &outcome.model;
    let input_values: Vec<Vec<f64>> = setup
        .inputs
        .iter()
        .map(|s| frame::f64_values(table, &s.name))
        .collect::<Result<_, _>>()?;
    let raw = nalgebra::DMatrix::from_fn(ds.rows(), setup.inputs.len(), |i, k| {
        input_values[k][ds.source_rows[i]]
    });
    let in_sample = model.predict_raw(&raw, setup.source)?;
    let level_candidates: Vec<(String, Vec<String>)> = setup
        .inputs
        .iter()
        .zip(&input_values)
        .map(|(s, v)| {
            let rows: Vec<f64> = ds.source_rows.iter().map(|&i| v[i]).collect();
            (s.name.clone(), crate::plot::level_names(&rows))
        })
        .collect();
    let names: Vec<&str> = setup.inputs.iter().map(|s| s.name.as_str()).collect();
    let footer = format!(
        "{} · inputs {} · {}-fold CV, seed {}",
        setup.source,
        names.join(", "),
        setup.folds,
        setup.seed
    );
    let mut written = Vec::new();
    for (j, target) in ds.targets.iter().enumerate() {
        let path = path_of(target);
        let targets: Vec<f64> = ds.y_original.column(j).iter().copied().collect();
        let held_out: Vec<f64> = outcome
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
        let quantity = crate::plot::data::quantity_label(target);
        let figure = crate::plot::Parity {
            title: &title,
            quantity: &quantity,
            targets: &targets,
            held_out: &held_out,
            training: Some(&training),
            levels: dominant.map(|(n, l)| (n.as_str(), l.as_slice())),
            footer: Some(&footer),
        };
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("creating {}", parent.display()))?;
        }
        crate::plot::parity_figure(&path, &figure)?;
        written.push(path);
    }
    Ok(written)
}

/// The out-of-fold table: one row per data row with its source row, the raw inputs from the
/// (filtered) table, each target and `<target>_oof` from the network and
/// `<target>_oof_<baseline>` from every baseline (first repeat).
pub fn oof_table(
    table: &DataFrame,
    ds: &Dataset,
    outcome: &FitOutcome,
) -> anyhow::Result<DataFrame> {
    let rows = &ds.source_rows;
    let source: Vec<i64> = rows.iter().map(|&r| r as i64).collect();
    let mut out = vec![Column::new("source_row".into(), source)];
    for spec in &ds.inputs {
        let col = frame::f64_values(table, &spec.name)?;
        let picked: Vec<f64> = rows.iter().map(|&r| col[r]).collect();
        out.push(Column::new(spec.name.as_str().into(), picked));
    }
    for (j, target) in ds.targets.iter().enumerate() {
        let values: Vec<f64> = ds.y_original.column(j).iter().copied().collect();
        out.push(Column::new(target.as_str().into(), values));
        let network = std::iter::once((format!("{target}_oof"), &outcome.network_cv));
        let baselines = outcome
            .baselines_cv
            .iter()
            .map(|m| (format!("{target}_oof_{}", m.model), m));
        for (name, model) in network.chain(baselines) {
            let values: Vec<f64> = model.oof_first_repeat.column(j).iter().copied().collect();
            out.push(Column::new(name.into(), values));
        }
    }
    Ok(DataFrame::new(rows.len(), out)?)
}

/// Writes [`oof_table`] as Parquet or CSV by the file's extension.
pub fn write_oof(
    path: &Path,
    table: &DataFrame,
    ds: &Dataset,
    outcome: &FitOutcome,
) -> anyhow::Result<()> {
    let out = oof_table(table, ds, outcome)?;
    match path.extension().and_then(|e| e.to_str()) {
        Some("parquet") => crate::output::write_parquet(&out, path)?,
        Some("csv") => crate::output::write_csv(&out, path)?,
        _ => bail!(
            "--oof-out {}: use a .parquet or .csv file name",
            path.display()
        ),
    }
    Ok(())
}
