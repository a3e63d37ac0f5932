//! Running a [`Simulation`] (the model: [`crate::stepper::model`]), shaped like Oceananigans.jl's
//! `src/Simulations/`: a [`Run`] is the stop criteria (stop iteration from `t_end` and `dt`
//! by [`steps_to`], the one stop rule; a wall-time limit; a stop request) plus callbacks on
//! iteration, time or wall-clock [`Schedule`]s; [`Run::run`] is the one loop that advances
//! the model and calls them. The stability [`guard`] (non-finite values, CFL, length error —
//! Oceananigans' NaN checker) is a callback like the recorder, the field writer, the
//! checkpointer and progress reports, which live with their owners (`case`, `accuracy`,
//! `verify`). [`snapshot`] is all solver state as named fields, for checkpoints.
//!
//! # Oceananigans' names and ibsweep's
//!
//! The names differ in one place: ibsweep's [`Simulation`] is Oceananigans' *model* (the
//! physics state), and ibsweep's [`Run`] is Oceananigans' *simulation* (the run loop).
//! Renaming would touch most of the crate, so the map is written here instead:
//!
//! | Oceananigans.jl | ibsweep |
//! |---|---|
//! | `RectilinearGrid` | [`crate::grid::Grid`] (staggered MAC cells, periodic in x) |
//! | `Model` (grid, fields, time stepper) | [`Simulation`]: grid, [`crate::fluid::FluidSolver`] |
//! | | and [`crate::fluid::FluidState`], bodies, kernel, scheme, dt, step count |
//! | `time_step!(model, Δt)` | [`Simulation::step`] |
//! | time stepper (`QuasiAdamsBashforth2`, …) | [`crate::stepper::Scheme`] and its `step` fns |
//! | `Simulation` (model, Δt, stop criteria) | [`Run`] ([`Run::until`], [`steps_to`]) |
//! | `run!(simulation)` | [`Run::run`] |
//! | `Callback`, `IterationInterval`, … | [`Callback`], [`Schedule`] |
//! | `NaNChecker` | [`guard::StabilityGuard`] |
//! | output writers (`JLD2Writer`, …) | `case::recorder::Recorder` (time series), |
//! | | `case::snapshots::FieldWriter` (PNG/VTK fields) |
//! | `Checkpointer` | `case::callbacks::Checkpointer`, saving a [`snapshot::Snapshot`] |
//! | `TimeStepWizard` | none (below) |
//!
//! The case layer's types are named in code spans, not links: `sim` sits below `case`.
//!
//! dt is fixed: there is no time-step wizard, since dt is part of a case's identity and the
//! guard stops a run whose CFL number passes its bound instead.

pub mod callback;
pub mod guard;
pub mod run;
pub mod snapshot;

pub use crate::stepper::model::{Guard, Simulation, Work};
pub use callback::{Action, Callback, Context, Schedule, from_fn};
pub use run::{End, Report, Run, steps_to};
