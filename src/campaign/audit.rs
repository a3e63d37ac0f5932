//! Error bars in every campaign (`ibsweep run … --audit F`): a fraction F of the cases,
//! chosen to span the axes ([`converge::spanning_subset`]), run again one level finer (twice
//! nx and ny, by [`converge::at_level`]'s rule) in the campaign folder's `audit/`, a campaign
//! of its own (resumed and cached like any). The merged summary then carries `audited` and,
//! for audited cases, `audit_<observable>` = fine − coarse (for classes: `same` or
//! `coarse→fine`), and [`verdict`] sums them up in one paragraph for `status` and `export`.
//! [`campaign_frame`] is the merged summary with those columns, as `export` and the report
//! read it, and [`run_audited`] runs a campaign, then its audit, then writes the merged summary
//! once with the audit's columns (what `ibsweep run` does; the runner itself knows nothing of
//! audits, so the campaign modules import one another one way).

use super::converge::{self, Level};
use super::folder;
use super::runner::{Report, RunConfig, run_campaign, run_cases};
use super::store::{self, case_dir, case_summary};
use super::sweep::{ExplicitCase, Sweep};
use crate::case::CaseSpec;
use crate::error::ConfigError;
use crate::output::{Value as Cell, frame};
use anyhow::Result;
use polars::prelude::{Column, DataFrame};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The audit's campaign folder inside a campaign folder.
pub fn audit_dir(out: &Path) -> PathBuf {
    folder::audit_dir(out)
}

/// Checks `--audit F`: a fraction in (0, 1].
pub fn check_fraction(f: f64) -> Result<f64, ConfigError> {
    if f.is_finite() && f > 0.0 && f <= 1.0 {
        Ok(f)
    } else {
        Err(ConfigError::invalid(
            "--audit",
            format!("{f} is not a fraction of the cases in (0, 1]"),
        ))
    }
}

/// The audit of `sweep`: the chosen cases (⌈F·cases⌉, at least one) and, for each, the sweep
/// entry one level finer.
pub fn audit_sweep(sweep: &Sweep, fraction: f64) -> Result<(Vec<CaseSpec>, Sweep), ConfigError> {
    let fraction = check_fraction(fraction)?;
    let n = ((fraction * sweep.len() as f64).ceil() as usize).max(1);
    let chosen = converge::chosen_cases(sweep, n)?;
    let varying = sweep.varying();
    let mut cases = Vec::new();
    for (c, _) in &chosen {
        let grid = c.params.grid()?;
        let level = Level {
            nx: 2 * grid.nx,
            ny: 2 * grid.ny,
        };
        let mut values: BTreeMap<_, _> = varying
            .iter()
            .filter_map(|k| c.params.get(k).map(|v| (k.clone(), v.clone())))
            .collect();
        values.extend(converge::at_level(c, level)?);
        cases.push(ExplicitCase { values, round: 0 });
    }
    let fine = Sweep {
        name: format!("{}-audit", sweep.name),
        description: format!("{} (audit: one level finer)", sweep.description),
        scene: sweep.scene.clone(),
        fixed: sweep.fixed.clone(),
        axes: vec![],
        cases,
    };
    Ok((chosen.into_iter().map(|(c, _)| c).collect(), fine))
}

/// The audit of `sweep` into `out/audit`: records which case each audit run refines and
/// returns the finer sweep and its campaign folder, for the runner to run.
pub fn prepare(sweep: &Sweep, fraction: f64, out: &Path) -> Result<(Sweep, PathBuf)> {
    let (coarse, fine) = audit_sweep(sweep, fraction)?;
    let map: BTreeMap<String, String> = coarse
        .iter()
        .zip(fine.expand()?)
        .map(|(c, f)| (c.id(), f.id()))
        .collect();
    folder::write_audit_map(out, &map)?;
    Ok((fine, audit_dir(out)))
}

/// Run the audit of `sweep` (a `fraction` of its cases one level finer) into `out/audit`, a
/// campaign of its own.
pub fn run_audit(
    sweep: &Sweep,
    fraction: f64,
    out: &Path,
    cfg: &RunConfig,
    stop: &AtomicBool,
) -> Result<Report> {
    let (fine, dir) = prepare(sweep, fraction, out)?;
    run_campaign(&fine, &dir, cfg, stop)
}

