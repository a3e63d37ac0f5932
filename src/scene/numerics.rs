//! The grid, time step, scheme and delta kernel of a case: the parameters that the layers
//! above the scenes (plans, cost models, convergence ladders, the retry loop, benchmarks)
//! read or change. Their keys are spelled once ([`super::key`]), their typed read is
//! [`Numerics`] (part of every scene's `parts::Common`), and the default of older
//! case files (no `kernel_sigma`: σ = [`SIGMA_ABSENT`]) is applied here once.

use super::key;
use super::params::{Params, positive};
use super::typed::{FromParams, ParamValue};
use crate::error::ConfigError;
use crate::ib::Kernel;
use crate::typed_params;

/// σ of a case file written before the Gaussian kernel (no `kernel_sigma`): 0, the 4-point
/// kernels' value.
pub const SIGMA_ABSENT: f64 = 0.0;

typed_params! {
    /// The channel and its grid of cells.
    pub struct GridSpec {
        nx: usize = key::NX,
        ny: usize = key::NY,
        lx: f64 = key::LX,
        ly: f64 = key::LY,
    }
}

impl GridSpec {
    /// nx·ny (saturating: a mistyped size must not overflow an estimate).
    pub fn cells(&self) -> usize {
        self.nx.saturating_mul(self.ny)
    }

    /// Grid spacing max(Lx/nx, Ly/ny).
    pub fn spacing(&self) -> Result<f64, ConfigError> {
        let hx = positive(key::LX, self.lx)? / self.nx as f64;
        Ok(hx.max(positive(key::LY, self.ly)? / self.ny as f64))
    }
}

typed_params! {
    /// The delta kernel by name, and the Gaussian's width.
    pub struct KernelSpec {
        name: String = key::KERNEL,
        /// Absent in case files from before the Gaussian kernel ([`SIGMA_ABSENT`]).
        given_sigma: Option<f64> = key::KERNEL_SIGMA,
    }
}

impl KernelSpec {
    /// The Gaussian's σ (0 for the 4-point kernels).
    pub fn sigma(&self) -> f64 {
        self.given_sigma.unwrap_or(SIGMA_ABSENT)
    }

    /// Whether the name is the Gaussian's (an unknown name is not).
    pub fn is_gaussian(&self) -> bool {
        Kernel::names_gaussian(&self.name)
    }

    /// The kernel with its σ (unchecked against the grid: the scene build does that).
    pub fn kernel(&self) -> Result<Kernel, ConfigError> {
        let kernel: Kernel = self.name.parse().map_err(|_| {
            ConfigError::invalid(
                key::KERNEL,
                format!(
                    "`{}` is not a kernel; known: cosine, peskin, gaussian",
                    self.name
                ),
            )
        })?;
        Ok(kernel.with_sigma(self.sigma()))
    }
}

typed_params! {
    /// The numerical parameters of a case: grid, step, scheme and kernel.
    pub struct Numerics {
        dt: f64 = key::DT,
        scheme: String = key::SCHEME,
        ..grid: GridSpec,
        ..kernel: KernelSpec,
    }
}

/// The typed accessors of the numerical parameters, and the setters that move a case to
/// another grid or step (checked like [`Params::set`]).
impl Params {
    /// Grid, step, scheme and kernel, read at once.
    pub fn numerics(&self) -> Result<Numerics, ConfigError> {
        Numerics::from_params(self)
    }

    pub fn grid(&self) -> Result<GridSpec, ConfigError> {
        GridSpec::from_params(self)
    }

    pub fn kernel_spec(&self) -> Result<KernelSpec, ConfigError> {
        KernelSpec::from_params(self)
    }

    /// The time step, within its accepted range.
    pub fn dt(&self) -> Result<f64, ConfigError> {
        f64::read(self, key::DT)
    }

    pub fn set_dt(&mut self, dt: f64) -> Result<(), ConfigError> {
        self.set(key::DT, dt)
    }

    pub fn set_grid(&mut self, nx: usize, ny: usize) -> Result<(), ConfigError> {
        self.set(key::NX, nx)?;
        self.set(key::NY, ny)
    }

    /// The kernel width the spacing rule measures ds in: σ with the Gaussian, the grid
    /// spacing max(Lx/nx, Ly/ny) with the 4-point kernels.
    pub fn kernel_width(&self) -> Result<f64, ConfigError> {
        let kernel = self.kernel_spec()?;
        if kernel.is_gaussian() {
            return positive(key::KERNEL_SIGMA, kernel.sigma());
        }
        self.grid()?.spacing()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A case file without `kernel_sigma` reads σ = 0; the width follows the kernel; the
    /// setters refuse what `set` refuses.
    #[test]
    fn numerics_read_the_defaults_once_and_set_checked() {
        let mut p = crate::scene::scene("free_filament_shear").unwrap().defaults;
        p.apply_text(&["kernel=peskin", "kernel_sigma=0"].map(String::from))
            .unwrap();
        let old = p.without(key::KERNEL_SIGMA);
        let k = old.kernel_spec().unwrap();
        assert_eq!((k.given_sigma, k.sigma()), (None, 0.0));
        assert_eq!(k.kernel().unwrap(), Kernel::Peskin4);
        let g = p.grid().unwrap();
        assert_eq!(
            p.kernel_width().unwrap(),
            (g.lx / g.nx as f64).max(g.ly / g.ny as f64)
        );
        p.apply_text(&["kernel=gaussian", "kernel_sigma=0.01"].map(String::from))
            .unwrap();
        assert_eq!(p.kernel_width().unwrap(), 0.01);
        p.set_grid(64, 16).unwrap();
        p.set_dt(1e-4).unwrap();
        let n = p.numerics().unwrap();
        assert_eq!(
            (n.grid.nx, n.grid.ny, n.grid.cells(), n.dt),
            (64, 16, 1024, 1e-4)
        );
        assert_eq!(p.dt().unwrap(), 1e-4);
        // `set` checks the type, the typed read the range
        p.set_dt(f64::NAN).unwrap();
        assert_eq!(p.dt().unwrap_err().field, key::DT);
    }
}
