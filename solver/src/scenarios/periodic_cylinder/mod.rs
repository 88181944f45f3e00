//! Uniaxial bending with periodic boundary conditions: the periodic cylinder (paper §3.2,
//! which notes that single-curvature states can be modelled this way, after Sperl et al.
//! 2020).
//!
//! The cell's images are placed by turning the cell about an axis parallel to do at height
//! 1/κ (`cylinder_frame`), so the tiled sheet is a cylinder of curvature κ along dp of any
//! extent, with no rim: the size-independent reference a finite bending patch approaches as
//! it grows. The unknowns are κ and the axial stretch λo; a far target on κ (eq. 4) pulls the
//! sheet until contact stops it. Images are affine bodies tied to their sources' turned poses
//! (`image_tie`) and the cell is held at mean radius 1/κ (`radius_tie`).

mod cylinder_frame;
mod image_tie;
mod radius_tie;

use super::objective::{ExtraEnergy, ScenarioObjective, Target};
use super::tiling::{all_pairs, cell_bodies, lattice_translation};
use super::SolveStats;
use crate::material::Material;
use crate::newton::{minimize, NewtonSettings};
use crate::system::{Body, BodyCopy, ContactParams, ContactSystem};
use cylinder_frame::CylinderFrame;
use image_tie::{ImageLink, ImageTie};
use nalgebra::{DMatrix, DVector, Vector3};
use radius_tie::RadiusTie;
use std::sync::Arc;
use std::time::Instant;

/// One periodic-cylinder probe: a target on the curvature κ (1/mm) along θ.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct CylinderProbe {
    /// Principal direction θ (radians, material frame).
    pub theta: f64,
    /// Target on the curvature κ along θ (1/mm).
    pub curvature: Target,
    /// Stiffness k of the image tie (N/mm).
    pub image_tie_stiffness: f64,
    /// Stiffness K of the mean-radius tie (N/mm).
    pub radius_tie_stiffness: f64,
}

/// The state a periodic-cylinder probe reached.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CylinderResult {
    /// Principal direction θ (radians, material frame).
    pub theta: f64,
    /// Curvature along dp (1/mm).
    pub kappa: f64,
    /// Stretch along the cylinder's axis.
    pub axial_stretch: f64,
    /// Curvature tensor (κxx, κyy, κxy) in the material frame (1/mm).
    pub curvature: Vector3<f64>,
    /// The cell's mean height change above the circle of curvature κ (mm; the radius tie
    /// holds it near 0).
    pub mean_height: f64,
    /// Largest pose mismatch of an image against its turned source (mm; the image tie holds
    /// it near 0).
    pub image_mismatch: f64,
    /// Bodies of the periodic cell.
    pub cell_bodies: usize,
    /// How the solve went.
    pub stats: SolveStats,
    #[serde(skip)]
    /// Final generalized coordinates of the contact system (not serialized).
    pub dofs: DVector<f64>,
}

/// The cylinder's energies beyond contact: both ties.
struct CylinderTies {
    frame: CylinderFrame,
    images: ImageTie,
    radius: RadiusTie,
}

impl ExtraEnergy for CylinderTies {
    fn extra(&self, q: &DVector<f64>, mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        let images = self.images.energy(&self.frame, q, derivatives.as_mut().map(|(g, h)| (&mut **g, &mut **h)));
        images + self.radius.energy(&self.frame, q, derivatives)
    }
}

/// The cylinder's contact system at angle θ: the cell's bodies, then one image body per cell
/// body and neighbouring lattice offset; κ and λo are the two extra dofs.
pub fn cylinder_system(material: &Material, theta: f64, params: ContactParams) -> ContactSystem {
    system_and_links(material, theta, params).0
}

/// [`cylinder_system`] and the links that place its images.
fn system_and_links(material: &Material, theta: f64, params: ContactParams) -> (ContactSystem, Vec<ImageLink>) {
    let mut bodies = cell_bodies(material);
    let count = bodies.len();
    let dp = Vector3::new(theta.cos(), theta.sin(), 0.0);
    let dor = Vector3::new(-theta.sin(), theta.cos(), 0.0);
    let shapes: Vec<Arc<_>> = material.shapes.iter().cloned().map(Arc::new).collect();
    let mut copy_pairs = all_pairs(count);
    let mut links = Vec::new();
    for offset in material.neighbour_offsets() {
        let t = lattice_translation(material, offset);
        let positive = offset > [0, 0];
        for (source, instance) in material.instances.iter().enumerate() {
            let image = bodies.len();
            bodies.push(Body::placed(shapes[instance.shape].clone(), &(instance.position + t), &instance.rotation));
            links.push(ImageLink { image, source, along: dp.dot(&t), across: dor.dot(&t) });
            // Each physical pair once: (i, 0)–(j, o) is (j, 0)–(i, −o) turned.
            copy_pairs.extend((0..count).filter(|&i| i < source || (i == source && positive)).map(|i| (i, image)));
        }
    }
    let copies = (0..bodies.len()).map(|body| BodyCopy { body, shift: Vec::new() }).collect();
    (ContactSystem::new(bodies, copies, copy_pairs, 2, params), links)
}

