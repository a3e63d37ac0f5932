//! Figures as PNG (plotters' bitmap backend, text in the embedded DejaVu Sans font):
//! line charts with optional log axes, parity scatter, category maps, body shapes in the
//! channel over time, and field heatmaps with a colour bar.
//!
//! Every figure is drawn into memory first and then written atomically (a temporary
//! `*.tmp-<host>-<pid>.png` made durable and renamed over the target). Non-finite values (and non-positive values
//! on a log axis) are skipped; input with nothing left to draw is a [`PlotError::NoData`].

mod axis;
mod charts;
mod colormap;
pub mod contour;
mod evolution;
mod fields;
mod parity;
mod surface;
pub mod tables;
mod text;
pub mod titles;

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use thiserror::Error;

pub use charts::{category_map, line_plot, line_plot_panels, scatter_parity};
pub use colormap::{CategoryKind, category_color};
// `Marker` is public for `Series::with_marker`.
pub use evolution::{EVOLUTION_WIDTH, Evolution, evolution};
pub use fields::{FieldPicture, field_heatmap, field_picture, shapes_on_channel};
pub use parity::{Parity, dominant_level, level_names, parity_figure};
pub use surface::response_surface;
use text::{draw_text, text_width};

/// The font family name under which the embedded DejaVu Sans is registered.
pub const FONT_FAMILY: &str = "DejaVu Sans";

pub(crate) static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static FONTS: Once = Once::new();

/// Register the embedded font with plotters (once per process), under [`FONT_FAMILY`]
/// and the generic family names, so that no text falls back to system fonts.
pub fn ensure_fonts() {
    FONTS.call_once(|| {
        for family in [FONT_FAMILY, "sans-serif", "serif", "monospace"] {
            // The bytes are a valid TrueType font shipped with the crate.
            let _ = plotters::style::register_font(family, FontStyle::Normal, FONT_BYTES);
        }
    });
}

/// Why a figure could not be made. Every variant names the output file.
#[derive(Debug, Error)]
pub enum PlotError {
    #[error("{path}: {message}")]
    Input { path: PathBuf, message: String },
    #[error("{path}: nothing to plot: {what}")]
    NoData { path: PathBuf, what: String },
    #[error("{path}: drawing failed: {message}")]
    Draw { path: PathBuf, message: String },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

pub type Result<T> = std::result::Result<T, PlotError>;

fn input_err(path: &Path, message: impl Into<String>) -> PlotError {
    PlotError::Input {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn no_data(path: &Path, what: impl Into<String>) -> PlotError {
    PlotError::NoData {
        path: path.to_path_buf(),
        what: what.into(),
    }
}

fn draw_err(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    Line,
    Points,
    LinePoints,
}

/// One named data series of a line chart. NaN entries break a line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub style: SeriesStyle,
    /// Fixed colour; `None` takes the next palette colour.
    pub color: Option<(u8, u8, u8)>,
    /// A text label next to each point (empty: none), e.g. the grid of a run.
    pub labels: Vec<String>,
    /// Marker shape and radius in pixels; `None` takes the series' turn in the cycle.
    pub marker: Option<(Marker, i32)>,
}

impl Series {
    pub fn new(name: &str, xs: Vec<f64>, ys: Vec<f64>, style: SeriesStyle) -> Series {
        Series {
            name: name.to_string(),
            xs,
            ys,
            style,
            color: None,
            labels: Vec::new(),
            marker: None,
        }
    }

    pub fn line(name: &str, xs: Vec<f64>, ys: Vec<f64>) -> Series {
        Series::new(name, xs, ys, SeriesStyle::Line)
    }

    pub fn points(name: &str, xs: Vec<f64>, ys: Vec<f64>) -> Series {
        Series::new(name, xs, ys, SeriesStyle::Points)
    }

    pub fn line_points(name: &str, xs: Vec<f64>, ys: Vec<f64>) -> Series {
        Series::new(name, xs, ys, SeriesStyle::LinePoints)
    }

    pub fn with_color(mut self, rgb: (u8, u8, u8)) -> Series {
        self.color = Some(rgb);
        self
    }

    /// Label each point (one label per point, in order).
    pub fn with_labels(mut self, labels: Vec<String>) -> Series {
        self.labels = labels;
        self
    }

    /// Draw the points with `marker` of radius `r` pixels.
    pub fn with_marker(mut self, marker: Marker, r: i32) -> Series {
        self.marker = Some((marker, r));
        self
    }
}

// ---------------------------------------------------------------------------------------
// Rendering to memory and saving.

type Root<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// An RGB image drawn in memory.
struct Image {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Image {
    /// A white image.
    fn blank(width: u32, height: u32) -> Image {
        Image {
            width,
            height,
            rgb: vec![255u8; width as usize * height as usize * 3],
        }
    }

    /// Fraction of pixels that are not pure white.
    #[cfg(test)]
    fn ink_fraction(&self) -> f64 {
        let inked = self.rgb.chunks(3).filter(|p| p != &[255, 255, 255]).count();
        inked as f64 / f64::from(self.width * self.height)
    }

    /// Write as PNG atomically: to a temporary `….png` beside `path`, then committed over it
    /// by [`crate::output::commit_temp`] (fsync, rename, fsync of the folder).
    fn save_png(&self, path: &Path) -> Result<()> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| PlotError::Io {
                path: parent.to_path_buf(),
                source: e,
            })?;
        }
        let tmp = crate::output::temp_path_with_ext(path, "png");
        let written = (|| {
            let mut backend = BitMapBackend::new(&tmp, (self.width, self.height));
            backend
                .blit_bitmap((0, 0), (self.width, self.height), &self.rgb)
                .map_err(|e| draw_err(path, e))?;
            backend.present().map_err(|e| draw_err(path, e))?;
            drop(backend);
            crate::output::commit_temp(&tmp, path).map_err(|e| PlotError::Io {
                path: path.to_path_buf(),
                source: e,
            })
        })();
        if written.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        written
    }
}

