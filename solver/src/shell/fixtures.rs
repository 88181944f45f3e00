//! Fixtures of the shell's tests and of `dim bench shell`: synthetic chainmail-like limits,
//! the spline distance the benchmarks use, and a dome-shaped sheet's Newton system, with the
//! two timings that need the solver's private sparse algebra (one Newton solve in each
//! precision, one assembly with and without its recorded plan). The scenario-level
//! benchmarks (the paper's disk, large sheets) are the CLI's: they use the public API only.

use crate::shell::energy::model::{ShellMaterial, ShellModel};
use crate::shell::limits::boundary_shapes::ellipsoid_mesh;
use crate::shell::limits::material_limits::MaterialLimits;
use crate::shell::limits::strain_boundary::StrainBoundary;
use crate::shell::linalg::sparse_system::SparseSystem;
use crate::shell::mesh::sheet::SheetMesh;
use crate::shell::scenario::LimitDistance;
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
pub fn newton_solve_times(n: usize, alternations: usize) -> Result<SolveTimes, ShellError> {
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
pub fn assembly_times(n: usize, alternations: usize) -> Result<AssemblyTimes, ShellError> {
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
