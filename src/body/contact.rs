//! Contact between bodies: the gaps (segment-to-segment distances between filaments, and from
//! filaments to the channel walls and target-point walls) and a short-range repulsion that
//! keeps filaments from passing through each other.
//!
//! The IB method lets two filaments overlap freely: nothing in the fluid forbids it once the
//! kernels overlap. The repulsion is a pair potential between every point `p` of one filament
//! and every segment `σ` of another, on their line densities, so it does not depend on h or ds:
//!
//! ```text
//! E = Σ_{A≠B} ½ Σ_{k∈A} Σ_{σ∈B} w_k w_σ ψ(d(p_k, σ)),   ψ(d) = S·r/3·(1 − d/r)³  (d < r)
//! ```
//!
//! `d` is the distance from the point to the segment's elements (each segment is cut into
//! pieces no longer than r/4, taken at their midpoints, so the sum is a midpoint rule along the
//! other filament at any ds; minimum image in the periodic x), `w_k` the point's share of the
//! rest length, `w_σ` the piece's share of the rest spacing, `r` the range (`contact_range`) and
//! `S` the strength (`contact_strength`, force per unit length per unit length). The force on
//! the point is `S·w_k w_σ (1 − d/r)²` along the line from the element, and
//! its reaction goes to the segment's ends in the ratio of the element's place, so the total
//! force and torque of a pair are zero. Two parallel lines a distance d apart then push each
//! other with `S·∫(1 − ρ/r)² (d/ρ) dx` per unit length (ρ = √(d² + x²)): 0.04·S·r at
//! d = 3r/4, 0.18·S·r at r/2, 0.34·S·r at r/4, and back to zero at contact (the pull of every
//! element turns tangential; any bounded pair law does this). So the law is a barrier of
//! height ≈ 0.34·S·r per unit length, and a gap below r/4 means the flow pushed harder than
//! that ([`TOUCH_FRACTION`]).
//!
//! The force is explicit (evaluated at the step's points, also in the implicit schemes, whose
//! Jacobian does not include it); it is bounded, so a strong enough push can still cross two
//! filaments, which the summary flags (`bodies_touched`).

use crate::error::ConfigError;

/// A case whose filaments come closer than this fraction of the contact range is flagged
/// `bodies_touched`: below r/4 the push between parallel lines falls again (module docs), so
/// the flow has overpowered the barrier (or the filaments crossed, gap 0).
pub const TOUCH_FRACTION: f64 = 0.25;

/// One filament as the repulsion sees it: its points, its rest spacing and the force
/// accumulator the repulsion adds to.
pub type ContactBody<'a> = (&'a [[f64; 2]], f64, &'a mut [[f64; 2]]);

/// Range and strength of the repulsion (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Distance (length units) below which a point and a segment repel.
    pub range: f64,
    /// Force per unit length of each, per unit length of the other, at zero distance.
    pub strength: f64,
    /// The bodies' hydrodynamic radius a when the range is given in it
    /// ([`Contact::in_radii`]); `None` for a range given as a length (the round-5 law).
    pub radius: Option<f64>,
}

impl Contact {
    /// A checked contact law; field names are the scene parameters.
    pub fn new(range: f64, strength: f64) -> Result<Self, ConfigError> {
        if !(range.is_finite() && range > 0.0) {
            return Err(ConfigError::invalid(
                "contact_range",
                format!("{range} must be a positive length"),
            ));
        }
        if !(strength.is_finite() && strength >= 0.0) {
            return Err(ConfigError::invalid(
                "contact_strength",
                format!("{strength} must be finite and ≥ 0"),
            ));
        }
        Ok(Contact {
            range,
            strength,
            radius: None,
        })
    }

