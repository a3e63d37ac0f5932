//! Layout of a chart figure: the pixel budget around the plotting area, the title and
//! footer, the chart's frame with its grid, ticks and axis labels, and the skeleton that
//! every single-chart figure shares.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::axis::Axis;
use super::canvas::{Image, Root, draw_err, render};
use super::text::{AXIS_LABEL_SIZE, SUBTITLE_SIZE, TICK_SIZE, TITLE_SIZE, draw_text, text_width};
use crate::plot::Result;

/// Height reserved for the title (and optional subtitle) above a chart.
pub(crate) fn title_height(subtitle: Option<&str>) -> u32 {
    if subtitle.is_some() { 92 } else { 60 }
}

/// Draw the centred title (and subtitle) at the top of `root`.
pub(crate) fn draw_title(
    root: &Root<'_>,
    path: &Path,
    title: &str,
    subtitle: Option<&str>,
) -> Result<()> {
    let width = root.dim_in_pixel().0;
    let cx = (width / 2) as i32;
    // A title wider than the figure is set smaller rather than cut off at both edges.
    let fit = |text: &str, size: f64| {
        let w = f64::from(text_width(text, size));
        let room = f64::from(width.saturating_sub(24));
        if w > room {
            (size * room / w).max(12.0)
        } else {
            size
        }
    };
    draw_text(
        root,
        path,
        title,
        (cx, 16),
        fit(title, TITLE_SIZE),
        BLACK,
        (HPos::Center, VPos::Top),
        true,
    )?;
    if let Some(sub) = subtitle {
        let grey = RGBColor(70, 70, 70);
        draw_text(
            root,
            path,
            sub,
            (cx, 58),
            fit(sub, SUBTITLE_SIZE),
            grey,
            (HPos::Center, VPos::Top),
            true,
        )?;
    }
    Ok(())
}

/// Height of the footer line (case id and the like) at the bottom of a figure.
pub(crate) const FOOTER_HEIGHT: u32 = 30;

/// A small grey footer line at the bottom left of `root` (identifiers that belong with the
/// figure but not in its title).
pub(crate) fn draw_footer(root: &Root<'_>, path: &Path, text: &str) -> Result<()> {
    let h = root.dim_in_pixel().1 as i32;
    draw_text(
        root,
        path,
        text,
        (12, h - 8),
        16.0,
        RGBColor(110, 110, 110),
        (HPos::Left, VPos::Bottom),
        true,
    )
}

/// Pixel budget around a chart's plotting area.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    pub(crate) title: u32,
    pub(crate) top: u32,
    pub(crate) right: u32,
    pub(crate) bottom: u32,
    pub(crate) left: u32,
    /// Height of the x tick-label + axis-label area below the plot.
    pub(crate) x_area: u32,
    /// Width of the y tick-label + axis-label area left of the plot.
    pub(crate) y_area: u32,
    /// Extra panel on the right (colour bar or legend).
    pub(crate) side: u32,
}

impl Layout {
    pub(crate) fn new(subtitle: Option<&str>, y_axis: &Axis, side: u32) -> Layout {
        let widest = y_axis
            .bold
            .iter()
            .map(|&v| text_width(&y_axis.label(v), TICK_SIZE))
            .max()
            .unwrap_or(30);
        Layout {
            title: title_height(subtitle),
            top: 12,
            right: 36,
            bottom: 12,
            left: 12,
            x_area: (TICK_LENGTH + 20) as u32 + TICK_SIZE as u32 + AXIS_LABEL_SIZE as u32 + 8,
            y_area: widest + (TICK_LENGTH + 6) as u32 + 16 + (AXIS_LABEL_SIZE * 1.2) as u32,
            side,
        }
    }

    pub(crate) fn size_for_plot(&self, pw: u32, ph: u32) -> (u32, u32) {
        (
            self.left + self.y_area + pw + self.right + self.side,
            self.title + self.top + ph + self.x_area + self.bottom,
        )
    }

