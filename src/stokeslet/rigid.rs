//! A rigid body of blobs in a linear background flow: the resistance problem
//! `M F = V + Ω ẑ×(X − c) − u_bg(X)`, `Σ F = 0`, `Σ (X − c)×F = 0`, solved densely for the
//! body's velocity `V` and rotation rate `Ω`. Its rate against orientation gives the body's
//! effective Jeffery aspect ratio, which the `stokeslet` scheme's stiff filament must follow.

use super::{Blob, matrix};
use nalgebra::{DMatrix, DVector};

/// Rotation rate Ω of a rigid, force- and torque-free body of blobs at `points` (flattened)
/// in the simple shear `u = (K·(y − y_c), 0)`, with `c` the points' centroid. The blobs
/// should not overlap much (spacing ≳ ε): `M` of a finely sampled Gaussian blob is nearly
/// singular (eigenvalues ~ exp(−(πε/2ds)²)), and this solve inverts it.
pub fn rotation_rate(blob: Blob, mu: f64, points: &[f64], shear: f64) -> f64 {
    let n = points.len() / 2;
    let (cx, cy) = centroid(points);
    let m = matrix(blob, mu, points);
    // unknowns: F (2n), V (2), Ω (1)
    let size = 2 * n + 3;
    let mut a = DMatrix::<f64>::zeros(size, size);
    let mut rhs = DVector::<f64>::zeros(size);
    a.view_mut((0, 0), (2 * n, 2 * n)).copy_from(&m);
    for i in 0..n {
        let (rx, ry) = (points[2 * i] - cx, points[2 * i + 1] - cy);
        // the body moves with u_bg + M F: M F − V − Ω ẑ×r = −u_bg
        a[(2 * i, 2 * n)] = -1.0;
        a[(2 * i + 1, 2 * n + 1)] = -1.0;
        a[(2 * i, 2 * n + 2)] = ry;
        a[(2 * i + 1, 2 * n + 2)] = -rx;
        rhs[2 * i] = -shear * ry;
        // Σ F = 0 and Σ r×F = 0 (the transposed rows keep the system symmetric)
        a[(2 * n, 2 * i)] = -1.0;
        a[(2 * n + 1, 2 * i + 1)] = -1.0;
        a[(2 * n + 2, 2 * i)] = ry;
        a[(2 * n + 2, 2 * i + 1)] = -rx;
    }
    let sol = a
        .lu()
        .solve(&rhs)
        .expect("rigid-body resistance matrix is singular");
    sol[2 * n + 2]
}

fn centroid(points: &[f64]) -> (f64, f64) {
    let n = (points.len() / 2) as f64;
    let sx: f64 = points.iter().step_by(2).sum();
    let sy: f64 = points.iter().skip(1).step_by(2).sum();
    (sx / n, sy / n)
}

/// Jeffery's 2D rate for an ellipse of aspect ratio `r` in shear `K`:
/// `dθ/dt = −K (r² sin²θ + cos²θ)/(r² + 1)`.
pub fn jeffery_rate(r: f64, shear: f64, theta: f64) -> f64 {
    let (s, c) = theta.sin_cos();
    -shear * (r * r * s * s + c * c) / (r * r + 1.0)
}

/// The aspect ratio whose Jeffery rates at θ = 0 and 90° have the ratio `rate_0 / rate_90`
/// (`= 1/r²`).
pub fn aspect_from_rates(rate_0: f64, rate_90: f64) -> f64 {
    (rate_90 / rate_0).sqrt()
}

/// A straight rod of `n` points spanning `length` at angle `theta`, centred at the origin.
pub fn rod(n: usize, length: f64, theta: f64) -> Vec<f64> {
    let ds = length / (n - 1) as f64;
    let (s, c) = theta.sin_cos();
    (0..n)
        .flat_map(|k| {
            let t = (k as f64 - 0.5 * (n - 1) as f64) * ds;
            [t * c, t * s]
        })
        .collect()
}
