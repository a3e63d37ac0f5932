//! How far unfinished cases are and how long the rest takes: a case's step and time from its
//! newest checkpoint that passes its checksum (the one a resume would use), and the
//! wall-clock time a set of remaining cases takes on `jobs` workers (what `status` reports).

use super::{checkpoint, folder};
use std::path::Path;

/// Where an unfinished case stands, as its newest checkpoint says.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseProgress {
    pub step: u64,
    pub t: f64,
    pub t_end: f64,
}

impl CaseProgress {
    /// Fraction of the simulated time done, in [0, 1].
    pub fn fraction(&self) -> f64 {
        if self.t_end > 0.0 {
            (self.t / self.t_end).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

/// The progress of the case in folder `dir` (with end time `t_end`) from its newest
/// checkpoint that passes its checksum (a truncated or corrupted newer one is skipped, as a
/// resume skips it); `None` without one.
pub fn case_progress(dir: &Path, t_end: f64) -> Option<CaseProgress> {
    let (h, _) = checkpoint::load_latest(&folder::checkpoints_dir(dir)).0?;
    Some(CaseProgress {
        step: h["steps"].as_u64()?,
        t: h["time"].as_f64()?,
        t_end,
    })
}

/// Wall time of running tasks of the given durations on `jobs` workers, longest first, each
/// task to the worker that frees up first (the runner's order). It is at least the longest
/// task and at least the total over `jobs`.
pub fn makespan(durations: &[f64], jobs: usize) -> f64 {
    let mut d: Vec<f64> = durations.iter().copied().filter(|x| *x > 0.0).collect();
    d.sort_by(|a, b| b.total_cmp(a));
    let mut load = vec![0.0f64; jobs.max(1)];
    for x in d {
        let k = (0..load.len())
            .min_by(|&i, &j| load[i].total_cmp(&load[j]))
            .expect("at least one worker");
        load[k] += x;
    }
    load.into_iter().fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn makespan_is_list_scheduling_longest_first() {
        // 4 equal cases on 2 workers: two rounds
        assert_eq!(makespan(&[10.0; 4], 2), 20.0);
        // one long case dominates however many workers
        assert_eq!(makespan(&[100.0, 1.0, 1.0], 8), 100.0);
        // 5, 4, 3, 3, 3 on 2 workers: 5 | 4, then 5 | 7, 8 | 7, 8 | 10
        assert_eq!(makespan(&[3.0, 5.0, 3.0, 4.0, 3.0], 2), 10.0);
        assert_eq!(makespan(&[], 3), 0.0);
    }

    #[test]
    fn progress_is_read_from_the_newest_checkpoint_header() {
        let dir = std::env::temp_dir().join(format!("ibsweep-progress-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let ck = folder::checkpoints_dir(&dir);
        let a = [1.0, 2.0];
        checkpoint::save(
            &ck,
            100,
            &serde_json::json!({"steps": 100, "time": 0.01}),
            &[&a],
        )
        .unwrap();
        checkpoint::save(
            &ck,
            250,
            &serde_json::json!({"steps": 250, "time": 0.025}),
            &[&a],
        )
        .unwrap();
        let p = case_progress(&dir, 0.1).unwrap();
        assert_eq!(p.step, 250);
        assert_eq!(p.t, 0.025);
        assert!((p.fraction() - 0.25).abs() < 1e-12);
        assert!(case_progress(&dir.join("nothing"), 0.1).is_none());
        // a truncated newest checkpoint is not progress: the previous one is
        let newest = ck.join("ckpt-000000000250.bin");
        let bytes = std::fs::read(&newest).unwrap();
        std::fs::write(&newest, &bytes[..bytes.len() - 3]).unwrap();
        assert_eq!(case_progress(&dir, 0.1).unwrap().step, 100);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
