//! Point-scale kinks of the softest two-filament pair (issue 33): K = 32, Kb = 2.5e-4,
//! L = 0.3 at sweeps/two_filaments.toml's settings (256×64, `implicit_cn`, dt = 5e-4,
//! σ = 1/128, ds ≤ 0.26σ, end terms, contact in radii, D = 0.33), run to t = 1. With the
//! spacing filter alone (4σ, the scene's default) single links fold against their neighbours
//! by 89–95° there (results/every_knob/link_turns.md); with the bend filter at 4σ, the
//! campaign's setting, no two adjacent links turn by more than a few degrees.

use ibsweep::body::spacing::turn_angles;
use ibsweep::scene::{build, scene};

/// The largest turn between two adjacent links of either filament at t = 1, degrees.
fn largest_turn_at_t1(extra: &[&str]) -> f64 {
    let mut p = scene("two_filaments_shear").unwrap().defaults;
    let settings = [
        "bending_trapezoid=true",
        "N=0",
        "point_spacing=0.26",
        "contact_range=0",
        "contact_gap=1",
        "L=0.3",
        "D=0.33",
        "K=32",
        "Kb=2.5e-4",
    ];
    let text: Vec<String> = settings
        .iter()
        .chain(extra)
        .map(|s| s.to_string())
        .collect();
    p.apply_text(&text).unwrap();
    let mut sim = build("two_filaments_shear", &p).unwrap().sim;
    let steps = (1.0 / sim.dt).round() as u64;
    for _ in 0..steps {
        sim.step().expect("stable to t = 1");
    }
    sim.bodies
        .iter()
        .flat_map(|body| turn_angles(&body.points[..body.n_points()]))
        .map(|turn| turn.abs().to_degrees())
        .fold(0.0, f64::max)
}

#[test]
fn the_bend_filter_keeps_the_soft_pair_free_of_point_scale_kinks() {
    let spacing_only = largest_turn_at_t1(&[]);
    assert!(
        spacing_only > 45.0,
        "the spacing filter alone folds a link: {spacing_only:.1}°"
    );
    let with_bends = largest_turn_at_t1(&["bend_filter=4"]);
    assert!(
        with_bends < 5.0,
        "with the bend filter the largest turn is {with_bends:.1}°"
    );
}
