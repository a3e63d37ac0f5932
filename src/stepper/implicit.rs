//! Implicit elastic forces (schemes `implicit` and `implicit_cn`): the Lai–Peskin step of
//! [`super`] with the filaments' force taken at the end (θ = 1) or the middle (θ = ½) of the
//! step instead of at its start, linearised about `Xⁿ` (Newren, Fogelson, Guy & Kirby 2007
//! in spirit: spreading and interpolation stay at the predicted `X^{n+½}`).
//!
//! A stage is affine in its force, `u^{n+1} = u₁ + R S F`, where `u₁` is the stage with the
//! explicit force `F(Xⁿ)` and `R` the fluid's linear response ([`FluidSolver::response`]).
//! With `F = F(Xⁿ) + θ K ΔX` (`K = ∂F/∂X` at `Xⁿ`) and `ΔX = dt·J·½(uⁿ + u^{n+1})`:
//!
//! ```text
//! (I − ½θ dt · W K) ΔX = dt·J·½(uⁿ + u₁),        W = J R S  (Lagrangian mobility)
//! ```
//!
//! solved by GMRES; each product costs one response (three direct solves). The preconditioner
//! is the same matrix assembled densely — `W` column by column, `K` exactly —
//! and LU-factorised. It ages as the bodies move, and is rebuilt when the GMRES iterations
//! of a step exceed the average cost per step since the last build (build cost = `2N`
//! responses, plus the iterations so far) — the rule that minimises the long-run average.
//! GMRES's first guess is the cubic through the last four steps' `ΔX`
//! ([`HISTORY`]): on the two-filament L = 0.3, K = 32 case a step takes 2.45 iterations
//! instead of 7.45 with the last `ΔX` alone. GMRES returns `ΔX` as a combination of its
//! products' arguments ([`gmres::GmresOutcome::combination`]) without a last product to check
//! it, and the same combination of those products' fluid responses is the response to the
//! solved force (the response is linear): a step makes one product per iteration and one per
//! GMRES cycle for its residual (plus the true residual after a cycle that ends short of the
//! tolerance), and no other fluid solve for the force (the `stokes` scheme and a zero
//! right-hand side still solve their response once). The fluid is then advanced with the
//! solved force and the points are moved by the interpolated velocity exactly as in the
//! explicit scheme, so `X` always follows the fluid.
//!
//! The `stokes` scheme ([`super::stokes`]) uses the same solve with the steady Stokes response
//! in place of `R` and the coupling `θ·dt` in place of `½θ·dt` (its velocity is the response
//! to the step's force itself, not the mean of two stages); `force_solve` and the
//! preconditioner are shared.
//!
//! Only filaments are implicit, a thick filament's satellite springs included
//! ([`crate::body::ribbon`]; its satellites are unknowns of the solve); target walls keep
//! their explicit penalty force. For bitwise-identical resumes the points the preconditioner
//! was built at and the past `ΔX` are part of the checkpoint ([`CacheSnapshot`],
//! [`restore_cache`]), as named fields of the simulation's snapshot ([`crate::sim::snapshot`]).
//!
//! [`FluidSolver::response`]: crate::fluid::FluidSolver::response

use super::dense_lu::DenseLu;
use super::gmres;
use super::model::Simulation;
use crate::error::Instability;
use crate::fluid::FluidState;
use crate::ib::{PointStencils, spread};
use crate::stepper::Scheme;
use nalgebra::DMatrix;

/// Relative residual of the force solve. Its error is a force perturbation `θK·r` for one
/// step; on the tethered filament 1e-6 moves θ(t) by < 1e-7° against 1e-10.
pub const TOLERANCE: f64 = 1e-6;
const RESTART: usize = 40;
const MAX_ITER: usize = 200;

/// How many past solutions the first guess extrapolates from (a cubic). On the two-filament
/// L = 0.3, K = 32, Kb = 0.001 case to t = 1 the mean GMRES iterations per step were 7.45 with
/// the last ΔX alone, 4.34, 3.16 and 2.45 with two, three and four, and 3.06 and 3.36 with
/// five and six: beyond a cubic the extrapolation amplifies the solves' own error
/// (`TOLERANCE`) more than it gains in order.
pub const HISTORY: usize = 4;

