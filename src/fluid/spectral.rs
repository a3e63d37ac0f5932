//! Direct O(N log N) solver for `(σ − c·(Lx + Ly)) φ = r` on one staggered component.
//!
//! `Lx` is the periodic second difference in x (diagonalised by a real FFT, eigenvalue
//! `λ_k = −4/hx²·sin²(πk/nx)`), `Ly` any tridiagonal operator in y that is the same in every
//! column (wall boundary rows included). Each wavenumber is then a real tridiagonal system,
//! factorised once (Thomas) and reused every step. When the operator is singular for k = 0
//! (pure Neumann Poisson), the k = 0 mode is pinned and its mean removed, which is the
//! minimum-norm answer for a compatible right-hand side.
//!
//! The row FFTs run as rayon tasks of a fixed number of rows ([`forward_rows`],
//! [`inverse_rows`]; see [`super::tasks`] for when), so a case uses the threads its pool has
//! spare; each row's arithmetic is the same whatever thread does it.

use rayon::prelude::*;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex64;
use std::sync::Arc;

/// Rows per parallel task of the row FFTs. Fixed (not derived from the thread count) so the
/// split of the work, and with it every rounding, is the same on any machine.
const ROWS_PER_TASK: usize = 8;

/// Forward real FFT of each row of `data` (rows of `nx` values) into the matching row of
/// `spec` (rows of `nx/2 + 1` coefficients), rows in parallel.
pub fn forward_rows(fwd: &dyn RealToComplex<f64>, nx: usize, data: &[f64], spec: &mut [Complex64]) {
    let nk = nx / 2 + 1;
    debug_assert_eq!(
        data.len() / nx,
        spec.len() / nk,
        "forward_rows: row counts differ"
    );
    let rows = |(d, s): (&[f64], &mut [Complex64])| {
        let mut row = vec![0.0; nx];
        let mut scratch = fwd.make_scratch_vec();
        for (dr, sr) in d.chunks_exact(nx).zip(s.chunks_exact_mut(nk)) {
            row.copy_from_slice(dr);
            fwd.process_with_scratch(&mut row, sr, &mut scratch)
                .expect("forward FFT size mismatch");
        }
    };
    let (dn, sn) = (nx * ROWS_PER_TASK, nk * ROWS_PER_TASK);
    if super::tasks::parallel(data.len()) {
        data.par_chunks(dn)
            .zip(spec.par_chunks_mut(sn))
            .for_each(rows);
    } else {
        // one task of all the rows: one row buffer and scratch per call, as before the split
        rows((data, spec));
    }
}

/// Inverse real FFT of each row of `spec` into the matching row of `out`, times `scale`, rows
/// in parallel. The k = 0 and Nyquist coefficients are made exactly real first (the inverse
/// real FFT needs them so); `spec` is used as scratch.
pub fn inverse_rows(
    inv: &dyn ComplexToReal<f64>,
    nx: usize,
    spec: &mut [Complex64],
    out: &mut [f64],
    scale: f64,
) {
    let nk = nx / 2 + 1;
    debug_assert_eq!(
        out.len() / nx,
        spec.len() / nk,
        "inverse_rows: row counts differ"
    );
    let rows = |(s, o): (&mut [Complex64], &mut [f64])| {
        let mut row = vec![0.0; nx];
        let mut scratch = inv.make_scratch_vec();
        for (sr, or) in s.chunks_exact_mut(nk).zip(o.chunks_exact_mut(nx)) {
            sr[0].im = 0.0;
            if nx.is_multiple_of(2) {
                sr[nk - 1].im = 0.0;
            }
            inv.process_with_scratch(sr, &mut row, &mut scratch)
                .expect("inverse FFT size mismatch");
            for (d, r) in or.iter_mut().zip(row.iter()) {
                *d = r * scale;
            }
        }
    };
    let (sn, on) = (nk * ROWS_PER_TASK, nx * ROWS_PER_TASK);
    if super::tasks::parallel(out.len()) {
        spec.par_chunks_mut(sn)
            .zip(out.par_chunks_mut(on))
            .for_each(rows);
    } else {
        rows((spec, out));
    }
}

/// A tridiagonal operator in y: row j reads `lower[j]·x[j−1] + diag[j]·x[j] + upper[j]·x[j+1]`.
#[derive(Clone, Debug)]
pub struct Tridiag {
    pub lower: Vec<f64>,
    pub diag: Vec<f64>,
    pub upper: Vec<f64>,
}

impl Tridiag {
    pub fn len(&self) -> usize {
        self.diag.len()
    }

    pub fn is_empty(&self) -> bool {
        self.diag.is_empty()
    }
}

