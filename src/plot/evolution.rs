//! The case's "evolution" figure: one small panel per frame, each zoomed to the region the
//! bodies occupy over the whole run (with a margin) at equal aspect ratio and labelled with
//! its time; every body has its own fixed colour (and a dot on its first point, so that a
//! tumble can be followed). A membrane gets a second panel below: its deflection from the
//! initial line against x, one curve per frame, on its own (scaled) axis.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::kit::axis::{Axis, extent, format_value};
use super::kit::canvas::{Image, Root, blit, draw_err, render_onto};
use super::kit::colormap::{body_color, time_ramp};
use super::kit::layout::{FOOTER_HEIGHT, Frame, Layout, chart_figure, draw_footer, draw_title};
use super::kit::marks::{draw_body, finite_runs};
use super::kit::text::{LEGEND_SIZE, TITLE_SIZE, draw_text, text_width};
use super::line::render_line_plot_sized;
use super::shapes::{check_channel, draw_walls};
use super::{Result, Series};

/// What the evolution figure shows.
#[derive(Debug, Clone)]
pub struct Evolution<'a> {
    /// Scene and the parameters that matter, e.g. "two_filaments_shear: L = 0.5, Kb = 1".
    pub title: &'a str,
    /// Small grey line at the bottom (the case id, grid).
    pub footer: Option<&'a str>,
    /// Channel size: walls at y = 0 and y = ly, periodic in x over [0, lx].
    pub lx: f64,
    pub ly: f64,
    /// One name per body (legend), e.g. "f1", "f2", "membrane".
    pub body_names: &'a [String],
    /// (time, points of every body), in time order.
    pub frames: &'a [(f64, Vec<Vec<[f64; 2]>>)],
    /// Bodies whose deflection from their first frame gets its own panel (membranes).
    pub deflected: &'a [usize],
}

/// Total figure width in pixels.
pub const EVOLUTION_WIDTH: u32 = 1500;
/// At most this many frame panels (frames in between are left out, evenly).
const MAX_PANELS: usize = 12;
const PANEL_LABEL: f64 = 24.0;
const HEADER: u32 = 132;

/// Write the evolution figure to `path` (PNG).
pub fn evolution(path: &Path, spec: &Evolution<'_>) -> Result<()> {
    render_evolution(path, spec)?.save_png(path)
}

/// The frames drawn: all of them up to [`MAX_PANELS`], else an even selection that keeps
/// the first and the last.
fn chosen_frames(n: usize) -> Vec<usize> {
    if n <= MAX_PANELS {
        return (0..n).collect();
    }
    let mut v: Vec<usize> = (0..MAX_PANELS)
        .map(|k| (k as f64 * (n - 1) as f64 / (MAX_PANELS - 1) as f64).round() as usize)
        .collect();
    v.dedup();
    v
}

/// The window `[x0, x1] × [y0, y1]` shown: the bodies' extent over all frames with a
/// margin of a quarter of the larger span (at least 5 % of the channel height), kept within
/// the channel and its walls; the whole channel when there are no bodies.
pub(crate) fn zoom_window(
    lx: f64,
    ly: f64,
    frames: &[(f64, Vec<Vec<[f64; 2]>>)],
) -> ((f64, f64), (f64, f64)) {
    let wall = 0.05 * ly;
    let pts = || frames.iter().flat_map(|f| f.1.iter().flatten());
    let xs: Vec<f64> = pts().map(|p| p[0]).collect();
    let ys: Vec<f64> = pts().map(|p| p[1]).collect();
    let (Some((ax, bx)), Some((ay, by))) = (extent(&xs, false), extent(&ys, false)) else {
        return ((0.0, lx), (-wall, ly + wall));
    };
    let margin = (0.25 * (bx - ax).max(by - ay)).max(0.05 * ly);
    let (mut x0, mut x1) = (ax - margin, bx + margin);
    let (mut y0, mut y1) = ((ay - margin).max(-wall), (by + margin).min(ly + wall));
    if x1 - x0 >= lx {
        // Bodies across the whole channel (e.g. walls): show all of it.
        (x0, x1) = (ax.min(0.0), bx.max(lx));
    }
    if y1 <= y0 {
        (y0, y1) = (-wall, ly + wall);
    }
    ((x0, x1), (y0, y1))
}

/// Panel geometry: columns and the plotting area of one panel, from the window's aspect.
fn panel_grid(n: usize, aspect: f64) -> (usize, u32, u32) {
    let cols = if aspect > 3.0 {
        2
    } else if aspect > 1.2 {
        3
    } else {
        4
    }
    .min(n.max(1));
    let pw = (EVOLUTION_WIDTH / cols as u32).saturating_sub(150).max(150);
    let ph = (f64::from(pw) / aspect).round().clamp(110.0, 520.0) as u32;
    (cols, pw, ph)
}

