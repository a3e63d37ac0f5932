//! Per-instant shape quantities of one filament or membrane: its Lagrangian points
//! `X_0 … X_{N−1}` ordered along arc length, given as `&[[f64; 2]]`.
//!
//! Everything here looks at a single snapshot; reductions over time live in
//! [`super::series`]. Angles are radians except the exterior angle β, which is degrees.

use std::f64::consts::PI;

use super::nan_max;

/// A signed curvature sample counts towards [`curvature_sign_change`] only if its magnitude
/// is at least this fraction of the largest |κ| along the filament. Discrete curvature is a
/// second difference, so round-off and small wiggles near the free ends (where κ → 0) must
/// not flip a C-shape into an S-shape; a real second lobe of an S is far above 20 %.
pub const CURVATURE_SIGN_REL_THRESHOLD: f64 = 0.2;

/// Vertices whose turning angle is below this many radians are treated as straight by
/// [`curvature_sign_change`]; without it a straight line with round-off would have a
/// "max |κ|" made of noise and the relative threshold would let the noise through.
pub const CURVATURE_SIGN_ABS_FLOOR_RAD: f64 = 1e-6;

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// Inextensibility error ε = max_k | |X_{k+1} − X_k|² / Δs² − 1 | (thesis eq. 4.23 without
/// the ×100), where `ds` is the reference (unstretched) point spacing Δs = L/(N−1).
///
/// A dimensionless fraction: a uniform stretch by factor λ gives λ² − 1 (1 % → 0.0201).
/// 0 for fewer than two points; NaN if any point is NaN.
pub fn length_error(points: &[[f64; 2]], ds: f64) -> f64 {
    if points.len() < 2 {
        return 0.0;
    }
    let ds2 = ds * ds;
    nan_max(points.windows(2).map(|w| {
        let d = sub(w[1], w[0]);
        (dot(d, d) / ds2 - 1.0).abs()
    }))
}

/// [`length_error`] in percent (exactly eq. 4.23, with the ×100).
pub fn length_error_percent(points: &[[f64; 2]], ds: f64) -> f64 {
    100.0 * length_error(points, ds)
}

/// Length of the polyline through the points (sum of segment lengths); 0 for < 2 points.
pub fn arc_length(points: &[[f64; 2]]) -> f64 {
    points.windows(2).map(|w| norm(sub(w[1], w[0]))).sum()
}

/// Signed percentage change of the polyline length relative to the reference length `l0`:
/// 100·(L − l0)/l0. Positive when the membrane is stretched (thesis Table 6.1).
pub fn percent_length_change(points: &[[f64; 2]], l0: f64) -> f64 {
    100.0 * (arc_length(points) - l0) / l0
}

/// End-to-end distance d_ee = |X_{N−1} − X_0|; 0 for fewer than two points.
pub fn end_to_end(points: &[[f64; 2]]) -> f64 {
    match (points.first(), points.last()) {
        (Some(&a), Some(&b)) => norm(sub(b, a)),
        _ => 0.0,
    }
}

/// Orientation θ of the end-to-end vector (last − first point) to the +x axis, radians in
/// (−π, π]. It is wrapped; unwrap a time series with [`super::series::unwrap_angles`].
/// For a tethered filament whose first point is the tether, this is the angle of the
/// filament (base → tip) to the horizontal. NaN for fewer than two points.
pub fn orientation(points: &[[f64; 2]]) -> f64 {
    match (points.first(), points.last()) {
        (Some(&a), Some(&b)) if points.len() >= 2 => {
            let d = sub(b, a);
            d[1].atan2(d[0])
        }
        _ => f64::NAN,
    }
}

/// Angle α to the vertical from the angle θ to the horizontal: α = π/2 − θ (radians in,
/// radians out; in degrees this is α = 90° − θ).
pub fn alpha_from_theta(theta: f64) -> f64 {
    PI / 2.0 - theta
}

