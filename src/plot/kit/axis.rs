//! Axes: data ranges with margins, linear or log10 mapping, "nice" tick positions
//! (1-2-5 steps, decades on log axes) and tick label formatting.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

/// One axis of a chart: range, scale and tick positions (bold = labelled, light = grid).
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    pub bold: Vec<f64>,
    pub light: Vec<f64>,
}

impl Axis {
    /// An axis over `[lo, hi]` with about `n_ticks` labelled ticks. For a log axis both
    /// ends must be positive.
    pub fn new(lo: f64, hi: f64, log: bool, n_ticks: usize) -> Axis {
        let (bold, light) = if log {
            log_ticks(lo, hi, n_ticks)
        } else {
            linear_ticks(lo, hi, n_ticks)
        };
        Axis {
            lo,
            hi,
            log,
            bold,
            light,
        }
    }

    /// Position of `v` in [0, 1] along the axis (outside for values beyond the range).
    pub fn fraction(&self, v: f64) -> f64 {
        let (a, b, x) = if self.log {
            (self.lo.log10(), self.hi.log10(), v.log10())
        } else {
            (self.lo, self.hi, v)
        };
        if b == a { 0.5 } else { (x - a) / (b - a) }
    }

    /// Whether `v` can be placed on this axis (finite; positive on a log axis).
    pub fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    /// Tick label for `v`.
    pub fn label(&self, v: f64) -> String {
        let plain = self.bold.iter().all(|b| (1e-3..1e5).contains(&b.abs()));
        if self.log && plain && self.bold.iter().any(|b| !is_decade(*b)) {
            // Decades mixed with 2× and 5× ticks: all as plain numbers (0.01, 0.02, 0.05).
            format_value(v)
        } else if self.log && is_decade(v) {
            decade_label(v.log10().round() as i32)
        } else if self.log {
            format_value(v)
        } else {
            let step = tick_step(&self.bold);
            format_tick(v, step, self.lo.abs().max(self.hi.abs()))
        }
    }
}

impl Ranged for Axis {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let t = self.fraction(*value);
        let t = if t.is_nan() { -1.0 } else { t.clamp(-4.0, 5.0) };
        (f64::from(limit.0) + t * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            let mut all = self.light.clone();
            all.extend_from_slice(&self.bold);
            all
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

/// Finite (and, for `log`, positive) extent of `values`, or `None` if there is none.
pub(crate) fn extent<'a>(
    values: impl IntoIterator<Item = &'a f64>,
    log: bool,
) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for &v in values {
        if v.is_finite() && (!log || v > 0.0) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// Extent padded by `frac` of its span on each side (in log10 space for `log`); a
/// zero-width extent is widened around its value.
pub(crate) fn padded(lo: f64, hi: f64, log: bool, frac: f64) -> (f64, f64) {
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        let (a, b) = if b - a < 1e-12 {
            (a - 0.3, b + 0.3)
        } else {
            (a - frac * (b - a), b + frac * (b - a))
        };
        (10f64.powf(a), 10f64.powf(b))
    } else if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) || hi == lo {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - half, hi + half)
    } else {
        let pad = frac * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// A step of 1, 2 or 5 times a power of ten close to `raw`.
pub(crate) fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let m = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    m * p
}

/// Labelled and grid ticks for a linear axis.
pub(crate) fn linear_ticks(lo: f64, hi: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return (vec![], vec![]);
    }
    let step = nice_step((hi - lo) / n.max(2) as f64);
    let mantissa = (step / 10f64.powf(step.log10().floor())).round();
    let minor = if mantissa == 2.0 {
        step / 4.0
    } else {
        step / 5.0
    };
    (multiples(lo, hi, step), multiples(lo, hi, minor))
}

/// Multiples of `step` inside `[lo, hi]` (with a little tolerance), zero snapped to 0.
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let eps = 1e-9 * step;
    let first = ((lo - eps) / step).ceil() as i64;
    let last = ((hi + eps) / step).floor() as i64;
    if last < first || last - first > 10_000 {
        return vec![];
    }
    (first..=last)
        .map(|k| if k == 0 { 0.0 } else { k as f64 * step })
        .collect()
}

