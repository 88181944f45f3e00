//! The one place the `dim` binary gets its pipeline from.

use std::sync::Arc;
use worker::trivial::TrivialPipeline;
use worker::Pipeline;

/// The pipeline `dim serve` and `dim worker` run: the echo pipeline until the solver pipeline
/// (`worker::solver_pipeline::SolverPipeline`) is wired in here.
pub fn default_pipeline() -> Arc<dyn Pipeline> {
    Arc::new(TrivialPipeline)
}
