//! A filament of finite thickness: rows of IB points across each cross-section, held by
//! stiff springs to the section's rigid place (the filament's `thickness` parameter).
//!
//! Why: a single line of IB points interpolates the fluid velocity on its centre line only. In
//! shear aligned with the line that velocity has no normal part whatever the kernel width, so
//! the line turns at alignment like Jeffery's thin-rod limit (r → ∞) on every grid. A real rod
//! of thickness `2a` turns because no-slip holds over its whole cross-section. Here each
//! centre-line point `X_k` carries `2m` satellites at `X_k + o_j n_k`, `o_j = ±a·j/m`
//! (`j = 1..m`, `m = ⌈a/ds⌉`, so the points fill the section no farther apart than along the
//! filament), with `n_k` the unit normal from the centre line's local tangent. The satellites
//! are ordinary IB points (they spread and follow the fluid); each is tied to its target by
//!
//! ```text
//! E_r = ½ S Σ_{k,j} |Y_kj − X_k − o_j n_k(X)|²,      S = c·Ks/(2a)  (c = `thickness_stiffness`,
//! default RIBBON_STIFFNESS)
//! ```
//!
//! whose exact gradient gives the forces on both the satellites and the centre line. The
//! energy is invariant under rigid motions, so the satellites' pull on the fluid carries no net
//! force or torque of its own: the section's resistance to the local fluid rotation reaches the
//! centre line as a couple. `n_k` comes from the chord `X_{k+j} − X_{k−j}` with `j·ds ≥ a`, so
//! the couple reaches the centre line through a lever about as long as the offsets; with the
//! nearest neighbours the lever ratio a/ds multiplied the stiffness the centre line feels and
//! the explicit step blew up on refinement (measured at ny = 64). `S` does not depend on the
//! grid, so the physics of a case does not change with h.
//!
//! The explicit scheme takes these forces at the start of the step; the implicit schemes
//! linearise them with the rest of the filament's force ([`Ribbon::add_force_jacobian_times`]),
//! so the springs do not limit dt there. Measured (Ks = 5000, thickness 0.04, Kb = 1,
//! Re = 0.1, ny = 32, the Jeffery run of `verify`): explicitly dt = 6.4e-3·h was stable at
//! c = 0.25 and c = 1 blew up at ny = 64; with `implicit`, dt = 1e-3 (10× that) ran at every
//! c from 0.25 to 16, and dt = 1e-4 to c = 1024. The kernel adds about one grid spacing of
//! smearing to each outer row, so the hydrodynamic thickness is `2a + O(h)`.
//!
//! Layout: the body's points are the `N` centre-line points, then the satellites row by row
//! (offset `o` = −a…−a/m, a/m…a), each row `N` points long.

/// Satellite rows of a filament of half-thickness `a`.
#[derive(Clone, Debug, PartialEq)]
pub struct Ribbon {
    /// Half the thickness, `a`.
    pub half_width: f64,
    /// Normal offsets of the satellite rows, `−a … a` without 0.
    pub offsets: Vec<f64>,
    /// Spring constant `S` (force per displacement) of each satellite.
    pub stiffness: f64,
    /// The section's normal comes from the chord `X_{k+reach} − X_{k−reach}`, `reach = ⌈a/ds⌉`
    /// (cut at the ends).
    pub reach: usize,
}

impl Ribbon {
    /// Rows for a filament of full thickness `thickness` and point spacing `ds`, springs `S`.
    pub fn new(thickness: f64, ds: f64, stiffness: f64) -> Self {
        let a = 0.5 * thickness;
        let m = (a / ds - 1e-9).ceil().max(1.0) as usize;
        let mut offsets: Vec<f64> = (1..=m).rev().map(|j| -a * j as f64 / m as f64).collect();
        offsets.extend((1..=m).map(|j| a * j as f64 / m as f64));
        Ribbon {
            half_width: a,
            offsets,
            stiffness,
            reach: (a / ds - 1e-9).ceil().max(1.0) as usize,
        }
    }

