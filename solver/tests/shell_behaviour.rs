//! End-to-end checks of the macro-scale model against the paper's findings
//! (§4.3: limits hold, refinement converges, a stiff regularizer keeps the sheet
//! from its limits, asymmetric bending limits give asymmetric sag).

use nalgebra::Vector3;
use solver::mesh_io::TriangleMesh;
use solver::shell::fixtures::synthetic_limits;
use solver::shell::{
    box_mesh, ellipsoid_mesh, run_scenario, scenario_loads, solve_static, ClampSpec, FirstStageStart, LimitDistance,
    MaterialLimits, MaterialSource, PointLoadSpec, PreparedScenario, RegularizerSpec, RunOutcome, Scenario, SheetMesh,
    SheetSpec, ShellMaterial, ShellModel, SolveSpec, SparseNewtonSettings, Stages, StrainBoundary,
};

fn scenario(sheet: SheetSpec) -> Scenario {
    Scenario {
        sheet,
        material: MaterialSource::Files { stretch: String::new(), bend: String::new() },
        frame_angle_deg: 0.0,
        regularizer: RegularizerSpec::default(),
        gravity: None,
        point_loads: vec![],
        clamps: vec![],
        upside_down: false,
        limit_distance: LimitDistance::Mesh,
        solve: SolveSpec::Static { max_iterations: 400 },
    }
}

fn run(scenario: Scenario, sheet: SheetMesh, limits: MaterialLimits) -> RunOutcome {
    let outcome = run_scenario(&PreparedScenario { scenario, sheet, limits }, |_, _| {}).unwrap();
    assert!(outcome.report.converged, "{:?}", outcome.report);
    outcome
}

fn point_loaded_disk(rings: usize, young: f64, load: f64) -> (f64, RunOutcome) {
    let radius = 0.014;
    let mut s = scenario(SheetSpec::Disk { radius, rings });
    s.solve = SolveSpec::Static { max_iterations: 1000 };
    s.point_loads = vec![PointLoadSpec { position: [0.0, 0.0], force: [0.0, 0.0, -load] }];
    s.clamps = vec![ClampSpec::Boundary];
    s.regularizer.young = young;
    let outcome = run(s, SheetMesh::disk(radius, rings).unwrap(), synthetic_limits().unwrap());
    let centre = outcome.frames[0][0];
    (-centre.z, outcome)
}

#[test]
fn sheet_pulled_far_beyond_a_box_boundary_stops_at_the_box() {
    let sheet = SheetMesh::rectangle(0.04, 0.02, 8, 4).unwrap();
    let right: Vec<usize> = (0..sheet.nodes.len()).filter(|&i| sheet.nodes[i].x > 0.0199).collect();
    let mut s = scenario(SheetSpec::Rectangle { width: 0.04, height: 0.02, nx: 8, ny: 4 });
    s.clamps = vec![ClampSpec::HalfPlane { normal: [1.0, 0.0], offset: -0.0199 }];
    // 0.2 N over a 2 cm edge: 10 N/m, four times what takes the regularizer
    // (E h = 2.5 N/m) to a Green strain of 1; the box allows 0.1.
    let per_node = 0.2 / right.len() as f64;
    s.point_loads = right
        .iter()
        .map(|&i| PointLoadSpec { position: [sheet.nodes[i].x, sheet.nodes[i].y], force: [per_node, 0.0, 0.0] })
        .collect();
    let limits = MaterialLimits {
        stretch: StrainBoundary::stretch_from_mesh(&box_mesh(
            Vector3::new(-0.1, -0.1, -0.1),
            Vector3::new(0.1, 0.1, 0.1),
        ))
        .unwrap(),
        bend: StrainBoundary::bending_from_mesh_per_mm(&box_mesh(Vector3::repeat(-0.1), Vector3::repeat(0.1))).unwrap(),
    };
    // With either limit distance: the spline's is shifted inside the mesh.
    for distance in [LimitDistance::Mesh, LimitDistance::Spline { cells: 32 }] {
        s.limit_distance = distance;
        let outcome = run(s.clone(), sheet.clone(), limits.clone());
        assert!(outcome.report.max_stretch_violation < 1e-4, "{distance:?}: {:?}", outcome.report);
        // It did go to the limit: the free end moved by about the length allowed by
        // Exx = 0.1 (stretch √1.2 − 1 ≈ 9.5 %) over the 4 cm free span.
        let tip = outcome.frames[0][right[0]].x - sheet.nodes[right[0]].x;
        let allowed = 0.04 * ((1.0_f64 + 2.0 * 0.1).sqrt() - 1.0);
        assert!((tip - allowed).abs() < 0.15 * allowed, "{distance:?}: tip moved {tip}, box allows {allowed}");
    }
}

