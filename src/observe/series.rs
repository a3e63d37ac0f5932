//! Reductions of observable time series to scalars: angle unwrapping and tumbling counts,
//! the characteristic times t_sb, t_p, t_d, t_r, fractional contraction, time-weighted
//! averages, the time-at-angle distribution φ(θ) and the oscillation-vs-settling test.
//!
//! Time series are parallel slices `times` / `values`, times non-decreasing. Time-weighted
//! quantities treat the signal as piecewise linear between samples (trapezoid rule), so
//! irregular sampling is handled exactly for linear signals.

use std::f64::consts::PI;

use super::{nan_max, nan_min};

/// β below this (degrees) means the filament has broken its straight symmetry (t_sb).
pub const SYMMETRY_BREAK_BETA_DEG: f64 = 175.0;

/// Default dead band (radians, 5°) around each vertical in [`tumbling_half_turns`]: a
/// crossing is committed only once θ is this far past the vertical, so jitter of a filament
/// sitting at the vertical is not counted twice.
pub const TUMBLE_HYSTERESIS_RAD: f64 = 5.0 * PI / 180.0;

/// Default prominence of a d_ee minimum in [`recurrence_time`], as a fraction of the
/// filament length L: the signal must fall by ≥ 0.05 L to reach it and rise by ≥ 0.05 L
/// after it. A springy filament contracts by ~0.3 L; solver noise is orders smaller.
pub const RECURRENCE_PROMINENCE_FRAC: f64 = 0.05;

/// Removes 2π jumps from a series of angles (radians): each step is replaced by the
/// equivalent step in [−π, π], and the first value is kept. Already-unwrapped input with
/// steps below π is returned unchanged, so unwrapping twice is harmless. Sample often
/// enough that the true change between samples is below π.
pub fn unwrap_angles(angles: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(angles.len());
    let mut previous_raw = f64::NAN;
    let mut current = f64::NAN;
    for (i, &a) in angles.iter().enumerate() {
        if i == 0 {
            current = a;
        } else {
            let step = a - previous_raw;
            current += step - 2.0 * PI * (step / (2.0 * PI)).round();
        }
        previous_raw = a;
        out.push(current);
    }
    out
}

/// Number of half-turns (tumbles) of the end-to-end vector: how many times its unwrapped
/// orientation θ passes through the vertical, θ = π/2 + mπ for integer m, with the default
/// dead band [`TUMBLE_HYSTERESIS_RAD`]. See [`tumbling_half_turns_with`].
///
/// Not to be confused with rotations: one full rotation (Δθ = 2π) is two half-turns, so a
/// steadily tumbling filament has `half_turns ≈ 2 × full_rotations` (± 1 depending on where
/// it starts and stops). This is the thesis's "tumbling count".
pub fn tumbling_half_turns(theta: &[f64]) -> u32 {
    tumbling_half_turns_with(theta, TUMBLE_HYSTERESIS_RAD)
}

/// [`tumbling_half_turns`] with an explicit dead band `hysteresis` (radians, in [0, π/2)).
///
/// `theta` may be wrapped or unwrapped (it is unwrapped here). The angle axis is cut by
/// the verticals (m + ½)π into sectors, sector k centred on the horizontal kπ. θ "is in"
/// sector k only when it is at least `hysteresis` inside it; samples within `hysteresis`
/// of a vertical leave the committed sector unchanged. Each change of committed sector
/// from k to k' adds |k' − k| crossings. So a crossing counts once even if θ dithers
/// across the vertical, a genuine swing past the vertical and back counts twice, and a
/// crossing less than `hysteresis` before the end of the run is not counted. A start
/// inside a dead band commits to whichever sector θ settles in first, without counting.
///
/// # Panics
/// If `hysteresis` is not in [0, π/2).
pub fn tumbling_half_turns_with(theta: &[f64], hysteresis: f64) -> u32 {
    assert!(
        (0.0..PI / 2.0).contains(&hysteresis),
        "tumbling hysteresis {hysteresis} rad must be in [0, π/2)"
    );
    let mut committed: Option<f64> = None;
    let mut crossings = 0.0;
    for th in unwrap_angles(theta) {
        if !th.is_finite() {
            continue;
        }
        let sector = (th / PI).round();
        let depth_inside = PI / 2.0 - (th - sector * PI).abs();
        if depth_inside < hysteresis {
            continue;
        }
        if let Some(previous) = committed {
            crossings += (sector - previous).abs();
        }
        committed = Some(sector);
    }
    crossings as u32
}

