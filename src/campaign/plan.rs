//! What a campaign will do and what it costs, one definition each for `run`, `plan`,
//! `status` and `slurm`:
//! * the shard map: cases sorted by id, case k belongs to shard `k % N`;
//! * the cost of a case: its [`Work`] (scene, scheme, cells, points, kernel stencil, steps
//!   by the case runner's rule), and cells × steps for the old single-number cost;
//! * the seconds of a case ([`Rate`]): at a given cell·steps/s; else the cost model — the
//!   machine's calibration ([`super::cost`]) per scheme and its factor per scene, or
//!   [`ASSUMED_RATE`] without one — scaled per scheme by what the campaign's finished cases
//!   measured against it;
//! * the wall time of a set of cases on some workers, longest first
//!   ([`super::progress::makespan`]).
//!
//! [`Plan`] is what `ibsweep plan` shows: every case with its state and cost, and the
//! estimate of the rest.

use super::cost::{Calibration, Work, work_of};
use super::progress::makespan;
use super::store::{self, case_dir};
use super::sweep::Sweep;
use crate::case::CaseSpec;
use std::collections::BTreeMap;
use std::path::Path;

/// Throughput assumed when nothing has been measured or calibrated (explicit step, 512×128,
/// one core; the implicit schemes are 2–6× slower per cell·step, hence `bench --calibrate`).
pub const ASSUMED_RATE: f64 = 1.2e7;

/// Shard of the case at position `index` among the campaign's cases sorted by id.
pub fn shard_of(index: usize, shards: usize) -> usize {
    index % shards
}

/// The items of `sorted` (cases in id order) that belong to `shard` = (i, n); all if `None`.
pub fn in_shard<T>(sorted: impl IntoIterator<Item = T>, shard: Option<(usize, usize)>) -> Vec<T> {
    sorted
        .into_iter()
        .enumerate()
        .filter(|(k, _)| shard.is_none_or(|(i, n)| shard_of(*k, n) == i))
        .map(|(_, c)| c)
        .collect()
}

/// The cases that belong to `shard`, with their ids, sorted by id.
pub fn shard_cases(cases: Vec<CaseSpec>, shard: Option<(usize, usize)>) -> Vec<(String, CaseSpec)> {
    let mut with_ids: Vec<(String, CaseSpec)> = cases.into_iter().map(|c| (c.id(), c)).collect();
    with_ids.sort_by(|a, b| a.0.cmp(&b.0));
    in_shard(with_ids, shard)
}

/// Cost of a case in cell·steps: nx·ny × its steps to `t_end` (0 if they cannot be read).
pub fn cell_steps(spec: &CaseSpec) -> f64 {
    let p = &spec.params;
    let cells = p.grid().map_or(0, |g| g.cells());
    cells as f64 * spec.total_steps().unwrap_or(0) as f64
}

/// A case from its parameters as JSON (`case.json`, or the manifest's), at `dt` when a
/// retry runs it at its own; `None` if they are not a case's parameters.
pub fn json_case(scene: &str, params: &serde_json::Value, dt: Option<f64>) -> Option<CaseSpec> {
    let mut p: crate::scene::Params = serde_json::from_value(params.clone()).ok()?;
    if let Some(dt) = dt {
        p.set_dt(dt).ok()?;
    }
    Some(CaseSpec {
        scene: scene.to_string(),
        params: p,
    })
}

/// Record the finished case `id` of the campaign `out` in `measured`: the steps it took (an
/// unstable case stopped early, a retry ran at its own dt) and its wall seconds.
fn measured_case(measured: &mut Throughput, out: &Path, id: &str, work: &Work) {
    let summary = store::case_summary(&case_dir(out, id));
    let first_f64 = |k: &str| {
        summary.as_ref().and_then(|t| {
            crate::output::frame::f64_values(t, k)
                .ok()?
                .first()
                .copied()
        })
    };
    let mut timed = work.clone();
    let steps = summary.as_ref().and_then(|t| {
        crate::output::frame::i64_values(t, "steps")
            .ok()?
            .first()
            .copied()?
    });
    if let Some(n) = steps.filter(|n| *n > 0) {
        timed.steps = n as f64;
    }
    measured.record(timed, first_f64("wall_seconds").unwrap_or(0.0));
}

