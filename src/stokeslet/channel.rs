//! The regularized Stokeslet in the thesis's channel: periodic in x with period `lx`, no-slip
//! walls at y = 0 and y = `ly`. The walls move with the imposed shear, which the scheme adds
//! at the points, so the *disturbance* this Green's function describes vanishes on them.
//! docs/stokeslet.md derives it. For a unit force at `x₀` (μ = 1), the velocity at `x` is
//!
//! ```text
//! G(x, x₀) = S_ε(ξ) + [P − S₀](ξ) + W(x, x₀),      ξ = x − x₀, ξ_x wrapped into [−lx/2, lx/2]
//! ```
//!
//! with `S_ε` the free-space blob ([`Blob`], the central image only), `P` the singular
//! periodic row of Stokeslets in closed form (`ln(cosh ky − cos kx)`, Pozrikidis), `S₀` the
//! singular Stokeslet (so `P − S₀` is smooth in the central cell) and `W` the walls'
//! correction: per Fourier mode `k ≠ 0` the homogeneous biharmonic stream function
//! `ψ = a e^{−ky} + b ky e^{−ky} + c e^{−k(H−y)} + d k(H−y) e^{−k(H−y)}` that cancels `P` on
//! both walls, and at `k = 0` the linear profile that turns `P`'s mean `(1 − k₁|η|)/4π` into
//! the channel's piecewise-linear one (a horizontal force per period drives a net flux, as on
//! the periodic MAC grid, where no mean pressure gradient is imposed; a vertical one is held
//! by the pressure). `W` is smooth at the source; the blob enters it, and the images of `P`,
//! through their Laplacians to O(ε⁴) ([`Channel::tensor`]).

use super::Blob;
use nalgebra::{DMatrix, Matrix4, Vector4};
use std::f64::consts::PI;

/// Truncation: the modes kept make the first one dropped smaller than this (relative to the
/// Stokeslet's O(1/4π) scale) for the closest point to a wall ([`Channel::modes_for_gap`]).
pub const MODE_TOL: f64 = 1e-13;

/// Upper bound on the mode count (points within ε of a wall would need more).
pub const MAX_MODES: usize = 20_000;

type Tensor = [[f64; 2]; 2];

/// The channel `[0, lx) × [0, ly]` (periodic in x) and the blob of its points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel {
    pub blob: Blob,
    pub lx: f64,
    pub ly: f64,
}

/// The inverted 4×4 wall systems of modes 1..=n ([`Channel::mode_inverses`]).
pub struct Modes(Vec<Matrix4<f64>>);

