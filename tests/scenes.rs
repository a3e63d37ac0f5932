//! Every scene of the thesis builds, runs on a coarse grid, writes the observables that apply
//! to it (summary columns, time series, φ(θ), profiles, figure), and gets its physics right
//! in at least one way that can fail: Poiseuille speeds against the analytic values, the
//! Jeffery rotation rate in shear, the symmetry of centred placements, the flow-rate split
//! past a membrane, the oscillatory driving, the tethered filament's alignment.

use crate::common;

use common::ScratchDir;
use ibsweep::case::{CaseSpec, Outcome, RunOptions, run_case};
use ibsweep::output::{frame, read_parquet};
use ibsweep::scene::scene;
use polars::prelude::DataFrame;
use std::sync::atomic::AtomicBool;

/// What a finished run wrote.
struct Run {
    summary: DataFrame,
    series: DataFrame,
    profiles: Option<DataFrame>,
}

impl Run {
    fn col(&self, c: &str) -> Vec<f64> {
        frame::f64_values(&self.series, c).unwrap().to_vec()
    }
    fn summary(&self, c: &str) -> f64 {
        frame::f64_values(&self.summary, c).unwrap()[0]
    }
}

/// Run scene `name` with overrides `sets` (figures off unless `figure`); the summary must
/// have the columns `expect`.
fn run_scene(name: &str, sets: &[&str], expect: &[&str], figure: bool) -> Run {
    let mut p = scene(name).unwrap().defaults;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    p.apply_text(&sets).unwrap();
    let spec = CaseSpec {
        scene: name.into(),
        params: p,
    };
    let scratch = ScratchDir::new(&format!("scene-{name}-{}", spec.id()));
    let dir = scratch.path();
    let stop = AtomicBool::new(false);
    let opts = RunOptions {
        figures: figure,
        ..RunOptions::default()
    };
    let (outcome, _) = run_case(&spec, &spec.id(), dir, &opts, &stop, |_, _| {}).unwrap();
    assert!(
        matches!(outcome, Outcome::Finished(_)),
        "{name}: {outcome:?}"
    );
    let summary = read_parquet(&dir.join("summary.parquet")).unwrap();
    assert_eq!(summary.height(), 1);
    for c in expect {
        assert!(
            summary.column(c).is_ok(),
            "{name}: summary lacks {c}; has {:?}",
            frame::column_names(&summary)
        );
    }
    let series = read_parquet(&dir.join("timeseries.parquet")).unwrap();
    assert!(series.height() >= 3, "{name}: time series too short");
    assert_eq!(dir.join("evolution.png").exists(), figure, "{name}: figure");
    if let Ok(d) = read_parquet(&dir.join("angle_distribution.parquet")) {
        for col in frame::column_names(&d)
            .into_iter()
            .filter(|c| c.ends_with("fraction"))
        {
            let total: f64 = frame::f64_values(&d, &col).unwrap().iter().sum();
            assert!((total - 1.0).abs() < 1e-9, "{name}: φ(θ) sums to {total}");
        }
    }
    let profiles = read_parquet(&dir.join("profiles.parquet")).ok();
    Run {
        summary,
        series,
        profiles,
    }
}

/// The scene `name` built from the registry with `sets`, stepped to its `t_end`: the mean
/// of u at the two cell centres either side of mid-height, on the u face nearest `x`, after
/// every step (t, u).
fn mid_height_u(name: &str, sets: &[&str], x: f64) -> Vec<(f64, f64)> {
    let mut p = scene(name).unwrap().defaults;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    p.apply_text(&sets).unwrap();
    let t_end = p.f64("t_end").unwrap();
    let mut sim = ibsweep::scene::build(name, &p).unwrap().sim;
    let (nx, ny) = (sim.grid.nx, sim.grid.ny);
    let i = ((x / sim.grid.hx).round() as usize) % nx;
    let mut out = Vec::new();
    while sim.time() < t_end - 1e-12 {
        sim.step().unwrap();
        let u = &sim.fluid_state.vel.u;
        out.push((
            sim.time(),
            0.5 * (u[(ny / 2 - 1) * nx + i] + u[(ny / 2) * nx + i]),
        ));
    }
    out
}

