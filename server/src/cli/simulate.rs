//! `dim simulate SCENARIO.json [--json] [--out DIR]`: runs a macro-scale shell
//! scenario (see `solver::shell::Scenario` for the file format) and writes the
//! deformed sheet as OBJ (metres): `final.obj`, and `frame_NNNN.obj` per time
//! step for dynamics. Relative paths in the scenario are resolved against the
//! scenario file's folder.

use crate::cli::input_files::read_obj;
use clap::Args;
use solver::mesh_io::{write_obj, TriangleMesh};
use solver::shell::{
    prepare_scenario, run_scenario, scenario_problems, MaterialSource, PreparedScenario, Scenario, SheetSpec,
};
use std::path::{Path, PathBuf};

/// Arguments of `dim simulate`.
#[derive(Args, Debug, Clone)]
pub struct SimulateArgs {
    /// The scenario JSON file.
    pub scenario: PathBuf,
    /// Print the run's figures as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Output folder for the meshes (default: `<scenario stem>.out` beside the scenario).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn resolve(base: &Path, path: &str) -> PathBuf {
    let p = Path::new(path);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

/// Reads the scenario file and the meshes it names.
pub fn prepare(path: &Path) -> Result<PreparedScenario, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let scenario: Scenario = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if let Some(problem) = scenario_problems(&scenario).first() {
        return Err(format!("{}: {}: {}", path.display(), problem.field, problem.message));
    }
    let base = path.parent().unwrap_or(Path::new("."));
    let sheet_mesh = match &scenario.sheet {
        SheetSpec::Obj { path, .. } => Some(read_obj(&resolve(base, path))?),
        SheetSpec::Disk { .. } | SheetSpec::Rectangle { .. } => None,
    };
    let (stretch, bend) = match &scenario.material {
        MaterialSource::Characterized { dir } => {
            let dir = resolve(base, dir);
            (dir.join("stretch.obj"), dir.join("bend.obj"))
        }
        MaterialSource::Files { stretch, bend } => (resolve(base, stretch), resolve(base, bend)),
        MaterialSource::Stored { id } => {
            return Err(format!(
                "{}: material.stored names material {id} of the service; run it with POST /v1/simulations, or \
                 give `characterized` or `files` here",
                path.display()
            ))
        }
    };
    let (stretch_mesh, bend_mesh) = (read_obj(&stretch)?, read_obj(&bend)?);
    prepare_scenario(scenario, sheet_mesh.as_ref(), &stretch_mesh, &bend_mesh)
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn write_mesh(
    dir: &Path,
    name: &str,
    triangles: &[[usize; 3]],
    positions: &[solver::Vector3<f64>],
) -> Result<(), String> {
    let mesh = TriangleMesh { vertices: positions.to_vec(), triangles: triangles.to_vec() };
    let path = dir.join(name);
    std::fs::write(&path, write_obj(&mesh, &[])).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Runs `dim simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), String> {
    let prepared = prepare(&args.scenario)?;
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args.scenario.file_stem().map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
        args.scenario.with_file_name(format!("{stem}.out"))
    });
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let triangles = prepared.sheet.triangles.clone();
    let dynamic = matches!(prepared.scenario.solve, solver::shell::SolveSpec::Dynamic { .. });
    let mut frame_error = None;
    let outcome = run_scenario(&prepared, |step, positions| {
        if frame_error.is_none() {
            frame_error = write_mesh(&out, &format!("frame_{step:04}.obj"), &triangles, positions).err();
        }
    })
    .map_err(|e| e.to_string())?;
    if let Some(error) = frame_error {
        return Err(error);
    }
    if let Some(last) = outcome.frames.last() {
        write_mesh(&out, "final.obj", &triangles, last)?;
    }
    let report = outcome.report;
    if args.json {
        let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        println!("{text}");
    } else {
        println!(
            "{} nodes, {} triangles, {} {}: {} iterations (+{} on coarser sheets) in {:.3} s{}; max violation stretch {:.2e}, bend {:.2e}{}; energy {:.6e} J; meshes in {}",
            report.nodes,
            report.triangles,
            if dynamic { "dynamic" } else { "static" },
            if report.converged { "converged" } else { "NOT converged" },
            report.iterations,
            report.coarse_iterations,
            report.seconds,
            if dynamic { format!(", {} frames", outcome.frames.len()) } else { String::new() },
            report.max_stretch_violation,
            report.max_bend_violation,
            report.spline_departure.map_or(String::new(), |d| format!(
                " (spline limits, departure from the meshes stretch {:.1e}, bend {:.1e})",
                d.stretch, d.bend
            )),
            report.energy,
            out.display()
        );
    }
    Ok(())
}