/// Run a campaign and, with `audit = Some(F)` and unless interrupted, its audit; then write
/// the campaign's merged summary once, with the audit's columns (also those of an earlier
/// audit). Returns both reports.
pub fn run_audited(
    sweep: &Sweep,
    out: &Path,
    cfg: &RunConfig,
    audit: Option<f64>,
    stop: &AtomicBool,
) -> Result<(Report, Option<Report>)> {
    let mut report = run_cases(sweep, out, cfg, stop)?;
    let audited = match audit.filter(|_| !report.interrupted) {
        Some(f) => Some(run_audit(sweep, f, out, cfg, stop)?),
        None => None,
    };
    if !report.ids.is_empty() {
        report.summary_rows = write_summary(out, &report.summary_ids(out, cfg.reuse_stale))?;
    }
    Ok((report, audited))
}

/// Write the merged `out/summary.parquet` of cases `ids`, with the audit's columns when the
/// campaign has an audit. Returns the number of rows.
pub fn write_summary(out: &Path, ids: &[String]) -> Result<usize> {
    store::write_summary_frame(out, &merged_frame(out, ids)?)
}

/// The merged summary of campaign folder `out` (the manifest's case ids, those with a
/// verified summary), with the audit columns if it was audited; and the manifest's ids.
pub fn campaign_frame(out: &Path) -> Result<(Vec<String>, DataFrame)> {
    let ids = folder::read_manifest(out)?.ids();
    let df = merged_frame(out, &ids)?;
    Ok((ids, df))
}

/// The merged summary of cases `ids` of `out`, with the audit columns if it was audited.
pub fn merged_frame(out: &Path, ids: &[String]) -> Result<DataFrame> {
    attach(out, store::merged_summary(out, ids)?)
}

/// `table` (a campaign's merged summary) with `audited` and the `audit_<observable>` columns
/// added, if the campaign folder `out` has an audit; unchanged otherwise. A case counts as
/// audited once its finer run finished (status `done`).
pub fn attach(out: &Path, df: polars::prelude::DataFrame) -> Result<polars::prelude::DataFrame> {
    let Some(map) = folder::read_audit_map(out)? else {
        return Ok(df);
    };
    if df.height() == 0 || df.column("case_id").is_err() {
        return Ok(df);
    }
    let ids = frame::text_values(&df, "case_id")?;
    let dir = audit_dir(out);
    let fine: Vec<Option<DataFrame>> = ids
        .iter()
        .map(|id| {
            map.get(id)
                .and_then(|f| case_summary(&case_dir(&dir, f)))
                .filter(|t| first_str(t, "status").as_deref() == Some("done"))
        })
        .collect();
    let mut table = df;
    for col in converge::observable_columns(&table) {
        let column = audit_column(&table, &fine, &col)?;
        table.with_column(column)?;
    }
    let audited: Vec<bool> = fine.iter().map(Option::is_some).collect();
    table.with_column(Column::new("audited".into(), audited))?;
    Ok(table)
}

/// The first entry of text column `name` of `df` (a null as "").
fn first_str(df: &DataFrame, name: &str) -> Option<String> {
    frame::text_values(df, name).ok()?.into_iter().next()
}

/// `audit_<col>`: per case, fine − coarse (for classes `same` or `coarse→fine`), null where
/// the case has no finished finer run or either value is missing.
fn audit_column(table: &DataFrame, fine: &[Option<DataFrame>], col: &str) -> Result<Column> {
    let mut nums = Vec::with_capacity(fine.len());
    let mut labels = Vec::with_capacity(fine.len());
    for (i, f) in fine.iter().enumerate() {
        let coarse = frame::value(table, col, i)?;
        let finer = match f {
            Some(t) if t.column(col).is_ok() => frame::value(t, col, 0)?,
            _ => Cell::Null,
        };
        let ((c, cl), (fv, fl)) = (converge::cell_value(&coarse), converge::cell_value(&finer));
        let present = f.is_some() && !matches!(finer, Cell::Null) && !matches!(coarse, Cell::Null);
        nums.push(present.then_some(fv - c).filter(|d| !d.is_nan()));
        labels.push(match (present, cl == fl) {
            (false, _) => None,
            (true, true) => Some("same".to_string()),
            (true, false) => Some(format!("{cl}→{fl}")),
        });
    }
    let name = format!("audit_{col}").into();
    Ok(if converge::is_categorical(col) {
        Column::new(name, labels)
    } else {
        Column::new(name, nums)
    })
}

