//! Immersed-boundary coupling: delta kernels (4-point, or a Gaussian of physical width),
//! spreading of Lagrangian forces to the MAC grid and interpolation of MAC velocities to
//! Lagrangian points.
//!
//! With `δ_h(x, y) = φ(x/hx)·φ(y/hy)/(hx·hy)`:
//!
//! * spreading adds `f(x) = Σ_k F_k δ_h(x − X_k)` — `F_k` is the force *on point k* (force
//!   density × Δs already multiplied in, as [`crate::body`] returns it);
//! * interpolation returns `U_k = Σ_x u(x) δ_h(x − X_k) hx hy`.
//!
//! Each velocity component uses its own staggered node positions (`u` at `(i·hx, (j+½)hy)`,
//! `v` at `((i+½)hx, j·hy)`), x wraps periodically, and only unknown nodes take part (`u`
//! rows `0..ny`, `v` rows `1..ny`; the `v` wall rows and anything beyond the walls are
//! skipped). Both operations visit exactly the same nodes with the same weights, so they are
//! adjoint: `Σ_x f·u hx hy = Σ_k F_k·U_k` to round-off. Near a wall part of the kernel is cut
//! off, so there a spread force is not fully conserved (the wall absorbs the rest).

mod kernel;

pub use kernel::{
    EULER_GAMMA, GAUSSIAN_CUTOFF, GAUSSIAN_MAX_CELLS, GAUSSIAN_MAX_NODES, GAUSSIAN_MIN_CELLS,
    Kernel, SUPPORT_HALF_WIDTH, gaussian_weights,
};

use crate::grid::{Grid, MacVector};

/// The tensor-product stencil of one point for one velocity component: `M` nodes per axis at
/// most (4 for the 4-point kernels), of which the first `ncols` × `nrows` are used.
struct Stencil<const M: usize> {
    /// Wrapped column indices of the nodes.
    cols: [usize; M],
    ncols: usize,
    /// Row index of the first node (may be outside the grid).
    row0: i64,
    nrows: usize,
    wx: [f64; M],
    wy: [f64; M],
}

impl Stencil<4> {
    /// 4-point stencil of the point `(x, y)` for nodes at `((i + ox)·hx, (j + oy)·hy)`.
    #[inline]
    fn four_point(grid: &Grid, kernel: Kernel, x: f64, y: f64, ox: f64, oy: f64) -> Self {
        let (col0, wx) = axis_weights(kernel, x / grid.hx - ox);
        let (row0, wy) = axis_weights(kernel, y / grid.hy - oy);
        let nx = grid.nx as i64;
        let first = col0.rem_euclid(nx) as usize;
        let mut cols = [0usize; 4];
        for (k, c) in cols.iter_mut().enumerate() {
            let i = first + k;
            // nx ≥ 4 (Grid::new), so one wrap is enough.
            *c = if i >= grid.nx { i - grid.nx } else { i };
        }
        Stencil {
            cols,
            ncols: 4,
            row0,
            nrows: 4,
            wx,
            wy,
        }
    }
}

impl Stencil<GAUSSIAN_MAX_NODES> {
    /// Gaussian stencil (σ in length units) of the point `(x, y)`, nodes as
    /// [`Stencil::four_point`].
    #[inline]
    fn gaussian(grid: &Grid, sigma: f64, x: f64, y: f64, ox: f64, oy: f64) -> Self {
        let mut wx = [0.0; GAUSSIAN_MAX_NODES];
        let mut wy = [0.0; GAUSSIAN_MAX_NODES];
        let (col0, ncols) = gaussian_weights(x / grid.hx - ox, sigma / grid.hx, &mut wx);
        let (row0, nrows) = gaussian_weights(y / grid.hy - oy, sigma / grid.hy, &mut wy);
        let nx = grid.nx as i64;
        let mut cols = [0usize; GAUSSIAN_MAX_NODES];
        for (k, c) in cols.iter_mut().take(ncols).enumerate() {
            *c = (col0 + k as i64).rem_euclid(nx) as usize;
        }
        Stencil {
            cols,
            ncols,
            row0,
            nrows,
            wx,
            wy,
        }
    }
}

impl<const M: usize> Stencil<M> {
    /// Calls `visit(index, weight)` for each node whose row lies in `rows_lo..rows_hi`.
    #[inline]
    fn for_each(&self, nx: usize, rows_lo: i64, rows_hi: i64, mut visit: impl FnMut(usize, f64)) {
        for (b, &wy) in self.wy.iter().take(self.nrows).enumerate() {
            let j = self.row0 + b as i64;
            if j < rows_lo || j >= rows_hi || wy == 0.0 {
                continue;
            }
            let row_start = j as usize * nx;
            for (a, &wx) in self.wx.iter().take(self.ncols).enumerate() {
                visit(row_start + self.cols[a], wx * wy);
            }
        }
    }
}

