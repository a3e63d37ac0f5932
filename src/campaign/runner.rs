//! The campaign runner: expands a sweep, skips finished cases, and runs the rest on a rayon
//! pool, longest expected first, each case in its own folder under its own lock. An unstable
//! case is retried with half the dt (up to a limit); a case that errors is recorded in
//! `failed.json` and the campaign goes on. Ctrl-C asks running cases to checkpoint and stop.

use super::plan::{Rate, Throughput, in_shard, longest_first, shard_cases};
use super::store::{self, CaseState, case_dir};
use super::sweep::Sweep;
use crate::case::{CaseSpec, Outcome, RunOptions, run_case};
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

/// What a campaign run did.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub total: usize,
    pub already_done: usize,
    pub finished: usize,
    pub unstable: usize,
    pub failed: usize,
    pub skipped_locked: usize,
    pub interrupted: bool,
    pub stale: Vec<String>,
    /// Cases whose folder was made by other code (recomputed, or kept with `reuse_stale`).
    pub other_code: Vec<String>,
    pub wall_seconds: f64,
    /// Rows of the merged summary written at the end (0: no file written).
    pub summary_rows: usize,
}

fn write_manifest(
    out: &Path,
    sweep: &Sweep,
    cases: &[(String, CaseSpec)],
    started: f64,
) -> Result<()> {
    let varying = sweep.varying();
    // cases that `refine` added say in which round, so plots can show them apart
    let rounds = sweep.rounds_by_id()?;
    let list: Vec<serde_json::Value> = cases
        .iter()
        .map(|(id, c)| {
            let vals: serde_json::Map<String, serde_json::Value> = varying
                .iter()
                .filter_map(|k| {
                    c.params
                        .get(k)
                        .map(|v| (k.clone(), serde_json::to_value(v).unwrap_or_default()))
                })
                .collect();
            match rounds.get(id) {
                Some(r) => serde_json::json!({ "case_id": id, "varying": vals, "round": r }),
                None => serde_json::json!({ "case_id": id, "varying": vals }),
            }
        })
        .collect();
    let m = serde_json::json!({
        "sweep": sweep.name,
        "description": sweep.description,
        "scene": sweep.scene,
        "fixed": sweep.fixed,
        "varying": varying,
        "cases": list,
        "ibsweep_version": env!("CARGO_PKG_VERSION"),
        "result_version": crate::campaign::id::RESULT_VERSION,
        "git_commit": crate::provenance::git_commit(),
        "git_dirty": crate::provenance::git_dirty(),
        "code_hash": crate::provenance::code_hash(),
        "host": crate::provenance::host(),
        "started_unix": started,
    });
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    crate::campaign::checkpoint::atomic_write(
        &out.join("manifest.json"),
        serde_json::to_string_pretty(&m)?.as_bytes(),
    )
}

