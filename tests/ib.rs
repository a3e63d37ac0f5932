//! Immersed-boundary physics checks (the `ibsweep verify --suite ib` checks) and the
//! refusal of bad scene input before a run.

use crate::common;
use ibsweep::output::frame;
use ibsweep::scene::{build, scene};
use ibsweep::verify::ib;

#[test]
fn three_gap_poiseuille_converges_at_first_order() {
    let c = ib::three_gap_poiseuille();
    assert!(c.pass(), "{c}");
}

/// On the coarse grid (its own measured band); `ibsweep verify` checks ny = 64.
#[test]
fn rigid_filament_turns_like_a_thin_jeffery_rod() {
    let c = ib::jeffery_rigid_filament(&[32]);
    assert!(c.pass(), "{c}");
}

/// A filament of finite thickness turns like a Jeffery ellipse of aspect ratio near
/// L/thickness, on every grid: the period's spread over three grids stays within the check's
/// 3 % and the fitted r within a factor 1.5 of L/thickness = 2.5 (a line of points: r ≥ 100).
#[test]
fn thick_filament_has_a_grid_independent_jeffery_period() {
    let thickness = 0.04;
    let (check, fits) = ib::jeffery_thickness_spread(&[32, 48, 64], thickness);
    assert!(check.pass(), "{check}");
    let geometric = 0.1 / thickness;
    for f in &fits {
        assert!(
            f.r > geometric / 1.5 && f.r < geometric * 1.5,
            "r = {} against L/thickness = {geometric}: {check}",
            f.r
        );
        assert!(f.max_satellite_slip < 0.5, "satellites slipped: {f:?}");
    }
}

/// Issue 13's order test. With the Gaussian kernel's σ and the rod's points fixed in length
/// units, refining the grid leaves the body alone, and the Jeffery period converges:
/// measured 0.48726 / 0.48647 / 0.48644 on ny = 16 / 24 / 32 (σ/h = 1, 1.5, 2), an
/// observed order of 7.9 on these h ratios, and then a plateau: past σ/h = 1.5 every change
/// measured (to ny = 96) is below 6.5e-5 of the period and they stop shrinking regularly
/// (results/convergence/jeffery_placement.md). So the order holds over these three grids,
/// from σ = h to
/// the plateau, not as an asymptotic rate. The band: order ≥ 2, the first change above 10×
/// the second, the second below 2e-4 of the period (relative), and r the body's, 1.9–2.05.
#[test]
fn jeffery_period_at_a_fixed_width_converges_to_a_plateau() {
    let (check, fits) = ib::jeffery_fixed_width(&[16, 24, 32]);
    assert!(check.pass(), "{check}");
    let first = (fits[1].period - fits[0].period).abs();
    let last = (fits[2].period - fits[1].period).abs();
    assert!(
        first > 10.0 * last,
        "changes {first:e} then {last:e}: {check}"
    );
    assert!(
        last / fits[2].period < 2e-4,
        "finest change {last:e}: {check}"
    );
    for f in &fits {
        assert!(f.r > 1.9 && f.r < 2.05, "r = {}: {check}", f.r);
    }
}

/// The order of a known expansion v = 1 + 3h² on unequal ratios, and refusals.
#[test]
fn observed_order_recovers_a_known_expansion_on_unequal_ratios() {
    let h = [1.0 / 16.0, 1.0 / 24.0, 1.0 / 32.0];
    let v = h.map(|x| 1.0 + 3.0 * x * x);
    let p = ibsweep::verify::order_from_changes(h, v).unwrap();
    assert!((p - 2.0).abs() < 1e-9, "p = {p}");
    let v4 = h.map(|x| 2.0 - x.powi(4));
    assert!((ibsweep::verify::order_from_changes(h, v4).unwrap() - 4.0).abs() < 1e-9);
    // changes of two signs, or that do not shrink, have no order
    assert!(ibsweep::verify::order_from_changes(h, [1.0, 2.0, 1.5]).is_none());
    assert!(ibsweep::verify::order_from_changes(h, [1.0, 1.1, 1.3]).is_none());
}

