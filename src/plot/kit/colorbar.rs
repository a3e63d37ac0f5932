//! Colour bars: a vertical ramp of a colour map with ticks, a title, optional marks (e.g.
//! the frame times) and an optional note below.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::axis::Axis;
use super::canvas::{Root, draw_err};
use super::text::{LEGEND_SIZE, TICK_SIZE, draw_text};
use crate::plot::Result;

const BAR_WIDTH: i32 = 26;

/// A vertical colour bar at absolute pixel column `x0`, from `y0` (value `hi`) to `y1`
/// (value `lo`), with ticks, a title above it, optional tick marks at `marks` on its left
/// side and an optional note below it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_colorbar(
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
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    };
    let bar = Bar {
        x0: x0 + 8,
        y0,
        y1,
        lo,
        hi,
    };
    bar.draw_ramp(root, path, cmap)?;
    bar.draw_ticks(root, path)?;
    bar.draw_marks(root, path, marks)?;
    bar.draw_titles(root, path, label, note)
}

/// The bar's pixel column and span, and the values at its ends.
struct Bar {
    x0: i32,
    y0: i32,
    y1: i32,
    lo: f64,
    hi: f64,
}

impl Bar {
    fn height(&self) -> i32 {
        (self.y1 - self.y0).max(2)
    }

    fn y_of(&self, v: f64) -> i32 {
        let (lo, hi) = (self.lo, self.hi);
        self.y0 + ((hi - v) / (hi - lo) * f64::from(self.height())).round() as i32
    }

    /// One pixel row per colour, then the bar's outline.
    fn draw_ramp(
        &self,
        root: &Root<'_>,
        path: &Path,
        cmap: &dyn Fn(f64) -> RGBColor,
    ) -> Result<()> {
        let de = |e| draw_err(path, e);
        let (x0, y0, h) = (self.x0, self.y0, self.height());
        let value_at = |py: i32| self.hi - (self.hi - self.lo) * f64::from(py - y0) / f64::from(h);
        for py in y0..self.y1 {
            root.draw(&Rectangle::new(
                [(x0, py), (x0 + BAR_WIDTH, py + 1)],
                cmap(value_at(py)).filled(),
            ))
            .map_err(de)?;
        }
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + BAR_WIDTH, self.y1)],
            BLACK.stroke_width(1),
        ))
        .map_err(de)
    }

    /// Ticks and their labels on the right side.
    fn draw_ticks(&self, root: &Root<'_>, path: &Path) -> Result<()> {
        let axis = Axis::new(
            self.lo,
            self.hi,
            false,
            ((self.height() / 70) as usize).clamp(2, 8),
        );
        let right = self.x0 + BAR_WIDTH;
        for &v in &axis.bold {
            let py = self.y_of(v);
            root.draw(&PathElement::new(
                vec![(right, py), (right + 6, py)],
                BLACK.stroke_width(1),
            ))
            .map_err(|e| draw_err(path, e))?;
            let anchor = (HPos::Left, VPos::Center);
            let at = (right + 10, py);
            draw_text(
                root,
                path,
                &axis.label(v),
                at,
                TICK_SIZE,
                BLACK,
                anchor,
                true,
            )?;
        }
        Ok(())
    }

    /// Short marks on the left side at `marks` inside the bar's range.
    fn draw_marks(&self, root: &Root<'_>, path: &Path, marks: &[f64]) -> Result<()> {
        for &m in marks.iter().filter(|m| (self.lo..=self.hi).contains(*m)) {
            let py = self.y_of(m);
            root.draw(&PathElement::new(
                vec![(self.x0 - 7, py), (self.x0, py)],
                BLACK.stroke_width(2),
            ))
            .map_err(|e| draw_err(path, e))?;
        }
        Ok(())
    }

    /// The title above the bar and the note below it.
    fn draw_titles(
        &self,
        root: &Root<'_>,
        path: &Path,
        label: &str,
        note: Option<&str>,
    ) -> Result<()> {
        let anchor = (HPos::Center, VPos::Bottom);
        let at = (self.x0 + BAR_WIDTH / 2, self.y0 - 10);
        draw_text(root, path, label, at, LEGEND_SIZE, BLACK, anchor, true)?;
        if let Some(note) = note {
            let grey = RGBColor(70, 70, 70);
            let anchor = (HPos::Left, VPos::Top);
            let at = (self.x0 - 4, self.y1 + 14);
            draw_text(root, path, note, at, TICK_SIZE - 4.0, grey, anchor, true)?;
        }
        Ok(())
    }
}