/// The finished cases' work and wall seconds, for a measured throughput.
#[derive(Clone, Debug, Default)]
pub struct Throughput {
    pub cases: Vec<(Work, f64)>,
}

impl Throughput {
    /// Count a finished case (one without a recorded wall time measures nothing).
    pub fn record(&mut self, work: Work, wall_seconds: f64) {
        if wall_seconds > 0.0 {
            self.cases.push((work, wall_seconds));
        }
    }

    /// Cell·steps per second over the timed cases, once one has been timed.
    pub fn measured(&self) -> Option<f64> {
        let (cs, s) = self
            .cases
            .iter()
            .fold((0.0, 0.0), |(c, t), (w, s)| (c + w.cell_steps(), t + s));
        (s > 0.0).then(|| cs / s)
    }
}

/// Where the throughput of an estimate comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RateSource {
    Given,
    Measured,
    Calibrated,
    /// The shipped reference calibration, scaled by this machine's probe.
    Probed,
    Assumed,
}

impl RateSource {
    /// Its name in `plan`'s output (`rate_source`).
    pub fn name(self) -> &'static str {
        match self {
            RateSource::Given => "given",
            RateSource::Measured => "finished cases",
            RateSource::Calibrated => "local calibration",
            RateSource::Probed => "reference scaled by probe",
            RateSource::Assumed => "assumed",
        }
    }
}

/// Where a cost model comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelOrigin {
    /// This machine's own `bench --calibrate`.
    Local,
    /// The reference calibration in the repository, times `ratio`: this machine's probe
    /// CPU seconds over the reference machine's.
    Probed {
        ratio: f64,
        probe: super::cost::ProbeTiming,
        reference_cpu_seconds: f64,
        reference_note: String,
    },
}

/// A cost model of this machine and where it comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct CostModel {
    pub calibration: Calibration,
    pub origin: ModelOrigin,
}

impl CostModel {
    /// This machine's cached calibration if it has a usable one, else the shipped reference
    /// scaled by the probe timed now (a second or two), else `None` with the reason on
    /// stderr (the estimate then falls back to [`ASSUMED_RATE`]).
    pub fn for_this_machine(
        probe: impl FnOnce() -> anyhow::Result<super::cost::ProbeTiming>,
    ) -> Option<CostModel> {
        if let Some(c) = Calibration::cached() {
            return Some(CostModel {
                calibration: c,
                origin: ModelOrigin::Local,
            });
        }
        match Self::probed(probe) {
            Ok(m) => Some(m),
            Err(e) => {
                eprintln!("warning: {e:#}; the estimate assumes {ASSUMED_RATE:.1e} cell·steps/s");
                None
            }
        }
    }

    /// The shipped reference scaled by the probe, timed now (`crate::bench::probe`, passed in
    /// so that the campaign layer does not depend on the benchmark).
    pub fn probed(
        probe: impl FnOnce() -> anyhow::Result<super::cost::ProbeTiming>,
    ) -> anyhow::Result<CostModel> {
        let reference = super::cost::Reference::shipped()?;
        let probe = probe()?;
        let ratio = probe.cpu_seconds / reference.probe.cpu_seconds;
        Ok(CostModel {
            calibration: reference.scaled(probe.cpu_seconds),
            origin: ModelOrigin::Probed {
                ratio,
                probe,
                reference_cpu_seconds: reference.probe.cpu_seconds,
                reference_note: reference.note,
            },
        })
    }
}

