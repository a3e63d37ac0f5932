//! Data for the figures from tables: columns as plain vectors (numbers or labels, with
//! errors that name the column and list the columns there are), axis labels with units,
//! and the inputs of each table figure (regime-map points, surface points, a case's
//! time-series panels, profile series). The drawing modules take only these vectors.
//! The tables are polars DataFrames, read by polars.

use std::path::Path;

use anyhow::{Context, Result, bail};

use crate::output::frame::{self, read_table};
use polars::prelude::DataFrame;

use super::Series;
use super::kit::colormap::body_color;

/// Axis label for a table column: the name and its unit — degrees, %, seconds, counts —
/// or "dimensionless" (the simulations are non-dimensional: lengths in channel heights).
pub fn quantity_label(column: &str) -> String {
    let unit = if column.ends_with("_deg") {
        "°"
    } else if column.ends_with("_pct") {
        "%"
    } else if column.ends_with("seconds") {
        "s"
    } else if column.ends_with("half_turns") {
        "half-turns"
    } else if column.ends_with("rotations") {
        "rotations"
    } else if column.ends_with("steps") || column.ends_with("_solves") || column == "retries" {
        "count"
    } else {
        "dimensionless"
    };
    format!("{column} ({unit})")
}

/// Column `name` as numbers (integers and booleans converted, missing → NaN), or an
/// error naming `source`, the column and the columns there are.
pub fn numeric_column(table: &DataFrame, source: &str, name: &str) -> Result<Vec<f64>> {
    missing_column(table, source, name)?;
    frame::f64_values(table, name).map_err(|e| anyhow::anyhow!("{source}: {e}"))
}

/// The error for a column `name` that `table` lacks: it names the column, suggests the
/// columns that end in `_<name>` (e.g. `f1_orbit_class` for `orbit_class`) and lists
/// every column.
fn missing_column(table: &DataFrame, source: &str, name: &str) -> Result<()> {
    if table.column(name).is_ok() {
        return Ok(());
    }
    let suffix = format!("_{name}");
    let names = frame::column_names(table);
    let near: Vec<&str> = names
        .iter()
        .map(String::as_str)
        .filter(|c| c.ends_with(&suffix))
        .collect();
    let hint = if near.is_empty() {
        String::new()
    } else {
        format!("; did you mean {}?", near.join(" or "))
    };
    bail!(
        "{source}: no column `{name}`{hint} (columns: {})",
        names.join(", ")
    )
}

/// Column `name` as text labels (numbers formatted, missing → `(missing)`).
pub fn label_column(table: &DataFrame, source: &str, name: &str) -> Result<Vec<String>> {
    missing_column(table, source, name)?;
    let missing = || "(missing)".to_string();
    if frame::is_text(table, name) {
        let v = frame::str_values(table, name).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
        return Ok(v.into_iter().map(|x| x.unwrap_or_else(missing)).collect());
    }
    let is_bool = table
        .column(name)
        .is_ok_and(|c| c.dtype() == &polars::prelude::DataType::Boolean);
    let v = frame::f64_values(table, name).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    // numbers as Rust prints them (1 for an integer 1, 0.5 for a float), bools as words
    Ok(v.into_iter()
        .map(|x| match x {
            x if x.is_nan() => missing(),
            x if is_bool => (x != 0.0).to_string(),
            x => x.to_string(),
        })
        .collect())
}

/// "scene: " when every row of `table` is of one scene (titles name it), else "".
pub fn scene_prefix(table: &DataFrame) -> String {
    let Ok(scenes) = label_column(table, "", "scene") else {
        return String::new();
    };
    match scenes.first() {
        Some(s) if scenes.iter().all(|t| t == s) => format!("{s}: "),
        _ => String::new(),
    }
}

