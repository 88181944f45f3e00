//! Running one probe job on the native-scale model.

use super::bend_bisection::solve_bend;
use super::plan::{Probe, ProbeKind, Sign, Space};
use crate::material::Material;
use crate::newton::NewtonSettings;
use crate::scenarios::bend_patch::{BendProbe, TargetSurface};
use crate::scenarios::periodic_cell::{run_cell_probe, CellProbe};
use crate::scenarios::periodic_cylinder::{run_cylinder_probe, CylinderProbe};
use crate::scenarios::{SolveStats, Target};
use crate::system::ContactParams;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Largest equilibrium residual ([`crate::scenarios::bend_patch::BendResult::residual`],
/// dimensionless: net force or torque over the load the curvature target puts on the patch)
/// of an accepted bending probe. Balanced states end at most at the Newton force tolerance
/// (1e-2); ten times it rejects only states clearly out of balance, never a converged one.
pub const BEND_RESIDUAL_LIMIT: f64 = 1e-1;

/// `Err` naming the imbalance when a bending probe ended with `residual` above
/// [`BEND_RESIDUAL_LIMIT`]; NaN (nothing pulled, no load to judge against) passes.
/// `axis_clearance` ([`crate::scenarios::bend_patch::BendResult::axis_clearance`], mm)
/// is named when finite: a body near the target torus's sweep axis is the usual reason (a dome
/// tighter than the patch can follow).
pub fn check_bend_equilibrium(
    key: &str,
    residual: f64,
    newton_iterations: usize,
    axis_clearance: f64,
) -> Result<(), String> {
    if residual > BEND_RESIDUAL_LIMIT {
        let axis = if axis_clearance.is_finite() {
            format!(
                "; the body centre closest to the target torus's sweep axis is {axis_clearance:.2} mm from it \
                 (a dome tighter than the patch can follow wraps bodies onto the axis)"
            )
        } else {
            String::new()
        };
        return Err(format!(
            "probe {key} ended out of equilibrium after {newton_iterations} Newton iterations: residual \
             {residual:.3e} (net force over load) is above {BEND_RESIDUAL_LIMIT}{axis}"
        ));
    }
    Ok(())
}

/// `Err` naming the problem when the solve of probe `key` left bodies interpenetrating or did
/// not converge.
pub(super) fn check_solve(key: &str, stats: &SolveStats) -> Result<(), String> {
    if stats.intersecting_pairs > 0 {
        return Err(format!("probe {key} ended with {} interpenetrating body pairs", stats.intersecting_pairs));
    }
    if !stats.converged {
        return Err(format!("probe {key} did not converge in {} Newton iterations", stats.newton_iterations));
    }
    Ok(())
}

/// How probes are run.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct ProbeSettings {
    /// Contact parameters of every scenario.
    pub contact: ContactParams,
    /// Weight w of the far stretch targets `½w(λ − λ̂)²` (N·mm).
    pub target_weight: f64,
    /// Weight that holds a stretch level (stiff: the level is feasible) (N·mm).
    pub hold_weight: f64,
    /// Weight w of the far curvature targets `½w(κ − κ̂)²` (N·mm³). Stiff next to the
    /// barrier: the target's pull, carried to the bodies by the ties, must hold contacts well
    /// inside d̂, where a contact stop is resolved in few Newton steps rather than crept up to
    /// through the barrier's faint tail.
    pub bend_target_weight: f64,
    /// Weight that holds a curvature level (N·mm³); stiff next to `bend_target_weight`.
    pub bend_hold_weight: f64,
    /// Far stretch targets are λ̂ = 1 ± this.
    pub stretch_reach: f64,
    /// Far curvature targets are κ̂ = ± this / (shortest lattice vector) (1/mm).
    pub bend_reach: f64,
    /// Bending patch radius, in shortest lattice vectors: a patch of N elements along its
    /// diameter (paper Fig. 8) has radius N/2.
    pub patch_radius_cells: f64,
    /// Height tie stiffness of the bending patch (N/mm per body).
    pub tie_stiffness: f64,
    /// Stiffness K (N·mm) of the bending patch's mean-stretch tie
    /// `½K[(λp − 1)² + (λo − 1)²]`, which keeps the patch from shrinking in-plane instead of
    /// bending (see [`crate::scenarios::bend_patch`]).
    pub stretch_tie_stiffness: f64,
    /// The surface bending patches are drawn toward.
    pub bend_surface: TargetSurface,
    /// Bending patches go on from a stop at a saddle (see
    /// [`crate::scenarios::bend_patch::BendProbe::escape_saddles`]): a boundary point is then
    /// a minimum of the patch's energy, never a state it would leave by itself.
    pub escape_saddles: bool,
    /// Stiffness of the periodic cylinder's image tie (N/mm).
    pub cylinder_image_stiffness: f64,
    /// Stiffness of the periodic cylinder's mean-radius tie (N/mm).
    pub cylinder_radius_stiffness: f64,
    /// Newton iteration cap of each in-plane and periodic-cylinder stage.
    pub newton_max_iterations: usize,
    /// Newton iteration cap of each bending stage: a patch curling to a limit past half a
    /// turn slides its interlocked elements along each other the whole way, far longer than
    /// the periodic cell needs.
    pub bend_newton_max_iterations: usize,
    /// Newton stopping tolerance on the scaled step (mm).
    pub step_tolerance: f64,
}

