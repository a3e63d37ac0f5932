//! MAC (staggered) grid geometry and field storage.
//!
//! The channel is `[0, lx] × [0, ly]`, periodic in x, with no-slip walls at y = 0 and y = ly.
//! Cells are `hx × hy`; `nx` cells across, `ny` cells up. Unknowns live where the MAC scheme
//! puts them:
//!
//! * `u` (x-velocity) on vertical faces `(i·hx, (j+½)·hy)`, `i < nx`, `j < ny`;
//! * `v` (y-velocity) on horizontal faces `((i+½)·hx, j·hy)`, `j ≤ ny`; rows `j = 0` and
//!   `j = ny` lie on the walls and always hold zero (no penetration);
//! * `p` (pressure) at cell centres `((i+½)·hx, (j+½)·hy)`.
//!
//! Storage is row-major with x fastest (`j·nx + i`), so a row is contiguous for the x-FFT.

use crate::error::ConfigError;

/// Geometry of a periodic-in-x, walled-in-y MAC grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    pub lx: f64,
    pub ly: f64,
    pub hx: f64,
    pub hy: f64,
}

impl Grid {
    /// A grid of `nx × ny` cells on `[0, lx] × [0, ly]`.
    pub fn new(nx: usize, ny: usize, lx: f64, ly: f64) -> Result<Self, ConfigError> {
        if nx < 4 || ny < 4 {
            return Err(ConfigError::invalid(
                "nx/ny",
                format!("grid {nx}×{ny} is too small; need at least 4 cells each way"),
            ));
        }
        if !(lx > 0.0 && ly > 0.0 && lx.is_finite() && ly.is_finite()) {
            return Err(ConfigError::invalid(
                "Lx/Ly",
                format!("domain {lx}×{ly} must have positive finite sides"),
            ));
        }
        Ok(Grid {
            nx,
            ny,
            lx,
            ly,
            hx: lx / nx as f64,
            hy: ly / ny as f64,
        })
    }

    /// Number of pressure cells (also the number of `u` faces).
    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }

    /// Length of the `v` array (includes the two wall rows).
    pub fn v_len(&self) -> usize {
        self.nx * (self.ny + 1)
    }

    /// Position of `u` face `(i, j)`.
    pub fn u_pos(&self, i: usize, j: usize) -> (f64, f64) {
        (i as f64 * self.hx, (j as f64 + 0.5) * self.hy)
    }

    /// Position of `v` face `(i, j)`.
    pub fn v_pos(&self, i: usize, j: usize) -> (f64, f64) {
        ((i as f64 + 0.5) * self.hx, j as f64 * self.hy)
    }

    /// Position of cell centre `(i, j)`.
    pub fn p_pos(&self, i: usize, j: usize) -> (f64, f64) {
        ((i as f64 + 0.5) * self.hx, (j as f64 + 0.5) * self.hy)
    }
}

/// A velocity field on the MAC grid (or a force field with the same layout).
#[derive(Clone, Debug, PartialEq)]
pub struct MacVector {
    /// `nx·ny` values on vertical faces.
    pub u: Vec<f64>,
    /// `nx·(ny+1)` values on horizontal faces; wall rows are zero.
    pub v: Vec<f64>,
}

impl MacVector {
    pub fn zeros(grid: &Grid) -> Self {
        MacVector {
            u: vec![0.0; grid.cells()],
            v: vec![0.0; grid.v_len()],
        }
    }

    pub fn fill_zero(&mut self) {
        self.u.iter_mut().for_each(|x| *x = 0.0);
        self.v.iter_mut().for_each(|x| *x = 0.0);
    }

    /// Largest absolute value of any component, NaN if any value is not finite.
    pub fn max_abs(&self) -> f64 {
        let mut m = 0.0f64;
        for &x in self.u.iter().chain(self.v.iter()) {
            if !x.is_finite() {
                return f64::NAN;
            }
            m = m.max(x.abs());
        }
        m
    }
}
