//! Elastic filaments and membranes: the discrete Zhu–Peskin energy (thesis eq. 4.8), its exact
//! gradient, and the end conditions (free, pinned, clamped) as tether springs.
//!
//! For points `X_0 … X_{N−1}` with reference spacing `ds`:
//!
//! ```text
//! E = ½Ks Σ_{k=0}^{N−2} (|X_{k+1}−X_k|/ds − 1)² ds              stretching
//!   + ½Kb Σ_{k=1}^{N−2} |X_{k+1} − 2X_k + X_{k−1}|² / ds⁴ · ds   bending
//!   + ½S |X_end − anchor|² per tethered point                   end conditions
//! ```
//!
//! With [`Filament::trapezoid_ends`] the bending sum gains half-weight end terms
//! `½·|2X_0 − 5X_1 + 4X_2 − X_3|²` (and the mirror at N−1), the one-sided second difference at
//! each end point: the trapezoid rule over the whole length instead of the thesis's interior
//! points only. Why: the interior sum leaves out `½ds·κ(0)²` per end, an O(ds) error in the
//! energy wherever the end curvature is not zero — which a regularized flow cannot relax, so
//! with the interior sum the filament converges at first order in ds, and with the end terms
//! at order 2.1–3.8 where the orbit map moves most (results/ends/).
//!
//! [`Filament::forces`] returns `−∂E/∂X_k`, the force on point k — exactly the `F_k` that
//! [`crate::ib::spread`] expects (the thesis's force density × Δs).

use crate::error::ConfigError;
use crate::grid::Grid;
use crate::ib::Kernel;

use super::ribbon::Ribbon;
use super::{check_point_count, check_points_in_channel, check_spacing, check_stiffness};

/// Default satellite spring factor `c` of a thick filament, `S = c·Ks/thickness` (the scenes'
/// `thickness_stiffness`). Chosen when the springs were explicit in every scheme
/// ([`super::ribbon`]): the largest of 0.25 and 1 whose explicit coupling stayed stable at the
/// Jeffery runs' dt = 6.4e-3·h. A stiffer section turns faster (smaller r): on ny = 32 the
/// fitted r is 1.97 / 1.80 / 1.64 at c = 0.25 / 4 / 256 and levels off towards c = 1024.
pub const RIBBON_STIFFNESS: f64 = 0.25;

/// Which end of a filament: point 0 or point N−1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    First,
    Last,
}

/// How one end of a filament is held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EndCondition {
    /// Nothing holds the end.
    Free,
    /// The end point is tied to `anchor` by a spring: force `S·(anchor − X_end)`,
    /// energy `½S|X_end − anchor|²`. Fixes position, leaves the angle free.
    Pinned { anchor: [f64; 2], stiffness: f64 },
    /// The end point and its neighbour are each tied to an anchor (`anchors[0]` for the end
    /// point, `anchors[1]` for its neighbour) by springs of the same stiffness. Fixes position
    /// and tangent.
    Clamped {
        anchors: [[f64; 2]; 2],
        stiffness: f64,
    },
}

impl EndCondition {
    fn stiffness(&self) -> Option<f64> {
        match *self {
            EndCondition::Free => None,
            EndCondition::Pinned { stiffness, .. } | EndCondition::Clamped { stiffness, .. } => {
                Some(stiffness)
            }
        }
    }

    /// How many points at this end a tether spring holds (0 free, 1 pinned, 2 clamped).
    pub fn tethered_points(&self) -> usize {
        match self {
            EndCondition::Free => 0,
            EndCondition::Pinned { .. } => 1,
            EndCondition::Clamped { .. } => 2,
        }
    }

    fn anchors(&self) -> Vec<[f64; 2]> {
        match *self {
            EndCondition::Free => vec![],
            EndCondition::Pinned { anchor, .. } => vec![anchor],
            EndCondition::Clamped { anchors, .. } => anchors.to_vec(),
        }
    }
}

/// An elastic filament (or membrane) of `n_points` Lagrangian points.
#[derive(Clone, Debug, PartialEq)]
pub struct Filament {
    pub n_points: usize,
    /// Reference (rest) spacing between neighbouring points.
    pub ds: f64,
    /// Stretching stiffness Ks.
    pub ks: f64,
    /// Bending stiffness Kb.
    pub kb: f64,
    /// Condition at point 0.
    pub first_end: EndCondition,
    /// Condition at point N−1.
    pub last_end: EndCondition,
    /// Satellite rows of a filament of finite thickness ([`super::ribbon`]); `None` is the
    /// thesis's line of points.
    pub ribbon: Option<Ribbon>,
    /// Bending energy by the trapezoid rule over the whole length (end curvature extrapolated)
    /// instead of the thesis's interior points; see the module doc. Ignored below 4 points.
    pub trapezoid_ends: bool,
}

