//! The limits report: per-direction rows and summary statistics (`limits.json`).

use super::{
    cauchy_range, coupling, dominant_harmonic, statistics, BendingLimit, Coupling, Harmonic, InPlaneLimit,
    MetricsError, Statistics,
};
use serde::Serialize;
use std::f64::consts::PI;

/// One in-plane direction: the limits (dimensionless) and their range `c` (eq. 6).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct InPlaneRow {
    /// Direction θ (radians in [0, π)).
    pub theta: f64,
    /// Direction θ in degrees.
    pub theta_degrees: f64,
    /// Principal strain at the stretch limit.
    pub stretch: f64,
    /// Principal strain at the compression limit.
    pub compress: f64,
    /// Range of motion `c` (eq. 6).
    pub cauchy_range: f64,
}

/// One bending direction: the limits (1/mm) as given.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BendingRow {
    /// Direction θ (radians in [0, π)).
    pub theta: f64,
    /// Direction θ in degrees.
    pub theta_degrees: f64,
    /// Principal curvature at the positive limit.
    pub positive_principal: f64,
    /// Orthogonal curvature at the positive limit.
    pub positive_orthogonal: f64,
    /// Principal curvature at the negative limit.
    pub negative_principal: f64,
    /// Orthogonal curvature at the negative limit.
    pub negative_orthogonal: f64,
}

/// Summary of the in-plane limits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InPlaneSummary {
    /// Statistics of the stretch limit.
    pub stretch: Statistics,
    /// Statistics of the compression limit.
    pub compress: Statistics,
    /// Statistics of the range of motion `c`.
    pub cauchy_range: Statistics,
    /// max c / min c: 1 for an isotropic material; `None` if some c is 0.
    pub anisotropy: Option<f64>,
    /// The strongest angular harmonic of the stretch limit (`None` for fewer than
    /// three directions or a constant limit).
    pub stretch_harmonic: Option<Harmonic>,
    /// The strongest angular harmonic of `c` (`None` as for `stretch_harmonic`).
    pub cauchy_range_harmonic: Option<Harmonic>,
}

/// Summary of the bending limits (1/mm).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BendingSummary {
    /// Statistics of the positive principal curvature limit.
    pub positive_principal: Statistics,
    /// Statistics of the negative principal curvature limit.
    pub negative_principal: Statistics,
    /// Orthogonal versus principal curvature at the positive and negative limits:
    /// saddle (opposite signs), cylindrical or dome coupling.
    pub positive_coupling: Option<Coupling>,
    /// Coupling at the negative limit (`None` if every negative principal limit is 0).
    pub negative_coupling: Option<Coupling>,
    /// |negative limit| / positive limit, averaged over directions: 1 for a material
    /// symmetric through its thickness (`None` if a positive limit is 0).
    pub asymmetry: Option<f64>,
    /// The strongest angular harmonic of the positive limit (`None` for fewer than three directions or a constant limit).
    pub positive_principal_harmonic: Option<Harmonic>,
}

/// Directional limits of one material, sorted by θ, with their summaries (`None`
/// when that kind of data is absent). Serializes to `limits.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LimitsReport {
    /// Units of the in-plane values: "1" (dimensionless).
    pub in_plane_units: &'static str,
    /// Units of the bending values: "1/mm".
    pub bending_units: &'static str,
    /// In-plane rows, sorted by θ.
    pub in_plane: Vec<InPlaneRow>,
    /// Bending rows, sorted by θ.
    pub bending: Vec<BendingRow>,
    /// Summary of the in-plane rows.
    pub in_plane_summary: Option<InPlaneSummary>,
    /// Summary of the bending rows.
    pub bending_summary: Option<BendingSummary>,
}

