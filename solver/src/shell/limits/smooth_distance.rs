//! A C² stand-in for a boundary mesh's signed distance: the tricubic B-spline
//! that interpolates the mesh's signed distance at the nodes of a regular grid
//! (Unser 1999, "Splines: a perfect fit for signal and image processing").
//!
//! Why: the distance to a faceted boundary is linear in strain inside each
//! facet's prism (∇²d = 0) and turns only in the thin wedges over its edges, so
//! Newton's model of the penalty sees none of the boundary's curvature and
//! strain points at their limit hop from facet to facet for hundreds of
//! iterations (docs/shell-convergence.md). The spline has the mesh's values at
//! its nodes and a continuous Hessian everywhere; between nodes it departs
//! from the mesh distance by a small, measured amount
//! ([`SmoothDistance::deviation`] reports it over the samples it checked).

use nalgebra::{Matrix3, Vector3};

/// Signed distance, gradient and Hessian of the spline at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplineValue {
    pub value: f64,
    pub gradient: Vector3<f64>,
    pub hessian: Matrix3<f64>,
}

/// Gradient and Hessian of the spline at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplineDerivatives {
    pub gradient: Vector3<f64>,
    pub hessian: Matrix3<f64>,
}

/// Tricubic B-spline coefficients on a regular grid of cubic cells.
#[derive(Clone, Debug)]
pub struct SmoothDistance {
    /// Position of grid node (0, 0, 0).
    origin: Vector3<f64>,
    spacing: f64,
    nodes: [usize; 3],
    /// Coefficients, x fastest.
    coefficients: Vec<f64>,
}

impl SmoothDistance {
    /// Samples `distance` on a grid of cubic cells, `cells` of them along the
    /// longest side of `[lo, hi]`, with one more node beyond every side (the
    /// spline is evaluated only where all its 4³ coefficients lie on the grid,
    /// which is then at least `[lo, hi]`), and solves for the interpolating
    /// coefficients.
    pub fn new(lo: Vector3<f64>, hi: Vector3<f64>, cells: usize, distance: impl Fn(&Vector3<f64>) -> f64) -> Self {
        let spacing = (hi - lo).max() / cells.max(1) as f64;
        let nodes = [0, 1, 2].map(|a| ((hi[a] - lo[a]) / spacing).ceil() as usize + 3);
        let origin = lo - Vector3::repeat(spacing);
        let mut coefficients = Vec::with_capacity(nodes[0] * nodes[1] * nodes[2]);
        for k in 0..nodes[2] {
            for j in 0..nodes[1] {
                for i in 0..nodes[0] {
                    coefficients.push(distance(&(origin + Vector3::new(i as f64, j as f64, k as f64) * spacing)));
                }
            }
        }
        let mut spline = Self { origin, spacing, nodes, coefficients };
        for axis in 0..3 {
            spline.prefilter(axis);
        }
        spline
    }

    /// Turns samples into interpolating coefficients along every grid line of
    /// `axis`: `(c[k−1] + 4c[k] + c[k+1])/6 = s[k]` inside, `c = s` at both
    /// ends (the spline continued linearly beyond the grid, so linear samples
    /// give a linear spline). A tridiagonal solve per line (Thomas algorithm).
    fn prefilter(&mut self, axis: usize) {
        let n = self.nodes[axis];
        let stride = [1, self.nodes[0], self.nodes[0] * self.nodes[1]][axis];
        let lines: Vec<usize> = (0..self.coefficients.len()).filter(|&i| (i / stride).is_multiple_of(n)).collect();
        let (mut samples, mut rhs, mut upper) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for start in lines {
            for (k, v) in samples.iter_mut().enumerate() {
                *v = self.coefficients[start + k * stride];
            }
            for (r, v) in rhs.iter_mut().zip(&samples).take(n - 1).skip(1) {
                *r = 6.0 * v;
            }
            rhs[1] -= samples[0];
            rhs[n - 2] -= samples[n - 1];
            upper[1] = 0.25;
            rhs[1] *= 0.25;
            for k in 2..n - 1 {
                let pivot = 4.0 - upper[k - 1];
                upper[k] = 1.0 / pivot;
                rhs[k] = (rhs[k] - rhs[k - 1]) / pivot;
            }
            for k in (1..n - 2).rev() {
                rhs[k] -= upper[k] * rhs[k + 1];
            }
            for (k, v) in rhs.iter().enumerate().take(n - 1).skip(1) {
                self.coefficients[start + k * stride] = *v;
            }
        }
    }

