//! Construction of a [`Simulation`] from a scene's resolved parameters, with every check that
//! can be made before the run (bad values are refused here, naming the field): the parts
//! every scene shares (grid, scheme, kernel, guard, initial flow, spacing filter) here, the
//! bodies and flow by the scene's own [`super::kinds::Scene`] impl.

use super::key;
use super::numerics::{GridSpec, KernelSpec};
use super::params::{Params, non_negative, positive};
use super::parts::Common;
use super::typed::FromParams;
use crate::error::ConfigError;
use crate::fluid::{Driving, FlowParams, FluidState, exact};
use crate::grid::{Grid, MacVector};
use crate::ib::{GAUSSIAN_CUTOFF, GAUSSIAN_MAX_CELLS, GAUSSIAN_MIN_CELLS, Kernel};
use crate::sim::{Guard, Simulation};
use crate::stepper::Scheme;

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

fn grid_from(g: &GridSpec) -> Result<Grid, ConfigError> {
    let (nx, ny) = (g.nx, g.ny);
    let lx = positive(key::LX, g.lx)?;
    let ly = positive(key::LY, g.ly)?;
    // checked: 8589934592 × 2147483648 wraps to 0 in usize
    if nx.checked_mul(ny).is_none_or(|c| c > MAX_CELLS) {
        return Err(ConfigError::invalid(
            key::NX,
            format!("{nx}×{ny} cells is more than the {MAX_CELLS} allowed"),
        ));
    }
    let grid = Grid::new(nx, ny, lx, ly)?;
    let aspect = grid.hx / grid.hy;
    if !(0.25..=4.0).contains(&aspect) {
        return Err(ConfigError::invalid(
            key::NX,
            format!(
                "cells are {:.4}×{:.4} (aspect {aspect:.2}); the IB kernel needs hx/hy within \
                 [0.25, 4]: \
                 choose nx ≈ {} for ny = {ny}",
                grid.hx,
                grid.hy,
                (lx / ly * ny as f64).round()
            ),
        ));
    }
    Ok(grid)
}

/// The delta kernel, with the Gaussian's width checked against the grid.
fn kernel_from(k: &KernelSpec, grid: &Grid) -> Result<Kernel, ConfigError> {
    let kernel = k.kernel()?;
    let sigma = k.sigma();
    if !kernel.is_gaussian() {
        if sigma != 0.0 {
            return Err(ConfigError::invalid(
                key::KERNEL_SIGMA,
                format!(
                    "kernel_sigma = {sigma} is a width of the Gaussian kernel only; set \
                     kernel = \"gaussian\" or leave it at 0 with `{}`",
                    kernel.name()
                ),
            ));
        }
        return Ok(kernel);
    }
    let h_max = grid.hx.max(grid.hy);
    let h_min = grid.hx.min(grid.hy);
    if !(sigma.is_finite() && sigma >= GAUSSIAN_MIN_CELLS * h_max * (1.0 - 1e-12)) {
        return Err(ConfigError::invalid(
            key::KERNEL_SIGMA,
            format!(
                "the Gaussian kernel needs σ ≥ one grid spacing ({h_max:.4e}) for its lattice \
                 sums to be placement-independent; got kernel_sigma = {sigma} (refine the grid \
                 or widen σ)"
            ),
        ));
    }
    if sigma > GAUSSIAN_MAX_CELLS * h_min * (1.0 + 1e-12) {
        return Err(ConfigError::invalid(
            key::KERNEL_SIGMA,
            format!(
                "kernel_sigma = {sigma} is {:.2} grid spacings ({h_min:.4e}); the Gaussian \
                 stencil allows at most {GAUSSIAN_MAX_CELLS}: coarsen the grid or narrow σ",
                sigma / h_min
            ),
        ));
    }
    if 2.0 * GAUSSIAN_CUTOFF * sigma >= grid.lx {
        return Err(ConfigError::invalid(
            key::KERNEL_SIGMA,
            format!(
                "kernel_sigma = {sigma}: the Gaussian's {GAUSSIAN_CUTOFF}σ reach on both \
                 sides would wrap round the periodic channel (Lx = {})",
                grid.lx
            ),
        ));
    }
    Ok(kernel)
}

