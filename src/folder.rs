//! The one owner of the on-disk layout of a campaign folder and of every case folder in it:
//!
//! ```text
//! OUT/manifest.json            the campaign: sweep, scene, fixed values, cases ([`Manifest`])
//! OUT/summary.parquet          the merged summary
//! OUT/cases/<id>/case.json     what the case computes, with which code ([`CaseRecord`])
//!               lock           the runner's flock
//!               checkpoints/   while it runs
//!               timeseries.parquet, angle_distribution.parquet, profiles.parquet,
//!               evolution.png, summary.parquet   its outputs
//!               done.json      the done marker, written last ([`DoneMarker`])
//!               failed.json    why it failed ([`FailureRecord`])
//!               retry.json     its retry state ([`RetryState`])
//! ```
//!
//! Every path, every file name and every parse of these files is here: nothing else spells
//! them. A case id read from disk is accepted only as 16 lowercase hex digits
//! ([`check_case_id`]), so an id never becomes a path elsewhere. It is a top-level module
//! below `case`, `campaign` and `plot`, which all read or write these folders (`case` must not
//! import `campaign`); `crate::campaign::folder` and `crate::case::folder` are this module.

use crate::scene::{Params, Value};
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically; the error names the file.
fn atomic_write(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::output::atomic_write_bytes(path, bytes)
        .with_context(|| format!("writing {}", path.display()))
}

const MANIFEST: &str = "manifest.json";
const SUMMARY: &str = "summary.parquet";
const CASES: &str = "cases";
const CASE_RECORD: &str = "case.json";
const LOCK: &str = "lock";
const CHECKPOINTS: &str = "checkpoints";
const TIMESERIES: &str = "timeseries.parquet";
const ANGLES: &str = "angle_distribution.parquet";
const PROFILES: &str = "profiles.parquet";
const EVOLUTION: &str = "evolution.png";
const DONE: &str = "done.json";
const FAILED: &str = "failed.json";
const RETRY: &str = "retry.json";

/// Output files of a finished case that the done marker covers (those present), in the order
/// they are written; the summary is last.
const OUTPUTS: [&str; 5] = [TIMESERIES, ANGLES, PROFILES, EVOLUTION, SUMMARY];

// ---- paths -------------------------------------------------------------------------------

/// `OUT/manifest.json`.
pub fn manifest_path(out: &Path) -> PathBuf {
    out.join(MANIFEST)
}
/// `OUT/summary.parquet`, the merged summary.
pub fn merged_summary_path(out: &Path) -> PathBuf {
    out.join(SUMMARY)
}
/// `OUT/cases`.
pub fn cases_dir(out: &Path) -> PathBuf {
    out.join(CASES)
}
/// `OUT/cases/<id>` (`id` a well-formed case id: see [`check_case_id`]).
pub fn case_dir(out: &Path, id: &str) -> PathBuf {
    cases_dir(out).join(id)
}
/// A case folder's `case.json`.
pub fn case_record_path(dir: &Path) -> PathBuf {
    dir.join(CASE_RECORD)
}
/// A case folder's lock file.
pub fn lock_path(dir: &Path) -> PathBuf {
    dir.join(LOCK)
}
/// A case folder's checkpoints.
pub fn checkpoints_dir(dir: &Path) -> PathBuf {
    dir.join(CHECKPOINTS)
}
/// A case folder's time series.
pub fn timeseries_path(dir: &Path) -> PathBuf {
    dir.join(TIMESERIES)
}
/// A case folder's φ(θ) table.
pub fn angle_distribution_path(dir: &Path) -> PathBuf {
    dir.join(ANGLES)
}
/// A case folder's profile table.
pub fn profiles_path(dir: &Path) -> PathBuf {
    dir.join(PROFILES)
}
/// A case folder's evolution figure.
pub fn evolution_path(dir: &Path) -> PathBuf {
    dir.join(EVOLUTION)
}
/// A case folder's one-row summary (the merged one is [`merged_summary_path`]).
pub fn summary_path(dir: &Path) -> PathBuf {
    dir.join(SUMMARY)
}
/// A case folder's done marker.
pub fn done_path(dir: &Path) -> PathBuf {
    dir.join(DONE)
}
/// A case folder's failure record.
pub fn failed_path(dir: &Path) -> PathBuf {
    dir.join(FAILED)
}
/// A case folder's retry state.
pub fn retry_path(dir: &Path) -> PathBuf {
    dir.join(RETRY)
}
/// The files of a case folder a report links to, with their names, where they exist.
pub fn linked_files(dir: &Path) -> Vec<(&'static str, PathBuf)> {
    [EVOLUTION, TIMESERIES, SUMMARY, "fields"]
        .into_iter()
        .map(|n| (n, dir.join(n)))
        .filter(|(_, p)| p.exists())
        .collect()
}

