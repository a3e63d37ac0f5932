//! Direct solver of steady Stokes flow on the MAC grid (the `stokes` scheme's fluid):
//!
//! ```text
//! −ν L u + G p = f + g e_x,    D u = 0,
//! ```
//!
//! with the same operators as the Navier–Stokes stage ([`super::operators`]): periodic x,
//! no-slip walls with the quadratic ghost value for the tangential velocity (so the Couette
//! and Poiseuille profiles are exact solutions), v = 0 on the walls.
//!
//! A real FFT in x decouples the wavenumbers. For k ≠ 0 every discretely divergence-free
//! field with v = 0 on the walls is a discrete curl, `û_j = (ψ̂_{j+1} − ψ̂_j)/hy`,
//! `v̂_j = −δx ψ̂_j` (ψ on cell corners, ψ̂₀ = ψ̂_ny = 0), and the gradients are exactly
//! orthogonal to those fields (G = −Dᵀ), so testing the momentum equation with them removes
//! the pressure: `Bᴴ A B ψ̂ = Bᴴ f̂` (B: ψ → velocity, A = −ν L). That is a pentadiagonal
//! system in y of ny − 1 unknowns — an exact reduction of the coupled MAC system (the
//! discrete streamfunction biharmonic), a third of its size, and with the same banded
//! elimination for every wavenumber, so it runs without pivoting over all k at once (inner
//! loop over k, as in [`super::spectral`]). A first version solved the coupled
//! (u, p, v) band system with pivoting per wavenumber and cost about twice an NS stage.
//! The pressure then follows from x-momentum, `p̂_j = (f̂_u − A û)_j / γ_k` (γ_k the
//! x-gradient's symbol, non-zero for k ≠ 0). At k = 0 continuity forces v̂ = 0, û solves the
//! tridiagonal `−ν L_y û = f̂_u + g + wall terms`, and y-momentum gives p̂ by summation
//! (mean removed, as in the NS projection).
//!
//! Elimination without pivoting is safe here: the reduced matrix is a Galerkin projection
//! of the viscous operator (positive definite but for the wall rows' ghost weights); the
//! unit tests check the full MAC residual at round-off on the grids and Re we use.

use super::operators;
use super::spectral::{forward_rows, inverse_rows};
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex64;
use std::sync::Arc;

use crate::grid::{Grid, MacVector};

type C = Complex64;

const ZERO: C = C::new(0.0, 0.0);

/// LU factors of the pentadiagonal ψ system, row m (0-based, ψ index m + 1) at `m·nk + k`:
/// multipliers of rows m−1 and m−2, the U entries right of the diagonal and its inverse
/// diagonal.
struct BandLu {
    l1: Vec<C>,
    l2: Vec<C>,
    u1: Vec<C>,
    u2: Vec<C>,
    dinv: Vec<C>,
}

impl BandLu {
    fn zeros(len: usize) -> Self {
        BandLu {
            l1: vec![ZERO; len],
            l2: vec![ZERO; len],
            u1: vec![ZERO; len],
            u2: vec![ZERO; len],
            dinv: vec![ZERO; len],
        }
    }
}

/// The factorised steady Stokes operator of one grid and viscosity.
pub struct StokesSolver {
    grid: Grid,
    nu: f64,
    nk: usize,
    fwd: Arc<dyn RealToComplex<f64>>,
    inv: Arc<dyn ComplexToReal<f64>>,
    /// Per wavenumber: x-difference symbol δx = (e^{iθ} − 1)/hx and x-gradient symbol
    /// γ = (1 − e^{−iθ})/hx, and λ_k (the x second difference's eigenvalue).
    dx: Vec<C>,
    gx: Vec<C>,
    lambda: Vec<f64>,
    lu: BandLu,
    /// Why the factorisation failed (a zero or non-finite pivot, e.g. ν = 1/Re under- or
    /// overflowing): every solve then returns NaN, which the stability guard reports,
    /// instead of a panic.
    singular: Option<String>,
    /// Thomas factors of the k = 0 system `−ν L_y u = r`.
    k0_c: Vec<f64>,
    k0_dinv: Vec<f64>,
    /// Spectra laid out `j·nk + k`: u (ny rows), v (interior rows 1..ny−1 at j−1), p, ψ.
    su: Vec<C>,
    sv: Vec<C>,
    sp: Vec<C>,
    psi: Vec<C>,
    col: Vec<f64>,
    u0: Vec<f64>,
    uh: Vec<C>,
    lyu: super::spectral::Tridiag,
}

