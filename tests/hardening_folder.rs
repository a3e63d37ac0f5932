//! Hardening of the campaign folder (issue 36, items 1, 2, 5, 6, 7, 10, 11), through the
//! built binary: a case killed inside its done-marker window (the `IBSWEEP_FAULT` test hook,
//! not timing luck) is recomputed, never trusted; a folder of another sweep is not replaced;
//! exit 0 means every case is done; `status` checks the merged summary; case ids from disk
//! never become paths; unwritable stdout/stderr are errors, not panics; a CFL violation
//! before the first step is retried at half dt. Tiny grids and short runs.

use ibsweep::output::frame::{read_parquet, write_parquet};
use polars::prelude::{DataFrame, IntoColumn, NamedFrom, PlSmallStr, Series};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The binary under test; `IBSWEEP_TEST_BIN` points the tests at another build (to show that
/// they fail on the code before the fixes).
fn bin() -> String {
    std::env::var("IBSWEEP_TEST_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_ibsweep").into())
}

/// Two 64×16 cases of 200 steps each.
const TINY: &str = "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\n\
kernel = \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \"implicit_cn\"\n\
dt = 2.0e-4\nt_end = 0.04\nsample_dt = 0.02\n[axes]\nKb = [0.1, 1.0]\n";

use crate::common;
use common::{arg as s, write_file as write};

fn tmp(name: &str) -> PathBuf {
    common::fresh_dir("hf", name)
}

