//! One case: a scene plus resolved parameters plus an id ([`id`]). [`run_case`] builds the
//! simulation, resumes from the newest valid checkpoint ([`checkpoint`], the format), runs
//! it to `t_end` on the run loop ([`crate::sim::Run`]) with the case's [`callbacks`] — the
//! recorder samples, the checkpointer saves every few wall-clock seconds, optional field
//! snapshots ([`snapshots::FieldWriter`], read-only) — and writes the time series, the one-row
//! summary and the evolution figure. The summary is written last, then the done marker
//! ([`folder`], which owns every file name of a case and campaign folder): a valid marker
//! means the case is done.

pub mod callbacks;
pub mod checkpoint;
pub mod figure;
pub use crate::folder;
pub mod id;
pub mod recorder;
pub mod snapshots;

use crate::error::{ConfigError, Instability};
use crate::output::{Row, from_rows, write_parquet};
use crate::scene::{Built, Params, build};
use crate::sim::snapshot::Snapshot;
use crate::sim::{End, Run, Schedule, Simulation, steps_to};
use anyhow::{Context, Result};
use callbacks::CaseRecording;
use id::{RESULT_VERSION, case_id};
use recorder::Recorder;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Viscous Flow Forcing value VFF = K·L³/(Re·Kb) (thesis eq. 4.22 made dimensionless), for
/// scenes that have all four parameters.
pub fn vff(p: &Params) -> Option<f64> {
    Some(p.f64("K").ok()? * p.f64("L").ok()?.powi(3) / (p.f64("Re").ok()? * p.f64("Kb").ok()?))
}

/// A scene and its fully resolved parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseSpec {
    pub scene: String,
    pub params: Params,
}

impl CaseSpec {
    pub fn id(&self) -> String {
        case_id(&self.scene, &self.params)
    }

    /// Build (and so validate) the case without running it.
    pub fn build(&self) -> Result<Built, ConfigError> {
        build(&self.scene, &self.params)
    }

    /// Number of steps to `t_end` at the case's dt (the last step lands on `t_end` to
    /// within one step; dt is not changed).
    pub fn total_steps(&self) -> Result<u64, ConfigError> {
        let dt = crate::scene::params::positive(crate::scene::key::DT, self.params.dt()?)?;
        let t_end = self.params.positive("t_end")?;
        Ok(steps_to(t_end, dt))
    }
}

/// Knobs of the runner that do not change results.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Wall-clock seconds between checkpoints.
    pub checkpoint_every: Duration,
    /// Write the evolution PNG.
    pub figures: bool,
    /// Extra columns for the summary row (retries, provenance …).
    pub extra_columns: Vec<(String, crate::output::Value)>,
    /// Field snapshots (vorticity PNG, VTK) into `<dir>/fields/`; `None`: none.
    pub fields: Option<snapshots::FieldOptions>,
    /// Tag of this attempt's checkpoints (a retry at a smaller dt): checkpoints carry
    /// `<id>-<tag>` and only those are resumed from. The results keep the case's id.
    pub checkpoint_tag: Option<String>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            checkpoint_every: Duration::from_secs(10),
            figures: true,
            extra_columns: Vec::new(),
            fields: None,
            checkpoint_tag: None,
        }
    }
}

/// How a case ended.
#[derive(Debug)]
pub enum Outcome {
    /// Reached `t_end`; the summary row.
    Finished(Row),
    /// Stopped as unstable (the error and the summary row written for it).
    Unstable(Instability, Row),
    /// Stopped on request (Ctrl-C); a checkpoint was written.
    Interrupted,
}

/// Cost and provenance figures of a finished run.
#[derive(Clone, Debug, Default)]
pub struct CostInfo {
    pub wall_seconds: f64,
    pub steps: u64,
    pub resumed_from_step: u64,
    pub checkpoints_written: u64,
    pub checkpoint_seconds: f64,
}

fn ckpt_dir(dir: &Path) -> PathBuf {
    folder::checkpoints_dir(dir)
}

/// Restore from the newest valid checkpoint of this case, if any. Returns the step resumed
/// from (0 when starting fresh) and any rejected files. Checkpoints of another case (or
/// another attempt) are skipped in favour of this case's own older ones.
fn restore(dir: &Path, id: &str, sim: &mut Simulation, rec: &mut Recorder) -> (u64, Vec<String>) {
    let nfil = rec.shapes.len();
    // decoded, then checked against this case: the snapshot and recorder it holds
    let parts = |c: &checkpoint::Decoded| -> Result<(Snapshot, Recorder), String> {
        if c.0["case_id"] != id {
            return Err(format!(
                "it belongs to case {} (this is {id})",
                c.0["case_id"]
            ));
        }
        let named = checkpoint::named(c)?;
        Ok((
            Snapshot::from_named(&named)?,
            Recorder::from_named(nfil, &named)?,
        ))
    };
    let (found, mut rejected) = checkpoint::load_latest_accepted(&ckpt_dir(dir), |c| {
        let (snap, _) = parts(c)?;
        // a trial restore into a copy would rebuild the preconditioner: check sizes only
        sim.snapshot_fits(&snap)
    });
    let Some(c) = found else {
        return (0, rejected);
    };
    match parts(&c).and_then(|(snap, r)| sim.restore(&snap).map(|()| r)) {
        Ok(r) => {
            *rec = r;
            (sim.steps, rejected)
        }
        Err(why) => {
            rejected.push(format!(
                "checkpoint does not match this case ({why}); starting afresh"
            ));
            (0, rejected)
        }
    }
}

