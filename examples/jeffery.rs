//! Measurement: the fitted Jeffery aspect ratio of a rigid filament against the grid.
//!
//! `cargo run --release --example jeffery -- LX T_END NY[,NY…] [key=value …]` runs
//! [`ibsweep::verify::ib::jeffery_run`] (L = 0.1, Kb = 1, from 45°, K = 32, Re = 0.1,
//! ds = h/2, explicit, dt = 6.4e-3·h) on a channel LX long for each ny and prints one row per
//! grid: the fitted r, its Jeffery period, the rotation, the largest length error and the wall
//! time; then the observed order of the period over each three successive grids (any h
//! ratios: [`ibsweep::verify::order_from_changes`]). Settings such
//! as `thickness=0.04` or `spacing_filter=0` are passed to the scene.

use ibsweep::verify::ib::{jeffery_h, jeffery_run};
use ibsweep::verify::order_from_changes;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: jeffery LX T_END NY[,NY…] [key=value …]");
        std::process::exit(2);
    }
    let lx: f64 = args[0].parse().expect("LX is a number");
    let t_end: f64 = args[1].parse().expect("T_END is a number");
    let nys: Vec<usize> = args[2]
        .split(',')
        .map(|s| s.parse().expect("NY is a whole number"))
        .collect();
    let sets = &args[3..];
    println!("# Lx = {lx}, t_end = {t_end}, settings {sets:?}");
    println!(
        "| ny | h | r | period | rotated (°) | max length error % \
         | max satellite slip / h | wall s |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut periods = Vec::new();
    for &ny in &nys {
        let t0 = Instant::now();
        let f = jeffery_run(ny, lx, t_end, sets);
        println!(
            "| {ny} | {:.5} | {:.4} | {:.5} | {:.1} | {:.3} | {:.2e} | {:.1} |",
            jeffery_h(ny),
            f.r,
            f.period,
            f.rotated_deg,
            100.0 * f.max_length_error,
            f.max_satellite_slip,
            t0.elapsed().as_secs_f64()
        );
        periods.push(f.period);
    }
    let hs: Vec<f64> = nys.iter().map(|&ny| jeffery_h(ny)).collect();
    for (w, h) in periods.windows(3).zip(hs.windows(3)) {
        let order = order_from_changes([h[0], h[1], h[2]], [w[0], w[1], w[2]]);
        println!(
            "period changes {:.3e}, {:.3e}: observed order {}",
            w[1] - w[0],
            w[2] - w[1],
            order.map_or("undefined".to_string(), |p| format!("{p:.2}"))
        );
    }
}
