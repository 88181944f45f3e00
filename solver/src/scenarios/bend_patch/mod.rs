//! The bending test on a finite patch (paper §3.2, eq. 4).
//!
//! A disk patch of the tiled material is drawn toward a target surface with principal
//! curvatures (κp, κo) along `dp`, `do` at angle θ (`C' = 0`), apex at the patch centre.
//! The curvatures are the two extra dofs. The paper's target is the paraboloid
//! `z = A'u² + B'v²` (κ = 2A'); the default here is the translation surface of the two
//! principal circles (`translation_tie`), with the same curvatures at the apex but exactly
//! cylindrical under uniaxial bending, so the curvature along dp stays uniform over the
//! patch however far it wraps (on the paraboloid it is concentrated at the apex and a large
//! patch folds there like a hinge), and with no singular point (the torus of `bent_surface`,
//! also cylindrical, has a sweep axis that domes wrap onto). The paper's formulation itself,
//! centres reparameterized onto the paraboloid with no tie, is `centre_graph`. Elsewhere two
//! ties make the patch follow the surface:
//! - each body's centre is tied to the surface by a stiff quadratic penalty (the paper
//!   "encourages" the curvature rather than enforcing it), so element points stay linear in
//!   the body dofs (`surface_tie`, or `translation_tie` toward each body's own surface point);
//! - the patch's mean in-plane stretch, measured along the surface, is held at 1
//!   (`stretch_tie`, `translation_tie`). Without it a patch "bends" by shrinking in-plane and
//!   reaches curvatures tighter than one element; with it the probe measures the curvature at
//!   which contact stops the patch from following the surface without global in-plane
//!   strain, while bodies stay free to rotate and to rearrange locally.

mod bend_objective;
pub(crate) mod bent_surface;
mod centre_graph;
mod patch_frame;
mod saddle_escape;
mod stretch_tie;
mod surface_tie;
mod translation_tie;

pub use bent_surface::TargetSurface;

use super::objective::{ExtraEnergy, ScenarioObjective, Target};
use super::patch_objective::PatchObjective;
use super::remote_contact::remote_pairs;
use super::tiling::{all_pairs, disk_patch_bodies};
use super::SolveStats;
use crate::material::Material;
use crate::newton::{minimize, NewtonReport, NewtonSettings, Objective};
use crate::system::{BodyCopy, ContactParams, ContactSystem};
use bend_objective::{bend_objective, BendRule};
use bent_surface::ImplicitSurface;
use centre_graph::{CentreGraph, OnGraph};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use patch_frame::PatchFrame;
use std::time::Instant;
use stretch_tie::StretchTie;
use surface_tie::SurfaceTie;
use translation_tie::TranslationTie;

/// A bending solve is abandoned once a body centre is within this fraction of the patch radius
/// of the target torus's sweep axis.
const ABANDON_AXIS_FRACTION: f64 = 0.01;

/// One bending probe: targets on the principal curvatures (1/mm) at angle θ.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct BendProbe {
    /// Principal direction θ (radians, material frame).
    pub theta: f64,
    /// Target on κp (1/mm).
    pub principal: Target,
    /// Target on κo (1/mm).
    pub orthogonal: Target,
    /// Hold κp where the first stage left it while the orthogonal target acts.
    pub hold_principal: bool,
    /// Weight (N·mm²) of the pull that first brings κp toward a held target, before the hold's
    /// own (stiff) weight acts: a stiff hold from the flat patch forces it into a jam short of
    /// the level, a gentle pull lets its elements slide there as a uniaxial probe's do.
    pub approach_weight: f64,
    /// Patch radius (mm).
    pub patch_radius: f64,
    /// Stiffness k of the surface tie (N/mm per body; unused on [`TargetSurface::Graph`],
    /// which has no tie).
    pub tie_stiffness: f64,
    /// Stiffness K of the mean-stretch tie `½K[(λp − 1)² + (λo − 1)²]` (N·mm; 0: no tie;
    /// unused on [`TargetSurface::Graph`]).
    pub stretch_tie_stiffness: f64,
    /// The surface the patch is drawn toward.
    pub surface: TargetSurface,
    /// Go on from a converged state that is a saddle rather than a minimum
    /// ([`saddle_escape`]), at most [`MAX_SADDLE_ESCAPES`] times (translation and torus
    /// surfaces; the paper's graph keeps its stop).
    pub escape_saddles: bool,
}

