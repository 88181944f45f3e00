//! Shared test helpers: a small deterministic random generator and central finite
//! differences.

use nalgebra::{SMatrix, SVector, Vector3};

/// SplitMix64 (Steele, Lea and Flood 2014): deterministic, dependency-free samples.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Uniform sample in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.unit()
    }

    pub fn vector(&mut self, low: f64, high: f64) -> Vector3<f64> {
        Vector3::new(self.uniform(low, high), self.uniform(low, high), self.uniform(low, high))
    }

    pub fn points(&mut self, low: f64, high: f64) -> [Vector3<f64>; 4] {
        [self.vector(low, high), self.vector(low, high), self.vector(low, high), self.vector(low, high)]
    }
}

/// Stacks four points into one 12-vector `[x0, x1, x2, x3]`.
/// Three points from a 9-vector.
pub fn unpack3(x: &SVector<f64, 9>) -> [Vector3<f64>; 3] {
    [0, 1, 2].map(|k| x.fixed_rows::<3>(3 * k).into_owned())
}

pub fn pack(x: &[Vector3<f64>; 4]) -> SVector<f64, 12> {
    SVector::<f64, 12>::from_fn(|i, _| x[i / 3][i % 3])
}

/// Splits a 12-vector into four points.
pub fn unpack(q: &SVector<f64, 12>) -> [Vector3<f64>; 4] {
    [0, 1, 2, 3].map(|k| Vector3::new(q[3 * k], q[3 * k + 1], q[3 * k + 2]))
}

/// Central differences of a scalar function: (f(x + h eᵢ) − f(x − h eᵢ)) / 2h.
pub fn fd_gradient<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|i, _| {
        let (mut plus, mut minus) = (*x, *x);
        plus[i] += h;
        minus[i] -= h;
        (f(&plus) - f(&minus)) / (2.0 * h)
    })
}

/// Central differences of a gradient: column i is (g(x + h eᵢ) − g(x − h eᵢ)) / 2h.
pub fn fd_hessian<const N: usize>(
    g: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    x: &SVector<f64, N>,
    h: f64,
) -> SMatrix<f64, N, N> {
    let mut hessian = SMatrix::<f64, N, N>::zeros();
    for i in 0..N {
        let (mut plus, mut minus) = (*x, *x);
        plus[i] += h;
        minus[i] -= h;
        hessian.set_column(i, &((g(&plus) - g(&minus)) / (2.0 * h)));
    }
    hessian
}

/// Asserts ‖actual − expected‖ ≤ tolerance · max(‖expected‖, 1).
pub fn assert_close<const R: usize, const C: usize>(
    actual: &SMatrix<f64, R, C>,
    expected: &SMatrix<f64, R, C>,
    tolerance: f64,
    what: &str,
) {
    let error = (actual - expected).norm();
    let scale = expected.norm().max(1.0);
    assert!(
        error <= tolerance * scale,
        "{what}: error {error:e} exceeds {tolerance:e}·{scale:e}\nactual {actual}\nexpected {expected}"
    );
}
