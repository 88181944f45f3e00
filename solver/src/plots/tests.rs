//! The SVG plots are well-formed and draw what they say.

use super::xml_check::well_formed;
use super::*;
use crate::boundary::{build_boundary, StrainSpace};
use crate::metrics::{limits_report, BendingLimit, InPlaneLimit};
use nalgebra::Vector3;
use std::f64::consts::PI;

fn series_paths(svg: &str) -> usize {
    svg.matches("<path class=\"series\"").count()
}

#[test]
fn polar_plot_is_well_formed_with_one_path_per_sign() {
    let thetas: Vec<f64> = (0..18).map(|i| PI * i as f64 / 18.0).collect();
    let series = vec![
        ("stretch".to_string(), thetas.iter().map(|&t| (t, 0.3 + 0.02 * (6.0 * t).cos())).collect()),
        ("compress".to_string(), thetas.iter().map(|&t| (t, -0.2)).collect()),
        ("orthogonal".to_string(), thetas.iter().map(|&t| (t, 0.1 * (2.0 * t).cos())).collect()),
    ];
    let svg = polar_plot_svg("Limits <uniaxial> & more", &series, "1");
    well_formed(&svg).unwrap();
    // One path for each single-sign series, two for the one that changes sign.
    assert_eq!(series_paths(&svg), 4);
    assert_eq!(svg.matches("stroke-dasharray=\"7 4\"").count(), 2 * 2); // paths and legend lines
    assert!(svg.contains("compress (negative: |value|, dashed)"));
    assert!(svg.contains("Limits &lt;uniaxial&gt; &amp; more"));
    for degrees in (0..360).step_by(30) {
        assert!(svg.contains(&format!(">{degrees}°</text>")), "{degrees}°");
    }
    // Rings every 0.1 up to the largest magnitude 0.32, rounded up to 0.4.
    for ring in ["0.1", "0.2", "0.3", "0.4"] {
        assert!(svg.contains(&format!(">{ring}</text>")), "ring {ring}");
    }
    assert!(svg.contains("radius: |value| in 1"));
}

#[test]
fn polar_curves_are_mirrored_to_the_full_turn() {
    // Value 1 at 0° and 90°: also drawn at 180° and 270°, on the outer ring (220 px).
    let svg = polar_plot_svg("t", &[("s".to_string(), vec![(0.0, 1.0), (0.5 * PI, 1.0)])], "1/mm");
    assert!(svg.contains("d=\"M 510.00 310.00 L 290.00 90.00 L 70.00 310.00 L 290.00 530.00 Z\""), "{svg}");
    // A sign change passes through the centre: two solid and two dashed lobes.
    let svg = polar_plot_svg("t", &[("s".to_string(), vec![(0.0, 1.0), (0.5 * PI, -1.0)])], "1/mm");
    well_formed(&svg).unwrap();
    assert!(svg.contains(
        "d=\"M 290.00 310.00 L 510.00 310.00 L 290.00 310.00 M 290.00 310.00 L 70.00 310.00 L 290.00 310.00\""
    ));
    assert!(svg.contains(
        "d=\"M 290.00 310.00 L 290.00 90.00 L 290.00 310.00 M 290.00 310.00 L 290.00 530.00 L 290.00 310.00\""
    ));
}

#[test]
fn empty_series_are_listed_without_a_path() {
    let svg = polar_plot_svg("t", &[("nothing".to_string(), vec![])], "1");
    well_formed(&svg).unwrap();
    assert_eq!(series_paths(&svg), 0);
    assert!(svg.contains("nothing (no data)"));
}

fn report() -> crate::metrics::LimitsReport {
    let thetas: Vec<f64> = (0..24).map(|i| PI * i as f64 / 24.0).collect();
    let in_plane: Vec<_> = thetas
        .iter()
        .map(|&theta| InPlaneLimit { theta, stretch: 0.3 + 0.01 * (6.0 * theta).cos(), compress: -0.2 })
        .collect();
    let bending: Vec<_> = thetas
        .iter()
        .map(|&theta| BendingLimit {
            theta,
            positive_principal: 0.05 + 0.01 * (4.0 * theta).cos(),
            positive_orthogonal: -0.03,
            negative_principal: -0.04,
            negative_orthogonal: 0.02 * (2.0 * theta).cos(),
        })
        .collect();
    limits_report(&in_plane, &bending).unwrap()
}

#[test]
fn limit_plots_have_the_agreed_files_and_series() {
    let files = limits_svgs(&report());
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["stretch_polar.svg", "bend_principal_polar.svg", "bend_orthogonal_polar.svg"]);
    for (name, svg) in &files {
        well_formed(svg).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    assert_eq!(series_paths(&files[0].1), 3);
    assert_eq!(series_paths(&files[1].1), 2);
    assert_eq!(series_paths(&files[2].1), 3);
    assert!(files[1].1.contains("radius: |value| in 1/mm"));
}

#[test]
fn projections_show_three_planes_of_triangles_and_points() {
    let points: Vec<Vector3<f64>> = (0..80)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / 80.0;
            let (r, phi) = ((1.0 - z * z).sqrt(), 2.399963 * i as f64);
            Vector3::new(0.05 * r * phi.cos(), 0.03 * r * phi.sin(), 0.01 * z)
        })
        .collect();
    let mesh = build_boundary(StrainSpace::Stretch, &points).unwrap();
    let svg = projections_svg(&mesh);
    well_formed(&svg).unwrap();
    assert_eq!(svg.matches("<path class=\"projection\"").count(), 3);
    assert_eq!(svg.matches(" Z").count(), 3 * mesh.triangles.len());
    assert_eq!(svg.matches("<circle").count(), 3 * points.len());
    for label in ["Exx (1)", "Eyy (1)", "Exy (1)", "Exx – Eyy", "Exx – Exy", "Eyy – Exy"] {
        assert!(svg.contains(label), "{label}");
    }
    assert!(svg.contains("156 triangles, 80 sample points"));
}
