//! `ibsweep bench`: time the fluid step on a ladder of grids (single thread), or with
//! `--calibrate` fit this machine's per-scheme cost model and cache it for `plan`.

use crate::bench;
use crate::campaign::cost::Calibration;
use std::path::Path;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Grids to time, as NXxNY.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "128x32,256x64,512x128,1024x128,1024x256"
    )]
    pub grids: Vec<String>,
    /// Minimum seconds of timing per measurement (with --calibrate: per explicit-scheme run;
    /// the implicit and Stokes runs go through the scene's whole t_end).
    #[arg(long, default_value_t = 1.0, value_parser = super::check::bench_seconds)]
    pub seconds: f64,
    /// Fit the cost model of `ibsweep plan` (seconds per step = a·cells + b·points +
    /// s·points·stencil + c·points², per scheme) on 24 runs of the two-filament scene, with
    /// the 4-point and the Gaussian kernels, then time the default case of the free-filament,
    /// two-filament and membrane scenes for a factor per scene (about 5 minutes), and
    /// cache it for this machine: $IBSWEEP_CALIBRATION, else
    /// $XDG_CACHE_HOME/ibsweep/calibration.json, else ~/.cache/ibsweep/calibration.json.
    #[arg(long)]
    pub calibrate: bool,
    /// With --calibrate: also time `plan`'s probe and write the calibration with it as a
    /// reference file (assets/reference_calibration.json is the one ibsweep ships), with
    /// this note on the machine, date and load.
    #[arg(long, value_names = ["FILE", "NOTE"], num_args = 2)]
    pub write_reference: Option<Vec<String>>,
    /// With --calibrate: time only these schemes and scenes (comma-separated), to run the
    /// parts of a calibration in parallel; their files are combined with --merge.
    #[arg(long, requires = "calibrate", value_delimiter = ',')]
    pub only: Vec<String>,
    /// Combine the calibration files of parts run with --only (same machine) into one: all
    /// their samples refitted, the scene factors formed again; cached like --calibrate.
    #[arg(long, value_delimiter = ',', conflicts_with_all = ["calibrate", "probe"])]
    pub merge: Vec<std::path::PathBuf>,
    /// With --calibrate: time 10 steps per run instead (seconds, not minutes), to check that
    /// it runs; the fit is not worth keeping (scripts/readme_examples.sh uses it).
    #[arg(long, requires = "calibrate", hide = true)]
    pub smoke: bool,
    /// Time `plan`'s probe (about 2 s, single thread) and print it against the shipped
    /// reference machine's.
    #[arg(long, conflicts_with = "calibrate")]
    pub probe: bool,
}