/// The point at fraction `fraction` ∈ [0, 1] of the polyline's arc length, linearly
/// interpolated between the two vertices that bracket it. Fraction 0.5 is the arc-length
/// midpoint: the middle vertex for an odd count of equally spaced points, the midpoint of
/// the middle segment for an even count.
pub fn point_at_arc_fraction(points: &[[f64; 2]], fraction: f64) -> [f64; 2] {
    match points.len() {
        0 => return [f64::NAN, f64::NAN],
        1 => return points[0],
        _ => {}
    }
    let target = fraction.clamp(0.0, 1.0) * arc_length(points);
    let mut walked = 0.0;
    for w in points.windows(2) {
        let seg = norm(sub(w[1], w[0]));
        if walked + seg >= target {
            let local = if seg > 0.0 {
                (target - walked) / seg
            } else {
                0.0
            };
            return [
                w[0][0] + local * (w[1][0] - w[0][0]),
                w[0][1] + local * (w[1][1] - w[0][1]),
            ];
        }
        walked += seg;
    }
    // Only reached through round-off in `walked` when fraction = 1.
    points[points.len() - 1]
}

/// Exterior angle β in degrees (Stockie & Green 1998; thesis Fig. 4.9).
///
/// Definition used: let M be the arc-length midpoint of the filament
/// ([`point_at_arc_fraction`] at ½, interpolated when it falls between vertices), A = X_0
/// and B = X_{N−1} its ends. β is the (unsigned) angle at M between the chords M→A and
/// M→B, β = atan2(|MA × MB|, MA · MB) ∈ [0°, 180°].
///
/// A straight filament gives 180°, a semicircle 90° (angle inscribed in a semicircle), a
/// hairpin folded at its middle → 0°. Degenerate cases: fewer than two points → 180°
/// (nothing is bent); a chord of zero length (half the filament closed into a loop) → 0°,
/// i.e. "fully folded". Note that a shape point-symmetric about its midpoint (a perfect,
/// antisymmetric S) also gives 180°: β measures bending about the midpoint only.
pub fn exterior_angle_mid(points: &[[f64; 2]]) -> f64 {
    if points.len() < 2 {
        return 180.0;
    }
    let mid = point_at_arc_fraction(points, 0.5);
    let to_a = sub(points[0], mid);
    let to_b = sub(points[points.len() - 1], mid);
    if norm(to_a) == 0.0 || norm(to_b) == 0.0 {
        return 0.0;
    }
    cross(to_a, to_b).abs().atan2(dot(to_a, to_b)).to_degrees()
}

/// Interior points closer than this arc-length fraction to either end are not asked for β
/// by [`exterior_angle_min`]: next to an end the chord to that end is a link or two, so a
/// one-link flick would read as a fold.
pub const BETA_END_MARGIN: f64 = 0.1;

/// The smallest exterior angle along the filament, degrees, and the arc-length fraction where
/// it occurs: β_k is the angle at vertex k between the chords to the two ends (the
/// [`exterior_angle_mid`] construction at every vertex with arc fraction in
/// [[`BETA_END_MARGIN`], 1 − [`BETA_END_MARGIN`]]). Unlike the mid-point β it sees an S shape
/// (bent about its quarter points) and a fold away from the middle. With no vertex in range
/// (very few points) it falls back to the mid-point value at fraction ½.
pub fn exterior_angle_min(points: &[[f64; 2]]) -> (f64, f64) {
    let n = points.len();
    if n < 3 {
        return (exterior_angle_mid(points), 0.5);
    }
    let total = arc_length(points);
    let (a, b) = (points[0], points[n - 1]);
    let mut s = 0.0;
    let mut best: Option<(f64, f64)> = None;
    for k in 1..n - 1 {
        s += norm(sub(points[k], points[k - 1]));
        let frac = if total > 0.0 { s / total } else { 0.5 };
        if !(BETA_END_MARGIN..=1.0 - BETA_END_MARGIN).contains(&frac) {
            continue;
        }
        let (to_a, to_b) = (sub(a, points[k]), sub(b, points[k]));
        let beta = if norm(to_a) == 0.0 || norm(to_b) == 0.0 {
            0.0
        } else {
            cross(to_a, to_b).abs().atan2(dot(to_a, to_b)).to_degrees()
        };
        if best.is_none_or(|(bb, _)| beta < bb) {
            best = Some((beta, frac));
        }
    }
    best.unwrap_or_else(|| (exterior_angle_mid(points), 0.5))
}

