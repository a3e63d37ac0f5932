//! Immersed-boundary physics checks: three-gap Poiseuille between straight IB walls
//! (thesis fig. 3.2), a rigid filament's Jeffery orbit in shear, and the tethered filament
//! of §4.3.1 aligning with the flow.

use super::{Check, observed_order, order_from_changes};
use crate::fluid::exact;
use crate::observe::series::unwrap_angles;
use crate::observe::shape::orientation;
use crate::scene::{Built, build, scene};
use crate::sim::{Action, Callback, Context, End, Run, Schedule, Simulation, from_fn};

/// Build a scene from its defaults plus `key=value` overrides (panics on bad input: the
/// overrides here are fixed by the checks).
pub fn scene_with(name: &str, sets: &[&str]) -> Built {
    let mut p = scene(name).expect("scene exists").defaults;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    p.apply_text(&sets).expect("valid overrides");
    match build(name, &p) {
        Ok(b) => b,
        Err(e) => panic!("{name} {sets:?}: {e}"),
    }
}

/// Run `b` to `t_end` at its dt with the given callbacks, panicking (naming `what`) if it
/// goes unstable: the verification cases are fixed and must stay stable. Returns the
/// largest filament length error the guard saw (as a fraction).
fn run_stable<'a, S>(
    b: &mut Built,
    t_end: f64,
    what: &str,
    callbacks: Vec<(Schedule, Box<dyn Callback<S> + 'a>)>,
    state: &mut S,
) -> f64 {
    let mut run = Run::until(t_end, b.sim.dt);
    for (schedule, c) in callbacks {
        run.add(schedule, c);
    }
    let report = run
        .run(&mut b.sim, state)
        .unwrap_or_else(|e| panic!("{what}: {e:#}"));
    if let End::Unstable(e) = report.end {
        panic!("{what} must stay stable: {e}");
    }
    report.max_length_error
}

/// θ of the rigid filament at every sample, and its satellites' largest slip (in h).
struct JefferySamples {
    times: Vec<f64>,
    theta: Vec<f64>,
    max_slip: f64,
}

/// Relative max error of the u profile (column 0) against three parabolas between the walls
/// at 0.25 and 0.75, after running to steady state on an `ny`-cell grid.
pub fn three_gap_error(ny: usize) -> f64 {
    let nx = ny / 2; // Lx = 0.5: the straight walls make the flow independent of x
    let h = 1.0 / ny as f64;
    let dt = 0.02 * h;
    let mut b = scene_with(
        "wavy_channel",
        &[
            "geometry=straight",
            "Lx=0.5",
            &format!("nx={nx}"),
            &format!("ny={ny}"),
            &format!("wall_points={}", 2 * nx),
            &format!("dt={dt}"),
            "t_end=0.3",
        ],
    );
    run_stable(&mut b, 0.3, "three-gap Poiseuille", Vec::new(), &mut ());
    let g = 12.0; // Re = 1
    let nu = 1.0;
    let grid = b.sim.grid;
    let exact_u = |y: f64| {
        let (a, c) = if y < 0.25 {
            (0.0, 0.25)
        } else if y < 0.75 {
            (0.25, 0.75)
        } else {
            (0.75, 1.0)
        };
        exact::poiseuille(y - a, c - a, g, nu)
    };
    let umax = exact::poiseuille(0.25, 0.5, g, nu);
    let mut err = 0.0f64;
    for j in 0..grid.ny {
        let y = (j as f64 + 0.5) * grid.hy;
        err = err.max((b.sim.fluid_state.vel.u[j * grid.nx] - exact_u(y)).abs());
    }
    err / umax
}

/// The number given for `key` in `key=value` settings.
fn scene_value(sets: &[String], key: &str) -> Option<f64> {
    sets.iter()
        .filter_map(|s| s.split_once('='))
        .find(|(k, _)| k.trim() == key)
        .and_then(|(_, v)| v.trim().parse().ok())
}

