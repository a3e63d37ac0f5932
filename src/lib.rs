//! ibsweep: campaigns of 2D immersed-boundary simulations of flexible filaments,
//! membranes and walls in viscous channel flow.
//!
//! Data flows one way: scene parameters → [`sim::Simulation`] (grid + fluid + bodies +
//! stepper) → observers and checkpoints → Parquet store → surrogates / plots.
//!
//! | module | owns |
//! |---|---|
//! | [`grid`] | MAC grid geometry and staggered field storage |
//! | [`fluid`] | FFT × tridiagonal Poisson/Helmholtz solves and the Navier–Stokes step |
//! | [`ib`] | delta kernels, spreading and interpolation |
//! | [`body`] | filament/membrane energy and forces, tethers, target-point walls |
//! | [`stepper`] | fluid–structure time-stepping schemes and the stability guard |
//! | [`verify`] | the verification suite behind `ibsweep verify` |

pub mod accuracy;
pub mod bench;
pub mod body;
pub mod campaign;
pub mod case;
pub mod cli;
pub mod error;
pub mod fluid;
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
pub mod surrogate;
pub mod verify;
