//! Tests of the delta kernels (moment conditions) and of spreading / interpolation
//! (force conservation, adjointness, exactness on linear fields).

use super::*;
use crate::rng::SplitMix64;

const KERNELS: [Kernel; 2] = [Kernel::Cosine4, Kernel::Peskin4];

/// Σ_j g(r − j) φ(r − j) over every integer j that can be in the support.
fn kernel_sum(kernel: Kernel, r: f64, g: impl Fn(f64) -> f64) -> f64 {
    let j0 = r.floor() as i64;
    (j0 - 3..=j0 + 3)
        .map(|j| {
            let d = r - j as f64;
            g(d) * kernel.phi(d)
        })
        .sum()
}

fn shifts() -> impl Iterator<Item = f64> {
    // Many shifts over several unit intervals, including the nodes themselves.
    (0..=2000).map(|k| -3.0 + 6.0 * k as f64 / 2000.0)
}

#[test]
fn phi_is_even_and_vanishes_outside_support() {
    for kernel in KERNELS {
        for r in shifts() {
            assert!((kernel.phi(r) - kernel.phi(-r)).abs() < 1e-15);
            assert!(kernel.phi(r) >= 0.0);
        }
        assert_eq!(kernel.phi(2.0), 0.0);
        assert_eq!(kernel.phi(-2.5), 0.0);
        assert!(kernel.phi(1.999_999).abs() < 1e-5);
    }
    assert!((Kernel::Cosine4.phi(0.0) - 0.5).abs() < 1e-15);
    assert!((Kernel::Peskin4.phi(0.0) - 0.5).abs() < 1e-15);
    assert!((Kernel::Peskin4.phi(1.0) - 0.25).abs() < 1e-15);
}

#[test]
fn weights_match_phi_at_the_four_distances() {
    for kernel in KERNELS {
        for k in 0..=1000 {
            let f = k as f64 / 1000.0;
            let w = kernel.weights(f);
            let expect = [
                kernel.phi(1.0 + f),
                kernel.phi(f),
                kernel.phi(f - 1.0),
                kernel.phi(f - 2.0),
            ];
            for a in 0..4 {
                assert!((w[a] - expect[a]).abs() < 1e-14, "{kernel} f={f} a={a}");
            }
        }
    }
}

#[test]
fn zeroth_moment_is_one_for_both_kernels() {
    for kernel in KERNELS {
        for r in shifts() {
            let s = kernel_sum(kernel, r, |_| 1.0);
            assert!((s - 1.0).abs() < 1e-14, "{kernel} r={r}: Σφ = {s}");
        }
    }
}

#[test]
fn even_and_odd_sums_are_one_half_for_both_kernels() {
    for kernel in KERNELS {
        for k in 0..=500 {
            let w = kernel.weights(k as f64 / 500.0);
            assert!((w[0] + w[2] - 0.5).abs() < 1e-15);
            assert!((w[1] + w[3] - 0.5).abs() < 1e-15);
        }
    }
}

#[test]
fn sum_of_squares_is_three_eighths_for_both_kernels() {
    // Peskin's kernel is built to satisfy Σφ² = 3/8; the cosine kernel happens to satisfy it too
    // (its weights are ¼(1∓sin), ¼(1±cos), so Σφ² = (4 + 2sin² + 2cos²)/16).
    for kernel in KERNELS {
        for r in shifts() {
            let s2 = kernel_sum(kernel, r, |d| kernel.phi(d));
            assert!((s2 - 0.375).abs() < 1e-14, "{kernel} r={r}: Σφ² = {s2}");
        }
    }
}

#[test]
fn first_moment_is_zero_for_peskin() {
    for r in shifts() {
        let m1 = kernel_sum(Kernel::Peskin4, r, |d| d);
        assert!(m1.abs() < 1e-14, "r={r}: Σ(r−j)φ = {m1}");
    }
}

