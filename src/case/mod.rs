//! One case: a scene plus resolved parameters plus an id. [`run_case`] builds the simulation,
//! resumes from the newest valid checkpoint, steps to `t_end` while the recorder samples and
//! the checkpointer saves every few wall-clock seconds, and writes the time series, the
//! one-row summary and the evolution figure. `summary.parquet` is written last: its presence
//! means the case is done. With [`RunOptions::fields`] the loop also hands the simulation to
//! a [`snapshots::FieldWriter`] at its snapshot steps (vorticity PNG, VTK), read-only.

pub mod figure;
pub mod recorder;
pub mod snapshots;

use crate::campaign::checkpoint;
use crate::campaign::id::{RESULT_VERSION, case_id};
use crate::error::{ConfigError, Instability};
use crate::output::{Row, Table, write_parquet};
use crate::scene::{Built, Params, build};
use anyhow::{Context, Result, bail};
use recorder::Recorder;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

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
        let dt = self.params.positive("dt")?;
        let t_end = self.params.positive("t_end")?;
        Ok(((t_end / dt) - 1e-9).ceil().max(1.0) as u64)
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
    dir.join("checkpoints")
}

fn save_checkpoint(dir: &Path, id: &str, built: &Built, rec: &Recorder) -> Result<()> {
    let sim = &built.sim;
    let header = serde_json::json!({
        "case_id": id,
        "result_version": RESULT_VERSION,
        "steps": sim.steps,
        "time": sim.fluid_state.time,
        "bodies": sim.bodies.len(),
        "filaments": rec.shapes.len(),
    });
    // time and step count travel as raw f64 (JSON numbers need not round-trip exactly)
    let mut arrays: Vec<Vec<f64>> = vec![
        sim.fluid_state.vel.u.clone(),
        sim.fluid_state.vel.v.clone(),
        sim.fluid_state.p.clone(),
        vec![sim.fluid_state.time, sim.steps as f64],
    ];
    for b in &sim.bodies {
        arrays.push(b.points.iter().flat_map(|p| [p[0], p[1]]).collect());
    }
    arrays.push(crate::stepper::implicit::state_array(sim));
    arrays.extend(rec.to_arrays());
    let refs: Vec<&[f64]> = arrays.iter().map(|a| a.as_slice()).collect();
    checkpoint::save(&ckpt_dir(dir), sim.steps, &header, &refs)
}

