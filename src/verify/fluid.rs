//! Fluid-solver checks: exact steady profiles, the oscillatory channel series solution,
//! convergence orders, discrete divergence, and the direct solvers' inversions.

use super::{Check, observed_order};
use crate::fluid::operators::{laplacian_p, laplacian_u, laplacian_v, max_divergence};
use crate::fluid::{Driving, FlowParams, FluidSolver, FluidState, exact};
use crate::grid::{Grid, MacVector};
use crate::rng::SplitMix64;
use std::f64::consts::PI;

/// The fluid checks, in the order `ibsweep verify` prints them.
pub fn checks() -> Vec<super::NamedCheck> {
    vec![
        ("poisson_inverse", poisson_inverse),
        ("helmholtz_inverse", helmholtz_inverse),
        ("couette_steady", couette_steady),
        ("poiseuille_steady_re1", || poiseuille_steady(1.0)),
        ("poiseuille_steady_re0.1", || poiseuille_steady(0.1)),
        ("oscillatory_time_order", oscillatory_time_order),
        ("oscillatory_space_order", oscillatory_space_order),
        ("divergence_every_step", divergence_every_step),
        ("ns2d_time_order", ns2d_time_order),
    ]
}

fn flow(re: f64, driving: Driving, wall_bottom: f64, wall_top: f64) -> FlowParams {
    FlowParams {
        re,
        driving,
        wall_bottom,
        wall_top,
        advection: true,
    }
}

/// Advance from `state` to `t_end` with fixed `dt` (the last step is shortened to land on it).
pub fn run_to(solver: &mut FluidSolver, state: &mut FluidState, dt: f64, t_end: f64) {
    let force = MacVector::zeros(&solver.grid);
    let mut half = state.clone();
    let n = ((t_end - state.time) / dt - 1e-9).ceil() as usize;
    let dt = (t_end - state.time) / n as f64;
    for _ in 0..n {
        solver.step(state, &force, dt, &mut half);
    }
}

/// Poisson: random zero-mean right-hand side, solve, apply the stencil, compare.
pub fn poisson_inverse() -> Check {
    let grid = Grid::new(48, 20, 2.0, 0.7).unwrap();
    let mut solver = FluidSolver::new(grid, flow(1.0, Driving::Constant(0.0), 0.0, 0.0));
    let mut rng = SplitMix64::new(7);
    let mut rhs: Vec<f64> = (0..grid.cells()).map(|_| rng.normal()).collect();
    let mean = rhs.iter().sum::<f64>() / rhs.len() as f64;
    rhs.iter_mut().for_each(|x| *x -= mean);
    let mut phi = rhs.clone();
    solver.solve_poisson(&mut phi);
    let mut back = vec![0.0; grid.cells()];
    laplacian_p(&grid, &phi, &mut back);
    let res = max_rel_diff(&back, &rhs);
    let phi_mean = phi.iter().sum::<f64>() / phi.len() as f64;
    // and the other way round: a random φ (zero mean) is recovered from L φ
    let mut phi0: Vec<f64> = (0..grid.cells()).map(|_| rng.normal()).collect();
    let m0 = phi0.iter().sum::<f64>() / phi0.len() as f64;
    phi0.iter_mut().for_each(|x| *x -= m0);
    let mut r = vec![0.0; grid.cells()];
    laplacian_p(&grid, &phi0, &mut r);
    solver.solve_poisson(&mut r);
    let rec = max_rel_diff(&r, &phi0);
    let err = res.max(rec).max(phi_mean.abs());
    Check::error(
        "poisson_inverse",
        err,
        1e-11,
        format!("48×20 random rhs: residual {res:.1e}, recovery {rec:.1e}, mean {phi_mean:.1e}"),
    )
}