#[test]
fn first_moment_of_cosine_kernel_is_small_but_not_zero() {
    // Σ(r−j)φ = f − ½ + (cos(πf/2) − sin(πf/2))/2: zero only at f = 0, ½, 1.
    let mut worst = 0.0f64;
    for r in shifts() {
        let m1 = kernel_sum(Kernel::Cosine4, r, |d| d);
        let f = r - r.floor();
        let closed = f - 0.5
            + 0.5
                * ((std::f64::consts::FRAC_PI_2 * f).cos()
                    - (std::f64::consts::FRAC_PI_2 * f).sin());
        assert!((m1 - closed).abs() < 1e-14, "r={r}: {m1} vs {closed}");
        worst = worst.max(m1.abs());
    }
    assert!(worst > 0.0210 && worst < 0.0212, "max |Σ(r−j)φ| = {worst}");
    assert!(kernel_sum(Kernel::Cosine4, 0.5, |d| d).abs() < 1e-15);
}

#[test]
fn kernel_parses_from_names() {
    assert_eq!("cosine".parse::<Kernel>().unwrap(), Kernel::Cosine4);
    assert_eq!("Peskin".parse::<Kernel>().unwrap(), Kernel::Peskin4);
    assert_eq!("peskin4".parse::<Kernel>().unwrap(), Kernel::Peskin4);
    let err = "triangle".parse::<Kernel>().unwrap_err();
    assert_eq!(err.field, "kernel");
    for kernel in KERNELS {
        assert_eq!(kernel.to_string().parse::<Kernel>().unwrap(), kernel);
    }
}

fn test_grid() -> Grid {
    // Non-square cells (hx = 0.0625, hy = 0.035) so an hx/hy mix-up would show.
    Grid::new(32, 20, 2.0, 0.7).unwrap()
}

fn random_points(rng: &mut SplitMix64, n: usize, x: (f64, f64), y: (f64, f64)) -> Vec<[f64; 2]> {
    (0..n)
        .map(|_| [rng.range(x.0, x.1), rng.range(y.0, y.1)])
        .collect()
}

#[test]
fn spreading_conserves_total_force_away_from_walls() {
    let grid = test_grid();
    let mut rng = SplitMix64::new(7);
    // x beyond [0, lx) on purpose: spreading must wrap periodically.
    let margin = 2.5 * grid.hy;
    let points = random_points(&mut rng, 40, (-0.5, 2.5), (margin, grid.ly - margin));
    let forces: Vec<[f64; 2]> = (0..40).map(|_| [rng.normal(), rng.normal()]).collect();
    for kernel in KERNELS {
        assert_spread_conserves(&grid, kernel, &points, &forces);
    }
}

/// The spread field of `forces` at `points` integrates to their total, per component.
fn assert_spread_conserves(grid: &Grid, kernel: Kernel, points: &[[f64; 2]], forces: &[[f64; 2]]) {
    let mut f = MacVector::zeros(grid);
    spread(grid, kernel, points, forces, &mut f);
    let total_u: f64 = f.u.iter().sum::<f64>() * grid.hx * grid.hy;
    let total_v: f64 = f.v.iter().sum::<f64>() * grid.hx * grid.hy;
    let fx: f64 = forces.iter().map(|q| q[0]).sum();
    let fy: f64 = forces.iter().map(|q| q[1]).sum();
    assert!(
        (total_u - fx).abs() < 1e-12 * (1.0 + fx.abs()),
        "{kernel}: {total_u} vs {fx}"
    );
    assert!(
        (total_v - fy).abs() < 1e-12 * (1.0 + fy.abs()),
        "{kernel}: {total_v} vs {fy}"
    );
}

/// A random velocity field whose wall rows of v stay zero, as in a real one.
fn random_velocity(grid: &Grid, rng: &mut SplitMix64) -> MacVector {
    let mut vel = MacVector::zeros(grid);
    vel.u.iter_mut().for_each(|x| *x = rng.normal());
    for j in 1..grid.ny {
        for i in 0..grid.nx {
            vel.v[j * grid.nx + i] = rng.normal();
        }
    }
    vel
}

