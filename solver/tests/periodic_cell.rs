//! The periodic in-plane test on the square 4-in-1 example and on a square ring lattice with
//! an analytic stretch limit.

mod common;

use nalgebra::{DMatrix, DVector};
use solver::newton::{NewtonSettings, Objective};
use solver::sampling::{run_probe, Probe, ProbeKind, ProbeSettings, Sign, Space};
use solver::scenarios::objective::NoExtra;
use solver::scenarios::periodic_cell::{cell_system, run_cell_probe, CellProbe};
use solver::scenarios::{ScenarioObjective, Target};
use solver::system::ContactParams;

fn uniaxial(theta: f64, direction: Sign) -> Probe {
    Probe { space: Space::Stretch, direction_index: 0, theta, kind: ProbeKind::Uniaxial { direction } }
}

#[test]
fn stretch_and_compress_probes_end_valid_and_bracket_the_rest_state() {
    let material = common::example("square-4in1.json");
    let settings = ProbeSettings::default();
    let stretch = run_probe(&material, &uniaxial(0.0, Sign::Positive), &settings).unwrap();
    let compress = run_probe(&material, &uniaxial(0.0, Sign::Negative), &settings).unwrap();
    assert!(stretch.principal > 0.0 && compress.principal < 0.0, "{stretch:?} {compress:?}");
    assert!(stretch.min_distance > 0.0 && compress.min_distance > 0.0);
    // Green strain of a uniaxial stretch at θ = 0: Exx = ½((1 + ε)² − 1).
    let exx = 0.5 * ((1.0 + stretch.principal).powi(2) - 1.0);
    assert!((stretch.point.x - exx).abs() < 1e-12 && stretch.point.z.abs() < 1e-12);
}

#[test]
fn rotating_the_material_in_plane_rotates_its_limits() {
    let material = common::example("square-4in1.json");
    let alpha = 0.3;
    let rotated = material.rotated_in_plane(alpha);
    let settings = ProbeSettings::default();
    for (theta, direction) in [(0.0, Sign::Positive), (0.9, Sign::Negative)] {
        let original = run_probe(&material, &uniaxial(theta, direction), &settings).unwrap();
        let turned = run_probe(&rotated, &uniaxial(theta + alpha, direction), &settings).unwrap();
        assert!(
            (original.principal - turned.principal).abs() <= 2e-3 * original.principal.abs().max(0.01),
            "θ = {theta}: {} vs {}",
            original.principal,
            turned.principal
        );
    }
}

/// The ring lattice (`tests/fixtures/ring-lattice.json`) pulled along either lattice edge goes
/// taut at the stretch its description derives, +0.25, less the barrier's gap; its fourfold
/// symmetry gives equal limits along both edges, in stretch and in compression.
#[test]
fn a_ring_lattice_stretches_to_its_analytic_limit_along_both_edges() {
    let material = common::fixture("ring-lattice.json");
    let settings = ProbeSettings::default();
    let along_x = run_probe(&material, &uniaxial(0.0, Sign::Positive), &settings).unwrap();
    let along_y = run_probe(&material, &uniaxial(std::f64::consts::FRAC_PI_2, Sign::Positive), &settings).unwrap();
    for limit in [&along_x, &along_y] {
        // Half a cell is 4 mm: the barrier's few-µm gap costs about 1e-3 of strain.
        assert!(limit.principal <= 0.25 && limit.principal > 0.245, "{limit:?}");
    }
    assert!((along_x.principal - along_y.principal).abs() < 1e-6, "{} vs {}", along_x.principal, along_y.principal);
    // Compression ends in a jam the cell slides into, and nearby jams lie a few tenths of a
    // percent apart (−0.580, −0.582 and −0.591 along x and y, by rounding): equal within 1 %.
    let squeezed_x = run_probe(&material, &uniaxial(0.0, Sign::Negative), &settings).unwrap();
    let squeezed_y = run_probe(&material, &uniaxial(std::f64::consts::FRAC_PI_2, Sign::Negative), &settings).unwrap();
    assert!(
        (squeezed_x.principal - squeezed_y.principal).abs() <= 1e-2 * squeezed_x.principal.abs(),
        "{} vs {}",
        squeezed_x.principal,
        squeezed_y.principal
    );
}

/// Central differences of the cell energy (contact with periodic images, orthogonality,
/// targets) at a state with active contacts, Hessians unprojected.
#[test]
fn cell_energy_derivatives_match_finite_differences() {
    let material = common::example("square-4in1.json");
    let theta = 0.35;
    let probe = CellProbe {
        theta,
        principal: Target::Toward { value: 0.3, weight: 1.0 },
        orthogonal: Target::Free,
        hold_principal: false,
        orthogonal_fixed: false,
    };
    let solved = run_cell_probe(&material, &probe, ContactParams::default(), &NewtonSettings::default());
    let params = ContactParams { project_hessians: false, ..ContactParams::default() };
    let system = cell_system(&material, theta, params);
    assert!(system.min_gap(&solved.dofs, 1.0) < system.params.d_hat, "contacts must be active");
    let mut objective = ScenarioObjective {
        system: &system,
        targets: vec![(system.first_extra_dof(), probe.principal)],
        extra: &NoExtra,
        fixed: vec![false; system.dofs()],
        extra_scales: vec![7.0; 2],
    };
    // Move A off the rotations so that the orthogonality term is exercised too.
    let mut q = solved.dofs.clone();
    for b in 0..system.bodies.len() {
        q[12 * b + 4] += 1e-4 * (b + 1) as f64;
    }
    let (_, gradient, hessian): (f64, DVector<f64>, DMatrix<f64>) = objective.energy_gradient_hessian(&q);
    let step = 1e-8;
    for i in 0..system.dofs() {
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[i] += step;
        qm[i] -= step;
        let fd = (objective.energy(&qp) - objective.energy(&qm)) / (2.0 * step);
        assert!((fd - gradient[i]).abs() <= 1e-4 * gradient.amax().max(1.0), "gradient {i}: {fd} vs {}", gradient[i]);
        let column =
            (objective.energy_gradient_hessian(&qp).1 - objective.energy_gradient_hessian(&qm).1) / (2.0 * step);
        for j in 0..system.dofs() {
            assert!(
                (column[j] - hessian[(j, i)]).abs() <= 1e-4 * hessian.amax().max(1.0),
                "hessian {j},{i}: {} vs {}",
                column[j],
                hessian[(j, i)]
            );
        }
    }
}
