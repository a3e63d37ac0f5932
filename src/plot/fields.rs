//! Figures in the physical plane at equal aspect ratio: body shapes in the channel over
//! time ("evolution" figure) and heatmaps of grid fields with a colour bar, optionally
//! with contour lines of a node field (vorticity with stream-function lines).

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::axis::{Axis, extent, format_value};
use super::colormap::{MISSING, diverging, time_ramp};
use super::contour::{NodeField, contour_segments};
use super::{
    Image, LEGEND_SIZE, Layout, Result, Root, TICK_SIZE, build_chart, draw_err, draw_text,
    draw_title, input_err, no_data, render,
};

/// Target image width for physical-plane figures.
const FIGURE_WIDTH: u32 = 1200;
/// Largest plotting-area height.
const MAX_PLOT_HEIGHT: u32 = 900;
/// Up to this many frames are listed in a legend; more get a colour bar.
const MAX_LEGEND_FRAMES: usize = 8;

/// Axes over `[x0, x1] × [y0, y1]` at equal aspect ratio, with the plot size in pixels.
/// The plot is `FIGURE_WIDTH` wide (less the margins) unless that makes it taller than
/// `MAX_PLOT_HEIGHT`; if it would be lower than `min_h` the y range is widened.
fn equal_aspect(
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    side: u32,
    min_h: u32,
) -> (Axis, Axis, Layout, (u32, u32)) {
    let probe_y = Axis::new(y0, y1, false, 5);
    let layout = Layout::new(None, &probe_y, side);
    let (xspan, yspan) = (x1 - x0, y1 - y0);
    let horiz = layout.left + layout.y_area + layout.right + layout.side;
    let mut pw = FIGURE_WIDTH.saturating_sub(horiz).max(200);
    let mut ph = (f64::from(pw) * yspan / xspan).round() as u32;
    if ph > MAX_PLOT_HEIGHT {
        ph = MAX_PLOT_HEIGHT;
        pw = ((f64::from(ph) * xspan / yspan).round() as u32).max(120);
    }
    let ph = ph.max(min_h);
    // Make the scales exactly equal: widen whichever range is short.
    let scale = (f64::from(pw) / xspan).min(f64::from(ph) / yspan);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (hx, hy) = (0.5 * f64::from(pw) / scale, 0.5 * f64::from(ph) / scale);
    let x = Axis::new(cx - hx, cx + hx, false, ((pw / 130) as usize).clamp(3, 10));
    let y = Axis::new(cy - hy, cy + hy, false, ((ph / 80) as usize).clamp(2, 8));
    let layout = Layout::new(None, &y, side);
    (x, y, layout, (pw, ph))
}

/// Pixel rectangle (absolute) of the plotting area for `layout` and plot size.
fn plot_rect(layout: &Layout, (pw, ph): (u32, u32)) -> (i32, i32, i32, i32) {
    let x0 = (layout.left + layout.y_area) as i32;
    let y0 = (layout.title + layout.top) as i32;
    (x0, y0, x0 + pw as i32, y0 + ph as i32)
}

