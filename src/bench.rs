//! Benchmarks of the solver (not timed tests): steps per second and cells·steps per second,
//! each reported as a ratio against a baseline measured in the same run (a single Poisson
//! solve on the same grid), since wall-clock numbers on shared machines are noisy.

use crate::fluid::{Driving, FlowParams, FluidSolver, FluidState};
use crate::grid::{Grid, MacVector};
use crate::verify::fluid::perturbed_poiseuille;
use std::collections::BTreeMap;
use std::time::Instant;

/// Timing of one grid.
#[derive(Clone, Debug)]
pub struct FluidBench {
    pub nx: usize,
    pub ny: usize,
    pub seconds_per_step: f64,
    pub seconds_per_poisson: f64,
    /// The step's six direct solves alone: 2 Poisson + 2 × (Helmholtz u + Helmholtz v).
    pub seconds_per_step_solves: f64,
}

impl FluidBench {
    pub fn steps_per_second(&self) -> f64 {
        1.0 / self.seconds_per_step
    }

    pub fn cell_steps_per_second(&self) -> f64 {
        (self.nx * self.ny) as f64 / self.seconds_per_step
    }
}

/// Repeat `f` until at least `min_seconds` have passed (after one warm-up call); seconds per call.
pub fn time_per_call(min_seconds: f64, mut f: impl FnMut()) -> f64 {
    f();
    let start = Instant::now();
    let mut n = 0u64;
    loop {
        f();
        n += 1;
        let el = start.elapsed().as_secs_f64();
        if el >= min_seconds && n >= 3 {
            return el / n as f64;
        }
    }
}

/// Time one full two-stage fluid step (advection on, Re = 1, Poiseuille plus a perturbation)
/// and one Poisson solve on an `nx × ny` grid of a 4 × 1 channel.
pub fn fluid_step(nx: usize, ny: usize, min_seconds: f64) -> FluidBench {
    let grid = Grid::new(nx, ny, 4.0, 1.0).expect("benchmark grid");
    let flow = FlowParams {
        re: 1.0,
        driving: Driving::Constant(12.0),
        wall_bottom: 0.0,
        wall_top: 0.0,
        advection: true,
    };
    let mut solver = FluidSolver::new(grid, flow);
    let mut state = FluidState {
        vel: perturbed_poiseuille(&grid, 0.05),
        p: vec![0.0; grid.cells()],
        time: 0.0,
    };
    let mut half = state.clone();
    let force = MacVector::zeros(&grid);
    let dt = 1e-4;
    let seconds_per_step = time_per_call(min_seconds, || {
        solver.step(&mut state, &force, dt, &mut half)
    });
    let mut rhs: Vec<f64> = (0..grid.cells())
        .map(|k| ((k * 7919) % 101) as f64 - 50.0)
        .collect();
    let mean = rhs.iter().sum::<f64>() / rhs.len() as f64;
    rhs.iter_mut().for_each(|x| *x -= mean);
    let mut work = rhs.clone();
    let seconds_per_poisson = time_per_call(min_seconds, || {
        work.copy_from_slice(&rhs);
        solver.solve_poisson(&mut work);
    });
    let mut wu = rhs.clone();
    let mut wv = vec![0.0; grid.nx * (grid.ny - 1)];
    let seconds_helmholtz = time_per_call(min_seconds, || {
        for (tau, theta) in [(0.5 * dt, 1.0), (dt, 0.5)] {
            wu.copy_from_slice(&rhs);
            solver.solve_helmholtz_u(tau, theta, &mut wu);
            wv.copy_from_slice(&rhs[..grid.nx * (grid.ny - 1)]);
            solver.solve_helmholtz_v(tau, theta, &mut wv);
        }
    });
    FluidBench {
        nx,
        ny,
        seconds_per_step,
        seconds_per_poisson,
        seconds_per_step_solves: 2.0 * seconds_per_poisson + seconds_helmholtz,
    }
}

/// One calibration run: a grid, N points per filament, and the kernel — `sigma` = 0 is the
/// 4-point kernel, > 0 a Gaussian of that width.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CalibrationRun {
    pub nx: usize,
    pub ny: usize,
    pub n: usize,
    pub sigma: f64,
}

const fn run(nx: usize, ny: usize, n: usize, sigma: f64) -> CalibrationRun {
    CalibrationRun { nx, ny, n, sigma }
}

