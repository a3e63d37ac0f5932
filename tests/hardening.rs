//! Hardening (issue 16), through the built binary as a user meets it: repeated sweep keys,
//! retried cases, bad numeric options, memory, huge or degenerate sweeps, damaged outputs and
//! the wording of errors. Each test uses tiny grids and short runs.

use ibsweep::output::{Value, frame, read_parquet};
use polars::prelude::DataFrame;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

fn tmp(name: &str) -> PathBuf {
    crate::common::fresh_dir("hard", name)
}

/// Wait for `child` at most `limit`; kill it and panic past that (a check that is missing
/// would otherwise start a long run).
fn wait_output(mut child: Child, limit: Duration, what: &str) -> Output {
    let t0 = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "{what}: still running after {limit:?}\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn ibsweep(args: &[&str], env: &[(&str, &str)], limit: Duration) -> Output {
    let mut c = Command::new(BIN);
    c.args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .env_remove("IBSWEEP_CHECKPOINT_SECONDS");
    for (k, v) in env {
        c.env(k, v);
    }
    wait_output(c.spawn().unwrap(), limit, &args.join(" "))
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Exit code 2 with an error message (never a panic's 101).
fn assert_refused(o: &Output, what: &str) -> String {
    let t = text(o);
    assert_eq!(o.status.code(), Some(2), "{what}: exit {:?}\n{t}", o.status);
    assert!(t.contains("error"), "{what}: no message\n{t}");
    assert!(!t.contains("panicked"), "{what}: panic\n{t}");
    t
}

fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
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
    assert_eq!(
        frame::column_names(a),
        frame::column_names(b),
        "{what}: columns"
    );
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
                (Value::F64(p), Value::F64(q)) => p.to_bits() == q.to_bits(),
                _ => x == y,
            };
            assert!(same, "{what}: column {name} row {r}: {x:?} vs {y:?}");
        }
    }
}

