//! Second-order forward-mode differentiation over a few local variables: a value with
//! its gradient and Hessian (a "jet"), for the small closed-form energies of the bending
//! tests. Each operation applies the chain rule `∇f(g) = f′∇g`,
//! `∇²f(g) = f′∇²g + f″∇g∇gᵀ` (and its two-argument form), so the energies are written once
//! and differentiated exactly.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use std::ops::{Add, Mul, Neg, Sub};

/// A scalar function of `N` local variables at one point: value, gradient, Hessian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<const N: usize> {
    pub value: f64,
    pub gradient: SVector<f64, N>,
    pub hessian: SMatrix<f64, N, N>,
}

impl<const N: usize> Jet<N> {
    /// A constant.
    pub fn constant(value: f64) -> Self {
        Self { value, gradient: SVector::zeros(), hessian: SMatrix::zeros() }
    }

    /// Local variable `index` with value `value`.
    pub fn variable(value: f64, index: usize) -> Self {
        let mut jet = Self::constant(value);
        jet.gradient[index] = 1.0;
        jet
    }

    /// `f(self)` given `f`, `f′`, `f″` at `self.value`.
    pub fn map(&self, f: f64, f1: f64, f2: f64) -> Self {
        Self {
            value: f,
            gradient: self.gradient * f1,
            hessian: self.hessian * f1 + self.gradient * self.gradient.transpose() * f2,
        }
    }

    /// `f(self, other)` given `f` and its first and second partial derivatives
    /// `[f_a, f_b]`, `[f_aa, f_ab, f_bb]` at the two values.
    pub fn map2(&self, other: &Self, f: f64, first: [f64; 2], second: [f64; 3]) -> Self {
        let (ga, gb) = (self.gradient, other.gradient);
        let cross = ga * gb.transpose();
        Self {
            value: f,
            gradient: ga * first[0] + gb * first[1],
            hessian: self.hessian * first[0]
                + other.hessian * first[1]
                + ga * ga.transpose() * second[0]
                + (cross + cross.transpose()) * second[1]
                + gb * gb.transpose() * second[2],
        }
    }

    /// `√self` (self > 0).
    pub fn sqrt(&self) -> Self {
        let root = self.value.sqrt();
        self.map(root, 0.5 / root, -0.25 / (root * self.value))
    }

    /// `sin(self)`.
    pub fn sin(&self) -> Self {
        let (s, c) = self.value.sin_cos();
        self.map(s, c, -s)
    }

    /// `cos(self)`.
    pub fn cos(&self) -> Self {
        let (s, c) = self.value.sin_cos();
        self.map(c, -s, -c)
    }

    /// `asinh(self)`.
    pub fn asinh(&self) -> Self {
        let x = self.value;
        let root = (1.0 + x * x).sqrt();
        self.map(x.asinh(), 1.0 / root, -x / (root * root * root))
    }

    /// `1/self` (self ≠ 0).
    pub fn recip(&self) -> Self {
        let inverse = 1.0 / self.value;
        self.map(inverse, -inverse * inverse, 2.0 * inverse * inverse * inverse)
    }

    /// The angle `atan2(self, x)` of the point `(x, self)` (not both zero).
    pub fn atan2(&self, x: &Self) -> Self {
        let (y, xv) = (self.value, x.value);
        let r2 = xv * xv + y * y;
        let r4 = r2 * r2;
        // ∂/∂y = x/r², ∂/∂x = −y/r²; ∂²/∂y² = −2xy/r⁴, ∂²/∂y∂x = (y² − x²)/r⁴, ∂²/∂x² = 2xy/r⁴.
        self.map2(x, y.atan2(xv), [xv / r2, -y / r2], [-2.0 * xv * y / r4, (y * y - xv * xv) / r4, 2.0 * xv * y / r4])
    }
}

/// Adds `local`, a Hessian over the dofs `index`, into the global Hessian `h`.
pub fn add_local_hessian<const N: usize>(h: &mut DMatrix<f64>, index: &[usize; N], local: &SMatrix<f64, N, N>) {
    for (i, &gi) in index.iter().enumerate() {
        for (j, &gj) in index.iter().enumerate() {
            h[(gi, gj)] += local[(i, j)];
        }
    }
}