/// Net rotation of the end-to-end vector in turns: |θ_end − θ_0| / 2π of the unwrapped
/// angle (radians in; wrapped input is unwrapped here). Fractional: rotating by 3.2π gives
/// 1.6. Back-and-forth motion cancels, unlike [`tumbling_half_turns`]. 0 for < 2 samples.
pub fn full_rotations(theta: &[f64]) -> f64 {
    let unwrapped = unwrap_angles(theta);
    match (unwrapped.first(), unwrapped.last()) {
        (Some(first), Some(last)) if unwrapped.len() >= 2 => (last - first).abs() / (2.0 * PI),
        _ => 0.0,
    }
}

/// Number of complete net rotations: ⌊[`full_rotations`]⌋ (1.6 turns → 1).
pub fn complete_rotations(theta: &[f64]) -> u32 {
    full_rotations(theta).floor() as u32
}

/// Symmetry-breakage time t_sb: when β first crosses 175° ([`SYMMETRY_BREAK_BETA_DEG`]) going
/// down, interpolated linearly between the last sample above and the first below, so it moves
/// continuously with the run instead of by whole sample intervals (issue 33); the first
/// sample's time if β starts below; `None` if β never drops below it (a rigid orbit).
pub fn symmetry_break_time(times: &[f64], beta_deg: &[f64]) -> Option<f64> {
    let thr = SYMMETRY_BREAK_BETA_DEG;
    let k = beta_deg.iter().position(|&b| b < thr)?;
    if k == 0 {
        return times.first().copied();
    }
    let (t0, t1, b0, b1) = (times[k - 1], times[k], beta_deg[k - 1], beta_deg[k]);
    if !(b0.is_finite() && b0 > b1) {
        return Some(t1);
    }
    Some(t0 + (t1 - t0) * (b0 - thr) / (b0 - b1))
}

/// Turning-point time t_p: the time of the global minimum of d_ee over the whole series
/// (earliest sample if the minimum repeats; NaN samples ignored). `None` if no finite sample.
pub fn turning_point_time(times: &[f64], d_ee: &[f64]) -> Option<f64> {
    let mut best: Option<(f64, f64)> = None;
    for (&t, &d) in times.iter().zip(d_ee) {
        if d.is_nan() {
            continue;
        }
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((t, d));
        }
    }
    best.map(|(t, _)| t)
}

/// Deformation time t_d = t_p − t_sb (thesis: from first symmetry breakage to the lowest
/// end-to-end distance); `None` unless both exist. Not clamped: it is negative only if the
/// global d_ee minimum came before symmetry broke, which flags a nearly rigid run.
pub fn deformation_time(t_sb: Option<f64>, t_p: Option<f64>) -> Option<f64> {
    Some(t_p? - t_sb?)
}

/// Fractional contraction 1 − min_t d_ee / L (SPEC §4, thesis eq. 7.2): ≈ 0 rigid,
/// ≈ 0.3 springy, ≈ 0.7 C-shape, ≈ 1 complex. NaN for an empty series or a NaN sample.
pub fn fractional_contraction(d_ee: &[f64], length: f64) -> f64 {
    1.0 - nan_min(d_ee.iter().copied()) / length
}

