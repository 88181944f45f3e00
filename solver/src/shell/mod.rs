//! The macro-scale shell held inside strain-space boundaries (paper §3.4, §4.3;
//! DESIGN §5).
//!
//! A flat triangle mesh of the sheet with node positions as unknowns: a
//! linear-triangle membrane on the Green strain, a per-triangle shape operator
//! (Gingold et al. 2004), both in the material frame, a weak regularizing
//! elastic material, and per-triangle `k·d̂³` penalties that keep every
//! triangle's strain point inside the stretch boundary and its curvature point
//! inside the bending boundary. Static equilibrium by Newton with a sparse
//! Cholesky factorization (faer), dynamics by implicit Euler as an incremental
//! potential. Units: SI throughout (see [`units`] for the one conversion from
//! the native-scale boundaries).
//!
//! Reading order: [`sheet`] and [`topology`] (the mesh), [`rest_state`],
//! [`membrane`], [`dihedral`], [`shape_operator`] (kinematics), [`regularizer`],
//! [`strain_boundary`] (with [`distance_grid`] and [`candidate_grid`]), [`penalty`] (energies), [`model`] (their sum,
//! with [`limit_queries`] reused between a line search and the next gradient),
//! [`loads`], [`objective`], [`sparse_system`] (with [`conjugate_gradients`]), [`newton`], [`pre_sag`], [`dynamics`]
//! (solvers), [`metrics`], [`scenario`] (a run described as data), [`scenario_input`] (its checks), [`bench`].

mod assembly_plan;
pub mod bench;
pub mod boundary_shapes;
pub mod candidate_grid;
pub mod coarse_start;
pub mod conjugate_gradients;
pub mod dihedral;
pub mod distance_grid;
pub mod dynamics;
pub mod hessian_sink;
mod limit_correction;
pub mod limit_queries;
pub mod loads;
pub mod membrane;
pub mod metrics;
pub mod model;
pub mod newton;
pub mod objective;
pub mod ordering;
pub mod penalty;
pub mod pre_sag;
pub mod prolongation;
pub mod regularizer;
pub mod rest_state;
pub mod scenario;
pub mod scenario_input;
pub mod shape_operator;
pub mod sheet;
pub mod smooth_distance;
pub mod sparse_system;
pub mod statics;
pub mod strain_boundary;
pub mod subnormal_flush;
pub mod topology;
pub mod units;

#[cfg(test)]
mod behaviour_tests;
#[cfg(test)]
mod model_tests;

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
