//! Parameter groups and construction pieces that several scenes share: the parameters every
//! scene has ([`Common`]), an elastic filament ([`Elastic`]), the placement of a free
//! filament ([`Placement`]), and the two driving flows. Each scene file in
//! [`super::kinds`] combines them with its own keys.

use super::numerics::Numerics;
use super::params::{Params, non_negative, positive};
use crate::body::{Contact, Filament, RIBBON_STIFFNESS};
use crate::error::ConfigError;
use crate::fluid::{Driving, FlowParams};
use crate::typed_params;
use std::f64::consts::PI;

typed_params! {
    /// Parameters every scene has: the keys of `scenes/common.toml`, and the channel (`Lx`,
    /// `Ly`, `Re`), which every scene file sets itself. The grid, step, scheme and kernel are
    /// its [`Numerics`].
    pub struct Common {
        re: f64 = "Re",
        t_end: f64 = "t_end",
        advection: bool = "advection",
        start: String = "start",
        sample_dt: f64 = "sample_dt",
        frames: usize = "frames",
        cfl_max: f64 = "cfl_max",
        length_error_max: f64 = "length_error_max",
        spacing_filter: f64 = "spacing_filter",
        /// Bend modes removed below this many kernel widths (absent in older case files: off).
        bend_filter: Option<f64> = "bend_filter",
        /// c of the spacing rule with N = 0 ([`resolve_points`]); absent in older case files.
        point_spacing: Option<f64> = "point_spacing",
        tether_s: f64 = "tether_S",
        /// Absent in case files from before the channel's Stokeslet: free space.
        stokeslet_walls: Option<bool> = "stokeslet_walls",
        /// Scheme stokeslet: link lengths held by line tension (absent in older case files: off).
        inextensible: Option<bool> = "inextensible",
        /// Bending by the trapezoid rule with the end terms (absent in older case files: off).
        bending_trapezoid: Option<bool> = "bending_trapezoid",
        ..numerics: Numerics,
    }
}

typed_params! {
    /// One elastic filament or membrane: length, points, moduli and optional thickness.
    pub struct Elastic {
        length: f64 = "L",
        points: usize = "N",
        ks: f64 = "Ks",
        kb: f64 = "Kb",
        /// Absent in case files older than the parameter: a line of points.
        thickness: Option<f64> = "thickness",
        /// Factor `c` of the satellite springs `S = c·Ks/thickness` (absent: 0.25).
        thickness_stiffness: Option<f64> = "thickness_stiffness",
    }
}

impl Elastic {
    /// A straight filament from `start` at `angle` (radians), with its rest spacing.
    pub fn straight(
        &self,
        start: [f64; 2],
        angle: f64,
    ) -> Result<(Filament, Vec<[f64; 2]>), ConfigError> {
        Filament::straight(
            start,
            angle,
            positive("L", self.length)?,
            self.points,
            non_negative("Ks", self.ks)?,
            non_negative("Kb", self.kb)?,
        )
    }

    /// `f` with the scene's thickness (absent or 0: the thesis's line of points).
    pub fn thick(&self, f: Filament) -> Result<Filament, ConfigError> {
        match self.thickness {
            None => Ok(f),
            Some(t) => f.with_thickness(
                non_negative("thickness", t)?,
                positive(
                    "thickness_stiffness",
                    self.thickness_stiffness.unwrap_or(RIBBON_STIFFNESS),
                )?,
            ),
        }
    }
}

typed_params! {
    /// Where a free filament starts: its tilt, seed shape and offset from its nominal centre.
    pub struct Placement {
        angle: f64 = "angle",
        seed_c: f64 = "seed_c",
        seed_s: f64 = "seed_s",
        offset_x: f64 = "offset_x",
        offset_y: f64 = "offset_y",
    }
}

typed_params! {
    /// The repulsion between filaments (`body::contact`).
    pub struct ContactParams {
        on: bool = "contact",
        range: f64 = "contact_range",
        strength: f64 = "contact_strength",
        /// Absent in case files older than it; used only with `contact_range = 0`.
        gap: Option<f64> = "contact_gap",
    }
}