/// `OUT/audit`, the audit's own campaign folder (`ibsweep run --audit`).
pub fn audit_dir(out: &Path) -> PathBuf {
    out.join("audit")
}
/// `OUT/audit/audit.json`, the audit's case map (coarse id → fine id).
fn audit_map_path(out: &Path) -> PathBuf {
    audit_dir(out).join("audit.json")
}

// ---- case ids ----------------------------------------------------------------------------

/// Whether `id` is a well-formed case id: 16 lowercase hex digits (see [`crate::case::id`]).
pub fn is_case_id(id: &str) -> bool {
    id.len() == 16
        && id
            .bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

/// [`is_case_id`] as an error naming where the id was read (`what`).
pub fn check_case_id(id: &str, what: &str) -> Result<()> {
    if is_case_id(id) {
        Ok(())
    } else {
        bail!("{what}: case id {id:?} is not 16 lowercase hex digits")
    }
}

/// Case ids found as folders in `OUT/cases` (including stale ones not in the current sweep),
/// sorted; entries whose name is not a case id are left out (never used as a case).
pub fn case_ids_on_disk(out: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(cases_dir(out))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().is_dir())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| is_case_id(n))
        .collect();
    v.sort();
    v
}

// ---- the manifest ------------------------------------------------------------------------

/// `manifest.json`: the sweep a campaign folder holds and its cases. Fields are in
/// alphabetical order, the order the file has always had.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub cases: Vec<ManifestCase>,
    #[serde(default)]
    pub code_hash: Option<String>,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub fixed: BTreeMap<String, Value>,
    #[serde(default)]
    pub git_commit: Option<String>,
    #[serde(default)]
    pub git_dirty: Option<bool>,
    #[serde(default)]
    pub host: Option<String>,
    #[serde(default)]
    pub ibsweep_version: Option<String>,
    #[serde(default)]
    pub result_version: Option<u32>,
    pub scene: String,
    #[serde(default)]
    pub started_unix: Option<f64>,
    pub sweep: String,
    #[serde(default)]
    pub varying: Vec<String>,
}

/// One case of a manifest: its id, its varying values and the refinement round that added it
/// (absent for the sweep's own cases).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ManifestCase {
    pub case_id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub round: Option<u32>,
    #[serde(default)]
    pub varying: BTreeMap<String, Value>,
}

impl Manifest {
    /// The case ids, in manifest order.
    pub fn ids(&self) -> Vec<String> {
        self.cases.iter().map(|c| c.case_id.clone()).collect()
    }

    /// The manifest's entry of case `id`.
    pub fn case(&self, id: &str) -> Option<&ManifestCase> {
        self.cases.iter().find(|c| c.case_id == id)
    }
}

/// The campaign's `manifest.json`, parsed and its case ids checked.
pub fn read_manifest(out: &Path) -> Result<Manifest> {
    let path = manifest_path(out);
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "{} is not a campaign folder (no {MANIFEST}; for a SLURM campaign: no shard has \
             started yet)",
            out.display()
        )
    })?;
    let m: Manifest =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    for (k, c) in m.cases.iter().enumerate() {
        check_case_id(&c.case_id, &format!("{}: cases[{k}]", path.display()))?;
    }
    Ok(m)
}