/// `A_u û` in row j for one wavenumber (`A_u = −ν(λ + L_y)` with the u wall rows).
#[inline]
fn au_row(ly: &super::spectral::Tridiag, nu: f64, lambda: f64, u: &[C], j: usize) -> C {
    let ny = u.len();
    let mut s = u[j] * (lambda + ly.diag[j]);
    if j > 0 {
        s += u[j - 1] * ly.lower[j];
    }
    if j + 1 < ny {
        s += u[j + 1] * ly.upper[j];
    }
    s * (-nu)
}

/// Per wavenumber: δx, γ and λ_k (see [`StokesSolver`]).
fn symbols(grid: &Grid, nk: usize) -> (Vec<C>, Vec<C>, Vec<f64>) {
    let nx = grid.nx;
    let rhx = 1.0 / grid.hx;
    let mut dx = vec![ZERO; nk];
    let mut gx = vec![ZERO; nk];
    let mut lambda = vec![0.0; nk];
    for k in 0..nk {
        let th = 2.0 * std::f64::consts::PI * k as f64 / nx as f64;
        let e = C::new(th.cos(), th.sin());
        dx[k] = (e - 1.0) * rhx;
        gx[k] = (C::new(1.0, 0.0) - e.conj()) * rhx;
        lambda[k] = super::spectral::x_laplacian_eigenvalue(k, nx, grid.hx);
    }
    (dx, gx, lambda)
}

/// The pieces of the reduced matrix's assembly that do not change with the column.
struct Assembly<'a> {
    grid: &'a Grid,
    nu: f64,
    nk: usize,
    lyu: &'a super::spectral::Tridiag,
    dx: &'a [C],
    gx: &'a [C],
    lambda: &'a [f64],
}

impl Assembly<'_> {
    /// The reduced matrix M = Bᴴ A B, one column per unit ψ, stored as 5 diagonals
    /// (`[m][k][offset + 2]`).
    fn reduced_matrix(&self) -> Vec<[C; 5]> {
        let (ny, nk) = (self.grid.ny, self.nk);
        let m = ny - 1;
        let mut diag = vec![[ZERO; 5]; m * nk];
        for k in 0..nk {
            for c in 0..m {
                self.column(k, c, &mut diag);
            }
        }
        diag
    }

    /// Column `c` (ψ index c + 1) of M at wavenumber `k`.
    fn column(&self, k: usize, c: usize, diag: &mut [[C; 5]]) {
        let (ny, nk, nu) = (self.grid.ny, self.nk, self.nu);
        let m = ny - 1;
        let (rhy, ry) = (1.0 / self.grid.hy, 1.0 / (self.grid.hy * self.grid.hy));
        let lambda = self.lambda;
        // B e_c: ψ index c + 1.
        let mut u = vec![ZERO; ny];
        let mut v = vec![ZERO; ny + 1];
        let jc = c + 1;
        u[jc - 1] = C::new(rhy, 0.0);
        u[jc] = C::new(-rhy, 0.0);
        v[jc] = -self.dx[k];
        // A (B e_c), then Bᴴ: row r of M is (Au_{r} − Au_{r+1})/hy·… see module docs.
        let au: Vec<C> = (0..ny)
            .map(|j| au_row(self.lyu, nu, lambda[k], &u, j))
            .collect();
        let av = |j: usize| -> C {
            if j == 0 || j == ny {
                return ZERO;
            }
            let mut s = v[j] * (lambda[k] - 2.0 * ry);
            if j > 1 {
                s += v[j - 1] * ry;
            }
            if j + 1 < ny {
                s += v[j + 1] * ry;
            }
            s * (-nu)
        };
        for r in c.saturating_sub(2)..(c + 3).min(m) {
            let jr = r + 1;
            // (B e_r)ᴴ (A B e_c): u entries at jr−1 (+1/hy), jr (−1/hy), v at jr (−δx).
            let val = (au[jr - 1] - au[jr]) * rhy + self.gx[k] * av(jr);
            diag[r * nk + k][c + 2 - r] = val;
        }
    }
}