/// Indices of the prominent local minima of `values`: minima reached by a fall of more
/// than `prominence` from the preceding maximum and left by a rise of more than
/// `prominence` (hysteresis peak detection). A minimum at the very start (no fall before)
/// or at the very end (no rise after) does not count. NaN samples are skipped.
pub fn prominent_minima(values: &[f64], prominence: f64) -> Vec<usize> {
    enum Seeking {
        Either,
        Minimum,
        Maximum,
    }
    let mut minima = Vec::new();
    let mut seeking = Seeking::Either;
    let (mut low, mut low_index) = (f64::INFINITY, 0);
    let mut high = f64::NEG_INFINITY;
    for (i, &v) in values.iter().enumerate() {
        if v.is_nan() {
            continue;
        }
        match seeking {
            Seeking::Either => {
                high = high.max(v);
                low = low.min(v);
                if v < high - prominence {
                    // Fell from a maximum: the next minimum is a candidate.
                    seeking = Seeking::Minimum;
                    (low, low_index) = (v, i);
                } else if v > low + prominence {
                    // Rose from the start: that start was not reached by a fall; skip it.
                    seeking = Seeking::Maximum;
                    high = v;
                }
            }
            Seeking::Minimum => {
                if v < low {
                    (low, low_index) = (v, i);
                } else if v > low + prominence {
                    minima.push(low_index);
                    seeking = Seeking::Maximum;
                    high = v;
                }
            }
            Seeking::Maximum => {
                if v > high {
                    high = v;
                } else if v < high - prominence {
                    seeking = Seeking::Minimum;
                    (low, low_index) = (v, i);
                }
            }
        }
    }
    minima
}

/// Recurrence time t_r: mean gap between successive prominent minima of d_ee (turning
/// points), with prominence [`RECURRENCE_PROMINENCE_FRAC`]·`length`. `None` with fewer
/// than two such minima.
pub fn recurrence_time(times: &[f64], d_ee: &[f64], length: f64) -> Option<f64> {
    recurrence_time_with(times, d_ee, RECURRENCE_PROMINENCE_FRAC * length)
}

/// [`recurrence_time`] with an absolute `prominence` (same units as d_ee); see
/// [`prominent_minima`] for what counts as a minimum.
pub fn recurrence_time_with(times: &[f64], d_ee: &[f64], prominence: f64) -> Option<f64> {
    let n = times.len().min(d_ee.len());
    let minima = prominent_minima(&d_ee[..n], prominence);
    match (minima.first(), minima.last()) {
        (Some(&first), Some(&last)) if minima.len() >= 2 => {
            Some((times[last] - times[first]) / (minima.len() - 1) as f64)
        }
        _ => None,
    }
}

/// Time-weighted mean of the piecewise-linear signal over [t_from, t_to] ∩ [t_0, t_end]
/// (trapezoid rule, interpolating at the window edges). If that window has zero length,
/// the value at the sample nearest t_to (last one if tied). NaN for no samples.
pub fn time_weighted_mean_between(times: &[f64], values: &[f64], t_from: f64, t_to: f64) -> f64 {
    let n = times.len().min(values.len());
    if n == 0 {
        return f64::NAN;
    }
    let mut integral = 0.0;
    let mut span = 0.0;
    for i in 0..n.saturating_sub(1) {
        let (t0, t1) = (times[i], times[i + 1]);
        if !is_positive(t1 - t0) {
            continue;
        }
        let a = t0.max(t_from);
        let b = t1.min(t_to);
        if b <= a {
            continue;
        }
        let at = |t: f64| values[i] + (values[i + 1] - values[i]) * (t - t0) / (t1 - t0);
        integral += 0.5 * (at(a) + at(b)) * (b - a);
        span += b - a;
    }
    if span > 0.0 {
        integral / span
    } else {
        let nearest = (0..n)
            .min_by(|&i, &j| {
                let (di, dj) = ((times[i] - t_to).abs(), (times[j] - t_to).abs());
                di.total_cmp(&dj).then(j.cmp(&i))
            })
            .unwrap_or(n - 1);
        values[nearest]
    }
}

/// Time-weighted mean over the whole series (trapezoid rule).
pub fn time_weighted_mean(times: &[f64], values: &[f64]) -> f64 {
    time_weighted_mean_between(times, values, f64::NEG_INFINITY, f64::INFINITY)
}