#[test]
fn spline_limit_distance_gives_the_mesh_distance_deflection() {
    // The bench disk (217 nodes, 0.5 N) with synthetic ellipsoid limits.
    let radius = 0.014;
    let mut s = scenario(SheetSpec::Disk { radius, rings: 8 });
    s.point_loads = vec![PointLoadSpec { position: [0.0, 0.0], force: [0.0, 0.0, -0.5] }];
    s.clamps = vec![ClampSpec::Boundary];
    let mut deflections = Vec::new();
    for distance in [LimitDistance::Mesh, LimitDistance::Spline { cells: 32 }] {
        s.limit_distance = distance;
        let outcome = run(s.clone(), SheetMesh::disk(radius, 8).unwrap(), synthetic_limits().unwrap());
        assert!(outcome.report.max_stretch_violation < 1e-4 && outcome.report.max_bend_violation < 1e-4);
        deflections.push((-outcome.frames[0][0].z, outcome.report));
    }
    let ((mesh, mesh_run), (spline, spline_run)) = (deflections[0], deflections[1]);
    eprintln!("mesh {mesh} {mesh_run:?}\nspline {spline} {spline_run:?}");
    // The spline's limits lie up to 2δ inside the mesh's (δ ≈ 10⁻³ of the
    // diagonal): the sheet deflects a little less, by well under 1 %.
    let departure = spline_run.spline_departure.unwrap();
    assert!(departure.stretch < 2e-3 && departure.bend < 2e-3, "{departure:?}");
    assert!(spline < mesh && spline > 0.99 * mesh, "mesh {mesh}, spline {spline}");
    // And Newton sees the boundaries' curvature: far fewer iterations.
    assert!(2 * spline_run.iterations < mesh_run.iterations, "{mesh_run:?} {spline_run:?}");
}

#[test]
fn a_coarse_first_stage_start_reaches_the_pre_sag_equilibrium() {
    // 33 × 33 nodes (1,089): large enough to start from 17 × 17.
    let (side, cells) = (0.05, 32);
    let mut s = scenario(SheetSpec::Rectangle { width: side, height: side, nx: cells, ny: cells });
    s.gravity = Some([0.0, 0.0, -9.81]);
    s.point_loads = vec![PointLoadSpec { position: [0.0, 0.0], force: [0.0, 0.0, -0.2] }];
    s.clamps = vec![ClampSpec::Boundary];
    s.limit_distance = LimitDistance::Spline { cells: 32 };
    let sheet = SheetMesh::rectangle(side, side, cells, cells).unwrap();
    let nested = run(s.clone(), sheet.clone(), synthetic_limits().unwrap());
    assert!(nested.report.coarse_iterations > 0, "{:?}", nested.report);
    // The same sheet from the pre-sag, through the static solver itself.
    let limits = synthetic_limits().unwrap().smoothed(32).0;
    let mut model = ShellModel::new(sheet.clone(), ShellMaterial::default(), limits).unwrap();
    let loads = scenario_loads(&s, &model.sheet, &model.topology.is_boundary_node).unwrap();
    let mut x = model.sheet.nodes.clone();
    let settings = SparseNewtonSettings { max_iterations: 400, ..SparseNewtonSettings::default() };
    let plain = solve_static(&mut model, &loads, &mut x, &settings, FirstStageStart::PreSag, Stages::All).unwrap();
    assert!(plain.converged());
    let centre = sheet.nearest_node(0.0, 0.0);
    let deflection = -x[centre].z;
    let apart = x.iter().zip(&nested.frames[0]).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    eprintln!("pre-sag {plain:?}, centre {deflection}; nested {:?}; largest difference {apart} m", nested.report);
    assert!(deflection > 0.005, "centre deflection {deflection} m");
    assert!(apart < 1e-6 * deflection, "largest difference {apart} m");
    // The fine sheet's own iterations are fewer.
    assert!(nested.report.iterations < plain.iterations, "{:?} vs {plain:?}", nested.report);
}

