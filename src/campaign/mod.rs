//! Campaigns: case identity, checkpoints inside a case, and (to come) sweep expansion,
//! the scheduler and the store.

pub mod audit;
pub mod checkpoint;
pub mod converge;
pub mod id;
pub mod refine;
pub mod runner;
pub mod slurm;
pub mod store;
pub mod sweep;