/// Escapes from saddles a bending probe makes at most.
pub const MAX_SADDLE_ESCAPES: usize = 3;

/// The state a bending probe reached.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BendResult {
    /// Principal direction θ (radians, material frame).
    pub theta: f64,
    /// Principal curvature κp reached (1/mm).
    pub kappa_p: f64,
    /// Orthogonal curvature κo reached (1/mm).
    pub kappa_o: f64,
    /// Curvature tensor (κxx, κyy, κxy) in the material frame (1/mm).
    pub curvature: Vector3<f64>,
    /// Mean in-plane stretches (λp, λo) of the patch along the surface (1 = no global
    /// in-plane strain).
    pub mean_stretch: (f64, f64),
    /// Bodies in the patch.
    pub bodies: usize,
    /// Equilibrium residual of the final stage (dimensionless; see `bend_objective`): the
    /// largest net force (torque) on a body, or net generalized force on a free curvature,
    /// over the load the curvature target puts on it; NaN when nothing pulls. The solve stops
    /// when it is at most the Newton force tolerance; a probe that ends above
    /// [`crate::sampling::BEND_RESIDUAL_LIMIT`] is failed.
    pub residual: f64,
    /// Smallest distance of a body centre from the target torus's sweep axis (mm; infinite
    /// for κo = 0 and on the surfaces without a singular set): near zero, the patch wrapped a
    /// dome tighter than the torus can follow.
    pub axis_clearance: f64,
    /// Body pairs within the barrier's reach at the end that are not neighbours at rest
    /// ([`crate::scenarios::remote_contact`]): when any, the patch folded or wrapped onto
    /// itself and its limit depends on its size.
    pub remote_pairs: usize,
    /// Saddles the solve left ([`BendProbe::escape_saddles`]): each time it converged, the
    /// state was a saddle, and it went on from just beside it.
    pub saddle_escapes: usize,
    /// How the solve went.
    pub stats: SolveStats,
    #[serde(skip)]
    /// Final generalized coordinates of the contact system (not serialized).
    pub dofs: DVector<f64>,
}

/// Both ties of the patch as one scenario energy.
struct PatchTies {
    frame: PatchFrame,
    ties: Ties,
}

/// The ties, by how the target surface is written.
enum Ties {
    /// A residual of each body's centre, and arc lengths measured from its position.
    Implicit { surface: SurfaceTie, stretch: StretchTie },
    /// The translation surface, on each body's own surface coordinates.
    Translation(TranslationTie),
    /// No tie: the centres lie on the paraboloid's graph (`centre_graph`); `stretches` only
    /// measures (stiffness 0).
    Graph { stretches: StretchTie, project_hessians: bool },
}

impl ExtraEnergy for PatchTies {
    fn extra(&self, q: &DVector<f64>, mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        match &self.ties {
            Ties::Implicit { surface, stretch } => {
                let tie = surface.energy(&self.frame, q, derivatives.as_mut().map(|(g, h)| (&mut **g, &mut **h)));
                tie + stretch.energy(&self.frame, q, derivatives)
            }
            Ties::Translation(tie) => tie.energy(&self.frame, q, derivatives),
            Ties::Graph { .. } => 0.0,
        }
    }
    fn follow(&self, q: &DVector<f64>) {
        if let Ties::Implicit { stretch, .. } = &self.ties {
            stretch.follow(&self.frame, q);
        }
    }
}

impl PatchTies {
    /// Smallest distance of a body centre from the target's singular set (mm; infinite when
    /// it has none).
    fn axis_clearance(&self, q: &DVector<f64>) -> f64 {
        match &self.ties {
            Ties::Implicit { surface, .. } => self.frame.axis_clearance(q, surface.surface),
            Ties::Translation(_) | Ties::Graph { .. } => f64::INFINITY,
        }
    }