/// A thick rod's Jeffery period must be a property of the rod, not of where it sits in its
/// cell. With Peskin's 4-point kernel a quarter- or half-cell shift moves it by about 1 %
/// (0.95 % measured over these three placements), as much as a grid level; with the Gaussian
/// kernel of σ = h it moves by 0.05 % (results/convergence/jeffery_placement.md).
/// L = 0.125, thickness
/// 0.0625, c = 16, `stokes` at dt = 2.5e-4, ny = 32.
#[test]
fn gaussian_kernel_makes_the_thick_rod_period_independent_of_its_placement() {
    let rod = [
        "L=0.125",
        "thickness=0.0625",
        "thickness_stiffness=16",
        "scheme=stokes",
        "dt=2.5e-4",
    ];
    let places = [0.0, 0.25, 0.5];
    let peskin = ib::jeffery_placements(32, &places, &rod);
    let mut with_gaussian = rod.to_vec();
    with_gaussian.extend(["kernel=gaussian", "kernel_sigma=0.015625"]);
    let gaussian = ib::jeffery_placements(32, &places, &with_gaussian);
    let (sp, sg) = (ib::period_spread(&peskin), ib::period_spread(&gaussian));
    assert!(
        sp > 5e-3,
        "Peskin's period should move with placement: {sp:e} {peskin:?}"
    );
    assert!(
        sg < 2e-3,
        "Gaussian's period moved {sg:e} with placement: {gaussian:?}"
    );
    // the Gaussian's smearing (σ = h here) adds width, so the rod is blunter, not thinner
    for f in &gaussian {
        assert!(
            f.r > 1.2 && f.r < 2.0,
            "fitted r {} for L/thickness = 2",
            f.r
        );
    }
}

/// The implicit schemes linearise the satellite springs with the rest of the filament's force,
/// so a thick filament runs at 10× the explicit coupling's limit: on ny = 32 (thickness 0.04,
/// the Jeffery rod) `implicit` at dt = 1e-3 gives the period of `implicit` at 1e-4 within
/// 0.5 % (measured 0.4859 against 0.4862). With the springs explicit inside the implicit
/// schemes, the free scene at its defaults (dt = 5e-4) blew up at step 3 (docs/numerics.md).
#[test]
fn implicit_satellites_run_ten_times_past_the_explicit_limit() {
    let sets = |scheme: &str, dt: &str| {
        vec![
            "thickness=0.04".to_string(),
            format!("scheme={scheme}"),
            format!("dt={dt}"),
        ]
    };
    let fine = ib::jeffery_run(32, 1.0, 0.4, &sets("implicit", "1e-4"));
    let coarse = ib::jeffery_run(32, 1.0, 0.4, &sets("implicit", "1e-3"));
    let rel = (coarse.period - fine.period).abs() / fine.period;
    assert!(rel < 5e-3, "periods {} / {}", coarse.period, fine.period);
    assert!(coarse.max_satellite_slip < 0.5, "{coarse:?}");
}

#[test]
fn tethered_filament_aligns_with_the_flow_by_t_0_6() {
    let c = ib::tethered_aligns();
    assert!(c.pass(), "{c}");
    // the same run's length error, asserted against its measured bound
    let c = ib::tethered_length_error();
    assert!(c.pass(), "{c}");
}

fn refused(name: &str, sets: &[&str]) -> ibsweep::error::ConfigError {
    let mut p = scene(name).unwrap().defaults;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match p.apply_text(&sets) {
        Err(e) => e,
        Ok(()) => match build(name, &p) {
            Err(e) => e,
            Ok(_) => panic!("{name} {sets:?} was accepted"),
        },
    }
}

