//! The campaign folder: `manifest.json`, `cases/<id>/` (case.json, lock, checkpoints/,
//! timeseries.parquet, summary.parquet, failed.json), and the merged `summary.parquet`.
//! Also the per-case lock (flock, released by the kernel when a process dies) and the
//! state of each case as `status` reports it.

use crate::case::CaseSpec;
use crate::output::{Table, concat, read_parquet, write_parquet};
use anyhow::{Context, Result};
use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};

pub fn case_dir(out: &Path, id: &str) -> PathBuf {
    out.join("cases").join(id)
}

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
    let path = dir.join("lock");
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

/// Read the done-marker summary of a case, if present.
pub fn case_summary(dir: &Path) -> Option<Table> {
    let p = dir.join("summary.parquet");
    if p.exists() {
        read_parquet(&p).ok()
    } else {
        None
    }
}

/// Done or unstable, from the case's summary (the "finished" marker), if it has one.
fn finished_state(dir: &Path) -> Option<CaseState> {
    let t = case_summary(dir)?;
    let status = t
        .get_str("status")
        .ok()
        .and_then(|s| s.first().cloned())
        .unwrap_or_default();
    Some(if status == "unstable" {
        CaseState::Unstable
    } else {
        CaseState::Done
    })
}

/// The state of case folder `dir`.
pub fn case_state(dir: &Path) -> CaseState {
    if let Some(s) = finished_state(dir) {
        return s;
    }
    if dir.exists() && matches!(try_lock(dir), Ok(None)) {
        return CaseState::Running;
    }
    if let Ok(text) = std::fs::read_to_string(dir.join("failed.json")) {
        let reason = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v["reason"].as_str().map(String::from))
            .unwrap_or(text);
        return CaseState::Failed(reason);
    }
    if dir.join("checkpoints").exists() {
        CaseState::Partial
    } else {
        CaseState::Pending
    }
}

/// The state of a case whose lock this process holds (so "running" means us).
pub fn case_state_locked(dir: &Path) -> CaseState {
    finished_state(dir).unwrap_or(CaseState::Pending)
}

/// Write `case.json`: what this folder computes (scene and every parameter).
pub fn write_case_json(dir: &Path, id: &str, spec: &CaseSpec) -> Result<()> {
    let v = serde_json::json!({ "case_id": id, "scene": spec.scene, "params": spec.params });
    let text = serde_json::to_string_pretty(&v)?;
    crate::campaign::checkpoint::atomic_write(&dir.join("case.json"), text.as_bytes())
}

/// Merge the summaries of the given case ids (those that have one) into one table.
pub fn merged_summary(out: &Path, ids: &[String]) -> Result<Table> {
    let tables: Vec<Table> = ids
        .iter()
        .filter_map(|id| case_summary(&case_dir(out, id)))
        .collect();
    Ok(concat(&tables)?)
}

/// The campaign folder's table as `export` writes it (and `report` reads it): the manifest's
/// case ids and the merged summary of those that have one.
pub fn campaign_table(out: &Path) -> Result<(Vec<String>, Table)> {
    let ids = manifest_ids(&read_manifest(out)?);
    let table = merged_summary(out, &ids)?;
    Ok((ids, table))
}

/// Merge and write `out/summary.parquet`.
pub fn write_merged_summary(out: &Path, ids: &[String]) -> Result<usize> {
    let t = merged_summary(out, ids)?;
    write_parquet(&t, &out.join("summary.parquet"))?;
    Ok(t.num_rows())
}

/// The campaign's `manifest.json`, parsed.
pub fn read_manifest(out: &Path) -> Result<serde_json::Value> {
    let path = out.join("manifest.json");
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "{} is not a campaign folder (no manifest.json; for a SLURM campaign: no shard has started yet)",
            out.display()
        )
    })?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

/// The case ids a manifest lists.
pub fn manifest_ids(manifest: &serde_json::Value) -> Vec<String> {
    manifest["cases"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|c| c["case_id"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

/// Case ids found in `out/cases` (including stale ones not in the current sweep).
pub fn case_ids_on_disk(out: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(out.join("cases"))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().is_dir())
        .filter_map(|e| e.file_name().into_string().ok())
        .collect();
    v.sort();
    v
}
