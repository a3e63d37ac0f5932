//! Hardening, round 3 (issue 36 items 3, 4, 9, 12, 14): a frozen filament is unstable, not
//! done; physical ranges are validated naming the key; `predict --table` flags
//! extrapolation; a full disk names the file and says so; small acceptance gaps (edited
//! model intervals, duplicate fit inputs, `--progress-seconds 0`, a `checkpoints` file,
//! `slurm --max-cases/--force`); and a property-style check that random and extreme values
//! of every numeric `--set` key, sweep key and CLI option give a clean error or success,
//! never a panic.

use ibsweep::body::BodyKind;
use ibsweep::error::Instability;
use ibsweep::output::{frame, read_parquet, write_parquet};
use ibsweep::rng::SplitMix64;
use ibsweep::scene::{Params, Value, build, scene, scene_names};
use polars::prelude::{Column, DataFrame};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

fn tmp(name: &str) -> PathBuf {
    crate::common::fresh_dir("hin", name)
}

fn ibsweep(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .env_remove("IBSWEEP_CHECKPOINT_SECONDS")
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Exit code 2 with an error message (never a panic's 101).
fn assert_refused(o: &Output, what: &str) -> String {
    let t = text(o);
    assert_eq!(o.status.code(), Some(2), "{what}: exit {:?}\n{t}", o.status);
    assert!(t.contains("error"), "{what}: no message\n{t}");
    assert!(!t.contains("panicked"), "{what}: panic\n{t}");
    t
}

/// The free filament of issue 36 item 3: `stokes`, 128×32, the 4-point kernel.
fn free_filament(sets: &[&str]) -> Params {
    let mut p = scene("free_filament_shear").unwrap().defaults;
    let mut all = vec![
        "nx=128",
        "ny=32",
        "kernel=peskin",
        "kernel_sigma=0",
        "scheme=stokes",
    ];
    all.extend_from_slice(sets);
    p.apply_text(&all.iter().map(|x| x.to_string()).collect::<Vec<_>>())
        .unwrap();
    p
}

/// The chord's angle to +x (degrees) of body 0.
fn chord_angle(points: &[[f64; 2]], n: usize) -> f64 {
    let (a, b) = (points[0], points[n - 1]);
    (b[1] - a[1]).atan2(b[0] - a[0]).to_degrees()
}

// ---- item 3: a frozen filament -----------------------------------------------------------

/// Kb = 3e5 (beyond the accepted range, so set on the body itself): θ used to stay at exactly
/// −5° with every step "done"; now a step reports the filaments frozen. Kb = 1e3 turns.
#[test]
fn a_frozen_filament_is_unstable_and_a_normal_one_turns() {
    let mut built = build("free_filament_shear", &free_filament(&["Kb=1000"])).unwrap();
    let n = match &built.sim.bodies[0].kind {
        BodyKind::Filament(f) => f.n_points,
        _ => unreachable!(),
    };
    let before = chord_angle(&built.sim.bodies[0].points, n);
    for _ in 0..100 {
        built.sim.step().unwrap();
    }
    let after = chord_angle(&built.sim.bodies[0].points, n);
    assert!(
        (after - before).abs() > 0.1,
        "Kb = 1e3 should turn: θ {before} → {after}"
    );

    let mut built = build("free_filament_shear", &free_filament(&["Kb=1000"])).unwrap();
    if let BodyKind::Filament(f) = &mut built.sim.bodies[0].kind {
        f.kb = 3e5;
    }
    let start = built.sim.bodies[0].points.clone();
    let mut frozen = None;
    for _ in 0..20 {
        match built.sim.step() {
            Ok(()) => {}
            Err(e) => {
                frozen = Some(e);
                break;
            }
        }
    }
    match frozen {
        Some(Instability::Frozen { ratio, step, .. }) => {
            assert!(ratio < 1e-6 && step <= 5, "ratio {ratio} at step {step}");
        }
        other => panic!(
            "Kb = 3e5 should be reported frozen, got {other:?}; θ {} → {}",
            chord_angle(&start, n),
            chord_angle(&built.sim.bodies[0].points, n)
        ),
    }
    let e = Instability::Frozen {
        ratio: 1e-8,
        step: 1,
        time: 5e-4,
        dt: 5e-4,
    };
    assert_eq!(e.quantity(), "frozen");
    assert!(e.to_string().contains("frozen") && e.remedy().contains("Kb"));
}

/// Beyond the range the solver handles, Ks and Kb are refused when the scene is validated,
/// naming the key and the range; so are absurd physical values (Re = 1e200 used to panic in
/// the Stokes factorisation, angle = 1e300 was accepted).
#[test]
fn out_of_range_physics_is_refused_naming_the_key() {
    for (set, key, phrase) in [
        ("Kb=3e5", "Kb", "1000"),
        ("Kb=1e6", "Kb", "freeze"),
        ("Ks=1e7", "Ks", "1e6"),
        ("Re=1e200", "Re", "1e6"),
        ("Re=1e-300", "Re", "1e-6"),
        ("angle=1e300", "angle", "degrees"),
        ("K=1e300", "K", "shear rate"),
        ("t_end=1e300", "t_end", "end time"),
        ("dt=1e-300", "dt", "time step"),
        ("offset_x=1e200", "offset_x", "±1e12"),
        ("frames=1000000000000", "frames", "1000"),
    ] {
        let mut p = scene("free_filament_shear").unwrap().defaults;
        p.apply_text(&[set.to_string()]).unwrap();
        let e = build("free_filament_shear", &p).err().unwrap_or_else(|| {
            panic!("{set} should be refused");
        });
        assert_eq!(e.field, key, "{set}: {e}");
        assert!(e.message.contains(phrase), "{set}: {e}");
    }
    // through the binary: a clean exit 2, no panic, nothing run
    let dir = tmp("range");
    for set in ["Re=1e200", "Kb=3e5", "angle=1e300"] {
        let out = dir.join(set.replace('=', "_"));
        let o = ibsweep(&[
            "case",
            "free_filament_shear",
            "--set",
            set,
            "--set",
            "scheme=stokes",
            "--out",
            s(&out),
        ]);
        let t = assert_refused(&o, set);
        assert!(t.contains(set.split('=').next().unwrap()), "{set}: {t}");
        assert!(!out.join("summary.parquet").exists());
    }
    // the accepted range's ends build
    for set in ["Kb=1000", "Ks=1e6", "Re=1e-6", "Re=1e6", "angle=-360"] {
        let mut p = scene("free_filament_shear").unwrap().defaults;
        p.apply_text(&[set.to_string()]).unwrap();
        assert!(build("free_filament_shear", &p).is_ok(), "{set}");
    }
}

// ---- item 4: predict --table extrapolation -----------------------------------------------

fn small_model(dir: &Path) -> PathBuf {
    let mut a = Vec::new();
    let mut b = Vec::new();
    let mut y = Vec::new();
    for i in 0..5 {
        for j in 0..5 {
            let (x1, x2) = (0.1 + 0.05 * i as f64, 1.0 + j as f64);
            a.push(x1);
            b.push(x2);
            y.push(x1 * x2 + (3.0 * x1).sin());
        }
    }
    let t = polars::df!(
        "a" => a,
        "b" => b,
        "y" => y,
    )
    .unwrap();
    let table = dir.join("train.parquet");
    write_parquet(&t, &table).unwrap();
    let model = dir.join("m.json");
    let o = ibsweep(&[
        "fit",
        "--table",
        s(&table),
        "--inputs",
        "a,b",
        "--target",
        "y",
        "--arch",
        "3",
        "--folds",
        "3",
        "--restarts",
        "1",
        "--no-baselines",
        "--out",
        s(&model),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    model
}

/// Rows outside the training ranges get `extrapolated = true` (and which inputs) and a
/// warning line; rows inside do not. Also: an edited interval quantile of −1 (an inverted
/// interval) is refused on load, naming the entry.
#[test]
fn predict_table_flags_extrapolation_and_bad_intervals_are_refused() {
    let dir = tmp("predict");
    let model = small_model(&dir);
    let rows = polars::df!(
        "a" => vec![0.2, 5.0, 0.15],
        "b" => vec![2.0, 100.0, 9.0],
    )
    .unwrap();
    let input = dir.join("rows.parquet");
    write_parquet(&rows, &input).unwrap();
    let out = dir.join("pred.parquet");
    let o = ibsweep(&[
        "predict",
        "--model",
        s(&model),
        "--table",
        s(&input),
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("warning: extrapolating in 2 of 3 rows") && t.contains("a = 5"),
        "{t}"
    );
    let pred = read_parquet(&out).unwrap();
    let flags: Vec<_> = (0..3)
        .map(|r| frame::value(&pred, "extrapolated", r).unwrap())
        .collect();
    use ibsweep::output::Value as V;
    assert_eq!(flags, vec![V::Bool(false), V::Bool(true), V::Bool(true)]);
    assert_eq!(
        frame::value(&pred, "extrapolated_inputs", 1).unwrap(),
        V::Str("a,b".into())
    );
    assert_eq!(
        frame::value(&pred, "extrapolated_inputs", 2).unwrap(),
        V::Str("b".into())
    );

    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    json["interval"]["quantile"][0] = serde_json::json!(-1.0);
    let edited = dir.join("edited.json");
    std::fs::write(&edited, serde_json::to_string(&json).unwrap()).unwrap();
    let o = ibsweep(&[
        "predict",
        "--model",
        s(&edited),
        "--set",
        "a=0.2",
        "--set",
        "b=2",
    ]);
    let t = assert_refused(&o, "quantile -1");
    assert!(
        t.contains("edited.json") && t.contains("interval.quantile[0]"),
        "{t}"
    );
}

// ---- item 9 and 12: solver singularity, full disk ----------------------------------------

/// A Parquet write that runs out of space says so and names the file (it said "Invalid
/// thrift: transport error"). Needs root for a 64 KiB tmpfs; skipped otherwise.
#[test]
fn a_full_disk_names_the_file_and_says_no_space() {
    let dir = tmp("full");
    let mnt = dir.join("mnt");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs", s(&mnt)])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|st| st.success());
    if !mounted {
        eprintln!("skipped: cannot mount a tmpfs here (not root?)");
        return;
    }
    let mut rng = SplitMix64::new(9);
    let big: Vec<f64> = (0..200_000).map(|_| rng.normal()).collect();
    let t = polars::df!(
        "x" => big,
    )
    .unwrap();
    let long = write_parquet(&t, &mnt.join("timeseries.parquet"));
    let csv = ibsweep::output::write_csv(&t, &mnt.join("summary.csv"));
    // A wide one-row table on a full disk fails in the footer, which polars reported as
    // "Invalid thrift: transport error" (a case's summary.parquet).
    let filler = std::fs::write(mnt.join("filler"), vec![0u8; 1 << 20]);
    let wide = DataFrame::new_infer_height(
        (0..120)
            .map(|k| Column::new(format!("column_{k}").into(), [k as f64]))
            .collect(),
    )
    .unwrap();
    let footer = write_parquet(&wide, &mnt.join("summary.parquet"));
    let _ = Command::new("umount").arg(&mnt).status();
    assert!(filler.is_err(), "1 MiB cannot fit in 64 KiB");
    for (r, name) in [
        (long, "timeseries.parquet"),
        (csv, "summary.csv"),
        (footer, "summary.parquet"),
    ] {
        let e = r.expect_err("the disk is full").to_string();
        assert!(
            e.contains("No space left on device")
                && e.contains(name)
                && !e.contains("thrift")
                && !e.contains("specification"),
            "{e}"
        );
    }
}

// ---- item 14: small acceptance gaps ------------------------------------------------------

#[test]
fn fit_refuses_duplicate_inputs_and_targets() {
    let dir = tmp("fitdup");
    let t = polars::df!(
        "L" => vec![0.1, 0.2, 0.3, 0.4],
        "y" => vec![1.0, 2.0, 3.0, 4.0],
    )
    .unwrap();
    let table = dir.join("t.parquet");
    write_parquet(&t, &table).unwrap();
    let out = dir.join("m.json");
    for (inputs, target, phrase) in [
        ("L,L", "y", "`L` is given twice"),
        ("L", "y,y", "`y` is given twice"),
        ("L,y", "y", "both an input"),
    ] {
        let o = ibsweep(&[
            "fit",
            "--table",
            s(&table),
            "--inputs",
            inputs,
            "--target",
            target,
            "--out",
            s(&out),
        ]);
        let t = assert_refused(&o, inputs);
        assert!(t.contains(phrase), "{inputs} / {target}: {t}");
        assert!(!out.exists());
    }
}

/// `--progress-seconds 0` means "no progress lines", as the help says (the run then stops
/// at the size check, which comes later).
#[test]
fn progress_seconds_zero_is_accepted() {
    let dir = tmp("progress");
    let o = ibsweep(&[
        "run",
        "sweeps/quick.toml",
        "--out",
        s(&dir.join("out")),
        "--progress-seconds",
        "0",
        "--max-cases",
        "1",
    ]);
    let t = assert_refused(&o, "max-cases 1");
    assert!(t.contains("--max-cases") && !t.contains("progress"), "{t}");
}

/// A regular file where a case keeps its checkpoints is moved aside (kept) and the case
/// runs; it used to fail every rerun with "File exists".
#[test]
fn a_checkpoints_file_is_moved_aside_and_the_case_runs() {
    let dir = tmp("ckptfile");
    let out = dir.join("case");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("checkpoints"), b"not a folder").unwrap();
    let o = ibsweep(&[
        "case",
        "two_filaments_shear",
        "--set",
        "nx=64",
        "--set",
        "ny=16",
        "--set",
        "N=10",
        "--set",
        "kernel=peskin",
        "--set",
        "kernel_sigma=0",
        "--set",
        "spacing_filter=8",
        "--set",
        "scheme=implicit_cn",
        "--set",
        "dt=2e-4",
        "--set",
        "t_end=0.04",
        "--set",
        "sample_dt=0.02",
        "--checkpoint-seconds",
        "0.000001",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("was not a folder"), "{t}");
    assert!(out.join("summary.parquet").exists());
    let aside: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("checkpoints.not-a-folder-")
        })
        .collect();
    assert_eq!(aside.len(), 1, "the file is kept under a new name");
    assert_eq!(std::fs::read(aside[0].path()).unwrap(), b"not a folder");
}

/// `slurm` refuses an oversized sweep as `run` and `plan` do, and `--force` accepts it.
#[test]
fn slurm_has_max_cases_and_force() {
    let dir = tmp("slurm");
    let o = ibsweep(&[
        "slurm",
        "sweeps/quick.toml",
        "--out",
        s(&dir.join("a")),
        "--shards",
        "2",
        "--max-cases",
        "2",
    ]);
    let t = assert_refused(&o, "slurm --max-cases 2");
    assert!(t.contains("more than --max-cases 2"), "{t}");
    assert!(!dir.join("a").exists(), "nothing is written when refused");
    let o = ibsweep(&[
        "slurm",
        "sweeps/quick.toml",
        "--out",
        s(&dir.join("b")),
        "--shards",
        "2",
        "--max-cases",
        "2",
        "--force",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(dir.join("b/slurm").is_dir());
}

// ---- property-style: random and extreme values never panic ------------------------------

/// Extreme texts for a number: huge, tiny, negative, NaN and inf spellings, empty, very
/// long, not a number.
fn extreme_texts() -> Vec<String> {
    let mut v: Vec<String> = [
        "0",
        "-0",
        "1",
        "-1",
        "1e308",
        "-1e308",
        "1e-308",
        "4.9e-324",
        "1e400",
        "nan",
        "NaN",
        "-nan",
        "inf",
        "-inf",
        "infinity",
        "",
        " ",
        "0x10",
        "1_000",
        "18446744073709551616",
        "9223372036854775807",
        "-9223372036854775808",
        "1e15",
        "2.5",
        "3e5",
        "1,5",
        "abc",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    v.push("9".repeat(400));
    v.push("1".repeat(5000) + ".5");
    v
}

/// `n` random "words": printable bytes and random numbers in a wide log range.
fn random_texts(rng: &mut SplitMix64, n: usize) -> Vec<String> {
    (0..n)
        .map(|k| match k % 3 {
            0 => {
                let len = (rng.next_u64() % 12) as usize;
                (0..len)
                    .map(|_| char::from(32 + (rng.next_u64() % 95) as u8))
                    .collect()
            }
            1 => {
                let e = (rng.next_u64() % 700) as i32 - 350;
                let sign = if rng.next_u64().is_multiple_of(2) {
                    ""
                } else {
                    "-"
                };
                format!("{sign}{}e{e}", 1.0 + (rng.next_u64() % 9) as f64)
            }
            _ => format!(
                "{}",
                rng.normal() * 10f64.powi((rng.next_u64() % 20) as i32)
            ),
        })
        .collect()
}

/// Every numeric `--set` key of every scene, with extreme and random texts (and the
/// numbers as typed TOML values): parsing and building give a value or an error naming a
/// field, never a panic. Cases are only built, not run (t_end is kept tiny by the tries
/// that do not touch it; nothing is stepped).
#[test]
fn random_and_extreme_set_values_never_panic() {
    // a large grid must be refused by the memory check, not allocated
    ibsweep::scene::memory::set_limit(256 << 20);
    let mut rng = SplitMix64::new(36);
    let mut tries = 0;
    for name in scene_names() {
        let defaults = scene(name).unwrap().defaults;
        let numeric: Vec<String> = defaults
            .iter()
            .filter(|(_, v)| matches!(v, Value::Float(_) | Value::Int(_)))
            .map(|(k, _)| k.clone())
            .collect();
        for key in &numeric {
            let mut texts = extreme_texts();
            texts.extend(random_texts(&mut rng, 6));
            for t in texts {
                let mut p = defaults.clone();
                if p.apply_text(&[format!("{key}={t}")]).is_err() {
                    tries += 1;
                    continue;
                }
                let r = std::panic::catch_unwind(|| build(name, &p).map(|_| ()));
                assert!(r.is_ok(), "{name}: --set {key}={t:?} panicked");
                if let Ok(Err(e)) = r {
                    assert!(!e.field.is_empty(), "{name} {key}={t:?}: {e}");
                }
                tries += 1;
            }
            for x in [f64::NAN, f64::INFINITY, -1e300, 1e-300, 1e15] {
                let mut p = defaults.clone();
                let m = [(key.clone(), Value::Float(x))].into_iter().collect();
                if p.apply_values(&m).is_ok() {
                    let r = std::panic::catch_unwind(|| build(name, &p).map(|_| ()));
                    assert!(r.is_ok(), "{name}: {key} = {x} (typed) panicked");
                }
                tries += 1;
            }
        }
    }
    assert!(tries > 1000, "{tries} tries");
}

/// Random bytes and extreme values as sweep files (keys in [params] and [axes]): `Sweep`
/// parsing and expansion (which validates every case) give a result or an error.
#[test]
fn random_sweep_files_never_panic() {
    use ibsweep::campaign::sweep::Sweep;
    ibsweep::scene::memory::set_limit(256 << 20);
    let mut rng = SplitMix64::new(7);
    let keys = [
        "L", "Kb", "Ks", "Re", "K", "angle", "dt", "t_end", "nx", "N", "frames",
    ];
    let mut texts: Vec<String> = Vec::new();
    for _ in 0..40 {
        let len = (rng.next_u64() % 200) as usize;
        let bytes: Vec<u8> = (0..len).map(|_| (rng.next_u64() % 256) as u8).collect();
        texts.push(String::from_utf8_lossy(&bytes).into_owned());
    }
    let values = [
        "nan",
        "inf",
        "-inf",
        "1e308",
        "-1e308",
        "0",
        "-1",
        "1e-320",
        "9223372036854775807",
        "\"x\"",
        "[]",
        "[1e300, -1e300]",
        "{}",
        "true",
        "1e15",
    ];
    for key in keys {
        for v in values {
            texts.push(format!(
                "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\n{key} = {v}\n"
            ));
            texts.push(format!(
                "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\n\
                 [axes]\n{key} = [{v}, 1]\n"
            ));
        }
    }
    for t in &texts {
        let r = std::panic::catch_unwind(|| {
            if let Ok(sw) = Sweep::parse(t, "fuzz.toml") {
                let _ = sw.check_size(100, false).map(|_| sw.expand());
            }
        });
        assert!(r.is_ok(), "sweep text panicked:\n{t}");
    }
}

/// Every numeric option of the commands, with extreme and random texts: a clean exit
/// (0, 2, or the command's own code), never a panic (101) or a signal. Each command is
/// pointed at input that ends it fast (a missing file, or a size check).
#[test]
fn random_and_extreme_cli_options_never_panic() {
    let dir = tmp("cli");
    let out = dir.join("out");
    let missing = dir.join("missing.toml");
    let m = s(&missing).to_string();
    let o = s(&out).to_string();
    let options: Vec<(Vec<&str>, &str)> = vec![
        (vec!["run", &m, "--out", &o], "--jobs"),
        (vec!["run", &m, "--out", &o], "--checkpoint-seconds"),
        (vec!["run", &m, "--out", &o], "--max-retries"),
        (vec!["run", &m, "--out", &o], "--audit"),
        (vec!["run", &m, "--out", &o], "--progress-seconds"),
        (vec!["run", &m, "--out", &o], "--max-cases"),
        (vec!["run", &m, "--out", &o], "--max-memory"),
        (vec!["run", &m, "--out", &o], "--shard"),
        (vec!["plan", &m], "--top"),
        (vec!["plan", &m], "--rate"),
        (
            vec!["slurm", &m, "--out", &o, "--shards", "2"],
            "--cpus-per-task",
        ),
        (vec!["slurm", &m, "--out", &o], "--shards"),
        (
            vec!["slurm", &m, "--out", &o, "--shards", "2"],
            "--max-parallel",
        ),
        (
            vec!["slurm", &m, "--out", &o, "--shards", "2"],
            "--max-cases",
        ),
        (
            vec![
                "fit", "--table", &m, "--inputs", "a", "--target", "y", "--out", &o,
            ],
            "--folds",
        ),
        (
            vec![
                "fit", "--table", &m, "--inputs", "a", "--target", "y", "--out", &o,
            ],
            "--interval",
        ),
        (
            vec![
                "fit", "--table", &m, "--inputs", "a", "--target", "y", "--out", &o,
            ],
            "--seed",
        ),
        (
            vec!["case", "nonexistent_scene", "--out", &o],
            "--checkpoint-seconds",
        ),
        (vec!["case", "nonexistent_scene", "--out", &o], "--threads"),
        (
            vec!["case", "nonexistent_scene", "--out", &o],
            "--field-interval",
        ),
    ];
    let mut rng = SplitMix64::new(11);
    let mut tries = 0;
    for (base, option) in &options {
        let mut texts = extreme_texts();
        texts.truncate(18);
        texts.extend(random_texts(&mut rng, 3));
        for t in texts {
            let mut args = base.clone();
            args.push(option);
            args.push(&t);
            let r = ibsweep(&args);
            let all = text(&r);
            assert!(
                r.status.code().is_some_and(|c| c != 101) && !all.contains("panicked"),
                "{} {option} {t:?}: {:?}\n{all}",
                base.join(" "),
                r.status
            );
            tries += 1;
        }
    }
    assert!(tries > 400, "{tries}");
    assert!(!out.join("summary.parquet").exists());
}