/// Write `manifest.json` (atomically), creating the campaign folder.
pub fn write_manifest(out: &Path, m: &Manifest) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    atomic_write(
        &manifest_path(out),
        serde_json::to_string_pretty(m)?.as_bytes(),
    )
}

/// Refuse to run sweep `sweep` of scene `scene` into `out` when its manifest names another
/// scene, or another sweep that this one does not extend (it would replace that campaign's
/// manifest and summary). A sweep extends the folder's campaign when its cases (`ids`, asked
/// only then) include all of the manifest's, as `refine`'s sweeps do. A folder without a
/// manifest is new; an unreadable one is refused too.
pub fn check_same_campaign(
    out: &Path,
    sweep: &str,
    scene: &str,
    ids: impl FnOnce() -> Result<Vec<String>>,
) -> Result<()> {
    let path = manifest_path(out);
    if !path.is_file() {
        return Ok(());
    }
    let m = read_manifest(out)
        .with_context(|| format!("{} holds a manifest this run would replace", out.display()))?;
    let extends = |ids: Vec<String>| {
        let ids: std::collections::HashSet<String> = ids.into_iter().collect();
        m.cases.iter().all(|c| ids.contains(&c.case_id))
    };
    if m.scene != scene || (m.sweep != sweep && !extends(ids()?)) {
        bail!(
            "{} holds campaign `{}` (scene {}), not `{sweep}` (scene {scene}); running into it \
             would replace its manifest and summary (its cases are not all in this sweep). Use \
             another --out, or --force to replace it",
            out.display(),
            m.sweep,
            m.scene
        );
    }
    Ok(())
}

/// Write the audit's case map (coarse id → fine id).
pub fn write_audit_map(out: &Path, map: &BTreeMap<String, String>) -> Result<()> {
    let dir = audit_dir(out);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    atomic_write(
        &audit_map_path(out),
        serde_json::to_string_pretty(map)?.as_bytes(),
    )
}

/// The audit's case map, if the campaign has an audit; every id in it checked.
pub fn read_audit_map(out: &Path) -> Result<Option<BTreeMap<String, String>>> {
    let p = audit_map_path(out);
    let map: BTreeMap<String, String> = match std::fs::read_to_string(&p) {
        Ok(text) => {
            serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))?
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("reading {}", p.display())),
    };
    for (coarse, fine) in &map {
        check_case_id(coarse, &p.display().to_string())?;
        check_case_id(fine, &p.display().to_string())?;
    }
    Ok(Some(map))
}

// ---- case record, retry state, failure record --------------------------------------------

/// `case.json`: what a case folder computes (scene and every parameter) and with which code
/// (git commit, dirty flag, code hash; see [`crate::provenance`]). Alphabetical fields.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CaseRecord {
    pub case_id: String,
    #[serde(default)]
    pub code_hash: Option<String>,
    #[serde(default)]
    pub git_commit: Option<String>,
    #[serde(default)]
    pub git_dirty: Option<bool>,
    pub params: Params,
    pub scene: String,
}

/// Write `case.json` for case `id` with this binary's provenance.
pub fn write_case_record(dir: &Path, id: &str, scene: &str, params: &Params) -> Result<()> {
    let r = CaseRecord {
        case_id: id.to_string(),
        code_hash: Some(crate::provenance::code_hash()),
        git_commit: Some(crate::provenance::git_commit().to_string()),
        git_dirty: crate::provenance::git_dirty(),
        params: params.clone(),
        scene: scene.to_string(),
    };
    let text = serde_json::to_string_pretty(&r)?;
    atomic_write(&case_record_path(dir), text.as_bytes())
}