/// Time-weighted mean over the last `frac` of the run, i.e. over
/// [t_end − frac·(t_end − t_0), t_end]; `frac` = 0.25 is "the last quarter". `frac` is
/// clamped to [0, 1]; 0 gives the last value.
pub fn mean_over_last_fraction(times: &[f64], values: &[f64], frac: f64) -> f64 {
    let n = times.len().min(values.len());
    if n == 0 {
        return f64::NAN;
    }
    let (t0, t_end) = (times[0], times[n - 1]);
    let t_from = t_end - frac.clamp(0.0, 1.0) * (t_end - t0);
    time_weighted_mean_between(&times[..n], &values[..n], t_from, t_end)
}

/// Minimum angle of a tethered filament over the run (same units as the input; NaN
/// propagates).
pub fn min_angle(angles: &[f64]) -> f64 {
    nan_min(angles.iter().copied())
}

/// Time-weighted mean angle of a tethered filament (trapezoid rule; same units as input).
pub fn mean_angle(times: &[f64], angles: &[f64]) -> f64 {
    time_weighted_mean(times, angles)
}

/// Time-at-angle distribution φ(θ): the fraction of time the angle spends in each bin
/// `[bin_edges[b], bin_edges[b+1])` (the last bin also includes its upper edge).
///
/// Time-weighted and exact for a piecewise-linear angle history: during each sampling
/// interval the angle is taken to move linearly, and the interval's duration is shared
/// among the bins it sweeps in proportion to the angle range in each (an interval with a
/// constant angle goes wholly to that angle's bin). Time spent outside
/// `[bin_edges[0], bin_edges[last]]` is left out, and the result is normalised by the time
/// inside, so it sums to 1 (all zeros if no time falls inside). This is a probability per
/// bin; divide by the bin width for a density. Feed a series that does not wrap.
///
/// # Panics
/// If there are fewer than two edges or they are not strictly increasing.
pub fn time_at_angle_distribution(
    times: &[f64],
    angles_deg: &[f64],
    bin_edges: &[f64],
) -> Vec<f64> {
    assert!(
        bin_edges.len() >= 2 && bin_edges.windows(2).all(|w| w[1] > w[0]),
        "time-at-angle bin edges must be ≥ 2 strictly increasing values"
    );
    let bins = bin_edges.len() - 1;
    let mut time_in_bin = vec![0.0; bins];
    let n = times.len().min(angles_deg.len());
    for i in 0..n.saturating_sub(1) {
        let dt = times[i + 1] - times[i];
        let (a0, a1) = (angles_deg[i], angles_deg[i + 1]);
        if !is_positive(dt) || !a0.is_finite() || !a1.is_finite() {
            continue;
        }
        if a0 == a1 {
            if let Some(b) = bin_of(a0, bin_edges) {
                time_in_bin[b] += dt;
            }
            continue;
        }
        let (lo, hi) = (a0.min(a1), a0.max(a1));
        for (b, slot) in time_in_bin.iter_mut().enumerate() {
            let overlap = hi.min(bin_edges[b + 1]) - lo.max(bin_edges[b]);
            if overlap > 0.0 {
                *slot += dt * overlap / (hi - lo);
            }
        }
    }
    let total: f64 = time_in_bin.iter().sum();
    if total > 0.0 {
        time_in_bin.iter_mut().for_each(|x| *x /= total);
    }
    time_in_bin
}

/// `x > 0`, false for NaN (clearer than `!(x > 0.0)`, which clippy rightly distrusts).
fn is_positive(x: f64) -> bool {
    x > 0.0
}

/// Index of the half-open bin holding `value` (last bin closed), `None` outside.
fn bin_of(value: f64, edges: &[f64]) -> Option<usize> {
    let last = edges.len() - 1;
    if value < edges[0] || value > edges[last] {
        return None;
    }
    // Edges are sorted: the bin is the number of inner edges ≤ value.
    Some(edges[1..last].partition_point(|&e| e <= value))
}

