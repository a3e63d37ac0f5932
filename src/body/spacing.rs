//! Keeping a filament's Lagrangian points evenly spread without touching its physics.
//!
//! Why: with points closer than the kernel can resolve (Δs ≈ h/2), link-length patterns of
//! wavelength below ≈ 3h spread to almost no force on the grid, so the fluid never pushes them
//! back, while the grid-position dependence of interpolation keeps feeding them. They grow
//! without bound in an unstressed filament (measured: 1 % → 5–10 % over t = 3 at the orbit
//! map's defaults, all of it in the short modes), inflating `contraction` and softening the
//! bending term, which uses the rest spacing.
//!
//! The fix is kinematic: after each step the link lengths are split into a cosine series along
//! the filament, the modes shorter than `cutoff` are removed, and each point slides along its
//! tangent to the arc length the filtered lengths give it. The long modes, where the physical
//! stretch lives (a free filament's tension profile spans its whole length), are kept exactly;
//! the removed modes each sum to zero over the links, so the total length is unchanged, and the
//! held points (ends, tethers) do not move. A slide along the tangent changes the shape only at
//! second order in the slide, which is a small fraction of Δs per step.

//!
//! Accountability (issue 33, SPEC §11 "filters are accountable"): the body records, per step,
//! the length error of the state before the filter, the RMS change of the link lengths and the
//! elastic energy the filter removed ([`Filtered`]); the stability guard and the recorder use
//! the state before the filter, and a case whose filter removes more than
//! [`FLAG_ENERGY_FRACTION`] of its elastic energy is flagged. This is tangential
//! redistribution, exact only where the dynamics do not depend on the parametrisation
//! (Hou, Lowengrub & Shelley 1994); the energy it removes is the measure of how far that is
//! from true here.

use std::cell::RefCell;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::rc::Rc;

/// A case whose filters (spacing and bend) remove, over the run, more than this fraction of
/// the largest elastic energy its filaments reach is flagged (`filter_flagged`).
pub const FLAG_ENERGY_FRACTION: f64 = 0.1;

/// What the filters (spacing, then bend) did to one body at one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Filtered {
    /// Length error ε (largest |l²/ds² − 1| over the links) before the filter.
    pub length_error_before: f64,
    /// RMS over the links of the change of the link length, in units of ds.
    pub link_norm: f64,
    /// Elastic energy before minus after the filter (positive: removed).
    pub energy: f64,
}

/// RMS over the links of `(|after link| − |before link|)/ds`.
pub fn link_change_norm(before: &[[f64; 2]], after: &[[f64; 2]], ds: f64) -> f64 {
    let m = before.len().saturating_sub(1);
    if m == 0 {
        return 0.0;
    }
    let sum: f64 = before
        .windows(2)
        .zip(after.windows(2))
        .map(|(b, a)| ((dist(a[0], a[1]) - dist(b[0], b[1])) / ds).powi(2))
        .sum();
    (sum / m as f64).sqrt()
}

/// Removes link-length modes of wavelength below `cutoff` (in length units) from the points
/// `first..=last` of `points`, keeping `points[first]` and `points[last]` where they are.
/// Does nothing with fewer than three links in the range.
pub fn filter_spacing(points: &mut [[f64; 2]], first: usize, last: usize, cutoff: f64) {
    if last <= first + 2 || cutoff.is_nan() || cutoff <= 0.0 {
        return;
    }
    let pts = &mut points[first..=last];
    let Some((links, length)) = links_and_length(pts) else {
        return;
    };
    let m = links.len();
    // Cosine mode j (DCT-II) has wavelength 2·length/j; keep j ≤ 2·length/cutoff.
    let keep = ((2.0 * length / cutoff).floor() as usize).min(m - 1);
    if keep == m - 1 {
        return;
    }
    // Removed part of each link: the modes above `keep` (orthogonal, so project directly).
    let mut removed = vec![0.0; m];
    for_each_short_mode(&links, keep, |coeff, row| {
        for (r, b) in removed.iter_mut().zip(row) {
            *r += coeff * b;
        }
    });
    // Arc-length shift of each interior point: the cumulative removed length before it.
    let tangents: Vec<[f64; 2]> = (1..m)
        .map(|k| {
            let d = sub(pts[k + 1], pts[k - 1]);
            let n = norm(d);
            if n > 0.0 {
                [d[0] / n, d[1] / n]
            } else {
                [0.0; 2]
            }
        })
        .collect();
    let mut shift = 0.0;
    for k in 1..m {
        shift -= removed[k - 1];
        let t = tangents[k - 1];
        pts[k][0] += shift * t[0];
        pts[k][1] += shift * t[1];
    }
}