    /// Number of satellites of a filament of `n` centre-line points.
    pub fn satellites(&self, n: usize) -> usize {
        self.offsets.len() * n
    }

    /// Where the satellites belong for the centre line `centre`: row by row.
    pub fn targets(&self, centre: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let normals: Vec<[f64; 2]> = (0..centre.len())
            .map(|k| normal(centre, k, self.reach).0)
            .collect();
        let mut out = Vec::with_capacity(self.satellites(centre.len()));
        for &o in &self.offsets {
            for (x, nv) in centre.iter().zip(&normals) {
                out.push([x[0] + o * nv[0], x[1] + o * nv[1]]);
            }
        }
        out
    }

    /// Spring energy of `points` (centre line first, then the satellites).
    pub fn energy(&self, n: usize, points: &[[f64; 2]]) -> f64 {
        let targets = self.targets(&points[..n]);
        0.5 * self.stiffness
            * points[n..]
                .iter()
                .zip(&targets)
                .map(|(y, t)| (y[0] - t[0]).powi(2) + (y[1] - t[1]).powi(2))
                .sum::<f64>()
    }

    /// Adds `−∂E_r/∂X` to `out` for every point (centre line and satellites).
    ///
    /// With `d = Y − X_k − o n_k` the satellite feels `−S d`, `X_k` feels `+S d`, and because
    /// `∂n/∂t` applied transposed to `d` is `−n (t̂·d)/|t|`, the two points that define the
    /// tangent `t = X_hi − X_lo` feel `∓S o n (t̂·d)/|t|`: the section's couple.
    pub fn add_forces(&self, n: usize, points: &[[f64; 2]], out: &mut [[f64; 2]]) {
        let s = self.stiffness;
        let frames: Vec<_> = (0..n)
            .map(|k| normal(&points[..n], k, self.reach))
            .collect();
        for (r, &o) in self.offsets.iter().enumerate() {
            for k in 0..n {
                let (nv, t, len, lo, hi) = frames[k];
                let y = points[n + r * n + k];
                let x = points[k];
                let d = [y[0] - x[0] - o * nv[0], y[1] - x[1] - o * nv[1]];
                let sat = &mut out[n + r * n + k];
                sat[0] -= s * d[0];
                sat[1] -= s * d[1];
                out[k][0] += s * d[0];
                out[k][1] += s * d[1];
                if len > 0.0 {
                    let c = -s * o * (t[0] * d[0] + t[1] * d[1]) / len;
                    out[hi][0] += c * nv[0];
                    out[hi][1] += c * nv[1];
                    out[lo][0] -= c * nv[0];
                    out[lo][1] -= c * nv[1];
                }
            }
        }
    }

    /// Adds `K_r v` to `out`, `K_r = ∂F_r/∂X` being the springs' force Jacobian at `points`, as
    /// a central difference of [`Self::add_forces`] along `v`. The forces are smooth in the
    /// points (the chord never vanishes), so with the step ε·|v|∞ = 1e-6·a the truncation
    /// error is O(ε²) and the round-off about 1e-16/1e-6 = 1e-10 relative, far below the
    /// implicit solve's tolerance 1e-6 (the test holds it to a coarser difference within 1e-5).
    /// The exact Hessian needs the second derivatives of the chord normal; it buys nothing here.
    pub fn add_force_jacobian_times(
        &self,
        n: usize,
        points: &[[f64; 2]],
        v: &[[f64; 2]],
        out: &mut [[f64; 2]],
    ) {
        let vmax = v
            .iter()
            .fold(0.0f64, |m, a| m.max(a[0].abs()).max(a[1].abs()));
        if vmax == 0.0 {
            return;
        }
        let eps = 1e-6 * self.half_width / vmax;
        let shifted = |sign: f64| {
            let p: Vec<[f64; 2]> = points
                .iter()
                .zip(v)
                .map(|(x, d)| [x[0] + sign * eps * d[0], x[1] + sign * eps * d[1]])
                .collect();
            let mut f = vec![[0.0; 2]; points.len()];
            self.add_forces(n, &p, &mut f);
            f
        };
        let (plus, minus) = (shifted(1.0), shifted(-1.0));
        for ((o, a), b) in out.iter_mut().zip(&plus).zip(&minus) {
            o[0] += (a[0] - b[0]) / (2.0 * eps);
            o[1] += (a[1] - b[1]) / (2.0 * eps);
        }
    }

