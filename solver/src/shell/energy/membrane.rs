//! Linear-triangle membrane kinematics: Green strain in the material frame and
//! its derivatives, and the chain rule from a strain-space energy density to a
//! triangle's nodal gradient and PSD Hessian (paper §3.4).

use crate::shell::mesh::rest_state::TriangleRest;
use nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector3};

/// 9-vector over a triangle's node coordinates.
pub type Vec9 = SVector<f64, 9>;
/// 9×9 matrix over a triangle's node coordinates.
pub type Mat9 = SMatrix<f64, 9, 9>;

/// Green strain of one triangle and its Jacobian.
#[derive(Clone, Debug)]
pub struct MembraneStrain {
    /// `(Exx, Eyy, Exy)`, tensor components of `E = ½(FᵀF − I)` (dimensionless).
    pub strain: Vector3<f64>,
    /// ∂strain/∂x, 3×9 over the corners' coordinates.
    pub jacobian: SMatrix<f64, 3, 9>,
}

/// The 3×2 deformation gradient `F = Σ_v x_v β_vᵀ` (material frame → world).
fn deformation_gradient(x: &[Vector3<f64>; 3], rest: &TriangleRest) -> SMatrix<f64, 3, 2> {
    let mut f = SMatrix::<f64, 3, 2>::zeros();
    for (p, beta) in x.iter().zip(&rest.shape_gradients) {
        f += p * beta.transpose();
    }
    f
}

/// Green strain `E = ½(FᵀF − I)` of the triangle with world corners `x` (m).
pub fn membrane_strain(x: &[Vector3<f64>; 3], rest: &TriangleRest) -> MembraneStrain {
    let f = deformation_gradient(x, rest);
    let (f0, f1): (Vector3<f64>, Vector3<f64>) = (f.column(0).into(), f.column(1).into());
    let strain = Vector3::new(0.5 * (f0.dot(&f0) - 1.0), 0.5 * (f1.dot(&f1) - 1.0), 0.5 * f0.dot(&f1));
    let mut jacobian = SMatrix::<f64, 3, 9>::zeros();
    for (v, beta) in rest.shape_gradients.iter().enumerate() {
        // ∂E_ab/∂x_v = ½(F_a β_vb + F_b β_va).
        for k in 0..3 {
            jacobian[(0, 3 * v + k)] = f0[k] * beta.x;
            jacobian[(1, 3 * v + k)] = f1[k] * beta.y;
            jacobian[(2, 3 * v + k)] = 0.5 * (f0[k] * beta.y + f1[k] * beta.x);
        }
    }
    MembraneStrain { strain, jacobian }
}

/// The projection of a symmetric 2×2 matrix onto the PSD cone, `Σ max(λ, 0) v vᵀ`,
/// in closed form: with eigenvalues `λ± = (a + c)/2 ± √(((a − c)/2)² + b²)`,
/// it is S itself when `λ− ≥ 0`, zero when `λ+ ≤ 0`, and otherwise
/// `λ+ v₊v₊ᵀ = λ+ (S − λ− I)/(λ+ − λ−)` (the spectral projector of a 2×2 matrix).
pub fn psd_part(s: &Matrix2<f64>) -> Matrix2<f64> {
    let (mean, half_gap) = (0.5 * (s[(0, 0)] + s[(1, 1)]), 0.5 * (s[(0, 0)] - s[(1, 1)]));
    // √ of the sum of squares (libm's overflow-safe `hypot` is 3× slower; stresses are far from overflow).
    let radius = (half_gap * half_gap + s[(0, 1)] * s[(0, 1)]).sqrt();
    let (upper, lower) = (mean + radius, mean - radius);
    if lower >= 0.0 {
        *s
    } else if upper <= 0.0 {
        Matrix2::zeros()
    } else {
        (s - Matrix2::identity() * lower) * (upper / (upper - lower))
    }
}

