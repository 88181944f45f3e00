//! The rest-state check: no two elements of the tiled material interpenetrate.

use super::errors::Report;
use super::Material;
use crate::geometry::aabb::Aabb;
use crate::geometry::PosedShape;

/// Reports every pair of instances that interpenetrate at rest (touching
/// counts), in the cell and against the periodic images of all neighbour
/// offsets, decided with the exact tests of `geometry::intersect`.
///
/// Each unordered pair is tested once: (i, j) with i < j in the cell, and
/// (i, j, offset) for all i, j and the lexicographically positive half of the
/// offsets ((j, i, −offset) is the same pair).
pub(crate) fn report_rest_interpenetrations(material: &Material, report: &mut Report) {
    let world: Vec<_> = (0..material.instances.len()).map(|i| material.instance_world_vertices(i, [0, 0])).collect();
    let shape_of = |i: usize| &material.shapes[material.instances[i].shape];
    let posed: Vec<PosedShape> = world.iter().enumerate().map(|(i, w)| PosedShape::new(shape_of(i), w)).collect();
    let boxes: Vec<Option<Aabb>> = posed.iter().map(PosedShape::aabb).collect();
    for i in 0..posed.len() {
        for j in i + 1..posed.len() {
            if posed[i].intersects(&posed[j]) {
                report.add(format!("cell.instances[{j}]"), format!("interpenetrates instance {i} at rest"));
            }
        }
    }
    for offset in material.neighbour_offsets().into_iter().filter(|o| (o[0], o[1]) > (0, 0)) {
        let shift = material.lattice_shift(offset);
        for j in 0..posed.len() {
            let Some(b) = boxes[j] else { continue };
            let image_box = b.translated(&shift);
            if !boxes.iter().any(|a| a.is_some_and(|a| a.overlaps(&image_box))) {
                continue;
            }
            let image_world: Vec<_> = world[j].iter().map(|v| v + shift).collect();
            let image = PosedShape::new(shape_of(j), &image_world);
            for i in 0..posed.len() {
                if boxes[i].is_some_and(|a| a.overlaps(&image_box)) && posed[i].intersects(&image) {
                    report.add(
                        format!("cell.instances[{i}]"),
                        format!("interpenetrates the image of instance {j} at lattice offset {offset:?} at rest"),
                    );
                }
            }
        }
    }
}
