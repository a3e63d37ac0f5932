//! The named scenes of the thesis: parameters, defaults, validation, and construction of a
//! [`crate::sim::Simulation`] from resolved parameters.
//!
//! | file | owns |
//! |---|---|
//! | `params.rs` | [`Params`]: the resolved key → value map (private), checked overrides |
//! | `typed.rs` | typed parameter structs read from [`Params`] (`typed_params!`) |
//! | `key.rs` | the keys read or set by name outside the scene files |
//! | `numerics.rs` | the grid, step, scheme and kernel: typed accessors and setters |
//! | `parts.rs` | parameter groups and construction pieces several scenes share |
//! | `kinds/` | one file per scene: its typed parameters, bodies, flow and observables |
//! | `registry.rs` | the scenes' TOML defaults and docs, looked up by name |
//! | `build.rs` | a [`Built`] simulation from a scene name and its parameters |
//! | `memory.rs` | the peak-memory estimate checked before anything is allocated |

pub mod build;
pub mod key;
pub mod kinds;
pub mod memory;
pub mod numerics;
pub mod params;
pub mod parts;
pub mod registry;
pub mod typed;

pub use build::{Built, SceneLayout, body_points, build, kernel_stencil};
pub use numerics::{GridSpec, KernelSpec, Numerics};
pub use params::{Params, Value};
pub use registry::{SceneDef, case_file, scene, scene_names};
