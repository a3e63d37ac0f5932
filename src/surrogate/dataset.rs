//! Training data taken from a table: the chosen input and target columns as numbers, with
//! every check that names the file and column at fault (missing, non-numeric, NaN or
//! infinite, non-positive under a log transform, too few rows, constant target). The table
//! is a polars DataFrame.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::SurrogateError;
use crate::output::frame;
use polars::prelude::DataFrame;

/// One model input: a table column, optionally used through its natural logarithm (for
/// parameters swept over decades, such as the bending rigidity Kb).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputSpec {
    pub name: String,
    pub log: bool,
}

impl InputSpec {
    /// The feature value the network sees for a raw value; `Err` names why it is unusable.
    pub fn feature(&self, raw: f64) -> Result<f64, String> {
        if !raw.is_finite() {
            return Err(format!("value {raw} is not finite"));
        }
        if self.log {
            if raw <= 0.0 {
                return Err(format!(
                    "value {raw} is not positive, so it has no logarithm"
                ));
            }
            Ok(raw.ln())
        } else {
            Ok(raw)
        }
    }
}

/// Rows × features and rows × targets, ready to split.
#[derive(Debug, Clone)]
pub struct Dataset {
    /// Where the rows came from (file name in error messages and model metadata).
    pub source: String,
    pub inputs: Vec<InputSpec>,
    pub targets: Vec<String>,
    /// Targets fitted through their natural logarithm (see [`Dataset::with_log_targets`]).
    pub log_targets: Vec<bool>,
    /// Min and max of each raw input over the kept rows (before any log transform).
    pub input_ranges: Vec<(f64, f64)>,
    /// `rows × inputs`, log-transformed where the spec says so.
    pub x: DMatrix<f64>,
    /// `rows × targets` in the space the models are fitted in (ln of a log target).
    pub y: DMatrix<f64>,
    /// `rows × targets` as in the table: metrics, plots and out-of-fold tables use these.
    pub y_original: DMatrix<f64>,
    /// Row numbers in the source table (after dropping rows with a missing target).
    pub source_rows: Vec<usize>,
    /// Rows of the table dropped because a target was missing (only with `drop_missing`).
    pub dropped_rows: Vec<usize>,
}

/// Column `name` of `df` as numbers (nulls NaN), or the error that names file and column.
pub fn numeric_column(
    df: &DataFrame,
    source: &str,
    name: &str,
) -> Result<Vec<f64>, SurrogateError> {
    if df.column(name).is_err() {
        return Err(SurrogateError::MissingColumn {
            file: source.to_string(),
            column: name.to_string(),
            available: frame::column_names(df).join(", "),
        });
    }
    if frame::is_text(df, name) {
        return Err(SurrogateError::NonNumeric {
            file: source.to_string(),
            column: name.to_string(),
            found: "text (str)".into(),
        });
    }
    frame::f64_values(df, name).map_err(|e| SurrogateError::NonNumeric {
        file: source.to_string(),
        column: name.to_string(),
        found: e.to_string(),
    })
}

impl Dataset {
    /// Take `inputs` and `targets` from `table`. A missing (NaN/null) or infinite target is
    /// an error unless `drop_missing` is set, in which case that row is left out and listed
    /// in `dropped_rows`; a bad input value is always an error.
    pub fn from_frame(
        table: &DataFrame,
        source: &str,
        inputs: &[InputSpec],
        targets: &[String],
        drop_missing: bool,
    ) -> Result<Dataset, SurrogateError> {
        check_columns(inputs, targets)?;
        let input_cols = inputs
            .iter()
            .map(|s| numeric_column(table, source, &s.name))
            .collect::<Result<Vec<_>, _>>()?;
        let target_cols = targets
            .iter()
            .map(|t| numeric_column(table, source, t))
            .collect::<Result<Vec<_>, _>>()?;
        let (keep, dropped) = kept_rows(source, targets, &target_cols, drop_missing)?;
        let x = feature_matrix(source, inputs, &input_cols, &keep)?;
        let mut y = DMatrix::zeros(keep.len(), targets.len());
        for (j, col) in target_cols.iter().enumerate() {
            for (i, &row) in keep.iter().enumerate() {
                y[(i, j)] = col[row];
            }
        }
        check_not_constant(source, targets, &y)?;
        let input_ranges = input_cols
            .iter()
            .map(|col| {
                keep.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &r| {
                        (lo.min(col[r]), hi.max(col[r]))
                    })
            })
            .collect();
        Ok(Dataset {
            source: source.to_string(),
            input_ranges,
            inputs: inputs.to_vec(),
            targets: targets.to_vec(),
            log_targets: vec![false; targets.len()],
            x,
            y_original: y.clone(),
            y,
            source_rows: keep,
            dropped_rows: dropped,
        })
    }

    /// Fit the targets `names` through their natural logarithm (for a positive target that
    /// spans decades, such as a flow-rate ratio from 0.03 to 30, whose squared error would
    /// otherwise be all about its largest values). Predictions and metrics stay in the
    /// target's own units.
    pub fn with_log_targets(mut self, names: &[String]) -> Result<Dataset, SurrogateError> {
        for name in names {
            let Some(j) = self.targets.iter().position(|t| t == name) else {
                return Err(SurrogateError::Config(format!(
                    "log target `{name}` is not one of the targets ({})",
                    self.targets.join(", ")
                )));
            };
            let spec = InputSpec {
                name: name.clone(),
                log: true,
            };
            for i in 0..self.rows() {
                self.y[(i, j)] = spec.feature(self.y_original[(i, j)]).map_err(|message| {
                    SurrogateError::BadValue {
                        file: self.source.clone(),
                        column: name.clone(),
                        row: self.source_rows[i],
                        message,
                    }
                })?;
            }
            self.log_targets[j] = true;
        }
        Ok(self)
    }

    /// A value of target `j` from the fitting space back in the target's units.
    pub fn to_original(&self, j: usize, fitted: f64) -> f64 {
        if self.log_targets[j] {
            fitted.exp()
        } else {
            fitted
        }
    }

    pub fn rows(&self) -> usize {
        self.x.nrows()
    }

    /// The rows `idx` of features and targets.
    pub fn subset(&self, idx: &[usize]) -> (DMatrix<f64>, DMatrix<f64>) {
        (self.x.select_rows(idx), self.y.select_rows(idx))
    }

    /// Refuse when `folds`-fold cross-validation (and the early-stopping split inside each
    /// training fold) would have too few rows: at least 3 rows per fold and 10 in all.
    pub fn check_folds(&self, folds: usize) -> Result<(), SurrogateError> {
        if folds < 2 {
            return Err(SurrogateError::Config(format!(
                "--folds {folds}: cross-validation needs at least 2 folds"
            )));
        }
        let needed = (3 * folds).max(10);
        if self.rows() < needed {
            return Err(SurrogateError::TooFewRows {
                file: self.source.clone(),
                rows: self.rows(),
                folds,
                needed,
            });
        }
        Ok(())
    }
}

