//! The one place the `dim` binary gets its pipeline from.

use solver::sampling::ProbeSettings;
use std::sync::Arc;
use worker::solver_pipeline::SolverPipeline;
use worker::Pipeline;

/// The pipeline `dim serve`, `dim worker` and `dim characterize` run: native-scale probes.
pub fn default_pipeline() -> Arc<dyn Pipeline> {
    Arc::new(SolverPipeline::new(ProbeSettings::default()))
}
