//! Bending patches (paper §4.2): a material that is mirror-symmetric through its thickness at
//! θ = 0 has equal curvature limits both ways there; the scale mail, whose plates sit on one
//! side of its rings, does not; limits turn with the material and repeat with its lattice; a
//! probe that cannot reach its far target is bisected to a verified equilibrium; a dome the
//! torus target cannot represent is followed on the translation surface; a level is approached
//! before it is held, so the patch does not jam short of it. Every solve is checked
//! with the exact intersection test.
//!
//! Tolerance. Limits a symmetry makes equal are reached along mirrored Newton paths and must
//! agree within 2 %; an asymmetric material's must differ by more. The limit itself depends on
//! the path more than that: changing the target weight or the surface tie's stiffness tenfold
//! either way moves the threefold chainmail's limit at θ = 0 within 0.335–0.372 /mm (the
//! mean-stretch tie's stiffness within 0.1 %).

mod common;

use solver::material::Material;
use solver::sampling::{run_probe, Probe, ProbeKind, ProbeSettings, Sign, Space};
use solver::scenarios::bend_patch::{bend_patch_system, run_bend_probe, TargetSurface};

/// Relative tolerance on |κ+| vs |κ−| (see the module comment).
const SYMMETRY_TOLERANCE: f64 = 0.02;

/// The uniaxial bending probe at θ toward `direction`.
fn uniaxial(theta: f64, direction: Sign) -> Probe {
    Probe { space: Space::Bend, direction_index: 0, theta, kind: ProbeKind::Uniaxial { direction } }
}

/// The uniaxial curvature limit at θ = 0 toward `direction` (1/mm), after checking the
/// final state converged, did not just reach the far target, and is intersection-free by
/// the exact triangle/segment tests.
fn uniaxial_limit(material: &Material, direction: Sign) -> f64 {
    let settings = ProbeSettings::default();
    let probe = uniaxial(0.0, direction);
    let bend = settings.bend_probe(material, &probe);
    let result = run_bend_probe(material, &bend, settings.contact.clone(), &settings.newton());
    assert!(result.stats.converged, "{direction:?}: {} Newton iterations", result.stats.newton_iterations);
    let system = bend_patch_system(material, bend.patch_radius, bend.surface, settings.contact.clone());
    let intersecting = system.intersecting_pairs(&result.dofs);
    assert!(intersecting.is_empty(), "{direction:?}: interpenetrating pairs {intersecting:?}");
    assert!(result.stats.min_distance > 0.0, "{direction:?}: gap {}", result.stats.min_distance);
    let far = settings.bend_reach / material.lattice[0].norm().min(material.lattice[1].norm());
    assert!(result.kappa_p.abs() < 0.99 * far, "{direction:?}: reached the far target {}", result.kappa_p);
    assert_eq!(result.kappa_p.signum(), direction.factor(), "{direction:?}: bent the wrong way");
    // A measured equilibrium: no body or curvature is left with more than 1 % of the load.
    assert!(result.residual < 1e-2, "{direction:?}: equilibrium residual {}", result.residual);
    // The patch follows the surface without global in-plane strain.
    let (lp, lo) = result.mean_stretch;
    assert!((lp - 1.0).abs() < 1e-3 && (lo - 1.0).abs() < 1e-3, "{direction:?}: mean stretch {lp} {lo}");
    result.kappa_p
}

fn asymmetry(material: &Material) -> (f64, f64, f64) {
    let (positive, negative) = (uniaxial_limit(material, Sign::Positive), uniaxial_limit(material, Sign::Negative));
    let (a, b) = (positive.abs(), negative.abs());
    (positive, negative, (a - b).abs() / a.max(b))
}

/// A bending probe is accepted only in equilibrium: with no Newton iteration every solve ends
/// where it starts (the patch wrapped toward its target, pulled by it), neither the far target
/// nor any bisected one is reached, and the probe is failed with its residual named; run to
/// the end it is accepted.
#[test]
fn bending_probes_out_of_equilibrium_are_failed_with_their_residual() {
    let material = common::example("threefold-chainmail.json");
    let probe = uniaxial(0.0, Sign::Positive);
    let cut_short = ProbeSettings { bend_newton_max_iterations: 0, ..ProbeSettings::default() };
    let error = run_probe(&material, &probe, &cut_short).unwrap_err();
    assert!(error.contains("out of equilibrium") && error.contains("residual"), "{error}");
    let value = run_probe(&material, &probe, &ProbeSettings::default()).unwrap();
    assert!(value.converged && value.bracket.is_none() && value.principal > 0.25, "{value:?}");
}

