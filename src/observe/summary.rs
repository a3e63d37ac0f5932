//! The per-instant record of a free or tethered filament, [`ShapeObservations`], and its
//! reduction over a run to the scalars the campaigns store, [`FilamentSummary`].

use serde::{Deserialize, Serialize};

use super::classify::OrbitClass;
use super::series::{
    complete_rotations, deformation_time, fractional_contraction, full_rotations, recurrence_time,
    symmetry_break_time, tumbling_half_turns, turning_point_time,
};
use super::shape::{
    centroid, curvature_sign_change, end_to_end, exterior_angle_mid, exterior_angle_min,
    length_error, orientation, tip,
};
use super::{nan_max, nan_min};

/// What an observer records about one filament at one instant. Lengths are in the scene's
/// (dimensionless) length unit, times in its time unit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ShapeObservations {
    /// Simulation time.
    pub t: f64,
    /// Length error ε (eq. 4.23 without ×100): a fraction, 0.01 = 1 %.
    pub length_error: f64,
    /// End-to-end distance d_ee (length).
    pub d_ee: f64,
    /// Orientation θ of the end-to-end vector (last − first point) to +x, radians in
    /// (−π, π], wrapped; [`summarize`] unwraps the series.
    pub theta: f64,
    /// Smallest exterior angle β along the filament, degrees in [0, 180]
    /// ([`exterior_angle_min`]); what the orbit class and t_sb use.
    pub beta_deg: f64,
    /// Exterior angle β at the arc-length midpoint ([`exterior_angle_mid`]), the thesis's β.
    pub beta_mid_deg: f64,
    /// Arc-length fraction (0 … 1 from the first point) where `beta_deg` occurs.
    pub beta_at: f64,
    /// Centroid x (length).
    pub centroid_x: f64,
    /// Centroid y (length).
    pub centroid_y: f64,
    /// Tip (last point) x (length); the free end of a filament tethered at its first point.
    pub tip_x: f64,
    /// Tip (last point) y (length).
    pub tip_y: f64,
    /// Whether the signed curvature changes sign along the shape ([`curvature_sign_change`]);
    /// kept per instant because the orbit class needs it at the instant of minimum β.
    pub curvature_sign_change: bool,
}

impl ShapeObservations {
    /// Measures one snapshot: `points` in arc-length order, `ds` the reference spacing
    /// L/(N − 1) used by the length error.
    pub fn from_points(t: f64, points: &[[f64; 2]], ds: f64) -> Self {
        let c = centroid(points);
        let tip_point = tip(points);
        let (beta_deg, beta_at) = exterior_angle_min(points);
        ShapeObservations {
            t,
            length_error: length_error(points, ds),
            d_ee: end_to_end(points),
            theta: orientation(points),
            beta_deg,
            beta_mid_deg: exterior_angle_mid(points),
            beta_at,
            centroid_x: c[0],
            centroid_y: c[1],
            tip_x: tip_point[0],
            tip_y: tip_point[1],
            curvature_sign_change: curvature_sign_change(points),
        }
    }
}

