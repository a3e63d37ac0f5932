//! The observer of one case: samples every observable of SPEC §4 that applies to the scene
//! into time series, keeps the body shapes for the evolution figure, and reduces the series
//! to the one-row summary.

use crate::body::BodyKind;
use crate::body::contact::{self, TOUCH_FRACTION};
use crate::body::spacing::FLAG_ENERGY_FRACTION;
use crate::observe::flow::{flow_rate_split, u_profile_at_x};
use crate::observe::series::{OscillationCriteria, mean_over_last_fraction, oscillation_report};
use crate::observe::shape::percent_length_change;
use crate::observe::summary::{ShapeObservations, summarize};
use crate::observe::{flow, series, shape};
use crate::output::Row;
use crate::scene::SceneLayout;
use crate::sim::Simulation;
use crate::sim::snapshot::Named;
use polars::prelude::{Column, DataFrame};

/// Per-instant flow diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FlowSample {
    pub cfl: f64,
    pub max_u: f64,
    /// Membrane scene: flow below / above the membrane at its mid-section, and its height there.
    pub q_bottom: f64,
    pub q_top: f64,
    pub membrane_y: f64,
}

/// Time series of one case (parallel vectors), and shape frames.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recorder {
    pub times: Vec<f64>,
    pub steps: Vec<u64>,
    /// One series per observed filament (the layout's `filaments`).
    pub shapes: Vec<Vec<ShapeObservations>>,
    pub flow: Vec<FlowSample>,
    /// (time, centre-line points of every body) for the evolution figure.
    pub frames: Vec<(f64, Vec<Vec<[f64; 2]>>)>,
    /// Per sample: the smallest filament–filament and filament–wall gaps over every step since
    /// the previous sample (NaN where the scene has no such pair), so a crossing between two
    /// samples is not missed.
    pub gaps: Vec<[f64; 2]>,
    /// The same minima over the steps since the last sample.
    pub pending_gaps: [f64; 2],
    /// Per observed filament, per sample: what the spacing filter did over the steps since
    /// the previous sample ([`FILTER_NAMED`]: energy removed in sum and in the worst step,
    /// worst link-length change, worst length error before the filter) and the elastic
    /// energy at the sample.
    pub filter: Vec<Vec<[f64; 5]>>,
    /// The same over the steps since the last sample (the energy slot unused).
    pub pending_filter: Vec<[f64; 5]>,
}

/// Names of the [`Recorder::filter`] slots (time-series columns and checkpoint fields).
pub const FILTER_NAMED: [&str; 5] = [
    "filter_energy",
    "filter_step_energy",
    "filter_link_norm",
    "length_error_before_filter",
    "elastic_energy",
];

