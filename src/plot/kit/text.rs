//! Text: the embedded font, its sizes, and drawing with correct glyph spacing. plotters'
//! ab_glyph backend places each glyph bitmap at the pen position without its left side
//! bearing, which makes letter spacing uneven ("displacem ent"); we draw glyph by glyph,
//! shifting each by its bearing from ab_glyph's metrics of the embedded font.

use std::sync::{Once, OnceLock};

use ab_glyph::{Font, FontRef};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::canvas::{Root, draw_err};
use crate::plot::Result;

/// The font family name under which the embedded DejaVu Sans is registered.
pub const FONT_FAMILY: &str = "DejaVu Sans";

static FONT_BYTES: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
static FONTS: Once = Once::new();

pub(crate) const TITLE_SIZE: f64 = 30.0;
pub(crate) const SUBTITLE_SIZE: f64 = 22.0;
pub(crate) const AXIS_LABEL_SIZE: f64 = 24.0;
pub(crate) const TICK_SIZE: f64 = 20.0;
pub(crate) const LEGEND_SIZE: f64 = 20.0;

/// Register the embedded font with plotters (once per process), under [`FONT_FAMILY`]
/// and the generic family names, so that no text falls back to system fonts.
pub fn ensure_fonts() {
    FONTS.call_once(|| {
        for family in [FONT_FAMILY, "sans-serif", "serif", "monospace"] {
            // The bytes are a valid TrueType font shipped with the crate.
            let _ = plotters::style::register_font(family, FontStyle::Normal, FONT_BYTES);
        }
    });
}

pub(crate) fn font(size: f64) -> FontDesc<'static> {
    FontDesc::new(FontFamily::Name(FONT_FAMILY), size, FontStyle::Normal)
}

/// The embedded font as ab_glyph reads it (`None` only if the shipped bytes were broken).
fn face() -> Option<&'static FontRef<'static>> {
    static FACE: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FACE.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
}

/// Left side bearing of `c` at `size`, in whole pixels as ab_glyph rounds it: ab_glyph
/// scales so that (ascent − descent) is `size` pixels.
fn bearing_px(c: char, size: f64) -> i32 {
    face().map_or(0, |f| {
        let lsb = f64::from(f.h_side_bearing_unscaled(f.glyph_id(c)));
        (lsb * size / f64::from(f.height_unscaled())).floor() as i32
    })
}

/// Advance width of `text` at `size` in pixels (with kerning, as plotters measures it).
pub(crate) fn text_width(text: &str, size: f64) -> u32 {
    ensure_fonts();
    font(size)
        .box_size(text)
        .map(|(w, _)| w)
        .unwrap_or((0.6 * size * text.chars().count() as f64) as u32)
}

/// Draw `text` with its anchor (`h`, `v`) at absolute pixel `at` of `root`; `upright`
/// false draws it rotated to read bottom-to-top (y-axis labels).
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_text(
    root: &Root<'_>,
    path: &std::path::Path,
    text: &str,
    at: (i32, i32),
    size: f64,
    color: RGBColor,
    (h, v): (HPos, VPos),
    upright: bool,
) -> Result<()> {
    if text.is_empty() {
        return Ok(());
    }
    ensure_fonts();
    let total = text_width(text, size) as i32;
    let start = match h {
        HPos::Left => 0,
        HPos::Center => -total / 2,
        HPos::Right => -total,
    };
    let mut base = font(size).color(&color).pos(Pos::new(HPos::Left, v));
    if !upright {
        base = base.transform(FontTransform::Rotate270);
    }
    let mut byte = 0;
    for c in text.chars() {
        let pen = if byte == 0 {
            0
        } else {
            text_width(&text[..byte], size) as i32
        };
        byte += c.len_utf8();
        if c.is_whitespace() {
            continue;
        }
        let d = start + pen + bearing_px(c, size);
        let pos = if upright {
            (at.0 + d, at.1)
        } else {
            (at.0, at.1 - d)
        };
        let mut buf = [0u8; 4];
        root.draw(&Text::new(&*c.encode_utf8(&mut buf), pos, base.clone()))
            .map_err(|e| draw_err(path, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn font_metrics_parse() {
        let f = face().expect("embedded font parses");
        assert!(f.height_unscaled() > 1000.0);
        // DejaVu Sans at 30 px: 'i' and 'm' have a 2 px bearing, 't' and 'y' none.
        assert_eq!(bearing_px('i', 30.0), 2);
        assert_eq!(bearing_px('m', 30.0), 2);
        assert_eq!(bearing_px('t', 30.0), 0);
        assert_eq!(bearing_px('y', 30.0), 0);
        // The figures' special characters are in the font (glyph 0 is the missing glyph).
        for c in ['⁻', 'ω', '×'] {
            assert_ne!(f.glyph_id(c).0, 0, "{c}");
        }
    }
}
