//! The start of a bending probe: the flat sheet wrapped rigidly onto the cylinder of its
//! curvature, as far as it goes without bringing two bodies closer than at rest.
//!
//! From the flat state a curvature target asks every body to follow the whole curvature at
//! once; CCD cuts those first Newton steps to a few percent, and the solve spends its first
//! hundreds of iterations on motion no contact resists. A body wrapped about the cylinder's
//! axis (parallel to do, at height 1/κ above the apex) keeps its arc length along dp and
//! turns with the surface normal, so the ties of both bending scenarios hold exactly: a
//! patch body stays on its target (the torus with κo = 0) at its rest arc lengths, and the
//! periodic cylinder's images stay their sources turned by κ times their offset along dp.

use crate::bodies::affine::{self, DOFS_PER_BODY};
use crate::system::ContactSystem;
use nalgebra::{DVector, Rotation3, Unit, Vector2, Vector3};

/// Steps of the march from flat toward the target curvature; each step's straight path is
/// certified by CCD, so the wrapped state is reachable from the flat one.
const WRAP_STEPS: usize = 32;

/// A cylinder's axes in the plane of the flat sheet, and its curvature dof.
pub(crate) struct CylinderWrap {
    /// Bending direction dp (unit, in-plane).
    pub dp: Vector2<f64>,
    /// Axis direction do (unit, in-plane).
    pub dor: Vector2<f64>,
    /// In-plane point the cylinder touches (the apex; arc lengths run from it) (mm).
    pub apex: Vector2<f64>,
    /// Index of κ (1/mm) in the dof vector.
    pub kappa_dof: usize,
    /// Where a body's height above the apex goes.
    pub heights: WrapHeights,
}

/// How a wrap carries a body's height: the two bending scenarios measure it differently.
pub(crate) enum WrapHeights {
    /// Each body keeps its own rest height as a vertical offset (the patch's surface tie
    /// measures a body's rise from its rest height at its current in-plane position).
    Vertical,
    /// A body's height above the apex (at `apex_height`, mm) is carried along the surface
    /// normal (the periodic cylinder turns whole poses about its axis).
    AlongNormal { apex_height: f64 },
}

impl CylinderWrap {
    /// `flat` (the sheet at rest, κ = 0) with every body wrapped onto the cylinder of
    /// curvature `kappa` (1/mm): the centre at in-plane offset u along dp goes to the circle
    /// point at arc length u (plus its height, see [`WrapHeights`]), its orientation turned
    /// by −κu about do.
    pub fn wrapped(&self, system: &ContactSystem, flat: &DVector<f64>, kappa: f64) -> DVector<f64> {
        let mut q = flat.clone();
        let axis = Unit::new_normalize(Vector3::new(self.dor.x, self.dor.y, 0.0));
        let dp = Vector3::new(self.dp.x, self.dp.y, 0.0);
        for body in 0..system.bodies.len() {
            let dofs = system.body_dofs(flat, body);
            let centre = affine::translation(dofs);
            let u = self.dp.dot(&(centre.xy() - self.apex));
            let angle = kappa * u;
            let (along, up) = if angle == 0.0 { (u, 0.0) } else { (angle.sin() / kappa, (1.0 - angle.cos()) / kappa) };
            let (normal_along, normal_up) = (-angle.sin(), angle.cos());
            let moved = match self.heights {
                WrapHeights::Vertical => centre + dp * (along - u) + Vector3::z() * up,
                WrapHeights::AlongNormal { apex_height } => {
                    let h = centre.z - apex_height;
                    centre + dp * (along - u + h * normal_along) + Vector3::z() * (up + h * (normal_up - 1.0))
                }
            };
            let turned = Rotation3::from_axis_angle(&axis, -angle).into_inner() * affine::linear_part(dofs);
            q.rows_mut(DOFS_PER_BODY * body, 3).copy_from_slice(moved.as_slice());
            q.rows_mut(DOFS_PER_BODY * body + 3, 9).copy_from_slice(turned.as_slice());
        }
        q[self.kappa_dof] = kappa;
        q
    }

