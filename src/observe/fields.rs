//! Derived flow fields of a MAC velocity field: vorticity, stream function and cell-centre
//! velocity, for pictures (PNG, VTK) of one instant.
//!
//! Both derived fields live naturally at the **cell corners** (nodes) `(i·hx, j·hy)`,
//! `i = 0 … nx`, `j = 0 … ny`; node arrays have `(nx + 1)·(ny + 1)` entries, index
//! `j·(nx + 1) + i`, and column `i = nx` repeats column 0 (x is periodic), so that the
//! node arrays cover the closed domain `[0, lx] × [0, ly]`.
//!
//! * **Vorticity** ω = ∂v/∂x − ∂u/∂y at the corners, with the compact MAC differences
//!   `(v[i] − v[i−1])/hx − (u[j] − u[j−1])/hy`. On the walls (j = 0, ny) v = 0 along the
//!   wall, and ∂u/∂y is the one-sided derivative of the quadratic through the wall
//!   velocity and the first two u values, `(9u₀ − 8U − u₁)/(3hy)` at the bottom — the
//!   same quadratic closure the solver uses for its ghost values. So ω is exact for
//!   Couette and Poiseuille profiles, walls included. The cell-centre value is the mean
//!   of the cell's four corners (exact for ω linear in x and y).
//! * **Stream function** ψ with u = ∂ψ/∂y, v = −∂ψ/∂x, by integrating u up each node
//!   column from ψ = 0 on the bottom wall: `ψ[i, j+1] = ψ[i, j] + hy·u[i, j]` (the u face
//!   `(i, j)` is the segment between nodes `(i, j)` and `(i, j+1)`). This is the midpoint
//!   rule, the discrete flux the solver conserves (see [`super::flow`]). For a discretely
//!   divergence-free field the discrete relations `u = δ_y ψ` and `v = −δ_x ψ` then hold
//!   exactly (to round-off) at every face, both walls are streamlines, and ψ on the top
//!   wall is the flow rate Q, the same in every column; because x is periodic no other
//!   constant is needed. For Poiseuille flow the midpoint rule gives the exact cubic plus
//!   `(g/ν)·hy²·y/24` (second-order accurate); for Couette flow it is exact.

use crate::grid::{Grid, MacVector};

/// Index of node `(i, j)` in a node array of a grid with `nx` cells across.
pub fn node_index(nx: usize, i: usize, j: usize) -> usize {
    j * (nx + 1) + i
}

/// Vorticity ω = ∂v/∂x − ∂u/∂y at the `(nx+1)·(ny+1)` cell corners (see the module
/// notes); `u_bottom` / `u_top` are the x-velocities of the walls.
pub fn vorticity_nodes(grid: &Grid, vel: &MacVector, u_bottom: f64, u_top: f64) -> Vec<f64> {
    let (nx, ny) = (grid.nx, grid.ny);
    let (rx, ry) = (1.0 / grid.hx, 1.0 / grid.hy);
    let u = |i: usize, j: usize| vel.u[j * nx + i % nx];
    let v = |i: usize, j: usize| vel.v[j * nx + i % nx];
    let mut w = vec![0.0; (nx + 1) * (ny + 1)];
    for j in 0..=ny {
        for i in 0..nx {
            let im = (i + nx - 1) % nx;
            let dvdx = if j == 0 || j == ny {
                0.0
            } else {
                rx * (v(i, j) - v(im, j))
            };
            let dudy = if j == 0 {
                ry * (9.0 * u(i, 0) - 8.0 * u_bottom - u(i, 1)) / 3.0
            } else if j == ny {
                ry * (8.0 * u_top - 9.0 * u(i, ny - 1) + u(i, ny - 2)) / 3.0
            } else {
                ry * (u(i, j) - u(i, j - 1))
            };
            w[node_index(nx, i, j)] = dvdx - dudy;
        }
        w[node_index(nx, nx, j)] = w[node_index(nx, 0, j)];
    }
    w
}

/// Stream function ψ at the `(nx+1)·(ny+1)` cell corners, ψ = 0 on the bottom wall,
/// integrated up each column with the midpoint rule (see the module notes).
pub fn stream_function_nodes(grid: &Grid, u: &[f64]) -> Vec<f64> {
    let (nx, ny) = (grid.nx, grid.ny);
    let mut psi = vec![0.0; (nx + 1) * (ny + 1)];
    for i in 0..=nx {
        let mut acc = 0.0;
        for j in 0..ny {
            acc += grid.hy * u[j * nx + i % nx];
            psi[node_index(nx, i, j + 1)] = acc;
        }
    }
    psi
}

/// Cell-centre values of a node field: the mean of each cell's four corners.
pub fn nodes_to_cells(nx: usize, ny: usize, nodes: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let n = |a: usize, b: usize| nodes[node_index(nx, a, b)];
            out.push(0.25 * (n(i, j) + n(i + 1, j) + n(i, j + 1) + n(i + 1, j + 1)));
        }
    }
    out
}

