//! Figures as PNG (plotters' bitmap backend, text in the embedded DejaVu Sans font), one
//! module per figure type over the plotting kit in `kit`: line charts with optional log
//! axes (`line`), parity scatter (`scatter`, `parity`), category maps (`category`),
//! response surfaces (`surface`), body shapes in the channel (`shapes`, `evolution`), and
//! field heatmaps with a colour bar (`field`). `data` turns tables into the plain vectors
//! these take; `tables` joins the two for `ibsweep plot`.
//!
//! Every figure is drawn into memory first and then written atomically (a temporary
//! `*.tmp-<host>-<pid>.png` made durable and renamed over the target). Non-finite values
//! (and non-positive values on a log axis) are skipped; input with nothing left to draw is
//! a [`PlotError::NoData`].

mod category;
pub mod contour;
pub mod data;
mod evolution;
mod field;
mod kit;
mod line;
mod parity;
mod scatter;
mod shapes;
mod surface;
pub mod tables;
pub mod titles;

use std::path::{Path, PathBuf};

use thiserror::Error;

pub use category::category_map;
// `Marker` is public for `Series::with_marker`.
pub use evolution::{EVOLUTION_WIDTH, Evolution, evolution};
pub use field::{FieldPicture, field_heatmap, field_picture};
pub use kit::colormap::{CategoryKind, category_color};
pub use kit::marks::Marker;
pub use kit::text::{FONT_FAMILY, ensure_fonts};
pub use line::{line_plot, line_plot_panels};
pub use parity::{Parity, dominant_level, level_names, parity_figure};
pub use scatter::scatter_parity;
pub use shapes::shapes_on_channel;
pub use surface::response_surface;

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

pub(crate) fn input_err(path: &Path, message: impl Into<String>) -> PlotError {
    PlotError::Input {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

pub(crate) fn no_data(path: &Path, what: impl Into<String>) -> PlotError {
    PlotError::NoData {
        path: path.to_path_buf(),
        what: what.into(),
    }
}

pub(crate) fn draw_err(path: &Path, e: impl std::fmt::Display) -> PlotError {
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

#[cfg(test)]
mod tests;
