//! The solvers: the sparse [`newton`] method (with its [`limit_correction`] of steps), static
//! equilibrium by penalty continuation ([`statics`], started by [`pre_sag`]) and implicit-Euler
//! [`dynamics`].

pub mod dynamics;
pub mod limit_correction;
pub mod newton;
pub mod pre_sag;
pub mod statics;
