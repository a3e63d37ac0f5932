//! Tests of body energies and forces (force = −∇E by finite differences, momentum and torque
//! balance, tension), wall geometry and the validation checks.

use super::*;
use crate::grid::Grid;
use crate::rng::SplitMix64;

/// Central-difference gradient of `energy` at `points`.
fn fd_gradient(
    energy: impl Fn(&[[f64; 2]]) -> f64,
    points: &[[f64; 2]],
    eps: f64,
) -> Vec<[f64; 2]> {
    let mut work = points.to_vec();
    let mut grad = vec![[0.0; 2]; points.len()];
    for k in 0..points.len() {
        for c in 0..2 {
            let x0 = work[k][c];
            work[k][c] = x0 + eps;
            let ep = energy(&work);
            work[k][c] = x0 - eps;
            let em = energy(&work);
            work[k][c] = x0;
            grad[k][c] = (ep - em) / (2.0 * eps);
        }
    }
    grad
}

/// max_k |F_k + ∇E_k| / max_k |F_k|.
fn relative_gradient_error(forces: &[[f64; 2]], grad: &[[f64; 2]]) -> f64 {
    let scale = forces
        .iter()
        .flat_map(|f| f.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let err = forces
        .iter()
        .zip(grad)
        .flat_map(|(f, g)| [(f[0] + g[0]).abs(), (f[1] + g[1]).abs()])
        .fold(0.0f64, f64::max);
    assert!(scale > 0.0, "test shape gives zero force");
    err / scale
}

/// A gently curved, randomly perturbed, stretched-and-compressed shape of `n` points.
fn wobbly_shape(rng: &mut SplitMix64, n: usize, ds: f64) -> Vec<[f64; 2]> {
    (0..n)
        .map(|k| {
            let s = k as f64 * ds;
            [
                0.5 + 1.05 * s + 0.2 * ds * rng.normal(),
                0.5 + 0.05 * (10.0 * s).sin() + 0.2 * ds * rng.normal(),
            ]
        })
        .collect()
}

fn assert_forces_are_minus_gradient(filament: &Filament, points: &[[f64; 2]]) {
    let mut forces = vec![[0.0; 2]; points.len()];
    filament.forces(points, &mut forces);
    let grad = fd_gradient(|p| filament.energy(p), points, 1e-7);
    let err = relative_gradient_error(&forces, &grad);
    assert!(err < 1e-6, "relative force error {err:e} for {filament:?}");
}

#[test]
fn stretching_force_is_minus_gradient_of_energy() {
    let mut rng = SplitMix64::new(1);
    let filament = Filament::new(20, 0.01, 1e3, 0.0).unwrap();
    assert_forces_are_minus_gradient(&filament, &wobbly_shape(&mut rng, 20, 0.01));
}

#[test]
fn bending_force_is_minus_gradient_of_energy() {
    let mut rng = SplitMix64::new(2);
    let filament = Filament::new(20, 0.01, 0.0, 1e-2).unwrap();
    assert_forces_are_minus_gradient(&filament, &wobbly_shape(&mut rng, 20, 0.01));
}

/// With the trapezoid end terms the bending force is still `−∂E/∂X` (the one-sided stencils
/// reach four points in from each end), on springs and bending together.
#[test]
fn trapezoid_end_bending_force_is_minus_gradient_of_energy() {
    let mut rng = SplitMix64::new(21);
    for n in [4, 5, 30] {
        let mut filament = Filament::new(n, 0.008, 5e3, 0.1).unwrap();
        filament.trapezoid_ends = true;
        assert_forces_are_minus_gradient(&filament, &wobbly_shape(&mut rng, n, 0.008));
    }
}

/// The explicit step's bending limit: the largest eigenvalue of the bending Jacobian is
/// `bending_eigenvalue_factor()·Kb/ds³` (16 interior, 34.05 with the end terms), from power
/// iteration on the force of a long free filament.
#[test]
fn bending_eigenvalue_factor_is_the_jacobians_largest() {
    let n = 60;
    for trapezoid in [false, true] {
        let mut f = Filament::new(n, 0.01, 0.0, 1e-2).unwrap();
        f.trapezoid_ends = trapezoid;
        let points: Vec<[f64; 2]> = (0..n).map(|k| [k as f64 * 0.01, 0.0]).collect();
        let mut v: Vec<[f64; 2]> = (0..n)
            .map(|k| [0.0, ((k * 7919) % 13) as f64 - 6.0])
            .collect();
        let mut kv = vec![[0.0; 2]; n];
        let mut lambda = 0.0;
        for _ in 0..3000 {
            f.force_jacobian_times(&points, &v, &mut kv);
            let norm = kv
                .iter()
                .map(|p| p[0] * p[0] + p[1] * p[1])
                .sum::<f64>()
                .sqrt();
            lambda = norm
                / v.iter()
                    .map(|p| p[0] * p[0] + p[1] * p[1])
                    .sum::<f64>()
                    .sqrt();
            v = kv.iter().map(|p| [p[0] / norm, p[1] / norm]).collect();
        }
        let factor = lambda * f.ds.powi(3) / f.kb;
        let expected = f.bending_eigenvalue_factor();
        assert!(
            (factor - expected).abs() < 0.01 * expected,
            "trapezoid {trapezoid}: largest eigenvalue {factor}·Kb/ds³, stated {expected}"
        );
    }
}

/// The bending energy of a circular arc of curvature κ and length ℓ is ½Kb κ² ℓ. The thesis's
/// interior sum leaves out half a cell at each end, so its error falls like ds (halving ds
/// halves it); with the trapezoid ends it falls at least like ds² (on an arc, whose interior
/// differences are exact, only the one-sided end stencils err: like ds³).
#[test]
fn trapezoid_ends_make_the_arc_energy_second_order_in_ds() {
    let (kb, kappa, length) = (0.01, 8.0, 0.1);
    let exact = 0.5 * kb * kappa * kappa * length;
    let error = |n: usize, trapezoid: bool| {
        let ds = length / (n - 1) as f64;
        // points on the arc with chord ds, so every link is at rest
        let dphi = 2.0 * (0.5 * ds * kappa).asin();
        let points: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let phi = k as f64 * dphi;
                [phi.sin() / kappa, (1.0 - phi.cos()) / kappa]
            })
            .collect();
        let mut f = Filament::new(n, ds, 0.0, kb).unwrap();
        f.trapezoid_ends = trapezoid;
        (f.bending_energy(&points) - exact).abs() / exact
    };
    let ratio = |trapezoid: bool| error(21, trapezoid) / error(41, trapezoid);
    assert!(
        (1.8..2.2).contains(&ratio(false)),
        "interior: ratio {}",
        ratio(false)
    );
    assert!(ratio(true) > 3.6, "trapezoid: ratio {}", ratio(true));
    assert!(error(41, true) < 0.01 * error(41, false));
}