/// How an estimate turns a case's [`Work`] into seconds of one job.
#[derive(Clone, Debug, PartialEq)]
pub struct Rate {
    pub source: RateSource,
    given: Option<f64>,
    model: Option<CostModel>,
    /// Measured over modelled seconds of the finished cases, per scheme and over all.
    factors: BTreeMap<String, f64>,
    pooled: Option<f64>,
    measured_cases: usize,
}

impl Rate {
    /// `given` (cell·steps/s), else measured on the finished cases `done` (the model scaled
    /// per scheme to them), else the `calibration` (this machine's), else [`ASSUMED_RATE`].
    pub fn choose(given: Option<f64>, calibration: Option<Calibration>, done: &Throughput) -> Rate {
        let model = calibration.map(|c| CostModel {
            calibration: c,
            origin: ModelOrigin::Local,
        });
        Rate::with_model(given, model, done)
    }

    /// [`Rate::choose`] with a cost model of either origin.
    pub fn with_model(given: Option<f64>, model: Option<CostModel>, done: &Throughput) -> Rate {
        let mut r = Rate {
            source: RateSource::Assumed,
            given,
            model,
            factors: BTreeMap::new(),
            pooled: None,
            measured_cases: done.cases.len(),
        };
        let mut sums: BTreeMap<&str, (f64, f64)> = BTreeMap::new();
        let (mut wall, mut model) = (0.0, 0.0);
        for (w, s) in &done.cases {
            let m = r.model_seconds(w);
            if m > 0.0 && m.is_finite() {
                let e = sums.entry(&w.scheme).or_default();
                *e = (e.0 + s, e.1 + m);
                wall += s;
                model += m;
            }
        }
        r.factors = sums
            .into_iter()
            .map(|(k, (s, m))| (k.to_string(), s / m))
            .collect();
        r.pooled = (model > 0.0).then(|| wall / model);
        r.source = if given.is_some() {
            RateSource::Given
        } else if r.pooled.is_some() {
            RateSource::Measured
        } else {
            match r.model.as_ref().map(|m| &m.origin) {
                Some(ModelOrigin::Local) => RateSource::Calibrated,
                Some(ModelOrigin::Probed { .. }) => RateSource::Probed,
                None => RateSource::Assumed,
            }
        };
        r
    }

    /// The rate assumed before anything is measured or calibrated.
    pub fn assumed() -> Rate {
        Rate::choose(None, None, &Throughput::default())
    }

    /// The cost model's origin, if the estimate has one.
    pub fn model_origin(&self) -> Option<&ModelOrigin> {
        self.model.as_ref().map(|m| &m.origin)
    }

    /// Seconds of `w` by the cost model when it knows the scheme, else at [`ASSUMED_RATE`].
    fn model_seconds(&self, w: &Work) -> f64 {
        self.model
            .as_ref()
            .and_then(|m| m.calibration.seconds(w))
            .unwrap_or_else(|| w.cell_steps() / ASSUMED_RATE)
    }

    /// Where it came from, for people.
    pub fn describe(&self) -> String {
        let base = match self.model_origin() {
            Some(ModelOrigin::Local) => "this machine's calibration".to_string(),
            Some(ModelOrigin::Probed { ratio, .. }) => {
                format!("the reference calibration × {ratio:.2} by the probe")
            }
            None => "the assumed rate".into(),
        };
        match self.source {
            RateSource::Given => "given".into(),
            RateSource::Measured => format!(
                "measured on the {} finished cases, per scheme, scaling {base}",
                self.measured_cases
            ),
            RateSource::Calibrated => {
                "this machine's calibration (bench --calibrate), per scheme".into()
            }
            RateSource::Probed => format!(
                "{base}: this machine took {ratio_text} the reference machine's time on a \
                 fixed probe; `ibsweep bench --calibrate` (~5 min) fits this machine's own",
                ratio_text = match self.model_origin() {
                    Some(ModelOrigin::Probed { ratio, .. }) => format!("{ratio:.2}×"),
                    _ => "?".into(),
                }
            ),
            RateSource::Assumed => {
                "assumed; run `ibsweep bench --calibrate` once for a per-scheme estimate, or \
                    --out with finished cases measures it"
                    .into()
            }
        }
    }

