//! The unilateral strain-space limit penalty of paper eq. 5,
//! `E_ss = k·d̂³` per unit rest area for d̂ > 0, else 0, where d̂ = d/D is the
//! signed distance outside the boundary divided by the boundary's bounding-box
//! diagonal D. C² at d̂ = 0; the Hessian in strain space is exact.
//! `k` here is in SI (J/m²); see [`crate::shell::limits::units`].

use crate::shell::limits::strain_boundary::SignedDistance;
use nalgebra::{Matrix3, Vector3};

/// Penalty density at a strain point: value, gradient and Hessian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PenaltyDensity {
    /// `k d̂³` (J/m²).
    pub value: f64,
    /// `3k d̂² ∇d / D`.
    pub gradient: Vector3<f64>,
    /// The exact Hessian `6k d̂ ∇d∇dᵀ / D² + 3k d̂² ∇²d / D` (d̂ > 0; zero
    /// inside): the Gauss–Newton term plus the distance field's
    /// own curvature (for a mesh zero near a face, PSD near an edge or vertex,
    /// so PSD; a spline's may have a negative eigenvalue, see
    /// [`StrainBoundary::smoothed`](crate::shell::limits::strain_boundary::StrainBoundary::smoothed)).
    /// It vanishes continuously at d̂ = 0 (the penalty is C²); Newton's line
    /// search, not a stiffness floor, stops steps that cross a limit too far.
    pub hessian: Matrix3<f64>,
    /// d̂, the normalized signed distance; inside, an upper bound (< 0).
    pub normalized_distance: f64,
}

/// The penalty density of the strain point `p` against `boundary` with stiffness `k` (J/m²);
/// the model evaluates it through [`penalty_from_distance`] with reused distances.
#[cfg(test)]
pub fn limit_penalty(
    boundary: &crate::shell::limits::strain_boundary::StrainBoundary,
    k: f64,
    p: &Vector3<f64>,
) -> PenaltyDensity {
    penalty_from_distance(&boundary.signed_distance_bound(p), boundary.diagonal(), k)
}

/// The penalty density from a strain point's signed distance `signed` (as
/// [`StrainBoundary::signed_distance_bound`](crate::shell::limits::strain_boundary::StrainBoundary::signed_distance_bound) gives it) to a boundary whose
/// bounding-box diagonal is `diagonal` (strain-space units), with stiffness `k` (J/m²).
pub fn penalty_from_distance(signed: &SignedDistance, diagonal: f64, k: f64) -> PenaltyDensity {
    let d = signed.distance / diagonal;
    if d <= 0.0 {
        return PenaltyDensity {
            value: 0.0,
            gradient: Vector3::zeros(),
            hessian: Matrix3::zeros(),
            normalized_distance: d,
        };
    }
    // Paper eq. 5 with d̂ = d/D: E = k d̂³, ∇E = 3k d̂² ∇d/D, ∇²E = 6k d̂ ∇d∇dᵀ/D² + 3k d̂² ∇²d/D.
    let direction = signed.gradient / diagonal;
    PenaltyDensity {
        value: k * d.powi(3),
        gradient: direction * (3.0 * k * d * d),
        hessian: direction * direction.transpose() * (6.0 * k * d) + signed.hessian * (3.0 * k * d * d / diagonal),
        normalized_distance: d,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::limits::boundary_shapes::box_mesh;
    use crate::shell::limits::strain_boundary::StrainBoundary;

    #[test]
    fn zero_inside_and_cubic_outside() {
        let b = StrainBoundary::stretch_from_mesh(&box_mesh(Vector3::repeat(-0.1), Vector3::repeat(0.1))).unwrap();
        let inside = limit_penalty(&b, 5.0, &Vector3::new(0.05, 0.0, 0.0));
        assert_eq!(inside.value, 0.0);
        assert!(inside.normalized_distance < 0.0);
        let p = Vector3::new(0.13, 0.02, -0.01);
        let out = limit_penalty(&b, 5.0, &p);
        let d = 0.03 / b.diagonal();
        assert!((out.value - 5.0 * d.powi(3)).abs() < 1e-15);
        assert!((out.normalized_distance - d).abs() < 1e-14);
    }

    #[test]
    fn gradient_and_hessian_match_finite_differences_on_a_face() {
        let b = StrainBoundary::stretch_from_mesh(&box_mesh(Vector3::repeat(-0.1), Vector3::repeat(0.1))).unwrap();
        let k = 1e4;
        let p = Vector3::new(0.02, 0.16, -0.03);
        let at = limit_penalty(&b, k, &p);
        let h = 1e-7;
        for j in 0..3 {
            let mut e = Vector3::zeros();
            e[j] = h;
            let plus = limit_penalty(&b, k, &(p + e));
            let minus = limit_penalty(&b, k, &(p - e));
            let fd = (plus.value - minus.value) / (2.0 * h);
            assert!((fd - at.gradient[j]).abs() < 1e-6 * at.gradient.norm());
            let column = (plus.gradient - minus.gradient) / (2.0 * h);
            for i in 0..3 {
                assert!((column[i] - at.hessian[(i, j)]).abs() < 1e-5 * at.hessian.norm());
            }
        }
    }

    #[test]
    fn hessian_is_exact_near_an_edge_and_vanishes_at_the_limit() {
        let b = StrainBoundary::stretch_from_mesh(&box_mesh(Vector3::repeat(-0.1), Vector3::repeat(0.1))).unwrap();
        let k = 1e4;
        // Closest feature: the box edge x = y = 0.1, so ∇²d ≠ 0.
        let p = Vector3::new(0.13, 0.12, 0.02);
        let at = limit_penalty(&b, k, &p);
        let h = 1e-7;
        for j in 0..3 {
            let mut e = Vector3::zeros();
            e[j] = h;
            let column =
                (limit_penalty(&b, k, &(p + e)).gradient - limit_penalty(&b, k, &(p - e)).gradient) / (2.0 * h);
            for i in 0..3 {
                assert!((column[i] - at.hessian[(i, j)]).abs() < 1e-5 * at.hessian.norm(), "({i},{j})");
            }
        }
        // C² at d = 0: the Hessian shrinks linearly with the violation, and is zero inside.
        let near = limit_penalty(&b, k, &Vector3::new(0.1 + 1e-9, 0.0, 0.0)).hessian.norm();
        let far = limit_penalty(&b, k, &Vector3::new(0.1 + 1e-6, 0.0, 0.0)).hessian.norm();
        assert!((far / near - 1e3).abs() < 1.0, "{near} {far}");
        assert_eq!(limit_penalty(&b, k, &Vector3::new(0.1 - 1e-9, 0.0, 0.0)).hessian, Matrix3::zeros());
    }
}
