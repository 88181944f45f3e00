//! `dim probe --space bend` as a user runs it: one uniaxial bending probe of the threefold
//! chainmail, its limit reported as JSON, its bent patch written as OBJ, and flags that do not
//! apply to bending refused by name.

use std::process::{Command, Output};

fn dim_probe(args: &[&str]) -> Output {
    let material = format!("{}/../examples/threefold-chainmail.json", env!("CARGO_MANIFEST_DIR"));
    Command::new(env!("CARGO_BIN_EXE_dim")).arg("probe").arg(&material).args(args).output().expect("run dim probe")
}

#[test]
fn a_bending_probe_reports_a_balanced_intersection_free_limit_and_writes_its_patch() {
    let obj = std::env::temp_dir().join(format!("dim-cli-probe-{}.obj", std::process::id()));
    let output = dim_probe(&[
        "--space",
        "bend",
        "--direction",
        "positive",
        "--theta",
        "60",
        "--json",
        "--out",
        obj.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).expect("one JSON object");
    let kappa = report["principal_curvature"].as_f64().unwrap();
    // Bent toward positive curvature, stopped by contact short of the far target 3/5.5 mm.
    assert!(kappa > 0.1 && kappa < 0.99 * 3.0 / 5.5, "{report}");
    assert!(report["residual"].as_f64().unwrap() <= 1e-2, "{report}");
    assert_eq!(report["intersecting_pairs"], 0, "{report}");
    assert_eq!(report["converged"], true, "{report}");
    // At θ = 60° the curvature tensor's principal axis is 60° from x: κxx = κp cos² + κo sin².
    let (kp, ko) = (kappa, report["orthogonal_curvature"].as_f64().unwrap());
    let kxx = report["curvature"][0].as_f64().unwrap();
    assert!((kxx - (0.25 * kp + 0.75 * ko)).abs() < 1e-9, "{report}");
    let written = std::fs::read_to_string(&obj).expect("the bent patch");
    let vertices = written.lines().filter(|l| l.starts_with("v ")).count();
    assert!(vertices > 7 * 100, "{vertices} vertices for 7 rings");
    let _ = std::fs::remove_file(&obj);
}

#[test]
fn a_fixed_orthogonal_stretch_is_refused_for_bending() {
    let output = dim_probe(&["--space", "bend", "--direction", "negative", "--orthogonal", "fixed"]);
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("--orthogonal fixed") && stderr.contains("in-plane"), "{stderr}");
}
