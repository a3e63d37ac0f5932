//! Baseline regressors from smartcore, run on exactly the folds and the scaled data the
//! network sees, so the report shows whether the network earns its place: ordinary least
//! squares, ridge, random forest, k-nearest neighbours and an RBF support-vector regressor.
//! One target at a time (these models are single-output).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use smartcore::algorithm::neighbour::KNNAlgorithmName;
use smartcore::ensemble::random_forest_regressor::{
    RandomForestRegressor, RandomForestRegressorParameters,
};
use smartcore::linalg::basic::matrix::DenseMatrix;
use smartcore::linear::linear_regression::{
    LinearRegression, LinearRegressionParameters, LinearRegressionSolverName,
};
use smartcore::linear::ridge_regression::{
    RidgeRegression, RidgeRegressionParameters, RidgeRegressionSolverName,
};
use smartcore::neighbors::KNNWeightFunction;
use smartcore::neighbors::knn_regressor::{KNNRegressor, KNNRegressorParameters};
use smartcore::svm::Kernels;
use smartcore::svm::svr::{SVR, SVRParameters};

/// The baseline models. Their settings are fixed (not tuned on the folds) and stated in
/// [`Baseline::description`]; inputs are scaled like the network's and so is the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Baseline {
    Linear,
    Ridge,
    RandomForest,
    Knn,
    Svr,
}

pub const ALL_BASELINES: [Baseline; 5] = [
    Baseline::Linear,
    Baseline::Ridge,
    Baseline::RandomForest,
    Baseline::Knn,
    Baseline::Svr,
];

const RIDGE_ALPHA: f64 = 1.0;
const FOREST_TREES: usize = 200;
const KNN_K: usize = 5;
const SVR_C: f64 = 10.0;
const SVR_EPS: f64 = 0.01;

impl Baseline {
    pub fn name(self) -> &'static str {
        match self {
            Baseline::Linear => "linear",
            Baseline::Ridge => "ridge",
            Baseline::RandomForest => "random_forest",
            Baseline::Knn => "knn",
            Baseline::Svr => "svr",
        }
    }

    pub fn description(self) -> String {
        match self {
            Baseline::Linear => "ordinary least squares (smartcore LinearRegression, QR)".into(),
            Baseline::Ridge => {
                format!("ridge regression, alpha = {RIDGE_ALPHA} on standardised inputs")
            }
            Baseline::RandomForest => {
                format!("random forest, {FOREST_TREES} trees, all features per split, min leaf 1")
            }
            Baseline::Knn => format!("k-NN, k = {KNN_K}, inverse-distance weights"),
            Baseline::Svr => format!(
                "epsilon-SVR, RBF kernel, gamma = 1/(inputs · var), C = {SVR_C}, eps = {SVR_EPS} \
                    (scaled target)"
            ),
        }
    }

    /// Fit on `x_train` (`rows × inputs`) and `y_train`, predict `x_test`. `seed` drives
    /// the forest's bootstrap samples.
    pub fn fit_predict(
        self,
        x_train: &DMatrix<f64>,
        y_train: &[f64],
        x_test: &DMatrix<f64>,
        seed: u64,
    ) -> Result<Vec<f64>, String> {
        let xtr = dense(x_train)?;
        let xte = dense(x_test)?;
        let ytr = y_train.to_vec();
        let fail = |e: smartcore::error::Failed| format!("{}: {e}", self.name());
        match self {
            Baseline::Linear => {
                let params = LinearRegressionParameters::default()
                    .with_solver(LinearRegressionSolverName::QR);
                LinearRegression::fit(&xtr, &ytr, params)
                    .and_then(|m| m.predict(&xte))
                    .map_err(fail)
            }
            Baseline::Ridge => {
                let params = RidgeRegressionParameters::default()
                    .with_alpha(RIDGE_ALPHA)
                    // smartcore fits an intercept only with `normalize` (standardised inputs).
                    .with_normalize(true)
                    .with_solver(RidgeRegressionSolverName::Cholesky);
                RidgeRegression::fit(&xtr, &ytr, params)
                    .and_then(|m| m.predict(&xte))
                    .map_err(fail)
            }
            Baseline::RandomForest => {
                let params = RandomForestRegressorParameters::default()
                    .with_n_trees(FOREST_TREES)
                    .with_m(x_train.ncols())
                    .with_seed(seed);
                RandomForestRegressor::fit(&xtr, &ytr, params)
                    .and_then(|m| m.predict(&xte))
                    .map_err(fail)
            }
            Baseline::Knn => {
                let params = KNNRegressorParameters::default()
                    .with_k(KNN_K.min(x_train.nrows()))
                    .with_weight(KNNWeightFunction::Distance)
                    .with_algorithm(KNNAlgorithmName::LinearSearch);
                KNNRegressor::fit(&xtr, &ytr, params)
                    .and_then(|m| m.predict(&xte))
                    .map_err(fail)
            }
            Baseline::Svr => {
                // sklearn's gamma = "scale": 1/(features · variance of all inputs).
                let mean = x_train.mean();
                let var =
                    x_train.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x_train.len() as f64;
                let gamma = 1.0 / (x_train.ncols() as f64 * var.max(1e-12));
                let params = SVRParameters::default()
                    .with_c(SVR_C)
                    .with_eps(SVR_EPS)
                    .with_kernel(Kernels::rbf().with_gamma(gamma));
                let model = SVR::fit(&xtr, &ytr, &params).map_err(fail)?;
                model.predict(&xte).map_err(fail)
            }
        }
    }
}

fn dense(m: &DMatrix<f64>) -> Result<DenseMatrix<f64>, String> {
    // nalgebra stores column-major, which DenseMatrix accepts as is.
    DenseMatrix::new(m.nrows(), m.ncols(), m.as_slice().to_vec(), true).map_err(|e| e.to_string())
}