/// The scalars of one filament over a run (SPEC §4). Angles are degrees, lengths in the
/// scene's length unit, times in its time unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FilamentSummary {
    /// Minimum over all records of the smallest exterior angle along the filament, degrees.
    pub min_beta_deg: f64,
    /// Minimum over all records of the mid-point exterior angle (the thesis's β), degrees.
    pub min_beta_mid_deg: f64,
    /// Arc-length fraction where `min_beta_deg` occurred (NaN with no records).
    pub min_beta_at: f64,
    /// [`OrbitClass`] name from `min_beta_deg` and the curvature sign change of the record
    /// at that minimum: "rigid", "springy", "C", "S" or "complex" ("" with no records).
    pub orbit_class: String,
    /// 1 − min d_ee / L, dimensionless.
    pub fractional_contraction: f64,
    /// Minimum end-to-end distance (length).
    pub min_d_ee: f64,
    /// Tumbling count: half-turns, i.e. passages of the unwrapped θ through the vertical
    /// ([`tumbling_half_turns`], 5° dead band). One full rotation is two half-turns.
    pub half_turns: u32,
    /// Net rotation |θ_end − θ_0| / 360° of the unwrapped angle, in turns (fractional).
    pub full_rotations: f64,
    /// ⌊full_rotations⌋: complete net rotations.
    pub complete_rotations: u32,
    /// Symmetry-breakage time t_sb: first time β < 175°; `None` if never.
    pub t_sb: Option<f64>,
    /// Turning-point time t_p: time of the minimum d_ee.
    pub t_p: Option<f64>,
    /// Deformation time t_d = t_p − t_sb; `None` if either is missing.
    pub t_d: Option<f64>,
    /// Recurrence time t_r: mean gap between successive d_ee minima of prominence ≥ 0.05 L;
    /// `None` with fewer than two.
    pub t_r: Option<f64>,
    /// Maximum length error ε over the run, a fraction (0.01 = 1 %).
    pub max_length_error: f64,
    /// Centroid migration in x: final centroid x − initial centroid x (length).
    pub x_displacement: f64,
    /// Centroid migration in y: final centroid y − initial centroid y (length).
    pub y_displacement: f64,
    /// Final orientation θ to the horizontal, degrees in (−180, 180].
    pub final_theta_deg: f64,
    /// Final angle to the vertical α = 90° − θ, degrees.
    pub final_alpha_deg: f64,
}