/// Banded LU without pivoting (kl = ku = 2) of the reduced matrix, every wavenumber; an
/// error names the first zero or non-finite pivot.
fn band_lu(diag: &[[C; 5]], m: usize, nk: usize) -> Result<BandLu, String> {
    let mut f = BandLu::zeros(m * nk);
    for k in 0..nk {
        // Working rows: entries at offsets −2..=2 of row r.
        let mut a: Vec<[C; 5]> = (0..m).map(|r| diag[r * nk + k]).collect();
        for c in 0..m {
            let piv = a[c][2];
            let ip = 1.0 / piv;
            if !(piv.norm() > 0.0 && ip.re.is_finite() && ip.im.is_finite()) {
                return Err(format!(
                    "Stokes ψ system singular (wavenumber {k}, row {c}, pivot {piv})"
                ));
            }
            f.dinv[c * nk + k] = ip;
            f.u1[c * nk + k] = a[c][3];
            f.u2[c * nk + k] = a[c][4];
            for d in 1..=2 {
                let r = c + d;
                if r >= m {
                    break;
                }
                // a[r][2 − d] is column c of row r.
                let mult = a[r][2 - d] * ip;
                if d == 1 {
                    f.l1[r * nk + k] = mult;
                } else {
                    f.l2[r * nk + k] = mult;
                }
                // Columns c+1, c+2 of row r: offsets 3 − d, 4 − d.
                let (p1, p2) = (a[c][3], a[c][4]);
                a[r][3 - d] -= mult * p1;
                a[r][4 - d] -= mult * p2;
            }
        }
    }
    Ok(f)
}

/// Thomas factors of the k = 0 system `−ν L_y u = r` (u wall rows), real tridiagonal.
fn k0_factors(lyu: &super::spectral::Tridiag, nu: f64, ny: usize) -> (Vec<f64>, Vec<f64>) {
    let mut k0_c = vec![0.0; ny];
    let mut k0_dinv = vec![0.0; ny];
    let mut prev = 0.0;
    for j in 0..ny {
        let b = -nu * lyu.diag[j];
        let a = if j == 0 { 0.0 } else { -nu * lyu.lower[j] };
        let id = 1.0 / (b - a * prev);
        k0_dinv[j] = id;
        k0_c[j] = if j + 1 < ny {
            -nu * lyu.upper[j] * id
        } else {
            0.0
        };
        prev = k0_c[j];
    }
    (k0_c, k0_dinv)
}

impl StokesSolver {
    /// The factorised operator; a singular one (see [`Self::singular`]) solves to NaN.
    pub fn new(grid: Grid, nu: f64) -> Self {
        let (nx, ny) = (grid.nx, grid.ny);
        let nk = nx / 2 + 1;
        let m = ny - 1;
        let mut planner = RealFftPlanner::<f64>::new();
        let fwd = planner.plan_fft_forward(nx);
        let inv = planner.plan_fft_inverse(nx);
        let lyu = operators::ly_u(&grid);
        let (dx, gx, lambda) = symbols(&grid, nk);
        let assembly = Assembly {
            grid: &grid,
            nu,
            nk,
            lyu: &lyu,
            dx: &dx,
            gx: &gx,
            lambda: &lambda,
        };
        let (lu, singular) = match band_lu(&assembly.reduced_matrix(), m, nk) {
            Ok(lu) => (lu, None),
            Err(why) => (BandLu::zeros(m * nk), Some(why)),
        };
        let (k0_c, k0_dinv) = k0_factors(&lyu, nu, ny);
        StokesSolver {
            grid,
            nu,
            nk,
            fwd,
            inv,
            dx,
            gx,
            lambda,
            lu,
            singular,
            k0_c,
            k0_dinv,
            su: vec![ZERO; ny * nk],
            sv: vec![ZERO; m * nk],
            sp: vec![ZERO; ny * nk],
            psi: vec![ZERO; m * nk],
            col: vec![0.0; ny],
            u0: vec![0.0; ny],
            uh: vec![ZERO; ny * nk],
            lyu,
        }
    }

