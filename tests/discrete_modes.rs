//! Discrete modes that no physics asked for: the point-spacing drift of free filaments, the
//! exact point symmetry of the centred scenes that hides the C mode unless a seed is stated,
//! and the spacing filter, which removes short link modes but not from the reported stretch.

use ibsweep::body::BodyKind;
use ibsweep::scene::{Built, build, scene};

/// The scene at its round-4 defaults with `sets`: the 4-point line of points, the 8-cell
/// spacing filter and the Navier–Stokes step (`implicit_cn`). The modes here are the line's,
/// and the figures quoted below were measured with those settings, the scenes' defaults until
/// round 5 made the free filaments a Gaussian of fixed width and `stokes`. A key given in
/// `sets` replaces its round-4 value.
fn built(name: &str, sets: &[&str]) -> Built {
    let mut p = scene(name).unwrap().defaults;
    let round4 = [
        "scheme=implicit_cn",
        "kernel=peskin",
        "kernel_sigma=0",
        "spacing_filter=8",
    ];
    let key = |s: &str| s.split('=').next().unwrap_or("").to_string();
    let given: Vec<String> = sets.iter().map(|s| key(s)).collect();
    let sets: Vec<String> = round4
        .into_iter()
        .filter(|r| !given.contains(&key(r)))
        .chain(sets.iter().copied())
        .map(|s| s.to_string())
        .collect();
    p.apply_text(&sets).unwrap();
    build(name, &p).unwrap()
}

/// Runs to `t_end` and returns the largest length error ε of body 0 seen at every 20th step.
fn max_length_error(b: &mut Built, t_end: f64) -> f64 {
    let steps = (t_end / b.sim.dt).round() as u64;
    let mut worst: f64 = 0.0;
    for s in 1..=steps {
        b.sim.step().unwrap();
        if s % 20 == 0 {
            let body = &b.sim.bodies[0];
            if let BodyKind::Filament(f) = &body.kind {
                worst = worst.max(f.length_error(&body.points));
            }
        }
    }
    worst
}

/// A stiff filament tilted 5° into the extensional quadrant turns slowly towards the flow and
/// lies aligned, nearly unstressed: its physical strain is below 0.1 %. Without the spacing
/// filter its length error still grows to ε = 2.5 % by t = 3 (links bunch in modes shorter than
/// 2h that the kernel cannot see); with it ε stays at 0.14 % (0.052 % at the scene's
/// present Ks = 20000 and 8-cell filter, measured). The bound is 0.5 %.
#[test]
fn aligned_unstressed_filament_keeps_its_point_spacing_over_t_3() {
    let mut b = built(
        "free_filament_shear",
        &["K=16", "Kb=1.0", "angle=5", "t_end=3"],
    );
    let eps = max_length_error(&mut b, 3.0);
    eprintln!("largest ε over t = 3: {:.3} %", 100.0 * eps);
    assert!(eps < 5e-3, "length error reached {:.3} %", 100.0 * eps);
}

/// max_k |X_k + X_{N−1−k} − 2c|, c the channel centre: zero for a shape point-symmetric about c.
fn symmetry_residual(b: &Built) -> f64 {
    let pts = &b.sim.bodies[0].points;
    let c = [0.5 * b.sim.grid.lx, 0.5 * b.sim.grid.ly];
    let n = pts.len();
    (0..n)
        .map(|k| {
            let d = [
                pts[k][0] + pts[n - 1 - k][0] - 2.0 * c[0],
                pts[k][1] + pts[n - 1 - k][1] - 2.0 * c[1],
            ];
            (d[0] * d[0] + d[1] * d[1]).sqrt()
        })
        .fold(0.0, f64::max)
}

