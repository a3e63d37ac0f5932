//! Training one network on scaled data: Levenberg–Marquardt (what the thesis used through
//! MATLAB's `fitnet`; second-order, best for small nets) or Adam (first-order, for nets with
//! more parameters than LM's `p × p` solve can afford), both with early stopping on a
//! held-out validation part of the training rows and the weights of the best validation
//! epoch kept. Everything random (validation rows, initial weights, mini-batches) is drawn
//! from the seed, so a given seed always gives the same network.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::cv::{derive_seed, shuffled};
use super::mlp::{Activation, Mlp};
use crate::rng::SplitMix64;

/// Which optimiser trains the network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Optimizer {
    /// Levenberg–Marquardt when the net has at most [`TrainConfig::lm_max_parameters`]
    /// parameters, Adam otherwise.
    Auto,
    LevenbergMarquardt,
    Adam,
}

impl std::str::FromStr for Optimizer {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "auto" => Ok(Optimizer::Auto),
            "lm" | "levenberg-marquardt" | "levenberg_marquardt" => {
                Ok(Optimizer::LevenbergMarquardt)
            }
            "adam" => Ok(Optimizer::Adam),
            other => Err(format!("unknown optimizer `{other}` (auto, lm, adam)")),
        }
    }
}

impl Optimizer {
    pub fn name(self) -> &'static str {
        match self {
            Optimizer::Auto => "auto",
            Optimizer::LevenbergMarquardt => "levenberg_marquardt",
            Optimizer::Adam => "adam",
        }
    }
}

/// Settings of one training run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Widths of the hidden layers, e.g. `[10]` or `[9, 9, 9]`.
    pub hidden: Vec<usize>,
    pub activation: Activation,
    pub optimizer: Optimizer,
    /// Levenberg–Marquardt iterations at most.
    pub max_epochs: usize,
    /// Fraction of the training rows held out for early stopping (MATLAB's default 0.15);
    /// 0 trains on all rows until convergence or `max_epochs`.
    pub validation_fraction: f64,
    /// LM stops after this many iterations without the validation error falling by
    /// `min_relative_improvement` (relative to its value at the last such fall).
    pub patience: usize,
    pub min_relative_improvement: f64,
    /// Stop once the training MSE on the scaled targets is this low (MATLAB's `goal`): an
    /// RMS error of 3e-4 of the target range is far below the scatter of any campaign.
    pub mse_goal: f64,
    /// Independent initialisations; the one with the lowest validation error is kept.
    pub restarts: usize,
    pub seed: u64,
    /// `Auto` uses LM up to this many parameters (its linear solve is
    /// min(rows·outputs, parameters)³).
    pub lm_max_parameters: usize,
    pub adam_learning_rate: f64,
    pub adam_batch_size: usize,
    /// Adam epochs at most, and epochs without a better validation error before it stops
    /// (an Adam epoch moves the weights far less than an LM step).
    pub adam_max_epochs: usize,
    pub adam_patience: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            hidden: vec![10],
            activation: Activation::Tanh,
            optimizer: Optimizer::Auto,
            max_epochs: 1000,
            validation_fraction: 0.15,
            patience: 20,
            min_relative_improvement: 0.01,
            mse_goal: 1e-7,
            restarts: 3,
            seed: 1,
            lm_max_parameters: 600,
            adam_learning_rate: 0.01,
            adam_batch_size: 32,
            adam_max_epochs: 5000,
            adam_patience: 250,
        }
    }
}

impl TrainConfig {
    /// The optimiser actually used for a net of `parameters` weights and biases.
    pub fn resolved_optimizer(&self, parameters: usize) -> Optimizer {
        match self.optimizer {
            Optimizer::Auto if parameters <= self.lm_max_parameters => {
                Optimizer::LevenbergMarquardt
            }
            Optimizer::Auto => Optimizer::Adam,
            other => other,
        }
    }
}

