//! Ch. 3: Poiseuille flow through a channel split by two rigid target-point walls (straight,
//! crest–crest or crest–trough); records velocity profiles at a crest and a trough.

use super::{Parts, Scene};
use crate::body::{Body, TargetWall, WavyConfig};
use crate::error::ConfigError;
use crate::grid::Grid;
use crate::scene::params::{non_negative, positive};
use crate::scene::parts::{Common, poiseuille_flow};
use crate::typed_params;

typed_params! {
    /// Parameters of `scenes/wavy_channel.toml` beyond the common ones.
    pub struct WavyChannel {
        /// straight, CC (crest–crest) or CT (crest–trough).
        geometry: String = "geometry",
        /// Wave amplitude.
        a: f64 = "A",
        /// Wavelength.
        wl: f64 = "WL",
        y_bottom: f64 = "y_bottom",
        y_top: f64 = "y_top",
        wall_points: usize = "wall_points",
        /// Penalty stiffness of the target points (eq. 3.5).
        s: f64 = "S",
        /// Zig-zag filter cut-off, in kernel widths: grid spacings hx with the 4-point
        /// kernels, σ with the Gaussian.
        wall_filter: f64 = "wall_filter",
    }
}

impl Scene for WavyChannel {
    const ORDER: u32 = 1;
    const FILAMENTS: u128 = 0;

    fn construct(&self, c: &Common, grid: &Grid) -> Result<Parts, ConfigError> {
        let lx = grid.lx;
        let n = self.wall_points;
        let s = non_negative("S", self.s)?;
        let (yb, yt) = (self.y_bottom, self.y_top);
        if yb >= yt {
            return Err(ConfigError::invalid(
                "y_bottom",
                format!("lower wall {yb} must lie below upper wall {yt}"),
            ));
        }
        let (a, wl) = (non_negative("A", self.a)?, positive("WL", self.wl)?);
        let (bottom, top) = match self.geometry.as_str() {
            "straight" => (
                TargetWall::straight(yb, lx, n, s)?,
                TargetWall::straight(yt, lx, n, s)?,
            ),
            g @ ("CC" | "CT") => {
                let cfg: WavyConfig = g.parse()?;
                TargetWall::wavy_pair(cfg, yb, yt, a, wl, lx, n, s)?
            }
            g => {
                return Err(ConfigError::invalid(
                    "geometry",
                    format!("`{g}` is not one of straight, CC, CT"),
                ));
            }
        };
        // in kernel widths: hx with the 4-point kernels, σ with the Gaussian (whose width, and
        // so the wall modes it barely spreads, stays put when the grid is refined)
        // (a Gaussian without a valid σ is refused by the scene build)
        let kernel = &c.numerics.kernel;
        let width = if kernel.is_gaussian() {
            kernel.sigma()
        } else {
            grid.hx
        };
        let cutoff = non_negative("wall_filter", self.wall_filter)? * width;
        let (bottom, top) = (
            bottom.with_filter(cutoff, lx)?,
            top.with_filter(cutoff, lx)?,
        );
        let bodies = vec![
            Body::wall("wall_bottom", bottom),
            Body::wall("wall_top", top),
        ];
        let mut parts = Parts::new(bodies, poiseuille_flow(c)?);
        // crest of the bottom wall at x = WL/4, trough at 3WL/4 (sin phase), in the middle wave
        let x_mid = (0.5 * lx / wl).floor() * wl;
        parts.profile_stations = vec![
            ("crest".into(), x_mid + 0.25 * wl),
            ("trough".into(), x_mid + 0.75 * wl),
            ("inlet".into(), 0.0),
        ];
        Ok(parts)
    }
}
