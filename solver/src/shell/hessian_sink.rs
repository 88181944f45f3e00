//! Where element Hessians go: a receiver of 3×3 node blocks.

use nalgebra::{DMatrix, Matrix3};

/// Receives the blocks of a symmetric Hessian over node coordinates. Every block
/// `(a, b)` is delivered together with its transpose `(b, a)`; receivers that
/// store one triangle keep only that side.
pub trait HessianSink {
    /// Adds `block` to the 3×3 block coupling node `a` (rows) and node `b` (columns).
    fn add_block(&mut self, a: usize, b: usize, block: &Matrix3<f64>);
}

/// A dense `3n × 3n` Hessian, for small problems and tests.
impl HessianSink for DMatrix<f64> {
    fn add_block(&mut self, a: usize, b: usize, block: &Matrix3<f64>) {
        let mut view = self.view_mut((3 * a, 3 * b), (3, 3));
        view += block;
    }
}
