//! Models for targets that are counts and mostly zero (the tumbling half-turns: 0 in most
//! cases), cross-validated on the network's folds so they sit in the same table:
//! - `constant`: the training fold's mean (the floor any model must beat);
//! - `poisson`: a Poisson GLM with log link on quadratic features of the standardised inputs;
//! - `hurdle`: a logistic classifier of zero versus non-zero times a log-link regression fitted
//!   on the non-zero rows only, E[y] = P(y > 0)·E[y | y > 0];
//!
//! and the classifier alone, scored by accuracy against always guessing the majority class
//! (whether "tumbles or not" is the honest product). All fits are ridge-regularised IRLS
//! (λ = [`RIDGE`], intercept not penalised), so separable data cannot send weights to infinity.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::SurrogateError;
use super::cv::Split;
use super::dataset::Dataset;
use super::metrics::Metrics;
use super::pipeline::{FoldMetrics, ModelCv, TargetCv};

/// Ridge penalty on the standardised quadratic features.
pub const RIDGE: f64 = 1.0;
/// A count target is "zero-inflated" when at least this share of its rows is zero.
pub const ZERO_SHARE: f64 = 0.5;

/// Out-of-fold accuracy of the zero / non-zero classifier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassifierScore {
    pub target: String,
    pub accuracy: f64,
    /// Accuracy of always predicting the more common class of each training fold.
    pub majority_accuracy: f64,
    pub zero_share: f64,
    pub rows: usize,
}

/// Non-negative integers, at least [`ZERO_SHARE`] zeros and at least 3 non-zero values.
pub fn is_zero_inflated_count(values: &[f64]) -> bool {
    let ok = values
        .iter()
        .all(|v| v.is_finite() && *v >= 0.0 && v.fract() == 0.0);
    let zeros = values.iter().filter(|v| **v == 0.0).count();
    ok && !values.is_empty()
        && zeros as f64 >= ZERO_SHARE * values.len() as f64
        && values.len() - zeros >= 3
}

#[derive(Clone, Copy)]
enum Link {
    Log,
    Logit,
}

/// Standardise with the training rows' mean and sd, then [1, z_j, z_j·z_k (j ≤ k)].
struct Features {
    mean: Vec<f64>,
    sd: Vec<f64>,
}

impl Features {
    fn fit(x: &DMatrix<f64>) -> Features {
        let n = x.nrows() as f64;
        let mean: Vec<f64> = x.column_iter().map(|c| c.sum() / n).collect();
        let sd = x
            .column_iter()
            .zip(&mean)
            .map(|(c, m)| {
                let v = c.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n;
                if v > 0.0 { v.sqrt() } else { 1.0 }
            })
            .collect();
        Features { mean, sd }
    }

    fn design(&self, x: &DMatrix<f64>, quadratic: bool) -> DMatrix<f64> {
        let d = x.ncols();
        let width = 1 + d + if quadratic { d * (d + 1) / 2 } else { 0 };
        let mut out = DMatrix::zeros(x.nrows(), width);
        for i in 0..x.nrows() {
            let z: Vec<f64> = (0..d)
                .map(|j| (x[(i, j)] - self.mean[j]) / self.sd[j])
                .collect();
            out[(i, 0)] = 1.0;
            let mut c = 1;
            for &v in &z {
                out[(i, c)] = v;
                c += 1;
            }
            if quadratic {
                for j in 0..d {
                    for k in j..d {
                        out[(i, c)] = z[j] * z[k];
                        c += 1;
                    }
                }
            }
        }
        out
    }
}

