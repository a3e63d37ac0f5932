//! The implicit-force schemes: stable far past the explicit limit, converging at their
//! design order in dt, and resumable bit for bit.

use crate::common;
use ibsweep::accuracy::{Setting, run_setting, shape_error};
use ibsweep::output::frame;

use ibsweep::case::CaseSpec;
use ibsweep::scene::{Params, build, scene};

/// A stiff tethered filament on a coarse grid: 128×32, N = 51 (ds/h = 0.28), Kb = 10.
/// Its explicit limit is 4e-5 (8e-5 fails; `ibsweep stability` and the first test).
fn stiff_tethered(t_end: f64) -> Params {
    let mut p = scene("tethered_filament").unwrap().defaults;
    p.apply_text(&["N=51".into(), "Kb=10".into(), format!("t_end={t_end}")])
        .unwrap();
    p
}

fn setting(dt: f64, scheme: &str) -> Setting {
    Setting::new(128, 32, dt, scheme)
}

/// `run_setting` scales N with ny from the scene's 128 rows; keep N = 51 at ny = 32 by
/// giving the base the thesis's row count.
fn base(t_end: f64) -> Params {
    let mut p = stiff_tethered(t_end);
    p.apply_text(&["N=201".into(), "ny=128".into()]).unwrap();
    p
}

#[test]
fn implicit_schemes_are_stable_at_twenty_times_the_explicit_limit_and_agree_with_explicit() {
    let t_end = 0.32; // 400 steps at dt = 8e-4
    let p = base(t_end);
    let samples: Vec<f64> = (1..=4).map(|i| t_end * i as f64 / 4.0).collect();
    let reference = run_setting(
        &p,
        "tethered_filament",
        &setting(1e-5, "explicit"),
        &samples,
    );
    assert!(reference.ok(), "explicit at 1e-5: {}", reference.status);
    assert_eq!(reference.n_points, 51);
    let too_big = run_setting(
        &p,
        "tethered_filament",
        &setting(8e-5, "explicit"),
        &samples,
    );
    assert!(
        !too_big.ok(),
        "explicit at 8e-5 should be past its limit (the test's premise)"
    );
    for scheme in ["implicit", "implicit_cn"] {
        let r = run_setting(&p, "tethered_filament", &setting(8e-4, scheme), &samples);
        assert!(r.ok(), "{scheme} at dt = 8e-4: {}", r.status);
        let e = shape_error(&r, &reference, 4.0);
        // Shapes within 1 % of the length of the explicit run at a 80× smaller dt.
        assert!(e < 0.01, "{scheme}: shape error {e}");
        assert!(
            r.max_length_error < 0.05,
            "{scheme}: ε {}",
            r.max_length_error
        );
    }
}

/// Error against dt on the same grid (reference: explicit at dt = 2e-6): backward Euler in
/// the force is first order, Crank–Nicolson second.
#[test]
fn implicit_is_first_order_and_implicit_cn_second_order_in_time() {
    let mut p = scene("tethered_filament").unwrap().defaults;
    // N = 51 at 64 rows scales to N = 26 at the 32 rows used here (ds/h = 0.55).
    // The spacing filter is applied after each step (a Lie splitting), which makes any scheme
    // first order in dt with a small constant (implicit_cn here: 4.0e-6, 8.0e-6, 1.7e-5); the
    // schemes' own order is measured without it.
    p.apply_text(&[
        "t_end=0.05".into(),
        "N=51".into(),
        "ny=64".into(),
        "spacing_filter=0".into(),
    ])
    .unwrap();
    let s = |dt, scheme: &str| Setting::new(128, 32, dt, scheme);
    let samples = [0.025, 0.05];
    let reference = run_setting(&p, "tethered_filament", &s(2e-6, "explicit"), &samples);
    assert!(reference.ok());
    for (scheme, lo, hi) in [("implicit", 0.85, 1.2), ("implicit_cn", 1.7, 2.4)] {
        let e: Vec<f64> = [1e-4, 2e-4, 4e-4]
            .iter()
            .map(|&dt| {
                let r = run_setting(&p, "tethered_filament", &s(dt, scheme), &samples);
                shape_error(&r, &reference, 4.0)
            })
            .collect();
        let order = (e[2] / e[0]).log2() / 2.0;
        assert!(
            order > lo && order < hi,
            "{scheme}: errors {e:?}, order {order:.2} not in ({lo}, {hi})"
        );
    }
}