/// GMRES's first guess: the polynomial through the last solutions `past` (newest first, at
/// equal steps) evaluated one step on, `Σₖ (−1)^{k+1} C(m,k) ΔX_{n−k}`; `b` (no implicit
/// force) before the first solve.
fn first_guess(past: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    if past.is_empty() {
        return b.to_vec();
    }
    let m = past.len();
    let mut guess = vec![0.0; b.len()];
    let mut binom = 1.0; // C(m, k)
    for (k, d) in past.iter().enumerate() {
        binom = binom * (m - k) as f64 / (k + 1) as f64;
        let c = if k % 2 == 0 { binom } else { -binom };
        for (g, x) in guess.iter_mut().zip(d) {
            *g += c * x;
        }
    }
    guess
}

/// A solved displacement `|ΔX|` below this fraction of the explicit one `|b|` is within the
/// solve's own tolerance of zero: the filaments do not move although the flow asks them to.
/// Stiff moduli (Kb = 3e5 at 128×32, 1e6 at 256×64, `stokes`) reach 1e-8 there, their
/// linearisation about `Xⁿ` holding the body in place (issue 36); every scene in the
/// accepted moduli range stays above 2e-3.
pub const FROZEN_RATIO: f64 = TOLERANCE;

/// Counters of the implicit solves, for cost reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImplicitStats {
    pub solves: u64,
    pub iterations: u64,
    pub max_iterations: usize,
    pub builds: u64,
}

/// The factorised preconditioner and where it was built.
pub struct ImplicitCache {
    dt: f64,
    theta: f64,
    /// Linearisation and spreading points it was built at (all filaments, flattened).
    xn: Vec<f64>,
    mid: Vec<f64>,
    lu: DenseLu,
    /// Rebuild before the next step (the last solve was slow).
    stale: bool,
    /// Solves and GMRES iterations since the build.
    age: u64,
    iterations_since_build: u64,
    /// The last steps' ΔX, newest first (at most [`HISTORY`]; empty before the first solve).
    past_dx: Vec<Vec<f64>>,
    /// The fluid's responses of the last solve's GMRES products, a ring of [`PRODUCTS`], and
    /// the response the step adds. A slot is allocated when a solve first needs it: a cycle
    /// of k iterations uses k + 1 (3–6 in the campaigns), a 40-iteration one all 41 (64 MB at
    /// 512×128), kept until the next rebuild.
    products: Vec<FluidState>,
    response: FluidState,
}

/// Slots of [`ImplicitCache::products`]: a GMRES cycle makes at most `RESTART + 1` products
/// (its residual and one per iteration), and the answer combines the last cycle's.
const PRODUCTS: usize = RESTART + 1;

/// Indices of the implicit bodies (the filaments).
pub(crate) fn implicit_bodies(sim: &Simulation) -> Vec<usize> {
    (0..sim.bodies.len())
        .filter(|&k| !sim.bodies[k].is_wall())
        .collect()
}

fn flatten<'a>(parts: impl Iterator<Item = &'a [[f64; 2]]>) -> Vec<f64> {
    parts
        .flat_map(|p| p.iter().flat_map(|q| [q[0], q[1]]))
        .collect()
}

fn as_points(flat: &[f64]) -> Vec<[f64; 2]> {
    flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect()
}

/// `K v` for every implicit body at `x` (flattened), exactly
/// ([`crate::body::Body::force_jacobian_times`]).
fn jacobian_times(sim: &Simulation, ids: &[usize], x: &[f64], v: &[f64], out: &mut [f64]) {
    let mut off = 0;
    for &k in ids {
        let body = &sim.bodies[k];
        let n2 = 2 * body.n_points();
        let mut kv = vec![[0.0; 2]; body.n_points()];
        body.force_jacobian_times(
            &as_points(&x[off..off + n2]),
            &as_points(&v[off..off + n2]),
            &mut kv,
        );
        out[off..off + n2].copy_from_slice(&flatten(std::iter::once(kv.as_slice())));
        off += n2;
    }
}

/// The factor `c` of the force system `(I − c·W K) ΔX = b`: the NS stage's points move by
/// the average of uⁿ and u^{n+1}, so half its response counts (`½θ dt`); a steady Stokes
/// step moves them by the whole response (`θ dt`).
fn coupling(sim: &Simulation, theta: f64) -> f64 {
    if sim.scheme == Scheme::Stokes {
        theta * sim.dt
    } else {
        0.5 * theta * sim.dt
    }
}

