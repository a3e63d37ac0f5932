//! VTK XML files for ParaView (ASCII, so they are easy to inspect and diff):
//!
//! * [`write_vtr`]: a `RectilinearGrid` (`.vtr`) with point and cell data, scalars or 2D
//!   vectors (written with three components, z = 0, as ParaView expects);
//! * [`write_polylines_vtp`]: `PolyData` (`.vtp`) with one polyline per body and a cell
//!   array `body` holding the body's index;
//! * [`write_pvd`]: a `Collection` (`.pvd`) that lists the files of each time step, so
//!   ParaView loads the whole series with its time values.
//!
//! Every file carries its time as a `TimeValue` field array. Numbers are written in the
//! shortest form that reads back to the same f64 (`1.5e-3`); files are written atomically.
//! The values are expected to be finite (a non-finite value is written as `NaN` / `inf`,
//! which not every VTK reader accepts).

use std::fmt::Write as _;
use std::path::Path;

use super::{OutputError, Result};

/// A named data array: one value per point (or cell), or a 2D vector as two components.
#[derive(Clone, Copy, Debug)]
pub enum VtkArray<'a> {
    Scalar(&'a str, &'a [f64]),
    Vector(&'a str, &'a [f64], &'a [f64]),
}

impl VtkArray<'_> {
    fn name(&self) -> &str {
        match self {
            VtkArray::Scalar(n, _) | VtkArray::Vector(n, _, _) => n,
        }
    }

    fn check_len(&self, want: usize, what: &str) -> Result<()> {
        let lens: Vec<usize> = match self {
            VtkArray::Scalar(_, a) => vec![a.len()],
            VtkArray::Vector(_, a, b) => vec![a.len(), b.len()],
        };
        if lens.iter().any(|&n| n != want) {
            return Err(OutputError::Column {
                column: self.name().to_string(),
                message: format!("{lens:?} values for {want} {what}"),
            });
        }
        Ok(())
    }
}

/// A 2D rectilinear grid in the plane z = 0: node coordinates `x` (nx + 1 values) and
/// `y` (ny + 1 values), point arrays of `(nx+1)·(ny+1)` values and cell arrays of
/// `nx·ny` values, both with x varying fastest.
#[derive(Clone, Debug)]
pub struct RectilinearGrid<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub time: f64,
    pub point_data: Vec<VtkArray<'a>>,
    pub cell_data: Vec<VtkArray<'a>>,
}

fn push_values(s: &mut String, values: impl Iterator<Item = f64>) {
    for (k, v) in values.enumerate() {
        s.push_str(if k % 6 == 0 { "\n          " } else { " " });
        let _ = write!(s, "{v:e}");
    }
    s.push_str("\n        ");
}

fn push_array(s: &mut String, array: &VtkArray<'_>) {
    match array {
        VtkArray::Scalar(name, a) => {
            let _ = write!(
                s,
                "        <DataArray type=\"Float64\" Name=\"{}\" format=\"ascii\">",
                xml_escape(name)
            );
            push_values(s, a.iter().copied());
        }
        VtkArray::Vector(name, a, b) => {
            let _ = write!(
                s,
                "        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" \
                    format=\"ascii\">",
                xml_escape(name)
            );
            push_values(s, a.iter().zip(b.iter()).flat_map(|(&x, &y)| [x, y, 0.0]));
        }
    }
    s.push_str("</DataArray>\n");
}

