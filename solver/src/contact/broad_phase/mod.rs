//! Broad phase: axis-aligned bounding boxes of primitives (inflated by the barrier
//! activation distance and a step's motion) and a bounding volume hierarchy built
//! once per body and refitted cheaply as the body moves.

mod aabb;
mod bvh;

pub use aabb::Aabb;
pub use bvh::{overlapping_pairs, Bvh, BvhError};
