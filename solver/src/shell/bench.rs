//! Benchmarks of the macro-scale solver (called from ignored tests that print
//! their figures, and usable from a command line): the paper's 217-node disk
//! under a 0.5 N point load (Fig. 9), 2,500- and 10,000-node sheets, and one
//! Newton solve of a large sheet in double against mixed precision.

use crate::shell::energy::model::{ShellMaterial, ShellModel};
use crate::shell::limits::boundary_shapes::ellipsoid_mesh;
use crate::shell::limits::material_limits::MaterialLimits;
use crate::shell::limits::strain_boundary::StrainBoundary;
use crate::shell::linalg::sparse_system::SparseSystem;
use crate::shell::mesh::sheet::SheetMesh;
use crate::shell::scenario::{
    run_scenario, ClampSpec, LimitDistance, MaterialSource, PointLoadSpec, PreparedScenario, RegularizerSpec,
    RunReport, Scenario, SheetSpec, SolveSpec,
};
use crate::shell::ShellError;
use nalgebra::Vector3;

/// Synthetic chainmail-like limits (not a characterized material): stretch
/// ellipsoid with Green strain from −0.25 to +0.11 along both axes and ±0.1
/// shear; bending ellipsoid of ±0.05 /mm (20 mm radius) and ±0.03 /mm twist.
pub fn synthetic_limits() -> Result<MaterialLimits, ShellError> {
    Ok(MaterialLimits {
        stretch: StrainBoundary::stretch_from_mesh(&ellipsoid_mesh(
            Vector3::new(-0.07, -0.07, 0.0),
            Vector3::new(0.18, 0.18, 0.1),
            4,
        ))?,
        bend: StrainBoundary::bending_from_mesh_per_mm(&ellipsoid_mesh(
            Vector3::zeros(),
            Vector3::new(0.05, 0.05, 0.03),
            4,
        ))?,
    })
}

/// The spline limit distance the benchmarks compare with the mesh distance:
/// 32 cells along a boundary's longest side (both synthetic boundaries are
/// built in about 0.15 s and depart from their meshes by about 10⁻³ of their
/// diagonals).
pub const BENCH_SPLINE: LimitDistance = LimitDistance::Spline { cells: 32 };

fn point_load_scenario(sheet: SheetSpec, limit_distance: LimitDistance) -> Scenario {
    Scenario {
        sheet,
        material: MaterialSource::Files { stretch: "synthetic".into(), bend: "synthetic".into() },
        frame_angle_deg: 0.0,
        regularizer: RegularizerSpec::default(),
        gravity: Some([0.0, 0.0, -9.81]),
        point_loads: vec![PointLoadSpec { position: [0.0, 0.0], force: [0.0, 0.0, -0.5] }],
        clamps: vec![ClampSpec::Boundary],
        upside_down: false,
        limit_distance,
        solve: SolveSpec::Static { max_iterations: 500 },
    }
}

/// The 217-node, 384-face disk of `radius` (m), rim clamped, 0.5 N downward at
/// its centre plus gravity, solved to static equilibrium with synthetic limits
/// measured by `limit_distance`.
pub fn bench_point_load_disk(radius: f64, limit_distance: LimitDistance) -> Result<RunReport, ShellError> {
    let scenario = point_load_scenario(SheetSpec::Disk { radius, rings: 8 }, limit_distance);
    let sheet = SheetMesh::disk(radius, 8)?;
    let prepared = PreparedScenario { scenario, sheet, limits: synthetic_limits()? };
    Ok(run_scenario(&prepared, |_, _| {})?.report)
}

/// A `side × side` (m) square sheet of `n × n` nodes (n = 100: 10,000 nodes),
/// rim clamped, 0.5 N at its centre plus gravity, solved to static equilibrium.
pub fn bench_large_sheet(side: f64, n: usize, limit_distance: LimitDistance) -> Result<RunReport, ShellError> {
    let cells = n.saturating_sub(1).max(1);
    let scenario =
        point_load_scenario(SheetSpec::Rectangle { width: side, height: side, nx: cells, ny: cells }, limit_distance);
    let sheet = SheetMesh::rectangle(side, side, cells, cells)?;
    let prepared = PreparedScenario { scenario, sheet, limits: synthetic_limits()? };
    Ok(run_scenario(&prepared, |_, _| {})?.report)
}

/// Median seconds of one Newton solve (factorization and solve of
/// `(H + μI) p = −g`) in each precision, timed in alternation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveTimes {
    /// Free coordinates of the system.
    pub unknowns: usize,
    /// Entries of its Cholesky factor.
    pub factor_entries: usize,
    /// Double-precision factorization and triangular solves.
    pub double: f64,
    /// Single-precision factorization refined by conjugate gradients.
    pub mixed: f64,
}

/// The Newton system of an `n × n`-node, 0.1 m sheet (rim clamped, synthetic
/// limits) lowered into a 10 mm dome (a quarter cosine wave over 0.05 m each
/// way: a bent state inside the limits, so its Hessian has membrane and
/// bending terms only), assembled into a double-precision-only and a
/// default system, with `−∇E` and the shift floor of Newton's first try.
pub struct DomeSystems {
    /// The system with mixed precision disabled.
    pub double: SparseSystem,
    /// The same system as `SparseSystem::new` makes it.
    pub mixed: SparseSystem,
    /// `−∇E` at the dome, in the systems' coordinates.
    pub rhs: Vec<f64>,
    /// Newton's shift floor, 10⁻¹³ of the largest diagonal entry.
    pub shift: f64,
}