/// Largest |a − b| over two series.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The filament, pinned at its leading edge at 45°, turns towards the flow at every sample.
#[test]
fn tethered_filament_turns_towards_the_flow() {
    let r = run_scene(
        "tethered_filament",
        &["nx=128", "ny=32", "N=14", "t_end=0.2", "sample_dt=0.02"],
        &[
            "min_theta_deg",
            "mean_theta_deg",
            "max_length_error_pct",
            "orbit_class",
        ],
        true,
    );
    let theta = r.col("theta_deg");
    assert!((theta[0] - 45.0).abs() < 1e-9, "θ(0) = {}", theta[0]);
    for w in theta.windows(2) {
        assert!(w[1] < w[0], "θ must fall at every sample: {theta:?}");
    }
    let last = theta[theta.len() - 1];
    eprintln!("tethered: θ(0.2) = {last:.3}°");
    assert!(last < 40.0, "θ(0.2) = {last}° has hardly turned");
}

/// Jeffery: a rod at ±45° to simple shear of rate K turns at −K/2 whatever its aspect ratio
/// (dθ/dt = −K(r² sin²θ + cos²θ)/(r² + 1)). A stiff filament at −45° in the scene's shear
/// (K = 16: −8 rad/s) must turn clockwise at that rate within 10 % (confinement, Re = 0.1
/// and its flexibility account for a few percent).
#[test]
fn free_filament_turns_at_the_jeffery_rate() {
    let r = run_scene(
        "free_filament_shear",
        &[
            "nx=128",
            "ny=32",
            "N=14",
            // the scene's fixed-width Gaussian, widened to σ = h on this grid
            "kernel_sigma=0.015625",
            "Kb=1",
            "angle=-45",
            "t_end=0.01",
            "sample_dt=0.002",
        ],
        &["tumbling_half_turns", "contraction", "VFF", "t_sb"],
        true,
    );
    let (t, theta) = (r.col("t"), r.col("theta_deg"));
    let rate = (theta[1] - theta[0]).to_radians() / (t[1] - t[0]);
    let k = 16.0;
    eprintln!(
        "free filament: dθ/dt = {rate:.3} rad/s at −45° (Jeffery {})",
        -0.5 * k
    );
    assert!(
        (rate / (-0.5 * k) - 1.0).abs() < 0.1,
        "dθ/dt = {rate:.3} rad/s at −45°, Jeffery −K/2 = {}",
        -0.5 * k
    );
}

/// A straight chain centred in the channel (no seed shape) is point-symmetric with the shear
/// flow about its centre, so its centroid stays put (to round-off) while it turns clockwise.
#[test]
fn a_centred_diatom_keeps_its_centre_and_turns_clockwise() {
    let r = run_scene(
        "diatom_shear",
        &[
            "nx=256",
            "ny=32",
            "N=20",
            "scheme=implicit_cn",
            "dt=2e-3",
            "t_end=0.4",
            "sample_dt=0.04",
        ],
        &["t_r", "t_p", "x_displacement"],
        true,
    );
    for c in ["x_displacement", "y_displacement"] {
        let d = r.summary(c);
        eprintln!("diatom: {c} = {d:e}");
        assert!(d.abs() < 1e-10, "{c} = {d:e} breaks the point symmetry");
    }
    let theta = r.col("theta_deg");
    assert!(
        theta[theta.len() - 1] < theta[0] - 0.1,
        "θ {theta:?} should fall (clockwise in du/dy > 0)"
    );
}

/// Two filaments placed symmetrically about the channel centre (no seed shape) stay each
/// other's image under a half turn: equal angles, opposite displacements, to round-off.
#[test]
fn two_filaments_placed_symmetrically_stay_images_of_each_other() {
    let r = run_scene(
        "two_filaments_shear",
        &[
            "nx=128",
            "ny=32",
            "N=14",
            // the scene's fixed-width Gaussian, widened to σ = h on this grid, and its
            // contact range beyond that σ's 5σ reach
            "kernel_sigma=0.015625",
            "contact_range=0.08",
            "seed_c=0",
            "t_end=0.05",
            "sample_dt=0.005",
        ],
        &[
            "f1_tumbling_half_turns",
            "f2_tumbling_half_turns",
            "final_separation",
            "f2_orbit_class",
        ],
        true,
    );
    let d = max_diff(&r.col("f1_theta_deg"), &r.col("f2_theta_deg"));
    eprintln!("two filaments: max |θ1 − θ2| = {d:e}°");
    assert!(d < 1e-8, "θ1 − θ2 reaches {d:e}°");
    // centroids mirror about (Lx/2, Ly/2) = (1, 0.25)
    for (c, centre) in [("centroid_x", 1.0), ("centroid_y", 0.25)] {
        let a = r.col(&format!("f1_{c}"));
        let b: Vec<f64> = r
            .col(&format!("f2_{c}"))
            .iter()
            .map(|v| 2.0 * centre - v)
            .collect();
        let d = max_diff(&a, &b);
        assert!(d < 1e-10, "{c}: f1 and the image of f2 differ by {d:e}");
    }
    let theta = r.col("f1_theta_deg");
    assert!(theta[theta.len() - 1] < theta[0], "θ {theta:?} should fall");
}