fn case_folders(out: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(out.join("cases"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

const TINY: &str = "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\nkernel \
    = \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \"implicit_cn\"\ndt = \
        2.0e-4\nt_end = 0.04\nsample_dt = 0.02\n";

// ---- item 1: repeated keys and values ----------------------------------------------------

#[test]
fn repeated_sweep_values_and_keys_are_refused_with_key_and_line() {
    let dir = tmp("dup");
    let cases = [
        // (sweep text after the scene line, key, line named, phrase)
        (
            "[axes]\nL = [0.2, 0.2]\n",
            "L",
            "line 3",
            "values 1 and 2 are the same",
        ),
        // 0.2 and 2e-1 are one value
        ("[axes]\nL = [0.2, 2e-1]\n", "L", "line 3", "the same"),
        (
            "[axes]\nL = [0.2, 0.3]\n[zip.g]\nL = [0.2, 0.3]\nKb = [1, 2]\n",
            "L",
            "line 5",
            "already set in [axes] at line 3",
        ),
        (
            "[params]\nKb = 1.0\n[axes]\nKb = [0.1, 1.0]\n",
            "Kb",
            "line 5",
            "already set in [params] at line 3",
        ),
        (
            "[zip.a]\nL = [0.2]\n[zip.b]\nL = [0.3]\n",
            "L",
            "line 5",
            "already set in [zip.a]",
        ),
        (
            "[zip.g]\nL = [0.2, 0.3, 0.2]\nKb = [1, 2, 1]\n",
            "g",
            "line 2",
            "values 1 and 3 are the same (Kb=1, L=0.2)",
        ),
    ];
    for (k, (body, key, line, phrase)) in cases.iter().enumerate() {
        let sweep = write(
            &dir,
            &format!("s{k}.toml"),
            &format!("scene = \"two_filaments_shear\"\n{body}"),
        );
        let t = assert_refused(
            &ibsweep(&["plan", s(&sweep)], &[], Duration::from_secs(30)),
            body,
        );
        assert!(
            t.contains(&format!("{line}, column 1: {key}`")),
            "{body}: {t}"
        );
        assert!(t.contains(phrase), "{body}: {t}");
    }
    // repeats within a zip column are fine when the tuples differ (WL = [1, 1])
    let ok = write(
        &dir,
        "ok.toml",
        "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\nkernel = \
            \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \
                \"implicit_cn\"\n[zip.g]\nL = [0.2, 0.3]\nKb = [1, 1]\n",
    );
    let o = ibsweep(&["plan", s(&ok)], &[], Duration::from_secs(30));
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains(": 2 cases"), "{}", text(&o));
}

// ---- item 2: retried cases ---------------------------------------------------------------

/// Explicit forces with Ks = 50000: unstable at dt = 5e-4 (length error at step 36), stable
/// at 2.5e-4, so the case is retried once.
fn retry_sweep(dir: &Path, t_end: f64) -> PathBuf {
    write(
        dir,
        "retry.toml",
        &format!(
            "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\n\
             kernel = \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \"explicit\"\n\
             Ks = 50000.0\nKb = 1.0\ndt = 5.0e-4\nt_end = {t_end}\nsample_dt = 0.05\n"
        ),
    )
}

fn run_args<'a>(sweep: &'a Path, out: &'a Path) -> Vec<&'a str> {
    vec![
        "run",
        s(sweep),
        "--out",
        s(out),
        "--jobs",
        "1",
        "--no-figures",
        "--checkpoint-seconds",
        "0.01",
    ]
}

#[test]
fn a_retried_case_keeps_its_id_and_the_retry_is_logged_and_recorded() {
    let dir = tmp("retry");
    let sweep = retry_sweep(&dir, 0.3);
    let out = dir.join("out");
    let o = ibsweep(&run_args(&sweep, &out), &[], Duration::from_secs(120));
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    // stderr is a pipe here, not a terminal: the retry must still be told
    assert!(
        t.contains("retrying with dt = 2.5e-4") && t.contains("length error"),
        "{t}"
    );
    let folders = case_folders(&out);
    assert_eq!(folders.len(), 1);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["cases"][0]["case_id"], folders[0].as_str());
    let summary = read_parquet(&out.join("summary.parquet")).unwrap();
    assert_eq!(summary.height(), 1);
    assert_eq!(
        frame::text_values(&summary, "case_id").unwrap()[0],
        folders[0]
    );
    assert_eq!(frame::value(&summary, "retries", 0).unwrap(), Value::I64(1));
    assert_eq!(
        frame::value(&summary, "dt_used", 0).unwrap(),
        Value::F64(2.5e-4)
    );
    assert_eq!(frame::text_values(&summary, "status").unwrap()[0], "done");
    let retry: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("cases").join(&folders[0]).join("retry.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(retry["retries"], 1);
    assert_eq!(retry["history"][0]["dt"], 5e-4);
    assert!(
        retry["history"][0]["failure"]
            .as_str()
            .unwrap()
            .contains("length error"),
        "{retry}"
    );
    // status counts the case once, as done
    let st = ibsweep(&["status", s(&out)], &[], Duration::from_secs(30));
    assert!(text(&st).contains("done      1"), "{}", text(&st));
}

#[test]
fn a_retry_killed_midway_resumes_from_its_own_checkpoints_bitwise() {
    let dir = tmp("retry-kill");
    let sweep = retry_sweep(&dir, 6.0);
    let (a, b) = (dir.join("a"), dir.join("b"));
    let o = ibsweep(&run_args(&sweep, &a), &[], Duration::from_secs(300));
    assert!(o.status.success(), "{}", text(&o));
    let reference = read_parquet(&a.join("summary.parquet")).unwrap();

    // SIGKILL once the retry has written a checkpoint of its own
    let mut child = Command::new(BIN)
        .args(run_args(&sweep, &b))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let killed_at = loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before its retry could be killed"
        );
        let case = case_folders(&b).into_iter().next();
        if let Some(case) = case {
            let cdir = b.join("cases").join(&case);
            let ckpts: Vec<PathBuf> = std::fs::read_dir(cdir.join("checkpoints"))
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "bin"))
                .collect();
            if cdir.join("retry.json").exists() && !ckpts.is_empty() {
                child.kill().unwrap();
                child.wait().unwrap();
                break ckpts;
            }
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no retry checkpoint"
        );
        std::thread::sleep(Duration::from_millis(2));
    };
    assert!(!killed_at.is_empty());
    assert!(
        !b.join("summary.parquet").exists() || {
            let t = read_parquet(&b.join("summary.parquet")).unwrap();
            t.height() == 0
        }
    );

    let o = ibsweep(&run_args(&sweep, &b), &[], Duration::from_secs(300));
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("resuming retry 1 at dt = 2.5e-4"), "{t}");
    assert!(!t.contains("starting afresh"), "{t}");
    assert!(
        !t.contains("retrying with dt"),
        "the first attempt ran again:\n{t}"
    );
    let resumed = read_parquet(&b.join("summary.parquet")).unwrap();
    match frame::value(&resumed, "resumed_from_step", 0).unwrap() {
        Value::I64(n) => assert!(n > 0, "not resumed"),
        v => panic!("resumed_from_step {v:?}"),
    }
    assert_same_results(&reference, &resumed, "retry killed and resumed");
}