    /// The first coefficient of the 4³ around `p` and, per axis, the four
    /// nodes' weights with their first and second derivatives; `None` where the
    /// spline's support at `p` leaves the grid.
    fn stencil(&self, p: &Vector3<f64>) -> Option<(usize, [[[f64; 3]; 4]; 3])> {
        let mut first = 0;
        let mut weights = [[[0.0; 3]; 4]; 3];
        let strides = [1, self.nodes[0], self.nodes[0] * self.nodes[1]];
        for a in 0..3 {
            let u = (p[a] - self.origin[a]) / self.spacing;
            if !(u >= 1.0 && u <= (self.nodes[a] - 2) as f64) {
                return None;
            }
            let cell = (u.floor() as usize).min(self.nodes[a] - 3);
            first += (cell - 1) * strides[a];
            weights[a] = basis(u - cell as f64, self.spacing);
        }
        Some((first, weights))
    }

    /// The spline's value at `p` alone (a fraction of [`Self::evaluate`]'s
    /// work), summed in the same order, so equal to its value bit for bit.
    pub fn value(&self, p: &Vector3<f64>) -> Option<f64> {
        let (first, weights) = self.stencil(p)?;
        Some(self.value_on(first, &weights).0)
    }

    /// The spline at `p`, or `None` where its support leaves the grid.
    pub fn evaluate(&self, p: &Vector3<f64>) -> Option<SplineValue> {
        self.evaluate_where(p, |_| true).map(|(value, derivatives)| {
            let SplineDerivatives { gradient, hessian } = derivatives.expect("asked for everywhere");
            SplineValue { value, gradient, hessian }
        })
    }

