//! The factor's two triangular solves apart, `L⁻¹ B` for sparse columns B and
//! `L⁻ᵀ y`, with whichever factorization the last solve used: the limit
//! correction's `Y = L⁻¹ Jᵀ` and its correction of the step come from the kept
//! factor, without another factorization.

use super::{Factored, SparseSystem};
use crate::shell::linalg::subnormal_flush::with_subnormals_flushed;
use faer::dyn_stack::MemStack;
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};
use faer::traits::ComplexField;
use faer::{Accum, Conj, MatMut, Par};
use nalgebra::DMatrix;

impl SparseSystem {
    /// `Y = L⁻¹ B` with `L Lᵀ` the factorization of the last successful
    /// [`Self::solve`] (the single-precision one if that solve used it: then
    /// `L Lᵀ` approximates the matrix) and B the sparse columns `(coordinate,
    /// value)`. Supernodes that a column's nonzeros do not reach are skipped,
    /// so a column touches only its path up the elimination tree. `None` if no
    /// factor is current.
    pub fn forward_solve_sparse(&self, columns: &[Vec<(usize, f64)>]) -> Option<DMatrix<f64>> {
        let (n, k) = (self.size, columns.len());
        let mut block = vec![0.0; n * k];
        for (j, column) in columns.iter().enumerate() {
            for &(i, v) in column {
                block[j * n + i] += v;
            }
        }
        match self.last_factor {
            Factored::Neither => return None,
            Factored::Single => {
                let factor = supernodal(&self.symbolic, &self.single.as_ref()?.factor)?;
                let mut low: Vec<f32> = block.iter().map(|&v| v as f32).collect();
                with_subnormals_flushed(|| forward_skipping_zeros(factor, &mut low, n, k));
                block.iter_mut().zip(&low).for_each(|(high, &l)| *high = f64::from(l));
            }
            Factored::Double => forward_skipping_zeros(supernodal(&self.symbolic, &self.factor)?, &mut block, n, k),
        }
        Some(DMatrix::from_vec(n, k, block))
    }

    /// `L⁻ᵀ y` with the factor of [`Self::forward_solve_sparse`].
    pub fn backward_solve(&mut self, y: &[f64]) -> Option<Vec<f64>> {
        let n = self.size;
        match self.last_factor {
            Factored::Neither => None,
            Factored::Single => {
                let single = self.single.as_mut()?;
                let factor = supernodal(&self.symbolic, &single.factor)?;
                let mut low: Vec<f32> = y.iter().map(|&v| v as f32).collect();
                let column = MatMut::from_column_major_slice_mut(&mut low, n, 1);
                let stack = MemStack::new(&mut single.workspace);
                with_subnormals_flushed(|| factor.l_transpose_solve_with_conj(Conj::No, column, Par::Seq, stack));
                Some(low.iter().map(|&v| f64::from(v)).collect())
            }
            Factored::Double => {
                let factor = supernodal(&self.symbolic, &self.factor)?;
                let mut high = y.to_vec();
                let column = MatMut::from_column_major_slice_mut(&mut high, n, 1);
                factor.l_transpose_solve_with_conj(Conj::No, column, Par::Seq, MemStack::new(&mut self.workspace));
                Some(high)
            }
        }
    }
}

/// The supernodal view of the factor values `values` of `symbolic`.
fn supernodal<'a, T>(symbolic: &'a SymbolicCholesky<usize>, values: &'a [T]) -> Option<SupernodalLltRef<'a, usize, T>> {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(supernodal) => Some(SupernodalLltRef::new(supernodal, values)),
        SymbolicCholeskyRaw::Simplicial(_) => None,
    }
}

/// `x ← L⁻¹ x` for the `k` columns of `x` (column-major, `n` rows), skipping
/// every supernode whose rows of `x` are all zero (it would add nothing).
fn forward_skipping_zeros<T: ComplexField + Copy + PartialEq + std::ops::SubAssign>(
    factor: SupernodalLltRef<'_, usize, T>,
    x: &mut [T],
    n: usize,
    k: usize,
) {
    let zero = T::zero_impl();
    let mut update: Vec<T> = Vec::new();
    for s in 0..factor.symbolic().n_supernodes() {
        let supernode = factor.supernode(s);
        let (start, pattern, values) = (supernode.start(), supernode.pattern(), supernode.val());
        let size = values.ncols();
        if (0..k).all(|j| x[j * n + start..j * n + start + size].iter().all(|v| *v == zero)) {
            continue;
        }
        let (top, bottom) = values.split_at_row(size);
        let mut all = MatMut::from_column_major_slice_mut(x, n, k);
        solve_lower_triangular_in_place(top, all.rb_mut().subrows_mut(start, size), Par::Seq);
        update.clear();
        update.resize(pattern.len() * k, zero);
        let mut product = MatMut::from_column_major_slice_mut(&mut update, pattern.len(), k);
        matmul(product.rb_mut(), Accum::Replace, bottom, all.rb().subrows(start, size), T::one_impl(), Par::Seq);
        for j in 0..k {
            for (row, &i) in pattern.iter().enumerate() {
                x[j * n + i] -= update[j * pattern.len() + row];
            }
        }
    }
}
