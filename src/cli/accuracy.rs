//! `ibsweep accuracy`: error against CPU seconds for grids × dt × schemes of one scene,
//! measured against a refined reference; Parquet + a log–log chart with the Pareto front,
//! the cheapest setting meeting a target, and the time-to-accuracy ratio against the thesis
//! setting. The study is [`crate::accuracy::report`]; this file parses and prints.

use crate::accuracy::report::{Grid, Study, parse_grid, parse_setting};
use crate::scene::scene;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene name.
    pub scene: String,
    /// Grids of the cross product, as NXxNY (e.g. 128x32,256x64).
    #[arg(long, value_delimiter = ',')]
    pub grids: Vec<String>,
    /// Time steps of the cross product.
    #[arg(long, value_delimiter = ',', value_parser = super::check::time)]
    pub dt: Vec<f64>,
    /// Schemes of the cross product (explicit, implicit, implicit_cn).
    #[arg(long, value_delimiter = ',', default_value = "implicit")]
    pub scheme: Vec<String>,
    /// Lagrangian point factors of the cross product (1 = the scene's ds/h, or its N with the
    /// Gaussian kernel; 0.5 = half the points).
    #[arg(long, value_delimiter = ',', default_value = "1", value_parser = super::check::factor)]
    pub n_factor: Vec<f64>,
    /// Also run every cross-product setting without the advection term.
    #[arg(long)]
    pub also_no_advection: bool,
    /// Extra single settings, NXxNY:dt:scheme[:noadv][:nF] (e.g. 512x128:1e-5:explicit,
    /// 512x128:1e-3:implicit:n0.5).
    #[arg(long = "add", value_delimiter = ',')]
    pub extra: Vec<String>,
    /// The refined reference, NXxNY:dt:scheme.
    #[arg(long, required = true)]
    pub reference: String,
    /// The thesis's setting, for the time-to-accuracy ratio (must be among the settings). Its
    /// grid, dt and scheme only: for the thesis's 4-point line in a fixed-width scene add
    /// `--set kernel=peskin --set kernel_sigma=0`.
    #[arg(long, default_value = "512x128:1e-5:explicit")]
    pub thesis: String,
    /// The accuracy target: largest accepted shape error (fraction of the length). Default:
    /// the scene's own (0.001 membrane, 0.01 two_filaments_shear, 0.02 otherwise; see
    /// `accuracy::scene_target`).
    #[arg(long, value_parser = super::check::factor)]
    pub target: Option<f64>,
    /// A setting "matches the thesis's accuracy" when its error is at most this many times
    /// the thesis setting's (errors this close are within the reference's own uncertainty).
    #[arg(long, default_value_t = 1.1, value_parser = super::check::factor)]
    pub match_factor: f64,
    /// End time of every run (shapes are compared at `samples` equal intervals up to it).
    #[arg(long, value_parser = super::check::time)]
    pub t_end: f64,
    /// Times the shapes are compared at.
    #[arg(long, default_value_t = 10, value_parser = super::check::count)]
    pub samples: usize,
    /// Parameter overrides for every run, e.g. --set Kb=1.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Runs at once (each is timed on its own thread's CPU clock).
    #[arg(long, value_parser = super::check::jobs)]
    pub jobs: Option<usize>,
    /// Output folder (accuracy.parquet, accuracy.png, accuracy.md).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let grids = args
        .grids
        .iter()
        .map(|g| parse_grid(g))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let study = Study {
        scene: args.scene.clone(),
        sets: args.sets.clone(),
        grid: Grid {
            grids,
            dt: args.dt.clone(),
            schemes: args.scheme.clone(),
            n_factors: args.n_factor.clone(),
            also_no_advection: args.also_no_advection,
        },
        extra: args
            .extra
            .iter()
            .map(|e| parse_setting(e))
            .collect::<anyhow::Result<Vec<_>>>()?,
        reference: parse_setting(&args.reference)?,
        thesis: parse_setting(&args.thesis)?,
        target: args.target,
        match_factor: args.match_factor,
        t_end: args.t_end,
        samples: args.samples,
        jobs: args.jobs.unwrap_or_else(super::cores),
        out: args.out.clone(),
    };
    scene(&study.scene)?;
    let settings = study.settings()?;
    study.sample_times()?;
    eprintln!(
        "{}: {} settings (reference {}) to t = {} on {} threads",
        study.scene,
        settings.len(),
        study.reference.label(),
        study.t_end,
        study.jobs
    );
    let bar = indicatif::ProgressBar::new(settings.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} runs {elapsed} {msg}")
            .expect("template"),
    );
    let outcome = study.run(
        |runs, reused| {
            if reused {
                eprintln!(
                    "reusing the reference from {}",
                    study.out.join("reference.json").display()
                );
                bar.set_length(runs as u64);
            }
        },
        |r| {
            bar.set_message(format!("{} {:.1}s", r.setting.label(), r.cpu_seconds));
            bar.inc(1);
        },
    );
    bar.finish_and_clear();
    let md = outcome?.write(&study.out)?;
    print!("{md}");
    println!(
        "→ {} and {}",
        study.out.join("accuracy.parquet").display(),
        study.out.join("accuracy.png").display()
    );
    Ok(ExitCode::SUCCESS)
}
