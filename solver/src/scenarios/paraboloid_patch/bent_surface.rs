//! The target surface of the bending test and the arc length along it, as jets of the
//! local variables (positions in mm, curvatures in 1/mm).
//!
//! The paper's target is the paraboloid `z = A x² + B y²` (§3.2, eq. 4), whose curvature is
//! `2A` only at the apex: at `2A·x = 2` it has dropped elevenfold. A patch with a rim at
//! `κR ≳ 1` then "bends" as one sharp hinge at the apex between two flat flanks. This
//! module closes the paraboloid into the quadric
//! `Q = ½(κp u² + κo v² + c z²) − z = 0` (`u`, `v` along dp, do from the apex, `z` above the
//! rest plane), which has the same curvatures (κp, κo) at the apex and is exactly the
//! cylinder of curvature κp when κo = 0 (up to the smoothing ε below) and the sphere when
//! κp = κo, because `c = (κp|κp| + κo|κo|)/(|κp| + |κo|)` (with |κ| smoothed to `√(κ² + ε²)`).
//! For the sphere and cylinder `Q = −d(1 − κd/2)` with `d` the distance inside the surface
//! (toward its centre), so a penalty on `Q²` ties a body along the surface normal only,
//! however far the patch wraps.

use super::jet::Jet;

/// Smoothing ε of |κ| in the closing coefficient c (1/mm): far below any curvature limit.
const ABS_SMOOTHING: f64 = 1e-3;

/// Below this |κ|·(|u| + |z|) the arc length uses its Taylor series in κ (truncation
/// ~(κL)⁴, against a cancellation of ~1e-16/(κL)² in the closed form's second derivatives).
const SERIES_BELOW: f64 = 1e-4;

/// `|κ|`, smoothed: `√(κ² + ε²)`.
fn smooth_abs<const N: usize>(kappa: Jet<N>) -> Jet<N> {
    (kappa * kappa + ABS_SMOOTHING * ABS_SMOOTHING).sqrt()
}

/// The closing coefficient `c = (κp|κp| + κo|κo|)/(|κp| + |κo|)` of the quadric (1/mm).
pub fn closing_coefficient<const N: usize>(kappa_p: Jet<N>, kappa_o: Jet<N>) -> Jet<N> {
    let (ap, ao) = (smooth_abs(kappa_p), smooth_abs(kappa_o));
    (kappa_p * ap + kappa_o * ao) * (ap + ao).recip()
}

/// The quadric `Q = ½(κp u² + κo v² + c z²) − z` (mm): zero on the target surface, ≈ the
/// signed distance above it (below for negative curvature) near it.
pub fn surface_residual<const N: usize>(u: Jet<N>, v: Jet<N>, z: Jet<N>, kappa_p: Jet<N>, kappa_o: Jet<N>) -> Jet<N> {
    let c = closing_coefficient(kappa_p, kappa_o);
    (kappa_p * u * u + kappa_o * v * v + c * z * z) * 0.5 - z
}

