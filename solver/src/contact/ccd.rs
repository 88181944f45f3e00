//! Continuous collision detection with a minimum separation, by additive CCD
//! (Li et al. 2021, "Codimensional Incremental Potential Contact", §5, Algorithm 1:
//! conservative advancement).
//!
//! Trajectories are linear, x(t) = x0 + t (x1 − x0) for t ∈ [0, 1]. Let d(t) be the
//! pair's exact distance (not squared), d0 = d(0) and e0 = d0 − d_min the initial
//! excess over the minimum separation. With the displacements made relative (their
//! mean removed, which leaves distances unchanged), the distance changes at rate at
//! most l_p = ‖p₀‖ + maxⱼ‖pⱼ‖ (point–triangle) or max(‖p₀‖, ‖p₁‖) + max(‖p₂‖, ‖p₃‖)
//! (edge–edge), so advancing by a fraction of (d − d_min)/l_p can never reach d_min.
//!
//! Guarantees of the result t* ∈ [0, t_max] (up to the rounding of one distance
//! evaluation):
//! - d(t) ≥ d_min + (1 − STEP_FRACTION) · GAP_FRACTION · e0 > d_min for every
//!   t ∈ [0, t*]: no tunnelling, and t* is earlier than the first time d reaches d_min;
//! - d(t*) ≥ d_min + GAP_FRACTION · e0: the state at t* keeps a tenth of the initial
//!   gap, so the caller may step all the way to t* (multiplying by 0.9 stays safe);
//! - if d(t) ≥ d_min + GAP_FRACTION · e0 on all of [0, t_max], then t* = t_max
//!   (unless the iteration cap is hit).
//!
//! Already touching pairs (d0 ≤ d_min) and invalid input (non-finite positions,
//! negative or non-finite d_min) certify no motion: t* = 0. A pair that creeps for
//! more than [`CCD_MAX_ITERATIONS`] steps (e.g. sliding at a tiny excess) returns the
//! last certified time, which satisfies both guarantees above.

use super::distance::{
    edge_edge_distance, edge_edge_distance_type, point_triangle_distance, point_triangle_distance_type,
};
use nalgebra::Vector3;

/// Fraction of the initial excess e0 that the state at t* keeps.
pub const GAP_FRACTION: f64 = 0.1;
/// Fraction of the certified safe time (d − d_min)/l_p taken per advancement step.
pub const STEP_FRACTION: f64 = 0.9;
/// Cap on advancement steps per pair.
pub const CCD_MAX_ITERATIONS: usize = 100_000;

/// Largest certified time t* ≤ t_max for the point `x[0]` against the triangle
/// (`x[1]`, `x[2]`, `x[3]`) moving linearly from `x0` to `x1` (mm) with minimum separation
/// `d_min` (mm); see the module documentation for what is guaranteed.
pub fn point_triangle_ccd(x0: &[Vector3<f64>; 4], x1: &[Vector3<f64>; 4], d_min: f64, t_max: f64) -> f64 {
    let distance = |x: &[Vector3<f64>; 4]| {
        let [p, t0, t1, t2] = x;
        point_triangle_distance(p, t0, t1, t2, point_triangle_distance_type(p, t0, t1, t2)).sqrt()
    };
    let speed_bound = |p: &[Vector3<f64>; 4]| p[0].norm() + p[1].norm().max(p[2].norm()).max(p[3].norm());
    additive_ccd(x0, x1, d_min, t_max, distance, speed_bound)
}