/// Split a body polyline into runs of finite points.
pub(super) fn finite_runs(points: &[[f64; 2]]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for p in points {
        if p[0].is_finite() && p[1].is_finite() {
            runs.last_mut().expect("non-empty").push((p[0], p[1]));
        } else if !runs.last().expect("non-empty").is_empty() {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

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

pub(super) fn render_shapes_on_channel(
    path: &Path,
    title: &str,
    lx: f64,
    ly: f64,
    frames: &[(f64, Vec<Vec<[f64; 2]>>)],
) -> Result<Image> {
    if !(lx.is_finite() && ly.is_finite() && lx > 0.0 && ly > 0.0) {
        return Err(input_err(
            path,
            format!("channel size must be positive, got {lx} × {ly}"),
        ));
    }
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
    let times: Vec<f64> = frames.iter().map(|f| f.0).collect();
    let (t0, t1) = extent(&times, false).unwrap_or((0.0, 0.0));
    let tnorm = |t: f64| if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.5 };
    let use_legend = frames.len() <= MAX_LEGEND_FRAMES;
    let side = if frames.is_empty() {
        0
    } else if use_legend {
        190
    } else {
        170
    };
    let min_h = if use_legend {
        (frames.len() as u32 * 30 + 40).max(150)
    } else {
        220
    };
    let (x, y, layout, plot_px) =
        equal_aspect((x0 - pad, x1 + pad), (y0 - pad, y1 + pad), side, min_h);
    let size = layout.size_for_plot(plot_px.0, plot_px.1);
    let rect = plot_rect(&layout, plot_px);

    render(path, size, |root| {
        draw_title(root, path, title, None)?;
        let mut chart = build_chart(root, path, &layout, x.clone(), y.clone(), "x", "y", true)?;
        let de = |e| draw_err(path, e);
        // Walls: grey bands with hatching, solid wall lines; dashed periodic ends.
        let band = RGBColor(215, 215, 215).filled();
        let hatch = RGBColor(120, 120, 120).stroke_width(1);
        for (lo, hi) in [(-wall, 0.0), (ly, ly + wall)] {
            chart
                .draw_series(std::iter::once(Rectangle::new([(0.0, lo), (lx, hi)], band)))
                .map_err(de)?;
            let step = wall;
            let mut xs = 0.0;
            let mut lines = Vec::new();
            while xs + wall <= lx + 1e-12 {
                lines.push(PathElement::new(vec![(xs, lo), (xs + wall, hi)], hatch));
                xs += step;
            }
            chart.draw_series(lines).map_err(de)?;
        }
        let wall_line = BLACK.stroke_width(3);
        for yw in [0.0, ly] {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, yw), (lx, yw)],
                    wall_line,
                )))
                .map_err(de)?;
        }
        let end = BLACK.mix(0.45).stroke_width(1);
        for xe in [0.0, lx] {
            chart
                .draw_series(DashedLineSeries::new(vec![(xe, 0.0), (xe, ly)], 8, 6, end))
                .map_err(de)?;
        }
        // Bodies, in frame order (later frames on top).
        for (t, bodies) in frames {
            let color = time_ramp(tnorm(*t));
            let style = color.stroke_width(3);
            for body in bodies {
                for run in finite_runs(body) {
                    if run.len() == 1 {
                        chart
                            .draw_series(std::iter::once(Circle::new(run[0], 4, color.filled())))
                            .map_err(de)?;
                    } else {
                        chart
                            .draw_series(std::iter::once(PathElement::new(run, style)))
                            .map_err(de)?;
                    }
                }
            }
        }
        if frames.is_empty() {
            return Ok(());
        }
        let side_x = size.0 as i32 - side as i32 + 12;
        if use_legend {
            draw_time_legend(root, path, side_x, rect.1, frames, &tnorm)
        } else {
            let marks: Vec<f64> = times.iter().copied().filter(|t| t.is_finite()).collect();
            draw_colorbar(
                root,
                path,
                side_x,
                (rect.1, rect.3),
                (t0, t1),
                &|v| time_ramp(tnorm(v)),
                "time",
                &marks,
                None,
            )
        }
    })
}

/// Legend of frame times: a line sample in each frame's colour and "t = …".
fn draw_time_legend(
    root: &Root<'_>,
    path: &Path,
    x0: i32,
    y0: i32,
    frames: &[(f64, Vec<Vec<[f64; 2]>>)],
    tnorm: &dyn Fn(f64) -> f64,
) -> Result<()> {
    let de = |e| draw_err(path, e);
    draw_text(
        root,
        path,
        "time",
        (x0, y0),
        LEGEND_SIZE,
        BLACK,
        (HPos::Left, VPos::Top),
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
        draw_text(
            root,
            path,
            &label,
            (x0 + 44, yk),
            LEGEND_SIZE,
            BLACK,
            (HPos::Left, VPos::Center),
            true,
        )?;
    }
    Ok(())
}