/// What happened in a training run (of the restart that was kept).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainReport {
    pub optimizer: Optimizer,
    pub parameters: usize,
    pub train_rows: usize,
    pub validation_rows: usize,
    /// Epochs run (LM: accepted steps) before stopping.
    pub epochs: usize,
    /// Epoch whose weights were kept (lowest validation error; the last without validation).
    pub best_epoch: usize,
    /// MSE on the scaled targets of the kept weights.
    pub train_mse: f64,
    pub validation_mse: Option<f64>,
    pub stop_reason: String,
    /// Which of the restarts was kept.
    pub restart: usize,
}

/// Train a network on `x` (`inputs × n`) and `y` (`outputs × n`), both already scaled.
pub fn train(x: &DMatrix<f64>, y: &DMatrix<f64>, config: &TrainConfig) -> (Mlp, TrainReport) {
    assert_eq!(
        x.ncols(),
        y.ncols(),
        "inputs and targets have different row counts"
    );
    let n = x.ncols();
    // Hold out a validation part only when enough rows remain to train on.
    let n_val = if config.validation_fraction > 0.0 && n >= 8 {
        ((config.validation_fraction * n as f64).round() as usize).clamp(1, n / 2)
    } else {
        0
    };
    let order = shuffled(n, derive_seed(config.seed, &[0]));
    let mut val_idx: Vec<usize> = order[..n_val].to_vec();
    let mut train_idx: Vec<usize> = order[n_val..].to_vec();
    val_idx.sort_unstable();
    train_idx.sort_unstable();
    let (xt, yt) = (x.select_columns(&train_idx), y.select_columns(&train_idx));
    let validation = (n_val > 0).then(|| (x.select_columns(&val_idx), y.select_columns(&val_idx)));

    let mut best: Option<(Mlp, TrainReport)> = None;
    for restart in 0..config.restarts.max(1) {
        let mut rng = SplitMix64::new(derive_seed(config.seed, &[1 + restart as u64]));
        let mut net = Mlp::new(
            x.nrows(),
            &config.hidden,
            y.nrows(),
            config.activation,
            &mut rng,
        );
        let optimizer = config.resolved_optimizer(net.parameter_count());
        let mut report = match optimizer {
            Optimizer::Adam => adam(&mut net, &xt, &yt, validation.as_ref(), config, &mut rng),
            _ => levenberg_marquardt(&mut net, &xt, &yt, validation.as_ref(), config),
        };
        report.restart = restart;
        report.validation_rows = n_val;
        let score = |r: &TrainReport| r.validation_mse.unwrap_or(r.train_mse);
        let better = match &best {
            None => true,
            Some((_, b)) => score(&report) < score(b),
        };
        if better {
            best = Some((net, report));
        }
    }
    best.expect("at least one restart")
}

fn mse(net: &Mlp, x: &DMatrix<f64>, y: &DMatrix<f64>) -> f64 {
    (net.predict(x) - y).norm_squared() / y.len() as f64
}

/// Tracks the best validation epoch and decides when to stop: after `patience` epochs in
/// which the best error did not fall by at least `min_relative_improvement` below the
/// error at the last such fall. The best weights are kept whatever their margin; the margin
/// only ends the long tails in which a noiseless fit creeps down by parts per million.
struct EarlyStopping {
    best_theta: DVector<f64>,
    best_score: f64,
    best_epoch: usize,
    reference_score: f64,
    reference_epoch: usize,
    patience: usize,
    min_relative_improvement: f64,
}

impl EarlyStopping {
    fn new(
        theta: DVector<f64>,
        score: f64,
        patience: usize,
        min_relative_improvement: f64,
    ) -> Self {
        EarlyStopping {
            best_theta: theta,
            best_score: score,
            best_epoch: 0,
            reference_score: score,
            reference_epoch: 0,
            patience,
            min_relative_improvement,
        }
    }

    /// Record epoch `epoch`; `true` when training should stop.
    fn update(&mut self, epoch: usize, theta: &DVector<f64>, score: f64) -> bool {
        if score < self.best_score {
            self.best_score = score;
            self.best_theta.copy_from(theta);
            self.best_epoch = epoch;
        }
        if score < self.reference_score * (1.0 - self.min_relative_improvement) {
            self.reference_score = score;
            self.reference_epoch = epoch;
        }
        epoch - self.reference_epoch >= self.patience
    }
}