    /// The spline's value at `p` and, if `wanted(value)`, its gradient and
    /// Hessian, from one stencil (a limit query needs the derivatives only
    /// outside the boundary); `None` where the support leaves the grid.
    pub fn evaluate_where(
        &self,
        p: &Vector3<f64>,
        wanted: impl FnOnce(f64) -> bool,
    ) -> Option<(f64, Option<SplineDerivatives>)> {
        let (first, weights) = self.stencil(p)?;
        let (value, lines) = self.value_on(first, &weights);
        if !wanted(value) {
            return Some((value, None));
        }
        let (nx, nxy) = (self.nodes[0], self.nodes[0] * self.nodes[1]);
        let (mut gx, mut gy, mut gz) = (0.0, 0.0, 0.0);
        let (mut hxx, mut hxy, mut hxz, mut hyy, mut hyz, mut hzz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for (k, &[wz, dz, hz]) in weights[2].iter().enumerate() {
            for (j, &[wy, dy, hy]) in weights[1].iter().enumerate() {
                let row = first + k * nxy + j * nx;
                let line = |order: usize| {
                    self.coefficients[row..row + 4].iter().zip(&weights[0]).fold(0.0, |s, (c, w)| s + c * w[order])
                };
                let (s0, s1, s2) = (lines[4 * k + j], line(1), line(2));
                gx += s1 * wy * wz;
                gy += s0 * dy * wz;
                gz += s0 * wy * dz;
                hxx += s2 * wy * wz;
                hxy += s1 * dy * wz;
                hxz += s1 * wy * dz;
                hyy += s0 * hy * wz;
                hyz += s0 * dy * dz;
                hzz += s0 * wy * hz;
            }
        }
        let hessian = Matrix3::new(hxx, hxy, hxz, hxy, hyy, hyz, hxz, hyz, hzz);
        Some((value, Some(SplineDerivatives { gradient: Vector3::new(gx, gy, gz), hessian })))
    }

    /// The value on the stencil `(first, weights)`, and the 16 grid lines
    /// along x summed with the x weights (y, z order), which the derivatives reuse.
    fn value_on(&self, first: usize, weights: &[[[f64; 3]; 4]; 3]) -> (f64, [f64; 16]) {
        let (nx, nxy) = (self.nodes[0], self.nodes[0] * self.nodes[1]);
        let mut lines = [0.0; 16];
        let mut value = 0.0;
        for (k, &[wz, ..]) in weights[2].iter().enumerate() {
            for (j, &[wy, ..]) in weights[1].iter().enumerate() {
                let row = first + k * nxy + j * nx;
                let line = self.coefficients[row..row + 4].iter().zip(&weights[0]).fold(0.0, |s, (c, w)| s + c * w[0]);
                lines[4 * k + j] = line;
                value += line * wy * wz;
            }
        }
        (value, lines)
    }

    /// The largest `|spline − distance|` over the half-integer lattice points
    /// (edge midpoints, face and cell centres: where an interpolant departs
    /// most from its data) of the cells whose first node lies within `band` of
    /// the zero level set.
    pub fn departure(&self, band: f64, distance: impl Fn(&Vector3<f64>) -> f64) -> f64 {
        let mut worst: f64 = 0.0;
        for k in 1..self.nodes[2] - 2 {
            for j in 1..self.nodes[1] - 2 {
                for i in 1..self.nodes[0] - 2 {
                    let node = Vector3::new(i as f64, j as f64, k as f64);
                    // At a node the spline is its sample: compare it with the band.
                    let at_node = self.value(&(self.origin + node * self.spacing));
                    if at_node.is_none_or(|v| v.abs() > band) {
                        continue;
                    }
                    for offset in 1..8 {
                        let half = Vector3::new((offset & 1) as f64, ((offset >> 1) & 1) as f64, (offset >> 2) as f64);
                        let p = self.origin + (node + half * 0.5) * self.spacing;
                        if let Some(v) = self.value(&p) {
                            worst = worst.max((v - distance(&p)).abs());
                        }
                    }
                }
            }
        }
        worst
    }
}

/// Cubic B-spline weight of each of the four nodes around a point at fraction
/// `t` of its cell, with its first and second derivatives in space (cell size `h`).
fn basis(t: f64, h: f64) -> [[f64; 3]; 4] {
    let s = 1.0 - t;
    let (h1, h2) = (1.0 / h, 1.0 / (h * h));
    [
        [s * s * s / 6.0, -s * s / 2.0 * h1, s * h2],
        [(3.0 * t * t * t - 6.0 * t * t + 4.0) / 6.0, (3.0 * t * t - 4.0 * t) / 2.0 * h1, (3.0 * t - 2.0) * h2],
        [
            (-3.0 * t * t * t + 3.0 * t * t + 3.0 * t + 1.0) / 6.0,
            (-3.0 * t * t + 2.0 * t + 1.0) / 2.0 * h1,
            (1.0 - 3.0 * t) * h2,
        ],
        [t * t * t / 6.0, t * t / 2.0 * h1, t * h2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quadratic(p: &Vector3<f64>) -> f64 {
        0.3 + p.x - 2.0 * p.y + 0.5 * p.z + p.x * p.x - p.x * p.y + 0.25 * p.z * p.z
    }

    #[test]
    fn interpolates_its_samples_and_reproduces_linear_functions() {
        let (lo, hi) = (Vector3::new(-1.0, -0.5, 0.0), Vector3::new(1.0, 0.5, 0.4));
        let linear = |p: &Vector3<f64>| 0.3 + p.x - 2.0 * p.y + 0.5 * p.z;
        let spline = SmoothDistance::new(lo, hi, 10, linear);
        for p in [Vector3::new(0.13, -0.21, 0.33), Vector3::new(-0.99, 0.49, 0.01), Vector3::new(0.5, 0.0, 0.2)] {
            let s = spline.evaluate(&p).unwrap();
            assert!((s.value - linear(&p)).abs() < 1e-12, "{p:?}");
            assert_eq!(spline.value(&p).unwrap(), s.value);
            assert!((s.gradient - Vector3::new(1.0, -2.0, 0.5)).norm() < 1e-11);
            assert!(s.hessian.norm() < 1e-9);
        }
        let spline = SmoothDistance::new(lo, hi, 10, quadratic);
        // At the nodes (multiples of 0.2 from lo − h), exactly the samples.
        for p in [Vector3::new(-0.8, -0.3, 0.2), Vector3::new(0.4, 0.1, 0.0)] {
            assert!((spline.evaluate(&p).unwrap().value - quadratic(&p)).abs() < 1e-12, "{p:?}");
        }
        assert!(spline.evaluate(&Vector3::new(1.5, 0.0, 0.0)).is_none());
    }

    #[test]
    fn gradient_and_hessian_match_finite_differences() {
        let wavy = |p: &Vector3<f64>| (3.0 * p.x).sin() * (2.0 * p.y).cos() + p.z * p.z * p.x;
        let spline = SmoothDistance::new(Vector3::repeat(-1.0), Vector3::repeat(1.0), 12, wavy);
        for p in [Vector3::new(0.13, -0.21, 0.33), Vector3::new(-0.52, 0.77, -0.05), Vector3::new(0.0, 1.0 / 6.0, 0.5)]
        {
            let s = spline.evaluate(&p).unwrap();
            let h = 1e-6;
            for a in 0..3 {
                let e = Vector3::ith(a, h);
                let (plus, minus) = (spline.evaluate(&(p + e)).unwrap(), spline.evaluate(&(p - e)).unwrap());
                assert!(((plus.value - minus.value) / (2.0 * h) - s.gradient[a]).abs() < 1e-7, "{p:?} {a}");
                let column = (plus.gradient - minus.gradient) / (2.0 * h);
                assert!((column - s.hessian.column(a)).norm() < 1e-6 * s.hessian.norm().max(1.0), "{p:?} {a}");
            }
            // Close to the function it interpolates (cells of 1/6).
            assert!((s.value - wavy(&p)).abs() < 2e-2, "{p:?}");
        }
    }
}
