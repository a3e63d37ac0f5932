//! The incompressible Navier–Stokes solver on the MAC grid.
//!
//! A *stage* advances the velocity from `uⁿ` by `τ` with
//!
//! ```text
//! (u* − uⁿ)/τ = −N(w) − G p_old + ν[θ L u* + (1−θ) L uⁿ] + f + g(t) e_x      (Helmholtz)
//! L φ = D u*/τ,   u = u* − τ G φ,   p = p_old + φ − θ ν τ L φ                 (projection)
//! ```
//!
//! (incremental pressure correction, Brown–Cortez–Minion pressure update). `θ = 1` is a
//! backward-Euler stage and `θ = ½` Crank–Nicolson. The thesis's two-stage step is a
//! half stage (θ = 1, advection at n) followed by a full CN stage with advection and forcing
//! at n+½; [`FluidSolver::step`] is that step without bodies, and the IB steppers call
//! [`FluidSolver::stage`] directly. Both linear solves are direct FFT × tridiagonal.
//! The `stokes` scheme instead solves steady Stokes each step ([`stokes`],
//! [`FluidSolver::stokes`]).

pub mod exact;
pub mod fused;
pub mod operators;
pub mod spectral;
pub mod stokes;
pub mod tasks;

use crate::error::Instability;
use crate::grid::{Grid, MacVector};

use spectral::SpectralSolver;
use stokes::StokesSolver;

/// The driving pressure gradient g(t) (= −dp/dx of the mean flow).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Driving {
    /// g = value (Poiseuille with mean velocity 1 in a unit channel: 12/Re).
    Constant(f64),
    /// g = amplitude·sin(omega·t + phase).
    Oscillatory {
        amplitude: f64,
        omega: f64,
        phase: f64,
    },
}

impl Driving {
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            Driving::Constant(g) => g,
            Driving::Oscillatory {
                amplitude,
                omega,
                phase,
            } => amplitude * (omega * t + phase).sin(),
        }
    }
}

/// Physical parameters of the flow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowParams {
    pub re: f64,
    pub driving: Driving,
    /// x-velocity of the bottom and top walls (±U_wall for shear flow).
    pub wall_bottom: f64,
    pub wall_top: f64,
    /// Include the convective term (it may be dropped for Stokes-limit scenes).
    pub advection: bool,
}

impl FlowParams {
    pub fn nu(&self) -> f64 {
        1.0 / self.re
    }
}

/// Velocity, pressure and time of the fluid.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidState {
    pub vel: MacVector,
    pub p: Vec<f64>,
    pub time: f64,
}

impl FluidState {
    pub fn at_rest(grid: &Grid) -> Self {
        FluidState {
            vel: MacVector::zeros(grid),
            p: vec![0.0; grid.cells()],
            time: 0.0,
        }
    }

    /// Velocity and pressure `= a·other` (the time stays).
    pub fn set_scaled(&mut self, a: f64, other: &FluidState) {
        for (x, y) in self.values_mut().zip(other.values()) {
            *x = a * y;
        }
    }

    /// Velocity and pressure `+= a·other` (the time stays).
    pub fn add_scaled(&mut self, a: f64, other: &FluidState) {
        for (x, y) in self.values_mut().zip(other.values()) {
            *x += a * y;
        }
    }

    /// u, v and p, in that order.
    fn values(&self) -> impl Iterator<Item = &f64> {
        self.vel.u.iter().chain(&self.vel.v).chain(&self.p)
    }

    fn values_mut(&mut self) -> impl Iterator<Item = &mut f64> {
        let FluidState { vel, p, .. } = self;
        vel.u.iter_mut().chain(vel.v.iter_mut()).chain(p.iter_mut())
    }
}

struct HelmholtzPair {
    tau: f64,
    theta: f64,
    u: SpectralSolver,
    v: SpectralSolver,
}

/// The u and v Helmholtz solves of a stage, independent of each other, as two rayon tasks
/// (the v wall rows are not unknowns).
fn solve_uv(pair: &mut HelmholtzPair, rhs: &mut MacVector, nx: usize, ny: usize) {
    let (su, sv) = (&mut pair.u, &mut pair.v);
    let (u, v) = (&mut rhs.u, &mut rhs.v[nx..ny * nx]);
    tasks::join(tasks::parallel(nx * ny), || su.solve(u), || sv.solve(v));
}

