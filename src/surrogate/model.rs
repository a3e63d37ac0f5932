//! A trained surrogate as a file: architecture, weights, input and target scalings, the
//! input columns (and which are log-transformed), the training ranges and the training
//! metadata, as one JSON document that `ibsweep predict` loads. Also [`ScaledNetwork`], the
//! in-memory network-plus-scalings that cross-validation trains on each fold.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::SurrogateError;
use super::dataset::{InputSpec, numeric_column};
use super::ensemble::{IntervalCalibration, StoredNetwork};
use super::metrics::Metrics;
use super::mlp::{Activation, Layer, Mlp};
use super::scaling::{Scaler, ScalingKind};
use super::train::{TrainConfig, TrainReport, train};

/// Value of the `format` field of a model file.
pub const MODEL_FORMAT: &str = "ibsweep-surrogate";
pub const MODEL_FORMAT_VERSION: u32 = 1;

/// A network with the scalings of its inputs and targets, working on feature values
/// (inputs already log-transformed where their spec says so), rows = samples.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaledNetwork {
    pub input_scaler: Scaler,
    pub target_scaler: Scaler,
    pub network: Mlp,
    pub report: TrainReport,
}

fn columns_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.column_iter()
        .map(|c| c.iter().copied().collect())
        .collect()
}

impl ScaledNetwork {
    /// Fit both scalers on these rows, then train the network on the scaled data.
    pub fn fit(
        x: &DMatrix<f64>,
        y: &DMatrix<f64>,
        scaling: ScalingKind,
        config: &TrainConfig,
    ) -> ScaledNetwork {
        let input_scaler = Scaler::fit(scaling, &columns_of(x));
        let target_scaler = Scaler::fit(scaling, &columns_of(y));
        let xs = scale_transposed(x, &input_scaler);
        let ys = scale_transposed(y, &target_scaler);
        let (network, report) = train(&xs, &ys, config);
        ScaledNetwork {
            input_scaler,
            target_scaler,
            network,
            report,
        }
    }

    /// Predictions (`rows × targets`, in target units) for feature rows `x`.
    pub fn predict(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let out = self
            .network
            .predict(&scale_transposed(x, &self.input_scaler));
        DMatrix::from_fn(out.ncols(), out.nrows(), |i, j| {
            self.target_scaler.inverse(j, out[(j, i)])
        })
    }
}

/// `rows × columns` raw → `columns × rows` scaled (the network's samples-as-columns layout).
fn scale_transposed(m: &DMatrix<f64>, scaler: &Scaler) -> DMatrix<f64> {
    DMatrix::from_fn(m.ncols(), m.nrows(), |j, i| scaler.transform(j, m[(i, j)]))
}

/// The network's shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Architecture {
    pub inputs: usize,
    pub hidden: Vec<usize>,
    pub outputs: usize,
    pub hidden_activation: Activation,
    /// Always "linear".
    pub output_activation: String,
}

/// One layer as stored: `weights[r]` is the row of weights into neuron `r`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredLayer {
    pub weights: Vec<Vec<f64>>,
    pub biases: Vec<f64>,
}

/// How the hidden layers were chosen when they were not given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArchitectureSelection {
    /// Candidate hidden-layer widths and their k-fold CV error on the training data,
    /// as the mean over targets of pooled out-of-fold MSE / target variance.
    pub candidates: Vec<(Vec<usize>, f64)>,
    pub folds: usize,
    pub chosen: Vec<usize>,
}

/// One model's cross-validated metrics for one target, as kept in the model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CvSummary {
    pub model: String,
    pub target: String,
    /// Pooled over every out-of-fold prediction (all repeats).
    pub overall: Metrics,
    /// Mean and standard deviation of the per-fold standard R².
    pub fold_r2_mean: Option<f64>,
    pub fold_r2_sd: Option<f64>,
}

/// Where and how the model was trained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingMetadata {
    pub source: String,
    pub rows: usize,
    /// Source-table rows left out for a missing target.
    pub dropped_rows: Vec<usize>,
    pub config: TrainConfig,
    pub report: TrainReport,
    pub architecture_selection: Option<ArchitectureSelection>,
    pub cv_folds: usize,
    pub cv_repeats: usize,
    pub cv_seed: u64,
    pub cross_validation: Vec<CvSummary>,
    /// The final model on its own training rows (not a test score).
    pub in_sample: Vec<Metrics>,
    pub ibsweep_version: String,
    pub git_commit: String,
    pub created_unix: f64,
}

