//! Placing instances and their periodic images in the world.

use super::Material;
use crate::geometry::aabb::Aabb;
use nalgebra::{Matrix2, Matrix3, Rotation3, Vector3};

impl Material {
    /// World shift of the image in cell `offset` = (m, n): m·t̄1 + n·t̄2 (mm, z = 0).
    pub fn lattice_shift(&self, offset: [i32; 2]) -> Vector3<f64> {
        let s = self.lattice[0] * offset[0] as f64 + self.lattice[1] * offset[1] as f64;
        Vector3::new(s.x, s.y, 0.0)
    }

    /// World vertices (mm) of instance `i`'s image in cell `offset`: for every
    /// rest vertex x, rotation·x + position + m·t̄1 + n·t̄2. Index for index with
    /// the shape's vertices.
    ///
    /// # Panics
    /// If `i` is not an instance index.
    pub fn instance_world_vertices(&self, i: usize, offset: [i32; 2]) -> Vec<Vector3<f64>> {
        let instance = &self.instances[i];
        let shift = instance.position + self.lattice_shift(offset);
        self.shapes[instance.shape].vertices.iter().map(|v| instance.rotation * v + shift).collect()
    }

    /// The material rotated about the z axis by `alpha_radians`: lattice vectors,
    /// instance positions and rotations (shapes unchanged). Used to check that
    /// results are invariant, or rotate as they should.
    pub fn rotated_in_plane(&self, alpha_radians: f64) -> Material {
        let r3: Matrix3<f64> = *Rotation3::from_axis_angle(&Vector3::z_axis(), alpha_radians).matrix();
        let r2: Matrix2<f64> = r3.fixed_view::<2, 2>(0, 0).into_owned();
        let mut rotated = self.clone();
        rotated.lattice = self.lattice.map(|t| r2 * t);
        for instance in &mut rotated.instances {
            instance.position = r3 * instance.position;
            instance.rotation = r3 * instance.rotation;
        }
        rotated
    }

    /// The box (mm, including radii) around all instances of the cell at offset (0, 0).
    pub fn cell_box(&self) -> Aabb {
        (0..self.instances.len())
            .map(|i| {
                let radius = self.shapes[self.instances[i].shape].vertex_radius.iter().copied().fold(0.0, f64::max);
                Aabb::from_points(&self.instance_world_vertices(i, [0, 0])).inflated(radius)
            })
            .reduce(|a, b| a.merged(&b))
            .unwrap_or(Aabb { min: Vector3::zeros(), max: Vector3::zeros() })
    }

    /// The largest lattice index |m|, |n| at which an image of the cell's box
    /// can still overlap it: ⌈box diagonal (xy) / σ_min⌉, with σ_min the smaller
    /// singular value of [t̄1 t̄2], since |m t̄1 + n t̄2| ≥ σ_min |(m, n)|.
    pub fn neighbour_range(&self) -> f64 {
        let b = self.cell_box();
        let diagonal = (b.max - b.min).xy().norm();
        let t = Matrix2::from_columns(&self.lattice);
        let sigma_min = t.singular_values().min();
        (diagonal / sigma_min).ceil()
    }

    /// The lattice offsets (m, n) ≠ (0, 0) whose images of the cell can touch the
    /// cell: those where the translated cell box overlaps the cell box (with radii).
    /// Sorted; symmetric (with (m, n) also (−m, −n)). Meant for validated materials,
    /// whose `neighbour_range` is at most `limits::MAX_NEIGHBOUR_RANGE`.
    pub fn neighbour_offsets(&self) -> Vec<[i32; 2]> {
        let b = self.cell_box();
        let range = self.neighbour_range() as i32;
        let mut offsets = Vec::new();
        for m in -range..=range {
            for n in -range..=range {
                let shift = self.lattice_shift([m, n]);
                let image = b.translated(&shift);
                if (m, n) != (0, 0) && image.overlaps(&b) {
                    offsets.push([m, n]);
                }
            }
        }
        offsets
    }
}
