//! The numeric factorization and the solve. The factorization is always
//! supernodal: faer's automatic choice picks the scalar simplicial kernel for
//! small systems (the 120 free nodes of the Fig. 9 comparison disk), where the
//! supernodal one (dense 3×3-node blocks) is 1.6× faster per iteration. It runs
//! sequentially: the systems are small enough that thread hand-offs cost more
//! than they gain.
//!
//! Large systems are solved in mixed precision: the Cholesky factorization in
//! single precision (half the memory traffic, twice the SIMD lanes), then
//! conjugate gradients on the double-precision matrix with that factor as the
//! preconditioner, to a relative residual of 10⁻⁴ (Higham 2002, "Accuracy
//! and Stability of Numerical Algorithms", §12.1: refinement with a
//! lower-precision factor). Where single precision does not carry the matrix
//! (a pivot that is not positive in it, refinement that stalls) the step is
//! factored again in double precision. The single-precision work runs with
//! subnormals flushed to zero ([`with_subnormals_flushed`]): the
//! exponentially decaying factor of a strongly diagonally dominant matrix
//! (small time steps' mass term) would otherwise reach f32's subnormal range
//! and be slower than double precision.

use super::{Factored, SparseSystem};
use crate::shell::linalg::conjugate_gradients::preconditioned_conjugate_gradients;
use crate::shell::linalg::subnormal_flush::with_subnormals_flushed;
use crate::shell::ShellError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::LltError;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::traits::ComplexField;
use faer::{Conj, MatMut, Par, Side};

/// Systems whose factor has fewer entries are factored in double precision
/// only: there the factorization is a small part of an iteration, and the
/// refinement's extra triangular solves would cost what it saves.
pub(super) const MIXED_PRECISION_MIN_FACTOR_ENTRIES: usize = 200_000;

/// Relative residual the refinement of a single-precision solve must reach:
/// an inexact Newton step with a forcing term this small converges as the
/// exact one until the residual is 10⁻⁴ of where the step started, and no
/// Newton step here reduces it that far (Dembo, Eisenstat & Steihaug 1982);
/// tighter tolerances cost conjugate-gradient iterations without saving Newton ones.
pub(super) const REFINEMENT_TOLERANCE: f64 = 1e-4;

/// Conjugate-gradient iterations allowed before a solve falls back to double
/// precision.
const REFINEMENT_MAX_ITERATIONS: usize = 40;

/// Buffers of the single-precision factorization.
pub(super) struct SinglePrecision {
    shifted: Vec<f32>,
    pub(super) factor: Vec<f32>,
    pub(super) workspace: MemBuffer,
}

impl SinglePrecision {
    pub(super) fn new(symbolic: &SymbolicCholesky<usize>, stored: usize) -> Result<Self, ShellError> {
        Ok(Self {
            shifted: vec![0.0; stored],
            factor: vec![0.0; symbolic.len_val()],
            workspace: cholesky_workspace::<f32>(symbolic)?,
        })
    }
}

/// Workspace for faer's numeric factorization and one-column solves in `T`.
pub(super) fn cholesky_workspace<T: ComplexField>(symbolic: &SymbolicCholesky<usize>) -> Result<MemBuffer, ShellError> {
    let scratch = symbolic
        .factorize_numeric_llt_scratch::<T>(Par::Seq, Default::default())
        .or(symbolic.solve_in_place_scratch::<T>(1, Par::Seq));
    MemBuffer::try_new(scratch).map_err(|_| ShellError::Numerical("out of memory for the Cholesky workspace".into()))
}

/// faer's sequential numeric Cholesky factorization of the lower triangle
/// `values` on `structure` into `factor`.
fn factorize<'f, T: ComplexField>(
    symbolic: &'f SymbolicCholesky<usize>,
    factor: &'f mut [T],
    structure: SymbolicSparseColMatRef<'_, usize>,
    values: &[T],
    workspace: &mut MemBuffer,
) -> Result<LltRef<'f, usize, T>, LltError> {
    symbolic.factorize_numeric_llt(
        factor,
        SparseColMatRef::new(structure, values),
        Side::Lower,
        Default::default(),
        Par::Seq,
        MemStack::new(workspace),
        Default::default(),
    )
}

/// Replaces `column` by the solution of `L Lᵀ y = column`.
fn solve_in_place<T: ComplexField>(factor: &LltRef<'_, usize, T>, column: &mut [T], workspace: &mut MemBuffer) {
    let rows = column.len();
    factor.solve_in_place_with_conj(
        Conj::No,
        MatMut::from_column_major_slice_mut(column, rows, 1),
        Par::Seq,
        MemStack::new(workspace),
    );
}

/// The symbolic Cholesky factorization of the lower-triangular `structure`,
/// in the order it is stored and always supernodal.
pub(super) fn symbolic_factorization(
    structure: &SymbolicSparseColMat<usize>,
) -> Result<SymbolicCholesky<usize>, ShellError> {
    // Without a permutation faer analyses the upper triangle as given.
    let upper = transposed(structure);
    factorize_symbolic_cholesky(
        upper.as_ref(),
        Side::Upper,
        SymmetricOrdering::Identity,
        CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        },
    )
    .map_err(|e| ShellError::Numerical(format!("symbolic Cholesky failed: {e:?}")))
}

