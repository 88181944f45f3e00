//! The bending patch's [`PatchRule`]: each body's step taken as a screw motion
//! ([`screw_steps`]), and the patch's equilibrium residual.
//!
//! Steps. Bending turns every off-centre body by up to κ·R (about 0.6 rad at the limits)
//! about the centre of curvature; a straight step in the affine matrix turns it by
//! stretching, which the quartic orthogonality potential punishes, and moves its centre along
//! the chord.
//!
//! Residual. The patch is loaded by its curvature targets: the far target (or a level's
//! hold) pulls κ with `P = Σ w|κ − κ̂|` (N·mm²), which the ties pass to the bodies. A unit
//! change of κ lifts a body at in-plane distance r by ½r², so the pull is carried by body
//! forces of about `F = P / Σ_b ½r_b²` (N). The residual is the largest of each body's net
//! force over F, its net torque over F times its size ([`rigid_residual`]), and the net
//! generalized force on each free κ over P: 1 means an imbalance as large as the load. Near
//! a reached target P vanishes; it is then judged against 1 % of the pull the stage started
//! with. It is the stopping rule ([`Objective::force_residual`], `residual ≤
//! force_tolerance`): a step rule both accepts stuck states far from balance and keeps
//! balanced patches creeping along neutral rotations without end.

use super::PatchTies;
use crate::scenarios::objective::{ScenarioObjective, Target};
use crate::scenarios::patch_objective::{PatchObjective, PatchRule};
use crate::scenarios::rigid_motion::{rigid_residual, screw_steps};
use crate::system::ContactSystem;
use nalgebra::DVector;

/// Fraction of the starting pull below which the load scale is not taken smaller.
const PULL_FLOOR: f64 = 1e-2;

/// Screw-motion steps, the residual of the module docs, and abandoning a patch wrapped onto
/// its target's sweep axis.
pub(super) struct BendRule<'a> {
    /// `Σ_b ½r_b²` over the bodies' rest offsets from the patch centre (mm²).
    lever: f64,
    /// The smallest pull the residual is judged against (N·mm²).
    pull_floor: f64,
    ties: &'a PatchTies,
    /// Axis clearance (mm) below which the solve is abandoned.
    abandon_below: f64,
}

/// The bending objective over `inner` starting at `start`, its residual's load floor
/// [`PULL_FLOOR`] times the pull at `pull_reference` (the start, or for a hold the state its
/// approach started from: after the approach the hold barely pulls); `rest_offsets` are the
/// bodies' in-plane rest distances r_b from the patch centre (mm); a state with a body centre
/// closer than `abandon_below` (mm) to the singular set of the target of `ties` is abandoned.
pub(super) fn bend_objective<'a>(
    inner: ScenarioObjective<'a>,
    start: &DVector<f64>,
    pull_reference: &DVector<f64>,
    rest_offsets: &[f64],
    ties: &'a PatchTies,
    abandon_below: f64,
) -> PatchObjective<'a, BendRule<'a>> {
    let lever = rest_offsets.iter().map(|r| 0.5 * r * r).sum();
    let pull_floor = PULL_FLOOR * pull(&inner, pull_reference);
    PatchObjective::new(inner, BendRule { lever, pull_floor, ties, abandon_below }, start)
}

impl PatchRule for BendRule<'_> {
    fn abandoned(&self, q: &DVector<f64>) -> bool {
        self.ties.axis_clearance(q) < self.abandon_below
    }

    fn retract(&self, system: &ContactSystem, iterate: &DVector<f64>, q: &DVector<f64>) -> DVector<f64> {
        let mut moved = screw_steps(system, iterate, q, &vec![true; system.bodies.len()]);
        self.ties.carry_coordinates(q, &mut moved);
        moved
    }

    fn residual(&self, objective: &ScenarioObjective, q: &DVector<f64>, gradient: &DVector<f64>) -> Option<f64> {
        let load = pull(objective, q).max(self.pull_floor);
        if load <= 0.0 || self.lever <= 0.0 {
            return None;
        }
        let system = objective.system;
        let bodies = system.bodies.len();
        let carried = vec![load / self.lever; bodies];
        let body_residual = rigid_residual(system, q, gradient, &carried, &vec![true; bodies]);
        let kappa = system.first_extra_dof()..system.first_extra_dof() + 2;
        let kappa_residual =
            kappa.filter(|&dof| !objective.fixed[dof]).map(|dof| gradient[dof].abs() / load).fold(0.0, f64::max);
        // A body's surface coordinates carry forces (N) like its centre.
        let coordinates = system.first_extra_dof() + 2..system.dofs();
        let coordinate_residual = coordinates.map(|dof| gradient[dof].abs() / carried[0]).fold(0.0, f64::max);
        Some(body_residual.max(kappa_residual).max(coordinate_residual))
    }
}

