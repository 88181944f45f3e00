//! Placing a material's elements: the periodic cell with its images, and finite disk
//! patches cut from the tiled material.

use crate::material::Material;
use crate::system::Body;
use nalgebra::{Vector2, Vector3};
use std::sync::Arc;

/// In-plane translation of lattice offset `(m, n)`: `m·t̄1 + n·t̄2` (z = 0).
pub fn lattice_translation(material: &Material, offset: [i32; 2]) -> Vector3<f64> {
    let t: Vector2<f64> = material.lattice[0] * offset[0] as f64 + material.lattice[1] * offset[1] as f64;
    Vector3::new(t.x, t.y, 0.0)
}

/// The bodies of one periodic cell, at rest.
pub fn cell_bodies(material: &Material) -> Vec<Body> {
    let shapes: Vec<Arc<_>> = material.shapes.iter().cloned().map(Arc::new).collect();
    material
        .instances
        .iter()
        .map(|instance| Body::placed(shapes[instance.shape].clone(), &instance.position, &instance.rotation))
        .collect()
}

/// The elements of the tiled material whose frame origins lie within `radius` (mm) of the
/// first instance's origin, in the plane: a disk patch, as bodies at rest.
pub fn disk_patch_bodies(material: &Material, radius: f64) -> Vec<Body> {
    let shapes: Vec<Arc<_>> = material.shapes.iter().cloned().map(Arc::new).collect();
    let center = material.instances[0].position;
    let shortest = material.lattice[0].norm().min(material.lattice[1].norm());
    let reach = (radius / shortest).ceil() as i32 + 1;
    let mut bodies = Vec::new();
    for m in -reach..=reach {
        for n in -reach..=reach {
            let shift = lattice_translation(material, [m, n]);
            for instance in &material.instances {
                let position = instance.position + shift;
                let planar = (position - center).xy().norm();
                if planar <= radius {
                    bodies.push(Body::placed(shapes[instance.shape].clone(), &position, &instance.rotation));
                }
            }
        }
    }
    bodies
}

/// All pairs `(i, j)`, `i < j`, of `count` copies (finite patches: every body may touch every
/// other; the broad phase prunes).
pub fn all_pairs(count: usize) -> Vec<(usize, usize)> {
    (0..count).flat_map(|i| (i + 1..count).map(move |j| (i, j))).collect()
}