/// `<PointData …>` / `<CellData …>` with the first scalar and vector marked active.
fn push_data(s: &mut String, tag: &str, arrays: &[VtkArray<'_>]) {
    let mut attrs = String::new();
    if let Some(a) = arrays.iter().find(|a| matches!(a, VtkArray::Scalar(..))) {
        let _ = write!(attrs, " Scalars=\"{}\"", xml_escape(a.name()));
    }
    if let Some(a) = arrays.iter().find(|a| matches!(a, VtkArray::Vector(..))) {
        let _ = write!(attrs, " Vectors=\"{}\"", xml_escape(a.name()));
    }
    let _ = writeln!(s, "      <{tag}{attrs}>");
    for a in arrays {
        push_array(s, a);
    }
    let _ = writeln!(s, "      </{tag}>");
}

fn push_time(s: &mut String, time: f64) {
    let _ = writeln!(
        s,
        "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" \
            NumberOfTuples=\"1\" format=\"ascii\">{time:e}</DataArray>\n    </FieldData>"
    );
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    super::atomic_write_bytes(path, text.as_bytes())
}

/// Write `grid` as a VTK XML rectilinear grid (`.vtr`).
pub fn write_vtr(path: &Path, grid: &RectilinearGrid<'_>) -> Result<()> {
    if grid.x.len() < 2 || grid.y.len() < 2 {
        return Err(OutputError::Column {
            column: "coordinates".into(),
            message: format!(
                "need at least 2 node coordinates each way, got {} × {}",
                grid.x.len(),
                grid.y.len()
            ),
        });
    }
    let (nx, ny) = (grid.x.len() - 1, grid.y.len() - 1);
    for a in &grid.point_data {
        a.check_len((nx + 1) * (ny + 1), "points")?;
    }
    for a in &grid.cell_data {
        a.check_len(nx * ny, "cells")?;
    }
    let extent = format!("0 {nx} 0 {ny} 0 0");
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"RectilinearGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    let _ = writeln!(s, "  <RectilinearGrid WholeExtent=\"{extent}\">");
    push_time(&mut s, grid.time);
    let _ = writeln!(s, "    <Piece Extent=\"{extent}\">");
    push_data(&mut s, "PointData", &grid.point_data);
    push_data(&mut s, "CellData", &grid.cell_data);
    s.push_str("      <Coordinates>\n");
    for (name, values) in [("x", grid.x), ("y", grid.y), ("z", &[0.0][..])] {
        push_array(&mut s, &VtkArray::Scalar(name, values));
    }
    s.push_str("      </Coordinates>\n    </Piece>\n  </RectilinearGrid>\n</VTKFile>\n");
    write_text(path, &s)
}