/// Arc length (mm) from the apex along the circle of curvature κ tangent to the rest
/// plane there, of the point `(u, z)` of its plane, measured by the angle it subtends at the
/// circle's centre `(0, 1/κ)`: `s = (atan2(κu, 1 − κz) + 2πn)/κ` (exact for points on the
/// circle, and `s = u` for κ = 0). The turn count n puts the angle within π of `κ·reference`
/// (`reference`: the point's rest coordinate, mm), so a patch that wraps past half a turn
/// (rim bodies of a torus-knot patch reach ±2.7 rad at its limit) keeps a continuous arc
/// length instead of jumping by 2π/κ where atan2 changes branch.
pub fn circle_arc_length<const N: usize>(u: Jet<N>, z: Jet<N>, kappa: Jet<N>, reference: f64) -> Jet<N> {
    if kappa.value.abs() * (u.value.abs() + z.value.abs()) < SERIES_BELOW {
        // s = u + κuz + κ²(uz² − u³/3) + κ³(uz³ − u³z) + O(κ⁴), from atan t = t − t³/3 + …
        // with t = κu/(1 − κz).
        let (uz, u3) = (u * z, u * u * u);
        return u
            + kappa * uz
            + kappa * kappa * (uz * z - u3 * (1.0 / 3.0))
            + kappa * kappa * kappa * (uz * z * z - u3 * z);
    }
    let angle = (kappa * u).atan2(&(-(kappa * z) + 1.0));
    let turns = ((kappa.value * reference - angle.value) / std::f64::consts::TAU).round();
    (angle + std::f64::consts::TAU * turns) * kappa.recip()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constant(value: f64) -> Jet<3> {
        Jet::constant(value)
    }

    #[test]
    fn cylinders_and_spheres_lie_on_the_surface() {
        for kappa in [0.3, -0.15] {
            for angle in [0.4, 1.5, 2.8] {
                // A point of the circle of curvature κ through the apex, at the given angle.
                let (u, z) = (f64::sin(angle) / kappa, (1.0 - f64::cos(angle)) / kappa);
                let cylinder =
                    surface_residual(constant(u), constant(7.0), constant(z), constant(kappa), constant(0.0));
                // c differs from κ by at most ε (the smoothing of |κo| at κo = 0), so Q by ½εz².
                let bound = 0.5 * ABS_SMOOTHING * z * z + 1e-12;
                assert!(cylinder.value.abs() <= bound, "cylinder κ {kappa} angle {angle}: {}", cylinder.value);
                // The same point turned about the z axis lies on the sphere of curvature κ.
                let (cu, cv) = (u * 0.6, u * 0.8);
                let sphere =
                    surface_residual(constant(cu), constant(cv), constant(z), constant(kappa), constant(kappa));
                assert!(sphere.value.abs() < 1e-12, "sphere κ {kappa} angle {angle}: {}", sphere.value);
                let arc = circle_arc_length(constant(u), constant(z), constant(kappa), angle / kappa);
                assert!((arc.value - angle / kappa).abs() < 1e-12, "arc κ {kappa} angle {angle}");
            }
        }
        // Flat: the plane z = 0, and arc length is the coordinate.
        assert_eq!(
            surface_residual(constant(3.0), constant(2.0), constant(0.5), constant(0.0), constant(0.0)).value,
            -0.5
        );
        assert_eq!(circle_arc_length(constant(3.0), constant(0.5), constant(0.0), 3.0).value, 3.0);
    }

    #[test]
    fn residual_is_the_normal_distance_near_a_sphere() {
        // Q = −d(1 − κd/2) for a point at distance d inside the sphere of curvature κ
        // (toward its centre (0, 0, 1/κ)); the sphere, where c = κ exactly, avoids the ε.
        let (kappa, angle, d) = (0.2_f64, 1.1_f64, 0.01);
        let radius = 1.0 / kappa;
        let (r, z) = ((radius - d) * angle.sin(), radius - (radius - d) * angle.cos());
        let q = surface_residual(constant(0.6 * r), constant(0.8 * r), constant(z), constant(kappa), constant(kappa));
        assert!((q.value + d * (1.0 - 0.5 * kappa * d)).abs() < 1e-12, "{}", q.value);
    }

    /// Value and derivatives at (u, z, κ) of the arc length, for finite differences.
    fn arc(point: [f64; 3]) -> Jet<3> {
        circle_arc_length(Jet::variable(point[0], 0), Jet::variable(point[1], 1), Jet::variable(point[2], 2), point[0])
    }

    #[test]
    fn arc_length_derivatives_match_finite_differences_on_both_branches() {
        // κL from 2e-5 (series) through the switch to 4.
        for point in [[3.0, 0.4, 5e-6], [3.0, 0.4, 3.1e-5], [3.0, 0.4, 2.9e-5], [5.0, 2.0, 0.4], [-4.0, 6.0, 0.3]] {
            let jet = arc(point);
            let h = 1e-6;
            for i in 0..3 {
                let (mut plus, mut minus) = (point, point);
                plus[i] += h;
                minus[i] -= h;
                let fd = (arc(plus).value - arc(minus).value) / (2.0 * h);
                assert!(
                    (fd - jet.gradient[i]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "∂{i} at {point:?}: {fd} vs {}",
                    jet.gradient[i]
                );
                let column = (arc(plus).gradient - arc(minus).gradient) / (2.0 * h);
                for j in 0..3 {
                    assert!(
                        (column[j] - jet.hessian[(j, i)]).abs() < 1e-5 * (1.0 + column[j].abs()),
                        "∂{j}∂{i} at {point:?}: {} vs {}",
                        column[j],
                        jet.hessian[(j, i)]
                    );
                }
            }
        }
    }

    #[test]
    fn closing_coefficient_is_exact_for_cylinders_spheres_and_symmetric_saddles() {
        let c = |p: f64, o: f64| closing_coefficient(constant(p), constant(o)).value;
        assert!((c(0.3, 0.0) - 0.3).abs() <= ABS_SMOOTHING && (c(0.0, 0.3) - 0.3).abs() <= ABS_SMOOTHING);
        assert!((c(-0.2, 0.0) + 0.2).abs() <= ABS_SMOOTHING);
        assert!((c(0.25, 0.25) - 0.25).abs() < 1e-15);
        assert!(c(0.25, -0.25).abs() < 1e-15);
    }

    #[test]
    fn arc_length_stays_continuous_past_half_a_turn() {
        // Points of the circle of curvature κ at angles through ±π: the arc length is the
        // angle over κ on both sides of the atan2 branch cut, for references on the same side.
        let kappa = 0.4_f64;
        for angle in [3.0, 3.1, 3.2, 3.4, -3.0, -3.2, -3.4] {
            let (u, z) = (f64::sin(angle) / kappa, (1.0 - f64::cos(angle)) / kappa);
            let reference = angle.signum() * 6.8; // a rim body's rest coordinate (mm)
            let arc = circle_arc_length(constant(u), constant(z), constant(kappa), reference);
            assert!((arc.value - angle / kappa).abs() < 1e-12, "angle {angle}: {}", arc.value);
        }
        // The derivative in κ carries the turn: s = (θ + 2π)/κ, ∂s/∂κ at fixed (u, z) by
        // a central difference on the same branch.
        let point = |k: f64| {
            let angle: f64 = 3.4;
            circle_arc_length(
                Jet::<3>::variable(f64::sin(angle) / 0.4, 0),
                Jet::variable((1.0 - f64::cos(angle)) / 0.4, 1),
                Jet::variable(k, 2),
                6.8,
            )
        };
        let h = 1e-6;
        let fd = (point(0.4 + h).value - point(0.4 - h).value) / (2.0 * h);
        assert!((fd - point(0.4).gradient[2]).abs() < 1e-5 * fd.abs(), "{fd} vs {}", point(0.4).gradient[2]);
    }
}
