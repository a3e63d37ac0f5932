//! SLURM job arrays for a campaign (`ibsweep slurm`, `ibsweep merge`): the sbatch scripts
//! (an array whose task I runs `ibsweep run --shard I/N`, and an aggregation job submitted
//! with `--dependency=afterany:<array>`), their validation and quoting, submission through
//! `sbatch --parsable`, the `slurm/slurm.json` record, per-shard progress (shown by
//! `ibsweep status`) and the merge of every shard's finished cases into `summary.parquet`.
//!
//! The case-to-shard map is [`super::plan`]'s: cases sorted by id, case k belongs to shard
//! `k % N`.

use super::store::{self, CaseState, case_dir};
use anyhow::{Context, Result, bail};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Name of the folder (inside the campaign folder) holding scripts, logs and `slurm.json`.
pub const SLURM_DIR: &str = "slurm";
/// The job-array script, the aggregation script, the submit helper and the record.
pub const ARRAY_SCRIPT: &str = "array.sbatch";
pub const MERGE_SCRIPT: &str = "merge.sbatch";
pub const SUBMIT_SCRIPT: &str = "submit.sh";
pub const RECORD: &str = "slurm.json";

/// Everything the generated scripts depend on. Paths must be absolute (the jobs run in
/// another working directory, on another machine).
#[derive(Clone, Debug, PartialEq)]
pub struct SlurmJob {
    /// The ibsweep binary the tasks run (`std::env::current_exe()`).
    pub exe: PathBuf,
    /// The sweep file.
    pub sweep: PathBuf,
    /// The campaign folder (shared by all tasks).
    pub out: PathBuf,
    /// The sweep's name (used for the job names).
    pub name: String,
    /// Number of array tasks = shards.
    pub shards: usize,
    /// CPUs per task = `ibsweep run --jobs`.
    pub cpus_per_task: usize,
    /// Time limit of each array task (`--time`), SLURM syntax.
    pub time: Option<String>,
    /// Time limit of the aggregation job.
    pub merge_time: Option<String>,
    /// Partition(s), comma-separated.
    pub partition: Option<String>,
    /// At most this many tasks at once (`--array=0-(N-1)%M`).
    pub max_parallel: Option<usize>,
    /// Further `#SBATCH` options for both scripts, e.g. `--account=proj1`.
    pub extra: Vec<String>,
    /// `--max-cases` of the tasks' `ibsweep run`, for a sweep larger than its default that
    /// `ibsweep slurm` accepted (`--force` or a larger `--max-cases`); `None`: the default.
    pub max_cases: Option<usize>,
}

/// `s` as one word for bash: single-quoted, with `'` written as `'\''`.
pub fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// `s` as one argument of an `#SBATCH` line: sbatch reads these lines itself (not bash), with
/// double quotes, backslash escapes, and an unescaped `#` starting a comment.
pub fn sbatch_quote(s: &str) -> String {
    let mut q = String::with_capacity(s.len() + 2);
    q.push('"');
    for c in s.chars() {
        if matches!(c, '"' | '\\' | '#') {
            q.push('\\');
        }
        q.push(c);
    }
    q.push('"');
    q
}

/// A path as a SLURM file-name pattern: `%` is SLURM's replacement character, `%%` a `%`.
fn pattern_escape(p: &Path) -> String {
    p.display().to_string().replace('%', "%%")
}

/// Is `s` a SLURM time limit: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M`, `D-H:M:S`, `UNLIMITED`
/// or `INFINITE`?
pub fn valid_time(s: &str) -> bool {
    if s.eq_ignore_ascii_case("unlimited") || s.eq_ignore_ascii_case("infinite") {
        return true;
    }
    let digits = |p: &str| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit());
    let (days, rest) = match s.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, s),
    };
    if let Some(d) = days
        && !digits(d)
    {
        return false;
    }
    let parts: Vec<&str> = rest.split(':').collect();
    parts.len() <= 3 && parts.iter().all(|p| digits(p))
}

/// The value of `--array`: `0-(N-1)`, with `%M` when at most M tasks may run at once.
pub fn array_spec(shards: usize, max_parallel: Option<usize>) -> String {
    let last = shards.saturating_sub(1);
    match max_parallel {
        Some(m) => format!("0-{last}%{m}"),
        None => format!("0-{last}"),
    }
}

/// The sbatch option making the aggregation job wait for every task of the array, whatever
/// their outcome.
pub fn dependency_arg(array_job_id: &str) -> String {
    format!("--dependency=afterany:{array_job_id}")
}