/// The calibration runs of `ibsweep bench --calibrate`: per scheme, the two-filament shear
/// scene (its default physics, L = 0.3) with the 4-point kernel on two grids × two point
/// counts, so that the cell, point and point² terms of [`crate::campaign::cost::StepCost`]
/// are each seen (N = 20 and 60 at 128×32, 26 and 100 at 256×64 — 40 … 200 points, all
/// inside the scene's spacing bounds), and with the Gaussian of the fixed-width defaults
/// (σ = h: 6.25× the 4-point stencil) on both grids, σ = 1/64 at 128×32 as in quick.toml and
/// the scene's σ = 1/128 at 256×64, so that the stencil term is told from the point term.
pub const CALIBRATION_RUNS: [CalibrationRun; 6] = [
    run(128, 32, 20, 0.0),
    run(128, 32, 60, 0.0),
    run(256, 64, 26, 0.0),
    run(256, 64, 100, 0.0),
    run(128, 32, 26, 1.0 / 64.0),
    run(256, 64, 26, 1.0 / 128.0),
];

/// Schemes calibrated, with the dt each is timed at: the scene's own for the implicit ones;
/// the explicit scheme needs a far smaller one to stay finite (its step cost does not
/// depend on dt).
pub const CALIBRATION_SCHEMES: [(&str, f64); 4] = [
    ("explicit", 1e-6),
    ("implicit", 5e-4),
    ("implicit_cn", 5e-4),
    ("stokes", 5e-4),
];

/// Time one calibration run: build the scene, take `warmup` steps untimed, then step for at
/// least `seconds` of wall time (and 10 steps), or with `whole_run` through the scene's
/// whole `t_end` (warm-up included: a case pays its first preconditioner build too), timing
/// the thread's CPU seconds — CPU, not wall, so that a loaded machine (or `nice`) does not
/// inflate the model; a campaign's own contention is what the finished cases' scaling
/// measures. A step that fails ends the timing early; what was timed is kept.
///
/// Why whole runs for the implicit and Stokes schemes: their step cost follows the GMRES
/// iterations, which are highest while the filaments flip and bend early in a run. A 2.5 s
/// window timed only that phase: quick.toml, whose cases are like the calibration's, came
/// out 44 % high (docs/campaigns.md, "How `plan` estimates", for all three campaigns measured).
pub fn calibration_sample(
    scheme: &str,
    dt: f64,
    run: CalibrationRun,
    warmup: usize,
    seconds: f64,
    whole_run: bool,
) -> anyhow::Result<crate::campaign::cost::Sample> {
    let p = calibration_params(scheme, dt, run)?;
    timed_run(CALIBRATION_SCENE, &p, warmup, seconds, whole_run)
}

/// The scene the calibration runs are made of.
pub const CALIBRATION_SCENE: &str = "two_filaments_shear";

/// The parameters of one calibration run of [`CALIBRATION_SCENE`].
pub fn calibration_params(
    scheme: &str,
    dt: f64,
    CalibrationRun { nx, ny, n, sigma }: CalibrationRun,
) -> anyhow::Result<crate::scene::Params> {
    let mut p = crate::scene::scene(CALIBRATION_SCENE)?.defaults;
    let kernel = if sigma > 0.0 {
        // the fixed-width defaults' filter, in kernel widths, and a contact range outside
        // the Gaussian's 5σ reach: the scene's 0.05 at σ = 1/128, quick.toml's 0.08 at 1/64
        vec![
            "kernel=gaussian".into(),
            format!("kernel_sigma={sigma}"),
            "spacing_filter=4".into(),
            format!("contact_range={}", (5.12 * sigma).max(0.05)),
        ]
    } else {
        // the 4-point kernels the cost model's stencil factor is relative to
        vec![
            "kernel=peskin".into(),
            "kernel_sigma=0".into(),
            "spacing_filter=8".into(),
        ]
    };
    p.apply_text(&[
        format!("nx={nx}"),
        format!("ny={ny}"),
        format!("N={n}"),
        "L=0.3".into(),
        format!("scheme={scheme}"),
        format!("dt={dt}"),
    ])?;
    p.apply_text(&kernel)?;
    Ok(p)
}

/// The scenes whose own default case `bench --calibrate` also times, whole, at its default
/// scheme: the GMRES iterations per step follow a scene's physics (a pinned membrane needs
/// fewer than two flipping filaments), which no model of cells and points sees, so each of
/// these gets a factor, its default case's time over the model's (docs/campaigns.md, "How `plan`
/// estimates"). These are the scenes of the default campaigns.
pub const CALIBRATION_SCENES: [&str; 3] =
    ["free_filament_shear", "two_filaments_shear", "membrane"];

/// Time the default case of `scene` over its whole `t_end` (else its first 10 steps), single
/// thread (CPU time).
pub fn scene_sample(scene: &str, whole: bool) -> anyhow::Result<crate::campaign::cost::Sample> {
    let p = crate::scene::scene(scene)?.defaults;
    timed_run(scene, &p, 0, 0.0, whole)
}