/// At least one input and one target, and no column both.
fn check_columns(inputs: &[InputSpec], targets: &[String]) -> Result<(), SurrogateError> {
    if inputs.is_empty() {
        return Err(SurrogateError::Config("no input columns given".into()));
    }
    if targets.is_empty() {
        return Err(SurrogateError::Config("no target column given".into()));
    }
    for t in targets {
        if inputs.iter().any(|i| &i.name == t) {
            return Err(SurrogateError::Config(format!(
                "column `{t}` is both an input and a target"
            )));
        }
    }
    Ok(())
}

/// The rows kept and the rows dropped: a row with a non-finite target is an error naming
/// it, or dropped with `drop_missing`.
fn kept_rows(
    source: &str,
    targets: &[String],
    target_cols: &[Vec<f64>],
    drop_missing: bool,
) -> Result<(Vec<usize>, Vec<usize>), SurrogateError> {
    let rows = target_cols.first().map_or(0, Vec::len);
    let mut keep = Vec::with_capacity(rows);
    let mut dropped = Vec::new();
    for row in 0..rows {
        let bad_target = targets
            .iter()
            .zip(target_cols)
            .find(|(_, col)| !col[row].is_finite());
        match bad_target {
            Some((name, col)) if !drop_missing => {
                let value = if col[row].is_nan() {
                    "missing (NaN/null)".to_string()
                } else {
                    col[row].to_string()
                };
                return Err(SurrogateError::BadValue {
                    file: source.to_string(),
                    column: name.clone(),
                    row,
                    message: format!(
                        "target is {value} (a failed or unfinished case?); \
                         pass --drop-missing to leave such rows out"
                    ),
                });
            }
            Some(_) => dropped.push(row),
            None => keep.push(row),
        }
    }
    Ok((keep, dropped))
}

/// The feature matrix of the kept rows (inputs transformed by their spec); a bad input
/// value is an error naming its column and row.
fn feature_matrix(
    source: &str,
    inputs: &[InputSpec],
    input_cols: &[Vec<f64>],
    keep: &[usize],
) -> Result<DMatrix<f64>, SurrogateError> {
    let mut x = DMatrix::zeros(keep.len(), inputs.len());
    for (j, (spec, col)) in inputs.iter().zip(input_cols).enumerate() {
        for (i, &row) in keep.iter().enumerate() {
            x[(i, j)] = spec
                .feature(col[row])
                .map_err(|message| SurrogateError::BadValue {
                    file: source.to_string(),
                    column: spec.name.clone(),
                    row,
                    message,
                })?;
        }
    }
    Ok(x)
}

/// A target with one value on every kept row cannot be fitted.
fn check_not_constant(
    source: &str,
    targets: &[String],
    y: &DMatrix<f64>,
) -> Result<(), SurrogateError> {
    for (j, name) in targets.iter().enumerate() {
        let col = y.column(j);
        if let Some(&first) = col.iter().next()
            && col.iter().all(|&v| v == first)
        {
            return Err(SurrogateError::ConstantTarget {
                file: source.to_string(),
                column: name.clone(),
                value: first,
                rows: y.nrows(),
            });
        }
    }
    Ok(())
}
