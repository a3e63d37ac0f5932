//! Accuracy against cost: run a scene at several settings (grid × dt × scheme × advection)
//! and a refined reference, and measure each setting's error and CPU seconds.
//!
//! The error is the *shape error*: at every sample time, each filament's points at 21
//! equally spaced arc-length fractions are compared with the reference's, and the largest
//! distance over fractions, filaments and samples is divided by the filament's rest length.
//! It is one number that every filament scene has, it is what the thesis's figures show
//! (shapes and trajectories), and orientation, tumbling and deflection errors all show up in
//! it. Positions between steps are interpolated linearly to the sample time, so settings
//! whose dt does not divide the sample interval are compared fairly.
//!
//! CPU seconds are the running thread's own CPU clock, so points run side by side on a
//! loaded machine still compare. The number of Lagrangian points follows the grid (`N − 1`
//! scales with `ny`), keeping `ds/h` as in the scene file; with the Gaussian kernel, whose
//! width is a length, `N` stays as in the scene file, so only the discretisation changes.
//!
//! This file runs settings and measures them; [`report`] is the whole study (settings grid,
//! cached reference, table, chart and Markdown) that `ibsweep accuracy` prints.

pub mod report;

use crate::case::CaseSpec;
use crate::observe::shape::point_at_arc_fraction;
use crate::scene::{Built, Params};
use crate::sim::{Action, Context, End, Run, Schedule, Simulation, from_fn};
use rayon::prelude::*;

/// Arc-length fractions compared between shapes.
pub const FRACTIONS: usize = 21;

/// One setting to run.
/// The shape-error target (fraction of the length) each scene's defaults were chosen to
/// meet, as its scene file states (`scenes/<scene>.toml`, the comment above `nx`): 0.1 %
/// for the membrane, 1 % for the two filaments, 2 % otherwise.
pub fn scene_target(scene: &str) -> f64 {
    crate::scene::registry::entry(scene).map_or(0.02, |e| e.scene.accuracy_target())
}

/// One run setting of an accuracy study.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Setting {
    pub nx: usize,
    pub ny: usize,
    pub dt: f64,
    pub scheme: String,
    pub advection: bool,
    /// Lagrangian points relative to the scene's `ds/h` (with the Gaussian kernel, to the
    /// scene's N): 1 keeps it, 0.5 halves the points.
    pub n_factor: f64,
}

impl Setting {
    /// A setting on `nx×ny` with the scene's `ds/h` (N with the Gaussian) and advection on.
    pub fn new(nx: usize, ny: usize, dt: f64, scheme: &str) -> Self {
        Setting {
            nx,
            ny,
            dt,
            scheme: scheme.into(),
            advection: true,
            n_factor: 1.0,
        }
    }

    pub fn label(&self) -> String {
        format!(
            "{}×{} dt={:e} {}{}{}",
            self.nx,
            self.ny,
            self.dt,
            self.scheme,
            if self.advection { "" } else { " no-advection" },
            if self.n_factor != 1.0 {
                format!(" N×{}", self.n_factor)
            } else {
                String::new()
            }
        )
    }
}

/// What one run produced.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RunResult {
    pub setting: Setting,
    pub n_points: usize,
    /// "done", or the failure ("unstable: …", "config: …").
    pub status: String,
    pub cpu_seconds: f64,
    pub steps: u64,
    /// Per sample time, per filament: points at [`FRACTIONS`] arc-length fractions.
    pub samples: Vec<Vec<Vec<[f64; 2]>>>,
    /// Rest length of each filament.
    pub lengths: Vec<f64>,
    pub max_length_error: f64,
    /// NaN for the explicit scheme (stored as `null` in JSON).
    #[serde(with = "nan_as_null")]
    pub mean_gmres_iterations: f64,
}

/// JSON has no NaN: write it as `null` and read `null` back as NaN.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

impl RunResult {
    pub fn ok(&self) -> bool {
        self.status == "done"
    }
}

