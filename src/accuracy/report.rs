//! The `ibsweep accuracy` study as library code: the settings grid, the cached reference
//! run, and the three outputs (`accuracy.parquet`, the log–log chart `accuracy.png` with its
//! Pareto front, and the Markdown summary `accuracy.md` with the cheapest setting meeting
//! the target and the time-to-accuracy ratio against the thesis's setting). The CLI only
//! parses arguments into a [`Study`] and prints.

use super::{RunResult, Setting, pareto_front, run_all, shape_error};
use crate::output::write_parquet;
use crate::plot::{Series, line_plot};
use crate::scene::Params;
use anyhow::{Context, bail};
use polars::prelude::DataFrame;
use std::path::{Path, PathBuf};

/// `NXxNY` as two counts.
pub fn parse_grid(text: &str) -> anyhow::Result<(usize, usize)> {
    let (a, b) = text
        .split_once('x')
        .with_context(|| format!("grid `{text}`: expected NXxNY, e.g. 256x64"))?;
    Ok((
        a.parse()
            .with_context(|| format!("grid `{text}`: `{a}` is not a count"))?,
        b.parse()
            .with_context(|| format!("grid `{text}`: `{b}` is not a count"))?,
    ))
}

/// A setting written `NXxNY:dt:scheme[:noadv][:nF]`.
pub fn parse_setting(text: &str) -> anyhow::Result<Setting> {
    let parts: Vec<&str> = text.split(':').collect();
    let usage = || {
        format!(
            "setting `{text}`: expected NXxNY:dt:scheme[:noadv][:nF], e.g. \
                256x64:1e-4:implicit:n0.5"
        )
    };
    if parts.len() < 3 {
        bail!(usage());
    }
    let (nx, ny) = parse_grid(parts[0])?;
    let dt: f64 = parts[1]
        .parse()
        .with_context(|| format!("setting `{text}`: dt `{}` is not a number", parts[1]))?;
    parts[2]
        .parse::<crate::stepper::Scheme>()
        .with_context(|| format!("setting `{text}`"))?;
    let mut s = Setting::new(nx, ny, dt, parts[2]);
    for extra in &parts[3..] {
        if *extra == "noadv" {
            s.advection = false;
        } else if let Some(f) = extra.strip_prefix('n').and_then(|f| f.parse::<f64>().ok()) {
            s.n_factor = f;
        } else {
            bail!(usage());
        }
    }
    Ok(s)
}

/// The cross product of a study, before the single extra settings.
#[derive(Clone, Debug, Default)]
pub struct Grid {
    pub grids: Vec<(usize, usize)>,
    pub dt: Vec<f64>,
    pub schemes: Vec<String>,
    pub n_factors: Vec<f64>,
    /// Also every setting without the advection term.
    pub also_no_advection: bool,
}

impl Grid {
    /// Every setting of the cross product, in grid × dt × scheme × N-factor × advection order.
    pub fn settings(&self) -> anyhow::Result<Vec<Setting>> {
        let mut out = Vec::new();
        for &(nx, ny) in &self.grids {
            for &dt in &self.dt {
                for s in &self.schemes {
                    s.parse::<crate::stepper::Scheme>()?;
                    for &nf in &self.n_factors {
                        for adv in [true, false] {
                            if adv || self.also_no_advection {
                                let mut st = Setting::new(nx, ny, dt, s);
                                st.advection = adv;
                                st.n_factor = nf;
                                out.push(st);
                            }
                        }
                    }
                }
            }
        }
        Ok(out)
    }
}

/// One accuracy study: a scene, its settings, the reference and what to compare with.
#[derive(Clone, Debug)]
pub struct Study {
    pub scene: String,
    /// `--set` overrides applied to the scene's defaults for every run (also the cache key).
    pub sets: Vec<String>,
    pub grid: Grid,
    pub extra: Vec<Setting>,
    pub reference: Setting,
    pub thesis: Setting,
    /// Largest accepted shape error; `None`: the scene's own ([`super::scene_target`]).
    pub target: Option<f64>,
    pub match_factor: f64,
    pub t_end: f64,
    pub samples: usize,
    pub jobs: usize,
    pub out: PathBuf,
}