/// The frame panels' common geometry: columns, rows, axes and layout, and a panel's size.
struct Panels {
    cols: usize,
    rows: usize,
    x: Axis,
    y: Axis,
    layout: Layout,
    size: (u32, u32),
}

impl Panels {
    fn new(spec: &Evolution<'_>, n: usize) -> Panels {
        let ((x0, x1), (y0, y1)) = zoom_window(spec.lx, spec.ly, spec.frames);
        let aspect = (x1 - x0) / (y1 - y0);
        let (cols, pw, ph) = panel_grid(n, aspect);
        // Equal scales: widen whichever range is short for the panel's pixel shape.
        let scale = (f64::from(pw) / (x1 - x0)).min(f64::from(ph) / (y1 - y0));
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let (hx, hy) = (0.5 * f64::from(pw) / scale, 0.5 * f64::from(ph) / scale);
        let x = Axis::new(cx - hx, cx + hx, false, ((pw / 110) as usize).clamp(2, 6));
        let y = Axis::new(cy - hy, cy + hy, false, ((ph / 60) as usize).clamp(2, 6));
        let mut layout = Layout::new(None, &y, 0);
        layout.title = (PANEL_LABEL * 1.6) as u32;
        layout.right = 16;
        let size = layout.size_for_plot(pw, ph);
        Panels {
            cols,
            rows: n.div_ceil(cols).max(1),
            x,
            y,
            layout,
            size,
        }
    }

    /// Panel `i` of `n` drawn: frame `(t, bodies)` in the channel `lx × ly`.
    fn render(
        &self,
        path: &Path,
        (i, n): (usize, usize),
        (t, bodies): &(f64, Vec<Vec<[f64; 2]>>),
        (lx, ly): (f64, f64),
    ) -> Result<Image> {
        let cols = self.cols;
        // Axis names once: x under the bottom row, y left of the first column.
        let bottom = i / cols + 1 == self.rows || i + cols >= n;
        let frame = Frame {
            size: self.size,
            title: "",
            subtitle: None,
            layout: self.layout,
            x: self.x.clone(),
            y: self.y.clone(),
            x_label: if bottom { "x (dimensionless)" } else { "" },
            y_label: if i % cols == 0 {
                "y (dimensionless)"
            } else {
                ""
            },
            grid: true,
        };
        let label = format!("t = {}", format_value(*t));
        let at = ((self.layout.left + self.layout.y_area) as i32 + 4, 6);
        chart_figure(path, &frame, |root, chart| {
            let anchor = (HPos::Left, VPos::Top);
            draw_text(root, path, &label, at, PANEL_LABEL, BLACK, anchor, true)?;
            draw_walls(chart, path, lx, ly, false)?;
            for (b, body) in bodies.iter().enumerate() {
                let color = body_color(b);
                draw_body(chart, path, body, color, (3, None))?;
                if let Some(first) = finite_runs(body).first().and_then(|r| r.first()) {
                    chart
                        .draw_series(std::iter::once(Circle::new(*first, 5, color.filled())))
                        .map_err(|e| draw_err(path, e))?;
                }
            }
            Ok(())
        })
    }
}

pub(crate) fn render_evolution(path: &Path, spec: &Evolution<'_>) -> Result<Image> {
    let (lx, ly) = (spec.lx, spec.ly);
    check_channel(path, lx, ly)?;
    let shown = chosen_frames(spec.frames.len());
    let geometry = Panels::new(spec, shown.len());
    let panels = shown
        .iter()
        .enumerate()
        .map(|(i, &k)| geometry.render(path, (i, shown.len()), &spec.frames[k], (lx, ly)))
        .collect::<Result<Vec<Image>>>()?;
    let deflection = deflection_panel(path, spec)?;
    let mut image = compose(&geometry, &panels, deflection.as_ref());
    let width = image.width;
    render_onto(path, &mut image, |root| {
        // A title too long for one line goes on two, split at its " · " (physics, numerics).
        let (title, sub) = match spec.title.split_once(" · ") {
            Some((a, b)) if text_width(spec.title, TITLE_SIZE) + 40 > width => (a, Some(b)),
            _ => (spec.title, None),
        };
        draw_title(root, path, title, sub)?;
        draw_body_legend(root, path, width, spec.body_names, spec.frames)?;
        if let Some(f) = spec.footer {
            draw_footer(root, path, f)?;
        }
        Ok(())
    })?;
    Ok(image)
}