/// Levenberg–Marquardt on ½‖r‖²: step δ = (JᵀJ + μI)⁻¹Jᵀr, μ divided by 10 after a step
/// that lowers the error and multiplied by 10 until one does (MATLAB `trainlm`'s schedule).
/// When there are fewer residuals than parameters the same step is computed as
/// Jᵀ(JJᵀ + μI)⁻¹r, which is cheaper and identical.
fn levenberg_marquardt(
    net: &mut Mlp,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    validation: Option<&(DMatrix<f64>, DMatrix<f64>)>,
    config: &TrainConfig,
) -> TrainReport {
    let val_mse = |net: &Mlp| validation.map(|(xv, yv)| mse(net, xv, yv));
    let mut lm = LmState::new(net, x, y);
    let mut stopper = EarlyStopping::new(
        lm.theta.clone(),
        val_mse(net).unwrap_or(lm.sse),
        config.patience,
        config.min_relative_improvement,
    );
    let mut epochs = 0;
    let mut stop_reason = "max_epochs".to_string();
    for epoch in 1..=config.max_epochs {
        let gradient = lm.jac.transpose() * &lm.r;
        if gradient.amax() < 1e-12 {
            stop_reason = "gradient below 1e-12".into();
            break;
        }
        if !lm.advance(net, x, y) {
            stop_reason = "mu above 1e10".into();
            break;
        }
        epochs = epoch;
        lm.refresh(net, x, y);
        let score = val_mse(net).unwrap_or(lm.sse);
        if stopper.update(epoch, &lm.theta, score) && validation.is_some() {
            stop_reason = format!(
                "validation error not 1 % lower for {} epochs",
                config.patience
            );
            break;
        }
        if lm.sse / lm.r.len() as f64 <= config.mse_goal {
            stop_reason = format!("training MSE below the goal {:e}", config.mse_goal);
            break;
        }
    }
    let (best, best_epoch) = match validation {
        Some(_) => (&stopper.best_theta, stopper.best_epoch),
        None => (&lm.theta, epochs),
    };
    net.set_parameters(best);
    TrainReport {
        optimizer: Optimizer::LevenbergMarquardt,
        parameters: net.parameter_count(),
        train_rows: x.ncols(),
        validation_rows: 0,
        epochs,
        best_epoch,
        train_mse: mse(net, x, y),
        validation_mse: val_mse(net),
        stop_reason,
        restart: 0,
    }
}

/// Levenberg–Marquardt's state: the accepted parameters, the damping μ, and the residuals,
/// Jacobian and squared error at the accepted parameters.
struct LmState {
    theta: DVector<f64>,
    mu: f64,
    r: DVector<f64>,
    jac: DMatrix<f64>,
    sse: f64,
}

impl LmState {
    const MU_MAX: f64 = 1e10;

    fn new(net: &Mlp, x: &DMatrix<f64>, y: &DMatrix<f64>) -> LmState {
        let (r, jac) = net.residuals_and_jacobian(x, y);
        LmState {
            theta: net.parameters(),
            mu: 1e-3,
            sse: r.norm_squared(),
            r,
            jac,
        }
    }

    /// Residuals, Jacobian and squared error at the network's parameters.
    fn refresh(&mut self, net: &Mlp, x: &DMatrix<f64>, y: &DMatrix<f64>) {
        (self.r, self.jac) = net.residuals_and_jacobian(x, y);
        self.sse = self.r.norm_squared();
    }

    /// Raise μ until a step lowers the error, take it and lower μ; `false` when μ passes
    /// its ceiling first.
    fn advance(&mut self, net: &mut Mlp, x: &DMatrix<f64>, y: &DMatrix<f64>) -> bool {
        loop {
            let Some(step) = lm_step(&self.jac, &self.r, self.mu) else {
                self.mu *= 10.0;
                if self.mu > Self::MU_MAX {
                    return false;
                }
                continue;
            };
            let trial = &self.theta - &step;
            net.set_parameters(&trial);
            let trial_sse = (net.predict(x) - y).norm_squared();
            if trial_sse < self.sse {
                self.theta = trial;
                self.mu = (self.mu * 0.1).max(1e-20);
                return true;
            }
            self.mu *= 10.0;
            if self.mu > Self::MU_MAX {
                net.set_parameters(&self.theta);
                return false;
            }
        }
    }
}