// ---- item 3: numeric options and environment variables -----------------------------------

#[test]
fn every_numeric_option_and_env_var_refuses_bad_values_with_exit_2() {
    let dir = tmp("numeric");
    let sweep = write(&dir, "tiny.toml", TINY);
    let table = dir.join("t.parquet");
    let t = polars::df!(
        "a" => vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        "y" => vec![1.0, 4.0, 9.0, 16.0, 25.0, 36.0],
    )
    .unwrap();
    ibsweep::output::write_parquet(&t, &table).unwrap();
    let (sw, out, tb) = (s(&sweep), dir.join("o"), s(&table));
    let out = s(&out);
    let model = dir.join("m.json");
    let model = s(&model);
    let floats = ["nan", "inf", "-inf", "-1", "0", "1e300"];
    let counts = ["nan", "inf", "-1", "0", "1e30", "18446744073709551616"];
    // (command and its required arguments, option, values that must be refused)
    let run: Vec<&str> = vec!["run", sw, "--out", out];
    let case: Vec<&str> = vec!["case", "two_filaments_shear", "--out", out];
    let plan: Vec<&str> = vec!["plan", sw];
    let stab: Vec<&str> = vec![
        "stability",
        "two_filaments_shear",
        "--dt",
        "1e-4",
        "--ks",
        "5000",
        "--out",
        out,
    ];
    let acc: Vec<&str> = vec![
        "accuracy",
        "tethered_filament",
        "--grids",
        "64x16",
        "--dt",
        "1e-3",
        "--reference",
        "128x32:1e-3:implicit",
        "--thesis",
        "64x16:1e-3:implicit",
        "--t-end",
        "0.01",
        "--out",
        out,
    ];
    let fit: Vec<&str> = vec![
        "fit", "--table", tb, "--inputs", "a", "--target", "y", "--out", model,
    ];
    let slurm: Vec<&str> = vec!["slurm", sw, "--out", out, "--shards", "2"];
    let sets = ["nan", "inf", "-1", "0", "1e30"];
    let bench: Vec<&str> = vec!["bench", "--grids", "64x16"];
    let table: Vec<(&Vec<&str>, &str, &[&str])> = vec![
        (
            &run,
            "--checkpoint-seconds",
            &["nan", "inf", "-1", "0", "1e20", "1e30"],
        ),
        (&run, "--jobs", &counts),
        (
            &run,
            "--max-retries",
            &["nan", "inf", "-1", "31", "1e30", "4294967296"],
        ),
        (&run, "--max-cases", &counts),
        (&run, "--max-memory", &floats),
        (
            &case,
            "--checkpoint-seconds",
            &["nan", "inf", "-1", "0", "1e20"],
        ),
        (&case, "--max-memory", &floats),
        (&plan, "--rate", &floats),
        (&plan, "--list", &counts),
        (&plan, "--max-cases", &counts),
        (&stab, "--dt", &floats),
        (&stab, "--ks", &floats),
        (&stab, "--kb", &floats),
        (&stab, "--steps", &counts),
        (&stab, "--jobs", &counts),
        (&acc, "--n-factor", &floats),
        (&acc, "--target", &floats),
        (&acc, "--match-factor", &floats),
        (&acc, "--samples", &counts),
        (&acc, "--jobs", &counts),
        (&fit, "--folds", &["nan", "inf", "-1", "0", "1", "1e30"]),
        (
            &fit,
            "--inner-folds",
            &["nan", "inf", "-1", "0", "1", "1e30"],
        ),
        (&fit, "--repeats", &counts),
        (&fit, "--restarts", &counts),
        (&fit, "--arch", &counts),
        (
            &fit,
            "--seed",
            &["nan", "inf", "-1", "1e30", "18446744073709551616"],
        ),
        (&slurm, "--cpus-per-task", &counts),
        (&slurm, "--max-parallel", &counts),
        (&bench, "--seconds", &floats),
    ];
    let mut tried = 0;
    for (cmd, opt, values) in &table {
        for v in values.iter() {
            let arg = format!("{opt}={v}");
            let mut args: Vec<&str> = cmd.to_vec();
            args.push(&arg);
            if *opt == "--field-interval" {
                args.extend(["--fields", "png"]);
            }
            let o = ibsweep(&args, &[], Duration::from_secs(30));
            let t = assert_refused(&o, &args.join(" "));
            assert!(
                t.contains(opt),
                "{}: message does not name {opt}:\n{t}",
                args.join(" ")
            );
            tried += 1;
        }
    }
    // slurm's --shards, case's --field-interval and stability's per-value lists
    for v in counts {
        let arg = format!("--shards={v}");
        let o = ibsweep(
            &["slurm", sw, "--out", out, &arg],
            &[],
            Duration::from_secs(30),
        );
        assert_refused(&o, &arg);
        tried += 1;
    }
    for v in floats {
        let arg = format!("--field-interval={v}");
        let o = ibsweep(
            &[
                "case",
                "two_filaments_shear",
                "--out",
                out,
                "--fields",
                "png",
                &arg,
            ],
            &[],
            Duration::from_secs(30),
        );
        assert_refused(&o, &arg);
        let arg = format!("--t-end={v}");
        let mut a = acc.clone();
        a.retain(|x| *x != "--t-end" && *x != "0.01");
        a.push(&arg);
        assert_refused(&ibsweep(&a, &[], Duration::from_secs(30)), &arg);
        tried += 2;
    }
    // numbers in --set: the parameter is named
    for (key, values) in [
        ("dt", &sets[..]),
        ("Kb", &["nan", "inf", "-1"][..]),
        ("nx", &["-1", "0", "1e30", "nan", "9223372036854775808"][..]),
        ("N", &["-1", "1", "1e30", "10000000000"][..]),
        ("t_end", &["nan", "inf", "-1", "0"][..]),
    ] {
        for v in values {
            let set = format!("{key}={v}");
            let o = ibsweep(
                &["case", "two_filaments_shear", "--out", out, "--set", &set],
                &[],
                Duration::from_secs(30),
            );
            let t = assert_refused(&o, &set);
            assert!(t.contains(key) || t.contains("memory"), "{set}: {t}");
            tried += 1;
        }
    }
    // the environment variable job scripts inherit
    for v in ["nan", "inf", "-1", "0", "1e20", "1e300", "ten"] {
        let o = ibsweep(
            &run,
            &[("IBSWEEP_CHECKPOINT_SECONDS", v)],
            Duration::from_secs(30),
        );
        let t = assert_refused(&o, &format!("IBSWEEP_CHECKPOINT_SECONDS={v}"));
        assert!(t.contains("IBSWEEP_CHECKPOINT_SECONDS"), "{t}");
        tried += 1;
    }
    assert!(tried > 150, "{tried}");
}