/// A probe whose Newton budget is too short for its far target is bisected: its point is a
/// verified equilibrium at or below the limit the full probe finds, at a bisected target.
#[test]
fn a_probe_that_cannot_reach_its_far_target_is_bisected_to_a_verified_equilibrium_below_the_limit() {
    let material = common::example("threefold-chainmail.json");
    let probe = uniaxial(0.0, Sign::Positive);
    let full = run_probe(&material, &probe, &ProbeSettings::default()).unwrap();
    assert!(full.bracket.is_none(), "the full probe reaches its limit directly");
    let short = ProbeSettings { bend_newton_max_iterations: 60, ..ProbeSettings::default() };
    let value = run_probe(&material, &probe, &short).unwrap();
    let [verified, not_reached] = value.bracket.expect("a bracket from bisection");
    assert!(value.converged && (value.principal - verified).abs() < 1e-2 * verified, "{value:?}");
    assert!(0.0 < verified && verified < not_reached && verified < full.principal * 1.01, "{value:?} vs {full:?}");
    // Bisected between the start (0) and at most the far target.
    let far = short.bend_reach / material.lattice[0].norm().min(material.lattice[1].norm());
    assert!(not_reached <= far, "{not_reached} beyond the far target {far}");
}

#[test]
fn threefold_chainmail_bends_equally_toward_both_sides() {
    let (positive, negative, relative) = asymmetry(&common::example("threefold-chainmail.json"));
    assert!(relative < SYMMETRY_TOLERANCE, "κ+ {positive}, κ− {negative}: {relative}");
}

#[test]
fn scale_mail_bends_differently_toward_its_plates_and_away() {
    let (positive, negative, relative) = asymmetry(&common::example("scale-mail.json"));
    assert!(relative > SYMMETRY_TOLERANCE, "κ+ {positive}, κ− {negative}: {relative}");
}

/// The patch's limits follow the material: turned in-plane by α, its limit at θ + α is the
/// limit at θ, and the threefold chainmail's repeat every 60°.
#[test]
fn threefold_patch_limits_turn_with_the_material_and_repeat_every_sixty_degrees() {
    let material = common::example("threefold-chainmail.json");
    let limit = |material: &Material, theta: f64| {
        let probe = uniaxial(theta, Sign::Positive);
        let value =
            run_probe(material, &probe, &ProbeSettings::default()).unwrap_or_else(|e| panic!("θ = {theta}: {e}"));
        assert!(value.bracket.is_none(), "θ = {theta}: bisected {value:?}");
        value.principal
    };
    let close =
        |a: f64, b: f64, what: &str| assert!((a - b).abs() <= SYMMETRY_TOLERANCE * a.max(b), "{what}: {a} vs {b}");
    let (theta, alpha) = (0.2, 0.35);
    let base = limit(&material, theta);
    close(base, limit(&material, theta + std::f64::consts::FRAC_PI_3), "θ = 0.2 and 0.2 + π/3");
    close(base, limit(&material.rotated_in_plane(alpha), theta + alpha), "the material turned by 0.35");
}

/// A dome the torus target cannot represent: the European 4-in-1 at θ = 33.75° with κp held at
/// 0.49/mm and κo pulled the same way wraps the patch's rim onto the torus's sweep axis, where
/// that probe is abandoned. The translation surface has no singular point: the same probe ends in
/// equilibrium, intersection-free, with the dome more curved along do than along dp.
#[test]
fn a_dome_past_the_torus_sweep_axis_ends_in_equilibrium_on_the_translation_surface() {
    let material = common::example("european-4in1.json");
    let settings = ProbeSettings { bend_surface: TargetSurface::Translation, ..ProbeSettings::default() };
    let kind = ProbeKind::Level { level_index: 0, level: 0.49, direction: Sign::Positive };
    let probe = Probe { space: Space::Bend, direction_index: 0, theta: 33.75_f64.to_radians(), kind };
    let value = run_probe(&material, &probe, &settings).unwrap_or_else(|e| panic!("{e}"));
    assert!(value.converged && value.bracket.is_none(), "{value:?}");
    assert!(value.min_distance > 0.0, "gap {}", value.min_distance);
    assert!((value.principal - 0.49).abs() < 1e-3, "κp held at {}", value.principal);
    assert!(value.orthogonal > value.principal, "κo {} against κp {}", value.orthogonal, value.principal);
}

