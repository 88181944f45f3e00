//! Validation: a specification to a material, or every problem with it.

use super::budget::{check_cell_vertices, check_element_budget, element_budget};
use super::build::build_element;
use super::errors::{Report, ValidationErrors};
use super::limits::{
    MAX_DESCRIPTION_CHARS, MAX_ELEMENTS, MAX_EXTENT, MAX_INSTANCES_PER_CELL, MAX_NAME_CHARS, MAX_NEIGHBOUR_RANGE,
    MIN_LATTICE_SINE,
};
use super::placement::{checked_position, checked_rotation};
use super::rest_check::report_rest_interpenetrations;
use super::spec::MaterialSpec;
use super::{Instance, Material};
use nalgebra::Vector2;

impl MaterialSpec {
    /// Checks the spec and builds the material, or returns **every** problem,
    /// each naming its field: units other than "mm"; non-finite or non-positive
    /// sizes, a torus whose minor radius is not below its major radius, tubes
    /// that run into themselves; open, non-manifold, inverted or degenerate
    /// meshes; sizes, vertex, part and element counts and name lengths beyond
    /// the limits of `limits` (counted before anything is built); a degenerate lattice; zero
    /// or too many instances, unknown element names, bad placements; and, once
    /// all of that is right, elements that interpenetrate at rest, in the cell
    /// or with periodic images.
    pub fn validate(&self) -> Result<Material, ValidationErrors> {
        let mut report = Report::default();
        if self.units != "mm" {
            report.add("units", format!("only \"mm\" is supported, got \"{}\"", self.units));
        }
        self.check_texts(&mut report);
        // Count the work first: nothing is built when an element or the cell is over its limits.
        let budgets: Vec<_> = self.elements.values().map(element_budget).collect();
        let within: Vec<bool> = self
            .elements
            .keys()
            .zip(&budgets)
            .map(|(name, budget)| check_element_budget(*budget, &format!("elements.{name}"), &mut report))
            .collect();
        let planned_vertices = self.cell_vertices(|k| budgets[k].vertices);
        let mut cell_within = check_cell_vertices(planned_vertices, &mut report);
        if self.elements.len() > MAX_ELEMENTS {
            let count = self.elements.len();
            report.add("elements", format!("{count} element shapes, more than the limit of {MAX_ELEMENTS}"));
            cell_within = false;
        }
        let mut shapes = Vec::new();
        let mut shape_names = Vec::new();
        let mut shapes_ok = true;
        for ((name, element), within) in self.elements.iter().zip(within) {
            let built = if within && cell_within {
                build_element(element, &format!("elements.{name}"), &mut report)
            } else {
                None
            };
            match built {
                Some(shape) => shapes.push(shape),
                None => shapes_ok = false,
            }
            shape_names.push(name.clone());
        }
        // Uploaded meshes count once parsed.
        if shapes_ok && !check_cell_vertices(self.cell_vertices(|k| shapes[k].vertices.len()), &mut report) {
            shapes_ok = false;
        }
        let lattice = self.checked_lattice(&mut report);
        let instances = self.checked_instances(&shape_names, &mut report);
        if let (true, Some(lattice), Some(instances)) = (shapes_ok, lattice, instances) {
            let material = Material { name: self.name.clone(), shapes, shape_names, lattice, instances };
            let range = material.neighbour_range();
            if range > MAX_NEIGHBOUR_RANGE as f64 {
                report.add(
                    "cell.lattice",
                    format!("the elements reach {range} cells away; at most {MAX_NEIGHBOUR_RANGE} are allowed (lattice too small for its elements)"),
                );
            } else if report.0.is_empty() {
                report_rest_interpenetrations(&material, &mut report);
                if report.0.is_empty() {
                    return Ok(material);
                }
            }
        }
        Err(ValidationErrors(report.0))
    }

    /// Reports an empty or over-long name and an over-long description.
    fn check_texts(&self, report: &mut Report) {
        if self.name.trim().is_empty() {
            report.add("name", "must not be empty");
        } else if self.name.chars().count() > MAX_NAME_CHARS {
            report.add("name", format!("is {} characters long, more than {MAX_NAME_CHARS}", self.name.chars().count()));
        }
        if let Some(longest) = self.elements.keys().map(|name| name.chars().count()).max() {
            if longest > MAX_NAME_CHARS {
                report.add(
                    "elements",
                    format!("an element name is {longest} characters long, more than {MAX_NAME_CHARS}"),
                );
            }
        }
        let description = self.description.as_deref().map_or(0, |d| d.chars().count());
        if description > MAX_DESCRIPTION_CHARS {
            report.add("description", format!("is {description} characters long, more than {MAX_DESCRIPTION_CHARS}"));
        }
    }

    /// The vertices of every instance's element together, given each element's count by its
    /// index in `elements` (an instance of an unknown element counts 0; it is reported apart).
    fn cell_vertices(&self, vertices_of: impl Fn(usize) -> usize) -> usize {
        self.cell.instances.iter().fold(0, |sum, instance| {
            let count = self.elements.keys().position(|name| *name == instance.element).map_or(0, &vertices_of);
            sum.saturating_add(count)
        })
    }

    fn checked_lattice(&self, report: &mut Report) -> Option<[Vector2<f64>; 2]> {
        let [a, b] = self.cell.lattice.map(Vector2::from);
        let mut ok = true;
        for (k, t) in [a, b].iter().enumerate() {
            let length = t.norm();
            if !length.is_finite() || length == 0.0 || length > MAX_EXTENT {
                report.add(
                    format!("cell.lattice[{k}]"),
                    format!("must be a finite, non-zero vector at most {MAX_EXTENT} mm long, got {:?}", [t.x, t.y]),
                );
                ok = false;
            }
        }
        if ok {
            let sine = a.perp(&b).abs() / (a.norm() * b.norm());
            if sine < MIN_LATTICE_SINE {
                report.add("cell.lattice", format!("the lattice vectors are (nearly) parallel: the cell has near-zero area (sine of their angle {sine:.2e} < {MIN_LATTICE_SINE})"));
                ok = false;
            }
        }
        ok.then_some([a, b])
    }

    fn checked_instances(&self, shape_names: &[String], report: &mut Report) -> Option<Vec<Instance>> {
        let specs = &self.cell.instances;
        if specs.is_empty() {
            report.add("cell.instances", "the cell needs at least one instance");
            return None;
        }
        if specs.len() > MAX_INSTANCES_PER_CELL {
            report.add(
                "cell.instances",
                format!("{} instances, more than the limit of {MAX_INSTANCES_PER_CELL}", specs.len()),
            );
            return None;
        }
        let mut instances = Vec::new();
        for (k, spec) in specs.iter().enumerate() {
            let field = format!("cell.instances[{k}]");
            let shape = shape_names.iter().position(|n| *n == spec.element);
            if shape.is_none() {
                report.add(
                    format!("{field}.element"),
                    format!("no element is named \"{}\" (known: {})", spec.element, shape_names.join(", ")),
                );
            }
            let position = checked_position(&spec.position, &format!("{field}.position"), report);
            let rotation = checked_rotation(&spec.rotation, &format!("{field}.rotation"), report);
            if let (Some(shape), Some(position), Some(rotation)) = (shape, position, rotation) {
                instances.push(Instance { shape, position, rotation });
            }
        }
        (instances.len() == specs.len()).then_some(instances)
    }
}
