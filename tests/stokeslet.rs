//! The `stokeslet` scheme (issue 34): the Gaussian blob's closed-form Stokeslet against a
//! direct quadrature of the regularized Stokes equations, straightness and buckling of a
//! free filament, Jeffery rotation of a rigid rod and of a stiff filament, and agreement with
//! the IB `stokes` scheme on one case.

use ibsweep::fluid::exact;
use ibsweep::fluid::stokes::StokesSolver;
use ibsweep::grid::{Grid, MacVector};
use ibsweep::ib::{Kernel, interpolate, spread};
use ibsweep::observe::shape::{exterior_angle_mid, orientation};
use ibsweep::scene::{Built, Params, build, scene};
use ibsweep::stokeslet::Blob;
use ibsweep::stokeslet::channel::Channel;
use ibsweep::stokeslet::rigid::{aspect_from_rates, jeffery_rate, rod, rotation_rate};
use std::f64::consts::PI;

fn built(name: &str, sets: &[&str]) -> Built {
    try_built(name, sets).unwrap()
}

/// `name` with `sets` built, or the build's refusal as text.
fn try_built(name: &str, sets: &[&str]) -> Result<Built, String> {
    let mut p: Params = scene(name).unwrap().defaults;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    p.apply_text(&sets).unwrap();
    build(name, &p).map_err(|e| e.to_string())
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n from the Chebyshev guess).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / dp;
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// `u_i(x) − u_i(0)` for a unit force along `f` (μ = 1), from the Fourier solution of
/// `Δu − ∇p + f φ_ε = 0`, `∇·u = 0`: `û = φ̂(k)(I − k̂k̂) f / k²` with `φ̂ = exp(−k²ε²/4)`,
/// integrated in polar coordinates (trapezoid in the angle — periodic, so spectrally
/// accurate — and composite Gauss–Legendre in k up to kε = 14, where φ̂ < 1e-21).
fn fourier_difference(eps: f64, x: [f64; 2], f: [f64; 2], i: usize) -> f64 {
    let gl = gauss_legendre(16);
    let m = 512;
    let (panels, width) = (28, 0.5);
    let mut total = 0.0;
    for p in 0..panels {
        for &(node, w) in &gl {
            let t = width * (p as f64 + 0.5 * (node + 1.0));
            let k = t / eps;
            let mut inner = 0.0;
            for j in 0..m {
                let th = 2.0 * PI * j as f64 / m as f64;
                let kh = [th.cos(), th.sin()];
                let proj =
                    (if i == 0 { f[0] } else { f[1] }) - kh[i] * (kh[0] * f[0] + kh[1] * f[1]);
                inner += ((k * (kh[0] * x[0] + kh[1] * x[1])).cos() - 1.0) * proj;
            }
            inner *= 2.0 * PI / m as f64;
            // d²k/k² = dk dθ / k = dt dθ / t
            total += 0.5 * width * w * inner * (-0.25 * t * t).exp() / t;
        }
    }
    total / (4.0 * PI * PI)
}

/// The closed form (E₁ / Ein, `src/stokeslet/blob.rs`) against the quadrature at r/ε = 0.1,
/// 1 and 10, for the three independent parts: along the force, across it, and the
/// off-diagonal x x term. Relative error ≤ 1e-8.
#[test]
fn closed_form_stokeslet_matches_quadrature_of_the_regularized_equations() {
    let eps = 0.03;
    let blob = Blob { eps };
    let s0 = blob.tensor([0.0, 0.0]);
    for ratio in [0.1, 1.0, 10.0] {
        let r = ratio * eps;
        let cases = [
            ([r, 0.0], [1.0, 0.0], 0, 0, 0),
            ([r, 0.0], [0.0, 1.0], 1, 1, 1),
            ([r / 2f64.sqrt(), r / 2f64.sqrt()], [1.0, 0.0], 1, 1, 0),
        ];
        for (x, f, i, row, col) in cases {
            let want = fourier_difference(eps, x, f, i);
            let got = blob.tensor(x)[row][col] - s0[row][col];
            let rel = ((got - want) / want).abs();
            eprintln!("r/ε = {ratio}, S{row}{col}: {got:.15e} vs {want:.15e}, rel {rel:.1e}");
            assert!(
                rel < 1e-8,
                "r/ε = {ratio}, component {row}{col}: closed form {got:e}, quadrature {want:e}, \
                 rel. error {rel:e}"
            );
        }
    }
}

