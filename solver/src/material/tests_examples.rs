//! Every file in `examples/` validates, and its elements are interlocked for
//! real: linking numbers of the centrelines (computed from the spec, so that
//! elliptical mesh tubes are covered too) give each element the number of
//! linked neighbours its design says, and validation shows nothing touches.

use super::build::closed_curve;
use super::errors::Report;
use super::placement::checked_rotation;
use super::spec::{CrossSectionSpec, ElementSpec};
use super::{Material, MaterialSpec};
use crate::geometry::tube::default_tube_segments;
use crate::geometry::{default_torus_segments, linking_number, ClosedCurve, CrossSection};
use nalgebra::Vector3;
use std::path::PathBuf;

/// Linked neighbours of each instance, by example file.
const EXPECTED_LINKS: &[(&str, &[usize])] = &[
    ("square-4in1.json", &[4, 2, 2]),
    ("european-4in1.json", &[4, 4]),
    ("threefold-chainmail.json", &[6]),
    ("threefold-chainmail-elliptical.json", &[6]),
    ("torus-knot.json", &[4]),
    ("scale-mail.json", &[6]),
];

fn examples_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

/// The closed centre curves of an element in its frame, at the resolution the
/// shape is built with.
fn centrelines(spec: &ElementSpec) -> Vec<Vec<Vector3<f64>>> {
    match spec {
        ElementSpec::Torus { major_radius, minor_radius, segments } => {
            let n = segments.unwrap_or_else(|| default_torus_segments(*major_radius, *minor_radius));
            vec![ClosedCurve::Circle { radius: *major_radius }.sample(n)]
        }
        ElementSpec::Tube { curve, cross_section: CrossSectionSpec { radius, semi_axes }, segments, .. } => {
            let curve = closed_curve(curve);
            let section = match (radius, semi_axes) {
                (Some(radius), _) => CrossSection::Circle { radius: *radius },
                (_, Some(semi_axes)) => CrossSection::Ellipse { semi_axes: *semi_axes },
                _ => unreachable!("validated"),
            };
            vec![curve.sample(segments.unwrap_or_else(|| default_tube_segments(&curve, &section)))]
        }
        ElementSpec::Composite { parts } => parts
            .iter()
            .flat_map(|part| {
                let rotation = checked_rotation(&part.rotation, "", &mut Report::default()).unwrap();
                let shift = Vector3::from(part.position);
                centrelines(&part.element).into_iter().map(move |c| c.iter().map(|p| rotation * p + shift).collect())
            })
            .collect(),
        ElementSpec::HexPlate { .. } | ElementSpec::Mesh { .. } => Vec::new(),
    }
}

/// For each instance, how many other elements (in the cell or images) it is linked with.
fn linked_neighbours(spec: &MaterialSpec, material: &Material) -> Vec<usize> {
    let world_curves = |i: usize, offset: [i32; 2]| -> Vec<Vec<Vector3<f64>>> {
        let instance = &material.instances[i];
        let shift = instance.position + material.lattice_shift(offset);
        centrelines(&spec.elements[&material.shape_names[instance.shape]])
            .iter()
            .map(|c| c.iter().map(|p| instance.rotation * p + shift).collect())
            .collect()
    };
    let mut offsets = material.neighbour_offsets();
    offsets.push([0, 0]);
    (0..material.instances.len())
        .map(|i| {
            let mine = world_curves(i, [0, 0]);
            let mut count = 0;
            for j in 0..material.instances.len() {
                for &offset in &offsets {
                    if offset == [0, 0] && i == j {
                        continue;
                    }
                    let theirs = world_curves(j, offset);
                    if mine.iter().any(|a| theirs.iter().any(|b| linking_number(a, b) != 0)) {
                        count += 1;
                    }
                }
            }
            count
        })
        .collect()
}

#[test]
fn every_example_validates_and_is_interlocked() {
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(examples_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let file = path.file_name().unwrap().to_string_lossy().to_string();
        let spec =
            MaterialSpec::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap_or_else(|e| panic!("{file}: {e}"));
        let material = spec.validate().unwrap_or_else(|e| panic!("{file}: {e}"));
        let expected =
            EXPECTED_LINKS.iter().find(|(f, _)| *f == file).unwrap_or_else(|| panic!("{file}: no expected links"));
        assert_eq!(linked_neighbours(&spec, &material), expected.1, "{file}: linked neighbours per instance");
        assert_eq!(MaterialSpec::from_json(&spec.to_json()).unwrap(), spec, "{file}: round trip");
        seen.push(file);
    }
    assert_eq!(seen.len(), EXPECTED_LINKS.len(), "every example checked: {seen:?}");
}

#[test]
fn square_example_is_exactly_the_documented_spec() {
    let text = std::fs::read_to_string(examples_dir().join("square-4in1.json")).unwrap();
    let spec = MaterialSpec::from_json(&text).unwrap();
    assert_eq!(spec.cell.lattice, [[7.0, 0.0], [0.0, 7.0]]);
    assert_eq!(spec.elements["flat"], ElementSpec::Torus { major_radius: 2.5, minor_radius: 0.5, segments: None });
    assert_eq!(spec.cell.instances[2].rotation.as_ref().map(|r| (r.axis, r.degrees)), Some(([0.0, 1.0, 0.0], 90.0)));
}

#[test]
fn two_interlocked_default_tori_have_linking_number_one() {
    let n = default_torus_segments(2.5, 0.5);
    let a = ClosedCurve::Circle { radius: 2.5 }.sample(n);
    let stand = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    for d in [1.0 + 1e-9, 2.5, 4.0 - 1e-3] {
        let b: Vec<_> = a.iter().map(|p| stand * p + Vector3::new(d, 0.0, 0.0)).collect();
        assert_eq!(linking_number(&a, &b).abs(), 1, "at centre distance {d}");
    }
}
