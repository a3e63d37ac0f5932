//! Immersed bodies: elastic filaments/membranes with their end tethers, and rigid target-point
//! walls, behind one [`Body`] type so the time stepper can loop over them; plus the
//! validation checks shared by all bodies.
//!
//! Every body gives an energy `E(X)` and the forces `−∂E/∂X_k` on its points — forces on
//! points (not densities), ready for [`crate::ib::spread`].

pub mod contact;
mod filament;
pub mod ribbon;
pub mod spacing;
mod wall;

pub use contact::Contact;
pub use filament::{End, EndCondition, Filament, RIBBON_STIFFNESS};
pub use wall::{TargetWall, WALL_STIFFNESS, WavyConfig};

use crate::error::ConfigError;
use crate::grid::Grid;
use crate::ib::Kernel;

/// Smallest and largest accepted ratio of Lagrangian spacing to grid spacing. Below, points
/// crowd and the force operator gets needlessly stiff; above, fluid leaks between points.
pub const MIN_SPACING_RATIO: f64 = 0.25;
pub const MAX_SPACING_RATIO: f64 = 2.0;

/// What a body is made of.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyKind {
    Filament(Filament),
    Wall(TargetWall),
}

/// A named body and its current Lagrangian points.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub name: String,
    pub kind: BodyKind,
    pub points: Vec<[f64; 2]>,
    /// What the spacing filter did at the last step (zero when it did not act); not part of
    /// the state: a restored body starts from zero.
    pub filtered: spacing::Filtered,
}

impl Body {
    /// A filament body with its centre line at `points` (a filament with thickness gets its
    /// satellites appended, on their targets).
    pub fn filament(
        name: impl Into<String>,
        filament: Filament,
        mut points: Vec<[f64; 2]>,
    ) -> Result<Self, ConfigError> {
        let name = name.into();
        if points.len() != filament.n_points {
            return Err(ConfigError::invalid(
                format!("{name}.N"),
                format!(
                    "{} points given for a filament of {}",
                    points.len(),
                    filament.n_points
                ),
            ));
        }
        if let Some(r) = &filament.ribbon {
            let satellites = r.targets(&points);
            points.extend(satellites);
        }
        Ok(Body {
            name,
            kind: BodyKind::Filament(filament),
            points,
            filtered: Default::default(),
        })
    }

    /// A wall body, starting with every point on its target.
    pub fn wall(name: impl Into<String>, wall: TargetWall) -> Self {
        let points = wall.targets.clone();
        Body {
            name: name.into(),
            kind: BodyKind::Wall(wall),
            points,
            filtered: Default::default(),
        }
    }

    /// All Lagrangian points, satellites of a thick filament included (what the stepper moves).
    pub fn n_points(&self) -> usize {
        self.points.len()
    }

    /// The body's shape: a filament's centre line (its `N` points, without satellites), or all
    /// of a wall's points. What observers measure.
    pub fn shape(&self) -> &[[f64; 2]] {
        match &self.kind {
            BodyKind::Filament(f) => &self.points[..f.n_points],
            BodyKind::Wall(_) => &self.points,
        }
    }

    pub fn as_filament(&self) -> Option<&Filament> {
        match &self.kind {
            BodyKind::Filament(f) => Some(f),
            BodyKind::Wall(_) => None,
        }
    }

    /// Removes the point modes the kernel cannot see, after a step: a filament's link-length
    /// modes shorter than `spacing_cutoff` and then its bend modes shorter than `bend_cutoff`
    /// ([`spacing`]; `None` leaves that part material; free ends and tethered points stay), a
    /// wall's short displacement modes (its own [`TargetWall::with_filter`] setting).
    pub fn filter_unresolved(&mut self, spacing_cutoff: Option<f64>, bend_cutoff: Option<f64>) {
        self.filtered = Default::default();
        let filters = spacing_cutoff.is_some() || bend_cutoff.is_some();
        // measured before the filter acts (issue 33): the guard and the reported length
        // error see this state (with no filter it is the state), and what the filter removes
        // is on record
        let length_error_before = match &self.kind {
            BodyKind::Filament(f) => f.length_error(&self.points[..f.n_points]),
            BodyKind::Wall(_) => 0.0,
        };
        let before = match &self.kind {
            BodyKind::Filament(f) if filters => {
                Some((self.current_energy(), self.points[..f.n_points].to_vec()))
            }
            _ => None,
        };
        let Body { kind, points, .. } = self;
        match kind {
            BodyKind::Filament(f) => {
                if filters {
                    // The filtered range starts and ends at the first point no tether holds,
                    // which stays put: sliding the neighbour of a tether-held point fed a
                    // growing stretch at the clamp of the stiff ch. 5 filament (Kb = 1,
                    // L = 0.8: unstable by t = 0.23 with the range starting at the clamp's
                    // second point, no growth when it starts one point further in).
                    let n = f.n_points;
                    let first = f.first_end.tethered_points();
                    let last = n - 1 - f.last_end.tethered_points();
                    let before = f.ribbon.as_ref().map(|_| points[..n].to_vec());
                    if let Some(cutoff) = spacing_cutoff {
                        spacing::filter_spacing(&mut points[..n], first, last, cutoff);
                    }
                    if let Some(cutoff) = bend_cutoff {
                        spacing::filter_bends(&mut points[..n], first, last, cutoff);
                    }
                    if let (Some(r), Some(before)) = (&f.ribbon, before) {
                        r.follow(n, &before, points);
                    }
                }
            }
            BodyKind::Wall(w) => w.filter_displacement(points),
        }
        if let BodyKind::Filament(f) = &self.kind {
            self.filtered.length_error_before = length_error_before;
            if let Some((energy, shape)) = before {
                self.filtered.link_norm =
                    spacing::link_change_norm(&shape, &self.points[..f.n_points], f.ds);
                self.filtered.energy = energy - self.current_energy();
            }
        }
    }