/// The job id in the output of `sbatch --parsable` (`12345` or `12345;cluster`).
pub fn parse_job_id(stdout: &str) -> Result<String> {
    let line = stdout.lines().map(str::trim).rfind(|l| !l.is_empty());
    let id = line.and_then(|l| l.split(';').next()).unwrap_or("").trim();
    if id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        bail!(
            "could not read a job id from the output of `sbatch --parsable`: {:?}",
            stdout.trim()
        );
    }
    Ok(id.to_string())
}

fn job_name(name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("ibsweep-{clean}")
}

impl SlurmJob {
    /// Check the settings; every error says which option is wrong and why.
    pub fn validate(&self) -> Result<()> {
        if self.shards == 0 {
            bail!("--shards 0: a job array needs at least one shard (task)");
        }
        if self.cpus_per_task == 0 {
            bail!("--cpus-per-task 0: each task needs at least one CPU");
        }
        if self.max_parallel == Some(0) {
            bail!("--max-parallel 0: at least one task must be allowed to run at a time");
        }
        // SLURM's own array limit (MaxArraySize) is far below these; a huge value is a typo
        if self.shards > 1_000_000 {
            bail!("--shards {}: at most 1000000 shards", self.shards);
        }
        if self.cpus_per_task > 4096 {
            bail!("--cpus-per-task {}: at most 4096", self.cpus_per_task);
        }
        if self.max_parallel.is_some_and(|m| m > 1_000_000) {
            bail!(
                "--max-parallel {}: at most 1000000",
                self.max_parallel.unwrap_or_default()
            );
        }
        for (what, t) in [("--time", &self.time), ("--merge-time", &self.merge_time)] {
            if let Some(t) = t
                && !valid_time(t)
            {
                bail!(
                    "{what} `{t}`: not a SLURM time limit (minutes, MM:SS, HH:MM:SS, D-HH, \
                     D-HH:MM, D-HH:MM:SS or UNLIMITED)"
                );
            }
        }
        if let Some(p) = &self.partition
            && (p.is_empty()
                || !p
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | ',')))
        {
            bail!(
                "--partition `{p}`: partition names are letters, digits, `-`, `_`, `.` (several \
                    separated by `,`)"
            );
        }
        for o in &self.extra {
            if !o.starts_with('-') || o.contains(['\n', '\r']) {
                bail!("--sbatch-option `{o}`: expected one sbatch option such as --account=proj1");
            }
        }
        for (what, p) in [
            ("ibsweep binary", &self.exe),
            ("sweep", &self.sweep),
            ("campaign folder", &self.out),
        ] {
            if !p.is_absolute() {
                bail!(
                    "{what} path {} must be absolute (tasks run elsewhere)",
                    p.display()
                );
            }
            let s = p.to_string_lossy();
            if s.contains(['\n', '\r']) {
                bail!("{what} path {s:?} contains a line break, which a batch script cannot hold");
            }
        }
        if self.out.to_string_lossy().contains('\\') {
            bail!(
                "campaign folder {}: a backslash in the path would turn off SLURM's log-file \
                 patterns; choose another folder",
                self.out.display()
            );
        }
        Ok(())
    }

    pub fn slurm_dir(&self) -> PathBuf {
        self.out.join(SLURM_DIR)
    }
    pub fn array_script_path(&self) -> PathBuf {
        self.slurm_dir().join(ARRAY_SCRIPT)
    }
    pub fn merge_script_path(&self) -> PathBuf {
        self.slurm_dir().join(MERGE_SCRIPT)
    }
    pub fn submit_script_path(&self) -> PathBuf {
        self.slurm_dir().join(SUBMIT_SCRIPT)
    }

    fn common_directives(&self, s: &mut String, time: &Option<String>) {
        s.push_str("#SBATCH --ntasks=1\n");
        if let Some(t) = time {
            s.push_str(&format!("#SBATCH --time={t}\n"));
        }
        if let Some(p) = &self.partition {
            s.push_str(&format!("#SBATCH --partition={p}\n"));
        }
        s.push_str(&format!(
            "#SBATCH --chdir={}\n",
            sbatch_quote(&self.out.display().to_string())
        ));
        for o in &self.extra {
            s.push_str(&format!("#SBATCH {o}\n"));
        }
    }

    /// The job-array script: task I runs shard I of N.
    pub fn array_script(&self) -> String {
        let n = self.shards;
        let c = self.cpus_per_task;
        let mut s = String::from("#!/bin/bash\n");
        s.push_str(&format!(
            "# ibsweep campaign `{}` as a SLURM job array: task I runs shard I of {n}\n\
             # (the cases sorted by id whose position modulo {n} is I). Resubmitting a task\n\
             # (sbatch --array=I this-file) skips its finished cases and resumes the others from\n\
             # their last checkpoint. Generated by ibsweep {} (`ibsweep slurm`).\n",
            self.name,
            env!("CARGO_PKG_VERSION")
        ));
        s.push_str(&format!("#SBATCH --job-name={}\n", job_name(&self.name)));
        s.push_str(&format!(
            "#SBATCH --array={}\n",
            array_spec(n, self.max_parallel)
        ));
        s.push_str(&format!("#SBATCH --cpus-per-task={c}\n"));
        self.common_directives(&mut s, &self.time);
        s.push_str(&format!(
            "#SBATCH --output={}\n",
            sbatch_quote(&format!(
                "{}/shard-%a.job-%A_%a.out",
                pattern_escape(&self.slurm_dir())
            ))
        ));
        s.push_str("set -euo pipefail\n");
        let limit = self
            .max_cases
            .map(|m| format!(" --max-cases {m}"))
            .unwrap_or_default();
        s.push_str(&format!(
            "exec {} run {} --out {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\" --jobs {c}{limit}\n",
            shell_quote(&self.exe.display().to_string()),
            shell_quote(&self.sweep.display().to_string()),
            shell_quote(&self.out.display().to_string()),
        ));
        s
    }

    /// The aggregation script: merges every shard's finished cases into `summary.parquet`.
    pub fn merge_script(&self) -> String {
        let mut s = String::from("#!/bin/bash\n");
        s.push_str(&format!(
            "# ibsweep campaign `{}`: merge the finished cases of all {} shards into\n\
             #   {}/summary.parquet\n\
             # Submitted with --dependency=afterany:<array job id>, so it runs once every task\n\
             # has ended, whether it finished, failed, timed out or was cancelled. Its log lists\n\
             # unfinished shards and how to resubmit them; it exits 4 if any case is missing.\n\
             # Generated by ibsweep {} (`ibsweep slurm`).\n",
            self.name,
            self.shards,
            self.out.display(),
            env!("CARGO_PKG_VERSION")
        ));
        s.push_str(&format!(
            "#SBATCH --job-name={}-merge\n",
            job_name(&self.name)
        ));
        s.push_str("#SBATCH --cpus-per-task=1\n");
        self.common_directives(&mut s, &self.merge_time);
        s.push_str(&format!(
            "#SBATCH --output={}\n",
            sbatch_quote(&format!(
                "{}/merge.job-%j.out",
                pattern_escape(&self.slurm_dir())
            ))
        ));
        s.push_str("set -euo pipefail\n");
        s.push_str(&format!(
            "exec {} merge {}\n",
            shell_quote(&self.exe.display().to_string()),
            shell_quote(&self.out.display().to_string()),
        ));
        s
    }

    /// A helper that submits both jobs by hand (what `ibsweep slurm --submit` does).
    pub fn submit_script(&self) -> String {
        let array = shell_quote(&self.array_script_path().display().to_string());
        let merge = shell_quote(&self.merge_script_path().display().to_string());
        format!(
            "#!/bin/bash\n\
             # Submit campaign `{}`: the job array, then the merge job after any end of all its\n\
             # tasks. Generated by ibsweep {} (`ibsweep slurm`); same as `--submit`.\n\
             set -euo pipefail\n\
             array_id=$(sbatch --parsable {array})\n\
             array_id=${{array_id%%;*}}\n\
             merge_id=$(sbatch --parsable {} {merge})\n\
             merge_id=${{merge_id%%;*}}\n\
             echo \"array job $array_id ({} tasks), merge job $merge_id\"\n",
            self.name,
            env!("CARGO_PKG_VERSION"),
            dependency_arg("\"$array_id\""),
            self.shards,
        )
    }

    /// Write the three scripts (executable) and `slurm.json` into `out/slurm/`.
    pub fn write(&self) -> Result<()> {
        use std::os::unix::fs::PermissionsExt;
        self.validate()?;
        let dir = self.slurm_dir();
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        for (path, text) in [
            (self.array_script_path(), self.array_script()),
            (self.merge_script_path(), self.merge_script()),
            (self.submit_script_path(), self.submit_script()),
        ] {
            write_file(&path, text.as_bytes())?;
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))
                .with_context(|| format!("making {} executable", path.display()))?;
        }
        self.write_record(None)
    }

    /// Write `slurm/slurm.json` (shards, scripts, and the job ids once submitted).
    pub fn write_record(&self, ids: Option<(&str, &str)>) -> Result<()> {
        let v = serde_json::json!({
            "shards": self.shards,
            "cpus_per_task": self.cpus_per_task,
            "sweep": self.sweep,
            "exe": self.exe,
            "array_script": self.array_script_path(),
            "merge_script": self.merge_script_path(),
            "array_job_id": ids.map(|i| i.0),
            "merge_job_id": ids.map(|i| i.1),
            "written_unix": crate::provenance::unix_now(),
        });
        write_file(
            &self.slurm_dir().join(RECORD),
            serde_json::to_string_pretty(&v)?.as_bytes(),
        )
    }

    /// Submit the array, then the merge job depending on it, with `sbatch` (a program name
    /// looked up on PATH, or a path). Returns (array job id, merge job id).
    pub fn submit(&self, sbatch: &Path) -> Result<(String, String)> {
        let array = run_sbatch(sbatch, &[], &self.array_script_path())?;
        let merge = run_sbatch(sbatch, &[dependency_arg(&array)], &self.merge_script_path())
            .with_context(|| {
                format!(
                    "the array job {array} was submitted, but not the merge job; submit it with\n  \
                     sbatch {} {}",
                    dependency_arg(&array),
                    shell_quote(&self.merge_script_path().display().to_string())
                )
            })?;
        self.write_record(Some((&array, &merge)))?;
        Ok((array, merge))
    }
}

