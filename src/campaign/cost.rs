//! The cost model of a case and its per-machine calibration (`ibsweep bench --calibrate`):
//! * a case's [`Work`]: its scheme, grid cells, Lagrangian points and steps;
//! * [`StepCost`]: seconds per step = a·cells + b·points + s·points·stencil + c·points², one
//!   set per scheme — `a` is the fluid solves (one per stage explicitly, one per GMRES
//!   iteration implicitly), `b` what a point costs whatever its kernel (elastic forces,
//!   GMRES vector work), `s` spreading and interpolation, which grow with the kernel's
//!   stencil (relative to the 4-point kernels' 4×4 nodes; a Gaussian with σ = h touches
//!   6.25× as many), `c` the dense preconditioner's solves (its (2P)² back-substitution each
//!   iteration, its builds amortised). The calibration times both kernels, so `b` and `s`
//!   are told apart;
//! * [`fit`]: non-negative least squares of the coefficients on timed samples, in relative
//!   error (a 0.3 ms and a 20 ms step count alike);
//! * [`SceneFactor`]: a scene's default case timed whole, over what the model predicts for
//!   it — the GMRES iterations per step follow the physics (a pinned membrane needs fewer
//!   than two flipping filaments), so the model of cells and points is scaled per scene, in
//!   that scene's default scheme only;
//! * [`Calibration`]: the fitted model of one machine, cached as JSON and refused (with a
//!   message, never a crash) when corrupt, made for another cost model, or on another
//!   machine or ibsweep version.

use crate::case::CaseSpec;
use anyhow::{Context, bail};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What one case costs, in the model's terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Work {
    /// The scene, for the calibration's per-scene factor.
    pub scene: String,
    pub scheme: String,
    pub cells: f64,
    /// Lagrangian points of all bodies (satellites of thick filaments and wall points too).
    pub points: f64,
    /// Nodes each point's kernel touches, relative to the 4-point kernels' 16.
    pub stencil: f64,
    pub steps: f64,
}

impl Work {
    /// Cells × steps, the old single-number cost (and what a given rate divides).
    pub fn cell_steps(&self) -> f64 {
        self.cells * self.steps
    }
}

/// The work of a case. Points are counted by constructing the scene's bodies (without the
/// fluid): that is what the stepper moves, whatever the scene makes of N, wall points or
/// thickness, and it costs microseconds. A case whose bodies cannot be made (it would fail
/// at once) counts 0 points.
pub fn work_of(spec: &CaseSpec) -> Work {
    let p = &spec.params;
    let cells = p.grid().map_or(0, |g| g.cells()) as f64;
    let points = crate::scene::body_points(&spec.scene, p).unwrap_or(0) as f64;
    Work {
        scene: spec.scene.clone(),
        scheme: p.str(crate::scene::key::SCHEME).unwrap_or("").to_string(),
        cells,
        points,
        stencil: crate::scene::kernel_stencil(p).unwrap_or(1.0),
        steps: spec.total_steps().unwrap_or(0) as f64,
    }
}

/// Seconds per step of one scheme: `a·cells + b·points + s·points·stencil + c·points²`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepCost {
    pub a: f64,
    pub b: f64,
    pub s: f64,
    pub c: f64,
}

impl StepCost {
    pub fn seconds_per_step(&self, cells: f64, points: f64, stencil: f64) -> f64 {
        self.a * cells + self.b * points + self.s * points * stencil + self.c * points * points
    }

    fn from_vec(x: &[f64]) -> StepCost {
        StepCost {
            a: x[0],
            b: x[1],
            s: x[2],
            c: x[3],
        }
    }

    fn coefficients(&self) -> [f64; 4] {
        [self.a, self.b, self.s, self.c]
    }
}

/// One timed run of the benchmark.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub scheme: String,
    pub nx: usize,
    pub ny: usize,
    pub points: usize,
    /// The run's kernel stencil relative to the 4-point kernels' 16 nodes ([`Work::stencil`]).
    pub stencil: f64,
    pub steps: u64,
    pub seconds_per_step: f64,
}

impl Sample {
    fn features(&self) -> [f64; 4] {
        let (n, p) = ((self.nx * self.ny) as f64, self.points as f64);
        [n, p, p * self.stencil, p * p]
    }