/// A saved surrogate model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurrogateModel {
    pub format: String,
    pub format_version: u32,
    pub inputs: Vec<InputSpec>,
    pub targets: Vec<String>,
    /// Targets the network predicts the natural logarithm of (exponentiated on output).
    pub log_targets: Vec<bool>,
    /// Min and max of each raw input over the training rows (predictions outside these are
    /// extrapolations).
    pub input_ranges: Vec<(f64, f64)>,
    pub architecture: Architecture,
    pub input_scaling: Scaler,
    pub target_scaling: Scaler,
    pub layers: Vec<StoredLayer>,
    pub training: TrainingMetadata,
    /// The k-fold networks of the first CV repeat (each trained without its fold); empty in
    /// files written before intervals existed, which then predict without one.
    #[serde(default)]
    pub ensemble: Vec<StoredNetwork>,
    /// Split-conformal calibration of the ensemble interval (absent in older files).
    #[serde(default)]
    pub interval: Option<IntervalCalibration>,
    #[serde(skip)]
    network: Option<Mlp>,
    #[serde(skip)]
    members: Vec<ScaledNetwork>,
}

/// A prediction with its interval, in the target's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntervalPrediction {
    /// The final model's prediction.
    pub value: f64,
    /// Mean of the k-fold ensemble.
    pub mean: f64,
    pub lower: f64,
    pub upper: f64,
}

/// An edited interval calibration that would print an inverted or meaningless interval
/// (a negative quantile, a NaN floor, a level outside (0, 1)) is refused, naming the entry.
fn check_interval(iv: &IntervalCalibration, targets: &[String]) -> Result<(), String> {
    if !(iv.level > 0.0 && iv.level < 1.0) {
        return Err(format!(
            "interval.level is {}; it must be within (0, 1)",
            iv.level
        ));
    }
    for (j, target) in targets.iter().enumerate() {
        for (what, v) in [("quantile", iv.quantile[j]), ("floor", iv.floor[j])] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "interval.{what}[{j}] (`{target}`) is {v}; it must be a finite number ≥ 0"
                ));
            }
        }
    }
    Ok(())
}

/// The training ranges must be finite with min ≤ max (they decide what is extrapolation).
fn check_ranges(model: &SurrogateModel) -> Result<(), String> {
    for (spec, (lo, hi)) in model.inputs.iter().zip(&model.input_ranges) {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(format!(
                "input_ranges of `{}` is [{lo}, {hi}]; it must be finite with min ≤ max",
                spec.name
            ));
        }
    }
    Ok(())
}

impl SurrogateModel {
    /// Wrap a trained network with its names, ranges and metadata.
    pub fn new(
        inputs: Vec<InputSpec>,
        targets: Vec<String>,
        log_targets: Vec<bool>,
        input_ranges: Vec<(f64, f64)>,
        fitted: ScaledNetwork,
        training: TrainingMetadata,
    ) -> SurrogateModel {
        let net = &fitted.network;
        let layers = net
            .layers
            .iter()
            .map(|l| StoredLayer {
                weights: l
                    .weights
                    .row_iter()
                    .map(|r| r.iter().copied().collect())
                    .collect(),
                biases: l.biases.iter().copied().collect(),
            })
            .collect();
        SurrogateModel {
            format: MODEL_FORMAT.into(),
            format_version: MODEL_FORMAT_VERSION,
            architecture: Architecture {
                inputs: net.input_size(),
                hidden: net.hidden_sizes(),
                outputs: net.output_size(),
                hidden_activation: net.activation,
                output_activation: "linear".into(),
            },
            inputs,
            targets,
            log_targets,
            input_ranges,
            input_scaling: fitted.input_scaler,
            target_scaling: fitted.target_scaler,
            layers,
            training,
            ensemble: Vec::new(),
            interval: None,
            network: Some(fitted.network),
            members: Vec::new(),
        }
    }

    /// Attach the k-fold ensemble and its interval calibration.
    pub fn with_ensemble(
        mut self,
        members: Vec<ScaledNetwork>,
        interval: IntervalCalibration,
    ) -> SurrogateModel {
        self.ensemble = members.iter().map(StoredNetwork::from_network).collect();
        self.members = members;
        self.interval = Some(interval);
        self
    }

    /// Write as pretty JSON (atomically: a crash never leaves half a model).
    pub fn save(&self, path: &Path) -> Result<(), SurrogateError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| SurrogateError::ModelFile {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        crate::output::atomic_write_bytes(path, text.as_bytes())?;
        Ok(())
    }

