//! The surrogate's parity figure: predictions against targets on equal axes with the y = x
//! line, held-out (out-of-fold) predictions as filled discs and the final model's own
//! training-row predictions as open grey rings, log axes when the target spans decades,
//! and one panel per level of a categorical input that dominates the target, each with its
//! own R² (the overall R² hides a poor fit inside a level when the levels are far apart).

use std::path::Path;

use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, VPos};

use super::kit::axis::{Axis, extent, format_value, padded};
use super::kit::canvas::{Image, Root, blit, draw_err, render_onto};
use super::kit::colormap::palette;
use super::kit::layout::{
    Chart, FOOTER_HEIGHT, Frame, Layout, chart_figure, draw_footer, draw_title,
};
use super::kit::legend::{Corner, LegendEntry, corner_origin, draw_legend, legend_size};
use super::kit::marks::Marker;
use super::kit::text::draw_text;
use super::scatter::r_squared;
use super::{Result, input_err, no_data};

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

/// Rows of one panel, with its label (empty for the single panel of all rows).
type Group = (String, Vec<usize>);

/// Panels: all rows, or one per level in first-seen order.
fn groups_of(spec: &Parity<'_>) -> Vec<Group> {
    let mut groups: Vec<Group> = Vec::new();
    match &spec.levels {
        Some((name, levels)) => {
            for (i, l) in levels.iter().enumerate() {
                match groups.iter_mut().find(|g| g.0 == format!("{name} = {l}")) {
                    Some(g) => g.1.push(i),
                    None => groups.push((format!("{name} = {l}"), vec![i])),
                }
            }
        }
        None => groups.push((String::new(), (0..spec.targets.len()).collect())),
    }
    groups
}

/// The overall held-out R² and RMSE, and each level's R² when there are levels.
fn parity_subtitle(
    path: &Path,
    spec: &Parity<'_>,
    groups: &[Group],
    all_var: f64,
) -> Result<String> {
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
    Ok(subtitle)
}

pub(crate) fn render_parity(path: &Path, spec: &Parity<'_>) -> Result<Image> {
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
    let groups = groups_of(spec);
    let finite_targets: Vec<f64> = spec
        .targets
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let all_var = variance(&finite_targets);
    let subtitle = parity_subtitle(path, spec, &groups, all_var)?;
    let plot_px = if groups.len() > 1 {
        PANEL_PLOT
    } else {
        SINGLE_PLOT
    };
    let panels = groups
        .iter()
        .map(|(label, rows)| render_panel(path, spec, label, rows, plot_px, all_var))
        .collect::<Result<Vec<Image>>>()?;
    let mut image = compose(&panels);
    render_onto(path, &mut image, |root| {
        draw_title(root, path, spec.title, Some(&subtitle))?;
        if let Some(f) = spec.footer {
            draw_footer(root, path, f)?;
        }
        Ok(())
    })?;
    Ok(image)
}

/// The panels in rows of up to three under the header, with room for the footer.
fn compose(panels: &[Image]) -> Image {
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
    image
}

/// The values of one panel: its rows' targets, held-out and training predictions.
struct PanelData {
    targets: Vec<f64>,
    held: Vec<f64>,
    training: Option<Vec<f64>>,
}

impl PanelData {
    /// The panel's title: its level's R², RMSE and count (empty for a single panel).
    fn title(&self, label: &str, all_var: f64) -> String {
        if label.is_empty() {
            return String::new();
        }
        let n = self
            .targets
            .iter()
            .zip(&self.held)
            .filter(|(t, p)| t.is_finite() && p.is_finite())
            .count();
        format!(
            "{label}: {}, RMSE {}, n = {n}",
            r2_text(&self.targets, &self.held, all_var),
            format_value(rmse(&self.targets, &self.held))
        )
    }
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
    let data = PanelData {
        targets: pick(spec.targets),
        held: pick(spec.held_out),
        training: spec.training.map(pick),
    };
    let mut all: Vec<f64> = data.targets.iter().chain(&data.held).copied().collect();
    if let Some(t) = &data.training {
        all.extend(t.iter().copied());
    }
    let log = spans_decades(&all) && all.iter().all(|v| !v.is_finite() || *v > 0.0);
    let (lo, hi) = extent(&all, log).ok_or_else(|| no_data(path, "no finite value"))?;
    let (lo, hi) = padded(lo, hi, log, 0.05);
    let axis = Axis::new(lo, hi, log, (plot_px / 100).clamp(3, 8) as usize);
    let panel_title = data.title(label, all_var);
    let layout = Layout::new(None, &axis, 0);
    let size = layout.size_for_plot(plot_px, plot_px);
    let x_label = format!("{} — simulated", spec.quantity);
    let y_label = format!("{} — surrogate", spec.quantity);
    let frame = Frame {
        size,
        title: "",
        subtitle: None,
        layout,
        x: axis.clone(),
        y: axis,
        x_label: &x_label,
        y_label: &y_label,
        grid: true,
    };
    chart_figure(path, &frame, |root, chart| {
        let anchor = (HPos::Center, VPos::Top);
        let at = ((size.0 / 2) as i32, 16);
        draw_text(root, path, &panel_title, at, 20.0, BLACK, anchor, true)?;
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
        draw_panel_points(root, path, chart, &frame.x, &data)?;
        let legend = panel_legend(ideal, data.training.is_some());
        let (dx, dy) = corner_origin((plot_px, plot_px), Corner::LowerRight, legend_size(&legend));
        draw_legend(root, path, (plot.0.start + dx, plot.1.start + dy), &legend)
    })
}

/// Training-row predictions as open grey rings, then held-out ones as filled discs.
fn draw_panel_points(
    root: &Root<'_>,
    path: &Path,
    chart: &Chart<'_, '_>,
    axis: &Axis,
    data: &PanelData,
) -> Result<()> {
    let de = |e| draw_err(path, e);
    let ok = |a: f64, b: f64| axis.accepts(a) && axis.accepts(b);
    if let Some(t) = &data.training {
        for (a, b) in data.targets.iter().zip(t).filter(|(a, b)| ok(**a, **b)) {
            let at = chart.backend_coord(&(*a, *b));
            root.draw(&Circle::new(at, 7, RING.stroke_width(2)))
                .map_err(de)?;
        }
    }
    let dot = palette(0).mix(0.8).filled();
    for (a, b) in data
        .targets
        .iter()
        .zip(&data.held)
        .filter(|(a, b)| ok(**a, **b))
    {
        root.draw(&Circle::new(chart.backend_coord(&(*a, *b)), 4, dot))
            .map_err(de)?;
    }
    Ok(())
}

/// Grey of the training-row rings.
const RING: RGBColor = RGBColor(120, 120, 120);

/// The y = x line, the held-out discs and, if drawn, the training rings.
fn panel_legend(ideal: RGBColor, training: bool) -> Vec<LegendEntry> {
    let mut legend = vec![
        LegendEntry::identity(ideal),
        LegendEntry::marker("held out (out-of-fold)", palette(0), (Marker::Circle, 4)),
    ];
    if training {
        legend.push(LegendEntry::marker(
            "training rows (final model)",
            RING,
            (Marker::Ring, 5),
        ));
    }
    legend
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