/// Both runs start in the compressional quadrant of a soft filament (VFF = 640), where the C
/// mode buckles. Without a seed the discrete problem is exactly point-symmetric and stays so
/// (the C mode cannot grow); with a C seed of 0.5 % of L the symmetric part grows tenfold.
#[test]
fn point_symmetry_holds_without_a_seed_and_a_c_seed_grows() {
    let base = ["K=32", "Kb=5e-4", "angle=-5", "t_end=0.4"];
    let mut plain = built("free_filament_shear", &[&base[..], &["seed_c=0"]].concat());
    let l: f64 = 0.1;
    assert!(symmetry_residual(&plain) < 1e-14 * l.max(1.0));
    for _ in 0..800 {
        plain.sim.step().unwrap();
    }
    let r_plain = symmetry_residual(&plain);
    assert!(
        r_plain < 1e-10,
        "point symmetry broke by {r_plain:e} without a seed"
    );

    let mut seeded = built(
        "free_filament_shear",
        &[&base[..], &["seed_c=0.005"]].concat(),
    );
    let r0 = symmetry_residual(&seeded);
    assert!(
        (r0 / (2.0 * 0.005 * l) - 1.0).abs() < 0.01,
        "seed residual {r0}"
    );
    for _ in 0..800 {
        seeded.sim.step().unwrap();
    }
    let r1 = symmetry_residual(&seeded);
    eprintln!("C-mode residual: {r0:.3e} → {r1:.3e} (×{:.1})", r1 / r0);
    assert!(r1 > 10.0 * r0, "C seed grew only ×{:.2}", r1 / r0);
}

/// The seeded shape is built from its tangent angle, so every link keeps the rest spacing; the
/// offset moves the chord's middle.
#[test]
fn seeded_and_offset_filament_keeps_its_rest_spacing() {
    let b = built(
        "two_filaments_shear",
        &[
            "seed_c=0.02",
            "seed_s=-0.01",
            "offset_y=0.01",
            "offset_x=-0.02",
        ],
    );
    for body in &b.sim.bodies {
        let BodyKind::Filament(f) = &body.kind else {
            panic!("not a filament")
        };
        assert!(f.length_error(&body.points) < 1e-12);
        let n = body.points.len();
        let mid_y = 0.5 * (body.points[0][1] + body.points[n - 1][1]);
        assert!(
            (mid_y - (0.25 + 0.01)).abs() < 1e-12,
            "chord middle at y = {mid_y}"
        );
    }
    let x1 = 0.5 * (b.sim.bodies[0].points[0][0] + b.sim.bodies[0].points[25][0]);
    assert!((x1 - (1.0 - 0.15 - 0.02)).abs() < 1e-12, "x = {x1}");
}

/// The physical strain of a free rod in shear: a 2D segment of length L in a straining flow of
/// rate E carries the tension T(s) = 4μE·√((L/2)² − s²), at most 2μEL; E ≤ K/2 (at 45°) and
/// μ = 1/Re, so the strain is at most K·L/(Re·Ks) and ε (eq. 4.23, ≈ twice the strain) at most
/// 2·K·L/(Re·Ks).
fn rod_strain_estimate(k: f64, l: f64, re: f64, ks: f64) -> f64 {
    2.0 * k * l / (re * ks)
}

/// The soft-flow end of the orbit map (K = 32, L = 0.1 = 12.8 cells, rigid at Kb = 0.1) flips
/// through both quadrants by t = 0.5. At the round-4 defaults (Ks = 20000, an 8-cell spacing
/// filter) its largest ε must stay within twice the rod estimate (0.32 %), and be at least half
/// of it (the stretch is the physical one, not absent). Measured: ε = 0.59 %. With the 4-cell
/// filter of the other scenes the overshoot beside each free end stays (ε = 0.87 %, fails), and
/// at the thesis's Ks = 5000 the estimate itself is 1.28 %.
#[test]
fn free_rod_strain_stays_within_twice_the_rod_estimate_through_a_flip() {
    // the 4-point line this was measured on (the scene's default until the fixed-width
    // Gaussian; with it, σ = 1/128, ε reaches 1.47 % at the 4σ filter, 1.03 % at 6σ and
    // 0.79 % at 8σ, whatever N or the scheme: docs/convergence.md)
    let mut b = built("free_filament_shear", &["K=32", "Kb=0.1", "t_end=0.5"]);
    let p = scene("free_filament_shear").unwrap().defaults;
    let estimate = rod_strain_estimate(32.0, 0.1, p.f64("Re").unwrap(), p.f64("Ks").unwrap());
    let eps = max_length_error(&mut b, 0.5);
    eprintln!(
        "largest ε {:.3} % against the rod estimate {:.3} %",
        100.0 * eps,
        100.0 * estimate
    );
    assert!(
        eps <= 2.0 * estimate,
        "ε = {:.3} % > 2 × {:.3} %",
        100.0 * eps,
        100.0 * estimate
    );
    assert!(
        eps >= 0.5 * estimate,
        "ε = {:.3} % < half the estimate",
        100.0 * eps
    );
}