#[test]
fn bad_scene_input_is_refused_naming_the_field() {
    let e = refused("membrane", &["Kbb=1"]);
    assert_eq!(e.field, "Kbb");
    let e = refused("membrane", &["Kb=soft"]);
    assert_eq!(e.field, "Kb");
    let e = refused("membrane", &["Ks=-5"]);
    assert!(e.field.ends_with("Ks"), "{e}");
    let e = refused("membrane", &["Hy=1.5"]);
    assert!(e.field.starts_with("membrane"), "{e}");
    let e = refused("tethered_filament", &["nx=32", "ny=8"]);
    assert!(e.field.ends_with("ds"), "Δs far from the grid spacing: {e}");
    let e = refused(
        "free_filament_shear",
        &["nx=512", "ny=16", "kernel=peskin", "kernel_sigma=0"],
    );
    assert_eq!(
        e.field, "nx",
        "a grid whose cells do not fit the kernel: {e}"
    );
    let e = refused("two_filaments_shear", &["D=0.1"]);
    assert_eq!(e.field, "D", "{e}");
    let e = refused("tethered_filament", &["scheme=semi_magic"]);
    assert_eq!(e.field, "scheme", "{e}");
    let e = refused("free_filament_shear", &["thickness=-0.01"]);
    assert_eq!(e.field, "thickness", "{e}");
    let e = refused("free_filament_shear", &["thickness=0.2"]);
    assert!(e.message.contains("length"), "thicker than long: {e}");
    // 256×64 (h = 1/128): with a 4-point kernel a thickness below two grid spacings is
    // refused, with the Gaussian (the default, σ = 1/128) one below σ
    let e = refused(
        "free_filament_shear",
        &["thickness=0.01", "kernel=peskin", "kernel_sigma=0"],
    );
    assert!(e.field.ends_with("thickness"), "{e}");
    assert!(e.message.contains("grid spacings"), "{e}");
    let e = refused("free_filament_shear", &["thickness=0.005"]);
    assert!(e.field.ends_with("thickness"), "{e}");
    assert!(e.message.contains("σ"), "{e}");
    ib::scene_with("free_filament_shear", &["thickness=0.01"]);
    // the Gaussian kernel's width: only with the Gaussian, and within [h, 6h]
    // (free_filament_shear defaults: 256×64 on 2 × 0.5, h = 1/128 = 0.0078)
    let e = refused(
        "free_filament_shear",
        &["kernel=peskin", "kernel_sigma=0.02"],
    );
    assert_eq!(e.field, "kernel_sigma", "{e}");
    assert!(e.message.contains("gaussian"), "{e}");
    let e = refused(
        "free_filament_shear",
        &["kernel=gaussian", "kernel_sigma=0"],
    );
    assert_eq!(e.field, "kernel_sigma", "a Gaussian without a width: {e}");
    let e = refused(
        "free_filament_shear",
        &["kernel=gaussian", "kernel_sigma=0.005"],
    );
    assert!(e.message.contains("one grid spacing"), "{e}");
    let e = refused(
        "free_filament_shear",
        &["kernel=gaussian", "kernel_sigma=0.05"],
    );
    assert!(e.message.contains("at most 6"), "{e}");
    let e = refused("free_filament_shear", &["kernel=triangle"]);
    assert_eq!(e.field, "kernel", "{e}");
}

/// At a fixed thickness (0.04, L/thickness = 2.5) the free rod keeps tumbling on a Jeffery
/// orbit, and its count does not depend on the grid: K = 10, Kb = 1 turns 4 half-turns on
/// 128×32 and on 256×64 (512×128 too: `results/convergence/orbit_classes_thick/`), and its full
/// rotations over t = 3 move by 1.4 % (2.0055 → 1.9766), held to 3 %. A thin line of points
/// flips once and then aligns, so a thickness that did nothing would give 1 here.
#[test]
fn fixed_thickness_tumbling_count_does_not_depend_on_the_grid() {
    use ibsweep::case::{CaseSpec, RunOptions, run_case};
    let root = common::ScratchDir::new("thick-ladder");
    let opts = RunOptions {
        figures: false,
        ..RunOptions::default()
    };
    let never = std::sync::atomic::AtomicBool::new(false);
    let mut counts = Vec::new();
    let mut rotations = Vec::new();
    for (nx, ny, n, dt) in [(128, 32, 14, "1e-3"), (256, 64, 26, "5e-4")] {
        let mut p = scene("free_filament_shear").unwrap().defaults;
        p.apply_text(&[
            // as `sweeps/orbit_classes_thick.toml`, whose ladder the figures above come from
            "scheme=implicit_cn".into(),
            "kernel=peskin".into(),
            "kernel_sigma=0".into(),
            "spacing_filter=8".into(),
            "thickness=0.04".into(),
            "L=0.1".into(),
            "K=10".into(),
            "Kb=1".into(),
            format!("nx={nx}"),
            format!("ny={ny}"),
            format!("N={n}"),
            format!("dt={dt}"),
        ])
        .unwrap();
        let spec = CaseSpec {
            scene: "free_filament_shear".into(),
            params: p,
        };
        let dir = root.path().join(format!("{nx}x{ny}"));
        run_case(&spec, "x", &dir, &opts, &never, |_, _| {}).unwrap();
        let s = ibsweep::output::read_parquet(&dir.join("summary.parquet")).unwrap();
        counts.push(frame::i64_values(&s, "tumbling_half_turns").unwrap()[0].unwrap() as f64);
        rotations.push(frame::f64_values(&s, "full_rotations").unwrap()[0]);
    }
    assert!(
        counts[0] >= 3.0 && counts[0] == counts[1],
        "half-turns {counts:?}"
    );
    let change = (rotations[1] - rotations[0]).abs() / rotations[1];
    assert!(change < 0.03, "full rotations {rotations:?}");
}

