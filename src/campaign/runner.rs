//! The campaign runner: expands a sweep, scans for the cases left to run ([`scan`]), and runs
//! them on a rayon pool, longest expected first, each case in its own folder under its own
//! lock ([`work_case`]), with one [`Progress`] reporter for bars or plain lines. An unstable
//! case (also one unstable before its first step) is retried with half the dt, up to a limit;
//! a case that errors gets a failure record and the campaign goes on. Ctrl-C asks
//! running cases to checkpoint and stop. [`run_campaign`] then writes the merged summary;
//! `ibsweep run` goes through [`super::audit::run_audited`], which also runs the audit and
//! writes the summary once, with the audit's columns.

use super::folder::{self, Manifest, ManifestCase, RetryRecord, RetryState};
use super::plan::{Rate, Throughput, in_shard, longest_first, shard_cases};
use super::store::{self, CaseState, case_dir};
use super::sweep::Sweep;
use crate::case::{CaseSpec, Outcome, RunOptions, run_case};
use crate::error::Instability;
use crate::output::Value as Cell;

use anyhow::{Context, Result};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How to run a campaign (none of it changes results).
#[derive(Clone, Debug)]
pub struct RunConfig {
    pub jobs: usize,
    pub checkpoint_every: Duration,
    pub max_retries: u32,
    /// Run only shard `i` of `n` (the shard map of [`super::plan`]).
    pub shard: Option<(usize, usize)>,
    pub figures: bool,
    /// Keep results and checkpoints made by other code (a different code hash) instead of
    /// recomputing them.
    pub reuse_stale: bool,
    /// Seconds between progress lines on stderr when it is not a terminal (0: none).
    pub progress_every: f64,
    /// Run every case on one thread. By default the worker pool has at least as many threads
    /// as cores, and a case's row FFTs and u/v solves are rayon tasks that the threads with no
    /// case of their own (the tail of a campaign, `--jobs 1`) pick up; results are bitwise the
    /// same either way (`tests/digests.rs`).
    pub serial_cases: bool,
}

/// What a campaign run did. Every case of the run is counted once:
/// `total = already_done + finished + unstable + failed + skipped_locked + not_run`.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub total: usize,
    /// Done or unstable before this run (or finished by another process meanwhile).
    pub already_done: usize,
    pub finished: usize,
    pub unstable: usize,
    pub failed: usize,
    /// Held by another process (running elsewhere).
    pub skipped_locked: usize,
    /// Stopped part-way or never started (the run was interrupted).
    pub not_run: usize,
    pub interrupted: bool,
    pub stale: Vec<String>,
    /// Cases whose folder was made by other code (recomputed, or kept with `reuse_stale`).
    pub other_code: Vec<String>,
    pub wall_seconds: f64,
    /// Rows of the merged summary written at the end (0: no file written).
    pub summary_rows: usize,
    /// Every case id of the sweep (all shards), in the manifest's order; empty when the run
    /// was interrupted before it wrote the manifest.
    pub ids: Vec<String>,
}

impl Report {
    /// The case ids whose results the merged summary of `out` holds: every case of the
    /// sweep, less those still holding another code's results when the run was to recompute
    /// them (`reuse_stale` off) and was stopped first. Their folders keep the old results.
    pub fn summary_ids(&self, out: &Path, reuse_stale: bool) -> Vec<String> {
        self.ids
            .iter()
            .filter(|id| reuse_stale || !store::made_by_other_code(&case_dir(out, id)))
            .cloned()
            .collect()
    }

    /// Whether every case of the run is done (none unstable, failed, elsewhere or left).
    pub fn all_done(&self) -> bool {
        self.already_done + self.finished == self.total && !self.interrupted
    }
}

fn manifest_of(sweep: &Sweep, cases: &[(String, CaseSpec)], started: f64) -> Result<Manifest> {
    let varying = sweep.varying();
    // cases that `refine` added say in which round, so plots can show them apart
    let rounds = sweep.rounds_by_id()?;
    let cases = cases
        .iter()
        .map(|(id, c)| ManifestCase {
            case_id: id.clone(),
            round: rounds.get(id).copied(),
            varying: varying
                .iter()
                .filter_map(|k| c.params.get(k).map(|v| (k.clone(), v.clone())))
                .collect(),
        })
        .collect();
    Ok(Manifest {
        cases,
        code_hash: Some(crate::provenance::code_hash()),
        description: sweep.description.clone(),
        fixed: sweep.fixed.clone(),
        git_commit: Some(crate::provenance::git_commit().to_string()),
        git_dirty: crate::provenance::git_dirty(),
        host: Some(crate::provenance::host()),
        ibsweep_version: Some(env!("CARGO_PKG_VERSION").to_string()),
        result_version: Some(crate::campaign::id::RESULT_VERSION),
        scene: sweep.scene.clone(),
        started_unix: Some(started),
        sweep: sweep.name.clone(),
        varying,
    })
}