impl ContactParams {
    /// The checked law (built even when it is off: its range still flags touching bodies):
    /// `contact_range > 0` is a length (the round-5 law); `contact_range = 0` measures the
    /// range in the bodies' hydrodynamic radius `radius`, acting below `contact_gap` radii
    /// of surface gap ([`Contact::in_radii`]).
    pub fn law(&self, radius: f64) -> Result<Contact, ConfigError> {
        if self.range == 0.0 {
            Contact::in_radii(self.gap.unwrap_or(1.0), radius, self.strength)
        } else {
            Contact::new(self.range, self.strength)
        }
    }
}

/// The hydrodynamic radius a of the scene's IB points on `grid` (the Gaussian: 1.4986σ;
/// the 4-point kernels: ≈ 1.04h; [`crate::ib::Kernel::hydrodynamic_radius`]).
pub fn hydrodynamic_radius(c: &Common, grid: &crate::grid::Grid) -> Result<f64, ConfigError> {
    let kernel = c.numerics.kernel.kernel()?;
    Ok(kernel.hydrodynamic_radius(grid.hx.max(grid.hy)))
}

/// Stiffness of the springs holding a tethered end: `tether_S`, or 0 for the filament's own
/// `Ks/ds + Kb/ds³`.
pub fn tether_stiffness(c: &Common, f: &Filament) -> Result<f64, ConfigError> {
    let s = non_negative("tether_S", c.tether_s)?;
    Ok(if s == 0.0 {
        f.default_tether_stiffness()
    } else {
        s
    })
}

/// A filament centred at `centre` (moved by `offset_x`, `offset_y`), tilted `angle` degrees to
/// the +x axis: straight, plus the seed shape `w(ξ) = L·(seed_c·cos πξ + seed_s·sin 2πξ)`
/// normal to its chord, ξ = s/L − ½ ∈ [−½, ½].
///
/// Why a seed: a straight filament centred in the channel is point-symmetric, and so is the
/// shear flow, so without one only shapes of that symmetry (the S mode) can grow, and the C
/// mode, which buckles at a lower load, appears only through round-off or the grid. `seed_c`
/// (even, C) and `seed_s` (odd, S) make the perturbation stated. The shape is built from its
/// tangent angle so every link keeps exactly the rest spacing.
pub fn centred_filament(
    e: &Elastic,
    pl: &Placement,
    centre: [f64; 2],
) -> Result<(Filament, Vec<[f64; 2]>), ConfigError> {
    positive("L", e.length)?;
    let n = e.points;
    let a = pl.angle.to_radians();
    let (seed_c, seed_s) = (pl.seed_c, pl.seed_s);
    for (key, v) in [("seed_c", seed_c), ("seed_s", seed_s)] {
        if !(v.is_finite() && v.abs() <= 0.25) {
            return Err(ConfigError::invalid(
                key,
                format!("seed amplitude {v} must be finite and within ±0.25 (a fraction of L)"),
            ));
        }
    }
    let centre = [centre[0] + pl.offset_x, centre[1] + pl.offset_y];
    let (f, mut pts) = e.straight([0.0, 0.0], 0.0)?;
    if seed_c != 0.0 || seed_s != 0.0 {
        // dw/ds at each link's middle gives its angle to the chord.
        let slope =
            |xi: f64| -PI * seed_c * (PI * xi).sin() + 2.0 * PI * seed_s * (2.0 * PI * xi).cos();
        let mut q = [0.0, 0.0];
        for (k, p) in pts.iter_mut().enumerate().skip(1) {
            let xi = (k as f64 - 0.5) / (n - 1) as f64 - 0.5;
            let phi = slope(xi).atan();
            q = [q[0] + f.ds * phi.cos(), q[1] + f.ds * phi.sin()];
            *p = q;
        }
    }
    // Put the chord's middle at `centre` and turn the chord to `angle`.
    let (first, last) = (pts[0], pts[n - 1]);
    let chord = (last[1] - first[1]).atan2(last[0] - first[0]);
    let mid = [0.5 * (first[0] + last[0]), 0.5 * (first[1] + last[1])];
    let (sin, cos) = (a - chord).sin_cos();
    let placed = pts
        .iter()
        .map(|q| {
            let d = [q[0] - mid[0], q[1] - mid[1]];
            [
                centre[0] + cos * d[0] - sin * d[1],
                centre[1] + sin * d[0] + cos * d[1],
            ]
        })
        .collect();
    Ok((f, placed))
}

