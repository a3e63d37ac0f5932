//! The k-fold ensemble: one network per cross-validation fold, each trained without its
//! fold. Their spread says where the data do not pin the answer down (`refine` places cases
//! there), and with split-conformal calibration on the out-of-fold residuals it becomes a
//! prediction interval (`predict`).

use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::cv::{derive_seed, kfold};
use super::mlp::{Activation, Layer, Mlp};
use super::model::ScaledNetwork;
use super::scaling::{Scaler, ScalingKind};
use super::train::{TrainConfig, TrainReport};

const STREAM_ENSEMBLE: u64 = 11;

/// A network and its scalings as stored in a model file's `ensemble`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredNetwork {
    pub activation: Activation,
    pub input_scaling: Scaler,
    pub target_scaling: Scaler,
    /// `layers[l].0[r]` is the row of weights into neuron `r`, `.1` the biases.
    pub layers: Vec<(Vec<Vec<f64>>, Vec<f64>)>,
}

impl StoredNetwork {
    pub fn from_network(net: &ScaledNetwork) -> StoredNetwork {
        StoredNetwork {
            activation: net.network.activation,
            input_scaling: net.input_scaler.clone(),
            target_scaling: net.target_scaler.clone(),
            layers: net
                .network
                .layers
                .iter()
                .map(|l| {
                    (
                        l.weights
                            .row_iter()
                            .map(|r| r.iter().copied().collect())
                            .collect(),
                        l.biases.iter().copied().collect(),
                    )
                })
                .collect(),
        }
    }

    /// Rebuild, checking that consecutive layers fit and the ends match `inputs`/`outputs`.
    pub fn to_network(
        &self,
        inputs: usize,
        outputs: usize,
        report: &TrainReport,
    ) -> Result<ScaledNetwork, String> {
        let mut fan_in = inputs;
        let mut layers = Vec::with_capacity(self.layers.len());
        for (i, (w, b)) in self.layers.iter().enumerate() {
            let fan_out = w.len();
            if fan_out == 0 || w.iter().any(|r| r.len() != fan_in) || b.len() != fan_out {
                return Err(format!(
                    "ensemble layer {i}: expected rows of {fan_in} weights and one bias per row"
                ));
            }
            layers.push(Layer {
                weights: DMatrix::from_fn(fan_out, fan_in, |r, c| w[r][c]),
                biases: nalgebra::DVector::from_vec(b.clone()),
            });
            fan_in = fan_out;
        }
        if layers.is_empty() || fan_in != outputs {
            return Err(format!("ensemble member does not end in {outputs} outputs"));
        }
        if self.input_scaling.columns() != inputs || self.target_scaling.columns() != outputs {
            return Err("ensemble member's scalings do not match inputs/outputs".into());
        }
        Ok(ScaledNetwork {
            input_scaler: self.input_scaling.clone(),
            target_scaler: self.target_scaling.clone(),
            network: Mlp {
                activation: self.activation,
                layers,
            },
            report: report.clone(),
        })
    }
}

/// Networks trained on the k complements of k folds.
#[derive(Debug, Clone)]
pub struct Ensemble {
    pub members: Vec<ScaledNetwork>,
}

impl Ensemble {
    /// One member per fold of a `folds`-fold split of the rows of `x` (features) and `y`.
    pub fn fit_kfold(
        x: &DMatrix<f64>,
        y: &DMatrix<f64>,
        folds: usize,
        scaling: ScalingKind,
        config: &TrainConfig,
        seed: u64,
    ) -> Ensemble {
        let splits = kfold(x.nrows(), folds.clamp(2, x.nrows()), seed);
        let members = splits
            .par_iter()
            .map(|s| {
                let cfg = TrainConfig {
                    seed: derive_seed(seed, &[STREAM_ENSEMBLE, s.fold as u64]),
                    ..config.clone()
                };
                ScaledNetwork::fit(
                    &x.select_rows(&s.train),
                    &y.select_rows(&s.train),
                    scaling,
                    &cfg,
                )
            })
            .collect();
        Ensemble { members }
    }

    /// Mean and standard deviation over the members (`rows × targets` each).
    pub fn mean_sd(&self, x: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        mean_sd(&self.members, x)
    }
}