/// The columns that `name` selects in a time-series table: the column itself, or else
/// every column that is `name` or `name_deg` after an optional filament prefix `fK_`
/// (so `theta` selects `theta_deg`, or `f1_theta_deg` and `f2_theta_deg`).
pub fn resolve_series_column(table: &DataFrame, source: &str, name: &str) -> Result<Vec<String>> {
    if table.column(name).is_ok() {
        return Ok(vec![name.to_string()]);
    }
    let deg = format!("{name}_deg");
    let names = frame::column_names(table);
    let matches: Vec<String> = names
        .iter()
        .map(String::as_str)
        .filter(|c| {
            let base = match c.split_once('_') {
                Some((p, rest))
                    if p.len() > 1
                        && p.starts_with('f')
                        && p[1..].chars().all(|d| d.is_ascii_digit()) =>
                {
                    rest
                }
                _ => c,
            };
            base == name || base == deg
        })
        .map(String::from)
        .collect();
    if matches.is_empty() {
        bail!(
            "{source}: no column `{name}` (columns: {})",
            names.join(", ")
        );
    }
    Ok(matches)
}

/// The time-series table of a case: `CASE_DIR/timeseries.parquet`, or the file itself if
/// `case` is a file (Parquet or CSV). Returns the table and the name of its source.
pub fn read_case_series(case: &Path) -> Result<(DataFrame, String)> {
    let file = if case.is_dir() {
        crate::folder::timeseries_path(case)
    } else {
        case.to_path_buf()
    };
    if !file.exists() {
        bail!(
            "{}: no time series here (expected {}; is this a finished case folder?)",
            case.display(),
            file.display()
        );
    }
    let table = read_table(&file).with_context(|| format!("reading {}", file.display()))?;
    Ok((table, file.display().to_string()))
}

/// Whether two series are equal to within 1e-9 of their scale at every finite point.
pub(crate) fn coincide(a: &[f64], b: &[f64]) -> bool {
    let scale = a
        .iter()
        .chain(b)
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-300);
    a.len() == b.len()
        && a.iter().zip(b).any(|(x, y)| x.is_finite() && y.is_finite())
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.is_nan() && y.is_nan() || (x - y).abs() <= 1e-9 * scale)
}

/// The body (0-based) a column belongs to by its `fK_` prefix, for its fixed colour.
pub(crate) fn body_of_column(col: &str) -> Option<usize> {
    let (p, _) = col.split_once('_')?;
    let k: usize = p.strip_prefix('f')?.parse().ok()?;
    k.checked_sub(1)
}

/// `label: column` names' shared unit axis label: one column gives its name and unit;
/// several give "value (their units)" (a list of column names makes an unreadable axis
/// label; the legend names them).
fn shared_quantity_label(names: &[String]) -> String {
    match names {
        [one] => quantity_label(one),
        many => {
            let mut units: Vec<String> = Vec::new();
            for n in many {
                let l = quantity_label(n);
                let u = l[n.len()..].trim().trim_matches(['(', ')']).to_string();
                if !units.contains(&u) {
                    units.push(u);
                }
            }
            format!("value ({})", units.join(", "))
        }
    }
}

/// What a regime map shows.
#[derive(Clone, Debug, Default)]
pub struct RegimeSpec {
    /// Numeric column along x.
    pub x: String,
    /// Categorical column (colour and marker).
    pub class: String,
    /// Optional grouping column: one row of points per group value (numeric groups at
    /// their value on the y axis, text groups at their index in first-seen order).
    pub by: Option<String>,
    pub log_x: bool,
    pub log_y: bool,
    pub title: Option<String>,
}

/// A point of a category map: x, y and its category.
pub type LabelledPoint = (f64, f64, String);

/// The points of a regime map (x, row, class) and the y-axis label: one row per value of
/// `spec.by` (numeric values at their value, text ones at their first-seen index), or a
/// single row at 0.
pub fn regime_points(
    table: &DataFrame,
    source: &str,
    spec: &RegimeSpec,
) -> Result<(Vec<LabelledPoint>, String)> {
    let xs = numeric_column(table, source, &spec.x)?;
    let classes = label_column(table, source, &spec.class)?;
    let (ys, y_label) = match &spec.by {
        None => (vec![0.0; xs.len()], String::new()),
        Some(by) => match frame::f64_values(table, by) {
            Ok(v) => (v, quantity_label(by)),
            Err(_) => text_rows(&label_column(table, source, by)?, by),
        },
    };
    let points = xs
        .iter()
        .zip(&ys)
        .zip(classes)
        .map(|((&x, &y), c)| (x, y, c))
        .collect();
    Ok((points, y_label))
}

