//! Rigid walls inside the channel as target points held by penalty springs (thesis eq. 3.5):
//! straight walls and the wavy crest–crest / crest–trough pairs of chapter 3.
//!
//! Eq. 3.5 gives `F = S(X_e − X)` as a force *density* (eq. 3.6 then multiplies by Δs when
//! spreading), so the force on target point k is `S·Δs_k·(X_e,k − X_k)` with `Δs_k` the arc
//! length the point stands for, and the energy is `½S Σ_k Δs_k |X_k − X_e,k|²`. S is thus a
//! stiffness per unit wall length, independent of how many points the wall has. (Read as a
//! per-point spring, S = 10⁴ with 501 points would be 125× stiffer, and the thesis's explicit
//! dt = 10⁻³ at Re up to 20 would then be far past the penalty-spring stability limit.)
//!
//! **Zig-zag filter** ([`TargetWall::with_filter`], scene parameter `wall_filter`). The points
//! move with the interpolated fluid velocity, and on a sloped wall consecutive points sit at
//! different sub-grid offsets, so the interpolation error of the near-wall velocity differs
//! from point to point. That forces displacement modes of wavelength below about 4h along the
//! wall, which the 4-point kernel spreads to little or nothing: almost no restoring force reaches
//! the fluid, so the modes integrate the error and grow for the whole run (max u −3 % from t = 5
//! to 30 at 501 points), until neighbours pass each other and the wall leaks. (A straight wall
//! has every point at the same y offset and sees a flow uniform in x, so every point gets the
//! same error and nothing point-to-point is forced.)
//! The filter removes, after each step, the Fourier modes of the displacement `X − X_e` along
//! the wall whose x-wavelength is shorter than a cut-off (in grid spacings): the points then
//! move with only the part of the velocity the kernel resolves. The force balance lives in the
//! long modes (the mean offset and the wall-scale pattern) and is untouched. A cut-off of 4h
//! (the scene default) holds max u to ≤ 0.04 % over t = 5–30; 2.5h still lets the 2.5–4h band
//! grow (results/VALIDATION.md, Steadiness). Cost: one complex FFT pair per wall per step, ≈ 4 %
//! of a step at the defaults. `wall_filter = 0` gives the thesis's unfiltered walls.

use std::cell::RefCell;
use std::f64::consts::TAU;
use std::str::FromStr;

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

use crate::error::ConfigError;
use crate::grid::Grid;
use crate::ib::Kernel;

use super::{check_point_count, check_points_in_channel, check_spacing, check_stiffness};

/// The thesis's wall stiffness S (chapter 3).
pub const WALL_STIFFNESS: f64 = 1e4;

/// Relative phase of the two wavy walls (thesis ch. 3, Figure 3.1 after Gong et al. 2011a).
///
/// The thesis text (§3.2) defines CC as "crest and crest of the two wavy walls lying on the
/// same unit length section" and CT as "crest and trough facing each other"; it reports
/// "narrow contracting sections" only for CT (Fig. 3.7) and a shifted centreline velocity
/// only for CC (Fig. 3.8 vs 3.9). So CC is the in-phase (serpentine, constant-gap) pair and CT
/// the mirror-image (converging–diverging) pair. The formulas themselves are in Figure 3.1,
/// which the text copy lacks; the sign of the sine (bottom wall rising first) is our choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WavyConfig {
    /// `y_b = y_bottom + A sin(2πx/WL)`, `y_t = y_top + A sin(2πx/WL)` (in phase).
    CrestCrest,
    /// `y_b = y_bottom + A sin(2πx/WL)`, `y_t = y_top − A sin(2πx/WL)` (mirror images).
    CrestTrough,
}

impl FromStr for WavyConfig {
    type Err = ConfigError;

    /// Accepts "cc"/"crest-crest" and "ct"/"crest-trough", case-insensitively.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().replace('_', "-").as_str() {
            "cc" | "crest-crest" => Ok(WavyConfig::CrestCrest),
            "ct" | "crest-trough" => Ok(WavyConfig::CrestTrough),
            other => Err(ConfigError::invalid(
                "config",
                format!("unknown wavy-wall configuration `{other}`; expected `cc` or `ct`"),
            )),
        }
    }
}

/// A rigid wall: target points `X_e`, each with arc-length weight `Δs_k`, held by springs of
/// stiffness `S` per unit length.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetWall {
    pub targets: Vec<[f64; 2]>,
    /// Arc length `Δs_k` each target stands for (the quadrature weight of eq. 3.6).
    pub weights: Vec<f64>,
    /// S, per unit wall length.
    pub stiffness: f64,
    /// Highest Fourier mode (along the point index) of the displacement `X − X_e` kept by the
    /// zig-zag filter; `None` = no filter (thesis).
    pub filter_modes: Option<usize>,
}