// ---- item 4: memory ----------------------------------------------------------------------

#[test]
fn memory_is_estimated_in_plan_and_checked_before_allocation() {
    let dir = tmp("memory");
    let sweep = write(&dir, "tiny.toml", TINY);
    let o = ibsweep(&["plan", s(&sweep)], &[], Duration::from_secs(30));
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("estimated peak memory per case"), "{t}");
    let o = ibsweep(
        &["plan", s(&sweep), "--format", "json"],
        &[],
        Duration::from_secs(30),
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let est = v["peak_memory_bytes_estimate"].as_f64().unwrap();
    // 64×16 cells, 20 points: tens of MiB at most, more than the bare grid
    assert!(
        est > 64.0 * 16.0 * 8.0 && est < 100.0 * 1024.0 * 1024.0,
        "{est}"
    );

    // the cases, each refused at once with the estimate, never an abort
    let huge = dir.join("huge.toml");
    std::fs::write(
        &huge,
        "scene = \"two_filaments_shear\"\n[params]\nLx = 0.6\nLy = 0.05\nnx = 7680\nny = 640\nN \
            = 10000\nL = 0.1\nD = 0.3\n",
    )
    .unwrap();
    let o = ibsweep(
        &["plan", s(&huge), "--max-memory", "16G"],
        &[],
        Duration::from_secs(30),
    );
    let t = assert_refused(&o, "7680×640, N = 10000");
    assert!(t.contains("dense matrices") && t.contains("GiB"), "{t}");
    for sets in [
        vec!["N=10000000000"],
        vec!["nx=8589934592", "ny=2147483648"],
    ] {
        let mut args = vec!["case", "two_filaments_shear", "--out", s(&dir)];
        for x in &sets {
            args.extend(["--set", x]);
        }
        let t = assert_refused(
            &ibsweep(&args, &[], Duration::from_secs(30)),
            &sets.join(" "),
        );
        assert!(t.contains("memory") && t.contains("--max-memory"), "{t}");
        assert!(!t.contains("allocation"), "{t}");
    }
    // the limit is the user's: 1M refuses even the tiny case; the default accepts it
    let t = assert_refused(
        &ibsweep(
            &["plan", s(&sweep), "--max-memory", "1M"],
            &[],
            Duration::from_secs(30),
        ),
        "--max-memory 1M",
    );
    assert!(t.contains("limit of 1.0 MiB"), "{t}");
}

