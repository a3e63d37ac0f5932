//! `ibsweep stability`: map stable/unstable over dt × Ks (× Kb, scheme) for a scene, with the
//! failure mode of each unstable point; Parquet + one PNG map per Kb and scheme.

use crate::output::write_parquet;
use crate::scene::scene;
use crate::stability::{Point, boundary, run_map};
use anyhow::Context;
use polars::prelude::DataFrame;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene name.
    pub scene: String,
    /// Time steps to try.
    #[arg(long, value_delimiter = ',', required = true, value_parser = super::check::time)]
    pub dt: Vec<f64>,
    /// Stretching stiffnesses to try.
    #[arg(long, value_delimiter = ',', required = true, value_parser = super::check::stiffness)]
    pub ks: Vec<f64>,
    /// Bending stiffnesses to try (default: the scene's Kb).
    #[arg(long, value_delimiter = ',', value_parser = super::check::stiffness)]
    pub kb: Vec<f64>,
    /// Schemes to compare.
    #[arg(long, value_delimiter = ',', default_value = "explicit")]
    pub scheme: Vec<String>,
    /// Steps run at each point (the horizon; instabilities usually show within a few hundred).
    #[arg(long, default_value_t = 400, value_parser = super::check::count)]
    pub steps: usize,
    /// Parameter overrides for every point, e.g. --set nx=256 --set ny=64 --set N=50.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Points run at once.
    #[arg(long, value_parser = super::check::jobs)]
    pub jobs: Option<usize>,
    /// Output folder (stability.parquet, stability_<scheme>_Kb<kb>.png).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let def = scene(&args.scene)?;
    let mut base = def.defaults.clone();
    base.apply_text(&args.sets)?;
    let kbs = if args.kb.is_empty() {
        vec![base.f64("Kb")?]
    } else {
        args.kb.clone()
    };
    let jobs = args.jobs.unwrap_or_else(super::cores);
    eprintln!(
        "{}: {} points × {} steps on {jobs} threads",
        args.scene,
        args.dt.len() * args.ks.len() * kbs.len() * args.scheme.len(),
        args.steps
    );
    let pts = run_map(
        &base,
        &args.scene,
        &args.scheme,
        &args.dt,
        &args.ks,
        &kbs,
        args.steps as u64,
        jobs,
    );
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    write_parquet(&point_table(&pts)?, &args.out.join("stability.parquet"))?;
    write_maps(&args, &kbs, &pts)?;
    print_boundary(&pts);
    println!("→ {}", args.out.join("stability.parquet").display());
    Ok(ExitCode::SUCCESS)
}

/// One row per point: scheme, dt, Ks, Kb, whether stable, the failure mode and when, and
/// the time-step estimate.
fn point_table(pts: &[Point]) -> anyhow::Result<DataFrame> {
    let num = |f: fn(&Point) -> f64| pts.iter().map(f).collect::<Vec<_>>();
    Ok(polars::df!(
        "scheme" => pts.iter().map(|p| p.scheme.as_str()).collect::<Vec<_>>(),
        "dt" => num(|p| p.dt),
        "Ks" => num(|p| p.ks),
        "Kb" => num(|p| p.kb),
        "stable" => pts.iter().map(|p| p.stable).collect::<Vec<_>>(),
        "mode" => pts.iter().map(|p| p.mode.as_str()).collect::<Vec<_>>(),
        "fail_time" => num(|p| p.fail_time),
        "fail_step" => pts.iter().map(|p| p.fail_step as i64).collect::<Vec<_>>(),
        "steps" => pts.iter().map(|p| p.steps as i64).collect::<Vec<_>>(),
        "max_length_error" => num(|p| p.max_length_error),
        "wall_seconds" => num(|p| p.wall_seconds),
        "dt_estimate_c1" => num(|p| p.dt_estimate_c1),
    )?)
}

/// One category map of stable/unstable (with the mode) over dt × Ks per scheme and Kb.
fn write_maps(args: &Args, kbs: &[f64], pts: &[Point]) -> anyhow::Result<()> {
    for s in &args.scheme {
        for &kb in kbs {
            let cat: Vec<(f64, f64, String)> = pts
                .iter()
                .filter(|p| &p.scheme == s && p.kb == kb)
                .map(|p| {
                    (
                        p.dt,
                        p.ks,
                        if p.stable {
                            "stable".to_string()
                        } else {
                            format!("unstable: {}", p.mode)
                        },
                    )
                })
                .collect();
            let path = args.out.join(format!("stability_{s}_Kb{kb}.png"));
            crate::plot::category_map(
                &path,
                &format!("{} — {s} scheme, Kb = {kb}", args.scene),
                "dt",
                "Ks",
                &cat,
                true,
                true,
            )?;
        }
    }
    Ok(())
}

/// The largest stable dt of each scheme, Ks and Kb against the estimate.
fn print_boundary(pts: &[Point]) {
    println!(
        "{:<10} {:>10} {:>10} {:>14} {:>14} {:>8}",
        "scheme", "Ks", "Kb", "largest dt", "μ/(4Ks/ds+16Kb/ds³)", "C"
    );
    for (s, ks, kb, best, est) in boundary(pts) {
        let c = best.map(|b| b / est);
        println!(
            "{s:<10} {ks:>10} {kb:>10} {:>14} {est:>14.3e} {:>8}",
            best.map(|b| format!("{b:e}"))
                .unwrap_or_else(|| "none".into()),
            c.map(|c| format!("{c:.0}")).unwrap_or_default()
        );
    }
}