#[test]
fn stretching_plus_bending_force_is_minus_gradient_of_energy() {
    let mut rng = SplitMix64::new(3);
    for _ in 0..5 {
        let filament = Filament::new(30, 0.008, 5e3, 0.1).unwrap();
        assert_forces_are_minus_gradient(&filament, &wobbly_shape(&mut rng, 30, 0.008));
    }
}

#[test]
fn tethered_force_is_minus_gradient_of_energy() {
    let mut rng = SplitMix64::new(4);
    let points = wobbly_shape(&mut rng, 25, 0.01);
    let s = 2e5;
    let off = |p: [f64; 2], rng: &mut SplitMix64| [p[0] + 0.3 * rng.normal() * 0.01, p[1] + 0.01];
    let pinned_clamped = Filament::new(25, 0.01, 1e3, 1e-2)
        .unwrap()
        .with_end(
            End::First,
            EndCondition::Pinned {
                anchor: off(points[0], &mut rng),
                stiffness: s,
            },
        )
        .with_end(
            End::Last,
            EndCondition::Clamped {
                anchors: [off(points[24], &mut rng), off(points[23], &mut rng)],
                stiffness: s,
            },
        );
    assert_forces_are_minus_gradient(&pinned_clamped, &points);
    let clamped_pinned = Filament::new(25, 0.01, 1e3, 1e-2)
        .unwrap()
        .with_end(
            End::First,
            EndCondition::Clamped {
                anchors: [off(points[0], &mut rng), off(points[1], &mut rng)],
                stiffness: s,
            },
        )
        .with_end(
            End::Last,
            EndCondition::Pinned {
                anchor: off(points[24], &mut rng),
                stiffness: s,
            },
        );
    assert_forces_are_minus_gradient(&clamped_pinned, &points);
    assert!(clamped_pinned.tether_energy(&points) > 0.0);
}

