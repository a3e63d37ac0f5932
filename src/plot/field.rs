//! Field pictures in the physical plane at equal aspect ratio: a heatmap of a cell field
//! with a colour bar, optionally with contour lines of a node field (vorticity with
//! stream-function lines) and the bodies on top.

use std::path::Path;

use plotters::prelude::*;

use super::contour::{NodeField, contour_segments};
use super::kit::axis::format_value;
use super::kit::canvas::{Image, Root, draw_err};
use super::kit::colorbar::draw_colorbar;
use super::kit::colormap::{MISSING, diverging};
use super::kit::layout::{Chart, Frame, chart_figure, equal_aspect, plot_rect};
use super::kit::marks::draw_body;
use super::{Result, input_err, no_data};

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
pub(crate) fn render_field_heatmap(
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

/// An error unless the grid is non-empty, `values` fill it and the domain is positive.
fn check_picture(path: &Path, p: &FieldPicture<'_>) -> Result<()> {
    let (nx, ny, lx, ly) = (p.nx, p.ny, p.lx, p.ly);
    if nx == 0 || ny == 0 {
        return Err(input_err(
            path,
            format!("field grid must be non-empty, got {nx} × {ny}"),
        ));
    }
    if p.values.len() != nx * ny {
        return Err(input_err(
            path,
            format!("{} values for a {nx} × {ny} grid", p.values.len()),
        ));
    }
    if !(lx.is_finite() && ly.is_finite() && lx > 0.0 && ly > 0.0) {
        return Err(input_err(
            path,
            format!("domain size must be positive, got {lx} × {ly}"),
        ));
    }
    Ok(())
}

pub(crate) fn render_field_picture(path: &Path, picture: &FieldPicture<'_>) -> Result<Image> {
    check_picture(path, picture)?;
    let (lim, max) =
        color_limit(picture.values).ok_or_else(|| no_data(path, "no finite field value"))?;
    let note = (max > lim * 1.0001).then(|| format!("max |v| = {}", format_value(max)));
    let side = 170;
    let (x, y, layout, plot_px) = equal_aspect((0.0, picture.lx), (0.0, picture.ly), side, 60);
    let size = layout.size_for_plot(plot_px.0, plot_px.1);
    let rect = plot_rect(&layout, plot_px);
    let frame = Frame {
        size,
        title: picture.title,
        subtitle: None,
        layout,
        x,
        y,
        x_label: "x",
        y_label: "y",
        grid: false,
    };
    chart_figure(path, &frame, |root, chart| {
        let de = |e| draw_err(path, e);
        draw_cells(root, path, &frame, rect, picture, lim)?;
        let area = chart.plotting_area().strip_coord_spec();
        area.draw(&Rectangle::new(
            [(0, 0), (plot_px.0 as i32 - 1, plot_px.1 as i32 - 1)],
            BLACK.stroke_width(1),
        ))
        .map_err(de)?;
        if let Some(field) = picture.contours {
            draw_contours(chart, path, &field, picture.levels)?;
        }
        for body in picture.overlays {
            draw_body(chart, path, body, BLACK, (2, Some(3)))?;
        }
        let side_x = size.0 as i32 - side as i32 + 12;
        let cmap = |v| diverging(0.5 + 0.5 * v / lim);
        let (span, label, note) = ((rect.1, rect.3), picture.label, note.as_deref());
        draw_colorbar(
            root,
            path,
            side_x,
            span,
            (-lim, lim),
            &cmap,
            label,
            &[],
            note,
        )
    })
}

/// Fill each pixel of the plotting area `rect` with the colour of the cell under its centre.
fn draw_cells(
    root: &Root<'_>,
    path: &Path,
    frame: &Frame<'_>,
    rect: (i32, i32, i32, i32),
    picture: &FieldPicture<'_>,
    lim: f64,
) -> Result<()> {
    let (x, y) = (&frame.x, &frame.y);
    let (nx, ny) = (picture.nx, picture.ny);
    let (dx, dy) = (picture.lx / nx as f64, picture.ly / ny as f64);
    let (pw, ph) = (f64::from(rect.2 - rect.0), f64::from(rect.3 - rect.1));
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
            let v = picture.values[j as usize * nx + i as usize];
            let c = if v.is_finite() {
                diverging(0.5 + 0.5 * v / lim)
            } else {
                MISSING
            };
            root.draw_pixel((px, py), &c)
                .map_err(|e| draw_err(path, e))?;
        }
    }
    Ok(())
}

/// Thin dark grey contour lines of `field` at `levels`.
fn draw_contours(
    chart: &mut Chart<'_, '_>,
    path: &Path,
    field: &NodeField<'_>,
    levels: &[f64],
) -> Result<()> {
    let line = RGBColor(40, 40, 40).mix(0.75).stroke_width(1);
    for &level in levels {
        let segments = contour_segments(field, level);
        chart
            .draw_series(
                segments
                    .into_iter()
                    .map(|s| PathElement::new(vec![s[0], s[1]], line)),
            )
            .map_err(|e| draw_err(path, e))?;
    }
    Ok(())
}
