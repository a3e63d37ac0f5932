//! Shared test scaffolding: a scratch folder that removes itself, and the interrupted-versus-
//! uninterrupted comparison every resumable scheme must pass.
#![allow(dead_code)] // each test binary uses its own part

use ibsweep::case::{CaseSpec, Outcome, RunOptions, run_case};
use ibsweep::output::read_parquet;
use polars::prelude::DataFrame;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// A fresh folder under the system temp dir, named by `tag` and the pid; removed on drop.
pub struct ScratchDir(PathBuf);

impl ScratchDir {
    pub fn new(tag: &str) -> Self {
        let p = std::env::temp_dir().join(format!("ibsweep-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        ScratchDir(p)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A fresh, empty folder `ibsweep-<prefix>-<name>-<pid>` under the temp dir, kept after the
/// test (the CLI tests leave their folders for a look when one fails).
pub fn fresh_dir(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ibsweep-{prefix}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A path as the `&str` a command line takes.
pub fn arg(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Writes `body` to `dir/name` and returns the path.
pub fn write_file(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

/// Runs `spec` once whole and once stopped on request at step `stop_at` and resumed; asserts
/// the stop, the resume point and bitwise-equal time series; returns both summaries
/// (whole, resumed) for the caller's own column checks.
pub fn assert_resume_bitwise(spec: &CaseSpec, tag: &str, stop_at: u64) -> (DataFrame, DataFrame) {
    let root = ScratchDir::new(tag);
    let opts = RunOptions {
        figures: false,
        ..RunOptions::default()
    };
    let never = AtomicBool::new(false);
    let whole = root.path().join("whole");
    run_case(spec, "x", &whole, &opts, &never, |_, _| {}).unwrap();
    let split = root.path().join("split");
    let stop = AtomicBool::new(false);
    let (outcome, _) = run_case(spec, "x", &split, &opts, &stop, |s, _| {
        if s >= stop_at {
            stop.store(true, Ordering::Relaxed);
        }
    })
    .unwrap();
    assert!(
        matches!(outcome, Outcome::Interrupted),
        "first half should stop on request"
    );
    let (outcome, cost) = run_case(spec, "x", &split, &opts, &never, |_, _| {}).unwrap();
    assert!(matches!(outcome, Outcome::Finished(_)));
    assert!(
        cost.resumed_from_step >= stop_at,
        "resumed from {}",
        cost.resumed_from_step
    );
    let a = std::fs::read(whole.join("timeseries.parquet")).unwrap();
    let b = std::fs::read(split.join("timeseries.parquet")).unwrap();
    assert!(
        a == b,
        "the time series differs between the whole and the resumed run"
    );
    (
        read_parquet(&whole.join("summary.parquet")).unwrap(),
        read_parquet(&split.join("summary.parquet")).unwrap(),
    )
}