    pub(crate) fn plot_for_size(&self, (w, h): (u32, u32)) -> (u32, u32) {
        let horiz = self.left + self.y_area + self.right + self.side;
        let vert = self.title + self.top + self.x_area + self.bottom;
        (
            w.saturating_sub(horiz).max(50),
            h.saturating_sub(vert).max(50),
        )
    }
}

pub(crate) type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<Axis, Axis>>;

pub(crate) const TICK_LENGTH: i32 = 6;

/// A single-chart figure's frame: image size, titles, layout, axes and their names.
#[derive(Debug, Clone)]
pub(crate) struct Frame<'s> {
    pub(crate) size: (u32, u32),
    pub(crate) title: &'s str,
    pub(crate) subtitle: Option<&'s str>,
    pub(crate) layout: Layout,
    pub(crate) x: Axis,
    pub(crate) y: Axis,
    pub(crate) x_label: &'s str,
    pub(crate) y_label: &'s str,
    /// Light lines at minor ticks, darker at labelled ticks.
    pub(crate) grid: bool,
}

/// The skeleton every single-chart figure shares: a white image of `frame.size` with the
/// title and the chart's frame; `body` then draws the data onto the chart.
pub(crate) fn chart_figure(
    path: &Path,
    frame: &Frame<'_>,
    body: impl FnOnce(&Root<'_>, &mut Chart<'_, '_>) -> Result<()>,
) -> Result<Image> {
    render(path, frame.size, |root| {
        draw_title(root, path, frame.title, frame.subtitle)?;
        let mut chart = build_chart(root, path, frame)?;
        body(root, &mut chart)
    })
}

/// The plotting area's pixel edges (inclusive) and the pixel of an axis value.
struct Area<'f> {
    left: i32,
    right: i32,
    top: i32,
    bottom: i32,
    px: &'f dyn Fn(f64) -> i32,
    py: &'f dyn Fn(f64) -> i32,
}

impl Area<'_> {
    fn inside_x(&self, p: i32) -> bool {
        (self.left..=self.right).contains(&p)
    }

    fn inside_y(&self, p: i32) -> bool {
        (self.top..=self.bottom).contains(&p)
    }
}

