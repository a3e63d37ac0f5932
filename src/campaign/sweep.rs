//! Sweep files: a base scene, fixed parameter overrides, and axes that expand into cases.
//!
//! ```toml
//! scene = "two_filaments_shear"
//! description = "…"
//! [params]                      # fixed overrides of the scene's defaults
//! nx = 256
//! [axes]                        # combined as a product
//! L  = [0.1, 0.2, 0.3]
//! Kb = { logspace = [-4, 0, 9] }    # 10^-4 … 10^0, 9 values
//! Re = { linspace = [0.1, 0.5, 5] } # 0.1 … 0.5, 5 values
//! [zip.wave]                    # a named group: its axes vary together
//! A  = [0.06, 0.1, 0.14]
//! WL = [1.0, 1.0, 1.0]
//! ```
//!
//! Errors name the file, line and column and what was expected. A parameter set twice
//! (`[params]` and `[axes]`, `[axes]` and a zip group, two zip groups) and a repeated axis
//! value are refused, not de-duplicated: either would run one case twice.

use crate::case::CaseSpec;
use crate::error::ConfigError;
use crate::scene::{Params, Value, scene};
use std::collections::BTreeMap;
use std::path::Path;

/// A parsed sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub name: String,
    pub description: String,
    pub scene: String,
    pub fixed: BTreeMap<String, Value>,
    /// Axes in product order; each is one or more parameters with values of equal length.
    pub axes: Vec<Axis>,
    /// Explicit cases (`[[cases]]`), run after the product of the axes; see [`explicit_cases`].
    pub cases: Vec<ExplicitCase>,
}

/// One `[[cases]]` entry: parameter values on top of `[params]`, and the refinement round
/// that proposed it (0 for a hand-written case), which is bookkeeping, not part of the id.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitCase {
    pub values: BTreeMap<String, Value>,
    pub round: u32,
}

/// One axis of the product: a single parameter, or a zip group of several.
#[derive(Clone, Debug)]
pub struct Axis {
    pub name: String,
    pub columns: Vec<(String, Vec<Value>)>,
}