/// A finished study: every run (the reference first) and its error and cost.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub scene: String,
    pub reference: Setting,
    pub thesis: Setting,
    pub target: f64,
    pub match_factor: f64,
    pub t_end: f64,
    pub samples: usize,
    pub results: Vec<RunResult>,
    /// Shape error of each run against the reference (NaN for the reference itself).
    pub errors: Vec<f64>,
    pub cpu: Vec<f64>,
    /// Indices of the Pareto front of (cpu, error).
    pub front: Vec<usize>,
}

impl Study {
    /// The settings to run, the reference first; the thesis's setting is added if missing.
    pub fn settings(&self) -> anyhow::Result<Vec<Setting>> {
        let mut settings = self.grid.settings()?;
        settings.extend(self.extra.iter().cloned());
        if !settings.contains(&self.thesis) {
            settings.push(self.thesis.clone());
        }
        settings.retain(|s| s != &self.reference);
        settings.insert(0, self.reference.clone());
        Ok(settings)
    }

    /// The times the shapes are compared at: `samples` equal intervals up to `t_end`.
    pub fn sample_times(&self) -> anyhow::Result<Vec<f64>> {
        if self.samples == 0 || self.t_end.is_nan() || self.t_end <= 0.0 {
            bail!("--t-end must be positive and --samples at least 1");
        }
        Ok((1..=self.samples)
            .map(|i| self.t_end * i as f64 / self.samples as f64)
            .collect())
    }

    fn cache_key(&self) -> serde_json::Value {
        serde_json::json!({
            "scene": self.scene, "reference": self.reference.label(), "t_end": self.t_end,
            "samples": self.samples, "sets": self.sets,
            "result_version": crate::campaign::id::RESULT_VERSION,
        })
    }

    fn cache_path(&self) -> PathBuf {
        self.out.join("reference.json")
    }

    /// The reference run stored by an earlier study with the same key, if any.
    fn cached_reference(&self) -> Option<RunResult> {
        std::fs::read(self.cache_path())
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .filter(|v| v["key"] == self.cache_key())
            .and_then(|v| serde_json::from_value(v["result"].clone()).ok())
    }

    fn store_reference(&self, r: &RunResult) -> anyhow::Result<()> {
        let path = self.cache_path();
        let doc = serde_json::json!({"key": self.cache_key(), "result": r});
        crate::output::atomic_write(&path, |w| {
            serde_json::to_writer(w, &doc).map_err(|e| crate::output::OutputError::Io {
                path: path.clone(),
                error: e.into(),
            })
        })?;
        Ok(())
    }

    /// Run the study. `start(runs, reused_reference)` is called once before the runs,
    /// `done` after each run (from the worker threads).
    pub fn run(
        &self,
        start: impl FnOnce(usize, bool),
        done: impl Fn(&RunResult) + Sync,
    ) -> anyhow::Result<Outcome> {
        let def = crate::scene::scene(&self.scene)?;
        let mut base: Params = def.defaults.clone();
        base.apply_text(&self.sets)?;
        let lx = base.f64("Lx").unwrap_or(f64::INFINITY);
        let mut settings = self.settings()?;
        let samples = self.sample_times()?;
        std::fs::create_dir_all(&self.out)
            .with_context(|| format!("creating {}", self.out.display()))?;
        // The reference is the costliest run: reuse it when the same one was run before here.
        let cached = self.cached_reference();
        if cached.is_some() {
            settings.remove(0);
        }
        start(settings.len(), cached.is_some());
        let mut results = run_all(&base, &self.scene, &settings, &samples, self.jobs, done);
        match cached {
            Some(r) => results.insert(0, r),
            None if results[0].ok() => self.store_reference(&results[0])?,
            None => {}
        }
        let refr = &results[0];
        if !refr.ok() {
            bail!(
                "the reference {} failed: {}",
                self.reference.label(),
                refr.status
            );
        }
        let errors: Vec<f64> = results
            .iter()
            .enumerate()
            .map(|(i, r)| {
                if i == 0 {
                    f64::NAN
                } else {
                    shape_error(r, refr, lx)
                }
            })
            .collect();
        let cpu: Vec<f64> = results.iter().map(|r| r.cpu_seconds).collect();
        let front = pareto_front(&cpu, &errors);
        Ok(Outcome {
            scene: self.scene.clone(),
            reference: self.reference.clone(),
            thesis: self.thesis.clone(),
            target: self
                .target
                .unwrap_or_else(|| super::scene_target(&self.scene)),
            match_factor: self.match_factor,
            t_end: self.t_end,
            samples: self.samples,
            results,
            errors,
            cpu,
            front,
        })
    }
}

