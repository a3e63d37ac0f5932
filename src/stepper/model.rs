//! The model: a [`Simulation`] is the grid, fluid solver and state, bodies and a
//! time-stepping scheme, advanced one step at a time, and the stability check of its state.
//! It lives beside the schemes that advance it (they read and write its fields); the run loop,
//! its stop rule and callbacks are [`crate::sim`]'s.

use super::implicit::{ImplicitCache, ImplicitStats};
use super::{Scheme, advance};
use crate::body::{Body, BodyKind, Contact};
use crate::error::Instability;
use crate::fluid::{FlowParams, FluidSolver, FluidState, check_fluid};
use crate::grid::{Grid, MacVector};
use crate::ib::{Kernel, interpolate_into, spread};

/// Bounds past which a run is stopped as unstable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guard {
    pub cfl_max: f64,
    /// Largest accepted filament length error ε (eq. 4.23, as a fraction).
    pub length_error_max: f64,
}

/// Work arrays reused every step.
pub struct Work {
    pub force_field: MacVector,
    pub half: FluidState,
    pub saved_vel: MacVector,
    /// Per body: points at n+½, forces, interpolated velocities.
    pub mid_points: Vec<Vec<[f64; 2]>>,
    pub forces: Vec<Vec<[f64; 2]>>,
    pub velocities: Vec<Vec<[f64; 2]>>,
    /// The implicit schemes' factorised preconditioner, once built.
    pub implicit: Option<ImplicitCache>,
}

/// Everything that evolves in one case.
pub struct Simulation {
    pub grid: Grid,
    pub fluid: FluidSolver,
    pub fluid_state: FluidState,
    pub bodies: Vec<Body>,
    pub kernel: Kernel,
    pub scheme: Scheme,
    pub dt: f64,
    pub steps: u64,
    pub guard: Guard,
    pub work: Work,
    /// Counters of the implicit force solves (zero for the explicit scheme).
    pub implicit_stats: ImplicitStats,
    /// Link-length modes shorter than this (length units) are removed from every filament after
    /// each step ([`crate::body::spacing`]); `None` keeps the points material (the thesis).
    pub spacing_cutoff: Option<f64>,
    /// Bend modes (of the links' directions) shorter than this are removed from every
    /// filament after each step, after the spacing filter ([`crate::body::spacing`]).
    pub bend_cutoff: Option<f64>,
    /// Repulsion between filaments ([`crate::body::contact`]); `None` lets them overlap.
    pub contact: Option<Contact>,
    /// The `stokeslet` scheme's mobility: the channel's Green's function (periodic x, no-slip
    /// walls at y = 0 and Ly) if true, free space if false; other schemes ignore it.
    pub stokeslet_walls: bool,
    /// The `stokeslet` scheme holds every filament link at its rest length with a line tension
    /// solved with the step ([`crate::stepper::stokeslet`]); other schemes refuse it.
    pub inextensible: bool,
}