/// A membrane at mid-height (no bump) is the mirror image of itself: equal flow above and
/// below, its middle stays at 0.5. Moved to Hy = 0.25 it splits the flow unequally: in the
/// developed part each gap is a Poiseuille channel, so Q ∝ gap³ and Q_bottom/Q_top → 1/27;
/// the membrane's width (the default Gaussian's σ = 1/32, σ = h on this grid) narrows both
/// gaps, so the ratio is only required to be within a factor 2 of 1/27.
#[test]
fn membrane_splits_the_flow_by_its_gaps() {
    let sets = ["nx=128", "ny=32", "N=26", "t_end=0.2", "sample_dt=0.02"];
    let mid = run_scene(
        "membrane",
        &sets,
        &[
            "flow_rate_ratio",
            "q_bottom",
            "self_excited",
            "length_change_pct",
        ],
        true,
    );
    let d = max_diff(&mid.col("q_bottom"), &mid.col("q_top"));
    assert!(d < 1e-10, "Hy = 0.5: q_bottom − q_top reaches {d:e}");
    let y = mid.col("membrane_y_mid");
    assert!(max_diff(&y, &vec![0.5; y.len()]) < 1e-10, "y_mid {y:?}");
    let mut low = sets.to_vec();
    low.push("Hy=0.25");
    let low = run_scene("membrane", &low, &["flow_rate_ratio"], false);
    let (qb, qt) = (low.col("q_bottom"), low.col("q_top"));
    let ratio = qb[qb.len() - 1] / qt[qt.len() - 1];
    eprintln!("membrane: Hy = 0.5 max |q_b − q_t| = {d:e}; Hy = 0.25 Q_b/Q_t = {ratio:.4}");
    assert!(
        (0.5 / 27.0..2.0 / 27.0).contains(&ratio),
        "Hy = 0.25: Q_bottom/Q_top = {ratio:.4}, developed gaps give 1/27 = {:.4}",
        1.0 / 27.0
    );
}

/// The grid-free `stokeslet` scheme has no fluid state to cut (its velocity field is the
/// initial flow), so the membrane's flow rates come from its blobs' velocity across the
/// section: at Hy = 0.25 they split the flow as IB `stokes` does on the same grid's heights,
/// within 5 % at t = 0.2 (measured 2.8 %). Before, it reported the initial flow's ratio,
/// and with the rotation projection on the pinned membrane it took the load up over ≈ 0.2
/// (0.0703 against 0.0236 at t = 0.2).
#[test]
fn grid_free_membrane_splits_the_flow_like_ib() {
    let ratio = |scheme: &str| {
        let sets = [
            "nx=128",
            "ny=32",
            "N=26",
            "t_end=0.2",
            "sample_dt=0.02",
            "Hy=0.25",
            scheme,
        ];
        let r = run_scene("membrane", &sets, &["flow_rate_ratio"], false);
        let (qb, qt) = (r.col("q_bottom"), r.col("q_top"));
        qb[qb.len() - 1] / qt[qt.len() - 1]
    };
    let (grid_free, ib) = (ratio("scheme=stokeslet"), ratio("scheme=stokes"));
    eprintln!("membrane Hy = 0.25, Q_b/Q_t: stokeslet {grid_free:.5}, IB stokes {ib:.5}");
    assert!(
        ((grid_free - ib) / ib).abs() < 0.05,
        "stokeslet {grid_free:.5} against IB stokes {ib:.5}"
    );
    assert!(grid_free < 2.0 / 27.0, "stokeslet ratio {grid_free:.5}");
}

