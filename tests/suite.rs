//! Every integration test, as one binary: one link instead of one per file, and the tests of
//! all files share the test threads (`cargo test --test suite FILE::` runs one file's).

mod common;

mod campaign;
mod contact;
mod converge;
mod digests;
mod discrete_modes;
mod figures;
mod fluid;
mod hardening;
mod hardening_folder;
mod hardening_inputs;
mod ib;
mod implicit;
mod intervals;
mod kinks;
mod line_width;
mod pictures;
mod plan;
mod readme_examples;
mod refine;
mod run;
mod scenes;
mod scenes_help;
mod slurm;
mod stokes;
mod stokeslet;
mod surrogate;
mod tables;
mod walls;
