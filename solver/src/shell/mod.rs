//! The macro-scale shell held inside strain-space boundaries (paper §3.4, §4.3).
//!
//! A flat triangle mesh of the sheet with node positions as unknowns: a
//! linear-triangle membrane on the Green strain, a per-triangle shape operator
//! (Gingold et al. 2004), both in the material frame, a weak regularizing
//! elastic material, and per-triangle `k·d̂³` penalties that keep every
//! triangle's strain point inside the stretch boundary and its curvature point
//! inside the bending boundary. Static equilibrium by Newton with a sparse
//! Cholesky factorization (faer), dynamics by implicit Euler as an incremental
//! potential. Units: SI throughout (`limits::units` holds the one conversion from
//! the native-scale boundaries). `docs/shell-convergence.md` explains the solver's
//! mechanisms.
//!
//! Layers, each using only those before it: `mesh` (the sheet, its topology and
//! rest state), `limits` (strain-space boundaries and their distance queries),
//! `energy` (kinematics, regularizer, penalties, the model and the objective),
//! `linalg` (the sparse Newton system), `solve` (Newton, statics, dynamics) and
//! `scenario` (a run described as data, its checks, the coarse start). Callers
//! use what is re-exported here.

#![warn(missing_docs)]

mod energy;
mod limits;
mod linalg;
mod mesh;
mod scenario;
mod solve;

pub mod fixtures;

pub use energy::model::{ShellMaterial, ShellModel};
pub use limits::boundary_shapes::{box_mesh, ellipsoid_mesh};
pub use limits::material_limits::{MaterialLimits, SplineDeparture};
pub use limits::strain_boundary::StrainBoundary;
pub use mesh::sheet::SheetMesh;
pub use scenario::input::{
    generated_nodes, material_limits, prepare_scenario, prepare_scenario_with_limits, scenario_problems,
    ScenarioProblem, MAX_NEWTON_ITERATIONS, MAX_SHEET_NODES, MAX_SPLINE_CELLS, MAX_TIME_STEPS, MIN_SPLINE_CELLS,
};
pub use scenario::{
    run_scenario, scenario_loads, ClampSpec, LimitDistance, MaterialSource, PointLoadSpec, PreparedScenario,
    RegularizerSpec, RunOutcome, RunReport, Scenario, SheetSpec, SolveSpec,
};
pub use solve::newton::SparseNewtonSettings;
pub use solve::statics::{solve_static, FirstStageStart, Stages};

/// Why a shell simulation could not be set up or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShellError {
    /// Invalid sheet, material or load description.
    #[error("invalid input: {0}")]
    Input(String),
    /// A strain-space boundary mesh is unusable.
    #[error("invalid boundary: {0}")]
    Boundary(String),
    /// The solver failed (degenerate elements, factorization failure).
    #[error("numerical failure: {0}")]
    Numerical(String),
}