/// Steps `b` to `t_end`, recording every 0.01: (t, θ in degrees unwrapped, β in degrees).
fn history(b: &mut Built, t_end: f64) -> Vec<(f64, f64, f64)> {
    let every = (0.01 / b.sim.dt).round() as u64;
    let mut out = Vec::new();
    let mut last = f64::NAN;
    let mut offset = 0.0;
    loop {
        if b.sim.steps.is_multiple_of(every) {
            let pts = b.sim.bodies[0].shape();
            let mut th = orientation(pts).to_degrees() + offset;
            if last.is_finite() && (th - last).abs() > 180.0 {
                offset -= 360.0 * (th - last).signum();
                th -= 360.0 * (th - last).signum();
            }
            last = th;
            out.push((b.sim.time(), th, exterior_angle_mid(pts)));
        }
        if b.sim.time() >= t_end - 1e-12 {
            return out;
        }
        b.sim.step().expect("stable");
    }
}

/// Largest distance of a point from the line through the two ends, over the length.
fn max_bow(pts: &[[f64; 2]]) -> f64 {
    let (a, z) = (pts[0], pts[pts.len() - 1]);
    let d = [z[0] - a[0], z[1] - a[1]];
    let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
    pts.iter()
        .map(|p| ((p[0] - a[0]) * d[1] - (p[1] - a[1]) * d[0]).abs() / l)
        .fold(0.0, f64::max)
        / l
}

/// A straight, unseeded filament at VFF = 1000 (K = 16, L = 0.1, Re = 0.1, Kb = 1.6e-4)
/// through its compressional quarter-turn (t = 0.8): the forces of a straight line of blobs
/// are along it, so the flow keeps it straight. Its bow is round-off grown by the buckling
/// instability: measured 5.9e-12 of L (8e-10 without the spacing filter), against 1.5e-2
/// before the step was made rotation-covariant (src/stepper/stokeslet.rs) and a
/// min β of 60–70° from the default 1e-3 seed.
#[test]
fn straight_filament_stays_straight_at_vff_1000() {
    let mut b = built(
        "free_filament_shear",
        &[
            "scheme=stokeslet",
            "stokeslet_walls=false",
            "seed_c=0",
            "Kb=1.6e-4",
            "t_end=0.8",
        ],
    );
    let mut worst = 0.0f64;
    let every = 20;
    for s in 1..=1600u32 {
        b.sim.step().expect("stable");
        if s % every == 0 {
            worst = worst.max(max_bow(b.sim.bodies[0].shape()));
        }
    }
    let th = orientation(b.sim.bodies[0].shape()).to_degrees();
    eprintln!("straight at VFF 1000: max bow / L = {worst:e}, θ(0.8) = {th:.2}°");
    assert!(
        th < -60.0,
        "the filament did not turn through compression: θ = {th:.1}°"
    );
    assert!(worst < 1e-10, "bow / L reached {worst:e}");
}

/// min β (degrees) of a seeded filament (the scene's 1e-3 C seed, β₀ = 179.77°) at K = 16
/// through the compressional quarter-turn (t = 0.8), for bending modulus `kb`.
fn seeded_min_beta(kb: &str) -> f64 {
    let mut b = built(
        "free_filament_shear",
        &[
            "scheme=stokeslet",
            "stokeslet_walls=false",
            &format!("Kb={kb}"),
            "t_end=0.8",
        ],
    );
    history(&mut b, 0.8)
        .iter()
        .map(|h| h.2)
        .fold(f64::INFINITY, f64::min)
}

/// Buckling has a threshold: at VFF = 6.4 (Kb = 0.025) the seed does not grow (min β stays
/// within 0.05° of β₀; measured 179.77°), at VFF = 21.3 (Kb = 0.0075) it buckles past the
/// rigid class (min β < 175°; measured 169.3° over the whole t = 3 case).
#[test]
fn seeded_filament_buckles_above_a_threshold_and_not_below() {
    let below = seeded_min_beta("0.025");
    let above = seeded_min_beta("0.0075");
    eprintln!("min β: {below:.3}° at VFF 6.4, {above:.3}° at VFF 21.3");
    assert!(below > 179.72, "VFF 6.4 bent to {below:.3}°");
    assert!(above < 175.0, "VFF 21.3 only reached {above:.3}°");
}

