//! The state of a campaign folder, what `ibsweep status` prints: counts by state, running and
//! partial cases with their progress, failures with reasons, damaged and stale folders, and
//! the time left by the one cost estimate of [`super::plan`] at the throughput the finished
//! cases measured, and whether the merged summary is there and readable.

use super::cost::{Calibration, Work, work_of};
use super::folder::{self, Manifest};
use super::plan::{Rate, RateSource, Throughput, json_case};
use super::progress::{self, CaseProgress};
use super::store::{self, CaseState, case_dir};
use crate::output::frame;
use std::collections::BTreeMap;
use std::path::Path;

/// A campaign folder's state.
#[derive(Clone, Debug)]
pub struct CampaignStatus {
    /// The manifest (sweep name, scene, cases).
    pub manifest: Manifest,
    /// Case ids in manifest order, and each one's state name.
    pub ids: Vec<String>,
    pub states: Vec<&'static str>,
    pub counts: BTreeMap<&'static str, usize>,
    /// (id, "failed" or "unstable", reason).
    pub failures: Vec<(String, &'static str, String)>,
    /// (id, what is wrong with its folder).
    pub damaged: Vec<(String, String)>,
    /// Running and partial cases (id, state, progress from the newest checkpoint).
    pub in_progress: Vec<(String, &'static str, Option<CaseProgress>)>,
    /// Case folders not in the current sweep.
    pub stale: Vec<String>,
    /// Wall seconds of the finished cases, summed over cases.
    pub case_seconds_done: f64,
    /// Case seconds left, once a finished case has measured the speed.
    pub case_seconds_left: Option<f64>,
    /// Wall seconds left on `jobs` workers, longest first.
    pub wall_seconds_left: Option<f64>,
    pub jobs: usize,
    /// Whether a known cost is left to run.
    pub work_left: bool,
    /// The audit's one-paragraph verdict, if the campaign has an audit.
    pub audit_verdict: Option<String>,
    /// What is wrong with the merged `summary.parquet`, if anything (missing while cases are
    /// finished, unreadable, or not matching the finished cases).
    pub summary_problem: Option<String>,
}

/// A case's parameters: `case.json` once it has started; before that (folders are made
/// lazily) the manifest's scene defaults, fixed and varying values (JSON, like case.json's).
fn case_params(manifest: &Manifest, dir: &Path, id: &str) -> Option<serde_json::Value> {
    folder::case_record_params_json(dir).or_else(|| manifest_params(manifest, id))
}

/// A case's parameters from the manifest: the scene's defaults, the sweep's fixed values and
/// the case's varying values.
fn manifest_params(manifest: &Manifest, id: &str) -> Option<serde_json::Value> {
    let def = crate::scene::scene(&manifest.scene).ok()?;
    let mut p = serde_json::to_value(&def.defaults).ok()?;
    let obj = p.as_object_mut()?;
    let case = manifest.case(id)?;
    for (k, v) in manifest.fixed.iter().chain(&case.varying) {
        obj.insert(k.clone(), serde_json::to_value(v).ok()?);
    }
    Some(p)
}

/// What is wrong with the merged summary of `dir`, given the ids of its finished cases and of
/// those finished by other code (which a `run --reuse-stale` merges and a plain `run` leaves
/// out, so either is up to date).
fn summary_problem(dir: &Path, finished: &[&str], other_code: &[&str]) -> Option<String> {
    let path = folder::merged_summary_path(dir);
    if !path.exists() {
        return (!finished.is_empty()).then(|| {
            format!(
                "{} is missing although {} case(s) are finished (`ibsweep merge {}` writes it)",
                path.display(),
                finished.len(),
                dir.display()
            )
        });
    }
    let df = match crate::output::frame::read_parquet(&path) {
        Ok(df) => df,
        Err(e) => return Some(format!("{} is unreadable: {e:#}", path.display())),
    };
    let ids: std::collections::BTreeSet<String> = crate::output::frame::str_values(&df, "case_id")
        .map(|v| v.into_iter().flatten().collect())
        .unwrap_or_default();
    let want: std::collections::BTreeSet<String> = finished.iter().map(|s| s.to_string()).collect();
    let other: std::collections::BTreeSet<&str> = other_code.iter().copied().collect();
    let may = |id: &String| want.contains(id) || other.contains(id.as_str());
    (!ids.is_superset(&want) || !ids.iter().all(may) || df.height() != ids.len()).then(|| {
        format!(
            "{} has {} row(s) but {} case(s) are finished: it is out of date (`ibsweep merge {}` \
             rewrites it)",
            path.display(),
            df.height(),
            want.len(),
            dir.display()
        )
    })
}

/// The state name of a finished case whose result another build made (its case.json's code
/// hash differs from this binary's).
pub const OTHER_CODE: &str = "other_code";

impl CampaignStatus {
    /// Read the campaign folder `dir`; the time left is for `jobs` workers.
    pub fn read(dir: &Path, jobs: usize) -> anyhow::Result<CampaignStatus> {
        let manifest = folder::read_manifest(dir)?;
        let ids = manifest.ids();
        let scene = manifest.scene.clone();
        let mut s = CampaignStatus {
            manifest,
            ids: Vec::new(),
            states: Vec::with_capacity(ids.len()),
            counts: BTreeMap::new(),
            failures: Vec::new(),
            damaged: Vec::new(),
            in_progress: Vec::new(),
            stale: Vec::new(),
            case_seconds_done: 0.0,
            case_seconds_left: None,
            wall_seconds_left: None,
            jobs,
            work_left: false,
            audit_verdict: None,
            summary_problem: None,
        };
        let mut done = Throughput::default();
        let mut left_costs = Vec::new();
        for id in &ids {
            s.add_case(dir, &scene, id, &mut done, &mut left_costs);
        }
        s.stale = folder::case_ids_on_disk(dir)
            .into_iter()
            .filter(|i| !ids.contains(i))
            .collect();
        // fold from +0: an empty sum of f64 is −0.0, which would print as "-0"
        let cost_left = left_costs.iter().fold(0.0, |a, c| a + c.cell_steps());
        s.work_left = cost_left > 0.0;
        // only a measured speed estimates here (no assumed rate: the cases say how fast);
        // the machine's calibration, if any, spreads it over schemes, grids and point counts
        let rate = Some(Rate::choose(None, Calibration::cached(), &done))
            .filter(|r| r.source == RateSource::Measured);
        if let Some(rate) = rate {
            let left = left_costs.iter().fold(0.0, |a, w| a + rate.seconds(w));
            if left.is_finite() {
                s.case_seconds_left = Some(left);
                s.wall_seconds_left = Some(rate.wall_seconds(&left_costs, jobs));
            }
        }
        s.audit_verdict = super::audit::campaign_frame(dir)
            .ok()
            .and_then(|(_, t)| super::audit::verdict(&t));
        let with_state = |want: &dyn Fn(&str) -> bool| -> Vec<&str> {
            ids.iter()
                .zip(&s.states)
                .filter(|(_, st)| want(st))
                .map(|(id, _)| id.as_str())
                .collect()
        };
        let finished = with_state(&|st| matches!(st, "done" | "unstable"));
        let other_code = with_state(&|st| st == OTHER_CODE);
        s.summary_problem = summary_problem(dir, &finished, &other_code);
        s.ids = ids;
        Ok(s)
    }

    /// Count the case `id`: its state, its progress or failure, and its cost (into the
    /// measured throughput when finished, into `left_costs` otherwise).
    fn add_case(
        &mut self,
        dir: &Path,
        scene: &str,
        id: &str,
        done: &mut Throughput,
        left_costs: &mut Vec<Work>,
    ) {
        let case = case_dir(dir, id);
        let st = store::case_state(&case);
        // a result of other code is recomputed by the next `run` (unless --reuse-stale) and
        // left out of its merged summary: counted apart, as work left
        let other_code =
            matches!(st, CaseState::Done | CaseState::Unstable) && store::made_by_other_code(&case);
        let name = if other_code { OTHER_CODE } else { st.name() };
        *self.counts.entry(name).or_default() += 1;
        self.states.push(name);
        let params = case_params(&self.manifest, &case, id);
        let t_end = params
            .as_ref()
            .and_then(|p| p["t_end"].as_f64())
            .unwrap_or(f64::NAN);
        // a retry runs at its own (smaller) dt: its cost follows that dt
        let retry_dt = folder::read_retry(&case).ok().flatten().map(|r| r.dt);
        let nan = Work {
            scene: String::new(),
            scheme: String::new(),
            cells: f64::NAN,
            points: 0.0,
            stencil: 1.0,
            steps: f64::NAN,
        };
        let cost = params
            .as_ref()
            .and_then(|p| json_case(scene, p, retry_dt))
            .map_or(nan, |c| work_of(&c));
        match &st {
            _ if other_code => left_costs.push(cost),
            CaseState::Done | CaseState::Unstable => {
                if let Some(t) = store::case_summary(&case) {
                    let wall = frame::f64_values(&t, "wall_seconds")
                        .ok()
                        .and_then(|w| w.first().copied())
                        .unwrap_or(0.0);
                    self.case_seconds_done += wall;
                    // the steps it took (an unstable case stopped early)
                    let steps = frame::i64_values(&t, "steps")
                        .ok()
                        .and_then(|s| s.first().copied().flatten());
                    let mut timed = cost;
                    if let Some(n) = steps.filter(|n| *n > 0) {
                        timed.steps = n as f64;
                    }
                    if timed.cell_steps().is_finite() {
                        done.record(timed, wall);
                    }
                }
            }
            CaseState::Failed(r) => self.failures.push((id.to_string(), "failed", r.clone())),
            CaseState::Damaged(r) => {
                self.damaged.push((id.to_string(), r.clone()));
                left_costs.push(cost);
            }
            CaseState::Running | CaseState::Partial => {
                let p = progress::case_progress(&case, t_end);
                let mut rest = cost;
                rest.steps *= 1.0 - p.as_ref().map_or(0.0, |p| p.fraction());
                left_costs.push(rest);
                self.in_progress.push((id.to_string(), st.name(), p));
            }
            CaseState::Pending => left_costs.push(cost),
        }
        if st == CaseState::Unstable && !other_code {
            let reason = store::case_summary(&case)
                .and_then(|t| frame::text_values(&t, "failure").ok()?.into_iter().next())
                .unwrap_or_else(|| "unstable (no reason recorded)".into());
            self.failures.push((id.to_string(), "unstable", reason));
        }
    }
}
