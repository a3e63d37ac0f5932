//! The discrete delta kernels φ(r) (r in grid units) and their per-point weights: the two
//! 4-point kernels of the thesis and a Gaussian of fixed physical width.
//!
//! The 4-point kernels have support |r| < 2, so a point at fractional offset `f ∈ [0, 1]` past node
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
//! * Gaussian (`kernel = "gaussian"`, width `kernel_sigma` σ in the scene's length units):
//!   `φ(r) ∝ exp(−r²/(2s²))`, `s = σ/h`, cut at |r| = 5s and normalised so Σφ = 1 to round-off.
//!   Why: a 4-point kernel's footprint is tied to h, and its lattice sums (Σφ(r−j)φ(r'−j),
//!   the pair mobility) depend on where a point sits in its cell by about a percent. A
//!   thick rod's Jeffery period moved 0.8–1.7 % with a sub-cell shift on every grid from
//!   ny = 24 to 72 (results/convergence/jeffery_placement.md). A Gaussian with s ≥ 1 has
//!   lattice sums
//!   that are placement-independent to `~exp(−π²s²)` (Poisson summation; ≈ 5e-5 at s = 1),
//!   and its smearing is a physical length that refining h resolves instead of shrinking —
//!   the force-coupling method's envelope (Maxey & Patel 2001), used here only as the
//!   regularisation of each IB point, without its dipoles. It costs about (10s)² nodes per
//!   point against 16 ([`Kernel::stencil_nodes`]).

use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::str::FromStr;

use crate::error::ConfigError;

/// A discrete delta kernel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kernel {
    /// `φ(r) = ¼(1 + cos(πr/2))` for |r| ≤ 2 (thesis eq. 4.13, chapters 4–7).
    Cosine4,
    /// Peskin's standard 4-point kernel (thesis eq. 3.8, chapter 3).
    Peskin4,
    /// A Gaussian of standard deviation `sigma` in physical length (not grid) units.
    Gaussian {
        /// σ, in the scene's length units.
        sigma: f64,
    },
}

/// Half-width of the support of the 4-point kernels, in grid spacings.
pub const SUPPORT_HALF_WIDTH: f64 = 2.0;

/// The Gaussian is cut at this many σ. Where it is cut, φ is exp(−12.5) ≈ 4e-6 of its peak,
/// so a node entering or leaving the stencil as a point moves changes the weights by about
/// that much (the pair coupling's placement dependence measured 1.3e-4 with a 4σ cut and
/// 3.9e-6 with this one, at σ = 1.25 h).
pub const GAUSSIAN_CUTOFF: f64 = 5.0;

/// Smallest σ/h the Gaussian accepts: below it the lattice sums stop being exact.
pub const GAUSSIAN_MIN_CELLS: f64 = 1.0;

/// Largest σ/h (its stencil is at most [`GAUSSIAN_MAX_NODES`] nodes per axis).
pub const GAUSSIAN_MAX_CELLS: f64 = 6.0;

/// Nodes per axis a Gaussian stencil may touch: `2·5·6 + 2`.
pub const GAUSSIAN_MAX_NODES: usize = 62;

