//! Charts on x–y axes: line/point series (optionally log-scaled), the parity scatter of
//! predictions against targets, and category maps (one colour and marker per class).

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::axis::{Axis, extent, format_value, padded};
use super::colormap::{CategoryKind, category_or_palette, infer_kind, known_names, palette};
use super::{
    Corner, Image, Layout, LegendEntry, MARKERS, Marker, Result, Series, SeriesStyle, build_chart,
    corner_origin, draw_err, draw_legend, draw_marker, draw_title, free_corner, input_err,
    legend_size, no_data, render,
};

const CHART_SIZE: (u32, u32) = (1200, 800);
const MARGIN_FRACTION: f64 = 0.04;

/// A series as drawn: runs of accepted points, its legend entry, whether lines join them,
/// and the labelled points.
type Drawn = (
    Vec<Vec<(f64, f64)>>,
    LegendEntry,
    bool,
    Vec<((f64, f64), String)>,
);

/// Tick count for an axis `px` pixels long with labels about `per` pixels apart.
fn tick_count(px: u32, per: u32) -> usize {
    (px / per).clamp(3, 10) as usize
}

/// Axes fitted to the accepted points of `xs`/`ys` pairs, with small margins.
fn fitted_axes<'a>(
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

pub(super) fn render_line_plot(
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

pub(super) fn render_line_plot_panels(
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

/// [`render_line_plot`] at `size` with the y tick-label area at least `min_y_area`
/// pixels wide; also returns the y tick-label area used.
#[allow(clippy::too_many_arguments)]
pub(super) fn render_line_plot_sized(
    path: &Path,
    (size, min_y_area): ((u32, u32), u32),
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
    log_y: bool,
) -> Result<(Image, u32)> {
    for s in series {
        if s.xs.len() != s.ys.len() {
            return Err(input_err(
                path,
                format!(
                    "series `{}` has {} x values but {} y values",
                    s.name,
                    s.xs.len(),
                    s.ys.len()
                ),
            ));
        }
    }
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

    // Drawable runs of each series, its legend entry, and sample points (axis fractions)
    // along everything drawn, to keep the legend off the data.
    let mut drawn: Vec<Drawn> = Vec::new();
    let mut samples: Vec<(f64, f64)> = Vec::new();
    for (k, s) in series.iter().enumerate() {
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for (&a, &b) in s.xs.iter().zip(&s.ys) {
            if x.accepts(a) && y.accepts(b) {
                runs.last_mut().expect("non-empty").push((a, b));
            } else if !runs.last().expect("non-empty").is_empty() {
                runs.push(Vec::new());
            }
        }
        runs.retain(|r| !r.is_empty());
        let draws_line = matches!(s.style, SeriesStyle::Line | SeriesStyle::LinePoints);
        let draws_points = matches!(s.style, SeriesStyle::Points | SeriesStyle::LinePoints);
        let frac = |p: &(f64, f64)| (x.fraction(p.0), y.fraction(p.1));
        for run in &runs {
            samples.extend(run.iter().map(frac));
            if draws_line {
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
        // Keep the legend off the point labels too (text runs right of and above a point).
        for (p, text) in &labelled {
            let (fx, fy) = (x.fraction(p.0), y.fraction(p.1));
            let w = f64::from(super::text_width(text, 15.0) + 10) / f64::from(guess.0);
            let h = 22.0 / f64::from(guess.1);
            samples.extend((0..=6).map(|k| (fx + w * f64::from(k) / 6.0, fy + h)));
        }
        if !runs.is_empty() {
            drawn.push((runs, entry, draws_line, labelled));
        }
    }
    let legend: Vec<LegendEntry> = drawn
        .iter()
        .map(|d| d.1.clone())
        .filter(|e| !e.label.is_empty())
        .collect();
    let legend_px = legend_size(&legend);
    let widened = |mut l: Layout| {
        l.y_area = l.y_area.max(min_y_area);
        l
    };
    let inside = widened(Layout::new(None, &y, 0));
    let corner = free_corner(inside.plot_for_size(size), legend_px, &samples);
    let layout = match (legend.is_empty(), corner) {
        (false, None) => widened(Layout::new(None, &y, (legend_px.0 + 12) as u32)),
        _ => inside,
    };
    let plot_px = layout.plot_for_size(size);
    let x = Axis::new(x.lo, x.hi, x.log, tick_count(plot_px.0, 130));

    render(path, size, |root| {
        draw_title(root, path, title, None)?;
        let chart = build_chart(
            root,
            path,
            &layout,
            x.clone(),
            y.clone(),
            x_label,
            y_label,
            true,
        )?;
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        for (runs, entry, draws_line, _) in &drawn {
            if *draws_line {
                let style = entry.color.stroke_width(3);
                for run in runs {
                    let px: Vec<(i32, i32)> = run.iter().map(|p| chart.backend_coord(p)).collect();
                    root.draw(&PathElement::new(px, style))
                        .map_err(|e| draw_err(path, e))?;
                }
            }
            if let Some((kind, r)) = entry.marker {
                for p in runs.iter().flatten() {
                    draw_marker(root, path, chart.backend_coord(p), kind, r, entry.color)?;
                }
            }
        }
        // Point labels last, so that no marker covers them.
        for (_, entry, _, labelled) in &drawn {
            let r = entry.marker.map_or(4, |m| m.1);
            for (p, text) in labelled {
                let (px, py) = chart.backend_coord(p);
                super::draw_text(
                    root,
                    path,
                    text,
                    (px + r + 4, py - r - 2),
                    15.0,
                    RGBColor(40, 40, 40),
                    (HPos::Left, VPos::Bottom),
                    true,
                )?;
            }
        }
        let origin = match corner {
            Some(c) => {
                let (dx, dy) = corner_origin(plot_px, c, legend_px);
                (xr.start + dx, yr.start + dy)
            }
            None => (xr.end + 16, yr.start),
        };
        draw_legend(root, path, origin, &legend)
    })
    .map(|image| (image, layout.y_area))
}

/// Coefficient of determination of `predictions` against `targets` over the finite
/// pairs; `None` when fewer than two pairs or the targets do not vary.
pub(super) fn r_squared(targets: &[f64], predictions: &[f64]) -> Option<f64> {
    let pairs: Vec<(f64, f64)> = targets
        .iter()
        .zip(predictions)
        .filter(|(t, p)| t.is_finite() && p.is_finite())
        .map(|(t, p)| (*t, *p))
        .collect();
    if pairs.len() < 2 {
        return None;
    }
    let mean = pairs.iter().map(|p| p.0).sum::<f64>() / pairs.len() as f64;
    let ss_tot: f64 = pairs.iter().map(|p| (p.0 - mean).powi(2)).sum();
    let ss_res: f64 = pairs.iter().map(|p| (p.0 - p.1).powi(2)).sum();
    (ss_tot > 0.0).then(|| 1.0 - ss_res / ss_tot)
}

/// Parity plot: predictions (y) against targets (x) on equal axes with the y = x line;
/// the subtitle gives R², RMSE and the number of finite pairs.
pub fn scatter_parity(
    path: &Path,
    title: &str,
    targets: &[f64],
    predictions: &[f64],
) -> Result<()> {
    render_scatter_parity(path, title, targets, predictions)?.save_png(path)
}

pub(super) fn render_scatter_parity(
    path: &Path,
    title: &str,
    targets: &[f64],
    predictions: &[f64],
) -> Result<Image> {
    if targets.len() != predictions.len() {
        return Err(input_err(
            path,
            format!(
                "{} targets but {} predictions",
                targets.len(),
                predictions.len()
            ),
        ));
    }
    let pairs: Vec<(f64, f64)> = targets
        .iter()
        .zip(predictions)
        .filter(|(t, p)| t.is_finite() && p.is_finite())
        .map(|(t, p)| (*t, *p))
        .collect();
    let all: Vec<f64> = pairs.iter().flat_map(|p| [p.0, p.1]).collect();
    let (lo, hi) =
        extent(&all, false).ok_or_else(|| no_data(path, "no finite (target, prediction) pair"))?;
    let (lo, hi) = padded(lo, hi, false, MARGIN_FRACTION);
    let n = pairs.len();
    let rmse = (pairs.iter().map(|p| (p.0 - p.1).powi(2)).sum::<f64>() / n as f64).sqrt();
    let r2 = r_squared(targets, predictions).map_or("n/a".to_string(), |r| format!("{r:.4}"));
    let subtitle = format!("R² = {r2}    RMSE = {}    n = {n}", format_value(rmse));
    // Square plotting area.
    let plot_px = 720;
    let probe = Axis::new(lo, hi, false, tick_count(plot_px, 90));
    let layout = Layout::new(Some(&subtitle), &probe, 0);
    let size = layout.size_for_plot(plot_px, plot_px);
    let (x, y) = (probe.clone(), probe);
    render(path, size, |root| {
        draw_title(root, path, title, Some(&subtitle))?;
        let mut chart = build_chart(root, path, &layout, x, y, "target", "prediction", true)?;
        let plot = chart.plotting_area().get_pixel_range();
        let ideal = RGBColor(90, 90, 90);
        let inset = 0.003 * (hi - lo);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(lo + inset, lo + inset), (hi - inset, hi - inset)],
                10,
                6,
                ideal.stroke_width(2),
            ))
            .map_err(|e| draw_err(path, e))?;
        let dot = palette(0).mix(0.7).filled();
        for p in &pairs {
            root.draw(&Circle::new(chart.backend_coord(p), 4, dot))
                .map_err(|e| draw_err(path, e))?;
        }
        let legend = [
            LegendEntry {
                label: "y = x".into(),
                color: ideal,
                line: Some(2),
                dashed: true,
                marker: None,
            },
            LegendEntry {
                label: "cases".into(),
                color: palette(0),
                line: None,
                dashed: false,
                marker: Some((Marker::Circle, 4)),
            },
        ];
        let (dx, dy) = corner_origin((plot_px, plot_px), Corner::LowerRight, legend_size(&legend));
        draw_legend(root, path, (plot.0.start + dx, plot.1.start + dy), &legend)
    })
}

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
pub(super) fn category_styles(categories: &[&str]) -> Vec<(RGBColor, Marker)> {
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

pub(super) fn render_category_map(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64, String)],
    log_x: bool,
    log_y: bool,
) -> Result<Image> {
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
    // The legend goes to the right of the plot: maps fill their whole area.
    let probe: Vec<LegendEntry> = categories
        .iter()
        .map(|c| LegendEntry {
            label: format!("{c} (0000)"),
            color: palette(0),
            line: None,
            dashed: false,
            marker: Some((Marker::Circle, 6)),
        })
        .collect();
    let side = (legend_size(&probe).0 + 12) as u32;
    let guess = Layout::new(None, &Axis::new(0.0, 1.0, false, 5), side).plot_for_size(CHART_SIZE);
    let (x, y) = fitted_axes(points.iter().map(|(a, b, _)| (a, b)), log_x, log_y, guess)
        .ok_or_else(|| no_data(path, "no point with drawable coordinates"))?;
    // Rows of a map (a few distinct y values, e.g. one per L) are labelled at their values.
    let mut y = y;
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
    let layout = Layout::new(None, &y, side);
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
    render(path, CHART_SIZE, |root| {
        draw_title(root, path, title, None)?;
        let chart = build_chart(
            root,
            path,
            &layout,
            x.clone(),
            y.clone(),
            x_label,
            y_label,
            true,
        )?;
        let plot = chart.plotting_area().get_pixel_range();
        let mut legend = Vec::new();
        for (cat, (color, kind)) in &shown {
            let mut count = 0;
            for p in accepted.iter().filter(|p| p.2 == *cat) {
                draw_marker(
                    root,
                    path,
                    chart.backend_coord(&(p.0, p.1)),
                    *kind,
                    6,
                    *color,
                )?;
                count += 1;
            }
            let name = if cat.is_empty() { "(none)" } else { cat };
            legend.push(LegendEntry {
                label: format!("{name} ({count})"),
                color: *color,
                line: None,
                dashed: false,
                marker: Some((*kind, 6)),
            });
        }
        draw_legend(root, path, (plot.0.end + 16, plot.1.start), &legend)
    })
}
