//! The case's callbacks on the run loop ([`crate::sim::Run`]), peers of the stability guard:
//! gap tracking and sampling into the [`Recorder`], evolution frames, field snapshots,
//! progress reports and the checkpointer. They fill the [`CaseRecording`].

use super::recorder::Recorder;
use super::snapshots::FieldWriter;
use super::{CostInfo, checkpoint, id::RESULT_VERSION};
use crate::scene::SceneLayout;
use crate::sim::snapshot::Named;
use crate::sim::{Action, Callback, Context, End, Simulation};
use anyhow::{Context as _, Result};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What a case's callbacks fill while it runs.
pub struct CaseRecording {
    pub rec: Recorder,
    pub cost: CostInfo,
}

/// The smallest gaps since the last sample, after every step.
pub struct TrackGaps<'l>(pub &'l SceneLayout);

impl Callback<CaseRecording> for TrackGaps<'_> {
    fn call(&mut self, sim: &Simulation, s: &mut CaseRecording, _: &mut Context) -> Result<Action> {
        s.rec.track(sim, self.0);
        Ok(Action::Continue)
    }
}

/// One sample of every observable (and the initial state).
pub struct Sample<'l>(pub &'l SceneLayout);

impl Callback<CaseRecording> for Sample<'_> {
    fn initialize(&mut self, sim: &Simulation, s: &mut CaseRecording) -> Result<Action> {
        s.rec.sample(sim, self.0);
        Ok(Action::Continue)
    }

    fn call(&mut self, sim: &Simulation, s: &mut CaseRecording, _: &mut Context) -> Result<Action> {
        s.rec.sample(sim, self.0);
        Ok(Action::Continue)
    }
}

/// The bodies' shapes for the evolution figure (and the initial shapes).
pub struct Frame;

impl Callback<CaseRecording> for Frame {
    fn initialize(&mut self, sim: &Simulation, s: &mut CaseRecording) -> Result<Action> {
        s.rec.frame(sim);
        Ok(Action::Continue)
    }

    fn call(&mut self, sim: &Simulation, s: &mut CaseRecording, _: &mut Context) -> Result<Action> {
        s.rec.frame(sim);
        Ok(Action::Continue)
    }
}

/// Field snapshots (vorticity PNG, VTK) at the writer's own steps (and the initial state).
pub struct Fields<'w> {
    pub writer: &'w FieldWriter,
    pub total: u64,
}

impl Fields<'_> {
    fn write(&self, sim: &Simulation) -> Result<Action> {
        self.writer
            .write(sim)
            .with_context(|| format!("field snapshot at t = {}", sim.time()))?;
        Ok(Action::Continue)
    }
}

impl Callback<CaseRecording> for Fields<'_> {
    fn initialize(&mut self, sim: &Simulation, _: &mut CaseRecording) -> Result<Action> {
        self.write(sim)
    }

    fn call(
        &mut self,
        sim: &Simulation,
        _: &mut CaseRecording,
        ctx: &mut Context,
    ) -> Result<Action> {
        if self.writer.due(ctx.step, self.total) {
            self.write(sim)?;
        }
        Ok(Action::Continue)
    }
}

/// `report(step, total)` when due, and once more at the end (unless stopped on request).
pub struct Progress<F: FnMut(u64, u64)> {
    pub report: F,
    pub total: u64,
}

impl<F: FnMut(u64, u64)> Callback<CaseRecording> for Progress<F> {
    fn call(&mut self, sim: &Simulation, _: &mut CaseRecording, _: &mut Context) -> Result<Action> {
        (self.report)(sim.steps, self.total);
        Ok(Action::Continue)
    }

    fn finalize(&mut self, sim: &Simulation, _: &mut CaseRecording, end: &End) -> Result<()> {
        if matches!(end, End::Finished | End::Unstable(_)) {
            (self.report)(sim.steps, self.total);
        }
        Ok(())
    }
}

/// Writes a checkpoint when due and at least `every` of wall-clock time has passed since the
/// last one, and always when the run is stopped on request or by its wall-time limit.
pub struct Checkpointer<'d> {
    pub dir: PathBuf,
    /// The case id the checkpoints carry (plus a retry's tag).
    pub key: &'d str,
    pub every: Duration,
    pub last: Instant,
}

impl Checkpointer<'_> {
    fn save(&self, sim: &Simulation, s: &mut CaseRecording) -> Result<()> {
        let t0 = Instant::now();
        save(&self.dir, self.key, sim, &s.rec)?;
        s.cost.checkpoint_seconds += t0.elapsed().as_secs_f64();
        Ok(())
    }
}

impl Callback<CaseRecording> for Checkpointer<'_> {
    fn call(&mut self, sim: &Simulation, s: &mut CaseRecording, _: &mut Context) -> Result<Action> {
        if self.last.elapsed() >= self.every {
            self.save(sim, s)?;
            s.cost.checkpoints_written += 1;
            self.last = Instant::now();
        }
        Ok(Action::Continue)
    }

    fn finalize(&mut self, sim: &Simulation, s: &mut CaseRecording, end: &End) -> Result<()> {
        if matches!(end, End::Requested | End::WallTime) {
            self.save(sim, s)?;
        }
        Ok(())
    }
}

/// Save the simulation's snapshot and the recorder as one named checkpoint in `dir`.
pub fn save(dir: &Path, key: &str, sim: &Simulation, rec: &Recorder) -> Result<()> {
    let header = serde_json::json!({
        "case_id": key,
        "result_version": RESULT_VERSION,
        "steps": sim.steps,
        "time": sim.fluid_state.time,
        "bodies": sim.bodies.len(),
        "filaments": rec.shapes.len(),
    });
    let mut arrays = Named::new();
    // time and step count travel as raw f64 (JSON numbers need not round-trip exactly)
    sim.snapshot().to_named(&mut arrays);
    rec.to_named(&mut arrays);
    checkpoint::save_named(dir, sim.steps, &header, &arrays)
}