/// Planar shear at rate `k`: the walls move at ∓k·ly/2, no pressure gradient.
pub fn shear_flow(c: &Common, k: f64, ly: f64) -> Result<FlowParams, ConfigError> {
    if !k.is_finite() {
        return Err(ConfigError::invalid("K", "shear rate must be finite"));
    }
    let u_wall = 0.5 * k * ly;
    Ok(FlowParams {
        re: positive("Re", c.re)?,
        driving: Driving::Constant(0.0),
        wall_bottom: -u_wall,
        wall_top: u_wall,
        advection: c.advection,
    })
}

/// Poiseuille flow of mean velocity 1: the driving gradient 12/Re between fixed walls.
pub fn poiseuille_flow(c: &Common) -> Result<FlowParams, ConfigError> {
    let re = positive("Re", c.re)?;
    Ok(FlowParams {
        re,
        driving: Driving::Constant(12.0 / re),
        wall_bottom: 0.0,
        wall_top: 0.0,
        advection: c.advection,
    })
}

/// The points of a body of length `length` at spacing at most `ds_max`: the fewest N with
/// `length/(N − 1) ≤ ds_max` (at least 3).
pub fn points_for(length: f64, ds_max: f64) -> usize {
    // a ratio that is an integer up to round-off must not gain a point
    let links = (length / ds_max * (1.0 - 1e-9)).ceil();
    (links as usize + 1).max(3)
}

/// Resolves the spacing rule (issue 33, SPEC §11 "resolution follows the body"): a scene
/// with `N = 0` gets `N = points_for(L, point_spacing × kernel width)`, so every length of a
/// campaign is resolved alike. An explicit N > 0 is kept (and `point_spacing` is then not
/// part of the case id: `case::id`). Returns whether N was set.
pub fn resolve_points(p: &mut Params) -> Result<bool, ConfigError> {
    if !(p.contains("N") && p.contains("point_spacing") && p.contains("L")) {
        return Ok(false);
    }
    if p.usize("N")? != 0 {
        return Ok(false);
    }
    let c = p.positive("point_spacing")?;
    let width = p.kernel_width()?;
    let n = points_for(p.positive("L")?, c * width);
    p.set("N", n)?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spacing rule resolves every filament length to the same ds/σ (within one link's
    /// rounding), never coarser than point_spacing·σ; an explicit N stays.
    #[test]
    fn the_spacing_rule_gives_one_ds_over_sigma_for_every_length() {
        let base = crate::scene::scene("two_filaments_shear").unwrap().defaults;
        let sigma = base.kernel_spec().unwrap().sigma();
        let c = base.f64("point_spacing").unwrap();
        let mut ratios = Vec::new();
        for l in [0.1, 0.2, 0.3] {
            let mut p = base.clone();
            p.set("L", l).unwrap();
            p.set("N", 0usize).unwrap();
            assert!(resolve_points(&mut p).unwrap());
            let n = p.usize("N").unwrap();
            let r = l / (n - 1) as f64 / sigma;
            assert!(
                r <= c * (1.0 + 1e-12) && r > c * (1.0 - 1.0 / (n - 1) as f64),
                "{l}: {r}"
            );
            ratios.push(r);
        }
        let (lo, hi) = ratios
            .iter()
            .fold((f64::MAX, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
        assert!(hi / lo < 1.01, "{ratios:?}");
        // 4-point kernels: ds in cells
        let mut p = base.clone();
        p.apply_text(&["kernel=peskin", "kernel_sigma=0", "N=0"].map(String::from))
            .unwrap();
        resolve_points(&mut p).unwrap();
        assert_eq!(p.usize("N").unwrap(), points_for(0.2, c / 128.0));
        // an explicit N is kept (and is what its id is made of: case::id's tests)
        let mut q = base.clone();
        assert!(!resolve_points(&mut q).unwrap());
        assert_eq!(q.usize("N").unwrap(), 26);
        assert_eq!(points_for(0.2, 0.01), 21, "an exact ratio gains no point");
    }
}
