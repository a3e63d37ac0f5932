//! Explicit second-order MAC stencils: Laplacians (with the wall conditions), divergence,
//! gradient and the conservative advection term `∇·(u u)`.
//!
//! Tangential velocity at a wall uses a quadratic ghost value,
//! `u_ghost = (8 U_wall − 6 u₀ + u₁)/3`, so the discrete Laplacian is exact for quadratics and
//! Couette/Poiseuille profiles are steady states of the discrete equations to round-off.
//! These stencils define the operators; the spectral solvers invert exactly these matrices.

use super::spectral::Tridiag;
use crate::grid::{Grid, MacVector};

#[inline]
fn wrap_prev(i: usize, n: usize) -> usize {
    if i == 0 { n - 1 } else { i - 1 }
}

#[inline]
fn wrap_next(i: usize, n: usize) -> usize {
    if i + 1 == n { 0 } else { i + 1 }
}

/// The y second difference `(1, −2, 1)/hy²` over `m` rows, before its wall rows are set.
fn second_difference(grid: &Grid, m: usize) -> Tridiag {
    let r = 1.0 / (grid.hy * grid.hy);
    Tridiag {
        lower: vec![r; m],
        diag: vec![-2.0 * r; m],
        upper: vec![r; m],
    }
}

/// `Ly` for `u` (cell-centred in y, Dirichlet walls through the quadratic ghost).
pub fn ly_u(grid: &Grid) -> Tridiag {
    let ny = grid.ny;
    let r = 1.0 / (grid.hy * grid.hy);
    let mut t = second_difference(grid, ny);
    t.diag[0] = -4.0 * r;
    t.upper[0] = 4.0 / 3.0 * r;
    t.diag[ny - 1] = -4.0 * r;
    t.lower[ny - 1] = 4.0 / 3.0 * r;
    t
}

/// Boundary contribution of the wall velocities to `Ly u` in rows 0 and ny−1.
pub fn ly_u_wall_terms(grid: &Grid, u_bottom: f64, u_top: f64) -> (f64, f64) {
    let r = 1.0 / (grid.hy * grid.hy);
    (8.0 / 3.0 * u_bottom * r, 8.0 / 3.0 * u_top * r)
}

/// `Ly` for the interior rows 1..ny−1 of `v` (Dirichlet v = 0 on the walls).
pub fn ly_v(grid: &Grid) -> Tridiag {
    second_difference(grid, grid.ny - 1)
}

/// `Ly` for pressure: `D G` in y, homogeneous Neumann at the walls.
pub fn ly_p(grid: &Grid) -> Tridiag {
    let ny = grid.ny;
    let r = 1.0 / (grid.hy * grid.hy);
    let mut t = second_difference(grid, ny);
    t.diag[0] = -r;
    t.diag[ny - 1] = -r;
    t
}

/// Apply a y-tridiagonal operator plus the periodic x second difference to `m` rows
/// (`out = (Lx + Ly) x`), with `row_offset` rows of `x`/`out` skipped (for v's wall row).
fn apply_laplacian(grid: &Grid, ly: &Tridiag, x: &[f64], out: &mut [f64], row_offset: usize) {
    let nx = grid.nx;
    let m = ly.len();
    let rx = 1.0 / (grid.hx * grid.hx);
    for jj in 0..m {
        let j = jj + row_offset;
        let row = &x[j * nx..(j + 1) * nx];
        for i in 0..nx {
            let c = row[i];
            let mut s = rx * (row[wrap_prev(i, nx)] - 2.0 * c + row[wrap_next(i, nx)]);
            s += ly.diag[jj] * c;
            if jj > 0 {
                s += ly.lower[jj] * x[(j - 1) * nx + i];
            }
            if jj + 1 < m {
                s += ly.upper[jj] * x[(j + 1) * nx + i];
            }
            out[j * nx + i] = s;
        }
    }
}

/// `out = L u` including the wall velocities' boundary terms.
pub fn laplacian_u(grid: &Grid, u: &[f64], u_bottom: f64, u_top: f64, out: &mut [f64]) {
    apply_laplacian(grid, &ly_u(grid), u, out, 0);
    let (wb, wt) = ly_u_wall_terms(grid, u_bottom, u_top);
    let nx = grid.nx;
    for i in 0..nx {
        out[i] += wb;
        out[(grid.ny - 1) * nx + i] += wt;
    }
}

/// `out = L v` on interior rows; wall rows of `out` are set to zero.
pub fn laplacian_v(grid: &Grid, v: &[f64], out: &mut [f64]) {
    apply_laplacian(grid, &ly_v(grid), v, out, 1);
    let nx = grid.nx;
    out[..nx].iter_mut().for_each(|x| *x = 0.0);
    out[grid.ny * nx..].iter_mut().for_each(|x| *x = 0.0);
}

