//! The `stokeslet` scheme: creeping flow without a grid. A filament point moves with the
//! imposed flow at it plus the regularized-Stokeslet sum of every point's force
//! ([`crate::stokeslet`]), the blob being the Gaussian the IB `stokes` scheme converges to
//! (ε = 2σ of the Gaussian kernel). One step, backward Euler in the force as in
//! [`super::stokes`]:
//!
//! ```text
//! (I − dt·M(Xⁿ) K(Xⁿ) P) ΔX = dt·(U_bg(Xⁿ) + M(Xⁿ) F(Xⁿ)),      X^{n+1} = Xⁿ + ΔX,
//! ```
//!
//! `M` the dense regularized-Stokeslet mobility (free space, or the channel's Green's function
//! with `stokeslet_walls`: [`crate::stokeslet::channel`]), `K = ∂F/∂X` the exact Jacobian and
//! `P` the projection that removes each free body's rigid rotation (about its centroid) from ΔX,
//! solved densely (LU); the rotation part of ΔX is then applied as a finite rotation ([`scatter`]).
//!
//! Why `P`, the mobility at Xⁿ and a co-rotational update: a straight filament in shear
//! stays straight (its forces are along it, and so are the velocities they induce), and a
//! linearised implicit Euler step is not rotation-covariant. Three O(dt²)-per-step defects
//! bowed it, and at VFF = 1000 buckling grew the bow to 1.5 % of L in a quarter-turn:
//! `K` applied to a rigid rotation ω gives `ω ẑ×F`, the prestress turning with the body,
//! normal to the filament and not linear along it (`P` drops it, an O(dt) change to the
//! force, the order of the step); `M` at `X^{n+½}` maps forces along the filament to
//! velocities off it (so `M(Xⁿ)`); and adding a rotation's displacement linearly to points
//! that also slide unevenly along the filament bends the line (so the rotation is applied as
//! a finite rotation, [`scatter`]). With the three, the bow is round-off, amplified by the
//! buckling instability (tests/stokeslet.rs). Ks and Kb still do not limit dt: the stiff
//! modes are deformations, which `P` leaves implicit.
//!
//! With `inextensible` every filament link is held at its rest length: the step becomes the
//! saddle system `[A, −dt·M Gᵀ; G, 0][ΔX; T] = [rhs; −g(Xⁿ)]` ([`link_constraints`],
//! [`saddle`]), the link tensions `T` its Lagrange multipliers (Tornberg & Shelley 2004).
//! The build refuses it for points closer than 0.62σ, where the smoothed flow leaves the
//! tension undetermined (docs/stokeslet.md, "Inextensible filaments").
//!
//! The fluid state is not touched (only its clock advances): the scheme has no grid, and the
//! scene's grid only fixes the guard's cell size. Contact forces, if on, are explicit (at
//! Xⁿ), as in `stokes`.

use super::implicit::implicit_bodies;
use super::model::Simulation;
use crate::error::{ConfigError, Instability};
use crate::fluid::{Driving, exact};
use crate::ib::Kernel;
use crate::stokeslet::channel::Channel;
use crate::stokeslet::{Blob, matrix};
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
    let m = mobility(sim, blob, mu, &xn)?;
    let mut k = dense_jacobian(sim, &ids, &xn);
    project_rotations(sim, &ids, &xn, &mut k);
    let mut rhs = &m * nalgebra::DVector::from_column_slice(&fxn);
    let mut bg = vec![0.0; n2];
    add_background(sim, &xn, t, &mut bg);
    for (r, b) in rhs.iter_mut().zip(&bg) {
        *r = dt * (*r + b);
    }
    let links = if sim.inextensible {
        Some(link_constraints(sim, &ids, &xn))
    } else {
        None
    };
    let mut a = &m * k;
    a *= -dt;
    for i in 0..n2 {
        a[(i, i)] += 1.0;
    }
    let (a, rhs) = match links {
        Some((g, residual)) => saddle(a, &m, &g, &residual, rhs, dt),
        None => (a, rhs),
    };
    let dx = a.lu().solve(&rhs).ok_or(Instability::LinearSolve {
        iterations: 0,
        residual: f64::INFINITY,
        step: sim.steps + 1,
        time: t + dt,
        dt,
    })?;
    sim.implicit_stats.solves += 1;
    scatter(sim, &ids, &xn, &dx.as_slice()[..n2], dt);
    sim.fluid_state.time = t + dt;
    Ok(())
}

