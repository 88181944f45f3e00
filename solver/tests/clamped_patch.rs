//! A small clamped disk patch of the square 4-in-1 under a point load on its centre element
//! reaches a true static equilibrium: intersection-free, the loaded element displaced
//! downward, and the net force on every free body small against the force it carries.

mod common;

use nalgebra::{DMatrix, DVector, Vector3};
use solver::bodies::affine::DOFS_PER_BODY;
use solver::newton::NewtonSettings;
use solver::scenarios::finite_patch::{patch_system, solve_patch, PatchLoads};
use solver::scenarios::tiling::disk_patch_bodies;
use solver::system::ContactParams;

#[test]
fn a_clamped_patch_under_a_point_load_reaches_an_intersection_free_equilibrium() {
    let material = common::example("square-4in1.json");
    // 1.5 cells around the first ring: 21 elements, the 12 beyond 0.75·radius clamped.
    let radius = 1.5 * material.lattice[0].norm();
    let bodies = disk_patch_bodies(&material, radius);
    let center = material.instances[0].position.xy();
    let distance = |b: usize| (bodies[b].rest_center.xy() - center).norm();
    let loaded = (0..bodies.len()).min_by(|&a, &b| distance(a).total_cmp(&distance(b))).unwrap();
    let clamped: Vec<usize> = (0..bodies.len()).filter(|&b| distance(b) > 0.75 * radius).collect();
    assert!(bodies.len() >= 19 && !clamped.is_empty() && !clamped.contains(&loaded));
    let force = Vector3::new(0.0, 0.0, -0.5);
    let loads = PatchLoads { point_loads: vec![(loaded, force)], clamped: clamped.clone(), ..PatchLoads::default() };
    let params = ContactParams::default();
    let settings = NewtonSettings::default();
    let result = solve_patch(bodies.clone(), &loads, params.clone(), &settings);

    assert!(result.stats.converged, "{:?}", result.stats.stages[0].termination);
    assert!(result.residual <= settings.force_tolerance, "residual {}", result.residual);
    assert_eq!(result.stats.intersecting_pairs, 0);
    let drop = bodies[loaded].rest_center.z - result.centers[loaded].z;
    assert!(drop > 1.0, "the loaded element must sag: it moved down {drop} mm");
    for &b in &clamped {
        assert_eq!(result.centers[b], bodies[b].rest_center, "clamped body {b} moved");
    }

    // Independently of the solver's own check: the net force on each free body, from the
    // contact and orthogonality gradients plus its weight and load, is below 1 % of what it carries.
    let system = patch_system(bodies, params);
    let n = system.dofs();
    let (mut gradient, mut hessian) = (DVector::zeros(n), DMatrix::zeros(n, n));
    system.contact(&result.dofs, Some((&mut gradient, &mut hessian)));
    system.orthogonality(&result.dofs, Some((&mut gradient, &mut hessian)));
    for (b, body) in system.bodies.iter().enumerate().filter(|(b, _)| !clamped.contains(b)) {
        let weight = loads.density * body.shape.volume * loads.gravity;
        let applied = if b == loaded { force } else { Vector3::zeros() };
        let net = gradient.fixed_rows::<3>(DOFS_PER_BODY * b) - weight - applied;
        let carried = weight.norm() + applied.norm();
        assert!(net.norm() <= 1e-2 * carried, "body {b}: net force {} N against {carried} N", net.norm());
    }
}
