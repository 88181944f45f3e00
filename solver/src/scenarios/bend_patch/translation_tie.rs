//! Both ties of a patch drawn toward the translation surface of its two principal circles
//! ([`super::TargetSurface::Translation`]).
//!
//! The surface is `X(a, b) = C(κp, a)·dp + C(κo, b)·do`, with `C(κ, s)` the point at arc
//! length s along the circle of curvature κ tangent to the rest plane at the apex: the circle
//! of curvature κp translated along the circle of curvature κo. Both principal sections
//! through the apex are those circles, the surface is exactly the cylinder of curvature κp
//! when κo = 0 (and of κo when κp = 0), and both coordinate lines are arc-length
//! parametrized, so `(a, b)` are the arc lengths along dp and do exactly. `X` is a smooth
//! function of `(a, b, κp, κo)` everywhere: unlike a surface of revolution it has no axis on
//! which a body's coordinates stop being defined, and it stays an immersion until a point
//! is a quarter turn out along both directions at once.
//!
//! Each body carries its surface coordinates `(a_b, b_b)` as two extra dofs. The surface tie
//! draws the body's centre to its point, `½k|x_b − X(a_b, b_b)|²`; the mean-stretch tie holds
//! `λ = Σ_b ū_b·a_b / Σ_b ū_b²` (and the same along do) at 1 with `½K[(λp − 1)² + (λo − 1)²]`,
//! as the implicit surfaces' tie does with their arc lengths (`stretch_tie`).

use super::patch_frame::PatchFrame;
use crate::contact::project_to_psd;
use crate::scenarios::jet::Jet;
use nalgebra::{DMatrix, DVector};

/// Below this |κs| the circle point uses its Taylor series (truncation (κs)⁸, against a
/// cancellation of ~1e-16/(κs)² in the closed form's second derivatives in κ).
const SERIES_BELOW: f64 = 1e-2;

/// The point at arc length `s` along the circle of curvature `kappa` tangent to the rest
/// plane at the apex: `(sin κs / κ, (1 − cos κs) / κ)` (mm), `(s, 0)` for κ = 0.
pub(super) fn circle_point<const N: usize>(kappa: Jet<N>, s: Jet<N>) -> [Jet<N>; 2] {
    let angle = kappa * s;
    if angle.value.abs() < SERIES_BELOW {
        let x2 = angle * angle;
        // sin x / x = 1 − x²/6 + x⁴/120 − x⁶/5040, (1 − cos x)/x = x/2 − x³/24 + x⁵/720 − x⁷/40320.
        let along = s * (x2 * (x2 * (x2 * (-1.0 / 5040.0) + 1.0 / 120.0) + (-1.0 / 6.0)) + 1.0);
        let up = s * angle * (x2 * (x2 * (x2 * (-1.0 / 40320.0) + 1.0 / 720.0) + (-1.0 / 24.0)) + 0.5);
        return [along, up];
    }
    let radius = kappa.recip();
    [angle.sin() * radius, (-angle.cos() + 1.0) * radius]
}

/// The surface point `X(a, b)` in the apex frame `(u, v, z)` (mm).
pub(super) fn surface_point<const N: usize>(a: Jet<N>, b: Jet<N>, kappa_p: Jet<N>, kappa_o: Jet<N>) -> [Jet<N>; 3] {
    let [u, rise_p] = circle_point(kappa_p, a);
    let [v, rise_o] = circle_point(kappa_o, b);
    [u, v, rise_p + rise_o]
}

/// The ties of all bodies of a patch on the translation surface.
pub(super) struct TranslationTie {
    /// k (N/mm) of the surface tie.
    pub surface_stiffness: f64,
    /// K (N·mm) of the mean-stretch tie.
    pub stretch_stiffness: f64,
    /// Rest coordinates ū_b, v̄_b of each body's centre along dp, do from the patch centre (mm).
    pub rest: [Vec<f64>; 2],
    /// Index of `a_0` in the dof vector; body b's `(a_b, b_b)` are at `+2b`, `+2b + 1`.
    pub coordinate_dof: usize,
    pub project_hessians: bool,
}