/// `(Σ_x f·u hx hy, Σ_k F_k·U_k, Σ_k |F_k|·|U_k|)` for the spread of `forces` and the
/// interpolation of `vel`: the two sides of the adjoint identity and its scale.
fn adjoint_sides(
    grid: &Grid,
    kernel: Kernel,
    points: &[[f64; 2]],
    forces: &[[f64; 2]],
    vel: &MacVector,
) -> (f64, f64, f64) {
    let mut f = MacVector::zeros(grid);
    spread(grid, kernel, points, forces, &mut f);
    let eulerian: f64 = (f.u.iter().zip(&vel.u).map(|(a, b)| a * b).sum::<f64>()
        + f.v.iter().zip(&vel.v).map(|(a, b)| a * b).sum::<f64>())
        * grid.hx
        * grid.hy;
    let velocities = interpolate(grid, kernel, vel, points);
    let lagrangian: f64 = forces
        .iter()
        .zip(&velocities)
        .map(|(q, w)| q[0] * w[0] + q[1] * w[1])
        .sum();
    let scale = forces
        .iter()
        .zip(&velocities)
        .map(|(q, w)| q[0].abs() * w[0].abs() + q[1].abs() * w[1].abs())
        .sum::<f64>();
    (eulerian, lagrangian, scale)
}

#[test]
fn spreading_never_touches_wall_rows() {
    let grid = test_grid();
    let points = vec![
        [0.3, 0.1 * grid.hy],
        [1.7, grid.ly - 0.2 * grid.hy],
        [1.0, 0.0],
    ];
    let forces = vec![[1.0, 1.0]; 3];
    let gaussian = Kernel::Gaussian {
        sigma: 1.5 * grid.hx,
    };
    for kernel in KERNELS.into_iter().chain([gaussian]) {
        let mut f = MacVector::zeros(&grid);
        spread(&grid, kernel, &points, &forces, &mut f);
        let nx = grid.nx;
        assert!(f.v[..nx].iter().all(|&x| x == 0.0));
        assert!(f.v[grid.ny * nx..].iter().all(|&x| x == 0.0));
        assert!(f.u.iter().any(|&x| x != 0.0));
    }
}

#[test]
fn spreading_is_additive_into_out() {
    let grid = test_grid();
    let points = vec![[0.5, 0.3]];
    let forces = vec![[2.0, -1.0]];
    let mut once = MacVector::zeros(&grid);
    spread(&grid, Kernel::Peskin4, &points, &forces, &mut once);
    let mut twice = MacVector::zeros(&grid);
    spread(&grid, Kernel::Peskin4, &points, &forces, &mut twice);
    spread(&grid, Kernel::Peskin4, &points, &forces, &mut twice);
    for (a, b) in once.u.iter().zip(&twice.u) {
        assert!((2.0 * a - b).abs() < 1e-12);
    }
}

#[test]
fn spreading_and_interpolation_are_adjoint() {
    let grid = test_grid();
    let mut rng = SplitMix64::new(42);
    // Points everywhere, including next to and on the walls and outside [0, lx).
    let points = random_points(&mut rng, 60, (-1.0, 3.0), (0.0, grid.ly));
    let forces: Vec<[f64; 2]> = (0..60).map(|_| [rng.normal(), rng.normal()]).collect();
    let vel = random_velocity(&grid, &mut rng);
    for kernel in KERNELS {
        let (eulerian, lagrangian, scale) = adjoint_sides(&grid, kernel, &points, &forces, &vel);
        assert!(
            (eulerian - lagrangian).abs() <= 1e-12 * scale,
            "{kernel}: {eulerian} vs {lagrangian}"
        );
    }
}

