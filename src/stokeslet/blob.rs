//! The regularized Stokeslet of the 2D Gaussian blob `φ_ε(r) = exp(−r²/ε²)/(πε²)` in closed
//! form (docs/stokeslet.md derives it). For a force `f` spread by `φ_ε` about the origin, the
//! free-space Stokes flow `μΔu − ∇p + f φ_ε = 0`, `∇·u = 0` is
//!
//! ```text
//! μ u(x) = A(r) f + B(r) (f·x) x,        z = r²/ε²,
//! A(r) = −(1/4π) [ ln ε − γ/2 + ½ Ein(z) + ½ − ½ (1 − e^{−z})/z ]
//! B(r) =  (1/4π ε²) (z − 1 + e^{−z}) / z²
//! ```
//!
//! with `Ein(z) = ∫₀^z (1 − e^{−t})/t dt = E₁(z) + γ + ln z` (E₁ the exponential integral).
//! Far from the blob `A → −(ln r + ½)/4π`, `B → 1/(4π r²)`: the singular 2D Stokeslet. At
//! `r = 0` both are finite. The additive constant of `A` (the 2D Stokes paradox) is fixed by
//! this form; it multiplies the net force, which is zero on a free filament.

use std::f64::consts::PI;

/// Beyond this z = r²/ε² the exponentially small terms are dropped ([`Blob::coefficients`]).
pub const FAR_Z: f64 = 44.0;

pub use crate::ib::EULER_GAMMA;

/// `Ein(z) = ∫₀^z (1 − e^{−t})/t dt` for `z ≥ 0`: its power series where it converges
/// with little cancellation (z ≤ 6: the largest term is ≈ 9 against a sum ≥ 2.4, so at
/// most one digit is lost), `E₁(z) + γ + ln z` beyond.
pub fn ein(z: f64) -> f64 {
    if z <= 6.0 {
        // Σ_{k≥1} (−1)^{k+1} z^k / (k·k!)
        let mut term = 1.0; // (−1)^{k+1} z^k / k!
        let mut sum = 0.0;
        for k in 1..60 {
            term *= if k == 1 { z } else { -z / k as f64 };
            let add = term / k as f64;
            sum += add;
            if add.abs() < 1e-18 * sum.abs() {
                break;
            }
        }
        sum
    } else {
        e1(z) + EULER_GAMMA + z.ln()
    }
}

/// The exponential integral `E₁(z) = ∫_z^∞ e^{−t}/t dt` for `z > 0`: series below 1, the
/// continued fraction (modified Lentz, as in Numerical Recipes' `expint`) above.
pub fn e1(z: f64) -> f64 {
    assert!(z > 0.0, "E1 needs z > 0, got {z}");
    if z <= 1.0 {
        return ein(z) - EULER_GAMMA - z.ln();
    }
    let tiny = 1e-300;
    let mut b = z + 1.0;
    let mut c = 1.0 / tiny;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..500 {
        let an = -((i * i) as f64);
        b += 2.0;
        d = 1.0 / (an * d + b);
        c = b + an / c;
        let del = c * d;
        h *= del;
        if (del - 1.0).abs() < 1e-17 {
            break;
        }
    }
    h * (-z).exp()
}

/// `(1 − e^{−z})/z`, accurate at small z.
fn one_minus_exp_over(z: f64) -> f64 {
    if z < 1e-300 { 1.0 } else { -(-z).exp_m1() / z }
}

/// `(z − 1 + e^{−z})/z²`: its series below 0.5 (the closed form cancels there).
fn second_difference(z: f64) -> f64 {
    if z < 0.5 {
        // Σ_{k≥0} (−z)^k / (k+2)!
        let mut term = 0.5;
        let mut sum = 0.5;
        for k in 1..30 {
            term *= -z / (k + 2) as f64;
            sum += term;
            if term.abs() < 1e-18 {
                break;
            }
        }
        sum
    } else {
        (z - 1.0 + (-z).exp()) / (z * z)
    }
}

/// A Gaussian blob of width ε (`φ_ε = exp(−r²/ε²)/(πε²)`, variance ε²/2 per axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blob {
    pub eps: f64,
}

impl Blob {
    /// The blob the IB `stokes` scheme converges to with the Gaussian kernel of width σ as
    /// h → 0: spreading and interpolating each convolve with a Gaussian of variance σ², so
    /// the pair coupling is a Gaussian of variance 2σ² per axis, i.e. ε = 2σ.
    pub fn from_kernel_sigma(sigma: f64) -> Blob {
        Blob { eps: 2.0 * sigma }
    }

    /// `A(r)` and `B(r)` of the module docs (without the 1/μ).
    pub fn coefficients(self, r2: f64) -> (f64, f64) {
        let e2 = self.eps * self.eps;
        let z = r2 / e2;
        if z > FAR_Z {
            // e^{−z} and E₁(z) < e^{−z}/z are below 1e-19 of the other terms here
            let a = -(0.5 * r2.ln() + 0.5 - 0.5 / z) / (4.0 * PI);
            return (a, (z - 1.0) / (z * z * 4.0 * PI * e2));
        }
        let a = -(self.eps.ln() - 0.5 * EULER_GAMMA + 0.5 * ein(z) + 0.5
            - 0.5 * one_minus_exp_over(z))
            / (4.0 * PI);
        let b = second_difference(z) / (4.0 * PI * e2);
        (a, b)
    }

