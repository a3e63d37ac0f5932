//! Resolution ladders of a campaign: which cases a ladder runs (a subset spanning every axis,
//! corners first), how a case moves to another grid (the refinement rule), the campaign
//! observables it compares, and their per-level analysis (changes, observed order,
//! Richardson estimate, categorical agreement). `ibsweep converge` and `ibsweep run --audit`
//! (see [`super::audit`]) both use it; the runs themselves go through the campaign runner, so
//! they resume and are cached like any campaign.
//!
//! Refinement rule: every physical parameter, the scheme and ds/h stay; a filament's links
//! `N − 1` (and a periodic wall's `wall_points`) scale with 1/h — except with the Gaussian
//! kernel, whose width σ is physical: there the Lagrangian points are part of the body, not
//! of the discretisation, and stay as they are, so the ladder refines the fluid grid alone
//! towards one continuum problem (a moving ds/h gives the period a body that changes with
//! h: results/convergence/jeffery_placement.md); dt scales with h for every
//! scheme but the explicit one (the implicit and Stokes schemes' dt is set by a CFL number,
//! ∝ h) and with h² for the explicit scheme (its elastic-force
//! limit shrinks faster than h; the runner's halving retries catch what h² does not).

use super::sweep::{ExplicitCase, Sweep};
use crate::case::CaseSpec;
use crate::error::ConfigError;
use crate::output::{Value as Cell, frame};
use crate::scene::params::positive;
use crate::scene::{Value, key};
use polars::prelude::{Column, DataFrame};
use std::collections::BTreeMap;

/// Campaign observables (summary columns, also with a filament prefix `f1_`, `f2_`, …).
pub const OBSERVABLES: &[&str] = &[
    "tumbling_half_turns",
    "full_rotations",
    "orbit_class",
    "min_beta_deg",
    "contraction",
    "flow_rate_ratio",
    "length_change_pct",
    "t_sb",
    "x_displacement",
    "final_separation",
    "min_body_gap",
];

/// Observables whose values are classes, compared by agreement instead of differences.
pub const CATEGORICAL: &[&str] = &["orbit_class"];

/// Orbit classes in the order their codes in the long table use (value = index).
pub const CLASSES: &[&str] = &["rigid", "springy", "C", "S", "complex"];

/// One grid of a ladder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Level {
    pub nx: usize,
    pub ny: usize,
}

impl Level {
    pub fn name(&self) -> String {
        format!("{}x{}", self.nx, self.ny)
    }
}

/// `128x32,256x64,…` → levels, coarse to fine; errors name `--ladder`.
pub fn parse_ladder(text: &str) -> Result<Vec<Level>, ConfigError> {
    let mut out: Vec<Level> = Vec::new();
    for part in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let parsed = part.split_once(['x', 'X']).and_then(|(a, b)| {
            Some((
                a.trim().parse::<usize>().ok()?,
                b.trim().parse::<usize>().ok()?,
            ))
        });
        let Some((nx, ny)) = parsed.filter(|&(a, b)| a >= 4 && b >= 4) else {
            return Err(ConfigError::invalid(
                "--ladder",
                format!("`{part}` is not a grid NXxNY with NX, NY ≥ 4 (e.g. 128x32)"),
            ));
        };
        if let Some(prev) = out.last()
            && (nx <= prev.nx || ny <= prev.ny)
        {
            return Err(ConfigError::invalid(
                "--ladder",
                format!(
                    "`{part}` is not finer than {} (list coarse to fine)",
                    prev.name()
                ),
            ));
        }
        out.push(Level { nx, ny });
    }
    if out.len() < 2 {
        return Err(ConfigError::invalid(
            "--ladder",
            format!(
                "`{text}` has {} grid(s); a ladder needs at least two",
                out.len()
            ),
        ));
    }
    Ok(out)
}

/// The parameter overrides that move `spec` to `level` by the refinement rule (module docs).
pub fn at_level(spec: &CaseSpec, level: Level) -> Result<BTreeMap<String, Value>, ConfigError> {
    let p = &spec.params;
    let num = p.numerics()?;
    let h0 = num.grid.spacing()?;
    let mut q = p.clone();
    q.set_grid(level.nx, level.ny)?;
    let r = h0 / q.grid()?.spacing()?;
    let mut out = BTreeMap::new();
    out.insert(key::NX.to_string(), Value::Int(level.nx as i64));
    out.insert(key::NY.to_string(), Value::Int(level.ny as i64));
    // a filament's N points have N − 1 links; a periodic wall's n points have n gaps; with
    // the Gaussian kernel the points are physical (module docs) and stay
    let physical_points = num.kernel.is_gaussian();
    for (k, links) in [("N", 1.0), ("wall_points", 0.0)] {
        if p.contains(k) && !physical_points {
            let n = p.usize(k)? as f64;
            let scaled = ((n - links) * r).round() + links;
            out.insert(k.into(), Value::Int(scaled as i64));
        }
    }
    let dt = positive(key::DT, num.dt)?;
    let power = if num.scheme == "explicit" { 2 } else { 1 };
    out.insert(key::DT.into(), Value::Float(dt / r.powi(power)));
    Ok(out)
}