/// Run the binary with `stdout`/`stderr` (piped when `None`), at most `limit`.
fn ibsweep_with(
    args: &[&str],
    env: &[(&str, &str)],
    io: Option<(Stdio, Stdio)>,
    limit: Duration,
) -> Output {
    let mut c = Command::new(bin());
    let (out, err) = io.unwrap_or((Stdio::piped(), Stdio::piped()));
    c.args(args)
        .stdout(out)
        .stderr(err)
        .env_remove("IBSWEEP_CHECKPOINT_SECONDS")
        .env_remove("IBSWEEP_FAULT");
    for (k, v) in env {
        c.env(k, v);
    }
    let mut child = c.spawn().unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > limit {
            let _ = child.kill();
            panic!("{}: still running after {limit:?}", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

fn ibsweep(args: &[&str], env: &[(&str, &str)]) -> Output {
    ibsweep_with(args, env, None, Duration::from_secs(180))
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn run_args<'a>(sweep: &'a Path, out: &'a Path) -> Vec<&'a str> {
    let mut v = vec![
        "run",
        s(sweep),
        "--out",
        s(out),
        "--jobs",
        "1",
        "--no-figures",
    ];
    v.extend(["--checkpoint-seconds", "0.01"]);
    v
}

fn case_ids(sweep: &Path) -> Vec<String> {
    let sw = ibsweep::campaign::sweep::Sweep::load(sweep).unwrap();
    let mut ids: Vec<String> = sw.expand().unwrap().iter().map(|c| c.id()).collect();
    ids.sort();
    ids
}

fn sorted(df: DataFrame) -> DataFrame {
    df.sort(["case_id"], Default::default()).unwrap()
}

fn f64_col(df: &DataFrame, name: &str) -> Vec<u64> {
    let c = df.column(name).unwrap().f64().unwrap();
    c.iter().map(|x| x.unwrap().to_bits()).collect()
}

fn temp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.contains(".tmp-"))
        .collect()
}

// ---- item 1: the done-marker window -------------------------------------------------------

/// `IBSWEEP_FAULT=abort_after:done_tmp` kills the runner after the first case's
/// `done.json.tmp-*` is written and before it is renamed. The case then has a summary and no
/// marker: it is not finished. Its summary is edited and its time series deleted; `status`
/// and `export` do not serve it, and the resumed run recomputes it, regenerates the series,
/// writes the marker, removes the leftovers and merges the recomputed (not the edited) value.
#[test]
fn a_kill_inside_the_done_marker_window_is_recomputed_never_trusted() {
    let dir = tmp("donewin");
    let sweep = write(&dir, "tiny.toml", TINY);
    let reference = dir.join("ref");
    let o = ibsweep(&run_args(&sweep, &reference), &[]);
    assert!(o.status.success(), "{}", text(&o));
    let want = sorted(read_parquet(&reference.join("summary.parquet")).unwrap());

    let out = dir.join("o");
    let o = ibsweep(
        &run_args(&sweep, &out),
        &[("IBSWEEP_FAULT", "abort_after:done_tmp")],
    );
    assert!(
        !o.status.success(),
        "the hook must stop the run\n{}",
        text(&o)
    );
    let killed: Vec<PathBuf> = case_ids(&sweep)
        .iter()
        .map(|id| out.join("cases").join(id))
        .filter(|d| d.join("summary.parquet").exists())
        .collect();
    assert_eq!(killed.len(), 1, "one case reached its done marker");
    let case = &killed[0];
    assert!(!case.join("done.json").exists());
    assert_eq!(temp_files(case).len(), 1, "{:?}", temp_files(case));
    assert!(temp_files(case)[0].starts_with("done.json.tmp-"));

    // edit a physics value of the unverified summary and delete its time series
    let p = case.join("summary.parquet");
    let mut df = read_parquet(&p).unwrap();
    let edited = Series::new(PlSmallStr::from_static("max_u"), vec![1234.5f64]);
    df.with_column(edited.into_column()).unwrap();
    write_parquet(&df, &p).unwrap();
    std::fs::remove_file(case.join("timeseries.parquet")).unwrap();

    let st = ibsweep(&["status", s(&out)], &[]);
    let t = text(&st);
    assert!(
        !t.contains("done      1"),
        "an unverified case is not done\n{t}"
    );
    assert!(t.contains("no done marker"), "{t}");
    let e = ibsweep(&["export", s(&out), "--out", s(&dir.join("e.csv"))], &[]);
    assert!(text(&e).contains("no finished case yet"), "{}", text(&e));

    // the unverified case is the only one with outputs: nothing is exported
    let ts = dir.join("ts.csv");
    let e = ibsweep(&["export", s(&out), "--timeseries", "--out", s(&ts)], &[]);
    assert!(text(&e).contains("no finished case yet"), "{}", text(&e));
    assert!(!ts.exists());

    let o = ibsweep(&run_args(&sweep, &out), &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(case.join("done.json").exists());
    assert!(
        case.join("timeseries.parquet").exists(),
        "series regenerated"
    );
    assert!(temp_files(case).is_empty(), "{:?}", temp_files(case));
    assert!(!case.join("checkpoints").exists());
    let got = sorted(read_parquet(&out.join("summary.parquet")).unwrap());
    assert_eq!(got.height(), 2);
    for col in ["max_u", "t_reached"] {
        assert_eq!(f64_col(&got, col), f64_col(&want, col), "{col}");
    }
}

/// A summary without `done.json` (an older ibsweep's folder, or a deleted marker) is
/// recomputed, not trusted.
#[test]
fn a_case_without_a_done_marker_is_recomputed() {
    let dir = tmp("legacy");
    let sweep = write(&dir, "tiny.toml", TINY);
    let out = dir.join("o");
    assert!(ibsweep(&run_args(&sweep, &out), &[]).status.success());
    let case = out.join("cases").join(&case_ids(&sweep)[0]);
    std::fs::remove_file(case.join("done.json")).unwrap();
    let o = ibsweep(&run_args(&sweep, &out), &[]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("1 already done, 1 finished now"), "{t}");
    assert!(case.join("done.json").exists());
}

// ---- item 2: another sweep into the same folder ------------------------------------------

#[test]
fn running_another_sweep_into_a_folder_is_refused_unless_forced() {
    let dir = tmp("other");
    let sweep = write(&dir, "tiny.toml", TINY);
    let out = dir.join("o");
    assert!(ibsweep(&run_args(&sweep, &out), &[]).status.success());
    let manifest = std::fs::read(out.join("manifest.json")).unwrap();
    let summary = std::fs::read(out.join("summary.parquet")).unwrap();
    let other = write(
        &dir,
        "other.toml",
        &TINY.replace("[axes]\nKb = [0.1, 1.0]\n", "[axes]\nKb = [0.5]\n"),
    );
    let o = ibsweep(&run_args(&other, &out), &[]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("`tiny`") && t.contains("`other`") && t.contains("--force"),
        "{t}"
    );
    assert_eq!(std::fs::read(out.join("manifest.json")).unwrap(), manifest);
    assert_eq!(std::fs::read(out.join("summary.parquet")).unwrap(), summary);
    let mut forced = run_args(&other, &out);
    forced.push("--force");
    let o = ibsweep(&forced, &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&std::fs::read(out.join("manifest.json")).unwrap())
            .contains("\"other\"")
    );
}

// ---- item 5: exit 0 only when every case is done -----------------------------------------

/// Holds the flock of a case folder, as a runner elsewhere would.
struct HeldLock(#[allow(dead_code)] std::fs::File);

fn hold_lock(dir: &Path) -> HeldLock {
    use std::os::unix::io::AsRawFd;
    std::fs::create_dir_all(dir).unwrap();
    let f = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(dir.join("lock"))
        .unwrap();
    // SAFETY: flock on a descriptor we own
    assert_eq!(
        unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) },
        0
    );
    HeldLock(f)
}

#[test]
fn a_case_running_elsewhere_gives_its_own_exit_code_and_the_counts_add_up() {
    let dir = tmp("elsewhere");
    let sweep = write(&dir, "tiny.toml", TINY);
    let out = dir.join("o");
    let ids = case_ids(&sweep);
    let held = hold_lock(&out.join("cases").join(&ids[0]));
    let o = ibsweep(&run_args(&sweep, &out), &[]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(5), "{t}");
    assert!(
        t.contains(
            "2 cases: 0 already done, 1 finished now, 0 unstable, 0 failed, 1 running \
             elsewhere, 0 not run"
        ),
        "{t}"
    );
    drop(held);
    let o = ibsweep(&run_args(&sweep, &out), &[]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(t.contains("2 cases: 1 already done, 1 finished now"), "{t}");
    let help = ibsweep(&["run", "--help"], &[]);
    assert!(text(&help).contains("5 cases still running in another process"));
}

// ---- item 6: status checks the merged summary --------------------------------------------

#[test]
fn status_reports_a_missing_truncated_or_garbage_summary() {
    let dir = tmp("summary");
    let sweep = write(&dir, "tiny.toml", TINY);
    let out = dir.join("o");
    assert!(ibsweep(&run_args(&sweep, &out), &[]).status.success());
    let p = out.join("summary.parquet");
    let good = std::fs::read(&p).unwrap();
    let st = text(&ibsweep(&["status", s(&out)], &[]));
    assert!(
        !st.contains("summary "),
        "a good summary is not a problem\n{st}"
    );
    let damage: [(&str, Option<Vec<u8>>); 3] = [
        ("missing", None),
        ("unreadable", Some(good[..good.len() / 2].to_vec())),
        ("unreadable", Some(b"not a parquet file at all".to_vec())),
    ];
    for (word, bytes) in damage {
        match bytes {
            None => std::fs::remove_file(&p).unwrap(),
            Some(b) => std::fs::write(&p, b).unwrap(),
        }
        let o = ibsweep(&["status", s(&out)], &[]);
        let t = text(&o);
        assert!(
            t.contains("summary.parquet") && t.contains(word),
            "{word}\n{t}"
        );
        let j = ibsweep(&["status", s(&out), "--format", "json"], &[]);
        let v: serde_json::Value = serde_json::from_slice(&j.stdout).unwrap();
        assert!(v["summary_problem"].as_str().unwrap().contains(word), "{v}");
    }
}

// ---- item 7: case ids from disk ----------------------------------------------------------

#[test]
fn malformed_case_ids_in_the_manifest_are_refused_and_never_become_paths() {
    let dir = tmp("ids");
    let sweep = write(&dir, "tiny.toml", TINY);
    let out = dir.join("camp").join("o");
    std::fs::create_dir_all(&out).unwrap();
    assert!(ibsweep(&run_args(&sweep, &out), &[]).status.success());
    let path = out.join("manifest.json");
    let good = std::fs::read_to_string(&path).unwrap();
    let id = case_ids(&sweep)[0].clone();
    let absolute = dir.join("abs");
    for bad in ["../../x", s(&absolute), "ABCDEF0123456789", "0123"] {
        std::fs::write(&path, good.replace(&id, bad)).unwrap();
        for cmd in [
            vec!["status", s(&out)],
            vec!["merge", s(&out)],
            vec!["export", s(&out), "--out", "/dev/null.csv"],
        ] {
            let o = ibsweep(&cmd, &[]);
            let t = text(&o);
            assert_eq!(o.status.code(), Some(2), "{cmd:?} {bad}\n{t}");
            assert!(
                t.contains("not 16 lowercase hex digits") && t.contains(bad),
                "{t}"
            );
        }
        let report = dir.join("r.html");
        let o = ibsweep(&["report", s(&out), "--out", s(&report)], &[]);
        assert_eq!(o.status.code(), Some(2), "report {bad}\n{}", text(&o));
    }
    // no lock file (or folder) was made where the ids point
    assert!(!dir.join("camp").join("x").exists() && !absolute.exists());
}

// ---- item 10: unwritable stdout and stderr -----------------------------------------------

fn dev_full() -> Stdio {
    Stdio::from(
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap(),
    )
}

#[test]
fn unwritable_stdout_is_an_error_and_an_unwritable_log_does_not_stop_a_campaign() {
    let dir = tmp("full");
    let sweep = write(&dir, "tiny.toml", TINY);
    let out = dir.join("o");
    let args = run_args(&sweep, &out);
    let o = ibsweep_with(
        &args,
        &[],
        Some((dev_full(), dev_full())),
        Duration::from_secs(180),
    );
    assert_eq!(o.status.code(), Some(0), "the campaign runs with no log");
    assert!(out.join("summary.parquet").exists());
    let o = ibsweep_with(
        &["status", s(&out)],
        &[],
        Some((dev_full(), Stdio::piped())),
        Duration::from_secs(30),
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("writing to stdout") && !t.contains("panicked"),
        "{t}"
    );
    let o = ibsweep_with(
        &["status", s(&out)],
        &[],
        Some((dev_full(), dev_full())),
        Duration::from_secs(30),
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "no panic when neither can be written"
    );
}

// ---- item 11: a CFL violation before the first step --------------------------------------

/// An explicit tethered filament at dt = 0.05 (64×16) breaks the CFL bound as built (1.195 >
/// 0.8 at step 0). Like an instability during the run, that is retried at half dt: the case
/// ends as unstable after its retry (exit 3, with a summary row), not failed (exit 4).
#[test]
fn a_cfl_violation_before_the_first_step_is_retried_at_half_dt() {
    let dir = tmp("cfl0");
    let sweep = write(
        &dir,
        "cfl.toml",
        "scene = \"tethered_filament\"\n[params]\nnx = 64\nny = 16\nscheme = \"explicit\"\n\
         dt = 0.05\nt_end = 0.2\nsample_dt = 0.1\n",
    );
    let out = dir.join("o");
    let mut args = run_args(&sweep, &out);
    args.extend(["--max-retries", "1"]);
    let o = ibsweep(&args, &[]);
    let t = text(&o);
    assert!(
        t.contains("at step 0") && t.contains("retrying with dt = 2.5e-2"),
        "{t}"
    );
    assert_eq!(o.status.code(), Some(3), "{t}");
    let case = out.join("cases").join(&case_ids(&sweep)[0]);
    let retry: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(case.join("retry.json")).unwrap()).unwrap();
    assert_eq!(retry["retries"], 1, "{retry}");
    let first = retry["history"][0]["failure"].as_str().unwrap();
    assert!(first.contains("CFL") && first.contains("step 0"), "{retry}");
    assert!(case.join("done.json").exists() && !case.join("failed.json").exists());
}
