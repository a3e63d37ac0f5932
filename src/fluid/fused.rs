//! Fused, allocation-free versions of the stage's stencil passes. They compute exactly the
//! operators of [`super::operators`] (same stencils, same wall conditions) in fewer sweeps
//! over memory. Rows are processed as slices with the x-periodic wrap done at the two edge
//! columns, so the interior loops are plain zipped iterators without bounds checks that the
//! compiler can vectorise. Each pass splits its work into two fixed rayon tasks (u and v
//! rows, or two halves of the rows), so a case uses a spare thread when its pool has one; the
//! split does not depend on the thread count and neither does any result.

use crate::grid::{Grid, MacVector};
use rayon::prelude::*;

/// `out[i] += s·(x[i−1] − 2x[i] + x[i+1])` with periodic wrap.
#[inline]
fn add_second_difference(out: &mut [f64], x: &[f64], s: f64) {
    let n = x.len();
    out[0] += s * (x[n - 1] - 2.0 * x[0] + x[1]);
    for (o, w) in out[1..n - 1].iter_mut().zip(x.windows(3)) {
        *o += s * (w[0] - 2.0 * w[1] + w[2]);
    }
    out[n - 1] += s * (x[n - 2] - 2.0 * x[n - 1] + x[0]);
}

/// `out[i] += s·y[i]`.
#[inline]
fn add_scaled(out: &mut [f64], y: &[f64], s: f64) {
    for (o, v) in out.iter_mut().zip(y) {
        *o += s * v;
    }
}

/// Right-hand side of the stage's Helmholtz solves:
/// `rhs = uⁿ + τ(−N − G p_old + expl·L uⁿ + f + g e_x)` plus the implicit wall terms
/// `c_impl·(8/3)U_wall/hy²` on the first and last u rows. v wall rows are zero.
#[allow(clippy::too_many_arguments)]
pub fn assemble_rhs(
    grid: &Grid,
    vel: &MacVector,
    p_old: &[f64],
    adv: &MacVector,
    force: &MacVector,
    tau: f64,
    expl: f64,
    c_impl: f64,
    g: f64,
    walls: (f64, f64),
    rhs: &mut MacVector,
) {
    let (nx, ny) = (grid.nx, grid.ny);
    let rx = 1.0 / (grid.hx * grid.hx);
    let ry = 1.0 / (grid.hy * grid.hy);
    let gx = tau / grid.hx;
    let gy = tau / grid.hy;
    let te = tau * expl;
    let wall = |uw: f64| 8.0 / 3.0 * uw * ry;
    // the u and v rows are independent: two rayon tasks
    let (rhs_u, rhs_v) = (&mut rhs.u, &mut rhs.v);
    let u_rows = move || {
        for j in 0..ny {
            let r = j * nx..(j + 1) * nx;
            let (u, p, a, f) = (
                &vel.u[r.clone()],
                &p_old[r.clone()],
                &adv.u[r.clone()],
                &force.u[r.clone()],
            );
            let out = &mut rhs_u[r.clone()];
            let mut constant = tau * g;
            if j == 0 {
                constant += c_impl * wall(walls.0) + te * wall(walls.0);
            }
            if j + 1 == ny {
                constant += c_impl * wall(walls.1) + te * wall(walls.1);
            }
            for ((((o, &c), &ai), &fi), _) in out.iter_mut().zip(u).zip(a).zip(f).zip(0..nx) {
                *o = c + tau * (fi - ai) + constant;
            }
            // − τ G p: (p[i] − p[i−1])/hx
            out[0] -= gx * (p[0] - p[nx - 1]);
            for (o, w) in out[1..].iter_mut().zip(p.windows(2)) {
                *o -= gx * (w[1] - w[0]);
            }
            if te != 0.0 {
                add_second_difference(out, u, te * rx);
                // y part with the quadratic ghost at the walls
                let (cs, cb, ca) = if j == 0 || j + 1 == ny {
                    (-4.0, 4.0 / 3.0, 4.0 / 3.0)
                } else {
                    (-2.0, 1.0, 1.0)
                };
                add_scaled(out, u, te * ry * cs);
                if j > 0 {
                    add_scaled(out, &vel.u[(j - 1) * nx..j * nx], te * ry * cb);
                }
                if j + 1 < ny {
                    add_scaled(out, &vel.u[(j + 1) * nx..(j + 2) * nx], te * ry * ca);
                }
            }
        }
    };
    let v_rows = move || {
        rhs_v[..nx].iter_mut().for_each(|x| *x = 0.0);
        rhs_v[ny * nx..].iter_mut().for_each(|x| *x = 0.0);
        for j in 1..ny {
            let r = j * nx..(j + 1) * nx;
            let (v, a, f) = (&vel.v[r.clone()], &adv.v[r.clone()], &force.v[r.clone()]);
            let (p, pb) = (&p_old[r.clone()], &p_old[(j - 1) * nx..j * nx]);
            let out = &mut rhs_v[r.clone()];
            for (((((o, &c), &ai), &fi), &pi), &pbi) in
                out.iter_mut().zip(v).zip(a).zip(f).zip(p).zip(pb)
            {
                *o = c + tau * (fi - ai) - gy * (pi - pbi);
            }
            if te != 0.0 {
                add_second_difference(out, v, te * rx);
                add_scaled(out, v, -2.0 * te * ry);
                add_scaled(out, &vel.v[(j - 1) * nx..j * nx], te * ry);
                add_scaled(out, &vel.v[(j + 1) * nx..(j + 2) * nx], te * ry);
            }
        }
    };
    super::tasks::join(super::tasks::parallel(nx * ny), u_rows, v_rows);
}