impl Kernel {
    /// φ(r), r measured in grid spacings (4-point kernels; the Gaussian's φ depends on the
    /// grid, see [`gaussian_weights`]).
    pub fn phi(self, r: f64) -> f64 {
        if let Kernel::Gaussian { .. } = self {
            panic!("phi: the Gaussian's φ depends on σ/h");
        }
        let a = r.abs();
        if a >= SUPPORT_HALF_WIDTH {
            return 0.0;
        }
        match self {
            Kernel::Gaussian { .. } => unreachable!(),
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

    /// The four weights `[φ(1+f), φ(f), φ(f−1), φ(f−2)]` for a fractional offset `f ∈ [0, 1]`
    /// (4-point kernels only).
    #[inline]
    pub fn weights(self, f: f64) -> [f64; 4] {
        match self {
            Kernel::Gaussian { .. } => panic!("weights: the Gaussian has no 4-point form"),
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
            Kernel::Gaussian { .. } => "gaussian",
        }
    }
}

impl Kernel {
    /// The length over which the kernel smears a point on `grid`: the larger grid spacing for
    /// the 4-point kernels (their support is 4 of them), σ for the Gaussian. Lengths the model
    /// states "in kernel widths" (the spacing filter's cutoff) use it, so with the Gaussian
    /// they stay fixed as the grid is refined.
    pub fn width(self, grid: &crate::grid::Grid) -> f64 {
        match self {
            Kernel::Gaussian { sigma } => sigma,
            _ => grid.hx.max(grid.hy),
        }
    }

    /// How far a point's kernel reaches on `grid`: 2 grid spacings for the 4-point kernels,
    /// the 5σ cut for the Gaussian. Two points closer than this share interpolated velocity,
    /// so a force pair between them mostly cancels (the contact range must exceed it).
    pub fn reach(self, grid: &crate::grid::Grid) -> f64 {
        match self {
            Kernel::Gaussian { sigma } => GAUSSIAN_CUTOFF * sigma,
            _ => SUPPORT_HALF_WIDTH * grid.hx.max(grid.hy),
        }
    }

    /// Grid nodes one point's stencil touches on `grid` (a 2D count): 16 for the 4-point
    /// kernels, about (2·5σ/hx)·(2·5σ/hy) for the Gaussian. Spreading and interpolation cost
    /// in proportion to it, so the cost model scales their term by it.
    pub fn stencil_nodes(self, grid: &crate::grid::Grid) -> f64 {
        match self {
            Kernel::Gaussian { sigma } => {
                let span = 2.0 * GAUSSIAN_CUTOFF * sigma;
                (span / grid.hx).max(1.0) * (span / grid.hy).max(1.0)
            }
            _ => 16.0,
        }
    }

    /// Whether this is the Gaussian, whose width σ is physical (it and the points it smears
    /// stay when the grid is refined) rather than a number of cells.
    pub fn is_gaussian(self) -> bool {
        matches!(self, Kernel::Gaussian { .. })
    }

    /// Whether a scene's `kernel` value names the Gaussian (unknown names are not; the scene
    /// build reports them).
    pub fn names_gaussian(name: &str) -> bool {
        name.parse::<Kernel>().is_ok_and(Kernel::is_gaussian)
    }

    /// The Gaussian with width `sigma` (other kernels unchanged).
    pub fn with_sigma(self, sigma: f64) -> Kernel {
        match self {
            Kernel::Gaussian { .. } => Kernel::Gaussian { sigma },
            k => k,
        }
    }
}

/// The Gaussian's nodes along one axis for a point at `r` grid units (relative to node 0 of
/// its staggered family), with `s = σ/h`: writes the normalised weights of nodes
/// `first, first + 1, …` into `w` and returns `(first, count)`.
#[inline]
pub fn gaussian_weights(r: f64, s: f64, w: &mut [f64; GAUSSIAN_MAX_NODES]) -> (i64, usize) {
    let reach = GAUSSIAN_CUTOFF * s;
    let first = (r - reach).ceil() as i64;
    let last = (r + reach).floor() as i64;
    // scenes refuse σ/h outside [1, 6] (scene::build); a kernel built by hand must not be
    // silently cut short or emptied
    assert!(
        s > 0.0 && last - first < GAUSSIAN_MAX_NODES as i64,
        "Gaussian kernel with σ/h = {s}: outside (0, {GAUSSIAN_MAX_CELLS}]"
    );
    let count = (last - first + 1) as usize;
    let inv = 0.5 / (s * s);
    let mut sum = 0.0;
    for (k, wk) in w.iter_mut().take(count).enumerate() {
        let d = r - (first + k as i64) as f64;
        *wk = (-d * d * inv).exp();
        sum += *wk;
    }
    for wk in w.iter_mut().take(count) {
        *wk /= sum;
    }
    (first, count)
}

impl fmt::Display for Kernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Kernel {
    type Err = ConfigError;

    /// Accepts "cosine"/"cosine4", "peskin"/"peskin4" and "gaussian", case-insensitively; a
    /// Gaussian parsed here has σ = 0 until its width is set ([`Kernel::with_sigma`]).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "cosine" | "cosine4" => Ok(Kernel::Cosine4),
            "peskin" | "peskin4" => Ok(Kernel::Peskin4),
            "gaussian" => Ok(Kernel::Gaussian { sigma: 0.0 }),
            other => Err(ConfigError::invalid(
                "kernel",
                format!(
                    "unknown delta kernel `{other}`; expected `cosine`, `peskin` or `gaussian`"
                ),
            )),
        }
    }
}