    /// The patch's mean stretches (λp, λo).
    fn stretches(&self, q: &DVector<f64>) -> (f64, f64) {
        match &self.ties {
            Ties::Implicit { stretch, .. } => stretch.stretches(&self.frame, q),
            Ties::Translation(tie) => tie.stretches(q),
            Ties::Graph { stretches, .. } => stretches.stretches(&self.frame, q),
        }
    }

    /// See [`TranslationTie::carry_coordinates`]; nothing for an implicit surface.
    fn carry_coordinates(&self, linear: &DVector<f64>, moved: &mut DVector<f64>) {
        if let Ties::Translation(tie) = &self.ties {
            tie.carry_coordinates(&self.frame, linear, moved);
        }
    }

    /// `q`, a flat or cylindrically wrapped sheet, with the ties' own dofs where it puts them.
    fn started(&self, q: DVector<f64>) -> DVector<f64> {
        match &self.ties {
            Ties::Implicit { .. } | Ties::Graph { .. } => q,
            Ties::Translation(tie) => tie.at_rest_coordinates(q),
        }
    }

    /// The graph the body heights lie on, for the surface without ties.
    fn graph(&self) -> Option<CentreGraph<'_>> {
        match &self.ties {
            Ties::Graph { project_hessians, .. } => {
                Some(CentreGraph { frame: &self.frame, project_hessians: *project_hessians })
            }
            _ => None,
        }
    }
}

/// One stage's Newton objective: the patch drawn by its ties, or on the graph.
enum StageObjective<'a> {
    Ties(PatchObjective<'a, BendRule<'a>>),
    Graph(OnGraph<'a>),
}

impl StageObjective<'_> {
    /// Minimizes from `q` (in place; on the graph, `q` ends lifted onto it).
    fn minimize(&mut self, q: &mut DVector<f64>, settings: &NewtonSettings) -> NewtonReport {
        match self {
            StageObjective::Ties(patch) => minimize(patch, q, settings),
            StageObjective::Graph(on_graph) => {
                let report = minimize(on_graph, q, settings);
                *q = on_graph.graph.lift(q);
                report
            }
        }
    }

    /// The equilibrium residual at `q`.
    fn residual(&mut self, q: &DVector<f64>) -> Option<f64> {
        match self {
            StageObjective::Ties(patch) => patch.residual_at(q),
            StageObjective::Graph(on_graph) => on_graph.residual_at(q),
        }
    }
}

/// Extra dofs of a bending patch of `bodies` bodies on `surface`: κp and κo, and on the
/// translation surface each body's two surface coordinates.
fn extra_dofs(surface: TargetSurface, bodies: usize) -> usize {
    match surface {
        TargetSurface::Translation => 2 + 2 * bodies,
        _ => 2,
    }
}

/// The contact system of a bending patch of `radius` (mm) on `surface`: every body once,
/// every pair may touch, and after the bodies' dofs the extra ones: κp and κo, and on the
/// translation surface each body's two surface coordinates.
pub fn bend_patch_system(
    material: &Material,
    radius: f64,
    surface: TargetSurface,
    params: ContactParams,
) -> ContactSystem {
    let bodies = disk_patch_bodies(material, radius);
    let count = bodies.len();
    let copies = (0..count).map(|body| BodyCopy { body, shift: Vec::new() }).collect();
    ContactSystem::new(bodies, copies, all_pairs(count), extra_dofs(surface, count), params)
}

/// Runs one bending probe from the flat rest state.
pub fn run_bend_probe(
    material: &Material,
    probe: &BendProbe,
    params: ContactParams,
    settings: &NewtonSettings,
) -> BendResult {
    solve_bend_probe(material, probe, params, settings, None)
}

/// Runs the bending probe `probe` from `from`, the dofs of an earlier probe of the same patch
/// whose κp already sits where `probe` holds it: a level probe runs only its second stage.
pub fn continue_bend_probe(
    material: &Material,
    probe: &BendProbe,
    params: ContactParams,
    settings: &NewtonSettings,
    from: &DVector<f64>,
) -> BendResult {
    solve_bend_probe(material, probe, params, settings, Some(from))
}