/// The fluid's initial state: at rest, or the developed profile of the flow.
fn initial_state(c: &Common, grid: &Grid, flow: &FlowParams) -> Result<FluidState, ConfigError> {
    let mut state = FluidState::at_rest(grid);
    match c.start.as_str() {
        "rest" => {}
        "developed" => {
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
        s => {
            return Err(ConfigError::invalid(
                "start",
                format!("`{s}` is not one of rest, developed"),
            ));
        }
    }
    Ok(state)
}

/// Build the named scene from resolved parameters.
pub fn build(scene: &str, p: &Params) -> Result<Built, ConfigError> {
    let entry = super::registry::entry(scene)?;
    // N = 0: the points follow the body (a sweep resolves this already; a case built from
    // the scene defaults directly is resolved here)
    let mut resolved = p.clone();
    super::parts::resolve_points(&mut resolved)?;
    let p = &resolved;
    // before any allocation: a mistyped size must be an error, not an abort
    super::memory::check(scene, p)?;
    let c = Common::from_params(p)?;
    let grid = grid_from(&c.numerics.grid)?;
    let dt = positive(key::DT, c.numerics.dt)?;
    let t_end = positive("t_end", c.t_end)?;
    let sample_dt = positive("sample_dt", c.sample_dt)?;
    let kernel = kernel_from(&c.numerics.kernel, &grid)?;
    let scheme: Scheme = c.numerics.scheme.parse()?;
    let guard = Guard {
        cfl_max: positive("cfl_max", c.cfl_max)?,
        length_error_max: positive("length_error_max", c.length_error_max)?,
    };
    if dt > t_end {
        return Err(ConfigError::invalid(
            key::DT,
            format!("dt = {dt} is larger than t_end = {t_end}"),
        ));
    }
    let mut parts = entry.scene.construct(p, &c, &grid)?;
    // a statement of the energy for every filament and membrane of the scene (the walls'
    // energy has no bending)
    if c.bending_trapezoid.unwrap_or(false) {
        for b in &mut parts.bodies {
            if let crate::body::BodyKind::Filament(f) = &mut b.kind {
                f.trapezoid_ends = true;
            }
        }
    }
    for b in &parts.bodies {
        b.validate(&grid, kernel)?;
    }
    if scheme == Scheme::Stokeslet {
        crate::stepper::stokeslet::check_scene(kernel, &parts.bodies)?;
    }
    let layout = SceneLayout {
        scene: scene.to_string(),
        filaments: parts
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| !b.is_wall())
            .map(|(k, _)| k)
            .collect(),
        membrane_section_x: parts.membrane_section_x,
        profile_stations: parts.profile_stations,
        t_end,
        sample_dt,
        frames: c.frames,
        contact_range: parts.contact.as_ref().map(|(law, _)| law.range),
    };
    let contact = parts.contact.and_then(|(law, on)| on.then_some(law));
    // a range in radii acts only at contact by design; the reach check is the length law's
    if let Some(law) = contact.as_ref().filter(|l| l.radius.is_none()) {
        check_contact_reach(law.range, kernel, &grid)?;
    }
    let initial = initial_state(&c, &grid, &parts.flow)?;
    let mut sim = Simulation::new(
        grid,
        parts.flow,
        initial,
        parts.bodies,
        kernel,
        scheme,
        dt,
        guard,
    );
    let widths = non_negative("spacing_filter", c.spacing_filter)?;
    sim.spacing_cutoff = (widths > 0.0).then(|| widths * kernel.width(&grid));
    let bends = non_negative("bend_filter", c.bend_filter.unwrap_or(0.0))?;
    sim.bend_cutoff = (bends > 0.0).then(|| bends * kernel.width(&grid));
    sim.contact = contact;
    sim.stokeslet_walls = scheme == Scheme::Stokeslet && c.stokeslet_walls.unwrap_or(false);
    sim.inextensible = c.inextensible.unwrap_or(false);
    if sim.inextensible {
        check_inextensible(scheme, kernel, &sim.bodies)?;
    }
    Ok(Built { sim, layout })
}

/// The closest point spacing, in Gaussian σ, at which the line tension of `inextensible` is
/// still determined: the smoothed flow moves a tension pattern of wavelength 2ds by a factor
/// of about exp(−(πσ/ds)²), so the saddle solve amplifies round-off as ds shrinks. Measured on
/// a straight stiff rod in shear (K = 32, Kb = 1, t = 3, results/inextensible/): it stays
/// straight and turns once at ds = 0.64σ and 0.85σ, bends by 0.05° at 0.61σ, and at 0.58σ
/// and closer turns four or five times, which a straight line of blobs cannot.
pub const INEXTENSIBLE_MIN_SPACING: f64 = 0.62;

