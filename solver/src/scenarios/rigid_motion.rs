//! Rigid motions of affine bodies shared by the finite-patch scenarios: an
//! exponential-map treatment of each body's Newton step, and the rigid-body equilibrium
//! residual (net force and torque per body) of a state.

use crate::bodies::affine::{self, DOFS_PER_BODY};
use crate::system::ContactSystem;
use nalgebra::{DVector, Vector3};

/// `trial` with each free body's step from `base` taken as a rotation: the step of the
/// linear part `δA = A_t − A_b` splits into an infinitesimal rotation `Ω·A_b` (Ω the skew
/// part of `δA·A_b⁻¹`) and a rest, and the rotation is applied exactly, `A = exp(Ω)·A_b +
/// (δA − Ω·A_b)`. A straight step rotates a body by stretching it, which the orthogonality
/// potential penalizes to fourth order in the angle (Lan et al. 2022, eq. 9); the exponential
/// map keeps a rotating body rigid while keeping the strain the step asks for. Translations
/// stay as in `trial`.
pub fn rotate_steps(system: &ContactSystem, base: &DVector<f64>, trial: &DVector<f64>, free: &[bool]) -> DVector<f64> {
    exponential_steps(system, base, trial, free, false)
}

/// As [`rotate_steps`], and each free body's centre also follows the screw motion of its
/// step: with `(δp, ω)` the straight step's centre velocity and rotation vector, the centre
/// moves by `V(ω)·δp`, `V = I + (1 − cos θ)/θ²·[ω]× + (θ − sin θ)/θ³·[ω]×²` (θ = |ω|), the
/// translation of the SE(3) exponential of the twist (Murray, Li & Sastry 1994, eq. 2.36).
/// A body turning about an axis away from its centre (a patch bending around the centre of
/// curvature) then moves on the exact arc instead of its chord, so bodies that turn together
/// keep their gaps to second order in the angle.
pub fn screw_steps(system: &ContactSystem, base: &DVector<f64>, trial: &DVector<f64>, free: &[bool]) -> DVector<f64> {
    exponential_steps(system, base, trial, free, true)
}

/// The rotation (and, with `screw`, the centre) part of each free body's step taken
/// along the exponential map; see [`rotate_steps`] and [`screw_steps`].
fn exponential_steps(
    system: &ContactSystem,
    base: &DVector<f64>,
    trial: &DVector<f64>,
    free: &[bool],
    screw: bool,
) -> DVector<f64> {
    let mut moved = trial.clone();
    for b in (0..system.bodies.len()).filter(|&b| free[b]) {
        let a_base = affine::linear_part(system.body_dofs(base, b));
        let Some(inverse) = a_base.try_inverse() else { continue };
        let step = affine::linear_part(system.body_dofs(trial, b)) - a_base;
        let w = step * inverse;
        let omega = 0.5 * (w - w.transpose());
        let axis_angle = Vector3::new(omega[(2, 1)], omega[(0, 2)], omega[(1, 0)]);
        let exact = nalgebra::Rotation3::new(axis_angle).into_inner() * a_base + (step - omega * a_base);
        moved.rows_mut(DOFS_PER_BODY * b + 3, 9).copy_from_slice(exact.as_slice());
        if screw {
            let p_base = affine::translation(system.body_dofs(base, b));
            let velocity = affine::translation(system.body_dofs(trial, b)) - p_base;
            let centre = p_base + screw_translation(&axis_angle, &velocity);
            moved.rows_mut(DOFS_PER_BODY * b, 3).copy_from_slice(centre.as_slice());
        }
    }
    moved
}

/// `V(ω)·v`, the translation of the SE(3) exponential of the twist `(v, ω)` (see
/// [`screw_steps`]); the coefficients by their Taylor series below θ = 1e-4 rad.
fn screw_translation(omega: &Vector3<f64>, velocity: &Vector3<f64>) -> Vector3<f64> {
    let theta = omega.norm();
    let (first, second) = if theta < 1e-4 {
        let t2 = theta * theta;
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        ((1.0 - theta.cos()) / (theta * theta), (theta - theta.sin()) / (theta * theta * theta))
    };
    let cross = omega.cross(velocity);
    velocity + first * cross + second * omega.cross(&cross)
}

