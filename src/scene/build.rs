//! Construction of a [`Simulation`] from a scene's resolved parameters, with every check that
//! can be made before the run (bad values are refused here, naming the field).

use super::params::Params;
use crate::body::{Body, Contact, End, EndCondition, Filament, TargetWall, WavyConfig};
use crate::error::ConfigError;
use crate::fluid::{Driving, FlowParams, FluidState, exact};
use crate::grid::{Grid, MacVector};
use crate::ib::Kernel;
use crate::sim::{Guard, Simulation};
use crate::stepper::Scheme;
use std::f64::consts::PI;

/// What the observers need to know about a built scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneLayout {
    pub scene: String,
    /// Indices of the bodies that are filaments or membranes (observed shapes).
    pub filaments: Vec<usize>,
    /// For the membrane scene: the x of the cross-section through the membrane mid-point.
    pub membrane_section_x: Option<f64>,
    /// For the wavy channel: the x stations of the velocity profiles (crest and trough).
    pub profile_stations: Vec<(String, f64)>,
    pub t_end: f64,
    pub sample_dt: f64,
    pub frames: usize,
    /// The scene's contact range (multi-body scenes, even with the repulsion off): gaps below
    /// [`crate::body::contact::TOUCH_FRACTION`] of it flag the case as `bodies_touched`.
    pub contact_range: Option<f64>,
}

/// A simulation ready to run, and its layout.
pub struct Built {
    pub sim: Simulation,
    pub layout: SceneLayout,
}

/// Largest grid accepted (cells), to refuse runs that cannot fit in memory by mistake.
const MAX_CELLS: usize = 1 << 24;

fn grid_from(p: &Params) -> Result<Grid, ConfigError> {
    let nx = p.usize("nx")?;
    let ny = p.usize("ny")?;
    let lx = p.positive("Lx")?;
    let ly = p.positive("Ly")?;
    // checked: 8589934592 × 2147483648 wraps to 0 in usize
    if nx.checked_mul(ny).is_none_or(|c| c > MAX_CELLS) {
        return Err(ConfigError::invalid(
            "nx",
            format!("{nx}×{ny} cells is more than the {MAX_CELLS} allowed"),
        ));
    }
    let grid = Grid::new(nx, ny, lx, ly)?;
    let aspect = grid.hx / grid.hy;
    if !(0.25..=4.0).contains(&aspect) {
        return Err(ConfigError::invalid(
            "nx",
            format!(
                "cells are {:.4}×{:.4} (aspect {aspect:.2}); the IB kernel needs hx/hy within [0.25, 4]: \
                 choose nx ≈ {} for ny = {ny}",
                grid.hx,
                grid.hy,
                (lx / ly * ny as f64).round()
            ),
        ));
    }
    Ok(grid)
}

/// The filament with the scene's `thickness` (absent or 0: the thesis's line of points).
fn thick(p: &Params, f: Filament) -> Result<Filament, ConfigError> {
    match p.0.get("thickness") {
        None => Ok(f),
        Some(_) => f.with_thickness(p.non_negative("thickness")?),
    }
}

fn tether(p: &Params, f: &Filament) -> Result<f64, ConfigError> {
    let s = p.non_negative("tether_S")?;
    Ok(if s == 0.0 {
        f.default_tether_stiffness()
    } else {
        s
    })
}