fn label(spec: &CaseSpec, varying: &[String]) -> String {
    varying
        .iter()
        .filter_map(|k| spec.params.get(k).map(|v| format!("{k}={v}")))
        .collect::<Vec<_>>()
        .join(" ")
}

/// How many cases ended how (the live counts of [`Progress`]).
#[derive(Clone, Copy, Debug, Default)]
struct Counts {
    finished: usize,
    unstable: usize,
    failed: usize,
    locked: usize,
    /// Finished by another process between the scan and the lock.
    done_elsewhere: usize,
    /// Stopped part-way (interrupted).
    stopped: usize,
}

/// The one place a campaign's progress is shown: bars on a terminal, and plain lines on
/// stderr otherwise (a line per ended case, and now and then a progress line). Output is
/// best-effort: a log that cannot be written never stops the campaign.
pub struct Progress {
    multi: MultiProgress,
    overall: ProgressBar,
    plain: bool,
    counts: Mutex<Counts>,
    running: AtomicUsize,
    started: Instant,
    total: usize,
}

impl Progress {
    fn new(total: usize, started: Instant) -> Progress {
        let multi = MultiProgress::new();
        let plain = !std::io::IsTerminal::is_terminal(&std::io::stderr());
        if plain {
            multi.set_draw_target(indicatif::ProgressDrawTarget::hidden());
        }
        let overall = multi.add(ProgressBar::new(total as u64));
        overall.set_style(
            ProgressStyle::with_template("cases [{bar:30}] {pos}/{len} {msg} eta {eta}")
                .expect("template")
                .progress_chars("=> "),
        );
        Progress {
            multi,
            overall,
            plain,
            counts: Mutex::new(Counts::default()),
            running: AtomicUsize::new(0),
            started,
            total,
        }
    }

    /// A message line, above the bars or on stderr.
    fn line(&self, text: &str) {
        if self.plain {
            crate::note!("{text}");
        } else {
            self.overall.println(text);
        }
    }

    /// A bar for a case that starts now.
    fn case_bar(&self, id: &str, label: String) -> ProgressBar {
        self.running.fetch_add(1, Ordering::SeqCst);
        let bar = self.multi.insert_before(&self.overall, ProgressBar::new(1));
        bar.set_style(
            ProgressStyle::with_template("  {prefix:.dim} [{bar:25}] {percent:>3}% {msg}")
                .expect("template")
                .progress_chars("=> "),
        );
        bar.set_prefix(id.to_string());
        bar.set_message(label);
        bar
    }

    fn counts(&self) -> Counts {
        *self.counts.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn count(&self, f: impl FnOnce(&mut Counts)) {
        f(&mut self.counts.lock().unwrap_or_else(|p| p.into_inner()));
    }

    /// A case that needed no run (held elsewhere, or finished meanwhile).
    fn skipped(&self, locked: bool) {
        self.count(|c| match locked {
            true => c.locked += 1,
            false => c.done_elsewhere += 1,
        });
        self.overall.inc(1);
    }

    /// Case `id` (started with `bar`) ended in `state` after `seconds`.
    fn ended(&self, bar: ProgressBar, id: &str, label: &str, state: &CaseState, seconds: f64) {
        bar.finish_and_clear();
        self.running.fetch_sub(1, Ordering::SeqCst);
        self.count(|c| match state {
            CaseState::Done => c.finished += 1,
            CaseState::Unstable => c.unstable += 1,
            CaseState::Failed(_) => c.failed += 1,
            _ => c.stopped += 1,
        });
        if !matches!(state, CaseState::Partial) {
            self.overall.inc(1);
            let why = match state {
                CaseState::Failed(r) => format!(": {r}"),
                _ => String::new(),
            };
            self.line(&format!(
                "{:>8} {id} {label} ({seconds:.1} s){why}",
                state.name()
            ));
        }
        let c = self.counts();
        self.overall.set_message(format!(
            "running {}  done {}  unstable {}  failed {}",
            self.running.load(Ordering::SeqCst),
            c.finished,
            c.unstable,
            c.failed
        ));
    }

    /// Without a terminal the bars are hidden: every `every` seconds until `finished`, a line
    /// says how far the campaign is (a log file otherwise shows only the ended cases).
    fn heartbeat(&self, every: f64, finished: &AtomicBool) {
        if !self.plain || every <= 0.0 {
            return;
        }
        let every = Duration::from_secs_f64(every);
        let mut last = Instant::now();
        while !finished.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(50).min(every));
            if last.elapsed() < every {
                continue;
            }
            last = Instant::now();
            let c = self.counts();
            let ended = c.finished + c.unstable + c.failed + c.locked + c.done_elsewhere;
            crate::note!(
                "progress: {ended}/{} cases ended (done {}, unstable {}, failed {}), {} running, \
                 {:.0} s",
                self.total,
                c.finished,
                c.unstable,
                c.failed,
                self.running.load(Ordering::SeqCst),
                self.started.elapsed().as_secs_f64()
            );
        }
    }
}

