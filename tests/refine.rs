//! `ibsweep refine`: proposals gather at a known class boundary, are reproducible with a
//! seed, and the cases they add run, resume and merge into the campaign like any others.

use ibsweep::campaign::refine::{Label, Point, RefineOptions, propose};
use ibsweep::output::frame;
use ibsweep::output::read_parquet;
use ibsweep::scene::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

/// 3 K × 16 Kb (log-spaced over 4 decades), "bent" below Kb*(K) = 1e-3·(K/10)², the shape of
/// a bending onset whose threshold rises with the shear rate.
fn synthetic() -> (Vec<Point>, Vec<Label>, f64) {
    let kbs: Vec<f64> = (0..16)
        .map(|i| 10f64.powf(-4.0 + 4.0 * i as f64 / 15.0))
        .collect();
    let spacing = 4.0 / 15.0; // decades
    let mut points = Vec::new();
    let mut labels = Vec::new();
    for &k in &[10.0, 16.0, 32.0] {
        for &kb in &kbs {
            let mut values = BTreeMap::new();
            values.insert("K".to_string(), Value::Float(k));
            values.insert("Kb".to_string(), Value::Float(kb));
            points.push(Point {
                id: format!("{k}/{kb}"),
                values,
                round: 0,
            });
            labels.push(Label::Class(
                if kb < onset(k) { "bent" } else { "rigid" }.into(),
            ));
        }
    }
    (points, labels, spacing)
}

fn onset(k: f64) -> f64 {
    1e-3 * (k / 10.0).powi(2)
}

fn num(v: &Value) -> f64 {
    match v {
        Value::Float(x) => *x,
        Value::Int(i) => *i as f64,
        other => panic!("not a number: {other:?}"),
    }
}

#[test]
fn proposals_gather_within_one_grid_spacing_of_the_boundary() {
    let (points, labels, spacing) = synthetic();
    let varying = vec!["K".to_string(), "Kb".to_string()];
    let opts = RefineOptions {
        budget: 20,
        ..RefineOptions::default()
    };
    let proposals = propose(&points, &labels, &varying, &opts).unwrap();
    assert_eq!(proposals.len(), 20, "the budget is used: {proposals:?}");
    let near = proposals
        .iter()
        .filter(|p| {
            let (k, kb) = (num(&p.values["K"]), num(&p.values["Kb"]));
            (kb.log10() - onset(k).log10()).abs() <= spacing
        })
        .count();
    eprintln!(
        "{near} of {} proposals within one grid spacing of the boundary",
        proposals.len()
    );
    assert!(
        near as f64 >= 0.8 * proposals.len() as f64,
        "{near} of {} proposals within one grid spacing of the boundary: {proposals:#?}",
        proposals.len()
    );
    // none repeats an existing case or another proposal
    let mut keys: Vec<String> = points
        .iter()
        .map(|p| format!("{:?}", p.values))
        .chain(proposals.iter().map(|p| format!("{:?}", p.values)))
        .collect();
    let n = keys.len();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), n, "duplicate cases proposed");
}

#[test]
fn refine_is_reproducible_with_a_seed() {
    let (points, labels, _) = synthetic();
    let varying = vec!["K".to_string(), "Kb".to_string()];
    let opts = RefineOptions {
        budget: 12,
        seed: 7,
        ensemble_share: 0.5,
        ..RefineOptions::default()
    };
    let a = propose(&points, &labels, &varying, &opts).unwrap();
    let b = propose(&points, &labels, &varying, &opts).unwrap();
    assert_eq!(a, b);
    assert!(
        a.iter().any(|p| matches!(
            p.reason,
            ibsweep::campaign::refine::Reason::Disagreement { .. }
        )),
        "the ensemble share is used: {a:?}"
    );
}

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
    crate::common::fresh_dir("refine", name)
}

