//! Ch. 6: a membrane pinned at both ends in Poiseuille flow; records the flow-rate split at
//! the cross-section through its mid-point.

use super::{Parts, Scene};
use crate::body::{Body, End, EndCondition};
use crate::error::ConfigError;
use crate::grid::Grid;
use crate::scene::params::positive;
use crate::scene::parts::{Common, Elastic, poiseuille_flow, tether_stiffness};
use crate::typed_params;

typed_params! {
    /// Parameters of `scenes/membrane.toml` beyond the common ones.
    pub struct Membrane {
        /// Height of both ends.
        hy: f64 = "Hy",
        /// x of the leading (upstream) end.
        x0: f64 = "x0",
        /// Initial half-sine bump, as a fraction of L.
        bump: f64 = "bump",
        ..filament: Elastic,
    }
}

impl Scene for Membrane {
    const ORDER: u32 = 6;
    const FILAMENTS: u128 = 1;
    const ACCURACY_TARGET: f64 = 0.001;

    fn construct(&self, c: &Common, grid: &Grid) -> Result<Parts, ConfigError> {
        let l = positive("L", self.filament.length)?;
        let (x0, hy) = (self.x0, self.hy);
        if x0 + l > grid.lx {
            return Err(ConfigError::invalid(
                "L",
                format!(
                    "membrane from x = {x0} of length {l} leaves the channel (Lx = {})",
                    grid.lx
                ),
            ));
        }
        let (f, mut pts) = self.filament.straight([x0, hy], 0.0)?;
        // An optional half-sine bump breaks the up–down symmetry of Hy = 0.5 (ends stay put).
        let bump = self.bump * l;
        let n = pts.len();
        for (k, q) in pts.iter_mut().enumerate() {
            q[1] += bump * (std::f64::consts::PI * k as f64 / (n - 1) as f64).sin();
        }
        let stiffness = tether_stiffness(c, &f)?;
        let last = *pts.last().expect("N ≥ 3");
        let f = f
            .with_end(
                End::First,
                EndCondition::Pinned {
                    anchor: pts[0],
                    stiffness,
                },
            )
            .with_end(
                End::Last,
                EndCondition::Pinned {
                    anchor: last,
                    stiffness,
                },
            );
        let body = Body::filament("membrane", self.filament.thick(f)?, pts)?;
        let mut parts = Parts::new(vec![body], poiseuille_flow(c)?);
        parts.membrane_section_x = Some(x0 + 0.5 * l);
        Ok(parts)
    }
}
