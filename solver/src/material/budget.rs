//! The work a spec asks for, counted from the spec alone before any geometry is built, so that
//! validation's memory and time stay proportional to what the limits allow.

use super::build::{closed_curve, section_of};
use super::errors::Report;
use super::limits::{MAX_PARTS_PER_ELEMENT, MAX_VERTICES_PER_CELL, MAX_VERTICES_PER_ELEMENT};
use super::spec::ElementSpec;
use crate::geometry::curve::MAX_DEFAULT_SEGMENTS;
use crate::geometry::tube::{default_tube_segments, DEFAULT_SEGMENTS_AROUND};
use crate::geometry::{default_torus_segments, CrossSection};

/// What building one element would allocate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct ElementBudget {
    /// Vertices of the built shape (polyline samples, mesh vertices), summed over parts.
    /// Uploaded meshes count 0 here: their size is known once parsed (and bounded by the
    /// request's size), and the cell total is checked again on the built shapes.
    pub vertices: usize,
    /// Leaf parts (1 for anything but a composite).
    pub parts: usize,
}

/// The budget of `spec`, with defaults resolved as building resolves them (a tube whose curve
/// is invalid counts the largest default, since its own default is undefined).
pub(crate) fn element_budget(spec: &ElementSpec) -> ElementBudget {
    match spec {
        ElementSpec::Torus { major_radius, minor_radius, segments } => ElementBudget {
            vertices: segments.unwrap_or_else(|| default_torus_segments(*major_radius, *minor_radius)),
            parts: 1,
        },
        ElementSpec::Tube { curve, cross_section, segments, segments_around } => {
            let section = section_of(cross_section);
            let along = segments.unwrap_or_else(|| {
                let curve = closed_curve(curve);
                match (&section, curve.check()) {
                    (Some(section), Ok(())) => default_tube_segments(&curve, section),
                    _ => MAX_DEFAULT_SEGMENTS,
                }
            });
            let around = match section {
                Some(CrossSection::Ellipse { .. }) => segments_around.unwrap_or(DEFAULT_SEGMENTS_AROUND),
                _ => 1,
            };
            ElementBudget { vertices: along.saturating_mul(around), parts: 1 }
        }
        ElementSpec::HexPlate { .. } => ElementBudget { vertices: 12, parts: 1 },
        ElementSpec::Mesh { .. } => ElementBudget { vertices: 0, parts: 1 },
        ElementSpec::Composite { parts } => {
            parts.iter().map(|part| element_budget(&part.element)).fold(ElementBudget::default(), |sum, part| {
                ElementBudget {
                    vertices: sum.vertices.saturating_add(part.vertices),
                    parts: sum.parts.saturating_add(part.parts),
                }
            })
        }
    }
}

/// Reports an element over the per-element limits under `field`; whether it is within them.
pub(crate) fn check_element_budget(budget: ElementBudget, field: &str, report: &mut Report) -> bool {
    let mut ok = true;
    if budget.parts > MAX_PARTS_PER_ELEMENT {
        report.add(
            format!("{field}.parts"),
            format!("has {} parts, more than the limit of {MAX_PARTS_PER_ELEMENT}", budget.parts),
        );
        ok = false;
    }
    if budget.vertices > MAX_VERTICES_PER_ELEMENT {
        report.add(
            field,
            format!("would have {} vertices, more than the limit of {MAX_VERTICES_PER_ELEMENT}", budget.vertices),
        );
        ok = false;
    }
    ok
}

/// Reports a cell whose instances together have more than [`MAX_VERTICES_PER_CELL`] vertices
/// (each instance counting its element's); whether it is within the limit.
pub(crate) fn check_cell_vertices(vertices: usize, report: &mut Report) -> bool {
    if vertices > MAX_VERTICES_PER_CELL {
        report.add(
            "cell.instances",
            format!(
                "the instances have {vertices} vertices in all, more than the limit of {MAX_VERTICES_PER_CELL} \
                 (use fewer or coarser elements)"
            ),
        );
        return false;
    }
    true
}