pub fn run(args: Args) -> anyhow::Result<std::process::ExitCode> {
    if args.calibrate {
        return calibrate(&args);
    }
    if !args.merge.is_empty() {
        return merge(&args);
    }
    if args.probe {
        let reference = crate::campaign::cost::Reference::shipped()?;
        let p = bench::probe()?;
        println!(
            "probe: {:.3} s CPU, {:.3} s wall here; {:.3} s CPU on the reference machine \
             ({}): {:.2}×",
            p.cpu_seconds,
            p.wall_seconds,
            reference.probe.cpu_seconds,
            reference.note,
            p.cpu_seconds / reference.probe.cpu_seconds
        );
        return Ok(std::process::ExitCode::SUCCESS);
    }
    println!(
        "fluid step (two stages: 2 Helmholtz pairs + 2 Poisson solves), single thread; \"6 \
            solves\" times those direct solves alone"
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

/// Time the calibration runs, fit, print the fit against every run, and cache it.
fn calibrate(args: &Args) -> anyhow::Result<std::process::ExitCode> {
    let path = Calibration::default_path().ok_or_else(|| {
        anyhow::anyhow!("no cache folder: set IBSWEEP_CALIBRATION, XDG_CACHE_HOME or HOME")
    })?;
    // the explicit runs are time-boxed (2.5 s each by default); the others run whole
    let seconds = if args.seconds == 1.0 {
        2.5
    } else {
        args.seconds
    };
    eprintln!(
        "calibrating: {} schemes × {} runs, single thread: explicit ≥ {seconds} s each, the \
         implicit and Stokes schemes over the scene's whole t_end, then the default cases of {} \
         scenes (about 5 minutes in all)",
        bench::CALIBRATION_SCHEMES.len(),
        bench::CALIBRATION_RUNS.len(),
        bench::CALIBRATION_SCENES.len()
    );
    // The reference's probe is timed first, in a fresh process as `plan` times it: after five
    // minutes of runs the same probe took 1.32 s where a fresh `plan` took 0.94-1.05 s.
    let probe = args
        .write_reference
        .is_some()
        .then(bench::probe)
        .transpose()?;
    let wanted = |name: &str| args.only.is_empty() || args.only.iter().any(|o| o == name);
    let mut samples = Vec::new();
    for (scheme, dt) in bench::CALIBRATION_SCHEMES {
        if !wanted(scheme) {
            continue;
        }
        for run in bench::CALIBRATION_RUNS {
            let whole = scheme != "explicit" && !args.smoke;
            let (warmup, seconds) = if args.smoke { (0, 0.0) } else { (20, seconds) };
            let s = bench::calibration_sample(scheme, dt, run, warmup, seconds, whole)?;
            eprintln!(
                "  {scheme:<12} {:>4}×{:<4} {:>4} points, stencil {:>5.2}: {:>8.3} ms/step ({} \
                    steps)",
                s.nx,
                s.ny,
                s.points,
                s.stencil,
                s.seconds_per_step * 1e3,
                s.steps
            );
            samples.push(s);
        }
    }
    let mut cal = Calibration::fit(samples)?;
    for scene in bench::CALIBRATION_SCENES {
        if !wanted(scene) {
            continue;
        }
        let s = bench::scene_sample(scene, !args.smoke)?;
        if !cal.schemes.contains_key(&s.scheme) {
            // a part run without the scene's scheme: its factor is formed by --merge
            let factor = 0.0;
            cal.scenes.insert(
                scene.to_string(),
                crate::campaign::cost::SceneFactor { factor, sample: s },
            );
            continue;
        }
        let factor = cal.add_scene(scene, s.clone())?;
        eprintln!(
            "  {scene:<20} default ({}, {}×{}, {} points): {:>8.3} ms/step, {factor:.2}× the model",
            s.scheme,
            s.nx,
            s.ny,
            s.points,
            s.seconds_per_step * 1e3
        );
    }
    if args.only.is_empty() {
        time_concurrency(&mut cal, args.smoke)?;
    }
    finish(args, &cal, &path, probe)
}

/// Time the scene cases on every core at once (a whole calibration only; not one part).
fn time_concurrency(cal: &mut Calibration, smoke: bool) -> anyhow::Result<()> {
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    if workers > 1 {
        let c = bench::concurrency(cal, workers, !smoke)?;
        for (scene, f) in &c.scenes {
            eprintln!("  {scene:<20} default, {workers} at once: {f:.2}× its time alone");
        }
        cal.concurrency = Some(c);
    }
    Ok(())
}

/// Combine the part files of a calibration run in parallel (`--only`).
fn merge(args: &Args) -> anyhow::Result<std::process::ExitCode> {
    let path = Calibration::default_path().ok_or_else(|| {
        anyhow::anyhow!("no cache folder: set IBSWEEP_CALIBRATION, XDG_CACHE_HOME or HOME")
    })?;
    let (mut samples, mut scenes) = (Vec::new(), Vec::new());
    let this = crate::campaign::cost::Machine::this();
    for file in &args.merge {
        let text = std::fs::read_to_string(file)
            .map_err(|e| anyhow::anyhow!("--merge {}: {e}", file.display()))?;
        let part: Calibration = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("--merge {}: not a calibration: {e}", file.display()))?;
        anyhow::ensure!(
            part.machine == this,
            "--merge {}: made on {} ({}), not this machine",
            file.display(),
            part.machine.host,
            part.machine.cpu
        );
        samples.extend(part.samples);
        scenes.extend(part.scenes);
    }
    let mut cal = Calibration::fit(samples)?;
    for (scene, f) in scenes {
        cal.add_scene(&scene, f.sample)?;
    }
    finish(args, &cal, &path, None)
}

/// Print the fit, cache it, and write the reference file when asked (with `probe`, timed at
/// the start of the calibration).
fn finish(
    args: &Args,
    cal: &Calibration,
    path: &Path,
    probe: Option<bench::ProbeTiming>,
) -> anyhow::Result<std::process::ExitCode> {
    println!("seconds per step = a·cells + b·points + s·points·stencil + c·points²");
    println!(
        "{:<12} {:>11} {:>11} {:>11} {:>11}   worst fit",
        "scheme", "a", "b", "s", "c"
    );
    for (name, m) in &cal.schemes {
        let worst = cal
            .samples
            .iter()
            .filter(|s| &s.scheme == name)
            .map(|s| s.misfit(m))
            .fold(0.0f64, |w, e| if e.abs() > w.abs() { e } else { w });
        println!(
            "{name:<12} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e}   {:+.1} %",
            m.a,
            m.b,
            m.s,
            m.c,
            100.0 * worst
        );
    }
    cal.save(path)?;
    if let (Some([file, note]), Some(probe)) = (args.write_reference.as_deref(), probe) {
        let reference = crate::campaign::cost::Reference {
            what: crate::campaign::cost::REFERENCE_WHAT.into(),
            note: note.clone(),
            probe,
            calibration: cal.clone(),
        };
        crate::output::atomic_write_bytes(Path::new(file), reference.to_json()?.as_bytes())?;
        println!(
            "reference written to {file} (probe {:.3} s CPU)",
            probe.cpu_seconds
        );
    }
    println!(
        "cached for {} ({}, ibsweep {}) in {}",
        cal.machine.host,
        cal.machine.cpu,
        cal.machine.ibsweep_version,
        path.display()
    );
    Ok(std::process::ExitCode::SUCCESS)
}
