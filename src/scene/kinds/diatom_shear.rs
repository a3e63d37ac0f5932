//! §4.3.3: a long diatom chain in shear: symmetry break, buckling and recuperation.

use super::{Parts, Scene};
use crate::body::Body;
use crate::error::ConfigError;
use crate::grid::Grid;
use crate::scene::parts::{Common, Elastic, Placement, centred_filament, shear_flow};
use crate::typed_params;

typed_params! {
    /// Parameters of `scenes/diatom_shear.toml` beyond the common ones.
    pub struct DiatomShear {
        /// Shear rate: the walls move at ∓K·Ly/2.
        k: f64 = "K",
        x0: f64 = "x0",
        y0: f64 = "y0",
        ..filament: Elastic,
        ..placement: Placement,
    }
}

impl Scene for DiatomShear {
    const ORDER: u32 = 4;
    const FILAMENTS: u128 = 1;

    fn construct(&self, c: &Common, grid: &Grid) -> Result<Parts, ConfigError> {
        let (f, pts) = centred_filament(&self.filament, &self.placement, [self.x0, self.y0])?;
        let body = Body::filament("diatom", self.filament.thick(f)?, pts)?;
        Ok(Parts::new(vec![body], shear_flow(c, self.k, grid.ly)?))
    }
}
