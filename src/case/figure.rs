//! The case's "evolution" figure (body shapes at a few times, zoomed to the bodies, one
//! panel per frame) and the steps at which its frames are taken.

use super::CaseSpec;
use super::recorder::Recorder;
use crate::body::BodyKind;
use crate::scene::Built;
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
    let title = crate::plot::titles::case_title(&spec.scene, &spec.params);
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