    /// [`Self::new`], or the reason its factorisation failed.
    pub fn try_new(grid: Grid, nu: f64) -> Result<Self, String> {
        let s = Self::new(grid, nu);
        match s.singular.clone() {
            Some(why) => Err(why),
            None => Ok(s),
        }
    }

    /// Why the operator could not be factorised, if it could not.
    pub fn singular(&self) -> Option<&str> {
        self.singular.as_deref()
    }

    pub fn nu(&self) -> f64 {
        self.nu
    }

    /// Solve with body force `force` (v wall rows ignored), driving gradient `g` and wall
    /// velocities `walls = (bottom, top)`; writes the velocity into `vel` and, if asked, the
    /// pressure into `p` (NaN everywhere if the operator is [`Self::singular`]).
    pub fn solve(
        &mut self,
        force: &MacVector,
        g: f64,
        walls: (f64, f64),
        vel: &mut MacVector,
        p: Option<&mut [f64]>,
    ) {
        if self.singular.is_some() {
            vel.u.fill(f64::NAN);
            vel.v.fill(f64::NAN);
            if let Some(p) = p {
                p.fill(f64::NAN);
            }
            return;
        }
        self.forward(force);
        // k = 0 first (from the untouched force spectra): v̂ = 0, û by Thomas, p̂ by summation.
        let mean = self.solve_k0(g, walls);
        self.solve_psi();
        self.velocity_spectra();
        if p.is_some() {
            self.pressure_spectra(mean);
        }
        self.inverse(vel, p);
    }

    /// The force's spectra into `su` and `sv`.
    fn forward(&mut self, force: &MacVector) {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let (fwd, su, sv) = (self.fwd.as_ref(), &mut self.su, &mut self.sv);
        super::tasks::join(
            super::tasks::parallel(nx * ny),
            || forward_rows(fwd, nx, &force.u[..ny * nx], su),
            || forward_rows(fwd, nx, &force.v[nx..ny * nx], sv),
        );
    }

    /// k = 0: û into `u0` (Thomas), the pressure's running sum into `col`; returns its mean.
    fn solve_k0(&mut self, g: f64, walls: (f64, f64)) -> f64 {
        let grid = self.grid;
        let (nx, ny, nk) = (grid.nx, grid.ny, self.nk);
        let (wb, wt) = operators::ly_u_wall_terms(&grid, walls.0, walls.1);
        let n = nx as f64;
        let u0 = &mut self.u0;
        for j in 0..ny {
            let mut r = self.su[j * nk].re + n * g;
            if j == 0 {
                r += n * self.nu * wb;
            }
            if j + 1 == ny {
                r += n * self.nu * wt;
            }
            let a = if j == 0 {
                0.0
            } else {
                -self.nu * self.lyu.lower[j]
            };
            let prev = if j == 0 { 0.0 } else { u0[j - 1] };
            u0[j] = (r - a * prev) * self.k0_dinv[j];
        }
        for j in (0..ny.saturating_sub(1)).rev() {
            u0[j] -= self.k0_c[j] * u0[j + 1];
        }
        self.col[0] = 0.0;
        for j in 1..ny {
            self.col[j] = self.col[j - 1] + grid.hy * self.sv[(j - 1) * nk].re;
        }
        self.col.iter().sum::<f64>() / ny as f64
    }

