//! The barrier potential of one contact primitive pair, as summed by the contact
//! assembly (Li et al. 2020, eq. 5 with the mollifier of §4.3; the thickness offset
//! of Li et al. 2021, "Codimensional IPC", §4).
//!
//! With d² the pair's squared distance, the offset quantities are
//! s = d² − d_min² and ŝ = (d_min + d̂)² − d_min², so the barrier acts exactly when
//! d < d_min + d̂, and E = κ · m(x) · b(s, ŝ) with m = 1 for point–triangle pairs.

use super::barrier::{barrier, barrier_first_derivative, barrier_second_derivative};
use super::distance::{
    edge_edge_distance, edge_edge_distance_gradient, edge_edge_distance_hessian, edge_edge_distance_type,
    point_triangle_distance, point_triangle_distance_gradient, point_triangle_distance_hessian,
    point_triangle_distance_type, EdgeEdgeDistanceType, PointTriangleDistanceType,
};
use super::mollifier::{edge_edge_mollifier, edge_edge_mollifier_derivatives};
use super::psd::project_pair_hessian_to_psd;
use nalgebra::{SMatrix, SVector, Vector3};

/// The kind of primitive pair, fixing the meaning of the four points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PairKind {
    /// `x = [p, t0, t1, t2]`: a vertex against a triangle.
    PointTriangle,
    /// `x = [ea0, ea1, eb0, eb1]`: two edges, with the mollifier threshold ε (mm⁴)
    /// from [`super::mollifier::edge_edge_mollifier_threshold`] on rest positions;
    /// ε ≤ 0 disables the mollifier.
    EdgeEdge {
        /// Mollifier threshold ε (mm⁴); ε ≤ 0 disables the mollifier.
        mollifier_eps: f64,
    },
}

/// Energy (N·mm), gradient (N) and Hessian (N/mm) of one pair with respect to its
/// four points in world space, in the order of [`PairKind`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairEvaluation {
    /// E (N·mm).
    pub energy: f64,
    /// ∇E over the four points, three coordinates each (N).
    pub gradient: SVector<f64, 12>,
    /// ∇²E (N/mm), symmetric.
    pub hessian: SMatrix<f64, 12, 12>,
}

/// Why barrier parameters are unusable.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BarrierParameterError {
    #[error("minimum distance d_min must be finite and ≥ 0 mm, got {0}")]
    /// `d_min` (mm) is negative or not finite.
    MinimumDistance(f64),
    #[error("activation distance d_hat must be finite and > 0 mm, got {0}")]
    /// `d_hat` (mm) is not positive or not finite.
    ActivationDistance(f64),
    #[error("barrier stiffness kappa must be finite and > 0, got {0}")]
    /// `kappa` is not positive or not finite.
    Stiffness(f64),
}

/// Checks the parameters of [`pair_potential`] once, before assembling many pairs:
/// `d_min ≥ 0`, `d_hat > 0`, `kappa > 0`, all finite.
pub fn validate_barrier_parameters(d_min: f64, d_hat: f64, kappa: f64) -> Result<(), BarrierParameterError> {
    if !(d_min.is_finite() && d_min >= 0.0) {
        return Err(BarrierParameterError::MinimumDistance(d_min));
    }
    if !(d_hat.is_finite() && d_hat > 0.0) {
        return Err(BarrierParameterError::ActivationDistance(d_hat));
    }
    if !(kappa.is_finite() && kappa > 0.0) {
        return Err(BarrierParameterError::Stiffness(kappa));
    }
    Ok(())
}

/// The closest-feature type of a pair, chosen once per evaluation and passed down.
#[derive(Clone, Copy)]
enum PairDistanceType {
    PointTriangle(PointTriangleDistanceType),
    EdgeEdge(EdgeEdgeDistanceType),
}