/// Three-gap Poiseuille: error against the exact parabolas falls under refinement.
pub fn three_gap_poiseuille() -> Check {
    let nys = [32usize, 64, 128];
    let errs: Vec<f64> = nys.iter().map(|&n| three_gap_error(n)).collect();
    let hs: Vec<f64> = nys.iter().map(|&n| 1.0 / n as f64).collect();
    let p = observed_order(&hs, &errs);
    Check::order(
        "ib_three_gap_poiseuille_order",
        p,
        0.8,
        2.5,
        format!(
            "straight IB walls at 0.25/0.75, Re = 1, ny {nys:?}: max error / u_max {}",
            errs.iter()
                .map(|e| format!("{e:.2e}"))
                .collect::<Vec<_>>()
                .join(" ")
        ),
    )
}

/// Jeffery's orbit for an ellipse of aspect ratio r in shear `K` (u = K(y − y_c)):
/// dθ/dt = −K (r² sin²θ + cos²θ)/(r² + 1); θ(t) by RK4 from θ0 at the sample times.
pub fn jeffery_angles(theta0: f64, k: f64, r: f64, times: &[f64]) -> Vec<f64> {
    let f = |th: f64| -k * (r * r * th.sin().powi(2) + th.cos().powi(2)) / (r * r + 1.0);
    let mut out = Vec::with_capacity(times.len());
    let mut th = theta0;
    let mut t = times.first().copied().unwrap_or(0.0);
    for &target in times {
        let n = (((target - t) / 1e-3).ceil() as usize).max(1);
        let h = (target - t) / n as f64;
        for _ in 0..n {
            let k1 = f(th);
            let k2 = f(th + 0.5 * h * k1);
            let k3 = f(th + 0.5 * h * k2);
            let k4 = f(th + h * k3);
            th += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        t = target;
        out.push(th);
    }
    out
}

/// Least-squares effective aspect ratio of a measured θ(t) (golden-section search in log r).
pub fn fit_aspect_ratio(times: &[f64], theta: &[f64], k: f64) -> f64 {
    let cost = |lr: f64| {
        let m = jeffery_angles(theta[0], k, lr.exp(), times);
        m.iter()
            .zip(theta)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
    };
    let (mut a, mut b) = (0.0f64, 6.0f64); // r in [1, 400]
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - gr * (b - a);
    let mut d = a + gr * (b - a);
    for _ in 0..80 {
        if cost(c) < cost(d) {
            b = d;
        } else {
            a = c;
        }
        c = b - gr * (b - a);
        d = a + gr * (b - a);
    }
    (0.5 * (a + b)).exp()
}

/// Run a rigid filament (Kb = 1, L = 0.1, started at 45°) in shear K = 32 on an `ny`-cell
/// grid and fit r to its rotation through the vertical. (Started near the horizontal, as in
/// the thesis, the rod barely turns in the run time and r is not identifiable; L = 0.3 in
/// the 0.5-high channel is confined enough to stall near a small angle.)
pub fn jeffery_fit(ny: usize, t_end: f64, kernel: &str) -> (f64, f64) {
    let f = jeffery_run(ny, 2.0, t_end, &[format!("kernel={kernel}")]);
    (f.r, f.rotated_deg)
}

/// One rigid-filament Jeffery run ([`jeffery_run`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JefferyFit {
    /// Fitted aspect ratio (the fit's range is 1 … e⁶ ≈ 403).
    pub r: f64,
    /// Jeffery period of that ratio, `2π(r + 1/r)/K`.
    pub period: f64,
    /// Degrees turned over the run.
    pub rotated_deg: f64,
    /// Largest length error of the centre line, as a fraction.
    pub max_length_error: f64,
    /// Largest distance of a satellite from its place in the section, over the samples, in
    /// grid spacings (0 for a line of points).
    pub max_satellite_slip: f64,
}

/// Shear rate of the Jeffery runs.
pub const JEFFERY_K: f64 = 32.0;