/// Thresholds of [`is_oscillating`]. The defaults say: over the last quarter of the run the
/// signal swings by at least ±1 % of its mean, crosses its mean at least 4 times (two
/// cycles), and its swing in the second half of that window is at least half the swing in
/// the first half (not decaying).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OscillationCriteria {
    /// Fraction of the run, at its end, that is examined (0.25 = last quarter).
    pub last_fraction: f64,
    /// Minimum half peak-to-peak amplitude relative to |mean| over the window.
    pub min_relative_amplitude: f64,
    /// Minimum number of crossings of the window mean, each counted only once the signal
    /// is half an amplitude beyond the mean (so noise at the mean is not counted).
    pub min_mean_crossings: usize,
    /// Minimum ratio of the second-half amplitude to the first-half amplitude.
    pub min_sustain_ratio: f64,
}

impl Default for OscillationCriteria {
    fn default() -> Self {
        OscillationCriteria {
            last_fraction: 0.25,
            min_relative_amplitude: 0.01,
            min_mean_crossings: 4,
            min_sustain_ratio: 0.5,
        }
    }
}

/// The measurements behind [`is_oscillating`], worth logging next to the verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OscillationReport {
    /// Time-weighted mean of the signal over the window (signal units).
    pub mean: f64,
    /// Half peak-to-peak amplitude over the window divided by |mean| (or by max |value| if
    /// the mean is 0); dimensionless.
    pub relative_amplitude: f64,
    /// Crossings of the window mean, with a dead band of half an amplitude.
    pub mean_crossings: usize,
    /// Amplitude over the second half of the window / amplitude over the first half.
    pub sustain_ratio: f64,
    /// All three criteria met: a self-excited (sustained) oscillation, not settling.
    pub oscillating: bool,
}

/// Measures a signal (e.g. the flow-rate ratio or the membrane mid-point height) over the
/// last part of the run and decides whether it oscillates or settles; see
/// [`OscillationCriteria`]. A relative amplitude only makes sense for a signal whose mean
/// sets its scale, so prefer ratios and lengths to positions near a coordinate origin.
pub fn oscillation_report(
    times: &[f64],
    values: &[f64],
    criteria: &OscillationCriteria,
) -> OscillationReport {
    let n = times.len().min(values.len());
    let not_oscillating = |mean| OscillationReport {
        mean,
        relative_amplitude: 0.0,
        mean_crossings: 0,
        sustain_ratio: 0.0,
        oscillating: false,
    };
    if n < 2 {
        return not_oscillating(if n == 1 { values[0] } else { f64::NAN });
    }
    let (t0, t_end) = (times[0], times[n - 1]);
    let t_from = t_end - criteria.last_fraction.clamp(0.0, 1.0) * (t_end - t0);
    let t_mid = 0.5 * (t_from + t_end);
    let window: Vec<(f64, f64)> = (0..n)
        .filter(|&i| times[i] >= t_from)
        .map(|i| (times[i], values[i]))
        .collect();
    let mean = time_weighted_mean_between(&times[..n], &values[..n], t_from, t_end);
    let half_range = |pred: &dyn Fn(f64) -> bool| {
        let vs = || window.iter().filter(|(t, _)| pred(*t)).map(|&(_, v)| v);
        0.5 * (nan_max(vs()) - nan_min(vs()))
    };
    let amplitude = half_range(&|_| true);
    let scale = if mean != 0.0 {
        mean.abs()
    } else {
        nan_max(window.iter().map(|&(_, v)| v.abs()))
    };
    if !is_positive(amplitude) || !is_positive(scale) {
        return not_oscillating(mean);
    }
    // Sides of the mean: +1 above mean + a/2, −1 below mean − a/2, 0 in between.
    let mut side = 0i8;
    let mut mean_crossings = 0;
    for &(_, v) in &window {
        let now = if v > mean + 0.5 * amplitude {
            1
        } else if v < mean - 0.5 * amplitude {
            -1
        } else {
            0
        };
        if now != 0 {
            if side != 0 && now != side {
                mean_crossings += 1;
            }
            side = now;
        }
    }
    let first_half = half_range(&|t| t <= t_mid);
    let second_half = half_range(&|t| t >= t_mid);
    let sustain_ratio = if first_half > 0.0 {
        second_half / first_half
    } else {
        0.0
    };
    let relative_amplitude = amplitude / scale;
    OscillationReport {
        mean,
        relative_amplitude,
        mean_crossings,
        sustain_ratio,
        oscillating: relative_amplitude >= criteria.min_relative_amplitude
            && mean_crossings >= criteria.min_mean_crossings
            && sustain_ratio >= criteria.min_sustain_ratio,
    }
}

