//! Error budgets (SPEC §11, issue 33): `ibsweep converge --refine KEY=v1,v2,v3` refines one
//! numerical knob (N, spacing_filter, dt, contact_range, …) of a campaign subset with every
//! other parameter held at the case's own value, and the budget compares, per observable, the
//! change each knob's finest refinement makes (the grid ladder's as knob `h`), naming the
//! dominant one. The runs go through the campaign runner in one folder per setting
//! (`<out>/<KEY>=<v>`), so they resume and are cached like any campaign; a case that another
//! folder of the same converge run already finished (the same case id) is copied, not rerun.

use super::converge::{
    LadderRun, LevelTag, Measured, Tolerance, grouped_by_observable, is_categorical, measure_level,
    tolerance,
};
use super::sweep::{ExplicitCase, Sweep};
use crate::case::CaseSpec;
use crate::error::ConfigError;
use crate::scene::{Value, key};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Keys `--refine` does not take: the grid belongs to `--ladder`.
const NOT_REFINED: &[&str] = &[key::NX, key::NY];

/// One refined knob: a parameter and its values, coarse to fine as given.
#[derive(Clone, Debug, PartialEq)]
pub struct Knob {
    pub key: String,
    pub values: Vec<Value>,
}

impl Knob {
    /// `KEY=v` of level `i`, also its folder name.
    pub fn setting(&self, i: usize) -> String {
        format!("{}={}", self.key, self.values[i])
    }

    /// The resolution variable of level `i` that the observed order uses: the point spacing
    /// 1/(N − 1) for N, the value itself for other numbers, the index otherwise.
    pub fn step(&self, i: usize) -> f64 {
        match (&self.values[i], self.key.as_str()) {
            (Value::Int(n), "N") if *n > 1 => 1.0 / (*n - 1) as f64,
            (Value::Int(n), _) => *n as f64,
            (Value::Float(x), _) => *x,
            _ => i as f64,
        }
    }
}

/// `KEY=v1,v2,…` → the knob; `KEY` must be a parameter of the sweep's scene that is not one
/// of its axes (the subset spans those) nor the grid, with at least two distinct values.
pub fn parse_refine(text: &str, sweep: &Sweep) -> Result<Knob, ConfigError> {
    let bad = |why: String| ConfigError::invalid("--refine", format!("`{text}`: {why}"));
    let (key, list) = text
        .split_once('=')
        .ok_or_else(|| bad("is not KEY=v1,v2,… (e.g. N=26,39,52)".into()))?;
    let key = key.trim();
    if NOT_REFINED.contains(&key) {
        return Err(bad(format!("{key} belongs to --ladder")));
    }
    if sweep.varying().iter().any(|k| k == key) {
        return Err(bad(format!("{key} is an axis of the sweep")));
    }
    let defaults = crate::scene::scene(&sweep.scene)?.defaults;
    let default = defaults
        .get(key)
        .ok_or_else(|| bad(format!("`{key}` is not a parameter of {}", sweep.scene)))?;
    if key == "point_spacing" {
        let mut base = defaults.clone();
        base.apply_values(&sweep.fixed)?;
        if base.usize("N").is_ok_and(|n| n > 0) {
            return Err(bad(
                "point_spacing sets N only where N = 0; add --set N=0 (the spacing rule)".into(),
            ));
        }
    }
    let mut values: Vec<Value> = Vec::new();
    for part in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let v = Value::parse_like(key, part, default)?;
        if values.contains(&v) {
            return Err(bad(format!("{part} is listed twice")));
        }
        values.push(v);
    }
    if values.len() < 2 {
        return Err(bad("a refinement needs at least two values".into()));
    }
    Ok(Knob {
        key: key.to_string(),
        values,
    })
}

/// The campaign of `cases` with the knob at its level `i`, everything else as in the case.
pub fn knob_sweep(sweep: &Sweep, cases: &[&CaseSpec], knob: &Knob, i: usize) -> Sweep {
    let varying = sweep.varying();
    let explicit = cases
        .iter()
        .map(|c| {
            let mut values: BTreeMap<String, Value> = varying
                .iter()
                .filter_map(|k| c.params.get(k).map(|v| (k.clone(), v.clone())))
                .collect();
            values.insert(knob.key.clone(), knob.values[i].clone());
            ExplicitCase { values, round: 0 }
        })
        .collect();
    Sweep {
        name: format!("{}@{}", sweep.name, knob.setting(i)),
        description: format!("{} (at {})", sweep.description, knob.setting(i)),
        scene: sweep.scene.clone(),
        fixed: sweep.fixed.clone(),
        axes: vec![],
        cases: explicit,
    }
}

