//! Bitwise guard on every scene's numbers: each registered scene (and a few schemes) runs a
//! short, cheap case; the values of its time series (and φ(θ), profiles) and the physics
//! columns of its summary row are hashed column by column — the f64 bit patterns, integers,
//! strings and null flags in order, never the file's bytes (the table writer may change) —
//! and compared with `tests/data/digests.txt`, recorded from main before the run-loop
//! refactor. One flipped bit in any column fails the test and names the column.
//!
//! A resumed run (stopped on request, resumed from its checkpoint) must give the same digests
//! as the whole run, so it is checked against the same stored lines.
//!
//! `cargo test` only compares: it never writes the golden file. To re-record after an
//! intended change of numbers, run the ignored test on its own,
//! `cargo test --test suite digests::record_digests -- --ignored --exact`, and say in the
//! commit which numbers changed and why (docs/validation.md, "Bitwise digests").

use crate::common;

use common::ScratchDir;
use ibsweep::case::{CaseSpec, Outcome, RunOptions, run_case};
use ibsweep::output::{ColumnType, Value, frame, read_parquet};
use ibsweep::scene::{scene, scene_names};
use polars::prelude::DataFrame;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

const DIGESTS: &str = "tests/data/digests.txt";

/// Summary columns that are not physics: timings, provenance, bookkeeping of the run itself.
const NOT_PHYSICS: [&str; 13] = [
    "case_id",
    "wall_seconds",
    "cell_steps_per_second",
    "checkpoint_seconds",
    "checkpoints_written",
    "resumed_from_step",
    "ibsweep_version",
    "git_commit",
    "git_dirty",
    "source_hash",
    "host",
    "finished_unix",
    "result_version",
];

/// The cases: a label, the scene and its `--set` overrides (coarse grids, tens of steps).
fn cases() -> Vec<(String, &'static str, Vec<&'static str>)> {
    let small = |name: &'static str| -> Vec<&'static str> {
        match name {
            "tethered_filament" => vec!["nx=128", "ny=32", "N=30", "dt=1e-4", "t_end=0.01"],
            // the scene's Navier–Stokes step on a 4-point line, as recorded before `stokes`
            // and the fixed-width Gaussian became its defaults (each has its own case below)
            "free_filament_shear" => vec![
                "nx=128",
                "ny=32",
                "N=14",
                "dt=1e-4",
                "t_end=0.01",
                "scheme=implicit_cn",
                "kernel=peskin",
                "kernel_sigma=0",
                "spacing_filter=8",
            ],
            "diatom_shear" => vec!["nx=256", "ny=32", "N=20", "dt=1e-4", "t_end=0.01"],
            // the round-4 defaults (4-point line, implicit_cn), as recorded; the fixed-width
            // defaults have their own cases below
            "two_filaments_shear" => vec![
                "nx=128",
                "ny=32",
                "N=20",
                "dt=1e-4",
                "t_end=0.01",
                "kernel=peskin",
                "kernel_sigma=0",
                "spacing_filter=8",
                "scheme=implicit_cn",
            ],
            "membrane" => vec![
                "nx=128",
                "ny=32",
                "N=60",
                "dt=2e-5",
                "t_end=0.002",
                "kernel=peskin",
                "kernel_sigma=0",
            ],
            "oscillatory_tethered" => vec!["nx=128", "ny=32", "N=20", "dt=5e-5", "t_end=0.01"],
            "wavy_channel" => vec!["nx=100", "ny=25", "wall_points=200", "t_end=0.02"],
            other => panic!("scene {other} has no digest case: add one (and its digests)"),
        }
    };
    let mut out = Vec::new();
    for name in scene_names() {
        let mut sets = small(name);
        // five samples per run, so the reductions see a series
        let t_end: f64 = sets
            .iter()
            .find_map(|s| s.strip_prefix("t_end="))
            .unwrap()
            .parse()
            .unwrap();
        let sample: &'static str = Box::leak(format!("sample_dt={}", t_end / 5.0).into_boxed_str());
        sets.push(sample);
        out.push((name.to_string(), name, sets));
    }
    let extra: [(&str, &str, &[&str]); 7] = [
        (
            "tethered_filament/implicit",
            "tethered_filament",
            &[
                "nx=64",
                "ny=16",
                "N=15",
                "dt=1e-4",
                "t_end=0.02",
                "sample_dt=0.004",
                "scheme=implicit",
            ],
        ),
        (
            "free_filament_shear/implicit_cn",
            "free_filament_shear",
            &[
                "nx=128",
                "ny=32",
                "N=14",
                "dt=1e-4",
                "t_end=0.01",
                "sample_dt=0.002",
                "scheme=implicit_cn",
                "kernel=peskin",
                "kernel_sigma=0",
                "spacing_filter=8",
            ],
        ),
        (
            "free_filament_shear/stokes",
            "free_filament_shear",
            &[
                "nx=128",
                "ny=32",
                "N=14",
                "dt=1e-3",
                "t_end=0.05",
                "sample_dt=0.01",
                "scheme=stokes",
                "kernel=peskin",
                "kernel_sigma=0",
                "spacing_filter=8",
            ],
        ),
        // the fixed-width Gaussian (issue 13): the free filament at its defaults (256×64,
        // σ = 1/128), the pair and the membrane on 128×32 (σ = 1/64 with its contact range,
        // and the membrane's default σ = 1/32)
        (
            "free_filament_shear/defaults",
            "free_filament_shear",
            &["dt=1e-3", "t_end=0.05", "sample_dt=0.01"],
        ),
        (
            "two_filaments_shear/gaussian_128x32",
            "two_filaments_shear",
            &[
                "nx=128",
                "ny=32",
                "kernel_sigma=0.015625",
                "contact_range=0.08",
                "dt=1e-3",
                "t_end=0.05",
                "sample_dt=0.01",
            ],
        ),
        (
            "membrane/gaussian_128x32",
            "membrane",
            &[
                "nx=128",
                "ny=32",
                "dt=1e-3",
                "t_end=0.01",
                "sample_dt=0.002",
            ],
        ),
        (
            "wavy_channel/CT",
            "wavy_channel",
            &[
                "geometry=CT",
                "nx=100",
                "ny=25",
                "wall_points=200",
                "t_end=0.02",
                "sample_dt=0.005",
            ],
        ),
    ];
    for (label, name, sets) in extra {
        out.push((label.to_string(), name, sets.to_vec()));
    }
    out
}