/// Euler–Mascheroni constant γ.
pub const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

#[cfg(test)]
/// Hasimoto's (1959) constant for a square array of cylinders of radius a, period L:
/// `4πμU/F = −½ ln c − 0.738 + c + O(c²)`, c = πa²/L².
const HASIMOTO_SQUARE: f64 = 0.738;

/// The Gaussian's hydrodynamic radius in units of σ, `2·e^{−γ/2}` ≈ 1.4986.
///
/// Derivation: spreading with a Gaussian of width σ and interpolating with it again makes the
/// point a Gaussian blob of variance 2σ² (the convolution of the two), whose 2D Stokes
/// self-mobility is `(1/2μ)∫ e^{−σ²k²} d²k/((2π)² k²)`. A rigid cylinder of radius a moves
/// with the Stokeslet's velocity averaged over its surface, `(1/2μ)∫ J0(ka) d²k/((2π)² k²)`.
/// Both diverge alike at small k (the 2D Stokes paradox); equal mobility means
/// `∫₀^∞ (e^{−σ²k²} − J0(ka)) dk/k = 0`, and with `∫₀^∞ (e^{−pk²} − 1_{k<1}) dk/k =
/// −(γ + ln p)/2` and `∫₀^∞ (J0(ka) − 1_{k<1}) dk/k = ln(2/a) − γ`, `a = 2e^{−γ/2}σ`.
pub fn gaussian_radius_in_sigma() -> f64 {
    2.0 * (-0.5 * EULER_GAMMA).exp()
}

/// Peskin's 4-point kernel's hydrodynamic radius in grid spacings, measured with
/// [`lattice_radius`] (placement-averaged mobility on 64², 128² and 256² periodic MAC
/// lattices: 1.0429, 1.0428, 1.0428). This is the 2D (cylinder) value; Bringley & Peskin's
/// (2008) ≈ 1.255h is the radius of the equivalent sphere in 3D. The unit test recomputes it.
pub const PESKIN4_RADIUS_CELLS: f64 = 1.043;

/// The cosine 4-point kernel's, measured the same way (1.0423 on 128²).
pub const COSINE4_RADIUS_CELLS: f64 = 1.042;

impl Kernel {
    /// The hydrodynamic radius `a` of an IB point spread and interpolated with this kernel, in
    /// length units, on a grid of spacing `h`: the radius of the rigid cylinder with the same
    /// 2D self-mobility (the Gaussian: [`gaussian_radius_in_sigma`]·σ, whatever h; the 4-point
    /// kernels: the measured constant × h). A filament of such points is a rod of thickness
    /// 2a; contact ranges are measured in it (`body::contact`).
    pub fn hydrodynamic_radius(self, h: f64) -> f64 {
        match self {
            Kernel::Gaussian { sigma } => gaussian_radius_in_sigma() * sigma,
            Kernel::Peskin4 => PESKIN4_RADIUS_CELLS * h,
            Kernel::Cosine4 => COSINE4_RADIUS_CELLS * h,
        }
    }
}

#[cfg(test)]
/// The nodes (index, weight) along one axis of a point at `r` grid units; `s = σ/h` for the
/// Gaussian.
fn axis_weights(kernel: Kernel, s: f64, r: f64) -> Vec<(i64, f64)> {
    match kernel {
        Kernel::Gaussian { .. } => {
            let mut w = [0.0; GAUSSIAN_MAX_NODES];
            let (first, count) = gaussian_weights(r, s, &mut w);
            (0..count).map(|k| (first + k as i64, w[k])).collect()
        }
        _ => {
            let b = r.floor();
            let w = kernel.weights(r - b);
            (0..4).map(|k| (b as i64 - 1 + k as i64, w[k])).collect()
        }
    }
}

#[cfg(test)]
/// |Σ_j w_j e^{−i k (j + shift)}|² of one axis.
fn axis_power(w: &[(i64, f64)], k: f64, shift: f64) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for &(j, wj) in w {
        let x = k * (j as f64 + shift);
        re += wj * x.cos();
        im -= wj * x.sin();
    }
    re * re + im * im
}