/// Copies into `dir` every case of `ids` that a sibling folder of `out` (another level of
/// the same converge run) already finished, so a setting shared by two knobs runs once.
pub fn seed_from_siblings(out: &Path, dir: &Path, ids: &[String]) -> anyhow::Result<usize> {
    let mut copied = 0;
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(0);
    };
    let siblings: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir() && p != dir)
        .collect();
    for id in ids {
        let target = super::store::case_dir(dir, id);
        if target.exists() {
            continue;
        }
        let done = siblings
            .iter()
            .map(|s| super::store::case_dir(s, id))
            .find(|d| {
                matches!(super::store::case_state(d), super::store::CaseState::Done)
                    && !super::store::made_by_other_code(d)
            });
        if let Some(src) = done {
            copy_dir(&src, &target)?;
            copied += 1;
        }
    }
    Ok(copied)
}

/// Recursive copy without checkpoints and the lock (a finished case needs neither).
fn copy_dir(src: &Path, dst: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dst)?;
    for e in std::fs::read_dir(src)?.flatten() {
        let name = e.file_name();
        if name == "checkpoints" || name == "lock" {
            continue;
        }
        let (from, to) = (e.path(), dst.join(&name));
        if from.is_dir() {
            copy_dir(&from, &to)?;
        } else {
            std::fs::copy(&from, &to)?;
        }
    }
    Ok(())
}

/// Runs `cases` at every value of `knob` (folders `out/KEY=v`) and measures them.
pub fn run_knob(
    sweep: &Sweep,
    cases: &[(CaseSpec, String)],
    knob: &Knob,
    out: &Path,
    cfg: &super::runner::RunConfig,
    stop: &std::sync::atomic::AtomicBool,
) -> anyhow::Result<LadderRun> {
    let specs: Vec<&CaseSpec> = cases.iter().map(|(c, _)| c).collect();
    let (mut reports, mut measured, mut seconds) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..knob.values.len() {
        let ks = knob_sweep(sweep, &specs, knob, i);
        let dir = out.join(knob.setting(i));
        let expanded = ks.expand()?;
        let ids: Vec<String> = expanded.iter().map(CaseSpec::id).collect();
        let copied = seed_from_siblings(out, &dir, &ids)?;
        if copied > 0 {
            eprintln!(
                "{}: {copied} case(s) already run at another level",
                knob.setting(i)
            );
        }
        let report = super::runner::run_campaign(&ks, &dir, cfg, stop)?;
        let interrupted = report.interrupted;
        reports.push(report);
        if interrupted {
            break;
        }
        let at = LevelTag {
            knob: &knob.key,
            setting: knob.setting(i),
            level: i,
            step: Some(knob.step(i)),
        };
        let (m, wall) = measure_level(&dir, cases, &expanded, &at)?;
        measured.extend(m);
        seconds.push(wall.iter().sum::<f64>() / wall.len().max(1) as f64);
    }
    Ok(LadderRun {
        measured,
        seconds,
        reports,
    })
}

/// One observable's change at one knob's finest refinement, worst over the cases measured
/// at both of its two finest levels.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub observable: String,
    pub knob: String,
    /// `N=39 → N=52`.
    pub step: String,
    /// |Δ| (no tolerance or an absolute one), |Δ|/|finer| (relative tolerance), or the
    /// fraction of cases whose class changed (classes).
    pub change: f64,
    pub cases: usize,
    /// Whether the change is within the observable's tolerance (None: it has none).
    pub meets: Option<bool>,
}

/// The budget: an entry per observable and knob (knobs in the order of `knobs`).
pub fn budget(m: &[Measured], knobs: &[String]) -> Vec<Entry> {
    let mut out = Vec::new();
    for (obs, rows) in grouped_by_observable(m) {
        let tol = tolerance(&obs);
        for knob in knobs {
            let mine: Vec<&Measured> = rows.iter().copied().filter(|r| &r.knob == knob).collect();
            let Some(top) = mine.iter().map(|r| r.level).max() else {
                continue;
            };
            if top == 0 {
                continue;
            }
            let at = |l: usize| -> Vec<&Measured> {
                mine.iter().copied().filter(|r| r.level == l).collect()
            };
            let (fine, coarse) = (at(top), at(top - 1));
            let pairs: Vec<(&Measured, &Measured)> = coarse
                .iter()
                .filter_map(|c| {
                    fine.iter()
                        .find(|f| f.case_id == c.case_id)
                        .map(|f| (*c, *f))
                })
                .filter(|(c, f)| {
                    if is_categorical(&obs) {
                        !c.class.is_empty() && !f.class.is_empty()
                    } else {
                        c.value.is_finite() && f.value.is_finite()
                    }
                })
                .collect();
            if pairs.is_empty() {
                continue;
            }
            let change = if is_categorical(&obs) {
                pairs.iter().filter(|(c, f)| c.class != f.class).count() as f64 / pairs.len() as f64
            } else {
                let relative = matches!(tol, Some(Tolerance::Relative(_)));
                pairs
                    .iter()
                    .map(|(c, f)| {
                        let d = (f.value - c.value).abs();
                        if relative && d > 0.0 {
                            d / f.value.abs()
                        } else {
                            d
                        }
                    })
                    .fold(0.0, f64::max)
            };
            let meets = tol.map(|t| match t {
                Tolerance::Absolute(a) => change <= a,
                Tolerance::Relative(r) => change <= r,
                Tolerance::Agreement(a) => 1.0 - change >= a,
            });
            out.push(Entry {
                observable: obs.clone(),
                knob: knob.clone(),
                step: format!("{} → {}", coarse[0].setting, fine[0].setting),
                change,
                cases: pairs.len(),
                meets,
            });
        }
    }
    out
}

