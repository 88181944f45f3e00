//! Mapping per-primitive derivatives (with respect to world vertex positions) into the
//! global dof vector through each vertex's constant Jacobian.

use crate::bodies::affine::DOFS_PER_BODY;
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

/// `∂x/∂q` of one vertex: `x = Σ_k c_k·q[12b + 3k .. 12b + 3k + 3] + Σ_t q_t·s_t`.
#[derive(Clone, Copy, Debug)]
pub struct VertexJacobian<'a> {
    /// Index of the vertex's body.
    pub(crate) body: usize,
    /// The coefficients `c_k` of the body's four dof blocks.
    pub(crate) coefficients: [f64; 4],
    /// The shifts `(t, s_t)` by extra dofs.
    pub(crate) shift: &'a [(usize, Vector3<f64>)],
}

impl VertexJacobian<'_> {
    fn block_start(&self, k: usize) -> usize {
        DOFS_PER_BODY * self.body + 3 * k
    }

    /// Adds `Jᵀ·g` (g: derivative with respect to this vertex's position).
    pub fn add_gradient(&self, g: &Vector3<f64>, gradient: &mut DVector<f64>) {
        for (k, c) in self.coefficients.iter().enumerate() {
            let mut rows = gradient.fixed_rows_mut::<3>(self.block_start(k));
            rows += *c * g;
        }
        for (t, s) in self.shift {
            gradient[*t] += s.dot(g);
        }
    }
}

/// Adds `J_iᵀ·B·J_j` for the 3×3 block `B = ∂²E/∂x_i∂x_j`.
pub fn add_block_hessian(ji: &VertexJacobian, jj: &VertexJacobian, block: &Matrix3<f64>, hessian: &mut DMatrix<f64>) {
    for (k, ck) in ji.coefficients.iter().enumerate() {
        for (l, cl) in jj.coefficients.iter().enumerate() {
            let mut view = hessian.fixed_view_mut::<3, 3>(ji.block_start(k), jj.block_start(l));
            view += (ck * cl) * block;
        }
    }
    for (t, s) in ji.shift {
        let row = block.tr_mul(s); // sᵀB as a column
        for (l, cl) in jj.coefficients.iter().enumerate() {
            let start = jj.block_start(l);
            for d in 0..3 {
                hessian[(*t, start + d)] += cl * row[d];
            }
        }
    }
    for (t, s) in jj.shift {
        let column = block * s;
        for (k, ck) in ji.coefficients.iter().enumerate() {
            let start = ji.block_start(k);
            for d in 0..3 {
                hessian[(start + d, *t)] += ck * column[d];
            }
        }
    }
    for (t1, s1) in ji.shift {
        for (t2, s2) in jj.shift {
            hessian[(*t1, *t2)] += s1.dot(&(block * s2));
        }
    }
}

/// Adds the derivatives of a 4-vertex primitive pair into the global gradient and Hessian.
pub fn add_pair_derivatives(
    jacobians: &[VertexJacobian; 4],
    gradient_local: &SVector<f64, 12>,
    hessian_local: &SMatrix<f64, 12, 12>,
    gradient: &mut DVector<f64>,
    hessian: &mut DMatrix<f64>,
) {
    for (i, ji) in jacobians.iter().enumerate() {
        ji.add_gradient(&gradient_local.fixed_rows::<3>(3 * i).into_owned(), gradient);
        for (j, jj) in jacobians.iter().enumerate() {
            let block: Matrix3<f64> = hessian_local.fixed_view::<3, 3>(3 * i, 3 * j).into_owned();
            add_block_hessian(ji, jj, &block, hessian);
        }
    }
}