/// Each calibrated scene's default case on `workers` threads at once: its wall seconds per
/// step there over its CPU seconds per step alone (`cal`'s scene sample), per scene. That is
/// what a campaign of one case per core sees: shared caches and memory bandwidth, and the
/// time a thread waits for a core.
pub fn concurrency(
    cal: &crate::campaign::cost::Calibration,
    workers: usize,
    whole: bool,
) -> anyhow::Result<crate::campaign::cost::Concurrency> {
    let mut scenes = BTreeMap::new();
    for (scene, alone) in &cal.scenes {
        let walls: Vec<anyhow::Result<f64>> = std::thread::scope(|scope| {
            let runs: Vec<_> = (0..workers)
                .map(|_| {
                    scope.spawn(|| {
                        let start = Instant::now();
                        let s = scene_sample(scene, whole)?;
                        Ok(start.elapsed().as_secs_f64() / s.steps as f64)
                    })
                })
                .collect();
            runs.into_iter()
                .map(|r| {
                    r.join()
                        .unwrap_or_else(|_| anyhow::bail!("{scene}: panicked"))
                })
                .collect()
        });
        let mut sum = 0.0;
        for w in walls {
            sum += w? / alone.sample.seconds_per_step;
        }
        let slowdown = sum / workers as f64;
        anyhow::ensure!(
            slowdown.is_finite() && slowdown > 0.0,
            "concurrency {scene}: slowdown {slowdown} is not a positive number"
        );
        scenes.insert(scene.clone(), slowdown);
    }
    anyhow::ensure!(!scenes.is_empty(), "concurrency: no scene case to time");
    Ok(crate::campaign::cost::Concurrency { workers, scenes })
}

fn timed_run(
    scene: &str,
    p: &crate::scene::Params,
    warmup: usize,
    seconds: f64,
    whole_run: bool,
) -> anyhow::Result<crate::campaign::cost::Sample> {
    let n = p.numerics()?;
    let (t_end, dt) = (p.f64("t_end")?, n.dt);
    let scheme = n.scheme;
    let (nx, ny) = (n.grid.nx, n.grid.ny);
    let stencil = crate::scene::kernel_stencil(p)?;
    let mut sim = crate::scene::build(scene, p)?.sim;
    let points = sim.bodies.iter().map(|b| b.n_points()).sum();
    if !whole_run {
        for _ in 0..warmup {
            sim.step()?;
        }
    }
    let (start, cpu0) = (Instant::now(), crate::accuracy::thread_cpu_seconds());
    let mut steps = 0u64;
    let more = |steps: u64, sim: &crate::stepper::model::Simulation| {
        if whole_run {
            sim.time() < t_end - 0.5 * dt
        } else {
            steps < 10 || start.elapsed().as_secs_f64() < seconds
        }
    };
    while more(steps, &sim) {
        if sim.step().is_err() {
            break;
        }
        steps += 1;
    }
    anyhow::ensure!(
        steps > 0,
        "calibration run {scene} {scheme} {nx}×{ny} ({points} points): no step could be timed"
    );
    Ok(crate::campaign::cost::Sample {
        scheme,
        nx,
        ny,
        points,
        stencil,
        steps,
        seconds_per_step: (crate::accuracy::thread_cpu_seconds() - cpu0) / steps as f64,
    })
}

/// One part of the probe `plan` times on a machine without a calibration of its own: a
/// scheme, its dt, a calibration run and a fixed number of steps (the same work on every
/// machine, so its time over the reference machine's scales the shipped calibration).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbePart {
    pub scheme: &'static str,
    pub dt: f64,
    pub run: CalibrationRun,
    pub steps: u64,
}

/// The probe: the three schemes of the default campaigns on the quick campaign's grid and
/// Gaussian (128×32, σ = 1/64, 52 points), each from the start for a fixed number of steps,
/// about 0.5 s of CPU per repetition on the reference machine (docs/plan_estimates.md).
pub const PROBE: [ProbePart; 3] = [
    ProbePart {
        scheme: "stokes",
        dt: 5e-4,
        run: run(128, 32, 26, 1.0 / 64.0),
        steps: 200,
    },
    ProbePart {
        scheme: "implicit_cn",
        dt: 5e-4,
        run: run(128, 32, 26, 1.0 / 64.0),
        steps: 75,
    },
    ProbePart {
        scheme: "implicit",
        dt: 5e-4,
        run: run(128, 32, 26, 1.0 / 64.0),
        steps: 75,
    },
];

pub use crate::campaign::cost::ProbeTiming;

/// Repetitions of each probe part; the fastest counts. A one-off stall (another process, the
/// host) only ever adds time, so the minimum is the stable figure.
pub const PROBE_REPEATS: u32 = 3;

/// Untimed steps of each part before its repetitions: page faults, FFT plans and caches.
const PROBE_WARMUP_STEPS: u64 = 10;

