//! Surrogate models of campaign results (SPEC §8, thesis §6.2.2, §6.3.3, §7.3.2): a
//! feed-forward network written here on nalgebra, trained by Levenberg–Marquardt or Adam
//! with early stopping, judged by k-fold cross-validation against smartcore baselines on the
//! same folds, and saved to a JSON file that `ibsweep predict` loads.
//!
//! | file | owns |
//! |---|---|
//! | `mlp.rs` | the network: layers, activations, forward pass, gradient, Jacobian |
//! | `train.rs` | Levenberg–Marquardt and Adam, validation split, early stopping, restarts |
//! | `scaling.rs` | min–max (eq. 6.5) and standard scaling, saved with the model |
//! | `dataset.rs` | input/target columns from a table, with errors naming file and column |
//! | `cv.rs` | k-fold and repeated k-fold splits, seed derivation |
//! | `metrics.rs` | standard R², the thesis's R² (eq. 6.4), MSE, MAE |
//! | `baselines.rs` | smartcore linear, ridge, random forest, k-NN, SVR |
//! | `pipeline.rs` | cross-validation (nested for the architecture), final fit |
//! | `model.rs` | the model file (save, load, predict, prediction intervals) |
//! | `ensemble.rs` | the k-fold networks, their spread, split-conformal calibration |
//! | `counts.rs` | constant, Poisson and hurdle models and a zero/non-zero classifier for
//! mostly-zero counts |
//! | `report.rs` | the CV table printed by `ibsweep fit` |
//! | `study.rs` | a fit study as `ibsweep fit` runs it: checked dataset, report text, parity
//! figures, out-of-fold table |

pub mod baselines;
pub mod counts;
pub mod cv;
pub mod dataset;
pub mod ensemble;
pub mod metrics;
pub mod mlp;
pub mod model;
pub mod pipeline;
pub mod report;
pub mod scaling;
pub mod study;
pub mod train;

use thiserror::Error;

pub use baselines::{ALL_BASELINES, Baseline};
pub use dataset::{Dataset, InputSpec};
pub use metrics::Metrics;
pub use mlp::{Activation, Mlp};
pub use model::{ScaledNetwork, SurrogateModel};
pub use pipeline::{ArchitectureChoice, FitOptions, FitOutcome, fit_and_cross_validate};
pub use scaling::{Scaler, ScalingKind};
pub use train::{Optimizer, TrainConfig, TrainReport, train};

/// Why a fit or a prediction was refused. Data errors name the file and the column.
#[derive(Debug, Error)]
pub enum SurrogateError {
    #[error("{file}: no column `{column}` (columns: {available})")]
    MissingColumn {
        file: String,
        column: String,
        available: String,
    },
    #[error("{file}: column `{column}` is not numeric ({found})")]
    NonNumeric {
        file: String,
        column: String,
        found: String,
    },
    #[error("{file}: column `{column}`, row {row}: {message}")]
    BadValue {
        file: String,
        column: String,
        row: usize,
        message: String,
    },
    #[error(
        "{file}: {rows} usable rows are too few for {folds}-fold cross-validation (need at least \
            {needed})"
    )]
    TooFewRows {
        file: String,
        rows: usize,
        folds: usize,
        needed: usize,
    },
    #[error(
        "{file}: target column `{column}` is {value} in all {rows} rows: there is nothing to fit"
    )]
    ConstantTarget {
        file: String,
        column: String,
        value: f64,
        rows: usize,
    },
    #[error("{0}")]
    Config(String),
    #[error("model file {path}: {message}")]
    ModelFile { path: String, message: String },
    #[error("baseline {name}: {message}")]
    Baseline { name: String, message: String },
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
}
