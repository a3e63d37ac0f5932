//! What a campaign folder holds, read through its owner [`super::folder`] (every path and
//! file format is there): the per-case lock (flock, released by the kernel when a process
//! dies), the state of each case ([`CaseState`]: a case is finished only with a valid done
//! marker; a damaged output or a summary without a marker makes it unfinished, recomputed by
//! `run` and reported by `status` and `merge`), the verified case summaries and time series,
//! and their merge into one frame.

use super::folder::{self, Outputs};
use crate::output::frame::{self, concat, read_parquet, write_parquet};
use anyhow::{Context, Result};
use polars::prelude::{DataFrame, IntoColumn, NamedFrom, PlSmallStr, Series};
use std::fs::{File, OpenOptions};
use std::path::Path;

pub use super::folder::case_dir;

/// State of one case in a campaign folder.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum CaseState {
    Done,
    Unstable,
    Failed(String),
    Running,
    /// Has a checkpoint but no process is running it.
    Partial,
    Pending,
    /// Has outputs but no valid done marker: an output no longer matches its digest, or the
    /// summary has no marker (killed while finishing, or an older ibsweep's folder).
    Damaged(String),
}

impl CaseState {
    pub fn name(&self) -> &'static str {
        match self {
            CaseState::Done => "done",
            CaseState::Unstable => "unstable",
            CaseState::Failed(_) => "failed",
            CaseState::Running => "running",
            CaseState::Partial => "partial",
            CaseState::Pending => "pending",
            CaseState::Damaged(_) => "damaged",
        }
    }
}

/// An exclusive lock on a case folder, held while a process runs the case.
pub struct CaseLock {
    _file: File,
}

/// Try to take the case's lock without waiting; `None` if another process holds it.
pub fn try_lock(dir: &Path) -> Result<Option<CaseLock>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = folder::lock_path(dir);
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    use std::os::unix::io::AsRawFd;
    // SAFETY: flock on a file descriptor we own; no memory is shared.
    let rc = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    Ok(if rc == 0 {
        Some(CaseLock { _file: file })
    } else {
        None
    })
}

