//! From probe results to a material's characterization: strain-space boundary meshes,
//! directional limits and their pictures (paper §3.3, §4.1). Plain data in, file
//! contents out; writing them is the caller's business.

use crate::boundary::{build_boundary, BoundaryMesh, StrainSpace};
use crate::metrics::{limits_report, BendingLimit, InPlaneLimit, LimitsReport};
use crate::sampling::{Probe, ProbeKind, ProbeValue, Sampling, Sign, Space};
use nalgebra::Vector3;

/// A space's boundary needs at least this fraction of its probes to have succeeded.
pub const MIN_SUCCESS_FRACTION: f64 = 0.75;

/// Everything a characterization produces.
#[derive(Clone, Debug)]
pub struct Characterization {
    /// Boundary mesh of the in-plane (stretch) probes; `None` when the plan has no stretch space.
    pub stretch: Option<BoundaryMesh>,
    /// Boundary mesh of the bending probes; `None` when the plan has no bend space.
    pub bend: Option<BoundaryMesh>,
    /// Directional limits of both spaces.
    pub limits: LimitsReport,
    /// Probes that failed, with their reasons (their points are not used).
    pub failed: Vec<(String, String)>,
    /// Probes that reached their far target: those points bound the sampled region only.
    pub unbounded: Vec<String>,
    /// Probes whose far target could not be reached in equilibrium and whose point was
    /// bisected ([`ProbeValue::bracket`]).
    pub bisected: Vec<BisectedProbe>,
    /// Bending probes whose patch ended folded or wrapped onto itself
    /// ([`ProbeValue::remote_contact`]).
    pub remote_contact: Vec<String>,
    /// Bending probes whose patch left a saddle of its energy on the way to its point
    /// ([`ProbeValue::saddle_escapes`]).
    pub left_saddles: Vec<String>,
    /// The periodic cylinder's uniaxial bending limits per direction (both signs succeeded).
    pub periodic: Vec<PeriodicLimit>,
}

/// The size-independent uniaxial bending limits of one direction, from the periodic
/// cylinder (1/mm).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PeriodicLimit {
    /// Bending direction in degrees from the material's x axis.
    pub theta_degrees: f64,
    /// Limit curvature in positive bending (1/mm).
    pub positive: f64,
    /// Limit curvature in negative bending (1/mm).
    pub negative: f64,
}

/// A probe whose boundary point came from bisecting its target.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BisectedProbe {
    /// Name of the probe.
    pub probe: String,
    /// The extremized curvature of the point, a verified equilibrium (1/mm): the boundary
    /// lies at or beyond it.
    pub verified: f64,
    /// The nearest target the solver did not reach in equilibrium (1/mm).
    pub not_reached: f64,
}

/// One output file.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputFile {
    /// File name, without directory.
    pub name: String,
    /// MIME type of the contents.
    pub content_type: &'static str,
    /// File contents.
    pub body: String,
}

fn space_of(space: Space) -> StrainSpace {
    match space {
        Space::Stretch => StrainSpace::Stretch,
        Space::Bend => StrainSpace::Bend,
    }
}

/// Builds the characterization from every probe's outcome. Fails when a sampled space has
/// too few successful probes or its points give no valid boundary.
pub fn characterize(
    sampling: &Sampling,
    outcomes: &[(Probe, Result<ProbeValue, String>)],
) -> Result<Characterization, String> {
    let failed: Vec<(String, String)> =
        outcomes.iter().filter_map(|(p, r)| r.as_ref().err().map(|e| (p.key(), e.clone()))).collect();
    let mut meshes = [None, None];
    for &space in &sampling.spaces {
        // Periodic-cylinder probes are a reference beside the boundary, not points of it.
        let of_space: Vec<&(Probe, Result<ProbeValue, String>)> = outcomes
            .iter()
            .filter(|(p, _)| p.space == space && !matches!(p.kind, ProbeKind::Periodic { .. }))
            .collect();
        let points: Vec<Vector3<f64>> = of_space.iter().filter_map(|(_, r)| r.as_ref().ok().map(|v| v.point)).collect();
        let fraction = points.len() as f64 / of_space.len().max(1) as f64;
        let name = space_of(space).name();
        if fraction < MIN_SUCCESS_FRACTION {
            return Err(format!(
                "only {} of {} {name} probes succeeded (at least {:.0} % are needed); first failure: {}",
                points.len(),
                of_space.len(),
                100.0 * MIN_SUCCESS_FRACTION,
                failed.first().map_or("none".to_string(), |(k, e)| format!("{k}: {e}"))
            ));
        }
        let mesh = build_boundary(space_of(space), &points).map_err(|e| format!("{name} boundary: {e}"))?;
        meshes[space as usize] = Some(mesh);
    }
    let limits = limits_report(&in_plane_limits(sampling, outcomes), &bending_limits(sampling, outcomes))
        .map_err(|e| format!("limits: {e}"))?;
    let [stretch, bend] = meshes;
    let unbounded = probes_where(outcomes, |v| v.reached_target);
    let bisected = outcomes
        .iter()
        .filter_map(|(p, r)| {
            let [verified, not_reached] = r.as_ref().ok()?.bracket?;
            Some(BisectedProbe { probe: p.key(), verified, not_reached })
        })
        .collect();
    let remote_contact = probes_where(outcomes, |v| v.remote_contact);
    let left_saddles = probes_where(outcomes, |v| v.saddle_escapes > 0);
    let periodic = periodic_limits(sampling, outcomes);
    Ok(Characterization { stretch, bend, limits, failed, unbounded, bisected, remote_contact, left_saddles, periodic })
}