/// `W F`: spread point forces `f` at the points of `stencils` (the filaments' `X^{n+½}`), the
/// fluid's response over `dt`, interpolated back. `pressure`: also the response's pressure
/// (the Stokes solve skips it when only the velocity is needed, inside GMRES).
fn mobility_times(
    sim: &mut Simulation,
    stencils: &PointStencils,
    f: &[f64],
    response: &mut FluidState,
    out: &mut [f64],
    pressure: bool,
) {
    let field = &mut sim.work.force_field;
    field.fill_zero();
    stencils.spread(&as_points(f), field);
    // The NS response always has its pressure, whatever `pressure` says: `force_solve` adds
    // a combination of GMRES's products' responses, pressure included, for every scheme but
    // `stokes`.
    if sim.scheme == Scheme::Stokes {
        sim.fluid
            .stokes_response(&sim.work.force_field, response, pressure);
    } else {
        sim.fluid
            .response(&sim.work.force_field, sim.dt, 0.5, response);
    }
    let mut vel = vec![[0.0; 2]; stencils.len()];
    stencils.interpolate_into(&response.vel, &mut vel);
    for (o, v) in out.chunks_exact_mut(2).zip(&vel) {
        o[0] = v[0];
        o[1] = v[1];
    }
}

/// Dense `I − ½θ dt·W K` at (`xn`, `mid`), LU-factorised; `stencils` are those of `mid`.
fn build(
    sim: &mut Simulation,
    ids: &[usize],
    theta: f64,
    xn: &[f64],
    mid: &[f64],
    stencils: &PointStencils,
) -> ImplicitCache {
    let n2 = xn.len();
    let mut response = FluidState::at_rest(&sim.grid);
    // W column by column.
    let mut w = DMatrix::<f64>::zeros(n2, n2);
    let mut e = vec![0.0; n2];
    let mut col = vec![0.0; n2];
    for c in 0..n2 {
        e[c] = 1.0;
        mobility_times(sim, stencils, &e, &mut response, &mut col, false);
        e[c] = 0.0;
        w.column_mut(c).copy_from_slice(&col);
    }
    // K column by column (block diagonal per body).
    let mut kmat = DMatrix::<f64>::zeros(n2, n2);
    for c in 0..n2 {
        e[c] = 1.0;
        jacobian_times(sim, ids, xn, &e, &mut col);
        e[c] = 0.0;
        kmat.column_mut(c).copy_from_slice(&col);
    }
    let mut a = w * kmat;
    a *= -coupling(sim, theta);
    for i in 0..n2 {
        a[(i, i)] += 1.0;
    }
    ImplicitCache {
        dt: sim.dt,
        theta,
        xn: xn.to_vec(),
        mid: mid.to_vec(),
        lu: DenseLu::new(a),
        stale: false,
        age: 0,
        iterations_since_build: 0,
        past_dx: Vec::new(),
        products: Vec::new(),
        response,
    }
}

/// What a checkpoint must carry of the preconditioner (named fields): where it was built,
/// its age and the last steps' ΔX, so a resumed run rebuilds the same matrix and takes the same
/// GMRES path as an uninterrupted one.
#[derive(Clone, Debug, PartialEq)]
pub struct CacheSnapshot {
    pub dt: f64,
    pub theta: f64,
    pub stale: bool,
    pub age: u64,
    pub iterations_since_build: u64,
    /// Linearisation and spreading points of the build (all filaments, flattened).
    pub xn: Vec<f64>,
    pub mid: Vec<f64>,
    /// The last steps' ΔX, newest first (empty before the first solve).
    pub past_dx: Vec<Vec<f64>>,
}

impl ImplicitCache {
    pub fn snapshot(&self) -> CacheSnapshot {
        CacheSnapshot {
            dt: self.dt,
            theta: self.theta,
            stale: self.stale,
            age: self.age,
            iterations_since_build: self.iterations_since_build,
            xn: self.xn.clone(),
            mid: self.mid.clone(),
            past_dx: self.past_dx.clone(),
        }
    }
}

/// Whether `snap` fits `sim`: the same dt, and build points for every filament point.
pub fn cache_fits(sim: &Simulation, snap: &CacheSnapshot) -> Result<(), String> {
    let n2: usize = implicit_bodies(sim)
        .iter()
        .map(|&k| 2 * sim.bodies[k].n_points())
        .sum();
    if snap.dt != sim.dt {
        return Err(format!(
            "its preconditioner was built for dt = {}, this case has dt = {}",
            snap.dt, sim.dt
        ));
    }
    if snap.xn.len() != n2
        || snap.mid.len() != n2
        || snap.past_dx.len() > HISTORY
        || snap.past_dx.iter().any(|d| d.len() != n2)
    {
        return Err("its preconditioner does not fit this case's filaments".into());
    }
    Ok(())
}

