//! The paper's Fig. 9 comparison: one physical setup solved at both scales.
//!
//! A disk patch of a material (about 61 elements), the elements beyond 3/4 of its radius
//! clamped, a point load on the central element and gravity, solved to static equilibrium by
//! the native-scale contact solver; and a shell disk of the same radius, the nodes beyond 3/4
//! of it clamped, the same load at its centre, the same areal mass, held inside the material's
//! strain-space boundaries. The deflected shapes are compared at the elements' rest positions.

use crate::material::Material;
use crate::mesh_io::TriangleMesh;
use crate::newton::NewtonSettings;
use crate::scenarios::point_loaded_disk::{PointLoadedDisk, CLAMPED_BEYOND};
use crate::shell::{
    run_scenario, ClampSpec, LimitDistance, MaterialLimits, MaterialSource, PointLoadSpec, PreparedScenario,
    RegularizerSpec, Scenario, SheetMesh, SheetSpec, ShellError, SolveSpec,
};
use crate::system::ContactParams;
use nalgebra::{Vector2, Vector3};
use serde::Serialize;

/// Millimetres per metre: the native scale works in mm, the shell in m.
const MM_PER_M: f64 = 1e3;

/// The setup's size and load.
#[derive(Clone, Copy, Debug)]
pub struct ComparisonSettings {
    /// The native patch has at least this many elements.
    pub min_elements: usize,
    /// Downward point load (N).
    pub load: f64,
    /// Node rings of the shell disk (8: 217 nodes, as in the paper).
    pub rings: usize,
}

impl Default for ComparisonSettings {
    fn default() -> Self {
        Self { min_elements: 61, load: 0.5, rings: 8 }
    }
}

/// The native-scale side.
#[derive(Clone, Debug, Serialize)]
pub struct NativeSide {
    /// Elements in the native patch.
    pub elements: usize,
    /// Clamped elements (beyond [`CLAMPED_BEYOND`] of the radius).
    pub clamped: usize,
    /// Wall-clock seconds of the native solve.
    pub seconds: f64,
    /// Newton iterations over all stages.
    pub newton_iterations: usize,
    /// Whether every Newton stage converged.
    pub converged: bool,
    /// Largest net force (torque) on a free element over what it carries.
    pub residual: f64,
    /// Element pairs interpenetrating at the end (0 for a valid state).
    pub intersecting_pairs: usize,
    /// Downward displacement of the loaded element (mm).
    pub center_deflection_mm: f64,
}

/// The macro-scale side.
#[derive(Clone, Debug, Serialize)]
pub struct ShellSide {
    /// Nodes of the shell disk.
    pub nodes: usize,
    /// Wall-clock seconds of the shell solve.
    pub seconds: f64,
    /// Newton iterations of the shell solve.
    pub iterations: usize,
    /// Whether every shell Newton solve met its tolerance.
    pub converged: bool,
    /// Largest normalized stretch violation of the shell's end state.
    pub max_stretch_violation: f64,
    /// Largest normalized bending violation of the shell's end state.
    pub max_bend_violation: f64,
    /// Downward displacement of the centre node (mm).
    pub center_deflection_mm: f64,
}

/// Both displacements (mm) of one free element, at its rest position relative to the centre.
#[derive(Clone, Debug, Serialize)]
pub struct ElementDeflection {
    /// Rest position relative to the patch centre, in the plane (mm).
    pub rest_mm: [f64; 2],
    /// Displacement of the native element (mm).
    pub native_mm: [f64; 3],
    /// Displacement of the shell at the same rest position (mm).
    pub shell_mm: [f64; 3],
}

/// What the comparison found.
#[derive(Clone, Debug, Serialize)]
pub struct ComparisonReport {
    /// Name of the material.
    pub material: String,
    /// Radius of the native patch and the shell disk (mm).
    pub patch_radius_mm: f64,
    /// Downward point load (N).
    pub load_newtons: f64,
    /// The native-scale solve.
    pub native: NativeSide,
    /// The macro-scale solve.
    pub shell: ShellSide,
    /// Root mean square and largest distance between the two displacements over the free
    /// elements (mm).
    pub rms_distance_mm: f64,
    /// Largest distance between the two displacements over the free elements (mm).
    pub max_distance_mm: f64,
    /// Native seconds over shell seconds, both measured in this run.
    pub speedup: f64,
    /// Both displacements of every free element.
    pub deflections: Vec<ElementDeflection>,
    /// The shell scenario as run (metres), for `dim simulate`.
    pub shell_scenario: Scenario,
}

