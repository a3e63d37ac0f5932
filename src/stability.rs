//! Stability maps: run a scene briefly at every point of a dt × Ks × Kb (× scheme) grid and
//! record whether the step stayed stable, and if not which quantity failed and when.
//!
//! The explicit elastic force is stable while `dt < dt*`, and the model used to compare
//! with the measured boundary is the overdamped (viscous) estimate
//!
//! ```text
//! dt* = C · μ / (4·Ks/ds + 16·Kb/ds³),   μ = 1/Re
//! ```
//!
//! A point displaced by δ feels a restoring force k·δ with k the largest eigenvalue of the
//! discrete force Jacobian (≈ 4Ks/ds stretching, ≈ 16Kb/ds³ bending); the fluid moves it back
//! at U ≈ k·δ·m with a mobility m ∝ 1/μ, and forward Euler on δ' = −k·m·δ is stable for
//! dt < 2/(k·m). The constant C (mobility × 2, set by the kernel width and how much of the
//! stiffest, sub-grid mode the grid sees) is fitted from the measured boundary.

use crate::case::CaseSpec;
use crate::scene::Params;
use crate::sim::{End, Run};
use rayon::prelude::*;
use std::time::Instant;

/// One point of the map.
#[derive(Clone, Debug)]
pub struct Point {
    pub scheme: String,
    pub dt: f64,
    pub ks: f64,
    pub kb: f64,
    pub stable: bool,
    /// "stable", or the failed quantity ("cfl", "length_error", "non_finite:…", "config").
    pub mode: String,
    pub fail_time: f64,
    pub fail_step: u64,
    pub steps: u64,
    pub max_length_error: f64,
    pub wall_seconds: f64,
    /// The viscous estimate dt* with C = 1 (see the module docs).
    pub dt_estimate_c1: f64,
}

/// The estimate `μ/(4Ks/ds + 16Kb/ds³)` (C = 1) for the smallest filament spacing of the case
/// (34.05Kb/ds³ with the trapezoid end terms,
/// [`crate::body::Filament::bending_eigenvalue_factor`]).
pub fn dt_estimate_c1(spec: &CaseSpec) -> f64 {
    let Ok(b) = spec.build() else { return f64::NAN };
    let re = spec.params.f64("Re").unwrap_or(f64::NAN);
    b.sim
        .bodies
        .iter()
        .filter_map(|body| body.as_filament())
        .map(|f| {
            (1.0 / re) / (4.0 * f.ks / f.ds + f.bending_eigenvalue_factor() * f.kb / f.ds.powi(3))
        })
        .fold(f64::INFINITY, f64::min)
}

/// Run one point for `steps` steps (or to the scene's t_end if sooner).
pub fn run_point(
    base: &Params,
    scene: &str,
    scheme: &str,
    dt: f64,
    ks: f64,
    kb: f64,
    steps: u64,
) -> Point {
    let mut p = base.clone();
    let t_end = p.f64("t_end").unwrap_or(1.0).min(steps as f64 * dt);
    let applied = (|| {
        p.set_dt(dt)?;
        p.set("Ks", ks)?;
        p.set("Kb", kb)?;
        p.set("scheme", scheme)?;
        p.set("t_end", t_end)
    })();
    let spec = CaseSpec {
        scene: scene.into(),
        params: p,
    };
    let mut point = Point {
        scheme: scheme.into(),
        dt,
        ks,
        kb,
        stable: false,
        mode: String::new(),
        fail_time: f64::NAN,
        fail_step: 0,
        steps: 0,
        max_length_error: 0.0,
        wall_seconds: 0.0,
        dt_estimate_c1: dt_estimate_c1(&spec),
    };
    let mut built = match applied.and_then(|_| spec.build()) {
        Ok(b) => b,
        Err(e) => {
            point.mode = format!("config: {e}");
            return point;
        }
    };
    let total = spec.total_steps().unwrap_or(0);
    let t0 = Instant::now();
    // the guard is the run's only callback: it stops the run and keeps the length error
    let report = match Run::new(total).run(&mut built.sim, &mut ()) {
        Ok(r) => r,
        Err(e) => {
            point.mode = format!("error: {e:#}");
            return point;
        }
    };
    point.max_length_error = report.max_length_error;
    match report.end {
        End::Unstable(e) => {
            point.mode = e.quantity();
            point.fail_time = e.time();
            point.fail_step = built.sim.steps;
        }
        _ => {
            point.stable = true;
            point.mode = "stable".into();
        }
    }
    point.steps = built.sim.steps;
    point.wall_seconds = t0.elapsed().as_secs_f64();
    point
}

/// Run the whole map (points in parallel on `jobs` threads).
#[allow(clippy::too_many_arguments)]
pub fn run_map(
    base: &Params,
    scene: &str,
    schemes: &[String],
    dts: &[f64],
    kss: &[f64],
    kbs: &[f64],
    steps: u64,
    jobs: usize,
) -> Vec<Point> {
    let mut grid = Vec::new();
    for s in schemes {
        for &kb in kbs {
            for &ks in kss {
                for &dt in dts {
                    grid.push((s.clone(), dt, ks, kb));
                }
            }
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .expect("thread pool");
    pool.install(|| {
        grid.par_iter()
            .map(|(s, dt, ks, kb)| {
                crate::fluid::tasks::serial(|| run_point(base, scene, s, *dt, *ks, *kb, steps))
            })
            .collect()
    })
}

/// Largest stable dt for each (scheme, Ks, Kb), if any point was stable and every smaller
/// dt also was.
pub fn boundary(points: &[Point]) -> Vec<(String, f64, f64, Option<f64>, f64)> {
    let mut keys: Vec<(String, f64, f64)> = points
        .iter()
        .map(|p| (p.scheme.clone(), p.ks, p.kb))
        .collect();
    keys.sort_by(|a, b| {
        a.0.cmp(&b.0)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.total_cmp(&b.2))
    });
    keys.dedup();
    keys.into_iter()
        .map(|(s, ks, kb)| {
            let mut pts: Vec<&Point> = points
                .iter()
                .filter(|p| p.scheme == s && p.ks == ks && p.kb == kb)
                .collect();
            pts.sort_by(|a, b| a.dt.total_cmp(&b.dt));
            let mut best = None;
            for p in &pts {
                if p.stable {
                    best = Some(p.dt);
                } else {
                    break;
                }
            }
            let est = pts.first().map_or(f64::NAN, |p| p.dt_estimate_c1);
            (s, ks, kb, best, est)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::scene;

    #[test]
    fn explicit_map_finds_a_boundary_between_small_and_huge_dt() {
        let mut p = scene("free_filament_shear").unwrap().defaults;
        p.apply_text(&[
            "nx=64".into(),
            "ny=16".into(),
            "N=10".into(),
            "L=0.2".into(),
            "kernel=peskin".into(),
            "kernel_sigma=0".into(),
        ])
        .unwrap();
        let pts = run_map(
            &p,
            "free_filament_shear",
            &["explicit".into()],
            &[1e-4, 1e-1],
            &[5000.0],
            &[1.0],
            40,
            2,
        );
        assert_eq!(pts.len(), 2);
        assert!(pts[0].stable, "dt = 1e-4 should be stable: {:?}", pts[0]);
        assert!(!pts[1].stable, "dt = 0.1 must blow up: {:?}", pts[1]);
        assert_ne!(pts[1].mode, "stable");
        let b = boundary(&pts);
        assert_eq!(b[0].3, Some(1e-4));
        assert!(b[0].4 > 0.0 && b[0].4.is_finite());
    }
}