/// Rebuild the preconditioner of `snap` into `sim` (if it [`cache_fits`]).
pub fn restore_cache(sim: &mut Simulation, snap: &CacheSnapshot) -> Result<(), String> {
    cache_fits(sim, snap)?;
    let ids = implicit_bodies(sim);
    let stencils = PointStencils::new(&sim.grid, sim.kernel, &as_points(&snap.mid));
    let mut cache = build(sim, &ids, snap.theta, &snap.xn, &snap.mid, &stencils);
    cache.stale = snap.stale;
    cache.age = snap.age;
    cache.iterations_since_build = snap.iterations_since_build;
    cache.past_dx = snap.past_dx.clone();
    sim.work.implicit = Some(cache);
    Ok(())
}

/// The stencils at the filaments' `X^{n+½}` (the predictor's `work.mid_points`), concatenated
/// in body order: every transfer of the step at those points uses them.
pub(crate) fn mid_stencils(sim: &Simulation, ids: &[usize]) -> PointStencils {
    let mid_pts: Vec<[f64; 2]> = ids
        .iter()
        .flat_map(|&k| sim.work.mid_points[k].iter().copied())
        .collect();
    PointStencils::new(&sim.grid, sim.kernel, &mid_pts)
}

/// Whether `stencils` hold every body's points (no walls), so the stage's spreading and the
/// final move can use them too; with walls those keep the per-body path.
fn covers_all(sim: &Simulation, ids: &[usize]) -> bool {
    ids.len() == sim.bodies.len()
}

/// Spread the step's force at `X^{n+½}`: the filaments' `F(Xⁿ)` (already in `work.forces`)
/// and the walls' explicit force at `X^{n+½}`. `stencils`: the [`mid_stencils`] of the
/// filaments, used when there are no walls (bitwise the per-body spreading).
pub(crate) fn spread_stage_forces(sim: &mut Simulation, ids: &[usize], stencils: &PointStencils) {
    sim.work.force_field.fill_zero();
    if covers_all(sim, ids) {
        let forces: Vec<[f64; 2]> = sim.work.forces.concat();
        stencils.spread(&forces, &mut sim.work.force_field);
        return;
    }
    for k in 0..sim.bodies.len() {
        let b = &sim.bodies[k];
        if b.is_wall() {
            b.forces(&sim.work.mid_points[k], &mut sim.work.forces[k]);
        }
        spread(
            &sim.grid,
            sim.kernel,
            &sim.work.mid_points[k],
            &sim.work.forces[k],
            &mut sim.work.force_field,
        );
    }
}

/// Move every body from `X^{n+½}` by `dt` times the velocity `work.half.vel` interpolated
/// there: with `stencils` when they hold every body ([`covers_all`]), else per body.
pub(crate) fn move_points_from_mid(sim: &mut Simulation, ids: &[usize], stencils: &PointStencils) {
    let dt = sim.dt;
    if !covers_all(sim, ids) {
        sim.move_points_from_mid_with_half_velocity(dt);
        return;
    }
    let mut vel = vec![[0.0; 2]; stencils.len()];
    stencils.interpolate_into(&sim.work.half.vel, &mut vel);
    // into `work.velocities`, where the guard reads the points' CFL number
    let mut from = 0;
    for v in sim.work.velocities.iter_mut() {
        let n = v.len();
        v.copy_from_slice(&vel[from..from + n]);
        from += n;
    }
    sim.move_points_by_velocities(dt);
}

/// The filaments' `Xⁿ` and `X^{n+½}` (flattened) and the explicit displacement
/// `dt·J(X^{n+½}) work.half.vel`, interpolated with the [`mid_stencils`].
pub(crate) fn displacement_rhs(
    sim: &Simulation,
    ids: &[usize],
    stencils: &PointStencils,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let dt = sim.dt;
    let xn = flatten(ids.iter().map(|&k| sim.bodies[k].points.as_slice()));
    let mid = flatten(ids.iter().map(|&k| sim.work.mid_points[k].as_slice()));
    let mut vel = vec![[0.0; 2]; stencils.len()];
    stencils.interpolate_into(&sim.work.half.vel, &mut vel);
    let b: Vec<f64> = vel.iter().flat_map(|v| [dt * v[0], dt * v[1]]).collect();
    (xn, mid, b)
}