impl<const N: usize> Jet<N> {
    /// Adds this jet's gradient into `g` and `hessian` (its own, or its PSD projection) into
    /// `h`, its local variable i being the dof `index[i]`.
    pub fn add_into(
        &self,
        index: &[usize; N],
        hessian: &SMatrix<f64, N, N>,
        g: &mut DVector<f64>,
        h: &mut DMatrix<f64>,
    ) {
        for (i, &gi) in index.iter().enumerate() {
            g[gi] += self.gradient[i];
        }
        add_local_hessian(h, index, hessian);
    }
}

impl<const N: usize> Add for Jet<N> {
    type Output = Self;
    fn add(self, other: Self) -> Self {
        Self {
            value: self.value + other.value,
            gradient: self.gradient + other.gradient,
            hessian: self.hessian + other.hessian,
        }
    }
}

impl<const N: usize> Sub for Jet<N> {
    type Output = Self;
    fn sub(self, other: Self) -> Self {
        self + (-other)
    }
}

impl<const N: usize> Neg for Jet<N> {
    type Output = Self;
    fn neg(self) -> Self {
        Self { value: -self.value, gradient: -self.gradient, hessian: -self.hessian }
    }
}

impl<const N: usize> Mul for Jet<N> {
    type Output = Self;
    fn mul(self, other: Self) -> Self {
        let cross = self.gradient * other.gradient.transpose();
        Self {
            value: self.value * other.value,
            gradient: self.gradient * other.value + other.gradient * self.value,
            hessian: self.hessian * other.value + other.hessian * self.value + cross + cross.transpose(),
        }
    }
}

impl<const N: usize> Mul<f64> for Jet<N> {
    type Output = Self;
    fn mul(self, factor: f64) -> Self {
        Self { value: self.value * factor, gradient: self.gradient * factor, hessian: self.hessian * factor }
    }
}

impl<const N: usize> Add<f64> for Jet<N> {
    type Output = Self;
    fn add(self, constant: f64) -> Self {
        Self { value: self.value + constant, ..self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f(x, y) = atan2(y·x, 1 − x²)·√(1 + y²)/y + x·y + asinh(3xy) + sin x cos y`, built from every operation.
    fn f(x: Jet<2>, y: Jet<2>) -> Jet<2> {
        let angle = (y * x).atan2(&(-(x * x) + 1.0));
        angle * ((y * y) + 1.0).sqrt() * y.recip() + x * y - y * 0.5 + (x * y * 3.0).asinh() + x.sin() * y.cos()
    }

    #[test]
    fn jets_match_finite_differences() {
        let value = |x: f64, y: f64| f(Jet::constant(x), Jet::constant(y)).value;
        for (x, y) in [(0.3, 0.7), (1.4, -0.9), (-2.0, 0.2)] {
            let jet = f(Jet::variable(x, 0), Jet::variable(y, 1));
            let h = 1e-5;
            let gx = (value(x + h, y) - value(x - h, y)) / (2.0 * h);
            let gy = (value(x, y + h) - value(x, y - h)) / (2.0 * h);
            let close = |fd: f64, exact: f64| (fd - exact).abs() < 1e-7 * (1.0 + exact.abs());
            assert!(close(gx, jet.gradient[0]) && close(gy, jet.gradient[1]), "{x} {y}: {gx} {gy} vs {}", jet.gradient);
            let grad = |x: f64, y: f64| f(Jet::variable(x, 0), Jet::variable(y, 1)).gradient;
            let column_x = (grad(x + h, y) - grad(x - h, y)) / (2.0 * h);
            let column_y = (grad(x, y + h) - grad(x, y - h)) / (2.0 * h);
            for i in 0..2 {
                assert!(close(column_x[i], jet.hessian[(i, 0)]), "hessian {i},0 at {x} {y}");
                assert!(close(column_y[i], jet.hessian[(i, 1)]), "hessian {i},1 at {x} {y}");
            }
            assert_eq!(jet.hessian, jet.hessian.transpose());
        }
    }
}