/// The rigid-body equilibrium residual of the free bodies at `q`: the largest, over bodies,
/// of the net force `‖∂E/∂p‖` over the force the body carries `F_b` ((e.g. [`super::finite_patch`]'s weight plus load)) and
/// the net torque `‖τ‖` over `F_b·ℓ_b` (ℓ_b: the body's size, mm). The torque is the energy's
/// rate under a rigid rotation of the body, `τ_k = ⟨∂E/∂A, [e_k]×A⟩` (Lan et al. 2022: the
/// rotations of an affine body are `δA = [ω]×A`); the symmetric rest of `∂E/∂A` only strains
/// the body against its stiff orthogonality potential and is not a rigid-body imbalance.
pub fn rigid_residual(
    system: &ContactSystem,
    q: &DVector<f64>,
    gradient: &DVector<f64>,
    carried: &[f64],
    free: &[bool],
) -> f64 {
    let mut worst = 0.0_f64;
    for (b, body) in system.bodies.iter().enumerate().filter(|(b, _)| free[*b]) {
        let g = gradient.as_slice();
        let force = affine::translation(&g[DOFS_PER_BODY * b..]).norm();
        let a = affine::linear_part(system.body_dofs(q, b));
        let g_a = affine::linear_part(&g[DOFS_PER_BODY * b..]);
        let torque = Vector3::from_fn(|k, _| {
            let axis = Vector3::ith(k, 1.0);
            g_a.dot(&(axis.cross_matrix() * a))
        });
        worst = worst.max(force / carried[b]).max(torque.norm() / (carried[b] * body.size()));
    }
    worst
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::scenarios::finite_patch::patch_system;
    use crate::system::{Body, ContactParams};
    use nalgebra::{Matrix3, Rotation3};
    use std::sync::Arc;

    /// One free torus away from the origin, as a finite-patch system.
    pub(crate) fn one_ring() -> ContactSystem {
        let shape = crate::geometry::torus(2.5, 0.5, crate::geometry::default_torus_segments(2.5, 0.5)).unwrap();
        let body = Body::placed(Arc::new(shape), &Vector3::new(1.0, 2.0, 3.0), &Matrix3::identity());
        patch_system(vec![body], ContactParams::default())
    }

    fn with_linear_part(system: &ContactSystem, a: &Matrix3<f64>) -> DVector<f64> {
        let mut q = system.rest_dofs();
        q.rows_mut(3, 9).copy_from_slice(a.as_slice());
        q
    }

    #[test]
    fn a_straight_rotation_step_becomes_an_exact_rotation() {
        let system = one_ring();
        let base_rotation = Rotation3::from_euler_angles(0.3, -0.2, 0.9).into_inner();
        let base = with_linear_part(&system, &base_rotation);
        let omega = Vector3::new(0.4, -0.3, 0.2);
        // The straight step of an infinitesimal rotation: δA = [ω]×·A.
        let trial = with_linear_part(&system, &(base_rotation + omega.cross_matrix() * base_rotation));
        let rotated = rotate_steps(&system, &base, &trial, &[true]);
        let expected = Rotation3::new(omega).into_inner() * base_rotation;
        let a = affine::linear_part(system.body_dofs(&rotated, 0));
        assert!((a - expected).norm() < 1e-12, "{a} vs {expected}");
        assert!((a.transpose() * a - Matrix3::identity()).norm() < 1e-12);
        assert_eq!(rotated.rows(0, 3), trial.rows(0, 3), "translations are untouched");
    }

    #[test]
    fn a_stretch_step_and_a_clamped_body_are_left_as_they_are() {
        let system = one_ring();
        let base = system.rest_dofs();
        let stretch = Matrix3::new(1.01, 0.002, 0.0, 0.002, 0.99, 0.0, 0.0, 0.0, 1.0);
        let trial = with_linear_part(&system, &stretch);
        assert!((rotate_steps(&system, &base, &trial, &[true]) - &trial).norm() < 1e-15);
        let twisted = with_linear_part(&system, &(Matrix3::identity() + Vector3::z().cross_matrix() * 0.3));
        assert_eq!(rotate_steps(&system, &base, &twisted, &[false]), twisted);
    }

    #[test]
    fn the_residual_torque_is_the_energy_rate_under_a_rigid_rotation() {
        // A linear energy E = c·q: its gradient is c everywhere.
        let system = one_ring();
        let a0 = Rotation3::from_euler_angles(-0.5, 0.1, 0.7).into_inner();
        let q = with_linear_part(&system, &a0);
        let c = DVector::from_fn(12, |i, _| if i < 3 { 1e-9 } else { ((i * 7) % 5) as f64 - 2.0 });
        let energy_after_turn = |axis: Vector3<f64>, angle: f64| {
            c.dot(&with_linear_part(&system, &(Rotation3::new(axis * angle).into_inner() * a0)))
        };
        let h = 1e-6;
        let torque = Vector3::from_fn(|k, _| {
            let axis = Vector3::ith(k, 1.0);
            (energy_after_turn(axis, h) - energy_after_turn(axis, -h)) / (2.0 * h)
        });
        let size = system.bodies[0].size();
        let carried = 0.25;
        let residual = rigid_residual(&system, &q, &c, &[carried], &[true]);
        assert!((residual - torque.norm() / (carried * size)).abs() < 1e-6 * residual, "{residual}");
        assert_eq!(rigid_residual(&system, &q, &c, &[carried], &[false]), 0.0, "clamped bodies do not count");
    }

    #[test]
    fn a_straight_step_of_a_turn_about_a_distant_axis_becomes_the_exact_arc() {
        let system = one_ring();
        let base_rotation = Rotation3::from_euler_angles(0.3, -0.2, 0.9).into_inner();
        let mut base = with_linear_part(&system, &base_rotation);
        let centre = Vector3::new(1.0, 2.0, 3.0);
        // Turn by ω about the axis through `pivot`: the centre's velocity is ω × (c − pivot).
        let (omega, pivot) = (Vector3::new(0.1, -0.35, 0.25), Vector3::new(-4.0, 6.0, 1.5));
        let mut trial = with_linear_part(&system, &(base_rotation + omega.cross_matrix() * base_rotation));
        trial.rows_mut(0, 3).copy_from_slice((centre + omega.cross(&(centre - pivot))).as_slice());
        base.rows_mut(0, 3).copy_from_slice(centre.as_slice());
        let moved = screw_steps(&system, &base, &trial, &[true]);
        let rotation = Rotation3::new(omega).into_inner();
        let expected_centre = pivot + rotation * (centre - pivot);
        assert!((affine::translation(system.body_dofs(&moved, 0)) - expected_centre).norm() < 1e-12);
        let a = affine::linear_part(system.body_dofs(&moved, 0));
        assert!((a - rotation * base_rotation).norm() < 1e-12);
        // The chord (translation left straight) misses the arc by far more.
        let chord = affine::translation(system.body_dofs(&rotate_steps(&system, &base, &trial, &[true]), 0));
        assert!((chord - expected_centre).norm() > 0.1);
        // Tiny turns use the series: the same arc to rounding.
        let small = omega * 1e-6;
        let velocity = small.cross(&(centre - pivot));
        let series = screw_translation(&small, &velocity);
        let exact = (Rotation3::new(small).into_inner() - Matrix3::identity()) * (centre - pivot);
        assert!((series - exact).norm() < 1e-18 + 1e-9 * exact.norm(), "{series} vs {exact}");
    }
}