/// A vertical colour bar at absolute pixel column `x0`, from `y0` (value `hi`) to `y1`
/// (value `lo`), with ticks, a title above it, optional tick marks at `marks` on its left
/// side and an optional note below it.
#[allow(clippy::too_many_arguments)]
pub(super) fn draw_colorbar(
    root: &Root<'_>,
    path: &Path,
    x0: i32,
    (y0, y1): (i32, i32),
    (lo, hi): (f64, f64),
    cmap: &dyn Fn(f64) -> RGBColor,
    label: &str,
    marks: &[f64],
    note: Option<&str>,
) -> Result<()> {
    let de = |e| draw_err(path, e);
    let bar_w = 26;
    let x0 = x0 + 8;
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    };
    let h = (y1 - y0).max(2);
    let value_at = |py: i32| hi - (hi - lo) * f64::from(py - y0) / f64::from(h);
    for py in y0..y1 {
        root.draw(&Rectangle::new(
            [(x0, py), (x0 + bar_w, py + 1)],
            cmap(value_at(py)).filled(),
        ))
        .map_err(de)?;
    }
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + bar_w, y1)],
        BLACK.stroke_width(1),
    ))
    .map_err(de)?;
    let y_of = |v: f64| y0 + ((hi - v) / (hi - lo) * f64::from(h)).round() as i32;
    let axis = Axis::new(lo, hi, false, ((h / 70) as usize).clamp(2, 8));
    for &v in &axis.bold {
        let py = y_of(v);
        root.draw(&PathElement::new(
            vec![(x0 + bar_w, py), (x0 + bar_w + 6, py)],
            BLACK.stroke_width(1),
        ))
        .map_err(de)?;
        let text = axis.label(v);
        draw_text(
            root,
            path,
            &text,
            (x0 + bar_w + 10, py),
            TICK_SIZE,
            BLACK,
            (HPos::Left, VPos::Center),
            true,
        )?;
    }
    for &m in marks {
        if (lo..=hi).contains(&m) {
            let py = y_of(m);
            root.draw(&PathElement::new(
                vec![(x0 - 7, py), (x0, py)],
                BLACK.stroke_width(2),
            ))
            .map_err(de)?;
        }
    }
    draw_text(
        root,
        path,
        label,
        (x0 + bar_w / 2, y0 - 10),
        LEGEND_SIZE,
        BLACK,
        (HPos::Center, VPos::Bottom),
        true,
    )?;
    if let Some(note) = note {
        let grey = RGBColor(70, 70, 70);
        draw_text(
            root,
            path,
            note,
            (x0 - 4, y1 + 14),
            TICK_SIZE - 4.0,
            grey,
            (HPos::Left, VPos::Top),
            true,
        )?;
    }
    Ok(())
}

/// Symmetric colour limit: the 99.5th percentile of |v| over finite values (so that a few
/// spikes, e.g. next to immersed boundaries, do not wash out the field), with the maximum.
fn color_limit(values: &[f64]) -> Option<(f64, f64)> {
    let mut mags: Vec<f64> = values
        .iter()
        .filter(|v| v.is_finite())
        .map(|v| v.abs())
        .collect();
    if mags.is_empty() {
        return None;
    }
    mags.sort_by(f64::total_cmp);
    let max = *mags.last().expect("non-empty");
    let k = ((mags.len() - 1) as f64 * 0.995).round() as usize;
    let lim = mags[k];
    let lim = if lim > 0.0 {
        lim
    } else if max > 0.0 {
        max
    } else {
        1.0
    };
    Some((lim, max))
}

/// Heatmap of a cell field on `[0, lx] × [0, ly]`: `values[j * nx + i]` fills cell
/// `[i·dx, (i+1)·dx] × [j·dy, (j+1)·dy]`. Diverging colour map (RdBu) symmetric about 0
/// with limit the 99.5th percentile of |value| (beyond it colours saturate; the colour
/// bar notes the maximum then); NaN cells grey. `overlays` (e.g. body polylines) are drawn
/// in black on top. Equal aspect ratio.
#[allow(clippy::too_many_arguments)]
pub fn field_heatmap(
    path: &Path,
    title: &str,
    nx: usize,
    ny: usize,
    lx: f64,
    ly: f64,
    values: &[f64],
    overlays: &[Vec<[f64; 2]>],
) -> Result<()> {
    render_field_heatmap(path, title, nx, ny, lx, ly, values, overlays)?.save_png(path)
}

#[allow(clippy::too_many_arguments)]
pub(super) fn render_field_heatmap(
    path: &Path,
    title: &str,
    nx: usize,
    ny: usize,
    lx: f64,
    ly: f64,
    values: &[f64],
    overlays: &[Vec<[f64; 2]>],
) -> Result<Image> {
    let picture = FieldPicture {
        title,
        nx,
        ny,
        lx,
        ly,
        values,
        label: "",
        contours: None,
        levels: &[],
        overlays,
    };
    render_field_picture(path, &picture)
}

/// A cell field as a heatmap with optional contour lines of a node field and body
/// polylines on top (see [`field_picture`]).
#[derive(Clone, Copy, Debug)]
pub struct FieldPicture<'a> {
    pub title: &'a str,
    /// Cells across and up; `values[j * nx + i]` fills cell `[i·dx, (i+1)·dx] × [j·dy, (j+1)·dy]`.
    pub nx: usize,
    pub ny: usize,
    pub lx: f64,
    pub ly: f64,
    pub values: &'a [f64],
    /// Title of the colour bar.
    pub label: &'a str,
    /// Field whose contour lines are drawn (thin dark grey), at `levels`.
    pub contours: Option<NodeField<'a>>,
    pub levels: &'a [f64],
    /// Polylines drawn in black on top (bodies).
    pub overlays: &'a [Vec<[f64; 2]>],
}