// ---- item 5: huge and degenerate sweeps --------------------------------------------------

#[test]
fn sweeps_over_max_cases_are_refused_without_force_and_plan_summarises() {
    let dir = tmp("maxcases");
    let sweep = write(
        &dir,
        "big.toml",
        "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\nkernel = \
            \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \
                \"implicit_cn\"\n[axes]\nKb = { logspace = [-3, 0, 10] }\nK = { linspace = [1, \
                    20, 30] }\n",
    );
    for cmd in ["plan", "run"] {
        let mut args = vec![cmd, s(&sweep), "--max-cases", "100"];
        let out = dir.join("o");
        if cmd == "run" {
            args.extend(["--out", s(&out)]);
        }
        let t = assert_refused(&ibsweep(&args, &[], Duration::from_secs(30)), cmd);
        assert!(
            t.contains("300 cases") && t.contains("--force") && t.contains("K (30) × Kb (10)"),
            "{t}"
        );
        assert!(!out.exists(), "refused run made {}", out.display());
    }
    // the default limit is 10 000
    let many = write(
        &dir,
        "many.toml",
        "scene = \"two_filaments_shear\"\n[axes]\nKb = { logspace = [-3, 0, 101] }\nK = { \
            linspace = [1, 20, 100] }\n",
    );
    let t = assert_refused(
        &ibsweep(&["plan", s(&many)], &[], Duration::from_secs(30)),
        "10100 cases",
    );
    assert!(t.contains("--max-cases 10000"), "{t}");
    let o = ibsweep(
        &["plan", s(&sweep), "--max-cases", "100", "--force"],
        &[],
        Duration::from_secs(60),
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("300 cases"), "{t}");
    assert!(t.contains("… 280 more cases"), "{t}");
    assert!(t.contains("axis K: 30 values (K 1 … 20)"), "{t}");
    assert!(t.lines().count() < 40, "{} lines", t.lines().count());
}

#[test]
fn case_folders_are_created_when_each_case_starts() {
    let dir = tmp("lazy");
    let sweep = write(
        &dir,
        "three.toml",
        "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\nkernel = \
            \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \"implicit_cn\"\ndt = \
                2.0e-4\nt_end = 1.0\nsample_dt = 0.02\n[axes]\nKb = [0.1, 0.5, 1.0]\n",
    );
    let out = dir.join("o");
    let mut child = Command::new(BIN)
        .args(run_args(&sweep, &out))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    // once the first case has checkpointed, it is running: the others have no folder yet
    let seen = loop {
        let folders = case_folders(&out);
        let running = folders.iter().any(|f| {
            std::fs::read_dir(out.join("cases").join(f).join("checkpoints"))
                .map(|d| d.count() > 0)
                .unwrap_or(false)
        });
        if running {
            break folders;
        }
        assert!(child.try_wait().unwrap().is_none(), "ended too soon");
        assert!(t0.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(2));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(
        seen.len(),
        1,
        "folders before the second case started: {seen:?}"
    );
    // the manifest lists all three from the start, and status estimates them
    let st = ibsweep(
        &["status", s(&out), "--format", "json"],
        &[],
        Duration::from_secs(30),
    );
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v["cases"], 3);
}

