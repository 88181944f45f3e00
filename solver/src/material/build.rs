//! Element specifications to element shapes, with every problem reported under
//! the spec field it comes from.

use super::errors::Report;
use super::limits::{MAX_EXTENT, MAX_SEGMENTS, MAX_TRIANGLES, MIN_SIZE};
use super::placement::{checked_position, checked_rotation};
use super::spec::{CrossSectionSpec, CurveSpec, ElementSpec};
use crate::geometry::tube::{default_tube_segments, DEFAULT_SEGMENTS_AROUND};
use crate::geometry::{
    composite, default_torus_segments, hex_plate, mesh_shape, torus, tube, ClosedCurve, CrossSection, ElementShape,
    Part, ShapeError,
};
use crate::mesh_io::{parse_obj, parse_stl, TriangleMesh};
use base64::Engine as _;

/// Builds the shape of `spec`, reporting problems under `field` (e.g.
/// `elements.flat`); `None` if any problem was found.
pub(crate) fn build_element(spec: &ElementSpec, field: &str, report: &mut Report) -> Option<ElementShape> {
    let before = report.0.len();
    let shape = build_unchecked_size(spec, field, report)?;
    if shape.faces.len() > MAX_TRIANGLES {
        report.add(field, format!("has {} triangles, more than the limit of {MAX_TRIANGLES}", shape.faces.len()));
    }
    let reach = shape.vertices.iter().zip(&shape.vertex_radius).map(|(v, r)| v.norm() + r).fold(0.0, f64::max);
    if reach > MAX_EXTENT {
        report.add(field, format!("reaches {reach:.1} mm from its origin, beyond the limit of {MAX_EXTENT} mm"));
    }
    let size = bounding_box_diagonal(&shape);
    if size < MIN_SIZE {
        report.add(field, format!("is {size:e} mm across, below the smallest size of {MIN_SIZE} mm"));
    }
    (report.0.len() == before).then_some(shape)
}

/// The diagonal of the box around the shape's vertices, thickness included (mm).
fn bounding_box_diagonal(shape: &ElementShape) -> f64 {
    let thickness = shape.vertex_radius.iter().fold(0.0, |a: f64, &r| a.max(r));
    let mut points = shape.vertices.iter();
    let Some(first) = points.next() else { return 0.0 };
    let (low, high) = points.fold((*first, *first), |(low, high), v| (low.inf(v), high.sup(v)));
    (high - low).norm() + 2.0 * thickness
}

fn report_shape_error(error: ShapeError, field: &str, source: &str, report: &mut Report) {
    for p in error.problems {
        let name = if p.parameter.is_empty() { source } else { &p.parameter };
        report.add(format!("{field}.{name}"), p.message);
    }
}

fn segment_count(value: Option<usize>, default: impl FnOnce() -> usize, field: &str, report: &mut Report) -> usize {
    match value {
        Some(n) if n > MAX_SEGMENTS => {
            report.add(field, format!("{n} is more than the limit of {MAX_SEGMENTS}"));
            n
        }
        Some(n) => n,
        None => default(),
    }
}

/// Checks sizes (radii, thicknesses) against both limits and `lengths` (which may be 0, e.g. a
/// wave's amplitude) against the upper one; the sign and finiteness are the shape
/// constructors' to check. Whether every value is within its limits.
fn checked_sizes(sizes: &[(&str, f64)], lengths: &[(&str, f64)], field: &str, report: &mut Report) -> bool {
    let mut ok = true;
    for (&(name, v), is_size) in sizes.iter().map(|s| (s, true)).chain(lengths.iter().map(|l| (l, false))) {
        if v.is_finite() && v.abs() > MAX_EXTENT {
            report.add(format!("{field}.{name}"), format!("{v} mm is beyond the limit of {MAX_EXTENT} mm"));
            ok = false;
        } else if is_size && v > 0.0 && v < MIN_SIZE {
            report.add(format!("{field}.{name}"), format!("{v} mm is below the smallest size of {MIN_SIZE} mm"));
            ok = false;
        }
    }
    ok
}

