//! Figures as PNG (plotters, with an embedded font).
