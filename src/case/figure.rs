//! The case's "evolution" figure (body shapes at a few times, zoomed to the bodies, one
//! panel per frame) and the steps at which its frames are taken.

use super::CaseSpec;
use super::recorder::Recorder;
use crate::body::BodyKind;
use crate::scene::Built;
use crate::scene::params::Value;
use std::path::Path;

/// Steps at which the evolution frames are taken: `frames` steps spread evenly over
/// `0..=total`, each rounded to a whole step, without repeats (fewer than `frames` when
/// there are fewer steps). The first is 0 and the last `total`.
pub fn frame_steps(total: u64, frames: usize) -> Vec<u64> {
    if frames < 2 || total == 0 {
        return vec![0];
    }
    let n = frames as u64 - 1;
    let mut steps: Vec<u64> = (0..=n)
        .map(|k| ((k as f64 * total as f64) / n as f64).round() as u64)
        .collect();
    steps.dedup();
    steps
}

/// Scene parameters left out of titles: the channel size and the point count are
/// geometry and resolution, not what a reader compares cases by.
const NOT_PHYSICS: [&str; 3] = ["Lx", "Ly", "N"];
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
pub fn case_title(spec: &CaseSpec) -> String {
    let defaults = crate::scene::registry::scene(&spec.scene)
        .map(|d| d.defaults.values().clone())
        .unwrap_or_default();
    let changed = |k: &str| defaults.get(k) != spec.params.get(k);
    let common = crate::scene::registry::common_keys();
    let mut physics: Vec<(&String, &Value)> = spec
        .params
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
    if let (Some(nx), Some(ny)) = (spec.params.get("nx"), spec.params.get("ny")) {
        numerics.push(format!("{nx}×{ny}"));
    }
    for k in ["dt", "scheme"] {
        if let Some(v) = spec.params.get(k) {
            numerics.push(format!("{k} = {}", short(v)));
        }
    }
    let mut title = spec.scene.clone();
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

pub fn evolution(
    path: &Path,
    spec: &CaseSpec,
    built: &Built,
    rec: &Recorder,
) -> anyhow::Result<()> {
    let g = &built.sim.grid;
    let names: Vec<String> = built.sim.bodies.iter().map(|b| b.name.clone()).collect();
    // A membrane's deflection is a small fraction of the channel: it gets its own panel.
    let deflected: Vec<usize> = if spec.scene == "membrane" {
        built
            .sim
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| matches!(b.kind, BodyKind::Filament(_)))
            .map(|(k, _)| k)
            .collect()
    } else {
        Vec::new()
    };
    let title = case_title(spec);
    let footer = format!("case {}", spec.id());
    let figure = crate::plot::Evolution {
        title: &title,
        footer: Some(&footer),
        lx: g.lx,
        ly: g.ly,
        body_names: &names,
        frames: &rec.frames,
        deflected: &deflected,
    };
    crate::plot::evolution(path, &figure)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_steps_are_whole_distinct_and_end_on_t_end() {
        // t_end = 4, dt = 1e-3: 4000 steps, 7 frames at t = 0, 2/3, …, 4.
        let steps = frame_steps(4000, 7);
        assert_eq!(steps, vec![0, 667, 1333, 2000, 2667, 3333, 4000]);
        let dt = 1e-3;
        for (k, s) in steps.iter().enumerate() {
            let t = *s as f64 * dt;
            assert!(
                (t - 4.0 * k as f64 / 6.0).abs() <= dt / 2.0,
                "frame {k}: t = {t}"
            );
        }
        // Fewer steps than frames: no repeats.
        assert_eq!(frame_steps(3, 7), vec![0, 1, 2, 3]);
        assert_eq!(frame_steps(10, 1), vec![0]);
    }
}