    /// Seconds of one job for `w`.
    pub fn seconds(&self, w: &Work) -> f64 {
        if let Some(r) = self.given {
            return w.cell_steps() / r;
        }
        let factor = self
            .factors
            .get(&w.scheme)
            .copied()
            .or(self.pooled)
            .unwrap_or(1.0);
        factor * self.model_seconds(w)
    }

    /// Wall seconds of cases `work` on `jobs` workers, longest first. A model timed one case
    /// at a time is stretched by its calibration's measured [`Concurrency`] slowdown; finished
    /// cases and a given rate already include it.
    ///
    /// [`Concurrency`]: crate::campaign::cost::Concurrency
    pub fn wall_seconds(&self, work: &[Work], jobs: usize) -> f64 {
        let together = jobs.min(work.len());
        let durations: Vec<f64> = work
            .iter()
            .map(|w| self.concurrency_factor(&w.scene, together) * self.seconds(w))
            .collect();
        makespan(&durations, jobs)
    }

    /// How much slower a case of `scene` runs with `jobs` at once, by the model's calibration.
    pub fn concurrency_factor(&self, scene: &str, jobs: usize) -> f64 {
        match (&self.source, &self.model) {
            (RateSource::Calibrated | RateSource::Probed, Some(m)) => m
                .calibration
                .concurrency
                .as_ref()
                .map_or(1.0, |c| c.factor(scene, jobs)),
            _ => 1.0,
        }
    }
}

/// `items` longest expected first by `rate` (a stable sort: equal estimates keep their order),
/// so that a pool of workers ends on short cases.
pub fn longest_first<T>(items: Vec<T>, work: impl Fn(&T) -> Work, rate: &Rate) -> Vec<T> {
    let mut timed: Vec<(f64, T)> = items
        .into_iter()
        .map(|t| (rate.seconds(&work(&t)), t))
        .collect();
    timed.sort_by(|a, b| b.0.total_cmp(&a.0));
    timed.into_iter().map(|(_, t)| t).collect()
}

/// The shards of a job array at `rate`, each task running its cases on `cpus` workers.
#[derive(Clone, Debug, PartialEq)]
pub struct ShardEstimate {
    /// Shards with no case (more shards than cases).
    pub empty: usize,
    /// Cases of the longest shard, and its wall seconds.
    pub longest_cases: usize,
    pub longest_seconds: f64,
}

/// How the cases of a campaign spread over `shards` tasks of `cpus` each.
pub fn shard_estimate(
    cases: Vec<CaseSpec>,
    shards: usize,
    cpus: usize,
    rate: &Rate,
) -> ShardEstimate {
    let sorted = shard_cases(cases, None);
    let mut est = ShardEstimate {
        empty: 0,
        longest_cases: 0,
        longest_seconds: 0.0,
    };
    for i in 0..shards {
        let mine = in_shard(&sorted, Some((i, shards)));
        if mine.is_empty() {
            est.empty += 1;
        }
        let work: Vec<Work> = mine.iter().map(|c| work_of(&c.1)).collect();
        let wall = rate.wall_seconds(&work, cpus);
        if wall > est.longest_seconds {
            est.longest_cases = mine.len();
            est.longest_seconds = wall;
        }
    }
    est
}

/// A sweep of up to this many cases has every case built (so validated) by `plan`, as `run`
/// does; a larger one (past `--max-cases`, with `--force`) has [`VALIDATE_SAMPLE`] cases
/// built, evenly spread over it, and the others costed from their parameters alone, which
/// is what makes `plan` on a million cases take seconds rather than most of an hour.
pub const VALIDATE_ALL: usize = 10_000;

/// Cases of a sweep larger than [`VALIDATE_ALL`] that `plan` builds.
pub const VALIDATE_SAMPLE: usize = 1_000;