/// One step with implicit filament forces at level `theta` (1 or ½).
pub fn step(sim: &mut Simulation, theta: f64) -> Result<(), Instability> {
    let ids = implicit_bodies(sim);
    // Predictor, as in the explicit scheme: forces at Xⁿ, half stage → u^{n+½}, X^{n+½}.
    super::predictor(sim);
    let stencils = mid_stencils(sim, &ids);
    // Stage with F(Xⁿ) on the filaments (walls: their force at X^{n+½}), spread at X^{n+½}.
    spread_stage_forces(sim, &ids, &stencils);
    super::full_stage(sim);
    if ids.is_empty() {
        super::finish(sim);
        return Ok(());
    }
    // Right-hand side: the explicit displacement dt·J·½(uⁿ + u₁) of the filament points.
    super::average_velocity(sim);
    let (xn, mid, b) = displacement_rhs(sim, &ids, &stencils);
    force_solve(sim, &ids, theta, &xn, &mid, &stencils, &b)?;
    super::average_velocity(sim);
    move_points_from_mid(sim, &ids, &stencils);
    Ok(())
}

/// Solve the force system for ΔX with right-hand side `b` (GMRES, the cached
/// preconditioner, rebuilt when stale or when a solve fails), and add the fluid's response
/// to the implicit force θKΔX to `fluid_state`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn force_solve(
    sim: &mut Simulation,
    ids: &[usize],
    theta: f64,
    xn: &[f64],
    mid: &[f64],
    stencils: &PointStencils,
    b: &[f64],
) -> Result<(), Instability> {
    // The fluid state already carries the step's end time.
    let (dt, time) = (sim.dt, sim.fluid_state.time);
    let old = sim.work.implicit.take();
    let mut cache = match old {
        Some(c) if !c.stale && c.dt == dt && c.theta == theta && c.xn.len() == xn.len() => c,
        other => {
            sim.implicit_stats.builds += 1;
            let mut c = build(sim, ids, theta, xn, mid, stencils);
            // The history extrapolates at a fixed step; a new dt starts it again.
            c.past_dx = other
                .filter(|o| o.dt == dt && o.xn.len() == xn.len())
                .map(|o| o.past_dx)
                .unwrap_or_default();
            c
        }
    };
    let mut dx = first_guess(&cache.past_dx, b);
    let (mut outcome, mut calls) = solve(sim, ids, theta, xn, stencils, b, &mut dx, &mut cache);
    if !outcome.converged {
        // The preconditioner may be too old: rebuild here and try once more.
        sim.implicit_stats.builds += 1;
        cache = build(sim, ids, theta, xn, mid, stencils);
        dx.copy_from_slice(b);
        (outcome, calls) = solve(sim, ids, theta, xn, stencils, b, &mut dx, &mut cache);
        if !outcome.converged {
            return Err(Instability::LinearSolve {
                iterations: outcome.iterations,
                residual: outcome.relative_residual,
                step: sim.steps + 1,
                time,
                dt,
            });
        }
    }
    check_moved(sim, b, &dx)?;
    let stats = &mut sim.implicit_stats;
    stats.solves += 1;
    stats.iterations += outcome.iterations as u64;
    stats.max_iterations = stats.max_iterations.max(outcome.iterations);
    cache.age += 1;
    cache.iterations_since_build += outcome.iterations as u64;
    let build_cost = dx.len() as f64;
    cache.stale = (outcome.iterations as f64) * (cache.age as f64)
        > build_cost + cache.iterations_since_build as f64;
    let oldest = if cache.past_dx.len() == HISTORY {
        cache.past_dx.pop()
    } else {
        None
    };
    let mut newest = oldest.unwrap_or_default();
    newest.clone_from(&dx);
    cache.past_dx.insert(0, newest);

    // The answer is a combination of GMRES's products' arguments, and the fluid's response
    // is linear in the force, so the same combination of the products' responses (kept by
    // `solve`), times θ, is the response to θ K ΔX to round-off: no fluid solve of its own.
    // The Stokes solve skips the pressure inside GMRES, so it solves again.
    if sim.scheme != Scheme::Stokes && !outcome.combination.is_empty() {
        let c = &outcome.combination;
        combine_products(&cache.products, c, calls, theta, &mut cache.response);
    } else {
        implicit_response(sim, ids, theta, xn, stencils, &dx, &mut cache);
    }
    add_response(sim, &cache.response);
    sim.work.implicit = Some(cache);
    Ok(())
}