    pub fn is_wall(&self) -> bool {
        matches!(self.kind, BodyKind::Wall(_))
    }

    /// Lagrangian spacing: the filament's rest `ds`, or the wall's largest target gap.
    pub fn spacing(&self) -> f64 {
        match &self.kind {
            BodyKind::Filament(f) => f.ds,
            BodyKind::Wall(w) => w.spacing(),
        }
    }

    /// Elastic (or penalty) energy of the body at `points`.
    pub fn energy(&self, points: &[[f64; 2]]) -> f64 {
        match &self.kind {
            BodyKind::Filament(f) => {
                let n = f.n_points;
                f.energy(&points[..n]) + f.ribbon.as_ref().map_or(0.0, |r| r.energy(n, points))
            }
            BodyKind::Wall(w) => w.energy(points),
        }
    }

    /// Forces `−∂E/∂X_k` at `points`, written into `out` (overwritten).
    pub fn forces(&self, points: &[[f64; 2]], out: &mut [[f64; 2]]) {
        match &self.kind {
            BodyKind::Filament(f) => {
                let n = f.n_points;
                f.forces(&points[..n], &mut out[..n]);
                out[n..].iter_mut().for_each(|v| *v = [0.0; 2]);
                if let Some(r) = &f.ribbon {
                    r.add_forces(n, points, out);
                }
            }
            BodyKind::Wall(w) => w.forces(points, out),
        }
    }

    /// `K v` with `K = ∂F/∂X` at `points` (see [`Filament::force_jacobian_times`]); walls are
    /// linear springs to their targets, `K = −S·Δs_k·I`. A thick filament's satellite springs
    /// are included ([`ribbon::Ribbon::add_force_jacobian_times`]), so the implicit schemes
    /// treat them implicitly too.
    pub fn force_jacobian_times(&self, points: &[[f64; 2]], v: &[[f64; 2]], out: &mut [[f64; 2]]) {
        match &self.kind {
            BodyKind::Filament(f) => {
                let n = f.n_points;
                f.force_jacobian_times(&points[..n], &v[..n], &mut out[..n]);
                out[n..].iter_mut().for_each(|o| *o = [0.0; 2]);
                if let Some(r) = &f.ribbon {
                    r.add_force_jacobian_times(n, points, v, out);
                }
            }
            BodyKind::Wall(w) => {
                for ((o, a), wk) in out.iter_mut().zip(v).zip(&w.weights) {
                    let k = w.stiffness * wk;
                    *o = [-k * a[0], -k * a[1]];
                }
            }
        }
    }

    /// Energy at the body's current points.
    pub fn current_energy(&self) -> f64 {
        self.energy(&self.points)
    }

    /// Forces at the body's current points (allocates).
    pub fn current_forces(&self) -> Vec<[f64; 2]> {
        let mut out = vec![[0.0; 2]; self.points.len()];
        self.forces(&self.points, &mut out);
        out
    }

