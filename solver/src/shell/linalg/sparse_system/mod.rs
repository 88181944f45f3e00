//! The Newton system over the free node coordinates: a sparse symmetric matrix
//! whose fixed lower-triangular CSC pattern, fill-reducing elimination order
//! ([`crate::shell::linalg::ordering`]) and symbolic Cholesky factorization (faer)
//! are computed once, and whose numeric factorizations go into buffers allocated
//! once and reused for every iteration (and every continuation stage).
//!
//! - [`pattern`]: the pattern and its assembly (where each 3×3 block lands);
//! - [`factorization`]: the numeric factorization and the solve, in mixed
//!   precision for large systems;
//! - [`triangular`]: the factor's two triangular solves apart.

mod factorization;
mod pattern;
mod triangular;

#[cfg(test)]
pub(in crate::shell) mod tests;

use crate::shell::linalg::assembly_plan::AssemblyPlan;
use factorization::SinglePrecision;
use faer::dyn_stack::MemBuffer;
use faer::sparse::linalg::cholesky::SymbolicCholesky;
use faer::sparse::SymbolicSparseColMat;
use pattern::BlockTarget;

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