    /// Seconds per step `m` predicts for this run.
    pub fn modelled(&self, m: &StepCost) -> f64 {
        m.seconds_per_step((self.nx * self.ny) as f64, self.points as f64, self.stencil)
    }

    /// What `m` predicts for this run, relative to what it took, minus one.
    pub fn misfit(&self, m: &StepCost) -> f64 {
        self.modelled(m) / self.seconds_per_step - 1.0
    }
}

/// Fit `a, b, s, c ≥ 0` to samples of one scheme, minimising the relative residuals. The
/// non-negativity is exact: every subset of the four terms is solved by least squares and
/// the best one with no negative coefficient kept (15 subsets), so a term the samples
/// cannot see is 0 rather than a negative cost that would cancel another. Where two terms
/// are indistinguishable (`b` and `s` when every sample has the 4-point stencil) the
/// subset with fewer terms, tried first, is kept.
pub fn fit(samples: &[Sample]) -> anyhow::Result<StepCost> {
    let rows: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.seconds_per_step.is_finite() && s.seconds_per_step > 0.0)
        .collect();
    if rows.is_empty() {
        bail!("no timed sample to fit a cost model to");
    }
    let mut best: Option<(f64, [f64; 4])> = None;
    // fewer terms first, so a tie keeps the smaller model
    let mut masks: Vec<u8> = (1u8..16).collect();
    masks.sort_by_key(|m| (m.count_ones(), *m));
    for mask in masks {
        let cols: Vec<usize> = (0..4).filter(|k| mask & (1 << k) != 0).collect();
        if cols.len() > rows.len() {
            continue;
        }
        // row r: features / t_r · x ≈ 1 (relative error), columns scaled to unit norm
        let mut m = DMatrix::<f64>::zeros(rows.len(), cols.len());
        for (r, s) in rows.iter().enumerate() {
            let f = s.features();
            for (j, &k) in cols.iter().enumerate() {
                m[(r, j)] = f[k] / s.seconds_per_step;
            }
        }
        let norms: Vec<f64> = (0..cols.len()).map(|j| m.column(j).norm()).collect();
        if norms.contains(&0.0) {
            continue;
        }
        for (j, n) in norms.iter().enumerate() {
            m.column_mut(j).scale_mut(1.0 / n);
        }
        let ones = DVector::<f64>::from_element(rows.len(), 1.0);
        let Ok(y) = m.clone().svd(true, true).solve(&ones, 1e-12) else {
            continue;
        };
        let mut x = [0.0; 4];
        for (j, &k) in cols.iter().enumerate() {
            x[k] = y[j] / norms[j];
        }
        if x.iter().any(|&v| v < 0.0 || !v.is_finite()) {
            continue;
        }
        let residual = (&m * &y - &ones).norm_squared();
        // strictly better by more than rounding (an exact fit's residual is ~1e-30), so a
        // tie keeps the smaller model tried first
        if best.is_none_or(|(r, _)| residual < r - 1e-12 * (1.0 + r)) {
            best = Some((residual, x));
        }
    }
    best.map(|(_, x)| StepCost::from_vec(&x))
        .context("no non-negative cost model fits the samples")
}

/// Which machine and build a calibration belongs to.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Machine {
    pub host: String,
    pub cpu: String,
    pub ibsweep_version: String,
}

impl Machine {
    /// This machine and this binary.
    pub fn this() -> Machine {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|t| {
                t.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split_once(':'))
                    .map(|(_, v)| v.trim().to_string())
            })
            .unwrap_or_else(|| std::env::consts::ARCH.to_string());
        Machine {
            host: crate::provenance::host(),
            cpu,
            ibsweep_version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }
}

/// What the cache file says it is (its first field); a file that says otherwise was made for
/// another cost model and is refused.
pub const WHAT: &str = "ibsweep cost-model calibration: seconds per step = a·cells + b·points + \
                        s·points·stencil + c·points² per scheme, times a factor per scene in its \
                        default scheme, fitted by `ibsweep bench --calibrate` on the machine below \
                        (single thread, CPU time)";

