//! Tubes: a cross-section swept along a closed curve.

use super::curve::{ClosedCurve, DEFAULT_SAGITTA_FRACTION};
use super::error::{Problems, ShapeError};
use super::frames::closed_polyline_frames;
use super::mesh_element::mesh_shape;
use super::polyline::{self_intersection, thick_closed_polyline};
use super::ElementShape;
use crate::mesh_io::TriangleMesh;
use std::f64::consts::TAU;

/// The cross-section of a tube (mm).
#[derive(Clone, Debug, PartialEq)]
pub enum CrossSection {
    /// Round, of this radius: the tube is a thick centreline polyline.
    Circle {
        /// Radius (mm).
        radius: f64,
    },
    /// Elliptical, with semi-axis `semi_axes[0]` along the frame normal (for a
    /// ring in the xy plane: radial) and `semi_axes[1]` along the binormal (±z):
    /// the tube is a closed triangle mesh.
    Ellipse {
        /// Semi-axes along the normal and the binormal (mm).
        semi_axes: [f64; 2],
    },
}

impl CrossSection {
    /// The tube is a triangle mesh (2 × segments × segments_around triangles).
    pub fn is_elliptical(&self) -> bool {
        matches!(self, CrossSection::Ellipse { .. })
    }

    /// The largest distance from the centre curve to the tube surface (mm).
    pub fn outer_radius(&self) -> f64 {
        match *self {
            CrossSection::Circle { radius } => radius,
            CrossSection::Ellipse { semi_axes } => semi_axes[0].max(semi_axes[1]),
        }
    }
}

/// Default number of centreline segments of a tube: a sagitta within 0.5 % of
/// the cross-section's outer radius (see `ClosedCurve::default_segments`).
pub fn default_tube_segments(curve: &ClosedCurve, section: &CrossSection) -> usize {
    curve.default_segments(DEFAULT_SAGITTA_FRACTION * section.outer_radius())
}

/// Default number of vertices around an elliptical cross-section.
pub const DEFAULT_SEGMENTS_AROUND: usize = 24;