    /// The flat sheet wrapped toward curvature `toward` (1/mm) in [`WRAP_STEPS`] equal
    /// steps, stopping before the first step whose path CCD does not certify or whose state
    /// brings a pair closer than `min(d̂, the flat state's smallest gap)`: no contact is
    /// stronger at the start than at rest. Returns `flat` itself when not even the first
    /// step qualifies.
    pub fn pre_wrap(&self, system: &ContactSystem, flat: &DVector<f64>, toward: f64) -> DVector<f64> {
        let d_hat = system.params.d_hat;
        let margin = system.min_gap(flat, d_hat).min(d_hat);
        let mut last = flat.clone();
        for step in 1..=WRAP_STEPS {
            let next = self.wrapped(system, flat, toward * step as f64 / WRAP_STEPS as f64);
            if system.max_step(&last, &(&next - &last)) < 1.0 || system.min_gap(&next, d_hat) < margin {
                break;
            }
            last = next;
        }
        last
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Material, MaterialSpec};
    use crate::scenarios::bend_patch::{bend_patch_system, TargetSurface};
    use crate::system::ContactParams;

    fn threefold() -> Material {
        let spec = MaterialSpec::from_json(include_str!("../../../examples/threefold-chainmail.json")).unwrap();
        spec.validate().unwrap()
    }

    /// A patch of 1.6 lattice vectors' radius and its wrap at θ = 0.3 rad.
    fn patch(material: &Material) -> (ContactSystem, CylinderWrap) {
        let radius = 1.6 * material.lattice[0].norm().min(material.lattice[1].norm());
        let system = bend_patch_system(material, radius, TargetSurface::Torus, ContactParams::default());
        let theta: f64 = 0.3;
        let wrap = CylinderWrap {
            dp: Vector2::new(theta.cos(), theta.sin()),
            dor: Vector2::new(-theta.sin(), theta.cos()),
            apex: material.instances[0].position.xy(),
            kappa_dof: system.first_extra_dof(),
            heights: WrapHeights::Vertical,
        };
        (system, wrap)
    }

    #[test]
    fn wrapped_bodies_stay_rigid_and_keep_their_arc_length_and_axial_position() {
        let material = threefold();
        let (system, wrap) = patch(&material);
        let flat = system.rest_dofs();
        let kappa = 0.2;
        let q = wrap.wrapped(&system, &flat, kappa);
        assert_eq!(q[wrap.kappa_dof], kappa);
        for body in 0..system.bodies.len() {
            let (before, after) = (system.body_dofs(&flat, body), system.body_dofs(&q, body));
            let (a0, a1) = (affine::linear_part(before), affine::linear_part(after));
            let strain = a1.transpose() * a1 - a0.transpose() * a0;
            assert!(strain.norm() < 1e-12, "body {body} deformed by {}", strain.norm());
            assert!((a1.determinant() - a0.determinant()).abs() < 1e-12);
            // The centre lies on the circle of curvature κ at arc length u, at its axial v.
            let (p0, p1) = (affine::translation(before), affine::translation(after));
            let u = wrap.dp.dot(&(p0.xy() - wrap.apex));
            let (along, up) = (wrap.dp.dot(&(p1.xy() - wrap.apex)), p1.z - p0.z);
            let arc = (kappa * along).atan2(1.0 - kappa * up) / kappa;
            assert!(
                (arc - u).abs() < 1e-12 && ((along * kappa).powi(2) + (1.0 - kappa * up).powi(2) - 1.0).abs() < 1e-12
            );
            assert!((wrap.dor.dot(&(p1.xy() - p0.xy()))).abs() < 1e-12);
        }
        // The wrap of κ = 0 is the flat sheet itself.
        assert_eq!(wrap.wrapped(&system, &flat, 0.0), flat);
    }

    #[test]
    fn the_march_stops_before_contact_in_a_certified_intersection_free_state() {
        let material = threefold();
        let (system, wrap) = patch(&material);
        let flat = system.rest_dofs();
        let toward = 3.0 / material.lattice[0].norm();
        let q = wrap.pre_wrap(&system, &flat, toward);
        let kappa = q[wrap.kappa_dof];
        assert!(kappa > 0.0 && kappa < toward, "κ = {kappa} of {toward}");
        assert!(system.intersecting_pairs(&q).is_empty());
        let d_hat = system.params.d_hat;
        let margin = system.min_gap(&flat, d_hat).min(d_hat);
        assert!(system.min_gap(&q, d_hat) >= margin);
        // It stopped for a reason: one more step of the march breaks a condition.
        let next = wrap.wrapped(&system, &flat, kappa + toward / WRAP_STEPS as f64);
        assert!(system.max_step(&q, &(&next - &q)) < 1.0 || system.min_gap(&next, d_hat) < margin);
    }
}