/// A machine's fitted cost model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    pub what: String,
    pub machine: Machine,
    pub created_unix: f64,
    pub schemes: BTreeMap<String, StepCost>,
    pub samples: Vec<Sample>,
    /// Per scene: its default case's measured time over the model's.
    pub scenes: BTreeMap<String, SceneFactor>,
    /// How much slower a case runs when every core runs one (absent in older files: none).
    #[serde(default)]
    pub concurrency: Option<Concurrency>,
}

/// A campaign runs one case per core, and cases sharing the caches and memory bandwidth each
/// run slower than one alone: each scene's default case timed on `workers` threads at once
/// (wall seconds per step) over alone (CPU seconds per step).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Concurrency {
    pub workers: usize,
    /// Per scene: seconds per step with `workers` cases at once over one case alone.
    pub scenes: BTreeMap<String, f64>,
}

impl Concurrency {
    /// The factor for `jobs` cases of `scene` at once: 1 alone, the scene's measured slowdown
    /// (the mean over scenes for one not timed) from `workers` on, linear between.
    pub fn factor(&self, scene: &str, jobs: usize) -> f64 {
        if jobs <= 1 || self.workers <= 1 || self.scenes.is_empty() {
            return 1.0;
        }
        let mean = self.scenes.values().sum::<f64>() / self.scenes.len() as f64;
        let slowdown = self.scenes.get(scene).copied().unwrap_or(mean);
        let f = ((jobs - 1) as f64 / (self.workers - 1) as f64).min(1.0);
        1.0 + f * (slowdown - 1.0)
    }
}

/// How much a scene's default case took against the model, in its scheme.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneFactor {
    pub factor: f64,
    pub sample: Sample,
}

impl Calibration {
    /// Fit every scheme the samples time, on this machine.
    pub fn fit(samples: Vec<Sample>) -> anyhow::Result<Calibration> {
        let mut schemes = BTreeMap::new();
        let names: std::collections::BTreeSet<&str> =
            samples.iter().map(|s| s.scheme.as_str()).collect();
        for name in names {
            let mine: Vec<Sample> = samples
                .iter()
                .filter(|s| s.scheme == name)
                .cloned()
                .collect();
            schemes.insert(
                name.to_string(),
                fit(&mine).with_context(|| format!("scheme {name}"))?,
            );
        }
        Ok(Calibration {
            what: WHAT.into(),
            machine: Machine::this(),
            created_unix: crate::provenance::unix_now(),
            schemes,
            samples,
            scenes: BTreeMap::new(),
            concurrency: None,
        })
    }

    /// Record the timed default case of `scene`: its factor is the sample's time over the
    /// fitted model's for the sample's scheme (which must have been fitted).
    pub fn add_scene(&mut self, scene: &str, sample: Sample) -> anyhow::Result<f64> {
        let m = self.schemes.get(&sample.scheme).with_context(|| {
            format!("scene {scene}: scheme {} was not calibrated", sample.scheme)
        })?;
        let model = sample.modelled(m);
        let factor = sample.seconds_per_step / model;
        anyhow::ensure!(
            factor.is_finite() && factor > 0.0,
            "scene {scene}: the model gives {model} s per step against {} s timed; no factor can \
                be formed",
            sample.seconds_per_step
        );
        self.scenes
            .insert(scene.to_string(), SceneFactor { factor, sample });
        Ok(factor)
    }

    /// Seconds of `work` by this model, if it knows the scheme: the cells-and-points model,
    /// times the scene's factor when the work is in the scheme that factor was timed in.
    pub fn seconds(&self, work: &Work) -> Option<f64> {
        let m = self.schemes.get(&work.scheme)?;
        let factor = self
            .scenes
            .get(&work.scene)
            .filter(|f| f.sample.scheme == work.scheme)
            .map_or(1.0, |f| f.factor);
        Some(factor * work.steps * m.seconds_per_step(work.cells, work.points, work.stencil))
    }