/// When a case's callbacks fire: the stop step, the sampling stride, the checkpoint interval.
struct CaseSchedule {
    total: u64,
    sample_every: u64,
    checkpoint_every: Duration,
}

/// The case's run: to step `total`, the guard checking the initial state too, stopping on
/// `stop`, with the recorder's, frames', field snapshots', progress and checkpoint callbacks
/// in that order (a checkpoint holds what the callbacks before it recorded).
fn case_run<'a, P: FnMut(u64, u64) + 'a>(
    schedule: CaseSchedule,
    layout: &'a crate::scene::SceneLayout,
    snapshots: Option<&'a snapshots::FieldWriter>,
    progress: P,
    key: &'a str,
    dir: &Path,
    stop: &'a AtomicBool,
) -> Run<'a, CaseRecording> {
    let CaseSchedule {
        total,
        sample_every,
        checkpoint_every,
    } = schedule;
    let mut run = Run::new(total).guard_initial_state().with_stop_flag(stop);
    run.add(Schedule::Always, callbacks::TrackGaps(layout));
    run.add(
        Schedule::Any(vec![Schedule::Iterations(sample_every), Schedule::Last]),
        callbacks::Sample(layout),
    );
    // Frames at whole steps spread evenly to t_end (a fixed stride would miss t_end and
    // then repeat it).
    run.add(
        Schedule::Steps(figure::frame_steps(total, layout.frames)),
        callbacks::Frame,
    );
    if let Some(writer) = snapshots {
        run.add(Schedule::Always, callbacks::Fields { writer, total });
    }
    run.add(
        Schedule::Iterations(64),
        callbacks::Progress {
            report: progress,
            total,
        },
    );
    run.add(
        Schedule::Iterations(64),
        callbacks::Checkpointer {
            dir: ckpt_dir(dir),
            key,
            every: checkpoint_every,
            last: Instant::now(),
        },
    );
    run
}

/// Run (or resume) one case into `dir` under the case id `id` (the spec's own id, or the
/// original id of a case retried with a smaller dt). `progress(step, total)` is called now
/// and then; `stop` requests a clean interruption (a checkpoint is written first).
pub fn run_case(
    spec: &CaseSpec,
    id: &str,
    dir: &Path,
    opts: &RunOptions,
    stop: &AtomicBool,
    mut progress: impl FnMut(u64, u64),
) -> Result<(Outcome, CostInfo)> {
    let id = id.to_string();
    // the key checkpoints are written and resumed under (the id, plus a retry's tag)
    let key = match &opts.checkpoint_tag {
        Some(t) => format!("{id}-{t}"),
        None => id.clone(),
    };
    let mut built = spec.build().map_err(|e| anyhow::anyhow!("{e}"))?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let total = spec.total_steps()?;
    let dt = built.sim.dt;
    let layout = built.layout.clone();
    let sample_every = ((layout.sample_dt / dt).round() as u64).max(1);
    let mut state = CaseRecording {
        rec: Recorder::new(layout.filaments.len()),
        cost: CostInfo::default(),
    };
    let snapshots = opts.fields.as_ref().map(|f| {
        let title = format!("{} {id}", spec.scene);
        snapshots::FieldWriter::new(dir, f, dt, total, layout.frames, &title)
    });
    let (resumed_from, rejected) = restore(dir, &key, &mut built.sim, &mut state.rec);
    for r in &rejected {
        crate::note!("note: {r}");
    }
    state.cost.resumed_from_step = resumed_from;

    let schedule = CaseSchedule {
        total,
        sample_every,
        checkpoint_every: opts.checkpoint_every,
    };
    let mut run = case_run(
        schedule,
        &layout,
        snapshots.as_ref(),
        &mut progress,
        &key,
        dir,
        stop,
    );
    let report = run
        .run(&mut built.sim, &mut state)
        .with_context(|| format!("case {id}"))?;
    drop(run);
    let failure = match report.end {
        End::Finished => None,
        End::Unstable(e) => Some(e),
        End::Requested | End::WallTime => return Ok((Outcome::Interrupted, state.cost)),
    };
    let (rec, mut cost) = (state.rec, state.cost);
    cost.wall_seconds = report.wall_seconds;
    cost.steps = built.sim.steps;

    // Outputs: time series, figure, then the summary (the "done" marker) last.
    write_series_and_figure(dir, &id, spec, &built, &rec, opts)?;
    let row = summary_row(spec, &id, &built, &rec, failure.as_ref(), &cost, opts);
    let table = from_rows(std::slice::from_ref(&row))?;
    write_parquet(&table, &folder::summary_path(dir))?;
    folder::write_done_marker(dir, &id)?;
    let _ = std::fs::remove_dir_all(ckpt_dir(dir));
    Ok((
        match failure {
            Some(e) => Outcome::Unstable(e, row),
            None => Outcome::Finished(row),
        },
        cost,
    ))
}