/// A checkpointed field of a sample: its name, how to read it and how to write it back
/// (one table, so a field cannot be saved without being restored).
type Field<T> = (&'static str, fn(&T) -> f64, fn(&mut T, f64));

/// The checkpointed fields of a shape sample.
const SHAPE_NAMED: [Field<ShapeObservations>; 12] = [
    ("t", |o| o.t, |o, x| o.t = x),
    (
        "length_error",
        |o| o.length_error,
        |o, x| o.length_error = x,
    ),
    ("d_ee", |o| o.d_ee, |o, x| o.d_ee = x),
    ("theta", |o| o.theta, |o, x| o.theta = x),
    ("beta_deg", |o| o.beta_deg, |o, x| o.beta_deg = x),
    (
        "beta_mid_deg",
        |o| o.beta_mid_deg,
        |o, x| o.beta_mid_deg = x,
    ),
    ("beta_at", |o| o.beta_at, |o, x| o.beta_at = x),
    ("centroid_x", |o| o.centroid_x, |o, x| o.centroid_x = x),
    ("centroid_y", |o| o.centroid_y, |o, x| o.centroid_y = x),
    ("tip_x", |o| o.tip_x, |o, x| o.tip_x = x),
    ("tip_y", |o| o.tip_y, |o, x| o.tip_y = x),
    (
        "curvature_sign_change",
        |o| f64::from(u8::from(o.curvature_sign_change)),
        |o, x| o.curvature_sign_change = x != 0.0,
    ),
];

/// The checkpointed fields of a flow sample.
const FLOW_NAMED: [Field<FlowSample>; 5] = [
    ("cfl", |f| f.cfl, |f, x| f.cfl = x),
    ("max_u", |f| f.max_u, |f, x| f.max_u = x),
    ("q_bottom", |f| f.q_bottom, |f, x| f.q_bottom = x),
    ("q_top", |f| f.q_top, |f, x| f.q_top = x),
    ("membrane_y", |f| f.membrane_y, |f, x| f.membrane_y = x),
];

impl Recorder {
    pub fn new(n_filaments: usize) -> Self {
        Recorder {
            shapes: vec![Vec::new(); n_filaments],
            pending_gaps: [f64::NAN; 2],
            filter: vec![Vec::new(); n_filaments],
            pending_filter: vec![[0.0; 5]; n_filaments],
            ..Default::default()
        }
    }

    /// Fold the current gaps into the minima since the last sample (call after every step).
    pub fn track(&mut self, sim: &Simulation, layout: &SceneLayout) {
        let g = gaps(sim, layout);
        self.pending_gaps = [
            self.pending_gaps[0].min(g[0]),
            self.pending_gaps[1].min(g[1]),
        ];
        for (p, &b) in self.pending_filter.iter_mut().zip(&layout.filaments) {
            let f = sim.bodies[b].filtered;
            p[0] += f.energy;
            p[1] = p[1].max(f.energy.abs());
            p[2] = p[2].max(f.link_norm);
            p[3] = p[3].max(f.length_error_before);
        }
    }

    /// Record one sample of `sim`.
    pub fn sample(&mut self, sim: &Simulation, layout: &SceneLayout) {
        let t = sim.time();
        let g = gaps(sim, layout);
        let p = std::mem::replace(&mut self.pending_gaps, [f64::NAN; 2]);
        self.gaps.push([p[0].min(g[0]), p[1].min(g[1])]);
        self.times.push(t);
        self.steps.push(sim.steps);
        for (k, (series, &b)) in self.shapes.iter_mut().zip(&layout.filaments).enumerate() {
            let body = &sim.bodies[b];
            let mut o = ShapeObservations::from_points(t, body.shape(), body.spacing());
            // the length error of the state before this step's spacing filter (issue 33)
            o.length_error = o.length_error.max(body.filtered.length_error_before);
            series.push(o);
            if let (Some(fs), Some(p)) = (self.filter.get_mut(k), self.pending_filter.get_mut(k)) {
                let mut done = std::mem::take(p);
                done[4] = body.current_energy();
                fs.push(done);
            }
        }
        let grid = &sim.grid;
        let mut f = FlowSample {
            cfl: crate::fluid::operators::cfl(grid, &sim.fluid_state.vel, sim.dt),
            max_u: sim
                .fluid_state
                .vel
                .u
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs())),
            ..Default::default()
        };
        if let (Some(x), Some(&b)) = (layout.membrane_section_x, layout.filaments.first()) {
            let pts = sim.bodies[b].shape();
            let y = membrane_height_at(pts, x);
            let (ys, u) = section_profile(sim, x);
            let (qb, qt) = flow_rate_split(&ys, &u, y, 0.0, grid.ly);
            f.q_bottom = qb;
            f.q_top = qt;
            f.membrane_y = y;
        }
        self.flow.push(f);
    }

    /// Keep the current shapes of all bodies as a frame of the evolution figure.
    pub fn frame(&mut self, sim: &Simulation) {
        self.frames.push((
            sim.time(),
            sim.bodies.iter().map(|b| b.shape().to_vec()).collect(),
        ));
    }

    /// Into named f64 arrays for a checkpoint (exact, NaN-safe; `rec.` prefix).
    pub fn to_named(&self, out: &mut Named) {
        let mut put = |k: &str, v: Vec<f64>| {
            out.insert(format!("rec.{k}"), v);
        };
        put("times", self.times.clone());
        put("steps", self.steps.iter().map(|&s| s as f64).collect());
        put("filaments", vec![self.shapes.len() as f64]);
        for (k, series) in self.shapes.iter().enumerate() {
            for (name, get, _) in SHAPE_NAMED {
                put(&format!("f{k}.{name}"), series.iter().map(get).collect());
            }
        }
        for (name, get, _) in FLOW_NAMED {
            put(&format!("flow.{name}"), self.flow.iter().map(get).collect());
        }
        // one stream: t, number of bodies, then per body its point count and points
        let mut frames = Vec::new();
        for (t, bodies) in &self.frames {
            frames.push(*t);
            frames.push(bodies.len() as f64);
            for pts in bodies {
                frames.push(pts.len() as f64);
                for p in pts {
                    frames.extend_from_slice(p);
                }
            }
        }
        put("frames", frames);
        put("gaps.body", self.gaps.iter().map(|g| g[0]).collect());
        put("gaps.wall", self.gaps.iter().map(|g| g[1]).collect());
        put("pending_gaps", self.pending_gaps.to_vec());
        for (k, (series, pending)) in self.filter.iter().zip(&self.pending_filter).enumerate() {
            for (j, name) in FILTER_NAMED.iter().enumerate() {
                put(
                    &format!("f{k}.{name}"),
                    series.iter().map(|x| x[j]).collect(),
                );
            }
            put(&format!("f{k}.pending_filter"), pending.to_vec());
        }
    }

    /// Inverse of [`Self::to_named`] for a case with `n_filaments`; on error, what is missing
    /// or does not fit.
    pub fn from_named(n_filaments: usize, a: &Named) -> Result<Self, String> {
        let get = |k: &str| -> Result<&Vec<f64>, String> {
            a.get(&format!("rec.{k}"))
                .ok_or_else(|| format!("it has no field rec.{k}"))
        };
        let times = get("times")?;
        let n = times.len();
        let sized = |k: &str, len: usize| -> Result<&Vec<f64>, String> {
            let v = get(k)?;
            if v.len() == len {
                Ok(v)
            } else {
                Err(format!(
                    "its field rec.{k} has {} values, not {len}",
                    v.len()
                ))
            }
        };
        if get("filaments")?.as_slice() != [n_filaments as f64] {
            return Err(format!("its recorder is not for {n_filaments} filament(s)"));
        }
        let mut r = Recorder::new(n_filaments);
        r.times = times.clone();
        r.steps = sized("steps", n)?.iter().map(|&s| s as u64).collect();
        for (k, series) in r.shapes.iter_mut().enumerate() {
            *series = vec![ShapeObservations::default(); n];
            for (name, _, set) in SHAPE_NAMED {
                let values = sized(&format!("f{k}.{name}"), n)?;
                for (o, &x) in series.iter_mut().zip(values) {
                    set(o, x);
                }
            }
        }
        r.flow = vec![FlowSample::default(); n];
        for (name, _, set) in FLOW_NAMED {
            for (f, &x) in r.flow.iter_mut().zip(sized(&format!("flow.{name}"), n)?) {
                set(f, x);
            }
        }
        let (body, wall) = (sized("gaps.body", n)?, sized("gaps.wall", n)?);
        r.gaps = body.iter().zip(wall).map(|(&b, &w)| [b, w]).collect();
        let pending = sized("pending_gaps", 2)?;
        r.pending_gaps = [pending[0], pending[1]];
        for k in 0..n_filaments {
            // checkpoints from before the filter's record: NaN (not measured) for the past
            r.filter[k] = vec![[f64::NAN; 5]; n];
            for (j, name) in FILTER_NAMED.iter().enumerate() {
                if let Ok(v) = sized(&format!("f{k}.{name}"), n) {
                    for (x, &y) in r.filter[k].iter_mut().zip(v) {
                        x[j] = y;
                    }
                }
            }
            if let Ok(p) = sized(&format!("f{k}.pending_filter"), 5) {
                r.pending_filter[k].copy_from_slice(p);
            }
        }
        let mut frames = get("frames")?.iter().copied();
        let short = || "its field rec.frames ends early".to_string();
        while let Some(t) = frames.next() {
            let nb = frames.next().ok_or_else(short)? as usize;
            let mut bodies = Vec::with_capacity(nb);
            for _ in 0..nb {
                let np = frames.next().ok_or_else(short)? as usize;
                let mut pts = Vec::with_capacity(np);
                for _ in 0..np {
                    let x = frames.next().ok_or_else(short)?;
                    let y = frames.next().ok_or_else(short)?;
                    pts.push([x, y]);
                }
                bodies.push(pts);
            }
            r.frames.push((t, bodies));
        }
        Ok(r)
    }

    /// Column prefix of filament `k` of `n`: "" for a single filament, "f1_", "f2_" otherwise.
    pub fn prefix(k: usize, n: usize) -> String {
        if n == 1 {
            String::new()
        } else {
            format!("f{}_", k + 1)
        }
    }

    /// The time-series table.
    pub fn table(&self, layout: &SceneLayout) -> anyhow::Result<DataFrame> {
        let mut t = vec![
            Column::new("t".into(), &self.times),
            Column::new(
                "step".into(),
                self.steps.iter().map(|&s| s as i64).collect::<Vec<_>>(),
            ),
        ];
        let mut add = |name: &str, v: Vec<f64>| t.push(Column::new(name.into(), v));
        let n = self.shapes.len();
        for (k, s) in self.shapes.iter().enumerate() {
            let p = Self::prefix(k, n);
            let theta_deg: Vec<f64> =
                series::unwrap_angles(&s.iter().map(|o| o.theta).collect::<Vec<_>>())
                    .iter()
                    .map(|x| x.to_degrees())
                    .collect();
            let col = |f: &dyn Fn(&ShapeObservations) -> f64| s.iter().map(f).collect::<Vec<f64>>();
            add(&format!("{p}length_error"), col(&|o| o.length_error));
            add(&format!("{p}d_ee"), col(&|o| o.d_ee));
            let alpha_deg = theta_deg.iter().map(|x| 90.0 - x).collect();
            add(&format!("{p}theta_deg"), theta_deg);
            add(&format!("{p}alpha_deg"), alpha_deg);
            add(&format!("{p}beta_deg"), col(&|o| o.beta_deg));
            add(&format!("{p}beta_mid_deg"), col(&|o| o.beta_mid_deg));
            add(&format!("{p}beta_at"), col(&|o| o.beta_at));
            add(&format!("{p}centroid_x"), col(&|o| o.centroid_x));
            add(&format!("{p}centroid_y"), col(&|o| o.centroid_y));
            add(&format!("{p}tip_x"), col(&|o| o.tip_x));
            add(&format!("{p}tip_y"), col(&|o| o.tip_y));
            if let Some(fs) = self.filter.get(k).filter(|fs| fs.len() == s.len()) {
                for (j, name) in FILTER_NAMED.iter().enumerate() {
                    add(&format!("{p}{name}"), fs.iter().map(|x| x[j]).collect());
                }
            }
        }
        if n == 2 {
            let sep = self.shapes[0].iter().zip(&self.shapes[1]);
            add(
                "separation",
                sep.map(|(a, b)| centroid_distance(a, b)).collect(),
            );
        }
        if n >= 2 {
            add("min_body_gap", self.gaps.iter().map(|g| g[0]).collect());
        }
        if n >= 1 {
            add("min_wall_gap", self.gaps.iter().map(|g| g[1]).collect());
        }
        let flow = |f: fn(&FlowSample) -> f64| self.flow.iter().map(f).collect::<Vec<f64>>();
        add("cfl", flow(|f| f.cfl));
        add("max_u", flow(|f| f.max_u));
        if layout.membrane_section_x.is_some() {
            add("q_bottom", flow(|f| f.q_bottom));
            add("q_top", flow(|f| f.q_top));
            add("membrane_y_mid", flow(|f| f.membrane_y));
        }
        Ok(DataFrame::new_infer_height(t)?)
    }

    /// Scalar observables for the summary row.
    pub fn summary(&self, sim: &Simulation, layout: &SceneLayout, row: &mut Row) {
        let n = self.shapes.len();
        for (k, s) in self.shapes.iter().enumerate() {
            let p = Self::prefix(k, n);
            let body = &sim.bodies[layout.filaments[k]];
            let length = match &body.kind {
                BodyKind::Filament(f) => f.reference_length(),
                BodyKind::Wall(_) => f64::NAN,
            };
            let fs = summarize(s, length);
            row.set(&format!("{p}min_beta_deg"), fs.min_beta_deg);
            row.set(&format!("{p}min_beta_mid_deg"), fs.min_beta_mid_deg);
            row.set(&format!("{p}min_beta_at"), fs.min_beta_at);
            row.set(&format!("{p}orbit_class"), fs.orbit_class.clone());
            row.set(&format!("{p}contraction"), fs.fractional_contraction);
            row.set(&format!("{p}min_d_ee"), fs.min_d_ee);
            row.set(&format!("{p}tumbling_half_turns"), fs.half_turns);
            row.set(&format!("{p}full_rotations"), fs.full_rotations);
            row.set(&format!("{p}complete_rotations"), fs.complete_rotations);
            row.set(&format!("{p}t_sb"), fs.t_sb);
            row.set(&format!("{p}t_p"), fs.t_p);
            row.set(&format!("{p}t_d"), fs.t_d);
            row.set(&format!("{p}t_r"), fs.t_r);
            row.set(
                &format!("{p}max_length_error_pct"),
                100.0 * fs.max_length_error,
            );
            self.filter_summary(k, &p, row);
            row.set(
                &format!("{p}final_length_error_pct"),
                100.0 * s.last().map_or(f64::NAN, |o| o.length_error),
            );
            row.set(&format!("{p}x_displacement"), fs.x_displacement);
            row.set(&format!("{p}y_displacement"), fs.y_displacement);
            row.set(&format!("{p}final_theta_deg"), fs.final_theta_deg);
            row.set(&format!("{p}final_alpha_deg"), fs.final_alpha_deg);
            row.set(
                &format!("{p}length_change_pct"),
                percent_length_change(body.shape(), length),
            );
            // tethered filaments: angle statistics of the end-to-end vector
            let theta: Vec<f64> =
                series::unwrap_angles(&s.iter().map(|o| o.theta).collect::<Vec<_>>())
                    .iter()
                    .map(|x| x.to_degrees())
                    .collect();
            row.set(&format!("{p}min_theta_deg"), series::min_angle(&theta));
            row.set(
                &format!("{p}mean_theta_deg"),
                series::mean_angle(&self.times, &theta),
            );
            let d_ee: Vec<f64> = s.iter().map(|o| o.d_ee).collect();
            row.set(
                &format!("{p}mean_d_ee"),
                series::time_weighted_mean(&self.times, &d_ee),
            );
        }
        let flagged = (0..n).any(|k| self.filter_fraction(k) > FLAG_ENERGY_FRACTION);
        row.set("filter_flagged", flagged);
        if n == 2 {
            let a = sim.bodies[layout.filaments[0]].shape();
            let b = sim.bodies[layout.filaments[1]].shape();
            row.set("final_separation", shape::separation(a, b));
        }
        if n >= 2 {
            let g = self.gaps.iter().map(|g| g[0]).fold(f64::NAN, f64::min);
            row.set("min_body_gap", g);
            if let Some(r) = layout.contact_range {
                // null when no gap was measured
                row.set(
                    "bodies_touched",
                    (!g.is_nan()).then_some(g < TOUCH_FRACTION * r),
                );
            }
        }
        if n >= 1 {
            let g = self.gaps.iter().map(|g| g[1]).fold(f64::NAN, f64::min);
            row.set("min_wall_gap", g);
        }
        if layout.membrane_section_x.is_some() {
            let qb: Vec<f64> = self.flow.iter().map(|f| f.q_bottom).collect();
            let qt: Vec<f64> = self.flow.iter().map(|f| f.q_top).collect();
            let mb = mean_over_last_fraction(&self.times, &qb, 0.25);
            let mt = mean_over_last_fraction(&self.times, &qt, 0.25);
            row.set("q_bottom", mb);
            row.set("q_top", mt);
            row.set("flow_rate_ratio", mb / mt);
            let y: Vec<f64> = self.flow.iter().map(|f| f.membrane_y).collect();
            let rep = oscillation_report(&self.times, &y, &OscillationCriteria::default());
            row.set("self_excited", rep.oscillating);
            row.set("oscillation_rel_amplitude", rep.relative_amplitude);
        }
        if !layout.profile_stations.is_empty() {
            for (name, x) in &layout.profile_stations {
                let (_, u) = u_profile_at_x(&sim.grid, &sim.fluid_state.vel.u, *x);
                row.set(&format!("max_u_{name}"), flow::max_velocity(&u));
            }
        }
        row.set("max_u", self.flow.last().map_or(f64::NAN, |f| f.max_u));
        row.set(
            "max_cfl",
            self.flow.iter().fold(0.0f64, |m, f| m.max(f.cfl)),
        );
    }
}