/// Calls `visit(index, weight)` for the nodes of one staggered family (node `(i, j)` at
/// `((i + ox)·hx, (j + oy)·hy)`, rows `rows_lo..rows_hi`) that the point `p` touches.
#[inline]
fn for_each_node(
    grid: &Grid,
    kernel: Kernel,
    p: [f64; 2],
    (ox, oy): (f64, f64),
    (rows_lo, rows_hi): (i64, i64),
    visit: impl FnMut(usize, f64),
) {
    match kernel {
        Kernel::Gaussian { sigma } => Stencil::gaussian(grid, sigma, p[0], p[1], ox, oy)
            .for_each(grid.nx, rows_lo, rows_hi, visit),
        k => Stencil::four_point(grid, k, p[0], p[1], ox, oy)
            .for_each(grid.nx, rows_lo, rows_hi, visit),
    }
}

/// First node index and the four weights along one axis for a position `r` in grid units
/// (relative to node 0 of that staggered family).
#[inline]
fn axis_weights(kernel: Kernel, r: f64) -> (i64, [f64; 4]) {
    let base = r.floor();
    let f = r - base;
    (base as i64 - 1, kernel.weights(f))
}

/// Node offsets `(ox, oy)` of the staggered `u` and `v` families, in cells.
const U_NODES: (f64, f64) = (0.0, 0.5);
const V_NODES: (f64, f64) = (0.5, 0.0);

/// Rows of `u` and `v` that hold unknowns (half-open ranges).
fn u_rows(grid: &Grid) -> (i64, i64) {
    (0, grid.ny as i64)
}
fn v_rows(grid: &Grid) -> (i64, i64) {
    (1, grid.ny as i64)
}

/// Adds to `out` the Eulerian force density of point forces `forces` at `points`.
///
/// `forces[k]` is the force on point k (not a density). `out` is not cleared first.
pub fn spread(
    grid: &Grid,
    kernel: Kernel,
    points: &[[f64; 2]],
    forces: &[[f64; 2]],
    out: &mut MacVector,
) {
    assert_eq!(points.len(), forces.len(), "spread: one force per point");
    assert_eq!(
        out.u.len(),
        grid.cells(),
        "spread: u has the wrong length for the grid"
    );
    assert_eq!(
        out.v.len(),
        grid.v_len(),
        "spread: v has the wrong length for the grid"
    );
    let inv_area = 1.0 / (grid.hx * grid.hy);
    let (u_lo, u_hi) = u_rows(grid);
    let (v_lo, v_hi) = v_rows(grid);
    for (p, force) in points.iter().zip(forces) {
        let fu = force[0] * inv_area;
        if fu != 0.0 {
            for_each_node(grid, kernel, *p, U_NODES, (u_lo, u_hi), |idx, w| {
                out.u[idx] += fu * w
            });
        }
        let fv = force[1] * inv_area;
        if fv != 0.0 {
            for_each_node(grid, kernel, *p, V_NODES, (v_lo, v_hi), |idx, w| {
                out.v[idx] += fv * w
            });
        }
    }
}

/// Velocities interpolated from `vel` to `points` (allocates the result).
pub fn interpolate(
    grid: &Grid,
    kernel: Kernel,
    vel: &MacVector,
    points: &[[f64; 2]],
) -> Vec<[f64; 2]> {
    let mut out = vec![[0.0; 2]; points.len()];
    interpolate_into(grid, kernel, vel, points, &mut out);
    out
}

/// Velocities interpolated from `vel` to `points`, written into `out` (overwritten).
pub fn interpolate_into(
    grid: &Grid,
    kernel: Kernel,
    vel: &MacVector,
    points: &[[f64; 2]],
    out: &mut [[f64; 2]],
) {
    assert_eq!(points.len(), out.len(), "interpolate: one output per point");
    assert_eq!(
        vel.u.len(),
        grid.cells(),
        "interpolate: u has the wrong length for the grid"
    );
    assert_eq!(
        vel.v.len(),
        grid.v_len(),
        "interpolate: v has the wrong length for the grid"
    );
    let (u_lo, u_hi) = u_rows(grid);
    let (v_lo, v_hi) = v_rows(grid);
    for (p, o) in points.iter().zip(out.iter_mut()) {
        let mut uk = 0.0;
        for_each_node(grid, kernel, *p, U_NODES, (u_lo, u_hi), |idx, w| {
            uk += vel.u[idx] * w
        });
        let mut vk = 0.0;
        for_each_node(grid, kernel, *p, V_NODES, (v_lo, v_hi), |idx, w| {
            vk += vel.v[idx] * w
        });
        *o = [uk, vk];
    }
}

/// The stencils of one fixed set of points, computed once: for each point and staggered
/// family, the rows it touches (their start index and `y` weight, wall rows left out) and its
/// columns (wrapped index and `x` weight), in the order [`spread`] and [`interpolate_into`]
/// visit them. Kept separable, so the memory is `O(rows + columns)` per point, not their
/// product (a Gaussian of σ = 4h touches 41 × 41 nodes).
///
/// The implicit schemes spread and interpolate at the same `X^{n+½}` in every GMRES iteration
/// and in every column of the preconditioner; recomputing the Gaussian's weights (its `exp`)
/// each time was a quarter of a two-filament case's run time. Transfers through a
/// `PointStencils` form the same products `wx·wy`, multiply and add them in the same order as
/// the plain functions, so their results are bitwise equal.
pub struct PointStencils {
    /// Per point and family (`u` then `v`): its range in `rows` and in `cols`.
    spans: Vec<[(usize, usize); 2]>,
    /// `(j·nx, wy)` of each touched row.
    rows: Vec<Weighted>,
    /// `(i, wx)` of each touched column.
    cols: Vec<Weighted>,
    /// `1/(hx·hy)` and the `u`, `v` lengths of the grid the stencils were made on.
    inv_area: f64,
    field_lens: (usize, usize),
}

