//! Adaptive refinement of a finished campaign: new cases where the answer changes.
//!
//! Two sources of proposals, both along lines of the campaign's lattice (cases that differ
//! in one swept parameter only), in log-scaled coordinates for axes spanning a decade or more:
//! - **boundaries**: neighbouring cases whose categorical target differs (or, for a numeric
//!   target, whose values jump most); a bracket gets interior points, evenly spaced, widest
//!   remaining sub-gap first, until it is narrower than the requested precision;
//! - **disagreement**: midpoints of neighbour pairs where the k-fold network ensemble
//!   (trained on the finished cases) spreads most.
//!
//! The result is written as a sweep whose `[[cases]]` list every case already in the
//! campaign (so their ids, and the merged summary, stay) plus the new ones tagged with their
//! round; `ibsweep run` on the same folder runs only the new ones.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, bail};
use nalgebra::DMatrix;

use crate::output::{frame, read_parquet};
use crate::scene::Value;
use crate::surrogate::ensemble::Ensemble;
use crate::surrogate::{ScalingKind, TrainConfig};

/// A finished case of the campaign as `refine` sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub id: String,
    /// The swept parameters' values.
    pub values: BTreeMap<String, Value>,
    /// Refinement round that added it (0: the original sweep).
    pub round: u32,
}

/// The target at one case: a class label, a number, or nothing (failed, not finished).
#[derive(Clone, Debug, PartialEq)]
pub enum Label {
    Class(String),
    Number(f64),
    Missing,
}

/// How to refine.
#[derive(Clone, Debug)]
pub struct RefineOptions {
    /// New cases to propose.
    pub budget: usize,
    pub seed: u64,
    /// Stop splitting a bracket once its ends are within this relative distance
    /// (b/a ≤ 1 + precision on a log axis; (b − a)/span ≤ precision on a linear one).
    pub precision: f64,
    /// Share of the budget for the ensemble-disagreement proposals (the rest go to
    /// boundaries; either takes over what the other cannot use).
    pub ensemble_share: f64,
    pub folds: usize,
    /// Axes that may be split (default: every numeric swept parameter).
    pub axes: Option<Vec<String>>,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            budget: 10,
            seed: 1,
            precision: 0.1,
            ensemble_share: 0.25,
            folds: 5,
            axes: None,
        }
    }
}

/// Why a case was proposed.
#[derive(Clone, Debug, PartialEq)]
pub enum Reason {
    /// Between neighbours of different class.
    Boundary { below: String, above: String },
    /// Between neighbours whose numeric target differs by `jump` (share of its range).
    Jump { jump: f64 },
    /// Where the ensemble's members spread by `spread` (mean over outputs, target units).
    Disagreement { spread: f64 },
}

impl std::fmt::Display for Reason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Reason::Boundary { below, above } => write!(f, "boundary {below} | {above}"),
            Reason::Jump { jump } => write!(f, "jump {:.0} % of the range", 100.0 * jump),
            Reason::Disagreement { spread } => write!(f, "ensemble spread {spread:.3}"),
        }
    }
}

/// One proposed case.
#[derive(Clone, Debug, PartialEq)]
pub struct Proposal {
    pub values: BTreeMap<String, Value>,
    /// The axis it splits and the bracket's ends along it.
    pub axis: String,
    pub between: (f64, f64),
    pub reason: Reason,
}

/// A swept numeric parameter and how distances along it are measured.
#[derive(Clone, Debug)]
struct AxisInfo {
    name: String,
    log: bool,
    integer: bool,
    /// Span of the coordinate (ln for log axes) over the campaign.
    span: f64,
}

impl AxisInfo {
    fn coord(&self, v: f64) -> f64 {
        if self.log { v.ln() } else { v }
    }
    fn value(&self, u: f64) -> f64 {
        if self.log { u.exp() } else { u }
    }
    /// True when a bracket [a, b] (coordinates) is still wider than `precision`.
    fn wider_than(&self, width: f64, precision: f64) -> bool {
        if self.log {
            width > (1.0 + precision).ln()
        } else {
            width > precision * self.span
        }
    }
}

fn num(v: &Value) -> Option<f64> {
    match v {
        Value::Int(i) => Some(*i as f64),
        Value::Float(x) => Some(*x),
        _ => None,
    }
}

