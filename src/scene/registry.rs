//! The named scenes: their TOML files (shipped in `scenes/`, compiled in), defaults, and
//! the per-parameter descriptions taken from the files' trailing comments. The list of
//! scenes is the one `build.rs` generates from `src/scene/kinds/` ([`super::kinds`]).

use super::kinds::{ENTRIES, Entry};
use super::params::{Params, Value};
use crate::error::ConfigError;
use std::collections::BTreeMap;

/// One scene as described by its TOML file (merged over `common.toml`).
#[derive(Clone, Debug)]
pub struct SceneDef {
    pub name: String,
    pub summary: String,
    pub thesis: String,
    pub defaults: Params,
    /// Description of each parameter (from the `# …` comment on its line).
    pub docs: BTreeMap<String, String>,
}

const COMMON: &str = include_str!("../../scenes/common.toml");

/// Every registered scene, in the thesis's chapter order.
fn entries() -> Vec<&'static Entry> {
    let mut v: Vec<&Entry> = ENTRIES.iter().collect();
    v.sort_by_key(|e| e.scene.order());
    v
}

/// Names of all scenes, in the thesis's chapter order.
pub fn scene_names() -> Vec<&'static str> {
    entries().into_iter().map(|e| e.name).collect()
}

/// The registered scene `name`.
pub fn entry(name: &str) -> Result<&'static Entry, ConfigError> {
    ENTRIES.iter().find(|e| e.name == name).ok_or_else(|| {
        ConfigError::invalid(
            "scene",
            format!(
                "unknown scene `{name}`; known: {}",
                scene_names().join(", ")
            ),
        )
    })
}

/// Keys every scene has (from `common.toml`) — `Lx`, `Ly` and `Re` are per scene.
pub fn common_keys() -> Vec<String> {
    params_table(COMMON, "scenes/common.toml")
        .map(|(_, m)| m.into_keys().collect())
        .unwrap_or_default()
}

/// Whether `key` comes from `common.toml`.
pub fn is_common(key: &str) -> bool {
    common_keys().iter().any(|k| k == key)
}

/// `key = value  # description` comments of a TOML text. A description may go on over the
/// following comment lines that are indented (`   # …`, as the comment column is): they are
/// joined to it, so a long one is read whole. A comment line at the start of a line is a
/// note of the file, not a description; an indented one under a key without a comment of its
/// own describes that key.
fn comment_docs(text: &str) -> BTreeMap<String, String> {
    let mut docs: BTreeMap<String, String> = BTreeMap::new();
    let mut last: Option<String> = None;
    for raw in text.lines() {
        let line = raw.trim();
        if line.starts_with('#') {
            // an indented comment line continues the key above it
            match (&last, raw.starts_with(char::is_whitespace)) {
                (Some(key), true) => {
                    let more = line.trim_start_matches('#').trim();
                    let doc = docs.entry(key.clone()).or_default();
                    if !doc.is_empty() && !more.is_empty() {
                        doc.push(' ');
                    }
                    doc.push_str(more);
                }
                _ => last = None,
            }
            continue;
        }
        last = None;
        if line.starts_with('[') || line.is_empty() {
            continue;
        }
        let Some((key, rest)) = line.split_once('=') else {
            continue;
        };
        let key = key.trim().to_string();
        if let Some((_, comment)) = rest.split_once('#') {
            docs.insert(key.clone(), comment.trim().to_string());
        }
        last = Some(key);
    }
    docs
}

fn params_table(
    text: &str,
    origin: &str,
) -> Result<(toml::Table, BTreeMap<String, Value>), ConfigError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::invalid(origin, e.to_string()))?;
    let mut out = BTreeMap::new();
    if let Some(p) = table.get("params") {
        let p = p
            .as_table()
            .ok_or_else(|| ConfigError::invalid(format!("{origin}: params"), "must be a table"))?;
        for (k, v) in p {
            out.insert(k.clone(), Value::from_toml(k, v)?);
        }
    }
    Ok((table, out))
}