/// Labelled and grid ticks for a log10 axis over positive `[lo, hi]`.
pub(crate) fn log_ticks(lo: f64, hi: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return (vec![], vec![]);
    }
    let (a, b) = (lo.log10(), hi.log10());
    let first = (a - 1e-9).ceil() as i32;
    let last = (b + 1e-9).floor() as i32;
    let in_range = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let decades: Vec<i32> = (first..=last).collect();
    if decades.len() >= 2 {
        let stride = decades.len().div_ceil(n.max(2)).max(1);
        let bold: Vec<f64> = decades
            .iter()
            .filter(|&&d| d.rem_euclid(stride as i32) == 0)
            .map(|&d| 10f64.powi(d))
            .collect();
        let mut light = Vec::new();
        if stride == 1 && decades.len() <= 3 {
            // Two or three decades give only two or three labels: add the 2× and 5× ticks.
            let mut bold = Vec::new();
            for d in (first - 1)..=last {
                for k in 1..=9 {
                    let v = f64::from(k) * 10f64.powi(d);
                    if in_range(v) {
                        if matches!(k, 1 | 2 | 5) {
                            bold.push(v);
                        }
                        light.push(v);
                    }
                }
            }
            return (bold, light);
        }
        if stride == 1 {
            for d in (first - 1)..=last {
                for k in 2..=9 {
                    let v = f64::from(k) * 10f64.powi(d);
                    if in_range(v) {
                        light.push(v);
                    }
                }
            }
        } else {
            light.extend(decades.iter().map(|&d| 10f64.powi(d)));
        }
        return (bold, light);
    }
    // Less than two decades visible: label 1-2-5 multiples, grid every integer multiple.
    let mut bold = Vec::new();
    let mut light = Vec::new();
    for d in (first - 1)..=last {
        for k in 1..=9 {
            let v = f64::from(k) * 10f64.powi(d);
            if in_range(v) {
                if matches!(k, 1 | 2 | 5) {
                    bold.push(v);
                }
                light.push(v);
            }
        }
    }
    if bold.len() < 2 {
        return linear_ticks(lo, hi, n.min(4));
    }
    (bold, light)
}

fn is_decade(v: f64) -> bool {
    v > 0.0 && (v.log10() - v.log10().round()).abs() < 1e-9
}

/// "10⁻³" style label.
fn decade_label(e: i32) -> String {
    format!("10{}", superscript(e))
}

fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// Spacing of consecutive ticks (smallest gap), or 0 for fewer than two.
fn tick_step(ticks: &[f64]) -> f64 {
    ticks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0)
        .fold(0.0, |m: f64, d| if m == 0.0 { d } else { m.min(d) })
}