/// Rows for text values of `by`: each value's first-seen index, and the key as the label.
fn text_rows(labels: &[String], by: &str) -> (Vec<f64>, String) {
    let mut seen: Vec<&str> = Vec::new();
    let ys = labels
        .iter()
        .map(|l| match seen.iter().position(|s| s == l) {
            Some(k) => k as f64,
            None => {
                seen.push(l);
                (seen.len() - 1) as f64
            }
        })
        .collect();
    let key: Vec<String> = seen
        .iter()
        .enumerate()
        .map(|(k, s)| format!("{k} = {s}"))
        .collect();
    (ys, format!("{by} ({})", key.join(", ")))
}

/// What a response surface shows.
#[derive(Clone, Debug, Default)]
pub struct SurfaceSpec {
    pub x: String,
    pub y: String,
    pub z: String,
    pub log_x: bool,
    pub log_y: bool,
    pub title: Option<String>,
}

/// The (x, y, z) points of a response surface.
pub fn surface_points(
    table: &DataFrame,
    source: &str,
    spec: &SurfaceSpec,
) -> Result<Vec<(f64, f64, f64)>> {
    let xs = numeric_column(table, source, &spec.x)?;
    let ys = numeric_column(table, source, &spec.y)?;
    let zs = numeric_column(table, source, &spec.z)?;
    Ok(xs
        .iter()
        .zip(&ys)
        .zip(&zs)
        .map(|((&x, &y), &z)| (x, y, z))
        .collect())
}

/// The panels of a case's time series: one per non-empty column list of `lists`, each a
/// y label and a line per column against `t` (a body's columns in its fixed colour).
pub fn case_panels(
    table: &DataFrame,
    source: &str,
    lists: [&[String]; 2],
) -> Result<Vec<(String, Vec<Series>)>> {
    let t = numeric_column(table, source, "t")?;
    let mut panels = Vec::new();
    for names in lists.into_iter().filter(|n| !n.is_empty()) {
        let mut series: Vec<Series> = Vec::new();
        let mut labels = Vec::new();
        for name in names {
            for col in resolve_series_column(table, source, name)? {
                let values = numeric_column(table, source, &col)?;
                series.push(case_line(&series, &col, t.clone(), values));
                labels.push(col);
            }
        }
        panels.push((panel_label(labels), series));
    }
    Ok(panels)
}

/// The line of column `col`; two bodies moving alike would hide one line under the other
/// (`earlier` lines), so the legend says so.
fn case_line(earlier: &[Series], col: &str, t: Vec<f64>, values: Vec<f64>) -> Series {
    let same_as = earlier
        .iter()
        .find(|s| coincide(&s.ys, &values))
        .map(|s| s.name.clone());
    let legend = match same_as {
        Some(other) => format!("{col} (coincides with {other})"),
        None => col.to_string(),
    };
    let line = Series::line(&legend, t, values);
    match body_of_column(col) {
        Some(b) => {
            let c = body_color(b);
            line.with_color((c.0, c.1, c.2))
        }
        None => line,
    }
}

/// Columns of several bodies share one quantity: name it once (f1_theta_deg and
/// f2_theta_deg → "theta_deg (°)"; the legend tells the bodies apart).
fn panel_label(labels: Vec<String>) -> String {
    let mut names: Vec<String> = Vec::new();
    for l in labels {
        let base = match l.split_once('_') {
            Some((p, rest)) if body_of_column(&format!("{p}_")).is_some() => rest.to_string(),
            _ => l,
        };
        if !names.contains(&base) {
            names.push(base);
        }
    }
    shared_quantity_label(&names)
}

