//! The `stokeslet` scheme: creeping flow without a grid. A filament point moves with the
//! imposed flow at it plus the regularized-Stokeslet sum of every point's force
//! ([`crate::stokeslet`]), the blob being the Gaussian the IB `stokes` scheme converges to
//! (ε = 2σ of the Gaussian kernel). One step, as in [`super::stokes`]:
//!
//! 1. `U⁰ = U_bg(Xⁿ) + M(Xⁿ) F(Xⁿ)`; `X^{n+½} = Xⁿ + ½dt·U⁰` (where the mobility is evaluated);
//! 2. `(I − dt·M(X^{n+½}) K(Xⁿ)) ΔX = dt·(U_bg(X^{n+½}) + M(X^{n+½}) F(Xⁿ))`, `K = ∂F/∂X`
//!    exact, solved densely (LU); `X^{n+1} = Xⁿ + ΔX`.
//!
//! Backward Euler in the force, so Ks and Kb do not limit dt. The fluid state is not
//! touched (only its clock advances): the scheme has no grid, and the scene's grid only
//! fixes the guard's cell size. Contact forces, if on, are explicit (at Xⁿ), as in `stokes`.

use super::implicit::implicit_bodies;
use super::model::Simulation;
use crate::error::{ConfigError, Instability};
use crate::fluid::{Driving, exact};
use crate::ib::Kernel;
use crate::stokeslet::{Blob, matrix, velocities};
use nalgebra::DMatrix;

/// The blob of `kernel` (the Gaussian's ε = 2σ); `None` for the 4-point kernels, which the
/// scene build refuses with this scheme.
pub fn blob_of(kernel: Kernel) -> Option<Blob> {
    match kernel {
        Kernel::Gaussian { sigma } => Some(Blob::from_kernel_sigma(sigma)),
        _ => None,
    }
}

/// One `stokeslet` step (module docs).
pub fn step(sim: &mut Simulation) -> Result<(), Instability> {
    let (dt, t) = (sim.dt, sim.fluid_state.time);
    let blob = blob_of(sim.kernel).expect("scheme stokeslet needs the Gaussian kernel");
    let mu = sim.fluid.flow.nu();
    let ids = implicit_bodies(sim);
    sim.compute_forces(false);
    let xn = gather(ids.iter().map(|&k| sim.bodies[k].points.as_slice()));
    let fxn = gather(ids.iter().map(|&k| sim.work.forces[k].as_slice()));
    let n2 = xn.len();
    let mut u0 = vec![0.0; n2];
    velocities(blob, mu, &xn, &fxn, &mut u0);
    add_background(sim, &xn, t, &mut u0);
    let mid: Vec<f64> = xn.iter().zip(&u0).map(|(x, u)| x + 0.5 * dt * u).collect();
    let m = matrix(blob, mu, &mid);
    let k = dense_jacobian(sim, &ids, &xn);
    let mut rhs = &m * nalgebra::DVector::from_column_slice(&fxn);
    let mut bg = vec![0.0; n2];
    add_background(sim, &mid, t + 0.5 * dt, &mut bg);
    for (r, b) in rhs.iter_mut().zip(&bg) {
        *r = dt * (*r + b);
    }
    let mut a = m * k;
    a *= -dt;
    for i in 0..n2 {
        a[(i, i)] += 1.0;
    }
    let dx = a.lu().solve(&rhs).ok_or(Instability::LinearSolve {
        iterations: 0,
        residual: f64::INFINITY,
        step: sim.steps + 1,
        time: t + dt,
        dt,
    })?;
    sim.implicit_stats.solves += 1;
    scatter(sim, &ids, &mid, dx.as_slice(), dt);
    sim.fluid_state.time = t + dt;
    Ok(())
}

fn gather<'a>(parts: impl Iterator<Item = &'a [[f64; 2]]>) -> Vec<f64> {
    parts
        .flat_map(|p| p.iter().flat_map(|q| [q[0], q[1]]))
        .collect()
}

/// `X += ΔX`, the step's mean velocity `ΔX/dt` (the guard's) and `X^{n+½}` into the work
/// arrays.
fn scatter(sim: &mut Simulation, ids: &[usize], mid: &[f64], dx: &[f64], dt: f64) {
    let mut off = 0;
    for &k in ids {
        let n = sim.bodies[k].n_points();
        for i in 0..n {
            let (p, q) = (2 * (off + i), 2 * (off + i) + 1);
            sim.bodies[k].points[i][0] += dx[p];
            sim.bodies[k].points[i][1] += dx[q];
            sim.work.velocities[k][i] = [dx[p] / dt, dx[q] / dt];
            sim.work.mid_points[k][i] = [mid[p], mid[q]];
        }
        off += n;
    }
}

/// The imposed flow at the points: the channel's undisturbed Couette + Poiseuille profile
/// (linear shear for the shear scenes), added at each point as in free space.
fn add_background(sim: &Simulation, pts: &[f64], t: f64, out: &mut [f64]) {
    let flow = &sim.fluid.flow;
    let g = match flow.driving {
        Driving::Constant(g) => g,
        Driving::Oscillatory { .. } => flow.driving.at(t),
    };
    let ly = sim.grid.ly;
    for (o, p) in out.chunks_exact_mut(2).zip(pts.chunks_exact(2)) {
        let y = p[1];
        o[0] += exact::couette(y, ly, flow.wall_bottom, flow.wall_top)
            + exact::poiseuille(y, ly, g, flow.nu());
    }
}

/// The filaments' force Jacobian `K = ∂F/∂X` at `xn`, dense (block diagonal per body).
fn dense_jacobian(sim: &Simulation, ids: &[usize], xn: &[f64]) -> DMatrix<f64> {
    let n2 = xn.len();
    let mut kmat = DMatrix::<f64>::zeros(n2, n2);
    let mut off = 0;
    for &k in ids {
        let body = &sim.bodies[k];
        let n = body.n_points();
        let pts: Vec<[f64; 2]> = xn[2 * off..2 * (off + n)]
            .chunks_exact(2)
            .map(|c| [c[0], c[1]])
            .collect();
        let mut e = vec![[0.0; 2]; n];
        let mut col = vec![[0.0; 2]; n];
        for c in 0..2 * n {
            e[c / 2][c % 2] = 1.0;
            body.force_jacobian_times(&pts, &e, &mut col);
            e[c / 2][c % 2] = 0.0;
            for (i, v) in col.iter().enumerate() {
                kmat[(2 * (off + i), 2 * off + c)] = v[0];
                kmat[(2 * (off + i) + 1, 2 * off + c)] = v[1];
            }
        }
        off += n;
    }
    kmat
}

/// What the scheme needs of a scene, checked before the run: the Gaussian kernel (its σ is
/// the blob's width) and no target-point walls (free space: the walls' penalty points would
/// need the channel's Green's function).
pub fn check_scene(kernel: Kernel, bodies: &[crate::body::Body]) -> Result<(), ConfigError> {
    if blob_of(kernel).is_none() {
        return Err(ConfigError::invalid(
            "kernel",
            format!(
                "scheme = \"stokeslet\" needs kernel = \"gaussian\" (its kernel_sigma σ sets \
                 the blob width ε = 2σ); got kernel = \"{}\"",
                kernel.name()
            ),
        ));
    }
    if let Some(w) = bodies.iter().find(|b| b.is_wall()) {
        return Err(ConfigError::invalid(
            "scheme",
            format!(
                "scheme = \"stokeslet\" is free space and takes filaments only; this scene has \
                 the wall `{}` (use scheme = \"stokes\")",
                w.name
            ),
        ));
    }
    Ok(())
}