/// The knob of the largest change of `observable` (ties: the first), if any was measured.
pub fn dominant<'a>(entries: &'a [Entry], observable: &str) -> Option<&'a Entry> {
    entries
        .iter()
        .filter(|e| e.observable == observable)
        .fold(None, |best: Option<&Entry>, e| match best {
            Some(b) if b.change >= e.change => Some(b),
            _ => Some(e),
        })
}

fn cell(e: &Entry) -> String {
    let relative = matches!(tolerance(&e.observable), Some(Tolerance::Relative(_)));
    let v = if is_categorical(&e.observable) {
        format!("{:.0} % changed", 100.0 * e.change)
    } else if relative {
        format!("{:.2} %", 100.0 * e.change)
    } else if e.change != 0.0 && e.change.abs() < 1e-3 {
        format!("{:.2e}", e.change)
    } else {
        format!("{:.4}", e.change)
    };
    match e.meets {
        Some(false) => format!("**{v}**"),
        _ => v,
    }
}

/// The budget table of `converge.md`: a row per observable of `observables` (one with no
/// value at both finest levels of any knob, e.g. a t_sb never reached, says so), a column per
/// knob, the dominant knob named.
pub fn budget_markdown(entries: &[Entry], knobs: &[String], observables: &[String]) -> String {
    let mut s = String::from(
        "## Error budget\n\nChange of each observable at each knob's finest refinement \
         (worst over the cases; relative for t_sb and flow_rate_ratio, the fraction of cases \
         whose class changes for orbit classes; **bold**: outside the tolerance).\n\n",
    );
    s += &format!(
        "| observable | {} | dominant |\n|---|{}---|\n",
        knobs.join(" | "),
        "---|".repeat(knobs.len())
    );
    for obs in observables {
        let row: Vec<String> = knobs
            .iter()
            .map(|k| {
                entries
                    .iter()
                    .find(|x| &x.observable == obs && &x.knob == k)
                    .map_or("–".into(), cell)
            })
            .collect();
        let dom = match dominant(entries, obs) {
            None => "not measured (no value at both levels)".to_string(),
            Some(d) if d.change == 0.0 => "none (no change)".to_string(),
            Some(d) => format!("`{}`", d.knob),
        };
        s += &format!("| {obs} | {} | {dom} |\n", row.join(" | "));
    }
    s += "\nSteps compared per knob: ";
    let steps: Vec<String> = knobs
        .iter()
        .filter_map(|k| entries.iter().find(|e| &e.knob == k))
        .map(|e| format!("`{}` {}", e.knob, e.step))
        .collect();
    s += &steps.join("; ");
    s += ".\n\n";
    s
}