/// A velocity field linear in x and y on the nodes (not periodic; used away from the seam).
fn linear_field(grid: &Grid, a: [f64; 3], b: [f64; 3]) -> MacVector {
    let mut vel = MacVector::zeros(grid);
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let (x, y) = grid.u_pos(i, j);
            vel.u[j * grid.nx + i] = a[0] + a[1] * x + a[2] * y;
        }
    }
    for j in 1..grid.ny {
        for i in 0..grid.nx {
            let (x, y) = grid.v_pos(i, j);
            vel.v[j * grid.nx + i] = b[0] + b[1] * x + b[2] * y;
        }
    }
    vel
}

#[test]
fn peskin_interpolates_linear_fields_exactly_away_from_walls() {
    let grid = test_grid();
    let (a, b) = ([0.3, -1.2, 2.5], [-0.7, 0.9, 1.6]);
    let vel = linear_field(&grid, a, b);
    let mut rng = SplitMix64::new(3);
    let points = random_points(
        &mut rng,
        50,
        (3.0 * grid.hx, grid.lx - 3.0 * grid.hx),
        (0.15, 0.55),
    );
    let got = interpolate(&grid, Kernel::Peskin4, &vel, &points);
    for (p, w) in points.iter().zip(&got) {
        let eu = a[0] + a[1] * p[0] + a[2] * p[1];
        let ev = b[0] + b[1] * p[0] + b[2] * p[1];
        assert!((w[0] - eu).abs() < 1e-12, "u at {p:?}: {} vs {eu}", w[0]);
        assert!((w[1] - ev).abs() < 1e-12, "v at {p:?}: {} vs {ev}", w[1]);
    }
}

#[test]
fn cosine_interpolates_constants_exactly_and_linear_fields_to_its_first_moment() {
    let grid = test_grid();
    let mut rng = SplitMix64::new(5);
    let points = random_points(
        &mut rng,
        50,
        (3.0 * grid.hx, grid.lx - 3.0 * grid.hx),
        (0.15, 0.55),
    );
    let constant = linear_field(&grid, [1.5, 0.0, 0.0], [-2.0, 0.0, 0.0]);
    for w in interpolate(&grid, Kernel::Cosine4, &constant, &points) {
        assert!((w[0] - 1.5).abs() < 1e-13 && (w[1] + 2.0).abs() < 1e-13);
    }
    let (a, b) = ([0.0, 1.0, 1.0], [0.0, 1.0, 1.0]);
    let vel = linear_field(&grid, a, b);
    let bound = 0.0212 * (grid.hx + grid.hy);
    for (p, w) in points
        .iter()
        .zip(interpolate(&grid, Kernel::Cosine4, &vel, &points))
    {
        let e = p[0] + p[1];
        assert!((w[0] - e).abs() <= bound && (w[1] - e).abs() <= bound);
    }
}

#[test]
fn interpolate_into_matches_interpolate() {
    let grid = test_grid();
    let vel = linear_field(&grid, [0.1, 0.2, 0.3], [0.4, 0.5, 0.6]);
    let points = vec![[0.01, 0.02], [1.99, 0.69], [-0.3, 0.35]];
    let mut out = vec![[f64::NAN; 2]; 3];
    interpolate_into(&grid, Kernel::Cosine4, &vel, &points, &mut out);
    assert_eq!(out, interpolate(&grid, Kernel::Cosine4, &vel, &points));
}

/// The Gaussian spreads a force with its total intact (away from the walls, where its 5σ
/// reach is cut) and is adjoint to its interpolation, like the 4-point kernels.
#[test]
fn gaussian_conserves_force_and_is_adjoint() {
    // non-square cells (hx = 0.0417, hy = 0.025): σ/hx ≠ σ/hy
    let grid = Grid::new(48, 40, 2.0, 1.0).unwrap();
    let kernel = Kernel::Gaussian {
        sigma: 1.2 * grid.hx,
    };
    let Kernel::Gaussian { sigma } = kernel else {
        unreachable!()
    };
    let mut rng = SplitMix64::new(11);
    let margin = GAUSSIAN_CUTOFF * sigma + grid.hy;
    let points = random_points(&mut rng, 30, (-0.5, 2.5), (margin, grid.ly - margin));
    let forces: Vec<[f64; 2]> = (0..30).map(|_| [rng.normal(), rng.normal()]).collect();
    assert_spread_conserves(&grid, kernel, &points, &forces);
    let vel = random_velocity(&grid, &mut rng);
    let (eulerian, lagrangian, _) = adjoint_sides(&grid, kernel, &points, &forces, &vel);
    assert!(
        (eulerian - lagrangian).abs() < 1e-11 * eulerian.abs().max(1.0),
        "{eulerian} vs {lagrangian}"
    );
}