/// From rest, g(t) = (12/Re)·sin(π·St·t) accelerates the core of the channel as
/// u(t) = (12/Re)(1 − cos π St t)/(π St) while viscosity has not reached it (Re = 50,
/// (Ly/2)²/ν = 50 ≫ t). At mid-height half a channel from the filament (x = 0) the speed
/// follows that within 2 % after the first 10 steps. The clamped filament bends downstream.
#[test]
fn oscillatory_driving_accelerates_the_core_and_bends_the_filament_downstream() {
    let sets = [
        "nx=256",
        "ny=64",
        "N=20",
        "scheme=implicit",
        "dt=1e-3",
        "t_end=0.3",
        "sample_dt=0.03",
    ];
    let (re, st) = (50.0, 0.5);
    let w = std::f64::consts::PI * st;
    let mut worst = 0.0f64;
    for (t, u) in mid_height_u("oscillatory_tethered", &sets, 0.0)
        .into_iter()
        .skip(10)
    {
        let core = 12.0 / re * (1.0 - (w * t).cos()) / w;
        worst = worst.max((u / core - 1.0).abs());
        assert!(
            (u / core - 1.0).abs() < 0.02,
            "t = {t}: u = {u:e} in the core, inviscid {core:e}"
        );
    }
    let r = run_scene(
        "oscillatory_tethered",
        &sets,
        &["min_theta_deg", "tumbling_half_turns"],
        true,
    );
    let tip = r.col("tip_x");
    eprintln!(
        "oscillatory: core speed within {:.3} % of inviscid; tip x − x0 = {:e}",
        100.0 * worst,
        tip[tip.len() - 1] - 4.0
    );
    assert!(
        tip[tip.len() - 1] > 4.0,
        "tip x {tip:?} should move downstream of x0 = 4"
    );
    let theta = r.col("theta_deg");
    assert!(theta[theta.len() - 1] < 90.0, "θ {theta:?}");
}

/// Straight walls at y = 0.25 and 0.75 split the channel into three Poiseuille channels;
/// from rest at Re = 1 they are developed by t = 0.2 (slowest mode e^{−π²νt/H²} = 4e-4).
/// Their centreline speeds are (12/Re)·H²/(8ν) (0.375 in the middle, 0.09375 outside) for
/// a gap H narrowed by the IB wall's smearing: the three peaks must give one effective wall
/// half-thickness δ (within 15 %) of a fraction of a cell — a wrong driving or viscosity
/// would give them different ones. In the wavy channels the flux through the crest and
/// trough sections is the same (incompressible, periodic).
#[test]
fn wavy_channel_flows_match_poiseuille_and_conserve_flux() {
    let sets = |g: &'static str| {
        [
            g,
            "nx=200",
            "ny=50",
            "wall_points=400",
            "t_end=0.2",
            "sample_dt=0.02",
        ]
    };
    let r = run_scene(
        "wavy_channel",
        &sets("geometry=straight"),
        &["max_u_crest", "max_u_trough"],
        true,
    );
    let p = r.profiles.as_ref().expect("profiles.parquet");
    let (y, u) = (
        frame::f64_values(p, "y").unwrap(),
        frame::f64_values(p, "u_inlet").unwrap(),
    );
    let peak = |lo: f64, hi: f64| {
        y.iter()
            .zip(&u)
            .filter(|(y, _)| (lo..hi).contains(*y))
            .map(|(_, u)| *u)
            .fold(f64::MIN, f64::max)
    };
    // Poiseuille in a gap H − 2δ: u_max = (12/Re)(H − 2δ)²/(8ν), so each channel's peak
    // gives the walls' effective half-thickness δ
    let hy = 1.0 / 50.0;
    let delta: Vec<f64> = [(0.25, 0.75), (0.0, 0.25), (0.75, 1.0)]
        .iter()
        .map(|&(lo, hi)| {
            let gap: f64 = hi - lo;
            let exact = 12.0 * gap * gap / 8.0;
            let got = peak(lo, hi);
            assert!(
                got < exact,
                "channel {lo}–{hi}: {got} above Poiseuille {exact}"
            );
            0.5 * gap * (1.0 - (got / exact).sqrt())
        })
        .collect();
    eprintln!(
        "wavy straight: wall offsets δ/hy = {:?}",
        delta.iter().map(|d| d / hy).collect::<Vec<_>>()
    );
    for d in &delta {
        assert!(
            (0.2 * hy..hy).contains(d) && (d / delta[0] - 1.0).abs() < 0.15,
            "the three channels' wall offsets {delta:?} should agree, each within (0.2, 1)·hy"
        );
    }
    for g in ["geometry=CC", "geometry=CT"] {
        let r = run_scene("wavy_channel", &sets(g), &["max_u_crest"], true);
        let p = r.profiles.as_ref().expect("profiles.parquet");
        let flux = |c: &str| frame::f64_values(p, c).unwrap().iter().sum::<f64>() / 50.0;
        let (qc, qt) = (flux("u_crest"), flux("u_trough"));
        eprintln!(
            "{g}: flux {qc:.6} at the crest, relative difference {:e}",
            (qc - qt) / qc
        );
        assert!(qc > 0.01, "{g}: flux {qc}");
        assert!(
            ((qc - qt) / qc).abs() < 1e-6,
            "{g}: flux {qc} at the crest, {qt} at the trough"
        );
    }
}