#[test]
fn one_ctrl_c_stops_the_setup_of_a_large_campaign() {
    let dir = tmp("ctrlc");
    let sweep = write(
        &dir,
        "huge.toml",
        "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\nkernel = \
            \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \
                \"implicit_cn\"\n[axes]\nKb = { logspace = [-3, 0, 400] }\nK = { linspace = [1, \
                    20, 500] }\n",
    );
    let out = dir.join("o");
    let child = Command::new(BIN)
        .args(["run", s(&sweep), "--out", s(&out), "--force"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // 200 000 cases take well over 10 s to expand; interrupt after a moment
    std::thread::sleep(Duration::from_millis(700));
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let t0 = Instant::now();
    let o = wait_output(child, Duration::from_secs(10), "run after one Ctrl-C");
    let t = text(&o);
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "{:?}\n{t}",
        t0.elapsed()
    );
    assert_eq!(o.status.code(), Some(130), "{t}");
    assert!(t.contains("interrupted"), "{t}");
    assert!(case_folders(&out).is_empty(), "{:?}", case_folders(&out));
}

#[test]
fn empty_products_and_non_table_sections_are_errors() {
    let dir = tmp("degenerate");
    for (body, line, phrase) in [
        ("params = 5\n", 2, "`params` must be a table"),
        ("axes = [1, 2]\n", 2, "`axes` must be a table"),
        ("zip = 3\n", 2, "`zip` must be a table"),
        ("[zip.g]\n", 2, "zip group `g` is empty"),
        ("[axes]\nL = []\n", 3, "at least one value"),
        (
            "[axes]\nL = { linspace = [0.1, 0.3, 0] }\n",
            3,
            "count must be an integer",
        ),
        (
            "[axes]\nL = { linspace = [0.1, 0.3, 1e12] }\n",
            3,
            "count must be an integer",
        ),
        ("cases = 4\n", 2, "`cases` must be an array of tables"),
        ("[paramz]\nL = 1\n", 2, "unknown key"),
    ] {
        let sweep = write(
            &dir,
            "s.toml",
            &format!("scene = \"two_filaments_shear\"\n{body}"),
        );
        let t = assert_refused(
            &ibsweep(&["plan", s(&sweep)], &[], Duration::from_secs(30)),
            body,
        );
        assert!(
            t.contains(phrase) && t.contains(&format!("s.toml:line {line}")),
            "{body}: {t}"
        );
    }
    // `[[cases]]` is a name sweeps may use (explicit case lists): not refused as unknown
    let sweep = write(
        &dir,
        "c.toml",
        "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\nkernel = \
            \"peskin\"\nkernel_sigma = 0.0\nspacing_filter = 8.0\nscheme = \
                \"implicit_cn\"\n[[cases]]\nL = 0.2\n",
    );
    let o = ibsweep(&["plan", s(&sweep)], &[], Duration::from_secs(30));
    assert!(!text(&o).contains("unknown key"), "{}", text(&o));
}

#[test]
fn case_on_a_sweep_file_says_to_use_run() {
    let dir = tmp("case-sweep");
    let sweep = write(&dir, "s.toml", &format!("{TINY}[axes]\nL = [0.2, 0.3]\n"));
    let out = dir.join("o");
    let t = assert_refused(
        &ibsweep(
            &["case", s(&sweep), "--out", s(&out)],
            &[],
            Duration::from_secs(30),
        ),
        "case SWEEP",
    );
    assert!(t.contains("sweep file") && t.contains("ibsweep run"), "{t}");
    assert!(!out.join("summary.parquet").exists());
}

// ---- item 6: corruption ------------------------------------------------------------------

#[test]
fn damaged_outputs_are_detected_reported_and_recomputed() {
    let dir = tmp("damage");
    let sweep = write(
        &dir,
        "tiny.toml",
        &format!("{TINY}[axes]\nKb = [0.1, 1.0]\n"),
    );
    let out = dir.join("o");
    let o = ibsweep(&run_args(&sweep, &out), &[], Duration::from_secs(120));
    assert!(o.status.success(), "{}", text(&o));
    let reference = read_parquet(&out.join("summary.parquet")).unwrap();
    let ids = case_folders(&out);
    let (c0, c1) = (
        out.join("cases").join(&ids[0]),
        out.join("cases").join(&ids[1]),
    );
    let done: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(c0.join("done.json")).unwrap()).unwrap();
    for f in ["summary.parquet", "timeseries.parquet"] {
        assert_eq!(done["sha256"][f].as_str().unwrap().len(), 64, "{done}");
    }

    // one flipped bit in a summary, one deleted time series
    let p = c0.join("summary.parquet");
    let mut bytes = std::fs::read(&p).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 1;
    std::fs::write(&p, bytes).unwrap();
    std::fs::remove_file(c1.join("timeseries.parquet")).unwrap();

    let st = ibsweep(&["status", s(&out)], &[], Duration::from_secs(30));
    let t = text(&st);
    assert!(t.contains("damaged   2"), "{t}");
    assert!(
        t.contains("summary.parquet does not match its digest"),
        "{t}"
    );
    assert!(t.contains("timeseries.parquet"), "{t}");
    let m = ibsweep(&["merge", s(&out)], &[], Duration::from_secs(30));
    let t = text(&m);
    assert!(t.contains("merged 0 of 2"), "{t}");
    assert!(t.contains("damaged, not merged"), "{t}");
    let o = ibsweep(
        &["export", s(&out), "--out", s(&dir.join("e.csv"))],
        &[],
        Duration::from_secs(30),
    );
    let _ = o; // export merges only intact cases; its row count is checked through merge

    let o = ibsweep(&run_args(&sweep, &out), &[], Duration::from_secs(120));
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("recomputing it"), "{t}");
    assert!(c1.join("timeseries.parquet").exists());
    let again = read_parquet(&out.join("summary.parquet")).unwrap();
    assert_same_results(&reference, &again, "recomputed after damage");
    let st = ibsweep(&["status", s(&out)], &[], Duration::from_secs(30));
    assert!(text(&st).contains("done      2"), "{}", text(&st));
}

