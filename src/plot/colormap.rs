//! Colours: the categorical palette, a sequential ramp (viridis) for time and a diverging
//! map (ColorBrewer RdBu, blue = negative, red = positive) for signed fields.

use plotters::style::RGBColor;

/// Ten well-separated categorical colours (the "tab10" palette).
pub(super) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

pub(super) fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

const RDBU: [(u8, u8, u8); 11] = [
    (5, 48, 97),
    (33, 102, 172),
    (67, 147, 195),
    (146, 197, 222),
    (209, 229, 240),
    (247, 247, 247),
    (253, 219, 199),
    (244, 165, 130),
    (214, 96, 77),
    (178, 24, 43),
    (103, 0, 31),
];

fn interpolate(stops: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.5 } else { t.clamp(0.0, 1.0) };
    let x = t * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (stops[i], stops[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Viridis over t in [0, 1], stopping short of the pale yellow end so that the last
/// colour stays visible on white.
pub(super) fn time_ramp(t: f64) -> RGBColor {
    interpolate(&VIRIDIS, 0.9 * t)
}

/// Full viridis over t in [0, 1] (dark purple → yellow), for magnitudes.
pub(super) fn sequential(t: f64) -> RGBColor {
    interpolate(&VIRIDIS, t)
}

/// Diverging RdBu over t in [0, 1]: 0 deep blue, 0.5 white-grey, 1 deep red.
pub(super) fn diverging(t: f64) -> RGBColor {
    interpolate(&RDBU, t)
}

/// Colour for NaN cells of a field.
pub(super) const MISSING: RGBColor = RGBColor(150, 150, 150);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_hit_their_ends() {
        assert_eq!(diverging(0.0), RGBColor(5, 48, 97));
        assert_eq!(diverging(0.5), RGBColor(247, 247, 247));
        assert_eq!(diverging(1.0), RGBColor(103, 0, 31));
        assert_eq!(diverging(7.0), diverging(1.0));
        assert_eq!(time_ramp(0.0), RGBColor(68, 1, 84));
        let _ = time_ramp(f64::NAN);
    }
}