/// Load a scene by name.
pub fn scene(name: &str) -> Result<SceneDef, ConfigError> {
    let text = entry(name)?.toml;
    let (_, common) = params_table(COMMON, "scenes/common.toml")?;
    let (table, own) = params_table(text, &format!("scenes/{name}.toml"))?;
    let mut values = common;
    // A scene may change common defaults, including their type (e.g. a scene-wide string).
    values.extend(own);
    let mut docs = comment_docs(COMMON);
    docs.extend(comment_docs(text));
    let get = |k: &str| {
        table
            .get(k)
            .and_then(|v| v.as_str())
            .unwrap_or("")
            .to_string()
    };
    Ok(SceneDef {
        name: name.to_string(),
        summary: get("summary"),
        thesis: get("thesis"),
        defaults: Params::from_defaults(values),
        docs,
    })
}

/// A case file: `scene = "…"` plus a `[params]` table of overrides.
pub fn case_file(text: &str, origin: &str) -> Result<(SceneDef, Params), ConfigError> {
    let (table, overrides) = params_table(text, origin)?;
    // A sweep file read as a case file would run the scene's defaults, ignoring its axes.
    if let Some(k) = ["axes", "zip", "cases"]
        .iter()
        .find(|k| table.contains_key(**k))
    {
        return Err(ConfigError::invalid(
            origin,
            format!(
                "this is a sweep file (it has `{k}`), not a case file; run it with \
                 `ibsweep run {origin} --out DIR` (`ibsweep plan {origin}` lists its cases)"
            ),
        ));
    }
    let name = table.get("scene").and_then(|v| v.as_str()).ok_or_else(|| {
        ConfigError::invalid(format!("{origin}: scene"), "missing `scene = \"<name>\"`")
    })?;
    let def = scene(name)?;
    let mut p = def.defaults.clone();
    p.apply_values(&overrides)?;
    Ok((def, p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scene_loads_with_common_and_own_defaults() {
        for name in scene_names() {
            let s = scene(name).unwrap();
            assert!(!s.summary.is_empty(), "{name} has no summary");
            for k in ["nx", "ny", "dt", "t_end", "scheme", "Re", "Lx", "Ly"] {
                assert!(s.defaults.contains(k), "{name} lacks {k}");
                assert!(s.docs.contains_key(k), "{name}: {k} undocumented");
            }
        }
        let d = scene("diatom_shear").unwrap();
        assert_eq!(d.defaults.usize("nx").unwrap(), 1024);
        assert_eq!(d.defaults.f64("Re").unwrap(), 1.75);
    }

    /// Every scene of the generated list: its TOML's keys are exactly those its typed struct
    /// and [`Common`] read (none twice), its defaults read without a type error, and it builds.
    #[test]
    fn every_registered_scene_agrees_with_its_toml_and_builds() {
        use crate::scene::parts::Common;
        use crate::scene::typed::FromParams;
        use std::collections::BTreeSet;
        let names = scene_names();
        assert_eq!(names.len(), ENTRIES.len());
        assert_eq!(
            names.first(),
            Some(&"wavy_channel"),
            "chapter order: {names:?}"
        );
        for name in names {
            let e = entry(name).unwrap();
            let def = scene(name).unwrap();
            let mut declared: Vec<&str> = Common::keys();
            declared.extend(e.scene.keys());
            let unique: BTreeSet<&str> = declared.iter().copied().collect();
            assert_eq!(
                unique.len(),
                declared.len(),
                "{name}: a key is declared twice"
            );
            let in_toml: BTreeSet<&str> = def.defaults.keys().map(String::as_str).collect();
            let only_toml: Vec<_> = in_toml.difference(&unique).collect();
            let only_struct: Vec<_> = unique.difference(&in_toml).collect();
            assert!(
                only_toml.is_empty() && only_struct.is_empty(),
                "{name}: in the TOML only {only_toml:?}, in the struct only {only_struct:?}"
            );
            let built = crate::scene::build(name, &def.defaults)
                .unwrap_or_else(|err| panic!("{name} does not build at its defaults: {err}"));
            assert_eq!(built.layout.scene, name);
            assert_eq!(
                built.layout.filaments.len() as u128,
                e.scene.filaments(),
                "{name}: filament count"
            );
        }
    }

    #[test]
    fn case_file_applies_overrides_and_rejects_unknown_scene() {
        let (_, p) = case_file(
            "scene = \"membrane\"\n[params]\nKb = 2\nHy = 0.25\n",
            "x.toml",
        )
        .unwrap();
        assert_eq!(p.f64("Kb").unwrap(), 2.0);
        assert_eq!(p.f64("Hy").unwrap(), 0.25);
        let e = case_file("scene = \"nope\"\n", "x.toml").unwrap_err();
        assert!(e.message.contains("tethered_filament"));
    }
}
