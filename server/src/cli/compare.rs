//! `dim compare MATERIAL.json [--boundaries DIR] [--out DIR] [--json]`: the paper's Fig. 9
//! comparison. The same disk patch under a point load, solved by the native-scale contact
//! solver and by the macro-scale shell over the material's boundaries (`stretch.obj`,
//! `bend.obj` from `dim characterize`), with both shapes, their distance and both run times.

use crate::cli::input_files::{load_material, read_obj};
use clap::Args;
use solver::comparison::{compare, ComparisonSettings};
use solver::mesh_io::write_obj;
use solver::sampling::ProbeSettings;
use solver::shell::{material_limits, MaterialSource};
use std::path::PathBuf;

/// Arguments of `dim compare`.
#[derive(Args, Debug, Clone)]
pub struct CompareArgs {
    /// The material spec.
    pub material: PathBuf,
    /// A `dim characterize` output folder of this material (default: `out/<file stem>`).
    #[arg(long)]
    pub boundaries: Option<PathBuf>,
    /// Folder for `native.obj`, `shell.obj` (both mm, same frame) and `comparison.json`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Downward point load (N).
    #[arg(long, default_value_t = 0.5)]
    pub load: f64,
    /// Smallest number of elements of the native patch.
    #[arg(long, default_value_t = 61)]
    pub elements: usize,
}

/// Runs `dim compare`.
pub fn run(args: &CompareArgs) -> Result<(), String> {
    if !(args.load.is_finite() && args.load > 0.0) {
        return Err(format!("--load must be a positive number of newtons, got {}", args.load));
    }
    if !(1..=400).contains(&args.elements) {
        return Err(format!("--elements must be from 1 to 400, got {}", args.elements));
    }
    let material = load_material(&args.material)?;
    let boundaries = args
        .boundaries
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(args.material.file_stem().unwrap_or_default()));
    let (stretch, bend) = (boundaries.join("stretch.obj"), boundaries.join("bend.obj"));
    if !stretch.exists() || !bend.exists() {
        return Err(format!(
            "{} holds no boundaries (stretch.obj, bend.obj): run `dim characterize {} --out {}` first",
            boundaries.display(),
            args.material.display(),
            boundaries.display()
        ));
    }
    let limits = material_limits(&read_obj(&stretch)?, &read_obj(&bend)?)
        .map_err(|e| format!("{}: {e}", boundaries.display()))?;
    let probe = ProbeSettings::default();
    let settings = ComparisonSettings { min_elements: args.elements, load: args.load, ..ComparisonSettings::default() };
    let source = MaterialSource::Characterized { dir: boundaries.display().to_string() };
    let (report, shapes) = compare(&material, &limits, source, probe.contact.clone(), &probe.newton(), settings)
        .map_err(|e| e.to_string())?;
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
        let write = |name: &str, text: String| {
            let path = out.join(name);
            std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
        };
        write("native.obj", write_obj(&shapes.native.0, &shapes.native.1))?;
        write("shell.obj", write_obj(&shapes.shell, &[]))?;
        write("comparison.json", serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?);
        return Ok(());
    }
    let n = &report.native;
    let s = &report.shell;
    println!(
        "{}: disk of radius {:.2} mm, {:.2} N at the centre, rim (r > 3/4 radius) clamped",
        report.material, report.patch_radius_mm, report.load_newtons
    );
    println!(
        "  native: {} elements ({} clamped), {:.2} s, {} Newton iterations, {} (residual {:.1e}), {} interpenetrating pairs, centre deflection {:.3} mm",
        n.elements,
        n.clamped,
        n.seconds,
        n.newton_iterations,
        if n.converged { "converged" } else { "NOT converged" },
        n.residual,
        n.intersecting_pairs,
        n.center_deflection_mm
    );
    println!(
        "  shell:  {} nodes, {:.3} s, {} iterations, {}, violations stretch {:.1e} bend {:.1e}, centre deflection {:.3} mm",
        s.nodes,
        s.seconds,
        s.iterations,
        if s.converged { "converged" } else { "NOT converged" },
        s.max_stretch_violation,
        s.max_bend_violation,
        s.center_deflection_mm
    );
    println!(
        "  distance between the shapes over {} free elements: rms {:.3} mm, max {:.3} mm; shell {:.0}× faster",
        report.deflections.len(),
        report.rms_distance_mm,
        report.max_distance_mm,
        report.speedup
    );
    Ok(())
}
