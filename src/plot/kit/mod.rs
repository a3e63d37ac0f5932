//! The plotting kit under every figure: axes and their ticks, text in the embedded font,
//! colours, markers and body polylines, legends, colour bars, the chart layout and the
//! in-memory canvas. Figures (the sibling modules of `plot`) are built from these.

pub(crate) mod axis;
pub(crate) mod canvas;
pub(crate) mod colorbar;
pub(crate) mod colormap;
pub(crate) mod layout;
pub(crate) mod legend;
pub(crate) mod marks;
pub(crate) mod text;
