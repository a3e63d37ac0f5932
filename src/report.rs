//! `ibsweep report`: one self-contained HTML page per campaign. Every figure is a PNG
//! embedded as base64 (the file can be mailed on its own); links to each case's own
//! figures are relative to the page. The summary is read through
//! [`audit::campaign_frame`], the code `ibsweep export` uses, so the page shows what an
//! export would contain.
//!
//! Sections (each says "not present" when its data do not exist): the sweep and its axes,
//! case counts by status, wall and CPU time, regime maps (orbit class against VFF, a row per
//! L), heat maps of the key observables over the two main axes, the convergence audit, the
//! surrogate fit, failures with their reasons, and the cases with links to their figures.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::campaign::audit;
use crate::campaign::folder::{self, Manifest};
use crate::campaign::store::{self, CaseState};
use crate::output::{Value, frame, read_table};
use crate::plot::tables::{
    RegimeSpec, SurfaceSpec, label_column, quantity_label, regime_map, surface,
};
use crate::plot::{Series, line_plot};
use polars::prelude::DataFrame;

/// Section ids of the page, in order (tests and the browser check look for them).
pub const SECTIONS: [&str; 9] = [
    "sweep",
    "status",
    "time",
    "regime",
    "heatmaps",
    "convergence",
    "surrogate",
    "failures",
    "cases",
];

/// Base names (after an optional `fK_` prefix) of the observables given a heat map.
const KEY_OBSERVABLES: [&str; 9] = [
    "tumbling_half_turns",
    "min_beta_deg",
    "mean_theta_deg",
    "max_length_error_pct",
    "final_separation",
    "flow_rate_ratio",
    "oscillation_rel_amplitude",
    "y_displacement",
    "max_u",
];
/// At most this many heat maps.
const MAX_HEATMAPS: usize = 8;

/// What was written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportInfo {
    pub cases: usize,
    pub figures: usize,
    pub bytes: usize,
}

/// Write the report of campaign folder `dir` to `out` (HTML).
pub fn write_report(dir: &Path, out: &Path) -> Result<ReportInfo> {
    let link_base = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let (html, cases, figures) = render_report(dir, &link_base)?;
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    crate::campaign::checkpoint::atomic_write(out, html.as_bytes())
        .with_context(|| format!("writing {}", out.display()))?;
    Ok(ReportInfo {
        cases,
        figures,
        bytes: html.len(),
    })
}

/// The page for campaign `dir`, with case links relative to folder `link_base`; also the
/// number of cases and of embedded figures.
pub fn render_report(dir: &Path, link_base: &Path) -> Result<(String, usize, usize)> {
    let manifest = folder::read_manifest(dir)?;
    let (ids, table) = audit::campaign_frame(dir)?;
    let scratch = Scratch::new()?;
    let mut page = Page::default();
    let name = manifest.sweep.clone();
    let axes = sweep_axes(&manifest);

    page.sweep_section(dir, &manifest, &axes, ids.len());
    let states: Vec<(String, CaseState)> = ids
        .iter()
        .map(|id| (id.clone(), store::case_state(&store::case_dir(dir, id))))
        .collect();
    page.status_section(&states, &table);
    page.time_section(&manifest, &table);
    page.regime_section(&table, &axes, &scratch)?;
    page.heatmap_section(&table, &axes, &scratch)?;
    page.convergence_section(dir, &table)?;
    page.surrogate_section(dir)?;
    page.failures_section(&states, &table);
    page.cases_section(dir, link_base, &manifest, &axes, &states);

    let html = page.finish(&name, &manifest);
    Ok((html, ids.len(), page.figures))
}

/// A sweep axis: its name and values in order.
type AxisValues = (String, Vec<String>);