    /// Read a model file and rebuild its network, checking every shape.
    pub fn load(path: &Path) -> Result<SurrogateModel, SurrogateError> {
        let err = |message: String| SurrogateError::ModelFile {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let mut model: SurrogateModel =
            serde_json::from_str(&text).map_err(|e| err(format!("not a surrogate model: {e}")))?;
        if model.format != MODEL_FORMAT {
            return Err(err(format!(
                "format is `{}`, expected `{MODEL_FORMAT}`",
                model.format
            )));
        }
        if model.format_version != MODEL_FORMAT_VERSION {
            return Err(err(format!(
                "format version {} is not {MODEL_FORMAT_VERSION}",
                model.format_version
            )));
        }
        model.network = Some(model.rebuild_network().map_err(err)?);
        model.members = model
            .ensemble
            .iter()
            .map(|m| {
                m.to_network(
                    model.architecture.inputs,
                    model.architecture.outputs,
                    &model.training.report,
                )
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        if let Some(iv) = &model.interval {
            let m = model.architecture.outputs;
            if iv.quantile.len() != m || iv.floor.len() != m || model.members.is_empty() {
                return Err(err(
                    "`interval` does not match the targets or has no `ensemble`; refit the model"
                        .into(),
                ));
            }
            check_interval(iv, &model.targets).map_err(err)?;
        }
        check_ranges(&model).map_err(err)?;
        Ok(model)
    }

    fn rebuild_network(&self) -> Result<Mlp, String> {
        let arch = &self.architecture;
        let mut sizes = vec![arch.inputs];
        sizes.extend_from_slice(&arch.hidden);
        sizes.push(arch.outputs);
        if self.layers.len() != sizes.len() - 1 {
            return Err(format!(
                "{} layers stored for an architecture with {}",
                self.layers.len(),
                sizes.len() - 1
            ));
        }
        if self.inputs.len() != arch.inputs
            || self.input_ranges.len() != arch.inputs
            || self.input_scaling.columns() != arch.inputs
        {
            return Err("input names, ranges or scaling do not match the input count".into());
        }
        if self.targets.len() != arch.outputs
            || self.log_targets.len() != arch.outputs
            || self.target_scaling.columns() != arch.outputs
        {
            return Err("target names or scaling do not match the output count".into());
        }
        // A hand-edited scale of 0 (or a NaN anywhere) would predict NaN and exit 0.
        let input_names: Vec<String> = self.inputs.iter().map(|i| i.name.clone()).collect();
        for (what, names, sc) in [
            ("input_scaling", &input_names, &self.input_scaling),
            ("target_scaling", &self.targets, &self.target_scaling),
        ] {
            for j in 0..sc.columns() {
                let name = names.get(j).map(|n| n.as_str()).unwrap_or("?");
                if !(sc.scale[j].is_finite() && sc.scale[j] > 0.0) {
                    return Err(format!(
                        "{what}.scale[{j}] (`{name}`) is {}; a scale must be a positive finite \
                            number",
                        sc.scale[j]
                    ));
                }
                if !sc.offset[j].is_finite() {
                    return Err(format!(
                        "{what}.offset[{j}] (`{name}`) is {}; it must be finite",
                        sc.offset[j]
                    ));
                }
            }
        }
        if let Some(i) = self.layers.iter().position(|l| {
            l.weights
                .iter()
                .flatten()
                .chain(&l.biases)
                .any(|x| !x.is_finite())
        }) {
            return Err(format!("layer {i} has a non-finite weight or bias"));
        }
        let mut layers = Vec::with_capacity(self.layers.len());
        for (i, (stored, w)) in self.layers.iter().zip(sizes.windows(2)).enumerate() {
            let (fan_in, fan_out) = (w[0], w[1]);
            if stored.weights.len() != fan_out
                || stored.weights.iter().any(|r| r.len() != fan_in)
                || stored.biases.len() != fan_out
            {
                return Err(format!(
                    "layer {i} should be {fan_out}×{fan_in} with {fan_out} biases"
                ));
            }
            layers.push(Layer {
                weights: DMatrix::from_fn(fan_out, fan_in, |r, c| stored.weights[r][c]),
                biases: DVector::from_vec(stored.biases.clone()),
            });
        }
        Ok(Mlp {
            activation: arch.hidden_activation,
            layers,
        })
    }

    fn network(&self) -> &Mlp {
        self.network
            .as_ref()
            .expect("a model is built by new() or load(), both of which set the network")
    }

    fn scaled_network(&self) -> ScaledNetwork {
        ScaledNetwork {
            input_scaler: self.input_scaling.clone(),
            target_scaler: self.target_scaling.clone(),
            network: self.network().clone(),
            report: self.training.report.clone(),
        }
    }

    /// Predictions (`rows × targets`) for raw input rows (`rows × inputs`, in the order of
    /// `self.inputs`, before any log transform). `source` names the data in errors.
    pub fn predict_raw(
        &self,
        raw: &DMatrix<f64>,
        source: &str,
    ) -> Result<DMatrix<f64>, SurrogateError> {
        let features = self.features(raw, source)?;
        let mut out = self.scaled_network().predict(&features);
        for (j, &log) in self.log_targets.iter().enumerate() {
            if log {
                out.column_mut(j).apply(|v| *v = v.exp());
            }
        }
        Ok(out)
    }

    /// One prediction from named raw inputs; every input must be given and no other name.
    pub fn predict_named(
        &self,
        values: &BTreeMap<String, f64>,
    ) -> Result<Vec<f64>, SurrogateError> {
        let raw = self.raw_row(values)?;
        let out = self.predict_raw(&raw, "--set")?;
        Ok(out.row(0).iter().copied().collect())
    }

    /// Predictions (`rows × targets`) for every row of a table holding the input columns.
    pub fn predict_table(
        &self,
        table: &polars::prelude::DataFrame,
        source: &str,
    ) -> Result<DMatrix<f64>, SurrogateError> {
        let cols = self
            .inputs
            .iter()
            .map(|s| numeric_column(table, source, &s.name))
            .collect::<Result<Vec<_>, _>>()?;
        let raw = DMatrix::from_fn(table.height(), cols.len(), |i, j| cols[j][i]);
        self.predict_raw(&raw, source)
    }

    /// Feature rows (log-transformed where the specs say) from raw input rows.
    fn features(&self, raw: &DMatrix<f64>, source: &str) -> Result<DMatrix<f64>, SurrogateError> {
        let mut features = raw.clone();
        for (j, spec) in self.inputs.iter().enumerate() {
            for i in 0..raw.nrows() {
                features[(i, j)] =
                    spec.feature(raw[(i, j)])
                        .map_err(|message| SurrogateError::BadValue {
                            file: source.to_string(),
                            column: spec.name.clone(),
                            row: i,
                            message,
                        })?;
            }
        }
        Ok(features)
    }

    /// Ensemble mean and interval (`rows × targets` each) for raw input rows, or `None` for a
    /// model file without an ensemble. Endpoints are mapped back through a log target's exp.
    pub fn predict_interval_raw(
        &self,
        raw: &DMatrix<f64>,
        source: &str,
    ) -> Result<Option<Vec<Vec<IntervalPrediction>>>, SurrogateError> {
        let Some(iv) = &self.interval else {
            return Ok(None);
        };
        let values = self.predict_raw(raw, source)?;
        let (mean, sd) = super::ensemble::mean_sd(&self.members, &self.features(raw, source)?);
        let back = |j: usize, v: f64| if self.log_targets[j] { v.exp() } else { v };
        Ok(Some(
            (0..raw.nrows())
                .map(|i| {
                    (0..self.targets.len())
                        .map(|j| {
                            let h = iv.half_width(j, sd[(i, j)]);
                            IntervalPrediction {
                                value: values[(i, j)],
                                mean: back(j, mean[(i, j)]),
                                lower: back(j, mean[(i, j)] - h),
                                upper: back(j, mean[(i, j)] + h),
                            }
                        })
                        .collect()
                })
                .collect(),
        ))
    }

    /// Raw input rows from the named values (every input, no other name).
    pub fn raw_row(&self, values: &BTreeMap<String, f64>) -> Result<DMatrix<f64>, SurrogateError> {
        for name in values.keys() {
            if !self.inputs.iter().any(|s| &s.name == name) {
                return Err(SurrogateError::Config(format!(
                    "`{name}` is not an input of this model (inputs: {})",
                    self.input_names().join(", ")
                )));
            }
        }
        let mut row = Vec::with_capacity(self.inputs.len());
        for spec in &self.inputs {
            let v = values.get(&spec.name).ok_or_else(|| {
                SurrogateError::Config(format!(
                    "missing input `{}` (give every one of: {})",
                    spec.name,
                    self.input_names().join(", ")
                ))
            })?;
            row.push(*v);
        }
        Ok(DMatrix::from_row_slice(1, row.len(), &row))
    }

    /// The raw input rows of a table holding the input columns.
    pub fn raw_table(
        &self,
        table: &polars::prelude::DataFrame,
        source: &str,
    ) -> Result<DMatrix<f64>, SurrogateError> {
        let cols = self
            .inputs
            .iter()
            .map(|s| numeric_column(table, source, &s.name))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(DMatrix::from_fn(table.height(), cols.len(), |i, j| {
            cols[j][i]
        }))
    }

    pub fn input_names(&self) -> Vec<&str> {
        self.inputs.iter().map(|s| s.name.as_str()).collect()
    }

    /// Inputs of `values` outside the training range, as "name = v (trained on lo … hi)".
    pub fn extrapolations(&self, raw_row: &[f64]) -> Vec<String> {
        self.inputs
            .iter()
            .zip(&self.input_ranges)
            .zip(raw_row)
            .filter(|((_, (lo, hi)), v)| **v < *lo || **v > *hi)
            .map(|((s, (lo, hi)), v)| format!("{} = {v} (trained on {lo} … {hi})", s.name))
            .collect()
    }
}
