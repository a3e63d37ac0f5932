//! §4.3.1: a filament pinned at its leading edge, inclined, aligning with Poiseuille flow.

use super::{Parts, Scene};
use crate::body::{Body, End, EndCondition};
use crate::error::ConfigError;
use crate::grid::Grid;
use crate::scene::parts::{Common, Elastic, poiseuille_flow, tether_stiffness};
use crate::typed_params;

typed_params! {
    /// Parameters of `scenes/tethered_filament.toml` beyond the common ones.
    pub struct TetheredFilament {
        x0: f64 = "x0",
        y0: f64 = "y0",
        /// Initial inclination to the flow, degrees.
        angle: f64 = "angle",
        ..filament: Elastic,
    }
}

impl Scene for TetheredFilament {
    const ORDER: u32 = 2;
    const FILAMENTS: u128 = 1;

    fn construct(&self, c: &Common, _grid: &Grid) -> Result<Parts, ConfigError> {
        let a = self.angle.to_radians();
        let (f, pts) = self.filament.straight([self.x0, self.y0], a)?;
        let stiffness = tether_stiffness(c, &f)?;
        let f = f.with_end(
            End::First,
            EndCondition::Pinned {
                anchor: pts[0],
                stiffness,
            },
        );
        let body = Body::filament("filament", self.filament.thick(f)?, pts)?;
        Ok(Parts::new(vec![body], poiseuille_flow(c)?))
    }
}
