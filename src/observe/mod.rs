//! Observables: pure functions of filament shapes, time series and velocity
//! profiles. Nothing here changes a simulation: the recorder samples its state into these
//! inputs (and [`fields`] reads a simulation's velocity field for pictures) and the campaign
//! store keeps what they return.
//!
//! | submodule | owns |
//! |---|---|
//! | [`shape`] | per-instant quantities of one set of Lagrangian points (ε, d_ee, θ, β, curvature,
//! centroid) |
//! | [`series`] | reductions over time (unwrapping, tumbling counts, t_sb/t_p/t_d/t_r, time
//! averages, oscillation test, time-at-angle) |
//! | [`flow`] | flow rates through a channel cross-section and velocity profiles |
//! | [`fields`] | vorticity, stream function and cell-centre velocity of a MAC field (for pictures)
//! |
//! | [`classify`] | the orbit class (rigid / springy / C / S / complex) from the minimum exterior
//! angle |
//! | [`summary`] | the per-instant record [`ShapeObservations`] and its reduction
//! [`FilamentSummary`] |
//!
//! Conventions: shapes are `&[[f64; 2]]`, the points `X_0 … X_{N−1}` of one filament in
//! arc-length order. Per-instant angles are radians (θ) except the exterior angle β, which is
//! degrees because its class thresholds are quoted in degrees. Summaries report every angle
//! in degrees. Reductions (min/max) propagate NaN so a corrupted sample stays visible.

pub mod classify;
pub mod fields;
pub mod flow;
pub mod series;
pub mod shape;
pub mod summary;

pub use classify::OrbitClass;
pub use flow::{flow_rate, flow_rate_ratio, flow_rate_split, max_velocity, u_profile_at_x};
pub use series::{
    complete_rotations, deformation_time, fractional_contraction, full_rotations, is_oscillating,
    mean_angle, mean_over_last_fraction, min_angle, recurrence_time, symmetry_break_time,
    time_at_angle_distribution, tumbling_half_turns, turning_point_time, unwrap_angles,
};
pub use shape::{
    alpha_from_theta, centroid, curvature_sign_change, end_to_end, exterior_angle_mid,
    length_error, length_error_percent, orientation, percent_length_change, separation,
};
pub use summary::{FilamentSummary, ShapeObservations, summarize};

/// Largest value, NaN if any value is NaN; NaN for an empty input.
pub(crate) fn nan_max(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut best = f64::NAN;
    for (i, v) in values.into_iter().enumerate() {
        if v.is_nan() {
            return f64::NAN;
        }
        if i == 0 || v > best {
            best = v;
        }
    }
    best
}

/// Smallest value, NaN if any value is NaN; NaN for an empty input.
pub(crate) fn nan_min(values: impl IntoIterator<Item = f64>) -> f64 {
    -nan_max(values.into_iter().map(|v| -v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_reductions_propagate_nan_and_handle_empty() {
        assert_eq!(nan_max([1.0, 3.0, 2.0]), 3.0);
        assert_eq!(nan_min([1.0, -3.0, 2.0]), -3.0);
        assert!(nan_max([1.0, f64::NAN, 2.0]).is_nan());
        assert!(nan_min([f64::NAN]).is_nan());
        assert!(nan_max(std::iter::empty()).is_nan());
    }
}
