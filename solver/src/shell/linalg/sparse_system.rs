//! The Newton system over the free node coordinates: a fixed lower-triangular
//! CSC pattern, its symbolic Cholesky factorization computed once (faer, with a
//! fill-reducing nested-dissection ordering of the rest mesh, [`crate::shell::linalg::ordering`])
//! and numeric factorizations into buffers that are
//! allocated once and reused for every iteration (and every continuation stage).
//!
//! The free nodes are numbered in elimination order, so faer factors the
//! pattern as it is stored (a custom ordering would have it permute the matrix
//! at every factorization, 3 % of a 10,000-node solve). Assembly is
//! block-wise: the lower part of column `3c + k` (the c-th eliminated node)
//! holds, after the diagonal block's `3 − k` rows, three consecutive rows for
//! each coupled node eliminated later, so a 3×3 block lands at offsets found
//! by one binary search over the node's neighbours, and the next assembly
//! reads them back from an [`AssemblyPlan`]. The factorization runs
//! sequentially: the systems are small enough that thread hand-offs cost more
//! than they gain.
//! It is always supernodal: faer's automatic choice picks the scalar
//! simplicial kernel for small systems (the 120 free nodes of the Fig. 9
//! comparison disk), where the supernodal one (dense 3×3-node blocks) measured
//! 1.6× faster per iteration.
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

use crate::shell::linalg::assembly_plan::AssemblyPlan;
use crate::shell::linalg::conjugate_gradients::preconditioned_conjugate_gradients;
use crate::shell::linalg::hessian_sink::HessianSink;
use crate::shell::linalg::ordering::nested_dissection;
use crate::shell::linalg::subnormal_flush::with_subnormals_flushed;
use crate::shell::ShellError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::LltError;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::traits::ComplexField;
use faer::{Accum, Conj, MatMut, Par, Side};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Systems whose factor has fewer entries are factored in double precision
/// only: there the factorization is a small part of an iteration, and the
/// refinement's extra triangular solves would cost what it saves.
const MIXED_PRECISION_MIN_FACTOR_ENTRIES: usize = 200_000;

/// Relative residual the refinement of a single-precision solve must reach:
/// an inexact Newton step with a forcing term this small converges as the
/// exact one until the residual is 10⁻⁴ of where the step started, and no
/// Newton step here reduces it that far (Dembo, Eisenstat & Steihaug 1982);
/// tighter tolerances cost conjugate-gradient iterations without saving Newton ones.
const REFINEMENT_TOLERANCE: f64 = 1e-4;

/// Conjugate-gradient iterations allowed before a solve falls back to double
/// precision.
const REFINEMENT_MAX_ITERATIONS: usize = 40;

/// A sparse symmetric matrix over free coordinates with a reusable symbolic factorization.
pub struct SparseSystem {
    /// First free coordinate of each node (`None` for clamped nodes).
    dof_of_node: Vec<Option<usize>>,
    /// First coordinates of the free nodes coupled to each free node and
    /// eliminated after it, ascending (empty for clamped nodes).
    later_neighbours: Vec<Vec<usize>>,
    size: usize,
    /// Start of each column's entries in `values` (as in `structure`).
    col_ptr: Vec<usize>,
    /// The lower-triangular CSC pattern, checked once.
    structure: SymbolicSparseColMat<usize>,
    values: Vec<f64>,
    diagonal: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    /// `values` plus the shift, handed to the numeric factorization.
    shifted: Vec<f64>,
    /// Numeric values of the Cholesky factor.
    factor: Vec<f64>,
    /// Workspace of the numeric factorization and the triangular solves.
    workspace: MemBuffer,
    /// The single-precision factorization, while the system uses mixed precision.
    single: Option<SinglePrecision>,
    /// Where the blocks of the last assembly went, for the next one.
    plan: AssemblyPlan<BlockTarget>,
    /// Which factorization holds the last solved matrix.
    last_factor: Factored,
}

