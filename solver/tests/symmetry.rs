//! Symmetries of the built-in materials show up in their limits: n-fold in-plane
//! symmetry makes uniaxial limits periodic in θ with period 2π/n, and mirror symmetry
//! through the thickness makes bending limits symmetric under κ → −κ (the scale mail,
//! plates on one side, is not).

mod common;

use solver::sampling::{run_probe, Probe, ProbeKind, ProbeSettings, Sign, Space};
use std::f64::consts::PI;

fn uniaxial(space: Space, theta: f64, direction: Sign) -> Probe {
    Probe { space, direction_index: 0, theta, kind: ProbeKind::Uniaxial { direction } }
}

fn limit(material: &solver::material::Material, space: Space, theta: f64, direction: Sign) -> f64 {
    run_probe(material, &uniaxial(space, theta, direction), &ProbeSettings::default())
        .unwrap_or_else(|e| panic!("θ = {theta}: {e}"))
        .principal
}

fn assert_close(a: f64, b: f64, relative: f64, what: &str) {
    assert!((a - b).abs() <= relative * a.abs().max(b.abs()), "{what}: {a} vs {b}");
}

#[test]
fn threefold_chainmail_limits_repeat_every_sixty_degrees() {
    let material = common::example("threefold-chainmail.json");
    for direction in [Sign::Positive, Sign::Negative] {
        let base = limit(&material, Space::Stretch, 0.15, direction);
        let turned = limit(&material, Space::Stretch, 0.15 + PI / 3.0, direction);
        assert_close(base, turned, 0.02, &format!("{direction:?} at 0.15 and 0.15 + π/3"));
    }
}

#[test]
fn torus_knot_limits_repeat_every_ninety_degrees() {
    let material = common::example("torus-knot.json");
    for direction in [Sign::Positive, Sign::Negative] {
        let base = limit(&material, Space::Stretch, 0.3, direction);
        let turned = limit(&material, Space::Stretch, 0.3 + PI / 2.0, direction);
        assert_close(base, turned, 0.02, &format!("{direction:?} at 0.3 and 0.3 + π/2"));
    }
}

#[test]
fn a_material_symmetric_through_its_thickness_bends_alike_both_ways() {
    let material = common::example("torus-knot.json");
    let positive = limit(&material, Space::Bend, 0.0, Sign::Positive);
    let negative = limit(&material, Space::Bend, 0.0, Sign::Negative);
    assert!(positive > 0.0 && negative < 0.0);
    assert_close(positive, -negative, 0.02, "κ+ and −κ−");
}

#[test]
fn scale_mail_bends_differently_toward_its_plates() {
    let material = common::example("scale-mail.json");
    let positive = limit(&material, Space::Bend, 0.0, Sign::Positive);
    let negative = limit(&material, Space::Bend, 0.0, Sign::Negative);
    assert!(positive > 0.0 && negative < 0.0);
    let (small, large) = (positive.abs().min(negative.abs()), positive.abs().max(negative.abs()));
    assert!(large > 1.5 * small, "asymmetric bending expected: κ+ = {positive}, κ− = {negative}");
}