/// Both deformed states, for viewing.
pub struct ComparisonShapes {
    /// Every element's surface at equilibrium (mm).
    pub native: (TriangleMesh, Vec<(String, usize)>),
    /// The shell at equilibrium, in mm and centred like the native patch.
    pub shell: TriangleMesh,
}

/// Mass per area of the tiled material (kg/m²) at `density` (kg/mm³).
fn areal_density(material: &Material, density: f64) -> f64 {
    let mass: f64 = material.instances.iter().map(|i| density * material.shapes[i.shape].volume).sum();
    let [a, b] = material.lattice;
    mass / (a.x * b.y - a.y * b.x).abs() * MM_PER_M * MM_PER_M
}

/// The displacement of the shell at rest point `p` (m), interpolated linearly in the rest
/// triangle that contains it; `None` outside the sheet.
fn shell_displacement(sheet: &SheetMesh, deformed: &[Vector3<f64>], p: Vector2<f64>) -> Option<Vector3<f64>> {
    sheet.triangles.iter().find_map(|&[i, j, k]| {
        let (a, b, c) = (sheet.nodes[i].xy(), sheet.nodes[j].xy(), sheet.nodes[k].xy());
        let det = (b - a).perp(&(c - a));
        let (u, v) = ((p - a).perp(&(c - a)) / det, (b - a).perp(&(p - a)) / det);
        let tolerance = -1e-9;
        (u >= tolerance && v >= tolerance && 1.0 - u - v >= tolerance).then(|| {
            let displacement = |n: usize| deformed[n] - sheet.nodes[n];
            displacement(i) * (1.0 - u - v) + displacement(j) * u + displacement(k) * v
        })
    })
}