/// Relative spread (max − min over mean) of the kernel-only pair coupling
/// `W = Σ_nodes δ(x − p) δ(x − q) h²` (x-force at `p`, u interpolated at `q = p + d`) over
/// 64 sub-cell placements of the pair.
fn pair_coupling_spread(grid: &Grid, kernel: Kernel, d: [f64; 2]) -> f64 {
    let mut rng = SplitMix64::new(5);
    let values: Vec<f64> = (0..64)
        .map(|_| {
            let p = [
                1.0 + rng.range(0.0, grid.hx),
                0.5 * grid.ly + rng.range(0.0, grid.hy),
            ];
            let q = [p[0] + d[0], p[1] + d[1]];
            let mut f = MacVector::zeros(grid);
            spread(grid, kernel, &[p], &[[1.0, 0.0]], &mut f);
            interpolate(grid, kernel, &f, &[q])[0][0]
        })
        .collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    (hi - lo) * values.len() as f64 / values.iter().sum::<f64>()
}

/// Why the Gaussian exists: how strongly two IB points couple through the grid should depend
/// on how far apart they are, not on where they sit in their cells. With σ ≥ h the
/// Gaussian's lattice sums are placement-independent up to its 5σ cut (measured 3.9e-6 at
/// σ = 1.25 h); Peskin's 4-point kernel varies by 6 % (measured), which is what
/// moved a thick rod's Jeffery period with a sub-cell shift
/// (results/convergence/jeffery_placement.md).
#[test]
fn gaussian_pair_coupling_does_not_depend_on_placement() {
    let grid = Grid::new(64, 32, 2.0, 1.0).unwrap();
    let h = grid.hx;
    let d = [0.7 * h, 0.3 * h];
    let gaussian = pair_coupling_spread(&grid, Kernel::Gaussian { sigma: 1.25 * h }, d);
    let peskin = pair_coupling_spread(&grid, Kernel::Peskin4, d);
    assert!(
        gaussian < 2e-5,
        "Gaussian pair coupling varies by {gaussian:e}"
    );
    assert!(
        peskin > 1e-2,
        "Peskin's should vary by percents: {peskin:e}"
    );
}

#[test]
fn gaussian_parses_and_takes_its_width() {
    let k: Kernel = "Gaussian".parse().unwrap();
    assert_eq!(k, Kernel::Gaussian { sigma: 0.0 });
    assert_eq!(k.with_sigma(0.02), Kernel::Gaussian { sigma: 0.02 });
    assert_eq!(Kernel::Peskin4.with_sigma(0.02), Kernel::Peskin4);
    assert_eq!(k.name(), "gaussian");
}