/// The names of the probes that succeeded with a value for which `holds` is true.
fn probes_where(outcomes: &[(Probe, Result<ProbeValue, String>)], holds: impl Fn(&ProbeValue) -> bool) -> Vec<String> {
    outcomes.iter().filter(|(_, r)| r.as_ref().is_ok_and(&holds)).map(|(p, _)| p.key()).collect()
}

/// The value of the stage-0 probe `kind` of `space`, direction `i`: (principal, orthogonal).
fn stage_zero_value(
    outcomes: &[(Probe, Result<ProbeValue, String>)],
    space: Space,
    i: usize,
    kind: ProbeKind,
) -> Option<(f64, f64)> {
    outcomes.iter().find_map(|(p, r)| {
        let matches = p.space == space && p.direction_index == i && p.kind == kind;
        matches.then(|| r.as_ref().ok().map(|v| (v.principal, v.orthogonal))).flatten()
    })
}

/// The uniaxial value of `space`, direction `i`, toward `sign`: (principal, orthogonal).
fn uniaxial(
    outcomes: &[(Probe, Result<ProbeValue, String>)],
    space: Space,
    i: usize,
    sign: Sign,
) -> Option<(f64, f64)> {
    stage_zero_value(outcomes, space, i, ProbeKind::Uniaxial { direction: sign })
}

/// The periodic cylinder's limits of every direction whose two probes succeeded.
fn periodic_limits(sampling: &Sampling, outcomes: &[(Probe, Result<ProbeValue, String>)]) -> Vec<PeriodicLimit> {
    let limit = |i: usize, sign: Sign| {
        stage_zero_value(outcomes, Space::Bend, i, ProbeKind::Periodic { direction: sign })
            .map(|(principal, _)| principal)
    };
    (0..sampling.directions)
        .filter_map(|i| {
            let (positive, negative) = (limit(i, Sign::Positive)?, limit(i, Sign::Negative)?);
            Some(PeriodicLimit { theta_degrees: sampling.theta(i).to_degrees(), positive, negative })
        })
        .collect()
}

fn in_plane_limits(sampling: &Sampling, outcomes: &[(Probe, Result<ProbeValue, String>)]) -> Vec<InPlaneLimit> {
    (0..sampling.directions)
        .filter_map(|i| {
            let (stretch, _) = uniaxial(outcomes, Space::Stretch, i, Sign::Positive)?;
            let (compress, _) = uniaxial(outcomes, Space::Stretch, i, Sign::Negative)?;
            Some(InPlaneLimit { theta: sampling.theta(i), stretch, compress })
        })
        .collect()
}

fn bending_limits(sampling: &Sampling, outcomes: &[(Probe, Result<ProbeValue, String>)]) -> Vec<BendingLimit> {
    (0..sampling.directions)
        .filter_map(|i| {
            let (positive_principal, positive_orthogonal) = uniaxial(outcomes, Space::Bend, i, Sign::Positive)?;
            let (negative_principal, negative_orthogonal) = uniaxial(outcomes, Space::Bend, i, Sign::Negative)?;
            Some(BendingLimit {
                theta: sampling.theta(i),
                positive_principal,
                positive_orthogonal,
                negative_principal,
                negative_orthogonal,
            })
        })
        .collect()
}