/// With `inextensible`: the links' constraint rows `G` (one per link, `∂g/∂X` with
/// `g = (|X_{i+1} − X_i|² − ds²)/(2ds)`, the rest spacing ds) and the residuals `g(Xⁿ)`.
/// Solving `G ΔX = −g(Xⁿ)` holds the links to second order in ΔX and pulls back the drift
/// of the last step, so the lengths do not wander (the penalty of Tornberg & Shelley 2004,
/// taken at full strength).
fn link_constraints(sim: &Simulation, ids: &[usize], xn: &[f64]) -> (DMatrix<f64>, Vec<f64>) {
    let n2 = xn.len();
    let rows: usize = ids
        .iter()
        .map(|&k| sim.bodies[k].n_points().saturating_sub(1))
        .sum();
    let mut g = DMatrix::<f64>::zeros(rows, n2);
    let mut residual = Vec::with_capacity(rows);
    let (mut off, mut row) = (0, 0);
    for &k in ids {
        let body = &sim.bodies[k];
        let n = body.n_points();
        let ds = body.as_filament().map_or(0.0, |f| f.ds);
        for i in 0..n.saturating_sub(1) {
            let (a, b) = (2 * (off + i), 2 * (off + i + 1));
            let e = [(xn[b] - xn[a]) / ds, (xn[b + 1] - xn[a + 1]) / ds];
            for d in 0..2 {
                g[(row, b + d)] = e[d];
                g[(row, a + d)] = -e[d];
            }
            residual.push(0.5 * ds * (e[0] * e[0] + e[1] * e[1] - 1.0));
            row += 1;
        }
        off += n;
    }
    (g, residual)
}

/// The step with the link constraints: `[A, −dt·M Gᵀ; G, 0] [ΔX; T] = [rhs; −g]`, the
/// tensions `T` the Lagrange multipliers whose force `Gᵀ T` moves the points with the rest.
fn saddle(
    a: DMatrix<f64>,
    m: &DMatrix<f64>,
    g: &DMatrix<f64>,
    residual: &[f64],
    rhs: nalgebra::DVector<f64>,
    dt: f64,
) -> (DMatrix<f64>, nalgebra::DVector<f64>) {
    let (n2, nc) = (a.nrows(), g.nrows());
    let mut s = DMatrix::<f64>::zeros(n2 + nc, n2 + nc);
    s.view_mut((0, 0), (n2, n2)).copy_from(&a);
    s.view_mut((0, n2), (n2, nc))
        .copy_from(&(m * g.transpose() * (-dt)));
    s.view_mut((n2, 0), (nc, n2)).copy_from(g);
    let mut r = nalgebra::DVector::<f64>::zeros(n2 + nc);
    r.rows_mut(0, n2).copy_from(&rhs);
    for (i, g) in residual.iter().enumerate() {
        r[n2 + i] = -g;
    }
    (s, r)
}

/// The dense mobility at the points: the channel's Green's function with
/// `stokeslet_walls` ([`Channel`]), else free space. A point outside the channel stops the run.
fn mobility(
    sim: &Simulation,
    blob: Blob,
    mu: f64,
    xn: &[f64],
) -> Result<DMatrix<f64>, Instability> {
    if !sim.stokeslet_walls {
        return Ok(matrix(blob, mu, xn));
    }
    channel_of(sim, blob)
        .matrix(mu, xn)
        .map_err(|why| Instability::NonFinite {
            quantity: format!("stokeslet mobility ({why})"),
            step: sim.steps + 1,
            time: sim.fluid_state.time,
            dt: sim.dt,
        })
}