/// A rigid line of blobs in shear turns at the thin-rod Jeffery rate −K sin²θ (its forces
/// are along it, so they cannot turn it), and a rigid three-row rod (a thick section, like
/// the scenes' `thickness`) follows Jeffery's form for the effective aspect ratio read from
/// its rates at 0° and 90°, at 30°, 45° and 60°. Eight points (spacing 0.014 ≈ ε): the
/// resistance solve inverts `M`, which finer, overlapping blobs make nearly singular.
#[test]
fn rigid_rods_rotate_at_the_jeffery_rate_of_their_aspect_ratio() {
    let blob = Blob { eps: 2.0 / 128.0 };
    let (mu, k) = (10.0, 16.0);
    for deg in [0.0f64, 30.0, 60.0, 90.0, 135.0] {
        let th = deg.to_radians();
        let got = rotation_rate(blob, mu, &rod(8, 0.1, th), k);
        let want = jeffery_rate(f64::INFINITY.min(1e12), k, th);
        assert!(
            (got - want).abs() < 1e-9 * k,
            "line at {deg}°: {got} vs {want}"
        );
    }
    let thick = |th: f64| -> Vec<f64> {
        let (s, c) = th.sin_cos();
        let mut pts = Vec::new();
        for off in [-0.015, 0.0, 0.015] {
            for p in rod(8, 0.1, th).chunks(2) {
                pts.extend([p[0] - s * off, p[1] + c * off]);
            }
        }
        pts
    };
    let rate = |deg: f64| rotation_rate(blob, mu, &thick(deg.to_radians()), k);
    let r = aspect_from_rates(rate(0.0), rate(90.0));
    eprintln!("three-row rod (L = 0.1, rows 0.015 apart, ε = 1/64): aspect ratio {r:.3}");
    assert!(r > 2.0 && r < 20.0, "effective aspect ratio {r}");
    for deg in [30.0f64, 45.0, 60.0] {
        let (got, want) = (rate(deg), jeffery_rate(r, k, deg.to_radians()));
        assert!(
            ((got - want) / want).abs() < 1e-8,
            "{deg}°: {got} vs Jeffery {want}"
        );
    }
}

/// max |θ − θ_Jeffery| (degrees) of a stiff free filament (Kb = 1, VFF 0.16, unseeded, with
/// the `extra` settings) against the thin-rod solution `cot θ = cot θ₀ + K t` from θ₀ = −5°
/// to t = 1.2.
fn jeffery_gap(dt: &str, extra: &[&str]) -> f64 {
    let dt = format!("dt={dt}");
    let mut sets = vec![
        "scheme=stokeslet",
        "stokeslet_walls=false",
        "Kb=1.0",
        "seed_c=0",
        "t_end=1.2",
        &dt,
    ];
    sets.extend_from_slice(extra);
    let mut b = built("free_filament_shear", &sets);
    let k = 16.0;
    let cot0 = 1.0 / (-5f64).to_radians().tan();
    let mut worst = 0.0f64;
    for (t, th, _) in history(&mut b, 1.2) {
        // θ in (−180°, 0): θ = −arccot(·), continued through −90°
        let want = -(90.0 + (cot0 + k * t).atan().to_degrees());
        worst = worst.max((th - want).abs());
    }
    worst
}

/// A straight filament turns exactly with the shear's rotation of its line (its forces are
/// along it), so the time-stepped stiff filament follows the thin-rod Jeffery solution
/// through the vertical (t ≈ 0.71) to θ ≈ −150° up to the step's first-order error in the
/// rotation: measured 1.11° at dt = 5e-4 and 0.56° at 2.5e-4 (ratio 2.0).
#[test]
fn stiff_free_filament_turns_like_a_thin_jeffery_rod() {
    let (coarse, fine) = (jeffery_gap("5e-4", &[]), jeffery_gap("2.5e-4", &[]));
    eprintln!("stiff filament vs thin-rod Jeffery: max |Δθ| = {coarse:.4}°, {fine:.4}° at dt/2");
    assert!(
        coarse < 1.5,
        "max |θ − θ_Jeffery| = {coarse:.3}° at dt = 5e-4"
    );
    let ratio = coarse / fine;
    assert!(
        (1.8..2.2).contains(&ratio),
        "error ratio {ratio:.3} under dt/2, not first order"
    );
}