/// Helmholtz `(I − cL)` for u (quadratic-ghost walls) and v: random solutions recovered.
pub fn helmholtz_inverse() -> Check {
    let grid = Grid::new(40, 24, 1.0, 0.5).unwrap();
    let re = 0.1;
    let mut solver = FluidSolver::new(grid, flow(re, Driving::Constant(0.0), 0.0, 0.0));
    let (tau, theta) = (0.01, 0.5);
    let c = tau * theta / re;
    let mut rng = SplitMix64::new(11);
    let x: Vec<f64> = (0..grid.cells()).map(|_| rng.normal()).collect();
    let mut lx = vec![0.0; grid.cells()];
    laplacian_u(&grid, &x, 0.0, 0.0, &mut lx);
    let mut b: Vec<f64> = x.iter().zip(&lx).map(|(a, l)| a - c * l).collect();
    solver.solve_helmholtz_u(tau, theta, &mut b);
    let eu = max_rel_diff(&b, &x);
    let mut xv: Vec<f64> = (0..grid.v_len()).map(|_| rng.normal()).collect();
    let nx = grid.nx;
    let nyv = grid.ny;
    xv[..nx].iter_mut().for_each(|v| *v = 0.0);
    xv[nyv * nx..].iter_mut().for_each(|v| *v = 0.0);
    let mut lv = vec![0.0; grid.v_len()];
    laplacian_v(&grid, &xv, &mut lv);
    let mut bv: Vec<f64> = xv.iter().zip(&lv).map(|(a, l)| a - c * l).collect();
    solver.solve_helmholtz_v(tau, theta, &mut bv[nx..nyv * nx]);
    let ev = max_rel_diff(&bv[nx..nyv * nx], &xv[nx..nyv * nx]);
    Check::error(
        "helmholtz_inverse",
        eu.max(ev),
        1e-11,
        format!("40×24, c = {c}: u {eu:.1e}, v {ev:.1e}"),
    )
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Error of every u against `profile(y)` and of every v against zero.
fn profile_error(grid: &Grid, vel: &MacVector, profile: impl Fn(f64) -> f64) -> f64 {
    let mut e = 0.0f64;
    for j in 0..grid.ny {
        let y = (j as f64 + 0.5) * grid.hy;
        let exact = profile(y);
        for i in 0..grid.nx {
            e = e.max((vel.u[j * grid.nx + i] - exact).abs());
        }
    }
    for &v in &vel.v {
        e = e.max(v.abs());
    }
    e
}

/// Couette flow started from rest reaches the exact linear profile.
pub fn couette_steady() -> Check {
    let grid = Grid::new(8, 16, 1.0, 1.0).unwrap();
    let mut solver = FluidSolver::new(grid, flow(1.0, Driving::Constant(0.0), -1.0, 1.0));
    let mut state = FluidState::at_rest(&grid);
    run_to(&mut solver, &mut state, 1e-3, 4.0);
    let e = profile_error(&grid, &state.vel, |y| exact::couette(y, 1.0, -1.0, 1.0));
    Check::error(
        "couette_steady",
        e,
        1e-12,
        "8×16, walls ∓1, from rest to t = 4",
    )
}

/// Poiseuille flow (g = 12/Re) started from rest reaches the exact parabola.
pub fn poiseuille_steady(re: f64) -> Check {
    let grid = Grid::new(8, 16, 1.0, 1.0).unwrap();
    let g = 12.0 / re;
    let mut solver = FluidSolver::new(grid, flow(re, Driving::Constant(g), 0.0, 0.0));
    let mut state = FluidState::at_rest(&grid);
    // decay of the slowest mode is exp(−π²t/Re): run 4 Re time units
    run_to(&mut solver, &mut state, 1e-3 * re, 4.0 * re);
    let e = profile_error(&grid, &state.vel, |y| {
        exact::poiseuille(y, 1.0, g, 1.0 / re)
    }) / 1.5;
    let name = if re == 1.0 {
        "poiseuille_steady_re1"
    } else {
        "poiseuille_steady_re0.1"
    };
    Check::error(
        name,
        e,
        1e-12,
        format!("8×16, Re = {re}, from rest; error relative to u_max = 1.5"),
    )
}

const OSC_RE: f64 = 1.0;
const OSC_OMEGA: f64 = 2.0 * PI;
const OSC_T: f64 = 0.5;

/// Max error of the oscillatory (SOF, φ = 0) channel flow at t = 0.5 against the series.
fn oscillatory_error(ny: usize, dt: f64) -> f64 {
    let grid = Grid::new(4, ny, 1.0, 1.0).unwrap();
    let amp = 12.0 / OSC_RE;
    let driving = Driving::Oscillatory {
        amplitude: amp,
        omega: OSC_OMEGA,
        phase: 0.0,
    };
    let mut solver = FluidSolver::new(grid, flow(OSC_RE, driving, 0.0, 0.0));
    let mut state = FluidState::at_rest(&grid);
    run_to(&mut solver, &mut state, dt, OSC_T);
    profile_error(&grid, &state.vel, |y| {
        exact::oscillatory_channel(y, OSC_T, 1.0, 1.0 / OSC_RE, amp, OSC_OMEGA, 0.0, 4000)
    })
}

/// Temporal order against the exact series, on a grid fine enough that space error is small.
pub fn oscillatory_time_order() -> Check {
    let dts = [0.04, 0.02, 0.01, 0.005];
    let errs: Vec<f64> = dts.iter().map(|&dt| oscillatory_error(1024, dt)).collect();
    let p = observed_order(&dts, &errs);
    Check::order(
        "oscillatory_time_order",
        p,
        1.8,
        2.2,
        format!("ny = 1024, dt {:?}: errors {}", dts, fmt_errs(&errs)),
    )
}

/// Spatial order against the exact series with dt ∝ h² (time error negligible).
pub fn oscillatory_space_order() -> Check {
    let nys = [16usize, 32, 64, 128];
    let hs: Vec<f64> = nys.iter().map(|&n| 1.0 / n as f64).collect();
    let errs: Vec<f64> = nys
        .iter()
        .map(|&n| oscillatory_error(n, 0.25 / (n * n) as f64))
        .collect();
    let p = observed_order(&hs, &errs);
    Check::order(
        "oscillatory_space_order",
        p,
        1.8,
        2.2,
        format!("ny {:?}, dt = h²/4: errors {}", nys, fmt_errs(&errs)),
    )
}

fn fmt_errs(e: &[f64]) -> String {
    e.iter()
        .map(|x| format!("{x:.2e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A divergence-free 2D perturbation of Poiseuille flow, built from a stream function at
/// the cell corners so that it is discretely divergence-free.
pub fn perturbed_poiseuille(grid: &Grid, amplitude: f64) -> MacVector {
    let (nx, ny) = (grid.nx, grid.ny);
    let psi = |i: usize, j: usize| {
        let x = i as f64 * grid.hx;
        let y = j as f64 * grid.hy;
        let s = (PI * y / grid.ly).sin();
        amplitude
            * s
            * s
            * (2.0 * PI * x / grid.lx).sin()
            * (1.0 + 0.5 * (4.0 * PI * x / grid.lx).cos())
    };
    let mut vel = MacVector::zeros(grid);
    for j in 0..ny {
        let y = (j as f64 + 0.5) * grid.hy;
        for i in 0..nx {
            vel.u[j * nx + i] =
                exact::poiseuille(y, grid.ly, 12.0, 1.0) + (psi(i, j + 1) - psi(i, j)) / grid.hy;
        }
    }
    for j in 1..ny {
        for i in 0..nx {
            vel.v[j * nx + i] = -(psi(i + 1, j) - psi(i, j)) / grid.hx;
        }
    }
    vel
}

/// A smooth body-force field (not divergence-free) so the projection has work to do.
fn swirl_force(grid: &Grid) -> MacVector {
    let mut f = MacVector::zeros(grid);
    let (nx, ny) = (grid.nx, grid.ny);
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = grid.u_pos(i, j);
            f.u[j * nx + i] = 5.0 * (2.0 * PI * x / grid.lx).cos() * (PI * y / grid.ly).sin();
        }
    }
    for j in 1..ny {
        for i in 0..nx {
            let (x, y) = grid.v_pos(i, j);
            f.v[j * nx + i] = 3.0 * (2.0 * PI * x / grid.lx).sin() * (2.0 * PI * y / grid.ly).cos();
        }
    }
    f
}

/// Max |D u| after every one of 200 steps of a forced 2D flow with advection and moving walls.
pub fn divergence_every_step() -> Check {
    let grid = Grid::new(64, 32, 2.0, 1.0).unwrap();
    let mut solver = FluidSolver::new(grid, flow(10.0, Driving::Constant(1.2), -0.5, 0.5));
    let mut state = FluidState {
        vel: perturbed_poiseuille(&grid, 0.05),
        p: vec![0.0; grid.cells()],
        time: 0.0,
    };
    let force = swirl_force(&grid);
    let mut half = state.clone();
    let mut worst = 0.0f64;
    for _ in 0..200 {
        solver.step(&mut state, &force, 2e-3, &mut half);
        let d = max_divergence(&grid, &state.vel) * grid.hx / state.vel.max_abs();
        worst = worst.max(d);
    }
    Check::error(
        "divergence_every_step",
        worst,
        1e-13,
        "64×32, Re = 10, 200 steps; max|Du|·h/max|u|",
    )
}

/// Temporal self-convergence of the full 2D Navier–Stokes step (advection, pressure, forcing).
pub fn ns2d_time_order() -> Check {
    let grid = Grid::new(32, 16, 2.0, 1.0).unwrap();
    let t_end: f64 = 0.2;
    let dts = [0.008, 0.004, 0.002, 0.001, 0.0005];
    let finals: Vec<MacVector> = dts
        .iter()
        .map(|&dt| {
            let mut solver = FluidSolver::new(grid, flow(10.0, Driving::Constant(1.2), -0.5, 0.5));
            let mut state = FluidState {
                vel: perturbed_poiseuille(&grid, 0.2),
                p: vec![0.0; grid.cells()],
                time: 0.0,
            };
            let force = swirl_force(&grid);
            let mut half = state.clone();
            let n = (t_end / dt).round() as usize;
            for _ in 0..n {
                solver.step(&mut state, &force, dt, &mut half);
            }
            state.vel
        })
        .collect();
    let diffs: Vec<f64> = finals
        .windows(2)
        .map(|w| {
            let du = w[0]
                .u
                .iter()
                .zip(&w[1].u)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let dv = w[0]
                .v
                .iter()
                .zip(&w[1].v)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            du.max(dv)
        })
        .collect();
    let p = observed_order(&dts[..diffs.len()], &diffs);
    Check::order(
        "ns2d_time_order",
        p,
        1.8,
        2.3,
        format!(
            "32×16, Re = 10, dt {:?}: successive differences {}",
            dts,
            fmt_errs(&diffs)
        ),
    )
}