    /// All configuration checks for this body on `grid` with `kernel`; error fields start
    /// with its name.
    pub fn validate(&self, grid: &Grid, kernel: Kernel) -> Result<(), ConfigError> {
        match &self.kind {
            BodyKind::Filament(f) => {
                let n = f.n_points;
                f.validate(&self.name, grid, kernel, &self.points[..n])?;
                if let Some(r) = &f.ribbon {
                    let h = grid.hx.max(grid.hy);
                    let thickness = 2.0 * r.half_width;
                    // A 4-point kernel is h wide, so a section under 2h is not seen by the
                    // fluid as a section. The Gaussian's σ ≥ h smears every row itself, so a
                    // ribbon narrower than 2h is still resolved there; but rows closer than σ
                    // make no body the line of points alone does not (its width is σ's),
                    // only stiff satellite springs.
                    if kernel.is_gaussian() {
                        let sigma = kernel.width(grid);
                        if thickness < sigma * (1.0 - 1e-12) {
                            return Err(ConfigError::invalid(
                                format!("{}.thickness", self.name),
                                format!(
                                    "thickness {thickness} is below the Gaussian kernel's \
                                     σ = {sigma}: a line of points (thickness = 0) is already \
                                     σ wide; use thickness = 0 or at least σ"
                                ),
                            ));
                        }
                    } else if thickness < 2.0 * h {
                        return Err(ConfigError::invalid(
                            format!("{}.thickness", self.name),
                            format!(
                                "thickness {thickness} is below two grid spacings ({:.4e}): the \
                                 section needs at least one cell on each side of the centre line",
                                2.0 * h
                            ),
                        ));
                    }
                    check_points_in_channel(
                        &format!("{}.thickness", self.name),
                        &self.points[n..],
                        grid,
                    )?;
                }
                Ok(())
            }
            BodyKind::Wall(w) => w.validate(&self.name, grid, kernel, &self.points),
        }
    }
}

/// A stiffness must be finite and non-negative.
pub fn check_stiffness(field: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            field,
            format!("stiffness {value} must be finite and ≥ 0"),
        ))
    }
}

/// A body needs at least 3 points (bending needs a second difference).
pub fn check_point_count(field: &str, n_points: usize) -> Result<(), ConfigError> {
    if n_points >= 3 {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            field,
            format!("{n_points} points; need at least 3"),
        ))
    }
}

/// Every point must be finite and inside the channel, `0 ≤ y ≤ ly` (x is periodic, any value).
pub fn check_points_in_channel(
    field: &str,
    points: &[[f64; 2]],
    grid: &Grid,
) -> Result<(), ConfigError> {
    for (k, p) in points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite() && p[1] >= 0.0 && p[1] <= grid.ly) {
            return Err(ConfigError::invalid(
                field,
                format!(
                    "point {k} at ({}, {}) is outside the channel 0 ≤ y ≤ {}",
                    p[0], p[1], grid.ly
                ),
            ));
        }
    }
    Ok(())
}

/// Lagrangian spacing `ds` must be comparable with the kernel's width. With the 4-point
/// kernels that is the grid: `ds/max(hx,hy) ≥ 0.25` and `ds/min(hx,hy) ≤ 2`. With the
/// Gaussian it is σ, whatever the grid (its points are the body's and stay when h changes):
/// `ds/σ` in [[`MIN_SPACING_RATIO`]/2, [`MAX_SPACING_RATIO`]]: blobs 2σ apart still sum to a
/// line force that ripples by under 1 %, and the fixed-width ladders run at ds = σ/4 with 2–3
/// GMRES iterations a step, so σ/8 leaves a margin. Returns `ds/min(hx,hy)`.
pub fn check_spacing(
    field: &str,
    ds: f64,
    grid: &Grid,
    kernel: Kernel,
) -> Result<f64, ConfigError> {
    let (h_min, h_max) = (grid.hx.min(grid.hy), grid.hx.max(grid.hy));
    let (low, high) = (ds / h_max, ds / h_min);
    if let Kernel::Gaussian { sigma } = kernel {
        let r = ds / sigma;
        let lowest = 0.5 * MIN_SPACING_RATIO;
        if !(ds.is_finite() && r >= lowest && r <= MAX_SPACING_RATIO) {
            return Err(ConfigError::invalid(
                field,
                format!(
                    "Lagrangian spacing {ds:.4e} is {r:.3}·σ (Gaussian kernel_sigma = {sigma}); \
                     need ≥ {lowest}·σ and ≤ {MAX_SPACING_RATIO}·σ: change N or σ"
                ),
            ));
        }
        return Ok(high);
    }
    if !(ds.is_finite() && low >= MIN_SPACING_RATIO && high <= MAX_SPACING_RATIO) {
        return Err(ConfigError::invalid(
            field,
            format!(
                "Lagrangian spacing {ds:.4e} is {low:.3}·max(hx,hy) and {high:.3}·min(hx,hy) \
                 (hx = {:.4e}, hy = {:.4e}); need ≥ {MIN_SPACING_RATIO}·max(hx,hy) and \
                 ≤ {MAX_SPACING_RATIO}·min(hx,hy)",
                grid.hx, grid.hy
            ),
        ));
    }
    Ok(high)
}

#[cfg(test)]
mod tests;