/// CPU seconds used by the calling thread so far.
pub fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// `N` for a grid of `ny` rows when the scene has `n_base` points at `ny_base` rows, times
/// `factor` (in segments).
pub fn scaled_points(n_base: i64, ny_base: i64, ny: usize, factor: f64) -> i64 {
    let segs = ((n_base - 1) as f64 * factor * ny as f64 / ny_base as f64).round() as i64;
    segs.max(2) + 1
}

/// Run one setting to `t_end`, sampling shapes at `samples` (increasing times ≤ t_end).
pub fn run_setting(base: &Params, scene: &str, s: &Setting, samples: &[f64]) -> RunResult {
    let (p, applied, n_points) = setting_params(base, s);
    let mut out = RunResult {
        setting: s.clone(),
        n_points,
        status: String::new(),
        cpu_seconds: 0.0,
        steps: 0,
        samples: Vec::new(),
        lengths: Vec::new(),
        max_length_error: 0.0,
        mean_gmres_iterations: f64::NAN,
    };
    let spec = CaseSpec {
        scene: scene.into(),
        params: p,
    };
    match applied.and_then(|_| spec.build()) {
        Ok(mut built) => sample_run(&mut built, samples, &mut out),
        Err(e) => out.status = format!("config: {e}"),
    }
    out
}

/// The scene's parameters with the setting's grid, step, scheme, advection and (scaled)
/// points, whether they all applied, and the number of points.
fn setting_params(
    base: &Params,
    s: &Setting,
) -> (Params, Result<(), crate::error::ConfigError>, usize) {
    let mut p = base.clone();
    let (n_base, ny_base) = (
        p.usize("N").map_or(0, |n| n as i64),
        p.grid().map_or(1, |g| g.ny as i64),
    );
    // A Gaussian kernel's width is physical, and so is its body: its points stay as the
    // scene has them (times the setting's factor); a 4-point line's points follow the grid.
    let gaussian = p.kernel_spec().is_ok_and(|k| k.is_gaussian());
    let ny_of_points = if gaussian { ny_base as usize } else { s.ny };
    let n = (n_base > 0).then(|| scaled_points(n_base, ny_base, ny_of_points, s.n_factor));
    let set = |p: &mut Params| -> Result<(), crate::error::ConfigError> {
        p.set_grid(s.nx, s.ny)?;
        p.set_dt(s.dt)?;
        p.set(crate::scene::key::SCHEME, s.scheme.as_str())?;
        p.set("advection", s.advection)?;
        if let Some(n) = n {
            p.set("N", n)?;
        }
        Ok(())
    };
    let n_points = n.map_or(0, |n| n as usize);
    let applied = set(&mut p);
    (p, applied, n_points)
}

/// Run the built case to the last sample time, sampling the filaments' shapes; fills in
/// `out`'s lengths, samples, status, cost and solver statistics.
fn sample_run(built: &mut Built, samples: &[f64], out: &mut RunResult) {
    let t_end = samples.last().copied().unwrap_or(0.0);
    let filaments: Vec<usize> = (0..built.sim.bodies.len())
        .filter(|&k| built.sim.bodies[k].as_filament().is_some())
        .collect();
    out.lengths = filaments
        .iter()
        .map(|&k| {
            built.sim.bodies[k]
                .as_filament()
                .unwrap()
                .reference_length()
        })
        .collect();
    let mut sampler = ShapeSampler {
        filaments,
        times: samples,
        next: 0,
        prev: (0.0, Vec::new()),
        out: Vec::new(),
    };
    let cpu0 = thread_cpu_seconds();
    sampler.start(&built.sim);
    out.status = "done".into();
    if sampler.next < samples.len() {
        let mut run = Run::until(t_end, built.sim.dt);
        run.add(Schedule::Always, from_fn(ShapeSampler::after_step));
        match run.run(&mut built.sim, &mut sampler) {
            Ok(report) => {
                out.max_length_error = report.max_length_error;
                if let End::Unstable(e) = report.end {
                    out.status = format!("unstable: {e}");
                }
            }
            Err(e) => out.status = format!("error: {e:#}"),
        }
    }
    out.samples = sampler.out;
    out.cpu_seconds = thread_cpu_seconds() - cpu0;
    out.steps = built.sim.steps;
    let st = built.sim.implicit_stats;
    if st.solves > 0 {
        out.mean_gmres_iterations = st.iterations as f64 / st.solves as f64;
    }
}