thread_local! {
    // The planner caches its plans, so each wall length is planned once per thread.
    static PLANNER: RefCell<FftPlanner<f64>> = RefCell::new(FftPlanner::new());
}

impl TargetWall {
    /// A wall from explicit targets and weights.
    pub fn new(
        targets: Vec<[f64; 2]>,
        weights: Vec<f64>,
        stiffness: f64,
    ) -> Result<Self, ConfigError> {
        check_point_count("N", targets.len())?;
        check_stiffness("S", stiffness)?;
        if weights.len() != targets.len() || weights.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(ConfigError::invalid(
                "weights",
                "need one positive, finite arc-length weight per target point",
            ));
        }
        Ok(TargetWall {
            targets,
            weights,
            stiffness,
            filter_modes: None,
        })
    }

    /// Turns on the zig-zag filter for a wall whose targets are evenly spaced in x over one
    /// period `lx` (as [`TargetWall::wavy`] builds them): displacement modes of x-wavelength
    /// below `cutoff` are removed after every step. `cutoff = 0` leaves the filter off.
    pub fn with_filter(mut self, cutoff: f64, lx: f64) -> Result<Self, ConfigError> {
        if !(cutoff.is_finite() && cutoff >= 0.0) {
            return Err(ConfigError::invalid(
                "wall_filter",
                format!("cut-off wavelength {cutoff} must be finite and ≥ 0 (0 = no filter)"),
            ));
        }
        if cutoff == 0.0 {
            self.filter_modes = None;
            return Ok(self);
        }
        // Mode m has x-wavelength lx/m; keep m ≤ lx/cutoff (at least the mean, m = 0).
        // (capped at the target count: a cut-off of 1e-308 keeps every mode, and 2·keep + 1
        // must not overflow)
        let keep = (lx / cutoff).floor().min(self.targets.len() as f64) as usize;
        self.filter_modes = (2 * keep + 1 < self.targets.len()).then_some(keep);
        Ok(self)
    }

    /// Removes the displacement modes above the filter's cut-off from `points` (no-op
    /// without a filter). The real and imaginary parts of one complex FFT carry δx and δy;
    /// the mask keeps ±m together, so the two stay real and separate.
    pub fn filter_displacement(&self, points: &mut [[f64; 2]]) {
        let Some(keep) = self.filter_modes else {
            return;
        };
        self.check_len(points);
        let n = points.len();
        let mut buf: Vec<Complex64> = points
            .iter()
            .zip(&self.targets)
            .map(|(p, t)| Complex64::new(p[0] - t[0], p[1] - t[1]))
            .collect();
        let (fwd, inv) = PLANNER.with(|pl| {
            let mut pl = pl.borrow_mut();
            (pl.plan_fft_forward(n), pl.plan_fft_inverse(n))
        });
        fwd.process(&mut buf);
        for c in &mut buf[keep + 1..n - keep] {
            *c = Complex64::new(0.0, 0.0);
        }
        inv.process(&mut buf);
        let scale = 1.0 / n as f64;
        for ((p, t), c) in points.iter_mut().zip(&self.targets).zip(&buf) {
            *p = [t[0] + c.re * scale, t[1] + c.im * scale];
        }
    }

    /// A straight wall at height `y` with `n_points` targets at `x = k·lx/n`, `k < n`
    /// (periodic in x, so no point is doubled at `x = lx`).
    pub fn straight(y: f64, lx: f64, n_points: usize, stiffness: f64) -> Result<Self, ConfigError> {
        Self::wavy(y, 0.0, 1.0, lx, n_points, stiffness)
    }

    /// A wavy wall `y = y0 + amplitude·sin(2πx/wavelength)` with targets at `x = k·lx/n`.
    /// `lx` must hold a whole number of wavelengths so the wall joins up across the seam.
    pub fn wavy(
        y0: f64,
        amplitude: f64,
        wavelength: f64,
        lx: f64,
        n_points: usize,
        stiffness: f64,
    ) -> Result<Self, ConfigError> {
        check_point_count("N", n_points)?;
        if !(lx.is_finite() && lx > 0.0) {
            return Err(ConfigError::invalid(
                "Lx",
                format!("length {lx} must be positive"),
            ));
        }
        if !(y0.is_finite() && amplitude.is_finite()) {
            return Err(ConfigError::invalid(
                "A",
                "wall height and amplitude must be finite",
            ));
        }
        if amplitude != 0.0 {
            let waves = lx / wavelength;
            if !(wavelength.is_finite() && wavelength > 0.0)
                || (waves - waves.round()).abs() > 1e-9 * waves.max(1.0)
            {
                return Err(ConfigError::invalid(
                    "WL",
                    format!(
                        "wavelength {wavelength} must divide Lx = {lx} a whole number of times \
                         (got {waves} waves) so the periodic wall has no kink"
                    ),
                ));
            }
        }
        let dx = lx / n_points as f64;
        let targets: Vec<[f64; 2]> = (0..n_points)
            .map(|k| {
                let x = k as f64 * dx;
                [x, y0 + amplitude * (TAU * x / wavelength).sin()]
            })
            .collect();
        let weights = periodic_weights(&targets, lx);
        Self::new(targets, weights, stiffness)
    }

    /// The two wavy walls of chapter 3 (bottom, top) about mean heights `y_bottom`, `y_top`.
    #[allow(clippy::too_many_arguments)]
    pub fn wavy_pair(
        config: WavyConfig,
        y_bottom: f64,
        y_top: f64,
        amplitude: f64,
        wavelength: f64,
        lx: f64,
        n_points: usize,
        stiffness: f64,
    ) -> Result<(Self, Self), ConfigError> {
        let top_amplitude = match config {
            WavyConfig::CrestCrest => amplitude,
            WavyConfig::CrestTrough => -amplitude,
        };
        let bottom = Self::wavy(y_bottom, amplitude, wavelength, lx, n_points, stiffness)?;
        let top = Self::wavy(y_top, top_amplitude, wavelength, lx, n_points, stiffness)?;
        Ok((bottom, top))
    }

    pub fn n_points(&self) -> usize {
        self.targets.len()
    }

    /// Largest distance between consecutive targets.
    pub fn spacing(&self) -> f64 {
        self.targets
            .windows(2)
            .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
            .fold(0.0, f64::max)
    }

    /// Spring energy `½S Σ Δs_k |X_k − X_e,k|²`.
    pub fn energy(&self, points: &[[f64; 2]]) -> f64 {
        self.check_len(points);
        let sum: f64 = points
            .iter()
            .zip(&self.targets)
            .zip(&self.weights)
            .map(|((p, t), w)| w * ((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2)))
            .sum();
        0.5 * self.stiffness * sum
    }

    /// Writes the force `S·Δs_k·(X_e,k − X_k)` on each point into `out`, overwriting it.
    pub fn forces(&self, points: &[[f64; 2]], out: &mut [[f64; 2]]) {
        self.check_len(points);
        assert_eq!(out.len(), points.len(), "wall forces: one output per point");
        for (((o, p), t), w) in out
            .iter_mut()
            .zip(points)
            .zip(&self.targets)
            .zip(&self.weights)
        {
            let k = self.stiffness * w;
            *o = [k * (t[0] - p[0]), k * (t[1] - p[1])];
        }
    }

    /// Checks stiffness, point count, that targets and points lie in the channel, and that
    /// the target spacing suits the grid. `prefix` names the body in error fields.
    pub fn validate(
        &self,
        prefix: &str,
        grid: &Grid,
        kernel: Kernel,
        points: &[[f64; 2]],
    ) -> Result<(), ConfigError> {
        check_point_count(&format!("{prefix}.N"), self.targets.len())?;
        if points.len() != self.targets.len() {
            return Err(ConfigError::invalid(
                format!("{prefix}.N"),
                format!(
                    "{} points given for a wall of {}",
                    points.len(),
                    self.targets.len()
                ),
            ));
        }
        check_stiffness(&format!("{prefix}.S"), self.stiffness)?;
        check_points_in_channel(&format!("{prefix}.targets"), &self.targets, grid)?;
        check_points_in_channel(&format!("{prefix}.points"), points, grid)?;
        check_spacing(&format!("{prefix}.ds"), self.spacing(), grid, kernel)?;
        Ok(())
    }

    fn check_len(&self, points: &[[f64; 2]]) {
        assert_eq!(
            points.len(),
            self.targets.len(),
            "wall has {} points",
            self.targets.len()
        );
    }
}

/// Arc-length weights `½(|X_{k+1}−X_k| + |X_k−X_{k−1}|)` of a curve periodic in x with
/// period `lx` (the last point's successor is the first shifted by `lx`).
fn periodic_weights(targets: &[[f64; 2]], lx: f64) -> Vec<f64> {
    let n = targets.len();
    let gap = |k: usize| {
        // Distance from point k to its successor.
        let a = targets[k];
        let b = if k + 1 < n {
            targets[k + 1]
        } else {
            [targets[0][0] + lx, targets[0][1]]
        };
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
    };
    (0..n)
        .map(|k| 0.5 * (gap(k) + gap((k + n - 1) % n)))
        .collect()
}