impl Default for ProbeSettings {
    fn default() -> Self {
        Self {
            contact: ContactParams::default(),
            target_weight: 1.0,
            hold_weight: 1e3,
            bend_target_weight: 100.0,
            bend_hold_weight: 1e5,
            stretch_reach: 0.8,
            bend_reach: 3.0,
            patch_radius_cells: 1.6,
            tie_stiffness: 1e3,
            stretch_tie_stiffness: 1e5,
            bend_surface: TargetSurface::Translation,
            escape_saddles: true,
            cylinder_image_stiffness: 1e4,
            cylinder_radius_stiffness: 1e4,
            newton_max_iterations: 1000,
            bend_newton_max_iterations: 2000,
            step_tolerance: 1e-4,
        }
    }
}

/// The boundary point a probe found.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ProbeValue {
    /// The point in its strain space: Green strain (Exx, Eyy, Exy), or curvature
    /// (κxx, κyy, κxy) in 1/mm; material frame.
    pub point: Vector3<f64>,
    /// Principal value reached: strain λp − 1, or κp (1/mm).
    pub principal: f64,
    /// Orthogonal value reached: λo − 1, or κo (1/mm).
    pub orthogonal: f64,
    /// The far target itself was reached: no contact limits this direction within the
    /// probe's reach, and the point only bounds the sampled region (paper §4.2: the 4-in-1
    /// chainmail's bending is limited by remote contacts, not by a constant-curvature stop).
    #[serde(default)]
    pub reached_target: bool,
    /// Set when the far target could not be reached in equilibrium and the point came from
    /// bisecting the target (`bend_bisection`): the extremized curvature (1/mm) of
    /// the highest verified equilibrium (the point; the boundary lies at or beyond it) and of
    /// the nearest target the solver did not reach.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bracket: Option<[f64; 2]>,
    /// A bending patch ended with elements in contact that are not neighbours at rest: it
    /// folded or wrapped onto itself, so the point measures the patch's size as much as the
    /// material ([`crate::scenarios::remote_contact`]).
    #[serde(default)]
    pub remote_contact: bool,
    /// Saddles of its energy a bending patch left on the way to its point
    /// ([`ProbeSettings::escape_saddles`]).
    #[serde(default)]
    pub saddle_escapes: usize,
    /// Newton iterations of the solve.
    pub newton_iterations: usize,
    /// Whether every Newton stage converged.
    pub converged: bool,
    /// Smallest surface gap between two bodies at the end (mm).
    pub min_distance: f64,
    /// Wall-clock seconds of the solve.
    pub seconds: f64,
}