/// Reduces a run's records (in time order) of one filament of length `length` to its
/// [`FilamentSummary`]. With no records every float is NaN, counts are 0, times `None` and
/// `orbit_class` is "".
pub fn summarize(records: &[ShapeObservations], length: f64) -> FilamentSummary {
    let times: Vec<f64> = records.iter().map(|r| r.t).collect();
    let d_ee: Vec<f64> = records.iter().map(|r| r.d_ee).collect();
    let theta: Vec<f64> = records.iter().map(|r| r.theta).collect();
    let beta: Vec<f64> = records.iter().map(|r| r.beta_deg).collect();

    let min_beta_deg = nan_min(beta.iter().copied());
    // The record of minimum β decides C vs S (first one if tied).
    let most_bent = records
        .iter()
        .filter(|r| !r.beta_deg.is_nan())
        .min_by(|a, b| a.beta_deg.total_cmp(&b.beta_deg));
    let orbit_class = if records.is_empty() {
        String::new()
    } else {
        let s_shape = most_bent.is_some_and(|r| r.curvature_sign_change);
        OrbitClass::classify(min_beta_deg, s_shape).to_string()
    };

    let t_sb = symmetry_break_time(&times, &beta);
    let t_p = turning_point_time(&times, &d_ee);
    let (x_displacement, y_displacement, final_theta_deg) = match (records.first(), records.last())
    {
        (Some(first), Some(last)) => (
            last.centroid_x - first.centroid_x,
            last.centroid_y - first.centroid_y,
            last.theta.to_degrees(),
        ),
        _ => (f64::NAN, f64::NAN, f64::NAN),
    };

    FilamentSummary {
        min_beta_deg,
        min_beta_mid_deg: nan_min(records.iter().map(|r| r.beta_mid_deg)),
        min_beta_at: most_bent.map_or(f64::NAN, |r| r.beta_at),
        orbit_class,
        fractional_contraction: fractional_contraction(&d_ee, length),
        min_d_ee: nan_min(d_ee.iter().copied()),
        half_turns: tumbling_half_turns(&theta),
        full_rotations: full_rotations(&theta),
        complete_rotations: complete_rotations(&theta),
        t_sb,
        t_p,
        t_d: deformation_time(t_sb, t_p),
        t_r: recurrence_time(&times, &d_ee, length),
        max_length_error: nan_max(records.iter().map(|r| r.length_error)),
        x_displacement,
        y_displacement,
        final_theta_deg,
        final_alpha_deg: 90.0 - final_theta_deg,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// n points on a filament of length `length` centred at `centre`, rotated by `angle`,
    /// bent into a circular arc of total turning `bend` radians (0 = straight).
    fn filament(n: usize, length: f64, centre: [f64; 2], angle: f64, bend: f64) -> Vec<[f64; 2]> {
        let ds = length / (n - 1) as f64;
        // Integrate the tangent angle from the middle outwards so the midpoint stays put.
        let mid = (n - 1) / 2;
        let curvature = bend / length;
        let local: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let s = (k as f64 - mid as f64) * ds;
                if curvature == 0.0 {
                    [s, 0.0]
                } else {
                    let r = 1.0 / curvature;
                    [r * (s / r).sin(), r * (1.0 - (s / r).cos())]
                }
            })
            .collect();
        local
            .iter()
            .map(|p| {
                let (sa, ca) = angle.sin_cos();
                [
                    centre[0] + ca * p[0] - sa * p[1],
                    centre[1] + sa * p[0] + ca * p[1],
                ]
            })
            .collect()
    }

    #[test]
    fn record_of_a_straight_filament() {
        let l = 0.3;
        let n = 31;
        let pts = filament(n, l, [1.0, 0.5], PI / 6.0, 0.0);
        let r = ShapeObservations::from_points(2.0, &pts, l / (n - 1) as f64);
        assert_eq!(r.t, 2.0);
        assert!(r.length_error < 1e-12);
        assert!((r.d_ee - l).abs() < 1e-12);
        assert!((r.theta - PI / 6.0).abs() < 1e-12);
        assert!((r.beta_deg - 180.0).abs() < 1e-6);
        assert!((r.centroid_x - 1.0).abs() < 1e-12 && (r.centroid_y - 0.5).abs() < 1e-12);
        assert!((r.tip_x - pts[n - 1][0]).abs() < 1e-15);
        assert!(!r.curvature_sign_change);
    }

    #[test]
    fn a_rigid_tumbling_filament_summarises_as_rigid() {
        let l = 0.2;
        let n = 21;
        let ds = l / (n - 1) as f64;
        // Rotates from 10° by 2.5 turns (5π) while drifting +0.4 in x.
        let records: Vec<ShapeObservations> = (0..=1000)
            .map(|i| {
                let t = i as f64 / 100.0;
                let angle = 10f64.to_radians() + 0.5 * PI * t;
                let pts = filament(n, l, [1.0 + 0.04 * t, 0.5], angle, 0.0);
                ShapeObservations::from_points(t, &pts, ds)
            })
            .collect();
        let s = summarize(&records, l);
        assert_eq!(s.orbit_class, "rigid");
        assert!((s.min_beta_deg - 180.0).abs() < 1e-6);
        assert!(s.fractional_contraction.abs() < 1e-12);
        // Verticals from 10° to 910°: 90, 270, 450, 630, 810 → 5 half-turns, 2.5 turns.
        assert_eq!(s.half_turns, 5);
        assert!((s.full_rotations - 2.5).abs() < 1e-9);
        assert_eq!(s.complete_rotations, 2);
        assert_eq!(s.t_sb, None);
        assert_eq!(s.t_d, None);
        assert_eq!(s.t_r, None);
        assert!(s.max_length_error < 1e-12);
        assert!((s.x_displacement - 0.4).abs() < 1e-12 && s.y_displacement.abs() < 1e-12);
        // 910° wraps to −170°.
        assert!((s.final_theta_deg + 170.0).abs() < 1e-9);
        assert!((s.final_alpha_deg - 260.0).abs() < 1e-9);
    }

    #[test]
    fn a_filament_bending_into_a_c_and_back_summarises_as_c() {
        let l = 0.25;
        let n = 41;
        let ds = l / (n - 1) as f64;
        // Straight until t = 1, bends to 240° of turning at t = 3 (β = 60°), straightens
        // by t = 5, then repeats: turning points at t = 3 and t = 7.
        let bend_at = |t: f64| {
            let phase = (t - 1.0).rem_euclid(4.0);
            if t < 1.0 {
                0.0
            } else {
                (4.0 * PI / 3.0) * (PI * phase / 4.0).sin().powi(2)
            }
        };
        let records: Vec<ShapeObservations> = (0..=900)
            .map(|i| {
                let t = i as f64 / 100.0;
                let pts = filament(n, l, [1.0, 0.5], 0.0, bend_at(t));
                ShapeObservations::from_points(t, &pts, ds)
            })
            .collect();
        let s = summarize(&records, l);
        assert!(
            (s.min_beta_deg - 60.0).abs() < 0.1,
            "min β = {}",
            s.min_beta_deg
        );
        assert_eq!(s.orbit_class, "C");
        // d_ee of a 240° arc of length L: 2R sin(120°) with R = L / (4π/3).
        let d_min = 2.0 * l / (4.0 * PI / 3.0) * (2.0 * PI / 3.0).sin();
        assert!((s.min_d_ee - d_min).abs() < 1e-4);
        assert!((s.fractional_contraction - (1.0 - d_min / l)).abs() < 1e-4);
        assert!((s.t_p.unwrap() - 3.0).abs() < 0.011);
        let t_sb = s.t_sb.unwrap();
        assert!(t_sb > 1.0 && t_sb < 2.0, "t_sb = {t_sb}");
        assert!((s.t_d.unwrap() - (3.0 - t_sb)).abs() < 0.011);
        assert!((s.t_r.unwrap() - 4.0).abs() < 0.011);
        assert_eq!(s.half_turns, 0);
    }

    /// Points of an S shape of arc length `l` (tangent angle `a·cos(2πs/l)`, point-symmetric
    /// about its middle, so its mid-point β is 180° however much it bends).
    fn s_shape(n: usize, l: f64, a: f64) -> Vec<[f64; 2]> {
        let ds = l / (n - 1) as f64;
        let mut p = vec![[0.0, 0.0]];
        for k in 1..n {
            let phi = a * (2.0 * PI * (k as f64 - 0.5) / (n - 1) as f64).cos();
            let q = p[k - 1];
            p.push([q[0] + ds * phi.cos(), q[1] + ds * phi.sin()]);
        }
        p
    }

    /// The class must see what the contraction sees: a filament that contracts by more than
    /// 5 % is never `rigid`. An S shape bending to 1 rad contracts by 1 − J₀(1) ≈ 23 % with a
    /// mid-point β of 180° (the old, mid-point class called it rigid).
    #[test]
    fn no_rigid_class_with_contraction_above_five_percent() {
        let (l, n) = (0.1, 41);
        let ds = l / (n - 1) as f64;
        for a_max in [0.2, 0.5, 1.0, 1.5] {
            let records: Vec<ShapeObservations> = (0..=50)
                .map(|i| {
                    let t = i as f64 / 50.0;
                    let a = a_max * (PI * t).sin();
                    ShapeObservations::from_points(t, &s_shape(n, l, a), ds)
                })
                .collect();
            let s = summarize(&records, l);
            assert!(
                (s.min_beta_mid_deg - 180.0).abs() < 1e-6,
                "mid β {}",
                s.min_beta_mid_deg
            );
            if s.fractional_contraction > 0.05 {
                assert_ne!(
                    s.orbit_class, "rigid",
                    "a = {a_max}: contraction {}",
                    s.fractional_contraction
                );
            }
            if a_max >= 1.0 {
                assert!(s.fractional_contraction > 0.2);
            }
        }
    }

    #[test]
    fn empty_run_is_flagged_not_classified() {
        let s = summarize(&[], 0.3);
        assert_eq!(s.orbit_class, "");
        assert!(s.min_beta_deg.is_nan() && s.x_displacement.is_nan());
        assert_eq!((s.half_turns, s.t_sb, s.t_r), (0, None, None));
    }

    #[test]
    fn summary_serialises_with_class_names() {
        let l = 0.3;
        let pts = filament(11, l, [0.0, 0.0], 0.0, 0.0);
        let rec = ShapeObservations::from_points(0.0, &pts, l / 10.0);
        let json = serde_json::to_string(&summarize(&[rec], l)).unwrap();
        assert!(json.contains("\"orbit_class\":\"rigid\""), "{json}");
    }
}