/// Draw a `width × height` figure in memory with `draw`, on a white background.
fn render(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&Root<'_>) -> Result<()>,
) -> Result<Image> {
    ensure_fonts();
    let mut rgb = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(path, e))?;
        draw(&root)?;
        root.present().map_err(|e| draw_err(path, e))?;
    }
    Ok(Image { width, height, rgb })
}

/// Draw more onto an existing image (titles over composed panels).
fn render_onto(
    path: &Path,
    image: &mut Image,
    draw: impl FnOnce(&Root<'_>) -> Result<()>,
) -> Result<()> {
    ensure_fonts();
    let root =
        BitMapBackend::with_buffer(&mut image.rgb, (image.width, image.height)).into_drawing_area();
    draw(&root)?;
    root.present().map_err(|e| draw_err(path, e))
}

/// Copy `src` into `dst` with its top-left corner at `(x0, y0)` (clipped to `dst`).
fn blit(dst: &mut Image, src: &Image, (x0, y0): (u32, u32)) {
    for row in 0..src.height {
        let y = y0 + row;
        if y >= dst.height || x0 >= dst.width {
            continue;
        }
        let w = src.width.min(dst.width - x0) as usize;
        let s = (row * src.width) as usize * 3;
        let d = (y * dst.width + x0) as usize * 3;
        dst.rgb[d..d + 3 * w].copy_from_slice(&src.rgb[s..s + 3 * w]);
    }
}

// ---------------------------------------------------------------------------------------
// Text and layout.

const TITLE_SIZE: f64 = 30.0;
const SUBTITLE_SIZE: f64 = 22.0;
const AXIS_LABEL_SIZE: f64 = 24.0;
const TICK_SIZE: f64 = 20.0;
const LEGEND_SIZE: f64 = 20.0;

fn font(size: f64) -> FontDesc<'static> {
    FontDesc::new(FontFamily::Name(FONT_FAMILY), size, FontStyle::Normal)
}

/// Height reserved for the title (and optional subtitle) above a chart.
fn title_height(subtitle: Option<&str>) -> u32 {
    if subtitle.is_some() { 92 } else { 60 }
}

