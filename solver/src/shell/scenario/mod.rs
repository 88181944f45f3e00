//! A macro-scale simulation described as plain data (the `dim simulate`
//! scenario JSON), and running it. File paths in a scenario are resolved and
//! read by the caller; this module receives the meshes.
//!
//! Units: lengths in metres, forces in newtons, accelerations in m/s², angles in
//! degrees, times in seconds; the penalty stiffness in N/mm ([`crate::shell::limits::units`]).

pub mod coarse_start;
pub mod input;
pub mod metrics;
pub mod prolongation;

use crate::shell::energy::loads::{Loads, PointForce};
use crate::shell::energy::model::{ShellMaterial, ShellModel};
use crate::shell::limits::material_limits::{MaterialLimits, SplineDeparture};
use crate::shell::mesh::sheet::SheetMesh;
use crate::shell::scenario::coarse_start::coarse_first_stage;
use crate::shell::scenario::metrics::{violations, Violations};
use crate::shell::solve::dynamics::simulate_dynamics;
use crate::shell::solve::newton::SparseNewtonSettings;
use crate::shell::solve::statics::{solve_static, FirstStageStart, Stages};
use crate::shell::ShellError;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The sheet's rest shape.
    pub sheet: SheetSpec,
    /// Where the strain-space boundaries come from.
    pub material: MaterialSource,
    /// Material-frame angle relative to the sheet's x axis (degrees, CCW).
    #[serde(default)]
    pub frame_angle_deg: f64,
    /// Regularizer and penalty parameters (paper defaults).
    #[serde(default)]
    pub regularizer: RegularizerSpec,
    /// Gravitational acceleration (m/s², world frame); none if absent.
    #[serde(default)]
    pub gravity: Option<[f64; 3]>,
    /// Point loads at the nodes nearest to rest positions.
    #[serde(default)]
    pub point_loads: Vec<PointLoadSpec>,
    /// Clamped regions (nodes selected at their rest positions).
    #[serde(default)]
    pub clamps: Vec<ClampSpec>,
    /// Turn the sheet upside down (180° about the world x axis) before loading:
    /// its material +normal then points to world −z (paper Fig. 12).
    #[serde(default)]
    pub upside_down: bool,
    /// How strain points are measured against the boundaries.
    #[serde(default)]
    pub limit_distance: LimitDistance,
    /// Static equilibrium or implicit Euler dynamics.
    pub solve: SolveSpec,
}

/// The sheet's rest shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SheetSpec {
    /// A disk of `radius` (m) with `rings` node rings (8 rings: 217 nodes).
    Disk {
        /// Radius (m).
        radius: f64,
        /// Node rings around the centre node.
        rings: usize,
    },
    /// A `width × height` (m) rectangle with `nx × ny` cells.
    Rectangle {
        /// Extent along x (m).
        width: f64,
        /// Extent along y (m).
        height: f64,
        /// Cells along x.
        nx: usize,
        /// Cells along y.
        ny: usize,
    },
    /// A flat OBJ mesh; coordinates times `scale` are metres.
    Obj {
        /// The OBJ file, resolved by the caller.
        path: String,
        /// Metres per OBJ unit (default 1).
        #[serde(default = "unit_scale")]
        scale: f64,
    },
}

fn unit_scale() -> f64 {
    1.0
}

/// Where the boundaries come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum MaterialSource {
    /// A characterized material's folder holding `stretch.obj` and `bend.obj`.
    Characterized {
        /// The folder, resolved by the caller.
        dir: String,
    },
    /// Two OBJ files: Green strain, and curvature in 1/mm.
    Files {
        /// The stretch boundary (Green strain).
        stretch: String,
        /// The bending boundary (curvature in 1/mm).
        bend: String,
    },
    /// A material characterized by the service, by its id (`POST /v1/simulations`).
    Stored {
        /// The material's id in the service.
        id: String,
    },
}

/// How a triangle's strain point is measured against a boundary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum LimitDistance {
    /// The signed distance to the boundary mesh (paper §4).
    #[default]
    Mesh,
    /// A C² tricubic spline of the mesh distance on `cells` cells along the
    /// boundary's longest side, shifted to lie inside the mesh
    /// ([`crate::shell::limits::strain_boundary::StrainBoundary::smoothed`]): Newton then
    /// sees the boundary's curvature instead of flat facets.
    Spline {
        /// Cells along the boundary's longest side.
        cells: usize,
    },
}