fn spec(name: &str, sets: &[&str]) -> CaseSpec {
    let mut p = scene(name).unwrap().defaults;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    p.apply_text(&sets).unwrap();
    CaseSpec {
        scene: name.into(),
        params: p,
    }
}

fn hex(h: Sha256) -> String {
    h.finalize()
        .iter()
        .take(16)
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// One digest per column of `t`: type tag, then per row the null flag and the value's bits
/// (a missing entry hashes as NaN, 0, false or "" by its column's type).
fn table_digests(t: &DataFrame, file: &str, out: &mut BTreeMap<String, String>) {
    for name in frame::column_names(t) {
        let mut h = Sha256::new();
        let ty = ColumnType::of(t.column(&name).unwrap().dtype()).unwrap();
        for row in 0..t.height() {
            h.update([u8::from(frame::is_null(t, &name, row).unwrap())]);
            match frame::value(t, &name, row).unwrap() {
                Value::F64(x) => h.update(x.to_bits().to_le_bytes()),
                Value::I64(x) => h.update(x.to_le_bytes()),
                Value::Bool(b) => h.update([u8::from(b)]),
                Value::Str(s) => {
                    h.update((s.len() as u64).to_le_bytes());
                    h.update(s.as_bytes());
                }
                Value::Null | Value::NullOf(_) => match ty {
                    ColumnType::F64 => h.update(f64::NAN.to_bits().to_le_bytes()),
                    ColumnType::I64 => h.update(0i64.to_le_bytes()),
                    ColumnType::Bool => h.update([0]),
                    ColumnType::Str => h.update(0u64.to_le_bytes()),
                },
            }
        }
        let tag = format!("{ty:?}/{}", t.height());
        out.insert(format!("{file} {name}"), format!("{tag} {}", hex(h)));
    }
}

fn value_digest(v: &Value) -> String {
    let mut h = Sha256::new();
    match v {
        Value::F64(x) => h.update(x.to_bits().to_le_bytes()),
        Value::I64(x) => h.update(x.to_le_bytes()),
        Value::Bool(b) => h.update([u8::from(*b)]),
        Value::Str(s) => h.update(s.as_bytes()),
        Value::Null => h.update(b"null"),
        Value::NullOf(t) => h.update(format!("null {t:?}").as_bytes()),
    }
    let kind = match v {
        Value::F64(_) => "F64",
        Value::I64(_) => "I64",
        Value::Bool(_) => "Bool",
        Value::Str(_) => "Str",
        Value::Null | Value::NullOf(_) => "Null",
    };
    format!("{kind} {}", hex(h))
}

/// Digests of one finished case folder and its summary row.
fn case_digests(spec: &CaseSpec, dir: &Path, row: &[(String, Value)]) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for file in ["timeseries", "angle_distribution", "profiles"] {
        let path = dir.join(format!("{file}.parquet"));
        if path.exists() {
            let mut t = read_parquet(&path).unwrap();
            // the id is a hash of the parameters' text, not a result
            let _ = t.drop_in_place("case_id");
            table_digests(&t, file, &mut out);
        }
    }
    for (k, v) in row {
        if NOT_PHYSICS.contains(&k.as_str()) || spec.params.get(k).is_some() {
            continue;
        }
        out.insert(format!("summary {k}"), value_digest(v));
    }
    out
}