/// The accuracy run's state: the filaments' shapes at the sample times, each interpolated
/// linearly between the steps on either side.
struct ShapeSampler<'t> {
    filaments: Vec<usize>,
    times: &'t [f64],
    /// The next sample time to fill.
    next: usize,
    /// Time and shapes after the previous step.
    prev: (f64, Vec<Vec<[f64; 2]>>),
    out: Vec<Vec<Vec<[f64; 2]>>>,
}

impl ShapeSampler<'_> {
    fn shapes(&self, sim: &Simulation) -> Vec<Vec<[f64; 2]>> {
        let at = |pts: &[[f64; 2]]| -> Vec<[f64; 2]> {
            (0..FRACTIONS)
                .map(|i| point_at_arc_fraction(pts, i as f64 / (FRACTIONS - 1) as f64))
                .collect()
        };
        self.filaments
            .iter()
            .map(|&k| at(sim.bodies[k].shape()))
            .collect()
    }

    /// The initial shapes, and every sample time they already cover.
    fn start(&mut self, sim: &Simulation) {
        self.prev = (sim.time(), self.shapes(sim));
        while self.next < self.times.len() && self.times[self.next] <= self.prev.0 + 1e-12 {
            self.out.push(self.prev.1.clone());
            self.next += 1;
        }
    }

    fn after_step(sim: &Simulation, s: &mut Self, _: &mut Context) -> anyhow::Result<Action> {
        let now = (sim.time(), s.shapes(sim));
        while s.next < s.times.len() && s.times[s.next] <= now.0 + 1e-12 {
            let w = ((s.times[s.next] - s.prev.0) / (now.0 - s.prev.0)).clamp(0.0, 1.0);
            let mixed = s
                .prev
                .1
                .iter()
                .zip(&now.1)
                .map(|(a, b)| {
                    a.iter()
                        .zip(b)
                        .map(|(p, q)| [p[0] + w * (q[0] - p[0]), p[1] + w * (q[1] - p[1])])
                        .collect()
                })
                .collect();
            s.out.push(mixed);
            s.next += 1;
        }
        s.prev = now;
        // every sample taken: the remaining steps would change nothing
        Ok(if s.next < s.times.len() {
            Action::Continue
        } else {
            Action::Stop(End::Finished)
        })
    }
}

/// Shape error of `run` against `reference` (see the module docs); NaN if either failed.
///
/// x is periodic, so x-differences are taken to the nearest image of the channel length `lx`.
pub fn shape_error(run: &RunResult, reference: &RunResult, lx: f64) -> f64 {
    if !run.ok() || !reference.ok() || run.samples.len() != reference.samples.len() {
        return f64::NAN;
    }
    let mut worst = 0.0f64;
    for (a, b) in run.samples.iter().zip(&reference.samples) {
        for ((fa, fb), len) in a.iter().zip(b).zip(&reference.lengths) {
            for (p, q) in fa.iter().zip(fb) {
                let mut dx = p[0] - q[0];
                dx -= lx * (dx / lx).round();
                let d = dx.hypot(p[1] - q[1]);
                worst = worst.max(d / len);
            }
        }
    }
    worst
}

/// Run every setting (in parallel on `jobs` threads), largest grids first.
pub fn run_all(
    base: &Params,
    scene: &str,
    settings: &[Setting],
    samples: &[f64],
    jobs: usize,
    progress: impl Fn(&RunResult) + Sync,
) -> Vec<RunResult> {
    let mut order: Vec<usize> = (0..settings.len()).collect();
    // Longest first (cells / dt), so the pool does not end on one long run.
    let cost = |s: &Setting| (s.nx * s.ny) as f64 / s.dt;
    order.sort_by(|&a, &b| cost(&settings[b]).total_cmp(&cost(&settings[a])));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .expect("thread pool");
    let mut results: Vec<(usize, RunResult)> = pool.install(|| {
        order
            .par_iter()
            .map(|&i| {
                // each run on its own thread: its cost is that thread's CPU time
                let r =
                    crate::fluid::tasks::serial(|| run_setting(base, scene, &settings[i], samples));
                progress(&r);
                (i, r)
            })
            .collect()
    });
    results.sort_by_key(|(i, _)| *i);
    results.into_iter().map(|(_, r)| r).collect()
}

