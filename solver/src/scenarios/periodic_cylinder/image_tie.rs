//! The periodicity conditions of the cylinder (paper §3.2: `x_j = x_i + t_ij`, `ω_j = ω_i`,
//! here with the translation replaced by the turn about the axis of
//! [`super::cylinder_frame`]) as a stiff penalty on image bodies.
//!
//! Each image is an affine body of its own, so every surface point stays linear in the dofs
//! and contact, CCD and the exact intersection test apply unchanged; its pose is tied to its
//! source body's turned pose by `½k(|p − p*|² + ℓ²‖A − A*‖²_F)`, with `p* = c + R(p_src − c) +
//! (sin φ/κ)·dp + ((1 − cos φ)/κ)·ẑ + λo·b·do`, `A* = R·A_src`, `ℓ` the body's size (so both
//! terms measure millimetres of its points). The nonlinearity in κ lives in this small term,
//! differentiated exactly by jets.

use super::cylinder_frame::{CylinderFrame, ImageTurn};
use crate::bodies::affine::DOFS_PER_BODY;
use crate::contact::project_to_psd;
use crate::scenarios::jet::Jet;
use nalgebra::{DMatrix, DVector};

/// Local variables of one link: the image's 12 dofs, the source's 12, κ and λo.
const LOCAL: usize = 2 * DOFS_PER_BODY + 2;

/// One image body and the cell body it repeats.
#[derive(Clone, Debug)]
pub(super) struct ImageLink {
    pub image: usize,
    pub source: usize,
    /// The image's lattice offset along dp, `a = dp·t` (mm).
    pub along: f64,
    /// Its lattice offset along do, `b = do·t` (mm).
    pub across: f64,
}

/// The penalty of every image.
pub(super) struct ImageTie {
    pub links: Vec<ImageLink>,
    /// k (N/mm).
    pub stiffness: f64,
    /// ℓ of each body (mm).
    pub sizes: Vec<f64>,
    pub project_hessians: bool,
}

impl ImageTie {
    /// The dof indices of a link's local variables.
    fn indices(frame: &CylinderFrame, link: &ImageLink) -> [usize; LOCAL] {
        std::array::from_fn(|i| match i {
            i if i < DOFS_PER_BODY => DOFS_PER_BODY * link.image + i,
            i if i < 2 * DOFS_PER_BODY => DOFS_PER_BODY * link.source + i - DOFS_PER_BODY,
            i => frame.kappa_dof + i - 2 * DOFS_PER_BODY,
        })
    }

    /// The 12 residuals `p − p*`, `ℓ(a_k − R·a_k,src)` (mm) of a link.
    fn residuals<const N: usize>(&self, frame: &CylinderFrame, link: &ImageLink, x: &[Jet<N>; LOCAL]) -> [Jet<N>; 12] {
        let (image, source) = (&x[..DOFS_PER_BODY], &x[DOFS_PER_BODY..2 * DOFS_PER_BODY]);
        let (kappa, stretch) = (x[2 * DOFS_PER_BODY], x[2 * DOFS_PER_BODY + 1]);
        let turn = ImageTurn::new(kappa, link.along);
        let relative: [Jet<N>; 3] = std::array::from_fn(|k| source[k] + (-frame.apex[k]));
        let turned = turn.rotate(frame, relative);
        let size = self.sizes[link.source];
        std::array::from_fn(|i| {
            if i < 3 {
                let target = turned[i]
                    + turn.along * frame.dp[i]
                    + stretch * (link.across * frame.dor[i])
                    + frame.apex[i]
                    + if i == 2 { turn.up } else { Jet::constant(0.0) };
                return image[i] - target;
            }
            let column = (i - 3) / 3;
            let turned = turn.rotate(frame, std::array::from_fn(|k| source[3 + 3 * column + k]));
            (image[i] - turned[(i - 3) % 3]) * size
        })
    }

    /// `|r|²` (mm²) of a link at `q`, without derivatives.
    fn squared_mismatch(&self, frame: &CylinderFrame, link: &ImageLink, q: &DVector<f64>) -> f64 {
        let x = Self::indices(frame, link).map(|i| Jet::<1>::constant(q[i]));
        self.residuals(frame, link, &x).iter().map(|r| r.value * r.value).sum()
    }