/// Indices of up to `n` of `cases` that span the `varying` parameters: each case is placed at
/// the normalised rank of its value on every parameter; the all-lowest corner comes first,
/// then repeatedly the case farthest from those chosen (so the opposite corner, then the
/// other corners, then the middle). Ties go to the earlier case, so the choice is stable.
pub fn spanning_subset(cases: &[CaseSpec], varying: &[String], n: usize) -> Vec<usize> {
    if cases.is_empty() || n == 0 {
        return vec![];
    }
    let coords: Vec<Vec<f64>> = {
        let per_param: Vec<Vec<f64>> = varying
            .iter()
            .map(|k| {
                let vals: Vec<String> = cases
                    .iter()
                    .map(|c| c.params.get(k).map(sort_key).unwrap_or_default())
                    .collect();
                let mut distinct = vals.clone();
                distinct.sort();
                distinct.dedup();
                let span = (distinct.len().max(2) - 1) as f64;
                vals.iter()
                    .map(|v| distinct.binary_search(v).unwrap_or(0) as f64 / span)
                    .collect()
            })
            .collect();
        (0..cases.len())
            .map(|i| per_param.iter().map(|c| c[i]).collect())
            .collect()
    };
    let d2 = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
    let origin = vec![0.0; varying.len()];
    let first = (0..cases.len())
        .min_by(|&a, &b| d2(&coords[a], &origin).total_cmp(&d2(&coords[b], &origin)))
        .unwrap_or(0);
    let mut chosen = vec![first];
    let mut nearest: Vec<f64> = coords.iter().map(|c| d2(c, &coords[first])).collect();
    while chosen.len() < n.min(cases.len()) {
        let next = (0..cases.len())
            .filter(|i| !chosen.contains(i))
            .max_by(|&a, &b| nearest[a].total_cmp(&nearest[b]).then(b.cmp(&a)));
        let Some(next) = next else { break };
        chosen.push(next);
        for (d, c) in nearest.iter_mut().zip(&coords) {
            *d = d.min(d2(c, &coords[next]));
        }
    }
    chosen
}

/// The row of `table` with the varying values of `case` (numbers equal to 1e-9 relative).
fn table_row(table: &DataFrame, varying: &[String], case: &CaseSpec) -> Option<usize> {
    let cols: Vec<(Vec<f64>, f64)> = varying
        .iter()
        .map(|k| {
            let want = case.params.f64(k).ok()?;
            Some((frame::f64_values(table, k).ok()?, want))
        })
        .collect::<Option<_>>()?;
    (0..table.height()).find(|&i| {
        cols.iter()
            .all(|(v, want)| (v[i] - want).abs() <= 1e-9 * want.abs().max(1e-300))
    })
}

/// Indices of up to `n` of `cases` that can fail a ladder (issue 33): judged from a summary
/// `table` of the campaign (matched by the varying values), in turn the largest tumbling
/// count, the min β nearest a class boundary (175°, 90°, 30°), the earliest and the latest
/// t_sb, per filament column; then [`spanning_subset`]'s order for the rest. Corners alone
/// pick rigid cases, whose counts (one half-turn) cannot fail a ±1 tolerance.
pub fn informative_subset(
    cases: &[CaseSpec],
    varying: &[String],
    table: &DataFrame,
    n: usize,
) -> Vec<usize> {
    let rows: Vec<Option<usize>> = cases.iter().map(|c| table_row(table, varying, c)).collect();
    // value of column `col` for case i (NaN where unmatched or not numeric)
    let value = |col: &str, i: usize| -> f64 {
        let Some(r) = rows[i] else { return f64::NAN };
        frame::value(table, col, r).map_or(f64::NAN, |v| cell_value(&v).0)
    };
    let pick_by = |col: &str, score: &dyn Fn(f64) -> f64| -> Option<usize> {
        (0..cases.len())
            .map(|i| (i, value(col, i)))
            .filter(|(_, v)| v.is_finite())
            .max_by(|a, b| score(a.1).total_cmp(&score(b.1)).then(b.0.cmp(&a.0)))
            .map(|(i, _)| i)
    };
    let names = frame::column_names(table);
    let cols = |base: &str| -> Vec<String> {
        names
            .iter()
            .filter(|c| base_name(c) == base)
            .map(|c| c.to_string())
            .collect()
    };
    let boundaries = [
        crate::observe::classify::RIGID_MIN_BETA_DEG,
        crate::observe::classify::SPRINGY_MIN_BETA_DEG,
        crate::observe::classify::C_SHAPE_MIN_BETA_DEG,
    ];
    let mut wanted: Vec<Option<usize>> = Vec::new();
    for c in cols("tumbling_half_turns") {
        wanted.push(pick_by(&c, &|v| v));
    }
    for c in cols("min_beta_deg") {
        let nearest = |v: f64| {
            -boundaries
                .iter()
                .map(|b| (v - b).abs())
                .fold(f64::MAX, f64::min)
        };
        wanted.push(pick_by(&c, &nearest));
    }
    for c in cols("t_sb") {
        wanted.push(pick_by(&c, &|v| -v));
        wanted.push(pick_by(&c, &|v| v));
    }
    for c in cols("min_beta_deg") {
        for b in boundaries {
            wanted.push(pick_by(&c, &|v| -(v - b).abs()));
        }
    }
    let mut out: Vec<usize> = Vec::new();
    for i in wanted.into_iter().flatten() {
        if out.len() < n && !out.contains(&i) {
            out.push(i);
        }
    }
    for i in spanning_subset(cases, varying, cases.len()) {
        if out.len() >= n {
            break;
        }
        if !out.contains(&i) {
            out.push(i);
        }
    }
    out
}

/// A text that sorts like the value (numbers by magnitude, then strings).
fn sort_key(v: &Value) -> String {
    match v {
        Value::Float(x) => number_key(*x),
        Value::Int(i) => number_key(*i as f64),
        other => format!("~{other}"),
    }
}

fn number_key(x: f64) -> String {
    // order-preserving text of a finite f64: flip bits so lexical order = numeric order
    let b = x.to_bits();
    let k = if x.is_sign_negative() {
        !b
    } else {
        b | (1 << 63)
    };
    format!("{k:016x}")
}

/// The campaign of `cases` moved to `level`: explicit cases on the sweep's `[params]`.
pub fn level_sweep(sweep: &Sweep, cases: &[&CaseSpec], level: Level) -> Result<Sweep, ConfigError> {
    let varying = sweep.varying();
    let mut explicit = Vec::with_capacity(cases.len());
    for c in cases {
        let mut values: BTreeMap<String, Value> = varying
            .iter()
            .filter_map(|k| c.params.get(k).map(|v| (k.clone(), v.clone())))
            .collect();
        values.extend(at_level(c, level)?);
        explicit.push(ExplicitCase { values, round: 0 });
    }
    Ok(Sweep {
        name: format!("{}@{}", sweep.name, level.name()),
        description: format!("{} (at {})", sweep.description, level.name()),
        scene: sweep.scene.clone(),
        fixed: sweep.fixed.clone(),
        axes: vec![],
        cases: explicit,
    })
}

