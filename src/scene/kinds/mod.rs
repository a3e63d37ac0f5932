//! One file per scene (`kinds/<name>.rs`, paired with `scenes/<name>.toml`): its typed
//! parameters, how it builds its bodies and flow, and which observables it records.
//!
//! The registry is generated from this folder by `build.rs`: every `<name>.rs` here (other
//! than this file) becomes module `<name>`, its struct `<Name>` (the file name in
//! CamelCase) implements [`Scene`], and `scenes/<name>.toml` is compiled in as its defaults;
//! the build fails if one of the pair is missing. Adding a scene is therefore two files.

use super::params::Params;
use super::parts::Common;
use super::typed::FromParams;
use crate::body::{Body, Contact};
use crate::error::ConfigError;
use crate::fluid::FlowParams;
use crate::grid::Grid;
use std::marker::PhantomData;

/// What a scene builds: its bodies and flow, and what its observers need beyond the
/// filaments' shapes.
pub struct Parts {
    pub bodies: Vec<Body>,
    pub flow: FlowParams,
    /// The x of the cross-section through the membrane's mid-point (flow-rate split).
    pub membrane_section_x: Option<f64>,
    /// x stations of the velocity profiles (the wavy channel's crest and trough).
    pub profile_stations: Vec<(String, f64)>,
    /// The contact law, and whether the repulsion is on (its range flags touching bodies
    /// even when it is off).
    pub contact: Option<(Contact, bool)>,
}

impl Parts {
    /// Bodies and flow, with no extra observables.
    pub fn new(bodies: Vec<Body>, flow: FlowParams) -> Self {
        Parts {
            bodies,
            flow,
            membrane_section_x: None,
            profile_stations: Vec::new(),
            contact: None,
        }
    }
}

/// A scene: a typed parameter struct (read from the resolved [`Params`]) that builds itself.
pub trait Scene: FromParams + 'static {
    /// Place in the thesis's chapter order (listings sort by it).
    const ORDER: u32;
    /// Filaments or membranes it builds, each of `N` points (for the memory estimate).
    const FILAMENTS: u128;
    /// The shape-error target (fraction of the length) its defaults were chosen to meet,
    /// as its scene file states (`ibsweep accuracy`).
    const ACCURACY_TARGET: f64 = 0.02;

    /// The bodies, flow and observables, on `grid`, from the checked common parameters.
    fn construct(&self, common: &Common, grid: &Grid) -> Result<Parts, ConfigError>;
}

/// The object-safe face of a [`Scene`], what the registry holds.
pub trait AnyScene: Sync {
    fn order(&self) -> u32;
    fn filaments(&self) -> u128;
    fn accuracy_target(&self) -> f64;
    /// The keys its struct reads, beyond [`Common`]'s.
    fn keys(&self) -> Vec<&'static str>;
    fn construct(&self, p: &Params, common: &Common, grid: &Grid) -> Result<Parts, ConfigError>;
}

/// A registered scene type.
pub struct Registered<S>(PhantomData<fn() -> S>);

impl<S: Scene> AnyScene for Registered<S> {
    fn order(&self) -> u32 {
        S::ORDER
    }
    fn filaments(&self) -> u128 {
        S::FILAMENTS
    }
    fn accuracy_target(&self) -> f64 {
        S::ACCURACY_TARGET
    }
    fn keys(&self) -> Vec<&'static str> {
        S::keys()
    }
    fn construct(&self, p: &Params, common: &Common, grid: &Grid) -> Result<Parts, ConfigError> {
        S::from_params(p)?.construct(common, grid)
    }
}

/// One entry of the generated list: the scene's name (its file name), its TOML text and its
/// implementation.
pub struct Entry {
    pub name: &'static str,
    pub toml: &'static str,
    pub scene: &'static dyn AnyScene,
}

// `pub mod <name>;` for every scene file, and `pub static ENTRIES: &[Entry]` (build.rs).
include!(concat!(env!("OUT_DIR"), "/scene_list.rs"));
