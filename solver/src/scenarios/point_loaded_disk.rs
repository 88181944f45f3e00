//! The paper's Fig. 9 setup at the native scale: a disk patch of the tiled material, the
//! elements beyond a fraction of its radius clamped, a point load on the element nearest the
//! centre, gravity on all. Shared by `dim bench native` and the native-vs-macro comparison.

use super::finite_patch::{solve_patch, PatchLoads, PatchResult};
use super::tiling::disk_patch_bodies;
use crate::material::Material;
use crate::newton::NewtonSettings;
use crate::system::{Body, ContactParams};
use nalgebra::{Vector2, Vector3};

/// Elements whose centres lie beyond this fraction of the patch radius are clamped.
pub const CLAMPED_BEYOND: f64 = 0.75;

/// A disk patch ready to solve.
#[derive(Clone)]
pub struct PointLoadedDisk {
    /// The patch's elements.
    pub bodies: Vec<Body>,
    /// Patch radius (mm): element frame origins within it were taken.
    pub radius: f64,
    /// The disk's centre in the plane (mm): the first instance's origin.
    pub center: Vector2<f64>,
    /// The element carrying the point load.
    pub loaded: usize,
    /// Clamps, point load and gravity of the patch.
    pub loads: PatchLoads,
}

impl PointLoadedDisk {
    /// The smallest disk (radius grown in steps of 5 % of the shortest lattice vector) with at
    /// least `min_elements` elements, `force` (N) on its central element.
    pub fn new(material: &Material, min_elements: usize, force: Vector3<f64>) -> Self {
        let shortest = material.lattice[0].norm().min(material.lattice[1].norm());
        let mut radius = shortest;
        let mut bodies = disk_patch_bodies(material, radius);
        while bodies.len() < min_elements {
            radius += 0.05 * shortest;
            bodies = disk_patch_bodies(material, radius);
        }
        let center = material.instances[0].position.xy();
        let distance = |b: &Body| (b.rest_center.xy() - center).norm();
        let loaded =
            (0..bodies.len()).min_by(|&a, &b| distance(&bodies[a]).total_cmp(&distance(&bodies[b]))).unwrap_or(0);
        let clamped = (0..bodies.len()).filter(|&b| distance(&bodies[b]) > CLAMPED_BEYOND * radius).collect();
        let loads = PatchLoads { point_loads: vec![(loaded, force)], clamped, ..PatchLoads::default() };
        Self { bodies, radius, center, loaded, loads }
    }

    /// Solves for the static equilibrium.
    pub fn solve(&self, params: ContactParams, settings: &NewtonSettings) -> PatchResult {
        solve_patch(self.bodies.clone(), &self.loads, params, settings)
    }
}