impl Axis {
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |c| c.1.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// 1-based line and column of byte offset `pos` in `text`.
fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let before = &text[..pos.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

/// Where `key` is first assigned (`key =` at the start of a line) after `section` header.
/// Top-level keys have `section` "". A zip group (no `key =` line) is found by its
/// `[section.key]` header.
fn locate(text: &str, section: &str, key: &str) -> String {
    let start = if section.is_empty() {
        0
    } else {
        text.find(&format!("[{section}")).unwrap_or(0)
    };
    let mut pos = start;
    let header = if section.is_empty() {
        format!("[{key}]")
    } else {
        format!("[{section}.{key}]")
    };
    for line in text[start..].split_inclusive('\n') {
        let t = line.trim_start();
        if (t.starts_with(key) && t[key.len()..].trim_start().starts_with('='))
            || t.starts_with(&header)
            || t.starts_with(&format!("[{header}]"))
        {
            let (l, c) = line_col(text, pos + (line.len() - t.len()));
            return format!("line {l}, column {c}");
        }
        pos += line.len();
    }
    "(position unknown)".into()
}

fn err(origin: &str, at: String, field: &str, msg: impl Into<String>) -> ConfigError {
    ConfigError::invalid(format!("{origin}:{at}: {field}"), msg)
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// Values of one axis entry: a list, or `{ linspace = [a, b, n] }` / `{ logspace = [e0, e1, n] }`.
/// Values are coerced to the type of the parameter's `default`, so a wrong type is reported
/// here with its line rather than later without one.
fn axis_values(
    origin: &str,
    text: &str,
    section: &str,
    key: &str,
    v: &toml::Value,
    default: &Value,
) -> Result<Vec<Value>, ConfigError> {
    let at = || locate(text, section, key);
    let vals = raw_axis_values(origin, text, section, key, v)?;
    vals.into_iter()
        .enumerate()
        .map(|(i, x)| {
            x.coerce_like(key, default).map_err(|e| {
                err(
                    origin,
                    at(),
                    key,
                    format!("value {} of the list: {}", i + 1, e.message),
                )
            })
        })
        .collect()
}

/// Largest count a linspace/logspace generator may ask for (far above any `--max-cases`;
/// it keeps a typo such as 1e12 from allocating before the case count is checked).
const MAX_GENERATED: f64 = 1e7;

fn raw_axis_values(
    origin: &str,
    text: &str,
    section: &str,
    key: &str,
    v: &toml::Value,
) -> Result<Vec<Value>, ConfigError> {
    let at = || locate(text, section, key);
    match v {
        toml::Value::Array(items) => {
            if items.is_empty() {
                return Err(err(origin, at(), key, "an axis needs at least one value"));
            }
            items
                .iter()
                .map(|x| Value::from_toml(key, x).map_err(|e| err(origin, at(), key, e.message)))
                .collect()
        }
        toml::Value::Table(t) => {
            let (kind, spec) = t
                .iter()
                .next()
                .ok_or_else(|| err(origin, at(), key, "empty table"))?;
            generated_values(kind, spec)
                .map(|xs| xs.into_iter().map(Value::Float).collect())
                .map_err(|message| err(origin, at(), key, message))
        }
        _ => Err(err(
            origin,
            at(),
            key,
            "expected a list of values or { linspace | logspace = [start, end, count] }",
        )),
    }
}

/// The values of a generator `kind = [start, end, count]` (linspace, or logspace of the
/// exponents), or what is wrong with it.
fn generated_values(kind: &str, spec: &toml::Value) -> Result<Vec<f64>, String> {
    let nums: Vec<f64> = spec
        .as_array()
        .map(|a| a.iter().filter_map(number).collect())
        .filter(|a: &Vec<f64>| a.len() == 3)
        .ok_or_else(|| format!("`{kind}` needs [start, end, count]"))?;
    let n = nums[2];
    if !(1.0..=MAX_GENERATED).contains(&n) || n.fract() != 0.0 {
        return Err(format!(
            "count must be an integer from 1 to {MAX_GENERATED:e}, got {n}"
        ));
    }
    if !(nums[0].is_finite() && nums[1].is_finite()) {
        return Err("start and end must be finite numbers".into());
    }
    let n = n as usize;
    let lin = |a: f64, b: f64| -> Vec<f64> {
        if n == 1 {
            vec![a]
        } else {
            (0..n)
                .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                .collect()
        }
    };
    match kind {
        "linspace" => Ok(lin(nums[0], nums[1])),
        "logspace" => Ok(lin(nums[0], nums[1])
            .into_iter()
            .map(|e| 10f64.powf(e))
            .collect()),
        other => Err(format!(
            "unknown generator `{other}`; use a list, linspace or logspace"
        )),
    }
}

/// Top-level keys and their types: a misspelt section or `params = 5` must not be ignored.
/// `cases` (an array of tables, explicit case lists) is accepted as a name here; its
/// contents are another module's business.
fn check_sections(table: &toml::Table, text: &str, origin: &str) -> Result<(), ConfigError> {
    for (k, v) in table {
        let want = match k.as_str() {
            "scene" | "description" => v.is_str().then_some(()).ok_or("a string"),
            "params" | "axes" => v
                .is_table()
                .then_some(())
                .ok_or("a table ([params] / [axes])"),
            "zip" => v
                .is_table()
                .then_some(())
                .ok_or("a table of groups ([zip.<name>])"),
            "cases" => v
                .as_array()
                .filter(|a| a.iter().all(|c| c.is_table()))
                .map(|_| ())
                .ok_or("an array of tables ([[cases]])"),
            _ => {
                return Err(err(
                    origin,
                    locate(text, "", k),
                    k,
                    "unknown key; a sweep has scene, description, [params], [axes], \
                     [zip.<name>], [[cases]]",
                ));
            }
        };
        if let Err(what) = want {
            return Err(err(
                origin,
                locate(text, "", k),
                k,
                format!("`{k}` must be {what}, found {}", v.type_str()),
            ));
        }
    }
    Ok(())
}

impl Axis {
    /// A repeated value (or, in a zip group, a repeated tuple) would run one case twice and
    /// give it two rows; refuse it with the axis's line.
    fn refuse_repeats(&self, origin: &str, at: &str) -> Result<(), ConfigError> {
        // Keyed by the values' text: f64 prints the shortest round-trip form, so equal text
        // is equal value (and this stays linear for long generated axes).
        let mut first: std::collections::HashMap<String, usize> = Default::default();
        for i in 0..self.len() {
            let vals: Vec<String> = self
                .columns
                .iter()
                .map(|(k, v)| format!("{k}={}", v[i]))
                .collect();
            let key = vals.join(", ");
            if let Some(j) = first.get(&key) {
                return Err(err(
                    origin,
                    at.to_string(),
                    &self.name,
                    format!(
                        "values {} and {} are the same ({key}); each case runs once: \
                         remove the repeat",
                        j + 1,
                        i + 1,
                    ),
                ));
            }
            first.insert(key, i);
        }
        Ok(())
    }
}

/// The parameter sections of one sweep file being parsed: the scene's defaults (a key's
/// type) and where each parameter was set, so that a second setting is refused with both
/// places.
struct SweepParser<'a> {
    text: &'a str,
    origin: &'a str,
    scene_name: &'a str,
    defaults: &'a Params,
    seen: BTreeMap<String, (String, String)>,
}

impl SweepParser<'_> {
    /// The default of a known key (its type), or an error listing the scene's keys.
    fn known(&self, section: &str, k: &str) -> Result<&Value, ConfigError> {
        self.defaults.get(k).ok_or_else(|| {
            err(
                self.origin,
                locate(self.text, section, k),
                k,
                format!(
                    "`{}` has no parameter `{k}`; it has: {}",
                    self.scene_name,
                    self.defaults.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            )
        })
    }

    /// Record that `k` is set in `section`; an error if it was set before.
    fn claim(&mut self, section: &str, k: &str) -> Result<(), ConfigError> {
        let here = locate(self.text, section, k);
        if let Some((sec0, at0)) = self.seen.get(k) {
            return Err(err(
                self.origin,
                here,
                k,
                format!(
                    "`{k}` is already set in [{sec0}] at {at0}; a parameter may be set once \
                     (in [params], [axes] or one zip group): remove one of them"
                ),
            ));
        }
        self.seen.insert(k.to_string(), (section.to_string(), here));
        Ok(())
    }

    /// The fixed parameters of `[params]`, each of its default's type.
    fn params(&mut self, table: &toml::Table) -> Result<BTreeMap<String, Value>, ConfigError> {
        let mut fixed = BTreeMap::new();
        let Some(p) = table.get("params").and_then(|v| v.as_table()) else {
            return Ok(fixed);
        };
        for (k, v) in p {
            let default = self.known("params", k)?.clone();
            self.claim("params", k)?;
            let val = Value::from_toml(k, v)
                .and_then(|val| val.coerce_like(k, &default))
                .map_err(|e| err(self.origin, locate(self.text, "params", k), k, e.message))?;
            fixed.insert(k.clone(), val);
        }
        Ok(fixed)
    }

    /// One axis per key of `[axes]`.
    fn axes(&mut self, table: &toml::Table) -> Result<Vec<Axis>, ConfigError> {
        let mut axes = Vec::new();
        let Some(a) = table.get("axes").and_then(|v| v.as_table()) else {
            return Ok(axes);
        };
        for (k, v) in a {
            let default = self.known("axes", k)?.clone();
            self.claim("axes", k)?;
            let vals = axis_values(self.origin, self.text, "axes", k, v, &default)?;
            let axis = Axis {
                name: k.clone(),
                columns: vec![(k.clone(), vals)],
            };
            axis.refuse_repeats(self.origin, &locate(self.text, "axes", k))?;
            axes.push(axis);
        }
        Ok(axes)
    }

    /// The axis of zip group `group`: its equal-length lists, zipped.
    fn zip_group(&mut self, group: &str, cols: &toml::Value) -> Result<Axis, ConfigError> {
        let (origin, text) = (self.origin, self.text);
        let cols = cols.as_table().ok_or_else(|| {
            err(
                origin,
                locate(text, "zip", group),
                group,
                "a zip group is a table of equal-length lists",
            )
        })?;
        let section = format!("zip.{group}");
        if cols.is_empty() {
            return Err(err(
                origin,
                locate(text, "zip", group),
                group,
                format!("zip group `{group}` is empty: give it lists, or remove it"),
            ));
        }
        let mut columns = Vec::new();
        for (k, v) in cols {
            let default = self.known(&section, k)?.clone();
            self.claim(&section, k)?;
            columns.push((
                k.clone(),
                axis_values(origin, text, &section, k, v, &default)?,
            ));
        }
        let n = columns.first().map_or(0, |c| c.1.len());
        if let Some((k, c)) = columns.iter().find(|c| c.1.len() != n) {
            return Err(err(
                origin,
                locate(text, &section, k),
                k,
                format!(
                    "zip group `{group}`: {} values where the group's first axis has {n}",
                    c.len()
                ),
            ));
        }
        let axis = Axis {
            name: group.to_string(),
            columns,
        };
        axis.refuse_repeats(origin, &locate(text, "zip", group))?;
        Ok(axis)
    }
}

impl Sweep {
    /// Parse sweep text; `origin` names the file in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Sweep, ConfigError> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let at = e.span().map(|s| {
                let (l, c) = line_col(text, s.start);
                format!("line {l}, column {c}")
            });
            ConfigError::invalid(
                format!("{origin}:{}", at.unwrap_or_default()),
                e.message().to_string(),
            )
        })?;
        let scene_name = table
            .get("scene")
            .and_then(|v| v.as_str())
            .ok_or_else(|| {
                ConfigError::invalid(format!("{origin}: scene"), "missing `scene = \"<name>\"`")
            })?
            .to_string();
        let def = scene(&scene_name)
            .map_err(|e| ConfigError::invalid(format!("{origin}: scene"), e.message))?;
        check_sections(&table, text, origin)?;
        let mut parser = SweepParser {
            text,
            origin,
            scene_name: &scene_name,
            defaults: &def.defaults,
            seen: BTreeMap::new(),
        };
        let fixed = parser.params(&table)?;
        let mut axes = parser.axes(&table)?;
        if let Some(z) = table.get("zip").and_then(|v| v.as_table()) {
            for (group, cols) in z {
                axes.push(parser.zip_group(group, cols)?);
            }
        }
        let name = Path::new(origin)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or(origin)
            .to_string();
        let description = table
            .get("description")
            .and_then(|v| v.as_str())
            .unwrap_or("")
            .to_string();
        let cases = explicit_cases(origin, text, &table, &def.defaults)?;
        Ok(Sweep {
            name,
            description,
            scene: scene_name,
            fixed,
            axes,
            cases,
        })
    }

    /// Apply `--set key=value` overrides to every case (Hydra-style): the value replaces the
    /// `[params]` entry and any `[[cases]]` entry of that key, parsed like the scene's
    /// default. A key that is a sweep axis is refused (it would collapse the axis; edit the
    /// sweep instead). Case ids are made of the parameters, so they change accordingly.
    pub fn apply_sets(&mut self, sets: &[String]) -> Result<(), ConfigError> {
        if sets.is_empty() {
            return Ok(());
        }
        let def = scene(&self.scene)?;
        let mut p: Params = def.defaults.clone();
        p.apply_values(&self.fixed)?;
        // apply_text checks the form, the key and repeats, and parses like the default
        p.apply_text(sets)?;
        for s in sets {
            let key = s.split_once('=').map_or(s.as_str(), |(k, _)| k).trim();
            if self
                .axes
                .iter()
                .any(|a| a.columns.iter().any(|(k, _)| k == key))
            {
                return Err(ConfigError::invalid(
                    key,
                    "is a sweep axis; --set overrides a parameter fixed in every case",
                ));
            }
            let value = p.get(key).expect("a varying key is a parameter").clone();
            for c in &mut self.cases {
                if c.values.contains_key(key) {
                    c.values.insert(key.to_string(), value.clone());
                }
            }
            self.fixed.insert(key.to_string(), value);
        }
        Ok(())
    }

    /// Read and parse a sweep file.
    pub fn load(path: &Path) -> anyhow::Result<Sweep> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("reading sweep {}: {e}", path.display()))?;
        Ok(Sweep::parse(&text, &path.display().to_string())?)
    }

    /// Number of cases: the product of the axis lengths (1 without axes: the base case,
    /// unless there are explicit cases; `usize::MAX` if that overflows), plus the explicit
    /// cases.
    pub fn len(&self) -> usize {
        self.product_len().saturating_add(self.cases.len())
    }

    fn product_len(&self) -> usize {
        if self.axes.is_empty() && !self.cases.is_empty() {
            0
        } else {
            self.axes
                .iter()
                .try_fold(1usize, |n, a| n.checked_mul(a.len()))
                .unwrap_or(usize::MAX)
        }
    }

    /// Refuse a sweep of more than `max_cases` cases unless `force`: expanding, listing and
    /// creating folders for millions of cases by mistake costs minutes and gigabytes.
    pub fn check_size(&self, max_cases: usize, force: bool) -> Result<(), ConfigError> {
        let n = self.len();
        if n > max_cases && !force {
            let sizes: Vec<String> = self
                .axes
                .iter()
                .map(|a| format!("{} ({})", a.name, a.len()))
                .collect();
            return Err(ConfigError::invalid(
                "--max-cases",
                format!(
                    "sweep `{}` has {} cases (axes: {}), more than --max-cases {max_cases}; \
                     shorten an axis, or pass --force (or a larger --max-cases) if you mean it",
                    self.name,
                    if n == usize::MAX {
                        "more than 2^64".to_string()
                    } else {
                        n.to_string()
                    },
                    sizes.join(" × ")
                ),
            ));
        }
        Ok(())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Names of the varying parameters, in axis order.
    pub fn varying(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .axes
            .iter()
            .flat_map(|a| a.columns.iter().map(|c| c.0.clone()))
            .collect();
        for c in &self.cases {
            for k in c.values.keys() {
                if !names.contains(k) {
                    names.push(k.clone());
                }
            }
        }
        names
    }

    /// The refinement round of each case id that came from `[[cases]]` with a round > 0.
    pub fn rounds_by_id(&self) -> Result<BTreeMap<String, u32>, ConfigError> {
        let mut out = BTreeMap::new();
        let def = scene(&self.scene)?;
        let mut base: Params = def.defaults.clone();
        base.apply_values(&self.fixed)?;
        for (spec, c) in self.explicit_specs(&base)?.iter().zip(&self.cases) {
            if c.round > 0 {
                out.insert(spec.id(), c.round);
            }
        }
        Ok(out)
    }

    /// Every case, fully resolved (scene defaults, then fixed overrides, then axis values),
    /// validated by building it. Errors name the case's varying values.
    pub fn expand(&self) -> Result<Vec<CaseSpec>, ConfigError> {
        self.expand_until(&std::sync::atomic::AtomicBool::new(false))
    }

    /// [`Sweep::expand`], giving up (with an error saying so) once `stop` is set, so one
    /// Ctrl-C ends the setup of a large campaign.
    pub fn expand_until(
        &self,
        stop: &std::sync::atomic::AtomicBool,
    ) -> Result<Vec<CaseSpec>, ConfigError> {
        let def = scene(&self.scene)?;
        let mut base: Params = def.defaults.clone();
        base.apply_values(&self.fixed)?;
        let mut cases = Vec::with_capacity(self.len());
        let n = self.product_len();
        for index in 0..n {
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(ConfigError::invalid(
                    "sweep",
                    format!("interrupted while expanding case {} of {n}", index + 1),
                ));
            }
            let mut p = base.clone();
            let mut rest = index;
            // last axis varies fastest
            let mut picks = vec![0; self.axes.len()];
            for (k, a) in self.axes.iter().enumerate().rev() {
                picks[k] = rest % a.len();
                rest /= a.len();
            }
            let mut overrides = BTreeMap::new();
            for (a, &i) in self.axes.iter().zip(&picks) {
                for (k, vals) in &a.columns {
                    overrides.insert(k.clone(), vals[i].clone());
                }
            }
            p.apply_values(&overrides)?;
            crate::scene::parts::resolve_points(&mut p)?;
            let spec = CaseSpec {
                scene: self.scene.clone(),
                params: p,
            };
            spec.build().map_err(|e| {
                let at: Vec<String> = overrides.iter().map(|(k, v)| format!("{k}={v}")).collect();
                ConfigError::invalid(
                    format!("case {} ({})", index + 1, at.join(", ")),
                    e.to_string(),
                )
            })?;
            cases.push(spec);
        }
        // like a repeated axis value, an explicit case equal to another case would run twice
        let mut seen: std::collections::BTreeSet<String> = cases.iter().map(|c| c.id()).collect();
        for (k, spec) in self.explicit_specs(&base)?.into_iter().enumerate() {
            if !seen.insert(spec.id()) {
                let at: Vec<String> = self.cases[k]
                    .values
                    .iter()
                    .map(|(n, v)| format!("{n}={v}"))
                    .collect();
                return Err(ConfigError::invalid(
                    format!("[[cases]] entry {} ({})", k + 1, at.join(", ")),
                    "repeats another case of the sweep (the same parameters): remove it",
                ));
            }
            cases.push(spec);
        }
        Ok(cases)
    }

    /// The `[[cases]]` entries resolved on `base` (defaults + `[params]`) and built.
    fn explicit_specs(&self, base: &Params) -> Result<Vec<CaseSpec>, ConfigError> {
        let mut cases = Vec::with_capacity(self.cases.len());
        for (k, c) in self.cases.iter().enumerate() {
            let mut p = base.clone();
            p.apply_values(&c.values)?;
            crate::scene::parts::resolve_points(&mut p)?;
            let spec = CaseSpec {
                scene: self.scene.clone(),
                params: p,
            };
            spec.build().map_err(|e| {
                let at: Vec<String> = c.values.iter().map(|(k, v)| format!("{k}={v}")).collect();
                ConfigError::invalid(
                    format!("[[cases]] entry {} ({})", k + 1, at.join(", ")),
                    e.to_string(),
                )
            })?;
            cases.push(spec);
        }
        Ok(cases)
    }
}

