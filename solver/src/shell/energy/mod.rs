//! The energies of the shell model and their derivatives: kinematics ([`membrane`],
//! [`dihedral`], [`shape_operator`]), the weak [`regularizer`], the limit [`penalty`], their sum
//! over the sheet ([`model`]), external [`loads`], and the [`objective`] Newton minimizes.

pub mod dihedral;
pub mod loads;
pub mod membrane;
pub mod model;
pub mod objective;
pub mod penalty;
pub mod regularizer;
pub mod shape_operator;

#[cfg(test)]
mod model_tests;