/// Owns the factorised solvers and work arrays for one grid and flow.
pub struct FluidSolver {
    pub grid: Grid,
    pub flow: FlowParams,
    poisson: SpectralSolver,
    helmholtz: Vec<HelmholtzPair>,
    // work arrays, reused every stage
    rhs: MacVector,
    tmp: MacVector,
    phi: Vec<f64>,
    saved: MacVector,
    zero_p: Vec<f64>,
    /// The steady Stokes factorisation, built on first use (the `stokes` scheme only).
    stokes: Option<StokesSolver>,
}

impl FluidSolver {
    pub fn new(grid: Grid, flow: FlowParams) -> Self {
        let poisson =
            SpectralSolver::new(grid.nx, grid.hx, &operators::ly_p(&grid), 0.0, -1.0, true);
        FluidSolver {
            grid,
            flow,
            poisson,
            helmholtz: Vec::new(),
            rhs: MacVector::zeros(&grid),
            tmp: MacVector::zeros(&grid),
            phi: vec![0.0; grid.cells()],
            saved: MacVector::zeros(&grid),
            zero_p: vec![0.0; grid.cells()],
            stokes: None,
        }
    }

    fn stokes_solver(&mut self) -> &mut StokesSolver {
        let (grid, nu) = (self.grid, self.flow.nu());
        self.stokes
            .get_or_insert_with(|| StokesSolver::new(grid, nu))
    }

    /// Steady Stokes flow `−νLu + Gp = f + g(t) e_x, Du = 0` with the walls' velocities:
    /// velocity and pressure into `out` (its time is set to `t`). Advection is ignored.
    pub fn stokes(&mut self, force: &MacVector, t: f64, out: &mut FluidState) {
        let g = self.flow.driving.at(t);
        let walls = (self.flow.wall_bottom, self.flow.wall_top);
        self.stokes_solver()
            .solve(force, g, walls, &mut out.vel, Some(&mut out.p));
        out.time = t;
    }

    /// The part of [`Self::stokes`] linear in the force (no driving, still walls): the
    /// `stokes` scheme's mobility operator, one direct solve (`out.p` is left alone unless
    /// `pressure`).
    pub fn stokes_response(&mut self, force: &MacVector, out: &mut FluidState, pressure: bool) {
        let p = if pressure { Some(&mut out.p[..]) } else { None };
        self.stokes_solver()
            .solve(force, 0.0, (0.0, 0.0), &mut out.vel, p);
        out.time = 0.0;
    }

    /// Solve `L φ = rhs` (Neumann walls, zero-mean answer) in place.
    pub fn solve_poisson(&mut self, data: &mut [f64]) {
        self.poisson.solve(data);
    }

    fn helmholtz_index(&mut self, tau: f64, theta: f64) -> usize {
        if let Some(k) = self
            .helmholtz
            .iter()
            .position(|h| h.tau == tau && h.theta == theta)
        {
            return k;
        }
        // A changed dt invalidates old factorisations; keep the cache small.
        if self.helmholtz.len() >= 4 {
            self.helmholtz.remove(0);
        }
        let c = tau * theta * self.flow.nu();
        let g = &self.grid;
        self.helmholtz.push(HelmholtzPair {
            tau,
            theta,
            u: SpectralSolver::new(g.nx, g.hx, &operators::ly_u(g), 1.0, c, false),
            v: SpectralSolver::new(g.nx, g.hx, &operators::ly_v(g), 1.0, c, false),
        });
        self.helmholtz.len() - 1
    }

    /// Solve `(I − c L) x = rhs` for the u component in place, with `c = τθν`; wall terms
    /// must already be in `rhs`. Exposed for verification.
    pub fn solve_helmholtz_u(&mut self, tau: f64, theta: f64, data: &mut [f64]) {
        let k = self.helmholtz_index(tau, theta);
        self.helmholtz[k].u.solve(data);
    }

    /// As [`Self::solve_helmholtz_u`] for the interior rows of v (`(ny−1)·nx` values).
    pub fn solve_helmholtz_v(&mut self, tau: f64, theta: f64, data: &mut [f64]) {
        let k = self.helmholtz_index(tau, theta);
        self.helmholtz[k].v.solve(data);
    }