#[test]
fn a_foreign_checkpoint_is_skipped_for_the_case_own_older_one() {
    use ibsweep::case::{CaseSpec, Outcome, RunOptions, run_case};
    use std::sync::atomic::{AtomicBool, Ordering};
    let dir = tmp("foreign");
    let spec = |kb: &str| {
        let mut p = ibsweep::scene::scene("two_filaments_shear")
            .unwrap()
            .defaults;
        p.apply_text(&[
            "nx=64".into(),
            "ny=16".into(),
            "N=10".into(),
            "dt=2e-4".into(),
            "t_end=0.4".into(),
            "kernel=peskin".into(),
            "kernel_sigma=0".into(),
            "spacing_filter=8".into(),
            "scheme=implicit_cn".into(),
            "sample_dt=0.02".into(),
            format!("Kb={kb}"),
        ])
        .unwrap();
        CaseSpec {
            scene: "two_filaments_shear".into(),
            params: p,
        }
    };
    let opts = RunOptions {
        checkpoint_every: Duration::from_secs(1000),
        figures: false,
        ..Default::default()
    };
    // run until `stop_at` steps, then stop (a checkpoint is written on stopping)
    let partial = |c: &CaseSpec, d: &Path, stop_at: u64| {
        let stop = AtomicBool::new(false);
        let (o, _) = run_case(c, &c.id(), d, &opts, &stop, |s, _| {
            if s >= stop_at {
                stop.store(true, Ordering::SeqCst);
            }
        })
        .unwrap();
        assert!(matches!(o, Outcome::Interrupted));
    };
    let (a, b) = (spec("0.1"), spec("1.0"));
    let never = AtomicBool::new(false);
    let whole = dir.join("whole");
    run_case(&a, &a.id(), &whole, &opts, &never, |_, _| {}).unwrap();
    let (da, db) = (dir.join("a"), dir.join("b"));
    partial(&a, &da, 640);
    partial(&b, &db, 1280);
    // plant b's newer (valid) checkpoint among a's
    let from = db.join("checkpoints").join("ckpt-000000001280.bin");
    std::fs::copy(&from, da.join("checkpoints").join("ckpt-000000001280.bin")).unwrap();
    let (o, cost) = run_case(&a, &a.id(), &da, &opts, &never, |_, _| {}).unwrap();
    assert!(matches!(o, Outcome::Finished(_)));
    assert_eq!(
        cost.resumed_from_step, 640,
        "resumed from a's own checkpoint"
    );
    for f in ["summary.parquet", "timeseries.parquet"] {
        assert_same_results(
            &read_parquet(&whole.join(f)).unwrap(),
            &read_parquet(&da.join(f)).unwrap(),
            f,
        );
    }
}

// ---- item 7: messages ----------------------------------------------------------------------