/// The transpose of a square pattern (the upper triangle of a lower one), rows ascending.
fn transposed(pattern: &SymbolicSparseColMat<usize>) -> SymbolicSparseColMat<usize> {
    let n = pattern.ncols();
    let mut col_ptr = vec![0; n + 1];
    for &row in pattern.row_idx() {
        col_ptr[row + 1] += 1;
    }
    for j in 0..n {
        col_ptr[j + 1] += col_ptr[j];
    }
    let mut next = col_ptr.clone();
    let mut row_idx = vec![0; pattern.row_idx().len()];
    for column in 0..n {
        for row in pattern.row_idx_of_col(column) {
            row_idx[next[row]] = column;
            next[row] += 1;
        }
    }
    SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx)
}

impl SparseSystem {
    /// Stored entries of the Cholesky factor (its fill, a measure of the cost
    /// of one factorization).
    pub fn factor_nonzeros(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Whether solves start in single precision (large systems).
    pub fn uses_mixed_precision(&self) -> bool {
        self.single.is_some()
    }

    /// Solves in double precision only from now on (a baseline for benchmarks).
    pub fn disable_mixed_precision(&mut self) {
        self.single = None;
    }

    /// Solves `(A + shift·I) y = rhs` by sparse Cholesky (in mixed precision
    /// for large systems: the relative residual is then at most 10⁻⁴);
    /// `None` if a pivot is not positive in double precision.
    pub fn solve(&mut self, rhs: &[f64], shift: f64) -> Result<Option<Vec<f64>>, ShellError> {
        if rhs.len() != self.size {
            return Err(ShellError::Input(format!(
                "right-hand side of length {} for {} unknowns",
                rhs.len(),
                self.size
            )));
        }
        self.fill_shifted(shift);
        self.last_factor = Factored::Neither;
        if let Some(solution) = self.solve_mixed(rhs) {
            return Ok(Some(solution));
        }
        let factored =
            factorize(&self.symbolic, &mut self.factor, self.structure.as_ref(), &self.shifted, &mut self.workspace);
        let factor = match factored {
            Ok(f) => f,
            Err(LltError::NonPositivePivot { .. }) => return Ok(None),
        };
        self.last_factor = Factored::Double;
        let mut solution = rhs.to_vec();
        solve_in_place(&factor, &mut solution, &mut self.workspace);
        Ok(Some(solution))
    }

    /// Sets `shifted` to the stored matrix plus `shift·I`.
    pub(super) fn fill_shifted(&mut self, shift: f64) {
        self.shifted.copy_from_slice(&self.values);
        for &i in &self.diagonal {
            self.shifted[i] += shift;
        }
    }

    /// The mixed-precision solve of `shifted · y = rhs`, if the system uses it
    /// and single precision carries the matrix (`None` otherwise: solve in double).
    fn solve_mixed(&mut self, rhs: &[f64]) -> Option<Vec<f64>> {
        let single = self.single.as_mut()?;
        for (low, &high) in single.shifted.iter_mut().zip(&self.shifted) {
            *low = high as f32;
        }
        let structure = self.structure.as_ref();
        let factored = with_subnormals_flushed(|| {
            factorize(&self.symbolic, &mut single.factor, structure, &single.shifted, &mut single.workspace).is_ok()
        });
        if !factored {
            return None;
        }
        let factor = LltRef::new(&self.symbolic, &single.factor);
        let mut rounded = vec![0.0_f32; self.size];
        let precondition = |r: &mut [f64]| {
            for (low, &high) in rounded.iter_mut().zip(r.iter()) {
                *low = high as f32;
            }
            with_subnormals_flushed(|| solve_in_place(&factor, &mut rounded, &mut single.workspace));
            for (high, &low) in r.iter_mut().zip(&rounded) {
                *high = f64::from(low);
            }
        };
        let shifted = &self.shifted;
        let multiply = |x: &[f64], out: &mut [f64]| lower_symmetric_product(structure, shifted, x, out);
        let refined = preconditioned_conjugate_gradients(
            multiply,
            precondition,
            rhs,
            REFINEMENT_TOLERANCE,
            REFINEMENT_MAX_ITERATIONS,
        )
        .ok()
        .map(|(solution, _)| solution);
        if refined.is_some() {
            self.last_factor = Factored::Single;
        }
        refined
    }
}

/// `out = A x` for the symmetric matrix whose lower triangle `pattern` and
/// `values` store (CSC).
pub(super) fn lower_symmetric_product(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    values: &[f64],
    x: &[f64],
    out: &mut [f64],
) {
    out.iter_mut().for_each(|v| *v = 0.0);
    let (col_ptr, row_idx) = (pattern.col_ptr(), pattern.row_idx());
    for (column, &xc) in x.iter().enumerate() {
        let mut transposed_sum = 0.0;
        for entry in col_ptr[column]..col_ptr[column + 1] {
            let (row, value) = (row_idx[entry], values[entry]);
            out[row] += value * xc;
            if row != column {
                transposed_sum += value * x[row];
            }
        }
        out[column] += transposed_sum;
    }
}
