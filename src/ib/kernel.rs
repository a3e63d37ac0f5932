//! The two 4-point discrete delta kernels φ(r) (r in grid units) and their per-point weights.
//!
//! Both kernels have support |r| < 2, so a point at fractional offset `f ∈ [0, 1]` past node
//! `b + 1` touches exactly the four nodes `b, b+1, b+2, b+3`, at distances
//! `1+f, f, f−1, f−2`. [`Kernel::weights`] evaluates those four values in closed form
//! (one `sqrt`, or one `sin`/`cos` pair), which is what spreading and interpolation use.
//!
//! Exactness (shown in the tests):
//! * Peskin4 (thesis eq. 3.8): Σφ = 1, Σ(r−j)φ = 0, Σφ² = 3/8, even/odd sums ½ — all exact.
//! * Cosine4 (thesis eq. 4.13): Σφ = 1, Σφ² = 3/8 and even/odd sums ½ are exact (the four
//!   weights are ¼(1−sin), ¼(1+cos), ¼(1+sin), ¼(1−cos) of πf/2), but the first moment is
//!   **not** zero: Σ(r−j)φ = f − ½ + (cos(πf/2) − sin(πf/2))/2, up to ≈ 0.0211 in magnitude
//!   (at f ≈ 0.2135 and 0.7865). Interpolating a linear field with it is therefore off by up
//!   to ≈ 0.021·h·|∇u| per direction; constants are reproduced exactly.

use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::str::FromStr;

use crate::error::ConfigError;

/// A 4-point discrete delta kernel in grid units.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// `φ(r) = ¼(1 + cos(πr/2))` for |r| ≤ 2 (thesis eq. 4.13, chapters 4–7).
    Cosine4,
    /// Peskin's standard 4-point kernel (thesis eq. 3.8, chapter 3).
    Peskin4,
}

/// Half-width of the support of both kernels, in grid spacings.
pub const SUPPORT_HALF_WIDTH: f64 = 2.0;

impl Kernel {
    /// φ(r), r measured in grid spacings.
    pub fn phi(self, r: f64) -> f64 {
        let a = r.abs();
        if a >= SUPPORT_HALF_WIDTH {
            return 0.0;
        }
        match self {
            Kernel::Cosine4 => 0.25 * (1.0 + (FRAC_PI_2 * a).cos()),
            Kernel::Peskin4 => {
                if a <= 1.0 {
                    (3.0 - 2.0 * a + (1.0 + 4.0 * a - 4.0 * a * a).sqrt()) / 8.0
                } else {
                    // max(0) guards round-off just below zero as a → 2.
                    (5.0 - 2.0 * a - (-7.0 + 12.0 * a - 4.0 * a * a).max(0.0).sqrt()) / 8.0
                }
            }
        }
    }

    /// The four weights `[φ(1+f), φ(f), φ(f−1), φ(f−2)]` for a fractional offset `f ∈ [0, 1]`.
    #[inline]
    pub fn weights(self, f: f64) -> [f64; 4] {
        match self {
            Kernel::Cosine4 => {
                let (s, c) = (FRAC_PI_2 * f).sin_cos();
                [
                    0.25 * (1.0 - s),
                    0.25 * (1.0 + c),
                    0.25 * (1.0 + s),
                    0.25 * (1.0 - c),
                ]
            }
            Kernel::Peskin4 => {
                // All four pieces of eq. 3.8 share this square root when written in f.
                let q = (1.0 + 4.0 * f - 4.0 * f * f).max(0.0).sqrt();
                let t = 2.0 * f;
                [
                    (3.0 - t - q) / 8.0,
                    (3.0 - t + q) / 8.0,
                    (1.0 + t + q) / 8.0,
                    (1.0 + t - q) / 8.0,
                ]
            }
        }
    }

    /// Short name, as accepted by `FromStr`.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Cosine4 => "cosine",
            Kernel::Peskin4 => "peskin",
        }
    }
}

impl fmt::Display for Kernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Kernel {
    type Err = ConfigError;

    /// Accepts "cosine"/"cosine4" and "peskin"/"peskin4", case-insensitively.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "cosine" | "cosine4" => Ok(Kernel::Cosine4),
            "peskin" | "peskin4" => Ok(Kernel::Peskin4),
            other => Err(ConfigError::invalid(
                "kernel",
                format!("unknown delta kernel `{other}`; expected `cosine` or `peskin`"),
            )),
        }
    }
}