impl Modes {
    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl Channel {
    /// The fundamental wavenumber 2π/lx.
    pub fn k1(self) -> f64 {
        2.0 * PI / self.lx
    }

    /// `dx` wrapped into `[−lx/2, lx/2]`.
    pub fn wrap(self, dx: f64) -> f64 {
        dx - self.lx * (dx / self.lx).round()
    }

    /// Modes for a source–target pair whose summed wall distances are at least `gap`: the
    /// slowest term of mode k is ≲ (1 + k·gap)² e^{−k·gap} (each wall distance brings a
    /// factor (1 + kd) e^{−kd}), and the dropped tail is that over `1 − e^{−k₁·gap}`; the
    /// count makes it ≤ [`MODE_TOL`].
    pub fn modes_for_gap(self, gap: f64) -> usize {
        let k1 = self.k1();
        let ratio = (-k1 * gap).exp();
        let target = -MODE_TOL.ln() - (1.0 - ratio).ln();
        // x − 2 ln(1 + x) = target, by fixed point
        let mut x = target;
        for _ in 0..60 {
            x = target + 2.0 * (1.0 + x).ln();
        }
        ((x / (k1 * gap)).ceil() as usize).clamp(1, MAX_MODES)
    }

    /// Modes for the points (flattened `[x0, y0, …]`): the gap is twice the smallest wall
    /// distance, floored at 2ε (a blob that close overlaps the wall anyway). Points on or
    /// outside a wall are an error.
    pub fn modes_for(self, points: &[f64]) -> Result<usize, String> {
        let mut d = f64::INFINITY;
        for &y in points.iter().skip(1).step_by(2) {
            if !(y > 0.0 && y < self.ly) {
                return Err(format!(
                    "a point at y = {y} is outside the channel 0 < y < {}",
                    self.ly
                ));
            }
            d = d.min(y.min(self.ly - y));
        }
        Ok(self.modes_for_gap(2.0 * d.max(self.blob.eps)))
    }

    /// The wall systems of modes 1..=n: rows ψ(0), ψ'(0)/k, ψ(H), ψ'(H)/k of the four
    /// decaying homogeneous solutions (module docs), inverted.
    pub fn mode_inverses(self, n: usize) -> Modes {
        let k1 = self.k1();
        Modes(
            (1..=n)
                .map(|m| {
                    let kh = k1 * m as f64 * self.ly;
                    let e = (-kh).exp();
                    #[rustfmt::skip]
                    let a = Matrix4::new(
                        1.0, 0.0, e, kh * e,
                        -1.0, 1.0, e, (kh - 1.0) * e,
                        e, kh * e, 1.0, 0.0,
                        -e, (1.0 - kh) * e, 1.0, -1.0,
                    );
                    a.try_inverse()
                        .expect("the wall system of a mode is regular")
                })
                .collect(),
        )
    }

    /// `μ(P − S₀)(ξ)` for `|ξ_x| ≤ lx/2`: every image of the singular periodic row but the
    /// central one. With `A = ½ ln(2 cosh ky − 2 cos kx)`, `P = (1/4π)[−A − yA_y + 1, yA_x;
    /// yA_x, −A + yA_y]`, and `S₀` is the same form with `A₀ = ln r + ½` (the blob's gauge),
    /// so the difference is that form of `D = A − A₀` without the constant.
    pub fn periodic_difference(self, xi: [f64; 2]) -> Tensor {
        let k = self.k1();
        let [x, y] = xi;
        let r2 = x * x + y * y;
        let (d, dx, dy) = if r2 == 0.0 {
            (k.ln() - 0.5, 0.0, 0.0)
        } else {
            // q = (cosh ky − cos kx)/2 without cancellation
            let (sh, sn) = ((0.5 * k * y).sinh(), (0.5 * k * x).sin());
            let q = sh * sh + sn * sn;
            (
                0.5 * (4.0 * q / r2).ln() - 0.5,
                k * (k * x).sin() / (4.0 * q) - x / r2,
                k * (k * y).sinh() / (4.0 * q) - y / r2,
            )
        };
        let c = 1.0 / (4.0 * PI);
        [
            [c * (-d - y * dy), c * y * dx],
            [c * y * dx, c * (-d + y * dy)],
        ]
    }

    /// The walls' correction `W(x, x₀)` (module docs) with the modes of `inv`, and its
    /// Laplacian in `x`: per mode `(D² − k²)ψ_h = −2k²(b e^{−ky} + d e^{−k(H−y)})`.
    pub fn wall_part(self, inv: &Modes, x: [f64; 2], x0: [f64; 2]) -> (Tensor, Tensor) {
        let (h, l, k1) = (self.ly, self.lx, self.k1());
        let (y, y0) = (x[1], x0[1]);
        // k = 0: the channel's profile (y(H−y0) or y0(H−y))/(LH) less P's mean (1 − k1|η|)/4π
        let (mut t, mut lap) = ([[0.0; 2]; 2], [[0.0; 2]; 2]);
        t[0][0] = -1.0 / (4.0 * PI) + (y0 * (h - y) + (h - y0) * y) / (2.0 * l * h);
        // e^{−k y}, e^{−k(H−y)}, e^{−k y0}, e^{−k(H−y0)} and e^{ikξ} by recurrence in the mode
        let steps = [y, h - y, y0, h - y0].map(|d| (-k1 * d).exp());
        let mut pow = [1.0; 4];
        let (s1, c1) = (k1 * (x[0] - x0[0])).sin_cos();
        let (mut cs, mut sn) = (1.0, 0.0);
        for (m, a) in inv.0.iter().enumerate() {
            let k = k1 * (m + 1) as f64;
            for (p, s) in pow.iter_mut().zip(steps) {
                *p *= s;
            }
            (cs, sn) = (cs * c1 - sn * s1, sn * c1 + cs * s1);
            let [ey, ehy, e0, e1] = pow;
            let d1 = h - y0;
            // −(ψ, ψ'/k) of P's mode on the walls: x force ψ = −g'(η)/L, y force (factor i
            // dropped) χ = k g(η)/L, g = (1 + k|η|) e^{−k|η|}/4k³
            let q = 1.0 / (4.0 * k * l);
            let rx = Vector4::new(
                y0 * e0,
                (k * y0 - 1.0) * e0 / k,
                -d1 * e1,
                (k * d1 - 1.0) * e1 / k,
            );
            let ry = Vector4::new(
                -(1.0 + k * y0) * e0 / k,
                -y0 * e0,
                -(1.0 + k * d1) * e1 / k,
                d1 * e1,
            );
            let (cx, cy) = (a * rx * q, a * ry * q);
            let b = Vector4::new(ey, k * y * ey, ehy, k * (h - y) * ehy);
            let db = Vector4::new(-ey, (1.0 - k * y) * ey, ehy, (k * (h - y) - 1.0) * ehy);
            let (px, dpx) = (cx.dot(&b), k * cx.dot(&db));
            let (py, dpy) = (cy.dot(&b), k * cy.dot(&db));
            t[0][0] += 2.0 * dpx * cs;
            t[1][0] += 2.0 * k * px * sn;
            t[0][1] -= 2.0 * dpy * sn;
            t[1][1] += 2.0 * k * py * cs;
            // ΔW: Ψ = −2k²(b e^{−ky} + d e^{−k(H−y)}), Ψ' = 2k³(b e^{−ky} − d e^{−k(H−y)})
            let lx = (
                -2.0 * k * k * (cx[1] * ey + cx[3] * ehy),
                2.0 * k.powi(3) * (cx[1] * ey - cx[3] * ehy),
            );
            let ly = (
                -2.0 * k * k * (cy[1] * ey + cy[3] * ehy),
                2.0 * k.powi(3) * (cy[1] * ey - cy[3] * ehy),
            );
            lap[0][0] += 2.0 * lx.1 * cs;
            lap[1][0] += 2.0 * k * lx.0 * sn;
            lap[0][1] -= 2.0 * ly.1 * sn;
            lap[1][1] += 2.0 * k * ly.0 * cs;
        }
        (t, lap)
    }

    /// `μΔ(P − S₀)(ξ)`: with the harmonic D of [`Self::periodic_difference`],
    /// `4πΔ(P − S₀) = [−2D_yy, 2D_xy; 2D_xy, 2D_yy]`, and `D = ln k − ½ + k²(y² − x²)/24 + O(r⁴)`
    /// at the source.
    pub fn periodic_laplacian(self, xi: [f64; 2]) -> Tensor {
        let k = self.k1();
        let [x, y] = xi;
        let r2 = x * x + y * y;
        let (dyy, dxy) = if k * k * r2 < 1e-8 {
            (k * k / 12.0, 0.0)
        } else {
            let (sh, sn) = ((0.5 * k * y).sinh(), (0.5 * k * x).sin());
            let c = 2.0 * (sh * sh + sn * sn); // cosh ky − cos kx
            // 1 − cosh ky cos kx = 2 sin²(kx/2) − 2 cos kx sinh²(ky/2)
            let num = 2.0 * sn * sn - 2.0 * (k * x).cos() * sh * sh;
            let ayy = 0.5 * k * k * num / (c * c);
            let axy = -0.5 * k * k * (k * x).sin() * (k * y).sinh() / (c * c);
            let r4 = r2 * r2;
            (ayy - (x * x - y * y) / r4, axy + 2.0 * x * y / r4)
        };
        let c = 1.0 / (4.0 * PI);
        [
            [-2.0 * c * dyy, 2.0 * c * dxy],
            [2.0 * c * dxy, 2.0 * c * dyy],
        ]
    }

    /// The regularized channel tensor `μ G(x, x₀)`: velocity at `x` per unit force at `x₀`.
    /// The smooth parts carry the blob to O(ε⁴): the images' `(ε²/4)Δ(P − S₀)` (exact: a
    /// Gaussian blob far from its centre is `S₀ + (ε²/4)ΔS₀`) and the walls'
    /// `(ε²/8)(Δ_x + Δ_x₀)W` (a Gaussian of variance σ² = ε²/4 on each argument, as the IB
    /// scheme's spread and interpolation; `Δ_x₀W(x, x₀) = [Δ_x W(x₀, x)]ᵀ` by reciprocity).
    pub fn tensor(self, inv: &Modes, x: [f64; 2], x0: [f64; 2]) -> Tensor {
        let xi = [self.wrap(x[0] - x0[0]), x[1] - x0[1]];
        let e2 = self.blob.eps * self.blob.eps;
        let (w, lap) = self.wall_part(inv, x, x0);
        let (_, lap0) = self.wall_part(inv, x0, x);
        let free = add(self.blob.tensor(xi), self.periodic_difference(xi));
        let images = scale(self.periodic_laplacian(xi), 0.25 * e2);
        let walls = add(w, scale(add(lap, transpose(lap0)), 0.125 * e2));
        add(add(free, images), walls)
    }

    /// The singular channel Green's function `μ(P + W)` (the blob replaced by `S₀`), whose
    /// velocity vanishes on the walls.
    pub fn singular(self, inv: &Modes, x: [f64; 2], x0: [f64; 2]) -> Tensor {
        let xi = [self.wrap(x[0] - x0[0]), x[1] - x0[1]];
        add(
            add(singular_stokeslet(xi), self.periodic_difference(xi)),
            self.wall_part(inv, x, x0).0,
        )
    }

    /// The dense `2N×2N` mobility in the channel (layout of [`super::matrix`]); symmetric by
    /// reciprocity, `G(x, x₀) = G(x₀, x)ᵀ`, so each pair is evaluated once.
    pub fn matrix(self, mu: f64, points: &[f64]) -> Result<DMatrix<f64>, String> {
        let n = points.len() / 2;
        let inv = self.mode_inverses(self.modes_for(points)?);
        let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
        let at = |i: usize| [points[2 * i], points[2 * i + 1]];
        for i in 0..n {
            for j in i..n {
                let g = self.tensor(&inv, at(i), at(j));
                for a in 0..2 {
                    for b in 0..2 {
                        m[(2 * i + a, 2 * j + b)] = g[a][b] / mu;
                        m[(2 * j + b, 2 * i + a)] = g[a][b] / mu;
                    }
                }
            }
        }
        Ok(m)
    }
}

/// The singular 2D Stokeslet in the blob's gauge, `(−(ln r + ½) I + ξξ/r²)/4π`.
pub fn singular_stokeslet(xi: [f64; 2]) -> Tensor {
    let r2 = xi[0] * xi[0] + xi[1] * xi[1];
    let (a, b) = (-(0.5 * r2.ln() + 0.5), 1.0 / r2);
    let c = 1.0 / (4.0 * PI);
    [
        [c * (a + b * xi[0] * xi[0]), c * b * xi[0] * xi[1]],
        [c * b * xi[0] * xi[1], c * (a + b * xi[1] * xi[1])],
    ]
}

fn scale(a: Tensor, s: f64) -> Tensor {
    a.map(|r| r.map(|v| v * s))
}

fn transpose(a: Tensor) -> Tensor {
    [[a[0][0], a[1][0]], [a[0][1], a[1][1]]]
}

fn add(a: Tensor, b: Tensor) -> Tensor {
    [
        [a[0][0] + b[0][0], a[0][1] + b[0][1]],
        [a[1][0] + b[1][0], a[1][1] + b[1][1]],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel() -> Channel {
        Channel {
            blob: Blob { eps: 2.0 / 128.0 },
            lx: 2.0,
            ly: 0.5,
        }
    }

    fn max_abs(t: Tensor) -> f64 {
        t.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    fn sub(a: Tensor, b: Tensor) -> Tensor {
        add(a, b.map(|r| r.map(|v| -v)))
    }

    const SOURCES: [[f64; 2]; 4] = [[0.3, 0.25], [1.1, 0.1], [0.0, 0.45], [1.9, 0.03]];

    /// No slip: the singular channel Green's function vanishes on both walls, for sources at
    /// wall distances 0.03–0.25 and targets along the whole period (|G| ≤ 1e-12 against an
    /// O(0.1) Stokeslet; the free part P alone is O(0.1) there).
    #[test]
    fn disturbance_vanishes_on_both_walls() {
        let c = channel();
        let mut worst = 0.0f64;
        for x0 in SOURCES {
            let inv = c.mode_inverses(c.modes_for_gap(x0[1].min(c.ly - x0[1])));
            for i in 0..40 {
                for y in [0.0, c.ly] {
                    let x = [c.lx * i as f64 / 40.0, y];
                    worst = worst.max(max_abs(c.singular(&inv, x, x0)));
                }
            }
        }
        eprintln!("max |G| on the walls: {worst:e}");
        assert!(worst < 1e-12, "wall velocity {worst:e}");
    }

    /// Reciprocity `G_ij(x, x₀) = G_ji(x₀, x)` of the walls' part (and so of the whole).
    #[test]
    fn wall_part_is_reciprocal() {
        let c = channel();
        let inv = c.mode_inverses(400);
        let mut worst = 0.0f64;
        for x0 in SOURCES {
            for x in SOURCES {
                let (a, b) = (c.wall_part(&inv, x, x0).0, c.wall_part(&inv, x0, x).0);
                let bt = [[b[0][0], b[1][0]], [b[0][1], b[1][1]]];
                worst = worst.max(max_abs(sub(a, bt)));
            }
        }
        eprintln!("reciprocity defect {worst:e}");
        assert!(worst < 1e-13, "reciprocity defect {worst:e}");
    }

    /// Periodic in x: the closed-form row `P = S₀ + (P − S₀)` takes the same values at ξ and
    /// ξ ± lx (evaluated without the wrap, 1e-12), and the singular Green's function has no
    /// slope jump where the wrap of ξ_x flips from lx/2 to −lx/2 (one-sided differences).
    #[test]
    fn periodic_in_x() {
        let c = channel();
        let row = |xi: [f64; 2]| add(singular_stokeslet(xi), c.periodic_difference(xi));
        let mut worst = 0.0f64;
        for xi in [[0.3, 0.1], [-0.7, -0.2], [0.95, 0.01], [0.05, 0.3]] {
            for shift in [c.lx, -c.lx] {
                worst = worst.max(max_abs(sub(row(xi), row([xi[0] + shift, xi[1]]))));
            }
        }
        let inv = c.mode_inverses(200);
        let (x0, d, y) = ([0.4, 0.2], 1e-6, 0.31);
        let at = |x: f64| c.singular(&inv, [x, y], x0);
        let (lo, hi) = (x0[0] + 0.5 * c.lx - d, x0[0] + 0.5 * c.lx + d);
        let (dl, dh) = (sub(at(lo), at(lo - 2.0 * d)), sub(at(hi + 2.0 * d), at(hi)));
        let kink = max_abs(sub(dl, dh)) / (2.0 * d);
        eprintln!("P(ξ) − P(ξ ± lx): {worst:e}; slope jump at the wrap {kink:e}");
        assert!(
            worst < 1e-12 && kink < 1e-6,
            "periodicity {worst:e}, slope jump {kink:e}"
        );
    }

    /// ∇·G = 0 by central differences (step 1e-5) for the regularized tensor, near the
    /// source (r ~ ε) and across the channel: |∇·G| ≤ 1e-6 against gradients of O(1/r).
    #[test]
    fn regularized_channel_flow_is_divergence_free() {
        let c = channel();
        let x0 = [0.7, 0.18];
        let inv = c.mode_inverses(c.modes_for_gap(0.2));
        let h = 1e-5;
        let mut worst = 0.0f64;
        for (dx, dy) in [
            (0.01, 0.0),
            (0.0, -0.012),
            (0.03, 0.04),
            (0.5, 0.2),
            (-0.9, -0.1),
        ] {
            let x = [x0[0] + dx, x0[1] + dy];
            let g = |ox: f64, oy: f64| c.tensor(&inv, [x[0] + ox, x[1] + oy], x0);
            for b in 0..2 {
                let div = (g(h, 0.0)[0][b] - g(-h, 0.0)[0][b] + g(0.0, h)[1][b] - g(0.0, -h)[1][b])
                    / (2.0 * h);
                worst = worst.max(div.abs());
            }
        }
        eprintln!("max |div G| = {worst:e}");
        assert!(worst < 1e-6, "div G = {worst:e}");
    }

    /// The k = 0 mode: the x-average of the singular Green's function (trapezoid, 400 points,
    /// spectrally accurate off the source's height) is the channel's piecewise-linear profile
    /// `y(H − y₀)/(LH)` below the source and `y₀(H − y)/(LH)` above for a horizontal force,
    /// and zero for the other components (to 1e-11).
    #[test]
    fn mean_flow_is_the_piecewise_linear_profile() {
        let c = channel();
        let (h, l) = (c.ly, c.lx);
        let x0 = [0.3, 0.17];
        let inv = c.mode_inverses(c.modes_for_gap(0.1));
        for y in [0.05, 0.12, 0.22, 0.4, 0.48] {
            let m = 400;
            let mut mean = [[0.0; 2]; 2];
            for i in 0..m {
                let g = c.singular(&inv, [l * i as f64 / m as f64, y], x0);
                mean = add(mean, g.map(|r| r.map(|v| v / m as f64)));
            }
            let y0 = x0[1];
            let want = if y < y0 { y * (h - y0) } else { y0 * (h - y) } / (l * h);
            let err = max_abs(sub(mean, [[want, 0.0], [0.0, 0.0]]));
            eprintln!(
                "y = {y}: <G_xx> = {:.15} vs {want:.15}, err {err:e}",
                mean[0][0]
            );
            assert!(err < 1e-11, "y = {y}: mean {mean:?}, want G_xx = {want}");
        }
    }

    /// The adaptive mode count against four times as many modes: ≤ 1e-12 for pairs from
    /// 0.02 off a wall to the centre line.
    #[test]
    fn mode_truncation_meets_its_tolerance() {
        let c = channel();
        let pts = [0.1, 0.02, 0.15, 0.05, 1.0, 0.25, 1.6, 0.47];
        let n = c.modes_for(&pts).unwrap();
        let many = c.mode_inverses(4 * n);
        let error = |modes: usize| {
            let few = c.mode_inverses(modes);
            let mut worst = 0.0f64;
            for i in 0..4 {
                for j in 0..4 {
                    let (x, x0) = ([pts[2 * i], pts[2 * i + 1]], [pts[2 * j], pts[2 * j + 1]]);
                    let d = sub(c.tensor(&few, x, x0), c.tensor(&many, x, x0));
                    worst = worst.max(max_abs(d));
                }
            }
            worst
        };
        let (worst, half) = (error(n), error(n / 2));
        eprintln!("{n} modes: truncation error {worst:e} ({half:e} with half as many)");
        assert!(worst < 1e-12, "{n} modes: truncation error {worst:e}");
        // and the count is not wasteful: half as many miss the tolerance
        assert!(half > 1e-12, "{} modes already give {half:e}", n / 2);
        assert!(c.modes_for(&[0.1, -0.01]).is_err());
    }
}
