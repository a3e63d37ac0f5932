//! Campaigns: case identity, checkpoints inside a case, sweep expansion, the scheduler, the
//! store (the campaign folder), progress and time estimates, refinement and SLURM shards.

pub mod checkpoint;
pub mod id;
pub mod progress;
pub mod refine;
pub mod runner;
pub mod slurm;
pub mod store;
pub mod sweep;