impl Filament {
    /// A filament with free ends. Fails on fewer than 3 points, a bad `ds` or bad stiffness.
    pub fn new(n_points: usize, ds: f64, ks: f64, kb: f64) -> Result<Self, ConfigError> {
        check_point_count("N", n_points)?;
        if !(ds.is_finite() && ds > 0.0) {
            return Err(ConfigError::invalid(
                "ds",
                format!("spacing {ds} must be positive"),
            ));
        }
        check_stiffness("Ks", ks)?;
        check_stiffness("Kb", kb)?;
        Ok(Filament {
            n_points,
            ds,
            ks,
            kb,
            first_end: EndCondition::Free,
            last_end: EndCondition::Free,
            ribbon: None,
            trapezoid_ends: false,
        })
    }

    /// Gives the filament the full thickness `thickness` (0: a line of points, no satellites),
    /// with satellite springs `S = c·Ks/thickness` (`c` = `stiffness_factor`, the scenes'
    /// `thickness_stiffness`, default [`RIBBON_STIFFNESS`]). Refused: negative, non-finite, or
    /// not thinner than the filament is long.
    pub fn with_thickness(
        mut self,
        thickness: f64,
        stiffness_factor: f64,
    ) -> Result<Self, ConfigError> {
        let length = self.reference_length();
        if !(thickness.is_finite() && thickness >= 0.0 && thickness < length) {
            return Err(ConfigError::invalid(
                "thickness",
                format!(
                    "thickness {thickness} must be finite, ≥ 0 and below the filament's length \
                        {length}"
                ),
            ));
        }
        if thickness > 0.0 && self.ks <= 0.0 {
            return Err(ConfigError::invalid(
                "thickness",
                "a filament with thickness needs Ks > 0 (its satellite springs are Ks/ds)",
            ));
        }
        self.ribbon = (thickness > 0.0)
            .then(|| Ribbon::new(thickness, self.ds, stiffness_factor * self.ks / thickness));
        Ok(self)
    }

    /// Full thickness `2a` (0 for a line of points).
    pub fn thickness(&self) -> f64 {
        self.ribbon.as_ref().map_or(0.0, |r| 2.0 * r.half_width)
    }

    /// A straight, unstretched filament of length `length` and `n_points` points, starting at
    /// `start` and pointing at `angle` radians from the +x axis; ends free. Returns the
    /// filament and its points.
    pub fn straight(
        start: [f64; 2],
        angle: f64,
        length: f64,
        n_points: usize,
        ks: f64,
        kb: f64,
    ) -> Result<(Self, Vec<[f64; 2]>), ConfigError> {
        if !(length.is_finite() && length > 0.0) {
            return Err(ConfigError::invalid(
                "L",
                format!("length {length} must be positive"),
            ));
        }
        check_point_count("N", n_points)?;
        let ds = length / (n_points - 1) as f64;
        let filament = Filament::new(n_points, ds, ks, kb)?;
        let (sin, cos) = angle.sin_cos();
        let points = (0..n_points).map(|k| {
            [
                start[0] + k as f64 * ds * cos,
                start[1] + k as f64 * ds * sin,
            ]
        });
        Ok((filament, points.collect()))
    }

    /// Default tether stiffness `Ks/ds + Kb/ds³`: one stretching link plus one bending "link".
    ///
    /// Why: the largest eigenvalue of a free filament's force Jacobian is about
    /// `4Ks/ds + 16Kb/ds³`, which already sets the explicit time-step limit, so a tether this
    /// stiff raises it by at most ~25 % and never makes the anchor the stability bottleneck;
    /// and the end then drifts from its anchor by `load·ds/Ks`, about one link's stretch under
    /// the same load — no worse than the length error the filament already tolerates. For the
    /// thesis's filaments (Ks = 10³–2.5·10⁴, ds ≈ h = 1/128) this is 10⁵–10⁶; a spring of the
    /// walls' S = 10⁴ would be 10–100× softer than the links and let the end drift as much
    /// more.
    pub fn default_tether_stiffness(&self) -> f64 {
        self.ks / self.ds + self.kb / self.ds.powi(3)
    }