impl Outcome {
    /// One row per run: the setting, its status, cost and errors, front and reference flags.
    pub fn table(&self) -> anyhow::Result<DataFrame> {
        let rs = &self.results;
        let col = |f: &dyn Fn(&RunResult) -> f64| -> Vec<f64> { rs.iter().map(f).collect() };
        let labels: Vec<String> = rs.iter().map(|r| r.setting.label()).collect();
        let schemes: Vec<&str> = rs.iter().map(|r| r.setting.scheme.as_str()).collect();
        let advection: Vec<bool> = rs.iter().map(|r| r.setting.advection).collect();
        let status: Vec<&str> = rs.iter().map(|r| r.status.as_str()).collect();
        let pareto: Vec<bool> = (0..rs.len()).map(|i| self.front.contains(&i)).collect();
        let reference: Vec<bool> = (0..rs.len()).map(|i| i == 0).collect();
        Ok(polars::df!(
            "setting" => labels,
            "nx" => col(&|r| r.setting.nx as f64),
            "ny" => col(&|r| r.setting.ny as f64),
            "N" => col(&|r| r.n_points as f64),
            "dt" => col(&|r| r.setting.dt),
            "scheme" => schemes,
            "advection" => advection,
            "status" => status,
            "cpu_seconds" => &self.cpu,
            "steps" => col(&|r| r.steps as f64),
            "shape_error" => &self.errors,
            "max_length_error" => col(&|r| r.max_length_error),
            "gmres_iterations_mean" => col(&|r| r.mean_gmres_iterations),
            "pareto" => pareto,
            "reference" => reference,
        )?)
    }

    /// Index of the thesis's setting among the runs.
    fn thesis_index(&self) -> Option<usize> {
        self.results.iter().position(|r| r.setting == self.thesis)
    }