/// `{space}.obj`, `{space}.ply` and `{space}.json` of a boundary mesh: the formats the API
/// serves.
pub fn boundary_files(mesh: &BoundaryMesh) -> Vec<OutputFile> {
    let name = mesh.space.name();
    vec![
        OutputFile { name: format!("{name}.obj"), content_type: "model/obj", body: mesh.to_obj() },
        OutputFile { name: format!("{name}.ply"), content_type: "application/ply", body: mesh.to_ply() },
        OutputFile { name: format!("{name}.json"), content_type: "application/json", body: mesh.to_json().to_string() },
    ]
}

impl Characterization {
    /// The output files: `{stretch,bend}.{obj,ply,json}`, `limits.json`, the polar plots
    /// (`*_polar.svg`, and all three in `limits.svg`) and the boundary projections
    /// (`{stretch,bend}_projections.svg`).
    pub fn files(&self) -> Vec<OutputFile> {
        let file = |name: String, content_type: &'static str, body: String| OutputFile { name, content_type, body };
        let mut files = Vec::new();
        for mesh in [&self.stretch, &self.bend].into_iter().flatten() {
            files.extend(boundary_files(mesh));
            let name = format!("{}_projections.svg", mesh.space.name());
            files.push(file(name, "image/svg+xml", crate::plots::projections_svg(mesh)));
        }
        let limits = serde_json::json!({
            "limits": &self.limits,
            "failed_probes": &self.failed,
            "probes_that_reached_their_far_target": &self.unbounded,
            "probes_bounded_by_bisection": &self.bisected,
            "probes_limited_by_remote_contact": &self.remote_contact,
            "probes_that_left_a_saddle": &self.left_saddles,
            "periodic_cylinder": { "units": "1/mm", "limits": &self.periodic },
        });
        files.push(file(
            "limits.json".into(),
            "application/json",
            serde_json::to_string_pretty(&limits).unwrap_or_default(),
        ));
        let polar = crate::plots::limits_svgs(&self.limits);
        files.push(file(
            "limits.svg".into(),
            "image/svg+xml",
            crate::plots::side_by_side_svg(&polar.iter().map(|(_, s)| s.clone()).collect::<Vec<_>>()),
        ));
        files.extend(polar.into_iter().map(|(name, svg)| file(name, "image/svg+xml", svg)));
        files
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{level_probes, uniaxial_probes};
    use crate::strain::curvature_tensor;

    /// A bending probe's value at (κp, κo), as the sampling stores it.
    fn value(theta: f64, principal: f64, orthogonal: f64, saddle_escapes: usize) -> ProbeValue {
        ProbeValue {
            point: curvature_tensor(theta, principal, orthogonal),
            principal,
            orthogonal,
            reached_target: false,
            bracket: None,
            remote_contact: false,
            saddle_escapes,
            newton_iterations: 10,
            converged: true,
            min_distance: 1e-3,
            seconds: 0.1,
        }
    }

    #[test]
    fn limits_name_the_probes_that_left_a_saddle() {
        let sampling = Sampling { directions: 6, levels: 1, spaces: vec![Space::Bend] };
        let stage_zero: Vec<(Probe, Result<ProbeValue, String>)> = uniaxial_probes(&sampling)
            .into_iter()
            .map(|p| {
                let sign = match p.kind {
                    ProbeKind::Uniaxial { direction } | ProbeKind::Periodic { direction } => direction.factor(),
                    ProbeKind::Level { .. } => unreachable!("stage 0 has no levels"),
                };
                let v = value(p.theta, 0.3 * sign, -0.1 * sign, 0);
                (p, Ok(v))
            })
            .collect();
        let reached: Vec<(Probe, f64)> = stage_zero.iter().map(|(p, r)| (*p, r.as_ref().unwrap().principal)).collect();
        let levels = level_probes(&sampling, &reached);
        let escaped = levels[3].key();
        let mut outcomes = stage_zero;
        outcomes.extend(levels.into_iter().map(|p| {
            let ProbeKind::Level { level, direction, .. } = p.kind else { unreachable!("levels only") };
            let escapes = usize::from(p.key() == escaped);
            (p, Ok(value(p.theta, level, 0.2 * direction.factor(), escapes)))
        }));
        let characterization = characterize(&sampling, &outcomes).unwrap();
        assert_eq!(characterization.left_saddles, std::slice::from_ref(&escaped));
        let limits = characterization.files().into_iter().find(|f| f.name == "limits.json").unwrap();
        let limits: serde_json::Value = serde_json::from_str(&limits.body).unwrap();
        assert_eq!(limits["probes_that_left_a_saddle"], serde_json::json!([escaped]));
        assert_eq!(limits["failed_probes"], serde_json::json!([]));
    }
}
