//! Campaigns: sweep files and their expansion into cases ([`sweep`]), the shard map and the
//! cost estimate ([`plan`]) and its per-scheme model and machine calibration ([`cost`]), the
//! scheduler ([`runner`]), the campaign folder's layout and file formats ([`folder`], their one
//! owner), its case states, locks and merged summary ([`store`]), how far unfinished cases
//! are and the time left ([`progress`]), what `status` reports ([`status`]), SLURM job arrays
//! ([`slurm`]), adaptive refinement of a finished campaign ([`refine`]), resolution ladders
//! ([`converge`]) and audits of a fraction of the cases one level finer ([`audit`]).

// The case identity and the checkpoint format are the case's (`crate::case`), the folder
// layout is [`crate::folder`]'s (below both); they are re-exported here.
pub use crate::case::{checkpoint, id};
pub use crate::folder;

pub mod audit;
pub mod budget;
pub mod converge;
pub mod cost;
pub mod plan;
pub mod progress;
pub mod refine;
pub mod runner;
pub mod slurm;
pub mod status;
pub mod store;
pub mod sweep;