    /// Where the cache lives: `$IBSWEEP_CALIBRATION` if set, else
    /// `$XDG_CACHE_HOME/ibsweep/calibration.json`, else `~/.cache/ibsweep/calibration.json`.
    pub fn default_path() -> Option<PathBuf> {
        let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
        if let Some(p) = var("IBSWEEP_CALIBRATION") {
            return Some(PathBuf::from(p));
        }
        let base = var("XDG_CACHE_HOME")
            .map(PathBuf::from)
            .or_else(|| var("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
        Some(base.join("ibsweep").join("calibration.json"))
    }

    /// Write to `path` (atomically: a crash leaves the old file or the new one).
    pub fn save(&self, path: &Path) -> anyhow::Result<()> {
        let text = serde_json::to_string_pretty(self)?;
        crate::output::atomic_write_bytes(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))
    }

    /// The calibration at `path` if it is this machine's: `Ok(None)` if there is none, an
    /// error saying why if it cannot be used (unreadable, corrupt, made for another form of
    /// the cost model, another machine or version, a non-finite or negative coefficient).
    pub fn load(path: &Path, machine: &Machine) -> anyhow::Result<Option<Calibration>> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => bail!("calibration {}: cannot read it: {e}", path.display()),
        };
        let not_one = || {
            format!(
                "calibration {} is not a calibration file (rerun `ibsweep bench --calibrate`)",
                path.display()
            )
        };
        // what the file says it is comes first: one made for an earlier form of the model
        // would not parse as this one, and deserves to be told so
        let value: serde_json::Value = serde_json::from_str(&text).with_context(not_one)?;
        match value.get("what").and_then(|w| w.as_str()) {
            Some(w) if w == WHAT => {}
            Some(w) if w.starts_with("ibsweep cost-model calibration") => bail!(
                "calibration {} was made for another cost model ({w:?}); rerun `ibsweep bench \
                    --calibrate`",
                path.display()
            ),
            _ => return Err(anyhow::anyhow!(not_one())),
        }
        let c: Calibration = serde_json::from_value(value).with_context(not_one)?;
        if &c.machine != machine {
            bail!(
                "calibration {} was made on {} ({}, ibsweep {}), not this machine {} ({}, \
                    ibsweep {}); rerun `ibsweep bench --calibrate`",
                path.display(),
                c.machine.host,
                c.machine.cpu,
                c.machine.ibsweep_version,
                machine.host,
                machine.cpu,
                machine.ibsweep_version
            );
        }
        c.check_values(&path.display().to_string())?;
        Ok(Some(c))
    }

    /// Refuse a negative or non-finite coefficient or scene factor (`origin` names the file).
    fn check_values(&self, origin: &str) -> anyhow::Result<()> {
        for (name, m) in &self.schemes {
            if !m.coefficients().iter().all(|v| v.is_finite() && *v >= 0.0) {
                bail!(
                    "calibration {origin}: scheme {name} has a negative or non-finite \
                     coefficient; rerun `ibsweep bench --calibrate`"
                );
            }
        }
        for (name, f) in &self.scenes {
            if !(f.factor.is_finite() && f.factor > 0.0) {
                bail!(
                    "calibration {origin}: scene {name} has a non-positive or non-finite \
                     factor; rerun `ibsweep bench --calibrate`"
                );
            }
        }
        Ok(())
    }

    /// This model with every coefficient times `ratio` (the scene factors, relative to the
    /// model, stay): the same machine `ratio` times slower.
    pub fn scaled(&self, ratio: f64) -> Calibration {
        let mut c = self.clone();
        for m in c.schemes.values_mut() {
            *m = StepCost::from_vec(&m.coefficients().map(|v| v * ratio));
        }
        c
    }

    /// This machine's cached calibration, or `None` with the reason on stderr when the cache
    /// cannot be used (it is then ignored: the estimate falls back to the assumed rate).
    pub fn cached() -> Option<Calibration> {
        let path = Self::default_path()?;
        match Self::load(&path, &Machine::this()) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("warning: {e:#}; ignoring it");
                None
            }
        }
    }
}

/// What the shipped reference file says it is (its first field).
pub const REFERENCE_WHAT: &str = concat!(
    "ibsweep reference calibration: a calibration made by `ibsweep bench --calibrate ",
    "--write-reference` on the machine below, with the CPU seconds of `plan`'s probe there; ",
    "on a machine without its own calibration, `plan` scales it by the probe's time there ",
    "over this one"
);

