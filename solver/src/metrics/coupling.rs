//! How the free orthogonal curvature follows the imposed principal curvature under
//! uniaxial bending (paper §4.1, Fig. 6 c–d): saddle, cylindrical or dome-like.

use serde::Serialize;

/// Orthogonal curvature below this fraction of the principal curvature (in mean
/// ratio) counts as cylindrical bending.
pub const CYLINDRICAL_RATIO: f64 = 0.1;

/// The kind of double curvature uniaxial bending produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CouplingKind {
    /// Orthogonal curvature of opposite sign: anticlastic, saddle-shaped (the
    /// paper's threefold chainmail).
    Saddle,
    /// Orthogonal curvature near zero: single curvature.
    Cylindrical,
    /// Orthogonal curvature of the same sign: synclastic, dome-shaped.
    Dome,
}

/// Summary of `κo / κp` over the sampled directions of one bending sense.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Coupling {
    /// Mean of the ratio orthogonal / principal curvature (dimensionless).
    pub mean_ratio: f64,
    /// Fraction of directions whose orthogonal curvature has the opposite sign.
    pub opposite_sign_fraction: f64,
    /// Saddle, cylindrical or dome, from the mean ratio.
    pub kind: CouplingKind,
}

/// Coupling of (principal, orthogonal) curvature pairs; pairs with zero principal
/// curvature carry no ratio and are skipped. `None` when no pair remains.
pub fn coupling(pairs: &[(f64, f64)]) -> Option<Coupling> {
    let ratios: Vec<f64> = pairs.iter().filter(|(p, _)| *p != 0.0).map(|(p, o)| o / p).collect();
    if ratios.is_empty() {
        return None;
    }
    let count = ratios.len() as f64;
    let mean_ratio = ratios.iter().sum::<f64>() / count;
    let opposite_sign_fraction = ratios.iter().filter(|&&r| r < 0.0).count() as f64 / count;
    let kind = if mean_ratio < -CYLINDRICAL_RATIO {
        CouplingKind::Saddle
    } else if mean_ratio > CYLINDRICAL_RATIO {
        CouplingKind::Dome
    } else {
        CouplingKind::Cylindrical
    };
    Some(Coupling { mean_ratio, opposite_sign_fraction, kind })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saddle_cylinder_and_dome() {
        let saddle = coupling(&[(0.1, -0.05), (0.12, -0.04), (-0.08, 0.03)]).unwrap();
        assert_eq!(saddle.kind, CouplingKind::Saddle);
        assert_eq!(saddle.opposite_sign_fraction, 1.0);
        assert!((saddle.mean_ratio - (-0.5 - 1.0 / 3.0 - 0.375) / 3.0).abs() < 1e-15);
        let cylinder = coupling(&[(0.1, 0.005), (0.1, -0.004)]).unwrap();
        assert_eq!(cylinder.kind, CouplingKind::Cylindrical);
        assert_eq!(cylinder.opposite_sign_fraction, 0.5);
        assert_eq!(coupling(&[(0.1, 0.05), (0.0, 0.2)]).unwrap().kind, CouplingKind::Dome);
        assert_eq!(coupling(&[(0.0, 0.1)]), None);
    }
}