/// Velocity at the cell centres: the mean of the two u faces (periodic in x) and of the
/// two v faces of each cell.
pub fn cell_velocity(grid: &Grid, vel: &MacVector) -> (Vec<f64>, Vec<f64>) {
    let (nx, ny) = (grid.nx, grid.ny);
    let mut uc = Vec::with_capacity(nx * ny);
    let mut vc = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            uc.push(0.5 * (vel.u[j * nx + i] + vel.u[j * nx + (i + 1) % nx]));
            vc.push(0.5 * (vel.v[j * nx + i] + vel.v[(j + 1) * nx + i]));
        }
    }
    (uc, vc)
}

/// Every field of one instant, ready for a picture: node fields (ω, ψ) and cell-centre
/// fields (u, v, p, ω, ψ), arrays indexed as described in the module notes.
#[derive(Clone, Debug, PartialEq)]
pub struct FlowFields {
    pub grid: Grid,
    pub time: f64,
    pub vorticity_nodes: Vec<f64>,
    pub psi_nodes: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub pressure: Vec<f64>,
    pub vorticity: Vec<f64>,
    pub psi: Vec<f64>,
}

impl FlowFields {
    /// Derive the fields from a velocity (and cell-centre pressure) at time `time`.
    pub fn new(
        grid: &Grid,
        vel: &MacVector,
        pressure: &[f64],
        (u_bottom, u_top): (f64, f64),
        time: f64,
    ) -> FlowFields {
        let vorticity_nodes = vorticity_nodes(grid, vel, u_bottom, u_top);
        let psi_nodes = stream_function_nodes(grid, &vel.u);
        let (u, v) = cell_velocity(grid, vel);
        FlowFields {
            grid: *grid,
            time,
            vorticity: nodes_to_cells(grid.nx, grid.ny, &vorticity_nodes),
            psi: nodes_to_cells(grid.nx, grid.ny, &psi_nodes),
            vorticity_nodes,
            psi_nodes,
            u,
            v,
            pressure: pressure.to_vec(),
        }
    }

    /// The fields of a running simulation now.
    pub fn of_simulation(sim: &crate::sim::Simulation) -> FlowFields {
        let flow = &sim.fluid.flow;
        FlowFields::new(
            &sim.grid,
            &sim.fluid_state.vel,
            &sim.fluid_state.p,
            (flow.wall_bottom, flow.wall_top),
            sim.time(),
        )
    }

    /// Node x coordinates `i·hx`, `i = 0 … nx`.
    pub fn node_x(&self) -> Vec<f64> {
        (0..=self.grid.nx)
            .map(|i| i as f64 * self.grid.hx)
            .collect()
    }