/// The title of a case's time series: the physics part of its case title from case.json
/// (a campaign's case), else its scene from summary.parquet and its folder name.
pub fn case_series_title(case: &Path) -> String {
    let case_name = case
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let scene = case
        .is_dir()
        .then(|| read_table(&crate::folder::summary_path(case)).ok())
        .flatten()
        .and_then(|s| label_column(&s, "", "scene").ok())
        .and_then(|v| v.into_iter().next());
    let spec = case
        .is_dir()
        .then(|| std::fs::read_to_string(crate::folder::case_record_path(case)).ok())
        .flatten()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| {
            let params: crate::scene::Params = serde_json::from_value(v["params"].clone()).ok()?;
            Some((v["scene"].as_str()?.to_string(), params))
        });
    match (spec, scene) {
        (Some((scene, params)), _) => {
            // The physics part of the case title (grid and step are in case.json).
            let full = super::titles::case_title(&scene, &params);
            let physics = full.split(" · ").next().unwrap_or(&full).to_string();
            format!("time series of {physics}")
        }
        (None, Some(s)) => format!("{s} {case_name}: time series"),
        (None, None) => format!("{case_name}: time series"),
    }
}

/// What an x–y profile chart shows: the `y` columns against the `x` column of each file.
#[derive(Clone, Debug, Default)]
pub struct ProfileSpec {
    /// Column along x, e.g. `y` for a velocity profile u(y), or `Re`.
    pub x: String,
    /// Columns drawn against it, e.g. `u_crest` and `u_trough`.
    pub y: Vec<String>,
    /// One legend label per file; empty: each file's stem (with its folder if two share one).
    pub labels: Vec<String>,
    /// Mark the data points as well as joining them.
    pub points: bool,
    pub title: Option<String>,
    /// Axis labels (defaults: the x column, and the y columns joined by commas).
    pub x_label: Option<String>,
    pub y_label: Option<String>,
}

/// The series of a profile chart: the `spec.y` columns against `spec.x` of each file,
/// labelled `label: column` (or just the label for one column).
pub fn profile_series(files: &[std::path::PathBuf], spec: &ProfileSpec) -> Result<Vec<Series>> {
    if files.is_empty() || spec.y.is_empty() {
        bail!("name at least one table and one column to draw (--y)");
    }
    if !spec.labels.is_empty() && spec.labels.len() != files.len() {
        bail!(
            "{} labels for {} files: give one --label per file, or none",
            spec.labels.len(),
            files.len()
        );
    }
    let labels = file_labels(files, &spec.labels);
    let mut series = Vec::new();
    for (file, label) in files.iter().zip(labels) {
        let source = file.display().to_string();
        let table = read_table(file).with_context(|| format!("reading {source}"))?;
        let xs = numeric_column(&table, &source, &spec.x)?;
        for col in &spec.y {
            let ys = numeric_column(&table, &source, col)?;
            let entry = if spec.y.len() == 1 {
                label.clone()
            } else {
                format!("{label}: {col}")
            };
            series.push(if spec.points {
                Series::line_points(&entry, xs.clone(), ys)
            } else {
                Series::line(&entry, xs.clone(), ys)
            });
        }
    }
    Ok(series)
}

/// One legend label per file: the given `labels`, else each file's stem (with its folder
/// when two files share a stem).
fn file_labels(files: &[std::path::PathBuf], labels: &[String]) -> Vec<String> {
    let name = |f: &Path, with_dir: bool| {
        let stem = f.file_stem().map(|s| s.to_string_lossy().to_string());
        let dir = f.parent().and_then(|d| d.file_name());
        match (with_dir, dir) {
            (true, Some(d)) => format!("{}/{}", d.to_string_lossy(), stem.unwrap_or_default()),
            _ => stem.unwrap_or_default(),
        }
    };
    let stems: Vec<String> = files.iter().map(|f| name(f, false)).collect();
    let unique = stems
        .iter()
        .all(|s| stems.iter().filter(|t| *t == s).count() == 1);
    files
        .iter()
        .enumerate()
        .map(|(k, file)| match labels.get(k) {
            Some(l) => l.clone(),
            None if unique => stems[k].clone(),
            None => name(file, true),
        })
        .collect()
}

/// The y-axis label of a profile chart: the given one, or the columns' shared unit.
pub fn profile_y_label(spec: &ProfileSpec) -> String {
    spec.y_label
        .clone()
        .unwrap_or_else(|| shared_quantity_label(&spec.y))
}