fn build_unchecked_size(spec: &ElementSpec, field: &str, report: &mut Report) -> Option<ElementShape> {
    match spec {
        ElementSpec::Torus { major_radius, minor_radius, segments } => {
            let sizes_ok =
                checked_sizes(&[("major_radius", *major_radius), ("minor_radius", *minor_radius)], &[], field, report);
            let n = segment_count(
                *segments,
                || default_torus_segments(*major_radius, *minor_radius),
                &format!("{field}.segments"),
                report,
            );
            // Built at most at the limit, so that the radii are checked either way.
            let shape = torus(*major_radius, *minor_radius, n.min(MAX_SEGMENTS))
                .map_err(|e| report_shape_error(e, field, "", report))
                .ok()?;
            (sizes_ok && n <= MAX_SEGMENTS).then_some(shape)
        }
        ElementSpec::Tube { curve, cross_section, segments, segments_around } => {
            let curve = closed_curve(curve);
            let section = cross_section_of(cross_section, &format!("{field}.cross_section"), report)?;
            let (sizes, lengths) = match &curve {
                ClosedCurve::Circle { radius } => (vec![("curve.radius", *radius)], vec![]),
                ClosedCurve::TorusKnot { radius, winding_radius, .. } => {
                    (vec![("curve.radius", *radius), ("curve.winding_radius", *winding_radius)], vec![])
                }
                ClosedCurve::WavyRing { radius, amplitude, .. } => {
                    (vec![("curve.radius", *radius)], vec![("curve.amplitude", *amplitude)])
                }
            };
            let section_sizes = match section {
                CrossSection::Circle { radius } => vec![("cross_section.radius", radius)],
                CrossSection::Ellipse { semi_axes: [a, b] } => {
                    vec![("cross_section.semi_axes[0]", a), ("cross_section.semi_axes[1]", b)]
                }
            };
            let sizes_ok = checked_sizes(&[sizes, section_sizes].concat(), &lengths, field, report);
            if !sizes_ok {
                return None;
            }
            // A bad curve has no meaningful default resolution: report its problems first.
            if let Err(e) = curve.check() {
                report_shape_error(prefixed(e, "curve."), field, "", report);
                return None;
            }
            let n = segment_count(
                *segments,
                || default_tube_segments(&curve, &section),
                &format!("{field}.segments"),
                report,
            );
            let m = segment_count(
                *segments_around,
                || DEFAULT_SEGMENTS_AROUND,
                &format!("{field}.segments_around"),
                report,
            );
            if n > MAX_SEGMENTS || m > MAX_SEGMENTS {
                return None;
            }
            if section.is_elliptical() && 2 * n * m > MAX_TRIANGLES {
                report
                    .add(field, format!("would have {} triangles, more than the limit of {MAX_TRIANGLES}", 2 * n * m));
                return None;
            }
            tube(&curve, &section, n, m).map_err(|e| report_shape_error(e, field, "", report)).ok()
        }
        ElementSpec::HexPlate { circumradius, thickness } => {
            let sizes_ok =
                checked_sizes(&[("circumradius", *circumradius), ("thickness", *thickness)], &[], field, report);
            let shape =
                hex_plate(*circumradius, *thickness).map_err(|e| report_shape_error(e, field, "", report)).ok()?;
            sizes_ok.then_some(shape)
        }
        ElementSpec::Composite { parts } => {
            if parts.is_empty() {
                report.add(format!("{field}.parts"), "a composite needs at least one part");
                return None;
            }
            let mut built = Vec::new();
            for (k, part) in parts.iter().enumerate() {
                let at = format!("{field}.parts[{k}]");
                let shape = build_element(&part.element, &format!("{at}.element"), report);
                let position = checked_position(&part.position, &format!("{at}.position"), report);
                let rotation = checked_rotation(&part.rotation, &format!("{at}.rotation"), report);
                if let (Some(shape), Some(position), Some(rotation)) = (shape, position, rotation) {
                    built.push(Part { shape, rotation, position });
                }
            }
            (built.len() == parts.len()).then(|| composite(&built))
        }
        ElementSpec::Mesh { obj, stl_base64 } => {
            let (source, mesh) = match (obj, stl_base64) {
                (Some(text), None) => ("obj", parse_obj(text).map_err(|e| e.to_string())),
                (None, Some(encoded)) => ("stl_base64", decode_stl(encoded)),
                _ => {
                    report.add(field, "a mesh element needs exactly one of \"obj\" or \"stl_base64\"");
                    return None;
                }
            };
            let mesh = mesh.map_err(|message| report.add(format!("{field}.{source}"), message)).ok()?;
            if mesh.triangles.len() > MAX_TRIANGLES {
                report.add(
                    format!("{field}.{source}"),
                    format!("has {} triangles, more than the limit of {MAX_TRIANGLES}", mesh.triangles.len()),
                );
                return None;
            }
            mesh_shape(&mesh).map_err(|e| report_shape_error(e, field, source, report)).ok()
        }
    }
}

fn prefixed(mut error: ShapeError, prefix: &str) -> ShapeError {
    for p in &mut error.problems {
        p.parameter = format!("{prefix}{}", p.parameter);
    }
    error
}

fn decode_stl(encoded: &str) -> Result<TriangleMesh, String> {
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(encoded.trim())
        .map_err(|e| format!("is not valid base64: {e}"))?;
    parse_stl(&bytes).map_err(|e| e.to_string())
}

/// The geometric curve a curve spec describes.
pub(crate) fn closed_curve(spec: &CurveSpec) -> ClosedCurve {
    match *spec {
        CurveSpec::Circle { radius } => ClosedCurve::Circle { radius },
        CurveSpec::TorusKnot { p, q, radius, winding_radius } => {
            ClosedCurve::TorusKnot { p, q, radius, winding_radius }
        }
        CurveSpec::WavyRing { radius, amplitude, waves } => ClosedCurve::WavyRing { radius, amplitude, waves },
    }
}

fn cross_section_of(spec: &CrossSectionSpec, field: &str, report: &mut Report) -> Option<CrossSection> {
    let section = section_of(spec);
    if section.is_none() {
        report.add(field, "needs exactly one of \"radius\" (round) or \"semi_axes\" (elliptical)");
    }
    section
}

/// The cross-section a spec describes; `None` unless it gives exactly one of its two forms.
pub(crate) fn section_of(spec: &CrossSectionSpec) -> Option<CrossSection> {
    match (spec.radius, spec.semi_axes) {
        (Some(radius), None) => Some(CrossSection::Circle { radius }),
        (None, Some(semi_axes)) => Some(CrossSection::Ellipse { semi_axes }),
        _ => None,
    }
}