fn run(spec: &CaseSpec, dir: &Path, stop_at: Option<u64>) -> BTreeMap<String, String> {
    let opts = RunOptions {
        figures: false,
        ..RunOptions::default()
    };
    let stop = AtomicBool::new(false);
    if let Some(at) = stop_at {
        let (first, _) = run_case(spec, "digest", dir, &opts, &stop, |s, _| {
            if s >= at {
                stop.store(true, Ordering::Relaxed);
            }
        })
        .unwrap();
        assert!(
            matches!(first, Outcome::Interrupted),
            "the first part must stop"
        );
        stop.store(false, Ordering::Relaxed);
    }
    let (outcome, cost) = run_case(spec, "digest", dir, &opts, &stop, |_, _| {}).unwrap();
    if let Some(at) = stop_at {
        assert!(
            cost.resumed_from_step >= at,
            "resumed from {}",
            cost.resumed_from_step
        );
    }
    let row = match outcome {
        Outcome::Finished(r) => r,
        other => panic!("case did not finish: {other:?}"),
    };
    case_digests(spec, dir, &row.entries)
}

fn all_digests() -> Vec<(String, BTreeMap<String, String>)> {
    // one folder per call (the tests of this file run at once)
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, Ordering::SeqCst);
    let root = ScratchDir::new(&format!("digests{call}"));
    let mut out = Vec::new();
    for (k, (label, name, sets)) in cases().into_iter().enumerate() {
        let s = spec(name, &sets);
        let d = run(&s, &root.path().join(format!("c{k}")), None);
        out.push((label, d));
    }
    // resumed runs: explicit and implicit (whose preconditioner state travels in the
    // checkpoint), with the settings of their uninterrupted cases above (so they are checked
    // against the same stored lines); stopped at the first progress call past step 64
    let all = cases();
    for label in ["tethered_filament/implicit", "tethered_filament"] {
        let (_, name, sets) = all
            .iter()
            .find(|c| c.0 == label)
            .expect("a resumed run repeats one of the digest cases");
        let s = spec(name, sets);
        let d = run(
            &s,
            &root.path().join(format!("resumed-{}", out.len())),
            Some(64),
        );
        out.push((format!("{label} (resumed)"), d));
    }
    out
}

fn format_lines(all: &[(String, BTreeMap<String, String>)]) -> String {
    let mut s = String::new();
    for (label, d) in all {
        if label.ends_with("(resumed)") {
            continue;
        }
        for (k, v) in d {
            s.push_str(&format!("{label} | {k} | {v}\n"));
        }
    }
    s
}

fn parse(text: &str) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut out: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for line in text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
    {
        let parts: Vec<&str> = line.split(" | ").collect();
        assert_eq!(parts.len(), 3, "bad digest line: {line}");
        out.entry(parts[0].to_string())
            .or_default()
            .insert(parts[1].to_string(), parts[2].to_string());
    }
    out
}