impl Simulation {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        grid: Grid,
        flow: FlowParams,
        initial: FluidState,
        bodies: Vec<Body>,
        kernel: Kernel,
        scheme: Scheme,
        dt: f64,
        guard: Guard,
    ) -> Self {
        let per_body = |b: &Body| vec![[0.0; 2]; b.n_points()];
        let work = Work {
            force_field: MacVector::zeros(&grid),
            half: FluidState::at_rest(&grid),
            saved_vel: MacVector::zeros(&grid),
            mid_points: bodies.iter().map(per_body).collect(),
            forces: bodies.iter().map(per_body).collect(),
            velocities: bodies.iter().map(per_body).collect(),
            implicit: None,
        };
        Simulation {
            grid,
            fluid: FluidSolver::new(grid, flow),
            fluid_state: initial,
            bodies,
            kernel,
            scheme,
            dt,
            steps: 0,
            guard,
            work,
            implicit_stats: ImplicitStats::default(),
            spacing_cutoff: None,
            bend_cutoff: None,
            contact: None,
            stokeslet_walls: false,
            inextensible: false,
        }
    }

    pub fn time(&self) -> f64 {
        self.fluid_state.time
    }

    /// One step of the scheme, then the stability check ([`Self::check`]).
    pub fn step(&mut self) -> Result<(), Instability> {
        self.step_unchecked()?;
        self.check()
    }

    /// One step of the scheme and the filters, without the stability check (a run's guard
    /// callback checks; only the implicit schemes' linear solve can fail here).
    pub fn step_unchecked(&mut self) -> Result<(), Instability> {
        advance(self)?;
        // Both filters follow the whole step, whatever the scheme (see body::filter_unresolved).
        let (spacing, bends) = (self.spacing_cutoff, self.bend_cutoff);
        self.bodies
            .iter_mut()
            .for_each(|b| b.filter_unresolved(spacing, bends));
        self.steps += 1;
        Ok(())
    }

    /// Non-finite values, CFL and length error, with the step, time and dt in the error.
    pub fn check(&self) -> Result<(), Instability> {
        self.check_measuring().map(|_| ())
    }

    /// [`Self::check`], returning the largest filament length error ε it measured (0 without
    /// filaments): the one place the length error is computed for the guard and its record.
    pub fn check_measuring(&self) -> Result<f64, Instability> {
        let (step, time, dt) = (self.steps, self.time(), self.dt);
        if matches!(self.scheme, Scheme::Stokes | Scheme::Stokeslet) {
            // Steady Stokes has no fluid CFL limit; what dt must resolve is how far the points
            // move per step (in cells), from the velocities of the last move. The grid-free
            // scheme never touches the fluid state, so only the points are checked.
            if self.scheme == Scheme::Stokes {
                check_fluid(&self.grid, &self.fluid_state, dt, step, f64::INFINITY)?;
            }
            let (hx, hy) = (self.grid.hx, self.grid.hy);
            let c = self.work.velocities.iter().flatten().fold(0.0f64, |m, u| {
                m.max(dt * (u[0].abs() / hx + u[1].abs() / hy))
            });
            if c > self.guard.cfl_max {
                return Err(Instability::Cfl {
                    cfl: c,
                    bound: self.guard.cfl_max,
                    step,
                    time,
                    dt,
                });
            }
        } else {
            check_fluid(&self.grid, &self.fluid_state, dt, step, self.guard.cfl_max)?;
        }
        let mut max_length_error = 0.0f64;
        for b in &self.bodies {
            if b.points
                .iter()
                .any(|p| !(p[0].is_finite() && p[1].is_finite()))
            {
                return Err(Instability::NonFinite {
                    quantity: format!("position of {}", b.name),
                    step,
                    time,
                    dt,
                });
            }
            if let BodyKind::Filament(f) = &b.kind {
                let e = f.length_error(b.shape());
                max_length_error = max_length_error.max(e);
                if e > self.guard.length_error_max {
                    return Err(Instability::LengthError {
                        body: b.name.clone(),
                        value: e,
                        bound: self.guard.length_error_max,
                        step,
                        time,
                        dt,
                    });
                }
            }
        }
        Ok(max_length_error)
    }

    /// The bodies' point forces, contact included, at the current or mid points, into
    /// `work.forces` (no spreading: the grid-free `stokeslet` scheme uses them as they are).
    pub(crate) fn compute_forces(&mut self, use_mid: bool) {
        for (k, b) in self.bodies.iter().enumerate() {
            let pts = if use_mid {
                &self.work.mid_points[k]
            } else {
                &b.points
            };
            b.forces(pts, &mut self.work.forces[k]);
        }
        self.add_contact_forces(use_mid);
    }

    fn spread_all(&mut self, use_mid: bool) {
        self.work.force_field.fill_zero();
        self.compute_forces(use_mid);
        for (k, b) in self.bodies.iter().enumerate() {
            let pts = if use_mid {
                &self.work.mid_points[k]
            } else {
                &b.points
            };
            spread(
                &self.grid,
                self.kernel,
                pts,
                &self.work.forces[k],
                &mut self.work.force_field,
            );
        }
    }

    /// Adds the filaments' mutual repulsion to `work.forces` (at the current or mid points).
    fn add_contact_forces(&mut self, use_mid: bool) {
        let Some(contact) = self.contact else {
            return;
        };
        let mut parts: Vec<crate::body::contact::ContactBody<'_>> = Vec::new();
        for (k, (b, f)) in self
            .bodies
            .iter()
            .zip(self.work.forces.iter_mut())
            .enumerate()
        {
            if b.is_wall() {
                continue;
            }
            // the centre line only: a thick filament's satellite rows follow it
            let n = b.shape().len();
            let pts = if use_mid {
                &self.work.mid_points[k][..n]
            } else {
                &b.points[..n]
            };
            parts.push((pts, b.spacing(), &mut f[..n]));
        }
        if parts.len() > 1 {
            contact.add_forces(&mut parts, self.grid.lx);
        }
    }

    /// Force field of the bodies at their current points (into `work.force_field`).
    pub fn spread_forces_at_current(&mut self) {
        self.spread_all(false);
    }

    /// Force field of the bodies at their mid-step points.
    pub fn spread_forces_at_mid(&mut self) {
        self.spread_all(true);
    }

    /// `mid = X + tau·U(work.half.vel; X)`.
    pub fn move_points_into_mid(&mut self, tau: f64) {
        for (k, b) in self.bodies.iter().enumerate() {
            interpolate_into(
                &self.grid,
                self.kernel,
                &self.work.half.vel,
                &b.points,
                &mut self.work.velocities[k],
            );
            for ((m, p), u) in self.work.mid_points[k]
                .iter_mut()
                .zip(&b.points)
                .zip(&self.work.velocities[k])
            {
                m[0] = p[0] + tau * u[0];
                m[1] = p[1] + tau * u[1];
            }
        }
    }

    /// `X ← X + dt·U(work.half.vel; mid)`.
    pub fn move_points_from_mid_with_half_velocity(&mut self, dt: f64) {
        for k in 0..self.bodies.len() {
            interpolate_into(
                &self.grid,
                self.kernel,
                &self.work.half.vel,
                &self.work.mid_points[k],
                &mut self.work.velocities[k],
            );
        }
        self.move_points_by_velocities(dt);
    }

    /// `X += dt·work.velocities` for every body (the velocities stay, for the guard).
    pub fn move_points_by_velocities(&mut self, dt: f64) {
        for (b, vel) in self.bodies.iter_mut().zip(&self.work.velocities) {
            for (p, u) in b.points.iter_mut().zip(vel) {
                p[0] += dt * u[0];
                p[1] += dt * u[1];
            }
        }
    }
}
