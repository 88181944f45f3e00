//! The solvers: the sparse [`newton`] method (with its line search and the
//! [`limit_correction`] of its steps), static equilibrium by penalty continuation
//! ([`statics`], started by [`pre_sag`]) and implicit-Euler [`dynamics`].

pub mod dynamics;
pub mod limit_correction;
mod line_search;
pub mod newton;
pub mod pre_sag;
pub mod statics;
