//! The surrogate's parity figure: predictions against targets on equal axes with the y = x
//! line, held-out (out-of-fold) predictions as filled discs and the final model's own
//! training-row predictions as open grey rings, log axes when the target spans decades,
//! and one panel per level of a categorical input that dominates the target, each with its
//! own R² (the overall R² hides a poor fit inside a level when the levels are far apart).

use std::path::Path;

use plotters::prelude::*;

use super::axis::{Axis, extent, format_value, padded};
use super::charts::r_squared;
use super::colormap::palette;
use super::{
    Corner, FOOTER_HEIGHT, Image, Layout, LegendEntry, Marker, Result, blit, build_chart,
    corner_origin, draw_err, draw_footer, draw_legend, draw_title, input_err, legend_size, no_data,
    render, render_onto,
};

/// What a parity figure shows.
#[derive(Debug, Clone)]
pub struct Parity<'a> {
    pub title: &'a str,
    /// Axis quantity with its unit, e.g. "flow_rate_ratio (dimensionless)".
    pub quantity: &'a str,
    pub targets: &'a [f64],
    /// Held-out (out-of-fold) predictions, one per target.
    pub held_out: &'a [f64],
    /// The final model's predictions of its own training rows, if drawn.
    pub training: Option<&'a [f64]>,
    /// A categorical input and each row's level: one panel per level.
    pub levels: Option<(&'a str, &'a [String])>,
    pub footer: Option<&'a str>,
}

const PANEL_PLOT: u32 = 520;
const SINGLE_PLOT: u32 = 720;

/// Whether positive `values` span at least a decade (then log axes).
fn spans_decades(values: &[f64]) -> bool {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    match extent(&v, false) {
        Some((lo, hi)) => lo > 0.0 && hi / lo >= 10.0,
        None => false,
    }
}

/// "R² = 0.93" — or, when the targets hardly vary (standard deviation below 1e-4 of their
/// mean magnitude, or of `scale_var`'s square root when the mean is 0), "R² n/a (flat
/// target)": R² then divides by almost nothing.
fn r2_text(targets: &[f64], predictions: &[f64], scale_var: f64) -> String {
    let t: Vec<f64> = targets.iter().copied().filter(|v| v.is_finite()).collect();
    let mean = t.iter().sum::<f64>() / t.len().max(1) as f64;
    let scale = if mean != 0.0 {
        mean.abs()
    } else {
        scale_var.sqrt()
    };
    if t.len() < 2 || variance(&t).sqrt() <= 1e-4 * scale {
        return "R² n/a (flat target)".into();
    }
    r_squared(targets, predictions).map_or("R² n/a".into(), |r| format!("R² = {r:.3}"))
}

fn variance(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64
}

/// Root-mean-square error over the finite pairs.
fn rmse(targets: &[f64], predictions: &[f64]) -> f64 {
    let d: Vec<f64> = targets
        .iter()
        .zip(predictions)
        .filter(|(t, p)| t.is_finite() && p.is_finite())
        .map(|(t, p)| (t - p).powi(2))
        .collect();
    if d.is_empty() {
        f64::NAN
    } else {
        (d.iter().sum::<f64>() / d.len() as f64).sqrt()
    }
}

/// Write the parity figure to `path` (PNG).
pub fn parity_figure(path: &Path, spec: &Parity<'_>) -> Result<()> {
    render_parity(path, spec)?.save_png(path)
}

