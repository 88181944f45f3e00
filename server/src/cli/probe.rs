//! `dim probe`: one uniaxial probe of a material: in-plane on its periodic cell, or bending
//! on a finite patch.

use crate::cli::input_files::load_material;
use clap::{Args, ValueEnum};
use nalgebra::DVector;
use solver::material::Material;
use solver::sampling::{check_bend_equilibrium, Probe, ProbeKind, ProbeSettings, Sign, Space};
use solver::scenarios::bend_patch::{bend_patch_system, run_bend_probe, TargetSurface};
use solver::scenarios::periodic_cell::{cell_system, run_cell_probe, CellProbe};
use solver::scenarios::periodic_cylinder::{cylinder_system, run_cylinder_probe};
use solver::scenarios::{SolveStats, Target};
use solver::system::ContactSystem;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Direction {
    /// Stretch in-plane; bend toward positive curvature (`positive` too).
    #[value(alias = "positive")]
    Stretch,
    /// Compress in-plane; bend toward negative curvature (`negative` too).
    #[value(alias = "negative")]
    Compress,
}

#[derive(Clone, Copy, Debug, PartialEq, ValueEnum)]
pub enum ProbeSpace {
    /// In-plane strain of the periodic cell.
    Stretch,
    /// Curvature of a finite patch drawn onto a bent target surface.
    Bend,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Orthogonal {
    /// The orthogonal stretch is an unknown (uniaxial stress).
    Free,
    /// The orthogonal stretch stays 1 (uniaxial strain).
    Fixed,
}

#[derive(Args, Debug)]
pub struct ProbeArgs {
    /// Material specification (JSON).
    pub material: PathBuf,
    /// Principal direction θ in degrees, material frame.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub theta: f64,
    #[arg(long, value_enum)]
    pub direction: Direction,
    #[arg(long, value_enum, default_value_t = ProbeSpace::Stretch)]
    pub space: ProbeSpace,
    /// In-plane only (a bending probe's orthogonal curvature is always free).
    #[arg(long, value_enum, default_value_t = Orthogonal::Free)]
    pub orthogonal: Orthogonal,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the deformed cell or patch (all bodies) as OBJ.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Bending: the periodic cylinder (a cell tiled by turns about the bending axis; no
    /// rim, size-independent) instead of a finite patch.
    #[arg(long)]
    pub periodic: bool,
    /// Bending: the surface the patch is drawn toward.
    #[arg(long, value_enum)]
    pub surface: Option<Surface>,
    /// Bending: patch size in elements along its diameter (paper Fig. 8), 2 to 8.
    #[arg(long)]
    pub patch_elements: Option<f64>,
    /// Bending: a patch that converges at a saddle of its energy stops there, instead of
    /// going on along its negative curvature (the default) to a minimum.
    #[arg(long)]
    pub stop_at_saddles: bool,
}

impl ProbeArgs {
    /// Whether any option of a finite bending patch is given.
    fn has_patch_options(&self) -> bool {
        self.surface.is_some() || self.patch_elements.is_some() || self.stop_at_saddles
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Surface {
    /// A torus with the target's apex curvatures, exactly cylindrical under uniaxial bending.
    Torus,
    /// The paraboloid z = ½κp u² + ½κo v², each element's centre tied to it.
    Paraboloid,
    /// The paper's formulation: element centres on the paraboloid's graph over their
    /// in-plane positions (their heights are not unknowns), no tie.
    Graph,
    /// The circle of curvature κp translated along the circle of curvature κo: no singular
    /// point, exactly cylindrical under uniaxial bending.
    Translation,
}

/// Largest patch of `--patch-elements`: 8 elements along the diameter is 50–150 bodies, a
/// dense Newton system of up to ~1,800 dofs.
const MAX_PATCH_ELEMENTS: f64 = 8.0;

pub fn run(args: &ProbeArgs) -> Result<(), String> {
    if !args.theta.is_finite() {
        return Err(format!("--theta must be a finite angle in degrees, got {}", args.theta));
    }
    let material = load_material(&args.material)?;
    let mut settings = ProbeSettings::default();
    if args.space == ProbeSpace::Stretch && (args.periodic || args.has_patch_options()) {
        return Err(
            "--periodic, --surface, --patch-elements and --stop-at-saddles apply to bending probes (--space bend)"
                .into(),
        );
    }
    settings.escape_saddles = !args.stop_at_saddles;
    if let Some(elements) = args.patch_elements {
        if !(2.0..=MAX_PATCH_ELEMENTS).contains(&elements) {
            return Err(format!("--patch-elements must be between 2 and {MAX_PATCH_ELEMENTS}, got {elements}"));
        }
        settings.patch_radius_cells = 0.5 * elements;
    }
    if let Some(surface) = args.surface {
        settings.bend_surface = match surface {
            Surface::Torus => TargetSurface::Torus,
            Surface::Paraboloid => TargetSurface::Paraboloid,
            Surface::Graph => TargetSurface::Graph,
            Surface::Translation => TargetSurface::Translation,
        };
    }
    let sign = match args.direction {
        Direction::Stretch => Sign::Positive,
        Direction::Compress => Sign::Negative,
    };
    if args.space == ProbeSpace::Bend {
        return run_bend(args, &material, &settings, sign);
    }
    let theta = args.theta.to_radians();
    let probe = CellProbe {
        theta,
        principal: settings.far_stretch_target(sign),
        orthogonal: Target::Free,
        hold_principal: false,
        orthogonal_fixed: matches!(args.orthogonal, Orthogonal::Fixed),
    };
    let result = run_cell_probe(&material, &probe, settings.contact.clone(), &settings.newton());
    if let Some(path) = &args.out {
        write_bodies(path, &cell_system(&material, theta, settings.contact.clone()), &result.dofs)?;
    }
    let stats = &result.stats;
    if args.json {
        let value = serde_json::json!({
            "material": material.name,
            "theta_deg": args.theta,
            "direction": format!("{:?}", args.direction).to_lowercase(),
            "orthogonal": format!("{:?}", args.orthogonal).to_lowercase(),
            "principal_strain": result.lambda_p - 1.0,
            "orthogonal_strain": result.lambda_o - 1.0,
            "green_strain": [result.green_strain.x, result.green_strain.y, result.green_strain.z],
        });
        println!("{}", with_solve_fields(value, stats));
    } else {
        println!(
            "{} θ = {}°, {:?}: principal strain {:+.5}, orthogonal strain {:+.5}, Green strain [{:.5}, {:.5}, {:.5}]",
            material.name,
            args.theta,
            args.direction,
            result.lambda_p - 1.0,
            result.lambda_o - 1.0,
            result.green_strain.x,
            result.green_strain.y,
            result.green_strain.z
        );
        println!("{}", solve_summary(stats));
    }
    check_solve(stats)
}

/// One uniaxial bending probe: the curvature limit toward `sign` at θ, orthogonal curvature free.
fn run_bend(args: &ProbeArgs, material: &Material, settings: &ProbeSettings, sign: Sign) -> Result<(), String> {
    if matches!(args.orthogonal, Orthogonal::Fixed) {
        return Err("--orthogonal fixed applies to in-plane probes only; a bending probe's orthogonal curvature \
                    is free"
            .into());
    }
    let theta = args.theta.to_radians();
    if args.periodic {
        return run_cylinder(args, material, settings, sign);
    }
    let probe = Probe { space: Space::Bend, direction_index: 0, theta, kind: ProbeKind::Uniaxial { direction: sign } };
    let bend = settings.bend_probe(material, &probe);
    let result = run_bend_probe(material, &bend, settings.contact.clone(), &settings.bend_newton());
    if let Some(path) = &args.out {
        write_bodies(
            path,
            &bend_patch_system(material, bend.patch_radius, bend.surface, settings.contact.clone()),
            &result.dofs,
        )?;
    }
    let stats = &result.stats;
    let curvature = result.curvature;
    if args.json {
        let value = serde_json::json!({
            "material": material.name,
            "space": "bend",
            "theta_deg": args.theta,
            "direction": bend_sign(sign),
            "principal_curvature": result.kappa_p,
            "orthogonal_curvature": result.kappa_o,
            "curvature": [curvature.x, curvature.y, curvature.z],
            "mean_stretch": [result.mean_stretch.0, result.mean_stretch.1],
            "residual": result.residual,
            "bodies": result.bodies,
            "remote_contact_pairs": result.remote_pairs,
            "saddle_escapes": result.saddle_escapes,
        });
        println!("{}", with_solve_fields(value, stats));
    } else {
        println!(
            "{} θ = {}°, bending {}: principal curvature {:+.5} 1/mm, orthogonal {:+.5} 1/mm, \
             curvature [{:.5}, {:.5}, {:.5}] 1/mm",
            material.name,
            args.theta,
            bend_sign(sign),
            result.kappa_p,
            result.kappa_o,
            curvature.x,
            curvature.y,
            curvature.z
        );
        println!(
            "{} bodies, {} Newton iterations ({}), equilibrium residual {:.2e}, min distance {:.2e} mm, \
             {} interpenetrating pairs, {:.3} s",
            result.bodies,
            stats.newton_iterations,
            if stats.converged { "converged" } else { "NOT converged" },
            result.residual,
            stats.min_distance,
            stats.intersecting_pairs,
            stats.seconds
        );
        if result.remote_pairs > 0 {
            println!(
                "{} pairs of elements that are not neighbours at rest are in contact: the patch folded or \
                 wrapped onto itself, so this limit depends on the patch size",
                result.remote_pairs
            );
        }
        if result.saddle_escapes > 0 {
            println!(
                "the patch converged at a saddle of its energy {} time(s) and went on from beside it",
                result.saddle_escapes
            );
        }
    }
    check_bend_equilibrium(&probe.key(), result.residual, stats.newton_iterations, result.axis_clearance)?;
    check_solve(stats)
}

/// One periodic-cylinder probe: the uniaxial curvature limit toward `sign` at θ.
fn run_cylinder(args: &ProbeArgs, material: &Material, settings: &ProbeSettings, sign: Sign) -> Result<(), String> {
    if args.has_patch_options() {
        return Err(
            "--surface, --patch-elements and --stop-at-saddles describe a finite patch; --periodic has none".into()
        );
    }
    let probe = settings.cylinder_probe(material, args.theta.to_radians(), sign);
    let result = run_cylinder_probe(material, &probe, settings.contact.clone(), &settings.newton());
    if let Some(path) = &args.out {
        let system = cylinder_system(material, probe.theta, settings.contact.clone());
        write_bodies(path, &system, &result.dofs)?;
    }
    let stats = &result.stats;
    let curvature = result.curvature;
    if args.json {
        let value = serde_json::json!({
            "material": material.name,
            "space": "bend",
            "test": "periodic_cylinder",
            "theta_deg": args.theta,
            "direction": bend_sign(sign),
            "principal_curvature": result.kappa,
            "axial_stretch": result.axial_stretch,
            "curvature": [curvature.x, curvature.y, curvature.z],
            "cell_bodies": result.cell_bodies,
        });
        println!("{}", with_solve_fields(value, stats));
    } else {
        println!(
            "{} θ = {}°, periodic cylinder bending {}: curvature {:+.5} 1/mm, axial stretch {:.5}, \
             curvature [{:.5}, {:.5}, {:.5}] 1/mm",
            material.name,
            args.theta,
            bend_sign(sign),
            result.kappa,
            result.axial_stretch,
            curvature.x,
            curvature.y,
            curvature.z
        );
        println!("{} cell bodies, {}", result.cell_bodies, solve_summary(stats));
    }
    check_solve(stats)
}

/// "N Newton iterations (converged), min distance …, P interpenetrating pairs, T s".
fn solve_summary(stats: &SolveStats) -> String {
    format!(
        "{} Newton iterations ({}), min distance {:.2e} mm, {} interpenetrating pairs, {:.3} s",
        stats.newton_iterations,
        if stats.converged { "converged" } else { "NOT converged" },
        stats.min_distance,
        stats.intersecting_pairs,
        stats.seconds
    )
}

/// The name of a bending direction.
fn bend_sign(sign: Sign) -> &'static str {
    if sign == Sign::Positive {
        "positive"
    } else {
        "negative"
    }
}

/// Writes every body of `system` at `dofs` to `path` as OBJ.
fn write_bodies(path: &Path, system: &ContactSystem, dofs: &DVector<f64>) -> Result<(), String> {
    let all: Vec<usize> = (0..system.bodies.len()).collect();
    let (mesh, groups) = system.surfaces(dofs, &all);
    std::fs::write(path, solver::mesh_io::write_obj(&mesh, &groups)).map_err(|e| format!("{}: {e}", path.display()))
}

/// `report` (a JSON object) with the solve's figures added.
fn with_solve_fields(mut report: serde_json::Value, stats: &SolveStats) -> serde_json::Value {
    let fields = serde_json::json!({
        "newton_iterations": stats.newton_iterations,
        "converged": stats.converged,
        "min_distance": stats.min_distance,
        "intersecting_pairs": stats.intersecting_pairs,
        "seconds": stats.seconds,
    });
    if let (Some(report), serde_json::Value::Object(fields)) = (report.as_object_mut(), fields) {
        report.extend(fields);
    }
    report
}

/// `Err` when the final state interpenetrates or the solve did not converge.
fn check_solve(stats: &SolveStats) -> Result<(), String> {
    if stats.intersecting_pairs > 0 {
        return Err(format!("the final state has {} interpenetrating body pairs", stats.intersecting_pairs));
    }
    if !stats.converged {
        return Err("the probe did not converge; the limit above is not trustworthy".into());
    }
    Ok(())
}
