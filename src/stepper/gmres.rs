//! Restarted GMRES with right preconditioning, for the implicit-force steppers' small
//! Lagrangian systems (a few hundred unknowns, each product one fluid solve).
//!
//! Right preconditioning makes the residual GMRES minimises the true one, `‖b − A x‖`. The
//! preconditioned directions `M⁻¹ vₖ` are kept (as in flexible GMRES), so the update needs no
//! further preconditioner application, and a cycle whose residual estimate meets the
//! tolerance returns without one more product to check it: the caller gets the answer as a
//! combination of the products' arguments ([`GmresOutcome::combination`]).

/// How a solve ended.
#[derive(Clone, Debug, PartialEq)]
pub struct GmresOutcome {
    /// Operator applications used, besides each cycle's residual at its start.
    pub iterations: usize,
    /// Final residual ‖b − A x‖ over ‖b‖ (0 when b = 0): GMRES's estimate when the last cycle
    /// met the tolerance (the true residual to round-off), else the true residual.
    pub relative_residual: f64,
    pub converged: bool,
    /// The returned `x` as `Σⱼ cⱼ aⱼ` over the arguments `aⱼ` of the last
    /// `combination.len()` calls of `apply`, oldest first, and computed in that order (so
    /// `A x = Σⱼ cⱼ A aⱼ` to round-off, for a caller whose products are worth keeping).
    /// Empty when `b = 0` (`x = 0`, no call).
    pub combination: Vec<f64>,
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
/// A cycle ends when GMRES's residual estimate meets `tol`. It is the true residual in exact
/// arithmetic; in floating point the two differ by about ε·κ(A M⁻¹)·‖A‖‖x‖/‖b‖ (modified
/// Gram–Schmidt, at most `restart` directions), far below the implicit steppers' 1e-6. A cycle
/// that ends short of `tol`, or whose answer is not finite, is followed by the true residual.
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
            combination: Vec::new(),
        };
    }
    let m = restart.max(1);
    let mut iterations = 0;
    let mut r = vec![0.0; n];
    let mut w = vec![0.0; n];
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(m + 1);
    // The preconditioned directions M⁻¹ vₖ of the cycle (kept between cycles for their storage).
    let mut directions: Vec<Vec<f64>> = Vec::with_capacity(m);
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
                combination: vec![1.0],
            };
        }
        basis.clear();
        basis.push(r.iter().map(|v| v / beta).collect());
        g.fill(0.0);
        g[0] = beta;
        let mut k_done = 0;
        let mut estimate = rel;
        for k in 0..m {
            if directions.len() == k {
                directions.push(vec![0.0; n]);
            }
            precondition(&basis[k], &mut directions[k]);
            apply(&directions[k], &mut w);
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
            estimate = g[k + 1].abs() / b_norm;
            if estimate <= tol || iterations >= max_iter || h_next == 0.0 {
                break;
            }
            basis.push(w.iter().map(|v| v / h_next).collect());
        }
        // Back-substitute y from the triangular system and update x += Σ yₖ M⁻¹ vₖ.
        let mut y = vec![0.0; k_done];
        for i in (0..k_done).rev() {
            let mut s = g[i];
            for (j, yj) in y.iter().enumerate().skip(i + 1) {
                s -= h[j][i] * yj;
            }
            y[i] = s / h[i][i];
        }
        for (d, yj) in directions.iter().zip(&y) {
            for (xi, di) in x.iter_mut().zip(d) {
                *xi += yj * di;
            }
        }
        // A singular Hessenberg (h_kk = h_k+1,k = 0) has estimate 0 and a non-finite y: the
        // true residual below then reports it.
        if estimate <= tol && y.iter().all(|v| v.is_finite()) {
            let mut combination = Vec::with_capacity(k_done + 1);
            combination.push(1.0);
            combination.extend_from_slice(&y);
            return GmresOutcome {
                iterations,
                relative_residual: estimate,
                converged: true,
                combination,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The answer is the reported combination of the last products' arguments, bitwise (the
    /// implicit stepper combines their fluid responses the same way); a converged answer's
    /// true residual meets the tolerance although no product checked it; a cycle that falls
    /// short is followed by the true residual at its answer.
    #[test]
    fn the_answer_is_the_reported_combination_of_the_products() {
        let n = 30;
        let restart = 5;
        let matrix = |v: &[f64], out: &mut [f64]| {
            for i in 0..n {
                let next = if i + 1 < n { v[i + 1] } else { 0.0 };
                out[i] = (2.0 + i as f64) * v[i] - next;
            }
        };
        let b: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64).cos()).collect();
        for (tol, max_iter) in [(1e-10, 500), (1e-14, 3)] {
            let mut args: Vec<Vec<f64>> = Vec::new();
            let apply = |v: &[f64], out: &mut [f64]| {
                args.push(v.to_vec());
                matrix(v, out);
            };
            let mut x = vec![0.0; n];
            // a weak diagonal preconditioner: restarts still happen, and M⁻¹ vₖ is not vₖ
            let precondition = |v: &[f64], o: &mut [f64]| {
                for (i, (oi, vi)) in o.iter_mut().zip(v).enumerate() {
                    *oi = vi / (1.0 + 0.1 * i as f64);
                }
            };
            let out = solve(apply, precondition, &b, &mut x, tol, restart, max_iter);
            let converged = max_iter == 500;
            assert_eq!(out.converged, converged, "{out:?}");
            let c = &out.combination;
            let last = &args[args.len() - c.len()..];
            let mut sum = vec![0.0; n];
            for (cj, a) in c.iter().zip(last) {
                for (s, ai) in sum.iter_mut().zip(a) {
                    *s += cj * ai;
                }
            }
            let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&sum), bits(&x));
            let mut ax = vec![0.0; n];
            matrix(&x, &mut ax);
            let r: f64 = ax
                .iter()
                .zip(&b)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            let rel = r / norm(&b);
            if converged {
                // one residual per cycle and no check after the last
                assert!(out.iterations > restart, "{out:?}");
                let cycles = out.iterations.div_ceil(restart);
                assert_eq!(args.len(), out.iterations + cycles);
                assert!(c.len() > 1);
                assert!(rel <= 2.0 * tol, "true residual {rel:e}");
                assert!((out.relative_residual - rel).abs() <= 1e-3 * tol + 1e-15);
            } else {
                assert_eq!(c, &vec![1.0]);
                assert_eq!(out.relative_residual, rel);
            }
        }
    }

    /// An operator that annihilates everything makes the Hessenberg singular (estimate 0, `y`
    /// infinite): the answer is not reported converged.
    #[test]
    fn a_singular_operator_is_not_reported_converged() {
        let b = [1.0, -2.0, 0.5];
        let mut x = [0.0; 3];
        let out = solve(
            |_, o: &mut [f64]| o.fill(0.0),
            |v, o| o.copy_from_slice(v),
            &b,
            &mut x,
            1e-6,
            5,
            20,
        );
        assert!(!out.converged, "{out:?}");
        assert_eq!(out.combination, vec![1.0]);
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
