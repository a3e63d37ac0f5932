//! Fluid–structure time stepping. A scheme advances a [`Simulation`] by one `dt`.
//!
//! `Explicit` is the thesis's Lai–Peskin two-stage step (eqs. 4.10–4.21) with explicit
//! elastic forces:
//!
//! 1. `Fⁿ = −∂E/∂X(Xⁿ)`, spread at `Xⁿ`; half stage (backward Euler, advection at n) → `u^{n+½}`;
//! 2. `X^{n+½} = Xⁿ + ½dt·U(u^{n+½}; Xⁿ)` (eq. 4.16);
//! 3. `F^{n+½}` spread at `X^{n+½}`; full Crank–Nicolson stage, advection at n+½ → `u^{n+1}`;
//! 4. `X^{n+1} = Xⁿ + dt·U(½(uⁿ + u^{n+1}); X^{n+½})`.
//!
//! Step 4 interpolates the time-centred velocity (Lai & Peskin 2000) where the thesis's
//! eq. 4.21 writes `u^{n+1}`; the difference is O(dt) per unit time and makes the update
//! formally second order. The viscous terms are implicit (the thesis solves them implicitly
//! with SIMPLE too).
//!
//! `Implicit` and `ImplicitCn` take the filaments' elastic force at the end or the middle of
//! the step ([`implicit`]); their stable dt is set by the flow (CFL), not by the stiffness.
//!
//! `Stokes` drops the fluid's inertia (creeping-flow scenes): each step solves steady Stokes
//! with the bodies' force and moves the points with implicit elastic forces ([`stokes`]).
//!
//! `Stokeslet` is the grid-free second method for creeping flow: regularized Stokeslets of
//! the Gaussian blob the `stokes` scheme converges to, with the same implicit step
//! ([`stokeslet`], [`crate::stokeslet`]).

mod dense_lu;
pub mod gmres;
pub mod implicit;
pub mod model;
pub mod stokes;
pub mod stokeslet;

use crate::error::{ConfigError, Instability};
use model::Simulation;
use std::fmt;
use std::str::FromStr;

/// Which time-stepping scheme advances the elastic forces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    /// Thesis scheme: explicit forces, Lai–Peskin two-stage.
    Explicit,
    /// Filament forces at `X^{n+1}` (linearised backward Euler, θ = 1): damps stiff modes.
    Implicit,
    /// Filament forces at `X^{n+½}` (linearised Crank–Nicolson, θ = ½).
    ImplicitCn,
    /// Steady Stokes fluid each step, filament forces at `X^{n+1}` (linearised backward Euler).
    Stokes,
    /// Grid-free regularized Stokeslets (Re → 0), filament forces at `X^{n+1}`.
    Stokeslet,
}

impl Scheme {
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Explicit => "explicit",
            Scheme::Implicit => "implicit",
            Scheme::ImplicitCn => "implicit_cn",
            Scheme::Stokes => "stokes",
            Scheme::Stokeslet => "stokeslet",
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scheme {
    type Err = ConfigError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "explicit" => Ok(Scheme::Explicit),
            "implicit" => Ok(Scheme::Implicit),
            "implicit_cn" => Ok(Scheme::ImplicitCn),
            "stokes" => Ok(Scheme::Stokes),
            "stokeslet" => Ok(Scheme::Stokeslet),
            other => Err(ConfigError::invalid(
                "scheme",
                format!(
                    "`{other}` is not a scheme; known: explicit, implicit, implicit_cn, stokes, \
                     stokeslet"
                ),
            )),
        }
    }
}

/// Advance `sim` by one step with its scheme (only the implicit schemes' linear solve is
/// checked here; the stability guard is [`Simulation::step`]'s).
pub fn advance(sim: &mut Simulation) -> Result<(), Instability> {
    match sim.scheme {
        Scheme::Explicit => {
            explicit_step(sim);
            Ok(())
        }
        Scheme::Implicit => implicit::step(sim, 1.0),
        Scheme::ImplicitCn => implicit::step(sim, 0.5),
        Scheme::Stokes => stokes::step(sim),
        Scheme::Stokeslet => stokeslet::step(sim),
    }
}

fn explicit_step(sim: &mut Simulation) {
    predictor(sim);
    // Stage 2: forces at X^{n+½}, full CN step with advection at n+½.
    sim.spread_forces_at_mid();
    full_stage(sim);
    finish(sim);
}

/// Steps 1–2 of every scheme: forces at Xⁿ, the half stage (backward Euler, advection at n)
/// → `work.half` = u^{n+½}, and `X^{n+½} = Xⁿ + ½dt·U(u^{n+½}; Xⁿ)` → `work.mid_points`.
pub(crate) fn predictor(sim: &mut Simulation) {
    let dt = sim.dt;
    sim.spread_forces_at_current();
    sim.fluid.stage(
        &sim.fluid_state.vel,
        &sim.fluid_state.p,
        sim.fluid_state.time,
        &sim.fluid_state.vel,
        &sim.work.force_field,
        0.5 * dt,
        1.0,
        &mut sim.work.half,
    );
    sim.move_points_into_mid(0.5 * dt);
}

/// Step 3 with the force already in `work.force_field`: uⁿ saved in `work.saved_vel`, the
/// full Crank–Nicolson stage with advection at n+½ → `fluid_state` = u^{n+1}.
pub(crate) fn full_stage(sim: &mut Simulation) {
    sim.work.saved_vel.u.copy_from_slice(&sim.fluid_state.vel.u);
    sim.work.saved_vel.v.copy_from_slice(&sim.fluid_state.vel.v);
    let p_half = std::mem::take(&mut sim.work.half.p);
    let t = sim.fluid_state.time;
    sim.fluid.stage(
        &sim.work.saved_vel,
        &p_half,
        t,
        &sim.work.half.vel,
        &sim.work.force_field,
        sim.dt,
        0.5,
        &mut sim.fluid_state,
    );
    sim.work.half.p = p_half;
}

/// `work.half.vel = ½(uⁿ + u^{n+1})` (u^{n+½} is no longer needed: its storage is reused).
pub(crate) fn average_velocity(sim: &mut Simulation) {
    let avg = &mut sim.work.half.vel;
    for (a, (b, c)) in avg
        .u
        .iter_mut()
        .zip(sim.work.saved_vel.u.iter().zip(&sim.fluid_state.vel.u))
    {
        *a = 0.5 * (b + c);
    }
    for (a, (b, c)) in avg
        .v
        .iter_mut()
        .zip(sim.work.saved_vel.v.iter().zip(&sim.fluid_state.vel.v))
    {
        *a = 0.5 * (b + c);
    }
}

/// Step 4: `X^{n+1} = Xⁿ + dt·U(½(uⁿ + u^{n+1}); X^{n+½})`.
pub(crate) fn finish(sim: &mut Simulation) {
    average_velocity(sim);
    let dt = sim.dt;
    sim.move_points_from_mid_with_half_velocity(dt);
}
