//! Symmetries of the built-in materials show up in their limits: n-fold in-plane
//! symmetry makes uniaxial limits periodic in θ with period 2π/n.
//! Bending symmetry under κ → −κ (and the scale mail's asymmetry) is tested in `bending.rs`.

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