/// Points on the x axis with link lengths `ds·(1 + a·cos(π·j·(i+½)/m))`.
fn line_with_mode(m: usize, ds: f64, j: usize, a: f64) -> Vec<[f64; 2]> {
    let mut x = 0.0;
    let mut p = vec![[0.0, 0.0]];
    for i in 0..m {
        x += ds * (1.0 + a * (std::f64::consts::PI * j as f64 * (i as f64 + 0.5) / m as f64).cos());
        p.push([x, 0.0]);
    }
    p
}

/// An aligned filament whose links carry a short stretch pattern (±10 %, wavelength ≈ 2.4
/// links, far below the 4-cell cutoff), on the round-4 line with the spacing filter at
/// `filter` cells.
fn stretched_filament(filter: &str) -> Built {
    let filter = format!("spacing_filter={filter}");
    let sets = [
        "nx=64", "ny=16", "L=0.4", "N=21", "seed_c=0", "angle=0", &filter,
    ];
    let mut built = built("free_filament_shear", &sets);
    let m = 20;
    let ds = 0.4 / m as f64;
    let stretched = line_with_mode(m, ds, 16, 0.1);
    let x0 = 1.0 - 0.5 * stretched[m][0];
    for (q, s) in built.sim.bodies[0].points.iter_mut().zip(&stretched) {
        *q = [x0 + s[0], 0.25];
    }
    built
}

/// Issue 33: the guard and the reported length error see the state before the filter. The
/// stretched filament is filtered back to even links within the step, yet the run still
/// reports its stretch, and the body records the energy the filter took.
#[test]
fn a_stretched_filament_with_the_filter_on_still_reports_its_stretch() {
    let mut built = stretched_filament("4");
    let sim = &mut built.sim;
    let before = sim.bodies[0]
        .as_filament()
        .unwrap()
        .length_error(&sim.bodies[0].points);
    assert!(before > 0.19, "{before}");
    let report = ibsweep::sim::Run::new(1).run(sim, &mut ()).unwrap();
    let body = &sim.bodies[0];
    let after = body.as_filament().unwrap().length_error(body.shape());
    assert!(after < 0.05, "the filter evened the links: {after}");
    assert!(
        report.max_length_error > 0.15,
        "reported {} (the filtered state's is {after})",
        report.max_length_error
    );
    assert!(body.filtered.length_error_before > 0.15);
    assert!(body.filtered.energy > 0.0 && body.filtered.link_norm > 0.05);
}

/// Without a filter the state "before the filter" is the state itself: the time series'
/// `length_error_before_filter` is its length error (it read 0 before stop 50), and nothing is
/// removed.
#[test]
fn without_the_filter_the_error_before_it_is_the_states_own() {
    let mut built = stretched_filament("0");
    let sim = &mut built.sim;
    ibsweep::sim::Run::new(1).run(sim, &mut ()).unwrap();
    let body = &sim.bodies[0];
    let now = body.as_filament().unwrap().length_error(body.shape());
    assert!(now > 0.15, "unfiltered, the stretch stays: {now}");
    assert_eq!(body.filtered.length_error_before, now);
    assert_eq!((body.filtered.energy, body.filtered.link_norm), (0.0, 0.0));
}
