//! Directional deformation limits and their summary (paper §4.1, eq. 6, Fig. 6).
//!
//! Directions θ are radians in [0, π) in the material frame (counter-clockwise from
//! +x). A uniaxial test is symmetric under d → −d, so the value at θ + π equals the
//! value at θ and [0, π) covers every direction.

mod coupling;
mod harmonics;
mod report;
mod statistics;
#[cfg(test)]
mod tests;

pub use coupling::{coupling, Coupling, CouplingKind, CYLINDRICAL_RATIO};
pub use harmonics::{dominant_harmonic, Harmonic};
pub use report::{limits_report, BendingRow, BendingSummary, InPlaneRow, InPlaneSummary, LimitsReport};
pub use statistics::{statistics, Statistics};

use serde::{Deserialize, Serialize};

/// Uniaxial in-plane limits in direction θ with the orthogonal direction free:
/// principal strains λ − 1 (dimensionless) at the stretch limit (`stretch`, ≥ 0)
/// and at the compression limit (`compress`, ≤ 0, > −1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InPlaneLimit {
    /// Direction θ (radians in [0, π)).
    pub theta: f64,
    /// Principal strain λ − 1 at the stretch limit (≥ 0).
    pub stretch: f64,
    /// Principal strain λ − 1 at the compression limit (≤ 0, > −1).
    pub compress: f64,
}

/// Uniaxial bending limits in direction θ with the orthogonal curvature free (1/mm,
/// positive toward +z; see `crate::strain`): at the positive limit the principal
/// curvature (≥ 0) and the orthogonal curvature it brings, and the same at the
/// negative limit (principal ≤ 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BendingLimit {
    /// Direction θ (radians in [0, π)).
    pub theta: f64,
    /// Principal curvature at the positive limit (1/mm, ≥ 0).
    pub positive_principal: f64,
    /// Orthogonal curvature at the positive limit (1/mm).
    pub positive_orthogonal: f64,
    /// Principal curvature at the negative limit (1/mm, ≤ 0).
    pub negative_principal: f64,
    /// Orthogonal curvature at the negative limit (1/mm).
    pub negative_orthogonal: f64,
}

/// Why limits cannot be summarized; names the offending row.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MetricsError {
    /// A value of a row is NaN or infinite.
    #[error("{kind} row {row}: {field} is not finite")]
    NotFinite {
        /// "in-plane" or "bending".
        kind: &'static str,
        /// Zero-based row index.
        row: usize,
        /// Name of the value.
        field: &'static str,
    },
    /// A row's direction is outside [0, π).
    #[error("{kind} row {row}: theta {theta} is outside [0, π) radians")]
    ThetaOutOfRange {
        /// "in-plane" or "bending".
        kind: &'static str,
        /// Zero-based row index.
        row: usize,
        /// The direction given (radians).
        theta: f64,
    },
    /// Two rows sample the same direction.
    #[error("{kind} rows {first} and {second} both sample theta {theta}")]
    RepeatedTheta {
        /// "in-plane" or "bending".
        kind: &'static str,
        /// Zero-based index of the first row.
        first: usize,
        /// Zero-based index of the second row.
        second: usize,
        /// The repeated direction (radians).
        theta: f64,
    },
    /// A row's values contradict each other (e.g. a stretch limit below 0).
    #[error("{kind} row {row}: {message}")]
    Inconsistent {
        /// "in-plane" or "bending".
        kind: &'static str,
        /// Zero-based row index.
        row: usize,
        /// What is inconsistent.
        message: String,
    },
}

/// Directional Cauchy-strain-like range of motion `c = (εs − εc) / (1 + εc)`
/// (paper eq. 6): the free travel between the compression and stretch limits
/// relative to the compressed length. Dimensionless; needs `compress > −1`.
pub fn cauchy_range(stretch: f64, compress: f64) -> f64 {
    (stretch - compress) / (1.0 + compress)
}
