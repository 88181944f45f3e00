//! The target surfaces of the bending test and the arc lengths along them, as jets of the
//! local variables (positions in mm, curvatures in 1/mm). `u`, `v` are a point's in-plane
//! coordinates along dp, do from the apex, `z` its height above the rest plane.
//!
//! Two surfaces written as a residual of a point have the principal curvatures (κp, κo) at
//! the apex ([`ImplicitSurface`]; the third [`TargetSurface`] is parametric):
//!
//! - The paper's paraboloid `z = ½κp u² + ½κo v²` (§3.2, eq. 4, with κ = 2A): a graph over
//!   the rest plane, so every state of curvature has one and no point of the plane is
//!   singular. Its curvature is κ only at the apex: at `κu = 2` it has dropped elevenfold, so
//!   a patch with a rim at `κR ≳ 1` bends mostly near its centre.
//! - The torus with the same apex curvatures: the circle of curvature κp in the (u, z) plane,
//!   swept about the axis parallel to dp at height 1/κo. It is exactly the cylinder of
//!   curvature κp when κo = 0, the cylinder of curvature κo when κp = 0 and the sphere when
//!   κp = κo, and its curvature along dp is κp everywhere, so a uniaxially bent patch is
//!   bent uniformly however far it wraps. It is singular on its sweep axis, which the rim
//!   of a dome wrapped past a quarter turn reaches. A point's coordinates on it are its
//!   meridian height `w` (the height above the circle of curvature κo, toward that circle's
//!   centre) and the two angles it subtends at the centres of the two circles; the arc
//!   lengths are those angles over the curvatures.

use crate::scenarios::jet::Jet;
use serde::{Deserialize, Serialize};

/// The surface a bending patch is drawn toward (see the module docs and the bending
/// patch's `translation_tie`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TargetSurface {
    /// `z = ½κp u² + ½κo v²`, each body centre tied to it.
    Paraboloid,
    /// The paper's formulation (§3.2): each body centre's height is the paraboloid's over its
    /// in-plane position, not an unknown (the bending patch's `centre_graph`); no tie.
    Graph,
    /// The torus of the module docs.
    Torus,
    /// The circle of curvature κp translated along the circle of curvature κo, each body
    /// carrying its two arc-length coordinates on it (the bending patch's `translation_tie`).
    #[default]
    Translation,
}

impl TargetSurface {
    /// The surface as a residual of a point, for the surfaces written that way.
    pub(super) fn implicit(self) -> Option<ImplicitSurface> {
        match self {
            TargetSurface::Paraboloid => Some(ImplicitSurface::Paraboloid),
            TargetSurface::Torus => Some(ImplicitSurface::Torus),
            TargetSurface::Graph | TargetSurface::Translation => None,
        }
    }
}

/// A target surface written as a residual `Q(u, v, z)` with arc lengths of a point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum ImplicitSurface {
    /// [`TargetSurface::Paraboloid`].
    Paraboloid,
    /// [`TargetSurface::Torus`].
    Torus,
}

impl ImplicitSurface {
    /// The surface residual `Q` (mm) of the point `(u, v, z)`: zero on the surface, ≈ the
    /// distance below it near the apex.
    pub fn residual<const N: usize>(self, u: Jet<N>, v: Jet<N>, z: Jet<N>, kappa_p: Jet<N>, kappa_o: Jet<N>) -> Jet<N> {
        match self {
            ImplicitSurface::Paraboloid => (kappa_p * u * u + kappa_o * v * v) * 0.5 - z,
            ImplicitSurface::Torus => torus_residual(u, v, z, kappa_p, kappa_o),
        }
    }