/// Draw the centred title (and subtitle) at the top of `root`.
fn draw_title(root: &Root<'_>, path: &Path, title: &str, subtitle: Option<&str>) -> Result<()> {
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
const FOOTER_HEIGHT: u32 = 30;

/// A small grey footer line at the bottom left of `root` (identifiers that belong with the
/// figure but not in its title).
fn draw_footer(root: &Root<'_>, path: &Path, text: &str) -> Result<()> {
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
struct Layout {
    title: u32,
    top: u32,
    right: u32,
    bottom: u32,
    left: u32,
    /// Height of the x tick-label + axis-label area below the plot.
    x_area: u32,
    /// Width of the y tick-label + axis-label area left of the plot.
    y_area: u32,
    /// Extra panel on the right (colour bar or legend).
    side: u32,
}

impl Layout {
    fn new(subtitle: Option<&str>, y_axis: &axis::Axis, side: u32) -> Layout {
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

    fn size_for_plot(&self, pw: u32, ph: u32) -> (u32, u32) {
        (
            self.left + self.y_area + pw + self.right + self.side,
            self.title + self.top + ph + self.x_area + self.bottom,
        )
    }

    fn plot_for_size(&self, (w, h): (u32, u32)) -> (u32, u32) {
        let horiz = self.left + self.y_area + self.right + self.side;
        let vert = self.title + self.top + self.x_area + self.bottom;
        (
            w.saturating_sub(horiz).max(50),
            h.saturating_sub(vert).max(50),
        )
    }
}

type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<axis::Axis, axis::Axis>>;

const TICK_LENGTH: i32 = 6;

/// Build the chart of `layout` on `root` with axes `x`, `y`; draw the grid (if `grid`:
/// light lines at minor ticks, darker at labelled ticks), the frame, outward ticks, tick
/// labels and axis labels.
#[allow(clippy::too_many_arguments)]
fn build_chart<'a, 'b>(
    root: &'a Root<'b>,
    path: &Path,
    layout: &Layout,
    x: axis::Axis,
    y: axis::Axis,
    x_label: &str,
    y_label: &str,
    grid: bool,
) -> Result<Chart<'a, 'b>> {
    let de = |e| draw_err(path, e);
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
    let (left, right, top, bottom) = (xr.start, xr.end - 1, yr.start, yr.end - 1);
    let px = |v: f64| chart.backend_coord(&(v, y.lo)).0;
    let py = |v: f64| chart.backend_coord(&(x.lo, v)).1;
    let inside_x = |p: i32| (left..=right).contains(&p);
    let inside_y = |p: i32| (top..=bottom).contains(&p);
    if grid {
        let light = BLACK.mix(0.05).stroke_width(1);
        let bold = BLACK.mix(0.14).stroke_width(1);
        for (values, style) in [(&x.light, light), (&x.bold, bold)] {
            for p in values.iter().map(|&v| px(v)).filter(|&p| inside_x(p)) {
                root.draw(&PathElement::new(vec![(p, top), (p, bottom)], style))
                    .map_err(de)?;
            }
        }
        for (values, style) in [(&y.light, light), (&y.bold, bold)] {
            for p in values.iter().map(|&v| py(v)).filter(|&p| inside_y(p)) {
                root.draw(&PathElement::new(vec![(left, p), (right, p)], style))
                    .map_err(de)?;
            }
        }
    }
    root.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(de)?;
    let axis_style = BLACK.stroke_width(1);
    for &v in &x.bold {
        let p = px(v);
        if inside_x(p) {
            root.draw(&PathElement::new(
                vec![(p, bottom), (p, bottom + TICK_LENGTH)],
                axis_style,
            ))
            .map_err(de)?;
            let at = (p, bottom + TICK_LENGTH + 6);
            draw_text(
                root,
                path,
                &x.label(v),
                at,
                TICK_SIZE,
                BLACK,
                (HPos::Center, VPos::Top),
                true,
            )?;
        }
    }
    for &v in &y.bold {
        let p = py(v);
        if inside_y(p) {
            root.draw(&PathElement::new(
                vec![(left - TICK_LENGTH, p), (left, p)],
                axis_style,
            ))
            .map_err(de)?;
            let at = (left - TICK_LENGTH - 6, p);
            draw_text(
                root,
                path,
                &y.label(v),
                at,
                TICK_SIZE,
                BLACK,
                (HPos::Right, VPos::Center),
                true,
            )?;
        }
    }
    let cx = (left + right) / 2;
    let x_desc_y = bottom + TICK_LENGTH + 12 + TICK_SIZE as i32 + 8;
    draw_text(
        root,
        path,
        x_label,
        (cx, x_desc_y),
        AXIS_LABEL_SIZE,
        BLACK,
        (HPos::Center, VPos::Top),
        true,
    )?;
    let y_desc_x = left - layout.y_area as i32 + 4;
    let cy = (top + bottom) / 2;
    draw_text(
        root,
        path,
        y_label,
        (y_desc_x, cy),
        AXIS_LABEL_SIZE,
        BLACK,
        (HPos::Center, VPos::Top),
        false,
    )?;
    Ok(chart)
}

// ---------------------------------------------------------------------------------------
// Markers.

/// Marker shapes, cycled through for categories (`Star` is kept out of the cycle for
/// points that must stand out, e.g. the thesis's setting).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
    Cross,
    Plus,
    Star,
    /// An open circle (outline only).
    Ring,
}

const MARKERS: [Marker; 7] = [
    Marker::Circle,
    Marker::Square,
    Marker::TriangleUp,
    Marker::Diamond,
    Marker::TriangleDown,
    Marker::Cross,
    Marker::Plus,
];

/// Draw a marker of radius `r` pixels centred on absolute pixel `(x, y)` of `root`.
fn draw_marker(
    root: &Root<'_>,
    path: &Path,
    (x, y): (i32, i32),
    kind: Marker,
    r: i32,
    color: RGBColor,
) -> Result<()> {
    let fill = color.filled();
    let edge = color.stroke_width(2);
    let poly = |pts: &[(i32, i32)]| {
        Polygon::new(
            pts.iter()
                .map(|&(dx, dy)| (x + dx, y + dy))
                .collect::<Vec<_>>(),
            fill,
        )
    };
    let line = |a: (i32, i32), b: (i32, i32)| {
        PathElement::new(vec![(x + a.0, y + a.1), (x + b.0, y + b.1)], edge)
    };
    let drawn = match kind {
        Marker::Circle => root.draw(&Circle::new((x, y), r, fill)),
        Marker::Square => {
            let s = (f64::from(r) * 0.85).round() as i32;
            root.draw(&Rectangle::new([(x - s, y - s), (x + s, y + s)], fill))
        }
        Marker::TriangleUp => root.draw(&poly(&[(0, -r - 1), (r + 1, r - 1), (-r - 1, r - 1)])),
        Marker::TriangleDown => root.draw(&poly(&[(0, r + 1), (r + 1, -r + 1), (-r - 1, -r + 1)])),
        Marker::Diamond => {
            let d = r + 1;
            root.draw(&poly(&[(0, -d), (d, 0), (0, d), (-d, 0)]))
        }
        Marker::Cross => root
            .draw(&line((-r, -r), (r, r)))
            .and_then(|_| root.draw(&line((-r, r), (r, -r)))),
        Marker::Plus => root
            .draw(&line((-r - 1, 0), (r + 1, 0)))
            .and_then(|_| root.draw(&line((0, -r - 1), (0, r + 1)))),
        Marker::Ring => root.draw(&Circle::new((x, y), r + 2, color.stroke_width(2))),
        Marker::Star => {
            // Five-pointed star, black edge so it reads on any colour.
            let pts: Vec<(i32, i32)> = (0..10)
                .map(|k| {
                    let a = std::f64::consts::PI * (0.5 + 0.2 * f64::from(k));
                    let rad = if k % 2 == 0 {
                        f64::from(r) * 1.5
                    } else {
                        f64::from(r) * 0.62
                    };
                    (
                        (rad * a.cos()).round() as i32,
                        -(rad * a.sin()).round() as i32,
                    )
                })
                .collect();
            root.draw(&poly(&pts)).and_then(|_| {
                let mut ring: Vec<(i32, i32)> =
                    pts.iter().map(|&(dx, dy)| (x + dx, y + dy)).collect();
                ring.push(ring[0]);
                root.draw(&PathElement::new(ring, BLACK.stroke_width(2)))
            })
        }
    };
    drawn.map_err(|e| draw_err(path, e))
}

/// Corner of the plotting area for a legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Corner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

/// One legend line: a line sample and/or a marker, then the label.
#[derive(Debug, Clone)]
struct LegendEntry {
    label: String,
    color: RGBColor,
    line: Option<u32>,
    dashed: bool,
    marker: Option<(Marker, i32)>,
}

const LEGEND_PAD: i32 = 10;
const LEGEND_SAMPLE: i32 = 34;
const LEGEND_INSET: i32 = 14;
const LEGEND_ROW: i32 = (LEGEND_SIZE * 1.45) as i32;

/// Pixel size of the legend box for `entries`.
fn legend_size(entries: &[LegendEntry]) -> (i32, i32) {
    let text_w = entries
        .iter()
        .map(|e| text_width(&e.label, LEGEND_SIZE))
        .max()
        .unwrap_or(0) as i32;
    (
        LEGEND_PAD + LEGEND_SAMPLE + 10 + text_w + LEGEND_PAD,
        LEGEND_PAD + LEGEND_ROW * entries.len() as i32 + LEGEND_PAD / 2,
    )
}

/// Top-left pixel of a legend box of `size` in `corner` of a `plot_px` plotting area
/// (relative to the plotting area's top-left).
fn corner_origin(plot_px: (u32, u32), corner: Corner, size: (i32, i32)) -> (i32, i32) {
    let x = match corner {
        Corner::UpperLeft | Corner::LowerLeft => LEGEND_INSET,
        _ => plot_px.0 as i32 - LEGEND_INSET - size.0,
    };
    let y = match corner {
        Corner::UpperLeft | Corner::UpperRight => LEGEND_INSET,
        _ => plot_px.1 as i32 - LEGEND_INSET - size.1,
    };
    (x, y)
}

/// The corner whose legend box covers none of `samples` (axis fractions, y up), trying
/// upper right, upper left, lower right, lower left; `None` if every corner is covered.
fn free_corner(plot_px: (u32, u32), size: (i32, i32), samples: &[(f64, f64)]) -> Option<Corner> {
    let (pw, ph) = (f64::from(plot_px.0), f64::from(plot_px.1));
    [
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerRight,
        Corner::LowerLeft,
    ]
    .into_iter()
    .find(|&c| {
        let (x0, y0) = corner_origin(plot_px, c, size);
        let (fx0, fx1) = (f64::from(x0 - 6) / pw, f64::from(x0 + size.0 + 6) / pw);
        let (fy1, fy0) = (
            1.0 - f64::from(y0 - 6) / ph,
            1.0 - f64::from(y0 + size.1 + 6) / ph,
        );
        !samples
            .iter()
            .any(|&(fx, fy)| fx >= fx0 && fx <= fx1 && fy >= fy0 && fy <= fy1)
    })
}

/// Draw a legend box with `entries`, its top-left corner at absolute pixel `origin`.
fn draw_legend(
    root: &Root<'_>,
    path: &Path,
    origin: (i32, i32),
    entries: &[LegendEntry],
) -> Result<()> {
    if entries.is_empty() {
        return Ok(());
    }
    let de = |e| draw_err(path, e);
    let (w, h) = legend_size(entries);
    let (x0, y0) = origin;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        WHITE.mix(0.9).filled(),
    ))
    .map_err(de)?;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        BLACK.mix(0.35).stroke_width(1),
    ))
    .map_err(de)?;
    for (k, e) in entries.iter().enumerate() {
        let y = y0 + LEGEND_PAD + LEGEND_ROW * k as i32 + LEGEND_ROW / 2;
        let (sx0, sx1) = (x0 + LEGEND_PAD, x0 + LEGEND_PAD + LEGEND_SAMPLE);
        if let Some(width) = e.line {
            let style = e.color.stroke_width(width);
            if e.dashed {
                for (a, b) in [(0, 10), (15, 25), (30, 34)] {
                    root.draw(&PathElement::new(vec![(sx0 + a, y), (sx0 + b, y)], style))
                        .map_err(de)?;
                }
            } else {
                root.draw(&PathElement::new(vec![(sx0, y), (sx1, y)], style))
                    .map_err(de)?;
            }
        }
        if let Some((kind, r)) = e.marker {
            draw_marker(root, path, ((sx0 + sx1) / 2, y), kind, r, e.color)?;
        }
        draw_text(
            root,
            path,
            &e.label,
            (sx1 + 10, y),
            LEGEND_SIZE,
            BLACK,
            (HPos::Left, VPos::Center),
            true,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