/// [`run_bend_probe`] from `from`, or from rest.
fn solve_bend_probe(
    material: &Material,
    probe: &BendProbe,
    params: ContactParams,
    settings: &NewtonSettings,
    from: Option<&DVector<f64>>,
) -> BendResult {
    let start = Instant::now();
    let system = bend_patch_system(material, probe.patch_radius, probe.surface, params);
    let count = system.bodies.len();
    let center = material.instances[0].position.xy();
    let kappa_dof = system.first_extra_dof();
    let rest_offsets: Vec<f64> = system.bodies.iter().map(|b| (b.rest_center.xy() - center).norm()).collect();
    let ties = patch_ties(&system, center, probe);
    // Near the torus's sweep axis a body has no well-defined arc length along do: a state
    // measured there is not trusted, and a solve that gets there does not come back.
    let abandon_below = ABANDON_AXIS_FRACTION * probe.patch_radius;
    // A unit change of κ moves the rim by ½R², the dof's length scale; surface coordinates
    // are lengths.
    let mut scales = vec![0.5 * probe.patch_radius * probe.patch_radius; 2];
    scales.resize(system.extra_dofs, 1.0);
    let mut q = match (from, probe.principal) {
        (Some(from), _) => from.clone(),
        (None, Target::Toward { value, .. }) => {
            ties.started(ties.frame.wrap().pre_wrap(&system, &system.rest_dofs(), value))
        }
        (None, Target::Free) => ties.started(system.rest_dofs()),
    };
    if let (None, Some(graph)) = (from, ties.graph()) {
        q = graph.lift_if_reachable(&system, &system.rest_dofs(), q);
    }
    // One stage's objective: `targets` on the dofs not `fixed`, from `start`, its residual's load
    // floor from the pull at `pull_reference` (see `bend_objective`).
    let (system_ref, ties_ref, scales_ref, offsets_ref) = (&system, &ties, &scales, &rest_offsets);
    let stage = move |targets, fixed, start: &DVector<f64>, pull_reference: &DVector<f64>| {
        let extra_scales = scales_ref.clone();
        let inner = ScenarioObjective { system: system_ref, targets, extra: ties_ref, fixed, extra_scales };
        let patch = bend_objective(inner, start, pull_reference, offsets_ref, ties_ref, abandon_below);
        match ties_ref.graph() {
            Some(graph) => StageObjective::Graph(OnGraph::new(patch, graph, start)),
            None => StageObjective::Ties(patch),
        }
    };
    let mut fixed = vec![false; system.dofs()];
    let mut stages = Vec::new();
    let mut approach_iterations = 0;
    let mut targets = vec![(kappa_dof, probe.principal), (kappa_dof + 1, probe.orthogonal)];
    if probe.hold_principal && from.is_some() {
        fixed[kappa_dof] = true;
        targets = vec![(kappa_dof + 1, probe.orthogonal)];
    } else if probe.hold_principal {
        let unapproached = q.clone();
        if let Target::Toward { value, .. } = probe.principal {
            let approach = vec![(kappa_dof, Target::Toward { value, weight: probe.approach_weight })];
            let mut objective = stage(approach, fixed.clone(), &q, &q);
            // Only where the hold starts: its iterations count, its termination does not.
            approach_iterations = objective.minimize(&mut q, settings).iterations;
        }
        let mut objective = stage(vec![(kappa_dof, probe.principal)], fixed.clone(), &q, &unapproached);
        stages.push(objective.minimize(&mut q, settings));
        fixed[kappa_dof] = true;
        targets = vec![(kappa_dof + 1, probe.orthogonal)];
    }
    let mut objective = stage(targets, fixed, &q, &q);
    stages.push(objective.minimize(&mut q, settings));
    let escapes = if probe.escape_saddles { MAX_SADDLE_ESCAPES } else { 0 };
    let mut saddle_escapes = 0;
    for _ in 0..escapes {
        let converged = stages.last().is_some_and(|stage| stage.termination.converged());
        let StageObjective::Ties(patch) = &mut objective else { break };
        if !converged {
            break;
        }
        let Some(escaped) = saddle_escape::escape(patch, &q) else { break };
        q = escaped;
        saddle_escapes += 1;
        stages.push(objective.minimize(&mut q, settings));
    }
    let residual = objective.residual(&q).unwrap_or(f64::NAN);
    let (kappa_p, kappa_o) = (q[kappa_dof], q[kappa_dof + 1]);
    let axis_clearance = ties.axis_clearance(&q);
    let remote_pairs = remote_pairs(&system, &q).len();
    let mut stats = SolveStats::finish(stages, &system, &q, start);
    stats.newton_iterations += approach_iterations;
    BendResult {
        theta: probe.theta,
        kappa_p,
        kappa_o,
        curvature: crate::strain::curvature_tensor(probe.theta, kappa_p, kappa_o),
        mean_stretch: ties.stretches(&q),
        bodies: count,
        residual,
        axis_clearance,
        remote_pairs,
        saddle_escapes,
        stats,
        dofs: q,
    }
}

