//! Finite-difference checks of the whole model's gradient and Hessian.

use crate::shell::energy::dihedral::dihedral_angle_gradient;
use crate::shell::energy::model::{ShellMaterial, ShellModel};
use crate::shell::limits::boundary_shapes::box_mesh;
use crate::shell::limits::material_limits::MaterialLimits;
use crate::shell::limits::strain_boundary::StrainBoundary;
use crate::shell::mesh::sheet::SheetMesh;
use nalgebra::{DMatrix, Vector3};

/// Box limits with half-extents `stretch` (Green strain) and `bend_per_mm` (1/mm).
fn limits(stretch: Vector3<f64>, bend_per_mm: Vector3<f64>) -> MaterialLimits {
    MaterialLimits {
        stretch: StrainBoundary::stretch_from_mesh(&box_mesh(-stretch, stretch)).unwrap(),
        bend: StrainBoundary::bending_from_mesh_per_mm(&box_mesh(-bend_per_mm, bend_per_mm)).unwrap(),
    }
}

fn model(stretch: Vector3<f64>, bend_per_mm: Vector3<f64>) -> ShellModel {
    let sheet = SheetMesh::rectangle(0.02, 0.015, 3, 2).unwrap();
    let material = ShellMaterial { penalty_stiffness: 1e-3, frame_angle: 0.35, ..ShellMaterial::default() };
    ShellModel::new(sheet, material, limits(stretch, bend_per_mm)).unwrap()
}

/// A stretched (tension everywhere) and curved configuration.
fn deformed(model: &ShellModel, stretch: f64, bend: f64) -> Vec<Vector3<f64>> {
    model
        .sheet
        .nodes
        .iter()
        .map(|p| {
            Vector3::new(
                stretch * p.x + 0.1 * p.y,
                1.05 * stretch * p.y,
                bend * (p.x * p.x + 0.3 * p.x * p.y + 0.5 * p.y * p.y),
            )
        })
        .collect()
}

fn perturb(x: &[Vector3<f64>], k: usize, h: f64) -> Vec<Vector3<f64>> {
    let mut y = x.to_vec();
    y[k / 3][k % 3] += h;
    y
}

/// −Σ_e m_e ∇²θ_e: the term the Gauss–Newton bending Hessian leaves out, with
/// ∇²θ_e by central differences of the (separately checked) angle gradient.
fn dropped_bending_term(model: &ShellModel, x: &[Vector3<f64>], moments: &[f64]) -> DMatrix<f64> {
    let n = x.len();
    let mut out = DMatrix::zeros(3 * n, 3 * n);
    let h = 1e-7;
    for (hinge, moment) in model.topology.hinges.iter().zip(moments) {
        let corners = hinge.nodes.map(|i| x[i]);
        for k in 0..12 {
            let (mut plus, mut minus) = (corners, corners);
            plus[k / 3][k % 3] += h;
            minus[k / 3][k % 3] -= h;
            let column = (dihedral_angle_gradient(&plus).unwrap().gradient
                - dihedral_angle_gradient(&minus).unwrap().gradient)
                / (2.0 * h);
            for r in 0..12 {
                out[(3 * hinge.nodes[r / 3] + r % 3, 3 * hinge.nodes[k / 3] + k % 3)] -= moment * column[r];
            }
        }
    }
    out
}

/// ∂E/∂θ_e for every hinge, summed over its two triangles through κ = Wθ.
fn hinge_moments(model: &ShellModel, x: &[Vector3<f64>]) -> Vec<f64> {
    let regularizer = crate::shell::energy::regularizer::Regularizer {
        young: model.material.young,
        poisson: model.material.poisson,
        thickness: model.material.thickness,
    };
    let k = crate::shell::limits::units::penalty_stiffness_si(model.material.penalty_stiffness);
    let states = model.triangle_states(x);
    let mut moments = vec![0.0; model.topology.hinges.len()];
    for (t, rest) in model.rest.iter().enumerate() {
        let kappa = states.curvature[t];
        let pen = crate::shell::energy::penalty::limit_penalty(&model.limits.bend, k, &kappa);
        let g =
            rest.curvature_weights.transpose() * (regularizer.bending().evaluate(&kappa).1 + pen.gradient) * rest.area;
        for i in 0..3 {
            if let Some(h) = model.topology.triangle_hinges[t][i] {
                moments[h] += g[i];
            }
        }
    }
    moments
}

