//! Campaign behaviour through the installed binary: a campaign killed with SIGKILL and
//! resumed gives results identical to an uninterrupted one, a re-run recomputes nothing,
//! and two runners on one folder never run a case twice.

use ibsweep::output::{frame, read_parquet};
use polars::prelude::{DataFrame, IdxCa, IdxSize};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

const SWEEP: &str = r#"
scene = "two_filaments_shear"
[params]
nx = 64
ny = 16
N = 10
kernel = "peskin"
kernel_sigma = 0.0
spacing_filter = 8.0
scheme = "implicit_cn"
dt = 2.0e-4
t_end = 1.6
sample_dt = 0.02
[axes]
L = [0.2]
Kb = [0.1, 1.0]
"#;

fn tmp(name: &str) -> PathBuf {
    crate::common::fresh_dir("campaign", name)
}

fn run(sweep: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(BIN)
        .args([
            "run",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "1",
            "--no-figures",
        ])
        .args(extra)
        .output()
        .expect("ibsweep runs")
}

/// Columns that legitimately differ between runs (timing and provenance).
fn volatile(name: &str) -> bool {
    [
        "wall_seconds",
        "cell_steps_per_second",
        "resumed_from_step",
        "checkpoints_written",
        "checkpoint_seconds",
        "finished_unix",
        "host",
        "git_commit",
    ]
    .contains(&name)
}

fn assert_same_results(a: &DataFrame, b: &DataFrame, what: &str) {
    assert_eq!(a.height(), b.height(), "{what}: row counts");
    for name in &frame::column_names(a) {
        if volatile(name) {
            continue;
        }
        for r in 0..a.height() {
            let (x, y) = (
                frame::value(a, name, r).unwrap(),
                frame::value(b, name, r).unwrap(),
            );
            let same = match (&x, &y) {
                (ibsweep::output::Value::F64(p), ibsweep::output::Value::F64(q)) => {
                    p.to_bits() == q.to_bits()
                }
                _ => x == y,
            };
            assert!(same, "{what}: column {name} row {r}: {x:?} vs {y:?}");
        }
    }
}

/// Completed checkpoint files present in a campaign folder.
fn checkpoint_files(out: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for case in std::fs::read_dir(out.join("cases"))
        .into_iter()
        .flatten()
        .flatten()
    {
        for f in std::fs::read_dir(case.path().join("checkpoints"))
            .into_iter()
            .flatten()
            .flatten()
        {
            // Only completed checkpoints: a kill while a temporary file is still being
            // written would leave nothing to resume from.
            if f.path().extension().is_some_and(|e| e == "bin") {
                v.push(f.path());
            }
        }
    }
    v
}

fn sorted_summary(out: &Path) -> DataFrame {
    let t = read_parquet(&out.join("summary.parquet")).unwrap();
    let ids = frame::text_values(&t, "case_id").unwrap().to_vec();
    let mut order: Vec<usize> = (0..ids.len()).collect();
    order.sort_by_key(|&i| ids[i].clone());
    let order: Vec<IdxSize> = order.iter().map(|&i| i as IdxSize).collect();
    t.take(&IdxCa::from_vec("order".into(), order)).unwrap()
}