/// θ(t), β(t) of a wide filament (σ = 1/64, σ/h = 1 on 128×32, the scene's channel
/// Ly = 0.5) at VFF 32 to t = 0.75, under `scheme` with the extra `sets`.
fn channel_case(scheme: &str, sets: &[&str]) -> Vec<(f64, f64, f64)> {
    let mut all = vec![
        "kernel_sigma=0.015625",
        "nx=128",
        "ny=32",
        "Kb=0.005",
        "t_end=0.75",
    ];
    let s = format!("scheme={scheme}");
    all.push(&s);
    all.extend_from_slice(sets);
    history(&mut built("free_filament_shear", &all), 0.75)
}

fn max_gap(a: &[(f64, f64, f64)], b: &[(f64, f64, f64)]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x.1 - y.1).abs())
        .fold(0.0, f64::max)
}

fn min_beta(h: &[(f64, f64, f64)]) -> f64 {
    h.iter().map(|x| x.2).fold(f64::INFINITY, f64::min)
}

/// The two methods agree in the same channel (periodic x, no-slip walls at Ly = 0.5, the
/// scene's): θ(t) within 1° and min β within 2° (measured 0.43° and 108.70° (IB) vs 107.71°,
/// σ/h = 1; 13.6 s here). Free space (`stokeslet_walls=false`, 124.87°) is > 10° off in
/// min β: the walls are what brings the two together.
#[test]
fn stokeslet_and_ib_stokes_agree_on_one_case() {
    let ib = channel_case("stokes", &[]);
    let walls = channel_case("stokeslet", &[]);
    let free = channel_case("stokeslet", &["stokeslet_walls=false"]);
    let (gap, b_ib, b_sk, b_free) = (
        max_gap(&ib, &walls),
        min_beta(&ib),
        min_beta(&walls),
        min_beta(&free),
    );
    eprintln!(
        "IB stokes vs stokeslet with walls: max |Δθ| = {gap:.3}°, min β {b_ib:.2}° vs \
         {b_sk:.2}° (free space {b_free:.2}°)"
    );
    assert!(
        b_sk < 170.0,
        "the case did not buckle (min β {b_sk:.1}°): nothing compared"
    );
    assert!(gap < 1.0, "max |Δθ| = {gap:.3}°");
    assert!(
        (b_ib - b_sk).abs() < 2.0,
        "min β {b_ib:.2}° (IB) vs {b_sk:.2}° (stokeslet)"
    );
    assert!(
        (b_ib - b_free).abs() > 10.0,
        "free space is as close: {b_free:.2}°"
    );
}