    /// Largest eigenvalue of the bending stencil `Σ DᵀD` per `Kb/ds³` on a long filament: 16
    /// for the interior sum, 34.05 with the trapezoid end terms (whose one-sided stencil
    /// `(2, −5, 4, −1)` is stiffer than an interior one); the explicit step's bending limit.
    pub fn bending_eigenvalue_factor(&self) -> f64 {
        if self.trapezoid_ends { 34.05 } else { 16.0 }
    }

    /// Sets the condition at one end.
    pub fn with_end(mut self, end: End, condition: EndCondition) -> Self {
        match end {
            End::First => self.first_end = condition,
            End::Last => self.last_end = condition,
        }
        self
    }

    /// Pins one end where it is now in `points`, with the default tether stiffness.
    pub fn pinned_at(self, end: End, points: &[[f64; 2]]) -> Self {
        let anchor = points[self.end_index(end, 0)];
        let stiffness = self.default_tether_stiffness();
        self.with_end(end, EndCondition::Pinned { anchor, stiffness })
    }

    /// Clamps one end where it is now in `points` (end point and its neighbour), with the
    /// default tether stiffness.
    pub fn clamped_at(self, end: End, points: &[[f64; 2]]) -> Self {
        let anchors = [
            points[self.end_index(end, 0)],
            points[self.end_index(end, 1)],
        ];
        let stiffness = self.default_tether_stiffness();
        self.with_end(end, EndCondition::Clamped { anchors, stiffness })
    }

    /// Index of the point `offset` steps in from `end`.
    fn end_index(&self, end: End, offset: usize) -> usize {
        match end {
            End::First => offset,
            End::Last => self.n_points - 1 - offset,
        }
    }

    /// Rest length `(N−1)·ds`.
    pub fn reference_length(&self) -> f64 {
        (self.n_points - 1) as f64 * self.ds
    }

    /// Stretching part of the energy.
    pub fn stretching_energy(&self, points: &[[f64; 2]]) -> f64 {
        self.check_len(points);
        let sum: f64 = points
            .windows(2)
            .map(|w| {
                let strain = dist(w[0], w[1]) / self.ds - 1.0;
                strain * strain
            })
            .sum();
        0.5 * self.ks * sum * self.ds
    }

    /// Bending part of the energy.
    pub fn bending_energy(&self, points: &[[f64; 2]]) -> f64 {
        self.check_len(points);
        let sum: f64 = points
            .windows(3)
            .map(|w| {
                let c = second_difference(w[0], w[1], w[2]);
                c[0] * c[0] + c[1] * c[1]
            })
            .sum();
        let ends: f64 = self
            .end_stencils(points.len())
            .map(|idx| {
                let e = one_sided_second_difference(points, idx);
                0.5 * (e[0] * e[0] + e[1] * e[1])
            })
            .sum();
        0.5 * self.kb * (sum + ends) / self.ds.powi(3)
    }

    /// Energy stored in the tether springs of both ends.
    pub fn tether_energy(&self, points: &[[f64; 2]]) -> f64 {
        self.check_len(points);
        let mut e = 0.0;
        self.for_each_tether(|index, anchor, stiffness| {
            let d = sub(points[index], anchor);
            e += 0.5 * stiffness * (d[0] * d[0] + d[1] * d[1]);
        });
        e
    }

    /// Total energy: stretching + bending + tethers.
    pub fn energy(&self, points: &[[f64; 2]]) -> f64 {
        self.stretching_energy(points) + self.bending_energy(points) + self.tether_energy(points)
    }

    /// Writes `−∂E/∂X_k` (the force on each point) into `out`, overwriting it.
    ///
    /// A link of zero length has no defined direction; it contributes no stretching force.
    pub fn forces(&self, points: &[[f64; 2]], out: &mut [[f64; 2]]) {
        self.check_len(points);
        assert_eq!(
            out.len(),
            points.len(),
            "filament forces: one output per point"
        );
        out.iter_mut().for_each(|f| *f = [0.0; 2]);
        let n = points.len();

        if self.ks != 0.0 {
            // ∂/∂X_{k+1} of ½Ks(|D|/ds − 1)² ds is Ks(|D|/ds − 1)·D/|D| = T·t.
            for k in 0..n - 1 {
                let d = sub(points[k + 1], points[k]);
                let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if len > 0.0 {
                    let scale = self.ks * (len / self.ds - 1.0) / len;
                    let f = [scale * d[0], scale * d[1]];
                    out[k][0] += f[0];
                    out[k][1] += f[1];
                    out[k + 1][0] -= f[0];
                    out[k + 1][1] -= f[1];
                }
            }
        }

        if self.kb != 0.0 {
            self.add_bending(points, out);
        }

        self.for_each_tether(|index, anchor, stiffness| {
            out[index][0] += stiffness * (anchor[0] - points[index][0]);
            out[index][1] += stiffness * (anchor[1] - points[index][1]);
        });
    }