/// The fluid's response to the implicit part of the force, θ K ΔX, into `cache.response`.
fn implicit_response(
    sim: &mut Simulation,
    ids: &[usize],
    theta: f64,
    xn: &[f64],
    stencils: &PointStencils,
    dx: &[f64],
    cache: &mut ImplicitCache,
) {
    let mut kdx = vec![0.0; dx.len()];
    jacobian_times(sim, ids, xn, dx, &mut kdx);
    for v in kdx.iter_mut() {
        *v *= theta;
    }
    let mut scratch = vec![0.0; dx.len()];
    mobility_times(sim, stencils, &kdx, &mut cache.response, &mut scratch, true);
}

/// `out = θ Σⱼ cⱼ Rⱼ` over the responses `Rⱼ` of the last `c.len()` of the `calls` products
/// `solve` made, oldest first: ring slots of `products` ([`ImplicitCache::products`]).
fn combine_products(
    products: &[FluidState],
    c: &[f64],
    calls: usize,
    theta: f64,
    out: &mut FluidState,
) {
    assert!(
        c.len() <= PRODUCTS && c.len() <= calls,
        "GMRES combined an unkept product"
    );
    for (j, cj) in c.iter().enumerate() {
        let p = &products[(calls - c.len() + j) % PRODUCTS];
        if j == 0 {
            out.set_scaled(theta * cj, p);
        } else {
            out.add_scaled(theta * cj, p);
        }
    }
    out.time = 0.0;
}

/// Advance the fluid by a response `r` (velocity and pressure).
fn add_response(sim: &mut Simulation, r: &FluidState) {
    // `+= 1·d` is bitwise `+= d`
    sim.fluid_state.add_scaled(1.0, r);
}

/// [`FROZEN_RATIO`]: an error when the solved displacement `dx` is within the solve's
/// tolerance of zero although the explicit one `b` is not round-off: the points' r.m.s.
/// speed it asks for, `|b|/(dt·√(n/2))`, above 1e-9 of the fluid's largest speed and 1e-12.
fn check_moved(sim: &Simulation, b: &[f64], dx: &[f64]) -> Result<(), Instability> {
    let (dt, time) = (sim.dt, sim.fluid_state.time);
    let (b_norm, dx_norm) = (l2(b), l2(dx));
    let speed = b_norm / (dt * (0.5 * b.len() as f64).sqrt());
    let asked = speed > 1e-12 && speed > 1e-9 * sim.fluid_state.vel.max_abs();
    if asked && dx_norm <= FROZEN_RATIO * b_norm {
        return Err(Instability::Frozen {
            ratio: dx_norm / b_norm,
            step: sim.steps + 1,
            time,
            dt,
        });
    }
    Ok(())
}

fn l2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[allow(clippy::too_many_arguments)]
fn solve(
    sim: &mut Simulation,
    ids: &[usize],
    theta: f64,
    xn: &[f64],
    stencils: &PointStencils,
    b: &[f64],
    dx: &mut [f64],
    cache: &mut ImplicitCache,
) -> (gmres::GmresOutcome, usize) {
    let scale = -coupling(sim, theta);
    let n2 = b.len();
    let mut kv = vec![0.0; n2];
    let mut wkv = vec![0.0; n2];
    let lu = &cache.lu;
    let products = &mut cache.products;
    let mut calls = 0;
    let outcome = gmres::solve(
        |v, out| {
            let slot = calls % PRODUCTS;
            calls += 1;
            if products.len() == slot {
                products.push(FluidState::at_rest(&sim.grid));
            }
            jacobian_times(sim, ids, xn, v, &mut kv);
            mobility_times(sim, stencils, &kv, &mut products[slot], &mut wkv, false);
            for i in 0..n2 {
                out[i] = v[i] + scale * wkv[i];
            }
        },
        |v, out| lu.solve_into(v, out),
        b,
        dx,
        TOLERANCE,
        RESTART,
        MAX_ITER,
    );
    (outcome, calls)
}

