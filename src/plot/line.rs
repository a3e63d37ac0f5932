//! Line charts: named series drawn as lines, points or both on optionally log-scaled
//! axes, with the legend in the corner that covers no data; and stacked panels of them.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::kit::axis::{Axis, extent, padded};
use super::kit::canvas::{Image, Root, draw_err};
use super::kit::colormap::palette;
use super::kit::layout::{Chart, Frame, Layout, chart_figure};
use super::kit::legend::{
    Corner, LegendEntry, corner_origin, draw_legend, free_corner, legend_size,
};
use super::kit::marks::{MARKERS, draw_marker};
use super::kit::text::{draw_text, text_width};
use super::{Result, Series, SeriesStyle, input_err, no_data};

pub(crate) const CHART_SIZE: (u32, u32) = (1200, 800);
pub(crate) const MARGIN_FRACTION: f64 = 0.04;
/// Size of the text labelling single points.
const POINT_LABEL_SIZE: f64 = 15.0;

/// A series as drawn: runs of accepted points, its legend entry, whether lines join them,
/// and the labelled points.
struct Drawn {
    runs: Vec<Vec<(f64, f64)>>,
    entry: LegendEntry,
    line: bool,
    labelled: Vec<((f64, f64), String)>,
}

/// Tick count for an axis `px` pixels long with labels about `per` pixels apart.
pub(crate) fn tick_count(px: u32, per: u32) -> usize {
    (px / per).clamp(3, 10) as usize
}

/// Axes fitted to the accepted points of `xs`/`ys` pairs, with small margins.
pub(crate) fn fitted_axes<'a>(
    pairs: impl Iterator<Item = (&'a f64, &'a f64)> + Clone,
    log_x: bool,
    log_y: bool,
    plot_px: (u32, u32),
) -> Option<(Axis, Axis)> {
    let ok = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!log_x || x > 0.0) && (!log_y || y > 0.0)
    };
    let xs: Vec<f64> = pairs
        .clone()
        .filter(|(x, y)| ok(**x, **y))
        .map(|(x, _)| *x)
        .collect();
    let ys: Vec<f64> = pairs
        .filter(|(x, y)| ok(**x, **y))
        .map(|(_, y)| *y)
        .collect();
    let (x0, x1) = extent(&xs, log_x)?;
    let (y0, y1) = extent(&ys, log_y)?;
    let (x0, x1) = padded(x0, x1, log_x, MARGIN_FRACTION);
    let (y0, y1) = padded(y0, y1, log_y, MARGIN_FRACTION);
    Some((
        Axis::new(x0, x1, log_x, tick_count(plot_px.0, 130)),
        Axis::new(y0, y1, log_y, tick_count(plot_px.1, 80)),
    ))
}

/// Line chart of `series` (lines, points or both), legend placed in the emptiest corner.
/// `log_x` / `log_y` select log10 axes (non-positive values are then skipped). NaN breaks
/// a line. Errors: mismatched lengths, or no drawable point at all.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
    log_y: bool,
) -> Result<()> {
    render_line_plot(path, title, x_label, y_label, series, log_x, log_y)?.save_png(path)
}

pub(crate) fn render_line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
    log_y: bool,
) -> Result<Image> {
    let area = (CHART_SIZE, 0);
    render_line_plot_sized(path, area, title, x_label, y_label, series, log_x, log_y)
        .map(|(image, _)| image)
}

/// Line charts stacked vertically, one panel per `(y_label, series)` (title on the top
/// panel, x label on every panel), each 1200 × 560 pixels; e.g. a time series and a
/// second quantity of different units below it. Errors as for [`line_plot`], per panel.
pub fn line_plot_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[(String, Vec<Series>)],
    log_x: bool,
) -> Result<()> {
    render_line_plot_panels(path, title, x_label, panels, log_x)?.save_png(path)
}