/// A neighbour pair: indices into the points, along `axis`, `a` below `b`.
#[derive(Clone, Debug)]
struct Pair {
    axis: usize,
    a: usize,
    b: usize,
}

fn axes_of(points: &[Point], varying: &[String], allowed: Option<&[String]>) -> Vec<AxisInfo> {
    let mut out = Vec::new();
    for name in varying {
        if allowed.is_some_and(|a| !a.contains(name)) {
            continue;
        }
        let vals: Vec<Option<f64>> = points
            .iter()
            .map(|p| p.values.get(name).and_then(num))
            .collect();
        if vals.is_empty() || vals.iter().any(|v| v.is_none()) {
            continue;
        }
        let vals: Vec<f64> = vals.into_iter().flatten().collect();
        let (lo, hi) = vals
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if hi <= lo {
            continue;
        }
        let log = lo > 0.0 && hi / lo >= 10.0;
        let integer = points
            .iter()
            .all(|p| matches!(p.values.get(name), Some(Value::Int(_))));
        let span = if log { hi.ln() - lo.ln() } else { hi - lo };
        out.push(AxisInfo {
            name: name.clone(),
            log,
            integer,
            span,
        });
    }
    out
}

/// Adjacent pairs along each axis among points that agree on every other swept parameter.
fn neighbour_pairs(
    points: &[Point],
    usable: &[bool],
    axes: &[AxisInfo],
    varying: &[String],
) -> Vec<Pair> {
    let mut pairs = Vec::new();
    for (k, ax) in axes.iter().enumerate() {
        let mut lines: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for (i, p) in points.iter().enumerate() {
            if !usable[i] {
                continue;
            }
            let key: Vec<String> = varying
                .iter()
                .filter(|n| **n != ax.name)
                .map(|n| {
                    format!(
                        "{n}={}",
                        p.values.get(n).map_or("-".into(), |v| format!("{v:?}"))
                    )
                })
                .collect();
            lines.entry(key.join(",")).or_default().push(i);
        }
        for line in lines.values_mut() {
            line.sort_by(|&i, &j| {
                let v = |i: usize| num(&points[i].values[&ax.name]).unwrap_or(f64::NAN);
                v(i).total_cmp(&v(j))
            });
            for w in line.windows(2) {
                pairs.push(Pair {
                    axis: k,
                    a: w[0],
                    b: w[1],
                });
            }
        }
    }
    pairs
}

/// A tidy value at coordinate `u` (4 significant digits; integers rounded), or `None` when
/// rounding lands on or outside the bracket's ends.
fn tidy(ax: &AxisInfo, u: f64, lo: f64, hi: f64) -> Option<Value> {
    let v = ax.value(u);
    if ax.integer {
        let r = v.round();
        return (r > lo && r < hi).then_some(Value::Int(r as i64));
    }
    let r: f64 = format!("{v:.3e}").parse().ok()?;
    let r = if r > lo && r < hi { r } else { v };
    (r > lo && r < hi).then_some(Value::Float(r))
}

