//! Closed centre curves that tubes are swept along, in the element frame (mm),
//! parameterized by t ∈ [0, 2π) with t = 0 a sample point.

use super::error::{Problems, ShapeError};
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// A closed curve in the element frame; every kind is centred at the origin and
/// winds around the z axis.
#[derive(Clone, Debug, PartialEq)]
pub enum ClosedCurve {
    /// The circle of `radius` in the xy plane.
    Circle {
        /// Radius (mm).
        radius: f64,
    },
    /// The (p, q) torus knot on the torus of major `radius` and minor
    /// `winding_radius`: (x, y, z) = ((R + ρ cos qt) cos pt, (R + ρ cos qt) sin pt, ρ sin qt)
    /// (the standard parameterization, e.g. Livingston, "Knot Theory", 1993);
    /// p turns around the z axis, q turns around the core circle.
    TorusKnot {
        /// Turns around the z axis.
        p: u32,
        /// Turns around the core circle.
        q: u32,
        /// Major radius R of the torus (mm).
        radius: f64,
        /// Minor radius ρ of the torus (mm).
        winding_radius: f64,
    },
    /// A ring of `radius` in the xy plane with `waves` height oscillations:
    /// z = h sin(k t) with h = `amplitude`, k = `waves`.
    WavyRing {
        /// Radius in the xy plane (mm).
        radius: f64,
        /// Height h of the oscillation (mm).
        amplitude: f64,
        /// Number k of oscillations per turn.
        waves: u32,
    },
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

impl ClosedCurve {
    /// Checks the parameters: positive finite sizes, a torus knot that is one
    /// closed strand (gcd(p, q) = 1, p, q ≥ 1) and stays off the z axis (ρ < R).
    pub fn check(&self) -> Result<(), ShapeError> {
        let mut problems = Problems::default();
        match *self {
            ClosedCurve::Circle { radius } => problems.positive("radius", radius),
            ClosedCurve::TorusKnot { p, q, radius, winding_radius } => {
                problems.positive("radius", radius);
                problems.positive("winding_radius", winding_radius);
                if p == 0 || q == 0 {
                    problems.add(if p == 0 { "p" } else { "q" }, "must be at least 1");
                } else if gcd(p, q) != 1 {
                    problems.add(
                        "q",
                        format!("p = {p} and q = {q} share a factor, so the curve is not a single closed strand"),
                    );
                }
                if winding_radius.is_finite() && radius.is_finite() && winding_radius >= radius {
                    problems.add(
                        "winding_radius",
                        format!("must be less than radius ({radius}), or the knot crosses the z axis"),
                    );
                }
            }
            ClosedCurve::WavyRing { radius, amplitude, waves } => {
                problems.positive("radius", radius);
                if !amplitude.is_finite() || amplitude < 0.0 {
                    problems.add("amplitude", format!("must be a finite number ≥ 0, got {amplitude}"));
                }
                if waves == 0 {
                    problems.add("waves", "must be at least 1");
                }
            }
        }
        problems.finish()
    }

    /// The point at parameter `t` (radians).
    pub fn point(&self, t: f64) -> Vector3<f64> {
        match *self {
            ClosedCurve::Circle { radius } => Vector3::new(radius * t.cos(), radius * t.sin(), 0.0),
            ClosedCurve::TorusKnot { p, q, radius, winding_radius } => {
                let (p, q) = (p as f64, q as f64);
                let rho = radius + winding_radius * (q * t).cos();
                Vector3::new(rho * (p * t).cos(), rho * (p * t).sin(), winding_radius * (q * t).sin())
            }
            ClosedCurve::WavyRing { radius, amplitude, waves } => {
                Vector3::new(radius * t.cos(), radius * t.sin(), amplitude * (waves as f64 * t).sin())
            }
        }
    }

    /// `n` points at equal parameter steps, the first at t = 0.
    pub fn sample(&self, n: usize) -> Vec<Vector3<f64>> {
        (0..n).map(|k| self.point(TAU * k as f64 / n as f64)).collect()
    }