/// Runs both sides. `limits` are the material's boundaries (shell units), `source` says where
/// they came from (recorded in the shell scenario).
pub fn compare(
    material: &Material,
    limits: &MaterialLimits,
    source: MaterialSource,
    contact: ContactParams,
    newton: &NewtonSettings,
    settings: ComparisonSettings,
) -> Result<(ComparisonReport, ComparisonShapes), ShellError> {
    let disk = PointLoadedDisk::new(material, settings.min_elements, Vector3::new(0.0, 0.0, -settings.load));
    let native = disk.solve(contact, newton);
    let native_copies: Vec<usize> = (0..disk.bodies.len()).collect();
    let native_surfaces = crate::scenarios::finite_patch::patch_system(disk.bodies.clone(), ContactParams::default())
        .surfaces(&native.dofs, &native_copies);

    let radius_m = disk.radius / MM_PER_M;
    let sheet = SheetMesh::disk(radius_m, settings.rings)?;
    let clamped = (0..sheet.nodes.len()).filter(|&n| sheet.nodes[n].xy().norm() > CLAMPED_BEYOND * radius_m).collect();
    let thickness = RegularizerSpec::default().thickness;
    let scenario = Scenario {
        sheet: SheetSpec::Disk { radius: radius_m, rings: settings.rings },
        material: source,
        frame_angle_deg: 0.0,
        regularizer: RegularizerSpec {
            density: areal_density(material, disk.loads.density) / thickness,
            ..RegularizerSpec::default()
        },
        gravity: Some(disk.loads.gravity.into()),
        point_loads: vec![PointLoadSpec { position: [0.0, 0.0], force: [0.0, 0.0, -settings.load] }],
        clamps: vec![ClampSpec::Nodes { indices: clamped }],
        upside_down: false,
        limit_distance: LimitDistance::Mesh,
        solve: SolveSpec::Static { max_iterations: 1000 },
    };
    let prepared = PreparedScenario { scenario: scenario.clone(), sheet: sheet.clone(), limits: limits.clone() };
    let shell = run_scenario(&prepared, |_, _| {})?;
    let deformed =
        shell.frames.last().ok_or_else(|| ShellError::Numerical("the shell run produced no state".into()))?;

    let mut deflections = Vec::new();
    for (b, body) in disk.bodies.iter().enumerate() {
        if disk.loads.clamped.contains(&b) {
            continue;
        }
        let rest = body.rest_center.xy() - disk.center;
        let Some(shell_displacement) = shell_displacement(&sheet, deformed, rest / MM_PER_M) else { continue };
        let native_displacement = native.centers[b] - body.rest_center;
        deflections.push(ElementDeflection {
            rest_mm: rest.into(),
            native_mm: native_displacement.into(),
            shell_mm: (shell_displacement * MM_PER_M).into(),
        });
    }
    let distances: Vec<f64> =
        deflections.iter().map(|d| (Vector3::from(d.native_mm) - Vector3::from(d.shell_mm)).norm()).collect();
    let rms = (distances.iter().map(|d| d * d).sum::<f64>() / distances.len().max(1) as f64).sqrt();
    let center_node = (0..sheet.nodes.len())
        .min_by(|&a, &b| sheet.nodes[a].xy().norm().total_cmp(&sheet.nodes[b].xy().norm()))
        .unwrap_or(0);
    let report = ComparisonReport {
        material: material.name.clone(),
        patch_radius_mm: disk.radius,
        load_newtons: settings.load,
        native: NativeSide {
            elements: disk.bodies.len(),
            clamped: disk.loads.clamped.len(),
            seconds: native.stats.seconds,
            newton_iterations: native.stats.newton_iterations,
            converged: native.stats.converged,
            residual: native.residual,
            intersecting_pairs: native.stats.intersecting_pairs,
            center_deflection_mm: disk.bodies[disk.loaded].rest_center.z - native.centers[disk.loaded].z,
        },
        shell: ShellSide {
            nodes: sheet.nodes.len(),
            seconds: shell.report.seconds,
            iterations: shell.report.iterations,
            converged: shell.report.converged,
            max_stretch_violation: shell.report.max_stretch_violation,
            max_bend_violation: shell.report.max_bend_violation,
            center_deflection_mm: (sheet.nodes[center_node].z - deformed[center_node].z) * MM_PER_M,
        },
        rms_distance_mm: rms,
        max_distance_mm: distances.iter().copied().fold(0.0, f64::max),
        speedup: native.stats.seconds / shell.report.seconds,
        deflections,
        shell_scenario: scenario,
    };
    let centre = Vector3::new(disk.center.x, disk.center.y, 0.0);
    let shell_mesh =
        TriangleMesh { vertices: deformed.iter().map(|p| p * MM_PER_M + centre).collect(), triangles: sheet.triangles };
    Ok((report, ComparisonShapes { native: native_surfaces, shell: shell_mesh }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shell_displacement_interpolates_linearly_inside_and_is_none_outside() {
        let sheet = SheetMesh::disk(1.0, 2).unwrap();
        // An affine field is reproduced exactly by linear interpolation.
        let field = |p: Vector3<f64>| Vector3::new(0.1 * p.y, -0.2 * p.x, 0.3 * p.x + 0.4 * p.y + 0.5);
        let deformed: Vec<Vector3<f64>> = sheet.nodes.iter().map(|&p| p + field(p)).collect();
        for p in [Vector2::new(0.1, 0.2), Vector2::new(-0.4, 0.3), Vector2::new(0.0, -0.7)] {
            let got = shell_displacement(&sheet, &deformed, p).unwrap();
            assert!((got - field(Vector3::new(p.x, p.y, 0.0))).norm() < 1e-12, "{got} at {p}");
        }
        assert!(shell_displacement(&sheet, &deformed, Vector2::new(1.5, 0.0)).is_none());
    }

    #[test]
    fn areal_density_is_cell_mass_over_cell_area() {
        let spec = crate::material::MaterialSpec::from_json(include_str!("../../examples/square-4in1.json")).unwrap();
        let material = spec.validate().unwrap();
        let volume: f64 = material.instances.iter().map(|i| material.shapes[i.shape].volume).sum();
        // 1e-6 kg/mm³ over a 7 mm × 7 mm cell, in kg/m².
        let expected = 1e-6 * volume / 49.0 * 1e6;
        assert!((areal_density(&material, 1e-6) - expected).abs() < 1e-12 * expected);
    }
}