    /// k ≠ 0: the right-hand side Bᴴ f̂ into ψ, then forward elimination and back
    /// substitution, all wavenumbers at once.
    fn solve_psi(&mut self) {
        let (ny, nk) = (self.grid.ny, self.nk);
        let m = ny - 1;
        let rhy = 1.0 / self.grid.hy;
        for r in 0..m {
            let jr = r + 1;
            for k in 0..nk {
                self.psi[r * nk + k] = (self.su[(jr - 1) * nk + k] - self.su[jr * nk + k]) * rhy
                    + self.gx[k] * self.sv[r * nk + k];
            }
        }
        let lu = &self.lu;
        for r in 0..m {
            let (done, cur) = self.psi.split_at_mut(r * nk);
            let cur = &mut cur[..nk];
            if r >= 1 {
                let prev = &done[(r - 1) * nk..r * nk];
                let l = &lu.l1[r * nk..(r + 1) * nk];
                for k in 0..nk {
                    cur[k] -= l[k] * prev[k];
                }
            }
            if r >= 2 {
                let prev = &done[(r - 2) * nk..(r - 1) * nk];
                let l = &lu.l2[r * nk..(r + 1) * nk];
                for k in 0..nk {
                    cur[k] -= l[k] * prev[k];
                }
            }
        }
        for r in (0..m).rev() {
            let (cur, after) = self.psi.split_at_mut((r + 1) * nk);
            let cur = &mut cur[r * nk..];
            let d = &lu.dinv[r * nk..(r + 1) * nk];
            if r + 1 < m {
                let nxt = &after[..nk];
                let u = &lu.u1[r * nk..(r + 1) * nk];
                for k in 0..nk {
                    cur[k] -= u[k] * nxt[k];
                }
            }
            if r + 2 < m {
                let nxt = &after[nk..2 * nk];
                let u = &lu.u2[r * nk..(r + 1) * nk];
                for k in 0..nk {
                    cur[k] -= u[k] * nxt[k];
                }
            }
            for k in 0..nk {
                cur[k] *= d[k];
            }
        }
    }

    /// The u spectrum from ψ (and k = 0's û) into `uh`, row by row.
    fn velocity_spectra(&mut self) {
        let (ny, nk) = (self.grid.ny, self.nk);
        let rhy = 1.0 / self.grid.hy;
        for j in 0..ny {
            let (uh, psi) = (&mut self.uh[j * nk..(j + 1) * nk], &self.psi);
            let above = (j + 1 < ny).then(|| &psi[j * nk..(j + 1) * nk]);
            let below = (j > 0).then(|| &psi[(j - 1) * nk..j * nk]);
            for k in 1..nk {
                let a = above.map_or(ZERO, |r| r[k]);
                let b = below.map_or(ZERO, |r| r[k]);
                uh[k] = (a - b) * rhy;
            }
            uh[0] = C::new(self.u0[j], 0.0);
        }
    }

    /// The pressure spectrum from x-momentum (the force spectrum still in `su`), k = 0 from
    /// the running sum less its `mean`.
    fn pressure_spectra(&mut self, mean: f64) {
        let (ny, nk) = (self.grid.ny, self.nk);
        let ly = &self.lyu;
        for j in 0..ny {
            let sp = &mut self.sp[j * nk..(j + 1) * nk];
            let f = &self.su[j * nk..(j + 1) * nk];
            let u = &self.uh[j * nk..(j + 1) * nk];
            let um = (j > 0).then(|| &self.uh[(j - 1) * nk..j * nk]);
            let up = (j + 1 < ny).then(|| &self.uh[(j + 1) * nk..(j + 2) * nk]);
            for k in 1..nk {
                let mut lu = u[k] * (self.lambda[k] + ly.diag[j]);
                if let Some(um) = um {
                    lu += um[k] * ly.lower[j];
                }
                if let Some(up) = up {
                    lu += up[k] * ly.upper[j];
                }
                sp[k] = (f[k] + lu * self.nu) / self.gx[k];
            }
            sp[0] = C::new(self.col[j] - mean, 0.0);
        }
    }