fn gather<'a>(parts: impl Iterator<Item = &'a [[f64; 2]]>) -> Vec<f64> {
    parts
        .flat_map(|p| p.iter().flat_map(|q| [q[0], q[1]]))
        .collect()
}

/// `X^{n+1}` from ΔX, co-rotationally: each body's ΔX is split into its mean `V`, its
/// least-squares rotation `ω = Σ r×ΔX / Σ|r|²` about the centroid `c` and the rest `D`, and
/// `X^{n+1} = c + V + R(ω)(r + D)` with `R(ω)` the finite rotation (`= Xⁿ + ΔX + O(ω²)`,
/// so the step's order is kept). Adding a rotation's displacement linearly would bow a
/// straight filament whose points also slide along it unevenly (module docs). Into the
/// work arrays: the step's velocity `(X^{n+1} − Xⁿ)/dt` (the guard's) and the points the
/// mobility was evaluated at.
fn scatter(sim: &mut Simulation, ids: &[usize], xn: &[f64], dx: &[f64], dt: f64) {
    let mut off = 0;
    for &k in ids {
        let n = sim.bodies[k].n_points();
        let (x, d) = (&xn[2 * off..2 * (off + n)], &dx[2 * off..2 * (off + n)]);
        let mean = |v: &[f64], a: usize| v.iter().skip(a).step_by(2).sum::<f64>() / n as f64;
        let (c, v) = ([mean(x, 0), mean(x, 1)], [mean(d, 0), mean(d, 1)]);
        let (mut torque, mut inertia) = (0.0, 0.0);
        for i in 0..n {
            let r = [x[2 * i] - c[0], x[2 * i + 1] - c[1]];
            torque += r[0] * d[2 * i + 1] - r[1] * d[2 * i];
            inertia += r[0] * r[0] + r[1] * r[1];
        }
        let w = if inertia > 0.0 { torque / inertia } else { 0.0 };
        let (sw, cw) = w.sin_cos();
        for i in 0..n {
            let r = [x[2 * i] - c[0], x[2 * i + 1] - c[1]];
            // the rest D = ΔX − V − ω ẑ×r, added before the finite rotation
            let q = [
                r[0] + d[2 * i] - v[0] + w * r[1],
                r[1] + d[2 * i + 1] - v[1] - w * r[0],
            ];
            let new = [
                c[0] + v[0] + cw * q[0] - sw * q[1],
                c[1] + v[1] + sw * q[0] + cw * q[1],
            ];
            let p = &mut sim.bodies[k].points[i];
            sim.work.velocities[k][i] = [(new[0] - p[0]) / dt, (new[1] - p[1]) / dt];
            *p = new;
            sim.work.mid_points[k][i] = [x[2 * i], x[2 * i + 1]];
        }
        off += n;
    }
}

