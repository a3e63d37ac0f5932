//! All solver state of a [`Simulation`] as named fields — fluid, clock, body points, the
//! implicit schemes' counters and preconditioner — and its named arrays for a checkpoint.
//! Restoring a snapshot and stepping on is bitwise the uninterrupted run.

use super::Simulation;
use crate::stepper::implicit::{CacheSnapshot, ImplicitStats, cache_fits, restore_cache};
use std::collections::BTreeMap;

/// Everything that evolves in a simulation (the rest is rebuilt from the case).
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub time: f64,
    pub steps: u64,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub p: Vec<f64>,
    /// Every body's points (satellites included), in body order.
    pub body_points: Vec<Vec<[f64; 2]>>,
    pub implicit_stats: ImplicitStats,
    /// The implicit schemes' preconditioner, once built.
    pub implicit_cache: Option<CacheSnapshot>,
}

/// Named f64 arrays (a checkpoint's contents).
pub type Named = BTreeMap<String, Vec<f64>>;

impl Simulation {
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            time: self.fluid_state.time,
            steps: self.steps,
            u: self.fluid_state.vel.u.clone(),
            v: self.fluid_state.vel.v.clone(),
            p: self.fluid_state.p.clone(),
            body_points: self.bodies.iter().map(|b| b.points.clone()).collect(),
            implicit_stats: self.implicit_stats,
            implicit_cache: self.work.implicit.as_ref().map(|c| c.snapshot()),
        }
    }

    /// Whether `s` fits this simulation: its grid, bodies and (implicit schemes) dt and
    /// filament points.
    pub fn snapshot_fits(&self, s: &Snapshot) -> Result<(), String> {
        let fs = &self.fluid_state;
        if s.u.len() != fs.vel.u.len() || s.v.len() != fs.vel.v.len() || s.p.len() != fs.p.len() {
            return Err("its fluid arrays do not fit this case's grid".into());
        }
        if s.body_points.len() != self.bodies.len()
            || self
                .bodies
                .iter()
                .zip(&s.body_points)
                .any(|(b, pts)| b.points.len() != pts.len())
        {
            return Err("its bodies do not fit this case's bodies".into());
        }
        match &s.implicit_cache {
            Some(c) => cache_fits(self, c),
            None => Ok(()),
        }
    }

    /// Put `s` into this simulation if it [fits](Self::snapshot_fits); on an error nothing
    /// is changed.
    pub fn restore(&mut self, s: &Snapshot) -> Result<(), String> {
        self.snapshot_fits(s)?;
        self.fluid_state.time = s.time;
        self.steps = s.steps;
        self.fluid_state.vel.u.copy_from_slice(&s.u);
        self.fluid_state.vel.v.copy_from_slice(&s.v);
        self.fluid_state.p.copy_from_slice(&s.p);
        for (b, pts) in self.bodies.iter_mut().zip(&s.body_points) {
            b.points.copy_from_slice(pts);
        }
        self.implicit_stats = s.implicit_stats;
        // last, as before any snapshot existed: the rebuild reads the restored model
        match &s.implicit_cache {
            Some(c) => restore_cache(self, c),
            None => {
                self.work.implicit = None;
                Ok(())
            }
        }
    }
}

fn flat(points: &[[f64; 2]]) -> Vec<f64> {
    points.iter().flat_map(|p| [p[0], p[1]]).collect()
}

/// The implicit solve's past ΔX (newest first), stored end to end; a checkpoint written before
/// the history existed holds the last ΔX alone as `last_dx`.
fn past_dx(a: &Named, n2: usize) -> Result<Vec<Vec<f64>>, String> {
    let (flat, name) = match a.get("sim.implicit.cache.past_dx") {
        Some(f) => (f, "past_dx"),
        None => match a.get("sim.implicit.cache.last_dx") {
            Some(f) => (f, "last_dx"),
            None => return Err("it has no field sim.implicit.cache.past_dx".into()),
        },
    };
    if flat.is_empty() {
        return Ok(Vec::new());
    }
    if n2 == 0 || flat.len() % n2 != 0 {
        return Err(format!(
            "its field sim.implicit.cache.{name} does not fit sim.implicit.cache.xn"
        ));
    }
    Ok(flat.chunks_exact(n2).map(<[f64]>::to_vec).collect())
}