fn check(model: &ShellModel, x: &[Vector3<f64>]) {
    let n = x.len();
    let mut hessian = DMatrix::zeros(3 * n, 3 * n);
    let (energy, gradient) = model.energy_gradient(x, Some(&mut hessian)).unwrap();
    assert!((energy - model.energy(x)).abs() <= 1e-12 * energy.abs());
    let scale_g = gradient.iter().map(|g| g.abs().max()).fold(0.0, f64::max);
    let h = 1e-7;
    let mut fd_hessian = DMatrix::zeros(3 * n, 3 * n);
    for k in 0..3 * n {
        let (plus, minus) = (perturb(x, k, h), perturb(x, k, -h));
        let fd = (model.energy(&plus) - model.energy(&minus)) / (2.0 * h);
        assert!(
            (fd - gradient[k / 3][k % 3]).abs() < 1e-6 * scale_g,
            "gradient {k}: {fd} vs {}",
            gradient[k / 3][k % 3]
        );
        let gp = model.energy_gradient(&plus, None).unwrap().1;
        let gm = model.energy_gradient(&minus, None).unwrap().1;
        for r in 0..3 * n {
            fd_hessian[(r, k)] = (gp[r / 3][r % 3] - gm[r / 3][r % 3]) / (2.0 * h);
        }
    }
    let expected = &fd_hessian + dropped_bending_term(model, x, &hinge_moments(model, x));
    let scale_h = hessian.abs().max();
    let error = (&hessian - &expected).abs().max();
    assert!(error < 1e-4 * scale_h, "Hessian error {error} vs scale {scale_h}");
    assert!(hessian.clone().symmetric_eigen().eigenvalues.min() > -1e-9 * scale_h);
}

#[test]
fn regularizer_gradient_and_hessian_match_finite_differences() {
    // Limits far away: only the membrane and bending regularizers act.
    let m = model(Vector3::repeat(10.0), Vector3::repeat(10.0));
    check(&m, &deformed(&m, 1.08, 20.0));
}

#[test]
fn penalty_gradient_and_hessian_match_finite_differences() {
    // Limits tight in one direction only: every strain point (and some curvature
    // points) lies outside its box.
    let m = model(Vector3::new(0.02, 1.0, 1.0), Vector3::new(0.005, 1.0, 1.0));
    let x = deformed(&m, 1.1, 30.0);
    let states = m.triangle_states(&x);
    assert!(states.stretch_distance.iter().all(|d| *d > 0.0));
    assert!(states.bend_distance.iter().any(|d| *d > 0.0));
    check(&m, &x);
}

/// The bench limits, or their splines (32 cells) if `spline`.
fn ellipsoid_limits(spline: bool) -> MaterialLimits {
    let limits = crate::shell::fixtures::synthetic_limits().unwrap();
    if !spline {
        return limits;
    }
    limits.smoothed(32).0
}

#[test]
fn disk_with_ellipsoid_limits_matches_finite_differences() {
    disk_with_ellipsoid_limits(false);
}

#[test]
fn disk_with_spline_limits_matches_finite_differences() {
    disk_with_ellipsoid_limits(true);
}