/// Most cases `plan` lists (far past any campaign; a typo of an axis length past it is
/// refused rather than looped over).
pub const MAX_PLANNED: usize = 50_000_000;

/// One case of a plan.
#[derive(Clone, Debug)]
pub struct PlannedCase {
    pub id: String,
    /// The values of the sweep's varying parameters ([`Sweep::varying`]), in that order.
    pub values: Vec<Option<crate::scene::Value>>,
    /// The state name in the campaign folder ("pending" without one).
    pub state: &'static str,
    pub cell_steps: f64,
    pub work: Work,
}

/// What `ibsweep plan` shows: the cases, what is done, and the estimate of the rest.
#[derive(Clone, Debug)]
pub struct Plan {
    pub cases: Vec<PlannedCase>,
    pub done: usize,
    /// Cell·steps of the cases not done.
    pub cell_steps_left: f64,
    pub rate: Rate,
    /// The largest memory estimate of one case, and that case's id.
    pub peak_memory: (u128, String),
    /// How many cases were built (validated): all, or a sample of a very large sweep.
    pub built: usize,
}

/// Call `f` on every case of `sweep` in expansion order, fully resolved; the number of cases
/// built on the way (see [`VALIDATE_ALL`]). A case that does not build is an error naming it,
/// as in [`Sweep::expand`].
pub fn for_each_case(
    sweep: &Sweep,
    mut f: impl FnMut(CaseSpec) -> anyhow::Result<()>,
) -> anyhow::Result<usize> {
    let n = sweep.len();
    if n <= VALIDATE_ALL {
        for spec in sweep.expand()? {
            f(spec)?;
        }
        return Ok(n);
    }
    anyhow::ensure!(
        n <= MAX_PLANNED,
        "sweep `{}` has {} cases, more than the {MAX_PLANNED} `plan` lists",
        sweep.name,
        if n == usize::MAX {
            "more than 2^64".into()
        } else {
            n.to_string()
        }
    );
    let mut base = crate::scene::scene(&sweep.scene)?.defaults;
    base.apply_values(&sweep.fixed)?;
    let product = n - sweep.cases.len();
    let stride = (product / VALIDATE_SAMPLE).max(1);
    let mut built = 0;
    let mut overrides = BTreeMap::new();
    for index in 0..product {
        // last axis varies fastest, as in `Sweep::expand`
        let mut rest = index;
        for a in sweep.axes.iter().rev() {
            let i = rest % a.len();
            rest /= a.len();
            for (k, vals) in &a.columns {
                overrides.insert(k.clone(), vals[i].clone());
            }
        }
        let mut p = base.clone();
        p.apply_values(&overrides)?;
        let spec = CaseSpec {
            scene: sweep.scene.clone(),
            params: p,
        };
        if index % stride == 0 || index + 1 == product {
            spec.build().map_err(|e| {
                let at: Vec<String> = overrides.iter().map(|(k, v)| format!("{k}={v}")).collect();
                anyhow::anyhow!("case {} ({}): {e}", index + 1, at.join(", "))
            })?;
            built += 1;
        }
        f(spec)?;
    }
    for (k, c) in sweep.cases.iter().enumerate() {
        let mut p = base.clone();
        p.apply_values(&c.values)?;
        let spec = CaseSpec {
            scene: sweep.scene.clone(),
            params: p,
        };
        spec.build()
            .map_err(|e| anyhow::anyhow!("[[cases]] entry {}: {e}", k + 1))?;
        built += 1;
        f(spec)?;
    }
    Ok(built)
}

