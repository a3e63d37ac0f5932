//! Ch. 5: a filament clamped upright on the bottom wall in oscillatory channel flow.

use super::{Parts, Scene};
use crate::body::{Body, End, EndCondition};
use crate::error::ConfigError;
use crate::fluid::{Driving, FlowParams};
use crate::grid::Grid;
use crate::scene::params::positive;
use crate::scene::parts::{Common, Elastic, tether_stiffness};
use crate::typed_params;
use std::f64::consts::PI;

typed_params! {
    /// Parameters of `scenes/oscillatory_tethered.toml` beyond the common ones.
    pub struct OscillatoryTethered {
        /// Strouhal number: g(t) = (12/Re)·sin(π·St·t + phase).
        st: f64 = "St",
        /// Phase of the driving, radians (0: SOF, π/2: SOFPS).
        phase: f64 = "phase",
        /// x of the clamped base on the bottom wall.
        x0: f64 = "x0",
        ..filament: Elastic,
    }
}

impl Scene for OscillatoryTethered {
    const ORDER: u32 = 5;
    const FILAMENTS: u128 = 1;

    fn construct(&self, c: &Common, _grid: &Grid) -> Result<Parts, ConfigError> {
        let re = positive("Re", c.re)?;
        let (f, pts) = self.filament.straight([self.x0, 0.0], 0.5 * PI)?;
        let stiffness = tether_stiffness(c, &f)?;
        let f = f.with_end(
            End::First,
            EndCondition::Clamped {
                anchors: [pts[0], pts[1]],
                stiffness,
            },
        );
        let body = Body::filament("filament", self.filament.thick(f)?, pts)?;
        let flow = FlowParams {
            re,
            driving: Driving::Oscillatory {
                amplitude: 12.0 / re,
                omega: PI * positive("St", self.st)?,
                phase: self.phase,
            },
            wall_bottom: 0.0,
            wall_top: 0.0,
            advection: c.advection,
        };
        Ok(Parts::new(vec![body], flow))
    }
}