    /// Chart: one series per scheme (+ no-advection, N factor) in the scheme's fixed colour,
    /// each point labelled with its grid, scheme and dt; the front as a line; the thesis's
    /// setting as a black-edged star; the scene's target as a grey line.
    pub fn chart(&self, png: &Path) -> anyhow::Result<()> {
        let (rs, cpu, errors) = (&self.results, &self.cpu, &self.errors);
        let mut kinds: Vec<String> = rs.iter().skip(1).map(series_name).collect();
        kinds.sort();
        kinds.dedup();
        let mut series = Vec::new();
        for name in &kinds {
            let idx: Vec<usize> = (1..rs.len())
                .filter(|&i| &series_name(&rs[i]) == name)
                .collect();
            let scheme = name.split(',').next().unwrap_or(name);
            let mut s = Series::points(
                name,
                idx.iter().map(|&i| cpu[i]).collect(),
                idx.iter().map(|&i| errors[i]).collect(),
            )
            .with_labels(idx.iter().map(|&i| point_label(&rs[i])).collect());
            if let Some(c) = crate::plot::category_color(crate::plot::CategoryKind::Scheme, scheme)
            {
                s = s.with_color((c.0, c.1, c.2));
            }
            series.push(s);
        }
        let mut fr = self.front.clone();
        fr.sort_by(|&a, &b| cpu[a].total_cmp(&cpu[b]));
        series.push(
            Series::line(
                "Pareto front",
                fr.iter().map(|&i| cpu[i]).collect(),
                fr.iter().map(|&i| errors[i]).collect(),
            )
            .with_color((0, 0, 0)),
        );
        if let Some(i) = self.thesis_index() {
            series.push(
                Series::points(
                    &format!("thesis setting ({})", self.thesis.label()),
                    vec![cpu[i]],
                    vec![errors[i]],
                )
                .with_color((255, 255, 255))
                .with_marker(crate::plot::Marker::Star, 9),
            );
        }
        let cheapest_cpu = cpu
            .iter()
            .copied()
            .filter(|c| *c > 0.0)
            .fold(f64::INFINITY, f64::min);
        let dearest_cpu = cpu.iter().copied().fold(0.0, f64::max);
        series.push(
            Series::line(
                &format!("target of {}: {}", self.scene, self.target),
                vec![cheapest_cpu, dearest_cpu],
                vec![self.target, self.target],
            )
            .with_color((120, 120, 120)),
        );
        line_plot(
            png,
            &format!(
                "{} — shape error vs CPU time (reference {})",
                self.scene,
                self.reference.label()
            ),
            "CPU time (s)",
            "shape error / L (dimensionless)",
            &series,
            true,
            true,
        )?;
        Ok(())
    }

    /// The cheapest run (not the reference) whose error is at most `bound`.
    pub fn cheapest(&self, bound: f64) -> Option<usize> {
        (1..self.results.len())
            .filter(|&i| self.errors[i].is_finite() && self.errors[i] <= bound)
            .min_by(|&a, &b| self.cpu[a].total_cmp(&self.cpu[b]))
    }

    /// The Markdown summary: a table by cost, the cheapest setting meeting the target, and
    /// the time to the thesis setting's accuracy.
    pub fn markdown(&self) -> String {
        let (rs, cpu, errors) = (&self.results, &self.cpu, &self.errors);
        let mut md = format!(
            "# Accuracy against cost: {}\n\nReference: {} to t = {} ({:.1} CPU s). Shape error = \
             largest distance between matching arc-length points over {} samples, over L.\n\n\
             | setting | N | status | CPU s | shape error | max ε | GMRES its | Pareto |\n\
             |---|---|---|---|---|---|---|---|\n",
            self.scene,
            self.reference.label(),
            self.t_end,
            rs[0].cpu_seconds,
            self.samples
        );
        let mut order: Vec<usize> = (1..rs.len()).collect();
        order.sort_by(|&a, &b| cpu[a].total_cmp(&cpu[b]));
        for &i in &order {
            let r = &rs[i];
            md.push_str(&format!(
                "| {} | {} | {} | {:.2} | {:.2e} | {:.2e} | {:.1} | {} |\n",
                r.setting.label(),
                r.n_points,
                r.status.split(':').next().unwrap_or(""),
                cpu[i],
                errors[i],
                r.max_length_error,
                r.mean_gmres_iterations,
                if self.front.contains(&i) { "●" } else { "" }
            ));
        }
        md.push('\n');
        match self.cheapest(self.target) {
            Some(i) => md.push_str(&format!(
                "Cheapest setting meeting the target {}: **{}**, error {:.2e}, {:.2} CPU s.\n",
                self.target,
                rs[i].setting.label(),
                errors[i],
                cpu[i]
            )),
            None => md.push_str(&format!("No setting met the target {}.\n", self.target)),
        }
        if let Some(ti) = self.thesis_index() {
            md.push_str(&self.thesis_lines(ti));
        }
        md
    }

