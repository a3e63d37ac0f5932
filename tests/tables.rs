//! Tables a user can trust, through the built binary: one schema and real nulls whatever
//! failed, requested against used dt, exit codes, time series joinable by `case_id`,
//! provenance and stale folders, `status` on running work, `run --set` and `case --from`.
//! Files are read back as polars DataFrames (with polars' own reader, not ibsweep's), so a NaN
//! written where a null belongs, or a column typed by its values, is seen as a reader sees it.

use ibsweep::output::{Value, frame, read_parquet};
use polars::prelude::{DataFrame, DataType, ParquetReader, SerReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ibsweep-tables-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn ibsweep(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .env_remove("IBSWEEP_CHECKPOINT_SECONDS")
        .output()
        .unwrap()
}

fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn run(sweep: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut a = vec![
        "run",
        s(sweep),
        "--out",
        s(out),
        "--jobs",
        "1",
        "--no-figures",
    ];
    a.extend_from_slice(extra);
    ibsweep(&a)
}

/// Two stable cases of the two-filament scene (tiny grid, short run).
const STABLE: &str = "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\n\
                      kernel = \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\n\
                      scheme = \"implicit_cn\"\n\
dt = 2.0e-4\nt_end = 0.04\nsample_dt = 0.01\n[axes]\nKb = [0.1, 1.0]\n";

/// Explicit forces with Ks = 50000 at dt = 5e-4: unstable at step 36 (t = 0.018).
const UNSTABLE: &str = "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\n\
                        kernel = \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\n\
scheme = \"explicit\"\nKs = 50000.0\nKb = 1.0\ndt = 5.0e-4\nt_end = 0.04\nsample_dt = 0.01\n";

/// The file as polars reads it.
fn frame(path: &Path) -> DataFrame {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    ParquetReader::new(f)
        .finish()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// (name, dtype) of every column, as polars sees the file.
fn schema_of(path: &Path) -> Vec<(String, DataType)> {
    frame(path)
        .columns()
        .iter()
        .map(|c| (c.name().to_string(), c.dtype().clone()))
        .collect()
}

/// Nulls and NaNs in column `name`, over the whole file.
fn nulls_and_nans(path: &Path, name: &str) -> (usize, usize) {
    let df = frame(path);
    let c = df
        .column(name)
        .unwrap_or_else(|_| panic!("no column {name}"));
    let nans = match c.dtype() {
        DataType::Float64 => c
            .f64()
            .unwrap()
            .iter()
            .flatten()
            .filter(|x| x.is_nan())
            .count(),
        _ => 0,
    };
    (c.null_count(), nans)
}

fn rows(path: &Path) -> usize {
    frame(path).height()
}

fn case_folders(out: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(out.join("cases"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

// ---- one schema, nulls, dt against dt_used, exit codes, failure reasons ----------------

#[test]
fn a_campaign_with_an_unstable_case_has_the_schema_of_one_without_and_real_nulls() {
    let dir = tmp("schema");
    let stable = write(&dir, "stable.toml", STABLE);
    let unstable = write(&dir, "unstable.toml", UNSTABLE);
    let (a, b) = (dir.join("a"), dir.join("b"));
    let o = run(&stable, &a, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // the unstable case, not retried: `run` says so with exit 3
    let o = run(&unstable, &b, &["--max-retries", "0"]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(text(&o).contains("unstable"), "{}", text(&o));
    // running the finished campaign again gives the same code; --allow-failures gives 0
    let again = run(&unstable, &b, &["--max-retries", "0"]);
    assert_eq!(again.status.code(), Some(3), "{}", text(&again));
    let allowed = run(&unstable, &b, &["--max-retries", "0", "--allow-failures"]);
    assert_eq!(allowed.status.code(), Some(0), "{}", text(&allowed));

    let (pa, pb) = (a.join("summary.parquet"), b.join("summary.parquet"));
    let (sa, sb) = (schema_of(&pa), schema_of(&pb));
    assert_eq!(sa, sb, "the two campaigns' summaries differ in schema");
    let failure = sa
        .iter()
        .find(|c| c.0 == "failure")
        .expect("failure column");
    assert_eq!(failure.1, DataType::String);
    // missing is null, never NaN, in every float column of both files
    for (name, ty) in &sa {
        if *ty == DataType::Float64 {
            assert_eq!(
                nulls_and_nans(&pa, name).1,
                0,
                "NaN in {name} of {}",
                pa.display()
            );
            assert_eq!(
                nulls_and_nans(&pb, name).1,
                0,
                "NaN in {name} of {}",
                pb.display()
            );
        }
    }
    assert_eq!(
        nulls_and_nans(&pa, "failure").0,
        2,
        "no failure in the stable campaign"
    );
    assert_eq!(nulls_and_nans(&pb, "failure").0, 0);
    // physics of the case that stopped at t = 0.018 are null, typed as in a finished case
    for col in [
        "f1_orbit_class",
        "f1_min_d_ee",
        "f1_tumbling_half_turns",
        "final_separation",
        "max_u",
    ] {
        assert_eq!(nulls_and_nans(&pb, col).0, 1, "{col} of the unstable case");
        assert_eq!(nulls_and_nans(&pa, col).0, 0, "{col} of the finished cases");
    }
    // the two campaigns stack in polars as they are (no alignment: one schema), and the
    // failed case's physics are real nulls that a mean skips
    let both = frame(&pa).vstack(&frame(&pb)).expect("one schema");
    assert_eq!(both.height(), 3);
    for col in ["f1_min_d_ee", "max_u"] {
        let c = both.column(col).unwrap().as_materialized_series();
        assert_eq!(c.null_count(), 1, "{col}");
        let mean = c.mean().expect("a mean over the non-null rows");
        assert!(mean.is_finite(), "{col}: mean {mean}");
    }
    let status = both.column("status").unwrap();
    let status: Vec<Option<&str>> = status.str().unwrap().iter().collect();
    assert_eq!(status, vec![Some("done"), Some("done"), Some("unstable")]);
    // `export` of each, stacked by ibsweep's own polars reader, has the same dtypes again
    for (campaign, name) in [(&a, "a.parquet"), (&b, "b.parquet")] {
        let o = ibsweep(&["export", s(campaign), "--out", s(&dir.join(name))]);
        assert!(o.status.success(), "{}", text(&o));
        assert_eq!(
            schema_of(&dir.join(name)),
            sa,
            "export of {}",
            campaign.display()
        );
    }
    // --filter on the export keeps the rows that pass, by column type
    let kept = dir.join("kept.csv");
    let o = ibsweep(&[
        "export",
        s(&a),
        "--out",
        s(&kept),
        "--filter",
        "Kb>0.5",
        "--filter",
        "status=done",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("kept 1 of 2 rows"), "{}", text(&o));
    let csv = std::fs::read_to_string(&kept).unwrap();
    assert_eq!(csv.lines().count(), 2, "{csv}");
    let o = ibsweep(&["export", s(&a), "--out", s(&kept), "--filter", "nope=1"]);
    assert!(!o.status.success());
    assert!(text(&o).contains("`nope`"), "{}", text(&o));

    let tb = read_parquet(&pb).unwrap();
    assert_eq!(frame::text_values(&tb, "status").unwrap()[0], "unstable");
    assert!(frame::f64_values(&tb, "t_reached").unwrap()[0] < 0.04);
    assert_eq!(frame::value(&tb, "dt", 0).unwrap(), Value::F64(5e-4));
    assert_eq!(frame::value(&tb, "dt_used", 0).unwrap(), Value::F64(5e-4));

    // status gives the reason, in text and in JSON
    let st = ibsweep(&["status", s(&b), "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    let f = &v["failures"][0];
    assert_eq!(f["state"], "unstable");
    assert!(
        f["reason"].as_str().unwrap().contains("length error"),
        "{v}"
    );
    let st = ibsweep(&["status", s(&b)]);
    assert!(
        text(&st).contains("unstable") && text(&st).contains("length error"),
        "{}",
        text(&st)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_retried_case_reports_the_requested_dt_and_the_dt_it_ran_at() {
    let dir = tmp("dt");
    let sweep = write(&dir, "retry.toml", UNSTABLE);
    let out = dir.join("out");
    let o = run(&sweep, &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let t = read_parquet(&out.join("summary.parquet")).unwrap();
    assert_eq!(frame::text_values(&t, "status").unwrap()[0], "done");
    assert_eq!(frame::value(&t, "retries", 0).unwrap(), Value::I64(1));
    assert_eq!(frame::value(&t, "dt", 0).unwrap(), Value::F64(5e-4));
    assert_eq!(frame::value(&t, "dt_used", 0).unwrap(), Value::F64(2.5e-4));
    // the id is the requested case's
    let spec_id = case_folders(&out);
    assert_eq!(frame::text_values(&t, "case_id").unwrap()[0], spec_id[0]);
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- time series -------------------------------------------------------------------------

#[test]
fn every_time_series_carries_its_case_id_and_export_stacks_them() {
    let dir = tmp("series");
    let sweep = write(&dir, "stable.toml", STABLE);
    let out = dir.join("out");
    assert!(run(&sweep, &out, &[]).status.success());
    let mut total = 0;
    for id in case_folders(&out) {
        let p = out.join("cases").join(&id).join("timeseries.parquet");
        let t = read_parquet(&p).unwrap();
        assert_eq!(frame::column_names(&t)[0], "case_id");
        assert!(
            frame::text_values(&t, "case_id")
                .unwrap()
                .iter()
                .all(|c| *c == id)
        );
        assert_eq!(nulls_and_nans(&p, "case_id").0, 0);
        total += t.height();
    }
    assert!(total > 2);
    let long = dir.join("all.parquet");
    let o = ibsweep(&["export", s(&out), "--timeseries", "--out", s(&long)]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(rows(&long), total);
    let t = read_parquet(&long).unwrap();
    let ids = frame::text_values(&t, "case_id").unwrap();
    let ids: std::collections::BTreeSet<&String> = ids.iter().collect();
    assert_eq!(ids.len(), 2);
    // each case's rows equal its own file, value for value
    for id in case_folders(&out) {
        let own = read_parquet(&out.join("cases").join(&id).join("timeseries.parquet")).unwrap();
        let first = frame::text_values(&t, "case_id")
            .unwrap()
            .iter()
            .position(|c| *c == id)
            .unwrap();
        for name in &frame::column_names(&own) {
            for r in 0..own.height() {
                let (x, y) = (
                    frame::value(&own, name, r).unwrap(),
                    frame::value(&t, name, first + r).unwrap(),
                );
                let same = match (&x, &y) {
                    (Value::F64(p), Value::F64(q)) => p.to_bits() == q.to_bits(),
                    _ => x == y,
                };
                assert!(same, "{id} {name} row {r}: {x:?} vs {y:?}");
            }
        }
    }
    let csv = dir.join("all.csv");
    assert!(
        ibsweep(&["export", s(&out), "--timeseries", "--out", s(&csv)])
            .status
            .success()
    );
    let lines = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(lines, total + 1);
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- provenance --------------------------------------------------------------------------

/// Rewrite a case's `case.json` as if another build of ibsweep had made the case.
fn mark_made_by_other_code(case_json: &Path) {
    let mut c = json(case_json);
    c["code_hash"] = "src:0123456789abcdef".into();
    std::fs::write(case_json, c.to_string()).unwrap();
}

#[test]
fn provenance_is_recorded_and_results_of_other_code_are_recomputed_unless_reused() {
    let dir = tmp("stale");
    let sweep = write(&dir, "one.toml", &STABLE.replace("[0.1, 1.0]", "[0.1]"));
    let out = dir.join("out");
    assert!(run(&sweep, &out, &[]).status.success());
    let m = json(&out.join("manifest.json"));
    let id = case_folders(&out)[0].clone();
    let case_json = out.join("cases").join(&id).join("case.json");
    let c = json(&case_json);
    for v in [&m, &c] {
        assert!(v["git_commit"].is_string(), "{v}");
        assert!(
            v["git_dirty"].is_boolean() || v["git_dirty"].is_null(),
            "{v}"
        );
        let h = v["code_hash"].as_str().unwrap();
        assert!(h.starts_with("src:") && h.len() == 20, "{h}");
    }
    assert_eq!(m["code_hash"], c["code_hash"]);
    let summary = read_parquet(&out.join("summary.parquet")).unwrap();
    assert_eq!(
        frame::text_values(&summary, "source_hash").unwrap()[0],
        c["code_hash"].as_str().unwrap()
    );
    let finished = |out: &Path| -> f64 {
        let t = read_parquet(&out.join("summary.parquet")).unwrap();
        frame::f64_values(&t, "finished_unix").unwrap()[0]
    };
    let first = finished(&out);

    // the same code: nothing recomputed, no warning
    let o = run(&sweep, &out, &[]);
    assert!(!text(&o).contains("other code"), "{}", text(&o));
    assert_eq!(finished(&out), first);

    // pretend another build made the folder
    let mark_other = || mark_made_by_other_code(&case_json);
    mark_other();
    let o = run(&sweep, &out, &["--reuse-stale"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("made by other code") && text(&o).contains("kept"),
        "{}",
        text(&o)
    );
    assert!(text(&o).contains("1 already done"), "{}", text(&o));
    assert_eq!(finished(&out), first, "--reuse-stale recomputed the case");

    mark_other();
    let o = run(&sweep, &out, &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("made by other code") && text(&o).contains("recomputed"),
        "{}",
        text(&o)
    );
    assert!(text(&o).contains("1 finished now"), "{}", text(&o));
    assert!(finished(&out) > first, "the stale case was reused");
    assert_eq!(json(&case_json)["code_hash"], m["code_hash"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run that is to recompute the results of other code and is stopped part-way loses only
/// the case it had started: the others keep their old results (and stay out of the merged
/// summary, which holds this code's results only) until a run reaches them.
#[test]
fn a_stopped_recompute_keeps_the_old_results_it_did_not_reach() {
    let dir = tmp("stale_stop");
    // two cases of ≈ 1 s each at 64×16 (5000 steps)
    let sweep = write(
        &dir,
        "two.toml",
        &STABLE.replace("t_end = 0.04", "t_end = 1.0"),
    );
    let out = dir.join("out");
    assert!(run(&sweep, &out, &[]).status.success());
    let ids = case_folders(&out);
    assert_eq!(ids.len(), 2);
    let done = |id: &str| out.join("cases").join(id).join("done.json").exists();
    for id in &ids {
        mark_made_by_other_code(&out.join("cases").join(id).join("case.json"));
    }
    let child = spawn_run(&sweep, &out, &["--jobs", "1"]);
    // stop while the first case is being recomputed (its old result already cleared)
    wait_for("the first case started", Duration::from_secs(60), || {
        ids.iter().any(|id| !done(id))
    });
    // SAFETY: signalling a child process we started
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    let kept: Vec<&String> = ids.iter().filter(|id| done(id)).collect();
    assert_eq!(
        kept.len(),
        1,
        "the case the run never started lost its result"
    );
    assert!(
        out.join("cases")
            .join(kept[0])
            .join("summary.parquet")
            .exists(),
        "{}",
        kept[0]
    );
    // status counts it apart, as work left
    let st = ibsweep(&["status", s(&out), "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v["counts"]["other_code"], 1, "{v}");
    assert!(v["counts"]["done"].is_null(), "{v}");
    let st = ibsweep(&["status", s(&out)]);
    assert!(text(&st).contains("another build"), "{}", text(&st));
    // the old result is not merged as if it were this code's
    assert!(
        !out.join("summary.parquet").exists()
            || read_parquet(&out.join("summary.parquet")).unwrap().height() == 0,
        "{}",
        text(&o)
    );
    // --reuse-stale takes it as it is; the stopped one resumes
    let o = run(&sweep, &out, &["--reuse-stale"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("1 already done"), "{}", text(&o));
    assert_eq!(
        read_parquet(&out.join("summary.parquet")).unwrap().height(),
        2
    );
    // a summary that holds the kept (other code's) result is not out of date
    let st = ibsweep(&["status", s(&out), "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert!(v["summary_problem"].is_null(), "{v}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- status on running work, progress lines, no empty summary ---------------------------

fn wait_for(what: &str, limit: Duration, mut f: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !f() {
        assert!(t0.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn spawn_run(sweep: &Path, out: &Path, extra: &[&str]) -> Child {
    Command::new(BIN)
        .args([
            "run",
            s(sweep),
            "--out",
            s(out),
            "--no-figures",
            "--checkpoint-seconds",
            "0.05",
        ])
        .args(extra)
        .env_remove("IBSWEEP_CHECKPOINT_SECONDS")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn checkpoint_of(out: &Path, id: &str) -> bool {
    std::fs::read_dir(out.join("cases").join(id).join("checkpoints"))
        .into_iter()
        .flatten()
        .flatten()
        .any(|e| e.path().extension().is_some_and(|x| x == "bin"))
}

#[test]
fn status_sees_a_running_case_from_its_checkpoint_and_estimates_wall_time() {
    let dir = tmp("status");
    // a short case and a long one, run together; the short one gives the speed
    let sweep = write(
        &dir,
        "two.toml",
        "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\nkernel = \"peskin\"\n\
         kernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \"implicit_cn\"\ndt = 2.0e-4\n\
         sample_dt = 0.01\n[axes]\nt_end = [0.04, 400.0]\n",
    );
    let out = dir.join("out");
    let mut child = spawn_run(&sweep, &out, &["--jobs", "2", "--progress-seconds", "0.2"]);
    let mut long_id = String::new();
    wait_for(
        "the short case to finish and the long one to checkpoint",
        Duration::from_secs(120),
        || {
            let Ok(m) = std::fs::read_to_string(out.join("manifest.json")) else {
                return false;
            };
            let m: serde_json::Value = serde_json::from_str(&m).unwrap();
            let done = m["cases"].as_array().unwrap().iter().find_map(|c| {
                let id = c["case_id"].as_str().unwrap();
                out.join("cases")
                    .join(id)
                    .join("done.json")
                    .exists()
                    .then_some(id.to_string())
            });
            let running = m["cases"].as_array().unwrap().iter().find_map(|c| {
                let id = c["case_id"].as_str().unwrap();
                (Some(id) != done.as_deref() && checkpoint_of(&out, id)).then(|| id.to_string())
            });
            match (done, running) {
                (Some(_), Some(r)) => {
                    long_id = r;
                    true
                }
                _ => false,
            }
        },
    );
    // let a progress line or two be due
    std::thread::sleep(Duration::from_millis(500));
    let st = ibsweep(&["status", s(&out), "--format", "json", "--jobs", "1"]);
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v["counts"]["running"], 1, "{v}");
    assert_eq!(v["counts"]["done"], 1, "{v}");
    let p = &v["in_progress"][0];
    assert_eq!(p["case_id"], long_id.as_str());
    assert_eq!(p["state"], "running");
    assert!(p["step"].as_u64().unwrap() > 0, "{v}");
    let (t, pct) = (p["t"].as_f64().unwrap(), p["percent"].as_f64().unwrap());
    assert!(t > 0.0 && (pct - 100.0 * t / 400.0).abs() < 1e-9, "{v}");
    let wall = v["wall_seconds_left_estimate"]
        .as_f64()
        .expect("an estimate");
    assert!(wall > 0.0, "{v}");
    // with one job per case the estimate is the longest case's remaining time, below the sum
    let two = ibsweep(&["status", s(&out), "--format", "json", "--jobs", "2"]);
    let v2: serde_json::Value = serde_json::from_slice(&two.stdout).unwrap();
    assert!(
        v2["wall_seconds_left_estimate"].as_f64().unwrap() <= wall,
        "{v2}"
    );
    let st = ibsweep(&["status", s(&out), "--jobs", "1"]);
    assert!(
        text(&st).contains(&format!("running {long_id}: step"))
            && text(&st).contains("wall time left with 1 jobs"),
        "{}",
        text(&st)
    );

    // killed: the case is partial, still with its step
    child.kill().unwrap();
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        err.contains("progress: "),
        "no progress line on a pipe:\n{err}"
    );
    let st = ibsweep(&["status", s(&out), "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v["counts"]["partial"], 1, "{v}");
    assert_eq!(v["in_progress"][0]["state"], "partial");
    assert!(v["in_progress"][0]["step"].as_u64().unwrap() > 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_interrupted_run_with_nothing_finished_writes_no_summary() {
    let dir = tmp("empty");
    let sweep = write(
        &dir,
        "long.toml",
        "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\nkernel = \"peskin\"\n\
         kernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \"implicit_cn\"\ndt = 2.0e-4\n\
         t_end = 400.0\nsample_dt = 0.01\n",
    );
    let out = dir.join("out");
    let child = spawn_run(&sweep, &out, &["--jobs", "1"]);
    wait_for("a checkpoint", Duration::from_secs(60), || {
        std::fs::read_dir(out.join("cases"))
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| checkpoint_of(&out, &e.file_name().into_string().unwrap()))
    });
    // SAFETY: signalling a child process we started
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert!(text(&o).contains("no case has finished"), "{}", text(&o));
    assert!(
        !out.join("summary.parquet").exists(),
        "an empty summary was written"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- overrides and reruns ----------------------------------------------------------------

#[test]
fn run_set_overrides_every_case_and_changes_the_ids() {
    let dir = tmp("set");
    let sweep = write(&dir, "stable.toml", STABLE);
    let (a, b) = (dir.join("a"), dir.join("b"));
    let plain = ibsweep(&["plan", s(&sweep), "--format", "json"]);
    assert!(plain.status.success(), "{}", text(&plain));
    let o = run(&sweep, &a, &["--set", "L=0.25"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(run(&sweep, &b, &[]).status.success());
    let (ia, ib) = (case_folders(&a), case_folders(&b));
    assert_eq!(ia.len(), 2);
    assert!(ia.iter().all(|i| !ib.contains(i)), "{ia:?} vs {ib:?}");
    let t = read_parquet(&a.join("summary.parquet")).unwrap();
    assert!(
        frame::f64_values(&t, "L")
            .unwrap()
            .iter()
            .all(|&l| l == 0.25)
    );
    // the axis values are kept
    let mut kb = frame::f64_values(&t, "Kb").unwrap().to_vec();
    kb.sort_by(f64::total_cmp);
    assert_eq!(kb, vec![0.1, 1.0]);
    // an axis, an unknown key and a bad value are refused, naming the key
    for (set, word) in [("Kb=3", "Kb"), ("nope=1", "nope"), ("nx=big", "nx")] {
        let o = run(&sweep, &dir.join("bad"), &["--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", text(&o));
        assert!(text(&o).contains(word), "{set}: {}", text(&o));
    }
    assert!(!dir.join("bad").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

fn assert_same_physics(a: &DataFrame, b: &DataFrame) {
    let volatile = [
        "wall_seconds",
        "cell_steps_per_second",
        "resumed_from_step",
        "checkpoints_written",
        "checkpoint_seconds",
        "finished_unix",
    ];
    for name in &frame::column_names(a) {
        if volatile.contains(&name.as_str()) || b.column(name).is_err() {
            continue;
        }
        let (x, y) = (
            frame::value(a, name, 0).unwrap(),
            frame::value(b, name, 0).unwrap(),
        );
        let same = match (&x, &y) {
            (Value::F64(p), Value::F64(q)) => {
                p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan())
            }
            _ => x == y,
        };
        assert!(same, "{name}: {x:?} vs {y:?}");
    }
}

#[test]
fn case_from_a_campaign_folder_reruns_the_case_exactly_with_its_id() {
    let dir = tmp("from");
    let sweep = write(&dir, "stable.toml", STABLE);
    let out = dir.join("out");
    assert!(run(&sweep, &out, &[]).status.success());
    let id = case_folders(&out)[1].clone();
    let case_dir = out.join("cases").join(&id);
    let again = dir.join("again");
    let o = ibsweep(&[
        "case",
        "--from",
        s(&case_dir),
        "--out",
        s(&again),
        "--fields",
        "vtk",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (orig, rerun) = (
        read_parquet(&case_dir.join("summary.parquet")).unwrap(),
        read_parquet(&again.join("summary.parquet")).unwrap(),
    );
    assert_eq!(frame::text_values(&rerun, "case_id").unwrap()[0], id);
    assert_same_physics(&orig, &rerun);
    assert!(again.join("fields").join("fields.pvd").exists());
    assert_eq!(json(&again.join("case.json"))["case_id"], id.as_str());
    // the case.json path itself works as the positional argument (it used to be read as TOML)
    let third = dir.join("third");
    let o = ibsweep(&["case", s(&case_dir.join("case.json")), "--out", s(&third)]);
    assert!(o.status.success(), "{}", text(&o));
    assert_same_physics(
        &orig,
        &read_parquet(&third.join("summary.parquet")).unwrap(),
    );
    // --set on top changes the id
    let fourth = dir.join("fourth");
    let o = ibsweep(&[
        "case",
        "--from",
        s(&case_dir),
        "--set",
        "L=0.25",
        "--out",
        s(&fourth),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_ne!(
        frame::text_values(
            &read_parquet(&fourth.join("summary.parquet")).unwrap(),
            "case_id"
        )
        .unwrap()[0],
        id
    );
    // a folder without case.json is refused with its path
    let o = ibsweep(&["case", "--from", s(&dir), "--out", s(&dir.join("x"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("case.json"), "{}", text(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