fn ibsweep(args: &[&str]) -> String {
    let out = Command::new(BIN).args(args).output().expect("ibsweep runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "ibsweep {args:?} failed:\n{text}");
    text
}

fn ids(out: &Path) -> Vec<String> {
    let t = read_parquet(&out.join("summary.parquet")).unwrap();
    let mut v = frame::text_values(&t, "case_id").unwrap();
    v.sort();
    v
}

#[test]
fn added_cases_run_resume_and_merge_like_any_others() {
    let dir = tmp("refine-merge");
    let sweep = dir.join("s.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let camp = dir.join("c");
    let (s, c) = (sweep.to_str().unwrap(), camp.to_str().unwrap());
    let common = ["--jobs", "1", "--no-figures"];
    ibsweep(&[&["run", s, "--out", c][..], &common].concat());
    let before = ids(&camp);
    assert_eq!(before.len(), 2);
    let first = std::fs::metadata(camp.join("cases").join(&before[0]).join("summary.parquet"))
        .unwrap()
        .modified()
        .unwrap();

    let refined = dir.join("r.toml");
    let r = refined.to_str().unwrap();
    let text = ibsweep(&[
        "refine",
        c,
        "--target",
        "final_separation",
        "--budget",
        "1",
        "--out",
        r,
    ]);
    assert!(text.contains("1 proposed"), "{text}");
    let sweep_text = std::fs::read_to_string(&refined).unwrap();
    assert!(sweep_text.contains("[[cases]]") && sweep_text.contains("round = 1"));

    // run the refined sweep on the same folder: only the new case runs, the summary grows
    let text = ibsweep(&[&["run", r, "--out", c][..], &common].concat());
    assert!(text.contains("2 already done, 1 finished now"), "{text}");
    let after = ids(&camp);
    assert_eq!(after.len(), 3);
    assert!(before.iter().all(|id| after.contains(id)));
    let again = std::fs::metadata(camp.join("cases").join(&before[0]).join("summary.parquet"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(first, again, "a finished case was recomputed");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(camp.join("manifest.json")).unwrap())
            .unwrap();
    let rounds: Vec<u64> = manifest["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["round"].as_u64())
        .collect();
    assert_eq!(rounds, vec![1], "the manifest marks the added case");

    // an added case without its done marker (as after a crash) is taken up again by `run`
    let new_id = after.iter().find(|id| !before.contains(id)).unwrap();
    let new_dir = camp.join("cases").join(new_id);
    let summary_before = read_parquet(&new_dir.join("summary.parquet")).unwrap();
    std::fs::remove_file(new_dir.join("summary.parquet")).unwrap();
    let text = ibsweep(&[&["run", r, "--out", c][..], &common].concat());
    assert!(text.contains("2 already done, 1 finished now"), "{text}");
    let summary_after = read_parquet(&new_dir.join("summary.parquet")).unwrap();
    assert_eq!(
        frame::f64_values(&summary_before, "final_separation").unwrap(),
        frame::f64_values(&summary_after, "final_separation").unwrap(),
        "the rerun added case gives the same result"
    );

    // --rounds alternates refine and run until the budget is spent
    let text = ibsweep(
        &[
            &[
                "refine",
                c,
                "--target",
                "final_separation",
                "--budget",
                "2",
                "--rounds",
                "2",
                "--out",
                r,
            ][..],
            &common,
        ]
        .concat(),
    );
    assert!(text.contains("2 cases added"), "{text}");
    assert_eq!(ids(&camp).len(), 5);

    // the regime map draws the three added cases as their own category
    let png = dir.join("regime.png");
    let text = ibsweep(&[
        "plot",
        "regime",
        camp.join("summary.parquet").to_str().unwrap(),
        "--x",
        "Kb",
        "--class",
        "f1_orbit_class",
        "--logx",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(
        text.contains("3 cases added by `ibsweep refine`") && text.contains("(refined)"),
        "{text}"
    );
    assert!(png.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
