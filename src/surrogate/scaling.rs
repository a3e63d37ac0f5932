//! Per-column scaling of inputs and targets: min–max to [0, 1] (thesis eq. 6.5) or
//! standardisation to zero mean and unit variance. Fitted on training rows only and saved
//! in the model, so a prediction is scaled exactly as the training data were.

use serde::{Deserialize, Serialize};

/// How columns are scaled before training.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ScalingKind {
    /// (x − min)/(max − min) → [0, 1] on the training data (thesis eq. 6.5).
    MinMax,
    /// (x − mean)/sd.
    Standard,
}

impl std::str::FromStr for ScalingKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "minmax" | "min-max" => Ok(ScalingKind::MinMax),
            "standard" | "std" | "zscore" => Ok(ScalingKind::Standard),
            other => Err(format!("unknown scaling `{other}` (minmax, standard)")),
        }
    }
}

/// A fitted affine map per column: scaled = (raw − offset)/scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scaler {
    pub kind: ScalingKind,
    pub offset: Vec<f64>,
    pub scale: Vec<f64>,
}

impl Scaler {
    /// Fit to `columns` (each a column of raw values). A constant column gets scale 1 so
    /// that it maps to 0 instead of dividing by zero.
    pub fn fit(kind: ScalingKind, columns: &[Vec<f64>]) -> Scaler {
        let mut offset = Vec::with_capacity(columns.len());
        let mut scale = Vec::with_capacity(columns.len());
        for col in columns {
            let (o, s) = match kind {
                ScalingKind::MinMax => {
                    let lo = col.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = col.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    (lo, hi - lo)
                }
                ScalingKind::Standard => {
                    let n = col.len() as f64;
                    let mean = col.iter().sum::<f64>() / n;
                    let var = col.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
                    (mean, var.sqrt())
                }
            };
            offset.push(o);
            scale.push(if s > 0.0 && s.is_finite() { s } else { 1.0 });
        }
        Scaler {
            kind,
            offset,
            scale,
        }
    }

    pub fn columns(&self) -> usize {
        self.offset.len()
    }

    pub fn transform(&self, column: usize, raw: f64) -> f64 {
        (raw - self.offset[column]) / self.scale[column]
    }

    pub fn inverse(&self, column: usize, scaled: f64) -> f64 {
        scaled * self.scale[column] + self.offset[column]
    }
}
