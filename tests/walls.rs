//! Sloped target-point walls stay steady: the wavy channel's max u, once developed, does not
//! drift (issue 20 item 2). Without the zig-zag filter the unresolved point-to-point mode of
//! the wall displacement grows for the whole run and max u drifts; the same short, coarse case
//! is run both ways so the test also shows it can tell the two apart.

use ibsweep::case::{CaseSpec, Outcome, RunOptions, run_case};
use ibsweep::output::frame;
use ibsweep::output::read_parquet;
use ibsweep::scene::scene;
use std::sync::atomic::AtomicBool;

/// max u at times `at` of a coarse CC wavy channel (Re = 1, points h/2 apart like the
/// thesis's 501 on 250 cells) with the given `wall_filter`.
fn max_u_series(wall_filter: &str, at: &[f64]) -> Vec<f64> {
    let mut p = scene("wavy_channel").unwrap().defaults;
    let sets: Vec<String> = [
        "geometry=CC",
        "A=0.1",
        "WL=1.0",
        "Re=1",
        "nx=125",
        "ny=50",
        "wall_points=251",
        "t_end=4",
        "sample_dt=0.05",
        &format!("wall_filter={wall_filter}"),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    p.apply_text(&sets).unwrap();
    let spec = CaseSpec {
        scene: "wavy_channel".into(),
        params: p,
    };
    let dir = std::env::temp_dir().join(format!(
        "ibsweep-walls-{wall_filter}-{}",
        std::process::id()
    ));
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
    assert!(matches!(outcome, Outcome::Finished(_)), "{outcome:?}");
    let ts = read_parquet(&dir.join("timeseries.parquet")).unwrap();
    let t = frame::f64_values(&ts, "t").unwrap();
    let u = frame::f64_values(&ts, "max_u").unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    at.iter()
        .map(|&want| {
            let k = (0..t.len())
                .min_by(|&a, &b| (t[a] - want).abs().total_cmp(&(t[b] - want).abs()))
                .unwrap();
            assert!((t[k] - want).abs() < 1e-6, "no sample at t = {want}");
            u[k]
        })
        .collect()
}

#[test]
fn sloped_wall_max_velocity_is_steady_with_the_filter() {
    // Developed by t = 1 at Re = 1 (viscous time across the gap ≈ 0.03).
    let at = [1.0, 4.0];
    let rel = |u: &[f64]| (u[1] - u[0]).abs() / u[0];
    let filtered = rel(&max_u_series("4", &at));
    let thesis = rel(&max_u_series("0", &at));
    eprintln!("max u change t = 1 → 4: filtered {filtered:.3e}, unfiltered {thesis:.3e}");
    assert!(filtered <= 1e-3, "filtered wall drifts by {filtered:.3e}");
    assert!(
        thesis > 5.0 * filtered.max(1e-5),
        "the unfiltered wall should drift visibly here ({thesis:.3e} vs {filtered:.3e})"
    );
}

/// The zig-zag filter's cut-off is in kernel widths: `wall_filter`·hx with Peskin's kernel,
/// `wall_filter`·σ with the Gaussian. Refining the grid at a fixed σ keeps the same wall
/// modes (50 of 501 points' at σ = 0.02, cut-off 0.08), where the 4-point kernel's cut-off
/// halves with hx (62 → 125 modes kept).
#[test]
fn wall_filter_cutoff_is_in_kernel_widths() {
    use ibsweep::body::BodyKind;
    let kept = |sets: &[&str]| {
        let b = ibsweep::verify::ib::scene_with("wavy_channel", sets);
        match &b.sim.bodies[0].kind {
            BodyKind::Wall(w) => w.filter_modes,
            _ => panic!("the first body is the bottom wall"),
        }
    };
    assert_eq!(kept(&["nx=250", "ny=100"]), Some(62));
    assert_eq!(kept(&["nx=500", "ny=200"]), Some(125));
    let g = ["kernel=gaussian", "kernel_sigma=0.02"];
    assert_eq!(kept(&[&["nx=250", "ny=100"][..], &g].concat()), Some(50));
    assert_eq!(kept(&[&["nx=500", "ny=200"][..], &g].concat()), Some(50));
}