/// `inextensible = true` is a constraint of the `stokeslet` solve on plain filaments (a thick
/// filament's satellites have no rest links to hold) whose points are at least
/// [`INEXTENSIBLE_MIN_SPACING`]·σ apart.
fn check_inextensible(
    scheme: Scheme,
    kernel: Kernel,
    bodies: &[crate::body::Body],
) -> Result<(), ConfigError> {
    if scheme != Scheme::Stokeslet {
        return Err(ConfigError::invalid(
            "inextensible",
            format!(
                "inextensible = true is solved by scheme = \"stokeslet\" only; this case has \
                 scheme = \"{}\" (set scheme = \"stokeslet\", or inextensible = false)",
                scheme.name()
            ),
        ));
    }
    if let Some(b) = bodies
        .iter()
        .find(|b| b.as_filament().is_some_and(|f| f.ribbon.is_some()))
    {
        return Err(ConfigError::invalid(
            "inextensible",
            format!(
                "inextensible = true holds the links of a line of points; the filament `{}` has \
                 a thickness (set thickness = 0)",
                b.name
            ),
        ));
    }
    let Kernel::Gaussian { sigma } = kernel else {
        return Ok(()); // the stokeslet scheme refuses the 4-point kernels itself
    };
    for b in bodies {
        let Some(f) = b.as_filament() else { continue };
        if f.ds < INEXTENSIBLE_MIN_SPACING * sigma {
            return Err(ConfigError::invalid(
                "N",
                format!(
                    "inextensible = true needs points at least {INEXTENSIBLE_MIN_SPACING}σ apart; \
                     the filament `{}` has ds = {:.4} = {:.2}σ (σ = {sigma}), where the line \
                     tension is not determined by the smoothed flow (results/inextensible/). \
                     Use N ≤ {} for this length",
                    b.name,
                    f.ds,
                    f.ds / sigma,
                    ((f.ds * (f.n_points - 1) as f64) / (INEXTENSIBLE_MIN_SPACING * sigma)).floor()
                        as usize
                        + 1
                ),
            ));
        }
    }
    Ok(())
}

/// The contact range must exceed the kernel's reach, or the repulsion between two points
/// inside one kernel moves them both alike and the bodies close in anyway (σ = 1/64 with the
/// range 0.05 = 3.2σ let the +5° quick.toml pair touch at a gap of 0.003; 0.08 = 5.1σ kept
/// it at 0.026). Checked for the Gaussian, whose σ and range are both lengths, so the check
/// holds on every grid; a 4-point kernel's 2h reach shrinks as the grid is refined, and on
/// coarse grids the summary's `bodies_touched` reports what it lets through.
fn check_contact_reach(range: f64, kernel: Kernel, grid: &Grid) -> Result<(), ConfigError> {
    let reach = kernel.reach(grid);
    if kernel.is_gaussian() && range < reach * (1.0 - 1e-12) {
        return Err(ConfigError::invalid(
            "contact_range",
            format!(
                "contact_range = {range} is inside the Gaussian kernel's reach \
                 ({GAUSSIAN_CUTOFF}σ = {reach}): \
                 a force pair between points that close barely moves them apart; set \
                 contact_range ≥ {reach} or narrow kernel_sigma (or contact = false)"
            ),
        ));
    }
    Ok(())
}

/// The kernel's stencil relative to the 4-point kernels' 4×4 nodes (1 for those, 6.25
/// for a Gaussian with σ = h), for cost estimates: spreading and interpolation scale with it.
pub fn kernel_stencil(p: &Params) -> Result<f64, ConfigError> {
    let c = Common::from_params(p)?;
    let grid = grid_from(&c.numerics.grid)?;
    Ok(kernel_from(&c.numerics.kernel, &grid)?.stencil_nodes(&grid) / 16.0)
}

/// Lagrangian points of the named scene's bodies (satellites and wall points included), for
/// cost estimates: the bodies are constructed but no fluid is allocated, so this is cheap
/// even for a grid too large to run.
pub fn body_points(scene: &str, p: &Params) -> Result<usize, ConfigError> {
    let entry = super::registry::entry(scene)?;
    let c = Common::from_params(p)?;
    let grid = grid_from(&c.numerics.grid)?;
    let parts = entry.scene.construct(p, &c, &grid)?;
    Ok(parts.bodies.iter().map(|b| b.n_points()).sum())
}
