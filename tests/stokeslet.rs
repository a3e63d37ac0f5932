//! The `stokeslet` scheme (issue 34): the Gaussian blob's closed-form Stokeslet against a
//! direct quadrature of the regularized Stokes equations, straightness and buckling of a
//! free filament, Jeffery rotation of a rigid rod and of a stiff filament, and agreement with
//! the IB `stokes` scheme on one case.

use ibsweep::observe::shape::{exterior_angle_mid, orientation};
use ibsweep::scene::{Built, Params, build, scene};
use ibsweep::stokeslet::Blob;
use ibsweep::stokeslet::rigid::{aspect_from_rates, jeffery_rate, rod, rotation_rate};
use std::f64::consts::PI;

fn built(name: &str, sets: &[&str]) -> Built {
    let mut p: Params = scene(name).unwrap().defaults;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    p.apply_text(&sets).unwrap();
    build(name, &p).unwrap()
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n from the Chebyshev guess).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / dp;
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// `u_i(x) − u_i(0)` for a unit force along `f` (μ = 1), from the Fourier solution of
/// `Δu − ∇p + f φ_ε = 0`, `∇·u = 0`: `û = φ̂(k)(I − k̂k̂) f / k²` with `φ̂ = exp(−k²ε²/4)`,
/// integrated in polar coordinates (trapezoid in the angle — periodic, so spectrally
/// accurate — and composite Gauss–Legendre in k up to kε = 14, where φ̂ < 1e-21).
fn fourier_difference(eps: f64, x: [f64; 2], f: [f64; 2], i: usize) -> f64 {
    let gl = gauss_legendre(16);
    let m = 512;
    let (panels, width) = (28, 0.5);
    let mut total = 0.0;
    for p in 0..panels {
        for &(node, w) in &gl {
            let t = width * (p as f64 + 0.5 * (node + 1.0));
            let k = t / eps;
            let mut inner = 0.0;
            for j in 0..m {
                let th = 2.0 * PI * j as f64 / m as f64;
                let kh = [th.cos(), th.sin()];
                let proj =
                    (if i == 0 { f[0] } else { f[1] }) - kh[i] * (kh[0] * f[0] + kh[1] * f[1]);
                inner += ((k * (kh[0] * x[0] + kh[1] * x[1])).cos() - 1.0) * proj;
            }
            inner *= 2.0 * PI / m as f64;
            // d²k/k² = dk dθ / k = dt dθ / t
            total += 0.5 * width * w * inner * (-0.25 * t * t).exp() / t;
        }
    }
    total / (4.0 * PI * PI)
}

/// The closed form (E₁ / Ein, `src/stokeslet/blob.rs`) against the quadrature at r/ε = 0.1,
/// 1 and 10, for the three independent parts: along the force, across it, and the
/// off-diagonal x x term. Relative error ≤ 1e-8.
#[test]
fn closed_form_stokeslet_matches_quadrature_of_the_regularized_equations() {
    let eps = 0.03;
    let blob = Blob { eps };
    let s0 = blob.tensor([0.0, 0.0]);
    for ratio in [0.1, 1.0, 10.0] {
        let r = ratio * eps;
        let cases = [
            ([r, 0.0], [1.0, 0.0], 0, 0, 0),
            ([r, 0.0], [0.0, 1.0], 1, 1, 1),
            ([r / 2f64.sqrt(), r / 2f64.sqrt()], [1.0, 0.0], 1, 1, 0),
        ];
        for (x, f, i, row, col) in cases {
            let want = fourier_difference(eps, x, f, i);
            let got = blob.tensor(x)[row][col] - s0[row][col];
            let rel = ((got - want) / want).abs();
            eprintln!("r/ε = {ratio}, S{row}{col}: {got:.15e} vs {want:.15e}, rel {rel:.1e}");
            assert!(
                rel < 1e-8,
                "r/ε = {ratio}, component {row}{col}: closed form {got:e}, quadrature {want:e}, \
                 rel. error {rel:e}"
            );
        }
    }
}