    /// The arc lengths `(s_p, s_o)` (mm) of the point `(u, v, z)` along the surface's two
    /// principal directions through the apex. Paraboloid: along the parabolas
    /// `z = ½κ u²` of its two principal sections, at the point's coordinates u and v
    /// (`parabola_arc_length`; exact on its cylinders). Torus: `torus_arc_lengths`, whose
    /// `reference` angles pick the branch.
    pub fn arc_lengths<const N: usize>(
        self,
        u: Jet<N>,
        v: Jet<N>,
        z: Jet<N>,
        kappa_p: Jet<N>,
        kappa_o: Jet<N>,
        reference: [f64; 2],
    ) -> [Jet<N>; 2] {
        match self {
            ImplicitSurface::Paraboloid => [parabola_arc_length(u, kappa_p), parabola_arc_length(v, kappa_o)],
            ImplicitSurface::Torus => torus_arc_lengths(u, v, z, kappa_p, kappa_o, reference),
        }
    }

    /// Distance (mm) of the point `(v, z)` from the surface's singular set: the torus's
    /// sweep axis (`sweep_axis_distance`); infinite for the paraboloid, which has none.
    pub fn singular_clearance(self, v: f64, z: f64, kappa_o: f64) -> f64 {
        match self {
            ImplicitSurface::Paraboloid => f64::INFINITY,
            ImplicitSurface::Torus => sweep_axis_distance(v, z, kappa_o),
        }
    }
}

/// Below this |κu| the parabola's arc length uses its series (truncation (κu)⁸, against
/// a cancellation of ~1e-16/(κu)⁴ in the closed form's second derivative in κ).
const PARABOLA_SERIES_BELOW: f64 = 1e-2;

/// Arc length (mm) from the apex to `u` along the parabola `z = ½κ u²`:
/// `∫₀ᵘ √(1 + κ²t²) dt = ½[u√(1 + κ²u²) + asinh(κu)/κ]`.
pub fn parabola_arc_length<const N: usize>(u: Jet<N>, kappa: Jet<N>) -> Jet<N> {
    let slope = kappa * u;
    if slope.value.abs() < PARABOLA_SERIES_BELOW {
        // √(1 + x²) = 1 + x²/2 − x⁴/8 + x⁶/16 − …, integrated term by term.
        let x2 = slope * slope;
        return u * (x2 * (x2 * (x2 * (1.0 / 112.0) + (-1.0 / 40.0)) + 1.0 / 6.0) + 1.0);
    }
    (u * (slope * slope + 1.0).sqrt() + slope.asinh() * kappa.recip()) * 0.5
}

/// The meridian height `w` (mm) of the point `(v, z)`: its distance from the circle of
/// curvature κo tangent to the rest plane at the apex, positive toward +z at the apex.
/// With the sweep axis at height `R = 1/κo` and `ρ` the point's distance from it,
/// `w = R − ρ = (2z − κo(z² + v²)) / (1 + √(κo²v² + (1 − κo z)²))`, the second form finite
/// at κo = 0 (where `w = z`) and for either sign of κo; it is singular only on the axis.
pub fn meridian_height<const N: usize>(v: Jet<N>, z: Jet<N>, kappa_o: Jet<N>) -> Jet<N> {
    let lever = -(kappa_o * z) + 1.0;
    let radius = (kappa_o * kappa_o * v * v + lever * lever).sqrt();
    (z * 2.0 - kappa_o * (z * z + v * v)) * (radius + 1.0).recip()
}

/// Distance (mm) of the point `(v, z)` from the torus's sweep axis (the line parallel to dp
/// at height 1/κo; infinite for κo = 0). The torus is singular there: a patch wrapped onto it
/// has no arc length along do.
pub fn sweep_axis_distance(v: f64, z: f64, kappa_o: f64) -> f64 {
    if kappa_o == 0.0 {
        return f64::INFINITY;
    }
    (v * v + (1.0 / kappa_o - z).powi(2)).sqrt()
}

/// The torus residual `Q = ½κp(u² + w²) − w` (mm), `w` the [`meridian_height`]: zero on the
/// target surface and, in the meridian plane, `½κp(d_c² − 1/κp²)` with `d_c` the distance
/// from the circle's centre, so ≈ the signed distance above the surface near it.
pub fn torus_residual<const N: usize>(u: Jet<N>, v: Jet<N>, z: Jet<N>, kappa_p: Jet<N>, kappa_o: Jet<N>) -> Jet<N> {
    let w = meridian_height(v, z, kappa_o);
    kappa_p * (u * u + w * w) * 0.5 - w
}