    /// Moves each satellite by the displacement its centre point had (`before` → `points`), so a
    /// kinematic change of the centre line (the spacing filter) carries its sections along.
    pub fn follow(&self, n: usize, before: &[[f64; 2]], points: &mut [[f64; 2]]) {
        for r in 0..self.offsets.len() {
            for k in 0..n {
                let d = [points[k][0] - before[k][0], points[k][1] - before[k][1]];
                let p = &mut points[n + r * n + k];
                p[0] += d[0];
                p[1] += d[1];
            }
        }
    }
}

/// Unit normal at centre point `k`, with the unit tangent, the length of the chord it comes
/// from and the chord's two point indices (central difference inside, one-sided at the ends).
fn normal(centre: &[[f64; 2]], k: usize, reach: usize) -> ([f64; 2], [f64; 2], f64, usize, usize) {
    let last = centre.len() - 1;
    let (lo, hi) = (k.saturating_sub(reach), (k + reach).min(last));
    let d = [centre[hi][0] - centre[lo][0], centre[hi][1] - centre[lo][1]];
    let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if len > 0.0 {
        let t = [d[0] / len, d[1] / len];
        ([-t[1], t[0]], t, len, lo, hi)
    } else {
        ([0.0, 0.0], [0.0, 0.0], 0.0, lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn bent(n: usize, ds: f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let s = k as f64 * ds;
                [0.3 + s, 0.2 + 0.3 * s * s]
            })
            .collect()
    }

    /// The forces are the exact negative gradient of the energy (central differences), and sum
    /// to zero force and zero torque (the energy is invariant under rigid motions).
    #[test]
    fn forces_are_the_gradient_and_carry_no_net_force_or_torque() {
        let (n, ds) = (9, 0.01);
        let rib = Ribbon::new(0.05, ds, 1e3);
        assert_eq!(rib.offsets.len(), 6);
        let mut pts = bent(n, ds);
        let mut rng = SplitMix64::new(7);
        for t in rib.targets(&pts.clone()) {
            pts.push([t[0] + 1e-3 * rng.normal(), t[1] + 1e-3 * rng.normal()]);
        }
        let mut f = vec![[0.0; 2]; pts.len()];
        rib.add_forces(n, &pts, &mut f);
        let eps = 1e-7;
        let mut worst = 0.0f64;
        let scale = f
            .iter()
            .map(|v| v[0].abs().max(v[1].abs()))
            .fold(0.0, f64::max);
        for i in 0..pts.len() {
            for c in 0..2 {
                let mut p = pts.clone();
                p[i][c] += eps;
                let ep = rib.energy(n, &p);
                p[i][c] -= 2.0 * eps;
                let em = rib.energy(n, &p);
                let g = -(ep - em) / (2.0 * eps);
                worst = worst.max((g - f[i][c]).abs());
            }
        }
        assert!(
            worst < 1e-5 * scale,
            "gradient mismatch {worst:e} of {scale:e}"
        );
        let net: [f64; 2] = f.iter().fold([0.0; 2], |a, v| [a[0] + v[0], a[1] + v[1]]);
        let torque: f64 = pts
            .iter()
            .zip(&f)
            .map(|(p, v)| p[0] * v[1] - p[1] * v[0])
            .sum();
        assert!(
            net[0].abs() < 1e-10 * scale && net[1].abs() < 1e-10 * scale,
            "{net:?}"
        );
        assert!(torque.abs() < 1e-10 * scale, "torque {torque:e}");
    }

    /// The Jacobian product is the negative Hessian of the energy: symmetric (`wᵀKv = vᵀKw`
    /// to 1e-7 relative), zero on a rigid translation, and equal to a coarser central
    /// difference of the forces (step 1e-4·a) to 1e-5 relative.
    #[test]
    fn jacobian_is_the_symmetric_negative_hessian() {
        let (n, ds) = (9, 0.01);
        let rib = Ribbon::new(0.05, ds, 1e3);
        let mut pts = bent(n, ds);
        let mut rng = SplitMix64::new(11);
        for t in rib.targets(&pts.clone()) {
            pts.push([t[0] + 1e-3 * rng.normal(), t[1] + 1e-3 * rng.normal()]);
        }
        let mut random = || -> Vec<[f64; 2]> {
            (0..pts.len())
                .map(|_| [rng.normal(), rng.normal()])
                .collect()
        };
        let (v, w) = (random(), random());
        let k_times = |x: &[[f64; 2]]| {
            let mut o = vec![[0.0; 2]; pts.len()];
            rib.add_force_jacobian_times(n, &pts, x, &mut o);
            o
        };
        let dot = |a: &[[f64; 2]], b: &[[f64; 2]]| {
            a.iter()
                .zip(b)
                .map(|(p, q)| p[0] * q[0] + p[1] * q[1])
                .sum::<f64>()
        };
        let (kv, kw) = (k_times(&v), k_times(&w));
        let scale = dot(&kv, &kv).sqrt() * dot(&w, &w).sqrt();
        assert!((dot(&w, &kv) - dot(&v, &kw)).abs() < 1e-7 * scale);
        let shift = k_times(&vec![[0.7, -0.3]; pts.len()]);
        let worst = shift
            .iter()
            .fold(0.0f64, |m, a| m.max(a[0].abs()).max(a[1].abs()));
        assert!(worst < 1e-6 * scale.sqrt(), "translation: {worst:e}");
        let h = 1e-4 * rib.half_width;
        let force = |sign: f64| {
            let p: Vec<[f64; 2]> = pts
                .iter()
                .zip(&v)
                .map(|(x, d)| [x[0] + sign * h * d[0], x[1] + sign * h * d[1]])
                .collect();
            let mut f = vec![[0.0; 2]; pts.len()];
            rib.add_forces(n, &p, &mut f);
            f
        };
        let (fp, fm) = (force(1.0), force(-1.0));
        let mut err = 0.0f64;
        for i in 0..pts.len() {
            for c in 0..2 {
                err = err.max(((fp[i][c] - fm[i][c]) / (2.0 * h) - kv[i][c]).abs());
            }
        }
        let kmax = kv
            .iter()
            .fold(0.0f64, |m, a| m.max(a[0].abs()).max(a[1].abs()));
        assert!(err < 1e-5 * kmax, "{err:e} against {kmax:e}");
    }

    /// Satellites on their targets feel nothing (to round-off); rows are at most `ds` apart and
    /// span ±a.
    #[test]
    fn rows_fill_the_section() {
        let ds = 0.004;
        let rib = Ribbon::new(0.02, ds, 1.0);
        let o = &rib.offsets;
        assert_eq!(o.len(), 6);
        assert!((o[0] + 0.01).abs() < 1e-15 && (o[5] - 0.01).abs() < 1e-15);
        assert!(o.windows(2).all(|w| w[1] > w[0]));
        assert!((o[3] - o[2]) <= 2.0 * ds && (o[1] - o[0]) <= ds + 1e-15);
        let mut pts = bent(7, ds);
        let t = rib.targets(&pts);
        pts.extend(t);
        let mut f = vec![[0.0; 2]; pts.len()];
        rib.add_forces(7, &pts, &mut f);
        // zero up to the round-off of X + o·n − X − o·n (S = 1, positions ≈ 0.3)
        assert!(
            f.iter().all(|v| v[0].abs() < 1e-15 && v[1].abs() < 1e-15),
            "{f:?}"
        );
        assert!(rib.energy(7, &pts) < 1e-30);
    }
}