/// Which factorization of the shifted matrix is current.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Factored {
    Neither,
    Single,
    Double,
}

/// Where a 3×3 block delivered to [`HessianSink::add_block`] lands in `values`.
#[derive(Clone, Copy, Debug)]
enum BlockTarget {
    /// Nowhere: a clamped node's block, or an upper block (the sink contract
    /// delivers its transpose instead).
    Dropped,
    /// A node's diagonal block: column `k`'s lower part, from row `k` on,
    /// starts at `columns[k]`.
    Diagonal { columns: [u32; 3] },
    /// An off-diagonal block: column `k`'s three rows start at `columns[k]`;
    /// `transposed` when the block's rows belong to the column's node.
    Lower { columns: [u32; 3], transposed: bool },
}

/// Buffers of the single-precision factorization.
struct SinglePrecision {
    shifted: Vec<f32>,
    factor: Vec<f32>,
    workspace: MemBuffer,
}

impl SinglePrecision {
    fn new(symbolic: &SymbolicCholesky<usize>, stored: usize) -> Result<Self, ShellError> {
        Ok(Self {
            shifted: vec![0.0; stored],
            factor: vec![0.0; symbolic.len_val()],
            workspace: cholesky_workspace::<f32>(symbolic)?,
        })
    }
}

/// Workspace for faer's numeric factorization and one-column solves in `T`.
fn cholesky_workspace<T: ComplexField>(symbolic: &SymbolicCholesky<usize>) -> Result<MemBuffer, ShellError> {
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

/// Every node's neighbours in `node_sets` (symmetric, without itself), sorted.
fn node_neighbours(node_count: usize, node_sets: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let mut neighbours = vec![Vec::new(); node_count];
    for set in node_sets {
        for &a in set {
            neighbours[a].extend(set.iter().copied().filter(|&b| b != a));
        }
    }
    for list in &mut neighbours {
        list.sort_unstable();
        list.dedup();
    }
    neighbours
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
    /// The pattern coupling every pair of free nodes that share one of
    /// `node_sets`, eliminated in the nested-dissection order of the nodes'
    /// rest positions `rest` (m; [`nested_dissection`]).
    pub fn new(rest: &[Vector3<f64>], clamped: &[bool], node_sets: &[Vec<usize>]) -> Result<Self, ShellError> {
        Self::with_mixed_precision_from(rest, clamped, node_sets, MIXED_PRECISION_MIN_FACTOR_ENTRIES)
    }

    /// [`Self::new`], solving in mixed precision if the factor has at least
    /// `min_factor_entries` entries.
    fn with_mixed_precision_from(
        rest: &[Vector3<f64>],
        clamped: &[bool],
        node_sets: &[Vec<usize>],
        min_factor_entries: usize,
    ) -> Result<Self, ShellError> {
        let node_count = rest.len();
        if clamped.len() != node_count {
            return Err(ShellError::Input(format!("{} clamp flags given for {node_count} nodes", clamped.len())));
        }
        if let Some(bad) = node_sets.iter().flatten().find(|&&n| n >= node_count) {
            return Err(ShellError::Input(format!("a coupled node set names node {bad} of {node_count}")));
        }
        // Free nodes are numbered in their elimination order, so the
        // factorization takes the pattern as it is (no permutation per
        // factorization) and lower by coordinate means eliminated later.
        let neighbours = node_neighbours(node_count, node_sets);
        let free: Vec<usize> = (0..node_count).filter(|&v| !clamped[v]).collect();
        if free.is_empty() {
            return Err(ShellError::Input("every node is clamped: nothing to solve".into()));
        }
        // `node_of_column[c]`: the c-th eliminated node, whose coordinates are 3c..3c + 3.
        let node_of_column = nested_dissection(&free, rest, &neighbours);
        let mut dof_of_node = vec![None; node_count];
        for (column, &v) in node_of_column.iter().enumerate() {
            dof_of_node[v] = Some(3 * column);
        }
        let size = 3 * free.len();
        let later_neighbours: Vec<Vec<usize>> = (0..node_count)
            .map(|b| {
                let Some(cb) = dof_of_node[b] else { return Vec::new() };
                let mut dofs: Vec<usize> =
                    neighbours[b].iter().filter_map(|&a| dof_of_node[a]).filter(|&ra| ra > cb).collect();
                dofs.sort_unstable();
                dofs
            })
            .collect();
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        let mut diagonal = Vec::with_capacity(size);
        for (column, &b) in node_of_column.iter().enumerate() {
            let cb = 3 * column;
            for kb in 0..3 {
                diagonal.push(row_idx.len());
                row_idx.extend(cb + kb..cb + 3);
                for &ra in &later_neighbours[b] {
                    row_idx.extend(ra..ra + 3);
                }
                col_ptr.push(row_idx.len());
            }
        }
        if row_idx.len() > u32::MAX as usize || node_count > u32::MAX as usize {
            return Err(ShellError::Input(format!(
                "{node_count} nodes and {} stored entries: too large a system",
                row_idx.len()
            )));
        }
        let structure = SymbolicSparseColMat::new_checked(size, size, col_ptr.clone(), None, row_idx);
        // Without a permutation faer analyses the upper triangle as given.
        let upper = transposed(&structure);
        let symbolic = factorize_symbolic_cholesky(
            upper.as_ref(),
            Side::Upper,
            SymmetricOrdering::Identity,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )
        .map_err(|e| ShellError::Numerical(format!("symbolic Cholesky failed: {e:?}")))?;
        let workspace = cholesky_workspace::<f64>(&symbolic)?;
        let values = vec![0.0; structure.compute_nnz()];
        let single = if symbolic.len_val() >= min_factor_entries {
            Some(SinglePrecision::new(&symbolic, values.len())?)
        } else {
            None
        };
        Ok(Self {
            single,
            dof_of_node,
            later_neighbours,
            size,
            col_ptr,
            structure,
            shifted: values.clone(),
            values,
            diagonal,
            factor: vec![0.0; symbolic.len_val()],
            symbolic,
            workspace,
            plan: AssemblyPlan::default(),
            last_factor: Factored::Neither,
        })
    }

    /// Stored entries of the Cholesky factor (its fill, a measure of the cost
    /// of one factorization).
    pub fn factor_nonzeros(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Number of free coordinates.
    pub fn size(&self) -> usize {
        self.size
    }

    /// First free coordinate of `node`, or `None` if it is clamped.
    pub fn dof(&self, node: usize) -> Option<usize> {
        self.dof_of_node[node]
    }

    /// Zeroes the stored values, keeping the pattern, for a new assembly.
    pub fn clear(&mut self) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        self.plan.restart();
    }

    /// Adds `value` to the diagonal entry of free coordinate `dof`.
    pub fn add_diagonal(&mut self, dof: usize, value: f64) {
        self.values[self.diagonal[dof]] += value;
    }

    /// The largest diagonal entry (a scale for regularizing shifts).
    pub fn max_diagonal(&self) -> f64 {
        self.diagonal.iter().map(|&i| self.values[i]).fold(0.0, f64::max)
    }

    /// Whether solves start in single precision (large systems).
    pub fn uses_mixed_precision(&self) -> bool {
        self.single.is_some()
    }

    /// Makes the next assembly search every block's place in the pattern
    /// again (a baseline for benchmarks).
    pub fn forget_assembly_plan(&mut self) {
        self.plan = AssemblyPlan::default();
    }

    /// Blocks delivered by the last assembly, as recorded for the next one.
    pub fn recorded_blocks(&self) -> usize {
        self.plan.len()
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
    fn fill_shifted(&mut self, shift: f64) {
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

/// `out = A x` for the symmetric matrix whose lower triangle `pattern` and
/// `values` store (CSC).
fn lower_symmetric_product(pattern: SymbolicSparseColMatRef<'_, usize>, values: &[f64], x: &[f64], out: &mut [f64]) {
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

/// Where block `(a, b)` lands (see [`BlockTarget`]), found through the
/// pattern: the column of the node eliminated first, and in it the slot of the
/// other node among that node's later neighbours.
fn find_block_target(
    dof_of_node: &[Option<usize>],
    later_neighbours: &[Vec<usize>],
    col_ptr: &[usize],
    a: usize,
    b: usize,
) -> BlockTarget {
    let (Some(ra), Some(cb)) = (dof_of_node[a], dof_of_node[b]) else {
        return BlockTarget::Dropped;
    };
    if a < b {
        return BlockTarget::Dropped;
    }
    // Offsets fit in u32: `new` refuses larger patterns.
    if ra == cb {
        return BlockTarget::Diagonal { columns: [0, 1, 2].map(|kb| col_ptr[cb + kb] as u32) };
    }
    let (row, column, column_node) = if ra > cb { (ra, cb, b) } else { (cb, ra, a) };
    // Every coupled pair was put in the pattern by `new`.
    let slot = later_neighbours[column_node]
        .binary_search(&row)
        .unwrap_or_else(|_| unreachable!("block ({a}, {b}) outside the pattern"));
    let columns = [0, 1, 2].map(|kb| (col_ptr[column + kb] + (3 - kb) + 3 * slot) as u32);
    BlockTarget::Lower { columns, transposed: ra < cb }
}

impl HessianSink for SparseSystem {
    fn add_block(&mut self, a: usize, b: usize, block: &Matrix3<f64>) {
        let (dof_of_node, later_neighbours, col_ptr) = (&self.dof_of_node, &self.later_neighbours, &self.col_ptr);
        let target = self
            .plan
            .destination(a as u32, b as u32, || find_block_target(dof_of_node, later_neighbours, col_ptr, a, b));
        match target {
            BlockTarget::Dropped => {}
            BlockTarget::Diagonal { columns } => {
                for (kb, &start) in columns.iter().enumerate() {
                    for ka in kb..3 {
                        self.values[start as usize + ka - kb] += block[(ka, kb)];
                    }
                }
            }
            BlockTarget::Lower { columns, transposed } => {
                for (kb, &start) in columns.iter().enumerate() {
                    for ka in 0..3 {
                        let entry = if transposed { block[(kb, ka)] } else { block[(ka, kb)] };
                        self.values[start as usize + ka] += entry;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
pub(in crate::shell) mod tests {
    use super::*;
    use crate::shell::bench::{synthetic_limits, DomeSystems};
    use crate::shell::energy::model::{ShellMaterial, ShellModel};
    use crate::shell::mesh::sheet::SheetMesh;
    use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn solves_a_block_system_with_a_clamped_node() {
        // Three nodes in a chain, node 1 clamped; blocks couple (0,1) and (1,2) only.
        let clamped = [false, true, false];
        let rest = [Vector3::zeros(), Vector3::x(), Vector3::x() * 2.0];
        let mut system = SparseSystem::new(&rest, &clamped, &[vec![0, 1], vec![1, 2], vec![0, 2]]).unwrap();
        assert_eq!(system.size(), 6);
        let a = Matrix3::new(4.0, 1.0, 0.0, 1.0, 3.0, 0.5, 0.0, 0.5, 2.0);
        let c = Matrix3::new(0.1, 0.2, 0.0, -0.1, 0.0, 0.3, 0.0, 0.1, 0.2);
        system.add_block(0, 0, &a);
        system.add_block(2, 2, &(a * 2.0));
        system.add_block(0, 2, &c);
        system.add_block(2, 0, &c.transpose());
        system.add_block(0, 1, &Matrix3::repeat(9.0)); // touches a clamped node: ignored
        let rhs = [1.0, -2.0, 0.5, 0.3, 0.0, 1.0];
        let y = system.solve(&rhs, 0.0).unwrap().unwrap();
        let mut dense = DMatrix::zeros(6, 6);
        dense.view_mut((0, 0), (3, 3)).copy_from(&a);
        dense.view_mut((3, 3), (3, 3)).copy_from(&(a * 2.0));
        dense.view_mut((0, 3), (3, 3)).copy_from(&c);
        dense.view_mut((3, 0), (3, 3)).copy_from(&c.transpose());
        let residual = dense * DVector::from_column_slice(&y) - DVector::from_column_slice(&rhs);
        assert!(residual.norm() < 1e-12);
    }

    /// The rest nodes, clamped boundary and coupled node sets of an `n × n`-node square sheet.
    fn sheet_pattern(n: usize) -> (Vec<Vector3<f64>>, Vec<bool>, Vec<Vec<usize>>) {
        let model = ShellModel::new(
            SheetMesh::rectangle(0.1, 0.1, n - 1, n - 1).unwrap(),
            ShellMaterial::default(),
            synthetic_limits().unwrap(),
        )
        .unwrap();
        (model.sheet.nodes.clone(), model.topology.is_boundary_node.clone(), model.coupled_node_sets())
    }

    /// Adds diagonally dominant symmetric blocks on every coupled pair of
    /// `sets` to `system` (the lower blocks by node index, as a sink receives
    /// them) and returns the same matrix dense, by node.
    pub(in crate::shell) fn add_dominant_blocks(system: &mut SparseSystem, sets: &[Vec<usize>]) -> DMatrix<f64> {
        let nodes = system.dof_of_node.len();
        let mut dense = DMatrix::zeros(3 * nodes, 3 * nodes);
        for set in sets {
            for &a in set {
                for &b in set.iter().filter(|&&b| b <= a) {
                    let block = if a == b {
                        Matrix3::from_diagonal(&Vector3::new(10.0, 11.0, 12.0))
                    } else {
                        let s = 0.01 * (1 + (a + b) % 7) as f64;
                        Matrix3::new(s, 0.2 * s, 0.0, 0.2 * s, -s, 0.1 * s, 0.0, 0.1 * s, 0.5 * s)
                    };
                    system.add_block(a, b, &block);
                    dense.add_block(a, b, &block);
                }
            }
        }
        dense
    }

    #[test]
    fn nested_dissection_order_solves_a_sheet_system_exactly() {
        // 144 free nodes: the order is far from the identity.
        let (rest, _, sets) = sheet_pattern(12);
        let clamped = vec![false; rest.len()];
        let mut system = SparseSystem::new(&rest, &clamped, &sets).unwrap();
        let dense = add_dominant_blocks(&mut system, &sets);
        // The system numbers coordinates in elimination order, the dense matrix by node.
        let rhs = DVector::from_fn(3 * rest.len(), |i, _| ((i * 37) % 11) as f64 - 5.0);
        let mut ordered_rhs = vec![0.0; system.size()];
        for v in 0..rest.len() {
            let dof = system.dof(v).unwrap();
            ordered_rhs[dof..dof + 3].copy_from_slice(&rhs.as_slice()[3 * v..3 * v + 3]);
        }
        let ordered = system.solve(&ordered_rhs, 0.0).unwrap().unwrap();
        let y = DVector::from_fn(3 * rest.len(), |i, _| ordered[system.dof(i / 3).unwrap() + i % 3]);
        assert!((0..rest.len()).any(|v| system.dof(v) != Some(3 * v)), "the elimination order is the node order");
        let residual = &dense * y - &rhs;
        assert!(residual.norm() < 1e-11 * rhs.norm(), "{}", residual.norm());
    }

    #[test]
    fn nested_dissection_fills_less_than_minimum_degree_on_a_large_sheet() {
        // Measured on the 10,000-node sheet: 8.78 M factor entries against
        // AMD's 9.03 M, and a 12 % faster factorization.
        let (rest, clamped, sets) = sheet_pattern(100);
        let system = SparseSystem::new(&rest, &clamped, &sets).unwrap();
        let structure = system.structure.as_ref();
        let amd = factorize_symbolic_cholesky(
            structure,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .unwrap();
        assert!(system.factor_nonzeros() < amd.len_val(), "{} vs {}", system.factor_nonzeros(), amd.len_val());
    }

    #[test]
    fn small_systems_get_the_supernodal_factorization_too() {
        // faer's automatic threshold would pick the simplicial kernel here.
        let (rest, clamped, sets) = sheet_pattern(6);
        let system = SparseSystem::new(&rest, &clamped, &sets).unwrap();
        let structure = system.structure.as_ref();
        let automatic =
            factorize_symbolic_cholesky(structure, Side::Lower, SymmetricOrdering::Amd, Default::default()).unwrap();
        assert!(matches!(automatic.raw(), SymbolicCholeskyRaw::Simplicial(_)));
        assert!(matches!(system.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)));
    }

    /// `‖(A + shift·I) y − rhs‖ / ‖rhs‖` in double precision.
    fn relative_residual(system: &mut SparseSystem, y: &[f64], rhs: &[f64], shift: f64) -> f64 {
        system.fill_shifted(shift);
        let mut product = vec![0.0; y.len()];
        lower_symmetric_product(system.structure.as_ref(), &system.shifted, y, &mut product);
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let difference: Vec<f64> = product.iter().zip(rhs).map(|(a, b)| a - b).collect();
        norm(&difference) / norm(rhs)
    }

    /// `L⁻ᵀ (L⁻¹ b)` for a sparse b is the solve of `A y = b`: exactly with the
    /// double factor, to single precision's accuracy with the single one (no
    /// refinement); the zero-skipping forward solve agrees with faer's full one.
    #[test]
    fn the_factor_triangles_solved_apart_give_the_solve() {
        let DomeSystems { mut mixed, mut double, rhs, shift } = DomeSystems::new(30).unwrap();
        let column: Vec<(usize, f64)> = [(40, 1.0), (41, -0.5), (1200, 2.0)].into();
        let dense: Vec<f64> = (0..rhs.len()).map(|i| column.iter().filter(|c| c.0 == i).map(|c| c.1).sum()).collect();
        for (system, tolerance) in [(&mut double, 1e-10), (&mut mixed, 1e-3)] {
            assert_eq!(system.forward_solve_sparse(std::slice::from_ref(&column)), None, "no factor yet");
            system.solve(&rhs, shift).unwrap().unwrap();
            let y = system.forward_solve_sparse(&[column.clone(), vec![(7, 1.0)]]).unwrap();
            let mut full = dense.clone();
            let factor = match system.symbolic.raw() {
                SymbolicCholeskyRaw::Supernodal(s) => s,
                SymbolicCholeskyRaw::Simplicial(_) => unreachable!("always supernodal"),
            };
            let single: Vec<f64>;
            let values = if system.uses_mixed_precision() {
                single = system.single.as_ref().unwrap().factor.iter().map(|&v| f64::from(v)).collect();
                &single
            } else {
                &system.factor
            };
            let mut workspace = MemBuffer::new(factor.solve_in_place_scratch::<f64>(1, Par::Seq));
            SupernodalLltRef::new(factor, values).l_solve_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut full, rhs.len(), 1),
                Par::Seq,
                MemStack::new(&mut workspace),
            );
            let scale = full.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!(y.column(0).iter().zip(&full).all(|(a, b)| (a - b).abs() <= 1e-5 * scale));
            let z = system.backward_solve(y.column(0).as_slice()).unwrap();
            assert!(
                relative_residual(system, &z, &dense, shift) <= tolerance,
                "{}",
                relative_residual(system, &z, &dense, shift)
            );
        }
        assert!(mixed.uses_mixed_precision() && !double.uses_mixed_precision());
    }

    #[test]
    fn large_sheet_hessians_are_solved_in_mixed_precision_to_the_refinement_tolerance() {
        // The model's Hessian of a 30 × 30-node sheet sagged into a dome, at
        // the shift floor Newton starts from.
        let DomeSystems { mut mixed, mut double, rhs, shift } = DomeSystems::new(30).unwrap();
        assert!(mixed.factor_nonzeros() >= MIXED_PRECISION_MIN_FACTOR_ENTRIES, "{}", mixed.factor_nonzeros());
        let y_mixed = mixed.solve(&rhs, shift).unwrap().unwrap();
        let y_double = double.solve(&rhs, shift).unwrap().unwrap();
        assert!(mixed.uses_mixed_precision());
        let r_mixed = relative_residual(&mut mixed, &y_mixed, &rhs, shift);
        let r_double = relative_residual(&mut double, &y_double, &rhs, shift);
        assert!(r_mixed <= REFINEMENT_TOLERANCE && r_mixed > r_double, "mixed {r_mixed:e}, double {r_double:e}");
    }

    #[test]
    fn a_factor_decaying_below_single_precision_is_flushed_and_still_refined() {
        // Strongly diagonally dominant blocks: the factor decays below f32's
        // smallest normal number a few nodes from the diagonal.
        let (rest, clamped, sets) = sheet_pattern(30);
        let mut system = SparseSystem::new(&rest, &clamped, &sets).unwrap();
        for set in &sets {
            for &a in set {
                for &b in set.iter().filter(|&&b| b <= a) {
                    let block = if a == b { Matrix3::identity() * 10.0 } else { Matrix3::repeat(1e-3) };
                    system.add_block(a, b, &block);
                }
            }
        }
        let rhs = vec![1.0; system.size()];
        let y = system.solve(&rhs, 0.0).unwrap().unwrap();
        assert!(system.uses_mixed_precision());
        assert!(relative_residual(&mut system, &y, &rhs, 0.0) <= REFINEMENT_TOLERANCE);
        let single = system.single.as_ref().unwrap().factor.clone();
        assert!(!single.iter().any(|v| v.is_subnormal()));
        // The same factor in double precision: the entries below f32's normal
        // range are the ones flushed to zero.
        system.disable_mixed_precision();
        system.solve(&rhs, 0.0).unwrap().unwrap();
        let below_single: Vec<usize> = (0..single.len())
            .filter(|&i| system.factor[i] != 0.0 && system.factor[i].abs() < f64::from(f32::MIN_POSITIVE))
            .collect();
        assert!(!below_single.is_empty());
        assert!(below_single.iter().all(|&i| single[i] == 0.0));
    }

    #[test]
    fn a_matrix_singular_in_single_precision_is_solved_in_double() {
        // Positive definite, with a pivot of 10⁻⁹ that single precision rounds to 0.
        let mut system = SparseSystem::with_mixed_precision_from(&[Vector3::zeros()], &[false], &[vec![0]], 0).unwrap();
        assert!(system.uses_mixed_precision());
        system.add_block(0, 0, &Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0 + 1e-9, 0.0, 0.0, 0.0, 2.0));
        let y = system.solve(&[2.0, 2.0 + 1e-9, 2.0], 0.0).unwrap().unwrap();
        assert!((y[0] - 1.0).abs() < 1e-6 && (y[1] - 1.0).abs() < 1e-6 && (y[2] - 1.0).abs() < 1e-15, "{y:?}");
        assert!(system.uses_mixed_precision(), "a pivot failure alone keeps mixed precision for later solves");
    }

    #[test]
    fn indefinite_matrix_reports_a_failed_pivot_and_shift_fixes_it() {
        let mut system = SparseSystem::new(&[Vector3::zeros()], &[false], &[vec![0]]).unwrap();
        system.add_block(0, 0, &Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 2.0)));
        assert!(system.solve(&[1.0, 1.0, 1.0], 0.0).unwrap().is_none());
        let y = system.solve(&[1.0, 1.0, 1.0], 3.0).unwrap().unwrap();
        assert!((y[1] - 0.5).abs() < 1e-14 && (y[0] - 0.25).abs() < 1e-14);
        assert!(SparseSystem::new(&[Vector3::zeros()], &[true], &[vec![0]]).is_err());
    }
}