/// The spread force of one point has the Gaussian's variance σ² along both axes, in length
/// units, also on non-square cells (an hx/hy mix-up in σ/h would give σ²·(hy/hx)² or
/// σ²·(hx/hy)² along one of them).
#[test]
fn gaussian_spreads_with_its_physical_width_on_either_axis() {
    let grid = Grid::new(48, 40, 2.0, 1.0).unwrap();
    let sigma = 1.5 * grid.hx;
    let kernel = Kernel::Gaussian { sigma };
    let p = [1.013, 0.507];
    let mut f = MacVector::zeros(&grid);
    spread(&grid, kernel, &[p], &[[1.0, 0.0]], &mut f);
    let (mut mass, mut var_x, mut var_y) = (0.0, 0.0, 0.0);
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let (x, y) = grid.u_pos(i, j);
            let w = f.u[j * grid.nx + i] * grid.hx * grid.hy;
            mass += w;
            var_x += w * (x - p[0]).powi(2);
            var_y += w * (y - p[1]).powi(2);
        }
    }
    assert!((mass - 1.0).abs() < 1e-12, "{mass}");
    for (axis, v) in [("x", var_x), ("y", var_y)] {
        assert!(
            (v / (sigma * sigma) - 1.0).abs() < 1e-3,
            "variance along {axis}: {v:e} against σ² = {:e}",
            sigma * sigma
        );
    }
}

#[test]
#[should_panic(expected = "outside")]
fn gaussian_wider_than_its_stencil_is_refused() {
    let grid = Grid::new(64, 32, 2.0, 1.0).unwrap();
    let kernel = Kernel::Gaussian {
        sigma: 7.0 * grid.hx,
    };
    let mut f = MacVector::zeros(&grid);
    spread(&grid, kernel, &[[1.0, 0.5]], &[[1.0, 0.0]], &mut f);
}

/// Transfers through [`PointStencils`] are bitwise those of [`spread`] and [`interpolate_into`]
/// (the implicit schemes rely on it: a cached stencil must not move a committed result), for
/// every kernel, with points near, on and beyond the walls, on node rows and across the
/// periodic seam, some zero force components (which spreading skips) and a NaN one.
#[test]
fn cached_stencils_transfer_bitwise_like_the_plain_functions() {
    let grid = Grid::new(48, 40, 2.0, 1.0).unwrap();
    let mut rng = SplitMix64::new(7);
    for kernel in [
        Kernel::Cosine4,
        Kernel::Peskin4,
        Kernel::Gaussian { sigma: 1.5 / 24.0 },
        // the widest the scenes accept along y: 5.6 hy
        Kernel::Gaussian { sigma: 0.14 },
    ] {
        let mut points = random_points(&mut rng, 40, (-0.1, 2.1), (0.0, 1.0));
        points.extend(random_points(&mut rng, 10, (1.9, 2.0), (0.0, 0.05)));
        // beyond a wall, and on a u row and a v row (zero-weight rows of the 4-point kernels)
        points.extend([[0.7, -0.01], [0.9, 1.01], [1.1, 10.5 / 40.0], [0.3, 0.25]]);
        let forces: Vec<[f64; 2]> = (0..points.len())
            .map(|k| match k % 3 {
                0 => [0.0, rng.range(-1.0, 1.0)],
                1 => [rng.range(-1.0, 1.0), 0.0],
                _ => [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)],
            })
            .collect();
        // a NaN force spreads NaN, as on the plain path
        let mut forces = forces;
        forces[7] = [f64::NAN, 0.3];
        let stencils = PointStencils::new(&grid, kernel, &points);
        assert_eq!(stencils.len(), points.len());
        let (mut plain, mut cached) = (MacVector::zeros(&grid), MacVector::zeros(&grid));
        spread(&grid, kernel, &points, &forces, &mut plain);
        stencils.spread(&forces, &mut cached);
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&plain.u), bits(&cached.u), "{kernel}: spread u");
        assert_eq!(bits(&plain.v), bits(&cached.v), "{kernel}: spread v");
        assert!(plain.u.iter().any(|&x| x != 0.0) && plain.u.iter().any(|x| x.is_nan()));
        let vel = random_velocity(&grid, &mut rng);
        let mut out = vec![[0.0; 2]; points.len()];
        stencils.interpolate_into(&vel, &mut out);
        let want = interpolate(&grid, kernel, &vel, &points);
        let (got, want) = (bits(out.as_flattened()), bits(want.as_flattened()));
        assert_eq!(got, want, "{kernel}: interpolation");
    }
}