impl Plan {
    /// The plan of `sweep`, compared with the campaign folder `out` if given; `rate`
    /// overrides the throughput, `model` gives the machine's cost model if it has one (asked
    /// once the cases are known good: it may time a probe).
    pub fn of(
        sweep: &Sweep,
        out: Option<&Path>,
        rate: Option<f64>,
        model: impl FnOnce() -> Option<CostModel>,
    ) -> anyhow::Result<Plan> {
        let varying = sweep.varying();
        let mut peak = (0u128, String::new());
        let mut cases = Vec::with_capacity(sweep.len().min(MAX_PLANNED));
        let (mut done, mut left) = (0, 0.0);
        let mut measured = Throughput::default();
        let built = for_each_case(sweep, |spec| {
            let id = spec.id();
            let m = crate::scene::memory::estimate(&spec.scene, &spec.params)?;
            // equal estimates: the smallest id, whatever the expansion order
            if m > peak.0 || (m == peak.0 && (peak.1.is_empty() || id < peak.1)) {
                peak = (m, id.clone());
            }
            let state = out.map_or("pending", |o| store::case_state(&case_dir(o, &id)).name());
            let work = work_of(&spec);
            let cost = work.cell_steps();
            if state == "done" || state == "unstable" {
                done += 1;
                if let Some(o) = out {
                    measured_case(&mut measured, o, &id, &work);
                }
            } else {
                left += cost;
            }
            let values = varying
                .iter()
                .map(|k| spec.params.get(k).cloned())
                .collect();
            cases.push(PlannedCase {
                id,
                values,
                state,
                cell_steps: cost,
                work,
            });
            Ok(())
        })?;
        cases.sort_by(|a, b| a.id.cmp(&b.id));
        Ok(Plan {
            cases,
            done,
            cell_steps_left: left,
            rate: Rate::with_model(rate, model(), &measured),
            peak_memory: peak,
            built,
        })
    }

    /// CPU seconds of the cases left, at the plan's rate.
    pub fn cpu_seconds_left(&self) -> f64 {
        self.left().iter().map(|w| self.rate.seconds(w)).sum()
    }

    fn left(&self) -> Vec<Work> {
        self.cases
            .iter()
            .filter(|c| c.state != "done" && c.state != "unstable")
            .map(|c| c.work.clone())
            .collect()
    }