    /// The v spectrum from ψ, then every spectrum back to the grid.
    fn inverse(&mut self, vel: &mut MacVector, p: Option<&mut [f64]>) {
        let (nx, ny, nk) = (self.grid.nx, self.grid.ny, self.nk);
        std::mem::swap(&mut self.su, &mut self.uh);
        for j in 1..ny {
            let sv = &mut self.sv[(j - 1) * nk..j * nk];
            let psi = &self.psi[(j - 1) * nk..j * nk];
            for k in 1..nk {
                sv[k] = -self.dx[k] * psi[k];
            }
            sv[0] = ZERO;
        }
        let scale = 1.0 / nx as f64;
        let inv = self.inv.as_ref();
        let (su, sp, sv) = (&mut self.su, &mut self.sp, &mut self.sv);
        let (vu, vv) = (&mut vel.u, &mut vel.v);
        vv[..nx].fill(0.0);
        vv[ny * nx..].fill(0.0);
        super::tasks::join(
            super::tasks::parallel(nx * ny),
            || {
                inverse_rows(inv, nx, su, &mut vu[..ny * nx], scale);
                if let Some(p) = p {
                    inverse_rows(inv, nx, sp, &mut p[..ny * nx], scale);
                }
            },
            || inverse_rows(inv, nx, sv, &mut vv[nx..ny * nx], scale),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::exact;
    use crate::rng::SplitMix64;

    fn grid() -> Grid {
        Grid::new(32, 16, 2.0, 0.5).unwrap()
    }

    /// The solve inverts exactly the NS stage's operators: with a random force, the residual
    /// of −νLu + Gp − f (walls moving, driving on) and of D u is at round-off, on the
    /// scenes' 256×64 grid too and across viscosities (elimination without pivoting).
    #[test]
    fn solves_the_mac_stokes_system() {
        for (nx, ny, nu) in [
            (32, 16, 10.0),
            (256, 64, 10.0),
            (64, 32, 0.01),
            (30, 7, 1.0),
        ] {
            residual_check(Grid::new(nx, ny, 2.0, 0.5).unwrap(), nu);
        }
    }

    fn residual_check(g: Grid, nu: f64) {
        let mut s = StokesSolver::new(g, nu);
        let mut rng = SplitMix64::new(7);
        let mut f = MacVector::zeros(&g);
        f.u.iter_mut().for_each(|x| *x = rng.normal());
        f.v.iter_mut().for_each(|x| *x = rng.normal());
        let (gdrive, walls) = (120.0, (-4.0, 4.0));
        let mut vel = MacVector::zeros(&g);
        let mut p = vec![0.0; g.cells()];
        s.solve(&f, gdrive, walls, &mut vel, Some(&mut p));
        let mut lu = vec![0.0; vel.u.len()];
        let mut lv = vec![0.0; vel.v.len()];
        operators::laplacian_u(&g, &vel.u, walls.0, walls.1, &mut lu);
        operators::laplacian_v(&g, &vel.v, &mut lv);
        let mut gp = MacVector::zeros(&g);
        operators::gradient(&g, &p, &mut gp);
        // Round-off is relative to the largest term of the equation, ν|L u| ≲ ν(4/hx² + 4/hy²)|u|.
        let stencil = nu * 4.0 * (1.0 / (g.hx * g.hx) + 1.0 / (g.hy * g.hy));
        let scale = f.max_abs().max(gdrive).max(stencil * vel.max_abs());
        let mut err = 0.0f64;
        for ((l, gpu), fu) in lu.iter().zip(&gp.u).zip(&f.u) {
            err = err.max((-nu * l + gpu - fu - gdrive).abs());
        }
        let interior = g.nx..g.ny * g.nx;
        for ((l, gpv), fv) in lv[interior.clone()]
            .iter()
            .zip(&gp.v[interior.clone()])
            .zip(&f.v[interior])
        {
            err = err.max((-nu * l + gpv - fv).abs());
        }
        assert!(
            err < 1e-13 * scale,
            "{g:?} ν {nu}: momentum residual {err:e}"
        );
        let div = operators::max_divergence(&g, &vel);
        assert!(
            div < 1e-12 * vel.max_abs() / g.hx,
            "{g:?} ν {nu}: divergence {div:e}"
        );
        let mean = p.iter().sum::<f64>() / p.len() as f64;
        assert!(mean.abs() < 1e-12 * p.iter().fold(1.0f64, |m, x| m.max(x.abs())));
    }

    /// ν at the ends of the accepted Re range ([`crate::scene::params::RANGES`], 1e-6 to
    /// 1e6) still solves to round-off; far beyond it (Re = 1e200, ν = 1e-200) the
    /// factorisation fails as an error naming the pivot, not a panic, and a solve gives NaN.
    #[test]
    fn extreme_viscosities_solve_or_fail_cleanly() {
        for nu in [1e-6, 1e6] {
            residual_check(Grid::new(32, 16, 2.0, 0.5).unwrap(), nu);
        }
        let g = grid();
        let why = StokesSolver::try_new(g, 1e-200)
            .err()
            .expect("ν = 1e-200 is singular");
        assert!(why.contains("singular"), "{why}");
        let mut s = StokesSolver::new(g, 1e-200);
        assert!(s.singular().is_some());
        let mut vel = MacVector::zeros(&g);
        s.solve(&MacVector::zeros(&g), 0.0, (0.0, 0.0), &mut vel, None);
        assert!(vel.u.iter().chain(&vel.v).all(|x| x.is_nan()));
    }

    /// Couette and Poiseuille are the exact discrete solutions without body force.
    #[test]
    fn couette_and_poiseuille_are_exact() {
        let g = grid();
        for (re, gdrive, walls) in [(0.1, 0.0, (-4.0, 4.0)), (0.1, 120.0, (0.0, 0.0))] {
            let nu = 1.0 / re;
            let mut s = StokesSolver::new(g, nu);
            let mut vel = MacVector::zeros(&g);
            let mut p = vec![0.0; g.cells()];
            s.solve(&MacVector::zeros(&g), gdrive, walls, &mut vel, Some(&mut p));
            let mut err = 0.0f64;
            for j in 0..g.ny {
                let y = (j as f64 + 0.5) * g.hy;
                let want = exact::couette(y, g.ly, walls.0, walls.1)
                    + exact::poiseuille(y, g.ly, gdrive, nu);
                for i in 0..g.nx {
                    err = err.max((vel.u[j * g.nx + i] - want).abs());
                }
            }
            err = err.max(vel.v.iter().fold(0.0f64, |m, x| m.max(x.abs())));
            err = err.max(p.iter().fold(0.0f64, |m, x| m.max(x.abs())));
            assert!(err < 1e-13 * vel.max_abs(), "Re {re} g {gdrive}: {err:e}");
        }
    }

    /// A point force spread with Peskin's kernel near a wall: the flow is discretely
    /// divergence-free to round-off and pushes the fluid the way of the force.
    #[test]
    fn point_force_flow_is_divergence_free() {
        let g = Grid::new(64, 32, 2.0, 0.5).unwrap();
        let mut s = StokesSolver::new(g, 10.0);
        let mut f = MacVector::zeros(&g);
        let x = [[0.713, 0.061]];
        crate::ib::spread(&g, crate::ib::Kernel::Peskin4, &x, &[[1.0, -0.4]], &mut f);
        let mut vel = MacVector::zeros(&g);
        let mut p = vec![0.0; g.cells()];
        s.solve(&f, 0.0, (0.0, 0.0), &mut vel, Some(&mut p));
        let div = operators::max_divergence(&g, &vel);
        let rel = div * g.hx / vel.max_abs();
        assert!(rel < 1e-14, "max |Du|·h/max|u| = {rel:e}");
        let mut u = [[0.0; 2]];
        crate::ib::interpolate_into(&g, crate::ib::Kernel::Peskin4, &vel, &x, &mut u);
        assert!(u[0][0] > 0.0 && u[0][1] < 0.0, "point velocity {u:?}");
    }
}
