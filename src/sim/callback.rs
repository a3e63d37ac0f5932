//! Callbacks and their schedules (Oceananigans' `callback.jl` and schedules): a callback is
//! called after a step when its [`Schedule`] is due, reads the simulation, updates the run's
//! own state `S` (a recorder, samples …) and may stop the run.

use super::Simulation;
use super::run::End;
use anyhow::Result;
use std::time::{Duration, Instant};

/// When a callback fires (after a step; the initial state is a callback's
/// [`Callback::initialize`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Schedule {
    /// After every step.
    Always,
    /// Every `n` steps (the step count is a multiple of `n`).
    Iterations(u64),
    /// At these steps (sorted).
    Steps(Vec<u64>),
    /// Whenever the time passes a multiple of this interval.
    Time(f64),
    /// When this much wall-clock time has passed since the callback last fired (or the run
    /// began).
    WallTime(Duration),
    /// At the run's stop iteration.
    Last,
    /// When any of these is due.
    Any(Vec<Schedule>),
}

impl Schedule {
    /// Whether the schedule is due after the step described by `ctx`, for a callback that
    /// last fired at `last_fired`.
    pub fn due(&self, ctx: &Context, last_fired: Instant) -> bool {
        match self {
            Schedule::Always => true,
            Schedule::Iterations(n) => ctx.step.is_multiple_of((*n).max(1)),
            Schedule::Steps(at) => at.binary_search(&ctx.step).is_ok(),
            Schedule::Time(interval) => {
                // a small tolerance, so a step landing on a multiple up to round-off counts
                let k = |t: f64| (t / interval + 1e-9).floor();
                k(ctx.time) > k(ctx.previous_time)
            }
            Schedule::WallTime(every) => last_fired.elapsed() >= *every,
            Schedule::Last => ctx.step == ctx.stop_iteration,
            Schedule::Any(all) => all.iter().any(|s| s.due(ctx, last_fired)),
        }
    }
}

/// What a callback sees of the run besides the simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Context {
    pub step: u64,
    pub time: f64,
    /// Time before this step.
    pub previous_time: f64,
    pub stop_iteration: u64,
    /// Largest filament length error seen by the guard so far (as a fraction).
    pub max_length_error: f64,
}

/// Continue, or stop the run with this end.
#[derive(Debug)]
pub enum Action {
    Continue,
    Stop(End),
}

/// A callback of a [`super::Run`] over run state `S`.
pub trait Callback<S> {
    /// Called once before the first step of a run that starts at step 0 (not on a resume).
    fn initialize(&mut self, _sim: &Simulation, _state: &mut S) -> Result<Action> {
        Ok(Action::Continue)
    }

    /// Called after a step when the schedule is due.
    fn call(&mut self, sim: &Simulation, state: &mut S, ctx: &mut Context) -> Result<Action>;

    /// Called once when the run ends, however it ends.
    fn finalize(&mut self, _sim: &Simulation, _state: &mut S, _end: &End) -> Result<()> {
        Ok(())
    }
}

impl<S, C: Callback<S> + ?Sized> Callback<S> for Box<C> {
    fn initialize(&mut self, sim: &Simulation, state: &mut S) -> Result<Action> {
        (**self).initialize(sim, state)
    }

    fn call(&mut self, sim: &Simulation, state: &mut S, ctx: &mut Context) -> Result<Action> {
        (**self).call(sim, state, ctx)
    }

    fn finalize(&mut self, sim: &Simulation, state: &mut S, end: &End) -> Result<()> {
        (**self).finalize(sim, state, end)
    }
}

/// A callback from a closure (called when due; no initialize or finalize).
pub fn from_fn<S, F>(f: F) -> FnCallback<F>
where
    F: FnMut(&Simulation, &mut S, &mut Context) -> Result<Action>,
{
    FnCallback(f)
}

/// See [`from_fn`].
pub struct FnCallback<F>(F);

impl<S, F> Callback<S> for FnCallback<F>
where
    F: FnMut(&Simulation, &mut S, &mut Context) -> Result<Action>,
{
    fn call(&mut self, sim: &Simulation, state: &mut S, ctx: &mut Context) -> Result<Action> {
        (self.0)(sim, state, ctx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx(step: u64, time: f64, previous_time: f64) -> Context {
        Context {
            step,
            time,
            previous_time,
            stop_iteration: 10,
            max_length_error: 0.0,
        }
    }

    #[test]
    fn schedules_fire_where_they_say() {
        let now = Instant::now();
        assert!(Schedule::Iterations(4).due(&ctx(8, 0.8, 0.7), now));
        assert!(!Schedule::Iterations(4).due(&ctx(9, 0.9, 0.8), now));
        assert!(Schedule::Steps(vec![2, 5]).due(&ctx(5, 0.0, 0.0), now));
        assert!(!Schedule::Steps(vec![2, 5]).due(&ctx(4, 0.0, 0.0), now));
        assert!(Schedule::Last.due(&ctx(10, 0.0, 0.0), now));
        assert!(!Schedule::Last.due(&ctx(9, 0.0, 0.0), now));
        // 0.3 = 3·0.1 up to round-off: the crossing is seen once
        let t = 0.1 + 0.1 + 0.1;
        assert!(Schedule::Time(0.1).due(&ctx(3, t, 0.2), now));
        assert!(!Schedule::Time(0.1).due(&ctx(4, 0.35, t), now));
        assert!(Schedule::Time(0.25).due(&ctx(4, 0.26, 0.24), now));
        let either = Schedule::Any(vec![Schedule::Iterations(3), Schedule::Last]);
        assert!(either.due(&ctx(3, 0.0, 0.0), now) && either.due(&ctx(10, 0.0, 0.0), now));
        assert!(!either.due(&ctx(4, 0.0, 0.0), now));
        assert!(!Schedule::WallTime(Duration::from_secs(60)).due(&ctx(1, 0.0, 0.0), now));
        assert!(Schedule::WallTime(Duration::ZERO).due(&ctx(1, 0.0, 0.0), now));
    }
}
