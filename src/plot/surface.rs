//! Response surfaces: a value z over two parameters (x, y), e.g. a tumbling count over
//! Kb × K from a campaign summary. Points on a lattice (a sweep's product of axes) are
//! drawn as tiles reaching halfway to the neighbouring values (in log space on a log
//! axis); scattered points as coloured discs. Colour: viridis with a colour bar.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::kit::axis::{Axis, extent, format_value, padded};
use super::kit::canvas::{Image, Root, draw_err};
use super::kit::colorbar::draw_colorbar;
use super::kit::colormap::{MISSING, diverging, sequential};
use super::kit::layout::{Chart, Frame, Layout, chart_figure};
use super::kit::text::{LEGEND_SIZE, draw_text, text_width};
use super::{Result, no_data};

const SIZE: (u32, u32) = (1200, 860);
/// Smallest width of the colour-bar panel.
const SIDE: u32 = 190;

/// Sorted distinct values (exact equality).
fn distinct(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// Tile edges around sorted distinct values `u` in the axis's own space (log10 for a log
/// axis): midpoints inside, half a gap beyond the ends (one unit for a single value).
fn edges(u: &[f64], log: bool) -> Vec<f64> {
    let t: Vec<f64> = u.iter().map(|&v| if log { v.log10() } else { v }).collect();
    let n = t.len();
    let gap = |k: usize| t[k + 1] - t[k];
    let mut e = Vec::with_capacity(n + 1);
    let half0 = if n > 1 { 0.5 * gap(0) } else { 0.5 };
    e.push(t[0] - half0);
    for k in 0..n.saturating_sub(1) {
        e.push(0.5 * (t[k] + t[k + 1]));
    }
    let half1 = if n > 1 { 0.5 * gap(n - 2) } else { 0.5 };
    e.push(t[n - 1] + half1);
    if log {
        e.iter().map(|x| 10f64.powf(*x)).collect()
    } else {
        e
    }
}

/// Response surface of `z` over `(x, y)`. Points with a non-drawable x or y are skipped;
/// points sharing (x, y) show the mean of their finite z (the subtitle says so); a
/// missing z is grey. Errors: no drawable point.
#[allow(clippy::too_many_arguments)]
pub fn response_surface(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    z_label: &str,
    points: &[(f64, f64, f64)],
    log_x: bool,
    log_y: bool,
) -> Result<()> {
    render_response_surface(path, title, x_label, y_label, z_label, points, log_x, log_y)?
        .save_png(path)
}

/// One (x, y) of the surface with the mean of its finite z (NaN if none).
#[derive(Debug, Clone, Copy)]
struct Cell {
    x: f64,
    y: f64,
    z: f64,
}

/// The points with a drawable x and y merged by (x, y): the cells, how many points were
/// kept and how many repeated an earlier (x, y).
fn merge_cells(points: &[(f64, f64, f64)], log_x: bool, log_y: bool) -> (Vec<Cell>, usize, usize) {
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    let kept: Vec<(f64, f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| ok(p.0, log_x) && ok(p.1, log_y))
        .collect();
    let mut cells: Vec<(f64, f64, f64, usize)> = Vec::new();
    let mut repeated = 0;
    for &(x, y, z) in &kept {
        match cells.iter_mut().find(|c| c.0 == x && c.1 == y) {
            Some(c) => {
                repeated += 1;
                if z.is_finite() {
                    c.2 = if c.2.is_finite() { c.2 + z } else { z };
                    c.3 += 1;
                }
            }
            None => cells.push((x, y, if z.is_finite() { z } else { f64::NAN }, 1)),
        }
    }
    let cells = cells
        .into_iter()
        .map(|(x, y, z, n)| Cell {
            x,
            y,
            z: if z.is_finite() { z / n as f64 } else { z },
        })
        .collect();
    (cells, kept.len(), repeated)
}

/// How z maps to colour. Signed values: a diverging map centred on 0; positive values
/// over two decades or more: viridis over log10; otherwise viridis.
#[derive(Debug, Clone, Copy)]
struct ZScale {
    signed: bool,
    logz: bool,
    /// Largest |z|.
    lim: f64,
    /// Colour-bar range (in log10 for `logz`).
    c0: f64,
    c1: f64,
}

impl ZScale {
    fn new(zs: &[f64]) -> ZScale {
        let (z0, z1) = extent(zs, false).unwrap_or((0.0, 1.0));
        let (z0, z1) = if z1 > z0 {
            (z0, z1)
        } else {
            (z0 - 0.5, z1 + 0.5)
        };
        let signed = z0 < 0.0 && z1 > 0.0;
        let logz = !signed && z0 > 0.0 && z1 / z0 >= 100.0;
        let lim = z0.abs().max(z1.abs());
        let (c0, c1) = if signed {
            (-lim, lim)
        } else if logz {
            (z0.log10(), z1.log10())
        } else {
            (z0, z1)
        };
        ZScale {
            signed,
            logz,
            lim,
            c0,
            c1,
        }
    }

    /// Colour of a colour-bar value.
    fn scale(&self, v: f64) -> RGBColor {
        if self.signed {
            diverging(0.5 + 0.5 * v / self.lim)
        } else {
            sequential((v - self.c0) / (self.c1 - self.c0))
        }
    }

    /// Colour of a z value (grey when missing).
    fn color(&self, z: f64) -> RGBColor {
        if z.is_finite() {
            self.scale(if self.logz { z.log10() } else { z })
        } else {
            MISSING
        }
    }

    /// The colour bar's title.
    fn title(&self, z_label: &str) -> String {
        if self.logz {
            format!("log₁₀ {z_label}")
        } else {
            z_label.to_string()
        }
    }
}

/// Points, repeats and missing z, for the subtitle.
fn surface_subtitle(kept: usize, repeated: usize, missing: usize, z_label: &str) -> String {
    let mut subtitle = format!("{kept} points");
    if repeated > 0 {
        subtitle.push_str(&format!(
            "; {repeated} share (x, y) with another: the mean is shown"
        ));
    }
    if missing > 0 {
        subtitle.push_str(&format!("; {missing} without {z_label} (grey)"));
    }
    subtitle
}

/// The cells' grid: distinct x and y values, tile edges, and whether they form a lattice.
struct Grid {
    ux: Vec<f64>,
    uy: Vec<f64>,
    ex: Vec<f64>,
    ey: Vec<f64>,
    lattice: bool,
    log_x: bool,
    log_y: bool,
}

impl Grid {
    fn new(cells: &[Cell], log_x: bool, log_y: bool) -> Grid {
        let ux = distinct(cells.iter().map(|c| c.x));
        let uy = distinct(cells.iter().map(|c| c.y));
        let lattice = ux.len() * uy.len() <= 4 * cells.len();
        let (ex, ey) = (edges(&ux, log_x), edges(&uy, log_y));
        Grid {
            ux,
            uy,
            ex,
            ey,
            lattice,
            log_x,
            log_y,
        }
    }

    /// An axis's range: the outer tile edges on a lattice, else the padded extent.
    fn range(&self, u: &[f64], e: &[f64], log: bool) -> (f64, f64) {
        if self.lattice {
            (e[0], e[e.len() - 1])
        } else {
            let (a, b) = extent(u, log).expect("non-empty");
            padded(a, b, log, 0.06)
        }
    }

    /// Tile indices of a cell.
    fn index(&self, c: &Cell) -> (usize, usize) {
        let at = |u: &[f64], v: f64| u.iter().position(|&w| w == v).expect("distinct value");
        (at(&self.ux, c.x), at(&self.uy, c.y))
    }

    /// The axes for a plot of `plot_px`; a lattice is labelled at its own values (tile
    /// centres), not at round numbers between.
    fn axes(&self, plot_px: (u32, u32)) -> (Axis, Axis) {
        let (x0, x1) = self.range(&self.ux, &self.ex, self.log_x);
        let (y0, y1) = self.range(&self.uy, &self.ey, self.log_y);
        let mut x = Axis::new(x0, x1, self.log_x, (plot_px.0 / 130).clamp(3, 10) as usize);
        let mut y = Axis::new(y0, y1, self.log_y, (plot_px.1 / 80).clamp(2, 8) as usize);
        if self.lattice {
            for (axis, u) in [(&mut x, &self.ux), (&mut y, &self.uy)] {
                if u.len() <= 12 {
                    axis.bold = u.clone();
                    axis.light.clear();
                }
            }
        }
        (x, y)
    }
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn render_response_surface(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    z_label: &str,
    points: &[(f64, f64, f64)],
    log_x: bool,
    log_y: bool,
) -> Result<Image> {
    let (cells, kept, repeated) = merge_cells(points, log_x, log_y);
    if kept == 0 {
        return Err(no_data(path, "no point with drawable x and y"));
    }
    let grid = Grid::new(&cells, log_x, log_y);
    let zs: Vec<f64> = cells.iter().map(|c| c.z).collect();
    let z = ZScale::new(&zs);
    let z_title = z.title(z_label);
    let missing = zs.iter().filter(|z| !z.is_finite()).count();
    let subtitle = surface_subtitle(kept, repeated, missing, &z_title);
    let (y0, y1) = grid.range(&grid.uy, &grid.ey, log_y);
    // wide enough for the colour bar's title
    let side = SIDE.max(text_width(&z_title, LEGEND_SIZE) + 24);
    let layout = Layout::new(Some(&subtitle), &Axis::new(y0, y1, log_y, 8), side);
    let (x, y) = grid.axes(layout.plot_for_size(SIZE));
    let frame = Frame {
        size: SIZE,
        title,
        subtitle: Some(&subtitle),
        layout,
        x,
        y,
        x_label,
        y_label,
        grid: !grid.lattice,
    };
    chart_figure(path, &frame, |root, chart| {
        if grid.lattice {
            draw_tiles(root, path, chart, &grid, &cells, &z)?;
        } else {
            draw_discs(root, path, chart, &cells, &z)?;
        }
        draw_scale(root, path, chart, &z, &z_title, side)
    })
}

/// A tile per cell, and its value in it when there are few enough tiles to read.
fn draw_tiles(
    root: &Root<'_>,
    path: &Path,
    chart: &mut Chart<'_, '_>,
    grid: &Grid,
    cells: &[Cell],
    z: &ZScale,
) -> Result<()> {
    let (ex, ey) = (&grid.ex, &grid.ey);
    chart
        .draw_series(cells.iter().map(|c| {
            let (i, j) = grid.index(c);
            Rectangle::new(
                [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                z.color(c.z).filled(),
            )
        }))
        .map_err(|e| draw_err(path, e))?;
    if cells.len() > 64 {
        return Ok(());
    }
    for c in cells.iter().filter(|c| c.z.is_finite()) {
        draw_tile_value(root, path, chart, grid, c, z)?;
    }
    Ok(())
}

/// The value of cell `c` in the middle of its tile, where the tile is wide enough for it;
/// white on dark tiles, black on light ones.
fn draw_tile_value(
    root: &Root<'_>,
    path: &Path,
    chart: &Chart<'_, '_>,
    grid: &Grid,
    c: &Cell,
    z: &ZScale,
) -> Result<()> {
    let (ex, ey) = (&grid.ex, &grid.ey);
    let (i, j) = grid.index(c);
    let mid = chart.backend_coord(&(
        mid_of(ex[i], ex[i + 1], grid.log_x),
        mid_of(ey[j], ey[j + 1], grid.log_y),
    ));
    let text = if c.z.abs() <= 1e-12 * z.lim {
        "0".to_string()
    } else {
        format_value(c.z)
    };
    let left = chart.backend_coord(&(ex[i], ey[j])).0;
    let right = chart.backend_coord(&(ex[i + 1], ey[j])).0;
    if (right - left).abs() < text_width(&text, LEGEND_SIZE - 2.0) as i32 + 8 {
        return Ok(());
    }
    let bg = z.color(c.z);
    let luma = 0.299 * f64::from(bg.0) + 0.587 * f64::from(bg.1) + 0.114 * f64::from(bg.2);
    let ink = if luma < 128.0 { WHITE } else { BLACK };
    let anchor = (HPos::Center, VPos::Center);
    draw_text(root, path, &text, mid, LEGEND_SIZE - 2.0, ink, anchor, true)
}

/// A disc per cell (scattered points), outlined.
fn draw_discs(
    root: &Root<'_>,
    path: &Path,
    chart: &Chart<'_, '_>,
    cells: &[Cell],
    z: &ZScale,
) -> Result<()> {
    let de = |e| draw_err(path, e);
    for c in cells {
        let at = chart.backend_coord(&(c.x, c.y));
        root.draw(&Circle::new(at, 9, z.color(c.z).filled()))
            .map_err(de)?;
        root.draw(&Circle::new(at, 9, BLACK.mix(0.6).stroke_width(1)))
            .map_err(de)?;
    }
    Ok(())
}

/// The colour bar's title, the plot's frame redrawn over the tiles, and the colour bar.
fn draw_scale(
    root: &Root<'_>,
    path: &Path,
    chart: &Chart<'_, '_>,
    z: &ZScale,
    z_title: &str,
    side: u32,
) -> Result<()> {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let anchor = (HPos::Right, VPos::Bottom);
    let at = (SIZE.0 as i32 - 12, yr.start + 18);
    draw_text(root, path, z_title, at, LEGEND_SIZE, BLACK, anchor, true)?;
    root.draw(&Rectangle::new(
        [(xr.start, yr.start), (xr.end - 1, yr.end - 1)],
        BLACK.stroke_width(1),
    ))
    .map_err(|e| draw_err(path, e))?;
    let x0 = SIZE.0 as i32 - side as i32 + 12;
    let span = (yr.start + 30, yr.end - 30);
    let cmap = |v| z.scale(v);
    draw_colorbar(root, path, x0, span, (z.c0, z.c1), &cmap, "", &[], None)
}

/// Middle of a tile edge pair (geometric on a log axis).
fn mid_of(a: f64, b: f64, log: bool) -> f64 {
    if log { (a * b).sqrt() } else { 0.5 * (a + b) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_midpoints_in_axis_space() {
        assert_eq!(edges(&[1.0, 2.0, 4.0], false), vec![0.5, 1.5, 3.0, 5.0]);
        let e = edges(&[1.0, 100.0], true);
        for (got, want) in e.iter().zip([0.1, 10.0, 1000.0]) {
            assert!((got / want - 1.0).abs() < 1e-12, "{e:?}");
        }
        assert_eq!(edges(&[3.0], false), vec![2.5, 3.5]);
    }
}
