//! The stability guard (Oceananigans' `nan_checker.jl`, widened): after every step it checks
//! the model for non-finite values, the CFL bound and the filaments' length error
//! ([`Simulation::check_measuring`]), stops the run as unstable past a bound, and keeps the
//! largest length error seen — the one place a run tracks it.

use super::Simulation;
use super::callback::{Action, Callback, Context};
use super::run::End;
use anyhow::Result;

/// The guard callback; [`super::Run::new`] installs it first, on every step.
#[derive(Clone, Copy, Debug, Default)]
pub struct StabilityGuard {
    /// Also check the state before the first step (an error, not an unstable end: a case
    /// that is unstable as built has no summary row). The error holds the
    /// [`crate::error::Instability`] (`downcast_ref`), so a campaign retries it at a smaller dt.
    pub check_initial: bool,
}

impl<S> Callback<S> for StabilityGuard {
    fn initialize(&mut self, sim: &Simulation, _state: &mut S) -> Result<Action> {
        if self.check_initial
            && let Err(e) = sim.check()
        {
            return Err(anyhow::Error::new(e).context("unstable before the first step"));
        }
        Ok(Action::Continue)
    }

    fn call(&mut self, sim: &Simulation, _state: &mut S, ctx: &mut Context) -> Result<Action> {
        Ok(
            match sim.check_measuring().and_then(|e| before_filter(sim, e)) {
                Ok(e) => {
                    ctx.max_length_error = ctx.max_length_error.max(e);
                    Action::Continue
                }
                Err(e) => Action::Stop(End::Unstable(e)),
            },
        )
    }
}

/// The larger of `after` (the length error of the filtered state) and the bodies' length
/// errors before this step's spacing filter, checked against the bound: the guard judges the
/// state the scheme produced, not what the filter made of it (issue 33).
fn before_filter(sim: &Simulation, after: f64) -> Result<f64, crate::error::Instability> {
    let mut worst = after;
    for b in &sim.bodies {
        let e = b.filtered.length_error_before;
        if e > sim.guard.length_error_max {
            return Err(crate::error::Instability::LengthError {
                body: b.name.clone(),
                value: e,
                bound: sim.guard.length_error_max,
                step: sim.steps,
                time: sim.time(),
                dt: sim.dt,
            });
        }
        worst = worst.max(e);
    }
    Ok(worst)
}