/// The rigid filament of [`jeffery_fit`] (L = 0.1 unless `sets` gives one, Kb = 1, from 45°, K =
/// 32, Re = 0.1, explicit,
/// ds = h/2, dt = 6.4e-3·h, Ks = 5000 and the 4-cell spacing filter) in a channel `lx` long and
/// 0.5 high with square cells, with extra `key=value` settings (`thickness=…`,
/// `spacing_filter=…`); θ sampled every 0.01. Ks and the filter are pinned rather than taken
/// from the scene (20000 and 8 cells there since issue 20): the explicit dt here was sized for
/// Ks = 5000, and a rigid rod's period does not depend on Ks.
pub fn jeffery_run(ny: usize, lx: f64, t_end: f64, sets: &[String]) -> JefferyFit {
    let h = jeffery_h(ny);
    let nx = (lx / h).round() as usize;
    // ds = h/2 for the rod length asked for (an `L=` in `sets`), 0.1 by default
    let length = scene_value(sets, "L").unwrap_or(0.1);
    let n_points = (length / (0.5 * h)).round() as usize + 1;
    let dt = 6.4e-3 * h;
    let mut all = vec![
        "scheme=explicit".to_string(),
        format!("L={length}"),
        "angle=45".into(),
        "Kb=1.0".into(),
        "Ks=5000".into(),
        "spacing_filter=4".into(),
        // a line of 4-point IB points, as the check was made (the scene's default is now a
        // Gaussian of fixed width; `kernel=gaussian kernel_sigma=…` in `sets` picks it)
        "kernel=peskin".into(),
        "kernel_sigma=0".into(),
        format!("K={JEFFERY_K}"),
        format!("Lx={lx}"),
        format!("nx={nx}"),
        format!("ny={ny}"),
        format!("N={n_points}"),
        format!("dt={dt}"),
        format!("t_end={t_end}"),
    ];
    // a setting in `sets` replaces the base value of its key
    let key = |s: &str| s.split('=').next().unwrap_or("").trim().to_string();
    all.retain(|a| !sets.iter().any(|s| key(s) == key(a)));
    all.extend(sets.iter().cloned());
    let dt = scene_value(&all, crate::scene::key::DT).unwrap_or(dt);
    let all: Vec<&str> = all.iter().map(|s| s.as_str()).collect();
    let mut b = scene_with("free_filament_shear", &all);
    let every = ((0.01 / dt).round() as u64).max(1);
    let mut rec = JefferySamples {
        times: vec![0.0],
        theta: vec![orientation(b.sim.bodies[0].shape())],
        max_slip: 0.0,
    };
    let satellites = |sim: &Simulation, r: &mut JefferySamples, _: &mut Context| {
        r.times.push(sim.time());
        let body = &sim.bodies[0];
        r.theta.push(orientation(body.shape()));
        if let Some(f) = body.as_filament()
            && let Some(rib) = &f.ribbon
        {
            let targets = rib.targets(body.shape());
            for (y, t) in body.points[f.n_points..].iter().zip(&targets) {
                r.max_slip = r
                    .max_slip
                    .max(((y[0] - t[0]).powi(2) + (y[1] - t[1]).powi(2)).sqrt() / h);
            }
        }
        Ok(Action::Continue)
    };
    let sampled: Vec<(Schedule, Box<dyn Callback<_>>)> =
        vec![(Schedule::Iterations(every), Box::new(from_fn(satellites)))];
    let max_err = run_stable(&mut b, t_end, "rigid filament in shear", sampled, &mut rec);
    let (times, theta, max_slip) = (rec.times, rec.theta, rec.max_slip);
    let theta = unwrap_angles(&theta);
    let r = fit_aspect_ratio(&times, &theta, JEFFERY_K);
    JefferyFit {
        r,
        period: 2.0 * std::f64::consts::PI * (r + 1.0 / r) / JEFFERY_K,
        rotated_deg: (theta[0] - theta[theta.len() - 1]).to_degrees(),
        max_length_error: max_err,
        max_satellite_slip: max_slip,
    }
}

/// Grid spacing of [`jeffery_run`]'s channel (height 0.5) on an `ny` grid.
pub fn jeffery_h(ny: usize) -> f64 {
    0.5 / ny as f64
}