/// Writes `converge.parquet` (every knob's rows), `converge.md` (the budget, then each knob's
/// tables) and per knob `charts/<knob>/<observable>.png`; returns the charts written.
pub fn write_budget_outputs(
    out: &Path,
    title: &str,
    knobs: &[(String, Vec<String>, LadderRun)],
) -> anyhow::Result<Vec<PathBuf>> {
    let all: Vec<Measured> = knobs
        .iter()
        .flat_map(|(_, _, r)| r.measured.iter().cloned())
        .collect();
    crate::output::write_parquet(
        &super::converge::long_table(&all)?,
        &out.join("converge.parquet"),
    )?;
    let names: Vec<String> = knobs.iter().map(|(k, _, _)| k.clone()).collect();
    let mut md = format!("# {title}\n\n");
    md += "Each knob is refined with every other parameter at the case's own value \
           (the grid knob `h` by the ladder's refinement rule).\n\n";
    let observables: Vec<String> = grouped_by_observable(&all)
        .into_iter()
        .map(|(o, _)| o)
        .collect();
    md += &budget_markdown(&budget(&all, &names), &names, &observables);
    let mut files = Vec::new();
    for (knob, levels, run) in knobs {
        md += &format!("# Knob `{knob}`\n\n");
        if knob == "h" {
            md += &super::converge::grid_intro(levels);
        } else {
            md += &format!(
                "Levels: {}. Observed order against the knob's step ({}).\n\n",
                levels.join(", "),
                if knob == "N" {
                    "1/(N − 1)"
                } else {
                    "its value"
                }
            );
        }
        // one heading level down: the knob is the section
        for line in super::converge::knob_markdown(levels, &run.measured, &run.seconds).lines() {
            if line.starts_with("## ") {
                md.push('#');
            }
            md += line;
            md.push('\n');
        }
        let dir = out.join("charts").join(knob);
        files.extend(super::converge::charts_against(&dir, &run.measured, knob)?);
    }
    super::checkpoint::atomic_write(&out.join("converge.md"), md.as_bytes())?;
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(case: &str, knob: &str, level: usize, obs: &str, value: f64, class: &str) -> Measured {
        Measured {
            case_id: case.into(),
            label: case.into(),
            knob: knob.into(),
            setting: format!("{knob}{level}"),
            level,
            nx: 64,
            ny: 16,
            h: 1.0 / 16.0,
            step: level as f64,
            observable: obs.into(),
            value,
            class: class.into(),
        }
    }

    #[test]
    fn the_budget_compares_each_knobs_finest_step_and_names_the_largest() {
        let mut rows = Vec::new();
        // min β: h moves it 0.5 at its finest step (2 → 0.5 → 0), N 3 (one step)
        for (l, v) in [10.0, 12.0, 12.5].iter().enumerate() {
            rows.push(m("a", "h", l, "min_beta_deg", *v, ""));
        }
        rows.push(m("a", "N", 0, "min_beta_deg", 9.0, ""));
        rows.push(m("a", "N", 1, "min_beta_deg", 12.0, ""));
        // t_sb: relative; the finer value is the yardstick
        rows.push(m("a", "h", 1, "t_sb", 1.0, ""));
        rows.push(m("a", "h", 2, "t_sb", 1.1, ""));
        rows.push(m("a", "N", 0, "t_sb", 1.0, ""));
        rows.push(m("a", "N", 1, "t_sb", 1.0, ""));
        // classes: one of two cases changes under N
        for (case, k1) in [("a", "S"), ("b", "C")] {
            rows.push(m(case, "N", 0, "orbit_class", 0.0, "C"));
            rows.push(m(case, "N", 1, "orbit_class", 0.0, k1));
        }
        let knobs = vec!["h".to_string(), "N".to_string()];
        let b = budget(&rows, &knobs);
        let get = |o: &str, k: &str| b.iter().find(|e| e.observable == o && e.knob == k);
        assert_eq!(get("min_beta_deg", "h").unwrap().change, 0.5);
        assert_eq!(get("min_beta_deg", "h").unwrap().step, "h1 → h2");
        assert_eq!(get("min_beta_deg", "N").unwrap().change, 3.0);
        assert_eq!(dominant(&b, "min_beta_deg").unwrap().knob, "N");
        let t = get("t_sb", "h").unwrap();
        assert!((t.change - 0.1 / 1.1).abs() < 1e-12);
        assert_eq!(t.meets, Some(false));
        assert_eq!(get("t_sb", "N").unwrap().meets, Some(true));
        assert_eq!(dominant(&b, "t_sb").unwrap().knob, "h");
        assert_eq!(get("orbit_class", "N").unwrap().change, 0.5);
        assert!(get("orbit_class", "h").is_none());
        let obs: Vec<String> = ["min_beta_deg", "t_sb", "orbit_class", "contraction"]
            .map(String::from)
            .to_vec();
        let md = budget_markdown(&b, &knobs, &obs);
        assert!(
            md.contains("| min_beta_deg | 0.5000 | 3.0000 | `N` |"),
            "{md}"
        );
        assert!(md.contains("| t_sb | **9.09 %** | 0.00 % | `h` |"), "{md}");
        assert!(
            md.contains("| orbit_class | – | **50 % changed** | `N` |"),
            "{md}"
        );
        assert!(md.contains("| contraction | – | – | not measured"), "{md}");
    }

    #[test]
    fn refine_text_is_checked() {
        let sweep = Sweep::load(std::path::Path::new("sweeps/two_filaments.toml")).unwrap();
        let k = parse_refine("N=26, 39,52", &sweep).unwrap();
        assert_eq!(
            k.values,
            vec![Value::Int(26), Value::Int(39), Value::Int(52)]
        );
        assert_eq!(k.setting(1), "N=39");
        assert!((k.step(1) - 1.0 / 38.0).abs() < 1e-15);
        for bad in [
            "N=26",
            "N",
            "nx=64,128",
            "L=0.1,0.2",
            "nosuch=1,2",
            "N=26,26",
        ] {
            let e = parse_refine(bad, &sweep).unwrap_err().to_string();
            assert!(e.contains("--refine"), "{bad}: {e}");
        }
    }
}
