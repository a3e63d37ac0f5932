//! The channel figure: body shapes in the channel `[0, lx] × [0, ly]` over time, at equal
//! aspect ratio, coloured by time, with the walls and the periodic ends marked.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::kit::axis::{extent, format_value};
use super::kit::canvas::{Image, Root, draw_err};
use super::kit::colorbar::draw_colorbar;
use super::kit::colormap::time_ramp;
use super::kit::layout::{Chart, Frame, chart_figure, equal_aspect, plot_rect};
use super::kit::marks::draw_body;
use super::kit::text::{LEGEND_SIZE, draw_text};
use super::{Result, input_err};

/// Up to this many frames are listed in a legend; more get a colour bar.
const MAX_LEGEND_FRAMES: usize = 8;

/// Frames of body polylines: (time, points of every body).
type Frames = [(f64, Vec<Vec<[f64; 2]>>)];

/// The "evolution" figure: the channel `[0, lx] × [0, ly]` with its walls (hatched bands
/// below y = 0 and above y = ly; dashed lines mark the periodic ends), and each frame's
/// body polylines coloured by time (viridis, early = dark). Up to eight frames are listed
/// in a legend, more get a time colour bar with a tick per frame. Equal aspect ratio.
pub fn shapes_on_channel(
    path: &Path,
    title: &str,
    lx: f64,
    ly: f64,
    frames: &[(f64, Vec<Vec<[f64; 2]>>)],
) -> Result<()> {
    render_shapes_on_channel(path, title, lx, ly, frames)?.save_png(path)
}

/// An error unless the channel size is finite and positive.
pub(crate) fn check_channel(path: &Path, lx: f64, ly: f64) -> Result<()> {
    if lx.is_finite() && ly.is_finite() && lx > 0.0 && ly > 0.0 {
        Ok(())
    } else {
        Err(input_err(
            path,
            format!("channel size must be positive, got {lx} × {ly}"),
        ))
    }
}

/// The window shown: the channel with its walls, grown to every body point, padded.
fn channel_window(lx: f64, ly: f64, frames: &Frames) -> ((f64, f64), (f64, f64)) {
    let wall = 0.05 * ly;
    let bx: Vec<f64> = frames
        .iter()
        .flat_map(|f| f.1.iter().flatten().map(|p| p[0]))
        .collect();
    let by: Vec<f64> = frames
        .iter()
        .flat_map(|f| f.1.iter().flatten().map(|p| p[1]))
        .collect();
    let (mut x0, mut x1) = (0.0, lx);
    let (mut y0, mut y1) = (-wall, ly + wall);
    if let Some((a, b)) = extent(&bx, false) {
        x0 = f64::min(x0, a);
        x1 = f64::max(x1, b);
    }
    if let Some((a, b)) = extent(&by, false) {
        y0 = f64::min(y0, a);
        y1 = f64::max(y1, b);
    }
    let pad = 0.02 * (x1 - x0).max(y1 - y0);
    ((x0 - pad, x1 + pad), (y0 - pad, y1 + pad))
}

