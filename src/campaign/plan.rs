//! What a campaign will do and what it costs, one definition each for `run`, `plan`,
//! `status` and `slurm`:
//! * the shard map: cases sorted by id, case k belongs to shard `k % N`;
//! * the cost of a case: cells × steps (its step count at its dt, by the case runner's rule);
//! * the throughput: cell·steps per second per job — given, measured on finished cases
//!   (their cost over their wall seconds), or [`ASSUMED_RATE`];
//! * the wall time of a set of cases on some workers, longest first
//!   ([`super::progress::makespan`]).
//!
//! [`Plan`] is what `ibsweep plan` shows: every case with its state and cost, and the
//! estimate of the rest.

use super::progress::makespan;
use super::store::{self, case_dir};
use super::sweep::Sweep;
use crate::case::CaseSpec;
use std::path::Path;

/// Throughput assumed when nothing has been measured yet (explicit step, 512×128, one core).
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
    let cells = p.usize("nx").unwrap_or(0) * p.usize("ny").unwrap_or(0);
    cells as f64 * spec.total_steps().unwrap_or(0) as f64
}

/// Cost of a case from its parameters as JSON (`case.json`, or the manifest's), at `dt`
/// when a retry runs it at its own; `None` if they are not a case's parameters.
pub fn json_cell_steps(scene: &str, params: &serde_json::Value, dt: Option<f64>) -> Option<f64> {
    let mut p: crate::scene::Params = serde_json::from_value(params.clone()).ok()?;
    if let Some(dt) = dt {
        p.set("dt", dt).ok()?;
    }
    Some(cell_steps(&CaseSpec {
        scene: scene.to_string(),
        params: p,
    }))
}

/// Cost and wall seconds of the finished cases, for a measured throughput.
#[derive(Clone, Copy, Debug, Default)]
pub struct Throughput {
    pub cell_steps: f64,
    pub seconds: f64,
}

impl Throughput {
    /// Count a finished case (one without a recorded wall time measures nothing).
    pub fn record(&mut self, cell_steps: f64, wall_seconds: f64) {
        if wall_seconds > 0.0 {
            self.cell_steps += cell_steps;
            self.seconds += wall_seconds;
        }
    }

    /// Cell·steps per second, once a case has been timed.
    pub fn measured(&self) -> Option<f64> {
        (self.seconds > 0.0).then(|| self.cell_steps / self.seconds)
    }
}

/// Where the throughput of an estimate comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RateSource {
    Given,
    Measured,
    Assumed,
}

/// The throughput an estimate uses, cell·steps per second per job.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rate {
    pub cell_steps_per_second: f64,
    pub source: RateSource,
}

impl Rate {
    /// `given`, else measured, else [`ASSUMED_RATE`].
    pub fn choose(given: Option<f64>, done: &Throughput) -> Rate {
        match (given, done.measured()) {
            (Some(r), _) => Rate::new(r, RateSource::Given),
            (None, Some(r)) => Rate::new(r, RateSource::Measured),
            (None, None) => Rate::assumed(),
        }
    }

    /// The rate assumed before anything is measured.
    pub fn assumed() -> Rate {
        Rate::new(ASSUMED_RATE, RateSource::Assumed)
    }

    fn new(cell_steps_per_second: f64, source: RateSource) -> Rate {
        Rate {
            cell_steps_per_second,
            source,
        }
    }

    /// Where it came from, for people.
    pub fn describe(&self) -> &'static str {
        match self.source {
            RateSource::Given => "given",
            RateSource::Measured => "measured on the finished cases",
            RateSource::Assumed => "assumed; --out with finished cases measures it",
        }
    }

    /// Seconds of one job for `cell_steps`.
    pub fn seconds(&self, cell_steps: f64) -> f64 {
        cell_steps / self.cell_steps_per_second
    }

    /// Wall seconds of cases costing `costs` on `jobs` workers, longest first.
    pub fn wall_seconds(&self, costs: &[f64], jobs: usize) -> f64 {
        let durations: Vec<f64> = costs.iter().map(|&c| self.seconds(c)).collect();
        makespan(&durations, jobs)
    }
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
    rate: Rate,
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
        let costs: Vec<f64> = mine.iter().map(|c| cell_steps(&c.1)).collect();
        let wall = rate.wall_seconds(&costs, cpus);
        if wall > est.longest_seconds {
            est.longest_cases = mine.len();
            est.longest_seconds = wall;
        }
    }
    est
}

