//! Flow rates through a channel cross-section and velocity profiles: the membrane's
//! flow-rate split Q_bottom / Q_top (thesis Ch. 6) and the wavy-channel profiles and
//! maximum velocity.
//!
//! A profile is a MAC column: `u` sampled at the cell centres `ys` (for the grid,
//! y_j = (j + ½)·h) between walls at `y_bottom` and `y_top`. Each value stands for its
//! whole cell, so flow rates use the midpoint rule Q = Σ u_j·(cell height), the same
//! discrete flux the solver conserves.

use crate::grid::Grid;

/// Cell faces of a column of cell centres: the walls at the ends and midway between
/// neighbouring centres inside (n + 1 values for n centres).
fn cell_faces(ys: &[f64], y_bottom: f64, y_top: f64) -> Vec<f64> {
    let mut faces = Vec::with_capacity(ys.len() + 1);
    faces.push(y_bottom);
    faces.extend(ys.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    faces.push(y_top);
    faces
}

fn check_profile(ys: &[f64], u: &[f64]) {
    assert_eq!(
        ys.len(),
        u.len(),
        "profile heights and velocities differ in length"
    );
    assert!(
        ys.windows(2).all(|w| w[1] > w[0]),
        "profile heights must be strictly increasing"
    );
}

/// Flow rate per unit depth through the whole column, Q = Σ u_j·(cell height).
///
/// # Panics
/// If `ys` and `u` differ in length or `ys` is not strictly increasing.
pub fn flow_rate(ys: &[f64], u: &[f64], y_bottom: f64, y_top: f64) -> f64 {
    let (bottom, top) = flow_rate_split(ys, u, y_bottom, y_bottom, y_top);
    bottom + top
}

/// Flow rates below and above `y_split`: (Q_bottom, Q_top), Q_bottom = ∫_{y_bottom}^{y_split}
/// u dy and Q_top = ∫_{y_split}^{y_top} u dy with u constant over each cell (midpoint rule).
/// The cell containing `y_split` is shared by the linear fraction of its height on each
/// side, so Q_bottom + Q_top is always the column's [`flow_rate`]. `y_split` outside the
/// walls is clamped to them. For the membrane, `y_split` is its height at the section.
///
/// # Panics
/// If `ys` and `u` differ in length or `ys` is not strictly increasing.
pub fn flow_rate_split(
    ys: &[f64],
    u: &[f64],
    y_split: f64,
    y_bottom: f64,
    y_top: f64,
) -> (f64, f64) {
    check_profile(ys, u);
    let y_split = y_split.clamp(y_bottom, y_top);
    let faces = cell_faces(ys, y_bottom, y_top);
    let mut bottom = 0.0;
    let mut top = 0.0;
    for (j, &uj) in u.iter().enumerate() {
        let (lo, hi) = (faces[j], faces[j + 1]);
        let below = (y_split.min(hi) - lo).max(0.0);
        let above = (hi - y_split.max(lo)).max(0.0);
        bottom += uj * below;
        top += uj * above;
    }
    (bottom, top)
}

/// Flow-rate ratio Q_bottom / Q_top of [`flow_rate_split`] (1 for a symmetric profile
/// split at mid-height).
pub fn flow_rate_ratio(ys: &[f64], u: &[f64], y_split: f64, y_bottom: f64, y_top: f64) -> f64 {
    let (bottom, top) = flow_rate_split(ys, u, y_split, y_bottom, y_top);
    bottom / top
}

/// Maximum velocity of a profile (the largest value, signed); NaN if empty or any NaN.
pub fn max_velocity(u_profile: &[f64]) -> f64 {
    super::nan_max(u_profile.iter().copied())
}

/// Height and value of the profile's maximum: `(y, u_max)`, first one if tied; `None` if
/// empty or any value is NaN.
pub fn max_velocity_location(ys: &[f64], u_profile: &[f64]) -> Option<(f64, f64)> {
    if u_profile.iter().any(|v| v.is_nan()) {
        return None;
    }
    ys.iter()
        .zip(u_profile)
        .fold(None, |best: Option<(f64, f64)>, (&y, &v)| match best {
            Some((_, bv)) if bv >= v => best,
            _ => Some((y, v)),
        })
}

/// The x-velocity column at station `x` from the MAC `u` field (row-major, `j·nx + i`, on
/// vertical faces x_i = i·hx): returns `(ys, u)` at the cell centres y_j = (j + ½)·hy,
/// linearly interpolated in x between the two neighbouring faces. x is periodic with
/// period `lx`, so any x is accepted.
///
/// # Panics
/// If `u.len()` is not `nx·ny`.
pub fn u_profile_at_x(grid: &Grid, u: &[f64], x: f64) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(
        u.len(),
        grid.nx * grid.ny,
        "u field does not match the grid"
    );
    let s = x.rem_euclid(grid.lx) / grid.hx;
    // rem_euclid can round up to lx itself; the modulo keeps the face index in range.
    let left = (s.floor() as usize) % grid.nx;
    let right = (left + 1) % grid.nx;
    let weight = s - s.floor();
    let ys = (0..grid.ny).map(|j| (j as f64 + 0.5) * grid.hy).collect();
    let profile = (0..grid.ny)
        .map(|j| (1.0 - weight) * u[j * grid.nx + left] + weight * u[j * grid.nx + right])
        .collect();
    (ys, profile)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Plane Poiseuille profile 6y(1 − y) (mean velocity 1) at the centres of n cells on
    /// [0, 1].
    fn poiseuille(n: usize) -> (Vec<f64>, Vec<f64>) {
        let h = 1.0 / n as f64;
        let ys: Vec<f64> = (0..n).map(|j| (j as f64 + 0.5) * h).collect();
        let u = ys.iter().map(|&y| 6.0 * y * (1.0 - y)).collect();
        (ys, u)
    }

    /// ∫_0^y 6η(1 − η) dη.
    fn poiseuille_flux_below(y: f64) -> f64 {
        3.0 * y * y - 2.0 * y * y * y
    }

    #[test]
    fn poiseuille_split_at_mid_height_is_one() {
        let (ys, u) = poiseuille(128);
        assert!((flow_rate_ratio(&ys, &u, 0.5, 0.0, 1.0) - 1.0).abs() < 1e-12);
        assert!((flow_rate(&ys, &u, 0.0, 1.0) - 1.0).abs() < 1e-4);
    }

    #[test]
    fn poiseuille_split_at_a_quarter_matches_the_analytic_ratio() {
        let (ys, u) = poiseuille(128);
        // ∫_0^0.25 / ∫_0.25^1 = 0.15625 / 0.84375 = 0.185185…
        let exact = poiseuille_flux_below(0.25) / (1.0 - poiseuille_flux_below(0.25));
        assert!((exact - 0.15625 / 0.84375).abs() < 1e-15);
        let ratio = flow_rate_ratio(&ys, &u, 0.25, 0.0, 1.0);
        assert!((ratio - exact).abs() < 1e-3 * exact, "{ratio} vs {exact}");
    }

    #[test]
    fn split_inside_a_cell_uses_the_linear_fraction() {
        let (ys, u) = poiseuille(128);
        let y_split = 0.3 + 1.0 / 384.0; // a third of the way into a cell
        let (bottom, top) = flow_rate_split(&ys, &u, y_split, 0.0, 1.0);
        let exact = poiseuille_flux_below(y_split);
        assert!((bottom - exact).abs() < 1e-3 * exact, "{bottom} vs {exact}");
        assert!((bottom + top - flow_rate(&ys, &u, 0.0, 1.0)).abs() < 1e-14);
        // A uniform profile splits exactly by height.
        let ones = vec![2.0; 128];
        let (b1, t1) = flow_rate_split(&ys, &ones, y_split, 0.0, 1.0);
        assert!((b1 - 2.0 * y_split).abs() < 1e-13 && (t1 - 2.0 * (1.0 - y_split)).abs() < 1e-13);
        // Clamped outside the walls.
        assert_eq!(flow_rate_split(&ys, &ones, -1.0, 0.0, 1.0).0, 0.0);
    }

    #[test]
    fn max_velocity_of_poiseuille_is_near_1_5_at_the_centre() {
        let (ys, u) = poiseuille(64);
        let umax = max_velocity(&u);
        assert!((umax - 1.5).abs() < 1e-3);
        let (y, v) = max_velocity_location(&ys, &u).unwrap();
        assert_eq!(v, umax);
        assert!((y - 0.5).abs() <= 1.0 / 64.0);
        assert!(max_velocity(&[]).is_nan());
    }

    #[test]
    fn profile_at_x_interpolates_between_faces_and_wraps() {
        let grid = Grid::new(8, 16, 2.0, 1.0).unwrap();
        // u = x + 10·y at the faces: linear in x, so interpolation is exact inside.
        let mut u = vec![0.0; grid.nx * grid.ny];
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let (x, y) = grid.u_pos(i, j);
                u[j * grid.nx + i] = x + 10.0 * y;
            }
        }
        let (ys, profile) = u_profile_at_x(&grid, &u, 0.6);
        assert_eq!(ys.len(), 16);
        for (y, p) in ys.iter().zip(&profile) {
            assert!((p - (0.6 + 10.0 * y)).abs() < 1e-12);
        }
        let (_, wrapped) = u_profile_at_x(&grid, &u, 0.6 + 2.0 * grid.lx);
        for (a, b) in profile.iter().zip(&wrapped) {
            assert!((a - b).abs() < 1e-12);
        }
        // On a face the value is the face value; past the last face it wraps to face 0.
        let (_, at_face) = u_profile_at_x(&grid, &u, 0.5);
        assert_eq!(at_face[3], u[3 * grid.nx + 2]);
        let (_, past_last) = u_profile_at_x(&grid, &u, 1.875);
        let expected = 0.5 * (u[grid.nx - 1] + u[0]);
        assert!((past_last[0] - expected).abs() < 1e-12);
    }
}