/// The kernel sets the lengths the model states in kernel widths. The spacing filter's cutoff
/// is `spacing_filter` cells with a 4-point kernel and `spacing_filter`·σ with the Gaussian,
/// so a ladder at fixed σ filters the same link-length modes on every grid (in cells it
/// filtered more of the filament on the coarse grids and made min β move with h). A ribbon
/// under two cells is refused with the 4-point kernels; with the Gaussian (σ ≥ h smears it)
/// only one thinner than σ is.
#[test]
fn kernel_widths_set_the_filter_cutoff_and_the_thinnest_ribbon() {
    for ny in [32usize, 64] {
        let grid = [format!("nx={}", 4 * ny), format!("ny={ny}")];
        let mut sets: Vec<&str> = grid.iter().map(String::as_str).collect();
        sets.push("spacing_filter=4");
        let mut peskin = sets.clone();
        peskin.extend(["kernel=peskin", "kernel_sigma=0"]);
        let peskin = ib::scene_with("free_filament_shear", &peskin);
        let h = ib::jeffery_h(ny);
        assert!((peskin.sim.spacing_cutoff.unwrap() - 4.0 * h).abs() < 1e-12);
        sets.extend(["kernel=gaussian", "kernel_sigma=0.03125"]);
        let gaussian = ib::scene_with("free_filament_shear", &sets);
        assert!((gaussian.sim.spacing_cutoff.unwrap() - 0.125).abs() < 1e-12);
    }
    // thickness 0.03125 on ny = 16 (h = 0.03125): one cell (N = 9: ds = 0.4 h = 0.4 σ)
    let thin = [
        "nx=64",
        "ny=16",
        "N=9",
        "thickness=0.03125",
        "kernel=peskin",
        "kernel_sigma=0",
    ];
    let e = refused("free_filament_shear", &thin);
    assert_eq!(e.field, "filament.thickness", "{e}");
    let mut with_gaussian = thin[..4].to_vec();
    with_gaussian.extend(["kernel=gaussian", "kernel_sigma=0.03125"]);
    ib::scene_with("free_filament_shear", &with_gaussian);
    // the Gaussian's spacing bound is in σ: on ny = 16, N = 26 (ds = 0.004) is 0.128 h,
    // refused with a 4-point kernel, and 0.128 σ at σ = h, accepted; N = 101 is refused
    let dense = ["nx=64", "ny=16", "N=26", "kernel=peskin", "kernel_sigma=0"];
    assert_eq!(refused("free_filament_shear", &dense).field, "filament.ds");
    let mut g = dense[..3].to_vec();
    g.extend(["kernel=gaussian", "kernel_sigma=0.03125"]);
    ib::scene_with("free_filament_shear", &g);
    let e = refused(
        "free_filament_shear",
        &[
            "nx=64",
            "ny=16",
            "N=101",
            "kernel=gaussian",
            "kernel_sigma=0.03125",
        ],
    );
    assert_eq!(e.field, "filament.ds", "{e}");
    assert!(e.message.contains("·σ"), "{e}");
}
