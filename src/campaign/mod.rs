//! Campaigns: case identity, checkpoints inside a case, sweep expansion, the scheduler and
//! the store, refinement proposals, SLURM shards, resolution ladders and audits.

pub mod audit;
pub mod checkpoint;
pub mod converge;
pub mod id;
pub mod refine;
pub mod runner;
pub mod slurm;
pub mod store;
pub mod sweep;