/// "ny: r (period)" for each grid, r and the period to `r_digits` and `p_digits` decimals:
/// the detail line of the Jeffery checks.
fn fits_per_grid(nys: &[usize], fits: &[JefferyFit], r_digits: usize, p_digits: usize) -> String {
    nys.iter()
        .zip(fits)
        .map(|(n, f)| format!("{n}: {:.r_digits$} ({:.p_digits$})", f.r, f.period))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Degrees a thin rod (Jeffery's r → ∞) turns in shear `k` over `t` from `theta0_deg`:
/// dθ/dt = −k sin²θ, so cot θ = cot θ0 + k·t.
pub fn thin_rod_rotation_deg(theta0_deg: f64, k: f64, t: f64) -> f64 {
    let th0 = theta0_deg.to_radians();
    let th = (1.0 / (1.0 / th0.tan() + k * t)).atan();
    (th0 - th).to_degrees()
}

/// Band of [`jeffery_rigid_filament`] on the finest grid `ny` it checks: the rotation of the
/// rigid filament over t = 0.8 may differ from the thin rod's 42.85° by at most this many
/// degrees; NaN (the check fails) on a grid without a measured band.
///
/// Measured with the explicit scheme of the check (`cargo run --example jeffery -- 2 0.8
/// 32,64 kernel=peskin`; every fit at the cap r = 403.4): rotation 41.74° / 43.20° on
/// ny = 32 / 64, errors against the thin rod −1.11° / +0.35° (`ibsweep verify --suite ib`
/// prints both). The band is each grid's error
/// with a 40 % margin. ny = 128 is unstable at the check's dt = 6.4e-3·h (CFL 3.9 at step 5;
/// also at dt/2), since the explicit bending limit falls as h³. With `scheme=implicit` at the
/// same dt (`… 32,64,128 kernel=peskin scheme=implicit`, 33 min on a loaded machine) the
/// rotation is 41.7° / 43.2° / 42.9° (one decimal printed; fitted r 403 / 403 / 40.3), so the
/// error keeps falling, to ≈ 0.05° at ny = 128: the bands are not tighter than convergence. A rod
/// with a finite r (bunched
/// points, r ≈ 7–10) stalls short of the thin rod by several degrees and fails either band.
pub fn jeffery_rotation_band_deg(ny: usize) -> f64 {
    match ny {
        32 => 1.55,
        64 => 0.5,
        _ => f64::NAN,
    }
}

/// Jeffery rotation of a rigid filament: how far it turns over t = 0.8 against the thin-rod
/// limit on the finest of `grids`, with Peskin's kernel (the one that conserves torque; see the
/// docs on the cosine kernel); the fitted effective aspect ratio per grid is in the detail.
///
/// With evenly spaced points (the spacing filter) the IB line turns like Jeffery's thin-rod
/// limit: the fit runs into its upper bound r = e⁶ ≈ 403, so r itself cannot be banded. Why: the
/// kernel averages a linear flow over a footprint centred on each point, so a line of points
/// feels no torque from its smeared width, and an aligned rod does not turn at all. The finite
/// r ≈ 7–10 measured before the filter came from the bunching of the points, not from a
/// thickness; a finite thickness has to be modelled, it does not come from h.
pub fn jeffery_rigid_filament(grids: &[usize]) -> Check {
    let fits: Vec<(usize, f64, f64)> = grids
        .iter()
        .map(|&ny| {
            let (r, rot) = jeffery_fit(ny, 0.8, "peskin");
            (ny, r, rot)
        })
        .collect();
    let thin = thin_rod_rotation_deg(45.0, JEFFERY_K, 0.8);
    let (ny_fine, rot_fine) = fits.last().map_or((0, f64::NAN), |f| (f.0, f.2));
    Check::error(
        "ib_jeffery_rotation_error_deg",
        (rot_fine - thin).abs(),
        jeffery_rotation_band_deg(ny_fine),
        format!(
            "peskin, L = 0.1 from 45°, Kb = 1, K = 32, Re = 0.1, t = 0.8, thin rod {thin:.2}°; \
                rotation (fitted r) per ny: {}",
            fits.iter()
                .map(|(n, r, rot)| format!("{n}: {rot:.2}° ({r:.1})"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    )
}

/// A rigid filament of finite `thickness` ([`crate::body::ribbon`]) on the grids `nys`
/// (Lx = 1, t = 0.4 from 45°): the relative spread (max − min)/mean of its fitted Jeffery
/// period, which a grid-independent thickness keeps small, and the fits per grid.
///
/// The tolerance is 3 %: measured 1.9 % on ny = 32, 48, 64 at thickness 0.04 (r = 1.97,
/// 2.01, 1.95; not monotone, so no order of convergence is claimed). A line of points gives
/// r at the fit's cap of 403 on every grid, period 79 against 0.49.
pub fn jeffery_thickness_spread(nys: &[usize], thickness: f64) -> (Check, Vec<JefferyFit>) {
    let fits: Vec<JefferyFit> = nys
        .iter()
        .map(|&ny| jeffery_run(ny, 1.0, 0.4, &[format!("thickness={thickness}")]))
        .collect();
    let check = Check::value(
        "ib_jeffery_thickness_period_spread",
        period_spread(&fits),
        0.0,
        0.03,
        format!(
            "thickness {thickness} (L/thickness = {:.2}), L = 0.1 from 45°, Kb = 1, K = 32, Re = \
                0.1, Lx = 1, t = 0.4; r (period) per ny: {}",
            0.1 / thickness,
            fits_per_grid(nys, &fits, 3, 4)
        ),
    );
    (check, fits)
}

/// The rod of the fixed-width model on the grids `nys` (coarse to fine): L = 0.125,
/// thickness 0.03125 in 17 × 5 points whatever the grid, the Gaussian kernel of
/// σ = 0.03125, c = 256, `stokes` at dt = 2.5e-4, Lx = 1, t = 0.4 from 45°. Nothing of the
/// body moves with h, so refining the grid converges towards one continuum problem: the
/// check is the observed order of its Jeffery period over the three finest grids
/// ([`order_from_changes`]), with the fits per grid.
///
/// Measured (`cargo run --release --example jeffery -- 1.0 0.4 16,24,32,48 L=0.125 N=17
/// thickness=0.03125 thickness_stiffness=256 scheme=stokes dt=2.5e-4 kernel=gaussian
/// kernel_sigma=0.03125`): periods 0.48726 / 0.48647 / 0.48644 / 0.48641 on ny = 16 / 24 /
/// 32 / 48 (σ/h = 1, 1.5, 2, 3), r = 1.975 → 1.9695; the change falls 26-fold from the first
/// step to the second and then stays at 6e-5 of the period
/// (results/convergence/jeffery_placement.md).
/// With ds = h/2 and rows that follow it, the same kernel wanders by ±0.5 %.
pub fn jeffery_fixed_width(nys: &[usize]) -> (Check, Vec<JefferyFit>) {
    let sets: Vec<String> = FIXED_WIDTH_ROD.iter().map(|s| s.to_string()).collect();
    let fits: Vec<JefferyFit> = nys
        .iter()
        .map(|&ny| jeffery_run(ny, 1.0, 0.4, &sets))
        .collect();
    let n = fits.len();
    let order = if n >= 3 {
        let h = |i: usize| jeffery_h(nys[i]);
        let p = |i: usize| fits[i].period;
        order_from_changes(
            [h(n - 3), h(n - 2), h(n - 1)],
            [p(n - 3), p(n - 2), p(n - 1)],
        )
    } else {
        None
    };
    let order = order.unwrap_or(f64::NAN);
    let check = Check::order(
        "ib_jeffery_fixed_width_order",
        order,
        2.0,
        f64::INFINITY,
        format!(
            "rod L = 0.125, thickness 0.03125 (17 × 5 points), Gaussian σ = 0.03125; r (period) \
                per ny: {}",
            fits_per_grid(nys, &fits, 4, 5)
        ),
    );
    (check, fits)
}

/// Settings of [`jeffery_fixed_width`]'s rod.
pub const FIXED_WIDTH_ROD: &[&str] = &[
    "L=0.125",
    "N=17",
    "thickness=0.03125",
    "thickness_stiffness=256",
    "scheme=stokes",
    "dt=2.5e-4",
    "kernel=gaussian",
    "kernel_sigma=0.03125",
];

/// The rod of [`jeffery_run`] on an `ny` grid (Lx = 1, t = 0.4) moved by `f·h` in x and y for
/// each `f` in `fractions`, with extra settings `sets`: its Jeffery fit at each placement. A
/// model whose answer is a property of the rod, not of the grid, gives the same period at
/// every placement (results/convergence/jeffery_placement.md).
pub fn jeffery_placements(ny: usize, fractions: &[f64], sets: &[&str]) -> Vec<JefferyFit> {
    let h = jeffery_h(ny);
    fractions
        .iter()
        .map(|f| {
            let mut all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            all.push(format!("offset_x={}", f * h));
            all.push(format!("offset_y={}", f * h));
            jeffery_run(ny, 1.0, 0.4, &all)
        })
        .collect()
}

/// Relative spread (max − min over mean) of the fits' periods.
pub fn period_spread(fits: &[JefferyFit]) -> f64 {
    let periods: Vec<f64> = fits.iter().map(|f| f.period).collect();
    let (lo, hi) = periods
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &p| {
            (a.min(p), b.max(p))
        });
    (hi - lo) * periods.len() as f64 / periods.iter().sum::<f64>()
}

/// The IB checks, in the order `ibsweep verify` prints them.
pub fn checks() -> Vec<super::NamedCheck> {
    vec![
        ("ib_three_gap_poiseuille_order", three_gap_poiseuille),
        ("ib_jeffery_rotation_error_deg", || {
            jeffery_rigid_filament(&[32, 64])
        }),
        ("ib_tethered_angle_at_t0.6_deg", tethered_aligns),
        ("ib_tethered_max_length_error_pct", tethered_length_error),
    ]
}

/// Tethered filament (§4.3.1) on a coarse grid: θ of the end-to-end vector at t = 0.6 and
/// the largest length error on the way.
pub fn tethered_alignment(nx: usize, ny: usize, dt: f64, ks: f64, kernel: &str) -> (f64, f64) {
    let mut b = scene_with(
        "tethered_filament",
        &[
            "scheme=explicit",
            &format!("nx={nx}"),
            &format!("ny={ny}"),
            &format!("dt={dt}"),
            &format!("Ks={ks}"),
            &format!("kernel={kernel}"),
            &format!(
                "N={}",
                (0.43 / (0.5 * 4.0 / nx as f64)).round() as usize + 1
            ),
            "t_end=0.6",
        ],
    );
    let max_err = run_stable(&mut b, 0.6, "tethered filament", Vec::new(), &mut ());
    (
        orientation(b.sim.bodies[0].shape()).to_degrees(),
        100.0 * max_err,
    )
}

/// θ(0.6) and the max length error (%) of verify's tethered run, run once for both checks.
fn tethered_verify_run() -> (f64, f64) {
    static RUN: std::sync::OnceLock<(f64, f64)> = std::sync::OnceLock::new();
    *RUN.get_or_init(|| tethered_alignment(128, 32, 1e-4, 5000.0, "peskin"))
}

/// Bound on the tethered run's largest length error, in percent: measured 1.237 % on
/// 128×32, dt = 1e-4 (`ibsweep verify --suite ib`), plus a 25 % margin. The thesis reports
/// 1.86 % at 512×128; a stiffer-than-resolved or unstable run passes this quickly.
pub const TETHERED_LENGTH_ERROR_BOUND_PCT: f64 = 1.55;

/// The tethered filament's largest length error on the way to t = 0.6 stays within
/// [`TETHERED_LENGTH_ERROR_BOUND_PCT`].
pub fn tethered_length_error() -> Check {
    let (_, err) = tethered_verify_run();
    Check::error(
        "ib_tethered_max_length_error_pct",
        err,
        TETHERED_LENGTH_ERROR_BOUND_PCT,
        "128×32 (ds ≈ h/2), dt = 1e-4, Ks = 5000, Kb = 1, peskin, to t = 0.6 (thesis 1.86 % at \
            512×128)",
    )
}

/// The tethered filament aligns with the flow by t ≈ 0.6 (thesis Fig. 4.3).
pub fn tethered_aligns() -> Check {
    let (theta, err) = tethered_verify_run();
    Check::value(
        "ib_tethered_angle_at_t0.6_deg",
        theta,
        0.0,
        15.0,
        format!(
            "128×32 (ds ≈ h/2), dt = 1e-4, Ks = 5000, Kb = 1, peskin: θ(0.6) from 45°; max \
                length error {err:.2} % (thesis 1.86 % at 512×128)"
        ),
    )
}
