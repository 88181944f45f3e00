//! The limits report on synthetic materials with known answers.

use super::*;
use std::f64::consts::PI;

fn directions(n: usize) -> Vec<f64> {
    (0..n).map(|i| PI * i as f64 / n as f64).collect()
}

#[test]
fn cauchy_range_hand_cases() {
    assert_eq!(cauchy_range(0.0, 0.0), 0.0);
    assert!((cauchy_range(0.1, -0.1) - 0.2 / 0.9).abs() < 1e-15);
    assert!((cauchy_range(0.5, -0.5) - 2.0).abs() < 1e-15);
    // Eq. 6 from lengths: c = (l_s − l_c) / l_c with l = (1 + ε) L.
    let (length, stretch, compress) = (12.5, 0.18, -0.07);
    let (ls, lc) = ((1.0 + stretch) * length, (1.0 + compress) * length);
    assert!((cauchy_range(stretch, compress) - (ls - lc) / lc).abs() < 1e-15);
}

/// Like the paper's threefold chainmail: nearly isotropic in-plane limits with a
/// small 60°-periodic ripple, and saddle-shaped coupling in both bending senses.
fn threefold_material() -> (Vec<InPlaneLimit>, Vec<BendingLimit>) {
    let thetas = directions(36);
    let in_plane = thetas
        .iter()
        .rev() // Deliberately unsorted input.
        .map(|&theta| InPlaneLimit { theta, stretch: 0.3 + 0.01 * (6.0 * theta).cos(), compress: -0.2 })
        .collect();
    let bending = thetas
        .iter()
        .map(|&theta| BendingLimit {
            theta,
            positive_principal: 0.05,
            positive_orthogonal: -0.03,
            negative_principal: -0.05,
            negative_orthogonal: 0.03,
        })
        .collect();
    (in_plane, bending)
}

#[test]
fn threefold_material_report() {
    let (in_plane, bending) = threefold_material();
    let report = limits_report(&in_plane, &bending).unwrap();
    assert!(report.in_plane.windows(2).all(|w| w[0].theta < w[1].theta));
    assert!((report.in_plane[6].theta_degrees - 30.0).abs() < 1e-12);
    let summary = report.in_plane_summary.as_ref().unwrap();
    let (c_max, c_min) = (0.51 / 0.8, 0.49 / 0.8);
    assert!((summary.cauchy_range.max - c_max).abs() < 1e-14 && summary.cauchy_range.max_theta == 0.0);
    assert!((summary.cauchy_range.min - c_min).abs() < 1e-14);
    assert!((summary.cauchy_range.min_theta - PI / 6.0).abs() < 1e-14);
    assert!((summary.cauchy_range.mean - 0.5 / 0.8).abs() < 1e-14);
    assert!((summary.anisotropy.unwrap() - 51.0 / 49.0).abs() < 1e-12);
    let harmonic = summary.stretch_harmonic.unwrap();
    assert_eq!(harmonic.order, 3);
    assert!((harmonic.amplitude - 0.01).abs() < 1e-14, "{harmonic:?}");
    // The peak is at 0 modulo the 60° period.
    let period = PI / 3.0;
    let offset = harmonic.peak_theta.rem_euclid(period);
    assert!(offset.min(period - offset) < 1e-12, "{harmonic:?}");
    let bend = report.bending_summary.as_ref().unwrap();
    for coupling in [bend.positive_coupling.unwrap(), bend.negative_coupling.unwrap()] {
        assert_eq!(coupling.kind, CouplingKind::Saddle);
        assert!((coupling.mean_ratio + 0.6).abs() < 1e-14);
        assert_eq!(coupling.opposite_sign_fraction, 1.0);
    }
    assert!((bend.asymmetry.unwrap() - 1.0).abs() < 1e-14);
    assert_eq!(bend.positive_principal_harmonic, None);
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["bending_summary"]["positive_coupling"]["kind"], "saddle");
    assert_eq!(json["in_plane_summary"]["stretch_harmonic"]["order"], 3);
    assert_eq!(json["in_plane"].as_array().unwrap().len(), 36);
}

#[test]
fn sixfold_asymmetric_material_report() {
    // Like the scale mail: a 30°-periodic in-plane ripple; bending stops early for
    // positive curvature and late for negative, with cylindrical coupling.
    let thetas = directions(48);
    let in_plane: Vec<_> = thetas
        .iter()
        .map(|&theta| InPlaneLimit { theta, stretch: 0.1 + 0.02 * (12.0 * (theta - 0.1)).cos(), compress: -0.05 })
        .collect();
    let bending: Vec<_> = thetas
        .iter()
        .map(|&theta| BendingLimit {
            theta,
            positive_principal: 0.02,
            positive_orthogonal: 0.001,
            negative_principal: -0.08,
            negative_orthogonal: 0.0,
        })
        .collect();
    let report = limits_report(&in_plane, &bending).unwrap();
    let harmonic = report.in_plane_summary.unwrap().stretch_harmonic.unwrap();
    assert_eq!(harmonic.order, 6);
    assert!((harmonic.peak_theta - 0.1).abs() < 1e-12);
    let bend = report.bending_summary.unwrap();
    assert_eq!(bend.positive_coupling.unwrap().kind, CouplingKind::Cylindrical);
    assert_eq!(bend.negative_coupling.unwrap().kind, CouplingKind::Cylindrical);
    assert!((bend.asymmetry.unwrap() - 4.0).abs() < 1e-14);
}

#[test]
fn empty_data_gives_empty_summaries() {
    let report = limits_report(&[], &[]).unwrap();
    assert!(report.in_plane.is_empty() && report.in_plane_summary.is_none() && report.bending_summary.is_none());
}

#[test]
fn bad_rows_are_named() {
    let good = InPlaneLimit { theta: 0.0, stretch: 0.1, compress: -0.1 };
    let at_pi = InPlaneLimit { theta: PI, ..good };
    assert_eq!(
        limits_report(&[good, at_pi], &[]),
        Err(MetricsError::ThetaOutOfRange { kind: "in-plane", row: 1, theta: PI })
    );
    let nan = InPlaneLimit { stretch: f64::NAN, ..good };
    assert_eq!(limits_report(&[nan], &[]), Err(MetricsError::NotFinite { kind: "in-plane", row: 0, field: "stretch" }));
    let crushed = InPlaneLimit { compress: -1.0, ..good };
    let message = limits_report(&[crushed], &[]).unwrap_err().to_string();
    assert!(message.contains("in-plane row 0: compress -1"), "{message}");
    assert_eq!(
        limits_report(&[good, InPlaneLimit { theta: 0.5, ..good }, good], &[]),
        Err(MetricsError::RepeatedTheta { kind: "in-plane", first: 0, second: 2, theta: 0.0 })
    );
    let upside_down = BendingLimit {
        theta: 0.2,
        positive_principal: -0.01,
        positive_orthogonal: 0.0,
        negative_principal: -0.02,
        negative_orthogonal: 0.0,
    };
    let message = limits_report(&[], &[upside_down]).unwrap_err().to_string();
    assert!(message.starts_with("bending row 0: positive_principal -0.01 must be ≥ 0"), "{message}");
}