/// The reference calibration in the repository, compiled in.
const REFERENCE_JSON: &str = include_str!("../../assets/reference_calibration.json");

/// What the probe took here: the thread's CPU seconds (what the calibration times) and the
/// wall seconds (which a loaded machine stretches).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProbeTiming {
    pub cpu_seconds: f64,
    pub wall_seconds: f64,
}

/// A calibration of a stated machine, shipped with ibsweep, and what the probe took there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    pub what: String,
    /// Where, when and under what load it was measured, for people.
    pub note: String,
    /// The probe ([`crate::bench::PROBE`]) on that machine, single thread.
    pub probe: ProbeTiming,
    pub calibration: Calibration,
}

impl Reference {
    /// The reference compiled into this binary (assets/reference_calibration.json), or the
    /// file `$IBSWEEP_REFERENCE_CALIBRATION` names (a site's own reference machine).
    pub fn shipped() -> anyhow::Result<Reference> {
        match std::env::var_os("IBSWEEP_REFERENCE_CALIBRATION").filter(|v| !v.is_empty()) {
            Some(path) => {
                let path = PathBuf::from(path);
                let text = std::fs::read_to_string(&path).with_context(|| {
                    format!("reading $IBSWEEP_REFERENCE_CALIBRATION {}", path.display())
                })?;
                Self::parse(&text, &path.display().to_string())
            }
            None => Self::parse(REFERENCE_JSON, "assets/reference_calibration.json"),
        }
    }

