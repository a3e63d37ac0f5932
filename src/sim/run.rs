//! The run loop (Oceananigans' `simulation.jl` and `run.jl`): a [`Run`] holds the stop
//! criteria and the callbacks, [`Run::run`] steps the model until one of them says stop.
//!
//! The one stop rule: a run ends after the integer number of steps [`steps_to`] gives for
//! `t_end` and `dt` (the last step lands on `t_end` to within one step; dt is never changed).
//! Before each step the run also stops on a request (Ctrl-C) or past its wall-time limit.

use super::Simulation;
use super::callback::{Action, Callback, Context, Schedule};
use super::guard::StabilityGuard;
use crate::error::Instability;
use anyhow::Result;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Number of steps of size `dt` to reach `t_end`: `⌈t_end/dt⌉`, less a round-off margin so a
/// ratio that is an integer up to round-off is not rounded up; at least one.
pub fn steps_to(t_end: f64, dt: f64) -> u64 {
    ((t_end / dt) - 1e-9).ceil().max(1.0) as u64
}

/// How a run ended.
#[derive(Debug)]
pub enum End {
    /// Reached the stop iteration.
    Finished,
    /// The guard (or the scheme's linear solve) found the state unstable.
    Unstable(Instability),
    /// Stopped on request (the stop flag).
    Requested,
    /// Stopped at the wall-time limit.
    WallTime,
}

/// What a finished [`Run::run`] reports.
#[derive(Debug)]
pub struct Report {
    pub end: End,
    /// Steps taken by this call (a resumed run counts from its checkpoint).
    pub steps_taken: u64,
    pub wall_seconds: f64,
    /// Largest filament length error the guard saw after any step of this call (fraction).
    pub max_length_error: f64,
}

struct Entry<'a, S> {
    schedule: Schedule,
    callback: Box<dyn Callback<S> + 'a>,
    last_fired: Instant,
}

/// Stop criteria and callbacks over run state `S` (whatever the callbacks fill: a recorder,
/// samples, counters).
pub struct Run<'a, S> {
    pub stop_iteration: u64,
    pub wall_time_limit: Option<Duration>,
    stop_flag: Option<&'a AtomicBool>,
    callbacks: Vec<Entry<'a, S>>,
}

impl<'a, S> Run<'a, S> {
    /// A run to step `stop_iteration`, with the stability guard as its first callback.
    pub fn new(stop_iteration: u64) -> Self {
        let mut run = Run {
            stop_iteration,
            wall_time_limit: None,
            stop_flag: None,
            callbacks: Vec::new(),
        };
        run.add(Schedule::Always, StabilityGuard::default());
        run
    }

    /// A run to `t_end` at the simulation's `dt` ([`steps_to`]).
    pub fn until(t_end: f64, dt: f64) -> Self {
        Self::new(steps_to(t_end, dt))
    }

    /// Let the guard also check the state before the first step (an error if unstable).
    pub fn guard_initial_state(mut self) -> Self {
        self.callbacks[0].callback = Box::new(StabilityGuard {
            check_initial: true,
        });
        self
    }

    /// Stop cleanly (before the next step) once `flag` is set.
    pub fn with_stop_flag(mut self, flag: &'a AtomicBool) -> Self {
        self.stop_flag = Some(flag);
        self
    }

    pub fn with_wall_time_limit(mut self, limit: Duration) -> Self {
        self.wall_time_limit = Some(limit);
        self
    }

    /// Add a callback; callbacks run in the order added, after the guard.
    pub fn add(&mut self, schedule: Schedule, callback: impl Callback<S> + 'a) -> &mut Self {
        self.callbacks.push(Entry {
            schedule,
            callback: Box::new(callback),
            last_fired: Instant::now(),
        });
        self
    }

    /// Step `sim` to the stop iteration (from wherever it is: a restored simulation resumes),
    /// calling the callbacks that are due after each step. A callback that stops the run
    /// skips the ones after it for that step; every callback's `finalize` then sees the end.
    pub fn run(&mut self, sim: &mut Simulation, state: &mut S) -> Result<Report> {
        let started = Instant::now();
        let first_step = sim.steps;
        for e in &mut self.callbacks {
            e.last_fired = started;
        }
        let mut ctx = Context {
            step: sim.steps,
            time: sim.time(),
            previous_time: sim.time(),
            stop_iteration: self.stop_iteration,
            max_length_error: 0.0,
        };
        let mut end = None;
        if sim.steps == 0 {
            for e in &mut self.callbacks {
                if let Action::Stop(why) = e.callback.initialize(sim, state)? {
                    end = Some(why);
                    break;
                }
            }
        }
        while end.is_none() {
            if sim.steps >= self.stop_iteration {
                end = Some(End::Finished);
                break;
            }
            if self.stop_flag.is_some_and(|f| f.load(Ordering::Relaxed)) {
                end = Some(End::Requested);
                break;
            }
            if self
                .wall_time_limit
                .is_some_and(|limit| started.elapsed() >= limit)
            {
                end = Some(End::WallTime);
                break;
            }
            ctx.previous_time = sim.time();
            if let Err(e) = sim.step_unchecked() {
                end = Some(End::Unstable(e));
                break;
            }
            ctx.step = sim.steps;
            ctx.time = sim.time();
            for e in &mut self.callbacks {
                if !e.schedule.due(&ctx, e.last_fired) {
                    continue;
                }
                e.last_fired = Instant::now();
                if let Action::Stop(why) = e.callback.call(sim, state, &mut ctx)? {
                    end = Some(why);
                    break;
                }
            }
        }
        let end = end.expect("the loop sets an end");
        for e in &mut self.callbacks {
            e.callback.finalize(sim, state, &end)?;
        }
        Ok(Report {
            end,
            steps_taken: sim.steps - first_step,
            wall_seconds: started.elapsed().as_secs_f64(),
            max_length_error: ctx.max_length_error,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stop_rule_counts_whole_steps() {
        assert_eq!(steps_to(0.6, 1e-4), 6000);
        assert_eq!(steps_to(1.0, 0.3), 4);
        assert_eq!(steps_to(0.3, 0.1), 3);
        assert_eq!(steps_to(1e-9, 1.0), 1);
    }
}
