//! Figure titles of a case: its scene and the parameters a reader compares cases by.

use crate::scene::params::Value;
use crate::scene::{Params, key};

/// Scene parameters left out of titles: the channel size and the point count are
/// geometry and resolution, not what a reader compares cases by.
const NOT_PHYSICS: [&str; 3] = [key::LX, key::LY, "N"];
/// At most this many physical parameters in a title.
const MAX_PHYSICS: usize = 7;

fn short(v: &Value) -> String {
    match v {
        Value::Float(f) => {
            let s = format!("{f}");
            if s.len() > 8 { format!("{f:.3e}") } else { s }
        }
        other => other.to_string(),
    }
}

/// "scene: p = v, … · nx×ny, dt = …": the scene's own physical parameters (those a sweep
/// changed from the scene's defaults first), then the grid, step and scheme.
pub fn case_title(scene: &str, params: &Params) -> String {
    let defaults = crate::scene::registry::scene(scene)
        .map(|d| d.defaults.values().clone())
        .unwrap_or_default();
    let changed = |k: &str| defaults.get(k) != params.get(k);
    let common = crate::scene::registry::common_keys();
    let mut physics: Vec<(&String, &Value)> = params
        .iter()
        .filter(|(k, _)| !common.contains(k) && !NOT_PHYSICS.contains(&k.as_str()))
        .collect();
    physics.sort_by_key(|(k, _)| !changed(k));
    physics.truncate(MAX_PHYSICS);
    let physics: Vec<String> = physics
        .iter()
        .map(|(k, v)| format!("{k} = {}", short(v)))
        .collect();
    let mut numerics = Vec::new();
    if let (Some(nx), Some(ny)) = (params.get(key::NX), params.get(key::NY)) {
        numerics.push(format!("{nx}×{ny}"));
    }
    for k in [key::DT, key::SCHEME] {
        if let Some(v) = params.get(k) {
            numerics.push(format!("{k} = {}", short(v)));
        }
    }
    let mut title = scene.to_string();
    if !physics.is_empty() {
        title.push_str(": ");
        title.push_str(&physics.join(", "));
    }
    if !numerics.is_empty() {
        title.push_str(" · ");
        title.push_str(&numerics.join(", "));
    }
    title
}
