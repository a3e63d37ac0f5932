//! Category maps: labelled points on x–y axes, one colour and marker per category, with a
//! legend of the categories and their counts beside the plot.

use std::path::Path;

use plotters::prelude::*;

use super::kit::axis::Axis;
use super::kit::canvas::{Image, Root};
use super::kit::colormap::{CategoryKind, category_or_palette, infer_kind, known_names, palette};
use super::kit::layout::{Chart, Frame, Layout, chart_figure};
use super::kit::legend::{LegendEntry, draw_legend, legend_size};
use super::kit::marks::{MARKERS, Marker, draw_marker};
use super::line::{CHART_SIZE, fitted_axes};
use super::{Result, no_data};

/// Marker radius of a map's points.
const DOT: i32 = 6;

/// Scatter of labelled points, one colour and marker per category, legend with the count
/// of each category. Categories of a known kind (orbit classes, schemes, case states;
/// recognised from the names) keep their fixed colour and marker in every figure and are
/// listed in their fixed order; others take palette colours in first-seen order. Points
/// with a non-finite (or, on a log axis, non-positive) coordinate are skipped.
pub fn category_map(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64, String)],
    log_x: bool,
    log_y: bool,
) -> Result<()> {
    render_category_map(path, title, x_label, y_label, points, log_x, log_y)?.save_png(path)
}

/// Colour and marker of each category of `categories` (in legend order): fixed ones for a
/// known kind, palette ones by position otherwise.
pub(crate) fn category_styles(categories: &[&str]) -> Vec<(RGBColor, Marker)> {
    let kind: Option<CategoryKind> = infer_kind(categories);
    categories
        .iter()
        .enumerate()
        .map(|(k, c)| {
            // A known category keeps its marker too (its index in the fixed set).
            let slot = kind
                .and_then(|kd| known_names(kd).iter().position(|n| n == c))
                .unwrap_or(k);
            (
                category_or_palette(kind, c, k),
                MARKERS[slot % MARKERS.len()],
            )
        })
        .collect()
}

/// The categories of the points with finite coordinates: a known kind's in its fixed
/// order, others in first-seen order.
fn categories_of(points: &[(f64, f64, String)]) -> Vec<&str> {
    let mut categories: Vec<&str> = Vec::new();
    for (a, b, c) in points {
        if a.is_finite() && b.is_finite() && !categories.contains(&c.as_str()) {
            categories.push(c);
        }
    }
    if let Some(kind) = infer_kind(&categories) {
        let order = known_names(kind);
        categories.sort_by_key(|c| order.iter().position(|n| n == c).unwrap_or(order.len()));
    }
    categories
}

/// Width of the side panel for the legend (maps fill their whole plotting area).
fn legend_side(categories: &[&str]) -> u32 {
    let probe: Vec<LegendEntry> = categories
        .iter()
        .map(|c| LegendEntry::marker(format!("{c} (0000)"), palette(0), (Marker::Circle, DOT)))
        .collect();
    (legend_size(&probe).0 + 12) as u32
}

/// Rows of a map (a few distinct y values, e.g. one per L) are labelled at their values.
fn label_rows(mut y: Axis, points: &[(f64, f64, String)]) -> Axis {
    let mut rows: Vec<f64> = points
        .iter()
        .map(|p| p.1)
        .filter(|v| y.accepts(*v))
        .collect();
    rows.sort_by(f64::total_cmp);
    rows.dedup();
    if (2..=8).contains(&rows.len()) {
        y.bold = rows;
        y.light.clear();
    }
    y
}

pub(crate) fn render_category_map(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64, String)],
    log_x: bool,
    log_y: bool,
) -> Result<Image> {
    let categories = categories_of(points);
    let side = legend_side(&categories);
    let guess = Layout::new(None, &Axis::new(0.0, 1.0, false, 5), side).plot_for_size(CHART_SIZE);
    let (x, y) = fitted_axes(points.iter().map(|(a, b, _)| (a, b)), log_x, log_y, guess)
        .ok_or_else(|| no_data(path, "no point with drawable coordinates"))?;
    let y = label_rows(y, points);
    let accepted: Vec<&(f64, f64, String)> = points
        .iter()
        .filter(|(a, b, _)| x.accepts(*a) && y.accepts(*b))
        .collect();
    // Styles are fixed before unplotted categories are dropped, so that a colour does not
    // depend on which other categories a figure happens to show.
    let styles = category_styles(&categories);
    let shown: Vec<(&str, (RGBColor, Marker))> = categories
        .iter()
        .zip(styles)
        .filter(|(c, _)| accepted.iter().any(|p| p.2 == **c))
        .map(|(c, s)| (*c, s))
        .collect();
    let frame = Frame {
        size: CHART_SIZE,
        title,
        subtitle: None,
        layout: Layout::new(None, &y, side),
        x,
        y,
        x_label,
        y_label,
        grid: true,
    };
    chart_figure(path, &frame, |root, chart| {
        let legend = draw_categories(root, path, chart, &shown, &accepted)?;
        let plot = chart.plotting_area().get_pixel_range();
        draw_legend(root, path, (plot.0.end + 16, plot.1.start), &legend)
    })
}

/// The points of each shown category; returns the legend entries with their counts.
fn draw_categories(
    root: &Root<'_>,
    path: &Path,
    chart: &Chart<'_, '_>,
    shown: &[(&str, (RGBColor, Marker))],
    accepted: &[&(f64, f64, String)],
) -> Result<Vec<LegendEntry>> {
    let mut legend = Vec::new();
    for (cat, (color, kind)) in shown {
        let mut count = 0;
        for p in accepted.iter().filter(|p| p.2 == *cat) {
            let at = chart.backend_coord(&(p.0, p.1));
            draw_marker(root, path, at, *kind, DOT, *color)?;
            count += 1;
        }
        let name = if cat.is_empty() { "(none)" } else { cat };
        legend.push(LegendEntry::marker(
            format!("{name} ({count})"),
            *color,
            (*kind, DOT),
        ));
    }
    Ok(legend)
}
