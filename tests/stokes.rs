//! The `stokes` scheme: a rigid filament turns as under full Navier–Stokes at small Re, the
//! difference shrinking like Re, the background shear is an exact steady state, and a
//! resumed run is bitwise the uninterrupted one.

use crate::common;

use ibsweep::case::CaseSpec;
use ibsweep::observe::shape::orientation;
use ibsweep::output::frame;
use ibsweep::scene::{Built, Params, build, scene};

fn built(name: &str, sets: &[String]) -> Built {
    let mut p: Params = scene(name).unwrap().defaults;
    p.apply_text(sets).unwrap();
    build(name, &p).unwrap()
}

/// θ(t) in degrees, every 0.01, of a rigid rod (Kb = 1, L = 0.1) started at 45° in shear
/// K = 32 on 128×32 (the setting of `verify`'s Jeffery check), dt = 5e-4 to t = 0.8.
fn rigid_rod_angles(scheme: &str, re: f64) -> Vec<f64> {
    let sets: Vec<String> = [
        format!("scheme={scheme}"),
        format!("Re={re}"),
        "L=0.1".into(),
        "angle=45".into(),
        "Kb=1.0".into(),
        "K=32".into(),
        "nx=128".into(),
        "ny=32".into(),
        "N=14".into(),
        "kernel=peskin".into(),
        "kernel_sigma=0".into(),
        "spacing_filter=8".into(),
        "dt=5e-4".into(),
        "t_end=0.8".into(),
    ]
    .to_vec();
    let mut b = built("free_filament_shear", &sets);
    let mut out = vec![orientation(&b.sim.bodies[0].points).to_degrees()];
    for s in 1..=1600u32 {
        b.sim.step().expect("rigid rod stays stable");
        if s % 20 == 0 {
            out.push(orientation(&b.sim.bodies[0].points).to_degrees());
        }
    }
    out
}

fn max_gap(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Against the NS implicit scheme (same grid, dt, kernel, filter): at Re = 0.1 the rod turns
/// through ≈ 42° in both and θ(t) differs by at most 0.5° (measured 0.21°); at Re = 0.05 the
/// gap halves (measured 0.10°): the Stokes limit's error is O(Re), not a scheme artefact.
#[test]
fn rigid_rod_turns_as_under_navier_stokes_within_order_re() {
    let ns = rigid_rod_angles("implicit", 0.1);
    let st = rigid_rod_angles("stokes", 0.1);
    let turned = ns[0] - ns[ns.len() - 1];
    assert!(turned > 35.0, "the rod turned only {turned:.2}°");
    let gap = max_gap(&ns, &st);
    assert!(gap < 0.5, "max |θ_NS − θ_Stokes| = {gap:.3}° at Re = 0.1");
    let gap_half = max_gap(
        &rigid_rod_angles("implicit", 0.05),
        &rigid_rod_angles("stokes", 0.05),
    );
    let ratio = gap_half / gap;
    assert!(
        (0.35..0.65).contains(&ratio),
        "gap {gap_half:.3}° at Re = 0.05 vs {gap:.3}° at Re = 0.1: ratio {ratio:.2}, not ≈ ½"
    );
}

/// The scene's background flow is an exact steady state of the Stokes step: an unstressed
/// straight rod along the centreline (where the shear velocity vanishes, and the 4-point
/// kernel interpolates linear fields exactly) feels no force, so after a step the flow is
/// the Couette profile of the moving walls to round-off.
#[test]
fn background_shear_is_the_exact_couette_profile() {
    let sets: Vec<String> = [
        "scheme=stokes",
        "nx=64",
        "ny=16",
        "N=10",
        "seed_c=0",
        "kernel=peskin",
        "kernel_sigma=0",
        "spacing_filter=8",
        "angle=0",
        "dt=1e-3",
        "t_end=0.01",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut b = built("free_filament_shear", &sets);
    b.sim.step().unwrap();
    let g = b.sim.grid;
    let k = 16.0;
    let mut err = 0.0f64;
    for j in 0..g.ny {
        let y = (j as f64 + 0.5) * g.hy;
        let want = k * (y - 0.5 * g.ly);
        for i in 0..g.nx {
            err = err.max((b.sim.fluid_state.vel.u[j * g.nx + i] - want).abs());
        }
    }
    let vmax = b
        .sim
        .fluid_state
        .vel
        .v
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        err < 1e-12 && vmax < 1e-12,
        "u off Couette by {err:e}, |v| ≤ {vmax:e}"
    );
}

/// Interrupt a two-filament stokes run mid-way (checkpoint written on stop), resume it, and
/// compare its outputs with an uninterrupted run bit for bit.
#[test]
fn interrupted_and_resumed_stokes_case_equals_uninterrupted_bitwise() {
    let mut p = scene("two_filaments_shear").unwrap().defaults;
    p.apply_text(&[
        "nx=64".into(),
        "ny=16".into(),
        "N=10".into(),
        "Kb=1e-3".into(),
        "kernel=peskin".into(),
        "kernel_sigma=0".into(),
        "spacing_filter=8".into(),
        "dt=1e-3".into(),
        "t_end=0.4".into(),
        "sample_dt=0.004".into(),
        "scheme=stokes".into(),
    ])
    .unwrap();
    let spec = CaseSpec {
        scene: "two_filaments_shear".into(),
        params: p,
    };
    let (sa, sb) = common::assert_resume_bitwise(&spec, "stokes-resume", 150);
    for col in [
        "implicit_solves",
        "gmres_iterations_mean",
        "preconditioner_builds",
        "final_separation",
    ] {
        if let (Ok(x), Ok(y)) = (frame::value(&sa, col, 0), frame::value(&sb, col, 0)) {
            assert_eq!(x, y, "{col}");
        }
    }
}
