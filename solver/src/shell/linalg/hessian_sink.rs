//! Where element Hessians go: a receiver of 3×3 node blocks.

use nalgebra::{DMatrix, Matrix3};

/// Receives the blocks of a symmetric Hessian over node coordinates: the lower
/// block triangle by node index. Every off-diagonal block is delivered once, as
/// `(a, b)` with `a > b`, and stands for its transpose `(b, a)` too; diagonal
/// blocks `(a, a)` are delivered whole. Receivers that store the full matrix
/// add the transpose themselves; those that store the lower triangle need no
/// call for the upper one.
pub trait HessianSink {
    /// Adds `block` to the 3×3 block coupling node `a` (rows) and node `b`
    /// (columns), `a ≥ b`, and its transpose to block `(b, a)`.
    fn add_block(&mut self, a: usize, b: usize, block: &Matrix3<f64>);
}

/// A dense `3n × 3n` Hessian, for small problems and tests.
impl HessianSink for DMatrix<f64> {
    fn add_block(&mut self, a: usize, b: usize, block: &Matrix3<f64>) {
        let mut view = self.view_mut((3 * a, 3 * b), (3, 3));
        view += block;
        if a != b {
            let mut mirror = self.view_mut((3 * b, 3 * a), (3, 3));
            mirror += block.transpose();
        }
    }
}