impl PairDistanceType {
    fn of(kind: &PairKind, x: &[Vector3<f64>; 4]) -> Self {
        let [a, b, c, d] = x;
        match kind {
            PairKind::PointTriangle => Self::PointTriangle(point_triangle_distance_type(a, b, c, d)),
            PairKind::EdgeEdge { .. } => Self::EdgeEdge(edge_edge_distance_type(a, b, c, d)),
        }
    }

    fn distance(self, x: &[Vector3<f64>; 4]) -> f64 {
        let [a, b, c, d] = x;
        match self {
            Self::PointTriangle(ty) => point_triangle_distance(a, b, c, d, ty),
            Self::EdgeEdge(ty) => edge_edge_distance(a, b, c, d, ty),
        }
    }

    fn gradient_and_hessian(self, x: &[Vector3<f64>; 4]) -> (SVector<f64, 12>, SMatrix<f64, 12, 12>) {
        let [a, b, c, d] = x;
        match self {
            Self::PointTriangle(ty) => {
                (point_triangle_distance_gradient(a, b, c, d, ty), point_triangle_distance_hessian(a, b, c, d, ty))
            }
            Self::EdgeEdge(ty) => {
                (edge_edge_distance_gradient(a, b, c, d, ty), edge_edge_distance_hessian(a, b, c, d, ty))
            }
        }
    }
}

/// The squared distance (mm²) of the pair's closest features: the point–triangle
/// or segment–segment distance, for minimum-distance reports and activity tests.
pub fn pair_distance_squared(kind: &PairKind, x: &[Vector3<f64>; 4]) -> f64 {
    PairDistanceType::of(kind, x).distance(x)
}

/// The pair's closest-feature type and its offset squared distance s = d² − d_min²
/// against ŝ = (d_min + d̂)² − d_min², or `None` when the pair is inactive (s ≥ ŝ).
fn barrier_argument(
    kind: &PairKind,
    x: &[Vector3<f64>; 4],
    d_min: f64,
    d_hat: f64,
) -> Option<(PairDistanceType, f64, f64)> {
    let d_min_squared = d_min * d_min;
    let s_hat = (d_min + d_hat) * (d_min + d_hat) - d_min_squared;
    let ty = PairDistanceType::of(kind, x);
    let s = ty.distance(x) - d_min_squared;
    (s < s_hat).then_some((ty, s, s_hat))
}

/// The energy of [`pair_potential`] alone, for line searches: `None` when the pair is
/// inactive, +∞ at or inside its minimum distance. Equal to `pair_potential`'s energy bit
/// for bit, without the distance derivatives and the Hessian's projection.
pub fn pair_energy(kind: &PairKind, x: &[Vector3<f64>; 4], d_min: f64, d_hat: f64, kappa: f64) -> Option<f64> {
    let (_, s, s_hat) = barrier_argument(kind, x, d_min, d_hat)?;
    if s <= 0.0 {
        return Some(f64::INFINITY);
    }
    let mut energy = barrier(s, s_hat);
    if let PairKind::EdgeEdge { mollifier_eps } = *kind {
        // m = 1 outside the mollifier's reach, where multiplying changes nothing.
        let [a0, a1, b0, b1] = x;
        energy *= edge_edge_mollifier(a0, a1, b0, b1, mollifier_eps);
    }
    Some(energy * kappa)
}