/// `phi = D(vel) / τ` at cell centres.
pub fn divergence_over_tau(grid: &Grid, vel: &MacVector, tau: f64, phi: &mut [f64]) {
    let (nx, ny) = (grid.nx, grid.ny);
    let ihx = 1.0 / (grid.hx * tau);
    let ihy = 1.0 / (grid.hy * tau);
    // the two halves of the rows as two rayon tasks (rows are independent)
    let half = ny.div_ceil(2);
    let rows_of = |(c, rows): (usize, &mut [f64])| {
        for (jl, out) in rows.chunks_exact_mut(nx).enumerate() {
            let j = c * half + jl;
            let u = &vel.u[j * nx..(j + 1) * nx];
            let vb = &vel.v[j * nx..(j + 1) * nx];
            let va = &vel.v[(j + 1) * nx..(j + 2) * nx];
            for ((o, &b), &a) in out.iter_mut().zip(vb).zip(va) {
                *o = ihy * (a - b);
            }
            for (o, w) in out.iter_mut().zip(u.windows(2)) {
                *o += ihx * (w[1] - w[0]);
            }
            out[nx - 1] += ihx * (u[0] - u[nx - 1]);
        }
    };
    let halves = &mut phi[..ny * nx];
    if super::tasks::parallel(nx * ny) {
        halves
            .par_chunks_mut(half * nx)
            .enumerate()
            .for_each(rows_of);
    } else {
        halves.chunks_mut(half * nx).enumerate().for_each(rows_of);
    }
}

/// `out = rhs − τ G φ` (v wall rows zero), and `p = p_old + φ − pc·L φ`.
#[allow(clippy::too_many_arguments)]
pub fn correct(
    grid: &Grid,
    rhs: &MacVector,
    phi: &[f64],
    p_old: &[f64],
    tau: f64,
    pc: f64,
    out_vel: &mut MacVector,
    out_p: &mut [f64],
) {
    let (nx, ny) = (grid.nx, grid.ny);
    let gx = tau / grid.hx;
    let gy = tau / grid.hy;
    let rx = 1.0 / (grid.hx * grid.hx);
    let ry = 1.0 / (grid.hy * grid.hy);
    // u and p rows in one rayon task, v rows in the other
    let (ov_u, ov_v) = (&mut out_vel.u, &mut out_vel.v);
    let u_and_p = move || {
        for j in 0..ny {
            let r = j * nx..(j + 1) * nx;
            let ph = &phi[r.clone()];
            let ou = &mut ov_u[r.clone()];
            ou.copy_from_slice(&rhs.u[r.clone()]);
            ou[0] -= gx * (ph[0] - ph[nx - 1]);
            for (o, w) in ou[1..].iter_mut().zip(ph.windows(2)) {
                *o -= gx * (w[1] - w[0]);
            }
            let op = &mut out_p[r.clone()];
            for ((o, &po), &c) in op.iter_mut().zip(&p_old[r.clone()]).zip(ph) {
                *o = po + c;
            }
            add_second_difference(op, ph, -pc * rx);
            let neighbours = (j > 0) as u8 as f64 + (j + 1 < ny) as u8 as f64;
            add_scaled(op, ph, pc * ry * neighbours);
            if j > 0 {
                add_scaled(op, &phi[(j - 1) * nx..j * nx], -pc * ry);
            }
            if j + 1 < ny {
                add_scaled(op, &phi[(j + 1) * nx..(j + 2) * nx], -pc * ry);
            }
        }
    };
    let v_rows = move || {
        ov_v[..nx].iter_mut().for_each(|x| *x = 0.0);
        ov_v[ny * nx..].iter_mut().for_each(|x| *x = 0.0);
        for j in 1..ny {
            let r = j * nx..(j + 1) * nx;
            let ov = &mut ov_v[r.clone()];
            for (((o, &rv), &c), &b) in ov
                .iter_mut()
                .zip(&rhs.v[r.clone()])
                .zip(&phi[r.clone()])
                .zip(&phi[(j - 1) * nx..j * nx])
            {
                *o = rv - gy * (c - b);
            }
        }
    };
    super::tasks::join(super::tasks::parallel(nx * ny), u_and_p, v_rows);
}