/// The varying parameters of the manifest, each with its distinct values: ascending when they
/// are all numbers, else in manifest order (which follows the case ids, not the sweep file).
fn sweep_axes(manifest: &Manifest) -> Vec<AxisValues> {
    manifest
        .varying
        .iter()
        .map(|n| {
            let mut values: Vec<String> = Vec::new();
            for c in &manifest.cases {
                let v = value_text(c.varying.get(n));
                if !values.contains(&v) {
                    values.push(v);
                }
            }
            let numbers: Option<Vec<f64>> = values.iter().map(|v| v.parse().ok()).collect();
            if let Some(x) = numbers {
                let mut pairs: Vec<(f64, String)> = x.into_iter().zip(values).collect();
                pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
                values = pairs.into_iter().map(|p| p.1).collect();
            }
            (n.clone(), values)
        })
        .collect()
}

/// A manifest value as text ("" when absent).
fn value_text(v: Option<&crate::scene::Value>) -> String {
    v.and_then(|v| serde_json::to_value(v).ok())
        .map_or(String::new(), |v| json_text(&v))
}

fn json_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Null => String::new(),
        other => other.to_string(),
    }
}

/// The two axes with the most values (the sweep's main axes), most values first.
fn main_axes(axes: &[AxisValues]) -> Vec<&AxisValues> {
    let mut v: Vec<&AxisValues> = axes.iter().filter(|a| a.1.len() > 1).collect();
    v.sort_by_key(|a| std::cmp::Reverse(a.1.len()));
    v.truncate(2);
    v
}

/// Whether a numeric column should be drawn on a log axis: positive and spanning a decade.
fn spans_decades(table: &DataFrame, column: &str) -> bool {
    let Ok(v) = frame::f64_values(table, column) else {
        return false;
    };
    let finite: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    lo > 0.0 && hi / lo >= 10.0
}

/// A private folder for the figures while the page is built, removed afterwards: created
/// exclusively (never an existing folder or symlink) with mode 0700, under the temp dir.
struct Scratch {
    dir: PathBuf,
    next: std::cell::Cell<usize>,
}

impl Scratch {
    fn new() -> Result<Scratch> {
        Self::new_in(&std::env::temp_dir())
    }