    /// Contact only at contact (issue 33, SPEC §11): bodies of hydrodynamic radius `radius`
    /// ([`crate::ib::Kernel::hydrodynamic_radius`]) repel once their surfaces are closer than
    /// `gap` radii, i.e. centre lines closer than `(2 + gap)·a`; apart, no force. Such a law
    /// also refuses bodies that start inside it ([`Contact::check_start`]).
    pub fn in_radii(gap: f64, radius: f64, strength: f64) -> Result<Self, ConfigError> {
        if !(gap.is_finite() && gap >= 0.0) {
            return Err(ConfigError::invalid(
                "contact_gap",
                format!("{gap} must be a finite number of radii ≥ 0"),
            ));
        }
        let mut c = Contact::new((2.0 + gap) * radius, strength)?;
        c.radius = Some(radius);
        Ok(c)
    }

    /// A law given in radii refuses bodies (`shapes`, centre lines) that start overlapping
    /// (centre lines closer than 2a) or, with the repulsion on, inside its range: the force
    /// would act from t = 0, pushing them apart before the flow does. The error names the gap.
    pub fn check_start(
        &self,
        shapes: &[&[[f64; 2]]],
        lx: f64,
        on: bool,
    ) -> Result<(), ConfigError> {
        let Some(a) = self.radius else {
            return Ok(());
        };
        let gap = min_pair_gap(shapes, lx);
        let surface = gap - 2.0 * a;
        if surface < 0.0 {
            return Err(ConfigError::invalid(
                "D",
                format!(
                    "the bodies start with centre lines {gap:.4} apart, closer than two \
                     hydrodynamic radii (2a = {:.4}, a = {a:.4}): they overlap by {:.4}; place \
                     them further apart",
                    2.0 * a,
                    -surface
                ),
            ));
        }
        if on && gap < self.range {
            return Err(ConfigError::invalid(
                "contact_gap",
                format!(
                    "the bodies start with surfaces {surface:.4} apart ({:.2} radii, centre lines \
                     {gap:.4}), inside the contact range of {:.2} radii ({:.4}): the repulsion \
                     would act from t = 0; place them further apart, lower contact_gap below {:.2} \
                     or set contact = false",
                    surface / a,
                    self.range / a - 2.0,
                    self.range,
                    surface / a
                ),
            ));
        }
        Ok(())
    }

