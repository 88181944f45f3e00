//! `dim bench shell`: timings of the macro-scale shell solver on one thread of work (the
//! factorization is single-threaded): the paper's 217-node disk under a 0.5 N point load
//! (median of repeats) and a large square sheet, both to static equilibrium with synthetic
//! chainmail-like limits.

use solver::shell::bench::{bench_large_sheet, bench_point_load_disk};
use solver::shell::scenario::RunReport;

fn describe(report: &RunReport) -> String {
    format!(
        "{} nodes: {:.3} s, {} Newton iterations, {}, violations stretch {:.1e} bend {:.1e}",
        report.nodes,
        report.seconds,
        report.iterations,
        if report.converged { "converged" } else { "NOT converged" },
        report.max_stretch_violation,
        report.max_bend_violation
    )
}

/// Runs the shell benchmarks: the disk `repeats` times, then one `side × side`-node sheet.
pub fn run(repeats: usize, side: usize) -> Result<(), String> {
    let mut disks = Vec::new();
    for _ in 0..repeats.max(1) {
        disks.push(bench_point_load_disk(0.014).map_err(|e| e.to_string())?);
    }
    disks.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
    let median = &disks[disks.len() / 2];
    println!(
        "disk (r = 14 mm), 0.5 N point load: median of {} runs {} (min {:.3} s, max {:.3} s)",
        disks.len(),
        describe(median),
        disks[0].seconds,
        disks[disks.len() - 1].seconds
    );
    let sheet = bench_large_sheet(0.1, side).map_err(|e| e.to_string())?;
    println!("square sheet (0.1 m), 0.5 N point load: {}", describe(&sheet));
    Ok(())
}