/// Runs `f` in a rayon pool of `threads` threads: a case's FFT rows, u/v solves and stencil
/// halves are rayon tasks, which the pool's other threads pick up.
fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Re-records `tests/data/digests.txt` from this build (one thread). Ignored, so `cargo test`
/// never rewrites the file it compares against; run it by name with `-- --ignored --exact`.
#[test]
#[ignore = "writes tests/data/digests.txt; run explicitly to re-record the digests"]
fn record_digests() {
    let all = in_pool(1, all_digests);
    let head = "# label | table column | type/rows digest — see tests/digests.rs\n";
    std::fs::create_dir_all("tests/data").unwrap();
    std::fs::write(DIGESTS, format!("{head}{}", format_lines(&all))).unwrap();
    eprintln!("wrote {DIGESTS}");
}

/// Every way two digest maps of one case differ, over the union of their columns: a column
/// only one side has is a difference too.
fn differences(
    label: &str,
    a: &BTreeMap<String, String>,
    b: &BTreeMap<String, String>,
) -> Vec<String> {
    let cols: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    cols.into_iter()
        .filter_map(|col| match (a.get(col), b.get(col)) {
            (Some(x), Some(y)) if x == y => None,
            (Some(x), Some(y)) => Some(format!("{label}: {col} differs ({x} → {y})")),
            (Some(_), None) => Some(format!("{label}: {col} only in the first")),
            (None, _) => Some(format!("{label}: {col} only in the second")),
        })
        .collect()
}

#[test]
fn differences_cover_the_union_of_columns() {
    let m = |kv: &[(&str, &str)]| -> BTreeMap<String, String> {
        kv.iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    };
    let a = m(&[("summary x", "F64 1"), ("summary y", "F64 2")]);
    assert!(differences("c", &a, &a).is_empty());
    // a column the second run has and the first lacks must not pass unseen
    let b = m(&[
        ("summary x", "F64 1"),
        ("summary y", "F64 2"),
        ("summary z", "F64 3"),
    ]);
    assert_eq!(
        differences("c", &a, &b),
        ["c: summary z only in the second"]
    );
    assert_eq!(differences("c", &b, &a), ["c: summary z only in the first"]);
    let c = m(&[("summary x", "F64 1"), ("summary y", "F64 9")]);
    assert_eq!(
        differences("c", &a, &c),
        ["c: summary y differs (F64 2 → F64 9)"]
    );
}

#[test]
fn every_scene_is_bitwise_unchanged() {
    // two threads, so the parallel parts of each step really run on two (the stored digests
    // were recorded before any of them existed, on one)
    let all = in_pool(2, all_digests);
    let stored = parse(&std::fs::read_to_string(DIGESTS).expect("tests/data/digests.txt"));
    let mut problems = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for (label, d) in &all {
        let key = label.trim_end_matches(" (resumed)");
        seen.insert(key.to_string());
        let Some(want) = stored.get(key) else {
            problems.push(format!("{label}: no stored digests"));
            continue;
        };
        // first = stored, second = this run
        problems.extend(differences(label, want, d));
    }
    for key in stored.keys().filter(|k| !seen.contains(*k)) {
        problems.push(format!("{key}: stored but not run"));
    }
    assert!(
        problems.is_empty(),
        "{} digest mismatches:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// The thread count changes nothing: every digest case run on one thread equals the same
/// case on three (an odd count, so no split can line up with it by luck).
#[test]
fn one_and_three_threads_are_bitwise_equal() {
    let one = in_pool(1, all_digests);
    let three = in_pool(3, all_digests);
    let labels = |r: &[(String, BTreeMap<String, String>)]| -> Vec<String> {
        r.iter().map(|(l, _)| l.clone()).collect()
    };
    assert_eq!(labels(&one), labels(&three));
    // first = one thread, second = three
    let problems: Vec<String> = one
        .iter()
        .zip(&three)
        .flat_map(|((label, a), (_, b))| differences(label, a, b))
        .collect();
    assert!(
        problems.is_empty(),
        "{} differences between 1 and 3 threads:\n{}",
        problems.len(),
        problems.join("\n")
    );
}