#[cfg(test)]
mod tests {
    use super::{HISTORY, PRODUCTS, combine_products, first_guess, flatten, implicit_bodies};
    use super::{implicit_response, mid_stencils};
    use crate::fluid::{Driving, FlowParams, FluidSolver, FluidState};
    use crate::grid::{Grid, MacVector};
    use crate::rng::SplitMix64;
    use crate::scene::{build, scene};

    /// The first guess is `b` with no history, the last ΔX with one, and the polynomial through
    /// the history one step on: exact for a cubic in the step number, and off by the fourth
    /// difference for a quartic.
    #[test]
    fn first_guess_extrapolates_the_past_solutions_exactly_for_a_cubic() {
        let b = [0.5, -0.25];
        assert_eq!(first_guess(&[], &b), b.to_vec());
        assert_eq!(first_guess(&[vec![3.0, 4.0]], &b), vec![3.0, 4.0]);
        let cubic = |n: f64| [1.0 + 2.0 * n - 0.5 * n * n + 0.125 * n * n * n, 7.0 - n * n];
        let quartic = |n: f64| [n.powi(4), 0.0];
        // newest first: steps 9, 8, 7, 6; the guess is for step 10
        let past = |f: &dyn Fn(f64) -> [f64; 2]| -> Vec<Vec<f64>> {
            (0..HISTORY).map(|k| f(9.0 - k as f64).to_vec()).collect()
        };
        let g = first_guess(&past(&cubic), &b);
        for (a, e) in g.iter().zip(cubic(10.0)) {
            assert!((a - e).abs() < 1e-12 * e.abs().max(1.0), "{a} against {e}");
        }
        // the error of a cubic extrapolation of n⁴ is the fourth difference, 4! = 24
        let g = first_guess(&past(&quartic), &b);
        assert!((quartic(10.0)[0] - g[0] - 24.0).abs() < 1e-9, "{}", g[0]);
        // two points: a line
        let g = first_guess(&[vec![5.0, 0.0], vec![3.0, 1.0]], &b);
        assert_eq!(g, vec![7.0, -1.0]);
    }

    /// The response the step adds, combined from GMRES's products, is the fluid's response to
    /// θ K ΔX at the solved ΔX to round-off: on a bending filament (both NS schemes, steps
    /// that take several iterations and a restart-free solve) it matches a direct solve.
    #[test]
    fn the_combined_response_is_the_response_to_the_solved_force() {
        for (scheme, theta) in [("implicit", 1.0), ("implicit_cn", 0.5)] {
            let mut p = scene("free_filament_shear").unwrap().defaults;
            let sets = [
                "nx=64",
                "ny=16",
                "N=13",
                "kernel=peskin",
                "kernel_sigma=0",
                "dt=1e-3",
            ];
            let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            sets.extend([
                "Kb=5e-4".into(),
                "spacing_filter=8".into(),
                format!("scheme={scheme}"),
            ]);
            p.apply_text(&sets).unwrap();
            let mut sim = build("free_filament_shear", &p).unwrap().sim;
            let ids = implicit_bodies(&sim);
            let (mut checked, mut differs) = (0, false);
            for _ in 0..60 {
                let xn = flatten(ids.iter().map(|&k| sim.bodies[k].points.as_slice()));
                let before = sim.implicit_stats.iterations;
                sim.step().unwrap();
                if sim.implicit_stats.iterations - before < 2 {
                    continue;
                }
                let mut cache = sim.work.implicit.take().unwrap();
                let combined = cache.response.clone();
                let dx = cache.past_dx[0].clone();
                let stencils = mid_stencils(&sim, &ids);
                implicit_response(&mut sim, &ids, theta, &xn, &stencils, &dx, &mut cache);
                let direct = &cache.response;
                let scale = direct.vel.max_abs();
                assert!(scale > 0.0);
                let diff = combined
                    .vel
                    .u
                    .iter()
                    .zip(&direct.vel.u)
                    .chain(combined.vel.v.iter().zip(&direct.vel.v))
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                let dp = combined.p.iter().zip(&direct.p).map(|(a, b)| (a - b).abs());
                let p_scale = direct.p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                assert!(
                    diff <= 1e-12 * scale,
                    "{scheme}: {diff:e} against {scale:e}"
                );
                assert!(
                    dp.fold(0.0, f64::max) <= 1e-12 * p_scale,
                    "{scheme}: pressure"
                );
                // a combination, not the direct solve the step would make without it
                differs |= combined.vel.u != direct.vel.u;
                sim.work.implicit = Some(cache);
                checked += 1;
            }
            assert!(
                checked >= 10,
                "{scheme}: only {checked} steps took two iterations"
            );
            assert!(
                differs,
                "{scheme}: every combined response is bitwise a direct solve"
            );
        }
    }