/// The 14 mm disk with the bench limits (or their splines), domed and
/// stretched far outside both boundaries in places (edges and vertices of
/// their meshes; beyond the splines' boxes and within them).
fn domed_disk(spline: bool) -> (ShellModel, Vec<Vector3<f64>>) {
    let sheet = SheetMesh::disk(0.014, 3).unwrap();
    let material = ShellMaterial { penalty_stiffness: 1e-2, ..ShellMaterial::default() };
    let m = ShellModel::new(sheet, material, ellipsoid_limits(spline)).unwrap();
    let x: Vec<_> = m
        .sheet
        .nodes
        .iter()
        .map(|p| {
            let r2 = (p.x * p.x + p.y * p.y) / 0.014_f64.powi(2);
            Vector3::new(p.x * 1.02, p.y * 0.99, -0.006 * (1.0 - r2).powi(2))
        })
        .collect();
    (m, x)
}

fn disk_with_ellipsoid_limits(spline: bool) {
    let (m, x) = domed_disk(spline);
    let states = m.triangle_states(&x);
    let outside = |d: &[f64]| d.iter().filter(|d| **d > 0.0).count();
    assert!(outside(&states.stretch_distance) > 10 && outside(&states.bend_distance) > 10);
    check(&m, &x);
}

#[test]
fn recorded_limit_queries_give_the_fresh_evaluation_bit_for_bit() {
    // Both penalties active in places, so the reused queries carry gradients
    // and Hessians, not only inside bounds.
    let m = model(Vector3::new(0.02, 1.0, 1.0), Vector3::new(0.005, 1.0, 1.0));
    let x = deformed(&m, 1.1, 30.0);
    let n = x.len();
    let mut record = crate::shell::limits::queries::LimitQueries::default();
    assert_eq!(m.energy_recording(&x, &mut record), m.energy(&x));
    assert!(record.holds(&x, m.sheet.triangles.len()));
    let (mut fresh, mut reused) = (DMatrix::zeros(3 * n, 3 * n), DMatrix::zeros(3 * n, 3 * n));
    let plain = m.energy_gradient(&x, Some(&mut fresh)).unwrap();
    let again = m.energy_gradient_reusing(&x, Some(&record), Some(&mut reused)).unwrap();
    assert_eq!(plain, again);
    assert_eq!(fresh, reused);
    // A record of other positions is not used: the result is the fresh one at the new point.
    let y = deformed(&m, 1.12, 25.0);
    assert!(!record.holds(&y, m.sheet.triangles.len()));
    assert_eq!(m.energy_gradient_reusing(&y, Some(&record), None).unwrap(), m.energy_gradient(&y, None).unwrap());
    assert_ne!(m.energy_gradient(&y, None).unwrap(), plain);
}

/// `limit_depth` gives the penalty's normalized distance, and its node
/// gradient matches central differences of it, for both limits of the spline
/// disk (points inside and outside, near and far from the boundaries).
#[test]
fn limit_depth_gradients_match_finite_differences() {
    use crate::shell::energy::model::Limit;
    let (m, x) = domed_disk(true);
    let (mut inside, mut outside) = (0, 0);
    for t in 0..m.sheet.triangles.len() {
        for (limit, boundary) in [(Limit::Stretch, &m.limits.stretch), (Limit::Bend, &m.limits.bend)] {
            let at = m.limit_depth(&x, t, limit).unwrap();
            if at.depth > 0.0 {
                outside += 1
            } else {
                inside += 1
            }
            let scale = at.nodes.iter().fold(0.0_f64, |s, (_, g)| s.max(g.abs().max()));
            for (node, gradient) in &at.nodes {
                for k in 0..3 {
                    let h = 1e-7;
                    let depth =
                        |sign: f64| m.limit_depth(&perturb(&x, 3 * node + k, sign * h), t, limit).unwrap().depth;
                    let fd = (depth(1.0) - depth(-1.0)) / (2.0 * h);
                    assert!(
                        (fd - gradient[k]).abs() <= 1e-5 * scale,
                        "t{t} {limit:?} node {node}/{k}: {fd} {}",
                        gradient[k]
                    );
                }
            }
            assert!(boundary.is_smoothed());
            assert_eq!(at.weight, m.rest[t].area * crate::shell::limits::units::penalty_stiffness_si(1e-2));
        }
    }
    assert!(inside > 10 && outside > 10, "inside {inside}, outside {outside}");
}