/// Write `lines` (one polyline per body, points in the plane z = 0) as VTK XML poly data
/// (`.vtp`), with a cell array `body` = the index of each line. A body with a single
/// point is written as a one-point polyline.
pub fn write_polylines_vtp(path: &Path, time: f64, lines: &[Vec<[f64; 2]>]) -> Result<()> {
    let n_points: usize = lines.iter().map(Vec::len).sum();
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    s.push_str("  <PolyData>\n");
    push_time(&mut s, time);
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n_points}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" \
            NumberOfStrips=\"0\" NumberOfPolys=\"0\">",
        lines.len()
    );
    s.push_str("      <Points>\n");
    s.push_str("        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">");
    push_values(
        &mut s,
        lines.iter().flatten().flat_map(|p| [p[0], p[1], 0.0]),
    );
    s.push_str("</DataArray>\n      </Points>\n");
    s.push_str("      <CellData Scalars=\"body\">\n");
    s.push_str("        <DataArray type=\"Int32\" Name=\"body\" format=\"ascii\">");
    for k in 0..lines.len() {
        let _ = write!(s, " {k}");
    }
    s.push_str(" </DataArray>\n      </CellData>\n      <Lines>\n");
    s.push_str("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">");
    for k in 0..n_points {
        let _ = write!(s, " {k}");
    }
    s.push_str(" </DataArray>\n");
    s.push_str("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">");
    let mut end = 0;
    for l in lines {
        end += l.len();
        let _ = write!(s, " {end}");
    }
    s.push_str(" </DataArray>\n      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    write_text(path, &s)
}

/// One file of a time step in a `.pvd` collection.
#[derive(Clone, Debug, PartialEq)]
pub struct PvdEntry {
    pub time: f64,
    /// Which data set of the step (0 = fluid grid, 1 = bodies …).
    pub part: usize,
    /// File name relative to the `.pvd` file.
    pub file: String,
}

/// Write a `.pvd` collection listing `entries` (sorted by time, then part).
pub fn write_pvd(path: &Path, entries: &[PvdEntry]) -> Result<()> {
    let mut sorted = entries.to_vec();
    sorted.sort_by(|a, b| a.time.total_cmp(&b.time).then(a.part.cmp(&b.part)));
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    s.push_str("  <Collection>\n");
    for e in &sorted {
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{:e}\" group=\"\" part=\"{}\" file=\"{}\"/>",
            e.time,
            e.part,
            xml_escape(&e.file)
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    write_text(path, &s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The text between `<DataArray … Name="name" …>` and `</DataArray>`, as numbers.
    fn array(text: &str, name: &str) -> Vec<f64> {
        let key = format!("Name=\"{name}\"");
        let at = text.find(&key).unwrap_or_else(|| panic!("no array {name}"));
        let start = at + text[at..].find('>').unwrap() + 1;
        let end = start + text[start..].find("</DataArray>").unwrap();
        text[start..end]
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect()
    }

    #[test]
    fn vtr_holds_extent_coordinates_and_arrays() {
        let dir = std::env::temp_dir().join(format!("ibsweep-vtk-{}", std::process::id()));
        let path = dir.join("f.vtr");
        let x = [0.0, 0.5, 1.0];
        let y = [0.0, 1.0 / 3.0];
        let p = [1.0, -2.5e-300];
        let (u, v) = ([1.0, 2.0], [3.0, 4.0]);
        let nodes: Vec<f64> = (0..6).map(f64::from).collect();
        let grid = RectilinearGrid {
            x: &x,
            y: &y,
            time: 0.25,
            point_data: vec![VtkArray::Scalar("psi", &nodes)],
            cell_data: vec![
                VtkArray::Vector("velocity", &u, &v),
                VtkArray::Scalar("pressure", &p),
            ],
        };
        write_vtr(&path, &grid).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("WholeExtent=\"0 2 0 1 0 0\""));
        assert!(text.contains("<CellData Scalars=\"pressure\" Vectors=\"velocity\">"));
        assert_eq!(
            array(&text, "y"),
            y.to_vec(),
            "coordinates round-trip exactly"
        );
        assert_eq!(array(&text, "pressure"), p.to_vec());
        assert_eq!(array(&text, "velocity"), vec![1.0, 3.0, 0.0, 2.0, 4.0, 0.0]);
        assert_eq!(array(&text, "TimeValue"), vec![0.25]);
        let bad = RectilinearGrid {
            cell_data: vec![VtkArray::Scalar("short", &p[..1])],
            ..grid
        };
        let err = write_vtr(&path, &bad).unwrap_err().to_string();
        assert!(err.contains("short"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn vtp_and_pvd() {
        let dir = std::env::temp_dir().join(format!("ibsweep-vtp-{}", std::process::id()));
        let path = dir.join("b.vtp");
        let lines = vec![
            vec![[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]],
            vec![[3.0, 1.0], [4.0, 1.0]],
        ];
        write_polylines_vtp(&path, 1.5, &lines).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("NumberOfPoints=\"5\""));
        assert!(text.contains("NumberOfLines=\"2\""));
        assert_eq!(array(&text, "offsets"), vec![3.0, 5.0]);
        assert_eq!(array(&text, "body"), vec![0.0, 1.0]);
        let pvd = dir.join("s.pvd");
        let e = |time: f64, part: usize, file: &str| PvdEntry {
            time,
            part,
            file: file.into(),
        };
        write_pvd(
            &pvd,
            &[
                e(1.0, 1, "b1.vtp"),
                e(0.5, 0, "f0.vtr"),
                e(1.0, 0, "f1.vtr"),
            ],
        )
        .unwrap();
        let text = std::fs::read_to_string(&pvd).unwrap();
        let files: Vec<&str> = text
            .lines()
            .filter_map(|l| l.split("file=\"").nth(1))
            .map(|r| r.trim_end_matches("\"/>"))
            .collect();
        assert_eq!(files, ["f0.vtr", "f1.vtr", "b1.vtp"]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