/// [`field_heatmap`] with contour lines: e.g. vorticity coloured (diverging, symmetric
/// limits) with stream-function lines and the bodies. Contours are clipped to nothing:
/// the node field should lie inside `[0, lx] × [0, ly]`.
pub fn field_picture(path: &Path, picture: &FieldPicture<'_>) -> Result<()> {
    render_field_picture(path, picture)?.save_png(path)
}

pub(super) fn render_field_picture(path: &Path, picture: &FieldPicture<'_>) -> Result<Image> {
    let FieldPicture {
        title,
        nx,
        ny,
        lx,
        ly,
        values,
        label,
        contours,
        levels,
        overlays,
    } = *picture;
    if nx == 0 || ny == 0 {
        return Err(input_err(
            path,
            format!("field grid must be non-empty, got {nx} × {ny}"),
        ));
    }
    if values.len() != nx * ny {
        return Err(input_err(
            path,
            format!("{} values for a {nx} × {ny} grid", values.len()),
        ));
    }
    if !(lx.is_finite() && ly.is_finite() && lx > 0.0 && ly > 0.0) {
        return Err(input_err(
            path,
            format!("domain size must be positive, got {lx} × {ly}"),
        ));
    }
    let (lim, max) = color_limit(values).ok_or_else(|| no_data(path, "no finite field value"))?;
    let note = (max > lim * 1.0001).then(|| format!("max |v| = {}", format_value(max)));
    let side = 170;
    let (x, y, layout, plot_px) = equal_aspect((0.0, lx), (0.0, ly), side, 60);
    let size = layout.size_for_plot(plot_px.0, plot_px.1);
    let rect = plot_rect(&layout, plot_px);
    let (dx, dy) = (lx / nx as f64, ly / ny as f64);

    render(path, size, |root| {
        draw_title(root, path, title, None)?;
        let mut chart = build_chart(root, path, &layout, x.clone(), y.clone(), "x", "y", false)?;
        let de = |e| draw_err(path, e);
        let (pw, ph) = (f64::from(plot_px.0), f64::from(plot_px.1));
        for py in rect.1..rect.3 {
            let yv = y.hi - (f64::from(py - rect.1) + 0.5) / ph * (y.hi - y.lo);
            let j = (yv / dy).floor();
            if !(0.0..ny as f64).contains(&j) {
                continue;
            }
            for px in rect.0..rect.2 {
                let xv = x.lo + (f64::from(px - rect.0) + 0.5) / pw * (x.hi - x.lo);
                let i = (xv / dx).floor();
                if !(0.0..nx as f64).contains(&i) {
                    continue;
                }
                let v = values[j as usize * nx + i as usize];
                let c = if v.is_finite() {
                    diverging(0.5 + 0.5 * v / lim)
                } else {
                    MISSING
                };
                root.draw_pixel((px, py), &c).map_err(de)?;
            }
        }
        let frame = chart.plotting_area().strip_coord_spec();
        frame
            .draw(&Rectangle::new(
                [(0, 0), (plot_px.0 as i32 - 1, plot_px.1 as i32 - 1)],
                BLACK.stroke_width(1),
            ))
            .map_err(de)?;
        if let Some(field) = contours {
            let line = RGBColor(40, 40, 40).mix(0.75).stroke_width(1);
            for &level in levels {
                let segments = contour_segments(&field, level);
                chart
                    .draw_series(
                        segments
                            .into_iter()
                            .map(|s| PathElement::new(vec![s[0], s[1]], line)),
                    )
                    .map_err(de)?;
            }
        }
        let style = BLACK.stroke_width(2);
        for body in overlays {
            for run in finite_runs(body) {
                if run.len() == 1 {
                    chart
                        .draw_series(std::iter::once(Circle::new(run[0], 3, BLACK.filled())))
                        .map_err(de)?;
                } else {
                    chart
                        .draw_series(std::iter::once(PathElement::new(run, style)))
                        .map_err(de)?;
                }
            }
        }
        let side_x = size.0 as i32 - side as i32 + 12;
        draw_colorbar(
            root,
            path,
            side_x,
            (rect.1, rect.3),
            (-lim, lim),
            &|v| diverging(0.5 + 0.5 * v / lim),
            label,
            &[],
            note.as_deref(),
        )
    })
}
