//! Legends: a framed box of line samples and markers with their labels, placed in the
//! corner of the plotting area that covers no data (or beside the plot).

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::canvas::{Root, draw_err};
use super::marks::{Marker, draw_marker};
use super::text::{LEGEND_SIZE, draw_text, text_width};
use crate::plot::Result;

/// Corner of the plotting area for a legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Corner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

/// One legend line: a line sample and/or a marker, then the label.
#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub(crate) label: String,
    pub(crate) color: RGBColor,
    pub(crate) line: Option<u32>,
    pub(crate) dashed: bool,
    pub(crate) marker: Option<(Marker, i32)>,
}

impl LegendEntry {
    /// A marker and its label.
    pub(crate) fn marker(label: impl Into<String>, color: RGBColor, marker: (Marker, i32)) -> Self {
        LegendEntry {
            label: label.into(),
            color,
            line: None,
            dashed: false,
            marker: Some(marker),
        }
    }

    /// The dashed y = x reference line of a parity plot.
    pub(crate) fn identity(color: RGBColor) -> Self {
        LegendEntry {
            label: "y = x".into(),
            color,
            line: Some(2),
            dashed: true,
            marker: None,
        }
    }
}

pub(crate) const LEGEND_PAD: i32 = 10;
pub(crate) const LEGEND_SAMPLE: i32 = 34;
pub(crate) const LEGEND_INSET: i32 = 14;
pub(crate) const LEGEND_ROW: i32 = (LEGEND_SIZE * 1.45) as i32;

/// Pixel size of the legend box for `entries`.
pub(crate) fn legend_size(entries: &[LegendEntry]) -> (i32, i32) {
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
pub(crate) fn corner_origin(plot_px: (u32, u32), corner: Corner, size: (i32, i32)) -> (i32, i32) {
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
pub(crate) fn free_corner(
    plot_px: (u32, u32),
    size: (i32, i32),
    samples: &[(f64, f64)],
) -> Option<Corner> {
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
pub(crate) fn draw_legend(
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