/// Runs one periodic-cylinder probe from the flat rest state.
pub fn run_cylinder_probe(
    material: &Material,
    probe: &CylinderProbe,
    params: ContactParams,
    settings: &NewtonSettings,
) -> CylinderResult {
    let start = Instant::now();
    let (system, links) = system_and_links(material, probe.theta, params);
    let count = material.instances.len();
    let kappa_dof = system.first_extra_dof();
    let ties = cylinder_ties(&system, links, count, probe);
    let cell_size = material.lattice[0].norm().max(material.lattice[1].norm());
    let mut flat = system.rest_dofs();
    flat[kappa_dof + 1] = 1.0;
    let mut q = match probe.curvature {
        Target::Toward { value, .. } => ties.frame.wrap().pre_wrap(&system, &flat, value),
        Target::Free => flat,
    };
    let mut objective = ScenarioObjective {
        system: &system,
        targets: vec![(kappa_dof, probe.curvature), (kappa_dof + 1, Target::Free)],
        extra: &ties,
        fixed: vec![false; system.dofs()],
        // A unit change of κ moves an image one cell away by about ½L².
        extra_scales: vec![0.5 * cell_size * cell_size, cell_size],
    };
    let stages = vec![minimize(&mut objective, &mut q, settings)];
    let image_mismatch = ties.images.largest_mismatch(&ties.frame, &q);
    CylinderResult {
        theta: probe.theta,
        kappa: q[kappa_dof],
        axial_stretch: q[kappa_dof + 1],
        curvature: crate::strain::curvature_tensor(probe.theta, q[kappa_dof], 0.0),
        mean_height: ties.radius.mean_height(&ties.frame, &q),
        image_mismatch,
        cell_bodies: count,
        stats: SolveStats::finish(stages, &system, &q, start),
        dofs: q,
    }
}

/// The ties of the cylinder `system` whose first `count` bodies are the cell.
fn cylinder_ties(system: &ContactSystem, links: Vec<ImageLink>, count: usize, probe: &CylinderProbe) -> CylinderTies {
    let cell = &system.bodies[..count];
    let apex = cell.iter().map(|b| b.rest_center).sum::<Vector3<f64>>() / count as f64;
    let frame = CylinderFrame {
        dp: Vector3::new(probe.theta.cos(), probe.theta.sin(), 0.0),
        dor: Vector3::new(-probe.theta.sin(), probe.theta.cos(), 0.0),
        apex,
        kappa_dof: system.first_extra_dof(),
    };
    let project_hessians = system.params.project_hessians;
    let sizes = system.bodies.iter().map(|b| b.size()).collect();
    CylinderTies {
        images: ImageTie { links, stiffness: probe.image_tie_stiffness, sizes, project_hessians },
        radius: RadiusTie {
            rest_heights: cell.iter().map(|b| b.rest_center.z - apex.z).collect(),
            stiffness: probe.radius_tie_stiffness,
            project_hessians,
        },
        frame,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::MaterialSpec;
    use crate::sampling::ProbeSettings;
    use crate::scenarios::cylinder_wrap::{CylinderWrap, WrapHeights};

    /// The square 4-in-1 with one of its three rings raised 0.2 mm, so cell bodies sit at
    /// different heights above the apex.
    fn uneven_square() -> Material {
        let spec = MaterialSpec::from_json(include_str!("../../../../examples/square-4in1.json")).unwrap();
        let mut material = spec.validate().unwrap();
        material.instances[1].position.z += 0.2;
        material
    }

    #[test]
    fn a_sheet_wrapped_onto_the_cylinder_satisfies_both_ties() {
        let material = uneven_square();
        let probe = ProbeSettings::default().cylinder_probe(&material, 0.4, crate::sampling::Sign::Positive);
        let (system, links) = system_and_links(&material, probe.theta, ContactParams::default());
        let ties = cylinder_ties(&system, links, material.instances.len(), &probe);
        let mut flat = system.rest_dofs();
        flat[ties.frame.kappa_dof + 1] = 1.0;
        let wrap = ties.frame.wrap();
        for kappa in [0.05, 0.2, -0.3] {
            let q = wrap.wrapped(&system, &flat, kappa);
            let mismatch = ties.images.largest_mismatch(&ties.frame, &q);
            assert!(mismatch < 1e-12, "κ = {kappa}: image mismatch {mismatch} mm");
            assert!(ties.radius.mean_height(&ties.frame, &q).abs() < 1e-12);
        }
        // Carried vertically instead of along the normal, the raised ring's images miss.
        let vertical = CylinderWrap { heights: WrapHeights::Vertical, ..ties.frame.wrap() };
        let q = vertical.wrapped(&system, &flat, 0.2);
        assert!(ties.images.largest_mismatch(&ties.frame, &q) > 1e-3);
    }
}