/// Nodal gradient and PSD Hessian of `Ā·ψ(E(x))` given `∇ψ` and a PSD `∇²ψ` at
/// the triangle's strain point.
///
/// Hessian: `Ā[Jᵀ ∇²ψ J + (β_uᵀ S⁺ β_v) I₃]`, where `S` is the 2×2 stress tensor
/// with `S : dE = ∇ψ · dE` and `S⁺` its projection onto PSD matrices (the
/// geometric-stiffness term `Σ_c ∂ψ/∂E_c ∂²E_c/∂x²` is exactly `(β_uᵀ S β_v) I₃`
/// because E is quadratic in x). Exact whenever S is PSD (tension).
pub fn membrane_gradient_hessian(
    strain: &MembraneStrain,
    rest: &TriangleRest,
    density_gradient: &Vector3<f64>,
    density_hessian: &Matrix3<f64>,
) -> (Vec9, Mat9) {
    let j = &strain.jacobian;
    let gradient = j.transpose() * density_gradient * rest.area;
    let mut hessian = j.transpose() * density_hessian * j * rest.area;
    let stress =
        Matrix2::new(density_gradient.x, 0.5 * density_gradient.z, 0.5 * density_gradient.z, density_gradient.y);
    let clamped = psd_part(&stress);
    for u in 0..3 {
        for v in 0..3 {
            let coupling = rest.area * rest.shape_gradients[u].dot(&(clamped * rest.shape_gradients[v]));
            for k in 0..3 {
                hessian[(3 * u + k, 3 * v + k)] += coupling;
            }
        }
    }
    (gradient, hessian)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::mesh::rest_state::triangle_rest_states;
    use crate::shell::mesh::sheet::SheetMesh;

    fn setup() -> (TriangleRest, [Vector3<f64>; 3]) {
        let sheet = SheetMesh::rectangle(0.02, 0.01, 1, 1).unwrap();
        let rest = triangle_rest_states(&sheet, 0.3).remove(0);
        let t = sheet.triangles[0];
        let x = [
            sheet.nodes[t[0]] * 1.2 + Vector3::new(0.0, 0.0, 0.001),
            sheet.nodes[t[1]] * 1.1 + Vector3::new(0.0005, 0.0, -0.002),
            sheet.nodes[t[2]] * 1.3 + Vector3::new(0.0, 0.001, 0.0),
        ];
        (rest, x)
    }

    fn perturbed(x: &[Vector3<f64>; 3], k: usize, h: f64) -> [Vector3<f64>; 3] {
        let mut y = *x;
        y[k / 3][k % 3] += h;
        y
    }

    #[test]
    fn rigid_motion_has_zero_strain_and_uniform_stretch_is_exact() {
        let sheet = SheetMesh::rectangle(1.0, 1.0, 1, 1).unwrap();
        let rest = triangle_rest_states(&sheet, 0.0).remove(0);
        let t = sheet.triangles[0];
        let rotation = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 1.1);
        let x = [0, 1, 2].map(|k| rotation * sheet.nodes[t[k]] + Vector3::new(1.0, 2.0, 3.0));
        assert!(membrane_strain(&x, &rest).strain.norm() < 1e-14);
        let stretched = [0, 1, 2].map(|k| {
            let p = sheet.nodes[t[k]];
            Vector3::new(1.5 * p.x, p.y, 0.0)
        });
        let e = membrane_strain(&stretched, &rest).strain;
        assert!((e - Vector3::new(0.5 * (2.25 - 1.0), 0.0, 0.0)).norm() < 1e-14);
    }

    #[test]
    fn psd_part_matches_the_eigen_decomposition() {
        let reference = |m: &Matrix2<f64>| {
            let eigen = m.symmetric_eigen();
            let mut clamped = Matrix2::zeros();
            for (value, vector) in eigen.eigenvalues.iter().zip(eigen.eigenvectors.column_iter()) {
                clamped += vector * vector.transpose() * value.max(0.0);
            }
            clamped
        };
        let mut signs = [0; 3];
        for n in 0..2000 {
            let s = n as f64;
            let m = Matrix2::new(
                (s * 0.618_034).fract() * 2.0 - 1.0,
                (s * 0.414_214).fract() - 0.5,
                (s * 0.414_214).fract() - 0.5,
                (s * 0.732_051).fract() * 2.0 - 1.0,
            ) * 10f64.powi(n % 7 - 3);
            let eigenvalues = m.symmetric_eigenvalues();
            signs[usize::from(eigenvalues.min() > 0.0) + usize::from(eigenvalues.max() > 0.0)] += 1;
            let got = psd_part(&m);
            assert!((got - reference(&m)).norm() <= 1e-14 * m.norm(), "{m}: {got} vs {}", reference(&m));
            assert_eq!(got, got.transpose());
        }
        // Definite, indefinite and negative matrices all occur.
        assert!(signs.iter().all(|&count| count > 200), "{signs:?}");
        assert_eq!(psd_part(&Matrix2::zeros()), Matrix2::zeros());
        assert_eq!(psd_part(&Matrix2::identity()), Matrix2::identity());
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let (rest, x) = setup();
        let m = membrane_strain(&x, &rest);
        let h = 1e-8;
        for k in 0..9 {
            let fd = (membrane_strain(&perturbed(&x, k, h), &rest).strain
                - membrane_strain(&perturbed(&x, k, -h), &rest).strain)
                / (2.0 * h);
            for c in 0..3 {
                assert!((fd[c] - m.jacobian[(c, k)]).abs() < 1e-6 * (1.0 + fd[c].abs()));
            }
        }
    }

    #[test]
    fn quadratic_density_gradient_and_hessian_match_finite_differences_in_tension() {
        // ψ = ½ εᵀCε + gᵀε with C PSD: the chained Hessian is exact while S is PSD.
        let (rest, x) = setup();
        let c = Matrix3::new(3.0, 1.0, 0.0, 1.0, 2.0, 0.5, 0.0, 0.5, 4.0);
        let energy = |y: &[Vector3<f64>; 3]| {
            let e = membrane_strain(y, &rest).strain;
            rest.area * 0.5 * e.dot(&(c * e))
        };
        let gradient_at = |y: &[Vector3<f64>; 3]| {
            let m = membrane_strain(y, &rest);
            membrane_gradient_hessian(&m, &rest, &(c * m.strain), &c)
        };
        let m = membrane_strain(&x, &rest);
        let stress = c * m.strain;
        assert!(stress.x > 0.0 && stress.y > 0.0 && stress.x * stress.y > 0.25 * stress.z * stress.z);
        let (g, hess) = gradient_at(&x);
        let h = 1e-7;
        for k in 0..9 {
            let fd = (energy(&perturbed(&x, k, h)) - energy(&perturbed(&x, k, -h))) / (2.0 * h);
            assert!((fd - g[k]).abs() < 1e-7 * (1.0 + g.abs().max()), "gradient {k}");
            let column = (gradient_at(&perturbed(&x, k, h)).0 - gradient_at(&perturbed(&x, k, -h)).0) / (2.0 * h);
            for r in 0..9 {
                assert!((column[r] - hess[(r, k)]).abs() < 1e-6 * (1.0 + hess.abs().max()), "hessian ({r},{k})");
            }
        }
    }

    #[test]
    fn hessian_stays_psd_in_compression() {
        let (rest, x) = setup();
        let compressed = x.map(|p| p * 0.5);
        let m = membrane_strain(&compressed, &rest);
        let c = Matrix3::new(3.0, 1.0, 0.0, 1.0, 3.0, 0.0, 0.0, 0.0, 4.0);
        let (_, hess) = membrane_gradient_hessian(&m, &rest, &(c * m.strain), &c);
        let smallest = hess.symmetric_eigen().eigenvalues.min();
        assert!(smallest > -1e-12 * hess.norm(), "smallest eigenvalue {smallest}");
    }
}