/// Largest certified time t* ≤ t_max for the edge (`x[0]`, `x[1]`) against the edge
/// (`x[2]`, `x[3]`) moving linearly from `x0` to `x1` (mm) with minimum separation
/// `d_min` (mm); see the module documentation for what is guaranteed.
pub fn edge_edge_ccd(x0: &[Vector3<f64>; 4], x1: &[Vector3<f64>; 4], d_min: f64, t_max: f64) -> f64 {
    let distance = |x: &[Vector3<f64>; 4]| {
        let [a0, a1, b0, b1] = x;
        edge_edge_distance(a0, a1, b0, b1, edge_edge_distance_type(a0, a1, b0, b1)).sqrt()
    };
    let speed_bound = |p: &[Vector3<f64>; 4]| p[0].norm().max(p[1].norm()) + p[2].norm().max(p[3].norm());
    additive_ccd(x0, x1, d_min, t_max, distance, speed_bound)
}

/// Conservative advancement (Li et al. 2021, Algorithm 1) for any pair, given its
/// exact distance and the bound l_p on the rate of change of that distance.
fn additive_ccd(
    x0: &[Vector3<f64>; 4],
    x1: &[Vector3<f64>; 4],
    d_min: f64,
    t_max: f64,
    distance: impl Fn(&[Vector3<f64>; 4]) -> f64,
    speed_bound: impl Fn(&[Vector3<f64>; 4]) -> f64,
) -> f64 {
    let t_max = if t_max.is_nan() { 0.0 } else { t_max.clamp(0.0, 1.0) };
    if t_max == 0.0 || !(d_min.is_finite() && d_min >= 0.0) {
        return 0.0;
    }
    let displacement = [0, 1, 2, 3].map(|i| x1[i] - x0[i]);
    let mean = (displacement[0] + displacement[1] + displacement[2] + displacement[3]) / 4.0;
    let l_p = speed_bound(&displacement.map(|p| p - mean));
    let d0 = distance(x0);
    if !(d0.is_finite() && d0 > d_min && l_p.is_finite()) {
        return 0.0;
    }
    if l_p == 0.0 {
        return t_max; // a common translation: the distance is constant.
    }
    let at = |t: f64| [0, 1, 2, 3].map(|i| x0[i] + t * displacement[i]);
    let gap = GAP_FRACTION * (d0 - d_min);
    // The first step keeps d ≥ d_min + gap by construction, so it needs no check.
    let mut t = ((1.0 - GAP_FRACTION) * (d0 - d_min) / l_p).min(t_max);
    if t >= t_max {
        return t_max; // most pairs of a step: no need to look at the distance there.
    }
    let mut excess = distance(&at(t)) - d_min;
    for _ in 0..CCD_MAX_ITERATIONS {
        if t >= t_max {
            return t_max;
        }
        let next = (t + STEP_FRACTION * excess / l_p).min(t_max);
        let next_excess = distance(&at(next)) - d_min;
        if next_excess.is_nan() || next_excess < gap {
            return t;
        }
        (t, excess) = (next, next_excess);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::Rng;

    fn triangle_at_origin() -> [Vector3<f64>; 3] {
        [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0)]
    }

    fn lerp(x0: &[Vector3<f64>; 4], x1: &[Vector3<f64>; 4], t: f64) -> [Vector3<f64>; 4] {
        [0, 1, 2, 3].map(|i| x0[i].lerp(&x1[i], t))
    }

    fn pt_distance(x: &[Vector3<f64>; 4]) -> f64 {
        let [p, t0, t1, t2] = x;
        point_triangle_distance(p, t0, t1, t2, point_triangle_distance_type(p, t0, t1, t2)).sqrt()
    }

    fn ee_distance(x: &[Vector3<f64>; 4]) -> f64 {
        let [a0, a1, b0, b1] = x;
        edge_edge_distance(a0, a1, b0, b1, edge_edge_distance_type(a0, a1, b0, b1)).sqrt()
    }

    #[test]
    fn point_moving_at_a_triangle_stops_before_the_analytic_impact() {
        let [t0, t1, t2] = triangle_at_origin();
        let x0 = [Vector3::new(0.2, 0.2, 1.0), t0, t1, t2];
        let x1 = [Vector3::new(0.2, 0.2, -1.0), t0, t1, t2];
        for d_min in [0.0, 0.2] {
            // z(t) = 1 − 2t reaches d_min at t = (1 − d_min)/2.
            let impact = (1.0 - d_min) / 2.0;
            let t = point_triangle_ccd(&x0, &x1, d_min, 1.0);
            assert!(t < impact && t >= 0.85 * impact, "d_min {d_min}: t* {t} vs impact {impact}");
            assert!(pt_distance(&lerp(&x0, &x1, t)) - d_min >= GAP_FRACTION * (1.0 - d_min) - 1e-12);
        }
    }

    #[test]
    fn crossing_edges_stop_before_the_analytic_impact() {
        let (eb0, eb1) = (Vector3::new(0.0, -1.0, 0.0), Vector3::new(0.0, 1.0, 0.0));
        let x0 = [Vector3::new(-1.0, 0.0, 1.0), Vector3::new(1.0, 0.0, 1.0), eb0, eb1];
        let x1 = [Vector3::new(-1.0, 0.0, -1.0), Vector3::new(1.0, 0.0, -1.0), eb0, eb1];
        for d_min in [0.0, 0.2] {
            let impact = (1.0 - d_min) / 2.0;
            let t = edge_edge_ccd(&x0, &x1, d_min, 1.0);
            assert!(t < impact && t >= 0.85 * impact, "d_min {d_min}: t* {t} vs impact {impact}");
        }
        // Stopping early is allowed: t_max caps the result.
        assert_eq!(edge_edge_ccd(&x0, &x1, 0.0, 0.1), 0.1);
    }

    /// Random trajectories: the dense-sampled exact distance stays above d_min on
    /// [0, t*], t* keeps the promised gap, and a trajectory that provably stays far
    /// gets the whole step.
    type CcdFunction = fn(&[Vector3<f64>; 4], &[Vector3<f64>; 4], f64, f64) -> f64;

    /// Half the trajectories are aimed: the first `leading` vertices (the point, or
    /// edge a) are mirrored through the centroid of the other primitive.
    fn assert_no_tunnelling(ccd: CcdFunction, distance: fn(&[Vector3<f64>; 4]) -> f64, leading: usize, seed: u64) {
        let mut rng = Rng::new(seed);
        let (mut stopped, mut free) = (0, 0);
        let samples = 2000;
        for case in 0..400 {
            let d_min = if case % 2 == 0 { 0.0 } else { 0.05 };
            let x0 = rng.points(-1.0, 1.0);
            let d0 = distance(&x0);
            if d0 <= d_min {
                continue;
            }
            let x1 = if case % 4 < 2 {
                x0.map(|x| x + rng.vector(-1.5, 1.5))
            } else {
                let centroid = x0[leading..].iter().sum::<Vector3<f64>>() / (4 - leading) as f64;
                let mut x1 = x0.map(|x| x + rng.vector(-0.1, 0.1));
                for x in x1.iter_mut().take(leading) {
                    *x = 2.0 * centroid - *x;
                }
                x1
            };
            let t_star = ccd(&x0, &x1, d_min, 1.0);
            assert!((0.0..=1.0).contains(&t_star));
            for i in 0..=samples {
                let d = distance(&lerp(&x0, &x1, t_star * i as f64 / samples as f64));
                assert!(d > d_min, "case {case}: distance {d} ≤ d_min {d_min} before t* {t_star}");
            }
            let gap = GAP_FRACTION * (d0 - d_min);
            assert!(distance(&lerp(&x0, &x1, t_star)) - d_min >= gap * (1.0 - 1e-9), "case {case}: gap lost");
            // Lipschitz bound on the sampled distance over [0, 1] (every point moves ≤ ‖Δx‖).
            let speed = (0..4).map(|i| (x1[i] - x0[i]).norm()).fold(0.0, f64::max) * 2.0;
            let sampled_min = (0..=samples)
                .map(|i| distance(&lerp(&x0, &x1, i as f64 / samples as f64)))
                .fold(f64::INFINITY, f64::min);
            if sampled_min - speed / (2.0 * samples as f64) > d_min + gap {
                assert_eq!(t_star, 1.0, "case {case}: a far trajectory was cut");
            }
            if t_star < 1.0 {
                stopped += 1;
            } else {
                free += 1;
            }
        }
        assert!(stopped > 50 && free > 50, "trajectories must exercise both outcomes: {stopped} stopped, {free} free");
    }

    #[test]
    fn random_point_triangle_trajectories_never_tunnel() {
        assert_no_tunnelling(point_triangle_ccd, pt_distance, 1, 61);
    }

    #[test]
    fn random_edge_edge_trajectories_never_tunnel() {
        assert_no_tunnelling(edge_edge_ccd, ee_distance, 2, 62);
    }

    #[test]
    fn parallel_and_degenerate_pairs_terminate_safely() {
        // Parallel edges approaching face to face: impact at t = 0.5 − d_min/2.
        let x0 = [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(1.0, 0.0, 1.0),
            Vector3::new(0.2, 0.0, 0.0),
            Vector3::new(1.4, 0.0, 0.0),
        ];
        let x1 = [Vector3::new(0.0, 0.0, -1.0), Vector3::new(1.0, 0.0, -1.0), x0[2], x0[3]];
        let t = edge_edge_ccd(&x0, &x1, 0.1, 1.0);
        assert!(t < 0.45 && t > 0.35, "parallel edges: {t}");
        // Zero-length edge (a point) against an edge, and a collinear triangle.
        let (above, below) = (Vector3::new(0.5, 0.0, 1.0), Vector3::new(0.5, 0.0, -1.0));
        let point_edge = [above, above, x0[2], x0[3]];
        let point_edge_end = [below, below, x0[2], x0[3]];
        assert!(edge_edge_ccd(&point_edge, &point_edge_end, 0.0, 1.0) < 0.5);
        let flat =
            [Vector3::new(0.5, 0.5, 1.0), Vector3::zeros(), Vector3::new(1.0, 1.0, 0.0), Vector3::new(2.0, 2.0, 0.0)];
        let flat_end = [Vector3::new(0.5, 0.5, -1.0), flat[1], flat[2], flat[3]];
        assert!(point_triangle_ccd(&flat, &flat_end, 0.0, 1.0) < 0.5);
        // No relative motion: the full step; already touching or invalid: no step.
        let shifted = x0.map(|x| x + Vector3::new(3.0, -1.0, 2.0));
        assert_eq!(edge_edge_ccd(&x0, &shifted, 0.1, 1.0), 1.0);
        assert_eq!(edge_edge_ccd(&x0, &x1, 1.0, 1.0), 0.0);
        assert_eq!(edge_edge_ccd(&x0, &x1, f64::NAN, 1.0), 0.0);
        let broken = [Vector3::new(f64::NAN, 0.0, 0.0), x0[1], x0[2], x0[3]];
        assert_eq!(edge_edge_ccd(&broken, &x1, 0.0, 1.0), 0.0);
    }

    #[test]
    fn sliding_at_a_tiny_gap_hits_the_cap_and_returns_a_safe_time() {
        let [t0, t1, t2] = triangle_at_origin();
        let x0 = [Vector3::new(0.1, 0.1, 1e-9), t0, t1, t2];
        let x1 = [Vector3::new(0.3, 0.1, 1e-9), t0, t1, t2];
        let start = std::time::Instant::now();
        let t = point_triangle_ccd(&x0, &x1, 0.0, 1.0);
        assert!(start.elapsed().as_secs_f64() < 1.0, "the iteration cap must bound the work");
        assert!(t > 0.0 && t < 1.0, "capped result {t}");
        assert!(pt_distance(&lerp(&x0, &x1, t)) > 0.0);
    }
}
