//! The material specification as JSON (serde): element shapes by name and a
//! periodic cell of instances. Every field a user writes is here; resolution
//! fields are optional with documented defaults.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A material: named element shapes and a periodic cell (lengths in mm).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    pub name: String,
    /// Length unit; only `"mm"` is accepted. Default `"mm"`.
    #[serde(default = "default_units")]
    pub units: String,
    /// Free text: where the design and its dimensions come from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Element shapes by name.
    pub elements: BTreeMap<String, ElementSpec>,
    pub cell: CellSpec,
}

fn default_units() -> String {
    "mm".to_string()
}

/// The shape of one element in its own frame, tagged by `"type"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ElementSpec {
    /// A ring in the frame's xy plane, centred at the origin.
    Torus {
        major_radius: f64,
        minor_radius: f64,
        /// Centreline segments; default `geometry::default_torus_segments`
        /// (centre-distance limits of interlocked tori within 1 %).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        segments: Option<usize>,
    },
    /// A cross-section swept along a closed curve.
    Tube {
        curve: CurveSpec,
        cross_section: CrossSectionSpec,
        /// Centreline segments; default `geometry::tube::default_tube_segments`
        /// (sagitta within 0.5 % of the section radius).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        segments: Option<usize>,
        /// Vertices around an elliptical section; default 24.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        segments_around: Option<usize>,
    },
    /// A hexagonal prism centred at the origin, in the xy plane, a corner on +x.
    HexPlate { circumradius: f64, thickness: f64 },
    /// Parts rigidly joined into one element.
    Composite { parts: Vec<PartSpec> },
    /// An uploaded closed mesh, inline: exactly one of OBJ text or base64 STL.
    Mesh {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        obj: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        stl_base64: Option<String>,
    },
}

/// A closed centre curve, tagged by `"type"` (see `geometry::ClosedCurve`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum CurveSpec {
    Circle { radius: f64 },
    TorusKnot { p: u32, q: u32, radius: f64, winding_radius: f64 },
    WavyRing { radius: f64, amplitude: f64, waves: u32 },
}

/// A cross-section: exactly one of `radius` (round) or `semi_axes` (elliptical:
/// along the curve's normal, then its binormal).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossSectionSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semi_axes: Option<[f64; 2]>,
}

/// One part of a composite, placed by x ↦ rotation·x + position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    pub element: ElementSpec,
    #[serde(default)]
    pub position: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<RotationSpec>,
}

/// A rotation by `degrees` about `axis` (right-hand rule; the axis need not be unit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotationSpec {
    pub axis: [f64; 3],
    pub degrees: f64,
}

/// The periodic cell: two in-plane lattice vectors (mm) and the instances in it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    pub lattice: [[f64; 2]; 2],
    pub instances: Vec<InstanceSpec>,
}

/// An element placed in the cell: its frame's origin at `position` (mm), rotated
/// by `rotation` (default none).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceSpec {
    pub element: String,
    #[serde(default)]
    pub position: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<RotationSpec>,
}