impl ProbeSettings {
    /// The Newton settings of a probe.
    pub fn newton(&self) -> NewtonSettings {
        NewtonSettings {
            max_iterations: self.newton_max_iterations,
            step_tolerance: self.step_tolerance,
            ..NewtonSettings::default()
        }
    }

    /// The Newton settings of a bending probe (its own iteration cap).
    pub fn bend_newton(&self) -> NewtonSettings {
        NewtonSettings { max_iterations: self.bend_newton_max_iterations, ..self.newton() }
    }

    /// The far target on a principal stretch λ toward `sign`.
    pub fn far_stretch_target(&self, sign: Sign) -> Target {
        self.far_target(sign, 1.0, self.stretch_reach, self.target_weight)
    }

    /// The far target `center ± reach` toward `sign`, with weight `weight`.
    fn far_target(&self, sign: Sign, center: f64, reach: f64, weight: f64) -> Target {
        Target::Toward { value: center + sign.factor() * reach, weight }
    }

    /// The weights `(far target, level hold)` of a space's probes.
    fn weights(&self, space: Space) -> (f64, f64) {
        match space {
            Space::Stretch => (self.target_weight, self.hold_weight),
            Space::Bend => (self.bend_target_weight, self.bend_hold_weight),
        }
    }
}

fn shortest_cell_vector(material: &Material) -> f64 {
    material.lattice[0].norm().min(material.lattice[1].norm())
}

impl ProbeSettings {
    /// The far reach and the centre (rest value) of a probe's principal dof: λ around 1,
    /// or κ around 0 with reach `bend_reach` per shortest lattice vector.
    fn reach_and_center(&self, material: &Material, space: Space) -> (f64, f64) {
        match space {
            Space::Stretch => (self.stretch_reach, 1.0),
            Space::Bend => (self.bend_reach / shortest_cell_vector(material), 0.0),
        }
    }

    /// The targets `(principal, orthogonal, hold principal)` of a probe.
    fn targets(&self, material: &Material, probe: &Probe) -> (Target, Target, bool) {
        let (reach, center) = self.reach_and_center(material, probe.space);
        let (weight, hold_weight) = self.weights(probe.space);
        match probe.kind {
            ProbeKind::Uniaxial { direction } | ProbeKind::Periodic { direction } => {
                (self.far_target(direction, center, reach, weight), Target::Free, false)
            }
            ProbeKind::Level { level, direction, .. } => {
                // Levels are principal strains (λ − 1) or curvatures; the dof is λ or κ.
                let held = Target::Toward { value: level + center, weight: hold_weight };
                (held, self.far_target(direction, center, reach, weight), true)
            }
        }
    }

    /// The periodic-cylinder test of uniaxial bending at θ toward `sign` (far target as a
    /// uniaxial bending probe's).
    pub fn cylinder_probe(&self, material: &Material, theta: f64, sign: Sign) -> CylinderProbe {
        let (reach, center) = self.reach_and_center(material, Space::Bend);
        CylinderProbe {
            theta,
            curvature: self.far_target(sign, center, reach, self.bend_target_weight),
            image_tie_stiffness: self.cylinder_image_stiffness,
            radius_tie_stiffness: self.cylinder_radius_stiffness,
        }
    }

    /// The bending-patch test of a bend-space probe (patch radius and ties from these settings).
    pub fn bend_probe(&self, material: &Material, probe: &Probe) -> BendProbe {
        let (principal, orthogonal, hold_principal) = self.targets(material, probe);
        BendProbe {
            theta: probe.theta,
            principal,
            orthogonal,
            hold_principal,
            approach_weight: self.bend_target_weight,
            patch_radius: self.patch_radius_cells * shortest_cell_vector(material),
            tie_stiffness: self.tie_stiffness,
            stretch_tie_stiffness: self.stretch_tie_stiffness,
            surface: self.bend_surface,
            escape_saddles: self.escape_saddles,
        }
    }
}

