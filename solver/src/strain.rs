//! Conversions between principal-frame deformations and canonical strain-space
//! coordinates (paper §3.3).
//!
//! Frames: the material frame is the sheet's xy plane. A test direction θ (radians,
//! counter-clockwise from +x) defines the principal axis `dp = (cos θ, sin θ)` and the
//! orthogonal axis `do = (−sin θ, cos θ)`.
//!
//! Strain-space coordinates are tensor components in the material frame:
//! - in-plane: Green strain `(Exx, Eyy, Exy)`, dimensionless, with `Exy` the tensor
//!   (not engineering) shear component;
//! - bending: curvature `(κxx, κyy, κxy)` in 1/mm, the Hessian of the surface height:
//!   `z = A x² + B y² + C xy` has `(κxx, κyy, κxy) = (2A, 2B, C)`, positive when the
//!   surface curves toward +z.

use nalgebra::{Matrix2, Vector3};

/// Why a strain-space point has no principal-frame representation.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StrainError {
    /// A component is NaN or infinite; names the component.
    #[error("strain component {0} is not finite")]
    NotFinite(&'static str),
    /// A principal Green strain is ≤ −1/2, so no real stretch gives it.
    #[error("principal Green strain {0} is ≤ −1/2, which no real stretch produces (λ² = 1 + 2E)")]
    NoRealStretch(f64),
}

/// A principal-frame in-plane deformation: stretch `lambda_p` along `dp(theta)` and
/// `lambda_o` along `do(theta)`, zero shear in that frame. `theta` in radians in [0, π).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipalStretches {
    /// Principal direction θ (radians in [0, π)).
    pub theta: f64,
    /// Stretch along `dp(theta)`.
    pub lambda_p: f64,
    /// Stretch along `do(theta)`.
    pub lambda_o: f64,
}

/// Principal curvatures (1/mm): `kappa_p` along `dp(theta)`, `kappa_o` along `do(theta)`.
/// `theta` in radians in [0, π).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipalCurvatures {
    /// Principal direction θ (radians in [0, π)).
    pub theta: f64,
    /// Curvature along `dp(theta)` (1/mm).
    pub kappa_p: f64,
    /// Curvature along `do(theta)` (1/mm).
    pub kappa_o: f64,
}

/// The symmetric tensor `R diag(p, o) Rᵀ` with `R = [dp do]`, as (xx, yy, xy).
fn rotate_diagonal(theta: f64, p: f64, o: f64) -> Vector3<f64> {
    let (s, c) = theta.sin_cos();
    Vector3::new(c * c * p + s * s * o, s * s * p + c * c * o, c * s * (p - o))
}

/// Eigen-decomposition of the symmetric tensor (xx, yy, xy): the angle in [0, π) of
/// the eigenvector of the larger eigenvalue, then the larger and the smaller
/// eigenvalue. An isotropic tensor has angle 0.
fn principal_axes(tensor: &Vector3<f64>) -> (f64, f64, f64) {
    let (xx, yy, xy) = (tensor.x, tensor.y, tensor.z);
    let mean = 0.5 * (xx + yy);
    let radius = (0.25 * (xx - yy) * (xx - yy) + xy * xy).sqrt();
    // Mohr's circle: tan 2θ = 2 xy / (xx − yy) for the larger eigenvalue.
    let mut theta = 0.5 * (2.0 * xy).atan2(xx - yy);
    if theta < 0.0 {
        theta += std::f64::consts::PI;
    }
    if theta >= std::f64::consts::PI {
        theta -= std::f64::consts::PI;
    }
    (theta, mean + radius, mean - radius)
}