/// Regularizer and penalty parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RegularizerSpec {
    /// Young's modulus (Pa).
    pub young: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// Thickness (m).
    pub thickness: f64,
    /// Penalty stiffness k (N/mm).
    pub penalty_stiffness: f64,
}

impl Default for RegularizerSpec {
    fn default() -> Self {
        let m = ShellMaterial::default();
        Self {
            young: m.young,
            poisson: m.poisson,
            density: m.density,
            thickness: m.thickness,
            penalty_stiffness: m.penalty_stiffness,
        }
    }
}

/// A point load.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointLoadSpec {
    /// Rest position `(x, y)` (m, world); the load acts on the nearest node.
    pub position: [f64; 2],
    /// Force (N, world).
    pub force: [f64; 3],
}

/// A clamped region, selected on the world rest positions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ClampSpec {
    /// Every node on the sheet's boundary.
    Boundary,
    /// Explicit node indices.
    Nodes {
        /// Node indices of the sheet.
        indices: Vec<usize>,
    },
    /// Nodes with `normal · (x, y) ≤ offset` (m).
    HalfPlane {
        /// The half-plane's outward normal in the rest xy plane.
        normal: [f64; 2],
        /// Its offset along `normal` (m).
        offset: f64,
    },
}

/// How to solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SolveSpec {
    /// Static equilibrium by Newton.
    Static {
        /// Newton iterations allowed per continuation stage.
        #[serde(default = "default_iterations")]
        max_iterations: usize,
    },
    /// Implicit Euler from rest.
    Dynamic {
        /// Time step h (s).
        time_step: f64,
        /// Number of steps.
        steps: usize,
        /// Newton iterations allowed per step.
        #[serde(default = "default_iterations")]
        max_iterations: usize,
    },
}

fn default_iterations() -> usize {
    SparseNewtonSettings::default().max_iterations
}

/// A scenario with its meshes read: ready to run.
#[derive(Clone, Debug)]
pub struct PreparedScenario {
    /// The scenario.
    pub scenario: Scenario,
    /// The rest sheet (already scaled to metres when it came from a file).
    pub sheet: SheetMesh,
    /// The boundaries in shell units.
    pub limits: MaterialLimits,
}

/// Figures of a finished run (the `--json` report).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RunReport {
    /// Newton iterations (summed over steps for dynamics).
    pub iterations: usize,
    /// Factorizations on coarser sheets for the first stage's start
    /// (`shell::scenario::coarse_start`), not counted in `iterations`.
    pub coarse_iterations: usize,
    /// Whether every Newton solve met its tolerance.
    pub converged: bool,
    /// Wall-clock seconds of the solve (setup included).
    pub seconds: f64,
    /// Largest normalized stretch violation (paper metric).
    pub max_stretch_violation: f64,
    /// Largest normalized bending violation (paper metric).
    pub max_bend_violation: f64,
    /// Final objective value (J).
    pub energy: f64,
    /// Node count.
    pub nodes: usize,
    /// Triangle count.
    pub triangles: usize,
    /// With [`LimitDistance::Spline`]: the spline's largest departure from each
    /// boundary mesh's distance, over its diagonal (the limits are tightened by
    /// up to twice this).
    pub spline_departure: Option<SplineDeparture>,
}

/// Node positions over a run, in the world frame (m).
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// Positions after each time step (dynamics), or the equilibrium (statics).
    pub frames: Vec<Vec<Vector3<f64>>>,
    /// The figures.
    pub report: RunReport,
}

/// Rotation by 180° about the world x axis (its own inverse).
fn flip(v: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, -v.z)
}