    /// Wall seconds of the cases left on `jobs` workers, longest first.
    pub fn wall_seconds_left(&self, jobs: usize) -> f64 {
        self.rate.wall_seconds(&self.left(), jobs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shard_map_deals_sorted_cases_round_robin() {
        let ids: Vec<usize> = (0..7).collect();
        assert_eq!(in_shard(ids.clone(), Some((1, 3))), vec![1, 4]);
        assert_eq!(in_shard(ids.clone(), None), ids);
        let all: usize = (0..3)
            .map(|i| in_shard(ids.clone(), Some((i, 3))).len())
            .sum();
        assert_eq!(all, 7);
    }

    fn work(scheme: &str, cells: f64, points: f64, steps: f64) -> Work {
        Work {
            scene: "two_filaments_shear".into(),
            scheme: scheme.into(),
            cells,
            points,
            stencil: 1.0,
            steps,
        }
    }

    fn calibration() -> Calibration {
        use crate::campaign::cost::{Machine, StepCost};
        let cost = |a| StepCost {
            a,
            b: 1e-5,
            s: 0.0,
            c: 0.0,
        };
        Calibration {
            what: "test".into(),
            machine: Machine::this(),
            created_unix: 0.0,
            schemes: [
                ("implicit".into(), cost(1e-7)),
                ("explicit".into(), cost(2e-8)),
            ]
            .into(),
            samples: vec![],
            scenes: Default::default(),
            concurrency: None,
        }
    }

    #[test]
    fn the_calibrated_concurrency_slowdown_stretches_model_estimates_of_parallel_jobs_only() {
        use crate::campaign::cost::Concurrency;
        let cases = vec![work("implicit", 1e4, 50.0, 1000.0); 4];
        let plain = Rate::choose(None, Some(calibration()), &Throughput::default());
        let mut c = calibration();
        c.concurrency = Some(Concurrency {
            workers: 2,
            scenes: [
                ("two_filaments_shear".into(), 1.3),
                ("membrane".into(), 1.1),
            ]
            .into(),
        });
        let slowed = Rate::choose(None, Some(c.clone()), &Throughput::default());
        // one job alone: as timed; two at once: each 1.3× slower (the scene's own factor)
        assert_eq!(
            slowed.wall_seconds(&cases, 1),
            plain.wall_seconds(&cases, 1)
        );
        let ratio = slowed.wall_seconds(&cases, 2) / plain.wall_seconds(&cases, 2);
        assert!((ratio - 1.3).abs() < 1e-12, "{ratio}");
        // finished cases measured their own (parallel) wall time: no second stretch
        let mut t = Throughput::default();
        t.record(cases[0].clone(), 0.5);
        let measured = Rate::choose(None, Some(c.clone()), &t);
        assert_eq!(measured.concurrency_factor("membrane", 2), 1.0);
        // a lone case of a 2-job campaign runs alone
        assert_eq!(slowed.concurrency_factor("membrane", 1), 1.0);
        let four = Concurrency {
            workers: 4,
            scenes: [("a".into(), 1.6), ("b".into(), 1.2)].into(),
        };
        assert!((four.factor("a", 3) - 1.4).abs() < 1e-12);
        assert_eq!(four.factor("a", 8), 1.6);
        // a scene not timed: the mean over the timed ones
        assert!((four.factor("c", 4) - 1.4).abs() < 1e-12);
    }

    #[test]
    fn cases_run_longest_expected_first_by_the_cost_model() {
        // equal cells·steps: the assumed rate cannot tell them apart (order kept), the
        // calibration's point term puts the case with more points first
        let items = vec![
            work("implicit", 1e4, 50.0, 1000.0),
            work("implicit", 1e4, 400.0, 1000.0),
            work("implicit", 4e4, 50.0, 1000.0),
        ];
        let points = |v: &[Work]| v.iter().map(|w| (w.cells, w.points)).collect::<Vec<_>>();
        let by_assumed = longest_first(items.clone(), |w| w.clone(), &Rate::assumed());
        assert_eq!(
            points(&by_assumed),
            vec![(4e4, 50.0), (1e4, 50.0), (1e4, 400.0)]
        );
        let r = Rate::choose(None, Some(calibration()), &Throughput::default());
        // 1000 × (1e-7·cells + 1e-5·points): 1.5 s, 5 s, 4.5 s
        let by_model = longest_first(items, |w| w.clone(), &r);
        assert_eq!(
            points(&by_model),
            vec![(1e4, 400.0), (4e4, 50.0), (1e4, 50.0)]
        );
    }

    #[test]
    fn the_rate_is_given_else_measured_else_calibrated_else_assumed() {
        let mut t = Throughput::default();
        let imp = work("implicit", 1e4, 100.0, 1000.0);
        // nothing measured, nothing calibrated: the assumed cell·steps rate
        let r = Rate::choose(None, None, &t);
        assert_eq!(r, Rate::assumed());
        assert_eq!(r.source, RateSource::Assumed);
        assert!(r.describe().contains("bench --calibrate"));
        assert_eq!(r.seconds(&imp), 1e7 / ASSUMED_RATE);
        // a calibration: its per-scheme model, 1000 × (1e-7·1e4 + 1e-5·100) = 2 s
        let r = Rate::choose(None, Some(calibration()), &t);
        assert_eq!(r.source, RateSource::Calibrated);
        assert!((r.seconds(&imp) - 2.0).abs() < 1e-12);
        // a scheme the calibration lacks falls back to the assumed rate
        let cn = work("implicit_cn", 1e4, 100.0, 1000.0);
        assert_eq!(r.seconds(&cn), 1e7 / ASSUMED_RATE);

        t.record(imp.clone(), 0.0); // no wall time: measures nothing
        assert_eq!(t.measured(), None);
        assert_eq!(
            Rate::choose(None, Some(calibration()), &t).source,
            RateSource::Calibrated
        );
        // a finished implicit case took 3× the calibration's 2 s: implicit cases scale by 3
        t.record(imp.clone(), 6.0);
        let r = Rate::choose(None, Some(calibration()), &t);
        assert_eq!(r.source, RateSource::Measured);
        assert!((r.seconds(&imp) - 6.0).abs() < 1e-9);
        // … and a finished explicit case at the model's own speed scales explicit by 1
        let exp = work("explicit", 1e4, 100.0, 1000.0);
        t.record(exp.clone(), 1.2);
        let r = Rate::choose(None, Some(calibration()), &t);
        assert!((r.seconds(&exp) - 1.2).abs() < 1e-9);
        assert!((r.seconds(&imp) - 6.0).abs() < 1e-9);
        // a scheme not measured takes the pooled ratio (7.2 s against 3.2 s modelled)
        assert!((r.seconds(&cn) - 7.2 / 3.2 * 1e7 / ASSUMED_RATE).abs() < 1e-9);
        // without a calibration, measured is today's cell·steps rate per scheme
        let r = Rate::choose(None, None, &t);
        assert!((r.seconds(&imp) - 6.0).abs() < 1e-9);
        assert!((t.measured().unwrap() - 2e7 / 7.2).abs() < 1e-6);
        // a given rate overrides everything
        let r = Rate::choose(Some(5e6), Some(calibration()), &t);
        assert_eq!((r.source, r.seconds(&imp)), (RateSource::Given, 2.0));
        // 3 cases of 2 s on 2 workers: 2 s + 2 s in two rounds
        assert_eq!(r.wall_seconds(&[imp.clone(), imp.clone(), imp], 2), 4.0);
    }

    #[test]
    fn a_probe_scaled_model_is_named_as_such_and_finished_cases_still_win() {
        let probed = || CostModel {
            calibration: calibration(),
            origin: ModelOrigin::Probed {
                ratio: 1.5,
                probe: crate::campaign::cost::ProbeTiming {
                    cpu_seconds: 3.0,
                    wall_seconds: 3.1,
                },
                reference_cpu_seconds: 2.0,
                reference_note: "test".into(),
            },
        };
        let mut t = Throughput::default();
        let r = Rate::with_model(None, Some(probed()), &t);
        assert_eq!(r.source, RateSource::Probed);
        assert_eq!(r.source.name(), "reference scaled by probe");
        assert!(r.describe().contains("1.50"), "{}", r.describe());
        let imp = work("implicit", 1e4, 100.0, 1000.0);
        assert!((r.seconds(&imp) - 2.0).abs() < 1e-12);
        t.record(imp.clone(), 4.0);
        let r = Rate::with_model(None, Some(probed()), &t);
        assert_eq!(r.source.name(), "finished cases");
        assert!((r.seconds(&imp) - 4.0).abs() < 1e-12);
        let local = Rate::choose(None, Some(calibration()), &Throughput::default());
        assert_eq!(local.source.name(), "local calibration");
    }

    #[test]
    fn a_case_costs_cells_times_steps_also_from_its_json() {
        let mut p = crate::scene::scene("membrane").unwrap().defaults;
        p.apply_text(&[
            "nx=64".into(),
            "ny=16".into(),
            "t_end=0.1".into(),
            "dt=0.01".into(),
        ])
        .unwrap();
        let spec = CaseSpec {
            scene: "membrane".into(),
            params: p.clone(),
        };
        assert_eq!(cell_steps(&spec), 64.0 * 16.0 * 10.0);
        let json = serde_json::to_value(&p).unwrap();
        let json_cost = |params: &serde_json::Value, dt| {
            json_case("membrane", params, dt).map(|c| cell_steps(&c))
        };
        assert_eq!(json_cost(&json, None), Some(10240.0));
        // a retry at half the dt costs twice as much
        assert_eq!(json_cost(&json, Some(0.005)), Some(20480.0));
        assert_eq!(json_cost(&serde_json::json!(3), None), None);
    }
}