/// The scheme's velocity at `field` points (flattened `[x0, y0, …]`), which no grid holds:
/// the imposed flow plus the blobs' flow of every filament point's current force (elastic and
/// tethers; contact is left out), through the channel's Green's function with
/// `stokeslet_walls`, else free space. The flow rates of the membrane's section are taken
/// from it (the fluid state of this scheme is the initial flow, unchanged). A field point on
/// or outside a wall is an error.
pub fn velocity_at(sim: &Simulation, field: &[f64]) -> Result<Vec<f64>, String> {
    let blob = blob_of(sim.kernel).ok_or("scheme stokeslet needs the Gaussian kernel")?;
    let mu = sim.fluid.flow.nu();
    let ids = implicit_bodies(sim);
    let xs = gather(ids.iter().map(|&k| sim.bodies[k].points.as_slice()));
    let fs: Vec<f64> = ids
        .iter()
        .flat_map(|&k| sim.bodies[k].current_forces())
        .flatten()
        .collect();
    let mut out = vec![0.0; field.len()];
    add_background(sim, field, sim.fluid_state.time, &mut out);
    // with walls, the channel and its modes: a field–source pair's gap is at least the
    // sources' own wall distance, half of what `modes_for(&xs)` assumes for two sources
    let walls = if sim.stokeslet_walls {
        let channel = channel_of(sim, blob);
        let mut all = xs.clone();
        all.extend_from_slice(field);
        channel.modes_for(&all)?; // every point inside the channel
        let d = xs
            .iter()
            .skip(1)
            .step_by(2)
            .map(|&y| y.min(sim.grid.ly - y))
            .fold(f64::INFINITY, f64::min);
        Some((
            channel,
            channel.mode_inverses(channel.modes_for_gap(d.max(blob.eps))),
        ))
    } else {
        None
    };
    let at = |v: &[f64], i: usize| [v[2 * i], v[2 * i + 1]];
    for i in 0..field.len() / 2 {
        for j in 0..xs.len() / 2 {
            let (p, q) = (at(field, i), at(&xs, j));
            let t = match &walls {
                Some((channel, inv)) => channel.tensor(inv, p, q),
                None => blob.tensor([p[0] - q[0], p[1] - q[1]]),
            };
            out[2 * i] += (t[0][0] * fs[2 * j] + t[0][1] * fs[2 * j + 1]) / mu;
            out[2 * i + 1] += (t[1][0] * fs[2 * j] + t[1][1] * fs[2 * j + 1]) / mu;
        }
    }
    Ok(out)
}

/// The channel of the scene's grid for the blob (`stokeslet_walls`).
fn channel_of(sim: &Simulation, blob: Blob) -> Channel {
    Channel {
        blob,
        lx: sim.grid.lx,
        ly: sim.grid.ly,
    }
}

/// The imposed flow at the points: the channel's undisturbed Couette + Poiseuille profile
/// (linear shear for the shear scenes), added at each point; the mobility's disturbance
/// vanishes on the walls (with `stokeslet_walls`), which move with this profile.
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

/// `K ← K P`: each free body's rigid rotation about its centroid, `R_k = ẑ×(X_k − c)`,
/// removed from the displacement before `K` acts, `P = I − R Rᵀ/(RᵀR)` per body (module
/// docs). A tethered body (pinned or clamped) is left whole: its tethers resist turning, and
/// without their stiffness in the implicit part a pinned membrane took up its load over
/// ≈ 0.2 time units at dt = 1e-3 instead of within a step (q_bottom at t = 0.04: 0.133
/// against IB `stokes`'s 0.0076; 0.0079 with the body left whole).
fn project_rotations(sim: &Simulation, ids: &[usize], xn: &[f64], k: &mut DMatrix<f64>) {
    let n2 = xn.len();
    let mut off = 0;
    for &b in ids {
        let n = sim.bodies[b].n_points();
        if sim.bodies[b]
            .as_filament()
            .is_some_and(|f| f.first_end.tethered_points() + f.last_end.tethered_points() > 0)
        {
            off += n;
            continue;
        }
        let block = &xn[2 * off..2 * (off + n)];
        let c = [
            block.iter().step_by(2).sum::<f64>() / n as f64,
            block.iter().skip(1).step_by(2).sum::<f64>() / n as f64,
        ];
        let mut r = nalgebra::DVector::<f64>::zeros(n2);
        for i in 0..n {
            r[2 * (off + i)] = -(block[2 * i + 1] - c[1]);
            r[2 * (off + i) + 1] = block[2 * i] - c[0];
        }
        let rr = r.norm_squared();
        if rr > 0.0 {
            // K P = K − (K R) Rᵀ / RᵀR
            let kr = &*k * &r;
            *k -= kr * r.transpose() / rr;
        }
        off += n;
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
/// the blob's width) and no target-point walls (their penalty points are not coupled to the
/// Green's function; the channel's flat walls are in it).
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
                "scheme = \"stokeslet\" takes filaments only (its walls are the channel's flat \
                 ones); this scene has the wall `{}` (use scheme = \"stokes\")",
                w.name
            ),
        ));
    }
    Ok(())
}