/// Conservative advection `N = ∇·(u ⊗ u)`, the same stencil as
/// [`super::operators::advection`], computed from face fluxes one row at a time.
pub fn advection(grid: &Grid, vel: &MacVector, out: &mut MacVector) {
    let (nx, ny) = (grid.nx, grid.ny);
    let (rx, ry) = (1.0 / grid.hx, 1.0 / grid.hy);
    let (u, v) = (&vel.u, &vel.v);
    // the u and v rows are independent: two rayon tasks, each with its own flux rows
    let (out_u, out_v) = (&mut out.u, &mut out.v);
    let u_rows = move || {
        let mut flux = vec![0.0; nx];
        let mut below = vec![0.0; nx]; // corner flux (v·u) at the bottom of the current u row
        let mut above = vec![0.0; nx];
        for j in 0..ny {
            let uj = &u[j * nx..(j + 1) * nx];
            // x flux ue² at cell centre i (between faces i and i+1)
            for (fl, w) in flux.iter_mut().zip(uj.windows(2)) {
                let ue = 0.5 * (w[0] + w[1]);
                *fl = ue * ue;
            }
            let ue = 0.5 * (uj[nx - 1] + uj[0]);
            flux[nx - 1] = ue * ue;
            // corner flux at the top of row j: v at (i−½, i+½) of row j+1, u of rows j, j+1
            if j + 1 < ny {
                let vt = &v[(j + 1) * nx..(j + 2) * nx];
                let ua = &u[(j + 1) * nx..(j + 2) * nx];
                above[0] = 0.5 * (vt[nx - 1] + vt[0]) * 0.5 * (uj[0] + ua[0]);
                for i in 1..nx {
                    above[i] = 0.5 * (vt[i - 1] + vt[i]) * 0.5 * (uj[i] + ua[i]);
                }
            } else {
                above.iter_mut().for_each(|x| *x = 0.0);
            }
            let o = &mut out_u[j * nx..(j + 1) * nx];
            o[0] = rx * (flux[0] - flux[nx - 1]);
            for (oi, w) in o[1..].iter_mut().zip(flux.windows(2)) {
                *oi = rx * (w[1] - w[0]);
            }
            for ((oi, &a), &b) in o.iter_mut().zip(&above).zip(&below) {
                *oi += ry * (a - b);
            }
            std::mem::swap(&mut below, &mut above);
        }
    };
    let v_rows = move || {
        let mut flux = vec![0.0; nx];
        let mut below = vec![0.0; nx];
        let mut above = vec![0.0; nx];
        out_v[..nx].iter_mut().for_each(|x| *x = 0.0);
        out_v[ny * nx..].iter_mut().for_each(|x| *x = 0.0);
        // centre flux (vv) of cell row j−1, below the v row j
        let centre = |j: usize, dst: &mut [f64]| {
            let (vb, va) = (&v[j * nx..(j + 1) * nx], &v[(j + 1) * nx..(j + 2) * nx]);
            for ((d, &b), &a) in dst.iter_mut().zip(vb).zip(va) {
                let c = 0.5 * (a + b);
                *d = c * c;
            }
        };
        centre(0, &mut below);
        for j in 1..ny {
            centre(j, &mut above);
            let vj = &v[j * nx..(j + 1) * nx];
            let (ub, ua) = (&u[(j - 1) * nx..j * nx], &u[j * nx..(j + 1) * nx]);
            // corner flux u·v at x = (i+1)·hx
            for i in 0..nx - 1 {
                flux[i] = 0.5 * (ub[i + 1] + ua[i + 1]) * 0.5 * (vj[i] + vj[i + 1]);
            }
            flux[nx - 1] = 0.5 * (ub[0] + ua[0]) * 0.5 * (vj[nx - 1] + vj[0]);
            let o = &mut out_v[j * nx..(j + 1) * nx];
            o[0] = rx * (flux[0] - flux[nx - 1]);
            for (oi, w) in o[1..].iter_mut().zip(flux.windows(2)) {
                *oi = rx * (w[1] - w[0]);
            }
            for ((oi, &a), &b) in o.iter_mut().zip(&above).zip(&below) {
                *oi += ry * (a - b);
            }
            std::mem::swap(&mut below, &mut above);
        }
    };
    super::tasks::join(super::tasks::parallel(nx * ny), u_rows, v_rows);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn random_field(grid: &Grid, seed: u64) -> MacVector {
        let mut rng = SplitMix64::new(seed);
        let mut m = MacVector::zeros(grid);
        m.u.iter_mut().for_each(|x| *x = rng.normal());
        let nx = grid.nx;
        for j in 1..grid.ny {
            for i in 0..nx {
                m.v[j * nx + i] = rng.normal();
            }
        }
        m
    }

    #[test]
    fn fused_advection_equals_the_reference_stencil() {
        let grid = Grid::new(12, 7, 1.3, 0.6).unwrap();
        let vel = random_field(&grid, 3);
        let (mut a, mut b) = (MacVector::zeros(&grid), MacVector::zeros(&grid));
        advection(&grid, &vel, &mut a);
        super::super::operators::advection(&grid, &vel, &mut b);
        let d =
            a.u.iter()
                .zip(&b.u)
                .chain(a.v.iter().zip(&b.v))
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(d < 1e-12, "max difference {d}");
    }

    #[test]
    fn fused_rhs_equals_the_reference_operators() {
        use super::super::operators::{gradient, laplacian_u, laplacian_v};
        let grid = Grid::new(10, 6, 1.0, 0.5).unwrap();
        let vel = random_field(&grid, 5);
        let adv = random_field(&grid, 6);
        let force = random_field(&grid, 7);
        let p: Vec<f64> = (0..grid.cells()).map(|k| (k as f64 * 0.37).sin()).collect();
        let (tau, expl, c_impl, g, walls) = (0.01, 0.3, 0.2, 1.5, (-0.5, 0.7));
        let mut rhs = MacVector::zeros(&grid);
        assemble_rhs(
            &grid, &vel, &p, &adv, &force, tau, expl, c_impl, g, walls, &mut rhs,
        );
        let mut lap = MacVector::zeros(&grid);
        laplacian_u(&grid, &vel.u, walls.0, walls.1, &mut lap.u);
        laplacian_v(&grid, &vel.v, &mut lap.v);
        let mut gp = MacVector::zeros(&grid);
        gradient(&grid, &p, &mut gp);
        let ry = 1.0 / (grid.hy * grid.hy);
        let nx = grid.nx;
        let mut worst = 0.0f64;
        for k in 0..grid.cells() {
            let j = k / nx;
            let mut want =
                vel.u[k] + tau * (-adv.u[k] - gp.u[k] + expl * lap.u[k] + force.u[k] + g);
            if j == 0 {
                want += c_impl * 8.0 / 3.0 * walls.0 * ry;
            }
            if j == grid.ny - 1 {
                want += c_impl * 8.0 / 3.0 * walls.1 * ry;
            }
            worst = worst.max((rhs.u[k] - want).abs());
        }
        for k in nx..grid.ny * nx {
            let want = vel.v[k] + tau * (-adv.v[k] - gp.v[k] + expl * lap.v[k] + force.v[k]);
            worst = worst.max((rhs.v[k] - want).abs());
        }
        assert!(worst < 1e-12, "max difference {worst}");
    }
}