    /// The largest residual |r| (mm) of a link at `q`.
    pub fn largest_mismatch(&self, frame: &CylinderFrame, q: &DVector<f64>) -> f64 {
        self.links.iter().map(|link| self.squared_mismatch(frame, link, q).sqrt()).fold(0.0, f64::max)
    }

    /// `Σ ½k|r|²` (N·mm) over the links, its gradient and Hessian (each link's PSD-projected
    /// when asked) added into `derivatives`.
    pub fn energy(
        &self,
        frame: &CylinderFrame,
        q: &DVector<f64>,
        derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>,
    ) -> f64 {
        let Some((g, h)) = derivatives else {
            return self.links.iter().map(|link| 0.5 * self.stiffness * self.squared_mismatch(frame, link, q)).sum();
        };
        let mut energy = 0.0;
        for link in &self.links {
            let index = Self::indices(frame, link);
            let x: [Jet<LOCAL>; LOCAL] = std::array::from_fn(|i| Jet::variable(q[index[i]], i));
            let tie = self.residuals(frame, link, &x).into_iter().fold(Jet::constant(0.0), |sum, r| sum + r * r)
                * (0.5 * self.stiffness);
            energy += tie.value;
            let local = if self.project_hessians { project_to_psd(&tie.hessian) } else { tie.hessian };
            tie.add_into(&index, &local, g, h);
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios::finite_differences::assert_derivatives_match;
    use nalgebra::Vector3;

    fn setup() -> (CylinderFrame, ImageTie) {
        let theta: f64 = 0.5;
        let frame = CylinderFrame {
            dp: Vector3::new(theta.cos(), theta.sin(), 0.0),
            dor: Vector3::new(-theta.sin(), theta.cos(), 0.0),
            apex: Vector3::new(0.2, -0.4, 0.1),
            kappa_dof: 36,
        };
        let links = vec![
            ImageLink { image: 1, source: 0, along: 5.0, across: -2.0 },
            ImageLink { image: 2, source: 0, along: -3.0, across: 4.5 },
        ];
        (frame, ImageTie { links, stiffness: 30.0, sizes: vec![2.5, 2.5, 2.5], project_hessians: false })
    }

    #[test]
    fn image_tie_derivatives_match_finite_differences() {
        let (frame, tie) = setup();
        for kappa in [0.21, -0.13, 1e-4] {
            let mut q = DVector::from_fn(38, |i, _| ((i * 37 % 11) as f64 - 5.0) * 0.3 + 0.01 * i as f64);
            q[36] = kappa;
            q[37] = 1.1;
            let g = assert_derivatives_match(&|q, d| tie.energy(&frame, q, d), &q, &format!("κ {kappa}"));
            assert!(g.norm() > 1e-2, "the test point must not be stationary");
        }
    }

    #[test]
    fn an_image_placed_by_the_turn_has_no_tie_energy() {
        let (frame, tie) = setup();
        let mut q = DVector::zeros(38);
        let (kappa, stretch) = (0.3, 0.95);
        q[36] = kappa;
        q[37] = stretch;
        // Source body 0: a rotated, placed body.
        let rotation = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.9);
        let p = Vector3::new(1.0, 0.5, 0.3);
        q.rows_mut(0, 12).copy_from_slice(&crate::bodies::affine::dofs_from(&p, rotation.matrix()));
        for link in &tie.links {
            // The image: the turn about the axis at height 1/κ above the apex, as a rotation matrix.
            let angle = kappa * link.along;
            let axis = nalgebra::Unit::new_normalize(-frame.dor); // turns dp toward +z
            let turn = nalgebra::Rotation3::from_axis_angle(&axis, angle);
            let axis_point = frame.apex + Vector3::new(0.0, 0.0, 1.0 / kappa);
            let image_p = axis_point + turn * (p - axis_point) + stretch * link.across * frame.dor;
            let image_a = turn.matrix() * rotation.matrix();
            q.rows_mut(12 * link.image, 12).copy_from_slice(&crate::bodies::affine::dofs_from(&image_p, &image_a));
        }
        let energy = tie.energy(&frame, &q, None);
        assert!(energy < 1e-20, "{energy}");
    }
}