/// The cases of `cases` left to run, longest expected first; counts the finished ones into
/// `report`. A folder made by other code is left to run (unless `reuse_stale`) but not
/// cleared here: [`work_case`] clears it when it starts it, so a run stopped before then
/// keeps the old result. `None` if `stop` was set meanwhile.
fn scan<'a>(
    out: &Path,
    cases: Vec<&'a (String, CaseSpec)>,
    cfg: &RunConfig,
    stop: &AtomicBool,
    report: &mut Report,
) -> Option<Vec<&'a (String, CaseSpec)>> {
    let mut pending = Vec::new();
    for c in cases {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        let dir = case_dir(out, &c.0);
        if store::made_by_other_code(&dir) {
            report.other_code.push(c.0.clone());
            if !cfg.reuse_stale {
                pending.push(c);
                continue;
            }
        }
        match store::case_state(&dir) {
            CaseState::Done | CaseState::Unstable => {
                store::tidy_finished(&dir);
                report.already_done += 1;
            }
            _ => pending.push(c),
        }
    }
    // longest expected first, by the per-scheme cost model of `plan` (this machine's
    // calibration when cached, else cell·steps), so the campaign ends on short cases
    let rate = Rate::choose(
        None,
        super::cost::Calibration::cached(),
        &Throughput::default(),
    );
    Some(longest_first(
        pending,
        |c| super::cost::work_of(&c.1),
        &rate,
    ))
}

/// Run the pending case `id` under its lock, reporting to `progress`.
fn work_case(
    (id, spec): (&str, &CaseSpec),
    out: &Path,
    cfg: &RunConfig,
    stop: &AtomicBool,
    progress: &Progress,
    varying: &[String],
) {
    let dir = case_dir(out, id);
    let lock = match store::try_lock_patiently(&dir) {
        Ok(Some(l)) => l,
        Ok(None) => return progress.skipped(true),
        Err(e) => {
            let state = CaseState::Failed(format!("{e:#}"));
            let bar = progress.case_bar(id, String::new());
            return progress.ended(bar, id, "", &state, 0.0);
        }
    };
    if !cfg.reuse_stale && store::made_by_other_code(&dir) {
        // recomputed from here, under the case's lock (a runner elsewhere is never cleared
        // under its feet); until now the old result stayed, in case the run was stopped
        folder::clear_case(&dir);
    } else if matches!(
        // another process may have finished it between the scan and the lock
        store::case_state_locked(&dir),
        CaseState::Done | CaseState::Unstable
    ) {
        return progress.skipped(false);
    }
    let counted = crate::fluid::tasks::running_case();
    let label = label(spec, varying);
    let bar = progress.case_bar(id, label.clone());
    let t0 = Instant::now();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_one(id, spec, out, cfg, stop, &bar, progress)
    }));
    drop(counted);
    let state = match result {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => CaseState::Failed(format!("{e:#}")),
        Err(p) => CaseState::Failed(format!("panic: {}", panic_text(p.as_ref()))),
    };
    if let CaseState::Failed(reason) = &state {
        let _ = folder::write_failure(&dir, id, reason);
    }
    drop(lock);
    progress.ended(bar, id, &label, &state, t0.elapsed().as_secs_f64());
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default()
}

/// How one attempt of a case ended.
enum Attempt {
    Ended(CaseState),
    /// Unstable: with its summary row written (`None`), or before the first step (the error).
    Unstable(Instability, Option<anyhow::Error>),
}