/// A filament centred at `centre` (moved by `offset_x`, `offset_y`), tilted `angle_deg` to the
/// +x axis: straight, plus the seed shape `w(ξ) = L·(seed_c·cos πξ + seed_s·sin 2πξ)` normal
/// to its chord, ξ = s/L − ½ ∈ [−½, ½].
///
/// Why a seed: a straight filament centred in the channel is point-symmetric, and so is the
/// shear flow, so without one only shapes of that symmetry (the S mode) can grow, and the C
/// mode, which buckles at a lower load, appears only through round-off or the grid. `seed_c`
/// (even, C) and `seed_s` (odd, S) make the perturbation stated. The shape is built from its
/// tangent angle so every link keeps exactly the rest spacing.
fn centred_filament(
    p: &Params,
    centre: [f64; 2],
    angle_deg: f64,
) -> Result<(Filament, Vec<[f64; 2]>), ConfigError> {
    let l = p.positive("L")?;
    let n = p.usize("N")?;
    let a = angle_deg.to_radians();
    let (seed_c, seed_s) = (p.f64("seed_c")?, p.f64("seed_s")?);
    for (key, v) in [("seed_c", seed_c), ("seed_s", seed_s)] {
        if !(v.is_finite() && v.abs() <= 0.25) {
            return Err(ConfigError::invalid(
                key,
                format!("seed amplitude {v} must be finite and within ±0.25 (a fraction of L)"),
            ));
        }
    }
    let centre = [
        centre[0] + p.f64("offset_x")?,
        centre[1] + p.f64("offset_y")?,
    ];
    let (f, mut pts) = Filament::straight(
        [0.0, 0.0],
        0.0,
        l,
        n,
        p.non_negative("Ks")?,
        p.non_negative("Kb")?,
    )?;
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
    // Put the chord's middle at `centre` and turn the chord to `angle_deg`.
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

fn shear_flow(p: &Params, ly: f64) -> Result<(FlowParams, f64), ConfigError> {
    let k = p.f64("K")?;
    if !k.is_finite() {
        return Err(ConfigError::invalid("K", "shear rate must be finite"));
    }
    let u_wall = 0.5 * k * ly;
    let flow = FlowParams {
        re: p.positive("Re")?,
        driving: Driving::Constant(0.0),
        wall_bottom: -u_wall,
        wall_top: u_wall,
        advection: p.bool("advection")?,
    };
    Ok((flow, u_wall))
}

fn poiseuille_flow(p: &Params) -> Result<FlowParams, ConfigError> {
    let re = p.positive("Re")?;
    Ok(FlowParams {
        re,
        driving: Driving::Constant(12.0 / re),
        wall_bottom: 0.0,
        wall_top: 0.0,
        advection: p.bool("advection")?,
    })
}

/// The fluid's initial state: at rest, or the developed profile of the flow.
fn initial_state(p: &Params, grid: &Grid, flow: &FlowParams) -> Result<FluidState, ConfigError> {
    let mut state = FluidState::at_rest(grid);
    match p.choice("start", &["rest", "developed"])? {
        "rest" => {}
        _ => {
            let g = match flow.driving {
                Driving::Constant(g) => g,
                Driving::Oscillatory { .. } => 0.0,
            };
            let mut vel = MacVector::zeros(grid);
            for j in 0..grid.ny {
                let y = (j as f64 + 0.5) * grid.hy;
                let u = exact::couette(y, grid.ly, flow.wall_bottom, flow.wall_top)
                    + exact::poiseuille(y, grid.ly, g, flow.nu());
                vel.u[j * grid.nx..(j + 1) * grid.nx]
                    .iter_mut()
                    .for_each(|x| *x = u);
            }
            state.vel = vel;
        }
    }
    Ok(state)
}

/// Build the named scene from resolved parameters.
pub fn build(scene: &str, p: &Params) -> Result<Built, ConfigError> {
    // before any allocation: a mistyped size must be an error, not an abort
    super::memory::check(scene, p)?;
    let grid = grid_from(p)?;
    let dt = p.positive("dt")?;
    let t_end = p.positive("t_end")?;
    let sample_dt = p.positive("sample_dt")?;
    let kernel: Kernel = p.str("kernel")?.parse().map_err(|_| {
        ConfigError::invalid(
            "kernel",
            format!(
                "`{}` is not a kernel; known: cosine, peskin",
                p.str("kernel").unwrap_or("")
            ),
        )
    })?;
    let scheme: Scheme = p.str("scheme")?.parse()?;
    let guard = Guard {
        cfl_max: p.positive("cfl_max")?,
        length_error_max: p.positive("length_error_max")?,
    };
    if dt > t_end {
        return Err(ConfigError::invalid(
            "dt",
            format!("dt = {dt} is larger than t_end = {t_end}"),
        ));
    }
    let (lx, ly) = (grid.lx, grid.ly);
    let mut layout = SceneLayout {
        scene: scene.to_string(),
        filaments: vec![],
        membrane_section_x: None,
        profile_stations: vec![],
        t_end,
        sample_dt,
        frames: p.usize("frames")?,
        contact_range: None,
    };
    let mut bodies = Vec::new();
    let flow = match scene {
        "tethered_filament" => {
            let a = p.f64("angle")?.to_radians();
            let (f, pts) = Filament::straight(
                [p.f64("x0")?, p.f64("y0")?],
                a,
                p.positive("L")?,
                p.usize("N")?,
                p.non_negative("Ks")?,
                p.non_negative("Kb")?,
            )?;
            let s = tether(p, &f)?;
            let f = f.with_end(
                End::First,
                EndCondition::Pinned {
                    anchor: pts[0],
                    stiffness: s,
                },
            );
            bodies.push(Body::filament("filament", thick(p, f)?, pts)?);
            poiseuille_flow(p)?
        }
        "free_filament_shear" => {
            let (f, pts) = centred_filament(p, [0.5 * lx, 0.5 * ly], p.f64("angle")?)?;
            bodies.push(Body::filament("filament", thick(p, f)?, pts)?);
            shear_flow(p, ly)?.0
        }
        "diatom_shear" => {
            let (f, pts) = centred_filament(p, [p.f64("x0")?, p.f64("y0")?], p.f64("angle")?)?;
            bodies.push(Body::filament("diatom", thick(p, f)?, pts)?);
            shear_flow(p, ly)?.0
        }
        "two_filaments_shear" => {
            let d = p.positive("D")?;
            let angle = p.f64("angle")?;
            let l = p.positive("L")?;
            let reach = l * angle.to_radians().cos().abs();
            if d <= reach {
                return Err(ConfigError::invalid(
                    "D",
                    format!(
                        "mid-points {d} apart overlap filaments of horizontal extent {reach:.4}"
                    ),
                ));
            }
            for (name, xc) in [
                ("filament1", 0.5 * lx - 0.5 * d),
                ("filament2", 0.5 * lx + 0.5 * d),
            ] {
                let (f, pts) = centred_filament(p, [xc, 0.5 * ly], angle)?;
                bodies.push(Body::filament(name, thick(p, f)?, pts)?);
            }
            shear_flow(p, ly)?.0
        }
        "oscillatory_tethered" => {
            let re = p.positive("Re")?;
            let (f, pts) = Filament::straight(
                [p.f64("x0")?, 0.0],
                0.5 * PI,
                p.positive("L")?,
                p.usize("N")?,
                p.non_negative("Ks")?,
                p.non_negative("Kb")?,
            )?;
            let s = tether(p, &f)?;
            let f = f.with_end(
                End::First,
                EndCondition::Clamped {
                    anchors: [pts[0], pts[1]],
                    stiffness: s,
                },
            );
            bodies.push(Body::filament("filament", thick(p, f)?, pts)?);
            FlowParams {
                re,
                driving: Driving::Oscillatory {
                    amplitude: 12.0 / re,
                    omega: PI * p.positive("St")?,
                    phase: p.f64("phase")?,
                },
                wall_bottom: 0.0,
                wall_top: 0.0,
                advection: p.bool("advection")?,
            }
        }
        "membrane" => {
            let l = p.positive("L")?;
            let x0 = p.f64("x0")?;
            let hy = p.f64("Hy")?;
            if x0 + l > lx {
                return Err(ConfigError::invalid(
                    "L",
                    format!("membrane from x = {x0} of length {l} leaves the channel (Lx = {lx})"),
                ));
            }
            let (f, mut pts) = Filament::straight(
                [x0, hy],
                0.0,
                l,
                p.usize("N")?,
                p.non_negative("Ks")?,
                p.non_negative("Kb")?,
            )?;
            // An optional half-sine bump breaks the up–down symmetry of Hy = 0.5 (ends stay put).
            let bump = p.f64("bump")? * l;
            let n = pts.len();
            for (k, q) in pts.iter_mut().enumerate() {
                q[1] += bump * (std::f64::consts::PI * k as f64 / (n - 1) as f64).sin();
            }
            let s = tether(p, &f)?;
            let last = *pts.last().expect("N ≥ 3");
            let f = f
                .with_end(
                    End::First,
                    EndCondition::Pinned {
                        anchor: pts[0],
                        stiffness: s,
                    },
                )
                .with_end(
                    End::Last,
                    EndCondition::Pinned {
                        anchor: last,
                        stiffness: s,
                    },
                );
            bodies.push(Body::filament("membrane", thick(p, f)?, pts)?);
            layout.membrane_section_x = Some(x0 + 0.5 * l);
            poiseuille_flow(p)?
        }
        "wavy_channel" => {
            let n = p.usize("wall_points")?;
            let s = p.non_negative("S")?;
            let (yb, yt) = (p.f64("y_bottom")?, p.f64("y_top")?);
            if yb >= yt {
                return Err(ConfigError::invalid(
                    "y_bottom",
                    format!("lower wall {yb} must lie below upper wall {yt}"),
                ));
            }
            let (a, wl) = (p.non_negative("A")?, p.positive("WL")?);
            let (bottom, top) = match p.choice("geometry", &["straight", "CC", "CT"])? {
                "straight" => (
                    TargetWall::straight(yb, lx, n, s)?,
                    TargetWall::straight(yt, lx, n, s)?,
                ),
                g => {
                    let cfg: WavyConfig = g.parse()?;
                    TargetWall::wavy_pair(cfg, yb, yt, a, wl, lx, n, s)?
                }
            };
            // Zig-zag filter cut-off, given in grid spacings hx (body::wall).
            let cutoff = p.non_negative("wall_filter")? * grid.hx;
            let (bottom, top) = (
                bottom.with_filter(cutoff, lx)?,
                top.with_filter(cutoff, lx)?,
            );
            bodies.push(Body::wall("wall_bottom", bottom));
            bodies.push(Body::wall("wall_top", top));
            // crest of the bottom wall at x = WL/4, trough at 3WL/4 (sin phase), in the middle wave
            let x_mid = (0.5 * lx / wl).floor() * wl;
            layout.profile_stations = vec![
                ("crest".into(), x_mid + 0.25 * wl),
                ("trough".into(), x_mid + 0.75 * wl),
                ("inlet".into(), 0.0),
            ];
            poiseuille_flow(p)?
        }
        other => {
            return Err(ConfigError::invalid(
                "scene",
                format!("no builder for scene `{other}`"),
            ));
        }
    };
    for b in &bodies {
        b.validate(&grid)?;
    }
    layout.filaments = bodies
        .iter()
        .enumerate()
        .filter(|(_, b)| !b.is_wall())
        .map(|(k, _)| k)
        .collect();
    let initial = initial_state(p, &grid, &flow)?;
    let mut sim = Simulation::new(grid, flow, initial, bodies, kernel, scheme, dt, guard);
    let cells = p.non_negative("spacing_filter")?;
    sim.spacing_cutoff = (cells > 0.0).then(|| cells * grid.hx.max(grid.hy));
    // Contact parameters exist only in the scenes with several filaments.
    if p.0.contains_key("contact") {
        let law = Contact::new(p.f64("contact_range")?, p.f64("contact_strength")?)?;
        layout.contact_range = Some(law.range);
        sim.contact = p.bool("contact")?.then_some(law);
    }
    Ok(Built { sim, layout })
}