fn label(spec: &CaseSpec, varying: &[String]) -> String {
    varying
        .iter()
        .filter_map(|k| spec.params.get(k).map(|v| format!("{k}={v}")))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A case's retry state, `retry.json` in its folder: written before each retry starts, so a
/// campaign killed during a retry resumes that retry (from its own checkpoints) instead of
/// starting the case over at the original dt, and kept afterwards as the record of why the
/// dt was reduced.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct RetryState {
    pub retries: u32,
    /// The dt of the current attempt.
    pub dt: f64,
    /// One line per failed attempt: its dt and the instability that ended it.
    pub history: Vec<RetryRecord>,
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RetryRecord {
    pub dt: f64,
    pub failure: String,
}

pub const RETRY_FILE: &str = "retry.json";

/// The retry state of case folder `dir`, if a retry was started.
pub fn read_retry(dir: &Path) -> Result<Option<RetryState>> {
    let path = dir.join(RETRY_FILE);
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

/// Run one case with retries. Returns its final state. `plain`: the progress bars are
/// hidden (stderr is not a terminal), so messages go to stderr as lines.
fn run_one(
    id: &str,
    spec: &CaseSpec,
    out: &Path,
    cfg: &RunConfig,
    stop: &AtomicBool,
    bar: &ProgressBar,
    plain: bool,
) -> Result<CaseState> {
    let dir = case_dir(out, id);
    store::write_case_json(&dir, id, spec)?;
    let _ = std::fs::remove_file(dir.join("failed.json"));
    if let CaseState::Damaged(reason) = store::case_state_locked(&dir) {
        let line = format!("case {id}: damaged ({reason}); recomputing it");
        if plain {
            eprintln!("{line}");
        } else {
            bar.println(line);
        }
        store::clear_outputs(&dir);
    }
    let dt0 = spec.params.f64("dt")?;
    let mut attempt = spec.clone();
    let mut state = read_retry(&dir)?.unwrap_or(RetryState {
        retries: 0,
        dt: dt0,
        history: Vec::new(),
    });
    if state.retries > 0 {
        attempt.params.set("dt", state.dt)?;
        let line = format!(
            "case {id}: resuming retry {} at dt = {:e}",
            state.retries, state.dt
        );
        if plain {
            eprintln!("{line}");
        } else {
            bar.println(line);
        }
    }
    loop {
        let opts = RunOptions {
            checkpoint_every: cfg.checkpoint_every,
            figures: cfg.figures,
            // `dt` is the sweep's value (the one the id is made of), `dt_used` the one that
            // ran (smaller after a retry)
            extra_columns: vec![
                ("retries".into(), Cell::I64(state.retries as i64)),
                ("dt".into(), Cell::F64(dt0)),
                ("dt_used".into(), Cell::F64(attempt.params.f64("dt")?)),
            ],
            fields: None,
            // a retry's checkpoints belong to its own dt: tag them so that one attempt never
            // resumes from another's state
            checkpoint_tag: (state.retries > 0).then(|| format!("retry{}", state.retries)),
        };
        let total = attempt.total_steps()?;
        bar.set_length(total);
        let run = || run_case(&attempt, id, &dir, &opts, stop, |s, _| bar.set_position(s));
        let (outcome, _) = if cfg.serial_cases {
            crate::fluid::tasks::serial(run)?
        } else {
            run()?
        };
        match outcome {
            Outcome::Finished(_) => return Ok(CaseState::Done),
            Outcome::Interrupted => return Ok(CaseState::Partial),
            Outcome::Unstable(e, _) => {
                if state.retries >= cfg.max_retries {
                    let line = format!(
                        "case {id}: {e}; unstable after {} retries: {}",
                        state.retries,
                        e.remedy()
                    );
                    if plain {
                        eprintln!("{line}");
                    } else {
                        bar.println(line);
                    }
                    return Ok(CaseState::Unstable);
                }
                let dt = attempt.params.f64("dt")? * 0.5;
                let line = format!("case {id}: {e}; retrying with dt = {dt:e}");
                if plain {
                    eprintln!("{line}");
                } else {
                    bar.println(line);
                }
                state.history.push(RetryRecord {
                    dt: state.dt,
                    failure: e.to_string(),
                });
                state.retries += 1;
                state.dt = dt;
                attempt.params.set("dt", dt)?;
                // Drop the failed attempt's done marker first: a kill before retry.json is
                // written then reruns the first attempt, which fails the same way.
                store::clear_outputs(&dir);
                let _ = std::fs::remove_dir_all(dir.join("checkpoints"));
                crate::campaign::checkpoint::atomic_write(
                    &dir.join(RETRY_FILE),
                    serde_json::to_string_pretty(&state)?.as_bytes(),
                )?;
            }
        }
    }
}

/// Run (or resume) a campaign into `out`.
pub fn run_campaign(
    sweep: &Sweep,
    out: &Path,
    cfg: &RunConfig,
    stop: &AtomicBool,
) -> Result<Report> {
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
    write_manifest(out, sweep, &sorted, crate::provenance::unix_now())?;
    // Case folders are created when a case starts (`run_one`), not here: a large sweep must
    // not make thousands of folders before running anything.
    report.total = cases.len();
    let known: std::collections::HashSet<&str> = all_ids.iter().map(|s| s.as_str()).collect();
    report.stale = store::case_ids_on_disk(out)
        .into_iter()
        .filter(|id| !known.contains(id.as_str()))
        .collect();
    let mut pending: Vec<&(String, CaseSpec)> = Vec::new();
    for c in cases {
        if stop.load(Ordering::Relaxed) {
            report.interrupted = true;
            return Ok(report);
        }
        let dir = case_dir(out, &c.0);
        if store::made_by_other_code(&dir) {
            report.other_code.push(c.0.clone());
            // under the case's lock, so a runner elsewhere is never cleared under its feet
            if !cfg.reuse_stale
                && let Ok(Some(_lock)) = store::try_lock_patiently(&dir)
            {
                store::clear_case(&dir);
            }
        }
        match store::case_state(&dir) {
            CaseState::Done | CaseState::Unstable => report.already_done += 1,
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
    let pending = longest_first(pending, |c| super::cost::work_of(&c.1), &rate);
    let varying = sweep.varying();
    let multi = MultiProgress::new();
    let plain = !std::io::IsTerminal::is_terminal(&std::io::stderr());
    if plain {
        multi.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let overall = multi.add(ProgressBar::new(pending.len() as u64));
    overall.set_style(
        ProgressStyle::with_template("cases [{bar:30}] {pos}/{len} {msg} eta {eta}")
            .expect("template")
            .progress_chars("=> "),
    );
    let counts = Mutex::new((0usize, 0usize, 0usize, 0usize)); // finished, unstable, failed, locked
    let next = AtomicUsize::new(0);
    let running = AtomicUsize::new(0);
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
    std::thread::scope(|ts| {
        // Without a terminal the bars are hidden: a line now and then says how far the
        // campaign is (a log file or a batch job's output otherwise shows only `done` lines).
        if plain && cfg.progress_every > 0.0 {
            let (counts, running, finished_all, total) =
                (&counts, &running, &finished_all, pending.len());
            let every = Duration::from_secs_f64(cfg.progress_every);
            ts.spawn(move || {
            let mut last = Instant::now();
            while !finished_all.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(50).min(every));
                if last.elapsed() < every {
                    continue;
                }
                last = Instant::now();
                let c = *counts.lock().unwrap();
                let ended = c.0 + c.1 + c.2 + c.3;
                eprintln!(
                    "progress: {ended}/{total} cases ended (done {}, unstable {}, failed {}), {} running, {:.0} s",
                    c.0,
                    c.1,
                    c.2,
                    running.load(Ordering::SeqCst),
                    started.elapsed().as_secs_f64()
                );
            }
        });
        }
        pool.scope(|s| {
        for _ in 0..jobs {
            s.spawn(|_| loop {
                if stop.load(Ordering::Relaxed) {
                    break;
                }
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some((id, spec)) = pending.get(k).map(|c| (&c.0, &c.1)) else { break };
                let dir = case_dir(out, id);
                let lock = match store::try_lock_patiently(&dir) {
                    Ok(Some(l)) => l,
                    Ok(None) => {
                        counts.lock().unwrap().3 += 1;
                        overall.inc(1);
                        continue;
                    }
                    Err(e) => {
                        eprintln!("case {id}: {e:#}");
                        counts.lock().unwrap().2 += 1;
                        continue;
                    }
                };
                // another process may have finished it between the scan and the lock
                if matches!(store::case_state_locked(&dir), CaseState::Done | CaseState::Unstable) {
                    drop(lock);
                    overall.inc(1);
                    continue;
                }
                running.fetch_add(1, Ordering::SeqCst);
                let counted = crate::fluid::tasks::running_case();
                let bar = multi.insert_before(&overall, ProgressBar::new(1));
                bar.set_style(
                    ProgressStyle::with_template("  {prefix:.dim} [{bar:25}] {percent:>3}% {msg}")
                        .expect("template")
                        .progress_chars("=> "),
                );
                bar.set_prefix(id.clone());
                bar.set_message(label(spec, &varying));
                let t0 = Instant::now();
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_one(id, spec, out, cfg, stop, &bar, plain)));
                bar.finish_and_clear();
                running.fetch_sub(1, Ordering::SeqCst);
                drop(counted);
                let state = match result {
                    Ok(Ok(s)) => s,
                    Ok(Err(e)) => CaseState::Failed(format!("{e:#}")),
                    Err(p) => CaseState::Failed(format!(
                        "panic: {}",
                        p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default()
                    )),
                };
                if let CaseState::Failed(reason) = &state {
                    let j = serde_json::json!({ "case_id": id, "reason": reason, "unix": crate::provenance::unix_now() });
                    let _ = crate::campaign::checkpoint::atomic_write(&dir.join("failed.json"), j.to_string().as_bytes());
                }
                drop(lock);
                let mut c = counts.lock().unwrap();
                match &state {
                    CaseState::Done => c.0 += 1,
                    CaseState::Unstable => c.1 += 1,
                    CaseState::Failed(_) => c.2 += 1,
                    _ => {}
                }
                if !matches!(state, CaseState::Partial) {
                    overall.inc(1);
                    let line = format!(
                        "{:>8} {id} {} ({:.1} s){}",
                        state.name(),
                        label(spec, &varying),
                        t0.elapsed().as_secs_f64(),
                        if let CaseState::Failed(r) = &state { format!(": {r}") } else { String::new() }
                    );
                    if multi.is_hidden() {
                        eprintln!("{line}");
                    } else {
                        overall.println(line);
                    }
                }
                overall.set_message(format!(
                    "running {}  done {}  unstable {}  failed {}",
                    running.load(Ordering::SeqCst),
                    c.0,
                    c.1,
                    c.2
                ));
            });
        }
    });
        finished_all.store(true, Ordering::Relaxed);
    });
    overall.finish_and_clear();
    let c = *counts.lock().unwrap();
    report.finished = c.0;
    report.unstable = c.1;
    report.failed = c.2;
    report.skipped_locked = c.3;
    report.interrupted = stop.load(Ordering::Relaxed);
    report.summary_rows = store::write_merged_summary(out, &all_ids)?;
    report.wall_seconds = started.elapsed().as_secs_f64();
    Ok(report)
}
