//! Regression metrics: the standard R² = 1 − SSE/SST, the thesis's R² = 1 − SSE/Σ target²
//! (eq. 6.4, which credits a model for the targets' distance from zero, so it is close to 1
//! whenever the targets sit far from 0), MSE (eq. 6.3) and MAE.

use serde::{Deserialize, Serialize};

/// Metrics of predictions against targets.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    pub n: usize,
    /// 1 − SSE/SST; `None` when the targets do not vary (SST = 0).
    pub r2: Option<f64>,
    /// 1 − SSE/Σ target² (thesis eq. 6.4); `None` when every target is 0.
    pub r2_thesis: Option<f64>,
    pub mse: f64,
    pub mae: f64,
}

impl Metrics {
    pub fn compute(targets: &[f64], predictions: &[f64]) -> Metrics {
        assert_eq!(targets.len(), predictions.len(), "targets vs predictions");
        let n = targets.len();
        let nf = n as f64;
        let mean = targets.iter().sum::<f64>() / nf;
        let sse: f64 = targets
            .iter()
            .zip(predictions)
            .map(|(t, p)| (t - p).powi(2))
            .sum();
        let sst: f64 = targets.iter().map(|t| (t - mean).powi(2)).sum();
        let sum_sq: f64 = targets.iter().map(|t| t * t).sum();
        let sae: f64 = targets
            .iter()
            .zip(predictions)
            .map(|(t, p)| (t - p).abs())
            .sum();
        Metrics {
            n,
            r2: (sst > 0.0).then(|| 1.0 - sse / sst),
            r2_thesis: (sum_sq > 0.0).then(|| 1.0 - sse / sum_sq),
            mse: sse / nf,
            mae: sae / nf,
        }
    }
}

/// Mean and sample standard deviation of the defined values (`None` entries skipped).
pub fn mean_and_sd(values: impl IntoIterator<Item = Option<f64>>) -> Option<(f64, f64)> {
    let v: Vec<f64> = values.into_iter().flatten().collect();
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    Some((mean, sd))
}
