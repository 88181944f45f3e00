//! Static equilibrium with penalty continuation: Newton is run on a sequence of
//! penalty stiffnesses growing tenfold up to the material's k, each stage
//! started from the previous equilibrium. A cubic penalty has no curvature at
//! d = 0, so Newton from a state far inside the limits overshoots badly when k
//! is large; from the previous stage's equilibrium every active strain point
//! sits just outside its boundary, where Newton on `k d³` converges fast.
//! The first stage starts from the pre-sag of `x` ([`crate::shell::solve::pre_sag`]): a flat
//! sheet has no out-of-plane membrane stiffness to carry a transverse load; or
//! from a given start, such as a coarser sheet's first-stage equilibrium
//! carried over ([`crate::shell::scenario::prolongation`]; nested iteration).

use crate::shell::energy::loads::Loads;
use crate::shell::energy::model::ShellModel;
use crate::shell::energy::objective::{Inertia, ShellObjective};
use crate::shell::linalg::sparse_system::SparseSystem;
use crate::shell::solve::newton::{minimize_sparse, SparseNewtonReport, SparseNewtonSettings, SparseNewtonTermination};
use crate::shell::solve::pre_sag::pre_sag;
use crate::shell::ShellError;
use nalgebra::Vector3;

/// Decades of penalty continuation before the final stage.
pub const CONTINUATION_DECADES: i32 = 6;

/// Where the first continuation stage starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FirstStageStart {
    /// From the pre-sag of the given positions.
    PreSag,
    /// From the given positions themselves.
    Given,
}

/// How far the continuation goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stages {
    /// Every stage up to the material's k: static equilibrium.
    All,
    /// The first (softest) stage alone: the start a coarse sheet hands a finer one.
    First,
}

/// Solves for static equilibrium from `x` (pre-sagged under the first stage's
/// penalty before Newton starts, if `start` says so), or through the first
/// stage alone; the reported iterations sum the stages' factorizations, the
/// pre-sag's included. Leaves `model` at the last stage's penalty stiffness.
pub fn solve_static(
    model: &mut ShellModel,
    loads: &Loads,
    x: &mut [Vector3<f64>],
    settings: &SparseNewtonSettings,
    start: FirstStageStart,
    stages: Stages,
) -> Result<SparseNewtonReport, ShellError> {
    let last_decade = match stages {
        Stages::All => 0,
        Stages::First => CONTINUATION_DECADES,
    };
    let mut system = SparseSystem::new(&model.sheet.nodes, &loads.clamped, &model.coupled_node_sets())?;
    let mut pre_sag_factorizations = 0;
    if start == FirstStageStart::PreSag {
        model.set_penalty_scale(10f64.powi(-CONTINUATION_DECADES));
        pre_sag_factorizations = pre_sag(&ShellObjective::new(model, loads, None), x, &mut system)?.factorizations;
    }
    let decades = PenaltyDecades { first: CONTINUATION_DECADES, last: last_decade };
    let mut report = penalty_stages(model, loads, None, x, &mut system, settings, decades)?;
    report.iterations += pre_sag_factorizations;
    Ok(report)
}

/// The penalty stiffnesses of a continuation: k·10^−`first` … k·10^−`last`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PenaltyDecades {
    /// Decades below k of the first stage.
    pub first: i32,
    /// Decades below k of the last stage (0: the material's k).
    pub last: i32,
}

/// Newton on the penalty stiffnesses of `decades` in tenfold
/// steps, each stage started from the previous one's result; stages softer
/// than the material's k stop at 100× the force tolerance (they only lead the
/// way). `inertia` makes each stage an implicit Euler step's minimization. The
/// report sums the stages' factorizations; `model` is left at the last stage's
/// penalty stiffness.
pub fn penalty_stages(
    model: &mut ShellModel,
    loads: &Loads,
    inertia: Option<&Inertia>,
    x: &mut [Vector3<f64>],
    system: &mut SparseSystem,
    settings: &SparseNewtonSettings,
    decades: PenaltyDecades,
) -> Result<SparseNewtonReport, ShellError> {
    let mut total =
        SparseNewtonReport { iterations: 0, termination: SparseNewtonTermination::MaxIterations, energy: 0.0 };
    for decade in (decades.last..=decades.first).rev() {
        model.set_penalty_scale(10f64.powi(-decade));
        let stage = if decade == 0 {
            *settings
        } else {
            SparseNewtonSettings { force_tolerance: settings.force_tolerance * 100.0, ..*settings }
        };
        let report = minimize_sparse(&ShellObjective::new(model, loads, inertia), x, system, &stage)?;
        total.iterations += report.iterations;
        total.termination = report.termination;
        total.energy = report.energy;
    }
    Ok(total)
}