/// The observable columns of a summary table, in [`OBSERVABLES`] order, per filament prefix.
pub fn observable_columns(t: &DataFrame) -> Vec<String> {
    let names = frame::column_names(t);
    let mut out = Vec::new();
    for obs in OBSERVABLES {
        for n in &names {
            if base_name(n) == *obs {
                out.push(n.to_string());
            }
        }
    }
    out
}

/// `f2_orbit_class` → `orbit_class`.
pub fn base_name(column: &str) -> &str {
    if let Some(rest) = column.strip_prefix('f')
        && let Some((digits, tail)) = rest.split_once('_')
        && !digits.is_empty()
        && digits.chars().all(|c| c.is_ascii_digit())
    {
        return tail;
    }
    column
}

pub fn is_categorical(column: &str) -> bool {
    CATEGORICAL.contains(&base_name(column))
}

/// A summary cell as a number (classes → their [`CLASSES`] index, booleans 0/1, null NaN)
/// and its label (the class name; empty for numbers).
pub fn cell_value(v: &Cell) -> (f64, String) {
    match v {
        Cell::F64(x) => (*x, String::new()),
        Cell::I64(i) => (*i as f64, String::new()),
        Cell::Bool(b) => (f64::from(u8::from(*b)), String::new()),
        Cell::Str(s) => (
            CLASSES
                .iter()
                .position(|c| c == s)
                .map_or(f64::NAN, |k| k as f64),
            s.clone(),
        ),
        Cell::Null | Cell::NullOf(_) => (f64::NAN, String::new()),
    }
}

/// One case's values of one numeric observable across the levels (coarse to fine), with `h`.
#[derive(Clone, Debug, PartialEq)]
pub struct Ladder {
    pub h: Vec<f64>,
    pub values: Vec<f64>,
}

impl Ladder {
    /// `values[i+1] − values[i]`.
    pub fn changes(&self) -> Vec<f64> {
        self.values.windows(2).map(|w| w[1] - w[0]).collect()
    }

    /// Observed order from the three finest levels, `ln(|Δ_c| / |Δ_f|) / ln(h_c / h_f)`, where
    /// the two changes have one sign and are not zero (otherwise undefined); on unequal
    /// ratios, [`crate::verify::order_from_changes`].
    pub fn order(&self) -> Option<f64> {
        let n = self.values.len();
        if n < 3 {
            return None;
        }
        let (dc, df) = (
            self.values[n - 2] - self.values[n - 3],
            self.values[n - 1] - self.values[n - 2],
        );
        let r = self.h[n - 2] / self.h[n - 1];
        let r_coarse = self.h[n - 3] / self.h[n - 2];
        if (r_coarse / r - 1.0).abs() > 1e-9 {
            // unequal ratios: the order the three levels define (none if they cannot)
            let h = [self.h[n - 3], self.h[n - 2], self.h[n - 1]];
            let v = [self.values[n - 3], self.values[n - 2], self.values[n - 1]];
            return crate::verify::order_from_changes(h, v);
        }
        (dc * df > 0.0 && df.is_finite() && dc.is_finite())
            .then(|| (dc / df).abs().ln() / r.ln())
            .filter(|p| p.is_finite())
    }

    /// Richardson extrapolation from the two finest levels at order `p` (the observed order
    /// where it is defined and positive, else 1, the IB method's order), with its error
    /// estimate |estimate − finest| and the order used.
    pub fn richardson(&self) -> Option<(f64, f64, f64)> {
        let n = self.values.len();
        if n < 2 || !self.values[n - 1].is_finite() || !self.values[n - 2].is_finite() {
            return None;
        }
        let p = self.order().filter(|p| *p > 0.0).unwrap_or(1.0);
        let r = self.h[n - 2] / self.h[n - 1];
        let (c, f) = (self.values[n - 2], self.values[n - 1]);
        let est = f + (f - c) / (r.powf(p) - 1.0);
        Some((est, (est - f).abs(), p))
    }
}

/// Fraction of cases whose label is the same at levels `i` and `i + 1`, for every `i`
/// (cases with a missing label at either level are left out; NaN if none is left).
pub fn unchanged_fractions(labels: &[Vec<String>]) -> Vec<f64> {
    let levels = labels.first().map_or(0, Vec::len);
    (0..levels.saturating_sub(1))
        .map(|i| {
            let pairs: Vec<bool> = labels
                .iter()
                .filter(|l| !l[i].is_empty() && !l[i + 1].is_empty())
                .map(|l| l[i] == l[i + 1])
                .collect();
            if pairs.is_empty() {
                f64::NAN
            } else {
                pairs.iter().filter(|&&s| s).count() as f64 / pairs.len() as f64
            }
        })
        .collect()
}

/// How far an observable may move between a level and the next finer one for the coarser
/// level to count as converged (issue 13's tolerances; docs/convergence.md lists them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// |finer − coarser| ≤ this, in the observable's units.
    Absolute(f64),
    /// |finer − coarser| ≤ this × |finer|.
    Relative(f64),
    /// At least this fraction of the cases keeps its class.
    Agreement(f64),
}

/// The tolerances of the campaign observables that have one (by base name); the others are
/// reported, not judged.
pub const TOLERANCES: &[(&str, Tolerance)] = &[
    ("flow_rate_ratio", Tolerance::Relative(0.02)),
    ("tumbling_half_turns", Tolerance::Absolute(1.0)),
    ("orbit_class", Tolerance::Agreement(0.9)),
    ("t_sb", Tolerance::Relative(0.05)),
];

/// The tolerance of a summary column (`f2_t_sb` → that of `t_sb`), if it has one.
pub fn tolerance(column: &str) -> Option<Tolerance> {
    let base = base_name(column);
    TOLERANCES.iter().find(|(o, _)| *o == base).map(|(_, t)| *t)
}

/// One observable judged between level `level` and `level + 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct Judged {
    pub observable: String,
    pub level: usize,
    pub tolerance: Tolerance,
    /// Worst |change| (Absolute), worst |change|/|finer| (Relative), or the fraction of
    /// cases unchanged (Agreement), over the cases measured at both levels.
    pub measured: f64,
    /// Cases measured at both levels.
    pub cases: usize,
    pub passes: bool,
}

