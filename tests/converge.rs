//! `ibsweep converge` and `ibsweep run --audit` through the binary: a 2-case, 2-level ladder
//! writes the long table with every observable of the scene at both levels, and the audit
//! columns of a campaign equal the difference of the fine and coarse runs' own summaries.

use ibsweep::campaign::converge::{OBSERVABLES, base_name, cell_value};
use ibsweep::output::{frame, read_parquet};
use polars::prelude::DataFrame;
use std::path::PathBuf;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

// Tiny grids and a short run: the point is the bookkeeping, not the physics.
const SWEEP: &str = r#"
scene = "two_filaments_shear"
[params]
nx = 32
ny = 8
N = 6
kernel = "peskin"
kernel_sigma = 0.0
spacing_filter = 8.0
scheme = "implicit_cn"
dt = 5.0e-4
t_end = 0.1
sample_dt = 0.01
[axes]
L = [0.2, 0.3]
Kb = [0.1, 1.0]
"#;

fn tmp(name: &str) -> PathBuf {
    crate::common::fresh_dir("converge", name)
}

fn ibsweep(args: &[&str]) {
    let o = Command::new(BIN).args(args).output().expect("ibsweep runs");
    assert!(
        o.status.success(),
        "ibsweep {args:?} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn case_summary(dir: &std::path::Path, id: &str) -> DataFrame {
    read_parquet(&dir.join("cases").join(id).join("summary.parquet")).unwrap()
}

#[test]
fn a_two_case_two_level_ladder_writes_every_observable() {
    let d = tmp("converge");
    let sweep = d.join("s.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let out = d.join("conv");
    ibsweep(&[
        "converge",
        sweep.to_str().unwrap(),
        "--ladder",
        "32x8,64x16",
        "--subset",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "1",
        "--no-figures",
        "--set",
        "seed_c=0.002",
    ]);
    let t = read_parquet(&out.join("converge.parquet")).unwrap();
    for c in ["case_id", "level", "nx", "ny", "observable", "value"] {
        assert!(t.column(c).is_ok(), "converge.parquet lacks {c}");
    }
    let ids = frame::text_values(&t, "case_id").unwrap();
    let obs = frame::text_values(&t, "observable").unwrap();
    let nx = frame::i64_values(&t, "nx")
        .unwrap()
        .into_iter()
        .map(Option::unwrap)
        .collect::<Vec<_>>();
    let value = frame::f64_values(&t, "value").unwrap();
    let mut cases: Vec<&String> = ids.iter().collect();
    cases.sort();
    cases.dedup();
    assert_eq!(cases.len(), 2, "two cases");
    // the subset spans the axes: opposite corners (L, Kb) = (0.2, 0.1) and (0.3, 1.0)
    let labels = frame::text_values(&t, "label").unwrap();
    assert!(
        labels.iter().any(|l| l == "Kb=0.1 L=0.2") && labels.iter().any(|l| l == "Kb=1 L=0.3"),
        "{labels:?}"
    );
    // every observable this scene has (all but the membrane's flow-rate ratio and the
    // diatoms' … t_sb is in every filament summary), for both filaments, on both levels
    let wanted: Vec<&str> = OBSERVABLES
        .iter()
        .copied()
        .filter(|o| *o != "flow_rate_ratio")
        .collect();
    for case in &cases {
        for level_nx in [32, 64] {
            let at: Vec<usize> = (0..t.height())
                .filter(|&i| ids[i] == **case && nx[i] == level_nx)
                .collect();
            for w in &wanted {
                assert!(
                    at.iter().any(|&i| base_name(&obs[i]) == *w),
                    "{w} missing for {case} at nx = {level_nx}"
                );
            }
        }
    }
    // the long table's values are the level runs' own summary values
    let level_dir = out.join("64x16");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(level_dir.join("manifest.json")).unwrap())
            .unwrap();
    let fine_ids: Vec<String> = manifest["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["case_id"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(fine_ids.len(), 2);
    let mut checked = 0;
    for fid in &fine_ids {
        let s = case_summary(&level_dir, fid);
        assert_eq!(frame::i64_values(&s, "nx").unwrap()[0].unwrap(), 64);
        assert_eq!(
            frame::i64_values(&s, "N").unwrap()[0].unwrap(),
            11,
            "N scales with nx: (6 − 1)·2 + 1"
        );
        assert_eq!(
            frame::f64_values(&s, "dt").unwrap()[0],
            2.5e-4,
            "dt ∝ h for implicit_cn"
        );
        assert_eq!(
            frame::f64_values(&s, "seed_c").unwrap()[0],
            0.002,
            "--set reaches every level"
        );
        let (v, _) = cell_value(&frame::value(&s, "f1_min_beta_deg", 0).unwrap());
        let hit = (0..t.height()).any(|i| {
            nx[i] == 64 && obs[i] == "f1_min_beta_deg" && value[i].to_bits() == v.to_bits()
        });
        assert!(hit, "f1_min_beta_deg {v} of {fid} is in the long table");
        checked += 1;
    }
    assert_eq!(checked, 2);
    let md = std::fs::read_to_string(out.join("converge.md")).unwrap();
    assert!(md.contains("## f1_min_beta_deg"));
    assert!(
        md.contains("--set seed_c=0.002"),
        "the title names the override"
    );
    // the tumbling counts and classes are judged against their tolerances, with a verdict
    assert!(
        md.contains("## Tolerances against the next finer level"),
        "{md}"
    );
    assert!(
        md.contains("| f2_tumbling_half_turns | ± 1 | 32x8 → 64x16 |"),
        "{md}"
    );
    assert!(md.contains("f1_orbit_class | ≥ 90 % unchanged"), "{md}");
    assert!(
        md.contains("Cheapest level from which every level meets every tolerance")
            || md.contains(
                "No level of this ladder meets every tolerance against the next finer \
                one at every step"
            ),
        "{md}"
    );
    assert!(out.join("charts").join("f1_min_beta_deg.png").exists());
}

#[test]
fn audit_columns_are_the_difference_of_the_fine_and_coarse_runs() {
    let d = tmp("audit");
    let sweep = d.join("s.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let out = d.join("camp");
    ibsweep(&[
        "run",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "1",
        "--no-figures",
        "--audit",
        "0.5",
    ]);
    let t = read_parquet(&out.join("summary.parquet")).unwrap();
    let audited = frame::bool_values(&t, "audited")
        .unwrap()
        .into_iter()
        .map(Option::unwrap)
        .collect::<Vec<_>>();
    assert_eq!(
        audited.iter().filter(|a| **a).count(),
        2,
        "⌈0.5 × 4⌉ cases audited"
    );
    let map: std::collections::BTreeMap<String, String> = serde_json::from_str(
        &std::fs::read_to_string(out.join("audit").join("audit.json")).unwrap(),
    )
    .unwrap();
    let ids = frame::text_values(&t, "case_id").unwrap();
    let mut compared = 0;
    for (i, id) in ids.iter().enumerate() {
        assert_eq!(audited[i], map.contains_key(id));
        if !audited[i] {
            assert!(frame::is_null(&t, "audit_f1_min_beta_deg", i).unwrap());
            continue;
        }
        let coarse = case_summary(&out, id);
        let fine = case_summary(&out.join("audit"), &map[id]);
        assert_eq!(frame::i64_values(&fine, "nx").unwrap()[0].unwrap(), 64);
        for col in [
            "f1_min_beta_deg",
            "f2_contraction",
            "final_separation",
            "min_body_gap",
            "f1_tumbling_half_turns",
        ] {
            let c = cell_value(&frame::value(&coarse, col, 0).unwrap()).0;
            let f = cell_value(&frame::value(&fine, col, 0).unwrap()).0;
            let a = frame::f64_values(&t, &format!("audit_{col}")).unwrap()[i];
            assert_eq!(a.to_bits(), (f - c).to_bits(), "{col}: {a} vs {f} − {c}");
            compared += 1;
        }
        let class = frame::text_values(&t, "audit_f1_orbit_class").unwrap()[i].clone();
        let (cc, fc) = (
            frame::text_values(&coarse, "f1_orbit_class").unwrap()[0].clone(),
            frame::text_values(&fine, "f1_orbit_class").unwrap()[0].clone(),
        );
        assert_eq!(
            class,
            if cc == fc {
                "same".to_string()
            } else {
                format!("{cc}→{fc}")
            }
        );
    }
    assert_eq!(compared, 10);
    // status and export carry the verdict
    let o = Command::new(BIN)
        .args(["status", out.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("Audit: 2 of 4 cases"), "{text}");
    let o = Command::new(BIN)
        .args([
            "export",
            out.to_str().unwrap(),
            "--out",
            d.join("e.csv").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("Verdict:"));
}

#[test]
fn refine_n_writes_the_knob_column_and_a_budget_row_per_observable() {
    let d = tmp("refine");
    let sweep = d.join("s.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let out = d.join("conv");
    ibsweep(&[
        "converge",
        sweep.to_str().unwrap(),
        "--ladder",
        "32x8,64x16",
        "--refine",
        "N=6,9",
        "--subset",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "1",
        "--no-figures",
    ]);
    let t = read_parquet(&out.join("converge.parquet")).unwrap();
    let knob = frame::text_values(&t, "knob").unwrap();
    let setting = frame::text_values(&t, "setting").unwrap();
    assert!(knob.iter().any(|k| k == "h") && knob.iter().any(|k| k == "N"));
    // the N knob's rows ran at the sweep's grid with N as given, both cases at both values
    let ids = frame::text_values(&t, "case_id").unwrap();
    let nx = frame::i64_values(&t, "nx")
        .unwrap()
        .into_iter()
        .map(Option::unwrap)
        .collect::<Vec<_>>();
    for (s, n) in [("N=6", 2), ("N=9", 2)] {
        let mut c: Vec<&String> = (0..t.height())
            .filter(|&i| setting[i] == s)
            .map(|i| &ids[i])
            .collect();
        c.sort();
        c.dedup();
        assert_eq!(c.len(), n, "{s}");
        assert!((0..t.height()).all(|i| setting[i] != s || nx[i] == 32));
    }
    // the N=6 level is the ladder's 32x8 level: copied, not rerun, so the values agree
    let obs = frame::text_values(&t, "observable").unwrap();
    let value = frame::f64_values(&t, "value").unwrap();
    for i in (0..t.height()).filter(|&i| setting[i] == "N=6") {
        let j = (0..t.height())
            .find(|&j| setting[j] == "32x8" && ids[j] == ids[i] && obs[j] == obs[i])
            .unwrap();
        assert!(value[i].to_bits() == value[j].to_bits() || value[i].is_nan());
    }
    let md = std::fs::read_to_string(out.join("converge.md")).unwrap();
    assert!(md.contains("## Error budget"), "{md}");
    assert!(md.contains("| observable | h | N | dominant |"), "{md}");
    let budget = &md[md.find("## Error budget").unwrap()..md.find("# Knob `h`").unwrap()];
    let mut columns: Vec<&String> = obs.iter().collect();
    columns.sort();
    columns.dedup();
    for c in columns {
        let row = budget
            .lines()
            .find(|l| l.starts_with(&format!("| {c} |")))
            .unwrap_or_else(|| panic!("no budget row for {c}:\n{budget}"));
        // one cell per knob and the dominant knob
        assert_eq!(row.matches('|').count(), 5, "{row}");
    }
    assert!(
        md.contains("# Knob `N`") && md.contains("### f1_min_beta_deg"),
        "{md}"
    );
}