/// Turning angle φ_k (radians, signed, counter-clockwise positive) at each interior vertex
/// k = 1 … N−2: the angle from segment X_k − X_{k−1} to segment X_{k+1} − X_k.
pub fn turning_angles(points: &[[f64; 2]]) -> Vec<f64> {
    points
        .windows(3)
        .map(|w| {
            let before = sub(w[1], w[0]);
            let after = sub(w[2], w[1]);
            cross(before, after).atan2(dot(before, after))
        })
        .collect()
}

/// Discrete signed curvature κ_k = φ_k / (½(|e_{k−1}| + |e_k|)) at each interior vertex
/// (length N−2), with φ_k the [`turning_angles`]; positive for a counter-clockwise (left)
/// turn when walking from X_0 to X_{N−1}. A vertex joining two zero-length segments gets 0.
pub fn signed_curvature(points: &[[f64; 2]]) -> Vec<f64> {
    points
        .windows(3)
        .zip(turning_angles(points))
        .map(|(w, phi)| {
            let half_sum = 0.5 * (norm(sub(w[1], w[0])) + norm(sub(w[2], w[1])));
            if half_sum > 0.0 { phi / half_sum } else { 0.0 }
        })
        .collect()
}

/// Whether the signed curvature changes sign along the filament (S-shape) rather than
/// keeping one sign (C-shape), with the default noise thresholds
/// [`CURVATURE_SIGN_REL_THRESHOLD`] and [`CURVATURE_SIGN_ABS_FLOOR_RAD`].
pub fn curvature_sign_change(points: &[[f64; 2]]) -> bool {
    curvature_sign_change_with(points, CURVATURE_SIGN_REL_THRESHOLD)
}

/// [`curvature_sign_change`] with an explicit relative threshold: true iff there is a vertex
/// with κ ≥ `rel_threshold`·max|κ| and another with κ ≤ −`rel_threshold`·max|κ|, counting
/// only vertices whose turning angle is at least [`CURVATURE_SIGN_ABS_FLOOR_RAD`].
/// Meaningful for visibly bent shapes (the classifier consults it only when β < 90°).
pub fn curvature_sign_change_with(points: &[[f64; 2]], rel_threshold: f64) -> bool {
    let phi = turning_angles(points);
    let kappa = signed_curvature(points);
    let max_abs = kappa.iter().fold(0.0f64, |m, k| m.max(k.abs()));
    if max_abs == 0.0 {
        return false;
    }
    let threshold = rel_threshold * max_abs;
    let mut has_positive = false;
    let mut has_negative = false;
    for (&k, &p) in kappa.iter().zip(&phi) {
        if p.abs() < CURVATURE_SIGN_ABS_FLOOR_RAD {
            continue;
        }
        has_positive |= k >= threshold;
        has_negative |= k <= -threshold;
    }
    has_positive && has_negative
}

/// Centroid of the Lagrangian points (their arithmetic mean). Points are equally spaced in
/// arc length, so this is the arc-length centroid to O(Δs²). NaN for no points.
pub fn centroid(points: &[[f64; 2]]) -> [f64; 2] {
    if points.is_empty() {
        return [f64::NAN, f64::NAN];
    }
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(sx, sy), p| (sx + p[0], sy + p[1]));
    [sx / n, sy / n]
}

/// Centroid migration between two snapshots of the same filament: centroid(end) −
/// centroid(start), as [Δx, Δy].
pub fn centroid_displacement(start: &[[f64; 2]], end: &[[f64; 2]]) -> [f64; 2] {
    sub(centroid(end), centroid(start))
}

/// Distance between the centroids of two filaments (their separation).
pub fn separation(points_a: &[[f64; 2]], points_b: &[[f64; 2]]) -> f64 {
    norm(sub(centroid(points_a), centroid(points_b)))
}