pub(crate) fn render_line_plot_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[(String, Vec<Series>)],
    log_x: bool,
) -> Result<Image> {
    if panels.is_empty() {
        return Err(no_data(path, "no panel"));
    }
    let size = (CHART_SIZE.0, 560);
    // Draw once to learn each panel's tick-label width, then again with the widest, so
    // that the plotting areas (and x axes) line up.
    let draw = |min_y_area: u32| -> Result<Vec<(Image, u32)>> {
        panels
            .iter()
            .enumerate()
            .map(|(k, (y_label, series))| {
                let t = if k == 0 { title } else { "" };
                let area = (size, min_y_area);
                render_line_plot_sized(path, area, t, x_label, y_label, series, log_x, false)
            })
            .collect()
    };
    let mut images = draw(0)?;
    let widest = images.iter().map(|i| i.1).max().unwrap_or(0);
    if images.iter().any(|i| i.1 != widest) {
        images = draw(widest)?;
    }
    let mut rgb = Vec::new();
    let mut height = 0;
    for (img, _) in images {
        height += img.height;
        rgb.extend_from_slice(&img.rgb);
    }
    Ok(Image {
        width: size.0,
        height,
        rgb,
    })
}

/// Every series must have as many x values as y values.
fn check_lengths(path: &Path, series: &[Series]) -> Result<()> {
    match series.iter().find(|s| s.xs.len() != s.ys.len()) {
        Some(s) => Err(input_err(
            path,
            format!(
                "series `{}` has {} x values but {} y values",
                s.name,
                s.xs.len(),
                s.ys.len()
            ),
        )),
        None => Ok(()),
    }
}