/// The `[[cases]]` array: each entry a table of parameter values (applied on top of
/// `[params]`) and an optional `round = N` saying which refinement round proposed it.
/// Kept apart from the axis parsing so the product and the explicit list stay independent.
fn explicit_cases(
    origin: &str,
    text: &str,
    table: &toml::Table,
    defaults: &Params,
) -> Result<Vec<ExplicitCase>, ConfigError> {
    let Some(v) = table.get("cases") else {
        return Ok(Vec::new());
    };
    let at = || locate(text, "", "cases");
    let entries = v.as_array().ok_or_else(|| {
        err(
            origin,
            at(),
            "cases",
            "expected an array of tables: one `[[cases]]` header per case",
        )
    })?;
    // errors point at the entry's `[[cases]]` header
    let headers: Vec<usize> = text.match_indices("[[cases]]").map(|(p, _)| p).collect();
    let mut out = Vec::with_capacity(entries.len());
    for (i, entry) in entries.iter().enumerate() {
        let field = format!("cases[{}]", i + 1);
        let at = || match headers.get(i) {
            Some(&p) => {
                let (l, c) = line_col(text, p);
                format!("line {l}, column {c}")
            }
            None => at(),
        };
        let t = entry.as_table().ok_or_else(|| {
            err(
                origin,
                at(),
                &field,
                "each case is a table of parameter values, e.g. [[cases]] Kb = 0.01",
            )
        })?;
        let mut values = BTreeMap::new();
        let mut round = 0u32;
        for (k, v) in t {
            if k == "round" {
                round = v
                    .as_integer()
                    .and_then(|r| u32::try_from(r).ok())
                    .ok_or_else(|| {
                        err(
                            origin,
                            at(),
                            &field,
                            "`round` must be a non-negative integer",
                        )
                    })?;
                continue;
            }
            let default = defaults.get(k).ok_or_else(|| {
                err(
                    origin,
                    at(),
                    &format!("{field}.{k}"),
                    format!(
                        "the scene has no parameter `{k}`; it has: {}",
                        defaults.keys().cloned().collect::<Vec<_>>().join(", ")
                    ),
                )
            })?;
            let val = Value::from_toml(k, v)
                .and_then(|x| x.coerce_like(k, default))
                .map_err(|e| err(origin, at(), &format!("{field}.{k}"), e.message))?;
            values.insert(k.clone(), val);
        }
        out.push(ExplicitCase { values, round });
    }
    Ok(out)
}

