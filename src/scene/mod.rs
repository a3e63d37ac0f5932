//! The named scenes of the thesis: parameters, defaults, validation, and construction of a
//! [`crate::sim::Simulation`] from resolved parameters.

pub mod build;
pub mod memory;
pub mod params;
pub mod registry;

pub use build::{Built, SceneLayout, build};
pub use params::{Params, Value};
pub use registry::{SceneDef, case_file, scene, scene_names};
