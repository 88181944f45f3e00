use super::factorization::{lower_symmetric_product, MIXED_PRECISION_MIN_FACTOR_ENTRIES, REFINEMENT_TOLERANCE};
use super::*;
use crate::shell::energy::model::{ShellMaterial, ShellModel};
use crate::shell::fixtures::{synthetic_limits, DomeSystems};
use crate::shell::linalg::hessian_sink::HessianSink;
use crate::shell::mesh::sheet::SheetMesh;
use faer::dyn_stack::MemStack;
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::{Conj, MatMut, Par, Side};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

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
    let amd =
        factorize_symbolic_cholesky(structure, Side::Lower, SymmetricOrdering::Amd, CholeskySymbolicParams::default())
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