pub(super) fn render_parity(path: &Path, spec: &Parity<'_>) -> Result<Image> {
    let n = spec.targets.len();
    if spec.held_out.len() != n
        || spec.training.is_some_and(|t| t.len() != n)
        || spec.levels.as_ref().is_some_and(|l| l.1.len() != n)
    {
        return Err(input_err(
            path,
            format!("{n} targets but a different number of predictions or levels"),
        ));
    }
    // Panels: all rows, or one per level in first-seen order.
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    match &spec.levels {
        Some((name, levels)) => {
            for (i, l) in levels.iter().enumerate() {
                match groups.iter_mut().find(|g| g.0 == format!("{name} = {l}")) {
                    Some(g) => g.1.push(i),
                    None => groups.push((format!("{name} = {l}"), vec![i])),
                }
            }
        }
        None => groups.push((String::new(), (0..n).collect())),
    }
    let all_var = variance(
        &spec
            .targets
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect::<Vec<_>>(),
    );
    let overall = r2_text(spec.targets, spec.held_out, 0.0);
    let finite = spec
        .targets
        .iter()
        .zip(spec.held_out)
        .filter(|(t, p)| t.is_finite() && p.is_finite())
        .count();
    if finite == 0 {
        return Err(no_data(path, "no finite (target, prediction) pair"));
    }
    let mut subtitle = format!(
        "held out: {overall}, RMSE {} over all {finite} rows",
        format_value(rmse(spec.targets, spec.held_out))
    );
    if groups.len() > 1 {
        let within: Vec<String> = groups
            .iter()
            .map(|(label, rows)| {
                let t: Vec<f64> = rows.iter().map(|&i| spec.targets[i]).collect();
                let p: Vec<f64> = rows.iter().map(|&i| spec.held_out[i]).collect();
                format!("{label}: {}", r2_text(&t, &p, all_var))
            })
            .collect();
        subtitle.push_str(&format!("; within levels {}", within.join(", ")));
    }
    let plot_px = if groups.len() > 1 {
        PANEL_PLOT
    } else {
        SINGLE_PLOT
    };
    let mut panels = Vec::new();
    for (label, rows) in &groups {
        panels.push(render_panel(path, spec, label, rows, plot_px, all_var)?);
    }
    let header = 100;
    let pw = panels.iter().map(|p| p.width).max().unwrap_or(0);
    let ph = panels.iter().map(|p| p.height).max().unwrap_or(0);
    let cols = panels.len().min(3) as u32;
    let rows = (panels.len() as u32).div_ceil(cols);
    let width = (cols * pw).max(900);
    let height = header + rows * ph + FOOTER_HEIGHT;
    let mut image = Image::blank(width, height);
    let left = (width - cols * pw) / 2;
    for (k, p) in panels.iter().enumerate() {
        let (r, c) = (k as u32 / cols, k as u32 % cols);
        blit(&mut image, p, (left + c * pw, header + r * ph));
    }
    render_onto(path, &mut image, |root| {
        draw_title(root, path, spec.title, Some(&subtitle))?;
        if let Some(f) = spec.footer {
            draw_footer(root, path, f)?;
        }
        Ok(())
    })?;
    Ok(image)
}

