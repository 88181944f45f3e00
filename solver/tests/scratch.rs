mod common;
use solver::sampling::{run_probe, Probe, ProbeKind, ProbeSettings, Sign, Space};
#[test]
fn scratch() {
    let env = |k: &str, d: f64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
    let material = common::example(&std::env::var("MAT").unwrap_or("square-4in1.json".into()));
    let mut settings = ProbeSettings::default();
    settings.bend_reach = env("REACH", 3.0);
    settings.tie_stiffness = env("TIE", 10.0);
    settings.target_weight = env("W", 1.0);
    settings.patch_radius_cells = env("PR", 1.6);
    for sign in [Sign::Positive, Sign::Negative] {
        let p = Probe {
            space: Space::Bend,
            direction_index: 0,
            theta: env("THETA", 0.0),
            kind: ProbeKind::Uniaxial { direction: sign },
        };
        let r = run_probe(&material, &p, &settings);
        match r {
            Ok(v) => eprintln!(
                "{sign:?}: κp {:.4} κo {:.4} it {} gap {:.2e} t {:.2}",
                v.principal, v.orthogonal, v.newton_iterations, v.min_distance, v.seconds
            ),
            Err(e) => eprintln!("{sign:?}: {e}"),
        }
    }
}
