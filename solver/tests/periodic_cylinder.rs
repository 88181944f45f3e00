//! The periodic cylinder (uniaxial bending with periodic boundary conditions): every solve
//! converges, is intersection-free by the exact tests, and keeps its images on their turned
//! sources; its limits obey the material's symmetries: θ → θ + α when the material is turned
//! in-plane by α, θ → θ + π/3 for the threefold chainmail, and (κ, θ) → (−κ, −θ) for the
//! threefold chainmail, whose wavy ring `z = sin 6φ` mirrored through its thickness is the
//! ring mirrored about the x-axis, on a lattice symmetric about it.

mod common;

use solver::material::Material;
use solver::sampling::{ProbeSettings, Sign};
use solver::scenarios::periodic_cylinder::{cylinder_system, run_cylinder_probe, CylinderResult};

/// Limits of one direction agree this closely (relative) where a symmetry says they are equal.
const SYMMETRY_TOLERANCE: f64 = 0.02;

/// The periodic-cylinder probe at θ toward `sign`, after checking its end state.
fn cylinder(material: &Material, theta: f64, sign: Sign) -> CylinderResult {
    let settings = ProbeSettings::default();
    let probe = settings.cylinder_probe(material, theta, sign);
    let result = run_cylinder_probe(material, &probe, settings.contact.clone(), &settings.newton());
    let what = format!("{} θ = {theta} {sign:?}", material.name);
    assert!(result.stats.converged, "{what}: {} Newton iterations", result.stats.newton_iterations);
    let system = cylinder_system(material, theta, settings.contact.clone());
    assert!(system.intersecting_pairs(&result.dofs).is_empty(), "{what}: interpenetrating pairs");
    assert!(result.stats.min_distance > 0.0, "{what}: gap {}", result.stats.min_distance);
    let solver::scenarios::Target::Toward { value: far, .. } = probe.curvature else { unreachable!() };
    assert!(result.kappa.abs() < 0.9 * far.abs(), "{what}: reached the far target ({})", result.kappa);
    assert_eq!(result.kappa.signum(), sign.factor(), "{what}: bent the wrong way");
    // Images sit on their turned sources and the cell on the circle of curvature κ, to well
    // within the barrier's reach (5e-3 mm).
    assert!(result.image_mismatch < 1e-3, "{what}: image mismatch {} mm", result.image_mismatch);
    assert!(result.mean_height.abs() < 1e-3, "{what}: mean height {} mm", result.mean_height);
    result
}

fn assert_close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= SYMMETRY_TOLERANCE * a.abs().max(b.abs()), "{what}: {a} vs {b}");
}

#[test]
fn threefold_chainmail_cylinder_limits_mirror_through_the_thickness_and_repeat_every_sixty_degrees() {
    let material = common::example("threefold-chainmail.json");
    let theta = 0.2;
    let positive = cylinder(&material, theta, Sign::Positive).kappa;
    let negative = cylinder(&material, theta, Sign::Negative).kappa;
    let mirrored = cylinder(&material, std::f64::consts::PI - theta, Sign::Positive).kappa;
    assert_close(-negative, mirrored, "−κ− at θ = 0.2 and κ+ at −0.2");
    // Off the mirror axes the two sides differ: the ring's waves lean one way along θ.
    assert!((positive + negative).abs() > 10.0 * SYMMETRY_TOLERANCE * positive, "κ+ {positive}, κ− {negative}");
    let turned = cylinder(&material, theta + std::f64::consts::FRAC_PI_3, Sign::Positive).kappa;
    assert_close(positive, turned, "κ+ at θ = 0.2 and 0.2 + π/3");
}

#[test]
fn turning_the_material_in_plane_turns_its_cylinder_limits() {
    let material = common::example("torus-knot.json");
    let alpha = 0.35;
    let rotated = material.rotated_in_plane(alpha);
    for theta in [0.0, 0.6] {
        let base = cylinder(&material, theta, Sign::Positive).kappa;
        let turned = cylinder(&rotated, theta + alpha, Sign::Positive).kappa;
        assert_close(base, turned, &format!("θ = {theta} and the material turned by {alpha}"));
    }
}

#[test]
fn scale_mail_cylinder_bends_differently_toward_its_plates_and_away() {
    let material = common::example("scale-mail.json");
    let positive = cylinder(&material, 0.0, Sign::Positive).kappa;
    let negative = cylinder(&material, 0.0, Sign::Negative).kappa;
    let relative = (positive.abs() - negative.abs()).abs() / positive.abs().max(negative.abs());
    assert!(relative > 5.0 * SYMMETRY_TOLERANCE, "κ+ {positive}, κ− {negative}: {relative}");
}
