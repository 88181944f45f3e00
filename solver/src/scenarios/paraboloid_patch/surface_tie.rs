//! The surface tie of the bending test: each body's centre is drawn to the target surface
//! (paper §3.2, eq. 4, which "encourages" the curvature rather than enforcing it) by
//! `Σ_b ½k·Q_b²`, with `Q` the closed quadric of [`super::bent_surface`] at the body's
//! offset from its rest centre. Rotations and motion along the surface stay free.

use super::bent_surface::surface_residual;
use super::jet::Jet;
use crate::bodies::affine::DOFS_PER_BODY;
use crate::contact::project_to_psd;
use nalgebra::{DMatrix, DVector, Vector2};

/// The tie of all bodies of a patch.
pub(super) struct SurfaceTie {
    /// Principal direction dp.
    pub dp: Vector2<f64>,
    /// Orthogonal direction do.
    pub dor: Vector2<f64>,
    /// In-plane centre of the patch (the surface's apex), world (mm).
    pub center: Vector2<f64>,
    /// Rest height z̄_b of each body's centre (mm).
    pub rest_heights: Vec<f64>,
    /// k (N/mm).
    pub stiffness: f64,
    /// Index of κp in the dof vector (κo follows it).
    pub kappa_dof: usize,
    pub project_hessians: bool,
}

impl SurfaceTie {
    /// The penalty (N·mm), its gradient and Hessian added into `derivatives`.
    pub fn energy(&self, q: &DVector<f64>, mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        let mut energy = 0.0;
        for (body, rest_height) in self.rest_heights.iter().enumerate() {
            let base = DOFS_PER_BODY * body;
            // Local variables (x, y, z, κp, κo).
            let index = [base, base + 1, base + 2, self.kappa_dof, self.kappa_dof + 1];
            let local: [Jet<5>; 5] = std::array::from_fn(|i| Jet::variable(q[index[i]], i));
            let (x, y) = (local[0] + (-self.center.x), local[1] + (-self.center.y));
            let u = x * self.dp.x + y * self.dp.y;
            let v = x * self.dor.x + y * self.dor.y;
            let residual = surface_residual(u, v, local[2] + (-rest_height), local[3], local[4]);
            let tie = residual * residual * (0.5 * self.stiffness);
            energy += tie.value;
            let Some((g, h)) = derivatives.as_mut() else { continue };
            let local_h = if self.project_hessians { project_to_psd(&tie.hessian) } else { tie.hessian };
            for (i, gi) in index.iter().enumerate() {
                g[*gi] += tie.gradient[i];
                for (j, gj) in index.iter().enumerate() {
                    h[(*gi, *gj)] += local_h[(i, j)];
                }
            }
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_tie_derivatives_match_finite_differences() {
        let theta: f64 = 0.4;
        let tie = SurfaceTie {
            dp: Vector2::new(theta.cos(), theta.sin()),
            dor: Vector2::new(-theta.sin(), theta.cos()),
            center: Vector2::new(0.3, -0.2),
            rest_heights: vec![0.1, -0.3],
            stiffness: 7.0,
            kappa_dof: 24,
            project_hessians: false,
        };
        let mut q = DVector::from_fn(26, |i, _| ((i * 37 % 11) as f64 - 5.0) * 0.37 + 0.01 * i as f64);
        q[24] = 0.21;
        q[25] = -0.13;
        let mut g = DVector::zeros(26);
        let mut h = DMatrix::zeros(26, 26);
        tie.energy(&q, Some((&mut g, &mut h)));
        assert!(g.norm() > 1e-2, "the test point must not be stationary");
        let step = 1e-6;
        for i in 0..26 {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[i] += step;
            qm[i] -= step;
            let fd = (tie.energy(&qp, None) - tie.energy(&qm, None)) / (2.0 * step);
            assert!((fd - g[i]).abs() <= 1e-5 * (1.0 + g[i].abs()), "gradient {i}: {fd} vs {}", g[i]);
            let (mut gp, mut gm) = (DVector::zeros(26), DVector::zeros(26));
            let (mut hp, mut hm) = (DMatrix::zeros(26, 26), DMatrix::zeros(26, 26));
            tie.energy(&qp, Some((&mut gp, &mut hp)));
            tie.energy(&qm, Some((&mut gm, &mut hm)));
            let column = (gp - gm) / (2.0 * step);
            for j in 0..26 {
                assert!((column[j] - h[(j, i)]).abs() <= 1e-4 * (1.0 + h[(j, i)].abs()), "hessian {j},{i}");
            }
        }
    }
}