/// (max error of the channel tensor, max error of the periodic free-space one, scale) against
/// spread–solve–interpolate on the MAC grid for a unit force at `src`, over `targets`.
fn mac_vs_channel(channel: Channel, nx: usize, ny: usize) -> (f64, f64, f64) {
    let sigma = channel.blob.eps / 2.0;
    let grid = Grid::new(nx, ny, channel.lx, channel.ly).unwrap();
    let kernel = Kernel::Gaussian { sigma };
    let mut solver = StokesSolver::new(grid, 1.0);
    let src = [0.4, 0.18];
    let targets = [
        src,
        [0.41, 0.18],
        [0.4, 0.21],
        [0.45, 0.22],
        [0.6, 0.4],
        [0.8, 0.1],
        [0.95, 0.3],
    ];
    let inv = channel.mode_inverses(channel.modes_for(&[src[0], src[1], 0.8, 0.08]).unwrap());
    let (mut err, mut err_free, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    for b in 0..2 {
        let mut f = [0.0; 2];
        f[b] = 1.0;
        let mut force = MacVector::zeros(&grid);
        spread(&grid, kernel, &[src], &[f], &mut force);
        let mut vel = MacVector::zeros(&grid);
        solver.solve(&force, 0.0, (0.0, 0.0), &mut vel, None);
        let mac = interpolate(&grid, kernel, &vel, &targets);
        for (t, u) in targets.iter().zip(&mac) {
            let g = channel.tensor(&inv, *t, src);
            let xi = [channel.wrap(t[0] - src[0]), t[1] - src[1]];
            let (bl, pd) = (channel.blob.tensor(xi), channel.periodic_difference(xi));
            let e = [u[0] - g[0][b], u[1] - g[1][b]];
            eprintln!(
                "  {nx}x{ny} f{b} at {t:?}: MAC {u:.6?}, G {:.6?}, diff {:.2e} {:.2e}",
                [g[0][b], g[1][b]],
                e[0],
                e[1]
            );
            for a in 0..2 {
                err = err.max((u[a] - g[a][b]).abs());
                err_free = err_free.max((u[a] - bl[a][b] - pd[a][b]).abs());
                scale = scale.max(g[a][b].abs());
            }
        }
    }
    (err, err_free, scale)
}

/// The channel's regularized Stokeslet against an independent solver: a unit force spread
/// with the Gaussian of σ = 1/64, steady Stokes on the MAC grid (`fluid::stokes`, walls at
/// rest) and interpolated with the same Gaussian, which tends to the channel Green's function
/// with ε = 2σ as h → 0. At the source, beside it, across the channel and 0.1 from a wall,
/// both force directions, at h = σ/2, σ/4, σ/6: the largest error is 3.1e-3, 7.6e-4 and
/// 3.2e-4 of the largest velocity (second order in h; the far-field points agree to 1e-6).
/// Without the walls' part (periodic free space) it is 0.36; without the blob corrections of
/// the smooth parts, it stalled at 5e-3 (a 1 % error in the far field).
#[test]
fn channel_stokeslet_matches_the_mac_stokes_solver() {
    let channel = Channel {
        blob: Blob { eps: 2.0 / 64.0 },
        lx: 1.0,
        ly: 0.5,
    };
    let levels: Vec<(f64, f64, f64)> = [(128, 64), (256, 128), (384, 192)]
        .iter()
        .map(|&(nx, ny)| mac_vs_channel(channel, nx, ny))
        .collect();
    for (k, (err, free, scale)) in levels.iter().enumerate() {
        eprintln!(
            "σ/h = {}: channel {:.2e}, free space {:.2e} of {scale:.3e}",
            2 * (k + 1),
            err / scale,
            free / scale
        );
    }
    let (err, err_free, scale) = levels[2];
    assert!(
        err < 1e-2 * scale,
        "channel tensor off by {:e} of {scale:e}",
        err / scale
    );
    assert!(
        err < levels[0].0,
        "no convergence under h/3: {:e} -> {err:e}",
        levels[0].0
    );
    assert!(
        err_free > 20.0 * err,
        "the walls' part is not what matches: {err_free:e}"
    );
}

/// Largest length error `|l²/ds² − 1|` over the links and the steps of a VFF-32 case
/// (K = 16, Kb = 0.005, the scene's channel and seed, N = 21, no spacing filter) to t = 0.8,
/// through its compressional quarter-turn, with or without `inextensible`.
fn unfiltered_length_error(inextensible: bool) -> f64 {
    let mut b = built(
        "free_filament_shear",
        &[
            "scheme=stokeslet",
            "Kb=0.005",
            "N=21",
            "spacing_filter=0",
            &format!("inextensible={inextensible}"),
        ],
    );
    let mut worst = 0.0f64;
    while b.sim.time() < 0.8 - 1e-12 {
        b.sim.step().expect("stable");
        let f = b.sim.bodies[0].as_filament().expect("a filament");
        worst = worst.max(f.length_error(b.sim.bodies[0].shape()));
    }
    worst
}

/// `inextensible = true` holds every link at its rest length by a line tension solved with the
/// step (src/stepper/stokeslet.rs): the drift `G ΔX = −g(Xⁿ)` pulls each step's
/// second-order error back, so the lengths stay within 1e-4 (measured 5.6e-5), where the same
/// filament on its stretching springs (Ks = 2e4, no filter) bunches to 1e-2 and more
/// (measured 0.040; over whole runs results/filter/ has 7.5–12 %).
#[test]
fn inextensible_filament_keeps_its_link_lengths() {
    let (held, springs) = (
        unfiltered_length_error(true),
        unfiltered_length_error(false),
    );
    eprintln!("max length error to t = 0.8: inextensible {held:e}, springs {springs:e}");
    assert!(held < 1e-4, "inextensible: length error {held:e}");
    assert!(springs > 1e-2, "springs: length error {springs:e}");
}

/// The tension is along a straight line, so it cannot turn it: an unseeded stiff filament
/// held inextensible follows the thin-rod Jeffery solution as the spring-held one does
/// (`jeffery_gap`), within the step's first-order error in the rotation (measured 1.109° at
/// dt = 5e-4 and N = 21, the filtered springs' 1.109° at N = 26).
#[test]
fn inextensible_stiff_filament_turns_like_a_thin_jeffery_rod() {
    let extra = ["N=21", "inextensible=true", "spacing_filter=0"];
    let worst = jeffery_gap("5e-4", &extra);
    eprintln!("inextensible stiff filament vs thin-rod Jeffery: max |Δθ| = {worst:.4}°");
    assert!(worst < 1.5, "max |θ − θ_Jeffery| = {worst:.3}°");
}

/// The constraint is a part of the `stokeslet` solve, and needs points no closer than
/// `INEXTENSIBLE_MIN_SPACING`·σ: asked of another scheme, or with the scene's N = 26 at
/// L = 0.1 (ds = 0.51σ), the case is refused, naming the field and the fix.
#[test]
fn inextensible_is_refused_outside_the_stokeslet_scheme_and_below_its_spacing() {
    let refusal = |sets: &[&str]| try_built("free_filament_shear", sets).err();
    let ib = refusal(&["inextensible=true", "N=21"]).expect("IB refused");
    assert!(
        ib.contains("inextensible") && ib.contains("stokeslet"),
        "{ib}"
    );
    let close = refusal(&["inextensible=true", "scheme=stokeslet"]).expect("N = 26 refused");
    assert!(
        close.contains("`N`") && close.contains("0.51σ") && close.contains("N ≤ 21"),
        "{close}"
    );
    assert!(refusal(&["inextensible=true", "scheme=stokeslet", "N=21"]).is_none());
}

/// A straight, unseeded stiff rod (K = 32, Kb = 1, free space) held inextensible at the
/// closest accepted spacing (N = 21, ds = 0.64σ) stays straight and aligns like the line it
/// is, one half-turn over t = 3; at ds = 0.58σ (N = 23, before the spacing was refused) the
/// amplified round-off bent it and turned it four times
/// (results/inextensible/straight_rod_spacing.parquet).
#[test]
fn inextensible_straight_rod_at_the_closest_accepted_spacing_stays_straight() {
    let mut b = built(
        "free_filament_shear",
        &[
            "scheme=stokeslet",
            "stokeslet_walls=false",
            "K=32",
            "Kb=1.0",
            "seed_c=0",
            "N=21",
            "inextensible=true",
            "spacing_filter=0",
        ],
    );
    let h = history(&mut b, 3.0);
    let min_beta = h.iter().map(|x| x.2).fold(f64::INFINITY, f64::min);
    let last = h.last().unwrap().1;
    eprintln!("straight rod N = 21: min β {min_beta:.6}°, θ(3) = {last:.3}°");
    assert!(min_beta > 179.99, "the rod bent: min β = {min_beta}°");
    assert!(
        (-181.0..-178.0).contains(&last),
        "θ(3) = {last}°: not one half-turn into alignment"
    );
}

/// `velocity_at` (the grid-free velocity at field points, which the membrane's flow rates are
/// cut from) evaluated at the body's own points is the step's explicit velocity, the imposed
/// flow plus `M F` with the mobility the step uses, in the channel and in free space: to
/// 1e-10 of the largest velocity (the channel's mode counts differ by design, each within
/// its 1e-13 truncation), on a membrane loaded by 50 steps of its Poiseuille flow.
#[test]
fn grid_free_field_velocity_at_the_points_is_the_steps() {
    for walls in ["stokeslet_walls=true", "stokeslet_walls=false"] {
        let mut b = built(
            "membrane",
            &[
                "scheme=stokeslet",
                walls,
                "Hy=0.25",
                "nx=128",
                "ny=32",
                "N=26",
            ],
        );
        // 50 steps load the membrane, so its forces are not zero
        for _ in 0..50 {
            b.sim.step().expect("stable");
        }
        let sim = &b.sim;
        let pts: Vec<f64> = sim.bodies[0].points.iter().flat_map(|p| *p).collect();
        let forces: Vec<f64> = sim.bodies[0]
            .current_forces()
            .into_iter()
            .flatten()
            .collect();
        let Kernel::Gaussian { sigma } = sim.kernel else {
            panic!("the membrane's default kernel is the Gaussian")
        };
        let blob = Blob::from_kernel_sigma(sigma);
        let mu = sim.fluid.flow.nu();
        let m = if walls.ends_with("true") {
            let ch = Channel {
                blob,
                lx: sim.grid.lx,
                ly: sim.grid.ly,
            };
            ch.matrix(mu, &pts).unwrap()
        } else {
            ibsweep::stokeslet::matrix(blob, mu, &pts)
        };
        let mf = &m * nalgebra::DVector::from_column_slice(&forces);
        let got = ibsweep::stepper::stokeslet::velocity_at(sim, &pts).unwrap();
        let flow = &sim.fluid.flow;
        let g = flow.driving.at(sim.time());
        let scale = got.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for i in 0..pts.len() / 2 {
            let y = pts[2 * i + 1];
            let ly = sim.grid.ly;
            let bg = exact::couette(y, ly, flow.wall_bottom, flow.wall_top)
                + exact::poiseuille(y, ly, g, flow.nu());
            let want = [bg + mf[2 * i], mf[2 * i + 1]];
            for d in 0..2 {
                let err = (got[2 * i + d] - want[d]).abs();
                assert!(
                    err < 1e-10 * scale,
                    "{walls}: point {i}, component {d}: {err:e}"
                );
            }
        }
        assert!(mf.norm() > 1e-6 * scale, "{walls}: the forces move nothing");
    }
}

/// β at the mid-point at t = 0.2 of a seeded filament relaxing in still fluid (grid-free, free
/// space, no filter, dt = 1e-4) with `n` points and either bending sum.
fn relaxed_beta(n: usize, trapezoid: bool) -> f64 {
    let mut b = built(
        "free_filament_shear",
        &[
            "scheme=stokeslet",
            "stokeslet_walls=false",
            "K=0",
            "Kb=0.005",
            "seed_c=0.05",
            "spacing_filter=0",
            "dt=1e-4",
            &format!("N={n}"),
            &format!("bending_trapezoid={trapezoid}"),
        ],
    );
    history(&mut b, 0.2).last().expect("sampled").2
}

/// The thesis's interior bending sum makes a regularized filament first order in ds: its
/// free ends carry curvature the smoothed flow cannot relax, and the sum leaves out half a
/// cell of it at each end. The trapezoid end terms remove that error. Both sums share one
/// limit (N = 81: 173.94° and 173.88°, measured), and at N = 21 the interior sum is 0.25° off
/// it, the end terms 0.06° (results/ends/ has the orbit map: +4.2° and +1.3° at N = 26).
#[test]
fn trapezoid_ends_bring_a_coarse_filament_nearer_its_fine_limit() {
    let limit = relaxed_beta(81, true);
    let interior_fine = relaxed_beta(81, false) - limit;
    let interior = relaxed_beta(21, false) - limit;
    let trapezoid = relaxed_beta(21, true) - limit;
    eprintln!(
        "β(t = 0.2) − β(N = 81, trapezoid): N = 81 interior {interior_fine:.4}°, N = 21 \
         interior {interior:.4}°, N = 21 trapezoid {trapezoid:.4}°"
    );
    assert!(
        interior_fine.abs() < 0.1,
        "the two sums' limits differ: {interior_fine}°"
    );
    assert!(interior.abs() > 0.15, "interior sum at N = 21: {interior}°");
    assert!(
        trapezoid.abs() < interior.abs() / 2.5,
        "trapezoid {trapezoid}° vs {interior}°"
    );
}