/// The loads of `scenario` in the sheet's own frame (where its rest normal is +z).
pub fn scenario_loads(scenario: &Scenario, sheet: &SheetMesh, boundary: &[bool]) -> Result<Loads, ShellError> {
    let orient = |v: Vector3<f64>| if scenario.upside_down { flip(v) } else { v };
    let world_rest: Vec<Vector3<f64>> = sheet.nodes.iter().map(|p| orient(*p)).collect();
    let finite = |v: &[f64], what: &str| {
        if v.iter().all(|c| c.is_finite()) {
            Ok(())
        } else {
            Err(ShellError::Input(format!("{what} must be finite")))
        }
    };
    let gravity = scenario.gravity.map_or(Vector3::zeros(), Vector3::from);
    finite(gravity.as_slice(), "gravity")?;
    let mut point_forces = Vec::new();
    for (k, load) in scenario.point_loads.iter().enumerate() {
        finite(&load.position, &format!("point_loads[{k}].position"))?;
        finite(&load.force, &format!("point_loads[{k}].force"))?;
        let target = Vector3::new(load.position[0], load.position[1], 0.0);
        let node = (0..world_rest.len())
            .min_by(|&a, &b| (world_rest[a] - target).norm().total_cmp(&(world_rest[b] - target).norm()))
            .unwrap_or(0);
        point_forces.push(PointForce { node, force: orient(Vector3::from(load.force)) });
    }
    let mut clamped = vec![false; sheet.nodes.len()];
    for (k, clamp) in scenario.clamps.iter().enumerate() {
        match clamp {
            ClampSpec::Boundary => clamped.iter_mut().zip(boundary).for_each(|(c, b)| *c |= *b),
            ClampSpec::Nodes { indices } => {
                for &i in indices {
                    *clamped
                        .get_mut(i)
                        .ok_or_else(|| ShellError::Input(format!("clamps[{k}]: node {i} does not exist")))? = true;
                }
            }
            ClampSpec::HalfPlane { normal, offset } => {
                finite(normal, &format!("clamps[{k}].normal"))?;
                for (c, p) in clamped.iter_mut().zip(&world_rest) {
                    *c |= normal[0] * p.x + normal[1] * p.y <= *offset;
                }
            }
        }
    }
    Ok(Loads { gravity: orient(gravity), point_forces, clamped })
}

/// Runs a prepared scenario; `on_frame` sees each dynamic frame (world frame).
pub fn run_scenario(
    prepared: &PreparedScenario,
    mut on_frame: impl FnMut(usize, &[Vector3<f64>]),
) -> Result<RunOutcome, ShellError> {
    let start = std::time::Instant::now();
    let scenario = &prepared.scenario;
    let r = scenario.regularizer;
    let material = ShellMaterial {
        young: r.young,
        poisson: r.poisson,
        density: r.density,
        thickness: r.thickness,
        penalty_stiffness: r.penalty_stiffness,
        frame_angle: scenario.frame_angle_deg.to_radians(),
    };
    let (limits, spline_departure) = match scenario.limit_distance {
        LimitDistance::Mesh => (prepared.limits.clone(), None),
        LimitDistance::Spline { cells } => {
            let (limits, departure) = prepared.limits.smoothed(cells);
            (limits, Some(departure))
        }
    };
    let mut model = ShellModel::new(prepared.sheet.clone(), material, limits)?;
    let loads = scenario_loads(scenario, &model.sheet, &model.topology.is_boundary_node)?;
    let to_world = |x: &[Vector3<f64>]| -> Vec<Vector3<f64>> {
        x.iter().map(|p| if scenario.upside_down { flip(*p) } else { *p }).collect()
    };
    let mut x = model.sheet.nodes.clone();
    let mut frames = Vec::new();
    let mut coarse_iterations = 0;
    let (iterations, converged, energy) = match scenario.solve {
        SolveSpec::Static { max_iterations } => {
            let settings = SparseNewtonSettings { max_iterations, ..SparseNewtonSettings::default() };
            let coarse =
                coarse_first_stage(scenario, &material, &model.limits, &model.sheet, &loads.clamped, &settings)?;
            let start = match coarse {
                Some(coarse) => {
                    x = coarse.positions;
                    coarse_iterations = coarse.factorizations;
                    FirstStageStart::Given
                }
                None => FirstStageStart::PreSag,
            };
            let report = solve_static(&mut model, &loads, &mut x, &settings, start, Stages::All)?;
            frames.push(to_world(&x));
            (report.iterations, report.converged(), report.energy)
        }
        SolveSpec::Dynamic { time_step, steps, max_iterations } => {
            let settings = SparseNewtonSettings { max_iterations, ..SparseNewtonSettings::default() };
            let report =
                simulate_dynamics(&mut model, &loads, &mut x, time_step, steps, &settings, |step, positions| {
                    let world = to_world(positions);
                    on_frame(step, &world);
                    frames.push(world);
                })?;
            (report.iterations, report.converged_steps == steps, report.energy)
        }
    };
    let Violations { max_stretch, max_bend } = violations(&model.triangle_states(&x));
    Ok(RunOutcome {
        frames,
        report: RunReport {
            iterations,
            coarse_iterations,
            converged,
            seconds: start.elapsed().as_secs_f64(),
            max_stretch_violation: max_stretch,
            max_bend_violation: max_bend,
            energy,
            nodes: model.node_count(),
            triangles: model.sheet.triangles.len(),
            spline_departure,
        },
    })
}
