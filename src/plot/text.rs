//! Text drawing with correct glyph spacing. plotters' ab_glyph backend places each glyph
//! bitmap at the pen position without its left side bearing, which makes letter spacing
//! uneven ("displacem ent"); we draw glyph by glyph, shifting each by its bearing read
//! from the embedded font's `hmtx` table.

use std::collections::HashMap;
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{FONT_BYTES, Result, Root, draw_err, ensure_fonts, font};

/// The few font metrics we need: left side bearings by character, and the scale from
/// font units to pixels per pixel of font size.
struct Metrics {
    lsb: HashMap<char, i16>,
    /// Font units of (ascender − descender): ab_glyph scales so that this is `size` px.
    height_units: f64,
}

fn metrics() -> &'static Option<Metrics> {
    static METRICS: OnceLock<Option<Metrics>> = OnceLock::new();
    METRICS.get_or_init(|| parse_metrics(FONT_BYTES))
}

fn be16(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_be_bytes([*b.get(at)?, *b.get(at + 1)?]))
}

fn be32(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_be_bytes([
        *b.get(at)?,
        *b.get(at + 1)?,
        *b.get(at + 2)?,
        *b.get(at + 3)?,
    ]))
}

/// Offset of the table `tag` in a TrueType file.
fn table(b: &[u8], tag: &[u8; 4]) -> Option<usize> {
    let n = be16(b, 4)? as usize;
    (0..n)
        .map(|i| 12 + 16 * i)
        .find(|&r| b.get(r..r + 4) == Some(&tag[..]))
        .and_then(|r| be32(b, r + 8))
        .map(|o| o as usize)
}

/// Character → glyph id for the printable BMP range we use (cmap format 4).
fn char_to_glyph(b: &[u8]) -> Option<HashMap<char, u16>> {
    let cmap = table(b, b"cmap")?;
    let n = be16(b, cmap + 2)? as usize;
    let sub = (0..n)
        .map(|i| cmap + 4 + 8 * i)
        .filter_map(|r| Some((be16(b, r)?, be16(b, r + 2)?, be32(b, r + 4)? as usize)))
        .find(|&(p, e, off)| ((p == 3 && e == 1) || p == 0) && be16(b, cmap + off) == Some(4))
        .map(|(_, _, off)| cmap + off)?;
    let segs = be16(b, sub + 6)? as usize / 2;
    let ends = sub + 14;
    let starts = ends + 2 * segs + 2;
    let deltas = starts + 2 * segs;
    let ranges = deltas + 2 * segs;
    let mut map = HashMap::new();
    for s in 0..segs {
        let (end, start) = (be16(b, ends + 2 * s)?, be16(b, starts + 2 * s)?);
        let delta = be16(b, deltas + 2 * s)?;
        let range = be16(b, ranges + 2 * s)? as usize;
        for code in start..=end.min(0x3000) {
            if code == 0xFFFF {
                break;
            }
            let glyph = if range == 0 {
                code.wrapping_add(delta)
            } else {
                let at = ranges + 2 * s + range + 2 * usize::from(code - start);
                match be16(b, at)? {
                    0 => 0,
                    g => g.wrapping_add(delta),
                }
            };
            if let Some(c) = char::from_u32(u32::from(code)) {
                map.insert(c, glyph);
            }
        }
        if end >= 0x3000 {
            break;
        }
    }
    Some(map)
}

fn parse_metrics(b: &[u8]) -> Option<Metrics> {
    let hhea = table(b, b"hhea")?;
    let ascender = be16(b, hhea + 4)? as i16;
    let descender = be16(b, hhea + 6)? as i16;
    let n_hmetrics = be16(b, hhea + 34)? as usize;
    let hmtx = table(b, b"hmtx")?;
    let lsb_of = |g: usize| -> Option<i16> {
        let at = if g < n_hmetrics {
            hmtx + 4 * g + 2
        } else {
            hmtx + 4 * n_hmetrics + 2 * (g - n_hmetrics)
        };
        be16(b, at).map(|v| v as i16)
    };
    let lsb = char_to_glyph(b)?
        .into_iter()
        .filter_map(|(c, g)| Some((c, lsb_of(usize::from(g))?)))
        .collect();
    Some(Metrics {
        lsb,
        height_units: f64::from(ascender) - f64::from(descender),
    })
}

/// Left side bearing of `c` at `size`, in whole pixels as ab_glyph rounds it.
fn bearing_px(c: char, size: f64) -> i32 {
    match metrics() {
        Some(m) => m.lsb.get(&c).map_or(0, |&l| {
            (f64::from(l) * size / m.height_units).floor() as i32
        }),
        None => 0,
    }
}

/// Advance width of `text` at `size` in pixels (with kerning, as plotters measures it).
pub(super) fn text_width(text: &str, size: f64) -> u32 {
    ensure_fonts();
    font(size)
        .box_size(text)
        .map(|(w, _)| w)
        .unwrap_or((0.6 * size * text.chars().count() as f64) as u32)
}

/// Draw `text` with its anchor (`h`, `v`) at absolute pixel `at` of `root`; `upright`
/// false draws it rotated to read bottom-to-top (y-axis labels).
#[allow(clippy::too_many_arguments)]
pub(super) fn draw_text(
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
        let m = metrics().as_ref().expect("embedded font parses");
        assert!(m.height_units > 1000.0);
        // DejaVu Sans at 30 px: 'i' and 'm' have a 2 px bearing, 't' and 'y' none.
        assert_eq!(bearing_px('i', 30.0), 2);
        assert_eq!(bearing_px('m', 30.0), 2);
        assert_eq!(bearing_px('t', 30.0), 0);
        assert_eq!(bearing_px('y', 30.0), 0);
        assert!(m.lsb.contains_key(&'⁻') && m.lsb.contains_key(&'ω') && m.lsb.contains_key(&'×'));
    }
}