/// `out = L p = D G p` (Neumann walls).
pub fn laplacian_p(grid: &Grid, p: &[f64], out: &mut [f64]) {
    apply_laplacian(grid, &ly_p(grid), p, out, 0);
}

/// Discrete divergence `D u` at cell centres.
pub fn divergence(grid: &Grid, vel: &MacVector, out: &mut [f64]) {
    let (nx, ny) = (grid.nx, grid.ny);
    let (rx, ry) = (1.0 / grid.hx, 1.0 / grid.hy);
    for j in 0..ny {
        for i in 0..nx {
            let ip = wrap_next(i, nx);
            out[j * nx + i] = rx * (vel.u[j * nx + ip] - vel.u[j * nx + i])
                + ry * (vel.v[(j + 1) * nx + i] - vel.v[j * nx + i]);
        }
    }
}

/// Largest |D u| over the grid.
pub fn max_divergence(grid: &Grid, vel: &MacVector) -> f64 {
    let mut d = vec![0.0; grid.cells()];
    divergence(grid, vel, &mut d);
    d.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Discrete gradient `G p` on faces; v wall rows are zero (the walls take no correction).
pub fn gradient(grid: &Grid, p: &[f64], out: &mut MacVector) {
    let (nx, ny) = (grid.nx, grid.ny);
    let (rx, ry) = (1.0 / grid.hx, 1.0 / grid.hy);
    for j in 0..ny {
        for i in 0..nx {
            out.u[j * nx + i] = rx * (p[j * nx + i] - p[j * nx + wrap_prev(i, nx)]);
        }
    }
    out.v[..nx].iter_mut().for_each(|x| *x = 0.0);
    out.v[ny * nx..].iter_mut().for_each(|x| *x = 0.0);
    for j in 1..ny {
        for i in 0..nx {
            out.v[j * nx + i] = ry * (p[j * nx + i] - p[(j - 1) * nx + i]);
        }
    }
}

/// Conservative advection `N = ∇·(u ⊗ u)` with second-order centred averages.
/// At the walls the normal velocity is zero, so the wall flux of momentum vanishes.
pub fn advection(grid: &Grid, vel: &MacVector, out: &mut MacVector) {
    let (nx, ny) = (grid.nx, grid.ny);
    let (rx, ry) = (1.0 / grid.hx, 1.0 / grid.hy);
    let u = &vel.u;
    let v = &vel.v;
    for j in 0..ny {
        for i in 0..nx {
            let im = wrap_prev(i, nx);
            let ip = wrap_next(i, nx);
            let c = u[j * nx + i];
            let ue = 0.5 * (c + u[j * nx + ip]);
            let uw = 0.5 * (u[j * nx + im] + c);
            let mut s = rx * (ue * ue - uw * uw);
            // top corner (y = (j+1) hy)
            if j + 1 < ny {
                let vc = 0.5 * (v[(j + 1) * nx + im] + v[(j + 1) * nx + i]);
                let uc = 0.5 * (c + u[(j + 1) * nx + i]);
                s += ry * vc * uc;
            }
            if j > 0 {
                let vc = 0.5 * (v[j * nx + im] + v[j * nx + i]);
                let uc = 0.5 * (u[(j - 1) * nx + i] + c);
                s -= ry * vc * uc;
            }
            out.u[j * nx + i] = s;
        }
    }
    out.v[..nx].iter_mut().for_each(|x| *x = 0.0);
    out.v[ny * nx..].iter_mut().for_each(|x| *x = 0.0);
    for j in 1..ny {
        for i in 0..nx {
            let im = wrap_prev(i, nx);
            let ip = wrap_next(i, nx);
            let c = v[j * nx + i];
            let ur = 0.5 * (u[(j - 1) * nx + ip] + u[j * nx + ip]);
            let vr = 0.5 * (c + v[j * nx + ip]);
            let ul = 0.5 * (u[(j - 1) * nx + i] + u[j * nx + i]);
            let vl = 0.5 * (v[j * nx + im] + c);
            let vn = 0.5 * (c + v[(j + 1) * nx + i]);
            let vs = 0.5 * (v[(j - 1) * nx + i] + c);
            out.v[j * nx + i] = rx * (ur * vr - ul * vl) + ry * (vn * vn - vs * vs);
        }
    }
}

/// CFL number `max|u|·dt/hx + max|v|·dt/hy` (NaN if the field is not finite).
pub fn cfl(grid: &Grid, vel: &MacVector, dt: f64) -> f64 {
    // One vectorisable pass each: the sum carries any NaN/∞ to the end.
    let scan = |xs: &[f64]| {
        let (mut m, mut s) = (0.0f64, 0.0f64);
        for &x in xs {
            m = m.max(x.abs());
            s += x;
        }
        if s.is_finite() { m } else { f64::NAN }
    };
    dt * (scan(&vel.u) / grid.hx + scan(&vel.v) / grid.hy)
}