/// Mean and (population) standard deviation of the members' predictions at `x`.
pub fn mean_sd(members: &[ScaledNetwork], x: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let preds: Vec<DMatrix<f64>> = members.iter().map(|m| m.predict(x)).collect();
    let k = preds.len().max(1) as f64;
    let (r, c) = preds
        .first()
        .map_or((x.nrows(), 0), |p| (p.nrows(), p.ncols()));
    let mut mean = DMatrix::zeros(r, c);
    for p in &preds {
        mean += p;
    }
    mean /= k;
    let mut var = DMatrix::zeros(r, c);
    for p in &preds {
        let d = p - &mean;
        var += d.component_mul(&d);
    }
    var /= k;
    (mean, var.map(f64::sqrt))
}

/// Split-conformal calibration of `mean ± q·(spread + floor)`, per target, in the space the
/// models are fitted in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IntervalCalibration {
    /// Nominal coverage, e.g. 0.9.
    pub level: f64,
    /// Per target: the conformal quantile of |residual| / (spread + floor).
    pub quantile: Vec<f64>,
    /// Per target: added to the spread so a point where the members agree exactly still
    /// gets an interval (the median spread over the training rows).
    pub floor: Vec<f64>,
    /// Per target: the share of rows inside their interval when each fold's quantile comes
    /// from the other folds' residuals only (measured out-of-fold coverage).
    pub oof_coverage: Vec<f64>,
    pub rows: usize,
}

/// The ⌈(n+1)·level⌉-th smallest score (the largest one when that exceeds n).
pub fn conformal_quantile(scores: &[f64], level: f64) -> f64 {
    let mut s: Vec<f64> = scores.iter().copied().filter(|v| v.is_finite()).collect();
    if s.is_empty() {
        return f64::INFINITY;
    }
    s.sort_by(f64::total_cmp);
    let n = s.len();
    let k = (((n + 1) as f64) * level).ceil() as usize;
    s[k.clamp(1, n) - 1]
}

fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return 0.0;
    }
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

/// Calibrate from out-of-fold predictions `oof` (`rows × targets`), the ensemble spread at
/// each training row `spread`, the targets `y` (all in the fitted space) and `fold_of[i]`,
/// the test fold of row `i`.
pub fn calibrate(
    y: &DMatrix<f64>,
    oof: &DMatrix<f64>,
    spread: &DMatrix<f64>,
    fold_of: &[usize],
    level: f64,
) -> IntervalCalibration {
    let (n, m) = (y.nrows(), y.ncols());
    let folds = fold_of.iter().copied().max().map_or(0, |f| f + 1);
    let mut quantile = Vec::with_capacity(m);
    let mut floor = Vec::with_capacity(m);
    let mut oof_coverage = Vec::with_capacity(m);
    for j in 0..m {
        let s: Vec<f64> = spread.column(j).iter().copied().collect();
        let fl = median(&s).max(1e-12);
        let scores: Vec<f64> = (0..n)
            .map(|i| (y[(i, j)] - oof[(i, j)]).abs() / (s[i] + fl))
            .collect();
        quantile.push(conformal_quantile(&scores, level));
        floor.push(fl);
        let mut inside = 0usize;
        for f in 0..folds {
            let others: Vec<f64> = (0..n)
                .filter(|&i| fold_of[i] != f)
                .map(|i| scores[i])
                .collect();
            let q = conformal_quantile(&others, level);
            inside += (0..n)
                .filter(|&i| fold_of[i] == f && scores[i] <= q)
                .count();
        }
        oof_coverage.push(inside as f64 / n.max(1) as f64);
    }
    IntervalCalibration {
        level,
        quantile,
        floor,
        oof_coverage,
        rows: n,
    }
}

impl IntervalCalibration {
    /// Half-width for target `j` at a point where the members spread by `spread`.
    pub fn half_width(&self, j: usize, spread: f64) -> f64 {
        self.quantile[j] * (spread + self.floor[j])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conformal_quantile_is_the_finite_sample_rank() {
        let s: Vec<f64> = (1..=9).map(f64::from).collect();
        // ⌈10·0.9⌉ = 9th smallest
        assert_eq!(conformal_quantile(&s, 0.9), 9.0);
        // ⌈10·0.5⌉ = 5th smallest
        assert_eq!(conformal_quantile(&s, 0.5), 5.0);
        assert_eq!(conformal_quantile(&[], 0.9), f64::INFINITY);
    }
}
