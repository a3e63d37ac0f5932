//! The parity scatter: predictions against targets on equal axes with the y = x line, and
//! R², RMSE and the number of pairs in the subtitle.

use std::path::Path;

use plotters::prelude::*;

use super::kit::axis::{Axis, extent, format_value, padded};
use super::kit::canvas::{Image, draw_err};
use super::kit::colormap::palette;
use super::kit::layout::{Frame, Layout, chart_figure};
use super::kit::legend::{Corner, LegendEntry, corner_origin, draw_legend, legend_size};
use super::kit::marks::Marker;
use super::line::{MARGIN_FRACTION, tick_count};
use super::{Result, input_err, no_data};

/// Coefficient of determination of `predictions` against `targets` over the finite
/// pairs; `None` when fewer than two pairs or the targets do not vary.
pub(crate) fn r_squared(targets: &[f64], predictions: &[f64]) -> Option<f64> {
    let pairs = finite_pairs(targets, predictions);
    if pairs.len() < 2 {
        return None;
    }
    let mean = pairs.iter().map(|p| p.0).sum::<f64>() / pairs.len() as f64;
    let ss_tot: f64 = pairs.iter().map(|p| (p.0 - mean).powi(2)).sum();
    let ss_res: f64 = pairs.iter().map(|p| (p.0 - p.1).powi(2)).sum();
    (ss_tot > 0.0).then(|| 1.0 - ss_res / ss_tot)
}

/// The (target, prediction) pairs where both are finite.
fn finite_pairs(targets: &[f64], predictions: &[f64]) -> Vec<(f64, f64)> {
    targets
        .iter()
        .zip(predictions)
        .filter(|(t, p)| t.is_finite() && p.is_finite())
        .map(|(t, p)| (*t, *p))
        .collect()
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

pub(crate) fn render_scatter_parity(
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
    let pairs = finite_pairs(targets, predictions);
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
    let frame = Frame {
        size: layout.size_for_plot(plot_px, plot_px),
        title,
        subtitle: Some(&subtitle),
        layout,
        x: probe.clone(),
        y: probe,
        x_label: "target",
        y_label: "prediction",
        grid: true,
    };
    chart_figure(path, &frame, |root, chart| {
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
            LegendEntry::identity(ideal),
            LegendEntry::marker("cases", palette(0), (Marker::Circle, 4)),
        ];
        let (dx, dy) = corner_origin((plot_px, plot_px), Corner::LowerRight, legend_size(&legend));
        draw_legend(root, path, (plot.0.start + dx, plot.1.start + dy), &legend)
    })
}