    /// One stage (see the module docs): from velocity `vel_n` at time `t_n`, advection
    /// evaluated on `advect`, body force `force`, old pressure `p_old`; writes `out`.
    #[allow(clippy::too_many_arguments)]
    pub fn stage(
        &mut self,
        vel_n: &MacVector,
        p_old: &[f64],
        t_n: f64,
        advect: &MacVector,
        force: &MacVector,
        tau: f64,
        theta: f64,
        out: &mut FluidState,
    ) {
        let grid = self.grid;
        let (nx, ny) = (grid.nx, grid.ny);
        let nu = self.flow.nu();
        let g = self.flow.driving.at(t_n + theta * tau);
        let (ub, ut) = (self.flow.wall_bottom, self.flow.wall_top);

        if self.flow.advection {
            fused::advection(&grid, advect, &mut self.tmp);
        } else {
            self.tmp.fill_zero();
        }
        let expl = nu * (1.0 - theta);
        let c = tau * theta * nu;
        fused::assemble_rhs(
            &grid,
            vel_n,
            p_old,
            &self.tmp,
            force,
            tau,
            expl,
            c,
            g,
            (ub, ut),
            &mut self.rhs,
        );
        let hk = self.helmholtz_index(tau, theta);
        let pair = &mut self.helmholtz[hk];
        solve_uv(pair, &mut self.rhs, nx, ny);

        // Projection.
        fused::divergence_over_tau(&grid, &self.rhs, tau, &mut self.phi);
        self.poisson.solve(&mut self.phi);
        let pc = theta * nu * tau;
        fused::correct(
            &grid,
            &self.rhs,
            &self.phi,
            p_old,
            tau,
            pc,
            &mut out.vel,
            &mut out.p,
        );
        out.time = t_n + tau;
    }

    /// The part of a stage that is linear in the body force: the stage of [`Self::stage`]
    /// from a fluid at rest, with zero pressure, no advection, no driving and still walls.
    /// A stage is affine in its force, so `stage(f) = stage(0) + response(f)` to round-off
    /// (velocity and pressure); the implicit-force steppers use this as their mobility
    /// operator. Costs the stage's three direct solves.
    pub fn response(&mut self, force: &MacVector, tau: f64, theta: f64, out: &mut FluidState) {
        let grid = self.grid;
        let (nx, ny) = (grid.nx, grid.ny);
        for (r, f) in self.rhs.u.iter_mut().zip(&force.u) {
            *r = tau * f;
        }
        for (r, f) in self.rhs.v.iter_mut().zip(&force.v) {
            *r = tau * f;
        }
        // v wall rows stay zero (no-penetration), as in `assemble_rhs`.
        self.rhs.v[..nx].fill(0.0);
        self.rhs.v[ny * nx..].fill(0.0);
        let hk = self.helmholtz_index(tau, theta);
        let pair = &mut self.helmholtz[hk];
        solve_uv(pair, &mut self.rhs, nx, ny);
        fused::divergence_over_tau(&grid, &self.rhs, tau, &mut self.phi);
        self.poisson.solve(&mut self.phi);
        let pc = theta * self.flow.nu() * tau;
        fused::correct(
            &grid,
            &self.rhs,
            &self.phi,
            &self.zero_p,
            tau,
            pc,
            &mut out.vel,
            &mut out.p,
        );
        out.time = 0.0;
    }

    /// One full two-stage step of the fluid alone with a fixed body force `force`
    /// (half backward-Euler stage for the mid-step advection, then Crank–Nicolson).
    pub fn step(
        &mut self,
        state: &mut FluidState,
        force: &MacVector,
        dt: f64,
        half: &mut FluidState,
    ) {
        let t = state.time;
        self.stage(
            &state.vel,
            &state.p,
            t,
            &state.vel,
            force,
            0.5 * dt,
            1.0,
            half,
        );
        let p_half = std::mem::take(&mut half.p);
        let mut vel_n = std::mem::replace(
            &mut self.saved,
            MacVector {
                u: Vec::new(),
                v: Vec::new(),
            },
        );
        vel_n.u.copy_from_slice(&state.vel.u);
        vel_n.v.copy_from_slice(&state.vel.v);
        self.stage(&vel_n, &p_half, t, &half.vel, force, dt, 0.5, state);
        self.saved = vel_n;
        half.p = p_half;
    }
}

/// Blow-up guard for the fluid: non-finite velocity or a CFL number past `cfl_max`.
pub fn check_fluid(
    grid: &Grid,
    state: &FluidState,
    dt: f64,
    step: u64,
    cfl_max: f64,
) -> Result<f64, Instability> {
    let c = operators::cfl(grid, &state.vel, dt);
    if !c.is_finite() {
        return Err(Instability::NonFinite {
            quantity: "velocity".into(),
            step,
            time: state.time,
            dt,
        });
    }
    if c > cfl_max {
        return Err(Instability::Cfl {
            cfl: c,
            bound: cfl_max,
            step,
            time: state.time,
            dt,
        });
    }
    Ok(c)
}
