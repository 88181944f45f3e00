//! The clamped log barrier of Incremental Potential Contact (Li et al. 2020, eq. 6),
//! applied to squared-distance-like quantities as in the IPC Toolkit:
//!
//! b(s, ŝ) = −(s − ŝ)² ln(s/ŝ) for 0 < s < ŝ, and 0 for s ≥ ŝ.
//!
//! b is C² at s = ŝ (value, slope and curvature all tend to 0 there) and tends to
//! +∞ as s → 0⁺. For s ≤ 0 (penetration) the barrier is +∞ and its
//! derivatives are reported as −∞ and +∞: such states are infeasible and must be
//! rejected by the caller's line search.

/// b(s, ŝ) (units of s², e.g. mm⁴ for squared distances).
pub fn barrier(s: f64, s_hat: f64) -> f64 {
    if s <= 0.0 {
        return f64::INFINITY;
    }
    if s >= s_hat {
        return 0.0;
    }
    // Li et al. 2020, eq. 6.
    let gap = s - s_hat;
    -gap * gap * (s / s_hat).ln()
}

/// ∂b/∂s = −2(s − ŝ) ln(s/ŝ) − (s − ŝ)²/s.
pub fn barrier_first_derivative(s: f64, s_hat: f64) -> f64 {
    if s <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if s >= s_hat {
        return 0.0;
    }
    let gap = s - s_hat;
    -2.0 * gap * (s / s_hat).ln() - gap * gap / s
}

/// ∂²b/∂s² = −2 ln(s/ŝ) − 4(s − ŝ)/s + (s − ŝ)²/s².
pub fn barrier_second_derivative(s: f64, s_hat: f64) -> f64 {
    if s <= 0.0 {
        return f64::INFINITY;
    }
    if s >= s_hat {
        return 0.0;
    }
    let gap = s - s_hat;
    -2.0 * (s / s_hat).ln() - 4.0 * gap / s + gap * gap / (s * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let s_hat = 0.7;
        for i in 1..100 {
            let s = s_hat * i as f64 / 100.0;
            let h = 1e-6 * s;
            let first = (barrier(s + h, s_hat) - barrier(s - h, s_hat)) / (2.0 * h);
            let second = (barrier_first_derivative(s + h, s_hat) - barrier_first_derivative(s - h, s_hat)) / (2.0 * h);
            let analytic_first = barrier_first_derivative(s, s_hat);
            let analytic_second = barrier_second_derivative(s, s_hat);
            assert!((first - analytic_first).abs() <= 1e-6 * analytic_first.abs().max(1.0), "b' at {s}");
            assert!((second - analytic_second).abs() <= 1e-6 * analytic_second.abs().max(1.0), "b'' at {s}");
        }
    }

    #[test]
    fn barrier_is_positive_decreasing_and_clamped() {
        let s_hat = 2.0;
        assert_eq!(barrier(s_hat, s_hat), 0.0);
        assert_eq!(barrier(3.0, s_hat), 0.0);
        assert_eq!(barrier_first_derivative(3.0, s_hat), 0.0);
        assert_eq!(barrier(0.0, s_hat), f64::INFINITY);
        assert_eq!(barrier(-1.0, s_hat), f64::INFINITY);
        // −(s − ŝ)² ln(s/ŝ) at s = 1, ŝ = 2 is ln 2.
        assert!((barrier(1.0, s_hat) - 2f64.ln()).abs() < 1e-15);
        assert!(barrier(0.5, s_hat) > barrier(1.0, s_hat));
        assert!(barrier_first_derivative(1.0, s_hat) < 0.0);
        assert!(barrier_second_derivative(1.0, s_hat) > 0.0);
    }

    #[test]
    fn value_slope_and_curvature_vanish_continuously_at_the_activation_distance() {
        let s_hat = 1.0;
        let s = s_hat * (1.0 - 1e-6);
        assert!(barrier(s, s_hat) < 1e-17);
        assert!(barrier_first_derivative(s, s_hat).abs() < 1e-11);
        assert!(barrier_second_derivative(s, s_hat).abs() < 1e-5);
    }
}