/// Run one attempt of case `id` at the dt of `attempt`.
fn run_attempt(
    (id, attempt): (&str, &CaseSpec),
    dir: &Path,
    cfg: &RunConfig,
    retry: &RetryState,
    dt0: f64,
    stop: &AtomicBool,
    bar: &ProgressBar,
) -> Result<Attempt> {
    let opts = RunOptions {
        checkpoint_every: cfg.checkpoint_every,
        figures: cfg.figures,
        // `dt` is the sweep's value (the one the id is made of), `dt_used` the one that ran
        // (smaller after a retry)
        extra_columns: vec![
            ("retries".into(), Cell::I64(retry.retries as i64)),
            (crate::scene::key::DT.into(), Cell::F64(dt0)),
            ("dt_used".into(), Cell::F64(attempt.params.dt()?)),
        ],
        fields: None,
        // a retry's checkpoints belong to its own dt: tag them so that one attempt never
        // resumes from another's state
        checkpoint_tag: (retry.retries > 0).then(|| format!("retry{}", retry.retries)),
    };
    bar.set_length(attempt.total_steps()?);
    let run = || run_case(attempt, id, dir, &opts, stop, |s, _| bar.set_position(s));
    let ran = if cfg.serial_cases {
        crate::fluid::tasks::serial(run)
    } else {
        run()
    };
    Ok(match ran {
        Ok((Outcome::Finished(_), _)) => Attempt::Ended(CaseState::Done),
        Ok((Outcome::Interrupted, _)) => Attempt::Ended(CaseState::Partial),
        Ok((Outcome::Unstable(e, _), _)) => Attempt::Unstable(e, None),
        // unstable as built (the guard's check before the first step): retried like the rest
        Err(err) => match err.downcast_ref::<Instability>() {
            Some(e) => Attempt::Unstable(e.clone(), Some(err)),
            None => return Err(err),
        },
    })
}

/// Prepare case folder `dir` for a run of case `id`: its record, no failure record, damaged
/// or unverified outputs removed. Returns the retry state to resume (a fresh one at `dt0`).
fn prepare_case(
    dir: &Path,
    id: &str,
    spec: &CaseSpec,
    dt0: f64,
    p: &Progress,
) -> Result<RetryState> {
    folder::write_case_record(dir, id, &spec.scene, &spec.params)?;
    folder::clear_failure(dir);
    if let CaseState::Damaged(reason) = store::case_state_locked(dir) {
        p.line(&format!("case {id}: damaged ({reason}); recomputing it"));
        folder::clear_outputs(dir);
    }
    folder::remove_temp_files(dir);
    let state = folder::read_retry(dir)?.unwrap_or(RetryState {
        retries: 0,
        dt: dt0,
        history: Vec::new(),
    });
    if state.retries > 0 {
        p.line(&format!(
            "case {id}: resuming retry {} at dt = {:e}",
            state.retries, state.dt
        ));
    }
    Ok(state)
}

/// Run one case with retries. Returns its final state.
fn run_one(
    id: &str,
    spec: &CaseSpec,
    out: &Path,
    cfg: &RunConfig,
    stop: &AtomicBool,
    bar: &ProgressBar,
    p: &Progress,
) -> Result<CaseState> {
    let dir = case_dir(out, id);
    let dt0 = spec.params.dt()?;
    let mut state = prepare_case(&dir, id, spec, dt0, p)?;
    let mut attempt = spec.clone();
    if state.retries > 0 {
        attempt.params.set_dt(state.dt)?;
    }
    loop {
        let (e, initial) = match run_attempt((id, &attempt), &dir, cfg, &state, dt0, stop, bar)? {
            Attempt::Ended(s) => return Ok(s),
            Attempt::Unstable(e, initial) => (e, initial),
        };
        if state.retries >= cfg.max_retries {
            let retries = state.retries;
            // unstable before the first step: no summary row, so an error (a failed case)
            if let Some(err) = initial {
                anyhow::bail!("{err:#}; unstable after {retries} retries: {}", e.remedy());
            }
            p.line(&format!(
                "case {id}: {e}; unstable after {retries} retries: {}",
                e.remedy()
            ));
            return Ok(CaseState::Unstable);
        }
        let dt = attempt.params.dt()? * 0.5;
        p.line(&format!("case {id}: {e}; retrying with dt = {dt:e}"));
        state.history.push(RetryRecord {
            dt: state.dt,
            failure: e.to_string(),
        });
        state.retries += 1;
        state.dt = dt;
        attempt.params.set_dt(dt)?;
        // Drop the failed attempt's done marker first: a kill before the retry state is written
        // then reruns the first attempt, which fails the same way.
        folder::clear_outputs(&dir);
        folder::clear_checkpoints(&dir);
        folder::write_retry(&dir, &state)?;
    }
}