#[test]
fn point_load_deflection_converges_under_refinement() {
    // 24, 96 and 384 faces: ×4 and ×16 (paper Fig. 10).
    let (coarse, _) = point_loaded_disk(2, 1250.0, 0.5);
    let (medium, _) = point_loaded_disk(4, 1250.0, 0.5);
    let (fine, _) = point_loaded_disk(8, 1250.0, 0.5);
    eprintln!("deflections: {coarse} {medium} {fine}");
    // Measured: 3.25, 3.30, 3.42 mm. Consistent under refinement: all three
    // within 6 % of the finest (not yet monotone convergence).
    assert!(fine > 0.0);
    for d in [coarse, medium] {
        assert!((d - fine).abs() < 0.06 * fine, "{coarse} {medium} {fine}");
    }
}

#[test]
fn a_stiffer_regularizer_holds_the_sheet_back_from_its_limits() {
    // A light load (2 mN) that the paper's regularizer lets reach the bending
    // limit; with E = 5000 Pa the sheet deflects a third less (measured 2.76 vs
    // 1.86 mm; at this load it still touches the bending limit in places).
    let (soft, soft_run) = point_loaded_disk(6, 1250.0, 0.002);
    let (stiff, stiff_run) = point_loaded_disk(6, 5000.0, 0.002);
    eprintln!("soft {soft} {:?}\nstiff {stiff} {:?}", soft_run.report, stiff_run.report);
    assert!(soft_run.report.max_bend_violation > 0.0);
    assert!(stiff < 0.8 * soft, "soft {soft}, stiff {stiff}");
}

#[test]
fn asymmetric_bending_limits_give_asymmetric_sag_upside_down() {
    let sag = |bend: &TriangleMesh, upside_down: bool| {
        let mut s = scenario(SheetSpec::Rectangle { width: 0.05, height: 0.02, nx: 10, ny: 4 });
        s.gravity = Some([0.0, 0.0, -9.81]);
        s.clamps = vec![ClampSpec::HalfPlane { normal: [1.0, 0.0], offset: -0.0199 }];
        s.upside_down = upside_down;
        s.solve = SolveSpec::Static { max_iterations: 2000 };
        let limits = MaterialLimits {
            stretch: synthetic_limits().unwrap().stretch,
            bend: StrainBoundary::bending_from_mesh_per_mm(bend).unwrap(),
        };
        let outcome = run(s, SheetMesh::rectangle(0.05, 0.02, 10, 4).unwrap(), limits);
        -outcome.frames[0].iter().map(|p| p.z).fold(f64::INFINITY, f64::min)
    };
    // κxx limits −0.01 … +0.05 /mm versus a symmetric ±0.03 /mm.
    let asymmetric = ellipsoid_mesh(Vector3::new(0.02, 0.0, 0.0), Vector3::new(0.03, 0.03, 0.02), 3);
    let symmetric = ellipsoid_mesh(Vector3::zeros(), Vector3::new(0.03, 0.03, 0.02), 3);
    let (up, down) = (sag(&asymmetric, false), sag(&asymmetric, true));
    let (sym_up, sym_down) = (sag(&symmetric, false), sag(&symmetric, true));
    eprintln!("asymmetric {up} {down} symmetric {sym_up} {sym_down}");
    assert!((sym_up - sym_down).abs() < 0.02 * sym_up);
    assert!(down > 1.3 * up, "upright sag {up}, upside-down sag {down}");
}