/// The panels on their grid under the header, the deflection panel below, room for the
/// footer.
fn compose(geometry: &Panels, panels: &[Image], deflection: Option<&Image>) -> Image {
    let (cols, panel_size) = (geometry.cols, geometry.size);
    let grid_w = cols as u32 * panel_size.0;
    let width = grid_w.max(deflection.map_or(0, |d| d.width));
    let grid_h = if panels.is_empty() {
        0
    } else {
        geometry.rows as u32 * panel_size.1
    };
    let height = HEADER + grid_h + deflection.map_or(0, |d| d.height + 10) + FOOTER_HEIGHT;
    let mut image = Image::blank(width, height);
    let left = (width - grid_w) / 2;
    for (i, p) in panels.iter().enumerate() {
        let (r, c) = ((i / cols) as u32, (i % cols) as u32);
        let at = (left + c * panel_size.0, HEADER + r * panel_size.1);
        blit(&mut image, p, at);
    }
    if let Some(d) = deflection {
        blit(&mut image, d, ((width - d.width) / 2, HEADER + grid_h + 10));
    }
    image
}

/// A legend row under the title: each body's line sample and name, and how to read the dot.
fn draw_body_legend(
    root: &Root<'_>,
    path: &Path,
    width: u32,
    names: &[String],
    frames: &[(f64, Vec<Vec<[f64; 2]>>)],
) -> Result<()> {
    let n = frames.iter().map(|f| f.1.len()).max().unwrap_or(0);
    let mut entries: Vec<(RGBColor, String)> = (0..n)
        .map(|b| {
            let name = names
                .get(b)
                .cloned()
                .unwrap_or_else(|| format!("body {}", b + 1));
            (body_color(b), name)
        })
        .collect();
    if entries.is_empty() {
        return Ok(());
    }
    entries.push((RGBColor(90, 90, 90), "(dot: first point)".into()));
    let widths: Vec<i32> = entries
        .iter()
        .map(|e| 44 + text_width(&e.1, LEGEND_SIZE) as i32 + 28)
        .collect();
    let total: i32 = widths.iter().sum();
    let mut x = (width as i32 - total).max(0) / 2;
    let y = 110;
    for ((color, name), w) in entries.iter().zip(widths) {
        if !name.starts_with('(') {
            root.draw(&PathElement::new(
                vec![(x, y), (x + 34, y)],
                color.stroke_width(4),
            ))
            .map_err(|e| draw_err(path, e))?;
        } else {
            root.draw(&Circle::new((x + 17, y), 5, color.filled()))
                .map_err(|e| draw_err(path, e))?;
        }
        draw_text(
            root,
            path,
            name,
            (x + 44, y),
            LEGEND_SIZE,
            BLACK,
            (HPos::Left, VPos::Center),
            true,
        )?;
        x += w;
    }
    Ok(())
}

/// The deflection panel of the first deflected body: y(t) − y(0) of each point against its
/// initial x, one curve per shown frame coloured by time; `None` without a deflected body.
fn deflection_panel(path: &Path, spec: &Evolution<'_>) -> Result<Option<Image>> {
    let Some(&b) = spec.deflected.first() else {
        return Ok(None);
    };
    let Some(initial) = spec.frames.first().and_then(|f| f.1.get(b)) else {
        return Ok(None);
    };
    let times: Vec<f64> = spec.frames.iter().map(|f| f.0).collect();
    let (t0, t1) = extent(&times, false).unwrap_or((0.0, 1.0));
    let xs: Vec<f64> = initial.iter().map(|p| p[0]).collect();
    let mut series = Vec::new();
    for &k in &chosen_frames(spec.frames.len()) {
        let (t, bodies) = &spec.frames[k];
        let Some(pts) = bodies.get(b).filter(|p| p.len() == initial.len()) else {
            continue;
        };
        let dy: Vec<f64> = pts.iter().zip(initial).map(|(p, q)| p[1] - q[1]).collect();
        let c = time_ramp(if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.5 });
        series.push(
            Series::line(&format!("t = {}", format_value(*t)), xs.clone(), dy)
                .with_color((c.0, c.1, c.2)),
        );
    }
    if series.is_empty() {
        return Ok(None);
    }
    let name = spec.body_names.get(b).map_or("membrane", String::as_str);
    let title = format!("{name}: deflection from its initial line (own scale)");
    let (img, _) = render_line_plot_sized(
        path,
        ((EVOLUTION_WIDTH.min(1300), 460), 0),
        &title,
        "initial x of the point (dimensionless)",
        "Δy (dimensionless)",
        &series,
        false,
        false,
    )?;
    Ok(Some(img))
}