/// Of the audited rows of class column `name` (`same` or `coarse→fine`), how many kept their
/// class, and how many there are.
fn kept_classes(table: &DataFrame, name: &str, audited: &[bool]) -> Option<(usize, usize)> {
    let v = frame::text_values(table, name).ok()?;
    let rows: Vec<&String> = v
        .iter()
        .zip(audited)
        .filter(|(_, a)| **a)
        .map(|(s, _)| s)
        .collect();
    Some((
        rows.iter().filter(|s| s.as_str() == "same").count(),
        rows.len(),
    ))
}

/// One paragraph on a table with audit columns (None without them): how many cases were
/// audited, per observable the largest and median |fine − coarse| (classes: how many kept),
/// and whether the observables look resolved.
pub fn verdict(table: &DataFrame) -> Option<String> {
    let audited: Vec<bool> = frame::bool_values(table, "audited")
        .ok()?
        .into_iter()
        .map(|a| a.unwrap_or(false))
        .collect();
    let n = audited.iter().filter(|&&a| a).count();
    if n == 0 {
        return Some(format!(
            "Audit: none of the {} cases has a finished finer run yet (`ibsweep run … --audit F` \
             runs them).",
            audited.len()
        ));
    }
    let mut parts = Vec::new();
    let mut unresolved = Vec::new();
    for name in frame::column_names(table) {
        let Some(col) = name.strip_prefix("audit_") else {
            continue;
        };
        if converge::is_categorical(col) {
            let Some((same, of)) = kept_classes(table, &name, &audited) else {
                continue;
            };
            parts.push(format!("{col} unchanged in {same} of {of}"));
            if same * 10 < of * 9 {
                unresolved.push(col.to_string());
            }
        } else {
            let Ok(v) = frame::f64_values(table, &name) else {
                continue;
            };
            let mut d: Vec<f64> = v
                .iter()
                .zip(&audited)
                .filter(|(x, a)| **a && x.is_finite())
                .map(|(x, _)| x.abs())
                .collect();
            if d.is_empty() {
                continue;
            }
            d.sort_by(f64::total_cmp);
            let (max, med) = (d[d.len() - 1], d[d.len() / 2]);
            // relative to the observable's spread over the campaign, where it has one
            let spread = frame::f64_values(table, col).ok().map(|c| {
                let f: Vec<f64> = c.into_iter().filter(|x| x.is_finite()).collect();
                f.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                    - f.iter().copied().fold(f64::INFINITY, f64::min)
            });
            parts.push(format!("{col} changes by up to {max:.3} (median {med:.3})"));
            if spread.is_some_and(|s| s > 0.0 && max > 0.1 * s) {
                unresolved.push(col.to_string());
            }
        }
    }
    let tail = if unresolved.is_empty() {
        "every audited observable moved by less than a tenth of its spread over the campaign \
         (classes: kept in ≥ 90 % of cases), so at this resolution the campaign's trends are \
         resolved."
            .to_string()
    } else {
        format!(
            "not resolved at this grid: {} (a change above a tenth of the observable's spread \
             over the campaign, or classes kept in < 90 % of cases); read those columns with the \
             audit as their error bar, or refine (`ibsweep converge`).",
            unresolved.join(", ")
        )
    };
    Some(format!(
        "Audit: {n} of {} cases rerun at twice the resolution (same physics and scheme; ds/h \
         kept, or N with the Gaussian). {}. Verdict: {tail}",
        audited.len(),
        parts.join("; ")
    ))
}