fn key_of(values: &BTreeMap<String, Value>) -> String {
    values
        .iter()
        .map(|(k, v)| format!("{k}={v:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Propose up to `opts.budget` new cases from `points` and their `labels`.
pub fn propose(
    points: &[Point],
    labels: &[Label],
    varying: &[String],
    opts: &RefineOptions,
) -> Result<Vec<Proposal>> {
    let refiner = Refiner::new(points, labels, varying, opts)?;
    let brackets = refiner.brackets();
    let ensemble_budget = refiner.ensemble_budget();
    let mut interior = vec![0usize; refiner.pairs.len()];
    let mut boundary_picks = 0usize;
    let boundary_budget = opts.budget - ensemble_budget.min(opts.budget);
    refiner.pick_boundary(
        &brackets,
        &mut interior,
        boundary_budget,
        &mut boundary_picks,
    );
    let room = opts.budget - boundary_picks;
    let ensemble_picks = if room > 0 && ensemble_budget > 0 {
        refiner.ensemble_picks(&interior, room)?
    } else {
        Vec::new()
    };
    // Boundaries take what the ensemble could not use.
    let limit = opts.budget - ensemble_picks.len();
    refiner.pick_boundary(&brackets, &mut interior, limit, &mut boundary_picks);
    let mut proposals = Vec::new();
    let mut taken: std::collections::BTreeSet<String> =
        points.iter().map(|p| key_of(&p.values)).collect();
    for (k, _, reason) in &brackets {
        if interior[*k] > 0 {
            refiner.emit(*k, interior[*k], reason, &mut proposals, &mut taken);
        }
    }
    for (k, spread) in ensemble_picks {
        let reason = Reason::Disagreement { spread };
        refiner.emit(k, 1, &reason, &mut proposals, &mut taken);
    }
    proposals.truncate(opts.budget);
    Ok(proposals)
}

/// A boundary bracket: the pair's index, its weight (what makes one more interior point
/// worth it) and why.
type Bracket = (usize, f64, Reason);

/// One refinement's inputs: the points, their labels, which are usable, and the axes and
/// neighbour pairs to refine along.
struct Refiner<'a> {
    points: &'a [Point],
    labels: &'a [Label],
    usable: Vec<bool>,
    axes: Vec<AxisInfo>,
    pairs: Vec<Pair>,
    opts: &'a RefineOptions,
}

impl<'a> Refiner<'a> {
    fn new(
        points: &'a [Point],
        labels: &'a [Label],
        varying: &[String],
        opts: &'a RefineOptions,
    ) -> Result<Refiner<'a>> {
        if points.len() != labels.len() {
            bail!("{} points but {} labels", points.len(), labels.len());
        }
        let usable: Vec<bool> = labels
            .iter()
            .map(|l| !matches!(l, Label::Missing))
            .collect();
        let axes = axes_of(points, varying, opts.axes.as_deref());
        if axes.is_empty() {
            bail!(
                "no numeric swept parameter to refine along{}",
                opts.axes
                    .as_ref()
                    .map(|a| format!(" among --axes {}", a.join(",")))
                    .unwrap_or_default()
            );
        }
        let pairs = neighbour_pairs(points, &usable, &axes, varying);
        Ok(Refiner {
            points,
            labels,
            usable,
            axes,
            pairs,
            opts,
        })
    }

    /// Point `i`'s coordinate along pair `p`'s axis (log10 on a log axis).
    fn coord(&self, p: &Pair, i: usize) -> f64 {
        let ax = &self.axes[p.axis];
        ax.coord(num(&self.points[i].values[&ax.name]).unwrap())
    }

    /// Pair `p`'s width in axis coordinates.
    fn width(&self, p: &Pair) -> f64 {
        self.coord(p, p.b) - self.coord(p, p.a)
    }

    /// Pairs whose labels differ: a class boundary (weight 1) or a jump of a number
    /// (weight the jump relative to the numbers' range).
    fn brackets(&self) -> Vec<Bracket> {
        let numbers: Vec<f64> = self
            .labels
            .iter()
            .filter_map(|l| match l {
                Label::Number(x) => Some(*x),
                _ => None,
            })
            .collect();
        let range = numbers.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
            - numbers.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let mut brackets: Vec<Bracket> = Vec::new();
        for (k, p) in self.pairs.iter().enumerate() {
            match (&self.labels[p.a], &self.labels[p.b]) {
                (Label::Class(x), Label::Class(y)) if x != y => brackets.push((
                    k,
                    1.0,
                    Reason::Boundary {
                        below: x.clone(),
                        above: y.clone(),
                    },
                )),
                (Label::Number(x), Label::Number(y)) if range > 0.0 => {
                    let jump = (x - y).abs() / range;
                    if jump > 0.0 {
                        brackets.push((k, jump, Reason::Jump { jump }));
                    }
                }
                _ => {}
            }
        }
        brackets
    }

    /// The share of the budget for ensemble disagreement (none with too few points).
    fn ensemble_budget(&self) -> usize {
        let opts = self.opts;
        if self.points.len() >= 2 * opts.folds.max(2) {
            ((opts.budget as f64) * opts.ensemble_share.clamp(0.0, 1.0)).round() as usize
        } else {
            0
        }
    }

    /// Greedy: the bracket whose widest sub-gap (relative to the axis span) times its
    /// weight is largest gets one more interior point, while its sub-gaps are wider than
    /// the precision, until `picked` reaches `limit`.
    fn pick_boundary(
        &self,
        brackets: &[Bracket],
        interior: &mut [usize],
        limit: usize,
        picked: &mut usize,
    ) {
        let (axes, pairs) = (&self.axes, &self.pairs);
        while *picked < limit {
            let best = brackets
                .iter()
                .filter(|(k, _, _)| {
                    let p = &pairs[*k];
                    let gap = self.width(p) / (interior[*k] + 1) as f64;
                    axes[p.axis].wider_than(gap, self.opts.precision)
                })
                .map(|(k, w, _)| {
                    let p = &pairs[*k];
                    let share = self.width(p) / axes[p.axis].span / (interior[*k] + 1) as f64;
                    (*k, w * share)
                })
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
            match best {
                Some((k, _)) => {
                    interior[k] += 1;
                    *picked += 1;
                }
                None => break,
            }
        }
    }

    /// Disagreement: up to `room` midpoints of pairs without boundary points, where the
    /// ensemble's members spread most, with their spread.
    fn ensemble_picks(&self, interior: &[usize], room: usize) -> Result<Vec<(usize, f64)>> {
        let candidates: Vec<usize> = (0..self.pairs.len())
            .filter(|&k| {
                let p = &self.pairs[k];
                interior[k] == 0
                    && self.axes[p.axis].wider_than(self.width(p) / 2.0, self.opts.precision)
            })
            .collect();
        if candidates.is_empty() {
            return Ok(Vec::new());
        }
        let spreads = ensemble_spread(
            self.points,
            self.labels,
            &self.usable,
            &self.axes,
            &self.pairs,
            &candidates,
            self.opts,
        )?;
        let mut order: Vec<(usize, f64)> = candidates.into_iter().zip(spreads).collect();
        order.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        Ok(order.into_iter().take(room).collect())
    }

    /// `n` evenly spaced new points inside pair `k` (tidied to the axis), each new one
    /// (not in `taken`) pushed to `out` with `reason`.
    fn emit(
        &self,
        k: usize,
        n: usize,
        reason: &Reason,
        out: &mut Vec<Proposal>,
        taken: &mut std::collections::BTreeSet<String>,
    ) {
        let p = &self.pairs[k];
        let ax = &self.axes[p.axis];
        let (lo, hi) = (
            num(&self.points[p.a].values[&ax.name]).unwrap(),
            num(&self.points[p.b].values[&ax.name]).unwrap(),
        );
        let (ua, ub) = (ax.coord(lo), ax.coord(hi));
        for j in 1..=n {
            let u = ua + (ub - ua) * j as f64 / (n + 1) as f64;
            let Some(v) = tidy(ax, u, lo, hi) else {
                continue;
            };
            let mut values = self.points[p.a].values.clone();
            values.insert(ax.name.clone(), v);
            if taken.insert(key_of(&values)) {
                out.push(Proposal {
                    values,
                    axis: ax.name.clone(),
                    between: (lo, hi),
                    reason: reason.clone(),
                });
            }
        }
    }
}

/// The k-fold ensemble's spread at the midpoint of each candidate pair. A categorical target
/// is one-hot encoded (the spread is the mean over classes of the members' spread).
fn ensemble_spread(
    points: &[Point],
    labels: &[Label],
    usable: &[bool],
    axes: &[AxisInfo],
    pairs: &[Pair],
    candidates: &[usize],
    opts: &RefineOptions,
) -> Result<Vec<f64>> {
    let rows: Vec<usize> = (0..points.len()).filter(|&i| usable[i]).collect();
    let features = |values: &BTreeMap<String, Value>| -> Vec<f64> {
        axes.iter()
            .map(|a| a.coord(num(&values[&a.name]).unwrap_or(f64::NAN)))
            .collect()
    };
    let x = DMatrix::from_fn(rows.len(), axes.len(), |r, c| {
        features(&points[rows[r]].values)[c]
    });
    let classes: Vec<String> = {
        let mut c: Vec<String> = rows
            .iter()
            .filter_map(|&i| match &labels[i] {
                Label::Class(s) => Some(s.clone()),
                _ => None,
            })
            .collect();
        c.sort();
        c.dedup();
        c
    };
    let y = if classes.is_empty() {
        DMatrix::from_fn(rows.len(), 1, |r, _| match labels[rows[r]] {
            Label::Number(v) => v,
            _ => f64::NAN,
        })
    } else {
        DMatrix::from_fn(rows.len(), classes.len(), |r, c| match &labels[rows[r]] {
            Label::Class(s) if *s == classes[c] => 1.0,
            _ => 0.0,
        })
    };
    let config = TrainConfig {
        hidden: vec![8],
        restarts: 1,
        max_epochs: 300,
        ..TrainConfig::default()
    };
    let ens = Ensemble::fit_kfold(&x, &y, opts.folds, ScalingKind::MinMax, &config, opts.seed);
    let mids = DMatrix::from_fn(candidates.len(), axes.len(), |r, c| {
        let p = &pairs[candidates[r]];
        let fa = features(&points[p.a].values);
        let fb = features(&points[p.b].values);
        0.5 * (fa[c] + fb[c])
    });
    let (_, sd) = ens.mean_sd(&mids);
    Ok((0..candidates.len())
        .map(|r| sd.row(r).iter().sum::<f64>() / sd.ncols().max(1) as f64)
        .collect())
}

/// A campaign folder as `refine` reads it: the manifest's scene, fixed parameters and cases.
#[derive(Clone, Debug)]
pub struct Campaign {
    pub sweep: String,
    pub description: String,
    pub scene: String,
    pub fixed: BTreeMap<String, Value>,
    pub varying: Vec<String>,
    pub points: Vec<Point>,
}

/// Read the campaign's manifest ([`super::folder::read_manifest`]).
pub fn load_campaign(dir: &Path) -> Result<Campaign> {
    let m = super::folder::read_manifest(dir)?;
    let points: Vec<Point> = m
        .cases
        .into_iter()
        .map(|c| Point {
            id: c.case_id,
            values: c.varying,
            round: c.round.unwrap_or(0),
        })
        .collect();
    if points.is_empty() {
        bail!(
            "{}: lists no cases",
            super::folder::manifest_path(dir).display()
        );
    }
    Ok(Campaign {
        sweep: m.sweep,
        description: m.description,
        scene: m.scene,
        fixed: m.fixed,
        varying: m.varying,
        points,
    })
}

/// The target at each case of `campaign`, from `dir/summary.parquet` (matched by case_id).
/// A text column is a class; with `threshold`, a numeric column becomes the class
/// "COLUMN>=T" or "COLUMN<T". Unstable cases count as the class "unstable" for a class target.
pub fn labels(
    dir: &Path,
    campaign: &Campaign,
    column: &str,
    threshold: Option<f64>,
) -> Result<Vec<Label>> {
    let path = super::folder::merged_summary_path(dir);
    let table = read_parquet(&path).with_context(|| {
        format!(
            "{}: no merged summary; run the campaign first",
            path.display()
        )
    })?;
    if table.column(column).is_err() {
        bail!(
            "{}: no column `{column}` for --target (columns: {})",
            path.display(),
            frame::column_names(&table).join(", ")
        );
    }
    let ids = frame::text_values(&table, "case_id")
        .with_context(|| format!("{}: no text column `case_id`", path.display()))?;
    let status = frame::text_values(&table, "status").ok();
    let text = frame::is_text(&table, column);
    if text && threshold.is_some() {
        bail!("--threshold: target `{column}` is text, not a number");
    }
    let numbers = if text {
        Vec::new()
    } else {
        frame::f64_values(&table, column)?
    };
    let mut by_id: BTreeMap<&str, Label> = BTreeMap::new();
    for (r, id) in ids.iter().enumerate() {
        let unstable = status.as_ref().is_some_and(|s| s[r] == "unstable");
        let label = if text {
            match frame::value(&table, column, r)? {
                crate::output::Value::Str(s) if !s.is_empty() => Label::Class(s),
                _ if unstable => Label::Class("unstable".into()),
                _ => Label::Missing,
            }
        } else {
            let v = numbers[r];
            match threshold {
                _ if !v.is_finite() => {
                    if unstable && threshold.is_some() {
                        Label::Class("unstable".into())
                    } else {
                        Label::Missing
                    }
                }
                Some(t) if v >= t => Label::Class(format!("{column}>={t}")),
                Some(t) => Label::Class(format!("{column}<{t}")),
                None => Label::Number(v),
            }
        };
        by_id.insert(id.as_str(), label);
    }
    Ok(campaign
        .points
        .iter()
        .map(|p| by_id.get(p.id.as_str()).cloned().unwrap_or(Label::Missing))
        .collect())
}

fn toml_value(v: &Value) -> toml::Value {
    match v {
        Value::Bool(b) => toml::Value::Boolean(*b),
        Value::Int(i) => toml::Value::Integer(*i),
        Value::Float(x) => toml::Value::Float(*x),
        Value::Str(s) => toml::Value::String(s.clone()),
    }
}

/// The sweep text: the campaign's cases (with their rounds) and the proposals as round `round`.
pub fn sweep_text(
    campaign: &Campaign,
    proposals: &[Proposal],
    round: u32,
    note: &str,
) -> Result<String> {
    let mut root = toml::Table::new();
    root.insert("scene".into(), toml::Value::String(campaign.scene.clone()));
    let desc = if campaign.description.is_empty() {
        format!("{} refined", campaign.sweep)
    } else {
        campaign.description.clone()
    };
    root.insert("description".into(), toml::Value::String(desc));
    let params: toml::Table = campaign
        .fixed
        .iter()
        .map(|(k, v)| (k.clone(), toml_value(v)))
        .collect();
    let mut body = toml::to_string(&root).context("writing the refined sweep")?;
    body.push_str("\n[params]\n");
    body.push_str(&toml::to_string(&params).context("writing the refined sweep")?);
    let entry = |values: &BTreeMap<String, Value>, r: u32| -> Result<String> {
        let mut t: toml::Table = values
            .iter()
            .map(|(k, v)| (k.clone(), toml_value(v)))
            .collect();
        if r > 0 {
            t.insert("round".into(), toml::Value::Integer(r as i64));
        }
        Ok(format!(
            "\n[[cases]]\n{}",
            toml::to_string(&t).context("writing the refined sweep")?
        ))
    };
    for p in &campaign.points {
        body.push_str(&entry(&p.values, p.round)?);
    }
    for p in proposals {
        body.push_str(&entry(&p.values, round)?);
    }
    Ok(format!(
        "# Written by `ibsweep refine` ({note}): every case of the campaign, then round {round}'s \
         {} new cases.\n{body}",
        proposals.len()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(kbs: &[f64], ks: &[f64]) -> Vec<Point> {
        let mut pts = Vec::new();
        for &k in ks {
            for &kb in kbs {
                let mut values = BTreeMap::new();
                values.insert("K".to_string(), Value::Float(k));
                values.insert("Kb".to_string(), Value::Float(kb));
                pts.push(Point {
                    id: format!("{k}-{kb}"),
                    values,
                    round: 0,
                });
            }
        }
        pts
    }

    #[test]
    fn integer_axes_give_integer_midpoints_and_skip_adjacent_integers() {
        let ax = AxisInfo {
            name: "N".into(),
            log: false,
            integer: true,
            span: 10.0,
        };
        assert_eq!(tidy(&ax, 4.4, 3.0, 6.0), Some(Value::Int(4)));
        assert_eq!(tidy(&ax, 3.5, 3.0, 4.0), None);
    }

    #[test]
    fn brackets_stop_splitting_at_the_precision() {
        // one line, boundary between 1 and 1.05 (already within 10 %): nothing to add
        let pts = grid(&[0.5, 1.0, 1.05, 2.0], &[1.0]);
        let labels: Vec<Label> = [0.5, 1.0, 1.05, 2.0]
            .iter()
            .map(|&kb: &f64| Label::Class(if kb > 1.02 { "b" } else { "a" }.into()))
            .collect();
        let opts = RefineOptions {
            budget: 5,
            ensemble_share: 0.0,
            ..Default::default()
        };
        let p = propose(&pts, &labels, &["K".into(), "Kb".into()], &opts).unwrap();
        assert!(p.is_empty(), "{p:?}");
    }
}
