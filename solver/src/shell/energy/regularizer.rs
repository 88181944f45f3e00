//! The weak regularizing elastic material of the macro-scale model (paper §3.4):
//! a plane-stress St. Venant–Kirchhoff membrane on the Green strain and a
//! Kirchhoff plate bending density on the shape operator. Both are quadratic
//! forms in the strain point, so their Hessians are constant and PSD.
//! Densities are energies per unit rest area (J/m²).

use nalgebra::{Matrix3, Vector3};

/// Isotropic elastic constants of the regularizer (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Regularizer {
    /// Young's modulus (Pa).
    pub young: f64,
    /// Poisson's ratio (dimensionless, in (−1, 0.5)).
    pub poisson: f64,
    /// Sheet thickness (m).
    pub thickness: f64,
}

/// A quadratic strain-space density `ψ(p) = ½ pᵀ C p`: value, gradient, Hessian.
#[derive(Clone, Copy, Debug)]
pub struct QuadraticDensity {
    /// `C` (J/m² per unit of p²).
    pub stiffness: Matrix3<f64>,
}

impl QuadraticDensity {
    /// `(ψ, ∇ψ)` at the strain point `p`.
    pub fn evaluate(&self, p: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let gradient = self.stiffness * p;
        (0.5 * p.dot(&gradient), gradient)
    }
}

impl Regularizer {
    /// Membrane density on `(Exx, Eyy, Exy)`: `ψ = h[μ E:E + ½λ* (tr E)²]` with the
    /// plane-stress `λ* = Eν/(1−ν²)` and `μ = E/(2(1+ν))`, `E:E = Exx²+Eyy²+2Exy²`.
    pub fn membrane(&self) -> QuadraticDensity {
        let mu = self.young / (2.0 * (1.0 + self.poisson));
        let lambda = self.young * self.poisson / (1.0 - self.poisson * self.poisson);
        let h = self.thickness;
        QuadraticDensity {
            stiffness: Matrix3::new(
                h * (2.0 * mu + lambda),
                h * lambda,
                0.0,
                h * lambda,
                h * (2.0 * mu + lambda),
                0.0,
                0.0,
                0.0,
                4.0 * h * mu,
            ),
        }
    }

    /// Bending density on `(κxx, κyy, κxy)`: Kirchhoff plate
    /// `ψ = ½D[ν (tr κ)² + (1−ν) κ:κ]` with `D = E h³/(12(1−ν²))` (N·m).
    pub fn bending(&self) -> QuadraticDensity {
        let nu = self.poisson;
        let d = self.young * self.thickness.powi(3) / (12.0 * (1.0 - nu * nu));
        QuadraticDensity { stiffness: Matrix3::new(d, d * nu, 0.0, d * nu, d, 0.0, 0.0, 0.0, 2.0 * d * (1.0 - nu)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniaxial_stress_gives_youngs_modulus_and_poisson_contraction() {
        let material = Regularizer { young: 1250.0, poisson: 0.4, thickness: 0.002 };
        let c = material.membrane().stiffness;
        // Small-strain uniaxial stress: σxx = E εxx, εyy = −ν εxx, σyy = 0.
        let strain = Vector3::new(1e-3, -0.4e-3, 0.0);
        let (_, stress) = material.membrane().evaluate(&strain);
        assert!((stress.x - 0.002 * 1250.0 * 1e-3).abs() < 1e-12);
        assert!(stress.y.abs() < 1e-12);
        // Pure shear: ∂ψ/∂Exy = 4hμ Exy, i.e. S12 = 2μh Exy.
        assert!((c[(2, 2)] - 4.0 * 0.002 * 1250.0 / 2.8).abs() < 1e-12);
        assert!(c.symmetric_eigen().eigenvalues.min() > 0.0);
    }

    #[test]
    fn cylindrical_bending_moment_is_d_times_curvature() {
        let material = Regularizer { young: 1250.0, poisson: 0.4, thickness: 0.002 };
        let d = 1250.0 * 0.002_f64.powi(3) / (12.0 * 0.84);
        let (energy, moment) = material.bending().evaluate(&Vector3::new(10.0, 0.0, 0.0));
        assert!((moment.x - d * 10.0).abs() < 1e-15);
        assert!((moment.y - 0.4 * d * 10.0).abs() < 1e-15);
        assert!((energy - 0.5 * d * 100.0).abs() < 1e-15);
    }
}
