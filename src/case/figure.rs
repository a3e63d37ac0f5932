//! The case's "evolution" figure: body shapes at a few times drawn on the channel.

use super::CaseSpec;
use super::recorder::Recorder;
use crate::scene::Built;
use std::path::Path;

pub fn evolution(
    path: &Path,
    spec: &CaseSpec,
    built: &Built,
    rec: &Recorder,
) -> anyhow::Result<()> {
    let g = &built.sim.grid;
    let title = format!("{} — {}", spec.scene, spec.id());
    crate::plot::shapes_on_channel(path, &title, g.lx, g.ly, &rec.frames)?;
    Ok(())
}
