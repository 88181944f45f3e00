//! The system's pattern and its assembly. The free nodes are numbered in
//! elimination order, so faer factors the pattern as it is stored (a custom
//! ordering would have it permute the matrix at every factorization, 3 % of a
//! 10,000-node solve). Assembly is block-wise: the lower part of column
//! `3c + k` (the c-th eliminated node) holds, after the diagonal block's
//! `3 − k` rows, three consecutive rows for each coupled node eliminated later,
//! so a 3×3 block lands at offsets found by one binary search over the node's
//! neighbours, and the next assembly reads them back from an [`AssemblyPlan`].

use super::factorization::{
    cholesky_workspace, symbolic_factorization, SinglePrecision, MIXED_PRECISION_MIN_FACTOR_ENTRIES,
};
use super::{Factored, SparseSystem};
use crate::shell::linalg::assembly_plan::AssemblyPlan;
use crate::shell::linalg::hessian_sink::HessianSink;
use crate::shell::linalg::ordering::nested_dissection;
use crate::shell::ShellError;
use faer::sparse::SymbolicSparseColMat;
use nalgebra::{Matrix3, Vector3};

/// Where a 3×3 block delivered to [`HessianSink::add_block`] lands in `values`.
#[derive(Clone, Copy, Debug)]
pub(super) enum BlockTarget {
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

impl SparseSystem {
    /// The pattern coupling every pair of free nodes that share one of
    /// `node_sets`, eliminated in the nested-dissection order of the nodes'
    /// rest positions `rest` (m; [`nested_dissection`]).
    pub fn new(rest: &[Vector3<f64>], clamped: &[bool], node_sets: &[Vec<usize>]) -> Result<Self, ShellError> {
        Self::with_mixed_precision_from(rest, clamped, node_sets, MIXED_PRECISION_MIN_FACTOR_ENTRIES)
    }

    /// [`Self::new`], solving in mixed precision if the factor has at least
    /// `min_factor_entries` entries.
    pub(super) fn with_mixed_precision_from(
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
        let symbolic = symbolic_factorization(&structure)?;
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

    /// Makes the next assembly search every block's place in the pattern
    /// again (a baseline for benchmarks).
    pub fn forget_assembly_plan(&mut self) {
        self.plan = AssemblyPlan::default();
    }

    /// Blocks delivered by the last assembly, as recorded for the next one.
    pub fn recorded_blocks(&self) -> usize {
        self.plan.len()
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
