//! `ibsweep bench`: time the fluid step on a ladder of grids (single thread).

use crate::bench;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Grids to time, as NXxNY.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "128x32,256x64,512x128,1024x128,1024x256"
    )]
    pub grids: Vec<String>,
    /// Minimum seconds of timing per measurement.
    #[arg(long, default_value_t = 1.0, value_parser = super::check::bench_seconds)]
    pub seconds: f64,
}

pub fn run(args: Args) -> anyhow::Result<std::process::ExitCode> {
    println!(
        "fluid step (two stages: 2 Helmholtz pairs + 2 Poisson solves), single thread; \"6 solves\" times those direct solves alone"
    );
    println!(
        "{:>10} {:>10} {:>12} {:>14} {:>12} {:>12} {:>14}",
        "grid",
        "ms/step",
        "steps/s",
        "cells·steps/s",
        "ms/6 solves",
        "step/solves",
        "growth vs 1st"
    );
    let mut first: Option<(f64, f64)> = None;
    for g in &args.grids {
        let (nx, ny) = g
            .split_once('x')
            .and_then(|(a, b)| Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)))
            .ok_or_else(|| anyhow::anyhow!("--grids: `{g}` is not NXxNY (e.g. 512x128)"))?;
        let b = bench::fluid_step(nx, ny, args.seconds);
        let cells = (nx * ny) as f64;
        let (c0, t0) = *first.get_or_insert((cells, b.seconds_per_step));
        println!(
            "{:>10} {:>10.3} {:>12.1} {:>14.3e} {:>12.3} {:>12.2} {:>8.1}× ({:.1}× cells)",
            g,
            b.seconds_per_step * 1e3,
            b.steps_per_second(),
            b.cell_steps_per_second(),
            b.seconds_per_step_solves * 1e3,
            b.seconds_per_step / b.seconds_per_step_solves,
            b.seconds_per_step / t0,
            cells / c0
        );
    }
    Ok(std::process::ExitCode::SUCCESS)
}