    /// Node y coordinates `j·hy`, `j = 0 … ny`.
    pub fn node_y(&self) -> Vec<f64> {
        (0..=self.grid.ny)
            .map(|j| j as f64 * self.grid.hy)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::exact::{couette, poiseuille};
    use std::f64::consts::PI;

    fn grid() -> Grid {
        Grid::new(16, 12, 2.0, 1.0).unwrap()
    }

    /// A MAC field whose u faces hold `f(y)` at the face centres, v = 0.
    fn shear_field(g: &Grid, f: impl Fn(f64) -> f64) -> MacVector {
        let mut vel = MacVector::zeros(g);
        for j in 0..g.ny {
            for i in 0..g.nx {
                vel.u[j * g.nx + i] = f(g.u_pos(i, j).1);
            }
        }
        vel
    }

    fn max_err(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .fold(0.0, |m, (x, y)| f64::max(m, (x - y).abs()))
    }

    #[test]
    fn couette_vorticity_and_stream_function_are_exact() {
        let g = grid();
        let (ub, ut) = (-0.7, 1.3);
        let vel = shear_field(&g, |y| couette(y, g.ly, ub, ut));
        let w = vorticity_nodes(&g, &vel, ub, ut);
        let exact_w = -(ut - ub) / g.ly;
        assert!(w.iter().all(|x| (x - exact_w).abs() < 1e-12), "{w:?}");
        let f = FlowFields::new(&g, &vel, &vec![0.0; g.cells()], (ub, ut), 0.0);
        assert!(f.vorticity.iter().all(|x| (x - exact_w).abs() < 1e-12));
        // ψ = ub·y + (ut − ub)·y²/(2 ly): the midpoint rule is exact for linear u.
        let psi = stream_function_nodes(&g, &vel.u);
        for j in 0..=g.ny {
            let y = j as f64 * g.hy;
            let exact = ub * y + (ut - ub) * y * y / (2.0 * g.ly);
            for i in 0..=g.nx {
                let got = psi[node_index(g.nx, i, j)];
                assert!(
                    (got - exact).abs() < 1e-14,
                    "ψ({i},{j}) = {got}, exact {exact}"
                );
            }
        }
    }

    #[test]
    fn poiseuille_vorticity_exact_and_stream_function_is_the_cubic_plus_midpoint_term() {
        let g = grid();
        let (gp, nu) = (12.0, 1.0);
        let vel = shear_field(&g, |y| poiseuille(y, g.ly, gp, nu));
        let w = vorticity_nodes(&g, &vel, 0.0, 0.0);
        for j in 0..=g.ny {
            let y = j as f64 * g.hy;
            // ω = −du/dy = −g (h − 2y) / (2ν)
            let exact = -gp * (g.ly - 2.0 * y) / (2.0 * nu);
            for i in 0..=g.nx {
                let got = w[node_index(g.nx, i, j)];
                assert!(
                    (got - exact).abs() < 1e-11,
                    "ω({i},{j}) = {got}, exact {exact}"
                );
            }
        }
        let psi = stream_function_nodes(&g, &vel.u);
        for j in 0..=g.ny {
            let y = j as f64 * g.hy;
            let cubic = gp / (2.0 * nu) * (g.ly * y * y / 2.0 - y * y * y / 3.0);
            let midpoint_term = gp / nu * g.hy * g.hy * y / 24.0;
            let got = psi[node_index(g.nx, 3, j)];
            assert!(
                (got - (cubic + midpoint_term)).abs() < 1e-14,
                "ψ at y = {y}: {got} vs {}",
                cubic + midpoint_term
            );
        }
        // The top wall value is the flow rate, the same in every column (Q = g h³/(12ν)
        // plus the midpoint term).
        let q = gp * g.ly.powi(3) / (12.0 * nu) + gp / nu * g.hy * g.hy * g.ly / 24.0;
        for i in 0..=g.nx {
            assert!((psi[node_index(g.nx, i, g.ny)] - q).abs() < 1e-14);
        }
    }

    /// A discretely divergence-free field built from a node stream function Ψ (zero on
    /// the bottom wall): u = δ_y Ψ, v = −δ_x Ψ. Integration recovers Ψ and the vorticity
    /// is −Δ_h Ψ at every interior node, both to round-off.
    #[test]
    fn stream_function_and_vorticity_of_a_divergence_free_field() {
        let g = grid();
        let (nx, ny) = (g.nx, g.ny);
        let big_psi = |i: usize, j: usize| {
            let (x, y) = (i as f64 * g.hx, j as f64 * g.hy);
            (2.0 * PI * x / g.lx).sin() * (PI * y / g.ly).sin().powi(2) + 0.3 * y
        };
        let mut vel = MacVector::zeros(&g);
        for j in 0..ny {
            for i in 0..nx {
                vel.u[j * nx + i] = (big_psi(i, j + 1) - big_psi(i, j)) / g.hy;
            }
        }
        for j in 1..ny {
            for i in 0..nx {
                vel.v[j * nx + i] = -(big_psi(i + 1, j) - big_psi(i, j)) / g.hx;
            }
        }
        assert!(crate::fluid::operators::max_divergence(&g, &vel) < 1e-12);
        let psi = stream_function_nodes(&g, &vel.u);
        let exact: Vec<f64> = (0..=ny)
            .flat_map(|j| (0..=nx).map(move |i| (i, j)))
            .map(|(i, j)| big_psi(i, j))
            .collect();
        assert!(max_err(&psi, &exact) < 1e-13, "{}", max_err(&psi, &exact));
        let w = vorticity_nodes(&g, &vel, 0.0, 0.0);
        for j in 1..ny {
            for i in 0..nx {
                let im = if i == 0 { nx - 1 } else { i - 1 };
                let lap = (big_psi(i + 1, j) - 2.0 * big_psi(i, j) + big_psi(im, j))
                    / (g.hx * g.hx)
                    + (big_psi(i, j + 1) - 2.0 * big_psi(i, j) + big_psi(i, j - 1)) / (g.hy * g.hy);
                let got = w[node_index(nx, i, j)];
                assert!(
                    (got + lap).abs() < 1e-10,
                    "ω({i},{j}) = {got}, −Δψ = {}",
                    -lap
                );
            }
        }
    }

    #[test]
    fn cell_velocity_and_node_averages() {
        let g = grid();
        let mut vel = MacVector::zeros(&g);
        for j in 0..g.ny {
            for i in 0..g.nx {
                vel.u[j * g.nx + i] = i as f64;
            }
        }
        for j in 0..=g.ny {
            for i in 0..g.nx {
                vel.v[j * g.nx + i] = j as f64;
            }
        }
        let (uc, vc) = cell_velocity(&g, &vel);
        assert_eq!(uc[0], 0.5);
        assert_eq!(uc[g.nx - 1], 0.5 * (g.nx - 1) as f64); // wraps to face 0
        assert_eq!(vc[2 * g.nx + 5], 2.5);
        let nodes: Vec<f64> = (0..(g.nx + 1) * (g.ny + 1)).map(|k| k as f64).collect();
        let cells = nodes_to_cells(g.nx, g.ny, &nodes);
        // mean of k, k+1, k+nx+1, k+nx+2 for the corner k = j(nx+1)+i
        let k = node_index(g.nx, 4, 3) as f64;
        assert_eq!(cells[3 * g.nx + 4], k + 0.5 * (g.nx as f64 + 2.0));
    }
}
