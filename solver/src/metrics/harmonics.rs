//! The strongest angular harmonic of π-periodic directional data.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use std::f64::consts::PI;

/// The strongest harmonic of data sampled on [0, π) and repeating with period π:
/// `f(θ) ≈ mean + amplitude · cos(2·order·(θ − peak_theta)) + …`.
///
/// `order` is how often the pattern repeats over [0, π): a polar plot over [0, 2π)
/// shows `2·order` lobes. A pattern with a 60° period (the paper's threefold
/// chainmail) has order 3; one with a 30° period (the scale mail's sixfold
/// variation) has order 6.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Harmonic {
    /// How often the pattern repeats over [0, π).
    pub order: usize,
    /// Amplitude of the harmonic, in the data's units.
    pub amplitude: f64,
    /// Amplitude divided by |mean| (∞ for zero mean).
    pub relative_amplitude: f64,
    /// Direction (radians, in [0, π/order)) of the harmonic's first maximum.
    pub peak_theta: f64,
}

/// Least-squares fit of `c + a cos 2kθ + b sin 2kθ` to the samples (exact for data
/// of that form, and the discrete Fourier coefficients for uniform sampling);
/// `None` when the samples cannot separate the three terms.
fn fit_harmonic(samples: &[(f64, f64)], order: usize) -> Option<(f64, f64, f64)> {
    let k = 2.0 * order as f64;
    let mut normal = Matrix3::zeros();
    let mut right = Vector3::zeros();
    for &(theta, value) in samples {
        let basis = Vector3::new(1.0, (k * theta).cos(), (k * theta).sin());
        normal += basis * basis.transpose();
        right += basis * value;
    }
    let solution = normal.cholesky()?.solve(&right);
    // Reject nearly singular fits (e.g. at the sampling's Nyquist order).
    let residual = (normal * solution - right).norm();
    (residual <= 1e-9 * right.norm().max(1e-300)).then_some((solution.x, solution.y, solution.z))
}

/// The strongest harmonic of order 1 ≤ k ≤ (N − 1)/2 (the highest N samples
/// resolve), each order fitted on its own by least squares; `None` for fewer than
/// 3 samples or data without variation. `samples` are (θ, value), θ in [0, π).
pub fn dominant_harmonic(samples: &[(f64, f64)]) -> Option<Harmonic> {
    let highest = samples.len().saturating_sub(1) / 2;
    let mut best: Option<(usize, f64, f64, f64)> = None;
    for order in 1..=highest {
        let Some((mean, a, b)) = fit_harmonic(samples, order) else {
            continue;
        };
        let amplitude = a.hypot(b);
        if best.is_none_or(|(_, strongest, _, _)| amplitude > strongest) {
            best = Some((order, amplitude, b.atan2(a), mean));
        }
    }
    let (order, amplitude, phase, mean) = best?;
    let scale = samples.iter().map(|s| s.1.abs()).fold(0.0, f64::max);
    if amplitude <= 1e-12 * scale {
        return None;
    }
    // a cos 2kθ + b sin 2kθ = A cos(2k(θ − φ)) with φ = atan2(b, a) / 2k.
    let period = PI / order as f64;
    let peak_theta = (phase / (2.0 * order as f64)).rem_euclid(period);
    Some(Harmonic { order, amplitude, relative_amplitude: amplitude / mean.abs(), peak_theta })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sampled(n: usize, f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        (0..n).map(|i| PI * i as f64 / n as f64).map(|t| (t, f(t))).collect()
    }

    #[test]
    fn threefold_and_sixfold_patterns() {
        let three = dominant_harmonic(&sampled(36, |t| 0.1 + 0.02 * (6.0 * (t - 0.2)).cos())).unwrap();
        assert_eq!(three.order, 3);
        assert!((three.amplitude - 0.02).abs() < 1e-12 && (three.relative_amplitude - 0.2).abs() < 1e-10);
        assert!((three.peak_theta - 0.2).abs() < 1e-12);
        // A sixfold pattern over a weaker second harmonic.
        let six = dominant_harmonic(&sampled(48, |t| 0.3 + 0.01 * (12.0 * t).cos() + 0.004 * (4.0 * t).sin())).unwrap();
        assert_eq!(six.order, 6);
        assert!((six.amplitude - 0.01).abs() < 1e-12);
    }

    #[test]
    fn uneven_sampling_still_finds_the_order() {
        let thetas: Vec<f64> = (0..40).map(|i| PI * (i as f64 + 0.3 * ((i * 7) % 5) as f64 / 5.0) / 40.0).collect();
        let samples: Vec<_> = thetas.iter().map(|&t| (t, 1.0 + 0.1 * (8.0 * t).cos())).collect();
        let h = dominant_harmonic(&samples).unwrap();
        assert_eq!(h.order, 4);
        assert!((h.amplitude - 0.1).abs() < 0.01, "{h:?}");
    }

    #[test]
    fn constant_or_too_short_data_has_no_harmonic() {
        assert_eq!(dominant_harmonic(&sampled(12, |_| 0.2)), None);
        assert_eq!(dominant_harmonic(&sampled(2, |t| t)), None);
        assert_eq!(dominant_harmonic(&[]), None);
    }
}