pub(crate) fn render_shapes_on_channel(
    path: &Path,
    title: &str,
    lx: f64,
    ly: f64,
    frames: &Frames,
) -> Result<Image> {
    check_channel(path, lx, ly)?;
    let times: Vec<f64> = frames.iter().map(|f| f.0).collect();
    let (t0, t1) = extent(&times, false).unwrap_or((0.0, 0.0));
    let tnorm = |t: f64| if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.5 };
    let use_legend = frames.len() <= MAX_LEGEND_FRAMES;
    let side = match (frames.is_empty(), use_legend) {
        (true, _) => 0,
        (false, true) => 190,
        (false, false) => 170,
    };
    let min_h = if use_legend {
        (frames.len() as u32 * 30 + 40).max(150)
    } else {
        220
    };
    let (wx, wy) = channel_window(lx, ly, frames);
    let (x, y, layout, plot_px) = equal_aspect(wx, wy, side, min_h);
    let size = layout.size_for_plot(plot_px.0, plot_px.1);
    let rect = plot_rect(&layout, plot_px);
    let frame = Frame {
        size,
        title,
        subtitle: None,
        layout,
        x,
        y,
        x_label: "x",
        y_label: "y",
        grid: true,
    };
    chart_figure(path, &frame, |root, chart| {
        draw_walls(chart, path, lx, ly, true)?;
        // Bodies, in frame order (later frames on top).
        for (t, bodies) in frames {
            for body in bodies {
                draw_body(chart, path, body, time_ramp(tnorm(*t)), (3, Some(4)))?;
            }
        }
        if frames.is_empty() {
            return Ok(());
        }
        let side_x = size.0 as i32 - side as i32 + 12;
        if use_legend {
            return draw_time_legend(root, path, (side_x, rect.1), frames, &tnorm);
        }
        let marks: Vec<f64> = times.iter().copied().filter(|t| t.is_finite()).collect();
        let cmap = |v| time_ramp(tnorm(v));
        let span = (rect.1, rect.3);
        draw_colorbar(
            root,
            path,
            side_x,
            span,
            (t0, t1),
            &cmap,
            "time",
            &marks,
            None,
        )
    })
}

/// The channel walls: grey bands below y = 0 and above y = ly (hatched if `hatch`), solid
/// wall lines, and dashed lines at the periodic ends.
pub(crate) fn draw_walls(
    chart: &mut Chart<'_, '_>,
    path: &Path,
    lx: f64,
    ly: f64,
    hatch: bool,
) -> Result<()> {
    let de = |e| draw_err(path, e);
    let wall = 0.05 * ly;
    let band = RGBColor(215, 215, 215).filled();
    let hatching = RGBColor(120, 120, 120).stroke_width(1);
    for (lo, hi) in [(-wall, 0.0), (ly, ly + wall)] {
        chart
            .draw_series(std::iter::once(Rectangle::new([(0.0, lo), (lx, hi)], band)))
            .map_err(de)?;
        if hatch {
            let mut xs = 0.0;
            let mut lines = Vec::new();
            while xs + wall <= lx + 1e-12 {
                lines.push(PathElement::new(vec![(xs, lo), (xs + wall, hi)], hatching));
                xs += wall;
            }
            chart.draw_series(lines).map_err(de)?;
        }
    }
    for yw in [0.0, ly] {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(0.0, yw), (lx, yw)],
                BLACK.stroke_width(3),
            )))
            .map_err(de)?;
    }
    let end = BLACK.mix(0.45).stroke_width(1);
    for xe in [0.0, lx] {
        chart
            .draw_series(DashedLineSeries::new(vec![(xe, 0.0), (xe, ly)], 8, 6, end))
            .map_err(de)?;
    }
    Ok(())
}

/// Legend of frame times: a line sample in each frame's colour and "t = …".
fn draw_time_legend(
    root: &Root<'_>,
    path: &Path,
    (x0, y0): (i32, i32),
    frames: &Frames,
    tnorm: &dyn Fn(f64) -> f64,
) -> Result<()> {
    let de = |e| draw_err(path, e);
    let anchor = (HPos::Left, VPos::Top);
    draw_text(
        root,
        path,
        "time",
        (x0, y0),
        LEGEND_SIZE,
        BLACK,
        anchor,
        true,
    )?;
    for (k, (t, _)) in frames.iter().enumerate() {
        let yk = y0 + 44 + 30 * k as i32;
        let color = time_ramp(tnorm(*t));
        root.draw(&PathElement::new(
            vec![(x0, yk), (x0 + 34, yk)],
            color.stroke_width(4),
        ))
        .map_err(de)?;
        let label = format!("t = {}", format_value(*t));
        let anchor = (HPos::Left, VPos::Center);
        draw_text(
            root,
            path,
            &label,
            (x0 + 44, yk),
            LEGEND_SIZE,
            BLACK,
            anchor,
            true,
        )?;
    }
    Ok(())
}
