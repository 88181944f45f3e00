//! The material specification (JSON), its validation, and the validated
//! material: element shapes and a periodic cell of placed instances.
//!
//! Frames and units: the cell lies in the world xy plane, lengths in mm. An
//! instance places its element's frame: world point = rotation·x + position
//! (+ lattice offset m·t1 + n·t2 for the image in cell (m, n)).

mod budget;
mod build;
pub mod errors;
mod lattice;
pub mod limits;
mod placement;
mod rest_check;
pub mod spec;
mod validate;

#[cfg(test)]
mod tests_examples;
#[cfg(test)]
mod tests_validation;

pub use errors::{SpecError, ValidationError, ValidationErrors};
pub use spec::MaterialSpec;

use crate::geometry::ElementShape;
use nalgebra::{Matrix3, Vector2, Vector3};

/// A validated material, ready for simulation.
#[derive(Clone, Debug)]
pub struct Material {
    /// Name of the material, from its specification.
    pub name: String,
    /// Distinct element shapes, in the order of `shape_names`.
    pub shapes: Vec<ElementShape>,
    /// The spec's name of each shape.
    pub shape_names: Vec<String>,
    /// Reference lattice vectors t̄1, t̄2 in the xy plane (mm).
    pub lattice: [Vector2<f64>; 2],
    /// The instances of the cell, in spec order.
    pub instances: Vec<Instance>,
}

/// One element in the cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Instance {
    /// Index into `Material::shapes`.
    pub shape: usize,
    /// World position of the element frame's origin (mm).
    pub position: Vector3<f64>,
    /// Rotation of the element frame (element → world, proper orthogonal).
    pub rotation: Matrix3<f64>,
}

impl MaterialSpec {
    /// Reads a spec from JSON text. Errors name the field path, line and column
    /// (e.g. `elements.flat: missing field `minor_radius` at line 3 column 60`).
    pub fn from_json(text: &str) -> Result<MaterialSpec, SpecError> {
        let deserializer = &mut serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(deserializer).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if path == "." {
                SpecError { field: String::new(), message: inner.to_string() }
            } else {
                SpecError { message: format!("{path}: {inner}"), field: path }
            }
        })
    }

    /// The spec as pretty JSON; `from_json` of it gives back an equal spec.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a material spec always serializes")
    }
}
