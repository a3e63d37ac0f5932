//! Colours: the categorical palette (Okabe–Ito, colour-blind safe), fixed colours for the
//! categories that recur across figures (orbit class, scheme, body, case status), a
//! sequential ramp (plotters' viridis) for magnitudes and time and a diverging map
//! (ColorBrewer RdBu, blue = negative, red = positive; plotters has none) for signed fields.

use plotters::style::RGBColor;
use plotters::style::colors::colormaps::ViridisRGB;

/// Okabe & Ito's colour-blind-safe palette, reordered so that the first colours are the
/// most distinct on white (their yellow is replaced by a dark grey: yellow lines vanish).
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(230, 159, 0),   // orange
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(90, 90, 90),    // dark grey
    RGBColor(160, 120, 20),  // ochre
];

pub(crate) fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A category that keeps one colour in every figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CategoryKind {
    /// Orbit classes of SPEC §4 (rigid, springy, C, S, complex).
    OrbitClass,
    /// Fluid–structure schemes (explicit, implicit, implicit_cn).
    Scheme,
    /// Bodies of a scene by index or name (f1, f2, membrane, wall …).
    Body,
    /// Case states of a campaign (done, unstable, failed, …).
    Status,
}

impl CategoryKind {
    /// The kind a column name denotes (`orbit_class`, `f1_orbit_class`, `scheme`, `status`).
    pub fn of_column(column: &str) -> Option<CategoryKind> {
        if column == "orbit_class" || column.ends_with("_orbit_class") {
            Some(CategoryKind::OrbitClass)
        } else if column == "scheme" {
            Some(CategoryKind::Scheme)
        } else if column == "status" || column == "state" {
            Some(CategoryKind::Status)
        } else {
            None
        }
    }
}

/// The fixed colour of category `name` of `kind`, or `None` for a name outside the known
/// set (it then takes a palette colour by position). Stiff → deformed orbit classes run
/// blue → vermillion, so a map reads as a ramp even to a colour-blind reader.
pub fn category_color(kind: CategoryKind, name: &str) -> Option<RGBColor> {
    let i = match kind {
        CategoryKind::OrbitClass => match name {
            "rigid" => 0,
            "springy" => 2,
            "C" => 1,
            "S" => 4,
            "complex" => 3,
            _ => return None,
        },
        CategoryKind::Scheme => match name {
            "explicit" => 0,
            "implicit" => 2,
            "implicit_cn" => 4,
            "stokes" => 5,
            "stokeslet" => 7,
            _ => return None,
        },
        CategoryKind::Body => body_index(name)? % PALETTE.len(),
        CategoryKind::Status => match name {
            "done" => 2,
            "unstable" => 1,
            "failed" => 3,
            "running" => 0,
            "partial" => 5,
            "pending" => 6,
            _ => return None,
        },
    };
    Some(PALETTE[i])
}

/// Index of a body name: `f1` → 0, `f2` → 1, `body 3` → 2, `membrane` → 0.
fn body_index(name: &str) -> Option<usize> {
    let digits: String = name.chars().filter(|c| c.is_ascii_digit()).collect();
    match digits.parse::<usize>() {
        Ok(k) if k >= 1 => Some(k - 1),
        _ if name.contains("membrane") || name.contains("filament") => Some(0),
        _ => None,
    }
}

/// The colour of category `name` (the `k`-th seen) of `kind`: its fixed colour if it has
/// one, else a palette colour not used by the fixed set when possible.
pub fn category_or_palette(kind: Option<CategoryKind>, name: &str, k: usize) -> RGBColor {
    kind.and_then(|c| category_color(c, name))
        .unwrap_or_else(|| palette(k))
}

/// The known names of `kind`, in their legend order (stiff → deformed for orbit classes).
pub fn known_names(kind: CategoryKind) -> &'static [&'static str] {
    match kind {
        CategoryKind::OrbitClass => &["rigid", "springy", "C", "S", "complex"],
        CategoryKind::Scheme => &["explicit", "implicit", "implicit_cn", "stokes", "stokeslet"],
        CategoryKind::Body => &[],
        CategoryKind::Status => &[
            "done", "unstable", "failed", "running", "partial", "pending",
        ],
    }
}

/// The kind whose known names include every one of `names` (ignoring "(missing)"), if any:
/// so a figure of orbit classes gets their fixed colours without being told.
pub fn infer_kind(names: &[&str]) -> Option<CategoryKind> {
    let named: Vec<&&str> = names.iter().filter(|n| **n != "(missing)").collect();
    if named.is_empty() {
        return None;
    }
    [
        CategoryKind::OrbitClass,
        CategoryKind::Scheme,
        CategoryKind::Status,
    ]
    .into_iter()
    .find(|&k| named.iter().all(|n| known_names(k).contains(n)))
}

/// The fixed colour of body `k` (0-based) of a scene.
pub fn body_color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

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

/// `t` clamped to [0, 1], NaN taken as the middle.
fn unit(t: f64) -> f64 {
    if t.is_nan() { 0.5 } else { t.clamp(0.0, 1.0) }
}

fn interpolate(stops: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let x = unit(t) * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (stops[i], stops[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// plotters' viridis at `t` (NaN-safe: plotters' own clamp does not take NaN).
fn viridis(t: f64) -> RGBColor {
    ViridisRGB::get_color(unit(t))
}

/// Viridis over t in [0, 1], stopping short of the pale yellow end so that the last
/// colour stays visible on white.
pub(crate) fn time_ramp(t: f64) -> RGBColor {
    viridis(0.9 * unit(t))
}

/// Full viridis over t in [0, 1] (dark purple → yellow), for magnitudes.
pub(crate) fn sequential(t: f64) -> RGBColor {
    viridis(t)
}

/// Diverging RdBu over t in [0, 1]: 0 deep blue, 0.5 white-grey, 1 deep red.
pub(crate) fn diverging(t: f64) -> RGBColor {
    interpolate(&RDBU, t)
}

/// Colour for NaN cells of a field.
pub(crate) const MISSING: RGBColor = RGBColor(150, 150, 150);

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

    #[test]
    fn viridis_is_plotters_and_takes_nan() {
        // plotters' stops at both ends; the time ramp stops at 0.9 of the way.
        assert_eq!(sequential(0.0), RGBColor(68, 1, 84));
        assert_eq!(sequential(1.0), RGBColor(254, 232, 37));
        assert_eq!(time_ramp(1.0), ViridisRGB::get_color(0.9));
        // Out of range clamps; NaN (which plotters' clamp would panic on) is the middle.
        assert_eq!(sequential(3.0), sequential(1.0));
        assert_eq!(sequential(-1.0), sequential(0.0));
        assert_eq!(sequential(f64::NAN), sequential(0.5));
    }

    #[test]
    fn fixed_categories_have_distinct_colours() {
        let classes = ["rigid", "springy", "C", "S", "complex"];
        let colours: Vec<RGBColor> = classes
            .iter()
            .map(|c| category_color(CategoryKind::OrbitClass, c).unwrap())
            .collect();
        for i in 0..colours.len() {
            for j in 0..i {
                assert_ne!(colours[i], colours[j], "{} and {}", classes[i], classes[j]);
            }
        }
        assert_ne!(
            category_color(CategoryKind::Body, "f1"),
            category_color(CategoryKind::Body, "f2")
        );
        assert_eq!(category_color(CategoryKind::OrbitClass, "tumbling"), None);
        assert_eq!(
            CategoryKind::of_column("f2_orbit_class"),
            Some(CategoryKind::OrbitClass)
        );
    }
}