/// The case folder's `case.json`.
pub fn read_case_record(dir: &Path) -> Result<CaseRecord> {
    let path = case_record_path(dir);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

/// The parameters `case.json` records, as JSON (`None`: none readable).
pub fn case_record_params_json(dir: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(case_record_path(dir)).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(v["params"].clone())
}

/// Whether the folder has a `case.json`.
pub fn has_case_record(dir: &Path) -> bool {
    case_record_path(dir).exists()
}

/// The code hash `case.json` records (`None`: no case.json, or one without a hash).
pub fn case_code_hash(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(case_record_path(dir)).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["code_hash"].as_str().map(String::from)
}

/// A case's retry state, `retry.json`: written before each retry starts, so a campaign killed
/// during a retry resumes that retry (from its own checkpoints) instead of starting the case
/// over at the original dt, and kept afterwards as the record of why the dt was reduced.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct RetryState {
    pub retries: u32,
    /// The dt of the current attempt.
    pub dt: f64,
    /// One line per failed attempt: its dt and the instability that ended it.
    pub history: Vec<RetryRecord>,
}

/// One failed attempt of a retried case.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RetryRecord {
    pub dt: f64,
    pub failure: String,
}

/// The retry state of case folder `dir`, if a retry was started.
pub fn read_retry(dir: &Path) -> Result<Option<RetryState>> {
    let path = retry_path(dir);
    match std::fs::read_to_string(&path) {
        Ok(text) => Ok(Some(serde_json::from_str(&text).with_context(|| {
            format!(
                "parsing {}; delete it to run the case again from its first attempt",
                path.display()
            )
        })?)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
    }
}

/// Write `retry.json`.
pub fn write_retry(dir: &Path, state: &RetryState) -> Result<()> {
    atomic_write(
        &retry_path(dir),
        serde_json::to_string_pretty(state)?.as_bytes(),
    )
}

/// `failed.json`: why a case failed (an error, not an instability) and when.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FailureRecord {
    pub case_id: String,
    pub reason: String,
    pub unix: f64,
}

/// Record that case `id` failed for `reason`.
pub fn write_failure(dir: &Path, id: &str, reason: &str) -> Result<()> {
    let r = FailureRecord {
        case_id: id.to_string(),
        reason: reason.to_string(),
        unix: crate::provenance::unix_now(),
    };
    atomic_write(&failed_path(dir), serde_json::to_string(&r)?.as_bytes())
}

/// The reason `failed.json` records, if the case has one (its raw text if unparsable).
pub fn read_failure(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(failed_path(dir)).ok()?;
    Some(
        serde_json::from_str::<FailureRecord>(&text)
            .map(|r| r.reason)
            .unwrap_or(text),
    )
}

/// Remove a case's failure record (before it runs again).
pub fn clear_failure(dir: &Path) {
    let _ = std::fs::remove_file(failed_path(dir));
}

// ---- the done marker ---------------------------------------------------------------------

/// `done.json`, the done marker: written after every output, with each output's SHA-256, so
/// a folder with a valid marker is a finished case and a damaged output is detected.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DoneMarker {
    pub case_id: String,
    pub sha256: BTreeMap<String, String>,
}

fn sha256_file(path: &Path) -> std::io::Result<String> {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(path)?;
    Ok(hex::encode(Sha256::digest(&bytes)))
}

/// The test hook `IBSWEEP_FAULT=abort_after:<point>`: the process aborts (as a SIGKILL would
/// stop it) when it reaches `point`. The one place it is read; points: `done_tmp` (the done
/// marker's temporary file is written, not yet renamed).
fn fault_point(point: &str) {
    if let Ok(v) = std::env::var("IBSWEEP_FAULT")
        && v.strip_prefix("abort_after:") == Some(point)
    {
        std::process::abort();
    }
}

