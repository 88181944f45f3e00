//! Broad phase: the primitive pairs of two copies that may be within the barrier's
//! reach (or, for CCD, may meet along a step).

use super::ContactSystem;
use crate::contact::broad_phase::{Aabb, Bvh};
use nalgebra::Vector3;

/// A primitive pair: point–triangle (the point from `copies.0`) or edge–edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Candidate {
    PointTriangle { point_copy: usize, vertex: usize, triangle_copy: usize, face: usize },
    EdgeEdge { copy_a: usize, edge_a: usize, copy_b: usize, edge_b: usize },
}

impl Candidate {
    /// The four (copy, vertex) pairs in the order the contact functions expect.
    pub fn vertices(&self, system: &ContactSystem) -> [(usize, usize); 4] {
        match *self {
            Candidate::PointTriangle { point_copy, vertex, triangle_copy, face } => {
                let f = system.bodies[system.copies[triangle_copy].body].shape.faces[face];
                [(point_copy, vertex), (triangle_copy, f[0]), (triangle_copy, f[1]), (triangle_copy, f[2])]
            }
            Candidate::EdgeEdge { copy_a, edge_a, copy_b, edge_b } => {
                let ea = system.bodies[system.copies[copy_a].body].shape.edges[edge_a];
                let eb = system.bodies[system.copies[copy_b].body].shape.edges[edge_b];
                [(copy_a, ea[0]), (copy_a, ea[1]), (copy_b, eb[0]), (copy_b, eb[1])]
            }
        }
    }

    /// Minimum distance of the pair: the sum of the primitives' thickness radii.
    pub fn min_distance(&self, system: &ContactSystem) -> f64 {
        let shape = |c: usize| &system.bodies[system.copies[c].body].shape;
        match *self {
            Candidate::PointTriangle { point_copy, vertex, .. } => shape(point_copy).vertex_radius[vertex],
            Candidate::EdgeEdge { copy_a, edge_a, copy_b, edge_b } => {
                shape(copy_a).edge_radius[edge_a] + shape(copy_b).edge_radius[edge_b]
            }
        }
    }
}

/// Per-copy primitive boxes and trees, built once per evaluation.
struct CopyBoxes {
    whole: Aabb,
    vertices: Vec<Aabb>,
    edges: Vec<Aabb>,
    edge_tree: Bvh,
    face_tree: Option<Bvh>,
}

fn copy_boxes(system: &ContactSystem, c: usize, start: &[Vector3<f64>], end: Option<&[Vector3<f64>]>) -> CopyBoxes {
    let shape = &system.bodies[system.copies[c].body].shape;
    let swept = |indices: &[usize], radius: f64| {
        let mut points: Vec<Vector3<f64>> = indices.iter().map(|&i| start[i]).collect();
        if let Some(end) = end {
            points.extend(indices.iter().map(|&i| end[i]));
        }
        Aabb::from_points(&points).inflated(radius)
    };
    let vertices: Vec<Aabb> = (0..start.len()).map(|v| swept(&[v], shape.vertex_radius[v])).collect();
    let edges: Vec<Aabb> = shape.edges.iter().zip(&shape.edge_radius).map(|(e, r)| swept(e, *r)).collect();
    let faces: Vec<Aabb> = shape.faces.iter().map(|f| swept(f, 0.0)).collect();
    let whole = vertices.iter().fold(vertices[0], |acc, b| acc.merged(b));
    CopyBoxes {
        whole,
        edge_tree: Bvh::build(&edges),
        face_tree: (!faces.is_empty()).then(|| Bvh::build(&faces)),
        vertices,
        edges,
    }
}

/// Every candidate pair of the system's copy pairs whose (swept, when `end` is given)
/// primitive boxes come within `margin` of each other.
pub fn gather_candidates(
    system: &ContactSystem,
    start: &[Vec<Vector3<f64>>],
    end: Option<&[Vec<Vector3<f64>>]>,
    margin: f64,
) -> Vec<Candidate> {
    let mut boxes: Vec<Option<CopyBoxes>> = (0..system.copies.len()).map(|_| None).collect();
    let mut candidates = Vec::new();
    for &(a, b) in &system.copy_pairs {
        for c in [a, b] {
            if boxes[c].is_none() {
                boxes[c] = Some(copy_boxes(system, c, &start[c], end.map(|e| e[c].as_slice())));
            }
        }
        let (boxes_a, boxes_b) = (boxes[a].as_ref().unwrap(), boxes[b].as_ref().unwrap());
        if !boxes_a.whole.inflated(margin).overlaps(&boxes_b.whole) {
            continue;
        }
        for (edge_a, box_a) in boxes_a.edges.iter().enumerate() {
            let query = box_a.inflated(margin);
            if !query.overlaps(&boxes_b.whole) {
                continue;
            }
            boxes_b.edge_tree.for_each_overlap(&query, |edge_b| {
                candidates.push(Candidate::EdgeEdge { copy_a: a, edge_a, copy_b: b, edge_b });
            });
        }
        for (point_copy, triangle_copy, points, triangles) in [(a, b, boxes_a, boxes_b), (b, a, boxes_b, boxes_a)] {
            let Some(face_tree) = &triangles.face_tree else { continue };
            for (vertex, box_v) in points.vertices.iter().enumerate() {
                let query = box_v.inflated(margin);
                if !query.overlaps(&triangles.whole) {
                    continue;
                }
                face_tree.for_each_overlap(&query, |face| {
                    candidates.push(Candidate::PointTriangle { point_copy, vertex, triangle_copy, face });
                });
            }
        }
    }
    candidates
}