/// The damped Gauss–Newton step, or `None` when the damped system is not positive definite
/// (the caller then raises μ).
fn lm_step(jac: &DMatrix<f64>, r: &DVector<f64>, mu: f64) -> Option<DVector<f64>> {
    let (rows, params) = jac.shape();
    if rows >= params {
        let mut a = jac.transpose() * jac;
        for i in 0..params {
            a[(i, i)] += mu;
        }
        let g = jac.transpose() * r;
        a.cholesky().map(|c| c.solve(&g))
    } else {
        let mut b = jac * jac.transpose();
        for i in 0..rows {
            b[(i, i)] += mu;
        }
        b.cholesky().map(|c| jac.transpose() * c.solve(r))
    }
}

/// Adam (Kingma & Ba) on the MSE with shuffled mini-batches.
fn adam(
    net: &mut Mlp,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    validation: Option<&(DMatrix<f64>, DMatrix<f64>)>,
    config: &TrainConfig,
    rng: &mut SplitMix64,
) -> TrainReport {
    const BETA1: f64 = 0.9;
    const BETA2: f64 = 0.999;
    const EPS: f64 = 1e-8;
    let n = x.ncols();
    let batch = config.adam_batch_size.clamp(1, n);
    let val_mse = |net: &Mlp| validation.map(|(xv, yv)| mse(net, xv, yv));
    let mut theta = net.parameters();
    let mut m = DVector::zeros(theta.len());
    let mut v = DVector::zeros(theta.len());
    let mut t = 0i32;
    let mut stopper = EarlyStopping::new(
        theta.clone(),
        val_mse(net).unwrap_or_else(|| mse(net, x, y)),
        config.adam_patience,
        config.min_relative_improvement,
    );
    let mut epochs = 0;
    let mut stop_reason = "max_epochs".to_string();
    for epoch in 1..=config.adam_max_epochs {
        let order = shuffled(n, rng.next_u64());
        for chunk in order.chunks(batch) {
            let (xb, yb) = (x.select_columns(chunk), y.select_columns(chunk));
            let (_, g) = net.mse_and_gradient(&xb, &yb);
            t += 1;
            m = &m * BETA1 + &g * (1.0 - BETA1);
            v = &v * BETA2 + g.component_mul(&g) * (1.0 - BETA2);
            let m_hat = &m / (1.0 - BETA1.powi(t));
            let v_hat = &v / (1.0 - BETA2.powi(t));
            let step = m_hat.zip_map(&v_hat, |a, b| {
                config.adam_learning_rate * a / (b.sqrt() + EPS)
            });
            theta -= step;
            net.set_parameters(&theta);
        }
        epochs = epoch;
        let train_mse = mse(net, x, y);
        let score = val_mse(net).unwrap_or(train_mse);
        if stopper.update(epoch, &theta, score) && validation.is_some() {
            stop_reason = format!(
                "validation error not 1 % lower for {} epochs",
                config.adam_patience
            );
            break;
        }
        if train_mse <= config.mse_goal {
            stop_reason = format!("training MSE below the goal {:e}", config.mse_goal);
            break;
        }
    }
    if validation.is_some() {
        net.set_parameters(&stopper.best_theta);
    }
    let best_epoch = if validation.is_some() {
        stopper.best_epoch
    } else {
        epochs
    };
    TrainReport {
        optimizer: Optimizer::Adam,
        parameters: net.parameter_count(),
        train_rows: n,
        validation_rows: 0,
        epochs,
        best_epoch,
        train_mse: mse(net, x, y),
        validation_mse: val_mse(net),
        stop_reason,
        restart: 0,
    }
}
