//! The implicit schemes' preconditioner: nalgebra's LU factors of a dense matrix, applied by
//! contiguous column sweeps.
//!
//! nalgebra's `LU::solve` runs each column update through a strided `axpy` that also
//! multiplies by a unit `c` and `beta` (three products per entry, not vectorised). On the
//! two-filament campaign's 600 × 600 factors that was a fifth of a case's time. These sweeps
//! form the same product and the same sum per entry, entries in the same order: nalgebra's
//! `((−b_i)·l_ri)·1 + 1·y_r` is `y_r + (−b_i)·l_ri` here (the products by one are exact and
//! IEEE addition commutes), so the solution is bitwise nalgebra's for finite data.

use nalgebra::{DMatrix, DVectorViewMut, Dyn, PermutationSequence};

/// `P A = L U` with unit-diagonal `L`, stored as nalgebra stores it: one column-major
/// matrix holding `L` below the diagonal and `U` on and above it.
pub struct DenseLu {
    n: usize,
    packed: Vec<f64>,
    perm: PermutationSequence<Dyn>,
    /// `U` has a zero on its diagonal: nalgebra's solve fails, and the preconditioner is then
    /// the identity.
    singular: bool,
}

impl DenseLu {
    /// The LU factors of the square matrix `a` (partial pivoting, nalgebra's `lu`).
    pub fn new(a: DMatrix<f64>) -> Self {
        let n = a.nrows();
        assert_eq!(n, a.ncols(), "DenseLu: the matrix must be square");
        let (perm, l, u) = a.lu().unpack();
        let mut packed = u;
        for c in 0..n {
            for r in c + 1..n {
                packed[(r, c)] = l[(r, c)];
            }
        }
        let singular = (0..n).any(|i| packed[(i, i)] == 0.0);
        DenseLu {
            n,
            packed: packed.as_slice().to_vec(),
            perm,
            singular,
        }
    }

    /// `A⁻¹ v` into `out`, or `v` itself when `A` is singular.
    pub fn solve_into(&self, v: &[f64], out: &mut [f64]) {
        let n = self.n;
        assert!(v.len() == n && out.len() == n, "DenseLu: vector length");
        if self.singular {
            out.copy_from_slice(v);
            return;
        }
        out.copy_from_slice(v);
        self.perm
            .permute_rows(&mut DVectorViewMut::from_slice(out, n));
        let b = out;
        // L y = P v, column by column (nalgebra divides by the unit diagonal: exact)
        for i in 0..n.saturating_sub(1) {
            let coeff = b[i];
            let col = &self.packed[i * n + i + 1..(i + 1) * n];
            for (y, l) in b[i + 1..].iter_mut().zip(col) {
                *y += -coeff * l;
            }
        }
        // U x = y, from the last column up
        for i in (0..n).rev() {
            let coeff = b[i] / self.packed[i * n + i];
            b[i] = coeff;
            let col = &self.packed[i * n..i * n + i];
            for (y, u) in b[..i].iter_mut().zip(col) {
                *y += -coeff * u;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use nalgebra::DVector;

    /// Bitwise nalgebra's `LU::solve` on random systems that pivot, of the sizes the
    /// two-filament cases use, and the identity where nalgebra's solve fails.
    #[test]
    fn solves_bitwise_like_nalgebra() {
        let mut rng = SplitMix64::new(11);
        for n in [1, 2, 7, 60, 301] {
            // a small diagonal, so partial pivoting swaps rows
            let a = DMatrix::from_fn(n, n, |r, c| rng.normal() + if r == c { 0.1 } else { 0.0 });
            let lu = DenseLu::new(a.clone());
            let reference = a.lu();
            for _ in 0..3 {
                let v: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
                let mut out = vec![0.0; n];
                lu.solve_into(&v, &mut out);
                let want = reference.solve(&DVector::from_column_slice(&v)).unwrap();
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&out), bits(want.as_slice()), "n = {n}");
            }
        }
        let mut a = DMatrix::from_fn(4, 4, |r, c| (r + c) as f64);
        a.row_mut(3).fill(0.0);
        assert!(
            a.clone()
                .lu()
                .solve(&DVector::from_element(4, 1.0))
                .is_none()
        );
        let mut out = vec![0.0; 4];
        DenseLu::new(a).solve_into(&[1.0, 2.0, 3.0, 4.0], &mut out);
        assert_eq!(out, [1.0, 2.0, 3.0, 4.0]);
    }
}
