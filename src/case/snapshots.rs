//! Field snapshots of one case (`ibsweep case … --fields png,vtk`): at chosen steps the
//! run loop hands the simulation to a [`FieldWriter`], which derives vorticity and stream
//! function ([`crate::observe::fields`]) and writes, into `<case dir>/fields/`:
//!
//! * `vorticity_t<time>.png`: vorticity heatmap (diverging, symmetric limits), 15
//!   stream-function contour lines and the bodies;
//! * `flow_t<time>.vtr`: the grid with cell-centre velocity (vector), pressure, vorticity
//!   and stream function, and the corner (point) values of vorticity and stream function;
//! * `bodies_t<time>.vtp`: one polyline per body;
//! * `fields.pvd`: the collection of every `.vtr`/`.vtp` in the folder, by time, which is
//!   the file to open in ParaView.
//!
//! `<time>` is the simulation time with six decimals, zero-padded (`000.500000`) so that
//! names sort by time. Writing a snapshot only reads the simulation: the numerics are
//! the same with and without it.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::observe::fields::FlowFields;
use crate::output::vtk::{
    PvdEntry, RectilinearGrid, VtkArray, write_polylines_vtp, write_pvd, write_vtr,
};
use crate::plot::contour::{NodeField, even_levels};
use crate::plot::{FieldPicture, field_picture};
use crate::sim::Simulation;

/// The accepted values of `--fields`.
pub const FIELD_FORMATS: &[&str] = &["png", "vtk"];

/// Number of stream-function contour levels in the PNG.
pub const PSI_LEVELS: usize = 15;

/// What to write and how often.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldOptions {
    pub png: bool,
    pub vtk: bool,
    /// Time between snapshots; `None`: at the case's evolution-figure frames (`frames`
    /// times evenly spread over the run, t = 0 and t_end included).
    pub interval: Option<f64>,
}

impl FieldOptions {
    /// Parse `--fields` (`png`, `vtk` or `png,vtk`) and `--field-interval`.
    pub fn parse(formats: &str, interval: Option<f64>) -> Result<FieldOptions> {
        let mut opts = FieldOptions {
            png: false,
            vtk: false,
            interval,
        };
        for f in formats.split(',').map(str::trim) {
            match f.to_ascii_lowercase().as_str() {
                "png" => opts.png = true,
                "vtk" => opts.vtk = true,
                _ => bail!(
                    "--fields: unknown field format `{f}`; accepted: {} (comma-separated, e.g. \
                        png,vtk)",
                    FIELD_FORMATS.join(", ")
                ),
            }
        }
        if let Some(dt) = interval
            && !(dt.is_finite() && dt > 0.0)
        {
            bail!("--field-interval: must be a positive time, got {dt}");
        }
        Ok(opts)
    }
}

/// `t` as used in file names: six decimals, zero-padded to three integer digits.
pub fn time_tag(t: f64) -> String {
    format!("t{t:010.6}")
}

/// When snapshots are taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cadence {
    /// Every this many steps, and at the last step.
    Every(u64),
    /// At the steps nearest to `k·total/n`, k = 0 … n (n + 1 snapshots over the run).
    Spread { n: u64, total: u64 },
}

/// Writes the snapshots of one case.
#[derive(Clone, Debug)]
pub struct FieldWriter {
    dir: PathBuf,
    opts: FieldOptions,
    cadence: Cadence,
    title: String,
}

