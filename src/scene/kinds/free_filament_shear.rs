//! §4.3.2: a free filament at the channel centre in planar shear (Jeffery orbits).

use super::{Parts, Scene};
use crate::body::Body;
use crate::error::ConfigError;
use crate::grid::Grid;
use crate::scene::parts::{Common, Elastic, Placement, centred_filament, shear_flow};
use crate::typed_params;

typed_params! {
    /// Parameters of `scenes/free_filament_shear.toml` beyond the common ones.
    pub struct FreeFilamentShear {
        /// Shear rate: the walls move at ∓K·Ly/2.
        k: f64 = "K",
        ..filament: Elastic,
        ..placement: Placement,
    }
}

impl Scene for FreeFilamentShear {
    const ORDER: u32 = 3;
    const FILAMENTS: u128 = 1;

    fn construct(&self, c: &Common, grid: &Grid) -> Result<Parts, ConfigError> {
        let centre = [0.5 * grid.lx, 0.5 * grid.ly];
        let (f, pts) = centred_filament(&self.filament, &self.placement, centre)?;
        let body = Body::filament("filament", self.filament.thick(f)?, pts)?;
        Ok(Parts::new(vec![body], shear_flow(c, self.k, grid.ly)?))
    }
}