fn check_values(
    kind: &'static str,
    row: usize,
    theta: f64,
    fields: &[(&'static str, f64)],
) -> Result<(), MetricsError> {
    for &(field, value) in [("theta", theta)].iter().chain(fields) {
        if !value.is_finite() {
            return Err(MetricsError::NotFinite { kind, row, field });
        }
    }
    if !(0.0..PI).contains(&theta) {
        return Err(MetricsError::ThetaOutOfRange { kind, row, theta });
    }
    Ok(())
}

/// Row order by θ; an error if two rows share a direction.
fn order_by_theta(kind: &'static str, thetas: &[f64]) -> Result<Vec<usize>, MetricsError> {
    let mut order: Vec<usize> = (0..thetas.len()).collect();
    order.sort_by(|&a, &b| thetas[a].total_cmp(&thetas[b]));
    for pair in order.windows(2) {
        if thetas[pair[0]] == thetas[pair[1]] {
            let (first, second) = (pair[0].min(pair[1]), pair[0].max(pair[1]));
            return Err(MetricsError::RepeatedTheta { kind, first, second, theta: thetas[first] });
        }
    }
    Ok(order)
}

fn in_plane_rows(limits: &[InPlaneLimit]) -> Result<Vec<InPlaneRow>, MetricsError> {
    const KIND: &str = "in-plane";
    for (row, l) in limits.iter().enumerate() {
        check_values(KIND, row, l.theta, &[("stretch", l.stretch), ("compress", l.compress)])?;
        let message = if l.compress <= -1.0 {
            Some(format!("compress {} is ≤ −1 (a stretch λ = 1 + ε ≤ 0)", l.compress))
        } else if l.stretch < 0.0 || l.compress > 0.0 {
            Some(format!("stretch {} must be ≥ 0 and compress {} ≤ 0", l.stretch, l.compress))
        } else {
            None
        };
        if let Some(message) = message {
            return Err(MetricsError::Inconsistent { kind: KIND, row, message });
        }
    }
    let thetas: Vec<f64> = limits.iter().map(|l| l.theta).collect();
    Ok(order_by_theta(KIND, &thetas)?
        .into_iter()
        .map(|i| {
            let l = limits[i];
            InPlaneRow {
                theta: l.theta,
                theta_degrees: l.theta.to_degrees(),
                stretch: l.stretch,
                compress: l.compress,
                cauchy_range: cauchy_range(l.stretch, l.compress),
            }
        })
        .collect())
}

fn bending_rows(limits: &[BendingLimit]) -> Result<Vec<BendingRow>, MetricsError> {
    const KIND: &str = "bending";
    for (row, l) in limits.iter().enumerate() {
        let fields = [
            ("positive_principal", l.positive_principal),
            ("positive_orthogonal", l.positive_orthogonal),
            ("negative_principal", l.negative_principal),
            ("negative_orthogonal", l.negative_orthogonal),
        ];
        check_values(KIND, row, l.theta, &fields)?;
        if l.positive_principal < 0.0 || l.negative_principal > 0.0 {
            let message = format!(
                "positive_principal {} must be ≥ 0 and negative_principal {} ≤ 0",
                l.positive_principal, l.negative_principal
            );
            return Err(MetricsError::Inconsistent { kind: KIND, row, message });
        }
    }
    let thetas: Vec<f64> = limits.iter().map(|l| l.theta).collect();
    Ok(order_by_theta(KIND, &thetas)?
        .into_iter()
        .map(|i| {
            let l = limits[i];
            BendingRow {
                theta: l.theta,
                theta_degrees: l.theta.to_degrees(),
                positive_principal: l.positive_principal,
                positive_orthogonal: l.positive_orthogonal,
                negative_principal: l.negative_principal,
                negative_orthogonal: l.negative_orthogonal,
            }
        })
        .collect())
}

/// Pairs of two quantities of each row, e.g. (θ, value).
fn series<R>(rows: &[R], first: impl Fn(&R) -> f64, second: impl Fn(&R) -> f64) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (first(r), second(r))).collect()
}

fn in_plane_summary(rows: &[InPlaneRow]) -> Option<InPlaneSummary> {
    let stretch = series(rows, |r| r.theta, |r| r.stretch);
    let range = series(rows, |r| r.theta, |r| r.cauchy_range);
    let range_stats = statistics(&range)?;
    Some(InPlaneSummary {
        stretch: statistics(&stretch)?,
        compress: statistics(&series(rows, |r| r.theta, |r| r.compress))?,
        cauchy_range: range_stats,
        anisotropy: (range_stats.min > 0.0).then(|| range_stats.max / range_stats.min),
        stretch_harmonic: dominant_harmonic(&stretch),
        cauchy_range_harmonic: dominant_harmonic(&range),
    })
}

fn bending_summary(rows: &[BendingRow]) -> Option<BendingSummary> {
    let positive = series(rows, |r| r.theta, |r| r.positive_principal);
    let asymmetry = rows
        .iter()
        .map(|r| (r.positive_principal > 0.0).then(|| -r.negative_principal / r.positive_principal))
        .sum::<Option<f64>>()
        .map(|total| total / rows.len() as f64);
    Some(BendingSummary {
        positive_principal: statistics(&positive)?,
        negative_principal: statistics(&series(rows, |r| r.theta, |r| r.negative_principal))?,
        positive_coupling: coupling(&series(rows, |r| r.positive_principal, |r| r.positive_orthogonal)),
        negative_coupling: coupling(&series(rows, |r| r.negative_principal, |r| r.negative_orthogonal)),
        asymmetry,
        positive_principal_harmonic: dominant_harmonic(&positive),
    })
}

/// Per-direction rows and summary statistics of a material's uniaxial limits
/// (paper §4.1): Cauchy range (eq. 6), its extremes and anisotropy, the dominant
/// angular harmonic, and the curvature coupling under uniaxial bending. Either list
/// may be empty. Errors name the first bad row (index into its input list).
pub fn limits_report(in_plane: &[InPlaneLimit], bending: &[BendingLimit]) -> Result<LimitsReport, MetricsError> {
    let in_plane = in_plane_rows(in_plane)?;
    let bending = bending_rows(bending)?;
    Ok(LimitsReport {
        in_plane_units: "1",
        bending_units: "1/mm",
        in_plane_summary: in_plane_summary(&in_plane),
        bending_summary: bending_summary(&bending),
        in_plane,
        bending,
    })
}