/// The arc lengths `(s_p, s_o)` (mm) of the point `(u, v, z)` along the target: `s_p` along
/// the circle of curvature κp in its meridian plane (`u` against the [`meridian_height`]),
/// `s_o` the sweep angle about the axis times `1/κo` (the arc along the circle of curvature κo
/// through the apex). Both are exact on the torus: the point at angles (α, β) has
/// `(s_p, s_o) = (α/κp, β/κo)`. `reference`: the two angles κp·s_p, κo·s_o the point had at
/// the last iterate (rad), which pick the branch of each ([`circle_arc_length`]).
pub fn torus_arc_lengths<const N: usize>(
    u: Jet<N>,
    v: Jet<N>,
    z: Jet<N>,
    kappa_p: Jet<N>,
    kappa_o: Jet<N>,
    reference: [f64; 2],
) -> [Jet<N>; 2] {
    let w = meridian_height(v, z, kappa_o);
    [circle_arc_length(u, w, kappa_p, reference[0]), circle_arc_length(v, z, kappa_o, reference[1])]
}

/// Below this |κ|·(|u| + |z|) the arc length uses its Taylor series in κ (truncation
/// ~(κL)⁴, against a cancellation of ~1e-16/(κL)² in the closed form's second derivatives).
const SERIES_BELOW: f64 = 1e-4;

/// Arc length (mm) from the apex along the circle of curvature κ tangent to the rest
/// plane there, of the point `(u, z)` of its plane, measured by the angle it subtends at the
/// circle's centre `(0, 1/κ)`: `s = (atan2(κu, 1 − κz) + 2πn)/κ` (exact for points on the
/// circle, and `s = u` for κ = 0). The turn count n puts the angle `κs` within π of
/// `reference` (rad): the angle the point had at the solve's last iterate, so a body that
/// wraps past half a turn (torus-knot corner bodies reach ±3.7 rad) keeps a continuous arc
/// length instead of jumping by 2π/κ where atan2 changes branch. (A fixed reference, such as
/// the angle its rest coordinate would have, jumps where a body strays π from it: a corner
/// body pulled to the far side of the circle stalled a solve on a +997 N·mm jump.)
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
    let turns = ((reference - angle.value) / std::f64::consts::TAU).round();
    (angle + std::f64::consts::TAU * turns) * kappa.recip()
}

#[cfg(test)]
/// `sin(κs)/κ` and `(1 − cos(κs))/κ`: the point at arc length s along the circle of
/// curvature κ tangent to the axis at the origin (the line for κ = 0).
pub(super) fn on_circle(kappa: f64, s: f64) -> (f64, f64) {
    if kappa == 0.0 {
        (s, 0.0)
    } else {
        ((kappa * s).sin() / kappa, (1.0 - (kappa * s).cos()) / kappa)
    }
}

