//! Figures straight from tables (the library side of `ibsweep plot`): a regime map of a
//! categorical column over a numeric one, a response surface of one column over two
//! others, the time series of one case, and x–y profiles (columns against any column, from
//! several tables). `data` reads the tables into plain vectors; this module titles and
//! draws them. A column that is not in the table is an error naming it and listing the
//! columns that are.

use std::path::Path;

use anyhow::{Result, bail};
use polars::prelude::DataFrame;

pub use super::data::{
    ProfileSpec, RegimeSpec, SurfaceSpec, label_column, numeric_column, quantity_label,
    read_case_series, resolve_series_column,
};
use super::data::{
    case_panels, case_series_title, profile_series, profile_y_label, regime_points, scene_prefix,
    surface_points,
};
use super::{category_map, line_plot, line_plot_panels, response_surface};
use crate::output::frame;

/// Regime map of `table` into `out` (PNG).
pub fn regime_map(table: &DataFrame, source: &str, spec: &RegimeSpec, out: &Path) -> Result<()> {
    let (points, y_label) = regime_points(table, source, spec)?;
    let scene = scene_prefix(table);
    let title = spec.title.clone().unwrap_or_else(|| match &spec.by {
        Some(by) => format!("{scene}{} over {}, a row per {by}", spec.class, spec.x),
        None => format!("{scene}{} over {}", spec.class, spec.x),
    });
    let log_y = spec.log_y && spec.by.is_some();
    let x_label = quantity_label(&spec.x);
    category_map(out, &title, &x_label, &y_label, &points, spec.log_x, log_y)?;
    Ok(())
}

/// Response surface of `table` into `out` (PNG).
pub fn surface(table: &DataFrame, source: &str, spec: &SurfaceSpec, out: &Path) -> Result<()> {
    let points = surface_points(table, source, spec)?;
    let title = spec.title.clone().unwrap_or_else(|| {
        format!(
            "{}{} over {} × {}",
            scene_prefix(table),
            spec.z,
            spec.x,
            spec.y
        )
    });
    let (xl, yl, zl) = (
        quantity_label(&spec.x),
        quantity_label(&spec.y),
        quantity_label(&spec.z),
    );
    response_surface(out, &title, &xl, &yl, &zl, &points, spec.log_x, spec.log_y)?;
    Ok(())
}

/// Time series of one case into `out` (PNG): the `y` columns against `t` in one panel,
/// and the `y2` columns (if any) in a second panel below it.
pub fn case_series(case: &Path, y: &[String], y2: &[String], out: &Path) -> Result<()> {
    let (table, source) = read_case_series(case)?;
    if y.is_empty() {
        bail!(
            "{source}: name at least one column with --y (columns: {})",
            frame::column_names(&table).join(", ")
        );
    }
    let panels = case_panels(&table, &source, [y, y2])?;
    let title = case_series_title(case);
    line_plot_panels(out, &title, "t (dimensionless)", &panels, false)?;
    Ok(())
}

/// Line chart into `out` (PNG) of the `spec.y` columns against `spec.x` from each table in
/// `files` (Parquet, or CSV if the name ends in .csv), rows in file order. A legend entry per
/// file and column: `label: column`, or just the label when there is one column. A column
/// missing from a file is an error naming the file and the column and listing the columns.
pub fn profile_plot(files: &[std::path::PathBuf], spec: &ProfileSpec, out: &Path) -> Result<()> {
    let series = profile_series(files, spec)?;
    let y_label = profile_y_label(spec);
    let x_label = spec
        .x_label
        .clone()
        .unwrap_or_else(|| quantity_label(&spec.x));
    let title = spec
        .title
        .clone()
        .unwrap_or_else(|| format!("{} against {}", spec.y.join(", "), spec.x));
    line_plot(out, &title, &x_label, &y_label, &series, false, false)?;
    Ok(())
}
