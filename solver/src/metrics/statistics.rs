//! Summary statistics of directional data.

use serde::Serialize;

/// Minimum, maximum and mean of a directional quantity, with the directions
/// (radians in [0, π)) where the extremes occur. Units are the quantity's own.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Statistics {
    /// Smallest value.
    pub min: f64,
    /// Direction of the smallest value (radians).
    pub min_theta: f64,
    /// Largest value.
    pub max: f64,
    /// Direction of the largest value (radians).
    pub max_theta: f64,
    /// Plain mean over the sampled directions.
    pub mean: f64,
}

/// Statistics of (θ, value) samples; `None` when there are none.
pub fn statistics(samples: &[(f64, f64)]) -> Option<Statistics> {
    let first = samples.first()?;
    let mut stats = Statistics { min: first.1, min_theta: first.0, max: first.1, max_theta: first.0, mean: 0.0 };
    for &(theta, value) in samples {
        if value < stats.min {
            stats.min = value;
            stats.min_theta = theta;
        }
        if value > stats.max {
            stats.max = value;
            stats.max_theta = theta;
        }
        stats.mean += value;
    }
    stats.mean /= samples.len() as f64;
    Some(stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extremes_and_mean() {
        let s = statistics(&[(0.0, 2.0), (0.5, -1.0), (1.0, 5.0), (1.5, 2.0)]).unwrap();
        assert_eq!(s, Statistics { min: -1.0, min_theta: 0.5, max: 5.0, max_theta: 1.0, mean: 2.0 });
        assert_eq!(statistics(&[]), None);
    }
}
