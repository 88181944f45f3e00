//! The mean in-plane stretch of a bent patch, measured along the surface, and a stiff
//! penalty holding it at 1 (no global in-plane strain).
//!
//! A patch whose body centres only have to lie on the target surface can "bend" without
//! bending: it shrinks in-plane until its bodies crowd together and each neighbour pair
//! turns by less. Per principal axis the tie measures the least-squares stretch of the
//! bodies' arc-length coordinates against their rest coordinates,
//! `λ = Σ_b ū_b·s_b / Σ_b ū_b²`, with `s_b` the arc length along the circle of that axis's
//! curvature ([`super::bent_surface::circle_arc_length`]). For cylindrical bending the
//! isometric placement has λp = λo = 1 exactly. Only these two global numbers are
//! penalized, `½K[(λp − 1)² + (λo − 1)²]`, so bodies stay free to rearrange locally within
//! their slack, and a doubly curved patch may still strain differentially (stretch at the
//! centre, compression at the rim), which Gauss's theorem requires (paper §4.2).

use super::bent_surface::circle_arc_length;
use super::jet::Jet;
use crate::bodies::affine::DOFS_PER_BODY;
use crate::contact::project_to_psd;
use nalgebra::{DMatrix, DVector, Vector2};

/// One principal axis of the tie: its direction and the rest coordinates along it.
pub(super) struct StretchAxis {
    /// Unit in-plane direction (dp or do).
    pub direction: Vector2<f64>,
    /// Rest coordinate ū_b of each body's centre along `direction`, from the patch centre (mm).
    pub rest: Vec<f64>,
    /// Index of this axis's curvature (κp or κo) in the dof vector.
    pub kappa_dof: usize,
}

/// The mean-stretch tie of a patch (both principal axes).
pub(super) struct StretchTie {
    pub axes: [StretchAxis; 2],
    /// In-plane centre of the patch (the surface's apex), world (mm).
    pub center: Vector2<f64>,
    /// Rest height of each body's centre (mm).
    pub rest_heights: Vec<f64>,
    /// K (N·mm).
    pub stiffness: f64,
    pub project_hessians: bool,
}

impl StretchTie {
    /// The arc length `s_b` of body `body` along `axis` at `q`, as a jet of the local
    /// variables (x, y, z, κ), and their dof indices.
    fn arc_length(&self, axis: &StretchAxis, q: &DVector<f64>, body: usize) -> (Jet<4>, [usize; 4]) {
        let base = DOFS_PER_BODY * body;
        let index = [base, base + 1, base + 2, axis.kappa_dof];
        let local: [Jet<4>; 4] = std::array::from_fn(|i| Jet::variable(q[index[i]], i));
        let u = (local[0] + (-self.center.x)) * axis.direction.x + (local[1] + (-self.center.y)) * axis.direction.y;
        (circle_arc_length(u, local[2] + (-self.rest_heights[body]), local[3], axis.rest[body]), index)
    }

    /// λ along `axis` at `q` (dimensionless).
    fn stretch(&self, axis: &StretchAxis, q: &DVector<f64>) -> f64 {
        let moment: f64 = axis.rest.iter().map(|r| r * r).sum();
        let weighted: f64 =
            axis.rest.iter().enumerate().map(|(body, rest)| rest * self.arc_length(axis, q, body).0.value).sum();
        weighted / moment
    }

    /// `(λp, λo)` at `q`.
    pub fn stretches(&self, q: &DVector<f64>) -> (f64, f64) {
        (self.stretch(&self.axes[0], q), self.stretch(&self.axes[1], q))
    }

    /// Adds the gradient and Hessian of `½K(λ − 1)²` along `axis` into `g`, `h`: the Hessian
    /// is `K∇λ∇λᵀ + K(λ − 1)∇²λ`, the second term per body and PSD-projected when asked.
    fn add_derivatives(&self, axis: &StretchAxis, q: &DVector<f64>, g: &mut DVector<f64>, h: &mut DMatrix<f64>) {
        let moment: f64 = axis.rest.iter().map(|r| r * r).sum();
        let residual = self.stretch(axis, q) - 1.0;
        let mut gradient = DVector::<f64>::zeros(q.len());
        let mut touched = vec![axis.kappa_dof];
        for (body, rest) in axis.rest.iter().enumerate() {
            let (arc, index) = self.arc_length(axis, q, body);
            let weight = rest / moment;
            for (i, gi) in index.iter().enumerate() {
                gradient[*gi] += weight * arc.gradient[i];
            }
            touched.extend_from_slice(&index[..3]);
            let curvature = arc.hessian * (self.stiffness * residual * weight);
            let curvature = if self.project_hessians { project_to_psd(&curvature) } else { curvature };
            for (i, gi) in index.iter().enumerate() {
                for (j, gj) in index.iter().enumerate() {
                    h[(*gi, *gj)] += curvature[(i, j)];
                }
            }
        }
        for &i in &touched {
            g[i] += self.stiffness * residual * gradient[i];
            for &j in &touched {
                h[(i, j)] += self.stiffness * gradient[i] * gradient[j];
            }
        }
    }

