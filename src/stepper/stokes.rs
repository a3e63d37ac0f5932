//! The `stokes` scheme: no fluid inertia, so the flow is the steady Stokes solution of the
//! bodies' current force ([`FluidSolver::stokes`]) and the points' velocity is linear in
//! the force, `U = U_bg + W F` with `W = J·Stokes⁻¹·S`. One step:
//!
//! 1. `U⁰ = U(F(Xⁿ))` at `Xⁿ`; `X^{n+½} = Xⁿ + ½dt·U⁰` (where the operators are evaluated);
//! 2. `X^{n+1} = Xⁿ + dt·U(F(X^{n+1}))` with `F(X^{n+1}) ≈ F(Xⁿ) + K ΔX` (exact Jacobian),
//!    spreading and interpolation at `X^{n+½}`:
//!    `(I − dt·W K) ΔX = dt·J·u₁`, `u₁` the Stokes flow of `F(Xⁿ)` spread at `X^{n+½}`;
//!    solved with [`super::implicit`]'s GMRES and dense preconditioner (the same build rule
//!    and checkpointed state), the Stokes response in place of the NS stage response.
//!
//! Backward Euler in the force (first order in dt) damps the stiff stretching modes, so dt
//! is limited by how far the points move, not by viscosity or the stiffness: the guard
//! ([`crate::stepper::model::Simulation::check`]) bounds `dt·max(|U_x|/hx + |U_y|/hy)` over the
//! points
//! by `cfl_max`. Target walls keep their explicit penalty force (stiff walls need small dt).
//!
//! [`FluidSolver::stokes`]: crate::fluid::FluidSolver::stokes

use super::implicit::{
    displacement_rhs, force_solve, implicit_bodies, mid_stencils, move_points_from_mid,
    spread_stage_forces,
};
use super::model::Simulation;
use crate::error::Instability;

/// One `stokes` step (module docs).
pub fn step(sim: &mut Simulation) -> Result<(), Instability> {
    let (dt, t) = (sim.dt, sim.fluid_state.time);
    let ids = implicit_bodies(sim);
    sim.spread_forces_at_current();
    sim.fluid
        .stokes(&sim.work.force_field, t, &mut sim.work.half);
    sim.move_points_into_mid(0.5 * dt);
    let stencils = mid_stencils(sim, &ids);
    spread_stage_forces(sim, &ids, &stencils);
    sim.fluid
        .stokes(&sim.work.force_field, t + 0.5 * dt, &mut sim.fluid_state);
    sim.fluid_state.time = t + dt;
    copy_velocity(sim);
    if !ids.is_empty() {
        let (xn, mid, b) = displacement_rhs(sim, &ids, &stencils);
        force_solve(sim, &ids, 1.0, &xn, &mid, &stencils, &b)?;
        copy_velocity(sim);
    }
    move_points_from_mid(sim, &ids, &stencils);
    Ok(())
}

/// `work.half.vel = fluid_state.vel` (the velocity the points follow).
fn copy_velocity(sim: &mut Simulation) {
    let (from, to) = (&sim.fluid_state.vel, &mut sim.work.half.vel);
    to.u.copy_from_slice(&from.u);
    to.v.copy_from_slice(&from.v);
}