/// Restore from the newest valid checkpoint of this case, if any. Returns the step resumed
/// from (0 when starting fresh) and any rejected files. Checkpoints of another case (or
/// another attempt) are skipped in favour of this case's own older ones.
fn restore(dir: &Path, id: &str, built: &mut Built, rec: &mut Recorder) -> (u64, Vec<String>) {
    let nfil = rec.shapes.len();
    let (found, mut rejected) = {
        let sim = &built.sim;
        checkpoint::load_latest_accepted(&ckpt_dir(dir), |(header, arrays)| {
            if header["case_id"] != id {
                return Err(format!(
                    "it belongs to case {} (this is {id})",
                    header["case_id"]
                ));
            }
            let nb = sim.bodies.len();
            let fits = (arrays.len() == 4 + nb + 1 + 5 || arrays.len() == 4 + nb + 1 + 6)
                && arrays[0].len() == sim.fluid_state.vel.u.len()
                && arrays[1].len() == sim.fluid_state.vel.v.len()
                && arrays[2].len() == sim.fluid_state.p.len()
                && arrays[3].len() == 2
                && (0..nb).all(|k| arrays[4 + k].len() == 2 * sim.bodies[k].points.len())
                && crate::stepper::implicit::state_fits(sim, &arrays[4 + nb])
                && Recorder::from_arrays(nfil, &arrays[4 + nb + 1..]).is_some();
            if fits {
                Ok(())
            } else {
                Err("its arrays do not fit this case's grid and bodies".into())
            }
        })
    };
    let Some((_, arrays)) = found else {
        return (0, rejected);
    };
    let sim = &mut built.sim;
    let nb = sim.bodies.len();
    let Some(r) = Recorder::from_arrays(nfil, &arrays[4 + nb + 1..]) else {
        rejected.push("checkpoint does not match this case; starting afresh".into());
        return (0, rejected);
    };
    sim.fluid_state.vel.u.copy_from_slice(&arrays[0]);
    sim.fluid_state.vel.v.copy_from_slice(&arrays[1]);
    sim.fluid_state.p.copy_from_slice(&arrays[2]);
    for (k, b) in sim.bodies.iter_mut().enumerate() {
        for (p, c) in b.points.iter_mut().zip(arrays[4 + k].chunks_exact(2)) {
            *p = [c[0], c[1]];
        }
    }
    sim.fluid_state.time = arrays[3][0];
    sim.steps = arrays[3][1] as u64;
    // The implicit schemes' preconditioner, rebuilt where it was built, so the resumed run
    // takes the same GMRES path as an uninterrupted one.
    crate::stepper::implicit::restore_state(sim, &arrays[4 + nb]);
    *rec = r;
    (sim.steps, rejected)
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
    // Frames at whole steps spread evenly to t_end (a fixed stride would miss t_end and
    // then repeat it).
    let frame_at = figure::frame_steps(total, layout.frames);
    let mut rec = Recorder::new(layout.filaments.len());
    let snapshots = opts.fields.as_ref().map(|f| {
        let title = format!("{} {id}", spec.scene);
        snapshots::FieldWriter::new(dir, f, dt, total, layout.frames, &title)
    });
    let write_fields = |sim: &crate::sim::Simulation| -> Result<()> {
        if let Some(w) = &snapshots {
            w.write(sim)
                .with_context(|| format!("field snapshot at t = {}", sim.time()))?;
        }
        Ok(())
    };
    let (resumed_from, rejected) = restore(dir, &key, &mut built, &mut rec);
    for r in &rejected {
        eprintln!("note: {r}");
    }
    if resumed_from == 0 {
        if let Err(e) = built.sim.check() {
            bail!("case {id} is unstable before the first step: {e}");
        }
        rec.sample(&built.sim, &layout);
        rec.frame(&built.sim);
        write_fields(&built.sim)?;
    }
    let started = Instant::now();
    let mut cost = CostInfo {
        resumed_from_step: resumed_from,
        ..Default::default()
    };
    let mut last_ckpt = Instant::now();
    let mut failure = None;
    while built.sim.steps < total {
        if stop.load(Ordering::Relaxed) {
            let t0 = Instant::now();
            save_checkpoint(dir, &key, &built, &rec)?;
            cost.checkpoint_seconds += t0.elapsed().as_secs_f64();
            return Ok((Outcome::Interrupted, cost));
        }
        if let Err(e) = built.sim.step() {
            failure = Some(e);
            break;
        }
        let s = built.sim.steps;
        rec.track(&built.sim, &layout);
        if s % sample_every == 0 || s == total {
            rec.sample(&built.sim, &layout);
        }
        if frame_at.binary_search(&s).is_ok() {
            rec.frame(&built.sim);
        }
        if snapshots.as_ref().is_some_and(|w| w.due(s, total)) {
            write_fields(&built.sim)?;
        }
        if s % 64 == 0 {
            progress(s, total);
            if last_ckpt.elapsed() >= opts.checkpoint_every {
                let t0 = Instant::now();
                save_checkpoint(dir, &key, &built, &rec)?;
                cost.checkpoint_seconds += t0.elapsed().as_secs_f64();
                cost.checkpoints_written += 1;
                last_ckpt = Instant::now();
            }
        }
    }
    progress(built.sim.steps, total);
    cost.wall_seconds = started.elapsed().as_secs_f64();
    cost.steps = built.sim.steps;

    // Outputs: time series, figure, then the summary (the "done" marker) last.
    let mut series = rec.table(&layout)?;
    // the key to join a case's series with the summary or to stack all cases' series
    series.insert_column(0, "case_id", vec![id.clone(); series.num_rows()])?;
    write_parquet(&series, &dir.join("timeseries.parquet"))?;
    if let Some(t) = rec.angle_distribution()? {
        write_parquet(&t, &dir.join("angle_distribution.parquet"))?;
    }
    if let Some(t) = recorder::profiles(&built.sim, &layout)? {
        write_parquet(&t, &dir.join("profiles.parquet"))?;
    }
    if opts.figures
        && let Err(e) = figure::evolution(&dir.join("evolution.png"), spec, &built, &rec)
    {
        eprintln!("warning: evolution figure for case {id} not written: {e:#}");
    }
    let mut row = Row::new();
    row.set("case_id", id.as_str());
    row.set("scene", spec.scene.as_str());
    for (k, v) in spec.params.iter() {
        row.set(k, param_value(v));
    }
    if let Some(v) = crate::campaign::sweep::vff(&spec.params) {
        row.set("VFF", v);
    }
    let mut physics = Row::new();
    rec.summary(&built.sim, &layout, &mut physics);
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
    row.set("failure", failure.as_ref().map(|e| e.to_string()));
    row.set("failure_quantity", failure.as_ref().map(|e| e.quantity()));
    row.set("failure_time", failure.as_ref().map(|e| e.time()));
    row.set("t_reached", built.sim.time());
    row.set("steps", built.sim.steps);
    let cells = (built.sim.grid.nx * built.sim.grid.ny) as f64;
    let stepped = (built.sim.steps - resumed_from) as f64;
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
    row.set("resumed_from_step", resumed_from);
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
    let table = Table::from_rows(std::slice::from_ref(&row))?;
    write_parquet(&table, &dir.join("summary.parquet"))?;
    crate::campaign::store::write_done_marker(dir, &id)?;
    let _ = std::fs::remove_dir_all(ckpt_dir(dir));
    Ok((
        match failure {
            Some(e) => Outcome::Unstable(e, row),
            None => Outcome::Finished(row),
        },
        cost,
    ))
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
