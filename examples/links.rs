//! Diagnostic: how a filament's point spacing evolves, and in which modes.
//!
//! `cargo run --release --example links -- SCENE [key=value …]` runs the scene's first body
//! and prints, every 0.1 time units: the orientation θ of the end-to-end vector (degrees), the
//! mean and largest link strain (and the link where it is) |X_{k+1} − X_k|/Δs − 1, and the
//! amplitude of each cosine mode j of the link strain along the filament (wavelength 2L/j).
//! Growth confined to the high modes is the spacing drift that `spacing_filter` removes
//! (compare with `spacing_filter=0`).

use ibsweep::body::BodyKind;
use ibsweep::scene::{build, scene};
use std::f64::consts::PI;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(name) = args.first() else {
        eprintln!("usage: links SCENE [key=value …]");
        std::process::exit(2);
    };
    let mut p = scene(name).expect("known scene").defaults;
    p.apply_text(&args[1..]).expect("valid key=value settings");
    let t_end = p.f64("t_end").unwrap();
    let mut b = build(name, &p).expect("scene builds");
    let every = ((0.1 / b.sim.dt).round() as u64).max(1);
    let steps = (t_end / b.sim.dt).round() as u64;
    for s in 0..=steps {
        if s % every == 0 {
            report(&b.sim.bodies[0], b.sim.time());
        }
        if s < steps {
            b.sim.step().expect("stable run");
        }
    }
}

fn report(body: &ibsweep::body::Body, t: f64) {
    let BodyKind::Filament(f) = &body.kind else {
        return;
    };
    let pts = &body.points;
    let strain: Vec<f64> = pts
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])) / f.ds - 1.0)
        .collect();
    let m = strain.len();
    let mean = strain.iter().sum::<f64>() / m as f64;
    let (worst_at, worst) = strain
        .iter()
        .enumerate()
        .fold(
            (0, 0.0f64),
            |(k, a), (i, v)| if v.abs() > a { (i, v.abs()) } else { (k, a) },
        );
    let modes: Vec<String> = (1..m)
        .map(|j| {
            let c: f64 = strain
                .iter()
                .enumerate()
                .map(|(i, v)| v * (PI * j as f64 * (i as f64 + 0.5) / m as f64).cos())
                .sum::<f64>()
                * 2.0
                / m as f64;
            format!("{:.4}", c.abs())
        })
        .collect();
    let d = [pts[m][0] - pts[0][0], pts[m][1] - pts[0][1]];
    println!(
        "t={t:.2} theta={:7.2} mean_strain={mean:+.4} max_strain={worst:.4} at_link={worst_at} \
         modes[1..]={}",
        d[1].atan2(d[0]).to_degrees(),
        modes.join(" ")
    );
    // LINKS_PROFILE=1 also prints the strain of every link, to see where along the filament
    // it sits.
    if std::env::var_os("LINKS_PROFILE").is_some() {
        let row: Vec<String> = strain
            .iter()
            .map(|v| format!("{:+.4}", v * 100.0))
            .collect();
        println!("  strain % by link: {}", row.join(" "));
    }
}