/// Every observable with a tolerance, judged at every level against the next finer one. A
/// level with no case measured at both levels is not judged (no entry).
pub fn judge(levels: usize, m: &[Measured]) -> Vec<Judged> {
    let mut out = Vec::new();
    for (obs, cases) in grouped(m) {
        let Some(tol) = tolerance(&obs) else { continue };
        for level in 0..levels.saturating_sub(1) {
            let pairs: Vec<(&Measured, &Measured)> = cases
                .iter()
                .filter_map(|(_, v)| {
                    let c = v.iter().find(|r| r.level == level)?;
                    let f = v.iter().find(|r| r.level == level + 1)?;
                    let ok = match tol {
                        Tolerance::Agreement(_) => !c.class.is_empty() && !f.class.is_empty(),
                        _ => c.value.is_finite() && f.value.is_finite(),
                    };
                    ok.then_some((*c, *f))
                })
                .collect();
            if pairs.is_empty() {
                continue;
            }
            let (measured, passes) = match tol {
                Tolerance::Absolute(t) => {
                    let w = pairs
                        .iter()
                        .map(|(c, f)| (f.value - c.value).abs())
                        .fold(0.0, f64::max);
                    (w, w <= t)
                }
                Tolerance::Relative(t) => {
                    let w = pairs
                        .iter()
                        .map(|(c, f)| {
                            let d = (f.value - c.value).abs();
                            if d == 0.0 { 0.0 } else { d / f.value.abs() }
                        })
                        .fold(0.0, f64::max);
                    (w, w <= t)
                }
                Tolerance::Agreement(t) => {
                    let same = pairs.iter().filter(|(c, f)| c.class == f.class).count();
                    let frac = same as f64 / pairs.len() as f64;
                    (frac, frac >= t)
                }
            };
            out.push(Judged {
                observable: obs.clone(),
                level,
                tolerance: tol,
                measured,
                cases: pairs.len(),
                passes,
            });
        }
    }
    out
}

/// The coarsest level from which on every judged observable meets its tolerance against the
/// next finer level, at that level and at every finer one judged (a level that passes while a
/// finer one fails is not converged: the finer pair shows the answer still moving). None: no
/// level does, or nothing could be judged.
pub fn cheapest_converged(judged: &[Judged], levels: usize) -> Option<usize> {
    let passes = |l: usize| {
        let at: Vec<&Judged> = judged.iter().filter(|j| j.level == l).collect();
        !at.is_empty() && at.iter().all(|j| j.passes)
    };
    let last = levels.checked_sub(2)?;
    (0..=last).find(|&l| (l..=last).all(passes))
}

/// One measured value of the long table.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// The campaign's case id (the case at the sweep's own grid), the same on every level.
    pub case_id: String,
    /// The varying parameters of the case, `L=0.2 Kb=0.01`.
    pub label: String,
    /// The knob this level refines: `h` for the grid ladder, else the `--refine` key.
    pub knob: String,
    /// The knob's setting at this level (`256x64`, `N=39`).
    pub setting: String,
    pub level: usize,
    pub nx: usize,
    pub ny: usize,
    pub h: f64,
    /// The knob's resolution variable, which the observed order uses: h for the grid, the
    /// value for a refined key (1/(N − 1) for N).
    pub step: f64,
    pub observable: String,
    pub value: f64,
    /// The class name of a categorical observable (empty for numbers).
    pub class: String,
}

/// The chosen cases of `sweep` (`subset` of them, spanning its axes), with their labels.
pub fn chosen_cases(sweep: &Sweep, subset: usize) -> Result<Vec<(CaseSpec, String)>, ConfigError> {
    chosen_cases_from(sweep, subset, None)
}

/// [`chosen_cases`]; with a summary table of the campaign (`from`), the cases that can fail
/// come first ([`informative_subset`]).
pub fn chosen_cases_from(
    sweep: &Sweep,
    subset: usize,
    from: Option<&DataFrame>,
) -> Result<Vec<(CaseSpec, String)>, ConfigError> {
    let cases = sweep.expand()?;
    let varying = sweep.varying();
    let picks = match from {
        Some(t) => informative_subset(&cases, &varying, t, subset),
        None => spanning_subset(&cases, &varying, subset),
    };
    Ok(picks
        .into_iter()
        .map(|i| {
            let c = cases[i].clone();
            let label = varying
                .iter()
                .filter_map(|k| c.params.get(k).map(|v| format!("{k}={v}")))
                .collect::<Vec<_>>()
                .join(" ");
            (c, label)
        })
        .collect())
}

/// The campaign folder of one level under a converge folder.
pub fn level_dir(out: &std::path::Path, level: Level) -> std::path::PathBuf {
    out.join(level.name())
}

/// Runs `cases` on every level of `levels` (each level a campaign folder `out/NXxNY`, so runs
/// resume and finished cases are not recomputed) and collects every observable of every
/// finished case. Returns the measurements and the runner's reports per level.
pub fn run_ladder(
    sweep: &Sweep,
    cases: &[(CaseSpec, String)],
    levels: &[Level],
    out: &std::path::Path,
    cfg: &super::runner::RunConfig,
    stop: &std::sync::atomic::AtomicBool,
) -> anyhow::Result<LadderRun> {
    let specs: Vec<&CaseSpec> = cases.iter().map(|(c, _)| c).collect();
    let mut reports = Vec::new();
    let mut measured = Vec::new();
    let mut seconds = Vec::new();
    for (li, &level) in levels.iter().enumerate() {
        let ls = level_sweep(sweep, &specs, level)?;
        let dir = level_dir(out, level);
        let report = super::runner::run_campaign(&ls, &dir, cfg, stop)?;
        let interrupted = report.interrupted;
        reports.push(report);
        if interrupted {
            break;
        }
        let at = LevelTag {
            knob: "h",
            setting: level.name(),
            level: li,
            step: None,
        };
        let (m, wall) = measure_level(&dir, cases, &ls.expand()?, &at)?;
        measured.extend(m);
        seconds.push(wall.iter().sum::<f64>() / wall.len().max(1) as f64);
    }
    Ok(LadderRun {
        measured,
        seconds,
        reports,
    })
}