#[test]
fn tether_forces_are_springs_towards_anchors() {
    let (filament, points) = Filament::straight([1.0, 0.5], 0.3, 0.4, 11, 0.0, 0.0).unwrap();
    let anchor = [points[10][0] + 0.01, points[10][1] - 0.02];
    let filament = filament.with_end(
        End::Last,
        EndCondition::Pinned {
            anchor,
            stiffness: 100.0,
        },
    );
    let mut f = vec![[0.0; 2]; 11];
    filament.forces(&points, &mut f);
    assert!((f[10][0] - 1.0).abs() < 1e-12 && (f[10][1] + 2.0).abs() < 1e-12);
    assert!(f[..10].iter().all(|q| q[0] == 0.0 && q[1] == 0.0));
}

#[test]
fn wall_forces_are_minus_gradient_of_energy() {
    let mut rng = SplitMix64::new(5);
    let straight = TargetWall::straight(0.25, 4.0, 50, WALL_STIFFNESS).unwrap();
    let (bottom, _) =
        TargetWall::wavy_pair(WavyConfig::CrestTrough, 0.25, 0.75, 0.1, 1.0, 4.0, 50, 1e4).unwrap();
    for wall in [straight, bottom] {
        let points: Vec<[f64; 2]> = wall
            .targets
            .iter()
            .map(|t| [t[0] + 1e-3 * rng.normal(), t[1] + 1e-3 * rng.normal()])
            .collect();
        let mut forces = vec![[0.0; 2]; points.len()];
        wall.forces(&points, &mut forces);
        let grad = fd_gradient(|p| wall.energy(p), &points, 1e-7);
        let err = relative_gradient_error(&forces, &grad);
        assert!(err < 1e-6, "relative wall force error {err:e}");
    }
}

#[test]
fn wall_force_is_stiffness_per_length_times_weight() {
    let wall = TargetWall::straight(0.25, 4.0, 500, WALL_STIFFNESS).unwrap();
    let mut points = wall.targets.clone();
    points[7][1] += 1e-3;
    let mut forces = vec![[0.0; 2]; 500];
    wall.forces(&points, &mut forces);
    // Δs = 4/500: force = −S·Δs·1e-3.
    assert!((forces[7][1] + 1e4 * 0.008 * 1e-3).abs() < 1e-12);
    assert!(
        forces
            .iter()
            .enumerate()
            .all(|(k, f)| k == 7 || (f[0] == 0.0 && f[1] == 0.0))
    );
    let body = Body::wall("wall", wall);
    assert_eq!(body.current_energy(), 0.0);
    assert!(
        body.current_forces()
            .iter()
            .all(|f| f[0] == 0.0 && f[1] == 0.0)
    );
}