/// Runs of the points of `s` that both axes accept (a rejected point breaks the run).
fn accepted_runs(s: &Series, x: &Axis, y: &Axis) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (&a, &b) in s.xs.iter().zip(&s.ys) {
        if x.accepts(a) && y.accepts(b) {
            runs.last_mut().expect("non-empty").push((a, b));
        } else if !runs.last().expect("non-empty").is_empty() {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// Sample points (axis fractions) along `runs`: the points, and if `line` the segments
/// between them, so that the legend keeps off everything drawn.
fn run_samples(runs: &[Vec<(f64, f64)>], x: &Axis, y: &Axis, line: bool) -> Vec<(f64, f64)> {
    let frac = |p: &(f64, f64)| (x.fraction(p.0), y.fraction(p.1));
    let mut samples = Vec::new();
    for run in runs {
        samples.extend(run.iter().map(frac));
        if line {
            for w in run.windows(2) {
                let (a, b) = (frac(&w[0]), frac(&w[1]));
                let n = ((b.0 - a.0).hypot(b.1 - a.1) / 0.005).ceil().min(400.0) as usize;
                samples.extend((1..n).map(|i| {
                    let t = i as f64 / n as f64;
                    (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                }));
            }
        }
    }
    samples
}

/// How series `k` is drawn, and the samples (axis fractions) it covers, including its
/// point labels (text runs right of and above a point); `guess` is the plot size in pixels.
fn plan_series(
    k: usize,
    s: &Series,
    (x, y): (&Axis, &Axis),
    guess: (u32, u32),
) -> (Drawn, Vec<(f64, f64)>) {
    let runs = accepted_runs(s, x, y);
    let draws_line = matches!(s.style, SeriesStyle::Line | SeriesStyle::LinePoints);
    let draws_points = matches!(s.style, SeriesStyle::Points | SeriesStyle::LinePoints);
    let mut samples = run_samples(&runs, x, y, draws_line);
    let color = s.color.map_or(palette(k), |(r, g, b)| RGBColor(r, g, b));
    let r = if draws_line { 5 } else { 4 };
    let entry = LegendEntry {
        label: s.name.clone(),
        color,
        line: draws_line.then_some(3),
        dashed: false,
        marker: draws_points.then_some(s.marker.unwrap_or((MARKERS[k % MARKERS.len()], r))),
    };
    let labelled: Vec<((f64, f64), String)> =
        s.xs.iter()
            .zip(&s.ys)
            .zip(&s.labels)
            .filter(|((a, b), _)| x.accepts(**a) && y.accepts(**b))
            .map(|((a, b), l)| ((*a, *b), l.clone()))
            .collect();
    for (p, text) in &labelled {
        let (fx, fy) = (x.fraction(p.0), y.fraction(p.1));
        let w = f64::from(text_width(text, POINT_LABEL_SIZE) + 10) / f64::from(guess.0);
        let h = 22.0 / f64::from(guess.1);
        samples.extend((0..=6).map(|k| (fx + w * f64::from(k) / 6.0, fy + h)));
    }
    let drawn = Drawn {
        runs,
        entry,
        line: draws_line,
        labelled,
    };
    (drawn, samples)
}

/// Where the legend goes: the layout (widened to `min_y_area`, with a side panel when no
/// corner is free) and the corner (`None`: beside the plot).
fn place_legend(
    size: (u32, u32),
    y: &Axis,
    min_y_area: u32,
    legend: &[LegendEntry],
    samples: &[(f64, f64)],
) -> (Layout, Option<Corner>) {
    let legend_px = legend_size(legend);
    let widened = |mut l: Layout| {
        l.y_area = l.y_area.max(min_y_area);
        l
    };
    let inside = widened(Layout::new(None, y, 0));
    let corner = free_corner(inside.plot_for_size(size), legend_px, samples);
    let layout = match (legend.is_empty(), corner) {
        (false, None) => widened(Layout::new(None, y, (legend_px.0 + 12) as u32)),
        _ => inside,
    };
    (layout, corner)
}

/// [`render_line_plot`] at `size` with the y tick-label area at least `min_y_area`
/// pixels wide; also returns the y tick-label area used.
#[allow(clippy::too_many_arguments)]
pub(crate) fn render_line_plot_sized(
    path: &Path,
    (size, min_y_area): ((u32, u32), u32),
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
    log_y: bool,
) -> Result<(Image, u32)> {
    check_lengths(path, series)?;
    let pairs = series.iter().flat_map(|s| s.xs.iter().zip(&s.ys));
    let guess = Layout::new(None, &Axis::new(0.0, 1.0, false, 5), 0).plot_for_size(size);
    let (x, y) = fitted_axes(pairs, log_x, log_y, guess).ok_or_else(|| {
        let what = if log_x || log_y {
            "no finite positive points for the log axes"
        } else {
            "no finite points"
        };
        no_data(path, what)
    })?;
    let mut drawn: Vec<Drawn> = Vec::new();
    let mut samples: Vec<(f64, f64)> = Vec::new();
    for (k, s) in series.iter().enumerate() {
        let (d, covered) = plan_series(k, s, (&x, &y), guess);
        samples.extend(covered);
        if !d.runs.is_empty() {
            drawn.push(d);
        }
    }
    let legend: Vec<LegendEntry> = drawn
        .iter()
        .map(|d| d.entry.clone())
        .filter(|e| !e.label.is_empty())
        .collect();
    let (layout, corner) = place_legend(size, &y, min_y_area, &legend, &samples);
    let plot_px = layout.plot_for_size(size);
    let x = Axis::new(x.lo, x.hi, x.log, tick_count(plot_px.0, 130));
    let frame = Frame {
        size,
        title,
        subtitle: None,
        layout,
        x,
        y,
        x_label,
        y_label,
        grid: true,
    };
    chart_figure(path, &frame, |root, chart| {
        draw_runs(root, path, chart, &drawn)?;
        draw_point_labels(root, path, chart, &drawn)?;
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let origin = match corner {
            Some(c) => {
                let (dx, dy) = corner_origin(plot_px, c, legend_size(&legend));
                (xr.start + dx, yr.start + dy)
            }
            None => (xr.end + 16, yr.start),
        };
        draw_legend(root, path, origin, &legend)
    })
    .map(|image| (image, layout.y_area))
}

/// Each series' lines, then its markers.
fn draw_runs(root: &Root<'_>, path: &Path, chart: &Chart<'_, '_>, drawn: &[Drawn]) -> Result<()> {
    for d in drawn {
        if d.line {
            let style = d.entry.color.stroke_width(3);
            for run in &d.runs {
                let px: Vec<(i32, i32)> = run.iter().map(|p| chart.backend_coord(p)).collect();
                root.draw(&PathElement::new(px, style))
                    .map_err(|e| draw_err(path, e))?;
            }
        }
        if let Some((kind, r)) = d.entry.marker {
            for p in d.runs.iter().flatten() {
                draw_marker(root, path, chart.backend_coord(p), kind, r, d.entry.color)?;
            }
        }
    }
    Ok(())
}

/// Point labels, drawn last so that no marker covers them.
fn draw_point_labels(
    root: &Root<'_>,
    path: &Path,
    chart: &Chart<'_, '_>,
    drawn: &[Drawn],
) -> Result<()> {
    let ink = RGBColor(40, 40, 40);
    let anchor = (HPos::Left, VPos::Bottom);
    for d in drawn {
        let r = d.entry.marker.map_or(4, |m| m.1);
        for (p, text) in &d.labelled {
            let (px, py) = chart.backend_coord(p);
            let at = (px + r + 4, py - r - 2);
            draw_text(root, path, text, at, POINT_LABEL_SIZE, ink, anchor, true)?;
        }
    }
    Ok(())
}