/// [`try_lock`], retried for a moment: `status`, `merge` and other runners' scans probe a
/// case by taking its lock for an instant, which must not make a runner skip the case.
pub fn try_lock_patiently(dir: &Path) -> Result<Option<CaseLock>> {
    for _ in 0..10 {
        if let Some(l) = try_lock(dir)? {
            return Ok(Some(l));
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    Ok(None)
}

/// Read the summary of a case, if its outputs are verified by the done marker.
pub fn case_summary(dir: &Path) -> Option<DataFrame> {
    match folder::verify_outputs(dir) {
        Outputs::Verified => read_parquet(&folder::summary_path(dir)).ok(),
        _ => None,
    }
}

/// Done or unstable, from the case's verified summary; damaged if it has outputs that the
/// done marker does not verify; `None` with no outputs.
fn finished_state(dir: &Path) -> Option<CaseState> {
    match folder::verify_outputs(dir) {
        Outputs::None => return None,
        Outputs::Unverified(reason) => return Some(CaseState::Damaged(reason)),
        Outputs::Verified => {}
    }
    let t = match read_parquet(&folder::summary_path(dir)) {
        Ok(t) => t,
        Err(e) => return Some(CaseState::Damaged(format!("summary.parquet: {e}"))),
    };
    let status = frame::text_values(&t, "status")
        .ok()
        .and_then(|s| s.into_iter().next())
        .unwrap_or_default();
    Some(if status == "unstable" {
        CaseState::Unstable
    } else {
        CaseState::Done
    })
}

/// The state of case folder `dir`.
pub fn case_state(dir: &Path) -> CaseState {
    let locked_elsewhere = || dir.exists() && matches!(try_lock(dir), Ok(None));
    match finished_state(dir) {
        // a damaged case being recomputed (or finishing) right now is running
        Some(CaseState::Damaged(r)) => {
            return if locked_elsewhere() {
                CaseState::Running
            } else {
                CaseState::Damaged(r)
            };
        }
        Some(s) => return s,
        None => {}
    }
    if locked_elsewhere() {
        return CaseState::Running;
    }
    if let Some(reason) = folder::read_failure(dir) {
        return CaseState::Failed(reason);
    }
    if folder::checkpoints_dir(dir).exists() {
        CaseState::Partial
    } else {
        CaseState::Pending
    }
}

/// The state of a case whose lock this process holds (so "running" means us).
pub fn case_state_locked(dir: &Path) -> CaseState {
    finished_state(dir).unwrap_or(CaseState::Pending)
}

/// Remove what a finished case no longer needs (checkpoints and temporary files left by a
/// process killed after its done marker), if no process holds the case.
pub fn tidy_finished(dir: &Path) {
    let leftovers = folder::checkpoints_dir(dir).exists()
        || std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| e.file_name().to_string_lossy().contains(".tmp-"));
    if leftovers
        && let Ok(Some(_lock)) = try_lock(dir)
        && matches!(
            case_state_locked(dir),
            CaseState::Done | CaseState::Unstable
        )
    {
        folder::clear_checkpoints(dir);
        folder::remove_temp_files(dir);
    }
}

/// Cases of `ids` that are damaged, with the reason (for `merge` and `status`).
pub fn damaged_cases(out: &Path, ids: &[String]) -> Vec<(String, String)> {
    ids.iter()
        .filter_map(|id| match finished_state(&case_dir(out, id)) {
            Some(CaseState::Damaged(r)) => Some((id.clone(), r)),
            _ => None,
        })
        .collect()
}

/// Merge the verified summaries of the given case ids (those that have one) into one frame:
/// the union of their columns, one dtype per column, nulls where a case lacks a column.
pub fn merged_summary(out: &Path, ids: &[String]) -> Result<DataFrame> {
    let frames: Vec<DataFrame> = ids
        .iter()
        .filter_map(|id| case_summary(&case_dir(out, id)))
        .collect();
    Ok(concat(&frames)?)
}

/// Every finished case's time series (verified ones, in manifest order) stacked into one
/// long frame; each carries its `case_id` (a series written before it did gets the column
/// here). Returns the manifest's ids too.
pub fn campaign_timeseries(out: &Path) -> Result<(Vec<String>, DataFrame)> {
    let ids = folder::read_manifest(out)?.ids();
    let mut frames = Vec::new();
    for id in &ids {
        let dir = case_dir(out, id);
        let p = folder::timeseries_path(&dir);
        if !p.exists() || case_summary(&dir).is_none() {
            continue;
        }
        let mut df = read_parquet(&p)?;
        if df.column("case_id").is_err() {
            let key = Series::new(
                PlSmallStr::from_static("case_id"),
                vec![id.as_str(); df.height()],
            );
            df.insert_column(0, key.into_column())
                .with_context(|| format!("{}: adding case_id", p.display()))?;
        }
        frames.push(df);
    }
    Ok((ids, concat(&frames)?))
}

/// Write `df` as the merged `out/summary.parquet`. With no row there is nothing to write: an
/// empty (0-column) file would only break readers, so none is written and an old one (of
/// cases since removed or recomputed) is deleted. Returns the number of rows.
pub fn write_summary_frame(out: &Path, df: &DataFrame) -> Result<usize> {
    let path = folder::merged_summary_path(out);
    if df.height() == 0 {
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e).with_context(|| format!("removing {}", path.display())),
        }
        return Ok(0);
    }
    write_parquet(df, &path)?;
    Ok(df.height())
}

/// Whether case folder `dir` holds results or checkpoints made by other code than this
/// binary's (see [`crate::provenance::code_hash`]). A folder with no case.json holds
/// nothing of any code.
pub fn made_by_other_code(dir: &Path) -> bool {
    folder::has_case_record(dir)
        && folder::case_code_hash(dir).as_deref() != Some(crate::provenance::code_hash().as_str())
}
