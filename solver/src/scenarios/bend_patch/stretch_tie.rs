//! The mean in-plane stretch of a bent patch, measured along the surface, and a stiff
//! penalty holding it at 1 (no global in-plane strain).
//!
//! A patch whose body centres only have to lie on the target surface can "bend" without
//! bending: it shrinks in-plane until its bodies crowd together and each neighbour pair
//! turns by less. Per principal axis the tie measures the least-squares stretch of the
//! bodies' arc-length coordinates against their rest coordinates,
//! `λ = Σ_b ū_b·s_b / Σ_b ū_b²`, with `s_b` the body's arc length along that axis on the
//! target surface ([`ImplicitSurface::arc_lengths`]). A patch laid on the
//! torus at its rest arc lengths has λp = λo = 1 exactly (for cylinders, isometrically). Only these
//! two global numbers are penalized, `½K[(λp − 1)² + (λo − 1)²]`, so bodies stay free to
//! rearrange locally within their slack, and a doubly curved patch may still strain
//! differentially (stretch at the centre, compression at the rim), which Gauss's theorem
//! requires (paper §4.2).

use super::bent_surface::ImplicitSurface;
use super::patch_frame::PatchFrame;
use crate::contact::project_to_psd;
use crate::scenarios::jet::{add_local_hessian, Jet};
use nalgebra::{DMatrix, DVector, SMatrix};
use std::cell::RefCell;

/// The mean-stretch tie of a patch (both principal axes).
pub(super) struct StretchTie {
    /// Rest coordinates ū_b, v̄_b of each body's centre along dp, do from the patch centre (mm).
    rest: [Vec<f64>; 2],
    /// K (N·mm).
    stiffness: f64,
    project_hessians: bool,
    /// The surface the arc lengths are measured along.
    surface: ImplicitSurface,
    /// Each body's angles κp·s_p, κo·s_o at the solve's last iterate (rad), which pick the
    /// branch of its arc lengths ([`super::bent_surface::circle_arc_length`]); zero at the
    /// flat start.
    angles: RefCell<[Vec<f64>; 2]>,
}

/// One body's arc lengths along dp, do as jets of its local variables, and their dof indices.
type BodyArcs = ([Jet<5>; 2], [usize; 5]);

impl StretchTie {
    /// The tie of bodies with rest coordinates `rest` (mm) along dp, do on `surface`, from
    /// the flat start.
    pub fn new(rest: [Vec<f64>; 2], stiffness: f64, project_hessians: bool, surface: ImplicitSurface) -> Self {
        let angles = RefCell::new(rest.each_ref().map(|r| vec![0.0; r.len()]));
        Self { rest, stiffness, project_hessians, surface, angles }
    }

    /// Every body's arc lengths at `q`.
    fn arc_lengths(&self, frame: &PatchFrame, q: &DVector<f64>) -> Vec<BodyArcs> {
        let angles = self.angles.borrow();
        (0..frame.bodies())
            .map(|body| {
                let (p, index) = frame.local(q, body);
                let reference = [angles[0][body], angles[1][body]];
                (self.surface.arc_lengths(p.u, p.v, p.z, p.kappa_p, p.kappa_o, reference), index)
            })
            .collect()
    }

    /// Takes the bodies' angles at the iterate `q` as the branch references.
    pub fn follow(&self, frame: &PatchFrame, q: &DVector<f64>) {
        let arcs = self.arc_lengths(frame, q);
        let kappa = [q[frame.kappa_dof], q[frame.kappa_dof + 1]];
        let mut angles = self.angles.borrow_mut();
        for (body, (arc, _)) in arcs.iter().enumerate() {
            for axis in 0..2 {
                angles[axis][body] = kappa[axis] * arc[axis].value;
            }
        }
    }

    /// `Σ_b ū_b²` per axis (mm²).
    fn moments(&self) -> [f64; 2] {
        self.rest.each_ref().map(|rest| rest.iter().map(|r| r * r).sum())
    }

    /// `(λp, λo)` from the bodies' arc lengths.
    fn stretches_of(&self, arcs: &[BodyArcs]) -> [f64; 2] {
        let moments = self.moments();
        std::array::from_fn(|axis| {
            let weighted: f64 = arcs.iter().zip(&self.rest[axis]).map(|((s, _), r)| r * s[axis].value).sum();
            weighted / moments[axis]
        })
    }