/// Interrupt an implicit run mid-way (checkpoint written on stop), resume it, and compare
/// its outputs with an uninterrupted run bit for bit: the preconditioner is rebuilt where
/// it was built, so GMRES takes the same path.
#[test]
fn interrupted_and_resumed_implicit_case_equals_uninterrupted_bitwise() {
    let mut p = stiff_tethered(0.1);
    p.apply_text(&[
        "nx=128".into(),
        "ny=32".into(),
        "dt=4e-4".into(),
        "scheme=implicit_cn".into(),
        "sample_dt=0.004".into(),
    ])
    .unwrap();
    let spec = CaseSpec {
        scene: "tethered_filament".into(),
        params: p,
    };
    // The solver counters travel in the checkpoint too.
    let (sa, sb) = common::assert_resume_bitwise(&spec, "implicit-resume", 128);
    for col in [
        "implicit_solves",
        "gmres_iterations_mean",
        "preconditioner_builds",
    ] {
        assert_eq!(
            frame::value(&sa, col, 0).unwrap(),
            frame::value(&sb, col, 0).unwrap(),
            "{col}"
        );
    }
}

/// The preconditioner is the dense `I − c·W K` at the points it was built at, LU-factorised,
/// and it ages as the filament moves across cells until the rebuild rule pays for a new one.
/// On a bending, turning filament (128×32, K = 16, Kb = 5e-4, t = 1, ~1000 steps) the aged
/// preconditioner must keep GMRES at ≤ 4 iterations per step on average and ≤ 12 at worst
/// while building far less often than every step, and its trajectory must equal a twin
/// whose preconditioner is rebuilt (fresh dense LU of the exact system) before every step.
/// That twin takes one iteration per solve, which checks that the preconditioner is the
/// system's matrix. Both schemes that use the force solve are run.
#[test]
fn aged_preconditioner_keeps_iterations_low_and_matches_a_fresh_dense_lu() {
    for scheme in ["implicit_cn", "stokes"] {
        let mut p = scene("free_filament_shear").unwrap().defaults;
        p.apply_text(&[
            "nx=128".into(),
            "ny=32".into(),
            "N=13".into(),
            "kernel=peskin".into(),
            "kernel_sigma=0".into(),
            "spacing_filter=8".into(),
            "dt=1e-3".into(),
            "Kb=5e-4".into(),
            format!("scheme={scheme}"),
        ])
        .unwrap();
        let mut aged = build("free_filament_shear", &p).unwrap().sim;
        let mut fresh = build("free_filament_shear", &p).unwrap().sim;
        let start = aged.bodies[0].points.clone();
        let steps = 1000;
        let mut fresh_max = 0;
        for _ in 0..steps {
            aged.step().unwrap();
            fresh.work.implicit = None;
            let before = fresh.implicit_stats.iterations;
            fresh.step().unwrap();
            fresh_max = fresh_max.max(fresh.implicit_stats.iterations - before);
        }
        let s = aged.implicit_stats;
        let mean = s.iterations as f64 / s.solves as f64;
        eprintln!(
            "{scheme}: aged mean {mean:.3}, max {}, builds {}; fresh max {fresh_max}, builds {}",
            s.max_iterations, s.builds, fresh.implicit_stats.builds
        );
        assert_eq!(s.solves, steps);
        assert!(mean <= 4.0, "{scheme}: mean GMRES iterations {mean}");
        assert!(s.max_iterations <= 12, "{scheme}: max {}", s.max_iterations);
        assert!(s.builds * 10 < steps, "{scheme}: {} builds", s.builds);
        assert_eq!(fresh.implicit_stats.builds, steps);
        assert!(
            fresh_max <= 1,
            "{scheme}: a fresh preconditioner took {fresh_max}"
        );
        // The filament moved: its centre point crossed cells.
        let h = aged.grid.hy;
        let (a, f) = (&aged.bodies[0].points, &fresh.bodies[0].points);
        let moved = a
            .iter()
            .zip(&start)
            .map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))
            .fold(0.0f64, f64::max);
        assert!(moved > 2.0 * h, "{scheme}: the filament moved only {moved}");
        let diff = a
            .iter()
            .zip(f)
            .map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))
            .fold(0.0f64, f64::max);
        eprintln!("{scheme}: moved {moved:.4e}, aged − fresh {diff:.3e} (h = {h:.4e})");
        assert!(
            diff < 1e-6 * h,
            "{scheme}: aged − fresh = {diff:e}, h = {h}"
        );
    }
}