/// Which level of which knob a folder holds, for [`measure_level`].
pub struct LevelTag<'a> {
    pub knob: &'a str,
    pub setting: String,
    pub level: usize,
    /// The knob's resolution variable; `None`: the case's grid spacing h.
    pub step: Option<f64>,
}

/// Every observable of the finished cases of one level folder `dir` (`specs[i]` is `cases[i]`
/// at that level; unfinished cases are left out with a note), and their wall seconds.
pub fn measure_level(
    dir: &std::path::Path,
    cases: &[(CaseSpec, String)],
    specs: &[CaseSpec],
    at: &LevelTag,
) -> anyhow::Result<(Vec<Measured>, Vec<f64>)> {
    let mut measured = Vec::new();
    let mut wall = Vec::new();
    for ((base, label), spec) in cases.iter().zip(specs) {
        let Some(t) = super::store::case_summary(&super::store::case_dir(dir, &spec.id())) else {
            continue;
        };
        // an unstable case's observables cover only part of the run
        let status = frame::text_values(&t, "status")
            .ok()
            .and_then(|s| s.first().cloned());
        if status.as_deref() != Some("done") {
            eprintln!("note: {label} at {} did not finish; left out", at.setting);
            continue;
        }
        if let Ok(w) = frame::f64_values(&t, "wall_seconds") {
            wall.extend(w);
        }
        let grid = spec.params.grid()?;
        let h = grid.spacing()?;
        for col in observable_columns(&t) {
            let (value, class) = cell_value(&frame::value(&t, &col, 0)?);
            measured.push(Measured {
                case_id: base.id(),
                label: label.clone(),
                knob: at.knob.to_string(),
                setting: at.setting.clone(),
                level: at.level,
                nx: grid.nx,
                ny: grid.ny,
                h,
                step: at.step.unwrap_or(h),
                observable: col,
                value,
                class,
            });
        }
    }
    Ok((measured, wall))
}

/// What [`run_ladder`] ran and measured.
pub struct LadderRun {
    pub measured: Vec<Measured>,
    /// Mean wall seconds of a finished case, per level that ran.
    pub seconds: Vec<f64>,
    pub reports: Vec<super::runner::Report>,
}

/// Writes `converge.parquet`, `converge.md` and `charts/<observable>.png` into `out`;
/// returns the charts written.
pub fn write_outputs(
    out: &std::path::Path,
    title: &str,
    levels: &[Level],
    run: &LadderRun,
) -> anyhow::Result<Vec<std::path::PathBuf>> {
    crate::output::write_parquet(&long_table(&run.measured)?, &out.join("converge.parquet"))?;
    super::checkpoint::atomic_write(
        &out.join("converge.md"),
        markdown(title, levels, &run.measured, &run.seconds).as_bytes(),
    )?;
    charts(&out.join("charts"), &run.measured)
}

/// The long table: `case_id, label, knob, setting, level, nx, ny, h, step, observable, value,
/// class`.
pub fn long_table(m: &[Measured]) -> anyhow::Result<DataFrame> {
    let text = |name: &str, f: fn(&Measured) -> &str| {
        Column::new(name.into(), m.iter().map(f).collect::<Vec<_>>())
    };
    let num = |name: &str, f: fn(&Measured) -> f64| {
        Column::new(name.into(), m.iter().map(f).collect::<Vec<_>>())
    };
    let int = |name: &str, f: fn(&Measured) -> i64| {
        Column::new(name.into(), m.iter().map(f).collect::<Vec<_>>())
    };
    Ok(DataFrame::new_infer_height(vec![
        text("case_id", |r| &r.case_id),
        text("label", |r| &r.label),
        text("knob", |r| &r.knob),
        text("setting", |r| &r.setting),
        int("level", |r| r.level as i64),
        int("nx", |r| r.nx as i64),
        int("ny", |r| r.ny as i64),
        num("h", |r| r.h),
        num("step", |r| r.step),
        text("observable", |r| &r.observable),
        num("value", |r| r.value),
        text("class", |r| &r.class),
    ])?)
}

/// A case's label and its measurements of one observable, by level.
type CaseRuns<'a> = (String, Vec<&'a Measured>);