/// Run the `pending` cases on `cfg.jobs` workers.
fn run_pending(
    pending: &[&(String, CaseSpec)],
    out: &Path,
    cfg: &RunConfig,
    stop: &AtomicBool,
    progress: &Progress,
    varying: &[String],
) -> Result<()> {
    let next = AtomicUsize::new(0);
    let jobs = cfg.jobs.max(1).min(pending.len().max(1));
    let finished_all = AtomicBool::new(false);
    // `jobs` cases at once; the threads beyond them work inside the running cases
    let threads = if cfg.serial_cases {
        jobs
    } else {
        jobs.max(std::thread::available_parallelism().map_or(1, |n| n.get()))
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker pool")?;
    let _pool_size = crate::fluid::tasks::runner_pool(threads);
    let worker = || {
        while !stop.load(Ordering::Relaxed) {
            let Some((id, spec)) = pending.get(next.fetch_add(1, Ordering::SeqCst)) else {
                break;
            };
            work_case((id, spec), out, cfg, stop, progress, varying);
        }
    };
    std::thread::scope(|ts| {
        ts.spawn(|| progress.heartbeat(cfg.progress_every, &finished_all));
        pool.scope(|s| {
            for _ in 0..jobs {
                s.spawn(|_| worker());
            }
        });
        finished_all.store(true, Ordering::Relaxed);
    });
    progress.overall.finish_and_clear();
    Ok(())
}

/// Run (or resume) the cases of a campaign into `out`: manifest, scan, run. The merged
/// summary is not written ([`run_campaign`] and [`super::audit::run_audited`] write it).
pub fn run_cases(sweep: &Sweep, out: &Path, cfg: &RunConfig, stop: &AtomicBool) -> Result<Report> {
    let started = Instant::now();
    let mut report = Report::default();
    let all = match sweep.expand_until(stop) {
        Ok(all) => all,
        Err(_) if stop.load(Ordering::Relaxed) => {
            report.interrupted = true;
            return Ok(report);
        }
        Err(e) => return Err(e.into()),
    };
    let sorted = shard_cases(all, None);
    let all_ids: Vec<String> = sorted.iter().map(|c| c.0.clone()).collect();
    let cases: Vec<&(String, CaseSpec)> = in_shard(&sorted, cfg.shard);
    folder::write_manifest(
        out,
        &manifest_of(sweep, &sorted, crate::provenance::unix_now())?,
    )?;
    // Case folders are created when a case starts (`run_one`), not here: a large sweep must
    // not make thousands of folders before running anything.
    report.total = cases.len();
    let known: std::collections::HashSet<&str> = all_ids.iter().map(|s| s.as_str()).collect();
    report.stale = folder::case_ids_on_disk(out)
        .into_iter()
        .filter(|id| !known.contains(id.as_str()))
        .collect();
    report.ids = all_ids.clone();
    let Some(pending) = scan(out, cases, cfg, stop, &mut report) else {
        report.interrupted = true;
        report.not_run = report.total - report.already_done;
        return Ok(report);
    };
    let progress = Progress::new(pending.len(), started);
    run_pending(&pending, out, cfg, stop, &progress, &sweep.varying())?;
    let c = progress.counts();
    report.already_done += c.done_elsewhere;
    report.finished = c.finished;
    report.unstable = c.unstable;
    report.failed = c.failed;
    report.skipped_locked = c.locked;
    report.not_run =
        report.total - (report.already_done + c.finished + c.unstable + c.failed + c.locked);
    report.interrupted = stop.load(Ordering::Relaxed);
    report.wall_seconds = started.elapsed().as_secs_f64();
    Ok(report)
}

/// Run (or resume) a campaign into `out` and write its merged summary (without audit
/// columns: a campaign run with `--audit` goes through [`super::audit::run_audited`]).
pub fn run_campaign(
    sweep: &Sweep,
    out: &Path,
    cfg: &RunConfig,
    stop: &AtomicBool,
) -> Result<Report> {
    let mut report = run_cases(sweep, out, cfg, stop)?;
    if !report.ids.is_empty() {
        let df = store::merged_summary(out, &report.summary_ids(out, cfg.reuse_stale))?;
        report.summary_rows = store::write_summary_frame(out, &df)?;
    }
    Ok(report)
}