/// Eigenvalue of the periodic x second difference `(f_{i+1} − 2f_i + f_{i−1})/hx²` for the
/// Fourier mode k of nx: `−4 sin²(πk/nx)/hx²`.
pub fn x_laplacian_eigenvalue(k: usize, nx: usize, hx: f64) -> f64 {
    let s = (std::f64::consts::PI * k as f64 / nx as f64).sin();
    -4.0 / (hx * hx) * s * s
}

/// Factorised FFT × tridiagonal solver for an `nx × m` block of rows.
pub struct SpectralSolver {
    nx: usize,
    m: usize,
    nk: usize,
    fwd: Arc<dyn RealToComplex<f64>>,
    inv: Arc<dyn ComplexToReal<f64>>,
    /// Sub-diagonal of the system (k-independent), per row.
    lower: Vec<f64>,
    /// Thomas factors, laid out `j·nk + k`.
    cprime: Vec<f64>,
    inv_denom: Vec<f64>,
    pin_k0: bool,
    spec: Vec<Complex64>,
}

impl SpectralSolver {
    /// Factorise `(σ − c·(Lx + Ly))` for `nx` periodic points of spacing `hx`.
    /// `singular_k0` says the k = 0 system is singular (Neumann Poisson) and must be pinned.
    pub fn new(nx: usize, hx: f64, ly: &Tridiag, sigma: f64, c: f64, singular_k0: bool) -> Self {
        let m = ly.len();
        let nk = nx / 2 + 1;
        let mut planner = RealFftPlanner::<f64>::new();
        let fwd = planner.plan_fft_forward(nx);
        let inv = planner.plan_fft_inverse(nx);
        let lower: Vec<f64> = ly.lower.iter().map(|a| -c * a).collect();
        let upper: Vec<f64> = ly.upper.iter().map(|a| -c * a).collect();
        let mut cprime = vec![0.0; m * nk];
        let mut inv_denom = vec![0.0; m * nk];
        for k in 0..nk {
            let lambda = x_laplacian_eigenvalue(k, nx, hx);
            let mut prev_c = 0.0;
            for j in 0..m {
                let mut b = sigma - c * (lambda + ly.diag[j]);
                let mut up = upper[j];
                let a = if j == 0 { 0.0 } else { lower[j] };
                if singular_k0 && k == 0 && j == 0 {
                    b = 1.0;
                    up = 0.0;
                }
                let denom = b - a * prev_c;
                let id = 1.0 / denom;
                let cp = if j + 1 < m { up * id } else { 0.0 };
                cprime[j * nk + k] = cp;
                inv_denom[j * nk + k] = id;
                prev_c = cp;
            }
        }
        SpectralSolver {
            nx,
            m,
            nk,
            fwd,
            inv,
            lower,
            cprime,
            inv_denom,
            pin_k0: singular_k0,
            spec: vec![Complex64::new(0.0, 0.0); m * nk],
        }
    }

    /// Solve in place: `data` holds `m` rows of `nx` values (the right-hand side on entry,
    /// the solution on exit).
    pub fn solve(&mut self, data: &mut [f64]) {
        let (nx, m, nk) = (self.nx, self.m, self.nk);
        assert_eq!(data.len(), nx * m, "spectral solve: wrong field size");
        forward_rows(self.fwd.as_ref(), nx, data, &mut self.spec);
        if self.pin_k0 {
            self.spec[0] = Complex64::new(0.0, 0.0);
        }
        // Forward elimination, all wavenumbers at once (inner loop contiguous in k).
        for k in 0..nk {
            self.spec[k] *= self.inv_denom[k];
        }
        for j in 1..m {
            let a = self.lower[j];
            let (prev, cur) = self.spec.split_at_mut(j * nk);
            let prev = &prev[(j - 1) * nk..];
            let cur = &mut cur[..nk];
            let id = &self.inv_denom[j * nk..(j + 1) * nk];
            for k in 0..nk {
                cur[k] = (cur[k] - prev[k] * a) * id[k];
            }
        }
        // Back substitution.
        for j in (0..m.saturating_sub(1)).rev() {
            let (cur, next) = self.spec.split_at_mut((j + 1) * nk);
            let cur = &mut cur[j * nk..];
            let next = &next[..nk];
            let cp = &self.cprime[j * nk..(j + 1) * nk];
            for k in 0..nk {
                cur[k] -= next[k] * cp[k];
            }
        }
        if self.pin_k0 {
            let mean = (0..m).map(|j| self.spec[j * nk].re).sum::<f64>() / m as f64;
            for j in 0..m {
                self.spec[j * nk].re -= mean;
            }
        }
        inverse_rows(self.inv.as_ref(), nx, &mut self.spec, data, 1.0 / nx as f64);
    }
}