/// The case's time series, φ(θ) and profile tables and (if asked) its evolution figure; a
/// figure that fails to draw is a warning, not a failed case.
fn write_series_and_figure(
    dir: &Path,
    id: &str,
    spec: &CaseSpec,
    built: &Built,
    rec: &Recorder,
    opts: &RunOptions,
) -> Result<()> {
    let mut series = rec.table(&built.layout)?;
    // the key to join a case's series with the summary or to stack all cases' series
    let key = vec![id; series.height()];
    series.insert_column(0, polars::prelude::Column::new("case_id".into(), key))?;
    write_parquet(&series, &folder::timeseries_path(dir))?;
    if let Some(t) = rec.angle_distribution()? {
        write_parquet(&t, &folder::angle_distribution_path(dir))?;
    }
    if let Some(t) = recorder::profiles(&built.sim, &built.layout)? {
        write_parquet(&t, &folder::profiles_path(dir))?;
    }
    if opts.figures
        && let Err(e) = figure::evolution(&folder::evolution_path(dir), spec, built, rec)
    {
        crate::note!("warning: evolution figure for case {id} not written: {e:#}");
    }
    Ok(())
}

/// The case's one-row summary: id, scene and parameters, the physics observables (null when
/// the run stopped before `t_end`), status, cost and provenance.
fn summary_row(
    spec: &CaseSpec,
    id: &str,
    built: &Built,
    rec: &Recorder,
    failure: Option<&Instability>,
    cost: &CostInfo,
    opts: &RunOptions,
) -> Row {
    let mut row = Row::new();
    row.set("case_id", id);
    row.set("scene", spec.scene.as_str());
    for (k, v) in spec.params.iter() {
        row.set(k, param_value(v));
    }
    if let Some(v) = vff(&spec.params) {
        row.set("VFF", v);
    }
    let mut physics = Row::new();
    rec.summary(&built.sim, &built.layout, &mut physics);
    for (k, v) in physics.entries {
        // a case that stopped before t_end has no physics result: null, type kept
        row.set(&k, if failure.is_some() { v.to_null() } else { v });
    }
    let status = if failure.is_some() {
        "unstable"
    } else {
        "done"
    };
    row.set("status", status);
    row.set("failure", failure.map(|e| e.to_string()));
    row.set("failure_quantity", failure.map(|e| e.quantity()));
    row.set("failure_time", failure.map(|e| e.time()));
    row.set("t_reached", built.sim.time());
    row.set("steps", built.sim.steps);
    let cells = (built.sim.grid.nx * built.sim.grid.ny) as f64;
    let stepped = (built.sim.steps - cost.resumed_from_step) as f64;
    row.set("wall_seconds", cost.wall_seconds);
    row.set(
        "cell_steps_per_second",
        if cost.wall_seconds > 0.0 {
            cells * stepped / cost.wall_seconds
        } else {
            f64::NAN
        },
    );
    let st = built.sim.implicit_stats;
    row.set("implicit_solves", st.solves);
    row.set(
        "gmres_iterations_mean",
        if st.solves > 0 {
            st.iterations as f64 / st.solves as f64
        } else {
            f64::NAN
        },
    );
    row.set("gmres_iterations_max", st.max_iterations as u64);
    row.set("preconditioner_builds", st.builds);
    row.set("resumed_from_step", cost.resumed_from_step);
    row.set("checkpoints_written", cost.checkpoints_written);
    row.set("checkpoint_seconds", cost.checkpoint_seconds);
    row.set("result_version", RESULT_VERSION as i64);
    row.set("ibsweep_version", env!("CARGO_PKG_VERSION"));
    row.set("git_commit", crate::provenance::git_commit());
    row.set("git_dirty", crate::provenance::git_dirty());
    row.set("source_hash", crate::provenance::code_hash());
    row.set("host", crate::provenance::host());
    row.set("finished_unix", crate::provenance::unix_now());
    for (k, v) in &opts.extra_columns {
        row.set(k, v.clone());
    }
    row
}

/// A scene parameter as a table value.
pub fn param_value(v: &crate::scene::Value) -> crate::output::Value {
    use crate::output::Value as O;
    use crate::scene::Value as S;
    match v {
        S::Bool(b) => O::Bool(*b),
        S::Int(i) => O::I64(*i),
        S::Float(x) => O::F64(*x),
        S::Str(s) => O::Str(s.clone()),
    }
}
