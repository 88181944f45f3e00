//! Macroscopic deformation tests of the native-scale model (paper §3.2) and a finite
//! patch under loads: each builds a [`ContactSystem`],
//! adds its own energy terms, and minimizes.

pub mod bend_patch;
pub(crate) mod cylinder_wrap;
#[cfg(test)]
pub(crate) mod finite_differences;
pub mod finite_patch;
pub(crate) mod jet;
pub mod objective;
pub mod patch_objective;
pub mod periodic_cell;
pub mod periodic_cylinder;
pub mod point_loaded_disk;
pub mod remote_contact;
pub mod rigid_motion;
pub mod tiling;

pub use objective::{ScenarioObjective, Target};

use crate::newton::NewtonReport;
use crate::system::ContactSystem;
use nalgebra::DVector;
use std::time::Instant;

/// What every scenario reports about its solve.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SolveStats {
    /// Newton iterations over all stages.
    pub newton_iterations: usize,
    /// Whether every stage converged.
    pub converged: bool,
    /// Smallest surface gap between two bodies at the end (mm), up to the reach searched.
    pub min_distance: f64,
    /// Body pairs the exact intersection test finds interpenetrating (0 for a valid state).
    pub intersecting_pairs: usize,
    /// Wall-clock seconds of the solve.
    pub seconds: f64,
    /// Report of each Newton stage, in order.
    pub stages: Vec<NewtonReport>,
}

impl SolveStats {
    /// Summarizes the stages of a solve that ended at `q`, checking the final state
    /// with the exact intersection test.
    pub(crate) fn finish(stages: Vec<NewtonReport>, system: &ContactSystem, q: &DVector<f64>, start: Instant) -> Self {
        Self {
            newton_iterations: stages.iter().map(|s| s.iterations).sum(),
            converged: stages.iter().all(|s| s.termination.converged()),
            min_distance: system.min_gap(q, 10.0 * system.params.d_hat),
            intersecting_pairs: system.intersecting_pairs(q).len(),
            seconds: start.elapsed().as_secs_f64(),
            stages,
        }
    }
}
