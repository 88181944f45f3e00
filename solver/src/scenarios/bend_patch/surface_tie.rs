//! The surface tie of the bending test: each body's centre is drawn to the target surface
//! (paper §3.2, eq. 4, which "encourages" the curvature rather than enforcing it) by
//! `Σ_b ½k·Q_b²`, with `Q` the residual of an [`ImplicitSurface`] at the body's offset from
//! its rest centre. Rotations and motion along the surface stay free.

use super::bent_surface::ImplicitSurface;
use super::patch_frame::PatchFrame;
use crate::contact::project_to_psd;
use nalgebra::{DMatrix, DVector};

/// The tie of all bodies of a patch.
pub(super) struct SurfaceTie {
    /// k (N/mm).
    pub stiffness: f64,
    pub project_hessians: bool,
    /// The surface the bodies are drawn to.
    pub surface: ImplicitSurface,
}

impl SurfaceTie {
    /// The penalty (N·mm), its gradient and Hessian added into `derivatives`.
    pub fn energy(
        &self,
        frame: &PatchFrame,
        q: &DVector<f64>,
        mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>,
    ) -> f64 {
        let mut energy = 0.0;
        for body in 0..frame.bodies() {
            let (p, index) = frame.local(q, body);
            let residual = self.surface.residual(p.u, p.v, p.z, p.kappa_p, p.kappa_o);
            let tie = residual * residual * (0.5 * self.stiffness);
            energy += tie.value;
            let Some((g, h)) = derivatives.as_mut() else { continue };
            let local_h = if self.project_hessians { project_to_psd(&tie.hessian) } else { tie.hessian };
            tie.add_into(&index, &local_h, g, h);
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios::finite_differences::assert_derivatives_match;
    use nalgebra::Vector2;

    #[test]
    fn surface_tie_derivatives_match_finite_differences() {
        for surface in [ImplicitSurface::Torus, ImplicitSurface::Paraboloid] {
            check_derivatives(surface);
        }
    }

    fn check_derivatives(surface: ImplicitSurface) {
        let theta: f64 = 0.4;
        let frame = PatchFrame {
            dp: Vector2::new(theta.cos(), theta.sin()),
            dor: Vector2::new(-theta.sin(), theta.cos()),
            center: Vector2::new(0.3, -0.2),
            rest_heights: vec![0.1, -0.3],
            kappa_dof: 24,
        };
        let tie = SurfaceTie { stiffness: 7.0, project_hessians: false, surface };
        let mut q = DVector::from_fn(26, |i, _| ((i * 37 % 11) as f64 - 5.0) * 0.37 + 0.01 * i as f64);
        q[24] = 0.21;
        q[25] = -0.13;
        let g = assert_derivatives_match(&|q, d| tie.energy(&frame, q, d), &q, &format!("{surface:?}"));
        assert!(g.norm() > 1e-2, "the test point must not be stationary");
    }
}
