//! Every scene of the thesis builds, runs a few dozen steps on a coarse grid, and writes the
//! observables that apply to it (summary columns, time series, φ(θ), profiles, figure).

use ibsweep::case::{CaseSpec, Outcome, RunOptions, run_case};
use ibsweep::output::read_parquet;
use ibsweep::scene::scene;
use std::sync::atomic::AtomicBool;

fn run_scene(name: &str, sets: &[&str], expect: &[&str]) {
    let mut p = scene(name).unwrap().defaults;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    p.apply_text(&sets).unwrap();
    let spec = CaseSpec {
        scene: name.into(),
        params: p,
    };
    let dir = std::env::temp_dir().join(format!("ibsweep-scene-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let stop = AtomicBool::new(false);
    let (outcome, _) = run_case(
        &spec,
        &spec.id(),
        &dir,
        &RunOptions::default(),
        &stop,
        |_, _| {},
    )
    .unwrap();
    assert!(
        matches!(outcome, Outcome::Finished(_)),
        "{name}: {outcome:?}"
    );
    let s = read_parquet(&dir.join("summary.parquet")).unwrap();
    assert_eq!(s.num_rows(), 1);
    for c in expect {
        assert!(
            s.has_column(c),
            "{name}: summary lacks {c}; has {:?}",
            s.column_names()
        );
    }
    let ts = read_parquet(&dir.join("timeseries.parquet")).unwrap();
    assert!(ts.num_rows() >= 3, "{name}: time series too short");
    assert!(
        dir.join("evolution.png").exists(),
        "{name}: no evolution figure"
    );
    if let Ok(d) = read_parquet(&dir.join("angle_distribution.parquet")) {
        for col in d
            .column_names()
            .into_iter()
            .filter(|c| c.ends_with("fraction"))
        {
            let total: f64 = d.get_f64(col).unwrap().iter().sum();
            assert!((total - 1.0).abs() < 1e-9, "{name}: φ(θ) sums to {total}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tethered_filament_runs() {
    run_scene(
        "tethered_filament",
        &[
            "nx=128",
            "ny=32",
            "N=30",
            "dt=1e-4",
            "t_end=0.01",
            "sample_dt=0.002",
        ],
        &[
            "min_theta_deg",
            "mean_theta_deg",
            "max_length_error_pct",
            "orbit_class",
        ],
    );
}

#[test]
fn free_filament_and_diatom_run() {
    run_scene(
        "free_filament_shear",
        &[
            "nx=128",
            "ny=32",
            "N=14",
            "dt=1e-4",
            "t_end=0.01",
            "sample_dt=0.002",
        ],
        &["tumbling_half_turns", "contraction", "VFF", "t_sb"],
    );
    run_scene(
        "diatom_shear",
        &[
            "nx=256",
            "ny=32",
            "N=20",
            "dt=1e-4",
            "t_end=0.01",
            "sample_dt=0.002",
        ],
        &["t_r", "t_p", "x_displacement"],
    );
}

#[test]
fn two_filaments_run() {
    run_scene(
        "two_filaments_shear",
        &[
            "nx=128",
            "ny=32",
            "N=20",
            "dt=1e-4",
            "t_end=0.01",
            "sample_dt=0.002",
        ],
        &[
            "f1_tumbling_half_turns",
            "f2_tumbling_half_turns",
            "final_separation",
            "f2_orbit_class",
        ],
    );
}

#[test]
fn membrane_and_oscillatory_run() {
    run_scene(
        "membrane",
        &[
            "nx=128",
            "ny=32",
            "N=60",
            "dt=2e-5",
            "t_end=0.002",
            "sample_dt=0.0004",
        ],
        &[
            "flow_rate_ratio",
            "q_bottom",
            "self_excited",
            "length_change_pct",
        ],
    );
    run_scene(
        "oscillatory_tethered",
        &[
            "nx=128",
            "ny=32",
            "N=20",
            "dt=5e-5",
            "t_end=0.01",
            "sample_dt=0.002",
        ],
        &["min_theta_deg", "tumbling_half_turns"],
    );
}

#[test]
fn wavy_channel_runs_and_writes_profiles() {
    for g in ["geometry=CC", "geometry=CT", "geometry=straight"] {
        run_scene(
            "wavy_channel",
            &[
                g,
                "nx=100",
                "ny=25",
                "wall_points=200",
                "t_end=0.02",
                "sample_dt=0.005",
            ],
            &["max_u_crest", "max_u_trough"],
        );
    }
}