/// A row's start index or a column's index, with its one-axis weight.
type Weighted = (usize, f64);

impl<const M: usize> Stencil<M> {
    /// Appends the rows in `rows_lo..rows_hi` with a non-zero weight and every column to
    /// `st` (the nodes [`Stencil::for_each`] visits), and returns their spans.
    fn append_to(
        &self,
        nx: usize,
        (rows_lo, rows_hi): (i64, i64),
        st: &mut PointStencils,
    ) -> (usize, usize) {
        let (r0, c0) = (st.rows.len(), st.cols.len());
        for (b, &wy) in self.wy.iter().take(self.nrows).enumerate() {
            let j = self.row0 + b as i64;
            if j >= rows_lo && j < rows_hi && wy != 0.0 {
                st.rows.push((j as usize * nx, wy));
            }
        }
        let cols = self.cols.iter().zip(&self.wx).take(self.ncols);
        st.cols.extend(cols.map(|(&i, &wx)| (i, wx)));
        (r0, c0)
    }
}

impl PointStencils {
    /// The stencils of `points` on `grid` with `kernel`.
    pub fn new(grid: &Grid, kernel: Kernel, points: &[[f64; 2]]) -> Self {
        let mut st = PointStencils {
            spans: Vec::with_capacity(points.len()),
            rows: Vec::new(),
            cols: Vec::new(),
            inv_area: 1.0 / (grid.hx * grid.hy),
            field_lens: (grid.cells(), grid.v_len()),
        };
        for p in points {
            let mut spans = [(0, 0); 2];
            for (span, (family, rows)) in spans
                .iter_mut()
                .zip([(U_NODES, u_rows(grid)), (V_NODES, v_rows(grid))])
            {
                let (ox, oy) = family;
                *span = match kernel {
                    Kernel::Gaussian { sigma } => {
                        Stencil::gaussian(grid, sigma, p[0], p[1], ox, oy)
                            .append_to(grid.nx, rows, &mut st)
                    }
                    k => Stencil::four_point(grid, k, p[0], p[1], ox, oy)
                        .append_to(grid.nx, rows, &mut st),
                };
            }
            st.spans.push(spans);
        }
        st
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.spans.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.spans.is_empty()
    }

    /// The rows and columns of point `k`'s family `f` (0: `u`, 1: `v`).
    fn nodes(&self, k: usize, f: usize) -> (&[Weighted], &[Weighted]) {
        let (r0, c0) = self.spans[k][f];
        // the next family's (or point's) start ends this one
        let (r1, c1) = match (f, self.spans.get(k + 1)) {
            (0, _) => self.spans[k][1],
            (_, Some(next)) => next[0],
            (_, None) => (self.rows.len(), self.cols.len()),
        };
        (&self.rows[r0..r1], &self.cols[c0..c1])
    }

    /// Panics unless `field` is a MAC vector of the stencils' grid.
    fn check_field(&self, field: &MacVector, what: &str) {
        assert_eq!(
            (field.u.len(), field.v.len()),
            self.field_lens,
            "{what}: the field is not on the stencils' grid"
        );
    }

    /// [`spread`] at these points: adds the force density of `forces` to `out`.
    pub fn spread(&self, forces: &[[f64; 2]], out: &mut MacVector) {
        assert_eq!(forces.len(), self.len(), "spread: one force per point");
        self.check_field(out, "spread");
        for (k, force) in forces.iter().enumerate() {
            for (f, field) in [&mut out.u, &mut out.v].into_iter().enumerate() {
                let fk = force[f] * self.inv_area;
                if fk == 0.0 {
                    continue;
                }
                let (rows, cols) = self.nodes(k, f);
                for &(row_start, wy) in rows {
                    for &(i, wx) in cols {
                        field[row_start + i] += fk * (wx * wy);
                    }
                }
            }
        }
    }

    /// [`interpolate_into`] at these points: the velocities of `vel`, written into `out`.
    pub fn interpolate_into(&self, vel: &MacVector, out: &mut [[f64; 2]]) {
        assert_eq!(out.len(), self.len(), "interpolate: one output per point");
        self.check_field(vel, "interpolate");
        for (k, o) in out.iter_mut().enumerate() {
            for (f, field) in [&vel.u, &vel.v].into_iter().enumerate() {
                let (rows, cols) = self.nodes(k, f);
                let mut sum = 0.0;
                for &(row_start, wy) in rows {
                    for &(i, wx) in cols {
                        sum += field[row_start + i] * (wx * wy);
                    }
                }
                o[f] = sum;
            }
        }
    }
}

#[cfg(test)]
mod tests;
