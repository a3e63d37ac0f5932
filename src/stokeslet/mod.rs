//! The second method for creeping flow: regularized Stokeslets (Cortez 2001; Cortez, Fauci &
//! Medovikov 2005). Owns the closed-form Stokeslet of the 2D Gaussian blob ([`blob`]), the
//! dense free-space mobility of a set of points (this file) and the rigid-body resistance
//! solve used to read a body's effective Jeffery aspect ratio ([`rigid`]), and the channel's
//! Green's function (periodic in x, no-slip walls; [`channel`]). No grid: a point's
//! velocity is the background flow at it plus `Σ_j S_ε(X_i − X_j) F_j / μ` (or the channel's
//! `G(X_i, X_j)`). The time step that
//! uses it (scheme `stokeslet`) is [`crate::stepper::stokeslet`]; docs/stokeslet.md has the
//! derivation and the comparison with the IB `stokes` scheme.

pub mod blob;
pub mod channel;
pub mod rigid;

pub use blob::{Blob, EULER_GAMMA, e1, ein};

use nalgebra::DMatrix;

/// `out_i = (1/μ) Σ_j S_ε(X_i − X_j) F_j` (points and forces flattened `[x0, y0, x1, …]`).
pub fn velocities(blob: Blob, mu: f64, points: &[f64], forces: &[f64], out: &mut [f64]) {
    let n = points.len() / 2;
    assert_eq!(forces.len(), 2 * n, "one force per point");
    assert_eq!(out.len(), 2 * n, "one velocity per point");
    out.fill(0.0);
    // S(x) = S(−x): each pair's tensor serves both of its points
    for i in 0..n {
        for j in i..n {
            let s = blob.tensor([
                points[2 * i] - points[2 * j],
                points[2 * i + 1] - points[2 * j + 1],
            ]);
            let (fx, fy) = (forces[2 * j], forces[2 * j + 1]);
            out[2 * i] += s[0][0] * fx + s[0][1] * fy;
            out[2 * i + 1] += s[1][0] * fx + s[1][1] * fy;
            if j != i {
                let (gx, gy) = (forces[2 * i], forces[2 * i + 1]);
                out[2 * j] += s[0][0] * gx + s[0][1] * gy;
                out[2 * j + 1] += s[1][0] * gx + s[1][1] * gy;
            }
        }
    }
    out.iter_mut().for_each(|u| *u /= mu);
}

/// The dense `2N×2N` mobility `M` with `U = M F` (same layout as [`velocities`]); symmetric
/// because `S_ε(x) = S_ε(−x)` is a symmetric tensor.
pub fn matrix(blob: Blob, mu: f64, points: &[f64]) -> DMatrix<f64> {
    let n = points.len() / 2;
    let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        for j in i..n {
            let s = blob.tensor([
                points[2 * i] - points[2 * j],
                points[2 * i + 1] - points[2 * j + 1],
            ]);
            for a in 0..2 {
                for b in 0..2 {
                    m[(2 * i + a, 2 * j + b)] = s[a][b] / mu;
                    m[(2 * j + b, 2 * i + a)] = s[a][b] / mu;
                }
            }
        }
    }
    m
}