/// Indices of the Pareto front: finite points no other finite point beats in both cost
/// and error.
pub fn pareto_front(cost: &[f64], error: &[f64]) -> Vec<usize> {
    let ok = |i: usize| cost[i].is_finite() && error[i].is_finite();
    (0..cost.len())
        .filter(|&i| ok(i))
        .filter(|&i| {
            !(0..cost.len()).any(|j| {
                j != i
                    && ok(j)
                    && cost[j] <= cost[i]
                    && error[j] <= error[i]
                    && (cost[j] < cost[i] || error[j] < error[i])
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let cost = [1.0, 2.0, 3.0, 2.5, f64::NAN];
        let err = [0.5, 0.1, 0.05, 0.2, 0.0];
        // (2.5, 0.2) is beaten by (2, 0.1); NaN cost is ignored.
        assert_eq!(pareto_front(&cost, &err), vec![0, 1, 2]);
    }

    #[test]
    fn scaled_points_keep_the_spacing_ratio() {
        assert_eq!(scaled_points(100, 128, 128, 1.0), 100);
        assert_eq!(scaled_points(100, 128, 64, 1.0), 51);
        assert_eq!(scaled_points(200, 128, 32, 1.0), 51);
        assert_eq!(scaled_points(100, 128, 256, 1.0), 199);
        assert_eq!(scaled_points(100, 128, 128, 0.5), 51);
    }

    /// The same setting run twice has zero shape error against itself, and a coarser dt
    /// of the explicit scheme a small but non-zero one.
    #[test]
    fn shape_error_is_zero_against_itself_and_small_for_a_nearby_setting() {
        let mut p = crate::scene::scene("tethered_filament").unwrap().defaults;
        // N = 49 at 64 rows scales to N = 13 at 16.
        p.apply_text(&["t_end=0.02".into(), "N=49".into(), "ny=64".into()])
            .unwrap();
        let s = Setting::new(64, 16, 2e-4, "implicit");
        let samples = [0.0, 0.01, 0.02];
        let a = run_setting(&p, "tethered_filament", &s, &samples);
        assert!(a.ok(), "{}", a.status);
        assert_eq!(a.samples.len(), 3);
        assert_eq!(a.n_points, 13);
        assert_eq!(shape_error(&a, &a, 4.0), 0.0);
        let b = run_setting(
            &p,
            "tethered_filament",
            &Setting {
                dt: 1e-4,
                ..s.clone()
            },
            &samples,
        );
        let e = shape_error(&b, &a, 4.0);
        assert!(e > 0.0 && e < 0.01, "shape error {e}");
    }

    /// With the Gaussian kernel the body is physical: a finer setting keeps the scene's N
    /// (times the factor), where a 4-point line's N follows ny.
    #[test]
    fn a_gaussian_body_keeps_its_points_on_every_setting() {
        let mut p = crate::scene::scene("tethered_filament").unwrap().defaults;
        p.apply_text(&[
            "t_end=0.001".into(),
            "N=49".into(),
            "ny=64".into(),
            "kernel=gaussian".into(),
            "kernel_sigma=0.02".into(),
        ])
        .unwrap();
        let fine = Setting::new(256, 128, 1e-4, "implicit");
        let a = run_setting(&p, "tethered_filament", &fine, &[0.0, 0.001]);
        assert!(a.ok(), "{}", a.status);
        assert_eq!(a.n_points, 49, "{}", a.status);
        let half = Setting {
            n_factor: 0.5,
            ..fine.clone()
        };
        assert_eq!(
            run_setting(&p, "tethered_filament", &half, &[0.0]).n_points,
            25
        );
        p.apply_text(&["kernel=peskin".into(), "kernel_sigma=0".into()])
            .unwrap();
        assert_eq!(
            run_setting(&p, "tethered_filament", &fine, &[0.0]).n_points,
            97
        );
    }
}