/// Format a tick value `v` given the tick spacing `step` and the largest magnitude on the
/// axis: plain decimals with just enough digits, or "1.5×10⁻⁴" for extreme magnitudes.
pub(crate) fn format_tick(v: f64, step: f64, max_abs: f64) -> String {
    let scientific = !(1e-3..1e5).contains(&max_abs);
    let is_zero = v == 0.0 || (step > 0.0 && v.abs() < 1e-9 * step);
    if is_zero && (scientific || step <= 0.0) {
        return "0".into();
    }
    let v = if is_zero { 0.0 } else { v };
    let step = if step > 0.0 { step } else { v.abs() };
    if scientific {
        let e = v.abs().log10().floor() as i32;
        let digits = ((f64::from(e) - step.log10().floor()).max(0.0) as usize).min(6);
        let m = v / 10f64.powi(e);
        let ms = format!("{m:.digits$}");
        // Rounding may give "10.0": renormalise.
        let (ms, e) = if ms.trim_start_matches('-').starts_with("10") {
            (format!("{:.digits$}", m / 10.0), e + 1)
        } else {
            (ms, e)
        };
        if ms == "1" {
            decade_label(e)
        } else if ms == "-1" {
            format!("−{}", decade_label(e))
        } else {
            format!("{}×{}", ms.replace('-', "−"), decade_label(e))
        }
    } else {
        let first = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
        // Enough decimals to write the step itself exactly (0.25 needs two, not one).
        let decimals = (first..=6)
            .find(|&d| {
                let scaled = step * 10f64.powi(d as i32);
                (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
            })
            .unwrap_or(6);
        format!("{v:.decimals$}").replace('-', "−")
    }
}

/// A general-purpose short number format for annotations (colour bars, legends).
pub(crate) fn format_value(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        s.replace('-', "−")
    } else {
        let e = a.log10().floor() as i32;
        let m = v / 10f64.powi(e);
        format!(
            "{}×{}",
            format!("{m:.2}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .replace('-', "−"),
            decade_label(e)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_are_1_2_5() {
        assert_eq!(nice_step(0.9), 1.0);
        assert_eq!(nice_step(0.23), 0.2);
        assert_eq!(nice_step(4.0), 5.0);
        assert_eq!(nice_step(8.0), 10.0);
        assert_eq!(nice_step(f64::NAN), 1.0);
    }

    #[test]
    fn linear_ticks_cover_range() {
        let (bold, light) = linear_ticks(-0.03, 1.03, 6);
        assert_eq!(bold, vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]);
        assert!(light.len() > bold.len());
        assert!(linear_ticks(1.0, 1.0, 6).0.is_empty());
    }

    #[test]
    fn log_ticks_use_decades() {
        // Two decades: 1-2-5 labels, so that the axis has more than two.
        let (bold, _) = log_ticks(4e-3, 3e-1, 6);
        assert_eq!(bold.len(), 6, "{bold:?}");
        let a = Axis::new(4e-3, 3e-1, true, 6);
        assert_eq!(a.label(0.01), "0.01");
        assert_eq!(a.label(0.05), "0.05");
        let (bold, _) = log_ticks(3e-5, 2e1, 6);
        assert_eq!(bold.len(), 6);
        assert!((bold[0] - 1e-4).abs() < 1e-18);
        let (bold, _) = log_ticks(1e-12, 1e12, 6);
        assert!(bold.len() <= 7 && bold.len() >= 4, "{bold:?}");
        let (bold, _) = log_ticks(1.5, 8.0, 6);
        assert_eq!(bold, vec![2.0, 5.0]);
    }

    #[test]
    fn tick_formats() {
        assert_eq!(format_tick(0.2, 0.2, 1.0), "0.2");
        // Ticks 0.25 apart: 0.75 is not rounded to 0.8.
        assert_eq!(format_tick(0.75, 0.25, 1.0), "0.75");
        assert_eq!(format_tick(0.5, 0.25, 1.0), "0.50");
        assert_eq!(format_tick(-0.5, 0.5, 1.0), "−0.5");
        assert_eq!(format_tick(200.0, 100.0, 1000.0), "200");
        assert_eq!(format_tick(2e-5, 1e-5, 5e-5), "2×10⁻⁵");
        assert_eq!(format_tick(1e6, 1e6, 5e6), "10⁶");
        assert_eq!(format_tick(1e-17, 0.1, 1.0), "0.0");
        assert_eq!(format_tick(0.0, 2.0, 10.0), "0");
        assert_eq!(format_tick(0.0, 1e-5, 5e-5), "0");
        assert_eq!(decade_label(-3), "10⁻³");
        assert_eq!(format_value(0.012346), "0.01235");
        assert_eq!(format_value(2.5e-7), "2.5×10⁻⁷");
    }

    #[test]
    fn padded_handles_degenerate_extent() {
        assert_eq!(padded(0.0, 0.0, false, 0.05), (-1.0, 1.0));
        let (a, b) = padded(2.0, 2.0, false, 0.05);
        assert!(a < 2.0 && b > 2.0);
        let (a, b) = padded(10.0, 10.0, true, 0.05);
        assert!(a < 10.0 && b > 10.0 && a > 0.0);
    }
}
