//! `dim bench shell`: timings of the macro-scale shell solver on one thread of work (the
//! factorization is single-threaded): the paper's 217-node disk under a 0.5 N point load
//! (median of repeats, with the mesh and the spline limit distance) and a large square
//! sheet, both to static equilibrium with synthetic chainmail-like limits, and one Newton
//! solve of that sheet in double and in mixed precision.

use solver::shell::bench::{
    bench_assembly, bench_large_sheet, bench_newton_solve, bench_point_load_disk, BENCH_SPLINE,
};
use solver::shell::{LimitDistance, RunReport};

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
        disks.push(bench_point_load_disk(0.014, distance).map_err(|e| e.to_string())?);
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
    let solve = bench_newton_solve(side, 3 * repeats).map_err(|e| e.to_string())?;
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
    let assembly = bench_assembly(side, 3 * repeats).map_err(|e| e.to_string())?;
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
    let sheet = bench_large_sheet(0.1, side, distance).map_err(|e| e.to_string())?;
    println!("square sheet (0.1 m), 0.5 N point load, {name} distance: {}", describe(&sheet));
    Ok(())
}
