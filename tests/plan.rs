//! `ibsweep plan` through the binary: with no calibration of this machine it gives the shipped
//! reference calibration scaled by a probe of this machine, and says so; a sweep past
//! --max-cases (with --force) is planned without building every case.

use ibsweep::campaign::cost::{Reference, work_of};
use ibsweep::campaign::sweep::Sweep;
use std::path::PathBuf;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

fn tmp(name: &str) -> PathBuf {
    crate::common::fresh_dir("plan", name)
}

fn plan_json(args: &[&str], calibration: &std::path::Path) -> serde_json::Value {
    let o = Command::new(BIN)
        .env("IBSWEEP_CALIBRATION", calibration)
        .arg("plan")
        .args(args)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn without_a_calibration_plan_scales_the_reference_by_the_probe_and_says_so() {
    let dir = tmp("probe");
    let missing = dir.join("no-such-calibration.json");
    let sweep = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sweeps/quick.toml");
    let v = plan_json(&[sweep.to_str().unwrap()], &missing);
    assert_eq!(v["rate_source"], "reference scaled by probe", "{v:#}");
    assert!(
        v["rate_detail"]
            .as_str()
            .unwrap()
            .contains("bench --calibrate"),
        "{}",
        v["rate_detail"]
    );
    // the probe's ratio is its CPU seconds over the reference machine's
    let probe = &v["probe"];
    let (cpu, reference_cpu) = (
        probe["cpu_seconds"].as_f64().unwrap(),
        probe["reference_cpu_seconds"].as_f64().unwrap(),
    );
    let ratio = probe["ratio"].as_f64().unwrap();
    assert!(cpu > 0.0 && (ratio - cpu / reference_cpu).abs() < 1e-12 * ratio);
    // and the estimate is the reference model at that ratio, case by case
    let reference = Reference::shipped().unwrap();
    assert!((reference.probe.cpu_seconds - reference_cpu).abs() < 1e-12);
    let model = reference.scaled(cpu);
    let want: f64 = Sweep::load(&sweep)
        .unwrap()
        .expand()
        .unwrap()
        .iter()
        .map(|c| model.seconds(&work_of(c)).unwrap())
        .sum();
    let got = v["cpu_seconds_left_estimate"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
    // the unscaled reference would differ by the ratio (unless this is the reference machine)
    let unscaled: f64 = want / ratio;
    assert!((got - unscaled * ratio).abs() < 1e-9 * got);
    // a local calibration wins, and says so
    let local = model.scaled(2.0);
    local.save(&dir.join("local.json")).unwrap();
    let v = plan_json(&[sweep.to_str().unwrap()], &dir.join("local.json"));
    assert_eq!(v["rate_source"], "local calibration");
    assert!(v["probe"].is_null());
    let twice = v["cpu_seconds_left_estimate"].as_f64().unwrap();
    assert!(
        (twice - 2.0 * want).abs() < 1e-9 * twice,
        "{twice} vs {want}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_past_the_validation_limit_is_planned_from_a_sample_of_built_cases() {
    let dir = tmp("large");
    // 3 × 100 × 100 = 30 000 cases, past `plan`'s 10 000 built one by one
    let text = r#"
scene = "membrane"
[params]
nx = 64
ny = 16
N = 20
kernel = "peskin"
kernel_sigma = 0.0
t_end = 0.1
dt = 0.001
[axes]
L = [0.75, 1.0, 1.25]
Kb = { logspace = [-1, 1, 100] }
Hy = { linspace = [0.3, 0.7, 100] }
"#;
    let sweep = dir.join("large.toml");
    std::fs::write(&sweep, text).unwrap();
    let cal = dir.join("none.json");
    let s = sweep.to_str().unwrap();
    let v = plan_json(&[s, "--force", "--rate", "1e7"], &cal);
    assert_eq!(v["cases"], 30_000);
    let built = v["cases_built"].as_u64().unwrap();
    assert!((1_000..=1_002).contains(&built), "{built}");
    // every case is costed: 64·16 cells × 100 steps each
    let cost = v["cost_cell_steps_left"].as_f64().unwrap();
    assert!(
        (cost - 30_000.0 * 64.0 * 16.0 * 100.0).abs() < 1e-6 * cost,
        "{cost}"
    );
    let ids: std::collections::BTreeSet<&str> = v["table"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["case_id"].as_str().unwrap())
        .collect();
    assert_eq!(ids.len(), 30_000);
    // a sampled case that does not build is still an error naming it (Hy = 0.3 … 1.5: the
    // higher ones put the membrane above the channel)
    std::fs::write(&sweep, text.replace("0.3, 0.7, 100", "0.3, 1.5, 100")).unwrap();
    let o = Command::new(BIN)
        .env("IBSWEEP_CALIBRATION", &cal)
        .args(["plan", s, "--force", "--rate", "1e7"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("case ") && err.contains("Hy="),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
