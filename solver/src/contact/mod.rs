//! Incremental Potential Contact (Li et al. 2020) between rigid elements, with the
//! conventions of the IPC Toolkit: squared distances, a distance *type* chosen once
//! per primitive pair and passed down, and a thickness offset `d_min` for tubes
//! modelled as centrelines (Li et al. 2021, "Codimensional Incremental Potential
//! Contact").
//!
//! One concept per file:
//! - [`distance`]: squared distances of point–triangle and edge–edge pairs, with
//!   gradients and Hessians, built from point–point, point–line, point–plane and
//!   line–line families;
//! - [`barrier`]: the clamped log barrier and its derivatives;
//! - [`mollifier`]: the edge–edge mollifier for nearly parallel edges;
//! - [`psd`]: projection of per-pair Hessians to positive semi-definite;
//! - [`pair_potential`]: the barrier potential of one primitive pair;
//! - [`ccd`]: continuous collision detection with a minimum separation;
//! - [`broad_phase`]: candidate pairs from a bounding volume hierarchy per body,
//!   built at rest and traversed through the body's motion.
//!
//! All functions take plain `nalgebra` vectors in world space (mm) and return plain
//! data; nothing here allocates per pair.

pub mod barrier;
pub mod broad_phase;
pub mod ccd;
mod cross_product;
pub mod distance;
pub mod mollifier;
pub mod pair_potential;
pub mod psd;
#[cfg(test)]
pub(crate) mod test_support;
mod vertex_jacobian;

pub use psd::project_to_psd;
