//! Nested iteration for the first continuation stage of a static solve: the
//! same scenario on the generated sheet of half the resolution is solved
//! through its first stage (itself started the same way while it is large
//! enough), and that equilibrium, carried to the fine nodes by
//! [`prolongate`], starts the fine sheet's first stage instead of the pre-sag.
//!
//! Why only the first stage: the first stage is where a fine sheet spends most
//! of its iterations (the sag grows from the plate's to the soft penalty's;
//! 1+93 of 143 at 10,000 nodes with spline limits), and its soft penalty
//! tolerates the strain errors of an interpolated start. At the later, stiffer
//! stages an interpolated start is worse than the previous stage's equilibrium:
//! its strain errors (10⁻² of a boundary's diagonal) are far deeper than a
//! stage's violations (10⁻⁵), and the cubic penalty's forces there are huge.

use crate::shell::energy::model::{ShellMaterial, ShellModel};
use crate::shell::limits::material_limits::MaterialLimits;
use crate::shell::mesh::sheet::SheetMesh;
use crate::shell::scenario::prolongation::prolongate;
use crate::shell::scenario::{scenario_loads, ClampSpec, Scenario, SheetSpec};
use crate::shell::solve::newton::SparseNewtonSettings;
use crate::shell::solve::statics::{solve_static, FirstStageStart, Stages};
use crate::shell::ShellError;
use nalgebra::Vector3;

/// Sheets with fewer nodes start from the pre-sag: below this a coarse solve
/// saves less than it costs (the 217-node disk: 48 first-stage iterations).
pub const COARSE_START_MIN_NODES: usize = 1_000;

/// A first-stage start carried from the coarser sheets.
#[derive(Clone, Debug)]
pub struct CoarseStart {
    /// Positions of the fine sheet's nodes.
    pub positions: Vec<Vector3<f64>>,
    /// Factorizations the coarse sheets took.
    pub factorizations: usize,
}

/// A first-stage start for the sheet `fine` of `scenario` (its rest nodes, with
/// `clamped` flags), or `None`
/// where there is no coarser sheet: an OBJ sheet, one below
/// [`COARSE_START_MIN_NODES`], or clamps by node index (which name nodes of
/// this sheet only).
pub fn coarse_first_stage(
    scenario: &Scenario,
    material: &ShellMaterial,
    limits: &MaterialLimits,
    fine: &SheetMesh,
    clamped: &[bool],
    settings: &SparseNewtonSettings,
) -> Result<Option<CoarseStart>, ShellError> {
    let by_index = scenario.clamps.iter().any(|c| matches!(c, ClampSpec::Nodes { .. }));
    if fine.nodes.len() < COARSE_START_MIN_NODES || by_index {
        return Ok(None);
    }
    let Some((spec, sheet)) = coarser_sheet(&scenario.sheet)? else {
        return Ok(None);
    };
    let coarse_scenario = Scenario { sheet: spec, ..scenario.clone() };
    let mut model = ShellModel::new(sheet, *material, limits.clone())?;
    let loads = scenario_loads(&coarse_scenario, &model.sheet, &model.topology.is_boundary_node)?;
    let coarser = coarse_first_stage(&coarse_scenario, material, limits, &model.sheet, &loads.clamped, settings)?;
    let (mut x, start, mut factorizations) = match coarser {
        Some(coarser) => (coarser.positions, FirstStageStart::Given, coarser.factorizations),
        None => (model.sheet.nodes.clone(), FirstStageStart::PreSag, 0),
    };
    factorizations += solve_static(&mut model, &loads, &mut x, settings, start, Stages::First)?.iterations;
    let mut moved = prolongate(&model.sheet, &x, &fine.nodes);
    for ((p, rest), _) in moved.iter_mut().zip(&fine.nodes).zip(clamped).filter(|(_, &c)| c) {
        *p = *rest;
    }
    Ok(Some(CoarseStart { positions: moved, factorizations }))
}

/// The generated sheet of about half the resolution of `sheet`, if any.
fn coarser_sheet(sheet: &SheetSpec) -> Result<Option<(SheetSpec, SheetMesh)>, ShellError> {
    Ok(match *sheet {
        SheetSpec::Disk { radius, rings } if rings >= 4 => {
            let rings = rings.div_ceil(2);
            Some((SheetSpec::Disk { radius, rings }, SheetMesh::disk(radius, rings)?))
        }
        SheetSpec::Rectangle { width, height, nx, ny } if nx >= 4 && ny >= 4 => {
            let (nx, ny) = (nx.div_ceil(2), ny.div_ceil(2));
            Some((SheetSpec::Rectangle { width, height, nx, ny }, SheetMesh::rectangle(width, height, nx, ny)?))
        }
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::fixtures::synthetic_limits;
    use crate::shell::scenario::{MaterialSource, RegularizerSpec, SolveSpec};

    fn clamped_rectangle(cells: usize, clamps: Vec<ClampSpec>) -> Option<usize> {
        let sheet = SheetSpec::Rectangle { width: 0.05, height: 0.05, nx: cells, ny: cells };
        let scenario = Scenario {
            sheet,
            material: MaterialSource::Files { stretch: String::new(), bend: String::new() },
            frame_angle_deg: 0.0,
            regularizer: RegularizerSpec::default(),
            gravity: Some([0.0, 0.0, -9.81]),
            point_loads: vec![],
            clamps,
            upside_down: false,
            limit_distance: Default::default(),
            solve: SolveSpec::Static { max_iterations: 50 },
        };
        let fine = SheetMesh::rectangle(0.05, 0.05, cells, cells).unwrap();
        let clamped = vec![false; fine.nodes.len()];
        let settings = SparseNewtonSettings { max_iterations: 50, ..SparseNewtonSettings::default() };
        let start = coarse_first_stage(
            &scenario,
            &ShellMaterial::default(),
            &synthetic_limits().unwrap(),
            &fine,
            &clamped,
            &settings,
        )
        .unwrap();
        start.map(|start| {
            assert_eq!(start.positions.len(), fine.nodes.len());
            start.factorizations
        })
    }

    #[test]
    fn only_large_generated_sheets_clamped_by_region_get_a_coarse_start() {
        // 32 × 32 cells (1,089 nodes) start from 16 × 16; 16 × 16 (289 nodes) from the pre-sag.
        assert!(clamped_rectangle(32, vec![ClampSpec::Boundary]).is_some_and(|f| f > 0));
        assert!(clamped_rectangle(16, vec![ClampSpec::Boundary]).is_none());
        // Node indices name nodes of the fine sheet only.
        assert!(clamped_rectangle(32, vec![ClampSpec::Nodes { indices: vec![0, 1, 2] }]).is_none());
        assert!(coarser_sheet(&SheetSpec::Obj { path: "sheet.obj".into(), scale: 1.0 }).unwrap().is_none());
        let disk = coarser_sheet(&SheetSpec::Disk { radius: 0.014, rings: 8 }).unwrap().unwrap();
        assert_eq!(disk.0, SheetSpec::Disk { radius: 0.014, rings: 4 });
        assert_eq!(disk.1.nodes.len(), 61);
    }
}