    /// `(λp, λo)` at `q`.
    pub fn stretches(&self, frame: &PatchFrame, q: &DVector<f64>) -> (f64, f64) {
        let [lp, lo] = self.stretches_of(&self.arc_lengths(frame, q));
        (lp, lo)
    }

    /// `½K[(λp − 1)² + (λo − 1)²]` (N·mm), its gradient and Hessian added into `derivatives`.
    /// The Hessian is `K Σ_axes [∇λ∇λᵀ + (λ − 1)∇²λ]`, the second term per body (both axes
    /// summed) and PSD-projected when asked.
    pub fn energy(
        &self,
        frame: &PatchFrame,
        q: &DVector<f64>,
        derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>,
    ) -> f64 {
        let arcs = self.arc_lengths(frame, q);
        let residual = self.stretches_of(&arcs).map(|stretch| stretch - 1.0);
        let energy = 0.5 * self.stiffness * (residual[0].powi(2) + residual[1].powi(2));
        let Some((g, h)) = derivatives else { return energy };
        let moments = self.moments();
        let mut gradients = [DVector::<f64>::zeros(q.len()), DVector::<f64>::zeros(q.len())];
        let mut touched = vec![frame.kappa_dof, frame.kappa_dof + 1];
        for (body, (arc, index)) in arcs.iter().enumerate() {
            let mut curvature = SMatrix::<f64, 5, 5>::zeros();
            for axis in 0..2 {
                let weight = self.rest[axis][body] / moments[axis];
                for (i, gi) in index.iter().enumerate() {
                    gradients[axis][*gi] += weight * arc[axis].gradient[i];
                }
                curvature += arc[axis].hessian * (self.stiffness * residual[axis] * weight);
            }
            let curvature = if self.project_hessians { project_to_psd(&curvature) } else { curvature };
            add_local_hessian(h, index, &curvature);
            touched.extend_from_slice(&index[..3]);
        }
        for (gradient, residual) in gradients.iter().zip(residual) {
            for &i in &touched {
                g[i] += self.stiffness * residual * gradient[i];
                for &j in &touched {
                    h[(i, j)] += self.stiffness * gradient[i] * gradient[j];
                }
            }
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::super::bent_surface::torus_point;
    use super::*;
    use crate::scenarios::finite_differences::assert_derivatives_match;
    use nalgebra::Vector2;

    const REST_XY: [[f64; 2]; 3] = [[4.0, 1.0], [-3.0, 2.5], [0.5, -4.0]];
    const REST_Z: [f64; 3] = [0.2, -0.1, 0.0];

    fn tie(theta: f64, project_hessians: bool, surface: ImplicitSurface) -> (PatchFrame, StretchTie) {
        let dp = Vector2::new(theta.cos(), theta.sin());
        let dor = Vector2::new(-theta.sin(), theta.cos());
        let center = Vector2::new(0.3, -0.2);
        let frame = PatchFrame { dp, dor, center, rest_heights: REST_Z.to_vec(), kappa_dof: 36 };
        let rest = [dp, dor].map(|d| REST_XY.iter().map(|p| d.dot(&Vector2::from(*p))).collect());
        (frame, StretchTie::new(rest, 50.0, project_hessians, surface))
    }

    /// The rest placement laid on the torus of curvatures (κp, κo) at its rest arc lengths.
    fn on_torus(frame: &PatchFrame, t: &StretchTie, kappa_p: f64, kappa_o: f64) -> DVector<f64> {
        placed(frame, kappa_p, kappa_o, |b| torus_point(kappa_p, kappa_o, t.rest[0][b], t.rest[1][b]))
    }

    /// The bodies at the local points `point(b)` (mm) from the apex, with curvatures (κp, κo).
    fn placed(frame: &PatchFrame, kappa_p: f64, kappa_o: f64, point: impl Fn(usize) -> [f64; 3]) -> DVector<f64> {
        let mut q = DVector::zeros(38);
        for b in 0..REST_XY.len() {
            let [u, v, z] = point(b);
            let xy = frame.center + frame.dp * u + frame.dor * v;
            q[12 * b] = xy.x;
            q[12 * b + 1] = xy.y;
            q[12 * b + 2] = REST_Z[b] + z;
        }
        q[36] = kappa_p;
        q[37] = kappa_o;
        q
    }

    #[test]
    fn flat_cylindrical_and_toroidal_placements_have_unit_stretch() {
        let (frame, t) = tie(0.4, true, ImplicitSurface::Torus);
        for [kp, ko] in [[0.0, 0.0], [0.3, 0.0], [-0.5, 0.0], [0.0, 0.35], [0.2, 0.15], [0.3, -0.25]] {
            let (lp, lo) = t.stretches(&frame, &on_torus(&frame, &t, kp, ko));
            assert!((lp - 1.0).abs() < 1e-13 && (lo - 1.0).abs() < 1e-13, "κ ({kp}, {ko}): {lp} {lo}");
        }
        // A patch shrunk toward the apex by 10 % in-plane, then left flat, is not.
        let mut q = on_torus(&frame, &t, 0.0, 0.0);
        for b in 0..3 {
            q[12 * b] = frame.center.x + 0.9 * (q[12 * b] - frame.center.x);
            q[12 * b + 1] = frame.center.y + 0.9 * (q[12 * b + 1] - frame.center.y);
        }
        let (lp, lo) = t.stretches(&frame, &q);
        assert!((lp - 0.9).abs() < 1e-13 && (lo - 0.9).abs() < 1e-13, "{lp} {lo}");
    }

    /// The coordinate u whose parabola arc length at curvature κ is `arc` (bisection).
    fn parabola_coordinate(kappa: f64, arc: f64) -> f64 {
        let length =
            |u: f64| super::super::bent_surface::parabola_arc_length::<1>(Jet::constant(u), Jet::constant(kappa)).value;
        let (mut low, mut high) = (-arc.abs(), arc.abs());
        for _ in 0..200 {
            let middle = 0.5 * (low + high);
            if length(middle) < arc {
                low = middle;
            } else {
                high = middle;
            }
        }
        0.5 * (low + high)
    }

    #[test]
    fn parabolic_cylinders_at_their_rest_arc_lengths_have_unit_stretch() {
        let (frame, t) = tie(0.4, true, ImplicitSurface::Paraboloid);
        for [kp, ko] in [[0.0, 0.0], [0.3, 0.0], [-0.5, 0.0], [0.0, 0.35]] {
            let q = placed(&frame, kp, ko, |b| {
                let (u, v) = (parabola_coordinate(kp, t.rest[0][b]), parabola_coordinate(ko, t.rest[1][b]));
                [u, v, 0.5 * (kp * u * u + ko * v * v)]
            });
            let (lp, lo) = t.stretches(&frame, &q);
            assert!((lp - 1.0).abs() < 1e-12 && (lo - 1.0).abs() < 1e-12, "κ ({kp}, {ko}): {lp} {lo}");
        }
        // Left at their rest coordinates on the bent paraboloid, the bodies are stretched.
        let q = placed(&frame, 0.3, 0.0, |b| [t.rest[0][b], t.rest[1][b], 0.15 * t.rest[0][b].powi(2)]);
        assert!(t.stretches(&frame, &q).0 > 1.05);
    }

    #[test]
    fn stretch_tie_derivatives_match_finite_differences() {
        for surface in [ImplicitSurface::Torus, ImplicitSurface::Paraboloid] {
            check_derivatives(surface);
        }
    }

    fn check_derivatives(surface: ImplicitSurface) {
        let (frame, t) = tie(0.7, false, surface);
        let mut q = DVector::from_fn(38, |i, _| ((i * 37 % 11) as f64 - 5.0) * 0.6 + 0.01 * i as f64);
        q[36] = 0.12;
        q[37] = -0.31;
        let g = assert_derivatives_match(&|q, d| t.energy(&frame, q, d), &q, &format!("{surface:?}"));
        assert!(g.norm() > 1e-3, "the test point must not be stationary");
    }

    #[test]
    fn projection_makes_an_indefinite_hessian_positive_semidefinite() {
        let mut q = DVector::from_fn(38, |i, _| ((i * 13 % 7) as f64 - 3.0) * 0.9);
        q[36] = -0.4;
        q[37] = 0.25;
        let smallest = |project| {
            let mut g = DVector::zeros(38);
            let mut h = DMatrix::zeros(38, 38);
            let (frame, t) = tie(0.2, project, ImplicitSurface::Torus);
            t.energy(&frame, &q, Some((&mut g, &mut h)));
            let norm = h.norm();
            h.symmetric_eigen().eigenvalues.min() / norm
        };
        assert!(smallest(false) < -1e-6, "the test point must have negative curvature");
        assert!(smallest(true) > -1e-12, "projected smallest eigenvalue {}", smallest(true));
    }
}