/// Runs one probe from the rest state. An error says why no boundary point was found
/// (a bending patch ended out of equilibrium even with its target bisected, the solve did
/// not converge, or left bodies interpenetrating).
pub fn run_probe(material: &Material, probe: &Probe, settings: &ProbeSettings) -> Result<ProbeValue, String> {
    let newton = settings.newton();
    let (principal_reach, _) = settings.reach_and_center(material, probe.space);
    let mut bracket = None;
    let mut remote_contact = false;
    let mut saddle_escapes = 0;
    let (point, principal_value, orthogonal_value, stats): (Vector3<f64>, f64, f64, SolveStats) =
        match (probe.space, probe.kind) {
            (Space::Stretch, ProbeKind::Periodic { .. }) => {
                return Err(format!("probe {}: periodic-cylinder probes are bending probes", probe.key()));
            }
            (Space::Stretch, _) => {
                let (principal, orthogonal, hold) = settings.targets(material, probe);
                let cell = CellProbe {
                    theta: probe.theta,
                    principal,
                    orthogonal,
                    hold_principal: hold,
                    orthogonal_fixed: false,
                };
                let r = run_cell_probe(material, &cell, settings.contact.clone(), &newton);
                (r.green_strain, r.lambda_p - 1.0, r.lambda_o - 1.0, r.stats)
            }
            (Space::Bend, ProbeKind::Periodic { direction }) => {
                let cylinder = settings.cylinder_probe(material, probe.theta, direction);
                let r = run_cylinder_probe(material, &cylinder, settings.contact.clone(), &newton);
                (r.curvature, r.kappa, 0.0, r.stats)
            }
            (Space::Bend, _) => {
                let outcome = solve_bend(material, probe, settings)?;
                bracket = outcome.bracket;
                let r = outcome.result;
                remote_contact = r.remote_pairs > 0;
                saddle_escapes = r.saddle_escapes;
                let mut stats = r.stats;
                // Every solve the probe ran, bisection trials included.
                (stats.newton_iterations, stats.seconds) = (outcome.newton_iterations, outcome.seconds);
                (r.curvature, r.kappa_p, r.kappa_o, stats)
            }
        };
    check_solve(&probe.key(), &stats)?;
    let (extremized, far_value) = match probe.kind {
        ProbeKind::Uniaxial { direction } | ProbeKind::Periodic { direction } => {
            (principal_value, direction.factor() * principal_reach)
        }
        ProbeKind::Level { direction, .. } => (orthogonal_value, direction.factor() * principal_reach),
    };
    // Within 1 % of the reach from the far target (in strain or curvature units): the
    // target, not a contact, stopped it.
    let reached_target = (extremized - far_value).abs() < 0.01 * principal_reach;
    Ok(ProbeValue {
        point,
        principal: principal_value,
        orthogonal: orthogonal_value,
        reached_target,
        bracket,
        remote_contact,
        saddle_escapes,
        newton_iterations: stats.newton_iterations,
        converged: stats.converged,
        min_distance: stats.min_distance,
        seconds: stats.seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bend_equilibrium_rule_rejects_only_clear_imbalances_and_names_the_residual() {
        let infinite = f64::INFINITY;
        assert!(check_bend_equilibrium("bend/d0/uniaxial-pos", 2e-4, 359, 0.1).is_ok());
        assert!(check_bend_equilibrium("bend/d0/uniaxial-pos", BEND_RESIDUAL_LIMIT, 359, infinite).is_ok());
        assert!(check_bend_equilibrium("bend/d0/uniaxial-pos", f64::NAN, 1, infinite).is_ok());
        let error = check_bend_equilibrium("bend/d3/level1-pos", 2.8e3, 2000, infinite).unwrap_err();
        assert!(error.contains("bend/d3/level1-pos") && error.contains("2.800e3"), "{error}");
        assert!(!error.contains("sweep axis"), "{error}");
        let error = check_bend_equilibrium("bend/d1/level2-pos", 8.9e3, 2238, 0.004).unwrap_err();
        assert!(error.contains("0.00 mm") && error.contains("sweep axis"), "{error}");
    }
}