/// Whether the signal shows a sustained (self-excited) oscillation over the last part of
/// the run rather than settling, by [`oscillation_report`] with the given criteria.
pub fn is_oscillating(times: &[f64], values: &[f64], criteria: &OscillationCriteria) -> bool {
    oscillation_report(times, values, criteria).oscillating
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }

    /// Wraps into (−π, π] the way `atan2` reports an orientation.
    fn wrap(theta: f64) -> f64 {
        theta.sin().atan2(theta.cos())
    }

    #[test]
    fn unwrap_recovers_a_steady_rotation() {
        let truth: Vec<f64> = linspace(0.1, 0.1 + 7.0 * PI, 400);
        let wrapped: Vec<f64> = truth.iter().map(|&t| wrap(t)).collect();
        let unwrapped = unwrap_angles(&wrapped);
        for (u, t) in unwrapped.iter().zip(&truth) {
            assert!((u - t).abs() < 1e-9);
        }
        // Idempotent on unwrapped input.
        assert_eq!(unwrap_angles(&unwrapped), unwrapped);
        // Backwards rotation too.
        let back: Vec<f64> = truth.iter().map(|&t| wrap(-t)).collect();
        let ub = unwrap_angles(&back);
        assert!((ub[399] + truth[399]).abs() < 1e-9);
    }

    #[test]
    fn rigid_rotation_from_5_degrees_by_3_2_pi_gives_3_half_turns_and_1_6_rotations() {
        let theta0 = 5f64.to_radians();
        // θ(t) = θ0 + ωt sampled on t ∈ [0, 1] with ω = 3.2π, reported wrapped.
        let theta: Vec<f64> = linspace(0.0, 1.0, 500)
            .into_iter()
            .map(|t| wrap(theta0 + 3.2 * PI * t))
            .collect();
        // Verticals passed: 90°, 270°, 450° (630° is not reached: the end is 581°).
        assert_eq!(tumbling_half_turns(&theta), 3);
        assert!((full_rotations(&theta) - 1.6).abs() < 1e-9);
        assert_eq!(complete_rotations(&theta), 1);
        // The same clockwise.
        let cw: Vec<f64> = theta.iter().map(|&t| -t).collect();
        assert_eq!(tumbling_half_turns(&cw), 3);
        assert!((full_rotations(&cw) - 1.6).abs() < 1e-9);
    }

    #[test]
    fn jitter_at_a_vertical_crossing_is_not_double_counted() {
        // Rises from 0 to π through π/2 while dithering ±2° around it for a while.
        let mut theta: Vec<f64> = linspace(0.0, PI / 2.0 - 0.01, 50);
        for k in 0..40 {
            let jitter = if k % 2 == 0 { 2.0 } else { -2.0 };
            theta.push(PI / 2.0 + f64::to_radians(jitter));
        }
        theta.extend(linspace(PI / 2.0 + 0.01, PI, 50));
        assert_eq!(tumbling_half_turns(&theta), 1);
        // With no dead band the same series is (wrongly) counted many times: the test
        // above can fail.
        assert!(tumbling_half_turns_with(&theta, 0.0) > 10);
    }

    #[test]
    fn a_genuine_swing_past_the_vertical_and_back_counts_twice() {
        let mut theta = linspace(0.0, 2.0, 50); // past π/2 ≈ 1.571 by 24°
        theta.extend(linspace(2.0, 0.0, 50));
        assert_eq!(tumbling_half_turns(&theta), 2);
        assert!(full_rotations(&theta) < 1e-12);
    }

    #[test]
    fn start_at_the_vertical_is_not_a_crossing() {
        let up = linspace(PI / 2.0, PI, 50);
        let down = linspace(PI / 2.0, 0.0, 50);
        assert_eq!(tumbling_half_turns(&up), 0);
        assert_eq!(tumbling_half_turns(&down), 0);
    }

    #[test]
    fn characteristic_times_of_a_synthetic_run() {
        let times = linspace(0.0, 10.0, 1001);
        // β stays at 180° until t = 2, then falls 10° per unit time
        let ramp = |ts: &[f64]| -> Vec<f64> {
            ts.iter()
                .map(|&t| {
                    if t < 2.0 {
                        180.0
                    } else {
                        180.0 - 10.0 * (t - 2.0)
                    }
                })
                .collect()
        };
        let beta = ramp(&times);
        let t_sb = symmetry_break_time(&times, &beta).unwrap();
        // β crosses 175 at t = 2.5 exactly (linear β: the interpolation is exact), not at
        // the first sample after it (2.51)
        assert!((t_sb - 2.5).abs() < 1e-9, "t_sb = {t_sb}");
        // between samples 0.1 apart: still the crossing, not a sample time
        let coarse: Vec<f64> = times.iter().step_by(10).copied().collect();
        let cb: Vec<f64> = beta.iter().step_by(10).copied().collect();
        let t = symmetry_break_time(&coarse, &cb).unwrap();
        assert!((t - 2.5).abs() < 1e-9, "t_sb = {t}");
        let off: Vec<f64> = coarse.iter().map(|t| t + 0.03).collect();
        let ob = ramp(&off);
        let t = symmetry_break_time(&off, &ob).unwrap();
        assert!((t - 2.5).abs() < 1e-9, "t_sb = {t}");
        let d_ee: Vec<f64> = times.iter().map(|&t| 1.0 + (t - 6.0).powi(2)).collect();
        let t_p = turning_point_time(&times, &d_ee).unwrap();
        assert!((t_p - 6.0).abs() < 1e-9);
        assert!((deformation_time(Some(t_sb), Some(t_p)).unwrap() - 3.5).abs() < 1e-9);
        assert_eq!(deformation_time(None, Some(t_p)), None);
        assert_eq!(symmetry_break_time(&times, &vec![180.0; times.len()]), None);
    }

    #[test]
    fn contraction_of_a_straight_filament_is_zero() {
        assert_eq!(fractional_contraction(&[0.3; 20], 0.3), 0.0);
        assert!((fractional_contraction(&[0.3, 0.2, 0.09, 0.25], 0.3) - 0.7).abs() < 1e-12);
    }

    #[test]
    fn recurrence_time_ignores_shallow_minima() {
        let l = 0.3;
        let period = 4.0;
        let times = linspace(0.0, 20.0, 2001);
        // Deep contractions (0.3 L) every `period`, minima at t = 2, 6, 10, 14, 18, plus
        // a fast 0.01 L ripple whose minima must be ignored. The ripple period divides the
        // deep minima times, so it shifts every deep minimum equally and t_r stays exact.
        let d_ee: Vec<f64> = times
            .iter()
            .map(|&t| {
                let deep = 0.15 * l * (1.0 - (2.0 * PI * t / period).cos());
                let ripple = 0.005 * l * (2.0 * PI * t / 0.25).sin();
                l - deep + ripple
            })
            .collect();
        let minima = prominent_minima(&d_ee, RECURRENCE_PROMINENCE_FRAC * l);
        assert_eq!(minima.len(), 5, "minima at {minima:?}");
        let t_r = recurrence_time(&times, &d_ee, l).unwrap();
        assert!((t_r - period).abs() < 0.02, "t_r = {t_r}");
        // A rigid filament has no turning points.
        assert_eq!(recurrence_time(&times, &vec![l; times.len()], l), None);
    }

    #[test]
    fn time_at_angle_of_a_linear_ramp_is_uniform() {
        let times = linspace(0.0, 3.0, 53);
        let angles = linspace(0.0, 180.0, 53);
        let edges = linspace(0.0, 180.0, 19); // 10° bins, not aligned with the samples
        let phi = time_at_angle_distribution(&times, &angles, &edges);
        assert_eq!(phi.len(), 18);
        for p in &phi {
            assert!((p - 1.0 / 18.0).abs() < 1e-12, "φ = {phi:?}");
        }
        assert!((mean_angle(&times, &angles) - 90.0).abs() < 1e-9);
        assert_eq!(min_angle(&angles), 0.0);
    }

    #[test]
    fn time_at_angle_is_time_weighted() {
        // 3 time units at 10°, then 1 time unit at 50° (the jump takes no time).
        let times = [0.0, 3.0, 3.0, 4.0];
        let angles = [10.0, 10.0, 50.0, 50.0];
        let edges = [0.0, 20.0, 40.0, 60.0];
        let phi = time_at_angle_distribution(&times, &angles, &edges);
        assert!((phi[0] - 0.75).abs() < 1e-12);
        assert!(phi[1].abs() < 1e-12);
        assert!((phi[2] - 0.25).abs() < 1e-12);
        assert!((mean_angle(&times, &angles) - 20.0).abs() < 1e-12);
        // A sample exactly on the top edge belongs to the last bin.
        let phi_top = time_at_angle_distribution(&[0.0, 1.0], &[60.0, 60.0], &edges);
        assert_eq!(phi_top, vec![0.0, 0.0, 1.0]);
    }

    #[test]
    fn mean_over_the_last_quarter() {
        let times = linspace(0.0, 10.0, 11);
        // The window [7.5, 10] starts between samples; a linear signal is integrated exactly.
        assert!((mean_over_last_fraction(&times, &times, 0.25) - 8.75).abs() < 1e-12);
        let ones = vec![2.0; 11];
        assert!((mean_over_last_fraction(&times, &ones, 0.25) - 2.0).abs() < 1e-12);
        assert_eq!(mean_over_last_fraction(&times, &times, 0.0), 10.0);
        assert!((mean_over_last_fraction(&times, &times, 1.0) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn sustained_oscillation_is_told_apart_from_settling() {
        let times = linspace(0.0, 40.0, 4001);
        let criteria = OscillationCriteria::default();
        let sustained: Vec<f64> = times
            .iter()
            .map(|&t| 1.0 + 0.1 * (2.0 * PI * t / 1.5).sin())
            .collect();
        let report = oscillation_report(&times, &sustained, &criteria);
        assert!(report.oscillating, "{report:?}");
        assert!((report.relative_amplitude - 0.1).abs() < 2e-3);
        let settling: Vec<f64> = times
            .iter()
            .map(|&t| 1.0 + 0.5 * (-t / 8.0).exp())
            .collect();
        assert!(!is_oscillating(&times, &settling, &criteria));
        // Ringing that is still large in the window but decays (by e^{-1} over half the
        // window) is settling, not self-excited: only the sustain criterion rejects it.
        let ringing: Vec<f64> = times
            .iter()
            .map(|&t| 1.0 + 20.0 * (-t / 5.0).exp() * (2.0 * PI * t / 1.5).sin())
            .collect();
        let report = oscillation_report(&times, &ringing, &criteria);
        assert!(report.relative_amplitude > 0.01 && report.mean_crossings >= 4);
        assert!(!report.oscillating, "{report:?}");
        // A tiny oscillation below 1 % of the mean is settled.
        let tiny: Vec<f64> = times
            .iter()
            .map(|&t| 1.0 + 0.001 * (2.0 * PI * t / 1.5).sin())
            .collect();
        assert!(!is_oscillating(&times, &tiny, &criteria));
        assert!(!is_oscillating(&times, &vec![1.0; times.len()], &criteria));
    }
}