/// Observables in first-seen order, and per observable the cases (first-seen order) with
/// their measurements by level.
fn grouped(m: &[Measured]) -> Vec<(String, Vec<CaseRuns<'_>>)> {
    let mut out: Vec<(String, Vec<CaseRuns<'_>>)> = Vec::new();
    for r in m {
        let oi = match out.iter().position(|(o, _)| *o == r.observable) {
            Some(i) => i,
            None => {
                out.push((r.observable.clone(), vec![]));
                out.len() - 1
            }
        };
        let cases = &mut out[oi].1;
        match cases.iter_mut().find(|(c, _)| *c == r.label) {
            Some((_, v)) => v.push(r),
            None => cases.push((r.label.clone(), vec![r])),
        }
    }
    for (_, cases) in &mut out {
        for (_, v) in cases.iter_mut() {
            v.sort_by_key(|r| r.level);
        }
    }
    out
}

/// Rows per observable, observables in first-seen order.
pub fn grouped_by_observable(m: &[Measured]) -> Vec<(String, Vec<&Measured>)> {
    let mut out: Vec<(String, Vec<&Measured>)> = Vec::new();
    for r in m {
        match out.iter_mut().find(|(o, _)| *o == r.observable) {
            Some((_, v)) => v.push(r),
            None => out.push((r.observable.clone(), vec![r])),
        }
    }
    out
}

fn fmt(x: f64) -> String {
    if x.is_nan() {
        "–".into()
    } else if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e4 || x.abs() < 1e-3 {
        format!("{x:.3e}")
    } else {
        format!("{x:.4}")
    }
}

/// `converge.md`: per observable, each case's value per level, changes, observed order and
/// Richardson estimate (numbers), or the class per level and the fraction unchanged (classes).
pub fn markdown(title: &str, levels: &[Level], m: &[Measured], seconds: &[f64]) -> String {
    let mut s = format!("# {title}\n\n");
    let names: Vec<String> = levels.iter().map(Level::name).collect();
    s += &grid_intro(&names);
    s += &knob_markdown(&names, m, seconds);
    s
}

/// What the grid ladder holds fixed and how the order and Richardson columns are made.
pub fn grid_intro(names: &[String]) -> String {
    format!(
        "Levels (coarse → fine): {}. The scheme and the physical parameters are fixed; with the \
         4-point kernels so is ds/h (N − 1 ∝ 1/h), with the Gaussian N and σ (the points are the \
         body's); dt ∝ h (implicit, Stokes) or h² (explicit). Observed order p from the three \
         finest levels where their changes share a sign; Richardson from the two finest at p \
         (p = 1 where p is undefined), error = |estimate − finest|.\n\n",
        names.join(", ")
    )
}

/// One knob's sections of `converge.md` (levels `names`, coarse to fine): wall seconds, the
/// tolerance verdict and per observable the values per level.
pub fn knob_markdown(names: &[String], m: &[Measured], seconds: &[f64]) -> String {
    let mut s = String::new();
    if !seconds.is_empty() {
        s += "| level | wall seconds per case (mean) |\n|---|---|\n";
        for (n, w) in names.iter().zip(seconds) {
            s += &format!("| {n} | {} |\n", fmt(*w));
        }
        s += "\n";
    }
    s += &verdict_markdown(names, m);
    for (obs, cases) in grouped(m) {
        s += &format!("## {obs}\n\n");
        if is_categorical(&obs) {
            s += &format!(
                "| case | {} |\n|---|{}\n",
                names.join(" | "),
                "---|".repeat(names.len())
            );
            let mut labels = Vec::new();
            for (case, v) in &cases {
                let row: Vec<String> = (0..names.len())
                    .map(|l| {
                        v.iter()
                            .find(|r| r.level == l)
                            .map_or(String::new(), |r| r.class.clone())
                    })
                    .collect();
                s += &format!("| {case} | {} |\n", row.join(" | "));
                labels.push(row);
            }
            let fr = unchanged_fractions(&labels);
            let parts: Vec<String> = fr
                .iter()
                .enumerate()
                .map(|(i, f)| format!("{} → {}: {}", names[i], names[i + 1], fmt(*f)))
                .collect();
            s += &format!(
                "\nFraction of cases unchanged from the next finer level: {}.\n\n",
                parts.join("; ")
            );
            continue;
        }
        s += &format!(
            "| case | {} | changes | order p | Richardson ± error |\n|---|{}---|---|---|\n",
            names.join(" | "),
            "---|".repeat(names.len())
        );
        let mut finest_changes = Vec::new();
        for (case, v) in &cases {
            let row: Vec<f64> = (0..names.len())
                .map(|l| {
                    v.iter()
                        .find(|r| r.level == l)
                        .map_or(f64::NAN, |r| r.value)
                })
                .collect();
            let h: Vec<f64> = (0..names.len())
                .map(|l| v.iter().find(|r| r.level == l).map_or(f64::NAN, |r| r.step))
                .collect();
            let ladder = Ladder {
                h,
                values: row.clone(),
            };
            let ch = ladder.changes();
            if let Some(c) = ch.last() {
                finest_changes.push(c.abs());
            }
            let rich = ladder.richardson().map_or("–".into(), |(e, err, p)| {
                format!("{} ± {} (p = {})", fmt(e), fmt(err), fmt(p))
            });
            s += &format!(
                "| {case} | {} | {} | {} | {rich} |\n",
                row.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(" | "),
                ch.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(", "),
                ladder.order().map_or("–".into(), fmt),
            );
        }
        let finite: Vec<f64> = finest_changes
            .into_iter()
            .filter(|x| x.is_finite())
            .collect();
        if !finite.is_empty() {
            let max = finite.iter().copied().fold(0.0, f64::max);
            s += &format!(
                "\nLargest |change| at the finest step: {} ({} cases).\n\n",
                fmt(max),
                finite.len()
            );
        } else {
            s += "\n";
        }
    }
    s
}

/// `x` to 3 decimals without trailing zeros (5.000000000000001 → 5, 0.25 → 0.25).
fn short(x: f64) -> String {
    let t = format!("{x:.3}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The tolerance section of `converge.md`: each judged observable per level pair, and the
/// cheapest level that meets them all.
fn verdict_markdown(names: &[String], m: &[Measured]) -> String {
    let judged = judge(names.len(), m);
    if judged.is_empty() {
        return String::new();
    }
    let mut s = String::from(
        "## Tolerances against the next finer level\n\n\
         | observable | tolerance | level → finer | measured | cases | meets |\n\
         |---|---|---|---|---|---|\n",
    );
    for j in &judged {
        let (tol, measured) = match j.tolerance {
            Tolerance::Absolute(t) => (format!("± {}", short(t)), fmt(j.measured)),
            Tolerance::Relative(t) => (
                format!("± {} %", short(100.0 * t)),
                format!("{} %", short(100.0 * j.measured)),
            ),
            Tolerance::Agreement(t) => (
                format!("≥ {} % unchanged", short(100.0 * t)),
                format!("{} % unchanged", short(100.0 * j.measured)),
            ),
        };
        s += &format!(
            "| {} | {tol} | {} → {} | {measured} | {} | {} |\n",
            j.observable,
            names[j.level],
            names[j.level + 1],
            j.cases,
            if j.passes { "yes" } else { "**no**" }
        );
    }
    s += &match cheapest_converged(&judged, names.len()) {
        Some(l) => format!(
            "\nCheapest level from which every level meets every tolerance against the next \
                finer: **{}**.\n\n",
            names[l]
        ),
        None => "\nNo level of this ladder meets every tolerance against the next finer one at \
            every step up to the finest.\n\n"
            .to_string(),
    };
    s
}

/// One PNG per observable: value against h, one line per case (classes by their index in
/// [`CLASSES`]). Returns the files written.
pub fn charts(dir: &std::path::Path, m: &[Measured]) -> anyhow::Result<Vec<std::path::PathBuf>> {
    charts_against(dir, m, "h")
}

/// [`charts`] against the knob's resolution variable `x` ([`Measured::step`]).
pub fn charts_against(
    dir: &std::path::Path,
    m: &[Measured],
    x: &str,
) -> anyhow::Result<Vec<std::path::PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut files = Vec::new();
    for (obs, cases) in grouped(m) {
        let series: Vec<crate::plot::Series> = cases
            .iter()
            .map(|(case, v)| {
                crate::plot::Series::line_points(
                    case,
                    v.iter().map(|r| r.step).collect(),
                    v.iter().map(|r| r.value).collect(),
                )
            })
            .collect();
        let y = if is_categorical(&obs) {
            format!("{obs} (0 rigid, 1 springy, 2 C, 3 S, 4 complex)")
        } else {
            obs.clone()
        };
        let path = dir.join(format!("{obs}.png"));
        match crate::plot::line_plot(
            &path,
            &format!("{obs} against {x}"),
            x,
            &y,
            &series,
            true,
            false,
        ) {
            Ok(()) => files.push(path),
            // an observable with no finite value (e.g. t_sb never reached) has nothing to draw
            Err(e) => eprintln!("note: no chart for {obs}: {e:#}"),
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measured(label: &str, level: usize, obs: &str, value: f64, class: &str) -> Measured {
        Measured {
            case_id: label.into(),
            label: label.into(),
            knob: "h".into(),
            setting: format!("{}x{}", 64 << level, 16 << level),
            level,
            nx: 64 << level,
            ny: 16 << level,
            h: 1.0 / (16 << level) as f64,
            step: 1.0 / (16 << level) as f64,
            observable: obs.into(),
            value,
            class: class.into(),
        }
    }

    #[test]
    fn tolerances_judge_each_level_against_the_next_finer() {
        let mut m = Vec::new();
        // flow-rate ratio: 10 % then 1 % change (relative to the finer value)
        for (l, v) in [1.1, 1.0, 1.01].iter().enumerate() {
            m.push(measured("a", l, "flow_rate_ratio", *v, ""));
        }
        // tumbling of two filaments: changes of 3 then 1 half-turns (f2 decides)
        for (l, (v1, v2)) in [(5.0, 6.0), (5.0, 3.0), (5.0, 2.0)].iter().enumerate() {
            m.push(measured("a", l, "f1_tumbling_half_turns", *v1, ""));
            m.push(measured("a", l, "f2_tumbling_half_turns", *v2, ""));
        }
        // classes: 10 cases, 8 then 9 unchanged
        for c in 0..10 {
            let label = format!("c{c}");
            let classes = [
                if c < 2 { "S" } else { "C" },
                if c < 1 { "S" } else { "C" },
                "C",
            ];
            for (l, k) in classes.iter().enumerate() {
                m.push(measured(&label, l, "f1_orbit_class", 2.0, k));
            }
        }
        // an observable without a tolerance is not judged
        m.push(measured("a", 0, "min_beta_deg", 10.0, ""));
        m.push(measured("a", 1, "min_beta_deg", 90.0, ""));
        let j = judge(3, &m);
        let get = |o: &str, l: usize| {
            j.iter()
                .find(|x| x.observable == o && x.level == l)
                .unwrap()
        };
        assert!((get("flow_rate_ratio", 0).measured - 0.1).abs() < 1e-12);
        assert!(!get("flow_rate_ratio", 0).passes);
        assert!((get("flow_rate_ratio", 1).measured - 0.01 / 1.01).abs() < 1e-12);
        assert!(get("flow_rate_ratio", 1).passes);
        assert_eq!(get("f2_tumbling_half_turns", 0).measured, 3.0);
        assert!(get("f2_tumbling_half_turns", 1).passes);
        assert_eq!(get("f1_orbit_class", 0).measured, 0.9);
        assert!(get("f1_orbit_class", 0).passes);
        assert_eq!(get("f1_orbit_class", 0).cases, 10);
        assert!(j.iter().all(|x| x.observable != "min_beta_deg"));
        // level 0 fails (ratio, tumbling), level 1 meets all
        assert_eq!(cheapest_converged(&j, 3), Some(1));
        let md = markdown(
            "t",
            &[
                Level { nx: 64, ny: 16 },
                Level { nx: 128, ny: 32 },
                Level { nx: 256, ny: 64 },
            ],
            &m,
            &[],
        );
        assert!(
            md.contains(
                "Cheapest level from which every level meets every tolerance against the next \
                    finer: **128x32**"
            ),
            "{md}"
        );
        // nothing passes at the only judged level: no verdict level
        let two: Vec<Measured> = m.iter().filter(|r| r.level < 2).cloned().collect();
        assert_eq!(cheapest_converged(&judge(2, &two), 2), None);
        // a fourth level where the ratio moves 10 % again: level 1 passes against level 2,
        // but level 2 fails against 3, so nothing is converged
        let mut four = m.clone();
        four.push(measured("a", 3, "flow_rate_ratio", 1.01 * 1.1, ""));
        assert_eq!(cheapest_converged(&judge(4, &four), 4), None);
    }

    #[test]
    fn ladder_text_is_checked() {
        let l = parse_ladder("128x32, 256x64").unwrap();
        assert_eq!(
            l,
            vec![Level { nx: 128, ny: 32 }, Level { nx: 256, ny: 64 }]
        );
        for bad in ["128x32", "256x64,128x32", "128-32,256x64", "2x2,4x4"] {
            assert!(
                parse_ladder(bad)
                    .unwrap_err()
                    .to_string()
                    .contains("--ladder"),
                "{bad}"
            );
        }
    }

    #[test]
    fn refinement_keeps_link_and_wall_spacing_per_cell() {
        let mut params = crate::scene::scene("wavy_channel").unwrap().defaults;
        params
            .apply_text(&["nx=256".into(), "ny=64".into(), "wall_points=251".into()])
            .unwrap();
        let spec = CaseSpec {
            scene: "wavy_channel".into(),
            params,
        };
        let fine = at_level(&spec, Level { nx: 512, ny: 128 }).unwrap();
        // a periodic wall's n points have n gaps: 251 → 502, not (251 − 1)·2 + 1 = 501
        assert_eq!(fine["wall_points"], Value::Int(502));
        let mut params = crate::scene::scene("free_filament_shear").unwrap().defaults;
        params
            .apply_text(&[
                "nx=256".into(),
                "ny=64".into(),
                "N=26".into(),
                "kernel=peskin".into(),
                "kernel_sigma=0".into(),
            ])
            .unwrap();
        let spec = CaseSpec {
            scene: "free_filament_shear".into(),
            params,
        };
        let fine = at_level(&spec, Level { nx: 512, ny: 128 }).unwrap();
        // a filament's N points have N − 1 links: 26 → 51
        assert_eq!(fine["N"], Value::Int(51));
    }

    #[test]
    fn order_and_richardson_recover_a_known_expansion() {
        // v(h) = 2 + 3 h², h = 1/8, 1/16, 1/32: order 2 and the limit 2 exactly
        let h = vec![0.125, 0.0625, 0.03125];
        let values: Vec<f64> = h.iter().map(|h: &f64| 2.0 + 3.0 * h * h).collect();
        let l = Ladder { h, values };
        assert!((l.order().unwrap() - 2.0).abs() < 1e-12);
        let (est, err, p) = l.richardson().unwrap();
        assert!((est - 2.0).abs() < 1e-12 && (p - 2.0).abs() < 1e-12);
        assert!((err - 3.0 * 0.03125f64.powi(2)).abs() < 1e-12);
        // unequal ratios (128x32, 192x48, 256x64): still order 2
        let h = vec![1.0 / 32.0, 1.0 / 48.0, 1.0 / 64.0];
        let values: Vec<f64> = h.iter().map(|h: &f64| 2.0 + 3.0 * h * h).collect();
        let l = Ladder { h, values };
        assert!((l.order().unwrap() - 2.0).abs() < 1e-9, "{:?}", l.order());
        // oscillating changes: no order, Richardson falls back to first order
        let l = Ladder {
            h: vec![0.1, 0.05, 0.025],
            values: vec![1.0, 2.0, 1.5],
        };
        assert!(l.order().is_none());
        assert_eq!(l.richardson().unwrap().2, 1.0);
        assert_eq!(
            unchanged_fractions(&[
                vec!["C".into(), "C".into(), "S".into()],
                vec!["rigid".into(), "rigid".into(), "rigid".into()]
            ]),
            vec![1.0, 0.5]
        );
    }

    #[test]
    fn refinement_keeps_ds_over_h_and_scales_dt_by_the_scheme() {
        let mut p = crate::scene::scene("two_filaments_shear").unwrap().defaults;
        p.set("nx", 128usize).unwrap();
        p.set("ny", 32usize).unwrap();
        p.set("N", 20usize).unwrap();
        p.set("kernel", "peskin").unwrap();
        p.set("kernel_sigma", 0.0).unwrap();
        let spec = CaseSpec {
            scene: "two_filaments_shear".into(),
            params: p,
        };
        let o = at_level(&spec, Level { nx: 256, ny: 64 }).unwrap();
        assert_eq!(o["N"], Value::Int(39));
        assert_eq!(o["dt"], Value::Float(spec.params.f64("dt").unwrap() / 2.0));

        // the Gaussian's points belong to the body: N stays, the grid and dt still move
        let mut g = spec.clone();
        g.params.set("kernel", "Gaussian").unwrap();
        g.params.set("kernel_sigma", 0.03125).unwrap();
        let o = at_level(&g, Level { nx: 256, ny: 64 }).unwrap();
        assert!(!o.contains_key("N"), "{o:?}");
        assert_eq!(o["ny"], Value::Int(64));
        assert_eq!(o["dt"], Value::Float(spec.params.f64("dt").unwrap() / 2.0));
    }

    #[test]
    fn the_informative_subset_takes_the_largest_count_and_the_boundary_cases() {
        // the orbit map's 42 cases (K × Kb) from the 256×64 sweep: `expand` builds every
        // case, and the converged orbit_classes.toml (the same axes) builds them at 512×128
        let sweep = Sweep::load(std::path::Path::new("sweeps/orbit_classes_256.toml")).unwrap();
        let cases = sweep.expand().unwrap();
        let varying = sweep.varying();
        // a made-up summary: one soft case tumbles 7 times, one sits at β = 91° (1° from the
        // springy/C boundary), t_sb spans 0.2 … 2.9; every other case is a rigid one-turner
        let (mut k, mut kb, mut turns, mut beta, mut tsb) =
            (vec![], vec![], vec![], vec![], vec![]);
        for (i, c) in cases.iter().enumerate() {
            k.push(c.params.f64("K").unwrap());
            kb.push(c.params.f64("Kb").unwrap());
            turns.push(if i == 17 { 7i64 } else { 1 });
            beta.push(if i == 23 {
                91.0
            } else {
                178.0 + 0.01 * i as f64
            });
            tsb.push(if i == 5 {
                0.2
            } else if i == 31 {
                2.9
            } else {
                1.0
            });
        }
        let t = polars::df!(
            "K" => k,
            "Kb" => kb,
            "tumbling_half_turns" => turns,
            "min_beta_deg" => beta,
            "t_sb" => tsb,
        )
        .unwrap();
        let picks = informative_subset(&cases, &varying, &t, 4);
        assert_eq!(picks, vec![17, 23, 5, 31], "{picks:?}");
        // corners alone would not take the 7-turn case
        assert!(!spanning_subset(&cases, &varying, 4).contains(&17));
        // more than the informative ones: the spanning order fills the rest, no repeats
        let more = informative_subset(&cases, &varying, &t, 10);
        assert_eq!(more.len(), 10);
        assert_eq!(&more[..4], &[17, 23, 5, 31]);
        let mut d = more.clone();
        d.sort();
        d.dedup();
        assert_eq!(d.len(), 10);
    }
}