    /// Writes `K v` into `out`, where `K = ∂F/∂X` is the force Jacobian at `points` (the
    /// negative Hessian of the energy), exactly; the implicit steppers' linearisation.
    ///
    /// A link `D` of length `ℓ` and direction `t` has `∂(T t)/∂D = (Ks/ds) t tᵀ + (T/ℓ)(I − t tᵀ)`
    /// with `T = Ks(ℓ/ds − 1)`; bending and tethers are linear, so their Jacobian is the
    /// force of `v` without anchors.
    pub fn force_jacobian_times(&self, points: &[[f64; 2]], v: &[[f64; 2]], out: &mut [[f64; 2]]) {
        self.check_len(points);
        assert!(v.len() == points.len() && out.len() == points.len());
        out.iter_mut().for_each(|f| *f = [0.0; 2]);
        let n = points.len();
        if self.ks != 0.0 {
            for k in 0..n - 1 {
                let d = sub(points[k + 1], points[k]);
                let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if len > 0.0 {
                    let t = [d[0] / len, d[1] / len];
                    let dd = sub(v[k + 1], v[k]);
                    let along = t[0] * dd[0] + t[1] * dd[1];
                    let axial = self.ks / self.ds;
                    let lateral = self.ks * (len / self.ds - 1.0) / len;
                    // (axial t tᵀ + lateral (I − t tᵀ)) dd
                    let g = [
                        lateral * dd[0] + (axial - lateral) * along * t[0],
                        lateral * dd[1] + (axial - lateral) * along * t[1],
                    ];
                    out[k][0] += g[0];
                    out[k][1] += g[1];
                    out[k + 1][0] -= g[0];
                    out[k + 1][1] -= g[1];
                }
            }
        }
        if self.kb != 0.0 {
            self.add_bending(v, out);
        }
        self.for_each_tether(|index, _anchor, stiffness| {
            out[index][0] -= stiffness * v[index][0];
            out[index][1] -= stiffness * v[index][1];
        });
    }

    /// Adds the bending force of `x` to `out`. E_b = (c/2)Σ|C_k|² with C_k = x_{k+1} − 2x_k +
    /// x_{k−1} and c = Kb/ds³, so C_k pushes its three points with −c·(1, −2, 1)·C_k. It is
    /// linear in `x`: the same call gives the bending part of the Jacobian applied to a vector.
    fn add_bending(&self, x: &[[f64; 2]], out: &mut [[f64; 2]]) {
        let c = self.kb / self.ds.powi(3);
        for k in 1..x.len() - 1 {
            let cv = second_difference(x[k - 1], x[k], x[k + 1]);
            let f = [c * cv[0], c * cv[1]];
            out[k - 1][0] -= f[0];
            out[k - 1][1] -= f[1];
            out[k][0] += 2.0 * f[0];
            out[k][1] += 2.0 * f[1];
            out[k + 1][0] -= f[0];
            out[k + 1][1] -= f[1];
        }
        // the half-weight end terms: E = (c/2)·½|e|², e = Σ w_j x_j, force −(c/2)·w_j·e
        for idx in self.end_stencils(x.len()) {
            let e = one_sided_second_difference(x, idx);
            for (j, w) in idx.into_iter().zip(ONE_SIDED_WEIGHTS) {
                out[j][0] -= 0.5 * c * w * e[0];
                out[j][1] -= 0.5 * c * w * e[1];
            }
        }
    }

    /// The point indices of the two one-sided end stencils, end point first; none unless
    /// [`Self::trapezoid_ends`] is set and N ≥ 4 (a shorter line has no one-sided stencil).
    fn end_stencils(&self, n: usize) -> impl Iterator<Item = [usize; 4]> {
        (self.trapezoid_ends && n >= 4)
            .then(|| [[0, 1, 2, 3], [n - 1, n - 2, n - 3, n - 4]])
            .into_iter()
            .flatten()
    }