pub use crate::case::vff;

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\n\
        kernel = \"peskin\"\nkernel_sigma = 0.0\n[axes]\nL = [0.2, 0.3]\n\
        Kb = { logspace = [-3, -1, 3] }\n[zip.flow]\nK = [10, 16]\nRe = [0.1, 0.2]\n";

    #[test]
    fn axes_multiply_and_zip_groups_vary_together() {
        let s = Sweep::parse(TEXT, "t.toml").unwrap();
        assert_eq!(s.len(), 2 * 3 * 2);
        let cases = s.expand().unwrap();
        assert_eq!(cases.len(), 12);
        for c in &cases {
            let (k, re) = (c.params.f64("K").unwrap(), c.params.f64("Re").unwrap());
            assert!(
                (k == 10.0 && re == 0.1) || (k == 16.0 && re == 0.2),
                "zip broken: K={k} Re={re}"
            );
            assert_eq!(c.params.usize("nx").unwrap(), 64);
        }
        let kbs: Vec<f64> = cases.iter().map(|c| c.params.f64("Kb").unwrap()).collect();
        assert!(
            (kbs[2] - 0.001).abs() < 1e-15 && (kbs[6] - 0.01).abs() < 1e-12,
            "{kbs:?}"
        );
        let ids: std::collections::BTreeSet<String> = cases.iter().map(|c| c.id()).collect();
        assert_eq!(ids.len(), 12, "case ids are distinct");
    }

    #[test]
    fn errors_name_line_and_column() {
        let bad = TEXT.replace("Kb = {", "Kbx = {");
        let e = Sweep::parse(&bad, "t.toml").unwrap_err();
        assert!(e.field.contains("line 10, column 1"), "{e}");
        assert!(e.message.contains("Kb"), "{e}");
        let e = Sweep::parse("scene = \"membrane\"\n[axes]\nL = [0.75, \n", "m.toml").unwrap_err();
        assert!(e.field.contains("line"), "{e}");
        let bad = TEXT.replace("Re = [0.1, 0.2]", "Re = [0.1]");
        let e = Sweep::parse(&bad, "t.toml").unwrap_err();
        assert!(e.message.contains("zip group `flow`"), "{e}");
    }

    #[test]
    fn explicit_cases_follow_the_product_keep_rounds_and_refuse_repeats() {
        let text = format!(
            "{TEXT}[[cases]]\nL = 0.25\nKb = 0.002\nK = 10\nRe = 0.1\nround = 2\n\n\
             [[cases]]\nL = 0.2\nKb = 0.001\nK = 10.0\nRe = 0.1\n"
        );
        // the second entry repeats product case (L=0.2, Kb=1e-3, K=10, Re=0.1)
        let e = Sweep::parse(&text, "t.toml").unwrap().expand().unwrap_err();
        assert!(
            e.field.contains("[[cases]] entry 2") && e.message.contains("repeats"),
            "{e}"
        );
        let text = text.replace("Kb = 0.001\nK = 10.0", "Kb = 0.0015\nK = 10.0");
        let s = Sweep::parse(&text, "t.toml").unwrap();
        let cases = s.expand().unwrap();
        assert_eq!(cases.len(), 14);
        let added = &cases[12];
        assert_eq!(added.params.f64("L").unwrap(), 0.25);
        assert_eq!(
            added.params.f64("K").unwrap(),
            10.0,
            "integer coerced to the default's type"
        );
        assert_eq!(
            added.params.usize("nx").unwrap(),
            64,
            "[params] apply to explicit cases"
        );
        let rounds = s.rounds_by_id().unwrap();
        assert_eq!(rounds.len(), 1);
        assert_eq!(rounds[&added.id()], 2);
        // only explicit cases: no base case from the empty product
        let only = "scene = \"two_filaments_shear\"\n[params]\nnx = 64\nny = 16\nN = 10\n\
            kernel = \"peskin\"\nkernel_sigma = 0.0\n[[cases]]\nKb = 0.5\n";
        let s = Sweep::parse(only, "o.toml").unwrap();
        assert_eq!(s.expand().unwrap().len(), 1);
        assert_eq!(s.varying(), vec!["Kb".to_string()]);
        let e = Sweep::parse(&only.replace("Kb = 0.5", "Kbx = 0.5"), "o.toml").unwrap_err();
        assert!(
            e.field.contains("line 8") && e.field.contains("cases[1].Kbx"),
            "{e}"
        );
        let e =
            Sweep::parse(&only.replace("Kb = 0.5", "Kb = 0.5\nround = -1"), "o.toml").unwrap_err();
        assert!(e.message.contains("round"), "{e}");
    }

    #[test]
    fn repeats_are_refused_and_size_is_checked_before_expanding() {
        let e =
            Sweep::parse(&TEXT.replace("L = [0.2, 0.3]", "L = [0.2, 0.2]"), "t.toml").unwrap_err();
        assert!(
            e.field.contains("line 9") && e.message.contains("same"),
            "{e}"
        );
        // K is in a zip group already
        let e = Sweep::parse(&TEXT.replace("L = [0.2, 0.3]", "K = [1, 2]"), "t.toml").unwrap_err();
        assert!(e.message.contains("already set in [axes]"), "{e}");
        let s = Sweep::parse(TEXT, "t.toml").unwrap();
        assert!(s.check_size(12, false).is_ok());
        let e = s.check_size(11, false).unwrap_err();
        assert!(e.message.contains("12 cases"), "{e}");
        assert!(s.check_size(11, true).is_ok());
        let stop = std::sync::atomic::AtomicBool::new(true);
        assert!(
            s.expand_until(&stop).is_err(),
            "a set stop flag ends the expansion"
        );
    }

    #[test]
    fn vff_matches_the_thesis_check_value() {
        let mut p = scene("free_filament_shear").unwrap().defaults;
        p.apply_text(&[
            "L=0.25".into(),
            "K=1".into(),
            "Kb=1e-4".into(),
            "Re=1.75".into(),
        ])
        .unwrap();
        assert!((vff(&p).unwrap() - 89.2857).abs() < 1e-3);
    }
}
