//! Holding the cell on the cylinder of curvature κ: its bodies' mean height above the circle
//! of curvature κ through the apex stays at its rest value.
//!
//! κ alone sets the angle the images turn per millimetre of lattice along dp; a cell free to
//! sit at any distance ρ from the axis would reach that angle by stretching (ρκ > 1) or
//! compressing (ρκ < 1) along the circumference instead of bending. The tie
//! `½K·m²`, `m = mean_b(w_b − w̄_b)`, with `w_b` the height of body b's centre above the
//! circle toward the axis ([`meridian_height`], `1/κ − ρ_b`, finite at κ = 0) and `w̄_b` its
//! rest height, holds the cell's mean circumferential stretch at 1, as the bending patch's
//! mean-stretch tie does; bodies stay free to move radially against each other.

use super::cylinder_frame::CylinderFrame;
use crate::bodies::affine::DOFS_PER_BODY;
use crate::contact::project_to_psd;
use crate::scenarios::bend_patch::bent_surface::meridian_height;
use crate::scenarios::jet::{add_local_hessian, Jet};
use nalgebra::{DMatrix, DVector};

/// The tie of the cell's bodies `0..rest_heights.len()`.
pub(super) struct RadiusTie {
    /// Rest height of each cell body's centre above the apex (mm).
    pub rest_heights: Vec<f64>,
    /// K (N/mm).
    pub stiffness: f64,
    pub project_hessians: bool,
}

impl RadiusTie {
    /// Body b's height `w_b − w̄_b` as a jet of its centre and κ, with their dof indices.
    fn height(&self, frame: &CylinderFrame, q: &DVector<f64>, body: usize) -> (Jet<4>, [usize; 4]) {
        let base = DOFS_PER_BODY * body;
        let index = [base, base + 1, base + 2, frame.kappa_dof];
        let x: [Jet<4>; 4] = std::array::from_fn(|i| Jet::variable(q[index[i]], i));
        let along = (x[0] + (-frame.apex.x)) * frame.dp.x + (x[1] + (-frame.apex.y)) * frame.dp.y;
        let up = x[2] + (-frame.apex.z);
        (meridian_height(along, up, x[3]) + (-self.rest_heights[body]), index)
    }

    /// The cell's mean height change m (mm) at `q`.
    pub fn mean_height(&self, frame: &CylinderFrame, q: &DVector<f64>) -> f64 {
        let count = self.rest_heights.len();
        (0..count).map(|b| self.height(frame, q, b).0.value).sum::<f64>() / count as f64
    }

    /// `½K·m²` (N·mm), its gradient and Hessian added into `derivatives`: `K(∇m∇mᵀ + m∇²m)`,
    /// the second term per body and PSD-projected when asked.
    pub fn energy(
        &self,
        frame: &CylinderFrame,
        q: &DVector<f64>,
        derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>,
    ) -> f64 {
        let count = self.rest_heights.len();
        let heights: Vec<_> = (0..count).map(|b| self.height(frame, q, b)).collect();
        let mean = heights.iter().map(|(h, _)| h.value).sum::<f64>() / count as f64;
        let energy = 0.5 * self.stiffness * mean * mean;
        let Some((g, h)) = derivatives else { return energy };
        let mut slope = DVector::<f64>::zeros(q.len());
        let mut touched = vec![frame.kappa_dof];
        for (height, index) in &heights {
            for (i, gi) in index.iter().enumerate() {
                slope[*gi] += height.gradient[i] / count as f64;
            }
            let curvature = height.hessian * (self.stiffness * mean / count as f64);
            let curvature = if self.project_hessians { project_to_psd(&curvature) } else { curvature };
            add_local_hessian(h, index, &curvature);
            touched.extend_from_slice(&index[..3]);
        }
        for &i in &touched {
            g[i] += self.stiffness * mean * slope[i];
            for &j in &touched {
                h[(i, j)] += self.stiffness * slope[i] * slope[j];
            }
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios::finite_differences::assert_derivatives_match;
    use nalgebra::Vector3;

    fn setup(project_hessians: bool) -> (CylinderFrame, RadiusTie) {
        let theta: f64 = 1.1;
        let frame = CylinderFrame {
            dp: Vector3::new(theta.cos(), theta.sin(), 0.0),
            dor: Vector3::new(-theta.sin(), theta.cos(), 0.0),
            apex: Vector3::new(0.2, -0.4, 0.1),
            kappa_dof: 24,
        };
        (frame, RadiusTie { rest_heights: vec![0.3, -0.2], stiffness: 40.0, project_hessians })
    }

    #[test]
    fn radius_tie_derivatives_match_finite_differences() {
        let (frame, tie) = setup(false);
        for kappa in [0.25, -0.4, 0.0] {
            let mut q = DVector::from_fn(26, |i, _| ((i * 37 % 11) as f64 - 5.0) * 0.5 + 0.01 * i as f64);
            q[24] = kappa;
            let g = assert_derivatives_match(&|q, d| tie.energy(&frame, q, d), &q, &format!("κ {kappa}"));
            assert!(g.norm() > 1e-3, "the test point must not be stationary");
        }
    }

    #[test]
    fn bodies_on_the_circle_at_their_rest_heights_have_no_height_change() {
        let (frame, tie) = setup(true);
        let kappa = 0.3;
        let mut q = DVector::zeros(26);
        q[24] = kappa;
        for (b, (arc, rest)) in [(4.0, 0.3), (-6.0, -0.2)].into_iter().enumerate() {
            // At arc length s along the circle, `rest` toward its centre from it.
            let radius = 1.0 / kappa - rest;
            let (along, up) = (radius * f64::sin(kappa * arc), 1.0 / kappa - radius * f64::cos(kappa * arc));
            let centre = frame.apex + frame.dp * along + Vector3::new(0.0, 0.0, up) + frame.dor * 2.0;
            q.rows_mut(12 * b, 3).copy_from_slice(centre.as_slice());
        }
        assert!(tie.mean_height(&frame, &q).abs() < 1e-13, "{}", tie.mean_height(&frame, &q));
        assert!(tie.energy(&frame, &q, None) < 1e-24);
    }
}