#[test]
fn body_energy_and_forces_are_consistent() {
    let mut rng = SplitMix64::new(6);
    let (filament, points) = Filament::straight([1.0, 0.5], 0.7, 0.43, 56, 1e4, 1.0).unwrap();
    let filament = filament.pinned_at(End::First, &points);
    let shape: Vec<[f64; 2]> = points
        .iter()
        .map(|p| [p[0] + 1e-3 * rng.normal(), p[1] + 1e-3 * rng.normal()])
        .collect();
    let body = Body::filament("f", filament, shape.clone()).unwrap();
    let mut forces = vec![[0.0; 2]; shape.len()];
    body.forces(&shape, &mut forces);
    let grad = fd_gradient(|p| body.energy(p), &shape, 1e-8);
    let err = relative_gradient_error(&forces, &grad);
    assert!(err < 1e-6, "relative body force error {err:e}");
    assert_eq!(body.current_forces(), forces);
    assert_eq!(body.current_energy(), body.energy(&shape));
}

#[test]
fn straight_unstretched_filament_feels_no_force() {
    for angle in [
        0.0,
        0.25 * std::f64::consts::PI,
        1.3,
        std::f64::consts::FRAC_PI_2,
    ] {
        let (filament, points) = Filament::straight([0.3, 0.2], angle, 0.43, 56, 1e4, 1.0).unwrap();
        let mut f = vec![[1.0; 2]; 56];
        filament.forces(&points, &mut f);
        let max = f
            .iter()
            .flat_map(|q| q.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(max < 1e-9 * 1e4, "angle {angle}: max force {max:e}");
        assert!(filament.energy(&points) < 1e-20);
        assert!(filament.length_error(&points) < 1e-12);
        assert!((filament.reference_length() - 0.43).abs() < 1e-15);
    }
}

#[test]
fn untethered_filament_has_zero_total_force_and_torque() {
    let mut rng = SplitMix64::new(7);
    let filament = Filament::new(40, 0.01, 5e3, 0.5).unwrap();
    let points = wobbly_shape(&mut rng, 40, 0.01);
    let mut f = vec![[0.0; 2]; 40];
    filament.forces(&points, &mut f);
    let scale: f64 = f.iter().map(|q| q[0].abs() + q[1].abs()).sum();
    let fx: f64 = f.iter().map(|q| q[0]).sum();
    let fy: f64 = f.iter().map(|q| q[1]).sum();
    let torque: f64 = points
        .iter()
        .zip(&f)
        .map(|(p, q)| p[0] * q[1] - p[1] * q[0])
        .sum();
    assert!(
        fx.abs() < 1e-12 * scale && fy.abs() < 1e-12 * scale,
        "net force ({fx}, {fy})"
    );
    assert!(torque.abs() < 1e-12 * scale, "net torque {torque}");
}

#[test]
fn uniformly_stretched_filament_has_tension_ks_times_strain() {
    let (ks, strain) = (5e3, 0.02);
    let (filament, points) = Filament::straight([1.0, 0.4], 0.6, 0.5, 21, ks, 0.3).unwrap();
    let start = points[0];
    let stretched: Vec<[f64; 2]> = points
        .iter()
        .map(|p| {
            [
                start[0] + (1.0 + strain) * (p[0] - start[0]),
                start[1] + (1.0 + strain) * (p[1] - start[1]),
            ]
        })
        .collect();
    for t in filament.tensions(&stretched) {
        assert!((t - ks * strain).abs() < 1e-9 * ks, "tension {t}");
    }
    let mut f = vec![[0.0; 2]; 21];
    filament.forces(&stretched, &mut f);
    let tangent = [0.6f64.cos(), 0.6f64.sin()];
    // The ends are pulled inwards with the tension; interior points are in balance.
    for c in 0..2 {
        assert!((f[0][c] - ks * strain * tangent[c]).abs() < 1e-8 * ks);
        assert!((f[20][c] + ks * strain * tangent[c]).abs() < 1e-8 * ks);
    }
    assert!(f[1..20].iter().all(|q| q[0].abs() + q[1].abs() < 1e-8 * ks));
    let expected_error = (1.0 + strain) * (1.0 + strain) - 1.0;
    assert!((filament.length_error(&stretched) - expected_error).abs() < 1e-12);
    let energy = 0.5 * ks * strain * strain * 0.5;
    assert!((filament.energy(&stretched) - energy).abs() < 1e-9 * energy);
}

#[test]
fn pinned_and_clamped_at_current_points_start_unloaded() {
    let (filament, points) =
        Filament::straight([4.0, 0.0], std::f64::consts::FRAC_PI_2, 0.8, 52, 1e4, 1e-3).unwrap();
    let filament = filament
        .clamped_at(End::First, &points)
        .pinned_at(End::Last, &points);
    let s = filament.default_tether_stiffness();
    assert!((s - (1e4 / filament.ds + 1e-3 / filament.ds.powi(3))).abs() < 1e-9 * s);
    match filament.first_end {
        EndCondition::Clamped { anchors, stiffness } => {
            assert_eq!(anchors, [points[0], points[1]]);
            assert_eq!(stiffness, s);
        }
        other => panic!("expected clamped, got {other:?}"),
    }
    assert_eq!(
        filament.last_end,
        EndCondition::Pinned {
            anchor: points[51],
            stiffness: s
        }
    );
    assert!(filament.tether_energy(&points) == 0.0);
}

#[test]
fn clamped_end_resists_rotation_but_pinned_end_does_not() {
    // Rotate a straight filament rigidly about its first point: a pinned filament stores no
    // energy, a clamped one does (its second point is pulled back).
    let (filament, points) = Filament::straight([1.0, 0.5], 0.0, 0.3, 31, 1e3, 1e-2).unwrap();
    let rotated: Vec<[f64; 2]> = {
        let (s, c) = 0.1f64.sin_cos();
        points
            .iter()
            .map(|p| {
                let d = [p[0] - 1.0, p[1] - 0.5];
                [1.0 + c * d[0] - s * d[1], 0.5 + s * d[0] + c * d[1]]
            })
            .collect()
    };
    let pinned = filament.clone().pinned_at(End::First, &points);
    let clamped = filament.clamped_at(End::First, &points);
    assert!(pinned.energy(&rotated) < 1e-18);
    // Only the neighbour's tether is stretched, by the chord 2·ds·sin(θ/2).
    let chord = 2.0 * clamped.ds * 0.05f64.sin();
    let expected = 0.5 * clamped.default_tether_stiffness() * chord * chord;
    assert!((clamped.energy(&rotated) - expected).abs() < 1e-9 * expected);
}

#[test]
fn wavy_pairs_have_the_thesis_geometry() {
    let (a, wl, n) = (0.1, 1.0, 501);
    let (cc_bottom, cc_top) =
        TargetWall::wavy_pair(WavyConfig::CrestCrest, 0.25, 0.75, a, wl, 4.0, n, 1e4).unwrap();
    let (ct_bottom, ct_top) =
        TargetWall::wavy_pair(WavyConfig::CrestTrough, 0.25, 0.75, a, wl, 4.0, n, 1e4).unwrap();
    for k in 0..n {
        let x = 4.0 * k as f64 / n as f64;
        let wave = a * (std::f64::consts::TAU * x / wl).sin();
        assert!((cc_bottom.targets[k][0] - x).abs() < 1e-15);
        assert!((cc_bottom.targets[k][1] - (0.25 + wave)).abs() < 1e-15);
        // CC: in phase, so the vertical gap is constant.
        assert!((cc_top.targets[k][1] - cc_bottom.targets[k][1] - 0.5).abs() < 1e-14);
        // CT: mirror images about the centreline y = 0.5, gap 0.5 ∓ 2A.
        assert!((ct_top.targets[k][1] + ct_bottom.targets[k][1] - 1.0).abs() < 1e-14);
    }
    let ct_min_gap = (0..n)
        .map(|k| ct_top.targets[k][1] - ct_bottom.targets[k][1])
        .fold(f64::INFINITY, f64::min);
    assert!((ct_min_gap - (0.5 - 2.0 * a)).abs() < 1e-4);
    // Weights are arc lengths: a straight wall's sum to Lx; a wavy wall's to its (longer) length.
    let straight = TargetWall::straight(0.25, 4.0, n, 1e4).unwrap();
    assert!((straight.weights.iter().sum::<f64>() - 4.0).abs() < 1e-12);
    let wavy_length: f64 = cc_bottom.weights.iter().sum();
    assert!(
        wavy_length > 4.0 * 1.09 && wavy_length < 4.0 * 1.1,
        "wavy length {wavy_length}"
    );
}

#[test]
fn wavy_wall_needs_whole_wavelengths() {
    let err = TargetWall::wavy(0.25, 0.1, 0.75, 4.0, 501, 1e4).unwrap_err();
    assert_eq!(err.field, "WL");
    assert!(TargetWall::wavy(0.25, 0.1, 0.5, 4.0, 501, 1e4).is_ok());
    assert!(TargetWall::wavy(0.25, 0.1, 2.0, 4.0, 501, 1e4).is_ok());
}

#[test]
fn wavy_config_parses() {
    assert_eq!("CC".parse::<WavyConfig>().unwrap(), WavyConfig::CrestCrest);
    assert_eq!(
        "crest_trough".parse::<WavyConfig>().unwrap(),
        WavyConfig::CrestTrough
    );
    assert!("sideways".parse::<WavyConfig>().is_err());
}

#[test]
fn bad_parameters_are_refused() {
    assert_eq!(Filament::new(20, 0.01, -1.0, 1.0).unwrap_err().field, "Ks");
    assert_eq!(
        Filament::new(20, 0.01, 1.0, f64::NAN).unwrap_err().field,
        "Kb"
    );
    assert_eq!(Filament::new(2, 0.01, 1.0, 1.0).unwrap_err().field, "N");
    assert_eq!(Filament::new(20, 0.0, 1.0, 1.0).unwrap_err().field, "ds");
    assert_eq!(
        TargetWall::straight(0.25, 4.0, 100, f64::INFINITY)
            .unwrap_err()
            .field,
        "S"
    );
    assert!(Filament::straight([0.0, 0.5], 0.0, -0.1, 10, 1.0, 1.0).is_err());
}

#[test]
fn validation_catches_points_outside_and_bad_spacing() {
    let grid = Grid::new(512, 128, 4.0, 1.0).unwrap();
    // Thesis tethered filament: L = 0.43 from (1.0, 0.5) at 45°, ds ≈ h.
    let (filament, points) =
        Filament::straight([1.0, 0.5], std::f64::consts::FRAC_PI_4, 0.43, 56, 1e4, 1.0).unwrap();
    let filament = filament.pinned_at(End::First, &points);
    let body = Body::filament("tethered", filament.clone(), points.clone()).unwrap();
    assert!(body.validate(&grid, Kernel::Cosine4).is_ok());

    let mut outside = points.clone();
    outside[30][1] = 1.01;
    let err = Body::filament("tethered", filament.clone(), outside)
        .unwrap()
        .validate(&grid, Kernel::Cosine4);
    assert_eq!(err.unwrap_err().field, "tethered.points");

    // 10× too coarse: ds = 10h.
    let (coarse, coarse_points) = Filament::straight([1.0, 0.5], 0.0, 0.43, 6, 1e4, 1.0).unwrap();
    let err = Body::filament("coarse", coarse, coarse_points)
        .unwrap()
        .validate(&grid, Kernel::Cosine4)
        .unwrap_err();
    assert_eq!(err.field, "coarse.ds");
    assert!(
        err.message.contains("11.008"),
        "message should give the ratio: {}",
        err.message
    );
    // Far too fine.
    assert!(check_spacing("ds", 0.1 / 128.0, &grid, Kernel::Cosine4).is_err());
    let ratio = check_spacing("ds", 1.0 / 128.0, &grid, Kernel::Cosine4).unwrap();
    assert!((ratio - 1.0).abs() < 1e-12);

    let bad_tether = filament.with_end(
        End::Last,
        EndCondition::Pinned {
            anchor: [1.3, 0.8],
            stiffness: -5.0,
        },
    );
    let err = Body::filament("t", bad_tether, points.clone())
        .unwrap()
        .validate(&grid, Kernel::Cosine4)
        .unwrap_err();
    assert_eq!(err.field, "t.last_end.stiffness");

    let (f, p) = Filament::straight([0.0, 0.5], 0.0, 0.3, 20, 1.0, 1.0).unwrap();
    assert!(Body::filament("short", f, p[..19].to_vec()).is_err());
}

#[test]
fn thesis_scenes_pass_validation() {
    // Chapter 3 walls: 501 points on a 4×1 channel with 250×100 cells.
    let grid = Grid::new(250, 100, 4.0, 1.0).unwrap();
    for config in [WavyConfig::CrestCrest, WavyConfig::CrestTrough] {
        for (a, wl) in [(0.1, 0.5), (0.1, 1.0), (0.1, 2.0), (0.06, 1.0), (0.14, 1.0)] {
            let (bottom, top) =
                TargetWall::wavy_pair(config, 0.25, 0.75, a, wl, 4.0, 501, WALL_STIFFNESS).unwrap();
            Body::wall("bottom", bottom)
                .validate(&grid, Kernel::Cosine4)
                .unwrap();
            Body::wall("top", top)
                .validate(&grid, Kernel::Cosine4)
                .unwrap();
        }
    }
    // Chapter 4 free filament in shear: 2×0.5 on 512×128, L = 0.1 with 100 points.
    let grid = Grid::new(512, 128, 2.0, 0.5).unwrap();
    let (f, p) = Filament::straight([0.95, 0.25], 5f64.to_radians(), 0.1, 100, 1e4, 1e-3).unwrap();
    Body::filament("free", f, p)
        .unwrap()
        .validate(&grid, Kernel::Cosine4)
        .unwrap();
    // Chapter 5: clamped at the bottom wall (y = 0 is allowed), 8×2 on 512×128.
    let grid = Grid::new(512, 128, 8.0, 2.0).unwrap();
    let (f, p) =
        Filament::straight([4.0, 0.0], std::f64::consts::FRAC_PI_2, 0.8, 52, 1e4, 1e-3).unwrap();
    let f = f.clamped_at(End::First, &p);
    Body::filament("tethered", f, p)
        .unwrap()
        .validate(&grid, Kernel::Cosine4)
        .unwrap();
}

/// `K v` matches the central difference `(F(X + εv) − F(X − εv))/2ε` on a stretched,
/// compressed and curved filament with both ends held, and a wall's `K = −S·Δs_k`.
#[test]
fn force_jacobian_times_matches_finite_differences_of_the_force() {
    let mut rng = SplitMix64::new(11);
    let points = wobbly_shape(&mut rng, 20, 0.01);
    let f = Filament::new(20, 0.01, 5e3, 1e-2)
        .unwrap()
        .pinned_at(End::First, &points)
        .clamped_at(End::Last, &points);
    let body = Body::filament("f", f, points.clone()).unwrap();
    let v: Vec<[f64; 2]> = (0..20).map(|_| [rng.normal(), rng.normal()]).collect();
    let mut kv = vec![[0.0; 2]; 20];
    body.force_jacobian_times(&points, &v, &mut kv);
    let eps = 1e-7;
    let shifted = |sign: f64| -> Vec<[f64; 2]> {
        let p: Vec<[f64; 2]> = points
            .iter()
            .zip(&v)
            .map(|(p, d)| [p[0] + sign * eps * d[0], p[1] + sign * eps * d[1]])
            .collect();
        let mut out = vec![[0.0; 2]; 20];
        body.forces(&p, &mut out);
        out
    };
    let (fp, fm) = (shifted(1.0), shifted(-1.0));
    let scale = kv.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for k in 0..20 {
        for c in 0..2 {
            let fd = (fp[k][c] - fm[k][c]) / (2.0 * eps);
            assert!(
                (fd - kv[k][c]).abs() < 1e-5 * scale,
                "point {k} component {c}: K v = {} vs finite difference {fd}",
                kv[k][c]
            );
        }
    }

    let grid = Grid::new(64, 16, 4.0, 1.0).unwrap();
    let wall = Body::wall("w", TargetWall::straight(0.0, 4.0, 64, 1e4).unwrap());
    let n = wall.n_points();
    let v: Vec<[f64; 2]> = (0..n).map(|_| [rng.normal(), rng.normal()]).collect();
    let mut kv = vec![[0.0; 2]; n];
    wall.force_jacobian_times(&wall.points, &v, &mut kv);
    let BodyKind::Wall(w) = &wall.kind else {
        unreachable!()
    };
    for k in 0..n {
        let s = w.stiffness * w.weights[k];
        assert!((kv[k][0] + s * v[k][0]).abs() < 1e-9 * s);
        assert!((kv[k][1] + s * v[k][1]).abs() < 1e-9 * s);
    }
    let _ = grid;
}

#[test]
fn wall_filter_removes_short_displacement_modes_and_keeps_long_ones() {
    use std::f64::consts::TAU;
    // 500 points on Lx = 4 (even, so the zig-zag (−1)^k is exactly periodic); cut-off
    // 4·0.016 = 0.064 keeps modes m ≤ 62 (x-wavelength 4/m ≥ 0.0645).
    let n = 500;
    let wall = TargetWall::wavy(0.25, 0.1, 1.0, 4.0, n, 1e4)
        .unwrap()
        .with_filter(4.0 * 0.016, 4.0)
        .unwrap();
    assert_eq!(wall.filter_modes, Some(62));
    let x = |k: usize| k as f64 * 4.0 / n as f64;
    // Resolved part: a mean offset plus modes 4 and 62 (the last kept).
    let smooth = |k: usize| {
        [
            4e-4 + 1e-4 * (TAU * 4.0 * x(k) / 4.0).sin(),
            -2e-4 * (TAU * 62.0 * x(k) / 4.0).cos(),
        ]
    };
    let mut points: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let (t, s) = (wall.targets[k], smooth(k));
            // Unresolved part: the point-to-point zig-zag and mode 63 (just past the cut-off).
            let zig = if k % 2 == 0 { 3e-3 } else { -3e-3 };
            let m63 = 1e-3 * (TAU * 63.0 * x(k) / 4.0).sin();
            [t[0] + s[0] + zig + m63, t[1] + s[1] - zig]
        })
        .collect();
    wall.filter_displacement(&mut points);
    let err = (0..n)
        .map(|k| {
            let (p, t, s) = (points[k], wall.targets[k], smooth(k));
            (p[0] - t[0] - s[0]).abs().max((p[1] - t[1] - s[1]).abs())
        })
        .fold(0.0, f64::max);
    assert!(
        err < 1e-12,
        "filtered displacement is off the smooth part by {err:e}"
    );
    // Off (the thesis) is off: cut-off 0 leaves the points alone.
    let off = TargetWall::straight(0.25, 4.0, 64, 1e4)
        .unwrap()
        .with_filter(0.0, 4.0)
        .unwrap();
    let mut p = off.targets.clone();
    p[3][1] += 1e-3;
    let before = p.clone();
    off.filter_displacement(&mut p);
    assert_eq!(p, before);
    let err = off.clone().with_filter(-1.0, 4.0).unwrap_err();
    assert_eq!(err.field, "wall_filter");
}
