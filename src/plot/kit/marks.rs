//! Marks on a chart: the marker shapes of points, and body polylines (a lone finite point
//! is drawn as a dot).

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{Root, draw_err};
use super::layout::Chart;
use crate::plot::Result;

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

pub(crate) const MARKERS: [Marker; 7] = [
    Marker::Circle,
    Marker::Square,
    Marker::TriangleUp,
    Marker::Diamond,
    Marker::TriangleDown,
    Marker::Cross,
    Marker::Plus,
];

/// Draw a marker of radius `r` pixels centred on absolute pixel `(x, y)` of `root`.
pub(crate) fn draw_marker(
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

/// Split a body polyline into runs of finite points.
pub(crate) fn finite_runs(points: &[[f64; 2]]) -> Vec<Vec<(f64, f64)>> {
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

/// Draw `body` on `chart` as polylines of `width` pixels through its finite points; with
/// `dot`, a run of a single point becomes a dot of that radius.
pub(crate) fn draw_body(
    chart: &mut Chart<'_, '_>,
    path: &Path,
    body: &[[f64; 2]],
    color: RGBColor,
    (width, dot): (u32, Option<i32>),
) -> Result<()> {
    let de = |e| draw_err(path, e);
    for run in finite_runs(body) {
        if let (1, Some(dot)) = (run.len(), dot) {
            chart
                .draw_series(std::iter::once(Circle::new(run[0], dot, color.filled())))
                .map_err(de)?;
        } else {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    run,
                    color.stroke_width(width),
                )))
                .map_err(de)?;
        }
    }
    Ok(())
}