    /// Adds the repulsion between every pair of the given polylines to their forces.
    /// `bodies[i]` is (points, rest spacing, force accumulator) of filament i; `lx` the
    /// period in x.
    pub fn add_forces(&self, bodies: &mut [ContactBody<'_>], lx: f64) {
        self.add_forces_with(bodies, lx, true);
    }

    /// [`Self::add_forces`]; `boxes`: skip the segment runs whose box is out of range of a
    /// point (off only to test that skipping them changes nothing).
    fn add_forces_with(&self, bodies: &mut [ContactBody<'_>], lx: f64, boxes: bool) {
        let n = bodies.len();
        for a in 0..n {
            for b in 0..n {
                if a == b {
                    continue;
                }
                // Half of each ordered pair: point of `a` against segments of `b`.
                let (pa, dsa) = (bodies[a].0, bodies[a].1);
                let (pb, dsb) = (bodies[b].0, bodies[b].1);
                let na = pa.len();
                let mut fa = vec![[0.0; 2]; na];
                let mut fb = vec![[0.0; 2]; pb.len()];
                let chunks = segment_chunks(pb);
                for (k, p) in pa.iter().enumerate() {
                    let wk = if k == 0 || k + 1 == na {
                        0.5 * dsa
                    } else {
                        dsa
                    };
                    let near = chunks
                        .iter()
                        .filter(|c| !boxes || c.may_reach(*p, lx, self.range))
                        .flat_map(|c| c.segments.clone());
                    for j in near {
                        let (s0, s1) = image_segment(*p, pb[j], pb[j + 1], lx);
                        if point_segment(*p, s0, s1).0 >= self.range {
                            continue;
                        }
                        // midpoint rule on sub-elements no longer than r/4: the nearest point
                        // alone would overweight each segment by O(ds/r)
                        let m = ((4.0 * dist(s0, s1) / self.range).ceil() as usize).max(2);
                        let w = 0.5 * self.strength * wk * dsb / m as f64;
                        for q in 0..m {
                            let t = (q as f64 + 0.5) / m as f64;
                            let c = [s0[0] + t * (s1[0] - s0[0]), s0[1] + t * (s1[1] - s0[1])];
                            let d = dist(*p, c);
                            if d >= self.range || d == 0.0 {
                                continue;
                            }
                            let mag = w * (1.0 - d / self.range).powi(2);
                            let f = [mag * (p[0] - c[0]) / d, mag * (p[1] - c[1]) / d];
                            fa[k][0] += f[0];
                            fa[k][1] += f[1];
                            fb[j][0] -= (1.0 - t) * f[0];
                            fb[j][1] -= (1.0 - t) * f[1];
                            fb[j + 1][0] -= t * f[0];
                            fb[j + 1][1] -= t * f[1];
                        }
                    }
                }
                for (o, f) in bodies[a].2.iter_mut().zip(&fa) {
                    o[0] += f[0];
                    o[1] += f[1];
                }
                for (o, f) in bodies[b].2.iter_mut().zip(&fb) {
                    o[0] += f[0];
                    o[1] += f[1];
                }
            }
        }
    }
}

/// Segments per [`SegmentChunk`]: the contact loop tests a point against a chunk's box
/// before its segments.
const CHUNK_SEGMENTS: usize = 8;

/// A run of consecutive segments of a polyline and the box that holds them.
struct SegmentChunk {
    segments: std::ops::Range<usize>,
    lo: [f64; 2],
    hi: [f64; 2],
    /// Every point of the run is finite (`min`/`max` would leave a NaN out of the box).
    finite: bool,
}

impl SegmentChunk {
    /// Whether `p` may be within `range` of one of the chunk's segments: false only when the
    /// gap to its box is at least the range beyond rounding. A non-finite point or run is
    /// never skipped, so its forces come out as without the boxes.
    fn may_reach(&self, p: [f64; 2], lx: f64, range: f64) -> bool {
        let finite = self.finite && p[0].is_finite() && p[1].is_finite();
        !(finite && self.gap_to(p, lx) >= range * (1.0 + 1e-9) + 1e-12)
    }

    /// A lower bound on the distance between any image (period `lx` in x) of the chunk's
    /// segments and `other`'s: the gap between their boxes, nearest image.
    fn gap_to_chunk(&self, other: &SegmentChunk, lx: f64) -> f64 {
        box_gap(self.centre_half(), other.centre_half(), lx)
    }

    /// The box's centre and half-widths.
    fn centre_half(&self) -> ([f64; 2], [f64; 2]) {
        let c = |d: usize| 0.5 * (self.lo[d] + self.hi[d]);
        let w = |d: usize| 0.5 * (self.hi[d] - self.lo[d]);
        ([c(0), c(1)], [w(0), w(1)])
    }

    /// A lower bound on the distance from `p` to any image (period `lx` in x) of the chunk's
    /// segments: the distance to the nearest image of its box. A point at least the range
    /// from it feels none of its segments, so skipping them changes no force by a bit.
    fn gap_to(&self, p: [f64; 2], lx: f64) -> f64 {
        box_gap(self.centre_half(), (p, [0.0, 0.0]), lx)
    }
}

/// The distance between two axis-aligned boxes (centre, half-widths), the first's nearest
/// image in x with period `lx` (`∞` for none); 0 when they overlap.
fn box_gap((ca, wa): ([f64; 2], [f64; 2]), (cb, wb): ([f64; 2], [f64; 2]), lx: f64) -> f64 {
    let mut dx = ca[0] - cb[0];
    if lx.is_finite() {
        dx -= lx * (dx / lx).round();
    }
    let gx = (dx.abs() - wa[0] - wb[0]).max(0.0);
    let gy = ((ca[1] - cb[1]).abs() - wa[1] - wb[1]).max(0.0);
    gx.hypot(gy)
}

/// The polyline `pb`'s segments in runs of [`CHUNK_SEGMENTS`], each with its box.
fn segment_chunks(pb: &[[f64; 2]]) -> Vec<SegmentChunk> {
    let n_seg = pb.len().saturating_sub(1);
    (0..n_seg)
        .step_by(CHUNK_SEGMENTS)
        .map(|j0| {
            let j1 = (j0 + CHUNK_SEGMENTS).min(n_seg);
            let mut lo = pb[j0];
            let mut hi = pb[j0];
            for q in &pb[j0..=j1] {
                lo = [lo[0].min(q[0]), lo[1].min(q[1])];
                hi = [hi[0].max(q[0]), hi[1].max(q[1])];
            }
            SegmentChunk {
                segments: j0..j1,
                lo,
                hi,
                finite: pb[j0..=j1].iter().flatten().all(|x| x.is_finite()),
            }
        })
        .collect()
}

/// The segment `s0 s1` shifted by a whole period in x so that it lies nearest to `p`.
fn image_segment(p: [f64; 2], s0: [f64; 2], s1: [f64; 2], lx: f64) -> ([f64; 2], [f64; 2]) {
    if !lx.is_finite() {
        return (s0, s1);
    }
    let shift = lx * ((0.5 * (s0[0] + s1[0]) - p[0]) / lx).round();
    ([s0[0] - shift, s0[1]], [s1[0] - shift, s1[1]])
}

/// Distance from `p` to the segment `a b`, the parameter `t ∈ [0, 1]` of the nearest point and
/// the nearest point itself.
pub fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, f64, [f64; 2]) {
    let e = [b[0] - a[0], b[1] - a[1]];
    let len2 = e[0] * e[0] + e[1] * e[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = [a[0] + t * e[0], a[1] + t * e[1]];
    (((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt(), t, c)
}

/// Whether the segments `a0 a1` and `b0 b1` cross (or touch).
fn segments_cross(a0: [f64; 2], a1: [f64; 2], b0: [f64; 2], b1: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let (d1, d2) = (orient(b0, b1, a0), orient(b0, b1, a1));
    let (d3, d4) = (orient(a0, a1, b0), orient(a0, a1, b1));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0 && (d1 != 0.0 || d2 != 0.0 || d3 != 0.0 || d4 != 0.0)
}

/// Distance between the segments `a0 a1` and `b0 b1` (0 if they cross).
pub fn segment_segment(a0: [f64; 2], a1: [f64; 2], b0: [f64; 2], b1: [f64; 2]) -> f64 {
    if segments_cross(a0, a1, b0, b1) {
        return 0.0;
    }
    point_segment(a0, b0, b1)
        .0
        .min(point_segment(a1, b0, b1).0)
        .min(point_segment(b0, a0, a1).0)
        .min(point_segment(b1, a0, a1).0)
}

/// Smallest segment-to-segment distance between the polylines `a` and `b` (minimum image in
/// x with period `lx`; `lx = ∞` for none). Polylines of one point are treated as points.
///
/// Runs of [`CHUNK_SEGMENTS`] segments are paired nearest box first, and a pair of runs whose
/// boxes are at least the best gap so far apart is skipped: the minimum is that of every
/// segment pair, as without the boxes (a run holding a non-finite point is never skipped).
pub fn polyline_gap(a: &[[f64; 2]], b: &[[f64; 2]], lx: f64) -> f64 {
    if a.len() < 2 || b.len() < 2 {
        let one = |p: &[[f64; 2]]| {
            if p.len() == 1 {
                0..1
            } else {
                0..p.len().saturating_sub(1)
            }
        };
        return run_gap(a, one(a), b, one(b), lx, f64::INFINITY);
    }
    let (ca, cb) = (segment_chunks(a), segment_chunks(b));
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(ca.len() * cb.len());
    for (i, x) in ca.iter().enumerate() {
        for (j, y) in cb.iter().enumerate() {
            // deflated past rounding, so a pair is skipped only when it cannot win
            let bound = if x.finite && y.finite {
                x.gap_to_chunk(y, lx) * (1.0 - 1e-9) - 1e-12
            } else {
                f64::NEG_INFINITY
            };
            pairs.push((bound, i, j));
        }
    }
    pairs.sort_by(|p, q| p.0.total_cmp(&q.0));
    let mut best = f64::INFINITY;
    for (bound, i, j) in pairs {
        if bound >= best {
            break;
        }
        #[cfg(test)]
        RUNS_VISITED.with(|c| c.set(c.get() + 1));
        best = run_gap(
            a,
            ca[i].segments.clone(),
            b,
            cb[j].segments.clone(),
            lx,
            best,
        );
    }
    best
}

#[cfg(test)]
thread_local! {
    /// Pairs of runs [`polyline_gap`] compared segment by segment (the test sees skips).
    static RUNS_VISITED: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// `best` lowered to the smallest distance between segments `ra` of `a` and `rb` of `b`
/// (segment `k` joins points `k` and `k + 1`; of a one-point polyline, the point itself).
fn run_gap(
    a: &[[f64; 2]],
    ra: std::ops::Range<usize>,
    b: &[[f64; 2]],
    rb: std::ops::Range<usize>,
    lx: f64,
    mut best: f64,
) -> f64 {
    let seg = |p: &[[f64; 2]], k: usize| (p[k], p[(k + 1).min(p.len() - 1)]);
    for ka in ra {
        let (a0, a1) = seg(a, ka);
        let mid = [0.5 * (a0[0] + a1[0]), 0.5 * (a0[1] + a1[1])];
        for kb in rb.clone() {
            let (b0, b1) = seg(b, kb);
            // cheap reject: the segments' mid-points further apart than the best plus both
            // half-lengths cannot beat it
            let (b0, b1) = image_segment(mid, b0, b1, lx);
            let bm = [0.5 * (b0[0] + b1[0]), 0.5 * (b0[1] + b1[1])];
            let reach = 0.5 * (dist(a0, a1) + dist(b0, b1));
            // deflated past rounding like the boxes' bound: the result is then the minimum
            // over every pair whatever order the runs come in
            if (dist(mid, bm) - reach) * (1.0 - 1e-9) - 1e-12 >= best {
                continue;
            }
            best = best.min(segment_segment(a0, a1, b0, b1));
        }
    }
    best
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Smallest gap between any two of the polylines `bodies` (∞ with fewer than two).
pub fn min_pair_gap(bodies: &[&[[f64; 2]]], lx: f64) -> f64 {
    let mut best = f64::INFINITY;
    for (i, a) in bodies.iter().enumerate() {
        for b in &bodies[i + 1..] {
            best = best.min(polyline_gap(a, b, lx));
        }
    }
    best
}

/// Smallest distance from the points of `a` to the straight channel walls y = 0 and y = `ly`
/// (a polyline's distance to a straight line is reached at a vertex).
pub fn channel_wall_gap(a: &[[f64; 2]], ly: f64) -> f64 {
    a.iter()
        .map(|p| p[1].min(ly - p[1]))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(x0: f64, y0: f64, x1: f64, y1: f64, n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let s = k as f64 / (n - 1) as f64;
                [x0 + s * (x1 - x0), y0 + s * (y1 - y0)]
            })
            .collect()
    }

    #[test]
    fn gaps_of_known_configurations() {
        // parallel lines 0.05 apart, crossing lines, and a periodic image across x = 0
        let a = line(0.0, 0.0, 1.0, 0.0, 11);
        assert!(
            (polyline_gap(&a, &line(0.2, 0.05, 0.8, 0.05, 7), f64::INFINITY) - 0.05).abs() < 1e-15
        );
        assert_eq!(
            polyline_gap(&a, &line(0.5, -0.1, 0.5, 0.1, 3), f64::INFINITY),
            0.0
        );
        // tip to tip through the period: a ends at x = 1.0, b starts at x = 2.03 ≡ 0.03 (lx = 2)
        let b = line(2.03, 0.0, 2.5, 0.0, 5);
        assert!((polyline_gap(&a[..1], &b, 2.0) - 0.03).abs() < 1e-12);
        assert!((channel_wall_gap(&line(0.0, 0.1, 1.0, 0.45, 5), 0.5) - 0.05).abs() < 1e-12);
    }

    #[test]
    fn repulsion_conserves_momentum_and_torque_and_has_the_stated_line_density() {
        // two parallel lines d = r/2 apart, fine points: normal force per unit length → 0.18·S·r
        let (r, s) = (0.02, 1.0e6);
        let c = Contact::new(r, s).unwrap();
        let n = 801;
        let ds = 1.0 / (n - 1) as f64;
        let a = line(0.0, 0.0, 1.0, 0.0, n);
        let b = line(0.0, 0.5 * r, 1.0, 0.5 * r, n);
        let mut fa = vec![[0.0; 2]; n];
        let mut fb = vec![[0.0; 2]; n];
        {
            let mut bodies = [(&a[..], ds, &mut fa[..]), (&b[..], ds, &mut fb[..])];
            c.add_forces(&mut bodies, f64::INFINITY);
        }
        // away from the ends, force per unit length on a (pushed down)
        let per_length = -fa[n / 2][1] / ds;
        let expected = {
            // S ∫ (1 − ρ/r)² d/ρ dx over |x| < √(r² − d²), ρ = √(d² + x²), fine midpoint rule
            let (d, m) = (0.5 * r, 200_000);
            let xm = (r * r - d * d).sqrt();
            let hx = 2.0 * xm / m as f64;
            (0..m)
                .map(|i| {
                    let x = -xm + (i as f64 + 0.5) * hx;
                    let rho = (d * d + x * x).sqrt();
                    (1.0 - rho / r).powi(2) * d / rho * hx
                })
                .sum::<f64>()
                * s
        };
        assert!(
            (per_length - expected).abs() < 1e-3 * expected,
            "{per_length} vs {expected}"
        );
        assert!(
            (expected / (s * r) - 0.1825).abs() < 1e-3,
            "{}",
            expected / (s * r)
        );
        // total force and torque of the pair vanish
        let (mut fx, mut fy, mut tq) = (0.0, 0.0, 0.0);
        for (p, f) in a.iter().zip(&fa).chain(b.iter().zip(&fb)) {
            fx += f[0];
            fy += f[1];
            tq += p[0] * f[1] - p[1] * f[0];
        }
        let scale = fa.iter().map(|f| f[1].abs()).sum::<f64>();
        assert!(fx.abs() < 1e-12 * scale && fy.abs() < 1e-12 * scale && tq.abs() < 1e-12 * scale);
        // nothing beyond the range
        let far = line(0.0, 1.1 * r, 1.0, 1.1 * r, n);
        let mut f1 = vec![[0.0; 2]; n];
        let mut f2 = vec![[0.0; 2]; n];
        let mut bodies = [(&a[..], ds, &mut f1[..]), (&far[..], ds, &mut f2[..])];
        c.add_forces(&mut bodies, f64::INFINITY);
        assert!(f1.iter().chain(&f2).all(|f| f[0] == 0.0 && f[1] == 0.0));
    }

    #[test]
    fn bad_parameters_name_their_field() {
        assert!(
            Contact::new(0.0, 1.0)
                .unwrap_err()
                .to_string()
                .contains("contact_range")
        );
        assert!(
            Contact::new(0.02, -1.0)
                .unwrap_err()
                .to_string()
                .contains("contact_strength")
        );
    }

    /// Contact only at contact: with the range in radii, two parallel filaments whose
    /// surfaces are one radius apart (centre lines 3a) feel no force at all; a tenth of a
    /// radius closer they do.
    #[test]
    fn filaments_one_radius_apart_feel_no_force() {
        let a = crate::ib::Kernel::Gaussian { sigma: 1.0 / 128.0 }.hydrodynamic_radius(1.0);
        let c = Contact::in_radii(1.0, a, 1.0e6).unwrap();
        assert!((c.range - 3.0 * a).abs() < 1e-15);
        let push = |d: f64| {
            let p = line(0.0, 0.0, 0.2, 0.0, 26);
            let q = line(0.0, d, 0.2, d, 26);
            let (mut fp, mut fq) = (vec![[0.0; 2]; 26], vec![[0.0; 2]; 26]);
            let mut bodies: Vec<ContactBody> = vec![(&p, 0.008, &mut fp), (&q, 0.008, &mut fq)];
            c.add_forces(&mut bodies, f64::INFINITY);
            fq.iter().map(|f| f[1]).sum::<f64>()
        };
        assert_eq!(push(3.0 * a), 0.0);
        assert_eq!(push(3.5 * a), 0.0);
        assert!(push(2.9 * a) > 0.0, "closer than one radius: a push apart");
        // the length law (round 5) acts at 0.05 = 4.3a
        let old = Contact::new(0.05, 1.0e6).unwrap();
        assert!(old.range > 4.0 * a && old.radius.is_none());
    }

    /// The gap with runs paired by their boxes is bitwise the minimum over every segment pair
    /// (each under its nearest image), for wavy pairs near, far and through the periodic seam,
    /// without a period, with one-point polylines, and with a NaN point (ignored, as `min` does).
    #[test]
    fn polyline_gap_by_runs_is_the_minimum_over_every_segment_pair() {
        let mut rng = crate::rng::SplitMix64::new(7);
        let all_pairs = |a: &[[f64; 2]], b: &[[f64; 2]], lx: f64| {
            let segs = |p: &[[f64; 2]]| -> Vec<([f64; 2], [f64; 2])> {
                if p.len() == 1 {
                    vec![(p[0], p[0])]
                } else {
                    p.windows(2).map(|w| (w[0], w[1])).collect()
                }
            };
            let mut best = f64::INFINITY;
            for (a0, a1) in segs(a) {
                let mid = [0.5 * (a0[0] + a1[0]), 0.5 * (a0[1] + a1[1])];
                for (b0, b1) in segs(b) {
                    let (b0, b1) = image_segment(mid, b0, b1, lx);
                    best = best.min(segment_segment(a0, a1, b0, b1));
                }
            }
            best
        };
        let mut pruned_some = false;
        for trial in 0..400 {
            let n = [1, 2, 9, 17, 60][trial % 5];
            let m = [60, 33, 1, 8, 149][trial % 5];
            let wavy = |rng: &mut crate::rng::SplitMix64, n: usize, x0: f64, y0: f64| {
                let (amp, angle) = (rng.range(0.0, 0.05), rng.range(0.0, 6.3));
                (0..n)
                    .map(|i| {
                        let s = 0.3 * i as f64 / (n.max(2) - 1) as f64 - 0.15;
                        let w = amp * (20.0 * s).sin();
                        let (sn, cs) = angle.sin_cos();
                        [x0 + s * cs - w * sn, y0 + s * sn + w * cs]
                    })
                    .collect::<Vec<[f64; 2]>>()
            };
            let seam = trial % 3 == 2;
            let x0 = if seam { 0.02 } else { 0.5 };
            let a = wavy(&mut rng, n, x0, 0.2);
            let gap = rng.range(0.0, 0.6);
            let bx = if seam { x0 - gap + 1.0 } else { x0 + gap };
            let by = 0.2 + rng.range(-0.1, 0.1);
            let mut b = wavy(&mut rng, m, bx, by);
            if trial % 7 == 0 {
                b[m / 2] = [f64::NAN, 0.3];
            }
            let lx = if trial % 4 == 0 && !seam {
                f64::INFINITY
            } else {
                1.0
            };
            RUNS_VISITED.with(|c| c.set(0));
            let (fast, slow) = (polyline_gap(&a, &b, lx), all_pairs(&a, &b, lx));
            assert_eq!(
                fast.to_bits(),
                slow.to_bits(),
                "trial {trial}: {fast} against {slow}"
            );
            let runs = |k: usize| k.saturating_sub(1).div_ceil(8);
            pruned_some |= RUNS_VISITED.with(|c| c.get()) < runs(n) * runs(m);
        }
        assert!(pruned_some, "no pair of runs was ever skipped");
    }

    /// Skipping the segment runs whose box is out of range changes no force by a bit: wavy
    /// filament pairs from touching to apart, some through the periodic seam and some without
    /// a period, give the forces of the loop over every segment, and in each kind some pairs
    /// feel a force; a NaN point still gets NaN forces.
    #[test]
    fn skipping_far_segment_runs_changes_no_force() {
        let mut rng = crate::rng::SplitMix64::new(33);
        let c = Contact::new(0.02, 1.0e6).unwrap();
        let (lx, n) = (1.0, 60);
        let mut touched = [0; 3];
        for trial in 0..300 {
            let wavy = |rng: &mut crate::rng::SplitMix64, x0: f64, y0: f64| -> Vec<[f64; 2]> {
                let (amp, angle) = (rng.range(0.0, 0.05), rng.range(0.0, 6.3));
                (0..n)
                    .map(|i| {
                        let s = 0.3 * i as f64 / (n - 1) as f64 - 0.15;
                        let w = amp * (20.0 * s).sin();
                        let (sn, cs) = angle.sin_cos();
                        [x0 + s * cs - w * sn, y0 + s * sn + w * cs]
                    })
                    .collect()
            };
            // the second filament's centre 0 to 0.3 from the first's; every third pair in
            // wrapped coordinates (one by x = 0.02, the other by 0.98, near through the seam)
            let x0 = if trial % 3 == 2 { 0.02 } else { 0.5 };
            let a = wavy(&mut rng, x0, 0.2);
            let d = rng.range(0.0, 0.1);
            let gap = d + rng.range(0.0, 0.2);
            let bx = if trial % 3 == 2 {
                x0 - gap + lx
            } else {
                x0 + gap
            };
            let by = 0.2 + rng.range(-d, d);
            let b = wavy(&mut rng, bx, by);
            // a quarter of the plain pairs without a period
            let lx = if trial % 3 == 0 && trial % 4 == 0 {
                f64::INFINITY
            } else {
                lx
            };
            let run = |boxes: bool| {
                let (mut fa, mut fb) = (vec![[0.0; 2]; n], vec![[0.0; 2]; n]);
                let mut bodies: [ContactBody<'_>; 2] = [
                    (&a[..], 0.3 / 59.0, &mut fa[..]),
                    (&b[..], 0.3 / 59.0, &mut fb[..]),
                ];
                c.add_forces_with(&mut bodies, lx, boxes);
                (fa, fb)
            };
            let (with, without) = (run(true), run(false));
            let bits = |f: &[[f64; 2]]| f.as_flattened().iter().map(|x| x.to_bits()).collect();
            let (w, o): (Vec<u64>, Vec<u64>) = (bits(&with.0), bits(&without.0));
            assert_eq!(w, o, "trial {trial}: filament 1");
            let (w, o): (Vec<u64>, Vec<u64>) = (bits(&with.1), bits(&without.1));
            assert_eq!(w, o, "trial {trial}: filament 2");
            if with.0.iter().any(|f| f[0] != 0.0 || f[1] != 0.0) {
                touched[trial % 3] += 1;
            }
        }
        // contact in each kind of pair, through the seam included
        assert!(
            touched.iter().all(|&t| t > 5),
            "pairs in contact: {touched:?}"
        );
        // a NaN point gets NaN forces as without the boxes, however far the other body is
        let far: Vec<[f64; 2]> = (0..n).map(|i| [0.5 + 0.005 * i as f64, 0.9]).collect();
        let mut near: Vec<[f64; 2]> = far.iter().map(|p| [p[0], 0.2]).collect();
        near[3][0] = f64::NAN;
        let (mut fa, mut fb) = (vec![[0.0; 2]; n], vec![[0.0; 2]; n]);
        let mut bodies: [ContactBody<'_>; 2] = [
            (&near[..], 0.005, &mut fa[..]),
            (&far[..], 0.005, &mut fb[..]),
        ];
        c.add_forces(&mut bodies, lx);
        assert!(
            fa[3][0].is_nan() && fb.iter().any(|f| f[0].is_nan()),
            "{:?}",
            fa[3]
        );
    }
}