/// Write a small file atomically (temp file, fsync, rename).
fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::output::atomic_write_bytes(path, bytes)
        .with_context(|| format!("writing {}", path.display()))
}

fn run_sbatch(sbatch: &Path, extra: &[String], script: &Path) -> Result<String> {
    let out = Command::new(sbatch)
        .arg("--parsable")
        .args(extra)
        .arg(script)
        .output()
        .with_context(|| format!("running {}", sbatch.display()))?;
    if !out.status.success() {
        bail!(
            "sbatch {} failed ({}): {}",
            script.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    parse_job_id(&String::from_utf8_lossy(&out.stdout))
}

/// The first executable file called `name` in the directories of PATH.
pub fn find_on_path(name: &str) -> Option<PathBuf> {
    use std::os::unix::fs::PermissionsExt;
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| {
            p.metadata()
                .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
                .unwrap_or(false)
        })
}

/// What `slurm/slurm.json` records about the job array of a campaign folder.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub shards: usize,
    pub array_job_id: Option<String>,
    pub merge_job_id: Option<String>,
}

/// Read `out/slurm/slurm.json`, if `ibsweep slurm` wrote one.
pub fn read_record(out: &Path) -> Option<Record> {
    let text = std::fs::read_to_string(out.join(SLURM_DIR).join(RECORD)).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let shards = v["shards"].as_u64().filter(|&n| n > 0)? as usize;
    Some(Record {
        shards,
        array_job_id: v["array_job_id"].as_str().map(String::from),
        merge_job_id: v["merge_job_id"].as_str().map(String::from),
    })
}