impl FieldWriter {
    /// A writer into `<case_dir>/fields/`. With an interval, every `interval/dt` steps
    /// (rounded); otherwise at `frames` evenly spread times (the evolution figure's
    /// frame count; fewer than 2 means start and end only). `total` is the run's steps.
    pub fn new(
        case_dir: &Path,
        opts: &FieldOptions,
        dt: f64,
        total: u64,
        frames: usize,
        title: &str,
    ) -> FieldWriter {
        let cadence = match opts.interval {
            Some(t) => Cadence::Every(((t / dt).round() as u64).max(1)),
            None => Cadence::Spread {
                n: (frames.max(2) as u64 - 1).min(total.max(1)),
                total: total.max(1),
            },
        };
        FieldWriter {
            dir: case_dir.join("fields"),
            opts: opts.clone(),
            cadence,
            title: title.to_string(),
        }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn cadence(&self) -> Cadence {
        self.cadence
    }

    /// Whether a snapshot is due after step `step` of `total`.
    pub fn due(&self, step: u64, total: u64) -> bool {
        match self.cadence {
            Cadence::Every(every) => step.is_multiple_of(every) || step == total,
            Cadence::Spread { n, total } => {
                let at = |k: u64| (k as f64 * total as f64 / n as f64).round() as u64;
                let k = (step as f64 * n as f64 / total as f64).round() as u64;
                at(k) == step
            }
        }
    }

    /// Write the snapshot of `sim` now; returns the files written.
    pub fn write(&self, sim: &Simulation) -> Result<Vec<PathBuf>> {
        std::fs::create_dir_all(&self.dir)
            .with_context(|| format!("creating {}", self.dir.display()))?;
        let fields = FlowFields::of_simulation(sim);
        let bodies: Vec<Vec<[f64; 2]>> = sim.bodies.iter().map(|b| b.shape().to_vec()).collect();
        let tag = time_tag(fields.time);
        let mut written = Vec::new();
        if self.opts.png {
            let path = self.dir.join(format!("vorticity_{tag}.png"));
            write_png(&path, &self.title, &fields, &bodies)?;
            written.push(path);
        }
        if self.opts.vtk {
            let vtr = self.dir.join(format!("flow_{tag}.vtr"));
            write_flow_vtr(&vtr, &fields)?;
            let vtp = self.dir.join(format!("bodies_{tag}.vtp"));
            write_polylines_vtp(&vtp, fields.time, &bodies)?;
            let pvd = self.dir.join("fields.pvd");
            write_pvd(&pvd, &collection(&self.dir)?)?;
            written.extend([vtr, vtp, pvd]);
        }
        Ok(written)
    }
}

/// The vorticity picture of `fields` with stream-function lines and `bodies` (wrapped
/// into the periodic box, see [`wrap_periodic`]).
pub fn write_png(
    path: &Path,
    title: &str,
    fields: &FlowFields,
    bodies: &[Vec<[f64; 2]>],
) -> Result<()> {
    let g = &fields.grid;
    let (xs, ys) = (fields.node_x(), fields.node_y());
    let levels = even_levels(&fields.psi_nodes, PSI_LEVELS);
    let title = format!(
        "{title}: vorticity ω, {PSI_LEVELS} lines of ψ, t = {}",
        short_time(fields.time)
    );
    let wrapped: Vec<Vec<[f64; 2]>> = bodies.iter().flat_map(|b| wrap_periodic(b, g.lx)).collect();
    let picture = FieldPicture {
        title: &title,
        nx: g.nx,
        ny: g.ny,
        lx: g.lx,
        ly: g.ly,
        values: &fields.vorticity,
        label: "ω",
        contours: Some(NodeField {
            xs: &xs,
            ys: &ys,
            values: &fields.psi_nodes,
        }),
        levels: &levels,
        overlays: &wrapped,
    };
    field_picture(path, &picture)?;
    Ok(())
}

/// A body polyline with x wrapped into `[0, lx)` (x is periodic), split where it crosses
/// the periodic boundary, so that a body that has drifted out of the box is drawn where
/// the fluid sees it.
pub fn wrap_periodic(points: &[[f64; 2]], lx: f64) -> Vec<Vec<[f64; 2]>> {
    let mut runs: Vec<Vec<[f64; 2]>> = vec![Vec::new()];
    for p in points {
        let q = [p[0].rem_euclid(lx), p[1]];
        let last = runs.last_mut().expect("non-empty");
        if let Some(prev) = last.last()
            && (q[0] - prev[0]).abs() > 0.5 * lx
        {
            runs.push(vec![q]);
        } else {
            last.push(q);
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

fn short_time(t: f64) -> String {
    let s = format!("{t:.6}");
    let s = s.trim_end_matches('0');
    s.strip_suffix('.').unwrap_or(s).to_string()
}

/// The grid of `fields` as a `.vtr` (arrays named `velocity`, `pressure`, `vorticity`,
/// `psi` on cells and `vorticity`, `psi` on points).
pub fn write_flow_vtr(path: &Path, fields: &FlowFields) -> Result<()> {
    let (xs, ys) = (fields.node_x(), fields.node_y());
    let grid = RectilinearGrid {
        x: &xs,
        y: &ys,
        time: fields.time,
        point_data: vec![
            VtkArray::Scalar("psi", &fields.psi_nodes),
            VtkArray::Scalar("vorticity", &fields.vorticity_nodes),
        ],
        cell_data: vec![
            VtkArray::Vector("velocity", &fields.u, &fields.v),
            VtkArray::Scalar("pressure", &fields.pressure),
            VtkArray::Scalar("vorticity", &fields.vorticity),
            VtkArray::Scalar("psi", &fields.psi),
        ],
    };
    write_vtr(path, &grid)?;
    Ok(())
}

/// Every `flow_t*.vtr` (part 0) and `bodies_t*.vtp` (part 1) in `dir`, with the time
/// read from the name; so the collection also lists the snapshots of an earlier,
/// interrupted run of the same case.
fn collection(dir: &Path) -> Result<Vec<PvdEntry>> {
    let mut entries = Vec::new();
    for e in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let name = e?.file_name().to_string_lossy().to_string();
        for (prefix, ext, part) in [("flow_t", ".vtr", 0), ("bodies_t", ".vtp", 1)] {
            if let Some(t) = name
                .strip_prefix(prefix)
                .and_then(|r| r.strip_suffix(ext))
                .and_then(|t| t.parse::<f64>().ok())
            {
                entries.push(PvdEntry {
                    time: t,
                    part,
                    file: name.clone(),
                });
            }
        }
    }
    Ok(entries)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_parse_and_unknown_is_named() {
        let o = FieldOptions::parse("png,vtk", Some(0.5)).unwrap();
        assert!(o.png && o.vtk);
        let o = FieldOptions::parse("VTK", None).unwrap();
        assert!(!o.png && o.vtk);
        let e = FieldOptions::parse("png,jpeg", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`jpeg`") && e.contains("png, vtk"), "{e}");
        assert!(FieldOptions::parse("png", Some(-1.0)).is_err());
        assert_eq!(time_tag(0.5), "t000.500000");
        assert_eq!(time_tag(12.25), "t012.250000");
        assert_eq!(short_time(0.5), "0.5");
        assert_eq!(short_time(2.0), "2");
    }

    #[test]
    fn bodies_wrap_into_the_periodic_box() {
        let body = [[1.8, 0.1], [1.95, 0.2], [2.1, 0.3], [2.2, 0.4]];
        let runs = wrap_periodic(&body, 2.0);
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0], vec![[1.8, 0.1], [1.95, 0.2]]);
        assert!((runs[1][0][0] - 0.1).abs() < 1e-12 && runs[1].len() == 2);
        assert_eq!(wrap_periodic(&[[0.5, 0.5]], 2.0), vec![vec![[0.5, 0.5]]]);
    }

    #[test]
    fn cadence_spreads_snapshots_over_the_run() {
        let opts = FieldOptions::parse("png", None).unwrap();
        let w = FieldWriter::new(Path::new("/tmp"), &opts, 1e-4, 10_000, 7, "");
        let due: Vec<u64> = (0..=10_000).filter(|&s| w.due(s, 10_000)).collect();
        assert_eq!(due, [0, 1667, 3333, 5000, 6667, 8333, 10_000]);
        let opts = FieldOptions::parse("png", Some(0.25)).unwrap();
        let w = FieldWriter::new(Path::new("/tmp"), &opts, 1e-4, 9_000, 7, "");
        assert_eq!(w.cadence(), Cadence::Every(2500));
        let due: Vec<u64> = (1..=9_000).filter(|&s| w.due(s, 9_000)).collect();
        assert_eq!(due, [2500, 5000, 7500, 9000]);
    }
}
