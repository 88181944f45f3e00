//! A finite bending patch approaches the size-independent periodic cylinder as it grows
//! (paper §4.2, Fig. 8): on the threefold chainmail, patches of 4, 6 and 8 elements across
//! (radius 2, 3, 4 lattice vectors) have uniaxial limits whose gap to the periodic limit
//! shrinks with size, the largest within 10 %. Every patch ends in equilibrium and
//! intersection-free by the exact tests.

mod common;

use solver::sampling::{Probe, ProbeKind, ProbeSettings, Sign, Space};
use solver::scenarios::paraboloid_patch::{bend_patch_system, run_bend_probe};
use solver::scenarios::periodic_cylinder::run_cylinder_probe;

#[test]
fn threefold_patches_approach_the_periodic_cylinder_as_they_grow() {
    let material = common::example("threefold-chainmail.json");
    let settings = ProbeSettings::default();
    let cylinder = settings.cylinder_probe(&material, 0.0, Sign::Positive);
    let periodic = run_cylinder_probe(&material, &cylinder, settings.contact.clone(), &settings.newton());
    assert!(periodic.stats.converged && periodic.stats.intersecting_pairs == 0, "{:?}", periodic.stats);
    let probe = Probe {
        space: Space::Bend,
        direction_index: 0,
        theta: 0.0,
        kind: ProbeKind::Uniaxial { direction: Sign::Positive },
    };
    let gaps: Vec<f64> = [4.0, 6.0, 8.0]
        .iter()
        .map(|elements| {
            let sized = ProbeSettings { patch_radius_cells: 0.5 * elements, ..ProbeSettings::default() };
            let bend = sized.bend_probe(&material, &probe);
            let result = run_bend_probe(&material, &bend, sized.contact.clone(), &sized.bend_newton());
            assert!(result.residual < 1e-2, "{elements} across: residual {}", result.residual);
            let system = bend_patch_system(&material, bend.patch_radius, sized.contact.clone());
            assert!(system.intersecting_pairs(&result.dofs).is_empty(), "{elements} across: interpenetrating pairs");
            (result.kappa_p - periodic.kappa) / periodic.kappa
        })
        .collect();
    assert!(gaps.windows(2).all(|w| w[1].abs() < w[0].abs()), "gaps to the periodic limit {gaps:?}");
    assert!(gaps[2].abs() < 0.1, "8 elements across: gap {}", gaps[2]);
}