    /// The combination reads the last `c.len()` products through the ring's wrap, oldest first,
    /// and scales by θ: slot k of 41 holds the constant k, 100 products were made, so the last
    /// three are slots 15, 16, 17 (calls 97–99).
    #[test]
    fn the_combination_takes_the_last_products_through_the_ring() {
        let grid = Grid::new(8, 4, 1.0, 0.5).unwrap();
        let products: Vec<FluidState> = (0..PRODUCTS)
            .map(|k| {
                let mut s = FluidState::at_rest(&grid);
                for a in s
                    .vel
                    .u
                    .iter_mut()
                    .chain(s.vel.v.iter_mut())
                    .chain(s.p.iter_mut())
                {
                    *a = k as f64;
                }
                s
            })
            .collect();
        let mut out = FluidState::at_rest(&grid);
        out.p.fill(7.0); // overwritten, not added to
        combine_products(&products, &[1.0, 2.0, 4.0], 100, 0.5, &mut out);
        let want = 0.5 * (15.0 + 2.0 * 16.0 + 4.0 * 17.0);
        assert!(
            out.vel
                .u
                .iter()
                .chain(&out.vel.v)
                .chain(&out.p)
                .all(|&a| a == want)
        );
        // all 41 slots, the oldest being the slot after the newest
        combine_products(&products, &[1.0; PRODUCTS], 50, 1.0, &mut out);
        assert_eq!(out.p[0], (0..PRODUCTS).sum::<usize>() as f64);
        combine_products(&products, &[0.0, 0.0, 1.0], 43, 1.0, &mut out);
        assert_eq!(out.vel.v[3], 1.0);
    }

    /// A stage is affine in the force: `stage(f) − stage(0) = response(f)` for velocity and
    /// pressure, to round-off, with advection, driving and moving walls all switched on.
    #[test]
    fn response_is_the_force_linear_part_of_a_stage() {
        let grid = Grid::new(32, 16, 2.0, 1.0).unwrap();
        let flow = FlowParams {
            re: 2.0,
            driving: Driving::Constant(6.0),
            wall_bottom: -1.0,
            wall_top: 1.5,
            advection: true,
        };
        let mut solver = FluidSolver::new(grid, flow);
        let mut rng = SplitMix64::new(3);
        let mut random = |n: usize| (0..n).map(|_| rng.normal()).collect::<Vec<f64>>();
        let mut vel = MacVector::zeros(&grid);
        vel.u = random(vel.u.len());
        vel.v = random(vel.v.len());
        let (nx, ny) = (grid.nx, grid.ny);
        vel.v[..nx].fill(0.0);
        vel.v[ny * nx..].fill(0.0);
        let p = random(grid.cells());
        let mut force = MacVector::zeros(&grid);
        force.u = random(force.u.len());
        force.v = random(force.v.len());
        let zero = MacVector::zeros(&grid);
        let (tau, theta) = (1e-3, 0.5);
        let mut with = FluidState::at_rest(&grid);
        let mut without = FluidState::at_rest(&grid);
        let mut resp = FluidState::at_rest(&grid);
        solver.stage(&vel, &p, 0.0, &vel, &force, tau, theta, &mut with);
        solver.stage(&vel, &p, 0.0, &vel, &zero, tau, theta, &mut without);
        solver.response(&force, tau, theta, &mut resp);
        let scale = resp.vel.max_abs();
        assert!(scale > 1e-6);
        let mut err = 0.0f64;
        for i in 0..with.vel.u.len() {
            err = err.max((with.vel.u[i] - without.vel.u[i] - resp.vel.u[i]).abs());
        }
        for i in 0..with.vel.v.len() {
            err = err.max((with.vel.v[i] - without.vel.v[i] - resp.vel.v[i]).abs());
        }
        assert!(err < 1e-10 * scale.max(1.0), "velocity mismatch {err:e}");
        let perr = (0..grid.cells())
            .map(|i| (with.p[i] - without.p[i] - resp.p[i]).abs())
            .fold(0.0, f64::max);
        let pscale = resp.p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(perr < 1e-9 * pscale.max(1.0), "pressure mismatch {perr:e}");
    }
}