    fn thesis_lines(&self, ti: usize) -> String {
        let r = &self.results[ti];
        if !r.ok() {
            return format!(
                "Thesis setting {}: {} — it has no accuracy to match.\n",
                r.setting.label(),
                r.status
            );
        }
        let mut md = format!(
            "Thesis setting {}: error {:.2e}, {:.2} CPU s.\n",
            r.setting.label(),
            self.errors[ti],
            self.cpu[ti]
        );
        if let Some(i) = self.cheapest(self.errors[ti] * self.match_factor) {
            md.push_str(&format!(
                "Time to the thesis's accuracy (error ≤ {}× the thesis setting's): {} in \
                 {:.2} CPU s, **{:.1}×** faster.\n",
                self.match_factor,
                self.results[i].setting.label(),
                self.cpu[i],
                self.cpu[ti] / self.cpu[i]
            ));
        }
        md
    }

    /// Write `accuracy.parquet`, `accuracy.png` and `accuracy.md` into `out`; returns the
    /// Markdown.
    pub fn write(&self, out: &Path) -> anyhow::Result<String> {
        write_parquet(&self.table()?, &out.join("accuracy.parquet"))?;
        self.chart(&out.join("accuracy.png"))?;
        let md = self.markdown();
        let path = out.join("accuracy.md");
        crate::output::atomic_write_bytes(&path, md.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        Ok(md)
    }
}

/// The chart series a run belongs to: its scheme, and its departures from the defaults.
fn series_name(r: &RunResult) -> String {
    let mut name = r.setting.scheme.clone();
    if !r.setting.advection {
        name.push_str(", no advection");
    }
    if r.setting.n_factor != 1.0 {
        name.push_str(&format!(", N×{}", r.setting.n_factor));
    }
    name
}

fn point_label(r: &RunResult) -> String {
    let s = &r.setting;
    let scheme = match s.scheme.as_str() {
        "explicit" => "expl",
        "implicit" => "BE",
        "implicit_cn" => "CN",
        other => other,
    };
    format!("{}×{} {scheme} dt {:.0e}", s.nx, s.ny, s.dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_parse_and_bad_ones_name_the_fault() {
        let s = parse_setting("256x64:1e-4:implicit").unwrap();
        assert_eq!((s.nx, s.ny, s.dt, s.advection), (256, 64, 1e-4, true));
        assert!(
            !parse_setting("256x64:1e-4:implicit:noadv")
                .unwrap()
                .advection
        );
        let e = parse_setting("256x64:1e-4:magic").unwrap_err();
        assert!(format!("{e:#}").contains("magic"), "{e:#}");
        let e = parse_setting("256:1e-4:implicit").unwrap_err();
        assert!(format!("{e:#}").contains("NXxNY"), "{e:#}");
        assert_eq!(
            parse_setting("512x128:1e-3:implicit:n0.5")
                .unwrap()
                .n_factor,
            0.5
        );
        assert!(parse_setting("512x128:1e-3:implicit:bogus").is_err());
    }

    /// The reference comes first and is not repeated; the thesis's setting is added once.
    #[test]
    fn the_settings_list_puts_the_reference_first_and_adds_the_thesis_once() {
        let study = Study {
            scene: "tethered_filament".into(),
            sets: vec![],
            grid: Grid {
                grids: vec![(64, 16), (128, 32)],
                dt: vec![1e-3],
                schemes: vec!["implicit".into()],
                n_factors: vec![1.0],
                also_no_advection: true,
            },
            extra: vec![],
            reference: Setting::new(128, 32, 1e-3, "implicit"),
            thesis: Setting::new(256, 64, 1e-5, "explicit"),
            target: None,
            match_factor: 1.1,
            t_end: 0.1,
            samples: 2,
            jobs: 1,
            out: PathBuf::new(),
        };
        let s = study.settings().unwrap();
        assert_eq!(s[0], study.reference);
        // 2 grids × (with, without advection) = 4, minus the reference, plus the thesis
        assert_eq!(s.len(), 1 + 3 + 1);
        assert_eq!(s.iter().filter(|x| **x == study.reference).count(), 1);
        assert_eq!(s.iter().filter(|x| **x == study.thesis).count(), 1);
        assert_eq!(s.iter().filter(|x| !x.advection).count(), 2);
    }
}