/// The smallest filament–filament gap and filament–wall gap (channel walls and target-point
/// walls) of `sim` now; NaN where the scene has no such pair.
pub fn gaps(sim: &Simulation, layout: &SceneLayout) -> [f64; 2] {
    let lx = sim.grid.lx;
    let fil: Vec<&[[f64; 2]]> = layout
        .filaments
        .iter()
        .map(|&k| sim.bodies[k].shape())
        .collect();
    let body = if fil.len() >= 2 {
        contact::min_pair_gap(&fil, lx)
    } else {
        f64::NAN
    };
    let mut wall = f64::NAN;
    for f in &fil {
        wall = wall.min(contact::channel_wall_gap(f, sim.grid.ly));
        for w in sim.bodies.iter().filter(|b| b.is_wall()) {
            wall = wall.min(contact::polyline_gap(f, &w.points, lx));
        }
    }
    [body, wall]
}

/// The x-velocity profile across the channel at `x`, at the grid's cell-centre heights: the
/// fluid's, or with the grid-free `stokeslet` scheme (whose fluid state is the initial flow)
/// the blobs' velocity there ([`crate::stepper::stokeslet::velocity_at`]; NaN if it cannot
/// be evaluated, so the flow rates say so rather than report the initial flow's).
pub fn section_profile(sim: &Simulation, x: f64) -> (Vec<f64>, Vec<f64>) {
    let grid = &sim.grid;
    if sim.scheme != crate::stepper::Scheme::Stokeslet {
        return u_profile_at_x(grid, &sim.fluid_state.vel.u, x);
    }
    let ys: Vec<f64> = (0..grid.ny).map(|j| (j as f64 + 0.5) * grid.hy).collect();
    let field: Vec<f64> = ys.iter().flat_map(|&y| [x, y]).collect();
    let u = match crate::stepper::stokeslet::velocity_at(sim, &field) {
        Ok(v) => v.iter().step_by(2).copied().collect(),
        Err(_) => vec![f64::NAN; ys.len()],
    };
    (ys, u)
}