/// Removes the bend modes of wavelength below `cutoff` (length units) from the points
/// `first..=last`, keeping `points[first]` and `points[last]` where they are.
///
/// Why: with points much closer than the kernel's width (ds = 0.26σ in the two-filament
/// campaign) a bend a link or two long spreads to almost no force, so the fluid never undoes
/// it, and once the spacing filter holds the links even, a compressed soft filament takes up
/// its compression in such kinks (results/every_knob/link_turns.md). The turn angles at the
/// interior points are split into a cosine series (DCT-II) and the modes shorter than `cutoff`
/// dropped; the points are rebuilt from `points[first]` with the same link lengths, turned
/// about it so the chord keeps its direction, and the chord's remaining length change is taken
/// out along it in proportion to arc length. A uniform bend (a circular arc) is one mode and is
/// untouched. Does nothing with fewer than three links in the range.
pub fn filter_bends(points: &mut [[f64; 2]], first: usize, last: usize, cutoff: f64) {
    if last <= first + 2 || cutoff.is_nan() || cutoff <= 0.0 {
        return;
    }
    let pts = &mut points[first..=last];
    let Some((links, length)) = links_and_length(pts) else {
        return;
    };
    if links.iter().any(|&l| l <= 0.0) {
        return;
    }
    let m = links.len();
    // m − 1 turns over the interior points; mode j is taken to have wavelength 2·length/j (as
    // the spacing filter's; the turns span (m − 1)/m of the length, so this keeps modes down to
    // (m − 1)/m of the cutoff, 0.7 % finer at m = 148)
    let turns_count = m - 1;
    let keep = ((2.0 * length / cutoff).floor() as usize).min(turns_count - 1);
    if keep == turns_count - 1 {
        return;
    }
    let turns = turn_angles(pts);
    let mut kept = turns.clone();
    for_each_short_mode(&turns, keep, |coeff, row| {
        for (k, b) in kept.iter_mut().zip(row) {
            *k -= coeff * b;
        }
    });
    // rebuild from the first point with the first link's direction and the kept turns
    let mut rebuilt = vec![pts[0]];
    let mut angle = direction(pts[0], pts[1]);
    for (i, l) in links.iter().enumerate() {
        if i > 0 {
            angle += kept[i - 1];
        }
        let q = rebuilt[i];
        rebuilt.push([q[0] + l * angle.cos(), q[1] + l * angle.sin()]);
    }
    // turn about the first point so the chord keeps its direction; a chord much shorter than
    // the filament (ends nearly meeting) leaves that direction ill-defined, so it is not turned
    let (chord, new_chord) = (sub(pts[m], pts[0]), sub(rebuilt[m], pts[0]));
    if norm(chord) > 0.1 * length {
        let rot = chord[1].atan2(chord[0]) - new_chord[1].atan2(new_chord[0]);
        let (c, s) = (rot.cos(), rot.sin());
        for q in rebuilt.iter_mut() {
            let d = sub(*q, pts[0]);
            *q = [
                pts[0][0] + c * d[0] - s * d[1],
                pts[0][1] + s * d[0] + c * d[1],
            ];
        }
    }
    let miss = sub(rebuilt[m], pts[m]);
    let mut arc = 0.0;
    for k in 1..m {
        arc += links[k - 1];
        let f = arc / length;
        pts[k] = [rebuilt[k][0] - f * miss[0], rebuilt[k][1] - f * miss[1]];
    }
}