/// One square panel of the rows `rows`.
fn render_panel(
    path: &Path,
    spec: &Parity<'_>,
    label: &str,
    rows: &[usize],
    plot_px: u32,
    all_var: f64,
) -> Result<Image> {
    let pick = |v: &[f64]| -> Vec<f64> { rows.iter().map(|&i| v[i]).collect() };
    let targets = pick(spec.targets);
    let held = pick(spec.held_out);
    let training = spec.training.map(pick);
    let mut all: Vec<f64> = targets.iter().chain(&held).copied().collect();
    if let Some(t) = &training {
        all.extend(t.iter().copied());
    }
    let log = spans_decades(&all) && all.iter().all(|v| !v.is_finite() || *v > 0.0);
    let (lo, hi) = extent(&all, log).ok_or_else(|| no_data(path, "no finite value"))?;
    let (lo, hi) = padded(lo, hi, log, 0.05);
    let axis = Axis::new(lo, hi, log, (plot_px / 100).clamp(3, 8) as usize);
    let panel_title = if label.is_empty() {
        String::new()
    } else {
        let n = targets
            .iter()
            .zip(&held)
            .filter(|(t, p)| t.is_finite() && p.is_finite())
            .count();
        format!(
            "{label}: {}, RMSE {}, n = {n}",
            r2_text(&targets, &held, all_var),
            format_value(rmse(&targets, &held))
        )
    };
    let layout = Layout::new(None, &axis, 0);
    let size = layout.size_for_plot(plot_px, plot_px);
    let x_label = format!("{} — simulated", spec.quantity);
    let y_label = format!("{} — surrogate", spec.quantity);
    render(path, size, |root| {
        super::text::draw_text(
            root,
            path,
            &panel_title,
            ((size.0 / 2) as i32, 16),
            20.0,
            BLACK,
            (
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ),
            true,
        )?;
        let mut chart = build_chart(
            root,
            path,
            &layout,
            axis.clone(),
            axis.clone(),
            &x_label,
            &y_label,
            true,
        )?;
        let plot = chart.plotting_area().get_pixel_range();
        let ideal = RGBColor(90, 90, 90);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(lo, lo), (hi, hi)],
                10,
                6,
                ideal.stroke_width(2),
            ))
            .map_err(|e| draw_err(path, e))?;
        let ring = RGBColor(120, 120, 120);
        if let Some(t) = &training {
            for (a, b) in targets.iter().zip(t) {
                if axis.accepts(*a) && axis.accepts(*b) {
                    let at = chart.backend_coord(&(*a, *b));
                    root.draw(&Circle::new(at, 7, ring.stroke_width(2)))
                        .map_err(|e| draw_err(path, e))?;
                }
            }
        }
        let dot = palette(0);
        for (a, b) in targets.iter().zip(&held) {
            if axis.accepts(*a) && axis.accepts(*b) {
                root.draw(&Circle::new(
                    chart.backend_coord(&(*a, *b)),
                    4,
                    dot.mix(0.8).filled(),
                ))
                .map_err(|e| draw_err(path, e))?;
            }
        }
        let mut legend = vec![
            LegendEntry {
                label: "y = x".into(),
                color: ideal,
                line: Some(2),
                dashed: true,
                marker: None,
            },
            LegendEntry {
                label: "held out (out-of-fold)".into(),
                color: dot,
                line: None,
                dashed: false,
                marker: Some((Marker::Circle, 4)),
            },
        ];
        if training.is_some() {
            legend.push(LegendEntry {
                label: "training rows (final model)".into(),
                color: ring,
                line: None,
                dashed: false,
                marker: Some((Marker::Ring, 5)),
            });
        }
        let (dx, dy) = corner_origin((plot_px, plot_px), Corner::LowerRight, legend_size(&legend));
        draw_legend(root, path, (plot.0.start + dx, plot.1.start + dy), &legend)
    })
}

/// The categorical input that dominates `targets`, if any: among `candidates` (name and
/// each row's level) with 2 to 5 levels, the one whose levels explain the largest share of
/// the target's variance (η² = between-level / total sum of squares), if that share is at
/// least a half.
pub fn dominant_level<'a>(
    targets: &[f64],
    candidates: &'a [(String, Vec<String>)],
) -> Option<&'a (String, Vec<String>)> {
    let ok: Vec<usize> = (0..targets.len())
        .filter(|&i| targets[i].is_finite())
        .collect();
    if ok.len() < 3 {
        return None;
    }
    let mean = ok.iter().map(|&i| targets[i]).sum::<f64>() / ok.len() as f64;
    let total: f64 = ok.iter().map(|&i| (targets[i] - mean).powi(2)).sum();
    if total <= 0.0 {
        return None;
    }
    let eta = |levels: &[String]| -> Option<f64> {
        let mut names: Vec<&str> = ok.iter().map(|&i| levels[i].as_str()).collect();
        names.sort_unstable();
        names.dedup();
        if !(2..=5).contains(&names.len()) {
            return None;
        }
        let between: f64 = names
            .iter()
            .map(|n| {
                let v: Vec<f64> = ok
                    .iter()
                    .filter(|&&i| levels[i] == *n)
                    .map(|&i| targets[i])
                    .collect();
                let m = v.iter().sum::<f64>() / v.len() as f64;
                v.len() as f64 * (m - mean).powi(2)
            })
            .sum();
        Some(between / total)
    };
    candidates
        .iter()
        .filter_map(|c| (c.1.len() == targets.len()).then(|| eta(&c.1).map(|e| (c, e)))?)
        .filter(|(_, e)| *e >= 0.5)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(c, _)| c)
}

/// "0.25" style level names for numbers (so that 0.25 and 0.250000001 do not split).
pub fn level_names(values: &[f64]) -> Vec<String> {
    values.iter().map(|v| format_value(*v)).collect()
}
