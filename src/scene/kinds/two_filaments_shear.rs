//! Ch. 7: two free filaments side by side in shear (tumbling, orbit classes, migration),
//! with the optional repulsion between them.

use super::{Parts, Scene};
use crate::body::Body;
use crate::error::ConfigError;
use crate::grid::Grid;
use crate::scene::params::positive;
use crate::scene::parts::{
    Common, ContactParams, Elastic, Placement, centred_filament, hydrodynamic_radius, shear_flow,
};
use crate::typed_params;

typed_params! {
    /// Parameters of `scenes/two_filaments_shear.toml` beyond the common ones.
    pub struct TwoFilamentsShear {
        /// Shear rate: the walls move at ∓K·Ly/2.
        k: f64 = "K",
        /// Distance between the filaments' mid-points.
        d: f64 = "D",
        ..filament: Elastic,
        ..placement: Placement,
        ..contact: ContactParams,
    }
}

impl Scene for TwoFilamentsShear {
    const ORDER: u32 = 7;
    const FILAMENTS: u128 = 2;
    const ACCURACY_TARGET: f64 = 0.01;

    fn construct(&self, c: &Common, grid: &Grid) -> Result<Parts, ConfigError> {
        let d = positive("D", self.d)?;
        let l = positive("L", self.filament.length)?;
        let reach = l * self.placement.angle.to_radians().cos().abs();
        if d <= reach {
            return Err(ConfigError::invalid(
                "D",
                format!("mid-points {d} apart overlap filaments of horizontal extent {reach:.4}"),
            ));
        }
        let mut bodies = Vec::new();
        for (name, xc) in [
            ("filament1", 0.5 * grid.lx - 0.5 * d),
            ("filament2", 0.5 * grid.lx + 0.5 * d),
        ] {
            let (f, pts) = centred_filament(&self.filament, &self.placement, [xc, 0.5 * grid.ly])?;
            bodies.push(Body::filament(name, self.filament.thick(f)?, pts)?);
        }
        let law = self.contact.law(hydrodynamic_radius(c, grid)?)?;
        let shapes: Vec<&[[f64; 2]]> = bodies.iter().map(|b| b.shape()).collect();
        law.check_start(&shapes, grid.lx, self.contact.on)?;
        let mut parts = Parts::new(bodies, shear_flow(c, self.k, grid.ly)?);
        parts.contact = Some((law, self.contact.on));
        Ok(parts)
    }
}
