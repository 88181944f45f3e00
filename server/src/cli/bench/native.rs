//! `dim bench native`: timings of the native-scale solver.
//!
//! Figures: contact energy + gradient + Hessian per active pair, one uniaxial stretch probe, one
//! uniaxial bending probe and one periodic-cylinder probe of the material (square 4-in-1 by
//! default; medians of repeats), the
//! contact evaluation of the bent patch with the candidate list reused and gathered afresh and of
//! its energy alone (as line searches evaluate it), and a finite patch of about 61 elements under
//! a 0.5 N point load to equilibrium.

use crate::cli::input_files::load_material;
use nalgebra::{DMatrix, DVector, Vector3};
use solver::sampling::{Probe, ProbeKind, ProbeSettings, Sign, Space};
use solver::scenarios::bend_patch::{bend_patch_system, run_bend_probe};
use solver::scenarios::periodic_cell::{cell_system, run_cell_probe, CellProbe};
use solver::scenarios::periodic_cylinder::run_cylinder_probe;
use solver::scenarios::point_loaded_disk::PointLoadedDisk;
use solver::scenarios::Target;
use std::path::Path;
use std::time::Instant;

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// "median … s over N runs (min …, max …)" with `digits` decimals.
fn spread(seconds: &[f64], digits: usize) -> String {
    let (min, max) = seconds.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &s| (lo.min(s), hi.max(s)));
    format!(
        "median {:.digits$} s over {} runs (min {min:.digits$}, max {max:.digits$})",
        median(seconds.to_vec()),
        seconds.len()
    )
}

