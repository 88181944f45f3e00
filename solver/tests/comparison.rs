//! The native-vs-macro comparison on a small patch: both scales reach an equilibrium of the same
//! setup, sag the same way, and the report's figures agree with its own samples.

use nalgebra::Vector3;
use solver::comparison::{compare, ComparisonSettings};
use solver::material::MaterialSpec;
use solver::sampling::ProbeSettings;
use solver::shell::fixtures::synthetic_limits;
use solver::shell::MaterialSource;

#[test]
fn a_small_point_loaded_disk_sags_at_both_scales() {
    let material =
        MaterialSpec::from_json(include_str!("../../examples/square-4in1.json")).unwrap().validate().unwrap();
    let probe = ProbeSettings::default();
    let settings = ComparisonSettings { min_elements: 21, load: 0.5, rings: 6 };
    let source = MaterialSource::Files { stretch: "synthetic".into(), bend: "synthetic".into() };
    let (report, shapes) =
        compare(&material, &synthetic_limits().unwrap(), source, probe.contact.clone(), &probe.newton(), settings)
            .unwrap();
    assert!(report.native.converged && report.shell.converged, "{report:?}");
    assert_eq!(report.native.intersecting_pairs, 0);
    assert!(report.native.center_deflection_mm > 0.5, "native sags: {}", report.native.center_deflection_mm);
    assert!(report.shell.center_deflection_mm > 0.5, "shell sags: {}", report.shell.center_deflection_mm);
    assert!(!report.deflections.is_empty());
    let distances: Vec<f64> =
        report.deflections.iter().map(|d| (Vector3::from(d.native_mm) - Vector3::from(d.shell_mm)).norm()).collect();
    let max = distances.iter().copied().fold(0.0, f64::max);
    assert!((max - report.max_distance_mm).abs() < 1e-12);
    assert!(report.rms_distance_mm <= report.max_distance_mm + 1e-12);
    assert!((report.speedup - report.native.seconds / report.shell.seconds).abs() < 1e-9 * report.speedup);
    // The shell mesh is in mm, centred on the patch like the native elements.
    assert_eq!(shapes.shell.vertices.len(), report.shell.nodes);
    let lowest = shapes.shell.vertices.iter().map(|v| v.z).fold(f64::INFINITY, f64::min);
    assert!((lowest + report.shell.center_deflection_mm).abs() < 0.2 * report.shell.center_deflection_mm);
}
