//! Error types shared across the crate: bad configuration (refused before a run) and
//! instability (stops a run with the step, time, dt and quantity at fault).

use thiserror::Error;

/// A parameter that cannot be accepted. `field` names the parameter as the user wrote it.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("invalid `{field}`: {message}")]
pub struct ConfigError {
    pub field: String,
    pub message: String,
}

impl ConfigError {
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        ConfigError {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Why a run was stopped as unstable.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Instability {
    #[error("non-finite {quantity} at step {step}, t = {time:.6}, dt = {dt:e}")]
    NonFinite {
        quantity: String,
        step: u64,
        time: f64,
        dt: f64,
    },
    #[error("CFL number {cfl:.3} exceeds bound {bound} at step {step}, t = {time:.6}, dt = {dt:e}")]
    Cfl {
        cfl: f64,
        bound: f64,
        step: u64,
        time: f64,
        dt: f64,
    },
    #[error(
        "length error {value:.3e} of body `{body}` exceeds bound {bound} at step {step}, t = \
            {time:.6}, dt = {dt:e}"
    )]
    LengthError {
        body: String,
        value: f64,
        bound: f64,
        step: u64,
        time: f64,
        dt: f64,
    },
    #[error(
        "implicit force solve did not converge: residual {residual:.3e} after {iterations} GMRES \
            iterations at step {step}, t = {time:.6}, dt = {dt:e}"
    )]
    LinearSolve {
        iterations: usize,
        residual: f64,
        step: u64,
        time: f64,
        dt: f64,
    },
    #[error(
        "filaments frozen: the implicit force solve moved them by {ratio:.1e} of the \
         displacement the flow asks for (below the solve's tolerance) at step {step}, \
         t = {time:.6}, dt = {dt:e}; the elastic moduli are too stiff for this grid and dt"
    )]
    Frozen {
        ratio: f64,
        step: u64,
        time: f64,
        dt: f64,
    },
}

impl Instability {
    /// Short machine-readable name of the quantity that failed ("cfl", "length_error", …).
    pub fn quantity(&self) -> String {
        match self {
            Instability::NonFinite { quantity, .. } => format!("non_finite:{quantity}"),
            Instability::Cfl { .. } => "cfl".into(),
            Instability::LengthError { .. } => "length_error".into(),
            Instability::LinearSolve { .. } => "linear_solve".into(),
            Instability::Frozen { .. } => "frozen".into(),
        }
    }

    /// What to try instead, for messages: every kind of blow-up here is cured by a smaller
    /// dt; stiff elastic forces also by an implicit scheme.
    pub fn remedy(&self) -> String {
        let dt = match self {
            Instability::NonFinite { dt, .. }
            | Instability::Cfl { dt, .. }
            | Instability::LengthError { dt, .. }
            | Instability::LinearSolve { dt, .. }
            | Instability::Frozen { dt, .. } => *dt,
        };
        match self {
            Instability::Frozen { .. } => format!(
                "lower Ks or Kb, or take a smaller time step (e.g. --set dt={:e})",
                dt / 2.0
            ),
            Instability::Cfl { .. } | Instability::LinearSolve { .. } => {
                format!("try a smaller time step, e.g. --set dt={:e}", dt / 2.0)
            }
            _ => format!(
                "try a smaller time step (e.g. --set dt={:e}) or implicit elastic forces \
                 (--set scheme=implicit), which remove the stiffness limit on dt",
                dt / 2.0
            ),
        }
    }

    /// Simulation time at which the instability was detected.
    pub fn time(&self) -> f64 {
        match self {
            Instability::NonFinite { time, .. }
            | Instability::Cfl { time, .. }
            | Instability::LengthError { time, .. }
            | Instability::LinearSolve { time, .. }
            | Instability::Frozen { time, .. } => *time,
        }
    }
}