/// The model of an `n × n`-node, 0.1 m sheet (rim clamped, synthetic limits)
/// and its nodes lowered into a 10 mm dome (a quarter cosine wave over 0.05 m
/// each way: a bent state inside the limits).
fn dome_sheet(n: usize) -> Result<(ShellModel, Vec<Vector3<f64>>), ShellError> {
    let cells = n.saturating_sub(1).max(1);
    let model =
        ShellModel::new(SheetMesh::rectangle(0.1, 0.1, cells, cells)?, ShellMaterial::default(), synthetic_limits()?)?;
    let dome =
        model.sheet.nodes.iter().map(|p| p - Vector3::z() * 0.01 * (31.4 * p.x).cos() * (31.4 * p.y).cos()).collect();
    Ok((model, dome))
}

impl DomeSystems {
    /// Builds and assembles both systems.
    pub fn new(n: usize) -> Result<Self, ShellError> {
        let (model, dome) = dome_sheet(n)?;
        let clamped = &model.topology.is_boundary_node;
        let sets = model.coupled_node_sets();
        let mut double = SparseSystem::new(&model.sheet.nodes, clamped, &sets)?;
        double.disable_mixed_precision();
        let mut mixed = SparseSystem::new(&model.sheet.nodes, clamped, &sets)?;
        let (_, gradient) = model.energy_gradient(&dome, Some(&mut double))?;
        model.energy_gradient(&dome, Some(&mut mixed))?;
        let mut rhs = vec![0.0; double.size()];
        for (node, g) in gradient.iter().enumerate() {
            if let Some(dof) = double.dof(node) {
                rhs[dof..dof + 3].copy_from_slice(&(-g).as_slice()[..3]);
            }
        }
        let shift = 1e-13 * double.max_diagonal();
        Ok(Self { double, mixed, rhs, shift })
    }
}

/// One Newton solve of the [`DomeSystems`] of an `n × n`-node sheet,
/// `alternations` times in each precision.
pub fn bench_newton_solve(n: usize, alternations: usize) -> Result<SolveTimes, ShellError> {
    let DomeSystems { mut double, mut mixed, rhs, shift } = DomeSystems::new(n)?;
    let mut times = [Vec::new(), Vec::new()];
    for _ in 0..alternations.max(1) {
        for (system, samples) in [&mut double, &mut mixed].into_iter().zip(&mut times) {
            let start = std::time::Instant::now();
            system
                .solve(&rhs, shift)?
                .ok_or_else(|| ShellError::Numerical("the dome's Hessian is not definite".into()))?;
            samples.push(start.elapsed().as_secs_f64());
        }
    }
    let [double_times, mixed_times] = &mut times;
    Ok(SolveTimes {
        unknowns: double.size(),
        factor_entries: double.factor_nonzeros(),
        double: median(double_times),
        mixed: if mixed.uses_mixed_precision() { median(mixed_times) } else { f64::NAN },
    })
}

/// The median of `samples` (reordered).
fn median(samples: &mut [f64]) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// Median seconds of one gradient-and-Hessian evaluation assembled into the
/// sparse system, timed in alternation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AssemblyTimes {
    /// Hessian blocks delivered per assembly.
    pub blocks: usize,
    /// With every block's place searched in the pattern (a first assembly).
    pub searched: f64,
    /// With the places read from the last assembly's record.
    pub replayed: f64,
}

/// Gradient and Hessian of the `dome_sheet` of an `n × n`-node sheet,
/// `alternations` times each way.
pub fn bench_assembly(n: usize, alternations: usize) -> Result<AssemblyTimes, ShellError> {
    let (model, dome) = dome_sheet(n)?;
    let mut system =
        SparseSystem::new(&model.sheet.nodes, &model.topology.is_boundary_node, &model.coupled_node_sets())?;
    let mut times = [Vec::new(), Vec::new()];
    for _ in 0..alternations.max(1) {
        for (search, samples) in [true, false].into_iter().zip(&mut times) {
            system.clear();
            if search {
                system.forget_assembly_plan();
            }
            let start = std::time::Instant::now();
            model.energy_gradient(&dome, Some(&mut system))?;
            samples.push(start.elapsed().as_secs_f64());
        }
    }
    let [searched, replayed] = &mut times;
    Ok(AssemblyTimes { blocks: system.recorded_blocks(), searched: median(searched), replayed: median(replayed) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[ignore = "benchmark: run with --ignored --nocapture"]
    fn benchmark_point_load_disk() {
        // The paper's three threefold-chainmail patch sizes (Fig. 9), radii in m.
        for radius in [0.014, 0.024, 0.029] {
            for distance in [LimitDistance::Mesh, BENCH_SPLINE] {
                let report = bench_point_load_disk(radius, distance).unwrap();
                println!("disk r = {radius} m, {distance:?}: {report:?}");
                assert!(report.max_stretch_violation < 1e-4 && report.max_bend_violation < 1e-4);
            }
        }
    }

    #[test]
    #[ignore = "benchmark: run with --ignored --nocapture"]
    fn benchmark_medium_sheet() {
        for distance in [LimitDistance::Mesh, BENCH_SPLINE] {
            let report = bench_large_sheet(0.1, 50, distance).unwrap();
            println!("2,500-node sheet, {distance:?}: {report:?}");
            assert!(report.max_stretch_violation < 1e-4 && report.max_bend_violation < 1e-4);
        }
    }

    #[test]
    #[ignore = "benchmark: run with --ignored --nocapture"]
    fn benchmark_large_sheet() {
        // With the mesh distance this sheet takes minutes (docs/shell-convergence.md).
        let report = bench_large_sheet(0.1, 100, BENCH_SPLINE).unwrap();
        println!("10,000-node sheet, {BENCH_SPLINE:?}: {report:?}");
        assert!(report.max_stretch_violation < 1e-4 && report.max_bend_violation < 1e-4);
    }
}
