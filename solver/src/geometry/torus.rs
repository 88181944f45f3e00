//! Tori (round rings) as thick centreline polylines.

use super::curve::ClosedCurve;
use super::error::Problems;
use super::error::ShapeError;
use super::polyline::thick_closed_polyline;
use super::ElementShape;

/// The default number of centreline segments of a torus of major radius `R` and
/// minor radius `r` (mm): the chord sagitta R(1 − cos π/N) stays within
/// 0.5 % of min(r, R − r), so that two interlocked tori (each off by at most one
/// sagitta) reproduce the centre-distance limits [2r, 2R − 2r] within 1 %;
/// a multiple of 4, at least 16.
pub fn default_torus_segments(major_radius: f64, minor_radius: f64) -> usize {
    let tolerance = 0.005 * minor_radius.min(major_radius - minor_radius);
    ClosedCurve::Circle { radius: major_radius }.default_segments(tolerance)
}

/// A torus lying in the xy plane of its frame, centred at the origin: a closed
/// polyline of `segments` vertices on the circle of radius `major_radius` (the
/// first at φ = 0, on +x), with thickness `minor_radius` on every vertex and
/// edge (mm). Volume π r²·(polyline length), which tends to 2π²Rr².
///
/// Errors name `major_radius`, `minor_radius` (non-positive, non-finite, or not
/// below the major radius, which would make the torus self-intersect) and
/// `segments` (fewer than 3).
pub fn torus(major_radius: f64, minor_radius: f64, segments: usize) -> Result<ElementShape, ShapeError> {
    let mut problems = Problems::default();
    problems.positive("major_radius", major_radius);
    problems.positive("minor_radius", minor_radius);
    if problems.is_empty() && minor_radius >= major_radius {
        problems.add(
            "minor_radius",
            format!("must be less than major_radius ({major_radius}), or the torus intersects itself"),
        );
    }
    if segments < 3 {
        problems.add("segments", format!("must be at least 3, got {segments}"));
    }
    problems.finish()?;
    Ok(thick_closed_polyline(ClosedCurve::Circle { radius: major_radius }.sample(segments), minor_radius))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn volume_tends_to_the_analytic_torus_volume() {
        let (big_r, r) = (2.5, 0.5);
        let n = default_torus_segments(big_r, r);
        let shape = torus(big_r, r, n).unwrap();
        let exact = 2.0 * PI * PI * big_r * r * r;
        // Polyline length 2NR sin(π/N) = 2πR (1 − π²/6N² + …).
        let expected_ratio = n as f64 / PI * (PI / n as f64).sin();
        assert!((shape.volume / exact - expected_ratio).abs() < 1e-12);
        assert!((shape.volume / exact - 1.0).abs() < 1e-3);
        assert!(shape.center_of_mass.norm() < 1e-12);
        assert_eq!(shape.vertices[0], nalgebra::Vector3::new(2.5, 0.0, 0.0));
    }

    #[test]
    fn bad_radii_are_rejected_with_names() {
        let e = torus(1.0, 1.0, 32).unwrap_err();
        assert_eq!(e.problems[0].parameter, "minor_radius");
        let e = torus(f64::NAN, -1.0, 2).unwrap_err();
        let names: Vec<&str> = e.problems.iter().map(|p| p.parameter.as_str()).collect();
        assert_eq!(names, ["major_radius", "minor_radius", "segments"]);
    }
}