    /// A reference from its JSON text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> anyhow::Result<Reference> {
        let r: Reference = serde_json::from_str(text)
            .with_context(|| format!("reference calibration {origin} does not parse"))?;
        anyhow::ensure!(
            r.what == REFERENCE_WHAT && r.calibration.what == WHAT,
            "reference calibration {origin} was made for another cost model"
        );
        anyhow::ensure!(
            r.probe.cpu_seconds.is_finite() && r.probe.cpu_seconds > 0.0,
            "reference calibration {origin}: its probe time is not a positive number"
        );
        r.calibration.check_values(origin)?;
        Ok(r)
    }

    /// The reference for a machine whose probe took `probe_cpu_seconds`: every coefficient
    /// times that over the reference machine's probe.
    pub fn scaled(&self, probe_cpu_seconds: f64) -> Calibration {
        let mut c = self
            .calibration
            .scaled(probe_cpu_seconds / self.probe.cpu_seconds);
        c.machine = Machine::this();
        c
    }

    /// The file's text.
    pub fn to_json(&self) -> anyhow::Result<String> {
        Ok(serde_json::to_string_pretty(self)? + "\n")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(
        scheme: &str,
        (nx, ny, points, stencil): (usize, usize, usize, f64),
        m: &StepCost,
    ) -> Sample {
        Sample {
            scheme: scheme.into(),
            nx,
            ny,
            points,
            stencil,
            steps: 100,
            seconds_per_step: m.seconds_per_step((nx * ny) as f64, points as f64, stencil),
        }
    }

    /// Two grids × three point counts with the 4-point stencil, and two Gaussian runs.
    fn grid_of_samples(m: &StepCost) -> Vec<Sample> {
        let mut v = Vec::new();
        for (nx, ny) in [(128, 32), (256, 64)] {
            for p in [40, 120, 200] {
                v.push(sample("implicit", (nx, ny, p, 1.0), m));
            }
            v.push(sample("implicit", (nx, ny, 52, 6.25), m));
        }
        v
    }

    #[test]
    fn the_fit_recovers_known_coefficients_from_synthetic_timings() {
        let truth = StepCost {
            a: 8e-8,
            b: 2e-6,
            s: 6e-6,
            c: 4e-9,
        };
        let got = fit(&grid_of_samples(&truth)).unwrap();
        for (g, t) in got.coefficients().iter().zip(truth.coefficients()) {
            assert!((g - t).abs() <= 1e-6 * t, "{got:?} against {truth:?}");
        }
        // with 5 % noise the fitted model still predicts every sample within 10 %
        let mut noisy = grid_of_samples(&truth);
        for (k, s) in noisy.iter_mut().enumerate() {
            s.seconds_per_step *= if k % 2 == 0 { 1.05 } else { 0.95 };
        }
        let m = fit(&noisy).unwrap();
        for s in &grid_of_samples(&truth) {
            assert!(s.misfit(&m).abs() < 0.1, "{m:?}");
        }
    }

    #[test]
    fn the_stencil_term_is_told_from_the_point_term_only_by_a_wider_kernel() {
        // all the point cost is the kernel's: the Gaussian samples must put it in s, not b
        let truth = StepCost {
            a: 1e-7,
            b: 0.0,
            s: 5e-6,
            c: 0.0,
        };
        let m = fit(&grid_of_samples(&truth)).unwrap();
        assert!(
            m.b < 1e-3 * truth.s && (m.s / truth.s - 1.0).abs() < 1e-6,
            "{m:?}"
        );
        // and none of it: a Gaussian costs what a 4-point run of as many points does
        let flat = StepCost {
            a: 1e-7,
            b: 5e-6,
            s: 0.0,
            c: 0.0,
        };
        let m = fit(&grid_of_samples(&flat)).unwrap();
        assert!(
            m.s < 1e-3 * flat.b && (m.b / flat.b - 1.0).abs() < 1e-6,
            "{m:?}"
        );
        // with only 4-point samples the two cannot be told apart: the smaller model is kept
        let four: Vec<Sample> = grid_of_samples(&truth)
            .into_iter()
            .filter(|x| x.stencil == 1.0)
            .collect();
        let m = fit(&four).unwrap();
        assert!(m.b == 0.0 || m.s == 0.0, "{m:?}");
    }

    #[test]
    fn a_term_the_timings_do_not_need_is_zero_not_negative() {
        // no point cost at all: an unconstrained fit would be free to make b, s or c negative
        let truth = StepCost {
            a: 1e-7,
            b: 0.0,
            s: 0.0,
            c: 0.0,
        };
        let mut s = grid_of_samples(&truth);
        s[0].seconds_per_step *= 1.1;
        let m = fit(&s).unwrap();
        assert!(
            m.coefficients().iter().all(|&v| v >= 0.0) && m.a > 0.0,
            "{m:?}"
        );
        assert!(fit(&[]).is_err());
    }

    fn calibration() -> Calibration {
        let truth = StepCost {
            a: 8e-8,
            b: 2e-6,
            s: 6e-6,
            c: 4e-9,
        };
        Calibration::fit(grid_of_samples(&truth)).unwrap()
    }

    #[test]
    fn a_scene_factor_scales_only_that_scene_in_its_own_scheme() {
        let mut c = calibration();
        let m = c.schemes["implicit"];
        // the membrane's default case took half what the model says
        let mut timed = sample("implicit", (256, 64, 51, 25.0), &m);
        timed.seconds_per_step *= 0.5;
        let f = c.add_scene("membrane", timed.clone()).unwrap();
        assert!((f - 0.5).abs() < 1e-12, "{f}");
        let work = |scene: &str, scheme: &str| Work {
            scene: scene.into(),
            scheme: scheme.into(),
            cells: 256.0 * 64.0,
            points: 51.0,
            stencil: 25.0,
            steps: 100.0,
        };
        let plain = 100.0 * m.seconds_per_step(256.0 * 64.0, 51.0, 25.0);
        let got = c.seconds(&work("membrane", "implicit")).unwrap();
        assert!(
            (got - 0.5 * plain).abs() < 1e-12 * plain,
            "{got} vs {plain}"
        );
        // another scene, or the membrane in a scheme its factor was not timed in: unscaled
        assert_eq!(
            c.seconds(&work("two_filaments_shear", "implicit")),
            Some(plain)
        );
        c.schemes.insert("stokes".into(), m);
        assert_eq!(c.seconds(&work("membrane", "stokes")), Some(plain));
        // a scheme that was not fitted cannot give a factor
        timed.scheme = "explicit".into();
        assert!(c.add_scene("membrane", timed).is_err());
    }

    #[test]
    fn the_cache_round_trips_and_refuses_corrupt_or_foreign_files() {
        let dir = std::env::temp_dir().join(format!("ibsweep-cal-{}", std::process::id()));
        let path = dir.join("sub").join("calibration.json");
        let me = Machine::this();
        assert!(Calibration::load(&path, &me).unwrap().is_none());
        let c = calibration();
        c.save(&path).unwrap();
        assert_eq!(Calibration::load(&path, &me).unwrap(), Some(c.clone()));
        // the file says what it is
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("bench --calibrate"), "{text}");

        std::fs::write(&path, &text[..text.len() / 2]).unwrap();
        let e = format!("{:#}", Calibration::load(&path, &me).unwrap_err());
        assert!(e.contains("not a calibration file"), "{e}");

        let mut other = c.clone();
        other.machine.host = "elsewhere".into();
        other.save(&path).unwrap();
        let e = format!("{:#}", Calibration::load(&path, &me).unwrap_err());
        assert!(
            e.contains("elsewhere") && e.contains("not this machine"),
            "{e}"
        );

        // a cache of the earlier three-term model, as `bench --calibrate` wrote it
        let old = serde_json::json!({
            "what": "ibsweep cost-model calibration: seconds per step = a·cells + b·points + \
                     c·points² per scheme, fitted by `ibsweep bench --calibrate` on the machine \
                     below (single thread, CPU time)",
            "machine": me,
            "created_unix": 0.0,
            "schemes": {"implicit": {"a": 1e-7, "b": 0.0, "c": 4e-8}},
            "samples": [{
                "scheme": "implicit", "nx": 128, "ny": 32, "points": 40, "steps": 10,
                "seconds_per_step": 1e-3
            }],
        });
        std::fs::write(&path, old.to_string()).unwrap();
        let e = format!("{:#}", Calibration::load(&path, &me).unwrap_err());
        assert!(e.contains("another cost model"), "{e}");
        // a JSON file that is not a calibration at all
        std::fs::write(&path, r#"{"what": "something else"}"#).unwrap();
        let e = format!("{:#}", Calibration::load(&path, &me).unwrap_err());
        assert!(e.contains("not a calibration file"), "{e}");

        let mut bad = c.clone();
        bad.schemes.get_mut("implicit").unwrap().s = -1.0;
        bad.save(&path).unwrap();
        let e = format!("{:#}", Calibration::load(&path, &me).unwrap_err());
        assert!(e.contains("negative"), "{e}");

        let mut bad = c.clone();
        let s = bad.samples[0].clone();
        bad.add_scene("membrane", s).unwrap();
        bad.scenes.get_mut("membrane").unwrap().factor = -1.0;
        bad.save(&path).unwrap();
        let e = format!("{:#}", Calibration::load(&path, &me).unwrap_err());
        assert!(e.contains("scene membrane"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn work_counts_the_points_the_scene_builds() {
        let mut p = crate::scene::scene("two_filaments_shear").unwrap().defaults;
        p.apply_text(&[
            "N=30".into(),
            "t_end=0.01".into(),
            "dt=0.001".into(),
            "scheme=implicit".into(),
        ])
        .unwrap();
        let w = work_of(&CaseSpec {
            scene: "two_filaments_shear".into(),
            params: p,
        });
        assert_eq!((w.points, w.steps), (60.0, 10.0));
        // the scene's Gaussian, σ = h: (2·5σ/h)² = 100 nodes per point against 16
        assert!((w.stencil - 6.25).abs() < 1e-12, "{}", w.stencil);
        let c = calibration();
        let s = c.seconds(&w).unwrap();
        let m = c.schemes["implicit"];
        assert!((s - 10.0 * m.seconds_per_step(w.cells, 60.0, 6.25)).abs() < 1e-12);
        assert!(s > 10.0 * m.seconds_per_step(w.cells, 60.0, 1.0));
        // a 4-point line's stencil is the calibration's own
        let mut q = crate::scene::scene("two_filaments_shear").unwrap().defaults;
        q.apply_text(&["kernel=peskin".into(), "kernel_sigma=0".into()])
            .unwrap();
        let w4 = work_of(&CaseSpec {
            scene: "two_filaments_shear".into(),
            params: q,
        });
        assert_eq!(w4.stencil, 1.0);
    }
}