#[test]
fn killed_and_resumed_campaign_equals_uninterrupted_bitwise() {
    let dir = tmp("resume");
    let sweep = dir.join("tiny.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let (a, b) = (dir.join("a"), dir.join("b"));
    let out = run(&sweep, &a, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    // Kill the second campaign part-way through a case (as soon as a new checkpoint exists,
    // so the kill lands mid-case however fast the machine is), twice, then finish it.
    let mut resumed = 0i64;
    for round in 0..2 {
        let seen = checkpoint_files(&b);
        let mut child = Command::new(BIN)
            .args([
                "run",
                sweep.to_str().unwrap(),
                "--out",
                b.to_str().unwrap(),
                "--jobs",
                "1",
                "--no-figures",
            ])
            .args(["--checkpoint-seconds", "0.05"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let deadline = std::time::Instant::now() + Duration::from_secs(60);
        while checkpoint_files(&b).iter().all(|f| seen.contains(f)) {
            assert!(
                std::time::Instant::now() < deadline,
                "round {round}: no checkpoint appeared"
            );
            if child.try_wait().unwrap().is_some() {
                break; // finished before a new checkpoint: nothing to kill
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
    }
    let out = run(&sweep, &b, &["--checkpoint-seconds", "0.05"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (ta, tb) = (sorted_summary(&a), sorted_summary(&b));
    assert_eq!(ta.height(), 2, "no case lost");
    for r in 0..tb.height() {
        if let Ok(ibsweep::output::Value::I64(s)) = frame::value(&tb, "resumed_from_step", r) {
            resumed = resumed.max(s);
        }
    }
    assert!(
        resumed > 0,
        "the kill landed between cases every time; no mid-case resume was exercised"
    );
    assert_same_results(&ta, &tb, "summary");
    for id in &frame::text_values(&ta, "case_id").unwrap() {
        let sa = read_parquet(&a.join("cases").join(id).join("timeseries.parquet")).unwrap();
        let sb = read_parquet(&b.join("cases").join(id).join("timeseries.parquet")).unwrap();
        assert_same_results(&sa, &sb, &format!("time series of {id}"));
        assert!(
            !b.join("cases").join(id).join("checkpoints").exists(),
            "checkpoints removed when done"
        );
    }

    // A re-run recomputes nothing.
    let before = std::fs::metadata(
        a.join("cases")
            .join(frame::text_values(&ta, "case_id").unwrap()[0].clone())
            .join("summary.parquet"),
    )
    .unwrap()
    .modified()
    .unwrap();
    let out = run(&sweep, &a, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("2 already done, 0 finished now"), "{err}");
    let after = std::fs::metadata(
        a.join("cases")
            .join(frame::text_values(&ta, "case_id").unwrap()[0].clone())
            .join("summary.parquet"),
    )
    .unwrap()
    .modified()
    .unwrap();
    assert_eq!(before, after);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_runners_on_one_folder_never_run_a_case_twice() {
    let dir = tmp("lock");
    let sweep = dir.join("tiny.toml");
    std::fs::write(
        &sweep,
        SWEEP
            .replace("t_end = 1.6", "t_end = 0.6")
            .replace("[0.1, 1.0]", "[0.05, 0.1, 0.5, 1.0]"),
    )
    .unwrap();
    let out = dir.join("c");
    let spawn = || {
        Command::new(BIN)
            .args([
                "run",
                sweep.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--jobs",
                "1",
                "--no-figures",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (p1, p2) = (spawn(), spawn());
    let (o1, o2) = (
        p1.wait_with_output().unwrap(),
        p2.wait_with_output().unwrap(),
    );
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o1.stderr),
        String::from_utf8_lossy(&o2.stderr)
    );
    let finished = text
        .lines()
        .filter(|l| l.trim_start().starts_with("done "))
        .count();
    assert_eq!(
        finished, 4,
        "each case finished exactly once across both runners:\n{text}"
    );
    assert_eq!(
        read_parquet(&out.join("summary.parquet")).unwrap().height(),
        4
    );
    let status = Command::new(BIN)
        .args(["status", out.to_str().unwrap(), "--format", "json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!(v["cases"], 4);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_counts_the_thesis_campaigns() {
    for (file, n) in [
        ("two_filaments.toml", 144),
        ("membrane.toml", 81),
        ("orbit_classes.toml", 42),
        ("diatoms.toml", 10),
        ("oscillatory.toml", 34),
        ("wavy_channel.toml", 50),
        ("jeffery.toml", 3),
        ("quick.toml", 6),
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("sweeps")
            .join(file);
        let o = Command::new(BIN)
            .args(["plan", path.to_str().unwrap(), "--format", "json"])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{file}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["cases"], n, "{file}");
    }
}

#[test]
fn plan_estimates_at_the_measured_else_calibrated_else_probed_throughput() {
    use ibsweep::campaign::cost::{Calibration, Machine, StepCost};
    let dir = tmp("plan-rate");
    let small = SWEEP.replace("t_end = 1.6", "t_end = 0.2");
    let two = dir.join("two.toml");
    std::fs::write(&two, &small).unwrap();
    let three = dir.join("three.toml");
    std::fs::write(&three, small.replace("[0.1, 1.0]", "[0.1, 1.0, 0.5]")).unwrap();
    let out = dir.join("out");
    // the cache `plan` reads, here rather than the user's own
    let cache = dir.join("calibration.json");
    let plan_with_stderr = |extra: &[&str]| -> (serde_json::Value, String) {
        let o = Command::new(BIN)
            .env("IBSWEEP_CALIBRATION", &cache)
            .args(["plan", three.to_str().unwrap(), "--format", "json"])
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v = serde_json::from_slice(&o.stdout).unwrap();
        (v, String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let plan = |extra: &[&str]| plan_with_stderr(extra).0;
    // Nothing measured or calibrated: the reference scaled by the probe, and it says how to
    // calibrate.
    let before = plan(&[]);
    assert_eq!(before["rate_source"], "reference scaled by probe");
    let detail = before["rate_detail"].as_str().unwrap();
    assert!(detail.contains("ibsweep bench --calibrate"), "{detail}");

    // A corrupt cache is refused with a message and ignored.
    std::fs::write(&cache, "{\"what\": \"half a file").unwrap();
    let (v, err) = plan_with_stderr(&[]);
    assert!(err.contains("not a calibration file"), "{err}");
    assert_eq!(v["rate_source"], "reference scaled by probe");

    // This machine's calibration: 1e-6 s per cell per step (no point cost) in every scheme.
    let per_cell = StepCost {
        a: 1e-6,
        b: 0.0,
        s: 0.0,
        c: 0.0,
    };
    let cal = Calibration {
        what: ibsweep::campaign::cost::WHAT.into(),
        machine: Machine::this(),
        created_unix: 0.0,
        schemes: ["explicit", "implicit", "implicit_cn", "stokes"]
            .into_iter()
            .map(|k| (k.to_string(), per_cell))
            .collect(),
        samples: vec![],
        scenes: Default::default(),
        concurrency: None,
    };
    cal.save(&cache).unwrap();
    let calibrated = plan(&[]);
    assert_eq!(calibrated["rate_source"], "local calibration");
    let cost = calibrated["cost_cell_steps_left"].as_f64().unwrap();
    let cpu = calibrated["cpu_seconds_left_estimate"].as_f64().unwrap();
    assert!((cpu - 1e-6 * cost).abs() < 1e-9 * cpu, "{cpu} vs {cost}");
    // … made on another machine, it is refused too
    let mut foreign = cal.clone();
    foreign.machine.host = "another-host".into();
    foreign.save(&cache).unwrap();
    let (v, err) = plan_with_stderr(&[]);
    assert!(err.contains("another-host"), "{err}");
    assert_eq!(v["rate_source"], "reference scaled by probe");
    std::fs::remove_file(&cache).unwrap();

    assert!(run(&two, &out, &[]).status.success());
    let after = plan(&["--out", out.to_str().unwrap()]);
    assert_eq!(after["done"], 2);
    assert_eq!(after["rate_source"], "finished cases");
    let detail = after["rate_detail"].as_str().unwrap();
    assert!(
        detail.starts_with("measured on the 2 finished cases, per scheme, scaling the reference"),
        "{detail}"
    );
    // One scheme, one grid: the rate is the finished cases' cell·steps over their wall seconds.
    let s = sorted_summary(&out);
    let cells = 64.0 * 16.0;
    let steps: f64 = frame::i64_values(&s, "steps")
        .unwrap()
        .iter()
        .map(|n| n.unwrap() as f64)
        .sum();
    let wall: f64 = frame::f64_values(&s, "wall_seconds").unwrap().iter().sum();
    let rate = after["rate_cell_steps_per_second"].as_f64().unwrap();
    assert!(
        (rate - cells * steps / wall).abs() <= 1e-9 * rate,
        "{rate} vs {}",
        cells * steps / wall
    );
    // One case left, costing one case's cell·steps at that rate.
    let left = after["cpu_seconds_left_estimate"].as_f64().unwrap();
    let one_case = cells * steps / 2.0;
    assert!((left - one_case / rate).abs() <= 1e-9 * left, "{left}");
    // Measured wins over a calibration (which it then only spreads over schemes and sizes:
    // here all cases are alike, so the estimate is the same).
    cal.save(&cache).unwrap();
    let both = plan(&["--out", out.to_str().unwrap()]);
    assert_eq!(both["rate_source"], "finished cases");
    assert!(
        both["rate_detail"]
            .as_str()
            .unwrap()
            .ends_with("scaling this machine's calibration")
    );
    let left2 = both["cpu_seconds_left_estimate"].as_f64().unwrap();
    assert!((left2 - left).abs() <= 1e-9 * left, "{left2} vs {left}");
    // A given --rate wins.
    let given = plan(&["--out", out.to_str().unwrap(), "--rate", "1e6"]);
    assert_eq!(given["rate_source"], "given");
    assert!((given["cpu_seconds_left_estimate"].as_f64().unwrap() - one_case / 1e6).abs() < 1e-6);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The committed campaign tables made by the current case-id rule hold exactly the cases
/// their sweep expands to, so rerunning the sweep finds them by id (and a sweep file edited
/// away from its table fails here). Tables made before `stokeslet_walls` joined every case's
/// parameters (issue 34) carry the ids of that time and are not listed.
#[test]
fn committed_campaign_tables_hold_their_sweeps_cases() {
    use ibsweep::campaign::sweep::Sweep;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for stem in [
        "two_filaments",
        "two_filaments_no_bend_filter",
        "two_filaments_narrow",
        "orbit_classes",
        "orbit_classes_no_bend_filter",
        "orbit_classes_narrow",
        "membrane_sigma",
    ] {
        let sweep = root.join("sweeps").join(format!("{stem}.toml"));
        let mut want: Vec<String> = Sweep::load(&sweep)
            .unwrap()
            .expand()
            .unwrap()
            .iter()
            .map(|c| c.id())
            .collect();
        let table = read_parquet(&root.join(format!("results/campaigns/{stem}.parquet"))).unwrap();
        let mut have: Vec<String> = frame::text_values(&table, "case_id")
            .unwrap()
            .iter()
            .map(|s| s.to_string())
            .collect();
        want.sort();
        have.sort();
        assert_eq!(
            have, want,
            "results/campaigns/{stem}.parquet against sweeps/{stem}.toml"
        );
    }
}