/// Write `done.json` for the outputs now in `dir` (call after the last of them).
pub fn write_done_marker(dir: &Path, id: &str) -> Result<()> {
    let mut sha256 = BTreeMap::new();
    for name in OUTPUTS {
        let p = dir.join(name);
        if p.exists() {
            let d = sha256_file(&p).with_context(|| format!("reading {}", p.display()))?;
            sha256.insert(name.to_string(), d);
        }
    }
    let marker = DoneMarker {
        case_id: id.to_string(),
        sha256,
    };
    let path = done_path(dir);
    let tmp = crate::output::temp_path(&path);
    let result = std::fs::write(&tmp, serde_json::to_string_pretty(&marker)?)
        .map(|()| fault_point("done_tmp"))
        .and_then(|()| crate::output::commit_temp(&tmp, &path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("writing {}", path.display()))
}

/// What the done marker says of a case folder's outputs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outputs {
    /// No summary and no marker: not finished.
    None,
    /// Every output matches its digest in `done.json`.
    Verified,
    /// Damaged, or a summary without a valid marker (killed while the marker was written, or
    /// written by an ibsweep before markers): not finished, recomputed by `run`.
    Unverified(String),
}

/// Check the outputs of `dir` against its done marker.
pub fn verify_outputs(dir: &Path) -> Outputs {
    let path = done_path(dir);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return if summary_path(dir).exists() {
                Outputs::Unverified(format!(
                    "{SUMMARY} has no done marker ({DONE}): the case did not finish writing"
                ))
            } else {
                Outputs::None
            };
        }
        Err(e) => return Outputs::Unverified(format!("{}: {e}", path.display())),
    };
    let marker: DoneMarker = match serde_json::from_str(&text) {
        Ok(m) => m,
        Err(e) => return Outputs::Unverified(format!("{}: {e}", path.display())),
    };
    if !marker.sha256.contains_key(SUMMARY) {
        return Outputs::Unverified(format!("{}: does not list {SUMMARY}", path.display()));
    }
    for (name, want) in &marker.sha256 {
        if !OUTPUTS.contains(&name.as_str()) {
            return Outputs::Unverified(format!("{}: lists unknown file {name}", path.display()));
        }
        match sha256_file(&dir.join(name)) {
            Ok(d) if &d == want => {}
            Ok(_) => {
                return Outputs::Unverified(format!("{name} does not match its digest in {DONE}"));
            }
            Err(e) => return Outputs::Unverified(format!("{name}: {e}")),
        }
    }
    Outputs::Verified
}

/// Remove leftover temporary files (`*.tmp-*`, from a process killed while writing) of a case
/// folder; the caller holds the case's lock.
pub fn remove_temp_files(dir: &Path) {
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let name = e.file_name();
        if name.to_string_lossy().contains(".tmp-") && e.path().is_file() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Remove a case's outputs, done marker and leftover temporary files (before recomputing it).
pub fn clear_outputs(dir: &Path) {
    // the marker first: a kill part-way leaves an unfinished case, never a "done" one
    let _ = std::fs::remove_file(done_path(dir));
    for name in OUTPUTS.iter().rev() {
        let _ = std::fs::remove_file(dir.join(name));
    }
    remove_temp_files(dir);
}

/// Remove a case's checkpoints.
pub fn clear_checkpoints(dir: &Path) {
    let _ = std::fs::remove_dir_all(checkpoints_dir(dir));
}

/// Remove everything a case computed (outputs, done marker, checkpoints, retry state,
/// failure record), keeping the folder and its lock: the case then runs from the start.
pub fn clear_case(dir: &Path) {
    clear_outputs(dir);
    clear_checkpoints(dir);
    let _ = std::fs::remove_file(retry_path(dir));
    clear_failure(dir);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_ids_are_16_lowercase_hex_digits() {
        assert!(is_case_id("0123456789abcdef"));
        for bad in [
            "",
            "/etc",
            "../../x",
            "0123456789ABCDEF",
            "0123456789abcde",
            "0123456789abcdefa",
        ] {
            assert!(!is_case_id(bad), "{bad}");
            assert!(
                check_case_id(bad, "here")
                    .unwrap_err()
                    .to_string()
                    .contains("here")
            );
        }
    }
}