#[cfg(test)]
/// The torus point at arc lengths (s_p, s_o): the generator's point at s_p (meridian
/// height w), swept by the angle κo·s_o about the axis at height 1/κo.
pub(super) fn torus_point(kappa_p: f64, kappa_o: f64, s_p: f64, s_o: f64) -> [f64; 3] {
    let (u, w) = on_circle(kappa_p, s_p);
    if kappa_o == 0.0 {
        return [u, s_o, w];
    }
    let (axis, angle) = (1.0 / kappa_o, kappa_o * s_o);
    let rho = axis - w;
    [u, rho * angle.sin(), axis - rho * angle.cos()]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constant(value: f64) -> Jet<3> {
        Jet::constant(value)
    }

    const CURVATURES: [[f64; 2]; 7] =
        [[0.3, 0.0], [0.0, 0.3], [0.25, 0.25], [-0.2, -0.2], [0.3, -0.15], [-0.2, 0.1], [0.44, 0.036]];

    #[test]
    fn torus_points_lie_on_the_surface_with_their_arc_lengths() {
        for [kp, ko] in CURVATURES {
            // Wraps up to 2.4 rad, every point on the apex side of the sweep axis.
            for (sp, so) in [(0.0, 0.0), (4.0, -2.0), (-5.5, 6.0), (2.0, 8.0), (-3.0, -3.0)] {
                let [u, v, z] = torus_point(kp, ko, sp, so);
                let (cu, cv, cz, ckp, cko) = (constant(u), constant(v), constant(z), constant(kp), constant(ko));
                let q = torus_residual(cu, cv, cz, ckp, cko);
                assert!(q.value.abs() < 1e-12, "κ ({kp}, {ko}) at ({sp}, {so}): Q = {}", q.value);
                let [arc_p, arc_o] = torus_arc_lengths(cu, cv, cz, ckp, cko, [kp * sp, ko * so]);
                assert!((arc_p.value - sp).abs() < 1e-12, "κ ({kp}, {ko}) s_p {sp}: {}", arc_p.value);
                assert!((arc_o.value - so).abs() < 1e-12, "κ ({kp}, {ko}) s_o {so}: {}", arc_o.value);
            }
        }
        // Cylinders are the circle of either curvature extruded along the other axis, and the
        // sphere is swept about its own centre.
        let (u, z) = on_circle(0.3, 2.0);
        let cylinder = torus_residual(constant(u), constant(7.0), constant(z), constant(0.3), constant(0.0));
        assert!(cylinder.value.abs() < 1e-12);
        let (v, z) = on_circle(0.3, 2.0);
        let cylinder = torus_residual(constant(7.0), constant(v), constant(z), constant(0.0), constant(0.3));
        assert!(cylinder.value.abs() < 1e-12);
        let (r, z) = on_circle(0.25, 6.0);
        let sphere = torus_residual(constant(0.6 * r), constant(0.8 * r), constant(z), constant(0.25), constant(0.25));
        assert!(sphere.value.abs() < 1e-12, "{}", sphere.value);
        // Flat: the plane z = 0, and arc length is the coordinate.
        let flat = torus_residual(constant(3.0), constant(2.0), constant(0.5), constant(0.0), constant(0.0));
        assert_eq!(flat.value, -0.5);
        assert_eq!(circle_arc_length(constant(3.0), constant(0.5), constant(0.0), 3.0).value, 3.0);
    }

    #[test]
    fn parabola_arc_length_is_the_integral_of_the_line_element() {
        // Simpson's rule on ∫₀ᵘ √(1 + κ²t²) dt, both sides of the series switch and both signs.
        for (u, kappa) in [(3.0, 0.2), (-5.0, 0.4), (2.0, -1.5), (4.0, 1e-3), (-3.0, 2e-3), (6.0, 0.0)] {
            let steps = 2000;
            let h = u / steps as f64;
            let line = |t: f64| (1.0 + kappa * kappa * t * t).sqrt();
            let simpson: f64 = (0..steps)
                .map(|i| {
                    let t = i as f64 * h;
                    h / 6.0 * (line(t) + 4.0 * line(t + 0.5 * h) + line(t + h))
                })
                .sum();
            let arc = parabola_arc_length(constant(u), constant(kappa)).value;
            assert!((arc - simpson).abs() < 1e-10 * simpson.abs(), "u {u} κ {kappa}: {arc} vs {simpson}");
        }
        for point in [[3.0, 0.2, 0.0], [-5.0, 1e-3, 0.0], [2.0, 5.1e-3, 0.0], [2.0, 4.9e-3, 0.0]] {
            check_jet(|x| parabola_arc_length(x[0], x[1]), point, "parabola arc");
        }
    }

    #[test]
    fn paraboloid_residual_vanishes_on_the_graph_and_has_no_singular_point() {
        let paraboloid = ImplicitSurface::Paraboloid;
        for [kp, ko] in CURVATURES {
            for (u, v) in [(0.0, 0.0), (40.0, -30.0), (-7.0, 12.0)] {
                let z = 0.5 * (kp * u * u + ko * v * v);
                let q = paraboloid.residual(constant(u), constant(v), constant(z), constant(kp), constant(ko));
                assert!(q.value.abs() < 1e-12 * (1.0 + z.abs()), "κ ({kp}, {ko}) at ({u}, {v}): {}", q.value);
                assert_eq!(paraboloid.singular_clearance(v, z, ko), f64::INFINITY);
            }
        }
        for point in [[3.0, -2.0, 0.7, 0.3, 0.1], [-5.0, 4.0, 2.0, 0.25, -0.2]] {
            check_jet(|x| paraboloid.residual(x[0], x[1], x[2], x[3], x[4]), point, "paraboloid Q");
            for axis in 0..2 {
                check_jet(|x| paraboloid.arc_lengths(x[0], x[1], x[2], x[3], x[4], [0.0; 2])[axis], point, "arc");
            }
        }
    }

    #[test]
    fn sweep_axis_distance_is_the_distance_from_the_line_at_height_one_over_kappa() {
        assert!((sweep_axis_distance(3.0, 1.0, 0.2) - 5.0).abs() < 1e-12); // axis at z = 5: (3, −4)
        assert!((sweep_axis_distance(3.0, -1.0, -0.2) - 5.0).abs() < 1e-12); // axis at z = −5: (3, 4)
        assert_eq!(sweep_axis_distance(3.0, 1.0, 0.0), f64::INFINITY);
        // The swept point at meridian height w lies R − w from the axis.
        let [_, v, z] = torus_point(0.22, 0.16, 6.0, 4.0);
        let (_, w) = on_circle(0.22, 6.0);
        assert!((sweep_axis_distance(v, z, 0.16) - (1.0 / 0.16 - w)).abs() < 1e-12);
    }

    #[test]
    fn uniaxial_bending_has_no_cap_inside_the_patch() {
        // The torus-knot state whose closed quadric capped at 8.3 mm: every point of an 11 mm
        // patch (arc lengths to ±11 along both axes) lies on the torus and has its exact arc
        // lengths.
        let (kp, ko) = (0.44, 0.036);
        for sp in [-11.0, -7.0, 0.5, 7.0, 11.0] {
            for so in [-11.0, -8.3, 0.0, 8.3, 11.0] {
                let [u, v, z] = torus_point(kp, ko, sp, so);
                let arcs = torus_arc_lengths(
                    constant(u),
                    constant(v),
                    constant(z),
                    constant(kp),
                    constant(ko),
                    [kp * sp, ko * so],
                );
                assert!((arcs[0].value - sp).abs() < 1e-12 && (arcs[1].value - so).abs() < 1e-12, "({sp}, {so})");
            }
        }
    }

    #[test]
    fn residual_is_the_normal_distance_near_a_sphere() {
        // Q = −d(1 − κd/2) for a point at distance d inside the sphere of curvature κ
        // (toward its centre (0, 0, 1/κ)).
        let (kappa, angle, d) = (0.2_f64, 1.1_f64, 0.01);
        let radius = 1.0 / kappa;
        let (r, z) = ((radius - d) * angle.sin(), radius - (radius - d) * angle.cos());
        let q = torus_residual(constant(0.6 * r), constant(0.8 * r), constant(z), constant(kappa), constant(kappa));
        assert!((q.value + d * (1.0 - 0.5 * kappa * d)).abs() < 1e-12, "{}", q.value);
    }

    /// Central differences of `f`'s value and gradient at `point` against its jet.
    fn check_jet<const N: usize>(f: impl Fn([Jet<N>; N]) -> Jet<N>, point: [f64; N], what: &str) {
        let at = |p: [f64; N]| f(std::array::from_fn(|i| Jet::variable(p[i], i)));
        let jet = at(point);
        let h = 1e-6;
        for i in 0..N {
            let (mut plus, mut minus) = (point, point);
            plus[i] += h;
            minus[i] -= h;
            let fd = (at(plus).value - at(minus).value) / (2.0 * h);
            assert!(
                (fd - jet.gradient[i]).abs() < 1e-6 * (1.0 + fd.abs()),
                "{what} ∂{i} at {point:?}: {fd} vs {}",
                jet.gradient[i]
            );
            let column = (at(plus).gradient - at(minus).gradient) / (2.0 * h);
            for j in 0..N {
                let exact = jet.hessian[(j, i)];
                assert!(
                    (column[j] - exact).abs() < 1e-5 * (1.0 + exact.abs()),
                    "{what} ∂{j}∂{i} at {point:?}: {} vs {exact}",
                    column[j]
                );
            }
        }
    }

    #[test]
    fn surface_residual_and_arc_lengths_match_finite_differences() {
        // Off the surface, for both signs of both curvatures and through κo = 0's neighbourhood.
        for point in [
            [3.0, -2.0, 0.7, 0.3, 0.1],
            [-5.0, 4.0, 2.0, 0.25, -0.2],
            [1.0, 6.0, -1.5, -0.3, 2e-4],
            [4.0, 3.0, 1.0, 0.0, 0.4],
        ] {
            check_jet(|x| torus_residual(x[0], x[1], x[2], x[3], x[4]), point, "Q");
            for axis in 0..2 {
                check_jet(
                    |x| {
                        torus_arc_lengths(x[0], x[1], x[2], x[3], x[4], [point[3] * point[0], point[4] * point[1]])
                            [axis]
                    },
                    point,
                    "arc",
                );
            }
        }
    }

    #[test]
    fn arc_length_derivatives_match_finite_differences_on_both_branches() {
        // κL from 2e-5 (series) through the switch to 4; (u, z, κ), the branch of the rest angle.
        for point in [[3.0, 0.4, 5e-6], [3.0, 0.4, 3.1e-5], [3.0, 0.4, 2.9e-5], [5.0, 2.0, 0.4], [-4.0, 6.0, 0.3]] {
            check_jet(|x| circle_arc_length(x[0], x[1], x[2], point[2] * point[0]), point, "arc");
        }
    }

    #[test]
    fn arc_length_stays_continuous_past_half_a_turn() {
        // Points of the circle of curvature κ at angles through ±π: the arc length is the
        // angle over κ on both sides of the atan2 branch cut, for references on the same side.
        let kappa = 0.4_f64;
        for angle in [3.0, 3.1, 3.2, 3.4, -3.0, -3.2, -3.4] {
            let (u, z) = (f64::sin(angle) / kappa, (1.0 - f64::cos(angle)) / kappa);
            let reference = angle.signum() * 3.0; // the angle at a previous iterate (rad)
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
                3.0,
            )
        };
        let h = 1e-6;
        let fd = (point(0.4 + h).value - point(0.4 - h).value) / (2.0 * h);
        assert!((fd - point(0.4).gradient[2]).abs() < 1e-5 * fd.abs(), "{fd} vs {}", point(0.4).gradient[2]);
    }

    #[test]
    fn arc_length_follows_a_point_around_more_than_a_turn() {
        // A point walked around the circle by 0.5 rad per iterate, each arc length taken with
        // the previous iterate's angle as reference, keeps s = angle/κ up to 7 rad; against
        // the fixed reference 0 it would come back 2π/κ short.
        let kappa = 0.4_f64;
        let mut reference = 0.0;
        for step in 1..=14 {
            let angle = 0.5 * step as f64;
            let (u, z) = (angle.sin() / kappa, (1.0 - angle.cos()) / kappa);
            let arc = circle_arc_length(constant(u), constant(z), constant(kappa), reference);
            assert!((arc.value - angle / kappa).abs() < 1e-12, "angle {angle}: {}", arc.value);
            reference = kappa * arc.value;
        }
        let (u, z) = (7.0_f64.sin() / kappa, (1.0 - 7.0_f64.cos()) / kappa);
        let fixed = circle_arc_length(constant(u), constant(z), constant(kappa), 0.0);
        assert!((fixed.value - (7.0 - std::f64::consts::TAU) / kappa).abs() < 1e-12);
    }
}