/// `P = Σ w|q − q̂|` over the targets on free dofs (N·mm²).
fn pull(objective: &ScenarioObjective, q: &DVector<f64>) -> f64 {
    objective
        .targets
        .iter()
        .filter(|(dof, _)| !objective.fixed[*dof])
        .map(|(dof, target)| match *target {
            Target::Free => 0.0,
            Target::Toward { value, weight } => weight * (q[*dof] - value).abs(),
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::newton::Objective;
    use crate::scenarios::objective::ExtraEnergy;
    use crate::system::{Body, BodyCopy, ContactParams};
    use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};
    use std::sync::Arc;

    /// A constant force `f` (N) on body 0's centre: the potential `−f·p`.
    struct Push(Vector3<f64>);

    impl ExtraEnergy for Push {
        fn extra(&self, q: &DVector<f64>, derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
            if let Some((g, _)) = derivatives {
                g.fixed_rows_mut::<3>(0).axpy(-1.0, &self.0, 1.0);
            }
            -self.0.dot(&q.fixed_rows::<3>(0))
        }
    }

    fn one_ring_with_curvatures() -> ContactSystem {
        let shape = crate::geometry::torus(2.5, 0.5, crate::geometry::default_torus_segments(2.5, 0.5)).unwrap();
        let body = Body::placed(Arc::new(shape), &Vector3::new(1.0, 2.0, 0.0), &Matrix3::identity());
        ContactSystem::new(
            vec![body],
            vec![BodyCopy { body: 0, shift: Vec::new() }],
            Vec::new(),
            2,
            ContactParams::default(),
        )
    }

    /// Torus ties of the single ring (only their frame and surface matter here): apex at
    /// its rest centre, dp along x.
    fn ties_of(system: &ContactSystem) -> PatchTies {
        use super::super::bent_surface::ImplicitSurface;
        use super::super::{patch_frame::PatchFrame, stretch_tie::StretchTie, surface_tie::SurfaceTie, Ties};
        let center = system.bodies[0].rest_center;
        let frame = PatchFrame {
            dp: Vector2::new(1.0, 0.0),
            dor: Vector2::new(0.0, 1.0),
            center: center.xy(),
            rest_heights: vec![center.z],
            kappa_dof: 12,
        };
        let surface = ImplicitSurface::Torus;
        let ties = Ties::Implicit {
            surface: SurfaceTie { stiffness: 0.0, project_hessians: true, surface },
            stretch: StretchTie::new([vec![0.0], vec![0.0]], 0.0, true, surface),
        };
        PatchTies { frame, ties }
    }

    #[test]
    fn a_patch_wrapped_onto_the_sweep_axis_is_abandoned() {
        let system = one_ring_with_curvatures();
        let objective = ScenarioObjective {
            system: &system,
            targets: vec![(13, Target::Toward { value: 0.4, weight: 1.0 })],
            extra: &Push(Vector3::zeros()),
            fixed: vec![false; 14],
            extra_scales: vec![1.0, 1.0],
        };
        let ties = ties_of(&system);
        let mut q = system.rest_dofs();
        let bend = bend_objective(objective, &q, &q, &[3.0], &ties, 0.1);
        q[13] = 0.2; // κo: the sweep axis runs 5 mm above the apex
        assert!(!bend.abandoned(&q), "a body at the apex is 5 mm from the axis");
        q[2] += 4.95;
        assert!(bend.abandoned(&q), "0.05 mm from the axis");
        q[2] -= 0.2;
        assert!(!bend.abandoned(&q), "0.25 mm from the axis");
    }

    #[test]
    fn residual_is_the_imbalance_over_the_load_the_target_puts_on_the_patch() {
        let system = one_ring_with_curvatures();
        let (value, weight, force) = (0.4, 50.0, Vector3::new(0.0, 3.0, 4.0));
        let push = Push(force);
        let objective = ScenarioObjective {
            system: &system,
            targets: vec![(12, Target::Toward { value, weight }), (13, Target::Free)],
            extra: &push,
            fixed: vec![false; 14],
            extra_scales: vec![1.0, 1.0],
        };
        let start = system.rest_dofs();
        let offset = 3.0; // the body's rest distance from the patch centre (mm)
        let lever = 0.5 * offset * offset;
        let ties = ties_of(&system);
        let mut bend = bend_objective(objective, &start, &start, &[offset], &ties, 0.0);
        let mut q = start.clone();
        q[12] = 0.1;
        // Pull P = w|κ − κ̂| = 15; the body carries F = P/(½r²) and is pushed by |f| = 5.
        let load = weight * (value - 0.1);
        let expected = (force.norm() / (load / lever)).max(1.0); // κ's own imbalance is the whole pull
        assert!((bend.residual_at(&q).unwrap() - expected).abs() < 1e-12);
        // At the target the load is the floor (1 % of the starting pull w·κ̂ = 20), and κ
        // has no imbalance left.
        let floor = PULL_FLOOR * weight * value;
        q[12] = value;
        let at_target = bend.residual_at(&q).unwrap();
        assert!((at_target - force.norm() / (floor / lever)).abs() < 1e-9, "{at_target}");
    }
}