fn check_finite(tensor: &Vector3<f64>, names: [&'static str; 3]) -> Result<(), StrainError> {
    for (value, name) in tensor.iter().zip(names) {
        if !value.is_finite() {
            return Err(StrainError::NotFinite(name));
        }
    }
    Ok(())
}

/// Green strain `(Exx, Eyy, Exy)` (dimensionless, material frame) of the deformation
/// `F = λp·dp dpᵀ + λo·do doᵀ` (paper eq. 2): `E = ½(FᵀF − I)`.
pub fn green_strain(theta: f64, lambda_p: f64, lambda_o: f64) -> Vector3<f64> {
    // F is symmetric with eigenvalues λp, λo, so FᵀF = R diag(λp², λo²) Rᵀ.
    rotate_diagonal(theta, 0.5 * (lambda_p * lambda_p - 1.0), 0.5 * (lambda_o * lambda_o - 1.0))
}

/// Curvature tensor `(κxx, κyy, κxy)` (1/mm, material frame) with principal curvature
/// `kappa_p` along `dp(theta)` and `kappa_o` along `do(theta)`: `R diag(κp, κo) Rᵀ`
/// (paper §3.3, reparameterised paraboloid with C' = 0).
pub fn curvature_tensor(theta: f64, kappa_p: f64, kappa_o: f64) -> Vector3<f64> {
    rotate_diagonal(theta, kappa_p, kappa_o)
}

/// The inverse of [`green_strain`]: the zero-shear principal frame of a Green strain
/// `(Exx, Eyy, Exy)`, with `lambda_p ≥ lambda_o` (λ = √(1 + 2E) per principal value).
pub fn principal_from_green_strain(strain: &Vector3<f64>) -> Result<PrincipalStretches, StrainError> {
    check_finite(strain, ["Exx", "Eyy", "Exy"])?;
    let (theta, larger, smaller) = principal_axes(strain);
    if 1.0 + 2.0 * smaller <= 0.0 {
        return Err(StrainError::NoRealStretch(smaller));
    }
    Ok(PrincipalStretches { theta, lambda_p: (1.0 + 2.0 * larger).sqrt(), lambda_o: (1.0 + 2.0 * smaller).sqrt() })
}

/// The inverse of [`curvature_tensor`]: principal curvatures of `(κxx, κyy, κxy)` with
/// `kappa_p ≥ kappa_o`.
pub fn principal_from_curvature(curvature: &Vector3<f64>) -> Result<PrincipalCurvatures, StrainError> {
    check_finite(curvature, ["kxx", "kyy", "kxy"])?;
    let (theta, kappa_p, kappa_o) = principal_axes(curvature);
    Ok(PrincipalCurvatures { theta, kappa_p, kappa_o })
}

/// The 2×2 tensor of strain-space components (xx, yy, xy).
pub fn tensor_matrix(components: &Vector3<f64>) -> Matrix2<f64> {
    Matrix2::new(components.x, components.z, components.z, components.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;
    use std::f64::consts::PI;

    fn close(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
        (a - b).norm() < 1e-13
    }

    /// E computed directly from its definition, E = ½(FᵀF − I).
    fn green_by_definition(theta: f64, lp: f64, lo: f64) -> Vector3<f64> {
        let dp = nalgebra::Vector2::new(theta.cos(), theta.sin());
        let d_o = nalgebra::Vector2::new(-theta.sin(), theta.cos());
        let f = lp * dp * dp.transpose() + lo * d_o * d_o.transpose();
        let e = 0.5 * (f.transpose() * f - Matrix2::identity());
        Vector3::new(e[(0, 0)], e[(1, 1)], e[(0, 1)])
    }

    #[test]
    fn green_strain_hand_cases() {
        // θ = 0: stretch 1.2 along x, 0.9 along y.
        let e = green_strain(0.0, 1.2, 0.9);
        assert!(close(&e, &Vector3::new(0.5 * (1.44 - 1.0), 0.5 * (0.81 - 1.0), 0.0)));
        // θ = 90°: the principal axis is y.
        let e = green_strain(0.5 * PI, 1.2, 0.9);
        assert!(close(&e, &Vector3::new(0.5 * (0.81 - 1.0), 0.5 * (1.44 - 1.0), 0.0)));
        // θ = 30°, λp = 1.1, λo = 1: Ep = 0.105; Exx = Ep cos², Eyy = Ep sin², Exy = Ep cos sin.
        let e = green_strain(PI / 6.0, 1.1, 1.0);
        let ep = 0.105;
        assert!(close(&e, &Vector3::new(ep * 0.75, ep * 0.25, ep * 3f64.sqrt() / 4.0)));
        // θ = 135°: dp = (−1, 1)/√2, so Exx = Eyy = (Ep + Eo)/2 and Exy = −(Ep − Eo)/2.
        let e = green_strain(0.75 * PI, 1.2, 0.9);
        let (ep, eo) = (0.22, -0.095);
        assert!(close(&e, &Vector3::new(0.5 * (ep + eo), 0.5 * (ep + eo), -0.5 * (ep - eo))));
    }

    #[test]
    fn green_strain_matches_its_definition() {
        for &theta in &[0.0, 0.3, PI / 6.0, 0.5 * PI, 0.75 * PI, 3.0] {
            for &(lp, lo) in &[(1.2, 0.9), (0.8, 1.05), (1.0, 1.0)] {
                assert!(close(&green_strain(theta, lp, lo), &green_by_definition(theta, lp, lo)));
            }
        }
    }

    #[test]
    fn curvature_hand_cases() {
        // Cylinder z = x²/2 · κ bending about y: θ = 0 gives κxx = κ.
        assert!(close(&curvature_tensor(0.0, 0.1, 0.0), &Vector3::new(0.1, 0.0, 0.0)));
        assert!(close(&curvature_tensor(0.5 * PI, 0.1, -0.05), &Vector3::new(-0.05, 0.1, 0.0)));
        // θ = 30°: κxx = ¾κp + ¼κo, κyy = ¼κp + ¾κo, κxy = (√3/4)(κp − κo).
        let k = curvature_tensor(PI / 6.0, 0.2, -0.1);
        assert!(close(&k, &Vector3::new(0.125, -0.025, 3f64.sqrt() / 4.0 * 0.3)));
        // θ = 135°, κp = −κo = κ: the saddle z = −κ xy, i.e. C = κxy = −κ.
        let k = curvature_tensor(0.75 * PI, 0.1, -0.1);
        assert!(close(&k, &Vector3::new(0.0, 0.0, -0.1)));
    }

    #[test]
    fn curvature_is_the_height_hessian() {
        // z = A x² + B y² + C xy along the direction d has second derivative dᵀ K d,
        // with K = [[2A, C], [C, 2B]]; the principal direction carries κp.
        let (theta, kp, ko) = (1.1, 0.07, -0.02);
        let k = tensor_matrix(&curvature_tensor(theta, kp, ko));
        let dp = nalgebra::Vector2::new(theta.cos(), theta.sin());
        let d_o = nalgebra::Vector2::new(-theta.sin(), theta.cos());
        assert!(((dp.transpose() * k * dp)[0] - kp).abs() < 1e-15);
        assert!(((d_o.transpose() * k * d_o)[0] - ko).abs() < 1e-15);
        assert!((dp.transpose() * k * d_o)[0].abs() < 1e-15);
    }

    #[test]
    fn principal_round_trips() {
        for &theta in &[0.0, PI / 6.0, 0.5 * PI, 0.75 * PI, 2.9] {
            let p = principal_from_green_strain(&green_strain(theta, 1.15, 0.92)).unwrap();
            assert!((p.theta - theta).abs() < 1e-12, "{} vs {theta}", p.theta);
            assert!((p.lambda_p - 1.15).abs() < 1e-12 && (p.lambda_o - 0.92).abs() < 1e-12);
            let c = principal_from_curvature(&curvature_tensor(theta, 0.3, -0.2)).unwrap();
            assert!((c.theta - theta).abs() < 1e-12);
            assert!((c.kappa_p - 0.3).abs() < 1e-14 && (c.kappa_o + 0.2).abs() < 1e-14);
        }
        // The smaller value given first: the principal frame turns by 90°.
        let p = principal_from_green_strain(&green_strain(PI / 6.0, 0.9, 1.1)).unwrap();
        assert!((p.theta - (PI / 6.0 + 0.5 * PI)).abs() < 1e-12);
        assert!((p.lambda_p - 1.1).abs() < 1e-12 && (p.lambda_o - 0.9).abs() < 1e-12);
        // Forward again from any strain point.
        let e = Vector3::new(0.03, -0.02, 0.015);
        let p = principal_from_green_strain(&e).unwrap();
        assert!(close(&green_strain(p.theta, p.lambda_p, p.lambda_o), &e));
    }

    #[test]
    fn principal_errors() {
        assert_eq!(principal_from_green_strain(&Vector3::new(0.0, f64::NAN, 0.0)), Err(StrainError::NotFinite("Eyy")));
        assert_eq!(principal_from_green_strain(&Vector3::new(-0.6, 0.0, 0.0)), Err(StrainError::NoRealStretch(-0.6)));
        assert_eq!(
            principal_from_curvature(&Vector3::new(0.0, 0.0, f64::INFINITY)),
            Err(StrainError::NotFinite("kxy"))
        );
    }
}