/// Time [`PROBE`] on this thread: each part warmed up, then run [`PROBE_REPEATS`] times from
/// its start, the fastest repetition's CPU seconds summed over the parts. A part whose step
/// fails is an error: its time would not be the same work as the reference's.
pub fn probe() -> anyhow::Result<ProbeTiming> {
    let start = Instant::now();
    let mut cpu = 0.0;
    for part in PROBE {
        let p = calibration_params(part.scheme, part.dt, part.run)?;
        let build = || crate::scene::build(CALIBRATION_SCENE, &p).map(|b| b.sim);
        let run = |sim: &mut crate::sim::Simulation, steps: u64| -> anyhow::Result<()> {
            for k in 0..steps {
                sim.step()
                    .map_err(|e| anyhow::anyhow!("probe {} step {}: {e}", part.scheme, k + 1))?;
            }
            Ok(())
        };
        run(&mut build()?, PROBE_WARMUP_STEPS)?;
        let mut fastest = f64::INFINITY;
        for _ in 0..PROBE_REPEATS {
            let mut sim = build()?;
            let cpu0 = crate::accuracy::thread_cpu_seconds();
            run(&mut sim, part.steps)?;
            fastest = fastest.min(crate::accuracy::thread_cpu_seconds() - cpu0);
        }
        cpu += fastest;
    }
    anyhow::ensure!(cpu.is_finite() && cpu > 0.0, "probe: no CPU time measured");
    Ok(ProbeTiming {
        cpu_seconds: cpu,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::cost::{Machine, Reference, Work};

    #[test]
    fn the_shipped_reference_covers_every_calibrated_scheme_and_scene_and_scales_exactly() {
        let r = crate::campaign::cost::Reference::shipped().unwrap();
        for (scheme, _) in CALIBRATION_SCHEMES {
            assert!(r.calibration.schemes.contains_key(scheme), "{scheme}");
        }
        // the shipped reference lacks the scene factors (its scene cases did not finish under
        // load; results/speed/plan_accuracy.md): every factor it has must be one of them
        for (scene, f) in &r.calibration.scenes {
            assert!(CALIBRATION_SCENES.contains(&scene.as_str()), "{scene}");
            assert!(f.factor > 0.0, "{scene}");
        }
        // the note says where and when it was measured
        assert!(
            r.note.contains("2026") && r.note.contains("load"),
            "{}",
            r.note
        );
        // a machine whose probe took twice the reference's is modelled twice as slow
        let twice = r.scaled(2.0 * r.probe.cpu_seconds);
        let w = Work {
            scene: "membrane".into(),
            scheme: "implicit".into(),
            cells: 256.0 * 64.0,
            points: 51.0,
            stencil: 25.0,
            steps: 100.0,
        };
        let (one, two) = (
            r.calibration.seconds(&w).unwrap(),
            twice.seconds(&w).unwrap(),
        );
        assert!(
            one > 0.0 && (two - 2.0 * one).abs() < 1e-12 * two,
            "{one} {two}"
        );
        assert_eq!(twice.machine, Machine::this());
        // a reference made for another model, or with no probe time, is refused
        let mut bad = r.clone();
        bad.probe.cpu_seconds = 0.0;
        assert!(Reference::parse(&bad.to_json().unwrap(), "x").is_err());
        let mut bad = r.clone();
        bad.what = "something else".into();
        assert!(Reference::parse(&bad.to_json().unwrap(), "x").is_err());
        assert!(Reference::parse("{", "x").is_err());
    }

    #[test]
    fn every_calibration_run_and_scene_default_builds_in_a_calibrated_scheme() {
        // a run the scene refuses, or a scene whose default scheme is not fitted, would make
        // `bench --calibrate` fail after minutes of timing
        let schemes: Vec<&str> = CALIBRATION_SCHEMES.iter().map(|(s, _)| *s).collect();
        for scene in CALIBRATION_SCENES {
            let p = crate::scene::scene(scene).unwrap().defaults;
            let scheme = p.str("scheme").unwrap();
            assert!(schemes.contains(&scheme), "{scene}: {scheme}");
            crate::scene::build(scene, &p).unwrap_or_else(|e| panic!("{scene}: {e:#}"));
        }
        let mut stencils = Vec::new();
        for (scheme, dt) in CALIBRATION_SCHEMES {
            for run in CALIBRATION_RUNS {
                let p = calibration_params(scheme, dt, run).unwrap();
                crate::scene::build(CALIBRATION_SCENE, &p)
                    .unwrap_or_else(|e| panic!("{scheme} {run:?}: {e:#}"));
                stencils.push(crate::scene::kernel_stencil(&p).unwrap());
            }
        }
        // both stencils are timed, or the point and stencil terms cannot be told apart
        assert!(stencils.contains(&1.0) && stencils.iter().any(|&s| s > 2.0));
    }
}
