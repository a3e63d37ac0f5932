//! The campaign folder: `manifest.json`, `cases/<id>/` (case.json, lock, checkpoints/,
//! timeseries.parquet, summary.parquet, done.json, failed.json, retry.json), and the merged
//! `summary.parquet`. `done.json`, written last, is the done marker: it records the SHA-256
//! of every output file, so a damaged or missing output is detected (the case is then
//! recomputed by `run` and reported by `status` and `merge`).
//! Also the per-case lock (flock, released by the kernel when a process dies) and the
//! state of each case as `status` reports it.

use crate::case::CaseSpec;
use crate::output::frame::{concat_aligned, read_parquet_frame, write_parquet_frame};
use crate::output::{Table, read_parquet};
use anyhow::{Context, Result};
use polars::prelude::{DataFrame, IntoColumn, NamedFrom, PlSmallStr, Series};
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
    /// Finished once, but an output file no longer matches the digest in `done.json`.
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

pub use crate::case::folder::{DONE_FILE, write_done_marker};
use crate::case::folder::{OUTPUTS, sha256_file};

/// Remove a case's outputs and done marker (before recomputing it).
pub fn clear_outputs(dir: &Path) {
    // the marker first: a kill part-way leaves an unfinished case, never a "done" one
    let _ = std::fs::remove_file(dir.join(DONE_FILE));
    for name in OUTPUTS.iter().rev() {
        let _ = std::fs::remove_file(dir.join(name));
    }
}