/// Sweeps `section` along `curve` (element frame, mm) with `segments` centreline
/// samples (the first at t = 0) and, for an ellipse, `segments_around` vertices
/// per ring (the first on the frame normal). Elliptical tubes are swept with
/// rotation-minimizing frames closed without a twist, giving a closed,
/// outward-oriented mesh whose volume and centre of mass are exact for the mesh.
///
/// Errors: bad curve parameters (prefixed `curve.`), non-positive
/// cross-section sizes, too few segments, and a tube that runs into itself
/// (strands closer than its outer diameter, or bends sharper than its radius).
pub fn tube(
    curve: &ClosedCurve,
    section: &CrossSection,
    segments: usize,
    segments_around: usize,
) -> Result<ElementShape, ShapeError> {
    let mut problems = Problems::default();
    if let Err(e) = curve.check() {
        for p in e.problems {
            problems.add(&format!("curve.{}", p.parameter), p.message);
        }
    }
    match *section {
        CrossSection::Circle { radius } => problems.positive("cross_section.radius", radius),
        CrossSection::Ellipse { semi_axes } => {
            problems.positive("cross_section.semi_axes[0]", semi_axes[0]);
            problems.positive("cross_section.semi_axes[1]", semi_axes[1]);
            if segments_around < 3 {
                problems.add("segments_around", format!("must be at least 3, got {segments_around}"));
            }
        }
    }
    if segments < 3 {
        problems.add("segments", format!("must be at least 3, got {segments}"));
    }
    problems.finish()?;
    let points = curve.sample(segments);
    if let Some(why) = self_intersection(&points, section.outer_radius()) {
        problems.add("cross_section", format!("the tube runs into itself: {why}"));
    }
    problems.finish()?;
    match *section {
        CrossSection::Circle { radius } => Ok(thick_closed_polyline(points, radius)),
        CrossSection::Ellipse { semi_axes: [a, b] } => {
            let frames = closed_polyline_frames(&points);
            let m = segments_around;
            let mut mesh = TriangleMesh::default();
            for (p, f) in points.iter().zip(&frames) {
                for j in 0..m {
                    let angle = TAU * j as f64 / m as f64;
                    mesh.vertices.push(p + f.normal * (a * angle.cos()) + f.binormal * (b * angle.sin()));
                }
            }
            let n = points.len();
            for k in 0..n {
                for j in 0..m {
                    let v = |k: usize, j: usize| (k % n) * m + j % m;
                    // (normal, binormal, tangent) is right-handed, so going round
                    // the section and then along the tangent is outward.
                    mesh.triangles.push([v(k, j), v(k, j + 1), v(k + 1, j + 1)]);
                    mesh.triangles.push([v(k, j), v(k + 1, j + 1), v(k + 1, j)]);
                }
            }
            mesh_shape(&mesh)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn elliptical_ring_is_a_closed_mesh_of_the_right_volume() {
        let curve = ClosedCurve::Circle { radius: 3.0 };
        let section = CrossSection::Ellipse { semi_axes: [0.6, 0.4] };
        let shape = tube(&curve, &section, 128, 32).unwrap();
        // Pappus: 2πR · πab, less the polygonal approximations in both directions.
        let exact = 2.0 * PI * 3.0 * PI * 0.6 * 0.4;
        assert!(shape.volume > 0.0 && (shape.volume / exact - 1.0).abs() < 0.01, "volume {}", shape.volume);
        assert!(shape.center_of_mass.norm() < 1e-9);
        // The semi-axis 0.6 lies radially: the outer radius is 3.6, the height 0.4.
        let max_r = shape.vertices.iter().map(|v| v.xy().norm()).fold(0.0, f64::max);
        let max_z = shape.vertices.iter().map(|v| v.z.abs()).fold(0.0, f64::max);
        assert!((max_r - 3.6).abs() < 1e-9 && (max_z - 0.4).abs() < 1e-9);
    }

    #[test]
    fn elliptical_knot_tube_closes_into_a_valid_mesh() {
        let curve = ClosedCurve::TorusKnot { p: 2, q: 3, radius: 3.0, winding_radius: 1.2 };
        let m = 12;
        let shape = tube(&curve, &CrossSection::Ellipse { semi_axes: [0.3, 0.2] }, 240, m).unwrap();
        let length = curve.length_and_max_curvature().0;
        // Swept volume π a b · length, with the section a 12-gon inscribed in the ellipse.
        let polygon_ratio = m as f64 / TAU * (TAU / m as f64).sin();
        let ratio = shape.volume / (PI * 0.3 * 0.2 * length * polygon_ratio);
        assert!((ratio - 1.0).abs() < 0.01, "{ratio}");
    }

    #[test]
    fn round_tube_of_a_wavy_ring() {
        let curve = ClosedCurve::WavyRing { radius: 3.0, amplitude: 0.5, waves: 6 };
        let section = CrossSection::Circle { radius: 0.4 };
        let n = default_tube_segments(&curve, &section);
        let shape = tube(&curve, &section, n, DEFAULT_SEGMENTS_AROUND).unwrap();
        assert!(shape.faces.is_empty() && shape.edges.len() == n);
        assert!((shape.vertices[n / 4].z - 0.5 * (6.0 * PI / 2.0).sin()).abs() < 1e-12);
    }

    #[test]
    fn self_intersecting_tube_is_rejected() {
        let curve = ClosedCurve::TorusKnot { p: 2, q: 3, radius: 3.0, winding_radius: 1.0 };
        let e = tube(&curve, &CrossSection::Circle { radius: 1.0 }, 200, 8).unwrap_err();
        assert_eq!(e.problems[0].parameter, "cross_section");
        let e = tube(&ClosedCurve::Circle { radius: -1.0 }, &CrossSection::Ellipse { semi_axes: [0.0, 1.0] }, 2, 2)
            .unwrap_err();
        let names: Vec<&str> = e.problems.iter().map(|p| p.parameter.as_str()).collect();
        assert_eq!(names, ["curve.radius", "cross_section.semi_axes[0]", "segments_around", "segments"]);
    }
}