    fn new_in(parent: &Path) -> Result<Scratch> {
        use std::os::unix::fs::DirBuilderExt;
        let mut builder = std::fs::DirBuilder::new();
        builder.mode(0o700);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        for attempt in 0..100u32 {
            let dir = parent.join(format!(
                "ibsweep-report-{}-{nanos:x}-{attempt}",
                std::process::id()
            ));
            match builder.create(&dir) {
                Ok(()) => {
                    return Ok(Scratch {
                        dir,
                        next: std::cell::Cell::new(0),
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e).with_context(|| format!("creating {}", dir.display())),
            }
        }
        anyhow::bail!(
            "{}: no fresh scratch folder name in 100 tries",
            parent.display()
        )
    }

    /// A fresh PNG path.
    fn path(&self) -> PathBuf {
        let k = self.next.get();
        self.next.set(k + 1);
        self.dir.join(format!("figure{k}.png"))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The page being built: HTML of each section, and the number of embedded figures.
#[derive(Default)]
struct Page {
    body: String,
    figures: usize,
}

fn esc(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

impl Page {
    fn open(&mut self, id: &str, heading: &str) {
        let _ = write!(
            self.body,
            "<section id=\"{id}\">\n<h2>{}</h2>\n",
            esc(heading)
        );
    }

    fn close(&mut self) {
        self.body.push_str("</section>\n");
    }

    fn para(&mut self, text: &str) {
        let _ = writeln!(self.body, "<p>{}</p>", esc(text));
    }

    /// The sentence for a section without data; the word "not present" starts it.
    fn absent(&mut self, why: &str) {
        let _ = writeln!(
            self.body,
            "<p class=\"absent\">Not present: {}</p>",
            esc(why)
        );
    }

    /// A table; a header of empty names is left out (key–value tables).
    fn table(&mut self, header: &[&str], rows: &[Vec<String>]) {
        self.body.push_str("<table>\n");
        if header.iter().any(|h| !h.is_empty()) {
            self.body.push_str("<tr>");
            for h in header {
                let _ = write!(self.body, "<th>{}</th>", esc(h));
            }
            self.body.push_str("</tr>\n");
        }
        for r in rows {
            self.body.push_str("<tr>");
            for c in r {
                // Cells are escaped by the caller where they hold markup (links).
                let _ = write!(self.body, "<td>{c}</td>");
            }
            self.body.push_str("</tr>\n");
        }
        self.body.push_str("</table>\n");
    }

    /// Embed the PNG at `png` with a caption.
    fn figure(&mut self, png: &Path, caption: &str) -> Result<()> {
        let bytes = std::fs::read(png).with_context(|| format!("reading {}", png.display()))?;
        let _ = writeln!(
            self.body,
            "<figure><img src=\"data:image/png;base64,{}\" alt=\"{}\"><figcaption>{}\
             </figcaption></figure>",
            base64(&bytes),
            esc(caption),
            esc(caption)
        );
        self.figures += 1;
        Ok(())
    }

    fn sweep_section(&mut self, dir: &Path, manifest: &Manifest, axes: &[AxisValues], n: usize) {
        self.open("sweep", "Sweep");
        let mut rows = vec![
            vec!["sweep".into(), esc(&manifest.sweep)],
            vec!["scene".into(), esc(&manifest.scene)],
            vec!["description".into(), esc(&manifest.description)],
            vec!["campaign folder".into(), esc(&dir.display().to_string())],
            vec!["cases".into(), n.to_string()],
        ];
        let text: Vec<String> = manifest
            .fixed
            .iter()
            .map(|(k, v)| format!("{k} = {}", value_text(Some(v))))
            .collect();
        rows.push(vec!["fixed parameters".into(), esc(&text.join(", "))]);
        self.table(&["", ""], &rows);
        if axes.is_empty() {
            self.para("No parameter varies: a single case.");
        } else {
            let rows: Vec<Vec<String>> = axes
                .iter()
                .map(|(name, values)| {
                    vec![esc(name), values.len().to_string(), esc(&values.join(", "))]
                })
                .collect();
            self.table(&["axis", "values", ""], &rows);
        }
        self.close();
    }

    fn status_section(&mut self, states: &[(String, CaseState)], table: &DataFrame) {
        self.open("status", "Cases by status");
        let mut counts: BTreeMap<&'static str, usize> = BTreeMap::new();
        for (_, s) in states {
            *counts.entry(s.name()).or_default() += 1;
        }
        let order = [
            "done", "unstable", "failed", "running", "partial", "pending",
        ];
        let rows: Vec<Vec<String>> = order
            .iter()
            .filter_map(|s| {
                counts
                    .get(s)
                    .map(|n| vec![format!("<span class=\"st-{s}\">{s}</span>"), n.to_string()])
            })
            .collect();
        self.table(&["status", "cases"], &rows);
        self.para(&format!(
            "{} of {} cases have a summary row (the rows `ibsweep export` writes).",
            table.height(),
            states.len()
        ));
        self.close();
    }

    fn time_section(&mut self, manifest: &Manifest, table: &DataFrame) {
        self.open("time", "Wall and CPU time");
        let col = |name: &str| -> Vec<f64> {
            frame::f64_values(table, name)
                .unwrap_or_default()
                .into_iter()
                .filter(|v| v.is_finite())
                .collect()
        };
        let walls = col("wall_seconds");
        if walls.is_empty() {
            self.absent("no finished case has a wall_seconds column yet.");
            self.close();
            return;
        }
        let cpu: f64 = walls.iter().sum();
        let longest = walls.iter().copied().fold(0.0, f64::max);
        let mut rows = vec![
            vec![
                "CPU time (sum over cases; each case runs on one thread)".into(),
                format!("{cpu:.1} s"),
            ],
            vec!["longest case".into(), format!("{longest:.1} s")],
            vec![
                "mean per case".into(),
                format!("{:.1} s", cpu / walls.len() as f64),
            ],
        ];
        let finished = col("finished_unix");
        if let (Some(start), Some(end)) = (
            manifest.started_unix,
            finished.iter().copied().reduce(f64::max),
        ) && end > start
        {
            rows.push(vec![
                "wall time (manifest start to the last case's finish; the latest run, if resumed)"
                    .into(),
                format!("{:.1} s", end - start),
            ]);
        }
        let speed = col("cell_steps_per_second");
        if !speed.is_empty() {
            rows.push(vec![
                "mean throughput".into(),
                format!(
                    "{:.3e} cell-steps/s",
                    speed.iter().sum::<f64>() / speed.len() as f64
                ),
            ]);
        }
        self.table(&["", ""], &rows);
        self.close();
    }

    fn regime_section(
        &mut self,
        table: &DataFrame,
        axes: &[AxisValues],
        scratch: &Scratch,
    ) -> Result<()> {
        self.open("regime", "Regime maps");
        let classes: Vec<String> = frame::column_names(table)
            .into_iter()
            .filter(|c| c.ends_with("orbit_class"))
            .collect();
        let main = main_axes(axes);
        let numeric =
            |c: &str| frame::f64_values(table, c).is_ok_and(|v| v.iter().any(|x| x.is_finite()));
        let x = if numeric("VFF") {
            Some("VFF".to_string())
        } else {
            main.first().map(|a| a.0.clone())
        };
        if classes.is_empty() || x.is_none() {
            self.absent("the summary has no orbit-class column (or nothing to draw it over).");
            self.close();
            return Ok(());
        }
        let x = x.expect("checked");
        let by = if axes.iter().any(|a| a.0 == "L" && a.1.len() > 1) {
            Some("L".to_string())
        } else {
            main.iter().map(|a| a.0.clone()).find(|a| *a != x)
        };
        let scene = scene_of(table);
        for class in &classes {
            let png = scratch.path();
            let title = match &by {
                Some(b) => format!("{scene}: {class} over {x}, a row per {b}"),
                None => format!("{scene}: {class} over {x}"),
            };
            let spec = RegimeSpec {
                x: x.clone(),
                class: class.clone(),
                by: by.clone(),
                log_x: spans_decades(table, &x),
                log_y: false,
                title: Some(title.clone()),
            };
            regime_map(table, "summary", &spec, &png)?;
            self.figure(&png, &title)?;
        }
        self.close();
        Ok(())
    }

    fn heatmap_section(
        &mut self,
        table: &DataFrame,
        axes: &[AxisValues],
        scratch: &Scratch,
    ) -> Result<()> {
        self.open("heatmaps", "Key observables over the main axes");
        let main = main_axes(axes);
        let observables: Vec<String> = frame::column_names(table)
            .into_iter()
            .filter(|c| {
                let base = strip_body_prefix(c);
                KEY_OBSERVABLES.contains(&base)
            })
            .filter(|c| {
                let v = frame::f64_values(table, c).unwrap_or_default();
                let f: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
                f.len() >= 2 && f.iter().any(|x| *x != f[0])
            })
            .take(MAX_HEATMAPS)
            .collect();
        let numeric_axes: Vec<&AxisValues> = main
            .into_iter()
            .filter(|a| frame::f64_values(table, &a.0).is_ok())
            .collect();
        if observables.is_empty() || numeric_axes.is_empty() {
            self.absent(
                "no key observable varies across the cases, or the sweep has no numeric axis.",
            );
            self.close();
            return Ok(());
        }
        let scene = scene_of(table);
        for z in &observables {
            let png = scratch.path();
            if let [a, b] = numeric_axes[..] {
                let title = format!("{scene}: {z} over {} × {}", a.0, b.0);
                let spec = SurfaceSpec {
                    x: a.0.clone(),
                    y: b.0.clone(),
                    z: z.clone(),
                    log_x: spans_decades(table, &a.0),
                    log_y: spans_decades(table, &b.0),
                    title: Some(title.clone()),
                };
                surface(table, "summary", &spec, &png)?;
                self.figure(&png, &title)?;
            } else {
                let a = &numeric_axes[0].0;
                let title = format!("{scene}: {z} against {a}");
                let xs = frame::f64_values(table, a)?;
                let ys = frame::f64_values(table, z)?;
                let mut order: Vec<usize> = (0..xs.len()).collect();
                order.sort_by(|&i, &j| xs[i].total_cmp(&xs[j]));
                let s = Series::line_points(
                    z,
                    order.iter().map(|&i| xs[i]).collect(),
                    order.iter().map(|&i| ys[i]).collect(),
                );
                line_plot(
                    &png,
                    &title,
                    &quantity_label(a),
                    &quantity_label(z),
                    &[s],
                    spans_decades(table, a),
                    false,
                )?;
                self.figure(&png, &title)?;
            }
        }
        self.close();
        Ok(())
    }

    fn convergence_section(&mut self, dir: &Path, table: &DataFrame) -> Result<()> {
        self.open("convergence", "Convergence audit");
        // `run --audit` leaves its verdict in the summary's audit columns
        let verdict = crate::campaign::audit::verdict(table);
        if let Some(v) = &verdict {
            self.para(v);
        }
        let found = artefacts(
            dir,
            &["audit", "converge"],
            &["converge.md", "converge.parquet"],
        );
        if found.is_empty() {
            if verdict.is_none() {
                self.absent(&format!(
                    "no convergence audit in {} (`ibsweep run … --audit F` adds one; looked for \
                     audit/, converge/, converge.md, converge.parquet).",
                    dir.display()
                ));
            }
        } else {
            self.artefact_list(&found)?;
        }
        self.close();
        Ok(())
    }

    fn surrogate_section(&mut self, dir: &Path) -> Result<()> {
        self.open("surrogate", "Surrogate fit");
        let found = artefacts(dir, &["fit", "surrogate"], &[]);
        let found: Vec<PathBuf> = found
            .into_iter()
            .chain(files_in(dir).into_iter().filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().ends_with(".parity.png"))
            }))
            .collect();
        if found.is_empty() {
            self.absent(&format!(
                "no surrogate fit in {} (looked for fit/, surrogate/ and *.parity.png; \
                 `ibsweep fit --table {}/summary.parquet … --out {}/fit/model.json` makes one).",
                dir.display(),
                dir.display(),
                dir.display()
            ));
        } else {
            self.artefact_list(&found)?;
        }
        self.close();
        Ok(())
    }

    /// Embed PNGs, show small tables (Parquet/CSV) and Markdown/text files, list the rest.
    fn artefact_list(&mut self, files: &[PathBuf]) -> Result<()> {
        for f in files {
            let name = f.display().to_string();
            let ext = f.extension().and_then(|e| e.to_str()).unwrap_or("");
            match ext {
                "png" => self.figure(f, &name)?,
                "parquet" | "csv" => match read_table(f) {
                    Ok(t) => {
                        self.para(&format!("{name} ({} rows):", t.height()));
                        self.data_table(&t, 40);
                    }
                    Err(e) => self.para(&format!("{name}: unreadable ({e})")),
                },
                "md" | "txt" | "json" => {
                    let text = std::fs::read_to_string(f).unwrap_or_default();
                    let _ = writeln!(
                        self.body,
                        "<p>{}:</p><pre>{}</pre>",
                        esc(&name),
                        esc(&text.chars().take(8000).collect::<String>())
                    );
                }
                _ => self.para(&name),
            }
        }
        Ok(())
    }

    fn data_table(&mut self, t: &DataFrame, max_rows: usize) {
        let names = frame::column_names(t);
        let cols: Vec<&str> = names.iter().map(String::as_str).collect();
        let rows: Vec<Vec<String>> = (0..t.height().min(max_rows))
            .map(|i| {
                cols.iter()
                    .map(|c| esc(&cell_text(frame::value(t, c, i).unwrap_or(Value::Null))))
                    .collect()
            })
            .collect();
        self.table(&cols, &rows);
    }

    fn failures_section(&mut self, states: &[(String, CaseState)], table: &DataFrame) {
        self.open("failures", "Failures");
        let failure_of = |id: &str| -> Option<String> {
            let ids = label_column(table, "", "case_id").ok()?;
            let i = ids.iter().position(|c| c == id)?;
            match frame::value(table, "failure", i).ok()? {
                Value::Str(s) => Some(s),
                _ => None,
            }
        };
        let rows: Vec<Vec<String>> = states
            .iter()
            .filter_map(|(id, s)| match s {
                CaseState::Unstable => Some(vec![
                    esc(id),
                    "unstable".into(),
                    esc(&failure_of(id).unwrap_or_else(|| "(no reason recorded)".into())),
                ]),
                CaseState::Failed(reason) => Some(vec![esc(id), "failed".into(), esc(reason)]),
                _ => None,
            })
            .collect();
        if rows.is_empty() {
            self.absent("no case failed or went unstable.");
        } else {
            self.table(&["case", "status", "reason"], &rows);
        }
        self.close();
    }

    fn cases_section(
        &mut self,
        dir: &Path,
        link_base: &Path,
        manifest: &Manifest,
        axes: &[AxisValues],
        states: &[(String, CaseState)],
    ) {
        self.open("cases", "Cases and their figures");
        let varying: BTreeMap<&str, &BTreeMap<String, crate::scene::Value>> = manifest
            .cases
            .iter()
            .map(|c| (c.case_id.as_str(), &c.varying))
            .collect();
        let mut header: Vec<&str> = vec!["case"];
        header.extend(axes.iter().map(|a| a.0.as_str()));
        header.extend(["status", "figures and data"]);
        let rows: Vec<Vec<String>> = states
            .iter()
            .map(|(id, s)| {
                let case = store::case_dir(dir, id);
                let mut row = vec![esc(id)];
                for (a, _) in axes {
                    row.push(esc(&value_text(
                        varying.get(id.as_str()).and_then(|v| v.get(a)),
                    )));
                }
                row.push(format!("<span class=\"st-{0}\">{0}</span>", s.name()));
                let links: Vec<String> = folder::linked_files(&case)
                    .into_iter()
                    .map(|(f, p)| {
                        format!(
                            "<a href=\"{}\">{}</a>",
                            esc(&relative(link_base, &p)),
                            esc(f)
                        )
                    })
                    .collect();
                row.push(if links.is_empty() {
                    "(none yet)".into()
                } else {
                    links.join(" · ")
                });
                row
            })
            .collect();
        self.table(&header, &rows);
        self.close();
    }

    fn finish(&self, name: &str, manifest: &Manifest) -> String {
        let mut html = String::new();
        let _ = write!(
            html,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <title>ibsweep report: {}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
             <h1>Campaign report: {}</h1>\n<nav>",
            esc(name),
            esc(name)
        );
        for id in SECTIONS {
            let _ = write!(html, "<a href=\"#{id}\">{id}</a> ");
        }
        html.push_str("</nav>\n");
        html.push_str(&self.body);
        let _ = write!(
            html,
            "<footer>ibsweep {} · campaign commit {} · host {} · report made at unix time \
             {:.0}</footer>\n\
             </body>\n</html>\n",
            env!("CARGO_PKG_VERSION"),
            esc(manifest.git_commit.as_deref().unwrap_or("?")),
            esc(manifest.host.as_deref().unwrap_or("?")),
            crate::provenance::unix_now()
        );
        html
    }
}

const STYLE: &str = "body{font-family:'DejaVu Sans',sans-serif;max-width:1300px;margin:2em auto;\
padding:0 1em;color:#222}h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;margin-top:2em}\
nav a{margin-right:.8em}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;\
padding:.25em .6em;text-align:left;vertical-align:top}th{background:#f2f2f2}figure{margin:1em 0}\
img{max-width:min(100%,1000px);height:auto;border:1px solid #eee}\
figcaption{color:#555;font-size:.9em}.absent{color:#8a5a00;font-style:italic}\
.st-done{color:#007a55}.st-unstable{color:#b06e00}\
.st-failed{color:#c04000}footer{margin-top:3em;color:#777;font-size:.85em}";

fn cell_text(v: Value) -> String {
    match v {
        Value::Str(s) => s,
        Value::Bool(b) => b.to_string(),
        Value::I64(i) => i.to_string(),
        Value::F64(f) if f.is_nan() => String::new(),
        Value::F64(f) => format!("{f:.6}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string(),
        Value::Null | Value::NullOf(_) => String::new(),
    }
}

/// `f1_tumbling_half_turns` → `tumbling_half_turns`.
fn strip_body_prefix(c: &str) -> &str {
    match c.split_once('_') {
        Some((p, rest))
            if p.len() > 1 && p.starts_with('f') && p[1..].chars().all(|d| d.is_ascii_digit()) =>
        {
            rest
        }
        _ => c,
    }
}

fn scene_of(table: &DataFrame) -> String {
    label_column(table, "", "scene")
        .ok()
        .and_then(|v| v.into_iter().next())
        .unwrap_or_else(|| "campaign".into())
}

/// Regular files directly in `dir`, sorted.
fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v
}

/// Files of the sub-folders `folders` of `dir` and the files `names` in `dir`, if present.
fn artefacts(dir: &Path, folders: &[&str], names: &[&str]) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = folders
        .iter()
        .flat_map(|f| files_in(&dir.join(f)))
        .collect();
    found.extend(names.iter().map(|n| dir.join(n)).filter(|p| p.is_file()));
    found
}

/// `to` relative to folder `from` (both made absolute first), with `/` separators.
fn relative(from: &Path, to: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (from, to) = (abs(from), abs(to));
    let a: Vec<_> = from.components().collect();
    let b: Vec<_> = to.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return to.display().to_string();
    }
    let mut parts: Vec<String> = vec!["..".into(); a.len() - common];
    parts.extend(
        b[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().to_string()),
    );
    parts.join("/")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scratch folder is private (0700), fresh each time, and never an existing folder
    /// or a symlink planted under one of its names.
    #[test]
    fn scratch_folder_is_private_and_created_exclusively() {
        use std::os::unix::fs::PermissionsExt;
        let parent = std::env::temp_dir().join(format!("ibsweep-scratch-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&parent);
        std::fs::create_dir_all(&parent).unwrap();
        let a = Scratch::new_in(&parent).unwrap();
        let b = Scratch::new_in(&parent).unwrap();
        assert_ne!(a.dir, b.dir);
        for s in [&a, &b] {
            let meta = std::fs::symlink_metadata(&s.dir).unwrap();
            assert!(meta.is_dir() && !meta.file_type().is_symlink());
            assert_eq!(
                meta.permissions().mode() & 0o777,
                0o700,
                "{}",
                s.dir.display()
            );
        }
        drop((a, b));
        let _ = std::fs::remove_dir_all(&parent);
    }

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded, "{plain}");
        }
    }

    #[test]
    fn relative_links_climb_out_of_the_page_folder() {
        assert_eq!(
            relative(
                Path::new("/a/results"),
                Path::new("/a/runs/q/cases/x/evolution.png")
            ),
            "../runs/q/cases/x/evolution.png"
        );
        assert_eq!(relative(Path::new("/a"), Path::new("/a/b.png")), "b.png");
    }
}
