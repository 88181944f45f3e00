//! Physics of discrete interlocking materials (DIM), after "Beyond Chainmail".
//!
//! The modules follow the paper's pipeline: element `geometry` and the `material`
//! specification, `contact` potentials and CCD, affine `bodies`, the `newton`
//! minimizer, the deformation `scenarios` (periodic cell, paraboloid patch, finite
//! patch), `sampling` plans, strain-space `boundary` meshes, limit `metrics` and
//! `plots`, and the macro-scale `shell`.
//!
//! Units: lengths in millimetres, forces in newtons, energies in N·mm, unless a
//! module says otherwise (the macro-scale shell works in SI units).

#![warn(missing_docs)]

pub mod bodies;
pub mod boundary;
pub mod characterization;
pub mod comparison;
pub mod contact;
pub mod geometry;
pub mod material;
pub mod mesh_io;
pub mod metrics;
pub mod newton;
pub mod plots;
pub mod sampling;
pub mod scenarios;
pub mod shell;
pub mod strain;
pub mod system;

pub use nalgebra::{Matrix3, Vector2, Vector3};