#[test]
fn messages_name_the_place_the_type_and_the_remedy() {
    let dir = tmp("messages");
    let out = dir.join("o");
    let sweep = write(
        &dir,
        "t.toml",
        "scene = \"two_filaments_shear\"\n[axes]\nL = [0.2, \"x\"]\n",
    );
    let t = assert_refused(
        &ibsweep(&["plan", s(&sweep)], &[], Duration::from_secs(30)),
        "type",
    );
    assert!(
        t.contains("t.toml:line 3, column 1: L`")
            && t.contains("expected a number, got a string `x`"),
        "{t}"
    );
    let sweep = write(
        &dir,
        "n.toml",
        "scene = \"two_filaments_shear\"\n[axes]\nnx = [64, 0.5]\n",
    );
    let t = assert_refused(
        &ibsweep(&["plan", s(&sweep)], &[], Duration::from_secs(30)),
        "int",
    );
    assert!(t.contains("expected an integer, got a number `0.5`"), "{t}");
    let case = |sets: &[&str]| {
        let mut a = vec!["case", "two_filaments_shear", "--out", s(&out)];
        for x in sets {
            a.extend(["--set", x]);
        }
        ibsweep(&a, &[], Duration::from_secs(60))
    };
    let t = assert_refused(&case(&["nx=abc"]), "nx=abc");
    assert!(
        t.contains("expected an integer") && !t.contains("a integer"),
        "{t}"
    );
    let t = assert_refused(&case(&["nx=1e30"]), "nx=1e30");
    assert!(!t.contains("9223372036854775807"), "{t}");
    assert!(t.contains("`1e30`"), "{t}");
    let t = assert_refused(&case(&["Kb=0.1", "Kb=1.0"]), "Kb twice");
    assert!(
        t.contains("given twice") && t.contains("Kb=0.1") && t.contains("Kb=1.0"),
        "{t}"
    );

    // a write that fails is labelled with its file, and the OS reason is given once
    let sw = write(&dir, "tiny.toml", TINY);
    let ro = dir.join("ro");
    std::fs::create_dir_all(ro.join("manifest.json")).unwrap();
    let t = assert_refused(
        &ibsweep(&run_args(&sw, &ro), &[], Duration::from_secs(30)),
        "manifest",
    );
    assert!(t.contains("writing ") && t.contains("manifest.json"), "{t}");
    assert!(!t.contains("checkpoint"), "{t}");
    assert_eq!(t.matches("(os error").count(), 1, "{t}");

    // an instability says what to try
    let o = case(&[
        "nx=64",
        "ny=16",
        "N=10",
        "scheme=explicit",
        "Ks=50000",
        "kernel=peskin",
        "kernel_sigma=0",
        "spacing_filter=8",
        "dt=5e-4",
        "t_end=0.05",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(3), "{t}");
    assert!(
        t.contains("smaller time step (e.g. --set dt=2.5e-4)") && t.contains("scheme=implicit"),
        "{t}"
    );
}

// ---- item 8: surrogate command line ---------------------------------------------------------

#[test]
fn surrogate_commands_check_their_inputs_first() {
    let dir = tmp("surrogate");
    let table = dir.join("t.parquet");
    let n = 30;
    let a: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
    let b: Vec<f64> = (0..n).map(|i| ((i * 7) % n) as f64 / n as f64).collect();
    let y: Vec<f64> = a.iter().zip(&b).map(|(a, b)| a * a + b).collect();
    let t = polars::df!(
        "a" => a.clone(),
        "b" => b,
        "c" => vec![0.5; n],
        "y" => y,
    )
    .unwrap();
    ibsweep::output::write_parquet(&t, &table).unwrap();
    let model = dir.join("m.json");
    let fit = |extra: &[&str]| {
        let mut args = vec![
            "fit",
            "--table",
            s(&table),
            "--target",
            "y",
            "--out",
            s(&model),
            "--arch",
            "3",
            "--folds",
            "3",
            "--no-baselines",
            "--restarts",
            "1",
        ];
        args.extend(extra);
        let t0 = Instant::now();
        (ibsweep(&args, &[], Duration::from_secs(120)), t0.elapsed())
    };
    // a bad --oof-out name is refused before the fit runs (no model file written)
    let (o, _) = fit(&["--inputs", "a,b", "--oof-out", s(&dir.join("x.txt"))]);
    let t = assert_refused(&o, "--oof-out x.txt");
    assert!(
        t.contains("--oof-out") && t.contains(".parquet or .csv"),
        "{t}"
    );
    assert!(!model.exists(), "the fit ran before the check");
    // a constant input column is named
    let (o, _) = fit(&["--inputs", "a,c"]);
    let t = assert_refused(&o, "constant c");
    assert!(t.contains("`c`") && t.contains("constant"), "{t}");
    let (o, _) = fit(&["--inputs", "a,b", "--inner-folds", "0"]);
    let t = assert_refused(&o, "--inner-folds 0");
    assert!(t.contains("--inner-folds"), "{t}");

    // a hand-edited model with a zero scale is refused when loaded
    let (o, _) = fit(&["--inputs", "a,b"]);
    assert!(o.status.success(), "{}", text(&o));
    let p = ibsweep(
        &[
            "predict",
            "--model",
            s(&model),
            "--set",
            "a=0.5",
            "--set",
            "b=0.5",
        ],
        &[],
        Duration::from_secs(30),
    );
    assert!(p.status.success(), "{}", text(&p));
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    m["input_scaling"]["scale"][1] = serde_json::json!(0.0);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, serde_json::to_string(&m).unwrap()).unwrap();
    let p = ibsweep(
        &[
            "predict",
            "--model",
            s(&bad),
            "--set",
            "a=0.5",
            "--set",
            "b=0.5",
        ],
        &[],
        Duration::from_secs(30),
    );
    let t = text(&p);
    assert_ne!(p.status.code(), Some(0), "{t}");
    assert!(
        t.contains("input_scaling.scale[1]") && t.contains("`b`"),
        "{t}"
    );
    assert!(!t.to_lowercase().contains("nan"), "{t}");
}