/// Runs the native benchmarks on `material_path` (the square 4-in-1 by default).
pub fn run(material_path: &Path, repeats: usize) -> Result<(), String> {
    let material = load_material(material_path)?;
    let settings = ProbeSettings::default();
    let stretch = CellProbe {
        theta: 0.0,
        principal: settings.far_stretch_target(Sign::Positive),
        orthogonal: Target::Free,
        hold_principal: false,
        orthogonal_fixed: false,
    };

    // 1. Contact evaluation at a state with contacts: the end of a stretch probe.
    let probed = run_cell_probe(&material, &stretch, settings.contact.clone(), &settings.newton());
    let system = cell_system(&material, 0.0, settings.contact.clone());
    let active = system.active_pairs(&probed.dofs);
    let n = system.dofs();
    let evaluations = 200;
    let mut samples = Vec::new();
    for _ in 0..repeats.max(3) {
        let start = Instant::now();
        for _ in 0..evaluations {
            let mut g = DVector::zeros(n);
            let mut h = DMatrix::zeros(n, n);
            std::hint::black_box(system.contact(&probed.dofs, Some((&mut g, &mut h))));
        }
        samples.push(start.elapsed().as_secs_f64() / evaluations as f64);
    }
    let per_evaluation = median(samples);
    println!(
        "contact E+∇E+∇²E: {:.1} µs per evaluation with {} active pairs ({} dofs): {:.2} µs per active pair (broad phase and assembly included)",
        per_evaluation * 1e6,
        active,
        n,
        per_evaluation * 1e6 / active.max(1) as f64
    );

    // 2. One uniaxial stretch probe.
    let mut seconds = Vec::new();
    let mut iterations = 0;
    let mut strain = 0.0;
    for _ in 0..repeats {
        let r = run_cell_probe(&material, &stretch, settings.contact.clone(), &settings.newton());
        seconds.push(r.stats.seconds);
        iterations = r.stats.newton_iterations;
        strain = r.lambda_p - 1.0;
    }
    println!(
        "uniaxial stretch probe θ = 0 of {}: {}, {} Newton iterations, limit strain {:+.5}",
        material.name,
        spread(&seconds, 3),
        iterations,
        strain
    );

    // 3. One uniaxial bending probe, and the contact evaluation of its end state.
    let probe = Probe {
        space: Space::Bend,
        direction_index: 0,
        theta: 0.0,
        kind: ProbeKind::Uniaxial { direction: Sign::Positive },
    };
    let bend = settings.bend_probe(&material, &probe);
    let mut seconds = Vec::new();
    let mut per_iteration = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let r = run_bend_probe(&material, &bend, settings.contact.clone(), &settings.bend_newton());
        seconds.push(r.stats.seconds);
        per_iteration.push(r.stats.seconds / r.stats.newton_iterations.max(1) as f64);
        last = Some(r);
    }
    let bent = last.ok_or("bench native needs at least one repeat")?;
    println!(
        "uniaxial bending probe θ = 0 of {}: {}, {} Newton iterations (last run), median {:.1} ms per iteration, limit κp {:.4}/mm",
        material.name,
        spread(&seconds, 2),
        bent.stats.newton_iterations,
        median(per_iteration) * 1e3,
        bent.kappa_p
    );
    let cylinder = settings.cylinder_probe(&material, 0.0, Sign::Positive);
    let mut seconds = Vec::new();
    let mut last_cylinder = None;
    for _ in 0..repeats {
        let r = run_cylinder_probe(&material, &cylinder, settings.contact.clone(), &settings.newton());
        seconds.push(r.stats.seconds);
        last_cylinder = Some(r);
    }
    let cylinder = last_cylinder.ok_or("bench native needs at least one repeat")?;
    println!(
        "periodic-cylinder bending probe θ = 0 of {}: {}, {} Newton iterations (last run), limit κ {:.4}/mm",
        material.name,
        spread(&seconds, 2),
        cylinder.stats.newton_iterations,
        cylinder.kappa
    );
    let system = bend_patch_system(&material, bend.patch_radius, bend.surface, settings.contact.clone());
    let with_derivatives = |system: &solver::system::ContactSystem| {
        let n = system.dofs();
        let (mut g, mut h) = (DVector::zeros(n), DMatrix::zeros(n, n));
        std::hint::black_box(system.contact(&bent.dofs, Some((&mut g, &mut h))));
    };
    let time_per_evaluation = |evaluate: &dyn Fn()| {
        let samples = (0..repeats.max(3)).map(|_| {
            let start = Instant::now();
            for _ in 0..20 {
                evaluate();
            }
            start.elapsed().as_secs_f64() / 20.0
        });
        median(samples.collect())
    };
    // A clone starts with no candidate list, so it gathers one from the trees.
    let fresh = time_per_evaluation(&|| with_derivatives(&system.clone()));
    let reused = time_per_evaluation(&|| with_derivatives(&system));
    let energy_alone = time_per_evaluation(&|| {
        std::hint::black_box(system.contact(&bent.dofs, None));
    });
    println!(
        "bent patch contact E+∇E+∇²E ({} bodies, {} active pairs): {:.2} ms gathering candidates afresh, {:.2} ms reusing the list ({:.1}×); E alone (line search) {:.2} ms ({:.1}× less than with derivatives)",
        system.bodies.len(),
        system.active_pairs(&bent.dofs),
        fresh * 1e3,
        reused * 1e3,
        fresh / reused,
        energy_alone * 1e3,
        reused / energy_alone
    );

    // The damped Newton system of that patch (its contact Hessian, damped by 1 N/mm): faer's
    // factorization, which Newton uses, against nalgebra's in the same process.
    let n = system.dofs();
    let (mut gradient, mut hessian) = (DVector::zeros(n), DMatrix::zeros(n, n));
    system.contact(&bent.dofs, Some((&mut gradient, &mut hessian)));
    let unit_metric = DVector::from_element(n, 1.0);
    let faer_solve = time_per_evaluation(&|| {
        std::hint::black_box(solver::newton::solve_damped(&hessian, &gradient, &unit_metric, 1.0));
    });
    let damped = &hessian + DMatrix::identity(n, n);
    let nalgebra_solve = time_per_evaluation(&|| {
        std::hint::black_box(damped.clone().cholesky().map(|factor| factor.solve(&gradient)));
    });
    println!(
        "damped Newton solve of the bent patch ({n} dofs): {:.2} ms (faer, blocked), {:.2} ms with nalgebra's Cholesky ({:.1}×)",
        faer_solve * 1e3,
        nalgebra_solve * 1e3,
        nalgebra_solve / faer_solve
    );

    // 4. A disk patch of about 61 elements, rim clamped, 0.5 N at the centre element.
    let disk = PointLoadedDisk::new(&material, 61, Vector3::new(0.0, 0.0, -0.5));
    let (count, clamped, loaded) = (disk.bodies.len(), disk.loads.clamped.clone(), disk.loaded);
    let rest = disk.bodies[loaded].rest_center;
    let result = disk.solve(settings.contact.clone(), &settings.newton());
    println!(
        "finite patch: {} elements ({} clamped), 0.5 N point load: {:.2} s, {} Newton iterations, {} (residual {:.1e}: largest net force or torque on a free body over its weight and load), loaded element moved {:.3} mm, {} interpenetrating pairs",
        count,
        clamped.len(),
        result.stats.seconds,
        result.stats.newton_iterations,
        if result.stats.converged { "converged" } else { "NOT converged" },
        result.residual,
        (result.centers[loaded] - rest).norm(),
        result.stats.intersecting_pairs
    );
    Ok(())
}