/// Counts by state of the cases of one shard.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShardProgress {
    pub shard: usize,
    pub cases: usize,
    pub counts: BTreeMap<String, usize>,
}

impl ShardProgress {
    /// Every case of the shard is done or unstable (nothing left to run).
    pub fn finished(&self) -> bool {
        self.count("done") + self.count("unstable") == self.cases
    }
    pub fn count(&self, state: &str) -> usize {
        self.counts.get(state).copied().unwrap_or(0)
    }
    /// `3 cases: done 2, running 1`
    pub fn describe(&self) -> String {
        let parts: Vec<String> = self
            .counts
            .iter()
            .map(|(k, n)| format!("{k} {n}"))
            .collect();
        format!(
            "shard {}: {} case{}{}{}",
            self.shard,
            self.cases,
            if self.cases == 1 { "" } else { "s" },
            if parts.is_empty() { "" } else { ": " },
            parts.join(", ")
        )
    }
}

/// Per-shard counts from the state name of every case (`ids` and `states` in the same
/// order; the shard map sorts by id itself).
pub fn shard_progress(ids: &[String], states: &[&str], shards: usize) -> Vec<ShardProgress> {
    let mut pairs: Vec<(&String, &str)> = ids.iter().zip(states.iter().copied()).collect();
    pairs.sort_by(|a, b| a.0.cmp(b.0));
    let mut out: Vec<ShardProgress> = (0..shards)
        .map(|shard| ShardProgress {
            shard,
            ..Default::default()
        })
        .collect();
    for (k, (_, st)) in pairs.iter().enumerate() {
        let p = &mut out[super::plan::shard_of(k, shards)];
        p.cases += 1;
        *p.counts.entry(st.to_string()).or_default() += 1;
    }
    out
}