/// The links of a polyline and their summed length; `None` if that length is not positive.
fn links_and_length(pts: &[[f64; 2]]) -> Option<(Vec<f64>, f64)> {
    let links: Vec<f64> = pts.windows(2).map(|w| dist(w[0], w[1])).collect();
    let length: f64 = links.iter().sum();
    (!length.is_nan() && length > 0.0).then_some((links, length))
}

/// Calls `f(coefficient, row)` for each cosine mode (DCT-II) of `values` above `keep`, with
/// the mode's basis row and its coefficient (orthogonal modes, so a direct projection).
fn for_each_short_mode(values: &[f64], keep: usize, mut f: impl FnMut(f64, &[f64])) {
    let n = values.len();
    let (basis, first_row) = cosine_basis(n, keep + 1);
    for j in keep + 1..n {
        let row = &basis[(j - first_row) * n..(j - first_row + 1) * n];
        let coeff: f64 = values.iter().zip(row).map(|(v, b)| v * b).sum::<f64>() * 2.0 / n as f64;
        f(coeff, row);
    }
}

/// Direction of the link from `a` to `b`, radians.
fn direction(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[1] - a[1]).atan2(b[0] - a[0])
}

/// The turn between each pair of adjacent links of a polyline (radians in [−π, π); 0 on a
/// straight line, ±π where a link folds back onto its neighbour).
pub fn turn_angles(points: &[[f64; 2]]) -> Vec<f64> {
    let dirs: Vec<f64> = points.windows(2).map(|w| direction(w[0], w[1])).collect();
    dirs.windows(2)
        .map(|d| (d[1] - d[0] + PI).rem_euclid(2.0 * PI) - PI)
        .collect()
}

thread_local! {
    /// The DCT-II basis of each link count met so far on this thread.
    static BASES: RefCell<HashMap<usize, Rc<[f64]>>> = RefCell::new(HashMap::new());
}

/// Rows `from..m` of `cos(π j (i + ½)/m)`, i in 0..m, row j at `(j − from)·m`.
fn cosine_rows(m: usize, from: usize) -> Rc<[f64]> {
    (from * m..m * m)
        .map(|k| {
            let (j, i) = (k / m, k % m);
            (PI * j as f64 * (i as f64 + 0.5) / m as f64).cos()
        })
        .collect()
}