    /// Tension `Ks·(|X_{k+1}−X_k|/ds − 1)` of each of the N−1 links.
    pub fn tensions(&self, points: &[[f64; 2]]) -> Vec<f64> {
        self.check_len(points);
        points
            .windows(2)
            .map(|w| self.ks * (dist(w[0], w[1]) / self.ds - 1.0))
            .collect()
    }

    /// Length error `max_k | |X_{k+1}−X_k|²/ds² − 1 |` (thesis eq. 4.23), as a fraction.
    pub fn length_error(&self, points: &[[f64; 2]]) -> f64 {
        self.check_len(points);
        let ds2 = self.ds * self.ds;
        points
            .windows(2)
            .map(|w| {
                let d = sub(w[1], w[0]);
                ((d[0] * d[0] + d[1] * d[1]) / ds2 - 1.0).abs()
            })
            .fold(0.0, f64::max)
    }

    /// Checks stiffnesses, point count, that `points` and anchors lie in the channel, and that
    /// `ds` suits the grid. `prefix` names the body in error fields (`"<prefix>.Ks"`).
    pub fn validate(
        &self,
        prefix: &str,
        grid: &Grid,
        kernel: Kernel,
        points: &[[f64; 2]],
    ) -> Result<(), ConfigError> {
        check_point_count(&format!("{prefix}.N"), self.n_points)?;
        if points.len() != self.n_points {
            return Err(ConfigError::invalid(
                format!("{prefix}.N"),
                format!(
                    "{} points given for a filament of {}",
                    points.len(),
                    self.n_points
                ),
            ));
        }
        check_stiffness(&format!("{prefix}.Ks"), self.ks)?;
        check_stiffness(&format!("{prefix}.Kb"), self.kb)?;
        for (label, end) in [("first_end", &self.first_end), ("last_end", &self.last_end)] {
            if let Some(s) = end.stiffness() {
                let field = format!("{prefix}.{label}.stiffness");
                check_stiffness(&field, s)?;
                if s == 0.0 {
                    return Err(ConfigError::invalid(
                        field,
                        "a tether needs a positive stiffness",
                    ));
                }
            }
            check_points_in_channel(&format!("{prefix}.{label}.anchor"), &end.anchors(), grid)?;
        }
        check_points_in_channel(&format!("{prefix}.points"), points, grid)?;
        check_spacing(&format!("{prefix}.ds"), self.ds, grid, kernel)?;
        Ok(())
    }

    /// Calls `visit(point index, anchor, stiffness)` for every tethered point.
    fn for_each_tether(&self, mut visit: impl FnMut(usize, [f64; 2], f64)) {
        for (end, condition) in [(End::First, &self.first_end), (End::Last, &self.last_end)] {
            match *condition {
                EndCondition::Free => {}
                EndCondition::Pinned { anchor, stiffness } => {
                    visit(self.end_index(end, 0), anchor, stiffness)
                }
                EndCondition::Clamped { anchors, stiffness } => {
                    visit(self.end_index(end, 0), anchors[0], stiffness);
                    visit(self.end_index(end, 1), anchors[1], stiffness);
                }
            }
        }
    }

    fn check_len(&self, points: &[[f64; 2]]) {
        assert_eq!(
            points.len(),
            self.n_points,
            "filament has {} points",
            self.n_points
        );
    }
}

#[inline]
fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = sub(b, a);
    (d[0] * d[0] + d[1] * d[1]).sqrt()
}

/// Weights of the one-sided second difference at an end point, `2x_0 − 5x_1 + 4x_2 − x_3`
/// (the curvature there times ds², second order).
const ONE_SIDED_WEIGHTS: [f64; 4] = [2.0, -5.0, 4.0, -1.0];

fn one_sided_second_difference(x: &[[f64; 2]], idx: [usize; 4]) -> [f64; 2] {
    let mut e = [0.0; 2];
    for (j, w) in idx.into_iter().zip(ONE_SIDED_WEIGHTS) {
        e[0] += w * x[j][0];
        e[1] += w * x[j][1];
    }
    e
}

#[inline]
fn second_difference(prev: [f64; 2], mid: [f64; 2], next: [f64; 2]) -> [f64; 2] {
    [
        next[0] - 2.0 * mid[0] + prev[0],
        next[1] - 2.0 * mid[1] + prev[1],
    ]
}
