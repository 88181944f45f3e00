//! The material specification as JSON (serde): element shapes by name and a
//! periodic cell of instances. Every field a user writes is here; resolution
//! fields are optional with documented defaults.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A material: named element shapes and a periodic cell (lengths in mm).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Name of the material.
    pub name: String,
    /// Length unit; only `"mm"` is accepted. Default `"mm"`.
    #[serde(default = "default_units")]
    pub units: String,
    /// Free text: where the design and its dimensions come from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Element shapes by name.
    pub elements: BTreeMap<String, ElementSpec>,
    /// The periodic cell of element instances.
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
        /// Radius of the centreline circle (mm).
        major_radius: f64,
        /// Radius of the tube's round section (mm).
        minor_radius: f64,
        /// Centreline segments; default `geometry::default_torus_segments`
        /// (centre-distance limits of interlocked tori within 1 %).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        segments: Option<usize>,
    },
    /// A cross-section swept along a closed curve.
    Tube {
        /// The closed centre curve.
        curve: CurveSpec,
        /// The section swept along the curve.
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
    HexPlate {
        /// Distance from the centre to a corner (mm).
        circumradius: f64,
        /// Extent along z (mm).
        thickness: f64,
    },
    /// Parts rigidly joined into one element.
    Composite {
        /// The parts, each placed in the element's frame.
        parts: Vec<PartSpec>,
    },
    /// An uploaded closed mesh, inline: exactly one of OBJ text or base64 STL.
    Mesh {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        /// Wavefront OBJ text of the mesh (mm).
        obj: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        /// Binary or ASCII STL of the mesh (mm), base64-encoded.
        stl_base64: Option<String>,
    },
}

/// A closed centre curve, tagged by `"type"` (see `geometry::ClosedCurve`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum CurveSpec {
    /// A circle in the xy plane.
    Circle {
        /// Radius (mm).
        radius: f64,
    },
    /// The (p, q) torus knot (see `geometry::ClosedCurve::TorusKnot`).
    TorusKnot {
        /// Turns around the z axis.
        p: u32,
        /// Turns around the core circle.
        q: u32,
        /// Major radius of the torus (mm).
        radius: f64,
        /// Minor radius of the torus (mm).
        winding_radius: f64,
    },
    /// A ring in the xy plane with height oscillations.
    WavyRing {
        /// Radius in the xy plane (mm).
        radius: f64,
        /// Height of the oscillation (mm).
        amplitude: f64,
        /// Number of oscillations per turn.
        waves: u32,
    },
}

/// A cross-section: exactly one of `radius` (round) or `semi_axes` (elliptical:
/// along the curve's normal, then its binormal).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossSectionSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Radius of a round section (mm).
    pub radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Semi-axes of an elliptical section (mm).
    pub semi_axes: Option<[f64; 2]>,
}

/// One part of a composite, placed by x ↦ rotation·x + position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// The part's shape.
    pub element: ElementSpec,
    #[serde(default)]
    /// Position of the part's origin in the element's frame (mm); default the origin.
    pub position: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Rotation of the part; default none.
    pub rotation: Option<RotationSpec>,
}

/// A rotation by `degrees` about `axis` (right-hand rule; the axis need not be unit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotationSpec {
    /// Rotation axis.
    pub axis: [f64; 3],
    /// Rotation angle (degrees).
    pub degrees: f64,
}

/// The periodic cell: two in-plane lattice vectors (mm) and the instances in it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    /// The two lattice vectors (mm).
    pub lattice: [[f64; 2]; 2],
    /// The elements placed in the cell.
    pub instances: Vec<InstanceSpec>,
}

/// An element placed in the cell: its frame's origin at `position` (mm), rotated
/// by `rotation` (default none).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceSpec {
    /// Name of the element shape, a key of `elements`.
    pub element: String,
    #[serde(default)]
    /// Position of the element's origin in the cell (mm); default the origin.
    pub position: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Rotation of the element; default none.
    pub rotation: Option<RotationSpec>,
}