/// One case of a plan.
#[derive(Clone, Debug)]
pub struct PlannedCase {
    pub id: String,
    pub spec: CaseSpec,
    /// The state name in the campaign folder ("pending" without one).
    pub state: &'static str,
    pub cell_steps: f64,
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
}

impl Plan {
    /// The plan of `sweep`, compared with the campaign folder `out` if given; `rate`
    /// overrides the throughput.
    pub fn of(sweep: &Sweep, out: Option<&Path>, rate: Option<f64>) -> anyhow::Result<Plan> {
        let specs = shard_cases(sweep.expand()?, None);
        let mut peak = (0u128, String::new());
        let mut cases = Vec::with_capacity(specs.len());
        let (mut done, mut left) = (0, 0.0);
        let mut measured = Throughput::default();
        for (id, spec) in specs {
            // every case passed the memory check while expanding; keep the largest estimate
            let m = crate::scene::memory::estimate(&spec.scene, &spec.params)?;
            if m > peak.0 {
                peak = (m, id.clone());
            }
            let state = out.map_or("pending", |o| store::case_state(&case_dir(o, &id)).name());
            let cost = cell_steps(&spec);
            if state == "done" || state == "unstable" {
                done += 1;
                let wall = out
                    .and_then(|o| store::case_summary(&case_dir(o, &id)))
                    .and_then(|t| t.get_f64("wall_seconds").ok()?.first().copied());
                measured.record(cost, wall.unwrap_or(0.0));
            } else {
                left += cost;
            }
            cases.push(PlannedCase {
                id,
                spec,
                state,
                cell_steps: cost,
            });
        }
        Ok(Plan {
            cases,
            done,
            cell_steps_left: left,
            rate: Rate::choose(rate, &measured),
            peak_memory: peak,
        })
    }

    /// CPU seconds of the cases left, at the plan's rate.
    pub fn cpu_seconds_left(&self) -> f64 {
        self.rate.seconds(self.cell_steps_left)
    }

    /// Wall seconds of the cases left on `jobs` workers, longest first.
    pub fn wall_seconds_left(&self, jobs: usize) -> f64 {
        let left: Vec<f64> = self
            .cases
            .iter()
            .filter(|c| c.state != "done" && c.state != "unstable")
            .map(|c| c.cell_steps)
            .collect();
        self.rate.wall_seconds(&left, jobs)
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

    #[test]
    fn the_rate_is_given_else_measured_else_assumed() {
        let mut t = Throughput::default();
        assert_eq!(Rate::choose(None, &t), Rate::assumed());
        t.record(1e9, 0.0); // no wall time: measures nothing
        assert_eq!(t.measured(), None);
        t.record(2e8, 10.0);
        let r = Rate::choose(None, &t);
        assert_eq!(
            (r.cell_steps_per_second, r.source),
            (2e7, RateSource::Measured)
        );
        assert_eq!(Rate::choose(Some(5.0), &t).source, RateSource::Given);
        // 3 cases of 4e7 cell·steps at 2e7/s on 2 workers: 2 s + 2 s in two rounds
        assert_eq!(r.wall_seconds(&[4e7; 3], 2), 4.0);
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
        assert_eq!(json_cell_steps("membrane", &json, None), Some(10240.0));
        // a retry at half the dt costs twice as much
        assert_eq!(
            json_cell_steps("membrane", &json, Some(0.005)),
            Some(20480.0)
        );
        assert_eq!(
            json_cell_steps("membrane", &serde_json::json!(3), None),
            None
        );
    }
}
