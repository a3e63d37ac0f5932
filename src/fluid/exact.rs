//! Exact solutions of channel flow used to verify the solver.

use std::f64::consts::PI;

/// Plane Couette flow between walls moving at `u_bottom` and `u_top` in a channel of height `h`.
pub fn couette(y: f64, h: f64, u_bottom: f64, u_top: f64) -> f64 {
    u_bottom + (u_top - u_bottom) * y / h
}

/// Steady Poiseuille flow driven by pressure gradient `g` with viscosity `nu`.
pub fn poiseuille(y: f64, h: f64, g: f64, nu: f64) -> f64 {
    g * y * (h - y) / (2.0 * nu)
}

/// Channel flow from rest driven by `g(t) = a·sin(ω t + φ)` between fixed walls
/// (`u_t = g(t) + ν u_yy`, `u(0) = u(h) = 0`, `u(y, 0) = 0`). The constant-gradient start-up
/// flow is the case `ω = 0, φ = π/2`.
///
/// Sine series in y, each mode an exact linear ODE solution. The slowly converging
/// quasi-steady part `Σ c_n/λ_n sin` is summed in closed form (a parabola), so the remaining
/// series decays like n⁻⁵ and `terms` ≈ 2000 gives round-off accuracy.
#[allow(clippy::too_many_arguments)]
pub fn oscillatory_channel(
    y: f64,
    t: f64,
    h: f64,
    nu: f64,
    a: f64,
    omega: f64,
    phase: f64,
    terms: usize,
) -> f64 {
    let s = (omega * t + phase).sin();
    let c = (omega * t + phase).cos();
    let (s0, c0) = (phase.sin(), phase.cos());
    let mut u = a * s * y * (h - y) / (2.0 * nu);
    for m in 0..terms {
        let n = (2 * m + 1) as f64;
        let k = n * PI / h;
        let lambda = nu * k * k;
        let cn = 4.0 / (n * PI);
        let d = lambda * lambda + omega * omega;
        let b = -s * omega * omega / (lambda * d)
            - omega * c / d
            - (-lambda * t).exp() * (lambda * s0 - omega * c0) / d;
        u += a * cn * b * (k * y).sin();
    }
    u
}