/// The free tip of a filament: its last point (a tethered filament is tethered at X_0).
pub fn tip(points: &[[f64; 2]]) -> [f64; 2] {
    points.last().copied().unwrap_or([f64::NAN, f64::NAN])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// N equally spaced points on a straight segment from `start` at angle `angle` (rad).
    fn line(n: usize, length: f64, start: [f64; 2], angle: f64) -> Vec<[f64; 2]> {
        let ds = length / (n - 1) as f64;
        (0..n)
            .map(|k| {
                let s = k as f64 * ds;
                [start[0] + s * angle.cos(), start[1] + s * angle.sin()]
            })
            .collect()
    }

    /// N points equally spaced in arc length on a circular arc of radius r subtending
    /// `sweep` radians, bulging towards +y, symmetric about x = 0, traversed left to right.
    fn arc(n: usize, r: f64, sweep: f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let phi = PI / 2.0 + sweep / 2.0 - sweep * k as f64 / (n - 1) as f64;
                [r * phi.cos(), r * phi.sin()]
            })
            .collect()
    }

    #[test]
    fn straight_filament_has_beta_180_and_no_length_error() {
        let l = 0.3;
        let n = 41;
        let pts = line(n, l, [1.0, 0.5], 0.7);
        let ds = l / (n - 1) as f64;
        assert!((exterior_angle_mid(&pts) - 180.0).abs() < 1e-6);
        assert!(length_error(&pts, ds) < 1e-12);
        assert!((end_to_end(&pts) - l).abs() < 1e-12);
        assert!((orientation(&pts) - 0.7).abs() < 1e-12);
        assert!(!curvature_sign_change(&pts));
    }

    #[test]
    fn uniform_stretch_of_one_percent_gives_length_error_0_0201() {
        let n = 33;
        let l = 1.0;
        let ds = l / (n - 1) as f64;
        let stretched = line(n, 1.01 * l, [0.0, 0.0], 0.3);
        assert!((length_error(&stretched, ds) - 0.0201).abs() < 1e-10);
        assert!((length_error_percent(&stretched, ds) - 2.01).abs() < 1e-8);
        assert!((percent_length_change(&stretched, l) - 1.0).abs() < 1e-10);
    }

    #[test]
    fn length_error_takes_the_worst_segment() {
        // One segment compressed to 0.9 Δs: |0.81 − 1| = 0.19 beats the others (0).
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.9, 0.0], [2.9, 0.0]];
        assert!((length_error(&pts, 1.0) - 0.19).abs() < 1e-12);
        let bad = [[0.0, 0.0], [f64::NAN, 0.0], [2.0, 0.0]];
        assert!(length_error(&bad, 1.0).is_nan());
    }

    #[test]
    fn semicircle_has_beta_90_and_d_ee_diameter_for_odd_and_even_counts() {
        let r = 0.25;
        // Odd: the midpoint is a vertex on the circle, β is exactly 90° up to round-off.
        let odd = arc(65, r, PI);
        assert!((exterior_angle_mid(&odd) - 90.0).abs() < 1e-9);
        assert!((end_to_end(&odd) - 2.0 * r).abs() < 1e-12);
        // Even: the interpolated midpoint lies on the middle chord, inside the circle by
        // r(1 − cos(δ/2)), which opens β by ≈ (1 − cos(δ/2)) rad ≈ 0.018° here.
        let even = arc(64, r, PI);
        let beta_even = exterior_angle_mid(&even);
        assert!(beta_even > 90.0 && beta_even < 90.05, "β = {beta_even}");
        assert!((end_to_end(&even) - 2.0 * r).abs() < 1e-12);
    }

    #[test]
    fn beta_along_the_filament_sees_an_s_shape_and_an_off_centre_fold() {
        // A sine S shape: the mid-point β is 180° by symmetry, the minimum along it is not.
        let n = 41;
        let s_shape: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let x = k as f64 / (n - 1) as f64;
                [x, 0.1 * (2.0 * std::f64::consts::PI * x).sin()]
            })
            .collect();
        assert!((exterior_angle_mid(&s_shape) - 180.0).abs() < 1e-9);
        let (beta, at) = exterior_angle_min(&s_shape);
        assert!(beta < 150.0, "β = {beta}");
        assert!(
            (BETA_END_MARGIN..=1.0 - BETA_END_MARGIN).contains(&at),
            "at {at}"
        );
        // A right-angle fold at 30 % of the length: found there, while β_mid stays large.
        let mut fold = vec![];
        for k in 0..=30 {
            fold.push([0.0, 0.3 - 0.01 * k as f64]);
        }
        for k in 1..=70 {
            fold.push([0.01 * k as f64, 0.0]);
        }
        let (beta, at) = exterior_angle_min(&fold);
        assert!(
            beta < 100.0 && (at - 0.3).abs() < 0.02,
            "β = {beta} at {at}"
        );
        assert!(exterior_angle_mid(&fold) > beta + 20.0);
        // Straight: 180° everywhere.
        let straight = line(21, 1.0, [0.0, 0.0], 0.3);
        assert!((exterior_angle_min(&straight).0 - 180.0).abs() < 1e-9);
    }

    #[test]
    fn hairpin_gives_small_beta() {
        // Two parallel legs joined at the middle: ends 0.02 apart, legs 0.5 long.
        let mut pts: Vec<[f64; 2]> = (0..=10).map(|k| [0.05 * k as f64, 0.0]).collect();
        pts.extend((0..=10).rev().map(|k| [0.05 * k as f64, 0.02]));
        let beta = exterior_angle_mid(&pts);
        assert!(beta < 5.0, "β = {beta}");
    }

    #[test]
    fn arc_midpoint_by_arc_length_not_by_index() {
        // Unequal spacing: the arc-length midpoint of 0 → 1 → 3 on a line is x = 1.5.
        let pts = [[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]];
        let m = point_at_arc_fraction(&pts, 0.5);
        assert!((m[0] - 1.5).abs() < 1e-12 && m[1].abs() < 1e-12);
    }

    #[test]
    fn sine_has_curvature_sign_change_and_arc_does_not() {
        let n = 81;
        let sine: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let x = k as f64 / (n - 1) as f64;
                [x, 0.1 * (2.0 * PI * x).sin()]
            })
            .collect();
        assert!(curvature_sign_change(&sine));
        let c_shape = arc(n, 0.2, 1.5 * PI);
        assert!(!curvature_sign_change(&c_shape));
        // Round-off-sized wiggles on the arc must not make it an S.
        let noisy: Vec<[f64; 2]> = c_shape
            .iter()
            .enumerate()
            .map(|(k, p)| [p[0], p[1] + if k % 2 == 0 { 1e-7 } else { -1e-7 }])
            .collect();
        assert!(!curvature_sign_change(&noisy));
    }

    #[test]
    fn curvature_of_a_circle_is_one_over_radius_and_signed() {
        let r = 0.2;
        // Our arc runs clockwise (left to right over the top), so κ = −1/r.
        let kappa = signed_curvature(&arc(101, r, PI));
        assert_eq!(kappa.len(), 99);
        for k in kappa {
            assert!((k + 1.0 / r).abs() < 1e-3 / r, "κ = {k}");
        }
    }

    #[test]
    fn centroid_separation_and_tip() {
        let a = line(11, 1.0, [0.0, 0.0], 0.0);
        let b = line(11, 1.0, [0.0, 3.0], 0.0);
        let c = centroid(&a);
        assert!((c[0] - 0.5).abs() < 1e-12 && c[1].abs() < 1e-12);
        assert!((separation(&a, &b) - 3.0).abs() < 1e-12);
        let d = centroid_displacement(&a, &b);
        assert!(d[0].abs() < 1e-12 && (d[1] - 3.0).abs() < 1e-12);
        assert_eq!(tip(&a), a[10]);
        assert!((alpha_from_theta(PI / 6.0) - PI / 3.0).abs() < 1e-15);
    }
}