/// Height of a membrane polyline at abscissa `x` (linear between the points that bracket
/// it; the nearest end's height outside).
pub fn membrane_height_at(points: &[[f64; 2]], x: f64) -> f64 {
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (lo, hi) = if a[0] <= b[0] { (a, b) } else { (b, a) };
        if x >= lo[0] && x <= hi[0] {
            let s = if hi[0] > lo[0] {
                (x - lo[0]) / (hi[0] - lo[0])
            } else {
                0.5
            };
            return lo[1] + s * (hi[1] - lo[1]);
        }
    }
    let nearest = points
        .iter()
        .min_by(|a, b| (a[0] - x).abs().total_cmp(&(b[0] - x).abs()))
        .expect("membrane has points");
    nearest[1]
}

impl Recorder {
    /// Elastic energy the spacing filter removed from filament `k` over the run, as a
    /// fraction of the largest elastic energy it had at a sample (0 without filtering, NaN
    /// with no energy).
    pub fn filter_fraction(&self, k: usize) -> f64 {
        let Some(fs) = self.filter.get(k) else {
            return 0.0;
        };
        let removed: f64 = fs.iter().map(|x| x[0]).filter(|x| x.is_finite()).sum();
        let top = fs.iter().map(|x| x[4]).fold(0.0f64, f64::max);
        if removed == 0.0 { 0.0 } else { removed / top }
    }