#[cfg(test)]
/// Measured hydrodynamic radius (in grid spacings) of a point spread and interpolated with
/// `kernel` (`s = σ/h` for the Gaussian) on a doubly periodic `n × n` MAC lattice with the
/// discrete Stokes operator (the scheme's staggered differences): the x-mobility, the
/// k = 0 mode left out and averaged over 4 × 4 placements in the cell, is matched to
/// Hasimoto's square array of cylinders. This is Bringley & Peskin's (2008) construction.
pub fn lattice_radius(kernel: Kernel, s: f64, n: usize) -> f64 {
    let nf = n as f64;
    let ks: Vec<f64> = (0..n)
        .map(|m| 2.0 * std::f64::consts::PI * m as f64 / nf)
        .collect();
    let mut mobility = 0.0;
    let offsets = [0.0, 0.25, 0.5, 0.75];
    for &ox in &offsets {
        for &oy in &offsets {
            // u lives at (i, j + ½): its x nodes are integers, its y nodes half-integers
            let (x, y) = (0.5 * nf + ox, 0.5 * nf + oy);
            let wx = axis_weights(kernel, s, x);
            let wy = axis_weights(kernel, s, y - 0.5);
            let px: Vec<f64> = ks.iter().map(|&k| axis_power(&wx, k, 0.0)).collect();
            let py: Vec<f64> = ks.iter().map(|&k| axis_power(&wy, k, 0.5)).collect();
            let mut u = 0.0;
            for (a, &kx) in ks.iter().enumerate() {
                let gx2 = (2.0 * (0.5 * kx).sin()).powi(2);
                for (b, &ky) in ks.iter().enumerate() {
                    if a == 0 && b == 0 {
                        continue;
                    }
                    let gy2 = (2.0 * (0.5 * ky).sin()).powi(2);
                    let lambda = gx2 + gy2;
                    u += px[a] * py[b] * (1.0 - gx2 / lambda) / lambda;
                }
            }
            mobility += u / (nf * nf);
        }
    }
    mobility /= (offsets.len() * offsets.len()) as f64;
    // 4πM = −½ ln c − 0.738 + c, c = πa²/n²: solve for c by fixed point (c ≪ 1)
    let lhs = 4.0 * std::f64::consts::PI * mobility + HASIMOTO_SQUARE;
    let mut c = 0.0;
    for _ in 0..50 {
        c = (-2.0 * (lhs - c)).exp();
    }
    nf * (c / std::f64::consts::PI).sqrt()
}

#[cfg(test)]
mod radius_tests {
    use super::*;

    /// The lattice measurement reproduces the Gaussian's closed form to 1 % at σ = 2h (the
    /// discrete operator makes it 0.75 % smaller there, 3 % at σ = h), and the 4-point
    /// constants the model uses are the measured ones.
    #[test]
    fn hydrodynamic_radii_match_the_lattice_measurement() {
        assert!((gaussian_radius_in_sigma() - 1.4986).abs() < 1e-4);
        let g = lattice_radius(Kernel::Gaussian { sigma: 2.0 }, 2.0, 128) / 2.0;
        assert!(
            (g / gaussian_radius_in_sigma() - 1.0).abs() < 0.01,
            "Gaussian on the lattice: {g}σ"
        );
        let p = lattice_radius(Kernel::Peskin4, 0.0, 128);
        assert!((p - PESKIN4_RADIUS_CELLS).abs() < 0.005, "Peskin: {p}h");
        let c = lattice_radius(Kernel::Cosine4, 0.0, 128);
        assert!((c - COSINE4_RADIUS_CELLS).abs() < 0.005, "cosine: {c}h");
        // the model's radius: σ-based for the Gaussian (h-independent), h-based otherwise
        let k = Kernel::Gaussian { sigma: 1.0 / 128.0 };
        assert_eq!(
            k.hydrodynamic_radius(1.0 / 128.0),
            k.hydrodynamic_radius(1.0 / 256.0)
        );
        assert_eq!(
            Kernel::Peskin4.hydrodynamic_radius(0.5),
            0.5 * PESKIN4_RADIUS_CELLS
        );
    }
}