/// The barrier potential E = κ · m(x) · b(d² − d_min², (d_min + d̂)² − d_min²) of
/// one pair, `x = [p, t0, t1, t2]` or `[ea0, ea1, eb0, eb1]` in world space (mm).
///
/// Returns `None` when the pair is inactive (d ≥ d_min + d̂). When the pair is at
/// or inside its minimum distance (d ≤ d_min) the state is infeasible: the energy
/// is +∞ and the derivatives are zero, so a line search rejects the state. With
/// `project_hessian_to_psd` the Hessian is replaced by its nearest PSD matrix.
/// Parameters are assumed valid (see [`validate_barrier_parameters`]): d_min and
/// d̂ in mm, κ in N/mm³ (b has units of mm⁴). Non-finite positions give a
/// non-finite evaluation.
pub fn pair_potential(
    kind: &PairKind,
    x: &[Vector3<f64>; 4],
    d_min: f64,
    d_hat: f64,
    kappa: f64,
    project_hessian_to_psd: bool,
) -> Option<PairEvaluation> {
    let (ty, s, s_hat) = barrier_argument(kind, x, d_min, d_hat)?;
    if s <= 0.0 {
        return Some(PairEvaluation { energy: f64::INFINITY, gradient: SVector::zeros(), hessian: SMatrix::zeros() });
    }
    let (distance_gradient, distance_hessian) = ty.gradient_and_hessian(x);
    let (b, db, d2b) = (barrier(s, s_hat), barrier_first_derivative(s, s_hat), barrier_second_derivative(s, s_hat));
    // Barrier of s(x): ∇b = b′∇s, ∇²b = b″∇s∇sᵀ + b′∇²s, with ∇s = ∇d², ∇²s = ∇²d².
    let mut energy = b;
    let mut gradient = db * distance_gradient;
    let mut hessian = d2b * distance_gradient * distance_gradient.transpose() + db * distance_hessian;
    if let PairKind::EdgeEdge { mollifier_eps } = *kind {
        let [a0, a1, b0, b1] = x;
        if let Some((m, dm, d2m)) = edge_edge_mollifier_derivatives(a0, a1, b0, b1, mollifier_eps) {
            // Product rule for m·b (Li et al. 2020, §4.3).
            let cross = dm * gradient.transpose();
            hessian = m * hessian + cross + cross.transpose() + b * d2m;
            gradient = m * gradient + b * dm;
            energy *= m;
        }
    }
    energy *= kappa;
    gradient *= kappa;
    hessian *= kappa;
    if project_hessian_to_psd {
        hessian = project_pair_hessian_to_psd(&hessian);
    }
    Some(PairEvaluation { energy, gradient, hessian })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::mollifier::{edge_edge_cross_squared_norm, edge_edge_mollifier_threshold};
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, pack, unpack, Rng};

    const D_HAT: f64 = 0.4;
    const KAPPA: f64 = 3.0;

    /// Checks gradient and Hessian of the unprojected potential by central differences.
    fn assert_derivatives_match(kind: &PairKind, x: &[Vector3<f64>; 4], d_min: f64) {
        let evaluate = |q: &SVector<f64, 12>| pair_potential(kind, &unpack(q), d_min, D_HAT, KAPPA, false);
        let q = pack(x);
        let evaluation = evaluate(&q).expect("test pair must be active");
        assert!(evaluation.energy.is_finite() && evaluation.energy > 0.0);
        let energy = |q: &SVector<f64, 12>| evaluate(q).map_or(0.0, |e| e.energy);
        let gradient = |q: &SVector<f64, 12>| evaluate(q).map_or(SVector::zeros(), |e| e.gradient);
        let h = 1e-7;
        assert_close(&evaluation.gradient, &fd_gradient(energy, &q, h), 1e-5, &format!("{kind:?} gradient"));
        assert_close(&evaluation.hessian, &fd_hessian(gradient, &q, h), 1e-5, &format!("{kind:?} hessian"));
    }

    /// Random active point–triangle pairs: p within d_min + d̂ of the triangle.
    fn active_point_triangle(rng: &mut Rng, d_min: f64) -> [Vector3<f64>; 4] {
        loop {
            let [_, t0, t1, t2] = rng.points(-1.0, 1.0);
            let p = (t0 + t1 + t2) / 3.0 + rng.vector(-0.8, 0.8);
            let x = [p, t0, t1, t2];
            let d = pair_distance_squared(&PairKind::PointTriangle, &x).sqrt();
            if d > d_min + 0.05 * D_HAT && d < d_min + 0.95 * D_HAT {
                return x;
            }
        }
    }

    /// Random active edge pairs; `nearly_parallel` makes the mollifier active.
    fn active_edge_edge(rng: &mut Rng, d_min: f64, nearly_parallel: bool) -> (PairKind, [Vector3<f64>; 4]) {
        loop {
            let [ea0, ea1, mut eb0, mut eb1] = rng.points(-1.0, 1.0);
            if nearly_parallel {
                eb0 = (ea0 + ea1) / 2.0 + rng.vector(-0.5, 0.5);
                eb1 = eb0 + (ea1 - ea0) * rng.uniform(0.5, 1.2) + (ea1 - ea0).norm() * rng.vector(-0.01, 0.01);
            }
            let eps = edge_edge_mollifier_threshold(&ea0, &ea1, &eb0, &eb1);
            let kind = PairKind::EdgeEdge { mollifier_eps: eps };
            let x = [ea0, ea1, eb0, eb1];
            let d = pair_distance_squared(&kind, &x).sqrt();
            let mollified = edge_edge_cross_squared_norm(&ea0, &ea1, &eb0, &eb1) < eps;
            if d > d_min + 0.05 * D_HAT && d < d_min + 0.95 * D_HAT && mollified == nearly_parallel {
                return (kind, x);
            }
        }
    }

    #[test]
    fn point_triangle_derivatives_match_finite_differences() {
        let mut rng = Rng::new(51);
        for d_min in [0.0, 0.3] {
            for _ in 0..30 {
                let x = active_point_triangle(&mut rng, d_min);
                assert_derivatives_match(&PairKind::PointTriangle, &x, d_min);
            }
        }
    }

    #[test]
    fn edge_edge_derivatives_match_with_mollifier_active_and_inactive() {
        let mut rng = Rng::new(52);
        for d_min in [0.0, 0.3] {
            for nearly_parallel in [false, true] {
                for _ in 0..30 {
                    let (kind, x) = active_edge_edge(&mut rng, d_min, nearly_parallel);
                    assert_derivatives_match(&kind, &x, d_min);
                }
            }
        }
    }

    #[test]
    fn activity_follows_the_offset_distance() {
        // A point above the unit triangle's interior at height z: d = z.
        let triangle = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0)];
        let at = |z: f64| [Vector3::new(0.2, 0.2, z), triangle[0], triangle[1], triangle[2]];
        let (d_min, kind) = (0.3, PairKind::PointTriangle);
        assert!(pair_potential(&kind, &at(d_min + D_HAT + 1e-9), d_min, D_HAT, KAPPA, false).is_none());
        let inside = pair_potential(&kind, &at(d_min + 0.5 * D_HAT), d_min, D_HAT, KAPPA, false).unwrap();
        // E = κ b(s, ŝ) with s = z² − d_min², ŝ = (d_min + d̂)² − d_min².
        let (s, s_hat) = ((d_min + 0.5 * D_HAT).powi(2) - d_min * d_min, (d_min + D_HAT).powi(2) - d_min * d_min);
        assert!((inside.energy - KAPPA * barrier(s, s_hat)).abs() < 1e-12);
        assert!(inside.gradient[2] < 0.0, "the barrier pushes the point up");
        let touching = pair_potential(&kind, &at(d_min), d_min, D_HAT, KAPPA, false).unwrap();
        assert_eq!(touching.energy, f64::INFINITY);
    }

    #[test]
    fn energy_alone_equals_the_full_evaluation_bit_for_bit() {
        let mut rng = Rng::new(55);
        for d_min in [0.0, 0.3] {
            let mut pairs = vec![];
            for _ in 0..20 {
                pairs.push((PairKind::PointTriangle, active_point_triangle(&mut rng, d_min)));
                pairs.push(active_edge_edge(&mut rng, d_min, false));
                pairs.push(active_edge_edge(&mut rng, d_min, true));
            }
            for (kind, x) in pairs {
                let full = pair_potential(&kind, &x, d_min, D_HAT, KAPPA, true).unwrap().energy;
                assert_eq!(pair_energy(&kind, &x, d_min, D_HAT, KAPPA), Some(full), "{kind:?}");
                // The point (or edge a) moved beyond reach: inactive for both.
                let first = if kind == PairKind::PointTriangle { 1 } else { 2 };
                let apart: [Vector3<f64>; 4] =
                    std::array::from_fn(|i| if i < first { x[i] + Vector3::new(0.0, 0.0, 10.0) } else { x[i] });
                assert_eq!(pair_energy(&kind, &apart, d_min, D_HAT, KAPPA), None);
                assert!(pair_potential(&kind, &apart, d_min, D_HAT, KAPPA, true).is_none());
            }
        }
        let triangle = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0)];
        let touching = [Vector3::new(0.2, 0.2, 0.3), triangle[0], triangle[1], triangle[2]];
        assert_eq!(pair_energy(&PairKind::PointTriangle, &touching, 0.3, D_HAT, KAPPA), Some(f64::INFINITY));
    }

    #[test]
    fn projected_hessian_is_psd() {
        let mut rng = Rng::new(53);
        for _ in 0..20 {
            let (kind, x) = active_edge_edge(&mut rng, 0.1, true);
            let evaluation = pair_potential(&kind, &x, 0.1, D_HAT, KAPPA, true).unwrap();
            let smallest = evaluation.hessian.symmetric_eigenvalues().min();
            assert!(smallest > -1e-9 * evaluation.hessian.norm(), "eigenvalue {smallest}");
        }
    }

    #[test]
    fn invalid_parameters_are_named() {
        assert_eq!(validate_barrier_parameters(0.1, 0.01, 1.0), Ok(()));
        assert_eq!(validate_barrier_parameters(-0.1, 0.01, 1.0), Err(BarrierParameterError::MinimumDistance(-0.1)));
        assert_eq!(validate_barrier_parameters(0.1, 0.0, 1.0), Err(BarrierParameterError::ActivationDistance(0.0)));
        assert!(matches!(validate_barrier_parameters(0.1, 0.01, f64::NAN), Err(BarrierParameterError::Stiffness(_))));
    }

    /// CPU time of this thread (ns) from Linux's schedstat, so that timings are not
    /// inflated by other processes; wall-clock time elsewhere.
    fn thread_cpu_nanoseconds(wall: &std::time::Instant) -> f64 {
        std::fs::read_to_string("/proc/thread-self/schedstat")
            .ok()
            .and_then(|text| text.split_whitespace().next()?.parse::<f64>().ok())
            .unwrap_or_else(|| wall.elapsed().as_nanos() as f64)
    }

    /// Timing of energy + gradient + Hessian per active pair (run with `--ignored --nocapture`).
    #[test]
    #[ignore]
    fn time_per_pair() {
        let mut rng = Rng::new(54);
        let point_triangle: Vec<_> =
            (0..1000).map(|_| (PairKind::PointTriangle, active_point_triangle(&mut rng, 0.1))).collect();
        let edge_edge: Vec<_> = (0..1000).map(|_| active_edge_edge(&mut rng, 0.1, false)).collect();
        let mollified: Vec<_> = (0..1000).map(|_| active_edge_edge(&mut rng, 0.1, true)).collect();
        for (name, pairs) in
            [("point-triangle", &point_triangle), ("edge-edge", &edge_edge), ("edge-edge mollified", &mollified)]
        {
            for project in [false, true] {
                let rounds = 200;
                let wall = std::time::Instant::now();
                let start = thread_cpu_nanoseconds(&wall);
                let mut sum = 0.0;
                for _ in 0..rounds {
                    for (kind, x) in pairs.iter() {
                        let evaluation =
                            pair_potential(kind, std::hint::black_box(x), 0.1, D_HAT, KAPPA, project).unwrap();
                        sum += evaluation.energy + evaluation.hessian[(0, 0)];
                    }
                }
                let nanoseconds = (thread_cpu_nanoseconds(&wall) - start) / (rounds * pairs.len()) as f64;
                println!("{name:>20} psd={project:<5}: {nanoseconds:8.1} ns/pair (checksum {sum:e})");
            }
        }
    }
}
