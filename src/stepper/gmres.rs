//! Restarted GMRES with right preconditioning, for the implicit-force steppers' small
//! Lagrangian systems (a few hundred unknowns, each product one fluid solve).
//!
//! Right preconditioning keeps the residual that is tested the true one, `‖b − A x‖`.

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GmresOutcome {
    /// Operator applications used.
    pub iterations: usize,
    /// Final true residual ‖b − A x‖ over ‖b‖ (0 when b = 0).
    pub relative_residual: f64,
    pub converged: bool,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Solve `A x = b` to `‖b − A x‖ ≤ tol·‖b‖`, starting from `x` (overwritten with the answer).
/// `apply(v, out)` writes `A v`; `precondition(v, out)` writes `M⁻¹ v`. Restarts every
/// `restart` iterations and stops after `max_iter` operator applications.
///
/// Unless `b = 0`, the last call of `apply` is at the returned `x` (the true residual's
/// check), so a caller whose operator keeps intermediate results may reuse those of `A x`.
pub fn solve(
    mut apply: impl FnMut(&[f64], &mut [f64]),
    mut precondition: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    restart: usize,
    max_iter: usize,
) -> GmresOutcome {
    let n = b.len();
    let b_norm = norm(b);
    if b_norm == 0.0 {
        x.fill(0.0);
        return GmresOutcome {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        };
    }
    let m = restart.max(1);
    let mut iterations = 0;
    let mut r = vec![0.0; n];
    let mut w = vec![0.0; n];
    let mut z = vec![0.0; n];
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(m + 1);
    // Hessenberg columns, Givens rotations and the rotated residual vector.
    let mut h = vec![vec![0.0; m + 1]; m];
    let mut cs = vec![0.0; m];
    let mut sn = vec![0.0; m];
    let mut g = vec![0.0; m + 1];
    loop {
        apply(x, &mut w);
        for i in 0..n {
            r[i] = b[i] - w[i];
        }
        let beta = norm(&r);
        let rel = beta / b_norm;
        if rel <= tol || iterations >= max_iter {
            return GmresOutcome {
                iterations,
                relative_residual: rel,
                converged: rel <= tol,
            };
        }
        basis.clear();
        basis.push(r.iter().map(|v| v / beta).collect());
        g.fill(0.0);
        g[0] = beta;
        let mut k_done = 0;
        for k in 0..m {
            precondition(&basis[k], &mut z);
            apply(&z, &mut w);
            iterations += 1;
            // Modified Gram–Schmidt.
            for (i, q) in basis.iter().enumerate() {
                let hik = dot(&w, q);
                h[k][i] = hik;
                for (wj, qj) in w.iter_mut().zip(q) {
                    *wj -= hik * qj;
                }
            }
            let h_next = norm(&w);
            h[k][k + 1] = h_next;
            // Apply the earlier rotations to the new column, then make a new one.
            for i in 0..k {
                let (a, c) = (h[k][i], h[k][i + 1]);
                h[k][i] = cs[i] * a + sn[i] * c;
                h[k][i + 1] = -sn[i] * a + cs[i] * c;
            }
            let (a, c) = (h[k][k], h[k][k + 1]);
            let d = a.hypot(c);
            (cs[k], sn[k]) = if d == 0.0 { (1.0, 0.0) } else { (a / d, c / d) };
            h[k][k] = d;
            h[k][k + 1] = 0.0;
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            k_done = k + 1;
            let estimate = g[k + 1].abs() / b_norm;
            if estimate <= tol || iterations >= max_iter || h_next == 0.0 {
                break;
            }
            basis.push(w.iter().map(|v| v / h_next).collect());
        }
        // Back-substitute y from the triangular system and update x += M⁻¹ (V y).
        let mut y = vec![0.0; k_done];
        for i in (0..k_done).rev() {
            let mut s = g[i];
            for (j, yj) in y.iter().enumerate().skip(i + 1) {
                s -= h[j][i] * yj;
            }
            y[i] = s / h[i][i];
        }
        let mut v = vec![0.0; n];
        for (q, yj) in basis.iter().zip(&y) {
            for (vi, qi) in v.iter_mut().zip(q) {
                *vi += yj * qi;
            }
        }
        precondition(&v, &mut z);
        for (xi, zi) in x.iter_mut().zip(&z) {
            *xi += zi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The last product is at the answer, converged or not (the implicit stepper reuses it).
    #[test]
    fn the_last_product_is_at_the_returned_x() {
        let n = 30;
        for (tol, max_iter) in [(1e-10, 500), (1e-14, 3)] {
            let mut last = vec![f64::NAN; n];
            let apply = |v: &[f64], out: &mut [f64]| {
                last.copy_from_slice(v);
                for i in 0..n {
                    let next = if i + 1 < n { v[i + 1] } else { 0.0 };
                    out[i] = (2.0 + i as f64) * v[i] - next;
                }
            };
            let b: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64).cos()).collect();
            let mut x = vec![0.0; n];
            let out = solve(
                apply,
                |v, o| o.copy_from_slice(v),
                &b,
                &mut x,
                tol,
                5,
                max_iter,
            );
            assert_eq!(out.converged, max_iter == 500, "{out:?}");
            assert!(out.iterations > 0);
            let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&last), bits(&x));
        }
    }

    /// A nonsymmetric, poorly conditioned tridiagonal system is solved to the asked tolerance,
    /// and an exact preconditioner solves it in one iteration.
    #[test]
    fn solves_nonsymmetric_system_and_exact_preconditioner_takes_one_iteration() {
        let n = 60;
        let apply = |v: &[f64], out: &mut [f64]| {
            for i in 0..n {
                let left = if i > 0 { v[i - 1] } else { 0.0 };
                let right = if i + 1 < n { v[i + 1] } else { 0.0 };
                out[i] = (3.0 + i as f64) * v[i] - 1.5 * left - 0.5 * right;
            }
        };
        let x_true: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.37).sin()).collect();
        let mut b = vec![0.0; n];
        apply(&x_true, &mut b);
        let mut x = vec![0.0; n];
        let out = solve(
            apply,
            |v, o| o.copy_from_slice(v),
            &b,
            &mut x,
            1e-12,
            20,
            500,
        );
        assert!(out.converged, "{out:?}");
        assert!(out.iterations > 1);
        let err = x
            .iter()
            .zip(&x_true)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-10, "max error {err}");

        // Exact inverse as preconditioner via a dense solve.
        let mut dense = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut col = vec![0.0; n];
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            apply(&e, &mut col);
            for i in 0..n {
                dense[(i, j)] = col[i];
            }
        }
        let lu = dense.lu();
        let mut x2 = vec![0.0; n];
        let out2 = solve(
            apply,
            |v, o| {
                let s = lu.solve(&nalgebra::DVector::from_column_slice(v)).unwrap();
                o.copy_from_slice(s.as_slice());
            },
            &b,
            &mut x2,
            1e-12,
            20,
            500,
        );
        assert!(out2.converged && out2.iterations == 1, "{out2:?}");
    }
}
