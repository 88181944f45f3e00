//! The Newton system over the free node coordinates: a fixed lower-triangular
//! CSC pattern, its symbolic Cholesky factorization computed once (faer, with a
//! fill-reducing nested-dissection ordering of the rest mesh, [`super::ordering`])
//! and numeric factorizations into buffers that are
//! allocated once and reused for every iteration (and every continuation stage).
//!
//! Assembly is block-wise: the lower part of column `3b + k` holds, after the
//! diagonal block's `3 − k` rows, three consecutive rows for each coupled node
//! of higher index, so a 3×3 block lands at offsets found by one binary search
//! over the node's neighbours. The factorization runs sequentially: the
//! systems are small enough that thread hand-offs cost more than they gain.
//! It is always supernodal: faer's automatic choice picks the scalar
//! simplicial kernel for small systems (the 120 free nodes of the Fig. 9
//! comparison disk), where the supernodal one (dense 3×3-node blocks) measured
//! 1.6× faster per iteration.

use super::hessian_sink::HessianSink;
use super::ordering::nested_dissection;
use super::ShellError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::LltError;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};
use nalgebra::{Matrix3, Vector3};

/// A sparse symmetric matrix over free coordinates with a reusable symbolic factorization.
pub struct SparseSystem {
    /// First free coordinate of each node (`None` for clamped nodes).
    dof_of_node: Vec<Option<usize>>,
    /// Free nodes coupled to each free node with a higher first coordinate, in
    /// increasing coordinate order (empty for clamped nodes).
    lower_neighbours: Vec<Vec<usize>>,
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
}

/// The elimination order of the free coordinates (`forward[k]` is the k-th
/// eliminated, `inverse` its inverse): the nodes in nested-dissection order,
/// each node's three coordinates together.
fn dof_order(
    dof_of_node: &[Option<usize>],
    rest: &[Vector3<f64>],
    lower_neighbours: &[Vec<usize>],
) -> (Vec<usize>, Vec<usize>) {
    let mut neighbours = lower_neighbours.to_vec();
    for (b, list) in lower_neighbours.iter().enumerate() {
        for &a in list {
            neighbours[a].push(b);
        }
    }
    let free: Vec<usize> = (0..rest.len()).filter(|&v| dof_of_node[v].is_some()).collect();
    let forward: Vec<usize> = nested_dissection(&free, rest, &neighbours)
        .into_iter()
        .flat_map(|v| {
            let first = dof_of_node[v].unwrap_or_else(|| unreachable!("only free nodes are ordered"));
            first..first + 3
        })
        .collect();
    let mut inverse = vec![0; forward.len()];
    for (k, &dof) in forward.iter().enumerate() {
        inverse[dof] = k;
    }
    (forward, inverse)
}