    /// The summary maxima of what the spacing filter did to filament `k` (prefix `p`), and
    /// the length error before it: `max_length_error_pct` is the larger of the samples' (also
    /// before the filter) and the worst step's.
    fn filter_summary(&self, k: usize, p: &str, row: &mut Row) {
        let Some(fs) = self.filter.get(k) else {
            return;
        };
        let max = |j: usize| fs.iter().map(|x| x[j]).fold(0.0f64, f64::max);
        row.set(&format!("{p}max_filter_step_energy"), max(1));
        row.set(&format!("{p}max_filter_link_norm"), max(2));
        row.set(
            &format!("{p}filter_energy_total"),
            fs.iter()
                .map(|x| x[0])
                .filter(|x| x.is_finite())
                .sum::<f64>(),
        );
        row.set(
            &format!("{p}filter_energy_fraction"),
            self.filter_fraction(k),
        );
        let sampled = self.shapes[k]
            .iter()
            .map(|o| o.length_error)
            .fold(0.0f64, f64::max);
        row.set(
            &format!("{p}max_length_error_pct"),
            100.0 * sampled.max(max(3)),
        );
    }

    /// Time-at-angle distribution φ(θ) of every filament's unwrapped orientation, in 5° bins
    /// spanning the range all filaments visited (fraction of the run's time per bin).
    pub fn angle_distribution(&self) -> anyhow::Result<Option<DataFrame>> {
        if self.shapes.is_empty() || self.times.len() < 2 {
            return Ok(None);
        }
        let thetas: Vec<Vec<f64>> = self
            .shapes
            .iter()
            .map(|s| {
                series::unwrap_angles(&s.iter().map(|o| o.theta).collect::<Vec<_>>())
                    .iter()
                    .map(|x| x.to_degrees())
                    .collect()
            })
            .collect();
        let all = thetas.iter().flatten().copied().filter(|x| x.is_finite());
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        if !(lo.is_finite() && hi.is_finite()) {
            return Ok(None);
        }
        let width = 5.0;
        let start = (lo / width).floor() * width;
        let bins = (((hi - start) / width).floor() as usize + 1).max(1);
        let edges: Vec<f64> = (0..=bins).map(|k| start + k as f64 * width).collect();
        let mut t = vec![
            Column::new("theta_lo_deg".into(), &edges[..bins]),
            Column::new("theta_hi_deg".into(), &edges[1..]),
        ];
        let n = thetas.len();
        for (k, th) in thetas.iter().enumerate() {
            let frac = series::time_at_angle_distribution(&self.times, th, &edges);
            t.push(Column::new(
                format!("{}fraction", Self::prefix(k, n)).into(),
                frac,
            ));
        }
        Ok(Some(DataFrame::new_infer_height(t)?))
    }
}

/// Velocity profiles u(y) at the layout's stations (wavy channel), at the current time.
pub fn profiles(sim: &Simulation, layout: &SceneLayout) -> anyhow::Result<Option<DataFrame>> {
    if layout.profile_stations.is_empty() {
        return Ok(None);
    }
    let mut t = Vec::new();
    for (name, x) in &layout.profile_stations {
        let (ys, u) = u_profile_at_x(&sim.grid, &sim.fluid_state.vel.u, *x);
        if t.is_empty() {
            t.push(Column::new("y".into(), ys));
        }
        t.push(Column::new(format!("u_{name}").into(), u));
    }
    Ok(Some(DataFrame::new_infer_height(t)?))
}

/// Distance between the centroids of two shapes.
fn centroid_distance(a: &ShapeObservations, b: &ShapeObservations) -> f64 {
    ((a.centroid_x - b.centroid_x).powi(2) + (a.centroid_y - b.centroid_y).powi(2)).sqrt()
}