/// A level probe first pulls κp toward its level with the far target's gentle weight and only
/// then holds it stiffly. Held stiffly from the flat patch, the European 4-in-1's highest level
/// at 120° (κp 0.405/mm, below the 0.68–0.81 its uniaxial probes reach) jams at κp ≈ 0.32 and
/// runs out of Newton iterations, and so does every halving of its bisection; approached
/// gently, its elements slide there and the probe ends in equilibrium at its held level.
#[test]
fn a_level_is_approached_before_it_is_held_so_the_patch_does_not_jam_short_of_it() {
    let material = common::example("european-4in1.json");
    let level = 0.4054;
    let kind = ProbeKind::Level { level_index: 2, level, direction: Sign::Positive };
    let probe = Probe { space: Space::Bend, direction_index: 0, theta: 120_f64.to_radians(), kind };
    let value = run_probe(&material, &probe, &ProbeSettings::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!(value.converged && value.bracket.is_none(), "{value:?}");
    assert!(value.min_distance > 0.0, "gap {}", value.min_distance);
    assert!((value.principal - level).abs() < 1e-3, "κp held at {}", value.principal);
    assert!(value.newton_iterations < 2000, "{} Newton iterations", value.newton_iterations);
}

/// The paper's formulation: the element centres' heights are the paraboloid's over their
/// in-plane positions, so a probe ends with every centre exactly on its target, in
/// equilibrium and intersection-free, and (with no tie) the patch may shrink in-plane.
#[test]
fn on_the_paraboloid_graph_every_centre_ends_on_the_target() {
    use solver::bodies::affine::DOFS_PER_BODY;
    let material = common::example("threefold-chainmail.json");
    let settings = ProbeSettings { bend_surface: TargetSurface::Graph, ..ProbeSettings::default() };
    let bend = settings.bend_probe(&material, &uniaxial(0.3, Sign::Positive));
    let result = run_bend_probe(&material, &bend, settings.contact.clone(), &settings.newton());
    assert!(result.stats.converged, "{} Newton iterations", result.stats.newton_iterations);
    assert!(result.residual < 1e-2, "equilibrium residual {}", result.residual);
    let system = bend_patch_system(&material, bend.patch_radius, bend.surface, settings.contact.clone());
    assert!(system.intersecting_pairs(&result.dofs).is_empty());
    assert!(result.kappa_p > 0.1, "κp {}", result.kappa_p);
    let (dp, dor) = (
        nalgebra::Vector2::new(bend.theta.cos(), bend.theta.sin()),
        nalgebra::Vector2::new(-bend.theta.sin(), bend.theta.cos()),
    );
    let apex = material.instances[0].position.xy();
    for (b, body) in system.bodies.iter().enumerate() {
        let centre = result.dofs.fixed_rows::<3>(DOFS_PER_BODY * b);
        let offset = centre.xy() - apex;
        let (u, v) = (dp.dot(&offset), dor.dot(&offset));
        let on_graph = body.rest_center.z + 0.5 * (result.kappa_p * u * u + result.kappa_o * v * v);
        assert!((centre.z - on_graph).abs() < 1e-12, "body {b}: height {} against {on_graph}", centre.z);
    }
}

/// The ring lattice's patch (`tests/fixtures/ring-lattice.json`) bent at 90° converges 19
/// iterations after its wrapped start at a saddle of its energy (`docs/findings.md`, "A
/// lattice outside the examples"); escaping saddles (the default), it goes on to a minimum well
/// beyond, in equilibrium and intersection-free. The threefold chainmail's stop at 0° is a
/// minimum and stays where it is.
#[test]
fn a_patch_stopped_at_a_saddle_goes_on_when_saddles_are_escaped() {
    let plain = ProbeSettings { escape_saddles: false, ..ProbeSettings::default() };
    let escaping = ProbeSettings::default();
    let solve = |material: &Material, settings: &ProbeSettings, theta: f64| {
        let bend = settings.bend_probe(material, &uniaxial(theta, Sign::Positive));
        let result = run_bend_probe(material, &bend, settings.contact.clone(), &settings.bend_newton());
        assert!(result.stats.converged && result.stats.intersecting_pairs == 0, "{:?}", result.stats.seconds);
        assert!(result.residual <= solver::sampling::BEND_RESIDUAL_LIMIT, "residual {}", result.residual);
        result
    };
    let lattice = common::fixture("ring-lattice.json");
    let stopped = solve(&lattice, &plain, std::f64::consts::FRAC_PI_2);
    let escaped = solve(&lattice, &escaping, std::f64::consts::FRAC_PI_2);
    assert!(stopped.kappa_p < 0.25 && stopped.saddle_escapes == 0, "the saddle at κp {}", stopped.kappa_p);
    assert!(escaped.saddle_escapes >= 1 && escaped.kappa_p > 0.3, "escaped to κp {}", escaped.kappa_p);
    assert_eq!(escaped.stats.stages.len(), 1 + escaped.saddle_escapes);
    let threefold = common::example("threefold-chainmail.json");
    let (minimum, kept) = (solve(&threefold, &plain, 0.0), solve(&threefold, &escaping, 0.0));
    assert_eq!((kept.saddle_escapes, kept.stats.stages.len(), kept.kappa_p), (0, 1, minimum.kappa_p));
}