impl SparseSystem {
    /// The pattern coupling every pair of free nodes that share one of
    /// `node_sets`, eliminated in the nested-dissection order of the nodes'
    /// rest positions `rest` (m; [`nested_dissection`]).
    pub fn new(rest: &[Vector3<f64>], clamped: &[bool], node_sets: &[Vec<usize>]) -> Result<Self, ShellError> {
        let node_count = rest.len();
        if clamped.len() != node_count {
            return Err(ShellError::Input(format!("{} clamp flags given for {node_count} nodes", clamped.len())));
        }
        if let Some(bad) = node_sets.iter().flatten().find(|&&n| n >= node_count) {
            return Err(ShellError::Input(format!("a coupled node set names node {bad} of {node_count}")));
        }
        let mut dof_of_node = vec![None; node_count];
        let mut size = 0;
        for (node, dof) in dof_of_node.iter_mut().enumerate() {
            if !clamped[node] {
                *dof = Some(size);
                size += 3;
            }
        }
        if size == 0 {
            return Err(ShellError::Input("every node is clamped: nothing to solve".into()));
        }
        let mut lower_neighbours: Vec<Vec<usize>> = vec![Vec::new(); node_count];
        for set in node_sets {
            for &a in set {
                for &b in set {
                    if let (Some(ra), Some(cb)) = (dof_of_node[a], dof_of_node[b]) {
                        if ra > cb {
                            lower_neighbours[b].push(a);
                        }
                    }
                }
            }
        }
        // Free nodes are numbered in node order, so sorting by node sorts by coordinate.
        for list in &mut lower_neighbours {
            list.sort_unstable();
            list.dedup();
        }
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        let mut diagonal = Vec::with_capacity(size);
        for (b, list) in lower_neighbours.iter().enumerate() {
            let Some(cb) = dof_of_node[b] else { continue };
            for kb in 0..3 {
                diagonal.push(row_idx.len());
                row_idx.extend(cb + kb..cb + 3);
                for &a in list {
                    let ra = dof_of_node[a].unwrap_or_else(|| unreachable!("only free nodes are neighbours"));
                    row_idx.extend(ra..ra + 3);
                }
                col_ptr.push(row_idx.len());
            }
        }
        let (forward, inverse) = dof_order(&dof_of_node, rest, &lower_neighbours);
        let structure = SymbolicSparseColMat::new_checked(size, size, col_ptr.clone(), None, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            structure.as_ref(),
            Side::Lower,
            SymmetricOrdering::Custom(PermRef::new_checked(&forward, &inverse, size)),
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )
        .map_err(|e| ShellError::Numerical(format!("symbolic Cholesky failed: {e:?}")))?;
        let scratch = symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let workspace = MemBuffer::try_new(scratch)
            .map_err(|_| ShellError::Numerical("out of memory for the Cholesky workspace".into()))?;
        let values = vec![0.0; structure.compute_nnz()];
        Ok(Self {
            dof_of_node,
            lower_neighbours,
            size,
            col_ptr,
            structure,
            shifted: values.clone(),
            values,
            diagonal,
            factor: vec![0.0; symbolic.len_val()],
            symbolic,
            workspace,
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

    /// Zeroes the stored values, keeping the pattern.
    pub fn clear(&mut self) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Adds `value` to the diagonal entry of free coordinate `dof`.
    pub fn add_diagonal(&mut self, dof: usize, value: f64) {
        self.values[self.diagonal[dof]] += value;
    }

    /// The largest diagonal entry (a scale for regularizing shifts).
    pub fn max_diagonal(&self) -> f64 {
        self.diagonal.iter().map(|&i| self.values[i]).fold(0.0, f64::max)
    }

    /// Solves `(A + shift·I) y = rhs` by sparse Cholesky; `None` if a pivot is not positive.
    pub fn solve(&mut self, rhs: &[f64], shift: f64) -> Result<Option<Vec<f64>>, ShellError> {
        if rhs.len() != self.size {
            return Err(ShellError::Input(format!(
                "right-hand side of length {} for {} unknowns",
                rhs.len(),
                self.size
            )));
        }
        self.shifted.copy_from_slice(&self.values);
        for &i in &self.diagonal {
            self.shifted[i] += shift;
        }
        let matrix = SparseColMatRef::new(self.structure.as_ref(), &self.shifted);
        let stack = MemStack::new(&mut self.workspace);
        let factor = match self.symbolic.factorize_numeric_llt(
            &mut self.factor,
            matrix,
            Side::Lower,
            Default::default(),
            Par::Seq,
            stack,
            Default::default(),
        ) {
            Ok(f) => f,
            Err(LltError::NonPositivePivot { .. }) => return Ok(None),
        };
        let mut solution = rhs.to_vec();
        factor.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut solution, self.size, 1),
            Par::Seq,
            MemStack::new(&mut self.workspace),
        );
        Ok(Some(solution))
    }
}

impl HessianSink for SparseSystem {
    fn add_block(&mut self, a: usize, b: usize, block: &Matrix3<f64>) {
        let (Some(ra), Some(cb)) = (self.dof_of_node[a], self.dof_of_node[b]) else {
            return;
        };
        if ra < cb {
            // Upper triangle: stored as its transpose (b, a), which the
            // sink's contract delivers instead.
            return;
        }
        if ra == cb {
            for kb in 0..3 {
                let start = self.col_ptr[cb + kb];
                for ka in kb..3 {
                    self.values[start + ka - kb] += block[(ka, kb)];
                }
            }
            return;
        }
        // Every coupled pair was put in the pattern by `new`.
        let slot = self.lower_neighbours[b]
            .binary_search(&a)
            .unwrap_or_else(|_| unreachable!("block ({a}, {b}) outside the pattern"));
        for kb in 0..3 {
            let start = self.col_ptr[cb + kb] + (3 - kb) + 3 * slot;
            for ka in 0..3 {
                self.values[start + ka] += block[(ka, kb)];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::bench::synthetic_limits;
    use super::super::model::{ShellMaterial, ShellModel};
    use super::super::sheet::SheetMesh;
    use super::*;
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

    #[test]
    fn nested_dissection_order_solves_a_sheet_system_exactly() {
        // 144 free nodes: the order is far from the identity. Diagonally
        // dominant symmetric blocks on every coupled pair of the pattern.
        let (rest, _, sets) = sheet_pattern(12);
        let clamped = vec![false; rest.len()];
        let mut system = SparseSystem::new(&rest, &clamped, &sets).unwrap();
        let mut dense = DMatrix::zeros(3 * rest.len(), 3 * rest.len());
        for set in &sets {
            for &a in set {
                // The lower blocks by node index, as a sink receives them.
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
        let rhs: Vec<f64> = (0..system.size()).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
        let y = system.solve(&rhs, 0.0).unwrap().unwrap();
        let residual = &dense * DVector::from_column_slice(&y) - DVector::from_column_slice(&rhs);
        assert!(residual.norm() < 1e-11 * DVector::from_column_slice(&rhs).norm(), "{}", residual.norm());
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
