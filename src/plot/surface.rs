//! Response surfaces: a value z over two parameters (x, y), e.g. a tumbling count over
//! Kb × K from a campaign summary. Points on a lattice (a sweep's product of axes) are
//! drawn as tiles reaching halfway to the neighbouring values (in log space on a log
//! axis); scattered points as coloured discs. Colour: viridis with a colour bar.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::axis::{Axis, extent, padded};
use super::colormap::{MISSING, diverging, sequential};
use super::fields::draw_colorbar;
use super::text::{draw_text, text_width};
use super::{
    Image, LEGEND_SIZE, Layout, Result, build_chart, draw_err, draw_title, no_data, render,
};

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

#[allow(clippy::too_many_arguments)]
pub(super) fn render_response_surface(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    z_label: &str,
    points: &[(f64, f64, f64)],
    log_x: bool,
    log_y: bool,
) -> Result<Image> {
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    let kept: Vec<(f64, f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| ok(p.0, log_x) && ok(p.1, log_y))
        .collect();
    if kept.is_empty() {
        return Err(no_data(path, "no point with drawable x and y"));
    }
    // Merge repeated (x, y): mean of finite z.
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
    for c in &mut cells {
        if c.2.is_finite() {
            c.2 /= c.3 as f64;
        }
    }
    let ux = distinct(cells.iter().map(|c| c.0));
    let uy = distinct(cells.iter().map(|c| c.1));
    let lattice = ux.len() * uy.len() <= 4 * cells.len();
    let zs: Vec<f64> = cells.iter().map(|c| c.2).collect();
    let (z0, z1) = extent(&zs, false).unwrap_or((0.0, 1.0));
    let (z0, z1) = if z1 > z0 {
        (z0, z1)
    } else {
        (z0 - 0.5, z1 + 0.5)
    };
    // Signed values: a diverging map centred on 0; positive values over two decades or
    // more: viridis over log10; otherwise viridis.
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
    let scale = move |v: f64| -> RGBColor {
        if signed {
            diverging(0.5 + 0.5 * v / lim)
        } else {
            sequential((v - c0) / (c1 - c0))
        }
    };
    let color = |z: f64| {
        if z.is_finite() {
            scale(if logz { z.log10() } else { z })
        } else {
            MISSING
        }
    };
    let z_title = if logz {
        format!("log₁₀ {z_label}")
    } else {
        z_label.to_string()
    };
    let z_label = z_title.as_str();
    let (ex, ey) = (edges(&ux, log_x), edges(&uy, log_y));
    let range = |u: &[f64], e: &[f64], log: bool| {
        if lattice {
            (e[0], e[e.len() - 1])
        } else {
            let (a, b) = extent(u, log).expect("non-empty");
            padded(a, b, log, 0.06)
        }
    };
    let (x0, x1) = range(&ux, &ex, log_x);
    let (y0, y1) = range(&uy, &ey, log_y);
    let mut subtitle = format!("{} points", kept.len());
    if repeated > 0 {
        subtitle.push_str(&format!(
            "; {repeated} share (x, y) with another: the mean is shown"
        ));
    }
    let missing = zs.iter().filter(|z| !z.is_finite()).count();
    if missing > 0 {
        subtitle.push_str(&format!("; {missing} without {z_label} (grey)"));
    }
    let probe_y = Axis::new(y0, y1, log_y, 8);
    // wide enough for the colour bar's title
    let side = SIDE.max(text_width(z_label, LEGEND_SIZE) + 24);
    let layout = Layout::new(Some(&subtitle), &probe_y, side);
    let plot_px = layout.plot_for_size(SIZE);
    let mut x = Axis::new(x0, x1, log_x, (plot_px.0 / 130).clamp(3, 10) as usize);
    let mut y = Axis::new(y0, y1, log_y, (plot_px.1 / 80).clamp(2, 8) as usize);
    // A lattice is labelled at its own values (tile centres), not at round numbers between.
    if lattice {
        for (axis, u) in [(&mut x, &ux), (&mut y, &uy)] {
            if u.len() <= 12 {
                axis.bold = u.clone();
                axis.light.clear();
            }
        }
    }
    let index = |u: &[f64], v: f64| u.iter().position(|&w| w == v).expect("distinct value");

    render(path, SIZE, |root| {
        draw_title(root, path, title, Some(&subtitle))?;
        let mut chart = build_chart(
            root,
            path,
            &layout,
            x.clone(),
            y.clone(),
            x_label,
            y_label,
            !lattice,
        )?;
        let de = |e| draw_err(path, e);
        if lattice {
            chart
                .draw_series(cells.iter().map(|c| {
                    let (i, j) = (index(&ux, c.0), index(&uy, c.1));
                    Rectangle::new(
                        [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                        color(c.2).filled(),
                    )
                }))
                .map_err(de)?;
            // The value in each tile, when there are few enough to read.
            if cells.len() <= 64 {
                for c in cells.iter().filter(|c| c.2.is_finite()) {
                    let (i, j) = (index(&ux, c.0), index(&uy, c.1));
                    let mid = chart.backend_coord(&(
                        mid_of(ex[i], ex[i + 1], log_x),
                        mid_of(ey[j], ey[j + 1], log_y),
                    ));
                    let text = if c.2.abs() <= 1e-12 * z0.abs().max(z1.abs()) {
                        "0".to_string()
                    } else {
                        super::axis::format_value(c.2)
                    };
                    // Only where the tile is wide enough for its value.
                    let left = chart.backend_coord(&(ex[i], ey[j])).0;
                    let right = chart.backend_coord(&(ex[i + 1], ey[j])).0;
                    if (right - left).abs() < text_width(&text, LEGEND_SIZE - 2.0) as i32 + 8 {
                        continue;
                    }
                    let bg = color(c.2);
                    let light =
                        0.299 * f64::from(bg.0) + 0.587 * f64::from(bg.1) + 0.114 * f64::from(bg.2)
                            < 128.0;
                    let ink = if light { WHITE } else { BLACK };
                    draw_text(
                        root,
                        path,
                        &text,
                        mid,
                        LEGEND_SIZE - 2.0,
                        ink,
                        (HPos::Center, VPos::Center),
                        true,
                    )?;
                }
            }
        } else {
            for c in &cells {
                let at = chart.backend_coord(&(c.0, c.1));
                root.draw(&Circle::new(at, 9, color(c.2).filled()))
                    .map_err(de)?;
                root.draw(&Circle::new(at, 9, BLACK.mix(0.6).stroke_width(1)))
                    .map_err(de)?;
            }
        }
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        draw_text(
            root,
            path,
            z_label,
            (SIZE.0 as i32 - 12, yr.start + 18),
            LEGEND_SIZE,
            BLACK,
            (HPos::Right, VPos::Bottom),
            true,
        )?;
        root.draw(&Rectangle::new(
            [(xr.start, yr.start), (xr.end - 1, yr.end - 1)],
            BLACK.stroke_width(1),
        ))
        .map_err(de)?;
        draw_colorbar(
            root,
            path,
            SIZE.0 as i32 - side as i32 + 12,
            (yr.start + 30, yr.end - 30),
            (c0, c1),
            &scale,
            "",
            &[],
            None,
        )
    })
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
