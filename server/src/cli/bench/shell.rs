//! `dim bench shell`: timings of the macro-scale shell solver on one thread of work (the
//! factorization is single-threaded): the paper's 217-node disk under a 0.5 N point load
//! (median of repeats, with the mesh and the spline limit distance) and a large square
//! sheet, both to static equilibrium with synthetic chainmail-like limits, and one Newton
//! solve of that sheet in double and in mixed precision.

use solver::shell::fixtures::{assembly_times, newton_solve_times, synthetic_limits, BENCH_SPLINE};
use solver::shell::{
    prepare_scenario_with_limits, run_scenario, ClampSpec, LimitDistance, MaterialSource, PointLoadSpec,
    RegularizerSpec, RunReport, Scenario, SheetSpec, SolveSpec,
};

/// `sheet` under a 0.5 N downward load at its centre plus gravity, rim clamped, solved to
/// static equilibrium with the synthetic limits measured by `limit_distance`.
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

/// Runs `scenario` with the synthetic limits.
fn run_point_load(scenario: Scenario) -> Result<RunReport, String> {
    let limits = synthetic_limits().map_err(|e| e.to_string())?;
    let prepared = prepare_scenario_with_limits(scenario, None, limits).map_err(|e| e.to_string())?;
    Ok(run_scenario(&prepared, |_, _| {}).map_err(|e| e.to_string())?.report)
}

/// The paper's 217-node, 384-face disk (Fig. 9) of `radius` (m).
fn point_load_disk(radius: f64, limit_distance: LimitDistance) -> Result<RunReport, String> {
    run_point_load(point_load_scenario(SheetSpec::Disk { radius, rings: 8 }, limit_distance))
}

/// A `side × side` (m) square sheet of `n × n` nodes (n = 100: 10,000 nodes).
fn point_load_square(side: f64, n: usize, limit_distance: LimitDistance) -> Result<RunReport, String> {
    let cells = n.saturating_sub(1).max(1);
    run_point_load(point_load_scenario(
        SheetSpec::Rectangle { width: side, height: side, nx: cells, ny: cells },
        limit_distance,
    ))
}

fn describe(report: &RunReport) -> String {
    let departure = report.spline_departure.map_or(String::new(), |d| {
        format!(", spline departure from the meshes stretch {:.1e} bend {:.1e}", d.stretch, d.bend)
    });
    format!(
        "{} nodes: {:.3} s, {} Newton iterations (+{} on coarser sheets), {}, violations stretch {:.1e} bend {:.1e}",
        report.nodes,
        report.seconds,
        report.iterations,
        report.coarse_iterations,
        if report.converged { "converged" } else { "NOT converged" },
        report.max_stretch_violation,
        report.max_bend_violation,
    ) + &departure
}

/// The median of `repeats` runs of the bench disk with `distance`, and the sorted times.
fn disk_median(repeats: usize, distance: LimitDistance) -> Result<(RunReport, Vec<f64>), String> {
    let mut disks = Vec::new();
    for _ in 0..repeats.max(1) {
        disks.push(point_load_disk(0.014, distance)?);
    }
    disks.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
    Ok((disks[disks.len() / 2], disks.iter().map(|d| d.seconds).collect()))
}

/// Runs the shell benchmarks: the disk `repeats` times with the mesh limit
/// distance, then with the spline (medians and their ratio), then one `side ×
/// side`-node sheet with the spline distance, or the mesh distance if `sheet_mesh`,
/// after timing its Newton solve in both precisions (`3 × repeats` alternations).
pub fn run(repeats: usize, side: usize, sheet_mesh: bool) -> Result<(), String> {
    let mut medians = Vec::new();
    for (name, distance) in [("mesh distance", LimitDistance::Mesh), ("spline distance", BENCH_SPLINE)] {
        let (median, times) = disk_median(repeats, distance)?;
        println!(
            "disk (r = 14 mm), 0.5 N point load, {name}: median of {} runs {} (min {:.3} s, max {:.3} s)",
            times.len(),
            describe(&median),
            times[0],
            times[times.len() - 1]
        );
        medians.push(median.seconds);
    }
    println!("disk: mesh / spline distance median time ratio {:.2}", medians[0] / medians[1]);
    let solve = newton_solve_times(side, 3 * repeats).map_err(|e| e.to_string())?;
    println!(
        "square sheet of {} nodes, one Newton solve ({} unknowns, {:.2} M factor entries), median of {} alternations: double precision {:.4} s, mixed {:.4} s, ratio {:.2}{}",
        side * side,
        solve.unknowns,
        solve.factor_entries as f64 * 1e-6,
        3 * repeats,
        solve.double,
        solve.mixed,
        solve.double / solve.mixed,
        if solve.mixed.is_nan() { " (too small for mixed precision)" } else { "" },
    );
    let assembly = assembly_times(side, 3 * repeats).map_err(|e| e.to_string())?;
    println!(
        "square sheet of {} nodes, one gradient and Hessian assembly ({} blocks), median of {} alternations: places searched {:.4} s, replayed {:.4} s, ratio {:.2}",
        side * side,
        assembly.blocks,
        3 * repeats,
        assembly.searched,
        assembly.replayed,
        assembly.searched / assembly.replayed,
    );
    let (name, distance) = if sheet_mesh { ("mesh", LimitDistance::Mesh) } else { ("spline", BENCH_SPLINE) };
    let sheet = point_load_square(0.1, side, distance)?;
    println!("square sheet (0.1 m), 0.5 N point load, {name} distance: {}", describe(&sheet));
    Ok(())
}