    /// `½K[(λp − 1)² + (λo − 1)²]` (N·mm), its gradient and Hessian added into `derivatives`.
    pub fn energy(&self, q: &DVector<f64>, derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        let (lp, lo) = self.stretches(q);
        if let Some((g, h)) = derivatives {
            for axis in &self.axes {
                self.add_derivatives(axis, q, g, h);
            }
        }
        0.5 * self.stiffness * ((lp - 1.0).powi(2) + (lo - 1.0).powi(2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const REST_XY: [[f64; 2]; 3] = [[4.0, 1.0], [-3.0, 2.5], [0.5, -4.0]];
    const REST_Z: [f64; 3] = [0.2, -0.1, 0.0];

    fn tie(theta: f64, project_hessians: bool) -> StretchTie {
        let dp = Vector2::new(theta.cos(), theta.sin());
        let dor = Vector2::new(-theta.sin(), theta.cos());
        let axis = |direction: Vector2<f64>, kappa_dof| StretchAxis {
            direction,
            rest: REST_XY.iter().map(|p| direction.dot(&Vector2::from(*p))).collect(),
            kappa_dof,
        };
        StretchTie {
            axes: [axis(dp, 36), axis(dor, 37)],
            center: Vector2::new(0.3, -0.2),
            rest_heights: REST_Z.to_vec(),
            stiffness: 50.0,
            project_hessians,
        }
    }

    /// The rest placement, wrapped isometrically onto the cylinder of curvature κ along dp.
    fn wrapped(t: &StretchTie, kappa: f64) -> DVector<f64> {
        let mut q = DVector::zeros(38);
        let (dp, dor) = (t.axes[0].direction, t.axes[1].direction);
        for (b, p) in REST_XY.iter().enumerate() {
            let (u, v) = (dp.dot(&Vector2::from(*p)), dor.dot(&Vector2::from(*p)));
            let (bent_u, lift) =
                if kappa == 0.0 { (u, 0.0) } else { ((kappa * u).sin() / kappa, (1.0 - (kappa * u).cos()) / kappa) };
            let xy = t.center + dp * bent_u + dor * v;
            q[12 * b] = xy.x;
            q[12 * b + 1] = xy.y;
            q[12 * b + 2] = REST_Z[b] + lift;
        }
        q[36] = kappa;
        q
    }

    #[test]
    fn flat_and_cylindrically_wrapped_placements_have_unit_stretch() {
        let t = tie(0.4, true);
        for kappa in [0.0, 0.3, -0.5] {
            let (lp, lo) = t.stretches(&wrapped(&t, kappa));
            assert!((lp - 1.0).abs() < 1e-13 && (lo - 1.0).abs() < 1e-13, "κ {kappa}: {lp} {lo}");
        }
        // A patch shrunk toward the apex by 10 % in-plane, then put on the cylinder, is not.
        let mut q = wrapped(&t, 0.0);
        for b in 0..3 {
            q[12 * b] = t.center.x + 0.9 * (q[12 * b] - t.center.x);
            q[12 * b + 1] = t.center.y + 0.9 * (q[12 * b + 1] - t.center.y);
        }
        let (lp, lo) = t.stretches(&q);
        assert!((lp - 0.9).abs() < 1e-13 && (lo - 0.9).abs() < 1e-13, "{lp} {lo}");
    }

    #[test]
    fn stretch_tie_derivatives_match_finite_differences() {
        let t = tie(0.7, false);
        let n = 38;
        let mut q = DVector::from_fn(n, |i, _| ((i * 37 % 11) as f64 - 5.0) * 0.6 + 0.01 * i as f64);
        q[36] = 0.12;
        q[37] = -0.31;
        let mut g = DVector::zeros(n);
        let mut h = DMatrix::zeros(n, n);
        t.energy(&q, Some((&mut g, &mut h)));
        assert!(g.norm() > 1e-3, "the test point must not be stationary");
        let step = 1e-6;
        for i in 0..n {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += step;
            qm[i] -= step;
            let fd = (t.energy(&qp, None) - t.energy(&qm, None)) / (2.0 * step);
            assert!((fd - g[i]).abs() <= 1e-5 * (1.0 + g[i].abs()), "gradient {i}: {fd} vs {}", g[i]);
            let (mut gp, mut gm) = (DVector::zeros(n), DVector::zeros(n));
            let (mut hp, mut hm) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
            t.energy(&qp, Some((&mut gp, &mut hp)));
            t.energy(&qm, Some((&mut gm, &mut hm)));
            let column = (gp - gm) / (2.0 * step);
            for j in 0..n {
                assert!((column[j] - h[(j, i)]).abs() <= 1e-4 * (1.0 + h[(j, i)].abs()), "hessian {j},{i}");
            }
        }
    }

    #[test]
    fn projection_makes_an_indefinite_hessian_positive_semidefinite() {
        let mut q = DVector::from_fn(38, |i, _| ((i * 13 % 7) as f64 - 3.0) * 0.9);
        q[36] = -0.4;
        q[37] = 0.25;
        let smallest = |project| {
            let mut g = DVector::zeros(38);
            let mut h = DMatrix::zeros(38, 38);
            tie(0.2, project).energy(&q, Some((&mut g, &mut h)));
            let norm = h.norm();
            h.symmetric_eigen().eigenvalues.min() / norm
        };
        assert!(smallest(false) < -1e-6, "the test point must have negative curvature");
        assert!(smallest(true) > -1e-12, "projected smallest eigenvalue {}", smallest(true));
    }
}