/// Check the outputs of `dir` against its done marker. `Ok(true)`: verified; `Ok(false)`:
/// no marker (a case finished by an ibsweep before digests, trusted as it is);
/// `Err(reason)`: damaged.
pub fn verify_outputs(dir: &Path) -> std::result::Result<bool, String> {
    let path = dir.join(DONE_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let files = v["sha256"]
        .as_object()
        .ok_or_else(|| format!("{}: no `sha256` table", path.display()))?;
    if !files.contains_key("summary.parquet") {
        return Err(format!("{}: does not list summary.parquet", path.display()));
    }
    for (name, want) in files {
        let p = dir.join(name);
        match sha256_file(&p) {
            Ok(d) if Some(d.as_str()) == want.as_str() => {}
            Ok(_) => return Err(format!("{name} does not match its digest in done.json")),
            Err(e) => return Err(format!("{name}: {e}")),
        }
    }
    Ok(true)
}

/// Read the done-marker summary of a case, if present and its outputs are intact.
pub fn case_summary(dir: &Path) -> Option<Table> {
    Table::from_frame(&case_summary_frame(dir)?).ok()
}

/// [`case_summary`] as a DataFrame.
pub fn case_summary_frame(dir: &Path) -> Option<DataFrame> {
    let p = dir.join("summary.parquet");
    if p.exists() && verify_outputs(dir).is_ok() {
        read_parquet_frame(&p).ok()
    } else {
        None
    }
}

/// Done or unstable, from the case's summary (the "finished" marker), if it has one;
/// damaged if its outputs fail their digests.
fn finished_state(dir: &Path) -> Option<CaseState> {
    if let Err(reason) = verify_outputs(dir) {
        return Some(CaseState::Damaged(reason));
    }
    let p = dir.join("summary.parquet");
    if !p.exists() {
        return None;
    }
    let t = match read_parquet(&p) {
        Ok(t) => t,
        Err(e) => return Some(CaseState::Damaged(format!("summary.parquet: {e}"))),
    };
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
    match finished_state(dir) {
        // a damaged case being recomputed right now is running
        Some(CaseState::Damaged(r)) => {
            return if dir.exists() && matches!(try_lock(dir), Ok(None)) {
                CaseState::Running
            } else {
                CaseState::Damaged(r)
            };
        }
        Some(s) => return s,
        None => {}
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

/// Cases of `ids` that are damaged, with the reason (for `merge` and `status`).
pub fn damaged_cases(out: &Path, ids: &[String]) -> Vec<(String, String)> {
    ids.iter()
        .filter_map(|id| match finished_state(&case_dir(out, id)) {
            Some(CaseState::Damaged(r)) => Some((id.clone(), r)),
            _ => None,
        })
        .collect()
}

/// Write `case.json`: what this folder computes (scene and every parameter) and with which
/// code (git commit, dirty flag, code hash; see [`crate::provenance`]).
pub fn write_case_json(dir: &Path, id: &str, spec: &CaseSpec) -> Result<()> {
    let v = serde_json::json!({
        "case_id": id,
        "scene": spec.scene,
        "params": spec.params,
        "git_commit": crate::provenance::git_commit(),
        "git_dirty": crate::provenance::git_dirty(),
        "code_hash": crate::provenance::code_hash(),
    });
    let text = serde_json::to_string_pretty(&v)?;
    crate::campaign::checkpoint::atomic_write(&dir.join("case.json"), text.as_bytes())
}

/// Merge the summaries of the given case ids (those that have one) into one frame: the
/// union of their columns, one dtype per column, nulls where a case lacks a column.
pub fn merged_summary(out: &Path, ids: &[String]) -> Result<DataFrame> {
    let frames: Vec<DataFrame> = ids
        .iter()
        .filter_map(|id| case_summary_frame(&case_dir(out, id)))
        .collect();
    Ok(concat_aligned(&frames)?)
}

/// The campaign folder's table as `export` writes it: the manifest's case ids and the
/// merged summary of those that have one, with the audit columns if it was audited.
pub fn campaign_frame(out: &Path) -> Result<(Vec<String>, DataFrame)> {
    let ids = manifest_ids(&read_manifest(out)?);
    let df = super::audit::attach(out, merged_summary(out, &ids)?)?;
    Ok((ids, df))
}

/// [`campaign_frame`] as a [`Table`] (for the report and the audit verdict).
pub fn campaign_table(out: &Path) -> Result<(Vec<String>, Table)> {
    let (ids, df) = campaign_frame(out)?;
    Ok((ids, Table::from_frame(&df)?))
}

/// Every finished case's `timeseries.parquet` (intact ones, in manifest order) stacked into
/// one long frame; each carries its `case_id` (a series written before it did gets the
/// column here). Returns the manifest's ids too.
pub fn campaign_timeseries(out: &Path) -> Result<(Vec<String>, DataFrame)> {
    let ids = manifest_ids(&read_manifest(out)?);
    let mut frames = Vec::new();
    for id in &ids {
        let dir = case_dir(out, id);
        let p = dir.join("timeseries.parquet");
        if !p.exists() || case_summary_frame(&dir).is_none() {
            continue;
        }
        let mut df = read_parquet_frame(&p)?;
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
    Ok((ids, concat_aligned(&frames)?))
}

/// Merge and write `out/summary.parquet`. With no finished case there is nothing to write:
/// an empty (0-column) file would only break readers, so none is written and an old one
/// (of cases since removed or recomputed) is deleted. Returns the number of rows.
pub fn write_merged_summary(out: &Path, ids: &[String]) -> Result<usize> {
    let df = super::audit::attach(out, merged_summary(out, ids)?)?;
    let path = out.join("summary.parquet");
    if df.height() == 0 {
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e).with_context(|| format!("removing {}", path.display())),
        }
        return Ok(0);
    }
    write_parquet_frame(&df, &path)?;
    Ok(df.height())
}

/// The code hash a case folder's `case.json` records (`None`: no case.json yet, or one
/// written by an ibsweep that recorded none).
pub fn case_code_hash(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("case.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["code_hash"].as_str().map(String::from)
}

/// Whether case folder `dir` holds results or checkpoints made by other code than this
/// binary's (see [`crate::provenance::code_hash`]). A folder with no case.json holds
/// nothing of any code.
pub fn made_by_other_code(dir: &Path) -> bool {
    dir.join("case.json").exists()
        && case_code_hash(dir).as_deref() != Some(crate::provenance::code_hash().as_str())
}

/// Remove everything a case computed (outputs, done marker, checkpoints, retry state,
/// failure record), keeping the folder and its lock: the case then runs from the start.
pub fn clear_case(dir: &Path) {
    clear_outputs(dir);
    let _ = std::fs::remove_dir_all(dir.join("checkpoints"));
    let _ = std::fs::remove_file(dir.join(crate::campaign::runner::RETRY_FILE));
    let _ = std::fs::remove_file(dir.join("failed.json"));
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
