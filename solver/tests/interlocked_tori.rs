//! Analytic oracle: two interlocked tori (R, r) can move their centres between 2r and
//! 2R − 2r apart.

use nalgebra::{Matrix3, Rotation3, Vector3};
use solver::geometry::torus;
use solver::newton::NewtonSettings;
use solver::scenarios::finite_patch::{solve_patch, PatchLoads};
use solver::system::{Body, ContactParams};
use std::sync::Arc;

const R: f64 = 2.5;
const RADIUS: f64 = 0.5;

/// Ring A in the xy plane at the origin (clamped), ring B in the xz plane at (R, 0, 0),
/// pushed or pulled along x; `axis_only` leaves B only its x translation.
fn separation(force_x: f64, axis_only: bool) -> (f64, usize, usize) {
    let shape = Arc::new(torus(R, RADIUS, solver::geometry::default_torus_segments(R, RADIUS)).unwrap());
    let quarter_turn = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2).into_inner();
    let bodies = vec![
        Body::placed(shape.clone(), &Vector3::zeros(), &Matrix3::identity()),
        Body::placed(shape, &Vector3::new(R, 0.0, 0.0), &quarter_turn),
    ];
    let loads = PatchLoads {
        gravity: Vector3::zeros(),
        point_loads: vec![(1, Vector3::new(force_x, 0.0, 0.0))],
        clamped: vec![0],
        fixed_dofs: if axis_only { (13..24).collect() } else { Vec::new() },
        ..PatchLoads::default()
    };
    let result = solve_patch(bodies, &loads, ContactParams::default(), &NewtonSettings::default());
    assert!(result.stats.converged, "{:?}", result.stats.stages.last().map(|s| &s.termination));
    let history = &result.stats.stages[0].energy_history;
    assert!(history.windows(2).all(|w| w[1] <= w[0]), "energy must decrease");
    let d = (result.centers[1] - result.centers[0]).norm();
    eprintln!(
        "force {force_x}, axis_only {axis_only}: distance {d}, {} iterations, min gap {}",
        result.stats.newton_iterations, result.stats.min_distance
    );
    (d, result.stats.intersecting_pairs, result.stats.newton_iterations)
}

fn assert_within_one_percent(value: f64, expected: f64) {
    assert!((value - expected).abs() <= 0.01 * expected, "{value} is not within 1 % of {expected}");
}

#[test]
fn pulled_apart_along_the_axis_the_centres_reach_2r_minus_2r() {
    let (d, intersections, _) = separation(0.5, true);
    assert_eq!(intersections, 0);
    assert!(d < 2.0 * R - 2.0 * RADIUS, "the barrier keeps a gap: {d}");
    assert_within_one_percent(d, 2.0 * R - 2.0 * RADIUS);
}

#[test]
fn pushed_together_along_the_axis_the_centres_reach_2r() {
    let (d, intersections, _) = separation(-0.5, true);
    assert_eq!(intersections, 0);
    assert!(d > 2.0 * RADIUS);
    assert_within_one_percent(d, 2.0 * RADIUS);
}

#[test]
fn a_free_ring_pulled_away_stops_at_2r_minus_2r() {
    let (d, intersections, _) = separation(0.5, false);
    assert_eq!(intersections, 0);
    assert_within_one_percent(d, 2.0 * R - 2.0 * RADIUS);
}