    /// Length (mm) and largest curvature (1/mm), measured on a fine polyline of
    /// `FINE_SAMPLES` points (turning angle over mean adjacent segment length).
    pub fn length_and_max_curvature(&self) -> (f64, f64) {
        let points = self.sample(FINE_SAMPLES);
        let n = points.len();
        let mut length = 0.0;
        let mut max_curvature: f64 = 0.0;
        for i in 0..n {
            let a = points[(i + n - 1) % n];
            let b = points[i];
            let c = points[(i + 1) % n];
            let (u, w) = (b - a, c - b);
            length += w.norm();
            let angle = u.angle(&w);
            max_curvature = max_curvature.max(2.0 * angle / (u.norm() + w.norm()));
        }
        (length, max_curvature)
    }

    /// The default number of polyline segments for a tube of cross-section radius
    /// `tube_radius`: the chord sagitta κh²/8 stays within `tolerance` (mm) at the
    /// sharpest bend, rounded up to a multiple of 4 (so t = 0, π/2, π, 3π/2 are
    /// vertices of a circle) and kept within [16, `MAX_DEFAULT_SEGMENTS`].
    pub fn default_segments(&self, tolerance: f64) -> usize {
        let (length, kappa) = self.length_and_max_curvature();
        let step = (8.0 * tolerance / kappa.max(1e-12)).sqrt();
        let n = (length / step).ceil().min(MAX_DEFAULT_SEGMENTS as f64) as usize;
        n.div_ceil(4).saturating_mul(4).clamp(16, MAX_DEFAULT_SEGMENTS)
    }
}

/// Points of the fine polyline that measures length and curvature.
const FINE_SAMPLES: usize = 4096;

/// Upper bound of the default segment count of a closed curve.
pub const MAX_DEFAULT_SEGMENTS: usize = 1024;

/// The default sagitta tolerance of a tube: 0.5 % of its cross-section radius.
pub const DEFAULT_SAGITTA_FRACTION: f64 = 0.005;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_length_and_curvature() {
        let (l, k) = ClosedCurve::Circle { radius: 2.0 }.length_and_max_curvature();
        assert!((l - TAU * 2.0).abs() < 1e-5);
        assert!((k - 0.5).abs() < 1e-5);
    }

    #[test]
    fn torus_knot_lies_on_its_torus() {
        let c = ClosedCurve::TorusKnot { p: 2, q: 3, radius: 3.0, winding_radius: 1.0 };
        for p in c.sample(50) {
            let rho = (p.x * p.x + p.y * p.y).sqrt();
            assert!(((rho - 3.0).powi(2) + p.z * p.z - 1.0).abs() < 1e-12);
        }
        assert!((c.point(TAU) - c.point(0.0)).norm() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = ClosedCurve::TorusKnot { p: 2, q: 4, radius: 1.0, winding_radius: 2.0 }.check().unwrap_err();
        let names: Vec<&str> = e.problems.iter().map(|p| p.parameter.as_str()).collect();
        assert_eq!(names, ["q", "winding_radius"]);
        assert!(ClosedCurve::WavyRing { radius: 1.0, amplitude: -1.0, waves: 0 }.check().is_err());
    }

    #[test]
    fn default_segments_meet_the_sagitta_tolerance() {
        let c = ClosedCurve::Circle { radius: 2.5 };
        let n = c.default_segments(0.0025);
        assert_eq!(n % 4, 0);
        let sagitta = 2.5 * (1.0 - (std::f64::consts::PI / n as f64).cos());
        assert!(sagitta <= 0.0025, "sagitta {sagitta} with {n} segments");
        let coarser = 2.5 * (1.0 - (std::f64::consts::PI / (n - 4) as f64).cos());
        assert!(coarser > 0.0025 * 0.98, "not much finer than needed");
    }
}