/// Ridge-penalised IRLS for a GLM with `link`; returns the coefficients.
fn irls(a: &DMatrix<f64>, y: &[f64], link: Link) -> DVector<f64> {
    let (n, p) = (a.nrows(), a.ncols());
    let mean = y.iter().sum::<f64>() / n as f64;
    let mut beta = DVector::zeros(p);
    beta[0] = match link {
        Link::Log => (mean + 1e-3).ln(),
        Link::Logit => ((mean + 1e-3) / (1.0 - mean + 1e-3)).ln(),
    };
    for _ in 0..100 {
        let eta = (a * &beta).map(|e| e.clamp(-30.0, 30.0));
        let mut w = DVector::zeros(n);
        let mut z = DVector::zeros(n);
        for i in 0..n {
            let (mu, wi) = match link {
                Link::Log => {
                    let mu = eta[i].exp();
                    (mu, mu)
                }
                Link::Logit => {
                    let mu = 1.0 / (1.0 + (-eta[i]).exp());
                    (mu, mu * (1.0 - mu))
                }
            };
            let wi = wi.max(1e-8);
            w[i] = wi;
            z[i] = eta[i] + (y[i] - mu) / wi;
        }
        let mut lhs = a.transpose() * DMatrix::from_diagonal(&w) * a;
        for j in 1..p {
            lhs[(j, j)] += RIDGE;
        }
        let rhs = a.transpose() * w.component_mul(&z);
        let Some(next) = lhs.cholesky().map(|c| c.solve(&rhs)) else {
            break;
        };
        let change = (&next - &beta).amax();
        beta = next;
        if change < 1e-9 {
            break;
        }
    }
    beta
}

fn predict(a: &DMatrix<f64>, beta: &DVector<f64>, link: Link) -> Vec<f64> {
    (a * beta)
        .iter()
        .map(|&e| {
            let e = e.clamp(-30.0, 30.0);
            match link {
                Link::Log => e.exp(),
                Link::Logit => 1.0 / (1.0 + (-e).exp()),
            }
        })
        .collect()
}

/// Out-of-fold predictions of one split for `y`: constant, Poisson, hurdle, and P(y > 0).
fn fit_split(x: &DMatrix<f64>, y: &[f64], split: &Split) -> [Vec<f64>; 4] {
    let xt = x.select_rows(&split.train);
    let xs = x.select_rows(&split.test);
    let yt: Vec<f64> = split.train.iter().map(|&i| y[i]).collect();
    let feats = Features::fit(&xt);
    let (at, as_) = (feats.design(&xt, true), feats.design(&xs, true));
    let mean = yt.iter().sum::<f64>() / yt.len() as f64;
    let constant = vec![mean; split.test.len()];
    let poisson = predict(&as_, &irls(&at, &yt, Link::Log), Link::Log);
    let nonzero: Vec<f64> = yt.iter().map(|&v| f64::from(u8::from(v > 0.0))).collect();
    let p = predict(&as_, &irls(&at, &nonzero, Link::Logit), Link::Logit);
    let pos: Vec<usize> = (0..yt.len()).filter(|&i| yt[i] > 0.0).collect();
    let positive_mean: Vec<f64> = if pos.len() >= 3 {
        let xp = xt.select_rows(&pos);
        let yp: Vec<f64> = pos.iter().map(|&i| yt[i]).collect();
        // few non-zero rows: linear features only, so the fit has fewer weights than rows
        let quadratic = pos.len() > 2 * at.ncols();
        let fp = Features::fit(&xp);
        let beta = irls(&fp.design(&xp, quadratic), &yp, Link::Log);
        predict(&fp.design(&xs, quadratic), &beta, Link::Log)
    } else {
        let m = pos.iter().map(|&i| yt[i]).sum::<f64>() / pos.len().max(1) as f64;
        vec![m; split.test.len()]
    };
    let hurdle = p.iter().zip(&positive_mean).map(|(a, b)| a * b).collect();
    [constant, poisson, hurdle, p]
}