/// Lines for `ibsweep status`: the SLURM jobs and per-shard progress, when the folder has a
/// `slurm/slurm.json` (empty otherwise).
pub fn status_lines(out: &Path, ids: &[String], states: &[&str]) -> Vec<String> {
    let Some(r) = read_record(out) else {
        return Vec::new();
    };
    let mut lines = vec![format!(
        "SLURM: {} shard{}{}{}",
        r.shards,
        if r.shards == 1 { "" } else { "s" },
        r.array_job_id
            .as_ref()
            .map(|i| format!(", array job {i}"))
            .unwrap_or_else(|| " (not submitted with --submit)".into()),
        r.merge_job_id
            .as_ref()
            .map(|i| format!(", merge job {i}"))
            .unwrap_or_default()
    )];
    lines.extend(
        shard_progress(ids, states, r.shards)
            .iter()
            .map(|p| format!("  {}", p.describe())),
    );
    lines
}

/// The same as JSON (`null` without `slurm/slurm.json`).
pub fn status_json(out: &Path, ids: &[String], states: &[&str]) -> serde_json::Value {
    let Some(r) = read_record(out) else {
        return serde_json::Value::Null;
    };
    let shards: Vec<serde_json::Value> = shard_progress(ids, states, r.shards)
        .iter()
        .map(|p| {
            serde_json::json!({
                "shard": p.shard, "cases": p.cases, "counts": p.counts, "finished": p.finished()
            })
        })
        .collect();
    serde_json::json!({
        "shards": r.shards,
        "array_job_id": r.array_job_id,
        "merge_job_id": r.merge_job_id,
        "progress": shards,
    })
}

/// The case ids of a campaign folder's manifest.
pub fn manifest_case_ids(out: &Path) -> Result<Vec<String>> {
    Ok(super::folder::read_manifest(out)?.ids())
}

/// What `ibsweep merge` did.
#[derive(Clone, Debug, Default)]
pub struct MergeReport {
    pub cases: usize,
    /// Rows written to `summary.parquet` (done and unstable cases).
    pub merged: usize,
    pub counts: BTreeMap<String, usize>,
    pub failures: Vec<(String, String)>,
    /// Per shard, when `slurm/slurm.json` says how many there are.
    pub shards: Vec<ShardProgress>,
}

impl MergeReport {
    /// Every case is done or unstable.
    pub fn complete(&self) -> bool {
        self.merged == self.cases
    }
    /// Shards with cases left to run (failed, partial, pending or still running).
    pub fn unfinished_shards(&self) -> Vec<usize> {
        self.shards
            .iter()
            .filter(|p| !p.finished())
            .map(|p| p.shard)
            .collect()
    }
}

/// Merge the finished cases of every shard of campaign folder `out` into
/// `out/summary.parquet` (atomically), and report what is missing.
pub fn merge(out: &Path) -> Result<MergeReport> {
    let ids = manifest_case_ids(out)?;
    let merged = super::audit::write_summary(out, &ids)?;
    let mut report = MergeReport {
        cases: ids.len(),
        merged,
        ..Default::default()
    };
    let mut states = Vec::with_capacity(ids.len());
    for id in &ids {
        let st = store::case_state(&case_dir(out, id));
        *report.counts.entry(st.name().to_string()).or_default() += 1;
        match &st {
            CaseState::Failed(r) => report.failures.push((id.clone(), r.clone())),
            CaseState::Damaged(r) => report.failures.push((
                id.clone(),
                format!("damaged, not merged: {r}; `ibsweep run` recomputes it"),
            )),
            _ => {}
        }
        states.push(st.name());
    }
    if let Some(r) = read_record(out) {
        report.shards = shard_progress(&ids, &states, r.shards);
    }
    Ok(report)
}