/// Build the chart of `frame` on `root`; draw the grid (if `frame.grid`), the frame,
/// outward ticks, tick labels and axis labels.
pub(crate) fn build_chart<'a, 'b>(
    root: &'a Root<'b>,
    path: &Path,
    frame: &Frame<'_>,
) -> Result<Chart<'a, 'b>> {
    let de = |e| draw_err(path, e);
    let layout = &frame.layout;
    let (x, y) = (&frame.x, &frame.y);
    let area = root.margin(layout.title, 0, 0, layout.side);
    let chart = ChartBuilder::on(&area)
        .margin_top(layout.top)
        .margin_right(layout.right)
        .margin_bottom(layout.bottom)
        .margin_left(layout.left)
        .x_label_area_size(layout.x_area)
        .y_label_area_size(layout.y_area)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(de)?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let px = |v: f64| chart.backend_coord(&(v, y.lo)).0;
    let py = |v: f64| chart.backend_coord(&(x.lo, v)).1;
    let plot = Area {
        left: xr.start,
        right: xr.end - 1,
        top: yr.start,
        bottom: yr.end - 1,
        px: &px,
        py: &py,
    };
    if frame.grid {
        draw_grid(root, path, &plot, x, y)?;
    }
    root.draw(&Rectangle::new(
        [(plot.left, plot.top), (plot.right, plot.bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(de)?;
    draw_x_ticks(root, path, &plot, x)?;
    draw_y_ticks(root, path, &plot, y)?;
    draw_axis_labels(root, path, &plot, frame)?;
    Ok(chart)
}

/// Light lines at the minor ticks, darker ones at the labelled ticks.
fn draw_grid(root: &Root<'_>, path: &Path, plot: &Area<'_>, x: &Axis, y: &Axis) -> Result<()> {
    let de = |e| draw_err(path, e);
    let light = BLACK.mix(0.05).stroke_width(1);
    let bold = BLACK.mix(0.14).stroke_width(1);
    for (values, style) in [(&x.light, light), (&x.bold, bold)] {
        for p in values
            .iter()
            .map(|&v| (plot.px)(v))
            .filter(|&p| plot.inside_x(p))
        {
            root.draw(&PathElement::new(
                vec![(p, plot.top), (p, plot.bottom)],
                style,
            ))
            .map_err(de)?;
        }
    }
    for (values, style) in [(&y.light, light), (&y.bold, bold)] {
        for p in values
            .iter()
            .map(|&v| (plot.py)(v))
            .filter(|&p| plot.inside_y(p))
        {
            root.draw(&PathElement::new(
                vec![(plot.left, p), (plot.right, p)],
                style,
            ))
            .map_err(de)?;
        }
    }
    Ok(())
}

/// Outward ticks below the plot at the labelled x values, with their labels.
fn draw_x_ticks(root: &Root<'_>, path: &Path, plot: &Area<'_>, x: &Axis) -> Result<()> {
    let bottom = plot.bottom;
    for &v in &x.bold {
        let p = (plot.px)(v);
        if !plot.inside_x(p) {
            continue;
        }
        root.draw(&PathElement::new(
            vec![(p, bottom), (p, bottom + TICK_LENGTH)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| draw_err(path, e))?;
        let at = (p, bottom + TICK_LENGTH + 6);
        let anchor = (HPos::Center, VPos::Top);
        draw_text(root, path, &x.label(v), at, TICK_SIZE, BLACK, anchor, true)?;
    }
    Ok(())
}

/// Outward ticks left of the plot at the labelled y values, with their labels.
fn draw_y_ticks(root: &Root<'_>, path: &Path, plot: &Area<'_>, y: &Axis) -> Result<()> {
    let left = plot.left;
    for &v in &y.bold {
        let p = (plot.py)(v);
        if !plot.inside_y(p) {
            continue;
        }
        root.draw(&PathElement::new(
            vec![(left - TICK_LENGTH, p), (left, p)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| draw_err(path, e))?;
        let at = (left - TICK_LENGTH - 6, p);
        let anchor = (HPos::Right, VPos::Center);
        draw_text(root, path, &y.label(v), at, TICK_SIZE, BLACK, anchor, true)?;
    }
    Ok(())
}

/// The axis names: centred under the x tick labels, and reading upwards left of the y ones.
fn draw_axis_labels(
    root: &Root<'_>,
    path: &Path,
    plot: &Area<'_>,
    frame: &Frame<'_>,
) -> Result<()> {
    let anchor = (HPos::Center, VPos::Top);
    let cx = (plot.left + plot.right) / 2;
    let x_desc_y = plot.bottom + TICK_LENGTH + 12 + TICK_SIZE as i32 + 8;
    let at = (cx, x_desc_y);
    draw_text(
        root,
        path,
        frame.x_label,
        at,
        AXIS_LABEL_SIZE,
        BLACK,
        anchor,
        true,
    )?;
    let y_desc_x = plot.left - frame.layout.y_area as i32 + 4;
    let at = (y_desc_x, (plot.top + plot.bottom) / 2);
    draw_text(
        root,
        path,
        frame.y_label,
        at,
        AXIS_LABEL_SIZE,
        BLACK,
        anchor,
        false,
    )
}

/// Target image width for physical-plane figures.
const FIGURE_WIDTH: u32 = 1200;
/// Largest plotting-area height of a physical-plane figure.
const MAX_PLOT_HEIGHT: u32 = 900;

/// Axes over `[x0, x1] × [y0, y1]` at equal aspect ratio, with the plot size in pixels.
/// The plot is `FIGURE_WIDTH` wide (less the margins) unless that makes it taller than
/// `MAX_PLOT_HEIGHT`; if it would be lower than `min_h` the y range is widened.
pub(crate) fn equal_aspect(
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
pub(crate) fn plot_rect(layout: &Layout, (pw, ph): (u32, u32)) -> (i32, i32, i32, i32) {
    let x0 = (layout.left + layout.y_area) as i32;
    let y0 = (layout.title + layout.top) as i32;
    (x0, y0, x0 + pw as i32, y0 + ph as i32)
}
