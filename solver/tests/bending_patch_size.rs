//! A finite bending patch against the size-independent periodic cylinder (paper §4.2,
//! Fig. 8), on the threefold chainmail at θ = 0: patches of 3.2, 4, 6 and 8 elements across
//! (radius 1.6 to 4 lattice vectors) all end in equilibrium and intersection-free by the exact
//! tests, and their uniaxial limits tighten with size. The default 3.2-element patch is stopped
//! by neighbours alone and bends further than the rimless cylinder; from 6 elements across the
//! patch wraps far enough that its rim meets elements across the tube (remote contact), so its
//! limit there measures its size as much as the material.

mod common;

use solver::sampling::{Probe, ProbeKind, ProbeSettings, Sign, Space};
use solver::scenarios::bend_patch::{bend_patch_system, run_bend_probe};
use solver::scenarios::periodic_cylinder::run_cylinder_probe;

#[test]
fn threefold_patches_tighten_with_size_and_wrap_onto_themselves_when_large() {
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
    let patches: Vec<(f64, usize)> = [3.2, 4.0, 6.0, 8.0]
        .iter()
        .map(|elements| {
            let sized = ProbeSettings { patch_radius_cells: 0.5 * elements, ..ProbeSettings::default() };
            let bend = sized.bend_probe(&material, &probe);
            let result = run_bend_probe(&material, &bend, sized.contact.clone(), &sized.bend_newton());
            assert!(result.residual < 1e-2, "{elements} across: residual {}", result.residual);
            let system = bend_patch_system(&material, bend.patch_radius, bend.surface, sized.contact.clone());
            assert!(system.intersecting_pairs(&result.dofs).is_empty(), "{elements} across: interpenetrating pairs");
            (result.kappa_p, result.remote_pairs)
        })
        .collect();
    assert!(patches.windows(2).all(|w| w[1].0 < w[0].0), "limits (κp, remote pairs) by size {patches:?}");
    let (default_limit, default_remote) = patches[0];
    assert_eq!(default_remote, 0, "the 3.2-element patch is stopped by neighbours: {patches:?}");
    assert!(default_limit > periodic.kappa, "{default_limit} vs the cylinder's {}", periodic.kappa);
    assert!(patches[2..].iter().all(|&(_, remote)| remote > 0), "6 and 8 across wrap onto themselves: {patches:?}");
}
