//! Contour lines of a node field by marching squares: each grid square is cut by a level
//! into at most two straight segments, with the crossing points linearly interpolated
//! along the square's edges. A saddle (opposite corners on the same side) is resolved by
//! the mean of the four corners. Squares with a non-finite corner are skipped.

/// A node field on a rectilinear lattice: `values[j * xs.len() + i]` at `(xs[i], ys[j])`.
#[derive(Clone, Copy, Debug)]
pub struct NodeField<'a> {
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    pub values: &'a [f64],
}

/// A straight piece of a contour line.
pub type Segment = [(f64, f64); 2];

/// The segments of the contour `field = level`.
pub fn contour_segments(field: &NodeField<'_>, level: f64) -> Vec<Segment> {
    let (mx, my) = (field.xs.len(), field.ys.len());
    let mut out = Vec::new();
    if mx < 2 || my < 2 || field.values.len() != mx * my {
        return out;
    }
    let at = |i: usize, j: usize| field.values[j * mx + i];
    for j in 0..my - 1 {
        for i in 0..mx - 1 {
            // corners counter-clockwise from lower left
            let c = [
                (field.xs[i], field.ys[j], at(i, j)),
                (field.xs[i + 1], field.ys[j], at(i + 1, j)),
                (field.xs[i + 1], field.ys[j + 1], at(i + 1, j + 1)),
                (field.xs[i], field.ys[j + 1], at(i, j + 1)),
            ];
            if c.iter().any(|p| !p.2.is_finite()) {
                continue;
            }
            let above: Vec<bool> = c.iter().map(|p| p.2 > level).collect();
            // crossing on edge k (corner k → corner k+1)
            let cross = |k: usize| {
                let (a, b) = (c[k], c[(k + 1) % 4]);
                let t = (level - a.2) / (b.2 - a.2);
                (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
            };
            let cut: Vec<usize> = (0..4).filter(|&k| above[k] != above[(k + 1) % 4]).collect();
            match cut.len() {
                2 => out.push([cross(cut[0]), cross(cut[1])]),
                4 => {
                    // Saddle: corners 0 and 2 on one side, 1 and 3 on the other. If the
                    // centre is on corner 0's side, the lines cut off corners 1 and 3.
                    let centre = 0.25 * c.iter().map(|p| p.2).sum::<f64>();
                    if (centre > level) == above[0] {
                        out.push([cross(0), cross(1)]);
                        out.push([cross(2), cross(3)]);
                    } else {
                        out.push([cross(3), cross(0)]);
                        out.push([cross(1), cross(2)]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// `n` evenly spaced levels strictly inside the finite range of `values`
/// (`lo + k·(hi − lo)/(n + 1)`, k = 1 … n); none for a constant or empty field.
pub fn even_levels(values: &[f64], n: usize) -> Vec<f64> {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if hi <= lo || !hi.is_finite() {
        return Vec::new();
    }
    (1..=n)
        .map(|k| lo + k as f64 * (hi - lo) / (n + 1) as f64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_field_gives_a_straight_contour_where_expected() {
        let xs: Vec<f64> = (0..=10).map(|i| i as f64 * 0.1).collect();
        let ys: Vec<f64> = (0..=5).map(|j| j as f64 * 0.2).collect();
        // f = 2x + y: the level 1 line is x = (1 − y)/2
        let values: Vec<f64> = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| 2.0 * x + y))
            .collect();
        let f = NodeField {
            xs: &xs,
            ys: &ys,
            values: &values,
        };
        let segs = contour_segments(&f, 1.0);
        assert!(!segs.is_empty());
        for s in &segs {
            for (x, y) in s {
                assert!((2.0 * x + y - 1.0).abs() < 1e-12, "({x}, {y}) off the line");
            }
        }
        // the pieces join up into a line from y = 0 to y = 1
        let ys_hit: Vec<f64> = segs.iter().flat_map(|s| [s[0].1, s[1].1]).collect();
        assert!(ys_hit.iter().any(|&y| y.abs() < 1e-12));
        assert!(ys_hit.iter().any(|&y| (y - 1.0).abs() < 1e-12));
        assert!(contour_segments(&f, 5.0).is_empty());
    }

    #[test]
    fn saddle_and_levels() {
        let xs = [0.0, 1.0];
        let ys = [0.0, 1.0];
        let values = [1.0, -1.0, 1.0, -1.0]; // corners (0,0)=1, (1,0)=-1, (0,1)=1, (1,1)=-1
        let f = NodeField {
            xs: &xs,
            ys: &ys,
            values: &values,
        };
        assert_eq!(contour_segments(&f, 0.0).len(), 1);
        let saddle = [1.0, -1.0, -1.0, 1.0];
        let f = NodeField {
            values: &saddle,
            ..f
        };
        assert_eq!(contour_segments(&f, 0.1).len(), 2);
        assert_eq!(even_levels(&[0.0, 4.0, f64::NAN], 3), vec![1.0, 2.0, 3.0]);
        assert!(even_levels(&[2.0, 2.0], 3).is_empty());
    }
}