/// The ties of `probe` on the patch `system` whose target's apex is over `center`.
fn patch_ties(system: &ContactSystem, center: Vector2<f64>, probe: &BendProbe) -> PatchTies {
    let (theta_cos, theta_sin) = (probe.theta.cos(), probe.theta.sin());
    let (dp, dor) = (Vector2::new(theta_cos, theta_sin), Vector2::new(-theta_sin, theta_cos));
    let project_hessians = system.params.project_hessians;
    let frame = PatchFrame {
        dp,
        dor,
        center,
        rest_heights: system.bodies.iter().map(|b| b.rest_center.z).collect(),
        kappa_dof: system.first_extra_dof(),
    };
    let rest_along = |direction: Vector2<f64>| -> Vec<f64> {
        system.bodies.iter().map(|b| direction.dot(&(b.rest_center.xy() - center))).collect()
    };
    let rest = [rest_along(dp), rest_along(dor)];
    let ties = match probe.surface.implicit() {
        Some(surface) => Ties::Implicit {
            surface: SurfaceTie { stiffness: probe.tie_stiffness, project_hessians, surface },
            stretch: StretchTie::new(rest, probe.stretch_tie_stiffness, project_hessians, surface),
        },
        None if probe.surface == TargetSurface::Graph => Ties::Graph {
            stretches: StretchTie::new(rest, 0.0, project_hessians, ImplicitSurface::Paraboloid),
            project_hessians,
        },
        None => Ties::Translation(TranslationTie {
            surface_stiffness: probe.tie_stiffness,
            stretch_stiffness: probe.stretch_tie_stiffness,
            rest,
            coordinate_dof: system.first_extra_dof() + 2,
            project_hessians,
        }),
    };
    PatchTies { frame, ties }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::MaterialSpec;
    use crate::sampling::{Probe, ProbeKind, ProbeSettings, Sign, Space};

    #[test]
    fn a_patch_wrapped_onto_the_cylinder_sits_on_its_target_at_rest_stretch() {
        let spec = MaterialSpec::from_json(include_str!("../../../../examples/scale-mail.json")).unwrap();
        let material = spec.validate().unwrap();
        let probe = Probe {
            space: Space::Bend,
            direction_index: 0,
            theta: 0.7,
            kind: ProbeKind::Uniaxial { direction: Sign::Positive },
        };
        for surface in [TargetSurface::Torus, TargetSurface::Translation] {
            let bend = BendProbe { surface, ..ProbeSettings::default().bend_probe(&material, &probe) };
            let system = bend_patch_system(&material, bend.patch_radius, surface, ContactParams::default());
            let ties = patch_ties(&system, material.instances[0].position.xy(), &bend);
            for kappa in [0.1, -0.25] {
                let q = ties.started(ties.frame.wrap().wrapped(&system, &system.rest_dofs(), kappa));
                let off_target = ties.extra(&q, None) / bend.tie_stiffness;
                assert!(off_target < 1e-24, "{surface:?}, κ = {kappa}: ½Σ Q² = {off_target}");
                let (lambda_p, lambda_o) = ties.stretches(&q);
                assert!((lambda_p - 1.0).abs() < 1e-12 && (lambda_o - 1.0).abs() < 1e-12, "{lambda_p} {lambda_o}");
            }
        }
    }
}