impl Snapshot {
    /// The snapshot as named arrays (`sim.` prefix; counters travel as exact f64).
    pub fn to_named(&self, out: &mut Named) {
        let mut put = |k: &str, v: Vec<f64>| {
            out.insert(format!("sim.{k}"), v);
        };
        put("time", vec![self.time]);
        put("steps", vec![self.steps as f64]);
        put("fluid.u", self.u.clone());
        put("fluid.v", self.v.clone());
        put("fluid.p", self.p.clone());
        put("bodies", vec![self.body_points.len() as f64]);
        for (k, pts) in self.body_points.iter().enumerate() {
            put(&format!("body.{k}.points"), flat(pts));
        }
        let st = &self.implicit_stats;
        put("implicit.solves", vec![st.solves as f64]);
        put("implicit.iterations", vec![st.iterations as f64]);
        put("implicit.max_iterations", vec![st.max_iterations as f64]);
        put("implicit.builds", vec![st.builds as f64]);
        if let Some(c) = &self.implicit_cache {
            put("implicit.cache.dt", vec![c.dt]);
            put("implicit.cache.theta", vec![c.theta]);
            put("implicit.cache.stale", vec![f64::from(u8::from(c.stale))]);
            put("implicit.cache.age", vec![c.age as f64]);
            put(
                "implicit.cache.iterations_since_build",
                vec![c.iterations_since_build as f64],
            );
            put("implicit.cache.xn", c.xn.clone());
            put("implicit.cache.mid", c.mid.clone());
            put("implicit.cache.past_dx", c.past_dx.concat());
        }
    }

    /// Inverse of [`Self::to_named`]; the name of the first missing or malformed field on error.
    pub fn from_named(a: &Named) -> Result<Snapshot, String> {
        let get = |k: &str| -> Result<&Vec<f64>, String> {
            a.get(&format!("sim.{k}"))
                .ok_or_else(|| format!("it has no field sim.{k}"))
        };
        let scalar = |k: &str| -> Result<f64, String> {
            match get(k)?.as_slice() {
                [x] => Ok(*x),
                _ => Err(format!("its field sim.{k} is not one number")),
            }
        };
        let count = |k: &str| scalar(k).map(|x| x as u64);
        let nb = count("bodies")? as usize;
        let mut body_points = Vec::with_capacity(nb);
        for k in 0..nb {
            let name = format!("body.{k}.points");
            let flat = get(&name)?;
            if flat.len() % 2 != 0 {
                return Err(format!("its field sim.{name} has an odd length"));
            }
            body_points.push(flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect());
        }
        let implicit_cache = if a.contains_key("sim.implicit.cache.dt") {
            Some(CacheSnapshot {
                dt: scalar("implicit.cache.dt")?,
                theta: scalar("implicit.cache.theta")?,
                stale: scalar("implicit.cache.stale")? != 0.0,
                age: count("implicit.cache.age")?,
                iterations_since_build: count("implicit.cache.iterations_since_build")?,
                xn: get("implicit.cache.xn")?.clone(),
                mid: get("implicit.cache.mid")?.clone(),
                past_dx: past_dx(a, get("implicit.cache.xn")?.len())?,
            })
        } else {
            None
        };
        Ok(Snapshot {
            time: scalar("time")?,
            steps: count("steps")?,
            u: get("fluid.u")?.clone(),
            v: get("fluid.v")?.clone(),
            p: get("fluid.p")?.clone(),
            body_points,
            implicit_stats: ImplicitStats {
                solves: count("implicit.solves")?,
                iterations: count("implicit.iterations")?,
                max_iterations: count("implicit.max_iterations")? as usize,
                builds: count("implicit.builds")?,
            },
            implicit_cache,
        })
    }
}