    /// The 2×2 tensor `μ·S(x)`: velocity at `x` (relative to the blob's centre) per unit force.
    pub fn tensor(self, x: [f64; 2]) -> [[f64; 2]; 2] {
        let (a, b) = self.coefficients(x[0] * x[0] + x[1] * x[1]);
        [
            [a + b * x[0] * x[0], b * x[0] * x[1]],
            [b * x[0] * x[1], a + b * x[1] * x[1]],
        ]
    }

    /// The blob's 2D hydrodynamic radius: the radius of the rigid cylinder whose velocity
    /// under a force equals the blob's self-mobility `A(0)/μ`, both in the gauge where the
    /// far field is the singular Stokeslet. A cylinder of radius a moves at
    /// `f (½ − ln a)/(4πμ)` in the gauge `(−ln r I + x x/r²)/(4πμ)`, in which the blob's
    /// self-mobility is `(½ − ln ε + γ/2)/(4πμ)`; so `a = ε e^{−γ/2} ≈ 0.7493 ε`
    /// (= 1.4986 σ for the IB Gaussian of width σ).
    pub fn hydrodynamic_radius(self) -> f64 {
        self.eps * (-0.5 * EULER_GAMMA).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The radius read off the closed form's self-mobility (in this gauge the far field is
    /// `−(ln r + ½)/(4π)`, where a cylinder of radius a moves at `−ln a/(4π)`), against the
    /// radius `ib::Kernel` derives independently from the Fourier integral of the blob.
    #[test]
    fn radius_from_self_mobility_matches_the_kernels() {
        for sigma in [1.0 / 256.0, 1.0 / 128.0, 1.0 / 32.0] {
            let blob = Blob::from_kernel_sigma(sigma);
            let (a0, _) = blob.coefficients(0.0);
            let from_mobility = (-4.0 * PI * a0).exp();
            let kernel = crate::ib::Kernel::Gaussian { sigma }.hydrodynamic_radius(1.0);
            assert!(
                (from_mobility / kernel - 1.0).abs() < 1e-12,
                "{from_mobility} {kernel}"
            );
            assert!((blob.hydrodynamic_radius() / kernel - 1.0).abs() < 1e-12);
        }
    }

    /// Tabulated E₁ (Abramowitz & Stegun Table 5.1; DLMF): 0.1, 1, 2, 10.
    #[test]
    fn e1_matches_tables() {
        let table = [
            (0.1, 1.822_923_958_419_390_7),
            (1.0, 0.219_383_934_395_520_27),
            (2.0, 0.048_900_510_708_061_12),
            (10.0, 4.156_968_929_685_324e-6),
        ];
        for (z, want) in table {
            let got = e1(z);
            assert!(
                ((got - want) / want).abs() < 1e-13,
                "E1({z}) = {got:e}, want {want:e}"
            );
        }
        // Both branches of Ein agree where they meet.
        let (lo, hi) = (ein(6.0), e1(6.0) + EULER_GAMMA + 6f64.ln());
        assert!((lo - hi).abs() < 1e-14, "{lo} vs {hi}");
    }

    /// Far from the blob the tensor is the singular Stokeslet (−(ln r + ½) I + x̂x̂)/4π with
    /// its algebraic blob corrections (`+ε²/2r²` in A, `−ε²/r²` in r²B; the exponential
    /// ones are e^{−2500} here), and the far branch joins the near one at [`FAR_Z`].
    #[test]
    fn far_field_is_the_singular_stokeslet() {
        let blob = Blob { eps: 0.01 };
        let x = [0.3, -0.4];
        let r2: f64 = 0.25;
        let s = blob.tensor(x);
        let q = blob.eps * blob.eps / r2;
        let a = -(0.5 * r2.ln() + 0.5 - 0.5 * q) / (4.0 * PI);
        let b = (1.0 - q) / r2 / (4.0 * PI);
        let (lo, hi) = (
            blob.coefficients(FAR_Z * (1.0 - 1e-12) * 1e-4),
            blob.coefficients(FAR_Z * (1.0 + 1e-12) * 1e-4),
        );
        assert!(
            (lo.0 - hi.0).abs() < 1e-11 && (lo.1 - hi.1).abs() < 1e-11 * hi.1,
            "{lo:?} vs {hi:?}"
        );
        let want = [
            [a + b * x[0] * x[0], b * x[0] * x[1]],
            [b * x[0] * x[1], a + b * x[1] * x[1]],
        ];
        for i in 0..2 {
            for j in 0..2 {
                assert!((s[i][j] - want[i][j]).abs() < 1e-14, "{s:?} vs {want:?}");
            }
        }
    }
}
