//! Kinematics of one affine body: `x = p + A·x̄`.

use nalgebra::{Matrix3, Vector3};

/// Degrees of freedom per affine body.
pub const DOFS_PER_BODY: usize = 12;

/// Coefficients of a point's position in the four 3-vectors of `q = [p, a1, a2, a3]`:
/// `x = 1·p + x̄₁·a1 + x̄₂·a2 + x̄₃·a3`, so `∂x/∂q` is `[I, x̄₁I, x̄₂I, x̄₃I]`.
#[inline]
pub fn point_coefficients(rest_offset: &Vector3<f64>) -> [f64; 4] {
    [1.0, rest_offset.x, rest_offset.y, rest_offset.z]
}

/// World position of a point of a body with dofs `q` (12 values) and rest offset `x̄`.
#[inline]
pub fn point_position(q: &[f64], rest_offset: &Vector3<f64>) -> Vector3<f64> {
    let c = point_coefficients(rest_offset);
    let mut x = Vector3::zeros();
    for (k, ck) in c.iter().enumerate() {
        x += *ck * Vector3::new(q[3 * k], q[3 * k + 1], q[3 * k + 2]);
    }
    x
}

/// The body's translation `p` (its centre of mass).
#[inline]
pub fn translation(q: &[f64]) -> Vector3<f64> {
    Vector3::new(q[0], q[1], q[2])
}

/// The body's linear part `A` (columns a1, a2, a3).
#[inline]
pub fn linear_part(q: &[f64]) -> Matrix3<f64> {
    Matrix3::new(q[3], q[6], q[9], q[4], q[7], q[10], q[5], q[8], q[11])
}

/// The 12 dofs of a body at centre of mass `p` with linear part `A`.
pub fn dofs_from(p: &Vector3<f64>, a: &Matrix3<f64>) -> [f64; DOFS_PER_BODY] {
    let mut q = [0.0; DOFS_PER_BODY];
    q[..3].copy_from_slice(p.as_slice());
    q[3..].copy_from_slice(a.as_slice()); // nalgebra stores column-major: a1, a2, a3
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn position_is_p_plus_a_times_offset() {
        let a = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0) * 1.1;
        let p = Vector3::new(1.0, 2.0, 3.0);
        let q = dofs_from(&p, &a);
        let xbar = Vector3::new(0.3, -0.7, 2.0);
        assert!((point_position(&q, &xbar) - (p + a * xbar)).norm() < 1e-14);
        assert_eq!(linear_part(&q), a);
        assert_eq!(translation(&q), p);
    }
}