/// The filter's cosine basis from row `needed` on, and the index of its first row: the whole
/// table, kept per link count and thread, because evaluating it afresh was 8 % of a
/// two-filament step at N = 149 (perf, one thread); past 1024 links (8 MB) only the rows the
/// call needs, made for it. The same expression either way, so the filter is bitwise unchanged.
fn cosine_basis(m: usize, needed: usize) -> (Rc<[f64]>, usize) {
    if m > 1024 {
        return (cosine_rows(m, needed), needed);
    }
    let table = BASES.with(|b| {
        b.borrow_mut()
            .entry(m)
            .or_insert_with(|| cosine_rows(m, 0))
            .clone()
    });
    (table, 0)
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn norm(a: [f64; 2]) -> f64 {
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    norm(sub(b, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn links(p: &[[f64; 2]]) -> Vec<f64> {
        p.windows(2).map(|w| dist(w[0], w[1])).collect()
    }

    /// Points on the x axis with link lengths `ds·(1 + a·cos(π·j·(i+½)/m))`.
    fn line_with_mode(m: usize, ds: f64, j: usize, a: f64) -> Vec<[f64; 2]> {
        let mut x = 0.0;
        let mut p = vec![[0.0, 0.0]];
        for i in 0..m {
            x += ds * (1.0 + a * (PI * j as f64 * (i as f64 + 0.5) / m as f64).cos());
            p.push([x, 0.0]);
        }
        p
    }

    #[test]
    fn removes_short_modes_keeps_long_ones_ends_and_length() {
        let (m, ds) = (25, 0.004);
        let length = m as f64 * ds;
        let cutoff = 4.0 * 0.0078125; // 4h at h = 1/128: keeps modes j ≤ 6
        // A long mode (j = 2, wavelength L) is the physical stretch profile: untouched.
        let mut long = line_with_mode(m, ds, 2, 0.01);
        let before = long.clone();
        filter_spacing(&mut long, 0, m, cutoff);
        for (a, b) in long.iter().zip(&before) {
            assert!((a[0] - b[0]).abs() < 1e-15 && (a[1] - b[1]).abs() < 1e-15);
        }
        // A short mode (j = 16, wavelength ≈ 1.6h) is removed: every link back to the mean.
        let mut short = line_with_mode(m, ds, 16, 0.2);
        let end = short[m];
        filter_spacing(&mut short, 0, m, cutoff);
        assert_eq!(short[0], [0.0, 0.0]);
        assert_eq!(short[m], end, "the last point must not move");
        let l = links(&short);
        let mean = l.iter().sum::<f64>() / m as f64;
        assert!(
            (mean * m as f64 - length).abs() < 1e-14,
            "total length kept"
        );
        let worst = l.iter().map(|x| (x / mean - 1.0).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-12, "short mode left: {worst}");
    }

    /// Past 1024 links the filter makes only the rows it needs instead of keeping the table:
    /// the same numbers, bitwise, and a short mode is still removed.
    #[test]
    fn a_long_line_uses_the_needed_rows_and_gets_the_same_basis() {
        let m = 1100;
        let (rows, first) = cosine_basis(m, 900);
        assert_eq!(first, 900);
        assert_eq!(rows[..], cosine_rows(m, 0)[900 * m..]);
        let mut short = line_with_mode(m, 1e-4, 1000, 0.2);
        filter_spacing(&mut short, 0, m, 4.0 * 1e-4); // keeps j ≤ 550
        let l = links(&short);
        let mean = l.iter().sum::<f64>() / m as f64;
        let worst = l.iter().map(|x| (x / mean - 1.0).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-10, "short mode left: {worst}");
    }

    #[test]
    fn a_mixed_pattern_keeps_exactly_its_long_part() {
        let (m, ds) = (30, 0.01);
        let cutoff = 0.05; // keeps j ≤ 12
        let long_only = line_with_mode(m, ds, 3, 0.02);
        let mut mixed = long_only.clone();
        // Add a short mode to the link lengths, then rebuild positions.
        let mut x = 0.0;
        for i in 0..m {
            let l_long = long_only[i + 1][0] - long_only[i][0];
            x += l_long + ds * 0.1 * (PI * 20.0 * (i as f64 + 0.5) / m as f64).cos();
            mixed[i + 1] = [x, 0.0];
        }
        filter_spacing(&mut mixed, 0, m, cutoff);
        for (a, b) in mixed.iter().zip(&long_only) {
            assert!((a[0] - b[0]).abs() < 1e-13, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn points_slide_along_a_curve_without_leaving_it() {
        // Uneven points on a circle of radius r (slides up to ≈ 0.15 Δs): after filtering they
        // are still on it to second order in the slide (≈ δ²/r), and the held end points stay.
        let (m, r) = (24, 0.05);
        let mut p: Vec<[f64; 2]> = (0..=m)
            .map(|i| {
                let s = i as f64 / m as f64;
                let a = 1.5 * (s + 0.004 * (PI * 18.0 * s).sin());
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        let spread_before = {
            let l = links(&p);
            l.iter().cloned().fold(0.0, f64::max) / l.iter().cloned().fold(1.0, f64::min)
        };
        let (a0, an) = (p[0], p[m]);
        filter_spacing(&mut p, 0, m, 0.02);
        assert_eq!((p[0], p[m]), (a0, an));
        let off = p.iter().map(|q| (norm(*q) - r).abs()).fold(0.0, f64::max);
        assert!(off < 1e-4 * r, "left the circle by {off}");
        let l = links(&p);
        let spread_after =
            l.iter().cloned().fold(0.0, f64::max) / l.iter().cloned().fold(1.0, f64::min);
        assert!(spread_after < 1.0 + 0.2 * (spread_before - 1.0));
    }

    fn max_turn(p: &[[f64; 2]]) -> f64 {
        turn_angles(p).iter().map(|t| t.abs()).fold(0.0, f64::max)
    }

    /// A circular arc bends uniformly, one cosine mode: the bend filter leaves it as it is.
    #[test]
    fn a_circular_arc_keeps_its_shape_under_the_bend_filter() {
        let (m, r) = (60, 0.05);
        let arc: Vec<[f64; 2]> = (0..=m)
            .map(|i| {
                let a = 2.0 * i as f64 / m as f64;
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        let mut p = arc.clone();
        filter_bends(&mut p, 0, m, 0.02);
        let off = p
            .iter()
            .zip(&arc)
            .map(|(a, b)| dist(*a, *b))
            .fold(0.0, f64::max);
        assert!(off < 1e-12, "the arc moved by {off}");
    }

    /// A single-link kink on a straight filament (a 60° step over one link of 150) is a bend
    /// far shorter than the cutoff: the filter takes it out and the held ends stay. The
    /// straightened filament spans the kink's chord deficit ds(1 − cos 60°) = L/300 more
    /// between the same ends, so its links shorten evenly by at most that, 0.33 %.
    #[test]
    fn a_single_link_kink_is_taken_out_and_the_ends_stay() {
        let (m, ds) = (150, 0.002);
        let mut p: Vec<[f64; 2]> = (0..=m).map(|i| [i as f64 * ds, 0.0]).collect();
        for q in p.iter_mut().skip(76) {
            q[1] += ds * (PI / 3.0).sin();
            q[0] -= ds * (1.0 - (PI / 3.0).cos());
        }
        let before = links(&p);
        let (a0, an) = (p[0], p[m]);
        assert!(max_turn(&p) > 1.0, "the kink is there: {}", max_turn(&p));
        filter_bends(&mut p, 0, m, 4.0 * 0.0078125);
        assert_eq!((p[0], p[m]), (a0, an), "the held ends moved");
        assert!(max_turn(&p) < 0.1, "kink left: {} rad", max_turn(&p));
        let after = links(&p);
        let worst = before
            .iter()
            .zip(&after)
            .map(|(b, a)| (a / b - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1.0 / 300.0, "links changed by {worst}");
        let total = |l: &[f64]| l.iter().sum::<f64>();
        assert!((total(&after) / total(&before) - 1.0).abs() < 1.0 / 300.0);
    }

    /// With held points at both ends (a range starting at point 3 and ending 3 before the
    /// last), the bend filter leaves them bitwise where they were and still takes the kink out.
    #[test]
    fn the_bend_filter_leaves_held_points_alone() {
        let (m, ds) = (150, 0.002);
        let mut p: Vec<[f64; 2]> = (0..=m).map(|i| [i as f64 * ds, 0.0]).collect();
        for q in p.iter_mut().skip(76) {
            q[1] += ds * (PI / 3.0).sin();
            q[0] -= ds * (1.0 - (PI / 3.0).cos());
        }
        let before = p.clone();
        filter_bends(&mut p, 3, m - 3, 4.0 * 0.0078125);
        assert_eq!(p[..=3], before[..=3]);
        assert_eq!(p[m - 3..], before[m - 3..]);
        assert!(
            max_turn(&p[3..=m - 3]) < 0.1,
            "kink left: {}",
            max_turn(&p[3..=m - 3])
        );
    }

    #[test]
    fn sub_range_leaves_the_held_points_alone() {
        let mut p = line_with_mode(20, 0.01, 15, 0.2);
        let held = [p[0], p[1], p[2]];
        filter_spacing(&mut p, 2, 20, 0.03);
        assert_eq!([p[0], p[1], p[2]], held);
    }
}