impl TranslationTie {
    /// The dof indices of body `body`'s surface coordinates `(a_b, b_b)`.
    fn coordinates(&self, body: usize) -> [usize; 2] {
        let a = self.coordinate_dof + 2 * body;
        [a, a + 1]
    }

    /// `q` with every body's surface coordinates at its rest coordinates (exact for the flat
    /// sheet and for the sheet wrapped isometrically onto the cylinder of curvature κp).
    pub fn at_rest_coordinates(&self, mut q: DVector<f64>) -> DVector<f64> {
        for body in 0..self.rest[0].len() {
            let [a, b] = self.coordinates(body);
            q[a] = self.rest[0][body];
            q[b] = self.rest[1][body];
        }
        q
    }

    /// Moves each body's surface coordinates in `moved` by the tangential part of how far
    /// its centre lies from where `linear` has it: a retraction that takes a body's centre
    /// along an arc instead of its straight step carries the body's coordinates with it.
    pub fn carry_coordinates(&self, frame: &PatchFrame, linear: &DVector<f64>, moved: &mut DVector<f64>) {
        let kappa = [moved[frame.kappa_dof], moved[frame.kappa_dof + 1]];
        for body in 0..self.rest[0].len() {
            let centre = crate::bodies::affine::DOFS_PER_BODY * body;
            let shift = moved.fixed_rows::<3>(centre) - linear.fixed_rows::<3>(centre);
            for (axis, direction) in [frame.dp, frame.dor].into_iter().enumerate() {
                let dof = self.coordinates(body)[axis];
                // The coordinate line's unit tangent: cos(κs) along the direction, sin(κs) up.
                let angle = kappa[axis] * moved[dof];
                let along = shift[0] * direction.x + shift[1] * direction.y;
                moved[dof] += along * angle.cos() + shift[2] * angle.sin();
            }
        }
    }

    /// `Σ_b ū_b²` per axis (mm²).
    fn moments(&self) -> [f64; 2] {
        self.rest.each_ref().map(|rest| rest.iter().map(|r| r * r).sum())
    }

    /// `(λp, λo)` at `q`.
    pub fn stretches(&self, q: &DVector<f64>) -> (f64, f64) {
        let moments = self.moments();
        let [lp, lo] = std::array::from_fn(|axis| {
            let weighted: f64 =
                self.rest[axis].iter().enumerate().map(|(body, r)| r * q[self.coordinates(body)[axis]]).sum();
            weighted / moments[axis]
        });
        (lp, lo)
    }

