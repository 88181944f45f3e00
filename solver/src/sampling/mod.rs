//! Sampling plans (paper §3.3): the probe jobs that trace a material's strain-space
//! boundaries, in two stages.
//!
//! Stage 0, per direction θ ∈ [0, π): the uniaxial limits, principal stretch pulled
//! toward stretch and toward compression with the orthogonal stretch free. Stage 1,
//! per θ and per level of the principal value strictly between those limits: the
//! extremes of the orthogonal value in both directions, the principal value held.
//! Bending is sampled the same way in (κp, κo).

mod bend_bisection;
mod plan;
mod run;

pub use bend_bisection::BISECTION_STEPS;
pub use plan::{level_probes, uniaxial_probes, Probe, ProbeKind, Sampling, Sign, Space};
pub use run::{check_bend_equilibrium, run_probe, ProbeSettings, ProbeValue, BEND_RESIDUAL_LIMIT};