/// Cross-validate the count models on `splits` for every zero-inflated count target of `ds`
/// (targets fitted through a log are skipped). Metrics are in the target's units.
pub fn cross_validate_counts(
    ds: &Dataset,
    splits: &[Split],
) -> Result<(Vec<ModelCv>, Vec<ClassifierScore>), SurrogateError> {
    let count_targets: Vec<usize> = (0..ds.targets.len())
        .filter(|&j| {
            !ds.log_targets[j]
                && is_zero_inflated_count(
                    &ds.y_original.column(j).iter().copied().collect::<Vec<_>>(),
                )
        })
        .collect();
    let names = [
        "constant",
        "poisson (log link)",
        "hurdle (logit × log link)",
    ];
    let mut models: Vec<ModelCv> = names
        .iter()
        .map(|n| ModelCv {
            model: n.to_string(),
            targets: Vec::new(),
            oof_first_repeat: DMatrix::from_element(ds.rows(), count_targets.len(), f64::NAN),
        })
        .collect();
    let mut classifiers = Vec::new();
    for (c, &j) in count_targets.iter().enumerate() {
        let y: Vec<f64> = ds.y_original.column(j).iter().copied().collect();
        let mut per_model: Vec<(Vec<FoldMetrics>, Vec<f64>, Vec<f64>)> =
            vec![(Vec::new(), Vec::new(), Vec::new()); 3];
        let (mut right, mut majority_right, mut total) = (0usize, 0usize, 0usize);
        for split in splits {
            let preds = fit_split(&ds.x, &y, split);
            let t: Vec<f64> = split.test.iter().map(|&i| y[i]).collect();
            for (m, pred) in preds[..3].iter().enumerate() {
                per_model[m].0.push(FoldMetrics {
                    repeat: split.repeat,
                    fold: split.fold,
                    metrics: Metrics::compute(&t, pred),
                });
                per_model[m].1.extend(&t);
                per_model[m].2.extend(pred);
                if split.repeat == 0 {
                    for (k, &i) in split.test.iter().enumerate() {
                        models[m].oof_first_repeat[(i, c)] = pred[k];
                    }
                }
            }
            let train_nonzero = split.train.iter().filter(|&&i| y[i] > 0.0).count();
            let majority_nonzero = 2 * train_nonzero > split.train.len();
            for (k, &i) in split.test.iter().enumerate() {
                let truth = y[i] > 0.0;
                right += usize::from((preds[3][k] > 0.5) == truth);
                majority_right += usize::from(majority_nonzero == truth);
                total += 1;
            }
        }
        for (m, (folds, t, p)) in per_model.into_iter().enumerate() {
            models[m].targets.push(TargetCv {
                target: ds.targets[j].clone(),
                folds,
                overall: Metrics::compute(&t, &p),
            });
        }
        classifiers.push(ClassifierScore {
            target: ds.targets[j].clone(),
            accuracy: right as f64 / total.max(1) as f64,
            majority_accuracy: majority_right as f64 / total.max(1) as f64,
            zero_share: y.iter().filter(|v| **v == 0.0).count() as f64 / y.len() as f64,
            rows: y.len(),
        });
    }
    if count_targets.is_empty() {
        models.clear();
    }
    Ok((models, classifiers))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn count_detection_needs_integers_mostly_zero_and_some_nonzero() {
        assert!(is_zero_inflated_count(&[0.0, 0.0, 0.0, 1.0, 2.0, 5.0]));
        assert!(!is_zero_inflated_count(&[0.0, 0.0, 0.0, 1.5, 2.0, 5.0]));
        assert!(!is_zero_inflated_count(&[0.0, 1.0, 2.0, 3.0]));
        assert!(!is_zero_inflated_count(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]));
    }

    #[test]
    fn poisson_irls_recovers_a_log_linear_rate() {
        // y = exp(0.5 + 0.8 z) exactly (no noise): the fit's rate matches closely
        let n = 50;
        let x = DMatrix::from_fn(n, 1, |i, _| -1.0 + 2.0 * i as f64 / (n - 1) as f64);
        let y: Vec<f64> = (0..n).map(|i| (0.5 + 0.8 * x[(i, 0)]).exp()).collect();
        let f = Features::fit(&x);
        let a = f.design(&x, false);
        let mu = predict(&a, &irls(&a, &y, Link::Log), Link::Log);
        let worst = mu
            .iter()
            .zip(&y)
            .map(|(m, t)| (m / t - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.05, "relative error {worst}");
    }
}
