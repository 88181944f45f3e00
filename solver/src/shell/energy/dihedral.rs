//! Signed dihedral angle of a hinge (two triangles sharing an edge): value and
//! gradient with respect to the hinge's four vertices.
//!
//! Hinge layout: `x[0]`, `x[1]` span the shared edge in the counter-clockwise
//! order of triangle A = (x0, x1, x2); triangle B = (x1, x0, x3) holds the other
//! side. With `e = x1 − x0`, `a = x2 − x0`, `b = x3 − x0`, the face normals are
//! `nA = e × a` and `nB = b × e`, and the angle between them is
//! `θ = atan2(|e| · det(e, a, b), nA · nB)` (Bridson et al. 2003, eq. 1, with
//! Binet–Cauchy `nA·nB = (e·b)(a·e) − (e·e)(a·b)` and `nA × nB = −det(e,a,b) e`).
//! Sign convention: θ > 0 when the hinge folds toward the +normal side (a valley
//! seen from the side the normals point to), θ = 0 when flat. The angle is a
//! property of the edge: it is the same seen from A or from B.
//! Units: radians; derivatives per unit of the positions' length.

use nalgebra::{SVector, Vector3};
use std::ops::SubAssign;

/// 12-vector over the hinge's vertex coordinates `(x0, x1, x2, x3)`.
pub type Vec12 = SVector<f64, 12>;
type Vec9 = SVector<f64, 9>;

/// Dihedral angle of a hinge with its gradient.
#[derive(Clone, Debug)]
pub struct HingeAngle {
    /// Signed angle θ in radians (see the module documentation for the sign).
    pub theta: f64,
    /// ∂θ/∂x over `(x0, x1, x2, x3)`.
    pub gradient: Vec12,
}

/// The signed dihedral angle θ of the hinge `x` (radians).
pub fn dihedral_angle(x: &[Vector3<f64>; 4]) -> f64 {
    let (e, a, b) = (x[1] - x[0], x[2] - x[0], x[3] - x[0]);
    let s = e.norm() * e.dot(&a.cross(&b));
    let c = e.dot(&b) * a.dot(&e) - e.dot(&e) * a.dot(&b);
    s.atan2(c)
}

fn stack(e: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> Vec9 {
    let mut v = Vec9::zeros();
    v.fixed_rows_mut::<3>(0).copy_from(e);
    v.fixed_rows_mut::<3>(3).copy_from(a);
    v.fixed_rows_mut::<3>(6).copy_from(b);
    v
}

/// θ with its gradient. Degenerate hinges (zero-length edge or a collapsed
/// face, where θ is undefined) return `None`.
pub fn dihedral_angle_gradient(x: &[Vector3<f64>; 4]) -> Option<HingeAngle> {
    let (e, a, b) = (x[1] - x[0], x[2] - x[0], x[3] - x[0]);
    let length = e.norm();
    if length <= 0.0 {
        return None;
    }
    // In y = (e, a, b) ∈ R⁹: D = det(e, a, b) = e·(a × b), L = |e|, s = L·D,
    // c = (e·b)(a·e) − (e·e)(a·b).
    let det = e.dot(&a.cross(&b));
    let grad_det = stack(&a.cross(&b), &b.cross(&e), &e.cross(&a));
    let grad_len = stack(&(e / length), &Vector3::zeros(), &Vector3::zeros());
    let s = length * det;
    let grad_s = grad_len * det + grad_det * length;
    let (eb, ae, ee, ab) = (e.dot(&b), a.dot(&e), e.dot(&e), a.dot(&b));
    let c = eb * ae - ee * ab;
    let grad_c = stack(&(b * ae + a * eb - e * (2.0 * ab)), &(e * eb - b * ee), &(e * ae - a * ee));
    // θ = atan2(s, c): ∇θ = (c∇s − s∇c)/(s² + c²).
    let r2 = s * s + c * c;
    if r2 <= 0.0 || !r2.is_finite() {
        return None;
    }
    let g = (grad_s * c - grad_c * s) / r2;
    // Map y = M x with e = x1 − x0, a = x2 − x0, b = x3 − x0.
    let mut gradient = Vec12::zeros();
    for k in 0..3 {
        let block: Vector3<f64> = g.fixed_rows::<3>(3 * k).into();
        gradient.fixed_rows_mut::<3>(0).sub_assign(&block);
        gradient.fixed_rows_mut::<3>(3 * (k + 1)).copy_from(&block);
    }
    Some(HingeAngle { theta: s.atan2(c), gradient })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hinge(lift: f64) -> [Vector3<f64>; 4] {
        [
            Vector3::new(0.1, -0.05, 0.02),
            Vector3::new(1.05, 0.1, -0.03),
            Vector3::new(0.4, 0.9, 0.1 + 0.3 * lift),
            Vector3::new(0.6, -0.8, 0.05 + lift),
        ]
    }

    fn flatten(x: &[Vector3<f64>; 4]) -> Vec12 {
        Vec12::from_iterator(x.iter().flat_map(|p| p.iter().copied()))
    }

    fn unflatten(v: &Vec12) -> [Vector3<f64>; 4] {
        std::array::from_fn(|i| Vector3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]))
    }

    #[test]
    fn valley_fold_is_positive_and_flat_is_zero() {
        let flat = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, -1.0, 0.0),
        ];
        assert!(dihedral_angle(&flat).abs() < 1e-15);
        // Lift x3 by tan(0.3) over unit distance: folding toward +z by 0.3 rad.
        let mut valley = flat;
        valley[3].z = 0.3_f64.tan();
        assert!((dihedral_angle(&valley) - 0.3).abs() < 1e-12);
        valley[3].z = -0.3_f64.tan();
        assert!((dihedral_angle(&valley) + 0.3).abs() < 1e-12);
    }

    #[test]
    fn angle_is_the_same_from_either_face() {
        let x = hinge(0.4);
        let other_side = [x[1], x[0], x[3], x[2]];
        assert!((dihedral_angle(&x) - dihedral_angle(&other_side)).abs() < 1e-13);
    }

    #[test]
    fn gradient_matches_finite_differences() {
        for lift in [-0.7, 0.0, 0.35, 1.2] {
            let x = hinge(lift);
            let d = dihedral_angle_gradient(&x).unwrap();
            assert!((d.theta - dihedral_angle(&x)).abs() < 1e-15);
            let x0 = flatten(&x);
            let h = 1e-6;
            for k in 0..12 {
                let mut plus = x0;
                let mut minus = x0;
                plus[k] += h;
                minus[k] -= h;
                let fd = (dihedral_angle(&unflatten(&plus)) - dihedral_angle(&unflatten(&minus))) / (2.0 * h);
                assert!((fd - d.gradient[k]).abs() < 1e-8, "gradient {k}: {fd} vs {}", d.gradient[k]);
            }
            // Rigid translations leave θ unchanged: the four 3-blocks sum to zero.
            let sum: Vector3<f64> =
                (0..4).map(|v| Vector3::new(d.gradient[3 * v], d.gradient[3 * v + 1], d.gradient[3 * v + 2])).sum();
            assert!(sum.norm() < 1e-12);
        }
    }

    #[test]
    fn degenerate_hinge_is_rejected() {
        let mut x = hinge(0.2);
        x[1] = x[0];
        assert!(dihedral_angle_gradient(&x).is_none());
    }
}
