//! ibsweep: campaigns of 2D immersed-boundary simulations of flexible filaments,
//! membranes and walls in viscous channel flow.
//!
//! Data flows one way: scene parameters → [`sim::Simulation`] (grid + fluid + bodies +
//! stepper) run by a [`sim::Run`] → its callbacks (observers, checkpoints) → Parquet store →
//! surrogates / plots. Imports between modules run one way too (`scripts/module_deps.py`
//! lists them and prints any cycle).
//!
//! | module | owns |
//! |---|---|
//! | [`grid`] | MAC grid geometry and staggered field storage |
//! | [`fluid`] | FFT × tridiagonal Poisson/Helmholtz solves, the Navier–Stokes stage, exact channel
//! flows |
//! | [`ib`] | delta kernels, spreading and interpolation (adjoint) |
//! | [`body`] | filament/membrane energy, forces and Jacobian, tethers, target-point walls, even
//! spacing |
//! | [`stepper`] | the model ([`stepper::model`]: grid + fluid + bodies + scheme) and the
//! fluid–structure schemes that step it (explicit, implicit with GMRES, Stokes) |
//! | [`stokeslet`] | the grid-free second method: the Gaussian blob's regularized Stokeslet in
//! closed form, dense mobilities, rigid-body rates |
//! | [`sim`] | the run loop: [`sim::Run`] (stop rule, wall-time limit, stop request), scheduled
//! callbacks, the stability guard, [`sim::snapshot`] (all solver state, named) |
//! | [`scene`] | the thesis's scenes: parameters, defaults, `--set` overrides, validation,
//! construction |
//! | [`observe`] | observables: shapes, time-series reductions, flow rates, orbit classes,
//! vorticity |
//! | [`case`] | one case: its id, the checkpoint format, the run's callbacks (recorder,
//! checkpointer, field snapshots, progress), summary row, evolution figure |
//! | [`campaign`] | sweep files, scheduler, store, SLURM arrays, adaptive refinement (case ids and
//! checkpoints re-exported from `case`) |
//! | [`folder`] | the campaign folder's layout: every path, the manifest, case record, retry and
//! failure records, the done marker |
//! | [`output`] | tables: the recorder's column store, polars DataFrames for every Parquet/CSV
//! file, merging and `--filter`; atomic writes; VTK files |
//! | [`plot`] | PNG figures: line charts, parity, regime maps, body shapes, fields |
//! | [`report`] | the self-contained HTML campaign report |
//! | [`surrogate`] | the network, smartcore baselines, cross-validation, intervals, count models |
//! | [`verify`] | the verification suite behind `ibsweep verify` |
//! | [`accuracy`] | error against cost over settings (`ibsweep accuracy`) |
//! | [`stability`] | stability maps over dt × Ks × Kb (`ibsweep stability`) |
//! | [`bench`] | solver throughput benchmarks (`ibsweep bench`) |
//! | [`provenance`] | git commit, host and time recorded with results |
//! | [`error`] | configuration and instability errors |
//! | [`rng`] | a small seeded random-number generator |
//! | [`cli`] | argument parsing and printing, one file per subcommand |
//! | [`console`] | lines to stdout and stderr that never panic |

pub mod accuracy;
pub mod bench;
pub mod body;
pub mod campaign;
pub mod case;
pub mod cli;
pub mod console;
pub mod error;
pub mod fluid;
pub mod folder;
pub mod grid;
pub mod ib;
pub mod observe;
pub mod output;
pub mod plot;
pub mod provenance;
pub mod report;
pub mod rng;
pub mod scene;
pub mod sim;
pub mod stability;
pub mod stepper;
pub mod stokeslet;
pub mod surrogate;
pub mod verify;
