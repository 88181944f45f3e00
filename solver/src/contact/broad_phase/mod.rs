//! Broad phase: axis-aligned bounding boxes of primitives (inflated by the barrier
//! activation distance and a step's motion) and a bounding volume hierarchy built
//! once per body at rest and traversed through the body's current motion.

mod aabb;
mod bvh;

pub use aabb::Aabb;
pub use bvh::{for_each_overlapping_pair, Bvh, PlacedBvh};