    /// Both ties' energy (N·mm), gradient and Hessian added into `derivatives`.
    pub fn energy(
        &self,
        frame: &PatchFrame,
        q: &DVector<f64>,
        mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>,
    ) -> f64 {
        let mut energy = 0.0;
        for body in 0..self.rest[0].len() {
            let [a, b] = self.coordinates(body);
            let (offset, position) = frame.offset::<7>(q, body);
            let index = [position[0], position[1], position[2], a, b, frame.kappa_dof, frame.kappa_dof + 1];
            let local = |i: usize| Jet::<7>::variable(q[index[i]], i);
            let target = surface_point(local(3), local(4), local(5), local(6));
            let gap: Jet<7> = (0..3)
                .map(|k| (offset[k] - target[k]) * (offset[k] - target[k]))
                .fold(Jet::constant(0.0), |s, t| s + t);
            let tie = gap * (0.5 * self.surface_stiffness);
            energy += tie.value;
            let Some((g, h)) = derivatives.as_mut() else { continue };
            let local_h = if self.project_hessians { project_to_psd(&tie.hessian) } else { tie.hessian };
            tie.add_into(&index, &local_h, g, h);
        }
        // The stretch tie is quadratic in the coordinates: its Hessian is exact and PSD.
        let moments = self.moments();
        let (lp, lo) = self.stretches(q);
        for (axis, stretch) in [lp, lo].into_iter().enumerate() {
            let residual = stretch - 1.0;
            energy += 0.5 * self.stretch_stiffness * residual * residual;
            let Some((g, h)) = derivatives.as_mut() else { continue };
            let weight = |body: usize| self.rest[axis][body] / moments[axis];
            for body in 0..self.rest[axis].len() {
                let i = self.coordinates(body)[axis];
                g[i] += self.stretch_stiffness * residual * weight(body);
                for other in 0..self.rest[axis].len() {
                    h[(i, self.coordinates(other)[axis])] += self.stretch_stiffness * weight(body) * weight(other);
                }
            }
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios::finite_differences::assert_derivatives_match;
    use nalgebra::Vector2;

    const REST_XY: [[f64; 2]; 3] = [[4.0, 1.0], [-3.0, 2.5], [0.5, -4.0]];
    const REST_Z: [f64; 3] = [0.2, -0.1, 0.0];
    /// Three bodies of 12 dofs, κp and κo, then the bodies' surface coordinates.
    const KAPPA: usize = 36;
    const COORDINATES: usize = 38;
    const DOFS: usize = 44;

    fn tie(theta: f64, project_hessians: bool) -> (PatchFrame, TranslationTie) {
        let dp = Vector2::new(theta.cos(), theta.sin());
        let dor = Vector2::new(-theta.sin(), theta.cos());
        let frame =
            PatchFrame { dp, dor, center: Vector2::new(0.3, -0.2), rest_heights: REST_Z.to_vec(), kappa_dof: KAPPA };
        let rest = [dp, dor].map(|d| REST_XY.iter().map(|p| d.dot(&Vector2::from(*p))).collect());
        let tie = TranslationTie {
            surface_stiffness: 7.0,
            stretch_stiffness: 50.0,
            rest,
            coordinate_dof: COORDINATES,
            project_hessians,
        };
        (frame, tie)
    }

    /// The bodies placed on the surface of curvatures (κp, κo) at surface coordinates
    /// `coordinates(b)`, which they also carry as dofs.
    fn on_surface(
        frame: &PatchFrame,
        tie: &TranslationTie,
        kappa: [f64; 2],
        coordinates: impl Fn(usize) -> [f64; 2],
    ) -> DVector<f64> {
        let mut q = DVector::zeros(DOFS);
        for b in 0..REST_XY.len() {
            let [a, s] = coordinates(b);
            let c = |x: f64| Jet::<1>::constant(x);
            let [u, v, z] = surface_point(c(a), c(s), c(kappa[0]), c(kappa[1])).map(|x| x.value);
            let xy = frame.center + frame.dp * u + frame.dor * v;
            q[12 * b] = xy.x;
            q[12 * b + 1] = xy.y;
            q[12 * b + 2] = REST_Z[b] + z;
            let [ia, ib] = tie.coordinates(b);
            q[ia] = a;
            q[ib] = s;
        }
        q[KAPPA] = kappa[0];
        q[KAPPA + 1] = kappa[1];
        q
    }

    #[test]
    fn circle_points_lie_on_their_circle_at_their_arc_length() {
        for kappa in [0.0, 1e-5, 0.004, 0.3, -0.45] {
            for s in [0.0, 0.7, -2.0, 9.0] {
                let [u, z] = circle_point(Jet::<1>::constant(kappa), Jet::constant(s)).map(|x| x.value);
                if kappa == 0.0 {
                    assert_eq!((u, z), (s, 0.0));
                    continue;
                }
                // On the circle of radius 1/κ about (0, 1/κ), at the angle κs from the apex.
                let radius = (u * u + (z - 1.0 / kappa).powi(2)).sqrt();
                assert!((radius - 1.0 / kappa.abs()).abs() < 1e-9 / kappa.abs(), "κ {kappa} s {s}: radius {radius}");
                let angle = (kappa * u).atan2(1.0 - kappa * z);
                let wrapped =
                    (kappa * s + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
                assert!((angle - wrapped).abs() < 1e-9, "κ {kappa} s {s}: angle {angle} vs {wrapped}");
            }
        }
    }

    #[test]
    fn the_surface_is_the_cylinder_when_one_curvature_vanishes() {
        // κo = 0: z depends on a alone and v = b, whatever b; κp = 0 likewise.
        let c = |x: f64| Jet::<1>::constant(x);
        for (a, b) in [(1.3, -4.0), (-2.2, 0.5), (6.0, 3.0)] {
            let [u, v, z] = surface_point(c(a), c(b), c(0.35), c(0.0)).map(|x| x.value);
            let [u0, z0] = circle_point(c(0.35), c(a)).map(|x| x.value);
            assert_eq!((u, v, z), (u0, b, z0));
            let [u, v, z] = surface_point(c(a), c(b), c(0.0), c(-0.2)).map(|x| x.value);
            let [v0, z0] = circle_point(c(-0.2), c(b)).map(|x| x.value);
            assert_eq!((u, v, z), (a, v0, z0));
        }
    }

    #[test]
    fn bodies_at_their_rest_coordinates_on_any_surface_have_unit_stretch_and_no_tie_energy() {
        let (frame, t) = tie(0.4, true);
        for kappa in [[0.0, 0.0], [0.3, 0.0], [-0.5, 0.0], [0.0, 0.35], [0.4, 0.4], [0.3, -0.25]] {
            let q = on_surface(&frame, &t, kappa, |b| [t.rest[0][b], t.rest[1][b]]);
            let (lp, lo) = t.stretches(&q);
            assert!((lp - 1.0).abs() < 1e-13 && (lo - 1.0).abs() < 1e-13, "κ {kappa:?}: {lp} {lo}");
            assert!(t.energy(&frame, &q, None) < 1e-24, "κ {kappa:?}");
        }
        // A patch shrunk by 10 % along dp has λp = 0.9.
        let q = on_surface(&frame, &t, [0.3, 0.1], |b| [0.9 * t.rest[0][b], t.rest[1][b]]);
        let (lp, lo) = t.stretches(&q);
        assert!((lp - 0.9).abs() < 1e-13 && (lo - 1.0).abs() < 1e-13, "{lp} {lo}");
    }

    #[test]
    fn ties_derivatives_match_finite_differences() {
        let (frame, t) = tie(0.7, false);
        for kappa in [[0.12, -0.31], [0.4, 0.35], [1e-4, 0.2]] {
            let mut q = DVector::from_fn(DOFS, |i, _| ((i * 37 % 11) as f64 - 5.0) * 0.6 + 0.01 * i as f64);
            q[KAPPA] = kappa[0];
            q[KAPPA + 1] = kappa[1];
            let g = assert_derivatives_match(&|q, d| t.energy(&frame, q, d), &q, &format!("κ {kappa:?}"));
            assert!(g.norm() > 1e-3, "the test point must not be stationary");
        }
    }

    #[test]
    fn a_quarter_turn_along_both_directions_is_still_smooth() {
        // The torus's sweep axis has no counterpart: at a dome wrapped a quarter turn both
        // ways the energy and its derivatives are finite and match finite differences.
        let (frame, t) = tie(0.0, false);
        let quarter = std::f64::consts::FRAC_PI_2 / 0.4;
        let mut q = on_surface(&frame, &t, [0.4, 0.4], |_| [quarter, quarter]);
        q[0] += 0.05;
        q[14] -= 0.03;
        let g = assert_derivatives_match(&|q, d| t.energy(&frame, q, d), &q, "quarter turn");
        assert!(g.iter().all(|x| x.is_finite()) && g.norm() > 1e-4);
    }
}
